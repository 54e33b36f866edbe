"""The numeric forms are the derivations, printed: regenerate and compare."""

import numpy as np

from graspnb.model import _numeric_forms, codegen
from graspnb.model.contact import K_A, K_B, F_n0, k_n, local_stiffness_symbolic


def test_numeric_forms_are_up_to_date():
    """If this fails, run `python -m graspnb.model.codegen` and commit the file it writes."""
    assert codegen.TARGET.read_text() == codegen.generate()


def test_finite_form_equals_eq5_at_a_random_point():
    rng = np.random.default_rng(5)
    ka, kb, k, f = rng.uniform(0.01, 0.5, 4)
    exact = np.array(local_stiffness_symbolic().subs({K_A: ka, K_B: kb, k_n: k, F_n0: f}),
                     dtype=float).ravel()
    s = max(ka, kb)
    np.testing.assert_allclose(_numeric_forms.local_stiffness_finite(s, ka / s, kb / s, k, f),
                               exact, rtol=1e-13, atol=0)
