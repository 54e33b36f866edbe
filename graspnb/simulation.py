r"""The dynamic check: pymunk models of a grasp, and r* from simulated motion alone.

Two models of the same grasp, in consistent units mm, ms, g, N
(1 g mm/ms² = 1 N):

* :class:`ConstraintModel` follows the paper's multibody model (Fig. 5). A
  rigid contact is a pymunk ``GrooveJoint``: a pointed tip slides in a groove
  along the object's face, an object vertex slides in a groove along a flat
  finger. A finite-stiffness contact is a ``DampedSpring`` (no damping) on a
  small slider body, which sits in the finger (it does not rotate) or in the
  object (a ``GearJoint`` turns it with the object). Rest lengths give the
  preload at equilibrium.
* :class:`ForceModel` is one body whose contact forces are computed every
  step from the circle-overlap potential (:mod:`graspnb.potential`), the
  natural model for all-finite grasps and finite curvatures. Forces are
  evaluated in the body's velocity update, after pymunk has moved it, so the
  step is symplectic Euler (forces from the pose before ``step()`` would give
  forward Euler).

:func:`simulated_threshold` perturbs the equilibrium with ± symmetrised kicks,
fits the recorded motion with a matrix pencil and iterates on r until the slow
mode's eigenvalue is zero. Neither the estimator nor the models evaluate the
analytic stiffness or the paper's formulas.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pymunk

from . import _validate
from .grasp import Contact, Grasp
from .identification import growing_mode_eigenvalue, matrix_pencil_poles, slow_mode_eigenvalue
from .potential import contact_generalized_force

SPRING_PLACEMENTS = ("finger", "object")


class NoDegreeOfFreedom(ValueError):
    """Every contact is rigid: the grasp cannot move, so nothing can be simulated."""


@dataclass(frozen=True)
class SimulationSettings:
    """Numerical settings shared by both models.

    Attributes
    ----------
    time_step : float  [ms]
    steps : int
        Length of one record (fewer if the response grows past ``growth_limit``).
    kick : float  [mm/ms]
        Size of the initial velocity perturbation.
    object_mass : float  [g]
    object_moment : float  [g mm²]
        About the centre of mass.
    centre_of_mass : (float, float)  [mm]
        In the object frame, which coincides with O at rest. pymunk's groove
        joints leak sliding into their normal direction when the centre of
        mass is off the contact normals. The estimator copes with the damping
        that this gives, but with the centre of mass 10 mm off O the
        all-finite grasp with springs in the fingers flutters (a pole of
        modulus 1.016 per 0.01 ms step), so the default is O, where the
        normals of Fig. 1 meet.
    slider_mass : float  [g]
    iterations : int
        pymunk solver iterations per step.
    growth_limit : float  [mm]
        A record stops once any channel exceeds this, so that a strongly
        unstable response stays linear.
    kick_direction : (float, float, float)
        Initial velocity ``(vx, vy, omega)`` per unit kick [1, 1, 1/mm]; generic
        by default so that every mode is excited.
    extra_poles : int
        Poles fitted beyond two per DOF. pymunk's constraint solver corrects
        constraint drift over a few steps; those transients are modes of the
        record too, and a fit without room for them biases the slow mode.
    """

    time_step: float = 0.01
    steps: int = 4000
    kick: float = 1e-6
    object_mass: float = 1.0
    object_moment: float = 100.0
    centre_of_mass: tuple = (0.0, 0.0)
    slider_mass: float = 0.1
    iterations: int = 30
    growth_limit: float = 1e-3
    kick_direction: tuple = (0.6, 0.8, 1.0 / 30.0)
    extra_poles: int = 8

    def __post_init__(self):
        for name in ("time_step", "kick", "object_mass", "object_moment", "slider_mass",
                     "growth_limit"):
            _validate.real(getattr(self, name), name, minimum=0.0, strict=True)
        _validate.vector2(self.centre_of_mass, "centre_of_mass")
        direction = np.asarray(self.kick_direction, dtype=float)
        if direction.shape != (3,) or not np.all(np.isfinite(direction)) or not direction.any():
            raise ValueError("kick_direction must be 3 finite numbers, not all zero, got "
                             f"{self.kick_direction!r}")
        for name, low in (("steps", 200), ("iterations", 1), ("extra_poles", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")


#: A faster setting for the unit tests (shorter records, same accuracy class).
FAST_SETTINGS = SimulationSettings(steps=2500)

ROTATION_SCALE = 30.0  # [mm] the rotation channel is theta times this, to match the others
_GROOVE = 20.0  # [mm] half-length of every groove; motions stay far below it
_SPRING_BASE = 10.0  # [mm] length of a spring at equilibrium


def _tangent(n):
    return np.array([n[1], -n[0]])


def _tip(contact: Contact) -> str:
    if math.isinf(contact.finger_curvature) and contact.object_curvature == 0.0:
        return "p"
    if contact.finger_curvature == 0.0 and math.isinf(contact.object_curvature):
        return "f"
    raise ValueError("ConstraintModel takes pointed (K_A = inf, K_B = 0) or flat (K_A = 0, "
                     "K_B = inf) contacts; use ForceModel for finite curvatures, got "
                     f"K_A = {contact.finger_curvature}, K_B = {contact.object_curvature}")


def _check_grasp(grasp):
    if not isinstance(grasp, Grasp):
        raise ValueError(f"grasp must be a graspnb.Grasp, got {type(grasp).__name__}")
    if not grasp.in_equilibrium():
        raise ValueError("the preloads of grasp are not in equilibrium, so it has no rest "
                         "pose to perturb")


def _t(v):
    return (float(v[0]), float(v[1]))


class _Model:
    """Shared recording and bookkeeping; subclasses build the pymunk space."""

    dof: int
    settings: SimulationSettings

    def build_space(self, kick_sign: float):
        """A fresh pymunk space at rest plus a kick, and a function that reads the channels."""
        raise NotImplementedError

    def record(self, kick_sign: float = 1.0, steps: int | None = None) -> np.ndarray:
        """Run from rest plus a kick, and return the channels at every step.

        Returns
        -------
        numpy.ndarray, shape (n_steps + 1, n_channels)
            Object displacement x, y [mm] and rotation times ``ROTATION_SCALE``
            [mm], measured from the rest pose.
        """
        steps = self.settings.steps if steps is None else steps
        space, channels = self.build_space(kick_sign)
        step, dt, limit = space.step, self.settings.time_step, self.settings.growth_limit
        rest = channels()
        rows = [rest]
        # Plain Python in the loop: it runs at pymunk's own pace (see benchmarks/).
        for i in range(1, steps + 1):
            step(dt)
            row = channels()
            rows.append(row)
            if i % 50 == 0 and i >= 100:
                if max(abs(a - b) for a, b in zip(row, rest, strict=True)) > limit:
                    break
        return np.array(rows) - np.array(rest)

    def poses(self, steps: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Time [ms] and object pose ``(x [mm], y [mm], theta [rad])`` after a + kick."""
        record = self.record(+1.0, steps)
        time_ms = np.arange(len(record)) * self.settings.time_step
        return time_ms, np.c_[record[:, :2], record[:, 2] / ROTATION_SCALE]

    def slow_mode_eigenvalue(self) -> tuple[float, int]:
        """:math:`\\lambda` [1/ms²] of the slowest mode from ± kicked records, and steps used."""
        plus, minus = self.record(+1.0), self.record(-1.0)
        n = min(len(plus), len(minus))
        response = 0.5 * (plus[:n] - minus[:n])  # odd part: the linear response
        poles = matrix_pencil_poles(response, 2 * self.dof + self.settings.extra_poles)
        steps = len(plus) + len(minus) - 2
        if n <= self.settings.steps:  # cut short: a mode diverged fast
            return growing_mode_eigenvalue(poles, self.settings.time_step), steps
        return slow_mode_eigenvalue(poles, self.settings.time_step), steps

    def _object_body(self, space):
        s = self.settings
        body = pymunk.Body(s.object_mass, s.object_moment)
        body.center_of_gravity = _t(s.centre_of_mass)
        body.position = (0.0, 0.0)  # after the centre of gravity, which moves the origin
        space.add(body)
        return body

    def _kick(self, body, kick_sign):
        vx, vy, omega = (kick_sign * self.settings.kick * float(c)
                         for c in self.settings.kick_direction)
        body.velocity = (vx, vy)
        body.angular_velocity = omega


class ConstraintModel(_Model):
    """The paper's multibody model: constraints for rigid contacts, sprung sliders otherwise.

    Parameters
    ----------
    grasp : Grasp
        In equilibrium, with pointed or flat contacts.
    spring_in : {'finger', 'object'}
        Where the slider of each finite-stiffness contact sits (Fig. 5).
    settings : SimulationSettings
    """

    def __init__(self, grasp: Grasp, spring_in: str = "finger",
                 settings: SimulationSettings = SimulationSettings()):
        _check_grasp(grasp)
        if spring_in not in SPRING_PLACEMENTS:
            raise ValueError(f"spring_in must be 'finger' or 'object', got {spring_in!r}")
        if not isinstance(settings, SimulationSettings):
            raise ValueError("settings must be a SimulationSettings")
        self.tips = [_tip(c) for c in grasp.contacts]
        self.grasp, self.spring_in, self.settings = grasp, spring_in, settings
        rigid = sum(c.rigid for c in grasp.contacts)
        # Each rigid contact removes one DOF; a sprung slider adds and removes as many.
        self.dof = 3 - rigid
        if self.dof <= 0:
            raise NoDegreeOfFreedom(
                f"no degree of freedom: {rigid} rigid contacts fix the object, so its "
                "stability cannot be simulated (the paper's N/A, Table 2 row a)")

    def build_space(self, kick_sign):
        s = self.settings
        space = pymunk.Space()
        space.iterations = s.iterations
        static = space.static_body
        body = self._object_body(space)
        constraints = []
        for c, tip in zip(self.grasp.contacts, self.tips, strict=True):
            p, n = c.position, c.direction
            t = _tangent(n)
            face = (_t(p - _GROOVE * t), _t(p + _GROOVE * t))
            if c.rigid:
                if tip == "p":  # the fixed tip slides along the object's face
                    constraints.append(pymunk.GrooveJoint(body, static, *face, _t(p)))
                else:  # the object's vertex slides along the fixed finger
                    constraints.append(pymunk.GrooveJoint(static, body, *face, _t(p)))
                continue
            rest_length = _SPRING_BASE + c.preload / c.stiffness
            along = (_t(p - _GROOVE * n), _t(p + _GROOVE * n))
            local_face = (_t(-_GROOVE * t), _t(_GROOVE * t))
            if self.spring_in == "finger":  # slides along the finger, does not rotate
                slider = pymunk.Body(s.slider_mass, math.inf)
                slider.position = _t(p)
                constraints += [
                    pymunk.GrooveJoint(static, slider, *along, (0, 0)),
                    pymunk.DampedSpring(static, slider, _t(p - _SPRING_BASE * n), (0, 0),
                                        rest_length, c.stiffness, 0.0),
                    pymunk.GrooveJoint(body, slider, *face, (0, 0)) if tip == "p"
                    else pymunk.GrooveJoint(slider, body, *local_face, _t(p)),
                ]
            else:  # slides along the object's normal and turns with the object
                slider = pymunk.Body(s.slider_mass, s.slider_mass)
                slider.position = _t(p)
                constraints += [
                    pymunk.GrooveJoint(body, slider, *along, (0, 0)),
                    pymunk.GearJoint(body, slider, 0.0, 1.0),
                    pymunk.DampedSpring(body, slider, _t(p + _SPRING_BASE * n), (0, 0),
                                        rest_length, c.stiffness, 0.0),
                    pymunk.GrooveJoint(slider, static, *local_face, _t(p)) if tip == "p"
                    else pymunk.GrooveJoint(static, slider, *face, (0, 0)),
                ]
            space.add(slider)
        space.add(*constraints)
        self._kick(body, kick_sign)

        # The object's pose alone: every mode, the sliders' too, moves it, and
        # reading fewer bodies keeps the loop near pymunk's own speed.
        def channels():
            x, y = body.position
            return (x, y, ROTATION_SCALE * body.angle)

        return space, channels


class ForceModel(_Model):
    """One rigid body; the contact forces come from the contact potential every step.

    Parameters
    ----------
    grasp : Grasp
        In equilibrium, every contact with finite stiffness (any curvatures).
    settings : SimulationSettings
    """

    def __init__(self, grasp: Grasp, settings: SimulationSettings = SimulationSettings()):
        _check_grasp(grasp)
        rigid = [i for i, c in enumerate(grasp.contacts) if c.rigid]
        if rigid:
            raise ValueError(f"ForceModel needs finite stiffness; contacts {rigid} are rigid "
                             "(use ConstraintModel)")
        if not isinstance(settings, SimulationSettings):
            raise ValueError("settings must be a SimulationSettings")
        self.grasp, self.settings, self.dof = grasp, settings, 3

    def build_space(self, kick_sign):
        space = pymunk.Space()
        body = self._object_body(space)
        contacts = self.grasp.contacts

        def contact_forces(b, gravity, damping, dt):
            # Called after pymunk moved the body: forces from the new pose.
            pose = (*b.position, b.angle)
            fx = fy = moment = 0.0
            for c in contacts:
                cfx, cfy, cm = contact_generalized_force(c, pose)
                fx, fy, moment = fx + cfx, fy + cfy, moment + cm
            b.force = (0.0, 0.0)
            b.torque = 0.0
            b.apply_force_at_world_point((fx, fy), b.position)  # at the reference point
            b.torque += moment
            pymunk.Body.update_velocity(b, gravity, damping, dt)

        body.velocity_func = contact_forces
        self._kick(body, kick_sign)

        def channels():
            x, y = body.position
            return (x, y, ROTATION_SCALE * body.angle)

        return space, channels


def growth_ratio(model: _Model, steps: int) -> float:
    """Plain check without fitting: does the kicked response grow or stay bounded?

    Runs one long record and returns the peak rotation in its last tenth over
    the peak in its first half: about 1 or less for a bounded response, much
    more than 1 for a growing one.
    """
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 200:
        raise ValueError(f"steps must be an integer >= 200, got {steps!r}")
    _, poses = model.poses(steps)
    rotation = np.abs(poses[:, 2])
    if len(rotation) < steps + 1:
        return math.inf  # grew past the growth limit
    return float(rotation[-steps // 10:].max() / rotation[: steps // 2].max())


def fig1_model(shapes, k, preload, distance, spring_in="finger",
               settings: SimulationSettings = SimulationSettings()) -> ConstraintModel:
    """The constraint model of the Fig. 1 grasp (see :func:`graspnb.paper.fig1_grasp`)."""
    from .paper import fig1_grasp

    return ConstraintModel(fig1_grasp(shapes, k, preload, distance), spring_in, settings)


@dataclass(frozen=True)
class SimulatedThreshold:
    """r* found from simulated motion: stable for ``r <relation> r_star``."""

    r_star: float
    relation: str
    steps: int
    seconds: float
    evaluations: list = field(default_factory=list)  # (r, lambda) pairs, in order


def simulated_threshold(make_model: Callable[[float], _Model], bracket=(-100.0, 100.0),
                        xtol: float = 1e-8, max_evaluations: int = 30) -> SimulatedThreshold:
    """Find where the slow mode's eigenvalue crosses zero as r varies.

    Secant iteration kept inside a bracket that always holds the crossing;
    secant steps, not one interpolation, because :math:`\\lambda(r)` is curved
    (the sliders' inertia moves with r).

    Parameters
    ----------
    make_model : callable
        ``r [mm] -> ConstraintModel or ForceModel``.
    bracket : (float, float)  [mm]
        Must hold exactly one change of sign of the eigenvalue.
    xtol : float  [mm]
        Stop when a secant step moves r* by less than this.
    max_evaluations : int
    """
    lo = _validate.real(bracket[0], "bracket[0]")
    hi = _validate.real(bracket[1], "bracket[1]")
    if not lo < hi:
        raise ValueError(f"bracket must be (low, high) with low < high, got {bracket}")
    start = time.perf_counter()
    steps = 0
    history = []

    def lam(r):
        nonlocal steps
        value, used = make_model(r).slow_mode_eigenvalue()
        steps += used
        history.append((r, value))
        return value

    f_lo, f_hi = lam(lo), lam(hi)
    if np.sign(f_lo) == np.sign(f_hi):
        raise ValueError(f"the simulated eigenvalue has the same sign at both ends of bracket "
                         f"{bracket} ({f_lo:.3g}, {f_hi:.3g}); give a bracket around r*")
    # Secant steps from the two latest points, kept inside the bracket (bisect otherwise).
    (r_a, f_a), (r_b, f_b) = (lo, f_lo), (hi, f_hi)
    r = 0.5 * (lo + hi)
    while len(history) < max_evaluations:
        r_new = r_b - f_b * (r_b - r_a) / (f_b - f_a) if f_b != f_a else 0.5 * (lo + hi)
        if not lo < r_new < hi:
            r_new = 0.5 * (lo + hi)
        converged = abs(r_new - r) < xtol
        r = r_new
        if converged:
            break
        f = lam(r)
        if np.sign(f) == np.sign(f_lo):
            lo, f_lo = r, f
        else:
            hi, f_hi = r, f
        (r_a, f_a), (r_b, f_b) = (r_b, f_b), (r, f)
    relation = ">" if history[1][1] > 0 else "<"
    return SimulatedThreshold(float(r), relation, steps, time.perf_counter() - start, history)
