r"""Contacts that stick: a finger on springs whose tip rolls on the object without slipping.

The paper's Discussion reports that with the contact model of Cutkosky and Wright
(1986), which adds tangential and rotational finger stiffness, "the opposite result
is found: grasping with flat finger tips is more likely to be stable". This module
derives that kind of contact from an energy, in the paper's local frame (Fig. 2),
and shows which limit gives back Eq. 5.

The model, and what it assumes:

* The finger is a rigid body whose surface at the contact is a circle of curvature
  :math:`K_A`; the object's surface there is a circle of curvature :math:`K_B`
  (signed, ``oo`` for a point, :math:`K_A + K_B > 0`), as in Eq. 5. Both bodies are
  rigid: no local deformation, no penetration.
* The finger is held by three springs at its contact point :math:`O_i`, along the
  local axes: :math:`k_t` along :math:`x_i` (tangential), :math:`k_n` along
  :math:`y_i` (normal, preloaded by :math:`F_{n0}`) and :math:`k_r` about the point
  (rotational; ``oo``: a tip that does not turn). The preload is normal: at rest the
  tangential force and the moment are zero.
* The contact sticks: the object rolls on the finger without slipping, so the arc
  lengths travelled on both surfaces are equal (:math:`u_A + u_B = 0` in the
  surface parameters of Eq. 3). That needs :math:`|F_t| \le \mu F_n`; at rest
  :math:`F_t = 0`, so it holds for small enough motions for any :math:`\mu > 0`,
  and the linear stiffness here is valid while it holds.
* Motions are small: the energy is expanded to second order, and the finger's
  rolling coordinate takes its equilibrium value (the finger has no mass).

The energy of the finger's springs is

.. math:: V = -F_{n0}\,\xi_y + \tfrac12\left(k_t \xi_x^2 + k_n \xi_y^2 + k_r \xi_\theta^2\right),

with :math:`(\xi_x, \xi_y, \xi_\theta)` the finger's motion that keeps the contact rolling
while the object moves by :math:`(\Delta x_i, \Delta y_i, \Delta\theta_i)`. The local
stiffness :math:`\mathbf{K}_i` is the paper's: the change of the wrench on the object
at the fixed point :math:`O_i`, :math:`\Delta F = -\mathbf{K}_i\,\Delta q` (Eq. 4),
which is the Hessian of V minus :math:`F_{n0}` in entry (theta, x), because the
moment is taken about the fixed :math:`O_i` rather than the moving material point.

The result (:func:`sticking_stiffness_symbolic`) is

.. math::
    \mathbf{K}_i = \begin{bmatrix} k_t & 0 & 0 \\ 0 & k_n & 0 \\
    -F_{n0} & 0 & \dfrac{F_{n0}\,k_r}{F_{n0} + (K_A + K_B)\,k_r} \end{bmatrix},

and its numeric form, split into the springs and the preload-driven part, is
:func:`sticking_stiffness_parts`. Units: mm, N, rad.
"""

from __future__ import annotations

import dataclasses
from functools import cache

import numpy as np

from .. import _validate
from .curvature import check_pair
from .grasp import Grasp, GraspArray, tangent
from .stability import Stability, StabilityArray, assess_many

FRICTIONS = ("none", "stick")
#: Names of this module's sympy symbols: the finger's tangential and rotational stiffness
#: [N/mm, N mm/rad] and its motion (translation of its point O_i along x_i, y_i, and its
#: rotation); ``from graspnb.model.friction import k_t`` makes them on first use.
SYMBOLS = ("k_t", "k_r", "xi_x", "xi_y", "xi_theta")


@cache
def _sympy():
    """sympy and every symbol the derivations here use (imported on the first derivation)."""
    import types

    import sympy as sp

    from . import contact

    names = {name: contact.symbols()[name] for name in contact.SYMBOLS}
    names |= dict(zip(("k_t", "k_r"), sp.symbols("k_t k_r", positive=True), strict=True))
    names |= dict(zip(("xi_x", "xi_y", "xi_theta"), sp.symbols("xi_x xi_y xi_theta", real=True),
                      strict=True))
    names["_Q"] = (names["dx_i"], names["dy_i"], names["dtheta_i"])
    return sp, types.SimpleNamespace(**names)


def __getattr__(name):
    if name in SYMBOLS:
        return getattr(_sympy()[1], name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _rot(angle):
    sp, S = _sympy()
    return sp.Matrix([[sp.cos(angle), -sp.sin(angle)], [sp.sin(angle), sp.cos(angle)]])


def contact_pose_symbolic(arc_finger=None, arc_object=None, finger_curvature=None,
                          object_curvature=None):
    r"""Pose of the object relative to the finger when they touch at arcs :math:`u_A, u_B`.

    In the local frame of Fig. 2: the finger's circle (centre :math:`(0, -1/K_A)`)
    is fixed, the object's circle (centre :math:`(0, 1/K_B)` at rest) touches it
    at the point at arc :math:`u_A` along the finger and arc :math:`u_B` along the
    object (whose surface tangent is :math:`-x_i`, as in Eq. 3), with opposed
    normals. A pure slip moves :math:`u_A` and :math:`u_B` alike, a pure roll
    oppositely.

    Returns
    -------
    sympy.Matrix, shape (3, 1)
        :math:`(t_x, t_y, \varphi)`: a material point X of the object sits at
        :math:`R(\varphi)X + t` [mm, mm, rad].
    """
    sp, S = _sympy()
    arc_finger = S.du_A if arc_finger is None else arc_finger
    arc_object = S.du_B if arc_object is None else arc_object
    finger_curvature = S.K_A if finger_curvature is None else finger_curvature
    object_curvature = S.K_B if object_curvature is None else object_curvature

    ka, kb = finger_curvature, object_curvature
    u, v = arc_finger, arc_object
    finger_point = sp.Matrix([sp.sin(ka * u) / ka, (sp.cos(ka * u) - 1) / ka])
    object_point = sp.Matrix([-sp.sin(kb * v) / kb, (1 - sp.cos(kb * v)) / kb])
    # Opposed normals: R(phi) (-sin(kb v), -cos(kb v)) = -(sin(ka u), cos(ka u)).
    phi = kb * v - ka * u
    t = finger_point - _rot(phi) * object_point
    return sp.Matrix([t[0], t[1], phi])


def finger_energy(tangential=None, normal=None, rotational=None, preload=None):
    r""":math:`V = -F_{n0} \xi_y + (k_t \xi_x^2 + k_n \xi_y^2 + k_r \xi_\theta^2)/2` [N mm].

    The finger pushes the object along :math:`+y_i` with :math:`F_{n0} - k_n \xi_y`
    (Eq. 1 with :math:`\Delta w = -\xi_y`).
    """
    sp, S = _sympy()
    tangential = S.k_t if tangential is None else tangential
    normal = S.k_n if normal is None else normal
    rotational = S.k_r if rotational is None else rotational
    preload = S.F_n0 if preload is None else preload

    return (-preload * S.xi_y
            + (tangential * S.xi_x**2 + normal * S.xi_y**2 + rotational * S.xi_theta**2) / 2)


def finger_motion_symbolic(arc_finger=None, arc_object=None, finger_curvature=None,
                           object_curvature=None):
    r"""The finger's motion :math:`(\xi_x, \xi_y, \xi_\theta)` keeping the contact at arcs u_A, u_B.

    The object's pose :math:`(\Delta x_i, \Delta y_i, \Delta\theta_i)` (a point X at
    :math:`R(\Delta\theta_i)X + \Delta d`) is the finger's pose composed with
    :func:`contact_pose_symbolic`; this solves that for the finger.
    """
    sp, S = _sympy()
    arc_finger = S.du_A if arc_finger is None else arc_finger
    arc_object = S.du_B if arc_object is None else arc_object
    finger_curvature = S.K_A if finger_curvature is None else finger_curvature
    object_curvature = S.K_B if object_curvature is None else object_curvature

    t_x, t_y, phi = contact_pose_symbolic(arc_finger, arc_object, finger_curvature,
                                          object_curvature)
    turn = S.dtheta_i - phi
    shift = sp.Matrix([S.dx_i, S.dy_i]) - _rot(turn) * sp.Matrix([t_x, t_y])
    return sp.Matrix([shift[0], shift[1], turn])


def _derivatives(expr, variables):
    """Gradient and Hessian of ``expr`` at zero in ``variables`` (a second-order Taylor)."""
    sp, S = _sympy()

    at_rest = dict.fromkeys(variables, 0)
    gradient = sp.Matrix([sp.diff(expr, v) for v in variables])
    hessian = sp.hessian(expr, variables)
    return gradient.subs(at_rest).applyfunc(sp.simplify), hessian.subs(at_rest)


def _wrench_stiffness(hessian, preload):
    """Eq. 4's K from the Hessian of V in (dx_i, dy_i, dtheta_i): moments about fixed O_i.

    The generalized force of dtheta_i is the moment about the moving material point;
    about the fixed O_i it is larger by d x F, whose derivative at rest is F_n0 in
    entry (theta, x).
    """
    sp, S = _sympy()

    K = sp.Matrix(hessian)
    K[2, 0] -= preload
    return K


@cache
def _sticking_generic():
    sp, S = _sympy()
    ka, kb = sp.symbols("k_a k_b", positive=True)  # generic convex case, limits below
    motion = finger_motion_symbolic(S.du_A, -S.du_A, ka, kb)  # rolling: u_B = -u_A
    V = finger_energy().subs({S.xi_x: motion[0], S.xi_y: motion[1], S.xi_theta: motion[2]})
    gradient, H = _derivatives(V, [*S._Q, S.du_A])
    # The rolling arc takes its equilibrium value (gradient zero there): condense it out.
    A, b, c = H[:3, :3], H[:3, 3], H[3, 3]
    K = _wrench_stiffness(A - b * b.T / c, S.F_n0)
    back = {ka: S.K_A, kb: S.K_B}
    return (K.applyfunc(sp.simplify).subs(back), list(gradient.subs(back)),
            sp.simplify(c).subs(back))


def _limits(K, finger_curvature, object_curvature, rotational):
    sp, S = _sympy()
    ka, kb = sp.sympify(finger_curvature), sp.sympify(object_curvature)
    if ka is sp.oo and kb is sp.oo:
        raise ValueError("finger_curvature and object_curvature cannot both be infinite "
                         "(a point on a point has no contact normal)")
    for sym, value in ((S.K_A, ka), (S.K_B, kb), (S.k_r, sp.sympify(rotational))):
        if value is sp.oo:
            K = K.applyfunc(lambda e, s=sym: sp.limit(e, s, sp.oo))
    finite = {s: v for s, v in ((S.K_A, ka), (S.K_B, kb), (S.k_r, sp.sympify(rotational)))
              if v is not sp.oo}
    return K.subs(finite)


def sticking_stiffness_symbolic(finger_curvature=None, object_curvature=None, normal=None,
                                tangential=None, rotational=None, preload=None):
    r"""Local stiffness :math:`\mathbf{K}_i` of a contact that sticks and rolls (see the module).

    Derived, not typed in: :func:`finger_motion_symbolic` with :math:`u_B = -u_A`
    (rolling) puts the finger's springs' energy :func:`finger_energy` in terms of
    the object's motion and the rolling arc; to second order, the arc is condensed
    out (the finger has no mass), and the moment is moved to the fixed point
    :math:`O_i`. ``sympy.oo`` for a curvature or for ``rotational`` is an exact limit.

    Parameters
    ----------
    finger_curvature, object_curvature : sympy expression or ``sympy.oo``  [1/mm]
    normal, tangential : sympy expression  [N/mm]
    rotational : sympy expression or ``sympy.oo``  [N mm/rad]
    preload : sympy expression  [N]

    Returns
    -------
    sympy.Matrix, shape (3, 3)  [N/mm, N, N mm], order (x_i, y_i, theta_i)
    """
    sp, S = _sympy()
    finger_curvature = S.K_A if finger_curvature is None else finger_curvature
    object_curvature = S.K_B if object_curvature is None else object_curvature
    normal = S.k_n if normal is None else normal
    tangential = S.k_t if tangential is None else tangential
    rotational = S.k_r if rotational is None else rotational
    preload = S.F_n0 if preload is None else preload

    K, _, _ = _sticking_generic()
    K = _limits(K, finger_curvature, object_curvature, rotational)
    K = K.subs({S.k_n: normal, S.k_t: tangential, S.F_n0: preload})
    return K.applyfunc(sp.simplify)


def rolling_is_in_equilibrium():
    """The energy's gradient at rest: (0, -F_n0, 0) for the object, 0 for the rolling arc.

    Zero along the arc says the rest pose is an equilibrium of the massless finger,
    so condensing the arc out is legitimate; -F_n0 along y is the preload.
    """
    sp, S = _sympy()

    _, gradient, _ = _sticking_generic()
    return gradient


def rolling_stiffness_symbolic():
    r"""Second derivative of V along the rolling arc: :math:`k_r (K_A+K_B)^2 + F_{n0}(K_A+K_B)`.

    Positive: rolling the object on the finger by an arc lifts the finger against
    its preload, and turns it against :math:`k_r`.
    """
    sp, S = _sympy()

    _, _, c = _sticking_generic()
    return sp.factor(c)


@cache
def sliding_stiffness_symbolic():
    r"""The same energy with the slip left free and the finger held in x and theta: Eq. 5.

    With :math:`\xi_x = \xi_\theta = 0` (:math:`k_t, k_r \to \infty`) and both arcs
    :math:`u_A, u_B` free (a frictionless contact, :math:`\mu \to 0`), the two
    arcs follow from the object's motion (implicit functions, to first order, which
    is all the Hessian needs because V does not change with the arcs at rest), and
    only the normal spring stores energy. The result is the paper's Eq. 5: the
    Howard-Kumar contact is the frictionless, tangentially rigid limit of this model.
    """
    sp, S = _sympy()

    ka, kb = sp.symbols("k_a k_b", positive=True)
    u = [S.du_A, S.du_B]
    motion = finger_motion_symbolic(S.du_A, S.du_B, ka, kb)
    V = finger_energy().subs({S.xi_x: 0, S.xi_theta: 0, S.xi_y: motion[1]})
    variables = [*S._Q, *u]
    gradient, H = _derivatives(V, variables)
    if any(sp.simplify(g) != 0 for g in gradient[3:]):  # pragma: no cover - a derivation bug
        raise RuntimeError("V must be stationary in the arcs at rest")
    # S.xi_x = S.xi_theta = 0 fixes the arcs: du = U dq with U = -C_u^-1 C_q.
    C = sp.Matrix([[sp.diff(c, v) for v in variables] for c in (motion[0], motion[2])]).subs(
        dict.fromkeys(variables, 0))
    U = -C[:, 3:].inv() * C[:, :3]
    E_qq, E_qu, E_uu = H[:3, :3], H[:3, 3:], H[3:, 3:]
    K = _wrench_stiffness(E_qq + E_qu * U + U.T * E_qu.T + U.T * E_uu * U, S.F_n0)
    return K.applyfunc(sp.simplify).subs({ka: S.K_A, kb: S.K_B})


# --- numeric form --------------------------------------------------------------------

def _check_parts(finger_curvature, object_curvature, normal, tangential, rotational, preload):
    ka, kb, kn, kt, kr, f = np.broadcast_arrays(*(
        _validate.real_array(v, name) for v, name in (
            (finger_curvature, "finger_curvature"), (object_curvature, "object_curvature"),
            (normal, "normal"), (tangential, "tangential"), (rotational, "rotational"),
            (preload, "preload"))))
    check_pair(ka, kb)
    total = np.where(np.isinf(ka) | np.isinf(kb), np.inf, ka + kb)
    for array, name in ((kn, "normal"), (kt, "tangential"), (kr, "rotational")):
        if not np.all(array >= 0):
            raise ValueError(f"{name} stiffness must be >= 0 or inf")
    if not np.all(np.isfinite(f) & (f >= 0)):
        raise ValueError("preload must be finite and >= 0 [N]")
    return total, kn, kt, kr, f


def sticking_stiffness_parts(finger_curvature, object_curvature, normal, tangential,
                             rotational, preload) -> tuple[np.ndarray, np.ndarray]:
    r"""Numeric :math:`\mathbf{K}_i` of a sticking contact, as springs plus a preload part.

    .. math::
        \mathbf{K}_i = \operatorname{diag}(k_t, k_n, 0) + \begin{bmatrix}
        0 & 0 & 0 \\ 0 & 0 & 0 \\ -F_{n0} & 0 & g \end{bmatrix}, \\
        g = \frac{F_{n0}}{K_A + K_B + F_{n0}/k_r}

    The closed form of :func:`sticking_stiffness_symbolic` (a test checks the two
    agree); no sympy here. The springs' rotational entry is zero: rolling is free,
    so :math:`k_r` acts only through the preload, in series with the rolling
    stiffness :math:`F_{n0}/(K_A+K_B)`. ``g`` is also the rotational entry of
    Eq. 5 for a flat finger on an object of curvature
    :math:`K_A + K_B + F_{n0}/k_r`, which :func:`equivalent_frictionless` uses.

    Parameters
    ----------
    finger_curvature, object_curvature : array_like  [1/mm]
        Signed, ``inf`` for a point (not both), :math:`K_A + K_B > 0`.
    normal, tangential : array_like  [N/mm]
        :math:`k_n, k_t \ge 0`; ``inf`` is rigid (it stays on the diagonal).
    rotational : array_like  [N mm/rad]
        :math:`k_r \ge 0`, ``inf`` for a tip that does not turn.
    preload : array_like  [N]
        :math:`F_{n0} \ge 0`. All six broadcast to one shape S.

    Returns
    -------
    springs, geometric : numpy.ndarray, shape S + (3, 3)  [N/mm, N, N mm]
    """
    total, kn, kt, kr, f = _check_parts(finger_curvature, object_curvature, normal,
                                        tangential, rotational, preload)
    g = _rolling_entry(total, kr, f)
    springs = np.zeros(f.shape + (3, 3))
    springs[..., 0, 0], springs[..., 1, 1] = kt, kn
    geometric = np.zeros(f.shape + (3, 3))
    geometric[..., 2, 0], geometric[..., 2, 2] = -f, g
    return springs, geometric


def _effective_curvature(total, rotational, preload):
    """K_A + K_B + F_n0 / k_r [1/mm]: inf when either is infinite (k_r = 0 with F_n0 > 0)."""
    soft = np.divide(preload, rotational, out=np.where(preload > 0, np.inf, 0.0),
                     where=rotational > 0)
    return total + soft


def _rolling_entry(total, rotational, preload):
    curvature = _effective_curvature(total, rotational, preload)
    return np.divide(preload, curvature, out=np.zeros_like(preload),
                     where=np.isfinite(curvature))


def equivalent_frictionless(grasps: GraspArray, tangential, rotational=np.inf) -> GraspArray:
    r"""A frictionless grasp with the same :math:`\mathbf{K}_{tot}` as ``grasps`` sticking.

    Each sticking contact becomes three frictionless ones at the same point:

    * the contact itself with a flat finger (:math:`K_A' = 0`) on an object of
      curvature :math:`K_B' = K_A + K_B + F_{n0}/k_r`, whose Eq. 5 is
      :math:`\operatorname{diag}(0, k_n, 0)` plus the preload part of
      :func:`sticking_stiffness_parts`, exactly;
    * two opposed contacts along the tangent :math:`\pm x_i`, each with stiffness
      :math:`k_t/2` and the same preload :math:`\delta`: together they are the
      tangential spring, their preload terms cancel, and their forces balance.

    A second route to the verdicts of :class:`StickingGraspArray`, through
    frictionless contacts only (the tests compare the two).

    Parameters
    ----------
    grasps : GraspArray
        m grasps of n contacts, in equilibrium.
    tangential : array_like, broadcast to (m, n)  [N/mm]
        :math:`k_t \ge 0`, ``inf`` for a contact that cannot move sideways.
    rotational : array_like, broadcast to (m, n)  [N mm/rad]
        :math:`k_r \ge 0`; ``inf`` (default) for tips that do not turn.

    Returns
    -------
    GraspArray
        m grasps of 3n contacts: the n contacts, then n pairs along the tangents.
    """
    if not isinstance(grasps, GraspArray):
        raise ValueError(f"grasps must be a graspnb.GraspArray, got {type(grasps).__name__}")
    shape = grasps.preload.shape
    kt = np.broadcast_to(_validate.real_array(tangential, "tangential"), shape)
    kr = np.broadcast_to(_validate.real_array(rotational, "rotational"), shape)
    if not (np.all(kt >= 0) and np.all(kr >= 0)):
        raise ValueError("tangential and rotational stiffness must be >= 0 or inf")
    total = np.where(np.isinf(grasps.finger_curvature) | np.isinf(grasps.object_curvature),
                     np.inf, grasps.finger_curvature + grasps.object_curvature)
    curvature = _effective_curvature(total, kr, grasps.preload)
    n = grasps.direction
    along = tangent(n)  # the local x_i axis (Eq. 7)
    # The pair's preload: any positive value gives the same stiffness; the grasp's mean
    # keeps the rounding bounds of the test on the scale of the real terms.
    mean = np.mean(grasps.preload, axis=1, keepdims=True)
    delta = np.broadcast_to(np.where(mean > 0, mean, 1.0), shape)

    def cat(*parts):
        return np.concatenate(parts, axis=1)

    return GraspArray(cat(grasps.position, grasps.position, grasps.position),
                      cat(n, along, -along),
                      cat(np.zeros(shape), np.zeros(shape), np.zeros(shape)),
                      cat(curvature, np.full(shape, np.inf), np.full(shape, np.inf)),
                      cat(grasps.stiffness, kt / 2, kt / 2),
                      cat(grasps.preload, delta, delta),
                      equilibrium_tolerance=grasps.equilibrium_tolerance)


@dataclasses.dataclass(frozen=True, eq=False)
class StickingGraspArray(GraspArray):
    """Grasps whose contacts stick: a :class:`~graspnb.GraspArray` with finger springs.

    The stability analysis takes each contact's springs along its local axes and
    its preload-driven part from :meth:`contact_terms`; here they are those of
    :func:`sticking_stiffness_parts`, so :func:`graspnb.assess_many` decides the
    sticking grasps directly (rigid springs become constraints).

    Parameters
    ----------
    position, direction, finger_curvature, object_curvature, stiffness, preload
        As :class:`~graspnb.GraspArray`.
    tangential_stiffness : array_like, broadcast to (m, n)  [N/mm]
        :math:`k_t \\ge 0`, ``inf`` for a contact that cannot move sideways.
    rotational_stiffness : array_like, broadcast to (m, n)  [N mm/rad]
        :math:`k_r \\ge 0`, ``inf`` (default) for tips that do not turn.
    sticking : array_like of bool, broadcast to (m, n)
        Contacts that stick (default all); the others are frictionless (Eq. 5).
    """

    tangential_stiffness: np.ndarray = 0.0
    rotational_stiffness: np.ndarray = np.inf
    sticking: np.ndarray = True

    def __post_init__(self):
        super().__post_init__()
        shape = self.preload.shape
        for name in ("tangential_stiffness", "rotational_stiffness"):
            array = _validate.per_contact(getattr(self, name), name, shape)
            if not np.all(array >= 0):
                raise ValueError(f"{name} must be >= 0 or inf, got {array[~(array >= 0)][0]}")
            object.__setattr__(self, name, array)
        object.__setattr__(self, "sticking", _validate.per_contact(self.sticking, "sticking",
                                                                   shape, bool))

    @classmethod
    def from_grasps(cls, grasps, tangential_stiffness=0.0, rotational_stiffness=np.inf,
                    sticking=True) -> StickingGraspArray:
        """Frictionless grasps (a GraspArray, or graspnb.Grasp objects) made to stick."""
        base = grasps if isinstance(grasps, GraspArray) else GraspArray.from_grasps(grasps)
        return cls(base.position, base.direction, base.finger_curvature,
                   base.object_curvature, base.stiffness, base.preload,
                   base.equilibrium_tolerance, tangential_stiffness, rotational_stiffness,
                   sticking)

    def contact_terms(self, active=None) -> tuple[np.ndarray, np.ndarray]:
        """Springs ``(k_t, k_n, 0)`` and the preload part of each sticking contact.

        Contacts that do not stick keep Eq. 5's (see :meth:`GraspArray.contact_terms`).
        """
        G, springs = super().contact_terms(active)
        active = np.ones(self.preload.shape, dtype=bool) if active is None else np.asarray(
            active)
        on = self.sticking & active
        _, geometric = sticking_stiffness_parts(
            self.finger_curvature, self.object_curvature, 0.0, 0.0, self.rotational_stiffness,
            np.where(on, self.preload, 0.0))
        G = np.where(on[..., None, None], geometric, G)
        springs = springs.copy()
        springs[..., 0] = np.where(on, self.tangential_stiffness, springs[..., 0])
        return G, springs

    def _local_terms(self, active):
        """:meth:`contact_terms` with the matrix axes first, as the verdict takes them."""
        G, springs = self.contact_terms(active)
        return G.transpose(2, 3, 1, 0), springs.transpose(2, 1, 0)

    def local_stiffnesses(self, rigid_as_zero: bool = False) -> np.ndarray:
        """:math:`\\mathbf{K}_i` of every contact (sticking or Eq. 5), shape (m, n, 3, 3)."""
        G, springs = self.contact_terms()
        if rigid_as_zero:
            springs = np.where(np.isinf(springs), 0.0, springs)
        K = G.copy()
        for axis in range(3):
            K[..., axis, axis] += springs[..., axis]
        return K

    def grasp(self, index: int):
        raise ValueError("a StickingGraspArray has no frictionless graspnb.Grasp form; use "
                         "its arrays, or equivalent_frictionless(...).grasp(index)")


def assess_sticking(grasps: GraspArray, tangential, rotational=np.inf) -> StabilityArray:
    """Verdicts on grasps whose contacts all stick (:class:`StickingGraspArray`).

    Parameters
    ----------
    grasps : GraspArray
        m grasps of n contacts, in equilibrium (the preloads are normal).
    tangential : array_like, broadcast to (m, n)  [N/mm]
    rotational : array_like, broadcast to (m, n)  [N mm/rad]

    Returns
    -------
    StabilityArray
        As :func:`graspnb.assess_many`.
    """
    if not isinstance(grasps, GraspArray):
        raise ValueError(f"grasps must be a graspnb.GraspArray, got {type(grasps).__name__}")
    return assess_many(StickingGraspArray.from_grasps(grasps, tangential, rotational))


def assess_sticking_grasp(grasp, tangential, rotational=np.inf, sticking=True):
    """Whether one grasp is stable with (some of) its contacts sticking, and why.

    As :func:`graspnb.assess_stability`, through :class:`StickingGraspArray`.

    Parameters
    ----------
    grasp : graspnb.Grasp
        In equilibrium.
    tangential, rotational : float or sequence of float, one per contact
        :math:`k_t` [N/mm] and :math:`k_r` [N mm/rad] of the sticking contacts.
    sticking : bool or sequence of bool, one per contact
        Which contacts stick; the others are frictionless.

    Returns
    -------
    graspnb.Stability
    """
    if not isinstance(grasp, Grasp):
        raise ValueError(f"grasp must be a graspnb.Grasp, got {type(grasp).__name__}")
    array = StickingGraspArray.from_grasps(grasp.as_array(), tangential, rotational, sticking)
    rigid = int(np.sum(np.isinf(array.contact_terms()[1][0]).any(axis=-1)))
    return Stability.from_verdicts(assess_many(array), 0, rigid)
