"""The flatter-tip theorem (graspnb.studies.flatter_tip): derivations, numbers, the counterexample.

The symbolic differences are checked against the numeric Eq. 5 and spatial stiffness (a second
path: the lambdified forms and the closed-form kinematics), for convex and concave objects and
the sharp and flat limits; the grasp-level consequence is checked on batches of grasps, planar
(finite, rigid, sticking) and spatial; the turned counterexample against its own criterion.
"""

import math

import numpy as np
import pytest
import sympy as sp

from graspnb import assess_many
from graspnb.model import spatial
from graspnb.model.contact import K_B, F_n0, local_stiffness_array
from graspnb.model.friction import assess_sticking, k_r, sticking_stiffness_parts
from graspnb.model.spatial import local_stiffness_symbolic
from graspnb.studies import flatter_tip, survey


def test_planar_difference_is_rank_one_and_its_coefficient_non_negative():
    found = flatter_tip.planar_difference_symbolic()
    rounder, flatter = found.rounder, found.flatter
    assert sp.simplify(found.difference - found.coefficient * found.vector * found.vector.T) \
        == sp.zeros(3, 3)
    # c >= 0 for K_A' < K_A with both contacts inside the model (K_A + K_B > 0), any K_B sign.
    a, t = sp.symbols("a t", positive=True)  # K_A' + K_B = a > 0, K_A - K_A' = t > 0
    c = found.coefficient.subs({rounder: a + t - K_B, flatter: a - K_B})
    assert sp.factor(c) == sp.factor(F_n0 * t / ((a + t) * a))


@pytest.mark.parametrize("rounder, flatter, obj", [
    (0.2, 0.05, 0.03), (0.2, 0.0, 0.03), (math.inf, 0.1, 0.02), (math.inf, 0.0, 0.05),
    (0.3, 0.1, -0.05), (0.1, -0.01, 0.04), (0.5, 0.2, math.inf)])
def test_planar_difference_is_the_numeric_eq5_difference(rounder, flatter, obj):
    F, k = 3.0, 30.0
    D = local_stiffness_array(flatter, obj, k, F) - local_stiffness_array(rounder, obj, k, F)
    assert np.linalg.eigvalsh(0.5 * (D + D.T)).min() >= -1e-12 * max(np.abs(D).max(), 1)
    np.testing.assert_allclose(D, D.T, atol=1e-12)
    if math.isinf(obj):  # a vertex: the limit F (K_A - K_A') e_x e_x^T
        expected = np.zeros((3, 3))
        expected[0, 0] = F * (rounder - flatter)
    else:
        found = flatter_tip.planar_difference_symbolic()
        w = np.array([obj, 0.0, -1.0])
        c = (F / (flatter + obj) if math.isinf(rounder) else
             F * (rounder - flatter) / ((rounder + obj) * (flatter + obj)))
        expected = c * np.outer(w, w)
        if not math.isinf(rounder):
            value = float(found.coefficient.subs({found.rounder: rounder, found.flatter: flatter,
                                                  K_B: obj, F_n0: F}))
            assert value == pytest.approx(c, rel=1e-12)
    np.testing.assert_allclose(D, expected, rtol=1e-12, atol=1e-12)


def test_sticking_difference_is_rank_one_in_the_rolling_entry():
    found = flatter_tip.sticking_difference_symbolic()
    assert found.vector.T.tolist() == [[0, 0, 1]]
    values = {found.rounder: sp.Rational(1, 5), found.flatter: sp.Rational(1, 40),
              K_B: sp.Rational(1, 30), F_n0: 3, k_r: 200}
    c = float(found.coefficient.subs(values))
    assert c > 0
    parts = [sticking_stiffness_parts(ka, 1 / 30, 30.0, 20.0, 200.0, 3.0)
             for ka in (1 / 5, 1 / 40)]
    D = sum(parts[1]) - sum(parts[0])
    np.testing.assert_allclose(D, c * np.diag([0.0, 0.0, 1.0]), atol=1e-12)


@pytest.mark.parametrize("stiffness", survey.STIFFNESSES)
def test_grasps_stable_with_a_rounder_tip_are_stable_with_a_flatter_one(stiffness):
    """The grasp-level consequence, with concave and convex objects, finite and rigid."""
    base = survey.sample_grasps("pointed", 3, 400, seed=5, stiffness=stiffness).grasps
    rng = np.random.default_rng(3)
    obj = rng.choice([1 / 10, 1 / 40, 1 / 200, -1 / 300], base.object_curvature.shape)
    tips = (math.inf, 1 / 2, 1 / 20, 1 / 100, 1 / 250)  # 1/250 - 1/300 > 0: inside
    stable = [assess_many(base.replace(object_curvature=obj, finger_curvature=np.full_like(
        obj, t))).stable for t in tips]
    for rounder, flatter in zip(stable, stable[1:], strict=False):
        assert not np.any(rounder & ~flatter)
    assert stable[-1].sum() > stable[0].sum()  # the inclusion is strict here, not vacuous


def test_sticking_grasps_keep_the_order():
    base = survey.sample_grasps("pointed", 3, 300, seed=6).grasps
    obj = np.full(base.object_curvature.shape, 1 / 25)
    stable = [assess_sticking(base.replace(object_curvature=obj, finger_curvature=np.full_like(
        obj, t)), tangential=10.0, rotational=500.0).stable for t in (math.inf, 1 / 5, 0.0)]
    for rounder, flatter in zip(stable, stable[1:], strict=False):
        assert not np.any(rounder & ~flatter)


@pytest.mark.slow
def test_spatial_difference_is_w_t_m_w():
    found = flatter_tip.spatial_difference_symbolic()
    C_A = sp.Matrix([[sp.Rational(1, 5), sp.Rational(1, 50)], [sp.Rational(1, 50),
                                                              sp.Rational(1, 9)]])
    C_A2 = sp.Matrix([[sp.Rational(1, 30), 0], [0, sp.Rational(1, 12)]])
    C_B = sp.Matrix([[sp.Rational(1, 20), sp.Rational(-1, 100)], [sp.Rational(-1, 100),
                                                                 sp.Rational(1, 35)]])
    symbols_B = spatial.symbols()["C_B"]
    values = dict(zip(list(found.rounder) + list(found.flatter) + list(symbols_B),
                      list(C_A) + list(C_A2) + list(C_B), strict=True))
    D = (local_stiffness_symbolic(C_A2, C_B) - local_stiffness_symbolic(C_A, C_B))
    formula = (found.W.T * found.middle * found.W).subs(values)
    assert (D - formula).applyfunc(sp.simplify) == sp.zeros(6, 6)


def test_turned_tips_fail_exactly_where_the_tensors_are_not_ordered():
    found = flatter_tip.turned_tips(400, seed=0)
    assert np.all(found.flatter_radii >= found.rounder_radii)
    np.testing.assert_array_equal(found.ordered, found.difference_psd)  # the iff, numerically
    assert int(np.sum(~found.ordered)) == 135  # golden: seed 0
    assert found.least_eigenvalue[~found.ordered].max() < -1e-6  # clearly negative, not rounding


def test_turned_pair_is_stable_with_the_rounder_tips_only():
    pair = flatter_tip.turned_pair(400)
    assert pair is not None
    assert pair.rounder_verdict.status[0] == "stable"
    assert pair.flatter_verdict.status[0] == "unstable"
    assert np.all(pair.flatter.finger_radii >= pair.rounder.finger_radii)
    np.testing.assert_array_equal(pair.flatter.position, pair.rounder.position)
    np.testing.assert_array_equal(pair.flatter.preload, pair.rounder.preload)
    # Not turned, the same larger radii never lose: the ordered case of the theorem.
    same = pair.flatter.replace(finger_axis=pair.rounder.finger_axis)
    assert assess_many(same).stable[0]


def test_turned_pair_rejects_radii_that_are_not_larger():
    with pytest.raises(ValueError, match="flatter_radii"):
        flatter_tip.turned_pair(10, rounder_radii=(5.0, 20.0), flatter_radii=(6.0, 10.0))
    with pytest.raises(ValueError, match="samples"):
        flatter_tip.turned_pair(0)
