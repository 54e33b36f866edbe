r"""The paired survey: every tip shape at the same contact points of the same object.

The survey of :mod:`graspnb.studies.survey` puts every pointed tip on a face and every
flat finger on a vertex, so it compares a point on a face with a face on a point, and
with three contacts its answer is a theorem (chapter 7). Here the geometry is drawn
first, on objects with an exact boundary and curvature (:mod:`graspnb.studies.objects`),
and every tip shape is tried at the same points:

* **Where.** Contacts lie uniformly along the boundary (arc length); each finger
  pushes along the inward normal there. With three contacts the lines of action must
  meet: contacts 1 and 2 are drawn, and contact 3 uniformly among the boundary points
  whose normal passes through the point where theirs meet and with which all three
  preloads are positive (found on a grid of :data:`ROOT_GRID` points of the family's own
  parameter and refined, in closed form for polygons; two such points closer than the
  grid's step count as one). With more,
  the balancing preloads are drawn as in :func:`graspnb.studies.survey.sample_grasps`.
  Kept are geometries whose preloads are all positive and none below 1 % of the largest.
* **Stiffness.** As the survey's ``'uniform'`` distribution (indentation
  :math:`F_{n0}/k_n` log-uniform over 0.03 to 3 mm, :math:`k_t/k_n` log-uniform in
  [0.1, 1]), mean preload 3 N.
* **Tips.** Pointed (radius 0), round tips of radii :data:`TIP_RADII` [mm], and flat
  (``inf``), the same shape at every contact. Where a shape cannot touch a point as
  drawn (a flat finger on a straight face, a point on a sharp vertex), the geometry is
  counted as such for that shape, never dropped silently.

:func:`paired_survey` counts, per tip shape, the stable grasps among those it can
touch, and per pair of shapes the discordant grasps and the score interval of the
difference (:mod:`graspnb.studies.statistics`; its coverage over replicate surveys:
:mod:`graspnb.studies.coverage`). No significance test: chapter 7 proves that at the same
points a flatter tip is never the less stable one. Same seed, same
numbers, for any number of workers (chunks of :data:`CHUNK` geometries, each with its own
stream).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .. import _validate
from ..model.balance import lines_meet
from ..model.curvature import curvature_from_radius, inside_model
from ..model.friction import FRICTIONS, StickingGraspArray
from ..model.grasp import GraspArray
from ..model.stability import assess_variants
from ._chunks import chunk_sizes, run_chunks, stream
from .objects import FAMILIES, Objects, sample_objects
from .statistics import paired_difference, wilson_interval
from .survey import (
    DISTRIBUTIONS,
    MEAN_PRELOAD,
    null_space_preloads,
    sample_stiffness,
    three_force_preloads,
    usable_preloads,
)

#: Radii [mm] of the round tips tried between pointed (0) and flat (inf).
TIP_RADII = (1.0, 5.0, 20.0)
#: Points along the boundary on which contact 3's candidates are found.
ROOT_GRID = 64
#: Geometries per chunk (each chunk has its own random stream).
CHUNK = 20_000
#: Most candidates drawn at once (a fixed number: the draws, and so the geometries, then
#: depend only on the seed and the sample size).
MAX_BATCH = 40_000
#: A paired survey estimated to take longer than this [s] is refused before it starts.
MAX_SECONDS = 3600.0
#: Measured cost per geometry, contact and tip shape on one worker [s] (benchmarks/RESULTS.md).
SECONDS_PER_EVALUATION = 8e-6
#: Largest net preload wrench of a kept geometry, relative to its total preload (the
#: verdict's default equilibrium tolerance is 1e-9).
BALANCE = 1e-11
#: Sampling gives up (with the measured rate) below this share of usable candidates.
MIN_ACCEPTANCE = 1e-3
#: Bins of the contacts' curvature relative to the grasp's size (L / rho_B, median over
#: the contacts; L the contacts' RMS distance from their centroid).
CURVATURE_BINS = (0.0, 0.3, 0.6, 1.0, 1.5, 2.5, math.inf)

#: Object radius [mm] beyond which a contact counts as nearly straight: a flat finger there
#: rolls its contact point rho_B per radian along the object, past a 30 mm object's size
#: within a turn of 0.1 rad, so the first-order model holds only for tinier turns.
NEARLY_STRAIGHT = 300.0


def tip_names(radii=TIP_RADII) -> tuple:
    """``('pointed', 'round 1 mm', ..., 'flat')`` for the given round-tip radii."""
    return ("pointed", *(f"round {r:g} mm" for r in radii), "flat")


@dataclass(frozen=True, eq=False)
class Geometry:
    """Contact points, normals, the object's curvature there, preloads and springs.

    Attributes
    ----------
    objects : Objects
    position, direction : numpy.ndarray, shape (m, n, 2)  [mm]
        Contact points, and the inward normals (the fingers' force directions).
    object_radius : numpy.ndarray, shape (m, n)  [mm]
        The object's signed radius of curvature at each contact (0 vertex, inf face).
    preload, stiffness, tangential_stiffness : numpy.ndarray, shape (m, n)
        [N], [N/mm], [N/mm].
    acceptance : float
        Share of drawn candidates whose preloads balance and are usable.
    """

    objects: Objects
    position: np.ndarray
    direction: np.ndarray
    object_radius: np.ndarray
    preload: np.ndarray
    stiffness: np.ndarray
    tangential_stiffness: np.ndarray
    acceptance: float

    def __len__(self):
        return self.position.shape[0]

    def curvature_ratio(self) -> np.ndarray:
        """Median over the contacts of L / rho_B, shape (m,): 0 on faces, large at sharp spots."""
        centre = self.position.mean(axis=1, keepdims=True)
        length = np.sqrt(np.mean(np.sum((self.position - centre) ** 2, axis=-1), axis=1))
        with np.errstate(divide="ignore"):
            ratio = length[:, None] / np.abs(self.object_radius)
        return np.median(ratio, axis=1)

    def discs_clear(self, clearance: float = 0.0) -> np.ndarray:
        """Shape (m,): every contact lies outside every other contact's osculating disc.

        A pymunk shape whose boundary has radius rho at a point contains the whole disc
        of radius rho about the centre of curvature (a ``Circle``, or a ``Poly`` or
        ``Segment`` with that radius), so the collision model can build an object that
        is round at its contacts only where this holds (by ``clearance`` [mm]).
        """
        radius = self.object_radius
        finite = np.isfinite(radius) & (radius > 0)
        centre = self.position + np.where(finite, radius, 0.0)[..., None] * self.direction
        gap = np.hypot(*(self.position[:, None, :] - centre[:, :, None]).transpose(3, 0, 1, 2))
        gap -= np.where(finite, radius, -np.inf)[..., None]  # (m, disc i, contact j)
        n = radius.shape[1]
        gap[:, np.arange(n), np.arange(n)] = np.inf
        return np.all(gap > clearance, axis=(1, 2))

    def grasps(self, tip_radius: float, friction: str = "none"):
        """The grasps with every tip of ``tip_radius`` [mm], and which of them can touch.

        Returns
        -------
        valid : numpy.ndarray of bool, shape (m,)
            Every contact inside the model (the tip can touch the point as drawn).
        grasps : GraspArray or StickingGraspArray, or None
            The valid ones (None if there are none).
        """
        ka = float(curvature_from_radius(tip_radius, "tip_radius"))
        kb = curvature_from_radius(self.object_radius, "object_radius")
        valid = np.all(inside_model(np.full(kb.shape, ka), kb), axis=1)
        if not valid.any():
            return valid, None
        args = (self.position[valid], self.direction[valid], np.full(kb[valid].shape, ka),
                kb[valid], self.stiffness[valid], self.preload[valid])
        if friction == "stick":
            return valid, StickingGraspArray(*args, 1e-9, self.tangential_stiffness[valid])
        return valid, GraspArray(*args)


def _balances(n0, n1, n2):
    """Whether three forces along n0 (m, 2), n1 (m, 2), n2 (m, k, 2) through one point
    balance with positive preloads: the preloads go as n1 x n2, n2 x n0 and n0 x n1
    (:func:`~graspnb.studies.survey.three_force_preloads`), so all three share a sign."""
    c = (n0[:, 0] * n1[:, 1] - n0[:, 1] * n1[:, 0])[:, None]
    a = n1[:, None, 0] * n2[..., 1] - n1[:, None, 1] * n2[..., 0]
    b = n2[..., 0] * n0[:, None, 1] - n2[..., 1] * n0[:, None, 0]
    return (a * c > 0) & (b * c > 0)


def _third_contact(rng, objects: Objects, u_taken, meet, n0, n1):
    """Contact 3: uniformly among the boundary points whose normal line passes through
    ``meet`` (away from contacts 1 and 2) and with which the three preloads are positive,
    by the objects' own parameter."""
    if objects.family in ("polygon", "rounded"):
        return _third_contact_on_pieces(rng, objects, u_taken, meet, n0, n1)
    m = len(objects)
    grid = np.linspace(0.0, 1.0, ROOT_GRID, endpoint=False)  # the same on every object
    f = -objects.normal_residual(meet, grid)  # cross(p - meet, n)
    g = np.roll(f, -1, axis=1)
    change = (f * g < 0)
    # Contacts 1 and 2 are roots too: leave out the cells they lie in.
    cell = np.floor(np.mod(u_taken, 1.0) * ROOT_GRID).astype(int)
    for c in range(cell.shape[1]):
        for shift in (-1, 0, 1):
            change[np.arange(m), (cell[:, c] + shift) % ROOT_GRID] = False
    # Only roots with which the preloads can be positive (judged at the cell's start; the
    # refined point is checked again).
    change &= _balances(n0, n1, objects.normal_at(grid))
    weights = change.astype(float)
    has = weights.sum(axis=1) > 0
    cumulative = np.cumsum(weights, axis=1)
    pick = np.argmax(cumulative > rng.random(m)[:, None] * np.maximum(cumulative[:, -1:], 1.0),
                     axis=1)
    lo = pick / ROOT_GRID
    hi = (pick + 1) / ROOT_GRID
    f_lo = f[np.arange(m), pick]
    f_hi = g[np.arange(m), pick]

    def residual(u):
        return -objects.normal_residual(meet, u[:, None])[:, 0]

    # The Illinois variant of false position: superlinear on a smooth sign change, and the
    # bracket never lost (a few bisections first tame the grid cell).
    for _ in range(4):
        mid = 0.5 * (lo + hi)
        f_mid = residual(mid)
        same = np.sign(f_mid) == np.sign(f_lo)
        lo, f_lo = np.where(same, mid, lo), np.where(same, f_mid, f_lo)
        hi, f_hi = np.where(same, hi, mid), np.where(same, f_hi, f_mid)
    side = np.zeros(m, dtype=int)
    close = 1e-13 * objects.perimeter[has]  # well inside the acceptance below
    for _ in range(12):
        denominator = f_hi - f_lo
        x = np.where(denominator != 0, hi - f_hi * (hi - lo) / np.where(denominator != 0,
                                                                       denominator, 1.0),
                     0.5 * (lo + hi))
        x = np.clip(x, np.minimum(lo, hi), np.maximum(lo, hi))
        f_x = residual(x)
        keep_lo = np.sign(f_x) == np.sign(f_hi)  # the root lies between lo and x
        lo_next = np.where(keep_lo, lo, x)
        hi_next = np.where(keep_lo, x, hi)
        f_lo_next = np.where(keep_lo, np.where(side == 1, 0.5 * f_lo, f_lo), f_x)
        f_hi_next = np.where(keep_lo, f_x, np.where(side == -1, 0.5 * f_hi, f_hi))
        side = np.where(keep_lo, 1, -1)
        lo, hi, f_lo, f_hi = lo_next, hi_next, f_lo_next, f_hi_next
        if np.all(np.abs(f_x[has]) <= close):
            break
    u = np.where(np.abs(f_lo) < np.abs(f_hi), lo, hi)
    p, n, radius = objects.at(u[:, None])
    r = p[:, 0] - meet
    residual = np.abs(r[:, 0] * n[:, 0, 1] - r[:, 1] * n[:, 0, 0])
    # A sign change across a vertex of a polygon (the normal jumps) is no root.
    ok = has & (residual <= 1e-10 * objects.perimeter)
    return p[:, 0], n[:, 0], radius[:, 0], ok


def _third_contact_on_pieces(rng, objects: Objects, u_taken, meet, n0, n1):
    """:func:`_third_contact` for (rounded) polygons, in closed form: on a straight face the
    foot of the meeting point, on an arc the points on the line from its centre to it."""
    q = objects.parameters
    m = len(objects)
    cumulative = q["cumulative"]
    total = cumulative[:, -1:]
    lengths = np.diff(cumulative, axis=1, prepend=0.0)
    before = cumulative - lengths
    P = meet[:, None]
    # Straight part of face j: the foot of P, if it falls inside.
    along = np.sum((P - q["face_start"]) * q["u"], axis=-1)
    face_len = lengths[:, 1::2]
    face_ok = (along > 1e-9 * total) & (along < face_len - 1e-9 * total)
    face_s = (before[:, 1::2] + along) / total
    # Arc at vertex j: the two points on the line through its centre and P, if on the arc.
    r = q["radius"]
    to_p = P - q["centre"]
    distance = np.hypot(to_p[..., 0], to_p[..., 1])
    e = to_p / np.maximum(distance, 1e-300)[..., None]
    out0 = -q["previous_inward"]
    arc_len = lengths[:, 0::2]
    face_point = q["face_start"] + along[..., None] * q["u"]
    candidates_s, candidates_ok, candidates_n = [face_s], [face_ok], [q["inward"]]
    candidates_p, candidates_r = [face_point], [np.full(face_s.shape, np.inf)]
    for sign in (1.0, -1.0):
        out = sign * e  # the outward normal at the candidate point
        angle = np.arctan2(out0[..., 0] * out[..., 1] - out0[..., 1] * out[..., 0],
                           np.sum(out0 * out, axis=-1))
        angle = np.mod(angle, 2 * np.pi)
        arc_along = angle * r
        ok = (r > 0) & (distance > 0) & (arc_along > 1e-9 * total) & (
            arc_along < arc_len - 1e-9 * total)
        candidates_s.append((before[:, 0::2] + arc_along) / total)
        candidates_ok.append(ok)
        candidates_n.append(-out)
        candidates_p.append(q["centre"] + r[..., None] * out)
        candidates_r.append(r)
    cand_s = np.concatenate(candidates_s, axis=1)
    cand_ok = np.concatenate(candidates_ok, axis=1)
    # Not contacts 1 and 2 themselves.
    for c in range(u_taken.shape[1]):
        gap = np.abs(np.mod(cand_s - u_taken[:, c:c + 1] + 0.5, 1.0) - 0.5)
        cand_ok &= gap > 1e-9
    # Each candidate's normal is known in closed form (the face's, or along the arc's radius).
    cand_ok &= _balances(n0, n1, np.concatenate(candidates_n, axis=1))
    has = cand_ok.any(axis=1)
    weights = cand_ok.astype(float)
    cumulative_w = np.cumsum(weights, axis=1)
    pick = np.argmax(cumulative_w > rng.random(m)[:, None] * np.maximum(cumulative_w[:, -1:],
                                                                         1.0), axis=1)
    # The picked candidate's own point and normal, exactly concurrent with contacts 1 and 2
    # (evaluating the boundary again at its arc length would turn the normal of a tiny arc
    # by its rounding error over the arc's radius).
    def picked(parts):
        return np.concatenate(parts, axis=1)[np.arange(m), pick]

    return picked(candidates_p), picked(candidates_n), picked(candidates_r), has


def _candidates(rng, family, n, batch):
    objects = sample_objects(family, batch, rng)
    if n == 3:
        s = rng.random((batch, 2))
        point, normal, radius = objects.boundary(s)
        meet, ok = lines_meet(point[:, 0], normal[:, 0], point[:, 1], normal[:, 1])
        # Contacts 1 and 2 as the objects' own parameter, to leave their cells out.
        u_taken = objects.parameter(s)
        p3, n3, r3, found = _third_contact(rng, objects, u_taken, meet, normal[:, 0],
                                           normal[:, 1])
        position = np.concatenate([point, p3[:, None]], axis=1)
        direction = np.concatenate([normal, n3[:, None]], axis=1)
        radius = np.concatenate([radius, r3[:, None]], axis=1)
        f = three_force_preloads(direction[:, 0], direction[:, 1], direction[:, 2])
        ok &= found
    else:
        s = rng.random((batch, n))
        position, direction, radius = objects.boundary(s)
        f, ok = null_space_preloads(rng, position, direction, "uniform")
    ok &= usable_preloads(f) & np.all(np.isfinite(f), axis=1)
    # A guard, never hit in the book's surveys: a geometry whose preloads balance only to
    # rounding worse than BALANCE is drawn again (the verdict would refuse it).
    centre = position.mean(axis=1, keepdims=True)
    length = np.sqrt(np.mean(np.sum((position - centre) ** 2, axis=-1), axis=1))
    force = f[..., None] * direction
    arm = position - centre
    moment = np.sum(arm[..., 0] * force[..., 1] - arm[..., 1] * force[..., 0], axis=1)
    net = np.maximum(np.hypot(*force.sum(axis=1).T), np.abs(moment) / np.maximum(length, 1e-300))
    with np.errstate(invalid="ignore"):
        ok &= net <= BALANCE * np.abs(f).sum(axis=1)
    return objects, position, direction, radius, f, ok


def sample_geometry(family: str, contacts: int = 3, samples: int = 1000, seed=0,
                    springs: str = "uniform") -> Geometry:
    """Random balanced contact geometries on objects of a family (see the module docstring).

    Parameters
    ----------
    family : {'polygon', 'rounded', 'ellipse', 'superellipse', 'smooth'}
    contacts : int
        3 to 10.
    samples : int
    seed : int or numpy.random.Generator
    springs : {'uniform', 'central'}
        The stiffness distribution of :func:`graspnb.studies.survey.sample_grasps` of that
        name: ``'central'`` has the softer fingers.

    Returns
    -------
    Geometry
    """
    _validate.choice(family, "object", FAMILIES)
    _validate.choice(springs, "springs", DISTRIBUTIONS)
    n = _validate.count(contacts, "contacts", minimum=3, maximum=10)
    m = _validate.count(samples, "samples", minimum=1)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(
        _validate.count(seed, "seed", 0))
    kept, drawn, have = [], 0, 0
    batch = min(max(2 * m, 512), MAX_BATCH)
    while have < m:
        objects, position, direction, radius, f, ok = _candidates(rng, family, n, batch)
        drawn += batch
        kept.append((objects, position[ok], direction[ok], radius[ok], f[ok], ok))
        have += int(ok.sum())
        rate = have / drawn
        if drawn >= 5000 and rate < MIN_ACCEPTANCE:
            raise ValueError(f"contacts: only {have} of {drawn} candidates ({rate:.2g}) on "
                             f"{family} objects balance with usable preloads")
        batch = int(min(max(1.2 * (m - have) / max(rate, 1e-12), 512), MAX_BATCH))
    objects = _merge([(o, ok) for o, _, _, _, _, ok in kept], m)
    position, direction, radius, f = (np.concatenate([k[i] for k in kept])[:m]
                                      for i in range(1, 5))
    f = MEAN_PRELOAD * f / np.mean(f, axis=1, keepdims=True)
    k, k_t = sample_stiffness(rng, m, n, "finite", springs)
    return Geometry(objects, position, direction, radius, f, k, k_t, have / drawn)


def _merge(parts, m) -> Objects:
    """The kept objects of several batches, as one Objects of m."""
    family = parts[0][0].family
    parameters = {key: np.concatenate([o.parameters[key][ok] for o, ok in parts])[:m]
                  for key in parts[0][0].parameters}
    perimeter = np.concatenate([o.perimeter[ok] for o, ok in parts])[:m]
    return Objects(family, parameters, perimeter)


@dataclass(frozen=True)
class PairedResult:
    """A paired survey's counts (see :func:`paired_survey`); ``as_dict`` is its JSON."""

    object: str
    contacts: int
    friction: str
    springs: str
    samples: int
    tip_radii: tuple
    tips: dict
    pairs: dict
    curvature: dict
    acceptance: float
    seconds: float
    below_radius: dict

    def as_dict(self) -> dict:
        return {"object": self.object, "contacts": self.contacts, "friction": self.friction,
                "springs": self.springs, "samples": self.samples,
                "tip_radii": list(self.tip_radii), "tips": self.tips,
                "pairs": self.pairs, "curvature": self.curvature,
                "acceptance": self.acceptance, "seconds": self.seconds,
                "below_radius": self.below_radius}


def _chunk(family, n, friction, springs, size, seed_sequence, radii):
    """Verdicts of every tip shape on one chunk of geometries: stable (+1), not (0),
    cannot touch (-1) per shape, each geometry's curvature ratio and its largest contact
    radius [mm]."""
    rng = np.random.default_rng(seed_sequence)
    geometry = sample_geometry(family, n, size, rng, springs)
    codes = np.full((len(radii), size), -1, dtype=np.int8)
    built = [geometry.grasps(radius, friction) for radius in radii]
    # Shapes that can touch the same geometries are decided together: the work that
    # depends only on the points and the springs is shared (assess_variants).
    groups = {}
    for j, (valid, grasps) in enumerate(built):
        if grasps is not None:
            groups.setdefault(valid.tobytes(), []).append(j)
    for members in groups.values():
        verdicts = assess_variants([built[j][1] for j in members], spectrum=False)
        for j, verdict in zip(members, verdicts, strict=True):
            codes[j, built[j][0]] = verdict.stable
    return (codes, geometry.curvature_ratio(), geometry.acceptance,
            np.max(np.abs(geometry.object_radius), axis=1))


def estimate_seconds(contacts: int, samples: int, shapes: int, workers: int = 1) -> float:
    """About how long :func:`paired_survey` takes [s], for refusing a run up front."""
    return SECONDS_PER_EVALUATION * contacts * samples * shapes / max(1, min(workers, 2))


def paired_survey(object: str = "smooth", contacts: int = 3, samples: int = 200_000,
                  seed: int = 0, tip_radii=TIP_RADII, friction: str = "none",
                  springs: str = "uniform", workers: int = 1) -> PairedResult:
    """Every tip shape at the same points: stable fractions and paired differences.

    Parameters
    ----------
    object : {'polygon', 'rounded', 'ellipse', 'superellipse', 'smooth'}
    contacts : int
        3 to 10.
    samples : int
        Geometries.
    seed : int
    tip_radii : sequence of float  [mm]
        The round tips between pointed and flat (finite, > 0).
    friction : {'none', 'stick'}
        ``'stick'``: every contact sticks (:mod:`graspnb.model.friction`), with the
        sampled tangential stiffness and tips that do not turn.
    springs : {'uniform', 'central'}
        The stiffness distribution (:func:`sample_geometry`).
    workers : int

    Returns
    -------
    PairedResult
        ``tips``: per shape ``stable``, ``touching`` (geometries it can touch),
        ``cannot_touch``, ``fraction`` (of those it touches) and ``ci95`` (Wilson);
        ``pairs``: per pair "A vs B" the counts of
        :func:`~graspnb.studies.statistics.paired_difference` over the geometries both
        touch; ``curvature``: ``bins`` (of :data:`CURVATURE_BINS`, the median over the
        contacts of L / rho_B), ``count`` (geometries per bin) and per shape its
        ``stable``, ``touching`` and ``fraction`` in each bin; ``below_radius``: the
        ``radius`` :data:`NEARLY_STRAIGHT`, the ``count`` of geometries whose every contact
        has an object radius below it, and per shape ``stable``, ``touching``, ``fraction``
        and ``ci95`` among them.
    """
    _validate.choice(object, "object", FAMILIES)
    n = _validate.count(contacts, "contacts", minimum=3, maximum=10)
    m = _validate.count(samples, "samples", minimum=1)
    seed = _validate.count(seed, "seed", 0)
    _validate.choice(friction, "friction", FRICTIONS)
    _validate.choice(springs, "springs", DISTRIBUTIONS)
    workers = _validate.count(workers, "workers", minimum=1)
    radii_in = _validate.real_array(tip_radii, "tip_radii")
    if radii_in.ndim != 1 or not np.all(np.isfinite(radii_in) & (radii_in > 0)):
        raise ValueError(f"tip_radii must be finite radii > 0 [mm], got {tip_radii!r}")
    radii = (0.0, *map(float, radii_in), math.inf)
    names = tip_names(tuple(map(float, radii_in)))
    seconds = estimate_seconds(n, m, len(radii), workers)
    if seconds > MAX_SECONDS:
        raise ValueError(f"samples: a paired survey of {m} geometries, {len(radii)} tip "
                         f"shapes and {n} contacts would take about {seconds:.3g} s, more "
                         f"than the {MAX_SECONDS:.0f} s allowed")
    start = time.perf_counter()
    sizes = chunk_sizes(m, CHUNK)
    jobs = [(object, n, friction, springs, size, stream(seed, i), radii)
            for i, size in enumerate(sizes)]
    results = run_chunks(_chunk, jobs, workers)
    codes = np.concatenate([r[0] for r in results], axis=1)
    ratio = np.concatenate([r[1] for r in results])
    acceptance = float(np.average([r[2] for r in results], weights=sizes))
    curved = np.concatenate([r[3] for r in results]) < NEARLY_STRAIGHT
    tips = {}
    for name, row in zip(names, codes, strict=True):
        touching = int(np.sum(row >= 0))
        stable = int(np.sum(row == 1))
        tips[name] = {"stable": stable, "touching": touching, "cannot_touch": m - touching,
                      "fraction": stable / touching if touching else None,
                      "ci95": list(wilson_interval(stable, touching)) if touching else None}
    pairs = {}
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            both = (codes[i] >= 0) & (codes[j] >= 0)
            pairs[f"{names[i]} vs {names[j]}"] = paired_difference(codes[i][both] == 1,
                                                                   codes[j][both] == 1)
    edges = np.asarray(CURVATURE_BINS)
    which = np.clip(np.searchsorted(edges, ratio, side="right") - 1, 0, edges.size - 2)
    curvature = {"bins": [[float(a), float(b)] for a, b in zip(edges[:-1], edges[1:],
                                                               strict=True)],
                 "count": np.bincount(which, minlength=edges.size - 1).tolist()}
    for name, row in zip(names, codes, strict=True):
        stable = [int(np.sum((which == b) & (row == 1))) for b in range(edges.size - 1)]
        touching = [int(np.sum((which == b) & (row >= 0))) for b in range(edges.size - 1)]
        curvature[name] = {"stable": stable, "touching": touching,
                           "fraction": [k / t if t else None for k, t in zip(
                               stable, touching, strict=True)]}
    below = {"radius": NEARLY_STRAIGHT, "count": int(curved.sum())}
    for name, row in zip(names, codes, strict=True):
        stable, touching = int(np.sum(curved & (row == 1))), int(np.sum(curved & (row >= 0)))
        below[name] = {"stable": stable, "touching": touching,
                       "fraction": stable / touching if touching else None,
                       "ci95": list(wilson_interval(stable, touching)) if touching else None}
    return PairedResult(object, n, friction, springs, m, tuple(map(float, radii_in)), tips, pairs,
                        curvature, acceptance, time.perf_counter() - start, below)
