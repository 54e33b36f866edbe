r"""The paper's example grasp (Fig. 1) and its printed results, as data.

Fig. 1's dimensions were lost from the paper's text; :func:`recover_fig1_frames`
recovers them from Eq. 8, and chapter 1 of the book shows why they are the only
ones that fit. Frame O is where the three lines of action meet:

==========  ==================  ==================  ==============
contact     point [mm]          force direction     (Phi, d_x, d_y)
==========  ==================  ==================  ==============
1           (-15*sqrt(3), -15)  (sqrt(3)/2, 1/2)    (pi/3, 0, 30)
2           (15*sqrt(3), -15)   (-sqrt(3)/2, 1/2)   (-pi/3, 0, 30)
3           (0, r)              (0, -1)             (pi, 0, r)
==========  ==================  ==================  ==============

``PAPER_*`` constants are the paper's printed equations and tables, typed in
by hand, for the tests and the chapters to compare derivations against.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import sympy as sp

from .. import _validate
from ..model.contact import (
    K_A,
    K_B,
    TIP_CURVATURES,
    F_n0,
    dtheta_i,
    du_A,
    dw,
    dx_i,
    dy_i,
    k_n,
    tip_stiffness_symbolic,
)
from ..model.grasp import (
    Contact,
    Grasp,
    d_x,
    d_y,
    grasp_stiffness_symbolic,
    phi,
    transformation_symbolic,
)
from ..model.stability import reduced_stiffness_symbolic, threshold_symbolic

r = sp.Symbol("r", real=True)
k1, k2, k3 = sp.symbols("k_n1 k_n2 k_n3", positive=True)
F_n = F_n0  # Eqs. 8-9 write the common preload as F_n

#: The eight limit cases of Fig. 4, in the order of Table 1.
CASES = ("ppp", "fff", "ppf", "ffp", "pfp", "fpf", "pff", "fpp")

#: Fig. 1 frames (Phi_i [rad], d_x_i [mm], d_y_i [mm]) of Eq. 7.
FIG1_FRAMES = ((sp.pi / 3, 0, 30), (-sp.pi / 3, 0, 30), (sp.pi, 0, r))

#: Default stiffness [N/mm] and preload [N] of the paper's simulations.
PAPER_STIFFNESS = 30.0
PAPER_PRELOAD = 3.0


def check_shapes(shapes) -> str:
    """Validate a case name such as ``'ffp'``: three letters, 'p' or 'f'."""
    if not isinstance(shapes, str) or len(shapes) != 3 or set(shapes) - set(TIP_CURVATURES):
        raise ValueError("shapes must be 3 letters, each 'p' (pointed) or 'f' (flat), for "
                         f"fingers 1, 2, 3 (for example 'ffp'), got {shapes!r}")
    return shapes


def _stiffness_value(value, name):
    return _validate.real(value, name, allow_inf=True, minimum=0.0, strict=True)


def check_stiffnesses(k):
    """Three normal stiffnesses [N/mm], each > 0 or ``inf``."""
    return _validate.triple(k, "k", _stiffness_value)


def fig1_stiffness_symbolic(shapes, k=(k1, k2, k3), preload=F_n0, distance=r):
    r""":math:`\mathbf{K}_{tot}` of the Fig. 1 grasp for one case, paper Eq. 6 (Eq. 8 for ffp).

    Parameters
    ----------
    shapes : str
        Tip of fingers 1, 2, 3: ``'p'`` pointed or ``'f'`` flat (Fig. 4).
    k : 3 sympy expressions  [N/mm]
    preload : sympy expression  [N]
    distance : sympy expression  [mm]
        r, the distance from O to contact 3.
    """
    check_shapes(shapes)
    frames = [(a, dx, distance if dy is r else dy) for a, dx, dy in FIG1_FRAMES]
    T = [transformation_symbolic(*f) for f in frames]
    K = [tip_stiffness_symbolic(s, ki, preload) for s, ki in zip(shapes, k, strict=True)]
    return grasp_stiffness_symbolic(T, K)


@cache
def _fig1_threshold_cached(shapes, rigid, k, preload):
    check_shapes(shapes)
    k_sym = tuple(sp.Integer(0) if is_rigid else ki for ki, is_rigid in zip(k, rigid, strict=True))
    K = fig1_stiffness_symbolic(shapes, k_sym, preload)
    rows = [transformation_symbolic(*frame)[1, :]
            for frame, is_rigid in zip(FIG1_FRAMES, rigid, strict=True) if is_rigid]
    return threshold_symbolic(reduced_stiffness_symbolic(K, rows), r)


def fig1_threshold_symbolic(shapes, k=(k1, k2, k3), preload=F_n0):
    """Exact critical distance of one case: ``(relation, r_star)``, stable for r relation r*.

    A stiffness given as ``sympy.oo`` makes that contact a rigid constraint
    (the reduced stiffness of :mod:`graspnb.model.stability`). All three rigid is
    the ``k -> oo`` column of Table 1.
    """
    k = tuple(sp.sympify(v) for v in k)
    rigid = tuple(v is sp.oo for v in k)
    return _fig1_threshold_cached(shapes, rigid, k, sp.sympify(preload))


def fig1_grasp(shapes, k=(PAPER_STIFFNESS,) * 3, preload=PAPER_PRELOAD, distance=60.0) -> Grasp:
    """Numeric Fig. 1 grasp for one case.

    Parameters
    ----------
    shapes : str
        ``'ffp'`` and so on (fingers 1, 2, 3).
    k : 3 floats  [N/mm]
        Normal stiffnesses, > 0; ``inf`` for a rigid contact.
    preload : float  [N]
        The common preload :math:`F_{n0} > 0` (equal preloads balance this grasp).
    distance : float  [mm]
        r, from O to contact 3.
    """
    check_shapes(shapes)
    k = check_stiffnesses(k)
    f = _validate.real(preload, "preload", minimum=0.0, strict=True)
    rr = _validate.real(distance, "distance")
    s3 = math.sqrt(3.0)
    points = ((-15 * s3, -15.0), (15 * s3, -15.0), (0.0, rr))
    directions = ((s3 / 2, 0.5), (-s3 / 2, 0.5), (0.0, -1.0))
    contacts = [Contact(p, n, *map(float, TIP_CURVATURES[s]), ki, f)
                for p, n, s, ki in zip(points, directions, shapes, k, strict=True)]
    return Grasp(contacts)


def fig1_contacts_symbolic(distance=r):
    """Fig. 1's contact points and force directions (inward normals), exact: three pairs of
    2-vectors, from the frames of :data:`FIG1_FRAMES` (point ``-d_y (sin Phi, cos Phi)``,
    direction ``(sin Phi, cos Phi)``, as :func:`fig1_grasp`)."""
    out = []
    for angle, _, dy in FIG1_FRAMES:
        n = sp.Matrix([sp.sin(angle), sp.cos(angle)])
        out.append((-(distance if dy is r else dy) * n, n))
    return out


def convex_touch_margins(position, direction):
    r"""How far each contact lies inside every other contact's supporting half-plane.

    A convex object touched at points :math:`\mathbf{p}_i` with inward normals
    :math:`\mathbf{n}_i` (the fingers' force directions, normals of supporting lines there)
    lies in every half-plane :math:`(\mathbf{x} - \mathbf{p}_i)\cdot\mathbf{n}_i \ge 0`,
    and contains every :math:`\mathbf{p}_j`. So one exists only if every
    :math:`(\mathbf{p}_j - \mathbf{p}_i)\cdot\mathbf{n}_i \ge 0`, and then it does: the
    intersection of the half-planes contains every point on its own supporting line (each
    contact on a face, as under a pointed tip), and where the points are not collinear,
    their triangle has each point as a vertex that its line supports (as under a flat finger).

    Parameters
    ----------
    position, direction : array_like, shape (..., n, 2)  [mm], [-]
        Contact points and unit inward normals.

    Returns
    -------
    numpy.ndarray, shape (..., n, n)  [mm]
        Entry (i, j) is :math:`(\mathbf{p}_j - \mathbf{p}_i)\cdot\mathbf{n}_i` (0 on the
        diagonal). A convex object can touch all the contacts so iff none is negative.
    """
    import numpy as np

    p = np.asarray(_validate.real_array(position, "position"), dtype=float)
    n = np.asarray(_validate.real_array(direction, "direction"), dtype=float)
    if p.shape != n.shape or p.ndim < 2 or p.shape[-1] != 2:
        raise ValueError(f"position and direction must be arrays of one shape (..., n, 2), "
                         f"got {p.shape} and {n.shape}")
    return np.einsum("...ijk,...ik->...ij", p[..., None, :, :] - p[..., :, None, :], n)


def fig1_convex_range_symbolic():
    r"""Where a convex object can touch all three contacts of Fig. 1: ``('>=', -15)`` [mm].

    Each condition :math:`(\mathbf{p}_j - \mathbf{p}_i)\cdot\mathbf{n}_i \ge 0` of
    :func:`convex_touch_margins` is linear in r; contact 1 (and 2) against contact 3 gives
    :math:`(r + 60)/2 \ge 0`, contact 3 against contacts 1 and 2 gives :math:`r + 15 \ge 0`.
    For r > -15 the triangle of the three points is such an object; at r = -15 the points
    are collinear and the object is the triangle below them bounded by the three supporting
    lines (contact 3 on its top face). Below -15, contacts 1 and 2 lie on the outer side of
    finger 3's supporting line, and no convex object has all three.

    Returns
    -------
    (relation, bound) : ('>=', sympy number)
    """
    contacts = fig1_contacts_symbolic()
    conditions = [sp.expand(((pj - pi).T * ni)[0, 0])
                  for i, (pi, ni) in enumerate(contacts)
                  for j, (pj, _) in enumerate(contacts) if i != j]
    bounds = []
    for c in conditions:
        slope = sp.diff(c, r)
        if slope == 0:
            if c < 0:
                raise AssertionError(f"a condition without r fails: {c}")
            continue
        if slope < 0:
            raise AssertionError(f"an upper bound on r: {c} >= 0")
        bounds.append(sp.solve(c, r)[0])
    return ">=", sp.nsimplify(max(bounds))


def fig6_grasp(tip: str, half_width: float = 20.0, k: float = PAPER_STIFFNESS,
               preload: float = PAPER_PRELOAD) -> Grasp:
    """Fig. 6: two fingers squeeze an object along x, both pointed or both flat.

    Pointed tips press the flat faces of the object at ``x = -half_width``
    and ``x = +half_width`` [mm]; flat fingers press two vertices there.
    Without friction the object is free to slide along y, so only the
    rotation and x carry stiffness.
    """
    if tip not in TIP_CURVATURES:
        raise ValueError(f"tip must be 'p' (pointed) or 'f' (flat), got {tip!r}")
    a = _validate.real(half_width, "half_width", minimum=0.0, strict=True)
    ka, kb = map(float, TIP_CURVATURES[tip])
    return Grasp([Contact((-a, 0.0), (1.0, 0.0), ka, kb, k, preload),
                  Contact((a, 0.0), (-1.0, 0.0), ka, kb, k, preload)])


def fig1_model(shapes, k=(PAPER_STIFFNESS,) * 3, preload=PAPER_PRELOAD, distance=60.0,
               spring_in="finger", settings=None):
    """The constraint model of the Fig. 1 grasp.

    A :class:`graspnb.dynamics.simulation.ConstraintModel`.

    Parameters as :func:`fig1_grasp`; ``spring_in`` is ``'finger'`` or ``'object'``
    (the paper's Fig. 5), ``settings`` a :class:`~graspnb.dynamics.base.SimulationSettings`
    (its defaults when None).
    """
    from ..dynamics.simulation import ConstraintModel

    extra = {} if settings is None else {"settings": settings}
    return ConstraintModel(fig1_grasp(shapes, k, preload, distance), spring_in, **extra)


def fig1_collision_model(shapes, k=(PAPER_STIFFNESS,) * 3, preload=PAPER_PRELOAD,
                         distance=60.0, tip_radius: float = 0.0, settings=None, collision=None):
    """The collision model of the Fig. 1 grasp.

    A :class:`graspnb.dynamics.collision.CollisionModel`.

    ``tip_radius`` [mm] makes each pointed tip a circle of that radius (0: a sharp
    corner); ``settings`` and ``collision`` default to the model's own.
    """
    from ..dynamics.collision import CollisionModel

    extra = {k: v for k, v in (("settings", settings), ("collision", collision)) if v is not None}
    return CollisionModel(fig1_grasp(shapes, k, preload, distance), tip_radius=tip_radius,
                          **extra)


def recover_fig1_frames():
    r"""Recover the Fig. 1 frames from the printed Eq. 8 (and Table 1, case 5).

    Each contact's frame is unknown: :math:`(\sin\Phi_i, \cos\Phi_i, d_{x_i},
    d_{y_i})`, with :math:`d_{y_3} = r` by the definition of r. Requiring the
    derived :math:`\mathbf{K}_{tot,ffp}` to equal Eq. 8 for every
    :math:`k_{n,i}` and :math:`F_n` gives polynomial equations in them.

    Returns
    -------
    (from_eq8, with_case5) : (list of dict, list of dict)
        The solutions of Eq. 8 alone (which fixes only :math:`d_{y_1} + d_{y_2}`),
        and with Table 1's rigid case 5 (pfp stable for r > 0) added.
    """
    frames = []
    for i in (1, 2, 3):
        s, c, dx = sp.symbols(f"s_{i} c_{i} d_x{i}", real=True)
        dy = r if i == 3 else sp.Symbol(f"d_y{i}", real=True)
        frames.append((s, c, dx, dy))

    def stiffness(shapes, k):
        T = [sp.Matrix([[c, -s, dy], [s, c, -dx], [0, 0, 1]]) for s, c, dx, dy in frames]
        K = [tip_stiffness_symbolic(tip, ki, F_n) for tip, ki in zip(shapes, k, strict=True)]
        return grasp_stiffness_symbolic(T, K)

    equations = set()
    for entry in (stiffness("ffp", (k1, k2, k3)) - PAPER_EQ8).expand():
        equations |= set(sp.Poly(entry, k1, k2, k3, F_n, r).coeffs())
    equations |= {s**2 + c**2 - 1 for s, c, _, _ in frames}
    unknowns = [v for frame in frames for v in frame if v is not r]
    from_eq8 = sp.solve(sorted(equations, key=sp.default_sort_key), unknowns, dict=True)
    # Table 1, case 5: with every k infinite, pfp is stable for r > 0, so its
    # K_thetatheta vanishes at r = 0.
    with_case5 = []
    for solution in from_eq8:
        K5 = stiffness("pfp", (0, 0, 0)).subs(solution)
        for extra in sp.solve(K5[2, 2].subs(r, 0), dict=True):
            with_case5.append({key: sp.simplify(value.subs(extra))
                               for key, value in solution.items()} | extra)
    return from_eq8, with_case5


# --- The paper's printed results, typed in by hand ---------------------------

_S_AB = K_A + K_B

#: Paper Eq. 2, right-hand sides (first order), as printed.
PAPER_EQ2 = sp.Matrix([F_n0 * K_A * du_A, k_n * dw, F_n0 * du_A])

#: Paper Eq. 3, as printed: (du_A, du_B, dw) for a motion (dx_i, dy_i, dtheta_i).
PAPER_EQ3 = sp.Matrix([dx_i * K_B / _S_AB - dtheta_i / _S_AB,
                       dx_i * K_A / _S_AB + dtheta_i / _S_AB,
                       -dy_i])

#: Paper Eq. 5, as printed.
PAPER_EQ5 = sp.Matrix([[-F_n0 * K_A * K_B / _S_AB, 0, F_n0 * K_A / _S_AB],
                       [0, k_n, 0],
                       [-F_n0 * K_B / _S_AB, 0, F_n0 / _S_AB]])

#: Paper Eq. 7, as printed.
PAPER_EQ7 = sp.Matrix([[sp.cos(phi), -sp.sin(phi), d_y],
                       [sp.sin(phi), sp.cos(phi), -d_x],
                       [0, 0, 1]])

#: The pointed and flat limits of Eq. 5, written out by hand.
PRINTED_TIP_STIFFNESS = {"p": sp.Matrix([[0, 0, F_n0], [0, k_n, 0], [0, 0, 0]]),
                         "f": sp.Matrix([[0, 0, 0], [0, k_n, 0], [-F_n0, 0, 0]])}

#: Paper Eq. 8: K_tot of case ffp.
PAPER_EQ8 = sp.Matrix([
    [3 * (k1 + k2) / 4, sp.sqrt(3) * (k1 - k2) / 4, -F_n],
    [sp.sqrt(3) * (k1 - k2) / 4, (k1 + k2 + 4 * k3) / 4, 0],
    [-F_n, 0, F_n * (r - 60)],
])

#: Paper Eq. 9: det K_tot of case ffp.
PAPER_EQ9 = (F_n * (3 * r - 180) * (k1 * k2 + k1 * k3 + k2 * k3) / 4
             - F_n**2 * (k1 + k2 + 4 * k3) / 4)


@dataclass(frozen=True)
class PrintedThreshold:
    """One printed entry: stable for ``r <relation> value``."""

    relation: str
    value: sp.Expr


@dataclass(frozen=True)
class Table1Row:
    """Paper Table 1: one case, rigid (k -> oo) and finite k."""

    case: int
    shapes: str
    rigid: PrintedThreshold
    finite: PrintedThreshold


_S = k1 * k2 + k1 * k3 + k2 * k3

#: Paper Table 1, as printed.
PAPER_TABLE_1 = (
    Table1Row(1, "ppp", PrintedThreshold(">", sp.Integer(-60)),
              PrintedThreshold(">", sp.Integer(-60))),
    Table1Row(2, "fff", PrintedThreshold("<", sp.Integer(-60)),
              PrintedThreshold("<", sp.Integer(-60))),
    Table1Row(3, "ppf", PrintedThreshold("<", sp.Integer(60)),
              PrintedThreshold("<", 60 - F_n0 / 3 * (k1 + k2 + 4 * k3) / _S)),
    Table1Row(4, "ffp", PrintedThreshold(">", sp.Integer(60)),
              PrintedThreshold(">", 60 + F_n0 / 3 * (k1 + k2 + 4 * k3) / _S)),
    Table1Row(5, "pfp", PrintedThreshold(">", sp.Integer(0)),
              PrintedThreshold(">", 0 + F_n0 / 3 * (k1 + 4 * k2 + k3) / _S)),
    Table1Row(6, "fpf", PrintedThreshold("<", sp.Integer(0)),
              PrintedThreshold("<", 0 - F_n0 / 3 * (k1 + 4 * k2 + k3) / _S)),
    Table1Row(7, "pff", PrintedThreshold("<", sp.Integer(0)),
              PrintedThreshold("<", 0 - F_n0 / 3 * (4 * k1 + k2 + k3) / _S)),
    Table1Row(8, "fpp", PrintedThreshold(">", sp.Integer(0)),
              PrintedThreshold(">", 0 + F_n0 / 3 * (4 * k1 + k2 + k3) / _S)),
)

def epsilon(preload=None, stiffness=None):
    r"""The paper's :math:`\epsilon = F_n / (6 k_n)` of Table 2 [mm].

    Parameters
    ----------
    preload : number or sympy expression, optional  [N]
        Default: the symbol :math:`F_{n0}`.
    stiffness : number or sympy expression, optional  [N/mm]
        Default: the symbol :math:`k_n` of :mod:`graspnb.model.contact`.

    Returns
    -------
    sympy expression (exact for integers), or float when both are floats
    """
    from ..model.contact import symbols

    f = symbols()["F_n0"] if preload is None else preload
    k = symbols()["k_n"] if stiffness is None else stiffness
    if isinstance(f, float) or isinstance(k, float):
        return float(f) / (6.0 * float(k))
    return sp.Rational(1, 6) * sp.sympify(f) / sp.sympify(k)


#: epsilon of Table 2 with the paper's F_n = 3 N and k_n = 30 N/mm: 1/60 mm.
PAPER_EPSILON = epsilon(3, 30)


@dataclass(frozen=True)
class Table2Row:
    """Paper Table 2: case ffp with some contacts rigid; ``None`` is the paper's N/A."""

    row: str
    k: tuple
    threshold: PrintedThreshold | None


#: Paper Table 2, as printed (stiffness in N/mm; oo is rigid).
PAPER_TABLE_2 = (
    Table2Row("a", (sp.oo, sp.oo, sp.oo), None),
    Table2Row("b", (sp.oo, sp.oo, 30), PrintedThreshold(">", sp.Integer(60))),
    Table2Row("c", (30, sp.oo, sp.oo), PrintedThreshold(">", sp.Integer(60))),
    Table2Row("d", (30, sp.oo, 30), PrintedThreshold(">", 60 + PAPER_EPSILON)),
    Table2Row("e", (30, 30, 30), PrintedThreshold(">", 60 + 4 * PAPER_EPSILON)),
)
