"""Grasps along one parameter r: the margin curve, and the critical distance r*.

``make_grasp(r) -> Grasp`` describes a family (the paper's Fig. 1 with finger 3 at
distance r, say). :func:`critical_distance` finds where its verdict changes with the one
search of :mod:`graspnb.model.search`; :func:`margin_curve` gives the margins in one batch.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .. import _validate
from .grasp import Grasp, GraspArray
from .search import Evaluation, NoSingleChange, Threshold, search, verdict_codes
from .stability import assess_many


def grasp_family(make_grasp: Callable[[float], Grasp]) -> Callable:
    """The ``evaluate`` of :func:`graspnb.model.search.search` for ``r -> Grasp``.

    Each call builds the grasps of its values and decides them in one
    :func:`assess_many` batch (one per number of contacts, if that varies), without the
    step beyond second order: the search's undecided band is the rounding of the
    threshold, where the linear verdict changes.
    """
    def evaluate(_rows, x):
        x = np.asarray(x, dtype=float)
        grasps = [make_grasp(float(v)) for v in x.ravel()]
        for g in grasps:
            if not isinstance(g, Grasp):
                raise ValueError(f"make_grasp must return a graspnb.Grasp, got "
                                 f"{type(g).__name__}")
        status = np.empty(len(grasps), dtype=object)
        statistic = np.empty(len(grasps))
        tolerance = np.empty(len(grasps))
        sizes = np.array([len(g) for g in grasps])
        for size in np.unique(sizes):
            at = np.flatnonzero(sizes == size)
            v = assess_many(GraspArray.from_grasps([grasps[i] for i in at]), higher_order=False)
            status[at], statistic[at], tolerance[at] = v.status, v.relative_margin, v.tolerance
        code = verdict_codes(status.astype(str))
        finite = np.isfinite(statistic)
        return Evaluation(code.reshape(x.shape),
                          np.where(finite, statistic, np.nan).reshape(x.shape),
                          np.where(finite, tolerance, np.nan).reshape(x.shape))

    return evaluate


def critical_distance(make_grasp: Callable[[float], Grasp], bracket=(-1000.0, 1000.0),
                      samples: int = 201, xtol: float = 1e-12) -> Threshold:
    """Critical distance r* of a grasp parametrised by r, found numerically.

    :func:`graspnb.model.search.search` on the verdicts of ``make_grasp(r)``:
    the one change between stable and unstable in ``bracket``.

    Parameters
    ----------
    make_grasp : callable
        ``r [mm] -> Grasp``, in equilibrium for every r.
    bracket : (float, float)  [mm]
        Finite.
    samples : int
        Even steps of the search grid (at least 3; the grid also has even ratios).
    xtol : float
        Relative resolution of the bisection (> 0).

    Returns
    -------
    Threshold
        ``r_star``, ``relation`` ('>' or '<') and ``uncertainty`` [mm].

    Raises
    ------
    graspnb.model.search.NoSingleChange
        If the stability does not change exactly once inside ``bracket`` (a
        ``ValueError``; its message says what the range holds).
    """
    if not callable(make_grasp):
        raise ValueError("make_grasp must be a callable r -> Grasp")
    if isinstance(bracket, (str, bytes)) or not hasattr(bracket, "__len__") or len(bracket) != 2:
        raise ValueError(f"bracket must be two numbers (low, high) [mm], got {bracket!r}")
    lo = _validate.real(bracket[0], "bracket[0]")
    hi = _validate.real(bracket[1], "bracket[1]")
    if not lo < hi:
        raise ValueError(f"bracket must be (low, high) with low < high, got {tuple(bracket)}")
    samples = _validate.count(samples, "samples", minimum=3)
    # The scale is the bracket's, in r's unit (the grasp may be in other units). Each value
    # builds its grasp in Python, so fewer points per round (more rounds) cost fewer grasps.
    found = search(grasp_family(make_grasp), (lo, hi), scale=0.5 * (hi - lo), samples=samples,
                   xtol=xtol, points=3)
    if len(found.changes) != 1:
        raise NoSingleChange(f"the stability changes {len(found.changes)} times in bracket "
                             f"{(lo, hi)}; {found.describe('r', 'mm')}")
    return found.changes[0]


def margin_curve(make_grasp: Callable[[float], Grasp], r_values) -> np.ndarray:
    """:attr:`~graspnb.model.stability.Stability.margin` [N/mm] for each r, in one batch.

    ``inf`` where a grasp is immobilised.
    """
    grasps = [make_grasp(float(v)) for v in np.ravel(r_values)]
    return assess_many(GraspArray.from_grasps(grasps), higher_order=False).margin
