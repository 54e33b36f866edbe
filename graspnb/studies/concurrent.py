r"""Three contacts whose lines of action meet: the theorem behind the paper's limit cases.

Three frictionless contacts balance only if their lines of action meet in one point P.
Take P as the origin and contact i at distance :math:`s_i` from it along its force
(:math:`p_i = P - s_i n_i`). In the coordinates (translation of P, rotation about P),
Eqs. 5–7 give (:func:`limit_case_stiffness_symbolic`)

.. math::
    \begin{gathered}
    \mathbf{K}_{tot} = \begin{bmatrix} \sum_i k_i n_i n_i^T & 0 \\ 0 & K_P \end{bmatrix},
    \\ K_P = \sum_i \sigma_i F_{n0,i}\, s_i,
    \end{gathered}

with :math:`\sigma_i = +1` for a sharp tip on a face and :math:`-1` for a flat finger on
a vertex. The rotation decouples because the preloads balance
(:math:`\sum_i F_{n0,i} t_i = 0`, the tangents being the normals turned by 90°), and no
spring resists it (each normal passes through P). The translation block is positive
definite whenever the normals are not all parallel, so the verdict is the sign of
:math:`K_P`, for any stiffness. Moving the point, :math:`\sum_i F_{n0,i} (c - p_i)\cdot n_i`
does not change (its gradient is :math:`\sum_i F_{n0,i} n_i = 0`); at a point c inside the
convex object every term is positive (each :math:`(c - p_i)\cdot n_i` is c's distance from
the tangent line at contact i). So three sharp tips on faces are always stable, and three
flat fingers on vertices never: a theorem, not a statistic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.balance import lines_meet
from ..model.grasp import GraspArray


def meeting_points(grasps: GraspArray) -> np.ndarray:
    """Where the lines of action of three-contact grasps meet, shape (m, 2) [mm].

    In equilibrium the three lines meet in one point (unless all are
    parallel); the intersection of lines 1 and 2 is that point.
    """
    if not isinstance(grasps, GraspArray) or grasps.n_contacts != 3:
        raise ValueError("grasps must be a graspnb.GraspArray of three-contact grasps")
    p, n = grasps.position, grasps.direction
    point, ok = lines_meet(p[:, 0], n[:, 0], p[:, 1], n[:, 1])
    return np.where(ok[:, None], point, np.nan)


def preload_rotational_stiffness(grasps: GraspArray, pointed) -> np.ndarray:
    r""":math:`K_P` [N mm] of three-contact grasps of sharp tips on faces and flat fingers
    on vertices (the module docstring).

    Parameters
    ----------
    grasps : GraspArray
        Three-contact grasps.
    pointed : array_like of bool, shape (m, 3)
        True for a sharp tip on a face, False for a flat finger on a vertex.

    Returns
    -------
    numpy.ndarray, shape (m,)  [N mm]
    """
    meet = meeting_points(grasps)
    s = np.sum((meet[:, None] - grasps.position) * grasps.direction, axis=-1)
    sigma = np.where(np.asarray(pointed, dtype=bool), 1.0, -1.0)
    return np.sum(sigma * grasps.preload * s, axis=1)


@dataclass(frozen=True)
class LimitCaseDerivation:
    """:func:`limit_case_stiffness_symbolic`'s result (sympy expressions).

    Attributes
    ----------
    tips : str
        Three letters, 'p' (sharp tip on a face) or 'f' (flat finger on a vertex).
    stiffness : sympy.Matrix
        The symmetric part of :math:`\\mathbf{K}_{tot}` about P, order x, y, theta, with
        the balancing preloads substituted.
    preloads : dict
        :math:`F_{n0,2}, F_{n0,3}` in terms of :math:`F_{n0,1}` and the angles.
    rotation : sympy expression  [N mm]
        :math:`K_P = \\sum_i \\sigma_i F_{n0,i} s_i`, checked equal to the rotation's
        entry of ``stiffness``.
    point_gradient : sympy.Matrix
        The gradient of :math:`\\sum_i F_{n0,i}(c - p_i)\\cdot n_i` with respect to c:
        zero (the sum is the same about every point).
    """

    tips: str
    stiffness: object
    preloads: dict
    rotation: object
    point_gradient: object


def limit_case_stiffness_symbolic(tips: str = "ppp") -> LimitCaseDerivation:
    r"""Derive :math:`\mathbf{K}_{tot}` of three contacts whose lines meet at P (Eqs. 5–7).

    Contact i's frame is turned by :math:`\Phi_i` and sits at distance :math:`s_i` from P
    along its normal (Eq. 7 with :math:`d_{x_i} = 0, d_{y_i} = s_i`); its stiffness is
    Eq. 5 in the sharp-tip or flat-finger limit. The preloads are the ones that balance:
    :math:`\sum_i \mathbf{T}_i^T (0, F_{n0,i}, 0)^T = 0`, solved for contacts 2 and 3.

    Parameters
    ----------
    tips : str
        Three letters 'p' or 'f', such as ``'ppp'`` or ``'fff'``.

    Returns
    -------
    LimitCaseDerivation
    """
    import sympy as sp

    from ..model.contact import tip_stiffness_symbolic
    from ..model.grasp import grasp_stiffness_symbolic, transformation_symbolic
    from .paper import check_shapes

    check_shapes(tips)
    phi = sp.symbols("Phi_1:4", real=True)
    s = sp.symbols("s_1:4", real=True)
    k = sp.symbols("k_1:4", positive=True)
    F = sp.symbols("F_1:4", real=True)
    T = [transformation_symbolic(phi[i], 0, s[i]) for i in range(3)]
    # Balance: the preloads' wrench about P (their moments vanish: each line passes P).
    wrench = sum((T[i].T * sp.Matrix([0, F[i], 0]) for i in range(3)), sp.zeros(3, 1))
    preloads = sp.solve(list(wrench[:2]), [F[1], F[2]], dict=True)[0]
    K = grasp_stiffness_symbolic(T, [tip_stiffness_symbolic(tips[i], k[i], F[i])
                                     for i in range(3)])
    symmetric = ((K + K.T) / 2).subs(preloads)
    # Only the preloads' entries need the balance (and the trigonometry) to simplify.
    for i, j in ((0, 2), (1, 2), (2, 2)):
        symmetric[i, j] = symmetric[j, i] = sp.factor(sp.expand_trig(symmetric[i, j]))
    sigma = [1 if tip == "p" else -1 for tip in tips]
    rotation = sum(sigma[i] * F[i] * s[i] for i in range(3))
    if sp.simplify(symmetric[2, 2] - rotation.subs(preloads)) != 0:
        raise ArithmeticError(f"K_P of {tips!r} is not the signed sum")  # pragma: no cover
    # The same sum about any point c: p_i = -s_i n_i with n_i the contact's y axis.
    c = sp.Matrix(sp.symbols("c_x c_y", real=True))
    normals = [T[i][:2, :2].T * sp.Matrix([0, 1]) for i in range(3)]
    total = sum(F[i] * ((c + s[i] * normals[i]).T * normals[i])[0] for i in range(3))
    gradient = sp.Matrix([sp.diff(total, v) for v in c]).subs(preloads).applyfunc(
        lambda e: sp.simplify(sp.expand_trig(e)))
    return LimitCaseDerivation(tips, symmetric, preloads, rotation, gradient)


@dataclass(frozen=True, eq=False)
class MeetingPointTerms:
    r"""Each contact's share of the stiffness of the turn about P (:func:`meeting_point_terms`).

    Attributes
    ----------
    meeting_point : numpy.ndarray, shape (m, 2)  [mm]
    distance : numpy.ndarray, shape (m, 3)  [mm]
        d: how far P lies from each contact along its force (negative: behind it).
    terms : numpy.ndarray, shape (m, 3)  [N mm]
        :math:`F_{n0}(\rho_A + d)(\rho_B - d)/(\rho_A + \rho_B)`, the contact's
        rotational stiffness about P (:func:`~graspnb.studies.tips.rotational_stiffness_symbolic`).
    between : numpy.ndarray of bool, shape (m, 3)
        P lies strictly between the contact's two centres of curvature, the finger's
        (:math:`\rho_A` behind the contact) and the object's (:math:`\rho_B` in front):
        :math:`(\rho_A + d)(\rho_B - d) > 0`, exactly where the term is positive.
    K_P : numpy.ndarray, shape (m,)  [N mm]
        The sum: the rotational stiffness about P, which no spring changes.
    """

    meeting_point: np.ndarray
    distance: np.ndarray
    terms: np.ndarray
    between: np.ndarray
    K_P: np.ndarray

    @property
    def rotation(self) -> np.ndarray:
        """The turn about P as a motion about O, ``(dx, dy, dtheta)`` per radian, shape (m, 3)."""
        P = self.meeting_point
        return np.stack([P[:, 1], -P[:, 0], np.ones(len(P))], axis=1)


def meeting_point_terms(grasps: GraspArray) -> MeetingPointTerms:
    r"""The turn about the meeting point P of three-contact grasps, contact by contact.

    For any finger and object curvatures (the paper's limits included) the turn about P
    compresses no spring, and contact i contributes

    .. math:: k_i = F_{n0,i}\,\frac{(\rho_{A,i} + d_i)(\rho_{B,i} - d_i)}{\rho_{A,i} + \rho_{B,i}}

    or, in curvatures,

    .. math:: k_i = F_{n0,i}\,\frac{(1 + d_i K_{A,i})(1 - d_i K_{B,i})}{K_{A,i} + K_{B,i}},

    evaluated in the curvature form (exact for a sharp tip, :math:`d(1 - dK_B)`, and for
    a vertex, :math:`-d(1 + dK_A)`). :math:`K_P = \sum_i k_i` is the turn's entry of
    :math:`\mathbf{K}_{tot}`: positive for every stable grasp, and, with rigid fingers,
    the verdict itself (the turn is then the only motion left).

    Parameters
    ----------
    grasps : GraspArray
        Three-contact grasps whose lines of action meet (in equilibrium).

    Returns
    -------
    MeetingPointTerms
    """
    meet = meeting_points(grasps)
    d = np.sum((meet[:, None] - grasps.position) * grasps.direction, axis=-1)
    ka, kb = grasps.finger_curvature, grasps.object_curvature
    sharp, vertex = np.isinf(ka), np.isinf(kb)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        generic = (1 + d * ka) * (1 - d * kb) / (ka + kb)
        shape = np.where(sharp, d * (1 - d * kb), np.where(vertex, -d * (1 + d * ka), generic))
    terms = grasps.preload * shape
    return MeetingPointTerms(meet, d, terms, shape > 0, terms.sum(axis=1))
