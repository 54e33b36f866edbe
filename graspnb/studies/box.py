r"""Two round finger tips squeezing a box (Kao and Cutkosky 1989), and preload scales.

The anchor of chapter 8 (contacts that stick): with tips that stick (the contact of
:mod:`graspnb.model.friction`) the box grasp is restoring for tip radii
:math:`\rho_A > \rho_A^* = a - k_t a^2 / F_{n0}`, of which Kao and Cutkosky's frictionless
:math:`\rho_A > a` is the case :math:`k_t = 0`. And, for any sticking grasp, the factor on
all preloads at which it changes stability (:func:`critical_preload_scale`): with the
springs fixed, the preloads' part of :math:`\mathbf{K}_{tot}` grows with them.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from .. import _validate
from ..model.contact import F_n0, k_n, local_stiffness_symbolic
from ..model.friction import FRICTIONS, StickingGraspArray, k_t, sticking_stiffness_symbolic
from ..model.grasp import Contact, Grasp, grasp_stiffness_symbolic, transformation_symbolic
from ..model.search import Evaluation, search
from ..model.stability import assess_many

#: Symbols of the box: the tips' radius rho_A and the box's half-width a [mm] (the book's
#: notation; Kao and Cutkosky write R and w).
R_tip, w_box = sp.symbols("rho_A a", positive=True)


def box_grasp(tip_radius: float, half_width: float = 20.0, normal: float = 30.0,
              preload: float = 3.0):
    """Two round finger tips of radius rho_A squeezing a box of half-width a on its flat faces.

    The tips touch the faces at ``(-a, 0)`` and ``(a, 0)`` and push along ``+x`` and
    ``-x`` (the box's centre is O). ``tip_radius = 0`` is a pointed tip.

    Parameters
    ----------
    tip_radius : float  [mm]
        rho_A >= 0.
    half_width : float  [mm]
        a > 0.
    normal : float  [N/mm]
        :math:`k_n > 0`, or ``inf``.
    preload : float  [N]
        :math:`F_{n0} > 0`.

    Returns
    -------
    graspnb.Grasp
    """
    R = _validate.real(tip_radius, "tip_radius", minimum=0.0)
    w = _validate.real(half_width, "half_width", minimum=0.0, strict=True)
    k = _validate.real(normal, "normal", allow_inf=True, minimum=0.0, strict=True)
    f = _validate.real(preload, "preload", minimum=0.0, strict=True)
    curvature = np.inf if R == 0 else 1.0 / R
    return Grasp([Contact((-w, 0.0), (1.0, 0.0), curvature, 0.0, k, f),
                  Contact((w, 0.0), (-1.0, 0.0), curvature, 0.0, k, f)])


def box_stiffness_symbolic(friction: str = "stick", rotational=sp.oo):
    r""":math:`\mathbf{K}_{tot}` (Eq. 6) of :func:`box_grasp` with round tips, radius ``rho_A``.

    The two frames are :math:`(\Phi, d_x, d_y) = (\pm\pi/2, 0, a)`; ``friction`` is
    ``'stick'`` (this module's contact, :math:`k_t` and ``rotational``) or ``'none'``
    (Eq. 5).
    """
    if friction not in FRICTIONS:
        raise ValueError(f"friction must be 'none' or 'stick', got {friction!r}")
    T = [transformation_symbolic(a, 0, w_box) for a in (sp.pi / 2, -sp.pi / 2)]
    if friction == "stick":
        K_i = sticking_stiffness_symbolic(1 / R_tip, 0, k_n, k_t, rotational, F_n0)
    else:
        K_i = local_stiffness_symbolic(1 / R_tip, 0, k_n, F_n0)
    return grasp_stiffness_symbolic(T, [K_i, K_i])


def box_threshold_symbolic(rotational=sp.oo):
    r"""Tip radius above which the sticking box grasp is restoring: :math:`\rho_A > \rho_A^*`.

    :math:`\mathbf{K}_{tot}` of :func:`box_stiffness_symbolic` decouples into the
    squeeze (x) and the sideways motion and rotation (y, theta); the latter block's
    determinant is linear in the rotational entry, which grows with rho_A. Solved for rho_A.

    Returns
    -------
    sympy expression  [mm]
        :math:`\rho_A^*` in :math:`a, k_t, F_{n0}` (and :math:`k_r` if finite).
    """
    K = box_stiffness_symbolic("stick", rotational)
    if K[0, 1] != 0 or K[0, 2] != 0:  # pragma: no cover - a derivation bug
        raise RuntimeError("the squeeze should decouple")
    block = K[1:, 1:]
    solutions = sp.solve(sp.Eq(sp.simplify(block.det()), 0), R_tip)
    if len(solutions) != 1:  # pragma: no cover
        raise RuntimeError(f"expected one threshold, got {solutions}")
    return sp.simplify(solutions[0])


def scaled_preloads(grasp, scale: float):
    """The same grasp with every preload multiplied by ``scale`` (> 0): still in equilibrium."""
    s = _validate.real(scale, "scale", minimum=0.0, strict=True)
    return Grasp([Contact(c.position, c.direction, c.finger_curvature, c.object_curvature,
                          c.stiffness, s * c.preload) for c in grasp.contacts],
                 grasp.equilibrium_tolerance)


def critical_preload_scale(grasp, tangential, rotational=np.inf, bracket=(0.01, 100.0)):
    r"""Factor on all preloads at which a sticking grasp changes stability.

    With the springs fixed, :math:`\mathbf{K}_{tot}` is the springs' part plus the
    preloads' part, which grows with the preloads; the one verdict search
    (:func:`graspnb.model.search.search`) finds the factor where the verdict of the
    sticking grasp changes, every scaled grasp of a round in one batch.

    Parameters
    ----------
    grasp : graspnb.Grasp
        In equilibrium.
    tangential, rotational : float or sequence of float, one per contact
        :math:`k_t` [N/mm] and :math:`k_r` [N mm/rad] of the sticking contacts.
    bracket : (float, float)
        Range of the factor, ``0 < low < high``.

    Returns
    -------
    graspnb.Threshold
        Stable for ``scale <relation> r_star``.
    """
    if not isinstance(grasp, Grasp):
        raise ValueError(f"grasp must be a graspnb.Grasp, got {type(grasp).__name__}")
    lo = _validate.real(bracket[0], "bracket[0]", minimum=0.0, strict=True)
    hi = _validate.real(bracket[1], "bracket[1]", minimum=0.0, strict=True)
    base = StickingGraspArray.from_grasps(grasp.as_array(), tangential, rotational)

    def evaluate(_rows, x):
        scale = np.ravel(x)
        batch = StickingGraspArray(
            *(np.repeat(getattr(base, name), scale.size, axis=0) for name in (
                "position", "direction", "finger_curvature", "object_curvature",
                "stiffness")), scale[:, None] * base.preload, base.equilibrium_tolerance,
            np.repeat(base.tangential_stiffness, scale.size, axis=0),
            np.repeat(base.rotational_stiffness, scale.size, axis=0))
        return Evaluation.from_verdicts(assess_many(batch, higher_order=False),
                                        shape=np.shape(x))

    return search(evaluate, (lo, hi), scale=1.0).single("the preload scale")
