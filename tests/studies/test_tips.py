"""Finite tip radii (graspnb.studies.tips): the derivation, its limits, closed forms and batch maps.

The rotational stiffness of one contact is derived from Eqs. 5 and 7 and checked against the
form typed in by hand, against the Hessian of the contact potential (a second route that uses
neither equation), and in its limits against Table 1. Closed-form thresholds are checked
against the numeric search, which uses no formula; the batch maps against the single-grasp path.
"""

import math

import numpy as np
import pytest
import sympy as sp

from graspnb import Contact, Grasp, assess_stability
from graspnb.model.contact import F_n0
from graspnb.model.potential import contact_overlap
from graspnb.studies import paper, tips

INF = math.inf
RHO_A, RHO_B, D, K_A3, K_B3 = tips.symbols()  # K_A3, K_B3: the curvatures of contact 3


def test_rotational_stiffness_is_the_form_typed_by_hand():
    """k_theta(d) = F (rho_A + d)(rho_B - d) / (rho_A + rho_B), from Eqs. 5 and 7."""
    printed = F_n0 * (RHO_A + D) * (RHO_B - D) / (RHO_A + RHO_B)
    assert sp.simplify(tips.rotational_stiffness_symbolic() - printed) == 0


@pytest.mark.parametrize("finger, obj, d", [(5, 20, 7), (5, 20, -12), (-40, 10, 25),
                                            (15, -60, 30), (3, 3, 1)])
def test_rotational_stiffness_is_the_hessian_of_the_contact_potential(finger, obj, d):
    """A second route: d^2 V / d theta^2 for a rotation about the point at d on the normal.

    The contact sits at O with its normal along +y, so the point is (0, d); V is built from the
    two circles' overlap alone (graspnb.model.potential), not from Eq. 5 or Eq. 7.
    """
    k_n, preload = 25, sp.Rational(7, 2)
    contact = Contact((0.0, 0.0), (0.0, 1.0), 1.0 / finger, 1.0 / obj, float(k_n),
                      float(preload))
    theta = sp.Symbol("theta", real=True)
    # Turning by theta about (0, d) moves the object's reference point O to
    # (d sin theta, d - d cos theta).
    pose = (d * sp.sin(theta), d - d * sp.cos(theta), theta)
    w = contact_overlap(contact, pose, backend=sp)
    V = preload * w + k_n * w**2 / 2
    hessian = float(sp.diff(V, theta, 2).subs(theta, 0))
    derived = float(tips.rotational_stiffness_symbolic(finger, obj, d, preload))
    assert derived == pytest.approx(hessian, rel=1e-12)


def test_pointed_and_flat_limits_are_the_terms_of_table_1():
    """Pointed: +F_n0 d; flat: -F_n0 d (the terms of K_thetatheta behind Table 1's rigid column)."""
    assert sp.simplify(tips.rotational_stiffness_limit("p") - F_n0 * D) == 0
    assert sp.simplify(tips.rotational_stiffness_limit("f") + F_n0 * D) == 0


@pytest.mark.parametrize("row", paper.PAPER_TABLE_1, ids=lambda row: row.shapes)
def test_limit_terms_give_table_1_rigid_column(row):
    """Summed at d = 30, 30, r about O they give every rigid entry of Table 1, as printed."""
    r = paper.r
    total = sum(tips.rotational_stiffness_limit(tip).subs(D, d)
                for tip, d in zip(row.shapes, (30, 30, r), strict=True))
    (r_star,) = sp.solve(total, r)
    slope = sp.diff(total, r) / F_n0
    assert r_star == row.rigid.value
    assert (">" if slope > 0 else "<") == row.rigid.relation


def test_rotational_stiffness_limit_rejects_other_tips():
    with pytest.raises(ValueError, match="tip"):
        tips.rotational_stiffness_limit("x")


FAMILIES = [(t, fam, rigid) for t in ("ff", "pp", "pf", "fp") for fam in ("face", "vertex")
            for rigid in (True, False)]


@pytest.mark.slow
@pytest.mark.parametrize("tips_12, family, rigid", FAMILIES)
def test_closed_form_threshold_matches_the_numeric_search(tips_12, family, rigid):
    """r*(rho) in closed form against the eigenvalue search, which evaluates no formula.

    The search resolves r* to about 1e-11 mm (its last interval), so 1e-9 mm is safe.
    """
    relation, expression = tips.fig1_threshold_radius_symbolic(tips_12, family, rigid)
    rho = np.array([0.0, 0.5, 4.0, 17.0, 60.0, 150.0])
    symbol = RHO_A if family == "face" else RHO_B
    values = {paper.k1: 30, paper.k2: 30, paper.k3: 30, F_n0: 3}
    closed = np.array([float(expression.subs(values).subs(symbol, v)) for v in rho])
    finger, obj = (rho, INF) if family == "face" else (INF, rho)
    k = (INF,) * 3 if rigid else (30.0,) * 3
    found = tips.fig1_boundaries(tips_12, finger, obj, k=k, r_range=(-400.0, 400.0))
    assert np.all(np.isfinite(found.r_star[:, 0])) and found.r_star.shape[1] == 1
    np.testing.assert_allclose(found.r_star[:, 0], closed, rtol=0, atol=1e-9)
    assert np.all(found.stable_above[:, 0] == (relation == ">"))


@pytest.mark.parametrize("tips_12", ["ff", "pp", "pf", "fp"])
@pytest.mark.parametrize("rigid", [True, False], ids=["rigid", "finite"])
def test_determinant_denominator_is_a_positive_multiple_of_the_curvature_sum(tips_12, rigid):
    """So that the numerator a r^2 + b r + c has the sign of det K wherever K_A + K_B > 0."""
    _, denominator, _ = tips.fig1_determinant_symbolic(tips_12, rigid)
    ratio = sp.simplify(denominator / (K_A3 + K_B3))
    assert ratio.is_number and ratio > 0


@pytest.mark.slow
def test_the_radius_shifts_the_threshold_one_to_one():
    """A tip of radius rho on a face acts as a pointed tip rho further out (and a vertex under
    a flat finger, rounded to rho, as a sharp one rho further in)."""
    for t in ("ff", "pp", "pf", "fp"):
        for rigid in (True, False):
            _, face = tips.fig1_threshold_radius_symbolic(t, "face", rigid)
            _, vertex = tips.fig1_threshold_radius_symbolic(t, "vertex", rigid)
            assert sp.diff(face, RHO_A) == -1 and sp.diff(vertex, RHO_B) == 1


@pytest.mark.slow
@pytest.mark.parametrize("rigid", [True, False], ids=["rigid", "finite"])
def test_roots_with_two_finite_radii_match_the_numeric_search(rigid):
    """Both radii finite, convex and concave: the quadratic's roots are the boundaries."""
    finger = np.array([5.0, 300.0, -100.0, -40.0, -1000.0, 250.0, 20.0, 700.0])
    obj = np.array([10.0, 10.0, 80.0, 10.0, 20.0, -400.0, -30.0, 900.0])
    roots, opens_up, translational = tips.fig1_roots("ff", finger, obj, rigid=rigid)
    k = (INF,) * 3 if rigid else (30.0,) * 3
    found = tips.fig1_boundaries("ff", finger, obj, k=k, r_range=(-2000.0, 2000.0),
                                 samples=4001)
    assert translational.all()
    inside = np.abs(np.nan_to_num(roots, nan=0.0)) < 2000
    expected = np.where(inside, roots, np.nan)
    width = max(2, found.r_star.shape[1])
    padded = np.pad(found.r_star, ((0, 0), (0, width - found.r_star.shape[1])),
                    constant_values=np.nan)
    np.testing.assert_allclose(padded, expected, rtol=1e-10, atol=1e-9, equal_nan=True)
    # Stable outside the roots when the parabola opens up, between them otherwise.
    two = np.isfinite(found.r_star).sum(axis=1) == 2
    assert np.all(found.stable_above[two, 1] == opens_up[two])


def test_roots_reject_sharp_or_invalid_radii():
    with pytest.raises(ValueError, match="finite and non-zero"):
        tips.fig1_roots("ff", 0.0, 10.0)
    with pytest.raises(ValueError, match="roll"):
        tips.fig1_roots("ff", -5.0, 10.0)


def fig1_variant(tips_12, finger_radius, object_radius, r, k, preload=3.0):
    """The same grasp as tips.fig1_tip_array, built contact by contact (the single path)."""
    base = paper.fig1_grasp(tips_12 + "p", k, preload, r)
    c3 = base.contacts[2]
    ka = INF if finger_radius == 0 else 1.0 / finger_radius
    kb = INF if object_radius == 0 else 1.0 / object_radius
    return Grasp([*base.contacts[:2], Contact(c3.position, c3.direction, ka, kb, c3.stiffness,
                                              c3.preload)])


@pytest.mark.parametrize("k", [(30.0, 30.0, 30.0), (INF, INF, INF), (30.0, INF, 30.0)],
                         ids=["finite", "rigid", "mixed"])
def test_batch_map_equals_the_single_grasp_path(k):
    """stability_map (one GraspArray batch) gives what assess_stability gives grasp by grasp."""
    finger = np.array([0.0, 3.0, 40.0, INF, INF, -120.0, 25.0])
    obj = np.array([INF, INF, INF, 0.0, 15.0, 30.0, -200.0])
    r = np.array([-70.0, -20.0, 0.5, 35.0, 61.0, 90.0])
    grid = tips.stability_map("ff", finger[:, None], obj[:, None], r[None, :], k=k)
    assert grid.valid.all()
    for i in range(finger.size):
        for j in range(r.size):
            single = assess_stability(fig1_variant("ff", finger[i], obj[i], r[j], k))
            assert grid.status[i, j] == single.status
            assert grid.margin[i, j] == pytest.approx(single.margin, rel=1e-9, abs=1e-12)


def test_map_marks_geometry_outside_the_model():
    grid = tips.stability_map("ff", np.array([INF, -5.0, 0.0]), np.array([INF, 10.0, 0.0]),
                              40.0)
    assert not grid.valid.any() and (grid.sign == 0).all() and (grid.status == "").all()


def test_shape_axis_runs_from_sharp_through_flat_to_concave():
    radii = np.array([0.0, 30.0, INF, -30.0])
    np.testing.assert_allclose(tips.shape_axis(radii), [0.0, 0.5, 1.0, 1.5], atol=1e-15)
    t = np.linspace(0.0, 1.99, 50)
    np.testing.assert_allclose(tips.shape_axis(tips.radius_from_axis(t)), t, atol=1e-12)
    finger, obj = tips.path_radii(np.array([0.0, 0.5, 1.0, 1.5, 2.0]))
    np.testing.assert_allclose(finger, [0.0, 30.0, INF, INF, INF])
    np.testing.assert_allclose(obj, [INF, INF, INF, 30.0, 0.0], atol=1e-12)


@pytest.mark.parametrize("call, word", [
    (lambda: tips.curvature_from_radius([1.0, np.nan]), "radius"),
    (lambda: tips.curvature_from_radius(-np.inf), "radius"),
    (lambda: tips.shape_axis(1.0, length=0.0), "length"),
    (lambda: tips.radius_from_axis(2.0), "t"),
    (lambda: tips.fig1_tip_array("fx", 1.0, INF, 0.0), "tips"),
    (lambda: tips.fig1_threshold_radius_symbolic("ff", "edge"), "family"),
    (lambda: tips.fig1_boundaries("ff", INF, INF), "inside the model"),
])
def test_bad_input_is_a_clear_value_error(call, word):
    with pytest.raises(ValueError, match=word):
        call()
