"""What ``analyze`` makes beside the report: the dynamic check, and a drawing."""

from __future__ import annotations

import io
import math

from .._writing import output_path, write_atomic
from ._read import GraspFile, GraspFileError

#: Formats ``--plot`` writes, by suffix.
PLOT_SUFFIXES = (".png", ".svg", ".pdf")


def simulate(grasp_file: GraspFile, stable: bool | None = None,
             status: str | None = None) -> dict:
    """Confirm the verdict with the pymunk force model.

    The model is :class:`graspnb.dynamics.simulation.ForceModel` (or its sticking form),
    run by :func:`graspnb.dynamics.margin.measured_margin`: the object is kicked from rest
    and the slow mode's eigenvalue :math:`\\lambda` [1/ms²] of the recorded motion is
    estimated, positive if stable; with the mass matrix chosen there, :math:`m\\lambda` is
    the static ``margin`` [N/mm] measured from the motion.

    The simulated ``status`` is ``'stable'`` or ``'unstable'`` only where the measured
    margin stands clear of its noise, and ``'marginal'`` otherwise
    (:attr:`graspnb.dynamics.margin.MeasuredMargin.status`): a motion that nothing
    resists, such as the slide of a frictionless pinch along its fingers, is marginal,
    whatever the sign of the tiny eigenvalue that the fit returns.

    Parameters
    ----------
    grasp_file : GraspFile
    stable : bool, optional
        The static verdict to compare with (None: no comparison).
    status : str, optional
        The static verdict's status (``Stability.status``); compared instead of
        ``stable`` when given, so that a marginal grasp can be confirmed.

    Returns
    -------
    dict
        ``eigenvalue`` [1/ms²] (None when the model cannot run, then ``reason``
        says why), ``status``, ``stable``, ``agrees`` (None where the two cannot be
        compared: an undetermined static verdict, or a nonzero static margin below the
        simulation's noise), ``noise`` [N/mm] (of ``mass`` times the eigenvalue),
        ``mass`` [g], ``steps``, ``seconds``.
    """
    from ..dynamics.margin import measured_margin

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
    try:
        found = measured_margin(grasp, "force", grasp_file.tangential_stiffness
                                if grasp_file.sticks else None)
    except ValueError as err:
        return {"eigenvalue": None, "reason": f"the simulation failed: {err}"}
    return {"eigenvalue": found.eigenvalue, "status": found.status, "stable": found.stable,
            "agrees": _agrees(found.status, stable, status), "noise": found.noise,
            "mass": found.mass, "steps": found.steps, "seconds": found.seconds,
            "unit": "1/ms^2"}


def _agrees(simulated: str, stable: bool | None, status: str | None) -> bool | None:
    """Whether the simulated status confirms the static verdict (None: cannot tell)."""
    if status is not None:
        static = "stable" if status == "immobilised" else status
        if static not in ("stable", "unstable", "marginal"):
            return None  # undetermined: nothing to confirm
    elif stable is not None:
        static = "stable" if stable else "not stable"
    else:
        return None
    if simulated == "marginal" and static != "marginal":
        return None  # a nonzero margin below the record's noise
    if static == "not stable":
        return simulated == "unstable"
    return simulated == static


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
