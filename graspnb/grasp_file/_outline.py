"""The ``[outline]`` table of a grasp file: the object's exact shape.

The table has one key, the shape's kind, whose value is a table of its fields::

    [outline]
    ellipse = {centre = [0.0, 0.0], axes = [40.0, 25.0], angle = 0.0}
    # planar: polygon, circle, ellipse, rounded_polygon, superellipse
    # spatial: ellipsoid, sphere, cylinder, box

:data:`OUTLINE_FIELDS` says what each kind takes; :func:`parse_outline` checks a table
and builds its :class:`graspnb.model.outlines.Outline` (angles in the file are in rad,
lengths in mm).
"""

from __future__ import annotations

from ..model import outlines
from ._errors import GraspFileError, _did_you_mean, _kind

_CENTRE2 = "2 finite numbers [x, y] [mm] (optional: the origin)"
_CENTRE3 = "3 finite numbers [x, y, z] [mm] (optional: the origin)"
_ANGLE = "a finite number [rad], of the a axis from x (optional: 0)"
_ROWS = ("3 rows of 3 finite numbers, orthonormal to 1e-5 (optional: the identity): the "
         "directions of the")

#: What each field of each kind of ``[outline]`` accepts.
FIELD_TEXTS = {
    "polygon": {"vertices": "at least 3 points [x, y] [mm] in order round the object (a simple "
                            "polygon)"},
    "circle": {"centre": _CENTRE2, "radius": "a finite number > 0 [mm]"},
    "ellipse": {"centre": _CENTRE2, "axes": "2 semi-axes [a, b] > 0 [mm]", "angle": _ANGLE},
    "rounded_polygon": {
        "vertices": "at least 3 points [x, y] [mm] in order round a convex polygon",
        "radius": "a finite number > 0 [mm], the arcs' radius (they must fit on the sides)"},
    "superellipse": {
        "centre": _CENTRE2, "axes": "2 semi-axes [a, b] > 0 [mm]",
        "exponent": "a finite number p >= 2 (|x/a|^p + |y/b|^p = 1; 2 is an ellipse)",
        "angle": _ANGLE},
    "ellipsoid": {"semi_axes": "3 finite numbers > 0 [mm]",
                  "axes": f"{_ROWS} semi-axes", "centre": _CENTRE3},
    "sphere": {"centre": _CENTRE3, "radius": "a finite number > 0 [mm]"},
    "cylinder": {"centre": f"{_CENTRE3}, midway between the caps",
                 "axis": "3 finite numbers, not all 0: its direction (any length)",
                 "radius": "a finite number > 0 [mm]",
                 "length": "a finite number > 0 [mm], between the caps"},
    "box": {"centre": _CENTRE3, "sides": "3 full edge lengths [lx, ly, lz] > 0 [mm]",
            "axes": f"{_ROWS} sides"},
}
#: Fields each kind needs (the others are optional).
REQUIRED = {"polygon": ("vertices",), "circle": ("radius",), "ellipse": ("axes",),
            "rounded_polygon": ("vertices", "radius"), "superellipse": ("axes", "exponent"),
            "ellipsoid": ("semi_axes",), "sphere": ("radius",),
            "cylinder": ("axis", "radius", "length"), "box": ("sides",)}
#: The fields of each kind as one text (for messages and the docs).
OUTLINE_FIELDS = {kind: "; ".join(f"{k} = {v}" for k, v in texts.items())
                  for kind, texts in FIELD_TEXTS.items()}

_DIMENSION = {2: outlines.PLANAR_KINDS, 3: outlines.SPATIAL_KINDS}
_WORDS = {2: "a planar file", 3: "a spatial file"}
# What a field's value must be: (shape, words); None is any length.
_SHAPES = {"centre": None, "vertices": (None, 2), "radius": (), "length": (), "angle": (),
           "exponent": (), "axes": None, "semi_axes": (3,), "sides": (3,), "axis": (3,)}


def _choices(dimension) -> str:
    kinds = _DIMENSION[dimension]
    return f"{_WORDS[dimension]} gives {', '.join(kinds[:-1])} or {kinds[-1]}"


def _number(value, path, field, name, accepted):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        hint = " (write inf without quotes)" if isinstance(value, str) and value.strip(
            "+- ").lower() in ("inf", "infinity", "nan") else ""
        raise GraspFileError(path, f"{name} must be {accepted}, got {_kind(value)} {value!r}"
                             f"{hint}", field=field)
    try:
        return float(value)
    except OverflowError:
        raise GraspFileError(path, f"{name} must be {accepted}, got an integer of "
                             f"{len(str(abs(value)))} digits (too large for float64)",
                             field=field) from None


def _value(value, shape, path, field, name, accepted):
    """Numbers nested as ``shape`` (None: any length), each a TOML number."""
    if shape == ():
        return _number(value, path, field, name, accepted)
    if not isinstance(value, list) or (shape[0] is not None and len(value) != shape[0]):
        got = (f"{len(value)} values" if isinstance(value, list) else
               f"{_kind(value)} {value!r}")
        raise GraspFileError(path, f"{name} must be {accepted}; got {got}", field=field)
    return [_value(v, shape[1:], path, field, name, accepted) for v in value]


def parse_outline(data, path, dimension: int) -> outlines.Outline:
    """Check the value of an ``[outline]`` table and build its outline.

    Parameters
    ----------
    data : dict
        The table as ``tomllib`` reads it: one key, the kind, whose value is a table of
        the kind's fields (:data:`OUTLINE_FIELDS`).
    path : str
        Named in error messages.
    dimension : int
        2 for a planar file, 3 for a spatial one.

    Returns
    -------
    graspnb.model.outlines.Outline

    Raises
    ------
    GraspFileError
        With ``field`` ``"outline"`` or ``"outline.KIND"`` and a one-line message saying
        what is accepted.
    """
    if dimension not in (2, 3):
        raise ValueError(f"dimension must be 2 or 3, got {dimension!r}")
    choices = _choices(dimension)
    if not isinstance(data, dict) or len(data) != 1:
        got = (f"{len(data)} keys ({', '.join(data)})" if isinstance(data, dict) and data else
               "an empty table" if isinstance(data, dict) else f"{_kind(data)} {data!r}")
        raise GraspFileError(path, f"must be a table with one shape, such as ellipse = "
                             f"{{centre = [0.0, 0.0], axes = [40.0, 25.0]}}; {choices}; got "
                             f"{got}",
                             field="outline")
    kind, spec = next(iter(data.items()))
    field = f"outline.{kind}"
    if kind not in outlines.KINDS:
        hint = _did_you_mean(kind, _DIMENSION[dimension])
        raise GraspFileError(path, f"unknown shape{hint}; {choices}", field=field)
    if kind not in _DIMENSION[dimension]:
        other = "spatial" if dimension == 2 else "planar"
        raise GraspFileError(path, f"is a {other} shape: {choices}", field=field)
    texts = FIELD_TEXTS[kind]
    if not isinstance(spec, dict):
        raise GraspFileError(path, f"must be a table {{{OUTLINE_FIELDS[kind]}}}, got "
                             f"{_kind(spec)} {spec!r}", field=field)
    for key in spec:
        if key not in texts:
            hint = _did_you_mean(key, texts)
            raise GraspFileError(path, f"unknown field {key!r}{hint}; {kind} has the fields "
                                 f"{', '.join(texts)}: {OUTLINE_FIELDS[kind]}", field=field)
    for key in REQUIRED[kind]:
        if key not in spec:
            raise GraspFileError(path, f"missing: {key} = {texts[key]}", field=field)
    values = {}
    for key, value in spec.items():
        shape = _SHAPES[key]
        if key == "centre":
            shape = (dimension,)
        elif key == "axes":
            shape = (3, 3) if dimension == 3 else (2,)
        values[key] = _value(value, shape, path, field, key, texts[key])
        if key == "vertices" and len(values[key]) < 3:
            raise GraspFileError(path, f"vertices must be at least 3 points [x, y]; got "
                                 f"{len(values[key])}", field=field)
    if "centre" in texts and "centre" not in values:
        values["centre"] = [0.0] * dimension
    try:
        return outlines.KINDS[kind](**values)
    except ValueError as err:
        raise GraspFileError(path, str(err), field=field) from None

