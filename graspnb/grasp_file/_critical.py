"""``--critical contact.N.FIELD``: where the verdict of a grasp file changes with one field.

The field is varied with the other contacts as they are; :func:`graspnb.model.search.search`
does the search, on batches of variants of the file's grasp.
"""

from __future__ import annotations

import math
import re

import numpy as np

from ..errors import NoAnswer
from ..model._batch import BATCH_CONTACTS
from ..model.search import Evaluation, TooManyChanges, search
from ..model.stability import assess_many
from ._errors import _did_you_mean
from ._read import GraspFile, GraspFileError

#: Parameters of :func:`critical`: ``contact.N.FIELD`` with FIELD one of these, by
#: dimension. ``offset`` moves the contact point along its normal [mm] (positive: the way
#: the finger pushes), so the preload stays on its line and the grasp in equilibrium. In
#: space ``finger_radius`` sets both of the tip's radii (a sphere), ``finger_radii.1`` the
#: first alone (its direction kept); the object's likewise.
CRITICAL_FIELDS = ("finger_radius", "object_radius", "stiffness", "preload", "offset")
SPATIAL_CRITICAL_FIELDS = ("finger_radius", "finger_radii.1", "finger_radii.2",
                           "object_radius", "object_radii.1", "object_radii.2", "stiffness",
                           "offset")
_FIELDS = {2: CRITICAL_FIELDS, 3: SPATIAL_CRITICAL_FIELDS}
UNITS = {"finger_radius": "mm", "object_radius": "mm", "stiffness": "N/mm", "preload": "N",
         "offset": "mm", "finger_radii.1": "mm", "finger_radii.2": "mm", "object_radii.1": "mm",
         "object_radii.2": "mm"}
#: A search estimated to take longer than this [s] is refused before it starts.
MAX_SECONDS = 300.0
#: Measured cost of one contact of one variant in a batch verdict [s] (about 2 us on this
#: project's 2-core machine; benchmarks/RESULTS.md), for the estimate above.
SECONDS_PER_CONTACT = 2e-6
#: A spatial contact's cost in a batch verdict, relative to a planar one (measured: about
#: 10 us a contact on the same machine).
SPATIAL_COST = 5.0
#: Variants a search evaluates, about: the grid and the bisection rounds.
VARIANTS = 2500


class CriticalNotFound(NoAnswer):
    """:func:`critical` found no change of verdict in its bracket (an answer: status 1)."""

    def __init__(self, message, result=None):
        super().__init__(message)
        self.result = result


def parameter(grasp_file: GraspFile, text: str):
    """``(index from 0, field)`` of ``contact.N.FIELD``; a clear error otherwise."""
    fields = _FIELDS[grasp_file.dimension]
    match = re.fullmatch(r"contact\.([0-9]+)\.([a-z_]+(?:\.[0-9]+)?)", text or "",
                         flags=re.ASCII)
    if not match:
        raise GraspFileError(grasp_file.path, f"must be contact.N.FIELD with N from 1 (digits "
                             f"0-9) and FIELD one of {', '.join(fields)}, got {text!r}",
                             field="--critical")
    number, field = int(match.group(1)), match.group(2)
    n = grasp_file.n_contacts
    if not 1 <= number <= n:
        raise GraspFileError(grasp_file.path, f"contact {number} does not exist (the file has "
                             f"{n} contacts, numbered 1 to {n})", field=f"--critical {text}")
    if field == "preload":
        raise GraspFileError(
            grasp_file.path, "changing this preload alone unbalances the grasp: the other "
            "contacts stay as they are and do not balance the change, so the grasp has no "
            "equilibrium to be stable about; change the preloads together in the file "
            "(`python -m graspnb balance` scales them)", number, "preload")
    if field not in fields:
        hint = _did_you_mean(field, fields)
        where = " of a spatial contact" if grasp_file.spatial else ""
        raise GraspFileError(grasp_file.path, f"unknown field{where}{hint}; one of "
                             f"{', '.join(fields)}", field=f"--critical {text}")
    return number - 1, field


def _length(grasp_file) -> float:
    """The contacts' RMS distance from their centroid [mm]."""
    return float(grasp_file.grasps.reference()[1][0])


def default_bracket(grasp_file: GraspFile, field: str) -> tuple:
    """The range searched when none is given: every radius (flat included), every
    stiffness from 0 to rigid, offsets of 10 times the contacts' RMS distance from
    their centroid either way."""
    if field.startswith(("finger_radi", "object_radi")):
        return (-math.inf, math.inf)
    if field == "stiffness":
        return (0.0, math.inf)
    length = _length(grasp_file)
    return (-10.0 * length, 10.0 * length)


def _check_bracket(grasp_file: GraspFile, field: str, bracket):
    try:
        lo, hi = (float(v) for v in bracket)
    except (TypeError, ValueError):
        raise GraspFileError(grasp_file.path, f"must be two numbers LO < HI, got {bracket!r}",
                             field="--bracket") from None
    infinite_ok = field != "offset"
    if math.isnan(lo) or math.isnan(hi) or not lo < hi or (
            not infinite_ok and not (math.isfinite(lo) and math.isfinite(hi))):
        accepted = "two numbers LO < HI (inf allowed)" if infinite_ok else \
            "two finite numbers LO < HI"
        raise GraspFileError(grasp_file.path, f"must be {accepted}, got {tuple(bracket)}",
                             field="--bracket")
    return lo, hi


#: Largest offset [mm] that the verdict can be computed for: beyond it the squares of the
#: positions (the rotational terms, the contacts' RMS distance) overflow float64.
MAX_OFFSET = 1e150


class _Family:
    """The file's grasp with one field of one contact set to many values, in batches.

    The same for planar and spatial files: the grasp makes the variants
    (:meth:`graspnb.model.grasp.Grasps.variants`) and judges radii against the model
    (``radii_inside``); the radii are the file's as written, one per contact in the plane
    and two principal radii in space (``finger_radii.1`` changes the first alone).
    """

    def __init__(self, grasp_file: GraspFile, index: int, field: str):
        self.file, self.index, self.field = grasp_file, index, field
        self.base = grasp_file.grasps

    @property
    def _radius(self) -> bool:
        return self.field.startswith(("finger_radi", "object_radi"))

    def _radii(self, x):
        """Finger and object radii [mm] of the contact for values ``x``, each (m, k): k = 1
        in the plane, 2 in space."""
        rho = np.where(x == -np.inf, np.inf, x)  # both infinities are a flat surface
        rho = np.where(np.isnan(rho), 1.0, rho)
        j = self.index
        finger = np.tile(np.array(self.file.finger_radii[j], dtype=float), (x.size, 1))
        obj = np.tile(np.array(self.file.object_radii[j], dtype=float), (x.size, 1))
        target = finger if self.field.startswith("finger") else obj
        if self.field.endswith("_radius"):
            target[:] = rho[:, None]
        else:
            target[:, int(self.field[-1]) - 1] = rho
        return finger, obj

    def valid(self, x) -> np.ndarray:
        """Which values are inside the model."""
        if self._radius:
            return self.base.radii_inside(self.index, *self._radii(x)) & ~np.isnan(x)
        if self.field == "stiffness":
            return x >= 0
        return np.abs(x) <= MAX_OFFSET

    def why_excluded(self, x: float) -> str:
        if self.field == "stiffness":
            return "a stiffness must be >= 0"
        if self.field == "offset":
            return (f"beyond {MAX_OFFSET:g} mm the squares of the positions overflow float64, "
                    "so no verdict can be computed")
        finger, obj = self._radii(np.array([x]))
        return self.base.why_radii_outside(self.index, finger[0], obj[0])

    def special(self) -> tuple:
        """Values the grid always holds: a sharp and a flat radius, and where a direction's
        relative curvature is 0."""
        if not self._radius:
            return (0.0, math.inf)
        j = self.index
        other = (self.file.object_radii if self.field.startswith("finger")
                 else self.file.finger_radii)[j]
        return (0.0, math.inf, -math.inf) + tuple(
            -float(r) for r in dict.fromkeys(other) if math.isfinite(r) and r != 0)

    def scale(self) -> float:
        if self.field == "stiffness":
            k = self.base.stiffness[0]
            finite = k[np.isfinite(k) & (k > 0)]
            if finite.size:
                return float(np.median(finite))
            return max(float(self.base.preload.sum()) / _length(self.file), 1e-300)
        return _length(self.file)

    def __call__(self, _rows, x) -> Evaluation:
        x = np.asarray(x, dtype=float)
        flat = x.ravel()
        valid = self.valid(flat)
        values = flat[valid]
        n = self.base.n_contacts
        chunk = max(1, BATCH_CONTACTS[self.file.dimension] // n)
        parts = [self._verdicts(values[i:i + chunk]) for i in range(0, values.size, chunk)]
        if not parts:
            return Evaluation.from_verdicts(None, valid.reshape(x.shape))
        codes = [Evaluation.from_verdicts(p) for p in parts]
        joined = Evaluation(*(np.concatenate([getattr(c, f) for c in codes]) for f in (
            "code", "statistic", "tolerance")))
        return _scatter(joined, valid, x.shape)

    def _verdicts(self, values):
        if self._radius:
            finger, obj = self._radii(values)
            batch = self.base.variants(self.index, finger_radii=finger, object_radii=obj)
        elif self.field == "stiffness":
            batch = self.base.variants(self.index, stiffness=values)
        else:  # offset along the normal: the preload stays on its line
            batch = self.base.variants(self.index, offset=values)
        # The search's undecided band is rounding: it is not decided beyond second order.
        return assess_many(self.file.with_friction(batch), spectrum=False, higher_order=False)


def _scatter(evaluation: Evaluation, valid, shape) -> Evaluation:
    out = []
    for name, fill in (("code", 2), ("statistic", np.nan), ("tolerance", np.nan)):
        full = np.full(valid.shape, fill, dtype=getattr(evaluation, name).dtype)
        full[valid] = getattr(evaluation, name)
        out.append(full.reshape(shape))
    return Evaluation(*out)


def _inside(interval) -> float:
    """A value inside an interval (its end for a single value), to say why it is excluded."""
    lo, hi = interval.low, interval.high
    if lo == hi:
        return lo
    if math.isinf(lo) and math.isinf(hi):
        return 0.0
    if math.isinf(lo):
        return hi - max(1.0, abs(hi))
    if math.isinf(hi):
        return lo + max(1.0, abs(lo))
    return 0.5 * (lo + hi)


def _g(value: float) -> str:
    return f"{value:g}"


def estimate_seconds(grasp_file: GraspFile) -> float:
    """About how long a search on this file takes [s] (for refusing one up front)."""
    per_contact = SECONDS_PER_CONTACT * (SPATIAL_COST if grasp_file.spatial else 1.0)
    return VARIANTS * grasp_file.n_contacts * per_contact


def critical(grasp_file: GraspFile, text: str, bracket=None, xtol: float = 1e-12) -> dict:
    """Where the verdict changes as one field of one contact varies, the others as they are.

    Parameters
    ----------
    grasp_file : GraspFile
    text : str
        ``contact.N.FIELD``: N counts from 1, FIELD is one of ``CRITICAL_FIELDS`` (a
        spatial file: ``SPATIAL_CRITICAL_FIELDS``, where ``finger_radii.1`` is the first
        principal radius, and ``finger_radius`` makes the tip a sphere of that radius).
    bracket : (float, float), optional
        Range searched, in the field's unit (radii and stiffness may have infinite
        ends). Default: :func:`default_bracket`.
    xtol : float
        Relative resolution of the bisection.

    Returns
    -------
    dict
        ``parameter`` and the fields of
        :meth:`graspnb.model.search.StableSet.as_dict`: ``stable_set`` (a list of
        ``[low, high]``), ``stable_set_ends``, ``excluded`` (with
        ``excluded_reason``), ``undecided``, ``changes`` (value, uncertainty,
        stable side), and, for exactly one change, ``value``, ``stable_when``
        ('>' or '<') and ``uncertainty``; ``text`` is the sentence the report prints.

    Raises
    ------
    GraspFileError
        A parameter that does not exist, a preload (its change breaks equilibrium),
        a bad bracket, or a search that would take too long.
    CriticalNotFound
        No change of verdict in the bracket (its ``result`` holds the dict above).
    """
    index, field = parameter(grasp_file, text)
    lo, hi = (default_bracket(grasp_file, field) if bracket is None
              else _check_bracket(grasp_file, field, bracket))
    seconds = estimate_seconds(grasp_file)
    if seconds > MAX_SECONDS:
        raise GraspFileError(grasp_file.path, f"a search on {grasp_file.n_contacts} contacts "
                             f"would take about {seconds:.0f} s (about {VARIANTS} variants of "
                             f"the grasp), more than the {MAX_SECONDS:.0f} s allowed",
                             field="--critical")
    family = _Family(grasp_file, index, field)
    # A file's variants are one cheap batch: a dense grid (32 ratios per decade, 7.5 %
    # apart) costs little and misses fewer close pairs of changes.
    try:
        found = search(family, (lo, hi), scale=family.scale(), special=family.special(),
                       per_decade=32, xtol=xtol)
    except TooManyChanges as err:  # a verdict at rounding's mercy: no answer, not bad input
        raise CriticalNotFound(
            f"{grasp_file.path}: --critical {text}: the verdict flips {err.count} times over "
            f"the range searched ({_g(lo)} to {_g(hi)} {UNITS[field]}): the grasp is marginal "
            "there, within rounding, so no value of the field decides it; give a narrower "
            "--bracket to look for a change") from None
    unit = UNITS[field]
    result = {"parameter": text, **found.as_dict(unit),
              "excluded_reason": [family.why_excluded(_inside(i)) for i in found.excluded]}
    sentence = found.describe(text, unit)
    reasons = sorted(set(result["excluded_reason"]))
    if reasons:
        sentence += f" ({'; '.join(reasons)})"
    result["text"] = sentence
    if not found.changes:
        raise CriticalNotFound(f"{grasp_file.path}: --critical {text}: {sentence}", result)
    return result
