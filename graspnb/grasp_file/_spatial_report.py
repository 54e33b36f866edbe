"""The ``analyze`` report of a spatial grasp file, as a dictionary and as text."""

from __future__ import annotations

import numpy as np

from ..model.stability import Stability, assess_many
from ._spatial import SpatialGraspFile

SPATIAL_UNITS = {"length": "mm", "force": "N", "angle": "rad",
                 "stiffness_matrix": "N/mm, N, N mm (x, y, z, phi_x, phi_y, phi_z about O)",
                 "net_wrench": "N, N, N, N mm, N mm, N mm (F_x, F_y, F_z, M_x, M_y, M_z "
                               "about O)",
                 "margin": "N/mm per mm of RMS contact motion",
                 "least_stable_motion": "mm, mm, mm, rad, rad, rad about O (dx, dy, dz, "
                                        "phi_x, phi_y, phi_z), 1 mm RMS contact motion"}


def verdict(grasp_file: SpatialGraspFile):
    """:func:`graspnb.model.spatial_stability.assess_spatial` of the file's grasp."""
    return assess_many(grasp_file.grasps)


def analyze_spatial(grasp_file: SpatialGraspFile) -> dict:
    """The verdict on a spatial grasp file, as a dictionary (the JSON output).

    Keys as for a planar file (:func:`graspnb.grasp_file.analyze`) with six coordinates:
    ``net_wrench`` (F_x, F_y, F_z [N], M_x, M_y, M_z [N mm]) about O,
    ``stiffness_matrix`` 6 x 6 about O in the order (x, y, z, phi_x, phi_y, phi_z)
    [N/mm, N, N mm] (rigid contacts' normal stiffness left out: they are constraints),
    ``eigenvalues`` (6) [N/mm] and ``least_stable_motion`` (dx, dy, dz [mm], phi_x,
    phi_y, phi_z [rad] about O, 1 mm RMS contact motion); ``spatial`` is True. There are
    no per-contact ``contributions`` (a planar notion here).
    """
    grasps = grasp_file.grasps
    found = verdict(grasp_file)
    rigid = np.flatnonzero(grasps.rigid[0])
    dof = int(found.dof[0])
    return {
        "file": grasp_file.path,
        "name": grasp_file.name,
        "spatial": True,
        "contacts": grasps.n_contacts,
        "stable": bool(found.stable[0]),
        "status": str(found.status[0]),
        "reason": Stability.from_verdicts(found, 0, rigid.size, grasps.motion_text).reason,
        "dof": dof,
        "margin": float(found.margin[0]),
        "scaled_margin": float(found.relative_margin[0]),
        "scaled_margin_tolerance": float(found.tolerance[0]),
        "in_equilibrium": bool(grasps.in_equilibrium()[0]),
        "equilibrium_residual": float(grasps.equilibrium_residual()[0]),
        "equilibrium_tolerance": grasp_file.equilibrium_tolerance,
        "net_wrench": (grasps.net_wrench()[0] + 0.0).tolist(),
        "stiffness_matrix": (grasps.stiffness_matrices(rigid_as_zero=True)[0] + 0.0).tolist(),
        "rigid_contacts": (rigid + 1).tolist(),
        "unloaded_contacts": (np.flatnonzero(found.unloaded[0]) + 1).tolist(),
        "eigenvalues": found.eigenvalues[0].tolist(),
        "least_stable_motion": found.modes[0][:, 0].tolist() if dof else None,
        "units": SPATIAL_UNITS,
    }


def format_spatial_report(report: dict, grasp_file: SpatialGraspFile | None = None) -> str:
    """The readable report of :func:`analyze_spatial` (numbers below 1e-12 of their row's
    largest printed as 0; the JSON keeps them)."""
    from ._report import _clean, _clean_matrix, _g, format_critical, simulation_line

    lines = [f"{report['file']}" + (f" ({report['name']})" if report.get("name") else "")
             + f": {report['contacts']} contacts, spatial"]
    lines.append(f"verdict: {report['status'].upper()} "
                 f"({'stable' if report['stable'] else 'not stable'}); {report['reason']}")
    lines.append(f"degrees of freedom: {report['dof']}; margin {_g(report['margin'])} N/mm "
                 "per mm of RMS contact motion")
    if report["least_stable_motion"] is not None:
        mode = _clean(report["least_stable_motion"],
                      max(abs(v) for v in report["least_stable_motion"]))
        parts = [f"{name} = {_g(v)} {unit}" for name, v, unit in zip(
            ("dx", "dy", "dz", "phi_x", "phi_y", "phi_z"), mode, ("mm",) * 3 + ("rad",) * 3,
            strict=True)]
        lines.append("least stable motion about O: " + ", ".join(parts)
                     + " (1 mm RMS at the contacts)")
    wrench = report["net_wrench"]
    names = ("F_x", "F_y", "F_z", "M_x", "M_y", "M_z")
    lines.append(f"equilibrium: residual {report['equilibrium_residual']:.2e} <= "
                 f"{report['equilibrium_tolerance']:g} (net "
                 + ", ".join(f"{n} = {_g(v, 3)} {'N' if n[0] == 'F' else 'N mm'}"
                             for n, v in zip(names, wrench, strict=True)) + ")")
    note = " (rigid contacts " + ", ".join(map(str, report["rigid_contacts"])) + \
        " are constraints, their k left out)" if report["rigid_contacts"] else ""
    lines.append("stiffness matrix about O, order x, y, z, phi_x, phi_y, phi_z "
                 f"[N/mm, N, N mm]{note}:")
    for row in _clean_matrix(report["stiffness_matrix"]):
        lines.append("  " + "  ".join(f"{v + 0.0:>11.6g}" for v in row))
    if grasp_file is not None:
        lines.append(f"  {'#':>2}  {'finger radii [mm]':>19}  {'object radii [mm]':>19}  "
                     f"{'k [N/mm]':>9}  {'F0 [N]':>7}")
        g = grasp_file.grasps
        for i in range(g.n_contacts):
            fr, ob = (", ".join(_g(r, 5) for r in radii) for radii in (
                grasp_file.finger_radii[i], grasp_file.object_radii[i]))
            lines.append(f"  {i + 1:>2}  {fr:>19}  {ob:>19}  {_g(float(g.stiffness[0, i]), 5):>9}"
                         f"  {_g(float(g.preload[0, i]), 4):>7}")
    if report.get("critical"):
        lines += format_critical(report["critical"])
    if "simulation" in report:
        s = report["simulation"]
        tips = (f"; pointed tips simulated as spheres of {s['pointed_radius']:g} mm, "
                f"where the model says {s['pointed_verdict'].upper()}"
                if "pointed_radius" in s else "")
        lines.append(simulation_line(s, lambda agree: (
            f"simulation (MuJoCo): slow-mode eigenvalue {s['eigenvalue']:.6g} "
            f"1/ms^2 ({s['status']}: resolution {s['resolution']:.2g}, noise "
            f"{s['noise']:.2g}), {agree} the static verdict{tips}; "
            f"{s['steps']} steps, {s['seconds']:.2f} s")))
    return "\n".join(lines)
