r"""Balance restored after a change of geometry, for many grasps at once.

A perturbed or newly placed geometry is a point of some variables x (scaled: one unit is
one tolerance, or one degree of ``at``), mapped to contact points and inward normals by
the caller. Its preloads must balance for the verdict to mean anything. Four or more
planar contacts (seven or more spatial ones) balance on an open set of geometries, and
the preloads alone restore it; three planar contacts balance only when their lines of
action meet, six spatial ones when their wrenches are dependent, and then the geometry
must move as well.

:func:`restore_balance` tries the preloads alone first (the least change at the same
total, as :func:`graspnb.model.balance.balancing_preloads` takes it), and where they
cannot balance the geometry with every contact pressing, takes Gauss-Newton steps on the
net wrench :math:`r(x, F) = \mathbf{W}(x) F = 0` at fixed total :math:`\sum F`, each the
least change of :math:`(\Delta x, \Delta F / u)` in the Euclidean norm (u a preload's
unit). All grasps step together; every step is one batch of small pseudo-inverses.
"""

from __future__ import annotations

import numpy as np

from ..model.balance import FLOOR
from ..model.grasp import centroid_and_length

#: Relative net wrench at which the iteration stops (the grasp files accept 1e-6).
RESIDUAL = 1e-12


def net_wrench(points, normals, preloads, centre, length) -> np.ndarray:
    """Net preload wrench per total preload, moments about ``centre`` divided by
    ``length``: shape (m, 3) in the plane, (m, 6) in space (dimensionless)."""
    force = preloads[..., None] * normals
    arm = points - centre[:, None]
    if points.shape[-1] == 2:
        moment = (arm[..., 0] * force[..., 1] - arm[..., 1] * force[..., 0]).sum(axis=1)[:, None]
    else:
        moment = np.cross(arm, force).sum(axis=1)
    total = preloads.sum(axis=1, keepdims=True)
    return np.concatenate([force.sum(axis=1), moment / length[:, None]], axis=1) / total


def wrench_columns(points, normals, centre, length) -> np.ndarray:
    """The wrench matrix of each grasp, (m, r, n): columns (n_i, (p_i - c) x n_i / L)."""
    arm = points - centre[:, None]
    if points.shape[-1] == 2:
        moment = (arm[..., 0] * normals[..., 1] - arm[..., 1] * normals[..., 0])[..., None]
    else:
        moment = np.cross(arm, normals)
    return np.swapaxes(np.concatenate([normals, moment / length[:, None, None]], axis=-1),
                       1, 2)


def restore_balance(geometry, derivative, x, preloads, preload_unit, *, steps: int = 12):
    """Balance every grasp again: the preloads first, then the geometry with them.

    1. The least change of the preloads alone (the geometry kept), keeping their sum:
       accepted where it balances with every contact at or above
       :data:`graspnb.model.balance.FLOOR` of the mean preload.
    2. Elsewhere (no balance of that geometry keeps every contact pressing: three planar
       contacts whose lines no longer meet, a pinch turned off its line) the least change
       of the variables and the preloads together, a preload's change measured in
       ``preload_unit``, by Gauss-Newton steps.

    Parameters
    ----------
    geometry : callable
        ``geometry(x) -> (points (m, n, d) [mm], normals (m, n, d) unit)`` for x of
        shape (m, q); q may be 0 (the geometry is fixed and only the preloads change).
    derivative : callable
        ``derivative(x) -> (dP, dN)``, each (m, n, d, q): the derivatives of the points
        [mm] and normals by the variables (approximate ones slow the steps, not the result).
    x : numpy.ndarray, shape (m, q)
        The variables to start from (scaled).
    preloads : numpy.ndarray, shape (m, n)  [N]
        The preloads wanted; their sum is kept.
    preload_unit : numpy.ndarray, shape (m,)  [N]
        The preload change that weighs as much as a unit change of a variable in step 2.
    steps : int
        Most Gauss-Newton steps.

    Returns
    -------
    x : numpy.ndarray, shape (m, q)
        The variables of the balanced geometry.
    preloads : numpy.ndarray, shape (m, n)  [N]
    ok : numpy.ndarray of bool, shape (m,)
        Balanced to :data:`RESIDUAL` (relative) with every preload at or above the floor.
    residual : numpy.ndarray, shape (m,)
        The relative net wrench left.
    """
    x = np.array(x, dtype=float)
    F = np.array(preloads, dtype=float)
    m, q = x.shape
    n = F.shape[1]
    mean = F.sum(axis=1) / n
    points, normals = geometry(x)
    centre, length = centroid_and_length(points)
    keep = np.zeros((m, q), dtype=bool)
    _, F1 = _iterate(geometry, derivative, x, F, np.full(m, 1.0), centre, length, keep, 2)
    r = net_wrench(points, normals, F1, centre, length)
    first = _fine(r, F1, mean)
    F = np.where(first[:, None], F1, F)
    later = np.flatnonzero(~first)
    if later.size and q:
        unit = np.broadcast_to(np.asarray(preload_unit, dtype=float), (m,))[later]
        x[later], F[later] = _iterate(geometry, derivative, x[later], F[later], unit,
                                      centre[later],
                                      length[later], np.ones((later.size, q), dtype=bool),
                                      steps)
    points, normals = geometry(x)
    r = net_wrench(points, normals, F, centre, length)
    return x, F, _fine(r, F, mean), np.max(np.abs(r), axis=1)


def _fine(r, F, mean):
    return (np.max(np.abs(r), axis=1) <= 1e3 * RESIDUAL) & np.all(
        F >= FLOOR * mean[:, None] * (1 - 1e-9), axis=1)


def _wrench_derivative(P, N, dP, dN, F, centre, length):
    """d(net wrench per total preload)/dx, (m, r, q), from dP, dN of shape (m, n, d, q)."""
    total = F.sum(axis=1)[:, None, None]
    arm = P - centre[:, None]
    w = F[:, :, None, None]
    force = (w * dN).sum(axis=1)
    if P.shape[-1] == 2:
        moment = (w[..., 0, :] * (dP[..., 0, :] * N[..., 1:2] - dP[..., 1, :] * N[..., 0:1]
                                  + arm[..., 0:1] * dN[..., 1, :]
                                  - arm[..., 1:2] * dN[..., 0, :])).sum(axis=1)[:, None]
    else:
        moment = (w * (np.cross(dP, N[..., None], axisa=2, axisb=2, axisc=2)
                       + np.cross(arm[..., None], dN, axisa=2, axisb=2, axisc=2))).sum(axis=1)
    return np.concatenate([force, moment / length[:, None, None]], axis=1) / total


def _iterate(geometry, derivative, x, F, unit, centre, length, free, steps):
    """Gauss-Newton steps on the net wrench: least change of ``(x[free], dF / unit)``.
    ``unit`` [N] per grasp; with no free variable, one step is the exact projection of the
    preloads (the equations are linear in them)."""
    x, F = x.copy(), F.copy()
    m, q = x.shape
    n = F.shape[1]
    total = F.sum(axis=1)
    active = np.ones(m, dtype=bool)
    points, normals = geometry(x)
    for _ in range(steps):
        r = net_wrench(points, normals, F, centre, length)
        active &= np.max(np.abs(r), axis=1) > RESIDUAL
        if not active.any():
            break
        idx = np.flatnonzero(active)
        xa, Fa = x[idx], F[idx]
        W = wrench_columns(points[idx], normals[idx], centre[idx], length[idx])
        rows = W.shape[1]
        cols = np.flatnonzero(free[idx].any(axis=0)) if q else np.zeros(0, dtype=int)
        if cols.size:
            dP, dN = derivative(xa)
            J = _wrench_derivative(points[idx], normals[idx], dP, dN, Fa, centre[idx],
                                   length[idx])[:, :, cols] * free[idx][:, None, cols]
        else:
            J = np.zeros((idx.size, rows, 0))
        u = unit[idx][:, None, None]
        A = np.zeros((idx.size, rows + 1, cols.size + n))
        A[:, :rows, :cols.size] = J
        A[:, :rows, cols.size:] = W / total[idx, None, None] * u
        A[:, rows, cols.size:] = 1.0  # the total kept
        rhs = np.concatenate([-r[idx], np.zeros((idx.size, 1))], axis=1)
        delta = np.einsum("mij,mj->mi", np.linalg.pinv(A, rcond=1e-10), rhs)
        x[idx[:, None], cols[None]] = xa[:, cols] + delta[:, :cols.size]
        F[idx] = Fa + delta[:, cols.size:] * u[:, 0]
        points[idx], normals[idx] = geometry(x[idx])
    return x, F
