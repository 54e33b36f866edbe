"""An independent exact-energy check of the verdict on grasps with contacts at zero preload.

Nothing here calls the verdict's code: each contact's normal row comes from its point
and normal (the object's displacement at the point along the finger's force, per motion
about O), the loaded contacts' stiffness is the Hessian, by central differences, of the
exact contact potential (:mod:`graspnb.model.potential` in the plane,
:class:`graspnb.studies.ellipsoid_potential.HeldEllipsoid` in space), and the norm of a
motion is the RMS displacement of the contact points. The energy's form

    E(q) = q^T K_L q + sum_unloaded springs k max(0, -b.q)^2

is minimised over the unit sphere of the allowed motions (rigid loaded contacts: b.q = 0;
rigid unloaded ones: b.q >= 0, the object leaves them) by dense sampling and then a local
optimiser (SLSQP) from the best samples.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize

from graspnb.model.potential import contact_overlap
from graspnb.studies.ellipsoid_potential import HeldEllipsoid


def normal_rows(position, direction) -> np.ndarray:
    """(n, d): n . (displacement of p) per motion about O; the compression is -row . q."""
    p, nrm = np.asarray(position, float), np.asarray(direction, float)
    nrm = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
    if p.shape[1] == 2:  # displacement (dx - dtheta y, dy + dtheta x)
        return np.column_stack([nrm, p[:, 0] * nrm[:, 1] - p[:, 1] * nrm[:, 0]])
    return np.column_stack([nrm, np.cross(p, nrm)])  # n . (t + phi x p)


def rms_metric(position) -> np.ndarray:
    """M with q^T M q the mean squared displacement of the contact points."""
    p = np.asarray(position, float)
    M = 0
    for x in p:
        if p.shape[1] == 2:
            J = np.array([[1.0, 0.0, -x[1]], [0.0, 1.0, x[0]]])
        else:
            J = np.hstack([np.eye(3), -np.array([[0, -x[2], x[1]], [x[2], 0, -x[0]],
                                                  [-x[1], x[0], 0]])])
        M = M + J.T @ J
    return M / len(p)


def planar_hessian(contacts, h=1e-4) -> np.ndarray:
    """Hessian [N/mm, N, N mm] about O of sum F w + k w^2 / 2 (k = 0 where rigid)."""
    def V(q):
        total = 0.0
        for c in contacts:
            w = contact_overlap(c, tuple(q))
            k = 0.0 if math.isinf(c.stiffness) else c.stiffness
            total += c.preload * w + 0.5 * k * w**2
        return total

    H = np.zeros((3, 3))
    E = np.eye(3) * h
    for i in range(3):
        for j in range(3):
            H[i, j] = (V(E[i] + E[j]) - V(E[i] - E[j]) - V(-E[i] + E[j]) + V(-E[i] - E[j])) / (
                4 * h * h)
    return 0.5 * (H + H.T)


def spatial_hessian(semi_axes, rotation, centre, points, normals, radii, stiffness, preload):
    """The same in space, from :class:`HeldEllipsoid` (rigid contacts: k = 0, preload kept)."""
    if len(points) == 0:
        return np.zeros((6, 6))
    tips = tuple("pointed" if r == 0 else "flat" if math.isinf(r) else "round" for r in radii)
    held = HeldEllipsoid(np.asarray(semi_axes, float), np.asarray(rotation, float),
                         np.asarray(centre, float), np.asarray(points, float),
                         np.asarray(normals, float), tips,
                         np.where(np.isfinite(radii), radii, 1.0).astype(float),
                         np.where(np.isinf(stiffness), 0.0, stiffness).astype(float),
                         np.asarray(preload, float))
    return held.hessian()


def _null(rows, d):
    if len(rows) == 0:
        return np.eye(d)
    _, s, Vt = np.linalg.svd(np.vstack([rows, np.zeros((d, d))]))
    rank = int(np.sum(s > 1e-10 * max(s[0], 1e-300)))
    return Vt[rank:].T


def least_stiffness(K_L, position, direction, stiffness, preload, samples=20000, starts=30,
                    seed=0):
    """Minimum of E on the unit sphere (RMS contact motion) of the allowed motions [N/mm].

    Returns (minimum, motion about O) or (inf, None) where only q = 0 is allowed.
    """
    rows = normal_rows(position, direction)
    stiffness, preload = np.asarray(stiffness, float), np.asarray(preload, float)
    rigid, unloaded = np.isinf(stiffness), preload == 0
    d = rows.shape[1]
    N = _null(rows[rigid & ~unloaded], d)
    if N.shape[1] == 0:
        return math.inf, None
    M = N.T @ rms_metric(position) @ N
    L = np.linalg.cholesky(M)
    N = N @ np.linalg.inv(L).T  # y^T y = RMS^2 of N y
    K = N.T @ K_L @ N
    soft = rows[unloaded & ~rigid] @ N
    k = stiffness[unloaded & ~rigid]
    one_sided = rows[unloaded & rigid] @ N

    def energy(y):
        return y @ K @ y + np.sum(k * np.maximum(0.0, -(soft @ y)) ** 2)

    rng = np.random.default_rng(seed)
    f = N.shape[1]
    Y = rng.normal(size=(samples, f))
    Y /= np.linalg.norm(Y, axis=1, keepdims=True)
    feasible = np.all(Y @ one_sided.T >= 0, axis=1) if len(one_sided) else np.ones(samples, bool)
    if not feasible.any():
        # A cone too thin for sampling: start from its generators (the null space of
        # all but one of the one-sided rows) as well.
        Y = np.vstack([Y, *[s * v for v in _null(one_sided, f).T for s in (1, -1)]])
        feasible = np.all(Y @ one_sided.T >= -1e-12, axis=1)
        if not feasible.any():
            return math.inf, None
    Y = Y[feasible]
    values = np.einsum("si,ij,sj->s", Y, K, Y) + np.sum(
        k * np.maximum(0.0, -(Y @ soft.T)) ** 2, axis=1)
    best = float(values.min())
    arg = Y[int(np.argmin(values))]
    cons = [{"type": "eq", "fun": lambda y: y @ y - 1.0}]
    if len(one_sided):
        cons.append({"type": "ineq", "fun": lambda y: one_sided @ y})
    for y0 in Y[np.argsort(values)[:starts]]:
        res = minimize(energy, y0, method="SLSQP", constraints=cons,
                       options={"ftol": 1e-15, "maxiter": 500})
        y = res.x / np.linalg.norm(res.x)
        if len(one_sided) and np.min(one_sided @ y) < -1e-9:
            continue
        if energy(y) < best:
            best, arg = float(energy(y)), y
    return best, N @ arg


def planar_check(grasp, **kw):
    """:func:`least_stiffness` of a :class:`graspnb.Grasp`."""
    cs = grasp.contacts
    loaded = [c for c in cs if c.preload > 0 or math.isinf(c.stiffness) and c.preload > 0]
    K_L = planar_hessian(loaded) if loaded else np.zeros((3, 3))
    return least_stiffness(K_L, [c.position for c in cs], [c.direction for c in cs],
                           [c.stiffness for c in cs], [c.preload for c in cs], **kw)


def spatial_check(semi_axes, rotation, centre, points, radii, stiffness, preload, **kw):
    """:func:`least_stiffness` of an ellipsoid grasp (radii: one per finger, a sphere)."""
    from graspnb.studies.ellipsoids import surface_geometry

    points = np.asarray(points, float)
    normals = surface_geometry(np.asarray(semi_axes, float)[None],
                               np.asarray(rotation, float)[None],
                               np.asarray(centre, float)[None], points[None])[0][0]
    preload = np.asarray(preload, float)
    loaded = preload > 0
    K_L = spatial_hessian(semi_axes, rotation, centre, points[loaded], normals[loaded],
                          np.asarray(radii, float)[loaded], np.asarray(stiffness)[loaded],
                          preload[loaded])
    return least_stiffness(K_L, points, normals, stiffness, preload, **kw)


def expected_status(minimum, scale, tol=1e-7):
    """The status that a minimum [N/mm] implies, zero taken within ``tol`` of ``scale``."""
    if math.isinf(minimum):
        return "immobilised"
    if minimum > tol * scale:
        return "stable"
    if minimum < -tol * scale:
        return "unstable"
    return "marginal"
