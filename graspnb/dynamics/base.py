"""What every pymunk model of a grasp shares: settings, errors, recording, the slow mode.

A model (:class:`Model`) builds a pymunk space of the grasp at rest plus a kick; this
module records its motion and estimates the slow mode's eigenvalue from ± kicked records
(:mod:`graspnb.dynamics.identification`). The models are in
:mod:`graspnb.dynamics.simulation` (constraints and sprung sliders; potential forces),
:mod:`graspnb.dynamics.collision` (pymunk's own contacts) and
:mod:`graspnb.dynamics.sticking`; the search for r* over them in
:mod:`graspnb.dynamics.threshold`. Units mm, ms, g, N (1 g mm/ms² = 1 N).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from .. import _validate
from ..errors import NoAnswer
from ..model.grasp import Grasp
from .identification import (
    growing_mode_eigenvalue,
    matrix_pencil_poles,
    matrix_pencil_poles_and_halves,
    pair_eigenvalue,
    slow_mode_poles,
)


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
        models keep every groove joint exact (see
        :func:`graspnb.dynamics.simulation._partner_offset`).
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
    decimation : int
        The fit sees means over blocks of this many steps (1: every step), so that a
        record of many small steps (stiff springs) is fitted as one of ordinary length
        (:func:`slow_mode_from_records`).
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
    decimation: int = 1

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
        for name, low in (("steps", 200), ("iterations", 1), ("extra_poles", 0),
                          ("decimation", 1)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")


#: A faster setting for the unit tests (shorter records, same accuracy class).
FAST_SETTINGS = SimulationSettings(steps=2500)

ROTATION_SCALE = 30.0  # [mm] the rotation channel is theta times this, to match the others
#: Half-length [mm] of every groove and slider; motions stay far below it.
GROOVE = 20.0
#: Length [mm] of a finger spring at equilibrium.
SPRING_BASE = 10.0


def check_grasp(grasp):
    """ValueError unless ``grasp`` is a graspnb.Grasp in equilibrium (it needs a rest pose)."""
    if not isinstance(grasp, Grasp):
        raise ValueError(f"grasp must be a graspnb.Grasp, got {type(grasp).__name__}")
    if not grasp.in_equilibrium():
        raise ValueError("the preloads of grasp are not in equilibrium, so it has no rest "
                         "pose to perturb")


def as_pair(v):
    """A point as the float pair pymunk takes."""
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


class Model:
    """Shared recording and bookkeeping; subclasses build the pymunk space."""

    dof: int
    settings: SimulationSettings
    #: Set by ``build_space`` where the model knows where its fingers are: a function
    #: that returns each finger's position along its axis [mm] (see :meth:`poses`).
    _finger_reader = None
    #: Whether each spring sits on a slider in its finger, whose mass the spring also
    #: moves (:meth:`fastest_rate`); a model with such sliders sets it.
    sliders_in_fingers = False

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
            if self.sliders_in_fingers:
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
            in the object and the fingers of a
            :class:`~graspnb.dynamics.simulation.ForceModel` stay put.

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
        order = 2 * self.dof + s.extra_poles
        every = getattr(s, "decimation", 1)
        check_record_length(s.steps // every, s.time_step * every, s.settle, order)
        return slow_mode_from_records(self.record(+1.0), self.record(-1.0), s.steps,
                                      s.time_step, order, s.settle, s.growth_limit, every)

    def _object_body(self, space):
        s = self.settings
        body = pymunk.Body(s.object_mass, s.object_moment)
        body.center_of_gravity = as_pair(s.centre_of_mass)
        body.position = (0.0, 0.0)  # after the centre of gravity, which moves the origin
        space.add(body)
        return body

    @staticmethod
    def pose_channels(body):
        """The channels every model records: the object's pose alone (x, y [mm] and its
        rotation times ``ROTATION_SCALE``). Every mode, the sliders' too, moves it, and
        reading one body keeps the loop near pymunk's own speed."""
        def channels():
            x, y = body.position
            return (x, y, ROTATION_SCALE * body.angle)

        return channels

    def _kick(self, body, kick_sign):
        vx, vy, omega = (kick_sign * self.settings.kick * float(c)
                         for c in self.settings.kick_direction)
        body.velocity = (vx, vy)
        body.angular_velocity = omega



def check_record_length(steps: int, dt: float, settle: float, order: int):
    """RecordTooShort unless a record of ``steps`` holds a pencil of ``order`` after ``settle``."""
    skip = round(settle / dt)
    # The fitted window and its first half must each hold a pencil.
    needed = skip + 2 * max(100, 3 * order)
    if steps < needed:
        raise RecordTooShort(
            f"the record is too short: {steps} steps of {dt:g} ms span "
            f"{steps * dt:g} ms, but the fit leaves out the first {settle:g} ms "
            f"(settle) and needs {needed - skip} steps after it; use steps >= {needed} "
            "(or a larger time_step, below the stiffness limit)")


def _decimated(response, every: int):
    """Means over blocks of ``every`` samples: the same poles, to the power ``every``.

    A block mean is a linear filter, so each term :math:`c z^n` stays one, and keeping
    every ``every``-th sample turns z into :math:`z^{every}`. Its zeros sit exactly at
    the frequencies that would alias to z = 1, so fast modes do not pass for slow ones.
    """
    if every == 1:
        return response
    n = (len(response) // every) * every
    return response[:n].reshape(n // every, every, -1).mean(axis=1)


def slow_mode_from_records(plus, minus, steps: int, dt: float, order: int, settle: float,
                           growth_limit: float, decimation: int = 1) -> SlowMode:
    """The slow mode's eigenvalue from a + and a - kicked record (rows: samples).

    Shared by every model (pymunk's and MuJoCo's): the odd part of the two records is
    the linear response; a record shorter than ``steps + 1`` rows was cut short at
    ``growth_limit`` [mm] by a growing mode. ``order`` poles are fitted after
    ``settle`` [ms]; ``dt`` [ms] is the step. With ``decimation`` k > 1 the fit sees
    means over blocks of k steps (``_decimated``), so that a pencil spans k times
    longer; its poles are :math:`z^k`, and the slow pair's k-th roots (principal: slow
    poles turn by far less than pi/k per step) give the same identity.
    """
    skip = round(settle / dt)
    n = min(len(plus), len(minus))
    response = 0.5 * (plus[:n] - minus[:n])  # odd part: the linear response
    if decimation != 1:
        return _slow_mode_decimated(response[skip:], n <= steps, dt, order, decimation,
                                    len(plus) + len(minus) - 2)
    used = len(plus) + len(minus) - 2
    if n <= steps:  # cut short: a mode diverged fast, and dominates the record
        a, b, c = response[-3:, np.argmax(np.abs(response[-1]))]
        if a * b < 0.0 and b * c < 0.0 and abs(a) < abs(b) < abs(c):
            raise StepTooLarge(
                "the motion diverges through a mode that flips sign every step: "
                f"time_step {dt:g} ms is too large for the stiffness")
        try:  # fewer poles if the record is short: the growing mode dominates it
            poles = matrix_pencil_poles(response, min(order, max(2, n // 3)))
        except ValueError:
            raise RecordTooShort(
                f"the motion grew past growth_limit {growth_limit:g} mm within {n - 1} "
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
                f"{err}, although the motion grew past growth_limit {growth_limit:g} mm "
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



def _slow_mode_decimated(response, grew: bool, dt: float, order: int, every: int,
                         used: int) -> SlowMode:
    y = _decimated(response, every)
    if grew and len(y) < 2 * max(100, 3 * order):
        # Too short for the full fit: the growing mode dominates it, step by step.
        try:
            poles = matrix_pencil_poles(response, min(order, max(2, len(response) // 3)))
            value = growing_mode_eigenvalue(poles, dt)
        except ValueError:
            raise RecordTooShort(
                f"the motion grew past growth_limit within {len(response) - 1} steps, too "
                "few to fit; use a smaller kick") from None
        return SlowMode(value, 0.0, used, True)
    whole, *halves = matrix_pencil_poles_and_halves(y, order)
    if grew:
        # A mode grew past growth_limit: lambda < 0 for certain, and the growing pole is
        # the record's strongest; its decaying partner 1/z is too faint to pair. Fitting
        # artefacts are real poles farther from 1, so take the nearest.
        def growing(poles):
            real = poles[np.abs(poles.imag) < 1e-9 * np.abs(poles)].real
            real = real[real > 1.0]
            if real.size == 0:
                raise ValueError("no growing pole")
            zg = float(np.min(real)) ** (1.0 / every)
            return (1.0 - zg) * (1.0 - 1.0 / zg) / dt**2
        try:
            return SlowMode(growing(whole), 0.0, used, True)
        except ValueError:
            pass
    try:
        w1, w2 = slow_mode_poles(whole, reciprocal=True)
    except ValueError as err:
        raise RecordTooShort(
            f"{err}: the record does not show the slow mode of a conservative system; "
            "it is too short (or coarse) to resolve it; use more steps") from None

    def value(a, b):
        return pair_eigenvalue(complex(a) ** (1.0 / every), complex(b) ** (1.0 / every), dt)

    lam = value(w1, w2)
    noise = 0.0
    for poles in halves:
        i = np.argmin(np.abs(poles - w1))
        v1, rest = poles[i], np.delete(poles, i)
        v2 = rest[np.argmin(np.abs(rest - w2))]
        noise = max(noise, abs(lam - value(v1, v2)))
    return SlowMode(lam, 0.0 if grew else noise, used, grew)


def degrees_of_freedom(grasp: Grasp) -> int:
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


def growth_ratio(model: Model, steps: int) -> float:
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
