"""r* from simulated motion alone: where the slow mode's eigenvalue crosses zero.

One search for every model kind (:mod:`graspnb.dynamics.simulation`,
:mod:`graspnb.dynamics.collision`, :mod:`graspnb.dynamics.sticking`). It must not use
the static verdict it checks (an import contract keeps it so), so it is its own search:
secant steps on the simulated eigenvalue, not :mod:`graspnb.model.search`.
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .. import _validate
from .base import Model, NotConverged, RecordTooShort, RunTooLong, ThresholdOutsideBracket

#: Steps a simulated threshold may take in all (about 150,000 steps/s here: some minutes).
MAX_STEPS = 3e7
#: Steps per second of one simulation on this project's machine, for the estimate.
STEPS_PER_SECOND = 1.5e5



@dataclass(frozen=True)
class SimulatedThreshold:
    r"""r* found from simulated motion: stable for ``r <relation> r_star``.

    Attributes
    ----------
    r_star : float  [mm]
    relation : {'>', '<'}
    uncertainty : float  [mm]
        How far r* may be off: the larger of the last secant step and the
        eigenvalue's noise at the last r divided by the slope of
        :math:`\lambda(r)`. Never above the ``max_uncertainty`` asked for.
    steps : int
        Steps simulated in all.
    seconds : float
        Wall time.
    evaluations : list of (float, float, float)
        ``(r [mm], lambda [1/ms²], noise [1/ms²])`` in the order evaluated.
    """

    r_star: float
    relation: str
    uncertainty: float
    steps: int
    seconds: float
    evaluations: list = field(default_factory=list)


def simulated_threshold(make_model: Callable[[float], Model], bracket=(-100.0, 100.0),
                        xtol: float = 1e-8, max_evaluations: int = 30,
                        max_uncertainty: float = 1e-6,
                        max_steps: float = MAX_STEPS) -> SimulatedThreshold:
    r"""Find where the slow mode's eigenvalue crosses zero as r varies.

    Secant iteration kept inside a bracket that always holds the crossing;
    secant steps, not one interpolation, because :math:`\lambda(r)` is curved
    (the sliders' inertia moves with r). It stops when a step is shorter than
    ``xtol`` or when the eigenvalue is within twice its noise of zero, where
    further steps would only follow the noise.

    Parameters
    ----------
    make_model : callable
        ``r [mm] -> model``: a ConstraintModel, ForceModel, ... or a
        :class:`~graspnb.dynamics.spatial.SpatialModel` (anything with ``settings``
        holding ``steps``, ``time_step`` and ``settle``, and ``slow_mode_estimate()``);
        r may be any parameter, in any unit (the messages say mm).
    bracket : (float, float)  [mm]
        Must hold exactly one change of sign of the eigenvalue.
    xtol : float  [mm]
        Stop when a secant step moves r* by less than this; > 0.
    max_evaluations : int
        At most this many eigenvalues (two records each), the bracket's ends
        included; at least 3.
    max_uncertainty : float  [mm]
        Refuse a result less certain than this (``inf`` accepts any).
    max_steps : float
        Refuse, before anything runs, a search whose ``max_evaluations`` would take
        more steps than this (two records of ``settings.steps`` each).

    Raises
    ------
    RunTooLong
        If the search could take more than ``max_steps`` steps.
    ThresholdOutsideBracket
        If the eigenvalue has the same sign at both ends of ``bracket``.
    RecordTooShort
        If an eigenvalue at an end of the bracket is not above its own noise,
        or if the noise leaves r* less certain than ``max_uncertainty``.
    NotConverged
        If ``max_evaluations`` run out first.
    StepTooLarge
        From the models, if the time step is too large for the stiffness.
    """
    if not callable(make_model):
        raise ValueError(f"make_model must be a callable r -> model, got {make_model!r}")
    lo, hi = _validate.bracket(bracket)
    xtol = _validate.real(xtol, "xtol", minimum=0.0, strict=True)
    max_uncertainty = _validate.real(max_uncertainty, "max_uncertainty", minimum=0.0,
                                     strict=True, allow_inf=True)
    if (isinstance(max_evaluations, (bool, np.bool_))
            or not isinstance(max_evaluations, numbers.Integral) or max_evaluations < 3):
        raise ValueError("max_evaluations must be an integer >= 3 (both ends of the bracket "
                         f"and at least one step), got {max_evaluations!r}")
    max_steps = _validate.real(max_steps, "max_steps", minimum=0.0, strict=True, allow_inf=True)
    start = time.perf_counter()
    steps, settings = 0, None
    history = []
    first = make_model(lo)
    budget = 2.0 * first.settings.steps * max_evaluations
    # A model may say how fast it runs (MuJoCo's do); pymunk's run at STEPS_PER_SECOND.
    rate = getattr(first, "steps_per_second", STEPS_PER_SECOND)
    if budget > max_steps:
        raise RunTooLong(
            f"the search could take {budget:.3g} steps ({max_evaluations} evaluations of two "
            f"records of {first.settings.steps} steps of {first.settings.time_step:g} ms), "
            f"about {budget / rate:.3g} s, more than max_steps = {max_steps:.3g}; "
            "use a larger time step or a shorter record")

    def lam(r):
        nonlocal steps, settings
        model = make_model(r)
        settings = model.settings
        found = model.slow_mode_estimate()
        steps += found.steps
        history.append((r, found.eigenvalue, found.noise))
        return found.eigenvalue, found.noise

    (f_lo, n_lo), (f_hi, n_hi) = lam(lo), lam(hi)
    for r, f, noise in ((lo, f_lo, n_lo), (hi, f_hi, n_hi)):
        if not abs(f) > 3.0 * noise:
            raise RecordTooShort(
                f"at r = {r:g} mm (an end of the bracket) the slow mode's eigenvalue "
                f"{f:.3g} 1/ms^2 is not above its own noise ({noise:.2g}): the record is too "
                "short (or coarse) to resolve the slow mode; use more steps, or move the "
                "bracket's end away from r*")
    if np.sign(f_lo) == np.sign(f_hi):
        raise ThresholdOutsideBracket(
            f"the simulated eigenvalue has the same sign at both ends of bracket {(lo, hi)} "
            f"({f_lo:.3g}, {f_hi:.3g} 1/ms^2): r* is outside it; give a bracket around r*")
    relation = ">" if f_hi > 0 else "<"
    # Secant steps from the two latest points, kept inside the bracket (bisect otherwise).
    (r_a, f_a), (r_b, f_b, n_b) = (lo, f_lo), (hi, f_hi, n_hi)
    r = 0.5 * (lo + hi)
    while True:
        r_new = r_b - f_b * (r_b - r_a) / (f_b - f_a) if f_b != f_a else 0.5 * (lo + hi)
        if not lo < r_new < hi:
            r_new = 0.5 * (lo + hi)
        moved = abs(r_new - r)
        if len(history) > 2 and (moved < xtol or abs(f_b) <= 2.0 * n_b):
            break
        if len(history) >= max_evaluations:
            window = (settings.steps - round(settings.settle / settings.time_step)) * \
                settings.time_step
            raise NotConverged(
                f"r* did not converge in {max_evaluations} evaluations (max_evaluations): the "
                f"last step moved it by {moved:.3g} mm > xtol = {xtol:g} mm; last r* estimate "
                f"{r_new:.10g} mm. Records too short to resolve the slow mode do this too "
                f"(these fit {window:g} ms each, after settle)")
        r = r_new
        f, noise = lam(r)
        if np.sign(f) == np.sign(f_lo):
            lo, f_lo = r, f
        else:
            hi, f_hi = r, f
        (r_a, f_a), (r_b, f_b, n_b) = (r_b, f_b), (r, f, noise)
    slope = abs((f_b - f_a) / (r_b - r_a))
    uncertainty = max(moved, n_b / slope if slope > 0 else math.inf)
    if not uncertainty <= max_uncertainty:
        raise RecordTooShort(
            f"r* = {r_new:.10g} mm is uncertain by {uncertainty:.2g} mm, more than "
            f"max_uncertainty = {max_uncertainty:g} mm: the slow mode's eigenvalue is known "
            f"only to +-{n_b:.2g} 1/ms^2 near r*; the record is too short (or coarse) to "
            "resolve it; use more steps")
    return SimulatedThreshold(float(r_new), relation, float(uncertainty), steps,
                              time.perf_counter() - start, history)
