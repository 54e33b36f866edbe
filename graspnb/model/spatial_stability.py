r"""Stability of spatial grasps: the planar verdict's test in six degrees of freedom.

A spatial grasp (:class:`graspnb.model.spatial.SpatialGraspArray`) is stable when its
:math:`\mathbf{K}_{tot}` (6 x 6) is positive definite on the motions its rigid contacts
allow. The test is the planar one (:func:`graspnb.model.stability.assess_many`, steps
in :mod:`graspnb.model.definiteness`), fed the spatial terms:

1. Motions about the centroid c of the contact points,
   :math:`(\Delta\mathbf{t}, \mathbf{J}^{1/2}\Delta\boldsymbol{\phi})` with
   :math:`\mathbf{J}` the second moment of the contacts about c (``_turn_scale``):
   every entry of K is in N/mm, a motion's norm is the RMS displacement of the contact
   points, and a rigid motion of the grasp or a change of unit acts on K by an orthogonal
   congruence or a scale. (In the plane J is :math:`L^2`, L the contacts' RMS distance
   from c.)
2. Each contact is a spring :math:`k_n` along its normal (rigid: a first-order
   constraint :math:`\Delta z_i = 0`) plus its preload-driven part
   (:func:`graspnb.model.spatial.local_stiffness_array` with :math:`k_n = 0`).
3. The sign of the smallest eigenvalue of the equilibrated matrix against its rounding
   bound; margins in N/mm per mm of RMS contact motion; unloaded contacts as in the plane.

A spring or a preload term :data:`graspnb.model.definiteness.STIFF_RATIO` times stiffer
than every other term is resolved apart, as in the plane (``_split_stiff``): as it grows,
the verdict and the margin tend to those of the constraint it becomes.
"""

from __future__ import annotations

import numpy as np

from .definiteness import Terms, decide, stiff_terms
from .grasp import centroid_and_length, congruence
from .spatial import (
    SpatialGraspArray,
    stiffness_from_kinematics,
    transformation_array,
)
from .stability import StabilityArray, combine_unloaded, reason_text

_EPS = np.finfo(float).eps
_J = np.array([[0.0, -1.0], [1.0, 0.0]])
#: How a spatial mode is printed in a reason.
MOTION = "(dx, dy, dz, phi_x, phi_y, phi_z)"


def _conditioning(grasps: SpatialGraspArray):
    """Per grasp: digits lost where the two curvatures nearly cancel (concave on convex)."""
    return np.max(grasps.cancellation(), axis=1)


#: A turn about a line through every contact moves none of them; its unit is this
#: fraction of L (times the angle) instead.
_DEGENERATE_TURN = 1e-2


def _turn_scale(arms, length):
    r"""``J^{-1/2}`` with J the contacts' second moment, and a bound on its entries.

    A motion ``(t, phi)`` about the centroid moves the contacts by
    :math:`|t|^2 + \phi^T \mathbf{J} \phi` in mean square,
    :math:`\mathbf{J} = \overline{|a|^2 \mathbf{I} - a a^T}` over the arms a: the
    coordinates ``(t, J^{1/2} phi)`` have the RMS contact motion as their norm.
    """
    J = np.sum(arms**2, axis=-1).mean(axis=1)[:, None, None] * np.eye(3) - np.einsum(
        "mni,mnj->mij", arms, arms) / arms.shape[1]
    j, U = np.linalg.eigh(J)
    j = np.maximum(j, (_DEGENERATE_TURN * length[:, None]) ** 2)
    turn = (U / np.sqrt(j)[:, None, :]) @ np.swapaxes(U, 1, 2)
    return turn, 1.0 / np.sqrt(j[:, 0])


def _split_stiff(grasps, T, G_local, b, k, spring_mag, preload):
    r"""Springs and rolling terms far stiffer than the rest, taken out as exact limits.

    As in the plane (:mod:`graspnb.model.definiteness`). Of a contact's preload terms only
    the rolling block :math:`\mathbf{K}_{rr} = F_{n0}\mathbf{J}\mathbf{P}\mathbf{J}^T`
    (:math:`\mathbf{P}` the relative compliance) is unbounded: a flat finger on a nearly
    flat face rolls with stiffness :math:`F_{n0}
ho_B`. With :math:`\mathbf{P}`'s
    eigenvalues :math:`p_1 \ge p_2` (:math:`p_2 = \det\mathbf{P}/p_1`, exactly) and
    directions :math:`q_1, q_2`, a term :math:`F_{n0} p_1` that is
    :data:`graspnb.model.definiteness.STIFF_RATIO` times every other term becomes a signed
    spring along its row :math:`(0, \mathbf{J}q_1, 0)^T\mathbf{T}_i`, and the block keeps
    :math:`F_{n0} p_2 (\mathbf{J}q_2)(\mathbf{J}q_2)^T`, so the two never meet in a sum.
    """
    m, n = spring_mag.shape
    P = grasps.relative_compliance()
    a, d = P[..., 0, 0], P[..., 1, 1]
    c = 0.5 * (P[..., 0, 1] + P[..., 1, 0])
    # Halves first: entries near the largest float must not overflow in a sum.
    diff = 0.5 * a - 0.5 * d
    half = np.hypot(diff, c)
    p1 = 0.5 * a + 0.5 * d + half
    # The eigenvector of p1 from whichever row is the larger (stable for any split).
    first = np.abs(diff + half) >= np.abs(half - diff)
    q = np.where(first[..., None], np.stack([diff + half, c], -1),
                 np.stack([c, half - diff], -1))
    norm = np.hypot(q[..., 0], q[..., 1])[..., None]  # no squares: entries may be huge
    q = np.where(norm > 0, q / np.where(norm > 0, norm, 1.0), np.array([1.0, 0.0]))
    Jq1 = q @ _J.T
    Jq2 = np.stack([-Jq1[..., 1], Jq1[..., 0]], axis=-1)
    local_row = np.zeros((m, n, 6))
    local_row[..., 3:5] = Jq1
    row = np.einsum("mnk,mnkj->mnj", local_row, T)
    with np.errstate(over="ignore"):
        weight = preload * p1  # inf past the largest float: then that roll is a constraint
    overflow = np.isinf(weight)
    geometric_mag = np.where(overflow, 0.0, np.abs(weight)) * np.sum(row**2, axis=-1)
    rows_size = np.sum(T**2, axis=-1)
    rest = G_local.copy()
    rest[..., 3:5, 3:5] = 0.0
    rough = np.max(np.abs(rest) * np.sqrt(rows_size[..., :, None] * rows_size[..., None, :]),
                   axis=(-2, -1))
    mags = np.concatenate([spring_mag, geometric_mag], axis=1)
    marks = stiff_terms(mags, np.max(rough, axis=1))
    springs, geometric = marks[:, :n] & ~np.isinf(k), marks[:, n:] | overflow
    if not geometric.any():
        return G_local, b, k, springs
    with np.errstate(invalid="ignore", divide="ignore"):
        p2 = np.where(p1 > 0, grasps.relative_compliance_det() / np.where(p1 > 0, p1, 1.0), 0.0)
    kept = (preload * p2)[..., None, None] * Jq2[..., :, None] * Jq2[..., None, :]
    G_local = G_local.copy()
    G_local[..., 3:5, 3:5] = np.where(geometric[..., None, None], kept, G_local[..., 3:5, 3:5])
    return (G_local, np.concatenate([b, np.where(geometric[..., None], row, 0.0)], axis=1),
            np.concatenate([k, np.where(geometric, weight, 0.0)], axis=1),
            np.concatenate([springs, geometric & ~overflow], axis=1))


def spatial_terms(grasps: SpatialGraspArray, active) -> Terms:
    """Springs and the rest of every contact, about the centroid (step 1 in space)."""
    m, n = grasps.preload.shape
    centroid, length = centroid_and_length(grasps.position)
    turn, bound = _turn_scale(grasps.position - centroid[:, None], length)
    T = transformation_array(grasps.position - centroid[:, None], grasps.frames())
    T[..., 3:] = T[..., 3:] @ turn[:, None]
    preload = np.where(active, grasps.preload, 0.0)
    G_local = stiffness_from_kinematics(grasps.kinematics(), 0.0, preload)
    b = T[..., 2, :]
    k = np.where(active, grasps.stiffness, 0.0)
    size = np.sum(b**2, axis=-1)
    spring_mag = np.where(np.isinf(k), 0.0, k) * size
    G_local, b, k, stiff = _split_stiff(grasps, T, G_local, b, k, spring_mag, preload)
    # A bound on the terms' magnitudes that holds in every frame: |R| <= 1 entrywise.
    T_bar = np.abs(T)
    T_bar[..., :3, :3] = 1.0
    T_bar[..., 3:, 3:] = bound[:, None, None, None]
    A_G = congruence(T_bar, np.abs(G_local)).sum(axis=1)
    G = congruence(T, G_local).sum(axis=1)
    size = np.sum(b**2, axis=-1)
    far = 1.0 + np.max(np.linalg.norm(grasps.position, axis=-1), axis=1) / length
    gamma = (20 * n + 10) * _EPS * far * _conditioning(grasps)
    soft = np.where(np.isinf(k) | stiff, 0.0, np.abs(k))
    spring_norm = 10 * _EPS * far * np.sqrt(np.sum(soft * size, axis=1))
    return Terms(centroid, length, T, b, k, stiff, G, A_G, gamma, spring_norm, turn)


def assess_spatial(grasps: SpatialGraspArray, spectrum: bool = True) -> StabilityArray:
    r"""Verdicts on spatial grasps: positive definiteness of the 6 x 6 K_tot.

    One code path for one grasp (an array of one) and for many.

    Parameters
    ----------
    grasps : SpatialGraspArray
        All in equilibrium, force and moment (``ValueError`` otherwise: only then is
        K_tot symmetric, the Hessian of a potential).
    spectrum : bool
        Compute the eigenvalues, ``margin`` and modes (False: the verdict alone, faster).

    Returns
    -------
    StabilityArray
        ``eigenvalues`` (m, 6) [N/mm]; ``modes`` (m, 6, 6), columns
        ``(dx, dy, dz [mm], phi_x, phi_y, phi_z [rad])`` about O, 1 mm RMS contact motion.
    """
    if not isinstance(grasps, SpatialGraspArray):
        raise ValueError("grasps must be a graspnb.model.spatial.SpatialGraspArray, got "
                         f"{type(grasps).__name__}")
    ok = grasps.in_equilibrium()
    if not ok.all():
        i = int(np.flatnonzero(~ok)[0])
        raise ValueError(f"grasp {i} is not in equilibrium (relative residual "
                         f"{grasps.equilibrium_residual()[i]:.2e} > equilibrium_tolerance "
                         f"{grasps.equilibrium_tolerance:g}); its K_tot is not a stiffness")
    return combine_unloaded(lambda active, first: decide(
        spatial_terms(grasps, active), grasps.equilibrium_tolerance, spectrum), grasps.preload)


def spatial_reason(verdicts: StabilityArray, index: int, n_rigid: int) -> str:
    """The one-line reason of verdict ``index`` (as the planar verdict gives it)."""
    dof = int(verdicts.dof[index])
    mode = verdicts.modes[index][:, 0] if dof else None
    unloaded = np.flatnonzero(verdicts.unloaded[index]).tolist()
    return reason_text(str(verdicts.status[index]), dof, float(verdicts.margin[index]), mode,
                       unloaded, n_rigid, MOTION)
