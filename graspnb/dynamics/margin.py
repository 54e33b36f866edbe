r"""The static margin measured from simulated motion: mass times the slow mode's eigenvalue.

Whether a conservative grasp is stable does not depend on how its mass is distributed, so
the simulated object is given its centre of mass at the contacts' centroid and the mass
matrix :math:`m\,\mathrm{diag}(1, 1, L^2)` about it (L: the contacts' RMS distance from
the centroid). Then :math:`m\lambda` of the slowest mode is the smallest eigenvalue of the
stiffness per mm of RMS contact motion: the ``margin`` [N/mm] of
:func:`graspnb.assess_stability`, measured by a model that never evaluates it.

The force model runs in a canonical frame (:func:`canonical_grasp`): the contacts'
centroid at the origin and their RMS distance from it made ``STANDARD_SIZE`` by a change
of the length unit (positions and radii times s, stiffness divided by s, preloads kept),
which leaves the model's verdict as it is. So the simulated status cannot depend on
where the user put O or which length unit the file uses. The object's mass is fixed
there (``MASS``), and the time step follows the stiffest spring (:func:`settings_for`):
stiff springs cost more steps, estimated up front and refused beyond ``MAX_SECONDS``,
instead of a heavier object whose slow mode the record could no longer resolve. (Found:
with one spring of 1e6 N/mm the mass grew to 1e4 g, the slow mode fell below the record's
resolution, and the fit reported a faster mode, 45 N/mm, as a stable verdict.)
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .. import _validate
from ..model.grasp import Contact, Grasp
from .base import RunTooLong, SimulationSettings

#: The pymunk models :func:`measured_margin` can run.
METHODS = ("force", "collision")

#: A measured margin decides its sign only when it exceeds this many times its noise (as
#: the search for r* in :mod:`graspnb.dynamics.threshold` requires at a bracket's ends).
RESOLVED = 3.0


@dataclass(frozen=True)
class MeasuredMargin:
    """The slow mode of one simulated grasp.

    Attributes
    ----------
    method : {'force', 'collision'}
    eigenvalue : float  [1/ms²]
        :math:`\\lambda`: positive is stable, where it stands clear of its noise
        (:attr:`status`).
    margin : float  [N/mm]
        :math:`m\\lambda`, to compare with the static margin.
    noise : float  [N/mm]
        m times the estimate's spread over the two halves of its window (0 when the
        motion grew past the record's limit: then only its sign is certain).
    mass : float  [g]
        In the grasp's own units: the simulated object's mass (``MASS`` in the canonical
        frame) times the scale s, so that ``margin = mass * eigenvalue``.
    steps : int
        Steps simulated, both kicks together.
    seconds : float
    """

    method: str
    eigenvalue: float
    margin: float
    noise: float
    mass: float
    steps: int
    seconds: float

    @property
    def status(self) -> str:
        """``'stable'`` or ``'unstable'`` where the margin's sign stands clear of
        ``RESOLVED`` times its noise, else ``'marginal'``: zero to the record's resolution.

        A motion that nothing resists (the slide of a frictionless pinch along its
        fingers) has a slow-mode eigenvalue of zero; the fit returns a tiny number of
        either sign within its noise, and that sign says nothing.
        """
        if abs(self.margin) <= RESOLVED * self.noise:
            return "marginal"
        return "stable" if self.eigenvalue > 0 else "unstable"

    @property
    def stable(self) -> bool:
        """True only for a resolved positive eigenvalue (:attr:`status` ``'stable'``)."""
        return self.status == "stable"


#: The simulated frame's size [mm]: the contacts' RMS distance from their centroid.
STANDARD_SIZE = 30.0
#: The simulated object's mass [g] (its moment of inertia is MASS * STANDARD_SIZE^2).
MASS = 1.0
#: The record's length [ms] (4000 steps of the default 0.01 ms), whatever the step: its
#: resolution of the slow mode, about (1 / RECORD)^2 1/ms^2, stays that of a soft grasp.
RECORD = 40.0
#: The fastest spring mode's omega times the step, well inside symplectic Euler's limit 2.
OMEGA_STEP = 0.1
#: A force-model run estimated longer than this [s] is refused before it starts.
MAX_SECONDS = 60.0
#: Steps of both records together, at most (the records are kept in memory: about 130 MB
#: per million steps).
MAX_STEPS = 4e6
#: Wall time [s] of one force-model step: a constant and a share per contact (measured on
#: this project's 2-core machine, with a margin for a loaded one).
SECONDS_PER_STEP, SECONDS_PER_CONTACT_STEP = 9e-6, 1.2e-6


@dataclass(frozen=True)
class ForcePlan:
    """How the force model will run one grasp, decided before it runs.

    Attributes
    ----------
    grasp : Grasp
        The grasp in the canonical frame (:func:`canonical_grasp`).
    tangential_stiffness : tuple of float or None  [N/mm]
        In the canonical frame.
    scale : float
        s: canonical lengths are the file's times s.
    settings : SimulationSettings
    omega : float  [rad/ms]
        Upper bound on the springs' fastest angular frequency.
    steps : int
        Steps of both records together.
    seconds : float
        Estimated wall time.
    """

    grasp: Grasp
    tangential_stiffness: tuple | None
    scale: float
    settings: SimulationSettings
    omega: float
    steps: int
    seconds: float

    def refusal(self, runs: int = 1) -> str | None:
        """Why ``runs`` such runs are refused up front (too long or too large), or None.

        The time limit is on all the runs; the steps limit (memory) on each.
        """
        seconds = runs * self.seconds
        if seconds <= MAX_SECONDS and self.steps <= MAX_STEPS:
            return None
        s = self.settings
        return (f"would take about {seconds:.3g} s ({runs} run{'s' * (runs > 1)} of "
                f"{self.steps:.3g} steps: two records "
                f"of {RECORD:g} ms in steps of {s.time_step:.3g} ms: the stiffest spring's "
                f"mode, omega up to {self.omega:.4g} rad/ms, needs the small step), more than "
                f"{MAX_SECONDS:g} s or {MAX_STEPS:.3g} steps a run; soften the stiffest "
                "springs (their ratio to the softest sets the steps)")


#: The second frame of the check [degrees]: the canonical one turned by this (see
#: graspnb.grasp_file.simulate: a status that differs between the two confirms nothing).
TURN = 37.0


def canonical_grasp(grasp: Grasp, tangential_stiffness=None, turn: float = 0.0):
    """The grasp in the frame the force model runs in, and the scale s.

    The contacts' centroid moves to the origin and a change of the length unit makes
    their RMS distance from it ``STANDARD_SIZE``: positions times s, curvatures divided
    by s, normal (and tangential) stiffness divided by s, preloads unchanged; then the
    grasp is turned by ``turn`` degrees about the origin. The static verdict is the same;
    the margin [N/mm] is divided by s.

    Returns
    -------
    grasp : Grasp
    tangential_stiffness : tuple of float or None
    scale : float
    """
    centroid, length = grasp.as_array().reference()
    centre, scale = centroid[0], STANDARD_SIZE / float(length[0])
    a = math.radians(turn)
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    contacts = [Contact(R @ ((c.position - centre) * scale), R @ c.direction,
                        c.finger_curvature / scale, c.object_curvature / scale,
                        c.stiffness / scale, c.preload) for c in grasp.contacts]
    moved = Grasp(contacts, grasp.equilibrium_tolerance)
    tangential = (None if tangential_stiffness is None else
                  tuple(float(k) / scale for k in tangential_stiffness))
    return moved, tangential, scale


def fastest_rate(grasp: Grasp, tangential_stiffness=None, mass: float = MASS,
                 moment: float = MASS * STANDARD_SIZE**2) -> float:
    r"""Upper bound [rad/ms] on the springs' angular frequencies about the origin.

    :math:`\omega_{max}^2 \le \sum_i k_i (1/m + a_i^2/J)`, over the normal springs
    (arm :math:`a_i = r_i \times n_i`) and the tangential ones (arm along the normal),
    the trace of the springs' stiffness over the inertia (the models' own bound).
    """
    rate = 0.0
    tangential = (0.0,) * len(grasp) if tangential_stiffness is None else tangential_stiffness
    for c, kt in zip(grasp.contacts, tangential, strict=True):
        (rx, ry), (nx, ny) = c.position, c.direction
        for k, (ux, uy) in ((c.stiffness, (nx, ny)), (float(kt), (ny, -nx))):
            if k:
                rate += k * (1.0 / mass + float(rx * uy - ry * ux) ** 2 / moment)
    return math.sqrt(rate)


def force_plan(grasp: Grasp, tangential_stiffness=None, turn: float = 0.0) -> ForcePlan:
    """Canonical frame, settings and the estimated cost of :func:`measured_margin`'s force run.

    The object has mass ``MASS`` and moment ``MASS * STANDARD_SIZE**2`` about the
    centroid; the step is the default 0.01 ms, or ``OMEGA_STEP / omega`` for stiffer
    springs, and each record spans ``RECORD`` ms. The fit sees means over blocks of
    steps that span about 0.01 ms (``decimation``), so that it fits as many samples as
    for a soft grasp.
    """
    moved, tangential, scale = canonical_grasp(grasp, tangential_stiffness, turn)
    base = SimulationSettings()
    omega = fastest_rate(moved, tangential)
    dt = base.time_step if omega * base.time_step <= OMEGA_STEP else OMEGA_STEP / omega
    steps = max(base.steps, math.ceil(RECORD / dt))
    decimation = max(1, math.floor(base.time_step / dt))
    settings = SimulationSettings(time_step=dt, steps=steps, object_mass=MASS,
                                  object_moment=MASS * STANDARD_SIZE**2, centre_of_mass=(0.0, 0.0),
                                  decimation=decimation)
    seconds = 2 * steps * (SECONDS_PER_STEP + SECONDS_PER_CONTACT_STEP * len(grasp))
    return ForcePlan(moved, tangential, scale, settings, omega, 2 * steps, seconds)


def settings_for(grasp: Grasp, tangential_stiffness=None) -> SimulationSettings:
    """Mass matrix m diag(1, 1, L²) about the contacts' centroid, in the grasp's own frame.

    For the collision model, which runs in the grasp's frame; the mass resolves the
    fastest mode at the default step.
    """
    centroid, length = grasp.as_array().reference()
    base = SimulationSettings()
    total = sum(c.stiffness for c in grasp.contacts)
    if tangential_stiffness is not None:
        total += float(np.sum(tangential_stiffness))
    # omega_max^2 <= sum(k) / m: keep omega_max * dt near 0.1 for the symplectic step.
    mass = max(base.object_mass, total * (base.time_step / 0.1) ** 2)
    return SimulationSettings(object_mass=mass, object_moment=mass * float(length[0]) ** 2,
                              centre_of_mass=tuple(float(v) for v in centroid[0]))


def measured_margin(grasp: Grasp, method: str = "force", tangential_stiffness=None,
                    tip_radius: float = 0.0, collision=None,
                    turn: float = 0.0) -> MeasuredMargin:
    """Simulate a grasp and measure its margin from the motion.

    Parameters
    ----------
    grasp : Grasp
        In equilibrium, every contact of finite stiffness.
    method : {'force', 'collision'}
        ``'force'``: :class:`~graspnb.dynamics.simulation.ForceModel` (contact forces from
        the overlap of osculating circles), or with ``tangential_stiffness``
        :class:`~graspnb.dynamics.sticking.StickingForceModel`. ``'collision'``:
        :class:`~graspnb.dynamics.collision.CollisionModel` (pymunk's own contacts; the
        object round near a contact is a shape whose corner has the contact's radius).
    tangential_stiffness : sequence of float, optional  [N/mm]
        Every contact sticks, with these :math:`k_t` (force model only).
    tip_radius : float  [mm]
        Collision model: the radius of its pointed tips (0: sharp corners).
    collision : CollisionSettings, optional
        Collision model: its settings.
    turn : float  [degrees]
        Force model: the canonical frame turned by this (:func:`canonical_grasp`).

    Returns
    -------
    MeasuredMargin

    Raises
    ------
    ValueError
        A rigid contact, or a scene the collision model cannot build (its message says
        why); :class:`~graspnb.dynamics.base.SimulationError` when the record cannot give
        the slow mode; :class:`~graspnb.dynamics.base.RunTooLong` (before anything runs)
        when the force model's run is estimated above ``MAX_SECONDS`` or ``MAX_STEPS``
        (:meth:`ForcePlan.refusal`).
    """
    from .collision import CollisionModel
    from .simulation import ForceModel
    from .sticking import StickingForceModel

    if not isinstance(grasp, Grasp):
        raise ValueError(f"grasp must be a graspnb.Grasp, got {type(grasp).__name__}")
    _validate.choice(method, "method", METHODS)
    rigid = [i + 1 for i, c in enumerate(grasp.contacts) if math.isinf(c.stiffness)]
    if rigid:
        raise ValueError(f"contacts {rigid} are rigid; measured_margin needs a finite "
                         "stiffness at every contact")
    if tangential_stiffness is not None and method != "force":
        raise ValueError("tangential_stiffness: sticking contacts run in the force model "
                         "only (method='force')")
    start = time.perf_counter()
    if method == "collision":
        settings = settings_for(grasp)
        extra = {} if collision is None else {"collision": collision}
        model = CollisionModel(grasp, settings, tip_radius=tip_radius, **extra)
        scale = 1.0
    else:
        plan = force_plan(grasp, tangential_stiffness, turn)
        why = plan.refusal()
        if why is not None:
            raise RunTooLong(f"the force model {why}")
        settings, scale = plan.settings, plan.scale
        if tangential_stiffness is not None:
            model = StickingForceModel(plan.grasp, plan.tangential_stiffness, settings)
        else:
            model = ForceModel(plan.grasp, settings)
    found = model.slow_mode_estimate()
    # In the grasp's own units the mass is s m: then mass x eigenvalue is its margin.
    mass = settings.object_mass * scale
    return MeasuredMargin(method, float(found.eigenvalue), mass * float(found.eigenvalue),
                          mass * float(found.noise), mass, int(found.steps),
                          time.perf_counter() - start)
