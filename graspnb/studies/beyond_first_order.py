r"""The cases first order leaves open: decided beyond it, and shown in motion.

Each :class:`Case` is a grasp whose stiffness matrix has a zero direction or an unloaded
contact, the verdict on it (:func:`graspnb.assess_stability`, which decides beyond second
order), and a simulation along that motion that never sees a stiffness
(:mod:`graspnb.dynamics.zero_motion`: pymunk's own contacts in the plane, MuJoCo's in
space). The verdict names the motion the simulation should show:

============================  ====================================================
verdict                       motion after a kick along the zero direction
============================  ====================================================
stable at fourth order        returns, faster the larger the kick (half period
                              :math:`\propto 1/\sqrt{\text{kick}}`)
stable (unloaded contacts)    returns, at one period whatever the kick
immobilised at second order   returns (rigid contacts held by their curvature)
neutral (symmetry)            drifts at the speed it was given
unstable                      leaves, faster than it was kicked
============================  ====================================================

For a fourth-order minimum the model also gives the size: with :math:`E = c_4 s^4` and
:math:`m` the inertia along the motion, a kick of rate :math:`v` swings to
:math:`A = (m v^2 / 2c_4)^{1/4}` and first returns after :math:`T/2 = 2 \sqrt{m/2c_4}\,
\beta / A`, :math:`\beta = \int_0^1 (1 - u^4)^{-1/2} du`
(:func:`quartic_return`). The simulation measures both from its path alone.

Units: mm, ms, g (the scenes' masses), N.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate
from ..dynamics.base import SimulationSettings
from ..dynamics.collision import CollisionModel
from ..dynamics.spatial import Ellipsoid, SpatialSettings
from ..dynamics.zero_motion import ZeroMotion, planar_zero_motion, spatial_zero_motion
from ..model.grasp import Contact, Grasp
from ..model.stability import assess_stability
from . import ellipsoids, paper, spatial_check

#: :math:`\int_0^1 (1 - u^4)^{-1/2} du = \Gamma(1/4)^2 / (4\sqrt{2\pi})`.
BETA = math.gamma(0.25) ** 2 / (4.0 * math.sqrt(2.0 * math.pi))

#: The motion each verdict predicts after a kick along the zero direction.
PREDICTED_MOTION = {"stable at fourth order": "returns", "stable": "returns",
                    "immobilised at second order": "returns",
                    "neutral (symmetry)": "drifts", "unstable": "leaves"}


def quartic_return(quartic: float, mass: float, speed: float) -> tuple[float, float]:
    """Amplitude [mm] and half period [ms] of a kick in the well :math:`E = c_4 s^4`.

    Parameters
    ----------
    quartic : float  [N/mm^3]
        :math:`c_4 > 0`.
    mass : float  [g]
        Inertia along the motion (per mm of s, squared).
    speed : float  [mm/ms]
        The kick's rate of s.
    """
    c = _validate.real(quartic, "quartic", minimum=0.0, strict=True)
    m = _validate.real(mass, "mass", minimum=0.0, strict=True)
    v = abs(_validate.real(speed, "speed"))
    if v == 0.0:
        raise ValueError("speed must be nonzero (the kick)")
    amplitude = (m * v * v / (2.0 * c)) ** 0.25
    return amplitude, 2.0 * math.sqrt(m / (2.0 * c)) * BETA / amplitude


def planar_mass_matrix(grasp: Grasp, settings: SimulationSettings) -> np.ndarray:
    """The inertia [g, g mm, g mm²] that the pose about O sees in a collision model.

    The object (mass, moment about its centre of mass, the centre's offset), plus each
    sprung finger's slider, which follows its contact's compression.
    """
    cx, cy = settings.centre_of_mass
    m, i = settings.object_mass, settings.object_moment
    M = np.array([[m, 0.0, -m * cy], [0.0, m, m * cx],
                  [-m * cy, m * cx, i + m * (cx * cx + cy * cy)]])
    array = grasp.as_array()
    for row, rigid in zip(array.normal_rows()[0], array.rigid[0], strict=True):
        if not rigid:
            M += settings.slider_mass * np.outer(row, row)
    return M


@dataclass(frozen=True)
class Case:
    """One grasp that first order leaves open, with what to simulate.

    Attributes
    ----------
    name : str
    grasp : Grasp or SpatialGraspArray
    shape : Ellipsoid or None
        The MuJoCo object (space only).
    status : str
        The verdict beyond second order.
    reason : str
    motion : numpy.ndarray  [mm, rad per mm of s]
        The direction kicked: the decisive zero direction, or the symmetry.
    quartic : float  [N/mm^3]
        The reduced quartic coefficient (nan if fourth order does not decide).
    mass : float  [g]
        Inertia along ``motion`` in the scene.
    speeds : tuple of float  [mm/ms]
        The kicks, smallest first.
    duration : float  [ms]
    bound : float  [mm]
        Of s: beyond it the motion has left.
    decided_by : (str, float, str)
        What decides the verdict: the quantity (Markdown), its value, its unit.
    """

    name: str
    grasp: object
    shape: object
    status: str
    reason: str
    motion: np.ndarray
    quartic: float
    mass: float
    speeds: tuple
    duration: float
    bound: float
    decided_by: tuple = ("", math.nan, "")

    @property
    def dimension(self) -> int:
        return 2 if isinstance(self.grasp, Grasp) else 3

    @property
    def predicted(self) -> str:
        """The motion the verdict predicts (:data:`PREDICTED_MOTION`)."""
        return PREDICTED_MOTION.get(self.status, "undecided")

    def simulate(self, speed: float) -> ZeroMotion:
        """The motion after a kick of ``speed`` [mm/ms] along ``motion``."""
        if self.dimension == 2:
            return planar_zero_motion(CollisionModel(self.grasp), self.motion, speed,
                                      self.duration, self.bound)
        return spatial_zero_motion(self.grasp, self.shape, self.motion, speed, self.duration,
                                   self.bound, SpatialSettings())


def _case(name, grasp, shape, speeds, duration, bound, motion=None):
    verdict = assess_stability(grasp)
    h = verdict.higher_order
    if motion is None:
        if h is not None and h.direction is not None:
            motion = h.direction
        elif h is not None and h.symmetric.size:
            motion = h.symmetric[:, 0]
        elif verdict.modes is not None and verdict.modes.size:
            motion = verdict.modes[:, 0]  # the first motion free at first order
        else:
            raise ValueError(f"{name}: the verdict names no motion; give one")
    motion = np.asarray(motion, dtype=float)
    if isinstance(grasp, Grasp):
        M = planar_mass_matrix(grasp, SimulationSettings())
    else:
        M = spatial_check.mass_matrix(grasp, SpatialSettings())
    quartic = h.quartic if h is not None and h.order == 4 else math.nan
    return Case(name, grasp, shape, verdict.status, verdict.reason, motion, float(quartic),
                float(motion @ M @ motion), tuple(speeds), duration, bound,
                _decided_by(verdict))


def _decided_by(verdict):
    h = verdict.higher_order
    if h is not None and h.order == 4:
        return "$c_4$", float(h.quartic), "N/mm³"
    if h is not None and h.order == 3:
        return "$\\lvert c_3 \\rvert$", abs(float(h.cubic)), "N/mm²"
    if verdict.status == "neutral (symmetry)":
        return "energy change along it", float(h.symmetry_residual), "N mm"
    if verdict.status == "immobilised at second order":
        return "curvature term", float(verdict.curvature), "N/mm"
    return "least stiffness, every piece", float(verdict.margin), "N/mm"


def agreement(case: Case, motions) -> float:
    """How closely the simulated motions bear out the verdict, one number per kind.

    Returns
    -------
    float
        A return at fourth order: the largest relative error of the amplitude and half
        period against :func:`quartic_return`. A return held by unloaded springs: the half
        periods' spread over the kicks, relative (0 for one period whatever the kick). One
        held by curvature: the largest amplitude over ``bound``. A drift: the largest
        relative error of its speed against the kick's. Leaving: the least exit speed over
        the kick's (above :data:`~graspnb.dynamics.zero_motion.LEAVING_FACTOR`).
    """
    motions = list(motions)
    if len(motions) != len(case.speeds) or not all(isinstance(z, ZeroMotion) for z in motions):
        raise ValueError("motions must be the ZeroMotion of each of the case's speeds")
    kind = case.predicted
    if kind == "returns" and case.quartic > 0:
        errors = []
        for v, z in zip(case.speeds, motions, strict=True):
            amplitude, half = quartic_return(case.quartic, case.mass, v)
            errors += [abs(z.amplitude / amplitude - 1.0), abs(z.half_period / half - 1.0)]
        return max(errors)
    if case.status == "immobilised at second order":
        return max(z.amplitude for z in motions) / case.bound
    if kind == "returns":
        halves = np.array([z.half_period for z in motions])
        return float(np.ptp(halves) / halves.mean())
    if kind == "drifts":
        return max(abs(z.drift_speed / v - 1.0) for v, z in zip(case.speeds, motions,
                                                                  strict=True))
    return min(abs(z.exit_speed / v) for v, z in zip(case.speeds, motions, strict=True))


def _fig1_at_threshold(shapes):
    values = {paper.k1: 30, paper.k2: 30, paper.k3: 30, paper.F_n0: 3}
    r_star = float(paper.fig1_threshold_symbolic(shapes)[1].subs(values))
    return paper.fig1_grasp(shapes, (30.0,) * 3, 3.0, r_star)


def _unloaded_pinch():
    """The pointed pinch with two unloaded pointed fingers on its faces above and below."""
    extra = [Contact((0.0, -10.0), (0.0, 1.0), math.inf, 0.0, 30.0, 0.0),
             Contact((0.0, 10.0), (0.0, -1.0), math.inf, 0.0, 30.0, 0.0)]
    return Grasp(list(paper.fig6_grasp("p").contacts) + extra)


def sphere_grasp(radius: float = 25.0, tip: float = 5.0, k: float = 30.0, preload: float = 3.0):
    """Six round tips of radius ``tip`` at the axis ends of a sphere [mm]: ``(grasp, shape)``."""
    R = np.full(3, float(radius))
    points, _ = ellipsoids.axis_grasp(R)
    grasp = ellipsoids.ellipsoid_grasp(R[None], np.eye(3)[None], np.zeros((1, 3)), points[None],
                                       np.full((1, 6), tip), np.full((1, 6), k),
                                       np.full((1, 6), preload))
    return grasp, Ellipsoid(tuple(R))


def rigid_ellipsoid(semi_axes=(30.0, 20.0, 12.0)):
    """Six rigid pointed fingers at an ellipsoid's axis ends, no preload: ``(grasp, shape)``.

    K is zero; first order leaves the three turns free, and the ellipsoid's curvature holds
    them (Rimon and Burdick's second-order test).
    """
    axes = np.asarray(semi_axes, dtype=float)
    points, _ = ellipsoids.axis_grasp(axes[None])
    grasp = ellipsoids.ellipsoid_grasp(axes[None], np.eye(3)[None], np.zeros((1, 3)), points,
                                       0.0, math.inf, 0.0)
    return grasp, Ellipsoid(tuple(axes))


def _spatial_at_threshold(name):
    family = spatial_check.families()[name]
    found = spatial_check.model_threshold(lambda r: family.make(r)[0], family.model_bracket)
    return family.make(found.value)


def planar_cases() -> dict:
    """The plane's cases, by name: the pinch, Fig. 1 at two thresholds, an unloaded pinch."""
    return {
        "Fig. 6 pointed pinch": _case("Fig. 6 pointed pinch", paper.fig6_grasp("p"), None,
                                      (0.01, 0.02), 200.0, 5.0),
        "ffp at its threshold": _case("ffp at its threshold", _fig1_at_threshold("ffp"), None,
                                      (0.005, 0.01, 0.02), 400.0, 5.0),
        "ppf at its threshold": _case("ppf at its threshold", _fig1_at_threshold("ppf"), None,
                                      (0.005, 0.02), 400.0, 5.0),
        # Zero preload: K has no zero direction; kicked along the slide the pinch leaves free.
        "pinch with two unloaded fingers": _case(
            "pinch with two unloaded fingers", _unloaded_pinch(), None, (0.01, 0.02), 20.0, 5.0,
            motion=(0.0, 1.0, 0.0)),
    }


def spatial_cases() -> dict:
    """The space's cases, by name: a sphere's turn, two ellipsoid grasps at thresholds, and a
    rigid ellipsoid grasp held by curvature."""
    long_pair, turned = "long pair of (20, 15, 12)", "turned (20, 15, 12), seed 21, unequal springs"
    return {
        "sphere": _case("sphere", *sphere_grasp(), (0.002, 0.004), 200.0, 5.0),
        "long pair at its threshold": _case("long pair at its threshold",
                                            *_spatial_at_threshold(long_pair),
                                            (0.002, 0.004, 0.008), 400.0, 1.0),
        "turned pair at its threshold": _case("turned pair at its threshold",
                                              *_spatial_at_threshold(turned), (0.002, 0.008),
                                              400.0, 1.0),
        # MuJoCo's contacts are soft: the curvature's hold is a finite barrier there (a kick
        # of 0.004 mm/ms about the long axis passes it), so the kicks are small.
        "rigid, unloaded, held by curvature": _case("rigid, unloaded, held by curvature",
                                                    *rigid_ellipsoid(), (0.001, 0.002), 200.0,
                                                    1.0),
    }
