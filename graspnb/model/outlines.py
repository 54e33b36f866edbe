r"""Exact outlines of objects, planar and spatial: where a contact lies, its normal and radii.

An outline is an object's exact boundary: a curve in the plane (``dimension == 2``:
:class:`Polygon`, :class:`Circle`, :class:`Ellipse`, :class:`RoundedPolygon`,
:class:`Superellipse`) or a convex surface in space (``dimension == 3``:
:class:`Ellipsoid`, :class:`Sphere`, :class:`Cylinder`, :class:`Box`). Each answers
three questions about a contact, with the package's conventions (mm, rad; a contact's
normal is the direction of the finger's force on the object, the object's inward unit
normal; a radius is signed, positive convex, ``inf`` flat, 0 sharp, negative concave):

:meth:`Outline.place`
    the :class:`Place` where a ray from the outline's ``centre`` meets the boundary:
    its point, inward normal, radius (radii and first principal direction in space)
    and feature. ``at`` is the ray's direction in frame O **in degrees**: a polar
    angle in the plane, ``[azimuth, elevation]`` in space (the direction
    :math:`(\cos e \cos a, \cos e \sin a, \sin e)`). A polygon's centre is its area
    centroid (a rounded polygon's too); a ray that meets a non-convex polygon more
    than once is refused. :meth:`Polygon.vertex` places a contact on a vertex.
:meth:`Outline.nearest`
    the :class:`Place` of the boundary point nearest to a point (the exact projection).
:meth:`Outline.check`
    how a contact's point, normal and object radius (radii and direction) disagree
    with the outline there: a list of :class:`Disagreement`, empty when they agree.

Features (``Place.feature``) and what a contact there has:

=================  =====================================  ============================
feature            where                                  object radius (radii)
=================  =====================================  ============================
``'side'``         a polygon's side, a rounded polygon's  ``inf``
                   straight part; a cylinder's curved     ``(R, inf)``, first along
                   side                                   the circle
``'vertex'``       a polygon's convex vertex              0
``'notch'``        a non-convex polygon's reflex vertex   ``-0.0`` (sharp and concave:
                                                          no radius of the model)
``'arc'``          a rounded polygon's corner arc         the arc's radius
``'curve'``        a circle, ellipse or superellipse      the radius of curvature
``'surface'``      an ellipsoid or sphere                 the principal radii, the
                                                          smaller first
``'face'``         a box's face                           ``(inf, inf)``
``'cap'``          a cylinder's flat end                  ``(inf, inf)``
``'edge'``         a box's edge                           ``(inf, 0)``, first along
                                                          the edge
``'rim'``          a cylinder's sharp circular edge       ``(R / cos b, 0)``, first
                                                          along the rim
``'corner'``       a box's corner                         ``(0, 0)``
=================  =====================================  ============================

At a vertex, notch, edge, rim or corner the boundary has no normal: ``normal`` is None
and ``Place.normal_cone`` holds the inward unit normals of the faces that meet
there; a contact's normal may be any direction in the cone they span, which the caller
must give (:meth:`Place.with_normal`). Along a rim the radius depends on it: the rim
is a circle of radius R, so a normal at angle b from the side's has the radius
``R / cos b`` along the rim (Meusnier); the place reports b = 0 (the side's normal). A
junction of a rounded polygon's arc and side belongs to the arc. Where the two
principal radii are equal the direction means nothing (a tangent is given anyway, None
at a corner).

How :meth:`Outline.check` measures, with one ``tolerance`` (default :data:`TOLERANCE`,
the grasp files' ``GEOMETRY_TOLERANCE``) for every field, all dimensionless:

``point``
    the distance from the nearest boundary point, per the outline's :attr:`~Outline.size`
    (its largest extent).
``normal``
    the angle [rad] to the inward normal there; at a vertex, edge, rim or corner, the
    angle to the nearest direction in the normal cone (0 inside it).
``object_radius``, ``object_radii``
    the difference of the *bending angles* :math:`\theta = \arctan(s / \rho)` [rad]
    with s the outline's size: :math:`\theta` runs from :math:`\pi/2` (sharp,
    :math:`\rho = 0`) through 0 (flat, :math:`\rho = \infty`) to :math:`-\pi/2` (a
    concave notch), so 0 and ``inf`` need no special case and are met only by radii
    that are sharp or flat at the outline's scale (1e300 mm on a 100 mm object is
    flat, 1e-9 mm sharp). For finite radii the measure is relative: a relative change
    :math:`\epsilon` of :math:`\rho` moves :math:`\theta` by at most
    :math:`\epsilon / 2` (exactly that at :math:`\rho = s`), so radii typed with 6 or
    7 significant digits pass at 1e-5, while 5 mm for 64 mm on an 80 mm ellipse is off
    by 0.33. At tolerance t a vertex accepts radii up to about :math:`t s` (8e-4 mm on
    an 80 mm polygon at 1e-5) and a flat face radii beyond :math:`s / t` (8e6 mm). In
    space the two radii are matched to the outline's as a set, by the given direction
    (the pairing that agrees best).
``object_direction``
    :math:`|\Theta_1 - \Theta_2| \, |\sin\alpha|`, with :math:`\Theta_{1,2}` the
    outline's bending angles and :math:`\alpha` the angle between the given and the
    outline's principal direction: the largest change of the bending angle over the
    tangent directions that turning the principal axes by :math:`\alpha` makes. It is
    0 where the principal radii are equal (any direction agrees), and a direction
    turned 10 degrees on an ellipsoid of radii 45 and 80 mm is off by 0.047.

A contact may be judged at any boundary point within the point's tolerance of the
nearest one where a feature changes, or whose inward normal is the contact's: it
agrees if it agrees with one of them, and where it disagrees with all it is judged as
the nearest place. So a contact typed with 7 digits on a box's edge (which lands on a
face or just off it), at a junction of an arc and a side, or on a tight arc (whose
normal turns by more than the tolerance over the typing error of the point) agrees,
while a normal tilted by 0.01 rad at a radius of 30 mm (0.3 mm away) does not.

The radius is judged at the nearest point, except on a superellipse: with 2 < p < 3
it bends like :math:`|y|^{p-2}` from the middle of a side, at an unbounded rate, so
that 7 typed digits there move the radius by more than 1e-5 (within about 1e-4 of the
size from the middle); its radius is judged against the range of bending angles over
the curve within the tolerance of the nearest point.

Huge and tiny outlines: every outline works in coordinates relative to its centre and
divided by a power of two near its size (exact), so outlines of 1e-300 to 1e300 mm and
points anywhere in float64's range give finite answers without overflow. Lengths must
be normal float64 numbers (at least 2.2e-308 mm) and every outline's points must be
finite. A point farther than :math:`2^{1000}` sizes from the centre (:math:`2^{500}` for
ellipses and ellipsoids, whose search squares it) is first brought to that distance
along its direction: its nearest point is then that of its direction (the distance
reported by :meth:`~Outline.check` is still the true one, ``inf`` where the ratio to
the size overflows).

The ellipsoid's surface geometry for many ellipsoids at once (:func:`surface_point`,
:func:`surface_geometry`, :func:`form_matrix`) lives here too: ``graspnb.studies``
imports it.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from dataclasses import dataclass
from fractions import Fraction
from typing import ClassVar, NamedTuple

import numpy as np

from .. import _validate
from .spatial import tangent_frame

__all__ = ["Box", "Circle", "Cylinder", "Disagreement", "Ellipse", "Ellipsoid", "FEATURES",
           "KINDS", "Outline", "PLANAR_KINDS", "Place", "Polygon", "RoundedPolygon",
           "SPATIAL_KINDS", "Sphere", "Superellipse", "TOLERANCE", "checked_ellipsoids",
           "form_matrix", "surface_geometry", "surface_point"]

#: Default tolerance of :meth:`Outline.check` (see the module docstring for its meaning).
TOLERANCE = 1e-5
#: Every feature a :class:`Place` can have.
FEATURES = ("side", "vertex", "notch", "arc", "curve", "surface", "face", "cap", "edge",
            "rim", "corner")

_EPS = sys.float_info.epsilon
_TINY = sys.float_info.min
_HUGE = sys.float_info.max
# Relative nearness at which a ray, or a projection, meets a vertex, edge or rim: a few
# rounding errors (a ray typed at 45 degrees meets a cube's edge).
_SNAP = 8 * _EPS
# Farthest point, in units of the outline's scale, taken as it is: where the nearest
# point's search squares the point's coordinates (ellipses, ellipsoids), and elsewhere.
_FAR_SQUARED = 2.0**500
_FAR = 2.0**1000


# --- places and disagreements -----------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Place:
    """A point of an outline's boundary with what a contact there has.

    Attributes
    ----------
    point : numpy.ndarray, shape (d,)  [mm]
        Frame O.
    normal : numpy.ndarray, shape (d,), or None
        The inward unit normal; None at a vertex, notch, edge, rim or corner.
    feature : str
        One of :data:`FEATURES` (see the module docstring).
    normal_cone : numpy.ndarray, shape (k, d)
        Inward unit normals of the faces that meet here (k = 2 or 3), or the normal
        (k = 1).
    object_radius : float or None  [mm]
        Planar: the signed radius of curvature (0 sharp, ``inf`` flat); None in space.
    object_radii : tuple of 2 floats, or None  [mm]
        Spatial: the principal radii; None in the plane.
    object_direction : numpy.ndarray, shape (3,), or None
        Spatial: the unit tangent along the first principal radius (None at a corner
        and in the plane).
    """

    point: np.ndarray
    normal: np.ndarray | None
    feature: str
    normal_cone: np.ndarray
    object_radius: float | None = None
    object_radii: tuple | None = None
    object_direction: np.ndarray | None = None

    def __post_init__(self):
        for name in ("point", "normal", "normal_cone", "object_direction"):
            value = getattr(self, name)
            if value is not None:
                array = np.array(value, dtype=float) + 0.0  # no -0.0 components
                array.setflags(write=False)
                object.__setattr__(self, name, array)

    @property
    def dimension(self) -> int:
        """2 (planar) or 3 (spatial)."""
        return self.point.shape[0]

    def with_normal(self, normal, tolerance: float = TOLERANCE) -> Place:
        """This place with a contact's normal, which must lie in ``normal_cone``.

        Where the boundary has a normal the place is returned unchanged (the given
        normal must be within ``tolerance`` rad of it). At a rim the first radius
        becomes that along the rim for this normal.

        Parameters
        ----------
        normal : array_like, shape (d,)
            Any length, not zero.
        tolerance : float  [rad]

        Raises
        ------
        ValueError
            If the normal is farther than ``tolerance`` from the cone.
        """
        n = _unit(_numbers(normal, "normal", (self.dimension,), "finite numbers, not all 0"),
                  "normal")
        tolerance = _scalar(tolerance, "tolerance", "a number >= 0 [rad]", minimum=0.0)
        angle, allowed = _cone_distance(n, [tuple(g) for g in self.normal_cone])
        if not angle <= tolerance:
            raise ValueError(f"normal {_fmt(n)} is {angle:.3g} rad from the inward normals "
                             f"allowed at this {self.feature} (the cone of "
                             f"{_fmt(self.normal_cone)}), more than {tolerance:g}")
        if self.normal is not None:
            return self
        changes = {"normal": np.array(n)}
        if self.feature == "rim":
            changes["object_radii"] = _rim_radii(self.object_radii[0], allowed,
                                                 tuple(self.normal_cone[0]))
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True, eq=False)
class Disagreement:
    """One field of a contact that disagrees with the outline.

    Attributes
    ----------
    field : str
        ``'point'``, ``'normal'``, ``'object_radius'`` (planar), ``'object_radii'`` or
        ``'object_direction'`` (spatial).
    given
        The contact's value, as given (floats).
    on_outline
        The outline's there: the nearest boundary point; the inward normal (at a
        vertex, edge, rim or corner the nearest normal in the cone); the radius, or the
        radii paired with the given ones; the principal direction paired with the
        given one.
    error : float
        In the measure of the module docstring (above the tolerance).
    """

    field: str
    given: object
    on_outline: object
    error: float

    def __str__(self):
        return (f"{self.field}: given {_fmt(self.given)}, the outline's {_fmt(self.on_outline)}"
                f" (off by {self.error:.3g})")


class _Local(NamedTuple):
    """A place in the outline's working coordinates: frame O, relative to the centre and
    divided by the outline's scale (radii too)."""

    point: tuple
    normal: tuple | None
    feature: str
    cone: tuple
    radii: tuple
    direction: tuple | None = None
    exact: tuple | None = None  # the point in mm where it is known exactly (a vertex)


# --- small exact helpers (Python floats: no overflow warnings; * and / give inf) --------


def _fmt(value) -> str:
    if value is None:
        return "None"
    if isinstance(value, (float, int)):
        return f"{float(value):.9g}"
    array = np.asarray(value, dtype=float)
    if array.ndim == 0 or array.size == 1 and array.ndim == 1:
        return f"{float(array.ravel()[0]):.9g}"
    return "[" + ", ".join(_fmt(v) for v in array) + "]"


def _norm(v) -> float:
    """Euclidean length without overflow or underflow of the squares (Python floats)."""
    v = [float(x) for x in v]
    m = max(abs(x) for x in v)
    if m == 0 or math.isinf(m):
        return m
    return m * math.sqrt(sum((x / m) ** 2 for x in v))


def _unit(v, name="vector") -> tuple:
    v = [float(x) for x in v]
    m = max(abs(x) for x in v)
    if not m > 0:
        raise ValueError(f"{name} must not be zero")
    w = [x / m for x in v]
    n = math.sqrt(sum(x * x for x in w))
    return tuple(x / n for x in w)


def _dot(u, v) -> float:
    return math.fsum(float(a) * float(b) for a, b in zip(u, v, strict=True))


def _closest(q, candidates) -> int:
    """Which candidate point is nearest to q: |q - x|^2 - |q - x0|^2 = 2 (x - x0).(m - q),
    m their midpoint, tells near candidates apart even for a q far away."""
    x0 = candidates[0]
    best, least = 0, 0.0
    for i, x in enumerate(candidates[1:], start=1):
        key = math.fsum((a - b) * (0.5 * (a + b) - c) for a, b, c in zip(x, x0, q, strict=True))
        if key < least:
            best, least = i, key
    return best


def _cross3(u, v) -> tuple:
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def _cross2(u, v) -> float:
    return u[0] * v[1] - u[1] * v[0]


def _angle(u, v) -> float:
    """Angle [rad] between unit vectors, accurate near 0 and pi."""
    return 2.0 * math.atan2(_norm([a - b for a, b in zip(u, v, strict=True)]),
                            _norm([a + b for a, b in zip(u, v, strict=True)]))


def _any_tangent(n) -> tuple:
    """A unit vector perpendicular to the unit 3-vector n (that of ``tangent_frame``)."""
    k = min(range(3), key=lambda i: abs(n[i]))
    e = [0.0, 0.0, 0.0]
    e[k] = 1.0
    d = n[k]
    return _unit([e[i] - d * n[i] for i in range(3)])


def _cos_sin_degrees(angle: float) -> tuple[float, float]:
    """cos and sin of an angle in degrees, exact at multiples of 90 and equal at 45."""
    a = math.fmod(angle, 360.0)  # exact
    if a > 180.0:
        a -= 360.0  # exact (Sterbenz)
    elif a <= -180.0:
        a += 360.0
    q = round(a / 90.0)
    r = a - 90.0 * q  # exact, in [-45, 45]
    if abs(r) == 45.0:
        c, s = math.sqrt(0.5), math.copysign(math.sqrt(0.5), r)
    else:
        c, s = math.cos(math.radians(r)), math.sin(math.radians(r))
    return {0: (c, s), 1: (-s, c), -1: (s, -c), 2: (-c, -s), -2: (-c, -s)}[q]


def _direction_degrees(at) -> tuple:
    if len(at) == 1:
        return _cos_sin_degrees(at[0])
    ca, sa = _cos_sin_degrees(at[0])
    ce, se = _cos_sin_degrees(at[1])
    return (ce * ca, ce * sa, se)


def _bend(rho: float, size: float, concave_zero: bool = False) -> float:
    """The bending angle atan(size / rho) [rad]: pi/2 sharp, 0 flat, < 0 concave.

    A given radius of -0.0 is sharp (the model reads it so); the outline's notch is
    ``concave_zero``.
    """
    if rho == 0:
        return -math.pi / 2 if concave_zero and math.copysign(1.0, rho) < 0 else math.pi / 2
    return math.atan(size / rho)


def _cone_distance(n, cone) -> tuple[float, tuple]:
    """Angle [rad] from the unit vector n to the cone spanned by unit vectors, and the
    direction of the cone nearest to n (n itself inside)."""
    best = min(((_angle(n, g), tuple(g)) for g in cone), key=lambda x: x[0])
    k, d = len(cone), len(n)
    if k == 1:
        return best
    pairs = [(0, 1)] if k == 2 else [(0, 1), (1, 2), (0, 2)]
    for i, j in pairs:
        g1, g2 = cone[i], cone[j]
        c = _dot(g1, g2)
        gram = (1.0 - c) * (1.0 + c)
        if not gram > 4 * _EPS:
            continue  # (nearly) one direction: its generators are the candidates
        n1, n2 = _dot(n, g1), _dot(n, g2)
        a, b = (n1 - c * n2) / gram, (n2 - c * n1) / gram
        if a >= 0 and b >= 0:
            p = [a * x + b * y for x, y in zip(g1, g2, strict=True)]
            if _norm(p) > 0:
                p = _unit(p)
                if d == 2:
                    return 0.0, tuple(n)
                angle = _angle(n, p)
                if angle < best[0]:
                    best = (angle, p)
    if k == 3:
        m = np.array(cone, dtype=float).T
        try:
            weights = np.linalg.solve(m, np.array(n))
        except np.linalg.LinAlgError:  # pragma: no cover - face normals are independent
            weights = None
        if weights is not None and np.all(weights >= 0):
            return 0.0, tuple(n)
    return best


def _rim_radii(radius: float, normal, side_normal) -> tuple:
    """A rim's radii for a normal in its cone: the rim's radius over cos(angle to the side's
    normal) along the rim (Meusnier), 0 across it."""
    c = _dot(normal, side_normal)
    return (radius / c if c > 0 else math.inf, 0.0)


# --- input checks ------------------------------------------------------------------------


def _numbers(value, name, shape, what) -> np.ndarray:
    """Finite floats of ``shape`` (None for any length), no bools or strings."""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {what}, got {value!r}") from None
    if raw.dtype == bool or raw.dtype.kind not in "iuf":
        raise ValueError(f"{name} must be {what}, got {value!r}")
    array = raw.astype(float)
    if array.ndim != len(shape) or any(s is not None and s != t
                                       for s, t in zip(shape, array.shape, strict=True)):
        raise ValueError(f"{name} must be {what}, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be {what}, got {array.tolist()}")
    return array


def _scalar(value, name, what, minimum=None, strict=False) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer,
                                                                     np.floating)):
        raise ValueError(f"{name} must be {what}, got {value!r}")
    try:
        x = float(value)
    except OverflowError:
        raise ValueError(f"{name} must be {what}, got {value!r} (too large)") from None
    if not math.isfinite(x) or (minimum is not None and (x <= minimum if strict else
                                                         x < minimum)):
        raise ValueError(f"{name} must be {what}, got {x!r}")
    return x


def _length(value, name, what="a finite number > 0 [mm]") -> float:
    x = _scalar(value, name, what, minimum=0.0, strict=True)
    if x < _TINY:
        raise ValueError(f"{name} must be at least {_TINY:.3g} mm (float64's smallest normal "
                         f"number), got {x!r}")
    return x


#: Largest ratio of an outline's lengths (an ellipse's semi-axes, a box's sides): beyond it
#: the projections onto a curve lose their digits (a semi-axis 1e-300 of the other divides
#: by zero).
MAX_ASPECT = 1e150


def _lengths(value, name, count, what) -> tuple:
    array = _numbers(value, name, (count,), what)
    if not np.all(array > 0):
        raise ValueError(f"{name} must be {what}, got {array.tolist()}")
    for x in array:
        if x < _TINY:
            raise ValueError(f"{name} must be at least {_TINY:.3g} mm each (float64's smallest "
                             f"normal number), got {array.tolist()}")
    if array.min() < array.max() / MAX_ASPECT:
        raise ValueError(f"{name} must be within a ratio of {MAX_ASPECT:g} of each other (a "
                         f"thinner shape is past what float64 resolves), got {array.tolist()}")
    return tuple(float(x) for x in array)


def _finite_size(size: float, name: str) -> float:
    if not size <= _HUGE:
        raise ValueError(f"{name} is too large: the outline's size (its largest extent) must be "
                         f"a finite float64 number (below {_HUGE:.3g} mm)")
    return size


def _frame(value, name, what) -> np.ndarray:
    """Rows orthonormal to 1e-5 (either hand), made exactly orthonormal (nearest)."""
    rows = _numbers(value, name, (3, 3), what)
    error = float(np.abs(rows @ rows.T - np.eye(3)).max())
    if not error <= 1e-5:
        raise ValueError(f"{name} must be {what}: their products are off the identity by "
                         f"{error:.2e} > 1e-5")
    u, _, vt = np.linalg.svd(rows)
    return u @ vt


def _scale(size: float) -> float:
    """A power of two with size / scale in [1, 2): dividing by it is exact."""
    return math.ldexp(1.0, math.frexp(size)[1] - 1)


def _check_extent(centre, size, name="centre"):
    for c in centre:
        if not abs(c) * 0.5 + size * 0.5 <= _HUGE * 0.5:
            raise ValueError(f"{name} {_fmt(centre)} is too far out: the outline would reach "
                             f"past float64's largest number ({_HUGE:.3g})")


def _read_only(array) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


# --- the base class ----------------------------------------------------------------------


class Outline:
    """An object's exact boundary (see the module docstring); subclasses are the kinds.

    Attributes
    ----------
    kind : str
        ``'polygon'``, ``'circle'``, ``'ellipse'``, ``'rounded_polygon'``,
        ``'superellipse'``, ``'ellipsoid'``, ``'sphere'``, ``'cylinder'`` or ``'box'``.
    dimension : int
        2 (planar) or 3 (spatial).
    """

    kind: ClassVar[str]
    dimension: ClassVar[int]
    _far: ClassVar[float] = _FAR

    # Set by every subclass: _c (centre, tuple of floats [mm]), _S (scale [mm]),
    # _size [mm]. Every outline has a ``centre`` (shape (d,) [mm], where the rays of
    # ``place`` start): a field, or a polygon's area centroid.

    @property
    def size(self) -> float:
        """The outline's largest extent (its diameter) [mm]."""
        return self._size

    # -- public questions --

    def place(self, at):
        """Where the ray from ``centre`` in direction ``at`` meets the boundary.

        Parameters
        ----------
        at : float or array_like  [degrees]
            Planar: a polar angle (of frame O's x axis), or an array of them, shape
            (k,). Spatial: ``[azimuth, elevation]``, shape (2,), or (k, 2).

        Returns
        -------
        Place, or list of Place
            One place per direction.

        Raises
        ------
        ValueError
            For a bad ``at``, or a ray that meets a non-convex polygon more than once.
        """
        what = ("a polar angle [degrees] or an array of them" if self.dimension == 2 else
                "[azimuth, elevation] [degrees], shape (2,) or (k, 2)")
        try:
            raw = np.asarray(at)
        except (TypeError, ValueError):
            raise ValueError(f"at must be {what}, got {at!r}") from None
        if raw.dtype == bool or raw.dtype.kind not in "iuf":
            raise ValueError(f"at must be {what}, got {at!r}")
        angles = raw.astype(float)
        if not np.all(np.isfinite(angles)):
            raise ValueError(f"at must be {what} (finite), got {angles.tolist()}")
        if self.dimension == 2:
            if angles.ndim > 1:
                raise ValueError(f"at must be {what}, got shape {angles.shape}")
            rows = angles.reshape(-1, 1)
            single = angles.ndim == 0
        else:
            if angles.ndim not in (1, 2) or angles.shape[-1] != 2:
                raise ValueError(f"at must be {what}, got shape {angles.shape}")
            rows = angles.reshape(-1, 2)
            single = angles.ndim == 1
        places = [self._to_place(self._place_direction(_direction_degrees(
            tuple(float(v) for v in row)), row)) for row in rows]
        return places[0] if single else places

    def nearest(self, point) -> Place:
        """The :class:`Place` of the boundary point nearest to ``point``.

        Parameters
        ----------
        point : array_like, shape (d,)  [mm]
            Anywhere (finite), inside or outside.
        """
        p = _numbers(point, "point", (self.dimension,), f"{self.dimension} finite numbers [mm]")
        return self._to_place(self._nearest(self._relative(p)))

    def check(self, point, normal, radius_or_radii, direction=None,
              tolerance: float = TOLERANCE) -> list[Disagreement]:
        """How a contact disagrees with the outline (empty: it agrees).

        Parameters
        ----------
        point : array_like, shape (d,)  [mm]
        normal : array_like, shape (d,)
            The contact's normal (inward: the finger's force on the object), any length.
        radius_or_radii : float, or array_like of 2  [mm]
            Planar: the object radius. Spatial: the object's two principal radii (one
            number: both).
        direction : array_like, shape (3,), optional
            Spatial: the tangent along the first radius (None: none given, the radii
            are then compared as a set).
        tolerance : float
            The largest error accepted in every field (see the module docstring).

        Returns
        -------
        list of Disagreement
            In the order point, normal, radius (radii), direction.
        """
        d = self.dimension
        p = [float(x) for x in _numbers(point, "point", (d,), f"{d} finite numbers [mm]")]
        n = _unit(_numbers(normal, "normal", (d,), f"{d} finite numbers, not all 0"), "normal")
        tolerance = _scalar(tolerance, "tolerance", "a finite number >= 0", minimum=0.0)
        radii = self._given_radii(radius_or_radii)
        given_direction = direction
        if direction is not None:
            if d == 2:
                raise ValueError("direction is for spatial outlines only (a planar contact has "
                                 "one radius)")
            direction = _unit(_numbers(direction, "direction", (3,),
                                       "3 finite numbers, not all 0"), "direction")
        q = self._relative(p)
        local = self._nearest(q)
        found = self._to_place(local)
        out = []
        distance = _norm([a * 0.5 - float(b) * 0.5 for a, b in zip(p, found.point,
                                                                  strict=True)]) * 2.0
        gap = distance / self._size
        if gap > tolerance:
            out.append(Disagreement("point", p, found.point.tolist(), gap))
        reach = tolerance * self._size / self._S
        candidates = [local] + self._candidates(q, local, reach)
        # Where the boundary turns fast (a tight arc), 7 typed digits of the point turn its
        # normal by more than the tolerance: the point whose normal is the given one
        # counts too, if it lies within the point's tolerance.
        support = self._support(n, local)
        if support is not None and _norm([a - b for a, b in zip(
                support.point, local.point, strict=True)]) <= reach:
            candidates.append(support)
        judged = [self._judge(c, n, radii, direction, tolerance, reach) for c in candidates]
        # The fewest disagreements; on a tie the nearest place (the point is on an edge:
        # judged as an edge), then the smallest error.
        best = min(enumerate(judged), key=lambda ij: (len(ij[1]), ij[0] > 0, max(
            (j.error for j in ij[1]), default=0.0)))[1]
        return out + [dataclasses.replace(j, given=_given_value(
            j.field, normal, radius_or_radii, given_direction)) for j in best]

    def boundary_points(self, count: int = 256) -> np.ndarray:
        """Points of the boundary for drawing [mm].

        Planar: shape (k, 2), in order round the boundary (counter-clockwise), k about
        ``count`` (a polygon's vertices are among them). Spatial: shape (k, 3), spread
        over the surface (with a box's corners and a cylinder's rims), for silhouettes.
        """
        count = _validate.count(count, "count", minimum=8, maximum=10_000_000)
        local = self._boundary(count)
        with np.errstate(over="ignore"):
            return np.asarray(self._c) + self._S * local

    # -- the machinery subclasses share --

    def _relative(self, p) -> tuple:
        """(p - centre) / scale without overflow; a point farther than ``_far`` scales is
        brought to ``_far`` along its direction."""
        c, S = self._c, self._S
        d = [float(a) - b for a, b in zip(p, c, strict=True)]
        if all(math.isfinite(x) for x in d):
            q = [x / S for x in d]
        else:
            d = [float(a) * 0.5 - b * 0.5 for a, b in zip(p, c, strict=True)]
            q = [x / (S * 0.5) for x in d]
        if _norm(q) > self._far:
            q = [x * self._far for x in _unit(d)]
        return tuple(q)

    def _to_place(self, local: _Local) -> Place:
        S = self._S
        point = local.exact if local.exact is not None else tuple(
            c + S * x for c, x in zip(self._c, local.point, strict=True))
        cone = local.cone if local.normal is None else (local.normal,)
        if self.dimension == 2:
            return Place(point, local.normal, local.feature, cone, object_radius=local.radii[0] * S)
        return Place(point, local.normal, local.feature, cone,
                     object_radii=(local.radii[0] * S, local.radii[1] * S),
                     object_direction=local.direction)

    def _given_radii(self, value) -> tuple:
        what = ("a number [mm]: 0 sharp, inf flat, < 0 concave" if self.dimension == 2 else
                "one number or 2 numbers [mm]: 0 sharp, inf flat, < 0 concave")
        try:
            raw = np.asarray(value)
        except (TypeError, ValueError):
            raise ValueError(f"radius_or_radii must be {what}, got {value!r}") from None
        if raw.dtype == bool or raw.dtype.kind not in "iuf" or not (
                raw.shape == () or (self.dimension == 3 and raw.shape == (2,))):
            raise ValueError(f"radius_or_radii must be {what}, got {value!r}")
        radii = tuple(float(v) for v in np.atleast_1d(raw.astype(float)))
        if any(math.isnan(r) or r == -math.inf for r in radii):
            raise ValueError(f"radius_or_radii must be {what} (not nan or -inf), got {value!r}")
        return radii * 2 if self.dimension == 3 and len(radii) == 1 else radii

    def _judge(self, local, n, radii, direction, tolerance, reach) -> list[Disagreement]:
        """The disagreements of a contact's normal, radii and direction with one place."""
        place = self._to_place(local)
        out = []
        if place.normal is not None:
            allowed = tuple(place.normal)
            angle = _angle(n, allowed)
        else:
            angle, allowed = _cone_distance(n, [tuple(g) for g in place.normal_cone])
        if angle > tolerance:
            out.append(Disagreement("normal", n, [float(v) for v in allowed], angle))
        s = self._size
        notch = place.feature == "notch"
        if self.dimension == 2:
            given = _bend(radii[0], s)
            span = self._bends(local, reach)
            if span is None:
                error = abs(given - _bend(place.object_radius, s, notch))
            else:
                error = max(span[0] - given, given - span[1], 0.0)
            if error > tolerance:
                out.append(Disagreement("object_radius", radii[0], place.object_radius, error))
            return out
        true = place.object_radii
        first = place.object_direction
        if place.feature == "rim":
            true = _rim_radii(true[0], allowed, tuple(place.normal_cone[0]))
        theta = [_bend(r, s) for r in radii]
        big = [_bend(r, s) for r in true]
        other = None if first is None else _unit(_cross3(allowed, tuple(first)))
        options = [((true[0], true[1]), (big[0], big[1]), first),
                   ((true[1], true[0]), (big[1], big[0]), other)]
        judged = []
        for pair, bends, along in options:
            er = max(abs(theta[0] - bends[0]), abs(theta[1] - bends[1]))
            ed = 0.0
            if direction is not None and along is not None:
                t = [x - _dot(direction, allowed) * y for x, y in zip(direction, allowed,
                                                                      strict=True)]
                sine = 1.0 if not _norm(t) > 1e-150 else min(1.0, _norm(_cross3(_unit(t),
                                                                                 along)))
                ed = abs(bends[0] - bends[1]) * sine
            judged.append((max(er, ed), er, ed, pair, along))
        _, er, ed, pair, along = min(judged, key=lambda j: j[0])
        if er > tolerance:
            out.append(Disagreement("object_radii", radii, pair, er))
        if ed > tolerance:
            out.append(Disagreement("object_direction", direction, [float(v) for v in along],
                                    ed))
        return out

    # -- what each kind provides --

    def _place_direction(self, u: tuple, at) -> _Local:  # pragma: no cover - abstract
        raise NotImplementedError

    def _nearest(self, q: tuple) -> _Local:  # pragma: no cover - abstract
        raise NotImplementedError

    def _candidates(self, q: tuple, nearest: _Local, reach: float) -> list[_Local]:
        """Places within ``reach`` (working units) of q where a feature changes."""
        return []

    def _support(self, n: tuple, nearest: _Local) -> _Local | None:
        """The place of the smooth part of the boundary near ``nearest`` whose inward
        normal is the unit vector n (None where there is none to find)."""
        return None

    def _bends(self, local: _Local, reach: float) -> tuple | None:
        """The range of the bending angle over the boundary within ``reach`` of a place,
        where the radius is judged over it (None: at the place alone)."""
        return None

    def _boundary(self, count: int) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError


def _given_value(field, normal, radius_or_radii, direction):
    if field == "normal":
        return np.asarray(normal, dtype=float).tolist()
    if field == "object_radius":
        return float(radius_or_radii)
    if field == "object_radii":
        return tuple(float(r) for r in np.broadcast_to(np.asarray(radius_or_radii, float), (2,)))
    return np.asarray(direction, dtype=float).tolist()


# --- polygons ----------------------------------------------------------------------------


#: The most vertices a polygon may have (the simplicity check takes 3 s at this many).
MAX_VERTICES = 5000


def _exact_orientation(a, b, c) -> int:
    value = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return (value > 0) - (value < 0)


class _PolygonChecks:
    """A polygon's vertices, checked simple, made counter-clockwise, with exact turns."""

    def __init__(self, vertices, name="vertices"):
        what = "at least 3 points [x, y] of finite numbers [mm], in order round the object"
        V = _numbers(vertices, name, (None, 2), what)
        n = V.shape[0]
        if n < 3:
            raise ValueError(f"{name} must be {what}, got {n}")
        if n > MAX_VERTICES:  # every pair of sides is checked: time grows as n^2
            raise ValueError(f"{name}: at most {MAX_VERTICES} vertices, got {n} (checking "
                             f"that the sides do not cross would take about "
                             f"{1.2e-7 * n * n / 60:.0f} min); leave out vertices")
        for k in range(n):
            if np.array_equal(V[k], V[(k + 1) % n]):
                raise ValueError(f"{name} {k + 1} and {(k + 1) % n + 1} are the same point "
                                 f"{V[k].tolist()}: leave one out")
        self.exact = [(Fraction(float(x)), Fraction(float(y))) for x, y in V]
        size = _finite_size(_diameter(V), name)
        self.S = _scale(size)
        self.size = size
        Z = (V - V[0]) / self.S  # rounded: the float tests allow for it
        L = float(np.abs(Z).max())
        delta = _EPS * (float(np.abs(V).max()) / self.S + L)
        self.bound = 16.0 * (L * delta + _EPS * L * L)
        self.Z = Z
        turns = self.orientations(np.arange(n) - 1, np.arange(n), (np.arange(n) + 1) % n)
        for k in np.flatnonzero(turns == 0):
            a, b, c = V[k - 1], V[k], V[(k + 1) % n]
            if np.dot(b - a, c - b) > 0:
                raise ValueError(f"{name} {k + 1} {b.tolist()} lies on the straight line "
                                 "between its neighbours: leave it out (a vertex turns)")
            raise ValueError(f"{name} must make a simple polygon: the sides at vertex {k + 1} "
                             f"{b.tolist()} double back on each other")
        self._check_simple(V, name)
        area2 = math.fsum(float(Z[k, 0] * Z[(k + 1) % n, 1] - Z[(k + 1) % n, 0] * Z[k, 1])
                          for k in range(n))
        if abs(area2) <= n * self.bound:
            area2 = float(sum(self.exact[k][0] * self.exact[(k + 1) % n][1]
                              - self.exact[(k + 1) % n][0] * self.exact[k][1] for k in range(n)))
        # Counter-clockwise, starting from the first vertex given; order[k] is the given
        # index of stored vertex k.
        self.order = list(range(n)) if area2 > 0 else [0] + list(range(n - 1, 0, -1))
        self.V = V[self.order]
        self.turns = (turns if area2 > 0 else -turns)[self.order]

    def orientations(self, a, b, c) -> np.ndarray:
        """Signs of the turns a -> b -> c (index arrays), exact where the floats are unsure."""
        Z = self.Z
        value = ((Z[b, 0] - Z[a, 0]) * (Z[c, 1] - Z[a, 1])
                 - (Z[b, 1] - Z[a, 1]) * (Z[c, 0] - Z[a, 0]))
        sign = np.sign(value).astype(int)
        for i in np.flatnonzero(np.abs(value) <= self.bound):
            sign[i] = _exact_orientation(self.exact[a[i]], self.exact[b[i]], self.exact[c[i]])
        return sign

    def _check_simple(self, V, name):
        n = V.shape[0]
        for i in range(n - 2):
            j = np.arange(i + 2, n if i > 0 else n - 1)
            if j.size == 0:
                continue
            i0, i1 = np.full(j.size, i), np.full(j.size, i + 1)
            j1 = (j + 1) % n
            o1, o2 = self.orientations(i0, i1, j), self.orientations(i0, i1, j1)
            o3, o4 = self.orientations(j, j1, i0), self.orientations(j, j1, i1)
            meet = (o1 * o2 <= 0) & (o3 * o4 <= 0)
            for k in np.flatnonzero(meet & (o1 == 0) & (o2 == 0)):
                # Collinear: they meet only if they overlap along the line.
                ends = [self.exact[i], self.exact[i + 1], self.exact[j[k]], self.exact[j1[k]]]
                axis = 0 if ends[0][0] != ends[1][0] else 1
                lo1, hi1 = sorted((ends[0][axis], ends[1][axis]))
                lo2, hi2 = sorted((ends[2][axis], ends[3][axis]))
                meet[k] = not (hi1 < lo2 or hi2 < lo1)
            if meet.any():
                k = int(j[np.flatnonzero(meet)[0]])
                raise ValueError(f"{name} must make a simple polygon: side {i + 1}-{i + 2} and "
                                 f"side {k + 1}-{(k + 1) % n + 1} cross or touch")


def _diameter(V) -> float:
    """Largest distance between two of the points (rows), without overflow."""
    half = V * 0.5
    best = 0.0
    for start in range(0, V.shape[0], 512):
        block = half[start:start + 512, None, :] - half[None, :, :]
        m = np.abs(block).max(axis=-1, keepdims=True)
        m = np.where(m > 0, m, 1.0)
        with np.errstate(over="ignore"):
            d = m[..., 0] * np.sqrt(np.sum((block / m) ** 2, axis=-1)) * 2.0
        best = max(best, float(d.max()))
    return best


def _shoelace(P) -> tuple[float, tuple]:
    """Twice the signed area and the area centroid of a polygon (rows), in its units."""
    x, y = P[:, 0], P[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    w = x * yn - xn * y
    area2 = math.fsum(w)
    cx = math.fsum((x + xn) * w) / (3.0 * area2)
    cy = math.fsum((y + yn) * w) / (3.0 * area2)
    return area2, (cx, cy)


def _inward(e) -> tuple:
    """Inward unit normal of a counter-clockwise side of direction e (its left)."""
    return _unit((-e[1], e[0]))


@dataclass(frozen=True, eq=False)
class Polygon(Outline):
    """A simple polygon (any orientation given; stored counter-clockwise).

    Parameters
    ----------
    vertices : array_like, shape (n, 2)  [mm]
        At least 3, in order round the object; no two consecutive equal, none on the
        straight line between its neighbours, sides that neither cross nor touch.

    Attributes
    ----------
    vertices : numpy.ndarray, shape (n, 2)
        Counter-clockwise, starting from the first vertex given (:meth:`vertex` counts
        the vertices as given).
    """

    vertices: np.ndarray
    kind: ClassVar[str] = "polygon"
    dimension: ClassVar[int] = 2

    def __post_init__(self):
        checked = _PolygonChecks(self.vertices)
        V = checked.V
        object.__setattr__(self, "vertices", _read_only(V))
        object.__setattr__(self, "_order", tuple(checked.order))
        object.__setattr__(self, "_size", checked.size)
        S = checked.S
        object.__setattr__(self, "_S", S)
        # The centroid from coordinates relative to the first vertex (exact scaling).
        Z = (V - V[0]) / S
        _, (cx, cy) = _shoelace(Z)
        c = (float(V[0, 0] + S * cx), float(V[0, 1] + S * cy))
        object.__setattr__(self, "_c", c)
        X = [tuple(x / S for x in (float(v[0]) - c[0], float(v[1]) - c[1])) for v in V]
        object.__setattr__(self, "_X", X)
        n = len(X)
        edges = [(X[(k + 1) % n][0] - X[k][0], X[(k + 1) % n][1] - X[k][1]) for k in range(n)]
        object.__setattr__(self, "_edges", edges)
        object.__setattr__(self, "_normals", [_inward(e) for e in edges])
        object.__setattr__(self, "_convex", tuple(bool(t > 0) for t in checked.turns))
        object.__setattr__(self, "_array", (np.array(X), np.array(edges)))

    @property
    def centre(self) -> np.ndarray:
        """The area centroid [mm], shape (2,): where the rays of ``place`` start."""
        return _read_only(self._c)

    @property
    def convex(self) -> bool:
        """Whether every vertex is convex."""
        return all(self._convex)

    def vertex(self, k: int) -> Place:
        """The place of vertex k (1-based, counting the vertices as given): sharp, with the
        inward normals of its two sides as its normal cone.

        A convex vertex has radius 0 (feature ``'vertex'``); a reflex one ``-0.0``
        (``'notch'``).
        """
        k = _validate.count(k, "k", minimum=1, maximum=len(self._X))
        return self._to_place(self._vertex(self._order.index(k - 1)))

    def _vertex(self, i: int) -> _Local:
        convex = self._convex[i]
        return _Local(self._X[i], None, "vertex" if convex else "notch",
                      (self._normals[i - 1], self._normals[i]), (0.0 if convex else -0.0,),
                      exact=tuple(float(v) for v in self.vertices[i]))

    def _side(self, i: int, point) -> _Local:
        return _Local(tuple(float(x) for x in point), self._normals[i], "side", (), (math.inf,))

    def _place_direction(self, u, at) -> _Local:
        X, E = self._X, self._edges
        n = len(X)
        meetings = {}
        for i in range(n):
            a, e = X[i], E[i]
            den = _cross2(u, e)
            scale = _norm(e)
            if abs(den) <= _SNAP * scale:
                # Parallel: a meeting only if the side lies along the ray.
                if abs(_cross2(a, u)) <= _SNAP * max(_norm(a), scale) and max(
                        _dot(a, u), _dot(X[(i + 1) % n], u)) > 0:
                    raise ValueError(f"the ray from the centroid at {_fmt(at)} degrees runs "
                                     f"along side {self._given(i)}-{self._given((i + 1) % n)}: "
                                     "give the point or a vertex instead")
                continue
            t = _cross2(a, e) / den
            s = _cross2(a, u) / den
            if t <= 0 or s < -_SNAP or s > 1 + _SNAP:
                continue
            if s <= _SNAP:
                meetings[("vertex", i)] = t
            elif s >= 1 - _SNAP:
                meetings[("vertex", (i + 1) % n)] = t
            else:
                meetings[("side", i)] = t
        if len(meetings) != 1:
            where = ("does not meet it (its centroid lies outside)" if not meetings else
                     f"meets it {len(meetings)} times")
            raise ValueError(f"the ray from the polygon's centroid at {_fmt(at)} degrees {where}; "
                             "a ray must meet the boundary once: give the point, or a vertex")
        (what, i), t = next(iter(meetings.items()))
        if what == "vertex":
            return self._vertex(i)
        return self._side(i, (t * u[0], t * u[1]))

    def _given(self, i: int) -> int:
        return self._order[i] + 1

    def _nearest(self, q) -> _Local:
        X, E = self._array
        qa = np.array(q)
        length2 = np.sum(E * E, axis=1)
        t = np.clip(np.sum((qa - X) * E, axis=1) / length2, 0.0, 1.0)
        t = np.where(t <= _SNAP, 0.0, np.where(t >= 1 - _SNAP, 1.0, t))
        foot = X + t[:, None] * E
        # |q - f|^2 - |q - f_0|^2 / 2 (see _closest): a far q still tells the feet apart.
        step = foot - foot[0]
        i = int(np.argmin(np.sum(step * (0.5 * (foot + foot[0]) - qa), axis=1)))
        n = len(self._X)
        if t[i] == 0.0:
            return self._vertex(i)
        if t[i] == 1.0:
            return self._vertex((i + 1) % n)
        return self._side(i, foot[i])

    def _candidates(self, q, nearest, reach):
        n = len(self._X)
        out = []
        for i in range(n):
            if _norm([a - b for a, b in zip(self._X[i], q, strict=True)]) <= reach:
                out += [self._vertex(i), self._side(i - 1, self._X[i]), self._side(i, self._X[i])]
        return out

    def _boundary(self, count):
        X, E = self._array
        n = X.shape[0]
        lengths = np.hypot(E[:, 0], E[:, 1])
        extra = max(count - n, 0)
        share = np.floor(extra * lengths / lengths.sum()).astype(int)
        pieces = [X[k] + np.outer(np.arange(share[k] + 1) / (share[k] + 1), E[k])
                  for k in range(n)]
        return np.concatenate(pieces)


# --- circles and ellipses ------------------------------------------------------------------


def _centre2(value) -> tuple:
    return tuple(float(v) for v in _numbers(value, "centre", (2,), "2 finite numbers [mm]"))


def _turn(v, c, s) -> tuple:
    """v turned by the angle of cosine c, sine s."""
    return (c * v[0] - s * v[1], s * v[0] + c * v[1])


@dataclass(frozen=True, eq=False)
class Circle(Outline):
    """A circle.

    Parameters
    ----------
    centre : array_like, shape (2,)  [mm]
    radius : float  [mm]
        Finite, > 0.
    """

    centre: np.ndarray
    radius: float
    kind: ClassVar[str] = "circle"
    dimension: ClassVar[int] = 2

    def __post_init__(self):
        c = _centre2(self.centre)
        R = _length(self.radius, "radius")
        size = _finite_size(2.0 * R, "radius")
        _check_extent(c, size)
        object.__setattr__(self, "centre", _read_only(c))
        object.__setattr__(self, "radius", R)
        object.__setattr__(self, "_c", c)
        object.__setattr__(self, "_size", size)
        object.__setattr__(self, "_S", _scale(size))
        object.__setattr__(self, "_r", R / self._S)

    def _local(self, u) -> _Local:
        r = self._r
        return _Local((r * u[0], r * u[1]), (-u[0], -u[1]), "curve", (), (r,))

    def _place_direction(self, u, at):
        return self._local(u)

    def _nearest(self, q):
        return self._local(_unit(q) if _norm(q) > 0 else (1.0, 0.0))

    def _support(self, n, nearest):
        return self._local((-n[0], -n[1]))

    def _boundary(self, count):
        t = np.linspace(0.0, 2 * np.pi, count, endpoint=False)
        return self._r * np.c_[np.cos(t), np.sin(t)]


def _ellipsoid_foot(e, y) -> tuple:
    """The point x >= 0 of sum (x_i / e_i)^2 = 1 nearest to y >= 0 (any dimension).

    Where every y_i > 0 the foot is x_i = e_i^2 y_i / (t + e_i^2) at the one root of
    sum (e_i y_i / (t + e_i^2))^2 = 1 with t > -min e_i^2; where some y_k = 0 the foot
    lies in that coordinate plane (a smaller ellipsoid), or off it at t = -e_k^2 (a
    point deep inside, near the plane). Every candidate is tried; the nearest wins.
    """
    n = len(e)
    positive = [i for i in range(n) if y[i] > 0]
    candidates = []
    if len(positive) == n:
        candidates.append(_interior_foot(e, y))
    else:
        if positive:
            sub = _ellipsoid_foot([e[i] for i in positive], [y[i] for i in positive])
            x = [0.0] * n
            for i, v in zip(positive, sub, strict=True):
                x[i] = v
            candidates.append(tuple(x))
        for k in range(n):
            if k in positive or not all(e[i] > e[k] for i in positive):
                continue
            x = [0.0] * n
            for i in positive:
                x[i] = e[i] * e[i] * y[i] / ((e[i] - e[k]) * (e[i] + e[k]))
            rest = 1.0 - math.fsum((x[i] / e[i]) ** 2 for i in positive)
            if rest > 0:
                x[k] = e[k] * math.sqrt(rest)
                candidates.append(tuple(x))
    return candidates[_closest(y, candidates)]


def _interior_foot(e, y) -> tuple:
    """The foot for y_i > 0 every i: safeguarded Newton in s = t + min e_i^2 > 0.

    Newton works on 1 - 1/|w(s)|, w_i = e_i y_i / (s + d_i), which is linear in s when one
    term dominates (Newton on the sum of squares itself would crawl there).
    """
    e_min = min(e)
    d = [(a - e_min) * (a + e_min) for a in e]
    c = [a * b for a, b in zip(e, y, strict=True)]

    def w(s):
        return [ci / (s + di) for ci, di in zip(c, d, strict=True)]

    lo = max(ci - di for ci, di in zip(c, d, strict=True))
    hi = _norm(c)
    s = lo
    for _ in range(300):
        ws = w(s)
        size = _norm(ws)
        if size == 1.0:
            break
        if size > 1.0:
            lo = s
        else:
            hi = s
        slope = math.fsum(wi * wi / (s + di) for wi, di in zip(ws, d, strict=True))
        step = s + (size - 1.0) * size * size / slope if slope > 0 else math.nan
        if not lo < step < hi:
            step = math.sqrt(lo * hi) if hi > 2.0 * lo else 0.5 * (lo + hi)
        if abs(step - s) <= 2 * _EPS * s or hi - lo <= 2 * _EPS * hi:
            s = step
            break
        s = step
    return tuple(a * wi for a, wi in zip(e, w(s), strict=True))


@dataclass(frozen=True, eq=False)
class Ellipse(Outline):
    """An ellipse.

    Parameters
    ----------
    centre : array_like, shape (2,)  [mm]
    axes : array_like, shape (2,)  [mm]
        The semi-axes (a, b), > 0; a along the direction ``angle``.
    angle : float  [rad]
        Of the a axis from frame O's x axis.
    """

    centre: np.ndarray
    axes: tuple
    angle: float = 0.0
    _far: ClassVar[float] = _FAR_SQUARED
    kind: ClassVar[str] = "ellipse"
    dimension: ClassVar[int] = 2

    def __post_init__(self):
        c = _centre2(self.centre)
        a, b = _lengths(self.axes, "axes", 2, "2 finite numbers > 0 [mm] (the semi-axes a, b)")
        angle = _scalar(self.angle, "angle", "a finite number [rad]")
        size = _finite_size(2.0 * max(a, b), "axes")
        _check_extent(c, size)
        S = _scale(size)
        object.__setattr__(self, "centre", _read_only(c))
        object.__setattr__(self, "axes", (a, b))
        object.__setattr__(self, "angle", angle)
        object.__setattr__(self, "_c", c)
        object.__setattr__(self, "_size", size)
        object.__setattr__(self, "_S", S)
        object.__setattr__(self, "_e", (a / S, b / S))
        object.__setattr__(self, "_cs", (math.cos(angle), math.sin(angle)))

    def _body(self, v):
        c, s = self._cs
        return _turn(v, c, -s)

    def _local(self, x) -> _Local:
        """The place at a body point x on the ellipse."""
        a, b = self._e
        m = min(a, b)
        # cos t = x / a, sin t = y / b; the outward normal along (cos t / a, sin t / b).
        ct, st = x[0] / a, x[1] / b
        norm = _unit((ct * (m / a), st * (m / b)))
        h = math.hypot(a * st, b * ct)
        radius = (h / a) * (h / b) * h
        c, s = self._cs
        point, outward = _turn(x, c, s), _turn(norm, c, s)
        return _Local(point, (-outward[0], -outward[1]), "curve", (), (radius,))

    def _place_direction(self, u, at):
        a, b = self._e
        w = self._body(u)
        scale = 1.0 / math.hypot(w[0] / a, w[1] / b)
        return self._local((w[0] * scale, w[1] * scale))

    def _nearest(self, q):
        w = self._body(q)
        foot = _ellipsoid_foot(self._e, (abs(w[0]), abs(w[1])))
        return self._local((math.copysign(foot[0], w[0]), math.copysign(foot[1], w[1])))

    def _support(self, n, nearest):
        # The outward normal (x / a^2, y / b^2) along -n: x = (a^2, b^2) * nu / |(a, b) * nu|.
        a, b = self._e
        nu = self._body((-n[0], -n[1]))
        h = math.hypot(a * nu[0], b * nu[1])
        return self._local((a * (a * nu[0] / h), b * (b * nu[1] / h)))

    def _boundary(self, count):
        a, b = self._e
        t = np.linspace(0.0, 2 * np.pi, count, endpoint=False)
        c, s = self._cs
        x, y = a * np.cos(t), b * np.sin(t)
        return np.c_[c * x - s * y, s * x + c * y]


# --- rounded polygons ------------------------------------------------------------------------


def _segment_fraction(phi: float) -> float:
    """phi - sin(phi), without cancellation for small phi."""
    if phi > 1e-2:
        return phi - math.sin(phi)
    p2 = phi * phi
    return phi * p2 / 6.0 * (1.0 - p2 / 20.0 * (1.0 - p2 / 42.0 * (1.0 - p2 / 72.0)))


@dataclass(frozen=True, eq=False)
class RoundedPolygon(Outline):
    """A convex polygon whose every corner is an arc of one radius tangent to both sides.

    Each arc lies inside the polygon; its straight sides are the parts of the polygon's
    sides between the arcs. The centre of ``place`` is the rounded shape's own area
    centroid.

    Parameters
    ----------
    vertices : array_like, shape (n, 2)  [mm]
        A convex polygon (any orientation), at least 3 vertices, none on the straight line
        between its neighbours.
    radius : float  [mm]
        > 0, and small enough that the two arcs on each side fit on it.
    """

    vertices: np.ndarray
    radius: float
    kind: ClassVar[str] = "rounded_polygon"
    dimension: ClassVar[int] = 2

    def __post_init__(self):
        checked = _PolygonChecks(self.vertices)
        for k in np.flatnonzero(checked.turns < 0):
            raise ValueError(f"vertices must make a convex polygon: it turns the other way at "
                             f"vertex {checked.order[k] + 1} {checked.V[k].tolist()}")
        r = _length(self.radius, "radius")
        V, S = checked.V, checked.S
        n = V.shape[0]
        Z = [tuple(float(x) for x in row) for row in (V - V[0]) / S]
        E = [(Z[(k + 1) % n][0] - Z[k][0], Z[(k + 1) % n][1] - Z[k][1]) for k in range(n)]
        L = [_norm(e) for e in E]
        N = [_inward(e) for e in E]
        # tan(phi / 2) at vertex k, phi its exterior angle, from the sides' cross and dot.
        half = [_cross2(E[k - 1], E[k]) / (L[k - 1] * L[k] + _dot(E[k - 1], E[k]))
                for k in range(n)]
        fits = [L[k] / (half[k] + half[(k + 1) % n]) for k in range(n)]
        k = min(range(n), key=lambda i: fits[i])
        largest = fits[k] * S
        if r > largest * (1 + 1e-12):
            a, b = checked.order[k] + 1, checked.order[(k + 1) % n] + 1
            raise ValueError(f"radius {r:.6g} mm does not fit: the arcs at vertices {a} and {b} "
                             f"need {r * (half[k] + half[(k + 1) % n]):.6g} mm of the side "
                             f"between them, which is {L[k] * S:.6g} mm long; the largest "
                             f"radius that fits is {largest:.6g} mm")
        rr = r / S
        C, Tin, Tout, phi = [], [], [], []
        for k in range(n):
            a, b = N[k - 1], N[k]
            along = rr / (1.0 + _dot(a, b))
            C.append((Z[k][0] + along * (a[0] + b[0]), Z[k][1] + along * (a[1] + b[1])))
            Tin.append((C[k][0] - rr * a[0], C[k][1] - rr * a[1]))
            Tout.append((C[k][0] - rr * b[0], C[k][1] - rr * b[1]))
            phi.append(math.atan2(_cross2(E[k - 1], E[k]), _dot(E[k - 1], E[k])))
        # Area centroid: the polygon of the tangent points plus a circular segment per arc.
        T = np.array([p for k in range(n) for p in (Tin[k], Tout[k])])
        area2, (px, py) = _shoelace(T)
        area, mx, my = 0.5 * area2, 0.5 * area2 * px, 0.5 * area2 * py
        for k in range(n):
            segment = 0.5 * rr * rr * _segment_fraction(phi[k])
            out = _unit((-(N[k - 1][0] + N[k][0]), -(N[k - 1][1] + N[k][1])))
            reach = 4.0 * rr * math.sin(phi[k] / 2) ** 3 / (3.0 * _segment_fraction(phi[k]))
            area += segment
            mx += segment * (C[k][0] + reach * out[0])
            my += segment * (C[k][1] + reach * out[1])
        cz = (mx / area, my / area)
        c = (float(V[0, 0]) + S * cz[0], float(V[0, 1]) + S * cz[1])

        def shift(p):
            return (p[0] - cz[0], p[1] - cz[1])

        C, Tin, Tout = [shift(p) for p in C], [shift(p) for p in Tin], [shift(p) for p in Tout]
        inner = _diameter(np.array(C)) if n else 0.0
        size = _finite_size(S * (inner + 2 * rr), "vertices")
        object.__setattr__(self, "vertices", _read_only(V))
        object.__setattr__(self, "radius", r)
        object.__setattr__(self, "_order", tuple(checked.order))
        object.__setattr__(self, "_c", c)
        object.__setattr__(self, "_S", S)
        object.__setattr__(self, "_size", size)
        object.__setattr__(self, "_r", rr)
        object.__setattr__(self, "_pieces", (C, Tin, Tout, N, phi))

    @property
    def centre(self) -> np.ndarray:
        """The rounded shape's area centroid [mm], shape (2,): where the rays of
        ``place`` start."""
        return _read_only(self._c)

    def _arc(self, k, outward) -> _Local:
        C = self._pieces[0][k]
        r = self._r
        return _Local((C[0] + r * outward[0], C[1] + r * outward[1]),
                      (-outward[0], -outward[1]), "arc", (), (r,))

    def _side(self, k, point) -> _Local:
        return _Local(tuple(point), self._pieces[3][k], "side", (), (math.inf,))

    def _place_direction(self, u, at):
        C, Tin, Tout, N, _ = self._pieces
        r = self._r
        n = len(C)
        best = (math.inf, None)
        for k in range(n):
            # The far meeting of the ray with the arc's circle, if its direction from the
            # centre lies on the arc (from the outward normal of side k - 1 to that of k).
            along, off = _dot(u, C[k]), _cross2(u, C[k])
            disc = (r - off) * (r + off)
            if disc < 0:
                continue
            t = along + math.sqrt(disc)
            d = ((t * u[0] - C[k][0]) / r, (t * u[1] - C[k][1]) / r)
            o_prev, o_next = (-N[k - 1][0], -N[k - 1][1]), (-N[k][0], -N[k][1])
            if _cross2(o_prev, d) >= 0 and _cross2(d, o_next) >= 0:
                miss = 0.0
            else:
                miss = r * min(_angle(_unit(d), o_prev), _angle(_unit(d), o_next))
            if miss < best[0]:
                best = (miss, ("arc", k, t, d))
        for k in range(n):
            a, b = Tout[k], Tin[(k + 1) % n]
            e = (b[0] - a[0], b[1] - a[1])
            den = _cross2(u, e)
            if not den > 0:
                continue
            t, s = _cross2(a, e) / den, _cross2(a, u) / den
            miss = max(-s, s - 1.0, 0.0) * _norm(e)
            if miss < best[0]:
                best = (miss, ("side", k, t, None))
        what, k, t, d = best[1]
        if what == "arc":
            return self._arc(k, _unit(d))
        return self._side(k, (t * u[0], t * u[1]))

    def _nearest(self, q):
        C, _, _, N, _ = self._pieces
        r = self._r
        n = len(C)
        edges = [(k, (C[(k + 1) % n][0] - C[k][0], C[(k + 1) % n][1] - C[k][1]))
                 for k in range(n)]
        edges = [(k, e) for k, e in edges if _norm(e) > 0]
        # Signed distances of q from the lines of the inner polygon (of the arc centres).
        depth = [(_cross2(e, (q[0] - C[k][0], q[1] - C[k][1])) / _norm(e), k) for k, e in edges]
        if len(edges) >= 3 and all(dk >= 0 for dk, _ in depth):
            dk, k = min(depth)
            return self._side(k, (q[0] - (dk + r) * N[k][0], q[1] - (dk + r) * N[k][1]))
        feet = [(C[k], "arc", k) for k in range(n)]
        for (depth_k, _), (k, e) in zip(depth, edges, strict=True):
            t = _dot((q[0] - C[k][0], q[1] - C[k][1]), e) / _dot(e, e)
            # Outside, the nearest side has q on its outer side (a stadium's inner polygon
            # is a segment, both of whose sides give the same foot).
            if _SNAP < t < 1 - _SNAP and depth_k <= 0:
                feet.append(((C[k][0] + t * e[0], C[k][1] + t * e[1]), "side", k))
        f, what, k = feet[_closest(q, [foot[0] for foot in feet])]
        if what == "side":
            return self._side(k, (f[0] - r * N[k][0], f[1] - r * N[k][1]))
        if _norm((q[0] - f[0], q[1] - f[1])) > 0:
            d = _unit((q[0] - C[k][0], q[1] - C[k][1]))
        else:
            d = _unit((-(N[k - 1][0] + N[k][0]), -(N[k - 1][1] + N[k][1])))
        return self._arc(k, d)

    def _support(self, n, nearest):
        C, _, _, N, _ = self._pieces
        out = (-n[0], -n[1])
        for k in range(len(C)):
            if _cross2((-N[k - 1][0], -N[k - 1][1]), out) >= 0 and _cross2(
                    out, (-N[k][0], -N[k][1])) >= 0:
                return self._arc(k, out)
        return None  # pragma: no cover - the arcs' normals go all round

    def _candidates(self, q, nearest, reach):
        C, Tin, Tout, N, _ = self._pieces
        out = []
        for k in range(len(C)):
            for T, side, normal in ((Tin[k], k - 1, N[k - 1]), (Tout[k], k, N[k])):
                if _norm((T[0] - q[0], T[1] - q[1])) <= reach:
                    out += [self._arc(k, (-normal[0], -normal[1])), self._side(side, T)]
        return out

    def _boundary(self, count):
        C, Tin, Tout, N, phi = self._pieces
        r = self._r
        n = len(C)
        arcs = [r * p for p in phi]
        sides = [_norm((Tin[(k + 1) % n][0] - Tout[k][0], Tin[(k + 1) % n][1] - Tout[k][1]))
                 for k in range(n)]
        total = sum(arcs) + sum(sides)
        pieces = []
        for k in range(n):
            m = max(2, int(round(count * arcs[k] / total)))
            start = math.atan2(-N[k - 1][1], -N[k - 1][0])
            t = start + np.linspace(0.0, phi[k], m)
            pieces.append(np.c_[C[k][0] + r * np.cos(t), C[k][1] + r * np.sin(t)])
            m = max(0, int(round(count * sides[k] / total)) - 1)
            if m:
                a, b = np.array(Tout[k]), np.array(Tin[(k + 1) % n])
                pieces.append(a + np.outer(np.arange(1, m + 1) / (m + 1), b - a))
        return np.concatenate(pieces)


# --- superellipses -----------------------------------------------------------------------


def _superellipse_arc(a, b, p, V):
    """The superellipse |x/a|^p + |y/b|^p = 1 near (a, 0), as x = a U(V), y = b V with
    U = (1 - V^p)^(1/p), 0 <= V <= 2^(-1/p) (where U >= V).

    Returns the point, the outward unit normal, the curvature, and U'(V), U''(V) (for
    Newton): U' = -(V/U)^(p-1), U'' = -(p-1) (V/U)^(p-2) / U^(p+1), all bounded there.
    """
    U = math.exp(math.log1p(-(V**p)) / p)
    ratio = V / U
    dU = -(ratio ** (p - 1.0))
    d2U = -(p - 1.0) * ratio ** (p - 2.0) / U ** (p + 1.0)
    h = math.hypot(a * dU, b)
    curvature = (a * -d2U / h) * (b / h) / h
    return (a * U, b * V), (b / h, -a * dU / h), curvature, dU, d2U


def _refine(g, lo, hi):
    """A root of g (returning value and slope) in [lo, hi] with g(lo) > 0 > g(hi):
    Newton's steps inside the bracket, bisection otherwise."""
    x = 0.5 * (lo + hi)
    for _ in range(200):
        value, slope = g(x)
        if value == 0:
            return x
        if value > 0:
            lo = x
        else:
            hi = x
        step = x - value / slope if slope != 0 else math.nan
        if not lo < step < hi:
            step = 0.5 * (lo + hi)
        if abs(step - x) <= 2 * _EPS * max(abs(x), _TINY) or hi - lo <= 2 * _EPS * hi:
            return step
        x = step
    return x  # pragma: no cover - the bracket halves at least every other step


@dataclass(frozen=True, eq=False)
class Superellipse(Outline):
    """The curve :math:`|x/a|^p + |y/b|^p = 1`, turned by ``angle`` about ``centre``.

    Parameters
    ----------
    centre : array_like, shape (2,)  [mm]
    axes : array_like, shape (2,)  [mm]
        (a, b) > 0.
    exponent : float
        p >= 2 (2 is an ellipse; larger is squarer, with flat points, radius ``inf``, in
        the middle of the sides).
    angle : float  [rad]
        Of the a axis from frame O's x axis.
    """

    centre: np.ndarray
    axes: tuple
    exponent: float
    angle: float = 0.0
    kind: ClassVar[str] = "superellipse"
    dimension: ClassVar[int] = 2

    #: Samples per octant where ``nearest`` looks for the feet of normals.
    SAMPLES: ClassVar[int] = 32

    def __post_init__(self):
        c = _centre2(self.centre)
        a, b = _lengths(self.axes, "axes", 2, "2 finite numbers > 0 [mm] (the semi-axes a, b)")
        p = _scalar(self.exponent, "exponent", "a finite number >= 2 (2 is an ellipse)",
                    minimum=2.0)
        angle = _scalar(self.angle, "angle", "a finite number [rad]")
        S = _scale(_finite_size(2.0 * max(a, b), "axes"))
        e = (a / S, b / S)
        size = _finite_size(2.0 * S * _superellipse_reach(e[0], e[1], p), "axes")
        _check_extent(c, size)
        object.__setattr__(self, "centre", _read_only(c))
        object.__setattr__(self, "axes", (a, b))
        object.__setattr__(self, "exponent", p)
        object.__setattr__(self, "angle", angle)
        object.__setattr__(self, "_c", c)
        object.__setattr__(self, "_size", size)
        object.__setattr__(self, "_S", S)
        object.__setattr__(self, "_e", e)
        object.__setattr__(self, "_cs", (math.cos(angle), math.sin(angle)))

    def _body(self, v):
        c, s = self._cs
        return _turn(v, c, -s)

    def _octant(self, V, swapped, sx, sy) -> _Local:
        a, b = self._e
        p = self.exponent
        if swapped:
            (y, x), (oy, ox), curvature, _, _ = _superellipse_arc(b, a, p, V)
        else:
            (x, y), (ox, oy), curvature, _, _ = _superellipse_arc(a, b, p, V)
        c, s = self._cs
        point = _turn((sx * x, sy * y), c, s)
        outward = _turn((sx * ox, sy * oy), c, s)
        radius = 1.0 / curvature if curvature > 0 else math.inf
        return _Local(point, (-outward[0], -outward[1]), "curve", (), (radius,))

    def _place_direction(self, u, at):
        a, b = self._e
        p = self.exponent
        w = self._body(u)
        A, B = abs(w[0]) / a, abs(w[1]) / b
        swapped = B > A
        k = (A / B) if swapped else (B / A)
        V = k * math.exp(-math.log1p(k**p) / p)
        return self._octant(V, swapped, math.copysign(1.0, w[0]), math.copysign(1.0, w[1]))

    def _nearest(self, q):
        a, b = self._e
        p = self.exponent
        w = self._body(q)
        qx, qy = abs(w[0]), abs(w[1])
        top = 2.0 ** (-1.0 / p)
        found_all = []
        for swapped in (False, True):
            ea, eb, x0, y0 = (b, a, qy, qx) if swapped else (a, b, qx, qy)

            def g(V, ea=ea, eb=eb, x0=x0, y0=y0):
                (x, y), _, _, dU, d2U = _superellipse_arc(ea, eb, p, V)
                value = (x0 - x) * ea * dU + (y0 - y) * eb
                return value, -(ea * dU) ** 2 + (x0 - x) * ea * d2U - eb * eb

            grid = [top * j / self.SAMPLES for j in range(self.SAMPLES + 1)]
            values = [g(V)[0] for V in grid]
            found = [grid[0], grid[-1]]
            for j in range(self.SAMPLES):
                if values[j] > 0 >= values[j + 1]:
                    found.append(grid[j + 1] if values[j + 1] == 0 else
                                 _refine(g, grid[j], grid[j + 1]))
            for V in found:
                (x, y), *_ = _superellipse_arc(ea, eb, p, V)
                found_all.append(((y, x) if swapped else (x, y), V, swapped))
        _, V, swapped = found_all[_closest((qx, qy), [f[0] for f in found_all])]
        return self._octant(V, swapped, math.copysign(1.0, w[0]), math.copysign(1.0, w[1]))

    def _support(self, n, nearest):
        # The gradient (X^(p-1) / a, Y^(p-1) / b) along nu: X, Y in proportion to
        # (a nu_x)^(1/(p-1)), (b nu_y)^(1/(p-1)), then on the curve.
        a, b = self._e
        p = self.exponent
        nu = self._body((-n[0], -n[1]))
        A, B = a * abs(nu[0]), b * abs(nu[1])
        swapped = B > A
        k = ((A / B) if swapped else (B / A)) ** (1.0 / (p - 1.0))
        V = k * math.exp(-math.log1p(k**p) / p)
        return self._octant(V, swapped, math.copysign(1.0, nu[0]), math.copysign(1.0, nu[1]))

    def _bends(self, local, reach):
        # The curvature grows like |V|^(p - 2) from the middle of a side, without bound in
        # rate for p < 3: judged over the curve within reach (the point's tolerance).
        a, b = self._e
        p = self.exponent
        w = self._body(local.point)
        x, y = abs(w[0]) / a, abs(w[1]) / b
        ea, eb, V = (a, b, y) if x >= y else (b, a, x)
        top = 2.0 ** (-1.0 / p)
        _, _, _, dU, _ = _superellipse_arc(ea, eb, p, min(V, top))
        step = reach / math.hypot(ea * dU, eb)
        samples = {min(abs(V + step * j / 4.0), top) for j in range(-4, 5)}
        if V <= step:
            samples.add(0.0)
        scale = self._size / self._S
        bends = [math.atan(scale * _superellipse_arc(ea, eb, p, v)[2]) for v in samples]
        return min(bends), max(bends)

    def _boundary(self, count):
        a, b = self._e
        p = self.exponent
        m = max(2, count // 8)
        top = 2.0 ** (-1.0 / p)
        V = np.linspace(0.0, top, m + 1)
        U = np.exp(np.log1p(-(V**p)) / p)
        first = np.r_[np.c_[a * U, b * V], np.c_[a * V, b * U][-2::-1]]  # (a, 0) to (0, b)
        back = first[::-1]
        quarter = [first[:-1], back[:-1] * [-1, 1], -first[:-1], back[:-1] * [1, -1]]
        points = np.concatenate(quarter)
        c, s = self._cs
        return np.c_[c * points[:, 0] - s * points[:, 1], s * points[:, 0] + c * points[:, 1]]


def _superellipse_reach(a, b, p) -> float:
    """Largest distance of the superellipse from its centre (half its diameter)."""
    best = max(a, b)
    if p > 2:
        # Where (U / V)^(p - 2) = (a / b)^2 (the one critical point inside the quadrant).
        log_k = 2.0 * math.log(a / b) / (p - 2.0)
        if abs(log_k) < 700:
            big = p * log_k
            lg = big + math.log1p(math.exp(-big)) if big > 0 else math.log1p(math.exp(big))
            V = math.exp(-lg / p)
            U = math.exp(log_k - lg / p)
            best = max(best, math.hypot(a * U, b * V))
    return best


# --- ellipsoids, many at once (the studies' surveys use these) ---------------------------


def checked_ellipsoids(semi_axes, rotation, centre):
    """Semi-axes (..., 3) [mm], rotations (..., 3, 3) (columns: the axes) and centres
    (..., 3) [mm] as float arrays, checked (ValueError naming the argument)."""
    axes = _validate.real_array(semi_axes, "semi_axes")
    if axes.shape[-1:] != (3,) or not np.all(np.isfinite(axes) & (axes > 0)):
        raise ValueError("semi_axes must be finite positive numbers [mm], shape (..., 3)")
    Q = _validate.real_array(rotation, "rotation")
    if Q.shape[-2:] != (3, 3) or not np.allclose(
            np.swapaxes(Q, -1, -2) @ Q, np.eye(3), atol=1e-9):
        raise ValueError("rotation must be orthogonal 3 x 3 matrices (columns: the axes)")
    c = _validate.real_array(centre, "centre")
    if c.shape[-1:] != (3,) or not np.all(np.isfinite(c)):
        raise ValueError("centre must be finite [mm], shape (..., 3)")
    return axes, Q, c


def form_matrix(semi_axes, rotation) -> np.ndarray:
    r"""The form :math:`\mathbf{A} = \mathbf{Q}\,\mathrm{diag}(a^{-2}, b^{-2}, c^{-2})\,
    \mathbf{Q}^T` of ellipsoids [1/mm^2], shape (..., 3, 3): their points satisfy
    :math:`(\mathbf{p} - \mathbf{c})^T \mathbf{A} (\mathbf{p} - \mathbf{c}) = 1`."""
    axes, Q, _ = checked_ellipsoids(semi_axes, rotation, np.zeros(3))
    return (Q * axes[..., None, :] ** -2.0) @ np.swapaxes(Q, -1, -2)


def surface_point(semi_axes, rotation, centre, body_direction) -> np.ndarray:
    """Points of ellipsoids in the body directions given (from the centre) [mm].

    Parameters
    ----------
    semi_axes : array_like, shape (..., 3)  [mm]
    rotation : array_like, shape (..., 3, 3)
        Columns: the directions of the semi-axes in frame O.
    centre : array_like, shape (..., 3)  [mm]
    body_direction : array_like, shape (..., n, 3)
        Directions in the body's frame (need not be unit).

    Returns
    -------
    numpy.ndarray, shape (..., n, 3)  [mm]
    """
    axes, Q, c = checked_ellipsoids(semi_axes, rotation, centre)
    d = _validate.real_array(body_direction, "body_direction")
    norm = np.linalg.norm(d, axis=-1, keepdims=True)
    if d.shape[-1:] != (3,) or not np.all(norm > 0):
        raise ValueError("body_direction must be non-zero 3-vectors, shape (..., n, 3)")
    return _surface_point(axes, Q, c, d, norm)


def _surface_point(axes, Q, c, d, norm=None):
    """:func:`surface_point` of arrays that :func:`checked_ellipsoids` returned and float
    directions ``d``, unchecked: for a search that asks the same ellipsoid many times."""
    if norm is None:
        norm = np.linalg.norm(d, axis=-1, keepdims=True)
    u = d / norm
    scale = 1.0 / np.sqrt(np.sum((u / axes[..., None, :]) ** 2, axis=-1, keepdims=True))
    return c[..., None, :] + (u * scale) @ np.swapaxes(Q, -1, -2)


def _ellipsoid_frame(e, x):
    r"""Outward unit normal, principal radii and first principal direction of ellipsoids
    :math:`\sum (x_i / e_i)^2 = 1` at points x (their own frame, any common unit).

    The point is first moved along its ray onto the surface. The curvatures come in
    closed forms that do not cancel: with :math:`u = x / e` (a unit vector) and
    :math:`r = \min e / e`, the shape operator in a tangent basis is
    :math:`s / (\min e\, |u r|)` with :math:`s_{jk} = \sum_i t_{ji} t_{ki} r_i^2`; its
    larger eigenvalue is the mean plus the half-gap (a hypot, no discriminant), and the
    smaller is the Gaussian curvature :math:`K = (r_0 r_1 r_2 / (\min e\,|u r|^2))^2`
    over it.

    Parameters
    ----------
    e : array_like, shape (..., 3)
    x : array_like, shape (..., 3)

    Returns
    -------
    outward : numpy.ndarray, shape (..., 3)
    radii : numpy.ndarray, shape (..., 2)
        The smaller first.
    direction : numpy.ndarray, shape (..., 3)
        Unit tangent along the first radius's principal axis.
    """
    e, x = np.broadcast_arrays(np.asarray(e, dtype=float), np.asarray(x, dtype=float))
    u = x / e
    m = np.max(np.abs(u), axis=-1, keepdims=True)
    u = u / m
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    e_min = np.min(e, axis=-1, keepdims=True)
    r = e_min / e
    g = u * r
    size = np.linalg.norm(g, axis=-1, keepdims=True)
    outward = g / size
    frame = tangent_frame(outward)
    t1, t2 = frame[..., 0], frame[..., 1]
    r2 = r * r
    s11, s12, s22 = (np.sum(v * w * r2, axis=-1) for v, w in ((t1, t1), (t1, t2), (t2, t2)))
    half = np.hypot(0.5 * (s11 - s22), s12)
    big = 0.5 * (s11 + s22) + half
    unit = e_min[..., 0] * size[..., 0]
    ratio = size[..., 0] / r[..., 0] / r[..., 1] / r[..., 2]
    with np.errstate(over="ignore"):
        radii = np.stack([unit / big, unit * ratio * ratio * big], axis=-1)
    first = s11 >= s22
    v = np.where(first[..., None], np.stack([0.5 * (s11 - s22) + half, s12], -1),
                 np.stack([s12, 0.5 * (s22 - s11) + half], -1))
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    v = np.where(norm > 0, v / np.where(norm > 0, norm, 1.0), np.array([1.0, 0.0]))
    return outward, radii, v[..., 0:1] * t1 + v[..., 1:2] * t2


def surface_geometry(semi_axes, rotation, centre, point):
    """Inward unit normals, principal radii and first principal directions at surface points.

    Parameters
    ----------
    semi_axes, rotation, centre
        As in :func:`surface_point`.
    point : array_like, shape (..., n, 3)  [mm]
        Points on the surfaces (moved along the ray from the centre onto it first).

    Returns
    -------
    normal : numpy.ndarray, shape (..., n, 3)
        Inward (the direction in which a finger there pushes).
    radii : numpy.ndarray, shape (..., n, 2)  [mm]
        Principal radii of curvature, the smaller first (convex: positive).
    direction : numpy.ndarray, shape (..., n, 3)
        Unit tangent along the first radius's principal axis.
    """
    return _surface_geometry(*checked_ellipsoids(semi_axes, rotation, centre), point)


def _surface_geometry(axes, Q, c, point):
    """:func:`surface_geometry` of arrays that :func:`checked_ellipsoids` returned,
    unchecked (as :func:`_surface_point`)."""
    x = np.asarray(point, dtype=float) - c[..., None, :]
    body = x @ Q
    scale = np.max(axes, axis=-1)[..., None, None]
    outward, radii, direction = _ellipsoid_frame(axes[..., None, :] / scale, body / scale)
    Qt = np.swapaxes(Q, -1, -2)
    return -(outward @ Qt), radii * scale, direction @ Qt


# --- spatial outlines --------------------------------------------------------------------


def _centre3(value) -> tuple:
    return tuple(float(v) for v in _numbers(value, "centre", (3,), "3 finite numbers [mm]"))


def _fibonacci(count) -> np.ndarray:
    """count unit vectors spread evenly over the sphere (a golden-angle spiral)."""
    i = np.arange(count)
    z = 1.0 - (2.0 * i + 1.0) / count
    rho = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    phi = i * math.pi * (3.0 - math.sqrt(5.0))
    return np.c_[rho * np.cos(phi), rho * np.sin(phi), z]


class _Spatial(Outline):
    """The body frame of a spatial outline: rows ``_Q`` are its axes in frame O."""

    dimension: ClassVar[int] = 3

    def _body(self, v) -> tuple:
        return tuple(_dot(row, v) for row in self._Q)

    def _world(self, v) -> tuple:
        Q = self._Q
        return tuple(math.fsum(v[i] * Q[i][j] for i in range(3)) for j in range(3))


@dataclass(frozen=True, eq=False)
class Ellipsoid(_Spatial):
    """An ellipsoid.

    Parameters
    ----------
    semi_axes : array_like, shape (3,)  [mm]
        > 0.
    axes : array_like, shape (3, 3), optional
        Rows: the semi-axes' directions in frame O, orthonormal to 1e-5 (either hand;
        made exactly orthonormal). Default: the identity.
    centre : array_like, shape (3,), optional  [mm]
        Default: the origin.
    """

    semi_axes: tuple
    axes: np.ndarray | None = None
    centre: np.ndarray | None = None
    _far: ClassVar[float] = _FAR_SQUARED
    kind: ClassVar[str] = "ellipsoid"

    def __post_init__(self):
        semi = _lengths(self.semi_axes, "semi_axes", 3, "3 finite numbers > 0 [mm]")
        rows = _frame(np.eye(3) if self.axes is None else self.axes, "axes",
                      "3 rows of 3 finite numbers, orthonormal: the semi-axes' directions")
        c = _centre3(np.zeros(3) if self.centre is None else self.centre)
        size = _finite_size(2.0 * max(semi), "semi_axes")
        _check_extent(c, size)
        S = _scale(size)
        object.__setattr__(self, "semi_axes", semi)
        object.__setattr__(self, "axes", _read_only(rows))
        object.__setattr__(self, "centre", _read_only(c))
        object.__setattr__(self, "_c", c)
        object.__setattr__(self, "_size", size)
        object.__setattr__(self, "_S", S)
        object.__setattr__(self, "_e", tuple(a / S for a in semi))
        object.__setattr__(self, "_Q", tuple(tuple(float(v) for v in row) for row in rows))

    def _local(self, x) -> _Local:
        outward, radii, direction = _ellipsoid_frame(self._e, x)
        n = self._world(tuple(-float(v) for v in outward))
        return _Local(self._world(x), _unit(n), "surface", (), tuple(float(v) for v in radii),
                      _unit(self._world(tuple(float(v) for v in direction))))

    def _place_direction(self, u, at):
        w = self._body(u)
        scale = 1.0 / _norm([a / b for a, b in zip(w, self._e, strict=True)])
        return self._local(tuple(a * scale for a in w))

    def _nearest(self, q):
        w = self._body(q)
        foot = _ellipsoid_foot(self._e, tuple(abs(v) for v in w))
        return self._local(tuple(math.copysign(f, v) for f, v in zip(foot, w, strict=True)))

    def _support(self, n, nearest):
        nu = self._body(tuple(-v for v in n))
        h = _norm([a * v for a, v in zip(self._e, nu, strict=True)])
        return self._local(tuple(a * (a * v / h) for a, v in zip(self._e, nu, strict=True)))

    def _boundary(self, count):
        U = _fibonacci(count)
        Q = np.array(self._Q)
        W = U @ Q.T
        X = W / np.linalg.norm(W / np.array(self._e), axis=1, keepdims=True)
        return X @ Q


@dataclass(frozen=True, eq=False)
class Sphere(_Spatial):
    """A sphere.

    Parameters
    ----------
    centre : array_like, shape (3,)  [mm]
    radius : float  [mm]
        > 0.
    """

    centre: np.ndarray
    radius: float
    kind: ClassVar[str] = "sphere"

    def __post_init__(self):
        c = _centre3(self.centre)
        R = _length(self.radius, "radius")
        size = _finite_size(2.0 * R, "radius")
        _check_extent(c, size)
        object.__setattr__(self, "centre", _read_only(c))
        object.__setattr__(self, "radius", R)
        object.__setattr__(self, "_c", c)
        object.__setattr__(self, "_size", size)
        object.__setattr__(self, "_S", _scale(size))
        object.__setattr__(self, "_r", R / self._S)
        object.__setattr__(self, "_Q", ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)))

    def _local(self, u) -> _Local:
        r = self._r
        return _Local(tuple(r * v for v in u), tuple(-v for v in u), "surface", (), (r, r),
                      _any_tangent(u))

    def _place_direction(self, u, at):
        return self._local(u)

    def _nearest(self, q):
        return self._local(_unit(q) if _norm(q) > 0 else (1.0, 0.0, 0.0))

    def _support(self, n, nearest):
        return self._local(tuple(-v for v in n))

    def _boundary(self, count):
        return self._r * _fibonacci(count)


@dataclass(frozen=True, eq=False)
class Cylinder(_Spatial):
    """A solid circular cylinder with flat caps; the rims where they meet the side are
    sharp edges.

    Parameters
    ----------
    centre : array_like, shape (3,)  [mm]
        Midway between the caps, on the axis.
    axis : array_like, shape (3,)
        Its direction in frame O (any length, not zero).
    radius : float  [mm]
        > 0.
    length : float  [mm]
        Between the caps, > 0.
    """

    centre: np.ndarray
    axis: np.ndarray
    radius: float
    length: float
    kind: ClassVar[str] = "cylinder"

    def __post_init__(self):
        c = _centre3(self.centre)
        k = _unit(_numbers(self.axis, "axis", (3,), "3 finite numbers, not all 0"), "axis")
        R = _length(self.radius, "radius")
        L = _length(self.length, "length")
        size = _finite_size(2.0 * math.hypot(R, 0.5 * L), "radius and length")
        _check_extent(c, size)
        S = _scale(size)
        e1 = _any_tangent(k)
        e2 = _cross3(k, e1)
        object.__setattr__(self, "centre", _read_only(c))
        object.__setattr__(self, "axis", _read_only(k))
        object.__setattr__(self, "radius", R)
        object.__setattr__(self, "length", L)
        object.__setattr__(self, "_c", c)
        object.__setattr__(self, "_size", size)
        object.__setattr__(self, "_S", S)
        object.__setattr__(self, "_R", R / S)
        object.__setattr__(self, "_h", 0.5 * L / S)
        object.__setattr__(self, "_Q", (e1, e2, k))

    def _local(self, which, z, out, along=None) -> _Local:
        """The place on the side (at height z), a cap or a rim (z's sign) in the radial
        direction ``out``; ``along`` is the distance from the axis on a cap."""
        k, R, h = self._Q[2], self._R, self._h
        sign = math.copysign(1.0, z)
        around = _unit(_cross3(k, out))
        if which == "side":
            point = tuple(z * a + R * b for a, b in zip(k, out, strict=True))
            return _Local(point, tuple(-v for v in out), "side", (), (R, math.inf), around)
        if which == "cap":
            point = tuple(sign * h * a + along * b for a, b in zip(k, out, strict=True))
            return _Local(point, tuple(-sign * v for v in k), "cap", (), (math.inf, math.inf),
                          tuple(out))
        point = tuple(sign * h * a + R * b for a, b in zip(k, out, strict=True))
        return _Local(point, None, "rim", (tuple(-v for v in out), tuple(-sign * v for v in k)),
                      (R, 0.0), around)

    def _split(self, v):
        """Height along the axis, unit radial direction, distance from the axis."""
        k = self._Q[2]
        z = _dot(v, k)
        radial = [a - z * b for a, b in zip(v, k, strict=True)]
        r = _norm(radial)
        return z, (_unit(radial) if r > 0 else self._Q[0]), r

    def _place_direction(self, u, at):
        z, out, r = self._split(u)
        side = self._R / r if r > 0 else math.inf
        cap = self._h / abs(z) if z != 0 else math.inf
        if abs(side - cap) <= _SNAP * min(side, cap):
            return self._local("rim", z, out)
        if side < cap:
            return self._local("side", side * z, out)
        return self._local("cap", z, out, cap * r)

    def _nearest(self, q):
        z, out, r = self._split(q)
        R, h = self._R, self._h
        if r >= R * (1 - _SNAP) and abs(z) >= h * (1 - _SNAP):
            return self._local("rim", z, out)
        if r > R or (abs(z) <= h and R - r <= h - abs(z)):
            return self._local("side", max(-h, min(h, z)), out)
        return self._local("cap", z if z != 0 else 1.0, out, min(r, R))

    def _support(self, n, nearest):
        if nearest.feature != "side":
            return None
        _, out, r = self._split(tuple(-v for v in n))
        z = _dot(nearest.point, self._Q[2])
        return self._local("side", z, out) if r > 0 else None

    def _candidates(self, q, nearest, reach):
        z, out, r = self._split(nearest.point)
        R, h = self._R, self._h
        side, cap = R - r <= reach, h - abs(z) <= reach
        out_places = []
        if side:
            out_places.append(self._local("side", z, out))
        if cap:
            out_places.append(self._local("cap", z if z != 0 else 1.0, out, min(r, R)))
        if side and cap:
            out_places.append(self._local("rim", z, out))
        return out_places

    def _boundary(self, count):
        e1, e2, k = (np.array(v) for v in self._Q)
        rim = max(4, count // 8)
        U = _fibonacci(max(1, count - 2 * rim))
        z = U @ k
        radial = U - np.outer(z, k)
        r = np.linalg.norm(radial, axis=1)
        with np.errstate(divide="ignore"):
            t = np.minimum(np.where(r > 0, self._R / np.where(r > 0, r, 1.0), np.inf),
                           np.where(z != 0, self._h / np.where(z != 0, np.abs(z), 1.0), np.inf))
        phi = np.linspace(0.0, 2 * np.pi, rim, endpoint=False)
        ring = self._R * (np.outer(np.cos(phi), e1) + np.outer(np.sin(phi), e2))
        return np.concatenate([U * t[:, None], ring + self._h * k, ring - self._h * k])


@dataclass(frozen=True, eq=False)
class Box(_Spatial):
    """A rectangular box.

    Parameters
    ----------
    centre : array_like, shape (3,)  [mm]
    sides : array_like, shape (3,)  [mm]
        The full edge lengths (lx, ly, lz) along its axes, > 0.
    axes : array_like, shape (3, 3), optional
        Rows: the directions of lx, ly, lz in frame O, orthonormal to 1e-5 (either hand;
        made exactly orthonormal). Default: the identity.
    """

    centre: np.ndarray
    sides: tuple
    axes: np.ndarray | None = None
    kind: ClassVar[str] = "box"

    def __post_init__(self):
        c = _centre3(self.centre)
        sides = _lengths(self.sides, "sides", 3, "3 finite numbers > 0 [mm] (full edge lengths)")
        rows = _frame(np.eye(3) if self.axes is None else self.axes, "axes",
                      "3 rows of 3 finite numbers, orthonormal: the directions of the sides")
        size = _finite_size(2.0 * _norm([0.5 * s for s in sides]), "sides")
        _check_extent(c, size)
        S = _scale(size)
        object.__setattr__(self, "centre", _read_only(c))
        object.__setattr__(self, "sides", sides)
        object.__setattr__(self, "axes", _read_only(rows))
        object.__setattr__(self, "_c", c)
        object.__setattr__(self, "_size", size)
        object.__setattr__(self, "_S", S)
        object.__setattr__(self, "_h", tuple(0.5 * s / S for s in sides))
        object.__setattr__(self, "_Q", tuple(tuple(float(v) for v in row) for row in rows))

    def _local(self, x, active) -> _Local:
        """The place at body point x on the faces ``active`` (1 to 3 of them)."""
        h, Q = self._h, self._Q
        x = list(x)
        for i in active:
            x[i] = math.copysign(h[i], x[i])
        normals = [tuple(-math.copysign(1.0, x[i]) * v for v in Q[i]) for i in active]
        point = self._world(x)
        if len(active) == 1:
            i = active[0]
            return _Local(point, normals[0], "face", (), (math.inf, math.inf), Q[(i + 1) % 3])
        if len(active) == 2:
            k = 3 - active[0] - active[1]
            return _Local(point, None, "edge", tuple(normals), (math.inf, 0.0), Q[k])
        return _Local(point, None, "corner", tuple(normals), (0.0, 0.0), None)

    def _place_direction(self, u, at):
        w = self._body(u)
        t = [h / abs(v) if v != 0 else math.inf for h, v in zip(self._h, w, strict=True)]
        least = min(t)
        active = [i for i in range(3) if t[i] <= least * (1 + _SNAP)]
        return self._local([least * v for v in w], active)

    def _nearest(self, q):
        x = list(self._body(q))
        h = self._h
        if any(abs(v) > b for v, b in zip(x, h, strict=True)):
            x = [max(-b, min(b, v)) for v, b in zip(x, h, strict=True)]
        else:
            i = min(range(3), key=lambda j: h[j] - abs(x[j]))
            x[i] = math.copysign(h[i], x[i])
        active = [i for i in range(3) if abs(x[i]) >= h[i] * (1 - _SNAP)]
        return self._local(x, active)

    def _candidates(self, q, nearest, reach):
        x = list(self._body(nearest.point))
        near = [i for i in range(3) if self._h[i] - abs(x[i]) <= reach]
        subsets = [[i] for i in near] + [[i, j] for i in near for j in near if i < j]
        if len(near) == 3:
            subsets.append(near)
        return [self._local(x, s) for s in subsets]

    def _boundary(self, count):
        Q = np.array(self._Q)
        h = np.array(self._h)
        U = _fibonacci(max(1, count - 8))
        W = U @ Q.T
        with np.errstate(divide="ignore"):
            t = np.min(np.where(W != 0, h / np.where(W != 0, np.abs(W), 1.0), np.inf), axis=1)
        signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)])
        return np.concatenate([(W * t[:, None]) @ Q, (signs * h) @ Q])


#: The outline classes by kind.
KINDS = {cls.kind: cls for cls in (Polygon, Circle, Ellipse, RoundedPolygon, Superellipse,
                                    Ellipsoid, Sphere, Cylinder, Box)}
#: The planar kinds and the spatial kinds, in the order of the docs.
PLANAR_KINDS = ("polygon", "circle", "ellipse", "rounded_polygon", "superellipse")
SPATIAL_KINDS = ("ellipsoid", "sphere", "cylinder", "box")
