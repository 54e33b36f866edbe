"""Spatial grasp files: contacts whose points and normals have three components.

A contact of a spatial file gives its point and normal in 3-D, each surface's two
principal radii with the direction of the first, and its spring and preload::

    [[contact]]
    point = [0.0, 0.0, 25.0]          # [mm], frame O
    normal = [0.0, 0.0, -1.0]         # direction of the finger's force on the object
    finger_radius = 5.0               # one number: 0 pointed, inf flat, else a sphere [mm]
    object_radii = [20.0, 31.25]      # the object's principal radii there [mm]
    object_direction = [1.0, 0.0, 0.0]  # unit tangent along the first radius's axis
    stiffness = 30.0                  # [N/mm], inf rigid
    preload = 3.0                     # [N]

Either surface is one number (``finger_radius``, ``object_radius``: the same in every
direction) or two (``finger_radii``, ``object_radii``) with the direction of the first
(``finger_direction``, ``object_direction``; needed only when the two differ). The
model is :class:`graspnb.model.spatial.SpatialGraspArray`.

An optional ``[ellipsoid]`` table gives the whole object, for ``analyze --simulate``
(MuJoCo needs the object, not only its curvatures at the contacts)::

    [ellipsoid]
    semi_axes = [40.0, 30.0, 20.0]    # [mm]
    axes = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]  # optional: the semi-axes' directions (rows)
    centre = [0.0, 0.0, 0.0]          # [mm], optional

Every contact must then lie on it, with its normal and object radii (and direction)
those of the ellipsoid there, to ``GEOMETRY_TOLERANCE``.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

import numpy as np

from ..model.grasp import SMALLEST_PRELOAD
from ..model.outlines import surface_geometry
from ..model.spatial import SpatialGraspArray, inside_model_array, tangent_frame
from ._read import GraspFileError, _kind, _number

#: The fields of a spatial ``[[contact]]`` table, with what each accepts.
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
#: Fields every spatial contact gives (a surface by one radius or two, not both).
REQUIRED = ("point", "normal", "stiffness", "preload")
#: Largest cosine between a principal direction and the normal: numbers typed with six
#: digits are tangent to about 1e-6.
TANGENT_TOLERANCE = 1e-5
#: The fields of the optional ``[ellipsoid]`` table, with what each accepts.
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


@dataclass(frozen=True)
class EllipsoidTable:
    """The ``[ellipsoid]`` table: semi-axes [mm], their directions (rows), centre [mm]."""

    semi_axes: tuple
    axes: tuple
    centre: tuple


@dataclass(frozen=True, eq=False)
class SpatialGraspFile:
    """A checked spatial grasp file.

    Attributes
    ----------
    path : str
    name : str or None
    grasps : SpatialGraspArray
        One grasp (shape (1, n)), in equilibrium to ``equilibrium_tolerance`` unless
        read with ``require_equilibrium=False``.
    finger_radii, object_radii : tuple of (float, float)  [mm]
        As written (one radius is written as two equal ones).
    finger_direction, object_direction : tuple of (tuple or None)
        The directions as written (None where the file gives none).
    ellipsoid : EllipsoidTable or None
        The object, if the file gives an ``[ellipsoid]`` table (checked against the
        contacts).
    equilibrium_tolerance : float
        Relative (:meth:`graspnb.model.spatial.SpatialGraspArray.equilibrium_residual`).
    text : str
        The file's text.
    """

    path: str
    name: str | None
    grasps: SpatialGraspArray
    finger_radii: tuple
    object_radii: tuple
    finger_direction: tuple
    object_direction: tuple
    equilibrium_tolerance: float
    text: str = ""
    ellipsoid: EllipsoidTable | None = None

    spatial = True
    outline = None
    sticks = False

    @property
    def n_contacts(self) -> int:
        return self.grasps.n_contacts


def dimension(tables, path) -> int:
    """2 (planar) or 3 (spatial): the number of components of the points, the same for all.

    A contact whose point is malformed is left to the reader, which says why.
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


def _vector3(value, path, number, field):
    accepted = SPATIAL_FIELDS[field]
    if not isinstance(value, list) or len(value) != 3:
        got = f"{len(value)} values" if isinstance(value, list) else f"{_kind(value)} {value!r}"
        extra = " (the points have 3: a spatial file)" if field != "point" else ""
        raise GraspFileError(path, f"must be {accepted}, such as [0.0, 0.0, 1.0]; got {got}"
                             f"{extra}", number, field)
    numbers = np.array([_number(v, path, number, field, accepted) for v in value])
    if not np.all(np.isfinite(numbers)):
        raise GraspFileError(path, f"must be {accepted}, got {value!r}", number, field)
    if field != "point" and not np.any(numbers):
        raise GraspFileError(path, "must not be [0, 0, 0]: it is a direction", number, field)
    return numbers


def _radius(value, path, number, field, accepted):
    rho = _number(value, path, number, field, accepted)
    if math.isnan(rho) or rho == -math.inf:
        raise GraspFileError(path, f"must be {accepted}, got {rho} (a flat surface is inf)",
                             number, field)
    return rho


def _surface(table, path, number, which, normal):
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
        return np.array([rho, rho]), None
    value = table[two]
    if not isinstance(value, list) or len(value) != 2:
        got = f"{len(value)} values" if isinstance(value, list) else f"{_kind(value)} {value!r}"
        raise GraspFileError(path, f"must be {SPATIAL_FIELDS[two]}, such as [20.0, 30.0]; got "
                             f"{got} (one radius for a sphere: {one} = r)", number, two)
    radii = np.array([_radius(v, path, number, two, SPATIAL_FIELDS[two]) for v in value])
    if way not in table:
        if radii[0] != radii[1]:
            raise GraspFileError(path, f"missing: the radii {radii[0]:g} and {radii[1]:g} differ, "
                                 f"so {way} = [dx, dy, dz] must say along which tangent the "
                                 "first lies", number, way)
        return radii, None
    direction = _vector3(table[way], path, number, way)
    cosine = abs(float(direction @ normal)) / (np.linalg.norm(direction) *
                                               np.linalg.norm(normal))
    if cosine > TANGENT_TOLERANCE:
        angle = math.degrees(math.asin(min(cosine, 1.0)))
        raise GraspFileError(path, f"is not tangent to the normal: it is {angle:.3g} degrees "
                             f"out of the tangent plane (|cos| to the normal {cosine:.2e} > "
                             f"{TANGENT_TOLERANCE:g}); give a tangent along the first radius's "
                             "principal direction", number, way)
    return radii, direction


def _contact(table, path, number):
    if not isinstance(table, dict):
        raise GraspFileError(path, f"must be a table of fields, got {_kind(table)}", number)
    for key in table:
        if key not in SPATIAL_FIELDS:
            close = difflib.get_close_matches(key, SPATIAL_FIELDS, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            planar = " (friction is for planar files only)" if key in (
                "friction", "tangential_stiffness", "rotational_stiffness") else ""
            raise GraspFileError(path, f"unknown field{hint}{planar}; a spatial contact has "
                                 f"the fields {', '.join(SPATIAL_FIELDS)}", number, key)
    for key in REQUIRED:
        if key not in table:
            raise GraspFileError(path, f"missing: {key} = {SPATIAL_FIELDS[key]}", number, key)
    point = _vector3(table["point"], path, number, "point")
    normal = _vector3(table["normal"], path, number, "normal")
    finger = _surface(table, path, number, "finger", normal)
    obj = _surface(table, path, number, "object", normal)
    stiffness = _number(table["stiffness"], path, number, "stiffness",
                        SPATIAL_FIELDS["stiffness"])
    if math.isnan(stiffness) or not stiffness >= 0:
        raise GraspFileError(path, f"must be {SPATIAL_FIELDS['stiffness']}, got {stiffness}",
                             number, "stiffness")
    preload = _number(table["preload"], path, number, "preload", SPATIAL_FIELDS["preload"])
    if not (math.isfinite(preload) and preload >= 0):
        raise GraspFileError(path, f"must be {SPATIAL_FIELDS['preload']}, got {preload}", number,
                             "preload")
    if 0 < preload < SMALLEST_PRELOAD:
        raise GraspFileError(path, f"{preload:g} N underflows: give forces in a smaller unit",
                             number, "preload")
    return point, normal, finger, obj, stiffness, preload


def _pair_words(ra: float, rb: float) -> str | None:
    """Why a finger radius and an object radius along one direction cannot roll (or None)."""
    if ra == 0 and rb == 0:
        return "sharp on sharp"
    if ra == 0 or rb == 0:
        return None
    ka, kb = 1.0 / ra, 1.0 / rb
    if ka == 0 and kb == 0:
        return "flat on flat"
    if not ka + kb > 0:
        return "a convex surface in a tighter (or as tight) concave one"
    return None


def why_outside(finger_radii, finger_axis, object_radii, object_axis) -> str:
    """Why one contact is outside the model, in words.

    Parameters
    ----------
    finger_radii, object_radii : array_like, shape (2,)  [mm]
    finger_axis, object_axis : array_like, shape (2,)
        Unit first principal directions in the contact's tangent plane.
    """
    ra, rb = np.asarray(finger_radii, dtype=float), np.asarray(object_radii, dtype=float)
    cosine = abs(float(np.dot(finger_axis, object_axis)))
    if ra[0] == ra[1] or rb[0] == rb[1] or cosine > 1 - 1e-12 or cosine < 1e-12:
        # The principal directions are shared: the relative curvature is diagonal in them.
        pairs = (((ra[0], rb[0]), (ra[1], rb[1])) if cosine >= 0.5 or ra[0] == ra[1]
                 or rb[0] == rb[1] else ((ra[0], rb[1]), (ra[1], rb[0])))
        words = [(w, a, b) for a, b in pairs if (w := _pair_words(a, b))]
        if words:
            what, a, b = words[0]
            where = "in every direction" if len(words) == 2 and words[0][0] == words[1][0] \
                else "along one principal direction"
            return (f"{what} {where} (finger radius {a:g}, object radius {b:g} mm there), "
                    "which is outside the model: the relative curvature must be positive in "
                    "every direction")
        return ("the contact's kinematics is singular to rounding: a radius about 1e300 times "
                "the others or more, past what float64 resolves (write inf for flat)")
    return ("the relative curvature of finger and object is not positive definite, which is "
            "outside the model")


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


def parse_spatial(tables, path, name, tolerance, text,
                  require_equilibrium: bool = True, ellipsoid=None) -> SpatialGraspFile:
    """Check the ``[[contact]]`` tables of a spatial file and build its grasp.

    Raises
    ------
    GraspFileError
    """
    parsed = [_contact(table, path, i) for i, table in enumerate(tables, start=1)]
    point, normal = (np.array([c[k] for c in parsed]) for k in (0, 1))
    unit = normal / np.linalg.norm(normal, axis=1, keepdims=True)
    frame = tangent_frame(unit)

    def axes(k):
        given = [c[k][1] for c in parsed]
        out = np.array([frame[i, :, 0] if d is None else d for i, d in enumerate(given)])
        local = np.einsum("nk,nkj->nj", out, frame[:, :, :2])
        return out, given, local / np.linalg.norm(local, axis=1, keepdims=True)

    (finger_axis, finger_given, finger_local), (object_axis, object_given, object_local) = (
        axes(2), axes(3))
    finger_radii = np.array([c[2][0] for c in parsed])
    object_radii = np.array([c[3][0] for c in parsed])
    shape = None if ellipsoid is None else parse_ellipsoid(ellipsoid, path)
    if shape is not None:
        check_on_ellipsoid(shape, point, unit, object_radii, object_given, path)
    inside = inside_model_array(finger_radii, finger_local, object_radii, object_local)
    if not inside.all():
        i = int(np.flatnonzero(~inside)[0])
        raise GraspFileError(path, why_outside(finger_radii[i], finger_local[i],
                                               object_radii[i], object_local[i]), i + 1,
                             "finger and object radii")
    try:
        grasps = SpatialGraspArray(point[None], unit[None], finger_radii[None],
                                   object_radii[None], np.array([[c[4] for c in parsed]]),
                                   np.array([[c[5] for c in parsed]]), finger_axis[None],
                                   object_axis[None], tolerance)
    except ValueError as err:  # pragma: no cover - every field was checked above
        raise GraspFileError(path, str(err)) from None
    n = len(parsed)
    if require_equilibrium and not grasps.in_equilibrium()[0]:
        wrench = ", ".join(f"{v:.6g}" for v in grasps.net_wrench()[0] + 0.0)
        raise GraspFileError(
            path, f"the preloads are not in equilibrium: net wrench (F_x, F_y, F_z, M_x, M_y, "
            f"M_z) about O = ({wrench}) N, N mm, relative residual "
            f"{grasps.equilibrium_residual()[0]:.2e} > equilibrium_tolerance {tolerance:g}; "
            f"the preloads must balance: `python -m graspnb balance {path}` prints preloads "
            "that do", "1" if n == 1 else f"1-{n}", "preload")

    def as_tuple(given):
        return tuple(None if d is None else tuple(float(v) for v in d) for d in given)

    return SpatialGraspFile(str(path), name, grasps,
                            tuple(tuple(map(float, r)) for r in finger_radii),
                            tuple(tuple(map(float, r)) for r in object_radii),
                            as_tuple(finger_given), as_tuple(object_given), tolerance, text,
                            shape)
