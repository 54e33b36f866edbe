r"""How much error a grasp tolerates: the nearest change of verdict, and sampled errors.

A designer states tolerances, one per kind of field (:class:`Tolerances`): each contact's
position (each coordinate, in mm), its normal (each tilt, in rad), its finger and object
radii, its stiffness and its preload (relative, or absolute in their units). A
perturbation is a vector x with one entry per perturbed quantity, each scaled by its
tolerance, so that the tolerances are the box :math:`\|x\|_\infty \le 1`.

The norm is the max-norm: tolerances are stated per field ("+-0.2 mm"), each a bound
whatever the others do, so the set of errors the designer allows is that box, and its
boundary is :math:`\|x\|_\infty = 1`. A Euclidean ball of radius 1 lies inside the box
and misses its corners, where several fields err at once; a distance above 1 in the
max-norm says that no error within every tolerance changes the verdict.

What a perturbed grasp is (:meth:`ToleranceModel.grasps`):

* positions and normals are perturbed as given, off the object's outline if the file
  gives one (the outline is not re-checked: the errors are the fingers', and the object
  radii stay as written); a spatial normal is tilted by the two angles about its tangent
  axes (a rotation vector in the tangent plane), and its principal directions follow it;
* a radius that is finite and not zero is perturbed (relative: times 1 + e; absolute:
  plus e), sharp (0) and flat (inf) surfaces stay so, and so do rigid springs and
  springs of zero stiffness under a relative tolerance;
* the perturbed geometry is balanced again: the least change of the preloads, as
  :func:`graspnb.model.balance.balancing_preloads` takes it, and where the preloads
  alone cannot balance it (three planar contacts whose lines no longer meet, six
  spatial ones), the least change of the perturbed positions and normals as well, in
  units of their tolerances (``graspnb.studies._equilibrium.restore_balance``).
  A perturbation after which no balance keeps every contact pressing (1 % of the mean
  preload) cannot be held: it does not keep the verdict.

:func:`nearest_change` finds the smallest :math:`\|x\|_\infty` that changes the verdict
(for a stable grasp: makes it not stable, the *nearest failure*; for an unstable one the
nearest perturbation that makes it stable) by SLSQP runs on the margin from the most
dangerous directions, gradients by finite differences in one batch, and confirms it by
:func:`graspnb.model.search.search` along its direction. :func:`sampled` gives the
fraction of uniform random perturbations within the box that keep the verdict, with a
Wilson interval, in batches.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import _validate
from ..model._batch import BATCH_CONTACTS
from ..model.balance import FLOOR
from ..model.curvature import curvature_from_radius
from ..model.grasp import GraspArray, Grasps
from ..model.search import EXCLUDED, STABLE, UNSTABLE, Evaluation, search, verdict_codes
from ..model.spatial import SpatialGraspArray, tangent_frame
from ..model.stability import assess_many
from ._equilibrium import restore_balance
from .statistics import wilson_interval

#: The kinds of field a tolerance can be given for, in the order of the perturbation.
KINDS = ("position", "normal", "radius", "stiffness", "preload")
#: Units of an absolute tolerance of each kind.
UNITS = {"position": "mm", "normal": "rad", "radius": "mm", "stiffness": "N/mm",
         "preload": "N"}
#: Most samples :func:`sampled` draws.
MAX_SAMPLES = 10_000_000
#: Measured cost of one contact of one perturbed grasp [s] (verdict with its spectrum and
#: the balance restored), in the plane; a spatial contact costs :data:`SPATIAL_COST` times
#: more (benchmarks/RESULTS.md).
SECONDS_PER_CONTACT = 6e-6
#: How many times a planar contact's cost a spatial contact costs (measured, as above).
SPATIAL_COST = 5.0
#: Grasps the nearest-change search evaluates besides the samples, about, per entry of x.
SEARCH_GRASPS = 900


@dataclass(frozen=True)
class Tolerances:
    """One tolerance per kind of field; 0 leaves the field as it is.

    Attributes
    ----------
    position : float  [mm]
        Each coordinate of each contact point.
    normal : float  [rad]
        Each tilt of each normal (one in the plane, two in space).
    radius, stiffness, preload : float
        Relative (a fraction, < 1) where ``relative`` names the kind, else absolute
        [mm, N/mm, N].
    relative : frozenset of str
        Kinds among ``radius``, ``stiffness``, ``preload`` whose tolerance is relative.
    """

    position: float = 0.0
    normal: float = 0.0
    radius: float = 0.0
    stiffness: float = 0.0
    preload: float = 0.0
    relative: frozenset = field(default_factory=frozenset)

    def __post_init__(self):
        for kind in KINDS:
            value = _validate.real(getattr(self, kind), kind, minimum=0.0)
            object.__setattr__(self, kind, value)
        relative = frozenset(self.relative)
        wrong = relative - {"radius", "stiffness", "preload"}
        if wrong:
            raise ValueError(f"relative tolerances are for radius, stiffness and preload, got "
                             f"{sorted(wrong)}")
        for kind in relative:
            if not getattr(self, kind) < 1:
                raise ValueError(f"a relative {kind} tolerance must be below 100 %, got "
                                 f"{100 * getattr(self, kind):g} % (a {kind} would reach 0)")
        if self.normal >= math.pi / 2:
            raise ValueError(f"a normal tolerance must be below 90 degrees, got "
                             f"{math.degrees(self.normal):g}")
        object.__setattr__(self, "relative", relative)
        if not any(getattr(self, kind) > 0 for kind in KINDS):
            raise ValueError("give at least one tolerance above 0 (position, normal, radius, "
                             "stiffness or preload)")

    def describe(self, kind: str) -> str:
        """The tolerance of ``kind`` in words, such as ``'10 %'`` or ``'0.2 mm'``."""
        value = getattr(self, kind)
        if kind in self.relative:
            return f"{100 * value:g} %"
        if kind == "normal":
            return f"{math.degrees(value):g} deg"
        return f"{value:g} {UNITS[kind]}"


@dataclass(frozen=True)
class Entry:
    """One perturbed quantity: ``kind``, ``contact`` (from 0), ``component`` (a coordinate,
    a tilt, or ``'finger 1'``, ``'object 2'`` for radii), and its tolerance in its unit."""

    kind: str
    contact: int
    component: str
    tolerance: float
    base: float = 0.0

    def label(self) -> str:
        return f"contact {self.contact + 1} {self.kind}" + (
            f" {self.component}" if self.component else "")


class ToleranceModel:
    """The perturbations of one grasp within tolerances, as batches of grasps.

    Parameters
    ----------
    grasps : GraspArray or SpatialGraspArray
        One grasp (an array of one), in equilibrium.
    tolerances : Tolerances
    finger_radii, object_radii : sequence, optional  [mm]
        Planar grasps: each contact's radius (default: from the curvatures).
    """

    def __init__(self, grasps: Grasps, tolerances: Tolerances, finger_radii=None,
                 object_radii=None):
        if not isinstance(grasps, (GraspArray, SpatialGraspArray)) or len(grasps) != 1:
            raise ValueError("grasps must be one GraspArray or SpatialGraspArray of one grasp")
        self.base, self.tolerances = grasps, tolerances
        self.d = grasps.dimension
        n = grasps.n_contacts
        if self.d == 2:
            fr = (1.0 / grasps.finger_curvature[0] if finger_radii is None
                  else np.asarray(finger_radii, dtype=float).reshape(n))
            orad = (1.0 / grasps.object_curvature[0] if object_radii is None
                    else np.asarray(object_radii, dtype=float).reshape(n))
            with np.errstate(divide="ignore"):
                self.finger = np.asarray(fr, dtype=float).reshape(n, 1)
                self.object = np.asarray(orad, dtype=float).reshape(n, 1)
        else:
            self.finger = np.array(grasps.finger_radii[0], dtype=float)
            self.object = np.array(grasps.object_radii[0], dtype=float)
        self.entries = self._entries()
        kinds = np.array([e.kind for e in self.entries])
        self.geometric = np.flatnonzero(np.isin(kinds, ("position", "normal")))
        if not self.entries:
            raise ValueError("no field of this grasp can be perturbed by these tolerances "
                             "(radii 0 and inf, rigid springs and zero preloads stay as they "
                             "are under relative tolerances)")
        self.frames = tangent_frame(grasps.direction[0]) if self.d == 3 else None
        mean = float(grasps.preload[0].mean())
        t = tolerances
        self.preload_unit = (t.preload * (mean if "preload" in t.relative else 1.0)
                             if t.preload > 0 else 0.1 * mean)
        # How far each entry may go before its field leaves its range [tolerances]: a
        # radius through 0, a stiffness or a preload to 0, a tilt to 90 degrees.
        self.reach = np.array([
            0.999999 * abs(e.base) / e.tolerance if e.kind in ("radius", "preload", "stiffness")
            else (0.999999 * math.pi / 2 / e.tolerance if e.kind == "normal" else np.inf)
            for e in self.entries])

    @property
    def size(self) -> int:
        """Entries of a perturbation x."""
        return len(self.entries)

    def _entries(self) -> list:
        t, g, n, d = self.tolerances, self.base, self.base.n_contacts, self.d
        out = []
        if t.position > 0:
            out += [Entry("position", i, "xyz"[k], t.position) for i in range(n)
                    for k in range(d)]
        if t.normal > 0:
            out += [Entry("normal", i, "" if d == 2 else f"tilt {k + 1}", t.normal)
                    for i in range(n) for k in range(d - 1)]
        if t.radius > 0:
            rel = "radius" in t.relative
            for which, radii in (("finger", self.finger), ("object", self.object)):
                for i in range(n):
                    for k in range(radii.shape[1]):
                        r = float(radii[i, k])
                        if math.isfinite(r) and r != 0:
                            if not rel and t.radius >= abs(r):
                                raise ValueError(
                                    f"the radius tolerance {t.radius:g} mm reaches the {which} "
                                    f"radius {r:g} mm of contact {i + 1}: a radius would "
                                    "change sign; give a smaller or a relative one")
                            comp = which if radii.shape[1] == 1 else f"{which} {k + 1}"
                            out.append(Entry("radius", i, comp, abs(r) * t.radius if rel
                                             else t.radius, r))
        for kind, values in (("stiffness", g.stiffness[0]), ("preload", g.preload[0])):
            tol = getattr(t, kind)
            if tol <= 0:
                continue
            rel = kind in t.relative
            for i, v in enumerate(values):
                v = float(v)
                if not math.isfinite(v) or (rel and v == 0) or (kind == "preload" and v == 0):
                    continue
                if not rel and tol >= v:
                    raise ValueError(f"the {kind} tolerance {tol:g} {UNITS[kind]} reaches the "
                                     f"{kind} {v:g} {UNITS[kind]} of contact {i + 1}; give a "
                                     "smaller or a relative one")
                out.append(Entry(kind, i, "", v * tol if rel else tol, v))
        return out

    # -- perturbed grasps ------------------------------------------------------------------

    def _geometry(self, x):
        """Points and unit normals for the scaled geometric entries x (m, q)."""
        g = self.base
        m = x.shape[0]
        P = np.repeat(g.position, m, axis=0).copy()
        N = np.repeat(g.direction, m, axis=0).copy()
        tilt = np.zeros((m, g.n_contacts, self.d - 1))
        for col, j in enumerate(self.geometric):
            e = self.entries[j]
            if e.kind == "position":
                P[:, e.contact, "xyz".index(e.component)] += e.tolerance * x[:, col]
            else:
                k = 0 if self.d == 2 else int(e.component[-1]) - 1
                tilt[:, e.contact, k] += e.tolerance * x[:, col]
        if self.d == 2:
            c, s = np.cos(tilt[..., 0]), np.sin(tilt[..., 0])
            N = np.stack([c * N[..., 0] - s * N[..., 1], s * N[..., 0] + c * N[..., 1]], -1)
        else:
            F = self.frames  # (n, 3, 3): columns t1, t2, n
            v = tilt[..., 0:1] * F[None, :, :, 0] + tilt[..., 1:2] * F[None, :, :, 1]
            angle = np.linalg.norm(v, axis=-1, keepdims=True)
            axis = np.where(angle > 0, v / np.where(angle > 0, angle, 1.0), 0.0)
            N = np.cos(angle) * N + np.sin(angle) * axis
        return P, N

    def _derivative(self, x):
        """dP, dN of :meth:`_geometry`, (m, n, d, q): exact for positions and planar
        normals; a spatial tilt's at the base normal (the iteration's fixed point is
        exact all the same)."""
        m, q = x.shape
        n, d = self.base.n_contacts, self.d
        dP = np.zeros((m, n, d, q))
        dN = np.zeros((m, n, d, q))
        _, N = self._geometry(x)
        for col, j in enumerate(self.geometric):
            e = self.entries[j]
            if e.kind == "position":
                dP[:, e.contact, "xyz".index(e.component), col] = e.tolerance
            elif d == 2:
                nc = N[:, e.contact]
                dN[:, e.contact, :, col] = e.tolerance * np.stack([-nc[:, 1], nc[:, 0]], -1)
            else:
                t = self.frames[e.contact, :, int(e.component[-1]) - 1]
                nc = N[:, e.contact]
                dN[:, e.contact, :, col] = e.tolerance * (t - (nc @ t)[:, None] * nc)
        return dP, dN

    def grasps(self, x):
        """The perturbed grasps of scaled perturbations x (m, size), balanced again:
        ``(grasps of the ok rows or None, ok)`` (see ``_perturbed``)."""
        return self._perturbed(x)[:2]

    def _perturbed(self, x):
        """The perturbed grasps of scaled perturbations x, balanced again.

        Parameters
        ----------
        x : array_like, shape (m, size)

        Returns
        -------
        grasps : GraspArray or SpatialGraspArray of the ``ok`` rows (None if there is none)
        ok : numpy.ndarray of bool, shape (m,)
            Balanced with every contact pressing, and inside the model.
        held : numpy.ndarray, shape (m,)
            The least balanced preload per mean preload (-1 where none was found).
        """
        x = np.asarray(x, dtype=float).reshape(-1, self.size)
        g, m, n = self.base, x.shape[0], self.base.n_contacts
        radii = {"finger": np.repeat(self.finger[None], m, 0),
                 "object": np.repeat(self.object[None], m, 0)}
        values = {"stiffness": np.repeat(g.stiffness, m, 0).copy(),
                  "preload": np.repeat(g.preload, m, 0).copy()}
        for col, e in enumerate(self.entries):
            if e.kind == "radius":
                which, *k = e.component.split()
                radii[which][:, e.contact, int(k[0]) - 1 if k else 0] += e.tolerance * x[:, col]
            elif e.kind in values:
                values[e.kind][:, e.contact] += e.tolerance * x[:, col]
        # Beyond the box (the optimiser's trial points) a field may leave its range: a
        # radius through 0 changes its kind, a stiffness or preload below 0 is none.
        fine = np.all(values["stiffness"] >= 0, axis=1) & np.all(values["preload"] > 0, axis=1)
        for which, base in (("finger", self.finger), ("object", self.object)):
            with np.errstate(invalid="ignore"):
                fine &= np.all((radii[which] * base[None] > 0) | ~np.isfinite(base[None])
                               | (base[None] == 0), axis=(1, 2))
        values["preload"] = np.where(fine[:, None], values["preload"], 1.0)
        values["stiffness"] = np.where(fine[:, None], values["stiffness"], 1.0)
        xg, F, ok, residual = restore_balance(self._geometry, self._derivative,
                                              x[:, self.geometric], values["preload"],
                                              self.preload_unit)
        ok &= fine
        # How firmly the balance holds: the least preload per mean, FLOOR at the limit.
        held = np.where(fine & (residual <= 1e-9), F.min(axis=1) / F.mean(axis=1), -1.0)
        P, N = self._geometry(xg)
        if self.d == 2:
            ka, kb = (curvature_from_radius(radii[w][..., 0]) for w in ("finger", "object"))
            from ..model.curvature import inside_model

            ok &= np.all(inside_model(ka, kb), axis=1)
            rows = np.flatnonzero(ok)
            if not rows.size:
                return None, ok, held
            out = GraspArray(P[rows], N[rows], ka[rows], kb[rows], values["stiffness"][rows],
                             F[rows], equilibrium_tolerance=g.equilibrium_tolerance)
        else:
            rows = np.flatnonzero(ok)
            if not rows.size:
                return None, ok, held
            fa = np.repeat(g.finger_axis, m, 0)
            oa = np.repeat(g.object_axis, m, 0)
            inside = np.ones(rows.size, dtype=bool)
            for j in range(n):
                sub = SpatialGraspArray(P[rows][:, j:j + 1], N[rows][:, j:j + 1],
                                        radii["finger"][rows][:, j:j + 1],
                                        radii["object"][rows][:, j:j + 1],
                                        np.ones((rows.size, 1)), np.ones((rows.size, 1)),
                                        fa[rows][:, j:j + 1], oa[rows][:, j:j + 1])
                inside &= sub.radii_inside(0, sub.finger_radii[:, 0], sub.object_radii[:, 0])
            ok[rows[~inside]] = False
            rows = np.flatnonzero(ok)
            if not rows.size:
                return None, ok, held
            out = SpatialGraspArray(P[rows], N[rows], radii["finger"][rows],
                                    radii["object"][rows], values["stiffness"][rows], F[rows],
                                    fa[rows], oa[rows], g.equilibrium_tolerance)
        return out, ok, held

    def verdicts(self, x, spectrum: bool = True):
        """``(code, margin, held)`` of perturbations x (m, size), in batches: codes of
        :func:`graspnb.model.search.verdict_codes` (``EXCLUDED`` where no balance holds
        every contact pressing or a radius leaves the model), margins [N/mm] (nan there),
        and the least balanced preload per mean preload (-1 where no balance was found;
        below :data:`graspnb.model.balance.FLOOR` the grasp cannot be held)."""
        x = np.asarray(x, dtype=float).reshape(-1, self.size)
        m = x.shape[0]
        code = np.full(m, EXCLUDED, dtype=int)
        margin = np.full(m, np.nan)
        held = np.full(m, -1.0)
        chunk = max(1, BATCH_CONTACTS[self.d] // self.base.n_contacts)
        for start in range(0, m, chunk):
            part = slice(start, min(m, start + chunk))
            batch, ok, held[part] = self._perturbed(x[part])
            if batch is None:
                continue
            v = assess_many(batch, spectrum=spectrum)
            idx = np.flatnonzero(ok) + start
            code[idx] = verdict_codes(v.status)
            margin[idx] = v.margin
        return code, margin, held


# --- sampling ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Sampled:
    """Uniform random perturbations within the tolerances.

    Attributes
    ----------
    samples, kept : int
        Drawn, and those whose verdict (stable, unstable, or neither) is the grasp's.
    fraction : float
    interval : (float, float)
        Wilson 95 % interval of the fraction.
    unbalanced : int
        Samples that no balance holds with every contact pressing (or whose radii leave
        the model): counted as not kept.
    seed : int
    x : numpy.ndarray, shape (samples, size)
        The scaled perturbations.
    code : numpy.ndarray of int, margin : numpy.ndarray  [N/mm]
    """

    samples: int
    kept: int
    fraction: float
    interval: tuple
    unbalanced: int
    seed: int
    x: np.ndarray = field(repr=False)
    code: np.ndarray = field(repr=False)
    margin: np.ndarray = field(repr=False)


def sampled(model: ToleranceModel, samples: int = 10_000, seed: int = 0,
            base_code: int | None = None) -> Sampled:
    """The fraction of uniform random perturbations in the tolerance box that keep the verdict.

    Parameters
    ----------
    model : ToleranceModel
    samples : int
        1 to :data:`MAX_SAMPLES`.
    seed : int
        Of numpy's default generator.
    base_code : int, optional
        The grasp's own code (computed when not given).
    """
    samples = _validate.count(samples, "samples", 1)
    if samples > MAX_SAMPLES:
        raise ValueError(f"samples must be at most {MAX_SAMPLES:,}, got {samples:,}")
    seed = _validate.count(seed, "seed", 0)
    if base_code is None:
        base_code = int(model.verdicts(np.zeros((1, model.size)))[0][0])
    x = np.random.default_rng(seed).uniform(-1.0, 1.0, (samples, model.size))
    code, margin, _ = model.verdicts(x)
    kept = int(np.sum(code == base_code))
    return Sampled(samples, kept, kept / samples, wilson_interval(kept, samples),
                   int(np.sum(code == EXCLUDED)), seed, x, code, margin)


# --- the nearest change -------------------------------------------------------------------


@dataclass(frozen=True)
class NearestChange:
    """The smallest perturbation (max-norm, tolerances 1) that changes the verdict.

    Attributes
    ----------
    distance : float or None
        :math:`\\|x\\|_\\infty` of the nearest change found and confirmed (0 when the grasp's
        own verdict is neither stable nor unstable; None when no change was found within
        ``searched``).
    x : numpy.ndarray, shape (size,) or None
        The perturbation there (scaled), the direction of the confirming search times the
        distance.
    base_code : int
        The grasp's code (1 stable, -1 unstable, 0 neither).
    to_code : int or None
        The code beyond the change (``EXCLUDED``: no balance holds every contact pressing).
    optimised : float or None
        The distance the optimisation found, before the search along its direction.
    starts : int
        SLSQP runs.
    searched : float
        The largest distance searched along a direction.
    evaluations : int
        Perturbed grasps evaluated.
    """

    distance: float | None
    x: np.ndarray | None
    base_code: int
    to_code: int | None
    optimised: float | None
    starts: int
    searched: float
    evaluations: int


class _Objective:
    """The signed margin h(x) (positive on the grasp's side) and its gradient, cached."""

    def __init__(self, model, sign, h0, held0):
        self.model, self.sign, self.h0 = model, sign, h0
        self.hold0 = max(held0 - FLOOR, 1e-12)
        self.evaluations = 0
        self._cache = {}

    def values(self, X, branch: str = "both"):
        """h at the rows of X: ``'margin'`` the signed margin per the grasp's, ``'hold'``
        the least preload above the floor per the grasp's (a balance lost is a change too,
        and continuous in it), ``'both'`` the smaller."""
        code, margin, held = self.model.verdicts(X)
        self.evaluations += len(X)
        h = np.nan_to_num(self.sign * margin / self.h0, nan=-0.5)
        hold = (held - FLOOR) / self.hold0
        value = {"margin": h, "hold": hold, "both": np.minimum(h, hold)}[branch]
        return np.where(held < 0, -0.5, value)

    def both(self, x):
        key = x.tobytes()
        if key not in self._cache:
            step = 1e-5 * max(1.0, float(np.max(np.abs(x))))
            X = np.vstack([x, x + step * np.eye(x.size)])
            h = self.values(X)
            self._cache = {key: (h[0], (h[1:] - h[0]) / step)}
        return self._cache[key]


def nearest_change(model: ToleranceModel, samples: Sampled | None = None, starts: int = 3,
                   reach: float = 100.0, explore: int = 600, seed: int = 0) -> NearestChange:
    """The nearest change of verdict within the tolerances' max-norm, confirmed by a search.

    The search stays in the box :math:`\\|x\\|_\\infty \\le S`, S the smaller of ``reach``
    and the distance at which the first field leaves its range (a relative tolerance of
    20 % drives a stiffness to 0 at 5 tolerances): beyond it a "change" would be the end
    of a field, not of the verdict.

    Parameters
    ----------
    model : ToleranceModel
    samples : Sampled, optional
        Random perturbations already evaluated: those nearest to a change by linear
        extrapolation of their margins are starts too, and the one nearest among those
        that change the verdict is searched along as well.
    starts : int
        SLSQP runs (at least 1): from the first-order most dangerous corner
        (:math:`-\\mathrm{sign}\\,\\nabla h`, at the linear estimate
        :math:`h_0 / \\|\\nabla h\\|_1`), then from the samples.
    reach : float
        The largest distance searched [tolerances].
    explore : int
        Random directions (half of them corners of the box) evaluated at the distances
        ``RADII`` up to S in one batch: the nearest changes among them are starts and
        searched along too (the most dangerous directions where the margin alone misleads:
        a balance lost, a jump of the verdict).
    seed : int
        Of the exploration's directions.

    Returns
    -------
    NearestChange
        ``distance`` None when no change lies within S (``searched``).
    """
    zero = np.zeros((1, model.size))
    code0, margin0, held0 = model.verdicts(zero)
    base = int(code0[0])
    if base not in (STABLE, UNSTABLE):
        return NearestChange(0.0, np.zeros(model.size), base, base, 0.0, 0, 0.0, 1)
    sign = 1.0 if base == STABLE else -1.0
    h0 = abs(float(margin0[0]))
    p = model.size
    box = float(min(reach, np.min(model.reach)))
    directions, optimised, objective = [], None, None
    explored, bound = _explore(model, box, base, explore, seed)
    evaluations_explore = explored.shape[0] * (1 + sum(r < box for r in RADII))
    if math.isfinite(h0) and h0 > 0:
        objective = _Objective(model, sign, h0, float(held0[0]))
        _, g = objective.both(np.zeros(p))
        if np.any(g != 0):
            directions.append(-np.sign(g) / max(float(np.sum(np.abs(g))), 1e-300))
        if samples is not None:
            h = sign * samples.margin / h0
            norm = np.max(np.abs(samples.x), axis=1)
            with np.errstate(divide="ignore", invalid="ignore"):
                guess = np.where(1.0 - h > 0, norm / (1.0 - h), np.inf)
            guess = np.where(samples.code == EXCLUDED, norm, guess)
            for i in np.argsort(guess)[:max(0, starts - len(directions))]:
                if math.isfinite(guess[i]):
                    directions.append(samples.x[i] / norm[i] * guess[i])
        directions = directions[:max(1, starts)]
        order = np.argsort(bound)
        directions += [explored[i] * bound[i] for i in order[:2] if math.isfinite(bound[i])]
        starts_x = [d * min(1.0, 0.9 * box / max(float(np.max(np.abs(d))), 1e-300))
                    for d in directions]
        found_x, rest = [], []
        for branch in ("margin", "hold"):  # each smooth where the other is not
            reached, last = _descend(objective, np.array(starts_x), box, branch)
            found_x += [x for x in reached if objective.both(x)[0] <= 1e-6]
            rest += list(last)
        best = None
        for x in found_x:
            size = float(np.max(np.abs(x)))
            if size < 0.999 * box and (best is None or size < best[0]):
                best = (size, x)
        if best is not None:  # polish the best with SLSQP on (x, t)
            from scipy.optimize import minimize  # imported only when there is one to polish

            x = _polish(objective, best[1], box, minimize)
            size = float(np.max(np.abs(x)))
            if objective.both(x)[0] <= 1e-6 and size < best[0]:
                best = (size, x)
            optimised = best[0]
            directions = [best[1]]
        else:
            directions = [rest[0] if len(rest) else starts_x[0]]
    else:  # no finite margin to follow (immobilised): along the axes
        eye = np.eye(p)
        directions = list(eye) + list(-eye)
    if np.isfinite(bound).any():  # the explored direction whose change is nearest
        directions.append(explored[int(np.argmin(bound))])
    if samples is not None:  # the sample nearest among those that change the verdict
        changed = np.flatnonzero(samples.code != base)
        if changed.size:
            norm = np.max(np.abs(samples.x[changed]), axis=1)
            directions.append(samples.x[changed[int(np.argmin(norm))]])
    evaluations = (objective.evaluations if objective else 0) + 1 + evaluations_explore
    found = None
    for u in directions:
        size = float(np.max(np.abs(u)))
        if not size > 0:
            continue
        distance, to_code, spent = _along(model, u / size, box, base)
        evaluations += spent
        if distance is not None and (found is None or distance < found[0]):
            found = (distance, u / size, to_code)
    runs = min(len(directions), max(1, starts)) if objective else 0
    if found is None:
        return NearestChange(None, None, base, None, optimised, runs, box, evaluations)
    distance, unit, to_code = found
    return NearestChange(distance, unit * distance, base, to_code, optimised, runs, box,
                         evaluations)


#: Distances of the exploration [tolerances]: doubling from 1/2 up to the box searched.
RADII = tuple(0.5 * 2.0**k for k in range(8))


def _explore(model, box, base, count, seed):
    """``(directions (count, size), bound (count,))``: unit directions in the max-norm,
    half corners of the box and half uniform on its surface, and for each the smallest
    distance among ``RADII`` (and ``box``) where the verdict is not the grasp's (inf where
    none)."""
    p = model.size
    if count < 1:
        return np.zeros((0, p)), np.zeros(0)
    rng = np.random.default_rng(seed)
    U = rng.uniform(-1.0, 1.0, (count, p))
    corners = count // 2
    U[:corners] = np.sign(U[:corners])
    face = rng.integers(0, p, count - corners)
    U[corners + np.arange(count - corners), face] = np.sign(
        U[corners + np.arange(count - corners), face])
    radii = np.array([r for r in RADII if r < box] + [box])
    code, _, _ = model.verdicts((U[:, None, :] * radii[None, :, None]).reshape(-1, p))
    changed = code.reshape(count, radii.size) != base
    bound = np.where(changed.any(axis=1), radii[np.argmax(changed, axis=1)], np.inf)
    return U, bound


def _descend(objective, X, box, branch, iterations: int = 12):
    r"""Batched steps towards the nearest point of h(x) = 0 in the max-norm, from each row of X.

    Each step linearises h at x (its gradient from one batch of finite differences for
    every row) and moves to the nearest point of the linearised surface in the max-norm,
    :math:`y = b\,\mathrm{sign}(g) / \|g\|_1` with :math:`b = g \cdot x - h(x)`;
    points are kept in the box. Returns the points reached with h <= 0 to 1e-6, and the
    last points of the other rows (at the box's face, or stalled)."""
    X = np.array(X, dtype=float)
    k, p = X.shape
    out = []
    for _ in range(iterations):
        eps = 1e-5 * np.maximum(1.0, np.max(np.abs(X), axis=1))
        stacked = np.concatenate([X[:, None], X[:, None] + eps[:, None, None] * np.eye(p)],
                                 axis=1).reshape(-1, p)
        h_all = objective.values(stacked, branch).reshape(k, p + 1)
        h, g = h_all[:, 0], (h_all[:, 1:] - h_all[:, :1]) / eps[:, None]
        done = h <= 1e-6
        for i in np.flatnonzero(done):
            out.append(X[i].copy())
        keep = ~done
        if not keep.any():
            break
        X, h, g = X[keep], h[keep], g[keep]
        norm1 = np.sum(np.abs(g), axis=1)
        b = np.einsum("ij,ij->i", g, X) - h
        with np.errstate(divide="ignore", invalid="ignore"):
            Y = np.where(norm1[:, None] > 0, (b / norm1)[:, None] * np.sign(g), X)
        Y = np.clip(Y, -box, box)
        X = Y
        k = X.shape[0]
    return out, X


def _polish(objective, x, box, minimize):
    """A few SLSQP steps on (x, t): least t with |x_j| <= t and h(x) <= 0."""
    p = x.size
    cons = [{"type": "ineq", "fun": lambda z: z[-1] - z[:-1],
             "jac": lambda z: np.c_[-np.eye(p), np.ones(p)]},
            {"type": "ineq", "fun": lambda z: z[-1] + z[:-1],
             "jac": lambda z: np.c_[np.eye(p), np.ones(p)]},
            {"type": "ineq", "fun": lambda z: -objective.both(z[:-1])[0],
             "jac": lambda z: np.r_[-objective.both(z[:-1])[1], 0.0]}]
    result = minimize(lambda z: z[-1], np.r_[x, np.max(np.abs(x))],
                      jac=lambda z: np.r_[np.zeros(p), 1.0], constraints=cons,
                      method="SLSQP", bounds=[(-box, box)] * p + [(0.0, box)],
                      options={"maxiter": 15, "ftol": 1e-7})
    return result.x[:-1]


def _along(model, unit, hi, base):
    """The first change of verdict along the ray s * unit, 0 <= s <= hi, by
    :func:`graspnb.model.search.search`: ``(s or None, code beyond, evaluations)``."""

    def evaluate(_rows, s):
        s = np.asarray(s, dtype=float)
        code, margin, _ = model.verdicts(s.reshape(-1, 1) * unit[None])
        statistic = np.where(np.isfinite(margin), margin, np.nan)
        return Evaluation(code.reshape(s.shape), statistic.reshape(s.shape),
                          np.zeros(s.shape))

    found = search(evaluate, (0.0, hi), scale=1.0, special=(0.0,), samples=101,
                   per_decade=8, xtol=1e-7, points=15)
    runs = sorted([(i.low, i.high, STABLE) for i in found.stable]
                  + [(i.low, i.high, UNSTABLE) for i in found.unstable]
                  + [(i.low, i.high, EXCLUDED) for i in found.excluded]
                  + [(i.low, i.high, 0) for i in found.undecided])
    first = next((r for r in runs if r[0] <= 0.0 <= r[1]), None)
    if first is None or first[2] != base or first[1] >= hi:
        return None, None, found.evaluations
    beyond = next((r[2] for r in runs if r[0] >= first[1] and r is not first), None)
    return float(first[1]), beyond, found.evaluations


def estimate_seconds(n_contacts: int, dimension: int, size: int, samples: int) -> float:
    """About how long :func:`sampled` and :func:`nearest_change` take [s]."""
    per = SECONDS_PER_CONTACT * (SPATIAL_COST if dimension == 3 else 1.0) * n_contacts
    return per * (samples + SEARCH_GRASPS * (size + 1))
