r"""What each contact adds to a grasp's stiffness: about O, and along the least stable motion.

Two numbers per contact:

* its **rotational stiffness about O** [N mm/rad]: the :math:`\theta\theta` entry of
  :math:`\mathbf{T}_i^T\mathbf{K}_i\mathbf{T}_i` (Eqs. 5-7), split into the preload term
  :math:`F_{n0}(\rho_A + d)(\rho_B - d)/(\rho_A + \rho_B)` and the springs' term
  (:math:`k_n d_x^2` for a frictionless contact). This one is about O by definition.
* its **share of the least stable motion** [N/mm]: :math:`q^T \mathbf{T}_i^T \mathbf{K}_i
  \mathbf{T}_i q` for that motion q (1 mm RMS at the contacts). This is the second
  derivative of the contact's energy along the motion taken as a rigid motion of the
  object (a turn about a fixed point, or a translation), so it is the same in every
  frame: moving or turning the grasp, or writing it about another point, changes no
  share (a test checks it), and the shares sum to the margin. The coordinate Hessian of
  one contact's energy is not such a number: a contact on its own is not in balance,
  and a change of coordinates mixes its force into its Hessian (only the sum is free of
  that).
"""

from __future__ import annotations

import math

import numpy as np

from .grasp import Grasps, congruence


def contributions(array: Grasps, verdict) -> list[dict]:
    """Each contact's rotational stiffness about O and its share of the least stable motion.

    Parameters
    ----------
    array : GraspArray or SpatialGraspArray
        One grasp (a :class:`~graspnb.model.friction.StickingGraspArray` for
        sticking contacts), in equilibrium.
    verdict : Stability
        Its verdict (:func:`graspnb.assess_stability` or the sticking form).

    Returns
    -------
    list of dict, one per contact
        ``contact`` (from 1), ``rigid``, ``rotational_stiffness`` and its parts
        ``rotational_stiffness_preload`` and ``rotational_stiffness_spring``
        [N mm/rad] (``inf``: a rigid contact whose line misses O; None in space, where
        the rotational stiffness about O is a 3 x 3 block of K_tot, not one number),
        ``least_stable_motion_share`` [N/mm] (None when immobilised), in the plane and
        in space.
    """
    if not isinstance(array, Grasps) or len(array) != 1:
        raise ValueError("array must be a GraspArray or SpatialGraspArray of one grasp")
    T = array.transformations()[0]  # about O
    G, springs = array.contact_terms()
    G, k = G[0], springs[0]  # springs along each contact's local axes
    mode = verdict.modes[:, 0] if verdict.dof else None
    rows, shares = [], []
    size = float(np.max(np.abs(array.position[0]))) or 1.0
    for Ti, Gi, ki in zip(T, G, k, strict=True):
        row = {"rigid": bool(math.isinf(ki[array.normal_axis]))}
        if array.dimension == 2:
            row |= _rotational(Ti, Gi, ki, size, array.equilibrium_tolerance)
        else:
            row |= dict.fromkeys(("rotational_stiffness", "rotational_stiffness_preload",
                                  "rotational_stiffness_spring"))
        rows.append(row)
        if mode is not None:  # a rigid contact does not move along its normal in the mode
            spring = sum(0.0 if math.isinf(ka) or ka == 0 else float(ka * (Ti[a] @ mode) ** 2)
                         for a, ka in enumerate(ki))
            motion = (Ti @ mode)[:, None]  # the contact's motion in its frame
            shares.append((float(congruence(motion, Gi)[0, 0]), spring))
    full = None
    if mode is not None:
        # An unloaded contact adds its spring only where the motion presses it.
        pressed = getattr(verdict, "pressed", ())
        full = [g + (0.0 if i in verdict.unloaded and i not in pressed else s)
                for i, (g, s) in enumerate(shares)]
    for i, row in enumerate(rows):
        row["least_stable_motion_share"] = full[i] if full is not None else None
    return [{"contact": i + 1, **row} for i, row in enumerate(rows)]


def _rotational(Ti, Gi, ki, size, equilibrium_tolerance) -> dict:
    """A planar contact's rotational stiffness about O: its preload and spring terms."""
    preload_part = float(congruence(Ti, Gi)[2, 2])
    spring_part = 0.0
    for axis in range(3):  # displacement along each spring per unit rotation about O
        arm = float(Ti[axis, 2])
        if axis < 2 and abs(arm) <= max(1e-12, 10 * equilibrium_tolerance) * size:
            arm = 0.0  # the line passes through O to the data's precision (as the verdict)
        if arm != 0 and ki[axis] != 0:
            spring_part += math.inf if math.isinf(ki[axis]) else float(ki[axis] * arm**2)
    return {"rotational_stiffness": preload_part + spring_part,
            "rotational_stiffness_preload": preload_part,
            "rotational_stiffness_spring": spring_part}
