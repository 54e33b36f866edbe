"""The ``analyze`` report: the verdict on a grasp file as a dictionary, and as text."""

from __future__ import annotations

import math

import numpy as np

from ..model.contributions import contributions
from ._read import GraspFile, not_in_equilibrium

#: The units of the report's numbers, by dimension.
REPORT_UNITS = {
    2: {"length": "mm", "force": "N", "angle": "rad",
        "stiffness_matrix": "N/mm, N, N mm (x, y, theta about O)",
        "net_wrench": "N, N, N mm (F_x, F_y, M_O about O)",
        "margin": "N/mm per mm of RMS contact motion",
        "rotational_stiffness": "N mm/rad about O",
        "least_stable_motion": "mm, mm, rad about O, 1 mm RMS contact motion",
        "least_stable_motion_share": "N/mm (frame-free: the contact's energy along the "
                                     "motion as a rigid motion)"},
    3: {"length": "mm", "force": "N", "angle": "rad",
        "stiffness_matrix": "N/mm, N, N mm (x, y, z, phi_x, phi_y, phi_z about O)",
        "net_wrench": "N, N, N, N mm, N mm, N mm (F_x, F_y, F_z, M_x, M_y, M_z about O)",
        "margin": "N/mm per mm of RMS contact motion",
        "least_stable_motion": "mm, mm, mm, rad, rad, rad about O (dx, dy, dz, phi_x, phi_y, "
                               "phi_z), 1 mm RMS contact motion",
        "least_stable_motion_share": "N/mm (frame-free: the contact's energy along the "
                                     "motion as a rigid motion)"},
}
#: Names and units of a motion's components in the text report, by dimension.
_MOTION = {2: (("dx", "mm"), ("dy", "mm"), ("dtheta", "rad")),
           3: (("dx", "mm"), ("dy", "mm"), ("dz", "mm"), ("phi_x", "rad"), ("phi_y", "rad"),
               ("phi_z", "rad"))}
_WRENCH = {2: (("F_x", "N"), ("F_y", "N"), ("M_O", "N mm")),
           3: (("F_x", "N"), ("F_y", "N"), ("F_z", "N"), ("M_x", "N mm"), ("M_y", "N mm"),
               ("M_z", "N mm"))}


def analyze(grasp_file: GraspFile) -> dict:
    r"""The verdict on a grasp file and what it rests on, as a dictionary (the JSON output).

    The same keys for planar and spatial files: ``file``, ``name``, ``dimension`` (2 or
    3), ``spatial``, ``contacts``, ``stable``, ``status``, ``reason``, ``dof``, ``margin``
    [N/mm per mm of RMS contact motion: the same in every frame], ``scaled_margin`` and
    ``scaled_margin_tolerance`` (the dimensionless number the verdict is decided on and
    its rounding bound; it depends on the frame through its scaling, so it is not a
    property of the grasp), ``in_equilibrium``, ``equilibrium_residual``,
    ``equilibrium_tolerance``, ``net_wrench`` about O (``(F_x, F_y, M_O)`` [N, N, N mm] in
    the plane, ``(F_x, F_y, F_z, M_x, M_y, M_z)`` in space), ``stiffness_matrix``
    (:math:`\mathbf{K}_{tot}` about O, order (x, y, theta) or (x, y, z, phi_x, phi_y,
    phi_z), [N/mm, N, N mm]; rigid contacts' normal stiffness left out: they are
    constraints, listed in ``rigid_contacts``), ``unloaded_contacts``, ``eigenvalues``
    [N/mm] (one per degree of freedom), ``least_stable_motion`` (about O, moving the
    contact points by 1 mm RMS; None when immobilised), ``contributions``
    (:func:`graspnb.model.contributions.contributions`), ``sticking_contacts`` (those with
    ``friction = "stick"``), ``outline`` (the object's kind, or None), ``placed`` (the
    contacts placed on the outline with ``at`` or ``vertex``: the place's feature, point,
    normal and object radius or radii, filled in exactly), ``higher_order`` (where the linear
    verdict was marginal, what the step beyond second order found:
    :meth:`graspnb.model.higher_order.HigherOrder.as_dict`, else None) and ``units``.
    Contacts are numbered from 1.

    Raises
    ------
    GraspFileError
        If the file's preloads do not balance (a file read with
        ``require_equilibrium=False``: balance it first, :func:`graspnb.grasp_file.balance`).
    """
    grasps = grasp_file.grasps
    if not grasps.in_equilibrium()[0]:  # a file read with require_equilibrium=False
        raise not_in_equilibrium(grasps, grasp_file.path)
    verdict = grasp_file.verdict()
    array = grasp_file.with_friction(grasps)
    mode = verdict.modes[:, 0].tolist() if verdict.dof else None
    d = grasp_file.dimension
    outline = grasp_file.outline
    return {
        "file": grasp_file.path,
        "name": grasp_file.name,
        "dimension": d,
        "spatial": grasp_file.spatial,
        "contacts": grasp_file.n_contacts,
        "stable": verdict.stable,
        "status": verdict.status,
        "reason": verdict.reason,
        "dof": verdict.dof,
        "margin": verdict.margin,
        "scaled_margin": verdict.relative_margin,
        "scaled_margin_tolerance": verdict.tolerance,
        "in_equilibrium": bool(grasps.in_equilibrium()[0]),
        "equilibrium_residual": float(grasps.equilibrium_residual()[0]),
        "equilibrium_tolerance": grasp_file.equilibrium_tolerance,
        "net_wrench": (grasps.net_wrench()[0] + 0.0).tolist(),
        "stiffness_matrix": (array.stiffness_matrices(rigid_as_zero=True)[0] + 0.0).tolist(),
        "rigid_contacts": (np.flatnonzero(grasps.rigid[0]) + 1).tolist(),
        "unloaded_contacts": [i + 1 for i in verdict.unloaded],
        "eigenvalues": verdict.eigenvalues.tolist(),
        "least_stable_motion": mode,
        "contributions": contributions(array, verdict),
        "sticking_contacts": [i + 1 for i, stick in enumerate(grasp_file.sticking) if stick],
        "outline": None if outline is None else outline.kind,
        "placed": [_placed(i, field, value, place) for i, field, value, place in
                   grasp_file.placed],
        "higher_order": (None if getattr(verdict, "higher_order", None) is None
                         else verdict.higher_order.as_dict()),
        "units": REPORT_UNITS[d],
    }


def _placed(number, field, value, place) -> dict:
    """A contact placed on the outline, as the report gives it."""
    out = {"contact": number, field: value, "feature": place.feature,
           "point": place.point.tolist(), "normal": place.normal.tolist()}
    if place.dimension == 2:
        out["object_radius"] = place.object_radius
    else:
        out["object_radii"] = list(place.object_radii)
        if place.object_direction is not None and place.object_radii[0] != place.object_radii[1]:
            out["object_direction"] = place.object_direction.tolist()
    return out


def _higher_order_line(h: dict) -> str:
    """The report's line on the step beyond second order (a marginal linear verdict)."""
    parts = []
    if h.get("symmetry_words"):
        parts.append(f"symmetric: {h['symmetry_words']} (energy unchanged to "
                     f"{h['symmetry_residual']:.1e} N mm)")
    if h.get("quartic") is not None:
        parts.append(f"cubic {_g(h['cubic'], 3)} (+- {h['cubic_bound']:.1e}) N/mm^2, quartic "
                     f"{_g(h['quartic'], 4)} (+- {h['quartic_bound']:.1e}) N/mm^3 per mm of "
                     "RMS contact motion")
    if h.get("surfaces"):
        parts.append(f"surfaces: {h['surfaces']}")
    if h.get("evaluations"):
        parts.append(f"{h['evaluations']} exact-energy evaluations, {h['seconds']:.2f} s")
    return "beyond second order: " + ("; ".join(parts) if parts else h["reason"])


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


def _clean_matrix(matrix):
    """Rounding noise of a stiffness matrix shown as 0: an entry below 1e-12 of the smaller of
    its row's and its column's largest finite entry. (One scale for the whole matrix would
    hide a spring's 45 N/mm beside a tip radius of 1e100 mm, whose turn stiffness is 3e100.)"""
    finite = [[abs(v) if math.isfinite(v) else 0.0 for v in row] for row in matrix]
    rows = [max(row) for row in finite]
    columns = [max(column) for column in zip(*finite, strict=True)]
    return [[_clean([v], min(rows[p], columns[q]))[0] for q, v in enumerate(row)]
            for p, row in enumerate(matrix)]


def simulation_line(s: dict, ran) -> str:
    """The report's line on a simulation: why it did not run, or ``ran(agreement)``."""
    if s.get("eigenvalue") is None:
        return f"simulation: not run: {s['reason']}"
    return ran({True: "agrees with", False: "DISAGREES with", None: "cannot confirm"}[
        s["agrees"]])


def _names(numbers) -> str:
    numbers = [str(i) for i in numbers]
    return numbers[0] if len(numbers) == 1 else ", ".join(numbers[:-1]) + " and " + numbers[-1]


def _simulated_status(s: dict) -> str:
    if s.get("status") == "marginal":
        return (f"marginal: zero within its noise, {_g(s['noise'], 2)} N/mm in mass x "
                "eigenvalue")
    return s.get("status", "stable" if s["stable"] else "unstable")


def format_critical(c: dict) -> list[str]:
    """Lines of the text report for :func:`graspnb.grasp_file.critical`'s result."""
    lines = [f"critical: {c['text']}"]
    if len(c["changes"]) > 1:
        for change in c["changes"]:
            lines.append(f"  the verdict changes at {change['value']:.10g} {c['unit']} "
                         f"(+- {change['uncertainty']:.1e}), stable {change['stable_side']}"
                         + (" (across values outside the model)"
                            if change["through"] == "excluded" else ""))
    return lines


def format_report(report: dict, grasp_file: GraspFile | None = None) -> str:
    """The readable report of :func:`analyze` (the command's output without ``--json``).

    Numbers below 1e-12 of their row's largest are printed as 0 (the JSON keeps them).
    """
    d = report.get("dimension", 2)
    lines = [f"{report['file']}" + (f" ({report['name']})" if report.get("name") else "")
             + f": {report['contacts']} contacts" + (", spatial" if d == 3 else "")]
    verdict = report["status"].upper()
    lines.append(f"verdict: {verdict} ({'stable' if report['stable'] else 'not stable'}); "
                 f"{report['reason']}")
    lines.append(f"degrees of freedom: {report['dof']}; margin {_g(report['margin'])} N/mm "
                 "per mm of RMS contact motion")
    if report.get("higher_order"):
        lines.append(_higher_order_line(report["higher_order"]))
    for p in report.get("placed", ()):
        where = (f"at {_g(p['at'])} degrees" if not isinstance(p.get("at"), list) else
                 f"at azimuth {_g(p['at'][0])}, elevation {_g(p['at'][1])} degrees") \
            if "at" in p else f"on vertex {p['vertex']}"
        radius = (f"object radius {_g(p['object_radius'])} mm" if "object_radius" in p else
                  "object radii " + ", ".join(_g(r) for r in p["object_radii"]) + " mm")
        lines.append(f"contact {p['contact']} placed on the {report['outline']} {where} "
                     f"({p['feature']}): point (" + ", ".join(_g(v) for v in p["point"])
                     + "), normal (" + ", ".join(_g(v) for v in p["normal"]) + f"), {radius}")
    if report.get("sticking_contacts"):
        lines.append("sticking contacts, by number (rolling without slip, "
                     "graspnb.model.friction): "
                     + ", ".join(f"#{i}" for i in report["sticking_contacts"]))
    if report["least_stable_motion"] is not None:
        mode = report["least_stable_motion"]
        parts = [f"{name} = {_g(v)} {unit}" for (name, unit), v in zip(
            _MOTION[d], _clean(mode, max(abs(v) for v in mode)), strict=True)]
        lines.append("least stable motion about O: " + ", ".join(parts)
                     + " (1 mm RMS at the contacts)")
    lines.append(f"equilibrium: residual {report['equilibrium_residual']:.2e} <= "
                 f"{report['equilibrium_tolerance']:g} (net " + ", ".join(
                     f"{name} = {_g(v, 3)} {unit}" for (name, unit), v in zip(
                         _WRENCH[d], report["net_wrench"], strict=True)) + ")")
    note = " (rigid contacts " + ", ".join(map(str, report["rigid_contacts"])) + \
        " are constraints, their k left out)" if report["rigid_contacts"] else ""
    order = ", ".join(name[1:] if name.startswith("d") else name for name, _ in _MOTION[d])
    lines.append(f"stiffness matrix about O, order {order} [N/mm, N, N mm]{note}:")
    matrix = report["stiffness_matrix"]
    width = 12 if d == 2 else 11
    for row in _clean_matrix(matrix):
        lines.append("  " + "  ".join(f"{v + 0.0:>{width}.6g}" for v in row))
    lines += _contact_table(report, grasp_file)
    shares = np.array([r["least_stable_motion_share"] for r in report["contributions"]],
                      dtype=float)
    if report["least_stable_motion"] is not None and shares.min() < 0:
        low = shares.min()
        worst = np.flatnonzero(shares <= low + 1e-9 * np.max(np.abs(shares)))
        verb = "destabilises" if worst.size == 1 else "destabilise"
        each = "" if worst.size == 1 else " each"
        lines.append(f"contact{'s' if worst.size > 1 else ''} {_names(worst + 1)} {verb} the "
                     f"least stable motion most (share {_g(low, 4)} N/mm{each})")
    if report.get("critical"):
        lines += format_critical(report["critical"])
    if "simulation" in report:
        lines.append(_simulation_text(report))
    if grasp_file is not None and grasp_file.outline is None and report.get("plot") \
            and not grasp_file.spatial:
        lines.append("plot: the file gives no [outline], so only the object's surfaces at the "
                     "contacts are drawn")
    if report.get("plot"):
        lines.append(f"plot written to {report['plot']}")
    return "\n".join(lines)


def _contact_table(report: dict, grasp_file: GraspFile | None) -> list[str]:
    """The per-contact rows: the radii, spring and preload as written, and the shares (in
    the plane also the rotational stiffness about O)."""
    d = report.get("dimension", 2)
    rows = report["contributions"]
    g = grasp_file.grasps if grasp_file is not None else None

    def written(i):
        if grasp_file is None:
            return None
        k, f = float(g.stiffness[0, i - 1]), float(g.preload[0, i - 1])
        radii = [", ".join(_g(r, 5) for r in radii) for radii in (
            grasp_file.finger_radii[i - 1], grasp_file.object_radii[i - 1])]
        return radii, f"{_g(k, 5):>9}  {_g(f, 4):>7}"

    if d == 3:
        lines = ["per contact: share of the least stable motion [N/mm] (its energy along that "
                 "motion, the same in every frame; the shares sum to the margin)",
                 f"  {'#':>2}  {'finger radii [mm]':>19}  {'object radii [mm]':>19}  "
                 f"{'k [N/mm]':>9}  {'F0 [N]':>7}  {'share':>10}"]
        for row in rows:
            i = row["contact"]
            w = written(i)
            geometry = (f"{w[0][0]:>19}  {w[0][1]:>19}  {w[1]}" if w else " " * 60)
            lines.append(f"  {i:>2}  {geometry}  {_g(row['least_stable_motion_share'], 5):>10}")
        return lines
    matrix = report["stiffness_matrix"]
    # Rotational stiffnesses are cleaned against the largest finite entry (inf sets no scale).
    scale = max((abs(v) for row in matrix for v in row if math.isfinite(v)), default=0.0)
    lines = ["per contact: rotational stiffness about O [N mm/rad] = preload term + spring "
             "term; share of the least stable motion [N/mm] (its energy along that motion, "
             "the same in every frame; the shares sum to the margin)",
             f"  {'#':>2}  {'finger_r':>9}  {'object_r':>9}  {'k [N/mm]':>9}  {'F0 [N]':>7}  "
             f"{'k_theta':>10}  {'preload':>10}  {'spring':>10}  {'share':>10}"]
    for row in rows:
        i = row["contact"]
        w = written(i)
        geometry = f"{w[0][0]:>9}  {w[0][1]:>9}  {w[1]}" if w else " " * 42
        total, preload_part, spring_part = _clean(
            [row["rotational_stiffness"], row["rotational_stiffness_preload"],
             row["rotational_stiffness_spring"]], scale)
        # A rigid contact whose line misses O forbids the rotation: a constraint, not a number.
        spring_text = "constraint" if math.isinf(spring_part) else _g(spring_part, 5)
        total_text = "constraint" if math.isinf(total) else _g(total, 5)
        lines.append(f"  {i:>2}  {geometry}  {total_text:>10}  {_g(preload_part, 5):>10}  "
                     f"{spring_text:>10}  "
                     f"{_g(row['least_stable_motion_share'], 5):>10}")
    return lines


def _simulation_text(report: dict) -> str:
    """The report's line on ``--simulate``: pymunk in the plane, MuJoCo in space."""
    s = report["simulation"]
    if report.get("dimension", 2) == 3:
        tips = (f"; pointed tips simulated as spheres of {s['pointed_radius']:g} mm, "
                f"where the model says {s['pointed_verdict'].upper()}"
                if "pointed_radius" in s else "")
        if s.get("status") == "undecided":  # never an agreement or a disagreement
            found = ("" if s.get("eigenvalue") is None else
                     f" (slow-mode eigenvalue {s['eigenvalue']:.6g} 1/ms^2, resolution "
                     f"{s['resolution']:.2g})")
            return (f"simulation (MuJoCo): could not decide{found}: {s['reason']}{tips}; "
                    f"{s['steps']} steps, {s['seconds']:.2f} s")
        return simulation_line(s, lambda agree: (
            f"simulation (MuJoCo): slow-mode eigenvalue {s['eigenvalue']:.6g} "
            f"1/ms^2 ({s['status']}: resolution {s['resolution']:.2g}, noise "
            f"{s['noise']:.2g}), {agree} the static verdict{tips}; "
            f"{s['steps']} steps, {s['seconds']:.2f} s"))
    return simulation_line(s, lambda agree: (
        f"simulation (pymunk force model): slow-mode eigenvalue "
        f"{s['eigenvalue']:.6g} 1/ms^2 ({_simulated_status(s)}"
        f"), {agree} the static verdict; mass x eigenvalue = "
        f"{s['mass'] * s['eigenvalue']:.6g} N/mm against the margin "
        f"{_g(report['margin'])}; {s['steps']} steps, {s['seconds']:.2f} s"))
