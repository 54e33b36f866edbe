"""Exact intervals of the paired survey, against binomial sums written out here."""

import math

import numpy as np
import pytest

from graspnb.studies import statistics


def tail_at_least(k, n, p):
    return sum(math.comb(n, j) * p**j * (1 - p) ** (n - j) for j in range(k, n + 1))


@pytest.mark.parametrize("k, n", [(0, 10), (1, 10), (7, 10), (10, 10), (3, 40), (55, 120)])
def test_clopper_pearson_solves_its_defining_equations(k, n):
    low, high = statistics.clopper_pearson(k, n)
    if k == 0:
        assert low == 0.0
    else:
        assert tail_at_least(k, n, low) == pytest.approx(0.025, abs=1e-9)
    if k == n:
        assert high == 1.0
    else:
        assert 1 - tail_at_least(k + 1, n, high) == pytest.approx(0.025, abs=1e-9)
    assert low <= k / n <= high


def test_paired_difference_counts_and_interval():
    rng = np.random.default_rng(0)
    first = rng.random(500) < 0.4
    second = first.copy()
    flip = rng.random(500) < 0.15
    second[flip] = ~second[flip]
    out = statistics.paired_difference(first, second)
    b = int(np.sum(first & ~second))
    c = int(np.sum(~first & second))
    assert (out["first_only"], out["second_only"]) == (b, c)
    assert out["both"] + out["neither"] + b + c == out["pairs"] == 500
    assert out["difference"] == pytest.approx(first.mean() - second.mean())
    low, high = statistics.clopper_pearson(b, b + c)
    scale = (b + c) / 500
    assert out["ci95"] == pytest.approx([scale * (2 * low - 1), scale * (2 * high - 1)])
    assert out["ci95"][0] <= out["difference"] <= out["ci95"][1]
    assert statistics.paired_difference([], [])["difference"] is None
    same = statistics.paired_difference([True, False], [True, False])
    assert same["ci95"] == [0.0, 0.0] and "p_value" not in same  # no test where a theorem decides


@pytest.mark.parametrize("args", [(5, 3), (-1, 3), (1, 0), (1.5, 3)])
def test_bad_counts_are_refused(args):
    with pytest.raises(ValueError):
        statistics.clopper_pearson(*args)
    with pytest.raises(ValueError, match="first and second"):
        statistics.paired_difference([True], [True, False])
