"""The words of a verdict: every status, which of them are stable, and every word printed.

One list, here, so that the verdict (:mod:`graspnb.model.stability`), the search's codes
(:func:`graspnb.model.search.verdict_codes`, which may not import the verdict) and the
documentation (the book's manual lists them from here; a test holds the README and
``analyze --help`` to them) cannot drift apart.
"""

from __future__ import annotations

#: Status of a verdict. In order: decided at first order ("stable", "immobilised": the
#: rigid contacts leave no motion), "unstable", "marginal" (zero within rounding),
#: "undetermined" (a stated reason: the test cannot decide), "immobilised at second
#: order" (rigid contacts without preload leave motions free to first order, and the
#: curvature of the contacts holds them: Rimon and Burdick), and two statuses of the
#: higher-order test of zero directions ("stable at fourth order", "neutral (symmetry)").
STATUSES = ("stable", "immobilised", "unstable", "marginal", "undetermined",
            "immobilised at second order", "stable at fourth order", "neutral (symmetry)")

#: The statuses whose ``stable`` is True.
STABLE_STATUSES = ("stable", "immobilised", "immobilised at second order",
                   "stable at fourth order")

#: What ``analyze --critical`` (:meth:`graspnb.model.search.StableSet.describe`) calls the
#: values whose verdict is neither stable nor unstable (marginal, undetermined, neutral).
UNDECIDED = "undecided"

#: Every verdict word the tool prints: the statuses, and the search's word for the rest.
VERDICT_WORDS = STATUSES + (UNDECIDED,)
