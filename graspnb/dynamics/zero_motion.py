r"""A motion of zero stiffness, simulated at finite size and read from its path alone.

Where :math:`\mathbf{K}_{tot}` has a zero direction the linear check has nothing to measure:
the slow mode's eigenvalue is zero. What decides is the motion at finite size, which
:mod:`graspnb.model.higher_order` predicts from the exact energy. Here a simulation that
never sees a stiffness, pymunk's own collision contacts in the plane
(:class:`~graspnb.dynamics.collision.CollisionModel`) and MuJoCo's in space
(:class:`~graspnb.dynamics.spatial.SpatialModel`), is kicked along the motion and its path
``s(t)`` (the pose projected on the motion, mm) is sorted into one of:

* ``'returns'``: it comes back through the rest pose and stays within ``bound`` (a stable
  motion). Its amplitude and half period are measured; a quartic well returns faster the
  larger the kick, a quadratic one at the same period.
* ``'drifts'``: it moves on at the speed it was given, neither pulled back nor pushed away
  (a neutral motion).
* ``'leaves'``: it runs past ``bound`` faster than it was kicked (unstable).
* ``'undecided'``: none of these within the record (say, a return slower than it).

The comparison with the model's prediction lives in :mod:`graspnb.studies.beyond_first_order`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .. import _validate
from ..model.spatial import COORDINATES
from .base import RunTooLong

#: A drift's speed may differ from the kick's by this fraction (contacts take a share).
DRIFT_TOLERANCE = 0.02
#: Leaving is faster than this times the kick's speed at the bound.
LEAVING_FACTOR = 1.5
#: Most steps one run may take (pymunk at about 1e5, MuJoCo at about 3e4 steps per second).
MAX_STEPS = 2_000_000

MOTIONS = ("returns", "drifts", "leaves", "undecided")


@dataclass(frozen=True)
class ZeroMotion:
    """A kicked motion's path, and what it did.

    Attributes
    ----------
    kind : {'returns', 'drifts', 'leaves', 'undecided'}
    speed : float  [mm/ms]
        The kick: the initial rate of s.
    amplitude : float  [mm]
        Largest ``|s|`` before the path left ``bound`` (all of it, if it never did).
    half_period : float  [ms]
        Time of the first return through s = 0 (nan if none).
    drift_speed : float  [mm/ms]
        Mean rate of s over the record's second half (or up to leaving).
    exit_speed : float  [mm/ms]
        Rate of s where it first passed ``bound`` (nan if it never did).
    time : numpy.ndarray  [ms]
    s : numpy.ndarray  [mm]
    """

    kind: str
    speed: float
    amplitude: float
    half_period: float
    drift_speed: float
    exit_speed: float
    time: np.ndarray
    s: np.ndarray


def _rate(time, s, where):
    i = int(np.clip(where, 1, len(s) - 1))
    return float((s[i] - s[i - 1]) / (time[i] - time[i - 1]))


def classify(time, s, speed: float, bound: float) -> ZeroMotion:
    """Sort a path ``s(t)`` kicked at ``speed`` (see the module docstring).

    Parameters
    ----------
    time : array of float, shape (n,)  [ms]
        Increasing, from the kick at 0; n >= 3.
    s : array of float, shape (n,)  [mm]
        From 0.
    speed : float  [mm/ms]
        The kick (nonzero); its sign is the side the motion starts to.
    bound : float  [mm]
        Beyond it the motion has left.
    """
    t = _validate.real_array(time, "time")
    x = _validate.real_array(s, "s")
    if t.ndim != 1 or x.shape != t.shape or t.size < 3:
        raise ValueError(f"time and s must be 1-d of one length >= 3, got shapes {t.shape} and "
                         f"{x.shape}")
    if not np.all(np.diff(t) > 0):
        raise ValueError("time must increase")
    v = _validate.real(speed, "speed")
    if v == 0.0:
        raise ValueError("speed must be nonzero (the kick)")
    b = _validate.real(bound, "bound", minimum=0.0, strict=True)
    outside = np.flatnonzero(np.abs(x) > b)
    end = int(outside[0]) if outside.size else t.size
    inside_t, inside_x = t[:end], x[:end]
    amplitude = float(np.abs(inside_x).max()) if end else 0.0
    # The first return through 0: a sign change against the kick's side, after leaving 0.
    back = np.flatnonzero(np.sign(v) * inside_x[1:] < 0.0)
    half = math.nan
    if back.size:
        j = int(back[0]) + 1
        x0, x1 = inside_x[j - 1], inside_x[j]
        half = float(inside_t[j - 1] + (inside_t[j] - inside_t[j - 1]) * x0 / (x0 - x1))
    lo = end // 2
    drift = (float(np.polyfit(inside_t[lo:], inside_x[lo:], 1)[0]) if end - lo >= 2
             else math.nan)
    exit_speed = _rate(t, x, end) if outside.size else math.nan
    if outside.size and abs(exit_speed) > LEAVING_FACTOR * abs(v):
        kind = "leaves"
    elif not outside.size and back.size:
        kind = "returns"
    elif abs(drift - v) <= DRIFT_TOLERANCE * abs(v) and not back.size:
        kind = "drifts"
    else:
        kind = "undecided"
    return ZeroMotion(kind, v, amplitude, half, drift, exit_speed, t, x)


def _direction(value, size, name="direction"):
    d = _validate.vector(value, name, size)
    if not np.any(d):
        raise ValueError(f"{name} must not be zero")
    return d


def _steps(duration, time_step):
    duration = _validate.real(duration, "duration", minimum=0.0, strict=True)
    steps = max(3, round(duration / time_step))
    if steps > MAX_STEPS:
        raise RunTooLong(f"duration {duration:g} ms is {steps} steps of {time_step:g} ms, "
                         f"more than {MAX_STEPS}; shorten it")
    return duration, steps


def planar_zero_motion(model, direction, speed: float, duration: float, bound: float,
                       every: int = 10) -> ZeroMotion:
    """Kick a pymunk collision model along a motion, and read what it does.

    Parameters
    ----------
    model : graspnb.dynamics.collision.CollisionModel
    direction : 3 floats  [mm, mm, rad]
        The motion about O, ``(x, y, theta)`` per unit s.
    speed : float  [mm/ms]
        The kick's rate of s.
    duration : float  [ms]
    bound : float  [mm]
        Of s: beyond it the motion has left.
    every : int
        Record every this many steps.

    Returns
    -------
    ZeroMotion
        ``s`` is the pose of O projected on ``direction``.
    """
    from .collision import CollisionModel

    if not isinstance(model, CollisionModel):
        raise ValueError(f"model must be a CollisionModel, got {type(model).__name__}")
    d = _direction(direction, 3)
    v = _validate.real(speed, "speed")
    duration, _ = _steps(duration, model.settings.time_step)
    # The run's velocity is the centre of mass's; the motion is about O.
    cx, cy = model.settings.centre_of_mass
    vx, vy, w = v * d
    run = model.run((vx - w * cy, vy + w * cx, w), duration, every=every)
    s = run.pose @ d / (d @ d)
    return classify(run.time, s, v, bound)


def spatial_zero_motion(grasp, shape, direction, speed: float, duration: float, bound: float,
                        settings=None) -> ZeroMotion:
    """Kick a MuJoCo scene along a motion, and read what it does.

    Parameters
    ----------
    grasp : graspnb.model.spatial.SpatialGraspArray
        One grasp, as for :class:`~graspnb.dynamics.spatial.SpatialModel`.
    shape : Ellipsoid or Box
    direction : 6 floats  [mm, rad]
        The twist about O, ``(v, omega)`` per unit s.
    speed : float  [mm/ms]
        The kick's rate of s (the part that would open or press a contact is taken out,
        as for every kick of the scene).
    duration : float  [ms]
    bound : float  [mm]
        Of s: beyond it the motion has left.
    settings : SpatialSettings, optional
        Its kick, kick direction, growth limit and record length are set here.

    Returns
    -------
    ZeroMotion
    """
    from .spatial import DEFAULT_SETTINGS, SpatialModel, SpatialSettings

    settings = DEFAULT_SETTINGS if settings is None else settings
    if not isinstance(settings, SpatialSettings):
        raise ValueError(f"settings must be a SpatialSettings, got {type(settings).__name__}")
    d = _direction(direction, 6)
    v = _validate.real(speed, "speed")
    if v == 0.0:
        raise ValueError("speed must be nonzero (the kick)")
    b = _validate.real(bound, "bound", minimum=0.0, strict=True)
    duration, steps = _steps(duration, settings.time_step)
    channel = np.r_[d[:3], settings.rotation_scale * d[3:]]  # the recorded coordinates
    scale = float(np.abs(channel).max())
    s = dataclasses.replace(settings, kick=abs(v) * scale, kick_direction=tuple(
        math.copysign(1.0, v) * channel / scale), steps=steps, growth_limit=4.0 * b * scale,
        coordinates=tuple(settings.coordinates), max_steps=max(settings.max_steps, 2 * steps))
    record = SpatialModel(grasp, shape, s).record(1.0)
    mask = np.isin(COORDINATES, s.coordinates)
    c = channel[mask]
    path = record @ c / (c @ c)
    return classify(np.arange(len(path)) * s.time_step, path, v, b)
