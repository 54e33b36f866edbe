r"""Contact potential: the overlap of the finger and object circles.

At contact i the finger surface is a circle of radius :math:`1/K_A` with its
centre fixed in space, the object surface a circle of radius :math:`1/K_B`
with its centre fixed to the object; both centres lie on the contact normal.
For an object pose :math:`q = (x, y, \theta)` about O the overlap
:math:`w_i(q)` is the rigid-body penetration of Eq. 1, and

.. math:: V(q) = \sum_i F_{n0,i}\, w_i + \tfrac12 k_i w_i^2 .

At an equilibrium the Hessian of V is :math:`\mathbf{K}_{tot}` of Eq. 6 (a
property test checks it), and :math:`-\nabla V` is the contact force acting
along the line through the two centres: the force a simulation applies.

The functions take a ``backend`` module (``numpy`` or ``sympy``) so that the
same geometry serves numeric simulation and exact differentiation.
"""

from __future__ import annotations

import math

import numpy as np

from .curvature import radius_of
from .grasp import Contact


def _rotate(backend, theta, v):
    c, s = backend.cos(theta), backend.sin(theta)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1])


def _object_point(backend, pose, point):
    """A point fixed to the object, given at pose 0, moved to ``pose``."""
    x, y, theta = pose
    rx, ry = _rotate(backend, theta, point)
    return (x + rx, y + ry)


def contact_overlap(contact: Contact, pose, backend=np):
    """Overlap ``w`` [mm] of one contact at object pose ``(x, y, theta)`` [mm, mm, rad].

    Zero at pose 0; positive when the object presses further into the finger.
    Flat and pointed surfaces are the exact limits (a line, a point).
    """
    ka, kb = contact.finger_curvature, contact.object_curvature
    p, n = contact.position, contact.direction
    if ka == 0.0:  # flat finger: a fixed line through p with normal n
        rb = radius_of(kb)
        centre_b = _object_point(backend, pose, p + rb * n)
        return rb - (n[0] * (centre_b[0] - p[0]) + n[1] * (centre_b[1] - p[1]))
    if kb == 0.0:  # flat object face: a line through p with normal -n, moving with the object
        ra = radius_of(ka)
        centre_a = p - ra * n
        face = _object_point(backend, pose, p)
        normal = _rotate(backend, pose[2], n)
        return ra + normal[0] * (centre_a[0] - face[0]) + normal[1] * (centre_a[1] - face[1])
    ra = radius_of(ka)
    rb = radius_of(kb)
    centre_a = p - ra * n
    centre_b = _object_point(backend, pose, p + rb * n)
    gap = backend.sqrt((centre_b[0] - centre_a[0]) ** 2 + (centre_b[1] - centre_a[1]) ** 2)
    # Signed radii: when ra + rb < 0 (a concave surface round a convex one)
    # the overlap grows with the distance of the centres.
    total = ra + rb
    return total - gap if total > 0 else total + gap


def grasp_potential(contacts, pose, backend=np):
    """:math:`V(q) = \\sum_i F_{n0,i} w_i + k_i w_i^2 / 2` [N mm]; all contacts finite."""
    energy = 0
    for i, c in enumerate(contacts):
        if c.rigid:
            raise ValueError(f"contacts[{i}] is rigid: the potential needs finite stiffness")
        w = contact_overlap(c, pose, backend)
        energy = energy + c.preload * w + 0.5 * c.stiffness * w**2
    return energy


def contact_generalized_force(contact: Contact, pose) -> tuple[float, float, float]:
    """Force ``(F_x, F_y, M_O)`` [N, N, N mm] of one contact on the object at ``pose``.

    This is :math:`-\\partial V_i/\\partial q` for :math:`V_i = F_{n0} w + k w^2/2`,
    written out by hand in plain floats because a simulation calls it every
    step: the force acts along the line through the two circle centres, the
    moment is about the object's reference point (O at pose 0).
    """
    x, y, theta = (float(v) for v in pose)
    c, s = math.cos(theta), math.sin(theta)
    ka, kb = contact.finger_curvature, contact.object_curvature
    px, py = float(contact.position[0]), float(contact.position[1])
    nx, ny = float(contact.direction[0]), float(contact.direction[1])
    if kb == 0.0:  # flat object face against a finger circle (or a point)
        ra = radius_of(ka)
        ax, ay = px - ra * nx, py - ra * ny  # finger centre, fixed
        qx, qy = c * nx - s * ny, s * nx + c * ny  # face normal, turned
        rpx, rpy = c * px - s * py, s * px + c * py  # face point, turned
        dx, dy = ax - x - rpx, ay - y - rpy
        w = ra + qx * dx + qy * dy
        gx, gy = -qx, -qy
        gt = (-qy * dx + qx * dy) - (qx * -rpy + qy * rpx)
    else:
        rb = radius_of(kb)
        bx, by = px + rb * nx, py + rb * ny
        armx, army = c * bx - s * by, s * bx + c * by  # object centre, turned
        if ka == 0.0:  # flat finger: a fixed line through p
            w = rb - (nx * (x + armx - px) + ny * (y + army - py))
            gx, gy = -nx, -ny
            gt = -(nx * -army + ny * armx)
        else:
            ra = radius_of(ka)
            gapx, gapy = x + armx - (px - ra * nx), y + army - (py - ra * ny)
            distance = math.hypot(gapx, gapy)
            sign = 1.0 if ra + rb > 0 else -1.0
            w = (ra + rb) - sign * distance
            ex, ey = gapx / distance, gapy / distance
            gx, gy = -sign * ex, -sign * ey
            gt = -sign * (ex * -army + ey * armx)
    magnitude = contact.preload + contact.stiffness * w
    return -magnitude * gx, -magnitude * gy, -magnitude * gt
