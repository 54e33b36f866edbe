r"""Finite tip radii: the continuum between the paper's pointed and flat tips.

The paper studies only the limits of Eq. 5: a *pointed* tip (finger radius
:math:`\rho_A = 0` on a flat face of the object, :math:`\rho_B = \infty`) and a
*flat* finger (:math:`\rho_A = \infty` on a vertex, :math:`\rho_B = 0`). This
module covers everything in between, for any signed radii (negative is concave):

* the rotational stiffness that one contact contributes about a point on its
  normal, derived in sympy from Eqs. 5 and 7 (:func:`rotational_stiffness_symbolic`),
* closed forms of the critical distance r* of the Fig. 1 grasp with a finite tip 3
  (:func:`fig1_determinant_symbolic`, :func:`fig1_threshold_radius_symbolic`,
  :func:`fig1_roots`),
* stability maps evaluated as :class:`~graspnb.model.grasp.GraspArray` batches
  (:func:`fig1_tip_array`, :func:`stability_map`), and every r* of a batch of radii
  by the one verdict search (:func:`fig1_boundaries`, :mod:`graspnb.model.search`).

Radii are in mm: 0 is a sharp point, ``inf`` a flat surface, negative concave;
the curvature is :math:`1/\rho` (:mod:`graspnb.model.curvature`). sympy is imported
only inside the derivations, so the numeric functions do not pay for it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import numpy as np

from ..model.curvature import (
    checked_radii,
    curvature_from_radius,
    inside_model_radii,
    radius_from_curvature,
)
from ..model.grasp import GraspArray
from ..model.search import Evaluation, search, verdict_codes
from ..model.stability import assess_many

#: Length [mm] that scales the shape axis of the maps (:func:`shape_axis`); the
#: distance of contacts 1 and 2 from O in Fig. 1.
AXIS_LENGTH = 30.0


def shape_axis(radius, length: float = AXIS_LENGTH) -> np.ndarray:
    r"""A bounded axis for signed radii: 0 sharp, 1 flat, (1, 2) concave.

    .. math:: t = 1 - \tfrac{2}{\pi}\arctan(\ell / \rho)

    that is :math:`\tfrac{2}{\pi}\arctan(\rho/\ell)` for :math:`\rho \ge 0`; a
    radius equal to ``length`` sits at 0.5 and its concave twin at 1.5. Along
    it the curvature falls monotonically from :math:`+\infty` through 0 to
    :math:`-\infty`, so one axis runs from very sharp through flat to concave.

    Parameters
    ----------
    radius : array_like  [mm]
    length : float  [mm]
        :math:`\ell > 0`.

    Returns
    -------
    numpy.ndarray, same shape, values in [0, 2)
    """
    if not (isinstance(length, (int, float)) and math.isfinite(length) and length > 0):
        raise ValueError(f"length must be a finite number > 0 [mm], got {length!r}")
    kappa = curvature_from_radius(radius)
    return 1.0 - (2.0 / np.pi) * np.arctan(length * kappa)


def radius_from_axis(t, length: float = AXIS_LENGTH) -> np.ndarray:
    """Signed radius [mm] at position ``t`` of :func:`shape_axis` (0 <= t < 2)."""
    t = np.asarray(t, dtype=float)
    if np.any(~np.isfinite(t)) or np.any(t < 0) or np.any(t >= 2):
        raise ValueError(f"t must be in [0, 2), got {t!r}")
    kappa = np.tan((1.0 - t) * np.pi / 2) / length
    kappa = np.where(t == 0, np.inf, np.where(t == 1, 0.0, kappa))
    return radius_from_curvature(kappa)


def path_radii(t, length: float = AXIS_LENGTH) -> tuple[np.ndarray, np.ndarray]:
    r"""Radii of contact 3 along the path from pointed (t = 0) to flat (t = 2).

    For :math:`t \le 1` a tip of radius :math:`\rho_A = \ell\tan(\pi t/2)` presses
    a flat face of the object (:math:`\rho_B = \infty`); for :math:`t \ge 1` a flat
    finger (:math:`\rho_A = \infty`) presses a vertex rounded to
    :math:`\rho_B = \ell\tan(\pi(2 - t)/2)`. Both halves meet at t = 1, a flat
    finger on a flat face, which is outside the model.

    Returns
    -------
    finger_radius, object_radius : numpy.ndarray  [mm]
    """
    t = np.asarray(t, dtype=float)
    if np.any(~np.isfinite(t)) or np.any(t < 0) or np.any(t > 2):
        raise ValueError(f"t must be in [0, 2], got {t!r}")
    first = t <= 1
    finger = np.where(first, radius_from_axis(np.where(first, t, 0.0), length), np.inf)
    obj = np.where(first, np.inf, radius_from_axis(np.where(first, 0.0, 2.0 - t), length))
    return finger, obj


# --- the derivation -----------------------------------------------------------------------


@cache
def symbols():
    """Symbols of this module: ``rho_A, rho_B, d, K_A, K_B`` (sympy, real).

    ``K_A`` and ``K_B`` are the curvatures of contact 3 (one over ``rho_A`` and
    ``rho_B``), the symbols of :mod:`graspnb.model.contact`.
    """
    import sympy as sp

    rho_A, rho_B, d = sp.symbols("rho_A rho_B d", real=True)
    K_A, K_B = sp.symbols("K_A K_B", real=True)
    return rho_A, rho_B, d, K_A, K_B


def rotational_stiffness_symbolic(finger_radius=None, object_radius=None, distance=None,
                                  preload=None):
    r"""Rotational stiffness of one contact about a point on its normal, from Eqs. 5 and 7.

    The object turns by :math:`\Delta\theta` about the point P at distance d
    along the contact normal (into the object, the direction the finger pushes).
    In the contact's frame P sits at :math:`(0, d)`, so Eq. 7 with
    :math:`\Phi_i = 0, d_{x_i} = 0, d_{y_i} = d` carries the rotation to the
    contact, Eq. 5 (with :math:`K_A = 1/\rho_A`, :math:`K_B = 1/\rho_B`) gives the
    wrench there, and the :math:`\theta\theta` entry of
    :math:`\mathbf{T}^T\mathbf{K}_i\mathbf{T}` is the stiffness about P:

    .. math::
        k_\theta(d) = F_{n0}\,\frac{(\rho_A + d)(\rho_B - d)}{\rho_A + \rho_B}

    The normal stiffness :math:`k_n` drops out: the rotation about a point on
    the normal does not compress the contact.

    Parameters
    ----------
    finger_radius, object_radius : sympy expression, optional  [mm]
        Signed radii :math:`\rho_A, \rho_B` (default: the symbols).
    distance : sympy expression, optional  [mm]
        d (default: the symbol).
    preload : sympy expression, optional  [N]
        :math:`F_{n0}` (default: the symbol of :mod:`graspnb.model.contact`).

    Returns
    -------
    sympy expression  [N mm / rad], factored
    """
    import sympy as sp

    from ..model.contact import F_n0, local_stiffness_symbolic
    from ..model.grasp import transformation_symbolic

    rho_A, rho_B, d, _, _ = symbols()
    K = local_stiffness_symbolic(1 / rho_A, 1 / rho_B)
    T = transformation_symbolic(0, 0, d)
    k_theta = sp.factor(sp.simplify((T.T * K * T)[2, 2]))
    values = {rho_A: finger_radius, rho_B: object_radius, d: distance, F_n0: preload}
    return k_theta.subs({s: v for s, v in values.items() if v is not None})


def rotational_stiffness_limit(tip: str):
    r"""The limit of :func:`rotational_stiffness_symbolic` for a pointed or a flat tip.

    ``'p'``: :math:`\rho_B \to \infty` (a flat face), then :math:`\rho_A \to 0`
    (a sharp tip). ``'f'``: :math:`\rho_A \to \infty` (a flat finger), then
    :math:`\rho_B \to 0` (a vertex). The two limits are also taken in the other
    order, and must agree.

    Returns
    -------
    sympy expression in d and :math:`F_{n0}`  [N mm / rad]
    """
    import sympy as sp

    if tip not in ("p", "f"):
        raise ValueError(f"tip must be 'p' (pointed) or 'f' (flat), got {tip!r}")
    rho_A, rho_B, _, _, _ = symbols()
    k_theta = rotational_stiffness_symbolic()
    steps = ((rho_B, sp.oo), (rho_A, 0)) if tip == "p" else ((rho_A, sp.oo), (rho_B, 0))
    results = []
    for order in (steps, steps[::-1]):
        expr = k_theta
        for sym, value in order:
            expr = sp.limit(expr, sym, value)
        results.append(sp.simplify(expr))
    if sp.simplify(results[0] - results[1]) != 0:
        raise ArithmeticError(f"the {tip!r} limits disagree: {results}")  # pragma: no cover
    return results[0]


@cache
def fig1_determinant_symbolic(tips: str, rigid: bool = False):
    r"""det of the Fig. 1 stiffness with a finite tip 3, as a polynomial in r.

    Contacts 1 and 2 are pointed or flat (``tips``, e.g. ``'ff'`` for the paper's
    Fig. 1), contact 3 has curvatures :math:`(K_A, K_B)`. With ``rigid``
    every contact is a constraint and the one free motion is the rotation about
    O (its reduced stiffness is :math:`K_{\theta\theta}`); otherwise the
    stiffnesses are :math:`k_{n,1}, k_{n,2}, k_{n,3}` of :mod:`graspnb.studies.paper`.

    Returns
    -------
    coefficients : tuple of 3 sympy expressions
        ``(a, b, c)`` with :math:`\det = (a r^2 + b r + c) / D`.
    denominator : sympy expression
        D, positive wherever :math:`K_A + K_B > 0`.
    translational : sympy.Matrix, shape (2, 2) or None
        The translational block of :math:`\mathbf{K}_{tot}` (finite stiffness
        only; it does not depend on r): positive definiteness of
        :math:`\mathbf{K}_{tot}` is that of this block and :math:`\det > 0`.
    """
    import sympy as sp

    from ..model.contact import F_n0, local_stiffness_symbolic, tip_stiffness_symbolic
    from ..model.grasp import transformation_symbolic
    from ..model.stability import reduced_stiffness_symbolic
    from . import paper

    _check_tips(tips)
    _, _, _, K_A, K_B = symbols()
    ks = (0, 0, 0) if rigid else (paper.k1, paper.k2, paper.k3)
    T = [transformation_symbolic(*frame) for frame in paper.FIG1_FRAMES]
    K_i = [tip_stiffness_symbolic(tip, k, F_n0) for tip, k in zip(tips, ks[:2], strict=True)]
    K_i.append(local_stiffness_symbolic(K_A, K_B, ks[2], F_n0))
    # Eq. 6, summed as graspnb.model.grasp.grasp_stiffness_symbolic sums it but without simplifying
    # every entry (seconds here); the determinant below is cancelled once instead.
    K = sp.zeros(3, 3)
    for T_i, K_ii in zip(T, K_i, strict=True):
        K += T_i.T * K_ii * T_i
    translational = None
    if rigid:
        K = reduced_stiffness_symbolic(K, [Ti[1, :] for Ti in T])
    else:
        translational = K[:2, :2].applyfunc(sp.cancel)
    # Berkowitz and one cancel: ten times faster than the default det's simplification.
    numerator, denominator = sp.fraction(sp.cancel(sp.together(K.det(method="berkowitz"))))
    poly = sp.Poly(sp.expand(numerator), paper.r)
    if poly.degree() > 2:
        raise ArithmeticError("det K must be at most quadratic in r")  # pragma: no cover
    a, b, c = ([0] * (2 - poly.degree()) + poly.all_coeffs())
    denominator = sp.factor(denominator)
    if denominator.could_extract_minus_sign():  # keep D positive where K_A + K_B > 0
        denominator, a, b, c = -denominator, -a, -b, -c
    return (tuple(sp.factor(x) for x in (a, b, c)), denominator, translational)


def fig1_threshold_radius_symbolic(tips: str, family: str, rigid: bool = False):
    r"""Closed-form r*(ρ) of the Fig. 1 grasp when tip 3 has one finite radius.

    Parameters
    ----------
    tips : str
        Tips of contacts 1 and 2, ``'p'`` or ``'f'`` each.
    family : {'face', 'vertex'}
        ``'face'``: a tip of radius :math:`\rho_A \ge 0` on a flat face of the
        object (0 is the paper's pointed tip). ``'vertex'``: a flat finger on a
        vertex rounded to :math:`\rho_B \ge 0` (0 is the paper's flat tip).
    rigid : bool

    Returns
    -------
    (relation, r_star) : (str, sympy expression in rho_A or rho_B)
        Stable for ``r <relation> r_star`` (and, with finite stiffness, the
        translational block is positive definite for every radius).
    """
    import sympy as sp

    from . import paper

    if family not in ("face", "vertex"):
        raise ValueError(f"family must be 'face' or 'vertex', got {family!r}")
    rho_A, rho_B, _, K_A, K_B = symbols()
    rho = sp.Symbol(str(rho_A if family == "face" else rho_B), positive=True)
    (a, b, c), denominator, _ = fig1_determinant_symbolic(tips, rigid)
    values = {K_A: 1 / rho, K_B: 0} if family == "face" else {K_A: 0, K_B: 1 / rho}
    line = sp.together((b * paper.r + c).subs(values) / denominator.subs(values))
    assert sp.simplify(a.subs(values)) == 0  # one radius finite: det is linear in r
    numerator, positive = sp.fraction(sp.factor(line))
    slope, offset = sp.Poly(sp.expand(numerator), paper.r).all_coeffs()
    sign = sp.sign(sp.simplify(slope / positive))
    if sign not in (1, -1):
        raise ArithmeticError(f"cannot decide the sign of {slope}")  # pragma: no cover
    r_star = sp.simplify(-offset / slope)
    # Back to the real-valued symbol of the module, so that rho = 0 can be substituted.
    r_star = r_star.subs(rho, rho_A if family == "face" else rho_B)
    zero = sp.simplify(r_star.subs({rho_A: 0, rho_B: 0}))
    return (">" if sign == 1 else "<"), zero + sp.simplify(r_star - zero)


@cache
def _determinant_coefficients(tips: str, rigid: bool):
    """``lambdify`` of :func:`fig1_determinant_symbolic`: this module's one numeric form."""
    import sympy as sp

    from ..model.contact import F_n0
    from . import paper

    (a, b, c), denominator, translational = fig1_determinant_symbolic(tips, rigid)
    _, _, _, K_A, K_B = symbols()
    args = (K_A, K_B, paper.k1, paper.k2, paper.k3, F_n0)
    block = [0, 0, 0] if translational is None else [translational[0, 0], translational[0, 1],
                                                      translational[1, 1]]
    return sp.lambdify(args, [a, b, c, denominator, *block], modules="numpy")


def fig1_roots(tips: str, finger_radius, object_radius, k=(30.0, 30.0, 30.0),
               preload: float = 3.0, rigid: bool = False):
    r"""Closed-form boundaries in r of the Fig. 1 grasp with both radii of tip 3 finite.

    The roots of :math:`a r^2 + b r + c = 0` (:func:`fig1_determinant_symbolic`),
    with the translational block's positive definiteness.

    Parameters
    ----------
    tips : str
        Contacts 1 and 2, e.g. ``'ff'``.
    finger_radius, object_radius : array_like  [mm]
        Finite and non-zero, broadcast together; :math:`1/\rho_A + 1/\rho_B > 0`.
    k : 3 floats  [N/mm]
        Ignored when ``rigid``.
    preload : float  [N]

    Returns
    -------
    roots : numpy.ndarray, shape S + (2,)  [mm]
        Ascending; ``nan`` where there is no real root.
    opens_up : numpy.ndarray of bool, shape S
        ``a > 0``: stable outside the roots; otherwise between them.
    translational_ok : numpy.ndarray of bool, shape S
        The translational block is positive definite (always True when rigid).
    """
    _check_tips(tips)
    rho_a = checked_radii(finger_radius, "finger_radius")
    rho_b = checked_radii(object_radius, "object_radius")
    rho_a, rho_b = np.broadcast_arrays(rho_a, rho_b)
    if np.any(~np.isfinite(rho_a) | ~np.isfinite(rho_b) | (rho_a == 0) | (rho_b == 0)):
        raise ValueError("finger_radius and object_radius must be finite and non-zero here "
                         "(use fig1_threshold_radius_symbolic for a sharp or flat surface)")
    ka, kb = 1.0 / rho_a, 1.0 / rho_b
    if np.any(ka + kb <= 0):
        raise ValueError("1/finger_radius + 1/object_radius must be > 0 (the contact must "
                         "be able to roll)")
    a, b, c, _, axx, axy, ayy = (np.broadcast_to(np.asarray(v, dtype=float), ka.shape)
                                 for v in _determinant_coefficients(tips, rigid)(
                                     ka, kb, *map(float, k), float(preload)))
    disc = b * b - 4 * a * c
    real = disc >= 0
    root = np.sqrt(np.where(real, disc, 0.0))
    quadratic = a != 0
    safe_a = np.where(quadratic, a, 1.0)
    # The root that avoids cancellation, then the other from the product c / a.
    q = -0.5 * (b + np.where(b >= 0, root, -root))
    first = np.where(quadratic, q / safe_a, -c / np.where(b != 0, b, np.nan))
    second = np.where(quadratic, c / np.where(q != 0, q, np.nan), np.nan)
    roots = np.sort(np.stack([first, second], axis=-1), axis=-1)
    roots = np.where(real[..., None], roots, np.nan)
    translational_ok = np.ones(ka.shape, dtype=bool) if rigid else (
        (axx > 0) & (axx * ayy - axy * axy > 0))
    return roots, a > 0, translational_ok


def fig1_determinant(tips: str, finger_radius, object_radius, r, k=(30.0, 30.0, 30.0),
                     preload: float = 3.0, rigid: bool = False):
    r"""The closed form of :func:`fig1_determinant_symbolic` at given radii and r.

    Parameters
    ----------
    tips : str
        Contacts 1 and 2.
    finger_radius, object_radius : array_like  [mm]
        Of contact 3, finite and non-zero; broadcast with ``r``.
    r : array_like  [mm]
    k : 3 floats  [N/mm]
        Ignored when ``rigid``.
    preload : float  [N]

    Returns
    -------
    numerator : numpy.ndarray
        :math:`a r^2 + b r + c`, which has the sign of :math:`\det\mathbf{K}_{tot}`.
    stable : numpy.ndarray of bool
        Positive definite: ``numerator > 0`` and the translational block positive definite.
    """
    _check_tips(tips)
    rho_a, rho_b, rr = np.broadcast_arrays(checked_radii(finger_radius, "finger_radius"),
                                           checked_radii(object_radius, "object_radius"),
                                           np.asarray(r, dtype=float))
    if np.any(~np.isfinite(rho_a) | ~np.isfinite(rho_b) | (rho_a == 0) | (rho_b == 0)):
        raise ValueError("finger_radius and object_radius must be finite and non-zero here")
    ka, kb = 1.0 / rho_a, 1.0 / rho_b
    with np.errstate(divide="ignore", invalid="ignore"):  # K_A + K_B = 0: outside the model
        a, b, c, _, axx, axy, ayy = (np.broadcast_to(np.asarray(v, dtype=float), ka.shape)
                                     for v in _determinant_coefficients(tips, rigid)(
                                         ka, kb, *map(float, k), float(preload)))
    numerator = (a * rr + b) * rr + c
    block = np.ones(ka.shape, dtype=bool) if rigid else (axx > 0) & (axx * ayy - axy**2 > 0)
    return numerator, (numerator > 0) & block & (ka + kb > 0)


def _check_tips(tips):
    if not isinstance(tips, str) or len(tips) != 2 or set(tips) - {"p", "f"}:
        raise ValueError(f"tips must be 2 letters, 'p' or 'f', for contacts 1 and 2 of "
                         f"Fig. 1 (for example 'ff'), got {tips!r}")


# --- batches of grasps --------------------------------------------------------------------


def fig1_tip_array(tips: str, finger_radius, object_radius, r, k=(30.0, 30.0, 30.0),
                   preload: float = 3.0) -> GraspArray:
    """The Fig. 1 grasp with contact 3 of any radii, for many (radii, r) at once.

    Parameters
    ----------
    tips : str
        Contacts 1 and 2, ``'p'`` or ``'f'`` each (``'ff'`` is the paper's Fig. 1).
    finger_radius, object_radius : array_like  [mm]
        Radii of tip 3 and of the object under it (0 sharp, inf flat, < 0 concave).
    r : array_like  [mm]
        Distance of contact 3 from O. All three broadcast to one shape S.
    k : 3 floats  [N/mm]
        ``inf`` for a rigid contact.
    preload : float  [N]

    Returns
    -------
    GraspArray
        ``prod(S)`` grasps, in C order of S.
    """
    from .paper import fig1_grasp

    _check_tips(tips)
    ka = curvature_from_radius(finger_radius, "finger_radius")
    kb = curvature_from_radius(object_radius, "object_radius")
    rr = np.asarray(r, dtype=float)
    ka, kb, rr = (np.ravel(v) for v in np.broadcast_arrays(ka, kb, rr))
    template = fig1_grasp(tips + "p", k, preload, 0.0).as_array()
    m = ka.size

    def stack(field):
        return np.repeat(getattr(template, field), m, axis=0)

    position = stack("position")
    position[:, 2, 1] = rr
    finger = stack("finger_curvature")
    obj = stack("object_curvature")
    finger[:, 2], obj[:, 2] = ka, kb
    return GraspArray(position, stack("direction"), finger, obj, stack("stiffness"),
                      stack("preload"))


def near_boundary(field) -> np.ndarray:
    """Cells of a 2-D map next to a change of ``field`` along either axis (the boundary band).

    Parameters
    ----------
    field : array_like, shape (ny, nx)
        Any values (verdicts, signs).

    Returns
    -------
    numpy.ndarray of bool, shape (ny, nx)
    """
    field = np.asarray(field)
    if field.ndim != 2:
        raise ValueError(f"field must be 2-D, got shape {field.shape}")
    band = np.zeros(field.shape, dtype=bool)
    rows = field[1:] != field[:-1]
    cols = field[:, 1:] != field[:, :-1]
    band[1:] |= rows
    band[:-1] |= rows
    band[:, 1:] |= cols
    band[:, :-1] |= cols
    return band


@dataclass(frozen=True, eq=False)
class StabilityMap:
    """Verdicts on a grid (see :func:`stability_map`); every field has the grid's shape.

    Attributes
    ----------
    valid : numpy.ndarray of bool
        The contact geometry is inside the model (elsewhere the other fields are
        False, "" or nan).
    stable : numpy.ndarray of bool
    sign : numpy.ndarray of int
        +1 stable, -1 unstable, 0 marginal or undetermined (and outside the model).
    status : numpy.ndarray of str
    relative_margin : numpy.ndarray
        Dimensionless (:class:`~graspnb.model.stability.StabilityArray`).
    margin : numpy.ndarray  [N/mm]
    """

    valid: np.ndarray
    stable: np.ndarray
    sign: np.ndarray
    status: np.ndarray
    relative_margin: np.ndarray
    margin: np.ndarray


def fig1_tip_grasp(tips: str, finger_radius: float, object_radius: float, r: float,
                   k=(30.0, 30.0, 30.0), preload: float = 3.0):
    """The Fig. 1 grasp with contact 3 of the given radii, as one :class:`~graspnb.Grasp`.

    :func:`fig1_tip_array` for one grasp: ``tips`` for contacts 1 and 2 (``'ff'`` is the
    paper's Fig. 1), radii of tip 3 and of the object under it [mm] (0 sharp, inf flat,
    negative concave), r [mm], k [N/mm], preload [N].
    """
    return fig1_tip_array(tips, finger_radius, object_radius, r, k, preload).grasp(0)


def stability_map(tips: str, finger_radius, object_radius, r, k=(30.0, 30.0, 30.0),
                  preload: float = 3.0) -> StabilityMap:
    """Verdicts of the Fig. 1 grasp on a grid of (radii of tip 3, r), in one batch.

    The arguments are those of :func:`fig1_tip_array`; the grid is their
    broadcast shape S. Points outside the model (a flat finger on a flat face,
    a concave surface round a tighter one) are left out of the batch and
    marked not ``valid``.

    Returns
    -------
    StabilityMap
    """
    rho_a, rho_b, rr = np.broadcast_arrays(checked_radii(finger_radius, "finger_radius"),
                                           checked_radii(object_radius, "object_radius"),
                                           np.asarray(r, dtype=float))
    valid = inside_model_radii(rho_a, rho_b)
    shape = valid.shape
    status = np.full(shape, "", dtype=object)
    relative = np.full(shape, np.nan)
    margin = np.full(shape, np.nan)
    if valid.any():
        verdict = assess_many(fig1_tip_array(tips, rho_a[valid], rho_b[valid], rr[valid], k,
                                             preload))
        status[valid] = verdict.status
        relative[valid] = verdict.relative_margin
        margin[valid] = verdict.margin
    status = status.astype(str)
    sign = verdict_codes(status)
    return StabilityMap(valid, sign > 0, sign, status, relative, margin)


# --- where a verdict changes along r -------------------------------------------------


@dataclass(frozen=True, eq=False)
class Boundaries:
    """Where the verdict of the Fig. 1 grasp changes along r, for many radii of tip 3.

    Attributes
    ----------
    r_star : numpy.ndarray, shape (m, c)  [mm]
        Ascending per row, ``nan`` padded.
    stable_above : numpy.ndarray of bool, shape (m, c)
        The grasp is stable just above ``r_star``.
    uncertainty : numpy.ndarray, shape (m, c)  [mm]
        Half-length of the final interval of the search.
    """

    r_star: np.ndarray
    stable_above: np.ndarray
    uncertainty: np.ndarray


def fig1_boundaries(tips: str, finger_radius, object_radius, k=(30.0, 30.0, 30.0),
                    preload: float = 3.0, r_range=(-300.0, 300.0), samples: int = 601,
                    xtol: float = 1e-13) -> Boundaries:
    """Numeric search for every r* of the Fig. 1 grasp with tip 3 of the given radii.

    No formula: the verdict of :func:`~graspnb.model.stability.assess_many` is sampled
    over ``r_range`` for all radii in one batch, and every change is refined
    by :func:`graspnb.model.search.search`, one batch per round for every radius.

    Parameters
    ----------
    tips : str
        Contacts 1 and 2.
    finger_radius, object_radius : array_like, shape (m,)  [mm]
        Inside the model (see :func:`graspnb.model.curvature.inside_model_radii`).
    k, preload
        As in :func:`fig1_tip_array`.
    r_range : (float, float)  [mm]
    samples : int
        Grid points in r for locating the changes; two changes closer than its
        step can be missed.
    xtol : float
        Relative resolution of the refinement.

    Returns
    -------
    Boundaries
    """
    rho_a, rho_b = (np.ravel(v) for v in np.broadcast_arrays(
        checked_radii(finger_radius, "finger_radius"),
        checked_radii(object_radius, "object_radius")))
    if not np.all(inside_model_radii(rho_a, rho_b)):
        raise ValueError("every (finger_radius, object_radius) must be inside the model")
    lo, hi = (float(v) for v in r_range)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"r_range must be finite (low, high) with low < high, got {r_range!r}")

    def evaluate(rows, x):
        shape = np.broadcast_shapes((rows.size, 1), x.shape)
        verdict = assess_many(fig1_tip_array(tips, rho_a[rows, None], rho_b[rows, None], x, k,
                                             preload))
        return Evaluation.from_verdicts(verdict, shape=shape)

    found = search(evaluate, (lo, hi), rows=rho_a.size, scale=AXIS_LENGTH, samples=samples,
                   xtol=xtol)
    width = max([len(f.changes) for f in found] + [0])
    value = np.full((rho_a.size, width), np.nan)
    spread = np.full((rho_a.size, width), np.nan)
    above = np.zeros((rho_a.size, width), dtype=bool)
    for i, f in enumerate(found):
        for j, change in enumerate(f.changes):
            value[i, j], spread[i, j], above[i, j] = (change.value, change.uncertainty,
                                                      change.stable_above)
    return Boundaries(value, above, spread)
