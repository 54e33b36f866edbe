# ruff: noqa: E501
"""Numeric forms of the derived Eqs. 5 and 7, written by ``python -m graspnb.model.codegen``.

Do not edit: regenerate. ``tests/test_codegen.py`` checks that this file is what
the sympy derivations in graspnb.model.contact and graspnb.model.grasp print today. Each
function returns the entries of its matrix row by row; constants broadcast.
"""

from numpy import cos, sin  # noqa: F401  (used by the generated code)


def local_stiffness_finite(s, a, b, k_n, F_n0):
    """Eq. 5 with K_A = s a, K_B = s b (s > 0): the form that cannot overflow."""
    return (-F_n0*a*b*s/(a + b), 0, F_n0*a/(a + b), 0, k_n, 0, -F_n0*b/(a + b), 0, F_n0/(s*(a + b)))


def local_stiffness_pointed(K_B, k_n, F_n0):
    """Eq. 5 in the limit K_A -> oo (a sharp finger tip)."""
    return (-F_n0*K_B, 0, F_n0, 0, k_n, 0, 0, 0, 0)


def local_stiffness_flat(K_A, k_n, F_n0):
    """Eq. 5 in the limit K_B -> oo (a vertex of the object)."""
    return (-F_n0*K_A, 0, 0, 0, k_n, 0, -F_n0, 0, 0)


def transformation(Phi_i, d_x_i, d_y_i):
    """T_i of Eq. 7."""
    return (cos(Phi_i), -sin(Phi_i), d_y_i, sin(Phi_i), cos(Phi_i), -d_x_i, 0, 0, 1)
