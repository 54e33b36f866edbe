r"""Convex objects with an exact boundary and its curvature, many at once.

The paired survey of chapter 7 draws grasps on five families of objects, each given by its
boundary: at every point a position, the inward unit normal and the signed radius of
curvature :math:`\rho_B` (0 at a vertex, ``inf`` on a straight face):

``'polygon'``
    convex polygons of 3 to 8 vertices on a circle of radius :data:`SIZE` (as the
    original survey): straight faces, sharp vertices;
``'rounded'``
    the same polygons with every vertex rounded by an arc of its own radius, a uniform
    fraction (0.1 to 0.9) of the largest that the two faces beside it allow;
``'ellipse'``
    ellipses of the same area as the circle, aspect ratio log-uniform in [1, 4];
``'superellipse'``
    :math:`|x/a|^p + |y/b|^p = 1`, p log-uniform in [2.5, 6] (rounded rectangles whose
    radius of curvature runs from small at the corners to ``inf`` at the middle of the
    sides), the same aspect ratios;
``'smooth'``
    strictly convex curves from a support function
    :math:`h(\varphi) = R + \sum_{k=2}^{5} (a_k\cos k\varphi + b_k\sin k\varphi)`,
    Gaussian coefficients with standard deviation :math:`0.1R/k^2`, scaled down where
    needed so that the radius of curvature :math:`h + h''` stays above R/4.

Every object is turned by a uniform angle about its centre, which is the origin. The
boundary is parametrised by arc length ``s`` in [0, 1) (the fraction of the perimeter
from a start point), so "a point uniformly along the boundary" is ``s`` uniform. For
curves the arc length is tabulated on :data:`TABLE` points per object (Simpson's rule)
and inverted by Hermite interpolation: the points are exact, and their density along the
boundary is uniform to about 0.5 % (exact for polygons).
Units: mm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate

#: The families of objects, in the order of the book's tables.
FAMILIES = ("polygon", "rounded", "ellipse", "superellipse", "smooth")
#: Circumradius of the polygons [mm]; the curves have the same area as its circle.
SIZE = 30.0
#: Vertex counts of the polygons (uniform over these).
VERTEX_COUNTS = (3, 4, 5, 6, 7, 8)
#: Points of each object's arc-length table (curves). The boundary points themselves are
#: exact; the table only sets how evenly "uniformly along the boundary" spreads them.
TABLE = 64


@dataclass(frozen=True, eq=False)
class Objects:
    """m objects of one family, and where their boundaries are.

    Attributes
    ----------
    family : str
        One of :data:`FAMILIES`.
    parameters : dict of numpy.ndarray
        The family's shape parameters, each of leading dimension m.
    perimeter : numpy.ndarray, shape (m,)  [mm]
    """

    family: str
    parameters: dict
    perimeter: np.ndarray

    def __len__(self):
        return self.perimeter.shape[0]

    def boundary(self, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Points, inward unit normals and radii of curvature at arc-length fractions ``s``.

        Parameters
        ----------
        s : array_like, shape (m, k)
            In [0, 1) (taken modulo 1).

        Returns
        -------
        point : numpy.ndarray, shape (m, k, 2)  [mm]
        normal : numpy.ndarray, shape (m, k, 2)
            Inward: the direction a finger pushes.
        radius : numpy.ndarray, shape (m, k)  [mm]
            Signed radius of curvature, ``inf`` on a straight face.
        """
        s = np.mod(np.asarray(s, dtype=float), 1.0)
        if s.ndim != 2 or s.shape[0] != len(self):
            raise ValueError(f"s must have shape ({len(self)}, k), got {s.shape}")
        return _BOUNDARY[self.family](self.parameters, s)

    def parameter(self, s) -> np.ndarray:
        """The family's own parameter ``u`` (of :meth:`at`) at arc-length fractions ``s``."""
        s = np.mod(np.asarray(s, dtype=float), 1.0)
        if self.family in ("polygon", "rounded"):
            return s
        return _curve_parameter(self.parameters, s) / (2 * np.pi)

    def normal_residual(self, point, u) -> np.ndarray:
        """cross(point - p(u), n(u)) [mm]: zero where the normal line at the family's
        parameter ``u`` (shape (m, k), or (k,) for the same values on every object) passes
        through ``point`` (shape (m, 2))."""
        u = np.mod(np.asarray(u, dtype=float), 1.0)
        if self.family == "smooth":
            return _smooth_normal_residual(self.parameters, np.asarray(point, dtype=float), u)
        if self.family == "ellipse":
            return _ellipse_normal_residual(self.parameters, np.asarray(point, dtype=float),
                                            2 * np.pi * u)
        if self.family == "superellipse":
            return _superellipse_normal_residual(self.parameters,
                                                 np.asarray(point, dtype=float), 2 * np.pi * u)
        if u.ndim == 1:
            u = np.broadcast_to(u, (len(self), u.size))
        p, n, _ = self.at(u)
        r = np.asarray(point, dtype=float)[:, None] - p
        return r[..., 0] * n[..., 1] - r[..., 1] * n[..., 0]

    def normal_at(self, u) -> np.ndarray:
        """Inward unit normals at the family's parameter ``u`` (shape (m, k), or (k,) for
        every object); for the smooth curves without computing the points (the normal is
        the support function's angle)."""
        u = np.mod(np.asarray(u, dtype=float), 1.0)
        if self.family == "smooth":
            # The outward normal points at angle 2 pi u + turn (by angle addition when u is
            # shared: two products instead of a cosine per object and point).
            c, s = np.cos(2 * np.pi * u), np.sin(2 * np.pi * u)
            turn = self.parameters["turn"][:, None]
            ct, st = np.cos(turn), np.sin(turn)
            return -np.stack([c * ct - s * st, s * ct + c * st], axis=-1)
        if u.ndim == 1:
            u = np.broadcast_to(u, (len(self), u.size))
        return self.at(u)[1]

    def at(self, u) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """As :meth:`boundary`, at the family's own parameter ``u`` in [0, 1) (cheaper:
        no arc length; for finding points, such as where a normal passes through a point)."""
        u = np.mod(np.asarray(u, dtype=float), 1.0)
        if self.family in ("polygon", "rounded"):
            return _polygon_boundary(self.parameters, u)
        return _CURVES[self.family](self.parameters, 2 * np.pi * u)


# --- polygons, sharp and rounded -------------------------------------------------------


def _polygon_vertices(rng, m):
    """m convex polygons: a vertex count each, vertices in angular order on the circle."""
    count = rng.choice(np.asarray(VERTEX_COUNTS), size=m)
    V = max(VERTEX_COUNTS)
    gaps = rng.standard_exponential((m, V)) * (np.arange(V)[None, :] < count[:, None])
    angle = 2 * np.pi * np.cumsum(gaps, axis=1) / np.sum(gaps, axis=1, keepdims=True)
    turn = rng.uniform(0.0, 2 * np.pi, (m, 1))
    # Pad past the count with the first vertex: zero-length faces, never drawn.
    angle = np.where(np.arange(V)[None, :] < count[:, None], angle + turn, 2 * np.pi + turn)
    return SIZE * np.stack([np.cos(angle), np.sin(angle)], axis=-1), count


def _polygon_faces(vertices):
    start = vertices
    end = np.roll(vertices, -1, axis=1)
    edge = end - start
    length = np.hypot(edge[..., 0], edge[..., 1])
    return start, edge, length


def _cyclic(array, count, shift):
    """``array[i, (j + shift) mod count[i]]`` for every vertex j (padded ones: themselves)."""
    V = array.shape[1]
    j = np.arange(V)[None, :]
    index = np.where(j < count[:, None], (j + shift) % count[:, None], j)
    return np.take_along_axis(array, index if array.ndim == 2 else index[..., None], axis=1)


def _rounding(vertices, count, fraction):
    """Per vertex: the rounding radius and how far along each face its arc reaches."""
    start, edge, length = _polygon_faces(vertices)
    previous = _cyclic(edge, count, -1)
    previous_length = _cyclic(length, count, -1)
    cos_turn = np.sum(previous * edge, axis=-1) / np.maximum(previous_length * length, 1e-300)
    turn = np.arccos(np.clip(cos_turn, -1.0, 1.0))  # exterior angle at the vertex
    # An arc of radius r tangent to both faces starts r tan(turn / 2) from the vertex.
    reach_max = 0.5 * np.minimum(length, previous_length)
    radius = fraction * reach_max / np.maximum(np.tan(turn / 2), 1e-12)
    valid = np.arange(vertices.shape[1])[None, :] < count[:, None]
    radius = np.where(valid & (length > 0) & (previous_length > 0), radius, 0.0)
    return radius, radius * np.tan(turn / 2), turn


def _polygon_pieces(vertices, count, radius, reach, turn):
    """Everything a boundary point needs, per vertex j: its arc (centre, radius, the normal
    it starts from) and then the straight part of face j; the pieces' cumulative lengths."""
    start, edge, length = _polygon_faces(vertices)
    u = edge / np.maximum(length, 1e-300)[..., None]  # unit direction of face j
    inward = np.stack([-u[..., 1], u[..., 0]], axis=-1)  # counter-clockwise: left is inside
    previous_inward = _cyclic(inward, count, -1)
    # The arc's centre: the vertex moved inward along the bisector of the two normals.
    centre = start + radius[..., None] * (previous_inward + inward) / np.maximum(
        1.0 + np.sum(previous_inward * inward, axis=-1), 1e-300)[..., None]
    arc = radius * turn
    straight = np.maximum(length - reach - _cyclic(reach, count, 1), 0.0)
    pieces = np.stack([arc, straight], axis=-1).reshape(len(count), -1)
    return {"face_start": start + reach[..., None] * u, "u": u, "inward": inward,
            "previous_inward": previous_inward, "centre": centre, "radius": radius,
            "cumulative": np.cumsum(pieces, axis=1)}


def _polygon_boundary(parameters, s):
    cumulative = parameters["cumulative"]
    m, count = cumulative.shape
    total = cumulative[:, -1:]
    at = s * total
    # Which piece each point is on: one searchsorted for every row (the rows' fractions,
    # in [0, 1], shifted apart by 2).
    offset = 2.0 * np.arange(m)[:, None]
    piece = np.searchsorted((cumulative / total + offset).ravel(), (s + offset).ravel(),
                            side="right")
    piece = np.clip(piece.reshape(s.shape) - count * np.arange(m)[:, None], 0, count - 1)
    before = np.take_along_axis(cumulative, piece, axis=1) - np.take_along_axis(
        np.diff(cumulative, axis=1, prepend=0.0), piece, axis=1)
    along = at - before
    vertex = piece // 2
    on_arc = piece % 2 == 0
    rows = np.arange(m)[:, None]
    u, n_face = parameters["u"][rows, vertex], parameters["inward"][rows, vertex]
    p_face = parameters["face_start"][rows, vertex] + along[..., None] * u
    # On vertex j's arc: the outward normal turns counter-clockwise (the way the boundary
    # runs) from that of face j - 1 to that of face j.
    r = parameters["radius"][rows, vertex]
    angle = np.where(r > 0, along / np.where(r > 0, r, 1.0), 0.0)
    c, sn = np.cos(angle), np.sin(angle)
    out0 = -parameters["previous_inward"][rows, vertex]
    out = np.stack([c * out0[..., 0] - sn * out0[..., 1], sn * out0[..., 0] + c * out0[..., 1]],
                   axis=-1)
    p_arc = parameters["centre"][rows, vertex] + r[..., None] * out
    point = np.where(on_arc[..., None], p_arc, p_face)
    normal = np.where(on_arc[..., None], -out, n_face)
    return point, normal, np.where(on_arc, r, np.inf)


def _polygons(rng, m, rounded: bool):
    vertices, count = _polygon_vertices(rng, m)
    fraction = rng.uniform(0.1, 0.9, vertices.shape[:2]) if rounded else np.zeros(
        vertices.shape[:2])
    radius, reach, turn = _rounding(vertices, count, fraction)
    parameters = {"vertices": vertices, "count": count,
                  **_polygon_pieces(vertices, count, radius, reach, turn)}
    return Objects("rounded" if rounded else "polygon", parameters,
                   parameters["cumulative"][:, -1].copy())


# --- curves ----------------------------------------------------------------------------


def _turned(points, angle):
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    return np.stack([c * points[..., 0] - s * points[..., 1],
                     s * points[..., 0] + c * points[..., 1]], axis=-1)


def _ellipse_at(parameters, t):
    a, b, turn = parameters["a"][:, None], parameters["b"][:, None], parameters["turn"]
    c, s = np.cos(t), np.sin(t)
    gradient = np.hypot(c / a, s / b)
    outward = np.stack([c / (a * gradient), s / (b * gradient)], axis=-1)
    radius = (a**2 * s**2 + b**2 * c**2) ** 1.5 / (a * b)
    return (_turned(np.stack([a * c, b * s], axis=-1), turn), -_turned(outward, turn), radius)


def _ellipse_normal_residual(parameters, meet, t):
    """:meth:`Objects.normal_residual` of ellipses without their points: in the ellipse's
    frame, cross(meet - p, n) with p = (a cos t, b sin t) and n along -(cos t / a, sin t / b)."""
    a, b = parameters["a"][:, None], parameters["b"][:, None]
    turn_c, turn_s = np.cos(parameters["turn"])[:, None], np.sin(parameters["turn"])[:, None]
    mx = turn_c * meet[:, :1] + turn_s * meet[:, 1:]
    my = -turn_s * meet[:, :1] + turn_c * meet[:, 1:]
    c, s = np.cos(t), np.sin(t)
    return -(mx * s / b - my * c / a + c * s * (b / a - a / b)) / np.hypot(c / a, s / b)


def _superellipse_angle(p, u):
    """cos t and sin t of the superellipse's angle t at its own parameter u.

    The angle t of x = a cos(t)^(2/p), y = b sin(t)^(2/p) crowds the points near the axes
    (dy/dt is infinite at t = 0 for p > 2); in each quadrant, t = (pi/2) f(x) with
    f(x) = x^q / (x^q + (1 - x)^q), q = p/2, spaces them about evenly. The cosine and sine
    come from the quadrant's own angle, f or 1 - f whichever is small, so that a point near
    an axis keeps its small coordinate (pi + 1e-19 would round to pi).
    """
    quadrant = np.floor(u / (np.pi / 2))
    x = np.clip(u / (np.pi / 2) - quadrant, 0.0, 1.0)
    lo, hi = x ** (p / 2), (1.0 - x) ** (p / 2)
    near_start = x < 0.5
    small = np.where(near_start, lo, hi) / (lo + hi) * (np.pi / 2)
    cos_small, sin_small = np.cos(small), np.sin(small)
    ct = np.where(near_start, cos_small, sin_small)
    st = np.where(near_start, sin_small, cos_small)
    q = np.mod(quadrant, 4)
    c = np.select([q == 0, q == 1, q == 2], [ct, -st, -ct], st)
    s = np.select([q == 0, q == 1, q == 2], [st, ct, -st], -ct)
    return c, s


def _superellipse_points(parameters, u):
    """The points alone (for the arc-length table), in the superellipse's own frame."""
    a, b, p = (parameters[k][:, None] for k in ("a", "b", "p"))
    c, s = _superellipse_angle(p, u)
    return np.stack([a * np.sign(c) * np.abs(c) ** (2.0 / p),
                     b * np.sign(s) * np.abs(s) ** (2.0 / p)], axis=-1)


def _superellipse_normal_residual(parameters, meet, u):
    """:meth:`Objects.normal_residual` of superellipses: in their own frame, without the
    curvature (the gradient of |x/a|^p + |y/b|^p gives the normal)."""
    a, b, p = (parameters[k][:, None] for k in ("a", "b", "p"))
    turn_c, turn_s = np.cos(parameters["turn"])[:, None], np.sin(parameters["turn"])[:, None]
    mx = turn_c * meet[:, :1] + turn_s * meet[:, 1:]
    my = -turn_s * meet[:, :1] + turn_c * meet[:, 1:]
    c, s = _superellipse_angle(p, u)
    uu, vv = np.abs(c) ** (2.0 / p), np.abs(s) ** (2.0 / p)
    fx = np.sign(c) * c**2 / np.where(uu > 0, uu, 1.0) / a
    fy = np.sign(s) * s**2 / np.where(vv > 0, vv, 1.0) / b
    rx, ry = mx - a * np.sign(c) * uu, my - b * np.sign(s) * vv
    # cross(meet - p, n) with n = -(fx, fy) / |(fx, fy)|
    return -(rx * fy - ry * fx) / np.hypot(fx, fy)


def _superellipse_at(parameters, u):
    a, b, p = (parameters[k][:, None] for k in ("a", "b", "p"))
    turn = parameters["turn"]
    c, s = _superellipse_angle(p, u)
    # |x/a| = |cos t|^(2/p), so |x/a|^(p-1) = cos^2 / |x/a| and |x/a|^(p-2) = cos^2 / |x/a|^2:
    # one power per coordinate (p > 2, so both vanish where the coordinate does).
    u = np.abs(c) ** (2.0 / p)
    v = np.abs(s) ** (2.0 / p)
    x, y = a * np.sign(c) * u, b * np.sign(s) * v
    u_safe, v_safe = np.where(u > 0, u, 1.0), np.where(v > 0, v, 1.0)
    fx = p / a * np.sign(c) * c**2 / u_safe
    fy = p / b * np.sign(s) * s**2 / v_safe
    fxx = p * (p - 1) / a**2 * c**2 / u_safe**2
    fyy = p * (p - 1) / b**2 * s**2 / v_safe**2
    gradient = np.hypot(fx, fy)
    curvature = (fxx * fy**2 + fyy * fx**2) / gradient**3
    with np.errstate(divide="ignore"):
        radius = np.where(curvature > 0, 1.0 / curvature, np.inf)
    outward = np.stack([fx, fy], axis=-1) / gradient[..., None]
    return (_turned(np.stack([x, y], axis=-1), turn), -_turned(outward, turn), radius)


_HARMONICS = np.arange(2, 6)


def _harmonics(parameters, phi, orders):
    """sum_k k^j (a_k - i b_k) exp(i k phi) for each j in ``orders``, shape (m, p) each.

    ``phi`` of shape (p,) is the same for every curve: then the sums are one matrix product.
    """
    c = parameters["a"] - 1j * parameters["b"]  # (m, K)
    k = _HARMONICS.astype(float)
    if phi.ndim == 1:
        waves = np.exp(1j * np.multiply.outer(k, phi))  # (K, p)
        return [(c * k**order) @ waves for order in orders]
    z = np.exp(1j * phi)
    power = z ** int(_HARMONICS[0])
    sums = [0.0] * len(orders)
    for j, kj in enumerate(k):
        term = c[:, j:j + 1] * power
        sums = [total + kj**order * term for total, order in zip(sums, orders, strict=True)]
        power = power * z
    return sums


def _smooth_normal_residual(parameters, meet, u):
    """Where the normal line of a smooth curve passes through ``meet``: with p = h u + h' u'
    (u the outward normal), cross(meet - p, u) = 0 is meet . u' - h' = 0, a trigonometric
    polynomial that needs no point of the curve."""
    phi = 2 * np.pi * u  # the own parameter; the meeting point is turned into its frame
    c, s = np.cos(parameters["turn"])[:, None], np.sin(parameters["turn"])[:, None]
    mx, my = c * meet[:, :1] + s * meet[:, 1:], -s * meet[:, :1] + c * meet[:, 1:]
    (s1,) = _harmonics(parameters, phi, (1,))
    return -mx * np.sin(phi) + my * np.cos(phi) + s1.imag


def _smooth_at(parameters, phi):
    R, turn = parameters["R"][:, None], parameters["turn"]
    # With c_k = a_k - i b_k: h = R + Re sum c_k z^k, h' = -Im sum k c_k z^k and
    # h'' = -Re sum k^2 c_k z^k, z = exp(i phi) (powers by multiplication, not cosines).
    s0, s1, s2 = _harmonics(parameters, phi, (0, 1, 2))
    h = R + s0.real
    dh = -s1.imag
    d2h = -s2.real
    u = np.stack([np.cos(phi), np.sin(phi)], axis=-1)  # the outward normal
    du = np.stack([-np.sin(phi), np.cos(phi)], axis=-1)
    point = h[..., None] * u + dh[..., None] * du
    return _turned(point, turn), -_turned(u, turn), h + d2h


_CURVES = {"ellipse": _ellipse_at, "superellipse": _superellipse_at, "smooth": _smooth_at}


def _arc_table(family, parameters, m):
    """Arc length and speed ds/dt at TABLE + 1 parameter values t of each curve, 0 to 2 pi.

    The speed is known in closed form for the ellipse (its semi-axes) and for the smooth
    curves (the radius of curvature: ds = rho dphi); for the superellipse it is the
    points' central difference. Each table step is integrated by Simpson's rule.
    """
    t = np.linspace(0.0, 2 * np.pi, 2 * TABLE + 1)  # nodes and the midpoints between them
    if family == "ellipse":
        a, b = parameters["a"][:, None], parameters["b"][:, None]
        speed = np.sqrt(a**2 * np.sin(t) ** 2 + b**2 * np.cos(t) ** 2)
    elif family == "smooth":
        s0, s2 = _harmonics(parameters, t, (0, 2))
        speed = parameters["R"][:, None] + s0.real - s2.real  # h + h''
    else:
        # The superellipse: the points' central difference, on the first quadrant only (the
        # parametrisation is mirrored in each: quadrant k at x is quadrant 0 at 1 - x for
        # odd k, at x for even k).
        h = 1e-6
        quarter = t[: t.size // 4 + 1]
        shape = (m, quarter.size)
        ahead = _superellipse_points(parameters, np.broadcast_to(quarter + h, shape))
        behind = _superellipse_points(parameters, np.broadcast_to(quarter - h, shape))
        q0 = np.hypot(*(ahead - behind).transpose(2, 0, 1)) / (2 * h)
        mirrored = q0[:, ::-1]
        speed = np.concatenate([q0, mirrored[:, 1:], q0[:, 1:], mirrored[:, 1:]], axis=1)
    dt = 2 * np.pi / TABLE
    steps = dt / 6 * (speed[:, :-2:2] + 4 * speed[:, 1::2] + speed[:, 2::2])
    arc = np.concatenate([np.zeros((m, 1)), np.cumsum(steps, axis=1)], axis=1)
    return arc, speed[:, ::2].copy()


def _curve_boundary(family):
    def boundary(parameters, s):
        return _CURVES[family](parameters, _curve_parameter(parameters, s))

    return boundary


def _curve_parameter(parameters, s):
    """The curve's own parameter (in [0, 2 pi)) at arc-length fractions s, row by row.

    Between two table nodes t(s) is the cubic Hermite interpolant with the exact slopes
    dt/ds = 1/speed at the nodes, so the points spread along the boundary with the local
    density right to about 1e-4 (a straight line between nodes would be off by up to 25 %
    on a superellipse of 64 nodes).
    """
    arc, speed = parameters["arc"], parameters["speed"]
    total = arc[:, -1:]
    cumulative = arc / total  # 0 ... 1 per row
    m, table = cumulative.shape
    # One searchsorted for every row: rows shifted apart by 2 (their values are in [0, 1]).
    offset = 2.0 * np.arange(m)[:, None]
    index = np.searchsorted((cumulative + offset).ravel(), (s + offset).ravel(), side="right")
    index = np.clip(index.reshape(s.shape) - 1 - table * np.arange(m)[:, None], 0, table - 2)
    low = np.take_along_axis(cumulative, index, axis=1)
    high = np.take_along_axis(cumulative, index + 1, axis=1)
    x = (s - low) / np.maximum(high - low, 1e-300)
    dt = 2 * np.pi / (table - 1)
    # Slopes of t against x in units of the cell: (cell's arc length / dt) / speed.
    mean_speed = (high - low) * total / dt
    m0 = mean_speed / np.take_along_axis(speed, index, axis=1)
    m1 = mean_speed / np.take_along_axis(speed, index + 1, axis=1)
    H = (x**3 - 2 * x**2 + x) * m0 + (3 * x**2 - 2 * x**3) + (x**3 - x**2) * m1
    return (index + H) * dt


def _aspect(rng, m):
    stretch = np.exp(rng.uniform(0.0, 0.5 * math.log(4.0), m))
    return SIZE * stretch, SIZE / stretch


def _curves(rng, m, family):
    turn = rng.uniform(0.0, 2 * np.pi, m)
    if family in ("ellipse", "superellipse"):
        a, b = _aspect(rng, m)
        parameters = {"a": a, "b": b, "turn": turn}
        if family == "superellipse":
            parameters["p"] = np.exp(rng.uniform(math.log(2.5), math.log(6.0), m))
    else:
        R = np.full(m, SIZE)
        sigma = 0.1 * SIZE / _HARMONICS.astype(float) ** 2
        a = rng.standard_normal((m, _HARMONICS.size)) * sigma
        b = rng.standard_normal((m, _HARMONICS.size)) * sigma
        # Keep h + h'' >= R / 4: scale the harmonics down where they would reach below.
        phi = np.linspace(0.0, 2 * np.pi, TABLE, endpoint=False)
        k = _HARMONICS
        angle = np.multiply.outer(k, phi)  # (K, TABLE): the same for every curve
        bend = a @ ((1 - k**2)[:, None] * np.cos(angle)) + b @ ((1 - k**2)[:, None]
                                                               * np.sin(angle))
        worst = np.max(-bend, axis=1)
        scale = np.where(worst > 0.75 * R, 0.75 * R / np.maximum(worst, 1e-300), 1.0)
        parameters = {"R": R, "a": a * scale[:, None], "b": b * scale[:, None], "turn": turn}
    parameters["arc"], parameters["speed"] = _arc_table(family, parameters, m)
    return Objects(family, parameters, parameters["arc"][:, -1])


_BOUNDARY = {"polygon": _polygon_boundary, "rounded": _polygon_boundary,
             **{name: _curve_boundary(name) for name in _CURVES}}


def sample_objects(family: str, count: int, rng) -> Objects:
    """``count`` objects of a family (see the module docstring for the distributions).

    Parameters
    ----------
    family : {'polygon', 'rounded', 'ellipse', 'superellipse', 'smooth'}
    count : int
        At least 1.
    rng : numpy.random.Generator
    """
    _validate.choice(family, "object", FAMILIES)
    m = _validate.count(count, "count", minimum=1)
    if family in ("polygon", "rounded"):
        return _polygons(rng, m, family == "rounded")
    return _curves(rng, m, family)
