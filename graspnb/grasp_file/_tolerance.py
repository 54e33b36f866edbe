"""``analyze FILE --tolerance position=0.2 normal=1deg radius=5% ...``: how much error a grasp
file's grasp tolerates (:mod:`graspnb.studies.tolerance`), in the file's units."""

from __future__ import annotations

import math
import re

import numpy as np

from ..model.search import EXCLUDED, STABLE, UNSTABLE
from ..studies import tolerance as study
from ._errors import _did_you_mean
from ._read import GraspFile, GraspFileError

#: What each ``--tolerance`` field accepts.
TOLERANCE_FIELDS = {
    "position": "a length [mm] >= 0, each coordinate of each contact point (0.2 or 0.2mm)",
    "normal": "an angle with its unit, each tilt of each normal (1deg or 0.02rad)",
    "radius": "a relative change (5%) or a length [mm] (0.5 or 0.5mm) of every radius that "
              "is neither 0 (sharp) nor inf (flat)",
    "stiffness": "a relative change (20%) or a stiffness [N/mm] (5 or 5N/mm) of every "
                 "finite spring",
    "preload": "a relative change (10%) or a force [N] (0.3 or 0.3N) of every preload, "
               "balanced again",
}
_SUFFIX = {"position": ("mm",), "radius": ("mm",), "stiffness": ("N/mm",), "preload": ("N",)}
#: Default number of random perturbations, and the most allowed.
DEFAULT_SAMPLES = 10_000
MAX_SAMPLES = study.MAX_SAMPLES
#: A run estimated above this [s] is refused before it starts.
MAX_SECONDS = 120.0
_WORDS = {STABLE: "stable", UNSTABLE: "unstable", 0: "neither stable nor unstable",
          EXCLUDED: "not held (no balance keeps every contact pressing)"}


def parse_tolerances(items, path="--tolerance") -> study.Tolerances:
    """``FIELD=VALUE`` items (one per field) as :class:`graspnb.studies.tolerance.Tolerances`.

    Raises
    ------
    GraspFileError
        An unknown or repeated field, a value without its unit or with a wrong one, a
        negative, infinite or NaN value, a relative change of 100 % or more, a normal's of
        90 degrees or more.
    """
    values, relative = {}, set()
    if not items:
        raise GraspFileError(path, "give at least one FIELD=VALUE, FIELD one of "
                             f"{', '.join(TOLERANCE_FIELDS)}", field="--tolerance")
    for item in items:
        if "=" not in item:
            raise GraspFileError(path, f"must be FIELD=VALUE such as position=0.2 or "
                                 f"normal=1deg, got {item!r}", field="--tolerance")
        key, text = (part.strip() for part in item.split("=", 1))
        if key not in TOLERANCE_FIELDS:
            hint = _did_you_mean(key, TOLERANCE_FIELDS)
            raise GraspFileError(path, f"unknown field {key!r}{hint}; one of "
                                 f"{', '.join(TOLERANCE_FIELDS)}", field="--tolerance")
        if key in values:
            raise GraspFileError(path, f"{key} is given twice", field=f"--tolerance {key}")
        value, is_relative = _value(key, text, path)
        values[key] = value
        if is_relative:
            relative.add(key)
    try:
        return study.Tolerances(**values, relative=frozenset(relative))
    except ValueError as err:
        raise GraspFileError(path, str(err), field="--tolerance") from None


def _value(key, text, path):
    """``(value in the model's unit, relative?)`` of one field's text."""
    accepted = TOLERANCE_FIELDS[key]
    where = f"--tolerance {key}"
    match = re.fullmatch(r"([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|[+-]?inf|nan)\s*(\S*)",
                         text, flags=re.IGNORECASE)
    if not match:
        raise GraspFileError(path, f"must be {accepted}, got {text!r}", field=where)
    number, unit = float(match.group(1)), match.group(2)
    if not math.isfinite(number) or number < 0:
        raise GraspFileError(path, f"must be {accepted}: a finite number >= 0, got {text!r}",
                             field=where)
    if key == "normal":
        if unit.lower() in ("deg", "degree", "degrees"):
            return math.radians(number), False
        if unit.lower() == "rad":
            return number, False
        raise GraspFileError(path, f"must be {accepted}: give the unit, deg or rad, got "
                             f"{text!r}", field=where)
    if unit == "%":
        if key == "position":
            raise GraspFileError(path, f"must be {accepted}: a position has no size to be a "
                                 "percentage of", field=where)
        return number / 100.0, True
    if unit and unit not in _SUFFIX[key]:
        raise GraspFileError(path, f"must be {accepted}: the unit is {_SUFFIX[key][0]}"
                             f"{'' if key == 'position' else ' or %'}, got {text!r}",
                             field=where)
    return number, False


def estimate_seconds(grasp_file: GraspFile, model: study.ToleranceModel, samples: int) -> float:
    """About how long :func:`tolerance` takes on this file [s]."""
    return study.estimate_seconds(grasp_file.n_contacts, grasp_file.dimension, model.size,
                                  samples)


def tolerance(grasp_file: GraspFile, items, samples: int = DEFAULT_SAMPLES,
              seed: int = 0) -> dict:
    """How much error the file's grasp tolerates: the nearest change of verdict in the
    max-norm of the tolerances, and the fraction of random perturbations that keep it.

    Parameters
    ----------
    grasp_file : GraspFile
    items : sequence of str
        ``FIELD=VALUE`` (see ``TOLERANCE_FIELDS``).
    samples : int
        Random perturbations, 1 to ``MAX_SAMPLES``.
    seed : int

    Returns
    -------
    dict
        ``tolerances`` (as given), ``norm``, ``nearest`` (``distance`` in tolerances, None
        when no change lies within ``searched``; ``within_tolerances``; ``to``;
        ``fields``: the entries it moves most, in the file's units), ``sampled``
        (``samples``, ``kept``, ``fraction``, ``interval``, ``not_held``, ``seed``),
        ``model`` (what a perturbed grasp is) and ``text``.

    Raises
    ------
    GraspFileError
        Bad tolerances or counts, sticking contacts, or a run estimated too long.
    """
    tolerances = parse_tolerances(items, grasp_file.path)
    if grasp_file.sticks:
        raise GraspFileError(grasp_file.path, "contacts that stick are not perturbed: "
                             "--tolerance is for frictionless grasps", field="--tolerance")
    if isinstance(samples, bool) or not isinstance(samples, int) or not (
            1 <= samples <= MAX_SAMPLES):
        raise GraspFileError(grasp_file.path, f"must be an integer from 1 to {MAX_SAMPLES:,}, "
                             f"got {samples!r}", field="--samples")
    finger = [r[0] for r in grasp_file.finger_radii] if grasp_file.dimension == 2 else None
    obj = [r[0] for r in grasp_file.object_radii] if grasp_file.dimension == 2 else None
    try:
        model = study.ToleranceModel(grasp_file.grasps, tolerances, finger, obj)
    except ValueError as err:
        raise GraspFileError(grasp_file.path, str(err), field="--tolerance") from None
    seconds = estimate_seconds(grasp_file, model, samples)
    if seconds > MAX_SECONDS:
        raise GraspFileError(grasp_file.path, f"would take about {seconds:.0f} s ({samples:,} "
                             f"samples of {grasp_file.n_contacts} contacts and the search), "
                             f"more than the {MAX_SECONDS:.0f} s allowed; give fewer --samples",
                             field="--tolerance")
    drawn = study.sampled(model, samples, seed)
    near = study.nearest_change(model, drawn, seed=seed)
    return _result(grasp_file, model, tolerances, drawn, near)


def _result(grasp_file, model, tolerances, drawn, near) -> dict:
    given = {kind: tolerances.describe(kind) for kind in study.KINDS
             if getattr(tolerances, kind) > 0}
    fields = []
    if near.x is not None:
        order = np.argsort(-np.abs(near.x))
        for j in order[:5]:
            if abs(near.x[j]) < 1e-12:
                break
            e = model.entries[j]
            change = float(near.x[j]) * e.tolerance
            unit = study.UNITS[e.kind]
            if e.kind == "normal":
                change, unit = math.degrees(change), "deg"
            fields.append({"contact": e.contact + 1, "field": e.kind,
                           "component": e.component, "change": change, "unit": unit,
                           "tolerances": float(near.x[j])})
    base_word = _WORDS.get(near.base_code, "?")
    what = "failure" if near.base_code == STABLE else "change of verdict"
    nearest = {"distance": near.distance, "base": base_word,
               "to": None if near.to_code is None else _WORDS.get(near.to_code, "?"),
               "within_tolerances": None if near.distance is None else near.distance <= 1.0,
               "optimised": near.optimised, "searched": near.searched,
               "evaluations": near.evaluations, "fields": fields}
    # What the perturbations that change the verdict become, by verdict.
    changed = drawn.code[drawn.code != near.base_code]
    became = {key: int(np.sum(changed == code)) for code, key in
              ((STABLE, "stable"), (UNSTABLE, "unstable"), (0, "neither"),
               (EXCLUDED, "not_held")) if code != near.base_code}
    sampled = {"samples": drawn.samples, "kept": drawn.kept, "fraction": drawn.fraction,
               "interval": list(drawn.interval), "not_held": drawn.unbalanced,
               "seed": drawn.seed, "became": became}
    notes = ("norm: the max-norm of the perturbation with each tolerance 1 (the box of the "
             "tolerances is distance <= 1); geometry perturbed as given (the outline is not "
             "re-checked); 0 and inf radii and rigid springs kept; preloads balanced again by "
             "the least change, and where they alone cannot balance the perturbed geometry, "
             "with the least change of the perturbed positions and normals as well")
    lines = [f"tolerances: {', '.join(f'{k} {v}' for k, v in given.items())} "
             f"({model.size} perturbed quantities; {notes})"]
    if near.distance is None:
        lines.append(f"nearest {what}: none within {near.searched:.4g} times the tolerances "
                     "(the box searched, where the first field reaches the end of its range)"
                     " - every perturbation within the tolerances keeps the verdict")
    elif near.distance == 0:
        lines.append(f"nearest {what}: 0 (the grasp is {base_word}: no margin to lose)")
    else:
        keep = ("above 1: every perturbation within the tolerances keeps the verdict"
                if near.distance > 1 else "at most 1: a perturbation within the tolerances "
                "changes the verdict")
        lines.append(f"nearest {what}: {near.distance:.4g} times the tolerances ({keep}); "
                     f"there the grasp is {nearest['to']}; found by optimisation on the "
                     "margin and confirmed by the search along its direction")
        for f in fields:
            comp = f" {f['component']}" if f["component"] else ""
            lines.append(f"  contact {f['contact']} {f['field']}{comp}: {f['change']:+.4g} "
                         f"{f['unit']} ({f['tolerances']:+.3g} tolerances)")
    lo, hi = drawn.interval
    lines.append(f"random perturbations within the tolerances: {drawn.kept:,} of "
                 f"{drawn.samples:,} keep the verdict ({100 * drawn.fraction:.4g} %, 95 % "
                 f"Wilson interval {100 * lo:.4g} to {100 * hi:.4g} %; {drawn.unbalanced:,} "
                 f"not held; seed {drawn.seed})")
    if drawn.kept < drawn.samples:
        words = {"stable": "stable", "unstable": "unstable", "neither": "neither stable nor "
                 "unstable", "not_held": "not held"}
        lines.append("  the others became: " + ", ".join(
            f"{n:,} {words[k]}" for k, n in became.items() if n))
    return {"tolerances": given, "norm": "max", "nearest": nearest, "sampled": sampled,
            "model": notes, "text": "\n".join(lines)}
