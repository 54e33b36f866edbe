"""Tables and equations for the chapters (graspnb.formatting)."""

import math

import pytest

from graspnb import formatting
from graspnb.model import contact
from graspnb.studies import paper


def test_table_right_aligns_numeric_columns_and_carries_a_caption():
    text = formatting.table(["case", "$r^*$ [mm]"], [["ffp", 60.0666666667], ["ppf", -1e-6]],
                            caption="Thresholds.", name="tab-x")
    lines = text.splitlines()
    assert lines[0] == "::::{table} Thresholds." and lines[1] == ":name: tab-x"
    assert lines[-1] == "::::"
    assert lines[4] == "|:---|---:|"  # text left, numbers right
    assert lines[5] == "| ffp | 60.07 |"  # four significant figures by default
    assert lines[6] == "| ppf | $-1 \\times 10^{-6}$ |"


@pytest.mark.parametrize(("value", "kwargs", "text"), [
    (60.0166666667, {}, "60.02"), (60.0166666667, {"digits": 6}, "60.0167"), (-3.5, {}, "−3.5"),
    (7, {}, "7"), (math.inf, {}, "∞"), (0.1, {"exact": True}, "0.1"),
    (-0.06666666667, {"decimals": 4}, "−0.0667"), (60, {"decimals": 1}, "60.0")])
def test_number(value, kwargs, text):
    assert formatting.number(value, **kwargs) == text


@pytest.mark.parametrize(("args", "match"), [
    ((["a"], [], "c"), "rows"), ((["a"], [[1, 2]], "c"), "row 0"),
    ((["a"], [[1]], " "), "caption"), ((["a"], [["x|y"]], "c"), r"\|")])
def test_table_rejects_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        formatting.table(*args)


def test_table_rejects_a_bad_alignment_and_name():
    with pytest.raises(ValueError, match="align"):
        formatting.table(["a"], [[1]], "c", align=["up"])
    with pytest.raises(ValueError, match="name"):
        formatting.table(["a"], [[1]], "c", name="has space")


def test_latex_uses_the_papers_symbols():
    assert formatting.latex(paper.PAPER_EQ8[0, 1]) == \
        r"\frac{\sqrt{3} \left(k_{n,1} - k_{n,2}\right)}{4}"
    assert formatting.latex(contact.normal_force()) == r"\Delta w k_{n} + F_{n0}"


def test_equation_is_labelled_display_math():
    assert formatting.equation("a = b", "paper-eq-1") == "$$\na = b\n$$ (paper-eq-1)"
    assert formatting.equation("a = b") == "$$\na = b\n$$"
    with pytest.raises(ValueError, match="label"):
        formatting.equation("a", "bad label")
    with pytest.raises(ValueError, match="body"):
        formatting.equation("$$a$$")


def test_table_caption_may_hold_roles_and_code():
    """Found: a caption with {eq}`...` or `code` broke a backtick fence (shown as raw text)."""
    text = formatting.table(["a"], [[1]], "Verdicts of `assess_many`, Eq. {eq}`paper-eq-8`.")
    first = text.splitlines()[0]
    assert first.startswith("::::{table} ") and "`assess_many`" in first


def test_beyond_first_order_rows_name_a_motion_the_verdict_did_not_predict():
    import dataclasses

    from graspnb.formatting import beyond_first_order_rows
    from graspnb.studies.beyond_first_order import planar_cases

    case = planar_cases()["Fig. 6 pointed pinch"]
    motions = [case.simulate(v) for v in case.speeds]
    (row,) = beyond_first_order_rows({"pinch": case}, {"pinch": motions})
    assert row[0] == "pinch (kicks 0.01, 0.02 mm/ms)"
    assert row[1] == "neutral (symmetry)" and row[3].startswith("drifts at the kick's speed")
    wrong = [dataclasses.replace(z, kind="leaves") for z in motions]
    (row,) = beyond_first_order_rows({"pinch": case}, {"pinch": wrong})
    assert row[3] == "leaves, where the verdict predicts drifts"
