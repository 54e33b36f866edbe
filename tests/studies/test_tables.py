"""Tables 1 and 2 derived from the model, against the printed tables."""

import math

import pytest
import sympy as sp

from graspnb import assess_stability, critical_distance
from graspnb.studies import paper
from graspnb.studies.paper import PAPER_TABLE_1, PAPER_TABLE_2, F_n0, k1, k2, k3
from graspnb.studies.tables import derive_table1, derive_threshold

ROWS = {f"{row.case}-{row.shapes}": row for row in PAPER_TABLE_1}
RIGID = (sp.oo, sp.oo, sp.oo)


@pytest.mark.parametrize("row", ROWS.values(), ids=ROWS.keys())
def test_table1_rigid_column(row):
    relation, value = paper.fig1_threshold_symbolic(row.shapes, RIGID)
    assert relation == row.rigid.relation
    assert sp.simplify(value - row.rigid.value) == 0


@pytest.mark.parametrize("row", ROWS.values(), ids=ROWS.keys())
def test_table1_finite_column(row):
    relation, value = paper.fig1_threshold_symbolic(row.shapes)
    assert relation == row.finite.relation
    assert sp.simplify(value - row.finite.value) == 0


@pytest.mark.parametrize("row", ROWS.values(), ids=ROWS.keys())
@pytest.mark.parametrize("k", [(30.0, 30.0, 30.0), (12.0, 45.0, 80.0), (200.0, 5.0, 20.0)])
def test_table1_numeric_search_agrees(row, k):
    """The bracketing search on eigenvalues (no formula) finds the printed r*.

    The bisection stops at 1e-12 relative; 1e-9 mm leaves room for the
    rounding of eigenvalues near zero.
    """
    printed = float(row.finite.value.subs({k1: k[0], k2: k[1], k3: k[2], F_n0: 3.0}))
    found = critical_distance(lambda d: paper.fig1_grasp(row.shapes, k, 3.0, d), (-150, 150))
    assert found.relation == row.finite.relation
    assert found.r_star == pytest.approx(printed, abs=1e-9)


@pytest.mark.parametrize("row", ROWS.values(), ids=ROWS.keys())
def test_table1_rigid_numeric(row):
    rigid = (math.inf,) * 3
    found = critical_distance(lambda d: paper.fig1_grasp(row.shapes, rigid, 3.0, d), (-150, 150))
    assert (found.relation, found.r_star) == (row.rigid.relation,
                                              pytest.approx(float(row.rigid.value), abs=1e-9))


TABLE2 = {row.row: row for row in PAPER_TABLE_2}


@pytest.mark.parametrize("row", [r for r in PAPER_TABLE_2 if r.threshold], ids=lambda r: r.row)
def test_table2_rows_from_model(row):
    relation, value = paper.fig1_threshold_symbolic("ffp", row.k, 3)
    assert relation == row.threshold.relation
    assert sp.simplify(value - row.threshold.value) == 0


def test_table2_epsilon_is_printed_value():
    assert float(paper.PAPER_EPSILON) == pytest.approx(0.0167, abs=5e-5)


def test_table2_row_a_has_no_degree_of_freedom_in_translation():
    """Row a: all rigid. To first order the rotation about O is still free
    (the three normals meet at O), which is why Table 1 has a rigid column;
    a model with only the rotation constrained too has no DOF at all."""
    grasp = paper.fig1_grasp("ffp", k=(math.inf,) * 3, distance=70.0)
    verdict = assess_stability(grasp)
    assert verdict.eigenvalues.size == 1 and verdict.stable is True


def test_unstable_reason_names_the_mode():
    verdict = assess_stability(paper.fig1_grasp("ffp", distance=50.0))
    assert verdict.stable is False and verdict.status == "unstable"
    assert "not positive definite" in verdict.reason and "dtheta" in verdict.reason


def test_derive_table1_rows():
    rows = derive_table1()
    assert [row["shapes"] for row in rows] == list(paper.CASES)
    ffp = rows[3]
    assert ffp["finite"]["r"] == pytest.approx(60 + 4 * float(paper.PAPER_EPSILON), abs=1e-12)
    assert sp.simplify(sp.sympify(ffp["finite"]["expression"], locals={
        "k_n1": k1, "k_n2": k2, "k_n3": k3, "F_n0": F_n0}) - PAPER_TABLE_1[3].finite.value) == 0


def test_derive_threshold_with_one_rigid_contact():
    assert derive_threshold("ffp", (30.0, math.inf, 30.0)).exact == 60 + paper.PAPER_EPSILON


@pytest.mark.parametrize("bracket", [(70.0, 100.0), (-150.0, 150.0)])
def test_critical_distance_needs_one_crossing(bracket):
    if bracket == (70.0, 100.0):
        with pytest.raises(ValueError, match="changes 0 times"):
            critical_distance(lambda d: paper.fig1_grasp("ffp", distance=d), bracket)
    else:
        assert critical_distance(lambda d: paper.fig1_grasp("ffp", distance=d), bracket)


@pytest.mark.parametrize("kwargs, name", [({"bracket": (5.0, 1.0)}, "bracket"),
                                          ({"samples": 2}, "samples"),
                                          ({"bracket": (0.0, math.nan)}, "bracket")])
def test_critical_distance_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        critical_distance(lambda d: paper.fig1_grasp("ffp", distance=d), **kwargs)
