r"""Where the verdict changes along one parameter: the stable set, as intervals.

One search serves every question of the form "for which values of this parameter is
the grasp stable?": the critical distance r* of the paper, a grasp file's
``--critical contact.N.FIELD``, the tip-radius maps, and a preload scale. The caller
describes a one-parameter family of grasps by a function that returns the verdicts
for a batch of parameter values (:class:`Evaluation`); this module

1. samples the range on a grid that covers every scale (even steps, even ratios of a
   length that the caller gives, and, for an infinite range, even steps of
   :math:`\arctan(x/\ell)`), in one batch;
2. refines every place where the code of the verdict changes (stable, unstable,
   undecided, or outside the model) by bisection on the ordered floats, all of
   them at once, one batch per round, so that a range of any width and an
   infinite end cost the same few rounds;
3. returns the whole partition of the range (:class:`StableSet`): the stable
   intervals, the unstable ones, the values outside the model, the undecided
   bands, and every change between stable and unstable with an uncertainty
   that covers rounding (the band where rounding leaves the verdict marginal,
   the bisection's last interval, and an estimate from the verdict's own
   rounding bound and slope).

The verdict-to-code mapping (:func:`verdict_codes`) lives here and nowhere else.
Two changes closer together than the grid's step can be missed; the grid is
dense (several hundred points per decade of scale where it matters), and the
step is part of the result (``StableSet.grid_step``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .. import _validate
from ..errors import NoAnswer

#: Codes of a verdict along a search.
STABLE, UNSTABLE, UNDECIDED, EXCLUDED = 1, -1, 0, 2
_KIND = {STABLE: "stable", UNSTABLE: "unstable", UNDECIDED: "undecided", EXCLUDED: "excluded"}
_EPS = np.finfo(float).eps


def verdict_codes(status) -> np.ndarray:
    """Codes of verdicts: +1 stable (:data:`graspnb.model.stability.STABLE_STATUSES`: stable,
    immobilised, stable at fourth order), -1 unstable, 0 marginal, undetermined or neutral
    (symmetry): a motion nothing resists is neither side of a threshold.

    Parameters
    ----------
    status : array_like of str
        ``StabilityArray.status`` values.

    Returns
    -------
    numpy.ndarray of int, same shape
    """
    status = np.asarray(status)
    out = np.zeros(status.shape, dtype=int)
    out[np.isin(status, ("stable", "immobilised", "stable at fourth order"))] = STABLE
    out[status == "unstable"] = UNSTABLE
    return out


@dataclass(frozen=True, eq=False)
class Evaluation:
    """Verdicts of a family at a batch of parameter values, as the search needs them.

    Attributes
    ----------
    code : numpy.ndarray of int
        ``STABLE``, ``UNSTABLE``, ``UNDECIDED`` or ``EXCLUDED``.
    statistic : numpy.ndarray
        The dimensionless number whose sign decides the verdict
        (``StabilityArray.relative_margin``), ``nan``
        where there is none (excluded, immobilised).
    tolerance : numpy.ndarray
        Its rounding bound.
    """

    code: np.ndarray
    statistic: np.ndarray
    tolerance: np.ndarray

    @classmethod
    def from_verdicts(cls, verdicts, valid=None, shape=None) -> Evaluation:
        """From a :class:`~graspnb.model.stability.StabilityArray` of the ``valid`` points.

        Parameters
        ----------
        verdicts : StabilityArray or None
            One verdict per True entry of ``valid`` (None if there is none).
        valid : numpy.ndarray of bool, optional
            Which points are inside the model (default: all).
        shape : tuple, optional
            Shape of the result (default: that of ``valid``, else ``(len(verdicts),)``).
        """
        if valid is None:
            valid = np.ones(len(verdicts), dtype=bool)
        valid = np.asarray(valid, dtype=bool)
        shape = valid.shape if shape is None else shape
        code = np.full(valid.shape, EXCLUDED, dtype=int)
        statistic = np.full(valid.shape, np.nan)
        tolerance = np.full(valid.shape, np.nan)
        if valid.any():
            code[valid] = verdict_codes(verdicts.status)
            with np.errstate(invalid="ignore"):
                finite = np.isfinite(verdicts.relative_margin)
            statistic[valid] = np.where(finite, verdicts.relative_margin, np.nan)
            tolerance[valid] = np.where(finite, verdicts.tolerance, np.nan)
        return cls(code.reshape(shape), statistic.reshape(shape), tolerance.reshape(shape))


@dataclass(frozen=True)
class Change:
    """A value at which the verdict changes between stable and unstable.

    Attributes
    ----------
    value : float
        Where it changes, in the parameter's unit.
    uncertainty : float
        Half-width of an interval around ``value`` that holds the change to
        rounding: the band where the verdict is marginal, the bisection's last
        interval, and the rounding bound of the verdict divided by its slope,
        whichever is largest (or half the excluded set the change passes through).
    stable_above : bool
        The grasp is stable just above ``value``.
    through : str
        ``'verdict'`` (the verdict itself changes there), ``'excluded'`` (the two
        sides are separated by values outside the model, such as a radius of 0),
        or ``'undecided'`` (by a band of undetermined verdicts wider than rounding).
    """

    value: float
    uncertainty: float
    stable_above: bool
    through: str = "verdict"

    @property
    def relation(self) -> str:
        """``'>'`` when stable above ``value``, ``'<'`` when below."""
        return ">" if self.stable_above else "<"

    @property
    def r_star(self) -> float:
        """``value`` under the paper's name for a critical distance [mm]."""
        return self.value

    def __str__(self):
        return f"r {self.relation} {self.value:.12g}"


#: The name of a single change in the paper's terms: stable for ``r <relation> r_star``.
Threshold = Change


@dataclass(frozen=True)
class Interval:
    """Part of the searched range with one kind of verdict.

    ``low_end`` and ``high_end`` say what bounds it: ``'bracket'`` (the end of the
    range searched), ``'change'`` (a change of verdict), ``'excluded'`` (values
    outside the model begin there), ``'undecided'`` (undecided verdicts begin), or
    ``'stable'``/``'unstable'`` (the other verdict begins, for excluded and
    undecided intervals).
    """

    low: float
    high: float
    low_end: str
    high_end: str

    def as_list(self) -> list:
        return [self.low, self.high]


class NoSingleChange(NoAnswer):
    """The verdict does not change exactly once in the range searched."""


@dataclass(frozen=True)
class StableSet:
    """Verdicts over a range of one parameter: where the grasp is stable, and where not.

    Attributes
    ----------
    bracket : (float, float)
        The range searched (ends may be infinite).
    stable, unstable, excluded, undecided : tuple of Interval
        Ascending. ``excluded`` holds values outside the model (a single excluded
        value such as a radius of 0 is an interval of zero length).
    changes : tuple of Change
        Every change between stable and unstable, ascending.
    grid_step : float
        The largest relative step of the sampling grid between two values of the
        same sign and scale: changes closer than this can be missed.
    evaluations : int
        Verdicts computed.
    """

    bracket: tuple
    stable: tuple
    unstable: tuple
    excluded: tuple
    undecided: tuple
    changes: tuple
    grid_step: float
    evaluations: int

    @property
    def verdict(self) -> str:
        """``'stable'``, ``'unstable'``, ``'undecided'`` when all valid values share it,
        ``'mixed'`` otherwise, ``'excluded'`` when no value is valid."""
        kinds = [name for name, parts in (("stable", self.stable), ("unstable", self.unstable),
                                          ("undecided", self.undecided)) if parts]
        return kinds[0] if len(kinds) == 1 else ("excluded" if not kinds else "mixed")

    def single(self, what: str = "the parameter", unit: str = "") -> Change:
        """The one change of verdict; :class:`NoSingleChange` (with a message that says
        what the range holds) if there is none or more than one."""
        if len(self.changes) == 1:
            return self.changes[0]
        raise NoSingleChange(self.describe(what, unit))

    def describe(self, what: str = "x", unit: str = "", digits: int = 10) -> str:
        """One sentence: the range searched, where the grasp is stable, what else it holds.

        An end of an interval at the end of the range is left out (the range is
        stated); an end at values outside the model, or at a change, is given. For
        exactly one change, its uncertainty follows in brackets.
        """
        u = f" {unit}" if unit else ""
        lo, hi = self.bracket
        span = f"{what} from {_num(lo, digits)} to {_num(hi, digits)}{u}"
        excluded = ""
        if self.excluded:
            parts = ", ".join(_interval_text(i, what, digits, self.bracket)
                              for i in self.excluded)
            excluded = f"; outside the model: {parts}"
        if not self.changes:
            verdict = self.verdict
            if verdict == "excluded":
                return f"{span}: no value is inside the model"
            if verdict == "mixed":
                return (f"{span}: no change between stable and unstable; stable for "
                        f"{_list(self.stable, what, digits, self.bracket)}, undecided for "
                        f"{_list(self.undecided, what, digits, self.bracket)}{excluded}")
            scope = "every valid value" if self.excluded else "every value"
            return f"{span}: {verdict} for {scope} (no change){excluded}"
        stable = _list(self.stable, what, digits, self.bracket)
        if len(self.changes) == 1:
            stable += f"{u} (+- {self.changes[0].uncertainty:.1e})"
        else:
            stable += u
        return f"{span}: stable for {stable}{excluded}"

    def as_dict(self, unit: str = "") -> dict:
        """The JSON form: ``stable_set``, ``excluded``, ``undecided`` (lists of
        ``[low, high]``), their ends, ``changes``, and for exactly one change
        ``value``, ``stable_when`` and ``uncertainty`` (None otherwise)."""
        one = self.changes[0] if len(self.changes) == 1 else None
        return {
            "unit": unit,
            "bracket": list(self.bracket),
            "stable_set": [i.as_list() for i in self.stable],
            "stable_set_ends": [[i.low_end, i.high_end] for i in self.stable],
            "excluded": [i.as_list() for i in self.excluded],
            "undecided": [i.as_list() for i in self.undecided],
            "changes": [{"value": c.value, "uncertainty": c.uncertainty,
                         "stable_side": "above" if c.stable_above else "below",
                         "through": c.through} for c in self.changes],
            "value": None if one is None else one.value,
            "stable_when": None if one is None else one.relation,
            "uncertainty": None if one is None else one.uncertainty,
            "grid_step": self.grid_step,
        }


def _num(x, digits=6):
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x + 0.0:.{digits}g}"


def _interval_text(interval, what, digits, bracket=(-math.inf, math.inf)):
    if interval.low == interval.high:
        return f"{what} = {_num(interval.low, digits)}"
    open_low = interval.low_end == "bracket" or (math.isinf(interval.low) and interval.low < 0)
    open_high = interval.high_end == "bracket" or interval.high == math.inf
    lo = "" if open_low else f"{_num(interval.low, digits)} < "
    hi = "" if open_high else f" < {_num(interval.high, digits)}"
    if not lo and hi:
        return f"{what}{hi}"
    if lo and not hi:
        return f"{what} > {_num(interval.low, digits)}"
    if not lo and not hi:
        return f"every {what}"
    return f"{lo}{what}{hi}"


def _list(intervals, what, digits, bracket=(-math.inf, math.inf)):
    return " and ".join(_interval_text(i, what, digits, bracket) for i in intervals) or \
        "no value"


# --- the grid -------------------------------------------------------------------------


def grid(bracket, scale: float = 1.0, special=(), samples: int = 401,
         per_decade: int = 8) -> np.ndarray:
    r"""Sample points of a range that resolve every scale, ascending.

    Parameters
    ----------
    bracket : (float, float)
        ``low < high``; either end may be infinite.
    scale : float
        The parameter's natural size (a length of the grasp for a radius or an
        offset, a stiffness for a stiffness); > 0.
    special : sequence of float
        Values always sampled (such as 0, where a radius is outside the model).
    samples : int
        Even steps over a finite range (and even steps of
        :math:`\arctan(x/\ell)` over an infinite one); >= 3.
    per_decade : int
        Even ratios per decade within 12 decades of ``scale``; one per decade beyond
        (below, only when the range is infinite).

    Returns
    -------
    numpy.ndarray
        The ends, the special values inside, even steps, and ``scale`` times
        :math:`\pm 10^{j/p}` for :math:`|j| \le 12 p` (p = ``per_decade``), and one per
        decade beyond, up to the largest float, wherever they fall inside.
    """
    lo, hi = bracket
    points = [np.array([lo, hi], dtype=float)]
    if math.isfinite(lo) and math.isfinite(hi):
        points.append(np.linspace(lo, hi, samples))
    else:
        t = np.linspace(-1.0, 1.0, samples)[1:-1] * (np.pi / 2)
        points.append(scale * np.tan(t))
    # Even ratios: 32 per decade from 1e-12 scale to 1e12 scale, 2 per decade beyond.
    near = math.log10(scale) + np.arange(-12 * per_decade, 12 * per_decade + 1) / per_decade
    # Beyond 12 decades of the scale, one ratio per decade: large ones when the range
    # reaches them, tiny ones only for an infinite range (every value of a radius, say).
    infinite = math.isinf(lo) or math.isinf(hi)
    far = [np.arange(13, 617)] + ([np.arange(-616, -12)] if infinite else [])
    exponents = np.concatenate([near, math.log10(scale) + np.concatenate(far)])
    ratios = 10.0 ** exponents[(exponents > -307.0) & (exponents < 308.0)]
    points += [ratios, -ratios, np.asarray(list(special), dtype=float)]
    x = np.unique(np.concatenate(points))
    return x[(x >= lo) & (x <= hi)]


def _grid_step(x) -> float:
    finite = x[np.isfinite(x) & (x != 0)]
    if finite.size < 2:
        return 1.0
    steps = np.diff(finite) / np.maximum(np.abs(finite[1:]), np.abs(finite[:-1]))
    same_sign = np.sign(finite[1:]) == np.sign(finite[:-1])
    return float(np.max(steps[same_sign])) if same_sign.any() else 1.0


# --- bisection on the ordered floats --------------------------------------------------

_MASK = np.int64(0x7FFFFFFFFFFFFFFF)


def _to_ordinal(x) -> np.ndarray:
    """Monotone map of floats (infinities included) to integers, adjacent floats adjacent."""
    bits = np.ascontiguousarray(x, dtype=float).view(np.int64)
    return np.where(bits < 0, -(bits & _MASK), bits)


def _from_ordinal(o) -> np.ndarray:
    o = np.ascontiguousarray(o, dtype=np.int64)
    magnitude = np.abs(o).view(float)
    return np.where(o < 0, -magnitude, magnitude)


def _interior(a, b, points):
    """``points`` values strictly between a and b (ordered floats), evenly in ordinal order."""
    oa, ob = _to_ordinal(a), _to_ordinal(b)
    k = np.arange(1, points + 1)
    fa, fb = oa.astype(float), ob.astype(float)
    # Ordinals reach 2**63, where a float has no integer resolution: near intervals are
    # split in integers, far ones (spanning more than 2**52 floats) in floats.
    small = (fb - fa) < 2.0**52
    width = np.where(small, ob - oa, 0)
    near = oa[:, None] + (width[:, None] * k) // (points + 1)
    far = np.clip(np.round(fa[:, None] + (k / (points + 1)) * (fb - fa)[:, None]),
                  fa[:, None], fb[:, None]).astype(np.int64)
    o = np.where(small[:, None], near, far)
    o = np.clip(o, (oa + 1)[:, None], np.maximum(ob - 1, oa + 1)[:, None])
    return _from_ordinal(o)


def _converged(a, b, scale, xtol):
    width = np.where(np.isfinite(a) & np.isfinite(b), b - a, np.inf)
    size = np.maximum(np.maximum(np.abs(np.where(np.isfinite(a), a, 0.0)),
                                 np.abs(np.where(np.isfinite(b), b, 0.0))), scale)
    adjacent = _to_ordinal(b) - _to_ordinal(a) <= 1
    return adjacent | (width <= xtol * size)


# --- the search -----------------------------------------------------------------------


def search(evaluate: Callable, bracket, *, rows: int | None = None, scale: float = 1.0,
           special=(), samples: int = 401, per_decade: int = 8, xtol: float = 1e-12,
           points: int = 15, max_rounds: int = 80, max_boundaries: int = 64):
    """The stable set of one or many one-parameter families of grasps over ``bracket``.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(index, x) -> Evaluation``: ``index`` (int array, shape (k,)) names
        the families (rows), ``x`` (shape (k, p)) the parameter values; every
        field of the result has the shape of ``x``. Each call is one batch.
    bracket : (float, float)
        The range, ``low < high``; an infinite end is allowed when the family
        accepts it (a radius of ``inf`` is a flat surface).
    rows : int, optional
        Number of families searched together (default: one, and one
        :class:`StableSet` is returned instead of a list).
    scale : float
        The parameter's natural size (> 0), for the grid and the stopping rule.
    special : sequence of float
        Values always sampled, such as 0 where a radius leaves the model.
    samples, per_decade : int
        Even steps (>= 3) and even ratios per decade (>= 1) of the grid, see :func:`grid`.
    xtol : float
        Relative length (of ``max(|x|, scale)``) at which a bisection stops (> 0).
    points : int
        Interior points per interval and round (>= 1).
    max_rounds, max_boundaries : int
        Bounds on the work: rounds of bisection, and boundaries per family.

    Returns
    -------
    StableSet or list of StableSet
    """
    if not callable(evaluate):
        raise ValueError("evaluate must be a callable (index, x) -> Evaluation")
    lo, hi = _validate.bracket(bracket, unit="the parameter's unit", infinite=True)
    scale = _validate.real(scale, "scale", minimum=0.0, strict=True)
    xtol = _validate.real(xtol, "xtol", minimum=0.0, strict=True)
    samples = _validate.count(samples, "samples", minimum=3)
    per_decade = _validate.count(per_decade, "per_decade", minimum=1)
    points = _validate.count(points, "points", minimum=1)
    many = rows is not None
    m = _validate.count(rows, "rows", minimum=1) if many else 1
    x = grid((lo, hi), scale, special, samples, per_decade)
    everyone = np.arange(m)
    first = _call(evaluate, everyone, np.broadcast_to(x, (m, x.size)))
    evaluations = m * x.size

    # Each place where the code changes between neighbours of the grid is refined in two
    # phases: from the left, where the old code ends (a1, b1); then, if the code found at
    # b1 is not the new one, from the right, where the new code starts (a2, b2). What lies
    # between b1 and a2 is one run: of one code if both ends agree, else undecided (a band
    # where rounding mixes the verdicts). Two bisections per place, whatever the noise.
    gaps = []
    for i in range(m):
        c = first.code[i]
        cut = np.flatnonzero(c[1:] != c[:-1])
        if cut.size > max_boundaries:
            raise ValueError(f"the verdict changes {cut.size} times on the grid of family {i} "
                             f"(more than max_boundaries={max_boundaries}); give a narrower "
                             "range")
        gaps += [(i, x[j], int(c[j]), x[j + 1], int(c[j + 1])) for j in cut]
    # Work items: [gap, phase, a, code at a, b, code at b]; phase 1 keeps a in the old
    # code, phase 2 keeps b in the new one.
    items = [[g, 1, a, ca, b, cb] for g, (_, a, ca, b, cb) in enumerate(gaps)]
    left = {}
    final = []
    rounds = 0
    while items:
        if rounds >= max_rounds:
            raise ValueError(f"the search did not converge in max_rounds={max_rounds} rounds")
        rounds += 1
        a = np.array([it[2] for it in items], dtype=float)
        b = np.array([it[4] for it in items], dtype=float)
        done = _converged(a, b, scale, xtol)
        todo = [it for it, d in zip(items, done, strict=True) if not d]
        for it in (it for it, d in zip(items, done, strict=True) if d):
            g, phase, a_, ca_, b_, cb_ = it
            row, _, code_old, end, code_new = gaps[g]
            if phase == 1:
                if cb_ == code_new:
                    final.append((row, a_, code_old, b_, code_new))
                else:
                    left[g] = (a_, b_, cb_)
                    todo.append([g, 2, b_, cb_, end, code_new])
            else:
                a1, b1, c1 = left.pop(g)
                middle = c1 if c1 == ca_ else UNDECIDED
                final.append((row, a1, code_old, b1, middle))
                final.append((row, a_, middle, b_, code_new))
        items = []
        if not todo:
            break
        rows_ = np.array([gaps[it[0]][0] for it in todo])
        inner = _interior(np.array([it[2] for it in todo], dtype=float),
                          np.array([it[4] for it in todo], dtype=float), points)
        result = _call(evaluate, rows_, inner)
        evaluations += inner.size
        for k, it in enumerate(todo):
            g, phase, a_, ca_, b_, cb_ = it
            code_old, code_new = gaps[g][2], gaps[g][4]
            codes = result.code[k]
            old = codes == code_old if phase == 1 else codes != code_new
            if old.all():
                items.append([g, phase, inner[k, -1], int(codes[-1]), b_, cb_])
                continue
            f = int(np.argmax(~old))
            new_a, new_ca = (inner[k, f - 1], int(codes[f - 1])) if f > 0 else (a_, ca_)
            items.append([g, phase, new_a, new_ca, inner[k, f], int(codes[f])])

    boundaries = [[] for _ in range(m)]
    for r, a, ca, b, cb in final:
        boundaries[r].append((float(a), int(ca), float(b), int(cb)))
    special = {float(v) for v in special}
    runs = [_runs(int(first.code[i, 0]), sorted(boundaries[i]), lo, hi, special)
            for i in range(m)]
    found = [(i, ch) for i in range(m) for ch in _changes(runs[i])]
    # The rounding bound of each change, from the verdict's own statistic and its slope.
    extra, spent = _rounding(evaluate, found, scale)
    evaluations += spent
    step = _grid_step(x)
    by_row = {}
    for (i, ch), bound in zip(found, extra, strict=True):
        by_row.setdefault(i, []).append(Change(ch.value, max(ch.uncertainty, bound),
                                               ch.stable_above, ch.through))
    out = []
    for i in range(m):
        absorbed = {id(r) for r in runs[i] if r.band}
        groups = {kind: tuple(r.interval for r in runs[i] if r.code == code
                              and id(r) not in absorbed) for code, kind in _KIND.items()}
        out.append(StableSet((lo, hi), groups["stable"], groups["unstable"], groups["excluded"],
                             groups["undecided"], tuple(by_row.get(i, ())), step,
                             evaluations // m if many else evaluations))
    return out if many else out[0]


def _call(evaluate, index, x) -> Evaluation:
    result = evaluate(index, x)
    if not isinstance(result, Evaluation):
        raise ValueError(f"evaluate must return a graspnb.model.search.Evaluation, got "
                         f"{type(result).__name__}")
    if np.shape(result.code) != np.shape(x):
        raise ValueError(f"evaluate returned codes of shape {np.shape(result.code)} for values "
                         f"of shape {np.shape(x)}")
    return result


@dataclass
class _Run:
    """One code over [low, high]; ``first`` and ``last`` are its extreme evaluated points."""

    code: int
    low: float
    low_end: str
    first: float
    high: float = math.nan
    high_end: str = "bracket"
    last: float = math.nan
    band: bool = False

    @property
    def interval(self) -> Interval:
        return Interval(self.low, self.high, self.low_end, self.high_end)


def _position(a, ca, b, cb, special):
    """Where a boundary between the last point a of one code and the first b of the next sits.

    A special value (such as a radius of 0) is the boundary itself; between two
    verdicts it is the middle.
    """
    if b in special:
        return b
    if a in special:
        return a
    if math.isinf(a) or math.isinf(b):
        return b if math.isinf(a) else a
    return 0.5 * (a + b)


def _runs(start_code, boundaries, lo, hi, special):
    """The runs of one code between the boundaries of one family, ascending."""
    runs = [_Run(start_code, lo, "bracket", lo)]
    for a, ca, b, cb in boundaries:
        run = runs[-1]
        if ca != run.code:  # pragma: no cover - boundaries chain by construction
            raise RuntimeError("inconsistent boundaries in the verdict search")
        position = _position(a, ca, b, cb, special)
        run.high, run.high_end, run.last = position, _end_kind(ca, cb), a
        runs.append(_Run(cb, position, _end_kind(cb, ca), b))
    runs[-1].high, runs[-1].last = hi, hi
    # Inside a band where rounding mixes the verdicts, a sliver of one verdict next to an
    # undecided run is part of the band; then runs of one code are merged.
    changed = True
    while changed:
        changed = False
        for k, r in enumerate(runs):
            neighbours = [runs[j].code for j in (k - 1, k + 1) if 0 <= j < len(runs)]
            if r.code in (STABLE, UNSTABLE) and UNDECIDED in neighbours and \
                    _narrow(r.low, r.high):
                r.code, changed = UNDECIDED, True
        merged = [runs[0]]
        for r in runs[1:]:
            if r.code == merged[-1].code:
                merged[-1].high, merged[-1].high_end, merged[-1].last = r.high, r.high_end, r.last
            else:
                merged.append(r)
        runs = merged
    # An undecided band between stable and unstable (marginal to rounding, or to the
    # data's own balance) is the change's uncertainty.
    for k in range(1, len(runs) - 1):
        r = runs[k]
        if r.code == UNDECIDED and {runs[k - 1].code, runs[k + 1].code} == {STABLE, UNSTABLE}:
            r.band = True
    for k in range(1, len(runs)):
        runs[k].low_end = _end_kind(runs[k].code, runs[k - 1].code)
        runs[k - 1].high_end = _end_kind(runs[k - 1].code, runs[k].code)
    return runs


def _end_kind(code, other):
    if code in (STABLE, UNSTABLE) and other in (STABLE, UNSTABLE):
        return "change"
    return _KIND[other]


def _changes(runs):
    """Changes between stable and unstable runs, directly or across other runs."""
    found = []
    valid = [k for k, r in enumerate(runs) if r.code in (STABLE, UNSTABLE)]
    for k0, k1 in zip(valid[:-1], valid[1:], strict=True):
        r0, r1 = runs[k0], runs[k1]
        if r0.code == r1.code:
            continue
        between = runs[k0 + 1:k1]
        if len(between) == 1 and between[0].code == EXCLUDED and between[0].low == \
                between[0].high:
            value, half, through = between[0].low, 0.0, "excluded"  # one excluded value
        else:
            low, high = r0.last, r1.first  # the last point of one verdict, the first of the other
            value = r0.high if not between else 0.5 * (low + high)
            half = 0.5 * (high - low) if math.isfinite(high - low) else math.inf
            through = ("excluded" if any(r.code == EXCLUDED for r in between) else
                       "verdict" if all(r.band for r in between) else "undecided")
            if through == "verdict":  # the intervals meet at the change, its band absorbed
                r0.high = r1.low = float(value)
                r0.high_end = r1.low_end = "change"
        found.append(Change(float(value), float(half), r1.code == STABLE, through))
    return found


def _narrow(low, high):
    """A run no wider than 1e-6 of its size (never one with an infinite end)."""
    if not (math.isfinite(low) and math.isfinite(high)):
        return False
    return (high - low) <= 1e-6 * max(abs(low), abs(high), 1e-300)


def _rounding(evaluate, changes, scale):
    """Uncertainty of each change from the verdict's rounding bound over its slope.

    At ``x* +- h`` for h from ``1e-2`` down to ``1e-7`` of ``max(|x*|, scale)``,
    the first h at which both sides are resolved (``|statistic| > 4 tolerance``
    with opposite signs) gives the slope s; the bound is
    ``max(tolerance) / |s|`` plus the parameter's own rounding ``4 eps |x*|``.
    """
    through_verdict = [(k, i, ch) for k, (i, ch) in enumerate(changes)
                       if ch.through == "verdict" and math.isfinite(ch.value)]
    extra = [0.0] * len(changes)
    if not through_verdict:
        return extra, 0
    steps = 10.0 ** -np.arange(2, 8)
    signs = np.concatenate([-steps[::-1], steps])
    rows = np.array([i for _, i, _ in through_verdict])
    centre = np.array([ch.value for _, _, ch in through_verdict])
    size = np.maximum(np.abs(centre), scale)
    x = centre[:, None] + signs[None, :] * size[:, None]
    result = _call(evaluate, rows, x)
    stat, tol, code = result.statistic, result.tolerance, result.code
    half = steps.size
    for n, (k, _, ch) in enumerate(through_verdict):
        bound = 4 * _EPS * abs(ch.value)
        for j in range(half - 1, -1, -1):  # smallest h first
            left, right = half - 1 - j, half + j
            sl, sr = stat[n, left], stat[n, right]
            tl, tr = tol[n, left], tol[n, right]
            if not (np.isfinite(sl) and np.isfinite(sr)) or code[n, left] == code[n, right]:
                continue
            if min(abs(sl) / max(tl, 1e-300), abs(sr) / max(tr, 1e-300)) < 4:
                continue
            slope = abs(sr - sl) / (x[n, right] - x[n, left])
            if slope > 0:
                bound += max(tl, tr) / slope
                break
        extra[k] = float(bound)
    return extra, x.size
