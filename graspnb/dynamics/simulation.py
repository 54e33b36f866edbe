r"""The dynamic check: pymunk models of a grasp, and r* from simulated motion alone.

Two models of the same grasp, in consistent units mm, ms, g, N
(1 g mm/ms² = 1 N):

* :class:`ConstraintModel` follows the paper's multibody model (Fig. 5). A
  rigid contact is a pymunk ``GrooveJoint``: a pointed tip slides in a groove
  along the object's face, an object vertex slides in a groove along a flat
  finger. A finite-stiffness contact is a ``DampedSpring`` (no damping) on a
  small slider body, which sits in the finger (it does not rotate) or in the
  object (a ``GearJoint`` turns it with the object). Rest lengths give the
  preload at equilibrium. pymunk's groove joint is exact only where the
  lever arms of its two bodies lie along or across the groove (see
  :func:`_partner_offset`); off that, it does work, and the grasp's
  stability would depend on its inertia. So a slider in the object has its
  centre of mass on its contact normal, and a groove on the object is held,
  when the object's lever arm is oblique, by a partner that cannot turn (a
  finger slider locked by a ``GearJoint``, or a finger welded to the ground)
  whose centre of mass and moment of inertia cancel the error.
* :class:`ForceModel` is one body whose contact forces are computed every
  step from the circle-overlap potential (:mod:`graspnb.model.potential`), the
  natural model for all-finite grasps and finite curvatures. Forces are
  evaluated in the body's velocity update, after pymunk has moved it, so the
  step is symplectic Euler (forces from the pose before ``step()`` would give
  forward Euler).

:func:`graspnb.dynamics.threshold.simulated_threshold` perturbs the equilibrium
with ± symmetrised kicks, fits the recorded motion with a matrix pencil and
iterates on r until the slow mode's eigenvalue is zero. Neither the estimator
nor the models evaluate the analytic stiffness or the paper's formulas. Settings
under which the simulation cannot give a trustworthy r* raise a
:class:`~graspnb.dynamics.base.SimulationError` that names the cause.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from ..model.curvature import curvature_kind
from ..model.grasp import Contact, Grasp, tangent
from ..model.potential import contact_generalized_force
from .base import (
    GROOVE,
    SPRING_BASE,
    Model,
    SimulationSettings,
    as_pair,
    check_grasp,
    degrees_of_freedom,
)

SPRING_PLACEMENTS = ("finger", "object")
_DEFAULT = SimulationSettings()
_WELDED_MASS = 1e6  # a welded finger's mass over the object's: the solver barely moves it


def _tip(contact: Contact) -> str:
    kinds = tuple(str(k) for k in curvature_kind([contact.finger_curvature,
                                                  contact.object_curvature]))
    if kinds == ("sharp", "flat"):
        return "p"
    if kinds == ("flat", "sharp"):
        return "f"
    raise ValueError("ConstraintModel takes pointed (K_A = inf, K_B = 0) or flat (K_A = 0, "
                     "K_B = inf) contacts; use ForceModel for finite curvatures, got "
                     f"K_A = {contact.finger_curvature}, K_B = {contact.object_curvature}")


class ConstraintModel(Model):
    """The paper's multibody model: constraints for rigid contacts, sprung sliders otherwise.

    Parameters
    ----------
    grasp : Grasp
        In equilibrium, with pointed or flat contacts.
    spring_in : {'finger', 'object'}
        Where the slider of each finite-stiffness contact sits (Fig. 5).
    settings : SimulationSettings
    """

    def __init__(self, grasp: Grasp, spring_in: str = "finger",
                 settings: SimulationSettings = _DEFAULT):
        check_grasp(grasp)
        if spring_in not in SPRING_PLACEMENTS:
            raise ValueError(f"spring_in must be 'finger' or 'object', got {spring_in!r}")
        if not isinstance(settings, SimulationSettings):
            raise ValueError("settings must be a SimulationSettings")
        self.tips = [_tip(c) for c in grasp.contacts]
        self.grasp, self.spring_in, self.settings = grasp, spring_in, settings
        self.sliders_in_fingers = spring_in == "finger"
        self.dof = degrees_of_freedom(grasp)
        self._check_time_step()

    def build_space(self, kick_sign):
        s = self.settings
        space = pymunk.Space()
        space.iterations = s.iterations
        static = space.static_body
        body = self._object_body(space)
        com = np.asarray(s.centre_of_mass, dtype=float)  # object frame = world frame at rest
        parts, fingers = [], []  # fingers: (the body that carries the finger or None, n)
        for c, tip in zip(self.grasp.contacts, self.tips, strict=True):
            p, n = c.position, c.direction
            t = tangent(n)
            if self.spring_in == "object" and not c.rigid:
                parts += self._object_slider(body, static, c, tip, p, n, t, com)
                fingers.append((None, n))
                continue
            # The contact groove joins the object to a partner that cannot
            # turn: the ground, a finger slider, or (to fix the groove's
            # effective mass, see _partner_offset) a finger welded to the ground.
            offset = _partner_offset(p - com, n, t)
            centre = p - offset  # the partner's centre of mass, world frame
            if c.rigid and not offset.any():
                partner = static
                anchor = as_pair(p)
                fingers.append((None, n))
            else:
                mass = s.slider_mass if not c.rigid else _WELDED_MASS * s.object_mass
                partner = pymunk.Body(mass, s.object_moment if offset.any() else math.inf)
                partner.position = as_pair(centre)
                anchor = as_pair(offset)
                parts.append(partner)
                fingers.append((None if c.rigid else partner, n))
                if offset.any():  # it may not turn, whatever its moment of inertia
                    parts.append(pymunk.GearJoint(static, partner, 0.0, 1.0))
                if c.rigid:
                    parts.append(pymunk.PivotJoint(static, partner, as_pair(centre), (0.0, 0.0)))
                else:  # slides along the finger's axis on its spring
                    parts += [
                        pymunk.GrooveJoint(static, partner, as_pair(centre - GROOVE * n),
                                           as_pair(centre + GROOVE * n), (0.0, 0.0)),
                        pymunk.DampedSpring(static, partner, as_pair(centre - SPRING_BASE * n),
                                            (0.0, 0.0), SPRING_BASE + c.preload / c.stiffness,
                                            c.stiffness, 0.0),
                    ]
            if tip == "p":  # the finger's tip slides along the object's face
                parts.append(pymunk.GrooveJoint(body, partner, as_pair(p - GROOVE * t),
                                                as_pair(p + GROOVE * t), anchor))
            else:  # the object's vertex slides along the finger's flat face
                local = np.asarray(anchor)  # the vertex in the partner's frame
                parts.append(pymunk.GrooveJoint(partner, body, as_pair(local - GROOVE * t),
                                                as_pair(local + GROOVE * t), as_pair(p)))
        space.add(*parts)
        self._kick(body, kick_sign)

        channels = self.pose_channels(body)

        def finger_offsets():
            # A finger's position along its axis; 0 where it is fixed (or its spring
            # sits in the object).
            return tuple(0.0 if f is None else (f.position[0] * n[0] + f.position[1] * n[1])
                         for f, n in fingers)

        self._finger_reader = finger_offsets
        return space, channels

    def _object_slider(self, body, static, c, tip, p, n, t, com):
        """A slider in the object: it slides along the object's normal and turns with it.

        Its centre of mass lies on the normal line, at the foot of the
        object's centre of mass. Then every lever arm of its grooves lies
        along or across the groove, where pymunk's groove joint is exact
        (see :func:`_partner_offset`): the object's (across, in the groove
        along the normal) and the slider's own (along its axis). Its moment
        of inertia, ``slider_mass`` times 1 mm², adds to the object's.
        """
        s = self.settings
        foot = p + float(np.dot(com - p, n)) * n
        tip_point = p - foot  # the slider's contact point, in its own frame
        reach = abs(float(np.dot(tip_point, n))) + GROOVE
        slider = pymunk.Body(s.slider_mass, s.slider_mass)
        slider.position = as_pair(foot)
        parts = [
            slider,
            pymunk.GrooveJoint(body, slider, as_pair(p - reach * n), as_pair(p + reach * n),
                               (0.0, 0.0)),
            pymunk.GearJoint(body, slider, 0.0, 1.0),
            pymunk.DampedSpring(body, slider, as_pair(p + SPRING_BASE * n), as_pair(tip_point),
                                SPRING_BASE + c.preload / c.stiffness, c.stiffness, 0.0),
        ]
        if tip == "p":  # the fixed tip slides along the slider's face
            parts.append(pymunk.GrooveJoint(slider, static, as_pair(tip_point - GROOVE * t),
                                            as_pair(tip_point + GROOVE * t), as_pair(p)))
        else:  # the slider's vertex slides along the fixed flat finger
            parts.append(pymunk.GrooveJoint(static, slider, as_pair(p - GROOVE * t),
                                            as_pair(p + GROOVE * t), as_pair(tip_point)))
        return parts


def _partner_offset(lever, n, t, stretch: float = 3.0) -> np.ndarray:
    r"""Where a contact groove's partner body has its centre of mass, relative to the contact.

    pymunk's ``GrooveJoint`` computes the impulse that would stop all
    relative motion of its two points (a pivot's) and keeps only its
    component along the groove's normal ``n``. That is the constraint
    impulse only if ``n`` is a principal direction of the joint's effective
    mass :math:`\sum_b m_b^{-1} I + I_b^{-1} r_b^\perp r_b^{\perp T}`: if a
    lever arm :math:`r_b` is neither along nor across the groove, sliding
    leaks into the normal direction and the joint does work (the grasp
    flutters or is damped, depending on where the centre of mass is). The
    object's lever :math:`r = a n + b t` is fixed by its centre of mass; a
    partner that cannot turn (welded or gear-locked) has a free moment of
    inertia (set equal to the object's) and a free centre of mass, placed at
    ``-offset`` from the contact with
    :math:`\rho = -s a\, n + (b / s)\, t` (``s = stretch``), which cancels
    the object's cross term, :math:`\rho_n \rho_t = -a b`. The short
    :math:`\rho_t` keeps the partner's own share of the normal effective
    mass, and so the solver passes it costs, small (:math:`1/s^2`).

    Returns
    -------
    numpy.ndarray, shape (2,)  [mm]
        Zero when the object's lever is already along or across the groove.
    """
    a, b = float(np.dot(lever, n)), float(np.dot(lever, t))
    if abs(a * b) <= 1e-12 * float(np.dot(lever, lever)):
        return np.zeros(2)
    return -(a * stretch) * n + (b / stretch) * t


class ForceModel(Model):
    """One rigid body; the contact forces come from the contact potential every step.

    Parameters
    ----------
    grasp : Grasp
        In equilibrium, every contact with finite stiffness (any curvatures).
    settings : SimulationSettings
    """

    def __init__(self, grasp: Grasp, settings: SimulationSettings = _DEFAULT):
        check_grasp(grasp)
        rigid = [i for i, c in enumerate(grasp.contacts) if c.rigid]
        if rigid:
            raise ValueError(f"ForceModel needs finite stiffness; contacts {rigid} are rigid "
                             "(use ConstraintModel)")
        if not isinstance(settings, SimulationSettings):
            raise ValueError("settings must be a SimulationSettings")
        self.grasp, self.settings, self.dof = grasp, settings, 3
        self._check_time_step()

    def _wrench(self, x, y, theta):
        """Net contact force [N] and moment [N mm] on the object at a pose."""
        fx = fy = moment = 0.0
        for c in self.grasp.contacts:
            cfx, cfy, cm = contact_generalized_force(c, (x, y, theta))
            fx, fy, moment = fx + cfx, fy + cfy, moment + cm
        return fx, fy, moment

    def build_space(self, kick_sign):
        space = pymunk.Space()
        body = self._object_body(space)
        wrench = self._wrench

        def contact_forces(b, gravity, damping, dt):
            # Called after pymunk moved the body: forces from the new pose.
            x, y = b.position
            fx, fy, moment = wrench(x, y, b.angle)
            b.force = (0.0, 0.0)
            b.torque = 0.0
            b.apply_force_at_world_point((fx, fy), b.position)  # at the reference point
            b.torque += moment
            pymunk.Body.update_velocity(b, gravity, damping, dt)

        body.velocity_func = contact_forces
        self._kick(body, kick_sign)

        channels = self.pose_channels(body)
        resting = (0.0,) * len(self.grasp)
        self._finger_reader = lambda: resting  # the potential's fingers are fixed in space
        return space, channels
