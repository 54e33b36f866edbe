r"""The MuJoCo check of spatial grasps, side by side with the model.

The dynamic check (:mod:`graspnb.dynamics.spatial`) never sees the verdict; this module
puts the two next to each other:

- :func:`model_eigenvalue`: the model's generalised eigenvalue, the smallest
  :math:`\lambda` of :math:`\mathbf{K}_{tot} v = \lambda \mathbf{M} v`, with
  :math:`\mathbf{M}` the inertia that the object's pose sees in the simulation (the
  object about O, plus each sprung slider, which follows its contact's compression);
- :func:`model_threshold`: where the verdict changes along a one-parameter family of
  spatial grasps, by the one search (:func:`graspnb.model.search.search`);
- :func:`compare_threshold`: the MuJoCo threshold from simulated motion alone, found
  blind (:func:`graspnb.dynamics.threshold.scanned_threshold` over a range from the
  geometry), beside the model's;
- :func:`families`: the one-parameter families the tests, the benchmark and chapter 10
  check.

Units: mm, g, ms, N.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..dynamics.spatial import Ellipsoid, SpatialModel, SpatialSettings, inertia_tensor
from ..dynamics.threshold import SimulatedThreshold, scanned_threshold
from ..model.search import Evaluation, NoSingleChange, search
from ..model.spatial import SpatialGraspArray
from ..model.stability import assess_many
from . import ellipsoids

_FIELDS = ("position", "direction", "finger_radii", "object_radii", "stiffness", "preload",
           "finger_axis", "object_axis")


def mass_matrix(grasp: SpatialGraspArray, settings: SpatialSettings) -> np.ndarray:
    """The inertia [g, g mm, g mm²] that the object's pose (about O) sees in the scene.

    The object (mass, inertia about its centre of mass, the centre's offset), plus each
    sprung slider: it moves by its contact's compression, the contact's constraint row
    times the motion (rigid fingers are fixed).
    """
    s = settings
    c = np.asarray(s.centre_of_mass, dtype=float)
    C = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    M = np.zeros((6, 6))
    M[:3, :3] = s.object_mass * np.eye(3)
    M[:3, 3:], M[3:, :3] = -s.object_mass * C, s.object_mass * C
    M[3:, 3:] = inertia_tensor(s.object_inertia) - s.object_mass * C @ C
    for row, rigid in zip(grasp.normal_rows()[0], grasp.rigid[0], strict=True):
        if not rigid:
            M += s.slider_mass * np.outer(row, row)
    return M


def model_eigenvalue(grasp: SpatialGraspArray, settings: SpatialSettings) -> float:
    """The smallest :math:`\\lambda` [1/ms²] of :math:`\\mathbf{K}_{tot} v = \\lambda\\mathbf{M}v`.

    Springs only (no rigid contact), one grasp in equilibrium.
    """
    K = grasp.stiffness_matrices()[0]
    L_inv = np.linalg.inv(np.linalg.cholesky(mass_matrix(grasp, settings)))
    A = L_inv @ K @ L_inv.T
    return float(np.linalg.eigvalsh(0.5 * (A + A.T))[0])


def _stack(grasps) -> SpatialGraspArray:
    first = grasps[0]
    return SpatialGraspArray(*(np.concatenate([getattr(g, f) for g in grasps]) for f in _FIELDS),
                             equilibrium_tolerance=first.equilibrium_tolerance)


def model_threshold(make_grasp: Callable[[float], SpatialGraspArray], bracket):
    """Where the verdict on ``make_grasp(r)`` changes in ``bracket``: the one change.

    Returns
    -------
    graspnb.model.search.Change
        ``value`` [the parameter's unit], ``uncertainty``, ``stable_above``.
    """
    def evaluate(_rows, x):
        x = np.asarray(x, dtype=float)
        verdicts = assess_many(_stack([make_grasp(float(v)) for v in x.ravel()]),
                               spectrum=False, higher_order=False)
        return Evaluation.from_verdicts(verdicts, shape=x.shape)

    lo, hi = bracket
    found = search(evaluate, (lo, hi), scale=0.5 * (hi - lo), samples=41, points=3)
    if len(found.changes) != 1:
        raise NoSingleChange(f"the verdict changes {len(found.changes)} times in {bracket}")
    return found.changes[0]


@dataclass(frozen=True)
class Comparison:
    """A threshold found by MuJoCo and by the model.

    Attributes
    ----------
    simulated : SimulatedThreshold
    model : float
        The model's value [the parameter's unit].
    error : float
        ``simulated.r_star - model``.
    """

    simulated: SimulatedThreshold
    model: float
    error: float


def compare_threshold(make, grid, model_bracket, settings: SpatialSettings | None = None,
                      ) -> Comparison:
    """MuJoCo's threshold found blind over ``grid``, then the model's (in ``model_bracket``).

    The simulation answers first (:func:`graspnb.dynamics.threshold.scanned_threshold`:
    a scan over ``grid``, a range from the geometry alone, then the closing of the
    bracket it finds); the model is searched afterwards, and only to compare.

    Parameters
    ----------
    make : callable
        ``r -> (grasp, shape)``: a :class:`~graspnb.model.spatial.SpatialGraspArray` of
        one grasp and its :class:`~graspnb.dynamics.spatial.Ellipsoid` or ``Box``.
    grid : array_like
        The scan (increasing).
    model_bracket : (float, float)
        Holds the model's one change (:func:`model_threshold`).
    settings : SpatialSettings, optional
    """
    settings = SpatialSettings() if settings is None else settings
    found = scanned_threshold(lambda r: SpatialModel(*make(r), settings), grid)
    model = model_threshold(lambda r: make(r)[0], model_bracket).value
    return Comparison(found, model, found.r_star - model)


# --- the families of the MuJoCo check: grasps, and where to scan them -------------------

#: The axis grasps' preloads [N]: +a, -a, +b, -b, +c, -c (pairs balance).
AXIS_PRELOAD = (1.0, 1.0, 1.5, 1.5, 1.5, 1.5)
#: Unequal finger springs [N/mm], in the order of the contacts.
UNEQUAL_SPRINGS = (10.0, 40.0, 20.0, 30.0, 15.0, 25.0)


def axis_pair_grasp(r, semi_axes=(20.0, 15.0, 12.0), pair=0, others=50.0, springs=20.0,
                    preload=AXIS_PRELOAD):
    """Six sphere tips at an ellipsoid's axis ends; the pair on axis ``pair`` of radius r.

    Returns ``(grasp, shape)``: a :class:`~graspnb.model.spatial.SpatialGraspArray` of one
    grasp and its :class:`~graspnb.dynamics.spatial.Ellipsoid` (axes along frame O's).
    """
    semi = np.asarray(semi_axes, dtype=float)
    points, _ = ellipsoids.axis_grasp(semi)
    radii = np.full(6, float(others))
    radii[2 * pair:2 * pair + 2] = r
    grasp = ellipsoids.ellipsoid_grasp(semi[None], np.eye(3)[None], np.zeros((1, 3)),
                                       points[None], radii[None],
                                       np.broadcast_to(np.asarray(springs, float), (6,))[None],
                                       np.asarray(preload, dtype=float)[None])
    return grasp, Ellipsoid(tuple(semi))


def antipodal_grasp_family(seed: int, semi_axes=(20.0, 15.0, 12.0), springs=UNEQUAL_SPRINGS,
                           preload: float = 2.0):
    """``r -> (grasp, shape)``: a random balanced grasp of a turned ellipsoid, every tip r.

    Three antipodal pairs (:func:`graspnb.studies.ellipsoids.antipodal_pairs`) of the
    ellipsoid turned by a random rotation, both drawn from ``numpy.random.default_rng(seed)``
    (the first grasp found); preloads ``preload`` times the balanced weights [N]. The
    contacts lie off the axes, so their normals miss the centre and the springs enter the
    threshold.
    """
    rng = np.random.default_rng(seed)
    semi = np.asarray(semi_axes, dtype=float)
    for _ in range(100):
        Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
        Q = Q * np.sign(np.diag(R))
        if np.linalg.det(Q) < 0:
            Q[:, 0] *= -1.0
        keep, points, weights = ellipsoids.antipodal_pairs(rng, semi[None], Q[None])
        if keep.size:
            break
    else:  # pragma: no cover
        raise RuntimeError(f"no antipodal grasp found from seed {seed}")
    shape = Ellipsoid(tuple(semi), Q)

    def make(r):
        grasp = ellipsoids.ellipsoid_grasp(semi[None], Q[None], np.zeros((1, 3)), points,
                                           np.full((1, 6), float(r)),
                                           np.asarray(springs, dtype=float)[None],
                                           preload * weights)
        return grasp, shape

    return make


def radius_grid(size: float, points: int = 13) -> np.ndarray:
    """A scan of tip radii from the object's size alone: ``size / 50`` to ``5 size``, log."""
    return np.geomspace(size / 50.0, 5.0 * size, points)


@dataclass(frozen=True)
class Family:
    """A one-parameter family of spatial grasps for the MuJoCo check.

    Attributes
    ----------
    make : callable
        ``r -> (grasp, shape)``.
    grid : numpy.ndarray
        Where the simulation scans (from the geometry alone, never from r*).
    model_bracket : (float, float)
        Where the model's one change is searched (afterwards).
    settings : SpatialSettings
    relation : {'>', '<'}
        The model's: stable for ``r <relation> r*``.
    unequal_springs : bool
    """

    make: Callable
    grid: np.ndarray
    model_bracket: tuple
    settings: SpatialSettings = SpatialSettings()
    relation: str = ">"
    unequal_springs: bool = False


#: Records of 320 ms (resolution 2.5e-5 1/ms^2): a second rotation lies near the slow one.
LONG_RECORDS = SpatialSettings(steps=16000)


def families() -> dict:
    """The families of the MuJoCo check (tests, benchmark, chapter 10), by name.

    Tip radii are scanned over :func:`radius_grid` of the largest semi-axis; the long
    semi-axis a over 1.02 to 3 times the middle one (a > b keeps it the long one).
    """
    semi = (20.0, 15.0, 12.0)
    grid = radius_grid(20.0)
    return {
        "long pair of (20, 15, 12)": Family(lambda r: axis_pair_grasp(r), grid, (0.5, 49.0)),
        "long pair of (25, 12, 10)": Family(
            lambda r: axis_pair_grasp(r, (25.0, 12.0, 10.0)), radius_grid(25.0), (0.5, 49.0)),
        "middle pair of (20, 15, 12)": Family(lambda r: axis_pair_grasp(r, pair=1), grid,
                                              (0.5, 49.0)),
        "short pair of (20, 15, 12)": Family(lambda r: axis_pair_grasp(r, pair=2), grid,
                                             (0.5, 49.0)),
        "long pair, preloads 0.7 and 1 N": Family(
            lambda r: axis_pair_grasp(r, preload=(0.7, 0.7, 1.0, 1.0, 1.0, 1.0)), grid,
            (0.5, 49.0), LONG_RECORDS),
        "long semi-axis, tips 8 mm": Family(
            lambda a: axis_pair_grasp(8.0, (a, 15.0, 12.0)), np.geomspace(15.3, 45.0, 13),
            (16.0, 30.0), LONG_RECORDS, "<"),
        "long pair, unequal springs": Family(
            lambda r: axis_pair_grasp(r, springs=UNEQUAL_SPRINGS), grid, (0.5, 49.0),
            unequal_springs=True),
        # Contacts off the axes: r* moves with the springs (equal ones at 20 N/mm: 9.320,
        # 32.94, 14.83 and 18.22 mm).
        "turned (20, 15, 12), seed 21, unequal springs": Family(
            antipodal_grasp_family(21, semi), grid, (2.0, 40.0), unequal_springs=True),
        "turned (20, 15, 12), seed 14, unequal springs": Family(
            antipodal_grasp_family(14, semi), grid, (5.0, 60.0), unequal_springs=True),
        "turned (40, 30, 20), seed 0, unequal springs": Family(
            antipodal_grasp_family(0, (40.0, 30.0, 20.0)), radius_grid(40.0), (4.0, 60.0),
            unequal_springs=True),
        "turned (40, 30, 20), seed 35, unequal springs": Family(
            antipodal_grasp_family(35, (40.0, 30.0, 20.0)), radius_grid(40.0), (4.0, 60.0),
            unequal_springs=True),
    }
