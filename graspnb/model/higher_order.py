r"""Beyond second order: the zero directions of a marginal grasp, classified and decided.

A *marginal* verdict (:func:`graspnb.model.stability.assess_many`) has a reduced stiffness
whose smallest eigenvalue is zero to rounding: the quadratic energy cannot say what happens
along that motion. This module says, in two steps, for every zero direction.

1. **Symmetry, to all orders.** A contact keeps its energy along a rigid motion of the
   object when the motion maps the object's surface at the contact into itself, or the
   finger's surface into itself (the fingers are fixed; the energy depends only on how the
   two are placed). Each kind of surface has a linear space of twists that preserve it
   (:meth:`Surface.twists`): a point the turns about it, a flat face its slides and its
   turn about its normal, a sphere (a circle) the turns about its centre, a cylinder (an
   edge) the slide along its axis and the turn about it, a rim the turn about its axis.
   The zero directions that every contact preserves, by its finger or by its object, are
   found by enumerating the choice per contact (:func:`analyse`, step 1); the energy is
   invariant under the group they generate, so their span and its brackets are symmetries
   too. Each one is checked on the exact energy along a finite motion (the one-parameter
   group of the twist: a screw). Such a direction is **neutral (symmetry)**: nothing
   resists it and nothing pushes it back.
2. **Third and fourth order** on the others (the centre-manifold reduction). With the
   energy :math:`E(q) = \tfrac12 q^T K q + C[q^3]/6 + D[q^4]/24 + \dots` in the free
   motions' eigenbasis, a zero direction z and the positive ones y,
   :math:`q = s z + y`, minimising over y gives

   .. math::
      \begin{aligned}
      E_{red}(s) &= \frac{C[z^3]}{6} s^3 + c_4 s^4 + O(s^5), \\
      c_4 &= \frac{D[z^4]}{24} - \frac18 C[z^2, \cdot]^T K^+ C[z^2, \cdot],
      \end{aligned}

   reached along the best nearby curve :math:`y = -\tfrac12 K^+ C[z^2,\cdot]\, s^2`. A
   nonzero cubic term is unstable; otherwise the quartic decides: positive is **stable at
   fourth order**, negative unstable, zero within its error marginal. With several zero
   directions the cubic form must vanish on their span and the quartic form be positive
   on its unit sphere (exact critical points on a circle for two, many starts beyond).

The exact energy (:class:`ExactEnergy`). Each contact is a spring along the common normal
of the finger's surface (fixed) and the object's (moving): the Howard–Kumar model,
:math:`V_i = F_{n0} w_i + \tfrac12 k_n w_i^2` with :math:`w_i` the overlap (the planar
potential of :mod:`graspnb.model.potential`). The overlap of two surfaces near a contact is
the critical value of :math:`h_A(u) + h_B(-u)` over unit normals u, with h the (local)
support functions (``ExactEnergy.overlaps``): exact for points, edges and rims (whose
normals fill a cone) as for smooth surfaces, for concave ones too (a saddle, not a
minimum). Its
Hessian at rest is :math:`\mathbf{K}_{tot}` (Eq. 6, and its spatial form), which the
computation checks. A rigid contact is the constraint :math:`w_i = 0` on the motion,
solved exactly; the energy on that manifold is the Lagrangian's.

The surfaces beyond their curvature. The object's is the file's ``[outline]`` where one is
given (:func:`outline_surface`: a polygon's side or vertex, a circle, an ellipse, a rounded
polygon's side or arc, a superellipse; an ellipsoid, a sphere, a cylinder's side, cap or
rim, a box's face, edge or corner). Otherwise every surface is taken as the one its radii
describe exactly (:func:`osculating_surface`): in the plane the osculating circle (a point,
a line); in space a point, a plane, a sphere (equal radii), a cylinder (one flat
direction), a straight edge, a rim (sharp across, curved along), else the osculating
paraboloid of the contact model. The fingers' surfaces are always these. The report says
which.

Derivatives. The energy is evaluated in :data:`DIGITS`-digit arithmetic (mpmath) and its
third and fourth Taylor coefficients along lines and curves are read from a symmetric
stencil of :data:`PAIRS` pairs of points: the interpolating polynomial of degree
:math:`2\,` ``PAIRS``, i.e. Richardson-extrapolated central differences. Chosen over
symbolic differentiation because the overlaps of ellipses, ellipsoids, paraboloids and
rims are defined implicitly (a Newton solve for the common normal), and the energy is
analytic there, so the interpolation's error falls as the step's tenth power while
rounding stays far below: with steps of :data:`STEP` times the grasp's smallest length,
each coefficient is good to about 1e-25 of its size. Its error is estimated by the
difference of the fits of degree 2 ``PAIRS`` and 2 ``PAIRS`` - 2, plus the rounding of
the samples amplified by the stencil; the zero direction itself is known only to the
rounding of K (an angle of about the rounding bound over the spectral gap), which moves
the cubic by :math:`\tfrac12 |C[z^2,\cdot]|` and the quartic by four times its terms'
size per radian; the data's own rounding (each number to an ulp) moves them by about
:data:`ZERO_ROUNDING` ulps of the grasp's stiffness per length (cubic) and per length
squared (quartic); an outline's placement tolerance adds its share. A coefficient is called
nonzero only beyond :data:`SAFETY` times the sum of these bounds.

Units: mm, N, rad; a motion's size s is the RMS displacement of the contact points [mm]
(the verdict's modes), so the cubic coefficient is in N/mm^2 and the quartic in N/mm^3.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
import time
from dataclasses import dataclass, field

import mpmath as mp
import numpy as np

from .definiteness import STIFF_RATIO

#: Decimal digits of the exact energy (more for grasps far from O).
DIGITS = 50
#: Pairs of points of the stencil along each line or curve.
PAIRS = 5
#: The stencil's step, in units of the grasp's smallest length (its contacts' RMS spread,
#: the finite radii of its surfaces).
STEP = 2e-4
#: A coefficient is nonzero (and a sign trusted) only beyond this many times its bound.
SAFETY = 10.0
#: Largest angle [rad, RMS metric] between a zero direction and a surface's symmetric
#: twists for the direction to count as the symmetry (data given to rounding agree to far
#: less; an outline's placement tolerance is added).
SYMMETRY_TOLERANCE = 1e-8
#: A symmetry's finite screw (a motion of 1/100 of the grasp's smallest length) may change
#: the exact energy by at most this fraction of the preloads' work over it: the data's
#: rounding (surfaces given per contact agree only to it); more, and it is no symmetry.
SYMMETRY_RESIDUAL = 1e-9
#: An eigenvalue is zero when it is within this many rounding units of the magnitudes
#: summed into it (the contacts' terms along its mode, entrywise).
ZERO_ROUNDING = 1e3
#: The exact energy must reproduce K's eigenvalues to this relative error (more when an
#: outline's placement tolerance is larger); otherwise the surfaces do not describe the
#: grasp and nothing is decided.
CONSISTENCY = 1e-6

#: The statuses this step gives (the verdict's vocabulary, :data:`graspnb.model.words.STATUSES`).
FOURTH_ORDER = "stable at fourth order"
NEUTRAL = "neutral (symmetry)"

_EPS = np.finfo(float).eps


# --- small vector algebra on lists of mpf --------------------------------------------


def _mp(v):
    return [mp.mpf(float(x)) for x in np.ravel(v)]


def _dot(a, b):
    if len(a) == 3:
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    if len(a) == 2:
        return a[0] * b[0] + a[1] * b[1]
    return mp.fsum(x * y for x, y in zip(a, b, strict=True))


def _add(a, b):
    return [x + y for x, y in zip(a, b, strict=True)]


def _sub(a, b):
    return [x - y for x, y in zip(a, b, strict=True)]


def _scale(c, a):
    return [c * x for x in a]


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _unit(a):
    n = mp.sqrt(_dot(a, a))
    return [x / n for x in a]


def _matvec(M, v):
    return [_dot(row, v) for row in M]


def _transpose(M):
    return [list(col) for col in zip(*M, strict=True)]


def rotation_2d(theta):
    """The planar rotation by ``theta`` [rad] (mpmath), as rows."""
    c, s = mp.cos(theta), mp.sin(theta)
    return [[c, -s], [s, c]]


def rotation_3d(phi):
    r""":math:`\exp[\phi]_\times` (Rodrigues, half-angle form: no cancellation), as rows."""
    x, y, z = phi
    angle2 = x * x + y * y + z * z
    if angle2 == 0:
        return [[mp.mpf(1), 0, 0], [0, mp.mpf(1), 0], [0, 0, mp.mpf(1)]]
    angle = mp.sqrt(angle2)
    a = mp.sin(angle) / angle
    b = 2 * (mp.sin(angle / 2) / angle) ** 2
    K = [[0, -z, y], [z, 0, -x], [-y, x, 0]]
    K2 = [[mp.fsum(K[i][k] * K[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    return [[(1 if i == j else 0) + a * K[i][j] + b * K2[i][j] for j in range(3)]
            for i in range(3)]


# --- surfaces ------------------------------------------------------------------------


def _per_precision(method):
    """A property computed once per working precision (a surface's data in mpmath)."""
    name = "_cache_" + method.__name__

    @functools.wraps(method)
    def get(self):
        cache = self.__dict__.setdefault(name, {})
        prec = mp.mp.prec
        if prec not in cache:
            cache[prec] = method(self)
        return cache[prec]

    return property(get)


def _perp(v):
    return np.array([-v[1], v[0]])


def _tangents(n):
    """Two unit tangents of a unit normal in space (floats)."""
    n = np.asarray(n, dtype=float)
    e = np.eye(3)[int(np.argmin(np.abs(n)))]
    t1 = e - (e @ n) * n
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def _turn_twists(c, axes, d):
    """Twists ``(v_O, omega)`` (mpmath) of turns about the point c (about ``axes`` in
    space): the velocity ``v_O + omega x x`` vanishes at c."""
    c = _mp(c)
    if d == 2:
        return [[c[1], -c[0], mp.mpf(1)]]
    out = []
    for a in axes:
        a = _mp(a)
        out.append(_cross(c, a) + a)
    return out


def _zero_twist(d):
    return [mp.mpf(0)] * (3 if d == 2 else 6)


@dataclass(frozen=True, eq=False)
class Surface:
    """A surface near a contact, exact: its support function and its symmetric twists.

    Subclasses are the kinds. Coordinates are those of frame O at rest [mm] (the object's
    surfaces move with it). ``h`` is the support function of the body the surface
    bounds, in the direction of a unit normal u (pointing out of that body), where the
    surface has such a normal: a point, an edge or a rim has a cone of them, a face one.
    For a concave surface h is the local critical value (through the Gauss map's inverse),
    which is what the overlap needs.
    """

    kind = "surface"

    def admissible(self) -> list:
        """Vectors a (floats) with ``u . a = 0`` for every normal u of the surface."""
        return []

    def h(self, u):  # pragma: no cover - abstract
        raise NotImplementedError

    def exact_twists(self, d: int) -> list:
        """Twists ``(v_O, omega)`` (mpmath vectors) whose one-parameter groups map the
        surface, as ``h`` describes it to the working precision, into itself."""
        return []

    def twists(self, d: int) -> np.ndarray:
        """:meth:`exact_twists` as floats, columns (3 or 6, k)."""
        T = self.exact_twists(d)
        return (np.array([[float(x) for x in t] for t in T]).T if T
                else np.zeros((3 if d == 2 else 6, 0)))

    def centre(self):
        """The point that names its turns (a sphere's centre, a tip), or None."""
        return None


@dataclass(frozen=True, eq=False)
class Point(Surface):
    """A pointed tip, a vertex or a corner."""

    p: np.ndarray
    kind = "point"

    @_per_precision
    def _p(self):
        return _mp(self.p)

    def h(self, u):
        return _dot(u, self._p)

    def exact_twists(self, d):
        return _turn_twists(self.p, np.eye(3), d)

    def centre(self):
        return np.asarray(self.p, dtype=float)


@dataclass(frozen=True, eq=False)
class Flat(Surface):
    """A flat face (a line in the plane) through p with the outward unit normal.

    Its normal to the working precision is the one its tangents (floats, exact) make, so
    that its slides keep it exactly.
    """

    p: np.ndarray
    normal: np.ndarray
    kind = "flat face"

    def admissible(self):
        n = np.asarray(self.normal, dtype=float)
        return [_perp(n)] if n.size == 2 else list(_tangents(n))

    def exact_normal(self):
        a = [_mp(t) for t in self.admissible()]
        n = _unit([-a[0][1], a[0][0]]) if len(a) == 1 else _unit(_cross(a[0], a[1]))
        return n if _dot(n, _mp(self.normal)) > 0 else [-x for x in n]

    @_per_precision
    def _p(self):
        return _mp(self.p)

    def h(self, u):
        return _dot(u, self._p)

    def exact_twists(self, d):
        slides = [_mp(t) + [mp.mpf(0)] * (1 if d == 2 else 3) for t in self.admissible()]
        if d == 2:
            return slides
        n = self.exact_normal()
        return slides + [_cross(_mp(self.p), n) + n]


@dataclass(frozen=True, eq=False)
class Round(Surface):
    """A circle (in the plane) or a sphere of signed radius: the point of normal u is
    ``centre + radius u`` (a negative radius is concave)."""

    c: np.ndarray
    radius: float
    kind = "circle"

    @_per_precision
    def _cr(self):
        return _mp(self.c), mp.mpf(float(self.radius))

    def h(self, u):
        c, r = self._cr
        return _dot(u, c) + r

    def exact_twists(self, d):
        return _turn_twists(self.c, np.eye(3), d)

    def centre(self):
        return np.asarray(self.c, dtype=float)


@dataclass(frozen=True, eq=False)
class Straight(Surface):
    """A straight edge through p along the axis (sharp across it)."""

    p: np.ndarray
    axis: np.ndarray
    kind = "straight edge"

    def admissible(self):
        return [np.asarray(self.axis, dtype=float)]

    @_per_precision
    def _p(self):
        return _mp(self.p)

    def h(self, u):
        return _dot(u, self._p)

    def exact_twists(self, d):
        a = _mp(self.axis)
        return [a + [mp.mpf(0)] * 3, _cross(_mp(self.p), a) + a]


@dataclass(frozen=True, eq=False)
class Cylinder(Surface):
    """A circular cylinder about the axis through c, signed radius."""

    c: np.ndarray
    axis: np.ndarray
    radius: float
    kind = "cylinder"

    def admissible(self):
        return [np.asarray(self.axis, dtype=float)]

    @_per_precision
    def _cr(self):
        return _mp(self.c), mp.mpf(float(self.radius))

    def h(self, u):
        c, r = self._cr
        return _dot(u, c) + r

    def exact_twists(self, d):
        a = _mp(self.axis)
        return [a + [mp.mpf(0)] * 3, _cross(_mp(self.c), a) + a]


@dataclass(frozen=True, eq=False)
class Ring(Surface):
    """A sharp circular edge (a rim): centre c, in the plane normal to the axis, radius
    > 0."""

    c: np.ndarray
    axis: np.ndarray
    radius: float
    kind = "rim"

    @_per_precision
    def _cmr(self):
        return _mp(self.c), _unit(_mp(self.axis)), mp.mpf(float(self.radius))

    def h(self, u):
        c, m, r = self._cmr
        um = _dot(u, m)
        return _dot(u, c) + r * mp.sqrt(_dot(u, u) - um * um)

    def exact_twists(self, d):
        m = _unit(_mp(self.axis))
        return [_cross(_mp(self.c), m) + m]

    def centre(self):
        return np.asarray(self.c, dtype=float)


@dataclass(frozen=True, eq=False)
class Ellipsoidal(Surface):
    r"""An ellipse (in the plane) or an ellipsoid: centre c, semi-axes along the rows of
    ``axes``; :math:`h(u) = u \cdot c + \sqrt{u^T M u}`, :math:`M = Q^T diag(a^2) Q`.

    A spheroid's M is built from its odd axis alone (:math:`a^2 I + (b^2 - a^2) q q^T`), so
    that its turns about that axis keep it exactly."""

    c: np.ndarray
    semi_axes: tuple
    axes: np.ndarray
    kind = "ellipse"

    def _odd(self):
        a = [float(x) for x in self.semi_axes]
        if len(a) == 3:
            for i in range(3):
                rest = [a[j] for j in range(3) if j != i]
                if rest[0] == rest[1] and a[i] != rest[0]:
                    return i
        return None

    @_per_precision
    def _data(self):
        a = [mp.mpf(float(x)) for x in self.semi_axes]
        odd = self._odd()
        rows = np.asarray(self.axes, dtype=float)
        if odd is not None:
            return _mp(self.c), odd, a, _unit(_mp(rows[odd]))
        return _mp(self.c), None, [w**2 for w in a], [_mp(row) for row in rows]

    def h(self, u):
        c, odd, a, Q = self._data
        if odd is not None:
            base = a[(odd + 1) % 3] ** 2
            quad = base * _dot(u, u) + (a[odd] ** 2 - base) * _dot(u, Q) ** 2
        else:
            quad = mp.fsum(w * _dot(row, u) ** 2 for w, row in zip(a, Q, strict=True))
        return _dot(u, c) + mp.sqrt(quad)

    def exact_twists(self, d):
        odd = self._odd()
        if odd is None:
            return []
        return _turn_twists(self.c, [np.asarray(self.axes, dtype=float)[odd]], d)

    def centre(self):
        return np.asarray(self.c, dtype=float)


@dataclass(frozen=True, eq=False)
class Superelliptic(Surface):
    r"""The planar curve :math:`|x/a|^p + |y/b|^p = 1` about c, turned by ``angle``:
    :math:`h(u) = u\cdot c + (|a v_1|^q + |b v_2|^q)^{1/q}`, q = p/(p - 1), v the body
    components of u (analytic where neither is zero)."""

    c: np.ndarray
    semi_axes: tuple
    exponent: float
    angle: float
    kind = "superellipse"

    def h(self, u):
        ca, sa = mp.cos(mp.mpf(self.angle)), mp.sin(mp.mpf(self.angle))
        v1, v2 = ca * u[0] + sa * u[1], -sa * u[0] + ca * u[1]
        p = mp.mpf(float(self.exponent))
        q = p / (p - 1)
        a, b = (mp.mpf(float(x)) for x in self.semi_axes)
        return _dot(u, _mp(self.c)) + (abs(a * v1) ** q + abs(b * v2) ** q) ** (1 / q)


@dataclass(frozen=True, eq=False)
class Paraboloid(Surface):
    r"""The osculating paraboloid of a contact: through p, inward unit normal e, principal
    tangents ``t`` with radii ``rho`` (0 sharp, ``inf`` flat, negative concave):
    :math:`h(u) = u\cdot p + \sum_j \rho_j (u\cdot t_j)^2 / (2\alpha)`,
    :math:`\alpha = -u\cdot e`."""

    p: np.ndarray
    e: np.ndarray
    t: tuple
    rho: tuple
    kind = "paraboloid"

    def admissible(self):
        return [np.asarray(t, dtype=float) for t, r in zip(self.t, self.rho, strict=True)
                if math.isinf(r)]

    @_per_precision
    def _data(self):
        finite = [(_mp(t), mp.mpf(float(r))) for t, r in zip(self.t, self.rho, strict=True)
                  if math.isfinite(r)]
        return _mp(self.p), _mp(self.e), finite

    def h(self, u):
        p, e, finite = self._data
        alpha = -_dot(u, e)
        total = 0
        for t, r in finite:
            total += r * _dot(u, t) ** 2
        return _dot(u, p) + total / (2 * alpha)


def _words(surface: Surface, d: int) -> str:
    if isinstance(surface, Round):
        return "circle" if d == 2 else "sphere"
    if isinstance(surface, Flat):
        return "flat side" if d == 2 else "plane"
    if isinstance(surface, Ellipsoidal):
        return "ellipse" if d == 2 else "ellipsoid"
    return surface.kind


# --- the surfaces of a contact -------------------------------------------------------


def _signed(radius: float, n, p, outward: int):
    """The centre of a round surface of signed radius through p whose outward normal there
    is ``outward * n``: ``p - radius * outward * n``."""
    return np.asarray(p, dtype=float) - radius * outward * np.asarray(n, dtype=float)


def osculating_surface(point, normal, radii, direction=None, finger: bool = True) -> Surface:
    """The surface that a contact's radii describe, taken as exact.

    Parameters
    ----------
    point : array_like, shape (d,)  [mm]
    normal : array_like, shape (d,)
        The contact's unit normal, the finger's force on the object.
    radii : float (plane) or pair of floats (space)  [mm]
        Signed; 0 sharp, ``inf`` flat.
    direction : array_like, shape (3,), optional
        Space: the tangent along the first radius.
    finger : bool
        The finger's surface (its outward normal is ``normal``) or the object's.
    """
    p, n = np.asarray(point, dtype=float), np.asarray(normal, dtype=float)
    out = 1 if finger else -1
    if p.size == 2:
        r = float(np.ravel(radii)[0])
        if r == 0:
            return Point(p)
        if math.isinf(r):
            return Flat(p, out * n)
        return Round(_signed(r, n, p, out), r)
    r1, r2 = (float(x) for x in radii)
    d1 = np.asarray(direction, dtype=float) - (np.asarray(direction, dtype=float) @ n) * n
    d1 /= np.linalg.norm(d1)
    d2 = np.cross(n, d1)
    if r1 == 0 and r2 == 0:
        return Point(p)
    if math.isinf(r1) and math.isinf(r2):
        return Flat(p, out * n)
    if r1 == r2:
        return Round(_signed(r1, n, p, out), r1)
    if math.isinf(r1) or math.isinf(r2):
        axis, other = (d1, r2) if math.isinf(r1) else (d2, r1)
        if other == 0:
            return Straight(p, axis)
        return Cylinder(_signed(other, n, p, out), axis, other)
    if (r1 == 0 and r2 > 0) or (r2 == 0 and r1 > 0):
        # Sharp across one direction, curved along the other: a rim in the plane of the
        # curved direction and the normal.
        axis, other = (d1, r2) if r1 == 0 else (d2, r1)
        return Ring(_signed(other, n, p, out), axis, other)
    return Paraboloid(p, -out * n, (d1, d2), (r1, r2))


class Unsupported(ValueError):
    """The exact surfaces cannot be built, or are not smooth enough to expand: a reason."""


def outline_surface(outline, point, normal) -> tuple[Surface, float]:
    """The object's exact surface at a contact, from its outline.

    Returns
    -------
    surface : Surface
    gap : float
        How far the contact is from the outline (its point [mm] per the outline's size,
        and its normal's angle [rad], the larger), for the tolerances of the result.

    Raises
    ------
    Unsupported
        Where the outline is not smooth enough at the contact for an expansion (a junction
        of an arc and a side, a finger normal on the edge of a vertex's cone, a
        superellipse where its support function is not analytic).
    """
    from . import outlines as ol

    p, n = np.asarray(point, dtype=float), np.asarray(normal, dtype=float)
    place = outline.nearest(p)
    feature = place.feature
    size = outline.size
    gap = float(np.linalg.norm(place.point - p)) / size
    sharp = feature in ("vertex", "notch", "edge", "rim", "corner")
    if sharp:
        cone = np.asarray(place.normal_cone, dtype=float)
        edge = min(float(np.arccos(np.clip(c @ n, -1.0, 1.0))) for c in cone)
        if edge < 1e-9:
            raise Unsupported(f"the normal lies on a face of the {feature}'s cone of normals "
                              "(the overlap has no expansion there)")
    else:
        gap = max(gap, float(np.arccos(np.clip(place.normal @ n, -1.0, 1.0))))
        for t in (_tangents(n) if p.size == 3 else (_perp(n),)):
            for sign in (1.0, -1.0):
                near = outline.nearest(place.point + sign * 1e-7 * size * t)
                if feature == "arc" and near.feature == "arc":
                    # The same arc: the same centre a radius in from the point.
                    r = outline.radius
                    other = np.linalg.norm(near.point + r * near.normal
                                           - place.point - r * place.normal) > 1e-6 * size
                else:
                    other = near.feature != feature or (
                        feature in ("side", "face", "cap") and np.linalg.norm(
                            near.normal - place.normal) > 1e-6)
                if other:
                    raise Unsupported(f"the outline changes at the contact (from its "
                                      f"{feature} to its {near.feature}): it is not smooth "
                                      "there")
    kind = outline.kind
    if feature == "notch":
        raise Unsupported("a concave vertex (notch) is outside the contact model")
    if feature in ("vertex", "corner"):
        return Point(place.point), gap
    if kind == "cylinder" and feature == "side":  # its curved side, not a polygon's
        return Cylinder(outline.centre, np.asarray(outline.axis, dtype=float),
                        outline.radius), gap
    if feature in ("side", "face", "cap"):
        return Flat(place.point, -place.normal), gap
    if feature == "edge":
        return Straight(place.point, place.object_direction), gap
    if kind == "circle":
        return Round(outline.centre, outline.radius), gap
    if kind == "sphere":
        return Round(outline.centre, outline.radius), gap
    if feature == "arc":
        r = outline.radius
        return Round(place.point + r * place.normal, r), gap
    if kind in ("ellipse", "ellipsoid") and len(set(map(float, (
            outline.axes if kind == "ellipse" else outline.semi_axes)))) == 1:
        # Equal semi-axes: a circle or a sphere, with their symmetries.
        radius = float((outline.axes if kind == "ellipse" else outline.semi_axes)[0])
        return Round(outline.centre, radius), gap
    if kind == "ellipse":
        c, s = math.cos(outline.angle), math.sin(outline.angle)
        return Ellipsoidal(outline.centre, outline.axes, np.array([[c, s], [-s, c]])), gap
    if kind == "ellipsoid":
        return Ellipsoidal(outline.centre, outline.semi_axes, outline.axes), gap
    if kind == "superellipse":
        c, s = math.cos(outline.angle), math.sin(outline.angle)
        body = np.array([[c, s], [-s, c]]) @ n
        if np.min(np.abs(body)) < 1e-6:
            raise Unsupported("a superellipse's support function is not analytic where its "
                              "normal is along an axis (the middle of a side, or its end)")
        return Superelliptic(outline.centre, outline.axes, outline.exponent,
                             outline.angle), gap
    if kind == "cylinder":
        axis = np.asarray(outline.axis, dtype=float)
        if feature == "rim":
            end = 0.5 * outline.length * (1.0 if (place.point - outline.centre) @ axis > 0
                                          else -1.0)
            return Ring(np.asarray(outline.centre) + end * axis, axis, outline.radius), gap
    if isinstance(outline, ol.Outline):  # pragma: no cover - every feature is above
        raise Unsupported(f"no exact surface for a {kind}'s {feature}")
    raise ValueError("outline must be a graspnb.model.outlines.Outline")


# --- the overlap of two surfaces -----------------------------------------------------


def _rank_vectors(vectors, d):
    """The independent ones of some vectors (floats), at most d - 1."""
    out = []
    for v in vectors:
        v = np.asarray(v, dtype=float)
        trial = out + [v]
        if np.linalg.matrix_rank(np.array(trial), tol=1e-9 * max(
                np.max(np.abs(trial)), 1e-300)) == len(trial):
            out.append(v)
    if len(out) >= d:
        raise Unsupported("the two surfaces have no common normal to expand about (flat on "
                          "flat, or an edge along a face): outside the contact model")
    return out


def _newton_critical(g, params, dps):
    """A critical point of g (a function of a list of mpf) near ``params``: Newton with
    central differences of g's values (their step is the cube root of the precision, so
    the gradient is good to two thirds of the digits, and the critical value, which is
    stationary, to all of them)."""
    k = len(params)
    if k == 0:
        return params
    step = mp.mpf(10) ** (-(dps // 3))
    # The critical value is stationary: a normal good to half the digits gives all of them.
    # Newton squares the error (the Hessian, good to a third of the digits, adds a linear
    # part far below): after a step of 1e-(dps/4) the rest is below 1e-(dps/2).
    tiny = mp.mpf(10) ** (-(dps // 4) - 2)
    x = list(params)
    for _ in range(40):
        g0 = g(x)
        grad, hess = [0] * k, [[0] * k for _ in range(k)]
        plus, minus = [], []
        for i in range(k):
            xp, xm = list(x), list(x)
            xp[i] += step
            xm[i] -= step
            gp, gm = g(xp), g(xm)
            plus.append(gp)
            minus.append(gm)
            grad[i] = (gp - gm) / (2 * step)
            hess[i][i] = (gp - 2 * g0 + gm) / step**2
        for i, j in itertools.combinations(range(k), 2):
            # One corner: first-order accurate, plenty for Newton's matrix.
            xc = list(x)
            xc[i] += step
            xc[j] += step
            hess[i][j] = hess[j][i] = (g(xc) - plus[i] - plus[j] + g0) / step**2
        if k == 1:
            delta = [-grad[0] / hess[0][0]]
        else:
            delta = list(mp.lu_solve(mp.matrix(hess), mp.matrix(grad)))
            delta = [-v for v in delta]
        x = [a + b for a, b in zip(x, delta, strict=True)]
        if max(abs(v) for v in delta) < tiny:
            return x
    raise Unsupported("the common normal of a contact was not found (Newton did not converge)")


class _Pair:
    """The overlap of one contact's finger surface (fixed) and object surface (moving)."""

    def __init__(self, finger: Surface, obj: Surface, normal, d: int):
        self.finger, self.obj, self.d = finger, obj, d
        self.normal = np.asarray(normal, dtype=float)
        # Which normals both surfaces have at rest decides the parametrisation of u.
        self.finger_axes = [np.asarray(a, dtype=float) for a in finger.admissible()]
        self.object_axes = [np.asarray(a, dtype=float) for a in obj.admissible()]
        self.fixed = _rank_vectors(self.finger_axes + self.object_axes, d)
        self.closed = (isinstance(finger, (Point, Round)) and isinstance(obj, (Point, Round))
                       and not (isinstance(finger, Point) and isinstance(obj, Point)))
        if self.closed:
            cf = finger.p if isinstance(finger, Point) else finger.c
            cb = obj.p if isinstance(obj, Point) else obj.c
            self.branch = 1 if (np.asarray(cf) - np.asarray(cb)) @ self.normal > 0 else -1
            radius = [0 if isinstance(s, Point) else mp.mpf(float(s.radius))
                      for s in (finger, obj)]
            self._closed = (_mp(cf), radius[0], _mp(cb), radius[1])
        self.params = None
        # Floats are exact in mpmath at any precision: converted once.
        self._normal = _mp(self.normal)
        self._finger_axes = [_mp(a) for a in self.finger_axes]
        self._object_axes = [_mp(a) for a in self.object_axes]

    def overlap(self, R, t, dps):
        """w [mm] at the object's pose ``x -> R x + t`` (mpmath)."""
        finger, obj, d = self.finger, self.obj, self.d
        RT = _transpose(R)
        if self.closed:
            cf, rf, cb, rb = self._closed
            gap = _sub(cf, _add(_matvec(R, cb), t))
            return rf + rb + self.branch * mp.sqrt(_dot(gap, gap))

        def g_of_u(u):
            return finger.h(u) + obj.h(_matvec(RT, [-x for x in u])) - _dot(u, t)

        n = self._normal
        axes = self._finger_axes + [_matvec(R, a) for a in self._object_axes]
        free = d - 1 - len(self.fixed)
        if free == 0:
            u = self._fixed_normal(axes, n)
            return g_of_u(u)
        param = self._parametrisation(axes, n)
        # Successive calls come from stencils of evenly spaced poses: start from the
        # extrapolation of the last solutions (the first after a reset is the rest, 0).
        history = self.params if self.params is not None else [[mp.mpf(0)] * free]
        if len(history) >= 3:
            start = [3 * a - 3 * b + c for a, b, c in zip(*history[-3:][::-1], strict=True)]
        elif len(history) == 2:
            start = [2 * a - b for a, b in zip(history[-1], history[-2], strict=True)]
        else:
            start = history[-1]
        try:
            best = _newton_critical(lambda x: g_of_u(param(x)), start, dps)
        except Unsupported:  # a poor extrapolation: from rest instead
            best = _newton_critical(lambda x: g_of_u(param(x)), [mp.mpf(0)] * free, dps)
        self.params = (history + [best])[-3:]
        return g_of_u(param(best))

    def _fixed_normal(self, axes, n):
        d = self.d
        if d == 2:
            a = axes[0]
            u = _unit([-a[1], a[0]])
        else:
            pairs = [(i, j) for i in range(len(axes)) for j in range(i + 1, len(axes))]
            best = max(pairs, key=lambda ij: _dot(_cross(axes[ij[0]], axes[ij[1]]),
                                                  _cross(axes[ij[0]], axes[ij[1]])))
            u = _unit(_cross(axes[best[0]], axes[best[1]]))
        return u if _dot(u, n) > 0 else [-x for x in u]

    def _parametrisation(self, axes, n):
        d = self.d
        if d == 2:
            return lambda x: [n[0] * mp.cos(x[0]) - n[1] * mp.sin(x[0]),
                              n[0] * mp.sin(x[0]) + n[1] * mp.cos(x[0])]
        if not axes:
            e1, e2 = (_mp(t) for t in _tangents(self.normal))
            return lambda x: _unit(_add(n, _add(_scale(x[0], e1), _scale(x[1], e2))))
        a = _unit(axes[0])
        base = _unit(_sub(n, _scale(_dot(n, a), a)))
        e = _cross(a, base)
        return lambda x: _unit(_add(base, _scale(x[0], e)))


# --- the grasp's exact energy --------------------------------------------------------


@dataclass(eq=False)
class ExactEnergy:
    r"""The exact energy of a grasp about its rest pose: :math:`\sum_i F_{n0,i} w_i +
    \tfrac12 k_i w_i^2` (rigid contacts: the constraint :math:`w_i = 0`).

    Parameters
    ----------
    dimension : int
        2 or 3.
    fingers, objects : sequence of Surface
        Per contact; the object's move with it.
    normals : numpy.ndarray, shape (n, d)
        The contacts' unit normals at rest.
    stiffness, preload : numpy.ndarray, shape (n,)  [N/mm], [N]
    dps : int
        Decimal digits.
    centre : numpy.ndarray, shape (d,), optional  [mm]
        The point the coordinates turn about (:meth:`pose`).
    """

    dimension: int
    fingers: tuple
    objects: tuple
    normals: np.ndarray
    stiffness: np.ndarray
    preload: np.ndarray
    dps: int = DIGITS
    centre: np.ndarray | None = None
    pairs: list = field(init=False)

    def __post_init__(self):
        self.pairs = [_Pair(f, o, n, self.dimension) for f, o, n in zip(
            self.fingers, self.objects, self.normals, strict=True)]

    @property
    def rigid(self) -> np.ndarray:
        return np.isinf(self.stiffness)

    def pose(self, q):
        """``(R, t)`` (the pose ``x -> R x + t`` about O, mpmath) of the coordinates q:
        ``(x, y, theta)`` or ``(t, phi)``, a turn about ``centre`` (default O) and the
        translation of that point."""
        if self.dimension == 2:
            R, t = rotation_2d(q[2]), [q[0], q[1]]
        else:
            R, t = rotation_3d(q[3:]), list(q[:3])
        if self.centre is None:
            return R, t
        c = _mp(self.centre)
        return R, _add(_sub(c, _matvec(R, c)), t)

    def overlaps(self, R, t) -> list:
        return [pair.overlap(R, t, self.dps) for pair in self.pairs]

    def energy_of_pose(self, R, t):
        """E [N mm] at the pose ``x -> R x + t`` (mpmath), rigid contacts as their preload's
        work (zero on the constraint)."""
        total = []
        for w, k, f in zip(self.overlaps(R, t), self.stiffness, self.preload, strict=True):
            term = mp.mpf(float(f)) * w
            if math.isfinite(k):
                term += mp.mpf(float(k)) * w * w / 2
            total.append(term)
        return mp.fsum(total)

    def energy(self, q):
        """E [N mm] at the coordinates q (a sequence of mpf)."""
        return self.energy_of_pose(*self.pose(q))


@dataclass(eq=False)
class _Free:
    """The energy as a function of the free motions' coordinates a (their modes' amounts,
    mm of RMS contact motion), on the rigid contacts' constraint manifold."""

    model: ExactEnergy
    modes: np.ndarray  # (d, f), about O
    normal_space: np.ndarray  # (d, c): the motions the constraints fix
    count: int = 0

    def __post_init__(self):
        self.M = [_mp(col) for col in self.modes.T]
        self.N = [_mp(col) for col in self.normal_space.T]
        self.rigid = np.flatnonzero(self.model.rigid)
        self.b = None

    def _q(self, a, b):
        d = self.modes.shape[0]
        q = [mp.mpf(0)] * d
        for ak, m in zip(a, self.M, strict=True):
            q = _add(q, _scale(ak, m))
        for bk, m in zip(b, self.N, strict=True):
            q = _add(q, _scale(bk, m))
        return q

    def energy(self, a):
        self.count += 1
        model = self.model
        if not self.rigid.size:  # no constraint to hold: the constrained motions stay at 0
            return model.energy(self._q(a, [mp.mpf(0)] * len(self.N)))
        b = self._constrained(a)
        return model.energy(self._q(a, b))

    def _constrained(self, a):
        """The constraints' coordinates b with every rigid overlap zero (Newton)."""
        model, rigid = self.model, self.rigid
        c = len(self.N)
        b = list(self.b) if self.b is not None else [mp.mpf(0)] * c

        def residual(bb):
            R, t = model.pose(self._q(a, bb))
            return [model.pairs[j].overlap(R, t, model.dps) for j in rigid]

        step = mp.mpf(10) ** (-(model.dps // 2))
        tiny = mp.mpf(10) ** (-model.dps + 5)
        for _ in range(40):
            r0 = residual(b)
            J = mp.matrix(len(rigid), c)
            for k in range(c):
                bp = list(b)
                bp[k] += step
                rp = residual(bp)
                for i in range(len(rigid)):
                    J[i, k] = (rp[i] - r0[i]) / step
            delta = mp.lu_solve(J, mp.matrix(r0))
            b = [x - y for x, y in zip(b, delta, strict=True)]
            if max(abs(v) for v in delta) < tiny * max(1, max(abs(v) for v in b)):
                break
        else:  # pragma: no cover - the constraints are regular at rest
            raise Unsupported("the rigid contacts' constraints could not be solved")
        self.b = b
        return b


# --- Taylor coefficients from a symmetric stencil ------------------------------------


@dataclass(frozen=True)
class Coefficients:
    """Taylor coefficients of f(s) - f(0), with error bounds (floats)."""

    c: tuple  # c1, c2, c3, c4
    error: tuple  # their bounds


@functools.lru_cache(maxsize=256)
def _stencil(h_mpf, offset: int, count: int, prec: int):
    """The inverse of the interpolation matrix of :func:`taylor` and its rows' absolute sums,
    at the precision ``prec`` they are computed at. One grasp's analysis fits many curves
    with one step ``h`` (each inversion took longer than the rest of the fit): kept, the same
    numbers."""
    with mp.workprec(prec):
        h = mp.mpf(h_mpf)
        V = mp.matrix(count, count)
        for j in range(count):
            for k in range(count):
                V[j, k] = ((j + 1) * h) ** (2 * k + 1 + offset)
        inverse = V**-1
        amplify = [mp.fsum(abs(inverse[k, j]) for j in range(count)) for k in range(count)]
    return inverse, amplify


def taylor(f, h, pairs: int = PAIRS, rounding=0.0, reset=None) -> Coefficients:
    """The coefficients of s, s^2, s^3, s^4 of ``f(s) - f(0)`` (f of an mpf, mpf values).

    f is sampled at ``+-j h``, j = 1 .. ``pairs``; the even and odd parts are each the
    interpolating polynomial in s^2 (degree ``pairs``). The error of each coefficient is
    the difference from the fit on ``pairs - 1`` points plus the samples' rounding
    (``rounding``, absolute) amplified by the stencil. ``reset()`` is called before each
    sweep (a Newton solve's warm start begins again at rest).
    """
    h = mp.mpf(h)
    f0 = f(mp.mpf(0))
    plus, minus = [], []
    for sign, out in ((1, plus), (-1, minus)):
        if reset is not None:
            reset()
        for j in range(1, pairs + 1):
            out.append(f(sign * j * h))
    even = [(a + b) / 2 - f0 for a, b in zip(plus, minus, strict=True)]
    odd = [(a - b) / 2 for a, b in zip(plus, minus, strict=True)]

    def solve(values, offset, count):
        inverse, amplify = _stencil(h._mpf_, offset, count, mp.mp.prec)
        x = inverse * mp.matrix(values[:count])
        return [x[k] for k in range(count)], amplify

    odd_full, odd_amp = solve(odd, 0, pairs)  # c1, c3, ...
    odd_less, _ = solve(odd, 0, pairs - 1)
    even_full, even_amp = solve(even, 1, pairs)  # c2, c4, ...
    even_less, _ = solve(even, 1, pairs - 1)
    c = (odd_full[0], even_full[0], odd_full[1], even_full[1])
    less = (odd_less[0], even_less[0], odd_less[1], even_less[1])
    amp = (odd_amp[0], even_amp[0], odd_amp[1], even_amp[1])
    error = tuple(float(abs(a - b) + 2 * rounding * m) for a, b, m in zip(c, less, amp,
                                                                           strict=True))
    return Coefficients(tuple(float(x) for x in c), error)


# --- homogeneous forms on the zero space ---------------------------------------------


def _exponents(r: int, p: int) -> list:
    """Exponents of the monomials of degree p in r variables."""
    if r == 1:
        return [(p,)]
    return [(k,) + rest for k in range(p, -1, -1) for rest in _exponents(r - 1, p - k)]


def _lattice(r: int, p: int) -> list:
    """Directions n / |n| over the exponents of degree p: unisolvent for such forms."""
    return [np.array(e, dtype=float) / np.linalg.norm(e) for e in _exponents(r, p)]


def _monomials(u, exps):
    return np.array([np.prod(np.asarray(u) ** np.asarray(e)) for e in exps])


@dataclass(frozen=True)
class Form:
    """A homogeneous polynomial on R^r: ``sum coef * u^exponent``."""

    exponents: list
    coef: np.ndarray

    def __call__(self, u):
        return float(_monomials(u, self.exponents) @ self.coef)

    def gradient(self, u):
        u = np.asarray(u, dtype=float)
        g = np.zeros(u.size)
        for e, c in zip(self.exponents, self.coef, strict=True):
            for i in range(u.size):
                if e[i]:
                    lowered = list(e)
                    lowered[i] -= 1
                    g[i] += c * e[i] * np.prod(u ** np.asarray(lowered))
        return g


def fit_form(directions, values, p: int) -> tuple[Form, float]:
    """The form of degree p through ``values`` at unit ``directions`` (least squares), and
    the largest residual."""
    r = len(directions[0])
    exps = _exponents(r, p)
    A = np.array([_monomials(u, exps) for u in directions])
    coef, *_ = np.linalg.lstsq(A, np.asarray(values, dtype=float), rcond=None)
    residual = float(np.max(np.abs(A @ coef - values))) if len(values) else 0.0
    return Form(exps, coef), residual


def _circle_critical(form) -> list:
    """Unit vectors of every critical point of a binary form on the unit circle: the real
    roots of :math:`x Q_y - y Q_x` (a form of the same degree), found as polynomial roots
    in t = y / x and refined by Newton, plus x = 0 where that is one."""
    p = sum(form.exponents[0])
    # Coefficients of R(1, t) = Q_y(1, t) - t Q_x(1, t), by powers of t.
    poly = np.zeros(p + 1)
    for (a, b), c in zip(form.exponents, form.coef, strict=True):
        if b:
            poly[b - 1] += c * b
        if a:
            poly[b + 1] -= c * a
    out = [np.array([0.0, 1.0])]
    trimmed = np.trim_zeros(poly[::-1], "f")
    if trimmed.size > 1:
        deriv = np.polyder(trimmed)
        for root in np.roots(trimmed):
            if abs(root.imag) > 1e-6 * max(1.0, abs(root)):
                continue
            t = root.real
            for _ in range(5):
                d = np.polyval(deriv, t)
                if d == 0:
                    break
                t -= np.polyval(trimmed, t) / d
            out.append(np.array([1.0, t]) / math.hypot(1.0, t))
    return out


def _sphere_minimum(form, r: int, starts: int = 400, seed: int = 0):
    """The smallest value of a homogeneous form on the unit sphere of R^r and where.

    r = 1: the two points. r = 2: the least of its values at every critical point on the
    circle (:func:`_circle_critical`): exact up to the roots' precision. r >= 3: projected
    gradient descent from ``starts`` random starts (a search, not a proof).
    """
    if r == 1:
        return min(((form(np.array([s])), np.array([s])) for s in (1.0, -1.0)),
                   key=lambda vu: vu[0])
    if r == 2:
        points = _circle_critical(form)
        points += [-u for u in points]
        return min(((form(u), u) for u in points), key=lambda vu: vu[0])
    rng = np.random.default_rng(seed)
    best = (math.inf, None)
    for _ in range(starts):
        u = rng.normal(size=r)
        u /= np.linalg.norm(u)
        step = 0.1
        value = form(u)
        for _ in range(300):
            g = form.gradient(u)
            g = g - (g @ u) * u
            if np.linalg.norm(g) < 1e-14 * max(1.0, abs(value)):
                break
            while step > 1e-16:
                trial = u - step * g / max(np.linalg.norm(g), 1e-300)
                trial /= np.linalg.norm(trial)
                tv = form(trial)
                if tv < value:
                    u, value = trial, tv
                    step *= 1.5
                    break
                step *= 0.5
            else:
                break
        if value < best[0]:
            best = (value, u)
    return best


# --- symmetric motions ---------------------------------------------------------------


def metric(positions) -> tuple[np.ndarray, np.ndarray]:
    r"""The RMS metric of twists about O: :math:`\xi^T G \eta` is the mean over the
    contacts of the dot product of their velocities (the verdict's norm of a motion).

    In space the turn about a line through every contact (which moves none) keeps the
    verdict's floor (:func:`graspnb.model.spatial.turn_scale`).

    Returns
    -------
    G : numpy.ndarray, shape (d, d)  [1, mm, mm^2]
    N : numpy.ndarray, shape (d, d)
        Dimensionless coordinates of a twist, :math:`G = L^2 N^T N` (L the RMS spread):
        its velocity at the centroid and its turn times the spread, over the spread. In them
        a grasp of any size and place is as well conditioned as one of 1 mm at O.
    """
    from .grasp import centroid_and_length

    p = np.asarray(positions, dtype=float)
    c, L = centroid_and_length(p[None])
    c, L = c[0], float(L[0])
    if p.shape[1] == 2:
        B = np.array([[1.0, 0.0, -c[1]], [0.0, 1.0, c[0]], [0.0, 0.0, L]])
    else:
        from .spatial import turn_scale

        turn, _ = turn_scale((p - c)[None], np.array([L]))
        B = np.zeros((6, 6))
        B[:3, :3] = np.eye(3)
        B[:3, 3:] = -np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
        B[3:, 3:] = np.linalg.inv(turn[0])
    return B.T @ B, B / L


def _orthonormal(B, G, tol=1e-9) -> np.ndarray:
    """A G-orthonormal basis of the span of B's columns (dependent ones dropped)."""
    B = np.asarray(B, dtype=float)
    if B.size == 0:
        return np.zeros((G.shape[0], 0))
    Lc = np.linalg.cholesky(G)
    U, s, _ = np.linalg.svd(Lc.T @ B, full_matrices=False)
    keep = s > tol * max(s.max(), 1e-300)
    return np.linalg.solve(Lc.T, U[:, keep])


def _within(X, Z, G, tol) -> np.ndarray:
    """The directions of span(X) within angle ``tol`` of span(Z) (G metric), as a
    G-orthonormal basis in span(X)."""
    if X.shape[1] == 0 or Z.shape[1] == 0:
        return np.zeros((G.shape[0], 0))
    P = Z @ (Z.T @ G)  # G-orthogonal projector onto span(Z) (Z G-orthonormal)
    Lc = np.linalg.cholesky(G)
    R = Lc.T @ (X - P @ X)  # what each direction leaves outside span(Z)
    _, s, Vt = np.linalg.svd(R, full_matrices=True)
    s = np.r_[s, np.zeros(X.shape[1] - s.size)]
    keep = s <= tol
    return X @ Vt.T[:, keep] if keep.any() else np.zeros((G.shape[0], 0))


def _intersection(bases, d) -> np.ndarray:
    """The twists in the span of every basis (columns), computed exactly enough: the
    null space of the stacked complements, in the Euclidean metric (an intersection does
    not depend on it)."""
    rows = []
    for B in bases:
        B = np.asarray(B, dtype=float)
        if B.shape[1] == 0:
            return np.zeros((d, 0))
        Q, _ = np.linalg.qr(B)
        rows.append(np.eye(d) - Q @ Q.T)
    _, s, Vt = np.linalg.svd(np.vstack(rows))
    s = np.r_[s, np.zeros(d - s.size)]
    return Vt.T[:, s <= 1e-9]


def _bracket(a, b, d):
    """The Lie bracket of two twists ``(v_O, omega)``."""
    if d == 2:
        va, wa, vb, wb = a[:2], a[2], b[:2], b[2]
        return np.r_[wa * _perp(vb) - wb * _perp(va), 0.0]
    va, wa, vb, wb = a[:3], a[3:], b[:3], b[3:]
    return np.r_[np.cross(wa, vb) - np.cross(wb, va), np.cross(wa, wb)]


def _fmt(v, digits=4) -> str:
    return "(" + ", ".join(f"{x + 0.0:.{digits}g}" for x in np.round(v, 12)) + ")"


def _line(v) -> np.ndarray:
    """A unit direction of a line, its largest component positive (a slide either way)."""
    v = np.asarray(v, dtype=float) / np.linalg.norm(v)
    return v if v[int(np.argmax(np.abs(v)))] > 0 else -v


def describe(U, centres=(), d: int = 3, length: float = 1.0) -> str:
    """Twists ``(v_O, omega)`` (columns) in words: their slides, then their turns.

    d is the dimension of the space (2 or 3); ``length`` [mm] the grasp's size, which
    weighs a turn against a slide. ``centres`` are ``(point, name)`` pairs that name a
    turn's centre (the sphere's centre, the tip).
    """
    U = np.asarray(U, dtype=float)
    if U.shape[1] == 0:
        return ""
    move, turn = (slice(0, 2), slice(2, 3)) if d == 2 else (slice(0, 3), slice(3, 6))
    # The slides: the twists without rotation; the turns: the rest, their slides taken out.
    _, sv, Vt = np.linalg.svd(length * U[turn], full_matrices=True)
    scale = max(float(np.abs(U[move]).max()), float(np.abs(length * U[turn]).max()))
    rank = int(np.sum(sv > 1e-9 * scale))
    slides = U @ Vt[rank:].T
    turns = U @ Vt[:rank].T
    if slides.shape[1]:
        Q, _ = np.linalg.qr(slides[move])
        turns[move] -= Q @ (Q.T @ turns[move])
    parts = []
    k = slides.shape[1]
    if k == 1:
        parts.append(f"slides along {_fmt(_line(slides[move, 0]))}")
    elif k == 2 and d == 3:
        n = np.cross(slides[:3, 0], slides[:3, 1])
        parts.append(f"slides in the plane normal to {_fmt(_line(n))}")
    elif k:
        parts.append("translates freely")

    def named(c):
        for point, name in centres:
            if np.linalg.norm(np.asarray(point) - c) <= 1e-6 * max(length, np.linalg.norm(c)):
                return f" ({name})"
        return ""

    def cross(w):
        return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])

    if rank:
        # A common centre c of the turns: v + omega x c = 0 for each.
        if d == 2:
            A = np.vstack([u[2] * np.array([[0.0, -1.0], [1.0, 0.0]]) for u in turns.T])
        else:
            A = np.vstack([cross(u[3:]) for u in turns.T])
        b = -np.concatenate([u[move] for u in turns.T])
        c, *_ = np.linalg.lstsq(A, b, rcond=None)
        common = np.linalg.norm(A @ c - b) <= 1e-9 * max(np.linalg.norm(b), float(
            np.abs(A).max()) * max(length, float(np.linalg.norm(c))))
        if common and (d == 2 or rank == 3):
            parts.append(f"turns about {_fmt(c)}{named(c)}")
        elif common and rank == 1:
            a = _line(turns[3:, 0])
            parts.append(f"turns about the axis along {_fmt(a)} through {_fmt(c)}{named(c)}")
        else:
            for u in turns.T:
                v, w = u[move], u[turn]
                if d == 2:
                    centre = np.array([-v[1], v[0]]) / w[0]
                    parts.append(f"turns about {_fmt(centre)}{named(centre)}")
                    continue
                ww = float(w @ w)
                centre = np.cross(w, v) / ww
                pitch = float(w @ v) / ww
                what = "turns" if abs(pitch) < 1e-9 * max(1.0, np.linalg.norm(centre)) else (
                    f"screws ({pitch:.4g} mm/rad)")
                parts.append(f"{what} about the axis along {_fmt(_line(w))} through "
                             f"{_fmt(centre)}{named(centre)}")
    return " and ".join(parts)


def _exact_span(vectors):
    """An orthonormal (Euclidean) basis of the span of mpmath vectors (Gram-Schmidt twice)."""
    basis = []
    for v in vectors:
        w = list(v)
        for _ in range(2):
            for b in basis:
                w = _sub(w, _scale(_dot(w, b), b))
        size = mp.sqrt(_dot(w, w))
        if size > mp.mpf(10) ** (-(mp.mp.dps // 2)) * max(1, mp.sqrt(_dot(v, v))):
            basis.append(_scale(1 / size, w))
    return basis


def _exact_intersection(twist_sets, size):
    """The twists in every span (mpmath): the null space of the sum of the complements'
    projectors, by a symmetric eigensolver at the working precision."""
    # Entry by entry in lists (mpmath's matrix indexing cost more than the arithmetic), in the
    # order that summing whole matrices took: the same numbers. Symmetric: q_i q_j = q_j q_i.
    zero, one = mp.mpf(0), mp.mpf(1)
    M = [[zero] * size for _ in range(size)]
    for T in twist_sets:
        span = _exact_span(T)
        for i in range(size):
            for j in range(i, size):
                p = zero
                for q in span:
                    p = p + q[i] * q[j]
                M[i][j] = M[i][j] + ((one if i == j else zero) - p)
                M[j][i] = M[i][j]
    values, vectors = mp.eigsy(mp.matrix(M))
    small = mp.mpf(10) ** (-(mp.mp.dps // 2))
    return [[vectors[i, k] for i in range(size)] for k in range(size) if abs(values[k]) < small]


def _exact_bracket(a, b, d):
    """:func:`_bracket` in mpmath."""
    if d == 2:
        return [a[2] * -b[1] - b[2] * -a[1], a[2] * b[0] - b[2] * a[0], mp.mpf(0)]
    va, wa, vb, wb = a[:3], a[3:], b[:3], b[3:]
    return _sub(_cross(wa, vb), _cross(wb, va)) + _cross(wa, wb)


def _exact_symmetries(fingers, objects, patterns, d, N):
    """The exact twists of each chosen pattern's intersection, their span and brackets
    (mpmath), worked out in the dimensionless coordinates ``N`` (:func:`metric`)."""
    size = 3 if d == 2 else 6
    k = 2 if d == 2 else 3
    rows = [_mp(row) for row in N]
    scale = mp.mpf(float(N[0, 0]))  # N = [[I / L, A], [0, S]]: solved by its blocks
    A = [row[k:] for row in rows[:k]]
    S = mp.matrix([row[k:] for row in rows[k:]])

    def to(xi):
        return [_dot(row, xi) for row in rows]

    def back(x):
        w = [v for v in mp.lu_solve(S, mp.matrix(x[k:]))]
        return [(x[i] - _dot(A[i], w)) / scale for i in range(k)] + w

    surfaces = {"finger": fingers, "object": objects}
    found = []
    for pattern in patterns:
        found += _exact_intersection([[to(t) for t in surfaces[side][i].exact_twists(d)]
                                      for i, side in enumerate(pattern)], size)
    basis = _exact_span(found)
    for _ in range(size):
        extra = [to(_exact_bracket(back(a), back(b), d))
                 for a, b in itertools.combinations(basis, 2)]
        grown = _exact_span(basis + extra)
        if len(grown) == len(basis):
            break
        basis = grown
    return [back(x) for x in basis]


# --- zero directions -----------------------------------------------------------------


def term_sizes(grasps, index: int, modes, active=None) -> np.ndarray:
    """The magnitude of the terms summed into each mode's stiffness [N/mm], entrywise:
    the scale that decides whether its eigenvalue is zero to rounding.

    ``modes`` (d, f) about O. Computed about the contacts' centroid (no digits lost to a
    far O).
    """
    from .spatial import transformation_array

    c, L = grasps.reference()
    c, L = c[index], float(L[index])
    if active is not None:
        active = np.broadcast_to(np.asarray(active, dtype=bool), grasps.preload.shape)
    G, springs = grasps.contact_terms(active)
    G, springs = np.abs(G[index]), springs[index]
    if grasps.dimension == 2:
        T = grasps.transformations("centroid")[index]
        about = np.vstack([modes[0] - modes[2] * c[1], modes[1] + modes[2] * c[0],
                           L * modes[2]])
    else:
        T = transformation_array(grasps.position[index] - c, grasps.frames()[index])
        about = np.vstack([modes[:3] + np.cross(modes[3:].T, c).T, modes[3:]])
    local = np.abs(np.einsum("nij,jf->nif", T, about))
    preload = np.einsum("nif,nij,njf->f", local, G, local)
    k = np.where(np.isfinite(springs), springs, 0.0)
    return preload + np.einsum("ni,nif->f", k, local**2)


def zero_directions(grasps, verdicts, index: int, active=None
                    ) -> tuple[np.ndarray, np.ndarray, float]:
    """Which of a marginal grasp's modes have a zero eigenvalue to rounding.

    Returns
    -------
    zero : numpy.ndarray of bool, shape (dof,)
        Mode 0 always (the verdict is marginal), and every mode whose eigenvalue is within
        :data:`ZERO_ROUNDING` rounding units of its :func:`term_sizes`.
    sizes : numpy.ndarray, shape (dof,)  [N/mm]
    angle : float  [rad]
        How far the rounding of K may turn the zero space: its eigenvalues' size (or
        rounding) over the smallest positive one.
    """
    dof = int(verdicts.dof[index])
    lam = np.asarray(verdicts.eigenvalues[index][:dof], dtype=float)
    modes = np.asarray(verdicts.modes[index][:, :dof], dtype=float)
    sizes = term_sizes(grasps, index, modes, active)
    _, L = grasps.reference()
    far = 1.0 + float(np.max(np.linalg.norm(grasps.position[index], axis=-1))) / float(
        L[index])
    rounding = ZERO_ROUNDING * _EPS * far * sizes
    zero = (np.abs(lam) <= rounding) | (np.abs(lam) <= abs(lam[0]))
    zero[0] = True
    positive = lam[~zero]
    scale = np.maximum(np.abs(lam[zero]), 10 * _EPS * far * sizes[zero])
    angle = float(np.max(scale) / np.min(positive)) if positive.size else 0.0
    return zero, sizes, max(angle, 10 * _EPS)


# --- the result ----------------------------------------------------------------------


@dataclass(frozen=True)
class HigherOrder:
    """The zero directions of a marginal grasp, classified and decided beyond second order.

    Attributes
    ----------
    status : str
        ``'stable at fourth order'``, ``'neutral (symmetry)'``, ``'unstable'`` or (still)
        ``'marginal'``.
    reason : str
        In words, naming the order and the motion.
    order : int or None
        The order that decides: 3 or 4 (None: a symmetry alone, or undecided).
    zero_motions : numpy.ndarray, shape (d, r)
        The zero directions about O (1 mm RMS contact motion each), as the verdict gave
        them.
    symmetric : numpy.ndarray, shape (d, k)
        The exact symmetries among them (twists about O, 1 mm RMS each).
    symmetry_words : str
        Those motions in words, with the surfaces that keep them.
    symmetry_residual : float  [N mm]
        The largest change of the exact energy along finite symmetric motions (screws).
    cubic : float  [N/mm^2]
        The largest cubic coefficient of the reduced energy over the non-symmetric zero
        directions (nan when there are none).
    cubic_bound : float  [N/mm^2]
        What it is known to: below it the cubic term counts as zero.
    quartic : float  [N/mm^3]
        The reduced quartic coefficient (its least value on the unit sphere of those
        directions): the energy is ``quartic * s^4`` along ``direction`` and the best
        nearby curve.
    quartic_bound : float  [N/mm^3]
    direction : numpy.ndarray, shape (d,), or None
        The decisive zero direction about O (1 mm RMS): the least quartic, or the falling
        cubic.
    curve : numpy.ndarray, shape (d,), or None
        The best nearby curve's second-order part [per mm]: the motion is ``s direction'
        + s^2 curve`` in coordinates that turn about the contacts' centroid, with
        ``direction'`` the direction about that point.
    surfaces : str
        Which surfaces the exact energy took: the outline, or the osculating ones.
    consistency : float
        The exact energy's second-order terms against K's eigenvalues, relative to the
        largest.
    evaluations : int
        How many times the exact energy was evaluated.
    seconds : float
    """

    status: str
    reason: str
    order: int | None = None
    zero_motions: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    symmetric: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    symmetry_words: str = ""
    symmetry_residual: float = math.nan
    cubic: float = math.nan
    cubic_bound: float = math.nan
    quartic: float = math.nan
    quartic_bound: float = math.nan
    direction: np.ndarray | None = None
    curve: np.ndarray | None = None
    surfaces: str = ""
    consistency: float = math.nan
    evaluations: int = 0
    seconds: float = 0.0

    @property
    def stable(self) -> bool:
        """Only a strict minimum at fourth order is stable (a symmetry is not a return)."""
        return self.status == FOURTH_ORDER

    def as_dict(self) -> dict:
        """Plain numbers and lists (the JSON report); ``nan`` as None."""
        def plain(v):
            if isinstance(v, np.ndarray):
                return (np.round(v, 12) + 0.0).tolist()
            if isinstance(v, float) and not math.isfinite(v):
                return None
            return v
        return {name: plain(getattr(self, name)) for name in (
            "status", "reason", "order", "zero_motions", "symmetric", "symmetry_words",
            "symmetry_residual", "cubic", "cubic_bound", "quartic", "quartic_bound",
            "direction", "curve", "surfaces", "consistency", "evaluations", "seconds")}


# --- the surfaces of a grasp, and its exact energy -----------------------------------


def contact_surfaces(grasps, index: int = 0, outline=None) -> tuple[list, list, str, float]:
    """Every contact's finger and object surface, taken as exact.

    Returns
    -------
    fingers, objects : list of Surface
    words : str
        Which surfaces were taken (for the report).
    gap : float
        The contacts' largest disagreement with the outline (0 without one).
    """
    from .curvature import radius_from_curvature

    d = grasps.dimension
    fingers, objects, gap = [], [], 0.0
    for j in range(grasps.n_contacts):
        p, n = grasps.position[index, j], grasps.direction[index, j]
        if d == 2:
            fr = float(radius_from_curvature(grasps.finger_curvature[index, j]))
            orad = float(radius_from_curvature(grasps.object_curvature[index, j]))
            fa = oa = None
        else:
            fr, orad = grasps.finger_radii[index, j], grasps.object_radii[index, j]
            fa, oa = grasps.finger_axis[index, j], grasps.object_axis[index, j]
        fingers.append(osculating_surface(p, n, fr, fa, finger=True))
        if outline is not None:
            try:
                surface, g = outline_surface(outline, p, n)
            except Unsupported as err:
                raise Unsupported(f"contact {j + 1}: {err}") from None
            objects.append(surface)
            gap = max(gap, g)
        else:
            objects.append(osculating_surface(p, n, orad, oa, finger=False))

    def kinds(surfaces):
        return ", ".join(sorted({_words(s, d) for s in surfaces}))

    finger_words = f"fingers: the surfaces their radii describe, taken as exact ({kinds(fingers)})"
    if outline is not None:
        kind = outline.kind.replace("_", " ")
        found = kinds(objects)
        article = "an" if kind[0] in "aeiou" else "a"
        words = f"object: its outline, {article} {kind}" + (f" ({found})" if found != _words(
            objects[0], d) or kind not in found else "") + "; "
    else:
        shape = "osculating circles" if d == 2 else "osculating surfaces"
        words = f"object: no outline given, its {shape} taken as exact ({kinds(objects)}); "
    return fingers, objects, words + finger_words, gap


def exact_energy(grasps, index: int = 0, outline=None, dps: int | None = None) -> ExactEnergy:
    """The :class:`ExactEnergy` of one grasp of an array (surfaces of
    :func:`contact_surfaces`)."""
    fingers, objects, _, _ = contact_surfaces(grasps, index, outline)
    return ExactEnergy(grasps.dimension, tuple(fingers), tuple(objects),
                       np.asarray(grasps.direction[index]), np.asarray(grasps.stiffness[index]),
                       np.asarray(grasps.preload[index]), _digits(grasps, index) if dps is None
                       else dps)


def _digits(grasps, index) -> int:
    c, L = grasps.reference()
    far = 1.0 + float(np.max(np.abs(grasps.position[index]))) / float(L[index])
    return DIGITS + int(math.ceil(math.log10(far)))


def _radii(grasps, index, active) -> np.ndarray:
    """The finite nonzero radii [mm] of the kept contacts' surfaces, as magnitudes."""
    if grasps.dimension == 2:
        K = np.concatenate([grasps.finger_curvature[index][active],
                            grasps.object_curvature[index][active]])
        K = np.abs(K[np.isfinite(K) & (K != 0)])
        return 1.0 / K
    R = np.abs(np.concatenate([np.ravel(grasps.finger_radii[index][active]),
                               np.ravel(grasps.object_radii[index][active])]))
    return R[np.isfinite(R) & (R != 0)]


def _length_scale(grasps, index) -> float:
    """The grasp's smallest length [mm]: its contacts' RMS spread, its finite radii."""
    _, L = grasps.reference()
    lengths = [float(L[index])]
    if grasps.dimension == 2:
        for K in (grasps.finger_curvature[index], grasps.object_curvature[index]):
            lengths += [1.0 / abs(k) for k in K if np.isfinite(k) and k != 0]
    else:
        for R in (grasps.finger_radii[index], grasps.object_radii[index]):
            lengths += [abs(r) for r in np.ravel(R) if np.isfinite(r) and r != 0]
    return min(lengths)


class _Reset:
    def __init__(self, free):
        self.free = free

    def __call__(self):
        for pair in self.free.model.pairs:
            pair.params = None
        self.free.b = None


def _motion_text(v) -> str:
    return str((np.round(v, 6) + 0.0).tolist())


def analyse(grasps, verdicts, index: int = 0, outline=None, active=None) -> HigherOrder:
    """The zero directions of one marginal grasp, classified and decided (see the module).

    Parameters
    ----------
    grasps : GraspArray or SpatialGraspArray
    verdicts : StabilityArray
        Their verdicts with the spectrum (eigenvalues and modes).
    index : int
        The grasp.
    outline : graspnb.model.outlines.Outline, optional
        The object's exact outline (else its osculating surfaces are taken as exact).
    active : array_like of bool, shape (n,), optional
        The contacts to keep (default all): the others are left out of the energy, as
        the verdict left them out.

    Returns
    -------
    HigherOrder
        Status ``'marginal'`` with the reason when nothing could be decided.
    """
    start = time.perf_counter()
    active = (np.ones(grasps.n_contacts, dtype=bool) if active is None
              else np.asarray(active, dtype=bool))
    try:
        return _analyse(grasps, verdicts, int(index), outline, active, start)
    except Unsupported as err:
        return HigherOrder("marginal", f"not decided beyond second order: {err}",
                           seconds=time.perf_counter() - start)
    except (ArithmeticError, np.linalg.LinAlgError) as err:  # pragma: no cover - a guard
        # A verdict is never lost to the step beyond it: undecided, with what went wrong.
        return HigherOrder("marginal", f"not decided beyond second order: the exact energy "
                           f"could not be expanded ({type(err).__name__}: {err})",
                           seconds=time.perf_counter() - start)


def _analyse(grasps, verdicts, i, outline, active, start) -> HigherOrder:
    d = grasps.dimension
    size = 3 if d == 2 else 6
    dof = int(verdicts.dof[i])
    lam = np.asarray(verdicts.eigenvalues[i][:dof], dtype=float)
    modes = np.asarray(verdicts.modes[i][:, :dof], dtype=float)
    rigid = np.flatnonzero(np.isinf(grasps.stiffness[i]) & active)
    springs = np.abs(grasps.stiffness[i][active & np.isfinite(grasps.stiffness[i])])
    springs = springs[springs > 0]
    if springs.size > 1 and springs.max() >= STIFF_RATIO * springs.min():
        # The verdict took such springs out as limits; their energy beside the soft ones
        # would need the precision of their ratio at every step of the expansion.
        raise Unsupported(f"springs of {springs.max():.3g} and {springs.min():.3g} N/mm (a "
                          f"ratio of {STIFF_RATIO:.0e} or more) are not expanded: give the "
                          "stiff ones as rigid (stiffness = inf)")
    radii = _radii(grasps, i, active)
    _, L = grasps.reference()
    far = radii[(radii >= STIFF_RATIO * L[i]) | (radii <= L[i] / STIFF_RATIO)]
    if far.size:
        raise Unsupported(f"a surface radius of {far[0]:.3g} mm against a grasp of size "
                          f"{L[i]:.3g} mm (a ratio of {STIFF_RATIO:.0e} or more) is not "
                          "expanded: give nearly flat surfaces as flat and sharp ones as "
                          "pointed")
    if rigid.size > size - dof:
        raise Unsupported(f"{rigid.size} rigid contacts fix only {size - dof} motions: "
                          "redundant constraints are not expanded")
    fingers, objects, surfaces, gap = contact_surfaces(grasps, i, outline)
    keep = np.flatnonzero(active)
    fingers, objects = [fingers[j] for j in keep], [objects[j] for j in keep]
    zero, sizes, angle = zero_directions(grasps, verdicts, i, active)
    G, N = metric(grasps.position[i])
    Zm = modes[:, zero]
    tol = max(SYMMETRY_TOLERANCE, 100.0 * angle, 10.0 * gap)
    dps = _digits(grasps, i)
    with mp.workdps(dps):
        model = ExactEnergy(d, tuple(fingers), tuple(objects),
                            np.asarray(grasps.direction[i][keep]),
                            np.asarray(grasps.stiffness[i][keep]),
                            np.asarray(grasps.preload[i][keep]), dps)
        U, kept_by, patterns = _symmetric_part(fingers, objects, Zm, N, tol, d)
        ell = _length_scale(grasps, i)
        residual = _symmetry_residual(model, U, ell, d) if U else math.nan
        # A symmetry must show on the exact energy: along a finite screw it may change by
        # no more than the data's rounding (the surfaces, given per contact, agree to it).
        work = float(np.sum(grasps.preload[i][keep])) * ell / 100.0
        if U and not residual <= SYMMETRY_RESIDUAL * work:
            U, kept_by, residual = [], [], math.nan
        Uf = (np.array([[float(x) for x in u] for u in U]).T if U else np.zeros((size, 0)))
        if U:
            Uf = Uf / np.sqrt(np.einsum("ik,ij,jk->k", Uf, G, Uf))
        centres = [(s.centre(), f"the {_words(s, d)}'s centre" if not isinstance(s, Point)
                    else "a vertex" if s in objects else "the tip") for s in objects + fingers
                   if s.centre() is not None]
        _, L = grasps.reference()
        words = describe(Uf, centres, d, float(L[i]))
        kept = _kept_words(kept_by, keep + 1)
        # The non-symmetric zero directions, in the free modes' coordinates.
        Za = np.flatnonzero(zero)
        if Uf.shape[1]:
            AU = (modes.T @ G @ Uf)[Za]
            Q, _ = np.linalg.qr(AU)
            rest = np.eye(Za.size) - Q @ Q.T
            w, V = np.linalg.eigh(rest)
            Wz = V[:, w > 0.5]
        else:
            Wz = np.eye(Za.size)
        Wa = np.zeros((dof, Wz.shape[1]))
        Wa[Za] = Wz
        positive = np.flatnonzero(~zero)
        base = dict(zero_motions=Zm, symmetric=Uf, symmetry_words=_join(words, kept),
                    symmetry_residual=residual, surfaces=surfaces)
        named = (words, kept)
        if Wa.shape[1] == 0:
            reason = (f"neutral (symmetry): the object {words} freely, an exact symmetry of "
                      f"the surfaces (kept by {kept}): the energy is unchanged along the whole "
                      f"motion (to {residual:.1e} N mm along finite screws), so nothing resists "
                      f"it and nothing brings it back; positive definite on the other "
                      f"{positive.size} DOF")
            return HigherOrder(NEUTRAL, reason, None, **base, consistency=0.0,
                               seconds=time.perf_counter() - start)
        # About the contacts' centroid a turn moves them by its arc, not by the arc of a far
        # O: the energy along a line then has no large second-order drift to cancel.
        centre = grasps.reference()[0][i]
        model.centre = centre
        about = _about(centre, d)
        normal_space = _complement(modes, G)
        free = _Free(model, about @ modes, about @ normal_space)
        h = STEP * ell
        rounding = float(10.0 ** (-(dps - 3)) * np.sum(grasps.preload[i]) * (
            float(np.max(np.abs(grasps.position[i]))) + ell))
        # The data's own rounding (every number to 1 ulp) moves the cubic and quartic terms
        # by about that much of the grasp's stiffness per length and per length squared.
        _, L = grasps.reference()
        far = 1.0 + float(np.max(np.abs(grasps.position[i]))) / float(L[i])
        data = ZERO_ROUNDING * _EPS * far * float(max(np.max(sizes), np.max(np.abs(lam))))
        # An overflow (springs or radii far beyond the rest) is no answer: analyse reports it.
        with np.errstate(over="raise", invalid="raise", divide="raise"):
            found = _reduce(free, Wa, positive, lam, h, rounding, angle, gap, ell, data)
        found["curve_q"] = about @ modes @ found["y"]
    return _verdict(found, base, named, grasps, modes, Wa, residual, positive.size, free.count,
                    gap, start)


def _join(words, kept):
    return f"{words} (kept by {kept})" if words else ""


def _kept_words(kept_by, numbers_from_1) -> str:
    """Which surface keeps each contact's energy, grouped: 'the object's sphere at every
    contact', 'the finger's plane at contacts 1, 2; ...' (contacts as the file counts them)."""
    if not kept_by:
        return ""
    groups = {}
    for j, what in zip(numbers_from_1, kept_by, strict=True):
        groups.setdefault(what, []).append(int(j))

    def numbers(js):
        return "every contact" if len(js) == len(kept_by) == len(numbers_from_1) and (
            len(kept_by) == max(numbers_from_1)) else (
            "contact " + ", ".join(map(str, js)) if len(js) == 1
            else "contacts " + ", ".join(map(str, js)))

    return "; ".join(f"the {what.split(' ', 1)[0]}'s {what.split(' ', 1)[1]} at "
                     f"{numbers(js)}" for what, js in groups.items())


def _symmetric_part(fingers, objects, Zm, N, tol, d):
    """The exact symmetric twists (mpmath), the surfaces that keep them, and the choice
    patterns they came from; the search in the dimensionless coordinates ``N``
    (:func:`metric`), where the RMS metric is Euclidean."""
    d_size = N.shape[0]
    G = np.eye(d_size)
    Zm = _orthonormal(N @ Zm, G)
    spaces = [(np.eye(d_size), [])]
    for f, o in zip(fingers, objects, strict=True):
        grown = []
        for X, chosen in spaces:
            for side, surface in (("finger", f), ("object", o)):
                T = N @ surface.twists(d)
                if T.shape[1] == 0:
                    continue
                Y = _intersection([X, T], d_size)
                if Y.shape[1] == 0 or _within(_orthonormal(Y, G), Zm, G, tol).shape[1] == 0:
                    continue
                grown.append((Y, chosen + [(side, surface)]))
        # Keep the largest spaces only: a space inside another adds nothing after it.
        grown.sort(key=lambda yc: -yc[0].shape[1])
        spaces = []
        for Y, chosen in grown:
            if not any(_intersection([Y, S], d_size).shape[1] == Y.shape[1] for S, _ in spaces):
                spaces.append((Y, chosen))
        if not spaces:
            return [], [], []
    patterns = [[side for side, _ in chosen] for _, chosen in spaces]
    U = _exact_symmetries(fingers, objects, patterns, d, N)
    # Only what lies in the zero space (to the tolerance) counts.
    if U:
        Uf = N @ np.array([[float(x) for x in u] for u in U]).T
        inside = _within(_orthonormal(Uf, G), Zm, G, tol)
        if inside.shape[1] < Uf.shape[1]:
            return [], [], []
    best = spaces[0][1]
    kept_by = [f"{side} {_words(surface, d)}" for side, surface in best]
    return U, kept_by, patterns


def _symmetry_residual(model, U, ell, d) -> float:
    """The largest change of the exact energy along finite screws of the symmetric
    twists (each, and their sum), out to a motion of ``ell / 100`` RMS."""
    E0 = model.energy_of_pose(*model.pose([mp.mpf(0)] * (3 if d == 2 else 6)))
    worst = mp.mpf(0)
    twists = list(U) + ([[sum(x) for x in zip(*U, strict=True)]] if len(U) > 1 else [])
    for twist in twists:
        size = math.sqrt(sum(float(x) ** 2 for x in twist))
        for s in (ell / 100.0, -ell / 300.0):
            R, t = screw(twist, mp.mpf(s) / size, d)
            worst = max(worst, abs(model.energy_of_pose(R, t) - E0))
    return float(worst)


def screw(xi, s, d):
    """The pose ``(R, t)`` (mpmath) of the one-parameter group of the twist xi (mpmath
    ``(v_O, omega)``) at s: a screw about its axis, or a slide."""
    if d == 2:
        v, w = xi[:2], xi[2]
        if abs(w) < mp.mpf(10) ** (-(mp.mp.dps - 5)):
            return rotation_2d(mp.mpf(0)), _scale(s, v)
        c = [-v[1] / w, v[0] / w]
        R = rotation_2d(s * w)
        return R, _sub(c, _matvec(R, c))
    v, w = xi[:3], xi[3:]
    ww = _dot(w, w)
    if ww < mp.mpf(10) ** (-(mp.mp.dps - 5)):
        return rotation_3d([mp.mpf(0)] * 3), _scale(s, v)
    c = _scale(1 / ww, _cross(w, v))
    R = rotation_3d(_scale(s, w))
    return R, _add(_sub(c, _matvec(R, c)), _scale(s * _dot(w, v) / ww, w))


def _about(c, d) -> np.ndarray:
    """The map of twists about O to twists about c: ``v_c = v_O + omega x c``."""
    if d == 2:
        return np.array([[1.0, 0.0, -c[1]], [0.0, 1.0, c[0]], [0.0, 0.0, 1.0]])
    A = np.eye(6)
    A[:3, 3:] = -np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    return A


def _complement(modes, G):
    """A basis of the motions the rigid contacts fix: G-orthogonal to the free modes."""
    d, f = modes.shape
    if f == d:
        return np.zeros((d, 0))
    _, _, Vt = np.linalg.svd(modes.T @ G)
    return Vt[f:].T


@dataclass
class _Direction:
    """What the stencils found along one zero direction u (free-mode coordinates)."""

    u: np.ndarray
    c2: float
    c3: float
    c4: float  # of the line
    quartic: float  # reduced
    g: np.ndarray
    lam: np.ndarray  # the exact energy's stiffness along each positive mode
    e3: float
    e4: float


def _reduce(free, Wa, positive, lam, h, rounding, angle, gap, ell, data):
    """Lines and curves along the non-symmetric zero directions (columns of Wa)."""
    r = Wa.shape[1]
    reset = _Reset(free)
    delta = 1.0 / ell  # y = s^2 delta e_j: a curve bent on the grasp's own scale

    def along(u, y):
        def f(s):
            return free.energy([s * float(a) + s * s * float(b) for a, b in zip(u, y,
                                                                            strict=True)])
        return taylor(f, h, rounding=rounding, reset=reset)

    def direction(u):
        u = np.asarray(u, dtype=float)
        line = along(u, np.zeros_like(u))
        g = np.zeros(positive.size)
        exact_lam = np.zeros(positive.size)
        eg = np.zeros(positive.size)
        el = np.zeros(positive.size)
        for k, j in enumerate(positive):
            e = np.zeros_like(u)
            e[j] = delta
            plus, minus = along(u, e), along(u, -e)
            g[k] = (plus.c[3] - minus.c[3]) / delta
            exact_lam[k] = (plus.c[3] + minus.c[3] - 2 * line.c[3]) / delta**2
            eg[k] = (plus.error[3] + minus.error[3]) / delta
            el[k] = (plus.error[3] + minus.error[3] + 2 * line.error[3]) / delta**2
        lam_used = np.where(exact_lam > 0, exact_lam, lam[positive])
        correction = 0.125 * float(np.sum(g**2 / lam_used))
        quartic = line.c[3] - correction
        size4 = abs(line.c[3]) + correction
        e4 = (line.error[3] + float(np.sum(np.abs(g) * eg / (4 * lam_used)
                                         + 0.125 * g**2 * el / lam_used**2))
              + 4.0 * size4 * angle + 10.0 * size4 * gap + data / ell**2)
        gnorm = float(np.linalg.norm(g))
        e3 = (line.error[2] + 0.5 * gnorm * angle + 10.0 * (abs(line.c[2]) + gnorm) * gap
              + data / ell)
        return _Direction(u, line.c[1], line.c[2], line.c[3], quartic, g, exact_lam,
                          SAFETY * e3, SAFETY * e4)

    if r == 1:
        found = [direction(Wa[:, 0])]
        best = found[0]
        cubic_form = quartic_form = None
    else:
        # The simplex lattice of degree 4 is unisolvent for every form of degree 4 or less
        # (dehomogenised, for polynomials of that degree): it fixes the cubic form too.
        dirs = _lattice(r, 4)
        found = [direction(Wa @ v) for v in dirs]
        cubic_form, res3 = fit_form(dirs, [f.c3 for f in found], 3)
        quartic_form, res4 = fit_form(dirs, [f.quartic for f in found], 4)
        value, v = _sphere_minimum(quartic_form, r)
        if v is None:
            raise Unsupported("the quartic form has no finite value on the zero directions")
        best = direction(Wa @ v)
        best.e4 += SAFETY * res4
        for f in found:
            f.e3 += SAFETY * res3
    # The best nearby curve: y = -K^+ C[u, u, .] / 2 s^2, along which E = quartic s^4.
    y = np.zeros(best.u.size)
    y[positive] = -0.5 * best.g / np.where(best.lam > 0, best.lam, lam[positive])
    curve = along(best.u, y)
    consistency = _consistency(found + [best], lam, positive)
    return dict(found=found, best=best, curve=curve, y=y, consistency=consistency,
                cubic_form=cubic_form, quartic_form=quartic_form, r=r)


def _consistency(found, lam, positive) -> float:
    """The exact energy's stiffness along the modes against K's eigenvalues, relative to
    the largest: zero directions (2 c2) and the positive ones (from the curves)."""
    scale = float(np.max(np.abs(lam))) if lam.size else 1.0
    worst = 0.0
    for f in found:
        worst = max(worst, abs(2 * f.c2) / scale)
        if positive.size:
            worst = max(worst, float(np.max(np.abs(f.lam - lam[positive]))) / scale)
    return worst


def _verdict(found, base, named, grasps, modes, Wa, residual, n_positive, count, gap,
             start) -> HigherOrder:
    """The status and its reason from what the stencils found (see the module)."""
    best, r = found["best"], found["r"]
    seconds = time.perf_counter() - start
    motion = grasps.motion_text
    direction = modes @ best.u
    curve_q = found["curve_q"]
    common = dict(base, consistency=found["consistency"], evaluations=count, seconds=seconds,
                  curve=curve_q)
    if found["consistency"] > max(CONSISTENCY, 1e3 * gap):
        return HigherOrder("marginal", "not decided beyond second order: the exact surfaces "
                           f"do not reproduce the stiffness (off by {found['consistency']:.1e} "
                           "of the largest eigenvalue)", **common)
    cubic = max(found["found"], key=lambda f: abs(f.c3) - f.e3)
    symmetric = bool(base["symmetric"].shape[1])
    words, kept = named
    also = (f"; besides, the object {words} freely, an exact symmetry of the surfaces (kept "
            f"by {kept}; the energy unchanged to {residual:.1e} N mm)" if symmetric else "")
    others = f"; positive definite on the other {n_positive} DOF"
    if abs(cubic.c3) > cubic.e3:
        if r > 1:
            value, v = _sphere_minimum(found["cubic_form"], r)
            u = Wa @ v if v is not None else cubic.u * (-1.0 if cubic.c3 > 0 else 1.0)
        else:
            u = cubic.u * (-1.0 if cubic.c3 > 0 else 1.0)
        d = modes @ u
        reason = (f"unstable at third order: along the zero direction {motion} = "
                  f"{_motion_text(d)} about O the energy falls as {-abs(cubic.c3):.4g} s^3 "
                  f"N mm (s the RMS contact motion in mm; known to {cubic.e3:.1e})"
                  f"{also}{others}")
        return HigherOrder("unstable", reason, 3, cubic=abs(cubic.c3), cubic_bound=cubic.e3,
                           quartic=best.quartic, quartic_bound=best.e4, direction=d, **common)
    q, e4 = best.quartic, best.e4
    cubic_text = f"the cubic term zero to {cubic.e3:.1e} N/mm^2"
    along = (f"along the zero direction {motion} = {_motion_text(direction)} about O"
             + (" (the least over the zero directions' sphere)" if r > 1 else "")
             + " and the best nearby curve")
    values = dict(cubic=abs(cubic.c3), cubic_bound=cubic.e3, quartic=q, quartic_bound=e4,
                  direction=direction)
    if q > e4:
        if symmetric:
            reason = (f"neutral (symmetry): the object {words} freely, an exact symmetry of "
                      f"the surfaces (kept by {kept}; the energy unchanged to {residual:.1e} "
                      f"N mm along finite screws: nothing resists it); the other zero directions "
                      f"are stable at fourth order ({along} the energy is {q:+.4g} s^4 N mm, "
                      f"known to {e4:.1e}; {cubic_text}){others}")
            return HigherOrder(NEUTRAL, reason, 4, **values, **common)
        reason = (f"stable at fourth order: {along} the energy grows as {q:+.4g} s^4 N mm "
                  f"(s the RMS contact motion in mm; known to {e4:.1e}; {cubic_text}){others}")
        return HigherOrder(FOURTH_ORDER, reason, 4, **values, **common)
    if q < -e4:
        reason = (f"unstable at fourth order: {along} the energy falls as {q:+.4g} s^4 N mm "
                  f"(s the RMS contact motion in mm; known to {e4:.1e}; {cubic_text}){also}"
                  f"{others}")
        return HigherOrder("unstable", reason, 4, **values, **common)
    reason = (f"not decided beyond second order: {along} the fourth-order term {q:.3g} N/mm^3 "
              f"is zero within its error {e4:.1e} ({cubic_text}){also}")
    return HigherOrder("marginal", reason, None, **values, **common)


def decide(grasps, verdicts, indices, outline=None) -> list:
    """:func:`analyse` on the marginal grasps ``indices`` of a batch of verdicts.

    Where the verdict left unloaded contacts out (zero preload: free to separate), the
    energy leaves them out too; the grasp they belong to has at least that energy (a
    one-sided spring adds none where it opens, and a rigid one only restricts the motion),
    so only *stable at fourth order* carries over; anything else stays marginal.
    The verdicts need the spectrum (their modes).

    Returns
    -------
    list of HigherOrder, one per index
    """
    indices = np.asarray(indices, dtype=int)
    if indices.size and np.isnan(verdicts.modes[indices[0]][0, 0]):
        raise ValueError("verdicts must have the spectrum (assess_many with spectrum=True)")
    out = []
    for i in indices:
        unloaded = np.asarray(verdicts.unloaded[i], dtype=bool)
        if unloaded.any():
            result = analyse(grasps, verdicts, i, outline, ~unloaded)
            if result.status != FOURTH_ORDER:
                names = ", ".join(str(j + 1) for j in np.flatnonzero(unloaded))
                without = (result.reason if result.status == "marginal" else
                           f"without them the grasp is {result.status}")
                result = dataclasses.replace(result, status="marginal", order=None, reason=(
                    f"not decided beyond second order: the unloaded contact(s) {names} (zero "
                    f"preload) can separate, and {without}"))
            else:
                result = dataclasses.replace(result, reason=(
                    f"{result.reason} (unloaded contacts left out: they add no energy where "
                    "they separate)"))
        else:
            result = analyse(grasps, verdicts, i, outline)
        out.append(result)
    return out
