r"""The dynamic check: pymunk models of a grasp, and r* from simulated motion alone.

Two models of the same grasp, in consistent units mm, ms, g, N
(1 g mm/ms² = 1 N):

* :class:`ConstraintModel` follows the paper's multibody model (Fig. 5). A
  rigid contact is a pymunk ``GrooveJoint``: a pointed tip slides in a groove
  along the object's face, an object vertex slides in a groove along a flat
  finger. A finite-stiffness contact is a ``DampedSpring`` (no damping) on a
  small slider body, which sits in the finger (it does not rotate) or in the
  object (a ``GearJoint`` turns it with the object). Rest lengths give the
  preload at equilibrium. pymunk's groove joint is exact only where the
  lever arms of its two bodies lie along or across the groove (see
  :func:`_partner_offset`); off that, it does work, and the grasp's
  stability would depend on its inertia. So a slider in the object has its
  centre of mass on its contact normal, and a groove on the object is held,
  when the object's lever arm is oblique, by a partner that cannot turn (a
  finger slider locked by a ``GearJoint``, or a finger welded to the ground)
  whose centre of mass and moment of inertia cancel the error.
* :class:`ForceModel` is one body whose contact forces are computed every
  step from the circle-overlap potential (:mod:`graspnb.model.potential`), the
  natural model for all-finite grasps and finite curvatures. Forces are
  evaluated in the body's velocity update, after pymunk has moved it, so the
  step is symplectic Euler (forces from the pose before ``step()`` would give
  forward Euler).

:func:`simulated_threshold` perturbs the equilibrium with ± symmetrised kicks,
fits the recorded motion with a matrix pencil and iterates on r until the slow
mode's eigenvalue is zero. Neither the estimator nor the models evaluate the
analytic stiffness or the paper's formulas.

Settings under which the simulation cannot give a trustworthy r* raise a
:class:`SimulationError` (a ``ValueError``) that names the cause: a time step
too large for the stiffness, a record too short to resolve the slow mode, no
r* in the bracket, or no convergence.
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pymunk

from .. import _validate
from ..errors import NoAnswer
from ..model.grasp import Contact, Grasp, tangent
from ..model.potential import contact_generalized_force
from .identification import (
    growing_mode_eigenvalue,
    matrix_pencil_poles,
    matrix_pencil_poles_and_halves,
    pair_eigenvalue,
    slow_mode_poles,
)

SPRING_PLACEMENTS = ("finger", "object")


class SimulationError(ValueError):
    """The simulation cannot give a trustworthy answer with these settings; the message says why."""


class NoDegreeOfFreedom(SimulationError, NoAnswer):
    """Every contact is rigid: the grasp cannot move, so nothing can be simulated."""


class StepTooLarge(SimulationError):
    """The time step is too large for the stiffness: symplectic Euler would diverge."""


class RecordTooShort(SimulationError):
    """The record cannot resolve the slow mode: its eigenvalue is not above its own noise."""


class ThresholdOutsideBracket(SimulationError, NoAnswer):
    """The slow mode's eigenvalue has the same sign at both ends of the bracket."""


class NotConverged(SimulationError, NoAnswer):
    """The search for r* used up ``max_evaluations`` before it converged."""


class RunTooLong(SimulationError):
    """The run would take more steps than allowed (``max_steps``); refused before it starts."""


#: Steps a simulated threshold may take in all (about 150,000 steps/s here: some minutes).
MAX_STEPS = 3e7
#: Steps per second of one simulation on this project's machine, for the estimate.
STEPS_PER_SECOND = 1.5e5


@dataclass(frozen=True)
class SimulationSettings:
    """Numerical settings shared by both models.

    Attributes
    ----------
    time_step : float  [ms]
    steps : int
        Length of one record (fewer if the response grows past ``growth_limit``).
    kick : float  [mm/ms]
        Size of the initial velocity perturbation. The fit sees the odd part
        of the response, so the kick's nonlinearity biases r* by terms in
        kick² (2e-9 mm at 1e-6 for an object with a tenth of the default
        moment of inertia).
    object_mass : float  [g]
    object_moment : float  [g mm²]
        About the centre of mass.
    centre_of_mass : (float, float)  [mm]
        In the object frame, which coincides with O at rest. Anywhere: the
        models keep every groove joint exact (see :func:`_partner_offset`).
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
        Poles fitted beyond two per DOF, for what is left of the start-up
        transient (see ``settle``) and for sliders' modes.
    settle : float  [ms]
        Start of the record that the fit leaves out. The kick does not satisfy
        the constraints; pymunk's solver projects it over the first steps
        (warm-started impulses carry part of it into the next) and removes the
        drift this leaves at its ``error_bias`` rate, which pymunk counts per
        unit of time: (1 - 0.1)^60 ≈ 0.0018 per ms. After 3 ms that transient
        is below 1e-8 of its start. Fitted with the rest, it biases the slow
        mode's eigenvalue, by up to 1e-7 mm in r* with the centre of mass off O.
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
    settle: float = 3.0

    def __post_init__(self):
        for name in ("time_step", "kick", "object_mass", "object_moment", "slider_mass",
                     "growth_limit"):
            _validate.real(getattr(self, name), name, minimum=0.0, strict=True)
        _validate.vector2(self.centre_of_mass, "centre_of_mass")
        direction = np.asarray(self.kick_direction, dtype=float)
        if direction.shape != (3,) or not np.all(np.isfinite(direction)) or not direction.any():
            raise ValueError("kick_direction must be 3 finite numbers, not all zero, got "
                             f"{self.kick_direction!r}")
        _validate.real(self.settle, "settle", minimum=0.0)
        for name, low in (("steps", 200), ("iterations", 1), ("extra_poles", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")


#: A faster setting for the unit tests (shorter records, same accuracy class).
FAST_SETTINGS = SimulationSettings(steps=2500)

ROTATION_SCALE = 30.0  # [mm] the rotation channel is theta times this, to match the others
_GROOVE = 20.0  # [mm] half-length of every groove; motions stay far below it
_SPRING_BASE = 10.0  # [mm] length of a spring at equilibrium
_WELDED_MASS = 1e6  # a welded finger's mass over the object's: the solver barely moves it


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


@dataclass(frozen=True)
class SlowMode:
    r"""The slow mode's eigenvalue estimated from one pair of ± kicked records.

    Attributes
    ----------
    eigenvalue : float  [1/ms²]
        :math:`\lambda`, stiffness over inertia: positive if stable.
    noise : float  [1/ms²]
        How far the estimate moves when only one half of the fitted window is
        used (the larger of the two): of the size of its error, not a strict
        bound. 0 for a record that grew past ``growth_limit``, whose sign is
        certain.
    steps : int
        Steps simulated for both records.
    grew : bool
        True if a record was cut short because a mode grew.
    """

    eigenvalue: float
    noise: float
    steps: int
    grew: bool


class _Model:
    """Shared recording and bookkeeping; subclasses build the pymunk space."""

    dof: int
    settings: SimulationSettings
    #: Set by ``build_space`` where the model knows where its fingers are: a function
    #: that returns each finger's position along its axis [mm] (see :meth:`poses`).
    _finger_reader = None

    def build_space(self, kick_sign: float):
        """A fresh pymunk space at rest plus a kick, and a function that reads the channels."""
        raise NotImplementedError

    def fastest_rate(self) -> float:
        r"""Upper bound [rad/ms] on the angular frequency of the springs' modes.

        :math:`\omega_{max}^2 \le \sum_i k_i a_i`, the trace of the springs'
        stiffness over the inertia, with :math:`a_i = 1/m + ((p_i - c) \times
        n_i)^2 / J` the inverse effective mass of the object at contact i along
        its normal (a slider in the finger moves with it and adds its mass).
        Constraints only lower the frequencies; the preloads' small geometric
        terms are left out (a record that diverges anyway is caught as well).
        """
        s = self.settings
        rate = 0.0
        for c in self.grasp.contacts:
            if c.rigid:
                continue
            (rx, ry), (nx, ny) = c.position - np.asarray(s.centre_of_mass), c.direction
            arm = float(rx * ny - ry * nx)  # moment arm of the normal about the centre of mass
            a = 1.0 / s.object_mass + arm**2 / s.object_moment
            if getattr(self, "spring_in", None) == "finger":
                a = a / (1.0 + s.slider_mass * a)
            rate += c.stiffness * a
        return math.sqrt(rate)

    def _check_time_step(self):
        # Symplectic Euler is stable for omega * dt < 2 (pymunk's step is one).
        omega, dt = self.fastest_rate(), self.settings.time_step
        if omega * dt >= 2.0:
            raise StepTooLarge(
                f"time_step {dt:g} ms is too large for the stiffness: the springs' fastest mode "
                f"(k/m of the springs, sliders and the object on the springs) has omega up to "
                f"{omega:.4g} rad/ms, and the step is stable only for omega * time_step < 2; "
                f"use time_step < {2.0 / omega:.3g} ms")

    def record(self, kick_sign: float = 1.0, steps: int | None = None,
               fingers: list | None = None) -> np.ndarray:
        """Run from rest plus a kick, and return the channels at every step.

        Parameters
        ----------
        kick_sign : float
            Sign (and scale) of the kick.
        steps : int, optional
            Default ``settings.steps``.
        fingers : list, optional
            If given, each finger's offset along the direction it pushes is
            appended to it at every step (see :meth:`poses`); the default
            loop reads the object alone.

        Returns
        -------
        numpy.ndarray, shape (n_steps + 1, n_channels)
            Object displacement x, y [mm] and rotation times ``ROTATION_SCALE``
            [mm], measured from the rest pose. Fewer rows than ``steps + 1`` if
            the motion grew past ``growth_limit``.

        Raises
        ------
        StepTooLarge
            If the motion became infinite or NaN.
        """
        steps = self.settings.steps if steps is None else steps
        self._finger_reader = None  # set by build_space where the model can read its fingers
        space, channels = self.build_space(kick_sign)
        if fingers is not None:
            read_fingers = self._finger_reader
            if read_fingers is None:
                raise ValueError(f"{type(self).__name__} does not record its fingers' offsets")
            read_object = channels

            def channels():  # the object's channels, and the fingers' on the side
                fingers.append(read_fingers())
                return read_object()
        step, dt, limit = space.step, self.settings.time_step, self.settings.growth_limit
        # Look for growth every 0.5 ms (at most every 50 steps, which keeps the loop fast).
        every = max(1, min(50, round(0.5 / dt)))
        rest = channels()
        rows = [rest]
        # Plain Python in the loop: it runs at pymunk's own pace (see benchmarks/).
        for i in range(1, steps + 1):
            step(dt)
            row = channels()
            rows.append(row)
            if i % every == 0:
                if not max(abs(a - b) for a, b in zip(row, rest, strict=True)) <= limit:
                    break  # also for NaN
        record = np.array(rows) - np.array(rest)
        if not np.all(np.isfinite(record)):
            raise StepTooLarge(f"the simulated motion became infinite or NaN: time_step "
                               f"{dt:g} ms is too large for the stiffness")
        return record

    def poses(self, steps: int | None = None, fingers: bool = False):
        """Time [ms] and object pose after a + kick; with ``fingers``, the fingers' offsets too.

        Parameters
        ----------
        steps : int, optional
            Default ``settings.steps``.
        fingers : bool
            Also return each finger's motion along the direction it pushes
            (positive: towards the object), for drawing the grasp as it moves
            (:func:`graspnb.plotting.grasp_animation`). A sprung slider in the
            finger moves; a rigid contact's finger, a finger whose spring sits
            in the object and the fingers of a :class:`ForceModel` stay put.

        Returns
        -------
        time_ms : numpy.ndarray, shape (n,)  [ms]
        pose : numpy.ndarray, shape (n, 3)
            ``(x [mm], y [mm], theta [rad])`` about the rest pose.
        offsets : numpy.ndarray, shape (n, n_contacts)  [mm]
            Only with ``fingers``; measured from the rest pose.

        Raises
        ------
        ValueError
            With ``fingers`` for a model that does not say where its fingers are.
        """
        if not isinstance(fingers, bool):
            raise ValueError(f"fingers must be True or False, got {fingers!r}")
        offsets = [] if fingers else None
        record = self.record(+1.0, steps, offsets)
        time_ms = np.arange(len(record)) * self.settings.time_step
        pose = np.c_[record[:, :2], record[:, 2] / ROTATION_SCALE]
        if not fingers:
            return time_ms, pose
        offsets = np.array(offsets[: len(record)])
        return time_ms, pose, offsets - offsets[0]

    def slow_mode_eigenvalue(self) -> tuple[float, int]:
        r""":math:`\lambda` [1/ms²] of the slowest mode from ± kicked records, and steps used."""
        found = self.slow_mode_estimate()
        return found.eigenvalue, found.steps

    def slow_mode_estimate(self) -> SlowMode:
        """The slow mode's eigenvalue, with its noise, from ± kicked records.

        Raises
        ------
        RecordTooShort
            If the records are too short for the fit after ``settle``.
        StepTooLarge
            If the motion diverges through a mode that flips sign every step.
        """
        s = self.settings
        dt, order = s.time_step, 2 * self.dof + s.extra_poles
        skip = round(s.settle / dt)
        # The fitted window and its first half must each hold a pencil.
        needed = skip + 2 * max(100, 3 * order)
        if s.steps < needed:
            raise RecordTooShort(
                f"the record is too short: {s.steps} steps of {dt:g} ms span "
                f"{s.steps * dt:g} ms, but the fit leaves out the first {s.settle:g} ms "
                f"(settle) and needs {needed - skip} steps after it; use steps >= {needed} "
                "(or a larger time_step, below the stiffness limit)")
        plus, minus = self.record(+1.0), self.record(-1.0)
        n = min(len(plus), len(minus))
        response = 0.5 * (plus[:n] - minus[:n])  # odd part: the linear response
        used = len(plus) + len(minus) - 2
        if n <= s.steps:  # cut short: a mode diverged fast, and dominates the record
            a, b, c = response[-3:, np.argmax(np.abs(response[-1]))]
            if a * b < 0.0 and b * c < 0.0 and abs(a) < abs(b) < abs(c):
                raise StepTooLarge(
                    "the motion diverges through a mode that flips sign every step: "
                    f"time_step {dt:g} ms is too large for the stiffness")
            try:  # fewer poles if the record is short: the growing mode dominates it
                poles = matrix_pencil_poles(response, min(order, max(2, n // 3)))
            except ValueError:
                raise RecordTooShort(
                    f"the motion grew past growth_limit {s.growth_limit:g} mm within {n - 1} "
                    "steps, too few to fit; use a larger growth_limit or a smaller kick or "
                    "time_step") from None
            z = poles[np.argmax(np.abs(poles))]
            if abs(z) > 1.0 and z.real < 0.0:
                raise StepTooLarge(
                    f"the motion diverges through a mode that flips sign every step (pole "
                    f"{z:.3g}): time_step {dt:g} ms is too large for the stiffness")
            try:
                value = growing_mode_eigenvalue(poles, dt)
            except ValueError as err:
                raise RecordTooShort(
                    f"{err}, although the motion grew past growth_limit {s.growth_limit:g} mm "
                    f"after {n - 1} steps: the kick times the record's duration is too close "
                    "to growth_limit; use a larger growth_limit or a smaller kick") from None
            return SlowMode(value, 0.0, used, True)
        whole, *halves = matrix_pencil_poles_and_halves(response[skip:], order)
        try:
            # A conservative system stepped by symplectic Euler: modes are pairs z, 1/z.
            z1, z2 = slow_mode_poles(whole, reciprocal=True)
        except ValueError as err:
            raise RecordTooShort(
                f"{err}: the record does not show the slow mode of a conservative system; "
                f"it is too short (or coarse) to resolve it; use more steps") from None
        value = pair_eigenvalue(z1, z2, dt)
        # The same pair fitted to each half of the window: how far it moves.
        noise = 0.0
        for poles in halves:
            i = np.argmin(np.abs(poles - z1))
            w1, rest = poles[i], np.delete(poles, i)
            w2 = rest[np.argmin(np.abs(rest - z2))]
            noise = max(noise, abs(value - pair_eigenvalue(w1, w2, dt)))
        return SlowMode(value, noise, used, False)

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


def _degrees_of_freedom(grasp: Grasp) -> int:
    """The object's DOF in a model with exact constraints; NoDegreeOfFreedom if none.

    Each rigid contact removes one DOF (to first order three meeting normals leave
    one; see the book's dof-counting section), and a sprung slider adds and removes
    as many.
    """
    rigid = sum(c.rigid for c in grasp.contacts)
    if rigid >= 3:
        raise NoDegreeOfFreedom(
            f"no degree of freedom: {rigid} rigid contacts fix the object, so its "
            "stability cannot be simulated (the paper's N/A, Table 2 row a)")
    return 3 - rigid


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
        self.dof = _degrees_of_freedom(grasp)
        self._check_time_step()

    def build_space(self, kick_sign):
        s = self.settings
        space = pymunk.Space()
        space.iterations = s.iterations
        static = space.static_body
        body = self._object_body(space)
        com = np.asarray(s.centre_of_mass, dtype=float)  # object frame = world frame at rest
        parts, fingers = [], []  # fingers: (the body that carries the finger or None, n)
        for c, tip in zip(self.grasp.contacts, self.tips, strict=True):
            p, n = c.position, c.direction
            t = tangent(n)
            if self.spring_in == "object" and not c.rigid:
                parts += self._object_slider(body, static, c, tip, p, n, t, com)
                fingers.append((None, n))
                continue
            # The contact groove joins the object to a partner that cannot
            # turn: the ground, a finger slider, or (to fix the groove's
            # effective mass, see _partner_offset) a finger welded to the ground.
            offset = _partner_offset(p - com, n, t)
            centre = p - offset  # the partner's centre of mass, world frame
            if c.rigid and not offset.any():
                partner = static
                anchor = _t(p)
                fingers.append((None, n))
            else:
                mass = s.slider_mass if not c.rigid else _WELDED_MASS * s.object_mass
                partner = pymunk.Body(mass, s.object_moment if offset.any() else math.inf)
                partner.position = _t(centre)
                anchor = _t(offset)
                parts.append(partner)
                fingers.append((None if c.rigid else partner, n))
                if offset.any():  # it may not turn, whatever its moment of inertia
                    parts.append(pymunk.GearJoint(static, partner, 0.0, 1.0))
                if c.rigid:
                    parts.append(pymunk.PivotJoint(static, partner, _t(centre), (0.0, 0.0)))
                else:  # slides along the finger's axis on its spring
                    parts += [
                        pymunk.GrooveJoint(static, partner, _t(centre - _GROOVE * n),
                                           _t(centre + _GROOVE * n), (0.0, 0.0)),
                        pymunk.DampedSpring(static, partner, _t(centre - _SPRING_BASE * n),
                                            (0.0, 0.0), _SPRING_BASE + c.preload / c.stiffness,
                                            c.stiffness, 0.0),
                    ]
            if tip == "p":  # the finger's tip slides along the object's face
                parts.append(pymunk.GrooveJoint(body, partner, _t(p - _GROOVE * t),
                                                _t(p + _GROOVE * t), anchor))
            else:  # the object's vertex slides along the finger's flat face
                local = np.asarray(anchor)  # the vertex in the partner's frame
                parts.append(pymunk.GrooveJoint(partner, body, _t(local - _GROOVE * t),
                                                _t(local + _GROOVE * t), _t(p)))
        space.add(*parts)
        self._kick(body, kick_sign)

        # The object's pose alone: every mode, the sliders' too, moves it, and
        # reading fewer bodies keeps the loop near pymunk's own speed.
        def channels():
            x, y = body.position
            return (x, y, ROTATION_SCALE * body.angle)

        def finger_offsets():
            # A finger's position along its axis; 0 where it is fixed (or its spring
            # sits in the object).
            return tuple(0.0 if f is None else (f.position[0] * n[0] + f.position[1] * n[1])
                         for f, n in fingers)

        self._finger_reader = finger_offsets
        return space, channels

    def _object_slider(self, body, static, c, tip, p, n, t, com):
        """A slider in the object: it slides along the object's normal and turns with it.

        Its centre of mass lies on the normal line, at the foot of the
        object's centre of mass. Then every lever arm of its grooves lies
        along or across the groove, where pymunk's groove joint is exact
        (see :func:`_partner_offset`): the object's (across, in the groove
        along the normal) and the slider's own (along its axis). Its moment
        of inertia, ``slider_mass`` times 1 mm², adds to the object's.
        """
        s = self.settings
        foot = p + float(np.dot(com - p, n)) * n
        tip_point = p - foot  # the slider's contact point, in its own frame
        reach = abs(float(np.dot(tip_point, n))) + _GROOVE
        slider = pymunk.Body(s.slider_mass, s.slider_mass)
        slider.position = _t(foot)
        parts = [
            slider,
            pymunk.GrooveJoint(body, slider, _t(p - reach * n), _t(p + reach * n), (0.0, 0.0)),
            pymunk.GearJoint(body, slider, 0.0, 1.0),
            pymunk.DampedSpring(body, slider, _t(p + _SPRING_BASE * n), _t(tip_point),
                                _SPRING_BASE + c.preload / c.stiffness, c.stiffness, 0.0),
        ]
        if tip == "p":  # the fixed tip slides along the slider's face
            parts.append(pymunk.GrooveJoint(slider, static, _t(tip_point - _GROOVE * t),
                                            _t(tip_point + _GROOVE * t), _t(p)))
        else:  # the slider's vertex slides along the fixed flat finger
            parts.append(pymunk.GrooveJoint(static, slider, _t(p - _GROOVE * t),
                                            _t(p + _GROOVE * t), _t(tip_point)))
        return parts


def _partner_offset(lever, n, t, stretch: float = 3.0) -> np.ndarray:
    r"""Where a contact groove's partner body has its centre of mass, relative to the contact.

    pymunk's ``GrooveJoint`` computes the impulse that would stop all
    relative motion of its two points (a pivot's) and keeps only its
    component along the groove's normal ``n``. That is the constraint
    impulse only if ``n`` is a principal direction of the joint's effective
    mass :math:`\sum_b m_b^{-1} I + I_b^{-1} r_b^\perp r_b^{\perp T}`: if a
    lever arm :math:`r_b` is neither along nor across the groove, sliding
    leaks into the normal direction and the joint does work (the grasp
    flutters or is damped, depending on where the centre of mass is). The
    object's lever :math:`r = a n + b t` is fixed by its centre of mass; a
    partner that cannot turn (welded or gear-locked) has a free moment of
    inertia (set equal to the object's) and a free centre of mass, placed at
    ``-offset`` from the contact with
    :math:`\rho = -s a\, n + (b / s)\, t` (``s = stretch``), which cancels
    the object's cross term, :math:`\rho_n \rho_t = -a b`. The short
    :math:`\rho_t` keeps the partner's own share of the normal effective
    mass, and so the solver passes it costs, small (:math:`1/s^2`).

    Returns
    -------
    numpy.ndarray, shape (2,)  [mm]
        Zero when the object's lever is already along or across the groove.
    """
    a, b = float(np.dot(lever, n)), float(np.dot(lever, t))
    if abs(a * b) <= 1e-12 * float(np.dot(lever, lever)):
        return np.zeros(2)
    return -(a * stretch) * n + (b / stretch) * t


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
        self._check_time_step()

    def _wrench(self, x, y, theta):
        """Net contact force [N] and moment [N mm] on the object at a pose."""
        fx = fy = moment = 0.0
        for c in self.grasp.contacts:
            cfx, cfy, cm = contact_generalized_force(c, (x, y, theta))
            fx, fy, moment = fx + cfx, fy + cfy, moment + cm
        return fx, fy, moment

    def build_space(self, kick_sign):
        space = pymunk.Space()
        body = self._object_body(space)
        wrench = self._wrench

        def contact_forces(b, gravity, damping, dt):
            # Called after pymunk moved the body: forces from the new pose.
            x, y = b.position
            fx, fy, moment = wrench(x, y, b.angle)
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

        resting = (0.0,) * len(self.grasp)
        self._finger_reader = lambda: resting  # the potential's fingers are fixed in space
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


@dataclass(frozen=True)
class SimulatedThreshold:
    r"""r* found from simulated motion: stable for ``r <relation> r_star``.

    Attributes
    ----------
    r_star : float  [mm]
    relation : {'>', '<'}
    uncertainty : float  [mm]
        How far r* may be off: the larger of the last secant step and the
        eigenvalue's noise at the last r divided by the slope of
        :math:`\lambda(r)`. Never above the ``max_uncertainty`` asked for.
    steps : int
        Steps simulated in all.
    seconds : float
        Wall time.
    evaluations : list of (float, float, float)
        ``(r [mm], lambda [1/ms²], noise [1/ms²])`` in the order evaluated.
    """

    r_star: float
    relation: str
    uncertainty: float
    steps: int
    seconds: float
    evaluations: list = field(default_factory=list)


def _bracket(bracket) -> tuple[float, float]:
    if isinstance(bracket, (str, bytes)) or not hasattr(bracket, "__len__") or len(bracket) != 2:
        raise ValueError(f"bracket must be two numbers (low, high) [mm], got {bracket!r}")
    lo = _validate.real(bracket[0], "bracket[0]")
    hi = _validate.real(bracket[1], "bracket[1]")
    if not lo < hi:
        raise ValueError(f"bracket must be (low, high) with low < high, got {tuple(bracket)}")
    return lo, hi


def simulated_threshold(make_model: Callable[[float], _Model], bracket=(-100.0, 100.0),
                        xtol: float = 1e-8, max_evaluations: int = 30,
                        max_uncertainty: float = 1e-6,
                        max_steps: float = MAX_STEPS) -> SimulatedThreshold:
    r"""Find where the slow mode's eigenvalue crosses zero as r varies.

    Secant iteration kept inside a bracket that always holds the crossing;
    secant steps, not one interpolation, because :math:`\lambda(r)` is curved
    (the sliders' inertia moves with r). It stops when a step is shorter than
    ``xtol`` or when the eigenvalue is within twice its noise of zero, where
    further steps would only follow the noise.

    Parameters
    ----------
    make_model : callable
        ``r [mm] -> ConstraintModel or ForceModel``.
    bracket : (float, float)  [mm]
        Must hold exactly one change of sign of the eigenvalue.
    xtol : float  [mm]
        Stop when a secant step moves r* by less than this; > 0.
    max_evaluations : int
        At most this many eigenvalues (two records each), the bracket's ends
        included; at least 3.
    max_uncertainty : float  [mm]
        Refuse a result less certain than this (``inf`` accepts any).
    max_steps : float
        Refuse, before anything runs, a search whose ``max_evaluations`` would take
        more steps than this (two records of ``settings.steps`` each).

    Raises
    ------
    RunTooLong
        If the search could take more than ``max_steps`` steps.
    ThresholdOutsideBracket
        If the eigenvalue has the same sign at both ends of ``bracket``.
    RecordTooShort
        If an eigenvalue at an end of the bracket is not above its own noise,
        or if the noise leaves r* less certain than ``max_uncertainty``.
    NotConverged
        If ``max_evaluations`` run out first.
    StepTooLarge
        From the models, if the time step is too large for the stiffness.
    """
    if not callable(make_model):
        raise ValueError(f"make_model must be a callable r -> model, got {make_model!r}")
    lo, hi = _bracket(bracket)
    xtol = _validate.real(xtol, "xtol", minimum=0.0, strict=True)
    max_uncertainty = _validate.real(max_uncertainty, "max_uncertainty", minimum=0.0,
                                     strict=True, allow_inf=True)
    if (isinstance(max_evaluations, (bool, np.bool_))
            or not isinstance(max_evaluations, numbers.Integral) or max_evaluations < 3):
        raise ValueError("max_evaluations must be an integer >= 3 (both ends of the bracket "
                         f"and at least one step), got {max_evaluations!r}")
    max_steps = _validate.real(max_steps, "max_steps", minimum=0.0, strict=True, allow_inf=True)
    start = time.perf_counter()
    steps, settings = 0, None
    history = []
    first = make_model(lo)
    budget = 2.0 * first.settings.steps * max_evaluations
    if budget > max_steps:
        raise RunTooLong(
            f"the search could take {budget:.3g} steps ({max_evaluations} evaluations of two "
            f"records of {first.settings.steps} steps of {first.settings.time_step:g} ms), "
            f"about {budget / STEPS_PER_SECOND:.3g} s, more than max_steps = {max_steps:.3g}; "
            "use a larger time step or a shorter record")

    def lam(r):
        nonlocal steps, settings
        model = make_model(r)
        settings = model.settings
        found = model.slow_mode_estimate()
        steps += found.steps
        history.append((r, found.eigenvalue, found.noise))
        return found.eigenvalue, found.noise

    (f_lo, n_lo), (f_hi, n_hi) = lam(lo), lam(hi)
    for r, f, noise in ((lo, f_lo, n_lo), (hi, f_hi, n_hi)):
        if not abs(f) > 3.0 * noise:
            raise RecordTooShort(
                f"at r = {r:g} mm (an end of the bracket) the slow mode's eigenvalue "
                f"{f:.3g} 1/ms^2 is not above its own noise ({noise:.2g}): the record is too "
                "short (or coarse) to resolve the slow mode; use more steps, or move the "
                "bracket's end away from r*")
    if np.sign(f_lo) == np.sign(f_hi):
        raise ThresholdOutsideBracket(
            f"the simulated eigenvalue has the same sign at both ends of bracket {(lo, hi)} "
            f"({f_lo:.3g}, {f_hi:.3g} 1/ms^2): r* is outside it; give a bracket around r*")
    relation = ">" if f_hi > 0 else "<"
    # Secant steps from the two latest points, kept inside the bracket (bisect otherwise).
    (r_a, f_a), (r_b, f_b, n_b) = (lo, f_lo), (hi, f_hi, n_hi)
    r = 0.5 * (lo + hi)
    while True:
        r_new = r_b - f_b * (r_b - r_a) / (f_b - f_a) if f_b != f_a else 0.5 * (lo + hi)
        if not lo < r_new < hi:
            r_new = 0.5 * (lo + hi)
        moved = abs(r_new - r)
        if len(history) > 2 and (moved < xtol or abs(f_b) <= 2.0 * n_b):
            break
        if len(history) >= max_evaluations:
            window = (settings.steps - round(settings.settle / settings.time_step)) * \
                settings.time_step
            raise NotConverged(
                f"r* did not converge in {max_evaluations} evaluations (max_evaluations): the "
                f"last step moved it by {moved:.3g} mm > xtol = {xtol:g} mm; last r* estimate "
                f"{r_new:.10g} mm. Records too short to resolve the slow mode do this too "
                f"(these fit {window:g} ms each, after settle)")
        r = r_new
        f, noise = lam(r)
        if np.sign(f) == np.sign(f_lo):
            lo, f_lo = r, f
        else:
            hi, f_hi = r, f
        (r_a, f_a), (r_b, f_b, n_b) = (r_b, f_b), (r, f, noise)
    slope = abs((f_b - f_a) / (r_b - r_a))
    uncertainty = max(moved, n_b / slope if slope > 0 else math.inf)
    if not uncertainty <= max_uncertainty:
        raise RecordTooShort(
            f"r* = {r_new:.10g} mm is uncertain by {uncertainty:.2g} mm, more than "
            f"max_uncertainty = {max_uncertainty:g} mm: the slow mode's eigenvalue is known "
            f"only to +-{n_b:.2g} 1/ms^2 near r*; the record is too short (or coarse) to "
            "resolve it; use more steps")
    return SimulatedThreshold(float(r_new), relation, float(uncertainty), steps,
                              time.perf_counter() - start, history)
