r"""How often is a six-finger grasp of an ellipsoid stable, for pointed, round and flat tips?

The paper's claim (pointed tips are more likely to be stable) asked in space, on paired
grasps: every sampled geometry (an ellipsoid and six contact points) is held by each tip
shape in turn, at the same points, with the same springs and preloads, so the difference
between two tips is the tips' alone.

Sampling (:func:`sample_geometry`):

- semi-axes :math:`a \ge b \ge c` with :math:`a` = :data:`SIZE` and the ratios
  :math:`b/a`, :math:`c/b` log-uniform in [1/3, 1] (aspect up to 9), a uniform random
  orientation;
- six contacts in three antipodal pairs, at :math:`\pm\mathbf{p}` about the centre
  (:func:`graspnb.studies.ellipsoids.antipodal_pairs`): the balanced six-finger grasps
  the ellipsoid's symmetry gives in closed form;
- finger stiffnesses log-uniform in [10, 100] N/mm, independently per finger; preloads the
  pairs' balancing weights scaled so the largest is :data:`PRELOAD`.

Chunks of :data:`CHUNK` grasps run on worker processes (``graspnb.studies._chunks``);
the numbers depend on the seed and the sample size only.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .. import _validate
from ..model.stability import assess_many
from ._chunks import chunk_sizes, run_chunks, stream
from .ellipsoids import antipodal_pairs, ellipsoid_grasp
from .statistics import paired_difference, wilson_interval

#: The largest semi-axis [mm].
SIZE = 30.0
#: The largest preload of a grasp [N].
PRELOAD = 5.0
#: Tip shapes compared, by name: finger radius [mm] (0 pointed, inf flat).
TIPS = {"pointed": 0.0, "round 5 mm": 5.0, "flat": np.inf}
#: Grasps per chunk (one random stream and one batch of verdicts each).
CHUNK = 10_000
#: Seconds per grasp and tip on this project's 2-core machine (benchmarks/RESULTS.md),
#: for the estimate that refuses a run beyond :data:`MAX_SECONDS`.
SECONDS_PER_GRASP = 1.5e-5
#: The longest run allowed [s]; a longer estimate is refused up front.
MAX_SECONDS = 3600.0


@dataclass(frozen=True)
class Geometry:
    """Sampled ellipsoids and contacts (frame O at each ellipsoid's centre).

    Attributes
    ----------
    semi_axes : numpy.ndarray, shape (m, 3)  [mm]
    rotation : numpy.ndarray, shape (m, 3, 3)
    points : numpy.ndarray, shape (m, 6, 3)  [mm]
    stiffness : numpy.ndarray, shape (m, 6)  [N/mm]
    preload : numpy.ndarray, shape (m, 6)  [N]
    """

    semi_axes: np.ndarray
    rotation: np.ndarray
    points: np.ndarray
    stiffness: np.ndarray
    preload: np.ndarray

    def grasps(self, finger_radius) -> object:
        """The grasps with every finger's tip of this radius [mm] (a SpatialGraspArray)."""
        m = len(self.semi_axes)
        return ellipsoid_grasp(self.semi_axes, self.rotation, np.zeros((m, 3)), self.points,
                               finger_radius, self.stiffness, self.preload,
                               equilibrium_tolerance=1e-8)


def _draw(rng, m):
    ratios = np.exp(rng.uniform(np.log(1 / 3), 0.0, (m, 2)))
    axes = SIZE * np.stack([np.ones(m), ratios[:, 0], ratios[:, 0] * ratios[:, 1]], 1)
    Q, R = np.linalg.qr(rng.normal(size=(m, 3, 3)))
    Q = Q * np.sign(np.diagonal(R, axis1=1, axis2=2))[:, None, :]  # uniform (Haar)
    keep, points, weights = antipodal_pairs(rng, axes, Q)
    return axes[keep], Q[keep], points, weights


def sample_geometry(rng: np.random.Generator, samples: int) -> Geometry:
    """``samples`` geometries (see the module notes).

    About 16 % of the draws find no balanced third pair in a few tries; more are drawn
    until there are ``samples``.
    """
    samples = _validate.count(samples, "samples", minimum=1)
    parts, have = [], 0
    while have < samples:
        part = _draw(rng, int(1.25 * (samples - have)) + 8)
        parts.append(part)
        have += len(part[0])
    axes, Q, points, weights = (np.concatenate(p)[:samples] for p in zip(*parts, strict=True))
    k = np.exp(rng.uniform(np.log(10.0), np.log(100.0), (samples, 6)))
    return Geometry(axes, Q, points, k, PRELOAD * weights)


@dataclass(frozen=True)
class SpatialSurveyResult:
    """Fractions stable per tip, on the same geometries.

    Attributes
    ----------
    samples : int
        Geometries evaluated (each with every tip).
    stable : dict
        Tip name -> number of stable grasps.
    fraction, interval : dict
        Tip name -> fraction stable and its 95 % Wilson interval.
    paired : dict
        ``'pointed - flat'`` -> :func:`graspnb.studies.statistics.paired_difference`.
    seconds : float
        Wall time.
    """

    samples: int
    stable: dict
    fraction: dict
    interval: dict
    paired: dict
    seconds: float


def _chunk(size: int, seed_sequence, radii: tuple):
    geometry = sample_geometry(np.random.default_rng(seed_sequence), size)
    return [assess_many(geometry.grasps(r), spectrum=False).stable for r in radii]


def estimate_seconds(samples: int, tips: int = len(TIPS), workers: int = 1) -> float:
    """Estimated wall time of :func:`spatial_survey` [s]."""
    return SECONDS_PER_GRASP * samples * tips / max(1, min(workers, 2)) + 0.5


def spatial_survey(samples: int = 100_000, seed: int = 0, workers: int = 2,
                   tips: dict | None = None) -> SpatialSurveyResult:
    """Paired survey of six-finger ellipsoid grasps: each tip shape at the same points.

    Parameters
    ----------
    samples : int
        Geometries, each held by every tip.
    seed : int
    workers : int
        Processes (1 to 64).
    tips : dict, optional
        Name -> finger radius [mm]; default :data:`TIPS`.

    Returns
    -------
    SpatialSurveyResult
    """
    samples = _validate.count(samples, "samples", minimum=1)
    seed = _validate.count(seed, "seed")
    workers = _validate.count(workers, "workers", minimum=1, maximum=64)
    tips = dict(TIPS if tips is None else tips)
    if not tips:
        raise ValueError("tips must name at least one tip shape")
    estimate = estimate_seconds(samples, len(tips), workers)
    if estimate > MAX_SECONDS:
        raise ValueError(f"samples={samples} would take about {estimate:.3g} s "
                         f"(> {MAX_SECONDS:g} s allowed); at most about "
                         f"{int(MAX_SECONDS / estimate * samples):d} samples")
    start = time.perf_counter()
    radii = tuple(float(r) for r in tips.values())
    jobs = [(size, stream(seed, i), radii) for i, size in enumerate(chunk_sizes(samples, CHUNK))]
    parts = run_chunks(_chunk, jobs, workers)
    stable = {name: np.concatenate([p[j] for p in parts]) for j, name in enumerate(tips)}
    n = len(next(iter(stable.values())))
    counts = {name: int(s.sum()) for name, s in stable.items()}
    paired = {}
    if "pointed" in stable and "flat" in stable:
        paired["pointed - flat"] = paired_difference(stable["pointed"], stable["flat"])
    return SpatialSurveyResult(n, counts, {k: c / n for k, c in counts.items()},
                               {k: wilson_interval(c, n) for k, c in counts.items()}, paired,
                               time.perf_counter() - start)
