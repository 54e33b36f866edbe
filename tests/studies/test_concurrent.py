"""The limit-case theorem: three contacts whose lines meet, derived and then checked."""

import math

import numpy as np
import pytest
import sympy as sp

from graspnb import assess_many
from graspnb.studies import concurrent, paired, survey


@pytest.fixture(scope="module")
def derived():
    return {tips: concurrent.limit_case_stiffness_symbolic(tips) for tips in ("ppp", "fff")}


@pytest.mark.slow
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


@pytest.mark.parametrize("family, tip", [("smooth", 0.0), ("ellipse", 5.0), ("superellipse",
                                                                            math.inf)])
def test_meeting_point_terms_are_the_turn_entry_and_the_rigid_verdict(family, tip):
    """K_P is the turn-about-P entry of K_tot (no spring in it), and with rigid fingers the
    verdict; for finite springs a stable grasp has K_P > 0."""
    _, grasps = paired.sample_geometry(family, 3, 300, seed=2).grasps(tip)
    found = concurrent.meeting_point_terms(grasps)
    K = grasps.stiffness_matrices()
    entry = np.einsum("mi,mij,mj->m", found.rotation, 0.5 * (K + np.swapaxes(K, 1, 2)),
                      found.rotation)
    np.testing.assert_allclose(entry, found.K_P, rtol=1e-8, atol=1e-8)
    stiffer = grasps.replace(stiffness=grasps.stiffness * 1e3)
    np.testing.assert_allclose(concurrent.meeting_point_terms(stiffer).K_P, found.K_P)
    rigid = assess_many(grasps.replace(stiffness=np.full(grasps.stiffness.shape, np.inf)))
    np.testing.assert_array_equal(rigid.stable, found.K_P > 0)
    assert not np.any(assess_many(grasps).stable & (found.K_P <= 0))
    np.testing.assert_array_equal(found.between, found.terms > 0)


def test_meeting_point_terms_in_the_limits():
    """A sharp tip's term is F d (1 - d K_B), a flat finger on a vertex's -F d."""
    s = survey.sample_grasps("mixed", 3, 200, seed=4, stiffness="rigid")
    found = concurrent.meeting_point_terms(s.grasps)
    sigma = np.where(s.pointed, 1.0, -1.0)
    np.testing.assert_allclose(found.terms, sigma * s.grasps.preload * found.distance,
                               rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(found.K_P, concurrent.preload_rotational_stiffness(
        s.grasps, s.pointed), rtol=1e-12, atol=1e-9)
