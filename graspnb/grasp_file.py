r"""Grasp files: a planar grasp written in TOML, for ``python -m graspnb analyze``.

A grasp file has one ``[[contact]]`` table per contact, in mm, N and N/mm::

    name = "Fig. 1, case ffp, r = 50 mm"     # optional
    equilibrium_tolerance = 1e-6             # optional (this is the default)

    [[contact]]
    point = [-25.980762, -15.0]   # where the finger touches the object, in frame O [mm]
    normal = [0.866025, 0.5]      # direction of the finger's force on the object
    finger_radius = inf           # 0 = pointed tip, inf = flat finger, < 0 concave [mm]
    object_radius = 0.0           # 0 = a vertex of the object, inf = a flat face, < 0 concave
    stiffness = 30.0              # normal stiffness [N/mm], inf = rigid
    preload = 3.0                 # initial contact force [N]

Every field is required and no other is accepted, so that a typo is an error
and not a default. ``normal`` is normalised (it need not be a unit vector).
A curvature is 1/radius.

Three optional fields make a contact stick and roll without slipping
(:mod:`graspnb.model.friction`): ``friction = "stick"``, ``tangential_stiffness`` [N/mm]
(required with it; ``inf`` is rigid) and ``rotational_stiffness`` [N mm/rad]
(default ``inf``: a tip that does not turn). Without them a contact is frictionless::

    friction = "stick"
    tangential_stiffness = 5.0

Numbers typed by hand carry 6 or 7 digits (0.866025 for :math:`\sqrt{3}/2`), so a
file's preloads balance only to about :math:`10^{-7}` of the total preload. The
:class:`~graspnb.model.grasp.Grasp` default (:math:`10^{-9}`) would refuse such a file;
files use :data:`DEFAULT_EQUILIBRIUM_TOLERANCE` (relative, :math:`10^{-6}`) instead,
which a file can change with a top-level ``equilibrium_tolerance`` and the
command line with ``--equilibrium-tolerance``.

:func:`read_grasp_file` reads and checks a file (every problem is a
:class:`GraspFileError` whose message is one line naming the file, the contact
and the field), :func:`analyze` gives the verdict as a dictionary (the JSON of
the command), :func:`format_report` the readable report, :func:`critical` the
value of one parameter at which the verdict changes, :func:`simulate` the
dynamic check, and :func:`plot` a drawing of the grasp and its least stable motion.
"""

from __future__ import annotations

import difflib
import math
import re
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .model.grasp import Contact, Grasp, GraspArray
from .model.stability import assess_many, assess_stability
from .studies.tips import refine_changes, valid_radii, verdict_changes, verdict_signs

#: Relative equilibrium tolerance of grasp files (see the module docstring).
DEFAULT_EQUILIBRIUM_TOLERANCE = 1e-6

#: The fields of a ``[[contact]]`` table, with what each accepts.
FIELDS = {
    "point": "2 finite numbers [mm]",
    "normal": "2 finite numbers, not both 0",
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
#: Keys allowed at the top level of a grasp file.
TOP_LEVEL = ("contact", "name", "equilibrium_tolerance")
#: Parameters of :func:`critical`: ``contact.N.FIELD`` with FIELD one of these.
#: ``offset`` moves the contact point along its normal [mm] (positive: the way the
#: finger pushes), so the preload stays on its line and the grasp in equilibrium.
CRITICAL_FIELDS = ("finger_radius", "object_radius", "stiffness", "preload", "offset")
_UNITS = {"finger_radius": "mm", "object_radius": "mm", "stiffness": "N/mm", "preload": "N",
          "offset": "mm"}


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


class CriticalNotFound(ValueError):
    """:func:`critical` found no change of verdict, or more than one, in its bracket."""


@dataclass(frozen=True, eq=False)
class GraspFile:
    """A checked grasp file.

    Attributes
    ----------
    path : str
    name : str or None
    grasp : Grasp
        In equilibrium to ``equilibrium_tolerance``.
    finger_radius, object_radius : tuple of float  [mm]
        As written (0 sharp, inf flat, negative concave).
    equilibrium_tolerance : float
        Relative (see :meth:`graspnb.model.grasp.GraspArray.equilibrium_residual`).
    sticking : tuple of bool
        Contacts with ``friction = "stick"`` (empty: none).
    tangential_stiffness, rotational_stiffness : tuple of float  [N/mm], [N mm/rad]
        Their finger springs (0 and inf for frictionless contacts).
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

    @property
    def sticks(self) -> bool:
        """Whether any contact sticks."""
        return any(self.sticking)

    def with_friction(self, grasps: GraspArray) -> GraspArray:
        """``grasps`` (variants of this file's grasp) with this file's sticking contacts."""
        if not self.sticks:
            return grasps
        from .model.friction import StickingGraspArray

        return StickingGraspArray.from_grasps(grasps, self.tangential_stiffness,
                                              self.rotational_stiffness, self.sticking)

    def verdict(self):
        """:func:`graspnb.assess_stability`, or its sticking form if a contact sticks."""
        if not self.sticks:
            return assess_stability(self.grasp)
        from .model.friction import assess_sticking_grasp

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


def _vector(value, path, contact, field):
    accepted = FIELDS[field]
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


def _curvature(rho: float) -> float:
    return math.inf if rho == 0 else 1.0 / rho  # 1/inf = 0: flat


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
    if rho_a == 0 and rho_b == 0:
        raise GraspFileError(path, "cannot both be 0: a point on a point has no contact "
                             "normal", number, "finger_radius and object_radius")
    if not valid_radii(rho_a, rho_b):
        raise GraspFileError(
            path, f"{rho_a:g} and {rho_b:g} leave 1/finger_radius + 1/object_radius <= 0: the "
            "contact cannot roll (a flat finger on a flat face, or a concave surface round a "
            "tighter one), which is outside the model", number, "finger_radius and object_radius")
    contact = Contact(point, normal, _curvature(rho_a), _curvature(rho_b), stiffness, preload)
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


def _syntax_error(path, err, text):
    message = str(err)
    line = re.search(r"line (\d+)", message)
    number = int(line.group(1)) if line else text.count("\n") + 1
    return GraspFileError(path, f"line {number}: TOML syntax error: {message}")


def parse_grasp(text: str, path="<string>", equilibrium_tolerance=None) -> GraspFile:
    """Check the text of a grasp file and build its grasp.

    Parameters
    ----------
    text : str
        TOML.
    path : str
        Named in error messages.
    equilibrium_tolerance : float, optional
        Overrides the file's (and the default :data:`DEFAULT_EQUILIBRIUM_TOLERANCE`).

    Raises
    ------
    GraspFileError
    """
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
    parsed = [_contact(table, path, i) for i, table in enumerate(tables, start=1)]
    grasp = Grasp([c for c, _, _, _ in parsed], tolerance)
    if not grasp.in_equilibrium():
        wrench = ", ".join(f"{v:.6g}" for v in grasp.net_wrench() + 0.0)
        raise GraspFileError(
            path, f"the preloads are not in equilibrium: net wrench (F_x, F_y, M_O) = "
            f"({wrench}) N, N, N mm, relative residual {grasp.equilibrium_residual():.2e} > "
            f"equilibrium_tolerance {tolerance:g}; check the preloads, points and normals (or "
            "raise equilibrium_tolerance at the top of the file)",
            "1" if len(parsed) == 1 else f"1-{len(parsed)}", "preload")
    friction = [f for _, _, _, f in parsed]
    sticking = tuple(f[0] for f in friction) if any(f[0] for f in friction) else ()
    return GraspFile(str(path), name, grasp, tuple(r for _, r, _, _ in parsed),
                     tuple(r for _, _, r, _ in parsed), tolerance, sticking,
                     tuple(f[1] for f in friction) if sticking else (),
                     tuple(f[2] for f in friction) if sticking else ())


def read_grasp_file(path, equilibrium_tolerance=None) -> GraspFile:
    """Read and check a grasp file (see the module docstring for the format).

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
    return parse_grasp(text, path, equilibrium_tolerance)


# --- the report ---------------------------------------------------------------------------


def _contributions(grasp: Grasp, verdict, array=None):
    """Each contact's rotational stiffness about O and its share of the least stable mode.

    ``array``: the grasp as a GraspArray of one with its springs (default: frictionless).
    """
    array = grasp.as_array() if array is None else array
    T = array.transformations()[0]  # about O: (dx, dy, dtheta)
    G, springs = array.contact_terms()
    G, k = G[0], springs[0]  # springs along each contact's x, y, theta
    mode = verdict.modes[:, 0] if verdict.dof else None
    rows, shares = [], []
    size = float(np.max(np.abs(array.position[0]))) or 1.0
    for Ti, Gi, ki in zip(T, G, k, strict=True):
        preload_part = float((Ti.T @ Gi @ Ti)[2, 2])
        spring_part = 0.0
        for axis in range(3):  # displacement along each spring per unit rotation about O
            arm = float(Ti[axis, 2])
            if axis < 2 and abs(arm) <= max(1e-12, 10 * array.equilibrium_tolerance) * size:
                arm = 0.0  # the line passes through O to the file's precision (as the verdict)
            if arm != 0 and ki[axis] != 0:
                spring_part += math.inf if math.isinf(ki[axis]) else float(ki[axis] * arm**2)
        rows.append({"rigid": bool(math.isinf(ki[1])),
                     "rotational_stiffness": preload_part + spring_part,
                     "rotational_stiffness_preload": preload_part,
                     "rotational_stiffness_spring": spring_part})
        if mode is not None:  # a rigid contact does not move along its normal in the mode
            spring = sum(0.0 if math.isinf(ka) else float(ka * (Ti[a] @ mode) ** 2)
                         for a, ka in enumerate(ki))
            shares.append((float(mode @ Ti.T @ Gi @ Ti @ mode), spring))
    if mode is not None:
        # Unloaded contacts can separate; when the verdict left them out, so do their shares.
        full = [g + s for g, s in shares]
        without = [g + (0.0 if i in verdict.unloaded else s) for i, (g, s) in enumerate(shares)]
        if abs(sum(without) - verdict.margin) < abs(sum(full) - verdict.margin):
            full = without
    for i, row in enumerate(rows):
        row["least_stable_motion_share"] = full[i] if mode is not None else None
    return [{"contact": i + 1, **row} for i, row in enumerate(rows)]


def analyze(grasp_file: GraspFile) -> dict:
    """The verdict on a grasp file and what it rests on, as a dictionary (the JSON output).

    Keys: ``file``, ``name``, ``contacts``, ``stable``, ``status``, ``reason``,
    ``dof``, ``margin`` [N/mm per mm of RMS contact motion], ``relative_margin``,
    ``in_equilibrium``, ``equilibrium_residual``, ``equilibrium_tolerance``,
    ``net_wrench`` [N, N, N mm] about O, ``stiffness_matrix`` (:math:`\\mathbf{K}_{tot}`
    about O, order x, y, theta, [N/mm, N, N mm]; rigid contacts' normal stiffness
    left out: they are constraints, listed in ``rigid_contacts``),
    ``unloaded_contacts``, ``eigenvalues`` [N/mm], ``least_stable_motion``
    (``dx`` [mm], ``dy`` [mm], ``dtheta`` [rad] about O, moving the contact
    points by 1 mm RMS) and ``contributions``: per contact its rotational
    stiffness about O [N mm/rad] (``_preload``: the geometric term
    :math:`F_{n0}(\\rho_A + d)(\\rho_B - d)/(\\rho_A + \\rho_B)`; ``_spring``:
    :math:`k_n d_x^2`, ``inf`` for a rigid contact whose normal misses O) and
    its share of the least stable motion's stiffness [N/mm] (the shares sum to
    ``margin``; a negative share is a contact that destabilises it), and
    ``sticking_contacts`` (those with ``friction = "stick"``, whose tangential
    spring is in the spring term). Contacts are numbered from 1.
    """
    grasp = grasp_file.grasp
    verdict = grasp_file.verdict()
    array = grasp_file.with_friction(grasp.as_array())
    mode = verdict.modes[:, 0].tolist() if verdict.dof else None
    return {
        "file": grasp_file.path,
        "name": grasp_file.name,
        "contacts": len(grasp),
        "stable": verdict.stable,
        "status": verdict.status,
        "reason": verdict.reason,
        "dof": verdict.dof,
        "margin": verdict.margin,
        "relative_margin": verdict.relative_margin,
        "in_equilibrium": grasp.in_equilibrium(),
        "equilibrium_residual": grasp.equilibrium_residual(),
        "equilibrium_tolerance": grasp_file.equilibrium_tolerance,
        "net_wrench": (grasp.net_wrench() + 0.0).tolist(),
        "stiffness_matrix": (array.stiffness_matrices(rigid_as_zero=True)[0] + 0.0).tolist(),
        "rigid_contacts": [i + 1 for i, c in enumerate(grasp.contacts) if c.rigid],
        "unloaded_contacts": [i + 1 for i in verdict.unloaded],
        "eigenvalues": verdict.eigenvalues.tolist(),
        "least_stable_motion": mode,
        "contributions": _contributions(grasp, verdict, array),
        "sticking_contacts": [i + 1 for i, stick in enumerate(grasp_file.sticking) if stick],
        "units": {"length": "mm", "force": "N", "angle": "rad",
                  "stiffness_matrix": "N/mm, N, N mm (x, y, theta about O)",
                  "margin": "N/mm per mm of RMS contact motion",
                  "rotational_stiffness": "N mm/rad about O",
                  "least_stable_motion": "mm, mm, rad about O, 1 mm RMS contact motion"},
    }


def _g(value, digits=6):
    if value is None:
        return "-"
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return f"{value + 0.0:.{digits}g}"


def _clean(values, scale):
    """Rounding noise (below 1e-12 of ``scale``) shown as 0 in the text report."""
    return [0.0 if isinstance(v, float) and math.isfinite(v) and abs(v) < 1e-12 * scale else v
            for v in values]


def format_report(report: dict, grasp_file: GraspFile | None = None) -> str:
    """The readable report of :func:`analyze` (the command's output without ``--json``).

    Numbers below 1e-12 of their row's largest are printed as 0 (the JSON keeps them).
    """
    lines = [f"{report['file']}" + (f" ({report['name']})" if report.get("name") else "")
             + f": {report['contacts']} contacts"]
    verdict = report["status"].upper()
    lines.append(f"verdict: {verdict} ({'stable' if report['stable'] else 'not stable'}); "
                 f"{report['reason']}")
    lines.append(f"degrees of freedom: {report['dof']}; margin {_g(report['margin'])} N/mm "
                 f"per mm of RMS contact motion (relative {_g(report['relative_margin'], 3)})")
    if report.get("sticking_contacts"):
        lines.append("sticking contacts, by number (rolling without slip, "
                     "graspnb.model.friction): "
                     + ", ".join(f"#{i}" for i in report["sticking_contacts"]))
    if report["least_stable_motion"] is not None:
        mode = report["least_stable_motion"]
        dx, dy, dt = _clean(mode, max(abs(v) for v in mode))
        lines.append(f"least stable motion about O: dx = {_g(dx)} mm, dy = {_g(dy)} mm, "
                     f"dtheta = {_g(dt)} rad (1 mm RMS at the contacts)")
    fx, fy, m = report["net_wrench"]
    lines.append(f"equilibrium: residual {report['equilibrium_residual']:.2e} <= "
                 f"{report['equilibrium_tolerance']:g} (net F_x = {_g(fx, 3)} N, "
                 f"F_y = {_g(fy, 3)} N, M_O = {_g(m, 3)} N mm)")
    note = " (rigid contacts " + ", ".join(map(str, report["rigid_contacts"])) + \
        " are constraints, their k left out)" if report["rigid_contacts"] else ""
    lines.append(f"stiffness matrix about O, order x, y, theta [N/mm, N, N mm]{note}:")
    matrix = report["stiffness_matrix"]
    scale = max(abs(v) for row in matrix for v in row)
    for row in matrix:
        lines.append("  " + "  ".join(f"{v + 0.0:>12.6g}" for v in _clean(row, scale)))
    lines.append("per contact: rotational stiffness about O [N mm/rad] = preload term + spring "
                 "term; share of the least stable motion [N/mm]")
    header = (f"  {'#':>2}  {'finger_r':>9}  {'object_r':>9}  {'k [N/mm]':>9}  {'F0 [N]':>7}  "
              f"{'k_theta':>10}  {'preload':>10}  {'spring':>10}  {'share':>10}")
    lines.append(header)
    contacts = grasp_file.grasp.contacts if grasp_file is not None else None
    for row in report["contributions"]:
        i = row["contact"]
        if grasp_file is not None:
            c = contacts[i - 1]
            geometry = (f"{_g(grasp_file.finger_radius[i - 1], 5):>9}  "
                        f"{_g(grasp_file.object_radius[i - 1], 5):>9}  "
                        f"{_g(c.stiffness, 5):>9}  {_g(c.preload, 4):>7}")
        else:
            geometry = " " * 42
        total, preload_part, spring_part = _clean(
            [row["rotational_stiffness"], row["rotational_stiffness_preload"],
             row["rotational_stiffness_spring"]], scale)
        # A rigid contact whose line misses O forbids the rotation: a constraint, not a number.
        spring_text = "constraint" if math.isinf(spring_part) else _g(spring_part, 5)
        total_text = "constraint" if math.isinf(total) else _g(total, 5)
        lines.append(f"  {i:>2}  {geometry}  {total_text:>10}  {_g(preload_part, 5):>10}  "
                     f"{spring_text:>10}  "
                     f"{_g(row['least_stable_motion_share'], 5):>10}")
    shares = [r["least_stable_motion_share"] for r in report["contributions"]]
    if report["least_stable_motion"] is not None and min(shares) < 0:
        worst = int(np.argmin(shares)) + 1
        lines.append(f"contact {worst} destabilises the least stable motion most "
                     f"(share {_g(min(shares), 4)} N/mm)")
    if "critical" in report:
        c = report["critical"]
        lines.append(f"critical: stable for {c['parameter']} {c['stable_when']} "
                     f"{c['value']:.10g} {c['unit']} (+- {c['uncertainty']:.1e})")
    if "simulation" in report:
        s = report["simulation"]
        if s.get("eigenvalue") is None:
            lines.append(f"simulation: not run: {s['reason']}")
        else:
            agree = {True: "agrees with", False: "DISAGREES with", None: "cannot confirm"}[
                s["agrees"]]
            lines.append(f"simulation (pymunk force model): slow-mode eigenvalue "
                         f"{s['eigenvalue']:.6g} 1/ms^2 ({'stable' if s['stable'] else 'unstable'}"
                         f"), {agree} the static verdict; mass x eigenvalue = "
                         f"{s['mass'] * s['eigenvalue']:.6g} N/mm against the margin "
                         f"{_g(report['margin'])}; {s['steps']} steps, {s['seconds']:.2f} s")
    return "\n".join(lines)


# --- the critical value of one parameter ----------------------------------------------------


def _parameter(grasp_file: GraspFile, parameter: str):
    match = re.fullmatch(r"contact\.(\d+)\.([a-z_]+)", parameter or "")
    if not match:
        raise GraspFileError(grasp_file.path, f"must be contact.N.FIELD with N from 1 and FIELD "
                             f"one of {', '.join(CRITICAL_FIELDS)}, got {parameter!r}",
                             field="--critical")
    number, field = int(match.group(1)), match.group(2)
    n = len(grasp_file.grasp)
    if not 1 <= number <= n:
        raise GraspFileError(grasp_file.path, f"contact {number} does not exist (the file has "
                             f"{n} contacts, numbered 1 to {n})", field=f"--critical {parameter}")
    if field not in CRITICAL_FIELDS:
        close = difflib.get_close_matches(field, CRITICAL_FIELDS, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise GraspFileError(grasp_file.path, f"unknown field{hint}; one of "
                             f"{', '.join(CRITICAL_FIELDS)}", field=f"--critical {parameter}")
    return number - 1, field


def _default_bracket(grasp_file: GraspFile, index: int, field: str):
    if field in ("finger_radius", "object_radius"):
        return (-1e4, 1e4)
    if field == "stiffness":
        return (0.0, 1e6)
    if field == "preload":
        return (0.0, 10.0 * max(c.preload for c in grasp_file.grasp.contacts))
    _, length = grasp_file.grasp.as_array().reference()
    return (-10.0 * float(length[0]), 10.0 * float(length[0]))


def _grid(lo: float, hi: float, field: str, samples: int) -> np.ndarray:
    """Points to sample: even steps, and for radii and stiffness also even ratios."""
    points = [np.linspace(lo, hi, samples)]
    if field in ("finger_radius", "object_radius", "stiffness"):
        top = max(abs(lo), abs(hi))
        ratios = np.geomspace(top * 1e-7, top, samples)
        points += [ratios[(ratios > lo) & (ratios < hi)], -ratios[(-ratios > lo) & (-ratios < hi)]]
        if lo < 0 < hi:
            points.append(np.zeros(1))
    return np.unique(np.concatenate(points))


class _Variants:
    """The grasp of a file with one field of one contact set to many values, as batches."""

    def __init__(self, grasp_file: GraspFile, index: int, field: str):
        self.file, self.index, self.field = grasp_file, index, field
        self.base = grasp_file.grasp.as_array()

    def signs(self, values) -> np.ndarray:
        """Verdict signs (+1, -1, 0; 2 outside the model) for an array of values."""
        x = np.asarray(values, dtype=float)
        flat = x.ravel()
        m, j = flat.size, self.index
        fields = {name: np.repeat(getattr(self.base, name), m, axis=0) for name in (
            "position", "direction", "finger_curvature", "object_curvature", "stiffness",
            "preload")}
        valid = np.ones(m, dtype=bool)
        if self.field in ("finger_radius", "object_radius"):
            other = (self.file.object_radius if self.field == "finger_radius"
                     else self.file.finger_radius)[j]
            pair = (flat, other) if self.field == "finger_radius" else (other, flat)
            valid = valid_radii(*pair) & np.isfinite(flat)
            with np.errstate(divide="ignore"):
                curvature = np.where(flat == 0, np.inf, 1.0 / np.where(flat == 0, 1.0, flat))
            key = "finger_curvature" if self.field == "finger_radius" else "object_curvature"
            fields[key][:, j] = curvature
        elif self.field == "stiffness":
            valid = flat >= 0
            fields["stiffness"][:, j] = flat
        elif self.field == "preload":
            valid = (flat >= 0) & np.isfinite(flat)
            fields["preload"][:, j] = flat
        else:  # offset along the normal: the preload stays on its line
            fields["position"][:, j] = self.base.position[0, j] + flat[:, None] * \
                self.base.direction[0, j]
        out = np.full(m, 2, dtype=int)
        if valid.any():
            batch = GraspArray(*(fields[name][valid] for name in (
                "position", "direction", "finger_curvature", "object_curvature", "stiffness",
                "preload")), equilibrium_tolerance=self.file.equilibrium_tolerance)
            if not batch.in_equilibrium().all():
                raise GraspFileError(
                    self.file.path, "changing this preload alone unbalances the grasp: the other "
                    "contacts stay as they are and do not balance the change, so the grasp "
                    "has no equilibrium to be stable about; change the preloads together in "
                    "the file instead", j + 1, "preload")
            out[valid] = verdict_signs(assess_many(self.file.with_friction(batch)).status)
        return out.reshape(x.shape)


def critical(grasp_file: GraspFile, parameter: str, bracket=None, samples: int = 401,
             xtol: float = 1e-12) -> dict:
    """The value of one parameter at which the verdict changes; the others stay as they are.

    The verdict is sampled over ``bracket`` in one batch (even steps, and even
    ratios for radii and stiffness), and the one change found is refined by
    :func:`graspnb.studies.tips.refine_changes`.

    Parameters
    ----------
    grasp_file : GraspFile
    parameter : str
        ``contact.N.FIELD``: N counts from 1, FIELD is one of :data:`CRITICAL_FIELDS`.
    bracket : (float, float), optional
        Range searched, in the field's unit. Default: radii -1e4 to 1e4 mm,
        stiffness 0 to 1e6 N/mm, preload 0 to 10 times the largest, offset
        +-10 times the RMS distance of the contacts from their centroid.
    samples : int
        Even steps of the grid (at least 3).
    xtol : float
        Relative resolution of the refinement.

    Returns
    -------
    dict
        ``parameter``, ``value``, ``stable_when`` ('>' or '<': stable when the
        parameter is above or below ``value``), ``uncertainty`` (half-width of
        the last interval), ``unit``, ``bracket``.

    Raises
    ------
    GraspFileError
        A parameter that does not exist, or a preload whose change breaks equilibrium.
    CriticalNotFound
        No change of verdict in the bracket, or more than one.
    """
    index, field = _parameter(grasp_file, parameter)
    if bracket is None:
        lo, hi = _default_bracket(grasp_file, index, field)
    else:
        lo, hi = (float(v) for v in bracket)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise GraspFileError(grasp_file.path, f"must be two finite numbers LO < HI, got "
                                 f"{tuple(bracket)}", field="--bracket")
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 3:
        raise ValueError(f"samples must be an integer >= 3, got {samples!r}")
    variants = _Variants(grasp_file, index, field)
    grid = _grid(lo, hi, field, samples)
    low, high, low_sign = verdict_changes(grid, variants.signs(grid)[None, :])
    changes = int(np.isfinite(low).sum())
    unit = _UNITS[field]
    if changes == 0:
        signs = variants.signs(grid)
        same = "stable" if signs[0] > 0 else ("unstable" if signs[0] < 0 else "marginal")
        raise CriticalNotFound(f"{grasp_file.path}: --critical {parameter}: the verdict does not "
                               f"change for {lo:g} to {hi:g} {unit} (it is {same} throughout); "
                               "a wider --bracket may find a change, or this parameter may not "
                               "decide the verdict at all")
    if changes > 1:
        places = ", ".join(f"{0.5 * (a + b):.4g}" for a, b in zip(low[0], high[0], strict=True))
        raise CriticalNotFound(f"{grasp_file.path}: --critical {parameter}: the verdict changes "
                               f"{changes} times for {lo:g} to {hi:g} {unit} (near {places}); "
                               "give --bracket LO HI around one of them")
    value, spread = refine_changes(lambda _, x: variants.signs(x), low[0], high[0], low_sign[0],
                                   xtol)
    return {"parameter": parameter, "value": float(value[0]),
            "stable_when": ">" if low_sign[0, 0] < 0 else "<",
            "uncertainty": float(spread[0]), "unit": unit, "bracket": [lo, hi]}


# --- dynamic check and drawing --------------------------------------------------------------


def simulate(grasp_file: GraspFile, stable: bool | None = None) -> dict:
    """Confirm the verdict with the pymunk force model.

    The model is :class:`graspnb.dynamics.simulation.ForceModel`.

    The object is kicked from rest and the slow mode's eigenvalue
    :math:`\\lambda` [1/ms²] of the recorded motion is estimated: positive is
    stable. Whether a conservative grasp is stable does not depend on its mass
    distribution, so the object is given its centre of mass at the contacts'
    centroid and a mass that keeps the fastest contact mode well resolved by
    the step (see the code).

    Parameters
    ----------
    grasp_file : GraspFile
    stable : bool, optional
        The static verdict to compare with (None: no comparison).

    With the object's mass matrix :math:`m\\,\\mathrm{diag}(1, 1, L^2)` about the
    centroid (L: the contacts' RMS distance from it), :math:`m\\lambda` of the
    slowest mode is the smallest eigenvalue of the stiffness per mm of RMS
    contact motion: the simulation measures the static ``margin`` [N/mm] itself.

    Returns
    -------
    dict
        ``eigenvalue`` [1/ms²] (None when the model cannot run, then ``reason``
        says why), ``stable``, ``agrees``, ``mass`` [g], ``steps``, ``seconds``.
    """
    from .dynamics.simulation import ForceModel, SimulationSettings
    from .dynamics.sticking import StickingForceModel

    grasp = grasp_file.grasp
    if grasp_file.sticks and not (all(grasp_file.sticking) and all(
            math.isinf(v) for v in grasp_file.rotational_stiffness) and all(
            math.isfinite(v) for v in grasp_file.tangential_stiffness)):
        return {"eigenvalue": None, "reason": "the sticking force model takes every contact "
                "sticking, with tips that do not turn (rotational_stiffness = inf) and a "
                "finite tangential_stiffness"}
    rigid = [i + 1 for i, c in enumerate(grasp.contacts) if c.rigid]
    if rigid:
        return {"eigenvalue": None, "reason": f"contacts {rigid} are rigid; the force model "
                "needs a finite stiffness at every contact"}
    centroid, length = grasp.as_array().reference()
    base = SimulationSettings()
    total = sum(c.stiffness for c in grasp.contacts) + sum(grasp_file.tangential_stiffness)
    # omega_max^2 <= sum(k) / m: keep omega_max * dt near 0.1 for the symplectic step.
    mass = max(base.object_mass, total * (base.time_step / 0.1) ** 2)
    settings = SimulationSettings(object_mass=mass, object_moment=mass * float(length[0]) ** 2,
                                  centre_of_mass=tuple(float(v) for v in centroid[0]))
    start = time.perf_counter()
    try:
        model = (StickingForceModel(grasp, grasp_file.tangential_stiffness, settings)
                 if grasp_file.sticks else ForceModel(grasp, settings))
        lam, steps = model.slow_mode_eigenvalue()
    except ValueError as err:
        return {"eigenvalue": None, "reason": f"the simulation failed: {err}"}
    agrees = None if stable is None else (lam > 0) == stable
    return {"eigenvalue": float(lam), "stable": bool(lam > 0), "agrees": agrees,
            "mass": mass, "steps": int(steps), "seconds": time.perf_counter() - start,
            "unit": "1/ms^2"}


def plot(grasp_file: GraspFile, path) -> None:
    """Draw the grasp, its tips and its least stable motion into a PNG file."""
    import matplotlib

    matplotlib.use("Agg")  # a command-line process draws to a file, never to a window
    from . import plotting

    verdict = grasp_file.verdict()
    with plotting.style():
        fig, ax = plotting.figure(height=4.6)
        plotting.plot_grasp_mode(grasp_file.grasp, verdict, ax=ax)
        if grasp_file.name:
            ax.set_title(f"{grasp_file.name}\n{ax.get_title()}")
        try:
            fig.savefig(path, dpi=plotting.DPI, bbox_inches="tight")
        except OSError as err:
            raise GraspFileError(path, f"cannot write the plot: {err.strerror or err}",
                                 field="--plot") from None
        finally:
            import matplotlib.pyplot as plt

            plt.close(fig)
