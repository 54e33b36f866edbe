"""An independent check of the spatial K_tot: the exact potential of an ellipsoid on springs.

The potential (``graspnb.studies.ellipsoid_potential``: each finger's compression from the
exact geometry of the moved ellipsoid, its Hessian at 40 digits) uses nothing of graspnb's
spatial contact model; nor do the grasps below, made from their own geometry (their
points, normals and curvatures). The model under test is only fed the data.
"""

import numpy as np
import pytest

from graspnb.model.spatial import SpatialGraspArray
from graspnb.studies.ellipsoid_potential import TIPS, HeldEllipsoid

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
    tip_radius = np.where(tips == "round", rng.uniform(2.0, 10.0, n),
                          np.where(tips == "pointed", 0.0, np.inf))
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


# --- the exact potential: graspnb.studies.ellipsoid_potential --------------------------


def held(g):
    return HeldEllipsoid(*g["ellipsoid"], g["points"], g["normals"], tuple(g["tips"]),
                         g["tip_radius"], g["stiffness"], g["preload"])


def hessian(g):
    return held(g).hessian()


def gradient_of_compressions(g):
    return held(g).compression_gradient()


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
        rows = spatial_model(g).normal_rows()[0]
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
