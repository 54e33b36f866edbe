"""The spatial contact model: derivation, numbers, assembly, and the planar restriction."""

import numpy as np
import pytest
import sympy as sp
from conftest import random_equilibrium_grasp

from graspnb import GraspArray
from graspnb.model import spatial
from graspnb.model.curvature import inside_model_radii
from graspnb.model.spatial import PLANAR, SpatialGraspArray, from_planar
from graspnb.studies import paper

J = sp.Matrix([[0, -1], [1, 0]])


def _tensor(radii, axis):
    e1 = np.asarray(axis, dtype=float)
    e2 = np.array([-e1[1], e1[0]])
    return np.outer(e1, e1) / radii[0] + np.outer(e2, e2) / radii[1]


def _random_pair(rng):
    while True:
        ra, rb = rng.uniform(-30, 30, 2), rng.uniform(-30, 30, 2)
        ea, eb = (np.array([np.cos(a), np.sin(a)]) for a in rng.uniform(0, np.pi, 2))
        if np.abs(np.r_[ra, rb]).min() > 1 and np.linalg.eigvalsh(
                _tensor(ra, ea) + _tensor(rb, eb)).min() > 0.01:
            return ra, ea, rb, eb


@pytest.mark.slow
def test_derived_stiffness_is_the_closed_form():
    """Implicit differentiation of the exact contact gives the block formulas of the module."""
    S = spatial.symbols()
    C_A, C_B, F = S["C_A"], S["C_B"], S["F_n0"]
    C_inv = (C_A + C_B).inv()
    blocks = {((0, 1), (0, 1)): -F * C_A * C_inv * C_B, ((0, 1), (3, 4)): F * C_A * C_inv * J,
              ((3, 4), (0, 1)): F * J * C_inv * C_B, ((3, 4), (3, 4)): -F * J * C_inv * J}
    expected = sp.zeros(6, 6)
    expected[2, 2] = S["k_n"]
    for (rows, cols), block in blocks.items():
        for a, i in enumerate(rows):
            for b, j in enumerate(cols):
                expected[i, j] = block[a, b]
    assert sp.simplify(spatial.local_stiffness_symbolic() - expected) == sp.zeros(6, 6)


@pytest.mark.slow
def test_numeric_local_stiffness_equals_the_derivation():
    rng = np.random.default_rng(3)
    K = spatial.local_stiffness_symbolic()
    S = spatial.symbols()
    for _ in range(10):
        ra, ea, rb, eb = _random_pair(rng)
        values = {S["k_n"]: 12.0, S["F_n0"]: 3.5}
        for name, T in (("C_A", _tensor(ra, ea)), ("C_B", _tensor(rb, eb))):
            values |= {S[name][0, 0]: T[0, 0], S[name][0, 1]: T[0, 1], S[name][1, 1]: T[1, 1]}
        exact = np.array(K.subs(values), dtype=float)
        numeric = spatial.local_stiffness_array(ra, ea, rb, eb, 12.0, 3.5)
        np.testing.assert_allclose(numeric, exact, atol=1e-12 * np.abs(exact).max())


@pytest.mark.parametrize(("finger", "obj"), [
    ((0.0, 0.0), (7.0, 20.0)), ((np.inf,) * 2, (7.0, 20.0)), ((0.0, 5.0), (7.0, 0.0)),
    ((np.inf, 4.0), (0.0, 9.0)), ((6.0, 8.0), (0.0, 0.0)), ((6.0, np.inf), (np.inf, 3.0))])
def test_sharp_and_flat_radii_are_the_limits(finger, obj):
    """0 and inf radii are exact: they match radii of 1e-7 and 1e7 mm."""
    ea, eb = np.array([0.6, 0.8]), np.array([1.0, 0.0])
    near = [np.where(np.asarray(r) == 0, 1e-7, np.where(np.isinf(r), 1e7, r))
            for r in (finger, obj)]
    exact = spatial.local_stiffness_array(finger, ea, obj, eb, 10.0, 2.0)
    approx = spatial.local_stiffness_array(near[0], ea, near[1], eb, 10.0, 2.0)
    assert np.all(np.isfinite(exact))
    np.testing.assert_allclose(exact, approx, rtol=1e-5, atol=1e-5)


def test_point_tip_and_flat_finger_blocks():
    """Point: dF_t = -F C_B dt + F J dphi; flat finger: dM_t only (the paper's p and f in 3-D)."""
    K = spatial.local_stiffness_array((0.0, 0.0), (1, 0), (5.0, 10.0), (1, 0), 7.0, 2.0)
    np.testing.assert_allclose(K[:2, :2], -2.0 * np.diag([1 / 5, 1 / 10]), atol=1e-15)
    np.testing.assert_allclose(K[:2, 3:5], 2.0 * np.array(J, dtype=float), atol=1e-15)
    np.testing.assert_allclose(K[3:5], 0.0, atol=1e-15)
    K = spatial.local_stiffness_array((np.inf, np.inf), (1, 0), (5.0, 10.0), (1, 0), 7.0, 2.0)
    np.testing.assert_allclose(K[:2], 0.0, atol=1e-15)
    np.testing.assert_allclose(K[3:5, :2], 2.0 * np.array(J, dtype=float), atol=1e-15)
    np.testing.assert_allclose(K[3:5, 3:5], -2.0 * np.array(J * sp.diag(5, 10) * J, dtype=float),
                               atol=1e-14)
    assert K[2, 2] == 7.0 and np.all(K[5] == 0) and np.all(K[:, 5] == 0)


def _random_spatial(rng, m=5, n=4, balanced=False):
    position = rng.uniform(-30, 30, (m, n, 3))
    direction = rng.normal(size=(m, n, 3))
    radii = [np.where(rng.random((m, n, 2)) < 0.2, 0.0, rng.uniform(3, 30, (m, n, 2))),
             rng.uniform(5, 40, (m, n, 2))]
    return SpatialGraspArray(position, direction, *radii, rng.uniform(5, 50, (m, n)),
                             rng.uniform(1, 5, (m, n)), finger_axis=rng.normal(size=(m, n, 3)),
                             object_axis=rng.normal(size=(m, n, 3)))


def _cross(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def test_asymmetry_is_the_net_preload_wrench():
    """K_tot - K_tot^T = [[0, [F]x], [[F]x, [M_O]x]]: symmetric exactly when preloads balance."""
    grasps = _random_spatial(np.random.default_rng(4))
    K = grasps.stiffness_matrices(require_equilibrium=False)
    for Ki, wrench in zip(K, grasps.net_wrench(), strict=True):
        F, M = _cross(wrench[:3]), _cross(wrench[3:])
        expected = np.block([[np.zeros((3, 3)), F], [F, M]])
        np.testing.assert_allclose(Ki - Ki.T, expected, atol=1e-12 * np.abs(Ki).max())
        assert np.abs(wrench).max() > 0.1


def test_balanced_grasps_are_symmetric():
    rng = np.random.default_rng(5)
    g = from_planar(GraspArray.from_grasps([random_equilibrium_grasp(rng, 5) for _ in range(6)]))
    K = g.stiffness_matrices()
    np.testing.assert_allclose(K, np.swapaxes(K, 1, 2), atol=1e-12 * np.abs(K).max())


def test_batch_equals_single_and_rigid_motion_covariance():
    grasps = _random_spatial(np.random.default_rng(6))
    K = grasps.stiffness_matrices(require_equilibrium=False)
    for i in range(len(grasps)):
        one = SpatialGraspArray(*(getattr(grasps, f)[i:i + 1] for f in (
            "position", "direction", "finger_radii", "object_radii", "stiffness", "preload")),
            finger_axis=grasps.finger_axis[i:i + 1], object_axis=grasps.object_axis[i:i + 1])
        # The same code path; the batched products may round differently.
        np.testing.assert_allclose(one.stiffness_matrices(require_equilibrium=False)[0], K[i],
                                   rtol=1e-13, atol=1e-13 * np.abs(K[i]).max())
    # Turn and shift the whole grasp: K_tot about the new O is Ad^T K Ad (other tangent frames).
    R, _ = np.linalg.qr(np.random.default_rng(7).normal(size=(3, 3)))
    R *= np.linalg.det(R)
    shift = np.array([3.0, -4.0, 5.0])
    moved = grasps.replace(position=grasps.position @ R.T + shift,
                           direction=grasps.direction @ R.T,
                           finger_axis=grasps.finger_axis @ R.T,
                           object_axis=grasps.object_axis @ R.T)
    # A motion (dt, dphi) about the old O is (R dt + shift x R dphi, R dphi) about the new.
    Ad = np.block([[R, _cross(shift) @ R], [np.zeros((3, 3)), R]])
    Kmoved = moved.stiffness_matrices(require_equilibrium=False)
    np.testing.assert_allclose(Ad.T @ Kmoved @ Ad, K, atol=1e-10 * np.abs(K).max())


def test_planar_grasps_are_the_restriction():
    """Random balanced planar grasps: the (x, y, phi_z) block is Eq. 6, any out-of-plane radii."""
    rng = np.random.default_rng(8)
    worst = 0.0
    for n in (3, 4, 6):
        for curved in (True, False):
            planar = GraspArray.from_grasps([random_equilibrium_grasp(rng, n, curved)
                                             for _ in range(15)])
            K3 = planar.stiffness_matrices()
            for out_f, out_o in ((0.0, np.inf), (0.0, 12.0), (np.inf, 8.0)):
                K6 = from_planar(planar, out_f, out_o).stiffness_matrices()
                block = K6[:, PLANAR][:, :, PLANAR]
                worst = max(worst, (np.abs(block - K3).max(axis=(1, 2))
                                    / np.abs(K3).max(axis=(1, 2))).max())
                # The planar motions do not couple to the out-of-plane ones.
                other = [0, 1, 2, 3, 4, 5]
                for i in PLANAR:
                    other.remove(i)
                assert np.abs(K6[:, PLANAR][:, :, other]).max() < 1e-12 * np.abs(K6).max()
    assert worst < 1e-13


@pytest.mark.parametrize("case", paper.CASES)
def test_table1_cases_are_the_restriction(case):
    for distance in (20.0, 37.5, 60.0):
        grasp = paper.fig1_grasp(case, distance=distance)
        K6 = from_planar(grasp).stiffness_matrices()[0]
        K3 = grasp.stiffness_matrix()
        np.testing.assert_allclose(K6[np.ix_(PLANAR, PLANAR)], K3, atol=1e-13 * np.abs(K3).max())


def test_bad_input_names_the_argument():
    ok = dict(position=np.zeros((1, 1, 3)), direction=[[[0, 0, 1.0]]],
              finger_radii=[[[0.0, 0.0]]], object_radii=[[[5.0, 5.0]]], stiffness=[[1.0]],
              preload=[[1.0]])
    SpatialGraspArray(**ok)
    for change, word in ((dict(direction=[[[0, 0, 0.0]]]), "direction"),
                         (dict(finger_radii=[[[np.nan, 0.0]]]), "finger_radii"),
                         (dict(object_radii=[[[5.0]]]), "object_radii"),
                         (dict(stiffness=[[-1.0]]), "stiffness"),
                         (dict(preload=[[np.inf]]), "preload"),
                         (dict(finger_radii=[[[np.inf, np.inf]]],
                               object_radii=[[[np.inf, 3.0]]]), "outside the model"),
                         (dict(finger_radii=[[[-4.0, -4.0]]]), "outside the model"),
                         (dict(finger_radii=[[[1.0, 2.0]]], finger_axis=[[[0, 0, 1.0]]]),
                          "finger_axis")):
        with pytest.raises(ValueError, match=word):
            SpatialGraspArray(**(ok | change))
    with pytest.raises(ValueError, match="equilibrium"):
        SpatialGraspArray(**ok).stiffness_matrices()
    with pytest.raises(ValueError, match="rigid"):
        SpatialGraspArray(**(ok | dict(stiffness=[[np.inf]]))).stiffness_matrices(False)


def test_on_a_convex_surface_a_flatter_tip_is_stiffer_in_every_direction():
    """K(flatter tip) - K(rounder tip) is symmetric and positive semi-definite (convex object).

    The difference leaves the preload's asymmetric part alone, so at the same points and
    preloads a grasp stable with pointed tips is stable with flat ones (the survey's
    pointed-only count is 0 for this reason).
    """
    rng = np.random.default_rng(21)
    worst = np.inf
    for _ in range(300):
        rb = rng.uniform(1.0, 50.0, 2)
        eb, ea = (v / np.linalg.norm(v) for v in rng.normal(size=(2, 2)))
        rounder, flatter = np.sort(rng.uniform(0.0, 60.0, 2))
        pairs = (([np.inf] * 2, [0.0] * 2), ([flatter] * 2, [rounder] * 2),
                 ([np.inf] * 2, rng.uniform(0.0, 60.0, 2)))
        for a, b in pairs:
            D = (spatial.local_stiffness_array(np.array(a), ea, rb, eb, 30.0, 3.0)
                 - spatial.local_stiffness_array(np.array(b), ea, rb, eb, 30.0, 3.0))
            np.testing.assert_allclose(D, D.T, atol=1e-12)
            worst = min(worst, np.linalg.eigvalsh(D).min() / np.abs(D).max())
    assert worst > -1e-12


def test_a_direction_along_the_normal_is_ignored_where_the_radii_are_equal():
    """Found: a sphere tip's direction along its normal made its kinematics NaN."""
    normal = np.array([[[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]]])
    args = dict(position=[[[0.0, -10.0, 0.0], [0.0, 10.0, 0.0]]], direction=normal,
                finger_radii=[[[5.0, 5.0]] * 2], object_radii=[[[20.0, 30.0]] * 2],
                stiffness=[[30.0, 30.0]], preload=[[3.0, 3.0]],
                object_axis=[[[1.0, 0.0, 0.0]] * 2])
    along = SpatialGraspArray(**args, finger_axis=normal)
    default = SpatialGraspArray(**args)
    np.testing.assert_array_equal(along.stiffness_matrices(), default.stiffness_matrices())
    with pytest.raises(ValueError, match="must not be parallel"):
        SpatialGraspArray(**(args | {"finger_radii": [[[5.0, 6.0]] * 2]}), finger_axis=normal)


RADII = [0.0, 1e-300, 1e-12, 1e-8, 1e-3, 1.0, 7.5, 25.0, 1e3, 1e8, 1e12, 1e300, np.inf]


@pytest.mark.parametrize("finger", RADII + [-r for r in RADII if 0 < r < np.inf])
def test_inside_the_model_in_one_direction_is_the_planar_rule(finger):
    """Found: a flat finger on a face concave by -1e-8 mm along one principal direction was
    inside the spatial model (its compliance eigenvalue, 1e-10 of the other, passed a
    relative tolerance) and outside the planar one. Each principal direction obeys the
    planar rule exactly, whatever the other direction holds."""
    objects = np.array(RADII + [-r for r in RADII if 0 < r < np.inf])
    n = objects.size
    finger_radii = np.stack([np.full(n, finger), np.full(n, 5.0)], axis=-1)
    object_radii = np.stack([objects, np.full(n, 25.0)], axis=-1)
    axis = np.tile([1.0, 0.0], (n, 1))
    inside = spatial.inside_model_array(finger_radii, axis, object_radii, axis)
    planar = inside_model_radii(np.full(n, finger), objects)
    assert inside.tolist() == planar.tolist()


def _fields(d: int) -> dict:
    """Valid fields of two grasps of three contacts in dimension d (planar or spatial)."""
    rng = np.random.default_rng(9)
    position = rng.uniform(-30, 30, (2, 3, d))
    direction = rng.normal(size=(2, 3, d))
    common = {"position": position, "direction": direction,
              "stiffness": np.full((2, 3), 30.0), "preload": np.full((2, 3), 3.0)}
    if d == 2:
        return common | {"finger_curvature": np.zeros((2, 3)),
                         "object_curvature": np.full((2, 3), np.inf)}
    return common | {"finger_radii": np.full((2, 3, 2), np.inf),
                     "object_radii": np.zeros((2, 3, 2))}


BAD_FIELDS = {
    "nan in a position": ("position", lambda v: np.where(np.arange(v.size).reshape(v.shape)
                                                         == 4, np.nan, v), "position"),
    "inf in a direction": ("direction", lambda v: np.where(np.arange(v.size).reshape(v.shape)
                                                           == 1, np.inf, v), "direction"),
    "a zero direction": ("direction", lambda v: np.where(np.arange(v.size).reshape(v.shape)
                                                         < v.shape[-1], 0.0, v), "non-zero"),
    "a negative stiffness": ("stiffness", lambda v: v - 40.0, "stiffness"),
    "a nan stiffness": ("stiffness", lambda v: v * np.nan, "stiffness"),
    "an infinite preload": ("preload", lambda v: v * np.inf, "preload"),
    "a negative preload": ("preload", lambda v: -v, "preload"),
    # Found: spatial grasps took a preload of 1e-300 N, which underflows in the balance.
    "a preload that underflows": ("preload", lambda v: v * 1e-300, "underflows"),
}


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("case", BAD_FIELDS)
def test_planar_and_spatial_grasps_get_the_same_checks(d, case):
    """One set of field checks (graspnb.model.grasp.checked_common) for both dimensions."""
    name, change, words = BAD_FIELDS[case]
    fields = _fields(d)
    fields[name] = change(fields[name])
    cls = GraspArray if d == 2 else SpatialGraspArray
    with pytest.raises(ValueError, match=words):
        cls(**fields)


@pytest.mark.parametrize("d", [2, 3])
def test_huge_directions_are_normalised_without_overflow(d):
    fields = _fields(d)
    grasps = (GraspArray if d == 2 else SpatialGraspArray)(
        **fields | {"direction": fields["direction"] * 1e300})
    np.testing.assert_allclose(np.linalg.norm(grasps.direction, axis=-1), 1.0, rtol=1e-15)
