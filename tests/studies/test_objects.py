"""Objects with curvature: exact boundaries, normals, radii of curvature and arc length."""

import numpy as np
import pytest

from graspnb.studies import objects
from graspnb.studies.objects import FAMILIES, sample_objects

CURVES = ("ellipse", "superellipse", "smooth")


@pytest.fixture(scope="module", params=FAMILIES)
def drawn(request):
    return sample_objects(request.param, 40, np.random.default_rng(11))


def points(obj, s):
    return obj.boundary(np.broadcast_to(s, (len(obj), np.size(s))))


def test_boundary_is_closed_and_normals_are_unit_and_inward(drawn):
    s = np.linspace(0.0, 1.0, 401)
    p, n, _ = points(drawn, s)
    np.testing.assert_allclose(p[:, 0], p[:, -1], atol=1e-9)
    np.testing.assert_allclose(np.hypot(n[..., 0], n[..., 1]), 1.0, rtol=1e-12)
    # Convex: every boundary point lies on the inner side of every tangent line.
    inner = np.sum((p[:, None, ::20] - p[:, ::20, None]) * n[:, ::20, None], axis=-1)
    assert np.all(inner > -1e-9)


def test_normal_is_perpendicular_to_the_boundary(drawn):
    s = np.random.default_rng(1).random(60)
    h = 1e-6
    p0, n0, r0 = points(drawn, s - h)
    _, n, radius = points(drawn, s)
    p1, n1, r1 = points(drawn, s + h)
    # On one piece on both sides (not across a vertex, where the normal jumps).
    ok = (np.minimum(np.sum(n0 * n, axis=-1), np.sum(n1 * n, axis=-1)) > 1 - 1e-6) & (
        np.isinf(r0) == np.isinf(radius)) & (np.isinf(r1) == np.isinf(radius))
    chord = (p1 - p0) / (2 * h * drawn.perimeter[:, None, None])  # the unit tangent, O(h^2)
    dot = np.sum(chord * n, axis=-1)
    assert ok.mean() > 0.9 and np.all(np.abs(dot[ok]) < 1e-6)


def test_arc_length_parameter_spreads_points_evenly(drawn):
    s = np.linspace(0.0, 1.0, 20001)
    p, n, _ = points(drawn, s)
    step = np.hypot(*np.diff(p, axis=1).transpose(2, 0, 1))
    # Each step covers 1/20000 of the perimeter (a chord across a polygon's vertex is
    # shorter: those steps, where the normal jumps, are left out).
    smooth_step = np.sum(n[:, 1:] * n[:, :-1], axis=-1) > 1 - 1e-6
    ratio = (step / (drawn.perimeter[:, None] / 20000))[smooth_step]
    tolerance = 1e-6 if drawn.family in ("polygon", "rounded") else 6e-3
    np.testing.assert_allclose(ratio, 1.0, atol=tolerance)
    # The chords' sum: short of the perimeter by the vertices' cut corners, if any.
    np.testing.assert_allclose(np.sum(step, axis=1), drawn.perimeter, rtol=1e-4)


def test_radius_of_curvature_matches_the_points(drawn):
    """The radius each point carries against the circle through its neighbours."""
    rng = np.random.default_rng(5)
    s = rng.random(40)
    h = 2e-4
    a, _, _ = points(drawn, s - h)
    b, n, radius = points(drawn, s)
    c, _, _ = points(drawn, s + h)
    # Curvature of the circle through three points: 4 * area / product of the sides.
    ab, bc, ca = (np.hypot(*(u - v).transpose(2, 0, 1)) for u, v in ((a, b), (b, c), (c, a)))
    cross = (b - a)[..., 0] * (c - a)[..., 1] - (b - a)[..., 1] * (c - a)[..., 0]
    measured = 2 * cross / (ab * bc * ca)
    _, _, ra = points(drawn, s - h)
    _, _, rc = points(drawn, s + h)
    same_piece = (np.isinf(ra) == np.isinf(radius)) & (np.isinf(rc) == np.isinf(radius))
    if drawn.family in ("polygon", "rounded"):  # one face or one arc for all three
        _, na, _ = points(drawn, s - h)
        _, nc, _ = points(drawn, s + h)
        turn = np.minimum(np.sum(na * n, axis=-1), np.sum(nc * n, axis=-1))
        same_piece &= (ra == radius) & (rc == radius) & (turn > 1 - 1e-3)
    curvature = np.where(np.isinf(radius), 0.0, 1.0 / np.where(np.isinf(radius), 1.0, radius))
    assert same_piece.mean() > 0.5
    np.testing.assert_allclose(measured[same_piece], curvature[same_piece], rtol=2e-3,
                               atol=1e-5)


def test_families_meet_their_defining_equations():
    rng = np.random.default_rng(2)
    s = np.broadcast_to(rng.random(50), (30, 50))
    ellipse = sample_objects("ellipse", 30, rng)
    p, n, _ = ellipse.boundary(s)
    a, b, turn = (ellipse.parameters[k][:, None] for k in ("a", "b", "turn"))
    c, t = np.cos(-turn), np.sin(-turn)
    x, y = c * p[..., 0] - t * p[..., 1], t * p[..., 0] + c * p[..., 1]
    np.testing.assert_allclose((x / a) ** 2 + (y / b) ** 2, 1.0, rtol=1e-12)
    np.testing.assert_allclose(a * b, objects.SIZE**2, rtol=1e-12)  # the circle's area
    assert np.all(a / b <= 4.0 + 1e-12) and np.all(a >= b)

    sup = sample_objects("superellipse", 30, rng)
    p, _, radius = sup.boundary(s)
    a, b, e, turn = (sup.parameters[k][:, None] for k in ("a", "b", "p", "turn"))
    c, t = np.cos(-turn), np.sin(-turn)
    x, y = c * p[..., 0] - t * p[..., 1], t * p[..., 0] + c * p[..., 1]
    np.testing.assert_allclose(np.abs(x / a) ** e + np.abs(y / b) ** e, 1.0, rtol=1e-10)

    rounded = sample_objects("rounded", 30, rng)
    p, n, radius = rounded.boundary(s)
    q = rounded.parameters
    on_arc = np.isfinite(radius)
    assert on_arc.any() and (~on_arc).any()
    # A point on an arc is at its radius from the arc's centre, the normal pointing at it.
    centre = p + radius[..., None] * n
    rows, cols = np.nonzero(on_arc)
    distance = np.min(np.hypot(*(centre[rows, cols][:, None] - q["centre"][rows]).transpose(
        2, 0, 1)), axis=1)
    assert np.all(distance < 1e-9)

    smooth = sample_objects("smooth", 30, rng)
    _, _, radius = smooth.boundary(s)
    assert np.all(radius >= objects.SIZE / 4 * (1 - 1e-12))  # kept strictly convex


def test_polygon_points_lie_on_their_faces():
    rng = np.random.default_rng(3)
    poly = sample_objects("polygon", 50, rng)
    p, n, radius = poly.boundary(rng.random((50, 20)))
    assert np.all(np.isinf(radius))
    V, count = poly.parameters["vertices"], poly.parameters["count"]
    # Each point is on a face line (distance 0) whose inward normal is the point's normal.
    offsets = np.sum((V[:, None] - p[:, :, None]) * n[:, :, None], axis=-1)  # (m, k, V)
    valid = np.arange(V.shape[1])[None, None, :] < count[:, None, None]
    closest = np.min(np.where(valid, np.abs(offsets), np.inf), axis=-1)
    assert np.all(closest < 1e-9)
    assert np.all(np.where(valid, offsets, 0.0) >= -1e-9)  # every vertex on the inner side


def test_at_and_normal_residual_agree_with_the_boundary(drawn):
    rng = np.random.default_rng(4)
    s = rng.random((len(drawn), 7))
    u = drawn.parameter(s)
    p, n, r = drawn.boundary(s)
    p2, n2, r2 = drawn.at(u)
    np.testing.assert_allclose(p2, p, atol=1e-9)
    np.testing.assert_allclose(n2, n, atol=1e-9)
    np.testing.assert_allclose(drawn.normal_at(u), n, atol=1e-9)
    # A point on each normal line: the residual vanishes there, and off it is the distance.
    meet = p[:, 0] + 7.0 * n[:, 0]
    assert np.all(np.abs(drawn.normal_residual(meet, u[:, :1])) < 1e-9)
    off = meet + 2.0 * np.stack([-n[:, 0, 1], n[:, 0, 0]], axis=-1)
    np.testing.assert_allclose(np.abs(drawn.normal_residual(off, u[:, :1]))[:, 0], 2.0,
                               rtol=1e-9)
    shared = drawn.normal_residual(meet, u[0])  # (k,): the same u on every object
    np.testing.assert_allclose(shared, drawn.normal_residual(
        meet, np.broadcast_to(u[0], u.shape)), atol=1e-9)


@pytest.mark.parametrize("family", FAMILIES)
def test_same_generator_state_same_objects(family):
    a = sample_objects(family, 5, np.random.default_rng(8))
    b = sample_objects(family, 5, np.random.default_rng(8))
    for key in a.parameters:
        np.testing.assert_array_equal(a.parameters[key], b.parameters[key])


@pytest.mark.parametrize("args, word", [(("cube", 3), "object"), (("ellipse", 0), "count"),
                                        (("ellipse", 2.5), "count")])
def test_sample_objects_rejects_bad_arguments(args, word):
    with pytest.raises(ValueError, match=word):
        sample_objects(*args, np.random.default_rng(0))
    obj = sample_objects("ellipse", 3, np.random.default_rng(0))
    with pytest.raises(ValueError, match="s must have shape"):
        obj.boundary(np.zeros((2, 4)))
