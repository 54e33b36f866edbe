r"""Spatial frictionless contacts and grasps: the Howard–Kumar model in six dimensions.

A finger presses a rigid object at a point; near it both surfaces are quadrics given
by their curvature tensors in the tangent plane (Howard and Kumar 1996; the contact
kinematics of Montana 1988). The local frame :math:`O_i` is fixed to the finger at the
contact point, its :math:`z_i` axis the finger's surface normal, the direction in which
the finger pushes the object; :math:`x_i, y_i` span the tangent plane. Motions and
wrenches are ordered :math:`(\Delta x, \Delta y, \Delta z, \Delta\phi_x, \Delta\phi_y,
\Delta\phi_z)` and :math:`(F_x, F_y, F_z, M_x, M_y, M_z)`, rotations as small rotation
vectors, moments about :math:`O_i` (locally) or about O (globally).

Curvatures. A surface's curvature tensor :math:`\mathbf{C}` (2 x 2, symmetric [1/mm])
has the principal radii :math:`\rho_1, \rho_2` [mm] along the unit direction of
:math:`\rho_1`'s principal axis and the one perpendicular to it; as in the plane, 0 is
sharp (an edge along the other axis, or a point when both are 0), ``inf`` flat, negative
concave. The finger's surface is :math:`z = -\tfrac12 u^T \mathbf{C}_A u`, the object's
:math:`z = \tfrac12 v^T \mathbf{C}_B v` (both positive when convex). The contact is
inside the model when the relative curvature :math:`\mathbf{C}_A + \mathbf{C}_B` is
positive definite (sharp directions count as infinitely curved): the generalisation of
:math:`K_A + K_B > 0`.

Local stiffness (:func:`local_stiffness_symbolic`, derived from that geometry). With
:math:`\mathbf{C} = \mathbf{C}_A + \mathbf{C}_B`, :math:`\mathbf{J} = [[0, -1], [1, 0]]`
and tangent blocks ``t = (x, y)``, ``r = (phi_x, phi_y)``:

.. math::
    \begin{aligned}
    \mathbf{K}_{tt} &= -F_{n0} \mathbf{C}_A \mathbf{C}^{-1} \mathbf{C}_B, \\
    \mathbf{K}_{tr} &= F_{n0} \mathbf{C}_A \mathbf{C}^{-1} \mathbf{J}, \\
    \mathbf{K}_{rt} &= F_{n0} \mathbf{J} \mathbf{C}^{-1} \mathbf{C}_B, \\
    \mathbf{K}_{rr} &= -F_{n0} \mathbf{J} \mathbf{C}^{-1} \mathbf{J}, \\
    K_{zz} &= k_n,
    \end{aligned}

and nothing else (a frictionless contact resists no twist about its normal). The contact
point moves on the finger by :math:`u = \mathbf{C}^{-1} (\mathbf{C}_B \Delta t -
\mathbf{J} \Delta\phi_t)`, the force turns with the finger's normal,
:math:`\Delta F_t = F_{n0} \mathbf{C}_A u`, and its moment about :math:`O_i` is
:math:`\Delta M_t = -F_{n0} \mathbf{J} u`. For one principal direction in the plane of
the paper this is Eq. 5 (see :func:`from_planar`).

Preload (geometric) terms. :math:`\mathbf{K}_i - \mathbf{K}_i^T` is
:math:`F_{n0} [\mathbf{n}]_\times` in both tangent/rotation blocks, and the grasp's

.. math::
    \mathbf{K}_{tot} - \mathbf{K}_{tot}^T =
    \begin{bmatrix} 0 & [\mathbf{F}]_\times \\ [\mathbf{F}]_\times & [\mathbf{M}_O]_\times
    \end{bmatrix}

with :math:`(\mathbf{F}, \mathbf{M}_O)` the net preload wrench about O: K_tot is
symmetric exactly when the preloads balance, force and moment. (In the plane the
moment part falls in the out-of-plane rotations, which is why there only the net force
shows.) Only then is K_tot the Hessian of a potential and a stiffness.

The numeric form, :func:`local_stiffness_array`, solves the same first-order contact
kinematics as a linear system in homogeneous curvatures :math:`(\sin\psi, \cos\psi)`,
:math:`\tan\psi = 1/\rho`, so that sharp (:math:`\rho = 0`) and flat
(:math:`\rho = \infty`) directions are exact, not limits of large numbers.

Units: mm, N, rad; stiffness entries [N/mm, N, N mm].
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cache

import numpy as np

from .. import _validate
from ._batch import grasps_last, jacobi_eigh, sum_leading
from .curvature import curvature_from_radius, inside_model, surface_kind
from .grasp import Grasps, _first_bad, checked_common

#: Motion (and wrench) coordinates of the 6 x 6 matrices, in order.
COORDINATES = ("x", "y", "z", "phi_x", "phi_y", "phi_z")
#: Indices of the planar coordinates (x, y, phi_z) in :data:`COORDINATES`.
PLANAR = (0, 1, 5)
_J = np.array([[0.0, -1.0], [1.0, 0.0]])


# ---------------------------------------------------------------------------------------
# The derivation (sympy, imported on first use)


@cache
def symbols() -> dict:
    """The spatial contact model's sympy symbols by name.

    ``C_A``, ``C_B``: symmetric 2 x 2 curvature tensors [1/mm] of finger and object with
    entries ``a11, a12, a22`` and ``b11, b12, b22``; ``k_n`` [N/mm]; ``F_n0`` [N].
    """
    import sympy as sp

    a11, a12, a22, b11, b12, b22 = sp.symbols("a_11 a_12 a_22 b_11 b_12 b_22", real=True)
    return {"C_A": sp.Matrix([[a11, a12], [a12, a22]]),
            "C_B": sp.Matrix([[b11, b12], [b12, b22]]),
            "k_n": sp.Symbol("k_n", positive=True), "F_n0": sp.Symbol("F_n0", positive=True)}


def _cross_matrix(v):
    import sympy as sp

    return sp.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def rotation_symbolic(rotation_vector):
    r"""A rotation matrix whose first-order part is the rotation vector (Cayley form).

    :math:`\mathbf{R} = (\mathbf{I} - [\phi/2]_\times)^{-1} (\mathbf{I} + [\phi/2]_\times)`:
    an exact rotation, rational in :math:`\phi`, with :math:`\partial\mathbf{R}/\partial\phi_k
    = [e_k]_\times` at :math:`\phi = 0`.
    """
    import sympy as sp

    half = _cross_matrix([sp.sympify(c) / 2 for c in rotation_vector])
    return (sp.eye(3) - half).inv() * (sp.eye(3) + half)


def contact_conditions_symbolic():
    r"""The exact contact conditions of two quadric surfaces, and the wrench on the object.

    Finger surface :math:`p_A(u) = (u, -\tfrac12 u^T \mathbf{C}_A u)`, fixed; object
    surface :math:`p_B(v) = (v, \tfrac12 v^T \mathbf{C}_B v)` in the object's frame, moved
    by the translation :math:`\delta` and rotation :math:`\mathbf{R}(\phi)` about
    :math:`O_i`. The contact points (u, v) are where the unit normals are opposite, and
    the overlap w is their distance along the finger's normal:

    .. math::
        \begin{aligned}
        n_A(u) + \mathbf{R} n_B(v) &= 0 \quad (x, y), \\
        \mathbf{R} p_B(v) + \delta - p_A(u) + w\, n_A(u) &= 0 .
        \end{aligned}

    The finger's force on the object is :math:`(F_{n0} + k_n w)\, n_A(u)` at
    :math:`p_A(u)`; its moment is taken about :math:`O_i`.

    Returns
    -------
    conditions : sympy.Matrix, shape (5, 1)
    unknowns : sympy.Matrix, shape (5, 1)
        :math:`(u_1, u_2, v_1, v_2, w)`.
    motion : sympy.Matrix, shape (6, 1)
        :math:`(\delta_x, \delta_y, \delta_z, \phi_x, \phi_y, \phi_z)`.
    wrench : sympy.Matrix, shape (6, 1)
        Force and moment about :math:`O_i` as functions of the unknowns [N, N mm].
    """
    import sympy as sp

    S = symbols()
    u = sp.Matrix(sp.symbols("u_1 u_2", real=True))
    v = sp.Matrix(sp.symbols("v_1 v_2", real=True))
    w = sp.Symbol("w", real=True)
    motion = sp.Matrix(sp.symbols("delta_x delta_y delta_z phi_x phi_y phi_z", real=True))
    p_A = sp.Matrix([u[0], u[1], -(u.T * S["C_A"] * u)[0] / 2])
    N_A = sp.Matrix([*(S["C_A"] * u), 1])  # outward: up, into the object
    n_A = N_A / sp.sqrt(N_A.dot(N_A))
    p_B = sp.Matrix([v[0], v[1], (v.T * S["C_B"] * v)[0] / 2])
    N_B = sp.Matrix([*(S["C_B"] * v), -1])  # outward: down, into the finger
    R = rotation_symbolic(motion[3:, 0])
    n_B = R * N_B / sp.sqrt(N_B.dot(N_B))
    position = R * p_B + motion[:3, 0] - p_A + w * n_A
    conditions = sp.Matrix([n_A[0] + n_B[0], n_A[1] + n_B[1], *position])
    force = (S["F_n0"] + S["k_n"] * w) * n_A
    wrench = sp.Matrix([*force, *p_A.cross(force)])
    return conditions, sp.Matrix([*u, *v, w]), motion, wrench


@cache
def _local_stiffness_generic():
    """Implicit differentiation of the contact conditions at rest: K = -dW/dq."""
    import sympy as sp

    conditions, unknowns, motion, wrench = contact_conditions_symbolic()
    at_rest = dict.fromkeys([*unknowns, *motion], 0)
    G_z = conditions.jacobian(unknowns).subs(at_rest)
    G_q = conditions.jacobian(motion).subs(at_rest)
    dz_dq = -G_z.LUsolve(G_q)
    dW = wrench.jacobian(unknowns).subs(at_rest) * dz_dq + wrench.jacobian(motion).subs(at_rest)
    return (-dW).applyfunc(lambda e: sp.factor(sp.simplify(e)))


def local_stiffness_symbolic(finger_curvature=None, object_curvature=None, stiffness=None,
                             preload=None):
    r"""Local tangent stiffness :math:`\mathbf{K}_i` (6 x 6) of one spatial contact.

    .. math:: \Delta W_i = -\mathbf{K}_i\, \Delta q_i

    with :math:`\Delta q_i` the object's motion at :math:`O_i` and :math:`W_i` the
    finger's wrench on it about :math:`O_i`, both in the local frame. Derived by implicit
    differentiation of :func:`contact_conditions_symbolic`.

    Parameters
    ----------
    finger_curvature, object_curvature : sympy.Matrix, shape (2, 2)  [1/mm]
        Symmetric curvature tensors in the local tangent frame, finite, with a
        positive definite sum; default: the symbols of :func:`symbols`.
    stiffness : sympy expression  [N/mm]
    preload : sympy expression  [N]

    Returns
    -------
    sympy.Matrix, shape (6, 6)  [N/mm, N, N mm]
    """
    import sympy as sp

    S = symbols()
    K = _local_stiffness_generic()
    values = {}
    for name, given in (("C_A", finger_curvature), ("C_B", object_curvature)):
        if given is not None:
            given = sp.Matrix(given)
            if given.shape != (2, 2) or sp.simplify(given - given.T) != sp.zeros(2, 2):
                raise ValueError(f"{'finger' if name == 'C_A' else 'object'}_curvature must be "
                                 f"a symmetric 2 x 2 matrix [1/mm], got {given.tolist()}")
            values |= dict(zip((S[name][0, 0], S[name][0, 1], S[name][1, 1]),
                               (given[0, 0], given[0, 1], given[1, 1]), strict=True))
    if stiffness is not None:
        values[S["k_n"]] = stiffness
    if preload is not None:
        values[S["F_n0"]] = preload
    return K.subs(values).applyfunc(sp.simplify) if values else K


# ---------------------------------------------------------------------------------------
# Numbers


def _homogeneous(radius):
    """``(sin psi, cos psi)`` with ``tan psi = 1 / radius``: exact for 0 (sharp) and inf (flat)."""
    r = np.asarray(radius, dtype=float)
    flat = np.isinf(r)
    finite = np.where(flat, 0.0, r)
    norm = np.hypot(1.0, finite)
    return np.where(flat, 0.0, 1.0 / norm), np.where(flat, 1.0, finite / norm)


def _surface_forms(radii, axis):
    """A surface's curvature in homogeneous form: ``(N, M, d, beta)``.

    With ``(a_j, b_j)`` the homogeneous curvature of principal direction j (``a/b`` the
    curvature) and ``o_j`` its projector: ``M = a_1 b_2 o_1 + a_2 b_1 o_2`` (C times
    ``beta = b_1 b_2``), ``N = a_2 b_1 o_1 + a_1 b_2 o_2`` (adj(C) times beta), and
    ``d = a_1 a_2`` (det(C) times beta): all finite, for sharp and flat directions too.
    """
    a, b = _homogeneous(radii)
    e1 = np.asarray(axis, dtype=float)
    e2 = np.stack([-e1[..., 1], e1[..., 0]], axis=-1)
    o1, o2 = e1[..., :, None] * e1[..., None, :], e2[..., :, None] * e2[..., None, :]
    a1, a2, b1, b2 = (x[..., None, None] for x in (a[..., 0], a[..., 1], b[..., 0], b[..., 1]))
    return (a2 * b1 * o1 + a1 * b2 * o2, a1 * b2 * o1 + a2 * b1 * o2, a[..., 0] * a[..., 1],
            b[..., 0] * b[..., 1])


def _closed_form(finger_radii, finger_axis, object_radii, object_axis):
    r"""``(X, den, scale)``: the kinematics of :func:`contact_kinematics_array` in closed form.

    With :math:`\mathbf{P} = (\mathbf{C}_A + \mathbf{C}_B)^{-1}` and the forms of
    :func:`_surface_forms` (adj is linear on 2 x 2 matrices, and
    :math:`\det(\mathbf{C}_A + \mathbf{C}_B) = \det\mathbf{C}_A + \det\mathbf{C}_B +
    \mathrm{tr}(\mathrm{adj}\,\mathbf{C}_A\,\mathbf{C}_B)`), every block is a ratio of
    finite terms over ``den`` (the determinant times both betas): a convex pair sums only
    non-negative terms, so a radius near 0 or near infinity costs no digits (a solve of
    the 4 x 4 system would lose them all past radii of about 1e12 mm).
    """
    N_A, M_A, d_A, beta_A = _surface_forms(finger_radii, finger_axis)
    N_B, M_B, d_B, beta_B = _surface_forms(object_radii, object_axis)
    cross = np.sum(N_A * M_B, axis=(-2, -1))  # tr(N_A M_B): both symmetric
    den = d_A * beta_B + d_B * beta_A + cross
    scale = np.abs(d_A * beta_B) + np.abs(d_B * beta_A) + np.sum(np.abs(N_A) * np.abs(M_B),
                                                                  axis=(-2, -1))
    eye = np.eye(2)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        # Divided, not multiplied by 1/den: a subnormal den has no finite reciprocal.
        den_ = den[..., None, None]
        P = (beta_B[..., None, None] * N_A + beta_A[..., None, None] * N_B) / den_
        PC_B = (N_A @ M_B + (beta_A * d_B)[..., None, None] * eye) / den_
        C_AP = (M_A @ N_B + (beta_B * d_A)[..., None, None] * eye) / den_
        C_APC_B = (d_A[..., None, None] * M_B + d_B[..., None, None] * M_A) / den_
        X = np.concatenate([np.concatenate([PC_B, -P @ _J], axis=-1),
                            np.concatenate([C_APC_B, -C_AP @ _J], axis=-1)], axis=-2)
    return X, den, scale


def contact_kinematics_array(finger_radii, finger_axis, object_radii, object_axis):
    r"""First-order motion of the contact point and the finger's normal, for arrays.

    The solution of :math:`\mathbf{C}_A u = g`, :math:`\mathbf{C}_B (u - \Delta t) = -g -
    \mathbf{J}\Delta\phi_t` (the object's point and normal moved with the object):
    :math:`u = \mathbf{P}(\mathbf{C}_B\Delta t - \mathbf{J}\Delta\phi_t)`,
    :math:`g = \mathbf{C}_A u`, with :math:`\mathbf{P} = (\mathbf{C}_A +
    \mathbf{C}_B)^{-1}`, in a closed form exact for sharp and flat directions
    (``_closed_form``). ``nan`` outside the model (a singular relative curvature).

    Parameters
    ----------
    finger_radii, object_radii : array_like, shape (..., 2)  [mm]
        Principal radii, signed; 0 sharp, ``inf`` flat.
    finger_axis, object_axis : array_like, shape (..., 2)
        Unit direction of the first radius in the local tangent frame.

    Returns
    -------
    numpy.ndarray, shape (..., 4, 4)
        Rows :math:`(u_1, u_2, g_1, g_2)` [mm, mm, 1, 1], columns
        :math:`(\Delta x, \Delta y, \Delta\phi_x, \Delta\phi_y)` [mm, mm, rad, rad].
    """
    return _inside_and_kinematics(finger_radii, finger_axis, object_radii, object_axis)[1]


def relative_compliance_array(finger_radii, finger_axis, object_radii, object_axis):
    r""":math:`(\mathbf{C}_A + \mathbf{C}_B)^{-1}` [mm], shape (..., 2, 2); 0 where sharp.

    Positive semi-definite and finite exactly when the contact is inside the model.
    """
    X = contact_kinematics_array(finger_radii, finger_axis, object_radii, object_axis)
    return X[..., 0:2, 2:4] @ _J  # u = -C^{-1} J dphi_t


_TINY_DEN = 1e4 * np.finfo(float).tiny


def _inside_and_kinematics(finger_radii, finger_axis, object_radii, object_axis):
    """``(inside, X, cancellation, det)``: inside the model, the kinematics (nan outside), the
    terms' magnitude over the determinant of the relative curvature (1 for a convex pair; large
    for a concave surface round a convex one of nearly the same curvature), and the relative
    compliance's determinant, exactly (it cancels in X's entries when one radius is huge)."""
    X, den, scale = _closed_form(finger_radii, finger_axis, object_radii, object_axis)
    beta_A = np.prod(_homogeneous(finger_radii)[1], axis=-1)
    beta_B = np.prod(_homogeneous(object_radii)[1], axis=-1)
    # Regular: the determinant is not lost to cancellation (exactly 0 for flat on flat, or
    # sharp on sharp, along a direction; near 0 only for a concave surface round a convex
    # one of almost the same curvature).
    # Regular also needs den well above the smallest normal float: below it, the blocks'
    # ratios overflow or lose their digits (radii past about 1e300 mm beside 1 mm).
    regular = (np.abs(den) > 1e-12 * scale) & (np.abs(den) > _TINY_DEN)
    X = np.where(regular[..., None, None], X, np.nan)
    cancellation = np.where(regular, scale / np.where(regular, np.abs(den), 1.0), np.inf)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        det = np.where(regular, beta_A * beta_B / np.where(regular, den, 1.0), np.nan)
    compliance = np.where(regular[..., None, None], X, 0.0)[..., 0:2, 2:4] @ _J
    trace = compliance[..., 0, 0] + compliance[..., 1, 1]
    # Positive semi-definite: both eigenvalues >= 0, so det >= 0 and trace >= 0. The sign
    # of det comes from the exact product above, never from the eigenvalues (a flat finger
    # on a face concave by -1e-8 mm in one direction has a compliance eigenvalue 1e-10 of
    # the other: a real sign, not rounding), as a product of signs, so that it survives
    # the underflow of the product itself. A sharp direction makes det exactly 0.
    det_sign = np.sign(beta_A) * np.sign(beta_B) * np.sign(den)
    psd = regular & (det_sign >= 0) & (trace >= 0)
    return regular & psd, X, cancellation, det


def _pair_words(ra: float, rb: float) -> str | None:
    """Why a finger radius and an object radius along one direction cannot roll (or None)."""
    ka, kb = (float(v) for v in curvature_from_radius([ra, rb]))
    if inside_model(ka, kb):
        return None
    kinds = {str(k) for k in surface_kind([ra, rb])}
    if kinds == {"sharp"}:
        return "sharp on sharp"
    if kinds == {"flat"}:
        return "flat on flat"
    if "flat" in kinds:
        return "a flat surface on a concave one"
    return "a convex surface in a tighter (or as tight) concave one"


def why_outside_spatial(finger_radii, finger_axis, object_radii, object_axis) -> str:
    """Why one spatial contact is outside the model, in words.

    Parameters
    ----------
    finger_radii, object_radii : array_like, shape (2,)  [mm]
    finger_axis, object_axis : array_like, shape (2,)
        Unit first principal directions in the contact's tangent plane.
    """
    ra, rb = np.asarray(finger_radii, dtype=float), np.asarray(object_radii, dtype=float)
    cosine = abs(float(np.dot(finger_axis, object_axis)))
    if ra[0] == ra[1] or rb[0] == rb[1] or cosine > 1 - 1e-12 or cosine < 1e-12:
        # The principal directions are shared: the relative curvature is diagonal in them.
        pairs = (((ra[0], rb[0]), (ra[1], rb[1])) if cosine >= 0.5 or ra[0] == ra[1]
                 or rb[0] == rb[1] else ((ra[0], rb[1]), (ra[1], rb[0])))
        words = [(w, a, b) for a, b in pairs if (w := _pair_words(a, b))]
        if words:
            what, a, b = words[0]
            where = "in every direction" if len(words) == 2 and words[0][0] == words[1][0] \
                else "along one principal direction"
            return (f"{what} {where} (finger radius {a:g}, object radius {b:g} mm there), "
                    "which is outside the model: the relative curvature must be positive in "
                    "every direction")
        return ("the contact's kinematics is singular to rounding: a radius about 1e300 times "
                "the others or more, past what float64 resolves (write inf for flat)")
    return ("the relative curvature of finger and object is not positive definite, which is "
            "outside the model")


def inside_model_array(finger_radii, finger_axis, object_radii, object_axis) -> np.ndarray:
    r"""Which contacts are inside the model, shape (...): no error for those that are not.

    Inside: the system of :func:`contact_kinematics_array` is regular and the relative
    compliance :math:`(\mathbf{C}_A + \mathbf{C}_B)^{-1}` positive semi-definite.

    Parameters
    ----------
    finger_radii, object_radii : array_like, shape (..., 2)  [mm]
    finger_axis, object_axis : array_like, shape (..., 2)
        As in :func:`contact_kinematics_array` (local tangent frame).
    """
    return _inside_and_kinematics(finger_radii, finger_axis, object_radii, object_axis)[0]


def local_stiffness_array(finger_radii, finger_axis, object_radii, object_axis, stiffness,
                          preload) -> np.ndarray:
    r"""Numeric :math:`\mathbf{K}_i` (6 x 6) for arrays of contacts (no validation).

    Parameters
    ----------
    finger_radii, object_radii : array_like, shape S + (2,)  [mm]
    finger_axis, object_axis : array_like, shape S + (2,)
        As in :func:`contact_kinematics_array`.
    stiffness : array_like, shape S  [N/mm]
        ``inf`` puts ``inf`` in entry (2, 2); pass 0 to leave a rigid contact's out.
    preload : array_like, shape S  [N]

    Returns
    -------
    numpy.ndarray, shape S + (6, 6)  [N/mm, N, N mm], local frame, order :data:`COORDINATES`
    """
    X = contact_kinematics_array(finger_radii, finger_axis, object_radii, object_axis)
    return stiffness_from_kinematics(X, stiffness, preload)


def stiffness_from_kinematics(X, stiffness, preload) -> np.ndarray:
    """:func:`local_stiffness_array` from the solved kinematics X (..., 4, 4)."""
    k = np.asarray(stiffness, dtype=float)
    f = np.asarray(preload, dtype=float)
    shape = np.broadcast_shapes(X.shape[:-2], k.shape, f.shape)
    X = np.broadcast_to(X, shape + (4, 4))
    f = np.broadcast_to(f, shape)[..., None]
    moment = _J @ X[..., 0:2, :]
    K = np.zeros(shape + (6, 6))
    # A rolling term past the largest float is inf: the constraint it tends to (the
    # verdict takes it out as such, graspnb.model.definiteness._split_spatial).
    with np.errstate(over="ignore"):
        for column, q in enumerate((0, 1, 3, 4)):  # dx, dy, dphi_x, dphi_y
            K[..., 0:2, q] = -f * X[..., 2:4, column]  # dF_t = F_n0 g
            K[..., 3:5, q] = f * moment[..., column]  # dM_t = -F_n0 J u
    K[..., 2, 2] = np.broadcast_to(k, shape)
    return K


# ---------------------------------------------------------------------------------------
# Frames and assembly


def tangent_frame(direction) -> np.ndarray:
    r"""Local frames :math:`[x_i, y_i, z_i]` (columns) with :math:`z_i` the unit normal.

    :math:`x_i` is the coordinate axis least aligned with the normal, made
    perpendicular to it; :math:`y_i = z_i \times x_i`. K_tot does not depend on this
    choice (a test turns the tangents).

    Parameters
    ----------
    direction : array_like, shape (..., 3)
        Unit normals (the finger's force directions).

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
    """
    n = np.asarray(direction, dtype=float)
    pick = np.argmin(np.abs(n), axis=-1)
    e = np.eye(3)[pick]
    x = e - np.sum(e * n, axis=-1, keepdims=True) * n
    x = x / np.linalg.norm(x, axis=-1, keepdims=True)
    return np.stack([x, np.cross(n, x), n], axis=-1)


def _cross_array(p):
    zero = np.zeros(p.shape[:-1])
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    return np.stack([np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1),
                     np.stack([-y, x, zero], -1)], -2)


def transformation_array(position, frame) -> np.ndarray:
    r"""Spatial :math:`\mathbf{T}_i` (6 x 6): motion about O to motion at :math:`O_i`.

    .. math::
        \mathbf{T}_i = \begin{bmatrix} \mathbf{R}_i^T & -\mathbf{R}_i^T [p_i]_\times \\
        0 & \mathbf{R}_i^T \end{bmatrix}

    (:math:`\Delta t_i = \mathbf{R}_i^T (\Delta t + \Delta\phi \times p_i)`,
    :math:`\Delta\phi_i = \mathbf{R}_i^T \Delta\phi`); the spatial form of Eq. 7.

    Parameters
    ----------
    position : array_like, shape (..., 3)  [mm]
    frame : array_like, shape (..., 3, 3)
        Columns :math:`x_i, y_i, z_i` in frame O (:func:`tangent_frame`).
    """
    p = np.asarray(position, dtype=float)
    RT = np.swapaxes(np.asarray(frame, dtype=float), -1, -2)
    T = np.zeros(RT.shape[:-2] + (6, 6))
    T[..., :3, :3] = RT
    T[..., :3, 3:] = -RT @ _cross_array(p)
    T[..., 3:, 3:] = RT
    return T


#: A turn about a line through every contact moves none of them; its unit is this
#: fraction of L (times the angle) instead.
DEGENERATE_TURN = 1e-2


def turn_scale(arms, length):
    r"""``J^{-1/2}`` with J the contacts' second moment, and a bound on its entries.

    A motion ``(t, phi)`` about the centroid moves the contacts by
    :math:`|t|^2 + \phi^T \mathbf{J} \phi` in mean square,
    :math:`\mathbf{J} = \overline{|a|^2 \mathbf{I} - a a^T}` over the arms a: the
    coordinates ``(t, J^{1/2} phi)`` have the RMS contact motion as their norm.

    Parameters
    ----------
    arms : numpy.ndarray, shape (m, n, 3)  [mm]
        Contact points relative to their centroid.
    length : numpy.ndarray, shape (m,)  [mm]
        Their RMS distance from it.

    Returns
    -------
    turn : numpy.ndarray, shape (m, 3, 3)  [1/mm]
    bound : numpy.ndarray, shape (m,)  [1/mm]
        The largest entry's bound, ``1 / sqrt(smallest eigenvalue of J)``.
    """
    turn, bound = _turn_scale(np.ascontiguousarray(grasps_last(arms).transpose(1, 0, 2)),
                              length)
    return turn.transpose(2, 0, 1), bound


def _turn_scale(arms, length):
    """:func:`turn_scale` of arms (3, n, m), the matrix axes first: turn (3, 3, m)."""
    n = arms.shape[1]
    mean = sum_leading(arms[0] ** 2 + arms[1] ** 2 + arms[2] ** 2) / n
    J = np.empty((3, 3, arms.shape[2]))
    for i in range(3):
        for k in range(i, 3):
            J[i, k] = J[k, i] = (mean if i == k else 0.0) - sum_leading(arms[i] * arms[k]) / n
    j, U = jacobi_eigh(J)
    j = np.maximum(j, (DEGENERATE_TURN * length) ** 2)
    turn = np.einsum("ikm,km,jkm->ijm", U, 1.0 / np.sqrt(j), U)
    return turn, 1.0 / np.sqrt(j[0])


def _local_axis(axis, frame):
    """A 3-D principal direction as a unit 2-vector in the tangent frame."""
    a = np.einsum("...k,...kj->...j", axis, frame[..., :, :2])
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


@dataclass(frozen=True, eq=False)
class SpatialGraspArray(Grasps):
    """Many spatial grasps with the same number of contacts; fields indexed ``[grasp, contact]``.

    Parameters
    ----------
    position : array_like, shape (m, n, 3)  [mm]
        Contact points in frame O.
    direction : array_like, shape (m, n, 3)
        Directions of the fingers' forces on the object (inward normals); normalised.
    finger_radii, object_radii : array_like, shape (m, n, 2)  [mm]
        Principal radii of finger and object at the contact: signed (concave
        negative), 0 sharp, ``inf`` flat.
    finger_axis, object_axis : array_like, shape (m, n, 3), optional
        Direction of the first radius's principal axis; its part in the tangent plane
        is used. Default: the local :math:`x_i` of :func:`tangent_frame` (needed only
        where the two radii differ).
    stiffness : array_like, shape (m, n)  [N/mm]
        :math:`k_n \\ge 0`, ``inf`` for a rigid contact.
    preload : array_like, shape (m, n)  [N]
        :math:`F_{n0} \\ge 0`, finite.
    equilibrium_tolerance : float
        Relative tolerance of :meth:`graspnb.model.grasp.Grasps.in_equilibrium`.
    """

    position: np.ndarray
    direction: np.ndarray
    finger_radii: np.ndarray
    object_radii: np.ndarray
    stiffness: np.ndarray
    preload: np.ndarray
    finger_axis: np.ndarray | None = None
    object_axis: np.ndarray | None = None
    equilibrium_tolerance: float = 1e-9

    dimension = 3
    coordinates = COORDINATES
    motion_text = "(dx, dy, dz, phi_x, phi_y, phi_z)"
    normal_axis = 2
    _field_names = ("position", "direction", "finger_radii", "object_radii", "stiffness",
                    "preload", "finger_axis", "object_axis")

    def __post_init__(self):
        from .curvature import checked_radii

        position = _validate.real_array(self.position, "position", allow_nan=True)
        if position.ndim != 3 or position.shape[-1] != 3 or 0 in position.shape[:2]:
            raise ValueError("position must have shape (m, n, 3) with m, n >= 1, got "
                             f"{position.shape}")
        shape = position.shape[:2]
        direction = _validate.real_array(self.direction, "direction", shape + (3,),
                                         allow_nan=True)
        k = _validate.real_array(self.stiffness, "stiffness", shape, allow_nan=True)
        f = _validate.real_array(self.preload, "preload", shape, allow_nan=True)
        position, direction, k, f = checked_common(position, direction, k, f)
        fields = {"position": position, "direction": direction}
        for name in ("finger_axis", "object_axis"):
            value = getattr(self, name)
            if value is None:
                continue
            v = _validate.real_array(value, name, shape + (3,), allow_nan=True)
            if not np.all(np.isfinite(v)):
                raise ValueError(f"{name}{list(_first_bad(~np.isfinite(v).all(-1)))} must be "
                                 "3 finite numbers")
            big = np.max(np.abs(v), axis=-1, keepdims=True)
            if not np.all(big > 0):
                raise ValueError(f"{name}{list(_first_bad(~(big[..., 0] > 0)))} must be a "
                                 "non-zero vector")
            v = v / big
            fields[name] = v / np.linalg.norm(v, axis=-1, keepdims=True)
        frame = tangent_frame(fields["direction"])
        for name in ("finger_radii", "object_radii"):
            r = checked_radii(getattr(self, name), name)
            if r.shape != shape + (2,):
                raise ValueError(f"{name} must have shape {shape + (2,)}, got {r.shape}")
            fields[name] = r
            axis_name = name.replace("radii", "axis")
            if axis_name in fields:
                v = fields[axis_name]
                tangential = np.linalg.norm(
                    v - np.sum(v * fields["direction"], -1, keepdims=True) * fields["direction"],
                    axis=-1)
                bad = (tangential < 1e-6) & (r[..., 0] != r[..., 1])
                if bad.any():
                    raise ValueError(f"{axis_name}{list(_first_bad(bad))} must not be parallel "
                                     "to the contact normal (it is a direction in the tangent "
                                     "plane)")
                # Equal radii: any tangent is principal, so a parallel one is replaced.
                fields[axis_name] = np.where((tangential < 1e-6)[..., None], frame[..., :, 0], v)
            else:
                fields[axis_name] = frame[..., :, 0]
        fields |= {"stiffness": k, "preload": f}
        tolerance = _validate.real(self.equilibrium_tolerance, "equilibrium_tolerance",
                                   minimum=0.0)
        for name, array in fields.items():
            array.setflags(write=False)
            object.__setattr__(self, name, array)
        object.__setattr__(self, "equilibrium_tolerance", tolerance)
        object.__setattr__(self, "_frames", frame)
        self._check_pairs()

    def _check_pairs(self):
        """Every contact inside the model (:func:`inside_model_array`)."""
        regular, X, cancellation, det = _inside_and_kinematics(*self.local_geometry())
        if not regular.all():
            i = _first_bad(~regular)
            raise ValueError(
                f"contact {list(i)} is outside the model: finger_radii "
                f"{self.finger_radii[i].tolist()} and object_radii "
                f"{self.object_radii[i].tolist()} mm must have a positive definite relative "
                "curvature (not flat on flat, not sharp on sharp in one direction, no concave "
                "surface round a tighter convex one), and no radius about 1e300 times the "
                "others or more (past float64)")
        X.setflags(write=False)
        object.__setattr__(self, "_kinematics", X)
        object.__setattr__(self, "_cancellation", cancellation)
        object.__setattr__(self, "_compliance_det", det)

    def kinematics(self) -> np.ndarray:
        """:func:`contact_kinematics_array` of every contact, shape (m, n, 4, 4) (computed once)."""
        return self._kinematics

    def cancellation(self) -> np.ndarray:
        """Shape (m, n): how much the relative curvature's determinant cancels (1: none).

        The magnitude of the terms summed into it over its value: the factor by which a
        concave surface round a convex one of nearly its curvature loses digits.
        """
        return self._cancellation

    def relative_compliance_det(self) -> np.ndarray:
        """Shape (m, n): det of :meth:`relative_compliance` [mm^2], without cancellation."""
        return self._compliance_det

    def relative_compliance(self) -> np.ndarray:
        """:func:`relative_compliance_array` of every contact, shape (m, n, 2, 2) [mm]."""
        return self._kinematics[..., 0:2, 2:4] @ _J

    def local_geometry(self):
        """``(finger_radii, finger_axis, object_radii, object_axis)``, axes in the local frames.

        The arguments of :func:`local_stiffness_array`, :func:`contact_kinematics_array` and
        :func:`inside_model_array`.
        """
        frame = self.frames()
        return (self.finger_radii, _local_axis(self.finger_axis, frame), self.object_radii,
                _local_axis(self.object_axis, frame))

    def _local_axes(self, j):
        _, finger_axis, _, object_axis = self.local_geometry()
        return finger_axis[0, j], object_axis[0, j]

    def radii_inside(self, contact: int, finger_radii, object_radii) -> np.ndarray:
        """Which principal radii [mm], shape (m, 2) each (along the contact's principal
        directions), put contact ``contact`` inside the model, shape (m,)."""
        fa, oa = self._local_axes(int(contact))
        f, o = np.asarray(finger_radii, dtype=float), np.asarray(object_radii, dtype=float)
        bad = np.isnan(f).any(axis=-1) | np.isnan(o).any(axis=-1)
        f, o = np.where(np.isnan(f), 1.0, f), np.where(np.isnan(o), 1.0, o)
        return inside_model_array(f, fa, o, oa) & ~bad

    def why_radii_outside(self, contact: int, finger_radii, object_radii) -> str:
        """Why one contact's principal radii (shape (2,) each) are outside the model."""
        fa, oa = self._local_axes(int(contact))
        return why_outside_spatial(finger_radii, fa, object_radii, oa)

    def _set_radii(self, fields, j, finger, obj):
        fields["finger_radii"][:, j], fields["object_radii"][:, j] = finger, obj

    def replace(self, **fields) -> SpatialGraspArray:
        """A copy with some fields replaced (validated again)."""
        shape = self.position.shape[:2]
        for name in ("stiffness", "preload"):
            if name in fields:
                fields[name] = np.broadcast_to(np.asarray(fields[name], dtype=float), shape)
        return dataclasses.replace(self, **fields)

    def frames(self) -> np.ndarray:
        """Local frames, shape (m, n, 3, 3) (:func:`tangent_frame`)."""
        return self._frames

    def transformations(self) -> np.ndarray:
        """:math:`\\mathbf{T}_i` (:func:`transformation_array`), shape (m, n, 6, 6)."""
        return transformation_array(self.position, self.frames())

    def local_stiffnesses(self, rigid_as_zero: bool = False) -> np.ndarray:
        """:math:`\\mathbf{K}_i` in the local frames, shape (m, n, 6, 6)."""
        k = np.where(self.rigid, 0.0, self.stiffness) if rigid_as_zero else self.stiffness
        return stiffness_from_kinematics(self._kinematics, k, self.preload)

    def _verdict_frame(self):
        """``(centroid, length, T, T_bar, turn)`` of the verdict (see
        :func:`graspnb.model.definiteness.verdict_terms`): T about the centroid in the
        coordinates ``(dt, J^(1/2) dphi)`` (:func:`turn_scale`), shape (6, 6, n, m), and a
        bound on its entries that holds in every frame (``|R| <= 1`` entrywise)."""
        centroid, length = self.reference()
        arms = np.ascontiguousarray(grasps_last(self.position - centroid[:, None]).transpose(
            1, 0, 2))  # (3, n, m)
        turn, bound = _turn_scale(arms, length)
        T = _scaled_transformations(arms, self.frames(), turn)
        T_bar = np.abs(T)
        T_bar[:3, :3] = 1.0
        T_bar[3:, 3:] = bound
        return centroid, length, T, T_bar, turn

    def contact_terms(self, active=None) -> tuple[np.ndarray, np.ndarray]:
        r"""Each contact's local stiffness split into its spring and the preload-driven rest.

        :math:`\mathbf{K}_i = k_n e_z e_z^T + \mathbf{G}_i` (the frictionless contact's only
        spring is the normal one), as :meth:`graspnb.model.grasp.GraspArray.contact_terms`.

        Parameters
        ----------
        active : array_like of bool, shape (m, n), optional
            Contacts to keep; the others contribute nothing.

        Returns
        -------
        G : numpy.ndarray, shape (m, n, 6, 6)  [N/mm, N, N mm]
        springs : numpy.ndarray, shape (m, n, 6)  [N/mm]
            Along the local axes (only z, the normal, is nonzero); ``inf`` for a constraint.
        """
        active = np.ones(self.preload.shape, dtype=bool) if active is None else np.asarray(
            active)
        G = stiffness_from_kinematics(self.kinematics(), 0.0, np.where(active, self.preload,
                                                                        0.0))
        springs = np.zeros(self.preload.shape + (6,))
        springs[..., 2] = np.where(active, self.stiffness, 0.0)
        return G, springs

    def _verdict_springs(self, T, active):
        """``(G_local, b, k, rows)``: the preload-driven local terms (:math:`k_n = 0`;
        6, 6, n, m), each contact's normal spring as a row (n, 6, m) in the coordinates of
        T with its stiffness (n, m), and their number n."""
        preload = self.preload if active is None else np.where(active, self.preload, 0.0)
        k = self.stiffness if active is None else np.where(active, self.stiffness, 0.0)
        return (_preload_terms(self.kinematics(), preload), np.ascontiguousarray(
            T[2].transpose(1, 0, 2)), np.ascontiguousarray(k.T), self.n_contacts)


def _scaled_transformations(arms, frame, turn) -> np.ndarray:
    """:func:`transformation_array` of the arms (3, n, m) with its rotation columns times
    ``turn`` (3, 3, m), the matrix axes first: shape (6, 6, n, m)."""
    RT = np.ascontiguousarray(grasps_last(frame).transpose(2, 1, 0, 3))  # R^T, (3, 3, n, m)
    T = np.zeros((6, 6, *arms.shape[1:]))
    T[:3, :3] = RT
    x, y, z = arms
    for i in range(3):
        # -R^T [p]x, row by row: -(row of R^T)^T [p]x = -(row x p)^T = (p x row)^T.
        r = RT[i]
        arm = (y * r[2] - z * r[1], z * r[0] - x * r[2], x * r[1] - y * r[0])
        for j in range(3):
            T[i, 3 + j] = arm[0] * turn[0, j] + arm[1] * turn[1, j] + arm[2] * turn[2, j]
            T[3 + i, 3 + j] = r[0] * turn[0, j] + r[1] * turn[1, j] + r[2] * turn[2, j]
    return T


def _preload_terms(X, preload) -> np.ndarray:
    """:func:`stiffness_from_kinematics` with k = 0, the matrix axes first (6, 6, n, m)."""
    Xt = grasps_last(X).transpose(1, 2, 0, 3)  # (4, 4, n, m)
    f = grasps_last(preload)
    K = np.zeros((6, 6, *f.shape))
    with np.errstate(over="ignore"):
        for column, q in enumerate((0, 1, 3, 4)):
            K[0:2, q] = -f * Xt[2:4, column]
            K[3, q] = f * -Xt[1, column]
            K[4, q] = f * Xt[0, column]
    return K


def from_planar(grasps, finger_out_of_plane_radius=0.0, object_out_of_plane_radius=np.inf,
                ) -> SpatialGraspArray:
    r"""Planar grasps embedded in space: contacts in the plane z = 0, normals in it.

    In the plane each surface keeps its planar radius along the in-plane tangent; out of
    the plane it has the radius given here. By default the finger is a thin plate
    (sharp across the plane, radius 0) and the object a prism (flat across it, ``inf``),
    which is inside the model for every planar contact. The planar block
    ``K_tot[PLANAR][:, PLANAR]`` is Eq. 6 exactly for *any* out-of-plane radii with a
    positive out-of-plane relative curvature: one principal axis of each surface lies
    in the plane, so the relative curvature is diagonal and the planar motions
    (:math:`\Delta x_i`, :math:`\Delta z_i`, the turn about the plane's normal) do not
    couple to the others.

    Parameters
    ----------
    grasps : graspnb.Grasp or graspnb.GraspArray
    finger_out_of_plane_radius, object_out_of_plane_radius : array_like  [mm]
        Broadcast to (m, n).
    """
    from .curvature import radius_from_curvature
    from .grasp import Grasp

    array = grasps.as_array() if isinstance(grasps, Grasp) else grasps
    shape = array.preload.shape
    zero = np.zeros(shape + (1,))
    position = np.concatenate([array.position, zero], axis=-1)
    direction = np.concatenate([array.direction, zero], axis=-1)
    tangent = np.stack([array.direction[..., 1], -array.direction[..., 0],
                        np.zeros(shape)], axis=-1)
    out_f = np.broadcast_to(np.asarray(finger_out_of_plane_radius, dtype=float), shape)
    out_o = np.broadcast_to(np.asarray(object_out_of_plane_radius, dtype=float), shape)
    finger = np.stack([radius_from_curvature(array.finger_curvature), out_f], axis=-1)
    obj = np.stack([radius_from_curvature(array.object_curvature), out_o], axis=-1)
    return SpatialGraspArray(position, direction, finger, obj, array.stiffness, array.preload,
                             tangent, tangent, array.equilibrium_tolerance)
