r"""The dynamic check of contacts that stick: a pymunk model written from the geometry alone.

:class:`StickingForceModel` is one rigid body (the object) in pymunk. Each finger is
a massless rigid tip held by a normal spring :math:`k_n` (preloaded by
:math:`F_{n0}`) and a tangential spring :math:`k_t` at its contact point, and does
not turn (:math:`k_r \to \infty`). Its tip sticks to the object and rolls on it
without slipping, so at every step the finger's position follows from the object's
pose: the two circles touch, and the arcs travelled on both are equal. The spring
force then acts on the object at the current contact point. Everything is computed
in world coordinates in plain floats; the model evaluates neither the local
stiffness of :mod:`graspnb.model.friction` nor any stability verdict, so the thresholds
it finds check them.

The recording, the fit of the slow mode and :func:`graspnb.dynamics.threshold.simulated_threshold`
are those of the frictionless dynamic check. Units: mm, ms, g, N.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _validate
from ..model.curvature import radius_of
from ..model.grasp import Grasp
from .base import SimulationSettings
from .simulation import ForceModel


class _StickingContact:
    """One sticking, rolling contact in plain floats (see :func:`sticking_contact_force`)."""

    def __init__(self, contact, tangential: float):
        self.px, self.py = (float(v) for v in contact.position)
        self.nx, self.ny = (float(v) for v in contact.direction)
        self.tx, self.ty = self.ny, -self.nx  # the local x_i axis
        self.ra, self.rb = radius_of(contact.finger_curvature), radius_of(contact.object_curvature)
        if self.ra < 0 or self.rb < 0 or (math.isinf(self.ra) and math.isinf(self.rb)):
            raise ValueError("StickingForceModel takes convex tips and objects (a point, a "
                             "circle or a straight edge on either side, not both straight)")
        self.f0, self.kn, self.kt = (float(contact.preload), float(contact.stiffness),
                                     float(tangential))

    def force(self, x, y, theta):
        """Force (F_x, F_y) [N] on the object and its moment [N mm] about (x, y)."""
        c, s = math.cos(theta), math.sin(theta)
        px, py, nx, ny, tx, ty = self.px, self.py, self.nx, self.ny, self.tx, self.ty
        ra, rb = self.ra, self.rb
        if math.isinf(rb):  # the object's straight face rolls on the tip (a point if ra = 0)
            # Equal arcs: the contact moves back along the face by ra * theta.
            mx, my = px - ra * theta * tx, py - ra * theta * ty
            qx, qy = x + c * mx - s * my, y + s * mx + c * my  # contact point
            ex, ey = c * nx - s * ny, s * nx + c * ny  # the face's normal, turned
            ax, ay = qx - px - ra * (ex - nx), qy - py - ra * (ey - ny)  # finger's shift
        elif math.isinf(ra):  # the object's circle (a point if rb = 0) rolls on a flat finger
            bx, by = px + rb * nx, py + rb * ny
            cx, cy = x + c * bx - s * by, y + s * bx + c * by  # object's centre, moved
            qx, qy = cx - rb * nx, cy - rb * ny
            # The finger's point that was touching is now ahead of the contact by rb theta.
            ax, ay = qx + rb * theta * tx - px, qy + rb * theta * ty - py
        else:  # two circles (or a point on either): the normal turns by theta rb / (ra + rb)
            bx, by = px + rb * nx, py + rb * ny
            cx, cy = x + c * bx - s * by, y + s * bx + c * by
            beta = theta * rb / (ra + rb)
            cb, sb = math.cos(beta), math.sin(beta)
            ex, ey = cb * nx - sb * ny, sb * nx + cb * ny
            ox, oy = cx - (ra + rb) * ex, cy - (ra + rb) * ey  # finger's centre
            qx, qy = ox + ra * ex, oy + ra * ey
            ax, ay = ox - (px - ra * nx), oy - (py - ra * ny)
        along_n = ax * nx + ay * ny
        along_t = ax * tx + ay * ty
        push = self.f0 - self.kn * along_n  # the mount's springs push the massless finger
        fx = push * nx - self.kt * along_t * tx
        fy = push * ny - self.kt * along_t * ty
        return fx, fy, (qx - x) * fy - (qy - y) * fx


def sticking_contact_force(contact, tangential: float, pose) -> tuple[float, float, float]:
    """Force ``(F_x, F_y, M)`` [N, N, N mm] of one sticking contact on the object at ``pose``.

    ``pose`` is the object's ``(x [mm], y [mm], theta [rad])`` from rest; the moment
    is about the object's reference point (O at rest). See :class:`StickingForceModel`.
    """
    x, y, theta = (float(v) for v in pose)
    return _StickingContact(contact, tangential).force(x, y, theta)


class StickingForceModel(ForceModel):
    """One rigid body held by fingers whose tips stick and roll (tips that do not turn).

    Parameters
    ----------
    grasp : Grasp
        In equilibrium, every contact with finite normal stiffness; tips and objects
        convex (points, circles, straight edges).
    tangential : sequence of float  [N/mm]
        :math:`k_t \\ge 0` of each contact, finite.
    settings : SimulationSettings, optional
        The frictionless dynamic check's defaults if not given.
    """

    def __init__(self, grasp: Grasp, tangential, settings: SimulationSettings | None = None):
        if not isinstance(grasp, Grasp):
            raise ValueError(f"grasp must be a graspnb.Grasp, got {type(grasp).__name__}")
        values = np.broadcast_to(np.asarray(tangential, dtype=float), (len(grasp),))
        self.tangential = tuple(_validate.real(float(v), f"tangential[{i}]", minimum=0.0)
                                for i, v in enumerate(values))
        self._contacts = [_StickingContact(c, kt)
                          for c, kt in zip(grasp.contacts, self.tangential, strict=True)]
        super().__init__(grasp, SimulationSettings() if settings is None else settings)

    def fastest_rate(self) -> float:
        """Upper bound [rad/ms] on the springs' angular frequencies (normal and tangential)."""
        s = self.settings
        rate = 0.0
        for c, kt in zip(self.grasp.contacts, self.tangential, strict=True):
            (rx, ry), (nx, ny) = c.position - np.asarray(s.centre_of_mass), c.direction
            for k, (ux, uy) in ((c.stiffness, (nx, ny)), (kt, (ny, -nx))):
                arm = float(rx * uy - ry * ux)
                rate += k * (1.0 / s.object_mass + arm**2 / s.object_moment)
        return math.sqrt(rate)

    def _wrench(self, x, y, theta):
        fx = fy = moment = 0.0
        for c in self._contacts:
            cfx, cfy, cm = c.force(x, y, theta)
            fx, fy, moment = fx + cfx, fy + cfy, moment + cm
        return fx, fy, moment

    def build_space(self, kick_sign):
        space, channels = super().build_space(kick_sign)
        self._finger_reader = None  # its tips follow the pose along two springs: not recorded
        return space, channels
