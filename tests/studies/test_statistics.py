"""Intervals of the surveys, against binomial sums and likelihoods written out here."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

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
    assert out["ci95"] == list(statistics.paired_difference_interval(b, c, 500))
    assert out["ci95"][0] < out["difference"] < out["ci95"][1]
    assert statistics.paired_difference([], [])["difference"] is None
    same = statistics.paired_difference([True, False], [True, False])
    assert same["ci95"][0] < 0.0 < same["ci95"][1]
    assert "p_value" not in same  # no significance test where a theorem decides


def restricted_score(b, c, n, delta):
    """Tango's statistic with the restricted estimate of P(second only) found numerically:
    the multinomial likelihood of (b, c, n - b - c) maximised with p10 = p01 + delta."""
    lo, hi = max(0.0, -delta), min(1.0, (1.0 - delta) / 2)

    def minus_log_likelihood(q):
        p10, p01 = q + delta, q
        rest = 1.0 - p10 - p01
        return -sum(k * math.log(max(p, 1e-300)) for k, p in ((b, p10), (c, p01),
                                                              (n - b - c, rest)) if k)

    q = minimize_scalar(minus_log_likelihood, bounds=(lo, hi), method="bounded",
                        options={"xatol": 1e-14}).x
    return (b - c - n * delta) / math.sqrt(n * (2 * q + delta * (1 - delta)))


@pytest.mark.parametrize("b, c, n", [(0, 12, 40), (5, 3, 100), (0, 0, 96), (7, 30, 60),
                                     (0, 6377, 10000)])
def test_score_interval_solves_its_defining_equations(b, c, n):
    low, high = statistics.paired_difference_interval(b, c, n)
    assert low < (b - c) / n < high
    for bound, target in ((low, 1.959963984540054), (high, -1.959963984540054)):
        assert restricted_score(b, c, n, bound) == pytest.approx(target, abs=1e-5)


def multinomial_coverage(interval, n, p10, p01):
    """Exact coverage of an interval of p10 - p01 over every (b, c) of n pairs."""
    total = 0.0
    for b in range(n + 1):
        for c in range(n + 1 - b):
            log_p = (math.lgamma(n + 1) - math.lgamma(b + 1) - math.lgamma(c + 1)
                     - math.lgamma(n - b - c + 1))
            for k, p in ((b, p10), (c, p01), (n - b - c, 1 - p10 - p01)):
                if k:
                    log_p += k * math.log(p) if p > 0 else -math.inf
            low, high = interval(b, c, n)
            if low - 1e-12 <= p10 - p01 <= high + 1e-12:
                total += math.exp(log_p)
    return total


@pytest.mark.slow
@pytest.mark.parametrize("p10, p01", [(0.0, 0.3), (0.0, 0.05), (0.1, 0.2), (0.02, 0.0)])
def test_score_interval_covers_about_95_percent_where_the_conditional_one_does_not(p10, p01):
    """Exact coverage over all outcomes of 40 pairs. Where one tip is never the less stable
    (p10 = 0, as the theorem of chapter 7 makes it) the interval given the discordant count
    has almost no width and covers the difference only by chance."""
    score = multinomial_coverage(statistics.paired_difference_interval, 40, p10, p01)
    assert score >= 0.93, score
    if 0.0 in (p10, p01):
        from graspnb.studies.coverage import conditional_interval

        assert multinomial_coverage(conditional_interval, 40, p10, p01) < 0.65


@pytest.mark.parametrize("args", [(5, 3), (-1, 3), (1, 0), (1.5, 3)])
def test_bad_counts_are_refused(args):
    with pytest.raises(ValueError):
        statistics.clopper_pearson(*args)
    with pytest.raises(ValueError, match="first and second"):
        statistics.paired_difference([True], [True, False])
    with pytest.raises(ValueError, match="first_only"):
        statistics.paired_difference_interval(3, 4, 5)
    with pytest.raises(ValueError, match="pairs"):
        statistics.paired_difference_interval(0, 0, 0)


def test_the_intervals_kept_are_the_intervals_solved_again():
    """Both intervals are kept per counts (a coverage study asks for the same ones many
    times): what is kept is what solving again gives, and at most ``_KEPT`` of each."""
    for k, n in [(3, 40), (55, 120), (3, 40)]:
        assert statistics.clopper_pearson(k, n) == statistics._clopper_pearson.__wrapped__(
            k, n, 0.025)
        assert statistics.clopper_pearson(k, n, level=0.9) == \
            statistics._clopper_pearson.__wrapped__(k, n, (1.0 - 0.9) / 2)
    for b, c, n in [(0, 4, 50), (7, 2, 300), (0, 4, 50)]:
        assert statistics.paired_difference_interval(b, c, n) == \
            statistics._paired_difference_interval.__wrapped__(b, c, n, statistics._Z95)
    for kept in (statistics._clopper_pearson, statistics._paired_difference_interval):
        assert kept.cache_info().maxsize == statistics._KEPT
