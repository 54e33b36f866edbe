"""The Kao-Cutkosky box and the paper's grasps under sticking (graspnb.studies.box)."""



import numpy as np
import pytest
import sympy as sp

from graspnb.model import friction
from graspnb.model.contact import K_A, K_B, TIP_CURVATURES, F_n0, k_n
from graspnb.model.friction import k_r, k_t
from graspnb.model.grasp import grasp_stiffness_symbolic, transformation_symbolic
from graspnb.studies import box, paper

#: The sticking contact's local stiffness, typed in by hand (module docstring).
PRINTED_STICKING = sp.Matrix([[k_t, 0, 0], [0, k_n, 0],
                              [-F_n0, 0, F_n0 * k_r / (F_n0 + (K_A + K_B) * k_r)]])


# --- the box anchor ---------------------------------------------------------------------

R, w = box.R_tip, box.w_box


def test_box_threshold_is_kao_cutkosky_without_tangential_stiffness():
    """Rigid fingers, rolling contacts, no k_t: restoring only when R > w."""
    assert box.box_threshold_symbolic().subs(k_t, 0) == w


def test_box_threshold_with_tangential_stiffness():
    assert sp.simplify(box.box_threshold_symbolic() - (w - k_t * w**2 / F_n0)) == 0
    finite = box.box_threshold_symbolic(k_r)
    assert sp.simplify(sp.limit(finite, k_r, sp.oo) - (w - k_t * w**2 / F_n0)) == 0


def test_frictionless_box_turns_back_for_any_tip_but_slides_freely():
    K = box.box_stiffness_symbolic("none")
    assert K[1, 1] == 0 and sp.simplify(K[2, 2] - 2 * F_n0 * (R + w)) == 0


@pytest.mark.parametrize("kt", [0.0, 0.05, 0.1])
def test_box_verdicts_change_at_the_threshold(kt):
    r_star = 20.0 - kt * 400 / 3.0
    for radius, stable in ((r_star * 0.98, False), (r_star * 1.02 + 0.01, True)):
        g = box.box_grasp(radius)
        v = friction.assess_sticking(g.as_array(), kt)
        if kt == 0:  # sliding sideways is neutral: never stable; the rotation decides
            assert not v.stable[0]
            rotation = v.eigenvalues[0][np.argmax(np.abs(v.modes[0][2]))]
            assert bool(rotation > 0) is stable
        else:
            assert bool(v.stable[0]) is stable


def test_box_grasp_rejects_bad_input():
    with pytest.raises(ValueError, match="tip_radius"):
        box.box_grasp(-1.0)
    with pytest.raises(ValueError, match="half_width"):
        box.box_grasp(1.0, 0.0)


# --- Table 1 and Fig. 6 under sticking --------------------------------------------------

def _fig1_sticking(shapes, k, kt, preload):
    frames = [(a, dx, paper.r if dy is paper.r else dy) for a, dx, dy in paper.FIG1_FRAMES]
    T = [transformation_symbolic(*f) for f in frames]
    K = [friction.sticking_stiffness_symbolic(*TIP_CURVATURES[s], ki, kt, sp.oo, preload)
         for s, ki in zip(shapes, k, strict=True)]
    return grasp_stiffness_symbolic(T, K)


def test_table1_cases_all_coincide_when_contacts_stick():
    K = {shapes: _fig1_sticking(shapes, (paper.k1, paper.k2, paper.k3), k_t, F_n0)
         for shapes in paper.CASES}
    assert all(K[s] == K["ffp"] for s in paper.CASES)


def test_table1_sticking_with_rigid_normals_is_stable_for_all_r_above_a_tangential_stiffness():
    """K_theta_theta = k_t (1800 + r^2) - F_n0 (60 + r): positive for every r iff
    k_t > F_n0 (240 + sqrt(86400)) / 14400 (its discriminant in r is negative)."""
    K = _fig1_sticking("ffp", (0, 0, 0), k_t, F_n0)
    rows = [transformation_symbolic(*f)[1, :] for f in paper.FIG1_FRAMES]
    from graspnb.model.stability import reduced_stiffness_symbolic

    Kr = reduced_stiffness_symbolic(K, rows)
    assert sp.expand(Kr[0, 0] - (k_t * (1800 + paper.r**2) - F_n0 * (60 + paper.r))) == 0
    critical = F_n0 * (240 + sp.sqrt(86400)) / 14400
    discriminant = sp.discriminant(Kr[0, 0], paper.r)
    assert sp.simplify(discriminant.subs(k_t, critical)) == 0


@pytest.mark.parametrize("tip", ["p", "f"])
def test_fig6_pinch_sticks_stably_above_F_over_w(tip):
    """Both pinches become pins on springs: rotation stiffness 2 (k_t w^2 - F_n0 w)."""
    base = paper.fig6_grasp(tip)
    for kt, stable in ((0.14, False), (0.16, True)):
        v = friction.assess_sticking(base.as_array(), kt)
        assert bool(v.stable[0]) is stable


def test_critical_preload_scale_of_the_box():
    """Rotation 2 F R - 2 w (F - k_t w) vanishes at F* = k_t w^2 / (w - R)."""
    g = box.box_grasp(5.0)
    th = box.critical_preload_scale(g, 0.1)
    assert th.relation == "<"
    assert th.r_star * 3.0 == pytest.approx(0.1 * 400 / 15, rel=1e-9)

