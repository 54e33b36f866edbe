"""Tables 1 and 2 of the paper, derived (not copied) from the model.

The printed tables are data in :mod:`graspnb.studies.paper`; these functions derive
the same entries from Eqs. 5–7 so that tests, chapters and the command line
can compare the two.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import sympy as sp

from .. import _validate
from .paper import CASES, check_shapes, check_stiffnesses, fig1_threshold_symbolic


def _exact(value: float):
    """A float as an exact sympy number (``inf`` becomes ``oo``, a rigid contact)."""
    return sp.oo if math.isinf(value) else sp.Rational(repr(float(value)))


@dataclass(frozen=True)
class DerivedThreshold:
    """Stable for ``r <relation> r_star``; ``exact`` is the sympy value."""

    relation: str
    exact: sp.Expr

    @property
    def r_star(self) -> float:
        return float(self.exact)


def derive_threshold(shapes, k=(30.0, 30.0, 30.0), preload=3.0) -> DerivedThreshold:
    """Exact r* [mm] of one Fig. 1 case for given stiffnesses [N/mm] and preload [N].

    ``inf`` in ``k`` makes that contact rigid. All three rigid is Table 1's
    ``k -> oo`` column, where the rotation about O is the one DOF left.
    """
    check_shapes(shapes)
    k = check_stiffnesses(k)
    f = _validate.real(preload, "preload", minimum=0.0, strict=True)
    relation, value = fig1_threshold_symbolic(shapes, tuple(map(_exact, k)), _exact(f))
    return DerivedThreshold(relation, value)


def geometric_plus_shift(value, preload=None):
    """Write r* as the paper does: its rigid (geometric) value plus the preload-driven shift."""
    from .paper import F_n0

    preload = F_n0 if preload is None else preload
    geometric = sp.simplify(value.subs(preload, 0))
    shift = sp.factor(sp.simplify(value - geometric))
    if shift == 0 or geometric == 0:
        return geometric + shift
    return sp.Add(geometric, shift, evaluate=False)


def derive_table1(k=(30.0, 30.0, 30.0), preload=3.0) -> list[dict]:
    """Table 1 as derived: for each case the rigid entry and the entry for ``k``.

    Returns
    -------
    list of dict
        ``{"case", "shapes", "rigid": {"relation", "r"}, "finite": {"relation",
        "r", "expression"}}``; ``expression`` is the general derived r* in
        ``k_n1, k_n2, k_n3, F_n0`` as a sympy string.
    """
    k = check_stiffnesses(k)
    rows = []
    for case, shapes in enumerate(CASES, start=1):
        rigid = derive_threshold(shapes, (math.inf,) * 3, preload)
        given = derive_threshold(shapes, k, preload)
        _, general = fig1_threshold_symbolic(shapes)
        rows.append({
            "case": case,
            "shapes": shapes,
            "rigid": {"relation": rigid.relation, "r": rigid.r_star},
            "finite": {"relation": given.relation, "r": given.r_star,
                       "expression": sp.sstr(geometric_plus_shift(general))},
        })
    return rows
