r"""Howard–Kumar contact model of one frictionless contact (paper Eqs. 1–5).

The derivations are functions that return sympy objects; the numeric local
stiffness is made from them by ``lambdify`` in one place,
:func:`local_stiffness`.

Conventions (paper Fig. 2). The local frame :math:`O_i` is fixed to the finger
at the contact point; its :math:`y_i` axis is the finger's surface normal, the
direction in which the finger pushes the object. :math:`K_A` and :math:`K_B`
are the signed curvatures [1/mm] of finger and object (positive convex,
negative concave, ``oo`` for a sharp point). Units throughout: mm, N, rad.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from .. import _validate
from . import _numeric_forms
from .curvature import check_pair

#: Names of the sympy symbols of the contact model, shared by the derivations and the
#: tests: ``from graspnb.model.contact import K_A`` makes them (and imports sympy) on first
#: use, so the numeric code never loads sympy.
SYMBOLS = ("K_A", "K_B", "k_n", "F_n0", "du_A", "du_B", "dw", "dx_i", "dy_i", "dtheta_i")
TIP_NAMES = {"p": "pointed", "f": "flat"}


@cache
def symbols() -> dict:
    """The contact model's sympy symbols by name (:data:`SYMBOLS`), and ``TIP_CURVATURES``."""
    import sympy as sp

    out = dict(zip(("K_A", "K_B"), sp.symbols("K_A K_B", real=True), strict=True))
    out |= dict(zip(("k_n", "F_n0"), sp.symbols("k_n F_n0", positive=True), strict=True))
    out |= dict(zip(("du_A", "du_B", "dw"),
                    sp.symbols("Delta_u_A Delta_u_B Delta_w", real=True), strict=True))
    out |= dict(zip(("dx_i", "dy_i", "dtheta_i"),
                    sp.symbols("Delta_x_i Delta_y_i Delta_theta_i", real=True), strict=True))
    # Limit curvatures (K_A, K_B) of the two finger tips of paper Fig. 4.
    out["TIP_CURVATURES"] = {"p": (sp.oo, sp.Integer(0)), "f": (sp.Integer(0), sp.oo)}
    # Finite curvatures in the numeric form: K = s * (a, b), s > 0 (see codegen).
    out["_scale"] = sp.Symbol("s", positive=True)
    out["_a"], out["_b"] = sp.symbols("a b", real=True)
    return out


def __getattr__(name):
    if name in SYMBOLS or name in ("TIP_CURVATURES", "_scale", "_a", "_b"):
        return symbols()[name]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _or(value, name):
    return symbols()[name] if value is None else value


def normal_force(preload=None, stiffness=None, indentation=None):
    r"""Contact force magnitude, paper Eq. 1.

    .. math:: F_n = F_{n0} + k_n \Delta w

    Parameters
    ----------
    preload : sympy expression  [N]
    stiffness : sympy expression  [N/mm]
    indentation : sympy expression  [mm]
        Rigid-body penetration :math:`\Delta w` of the object into the finger.
        Each defaults to its symbol (:func:`symbols`).
    """
    return _or(preload, "F_n0") + _or(stiffness, "k_n") * _or(indentation, "dw")


def contact_wrench_exact(curvature=None, arc=None, indentation=None):
    r"""Force and moment on the object at :math:`O_i` after the contact point moved.

    Derived from the finger's geometry, not typed in: the contact point slides
    an arc :math:`\Delta u_A` along a finger circle of curvature :math:`K_A`;
    the force has magnitude Eq. 1 and acts along the finger's normal there.
    The moment is taken about the fixed point :math:`O_i`. The arguments default
    to the symbols :math:`K_A, \Delta u_A, \Delta w`.

    Returns
    -------
    sympy.Matrix, shape (3, 1)
        :math:`(F_{x_i}, F_{y_i}, M_{O_i})` in the local frame [N, N, N mm].
    """
    import sympy as sp

    curvature, arc = _or(curvature, "K_A"), _or(arc, "du_A")
    u = sp.Symbol("u", real=True)
    # Finger surface through O_i, tangent to x_i; written with the curvature so
    # that K_A = 0 (a flat finger) is the ordinary limit.
    point = sp.Matrix([sp.sin(curvature * u) / curvature,
                       (sp.cos(curvature * u) - 1) / curvature])
    tangent = point.diff(u)
    normal = sp.Matrix([-tangent[1], tangent[0]])  # tangent turned +90 deg
    force = normal_force(indentation=indentation) * normal
    moment = point[0] * force[1] - point[1] * force[0]
    wrench = sp.Matrix([force[0], force[1], moment]).subs(u, arc)
    return wrench.applyfunc(sp.simplify)


def contact_wrench_variation(curvature=None):
    r"""First-order change of the contact wrench, paper Eq. 2.

    .. math::
        \Delta F_{x_i} \approx F_{n0} K_A \Delta u_A, \quad
        \Delta F_{y_i} \approx k_n \Delta w, \\
        \Delta M_{O_i} \approx F_{n0} \Delta u_A

    Obtained as the Taylor expansion of :func:`contact_wrench_exact` to first
    order in :math:`(\Delta u_A, \Delta w)`.

    Returns
    -------
    sympy.Matrix, shape (3, 1)
    """
    import sympy as sp

    S = symbols()
    du_A, dw = S["du_A"], S["dw"]
    exact = contact_wrench_exact(curvature)
    at_rest = {du_A: 0, dw: 0}
    first_order = exact.subs(at_rest) - sp.Matrix([0, S["F_n0"], 0])
    for var in (du_A, dw):
        first_order += exact.diff(var).subs(at_rest) * var
    return first_order.applyfunc(sp.simplify)


def surface_kinematics():
    r"""Surface parameters from the object's motion, paper Eq. 3.

    Derived from two touching circles (Fig. 3): the finger circle is fixed,
    the object circle moves with the object by :math:`(\Delta x_i, \Delta y_i)`
    and rotates by :math:`\Delta\theta_i` about :math:`O_i`. The contact points
    lie on the line of centres; :math:`u_A`, :math:`u_B` are their arc
    positions on finger and object (``u_B`` runs along the object's own surface
    frame, whose tangent is :math:`-x_i`), and :math:`w` is the overlap. A
    pure slip is the :math:`\Delta x_i` column, a pure roll the
    :math:`\Delta\theta_i` column.

    Returns
    -------
    sympy.Matrix, shape (3, 3)
        :math:`S`, which maps the motion :math:`(\Delta x_i, \Delta y_i, \Delta\theta_i)` to
        :math:`(\Delta u_A, \Delta u_B, \Delta w)`.
    """
    import sympy as sp

    names = symbols()
    dx_i, dy_i, dtheta_i = names["dx_i"], names["dy_i"], names["dtheta_i"]
    ka, kb = sp.symbols("k_a k_b", positive=True)  # generic convex case
    ra, rb = 1 / ka, 1 / kb

    def rot(angle):
        return sp.Matrix([[sp.cos(angle), -sp.sin(angle)], [sp.sin(angle), sp.cos(angle)]])

    centre_a = sp.Matrix([0, -ra])
    centre_b = sp.Matrix([dx_i, dy_i]) + rot(dtheta_i) * sp.Matrix([0, rb])
    gap = centre_b - centre_a
    distance = sp.sqrt(gap.dot(gap))
    e = gap / distance
    u_a = ra * sp.atan2(e[0], e[1])
    e_body = rot(-dtheta_i) * (-e)
    u_b = -rb * sp.atan2(e_body[0], -e_body[1])
    w = ra + rb - distance
    motion = (dx_i, dy_i, dtheta_i)
    at_rest = dict.fromkeys(motion, 0)
    S = sp.Matrix([[f.diff(v).subs(at_rest) for v in motion] for f in (u_a, u_b, w)])
    # The result is rational in the curvatures and holds for any signs with
    # K_A + K_B > 0 (and, as a limit, for zero or infinite curvature).
    return S.applyfunc(sp.simplify).subs({ka: names["K_A"], kb: names["K_B"]})


@cache
def _local_stiffness_generic():
    """Eq. 4: substitute Eq. 3 into Eq. 2 and read off -dF/dq."""
    names = symbols()
    S = surface_kinematics()
    dF = contact_wrench_variation().subs({names["du_A"]: (S[0, :] * _motion())[0],
                                          names["dw"]: (S[2, :] * _motion())[0]})
    return (-dF.jacobian(_motion())).applyfunc(lambda e: e.simplify())


def _motion():
    import sympy as sp

    names = symbols()
    return sp.Matrix([names["dx_i"], names["dy_i"], names["dtheta_i"]])


def local_stiffness_symbolic(finger_curvature=None, object_curvature=None,
                             stiffness=None, preload=None):
    r"""Local tangent stiffness :math:`\mathbf{K}_i` of one contact, paper Eqs. 4–5.

    .. math::
        \begin{pmatrix}\Delta F_{x_i}\\ \Delta F_{y_i}\\ \Delta M_{O_i}\end{pmatrix}
        = -\mathbf{K}_i
        \begin{pmatrix}\Delta x_i\\ \Delta y_i\\ \Delta\theta_i\end{pmatrix}

    Derived from Eqs. 2 and 3. An infinite curvature (``sympy.oo``) is taken
    as an exact limit, so a pointed tip (``K_A = oo, K_B = 0``) and a flat tip
    (``K_A = 0, K_B = oo``) give exact matrices.

    Parameters
    ----------
    finger_curvature, object_curvature : sympy expression or ``sympy.oo``  [1/mm]
    stiffness : sympy expression  [N/mm]
    preload : sympy expression  [N]
        Each defaults to its symbol (:func:`symbols`).

    Returns
    -------
    sympy.Matrix, shape (3, 3)  [N/mm, N, N mm]
    """
    import sympy as sp

    names = symbols()
    K_A, K_B = names["K_A"], names["K_B"]
    K = _local_stiffness_generic()
    ka = sp.sympify(_or(finger_curvature, "K_A"))
    kb = sp.sympify(_or(object_curvature, "K_B"))
    if ka is sp.oo and kb is sp.oo:
        raise ValueError("finger_curvature and object_curvature cannot both be infinite "
                         "(a point on a point has no contact normal)")
    # Take the limit of an infinite curvature first, then substitute the other.
    for sym, value in ((K_A, ka), (K_B, kb)):
        if value is sp.oo:
            K = K.applyfunc(lambda e, s=sym: sp.limit(e, s, sp.oo))
    finite = {s: v for s, v in ((K_A, ka), (K_B, kb)) if v is not sp.oo}
    if all(v.is_number for v in finite.values()) and len(finite) == 2:
        total = ka + kb
        if not total > 0:
            raise ValueError("finger_curvature + object_curvature must be > 0 "
                             f"(the contact must be able to roll), got {total}")
    K = K.subs(finite).subs({names["k_n"]: _or(stiffness, "k_n"),
                             names["F_n0"]: _or(preload, "F_n0")})
    return K.applyfunc(sp.simplify)


def tip_stiffness_symbolic(tip: str, stiffness=None, preload=None):
    """:math:`\\mathbf{K}_i` of a pointed (``'p'``) or flat (``'f'``) finger tip."""
    if tip not in TIP_NAMES:
        raise ValueError(f"tip must be 'p' (pointed) or 'f' (flat), got {tip!r}")
    return local_stiffness_symbolic(*symbols()["TIP_CURVATURES"][tip], stiffness, preload)


def _entrywise(entries, shape=(3, 3)):
    """Wrap a generated function of matrix entries so that it broadcasts over arrays.

    The wrapped function returns shape ``S + shape`` (S the broadcast shape of its
    arguments), or ``shape + S`` with ``first=True`` (the matrix axes first, the layout of
    :mod:`graspnb.model.definiteness`); constant entries are filled, not broadcast.
    """
    size = shape[0] * shape[1]

    def evaluate(*values, first: bool = False):
        terms = entries(*values)
        batch = np.broadcast_shapes(*(np.shape(v) for v in (*values, *terms)))
        if first:
            out = np.empty((size, *batch))
            for index, term in enumerate(terms):
                out[index] = term
            return out.reshape(*shape, *batch)
        out = np.empty((*batch, size))
        for index, term in enumerate(terms):
            out[..., index] = term
        return out.reshape(*batch, *shape)

    return evaluate


def local_stiffness_array(finger_curvature, object_curvature, stiffness, preload,
                          first: bool = False) -> np.ndarray:
    r"""Numeric :math:`\mathbf{K}_i` of Eq. 5 for arrays of contacts (no validation).

    Parameters
    ----------
    finger_curvature, object_curvature : array_like  [1/mm]
        Signed; ``inf`` for a sharp point (not both), ``K_A + K_B > 0``.
    stiffness : array_like  [N/mm]
        ``inf`` puts ``inf`` in entry (1, 1); pass 0 to leave a rigid contact's out.
    preload : array_like  [N]
        All four broadcast to one shape ``S``.
    first : bool
        Return the matrix axes first, shape ``(3, 3) + S``.

    Returns
    -------
    numpy.ndarray, shape S + (3, 3)  [N/mm, N, N mm]
    """
    ka, kb, k, f = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (
        finger_curvature, object_curvature, stiffness, preload)))
    pointed, flat = np.isinf(ka), np.isinf(kb)
    finite = ~(pointed | flat)
    # Each limit is its own formula (from graspnb.model._numeric_forms, printed from the
    # derivation); evaluate only the ones that occur. Finite curvatures are passed as
    # K = s * (a, b), s = max(|K_A|, |K_B|): Eq. 5 is homogeneous in the curvatures (degrees
    # 1, 0 and -1), so this form neither overflows nor underflows for any float curvature. A
    # radius near the largest float overflows F_n0 / (K_A + K_B) to inf: the turn about the
    # contact is then rigid, which the stability analysis takes as a constraint.
    with np.errstate(over="ignore"):
        cases = []
        if finite.any():
            scale = np.where(finite, np.maximum(np.abs(ka), np.abs(kb)), 1.0)
            scale = np.where(scale > 0, scale, 1.0)
            cases.append((finite, _numeric_forms.local_stiffness_finite(
                scale, np.where(finite, ka / scale, 1.0), np.where(finite, kb / scale, 1.0),
                k, f)))
        if pointed.any():
            cases.append((pointed, _numeric_forms.local_stiffness_pointed(
                np.where(pointed, kb, 0.0), k, f)))
        if flat.any():
            cases.append((flat, _numeric_forms.local_stiffness_flat(
                np.where(flat, ka, 0.0), k, f)))
    out = np.empty((9, *ka.shape))
    for index in range(9):
        out[index] = _select_entry([(mask, terms[index]) for mask, terms in cases])
    out = out.reshape(3, 3, *ka.shape)
    return out if first else np.moveaxis(out, (0, 1), (-2, -1)).copy()


def _select_entry(cases):
    """One entry of Eq. 5 from the cases that occur (each ``(where, value)``, a later one
    taking precedence); an entry that is the same constant in all of them is filled as such."""
    values = [value for _, value in cases]
    if all(np.ndim(v) == 0 for v in values) and len({float(v) for v in values}) <= 1:
        return float(values[0]) if values else 0.0
    if all(v is values[0] for v in values):  # the spring k_n: the same in every case
        return values[0]
    out = values[0]
    for mask, value in cases[1:]:
        out = np.where(mask, value, out)
    return out


def local_stiffness(finger_curvature, object_curvature, stiffness, preload) -> np.ndarray:
    r"""Numeric local stiffness :math:`\mathbf{K}_i`, paper Eq. 5.

    Parameters
    ----------
    finger_curvature : float  [1/mm]
        :math:`K_A`, signed; ``inf`` for a pointed tip, 0 for a flat one.
    object_curvature : float  [1/mm]
        :math:`K_B`, signed; ``inf`` at a vertex of the object.
    stiffness : float  [N/mm]
        :math:`k_n \ge 0`; ``inf`` (a rigid contact) puts ``inf`` in entry (1, 1).
    preload : float  [N]
        :math:`F_{n0} \ge 0`.

    Returns
    -------
    numpy.ndarray, shape (3, 3)  [N/mm, N, N mm]
    """
    ka = _validate.curvature(finger_curvature, "finger_curvature")
    kb = _validate.curvature(object_curvature, "object_curvature")
    check_pair(ka, kb)
    k = _validate.real(stiffness, "stiffness", allow_inf=True, minimum=0.0)
    f = _validate.real(preload, "preload", minimum=0.0)
    return local_stiffness_array(ka, kb, k, f)
