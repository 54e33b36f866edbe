r"""The flatter-tip theorem: at the same points, a flatter tip only adds stiffness.

In the plane (Eq. 5) the local stiffness depends on the finger's curvature
:math:`K_A` only through :math:`1/(K_A + K_B)`; the contact point, its frame and the
preload stay where they are. The difference between a flatter tip
(:math:`K_A' < K_A`) and a rounder one at the same contact is therefore

.. math:: \mathbf{K}_i(K_A') - \mathbf{K}_i(K_A) = c\,\mathbf{w}\mathbf{w}^T

with :math:`\mathbf{w} = (K_B, 0, -1)^T` and

.. math:: c = \frac{F_{n0}\,(K_A - K_A')}{(K_A + K_B)(K_A' + K_B)} \ge 0,

symmetric, of rank one, positive semi-definite for any signed :math:`K_B` inside the
model (:func:`planar_difference_symbolic`). A contact that sticks (the finger's
tangential and rotational springs, :mod:`graspnb.model.friction`) differs the same way,
along :math:`\mathbf{w} = (0, 0, 1)` (:func:`sticking_difference_symbolic`). Eq. 6 and
the rigid contacts' reduction are congruences, so :math:`\mathbf{K}_{tot}` and
:math:`\mathbf{N}^T\mathbf{K}\mathbf{N}` grow by a positive semi-definite matrix, and a
grasp stable with the rounder tips is stable with the flatter ones.

In space (:mod:`graspnb.model.spatial`) the same algebra gives
:math:`\Delta\mathbf{K}_i = F_{n0}\,\mathbf{W}^T\,(\mathbf{C}'^{-1} -
\mathbf{C}^{-1})\,\mathbf{W}` with :math:`\mathbf{C} = \mathbf{C}_A + \mathbf{C}_B`
and :math:`\mathbf{W} = [\mathbf{C}_B \;\; \mathbf{0} \;\; -\mathbf{J} \;\;
\mathbf{0}]` (:func:`spatial_difference_symbolic`). :math:`\mathbf{W}` has rank 2, so
the difference is positive semi-definite exactly when :math:`\mathbf{C}_A -
\mathbf{C}_A'` is: the tips must be ordered as matrices. A tip larger in both principal
radii but turned need not be (:func:`turned_tips`, :func:`turned_pair`).

Units: mm, N, rad.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from .. import _validate


@dataclass(frozen=True)
class PlanarDifference:
    """The planar difference of :func:`planar_difference_symbolic` (sympy objects).

    Attributes
    ----------
    difference : sympy.Matrix, shape (3, 3)
        :math:`\\mathbf{K}_i(K_A') - \\mathbf{K}_i(K_A)`, as derived.
    coefficient : sympy expression  [N mm]
        c, with ``difference == c * w * w.T``.
    vector : sympy.Matrix, shape (3, 1)
        w  [1/mm, -, -].
    rounder, flatter : sympy.Symbol
        :math:`K_A` and :math:`K_A'`  [1/mm].
    """

    difference: object
    coefficient: object
    vector: object
    rounder: object
    flatter: object


@cache
def planar_difference_symbolic() -> PlanarDifference:
    r"""Eq. 5 of a flatter tip minus that of a rounder one, at the same contact.

    Derived from :func:`graspnb.model.contact.local_stiffness_symbolic` with the
    finger curvature :math:`K_A` and then :math:`K_A'`; the rank-one form is checked
    (``ArithmeticError`` otherwise).

    Returns
    -------
    PlanarDifference
    """
    import sympy as sp

    from ..model.contact import K_B, F_n0, local_stiffness_symbolic

    rounder, flatter = sp.symbols("K_A K_A'", real=True)
    difference = (local_stiffness_symbolic(flatter, K_B)
                  - local_stiffness_symbolic(rounder, K_B)).applyfunc(sp.factor)
    coefficient = sp.factor(F_n0 * (rounder - flatter) / ((rounder + K_B) * (flatter + K_B)))
    vector = sp.Matrix([K_B, 0, -1])
    if (difference - coefficient * vector * vector.T).applyfunc(sp.simplify) != sp.zeros(3, 3):
        raise ArithmeticError("the difference is not c w w^T")  # pragma: no cover
    return PlanarDifference(difference, coefficient, vector, rounder, flatter)


@cache
def sticking_difference_symbolic() -> PlanarDifference:
    r"""As :func:`planar_difference_symbolic`, for a contact that sticks and rolls.

    From :func:`graspnb.model.friction.sticking_stiffness_symbolic` (tangential spring
    :math:`k_t`, rotational :math:`k_r`): only the rolling entry depends on the tip,

    .. math:: c = \frac{F_{n0}\,k_r^2\,(K_A - K_A')}{D\,D'}

    with :math:`D = F_{n0} + (K_A + K_B)k_r`, :math:`D' = F_{n0} + (K_A' + K_B)k_r` and
    :math:`\mathbf{w} = (0, 0, 1)^T`.

    Returns
    -------
    PlanarDifference
    """
    import sympy as sp

    from ..model.contact import K_B, F_n0
    from ..model.friction import k_r, sticking_stiffness_symbolic

    rounder, flatter = sp.symbols("K_A K_A'", real=True)
    difference = (sticking_stiffness_symbolic(flatter, K_B)
                  - sticking_stiffness_symbolic(rounder, K_B)).applyfunc(sp.factor)
    coefficient = sp.factor(F_n0 * k_r**2 * (rounder - flatter)
                            / ((F_n0 + (rounder + K_B) * k_r) * (F_n0 + (flatter + K_B) * k_r)))
    vector = sp.Matrix([0, 0, 1])
    if (difference - coefficient * vector * vector.T).applyfunc(sp.simplify) != sp.zeros(3, 3):
        raise ArithmeticError("the sticking difference is not c w w^T")  # pragma: no cover
    return PlanarDifference(difference, coefficient, vector, rounder, flatter)


@dataclass(frozen=True)
class SpatialDifference:
    """The spatial difference of :func:`spatial_difference_symbolic` (sympy objects).

    Attributes
    ----------
    rounder, flatter : sympy.Matrix, shape (2, 2)
        The tips' curvature tensors :math:`\\mathbf{C}_A, \\mathbf{C}_A'`  [1/mm].
    W : sympy.Matrix, shape (2, 6)
        :math:`[\\mathbf{C}_B \\; \\mathbf{0} \\; -\\mathbf{J} \\; \\mathbf{0}]`.
    middle : sympy.Matrix, shape (2, 2)
        :math:`F_{n0}(\\mathbf{C}'^{-1} - \\mathbf{C}^{-1})`  [N mm], with
        ``difference == W.T * middle * W``.
    """

    rounder: object
    flatter: object
    W: object
    middle: object


@cache
def spatial_difference_symbolic() -> SpatialDifference:
    r"""Spatial contact stiffness of a tip C_A' minus that of a tip C_A, on one object surface.

    Derived from :func:`graspnb.model.spatial.local_stiffness_symbolic` for two general
    symmetric tips on one object surface :math:`\mathbf{C}_B`; the form
    :math:`\mathbf{W}^T F_{n0}(\mathbf{C}'^{-1} - \mathbf{C}^{-1})\mathbf{W}` is checked
    entry by entry (``ArithmeticError`` otherwise).

    Returns
    -------
    SpatialDifference
    """
    import sympy as sp

    from ..model.spatial import local_stiffness_symbolic, symbols

    S = symbols()
    C_A, C_B, F = S["C_A"], S["C_B"], S["F_n0"]
    p11, p12, p22 = sp.symbols("a'_11 a'_12 a'_22", real=True)
    C_A2 = sp.Matrix([[p11, p12], [p12, p22]])
    generic = local_stiffness_symbolic()
    flatter = generic.subs({C_A[0, 0]: p11, C_A[0, 1]: p12, C_A[1, 1]: p22}, simultaneous=True)
    difference = flatter - generic
    J = sp.Matrix([[0, -1], [1, 0]])
    W = sp.zeros(2, 6)
    W[:, 0:2], W[:, 3:5] = C_B, -J
    middle = F * ((C_A2 + C_B).inv() - (C_A + C_B).inv())
    residual = (difference - W.T * middle * W).applyfunc(lambda e: sp.cancel(sp.together(e)))
    if residual != sp.zeros(6, 6):
        raise ArithmeticError("the spatial difference is not W^T M W")  # pragma: no cover
    return SpatialDifference(C_A, C_A2, W, middle)


def _tensor(radii, angle):
    """Curvature tensors [1/mm] of principal radii (..., 2) with the first axis at ``angle``."""
    c, s = np.cos(angle), np.sin(angle)
    e1 = np.stack([c, s], -1)
    e2 = np.stack([-s, c], -1)
    k = 1.0 / np.asarray(radii, dtype=float)
    return (k[..., 0, None, None] * e1[..., :, None] * e1[..., None, :]
            + k[..., 1, None, None] * e2[..., :, None] * e2[..., None, :])


@dataclass(frozen=True)
class TurnedTips:
    """Pairs of tips, the second larger in both principal radii and turned (:func:`turned_tips`).

    Attributes
    ----------
    rounder_radii, flatter_radii : numpy.ndarray, shape (m, 2)  [mm]
        Principal radii; ``flatter_radii >= rounder_radii`` entry by entry.
    rounder_angle, flatter_angle : numpy.ndarray, shape (m,)  [rad]
        Direction of each tip's first principal axis in the tangent plane.
    object_radii : numpy.ndarray, shape (m, 2)  [mm]
    object_angle : numpy.ndarray, shape (m,)  [rad]
    ordered : numpy.ndarray of bool, shape (m,)
        :math:`\\mathbf{C}_A - \\mathbf{C}_A'` is positive semi-definite.
    least_eigenvalue : numpy.ndarray, shape (m,)  [N mm]
        Of the spatial :math:`\\Delta\\mathbf{K}_i` (flatter minus rounder, preload 3 N,
        :math:`k_n` 30 N/mm), over its largest entry's magnitude: dimensionless.
    """

    rounder_radii: np.ndarray
    flatter_radii: np.ndarray
    rounder_angle: np.ndarray
    flatter_angle: np.ndarray
    object_radii: np.ndarray
    object_angle: np.ndarray
    ordered: np.ndarray
    least_eigenvalue: np.ndarray

    @property
    def difference_psd(self) -> np.ndarray:
        """:math:`\\Delta\\mathbf{K}_i` positive semi-definite, to rounding (1e-12)."""
        return self.least_eigenvalue > -1e-12


def turned_tips(samples: int, seed: int = 0) -> TurnedTips:
    r"""Random tips, each beside one larger in both principal radii whose axes are turned.

    The rounder tip's radii are uniform on [1, 30] mm, the larger one's each that radius
    times a factor uniform on [1, 3]; both axes, and the convex object surface's (radii
    uniform on [5, 60] mm), at uniform angles. Every contact is inside the model.

    Parameters
    ----------
    samples : int
    seed : int

    Returns
    -------
    TurnedTips
    """
    from ..model.spatial import local_stiffness_array

    m = _validate.count(samples, "samples", minimum=1)
    rng = np.random.default_rng(seed)
    rounder = rng.uniform(1.0, 30.0, (m, 2))
    flatter = rounder * rng.uniform(1.0, 3.0, (m, 2))
    angle_a, angle_f, angle_b = rng.uniform(0.0, np.pi, (3, m))
    object_radii = rng.uniform(5.0, 60.0, (m, 2))
    gap = _tensor(rounder, angle_a) - _tensor(flatter, angle_f)
    ordered = np.linalg.eigvalsh(gap)[:, 0] >= -1e-12 * np.abs(gap).max(axis=(1, 2))

    def axis(angle):
        return np.stack([np.cos(angle), np.sin(angle)], -1)

    D = (local_stiffness_array(flatter, axis(angle_f), object_radii, axis(angle_b), 30.0, 3.0)
         - local_stiffness_array(rounder, axis(angle_a), object_radii, axis(angle_b), 30.0, 3.0))
    D = 0.5 * (D + np.swapaxes(D, -1, -2))  # symmetric to rounding; the checks compare both
    least = np.linalg.eigvalsh(D)[:, 0] / np.abs(D).max(axis=(1, 2))
    return TurnedTips(rounder, flatter, angle_a, angle_f, object_radii, angle_b, ordered, least)


@dataclass(frozen=True)
class TurnedPair:
    """One grasp stable with rounder tips and unstable with larger, turned ones.

    Attributes
    ----------
    rounder, flatter : SpatialGraspArray
        The same geometry, springs and preloads (one grasp each); every finger of
        ``flatter`` is larger in both radii than the same finger of ``rounder``.
    rounder_verdict, flatter_verdict : StabilityArray
    index : int
        The geometry's index in the survey it was drawn from.
    tried : int
        Geometries tried until this one.
    """

    rounder: object
    flatter: object
    rounder_verdict: object
    flatter_verdict: object
    index: int
    tried: int


def turned_pair(samples: int = 2000, seed: int = 2026, rounder_radii=(5.0, 20.0),
                flatter_radii=(6.0, 60.0)) -> TurnedPair | None:
    """Search a spatial paired survey for a grasp that a larger, turned tip makes unstable.

    The geometries of :func:`graspnb.studies.spatial_survey.sample_geometry` (six fingers
    on an ellipsoid); every finger gets the rounder tip (``rounder_radii``, first axis
    along the local :math:`x_i`) and then the flatter one (``flatter_radii``, larger in
    each radius, first axis along :math:`y_i`: turned by 90 degrees).

    Parameters
    ----------
    samples : int
        Geometries drawn.
    seed : int
    rounder_radii, flatter_radii : 2 floats  [mm]
        ``flatter_radii[j] >= rounder_radii[j]``.

    Returns
    -------
    TurnedPair, or None if no drawn geometry is stable with the rounder tips and unstable
    with the flatter ones.
    """
    from ..model.spatial import tangent_frame
    from ..model.stability import assess_many
    from ..model.unloaded import take
    from .spatial_survey import sample_geometry

    m = _validate.count(samples, "samples", minimum=1)
    small = np.asarray(rounder_radii, dtype=float)
    large = np.asarray(flatter_radii, dtype=float)
    if small.shape != (2,) or large.shape != (2,) or np.any(~(large >= small)) \
            or np.any(small <= 0):
        raise ValueError("rounder_radii and flatter_radii must be 2 radii > 0 [mm] each, the "
                         f"flatter ones no smaller, got {rounder_radii!r} and {flatter_radii!r}")
    geometry = sample_geometry(np.random.default_rng(seed), m)
    base = geometry.grasps(1.0)
    frame = tangent_frame(base.direction)
    grasps = {}
    for name, radii, column in (("rounder", small, 0), ("flatter", large, 1)):
        grasps[name] = base.replace(finger_radii=np.broadcast_to(radii, base.finger_radii.shape),
                                    finger_axis=frame[..., :, column])
    verdicts = {name: assess_many(g, spectrum=False) for name, g in grasps.items()}
    hits = np.flatnonzero(verdicts["rounder"].stable & ~verdicts["flatter"].stable)
    if hits.size == 0:
        return None
    i = int(hits[0])
    pair = {name: take(g, [i]) for name, g in grasps.items()}
    return TurnedPair(pair["rounder"], pair["flatter"], assess_many(pair["rounder"]),
                      assess_many(pair["flatter"]), i, m)
