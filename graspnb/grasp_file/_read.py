"""Reading and checking grasp files, planar and spatial (the format is in the package's
docstring): one reader, which takes the dimension from the points."""

from __future__ import annotations

import math
import os
import re
import stat
import tomllib
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from ..model import outlines
from ..model.curvature import curvature_from_radius, inside_model, why_outside
from ..model.grasp import MAX_PRELOAD, SMALLEST_PRELOAD, Contact, Grasp, GraspArray, Grasps
from ..model.spatial import (
    SpatialGraspArray,
    inside_model_array,
    tangent_frame,
    why_outside_spatial,
)
from ._errors import GraspFileError, _did_you_mean, _kind
from ._outline import parse_outline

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
#: Optional fields of a ``[[contact]]`` table of a file with an ``[outline]``: the contact
#: placed on it, its point, inward normal and object radius (radii) filled in exactly.
PLACEMENT_FIELDS = {
    "at": "the direction of a ray from the outline's centre, in degrees: a polar angle in "
          "a planar file, [azimuth, elevation] in a spatial one; where it meets the boundary",
    "vertex": "a polygon's vertex, numbered from 1 in the order of its vertices",
}
#: The relative tolerance of a contact against the ``[outline]`` (every field; see
#: :meth:`graspnb.model.outlines.Outline.check`): numbers typed with six or seven digits
#: meet it. A file may set its own with a top-level ``geometry_tolerance``.
GEOMETRY_TOLERANCE = outlines.TOLERANCE
#: Keys allowed at the top level of a grasp file.
TOP_LEVEL = ("contact", "name", "equilibrium_tolerance", "geometry_tolerance", "outline",
             "ellipsoid")
#: Names of the net wrench's components, by dimension.
WRENCH = {2: ("(F_x, F_y, M)", "N, N, N mm"),
          3: ("(F_x, F_y, F_z, M_x, M_y, M_z)", "N, N mm")}


@dataclass(frozen=True, eq=False)
class GraspFile:
    """A checked grasp file, planar or spatial (``dimension``).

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
    outline : graspnb.model.outlines.Outline or None
        The object's exact outline, if the file gives one (``[outline]``, or a spatial
        file's ``[ellipsoid]`` table); every contact agrees with it to
        ``geometry_tolerance``.
    geometry_tolerance : float
        Relative (:meth:`graspnb.model.outlines.Outline.check`).
    placed : tuple of (int, str, value, Place)
        The contacts placed on the outline: the contact's number (from 1), the field
        (``'at'`` or ``'vertex'``) and its value, and the place whose point, normal and
        object radius (radii) the contact was given.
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
    outline: outlines.Outline | None = None
    geometry_tolerance: float = GEOMETRY_TOLERANCE
    placed: tuple = ()
    text: str = ""

    @property
    def ellipsoid(self) -> outlines.Ellipsoid | None:
        """The outline as an ellipsoid (semi-axes, axes as rows, centre), if it is one or a
        sphere: the object MuJoCo's check needs; None otherwise."""
        o = self.outline
        if o is None or o.kind not in ("ellipsoid", "sphere"):
            return None
        return o if o.kind == "ellipsoid" else outlines.Ellipsoid((o.radius,) * 3, None,
                                                                 o.centre)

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
        ``grasps``)."""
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
        contact sticks), planar or spatial; a marginal verdict is decided beyond second
        order on the ``[outline]`` where the file gives one."""
        from ..model.stability import assess_stability

        if not self.sticks:
            return assess_stability(self.grasps, outline=self.outline)
        from ..model.friction import assess_sticking_grasp

        return assess_sticking_grasp(self.grasp, self.tangential_stiffness,
                                     self.rotational_stiffness, self.sticking)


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
            hint = _did_you_mean(key, allowed)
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
    if preload > MAX_PRELOAD:
        raise GraspFileError(path, f"{preload:g} N is more than {MAX_PRELOAD:g} N: its products "
                             "with the radii and positions overflow float64; give forces in a "
                             "larger unit", number, "preload")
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


def dimension(tables, path, outline=None) -> int:
    """2 (planar) or 3 (spatial): the number of components of the points, the same for all.

    Without points (every contact placed with ``at``), the outline's kind says. A contact
    whose point is malformed is left to the contact's checks, which say why.
    """
    sizes = [len(t["point"]) if isinstance(t, dict) and isinstance(t.get("point"), list)
             and len(t["point"]) in (2, 3) else None for t in tables]
    known = [(i, s) for i, s in enumerate(sizes, start=1) if s is not None]
    kind = next(iter(outline)) if isinstance(outline, dict) and len(outline) == 1 else None
    if not known:
        return 3 if kind in outlines.SPATIAL_KINDS else 2
    first, size = known[0]
    for i, s in known[1:]:
        if s != size:
            raise GraspFileError(path, f"has {s} components but contact {first}'s has {size}: a "
                                 "file is planar (every point [x, y]) or spatial (every point "
                                 "[x, y, z]), not both", i, "point")
    return size


# --- the grasp -----------------------------------------------------------------------


def _planar_grasps(parsed, path, tolerance) -> GraspArray:
    contacts = []
    for i, c in enumerate(parsed, start=1):
        (rho_a,), (rho_b,) = c.finger[0], c.obj[0]
        ka, kb = (float(v) for v in curvature_from_radius([rho_a, rho_b]))
        try:
            contacts.append(Contact(c.point, c.normal, ka, kb, c.stiffness, c.preload))
        except ValueError as err:  # a position past the model's bound, say
            raise GraspFileError(path, str(err), i, "point") from None
    try:
        return Grasp(contacts, tolerance).as_array()
    except ValueError as err:  # contacts too close together for float64
        raise GraspFileError(path, str(err), f"1-{len(contacts)}", "point") from None


def _spatial_grasps(parsed, path, tolerance) -> SpatialGraspArray:
    point, normal = (np.array([getattr(c, k) for c in parsed]) for k in ("point", "normal"))
    unit = normal / np.linalg.norm(normal, axis=1, keepdims=True)
    frame = tangent_frame(unit)

    def axes(which):
        given = [getattr(c, which)[1] for c in parsed]
        out = np.array([frame[i, :, 0] if d is None else d for i, d in enumerate(given)])
        local = np.einsum("nk,nkj->nj", out, frame[:, :, :2])
        return out, given, local / np.linalg.norm(local, axis=1, keepdims=True)

    (finger_axis, _, finger_local), (object_axis, _, object_local) = (
        axes("finger"), axes("obj"))
    finger_radii = np.array([c.finger[0] for c in parsed])
    object_radii = np.array([c.obj[0] for c in parsed])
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
    except ValueError as err:  # positions past the model's bounds
        raise GraspFileError(path, str(err), f"1-{len(parsed)}", "point") from None


def not_in_equilibrium(grasps, path) -> GraspFileError:
    """The error of a file whose preloads do not balance: the net wrench about the contacts'
    centroid (what the residual measures) and what to do."""
    d, n = grasps.dimension, grasps.n_contacts
    wrench = ", ".join(f"{v:.6g}" for v in grasps.net_wrench("centroid")[0] + 0.0)
    names, units = WRENCH[d]
    hint = ("three lines of action must meet in one point (or be parallel), and "
            if d == 2 and n == 3 else "")
    return GraspFileError(
        path, f"the preloads are not in equilibrium: net wrench {names} about the contacts' "
        f"centroid = ({wrench}) {units}, relative residual "
        f"{grasps.equilibrium_residual()[0]:.2e} > equilibrium_tolerance "
        f"{grasps.equilibrium_tolerance:g}; {hint}the preloads must balance: "
        f"`python -m graspnb balance {path}` prints preloads that do",
        1 if n == 1 else f"1-{n}", "preload")


def _outline_table(data, path):
    """The ``[outline]`` table's value, or a spatial file's ``[ellipsoid]`` as one (the
    older form of ``[outline] ellipsoid = {...}``); None without either."""
    if "outline" in data and "ellipsoid" in data:
        raise GraspFileError(path, "give the object once: [outline] (ellipsoid = {...} in "
                             "space) or the older [ellipsoid] table, not both", field="ellipsoid")
    if "ellipsoid" in data:
        return {"ellipsoid": data["ellipsoid"]}
    return data.get("outline")


def _geometry_tolerance(data, path) -> float:
    value = data.get("geometry_tolerance", GEOMETRY_TOLERANCE)
    accepted = "a number in [0, 1) (relative)"
    tolerance = _number(value, path, None, "geometry_tolerance", accepted)
    if not 0 <= tolerance < 1:
        raise GraspFileError(path, f"must be {accepted}, got {tolerance}",
                             field="geometry_tolerance")
    return tolerance


def _placed(table, path, number, d, outline, tolerance):
    """A contact given by its place on the outline (``at`` or ``vertex``): the table with
    the place's point, normal and object radius (radii) filled in where it gives none, and
    ``(field, value, place)`` (None for a contact given in full)."""
    if not isinstance(table, dict) or not ({"at", "vertex"} & set(table)):
        return table, None
    if "at" in table and "vertex" in table:
        raise GraspFileError(path, "give at (a direction from the outline's centre) or vertex "
                             "(a polygon's vertex), not both", number, "at and vertex")
    field = "at" if "at" in table else "vertex"
    if outline is None:
        raise GraspFileError(path, f"needs an [outline] to place the contact on: "
                             f"{field} = {PLACEMENT_FIELDS[field]}", number, field)
    value = table[field]
    try:
        if field == "vertex":
            if outline.kind != "polygon":
                raise ValueError(f"is for a polygon's vertices; this outline is a "
                                 f"{outline.kind.replace('_', ' ')} (place on it with at)")
            if isinstance(value, bool) or not isinstance(value, int):
                raise ValueError(f"must be a vertex number from 1, got {_kind(value)} {value!r}")
            place = outline.vertex(value)
        else:
            if d == 2 and (isinstance(value, bool) or not isinstance(value, (int, float))):
                raise ValueError(f"must be a polar angle [degrees] in a planar file, got "
                                 f"{_kind(value)} {value!r}")
            if d == 3 and not (isinstance(value, list) and len(value) == 2 and all(
                    isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
                raise ValueError(f"must be [azimuth, elevation] [degrees] in a spatial file, "
                                 f"got {_kind(value)} {value!r}")
            place = outline.place(value)
    except (ValueError, OverflowError) as err:
        raise GraspFileError(path, str(err), number, field) from None
    filled = {k: v for k, v in table.items() if k not in ("at", "vertex")}
    if place.feature == "notch":
        raise GraspFileError(path, "lands on a notch of the outline (a reflex vertex, a sharp "
                             "concave corner), which has no radius in the model: no finger "
                             "touching it is inside the model", number, field)
    if "point" in table:  # given as well: it must be the place's
        point = _vector(table["point"], path, number, "point",
                        (FIELDS if d == 2 else SPATIAL_FIELDS)["point"], d)
        gap = float(np.linalg.norm((np.asarray(point) - place.point) / outline.size))
        if not gap <= tolerance:
            raise GraspFileError(path, f"is {_shown(point)}, but {field} = {value!r} places the "
                                 f"contact at {_shown(place.point)} (off by {gap:.3g} > "
                                 f"geometry_tolerance {tolerance:g}); leave point out to take "
                                 "the place's", number, "point")
    if place.normal is None:
        if "normal" not in table:
            cone = ", ".join(str([round(float(x), 6) + 0.0 for x in g])
                             for g in place.normal_cone)
            article = "an" if place.feature[0] in "aeiou" else "a"
            raise GraspFileError(path, f"lands on {article} {place.feature} of the outline, "
                                 "which has no normal: give the contact's normal, a direction "
                                 f"between the faces' inward normals {cone}", number, "normal")
        normal = _direction(table["normal"], path, number, "normal",
                            (FIELDS if d == 2 else SPATIAL_FIELDS)["normal"], d)
        try:
            place = place.with_normal(normal, tolerance)
        except ValueError as err:
            raise GraspFileError(path, str(err), number, "normal") from None
    filled.setdefault("point", [float(v) for v in place.point])
    filled.setdefault("normal", [float(v) for v in place.normal])
    given = {"object_radius", "object_radii", "object_direction"} & set(table)
    if not given:
        if d == 2:
            filled["object_radius"] = float(place.object_radius)
        else:
            r1, r2 = (float(r) for r in place.object_radii)
            if r1 == r2:
                filled["object_radius"] = r1
            else:
                filled["object_radii"] = [r1, r2]
                filled["object_direction"] = [float(v) for v in place.object_direction]
    return filled, (field, value, place)


def _check_on_outline(outline, c: _Parsed, path, number, tolerance, placed=False) -> None:
    """Refuse a contact whose point, normal or object radius (radii, direction) is not the
    outline's there: one line naming the field, the value given and the outline's.

    ``placed``: the contact was placed with ``at`` or ``vertex`` and gave some of these
    fields too (what it did not give is the place's, exactly)."""
    radii = c.obj[0][0] if outline.dimension == 2 else c.obj[0]
    direction = c.obj[1] if outline.dimension == 3 else None
    found = outline.check(c.point, c.normal, radii, direction, tolerance)
    if found and found[0].field != "point" and outline.nearest(c.point).feature == "notch":
        raise GraspFileError(path, "lies on a notch of the outline (a reflex vertex, a sharp "
                             "concave corner), which has no radius in the model: no finger "
                             "touching it is inside the model", number, "point")
    if found:
        first = found[0]
        field = "object_radius" if first.field == "object_radii" and c.obj[0][0] == c.obj[0][
            1] and outline.dimension == 3 else first.field
        given = first.given
        if field == "object_radius" and outline.dimension == 3:
            given = given[0]  # one radius, the same in every direction
        raise GraspFileError(path, f"is {_shown(given)}, but the outline's "
                             f"({outline.kind.replace('_', ' ')}) there is "
                             f"{_shown(first.on_outline)} (off by {first.error:.3g} > "
                             f"geometry_tolerance {tolerance:g}); "
                             + ("leave it out: the place gives the outline's" if placed else
                                "give the outline's value, or place the contact with at"),
                             number, field)


def _shown(value) -> str:
    """A value of a disagreement, as numbers of 7 digits."""
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_shown(v) for v in value) + "]"
    if value is None:
        return "none"
    return f"{float(value):.7g}"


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
    data = toml_data(text, path)
    for key in data:
        if key not in TOP_LEVEL:
            hint = _did_you_mean(key, TOP_LEVEL)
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
    outline_data = _outline_table(data, path)
    d = dimension(tables, path, outline_data)
    outline = None if outline_data is None else parse_outline(outline_data, path, d)
    geometry = _geometry_tolerance(data, path)
    placed, checked = [], []
    for i, table in enumerate(tables, start=1):
        table, place = _placed(table, path, i, d, outline, geometry)
        if place is not None:
            placed.append((i, *place))
        checked.append(table)
    parsed = [_contact(table, path, i, d) for i, table in enumerate(checked, start=1)]
    if outline is not None:
        geometric = {"point", "normal", "object_radius", "object_radii", "object_direction"}
        placed_given = {i: bool(geometric & set(tables[i - 1])) for i, *_ in placed}
        for i, c in enumerate(parsed, start=1):
            if placed_given.get(i, True):  # a place's own values are exact
                _check_on_outline(outline, c, path, i, geometry, i in placed_given)
    grasps = (_planar_grasps(parsed, path, tolerance) if d == 2 else
              _spatial_grasps(parsed, path, tolerance))
    if require_equilibrium and not grasps.in_equilibrium()[0]:
        raise not_in_equilibrium(grasps, path)
    friction = [c.friction for c in parsed]
    sticking = tuple(f[0] for f in friction) if any(f[0] for f in friction) else ()
    return GraspFile(
        str(path), name, d, grasps, tuple(c.finger[0] for c in parsed),
        tuple(c.obj[0] for c in parsed), tolerance,
        tuple(c.finger[1] for c in parsed) if d == 3 else (),
        tuple(c.obj[1] for c in parsed) if d == 3 else (),
        sticking, tuple(f[1] for f in friction) if sticking else (),
        tuple(f[2] for f in friction) if sticking else (), outline, geometry, tuple(placed),
        text)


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
    return parse_grasp(file_text(path), path, equilibrium_tolerance, require_equilibrium)


def file_text(path, what="a grasp file") -> str:
    """The text of a file of the package's TOML formats, read only when it is a regular
    file of at most :data:`MAX_FILE_BYTES` (a FIFO, a device or a huge file is refused
    before reading)."""
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode) and not stat.S_ISDIR(info.st_mode):
            raise GraspFileError(path, "is not a regular file (a device, a pipe or a socket); "
                                 f"give {what}")
        if info.st_size > MAX_FILE_BYTES:
            raise GraspFileError(path, f"is {info.st_size / 2**20:.0f} MB; {what} of at "
                                 f"most {MAX_FILE_BYTES // 2**20} MB is read (10,000 contacts "
                                 "take about 2 MB)")
        return Path(path).read_bytes().decode("utf-8")
    except (OSError, UnicodeDecodeError) as err:
        reason = err.strerror if isinstance(err, OSError) and err.strerror else str(err)
        raise GraspFileError(path, f"cannot read the file: {reason}") from None


def toml_data(text: str, path) -> dict:
    """The TOML of a file's text (a leading byte-order mark allowed), every failure to read
    it a one-line :class:`GraspFileError`."""
    text = text.removeprefix("\ufeff")  # editors on Windows write one
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise _syntax_error(path, err, text) from None
    except RecursionError:
        raise GraspFileError(path, "its TOML is nested too deeply to read (arrays or tables "
                             "within each other); the package's files nest at most three "
                             "levels") from None
    except ValueError as err:  # an integer of more digits than Python converts, say
        raise GraspFileError(path, f"cannot be read as TOML: {err}") from None
