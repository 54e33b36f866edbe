"""``--critical contact.N.FIELD``: where the verdict of a grasp file changes with one field.

The field is varied with the other contacts as they are; :func:`graspnb.model.search.search`
does the search, on batches of variants of the file's grasp.
"""

from __future__ import annotations

import difflib
import math
import re

import numpy as np

from ..errors import NoAnswer
from ..model.curvature import curvature_from_radius, inside_model, why_outside
from ..model.grasp import GraspArray, centroid_and_length
from ..model.search import Evaluation, search
from ..model.stability import assess_many
from ._read import GraspFile, GraspFileError

#: Parameters of :func:`critical`: ``contact.N.FIELD`` with FIELD one of these.
#: ``offset`` moves the contact point along its normal [mm] (positive: the way the
#: finger pushes), so the preload stays on its line and the grasp in equilibrium.
CRITICAL_FIELDS = ("finger_radius", "object_radius", "stiffness", "preload", "offset")
UNITS = {"finger_radius": "mm", "object_radius": "mm", "stiffness": "N/mm", "preload": "N",
         "offset": "mm", "finger_radii.1": "mm", "finger_radii.2": "mm", "object_radii.1": "mm",
         "object_radii.2": "mm"}
#: Contact entries (grasps times contacts) evaluated in one batch: bounds the memory of a
#: search on a large file to about 200 MB.
BATCH_CONTACTS = 100_000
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
    match = re.fullmatch(r"contact\.([0-9]+)\.([a-z_]+)", text or "", flags=re.ASCII)
    if not match:
        raise GraspFileError(grasp_file.path, f"must be contact.N.FIELD with N from 1 (digits "
                             f"0-9) and FIELD one of {', '.join(CRITICAL_FIELDS)}, got "
                             f"{text!r}", field="--critical")
    number, field = int(match.group(1)), match.group(2)
    n = len(grasp_file.grasp)
    if not 1 <= number <= n:
        raise GraspFileError(grasp_file.path, f"contact {number} does not exist (the file has "
                             f"{n} contacts, numbered 1 to {n})", field=f"--critical {text}")
    if field not in CRITICAL_FIELDS:
        close = difflib.get_close_matches(field, CRITICAL_FIELDS, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise GraspFileError(grasp_file.path, f"unknown field{hint}; one of "
                             f"{', '.join(CRITICAL_FIELDS)}", field=f"--critical {text}")
    if field == "preload":
        raise GraspFileError(
            grasp_file.path, "changing this preload alone unbalances the grasp: the other "
            "contacts stay as they are and do not balance the change, so the grasp has no "
            "equilibrium to be stable about; change the preloads together in the file "
            "(`python -m graspnb balance` scales them)", number, "preload")
    return number - 1, field


def _length(grasp_file) -> float:
    """The contacts' RMS distance from their centroid [mm]."""
    position = grasp_file.grasps.position if grasp_file.spatial else \
        grasp_file.grasp.as_array().position
    return float(centroid_and_length(position)[1][0])


def _n_contacts(grasp_file) -> int:
    return grasp_file.n_contacts if grasp_file.spatial else len(grasp_file.grasp)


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
    """The file's grasp with one field of one contact set to many values, in batches."""

    def __init__(self, grasp_file: GraspFile, index: int, field: str):
        self.file, self.index, self.field = grasp_file, index, field
        self.base = grasp_file.grasp.as_array()

    def valid(self, x) -> np.ndarray:
        """Which values are inside the model."""
        if self.field in ("finger_radius", "object_radius"):
            ka, kb = self._curvatures(x)
            return inside_model(ka, kb)
        if self.field == "stiffness":
            return x >= 0
        return np.abs(x) <= MAX_OFFSET

    def _curvatures(self, x):
        j = self.index
        rho = np.where(x == -np.inf, np.inf, x)  # both infinities are a flat surface
        kappa = curvature_from_radius(np.where(np.isnan(rho), 1.0, rho))
        other = self.base.object_curvature[0, j] if self.field == "finger_radius" else \
            self.base.finger_curvature[0, j]
        ka, kb = (kappa, np.full(x.shape, other)) if self.field == "finger_radius" else (
            np.full(x.shape, other), kappa)
        return ka, kb

    def why_excluded(self, x: float) -> str:
        if self.field == "stiffness":
            return "a stiffness must be >= 0"
        if self.field == "offset":
            return (f"beyond {MAX_OFFSET:g} mm the squares of the positions overflow float64, "
                    "so no verdict can be computed")
        ka, kb = self._curvatures(np.array([x]))
        return why_outside(ka[0], kb[0]) or "outside the model"

    def special(self) -> tuple:
        """Values the grid always holds: a sharp radius, and where K_A + K_B = 0."""
        if self.field in ("finger_radius", "object_radius"):
            j = self.index
            other = (self.file.object_radius if self.field == "finger_radius"
                     else self.file.finger_radius)[j]
            return (0.0, math.inf, -math.inf) + (
                (-other,) if math.isfinite(other) and other != 0 else ())
        return (0.0, math.inf)

    def scale(self) -> float:
        if self.field == "stiffness":
            finite = [c.stiffness for c in self.file.grasp.contacts
                      if math.isfinite(c.stiffness) and c.stiffness > 0]
            if finite:
                return float(np.median(finite))
            total = sum(c.preload for c in self.file.grasp.contacts)
            return max(total / _length(self.file), 1e-300)
        return _length(self.file)

    def __call__(self, _rows, x) -> Evaluation:
        x = np.asarray(x, dtype=float)
        flat = x.ravel()
        valid = self.valid(flat)
        values = flat[valid]
        n = self.base.n_contacts
        chunk = max(1, BATCH_CONTACTS // n)
        parts = [self._verdicts(values[i:i + chunk]) for i in range(0, values.size, chunk)]
        if not parts:
            return Evaluation.from_verdicts(None, valid.reshape(x.shape))
        codes = [Evaluation.from_verdicts(p) for p in parts]
        joined = Evaluation(*(np.concatenate([getattr(c, f) for c in codes]) for f in (
            "code", "statistic", "tolerance")))
        return _scatter(joined, valid, x.shape)

    def _verdicts(self, values):
        m, j = values.size, self.index
        fields = {name: np.repeat(getattr(self.base, name), m, axis=0) for name in (
            "position", "direction", "finger_curvature", "object_curvature", "stiffness",
            "preload")}
        if self.field in ("finger_radius", "object_radius"):
            ka, kb = self._curvatures(values)
            fields["finger_curvature"][:, j], fields["object_curvature"][:, j] = ka, kb
        elif self.field == "stiffness":
            fields["stiffness"][:, j] = values
        else:  # offset along the normal: the preload stays on its line
            fields["position"][:, j] = self.base.position[0, j] + values[:, None] * \
                self.base.direction[0, j]
        batch = GraspArray(*(fields[name] for name in (
            "position", "direction", "finger_curvature", "object_curvature", "stiffness",
            "preload")), equilibrium_tolerance=self.file.equilibrium_tolerance)
        return assess_many(self.file.with_friction(batch))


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


def estimate_seconds(grasp_file: GraspFile) -> float:
    """About how long a search on this file takes [s] (for refusing one up front)."""
    per_contact = SECONDS_PER_CONTACT * (SPATIAL_COST if grasp_file.spatial else 1.0)
    return VARIANTS * _n_contacts(grasp_file) * per_contact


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
    if grasp_file.spatial:
        from ._spatial_critical import SpatialFamily, spatial_parameter

        index, field = spatial_parameter(grasp_file, text)
    else:
        index, field = parameter(grasp_file, text)
    lo, hi = (default_bracket(grasp_file, field) if bracket is None
              else _check_bracket(grasp_file, field, bracket))
    seconds = estimate_seconds(grasp_file)
    if seconds > MAX_SECONDS:
        raise GraspFileError(grasp_file.path, f"a search on {_n_contacts(grasp_file)} contacts "
                             f"would take about {seconds:.0f} s (about {VARIANTS} variants of "
                             f"the grasp), more than the {MAX_SECONDS:.0f} s allowed",
                             field="--critical")
    family = (SpatialFamily if grasp_file.spatial else _Family)(grasp_file, index, field)
    # A file's variants are one cheap batch: a dense grid (32 ratios per decade, 7.5 %
    # apart) costs little and misses fewer close pairs of changes.
    found = search(family, (lo, hi), scale=family.scale(), special=family.special(),
                   per_decade=32, xtol=xtol)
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
