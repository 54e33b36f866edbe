"""The dynamic check: thresholds from simulated motion against the paper (Tables 1 and 2).

The simulations use ``FAST_SETTINGS`` (shorter records) so that the suite
stays quick; the 1e-6 mm tolerance is the issue's target, and the measured
errors are two orders below it (benchmarks/dynamic_check.py).
"""

import dataclasses
import math

import numpy as np
import pytest
import sympy as sp

from graspnb import paper
from graspnb.paper import PAPER_TABLE_1, PAPER_TABLE_2, F_n0, k1, k2, k3
from graspnb.simulation import (
    FAST_SETTINGS,
    ConstraintModel,
    ForceModel,
    NoDegreeOfFreedom,
    SimulationSettings,
    fig1_model,
    growth_ratio,
    simulated_threshold,
)

TOLERANCE = 1e-6  # [mm], the target
BRACKET = (-100.0, 100.0)  # [mm] one search range for every case, chosen without the model
ROWS = [row for row in PAPER_TABLE_2 if row.threshold is not None]


def numeric_k(k):
    return tuple(math.inf if v is sp.oo else float(v) for v in k)


@pytest.mark.parametrize("spring_in", ["finger", "object"])
@pytest.mark.parametrize("row", ROWS, ids=lambda r: f"row-{r.row}")
def test_table2_rows_by_simulation(row, spring_in):
    k = numeric_k(row.k)
    found = simulated_threshold(
        lambda d: fig1_model("ffp", k, 3.0, d, spring_in, FAST_SETTINGS), bracket=BRACKET)
    assert found.relation == row.threshold.relation
    assert abs(found.r_star - float(row.threshold.value)) <= TOLERANCE


def test_table2_row_a_is_not_applicable():
    with pytest.raises(NoDegreeOfFreedom, match="N/A"):
        fig1_model("ffp", (math.inf,) * 3, 3.0, 60.0)


CASES = {f"{row.case}-{row.shapes}": row for row in PAPER_TABLE_1}


def printed_finite(row, k=30.0, preload=3.0):
    return float(row.finite.value.subs({k1: k, k2: k, k3: k, F_n0: preload}))


@pytest.mark.parametrize("row", CASES.values(), ids=CASES.keys())
def test_table1_finite_cases_by_simulation(row):
    found = simulated_threshold(
        lambda d: fig1_model(row.shapes, (30.0,) * 3, 3.0, d, "finger", FAST_SETTINGS),
        bracket=BRACKET)
    assert found.relation == row.finite.relation
    assert abs(found.r_star - printed_finite(row)) <= TOLERANCE


@pytest.mark.parametrize("shapes", ["ffp", "pfp"])
def test_force_model_cross_check(shapes):
    row = next(r for r in PAPER_TABLE_1 if r.shapes == shapes)
    found = simulated_threshold(
        lambda d: ForceModel(paper.fig1_grasp(shapes, distance=d), FAST_SETTINGS),
        bracket=BRACKET)
    assert abs(found.r_star - printed_finite(row)) <= TOLERANCE


@pytest.mark.parametrize("spring_in", ["finger", "object"])
@pytest.mark.parametrize("k", [(math.inf, math.inf, 30.0), (30.0, math.inf, 30.0),
                               (30.0, 30.0, 30.0)])
def test_equilibrium_holds_without_kick(k, spring_in):
    record = fig1_model("ffp", k, 3.0, 65.0, spring_in).record(kick_sign=0.0)
    assert len(record) == SimulationSettings().steps + 1
    assert np.max(np.abs(record)) < 1e-9


def test_force_model_equilibrium_holds():
    record = ForceModel(paper.fig1_grasp("ppf", distance=40.0)).record(kick_sign=0.0)
    assert np.max(np.abs(record)) < 1e-9


def test_plain_growth_check_either_side_of_threshold():
    """No fitting: 0.003 mm below r* the response grows, above it stays bounded."""
    r_star = printed_finite(PAPER_TABLE_1[3])  # ffp, stable above
    settings = dataclasses.replace(SimulationSettings(), growth_limit=10.0)
    below = growth_ratio(fig1_model("ffp", (30.0,) * 3, 3.0, r_star - 0.003, settings=settings),
                         100_000)
    above = growth_ratio(fig1_model("ffp", (30.0,) * 3, 3.0, r_star + 0.003, settings=settings),
                         100_000)
    assert below > 10.0 and above < 1.0


def test_bracket_must_change_sign():
    with pytest.raises(ValueError, match="same sign"):
        simulated_threshold(lambda d: fig1_model("ffp", (30.0,) * 3, 3.0, d, "finger",
                                                 FAST_SETTINGS), bracket=(70.0, 90.0))


@pytest.mark.parametrize("make, match", [
    (lambda: fig1_model("ffp", (30.0, -1.0, 30.0), 3.0, 60.0), r"k\[1\]"),
    (lambda: fig1_model("ffp", (30.0,) * 3, 3.0, 60.0, "hand"), "spring_in"),
    (lambda: ForceModel(paper.fig1_grasp("ffp", k=(math.inf, 30.0, 30.0))), "rigid"),
    (lambda: SimulationSettings(time_step=0.0), "time_step"),
    (lambda: SimulationSettings(steps=10), "steps"),
    (lambda: SimulationSettings(kick_direction=(0, 0, 0)), "kick_direction"),
])
def test_bad_input(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_constraint_model_needs_pointed_or_flat_tips():
    from graspnb import Contact, Grasp

    s3 = math.sqrt(3.0)
    contacts = [Contact((-15 * s3, -15), (s3 / 2, 0.5), 0.1, 0.2, 30.0, 3.0),
                Contact((15 * s3, -15), (-s3 / 2, 0.5), 0.1, 0.2, 30.0, 3.0),
                Contact((0, 60), (0, -1), 0.1, 0.2, 30.0, 3.0)]
    with pytest.raises(ValueError, match="ForceModel"):
        ConstraintModel(Grasp(contacts))


@pytest.mark.parametrize("tip, stable", [("p", True), ("f", False)])
def test_fig6_two_finger_squeeze(tip, stable):
    """Fig. 6: pointed tips restore a rotation, flat ones do not (rotation kicked only)."""
    settings = dataclasses.replace(FAST_SETTINGS, kick_direction=(0.0, 0.0, 1.0 / 30.0))
    lam, _ = ForceModel(paper.fig6_grasp(tip), settings).slow_mode_eigenvalue()
    assert (lam > 0) == stable
    # The model's rotational stiffness is +-2 F a; lambda = K_theta_theta / I.
    assert lam == pytest.approx((1 if stable else -1) * 2 * 3.0 * 20.0 / 100.0, rel=1e-6)
