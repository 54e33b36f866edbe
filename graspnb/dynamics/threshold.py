"""r* from simulated motion alone: where the slow mode's eigenvalue crosses zero.

One search for every model kind (:mod:`graspnb.dynamics.simulation`,
:mod:`graspnb.dynamics.collision`, :mod:`graspnb.dynamics.sticking`). It must not use
the static verdict it checks (an import contract keeps it so), so it is its own search:
secant steps on the simulated eigenvalue, not :mod:`graspnb.model.search`.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import numbers
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .. import _validate
from ..errors import NoAnswer
from .base import (
    Model,
    NotConverged,
    RecordTooShort,
    RunTooLong,
    SimulationError,
    ThresholdOutsideBracket,
)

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
        :math:`\lambda(r)` (for a search that ended within the noise, see
        :func:`simulated_threshold`). Never above the ``max_uncertainty`` asked for.
    steps : int
        Steps simulated in all.
    seconds : float
        Wall time.
    evaluations : list of (float, float, float)
        ``(r [mm], lambda [1/ms²], noise [1/ms²])`` in the order evaluated.
    bracket : (float, float) or None  [mm]
        Where :func:`scanned_threshold`'s scan found the change of sign.
    """

    r_star: float
    relation: str
    uncertainty: float
    steps: int
    seconds: float
    evaluations: list = field(default_factory=list)
    bracket: tuple | None = None


def simulated_threshold(make_model: Callable[[float], Model], bracket=(-100.0, 100.0),
                        xtol: float = 1e-8, max_evaluations: int = 30,
                        max_uncertainty: float = 1e-6,
                        max_steps: float = MAX_STEPS) -> SimulatedThreshold:
    r"""Find where the slow mode's eigenvalue crosses zero as r varies.

    Secant iteration kept inside a bracket that always holds the crossing;
    secant steps, not one interpolation, because :math:`\lambda(r)` is curved
    (the sliders' inertia moves with r). It stops when a step is shorter than
    ``xtol`` or when the eigenvalue is within twice its noise of zero, where
    further steps would only follow the noise. If it stops so and the last
    secant leaves the bracket (its two points both noise), r* is the last point,
    uncertain by its noise band over the slope where the eigenvalue is resolved,
    unless the bracket's midpoint is more certain.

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
        bisected = not lo < r_new < hi
        if bisected:
            r_new = 0.5 * (lo + hi)
        moved = abs(r_new - r)
        in_noise = abs(f_b) <= 2.0 * n_b
        if len(history) > 2 and (moved < xtol or in_noise):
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
    if bisected and in_noise:  # the secant of two noisy points: the last one instead?
        at_last = _noise_band(history, r_a, r_b, f_b, n_b)
        if at_last < uncertainty:
            r_new, uncertainty = r_b, at_last
    if not uncertainty <= max_uncertainty:
        raise RecordTooShort(
            f"r* = {r_new:.10g} mm is uncertain by {uncertainty:.2g} mm, more than "
            f"max_uncertainty = {max_uncertainty:g} mm: the slow mode's eigenvalue is known "
            f"only to +-{n_b:.2g} 1/ms^2 near r*; the record is too short (or coarse) to "
            "resolve it; use more steps")
    return SimulatedThreshold(float(r_new), relation, float(uncertainty), steps,
                              time.perf_counter() - start, history)


def _noise_band(history, r_a, r_b, f_b, n_b) -> float:
    """How far r* may be from r_b, the last point, when the search stopped within the noise.

    The last two eigenvalues are then both noise, so their secant (and the bisection that
    replaced it) says nothing of r*; but the last one is zero within its noise, so r_b is
    an estimate, known to that noise band over the slope of lambda where it is resolved
    (the two resolved evaluations nearest r_b).
    """
    resolved = sorted(((abs(r - r_b), r, f) for r, f, noise in history if abs(f) > 3.0 * noise))
    (_, r_1, f_1), (_, r_2, f_2) = resolved[:2]  # the bracket's ends are always resolved
    slope = abs((f_1 - f_2) / (r_1 - r_2)) if r_1 != r_2 else 0.0
    return max(abs(r_b - r_a), (abs(f_b) + n_b) / slope if slope > 0 else math.inf)


def resolved_threshold(make_model: Callable[[float], Model], bracket, resolution: float,
                       max_evaluations: int = 12, max_uncertainty: float = 1e-2,
                       max_steps: float = MAX_STEPS) -> SimulatedThreshold:
    r"""r* from eigenvalues that the records resolve: never evaluated at r* itself.

    A record of fixed length T resolves a slow mode only if it turns by about a radian
    in T: near r*, :math:`|\lambda| \lesssim (1/T)^2`, the fit cannot pair the slow
    poles and may report the next mode instead (a silent error). So each new point is
    placed beside the secant's root, where the predicted :math:`|\lambda|` is four times
    ``resolution``, on the side that shrinks the bracket most; once the bracket's
    ends are that close, r* is the zero of the cubic through two points on each side of the
    root known to ``QUALITY`` of their eigenvalue (sought farther out if need be). A point
    the records do not resolve, or whose eigenvalue is well outside the range of the
    bracket's ends (:math:`\lambda(r)` is monotonic there, or flat where another mode is
    the slowest: a misidentified mode), counts for nothing, and the next one goes farther
    from the root. Without a bracket, see :func:`scanned_threshold`.

    Parameters
    ----------
    make_model : callable
        ``r [mm] -> model`` as for :func:`simulated_threshold`.
    bracket : (float, float)  [mm]
    resolution : float  [1/ms²]
        The smallest :math:`|\lambda|` the records resolve (``model.resolution`` for
        :class:`~graspnb.dynamics.spatial.SpatialModel`).
    max_evaluations : int
        At most this many eigenvalues, the bracket's ends included.
    max_uncertainty : float  [mm]
    max_steps : float

    Returns
    -------
    SimulatedThreshold
        ``r_star``: the zero of the cubic through the two points nearest the root on each
        side whose noise is at most ``QUALITY`` of their lambda (sought beyond the ends
        where there are not). ``uncertainty`` [mm]: the larger of what their noise moves it
        and the distance to the zero of the parabola through the three nearest.

    Raises
    ------
    RunTooLong, ThresholdOutsideBracket, RecordTooShort, NotConverged
        As :func:`simulated_threshold`; RecordTooShort also for a misidentified mode.
    """
    if not callable(make_model):
        raise ValueError(f"make_model must be a callable r -> model, got {make_model!r}")
    lo, hi = _validate.bracket(bracket)
    resolution = _validate.real(resolution, "resolution", minimum=0.0, strict=True)
    max_uncertainty = _validate.real(max_uncertainty, "max_uncertainty", minimum=0.0,
                                     strict=True, allow_inf=True)
    _validate.count(max_evaluations, "max_evaluations", minimum=3)
    max_steps = _validate.real(max_steps, "max_steps", minimum=0.0, strict=True, allow_inf=True)
    lam = _Evaluations(make_model, lo, max_evaluations, max_steps)
    (f_lo, n_lo), (f_hi, n_hi) = lam(lo), lam(hi)
    for r, f, noise in ((lo, f_lo, n_lo), (hi, f_hi, n_hi)):
        if not abs(f) > max(3.0 * noise, resolution):
            raise RecordTooShort(f"at r = {r:g} mm (an end of the bracket) the eigenvalue "
                                 f"{f:.3g} 1/ms^2 is not resolved (noise {noise:.2g}, "
                                 f"resolution {resolution:.2g}): move the end away from r*")
    if np.sign(f_lo) == np.sign(f_hi):
        raise ThresholdOutsideBracket(
            f"the simulated eigenvalue has the same sign at both ends of bracket {(lo, hi)} "
            f"({f_lo:.3g}, {f_hi:.3g} 1/ms^2): r* is outside it; give a bracket around r*")
    return _refine(lam, (lo, f_lo, n_lo), (hi, f_hi, n_hi), resolution, max_evaluations - 2,
                   max_uncertainty)


class _Evaluations:
    """The simulated eigenvalue at r, counted: steps, history, the budget checked up front."""

    def __init__(self, make_model, first_r, evaluations, max_steps):
        self.make_model, self.start = make_model, time.perf_counter()
        self.first = make_model(first_r)
        self.steps, self.history = 0, []
        budget = 2.0 * self.first.settings.steps * evaluations
        rate = getattr(self.first, "steps_per_second", STEPS_PER_SECOND)
        if budget > max_steps:
            raise RunTooLong(f"the search could take {budget:.3g} steps, about "
                             f"{budget / rate:.3g} s, more than max_steps = {max_steps:.3g}")

    def __call__(self, r):
        model, self.first = (self.first, None) if self.first is not None else (
            self.make_model(r), None)
        try:
            found = model.slow_mode_estimate()
        except RecordTooShort:
            self.history.append((r, math.nan, math.nan))
            raise
        self.steps += found.steps
        self.history.append((r, found.eigenvalue, found.noise))
        return found.eigenvalue, found.noise


def _refine(lam, low, high, resolution, max_evaluations, max_uncertainty,
            ) -> SimulatedThreshold:
    r"""The bracket (r, lambda, noise) at both ends closed beside the root, then the cubic.

    Only resolved points count (:math:`|\lambda|` above the resolution and three times its
    noise): one that is not, too near the root for the records, is placed again farther
    from it.
    """
    (lo, f_lo, _), (hi, f_hi, _) = low, high
    relation = ">" if f_hi > 0 else "<"
    evaluations = 0

    def evaluate(r):
        nonlocal evaluations
        if evaluations >= max_evaluations:
            raise NotConverged(f"the bracket ({lo:.8g}, {hi:.8g}) mm did not close in "
                               f"{max_evaluations} evaluations inside it")
        evaluations += 1
        try:
            f, noise = lam(r)
        except RecordTooShort:  # no slow mode paired there
            return math.nan, False
        return f, abs(f) > max(resolution, 3.0 * noise)

    # Where the points go: |lambda| about this many resolutions. Nearer the root a point's
    # error grows fast (the slow mode turns too little in the record): at 2 resolutions it
    # was up to 1e-2 of lambda, at 8 3e-5 (measured).
    reach = 4.0
    rejected = set()
    while True:
        slope = (f_hi - f_lo) / (hi - lo)
        root = lo - f_lo / slope
        offset = reach * resolution / abs(slope)
        if hi - lo <= 1.5 * offset:
            break
        # lambda(r) is curved: far from r* the line's root may be off by a tenth (a point
        # that was not resolved moves the next one farther from it, both ways).
        offset = max(offset, 0.025 * reach * (hi - lo))
        # Beside the root, inside the bracket, on the side of the farther end.
        r = root - offset if root - lo > hi - root else root + offset
        r = min(max(r, lo + 0.25 * offset), hi - 0.25 * offset)
        f, resolved = evaluate(r)
        # The smallest eigenvalue may stay flat beyond an end (another mode is the slowest
        # there): only a value well outside the ends' range is another mode taken for it,
        # which counts for nothing, as a point not resolved (and the next goes farther out).
        slack = 1e-2 * abs(f_hi - f_lo)
        if resolved and not min(f_lo, f_hi) - slack < f < max(f_lo, f_hi) + slack:
            rejected.add(r)
            resolved = False
        if not resolved:
            reach *= 1.5
            continue
        if np.sign(f) == np.sign(f_lo):
            lo, f_lo = r, f
        else:
            hi, f_hi = r, f
    line = lo - f_lo * (hi - lo) / (f_hi - f_lo)

    def sharp(r, f, noise):  # resolved, and known to QUALITY of itself
        return (math.isfinite(f) and abs(f) > max(resolution, 3.0 * noise)
                and noise <= QUALITY * abs(f) and r not in rejected)

    # The cubic needs two sharp points on each side of the root: beyond an end, at twice,
    # four, eight times its distance from the root until there are (near the root a
    # diverging mode's record is the noisier, its decaying pole fading).
    for end, f_end in ((lo, f_lo), (hi, f_hi)):
        def side(p, end=end):
            return (p[0] - line) / (end - line) > 0

        have = sum(1 for p in lam.history if sharp(*p) and side(p)
                   and (p[0] - line) / (end - line) <= 20.0)
        times = 2.0
        while have < 2 and times <= 16.0:
            far = line + times * (end - line)
            times *= 2.0
            f, resolved = evaluate(far)
            if not resolved:
                continue
            if np.sign(f) != np.sign(f_end):
                raise RecordTooShort(
                    f"at r = {far:.8g} mm, beyond the bracket's end {end:.8g} mm, the "
                    f"eigenvalue {f:.4g} 1/ms^2 has not the end's sign ({f_end:.4g}): the fit "
                    "took another mode for the slow one; use longer records")
            have += sharp(*lam.history[-1])
    # lambda(r) is curved across the last bracket (its ends stand 4 x resolution off zero):
    # r* is the zero of the cubic through two sharp points on each side of the root.
    r_star, uncertainty = _interpolated_root([p for p in lam.history if sharp(*p)], lo, hi,
                                             line)
    if not uncertainty <= max_uncertainty:
        raise RecordTooShort(f"r* = {r_star:.10g} mm is uncertain by {uncertainty:.2g} mm, more "
                             f"than max_uncertainty = {max_uncertainty:g} mm")
    return SimulatedThreshold(float(r_star), relation, float(uncertainty), lam.steps,
                              time.perf_counter() - lam.start, lam.history)


#: The noise of a point whose record was cut short (it reports none), relative to lambda.
NOISE_FLOOR = 1e-3
#: A point r* is interpolated from has a noise at most this share of its lambda.
QUALITY = 1e-3


def _interpolated_root(points, lo, hi, line) -> tuple[float, float]:
    """r* from resolved ``(r, lambda, noise)`` points about the root, and its uncertainty.

    The cubic through the two nearest points on each side of ``line`` (the nearest others
    where a side has fewer; the parabola, the line with fewer points): its zero in
    (lo, hi) nearest ``line``, uncertain by the larger of what the points' noise moves
    it (``NOISE_FLOOR`` of lambda for a record cut short, which reports none) and the
    distance to the zero of the parabola through the three nearest of them. Not a fit
    weighted by the noise: the halves' spread misjudges a point's error by a factor of
    up to 20 either way, and the weights then pull the zero towards one side.
    """
    points = sorted(points, key=lambda p: abs(p[0] - line))
    below = [p for p in points if p[0] < line][:2]
    above = [p for p in points if p[0] >= line][:2]
    pick = below + above
    pick += [p for p in points if p not in pick][:4 - len(pick)]
    pick = np.array(sorted(pick, key=lambda p: abs(p[0] - line)))
    x, f = pick[:, 0] - line, pick[:, 1]
    sigma = np.where(pick[:, 2] > 0, pick[:, 2], NOISE_FLOOR * np.abs(f))

    def zero(k):
        coefficients = np.polyfit(x[:k], f[:k], k - 1)
        zeros = np.roots(coefficients)
        zeros = zeros[np.isreal(zeros)].real
        inside = zeros[(zeros > lo - line) & (zeros < hi - line)]
        return (float(inside[np.argmin(np.abs(inside))]), coefficients) if inside.size else (
            None, coefficients)

    root, coefficients = zero(len(x))
    if root is None:
        return line, abs(hi - lo)
    # Each point's weight in the polynomial's value at the zero (its Lagrange basis).
    basis = [np.prod([(root - x[j]) / (x[i] - x[j]) for j in range(len(x)) if j != i])
             for i in range(len(x))]
    derivative = abs(np.polyval(np.polyder(coefficients), root))
    noise = math.sqrt(sum((b * e) ** 2 for b, e in zip(basis, sigma, strict=True)))
    noise = noise / derivative if derivative else math.inf
    lower = zero(len(x) - 1)[0] if len(x) > 2 else None
    shift = abs(root - lower) if lower is not None else abs(root)
    return line + root, max(noise, shift)


class SeveralThresholds(SimulationError, NoAnswer):
    """The scan found more than one change of sign of the slow mode's eigenvalue."""


def scanned_threshold(make_model: Callable[[float], Model], grid, resolution: float | None = None,
                      max_evaluations: int = 12, max_uncertainty: float = 1e-2,
                      max_steps: float = MAX_STEPS) -> SimulatedThreshold:
    r"""r* without a bracket: a scan over ``grid``, then :func:`resolved_threshold`'s closing.

    Blind: nothing but the simulated eigenvalue places the bracket. The eigenvalue is
    evaluated at every point of ``grid`` (a coarse grid over a range the caller derives
    from the geometry alone, such as tip radii from a fiftieth to five times the
    grasp's size); a point counts where it is resolved, :math:`|\lambda|` above both
    ``resolution`` and three times its noise (a record cut short by a growing mode is
    resolved). Between the two neighbouring resolved points of opposite sign the
    bracket is closed beside the secant's root and r* taken from the parabola, as in
    :func:`resolved_threshold` (the scan's points count as the parabola's third).

    Parameters
    ----------
    make_model : callable
        ``r -> model`` as for :func:`simulated_threshold`.
    grid : array_like, shape (n,)
        At least 3 increasing values of the parameter (any unit; the messages say mm).
    resolution : float, optional  [1/ms²]
        Default: ``resolution`` of the model at ``grid[0]``.
    max_evaluations : int
        Evaluations after the scan (closing the bracket).
    max_uncertainty, max_steps : float
        As for :func:`resolved_threshold`; ``max_steps`` counts the scan too.

    Returns
    -------
    SimulatedThreshold
        ``evaluations`` starts with the scan's points (``nan`` where the fit found no
        slow mode), ``bracket`` is the scan's.

    Raises
    ------
    ThresholdOutsideBracket
        If the resolved eigenvalues never change sign over the grid.
    SeveralThresholds
        If they change sign more than once (the message lists the brackets; scan each).
    RecordTooShort
        If fewer than two points are resolved, or as :func:`resolved_threshold`.
    RunTooLong, NotConverged
        As :func:`resolved_threshold`.
    """
    if not callable(make_model):
        raise ValueError(f"make_model must be a callable r -> model, got {make_model!r}")
    r_grid = _validate.real_array(grid, "grid")
    if r_grid.ndim != 1 or r_grid.size < 3 or not np.all(np.isfinite(r_grid)) or not np.all(
            np.diff(r_grid) > 0):
        raise ValueError(f"grid must be at least 3 finite increasing values, got {grid!r}")
    _validate.count(max_evaluations, "max_evaluations", minimum=3)
    max_uncertainty = _validate.real(max_uncertainty, "max_uncertainty", minimum=0.0,
                                     strict=True, allow_inf=True)
    max_steps = _validate.real(max_steps, "max_steps", minimum=0.0, strict=True, allow_inf=True)
    lam = _Evaluations(make_model, float(r_grid[0]), r_grid.size + max_evaluations, max_steps)
    if resolution is None:
        resolution = lam.first.resolution
    resolution = _validate.real(resolution, "resolution", minimum=0.0, strict=True)
    resolved = []
    for r in r_grid:
        try:
            f, noise = lam(float(r))
        except RecordTooShort:
            continue  # no slow mode paired here: unresolved
        if abs(f) > max(3.0 * noise, resolution):
            resolved.append((float(r), f, noise))
    if len(resolved) < 2:
        raise RecordTooShort(f"the slow mode is resolved at {len(resolved)} of the {r_grid.size} "
                             f"points of the scan over ({r_grid[0]:g}, {r_grid[-1]:g}) "
                             f"(resolution {resolution:.2g} 1/ms^2): use longer records")
    changes = [(a, b) for a, b in itertools.pairwise(resolved) if np.sign(a[1]) != np.sign(b[1])]
    if not changes:
        raise ThresholdOutsideBracket(
            f"the simulated eigenvalue keeps its sign ({'+' if resolved[0][1] > 0 else '-'}) "
            f"over the scan ({r_grid[0]:g}, {r_grid[-1]:g}) mm at all {len(resolved)} points "
            "where it is resolved: no threshold there")
    if len(changes) > 1:
        raise SeveralThresholds(
            f"the simulated eigenvalue changes sign {len(changes)} times over the scan, in "
            + ", ".join(f"({a[0]:.6g}, {b[0]:.6g})" for a, b in changes)
            + " mm: scan each of them alone")
    low, high = changes[0]
    found = _refine(lam, low, high, resolution, max_evaluations, max_uncertainty)
    return dataclasses.replace(found, bracket=(low[0], high[0]))
