r"""The static margin measured from simulated motion: mass times the slow mode's eigenvalue.

Whether a conservative grasp is stable does not depend on how its mass is distributed, so
the simulated object is given its centre of mass at the contacts' centroid and the mass
matrix :math:`m\,\mathrm{diag}(1, 1, L^2)` about it (L: the contacts' RMS distance from
the centroid). Then :math:`m\lambda` of the slowest mode is the smallest eigenvalue of the
stiffness per mm of RMS contact motion: the ``margin`` [N/mm] of
:func:`graspnb.assess_stability`, measured by a model that never evaluates it. The mass is
chosen so that the fastest contact mode stays well resolved by the time step.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .. import _validate
from ..model.grasp import Grasp
from .base import SimulationSettings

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


def settings_for(grasp: Grasp, tangential_stiffness=None) -> SimulationSettings:
    """Mass matrix m diag(1, 1, L²) about the contacts' centroid; m resolves the fastest mode."""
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
                    tip_radius: float = 0.0, collision=None) -> MeasuredMargin:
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

    Returns
    -------
    MeasuredMargin

    Raises
    ------
    ValueError
        A rigid contact, or a scene the collision model cannot build (its message says
        why); :class:`~graspnb.dynamics.base.SimulationError` when the record cannot give
        the slow mode.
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
    settings = settings_for(grasp, tangential_stiffness)
    start = time.perf_counter()
    if method == "collision":
        extra = {} if collision is None else {"collision": collision}
        model = CollisionModel(grasp, settings, tip_radius=tip_radius, **extra)
    elif tangential_stiffness is not None:
        model = StickingForceModel(grasp, tangential_stiffness, settings)
    else:
        model = ForceModel(grasp, settings)
    found = model.slow_mode_estimate()
    mass = settings.object_mass
    return MeasuredMargin(method, float(found.eigenvalue), mass * float(found.eigenvalue),
                          mass * float(found.noise), mass, int(found.steps),
                          time.perf_counter() - start)
