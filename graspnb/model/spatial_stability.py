r"""Stability of spatial grasps: the planar verdict's test in six degrees of freedom.

A spatial grasp (:class:`graspnb.model.spatial.SpatialGraspArray`) is stable when its
:math:`\mathbf{K}_{tot}` (6 x 6) is positive definite on the motions its rigid contacts
allow. The test is the planar one (:func:`graspnb.model.stability.assess_many`, steps
in :mod:`graspnb.model.definiteness`), fed the spatial terms:

1. Motions about the centroid c of the contact points,
   :math:`(\Delta\mathbf{t}, \mathbf{J}^{1/2}\Delta\boldsymbol{\phi})` with
   :math:`\mathbf{J}` the second moment of the contacts about c (:func:`_turn_scale`):
   every entry of K is in N/mm, a motion's norm is the RMS displacement of the contact
   points, and a rigid motion of the grasp or a change of unit acts on K by an orthogonal
   congruence or a scale. (In the plane J is :math:`L^2`, L the contacts' RMS distance
   from c.)
2. Each contact is a spring :math:`k_n` along its normal (rigid: a first-order
   constraint :math:`\Delta z_i = 0`) plus its preload-driven part
   (:func:`graspnb.model.spatial.local_stiffness_array` with :math:`k_n = 0`).
3. The sign of the smallest eigenvalue of the equilibrated matrix against its rounding
   bound; margins in N/mm per mm of RMS contact motion; unloaded contacts as in the plane.

A spring :data:`graspnb.model.definiteness._STIFF_RATIO` times stiffer than every other
term is resolved apart, as in the plane; a preload term that large (a tip far flatter
than the rest of the contact) is not, so such contacts cost digits (the tolerance
grows with the relative curvature's conditioning).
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
#: How a spatial mode is printed in a reason.
MOTION = "(dx, dy, dz, phi_x, phi_y, phi_z)"


def _conditioning(grasps: SpatialGraspArray):
    """Per grasp: digits lost where the two curvatures nearly cancel (concave on convex)."""
    with np.errstate(divide="ignore"):
        curv = (np.max(np.abs(1.0 / grasps.finger_radii), axis=-1)
                + np.max(np.abs(1.0 / grasps.object_radii), axis=-1))
    c = grasps.relative_compliance()
    a, d = c[..., 0, 0], c[..., 1, 1]
    softest = 0.5 * (a + d) + np.hypot(0.5 * (a - d), 0.5 * (c[..., 0, 1] + c[..., 1, 0]))
    with np.errstate(invalid="ignore", over="ignore"):
        cancel = curv * softest
    cancel = np.where(np.isfinite(cancel) & (cancel > 1.0), cancel, 1.0)
    return np.max(cancel, axis=1)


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
    # A bound on the terms' magnitudes that holds in every frame: |R| <= 1 entrywise.
    T_bar = np.abs(T)
    T_bar[..., :3, :3] = 1.0
    T_bar[..., 3:, 3:] = bound[:, None, None, None]
    A_G = congruence(T_bar, np.abs(G_local)).sum(axis=1)
    G = congruence(T, G_local).sum(axis=1)
    size = np.sum(b**2, axis=-1)
    spring_mag = np.where(np.isinf(k), 0.0, k) * size
    stiff = stiff_terms(spring_mag, np.max(np.abs(A_G), axis=(1, 2))) & ~np.isinf(k)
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
