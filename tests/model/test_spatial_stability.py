"""The verdict on spatial grasps: against a direct eigen-decomposition, frames, units, limits."""

import numpy as np
import pytest

from graspnb.model.spatial import SpatialGraspArray, from_planar
from graspnb.model.stability import Stability, assess_many
from graspnb.studies import ellipsoids, paper


def _grasps(seed, m=200, tips=(0.0, 3.0, 8.0, 30.0, np.inf), stiffness=30.0):
    """Random balanced six-finger grasps of ellipsoids (three antipodal pairs), mixed tips."""
    rng = np.random.default_rng(seed)
    axes = rng.uniform(10.0, 40.0, (m, 3))
    Q = np.linalg.qr(rng.normal(size=(m, 3, 3)))[0]
    keep, points, weights = ellipsoids.antipodal_pairs(rng, axes, Q)
    centre = rng.uniform(-20, 20, (keep.size, 3))
    tip = rng.choice(tips, (keep.size, 6))
    return ellipsoids.ellipsoid_grasp(axes[keep], Q[keep], centre, points + centre[:, None],
                                      tip, stiffness, 4.0 * weights)


def _centroid_coordinates(grasps):
    """S with q_O = S q_c, q_c = (t, J^(1/2) phi) about the centroid, J the contacts' moment."""
    c = grasps.position.mean(axis=1)
    S = np.zeros((len(grasps), 6, 6))
    for i, arms in enumerate(grasps.position - c[:, None]):
        J = sum(a @ a * np.eye(3) - np.outer(a, a) for a in arms) / len(arms)
        j, U = np.linalg.eigh(J)
        root_inv = U @ np.diag(j**-0.5) @ U.T
        x, y, z = c[i]
        S[i, :3, :3] = np.eye(3)
        S[i, :3, 3:] = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]]) @ root_inv
        S[i, 3:, 3:] = root_inv
    return S


def _direct_margin(grasps):
    """Smallest eigenvalue of K on the free motions, by plain linear algebra."""
    K = grasps.stiffness_matrices(rigid_as_zero=True)
    S = _centroid_coordinates(grasps)
    Kc = np.swapaxes(S, 1, 2) @ K @ S
    rows = grasps.normal_rows() @ S
    out = []
    for i in range(len(grasps)):
        C = rows[i][grasps.rigid[i]]
        N = np.eye(6) if C.size == 0 else np.linalg.svd(C)[2][np.linalg.matrix_rank(C):].T
        out.append(np.linalg.eigvalsh(N.T @ Kc[i] @ N)[0] if N.shape[1] else np.inf)
    return np.array(out)


def test_the_margin_is_the_smallest_eigenvalue_on_the_free_motions():
    grasps = _grasps(1)
    v = assess_many(grasps)
    direct = _direct_margin(grasps)
    scale = np.max(np.abs(grasps.stiffness_matrices()), axis=(1, 2))
    assert np.all(v.dof == 6)
    np.testing.assert_allclose(v.margin, direct, rtol=0, atol=1e-11 * scale.max())
    decided = np.abs(direct) > 1e-6
    assert np.all(v.stable[decided] == (direct[decided] > 0))
    assert {"stable", "unstable"} <= set(v.status)


def test_modes_are_eigenvectors_about_O_of_one_mm_rms_contact_motion():
    grasps = _grasps(2, m=30)
    v = assess_many(grasps)
    K = grasps.stiffness_matrices()
    for i in range(len(grasps)):
        x = v.modes[i][:, 0]
        # K x = lambda M x, with M the metric of RMS contact motion (a rigid motion about O).
        arms = grasps.position[i]
        moved = x[:3] + np.cross(x[3:], arms)
        np.testing.assert_allclose(np.sqrt(np.mean(np.sum(moved**2, axis=-1))), 1.0, rtol=1e-9)
        energy = x @ K[i] @ x
        np.testing.assert_allclose(energy, v.margin[i], rtol=1e-8, atol=1e-10 * abs(K[i]).max())


def test_one_code_path_for_one_grasp_and_many():
    grasps = _grasps(3, m=40)
    many = assess_many(grasps)
    for i in range(0, len(grasps), 7):
        one = assess_many(SpatialGraspArray(
            grasps.position[i:i + 1], grasps.direction[i:i + 1], grasps.finger_radii[i:i + 1],
            grasps.object_radii[i:i + 1], grasps.stiffness[i:i + 1], grasps.preload[i:i + 1],
            grasps.finger_axis[i:i + 1], grasps.object_axis[i:i + 1]))
        assert one.status[0] == many.status[i]
        np.testing.assert_allclose(one.margin[0], many.margin[i], rtol=1e-12)
        np.testing.assert_allclose(one.modes[0], many.modes[i], atol=1e-12)


def _moved(grasps, R, shift, unit=1.0):
    return SpatialGraspArray(
        (grasps.position @ R.T + shift) * unit, grasps.direction @ R.T,
        grasps.finger_radii * unit, grasps.object_radii * unit, grasps.stiffness,
        grasps.preload, grasps.finger_axis @ R.T, grasps.object_axis @ R.T)


def test_the_verdict_and_margin_are_the_same_in_every_frame_and_unit():
    grasps = _grasps(4, m=60)
    v = assess_many(grasps)
    R = np.linalg.qr(np.random.default_rng(5).normal(size=(3, 3)))[0]
    turned = assess_many(_moved(grasps, R, np.array([500.0, -300.0, 80.0])))
    assert np.array_equal(turned.status, v.status)
    np.testing.assert_allclose(turned.margin, v.margin, rtol=1e-8, atol=1e-9)
    # Micrometres: the same springs [N/mm] are 1000 times softer per um.
    micro = assess_many(_moved(grasps, np.eye(3), 0.0, unit=1000.0).replace(
        stiffness=grasps.stiffness / 1000.0))
    assert np.array_equal(micro.status, v.status)
    np.testing.assert_allclose(micro.margin * 1000.0, v.margin, rtol=1e-8, atol=1e-9)


def test_rigid_contacts_are_constraints():
    grasps = _grasps(6, m=40)
    rigid = grasps.replace(stiffness=np.inf)
    v = assess_many(rigid)
    # Each antipodal pair's rows are (n, m) and (-n, m), m = p x n; the balance makes the
    # three couples m dependent: rank 5, one turn left free to first order.
    assert np.all(v.dof == 1)
    np.testing.assert_allclose(v.margin, _direct_margin(rigid), atol=1e-9)
    some = grasps.replace(stiffness=np.where(np.arange(6) < 2, np.inf, 30.0))
    w = assess_many(some)
    assert np.all(w.dof == 4)
    np.testing.assert_allclose(w.margin, _direct_margin(some), atol=1e-9)


def test_four_rigid_antipodal_pairs_immobilise():
    """Four pairs: their couples span space, so no motion is left (first-order form closure)."""
    rng = np.random.default_rng(12)
    axes, R = np.array([[30.0, 20.0, 12.0]]), np.eye(3)[None]
    for _ in range(200):
        p = ellipsoids.surface_point(axes, R, np.zeros((1, 3)), rng.normal(size=(1, 4, 3)))
        n, _, _ = ellipsoids.surface_geometry(axes, R, np.zeros((1, 3)), p)
        w = np.linalg.svd(np.cross(p[0], n[0]).T)[2][-1]
        if np.all(w > 0.05) or np.all(w < -0.05):
            break
    points = np.repeat(p, 2, axis=1) * np.tile([1.0, -1.0], 4)[None, :, None]
    preload = np.repeat(np.abs(w), 2)[None]
    g = ellipsoids.ellipsoid_grasp(axes, R, np.zeros((1, 3)), points, np.zeros((1, 8)),
                                   np.inf, preload)
    v = assess_many(g)
    assert v.status[0] == "immobilised" and v.dof[0] == 0 and v.margin[0] == np.inf
    assert "immobilised" in Stability.from_verdicts(v, 0, 8, g.motion_text).reason
    # With springs instead, the same grasp has a finite margin, and one pair rigid leaves 4 DOF.
    soft = assess_many(g.replace(stiffness=np.where(np.arange(8) < 2, np.inf, 30.0)))
    assert soft.dof[0] == 4 and np.isfinite(soft.margin[0])


@pytest.mark.parametrize("huge", [1e20, 1e100, 1e300])
def test_a_huge_stiffness_is_the_rigid_limit(huge):
    grasps = _grasps(7, m=60)
    k = np.where(np.arange(6) == 0, np.inf, 30.0)
    rigid = assess_many(grasps.replace(stiffness=k))
    stiff = assess_many(grasps.replace(stiffness=np.where(np.isinf(k), huge, k)))
    assert np.array_equal(stiff.status, rigid.status)
    finite = np.isfinite(rigid.margin)
    np.testing.assert_allclose(stiff.margin[finite], rigid.margin[finite], rtol=1e-6, atol=1e-9)


def _axis_grasps(axes, tip, preload, R=None):
    m = len(axes)
    R = np.broadcast_to(np.eye(3), (m, 3, 3)) if R is None else R
    points, _ = ellipsoids.axis_grasp(axes, R)
    return ellipsoids.ellipsoid_grasp(axes, R, np.zeros((m, 3)), points, tip, 30.0, preload)


def test_an_unloaded_pair_is_one_sided():
    """Six fingers at the axis ends; one pair unloaded still balances. Along the long axis
    one of its two fingers is always pressed, so that pair still holds the object there:
    with flat fingers the grasp is stable (it was 'undetermined'); test_unloaded checks
    each verdict against the exact energy."""
    axes = np.array([[30.0, 20.0, 12.0]] * 3)
    tips = np.array([[0.0] * 6, [np.inf] * 6, [5.0] * 6])
    preload = np.array([0.0, 0.0, 3.0, 3.0, 3.0, 3.0])
    v = assess_many(_axis_grasps(axes, tips, preload))
    assert np.all(v.unloaded[:, :2]) and not v.unloaded[:, 2:].any()
    assert v.status.tolist() == ["unstable", "stable", "unstable"]
    assert np.all(v.margin[v.status == "unstable"] < 0)


def test_a_sphere_leaves_its_rotations_free():
    """Every normal of a sphere passes through its centre: its turns meet no spring."""
    m = 6
    R = np.linalg.qr(np.random.default_rng(9).normal(size=(m, 3, 3)))[0]
    v = assess_many(_axis_grasps(np.full((m, 3), 20.0), np.zeros((m, 6)), 3.0, R))
    assert np.all(assess_many(_axis_grasps(np.full((m, 3), 20.0), np.zeros((m, 6)), 3.0, R),
                              higher_order=False).status == "marginal")
    assert np.all(v.status == "neutral (symmetry)")  # an exact symmetry, to every order
    mode = v.modes[:, :, 0]
    assert np.all(np.linalg.norm(mode[:, :3], axis=1) < 1e-9)  # a pure turn


def test_planar_grasps_keep_their_in_plane_eigenvalues():
    """Embedded in space, a Table 1 grasp's in-plane spectrum is the planar one."""
    for case in paper.CASES:
        planar = paper.fig1_grasp(case, distance=50.0)
        spatial = from_planar(planar)
        v = assess_many(spatial)
        p = assess_many(planar.as_array())
        # The out-of-plane motions are free (no normal leaves the plane): z at least, a
        # slide that keeps every prism (neutral) where nothing else is unstable.
        assert v.status[0] in ("neutral (symmetry)", "unstable")
        in_plane = np.sort(v.eigenvalues[0][np.abs(v.modes[0][2]) + np.abs(
            v.modes[0][3]) + np.abs(v.modes[0][4]) < 1e-9])
        np.testing.assert_allclose(in_plane, np.sort(p.eigenvalues[0]), rtol=1e-9, atol=1e-9)


def test_out_of_equilibrium_and_wrong_types_are_refused():
    grasps = _grasps(10, m=5)
    with pytest.raises(ValueError, match="not in equilibrium"):
        assess_many(grasps.replace(preload=grasps.preload * np.r_[1, 1, 1, 1, 1, 2.0]))
    with pytest.raises(ValueError, match="SpatialGraspArray"):
        assess_many("grasp")


def test_the_reason_names_the_spatial_motion():
    grasps = _grasps(11, m=40)
    v = assess_many(grasps)
    i = int(np.flatnonzero(v.status == "unstable")[0])
    text = Stability.from_verdicts(v, i, 0, grasps.motion_text).reason
    assert "(dx, dy, dz, phi_x, phi_y, phi_z)" in text and "not positive definite" in text


def test_a_flat_finger_on_a_nearly_flat_face_tends_to_its_limit():
    """Found: past radii of about 1e12 mm the 4 x 4 solve lost every digit (marginal, then
    'unstable' with margins of -1e81); the closed form and the split keep the limit."""
    points, _ = ellipsoids.axis_grasp(np.array([[40.0, 30.0, 20.0]]))
    base = ellipsoids.ellipsoid_grasp([[40.0, 30.0, 20.0]], [np.eye(3)], [[0.0] * 3], points,
                                      np.inf, 30.0, 3.0)
    reference = assess_many(base)
    assert reference.status[0] == "stable"
    for radius in 10.0 ** np.arange(4, 301, 8):
        for j in (0, 1):
            radii = base.object_radii.copy()
            radii[0, 4, j] = radius
            v = assess_many(base.replace(object_radii=radii))
            assert v.status[0] == "stable", radius
            # A face that flat holds its roll rigidly: the margin is the other motions'.
            assert v.margin[0] <= reference.margin[0] * 1.5
    with pytest.raises(ValueError, match="past float64"):
        radii = base.object_radii.copy()
        radii[0, 4, 1] = 1e305
        base.replace(object_radii=radii)
