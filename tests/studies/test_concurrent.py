"""The limit-case theorem: three contacts whose lines meet, derived and then checked."""

import numpy as np
import pytest
import sympy as sp

from graspnb import assess_many
from graspnb.studies import concurrent, survey


@pytest.fixture(scope="module")
def derived():
    return {tips: concurrent.limit_case_stiffness_symbolic(tips) for tips in ("ppp", "fff")}


def test_rotation_about_the_meeting_point_decouples(derived):
    for tips, d in derived.items():
        assert d.stiffness[0, 2] == 0 and d.stiffness[1, 2] == 0, tips
        F = sp.symbols("F_1:4", real=True)
        s = sp.symbols("s_1:4", real=True)
        sign = 1 if tips == "ppp" else -1
        assert sp.expand(d.rotation - sign * sum(f * x for f, x in zip(F, s, strict=True))) == 0
        assert d.point_gradient == sp.zeros(2, 1)  # the same sum about every point
        # The translation block is the springs alone: sum k_i n_i n_i^T.
        assert not d.stiffness[:2, :2].free_symbols & set(F)


def test_mixed_tips_couple_rotation_and_translation():
    d = concurrent.limit_case_stiffness_symbolic("ppf")
    assert d.stiffness[0, 2] != 0 or d.stiffness[1, 2] != 0


@pytest.mark.parametrize("tips", ["pointed", "flat"])
@pytest.mark.parametrize("stiffness", ["finite", "rigid"])
def test_the_sign_of_K_P_is_the_verdict_whatever_the_springs(tips, stiffness):
    s = survey.sample_grasps(tips, 3, 1500, seed=12, stiffness=stiffness)
    K_P = concurrent.preload_rotational_stiffness(s.grasps, s.pointed)
    verdict = assess_many(s.grasps)
    np.testing.assert_array_equal(verdict.stable, K_P > 0)
    assert np.all(K_P > 0) if tips == "pointed" else np.all(K_P < 0)


def test_K_P_is_the_stiffness_about_the_meeting_point():
    s = survey.sample_grasps("mixed", 3, 200, seed=3, stiffness="rigid")
    meet = concurrent.meeting_points(s.grasps)
    K_P = concurrent.preload_rotational_stiffness(s.grasps, s.pointed)
    for i in range(0, 200, 17):
        g = s.grasps.grasp(i).moved(0.0, -meet[i])  # P at the origin
        K = g.stiffness_matrix(rigid_as_zero=True)
        assert K[2, 2] == pytest.approx(K_P[i], rel=1e-9, abs=1e-9)


def test_meeting_points_refuses_other_grasps():
    s = survey.sample_grasps("pointed", 4, 5, seed=0)
    with pytest.raises(ValueError, match="three-contact"):
        concurrent.meeting_points(s.grasps)
