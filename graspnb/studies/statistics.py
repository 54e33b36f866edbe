r"""Intervals for the surveys: one proportion, and the difference of two paired ones.

* :func:`wilson_interval`: a fraction of stable grasps with its 95% Wilson interval.
* :func:`clopper_pearson`: the exact (conservative) interval of a binomial proportion.
* :func:`paired_difference`: two tip types tried at the same grasps, with
  :func:`paired_difference_interval`, Tango's score interval of the difference of the two
  fractions. No significance test: at the same points a flatter tip is never the less
  stable one (chapter 7's theorem), so a test of "no difference" between a rounder and a
  flatter tip could only reject. The interval is unconditional: the number of
  discordant pairs (stable with one tip and not the other) varies from survey to survey,
  and an interval given that number (the Clopper–Pearson interval of the discordant
  split, mapped) leaves that variation out; where one tip is never the less stable it
  has almost no width, and covered the difference in few replicate surveys
  (benchmarks/RESULTS.md).
  :mod:`graspnb.studies.coverage` measures the coverage of these intervals.

numpy and math only: the binomial tails are sums of probabilities in logarithms.
"""

from __future__ import annotations

import math
from functools import cache, lru_cache

import numpy as np

from .. import _validate

_Z95 = 1.959963984540054  # two-sided 95% quantile of the standard normal
#: Intervals kept per kind: a coverage study asks for the same counts again and again (of
#: 22,600 conditional intervals of the book's replicate studies, 2,550 differ).
_KEPT = 1 << 16


def wilson_interval(successes, trials, z: float = _Z95) -> tuple[float, float]:
    r"""Wilson score interval of a binomial proportion (95% for the default ``z``).

    .. math::
        \frac{\hat p + z^2/2n \pm z\sqrt{\hat p(1-\hat p)/n + z^2/4n^2}}{1 + z^2/n}

    Parameters
    ----------
    successes : int
    trials : int
        ``0 <= successes <= trials``, ``trials >= 1``.

    Returns
    -------
    (low, high) : (float, float)
    """
    n = _validate.count(trials, "trials", 1)
    s = _validate.count(successes, "successes", 0)
    if s > n:
        raise ValueError(f"successes must be <= trials, got {s} > {n}")
    p = s / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    # At the ends the interval touches 0 or 1 exactly; rounding must not cross them.
    return max(0.0, centre - half) if s else 0.0, min(1.0, centre + half) if s < n else 1.0


@cache
def _log_choose(n: int) -> np.ndarray:
    """log C(n, k) for k = 0..n, from cumulative log factorials."""
    log_factorial = np.concatenate([[0.0], np.cumsum(np.log(np.arange(1, n + 1)))])
    return log_factorial[n] - log_factorial - log_factorial[::-1]


def _log_pmf(n: int, p: float) -> np.ndarray:
    """log P(X = k) for k = 0..n, X ~ Binomial(n, p), 0 < p < 1."""
    k = np.arange(n + 1)
    return _log_choose(n) + k * math.log(p) + (n - k) * math.log1p(-p)


def _upper_tail(k: int, n: int, p: float) -> float:
    """P(X >= k) for X ~ Binomial(n, p)."""
    if k <= 0:
        return 1.0
    if k > n:
        return 0.0
    if p <= 0.0:
        return 0.0
    if p >= 1.0:
        return 1.0
    logs = _log_pmf(n, p)[k:]
    top = logs.max()
    return float(min(1.0, math.exp(top) * np.sum(np.exp(logs - top))))


def clopper_pearson(successes, trials, level: float = 0.95) -> tuple[float, float]:
    """Exact two-sided interval of a binomial proportion (Clopper and Pearson 1934).

    The bounds solve :math:`P(X \\ge k \\mid p_{low}) = (1 - level)/2` and
    :math:`P(X \\le k \\mid p_{high}) = (1 - level)/2`, found by bisection to 1e-12.
    """
    n = _validate.count(trials, "trials", 1)
    k = _validate.count(successes, "successes", 0)
    if k > n:
        raise ValueError(f"successes must be <= trials, got {k} > {n}")
    alpha = (1.0 - _validate.real(level, "level", minimum=0.0, strict=True)) / 2
    return _clopper_pearson(k, n, alpha)


@lru_cache(maxsize=_KEPT)
def _clopper_pearson(k: int, n: int, alpha: float) -> tuple[float, float]:
    def solve(f, target):
        lo, hi = 0.0, 1.0  # f increases with p
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if f(mid) < target else (lo, mid)
        return 0.5 * (lo + hi)

    low = 0.0 if k == 0 else solve(lambda p: _upper_tail(k, n, p), alpha)
    # P(X <= k | p) = 1 - P(X >= k + 1 | p) falls with p: solve 1 - that = 1 - alpha.
    high = 1.0 if k == n else solve(lambda p: _upper_tail(k + 1, n, p), 1.0 - alpha)
    return low, high


def _tango_score(first_only: int, second_only: int, pairs: int, delta: float) -> float:
    """Tango's score statistic of the paired difference ``delta`` (1998, Eq. 3)."""
    b, c, n = first_only, second_only, pairs
    # The restricted maximum-likelihood estimate of P(second only) given delta.
    a2, b2, c2 = 2.0 * n, -b - c + (2.0 * n - b + c) * delta, -c * delta * (1.0 - delta)
    q = (math.sqrt(max(b2 * b2 - 4.0 * a2 * c2, 0.0)) - b2) / (2.0 * a2)
    variance = n * (2.0 * q + delta * (1.0 - delta))
    numerator = b - c - n * delta
    if variance <= 0.0:
        return math.copysign(math.inf, numerator) if numerator else 0.0
    return numerator / math.sqrt(variance)


def paired_difference_interval(first_only, second_only, pairs,
                               z: float = _Z95) -> tuple[float, float]:
    r"""Score interval of the difference of two paired proportions (Tango 1998).

    With :math:`b` pairs positive for the first only, :math:`c` for the second only, of
    :math:`n`, the difference :math:`\Delta = p_{10} - p_{01}` is estimated by
    :math:`(b - c)/n`; the interval is every :math:`\Delta` the score test does not reject,

    .. math::
        \left| \frac{b - c - n\Delta}{\sqrt{n\,(2\hat q(\Delta) + \Delta(1 - \Delta))}}
        \right| \le z,

    with :math:`\hat q(\Delta)` the restricted maximum-likelihood estimate of
    :math:`p_{01}`. Unlike an interval given the discordant count :math:`b + c`, it
    accounts for how that count varies; it keeps its width where :math:`b` or :math:`c`
    is 0. Its bounds are found by bisection to 1e-15.

    Parameters
    ----------
    first_only, second_only : int
    pairs : int
        ``first_only + second_only <= pairs``, ``pairs >= 1``.
    z : float
        The normal quantile (95 % two-sided by default).

    Returns
    -------
    (low, high) : (float, float)
        Inside [-1, 1], around ``(first_only - second_only) / pairs``.
    """
    n = _validate.count(pairs, "pairs", 1)
    b = _validate.count(first_only, "first_only", 0)
    c = _validate.count(second_only, "second_only", 0)
    if b + c > n:
        raise ValueError(f"first_only + second_only must be <= pairs, got {b} + {c} > {n}")
    z = _validate.real(z, "z", minimum=0.0, strict=True)
    return _paired_difference_interval(b, c, n, z)


@lru_cache(maxsize=_KEPT)
def _paired_difference_interval(b: int, c: int, n: int, z: float) -> tuple[float, float]:
    estimate = (b - c) / n

    def solve(lo, hi, target):
        # The statistic falls as delta rises: keep the bracket around where it is target.
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if _tango_score(b, c, n, mid) > target else (lo, mid)
        return 0.5 * (lo + hi)

    low = -1.0 if estimate <= -1.0 else solve(-1.0, estimate, z)
    high = 1.0 if estimate >= 1.0 else solve(estimate, 1.0, -z)
    return min(low, estimate), max(high, estimate)


def paired_difference(first, second) -> dict:
    """Stable fractions of two tip types at the same grasps, and their exact difference.

    Parameters
    ----------
    first, second : array_like of bool, shape (n,)
        Whether each grasp is stable with the first and with the second tip type
        (only grasps where both can touch).

    Returns
    -------
    dict
        ``pairs``, ``both``, ``first_only``, ``second_only``, ``neither`` (counts),
        ``difference`` (first's fraction minus second's), ``ci95`` (its 95 % score
        interval, :func:`paired_difference_interval`).
    """
    a = np.asarray(first, dtype=bool)
    b = np.asarray(second, dtype=bool)
    if a.shape != b.shape or a.ndim != 1:
        raise ValueError(f"first and second must be two boolean arrays of one shape, got "
                         f"{a.shape} and {b.shape}")
    n = a.size
    first_only = int(np.sum(a & ~b))
    second_only = int(np.sum(~a & b))
    out = {"pairs": n, "both": int(np.sum(a & b)), "first_only": first_only,
           "second_only": second_only, "neither": int(np.sum(~a & ~b))}
    if n == 0:
        return out | {"difference": None, "ci95": None}
    return out | {"difference": (first_only - second_only) / n,
                  "ci95": list(paired_difference_interval(first_only, second_only, n))}
