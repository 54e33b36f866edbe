"""Higher-order verdicts shown in motion: pymunk's contacts in the plane, MuJoCo's in space.

The simulations never see K; each case's motion along its zero direction is sorted from
its path alone and compared with what the verdict predicts. Measured (this machine): the
fourth-order amplitudes and half periods within 1.0 % of the model's c_4 in the plane and
0.2 % in space; drifts at the kick's speed to 1e-12.
"""

import math
from functools import cache

import numpy as np
import pytest

from graspnb.studies import beyond_first_order as b

#: Each case's verdict, written out so that the tests are parametrized without deciding the
#: cases (which takes seconds) whenever the tests are collected; checked below.
PLANAR_STATUS = {"Fig. 6 pointed pinch": "neutral (symmetry)",
                 "ffp at its threshold": "stable at fourth order",
                 "ppf at its threshold": "unstable",
                 "pinch with two unloaded fingers": "stable"}
SPATIAL_STATUS = {"sphere": "neutral (symmetry)",
                  "long pair at its threshold": "stable at fourth order",
                  "turned pair at its threshold": "unstable",
                  "rigid, unloaded, held by curvature": "immobilised at second order"}
STATUS = {**PLANAR_STATUS, **SPATIAL_STATUS}


@cache
def cases() -> dict:
    return {**b.planar_cases(), **b.spatial_cases()}


def named(status):
    return [name for name, s in STATUS.items() if s == status]


@pytest.fixture(scope="module")
def motions():
    return {name: [case.simulate(v) for v in case.speeds] for name, case in cases().items()}


@pytest.mark.slow
def test_each_case_has_the_verdict_written_out():
    found = cases()
    for dimension, statuses in ((2, PLANAR_STATUS), (3, SPATIAL_STATUS)):
        assert {name: c.status for name, c in found.items() if c.dimension == dimension} == \
            statuses


def test_each_dimension_has_three_higher_order_cases_of_each_kind():
    for statuses in (PLANAR_STATUS, SPATIAL_STATUS):
        assert {"stable at fourth order", "neutral (symmetry)", "unstable"} <= set(
            statuses.values())


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(STATUS))
def test_the_motion_is_the_verdicts(name, motions):
    case = cases()[name]
    assert case.predicted != "undecided"
    assert [z.kind for z in motions[name]] == [case.predicted] * len(case.speeds)


@pytest.mark.slow
@pytest.mark.parametrize("name", named("stable at fourth order"))
def test_a_fourth_order_return_is_the_models_quartic_well(name, motions):
    """Amplitude and half period as E = c_4 s^4 predicts: faster the larger the kick."""
    case = cases()[name]
    tolerance = 0.012 if case.dimension == 2 else 0.004
    for v, z in zip(case.speeds, motions[name], strict=True):
        amplitude, half_period = b.quartic_return(case.quartic, case.mass, v)
        assert abs(z.amplitude / amplitude - 1.0) < tolerance
        assert abs(z.half_period / half_period - 1.0) < tolerance
    halves = [z.half_period for z in motions[name]]
    assert all(np.diff(halves) < 0)  # a stiffer well at larger kicks


@pytest.mark.slow
def test_an_unloaded_pair_returns_at_one_period_whatever_the_kick(motions):
    """Piecewise quadratic: the period does not depend on the kick, the amplitude is linear."""
    low, high = motions["pinch with two unloaded fingers"]
    speeds = cases()["pinch with two unloaded fingers"].speeds
    assert abs(high.half_period / low.half_period - 1.0) < 1e-3
    assert abs((high.amplitude / low.amplitude) / (speeds[1] / speeds[0]) - 1.0) < 1e-3


@pytest.mark.slow
@pytest.mark.parametrize("name", named("neutral (symmetry)"))
def test_a_symmetry_drifts_at_the_speed_it_was_given(name, motions):
    for v, z in zip(cases()[name].speeds, motions[name], strict=True):
        assert abs(z.drift_speed / v - 1.0) < 1e-9


@pytest.mark.slow
@pytest.mark.parametrize("name", named("unstable"))
def test_an_unstable_motion_leaves_faster_than_it_was_kicked(name, motions):
    for v, z in zip(cases()[name].speeds, motions[name], strict=True):
        assert abs(z.exit_speed) > 5 * abs(v)


@pytest.mark.parametrize("args, match", [
    ((0.0, 1.0, 0.01), "quartic must be > 0"),
    ((-1.0, 1.0, 0.01), "quartic must be > 0"),
    ((1.0, 0.0, 0.01), "mass must be > 0"),
    ((1.0, 1.0, 0.0), "speed must be nonzero"),
    ((math.inf, 1.0, 0.01), "quartic"),
])
def test_quartic_return_refuses_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        b.quartic_return(*args)


def test_quartic_return_is_the_integral():
    """kappa against a quadrature, and the half period against energy conservation."""
    u = np.linspace(0.0, 1.0, 2_000_001)[:-1]
    quad = np.trapezoid(1.0 / np.sqrt(1.0 - u**4), u) + 2.0 * math.sqrt(1e-6) / 2.0
    assert abs(quad / b.BETA - 1.0) < 1e-3
    A, _ = b.quartic_return(2.0, 3.0, 0.5)
    assert abs(2.0 * A**4 - 0.5 * 3.0 * 0.25) < 1e-12


@pytest.mark.slow
def test_agreement_is_what_each_chapter_prints(motions):
    """One number per case, from the same motions as the tests above."""
    for name, case in cases().items():
        value = b.agreement(case, motions[name])
        if case.predicted == "leaves":
            assert value > 5
        elif case.status == "immobilised at second order":
            assert value < 0.05  # within 1/20 of the bound
        else:
            assert 0 <= value < 0.012
    with pytest.raises(ValueError, match="motions must be the ZeroMotion of each"):
        b.agreement(cases()["sphere"], motions["sphere"][:1])


@pytest.mark.slow
def test_each_case_says_what_decides_it():
    words = {name: case.decided_by for name, case in cases().items()}
    assert words["ffp at its threshold"][0] == "$c_4$" and words["ffp at its threshold"][1] > 0
    assert words["ppf at its threshold"][1] < 0
    assert words["sphere"][0] == "energy change along it" and abs(words["sphere"][1]) < 1e-20
    assert words["rigid, unloaded, held by curvature"][1] > 0
    assert words["pinch with two unloaded fingers"][1] > 0
