r"""Where to put the fingers: placements on an object's outline that maximise a scale-free margin.

The fingers (:class:`Finger`: a tip radius, a spring, and optionally a fixed place) touch
the outline at ``at`` (degrees from its centre: a polar angle in the plane,
``[azimuth, elevation]`` in space, as in :meth:`graspnb.model.outlines.Outline.place`),
push along its inward normal, and their preloads balance at a given total: the least
change from equal preloads. Three planar fingers balance only where their normals meet,
six spatial ones where their wrenches are dependent: the places that balance are a
surface in the space of ``at``, and every candidate is first moved onto it by the least
change of its ``at`` (``graspnb.studies._equilibrium.restore_balance``, preloads
first).

The objective (``'margin'``) is the verdict's ``margin`` [N/mm per mm of RMS contact
motion] divided by the mean finite finger stiffness: the least stiffness of the grasp over
all its motions as a fraction of one finger's spring. It is the same in every frame and
unit of length and force (``margin`` is frame-free; ``relative_margin`` is not, its
equilibration depends on the frame), it is 0 where the grasp turns marginal and negative
where unstable, so it ranks stable and unstable placements alike, and it does not grow by
merely stiffening every spring. ``'tolerance'`` ranks the basins found so by their
nearest-failure distance (:func:`graspnb.studies.tolerance.nearest_change`) for given
tolerances.

The search: a Latin hypercube of ``at`` values (azimuth and sine of elevation in space),
every candidate balanced and judged in one batch; then a batched compass search from the
best distinct candidates (every step one batch of all their neighbours), the best polished
by ``scipy.optimize.minimize`` (Nelder-Mead); distinct local optima are the basins
reported. In the plane the outline is tabulated every ``TABLE_STEP`` degrees (points,
normals, curvatures interpolated linearly) for the search; the optimum is placed exactly
and its preloads balanced by :func:`graspnb.model.balance.balancing_preloads`. Ellipsoids
and spheres are exact throughout.

A polygon is walked (:class:`PolygonWalk`): ``at`` there is a parameter along its sides
and round its vertices, so a flat or round finger on a vertex takes any normal of the
vertex's cone; pointed fingers stay on sides and flat ones on vertices, clear of the ends
(:data:`END_GAP`). Boxes and cylinders are refused: at their edges and corners the normal
varies in two directions, which the search does not vary.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import _validate
from ..model import outlines as _outlines
from ..model.balance import balancing_preloads
from ..model.curvature import curvature_from_radius
from ..model.grasp import MAX_PRELOAD, SMALLEST_PRELOAD, GraspArray
from ..model.spatial import SpatialGraspArray
from ..model.stability import assess_many
from ._equilibrium import restore_balance

#: Smooth outline kinds (a normal everywhere): ``at`` is the direction from the centre.
SMOOTH_KINDS = ("circle", "ellipse", "rounded_polygon", "superellipse", "ellipsoid", "sphere")
#: Every outline kind :func:`design` places on: the smooth ones and polygons (``at`` there
#: the boundary parameter of :class:`PolygonWalk`).
KINDS = SMOOTH_KINDS + ("polygon",)
#: On a polygon a pointed finger keeps this share of its side, and a flat one this share
#: of its vertex's turn, from the ends (:meth:`PolygonWalk.clear_of_ends`).
END_GAP = 0.05
#: Step of the planar table [degrees].
TABLE_STEP = 0.05
#: Objectives.
OBJECTIVES = ("margin", "tolerance")
#: Two local optima closer than this in every ``at`` [degrees] are one basin.
BASIN = 2.0
#: The least preload of a finger in a design, per mean preload: a finger that carries
#: less is all but absent, and lets go at the first error.
LEAST_SHARE = 0.25
#: At most this many candidates: the sampled placements, scored at once.
MAX_CANDIDATES = 65_536
#: At most this many starts: the distinct candidates refined.
MAX_STARTS = 64
#: A central difference evaluates at most this many places at once (memory: a few
#: hundred bytes a place in the ellipsoid's geometry).
BATCH_POINTS = 2 ** 17


@dataclass(frozen=True)
class Finger:
    """One finger.

    Attributes
    ----------
    radius : float  [mm]
        The tip's radius: 0 pointed, inf flat (a sphere of this radius in space).
    stiffness : float  [N/mm]
        > 0, or inf (rigid).
    at : float, tuple or None  [degrees]
        A fixed place, or None to be placed.
    """

    radius: float
    stiffness: float = 30.0
    at: float | tuple | None = None


@dataclass(frozen=True)
class Placement:
    """One placement: ``at`` of every finger [degrees], balanced preloads [N], the objective
    (and the scale-free margin) and the verdict's status."""

    at: tuple
    preloads: tuple
    objective: float
    margin: float
    status: str
    tolerance: float | None = None


@dataclass(frozen=True)
class Design:
    """The result of :func:`design`.

    Attributes
    ----------
    best : Placement
        Placed exactly, balanced by :func:`graspnb.model.balance.balancing_preloads`.
    basins : tuple of Placement
        Distinct local optima, best first (``best`` is the first, exact; the others as
        the search found them); copies by a symmetry of the object (equal values) once.
    objective : str
    candidates, balanced, evaluations : int
        Candidates drawn, those that balanced with every finger pressing, grasps judged.
    method : str
        How it was found, in words.
    """

    best: Placement
    basins: tuple
    objective: str
    candidates: int
    balanced: int
    evaluations: int
    method: str
    fingers: tuple = field(default=(), repr=False)
    outline: object = field(default=None, repr=False)
    total_preload: float = field(default=math.nan, repr=False)
    least_share: float = field(default=LEAST_SHARE, repr=False)

    def _problem(self):
        return _Problem(self.outline, self.fingers, self.total_preload, self.least_share)

    def grasp(self, placement: Placement | None = None):
        """The grasp of a placement (default :attr:`best`) at the outline's exact places.

        Returns
        -------
        GraspArray or SpatialGraspArray
            An array of one grasp, with the placement's preloads.
        """
        return _exact_grasp(self._problem(), self.best if placement is None else placement)

    def object_radii(self, placement: Placement | None = None) -> list:
        """The outline's radius of curvature [mm] at each place (planar outlines)."""
        if self.outline.dimension != 2:
            raise ValueError("object_radii is for planar outlines; a spatial grasp carries "
                             "its object's principal radii")
        return _object_radii(self._problem(), self.best if placement is None else placement)


class _Places:
    """Points, inward normals and object radii of the outline at batches of ``at``."""

    def __init__(self, outline):
        if getattr(outline, "kind", None) not in KINDS:
            what = getattr(outline, "kind", type(outline).__name__)
            raise ValueError(f"design places fingers on {', '.join(KINDS)} outlines, not a "
                             f"{str(what).replace('_', ' ')}: a box's or cylinder's edges "
                             "and corners give a finger a cone of normals in two directions, "
                             "which this search does not vary; give those contacts by hand")
        self.outline, self.d = outline, outline.dimension
        self.walk = PolygonWalk(outline) if outline.kind == "polygon" else None
        if self.walk is None and self.d == 2:
            angles = np.arange(0.0, 360.0, TABLE_STEP)
            places = outline.place(angles)
            self.grid = np.r_[angles, 360.0]
            P = np.array([p.point for p in places])
            N = np.array([p.normal for p in places])
            k = curvature_from_radius(np.array([p.object_radius for p in places]))
            phi = np.unwrap(np.arctan2(N[:, 1], N[:, 0]))
            self.P, self.phi = np.r_[P, P[:1]], np.r_[phi, phi[:1] + 2 * math.pi]
            self.k = np.r_[k, k[:1]]
        elif self.d == 3:
            if outline.kind == "sphere":
                self.semi, self.rot = np.full(3, outline.radius), np.eye(3)
            else:
                self.semi, self.rot = np.array(outline.semi_axes), np.array(outline.axes).T
            self.centre = np.array(outline.centre)
            # Checked once: the search asks for this ellipsoid's points thousands of times.
            self.ellipsoid = _outlines.checked_ellipsoids(self.semi, self.rot, self.centre)

    def __call__(self, at):
        """``(points, normals, object radii or curvatures, object axes or None)`` for ``at``
        of shape (m, n) (plane) or (m, n, 2) (space) [degrees]."""
        at = np.asarray(at, dtype=float)
        if self.walk is not None:
            return self.walk(at)
        if self.d == 2:
            a = np.mod(at, 360.0)
            i = np.minimum((a / TABLE_STEP).astype(int), self.grid.size - 2)
            w = (a - self.grid[i]) / TABLE_STEP
            P = (1 - w)[..., None] * self.P[i] + w[..., None] * self.P[i + 1]
            phi = (1 - w) * self.phi[i] + w * self.phi[i + 1]
            N = np.stack([np.cos(phi), np.sin(phi)], -1)
            return P, N, (1 - w) * self.k[i] + w * self.k[i + 1], None
        az, el = np.radians(at[..., 0]), np.radians(at[..., 1])
        u = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], -1)
        shape = u.shape[:-1]
        flat = u.reshape(1, -1, 3)
        points = _outlines._surface_point(*self.ellipsoid, flat @ self.rot)
        normal, radii, direction = _outlines._surface_geometry(*self.ellipsoid, points)
        return (points.reshape(shape + (3,)), normal.reshape(shape + (3,)),
                radii.reshape(shape + (2,)), direction.reshape(shape + (3,)))

    def exact(self, at):
        """``(points, normals, object radii (n,) or (n, 2), directions or None)`` of one
        placement's ``at``, from the outline itself (a polygon's walk is exact already)."""
        at = np.asarray(at, dtype=float)
        if self.walk is not None:
            P, N, k, _ = self.walk(at)
            with np.errstate(divide="ignore"):
                return P, N, 1.0 / k, None
        places = self.outline.place(np.mod(at, 360.0) if self.d == 2 else at)
        P = np.array([p.point for p in places])
        N = np.array([p.normal for p in places])
        if self.d == 2:
            return P, N, np.array([p.object_radius for p in places]), None
        return (P, N, np.array([p.object_radii for p in places]),
                np.array([p.object_direction for p in places]))

    def batch_exact(self, at):
        """:meth:`__call__` from the outline itself (planar; slow where not a polygon)."""
        at = np.asarray(at, dtype=float)
        P, N, radius, _ = self.exact(at.ravel())
        return (P.reshape(at.shape + (2,)), N.reshape(at.shape + (2,)),
                curvature_from_radius(radius).reshape(at.shape), None)


class PolygonWalk:
    r"""A polygon's boundary as one parameter: where design puts a finger on a polygon.

    The walk goes counter-clockwise from the first vertex (as stored): along each side
    (the inward normal fixed, object radius ``inf``), then round the convex vertex at the
    side's end, the normal turning from one side's to the next's (object radius 0: a
    flat or round finger on the vertex, with that normal). A vertex turning by
    :math:`\theta` [rad] takes :math:`\theta P / 2\pi` of the walk (P the perimeter), so
    a convex polygon's sides and vertices share it equally. A reflex vertex (a notch)
    takes none: no finger touches it inside the model. ``at`` in [0, 360) is the share of
    the walk done, in degrees. A pointed finger lands only on sides, a flat one only on
    vertices (the model excludes the rest); a round one anywhere.

    Parameters
    ----------
    polygon : graspnb.model.outlines.Polygon
    """

    def __init__(self, polygon):
        V = np.array(polygon.vertices, dtype=float)
        n = V.shape[0]
        E = np.roll(V, -1, axis=0) - V
        length = np.hypot(E[:, 0], E[:, 1])
        phi = np.arctan2(E[:, 0], -E[:, 1])  # the inward normal (-e_y, e_x) / |e|
        turn = np.mod(np.roll(phi, -1) - phi + math.pi, 2 * math.pi) - math.pi
        self.radius = float(length.sum() / (2 * math.pi))
        arc = np.where(turn > 0, turn, 0.0) * self.radius
        pieces = np.ravel(np.column_stack([length, arc]))  # side 0, vertex 1, side 1, ...
        self.start = np.r_[0.0, np.cumsum(pieces)[:-1]]
        self.size, self.total = pieces, float(pieces.sum())
        self.V, self.E, self.length, self.phi = V, E, length, phi
        self.n = n
        # The vertex numbers as the polygon was given (its own numbering, from 1).
        given = {tuple(polygon.vertex(k).point): k for k in range(1, n + 1)}
        self.number = [given[tuple(v)] for v in V]

    def locate(self, at):
        """``(piece, fraction)``: piece 2i is side i, 2i + 1 the vertex at its end."""
        w = np.mod(np.asarray(at, dtype=float), 360.0) / 360.0 * self.total
        piece = np.clip(np.searchsorted(self.start, w, side="right") - 1, 0, 2 * self.n - 1)
        size = self.size[piece]
        with np.errstate(invalid="ignore", divide="ignore"):
            fraction = np.where(size > 0, (w - self.start[piece]) / size, 0.0)
        return piece, fraction

    def __call__(self, at):
        """``(points [mm], inward normals, object curvatures [1/mm], None)`` at ``at``."""
        at = np.asarray(at, dtype=float)
        piece, t = self.locate(at)
        side, on_vertex = piece // 2, piece % 2 == 1
        end = (side + 1) % self.n
        point = np.where(on_vertex[..., None], self.V[end],
                         self.V[side] + t[..., None] * self.E[side])
        phi = self.phi[side] + np.where(on_vertex, t * self.size[piece] / self.radius, 0.0)
        normal = np.stack([np.cos(phi), np.sin(phi)], -1)
        # Exactly the side's normal on a side (no rounding through the angle).
        unit = np.stack([-self.E[:, 1], self.E[:, 0]], -1) / self.length[:, None]
        normal = np.where(on_vertex[..., None], normal, unit[side])
        return point, normal, np.where(on_vertex, np.inf, 0.0), None

    def clear_of_ends(self, at, finger_radius) -> np.ndarray:
        """Where a finger of this tip radius [mm] is clear of its piece's ends: a pointed
        one on a side, a flat one on a vertex, each at least :data:`END_GAP` of the piece
        from its ends (at an end a pointed tip falls off the side, a flat one lies along
        it); a round tip rolls from side to vertex, anywhere."""
        piece, t = self.locate(at)
        on_vertex = piece % 2 == 1
        radius = np.broadcast_to(np.asarray(finger_radius, dtype=float), piece.shape)
        inside = (t >= END_GAP) & (t <= 1 - END_GAP)
        return np.where(radius == 0, ~on_vertex & inside,
                        np.where(np.isinf(radius), on_vertex & inside, True))

    def at_of_point(self, point) -> float:
        """The walk's ``at`` [degrees] of a point on a side (a fixed finger's place)."""
        q = np.asarray(point, dtype=float)
        for i in range(self.n):
            r = q - self.V[i]
            t = float(np.dot(r, self.E[i]) / self.length[i] ** 2)
            off = abs(float(self.E[i, 0] * r[1] - self.E[i, 1] * r[0])) / self.length[i]
            if 0.0 < t < 1.0 and off <= 1e-9 * self.radius:
                return float((self.start[2 * i] + t * self.length[i]) / self.total * 360.0)
        raise ValueError("is not inside a side of the polygon")

    def describe(self, at) -> list:
        """Where each ``at`` lands: ``('side', i, point, normal)`` (i counter-clockwise
        from 0) or ``('vertex', number, normal)`` (numbered as the polygon was given)."""
        at = np.atleast_1d(np.asarray(at, dtype=float))
        P, N, _, _ = self(at)
        piece, _ = self.locate(at)
        out = []
        for j, p in enumerate(piece):
            side = int(p) // 2
            if p % 2:
                out.append(("vertex", self.number[(side + 1) % self.n], N[j]))
            else:
                out.append(("side", side, P[j], N[j]))
        return out


class _Problem:
    """The fingers on the outline: variables x (the free fingers' ``at``) to grasps."""

    def __init__(self, outline, fingers, total, least_share=LEAST_SHARE):
        self.least_share = float(least_share)
        self.places = _Places(outline)
        self.d = outline.dimension
        self.fingers = tuple(fingers)
        self.n = len(self.fingers)
        self.total = float(total)
        self.free = [i for i, f in enumerate(self.fingers) if f.at is None]
        per = 1 if self.d == 2 else 2
        self.q = per * len(self.free)
        fixed = np.array([np.zeros(per) if f.at is None else np.atleast_1d(self._fixed(f.at))
                          for f in self.fingers], dtype=float)
        self.fixed = fixed.reshape(self.n, per)
        k = np.array([f.stiffness for f in self.fingers], dtype=float)
        finite = k[np.isfinite(k)]
        self.k, self.k_mean = k, float(finite.mean()) if finite.size else math.inf
        self.tip = np.array([f.radius for f in self.fingers], dtype=float)
        # Fingers alike (the same tip and spring, both free) are interchangeable.
        self.groups = {}
        for i in self.free:
            self.groups.setdefault((self.tip[i], k[i]), []).append(self.free.index(i))

    def _fixed(self, at):
        """A fixed finger's ``at``: on a polygon its polar angle becomes the walk's."""
        if self.places.walk is None:
            return at
        place = self.places.outline.place(at)
        if place.feature != "side":
            raise ValueError(f"a fixed finger on a polygon lies inside a side: at = {at!r} "
                             f"lands on a {place.feature}")
        return self.places.walk.at_of_point(place.point)

    def at(self, x):
        """Every finger's ``at`` [degrees] for x (m, q): (m, n) or (m, n, 2)."""
        x = np.asarray(x, dtype=float)
        per = self.fixed.shape[1]
        A = np.repeat(self.fixed[None], x.shape[0], 0)
        for c, i in enumerate(self.free):
            A[:, i] = x[:, per * c:per * (c + 1)]
        return A[..., 0] if self.d == 2 else A

    def geometry(self, x):
        P, N, _, _ = self.places(self.at(x))
        return P, N

    def derivative(self, x):
        """dP, dN by central differences, each variable moving its own finger only."""
        m = x.shape[0]
        dP = np.zeros((m, self.n, self.d, self.q))
        dN = np.zeros((m, self.n, self.d, self.q))
        per = 1 if self.d == 2 else 2
        h = 1e-4
        # The variables' moves both ways in batches (2, variables, m) of at most BATCH_POINTS
        # places: each row is computed alone, so the same numbers as one move at a time.
        group = max(1, BATCH_POINTS // (2 * m * self.n))
        for first in range(0, self.q, group):
            js = np.arange(first, min(self.q, first + group))
            step = np.zeros((js.size, 1, self.q))
            step[np.arange(js.size), 0, js] = h
            moved = np.stack([x[None] + step, x[None] - step]).reshape(-1, x.shape[1])
            P, N = (v.reshape((2, js.size, m) + v.shape[1:]) for v in self.geometry(moved))
            for k, j in enumerate(js):
                i = self.free[j // per]
                dP[:, i, :, j] = (P[0, k][:, i] - P[1, k][:, i]) / (2 * h)
                dN[:, i, :, j] = (N[0, k][:, i] - N[1, k][:, i]) / (2 * h)
        return dP, dN

    def balance(self, x):
        """``(x on the balanced surface, preloads, ok)``: the least change of ``at``
        [degrees] and of the preloads from equal ones (a preload change of 10 mean
        preloads weighs as one degree)."""
        m = x.shape[0]
        F0 = np.full((m, self.n), self.total / self.n)
        xb, F, ok, _ = restore_balance(self.geometry, self.derivative, x, F0,
                                       np.full(m, 10.0 * self.total / self.n))
        ok &= F.min(axis=1) >= self.least_share * self.total / self.n
        return xb, F, ok

    def grasps(self, x, F):
        P, N, obj, axis = self.places(self.at(x))
        m = x.shape[0]
        k = np.repeat(self.k[None], m, 0)
        if self.d == 2:
            ka = np.repeat(curvature_from_radius(self.tip)[None], m, 0)
            return GraspArray(P, N, ka, obj, k, F, equilibrium_tolerance=1e-6)
        tip = np.repeat(np.repeat(self.tip[None, :, None], 2, 2), m, 0)
        return SpatialGraspArray(P, N, tip, obj, k, F, axis, axis, 1e-6)

    def scores(self, x):
        """``(x balanced, preloads, score (m,), margin, status)``: score = margin / mean
        stiffness (-inf where no balance holds every finger pressing)."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        xb, F, ok = self.balance(x)
        if self.d == 2:  # a flat finger on a straight side is outside the model
            from ..model.curvature import inside_model

            kb = self.places(self.at(xb))[2]
            ka = np.broadcast_to(curvature_from_radius(self.tip), kb.shape)
            ok &= np.all(inside_model(ka, kb), axis=1)
            if self.places.walk is not None:
                ok &= np.all(self.places.walk.clear_of_ends(self.at(xb), self.tip), axis=1)
        score = np.full(x.shape[0], -np.inf)
        status = np.full(x.shape[0], "not held", dtype=object)
        margin = np.full(x.shape[0], np.nan)
        rows = np.flatnonzero(ok)
        if rows.size:
            # The score is the margin: higher order decides only the status of a
            # marginal placement, which the exact placement gets (with the outline).
            v = assess_many(self.grasps(xb[rows], F[rows]), higher_order=False)
            margin[rows] = v.margin
            score[rows] = np.where(np.isnan(v.margin), -np.inf, v.margin / self.k_mean)
            status[rows] = v.status
        return xb, F, score, margin, status

    def canonical(self, x):
        """x with interchangeable fingers sorted (by azimuth in space), angles in [0, 360)."""
        x = np.array(x, dtype=float)
        per = 1 if self.d == 2 else 2
        X = x.reshape(x.shape[0], -1, per)
        X[..., 0] = np.mod(X[..., 0], 360.0)
        for members in self.groups.values():
            sub = X[:, members]
            order = np.argsort(sub[..., 0], axis=1)
            X[:, members] = np.take_along_axis(sub, order[..., None], axis=1)
        return X.reshape(x.shape)


def _gap(a, b, d):
    """Largest difference of ``at`` [degrees], angles on the circle."""
    diff = np.abs(a - b)
    if d == 2:
        diff = np.minimum(diff, 360.0 - diff)
    else:
        diff[..., 0::2] = np.minimum(diff[..., 0::2], 360.0 - diff[..., 0::2])
    return float(np.max(diff)) if diff.size else 0.0


def _hypercube(problem, count, rng):
    q = problem.q
    cube = (np.argsort(rng.random((q, count)), axis=1).T + rng.random((count, q))) / count
    if problem.d == 2:
        return 360.0 * cube
    x = cube.copy()
    x[:, 0::2] = 360.0 * cube[:, 0::2]
    x[:, 1::2] = np.degrees(np.arcsin(2.0 * cube[:, 1::2] - 1.0))
    return x


def _compass(problem, X, step=8.0, smallest=0.01, rounds=200):
    """Batched compass search from every row of X: each round one batch of every row's
    2q neighbours at its step; a row moves to its best better neighbour, else halves."""
    X = np.array(X, dtype=float)
    k, q = X.shape
    X, _, score, _, _ = problem.scores(X)
    steps = np.full(k, step)
    spent = k
    eye = np.eye(q)
    for _ in range(rounds):
        live = np.flatnonzero(steps >= smallest)
        if not live.size:
            break
        moves = np.concatenate([eye, -eye])
        trial = (X[live, None, :] + steps[live, None, None] * moves[None]).reshape(-1, q)
        xb, _, s, _, _ = problem.scores(trial)
        spent += trial.shape[0]
        s = s.reshape(live.size, 2 * q)
        xb = xb.reshape(live.size, 2 * q, q)
        best = np.argmax(s, axis=1)
        better = s[np.arange(live.size), best] > score[live] + 1e-12 * np.abs(score[live])
        for r, i in enumerate(live):
            if better[r]:
                X[i], score[i] = xb[r, best[r]], s[r, best[r]]
            else:
                steps[i] /= 2
    return X, score, spent


def design(outline, fingers, total_preload: float, objective: str = "margin",
           tolerances=None, candidates: int | None = None, starts: int | None = None,
           seed: int = 0, least_share: float = LEAST_SHARE) -> Design:
    """Place fingers on an outline to maximise the scale-free margin (or the tolerance).

    Parameters
    ----------
    outline : graspnb.model.outlines.Outline
        Smooth (:data:`SMOOTH_KINDS`).
    fingers : sequence of Finger
        At least one free (``at`` None); at most 12 in all.
    total_preload : float  [N]
        The balanced preloads' sum (> 0, finite).
    objective : {'margin', 'tolerance'}
    tolerances : graspnb.studies.tolerance.Tolerances, optional
        For ``'tolerance'`` (required there).
    candidates : int, optional
        Latin-hypercube points, 1 to :data:`MAX_CANDIDATES` (default 2048 in the plane,
        4096 in space).
    starts : int, optional
        Distinct candidates refined, 1 to :data:`MAX_STARTS` (default 6 in the plane, 4
        in space).
    seed : int
    least_share : float
        Every finger carries at least this fraction of the mean preload (default
        :data:`LEAST_SHARE`).

    Returns
    -------
    Design

    Raises
    ------
    ValueError
        Bad input, or no placement balances with every finger pressing.
    """
    from scipy.optimize import minimize

    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    if objective == "tolerance" and tolerances is None:
        raise ValueError("the objective 'tolerance' needs tolerances")
    if not (isinstance(total_preload, (int, float)) and math.isfinite(total_preload)
            and total_preload > 0):
        raise ValueError(f"total_preload must be a finite number > 0 [N], got {total_preload!r}")
    if not SMALLEST_PRELOAD <= total_preload <= MAX_PRELOAD:
        raise ValueError(f"total_preload must be between {SMALLEST_PRELOAD:g} and "
                         f"{MAX_PRELOAD:g} N (the verdict's products overflow or underflow "
                         f"beyond), got {total_preload!r}: give forces in another unit")
    if candidates is not None:
        _validate.count(candidates, "candidates", minimum=1, maximum=MAX_CANDIDATES)
    if starts is not None:
        _validate.count(starts, "starts", minimum=1, maximum=MAX_STARTS)
    fingers = tuple(fingers)
    if not 1 <= len(fingers) <= 12:
        raise ValueError(f"give 1 to 12 fingers, got {len(fingers)}")
    problem = _Problem(outline, fingers, total_preload, least_share)
    if not problem.q:
        raise ValueError("every finger is fixed (each has at): nothing to place")
    if not math.isfinite(problem.k_mean):
        raise ValueError("every finger is rigid: the margin is infinite wherever the grasp is "
                         "immobilised; give finite stiffnesses")
    rng = np.random.default_rng(seed)
    count = candidates or (2048 if problem.d == 2 else 4096)
    starts = starts or (6 if problem.d == 2 else 4)
    X0 = _hypercube(problem, count, rng)
    Xb, _, score, _, _ = problem.scores(X0)
    evaluations = count
    good = np.flatnonzero(np.isfinite(score))
    if not good.size:
        raise ValueError(f"none of {count} placements balances with every finger carrying "
                         f"{100 * least_share:g} % of the mean preload or more: these fingers "
                         "cannot hold this object together")
    chosen = []
    canon = problem.canonical(Xb)
    for i in good[np.argsort(-score[good])]:
        if all(_gap(canon[i], canon[j], problem.d) > BASIN for j in chosen):
            chosen.append(i)
        if len(chosen) >= starts:
            break
    # In space the compass stops at a coarser step (twelve variables): the polish goes on.
    X, s, spent = _compass(problem, Xb[chosen], smallest=0.01 if problem.d == 2 else 0.1)
    evaluations += spent
    order = np.argsort(-s)
    # Nelder-Mead polish of the best (scipy), on the balanced surface.
    best_x = X[order[0]]

    def negative(x):
        return -float(problem.scores(x[None])[2][0])

    budget = (60 if problem.d == 2 else 15) * problem.q
    polish = minimize(negative, best_x, method="Nelder-Mead",
                      options={"xatol": 1e-3, "fatol": 1e-10, "maxfev": budget,
                               "initial_simplex": best_x + np.vstack(
                                   [np.zeros(problem.q), 0.5 * np.eye(problem.q)])})
    evaluations += polish.nfev
    if -polish.fun > s[order[0]]:
        X[order[0]] = problem.balance(polish.x[None])[0][0]
        s[order[0]] = -polish.fun
    basins = _basins(problem, X, s)
    placements = [_placement(problem, x, exact=(i == 0)) for i, x in enumerate(basins)]
    if objective == "tolerance":
        from .tolerance import ToleranceModel, nearest_change

        def tolerance_of(p):
            """The nearest-failure distance of a placement (0 where it is not stable)."""
            model = ToleranceModel(_exact_grasp(problem, p), tolerances, problem.tip,
                                   None if problem.d == 3 else _object_radii(problem, p))
            near = nearest_change(model, explore=200)
            value = near.searched if near.distance is None else near.distance
            return (0.0 if near.base_code != 1 else value), near.evaluations

        ranked = []
        for p in placements:
            value, spent = tolerance_of(p)
            evaluations += spent
            ranked.append(Placement(p.at, p.preloads, value, p.margin, p.status, value))
        placements = sorted(ranked, key=lambda p: -p.objective)
        if placements[0] is not ranked[0]:  # placed exactly, and its tolerance there
            exact = _placement(problem, _x_of(problem, placements[0].at), exact=True)
            value, spent = tolerance_of(exact)
            evaluations += spent
            placements[0] = Placement(exact.at, exact.preloads, value, exact.margin,
                                      exact.status, value)
    method = (f"Latin hypercube of {count} placements balanced and judged in one batch "
              f"({good.size} held); batched compass search from the best {len(chosen)} "
              f"distinct ones; Nelder-Mead (scipy) polish of the best; "
              f"{len(placements)} distinct local optima"
              + ("; ranked by the nearest-failure distance" if objective == "tolerance" else ""))
    return Design(placements[0], tuple(placements), objective, count, int(good.size),
                  evaluations, method, fingers, outline, float(total_preload), least_share)


def _basins(problem, X, s):
    """Distinct local optima (symmetric copies with equal values once), best first."""
    order = np.argsort(-s)
    canon = problem.canonical(X)
    out, values = [], []
    for i in order:
        if not np.isfinite(s[i]):
            continue
        near_value = any(abs(s[i] - v) <= 1e-3 * max(abs(v), 1e-12) for v in values)
        if near_value or any(_gap(canon[i], canon[j], problem.d) <= BASIN for j in out):
            continue
        out.append(i)
        values.append(s[i])
    return [X[i] for i in out]


def _x_of(problem, at):
    per = 1 if problem.d == 2 else 2
    return np.concatenate([np.atleast_1d(np.asarray(at[i], dtype=float)).reshape(per)
                           for i in problem.free])


def _object_radii(problem, placement):
    return [float(r) for r in problem.places.exact(placement.at)[2]]


def _exact_grasp(problem, placement):
    """The grasp of a placement with the outline's exact places (an array of one)."""
    P, N, radii, axis = problem.places.exact(placement.at)
    P, N = P[None], N[None]
    F = np.array(placement.preloads)[None]
    k = problem.k[None]
    if problem.d == 2:
        kb = curvature_from_radius(radii)[None]
        ka = curvature_from_radius(problem.tip)[None]
        return GraspArray(P, N, ka, kb, k, F, equilibrium_tolerance=1e-6)
    tip = np.repeat(problem.tip[None, :, None], 2, 2)
    return SpatialGraspArray(P, N, tip, radii[None], k, F, axis[None], axis[None], 1e-6)


def _placement(problem, x, exact=False, tolerance=None):
    """A :class:`Placement` of x; ``exact``: the outline's exact places, the balance
    restored on them, and the preloads of :func:`graspnb.model.balance.balancing_preloads`
    (least change from equal ones at the total)."""
    at = problem.at(np.asarray(x)[None])[0]
    if not exact:
        xb, F, score, margin, status = problem.scores(np.asarray(x)[None])
        if status[0] == "marginal":  # decided at higher order, on the outline itself
            status = assess_many(problem.grasps(xb, F), outline=problem.places.outline).status
        return Placement(_at_tuple(problem, at), tuple(float(f) for f in F[0]),
                         float(score[0]), float(score[0]), str(status[0]), tolerance)
    if problem.d == 2 and problem.places.walk is None:  # balance on the outline itself
        sub = _Problem.__new__(_Problem)
        sub.__dict__.update(problem.__dict__)
        sub.places = _ExactPlaces(problem.places)
        xb, F, ok = sub.balance(np.asarray(x)[None])
        at = sub.at(xb)[0]
    else:
        xb, F, ok = problem.balance(np.asarray(x)[None])
        at = problem.at(xb)[0]
    P, N, _, _ = problem.places.exact(at)
    b = balancing_preloads(P, N, F[0], total=problem.total, tolerance=1e-9)
    if b.preloads is None:  # pragma: no cover - the search's own balance is exact to 1e-12
        b = balancing_preloads(P, N, F[0], total=problem.total, tolerance=1e-6)
    preloads = tuple(float(f) for f in (F[0] if b.preloads is None else b.preloads))
    grasp = _exact_grasp(problem, Placement(_at_tuple(problem, at), preloads, 0, 0, ""))
    v = assess_many(grasp, outline=problem.places.outline)
    score = float(v.margin[0]) / problem.k_mean
    return Placement(_at_tuple(problem, at), preloads, score, score, str(v.status[0]),
                     tolerance)


def _at_tuple(problem, at):
    if problem.d == 2:
        return tuple(float(np.mod(a, 360.0)) for a in at)
    return tuple((float(np.mod(a[0], 360.0)), float(a[1])) for a in at)


class _ExactPlaces:
    """The planar places of a ``_Places``, from the outline itself (slow, exact)."""

    def __init__(self, places):
        self.places, self.walk = places, None

    def __call__(self, at):
        return self.places.batch_exact(at)
