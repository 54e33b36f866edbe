"""What ``analyze`` makes beside the report: the dynamic check, and a drawing."""

from __future__ import annotations

import io
import math
import time

from .._writing import output_path, write_atomic
from ._read import GraspFile, GraspFileError

#: Formats ``--plot`` writes, by suffix.
PLOT_SUFFIXES = (".png", ".svg", ".pdf")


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
    from ..dynamics.base import SimulationSettings
    from ..dynamics.simulation import ForceModel
    from ..dynamics.sticking import StickingForceModel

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


def plot(grasp_file: GraspFile, path) -> str:
    """Draw the grasp, its tips and its least stable motion into a PNG, SVG or PDF file.

    The object is the file's ``[outline]`` if it gives one; otherwise only its
    surfaces at the contacts are drawn (nothing is invented). The path must end in
    one of ``PLOT_SUFFIXES`` and must not be the grasp file; the file is written
    whole or not at all.

    Returns
    -------
    str
        The path written.
    """
    try:
        target = output_path(path, [grasp_file.path], PLOT_SUFFIXES, "--plot")
    except ValueError as err:
        raise GraspFileError(grasp_file.path, str(err).removeprefix("--plot: "),
                             field="--plot") from None
    import matplotlib

    matplotlib.use("Agg")  # a command-line process draws to a file, never to a window
    import matplotlib.pyplot as plt

    from .. import plotting

    verdict = grasp_file.verdict()
    outline = "local" if grasp_file.outline is None else grasp_file.outline.points
    with plotting.style():
        fig, ax = plotting.figure(height=4.6)
        try:
            plotting.plot_grasp_mode(grasp_file.grasp, verdict, ax=ax, outline=outline)
            title = ax.get_title()
            if grasp_file.outline is None:
                title += "\n(no outline in the file: object drawn at the contacts only)"
            if grasp_file.name:
                title = f"{grasp_file.name}\n{title}"
            ax.set_title(title)
            buffer = io.BytesIO()
            fig.savefig(buffer, format=target.suffix.lower()[1:], dpi=plotting.DPI,
                        bbox_inches="tight")
        finally:
            plt.close(fig)
    try:
        write_atomic(target, buffer.getvalue(), "--plot")
    except ValueError as err:
        raise GraspFileError(grasp_file.path, str(err).removeprefix("--plot: "),
                             field="--plot") from None
    return str(target)
