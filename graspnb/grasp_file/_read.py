"""Reading and checking grasp files, planar and spatial (the format is in the package's
docstring): one reader, which takes the dimension from the points."""

from __future__ import annotations

import difflib
import math
import os
import re
import stat
import tomllib
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from ..model.curvature import curvature_from_radius, inside_model, why_outside
from ..model.grasp import SMALLEST_PRELOAD, Contact, Grasp, GraspArray, Grasps
from ..model.spatial import (
    SpatialGraspArray,
    inside_model_array,
    tangent_frame,
    why_outside_spatial,
)

#: Relative equilibrium tolerance of grasp files (see the package docstring).
DEFAULT_EQUILIBRIUM_TOLERANCE = 1e-6
#: Largest grasp file read [bytes]: a FIFO, a device or a huge file is refused before reading.
MAX_FILE_BYTES = 64 * 2**20
#: Most contacts a file may hold: the report and the search stay within seconds and
#: a few hundred MB (a search evaluates about 2000 variants of the grasp).
MAX_CONTACTS = 10_000

#: The fields of a planar ``[[contact]]`` table, with what each accepts.
FIELDS = {
    "point": "2 finite numbers [mm]",
    "normal": "2 finite numbers, not both 0 (any length)",
    "finger_radius": "a number [mm]: 0 pointed, inf flat, < 0 concave",
    "object_radius": "a number [mm]: 0 a vertex, inf a flat face, < 0 concave",
    "stiffness": "a number >= 0 [N/mm] or inf (rigid)",
    "preload": "a finite number >= 0 [N]",
}
#: Optional fields of a planar ``[[contact]]`` table: a contact that sticks
#: (:mod:`graspnb.model.friction`).
FRICTION_FIELDS = {
    "friction": '"none" (the default) or "stick"',
    "tangential_stiffness": 'a number >= 0 [N/mm] or inf (rigid), with friction = "stick"',
    "rotational_stiffness": 'a number >= 0 [N mm/rad] or inf (the default: the tip does not '
                            'turn), with friction = "stick"',
}
#: The fields of a spatial ``[[contact]]`` table (points of three components).
SPATIAL_FIELDS = {
    "point": "3 finite numbers [mm]",
    "normal": "3 finite numbers, not all 0 (any length)",
    "finger_radius": "a number [mm]: 0 pointed, inf flat, else a sphere (< 0 concave)",
    "finger_radii": "2 numbers [mm], the tip's principal radii (0 sharp, inf flat, < 0 "
                    "concave), with finger_direction where they differ",
    "finger_direction": "3 finite numbers: a tangent along the first of finger_radii",
    "object_radius": "a number [mm]: 0 a vertex, inf a flat face, else a sphere (< 0 concave)",
    "object_radii": "2 numbers [mm], the object's principal radii (0 sharp, inf flat, < 0 "
                    "concave), with object_direction where they differ",
    "object_direction": "3 finite numbers: a tangent along the first of object_radii",
    "stiffness": "a number >= 0 [N/mm] or inf (rigid)",
    "preload": "a finite number >= 0 [N]",
}
#: Fields every contact gives, in either dimension (a spatial surface by one radius or two).
REQUIRED = ("point", "normal", "stiffness", "preload")
#: Largest cosine between a principal direction and the normal: numbers typed with six
#: digits are tangent to about 1e-6.
TANGENT_TOLERANCE = 1e-5
#: The shapes an optional ``[outline]`` table can give, with their fields.
OUTLINES = {
    "polygon": "vertices = [[x, y], ...] [mm], at least 3, in order round the object",
    "circle": "centre = [x, y], radius = R [mm], R > 0",
    "ellipse": "centre = [x, y], axes = [a, b] [mm] (semi-axes > 0), angle = A [rad] "
               "(optional, of the a axis from x)",
}
#: The fields of the optional ``[ellipsoid]`` table of a spatial file.
ELLIPSOID_FIELDS = {
    "semi_axes": "3 finite positive numbers [mm]",
    "axes": "3 rows of 3 numbers, orthonormal: the semi-axes' directions in frame O",
    "centre": "3 finite numbers [mm], frame O",
}
#: Relative tolerance of a contact against the ``[ellipsoid]``: its distance from the
#: surface (per the largest semi-axis), its normal's angle [rad], its object radii
#: (relative) and the sine of its object_direction's angle; numbers typed with six
#: digits meet it.
GEOMETRY_TOLERANCE = 1e-5
#: Keys allowed at the top level of a grasp file.
TOP_LEVEL = ("contact", "name", "equilibrium_tolerance", "outline", "ellipsoid")
#: Names of the net wrench's components, by dimension.
WRENCH = {2: ("(F_x, F_y, M_O)", "N, N, N mm"),
          3: ("(F_x, F_y, F_z, M_x, M_y, M_z)", "N, N mm")}


class GraspFileError(ValueError):
    """A grasp file that cannot be analysed; ``str()`` is one line naming file, contact, field.

    Attributes
    ----------
    path : str
    contact : int or str or None
        The contact number (from 1), or a text such as ``"1-3"``.
    field : str or None
    """

    def __init__(self, path, message, contact=None, field=None):
        self.path, self.contact, self.field = str(path), contact, field
        where = [self.path]
        if contact is not None:
            where.append(f"contact {contact}" if isinstance(contact, int) else
                         f"contacts {contact}")
        if field is not None:
            where.append(field)
        super().__init__(": ".join(where) + ": " + " ".join(str(message).split()))


@dataclass(frozen=True, eq=False)
class Outline:
    """The object's outline as the file gives it (for drawing and for checking the points).

    Attributes
    ----------
    kind : str
        ``'polygon'``, ``'circle'`` or ``'ellipse'``.
    points : numpy.ndarray, shape (k, 2)  [mm]
        The boundary: the polygon's vertices, or points round the circle or ellipse.
    """

    kind: str
    points: np.ndarray

    def distance(self, point) -> float:
        """Distance [mm] of a point from the boundary (to the drawn points for curves)."""
        p = np.asarray(point, dtype=float)
        a = self.points
        b = np.roll(a, -1, axis=0)
        ab = b - a
        t = np.clip(np.sum((p - a) * ab, axis=1) / np.maximum(np.sum(ab**2, axis=1), 1e-300),
                    0.0, 1.0)
        return float(np.min(np.hypot(*(a + t[:, None] * ab - p).T)))

    @property
    def size(self) -> float:
        """Largest extent [mm]."""
        return float(np.max(np.ptp(self.points, axis=0)))


@dataclass(frozen=True)
class EllipsoidTable:
    """The ``[ellipsoid]`` table: semi-axes [mm], their directions (rows), centre [mm]."""

    semi_axes: tuple
    axes: tuple
    centre: tuple


@dataclass(frozen=True, eq=False)
class GraspFile:
    """A checked grasp file, planar or spatial (:attr:`dimension`).

    Attributes
    ----------
    path : str
    name : str or None
    dimension : int
        2 (points [x, y]) or 3 (points [x, y, z]).
    grasps : GraspArray or SpatialGraspArray
        The file's grasp as an array of one, in equilibrium to ``equilibrium_tolerance``
        (unless read with ``require_equilibrium=False``); with sticking contacts, see
        :meth:`with_friction`.
    finger_radii, object_radii : tuple of tuple of float  [mm]
        As written, per contact: one radius in the plane, two principal radii in space
        (one radius is written as two equal ones). 0 sharp, inf flat, negative concave.
    finger_direction, object_direction : tuple of (tuple or None)
        In space, the first principal directions as written (None where none is given).
    equilibrium_tolerance : float
        Relative (see :meth:`graspnb.model.grasp.Grasps.equilibrium_residual`).
    sticking : tuple of bool
        Contacts with ``friction = "stick"`` (empty: none; planar files only).
    tangential_stiffness, rotational_stiffness : tuple of float  [N/mm], [N mm/rad]
        Their finger springs (0 and inf for frictionless contacts).
    outline : Outline or None
        The object's outline, if a planar file gives one.
    ellipsoid : EllipsoidTable or None
        The object, if a spatial file gives an ``[ellipsoid]`` table (checked against the
        contacts).
    text : str
        The file's text (for writing a corrected copy).
    """

    path: str
    name: str | None
    dimension: int
    grasps: Grasps
    finger_radii: tuple
    object_radii: tuple
    equilibrium_tolerance: float
    finger_direction: tuple = ()
    object_direction: tuple = ()
    sticking: tuple = ()
    tangential_stiffness: tuple = ()
    rotational_stiffness: tuple = ()
    outline: Outline | None = None
    ellipsoid: EllipsoidTable | None = None
    text: str = ""

    @property
    def spatial(self) -> bool:
        """Whether the points have three components."""
        return self.dimension == 3

    @property
    def n_contacts(self) -> int:
        return self.grasps.n_contacts

    @cached_property
    def grasp(self) -> Grasp:
        """The planar grasp as a :class:`graspnb.Grasp` (a spatial file has none: use
        :attr:`grasps`)."""
        if self.spatial:
            raise ValueError(f"{self.path} is spatial: its grasp is .grasps, a "
                             "SpatialGraspArray of one (graspnb.Grasp is planar)")
        return self.grasps.grasp(0)

    @property
    def finger_radius(self) -> tuple:
        """Planar files: each contact's finger radius [mm] as written."""
        return tuple(r[0] for r in self.finger_radii)

    @property
    def object_radius(self) -> tuple:
        """Planar files: each contact's object radius [mm] as written."""
        return tuple(r[0] for r in self.object_radii)

    @property
    def sticks(self) -> bool:
        """Whether any contact sticks."""
        return any(self.sticking)

    def with_friction(self, grasps):
        """``grasps`` (variants of this file's grasp) with this file's sticking contacts."""
        if not self.sticks:
            return grasps
        from ..model.friction import StickingGraspArray

        return StickingGraspArray.from_grasps(grasps, self.tangential_stiffness,
                                              self.rotational_stiffness, self.sticking)

    def verdict(self):
        """:func:`graspnb.assess_stability` of the file's grasp (the sticking form if a
        contact sticks), planar or spatial."""
        from ..model.stability import assess_stability

        if not self.sticks:
            return assess_stability(self.grasps)
        from ..model.friction import assess_sticking_grasp

        return assess_sticking_grasp(self.grasp, self.tangential_stiffness,
                                     self.rotational_stiffness, self.sticking)


def _kind(value) -> str:
    return {bool: "a boolean", str: "a string", list: "an array", dict: "a table"}.get(
        type(value), type(value).__name__)


def _number(value, path, contact, field, accepted):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        hint = " (write inf without quotes)" if isinstance(value, str) and value.strip(
            "+- ").lower() in ("inf", "infinity", "nan") else ""
        raise GraspFileError(path, f"must be {accepted}, got {_kind(value)} {value!r}{hint}",
                             contact, field)
    try:
        return float(value)
    except OverflowError:
        raise GraspFileError(path, f"must be {accepted}, got {value} (too large)", contact,
                             field) from None


def _vector(value, path, contact, field, accepted, d: int):
    """``d`` finite numbers; a zero vector is refused for a direction (not a point)."""
    example = "[0.0, 1.0]" if d == 2 else "[0.0, 0.0, 1.0]"
    if not isinstance(value, list) or len(value) != d:
        got = f"{len(value)} values" if isinstance(value, list) else f"{_kind(value)} {value!r}"
        extra = (f" (the points have {d}: a {'spatial' if d == 3 else 'planar'} file)"
                 if field not in ("point", None) and isinstance(value, list)
                 and len(value) in (2, 3) else "")
        raise GraspFileError(path, f"must be {accepted}, such as {example}; got {got}{extra}",
                             contact, field)
    numbers = [_number(v, path, contact, field, accepted) for v in value]
    if not all(math.isfinite(v) for v in numbers):
        raise GraspFileError(path, f"must be {accepted}, got {value!r}", contact, field)
    return numbers


def _direction(value, path, contact, field, accepted, d):
    numbers = _vector(value, path, contact, field, accepted, d)
    if not any(numbers):
        zero = "[0, 0]" if d == 2 else "[0, 0, 0]"
        what = "the line of the contact force" if field == "normal" else "a direction"
        raise GraspFileError(path, f"must not be {zero}: it is {what}", contact, field)
    return numbers


def _radius(value, path, contact, field, accepted):
    rho = _number(value, path, contact, field, accepted)
    if math.isnan(rho) or rho == -math.inf:
        raise GraspFileError(path, f"must be {accepted}, got {rho} (a flat surface is inf)",
                             contact, field)
    return rho


def _unknown_fields(table, path, number, allowed, d):
    for key in table:
        if key not in allowed:
            close = difflib.get_close_matches(key, allowed, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            if d == 3 and key in FRICTION_FIELDS:
                hint += " (friction is for planar files only)"
            if d == 2 and key in SPATIAL_FIELDS and key not in FIELDS:
                hint += " (a spatial field: a spatial file's points have 3 components)"
            listed = (f"{', '.join(FIELDS)} (and optionally {', '.join(FRICTION_FIELDS)})"
                      if d == 2 else ", ".join(SPATIAL_FIELDS))
            raise GraspFileError(path, f"unknown field{hint}; a {_words(d)} contact has the "
                                 f"fields {listed}", number, key)


def _words(d: int) -> str:
    return "planar" if d == 2 else "spatial"


@dataclass(frozen=True)
class _Parsed:
    """One contact's fields as checked (radii as written, directions None where absent)."""

    point: list
    normal: list
    finger: tuple  # (radii, direction or None)
    obj: tuple
    stiffness: float
    preload: float
    friction: tuple  # (sticks, k_t, k_r)


def _planar_surfaces(table, path, number):
    for key in ("finger_radius", "object_radius"):
        if key not in table:
            raise GraspFileError(path, f"missing: {key} = {FIELDS[key]}", number, key)
    rho_a = _radius(table["finger_radius"], path, number, "finger_radius", FIELDS["finger_radius"])
    rho_b = _radius(table["object_radius"], path, number, "object_radius", FIELDS["object_radius"])
    ka, kb = (float(v) for v in curvature_from_radius([rho_a, rho_b]))
    if not inside_model(ka, kb):
        why = why_outside(ka, kb)
        lead = "" if rho_a == 0 and rho_b == 0 else f"{rho_a:g} and {rho_b:g}: "
        raise GraspFileError(path, f"{lead}{why}, which is outside the model", number,
                             "finger_radius and object_radius")
    return ((rho_a,), None), ((rho_b,), None)


def _spatial_surface(table, path, number, which, normal):
    """``(radii (2,), direction (3,) or None)`` of the finger or the object."""
    one, two, way = f"{which}_radius", f"{which}_radii", f"{which}_direction"
    if one in table and two in table:
        raise GraspFileError(path, f"give {one} (a sphere, the same in every direction) or "
                             f"{two} (two principal radii), not both", number, f"{one} and {two}")
    if one not in table and two not in table:
        raise GraspFileError(path, f"missing: {one} = {SPATIAL_FIELDS[one]}, or {two} = "
                             f"[r1, r2] with {way}", number, one)
    if one in table:
        if way in table:
            raise GraspFileError(path, f"only with {two}: {one} is the same in every "
                                 "direction", number, way)
        rho = _radius(table[one], path, number, one, SPATIAL_FIELDS[one])
        return (rho, rho), None
    value = table[two]
    if not isinstance(value, list) or len(value) != 2:
        got = f"{len(value)} values" if isinstance(value, list) else f"{_kind(value)} {value!r}"
        raise GraspFileError(path, f"must be {SPATIAL_FIELDS[two]}, such as [20.0, 30.0]; got "
                             f"{got} (one radius for a sphere: {one} = r)", number, two)
    radii = tuple(_radius(v, path, number, two, SPATIAL_FIELDS[two]) for v in value)
    if way not in table:
        if radii[0] != radii[1]:
            raise GraspFileError(path, f"missing: the radii {radii[0]:g} and {radii[1]:g} differ, "
                                 f"so {way} = [dx, dy, dz] must say along which tangent the "
                                 "first lies", number, way)
        return radii, None
    direction = np.array(_direction(table[way], path, number, way, SPATIAL_FIELDS[way], 3))
    n = np.asarray(normal, dtype=float)
    cosine = abs(float(direction @ n)) / (np.linalg.norm(direction) * np.linalg.norm(n))
    if cosine > TANGENT_TOLERANCE:
        angle = math.degrees(math.asin(min(cosine, 1.0)))
        raise GraspFileError(path, f"is not tangent to the normal: it is {angle:.3g} degrees "
                             f"out of the tangent plane (|cos| to the normal {cosine:.2e} > "
                             f"{TANGENT_TOLERANCE:g}); give a tangent along the first radius's "
                             "principal direction", number, way)
    return radii, tuple(float(v) for v in direction)


def _contact(table, path, number, d: int) -> _Parsed:
    """Check one ``[[contact]]`` table of a file of dimension ``d``."""
    if not isinstance(table, dict):
        raise GraspFileError(path, f"must be a table of fields, got {_kind(table)}", number)
    fields = FIELDS if d == 2 else SPATIAL_FIELDS
    _unknown_fields(table, path, number, [*fields, *FRICTION_FIELDS] if d == 2 else
                    list(fields), d)
    for key in (FIELDS if d == 2 else REQUIRED):
        if key not in table:
            raise GraspFileError(path, f"missing: {key} = {fields[key]}", number, key)
    point = _vector(table["point"], path, number, "point", fields["point"], d)
    normal = _direction(table["normal"], path, number, "normal", fields["normal"], d)
    if d == 2:
        finger, obj = _planar_surfaces(table, path, number)
    else:
        finger = _spatial_surface(table, path, number, "finger", normal)
        obj = _spatial_surface(table, path, number, "object", normal)
    stiffness = _number(table["stiffness"], path, number, "stiffness", fields["stiffness"])
    if math.isnan(stiffness) or not stiffness >= 0:
        raise GraspFileError(path, f"must be {fields['stiffness']}, got {stiffness}", number,
                             "stiffness")
    preload = _number(table["preload"], path, number, "preload", fields["preload"])
    if not (math.isfinite(preload) and preload >= 0):
        raise GraspFileError(path, f"must be {fields['preload']}, got {preload}", number,
                             "preload")
    if 0 < preload < SMALLEST_PRELOAD:
        raise GraspFileError(path, f"{preload:g} N underflows: preloads between 0 and "
                             f"{SMALLEST_PRELOAD:g} N lose their digits in float64; give forces "
                             "in a smaller unit", number, "preload")
    friction = _friction(table, path, number) if d == 2 else (False, 0.0, math.inf)
    return _Parsed(point, normal, finger, obj, stiffness, preload, friction)


def _friction(table, path, number):
    """``(sticks, k_t, k_r)`` of a contact: frictionless unless ``friction = "stick"``."""
    kind = table.get("friction", "none")
    if kind not in ("none", "stick"):
        raise GraspFileError(path, f"must be {FRICTION_FIELDS['friction']}, got {_kind(kind)} "
                             f"{kind!r}", number, "friction")
    if kind == "none":
        for key in ("tangential_stiffness", "rotational_stiffness"):
            if key in table:
                raise GraspFileError(path, 'only with friction = "stick": a frictionless '
                                     "contact has no finger stiffness but the normal one",
                                     number, key)
        return False, 0.0, math.inf
    if "tangential_stiffness" not in table:
        raise GraspFileError(path, "missing: tangential_stiffness = "
                             f"{FRICTION_FIELDS['tangential_stiffness']}", number,
                             "tangential_stiffness")
    values = []
    for key in ("tangential_stiffness", "rotational_stiffness"):
        value = _number(table.get(key, math.inf), path, number, key, FRICTION_FIELDS[key])
        if math.isnan(value) or not value >= 0:
            raise GraspFileError(path, f"must be {FRICTION_FIELDS[key]}, got {value}", number,
                                 key)
        values.append(value)
    return True, values[0], values[1]


def dimension(tables, path) -> int:
    """2 (planar) or 3 (spatial): the number of components of the points, the same for all.

    A contact whose point is malformed is left to the contact's checks, which say why.
    """
    sizes = [len(t["point"]) if isinstance(t, dict) and isinstance(t.get("point"), list)
             and len(t["point"]) in (2, 3) else None for t in tables]
    known = [(i, s) for i, s in enumerate(sizes, start=1) if s is not None]
    if not known:
        return 2
    first, size = known[0]
    for i, s in known[1:]:
        if s != size:
            raise GraspFileError(path, f"has {s} components but contact {first}'s has {size}: a "
                                 "file is planar (every point [x, y]) or spatial (every point "
                                 "[x, y, z]), not both", i, "point")
    return size


# --- outlines ------------------------------------------------------------------------


def _outline(data, path) -> Outline | None:
    if data is None:
        return None
    if not isinstance(data, dict) or len(data) != 1 or next(iter(data)) not in OUTLINES:
        shapes = "; ".join(f"{k} = {{{v}}}" for k, v in OUTLINES.items())
        raise GraspFileError(path, f"must be a table with one of: {shapes}", field="outline")
    kind, spec = next(iter(data.items()))
    field = f"outline.{kind}"

    def vector(value, accepted):
        return _vector(value, path, None, field, accepted, 2)

    if kind == "polygon":
        if not isinstance(spec, dict) or set(spec) != {"vertices"}:
            raise GraspFileError(path, f"must be {{{OUTLINES[kind]}}}", field=field)
        vertices = spec["vertices"]
        if not isinstance(vertices, list) or len(vertices) < 3:
            raise GraspFileError(path, f"vertices must be at least 3 points [x, y], got "
                                 f"{_kind(vertices)}", field=field)
        return Outline(kind, np.array([vector(v, "2 finite numbers [mm]") for v in vertices]))
    allowed = {"circle": {"centre", "radius"}, "ellipse": {"centre", "axes", "angle"}}[kind]
    required = {"circle": {"centre", "radius"}, "ellipse": {"centre", "axes"}}[kind]
    if not isinstance(spec, dict) or not required <= set(spec) <= allowed:
        raise GraspFileError(path, f"must be {{{OUTLINES[kind]}}}", field=field)
    centre = np.array(vector(spec["centre"], "2 finite numbers [mm]"))
    if kind == "circle":
        radius = _number(spec["radius"], path, None, field, "a radius > 0 [mm]")
        if not (math.isfinite(radius) and radius > 0):
            raise GraspFileError(path, f"radius must be finite and > 0 [mm], got {radius}",
                                 field=field)
        axes, angle = (radius, radius), 0.0
    else:
        axes = vector(spec["axes"], "2 semi-axes > 0 [mm]")
        if not all(a > 0 for a in axes):
            raise GraspFileError(path, f"axes must be 2 semi-axes > 0 [mm], got {axes}",
                                 field=field)
        angle = _number(spec.get("angle", 0.0), path, None, field, "an angle [rad]")
        if not math.isfinite(angle):
            raise GraspFileError(path, f"angle must be finite [rad], got {angle}", field=field)
    t = np.linspace(0.0, 2 * np.pi, 720, endpoint=False)
    c, s = math.cos(angle), math.sin(angle)
    local = np.c_[axes[0] * np.cos(t), axes[1] * np.sin(t)]
    return Outline(kind, centre + local @ np.array([[c, s], [-s, c]]))


def _ellipsoid_vector(value, path, field, positive=False):
    accepted = ELLIPSOID_FIELDS[field]
    if not isinstance(value, list) or len(value) != 3:
        got = f"{len(value)} values" if isinstance(value, list) else f"{_kind(value)} {value!r}"
        raise GraspFileError(path, f"must be {accepted}; got {got}", field=f"ellipsoid.{field}")
    numbers = np.array([_number(v, path, None, f"ellipsoid.{field}", accepted) for v in value])
    if not np.all(np.isfinite(numbers)) or (positive and not np.all(numbers > 0)):
        raise GraspFileError(path, f"must be {accepted}, got {value!r}",
                             field=f"ellipsoid.{field}")
    return numbers


def parse_ellipsoid(table, path) -> EllipsoidTable:
    """Check an ``[ellipsoid]`` table (its fields alone).

    Raises
    ------
    GraspFileError
    """
    if not isinstance(table, dict):
        raise GraspFileError(path, f"must be a table with {', '.join(ELLIPSOID_FIELDS)}, got "
                             f"{_kind(table)}", field="ellipsoid")
    for key in table:
        if key not in ELLIPSOID_FIELDS:
            close = difflib.get_close_matches(key, ELLIPSOID_FIELDS, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise GraspFileError(path, f"unknown field{hint}; [ellipsoid] has the fields "
                                 f"{', '.join(ELLIPSOID_FIELDS)}", field=f"ellipsoid.{key}")
    if "semi_axes" not in table:
        raise GraspFileError(path, f"missing: semi_axes = {ELLIPSOID_FIELDS['semi_axes']}",
                             field="ellipsoid.semi_axes")
    semi = _ellipsoid_vector(table["semi_axes"], path, "semi_axes", positive=True)
    axes = np.eye(3)
    if "axes" in table:
        rows = table["axes"]
        if not isinstance(rows, list) or len(rows) != 3:
            raise GraspFileError(path, f"must be {ELLIPSOID_FIELDS['axes']}, got {rows!r}",
                                 field="ellipsoid.axes")
        axes = np.array([_ellipsoid_vector(r, path, "axes") for r in rows])
        error = float(np.abs(axes @ axes.T - np.eye(3)).max())
        if not error <= GEOMETRY_TOLERANCE:
            raise GraspFileError(path, f"must be {ELLIPSOID_FIELDS['axes']}: A A^T is off the "
                                 f"identity by {error:.2e} > {GEOMETRY_TOLERANCE:g}",
                                 field="ellipsoid.axes")
    centre = _ellipsoid_vector(table.get("centre", [0.0, 0.0, 0.0]), path, "centre")
    return EllipsoidTable(tuple(map(float, semi)), tuple(tuple(map(float, r)) for r in axes),
                          tuple(map(float, centre)))


def check_on_ellipsoid(ellipsoid: EllipsoidTable, point, normal, object_radii,
                       object_direction, path):
    """Refuse a contact whose point, normal or object radii are not the ellipsoid's there.

    Parameters
    ----------
    point, normal : array_like, shape (n, 3)
        [mm]; unit inward normals.
    object_radii : array_like, shape (n, 2)  [mm]
    object_direction : sequence of (array or None)
        As written (None: none given).
    """
    from ..studies.ellipsoids import surface_geometry

    semi = np.array(ellipsoid.semi_axes)
    Q = np.array(ellipsoid.axes).T  # columns: the axes
    c = np.array(ellipsoid.centre)
    x = (np.asarray(point) - c) @ Q / semi  # on the unit sphere if on the surface
    level = np.linalg.norm(x, axis=1)
    # Distance from the surface along the ray from the centre, per the largest semi-axis.
    gap = np.abs(1.0 - 1.0 / np.maximum(level, 1e-300)) * np.linalg.norm(
        np.asarray(point) - c, axis=1) / semi.max()
    for i in np.flatnonzero(~(gap <= GEOMETRY_TOLERANCE)):
        raise GraspFileError(path, f"is {gap[i] * semi.max():.3g} mm off the [ellipsoid]'s "
                             f"surface (> {GEOMETRY_TOLERANCE:g} of its largest semi-axis)",
                             int(i) + 1, "point")
    on = c + (x / level[:, None] * semi) @ Q.T
    n, radii, first = surface_geometry(semi, Q, c, on[None])
    n, radii, first = n[0], radii[0], first[0]
    angle = np.arccos(np.clip(np.sum(n * normal, axis=1), -1.0, 1.0))
    for i in np.flatnonzero(~(angle <= GEOMETRY_TOLERANCE)):
        raise GraspFileError(path, f"is {angle[i]:.3g} rad from the [ellipsoid]'s inward normal "
                             f"there {np.round(n[i], 9).tolist()} (> {GEOMETRY_TOLERANCE:g})",
                             int(i) + 1, "normal")
    given = np.sort(np.asarray(object_radii, dtype=float), axis=1)
    relative = np.abs(given / radii - 1.0)
    for i in np.flatnonzero(~np.all(relative <= GEOMETRY_TOLERANCE, axis=1)):
        raise GraspFileError(path, f"are {np.asarray(object_radii)[i].tolist()} mm, the "
                             f"[ellipsoid]'s there are {np.round(radii[i], 9).tolist()} mm "
                             f"(off by {relative[i].max():.2e} > {GEOMETRY_TOLERANCE:g})",
                             int(i) + 1, "object_radii")
    for i, d in enumerate(object_direction):
        # A direction means something only where the radii differ (an umbilic has none).
        if d is None or abs(radii[i, 1] / radii[i, 0] - 1.0) < 1e-3:
            continue
        written = np.asarray(object_radii)[i]
        along = first[i] if written[0] <= written[1] else np.cross(n[i], first[i])
        u = np.asarray(d, dtype=float) / np.linalg.norm(d)
        sine = float(np.linalg.norm(np.cross(u, along)))
        if not sine <= GEOMETRY_TOLERANCE:
            raise GraspFileError(path, f"is {math.degrees(math.asin(min(sine, 1.0))):.3g} "
                                 "degrees from the [ellipsoid]'s principal direction of the "
                                 f"first radius there {np.round(along, 9).tolist()}",
                                 i + 1, "object_direction")


# --- the grasp -----------------------------------------------------------------------


def _planar_grasps(parsed, path, tolerance) -> GraspArray:
    contacts = []
    for i, c in enumerate(parsed, start=1):
        (rho_a,), (rho_b,) = c.finger[0], c.obj[0]
        ka, kb = (float(v) for v in curvature_from_radius([rho_a, rho_b]))
        try:
            contacts.append(Contact(c.point, c.normal, ka, kb, c.stiffness, c.preload))
        except ValueError as err:  # pragma: no cover - every field was checked
            raise GraspFileError(path, str(err), i) from None
    return Grasp(contacts, tolerance).as_array()


def _spatial_grasps(parsed, path, tolerance, ellipsoid) -> SpatialGraspArray:
    point, normal = (np.array([getattr(c, k) for c in parsed]) for k in ("point", "normal"))
    unit = normal / np.linalg.norm(normal, axis=1, keepdims=True)
    frame = tangent_frame(unit)

    def axes(which):
        given = [getattr(c, which)[1] for c in parsed]
        out = np.array([frame[i, :, 0] if d is None else d for i, d in enumerate(given)])
        local = np.einsum("nk,nkj->nj", out, frame[:, :, :2])
        return out, given, local / np.linalg.norm(local, axis=1, keepdims=True)

    (finger_axis, _, finger_local), (object_axis, object_given, object_local) = (
        axes("finger"), axes("obj"))
    finger_radii = np.array([c.finger[0] for c in parsed])
    object_radii = np.array([c.obj[0] for c in parsed])
    if ellipsoid is not None:
        check_on_ellipsoid(ellipsoid, point, unit, object_radii, object_given, path)
    inside = inside_model_array(finger_radii, finger_local, object_radii, object_local)
    if not inside.all():
        i = int(np.flatnonzero(~inside)[0])
        raise GraspFileError(path, why_outside_spatial(finger_radii[i], finger_local[i],
                                                       object_radii[i], object_local[i]),
                             i + 1, "finger and object radii")
    try:
        return SpatialGraspArray(point[None], unit[None], finger_radii[None],
                                 object_radii[None], np.array([[c.stiffness for c in parsed]]),
                                 np.array([[c.preload for c in parsed]]), finger_axis[None],
                                 object_axis[None], tolerance)
    except ValueError as err:  # pragma: no cover - every field was checked above
        raise GraspFileError(path, str(err)) from None


def _syntax_error(path, err, text):
    message = str(err)
    line = re.search(r"line (\d+)", message)
    number = int(line.group(1)) if line else text.count("\n") + 1
    return GraspFileError(path, f"line {number}: TOML syntax error: {message}")


def parse_grasp(text: str, path="<string>", equilibrium_tolerance=None,
                require_equilibrium: bool = True) -> GraspFile:
    """Check the text of a grasp file, planar or spatial, and build its grasp.

    A file whose points have three components is spatial; every contact of a file has
    points of the same size.

    Parameters
    ----------
    text : str
        TOML (a leading byte-order mark is allowed).
    path : str
        Named in error messages.
    equilibrium_tolerance : float, optional
        Overrides the file's (and the default ``DEFAULT_EQUILIBRIUM_TOLERANCE``).
    require_equilibrium : bool
        Refuse preloads that do not balance (False: keep them, for
        :func:`graspnb.grasp_file.balance`).

    Raises
    ------
    GraspFileError
    """
    text = text.removeprefix("\ufeff")  # editors on Windows write one
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise _syntax_error(path, err, text) from None
    except RecursionError:
        raise GraspFileError(path, "its TOML is nested too deeply to read (arrays or tables "
                             "within each other); a grasp file nests at most three levels"
                             ) from None
    except ValueError as err:  # an integer of more digits than Python converts, say
        raise GraspFileError(path, f"cannot be read as TOML: {err}") from None
    for key in data:
        if key not in TOP_LEVEL:
            close = difflib.get_close_matches(key, TOP_LEVEL, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise GraspFileError(path, f"unknown key at the top level{hint}; allowed: "
                                 f"{', '.join(TOP_LEVEL)}", field=key)
    name = data.get("name")
    if name is not None and not isinstance(name, str):
        raise GraspFileError(path, f"must be a string, got {_kind(name)}", field="name")
    tolerance = data.get("equilibrium_tolerance", DEFAULT_EQUILIBRIUM_TOLERANCE)
    field = "equilibrium_tolerance"
    if equilibrium_tolerance is not None:
        tolerance, field = equilibrium_tolerance, "--equilibrium-tolerance"
    tolerance = _number(tolerance, path, None, field, "a number in [0, 1)")
    if not 0 <= tolerance < 1:
        raise GraspFileError(path, f"must be a number in [0, 1) (relative), got {tolerance}",
                             field=field)
    tables = data.get("contact")
    if tables is None or tables == []:
        raise GraspFileError(path, "no contacts: add one [[contact]] table per contact, with "
                             f"the fields {', '.join(FIELDS)}")
    if not isinstance(tables, list):
        raise GraspFileError(path, "must be an array of tables: write [[contact]] (two "
                             "brackets) above each contact", field="contact")
    if len(tables) > MAX_CONTACTS:
        raise GraspFileError(path, f"{len(tables)} contacts: at most {MAX_CONTACTS} are "
                             "analysed (a --critical search evaluates about 2000 variants of "
                             "the grasp); split the grasp or use graspnb.GraspArray in Python",
                             field="contact")
    d = dimension(tables, path)
    if d == 3 and "outline" in data:
        raise GraspFileError(path, "is for planar files only (a polygon, circle or ellipse "
                             "in the plane); remove it from this spatial file", field="outline")
    if d == 2 and "ellipsoid" in data:
        raise GraspFileError(path, "is for spatial files only (the whole object, for "
                             "--simulate); a planar file gives an [outline]", field="ellipsoid")
    outline = _outline(data.get("outline"), path) if d == 2 else None
    ellipsoid = (parse_ellipsoid(data["ellipsoid"], path) if d == 3 and "ellipsoid" in data
                 else None)
    parsed = [_contact(table, path, i, d) for i, table in enumerate(tables, start=1)]
    grasps = (_planar_grasps(parsed, path, tolerance) if d == 2 else
              _spatial_grasps(parsed, path, tolerance, ellipsoid))
    n = len(parsed)
    if require_equilibrium and not grasps.in_equilibrium()[0]:
        wrench = ", ".join(f"{v:.6g}" for v in grasps.net_wrench()[0] + 0.0)
        names, units = WRENCH[d]
        hint = ("three lines of action must meet in one point (or be parallel), and "
                if d == 2 and n == 3 else "")
        raise GraspFileError(
            path, f"the preloads are not in equilibrium: net wrench {names} about O = "
            f"({wrench}) {units}, relative residual {grasps.equilibrium_residual()[0]:.2e} > "
            f"equilibrium_tolerance {tolerance:g}; {hint}the preloads must balance: "
            f"`python -m graspnb balance {path}` prints preloads that do",
            "1" if n == 1 else f"1-{n}", "preload")
    if outline is not None:
        for i, c in enumerate(parsed, start=1):
            gap = outline.distance(c.point)
            if gap > 1e-3 * outline.size:
                raise GraspFileError(path, f"is {gap:.4g} mm from the outline "
                                     f"({outline.kind}); a contact lies on the object's "
                                     "boundary", i, "point")
    friction = [c.friction for c in parsed]
    sticking = tuple(f[0] for f in friction) if any(f[0] for f in friction) else ()
    return GraspFile(
        str(path), name, d, grasps, tuple(c.finger[0] for c in parsed),
        tuple(c.obj[0] for c in parsed), tolerance,
        tuple(c.finger[1] for c in parsed) if d == 3 else (),
        tuple(c.obj[1] for c in parsed) if d == 3 else (),
        sticking, tuple(f[1] for f in friction) if sticking else (),
        tuple(f[2] for f in friction) if sticking else (), outline, ellipsoid, text)


def read_grasp_file(path, equilibrium_tolerance=None, require_equilibrium: bool = True):
    """Read and check a grasp file, planar or spatial (see :mod:`graspnb.grasp_file`).

    Returns
    -------
    GraspFile

    Raises
    ------
    GraspFileError
        For every problem, with a one-line message naming the file, the contact
        and the field.
    """
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode) and not stat.S_ISDIR(info.st_mode):
            raise GraspFileError(path, "is not a regular file (a device, a pipe or a socket); "
                                 "give a grasp file")
        if info.st_size > MAX_FILE_BYTES:
            raise GraspFileError(path, f"is {info.st_size / 2**20:.0f} MB; a grasp file of at "
                                 f"most {MAX_FILE_BYTES // 2**20} MB is read (10,000 contacts "
                                 "take about 2 MB)")
        text = Path(path).read_bytes().decode("utf-8")
    except (OSError, UnicodeDecodeError) as err:
        reason = err.strerror if isinstance(err, OSError) and err.strerror else str(err)
        raise GraspFileError(path, f"cannot read the file: {reason}") from None
    return parse_grasp(text, path, equilibrium_tolerance, require_equilibrium)
