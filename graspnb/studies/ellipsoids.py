r"""Ellipsoids held by fingers: their exact surface geometry and balanced grasps, many at once.

An ellipsoid has semi-axes :math:`(a, b, c)` [mm] along the columns of a rotation
:math:`\mathbf{Q}` about its centre :math:`\mathbf{c}`: its points satisfy
:math:`(\mathbf{p} - \mathbf{c})^T \mathbf{A} (\mathbf{p} - \mathbf{c}) = 1` with
:math:`\mathbf{A} = \mathbf{Q}\,\mathrm{diag}(a^{-2}, b^{-2}, c^{-2})\,\mathbf{Q}^T`.
At a surface point the outward normal is :math:`\mathbf{A}(\mathbf{p} - \mathbf{c})`
normalised, and the curvature tensor (the shape operator, convex positive) is
:math:`\mathbf{P}\mathbf{A}\mathbf{P} / |\mathbf{A}(\mathbf{p} - \mathbf{c})|` on the
tangent plane (:math:`\mathbf{P}` the projection onto it): its two eigenvalues are the
principal curvatures, their eigenvectors the principal directions
(:func:`surface_geometry`). That geometry lives in :mod:`graspnb.model.outlines` (with
the other outlines) and is imported here.

Balanced six-finger grasps (:func:`antipodal_pairs`). Six frictionless fingers balance
only in special positions (six generic wrenches in six dimensions are independent). An
ellipsoid is symmetric about its centre, so two fingers at :math:`\pm\mathbf{p}` (about
the centre) with equal preloads cancel each other's force; three such pairs balance
when their couples :math:`\mathbf{p}_j \times \mathbf{n}_j` do, which is one condition
on the third pair: solved in closed form along a random great circle.

Units: mm, N.
"""

from __future__ import annotations

import numpy as np

from ..model.outlines import checked_ellipsoids as _shape
from ..model.outlines import form_matrix, surface_geometry, surface_point
from ..model.spatial import SpatialGraspArray

__all__ = ["antipodal_pairs", "axis_grasp", "ellipsoid_grasp", "form_matrix", "surface_geometry",
           "surface_point"]


def axis_grasp(semi_axes, rotation=None, centre=None):
    """Six fingers at the ends of an ellipsoid's three axes: points and inward normals.

    Returns ``(points, normals)``, each of shape (..., 6, 3), in the order +a, -a, +b,
    -b, +c, -c; equal preloads in each pair balance.
    """
    axes = np.asarray(semi_axes, dtype=float)
    Q = np.broadcast_to(np.eye(3), axes.shape + (3,)) if rotation is None else rotation
    c = np.zeros(axes.shape) if centre is None else centre
    body = np.repeat(np.eye(3), 2, axis=0) * np.tile([1.0, -1.0], 3)[:, None]
    points = surface_point(axes, Q, c, np.broadcast_to(body, axes.shape[:-1] + (6, 3)))
    normal, _, _ = surface_geometry(axes, Q, c, points)
    return points, normal


def _couple(A, p):
    """``p x n(p)`` per unit force for points ``p`` relative to the centre."""
    n = (A @ p[..., None])[..., 0]
    return np.cross(p, -n / np.linalg.norm(n, axis=-1, keepdims=True))


def antipodal_pairs(rng, semi_axes, rotation, tries: int = 8):
    """Random balanced six-finger grasps of ellipsoids: three pairs at ``p`` and ``-p``.

    The first two pairs' directions are uniform on the sphere (in the body frame); the
    third lies on a random great circle, where its couple is in the plane of the first
    two couples (a quadratic in the circle's angle, solved exactly), and is kept when the
    three couples balance with positive weights. Grasps where no try succeeds are
    dropped.

    Parameters
    ----------
    rng : numpy.random.Generator
    semi_axes : array_like, shape (m, 3)  [mm]
    rotation : array_like, shape (m, 3, 3)
    tries : int
        Great circles tried per grasp.

    Returns
    -------
    keep : numpy.ndarray of int, shape (k,)
        Indices of the grasps found.
    points : numpy.ndarray, shape (k, 6, 3)  [mm]
        Relative to the centre, in frame O; pairs ``(p_j, -p_j)``.
    weights : numpy.ndarray, shape (k, 6)
        Relative preloads (positive, largest 1), equal within each pair.
    """
    axes, Q, _ = _shape(semi_axes, rotation, np.zeros(3))
    m = axes.shape[0]
    A = form_matrix(axes, Q)
    found = np.zeros(m, dtype=bool)
    P = np.zeros((m, 3, 3))
    W = np.zeros((m, 3))
    for _ in range(tries):
        todo = np.flatnonzero(~found)
        if todo.size == 0:
            break
        Ak = A[todo]
        d = rng.normal(size=(todo.size, 4, 3))
        p12 = surface_point(axes[todo], Q[todo], np.zeros((todo.size, 3)), d[:, :2])
        m1, m2 = _couple(Ak[:, None], p12)[:, 0], _couple(Ak[:, None], p12)[:, 1]
        normal = np.cross(m1, m2)
        # On the circle u(t) = cos t e1 + sin t e2 (frame O), the couple of the point along u
        # is normal to `normal` where u^T S u = 0, S = sym(A [normal]x): a quadratic in t.
        e1 = d[:, 2] / np.linalg.norm(d[:, 2], axis=-1, keepdims=True)
        e2 = d[:, 3] - np.sum(d[:, 3] * e1, -1, keepdims=True) * e1
        e2 /= np.linalg.norm(e2, axis=-1, keepdims=True)
        cross = np.zeros((todo.size, 3, 3))
        cross[:, 0, 1], cross[:, 0, 2], cross[:, 1, 2] = -normal[:, 2], normal[:, 1], -normal[:, 0]
        cross -= np.swapaxes(cross, 1, 2)
        S = Ak @ cross
        S = S + np.swapaxes(S, 1, 2)
        a, b, c = (np.einsum("mi,mij,mj->m", u, S, v) for u, v in ((e1, e1), (e1, e2), (e2, e2)))
        # a cos^2 + 2 b cos sin + c sin^2 = (a+c)/2 + R cos(2t - phase)
        mean, R, phase = (a + c) / 2, np.hypot((a - c) / 2, b), np.arctan2(b, (a - c) / 2)
        ok = R > np.abs(mean)
        t = (phase + np.arccos(np.clip(-mean / np.where(ok, R, 1.0), -1, 1))) / 2
        u = np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2
        scale = 1.0 / np.sqrt(np.einsum("mi,mij,mj->m", u, Ak, u))
        p3 = u * scale[:, None]
        m3 = _couple(Ak, p3)
        # w1 m1 + w2 m2 = -m3 in the plane of m1, m2 (least squares: m3 is in it).
        # The 2 x 2 normal equations by Cramer's rule: a sphere's couples all vanish.
        g11, g12, g22 = (np.sum(u * v, -1) for u, v in ((m1, m1), (m1, m2), (m2, m2)))
        r1, r2 = -np.sum(m1 * m3, -1), -np.sum(m2 * m3, -1)
        det = g11 * g22 - g12**2
        with np.errstate(divide="ignore", invalid="ignore"):
            w12 = np.stack([(r1 * g22 - r2 * g12) / det, (g11 * r2 - g12 * r1) / det], -1)
        ok &= np.abs(det) > 1e-12 * np.maximum(g11 * g22, np.finfo(float).tiny)
        w = np.concatenate([w12, np.ones((todo.size, 1))], axis=1)
        with np.errstate(invalid="ignore"):
            residual = np.linalg.norm(np.einsum("mij,mj->mi", np.stack([m1, m2, m3], -1), w),
                                      axis=-1) / np.max(np.linalg.norm(
                                          np.stack([m1, m2, m3], 1), axis=-1), axis=1)
            good = ok & np.all(w > 0, axis=1) & (residual < 1e-9) & (
                np.min(w, axis=1) > 1e-3 * np.max(w, axis=1))
        hit = todo[good]
        P[hit] = np.stack([p12[good, 0], p12[good, 1], p3[good]], axis=1)
        W[hit] = w[good] / np.max(w[good], axis=1, keepdims=True)
        found[hit] = True
    keep = np.flatnonzero(found)
    points = np.repeat(P[keep], 2, axis=1) * np.tile([1.0, -1.0], 3)[None, :, None]
    return keep, points, np.repeat(W[keep], 2, axis=1)


def ellipsoid_grasp(semi_axes, rotation, centre, points, finger_radii, stiffness, preload,
                    finger_direction=None, equilibrium_tolerance: float = 1e-9,
                    ) -> SpatialGraspArray:
    """Spatial grasps of ellipsoids: the object's curvature from its exact geometry.

    Parameters
    ----------
    semi_axes, rotation, centre
        As in :func:`surface_point`, shape (m, ...).
    points : array_like, shape (m, n, 3)  [mm]
        Contact points on the surfaces, frame O.
    finger_radii : array_like, shape (m, n, 2), or broadcast to (m, n)  [mm]
        The tips' principal radii (one number: a sphere, 0 pointed, ``inf`` flat).
    stiffness, preload : array_like, shape (m, n)  [N/mm], [N]
    finger_direction : array_like, shape (m, n, 3), optional
        First principal direction of a tip with two radii.
    """
    normal, radii, direction = surface_geometry(semi_axes, rotation, centre, points)
    r = np.asarray(finger_radii, dtype=float)
    if r.shape != normal.shape[:-1] + (2,):
        r = np.broadcast_to(r, normal.shape[:-1])
        r = np.stack([r, r], axis=-1)
    return SpatialGraspArray(points, normal, r, radii, np.broadcast_to(stiffness, r.shape[:-1]),
                             np.broadcast_to(preload, r.shape[:-1]),
                             finger_axis=finger_direction, object_axis=direction,
                             equilibrium_tolerance=equilibrium_tolerance)
