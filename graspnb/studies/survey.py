r"""A survey of random grasps: how likely is a grasp with pointed or flat tips to be stable?

The paper concludes from one example that "grasps with pointed fingers are more
likely to be stable than grasps with flat finger tips". This module turns the
claim into a statistic: it samples planar frictionless grasps that could occur,
many at once as a :class:`~graspnb.GraspArray`, and counts the stable ones with
:func:`~graspnb.assess_many` (or, for contacts that stick, with the model of
:mod:`graspnb.model.friction`), with a 95% Wilson interval.

Two distributions (both documented in full in :func:`sample_grasps`) show how
much the answer depends on the choice:

``'uniform'``
    Vertices uniformly on a circle, contacts uniformly along the boundary, flat
    fingers' forces uniformly over their vertex's normal cone, preloads
    uniformly over the cone of balancing preloads, stiff fingers.
``'central'``
    Vertices on ellipses of aspect ratio up to 4, contacts near the middle of
    their face or cone, the balancing preloads closest to equal ones, softer
    fingers.

No part of this module imports sympy: a survey of 200,000 grasps is numpy alone.
Units: mm, N, rad.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .. import _validate
from ..model.friction import FRICTIONS
from ..model.grasp import GraspArray
from ..model.stability import assess_many
from ._chunks import chunk_sizes, run_chunks, stream
from .statistics import wilson_interval

TIPS = ("pointed", "flat", "mixed")
STIFFNESSES = ("finite", "rigid")
DISTRIBUTIONS = ("uniform", "central")

#: Circumradius of the sampled objects [mm] (the semi-axes' geometric mean for ellipses).
OBJECT_SIZE = 30.0
#: Mean preload of a sampled grasp [N].
MEAN_PRELOAD = 3.0
#: Vertex counts of the sampled polygons (uniform over these).
VERTEX_COUNTS = (3, 4, 5, 6, 7, 8)
#: A contact with less than this fraction of the largest preload is about to separate.
MIN_PRELOAD_RATIO = 0.01

# Per distribution: range of the static indentation F_n0 / k_n relative to the object size
# (log-uniform), range of k_t / k_n for contacts that stick (log-uniform), largest aspect
# ratio of the ellipse the vertices lie on, and the share of a vertex's normal cone (about
# its middle) that a flat finger's force direction is drawn from.
_SETTINGS = {
    "uniform": {"indentation": (1e-3, 1e-1), "tangential": (0.1, 1.0), "aspect": 1.0,
                "cone": 1.0},
    "central": {"indentation": (1e-2, 1.0), "tangential": (0.01, 1.0), "aspect": 4.0,
                "cone": 0.5},
}


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _take(array, index):
    """``array[i, index[i, j]]`` for an array (m, V, 2) and indices (m, n): shape (m, n, 2)."""
    return np.take_along_axis(array, index[..., None], axis=1)


@dataclass(frozen=True, eq=False)
class Polygons:
    """Convex polygons, counter-clockwise, padded to the largest vertex count.

    Attributes
    ----------
    vertices : numpy.ndarray, shape (m, V, 2)  [mm]
        Rows past ``count`` repeat the last vertex.
    count : numpy.ndarray of int, shape (m,)
    """

    vertices: np.ndarray
    count: np.ndarray

    def __len__(self):
        return self.count.shape[0]

    def contains(self, points) -> np.ndarray:
        """Shape (m, k): points (m, k, 2) [mm] strictly inside their polygon."""
        V = self.vertices.shape[1]
        j = np.arange(V)
        nxt = np.where(j[None, :] + 1 < self.count[:, None], j[None, :] + 1, 0)
        edge = _take(self.vertices, nxt) - self.vertices
        rel = points[:, :, None, :] - self.vertices[:, None, :, :]
        side = edge[:, None, :, 0] * rel[..., 1] - edge[:, None, :, 1] * rel[..., 0]
        valid = (j[None, :] < self.count[:, None])[:, None, :]
        return np.all((side > 0) | ~valid, axis=-1)


def _left(v):
    """v turned by +90 degrees: for a counter-clockwise edge, the inward normal's direction."""
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def _angle_between(a, b):
    """Signed angle [rad] from unit vectors a to b."""
    return np.arctan2(_cross(a, b), np.sum(a * b, axis=-1))


def _gather(vertices, index):
    """``vertices[i, index[i, j] mod V]``: shape (g, n, 2)."""
    g, V, _ = vertices.shape
    flat = (index % V) + V * np.arange(g)[:, None]
    return vertices.reshape(-1, 2)[flat]


def _face_at(vertices, face):
    """Start, edge and inward unit normal of faces ``face`` (g, n)."""
    start = _gather(vertices, face)
    edge = _gather(vertices, face + 1) - start
    return start, edge, _left(edge) / np.hypot(edge[..., 0], edge[..., 1])[..., None]


def _cone_at(vertices, vertex):
    """Vertex, the inward normal of the face before it, and the normal cone's angle [rad]."""
    here = _gather(vertices, vertex)
    before = here - _gather(vertices, vertex - 1)
    after = _gather(vertices, vertex + 1) - here
    n_before = _left(before) / np.hypot(before[..., 0], before[..., 1])[..., None]
    n_after = _left(after) / np.hypot(after[..., 0], after[..., 1])[..., None]
    return here, n_before, _angle_between(n_before, n_after)


def _polygon_vertices(rng, g, V, distribution):
    """g random convex polygons of V vertices: angular order on a circle or an ellipse."""
    # Sorted uniform angles on a circle have Dirichlet(1, ..., 1) spacings: no sort needed.
    gaps = np.cumsum(rng.standard_exponential((g, V)), axis=1)
    angle = (2 * np.pi) * gaps / gaps[:, -1:]
    # Points on an ellipse in the order of their parameter make a convex polygon (an affine
    # image of one inscribed in a circle); the semi-axes keep the circle's area.
    x, y = np.cos(angle), np.sin(angle)
    aspect = _SETTINGS[distribution]["aspect"]
    if aspect > 1:
        stretch = np.exp(rng.uniform(0.0, 0.5 * math.log(aspect), g))[:, None]
        x, y = x * stretch, y / stretch
    turn = rng.uniform(0.0, 2 * np.pi, g)[:, None]
    c, s = OBJECT_SIZE * np.cos(turn), OBJECT_SIZE * np.sin(turn)
    return np.stack([c * x - s * y, s * x + c * y], axis=-1)


def _pick(rng, weights):
    """One index per row with probability proportional to ``weights`` (g, k) >= 0."""
    cumulative = np.cumsum(weights, axis=1)
    u = rng.random(weights.shape[0]) * cumulative[:, -1]
    index = np.sum(cumulative <= u[:, None], axis=1)
    return np.minimum(index, weights.shape[1] - 1)


def _pointed_contacts(rng, vertices, n, distribution):
    """Points on faces and the faces' inward normals, shape (g, n, 2) each."""
    g, V, _ = vertices.shape
    if distribution == "uniform":  # uniformly along the boundary
        edge = np.roll(vertices, -1, axis=1) - vertices
        cumulative = np.cumsum(np.hypot(edge[..., 0], edge[..., 1]), axis=1)
        u = rng.random((g, n)) * cumulative[:, -1:]
        face = np.minimum(np.sum(cumulative[:, None, :] <= u[..., None], axis=-1), V - 1)
        start, edge, inward = _face_at(vertices, face)
        length = np.hypot(edge[..., 0], edge[..., 1])
        before = np.take_along_axis(cumulative, face, axis=1) - length
        along = np.clip((u - before) / length, 0.0, 1.0)
    else:  # a face uniformly, then near its middle
        face = rng.integers(0, V, (g, n))
        start, edge, inward = _face_at(vertices, face)
        along = rng.beta(2.0, 2.0, (g, n))
    return start + along[..., None] * edge, inward


def _flat_vertices(rng, pointed, V):
    """Vertex index per contact, distinct among the flat ones (while there are enough)."""
    g = pointed.shape[0]
    order = np.argsort(rng.random((g, V)), axis=1)
    rank = np.cumsum(~pointed, axis=1) - 1
    return np.take_along_axis(order, np.maximum(rank, 0) % V, axis=1)


def _rotate(v, angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


def _flat_contacts(rng, vertices, vertex, distribution):
    """Force directions uniformly over (the middle share of) each vertex's normal cone."""
    share = _SETTINGS[distribution]["cone"]
    here, start, opening = _cone_at(vertices, vertex)
    turn = opening * (0.5 - share / 2 + share * rng.random(vertex.shape))
    return here, _rotate(start, turn)


def three_force_preloads(n0, n1, n2):
    """Balancing preloads of three forces through one point: f_i ~ n_j x n_k (cyclic), sum > 0."""
    n0, n1, n2 = np.broadcast_arrays(n0, n1, n2)
    f = np.stack([_cross(n1, n2), _cross(n2, n0), _cross(n0, n1)], axis=-1)
    return np.where(np.sum(f, axis=-1, keepdims=True) < 0, -f, f)


def usable_preloads(f):
    """Shape (m,): every preload positive and none below MIN_PRELOAD_RATIO of the largest."""
    top = np.max(f, axis=-1)
    return (top > 0) & (np.min(f, axis=-1) >= MIN_PRELOAD_RATIO * top)


def _usable_with(n0, n1, n2):
    """Three concurrent forces along n0 (g,), n1 (g,), n2 (g, V): usable preloads?

    The preloads are (n1 x n2, n2 x n0, n0 x n1) up to one sign (:func:`_three_forces`).
    """
    c = _cross(n0, n1)[:, None]
    a = n1[:, None, 0] * n2[..., 1] - n1[:, None, 1] * n2[..., 0]
    b = n2[..., 0] * n0[:, None, 1] - n2[..., 1] * n0[:, None, 0]
    low = np.minimum(np.minimum(np.abs(a), np.abs(b)), np.abs(c))
    high = np.maximum(np.maximum(np.abs(a), np.abs(b)), np.abs(c))
    return (a * c > 0) & (b * c > 0) & (low >= MIN_PRELOAD_RATIO * high)


def _third_tip(rng, vertices, meet, n0, n1, distribution):
    """Contact 3 as a pointed tip: the foot of the meeting point on a face it lies on."""
    edge = np.roll(vertices, -1, axis=1) - vertices
    length2 = np.sum(edge * edge, axis=-1)
    along = np.sum((meet[:, None] - vertices) * edge, axis=-1) / length2
    inward = _left(edge) / np.sqrt(length2)[..., None]
    usable = (along > 0) & (along < 1) & _usable_with(n0, n1, inward)
    face = _pick(rng, usable * (np.sqrt(length2) if distribution == "uniform" else 1.0))
    rows = np.arange(len(face))
    foot = vertices[rows, face] + along[rows, face][:, None] * edge[rows, face]
    return foot, inward[rows, face], usable[rows, face]


def _third_flat(rng, vertices, meet, n0, n1, taken, distribution):
    """Contact 3 as a flat finger: a free vertex whose line to the meeting point lies in
    (the drawn share of) its normal cone, pointing the way that lies there."""
    share = _SETTINGS[distribution]["cone"]
    g, V, _ = vertices.shape
    _, cone_from, opening = _cone_at(vertices, np.broadcast_to(np.arange(V), (g, V)))
    towards = meet[:, None] - vertices
    towards = towards / np.hypot(towards[..., 0], towards[..., 1])[..., None]
    along_cone = _angle_between(cone_from, towards) / opening
    # The opposite direction sits half a turn away, at along_cone -/+ pi / opening.
    flip = along_cone - np.sign(along_cone) * np.pi / opening
    lo, hi = 0.5 - share / 2, 0.5 + share / 2
    forward = (along_cone > lo) & (along_cone < hi)
    backward = (flip > lo) & (flip < hi)
    d = np.where(backward[..., None], -towards, towards)
    usable = (forward | backward) & ~taken & _usable_with(n0, n1, d)
    corner = _pick(rng, usable.astype(float))
    rows = np.arange(len(corner))
    return vertices[rows, corner], d[rows, corner], usable[rows, corner], corner


def _third_contact(rng, vertices, position, direction, pointed, vertex, distribution):
    """Contact 3 among the placements whose line of action passes through the meeting point
    of contacts 1 and 2 and whose preloads are usable; returns whether there is one."""
    n0, n1 = direction[:, 0], direction[:, 1]
    det = _cross(n0, n1)
    ok = np.abs(det) > 1e-9
    meet = position[:, 0] + (_cross(position[:, 1] - position[:, 0], n1)
                             / np.where(ok, det, 1.0))[:, None] * n0
    for tip in (True, False):
        rows = np.flatnonzero(pointed[:, 2] == tip)
        if rows.size == 0:
            continue
        if tip:
            p, d, good = _third_tip(rng, vertices[rows], meet[rows], n0[rows], n1[rows],
                                    distribution)
        else:
            taken = np.zeros((rows.size, vertices.shape[1]), dtype=bool)
            for c in (0, 1):
                taken[np.arange(rows.size), vertex[rows, c]] |= ~pointed[rows, c]
            p, d, good, vertex[rows, 2] = _third_flat(rng, vertices[rows], meet[rows],
                                                      n0[rows], n1[rows], taken, distribution)
        position[rows, 2], direction[rows, 2] = p, d
        ok[rows] &= good
    return ok


def _null_space(W):
    """Orthonormal basis (g, n, n - 3) of the null space of wrench matrices W (g, 3, n).

    Spanned by the cofactor vectors of columns {0, 1, 2, j}; their orthonormalisation
    fails only where columns 0-2 are dependent, which the balance check catches.
    """
    g, _, n = W.shape
    a, b, c = W[:, :, 0], W[:, :, 1], W[:, :, 2]

    def det3(x, y, z):
        return np.sum(x * np.cross(y, z), axis=-1)

    basis = []
    for j in range(3, n):
        d = W[:, :, j]
        v = np.zeros((g, n))
        v[:, 0] = det3(b, c, d)
        v[:, 1] = -det3(a, c, d)
        v[:, 2] = det3(a, b, d)
        v[:, j] = -det3(a, b, c)
        basis.append(v)
    if n == 4:
        v = basis[0]
        return (v / np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1e-300))[..., None]
    return np.linalg.qr(np.stack(basis, axis=-1))[0]


def null_space_preloads(rng, position, direction, distribution):
    """Balancing preloads from the null space of the 3 x n wrench matrix, and which are usable.

    'uniform': for n = 4 and 5 a direction uniformly over the part of the null space's
    unit sphere where all preloads are positive (exactly, by the arc of positive
    preloads); beyond, the projection onto the null space of preloads drawn uniformly
    from [1, 2] each: the balancing preloads nearest to them, which stay positive (and
    above :data:`MIN_PRELOAD_RATIO` of the largest) at a rate that falls only slowly
    with n (rejection on the sphere instead accepts 0.1 % at n = 10 and almost nothing
    beyond). 'central': the projection
    of equal preloads onto it.
    """
    g, n, _ = position.shape
    W = np.stack([direction[..., 0], direction[..., 1], _cross(position, direction)], axis=1)
    Q = _null_space(W)
    if distribution == "central":
        f = np.einsum("gnk,gk->gn", Q, Q.sum(axis=1))
    elif n == 4:
        f = Q[..., 0]
    elif n == 5:
        # f(alpha) = Q (cos alpha, sin alpha) > 0 on an arc: each preload is positive on a
        # half circle about phi_i; seen from phi_0 the arc is (max lo_i, min hi_i).
        phi = np.arctan2(Q[..., 1], Q[..., 0])
        rel = np.angle(np.exp(1j * (phi - phi[:, :1])))
        lo = np.max(np.maximum(-np.pi / 2, rel - np.pi / 2), axis=1)
        hi = np.min(np.minimum(np.pi / 2, rel + np.pi / 2), axis=1)
        alpha = phi[:, 0] + lo + rng.random(g) * np.maximum(hi - lo, 0.0)
        f = np.einsum("gnk,gk->gn", Q, np.stack([np.cos(alpha), np.sin(alpha)], axis=-1))
    else:
        u = rng.uniform(1.0, 2.0, (g, n))
        f = np.einsum("gnk,gk->gn", Q, np.einsum("gnk,gn->gk", Q, u))
    f = np.where(np.sum(f, axis=1, keepdims=True) < 0, -f, f)
    # A degenerate basis gives no null vector: check that the preloads balance.
    scale = np.max(np.abs(W), axis=(1, 2)) * np.sum(np.abs(f), axis=1)
    balanced = np.max(np.abs(np.einsum("gkn,gn->gk", W, f)), axis=1) <= 1e-12 * scale
    return f, balanced


def _tip_pattern(rng, tips, vertices, n):
    """Shape (m, n): True where a contact is pointed; ``vertices`` (m,) bounds the flat ones.

    'mixed': uniformly among the patterns with both kinds and no more flat fingers
    than the polygon has vertices (each flat finger needs its own vertex): the number
    of flat fingers k with probability proportional to C(n, k), then which ones.
    """
    m = vertices.shape[0]
    if tips == "pointed":
        return np.ones((m, n), dtype=bool)
    if tips == "flat":
        return np.zeros((m, n), dtype=bool)
    k = np.arange(1, n)
    log_weight = np.array([math.lgamma(n + 1) - math.lgamma(j + 1) - math.lgamma(n - j + 1)
                           for j in k])
    weights = np.exp(log_weight - log_weight.max())[None, :] * (k[None, :] <= vertices[:, None])
    flat = 1 + _pick(rng, weights)
    order = np.argsort(rng.random((m, n)), axis=1)
    return np.argsort(order, axis=1) >= flat[:, None]


def _geometry(rng, pointed, V, distribution):
    """Contacts and preloads on g polygons of V vertices; arrays and the usable rows."""
    g, n = pointed.shape
    vertices = _polygon_vertices(rng, g, V, distribution)
    vertex = _flat_vertices(rng, pointed, V)
    if pointed.all():
        position, direction = _pointed_contacts(rng, vertices, n, distribution)
    elif not pointed.any():
        position, direction = _flat_contacts(rng, vertices, vertex, distribution)
    else:
        tip_pos, tip_dir = _pointed_contacts(rng, vertices, n, distribution)
        flat_pos, flat_dir = _flat_contacts(rng, vertices, vertex, distribution)
        position = np.where(pointed[..., None], tip_pos, flat_pos)
        direction = np.where(pointed[..., None], tip_dir, flat_dir)
    if n == 3:
        ok = _third_contact(rng, vertices, position, direction, pointed, vertex, distribution)
        f = three_force_preloads(direction[:, 0], direction[:, 1], direction[:, 2])
    else:
        f, ok = null_space_preloads(rng, position, direction, distribution)
    ok &= np.sum(~pointed, axis=1) <= V  # distinct vertices for the flat fingers
    ok &= usable_preloads(f) & np.all(np.isfinite(f), axis=1)
    return vertices, position, direction, f, ok


@dataclass(frozen=True, eq=False)
class SampledGrasps:
    """Random grasps in equilibrium and where they came from.

    Attributes
    ----------
    grasps : GraspArray
        m grasps of n frictionless contacts (pointed: K_A = inf, K_B = 0 on a face;
        flat: K_A = 0, K_B = inf at a vertex).
    polygons : Polygons
        The grasped objects.
    pointed : numpy.ndarray of bool, shape (m, n)
    tangential_stiffness : numpy.ndarray, shape (m, n)  [N/mm]
        :math:`k_t` for contacts that stick (``inf`` where rigid).
    acceptance : float
        Share of the drawn candidates that were in equilibrium with usable preloads.
    """

    grasps: GraspArray
    polygons: Polygons
    pointed: np.ndarray
    tangential_stiffness: np.ndarray
    acceptance: float


#: Sampling gives up (with the measured rate) below this share of usable candidates.
MIN_ACCEPTANCE = 1e-3


def _check_contacts(tips, n):
    if n > MAX_CONTACTS:
        raise ValueError(f"contacts must be an integer from 3 to {MAX_CONTACTS}, got {n}")
    if tips == "flat" and n > max(VERTEX_COUNTS):
        raise ValueError(f"contacts: {n} flat fingers need {n} distinct vertices, and the "
                         f"polygons have at most {max(VERTEX_COUNTS)}; use --tips pointed or "
                         f"mixed, or at most {max(VERTEX_COUNTS)} contacts")


def _candidates(rng, tips, n, m, distribution):
    """m candidates, built group by group of vertex count; the usable ones as one tuple
    (vertices padded to the largest count, count, pointed, position, direction, f), in
    the order they were drawn."""
    count = rng.choice(np.asarray(VERTEX_COUNTS), size=m)
    pointed = _tip_pattern(rng, tips, count, n)
    V_max = max(VERTEX_COUNTS)
    kept, drawn_at = [], []
    for V in VERTEX_COUNTS:
        mine = count == V
        if not mine.any():
            continue
        vertices, position, direction, f, ok = _geometry(rng, pointed[mine], V, distribution)
        vertices = vertices[ok]
        padded = np.concatenate([vertices, np.repeat(vertices[:, -1:], V_max - V, axis=1)],
                                axis=1)
        kept.append((padded, np.full(len(vertices), V), pointed[mine][ok], position[ok],
                     direction[ok], f[ok]))
        drawn_at.append(np.flatnonzero(mine)[ok])
    # Back in the order drawn: the caller keeps the first ones it needs, and taking them
    # group by group would keep the polygons with few vertices (biasing every sample whose
    # last batch is cut short).
    order = np.argsort(np.concatenate(drawn_at), kind="stable")
    return tuple(np.concatenate([part[i] for part in kept])[order] for i in range(6))


def sample_stiffness(rng, m, n, stiffness, distribution):
    """Normal and tangential stiffness [N/mm] of m grasps of n contacts."""
    if stiffness == "rigid":
        return np.full((m, n), np.inf), np.full((m, n), np.inf)
    low, high = _SETTINGS[distribution]["indentation"]
    indentation = np.exp(rng.uniform(math.log(low), math.log(high), (m, n))) * OBJECT_SIZE
    k = MEAN_PRELOAD / indentation
    low, high = _SETTINGS[distribution]["tangential"]
    return k, k * np.exp(rng.uniform(math.log(low), math.log(high), (m, n)))


def sample_grasps(tips: str = "mixed", contacts: int = 3, samples: int = 1000, seed=0,
                  stiffness: str = "finite", distribution: str = "uniform") -> SampledGrasps:
    r"""Random planar frictionless grasps in equilibrium, as arrays.

    The object is a convex polygon; fingers touch its boundary; the preloads
    are positive and balance. Candidates are drawn in batches and kept when
    they satisfy every condition below (rejection sampling, so the kept ones
    follow the conditional distribution). Everything is vectorised; the same
    ``seed`` gives the same grasps.

    **Object.** The vertex count is uniform over :data:`VERTEX_COUNTS`; the
    vertices lie in angular order on a circle of radius :data:`OBJECT_SIZE`
    (``'uniform'``), or on an ellipse of the same area whose aspect ratio is
    log-uniform in [1, 4] (``'central'``), at angles drawn uniformly and
    sorted; the whole is turned by a uniform angle.

    **Tips.** ``'pointed'``: every contact is a sharp tip on a face, pushing
    along the face's inward normal. ``'flat'``: every contact is a flat finger
    on a vertex (distinct vertices), pushing along a direction inside the
    vertex's normal cone, so the finger's face touches the polygon at that
    vertex only. ``'mixed'``: each contact pointed or flat, uniformly over the
    :math:`2^n - 2` patterns with both kinds.

    **Where.** ``'uniform'``: a pointed tip uniformly along the boundary (a face
    with probability proportional to its length, then uniformly on it); a flat
    finger's direction uniformly over the normal cone. ``'central'``: a face
    uniformly, the position Beta(2, 2) along it (towards the middle); the
    direction uniformly over the middle half of the cone. Vertices for flat
    fingers are drawn uniformly without replacement.

    **Equilibrium.** With three contacts the lines of action must meet in one
    point: contacts 1 and 2 are drawn as above, and contact 3 is the one on its
    drawn face (or vertex) whose line of action passes through their meeting
    point (rejected when that point is off the face, or the direction outside
    the drawn part of the cone). Its preloads are then fixed up to scale. With
    more contacts the balancing preloads form the null space of the 3 x n
    wrench matrix; ``'uniform'`` draws a direction uniformly over its unit
    sphere, ``'central'`` takes the projection of equal preloads onto it.
    Kept are preloads that are all positive, none below
    :data:`MIN_PRELOAD_RATIO` times the largest (such a contact is about to
    separate), scaled to a mean of :data:`MEAN_PRELOAD`.

    **Stiffness.** ``'finite'``: each contact's static indentation
    :math:`F_{n0}/k_n` is log-uniform over [1e-3, 1e-1] times the object size
    (``'uniform'``, 0.03 to 3 mm) or [1e-2, 1] times it (``'central'``), with
    :math:`F_{n0}` the mean preload; a sticking contact's :math:`k_t/k_n` is
    log-uniform in [0.1, 1] or [0.01, 1]. ``'rigid'``: every :math:`k_n` (and
    :math:`k_t`) infinite.

    Parameters
    ----------
    tips : {'pointed', 'flat', 'mixed'}
    contacts : int
        n >= 3 (two frictionless contacts never hold a polygon).
    samples : int
        m >= 1.
    seed : int or numpy.random.Generator
    stiffness : {'finite', 'rigid'}
    distribution : {'uniform', 'central'}

    Returns
    -------
    SampledGrasps
    """
    _validate.choice(tips, "tips", TIPS)
    n = _validate.count(contacts, "contacts", 3)
    m = _validate.count(samples, "samples", 1)
    _validate.choice(stiffness, "stiffness", STIFFNESSES)
    _validate.choice(distribution, "distribution", DISTRIBUTIONS)
    _check_contacts(tips, n)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(
        _validate.count(seed, "seed", 0))
    kept, drawn, have = [], 0, 0
    largest = min(200_000, max(1024, chunk_size(n) * 8))
    batch = min(max(2 * m, 1024), largest)
    while have < m:
        part = _candidates(rng, tips, n, batch, distribution)
        drawn += batch
        kept.append(part)
        have += len(part[1])
        rate = have / drawn
        if drawn >= 20_000 and rate < MIN_ACCEPTANCE:
            raise ValueError(f"contacts: only {have} of {drawn} candidates ({rate:.2g}) of "
                             f"{n} contacts ({tips} tips, {distribution}) balance with usable "
                             "preloads; this distribution cannot be sampled in bounded time")
        batch = int(min(max(1.2 * (m - have) / max(rate, 1e-12), 1024), largest))
    vertices, count, pointed, position, direction, f = (
        np.concatenate([part[i] for part in kept])[:m] for i in range(6))
    f = MEAN_PRELOAD * f / np.mean(f, axis=1, keepdims=True)
    k, k_t = sample_stiffness(rng, m, n, stiffness, distribution)
    grasps = GraspArray(position, direction, np.where(pointed, np.inf, 0.0),
                        np.where(pointed, 0.0, np.inf), k, f)
    return SampledGrasps(grasps, Polygons(vertices, count), pointed, k_t, have / drawn)



#: Grasps per chunk of a survey of up to 10 contacts: each chunk has its own random
#: stream (spawned from the seed), so the numbers do not depend on how many processes
#: share the work. More contacts take smaller chunks (:func:`chunk_size`).
CHUNK = 25_000
#: Most contacts per sampled grasp (the null space of the balance has n - 3 dimensions;
#: 100 contacts take about 2 s per 4000 candidates).
MAX_CONTACTS = 100
#: A survey estimated to take longer than this [s] is refused before it starts.
MAX_SECONDS = 3600.0
#: Measured cost of a survey per grasp and contact on one worker [s] (sampling and the
#: verdict; about 30 us per three-contact grasp here, benchmarks/RESULTS.md).
SECONDS_PER_CONTACT = 1e-5


def chunk_size(contacts: int) -> int:
    """Grasps per chunk: :data:`CHUNK` up to 10 contacts, fewer beyond (memory ~ n^2)."""
    return CHUNK if contacts <= 10 else max(250, int(CHUNK * 100 / contacts**2))


def estimate_seconds(contacts: int, samples: int, workers: int = 1) -> float:
    """About how long :func:`survey` takes [s], for refusing a run up front."""
    return SECONDS_PER_CONTACT * contacts * samples / max(1, min(workers, 2))


@dataclass(frozen=True)
class SurveyResult:
    """Fraction of stable grasps in a sample, with its 95% Wilson interval.

    Attributes
    ----------
    tips, friction, stiffness, distribution : str
    contacts, samples, stable : int
        ``stable`` counts verdicts ``'stable'`` or ``'immobilised'``.
    fraction : float
    ci95 : (float, float)
    seconds : float
        Wall time of sampling and classifying [s].
    statuses : dict
        Count of every verdict status (see :data:`graspnb.model.words.STATUSES`).
    acceptance : float
        Share of the drawn candidates that were in equilibrium with usable preloads.
    """

    tips: str
    contacts: int
    friction: str
    stiffness: str
    distribution: str
    samples: int
    stable: int
    fraction: float
    ci95: tuple
    seconds: float
    statuses: dict
    acceptance: float

    def as_dict(self) -> dict:
        return {"tips": self.tips, "contacts": self.contacts, "friction": self.friction,
                "stiffness": self.stiffness, "distribution": self.distribution,
                "samples": self.samples, "stable": self.stable, "fraction": self.fraction,
                "ci95": list(self.ci95), "seconds": self.seconds,
                "statuses": dict(self.statuses), "acceptance": self.acceptance}


def classify(sampled: SampledGrasps, friction: str = "none"):
    """Verdicts on sampled grasps: frictionless, or with every contact sticking.

    Returns
    -------
    graspnb.StabilityArray
    """
    _validate.choice(friction, "friction", FRICTIONS)
    if friction == "none":
        return assess_many(sampled.grasps)
    from ..model.friction import assess_sticking  # sympy-free numeric path, imported on demand

    return assess_sticking(sampled.grasps, sampled.tangential_stiffness, np.inf)


def _survey_chunk(tips, contacts, friction, samples, seed_sequence, stiffness, distribution):
    rng = np.random.default_rng(seed_sequence)
    sampled = sample_grasps(tips, contacts, samples, rng, stiffness, distribution)
    status = classify(sampled, friction).status
    names, counts = np.unique(status, return_counts=True)
    return dict(zip(names.tolist(), counts.tolist(), strict=True)), sampled.acceptance


def survey(tips: str = "mixed", contacts: int = 3, friction: str = "none",
           samples: int = 200_000, seed: int = 0, stiffness: str = "finite",
           distribution: str = "uniform", workers: int = 1) -> SurveyResult:
    """Sample grasps (:func:`sample_grasps`) and count the stable ones.

    Parameters
    ----------
    tips : {'pointed', 'flat', 'mixed'}
    contacts : int
        At least 3.
    friction : {'none', 'stick'}
        ``'stick'``: every contact sticks and rolls (:mod:`graspnb.model.friction`), with the
        sampled tangential stiffness and tips that do not turn.
    samples : int
    seed : int
        The same seed gives the same numbers, for any ``workers``.
    stiffness : {'finite', 'rigid'}
    distribution : {'uniform', 'central'}
    workers : int
        Processes that share the chunks of :data:`CHUNK` grasps (1: this one only).

    Returns
    -------
    SurveyResult
    """
    _validate.choice(tips, "tips", TIPS)
    n = _validate.count(contacts, "contacts", 3)
    _validate.choice(friction, "friction", FRICTIONS)
    m = _validate.count(samples, "samples", 1)
    seed = _validate.count(seed, "seed", 0)
    _validate.choice(stiffness, "stiffness", STIFFNESSES)
    _validate.choice(distribution, "distribution", DISTRIBUTIONS)
    workers = _validate.count(workers, "workers", 1)
    _check_contacts(tips, n)
    seconds = estimate_seconds(n, m, workers)
    if seconds > MAX_SECONDS:
        raise ValueError(f"samples: a survey of {m} grasps of {n} contacts would take about "
                         f"{seconds:.3g} s on {workers} worker(s), more than the "
                         f"{MAX_SECONDS:.0f} s allowed; at most about "
                         f"{int(MAX_SECONDS / seconds * m)} samples")
    start = time.perf_counter()
    sizes = chunk_sizes(m, chunk_size(n))
    jobs = [(tips, n, friction, size, stream(seed, i), stiffness, distribution)
            for i, size in enumerate(sizes)]
    results = run_chunks(_survey_chunk, jobs, workers)
    statuses: dict = {}
    for counts, _ in results:
        for name, count in counts.items():
            statuses[name] = statuses.get(name, 0) + count
    stable = statuses.get("stable", 0) + statuses.get("immobilised", 0)
    acceptance = float(np.average([a for _, a in results], weights=sizes))
    return SurveyResult(tips, n, friction, stiffness, distribution, m, stable, stable / m,
                        wilson_interval(stable, m), time.perf_counter() - start,
                        dict(sorted(statuses.items())), acceptance)
