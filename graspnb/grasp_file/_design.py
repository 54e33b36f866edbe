"""``python -m graspnb design OUTLINE.toml``: where to put the fingers on an outline
(:mod:`graspnb.studies.design`), written back as a complete grasp file.

An outline file gives the object and the fingers::

    name = "three fingers on an ellipse"      # optional
    total_preload = 9.0                        # [N], the balanced preloads' sum
    stiffness = 30.0                           # [N/mm], every finger's unless it says

    [outline]
    ellipse = {axes = [40.0, 25.0]}

    [[contact]]                                # one per finger (or --tips)
    finger_radius = 0.0                        # 0 pointed, inf flat, else round [mm]
    [[contact]]
    finger_radius = inf
    at = 270.0                                 # a fixed finger: placed here, not moved
"""

from __future__ import annotations

import math

import numpy as np

from .._writing import write_atomic
from ..studies import design as study
from ._errors import GraspFileError, _did_you_mean, _kind
from ._outline import parse_outline
from ._read import file_text, read_grasp_file, toml_data

#: Keys of an outline file's top level.
DESIGN_TOP_LEVEL = ("name", "total_preload", "stiffness", "outline", "contact")
#: Fields of one of its ``[[contact]]`` tables.
DESIGN_CONTACT_FIELDS = {"finger_radius": "a number [mm]: 0 pointed, inf flat, > 0 round",
                         "stiffness": "a number > 0 [N/mm] or inf",
                         "at": "a fixed place [degrees]: a polar angle, or [azimuth, "
                               "elevation] in space"}
#: Words of ``--tips``.
TIP_WORDS = {"pointed": 0.0, "flat": math.inf}


def parse_tips(text: str, path="--tips") -> list:
    """``pointed,round:10,flat,5`` as tip radii [mm]."""
    radii = []
    for word in (text or "").split(","):
        word = word.strip().lower()
        if word in TIP_WORDS:
            radii.append(TIP_WORDS[word])
            continue
        number = word.removeprefix("round:")
        try:
            value = float(number)
        except ValueError:
            raise GraspFileError(path, f"each tip is pointed, flat, round:R or a radius R [mm] "
                                 f"> 0, got {word!r}", field="--tips") from None
        if not (value > 0 or (value == 0 and word == "0")) or math.isnan(value):
            raise GraspFileError(path, f"a tip radius must be > 0 [mm] (pointed is 0, flat "
                                 f"inf), got {word!r}", field="--tips")
        radii.append(value)
    if not radii or len(radii) > 12:
        raise GraspFileError(path, "give 1 to 12 tips", field="--tips")
    return radii


def read_outline_file(path, tips=None):
    """``(outline, fingers, total preload, name, data)`` of an outline file.

    Raises
    ------
    GraspFileError
    """
    data = toml_data(file_text(path, "an outline file"), path)
    for key in data:
        if key not in DESIGN_TOP_LEVEL:
            hint = _did_you_mean(key, DESIGN_TOP_LEVEL)
            raise GraspFileError(path, f"unknown key at the top level{hint}; an outline file "
                                 f"has {', '.join(DESIGN_TOP_LEVEL)}", field=key)
    if "outline" not in data:
        raise GraspFileError(path, "missing: [outline], the object's shape", field="outline")
    tables = data.get("contact", [])
    if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
        raise GraspFileError(path, "must be [[contact]] tables", field="contact")
    kind = next(iter(data["outline"]), None) if isinstance(data["outline"], dict) else None
    from ..model import outlines

    d = 3 if kind in outlines.SPATIAL_KINDS else 2
    outline = parse_outline(data["outline"], path, d)
    stiffness = _positive(data.get("stiffness", 30.0), path, None, "stiffness", True)
    total_default = 3.0 * max(len(tables), len(tips or ()))
    total = _positive(data.get("total_preload", total_default), path, None, "total_preload",
                      False)
    if tips is not None and tables and len(tips) != len(tables):
        raise GraspFileError(path, f"--tips gives {len(tips)} tips for the file's "
                             f"{len(tables)} contacts", field="--tips")
    if tips is None and not tables:
        raise GraspFileError(path, "no fingers: add [[contact]] tables or give --tips",
                             field="contact")
    fingers = []
    for i in range(len(tips) if tips is not None else len(tables)):
        table = tables[i] if tables else {}
        for key in table:
            if key not in DESIGN_CONTACT_FIELDS:
                raise GraspFileError(path, f"unknown field; a finger has "
                                     f"{', '.join(DESIGN_CONTACT_FIELDS)}", i + 1, key)
        if tips is not None:
            radius = tips[i]
        elif "finger_radius" in table:
            radius = table["finger_radius"]
            if isinstance(radius, bool) or not isinstance(radius, (int, float)) or (
                    math.isnan(radius) or radius < 0):
                raise GraspFileError(path, f"must be {DESIGN_CONTACT_FIELDS['finger_radius']}"
                                     f", got {_kind(radius)} {radius!r}", i + 1,
                                     "finger_radius")
        else:
            raise GraspFileError(path, "missing: finger_radius (or --tips)", i + 1,
                                 "finger_radius")
        k = _positive(table.get("stiffness", stiffness), path, i + 1, "stiffness", True)
        at = table.get("at")
        if at is not None:
            number = (int, float)
            if d == 2 and (isinstance(at, bool) or not isinstance(at, number)):
                raise GraspFileError(path, f"must be a polar angle [degrees] for a planar "
                                     f"outline, got {_kind(at)} {at!r}", i + 1, "at")
            if d == 3 and not (isinstance(at, list) and len(at) == 2 and all(
                    isinstance(v, number) and not isinstance(v, bool) for v in at)):
                raise GraspFileError(path, f"must be [azimuth, elevation] [degrees] for a "
                                     f"spatial outline, got {_kind(at)} {at!r}", i + 1, "at")
            try:
                outline.place(at)
            except (ValueError, TypeError) as err:
                raise GraspFileError(path, str(err), i + 1, "at") from None
            at = float(at) if d == 2 else tuple(float(v) for v in at)
        fingers.append(study.Finger(float(radius), k, at))
    return outline, fingers, total, data.get("name"), data


def _positive(value, path, contact, field, infinite):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value) or (
            not value > 0) or (not infinite and math.isinf(value)):
        what = "a number > 0" + (" or inf" if infinite else " (finite)")
        raise GraspFileError(path, f"must be {what}, got {_kind(value)} {value!r}", contact,
                             field)
    return float(value)


def _toml_value(value):
    if isinstance(value, float):
        return "inf" if math.isinf(value) else repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + "}"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return repr(value)


def grasp_text(result, outline_data, name) -> str:
    """The designed grasp as a grasp file's text (contacts placed with ``at``)."""
    best = result.best
    lines = [f"name = {_toml_value((name or 'designed grasp') + ' (graspnb design)')}",
             f"# objective {result.objective}: {best.objective:.6g}; verdict {best.status}; "
             f"margin / mean stiffness {best.margin:.6g}",
             f"# {result.method}"]
    for k, basin in enumerate(result.basins[1:4], start=2):
        lines.append(f"# basin {k}: at = {_toml_value([_round(a) for a in basin.at])}, "
                     f"objective {basin.objective:.6g}")
    kind, fields = next(iter(outline_data.items()))
    lines += ["", "[outline]", f"{kind} = {_toml_value(fields)}"]
    walk = study.PolygonWalk(result.outline) if result.outline.kind == "polygon" else None
    where = walk.describe(best.at) if walk is not None else [None] * len(best.at)
    if walk is not None:
        lines.insert(3, "# on a polygon design's at is the boundary walk's (PolygonWalk); the "
                        "contacts give sides by point, vertices by number and normal")
    for finger, at, f, spot in zip(result.fingers, best.at, best.preloads, where, strict=True):
        if spot is None:
            place = [f"at = {_toml_value(_round(at))}"]
        elif spot[0] == "vertex":
            place = [f"vertex = {spot[1]}",
                     f"normal = {_toml_value([float(v) for v in spot[2]])}"]
        else:
            place = [f"point = {_toml_value([float(v) for v in spot[2]])}",
                     f"normal = {_toml_value([float(v) for v in spot[3]])}",
                     "object_radius = inf"]
        lines += ["", "[[contact]]", *place,
                  f"finger_radius = {_toml_value(float(finger.radius))}",
                  f"stiffness = {_toml_value(float(finger.stiffness))}",
                  f"preload = {_toml_value(float(np.round(f, 12)))}"]
    return "\n".join(lines) + "\n"


def _round(at):
    if isinstance(at, tuple):
        return [float(np.round(a, 10)) for a in at]
    return float(np.round(at, 10))


def design(path, tips=None, objective="margin", tolerance_items=None, seed=0) -> dict:
    """Place the outline file's fingers: the report as a dictionary (``text`` the grasp file).

    Raises
    ------
    GraspFileError
    """
    from ._tolerance import parse_tolerances

    radii = None if tips is None else parse_tips(tips, path)
    outline, fingers, total, name, data = read_outline_file(path, radii)
    tolerances = None
    if objective == "tolerance":
        if not tolerance_items:
            raise GraspFileError(path, "--objective tolerance needs --tolerance FIELD=VALUE "
                                 "...", field="--objective")
        tolerances = parse_tolerances(tolerance_items, path)
    seconds = (3.0 if outline.dimension == 2 else 25.0) * (1 + len(fingers) / 6)
    if objective == "tolerance":
        seconds += 6 * (1.0 if outline.dimension == 2 else 8.0)
    if seconds > 300:  # pragma: no cover - 12 fingers at most
        raise GraspFileError(path, f"would take about {seconds:.0f} s", field="design")
    try:
        result = study.design(outline, fingers, total, objective, tolerances, seed=seed)
    except ValueError as err:
        raise GraspFileError(path, str(err)) from None
    text = grasp_text(result, data["outline"], name)
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as folder:  # the reader checks what it writes
        check = Path(folder) / "designed.toml"
        write_atomic(check, text.encode("utf-8"), "design", inputs=(path,))
        loaded = read_grasp_file(check)
    verdict = loaded.verdict()
    best = result.best
    return {"file": str(path), "objective": result.objective, "value": best.objective,
            "margin_per_stiffness": best.margin, "status": verdict.status,
            "margin": verdict.margin, "at": list(best.at), "preloads": list(best.preloads),
            "tolerance": best.tolerance,
            "basins": [{"at": list(b.at), "objective": b.objective, "status": b.status}
                       for b in result.basins],
            "candidates": result.candidates, "balanced": result.balanced,
            "evaluations": result.evaluations, "method": result.method, "text": text}
