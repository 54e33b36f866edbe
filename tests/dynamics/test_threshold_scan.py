"""The searches for r* (scanned_threshold, simulated_threshold) on models of known eigenvalue."""

import math
from dataclasses import dataclass

import numpy as np
import pytest

from graspnb.dynamics.base import RecordTooShort, SlowMode, ThresholdOutsideBracket
from graspnb.dynamics.threshold import (
    SeveralThresholds,
    resolved_threshold,
    scanned_threshold,
    simulated_threshold,
)


@dataclass(frozen=True)
class Settings:
    steps: int = 1000
    time_step: float = 0.01
    settle: float = 0.0


class Known:
    """A model whose slow eigenvalue is ``curve(r)``; ``fails(r)`` raises RecordTooShort."""

    resolution = 1e-4
    settings = Settings()

    def __init__(self, r, curve, fails=lambda r: False, calls=None):
        self.r, self.curve, self.fails = r, curve, fails
        if calls is not None:
            calls.append(r)

    def slow_mode_estimate(self):
        if self.fails(self.r):
            raise RecordTooShort("no slow mode paired")
        value = self.curve(self.r)
        return SlowMode(value, 1e-9 * abs(value), 2 * self.settings.steps, False)


GRID = np.geomspace(0.4, 100.0, 13)


def curved(r):
    """Stable above 7.683721 mm, curved: lambda(r) = 0.01 (log(r / r*) + 0.3 log^2)."""
    x = math.log(r / 7.683721)
    return 0.01 * (x + 0.3 * x * x)


def test_the_scan_finds_the_one_change_and_closes_it():
    calls = []
    found = scanned_threshold(lambda r: Known(r, curved, calls=calls), GRID)
    assert found.relation == ">"
    assert found.bracket[0] < 7.683721 < found.bracket[1]
    assert calls[:len(GRID)] == list(GRID)  # the whole grid first
    assert abs(found.r_star / 7.683721 - 1.0) < 1e-6
    assert found.uncertainty < 1e-4 * 7.683721
    assert abs(found.r_star - 7.683721) <= found.uncertainty + 1e-9
    assert len(found.evaluations) == len(calls)


def test_unresolved_points_and_failed_fits_count_for_nothing():
    """Near r* |lambda| is below the resolution or the fit fails: the bracket steps over."""
    def fails(r):
        return 6.0 < r < 7.0 or 60.0 < r

    found = scanned_threshold(lambda r: Known(r, curved, fails), GRID)
    assert abs(found.r_star / 7.683721 - 1.0) < 1e-6
    nan = [r for r, value, _ in found.evaluations if math.isnan(value)]
    assert nan and all(fails(r) for r in nan)


def test_a_stable_below_threshold_is_found_with_its_relation():
    found = scanned_threshold(lambda r: Known(r, lambda r: 0.02 * (20.0 - r)), GRID)
    assert found.relation == "<" and abs(found.r_star - 20.0) < 1e-9


def test_no_change_and_several_changes_are_refused():
    with pytest.raises(ThresholdOutsideBracket, match="keeps its sign"):
        scanned_threshold(lambda r: Known(r, lambda r: 0.01 + r), GRID)
    with pytest.raises(SeveralThresholds, match="changes sign 2 times"):
        scanned_threshold(lambda r: Known(r, lambda r: 1e-3 * (r - 2.0) * (r - 30.0)), GRID)
    with pytest.raises(RecordTooShort, match="resolved at 1 of the 13"):
        scanned_threshold(lambda r: Known(r, curved, lambda r: r > 0.5), GRID)


@pytest.mark.parametrize("grid", [[1.0, 2.0], [1.0, 3.0, 2.0], [1.0, np.inf, 3.0], "abc"])
def test_a_bad_grid_is_refused(grid):
    with pytest.raises(ValueError, match="grid"):
        scanned_threshold(lambda r: Known(r, curved), grid)


def test_the_bracketed_search_is_unchanged_by_the_split():
    found = resolved_threshold(lambda r: Known(r, curved), (6.0, 9.0), Known.resolution)
    assert abs(found.r_star / 7.683721 - 1.0) < 1e-6 and found.bracket is None


class Replayed(Known):
    """A model that gives recorded ``(eigenvalue, noise)`` pairs, one per estimate, in order."""

    def __init__(self, r, recorded):
        self.r, self.recorded = r, recorded

    def slow_mode_estimate(self):
        value, noise = next(self.recorded)
        return SlowMode(value, noise, 2 * self.settings.steps, False)


def test_a_search_that_ends_in_the_noise_keeps_the_point_within_it():
    """Its last two eigenvalues are both noise, and their secant leaves the bracket.

    Recorded from pymunk's contacts (Table 2 row e, ``FAST_SETTINGS``, r* = 60 + 1/15 mm)
    with one OpenBLAS thread, whose last bits differ from several threads'. The search
    used to replace that secant by the bracket's midpoint, -19.97 mm, and refuse it as
    uncertain by 80 mm; the last point, zero within its noise, is the answer.
    """
    recorded = iter([(-4.801780914546431, 0.0), (1.1979368377109108, 1.4476830845211452e-09),
                     (6.805038110090608e-06, 7.250940306969224e-10),
                     (6.841825128608821e-10, 8.368353074270642e-11),
                     (4.584285861146619e-09, 3.1947924150188407e-09)])
    found = simulated_threshold(lambda r: Replayed(r, recorded), (-100.0, 100.0))
    assert len(found.evaluations) == 5 and found.relation == ">"
    assert found.r_star == found.evaluations[-1][0]
    assert abs(found.r_star - (60.0 + 1.0 / 15.0)) < found.uncertainty <= 1e-6
