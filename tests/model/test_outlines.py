"""Exact outlines (graspnb.model.outlines) against independent derivations.

The references are computed here at 30 digits with mpmath, from closed forms derived by
hand (circle, ellipse, polygon, cylinder, box), from sympy's derivatives of the implicit
surface (superellipse curvature, ellipsoid shape operator), and from Green's theorem
integrated numerically (the rounded polygon's centroid): none of them uses the module's
own formulas.
"""

import math
import re
from fractions import Fraction

import mpmath as mp
import numpy as np
import pytest
import sympy as sp

from graspnb.model import outlines as ol
from graspnb.studies import ellipsoids

#: Placement must match the references to this (relative to the size; relative radii).
EXACT = 1e-12
DPS = 30


# --- references ------------------------------------------------------------------------


def mpv(v):
    return [mp.mpf(float(x)) for x in v]


def ray(at):
    """The unit direction of ``at`` [degrees] at 30 digits."""
    if np.ndim(at) == 0:
        a = mp.pi * mp.mpf(float(at)) / 180
        return [mp.cos(a), mp.sin(a)]
    az, el = (mp.pi * mp.mpf(float(x)) / 180 for x in at)
    return [mp.cos(el) * mp.cos(az), mp.cos(el) * mp.sin(az), mp.sin(el)]


def norm(v):
    return mp.sqrt(sum(x * x for x in v))


def unit(v):
    n = norm(v)
    return [x / n for x in v]


def dot(u, v):
    return sum(a * b for a, b in zip(u, v, strict=True))


def cross2(u, v):
    return u[0] * v[1] - u[1] * v[0]


def turn(v, angle):
    c, s = mp.cos(angle), mp.sin(angle)
    return [c * v[0] - s * v[1], s * v[0] + c * v[1]]


def ref(point, normal, feature, radius=None, radii=None, direction=None, cone=None):
    return {"point": point, "normal": normal, "feature": feature, "radius": radius,
            "radii": radii, "direction": direction, "cone": cone}


def circle_ref(centre, R, at):
    u = ray(at)
    c = mpv(centre)
    return ref([c[i] + R * u[i] for i in range(2)], [-x for x in u], "curve", mp.mpf(R))


def ellipse_ref(centre, axes, angle, at):
    """The ray meets the ellipse at the parametric angle t with (a cos t, b sin t) along it;
    rho = (a^2 sin^2 t + b^2 cos^2 t)^(3/2) / (a b)."""
    a, b = mpv(axes)
    th = mp.mpf(float(angle))
    w = turn(ray(at), -th)
    scale = 1 / mp.sqrt((w[0] / a) ** 2 + (w[1] / b) ** 2)
    x, y = w[0] * scale, w[1] * scale
    t = mp.atan2(y / b, x / a)
    rho = (a**2 * mp.sin(t) ** 2 + b**2 * mp.cos(t) ** 2) ** mp.mpf(1.5) / (a * b)
    outward = unit([mp.cos(t) / a, mp.sin(t) / b])
    c = mpv(centre)
    p = turn([a * mp.cos(t), b * mp.sin(t)], th)
    return ref([c[0] + p[0], c[1] + p[1]], [-v for v in turn(outward, th)], "curve", rho)


def _superellipse_derivatives(p):
    """F = (x/a)^p + (y/b)^p - 1 in the first quadrant and its derivatives, by sympy."""
    x, y, a, b = sp.symbols("x y a b", positive=True)
    P = sp.nsimplify(p) if float(p).is_integer() else sp.Rational(p)
    F = (x / a) ** P + (y / b) ** P - 1
    parts = [sp.diff(F, x), sp.diff(F, y), sp.diff(F, x, 2), sp.diff(F, x, y), sp.diff(F, y, 2)]
    return [sp.lambdify((x, y, a, b), e, modules="mpmath") for e in parts]


def superellipse_ref(centre, axes, p, angle, at):
    a, b = mpv(axes)
    pp = mp.mpf(float(p))
    th = mp.mpf(float(angle))
    w = turn(ray(at), -th)
    r = ((abs(w[0]) / a) ** pp + (abs(w[1]) / b) ** pp) ** (-1 / pp)
    X, Y = abs(w[0]) * r, abs(w[1]) * r
    Fx, Fy, Fxx, Fxy, Fyy = (f(X, Y, a, b) for f in _superellipse_derivatives(p))
    gradient = mp.sqrt(Fx**2 + Fy**2)
    kappa = (Fxx * Fy**2 - 2 * Fxy * Fx * Fy + Fyy * Fx**2) / gradient**3
    sx, sy = mp.sign(w[0]) or 1, mp.sign(w[1]) or 1
    outward = turn([sx * Fx / gradient, sy * Fy / gradient], th)
    c = mpv(centre)
    point = turn([sx * X, sy * Y], th)
    return ref([c[0] + point[0], c[1] + point[1]], [-v for v in outward], "curve",
               mp.inf if kappa == 0 else 1 / kappa)


def exact_ccw(vertices):
    V = [(Fraction(float(x)), Fraction(float(y))) for x, y in vertices]
    n = len(V)
    area2 = sum(V[k][0] * V[(k + 1) % n][1] - V[(k + 1) % n][0] * V[k][1] for k in range(n))
    return (V if area2 > 0 else V[::-1]), area2


def exact_centroid(vertices):
    V, _ = exact_ccw(vertices)
    n = len(V)
    w = [V[k][0] * V[(k + 1) % n][1] - V[(k + 1) % n][0] * V[k][1] for k in range(n)]
    A = sum(w)
    return tuple(sum((V[k][i] + V[(k + 1) % n][i]) * w[k] for k in range(n)) / (3 * A)
                 for i in range(2))


def polygon_ref(vertices, at):
    """The ray from the exact centroid and the side it crosses (or the vertex it hits)."""
    V, _ = exact_ccw(vertices)
    n = len(V)
    c = [mp.mpf(x.numerator) / x.denominator for x in exact_centroid(vertices)]
    u = ray(at)
    P = [[mp.mpf(x.numerator) / x.denominator - c[i] for i, x in enumerate(v)] for v in V]
    for k in range(n):
        a, b = P[k], P[(k + 1) % n]
        e = [b[0] - a[0], b[1] - a[1]]
        den = cross2(u, e)
        if den == 0:
            continue
        t, s = cross2(a, e) / den, cross2(a, u) / den
        if t > 0 and -mp.mpf(10) ** -25 <= s <= 1 + mp.mpf(10) ** -25:
            point = [c[0] + t * u[0], c[1] + t * u[1]]
            return ref(point, unit([-e[1], e[0]]), "side", mp.inf)
    raise AssertionError("no side met")  # pragma: no cover


def rounded_ref_geometry(vertices, r):
    """Arc centres (at distance r from both sides), tangent points and the area centroid
    by Green's theorem (mpmath quadrature over the arcs and straight parts)."""
    V, _ = exact_ccw(vertices)
    V = [[mp.mpf(x.numerator) / x.denominator for x in v] for v in V]
    n = len(V)
    r = mp.mpf(r)
    N = [unit([-(V[(k + 1) % n][1] - V[k][1]), V[(k + 1) % n][0] - V[k][0]]) for k in range(n)]
    C, Tin, Tout = [], [], []
    for k in range(n):
        # N_{k-1} . (C - V_k) = r and N_k . (C - V_k) = r
        m = mp.matrix([N[k - 1], N[k]])
        d = mp.lu_solve(m, mp.matrix([r, r]))
        C.append([V[k][0] + d[0], V[k][1] + d[1]])
        Tin.append([C[k][i] - r * N[k - 1][i] for i in range(2)])
        Tout.append([C[k][i] - r * N[k][i] for i in range(2)])
    arcs = []
    for k in range(n):
        start = mp.atan2(-N[k - 1][1], -N[k - 1][0])
        stop = mp.atan2(-N[k][1], -N[k][0])
        while stop < start:
            stop += 2 * mp.pi
        arcs.append((start, stop))
    area = mx = my = mp.mpf(0)
    for k in range(n):
        (cx, cy), (s0, s1) = C[k], arcs[k]
        area += mp.quad(lambda t, cx=cx: (cx + r * mp.cos(t)) * r * mp.cos(t), [s0, s1])
        mx += mp.quad(lambda t, cx=cx: (cx + r * mp.cos(t)) ** 2 / 2 * r * mp.cos(t), [s0, s1])
        my += mp.quad(lambda t, cy=cy: (cy + r * mp.sin(t)) ** 2 / 2 * r * mp.sin(t), [s0, s1])
        a, b = Tout[k], Tin[(k + 1) % n]
        dx, dy = b[0] - a[0], b[1] - a[1]
        area += mp.quad(lambda s, a=a, dx=dx, dy=dy: (a[0] + s * dx) * dy, [0, 1])
        mx += mp.quad(lambda s, a=a, dx=dx, dy=dy: (a[0] + s * dx) ** 2 / 2 * dy, [0, 1])
        my -= mp.quad(lambda s, a=a, dx=dx, dy=dy: (a[1] + s * dy) ** 2 / 2 * dx, [0, 1])
    return {"C": C, "Tin": Tin, "Tout": Tout, "N": N, "arcs": arcs,
            "centroid": [mx / area, my / area], "r": r}


def rounded_ref(vertices, r, at):
    g = rounded_ref_geometry(vertices, r)
    c, u, rr = g["centroid"], ray(at), g["r"]
    n = len(g["C"])
    for k in range(n):
        w = [g["C"][k][i] - c[i] for i in range(2)]
        disc = rr**2 - cross2(u, w) ** 2
        if disc < 0:
            continue
        t = dot(u, w) + mp.sqrt(disc)
        d = [(t * u[i] - w[i]) / rr for i in range(2)]
        o_prev, o_next = [-x for x in g["N"][k - 1]], [-x for x in g["N"][k]]
        if cross2(o_prev, d) >= 0 and cross2(d, o_next) >= 0:
            return ref([c[i] + t * u[i] for i in range(2)], [-x for x in d], "arc", rr)
    for k in range(n):
        a = [g["Tout"][k][i] - c[i] for i in range(2)]
        b = [g["Tin"][(k + 1) % n][i] - c[i] for i in range(2)]
        e = [b[0] - a[0], b[1] - a[1]]
        den = cross2(u, e)
        if den <= 0:
            continue
        t, s = cross2(a, e) / den, cross2(a, u) / den
        if 0 <= s <= 1:
            return ref([c[i] + t * u[i] for i in range(2)], g["N"][k], "side", mp.inf)
    raise AssertionError("no piece met")  # pragma: no cover


def rational_rotation(q):
    """An exactly orthogonal rotation (rows) from an integer quaternion."""
    w, x, y, z = (sp.Integer(v) for v in q)
    s = w * w + x * x + y * y + z * z
    return sp.Matrix([[w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)],
                      [2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)],
                      [2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z]]
                     ) / s


def ellipsoid_ref(semi, rows, centre, at):
    """Principal curvatures: the eigenvalues of P H P / |grad F| for the implicit surface
    F(p) = sum ((axis_i . (p - c)) / a_i)^2 - 1, by sympy's gradient and Hessian."""
    p = sp.symbols("p0:3")
    R = sp.Matrix(rows)
    c = [sp.Rational(float(v)) for v in centre]
    a = [sp.Rational(float(v)) for v in semi]
    body = R * sp.Matrix([p[i] - c[i] for i in range(3)])
    F = sum((body[i] / a[i]) ** 2 for i in range(3)) - 1
    grad = sp.lambdify(p, [sp.diff(F, v) for v in p], modules="mpmath")
    hess = sp.lambdify(p, [[sp.diff(F, v, w) for w in p] for v in p], modules="mpmath")
    u = ray(at)
    Rm = [[mp.mpf(sp.Rational(R[i, j]).p) / sp.Rational(R[i, j]).q for j in range(3)]
          for i in range(3)]
    am = [mp.mpf(float(v)) for v in semi]
    t = 1 / mp.sqrt(sum((dot(Rm[i], u) / am[i]) ** 2 for i in range(3)))
    cm = mpv(centre)
    point = [cm[i] + t * u[i] for i in range(3)]
    g = grad(*point)
    n = unit(g)
    H = mp.matrix(hess(*point))
    P = mp.eye(3) - mp.matrix(n) * mp.matrix(n).T
    W = P * H * P / norm(g)
    values, vectors = mp.eigsy(W)
    order = sorted(range(3), key=lambda i: -values[i])
    k1, k2 = values[order[0]], values[order[1]]
    first = [vectors[i, order[0]] for i in range(3)]
    return ref(point, [-x for x in n], "surface", radii=(1 / k1, 1 / k2), direction=first)


def sphere_ref(centre, R, at):
    u = ray(at)
    c = mpv(centre)
    return ref([c[i] + R * u[i] for i in range(3)], [-x for x in u], "surface",
               radii=(mp.mpf(R), mp.mpf(R)))


def cylinder_ref(centre, axis, R, L, at):
    k = unit(mpv(axis))
    u = ray(at)
    z = dot(u, k)
    radial = [u[i] - z * k[i] for i in range(3)]
    rl = norm(radial)
    side = R / rl if rl > 0 else mp.inf
    cap = (mp.mpf(L) / 2) / abs(z) if z != 0 else mp.inf
    c = mpv(centre)
    if side < cap:
        rho = unit(radial)
        around = [k[1] * rho[2] - k[2] * rho[1], k[2] * rho[0] - k[0] * rho[2],
                  k[0] * rho[1] - k[1] * rho[0]]
        return ref([c[i] + side * u[i] for i in range(3)], [-x for x in rho], "side",
                   radii=(mp.mpf(R), mp.inf), direction=around)
    s = mp.sign(z)
    return ref([c[i] + cap * u[i] for i in range(3)], [-s * x for x in k], "cap",
               radii=(mp.inf, mp.inf))


def box_ref(centre, sides, rows, at):
    u = ray(at)
    Rm = [mpv(r) for r in rows]
    w = [dot(Rm[i], u) for i in range(3)]
    h = [mp.mpf(float(s)) / 2 for s in sides]
    t = [h[i] / abs(w[i]) if w[i] != 0 else mp.inf for i in range(3)]
    i = min(range(3), key=lambda j: t[j])
    c = mpv(centre)
    return ref([c[j] + t[i] * u[j] for j in range(3)], [-mp.sign(w[i]) * x for x in Rm[i]],
               "face", radii=(mp.inf, mp.inf))


# --- comparing a place with a reference ---------------------------------------------------


def errors(place, expected, size):
    """Relative errors of a place against a reference (asserting the exact parts)."""
    with mp.workdps(DPS):
        out = {}
        out["point"] = float(norm([mp.mpf(float(a)) - b for a, b in zip(
            place.point, expected["point"], strict=True)]) / size)
        assert place.feature == expected["feature"]
        if expected["normal"] is None:
            assert place.normal is None
        else:
            out["normal"] = float(norm([mp.mpf(float(a)) - b for a, b in zip(
                place.normal, expected["normal"], strict=True)]))
        got = [place.object_radius] if expected["radii"] is None else list(place.object_radii)
        want = [expected["radius"]] if expected["radii"] is None else list(expected["radii"])
        # Curvatures per the size, relative where above 1 (a radius of 1e63 mm on an
        # 80 mm object is flat to 1e-62).
        worst = 0.0
        for g, w in zip(got, want, strict=True):
            if w == 0:
                assert g == 0, (g, w)
                continue
            kg = 0 if g == math.inf else size / mp.mpf(g)
            kw = 0 if w == mp.inf else size / w
            worst = max(worst, float(abs(kg - kw) / max(1, abs(kw))))
        out["radius"] = worst
        if expected["direction"] is not None and expected["radii"] is not None and abs(
                want[0] / want[1] - 1) > 1e-6:
            d = mpv(place.object_direction)
            e = expected["direction"]
            out["direction"] = float(norm([d[1] * e[2] - d[2] * e[1], d[2] * e[0] - d[0] * e[2],
                                           d[0] * e[1] - d[1] * e[0]]))
        return out


def assert_exact(place, expected, size):
    found = errors(place, expected, size)
    assert max(found.values()) <= EXACT, found
    return found


# --- the cases -------------------------------------------------------------------------------

PENTAGON = [[-20.0, -12.0], [25.0, -15.0], [31.0, 9.5], [4.0, 27.0], [-26.0, 14.0]]
QUAD = [[-30.0, -20.0], [35.0, -25.0], [28.0, 22.0], [-24.0, 18.0]]
STAR = [[0.0, 30.0], [8.0, 8.0], [30.0, 0.0], [8.0, -8.0], [0.0, -30.0], [-8.0, -8.0],
        [-30.0, 0.0], [-8.0, 8.0]]
ELLIPSOID_ROWS = rational_rotation((1, 2, 3, 4))
CORNER = math.degrees(math.atan2(25.0, 40.0))  # the superellipse's diagonal


def _superellipse(p, angle=0.2, axes=(40.0, 25.0)):
    return ol.Superellipse([3.0, -2.0], axes, p, angle)


PLANAR_CASES = [
    ("circle", lambda: ol.Circle([5.0, -3.0], 30.0),
     lambda at: circle_ref([5.0, -3.0], 30.0, at), [0, 90, 180, 270, 37.5, -123.4, 1e-3]),
    ("ellipse", lambda: ol.Ellipse([0.0, 0.0], (40.0, 25.0)),
     lambda at: ellipse_ref([0, 0], (40, 25), 0.0, at), [0, 90, 180, 270, 17.3, 200.0, 359.999]),
    ("ellipse turned", lambda: ol.Ellipse([1.5, 2.5], (40.0, 25.0), 0.3),
     lambda at: ellipse_ref([1.5, 2.5], (40, 25), 0.3, at), [0, 17.19, 90, 200.0, -60]),
    ("superellipse p=4", lambda: ol.Superellipse([0.0, 0.0], (40.0, 25.0), 4.0),
     lambda at: superellipse_ref([0, 0], (40, 25), 4, 0.0, at),
     [0, 90, 180, 270, 1e-3, CORNER, CORNER + 0.5, CORNER - 3, 150.0]),
    ("superellipse p=2.5 turned", lambda: _superellipse(2.5),
     lambda at: superellipse_ref([3, -2], (40, 25), 2.5, 0.2, at), [0, 11.46, 45, 100, 250]),
    ("superellipse p=7.3 turned", lambda: _superellipse(7.3),
     lambda at: superellipse_ref([3, -2], (40, 25), 7.3, 0.2, at),
     [0, CORNER + 11.46, 44.0, 91.0, 300.0]),
    ("superellipse p=2", lambda: _superellipse(2.0),
     lambda at: ellipse_ref([3, -2], (40, 25), 0.2, at), [0, 33.0, 145.0]),
    ("superellipse p=40", lambda: ol.Superellipse([0.0, 0.0], (30.0, 30.0), 40.0),
     lambda at: superellipse_ref([0, 0], (30, 30), 40, 0.0, at), [0.0, 10.0, 44.0, 45.0, 89.0]),
    ("polygon", lambda: ol.Polygon(PENTAGON),
     lambda at: polygon_ref(PENTAGON, at), [0, 45, 100.0, 170.0, 250.0, 300.0, 359.0]),
    ("polygon clockwise", lambda: ol.Polygon(PENTAGON[::-1]),
     lambda at: polygon_ref(PENTAGON, at), [10.0, 135.0, 280.0]),
    ("star polygon", lambda: ol.Polygon(STAR),
     lambda at: polygon_ref(STAR, at), [10.0, 60.0, 95.0, 200.0, 300.0]),
    ("rounded polygon", lambda: ol.RoundedPolygon(QUAD, 6.0),
     lambda at: rounded_ref(QUAD, 6.0, at), [0.0, 30.0, 37.0, 90.0, 140.0, 215.0, 320.0, 335.0]),
    ("rounded square", lambda: ol.RoundedPolygon([[-10, -10], [10, -10], [10, 10], [-10, 10]], 4),
     lambda at: rounded_ref([[-10, -10], [10, -10], [10, 10], [-10, 10]], 4, at),
     [0.0, 30.0, 45.0, 90.0, 200.0]),
]

SPATIAL_CASES = [
    ("ellipsoid", lambda: ol.Ellipsoid([40.0, 30.0, 20.0]),
     lambda at: ellipsoid_ref([40, 30, 20], sp.eye(3), [0, 0, 0], at),
     [[0, 0], [90, 0], [0, 90], [0, -90], [30, 20], [200, -60], [123.4, 5.6]]),
    ("ellipsoid turned", lambda: ol.Ellipsoid(
        [40.0, 30.0, 20.0], np.array(ELLIPSOID_ROWS, dtype=float), [1.0, -2.0, 3.0]),
     lambda at: ellipsoid_ref([40, 30, 20], ELLIPSOID_ROWS, [1, -2, 3], at),
     [[0, 0], [45, 45], [300, -20], [170, 80]]),
    ("ellipsoid left-handed", lambda: ol.Ellipsoid(
        [50.0, 20.0, 35.0], -np.array(ELLIPSOID_ROWS, dtype=float)),
     lambda at: ellipsoid_ref([50, 20, 35], -ELLIPSOID_ROWS, [0, 0, 0], at), [[10, 10], [250, 40]]),
    ("sphere", lambda: ol.Sphere([1.0, 2.0, 3.0], 25.0),
     lambda at: sphere_ref([1, 2, 3], 25, at), [[0, 0], [45, 30], [0, 90]]),
    ("cylinder", lambda: ol.Cylinder([0.0, 0.0, 0.0], [0, 0, 1], 10.0, 40.0),
     lambda at: cylinder_ref([0, 0, 0], [0, 0, 1], 10, 40, at),
     [[0, 0], [123.0, 10.0], [0, 90], [30, 80], [200, -85], [10, 63.0], [10, 64.0]]),
    ("cylinder tilted", lambda: ol.Cylinder([1.0, 2.0, -1.0], [1, 2, 2], 15.0, 20.0),
     lambda at: cylinder_ref([1, 2, -1], [1, 2, 2], 15, 20, at),
     [[0, 0], [63.4, 41.8], [250, -30]]),
    ("box", lambda: ol.Box([0.0, 0.0, 0.0], [40.0, 30.0, 20.0]),
     lambda at: box_ref([0, 0, 0], [40, 30, 20], np.eye(3), at),
     [[0, 0], [10, 20], [0, 90], [0, -90], [100, 5], [200, -10]]),
    ("box turned", lambda: ol.Box([5.0, 0.0, 2.0], [40.0, 30.0, 20.0],
                                  np.array(ELLIPSOID_ROWS, dtype=float)),
     lambda at: box_ref([5, 0, 2], [40, 30, 20], np.array(ELLIPSOID_ROWS, dtype=float), at),
     [[0, 0], [75, 30], [260, -50]]),
]

CASES = [(name, make, reference, at) for name, make, reference, ats in PLANAR_CASES + SPATIAL_CASES
         for at in ats]


def _id(case):
    return f"{case[0]}-{case[3]}"


@pytest.mark.parametrize("name, make, reference, at", CASES, ids=[_id(c) for c in CASES])
def test_placement_is_exact(name, make, reference, at):
    outline = make()
    with mp.workdps(DPS):
        expected = reference(at)
    assert_exact(outline.place(at), expected, outline.size)


@pytest.mark.parametrize("name, make, reference, at", CASES, ids=[_id(c) for c in CASES])
def test_nearest_of_a_placed_point_is_that_place(name, make, reference, at):
    outline = make()
    placed = outline.place(at)
    found = outline.nearest(placed.point)
    assert found.feature == placed.feature
    np.testing.assert_allclose(found.point, placed.point, rtol=0, atol=EXACT * outline.size)
    np.testing.assert_allclose(found.normal, placed.normal, rtol=0, atol=EXACT)
    if outline.dimension == 2:
        assert found.object_radius == pytest.approx(placed.object_radius, rel=EXACT)
    else:
        np.testing.assert_allclose(found.object_radii, placed.object_radii, rtol=EXACT)


def _rounded(value):
    return np.array([float(f"{v:.7g}") for v in np.ravel(value)]).reshape(np.shape(value))


def _contact(place):
    """A contact's fields at a place (a normal inside the cone where there is none)."""
    normal = place.normal
    if normal is None:
        normal = np.sum(place.normal_cone, axis=0)
        normal = normal / np.linalg.norm(normal)
        place = place.with_normal(normal)
    radii = place.object_radius if place.dimension == 2 else place.object_radii
    return place.point, normal, radii, place.object_direction


#: Every placed contact, typed or not (a superellipse with 2 < p < 3 near the middle of a
#: side needs its radius judged over the tolerance: 11.46 degrees is 1.5e-5 rad off its
#: axis there).
TYPED = CASES


@pytest.mark.parametrize("name, make, reference, at", TYPED, ids=[_id(c) for c in TYPED])
def test_check_accepts_placed_contacts_also_typed_to_seven_digits(name, make, reference, at):
    outline = make()
    point, normal, radii, direction = _contact(outline.place(at))
    assert outline.check(point, normal, radii, direction) == []
    typed = [_rounded(point), _rounded(normal), _rounded(radii),
             None if direction is None else _rounded(direction)]
    if np.ndim(radii) == 0:
        typed[2] = float(typed[2])
    assert outline.check(*typed) == []


# --- vertices, edges, corners, rims, notches -----------------------------------------------

SQUARE = [[0.0, 0.0], [40.0, 0.0], [40.0, 30.0], [0.0, 30.0]]


def test_a_ray_through_a_vertex_meets_the_vertex():
    place = ol.Polygon(SQUARE).place(math.degrees(math.atan2(15.0, 20.0)))
    assert place.feature == "vertex" and place.normal is None and place.object_radius == 0.0
    assert place.point.tolist() == [40.0, 30.0]
    np.testing.assert_array_equal(place.normal_cone, [[-1.0, 0.0], [0.0, -1.0]])


@pytest.mark.parametrize("vertices", [PENTAGON, PENTAGON[::-1]], ids=["ccw", "cw"])
def test_vertex_k_counts_the_vertices_as_given(vertices):
    polygon = ol.Polygon(vertices)
    V, _ = exact_ccw(vertices)
    for k, given in enumerate(vertices, start=1):
        place = polygon.vertex(k)
        assert place.point.tolist() == given and place.feature == "vertex"
        assert place.object_radius == 0.0 and place.normal is None
        # The cone: the inward normals of the two sides at the vertex.
        i = V.index((Fraction(given[0]), Fraction(given[1])))
        with mp.workdps(DPS):
            for j, side in enumerate(((i - 1) % len(V), i)):
                a, b = V[side], V[(side + 1) % len(V)]
                e = [float(b[0] - a[0]), float(b[1] - a[1])]
                expected = np.array([-e[1], e[0]]) / math.hypot(*e)
                np.testing.assert_allclose(place.normal_cone[j], expected, atol=1e-15)
    assert polygon.convex and np.linalg.det(np.c_[polygon.vertices[1] - polygon.vertices[0],
                                                  polygon.vertices[2] - polygon.vertices[0]]) > 0


def test_a_reflex_vertex_is_a_notch_sharp_and_concave():
    star = ol.Polygon(STAR)
    assert not star.convex
    notch = star.vertex(2)
    assert notch.feature == "notch" and notch.point.tolist() == [8.0, 8.0]
    assert notch.object_radius == 0.0 and math.copysign(1.0, notch.object_radius) < 0
    assert star.place(45.0).feature == "notch"
    inside = np.sum(notch.normal_cone, axis=0)
    found = star.check([8.0, 8.0], inside, 0.0)
    assert [d.field for d in found] == ["object_radius"]
    assert found[0].error == pytest.approx(math.pi)
    assert star.vertex(1).feature == "vertex"


def test_box_edges_and_corners_are_met_by_rays_typed_in_degrees():
    box = ol.Box([0.0, 0.0, 0.0], [40.0, 30.0, 20.0])
    edge = box.place([math.degrees(math.atan2(15.0, 20.0)), 0.0])
    assert edge.feature == "edge" and edge.normal is None
    np.testing.assert_allclose(edge.point, [20.0, 15.0, 0.0], atol=1e-13)
    np.testing.assert_array_equal(edge.normal_cone, [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    assert edge.object_radii == (math.inf, 0.0)
    np.testing.assert_array_equal(np.abs(edge.object_direction), [0.0, 0.0, 1.0])
    cube = ol.Box([1.0, 2.0, 3.0], [20.0, 20.0, 20.0])
    corner = cube.place([45.0, math.degrees(math.atan(math.sqrt(0.5)))])
    assert corner.feature == "corner" and corner.object_radii == (0.0, 0.0)
    assert corner.object_direction is None
    np.testing.assert_allclose(corner.point, [11.0, 12.0, 13.0], atol=1e-13)
    np.testing.assert_array_equal(corner.normal_cone, -np.eye(3))


def test_a_cylinder_rim_is_sharp_and_its_radius_follows_the_normal():
    cylinder = ol.Cylinder([0.0, 0.0, 0.0], [0, 0, 2], 10.0, 40.0)
    rim = cylinder.place([0.0, math.degrees(math.atan2(20.0, 10.0))])
    assert rim.feature == "rim" and rim.normal is None
    np.testing.assert_allclose(rim.point, [10.0, 0.0, 20.0], atol=1e-13)
    np.testing.assert_allclose(rim.normal_cone, [[-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]], atol=1e-16)
    assert rim.object_radii == (10.0, 0.0)
    # At 60 degrees from the side's normal the rim (a circle of 10 mm) bends by 1/20 mm.
    tilted = rim.with_normal([-math.cos(math.pi / 3), 0.0, -math.sin(math.pi / 3)])
    assert tilted.object_radii[0] == pytest.approx(20.0, rel=1e-14)
    assert tilted.object_radii[1] == 0.0
    assert cylinder.check(tilted.point, tilted.normal, tilted.object_radii,
                          tilted.object_direction) == []
    with pytest.raises(ValueError, match=r"rad from the inward normals allowed at this rim"):
        rim.with_normal([1.0, 0.0, 0.0])


def test_with_normal_keeps_a_smooth_place_and_refuses_another_normal():
    place = ol.Circle([0.0, 0.0], 5.0).place(0.0)
    assert place.with_normal([-2.0, 0.0]) is place
    with pytest.raises(ValueError, match="normal"):
        place.with_normal([0.0, 1.0])


# --- nearest: the true nearest point -------------------------------------------------------


def _dense(outline):
    """Boundary points spaced about 1e-3 of the size, by each shape's own parametrisation
    (never the module's): returns (points, spacing [mm])."""
    kind = outline.kind
    if kind in ("circle", "ellipse", "superellipse"):
        t = np.linspace(0.0, 2 * np.pi, 400_000, endpoint=False)
        a, b = (outline.radius,) * 2 if kind == "circle" else outline.axes
        p = 2.0 if kind != "superellipse" else outline.exponent
        angle = 0.0 if kind == "circle" else outline.angle
        c, s = np.cos(t), np.sin(t)
        r = (np.abs(c / a) ** p + np.abs(s / b) ** p) ** (-1.0 / p)
        x, y = r * c, r * s
        points = outline.centre + np.c_[np.cos(angle) * x - np.sin(angle) * y,
                                        np.sin(angle) * x + np.cos(angle) * y]
    elif kind == "polygon":
        V = outline.vertices
        s = np.linspace(0.0, 1.0, 40_000, endpoint=False)[:, None]
        points = np.concatenate([V[k] + s * (V[(k + 1) % len(V)] - V[k]) for k in range(len(V))])
    elif kind == "rounded_polygon":
        with mp.workdps(20):
            g = rounded_ref_geometry(outline.vertices.tolist(), outline.radius)
        pieces = []
        for k in range(len(g["C"])):
            t = np.linspace(float(g["arcs"][k][0]), float(g["arcs"][k][1]), 20_000)
            C = np.array(g["C"][k], dtype=float)
            pieces.append(C + outline.radius * np.c_[np.cos(t), np.sin(t)])
            a = np.array(g["Tout"][k], dtype=float)
            b = np.array(g["Tin"][(k + 1) % len(g["C"])], dtype=float)
            pieces.append(a + np.linspace(0, 1, 40_000)[:, None] * (b - a))
        points = np.concatenate(pieces)
    elif kind in ("ellipsoid", "sphere"):
        th, ph = np.meshgrid(np.linspace(0, np.pi, 900), np.linspace(0, 2 * np.pi, 1800))
        u = np.c_[(np.sin(th) * np.cos(ph)).ravel(), (np.sin(th) * np.sin(ph)).ravel(),
                  np.cos(th).ravel()]
        if kind == "sphere":
            points = outline.centre + outline.radius * u
        else:
            points = outline.centre + (u * outline.semi_axes) @ outline.axes
    elif kind == "box":
        h = np.array(outline.sides) / 2
        g = np.linspace(-1.0, 1.0, 700)
        A, B = (m.ravel() for m in np.meshgrid(g, g))
        faces = []
        for i in range(3):
            j, k = (i + 1) % 3, (i + 2) % 3
            for sign in (-1.0, 1.0):
                f = np.zeros((A.size, 3))
                f[:, i], f[:, j], f[:, k] = sign * h[i], A * h[j], B * h[k]
                faces.append(f)
        points = outline.centre + np.concatenate(faces) @ outline.axes
    else:  # cylinder
        R, h = outline.radius, outline.length / 2
        phi, z = np.meshgrid(np.linspace(0, 2 * np.pi, 1200), np.linspace(-h, h, 800))
        k = outline.axis
        e1 = np.cross(k, [1.0, 0, 0] if abs(k[0]) < 0.9 else [0, 1.0, 0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(k, e1)
        side = (np.outer(R * np.cos(phi.ravel()), e1) + np.outer(R * np.sin(phi.ravel()), e2)
                + np.outer(z.ravel(), k))
        rr, pp = np.meshgrid(np.linspace(0, R, 500), np.linspace(0, 2 * np.pi, 1200))
        disc = np.outer(rr.ravel() * np.cos(pp.ravel()), e1) + np.outer(
            rr.ravel() * np.sin(pp.ravel()), e2)
        points = outline.centre + np.concatenate([side, disc + h * k, disc - h * k])
    spacing = np.median(np.linalg.norm(np.diff(points[:2000], axis=0), axis=1))
    return points, max(spacing, 1e-3 * outline.size)


NEAREST = [c for c in PLANAR_CASES + SPATIAL_CASES if c[0] not in (
    "superellipse p=2", "polygon clockwise", "ellipsoid left-handed")]


@pytest.mark.slow
@pytest.mark.parametrize("make", [c[1] for c in NEAREST], ids=[c[0] for c in NEAREST])
def test_nearest_is_the_nearest_boundary_point(make):
    from scipy.spatial import KDTree

    outline = make()
    dense, spacing = _dense(outline)
    samples = KDTree(dense)  # exact distances to the nearest sample, without a pass over all
    rng = np.random.default_rng(7)
    d = outline.dimension
    queries = outline.centre + outline.size * np.concatenate([
        rng.normal(0.0, 0.3, (12, d)), rng.normal(0.0, 1.5, (6, d)), np.zeros((1, d))])
    for q in queries:
        found = outline.nearest(q)
        gap = np.linalg.norm(found.point - q)
        brute = samples.query(q)[0]
        # Never farther than a sample (it is the minimum), never nearer than the spacing.
        assert gap <= brute + 1e-9 * outline.size
        assert gap >= brute - spacing
        # On the boundary.
        assert samples.query(found.point)[0] <= spacing
        if found.normal is not None and gap > 1e-9 * outline.size:
            # q lies on the normal line there (the foot of a normal).
            w = (q - found.point) / gap
            sine = np.linalg.norm(np.cross(w, found.normal)) if d == 3 else abs(
                w[0] * found.normal[1] - w[1] * found.normal[0])
            assert sine <= 1e-9


def test_nearest_handles_points_on_the_axes_and_at_the_centre():
    ellipse = ol.Ellipse([0.0, 0.0], (40.0, 25.0))
    # Inside, on the long axis, within the evolute: the foot is off the axis.
    found = ellipse.nearest([10.0, 0.0])
    x = 40.0**2 * 10.0 / (40.0**2 - 25.0**2)
    np.testing.assert_allclose(found.point, [x, 25.0 * math.sqrt(1 - (x / 40.0) ** 2)],
                               rtol=1e-14)
    assert ellipse.nearest([0.0, 0.0]).point.tolist() in ([0.0, 25.0], [0.0, -25.0])
    assert ellipse.nearest([39.0, 0.0]).point.tolist() == [40.0, 0.0]
    ellipsoid = ol.Ellipsoid([40.0, 30.0, 20.0])
    assert abs(ellipsoid.nearest([0.0, 0.0, 0.0]).point[2]) == 20.0
    np.testing.assert_allclose(ellipsoid.nearest([50.0, 0.0, 0.0]).point, [40.0, 0.0, 0.0])
    box = ol.Box([0.0, 0.0, 0.0], [40.0, 30.0, 20.0])
    assert box.nearest([1.0, 2.0, 3.0]).point.tolist() == [1.0, 2.0, 10.0]
    assert box.nearest([30.0, 20.0, 0.0]).feature == "edge"
    assert box.nearest([30.0, 20.0, 11.0]).feature == "corner"
    cylinder = ol.Cylinder([0.0, 0.0, 0.0], [0, 0, 1], 10.0, 40.0)
    assert cylinder.nearest([0.0, 0.0, 0.0]).feature == "side"
    assert cylinder.nearest([0.0, 0.0, 19.0]).feature == "cap"
    assert cylinder.nearest([20.0, 0.0, 30.0]).feature == "rim"
    assert ol.Polygon(SQUARE).nearest([50.0, 40.0]).feature == "vertex"
    rounded = ol.RoundedPolygon(SQUARE, 5.0)
    found = rounded.nearest([50.0, 40.0])
    assert found.feature == "arc"
    np.testing.assert_allclose(found.point, [35.0, 25.0] + 5.0 * np.array([1, 1]) / math.sqrt(2))


# --- check: what it rejects ----------------------------------------------------------------


def _fields(found):
    return [d.field for d in found]


@pytest.mark.parametrize("axes, true", [((40.0, 25.0), 64.0), ((25.0, 20.0), 31.25)])
def test_a_wrong_object_radius_at_the_bottom_of_an_ellipse(axes, true):
    ellipse = ol.Ellipse([0.0, 0.0], axes)
    bottom = [0.0, -axes[1]]
    assert ellipse.check(bottom, [0.0, 1.0], true) == []
    found = ellipse.check(bottom, [0.0, 1.0], 5.0)
    assert _fields(found) == ["object_radius"]
    assert found[0].given == 5.0 and found[0].on_outline == pytest.approx(true, rel=1e-14)
    size = 2 * axes[0]
    assert found[0].error == pytest.approx(math.atan(size / 5.0) - math.atan(size / true))
    assert "object_radius" in str(found[0]) and "5" in str(found[0])


def test_a_normal_tilted_by_a_hundredth_of_a_radian():
    ellipse = ol.Ellipse([0.0, 0.0], (40.0, 25.0), 0.3)
    place = ellipse.place(70.0)
    c, s = math.cos(0.01), math.sin(0.01)
    n = place.normal
    found = ellipse.check(place.point, [c * n[0] - s * n[1], s * n[0] + c * n[1]],
                          place.object_radius)
    assert _fields(found) == ["normal"] and found[0].error == pytest.approx(0.01, rel=1e-9)
    np.testing.assert_allclose(found[0].on_outline, n, atol=1e-15)


def test_a_point_a_millimetre_off():
    ellipse = ol.Ellipse([0.0, 0.0], (40.0, 25.0))
    place = ellipse.place(70.0)
    found = ellipse.check(place.point - place.normal, place.normal, place.object_radius)
    assert _fields(found) == ["point"]
    assert found[0].error == pytest.approx(1.0 / 80.0, rel=1e-9)
    np.testing.assert_allclose(found[0].on_outline, place.point, atol=1e-12)


def test_a_vertex_needs_radius_zero_and_a_normal_in_its_cone():
    polygon = ol.Polygon(SQUARE)
    inside = [-1.0, -0.5]
    assert polygon.check([40.0, 30.0], inside, 0.0) == []
    assert polygon.check([40.0, 30.0], inside, 1e-300) == []  # sharp at this scale
    found = polygon.check([40.0, 30.0], inside, 1.0)
    assert _fields(found) == ["object_radius"] and found[0].on_outline == 0.0
    found = polygon.check([40.0, 30.0], [-1.0, 0.1], 0.0)
    assert _fields(found) == ["normal"]
    assert found[0].error == pytest.approx(math.atan(0.1))
    # On a side just beside the vertex (within the tolerance): the side's normal and inf.
    assert polygon.check([40.0, 30.0 - 1e-6], [-1.0, 0.0], math.inf) == []
    assert polygon.check([40.0, 30.0 + 1e-6], [-1.0, 0.0], math.inf) == []


def test_a_flat_face_needs_a_radius_flat_at_the_outline_scale():
    box = ol.Box([0.0, 0.0, 0.0], [40.0, 30.0, 20.0])
    point, normal = [20.0, 1.0, 2.0], [-1.0, 0.0, 0.0]
    assert box.check(point, normal, math.inf) == []
    assert box.check(point, normal, [1e300, math.inf], [0.0, 1.0, 0.0]) == []
    found = box.check(point, normal, [5000.0, math.inf], [0.0, 1.0, 0.0])
    assert _fields(found) == ["object_radii"]
    assert found[0].given == (5000.0, math.inf) and found[0].on_outline == (math.inf, math.inf)


def test_box_edge_contacts_typed_as_edge_or_as_face_both_agree():
    box = ol.Box([0.0, 0.0, 0.0], [40.0, 30.0, 20.0])
    middle = np.array([-1.0, -1.0, 0.0]) / math.sqrt(2)
    assert box.check([20.0, 15.0, 3.0], middle, [math.inf, 0.0], [0.0, 0.0, 1.0]) == []
    assert box.check([20.0, 15.0, 3.0], middle, [0.0, math.inf], [1.0, -1.0, 0.0]) == []
    assert box.check([20.0, 15.0 - 1e-7, 3.0], [-1.0, 0.0, 0.0], math.inf) == []
    assert box.check([20.0, 15.0, 10.0], [-1, -1, -1], [0.0, 0.0]) == []
    found = box.check([20.0, 15.0, 3.0], middle, math.inf)
    assert _fields(found) == ["object_radii"]
    found = box.check([20.0, 15.0, 3.0], [1.0, 0.0, 0.0], [math.inf, 0.0], [0.0, 0.0, 1.0])
    assert _fields(found) == ["normal"]


def test_a_rounded_polygon_junction_may_be_arc_or_side():
    rounded = ol.RoundedPolygon(SQUARE, 5.0)
    assert rounded.check([40.0, 25.0], [-1.0, 0.0], 5.0) == []
    assert rounded.check([40.0, 25.0], [-1.0, 0.0], math.inf) == []
    assert _fields(rounded.check([40.0, 20.0], [-1.0, 0.0], 5.0)) == ["object_radius"]
    assert _fields(rounded.check([40.0 - 5 + 5 / math.sqrt(2)] * 1 + [25 + 5 / math.sqrt(2)],
                                 [-1.0, -1.0], math.inf)) == ["object_radius"]


@pytest.mark.parametrize("p", [2.1, 2.5, 2.9])
def test_a_superellipse_radius_is_judged_over_the_tolerance_near_a_flat_point(p):
    outline = ol.Superellipse([3.0, -2.0], (40.0, 25.0), p, 0.2)
    axis = math.degrees(0.2)
    for off in (0.0, 1e-6, 1e-4, 1e-3, 1e-2, -1e-2, 0.1):
        place = outline.place(axis + off)
        typed = [_rounded(place.point), _rounded(place.normal),
                 float(f"{place.object_radius:.7g}")]
        assert outline.check(*typed) == [], off
    # Still strict beyond it: the radius of a point 1e-3 of the size along the curve.
    near = outline.place(axis + 0.1)
    farther = outline.nearest(near.point + 1e-3 * outline.size * np.array(
        [-near.normal[1], near.normal[0]]))
    assert _fields(outline.check(near.point, near.normal, farther.object_radius)) == [
        "object_radius"]


@pytest.mark.parametrize("make", [lambda: ol.RoundedPolygon(QUAD, 0.3),
                                  lambda: ol.Ellipse([0.0, 0.0], (40.0, 1.0), 0.3),
                                  lambda: ol.Ellipsoid([40.0, 5.0, 1.0], np.array(
                                      ELLIPSOID_ROWS, dtype=float), [100.0, 200.0, 300.0])],
                         ids=["arcs of 0.3 mm", "ellipse tips", "ellipsoid tips"])
def test_tight_curves_typed_to_seven_digits_agree(make):
    """Over the typing error of the point (about 1e-5 mm) a normal turns by 5e-5 rad at a
    radius of 0.3 mm: the point whose normal is the given one is within the tolerance."""
    outline = make()
    centre = outline.centre
    if outline.kind == "rounded_polygon":
        ats = [math.degrees(math.atan2(*(v - centre)[::-1])) + d for v in np.array(QUAD)
               for d in np.linspace(-0.3, 0.3, 7)]
    elif outline.kind == "ellipse":
        ats = [17.19 + d for d in np.linspace(-0.01, 0.01, 9)] + [
            197.19 + d for d in np.linspace(-0.01, 0.01, 9)]
    else:
        tip = outline.axes[0] @ np.eye(3)
        az, el = math.degrees(math.atan2(tip[1], tip[0])), math.degrees(math.asin(tip[2]))
        ats = [[az + a, el + e] for a in (-0.01, 0.0, 0.003) for e in (-0.01, 0.0, 0.002)]
    tight = 0
    for at in ats:
        place = outline.place(at)
        radius = place.object_radius if outline.dimension == 2 else min(place.object_radii)
        tight += radius < 0.02 * outline.size
        point, normal, radii, direction = _contact(place)
        typed = [_rounded(point), _rounded(normal), _rounded(radii),
                 None if direction is None else _rounded(direction)]
        if np.ndim(radii) == 0:
            typed[2] = float(typed[2])
        assert outline.check(*typed) == [], at
    assert tight >= len(ats) // 2


def test_rounded_polygons_whose_arcs_meet():
    circle = ol.RoundedPolygon([[0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0]], 10.0)
    assert circle.size == pytest.approx(20.0, rel=1e-15)
    np.testing.assert_allclose(circle.centre, [10.0, 10.0], atol=1e-14)
    for at in (0.0, 33.0, 190.0):
        place = circle.place(at)
        assert place.feature == "arc" and place.object_radius == 10.0
        np.testing.assert_allclose(place.point, [10.0, 10.0] + 10.0 * np.array(
            [math.cos(math.radians(at)), math.sin(math.radians(at))]), atol=1e-13)
        found = circle.nearest(place.point * 1.1 - 1.0)
        np.testing.assert_allclose(np.linalg.norm(found.point - 10.0), 10.0, rtol=1e-15)
    stadium = ol.RoundedPolygon([[0.0, 0.0], [40.0, 0.0], [40.0, 20.0], [0.0, 20.0]], 10.0)
    for q, point, normal, feature in (([20.0, 12.0], [20.0, 20.0], [0.0, -1.0], "side"),
                                      ([20.0, 8.0], [20.0, 0.0], [0.0, 1.0], "side"),
                                      ([45.0, 10.0], [40.0, 10.0], [-1.0, 0.0], "arc"),
                                      ([20.0, 25.0], [20.0, 20.0], [0.0, -1.0], "side")):
        found = stadium.nearest(q)
        assert found.feature == feature
        np.testing.assert_allclose(found.point, point, atol=1e-13)
        np.testing.assert_allclose(found.normal, normal, atol=1e-15)


def test_a_superellipse_of_a_large_exponent_is_nearly_a_rectangle():
    squarish = ol.Superellipse([0.0, 0.0], (40.0, 25.0), 1000.0)
    corner = squarish.place(CORNER)
    np.testing.assert_allclose(corner.point, 2.0 ** -1e-3 * np.array([40.0, 25.0]), rtol=1e-14)
    assert corner.object_radius < 0.1
    with mp.workdps(DPS):
        for at in (0.0, 10.0, CORNER - 0.01, CORNER, 60.0):
            assert_exact(squarish.place(at), superellipse_ref([0, 0], (40, 25), 1000, 0.0, at),
                         squarish.size)
    found = squarish.nearest([39.0, 24.0])
    assert found.point[0] > 39.9 or found.point[1] > 24.9


def test_principal_radii_are_a_set_and_a_turned_direction_disagrees():
    ellipsoid = ol.Ellipsoid([40.0, 30.0, 20.0], np.array(ELLIPSOID_ROWS, dtype=float))
    place = ellipsoid.place([30.0, 20.0])
    (r1, r2), d, n = place.object_radii, place.object_direction, place.normal
    assert ellipsoid.check(place.point, n, [r1, r2], d) == []
    other = np.cross(n, d)
    assert ellipsoid.check(place.point, n, [r2, r1], other) == []
    assert ellipsoid.check(place.point, n, [r2, r1]) == []
    c, s = math.cos(math.radians(10)), math.sin(math.radians(10))
    turned = c * d + s * other
    found = ellipsoid.check(place.point, n, [r1, r2], turned)
    assert _fields(found) == ["object_direction"]
    size = ellipsoid.size
    bend = abs(math.atan(size / r1) - math.atan(size / r2))
    assert found[0].error == pytest.approx(bend * s, rel=1e-9)
    np.testing.assert_allclose(np.abs(found[0].on_outline @ d), 1.0)
    found = ellipsoid.check(place.point, n, [r1 * 1.01, r2], d)
    assert _fields(found) == ["object_radii"] and found[0].given == (r1 * 1.01, r2)


def test_the_direction_means_nothing_where_the_radii_are_equal():
    sphere = ol.Sphere([0.0, 0.0, 0.0], 10.0)
    assert sphere.check([0.0, 0.0, 10.0], [0, 0, -1], [10.0, 10.0], [1.0, 1.0, 0.0]) == []
    assert sphere.check([0.0, 0.0, 10.0], [0, 0, -1], 10.0) == []
    cylinder = ol.Cylinder([0.0, 0.0, 0.0], [0, 0, 1], 10.0, 40.0)
    assert cylinder.check([0.0, 0.0, 20.0], [0, 0, -1], math.inf) == []
    assert cylinder.check([10.0, 0.0, 0.0], [-1, 0, 0], [math.inf, 10.0], [0, 0, 1]) == []
    # The radii the wrong way round for the direction given: no pairing agrees.
    assert _fields(cylinder.check([10.0, 0.0, 0.0], [-1, 0, 0], [math.inf, 10.0],
                                  [0, 1, 0])) in (["object_radii"], ["object_direction"])


def test_disagreements_come_in_field_order_with_both_values():
    ellipse = ol.Ellipse([0.0, 0.0], (40.0, 25.0))
    found = ellipse.check([0.0, -27.0], [0.1, 1.0], 5.0)
    assert _fields(found) == ["point", "normal", "object_radius"]
    assert found[0].given == [0.0, -27.0] and found[0].on_outline == [0.0, -25.0]
    assert found[1].given == [0.1, 1.0]
    text = str(found[2])
    assert text.startswith("object_radius: given 5, the outline's 64 (off by")


# --- huge and tiny outlines ----------------------------------------------------------------

SCALED = [
    ("circle", lambda s: ol.Circle([s, -2 * s], 30 * s), [0.0, 123.0]),
    ("ellipse", lambda s: ol.Ellipse([s, 0.0], (40 * s, 25 * s), 0.3), [0.0, 77.0, 200.0]),
    ("superellipse", lambda s: ol.Superellipse([0.0, s], (40 * s, 25 * s), 5.0, 0.2),
     [0.0, 40.0, 200.0]),
    ("polygon", lambda s: ol.Polygon(np.array(PENTAGON) * s), [0.0, 100.0, 250.0]),
    ("rounded polygon", lambda s: ol.RoundedPolygon(np.array(QUAD) * s, 6 * s), [30.0, 140.0]),
    ("ellipsoid", lambda s: ol.Ellipsoid([40 * s, 30 * s, 20 * s],
                                         np.array(ELLIPSOID_ROWS, dtype=float), [s, s, 0]),
     [[30.0, 20.0], [200.0, -60.0]]),
    ("sphere", lambda s: ol.Sphere([0.0, 0.0, s], 25 * s), [[45.0, 30.0]]),
    ("cylinder", lambda s: ol.Cylinder([0.0, s, 0.0], [1, 2, 2], 15 * s, 20 * s),
     [[0.0, 0.0], [63.4, 41.8]]),
    ("box", lambda s: ol.Box([s, 0.0, 0.0], [40 * s, 30 * s, 20 * s],
                             np.array(ELLIPSOID_ROWS, dtype=float)), [[0.0, 0.0], [75.0, 30.0]]),
]
SCALES = [1e-300, 1e-200, 1e-100, 1e100, 1e200, 1e300]


@pytest.mark.parametrize("scale", SCALES)
@pytest.mark.parametrize("name, make, ats", SCALED, ids=[c[0] for c in SCALED])
def test_huge_and_tiny_outlines_are_judged_as_outlines(name, make, ats, scale):
    unit_outline, outline = make(1.0), make(scale)
    assert outline.size == pytest.approx(scale * unit_outline.size, rel=1e-14)
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        for at in ats:
            one, big = unit_outline.place(at), outline.place(at)
            assert big.feature == one.feature
            np.testing.assert_allclose(big.point / scale, one.point, rtol=0,
                                       atol=1e-13 * unit_outline.size)
            np.testing.assert_allclose(big.normal, one.normal, atol=1e-14)
            radii = np.atleast_1d(big.object_radius if big.dimension == 2 else big.object_radii)
            want = np.atleast_1d(one.object_radius if one.dimension == 2 else one.object_radii)
            np.testing.assert_allclose(radii / scale, want, rtol=1e-13)
            assert outline.nearest(big.point).feature == big.feature
            point, normal, r, direction = _contact(big)
            assert outline.check(point, normal, r, direction) == []
            found = outline.check(point + (big.point - outline.centre), normal, r, direction)
            assert found[0].field == "point" and np.isfinite(found[0].error)
        assert np.all(np.isfinite(outline.boundary_points(64)))


def test_an_ellipse_of_axes_1e150_and_1():
    ellipse = ol.Ellipse([0.0, 0.0], (1e150, 1.0))
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        tip, side = ellipse.place(0.0), ellipse.place(90.0)
        assert tip.point.tolist() == [1e150, 0.0] and side.point.tolist() == [0.0, 1.0]
        assert tip.object_radius == pytest.approx(1e-150, rel=1e-14)
        assert side.object_radius == pytest.approx(1e300, rel=1e-14)
        with mp.workdps(DPS):
            for at in (1e-149, 45.0, 89.99, 135.0):
                assert_exact(ellipse.place(at), ellipse_ref([0, 0], (1e150, 1.0), 0.0, at),
                             ellipse.size)
        # Inside on the long axis: the foot is on the long side above it.
        found = ellipse.nearest([0.5e150, 0.0])
        np.testing.assert_allclose(found.point, [0.5e150, math.sqrt(0.75)], rtol=1e-14)
        # rho = (a^2 sin^2 t + b^2 cos^2 t)^(3/2) / (a b) at cos t = 1/2.
        assert found.object_radius == pytest.approx(0.75**1.5 * 1e300, rel=1e-12)
        assert ellipse.nearest([0.0, 3.0]).point.tolist() == [0.0, 1.0]
        assert ellipse.check(side.point, [0.0, -1.0], math.inf) == []
        assert ellipse.check(tip.point, [-1.0, 0.0], 0.0) == []


@pytest.mark.parametrize("make", [
    lambda: ol.Circle([0.0, 0.0], 30.0), lambda: ol.Ellipse([0.0, 0.0], (40.0, 25.0), 0.3),
    lambda: ol.Superellipse([0.0, 0.0], (40.0, 25.0), 6.0), lambda: ol.Polygon(PENTAGON),
    lambda: ol.RoundedPolygon(QUAD, 6.0)], ids=["circle", "ellipse", "superellipse",
                                                  "polygon", "rounded"])
@pytest.mark.parametrize("far", [1e300, -1.7e308])
def test_points_at_1e300_have_a_nearest_point(make, far):
    outline = make()
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        found = outline.nearest([far, far])
        assert np.all(np.isfinite(found.point))
        # The support point in the direction (1, 1): the outline's farthest that way.
        support = outline.boundary_points(20_000) @ (np.sign(far) * np.array([1.0, 1.0]))
        assert found.point @ (np.sign(far) * np.array([1.0, 1.0])) >= support.max() - 1e-3
        gap = outline.check([far, far], [1.0, 0.0], 1.0)
        assert gap[0].field == "point" and gap[0].error == pytest.approx(
            abs(far) * math.sqrt(2) / outline.size, rel=1e-9)


def test_a_far_point_keeps_its_offset_on_a_flat_face():
    box = ol.Box([0.0, 0.0, 0.0], [40.0, 30.0, 20.0])
    assert box.nearest([1e300, 5.0, -3.0]).point.tolist() == [20.0, 5.0, -3.0]
    assert ol.Polygon(SQUARE).nearest([1e300, 5.0]).point.tolist() == [40.0, 5.0]


def test_a_tiny_outline_and_a_point_at_1e300():
    circle = ol.Circle([0.0, 0.0], 1e-200)
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        found = circle.nearest([1e300, 0.0])
        assert found.point.tolist() == [1e-200, 0.0]
        gap = circle.check([1e300, 0.0], [-1.0, 0.0], 1e-200)
        assert _fields(gap) == ["point"] and gap[0].error == math.inf  # 1e500: past float64
        gap = circle.check([1e-150, 0.0], [-1.0, 0.0], 1e-200)
        assert gap[0].error == pytest.approx(0.5e50, rel=1e-12)


# --- input -----------------------------------------------------------------------------------

BAD = [
    (lambda: ol.Circle([0.0, 0.0], -1.0), r"^radius must be a finite number > 0 \[mm\], got -1"),
    (lambda: ol.Circle([0.0, 0.0], math.inf), r"^radius must be a finite number > 0"),
    (lambda: ol.Circle([0.0, 0.0], 1e308), r"^radius is too large: .* finite float64"),
    (lambda: ol.Circle([0.0, 0.0], 1e-310), r"^radius must be at least 2.23e-308 mm"),
    (lambda: ol.Circle([0.0], 1.0), r"^centre must be 2 finite numbers \[mm\], got shape"),
    (lambda: ol.Circle([0.0, math.nan], 1.0), r"^centre must be 2 finite numbers"),
    (lambda: ol.Circle([1.7e308, 0.0], 1e308), r"^radius is too large"),
    (lambda: ol.Circle([1.7e308, 0.0], 1e307), r"^centre \[1.7e\+308, 0\] is too far out"),
    (lambda: ol.Circle(["a", 0.0], 1.0), r"^centre must be 2 finite numbers"),
    (lambda: ol.Circle([0.0, 0.0], True), r"^radius must be a finite number > 0"),
    (lambda: ol.Circle([0.0, 0.0], 10**400), r"^radius must be a finite number > 0 .*too large"),
    (lambda: ol.Circle([[0.0], [1.0, 2.0]], 1.0), r"^centre must be 2 finite numbers"),
    (lambda: ol.Ellipse([0.0, 0.0], (1e-310, 1.0)), r"^axes must be at least 2.23e-308 mm each"),
    (lambda: ol.Ellipse([0.0, 0.0], (40.0, 0.0)), r"^axes must be 2 finite numbers > 0 \[mm\]"),
    (lambda: ol.Ellipse([0.0, 0.0], (40.0, 25.0), math.nan), r"^angle must be a finite number"),
    (lambda: ol.Superellipse([0.0, 0.0], (40.0, 25.0), 1.5),
     r"^exponent must be a finite number >= 2 \(2 is an ellipse\), got 1.5"),
    (lambda: ol.Polygon([[0.0, 0.0], [1.0, 0.0]]), r"^vertices must be at least 3 points"),
    (lambda: ol.Polygon([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]),
     r"^vertices 2 and 3 are the same point"),
    (lambda: ol.Polygon([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0]]),
     r"^vertices 2 \[1.0, 0.0\] lies on the straight line"),
    (lambda: ol.Polygon([[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [0.0, 1.0]]),
     r"^vertices must make a simple polygon: the sides at vertex 2 .* double back"),
    (lambda: ol.Polygon([[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]]),
     r"^vertices must make a simple polygon: side 1-2 and side 3-4 cross or touch"),
    (lambda: ol.Polygon([[0, 0], [4, 0], [4, 4], [2, 0.0], [0, 4]]),
     r"^vertices must make a simple polygon: side 2-3 and side 4-5 cross or touch|"
     r"^vertices must make a simple polygon: side 1-2 and side 3-4 cross or touch"),
    (lambda: ol.Polygon([[0, 0], [1.5e308, 0], [0, 1.5e308]]), r"^vertices is too large"),
    (lambda: ol.RoundedPolygon(STAR, 1.0), r"^vertices must make a convex polygon: it turns"),
    (lambda: ol.RoundedPolygon(SQUARE, 16.0),
     r"^radius 16 mm does not fit: the arcs at vertices 2 and 3 need 32 mm of the side between "
     r"them, which is 30 mm long; the largest radius that fits is 15 mm$"),
    (lambda: ol.RoundedPolygon(SQUARE, 0.0), r"^radius must be a finite number > 0"),
    (lambda: ol.Ellipsoid([40.0, 30.0]), r"^semi_axes must be 3 finite numbers > 0 \[mm\]"),
    (lambda: ol.Ellipsoid([40.0, 30.0, 20.0], [[1, 0, 0], [0, 1, 0], [0, 0.1, 1]]),
     r"^axes must be 3 rows of 3 finite numbers, orthonormal: .* off the identity by 1.\d+e-01"),
    (lambda: ol.Ellipsoid([40.0, 30.0, 20.0], centre=[0, 0]), r"^centre must be 3 finite"),
    (lambda: ol.Cylinder([0.0, 0.0, 0.0], [0, 0, 0], 1.0, 2.0), r"^axis must not be zero"),
    (lambda: ol.Cylinder([0.0, 0.0, 0.0], [0, 0, 1], 1.0, -2.0), r"^length must be a finite"),
    (lambda: ol.Box([0.0, 0.0, 0.0], [1.0, 2.0, 0.0]), r"^sides must be 3 finite numbers > 0"),
    (lambda: ol.Sphere([0.0, 0.0, 0.0], "1"), r"^radius must be a finite number > 0"),
    (lambda: ol.Circle([0, 0], 1).place("x"), r"^at must be a polar angle \[degrees\]"),
    (lambda: ol.Circle([0, 0], 1).place([[1.0], [2.0, 3.0]]), r"^at must be a polar angle"),
    (lambda: ol.Circle([0, 0], 1).place([[1.0]]), r"^at must be a polar angle .* got shape"),
    (lambda: ol.Circle([0, 0], 1).place(math.inf), r"^at must be a polar angle .*\(finite\)"),
    (lambda: ol.Sphere([0, 0, 0], 1).place(5.0), r"^at must be \[azimuth, elevation\]"),
    (lambda: ol.Circle([0, 0], 1).nearest([0, 0, 0]), r"^point must be 2 finite numbers"),
    (lambda: ol.Circle([0, 0], 1).check([1, 0], [0, 0], 1.0), r"^normal must not be zero"),
    (lambda: ol.Circle([0, 0], 1).check([1, 0], [-1, 0], math.nan),
     r"^radius_or_radii must be a number \[mm\]: 0 sharp, inf flat, < 0 concave \(not nan"),
    (lambda: ol.Circle([0, 0], 1).check([1, 0], [-1, 0], [1.0, 1.0]),
     r"^radius_or_radii must be a number"),
    (lambda: ol.Sphere([0, 0, 0], 1).check([1, 0, 0], [-1, 0, 0], [[1.0], [1.0, 2.0]]),
     r"^radius_or_radii must be one number or 2 numbers"),
    (lambda: ol.Circle([0, 0], 1).check([1, 0], [-1, 0], 1.0, [0, 1, 0]),
     r"^direction is for spatial outlines only"),
    (lambda: ol.Circle([0, 0], 1).check([1, 0], [-1, 0], 1.0, tolerance=-1.0),
     r"^tolerance must be a finite number >= 0"),
    (lambda: ol.Sphere([0, 0, 0], 1).check([1, 0, 0], [-1, 0, 0], 1.0, [0, 0, 0]),
     r"^direction must not be zero"),
    (lambda: ol.Polygon(SQUARE).vertex(5), r"^k must be an integer >= 1 and <= 4"),
    (lambda: ol.Circle([0, 0], 1).boundary_points(2), r"^count must be an integer >= 8"),
]


@pytest.mark.parametrize("build, message", BAD, ids=[f"bad-{i}" for i in range(len(BAD))])
def test_bad_input_is_refused_in_one_line_naming_the_argument(build, message):
    with pytest.raises(ValueError) as caught:
        build()
    text = str(caught.value)
    assert "\n" not in text
    assert re.search(message, text), text


def test_rays_that_meet_a_non_convex_polygon_twice_are_refused():
    u_shape = ol.Polygon([[0, 0], [30, 0], [30, 30], [20, 30], [20, 10], [10, 10], [10, 30],
                          [0, 30]])
    # Its centroid (15, 13.57) lies in the slot, outside it.
    with pytest.raises(ValueError, match=r"^the ray from the polygon's centroid at 60 degrees "
                                         r"meets it 2 times; a ray must meet the boundary once"):
        u_shape.place(60.0)
    with pytest.raises(ValueError, match=r"at 90 degrees does not meet it \(its centroid lies "
                                         r"outside\)"):
        u_shape.place(90.0)
    with pytest.raises(ValueError, match=r"at 270 degrees meets it 2 times"):
        u_shape.place(270.0)  # the slot's floor, then the bottom
    # Centrally symmetric (its centroid is the origin), with a side along the x axis.
    band = ol.Polygon([[10, 0], [30, 0], [30, 20], [-10, 0], [-30, 0], [-30, -20]])
    assert band.centre.tolist() == [0.0, 0.0]
    with pytest.raises(ValueError, match=r"at 0 degrees runs along side 1-2"):
        band.place(0.0)
    assert band.place(90.0).feature == "side"


def test_angles_are_taken_modulo_360_exactly():
    circle = ol.Circle([0.0, 0.0], 10.0)
    for at, point in ((-200.0, [-9.396926207859083, 3.420201433256687]), (-90.0, [0.0, -10.0]),
                      (450.0, [0.0, 10.0]), (-180.0, [-10.0, 0.0]),
                      (135.0, [-7.0710678118654755, 7.0710678118654755])):
        np.testing.assert_allclose(circle.place(at).point, point, rtol=1e-8, atol=1e-15)
    assert circle.place(-270.0).point.tolist() == [0.0, 10.0]


def test_a_point_whose_offset_from_the_centre_overflows():
    circle = ol.Circle([-1e308, 0.0], 1.0)
    found = circle.nearest([1.7e308, 1.0])
    # The point (-1e308 + 1, 1 / 2.7e308): its x rounds to the centre's.
    assert found.point[0] == -1e308 and 0 < found.point[1] < 1e-300
    assert circle.check([1.7e308, 1.0], [-1.0, 0.0], 1.0)[0].error == math.inf


def test_nearly_straight_vertices_and_corners():
    # A vertex turning by 1e-3 rad: a narrow normal cone, and an arc of a tiny angle
    # (the circular segment's area by its series).
    vertices = [[0.0, 0.0], [20.0, 0.0], [40.0, 0.02], [40.0, 30.0], [0.0, 30.0]]
    polygon = ol.Polygon(vertices)
    narrow = polygon.vertex(2)
    assert _angle_between(*narrow.normal_cone) == pytest.approx(1e-3, rel=1e-3)
    assert polygon.check([20.0, 0.0], [0.0, 1.0], 0.0) == []
    assert _fields(polygon.check([20.0, 0.0], [0.01, 1.0], 0.0)) == ["normal"]
    rounded = ol.RoundedPolygon(vertices, 3.0)
    with mp.workdps(DPS):
        for at in (270.0, 300.0, 285.0, 250.0):
            assert_exact(rounded.place(at), rounded_ref(vertices, 3.0, at), rounded.size)


def _angle_between(u, v):
    return math.atan2(abs(u[0] * v[1] - u[1] * v[0]), u @ v)


def test_place_takes_arrays_of_directions():
    ellipse = ol.Ellipse([0.0, 0.0], (40.0, 25.0))
    places = ellipse.place([0.0, 90.0, 180.0])
    assert [p.point.tolist() for p in places] == [[40.0, 0.0], [0.0, 25.0], [-40.0, 0.0]]
    box = ol.Box([0.0, 0.0, 0.0], [40.0, 30.0, 20.0])
    assert [p.feature for p in box.place(np.array([[0.0, 0.0], [0.0, 90.0]]))] == ["face"] * 2
    assert isinstance(box.place(np.array([0.0, 0.0])), ol.Place)


@pytest.mark.parametrize("make", [c[1] for c in NEAREST], ids=[c[0] for c in NEAREST])
def test_boundary_points_lie_on_the_boundary_in_order(make):
    outline = make()
    points = outline.boundary_points(200)
    assert points.shape[1] == outline.dimension and 100 <= len(points) <= 400
    for p in points[::7]:
        assert np.linalg.norm(outline.nearest(p).point - p) <= 1e-12 * outline.size
    if outline.dimension == 2:
        x, y = points[:, 0], points[:, 1]
        assert np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0  # counter-clockwise
        steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
        assert steps.max() < 0.2 * outline.size


def test_the_studies_import_the_ellipsoid_geometry_from_here():
    assert ellipsoids.surface_geometry is ol.surface_geometry
    assert ellipsoids.surface_point is ol.surface_point
    assert ellipsoids.form_matrix is ol.form_matrix
    # The vectorised function agrees with the class.
    body = ol.Ellipsoid([40.0, 30.0, 20.0], np.array(ELLIPSOID_ROWS, dtype=float), [1, 2, 3])
    places = body.place(np.array([[30.0, 20.0], [200.0, -60.0]]))
    points = np.array([p.point for p in places])
    normal, radii, direction = ol.surface_geometry(
        body.semi_axes, body.axes.T, body.centre, points)
    np.testing.assert_allclose(normal, [p.normal for p in places], atol=1e-14)
    np.testing.assert_allclose(radii, [p.object_radii for p in places], rtol=1e-13)
    np.testing.assert_allclose(np.abs(np.sum(direction * [p.object_direction for p in places],
                                             axis=1)), 1.0, atol=1e-13)


@pytest.mark.slow
def test_a_polygon_has_a_bounded_number_of_vertices():
    """The simplicity check compares every pair of sides: 10^5 vertices took minutes before
    the bound, and a polygon of MAX_VERTICES is still accepted."""
    angles = 2 * math.pi * np.arange(ol.MAX_VERTICES + 1) / (ol.MAX_VERTICES + 1)
    ring = np.column_stack([np.cos(angles), np.sin(angles)])
    with pytest.raises(ValueError, match=f"at most {ol.MAX_VERTICES} vertices.*about"):
        ol.Polygon(ring)
    assert len(ol.Polygon(ring[:-1]).vertices) == ol.MAX_VERTICES
