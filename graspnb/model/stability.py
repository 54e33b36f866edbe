r"""Stability of a grasp: positive definiteness of the tangent stiffness.

A grasp is stable when :math:`\mathbf{K}_{tot}` (paper Eq. 6) is positive
definite. Rigid contacts are constraints: the object can only move in the
null space of their constraint rows, and the stiffness that matters is the
reduced :math:`\mathbf{N}^T \mathbf{K} \mathbf{N}` on that space, with
:math:`\mathbf{K}` the sum of Eq. 6 without the rigid contacts' normal
stiffness (their preload terms stay).

This module holds the verdicts (one grasp, many, and versions of the same grasps) and
their symbolic counterparts; the numerical test itself, step by step, is
:mod:`graspnb.model.definiteness`, and the grasps along one parameter (margin curves,
the critical distance) are :mod:`graspnb.model.families`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .definiteness import definiteness
from .grasp import Grasp, GraspArray, Grasps

#: Status of a verdict; ``stable`` is True for :data:`STABLE_STATUSES`. The last two come
#: from the step beyond second order (:mod:`graspnb.model.higher_order`).
STATUSES = ("stable", "immobilised", "unstable", "marginal", "undetermined",
            "stable at fourth order", "neutral (symmetry)")
#: The statuses of a stable grasp. (A neutral one is not: nothing brings it back.)
STABLE_STATUSES = ("stable", "immobilised", "stable at fourth order")


@dataclass(frozen=True)
class ReducedStiffness:
    r"""Stiffness on the motions that the rigid contacts allow, about the contacts' centroid.

    Attributes
    ----------
    matrix : numpy.ndarray, shape (n, n)  [N/mm]
        :math:`\mathbf{N}^T \mathbf{K} \mathbf{N}` per mm of RMS displacement of
        the contact points (see :func:`assess_many`), in the basis below, which
        is its eigenvectors: a diagonal matrix.
    basis : numpy.ndarray, shape (3, n)
        The allowed motions as columns ``(dx [mm], dy [mm], dtheta [rad])`` about
        O, each with an RMS contact displacement of 1 mm.
    full : numpy.ndarray, shape (3, 3)  [N/mm, N, N mm]
        :math:`\mathbf{K}` about O before the reduction (rigid contacts' normal
        stiffness left out).
    """

    matrix: np.ndarray
    basis: np.ndarray
    full: np.ndarray

    @property
    def dof(self) -> int:
        """Number of first-order degrees of freedom left by the rigid contacts."""
        return self.basis.shape[1]


@dataclass(frozen=True, eq=False)
class StabilityArray:
    """Verdicts on many grasps (see :func:`assess_many`); every field is indexed by grasp.

    Attributes
    ----------
    status : numpy.ndarray of str, shape (m,)
        One of :data:`STATUSES`.
    stable : numpy.ndarray of bool, shape (m,)
        ``status`` is ``'stable'`` or ``'immobilised'``.
    dof : numpy.ndarray of int, shape (m,)
        First-order degrees of freedom left by the rigid contacts.
    margin : numpy.ndarray, shape (m,)  [N/mm]
        Smallest eigenvalue of the stiffness per mm of RMS contact displacement
        (``inf`` when immobilised).
    relative_margin : numpy.ndarray, shape (m,)
        Smallest eigenvalue of the equilibrated, dimensionless stiffness that
        decides the verdict (``inf`` when immobilised). Its sign is the same in
        every frame, its size is not (the equilibration depends on the frame: a
        turn of the grasp changes it by a few per cent), so it is not a property
        of the grasp; ``margin`` is.
    tolerance : numpy.ndarray, shape (m,)
        Rounding bound on ``relative_margin``: within it the verdict is ``marginal``.
    eigenvalues : numpy.ndarray, shape (m, d)  [N/mm]
        Ascending, ``nan`` past ``dof``; d = 3 for planar grasps, 6 for spatial ones
        (:class:`graspnb.model.spatial.SpatialGraspArray`).
    modes : numpy.ndarray, shape (m, d, d)
        Matching motions about O as columns, each of 1 mm RMS contact displacement,
        ``nan`` past ``dof``: ``(dx [mm], dy [mm], dtheta [rad])`` in the plane,
        ``(dx, dy, dz [mm], phi_x, phi_y, phi_z [rad])`` in space.
    unloaded : numpy.ndarray of bool, shape (m, n)
        Contacts with zero preload (free to separate).
    higher_order : numpy.ndarray of object, shape (m,), or None
        Where the linear verdict was marginal, what the step beyond second order found
        (:class:`graspnb.model.higher_order.HigherOrder`), else None.
    """

    status: np.ndarray
    stable: np.ndarray
    dof: np.ndarray
    margin: np.ndarray
    relative_margin: np.ndarray
    tolerance: np.ndarray
    eigenvalues: np.ndarray
    modes: np.ndarray
    unloaded: np.ndarray
    higher_order: np.ndarray | None = None

    def __len__(self):
        return self.status.shape[0]


def assess_many(grasps: Grasps, spectrum: bool = True, higher_order: bool = True,
                outline=None) -> StabilityArray:
    r"""Verdicts on many grasps at once, planar or spatial: positive definiteness of K_tot.

    The grasp is stable when the tangent stiffness is positive definite on the
    motions its rigid contacts allow. The test is the same in every frame and
    unit of length or force:

    1. K is assembled about the centroid c of the contact points, with a
       rotation measured as its arc length :math:`L\,\Delta\theta` at the RMS
       distance L of the contacts from c. Then every entry is in N/mm, and the
       Euclidean norm of a motion is the RMS displacement of the contact
       points; a rigid motion of the grasp turns K by an orthogonal
       congruence and a change of unit scales it.
    2. Rigid contacts are first-order constraints :math:`\Delta y_i = 0`; their
       null space (rank decided relative to the equilibrium tolerance) holds
       the free motions, ``dof`` of them. None left is first-order form
       closure: the grasp is *immobilised*, stable for any large stiffness.
    3. The sign is decided on :math:`\hat{K} = D K D`, with D from a bound A on
       the magnitudes of the terms that Eq. 6 sums (so a stiff translation
       and a soft rotation are resolved alike), restricted to the free motions.
       Its smallest eigenvalue is ``relative_margin``; within ``tolerance`` of
       zero the verdict is *marginal*. The tolerance is the standard rounding
       bound :math:`\gamma\,\|D A D\|_F` of such a sum, grown by the
       conditioning of the data, plus any asymmetry left by preloads that
       balance only to the equilibrium tolerance.
    4. A contact with zero preload can separate, so it is not the two-sided
       spring of the linear model. Leaving such contacts out gives a stiffness
       that the real grasp exceeds in every direction: if that is positive
       definite the grasp is stable. If K with them is not, it is not stable.
       With one such contact the even quadratic form makes the first test
       exact; with two or more, a grasp between the two is *undetermined* by
       the linear model.

    In space (:class:`graspnb.model.spatial.SpatialGraspArray`) the steps are the same in
    six coordinates: translations and :math:`\mathbf{J}^{1/2}` times rotations about the
    centroid, J the contacts' second moment (:func:`graspnb.model.spatial.turn_scale`),
    so that a motion's norm is again the RMS displacement of the contacts; each contact
    is a spring :math:`k_n` along its normal plus its preload-driven part. One code path
    serves one grasp (an array of one) and many.

    Parameters
    ----------
    grasps : GraspArray or SpatialGraspArray (any :class:`graspnb.model.grasp.Grasps`)
        All in equilibrium, force and moment (``ValueError`` otherwise: only then is
        K_tot symmetric, the Hessian of a potential).
    spectrum : bool
        Compute the eigenvalues, ``margin`` and modes (False: the verdict alone, faster;
        those fields are ``nan``).
    higher_order : bool
        Step 5 (False: marginal verdicts stay marginal, as a search of the threshold wants).
    outline : graspnb.model.outlines.Outline, optional
        The object's exact shape, for step 5 (every grasp's object); without it the
        surfaces that the radii describe are taken as exact.

    Returns
    -------
    StabilityArray
        In space ``eigenvalues`` (m, 6) [N/mm] and ``modes`` (m, 6, 6), columns
        ``(dx, dy, dz [mm], phi_x, phi_y, phi_z [rad])`` about O.
    """
    if not isinstance(grasps, Grasps):
        raise ValueError("grasps must be a graspnb.GraspArray or a "
                         f"graspnb.model.spatial.SpatialGraspArray, got {type(grasps).__name__}")
    verdicts = _assess(grasps, spectrum, None)
    return _beyond_second_order(grasps, verdicts, outline) if higher_order else verdicts


def _beyond_second_order(grasps: Grasps, verdicts: StabilityArray, outline) -> StabilityArray:
    """Step 5 of :func:`assess_many`: the marginal verdicts decided at higher order.

    Only ``'marginal'`` changes (to a status of :data:`STATUSES` with its reason in
    ``higher_order``); grasps with contacts that stick are left as they are.
    """
    marginal = np.flatnonzero(verdicts.status == "marginal")
    from .spatial import SpatialGraspArray

    if marginal.size == 0 or type(grasps) not in (GraspArray, SpatialGraspArray):
        return verdicts
    from .higher_order import decide

    found = decide(grasps, verdicts, marginal, outline)
    status = verdicts.status.astype(object)
    higher = np.full(len(verdicts), None, dtype=object)
    for i, result in zip(marginal, found, strict=True):
        status[i], higher[i] = result.status, result
    status = status.astype(str)
    return dataclasses.replace(verdicts, status=status,
                               stable=np.isin(status, STABLE_STATUSES), higher_order=higher)


def assess_variants(variants, spectrum: bool = True) -> list:
    """:func:`assess_many` on versions of the same grasps that differ only in curvatures.

    The tip shapes of a paired survey, say: the same points, directions, springs and
    preloads, other finger (or object) curvatures. The work that depends only on the
    points and the springs (the contacts' transformations, the basis adapted to the
    springs) is done once; every verdict is the one :func:`assess_many` gives.

    Parameters
    ----------
    variants : sequence of GraspArray
        Of one class and shape, with equal ``position``, ``direction``, ``stiffness``
        and ``preload`` (and springs, for sticking contacts).
    spectrum : bool
        Compute the eigenvalues, ``margin`` and modes (False: the verdict alone, faster;
        those fields are ``nan``).

    Returns
    -------
    list of StabilityArray
    """
    variants = list(variants)
    if not variants or not all(isinstance(v, Grasps) for v in variants):
        raise ValueError("variants must be a non-empty sequence of graspnb.GraspArray or "
                         "SpatialGraspArray")
    first = variants[0]
    for v in variants[1:]:
        if type(v) is not type(first) or not all(
                np.array_equal(getattr(v, name), getattr(first, name)) for name in (
                    "position", "direction", "stiffness", "preload")) or (
                isinstance(v, GraspArray) and not np.array_equal(
                    v.contact_terms()[1], first.contact_terms()[1])):
            raise ValueError("variants must share their points, directions, springs and "
                             "preloads, and differ only in curvatures")
    shared = {}
    return [_assess(v, spectrum, shared) for v in variants]


def _assess(grasps: Grasps, spectrum: bool, shared) -> StabilityArray:
    grasps.check_equilibrium()
    return combine_unloaded(lambda active, first: definiteness(
        grasps, active, spectrum, shared if first else None), grasps.preload)


def combine_unloaded(run, preload) -> StabilityArray:
    """The verdicts with every contact, and without the unloaded ones where that decides.

    Step 4 of :func:`assess_many`, for planar and spatial grasps alike. ``run(active,
    first)`` returns :class:`graspnb.model.definiteness.Verdicts` with the contacts where
    ``active`` (m, n); ``first`` is True for the call with every contact.
    """
    v = run(np.ones(preload.shape, dtype=bool), True)
    status, dof, margin, low, tol = v.status, v.dof, v.margin, v.relative_margin, v.tolerance
    values, modes = v.eigenvalues, v.modes
    unloaded = preload == 0
    some = unloaded.any(axis=1)
    if some.any():
        without = run(~unloaded, False)
        holds = np.isin(without.status, ("stable", "immobilised"))
        single = unloaded.sum(axis=1) == 1
        fails = status == "unstable"
        # Leaving them out is exact with one unloaded contact (see assess_many).
        use = some & (holds | (single & ~fails))
        status = np.where(use, without.status, status)
        status = np.where(some & ~use & ~fails, "undetermined", status)
        dof, margin, low, tol = (np.where(use, w, v) for w, v in zip(
            (without.dof, without.margin, without.relative_margin, without.tolerance),
            (dof, margin, low, tol), strict=True))
        values = np.where(use[:, None], without.eigenvalues, values)
        modes = np.where(use[:, None, None], without.modes, modes)
    stable = np.isin(status, ("stable", "immobilised"))
    return StabilityArray(status, stable, dof, margin, low, tol, values, modes, unloaded)


def reduced_stiffness(grasp: Grasp) -> ReducedStiffness:
    """Reduced stiffness of a grasp in equilibrium (rigid contacts as constraints).

    The same reduction as :func:`assess_stability`, in its frame-free coordinates.
    """
    if not isinstance(grasp, Grasp):
        raise ValueError(f"grasp must be a graspnb.Grasp, got {type(grasp).__name__}")
    full = grasp.stiffness_matrix(rigid_as_zero=True)
    verdict = assess_many(grasp.as_array())
    dof = int(verdict.dof[0])
    basis = verdict.modes[0][:, :dof]
    return ReducedStiffness(np.diag(verdict.eigenvalues[0][:dof]), basis, full)


@dataclass(frozen=True)
class Stability:
    """Verdict on one grasp.

    Attributes
    ----------
    stable : bool
        True when ``status`` is one of :data:`STABLE_STATUSES`.
    status : str
        One of :data:`STATUSES`: ``'immobilised'`` is first-order form closure
        (the rigid contacts leave no motion); ``'marginal'`` is singular to
        rounding and undecided beyond; ``'stable at fourth order'`` is singular,
        with an energy that grows as the fourth power along the zero directions;
        ``'neutral (symmetry)'`` is free along an exact symmetry of the surfaces
        (not stable: nothing brings it back); ``'undetermined'`` needs more than the
        linear model (two or more contacts with zero preload, which can separate).
    reason : str
        Why, in words.
    eigenvalues : numpy.ndarray, shape (dof,)  [N/mm]
        Of the stiffness on the free motions, per mm of RMS displacement of the
        contact points; ascending. The same in every frame (and scaled by a
        change of unit as a stiffness is).
    modes : numpy.ndarray, shape (d, dof)
        The matching motions ``(dx [mm], dy [mm], dtheta [rad])`` about O as
        columns, each moving the contact points by 1 mm RMS.
    dof : int
        First-order degrees of freedom left by the rigid contacts.
    relative_margin : float
        Dimensionless smallest eigenvalue that decides the verdict (see
        :func:`assess_many`); ``tolerance`` is its rounding bound. Only its sign,
        against the bound, means something for the grasp: its size depends on the
        frame (``margin`` does not).
    tolerance : float
    unloaded : tuple of int
        Indices (from 0) of the contacts with zero preload; ``reason`` counts them from 1.
    higher_order : graspnb.model.higher_order.HigherOrder or None
        What the step beyond second order found, where the linear verdict was marginal.
    """

    stable: bool
    status: str
    reason: str
    eigenvalues: np.ndarray
    modes: np.ndarray
    dof: int
    relative_margin: float
    tolerance: float
    unloaded: tuple = ()
    higher_order: object = None

    @property
    def margin(self) -> float:
        """Smallest eigenvalue [N/mm] per mm of RMS contact displacement (inf when immobilised)."""
        return float(self.eigenvalues[0]) if self.eigenvalues.size else math.inf

    @classmethod
    def from_verdicts(cls, verdicts: StabilityArray, index: int, rigid: int,
                      motion: str = GraspArray.motion_text) -> Stability:
        """Grasp ``index`` of a batch of verdicts, with its reason in words.

        ``rigid`` is the number of its constraints (rigid contacts), named in the reason;
        ``motion`` how a motion is printed (the grasps' ``motion_text``).
        """
        v, i = verdicts, int(index)
        dof, status = int(v.dof[i]), str(v.status[i])
        unloaded = tuple(int(j) for j in np.flatnonzero(v.unloaded[i]))
        modes, eigenvalues = v.modes[i][:, :dof], v.eigenvalues[i][:dof]
        higher = v.higher_order[i] if v.higher_order is not None else None
        reason = reason_text("marginal" if higher is not None else status, dof,
                             float(v.margin[i]), modes[:, 0] if dof else None, unloaded, rigid,
                             motion)
        if higher is not None:  # the linear reason, then what lies beyond it
            reason = (higher.reason if higher.status != "marginal" else
                      f"{reason}; {higher.reason}")
        return cls(bool(v.stable[i]), status, reason, eigenvalues, modes, dof,
                   float(v.relative_margin[i]), float(v.tolerance[i]), unloaded, higher)


def reason_text(status, dof, margin, mode, unloaded, n_rigid,
                motion: str = "(dx, dy, dtheta)") -> str:
    """The one-line reason of a verdict (``unloaded``: contact indices from 0)."""
    mode = (np.round(mode, 6) + 0.0).tolist() if mode is not None else None  # no -0.0
    names = ", ".join(str(i + 1) for i in unloaded)  # people count contacts from 1
    free = (f"unloaded contact(s) {names} (zero preload, free to separate) left out; "
            if unloaded else "")
    if status == "immobilised":
        return (f"immobilised: the {n_rigid} rigid contacts leave no motion to first order "
                "(first-order form closure), so the grasp is stable for any large stiffness")
    if status == "stable":
        return (f"{free}positive definite on {dof} DOF (smallest stiffness {margin:.6g} N/mm "
                "per mm of RMS contact motion)")
    if status == "unstable":
        return (f"{free}not positive definite: stiffness {margin:.6g} N/mm < 0 along the "
                f"motion {motion} = {mode} about O")
    if status == "marginal":
        return (f"{free}marginal: K is singular to rounding (smallest stiffness {margin:.3g} "
                f"N/mm, within what rounding can decide) along the motion {mode}")
    return (f"undetermined: positive definite only while the unloaded contacts (counted from 1) "
            f"{names} stay pressed, and they can separate (zero preload); the "
            "linear model cannot decide")


def assess_stability(grasp, higher_order: bool = True, outline=None) -> Stability:
    """Whether the grasp is stable, and why (positive definiteness of K_tot, Eq. 6).

    The same computation as :func:`assess_many`, for one grasp.

    Parameters
    ----------
    grasp : Grasp, or a GraspArray or SpatialGraspArray of one grasp
        In equilibrium; otherwise ``ValueError``.
    higher_order : bool
        Decide a marginal verdict beyond second order (step 5 of :func:`assess_many`).
    outline : graspnb.model.outlines.Outline, optional
        The object's exact shape, for that step.
    """
    if isinstance(grasp, Grasp):
        grasp = grasp.as_array()
    if not isinstance(grasp, Grasps) or len(grasp) != 1:
        raise ValueError("grasp must be a graspnb.Grasp, or a GraspArray or SpatialGraspArray "
                         f"of one grasp, got {_describe(grasp)}")
    rigid = int(np.sum(grasp.rigid))
    return Stability.from_verdicts(assess_many(grasp, higher_order=higher_order,
                                               outline=outline), 0, rigid, grasp.motion_text)


def _describe(value) -> str:
    return (f"a {type(value).__name__} of {len(value)} grasps" if isinstance(value, Grasps)
            else type(value).__name__)


def is_stable(grasp: Grasp) -> bool:
    """True when :func:`assess_stability` finds the grasp stable."""
    return assess_stability(grasp).stable


def reduced_stiffness_symbolic(K, constraint_rows=()):
    """Symbolic reduced stiffness :math:`N^T K N`; ``N`` spans the null space of the rows."""
    import sympy as sp

    if not constraint_rows:
        return K
    N = sp.Matrix.hstack(*sp.Matrix.vstack(*constraint_rows).nullspace())
    if N.shape[1] == 0:
        return sp.zeros(0, 0)
    return (N.T * K * N).applyfunc(sp.simplify)


def threshold_symbolic(K_reduced, r):
    """Exact r* of a reduced stiffness whose determinant is linear in ``r``.

    Returns
    -------
    (relation, r_star) : (str, sympy expression)
        Stable for ``r <relation> r_star``, where ``det`` grows on the stable side.
    """
    import sympy as sp

    if K_reduced.shape[0] == 0:
        raise ValueError("no degree of freedom: there is no critical distance (N/A)")
    det = sp.expand(sp.together(K_reduced.det()))
    numerator, denominator = sp.fraction(sp.cancel(det))
    if r in denominator.free_symbols:
        raise ValueError("det(K) must be polynomial in r")
    poly = sp.Poly(numerator, r)
    if poly.degree() != 1:
        raise ValueError(f"det(K) must be linear in r, it has degree {poly.degree()}")
    slope, offset = poly.all_coeffs()
    r_star = sp.factor(sp.simplify(-offset / slope))
    sign = sp.sign(sp.simplify(slope / denominator))
    if sign not in (1, -1):
        raise ValueError(f"cannot decide the sign of d det/dr = {slope / denominator}")
    return (">" if sign == 1 else "<"), r_star
