"""An independent check of the spatial K_tot: the exact potential of an ellipsoid on springs.

Nothing here comes from graspnb's spatial model except the class under test, which is
only fed data. Each finger slides along a fixed axis (the contact normal at rest) on a
spring with preload; for a pose of the object its compression ``s`` comes from the
exact geometry of the moved ellipsoid:

* point tip: where the finger's axis meets the ellipsoid (a quadratic);
* sphere tip of radius r: where the axis meets the offset surface at distance r
  (the closest point of the ellipsoid to the tip's centre, by Newton in mpmath);
* flat tip: the ellipsoid's support function along the finger's normal.

``V(q) = sum_i F_n0,i s_i + k_i s_i^2 / 2`` (the convention of
``graspnb.model.potential``); measured along the axis instead of the common normal,
``s`` agrees with the overlap of the paper's fixed fingers to second order, so at an
equilibrium the Hessian of V (central differences in 40-digit mpmath) is K_tot.
"""

import mpmath as mp
import numpy as np
import pytest

from graspnb.model.spatial import SpatialGraspArray

DIGITS = 40
STEP = mp.mpf("1e-12")
TIPS = ("point", "sphere", "flat")


# --- geometry at rest (floats) ------------------------------------------------------


def random_ellipsoid(rng, sphere=False):
    """Semi-axes [mm], rotation (columns: axes) and centre [mm] of a random ellipsoid."""
    axes = np.full(3, rng.uniform(10, 40)) if sphere else rng.uniform(10.0, 40.0, 3)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return axes, Q, rng.uniform(-20.0, 20.0, 3)


def surface_point(ellipsoid, unit):
    """The point of the ellipsoid in the body direction ``unit`` (from its centre)."""
    axes, Q, centre = ellipsoid
    return centre + Q @ (axes * unit / np.linalg.norm(unit))


def inward_normal_and_curvature(ellipsoid, point):
    """Inward unit normal, principal radii [mm] and the first radius's direction."""
    axes, Q, centre = ellipsoid
    A = Q @ np.diag(axes**-2.0) @ Q.T
    gradient = A @ (point - centre)
    outward = gradient / np.linalg.norm(gradient)
    P = np.eye(3) - np.outer(outward, outward)
    shape = P @ A @ P / np.linalg.norm(gradient)  # curvature tensor, convex positive
    values, vectors = np.linalg.eigh(shape)
    keep = np.argsort(np.abs(vectors.T @ outward))[:2]  # drop the normal's eigenvector
    return -outward, 1.0 / values[keep], vectors[:, keep[0]]


def wrench_matrix(points, normals):
    return np.vstack([normals.T, np.cross(points, normals).T])


def positive_null_vector(W, rng, tries=200):
    """A null vector of W with all entries >= 5 % of the largest, or None."""
    _, sv, Vt = np.linalg.svd(W)
    rank = int(np.sum(sv > 1e-9 * sv[0]))
    basis = Vt[rank:]
    if len(basis) == 0:
        return None
    best = None
    for _ in range(tries):
        f = rng.normal(size=len(basis)) @ basis
        f = f if f.sum() > 0 else -f
        if f.min() > 0.05 * f.max() and (best is None or f.min() / f.max() > best.min() /
                                          best.max()):
            best = f
    return None if best is None else best / best.max()


def balanced_block(rng, ellipsoid, kind):
    """Points on the ellipsoid whose inward normals balance with positive preloads."""
    for _ in range(20_000):
        if kind == "pair":  # the two ends of one principal axis
            e = np.eye(3)[rng.integers(3)]
            units = np.array([e, -e])
        elif kind.startswith("plane"):  # points in one principal plane
            k = int(kind[5:])
            angles = rng.uniform(0, 2 * np.pi, k)
            zero = np.zeros(k)
            units = np.roll(np.c_[np.cos(angles), np.sin(angles), zero], rng.integers(3), axis=1)
        elif kind.startswith("great"):  # sphere only: points on a great circle
            k = int(kind[5:])
            angles = rng.uniform(0, 2 * np.pi, k)
            a, b = np.linalg.qr(rng.normal(size=(3, 2)))[0].T
            units = np.outer(np.cos(angles), a) + np.outer(np.sin(angles), b)
        else:  # 'any<k>': anywhere
            units = rng.normal(size=(int(kind[3:]), 3))
        points = np.array([surface_point(ellipsoid, u) for u in units])
        normals = np.array([inward_normal_and_curvature(ellipsoid, p)[0] for p in points])
        f = positive_null_vector(wrench_matrix(points, normals), rng)
        if f is not None:
            return points, f
    raise RuntimeError(f"no balanced {kind} block")  # pragma: no cover


#: Sub-grasps that balance on their own; a grasp is a union of them (3 to 8 fingers).
LAYOUTS = {
    "ellipsoid": [("pair", "pair"), ("plane4",), ("plane5",), ("pair", "plane4"),
                  ("pair", "pair", "pair"), ("any7",), ("any8",)],
    "sphere": [("great3",), ("any4",), ("any5",), ("any6",), ("great3", "any4"), ("any8",)],
}


def random_grasp(rng, layout, sphere):
    """Ellipsoid, points, inward normals, object radii and axes, tips, tip radii, k, F_n0."""
    ellipsoid = random_ellipsoid(rng, sphere)
    points, preload = [], []
    for kind in layout:
        p, f = balanced_block(rng, ellipsoid, kind)
        points.append(p)
        preload.append(rng.uniform(1.0, 10.0) * f)
    points, preload = np.concatenate(points), np.concatenate(preload)
    geometry = [inward_normal_and_curvature(ellipsoid, p) for p in points]
    n = len(points)
    tips = rng.choice(TIPS, n)
    tip_radius = np.where(tips == "sphere", rng.uniform(2.0, 10.0, n),
                          np.where(tips == "point", 0.0, np.inf))
    return {"ellipsoid": ellipsoid, "points": points,
            "normals": np.array([g[0] for g in geometry]),
            "object_radii": np.array([g[1] for g in geometry]),
            "object_axis": np.array([g[2] for g in geometry]),
            "tips": tips, "tip_radius": tip_radius,
            "stiffness": rng.uniform(5.0, 50.0, n), "preload": preload}


def spatial_model(g, stiffness=None):
    n = len(g["points"])
    return SpatialGraspArray(
        g["points"][None], g["normals"][None], np.repeat(g["tip_radius"][:, None], 2, 1)[None],
        g["object_radii"][None], g["stiffness"][None] if stiffness is None else stiffness,
        g["preload"][None], finger_axis=None, object_axis=g["object_axis"][None],
        equilibrium_tolerance=1e-9 * n)


# --- the exact potential (mpmath) ----------------------------------------------------


def _vec(v):
    return mp.matrix([mp.mpf(float(x)) for x in v])


def rotation(phi):
    """exp([phi]x), Rodrigues' formula."""
    angle = mp.sqrt(sum(c**2 for c in phi))
    K = mp.matrix([[0, -phi[2], phi[1]], [phi[2], 0, -phi[0]], [-phi[1], phi[0], 0]])
    if angle == 0:
        return mp.eye(3)
    return mp.eye(3) + mp.sin(angle) / angle * K + (1 - mp.cos(angle)) / angle**2 * K * K


def _dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def compressions(g, pose):
    """Each spring's compression s_i [mm] at the object pose (translation, rotation vector)."""
    axes, Q, centre = g["ellipsoid"]
    t, phi = pose[:3], pose[3:]
    R = rotation(phi)
    Qm = mp.matrix(Q.tolist())
    A = R * Qm * mp.diag([1 / mp.mpf(float(a)) ** 2 for a in axes]) * Qm.T * R.T
    A_inv = R * Qm * mp.diag([mp.mpf(float(a)) ** 2 for a in axes]) * Qm.T * R.T
    c = R * _vec(centre) + mp.matrix(t)
    out = []
    for p, n, tip, r in zip(g["points"], g["normals"], g["tips"], g["tip_radius"], strict=True):
        p, n = _vec(p), _vec(n)
        if tip == "flat":  # support function along -n, minus its value at rest
            out.append(-_dot(n, c) + mp.sqrt(_dot(n, A_inv * n)) + _dot(n, p))
        elif tip == "point":  # the outer root of (p - s n - c)^T A (p - s n - c) = 1
            d = p - c
            a2, a1, a0 = _dot(n, A * n), _dot(n, A * d), _dot(d, A * d) - 1
            out.append((a1 + mp.sqrt(a1**2 - a2 * a0)) / a2)
        else:
            out.append(_sphere_compression(A, c, p, n, mp.mpf(float(r))))
    return out


def _sphere_compression(A, c, p, n, r):
    """s with dist(p - (r + s) n, ellipsoid) = r, by Newton on (mu, s).

    The closest point of the ellipsoid to the tip's centre z is x = (I + mu A)^-1 z with
    x^T A x = 1, and its distance is mu |A x|.
    """
    x0 = p - c
    mu, s = r / mp.sqrt(_dot(A * x0, A * x0)), mp.mpf(0)
    for _ in range(50):
        M = mp.eye(3) + mu * A
        x = mp.lu_solve(M, p - (r + s) * n - c)
        Ax = A * x
        residual = mp.matrix([_dot(x, Ax) - 1, mu**2 * _dot(Ax, Ax) - r**2])
        dx_dmu, dx_ds = -mp.lu_solve(M, Ax), -mp.lu_solve(M, n)
        AAx = A * Ax
        jacobian = mp.matrix([[2 * _dot(Ax, dx_dmu), 2 * _dot(Ax, dx_ds)],
                              [2 * mu * _dot(Ax, Ax) + 2 * mu**2 * _dot(AAx, dx_dmu),
                               2 * mu**2 * _dot(AAx, dx_ds)]])
        step = mp.lu_solve(jacobian, residual)
        mu, s = mu - step[0], s - step[1]
        if abs(step[1]) < mp.mpf(10) ** (-DIGITS + 2) * r:
            return s
    raise RuntimeError("sphere tip: Newton did not converge")  # pragma: no cover


def potential(g, pose, stiffness):
    return sum(f * s + k * s**2 / 2 for f, k, s in zip(
        (mp.mpf(float(v)) for v in g["preload"]), (mp.mpf(float(v)) for v in stiffness),
        compressions(g, pose), strict=True))


def hessian(g):
    """Central-difference Hessian of V at pose 0, 40 digits, step 1e-12."""
    with mp.workdps(DIGITS):
        h = STEP

        def V(*steps):
            pose = [mp.mpf(0)] * 6
            for i, sign in steps:
                pose[i] += sign * h
            return potential(g, pose, g["stiffness"])

        V0 = V()
        H = np.zeros((6, 6))
        for i in range(6):
            H[i, i] = float((V((i, 1)) - 2 * V0 + V((i, -1))) / h**2)
            for j in range(i):
                H[i, j] = H[j, i] = float((V((i, 1), (j, 1)) - V((i, 1), (j, -1))
                                           - V((i, -1), (j, 1)) + V((i, -1), (j, -1))) / (4 * h**2))
        return H


def gradient_of_compressions(g):
    """d s_i / d q at pose 0, shape (n, 6), by central differences (40 digits)."""
    with mp.workdps(DIGITS):
        rows = np.zeros((len(g["points"]), 6))
        for j in range(6):
            plus, minus = [mp.mpf(0)] * 6, [mp.mpf(0)] * 6
            plus[j], minus[j] = STEP, -STEP
            rows[:, j] = [float((a - b) / (2 * STEP)) for a, b in zip(
                compressions(g, plus), compressions(g, minus), strict=True)]
        return rows


# --- the tests -----------------------------------------------------------------------


def _grasps(seed, count):
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        sphere = i % 3 == 2
        layouts = LAYOUTS["sphere" if sphere else "ellipsoid"]
        turn = i // 3 if sphere else i - i // 3  # each kind walks through its layouts
        out.append(random_grasp(rng, layouts[turn % len(layouts)], sphere))
    return out


def relative_difference(g):
    K = spatial_model(g).stiffness_matrices()[0]
    return np.abs(hessian(g) - K).max() / np.abs(K).max()


def test_K_tot_is_the_hessian_of_the_exact_potential():
    """Balanced random grasps (4 fingers on an ellipsoid, 3 on a sphere), all three tips."""
    for g in _grasps(0, 3)[::2] + _grasps(5, 3)[2:]:
        assert relative_difference(g) < 1e-10


@pytest.mark.slow
def test_K_tot_is_the_hessian_over_many_grasps():
    grasps = _grasps(100, 24)
    worst = max(relative_difference(g) for g in grasps)
    assert worst < 1e-10
    assert {t for g in grasps for t in g["tips"]} == set(TIPS)
    assert {len(g["points"]) for g in grasps} >= set(range(3, 9))


def test_rigid_contacts_constrain_the_first_order_compression():
    """A rigid finger allows no compression: its row is -ds_i/dq, the same as the potential's."""
    for g in _grasps(7, 3):
        rows = spatial_model(g).constraint_rows()[0]
        np.testing.assert_allclose(rows, -gradient_of_compressions(g), atol=1e-12)
        rigid = np.full(len(g["points"]), np.inf)
        rigid[1:] = g["stiffness"][1:]
        model = spatial_model(g, stiffness=rigid[None])
        assert model.rigid[0].tolist() == [True] + [False] * (len(rigid) - 1)
        # Leaving out the rigid contact's spring leaves the rest of K_tot unchanged.
        K = model.stiffness_matrices(rigid_as_zero=True)[0]
        full = spatial_model(g).stiffness_matrices()[0]
        np.testing.assert_allclose(K + g["stiffness"][0] * np.outer(rows[0], rows[0]), full,
                                   atol=1e-9 * np.abs(full).max())


def test_generated_grasps_are_balanced():
    for g in _grasps(3, 6):
        W = wrench_matrix(g["points"], g["normals"]) @ g["preload"]
        assert np.abs(W).max() < 1e-9 * g["preload"].sum() * 50
