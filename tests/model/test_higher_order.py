"""Beyond second order: the zero directions of marginal grasps, against exact energies
written here from the geometry alone (mpmath), independently of graspnb.model.higher_order.

Each check builds the grasp's own energy (finger surfaces fixed, the object's moved by a
pose), then follows the zero direction: along a symmetry the energy must stay constant
over a finite motion; elsewhere the least energy over the other directions at amplitude s
(a direct minimisation, no reduction formula) must be c s^4 with the module's c.
"""

import math

import mpmath as mp
import numpy as np
import pytest

from graspnb import Contact, Grasp
from graspnb.model import higher_order as ho
from graspnb.model.grasp import GraspArray
from graspnb.model.outlines import Ellipse, Ellipsoid
from graspnb.model.spatial import SpatialGraspArray, from_planar
from graspnb.model.stability import STATUSES, assess_many, assess_stability
from graspnb.studies import ellipsoids, paper

INF = math.inf
R_STAR_FFP = 60.0 + 4.0 / 60.0  # the paper's r* = 60 + 4 eps, eps = F_n0 / (6 k_n)


# --- exact energies written for the tests ---------------------------------------------


def rot2(theta):
    c, s = mp.cos(theta), mp.sin(theta)
    return lambda p: (c * p[0] - s * p[1], s * p[0] + c * p[1])


def planar_energy(contacts):
    """E(x, y, theta) of planar contacts, each ``(kind, p, n, k, F)``: 'vertex' (a flat
    finger on an object vertex), 'face' (a pointed tip on a flat face), 'circle' (a
    pointed tip on an object circle of centre c: ``(kind, p, n, k, F, c)``)."""

    def E(q):
        x, y, theta = q
        turn = rot2(theta)
        total = mp.mpf(0)
        for kind, p, n, k, F, *extra in contacts:
            p = [mp.mpf(v) for v in p]
            n = [mp.mpf(v) for v in n]
            if kind == "vertex":  # the vertex's depth behind the finger's line
                vx, vy = turn(p)
                w = n[0] * (p[0] - vx - x) + n[1] * (p[1] - vy - y)
            elif kind == "face":  # the tip's depth behind the moved face
                ox, oy = turn(p)
                nu = turn([-n[0], -n[1]])
                w = nu[0] * (ox + x - p[0]) + nu[1] * (oy + y - p[1])
            else:  # the tip's depth inside the moved circle
                c = [mp.mpf(v) for v in extra[0]]
                cx, cy = turn(c)
                w = mp.sqrt(sum((a - b) ** 2 for a, b in zip(c, p, strict=True))) - mp.sqrt(
                    (cx + x - p[0]) ** 2 + (cy + y - p[1]) ** 2)
            total += F * w + k * w * w / 2
        return total

    return E


def hessian(E, d, h="1e-10"):
    h = mp.mpf(h)
    zero = [mp.mpf(0)] * d

    def at(*steps):
        q = list(zero)
        for i, s in steps:
            q[i] += s * h
        return E(q)

    E0 = E(zero)
    H = mp.matrix(d, d)
    for i in range(d):
        H[i, i] = (at((i, 1)) - 2 * E0 + at((i, -1))) / h**2
        for j in range(i):
            H[i, j] = H[j, i] = (at((i, 1), (j, 1)) - at((i, 1), (j, -1)) - at((i, -1), (j, 1))
                                 + at((i, -1), (j, -1))) / (4 * h**2)
    return H


def reduced_energy(E, z, others, s, tries=8):
    """min over y in span(others) of E(s z + y), by Newton with difference derivatives."""
    k = len(others)
    y = [mp.mpf(0)] * k
    step = mp.mpf("1e-12")

    def f(c):
        q = [s * zi + sum(cj * o[i] for cj, o in zip(c, others, strict=True))
             for i, zi in enumerate(z)]
        return E(q)

    for _ in range(tries):
        g = mp.matrix(k, 1)
        H = mp.matrix(k, k)
        f0 = f(y)
        for a in range(k):
            ya, yb = list(y), list(y)
            ya[a] += step
            yb[a] -= step
            fa, fb = f(ya), f(yb)
            g[a] = (fa - fb) / (2 * step)
            H[a, a] = (fa - 2 * f0 + fb) / step**2
            for b in range(a):
                pp, pm, mpp, mm = list(y), list(y), list(y), list(y)
                pp[a] += step; pp[b] += step  # noqa: E702
                pm[a] += step; pm[b] -= step  # noqa: E702
                mpp[a] -= step; mpp[b] += step  # noqa: E702
                mm[a] -= step; mm[b] -= step  # noqa: E702
                H[a, b] = H[b, a] = (f(pp) - f(pm) - f(mpp) + f(mm)) / (4 * step**2)
        delta = mp.lu_solve(H, g)
        y = [a - b for a, b in zip(y, delta, strict=True)]
    return f(y)


def rms_unit(q, points, d):
    """q scaled to 1 mm of RMS contact motion (planar (x, y, theta); spatial (t, phi))."""
    q = np.asarray(q, dtype=float)
    if d == 2:
        v = [q[:2] + q[2] * np.array([-p[1], p[0]]) for p in points]
    else:
        v = [q[:3] + np.cross(q[3:], p) for p in points]
    return q / math.sqrt(np.mean([np.sum(x**2) for x in v]))


def quartic_from_minimum(E, H, points, dim, s_values=("0.02", "0.01")):
    """The reduced energy's s^4 coefficient from direct minimisation, per mm^4 RMS: the
    zero eigenvector of the exact Hessian H, the others as the directions to minimise over
    (``dim``: 2 in the plane, 3 in space)."""
    d = H.rows
    values, vectors = mp.eigsy(H)
    order = sorted(range(d), key=lambda k: abs(values[k]))
    z = [float(vectors[i, order[0]]) for i in range(d)]
    z = rms_unit(z, points, dim)
    others = [[vectors[i, k] for i in range(d)] for k in order[1:]]
    out = []
    for s in s_values:
        s = mp.mpf(s)
        out.append(reduced_energy(E, [mp.mpf(x) for x in z], others, s) / s**4)
    return out, z


# --- the paper's Fig. 1 at its thresholds ---------------------------------------------


def ffp_contacts(r):
    s3 = math.sqrt(3.0)
    return [("vertex", (-15 * s3, -15.0), (s3 / 2, 0.5), 30, 3),
            ("vertex", (15 * s3, -15.0), (-s3 / 2, 0.5), 30, 3),
            ("face", (0.0, r), (0.0, -1.0), 30, 3)]


def test_the_ffp_grasp_at_its_threshold_is_stable_at_fourth_order():
    """Called marginal by the linear verdict; its energy along the zero direction, on the
    best nearby curve, grows as c s^4 with c > 0 (found by minimising the exact energy)."""
    grasp = paper.fig1_grasp("ffp", distance=R_STAR_FFP)
    linear = assess_stability(grasp, higher_order=False)
    assert linear.status == "marginal"
    verdict = assess_stability(grasp)
    assert verdict.status == "stable at fourth order" and verdict.stable
    h = verdict.higher_order
    assert h.order == 4 and h.cubic <= h.cubic_bound < 1e-10
    assert h.quartic > 1e3 * h.quartic_bound
    assert "fourth order" in verdict.reason and "s^4" in verdict.reason
    with mp.workdps(40):
        E = planar_energy(ffp_contacts(R_STAR_FFP))
        H = hessian(E, 3)
        points = [c[1] for c in ffp_contacts(R_STAR_FFP)]
        (c_big, c_small), z = quartic_from_minimum(E, H, points, 2)
    # E_red(s) = c s^4 + O(s^6) (the mirror x -> -x makes it even): Richardson.
    c = float((4 * c_small - c_big) / 3)
    assert c > 0 and c == pytest.approx(h.quartic, rel=1e-6)
    assert abs(abs(np.dot(z, h.direction)) / np.dot(z, z) - 1) < 1e-6  # the same motion


def test_the_ppf_grasp_at_its_threshold_is_unstable_at_fourth_order():
    grasp = paper.fig1_grasp("ppf", distance=60.0 - 4.0 / 60.0)
    assert assess_stability(grasp, higher_order=False).status == "marginal"
    verdict = assess_stability(grasp)
    h = verdict.higher_order
    assert verdict.status == "unstable" and h.order == 4 and h.quartic < -1e3 * h.quartic_bound
    assert verdict.reason.startswith("unstable at fourth order")
    s3 = math.sqrt(3.0)
    contacts = [("face", (-15 * s3, -15.0), (s3 / 2, 0.5), 30, 3),
                ("face", (15 * s3, -15.0), (-s3 / 2, 0.5), 30, 3),
                ("vertex", (0.0, 60.0 - 4.0 / 60.0), (0.0, -1.0), 30, 3)]
    with mp.workdps(40):
        E = planar_energy(contacts)
        (c_big, c_small), _ = quartic_from_minimum(E, hessian(E, 3), [c[1] for c in contacts], 2)
    assert float((4 * c_small - c_big) / 3) == pytest.approx(h.quartic, rel=1e-6)


def test_an_asymmetric_threshold_is_unstable_at_third_order():
    """Case pfp has no mirror: at its threshold the cubic term is nonzero (a fold)."""
    relation, r_star = paper.fig1_threshold_symbolic("pfp", (30, 30, 30), 3)
    grasp = paper.fig1_grasp("pfp", distance=float(r_star))
    verdict = assess_stability(grasp)
    h = verdict.higher_order
    assert verdict.status == "unstable" and h.order == 3 and h.cubic > 1e6 * h.cubic_bound
    s3 = math.sqrt(3.0)
    contacts = [("face", (-15 * s3, -15.0), (s3 / 2, 0.5), 30, 3),
                ("vertex", (15 * s3, -15.0), (-s3 / 2, 0.5), 30, 3),
                ("face", (0.0, float(r_star)), (0.0, -1.0), 30, 3)]
    with mp.workdps(40):
        E = planar_energy(contacts)
        values, vectors = mp.eigsy(hessian(E, 3))
        k = min(range(3), key=lambda j: abs(values[j]))
        z = rms_unit([float(vectors[i, k]) for i in range(3)], [c[1] for c in contacts], 2)
        others = [[vectors[i, j] for i in range(3)] for j in range(3) if j != k]
        zz = [mp.mpf(x) for x in z]
        s = mp.mpf("1e-3")
        up, down = (reduced_energy(E, zz, others, sign * s) for sign in (1, -1))
    # Odd: one side falls. Its size is the module's cubic coefficient.
    assert up * down < 0
    assert float((up - down) / (2 * s**3)) == pytest.approx(
        math.copysign(h.cubic, float(up - down)), rel=1e-3)


def test_the_three_lines_through_o_are_left_marginal_with_the_reason():
    """Case ppp at r* = -60: its fourth-order term vanishes too (a translation of 30 theta^2
    zeroes every overlap), so nothing is decided, and the reason says so."""
    verdict = assess_stability(paper.fig1_grasp("ppp", distance=-60.0))
    assert verdict.status == "marginal" and not verdict.stable
    assert "zero within its error" in verdict.reason
    assert verdict.reason.startswith("marginal: K is singular to rounding")


def test_redundant_rigid_contacts_are_not_expanded():
    verdict = assess_stability(paper.fig1_grasp("ffp", (INF,) * 3, 3.0, 60.0))
    assert verdict.status == "marginal" and "redundant" in verdict.reason


def test_a_rigid_contact_is_a_constraint_to_every_order():
    """ffp with a rigid third finger at its threshold: the energy on the constraint's
    manifold, against the exact one with y solved from the third overlap w3 = 0."""
    relation, r_star = paper.fig1_threshold_symbolic("ffp", (30, 30, paper.sp.oo), 3)
    r = float(r_star)
    grasp = paper.fig1_grasp("ffp", (30.0, 30.0, INF), 3.0, r)
    linear = assess_stability(grasp, higher_order=False)
    assert linear.status == "marginal" and linear.dof == 2
    verdict = assess_stability(grasp)
    h = verdict.higher_order
    assert verdict.status in ("stable at fourth order", "unstable") and h.order == 4
    s3 = math.sqrt(3.0)
    springs = planar_energy(ffp_contacts(r)[:2])

    def E(q):  # (x, theta): the tip (0, r) stays on the moved face, w3 = 0 exactly
        x, theta = q
        y = (r * mp.cos(theta) - r + x * mp.sin(theta)) / mp.cos(theta)
        return springs([x, y, theta])

    with mp.workdps(40):
        points = [(-15 * s3, -15.0), (15 * s3, -15.0), (0.0, r)]
        H = hessian(E, 2)
        values, vectors = mp.eigsy(H)
        k = min(range(2), key=lambda j: abs(values[j]))
        zx, zt = float(vectors[0, k]), float(vectors[1, k])
        z = rms_unit([zx, 0.0, zt], points, 2)  # y moves only at second order
        other = [[vectors[0, 1 - k], vectors[1, 1 - k]]]
        c = [reduced_energy(E, [mp.mpf(z[0]), mp.mpf(z[2])], other, mp.mpf(s)) / mp.mpf(s) ** 4
             for s in ("0.02", "0.01")]
    c = float((4 * c[1] - c[0]) / 3)
    assert math.copysign(1, c) == math.copysign(1, h.quartic)
    assert c == pytest.approx(h.quartic, rel=1e-6)
    assert verdict.status == ("stable at fourth order" if c > 0 else "unstable")


# --- symmetries ---------------------------------------------------------------------


def test_the_pointed_pinch_slides_freely_along_its_faces():
    """The paper's Fig. 6: marginal in y, an exact symmetry of both flat faces."""
    grasp = paper.fig6_grasp("p")
    verdict = assess_stability(grasp)
    h = verdict.higher_order
    assert verdict.status == "neutral (symmetry)" and not verdict.stable
    assert "slides along (0, 1)" in verdict.reason and "flat side" in verdict.reason
    np.testing.assert_allclose(np.abs(h.symmetric[:, 0]), [0, 1, 0], atol=1e-12)
    with mp.workdps(50):
        E = planar_energy([("face", (-20.0, 0.0), (1.0, 0.0), 30, 3),
                           ("face", (20.0, 0.0), (-1.0, 0.0), 30, 3)])
        moved = [E([0, mp.mpf(s), 0]) for s in ("0.5", "-1.5", "3")]
    assert max(abs(e) for e in moved) < 1e-30


def test_the_pinch_in_space_has_three_free_motions_all_symmetries():
    """Embedded in space the pointed pinch is marginal in three directions: the two
    slides along its faces and the turn about the fingers' line, all exact symmetries;
    the turn in the plane (the paper's 'stable for small rotations') is the one held."""
    spatial = from_planar(paper.fig6_grasp("p"))
    linear = assess_many(spatial, higher_order=False)
    assert linear.status[0] == "marginal" and np.sum(np.abs(linear.eigenvalues[0]) < 1e-12) == 3
    verdict = assess_stability(spatial)
    assert verdict.status == "neutral (symmetry)"
    assert "slides in the plane normal to (1, 0, 0)" in verdict.reason
    assert "turns about the axis along (1, 0, 0)" in verdict.reason
    assert verdict.higher_order.symmetric.shape[1] == 3
    assert verdict.higher_order.symmetry_residual < 1e-40


def circle_grasp(radius=25.0, centre=(3.0, -2.0), angles=(90.0, 210.0, 330.0)):
    """Pointed tips on a circle, normals through its centre (equal preloads balance)."""
    contacts = []
    for a in np.radians(angles):
        n = np.array([math.cos(a), math.sin(a)])
        contacts.append(Contact(np.asarray(centre) + radius * n, -n, INF, 1 / radius, 30.0,
                                3.0))
    return Grasp(contacts)


def test_a_circle_held_by_pointed_tips_turns_freely_about_its_centre():
    grasp = circle_grasp()
    verdict = assess_stability(grasp)
    h = verdict.higher_order
    assert verdict.status == "neutral (symmetry)"
    assert "turns about (3, -2) (the circle's centre)" in verdict.reason
    points = [c.position for c in grasp.contacts]
    with mp.workdps(50):
        E = planar_energy([("circle", p, -c.direction, 30, 3, (3.0, -2.0))
                           for p, c in zip(points, grasp.contacts, strict=True)])
        c = np.array([3.0, -2.0])
        moved = []
        for theta in ("0.3", "-0.05"):  # a finite turn about the centre: t = c - R c
            turn = rot2(mp.mpf(theta))
            rc = turn([mp.mpf(3), mp.mpf(-2)])
            moved.append(E([c[0] - rc[0], c[1] - rc[1], mp.mpf(theta)]))
    assert max(abs(e) for e in moved) < 1e-30
    # The module takes the data as given: centres p + rho n agree to rounding.
    assert h.symmetry_residual < 1e-12


def axis_grasp(semi, tips, preload=3.0, rotation=None, centre=None):
    semi = np.asarray(semi, dtype=float)
    R = np.eye(3) if rotation is None else np.asarray(rotation)
    c = np.zeros(3) if centre is None else np.asarray(centre, dtype=float)
    points, _ = ellipsoids.axis_grasp(semi[None], R[None], c[None])
    return ellipsoids.ellipsoid_grasp(semi[None], R[None], c[None], points,
                                      np.asarray(tips, dtype=float)[None], 30.0, preload)


def test_a_sphere_turns_freely_about_its_centre_turned_and_moved():
    R = np.linalg.qr(np.random.default_rng(4).normal(size=(3, 3)))[0]
    grasp = axis_grasp((25.0,) * 3, [5.0] * 6, rotation=R, centre=(10.0, -4.0, 7.0))
    verdict = assess_stability(grasp)
    h = verdict.higher_order
    assert verdict.status == "neutral (symmetry)" and h.symmetric.shape[1] == 3
    assert "turns about (10, -4, 7) (the sphere's centre)" in verdict.reason
    assert h.symmetry_residual < 1e-12  # the data's centres p + rho n agree to rounding
    # Independently: round tips on the sphere, the object turned about its centre by a
    # finite screw (t = c - R c): its centre, all its energy depends on, stays.
    with mp.workdps(50):
        centre = [mp.mpf(v) for v in (10.0, -4.0, 7.0)]
        tips = [[mp.mpf(v) for v in p - 5.0 * n] for p, n in zip(
            grasp.position[0], grasp.direction[0], strict=True)]
        rest = None
        for axis in np.eye(3):
            R = ho.rotation_3d([mp.mpf(0.2 * a) for a in axis])
            Rc = [sum(R[i][j] * centre[j] for j in range(3)) for i in range(3)]
            moved = [Rc[i] + (centre[i] - Rc[i]) for i in range(3)]
            total = mp.mpf(0)
            for tip in tips:
                w = 30 - mp.sqrt(sum((a - b) ** 2 for a, b in zip(tip, moved, strict=True)))
                total += 3 * w + 15 * w * w
            rest = total if rest is None else rest
            assert abs(total - rest) < 1e-40


def test_four_flat_fingers_on_an_ellipsoid_let_it_slide_along_its_long_axis():
    R = np.array([[math.cos(0.5), -math.sin(0.5), 0.0], [math.sin(0.5), math.cos(0.5), 0.0],
                  [0.0, 0.0, 1.0]])
    semi = np.array([40.0, 30.0, 20.0])
    points, normals = ellipsoids.axis_grasp(semi[None], R[None], np.zeros((1, 3)))
    keep = [2, 3, 4, 5]  # the short axes' ends
    grasp = ellipsoids.ellipsoid_grasp(semi[None], R[None], np.zeros((1, 3)),
                                       points[:, keep], np.full((1, 4), np.inf), 30.0, 3.0)
    for outline in (None, Ellipsoid(semi, R.T)):
        verdict = assess_stability(grasp, outline=outline)
        h = verdict.higher_order
        assert verdict.status == "neutral (symmetry)"
        assert "the finger's plane at every contact" in verdict.reason
        along = h.symmetric[:3, 0] / np.linalg.norm(h.symmetric[:3, 0])
        assert abs(abs(along @ R[:, 0]) - 1) < 1e-12 and np.allclose(h.symmetric[3:, 0], 0)
    # Independently: the support function of the ellipsoid along each finger's axis.
    A_inv = R @ np.diag(semi**2) @ R.T
    with mp.workdps(50):
        M = mp.matrix(A_inv.tolist())
        for s in ("5", "-0.7"):
            t = [mp.mpf(s) * mp.mpf(v) for v in R[:, 0]]
            total = mp.mpf(0)
            for p, n in zip(points[0, keep], normals[0, keep], strict=True):
                nn = mp.matrix(list(n))
                w = (sum(nn[i] * (mp.mpf(p[i]) - t[i]) for i in range(3))
                     + mp.sqrt((nn.T * M * nn)[0]))
                total += 3 * w + 15 * w * w
            assert abs(total - _support_rest(points[0, keep], normals[0, keep], M)) < 1e-30


def _support_rest(points, normals, M):
    total = mp.mpf(0)
    for p, n in zip(points, normals, strict=True):
        nn = mp.matrix(list(n))
        w = sum(nn[i] * mp.mpf(p[i]) for i in range(3)) + mp.sqrt((nn.T * M * nn)[0])
        total += 3 * w + 15 * w * w
    return total


def test_a_cylinder_slides_along_and_turns_about_its_axis():
    """Pointed tips round a cylinder's middle, normals through its axis (z)."""
    angles = np.radians([0.0, 120.0, 240.0])
    n = np.c_[np.cos(angles), np.sin(angles), np.zeros(3)]
    points = 12.0 * n + np.array([0.0, 0.0, 5.0])
    # Object radii 12 mm along the circle (the first direction), inf along the axis z.
    grasp = SpatialGraspArray(points[None], -n[None], np.zeros((1, 3, 2)),
                              np.tile([12.0, np.inf], (1, 3, 1)), np.full((1, 3), 30.0),
                              np.full((1, 3), 3.0),
                              object_axis=np.stack([np.cross([0, 0, 1.0], -v) for v in n])[None])
    verdict = assess_stability(grasp)
    assert verdict.status == "neutral (symmetry)"
    assert "slides along (0, 0, 1)" in verdict.reason
    assert "turns about the axis along (0, 0, 1) through (0, 0, 0)" in verdict.reason
    assert "the object's cylinder at every contact" in verdict.reason
    assert verdict.higher_order.symmetry_residual < 1e-12  # the data's rounding
    # Independently: a tip's depth is the radius less its distance from the moved axis,
    # |(p - a') x d'| with a' = R a + t and d' = R d; slid 3 mm along the axis and turned
    # 0.4 rad about it the energy stays, turned about x it does not.
    with mp.workdps(50):
        tips = [[mp.mpf(v) for v in p] for p in points]

        def energy(phi, t):
            R = ho.rotation_3d([mp.mpf(v) for v in phi])
            a = [sum(R[i][j] * 0 for j in range(3)) + t[i] for i in range(3)]
            d = [R[i][2] for i in range(3)]
            total = mp.mpf(0)
            for p in tips:
                r = [p[i] - a[i] for i in range(3)]
                cross = [r[1] * d[2] - r[2] * d[1], r[2] * d[0] - r[0] * d[2],
                         r[0] * d[1] - r[1] * d[0]]
                w = 12 - mp.sqrt(sum(v * v for v in cross))
                total += 3 * w + 15 * w * w
            return total

        rest = energy((0, 0, 0), (0, 0, 0))
        assert abs(energy((0, 0, "0.4"), (0, 0, 3)) - rest) < 1e-30
        assert abs(energy(("0.05", 0, 0), (0, 0, 0)) - rest) > 1e-6


def test_the_flat_pinch_stays_unstable_and_its_slide_is_a_symmetry():
    """fig6_pinch_flat: unstable at second order (its turn), so nothing beyond runs; its
    slide is nonetheless an exact symmetry of the flat fingers."""
    grasp = paper.fig6_grasp("f")
    verdict = assess_stability(grasp)
    assert verdict.status == "unstable" and verdict.higher_order is None
    fingers, objects, _, _ = ho.contact_surfaces(grasp.as_array())
    slide = np.array([[0.0], [1.0], [0.0]])
    for f in fingers:
        assert isinstance(f, ho.Flat)
        assert np.linalg.matrix_rank(np.hstack([f.twists(2), slide])) == 1


# --- a spatial threshold, with the exact ellipsoid --------------------------------------


def pair_grasp(r, semi=(20.0, 15.0, 12.0)):
    semi = np.asarray(semi)
    points, _ = ellipsoids.axis_grasp(semi)
    tips = np.array([r, r, 50.0, 50.0, 50.0, 50.0])
    return ellipsoids.ellipsoid_grasp(semi[None], np.eye(3)[None], np.zeros((1, 3)),
                                      points[None], tips[None], np.full((1, 6), 20.0),
                                      np.array([[1.0, 1.0, 1.5, 1.5, 1.5, 1.5]]))


R_STAR_PAIR = 7.683720930231723  # the long pair's critical tip radius [mm], to rounding


def ellipsoid_energy(semi, tips, k, F):
    """E(t, phi) of round tips (centre, radius) on the ellipsoid, centre O, axes x y z."""
    a2 = [mp.mpf(v) ** 2 for v in semi]

    def distance(y):  # from a point outside to the ellipsoid, by Newton on the foot
        mu = mp.mpf(0)
        for _ in range(60):
            x = [yi / (1 + mu / ai) for yi, ai in zip(y, a2, strict=True)]
            f = sum(xi**2 / ai for xi, ai in zip(x, a2, strict=True)) - 1
            df = sum(-2 * yi**2 / (ai**2 * (1 + mu / ai) ** 3)
                     for yi, ai in zip(y, a2, strict=True))
            step = f / df
            mu -= step
            if abs(step) < mp.mpf(10) ** (-mp.mp.dps + 5):
                break
        x = [yi / (1 + mu / ai) for yi, ai in zip(y, a2, strict=True)]
        return mp.sqrt(sum((a - b) ** 2 for a, b in zip(x, y, strict=True)))

    def E(q):
        t, phi = q[:3], q[3:]
        R = ho.rotation_3d(phi)
        total = mp.mpf(0)
        for (c, rho), ki, Fi in zip(tips, k, F, strict=True):
            # The tip's centre in the body frame: R^T (c - t).
            d = [c[i] - t[i] for i in range(3)]
            y = [sum(R[j][i] * d[j] for j in range(3)) for i in range(3)]
            w = rho - distance(y)
            total += Fi * w + ki * w * w / 2
        return total

    return E


@pytest.mark.slow
def test_a_spatial_threshold_is_decided_at_fourth_order_with_the_exact_ellipsoid():
    grasp = pair_grasp(R_STAR_PAIR)
    assert assess_many(grasp, higher_order=False).status[0] == "marginal"
    semi = (20.0, 15.0, 12.0)
    verdict = assess_stability(grasp, outline=Ellipsoid(semi))
    h = verdict.higher_order
    assert verdict.status == "stable at fourth order" and h.order == 4
    assert "object: its outline, an ellipsoid" in h.surfaces
    # Without the outline the osculating paraboloids differ at fourth order, not in sign.
    osculating = assess_stability(grasp).higher_order
    assert osculating.status == "stable at fourth order" and "paraboloid" in osculating.surfaces
    assert osculating.quartic == pytest.approx(h.quartic, rel=0.05)
    assert osculating.quartic != pytest.approx(h.quartic, rel=1e-6)
    # Independently: the exact energy of the round tips on the ellipsoid along the zero
    # direction (a turn about y). The three mirrors of the grasp keep that turn up to its
    # sign, so the best nearby curve is the line itself (no s^2 part): the module's too,
    # and no small step off it lowers the exact energy.
    assert np.abs(h.curve).max() < 1e-9
    points = grasp.position[0]
    normals = grasp.direction[0]
    radii = [R_STAR_PAIR] * 2 + [50.0] * 4
    with mp.workdps(30):
        tips = [([mp.mpf(v) for v in p - r * n], mp.mpf(r)) for p, n, r in zip(
            points, normals, radii, strict=True)]
        E = ellipsoid_energy(semi, tips, [20] * 6, [1, 1, 1.5, 1.5, 1.5, 1.5])
        z = rms_unit(h.direction, points, 3)
        assert abs(z[4]) > 0.99 * np.linalg.norm(z)
        values = []
        for s in ("0.04", "0.02"):
            s = mp.mpf(s)
            q = [s * mp.mpf(x) for x in z]
            on = E(q)
            for j in (0, 1, 2, 3, 5):
                for sign in (1, -1):
                    off = list(q)
                    off[j] += sign * s**2 / 10
                    assert E(off) > on
            values.append(on / s**4)
    c = float((4 * values[1] - values[0]) / 3)
    assert c > 0 and c == pytest.approx(h.quartic, rel=1e-4)


# --- the planar outline --------------------------------------------------------------


ELLIPSE = (40.0, 25.0)


def ellipse_threshold_grasp(r):
    """Pointed tips on the ends of an ellipse's short axis (40 x 25 mm), concave round tips
    of radius -r on its long axis' ends: they cradle the turn only while r is below a
    threshold."""
    a, b = ELLIPSE
    points = [(0.0, b), (0.0, -b), (a, 0.0), (-a, 0.0)]
    normals = [(0.0, -1.0), (0.0, 1.0), (-1.0, 0.0), (1.0, 0.0)]
    object_radii = [a * a / b, a * a / b, b * b / a, b * b / a]
    finger = [INF, INF, -1.0 / r, -1.0 / r]
    return GraspArray(np.array([points]), np.array([normals]), np.array([finger]),
                      np.array([[1.0 / x for x in object_radii]]), np.full((1, 4), 30.0),
                      np.full((1, 4), 3.0))


def ellipse_energy(r):
    """E(x, y, theta) on the exact ellipse: a tip's depth is minus its signed distance to
    the moved ellipse, a concave tip's overlap the local greatest distance of the ellipse
    from its centre minus r; both by Newton on the ellipse's parameter."""
    a, b = (mp.mpf(v) for v in ELLIPSE)
    r = mp.mpf(r)
    tips = [("point", (0, b), 0), ("point", (0, -b), mp.pi), ("round", (a + 0 - r, 0), 0),
            ("round", (-a + r, 0), mp.pi)]
    starts = [mp.pi / 2, -mp.pi / 2, mp.mpf(0), mp.pi]

    def E(q):
        x, y, theta = q
        turn = rot2(theta)
        total = mp.mpf(0)
        for (kind, c, _), t in zip(tips, starts, strict=True):
            c = [mp.mpf(v) for v in c]

            def point(t):
                px, py = turn((a * mp.cos(t), b * mp.sin(t)))
                return px + x, py + y

            def dist2(t, c=c):
                px, py = point(t)
                return (px - c[0]) ** 2 + (py - c[1]) ** 2

            h = mp.mpf("1e-15")
            for _ in range(40):  # a critical point of the distance, near the contact
                d1 = (dist2(t + h) - dist2(t - h)) / (2 * h)
                d2 = (dist2(t + h) - 2 * dist2(t) + dist2(t - h)) / h**2
                t -= d1 / d2
                if abs(d1 / d2) < mp.mpf("1e-30"):
                    break
            gap = mp.sqrt(dist2(t))
            if kind == "point":  # inside: depth = distance to the curve
                w = gap
                px, py = point(t)
                outward = turn((b * mp.cos(t), a * mp.sin(t)))
                if outward[0] * (c[0] - px) + outward[1] * (c[1] - py) > 0:
                    w = -gap
            else:
                w = gap - r
            total += 3 * w + 15 * w * w
        return total

    return E


@pytest.mark.slow
def test_the_ellipse_outline_is_the_exact_surface():
    """On the axis ends the osculating circles and the ellipse agree to second order but
    not beyond: with the outline the quartic is the ellipse's own (found independently)."""
    lo, hi = 30.0, 3000.0
    for _ in range(200):  # the threshold to rounding: where the linear verdict is marginal
        mid = 0.5 * (lo + hi)
        v = assess_many(ellipse_threshold_grasp(mid), higher_order=False)
        if v.status[0] == "marginal":
            break
        lo, hi = (mid, hi) if v.status[0] == "stable" else (lo, mid)
    grasp = ellipse_threshold_grasp(mid)
    assert assess_many(grasp, higher_order=False).status[0] == "marginal"
    exact = assess_many(grasp, outline=Ellipse((0.0, 0.0), ELLIPSE)).higher_order[0]
    circles = assess_many(grasp).higher_order[0]
    assert exact.order == circles.order == 4
    assert "ellipse" in exact.surfaces and "osculating circles" in circles.surfaces
    # They differ by far more than either is known to (2e-4 of it, here).
    assert abs(exact.quartic - circles.quartic) > 1e3 * (exact.quartic_bound
                                                         + circles.quartic_bound)
    with mp.workdps(40):
        E = ellipse_energy(mid)
        points = [c for c in grasp.position[0]]
        (c_big, c_small), _ = quartic_from_minimum(E, hessian(E, 3), points, 2)
    c = float((4 * c_small - c_big) / 3)
    assert c == pytest.approx(exact.quartic, rel=1e-6)
    assert exact.status == ("stable at fourth order" if c > 0 else "unstable")


# --- the vocabulary, and where the step runs -----------------------------------------


def test_the_new_statuses_are_in_the_vocabulary():
    assert "stable at fourth order" in STATUSES and "neutral (symmetry)" in STATUSES


@pytest.mark.slow
def test_only_marginal_verdicts_are_decided_beyond_second_order():
    """Thousands of random grasps, with marginal ones among them: every other verdict is
    unchanged, and the step ran exactly where the linear verdict was marginal."""
    from graspnb.studies import survey

    sampled = survey.sample_grasps("mixed", 3, 4000, seed=3).grasps
    extra = GraspArray.from_grasps([circle_grasp(), paper.fig1_grasp("ffp", distance=R_STAR_FFP),
                                    paper.fig1_grasp("ppf", distance=60.0 - 4.0 / 60.0),
                                    paper.fig1_grasp("ffp", distance=80.0)])
    pinches = GraspArray.from_grasps([paper.fig6_grasp("p"), paper.fig6_grasp("f")])
    batches = [sampled, extra, pinches, from_planar(paper.fig6_grasp("p")),
               pair_grasp(R_STAR_PAIR), pair_grasp(12.0)]
    for batch in batches:
        before = assess_many(batch, higher_order=False)
        after = assess_many(batch)
        marginal = before.status == "marginal"
        assert np.array_equal(after.status[~marginal], before.status[~marginal])
        assert np.array_equal(after.stable[~marginal], before.stable[~marginal])
        ran = (np.array([h is not None for h in after.higher_order])
               if after.higher_order is not None else np.zeros(len(before), dtype=bool))
        assert np.array_equal(ran, marginal)
        np.testing.assert_array_equal(after.eigenvalues, before.eigenvalues)
        assert set(after.status[marginal]) <= {"marginal", "unstable", "stable at fourth order",
                                               "neutral (symmetry)"}
    assert len(sampled) >= 3000
    from graspnb.studies.spatial_survey import sample_geometry

    geometry = sample_geometry(np.random.default_rng(5), 2000)
    for radius in (0.0, 10.0, np.inf):
        batch = geometry.grasps(radius)
        before = assess_many(batch, higher_order=False, spectrum=False)
        after = assess_many(batch, spectrum=False)
        marginal = before.status == "marginal"
        assert np.array_equal(after.status[~marginal], before.status[~marginal])
    assert assess_many(extra).status.tolist() == [
        "neutral (symmetry)", "stable at fourth order", "unstable", "stable"]
    assert assess_many(extra).stable.tolist() == [False, True, False, True]
    assert assess_many(pinches).status.tolist() == ["neutral (symmetry)", "unstable"]


def test_without_the_spectrum_the_step_gets_it():
    grasps = GraspArray.from_grasps([paper.fig1_grasp("ffp", distance=R_STAR_FFP),
                                     paper.fig1_grasp("ffp", distance=80.0)])
    quick = assess_many(grasps, spectrum=False)
    assert quick.status.tolist() == ["stable at fourth order", "stable"]
    assert np.isnan(quick.margin).all()


def test_the_search_codes_count_fourth_order_as_stable_and_neutral_as_undecided():
    from graspnb.model.search import STABLE, UNDECIDED, verdict_codes

    codes = verdict_codes(["stable at fourth order", "neutral (symmetry)"])
    assert codes.tolist() == [STABLE, UNDECIDED]


def test_an_unloaded_contact_keeps_only_a_fourth_order_stability():
    """The pinch with a zero-preload contact below: without it the pinch is neutral (its
    slide), and the contact may hold the slide one way only: left marginal."""
    contacts = list(paper.fig6_grasp("p").contacts)
    contacts.append(Contact((0.0, -10.0), (0.0, 1.0), INF, 0.0, 30.0, 0.0))
    verdict = assess_stability(Grasp(contacts))
    assert verdict.status == "marginal" and not verdict.stable
    assert "unloaded contact(s) 3" in verdict.reason


def in_metres(grasp):
    return Grasp([Contact(c.position / 1e3, c.direction, c.finger_curvature * 1e3,
                          c.object_curvature * 1e3, c.stiffness * 1e3, c.preload)
                  for c in grasp.contacts])


def test_the_quartic_is_the_same_in_every_frame_and_scales_as_a_stiffness_per_area():
    """Moved 1e4 mm and turned, the same N/mm^3 (to its bound); in metres, N/m^3."""
    grasp = paper.fig1_grasp("ffp", distance=R_STAR_FFP)
    here = assess_stability(grasp).higher_order
    for moved in (grasp.moved(2.0, (1e4, -1e4)), grasp.moved(0.3, (-50.0, 20.0))):
        there = assess_stability(moved)
        assert there.status == "stable at fourth order"
        assert abs(there.higher_order.quartic - here.quartic) <= there.higher_order.quartic_bound
    metres = assess_stability(in_metres(grasp)).higher_order
    assert metres.quartic == pytest.approx(here.quartic * 1e9, rel=1e-9)


def test_the_step_is_quick_where_it_matters():
    """A symmetry costs a few exact evaluations; a planar quartic well under a second."""
    import time

    start = time.perf_counter()
    assess_stability(paper.fig6_grasp("p"))
    assess_stability(circle_grasp())
    symmetric = time.perf_counter() - start
    start = time.perf_counter()
    assess_stability(paper.fig1_grasp("ffp", distance=R_STAR_FFP))
    quartic = time.perf_counter() - start
    assert symmetric < 1.0 and quartic < 3.0


@pytest.mark.slow
def test_two_zero_directions_are_decided_on_their_circle():
    """A spheroid (20, 15, 15) with the long pair's tips at their critical radius: three
    zero directions, the turn about the long axis an exact symmetry (of the spheroid, and
    of the long pair's round tips) and the two turns across it decided together: the
    quartic form's least value on their circle, from its exact critical points, against
    the exact energy minimised over the translations along the turns across."""
    semi = (20.0, 15.0, 15.0)
    r = 1.328125  # the critical radius, exactly: both turns across change sign there
    grasp = pair_grasp(r, semi)
    linear = assess_many(grasp, higher_order=False)
    assert linear.status[0] == "marginal" and np.sum(np.abs(linear.eigenvalues[0]) < 1e-12) == 3
    verdict = assess_stability(grasp, outline=Ellipsoid(semi))
    h = verdict.higher_order
    assert verdict.status == "neutral (symmetry)" and h.order == 4 and not verdict.stable
    assert "turns about the axis along (1, 0, 0) through (0, 0, 0)" in verdict.reason
    assert "the other zero directions are stable at fourth order" in verdict.reason
    assert h.symmetric.shape[1] == 1 and h.zero_motions.shape[1] == 3
    points, normals = grasp.position[0], grasp.direction[0]
    radii = [r] * 2 + [50.0] * 4
    with mp.workdps(30):
        tips = [([mp.mpf(v) for v in p - rho * n], mp.mpf(rho)) for p, n, rho in zip(
            points, normals, radii, strict=True)]
        E = ellipsoid_energy(semi, tips, [20] * 6, [1, 1, 1.5, 1.5, 1.5, 1.5])
        moves = [[mp.mpf(1 if i == j else 0) for i in range(6)] for j in range(3)]
        found = {}
        for name, turn in (("y", [0, 0, 0, 0, 1, 0]), ("diagonal", [0, 0, 0, 0, 1, 1])):
            z = rms_unit(turn, points, 3)
            c = [reduced_energy(E, [mp.mpf(x) for x in z], moves, mp.mpf(s), tries=4)
                 / mp.mpf(s) ** 4 for s in ("0.04", "0.02")]
            found[name] = float((4 * c[1] - c[0]) / 3)
    least = min(found.values())
    assert least > 0 and h.quartic == pytest.approx(least, rel=1e-4)
    assert h.quartic <= max(found.values()) * (1 + 1e-4)


def test_outlines_in_space_give_their_faces_and_sides():
    """A box held by pointed tips on four side faces slides along z (its faces'
    symmetry); a cylinder held round its side slides along and turns about its axis."""
    from graspnb.model.outlines import Box, Cylinder

    box = Box((0.0, 0.0, 0.0), (40.0, 30.0, 20.0))
    places = [box.place([a, 0.0]) for a in (0.0, 90.0, 180.0, 270.0)]
    grasp = SpatialGraspArray(np.array([[p.point for p in places]]),
                              np.array([[p.normal for p in places]]), np.zeros((1, 4, 2)),
                              np.full((1, 4, 2), np.inf), np.full((1, 4), 30.0),
                              np.full((1, 4), 3.0))
    verdict = assess_stability(grasp, outline=box)
    assert verdict.status == "neutral (symmetry)"
    assert "slides along (0, 0, 1)" in verdict.reason
    assert "object: its outline, a box (plane)" in verdict.higher_order.surfaces
    cylinder = Cylinder((0.0, 0.0, 5.0), (0.0, 0.0, 1.0), 12.0, 30.0)
    places = [cylinder.place([a, 0.0]) for a in (0.0, 120.0, 240.0)]
    grasp = SpatialGraspArray(np.array([[p.point for p in places]]),
                              np.array([[p.normal for p in places]]), np.zeros((1, 3, 2)),
                              np.array([[p.object_radii for p in places]]),
                              np.full((1, 3), 30.0), np.full((1, 3), 3.0),
                              object_axis=np.array([[p.object_direction for p in places]]))
    verdict = assess_stability(grasp, outline=cylinder)
    assert verdict.status == "neutral (symmetry)"
    assert "slides along (0, 0, 1)" in verdict.reason
    assert "turns about the axis along (0, 0, 1) through (0, 0, 0)" in verdict.reason  # on it
    assert "object: its outline, a cylinder" in verdict.higher_order.surfaces


def test_an_outline_that_is_not_smooth_at_a_contact_is_not_expanded():
    """A rounded polygon's arc meets its side at a contact: the curvature jumps there."""
    from graspnb.model.outlines import RoundedPolygon

    shape = RoundedPolygon([(-20.0, -20.0), (20.0, -20.0), (20.0, 20.0), (-20.0, 20.0)], 5.0)
    with pytest.raises(ho.Unsupported, match="not smooth"):
        ho.outline_surface(shape, (15.0, 20.0), (0.0, -1.0))
    surface, gap = ho.outline_surface(shape, (0.0, 20.0), (0.0, -1.0))
    assert isinstance(surface, ho.Flat) and gap == 0.0
    surface, _ = ho.outline_surface(shape, (20.0 - 5.0 + 5.0 / math.sqrt(2),
                                            20.0 - 5.0 + 5.0 / math.sqrt(2)),
                                    (-1 / math.sqrt(2), -1 / math.sqrt(2)))
    assert isinstance(surface, ho.Round) and surface.radius == 5.0
    np.testing.assert_allclose(surface.c, [15.0, 15.0], atol=1e-12)


def test_the_kept_stencil_is_the_stencil_computed_again():
    """taylor's interpolation inverse is kept per step and precision (one grasp fits many
    curves with one step): the kept one is the one computed afresh, at each precision."""
    for dps in (30, 60):
        with mp.workdps(dps):
            h = mp.mpf("0.0123")
            for offset, count in ((0, 4), (1, 3)):
                kept = ho._stencil(h._mpf_, offset, count, mp.mp.prec)
                again = ho._stencil.__wrapped__(h._mpf_, offset, count, mp.mp.prec)
                assert kept[0] == again[0] and kept[1] == again[1]
            fit = ho.taylor(lambda s: 3 * s - 2 * s**2 + s**3 / 7 + 5 * s**4, h)
            assert fit.c == pytest.approx((3.0, -2.0, 1.0 / 7.0, 5.0), rel=1e-12)
    assert ho._stencil.cache_info().maxsize == 256
