"""Tables for the book: Markdown with a caption, numbers right-aligned.

:func:`table` returns a MyST ``{table}`` directive around a Markdown table.
A chapter displays it with ``IPython.display.Markdown``; the book renders
Markdown outputs as MyST (``nb_render_markdown_format: myst``), so the table
gets a numbered caption that the text can reference with ``{numref}``.
"""

from __future__ import annotations

import math
import numbers
import re

# A colon fence: a backtick fence ends its info string at the first backtick, so a caption
# with a role or inline code would break it.
_FENCE = "::::"


def number(value, digits: int = 4, exact: bool = False, decimals: int | None = None) -> str:
    """A number for a table: ``digits`` significant figures, a true minus sign.

    Parameters
    ----------
    value : float or int
    digits : int
        Significant figures (at least 1). Integers are printed in full.
    exact : bool
        Print with the fewest digits that round-trip (``repr``), for values
        shown to all the precision they have.
    decimals : int, optional
        Fixed decimals instead of significant figures (a column of r* [mm] to the
        paper's precision, say); integers too.
    """
    if not (isinstance(digits, int) and digits >= 1):
        raise ValueError(f"digits must be an int >= 1, got {digits!r}")
    if decimals is not None and not (isinstance(decimals, int) and decimals >= 0):
        raise ValueError(f"decimals must be an int >= 0, got {decimals!r}")
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"value must be a real number, got {value!r}")
    if isinstance(value, numbers.Integral):
        text = str(int(value)) + ("." + "0" * decimals if decimals else "")
    elif math.isnan(value):
        return "—"
    elif math.isinf(value):
        text = "∞" if value > 0 else "-∞"
    elif decimals is not None:
        text = f"{float(value):.{decimals}f}"
    elif exact:
        text = repr(float(value))
    else:
        text = f"{float(value):.{digits}g}"
        if "e" in text:  # 1.2e-05 -> 1.2 × 10⁻⁵ in math
            mantissa, exponent = text.split("e")
            return f"${mantissa} \\times 10^{{{int(exponent)}}}$"
    return text.replace("-", "−")


def _is_numeric(cell: str) -> bool:
    plain = cell.strip().replace("−", "-").replace("$", "").replace("\\times 10^", "e")
    plain = re.sub(r"[{}\s]", "", plain)
    if plain in ("∞", "-∞", "—"):
        return True
    try:
        float(plain)
    except ValueError:
        return False
    return True


def table(header, rows, caption: str, name: str | None = None, align=None) -> str:
    """A captioned Markdown table (MyST ``{table}`` directive).

    Parameters
    ----------
    header : sequence of str
        Column titles (Markdown and ``$...$`` math allowed).
    rows : sequence of sequences
        Cells; numbers are formatted with :func:`number` (4 significant
        figures), strings are kept as they are.
    caption : str
        The table's caption (Markdown).
    name : str, optional
        Label for ``{numref}``.
    align : sequence of {'left', 'right', 'center'}, optional
        Per column; by default a column whose cells are all numbers is
        right-aligned and the others are left-aligned.

    Returns
    -------
    str
        Markdown for ``IPython.display.Markdown``.
    """
    header = [str(h) for h in header]
    if not header:
        raise ValueError("header must name at least one column")
    if not isinstance(caption, str) or not caption.strip():
        raise ValueError("caption must be a non-empty string")
    cells = []
    for i, row in enumerate(rows):
        row = list(row)
        if len(row) != len(header):
            raise ValueError(f"row {i} has {len(row)} cells, the header {len(header)}")
        cells.append([number(c) if isinstance(c, numbers.Real) and not isinstance(c, bool)
                      else str(c) for c in row])
    if not cells:
        raise ValueError("rows must hold at least one row")
    if align is None:
        align = ["right" if all(_is_numeric(r[j]) for r in cells) else "left"
                 for j in range(len(header))]
    align = list(align)
    marks = {"left": ":---", "right": "---:", "center": ":---:"}
    if len(align) != len(header) or any(a not in marks for a in align):
        raise ValueError(f"align must give 'left', 'right' or 'center' for each of the "
                         f"{len(header)} columns, got {align!r}")
    for row in cells:
        if any("|" in c.replace("\\|", "") for c in row):
            raise ValueError("cells must not contain an unescaped '|'")
    lines = [f"{_FENCE}{{table}} {caption.strip()}"]
    if name is not None:
        if not re.fullmatch(r"[A-Za-z][\w-]*", name):
            raise ValueError(f"name must be a label such as 'tab-frames', got {name!r}")
        lines.append(f":name: {name}")
    lines += ["", "| " + " | ".join(header) + " |",
              "|" + "|".join(marks[a] for a in align) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in cells]
    lines.append(_FENCE)
    return "\n".join(lines)


def _symbol_names() -> dict:
    import sympy as sp

    from .model import contact, grasp
    from .studies import paper

    names = {contact.dw: r"\Delta w", contact.du_A: r"\Delta u_A", contact.du_B: r"\Delta u_B",
             contact.dx_i: r"\Delta x_i", contact.dy_i: r"\Delta y_i",
             contact.dtheta_i: r"\Delta\theta_i", grasp.d_x: "d_{x_i}", grasp.d_y: "d_{y_i}",
             grasp.phi: r"\Phi_i"}
    names.update({k: f"k_{{n,{i}}}" for i, k in enumerate((paper.k1, paper.k2, paper.k3), 1)})
    names[sp.Symbol("F_n")] = "F_n"
    return names


def latex(expr, **options) -> str:
    """LaTeX of a sympy expression with the paper's symbol names (``\\Delta w``, ``k_{n,1}``)."""
    import sympy as sp

    return sp.latex(expr, symbol_names=_symbol_names(), **options)


def equation(body: str, label: str | None = None) -> str:
    """A MyST display equation, numbered when ``label`` is given.

    Labels ``paper-eq-N`` take the paper's number N (the book's
    ``_ext/paper_equations.py``); reference them with ``{eq}`` from any page.
    """
    if not isinstance(body, str) or not body.strip() or "$$" in body:
        raise ValueError("body must be non-empty LaTeX without '$$'")
    if label is not None and not re.fullmatch(r"[A-Za-z][\w-]*", label):
        raise ValueError(f"label must look like 'paper-eq-5', got {label!r}")
    return f"$$\n{body.strip()}\n$$" + (f" ({label})" if label else "")


def threshold_in_epsilon(relation: str, value, geometric, epsilon) -> str:
    """``'$> 60 + 4\\epsilon$'``: a threshold as the paper's Table 2 prints it.

    Parameters
    ----------
    relation : {'>', '<'}
    value, geometric, epsilon : sympy expressions
        The threshold, its geometric part (the rigid one) and the unit of the shift; the
        shift must be a whole number of ``epsilon``.
    """
    import sympy as sp

    if relation not in (">", "<"):
        raise ValueError(f"relation must be '>' or '<', got {relation!r}")
    times = sp.simplify((sp.sympify(value) - geometric) / epsilon)
    if not times.is_integer:
        raise ValueError(f"the shift of {value} from {geometric} is not a whole number of "
                         f"epsilon ({times})")
    n = int(times)
    shift = "" if n == 0 else f" {'+' if n > 0 else '-'} {'' if abs(n) == 1 else abs(n)}\\epsilon"
    return f"${relation} {sp.latex(geometric)}{shift}$"


def threshold_in_table1_form(relation: str, value, preload, stiffnesses) -> str:
    """``'$> 60 + \\dfrac{F_{n0}}{3}\\,\\dfrac{k_{n,1} + k_{n,2} + 4 k_{n,3}}{\\Sigma_k}$'``.

    The geometric part, then the shift over :math:`\\Sigma_k = k_1 k_2 + k_1 k_3 + k_2 k_3`,
    as the paper's Table 1 prints its finite column. The fractions are ``\\dfrac``, so that a
    table cell shows them at full size (on a phone, ``\\frac`` in a cell is too small to read).

    Parameters
    ----------
    relation : {'>', '<'}
    value : sympy expression
        The threshold, in ``preload`` and the three ``stiffnesses``.
    preload : sympy Symbol
    stiffnesses : three sympy Symbols
    """
    import sympy as sp

    if relation not in (">", "<"):
        raise ValueError(f"relation must be '>' or '<', got {relation!r}")
    k1, k2, k3 = stiffnesses
    sigma = k1 * k2 + k1 * k3 + k2 * k3
    geometric = sp.simplify(sp.sympify(value).subs(preload, 0))
    linear = sp.expand(sp.cancel((value - geometric) * 3 * sigma / preload))
    if sp.Poly(linear, k1, k2, k3).total_degree() > 1:
        raise ValueError(f"the shift of {value} is not of Table 1's form")
    text = f"{relation} {sp.latex(geometric)}"
    if linear == 0:
        return f"${text}$"
    coefficients = sp.Poly(linear, k1, k2, k3).coeffs()
    negative = all(c < 0 for c in coefficients)
    if not (negative or all(c > 0 for c in coefficients)):
        raise ValueError(f"the shift of {value} has coefficients of both signs")
    shift = latex(-linear if negative else linear, order="lex")
    sign = "-" if negative else "+"
    return f"${text} {sign} \\dfrac{{F_{{n0}}}}{{3}}\\,\\dfrac{{{shift}}}{{\\Sigma_k}}$"


def beyond_first_order_rows(cases: dict, motions: dict) -> list:
    """The rows of a chapter's table of higher-order cases shown in motion.

    Parameters
    ----------
    cases : dict of str to graspnb.studies.beyond_first_order.Case
    motions : dict of str to sequence of ZeroMotion
        Each case's simulated motions, one per kick.

    Returns
    -------
    list of [str, str, str, str]
        Case (with its kicks), verdict, what decides it, what the simulation measured (a
        motion other than the verdict's is named, with the verdict's, and nothing more).
    """
    from .studies.beyond_first_order import agreement

    rows = []
    for name, case in cases.items():
        kinds = sorted({z.kind for z in motions[name]})
        quantity, value, unit = case.decided_by
        fit = agreement(case, motions[name]) if kinds == [case.predicted] else math.nan
        if kinds != [case.predicted]:
            measured = f"{', '.join(kinds)}, where the verdict predicts {case.predicted}"
        elif case.predicted == "leaves":
            measured = f"leaves, at {number(fit, 2)}× the kick's speed or more"
        elif case.predicted == "drifts":
            measured = f"drifts at the kick's speed, to {fit:.0e}"
        elif case.quartic > 0:
            measured = f"returns; $A$ and $T/2$ within {100 * fit:.1f} % of $c_4$'s"
        elif case.status == "immobilised at second order":
            measured = f"returns, swinging {number(fit * case.bound, 2)} mm at most"
        else:
            measured = f"returns, at one $T/2$ whatever the kick (to {fit:.0e})"
        kicks = ", ".join(f"{v:g}" for v in case.speeds)
        rows.append([f"{name} (kicks {kicks} mm/ms)", case.status,
                     f"{quantity} = {number(value, 4)} {unit}", measured])
    return rows
