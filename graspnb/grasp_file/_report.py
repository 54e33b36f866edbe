"""The ``analyze`` report: the verdict on a grasp file as a dictionary, and as text."""

from __future__ import annotations

import math

import numpy as np

from ..model.contributions import contributions
from ._read import GraspFile

UNITS = {"length": "mm", "force": "N", "angle": "rad",
         "stiffness_matrix": "N/mm, N, N mm (x, y, theta about O)",
         "margin": "N/mm per mm of RMS contact motion",
         "rotational_stiffness": "N mm/rad about O",
         "least_stable_motion": "mm, mm, rad about O, 1 mm RMS contact motion",
         "least_stable_motion_share": "N/mm (frame-free: the contact's energy along the "
                                      "motion as a rigid motion)"}


def analyze(grasp_file: GraspFile) -> dict:
    """The verdict on a grasp file and what it rests on, as a dictionary (the JSON output).

    Keys: ``file``, ``name``, ``contacts``, ``stable``, ``status``, ``reason``,
    ``dof``, ``margin`` [N/mm per mm of RMS contact motion: the same in every
    frame], ``scaled_margin`` and ``scaled_margin_tolerance`` (the dimensionless
    number the verdict is decided on and its rounding bound; it depends on the
    frame through its scaling, so it is not a property of the grasp),
    ``in_equilibrium``, ``equilibrium_residual``, ``equilibrium_tolerance``,
    ``net_wrench`` [N, N, N mm] about O, ``stiffness_matrix`` (:math:`\\mathbf{K}_{tot}`
    about O, order x, y, theta, [N/mm, N, N mm]; rigid contacts' normal stiffness
    left out: they are constraints, listed in ``rigid_contacts``),
    ``unloaded_contacts``, ``eigenvalues`` [N/mm], ``least_stable_motion``
    (``dx`` [mm], ``dy`` [mm], ``dtheta`` [rad] about O, moving the contact
    points by 1 mm RMS), ``contributions`` (:func:`graspnb.model.contributions.contributions`),
    ``sticking_contacts`` (those with ``friction = "stick"``), ``outline``
    (the outline's kind, or None) and ``units``. Contacts are numbered from 1.

    A spatial file (``SpatialGraspFile``) gets the same keys in six coordinates
    (``graspnb.grasp_file._spatial_report.analyze_spatial``).
    """
    if grasp_file.spatial:
        from ._spatial_report import analyze_spatial

        return analyze_spatial(grasp_file)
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
        "scaled_margin": verdict.relative_margin,
        "scaled_margin_tolerance": verdict.tolerance,
        "in_equilibrium": grasp.in_equilibrium(),
        "equilibrium_residual": grasp.equilibrium_residual(),
        "equilibrium_tolerance": grasp_file.equilibrium_tolerance,
        "net_wrench": (grasp.net_wrench() + 0.0).tolist(),
        "stiffness_matrix": (array.stiffness_matrices(rigid_as_zero=True)[0] + 0.0).tolist(),
        "rigid_contacts": [i + 1 for i, c in enumerate(grasp.contacts) if c.rigid],
        "unloaded_contacts": [i + 1 for i in verdict.unloaded],
        "eigenvalues": verdict.eigenvalues.tolist(),
        "least_stable_motion": mode,
        "contributions": contributions(array, verdict),
        "sticking_contacts": [i + 1 for i, stick in enumerate(grasp_file.sticking) if stick],
        "outline": None if grasp_file.outline is None else grasp_file.outline.kind,
        "units": UNITS,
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
    if report.get("spatial"):
        from ._spatial_report import format_spatial_report

        return format_spatial_report(report, grasp_file)
    lines = [f"{report['file']}" + (f" ({report['name']})" if report.get("name") else "")
             + f": {report['contacts']} contacts"]
    verdict = report["status"].upper()
    lines.append(f"verdict: {verdict} ({'stable' if report['stable'] else 'not stable'}); "
                 f"{report['reason']}")
    lines.append(f"degrees of freedom: {report['dof']}; margin {_g(report['margin'])} N/mm "
                 "per mm of RMS contact motion")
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
    # Rotational stiffnesses are cleaned against the largest finite entry (inf sets no scale).
    scale = max((abs(v) for row in matrix for v in row if math.isfinite(v)), default=0.0)
    for row in _clean_matrix(matrix):
        lines.append("  " + "  ".join(f"{v + 0.0:>12.6g}" for v in row))
    lines.append("per contact: rotational stiffness about O [N mm/rad] = preload term + spring "
                 "term; share of the least stable motion [N/mm] (its energy along that motion, "
                 "the same in every frame; the shares sum to the margin)")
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
        s = report["simulation"]
        lines.append(simulation_line(s, lambda agree: (
            f"simulation (pymunk force model): slow-mode eigenvalue "
            f"{s['eigenvalue']:.6g} 1/ms^2 ({_simulated_status(s)}"
            f"), {agree} the static verdict; mass x eigenvalue = "
            f"{s['mass'] * s['eigenvalue']:.6g} N/mm against the margin "
            f"{_g(report['margin'])}; {s['steps']} steps, {s['seconds']:.2f} s")))
    if grasp_file is not None and grasp_file.outline is None and report.get("plot"):
        lines.append("plot: the file gives no [outline], so only the object's surfaces at the "
                     "contacts are drawn")
    if report.get("plot"):
        lines.append(f"plot written to {report['plot']}")
    return "\n".join(lines)
