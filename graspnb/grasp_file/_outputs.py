"""What ``analyze`` makes beside the report: the dynamic check, and a drawing."""

from __future__ import annotations

import io
import math
import time

import numpy as np

from .._writing import output_path, write_atomic
from ..dynamics.margin import TURN
from ..model.curvature import tip_kind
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

    if grasp_file.spatial:
        return simulate_spatial(grasp_file, stable, status)
    grasp = grasp_file.grasp
    if _sticking_unsupported(grasp_file):
        return {"eigenvalue": None, "reason": "the sticking force model takes every contact "
                "sticking, with tips that do not turn (rotational_stiffness = inf) and a "
                "finite tangential_stiffness"}
    rigid = [i + 1 for i, c in enumerate(grasp.contacts) if c.rigid]
    if rigid:
        return {"eigenvalue": None, "reason": f"contacts {rigid} are rigid; the force model "
                "needs a finite stiffness at every contact"}
    tangential = grasp_file.tangential_stiffness if grasp_file.sticks else None
    try:
        found = measured_margin(grasp, "force", tangential)
        turned = measured_margin(grasp, "force", tangential, turn=TURN)
    except ValueError as err:
        return {"eigenvalue": None, "reason": f"the simulation failed: {err}"}
    out = {"eigenvalue": found.eigenvalue, "status": found.status, "stable": found.stable,
           "agrees": _agrees(found.status, stable, status), "noise": found.noise,
           "mass": found.mass, "steps": found.steps + turned.steps,
           "seconds": found.seconds + turned.seconds, "unit": "1/ms^2"}
    return out | _frame_check(found.status, turned.status, turned.eigenvalue)


def _frame_check(status: str, turned: str, eigenvalue: float) -> dict:
    """The second frame's result; a status that differs between the frames confirms
    nothing (``agrees`` None), whatever the static verdict."""
    out = {"turned_status": turned, "turned_eigenvalue": eigenvalue, "turn": TURN}
    if turned != status:
        out |= {"agrees": None, "frame_dependent": True}
    return out


#: Longest ``--simulate`` run [s] of a spatial file, by the up-front estimate.
MAX_SPATIAL_SECONDS = 60.0
#: The spatial record: its length [ms] (resolution (1.6 / 160)^2 = 1e-4 1/ms^2) and the
#: step [ms] at most (smaller if the springs need it); object mass [g].
SPATIAL_RECORD, SPATIAL_STEP, SPATIAL_MASS = 160.0, 0.02, 1.0


def _spatial_canonical(grasp_file, turn: float = 0.0):
    """The spatial grasp and its ellipsoid in the frame MuJoCo runs in, and the scale s.

    As for the planar force model (:func:`graspnb.dynamics.margin.canonical_grasp`): the
    contacts' centroid at the origin, their RMS distance from it
    ``graspnb.dynamics.margin.STANDARD_SIZE`` by a change of the length unit (positions,
    radii and the ellipsoid times s, stiffness divided by s, preloads kept), so that the
    simulated status depends neither on where O is nor on the file's length unit (the
    scene's own lengths, such as the 0.5 mm sphere of a pointed tip, are in this frame).

    Returns
    -------
    grasp : SpatialGraspArray
    semi_axes : numpy.ndarray, shape (3,)  [mm]
    axes : numpy.ndarray, shape (3, 3)
        Rows: the ellipsoid's axes in frame O (as the file gives them).
    centre : numpy.ndarray, shape (3,)  [mm]
    scale : float

    With ``turn`` [degrees], the whole is then turned by it about the axis (1, 2, 3).
    """
    from ..dynamics.margin import STANDARD_SIZE

    grasp = grasp_file.grasps
    points = grasp.position[0]
    centroid = points.mean(axis=0)
    length = math.sqrt(float(np.mean(np.sum((points - centroid) ** 2, axis=1)))) or 1.0
    scale = STANDARD_SIZE / length
    R = _turn(turn)
    fields = {"position": ((grasp.position - centroid) * scale) @ R.T,
              "direction": grasp.direction @ R.T,
              "finger_radii": grasp.finger_radii * scale,
              "object_radii": grasp.object_radii * scale, "stiffness": grasp.stiffness / scale}
    for name in ("finger_axis", "object_axis"):
        if getattr(grasp, name) is not None:
            fields[name] = getattr(grasp, name) @ R.T
    e = grasp_file.ellipsoid
    return (grasp.replace(**fields), np.array(e.semi_axes) * scale,
            np.array(e.axes, dtype=float) @ R.T, R @ ((np.array(e.centre) - centroid) * scale),
            scale)


def _turn(degrees: float) -> np.ndarray:
    """The rotation by ``degrees`` about the axis (1, 2, 3) (Rodrigues)."""
    a = math.radians(degrees)
    u = np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)
    K = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    return np.eye(3) + math.sin(a) * K + (1.0 - math.cos(a)) * K @ K


def spatial_settings(grasp_file, turn: float = 0.0):
    """The MuJoCo settings for a spatial file, and the estimated wall time [s].

    In the canonical frame (:func:`_spatial_canonical`). The time step is the default
    0.02 ms, or half the stability limit of the stiffest springs; the record keeps 160 ms
    (so ``resolution`` stays 1e-4 1/ms^2) and the fit samples every 0.5 ms. The object
    is a solid ellipsoid of 1 g about its centre.
    """
    import dataclasses

    from ..dynamics.spatial import DEFAULT_SETTINGS, STEPS_PER_SECOND, SpatialSettings

    grasp, semi_axes, axes, centre, _ = _spatial_canonical(grasp_file, turn)
    a, b, c = semi_axes
    Q = axes.T
    inertia = Q @ np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) @ Q.T * (
        SPATIAL_MASS / 5.0)
    k = grasp.stiffness[0]
    springs = float(np.sum(k[np.isfinite(k)])) / DEFAULT_SETTINGS.slider_mass
    omega = math.sqrt(DEFAULT_SETTINGS.impedance * DEFAULT_SETTINGS.contact_stiffness + springs)
    dt = min(SPATIAL_STEP, 1.0 / omega)  # omega dt < 2 is the limit: keep half of it
    steps = max(200, math.ceil(SPATIAL_RECORD / dt))
    settings = dataclasses.replace(
        DEFAULT_SETTINGS, time_step=dt, steps=steps, decimation=max(1, round(0.5 / dt)),
        object_mass=SPATIAL_MASS, centre_of_mass=tuple(float(v) for v in centre),
        max_steps=math.inf,
        object_inertia=tuple(inertia[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]))
    assert isinstance(settings, SpatialSettings)
    return settings, 2.0 * steps / STEPS_PER_SECOND


def simulate_refusal(grasp_file) -> str | None:
    """Why ``--simulate`` is refused before any work (status 2), or None.

    A spatial file without an ellipsoid or sphere outline, or a run of either dimension estimated
    longer than its limit (``MAX_SPATIAL_SECONDS``; the force model's
    :data:`graspnb.dynamics.margin.MAX_SECONDS` and ``MAX_STEPS``). What cannot run
    for a reason of the grasp (a rigid contact, tips of two radii) is not refused: the
    report says why (status 1).
    """
    if grasp_file.spatial:
        if grasp_file.ellipsoid is None:
            if grasp_file.outline is not None:
                return (f"needs an ellipsoid or a sphere (MuJoCo's object); this file's "
                        f"outline is a {grasp_file.outline.kind}")
            return ("needs the whole object: add an [outline] with ellipsoid = {semi_axes = "
                    "[a, b, c]} (optional axes and centre) or sphere = {radius = R} to this "
                    "spatial file")
        settings, seconds = spatial_settings(grasp_file)
        seconds *= 2  # the canonical frame and the turned one
        if seconds > MAX_SPATIAL_SECONDS:
            return (f"would take about {seconds:.3g} s (two runs of {2 * settings.steps} steps of "
                    f"{settings.time_step:.3g} ms: the springs need the small step), more than "
                    f"{MAX_SPATIAL_SECONDS:g} s; soften the springs")
        return None
    from ..dynamics.margin import force_plan

    grasp = grasp_file.grasp
    if any(c.rigid for c in grasp.contacts) or _sticking_unsupported(grasp_file):
        return None
    plan = force_plan(grasp, grasp_file.tangential_stiffness if grasp_file.sticks else None)
    return plan.refusal(runs=2)  # the canonical frame and the turned one


def _sticking_unsupported(grasp_file) -> bool:
    return grasp_file.sticks and not (all(grasp_file.sticking) and all(
        math.isinf(v) for v in grasp_file.rotational_stiffness) and all(
        math.isfinite(v) for v in grasp_file.tangential_stiffness))


def simulate_spatial(grasp_file, stable: bool | None = None, status: str | None = None) -> dict:
    r"""Confirm a spatial verdict with MuJoCo (:mod:`graspnb.dynamics.spatial`).

    The file's ``[ellipsoid]`` is the object (a free body); each finger is a body on a
    slide joint along its normal, its spring the contact's stiffness, pushing with the
    preload. The scene is built in the canonical frame of :func:`_spatial_canonical`
    (centroid at the origin, a standard size), so that the simulated status depends
    neither on the frame nor on the length unit, and again turned by ``TURN``. The object
    is kicked from rest and the slow mode's eigenvalue :math:`\lambda` [1/ms²] of its
    recorded pose is fitted; its status (:func:`spatial_status`) is ``'stable'``,
    ``'unstable'``, ``'marginal'`` or ``'undecided'``: the simulation could not decide,
    because the record does not resolve the slowest motion (the fit found no slow mode, or
    a slower motion it cannot pair, or a noise above the resolution), or because the two
    frames' statuses differ; ``reason`` then says which. Pointed tips are spheres of
    radius ``pointed_radius`` [mm, the file's unit] in MuJoCo: then ``pointed_verdict``
    is the model's status with that tip, for comparison (the report's own verdict is of
    the pointed tips).

    Returns
    -------
    dict
        As :func:`simulate`, with ``resolution`` [1/ms²] instead of ``mass`` /
        ``noise`` in N/mm (``noise`` is of the eigenvalue [1/ms²] here; both None where
        the fit found no slow mode), ``reason`` where ``'undecided'`` (``agrees`` is
        then None), and ``pointed_radius`` / ``pointed_verdict`` where some tip is
        pointed.
    """
    from ..dynamics.base import RecordTooShort, SimulationError
    from ..dynamics.spatial import Ellipsoid, SpatialModel, timed_estimate
    from ..model.stability import assess_many

    grasp = grasp_file.grasps
    radii = grasp.finger_radii[0]
    uneven = [i + 1 for i in range(grasp.n_contacts) if radii[i, 0] != radii[i, 1]]
    if uneven:
        return {"eigenvalue": None, "reason": f"contacts {uneven} have tips of two radii; "
                "MuJoCo's tips are spheres (0 pointed, inf flat)"}
    if np.any(grasp.stiffness[0] == 0):
        return {"eigenvalue": None, "reason": "a contact has stiffness 0: its finger has no "
                "spring to push with"}
    runs = []
    try:
        for turn in (0.0, TURN):
            settings, _ = spatial_settings(grasp_file, turn)
            moved, semi_axes, axes, centre, scale = _spatial_canonical(grasp_file, turn)
            Q = axes.T.copy()
            if np.linalg.det(Q) < 0:  # the same ellipsoid, its third axis reversed
                Q[:, 2] *= -1.0
            model = SpatialModel(moved, Ellipsoid(tuple(semi_axes), Q, tuple(centre)),
                                 settings)
            start = time.perf_counter()
            try:
                found, seconds = timed_estimate(model)
            except RecordTooShort as err:  # the record, not the scene: undecided
                runs.append((None, time.perf_counter() - start, model.resolution,
                             "undecided", f"the fit found no slow mode: {err}"))
                continue
            runs.append((found, seconds, model.resolution,
                         *spatial_status(found.eigenvalue, found.noise, model.resolution)))
    except (SimulationError, ValueError) as err:
        return {"eigenvalue": None, "reason": f"the simulation failed: {err}"}
    (found, seconds, resolution, simulated, reason), turned = runs
    out = {"eigenvalue": None if found is None else found.eigenvalue, "status": simulated,
           "stable": simulated == "stable", "agrees": _agrees(simulated, stable, status),
           "noise": None if found is None else found.noise, "resolution": resolution,
           "steps": sum(0 if r[0] is None else r[0].steps for r in runs),
           "seconds": seconds + turned[1], "unit": "1/ms^2", "model": "mujoco"}
    out |= _frame_check(simulated, turned[3],
                        None if turned[0] is None else turned[0].eigenvalue)
    if simulated != "undecided" and turned[3] == "undecided":
        reason = f"in the turned frame ({TURN:g} degrees) {turned[4]}"
    elif simulated != turned[3] and reason is None:
        reason = (f"the two frames differ: {simulated} here, {turned[3]} turned by {TURN:g} "
                  "degrees")
    if reason is not None:
        out |= {"status": "undecided", "stable": False, "agrees": None, "reason": reason}
    pointed = np.array([tip_kind(r) == "pointed" for r in radii])
    if pointed.any():
        r = settings.pointed_radius / scale  # the scene's sphere, in the file's unit
        verdict = assess_many(grasp.replace(finger_radii=np.where(
            pointed[None, :, None], r, grasp.finger_radii)))
        out |= {"pointed_radius": r, "pointed_verdict": str(verdict.status[0])}
    return out


def spatial_status(eigenvalue: float, noise: float, resolution: float,
                   ) -> tuple[str, str | None]:
    r"""The simulated status of a slow-mode eigenvalue [1/ms²], and why where undecided.

    ``'stable'`` / ``'unstable'`` where :math:`\pm\lambda` stands above both the
    resolution and three times the noise; ``'marginal'`` where :math:`|\lambda|` is below
    the resolution and so is three times the noise (the slowest motion turns by less than
    the records resolve: neutral as far as they can tell); ``'undecided'`` otherwise, where
    the noise is too large to tell the sign.
    """
    bound = max(resolution, 3.0 * noise)
    if eigenvalue > bound:
        return "stable", None
    if eigenvalue < -bound:
        return "unstable", None
    if 3.0 * noise <= resolution:
        return "marginal", None
    return "undecided", (f"the eigenvalue {eigenvalue:.3g} 1/ms^2 is within three times its "
                         f"noise {noise:.2g}, which is above the resolution {resolution:.2g}: "
                         "the records cannot tell its sign")


def _agrees(simulated: str, stable: bool | None, status: str | None) -> bool | None:
    """Whether the simulated status confirms the static verdict (None: cannot tell)."""
    if status is not None:
        static = "stable" if status == "immobilised" else status
        if static in ("stable at fourth order", "neutral (symmetry)"):
            static = "marginal"  # the simulation measures the linear part: zero for both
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


#: The longest drawing allowed [s], by the estimate below; a larger one is refused first.
MAX_PLOT_SECONDS = 120.0
#: Measured cost of drawing one contact [s] (a quiet 2-core machine; 1,000 contacts took
#: 14 s planar and 55 s spatial under a load of 9): its tip and surface in each view.
PLOT_SECONDS_PER_CONTACT = {2: 4e-3, 3: 2e-2}


def plot_refusal(grasp_file: GraspFile) -> str | None:
    """Why ``--plot`` is refused before any work (a drawing estimated too long), or None."""
    seconds = PLOT_SECONDS_PER_CONTACT[grasp_file.dimension] * grasp_file.n_contacts
    if seconds <= MAX_PLOT_SECONDS:
        return None
    most = int(MAX_PLOT_SECONDS / PLOT_SECONDS_PER_CONTACT[grasp_file.dimension])
    return (f"drawing {grasp_file.n_contacts} contacts would take about {seconds:.0f} s, more "
            f"than the {MAX_PLOT_SECONDS:g} s allowed; at most about {most} contacts are drawn")


def plot(grasp_file: GraspFile, path) -> str:
    """Draw the grasp, its tips and its least stable motion into a PNG, SVG or PDF file.

    The object is the file's ``[outline]`` (a spatial file's ``[ellipsoid]``) if it gives
    one; otherwise only its surfaces at the contacts are drawn (nothing is invented). A
    spatial grasp is drawn in three views (:func:`graspnb.plotting.plot_spatial_grasp`).
    The path must end in one of ``PLOT_SUFFIXES`` and must not be the grasp file; the
    file is written whole or not at all.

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
    why = plot_refusal(grasp_file)
    if why is not None:
        raise GraspFileError(grasp_file.path, why, field="--plot")
    import matplotlib

    matplotlib.use("Agg")  # a command-line process draws to a file, never to a window
    import matplotlib.pyplot as plt

    from .. import plotting

    with plotting.style():
        if grasp_file.spatial:
            fig = _spatial_drawing(grasp_file)
        else:
            fig, ax = plotting.figure(height=4.6)
        try:
            if not grasp_file.spatial:
                verdict = grasp_file.verdict()
                outline = ("local" if grasp_file.outline is None
                           else grasp_file.outline.boundary_points(720))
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
        write_atomic(target, buffer.getvalue(), "--plot", inputs=[grasp_file.path])
    except ValueError as err:
        raise GraspFileError(grasp_file.path, str(err).removeprefix("--plot: "),
                             field="--plot") from None
    return str(target)


def _spatial_drawing(grasp_file):
    """The figure of a spatial file: its grasp, verdict and ``[outline]`` (if any)."""
    from .. import plotting
    from ..model.stability import assess_many

    axes = plotting.plot_spatial_grasp(grasp_file.grasps, assess_many(grasp_file.grasps),
                                       grasp_file.outline, name=grasp_file.name)
    return axes[0].figure
