"""Contact model, paper Eqs. 1-5, against the printed equations."""

import math

import numpy as np
import pytest
import sympy as sp

from graspnb.model import contact
from graspnb.model.contact import K_A, K_B, F_n0, dtheta_i, du_A, dw, dx_i, dy_i, k_n
from graspnb.studies import paper

PAPER_EQ2, PAPER_EQ3, PAPER_EQ5 = paper.PAPER_EQ2, paper.PAPER_EQ3, paper.PAPER_EQ5
PRINTED_TIPS = paper.PRINTED_TIP_STIFFNESS


def test_eq1_normal_force():
    assert sp.simplify(contact.normal_force() - (F_n0 + k_n * dw)) == 0


def test_eq2_exact_form_matches_printed():
    """Eq. 2, left: -F_n sin(-K_A du_A), F_n cos(-K_A du_A) - F_n0 ... before linearising."""
    F_n = F_n0 + k_n * dw
    printed = sp.Matrix([-F_n * sp.sin(-K_A * du_A), F_n * sp.cos(-K_A * du_A),
                         -F_n * sp.sin(-K_A * du_A) / K_A])
    assert sp.simplify(contact.contact_wrench_exact() - printed) == sp.zeros(3, 1)


def test_eq2_first_order():
    assert sp.simplify(contact.contact_wrench_variation() - PAPER_EQ2) == sp.zeros(3, 1)


def test_eq3_surface_kinematics():
    q = sp.Matrix([dx_i, dy_i, dtheta_i])
    assert sp.simplify(contact.surface_kinematics() * q - PAPER_EQ3) == sp.zeros(3, 1)


def test_eq5_local_stiffness():
    assert sp.simplify(contact.local_stiffness_symbolic() - PAPER_EQ5) == sp.zeros(3, 3)


def test_eq4_sign_convention():
    """Eq. 4: dF = -K_i dq, with dF from Eqs. 2 and 3 composed by hand."""
    q = sp.Matrix([dx_i, dy_i, dtheta_i])
    eq3 = PAPER_EQ3
    dF = PAPER_EQ2.subs({du_A: eq3[0], dw: eq3[2]})
    assert sp.simplify(dF + contact.local_stiffness_symbolic() * q) == sp.zeros(3, 1)


@pytest.mark.parametrize("tip", ["p", "f"])
def test_tip_limits_are_exact(tip):
    assert contact.tip_stiffness_symbolic(tip) == PRINTED_TIPS[tip]


@pytest.mark.parametrize("ka, kb", [(0.1, 0.2), (-0.05, 0.3), (0.4, -0.1), (0.0, 0.25),
                                    (0.3, 0.0)])
def test_numeric_equals_printed_eq5(ka, kb):
    expected = np.array(PAPER_EQ5.subs({K_A: ka, K_B: kb, k_n: 30, F_n0: 3}), dtype=float)
    np.testing.assert_allclose(contact.local_stiffness(ka, kb, 30.0, 3.0), expected,
                               rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize("tip", ["p", "f"])
def test_numeric_limits(tip):
    ka, kb = (math.inf, 0.0) if tip == "p" else (0.0, math.inf)
    expected = np.array(PRINTED_TIPS[tip].subs({k_n: 30, F_n0: 3}), dtype=float)
    np.testing.assert_array_equal(contact.local_stiffness(ka, kb, 30.0, 3.0), expected)


def test_large_curvature_approaches_pointed_limit():
    """The limit is the end of a continuous family, not a special case."""
    near = contact.local_stiffness(1e9, 0.0, 30.0, 3.0)
    np.testing.assert_allclose(near, contact.local_stiffness(math.inf, 0.0, 30.0, 3.0),
                               atol=1e-8)


def test_rigid_contact_has_infinite_normal_stiffness():
    K = contact.local_stiffness(math.inf, 0.0, math.inf, 3.0)
    assert K[1, 1] == math.inf and K[0, 2] == 3.0


@pytest.mark.parametrize("ka, kb, message", [
    (0.0, 0.0, "must be > 0"),
    (-0.3, 0.2, "must be > 0"),
    (math.inf, math.inf, "cannot both be inf"),
    (-math.inf, 1.0, "finger_curvature"),
    (float("nan"), 1.0, "finger_curvature"),
    ("flat", 1.0, "finger_curvature"),
])
def test_bad_curvatures(ka, kb, message):
    with pytest.raises(ValueError, match=message):
        contact.local_stiffness(ka, kb, 30.0, 3.0)


@pytest.mark.parametrize("k, f, name", [(-1.0, 3.0, "stiffness"), (30.0, -3.0, "preload"),
                                        (30.0, math.inf, "preload")])
def test_bad_stiffness_or_preload(k, f, name):
    with pytest.raises(ValueError, match=name):
        contact.local_stiffness(0.1, 0.1, k, f)


def test_symbolic_rejects_flat_on_flat():
    with pytest.raises(ValueError, match="must be > 0"):
        contact.local_stiffness_symbolic(0, 0)


def test_unknown_tip():
    with pytest.raises(ValueError, match="'p' .* or 'f'"):
        contact.tip_stiffness_symbolic("x")
