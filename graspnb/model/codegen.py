"""Write the numeric forms of the derived equations: ``python -m graspnb.model.codegen``.

The numbers that every verdict rests on come from the sympy derivations of
:mod:`graspnb.model.contact` (Eq. 5) and :mod:`graspnb.model.grasp` (Eq. 7). Deriving them
costs about half a second of sympy at every start, which a command line or a
survey should not pay, so this module prints them once as plain numpy code into
``graspnb/model/_numeric_forms.py``. That file is the one place where the model
becomes numeric; ``tests/test_codegen.py`` regenerates it and fails if the
committed file differs from the derivation.
"""

from __future__ import annotations

from pathlib import Path

import sympy as sp
from sympy.printing.numpy import NumPyPrinter

TARGET = Path(__file__).with_name("_numeric_forms.py")

HEADER = '''# ruff: noqa: E501
"""Numeric forms of the derived Eqs. 5 and 7, written by ``python -m graspnb.model.codegen``.

Do not edit: regenerate. ``tests/test_codegen.py`` checks that this file is what
the sympy derivations in graspnb.model.contact and graspnb.model.grasp print today. Each
function returns the entries of its matrix row by row; constants broadcast.
"""

from numpy import cos, sin  # noqa: F401  (used by the generated code)
'''


def _function(name: str, doc: str, args, matrix) -> str:
    printer = NumPyPrinter({"fully_qualified_modules": False})
    names = [str(a) for a in args]
    entries = ", ".join(printer.doprint(e) for e in matrix)
    return (f"\n\ndef {name}({', '.join(names)}):\n"
            f'    """{doc}"""\n'
            f"    return ({entries})\n")


def generate() -> str:
    """The text of ``_numeric_forms.py`` from today's derivations."""
    from .contact import K_A, K_B, F_n0, _a, _b, _scale, k_n, local_stiffness_symbolic
    from .grasp import d_x, d_y, phi, transformation_symbolic

    parts = [HEADER]
    parts.append(_function(
        "local_stiffness_finite",
        "Eq. 5 with K_A = s a, K_B = s b (s > 0): the form that cannot overflow.",
        (_scale, _a, _b, k_n, F_n0), local_stiffness_symbolic(_scale * _a, _scale * _b)))
    parts.append(_function(
        "local_stiffness_pointed", "Eq. 5 in the limit K_A -> oo (a sharp finger tip).",
        (K_B, k_n, F_n0), local_stiffness_symbolic(finger_curvature=sp.oo)))
    parts.append(_function(
        "local_stiffness_flat", "Eq. 5 in the limit K_B -> oo (a vertex of the object).",
        (K_A, k_n, F_n0), local_stiffness_symbolic(object_curvature=sp.oo)))
    parts.append(_function("transformation", "T_i of Eq. 7.", (phi, d_x, d_y),
                           transformation_symbolic()))
    return "".join(parts)


def main() -> int:
    from .._writing import write_atomic

    write_atomic(TARGET, generate().encode("utf-8"), "codegen")
    print(f"wrote {TARGET}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
