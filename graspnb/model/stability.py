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
from .unloaded import check_size, piecewise, take
from .words import STABLE_STATUSES, STATUSES, UNDECIDED, VERDICT_WORDS

__all__ = ["STABLE_STATUSES", "STATUSES", "UNDECIDED", "VERDICT_WORDS", "ReducedStiffness",
           "Stability", "StabilityArray", "assess_many", "assess_stability", "assess_variants",
           "is_stable", "reason_text", "reduced_stiffness", "reduced_stiffness_symbolic",
           "threshold_symbolic"]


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
        One of :data:`graspnb.model.words.STATUSES`.
    stable : numpy.ndarray of bool, shape (m,)
        ``status`` is one of :data:`graspnb.model.words.STABLE_STATUSES`.
    dof : numpy.ndarray of int, shape (m,)
        First-order degrees of freedom left by the rigid contacts (the loaded ones; those
        at zero preload are one-sided, see :func:`assess_many`; at second order, the
        motions that the rigid contacts leave free to first order).
    margin : numpy.ndarray, shape (m,)  [N/mm]
        The least stiffness of the grasp per mm of RMS contact displacement over the
        motions it can make: the smallest eigenvalue of the stiffness, or, with contacts
        at zero preload, the minimum of the piecewise-quadratic energy's form on the unit
        sphere of its allowed motions (``inf`` when immobilised, at first or second
        order). Never positive unless ``stable``: a marginal verdict (zero to rounding)
        has margin 0 where its smallest eigenvalue came out above 0.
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
        (:class:`graspnb.model.spatial.SpatialGraspArray`). With contacts at zero
        preload: those of the face of the piecewise energy on which the margin lies (the
        first is the margin; ``nan`` past that face's dimension); decided at second
        order: 0 (no first-order stiffness on the free motions).
    modes : numpy.ndarray, shape (m, d, d)
        Matching motions about O as columns, each of 1 mm RMS contact displacement,
        ``nan`` past ``dof``: ``(dx [mm], dy [mm], dtheta [rad])`` in the plane,
        ``(dx, dy, dz [mm], phi_x, phi_y, phi_z [rad])`` in space.
    unloaded : numpy.ndarray of bool, shape (m, n)
        Contacts with zero preload (free to separate).
    pressed : numpy.ndarray of bool, shape (m, n)
        Unloaded contacts that the least stiff motion (``modes[:, :, 0]``) presses.
    order : numpy.ndarray of int, shape (m,)
        The order that decided: 1 (the stiffness), 2 (the contacts' curvature).
    curvature : numpy.ndarray, shape (m,)  [1/mm]
        Second order: the smallest curvature stiffness on the free motions [N/mm per N]
        of the best balance of contact forces, 1 N in all (``nan`` where not tested).
    free_left : numpy.ndarray of int, shape (m,)
        Second order: free motions that no balance of contact forces holds.
    note : numpy.ndarray of str, shape (m,)
        Why an ``undetermined`` verdict is one (empty otherwise).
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
    pressed: np.ndarray
    order: np.ndarray
    curvature: np.ndarray
    free_left: np.ndarray
    note: np.ndarray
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
       spring of the linear model: it resists only being pressed, and a rigid one
       is a one-sided constraint. The energy is then piecewise quadratic, and
       :func:`graspnb.model.unloaded.piecewise` decides it exactly, for any number
       of such contacts: stable when it is positive on every motion the grasp can
       make, unstable when it is negative on one, marginal when its least value is
       zero to rounding; ``margin`` is that least value per mm of RMS contact
       motion. A batch whose test is estimated above
       :data:`graspnb.model.unloaded.MAX_SECONDS` (60 s: about 4 million faces of
       the energy in the plane, 400,000 in space) is refused up front
       (``ValueError``, with the estimate).
    5. Where that least value is zero because the rigid contacts leave motions on
       which the grasp has no stiffness at all (every contact rigid and without
       preload, say), the contacts' curvature decides (Rimon and Burdick's second
       order): *immobilised at second order* when some balance of contact forces
       makes the preload-driven stiffness positive definite on those motions, else
       marginal or unstable by the sign of the best balance's.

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

    Only ``'marginal'`` changes (to a status of :data:`graspnb.model.words.STATUSES` with
    its reason in ``higher_order``); grasps with contacts that stick are left as they are.
    """
    marginal = np.flatnonzero(verdicts.status == "marginal")
    from .spatial import SpatialGraspArray

    if marginal.size == 0 or type(grasps) not in (GraspArray, SpatialGraspArray):
        return verdicts
    from .higher_order import decide

    if np.isnan(verdicts.modes[marginal[0]][0, 0]):  # the verdict alone: the spectrum first
        sub = take(grasps, marginal)
        found = decide(sub, _assess(sub, True, None), np.arange(marginal.size), outline)
    else:
        found = decide(grasps, verdicts, marginal, outline)
    status = verdicts.status.astype(object)
    higher = np.full(len(verdicts), None, dtype=object)
    for i, result in zip(marginal, found, strict=True):
        status[i], higher[i] = result.status, result
    status = status.astype(str)
    return dataclasses.replace(verdicts, status=status,
                               stable=np.isin(status, STABLE_STATUSES), higher_order=higher)


def assess_variants(variants, spectrum: bool = True, higher_order: bool = True) -> list:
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
    higher_order : bool
        Decide the marginal verdicts beyond second order, as :func:`assess_many` does.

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
    verdicts = [_assess(v, spectrum, shared) for v in variants]
    if higher_order:
        verdicts = [_beyond_second_order(g, v, None) for g, v in zip(variants, verdicts,
                                                                     strict=True)]
    return verdicts


def _assess(grasps: Grasps, spectrum: bool, shared) -> StabilityArray:
    grasps.check_equilibrium()
    unloaded = grasps.preload == 0
    some = np.flatnonzero(unloaded.any(axis=1))
    if some.size:
        check_size(grasps)  # refused before any work
    v = definiteness(grasps, np.ones(unloaded.shape, dtype=bool), spectrum, shared)
    m, n = unloaded.shape
    out = {"status": v.status.astype(object), "dof": v.dof, "margin": v.margin,
           "relative_margin": v.relative_margin, "tolerance": v.tolerance,
           "eigenvalues": v.eigenvalues, "modes": v.modes,
           "pressed": np.zeros((m, n), dtype=bool), "order": np.ones(m, dtype=int),
           "curvature": np.full(m, np.nan), "free_left": np.zeros(m, dtype=int),
           "note": np.full(m, "", dtype=object)}
    if some.size:
        exact = piecewise(take(grasps, some))
        for name in out:
            out[name][some] = getattr(exact, name)
        if not spectrum:  # the verdict alone, as for the other grasps
            held = np.isin(exact.status, ("immobilised", "immobilised at second order"))
            out["margin"][some] = np.where(held, np.inf, np.nan)
            out["eigenvalues"][some] = np.nan
            out["modes"][some] = np.nan
    status = out.pop("status").astype(str)
    stable = np.isin(status, STABLE_STATUSES)
    # A margin means what the report says: no verdict but a stable one has a positive one.
    with np.errstate(invalid="ignore"):
        out["margin"] = np.where(~stable & (out["margin"] > 0), 0.0, out["margin"])
    out["note"] = out["note"].astype(str)
    return StabilityArray(status=status, stable=stable, unloaded=unloaded, **out)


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
        True when ``status`` is one of :data:`graspnb.model.words.STABLE_STATUSES`.
    status : str
        One of :data:`graspnb.model.words.STATUSES`: ``'immobilised'`` is first-order form closure
        (the rigid contacts leave no motion); ``'immobilised at second order'`` is
        Rimon and Burdick's (the contacts' curvature holds the motions the rigid
        contacts leave free); ``'marginal'`` is zero to rounding and undecided beyond;
        ``'stable at fourth order'`` is singular, with an energy that grows as the
        fourth power along the zero directions; ``'neutral (symmetry)'`` is free along
        an exact symmetry of the surfaces (not stable: nothing brings it back);
        ``'undetermined'`` comes with its reason.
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
    #: The least stiffness [N/mm] per mm of RMS contact displacement over the motions the
    #: grasp can make (see :class:`StabilityArray`); by default the smallest eigenvalue.
    margin: float = math.nan
    #: Unloaded contacts (from 0) that the least stiff motion presses.
    pressed: tuple = ()
    #: The order that decided (1 or 2), and at second order the best curvature stiffness
    #: [N/mm per N] and the free motions left (see :class:`StabilityArray`).
    order: int = 1
    curvature: float = math.nan
    free_left: int = 0
    higher_order: object = None

    def __post_init__(self):
        if math.isnan(self.margin):
            object.__setattr__(self, "margin", float(self.eigenvalues[0])
                               if self.eigenvalues.size else math.inf)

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
        pressed = tuple(int(j) for j in np.flatnonzero(v.pressed[i]))
        margin = float(v.margin[i])
        extra = {"pressed": pressed, "order": int(v.order[i]),
                 "curvature": float(v.curvature[i]), "free_left": int(v.free_left[i])}
        higher = v.higher_order[i] if v.higher_order is not None else None
        reason = reason_text("marginal" if higher is not None else status, dof, margin,
                             modes[:, 0] if dof else None, unloaded, rigid, motion,
                             note=str(v.note[i]), **extra)
        if higher is not None:  # the linear reason, then what lies beyond it
            reason = (higher.reason if higher.status != "marginal" else
                      f"{reason}; {higher.reason}")
        return cls(bool(v.stable[i]), status, reason, eigenvalues, modes, dof,
                   float(v.relative_margin[i]), float(v.tolerance[i]), unloaded,
                   margin if not math.isnan(margin) else math.inf, **extra,
                   higher_order=higher)


def _numbers(indices) -> str:
    return ", ".join(str(i + 1) for i in indices)  # people count contacts from 1


def reason_text(status, dof, margin, mode, unloaded, n_rigid,
                motion: str = "(dx, dy, dtheta)", *, pressed=(), order: int = 1,
                curvature: float = math.nan, free_left: int = 0, note: str = "") -> str:
    """The one-line reason of a verdict (``unloaded``, ``pressed``: contact indices from 0).

    The other keywords are the fields of :class:`StabilityArray` of the same names.
    """
    mode = (np.round(mode, 6) + 0.0).tolist() if mode is not None else None  # no -0.0
    along = f"along the motion {motion} = {mode} about O"
    if status == "undetermined":
        return f"undetermined: {note}"
    if order == 2:
        free = (f"the {n_rigid} rigid contacts leave {dof} motion(s) free to first order, "
                "with no stiffness on them; ")
        if status == "immobilised at second order":
            return (f"immobilised at second order: {free}balancing contact forces press a "
                    "contact along every one of them through the curvature of the surfaces "
                    "(Rimon and Burdick): the best balance's smallest curvature stiffness is "
                    f"{curvature:.6g} N/mm per N of total contact force, so the grasp is "
                    "stable for any large stiffness")
        if status == "unstable":
            return (f"unstable at second order: {free}every balance of the contact forces "
                    f"leaves {free_left} of them with negative curvature stiffness (at best "
                    f"{curvature:.3g} N/mm per N of total contact force), so any preload "
                    f"would push the object away, {along}")
        return (f"marginal at second order: {free}no balance of the contact forces gives "
                f"{free_left} of them a positive curvature stiffness (at best "
                f"{curvature:.3g} N/mm per N of total contact force, zero to rounding), "
                f"{along}")
    if status == "immobilised":
        return (f"immobilised: the {n_rigid} rigid contacts leave no motion to first order "
                "(first-order form closure), so the grasp is stable for any large stiffness")
    if unloaded:
        free = (f"unloaded contact(s) {_numbers(unloaded)} (zero preload) are one-sided: "
                "they resist only being pressed, and the energy is piecewise quadratic; ")
        presses = (f"pressing unloaded contact(s) {_numbers(pressed)}" if pressed else
                   "pressing no unloaded contact")
        if status == "stable":
            return (f"{free}positive on every motion the grasp can make, on {dof} DOF "
                    f"(least stiffness {margin:.6g} N/mm per mm of RMS contact motion, "
                    f"{presses})")
        if status == "unstable":
            return (f"{free}not positive: stiffness {margin:.6g} N/mm < 0 {along}, "
                    f"{presses}")
        return (f"{free}marginal: its least stiffness is zero to rounding ({margin:.3g} "
                f"N/mm) {along}, {presses}")
    if status == "stable":
        return (f"positive definite on {dof} DOF (smallest stiffness {margin:.6g} N/mm "
                "per mm of RMS contact motion)")
    if status == "unstable":
        return (f"not positive definite: stiffness {margin:.6g} N/mm < 0 {along}")
    return (f"marginal: K is singular to rounding (smallest stiffness {margin:.3g} "
            f"N/mm, within what rounding can decide) along the motion {mode}")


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
