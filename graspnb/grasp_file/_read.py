"""Reading and checking grasp files (the format is in the package's docstring)."""

from __future__ import annotations

import difflib
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..model.curvature import curvature_from_radius, inside_model, why_outside
from ..model.grasp import Contact, Grasp, GraspArray

#: Relative equilibrium tolerance of grasp files (see the package docstring).
DEFAULT_EQUILIBRIUM_TOLERANCE = 1e-6
#: Most contacts a file may hold: the report and the search stay within seconds and
#: a few hundred MB (a search evaluates about 2000 variants of the grasp).
MAX_CONTACTS = 10_000

#: The fields of a ``[[contact]]`` table, with what each accepts.
FIELDS = {
    "point": "2 finite numbers [mm]",
    "normal": "2 finite numbers, not both 0 (any length)",
    "finger_radius": "a number [mm]: 0 pointed, inf flat, < 0 concave",
    "object_radius": "a number [mm]: 0 a vertex, inf a flat face, < 0 concave",
    "stiffness": "a number >= 0 [N/mm] or inf (rigid)",
    "preload": "a finite number >= 0 [N]",
}
#: Optional fields of a ``[[contact]]`` table: a contact that sticks
#: (:mod:`graspnb.model.friction`).
FRICTION_FIELDS = {
    "friction": '"none" (the default) or "stick"',
    "tangential_stiffness": 'a number >= 0 [N/mm] or inf (rigid), with friction = "stick"',
    "rotational_stiffness": 'a number >= 0 [N mm/rad] or inf (the default: the tip does not '
                            'turn), with friction = "stick"',
}
#: The shapes an optional ``[outline]`` table can give, with their fields.
OUTLINES = {
    "polygon": "vertices = [[x, y], ...] [mm], at least 3, in order round the object",
    "circle": "centre = [x, y], radius = R [mm], R > 0",
    "ellipse": "centre = [x, y], axes = [a, b] [mm] (semi-axes > 0), angle = A [rad] "
               "(optional, of the a axis from x)",
}
#: Keys allowed at the top level of a grasp file.
TOP_LEVEL = ("contact", "name", "equilibrium_tolerance", "outline", "ellipsoid")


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


@dataclass(frozen=True, eq=False)
class GraspFile:
    """A checked grasp file.

    Attributes
    ----------
    path : str
    name : str or None
    grasp : Grasp
        In equilibrium to ``equilibrium_tolerance`` (unless read with
        ``require_equilibrium=False``).
    finger_radius, object_radius : tuple of float  [mm]
        As written (0 sharp, inf flat, negative concave).
    equilibrium_tolerance : float
        Relative (see :meth:`graspnb.model.grasp.GraspArray.equilibrium_residual`).
    sticking : tuple of bool
        Contacts with ``friction = "stick"`` (empty: none).
    tangential_stiffness, rotational_stiffness : tuple of float  [N/mm], [N mm/rad]
        Their finger springs (0 and inf for frictionless contacts).
    outline : Outline or None
        The object's outline, if the file gives one.
    text : str
        The file's text (for writing a corrected copy).
    """

    path: str
    name: str | None
    grasp: Grasp
    finger_radius: tuple
    object_radius: tuple
    equilibrium_tolerance: float
    sticking: tuple = ()
    tangential_stiffness: tuple = ()
    rotational_stiffness: tuple = ()
    outline: Outline | None = None
    text: str = ""

    #: Planar (see :class:`graspnb.grasp_file.SpatialGraspFile` for spatial files).
    spatial = False

    @property
    def sticks(self) -> bool:
        """Whether any contact sticks."""
        return any(self.sticking)

    def with_friction(self, grasps: GraspArray) -> GraspArray:
        """``grasps`` (variants of this file's grasp) with this file's sticking contacts."""
        if not self.sticks:
            return grasps
        from ..model.friction import StickingGraspArray

        return StickingGraspArray.from_grasps(grasps, self.tangential_stiffness,
                                              self.rotational_stiffness, self.sticking)

    def verdict(self):
        """:func:`graspnb.assess_stability`, or its sticking form if a contact sticks."""
        from ..model.stability import assess_stability

        if not self.sticks:
            return assess_stability(self.grasp)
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


def _vector(value, path, contact, field, accepted=None):
    accepted = FIELDS[field] if accepted is None else accepted
    if not isinstance(value, list) or len(value) != 2:
        got = f"{len(value)} values" if isinstance(value, list) else f"{_kind(value)} {value!r}"
        raise GraspFileError(path, f"must be {accepted}, such as [0.0, 1.0]; got {got}",
                             contact, field)
    numbers = [_number(v, path, contact, field, accepted) for v in value]
    if not all(math.isfinite(v) for v in numbers):
        raise GraspFileError(path, f"must be {accepted}, got {value!r}", contact, field)
    return numbers


def _radius(value, path, contact, field):
    rho = _number(value, path, contact, field, FIELDS[field])
    if math.isnan(rho) or rho == -math.inf:
        raise GraspFileError(path, f"must be {FIELDS[field]}, got {rho} (a flat surface is "
                             "inf)", contact, field)
    return rho


def _contact(table, path, number):
    if not isinstance(table, dict):
        raise GraspFileError(path, f"must be a table of fields, got {_kind(table)}", number)
    for key in table:
        if key not in FIELDS and key not in FRICTION_FIELDS:
            close = difflib.get_close_matches(key, [*FIELDS, *FRICTION_FIELDS], n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise GraspFileError(path, f"unknown field{hint}; a contact has exactly the fields "
                                 f"{', '.join(FIELDS)} (and optionally "
                                 f"{', '.join(FRICTION_FIELDS)})", number, key)
    for key in FIELDS:
        if key not in table:
            raise GraspFileError(path, f"missing: {key} = {FIELDS[key]}", number, key)
    point = _vector(table["point"], path, number, "point")
    normal = _vector(table["normal"], path, number, "normal")
    if normal == [0.0, 0.0]:
        raise GraspFileError(path, "must not be [0, 0]: it is the line of the contact force",
                             number, "normal")
    rho_a = _radius(table["finger_radius"], path, number, "finger_radius")
    rho_b = _radius(table["object_radius"], path, number, "object_radius")
    stiffness = _number(table["stiffness"], path, number, "stiffness", FIELDS["stiffness"])
    if math.isnan(stiffness) or not stiffness >= 0:
        raise GraspFileError(path, f"must be {FIELDS['stiffness']}, got {stiffness}", number,
                             "stiffness")
    preload = _number(table["preload"], path, number, "preload", FIELDS["preload"])
    if not (math.isfinite(preload) and preload >= 0):
        raise GraspFileError(path, f"must be {FIELDS['preload']}, got {preload}", number,
                             "preload")
    ka, kb = (float(v) for v in curvature_from_radius([rho_a, rho_b]))
    if not inside_model(ka, kb):
        why = why_outside(ka, kb)
        lead = "" if rho_a == 0 and rho_b == 0 else f"{rho_a:g} and {rho_b:g}: "
        raise GraspFileError(path, f"{lead}{why}, which is outside the model", number,
                             "finger_radius and object_radius")
    try:
        contact = Contact(point, normal, ka, kb, stiffness, preload)
    except ValueError as err:  # a preload that underflows, say
        raise GraspFileError(path, str(err), number, "preload") from None
    return contact, rho_a, rho_b, _friction(table, path, number)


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


def _outline(data, path) -> Outline | None:
    if data is None:
        return None
    if not isinstance(data, dict) or len(data) != 1 or next(iter(data)) not in OUTLINES:
        shapes = "; ".join(f"{k} = {{{v}}}" for k, v in OUTLINES.items())
        raise GraspFileError(path, f"must be a table with one of: {shapes}", field="outline")
    kind, spec = next(iter(data.items()))
    field = f"outline.{kind}"
    if kind == "polygon":
        if not isinstance(spec, dict) or set(spec) != {"vertices"}:
            raise GraspFileError(path, f"must be {{{OUTLINES[kind]}}}", field=field)
        vertices = spec["vertices"]
        if not isinstance(vertices, list) or len(vertices) < 3:
            raise GraspFileError(path, f"vertices must be at least 3 points [x, y], got "
                                 f"{_kind(vertices)}", field=field)
        points = np.array([_vector(v, path, None, field, "2 finite numbers [mm]")
                           for v in vertices])
        return Outline(kind, points)
    allowed = {"circle": {"centre", "radius"}, "ellipse": {"centre", "axes", "angle"}}[kind]
    required = {"circle": {"centre", "radius"}, "ellipse": {"centre", "axes"}}[kind]
    if not isinstance(spec, dict) or not required <= set(spec) <= allowed:
        raise GraspFileError(path, f"must be {{{OUTLINES[kind]}}}", field=field)
    centre = np.array(_vector(spec["centre"], path, None, field, "2 finite numbers [mm]"))
    if kind == "circle":
        radius = _number(spec["radius"], path, None, field, "a radius > 0 [mm]")
        if not (math.isfinite(radius) and radius > 0):
            raise GraspFileError(path, f"radius must be finite and > 0 [mm], got {radius}",
                                 field=field)
        axes, angle = (radius, radius), 0.0
    else:
        axes = _vector(spec["axes"], path, None, field, "2 semi-axes > 0 [mm]")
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


def _syntax_error(path, err, text):
    message = str(err)
    line = re.search(r"line (\d+)", message)
    number = int(line.group(1)) if line else text.count("\n") + 1
    return GraspFileError(path, f"line {number}: TOML syntax error: {message}")


def parse_grasp(text: str, path="<string>", equilibrium_tolerance=None,
                require_equilibrium: bool = True):
    """Check the text of a grasp file and build its grasp.

    A file whose points have three components is spatial
    (``graspnb.grasp_file._spatial``); then the result is a ``SpatialGraspFile``,
    otherwise a :class:`GraspFile`.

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
    from ._spatial import dimension, parse_spatial

    if dimension(tables, path) == 3:
        if "outline" in data:
            raise GraspFileError(path, "is for planar files only (a polygon, circle or ellipse "
                                 "in the plane); remove it from this spatial file",
                                 field="outline")
        return parse_spatial(tables, path, name, tolerance, text, require_equilibrium,
                             data.get("ellipsoid"))
    if "ellipsoid" in data:
        raise GraspFileError(path, "is for spatial files only (the whole object, for "
                             "--simulate); a planar file gives an [outline]", field="ellipsoid")
    outline = _outline(data.get("outline"), path)
    parsed = [_contact(table, path, i) for i, table in enumerate(tables, start=1)]
    grasp = Grasp([c for c, _, _, _ in parsed], tolerance)
    if require_equilibrium and not grasp.in_equilibrium():
        wrench = ", ".join(f"{v:.6g}" for v in grasp.net_wrench() + 0.0)
        hint = ("three lines of action must meet in one point (or be parallel), and "
                if len(parsed) == 3 else "")
        raise GraspFileError(
            path, f"the preloads are not in equilibrium: net wrench (F_x, F_y, M_O) = "
            f"({wrench}) N, N, N mm, relative residual {grasp.equilibrium_residual():.2e} > "
            f"equilibrium_tolerance {tolerance:g}; {hint}the preloads must balance: "
            f"`python -m graspnb balance {path}` prints preloads that do",
            "1" if len(parsed) == 1 else f"1-{len(parsed)}", "preload")
    if outline is not None:
        for i, (c, _, _, _) in enumerate(parsed, start=1):
            gap = outline.distance(c.position)
            if gap > 1e-3 * outline.size:
                raise GraspFileError(path, f"is {gap:.4g} mm from the outline "
                                     f"({outline.kind}); a contact lies on the object's "
                                     "boundary", i, "point")
    friction = [f for _, _, _, f in parsed]
    sticking = tuple(f[0] for f in friction) if any(f[0] for f in friction) else ()
    return GraspFile(str(path), name, grasp, tuple(r for _, r, _, _ in parsed),
                     tuple(r for _, _, r, _ in parsed), tolerance, sticking,
                     tuple(f[1] for f in friction) if sticking else (),
                     tuple(f[2] for f in friction) if sticking else (), outline, text)


def read_grasp_file(path, equilibrium_tolerance=None, require_equilibrium: bool = True):
    """Read and check a grasp file (see :mod:`graspnb.grasp_file` for the format).

    Returns a :class:`GraspFile`, or a ``SpatialGraspFile`` for a spatial file.

    Raises
    ------
    GraspFileError
        For every problem, with a one-line message naming the file, the contact
        and the field.
    """
    try:
        text = Path(path).read_bytes().decode("utf-8")
    except (OSError, UnicodeDecodeError) as err:
        reason = err.strerror if isinstance(err, OSError) and err.strerror else str(err)
        raise GraspFileError(path, f"cannot read the file: {reason}") from None
    return parse_grasp(text, path, equilibrium_tolerance, require_equilibrium)
