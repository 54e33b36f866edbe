r"""From contacts to the grasp: paper Eqs. 6–7, for any number of planar contacts.

A grasp is a list of :class:`Contact`; many grasps at once are a :class:`GraspArray`,
and every numeric result of one grasp is computed by the array code. Each contact is
given in the global frame O by where it touches the object and the direction in
which the finger pushes; :meth:`Contact.frame` turns that into the paper's
:math:`(\Phi_i, d_{x_i}, d_{y_i})` of Fig. 2: the local :math:`y_i` axis is the
force direction :math:`(\sin\Phi_i, \cos\Phi_i)`, and :math:`d_i` is O as seen
from the contact point :math:`p_i` in the local frame, :math:`p_i = -R(\Phi_i)^T d_i`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import cache

import numpy as np

from .. import _validate
from . import _numeric_forms
from .contact import _entrywise, local_stiffness, local_stiffness_array
from .curvature import check_pair, curvature_from_radius, inside_model, why_outside


@cache
def _symbols():
    import sympy as sp

    return dict(zip(("phi", "d_x", "d_y"), sp.symbols("Phi_i d_x_i d_y_i", real=True),
                    strict=True))


def __getattr__(name):
    """The symbols ``phi, d_x, d_y`` of Eq. 7, made (with sympy) on first use."""
    if name in ("phi", "d_x", "d_y"):
        return _symbols()[name]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def transformation_symbolic(angle=None, dx=None, dy=None):
    r"""Transformation matrix :math:`\mathbf{T}_i`, paper Eq. 7.

    .. math::
        \mathbf{T}_i = \begin{bmatrix} \cos\Phi_i & -\sin\Phi_i & d_{y_i} \\
        \sin\Phi_i & \cos\Phi_i & -d_{x_i} \\ 0 & 0 & 1 \end{bmatrix}

    It maps the object's motion :math:`(\Delta x, \Delta y, \Delta\theta)` about
    O to its motion at :math:`O_i` in the local frame. The arguments default to the
    symbols :math:`\Phi_i, d_{x_i}, d_{y_i}`.
    """
    import sympy as sp

    symbols = _symbols()
    angle = symbols["phi"] if angle is None else angle
    dx = symbols["d_x"] if dx is None else dx
    dy = symbols["d_y"] if dy is None else dy
    return sp.Matrix([[sp.cos(angle), -sp.sin(angle), dy],
                      [sp.sin(angle), sp.cos(angle), -dx],
                      [0, 0, 1]])


def grasp_stiffness_symbolic(transformations, local_stiffnesses):
    r""":math:`\mathbf{K}_{tot} = \sum_i \mathbf{T}_i^T \mathbf{K}_i \mathbf{T}_i`, paper Eq. 6."""
    import sympy as sp

    if len(transformations) != len(local_stiffnesses):
        raise ValueError("transformations and local_stiffnesses must have the same length, got "
                         f"{len(transformations)} and {len(local_stiffnesses)}")
    K = sp.zeros(3, 3)
    for T, K_i in zip(transformations, local_stiffnesses, strict=True):
        K += T.T * K_i * T
    return K.applyfunc(sp.simplify)


@cache
def _numeric_transformation():
    return _entrywise(_numeric_forms.transformation)


def tangent(direction) -> np.ndarray:
    r"""The contact's local :math:`x_i` axis (Eq. 7): its force direction turned by -90 degrees.

    Parameters
    ----------
    direction : array_like, shape (..., 2)
        Unit force directions :math:`(\sin\Phi_i, \cos\Phi_i)`.

    Returns
    -------
    numpy.ndarray, shape (..., 2)
        :math:`(\cos\Phi_i, -\sin\Phi_i)`.
    """
    n = np.asarray(direction, dtype=float)
    return np.stack([n[..., 1], -n[..., 0]], axis=-1)


@dataclass(frozen=True)
class Contact:
    """One frictionless contact of a planar grasp.

    Parameters
    ----------
    position : array_like, shape (2,)  [mm]
        Contact point in the global frame O.
    direction : array_like, shape (2,)
        Direction of the finger's force on the object; normalised here.
    finger_curvature : float  [1/mm]
        :math:`K_A`, signed (negative is concave); ``inf`` for a pointed tip.
    object_curvature : float  [1/mm]
        :math:`K_B`, signed; ``inf`` at a vertex of the object.
    stiffness : float  [N/mm]
        Normal stiffness :math:`k_n \\ge 0`; ``inf`` for a rigid contact.
    preload : float  [N]
        Initial contact force :math:`F_{n0} \\ge 0`.
    """

    position: np.ndarray
    direction: np.ndarray
    finger_curvature: float
    object_curvature: float
    stiffness: float
    preload: float

    def __post_init__(self):
        position = _validate.vector2(self.position, "position")
        direction = _validate.vector2(self.direction, "direction")
        ka = _validate.curvature(self.finger_curvature, "finger_curvature")
        kb = _validate.curvature(self.object_curvature, "object_curvature")
        k = _validate.real(self.stiffness, "stiffness", allow_inf=True, minimum=0.0)
        f = _validate.real(self.preload, "preload", minimum=0.0)
        fields = _checked(position[None, None], direction[None, None], np.array([[ka]]),
                          np.array([[kb]]), np.array([[k]]), np.array([[f]]), single=True)
        set_ = object.__setattr__
        set_(self, "position", fields[0][0, 0])
        set_(self, "direction", fields[1][0, 0])
        for name, value in zip(("finger_curvature", "object_curvature", "stiffness", "preload"),
                               fields[2:], strict=True):
            set_(self, name, float(value[0, 0]))

    @property
    def rigid(self) -> bool:
        """True for infinite normal stiffness: the contact is a constraint."""
        return math.isinf(self.stiffness)

    def frame(self) -> tuple[float, float, float]:
        r"""The paper's :math:`(\Phi_i, d_{x_i}, d_{y_i})` [rad, mm, mm] of this contact."""
        nx, ny = self.direction
        angle = math.atan2(nx, ny)
        c, s = math.cos(angle), math.sin(angle)
        px, py = self.position
        return angle, -(c * px - s * py), -(s * px + c * py)

    def transformation(self) -> np.ndarray:
        """Numeric :math:`\\mathbf{T}_i` of Eq. 7, shape (3, 3)."""
        return _numeric_transformation()(*self.frame())

    def local_stiffness(self, rigid_as_zero: bool = False) -> np.ndarray:
        """Numeric :math:`\\mathbf{K}_i` of Eq. 5; a rigid contact's k can be left out."""
        k = 0.0 if (rigid_as_zero and self.rigid) else self.stiffness
        return local_stiffness(self.finger_curvature, self.object_curvature, k, self.preload)

    def preload_wrench(self) -> np.ndarray:
        """Wrench ``(F_x, F_y, M_O)`` [N, N, N mm] of the preload on the object about O."""
        fx, fy = self.preload * self.direction
        px, py = self.position
        return np.array([fx, fy, px * fy - py * fx])

    def moved(self, rotation: float, translation) -> Contact:
        """The same contact after a rigid motion of the whole grasp [rad, mm]."""
        c, s = math.cos(rotation), math.sin(rotation)
        R = np.array([[c, -s], [s, c]])
        shift = _validate.vector2(translation, "translation")
        return Contact(R @ self.position + shift, R @ self.direction, self.finger_curvature,
                       self.object_curvature, self.stiffness, self.preload)


def _real(values, name: str, shape=None) -> np.ndarray:
    return _validate.real_array(values, name, shape, allow_nan=True)  # nan named per field


def _first_bad(mask) -> tuple:
    return tuple(int(i) for i in np.argwhere(mask)[0])


#: Contact points farther than this from O [mm] are refused: the verdict's terms hold their
#: squares (the moments of the springs about O), which overflow float64 beyond about 1e154.
MAX_POSITION = 1e150
#: Contacts closer together than this [mm] (their RMS distance from their centroid) are
#: refused: a turn's unit is that length, and its reciprocal squared overflows float64.
MIN_SIZE = 1e-100
#: Preloads above this [N] are refused: the verdict's terms multiply them by radii and
#: positions, which overflow float64 beyond it (give forces in a larger unit instead).
MAX_PRELOAD = 1e150
#: Preloads below this [N] (but above 0) underflow in the products of the balance and of
#: Eq. 5 (the smallest normal float is 2.2e-308); give forces in a smaller unit instead.
SMALLEST_PRELOAD = 1e-290


def _one_contact_is_fine(position, direction, stiffness, preload) -> bool:
    """The checks of :func:`_checked` for one contact, in plain floats (a fast path)."""
    p = [float(v) for v in position.ravel()]
    n = [float(v) for v in direction.ravel()]
    k, f = float(stiffness.ravel()[0]), float(preload.ravel()[0])
    return (all(math.isfinite(v) and abs(v) <= MAX_POSITION for v in p)
            and all(math.isfinite(v) for v in n) and max(abs(n[0]), abs(n[1])) > 0
            and k >= 0 and math.isfinite(f)
            and (f == 0 or SMALLEST_PRELOAD <= f <= MAX_PRELOAD))


def checked_common(position, direction, stiffness, preload, single: bool = False):
    """The checks every grasp's contacts get, in the plane and in space.

    Arrays of shape (m, n) (and (m, n, d) for the vectors, d = 2 or 3); returns the
    positions, the directions normalised (by their largest component first, so that huge
    vectors do not overflow), the stiffnesses and the preloads. Messages name the field
    and, for arrays, the first bad entry (``single``: one contact, no index).
    """
    def at(i):
        return "" if single else f"[{i}]"

    d = position.shape[-1]
    for name, array in (("position", position), ("direction", direction)):
        bad = ~np.all(np.isfinite(array), axis=-1)
        if bad.any():
            i = _first_bad(bad)
            raise ValueError(f"{name}{at(i)} must be {d} finite numbers, got {array[i].tolist()}")
    far = np.max(np.abs(position), axis=-1) > MAX_POSITION
    if far.any():
        i = _first_bad(far)
        raise ValueError(f"position{at(i)} = {position[i].tolist()} is more than "
                         f"{MAX_POSITION:g} mm from O: the squares of the positions overflow "
                         "float64; give the grasp in a larger unit, or nearer O")
    if position.shape[1] > 1:
        length = centroid_and_length(position)[1]
        tiny = length < MIN_SIZE
        if tiny.any():
            i = int(np.flatnonzero(tiny)[0])
            raise ValueError(f"position{'' if single else f'[{i}]'}: the contacts lie within "
                             f"{length[i]:.3g} mm of their centroid, less than {MIN_SIZE:g} mm: "
                             "a turn's unit is that length, and its square's reciprocal "
                             "overflows float64; give the grasp in a smaller unit")
    big = np.max(np.abs(direction), axis=-1, keepdims=True)
    if not np.all(big > 0):
        raise ValueError(f"direction{at(_first_bad(big[..., 0] == 0))} must be a non-zero "
                         "vector (the line of the contact force)")
    direction = direction / big
    length = (np.hypot(direction[..., 0], direction[..., 1]) if d == 2
              else np.sqrt(np.sum(direction**2, axis=-1)))
    direction = direction / length[..., None]
    bad = np.isnan(stiffness) | ~(stiffness >= 0)
    if bad.any():
        i = _first_bad(bad)
        raise ValueError(f"stiffness{at(i)} must be >= 0 [N/mm] or inf, got {stiffness[i]}")
    bad = ~np.isfinite(preload) | ~(preload >= 0)
    if bad.any():
        i = _first_bad(bad)
        raise ValueError(f"preload{at(i)} must be finite and >= 0 [N], got {preload[i]}")
    huge = preload > MAX_PRELOAD
    if huge.any():
        i = _first_bad(huge)
        raise ValueError(f"preload{at(i)} = {preload[i]:g} N is more than {MAX_PRELOAD:g} N: "
                         "its products with the radii and positions overflow float64; give "
                         "forces in a larger unit")
    tiny = (preload > 0) & (preload < SMALLEST_PRELOAD)
    if tiny.any():
        i = _first_bad(tiny)
        raise ValueError(f"preload{at(i)} = {preload[i]:g} N underflows: preloads between 0 and "
                         f"{SMALLEST_PRELOAD:g} N lose their digits in float64 (the balance "
                         "could not be checked); give forces in a smaller unit")
    return position, direction, stiffness, preload


def _checked(position, direction, finger_curvature, object_curvature, stiffness, preload,
             single: bool = False):
    """The checks of planar contact fields, for :class:`Contact` and :class:`GraspArray`:
    :func:`checked_common` and the curvature pair (:func:`graspnb.model.curvature.check_pair`).
    """
    if single and _one_contact_is_fine(position, direction, stiffness, preload):
        check_pair(finger_curvature, object_curvature)
        big = max(abs(float(direction[0, 0, 0])), abs(float(direction[0, 0, 1])))
        unit = direction / big
        return (position, unit / math.hypot(*unit[0, 0]), finger_curvature, object_curvature,
                stiffness, preload)
    position, direction, stiffness, preload = checked_common(position, direction, stiffness,
                                                             preload, single)
    check_pair(finger_curvature, object_curvature,
               None if single else (lambda i: f"[{i}]"))
    return position, direction, finger_curvature, object_curvature, stiffness, preload


def centroid_and_length(position) -> tuple:
    """Centroid of contact points, shape (m, d), and their RMS distance from it, shape (m,)
    [mm] (1 mm where all coincide), for points of any dimension d, shape (m, n, d)."""
    position = np.asarray(position, dtype=float)
    centroid = position.mean(axis=1)
    arm = position - centroid[:, None]
    big = np.max(np.abs(arm), axis=(1, 2))
    if np.all((big == 0) | ((big > 1e-100) & (big < 1e100))):
        length = np.sqrt(np.mean(np.sum(arm**2, axis=-1), axis=1))
    else:  # squares of huge or tiny arms would overflow or underflow: scale them first
        safe = np.where(big > 0, big, 1.0)
        length = safe * np.sqrt(np.mean(np.sum((arm / safe[:, None, None]) ** 2, axis=-1),
                                        axis=1))
    return centroid, np.where(length > 0, length, 1.0)


def congruence(T, K) -> np.ndarray:
    """``T^T K T`` over the last two axes, with exact zeros kept as zeros.

    An entry of ``K`` beyond float64 (a tip radius near 1e308 mm gives a rotational
    stiffness F_n0 * rho that overflows to inf) must not turn the exact zeros of ``T``
    into NaN: the congruence then sums only the products of nonzero factors.
    """
    T, K = np.asarray(T, dtype=float), np.asarray(K, dtype=float)
    if np.isfinite(K).all():
        return np.swapaxes(T, -1, -2) @ K @ T
    Ta = T[..., :, None, :, None]  # T[a, p]
    Tb = T[..., None, :, None, :]  # T[b, q]
    Kab = K[..., :, :, None, None]
    with np.errstate(invalid="ignore", over="ignore"):
        terms = Ta * Kab * Tb
    terms = np.where((Ta == 0) | (Kab == 0) | (Tb == 0), 0.0, terms)
    with np.errstate(invalid="ignore"):
        return terms.sum(axis=(-4, -3))


def _norm(v) -> np.ndarray:
    """Euclidean norm over the last axis, scaled first so that huge entries do not overflow."""
    v = np.asarray(v, dtype=float)
    # Component by component (the axis is short): the sums of numpy's reduction, in its order.
    parts = [v[..., i] for i in range(v.shape[-1])]
    big = np.abs(parts[0])
    for part in parts[1:]:
        big = np.maximum(big, np.abs(part))
    safe = np.where(big > 0, big, 1.0)
    total = (parts[0] / safe) ** 2
    for part in parts[1:]:
        total = total + (part / safe) ** 2
    return np.where(big > 0, safe * np.sqrt(total), 0.0)


def _moment(arm, force) -> np.ndarray:
    """Moments of forces about a point: shape (..., 1) in the plane, (..., 3) in space."""
    if arm.shape[-1] == 2:
        return (arm[..., 0] * force[..., 1] - arm[..., 1] * force[..., 0])[..., None]
    return np.cross(arm, force)


class Grasps:
    """Many grasps of one dimension, as arrays: what planar and spatial grasps share.

    :class:`GraspArray` (the plane, the paper's case) and
    :class:`graspnb.model.spatial.SpatialGraspArray` (space) are its two forms; the
    dimension is a property (:attr:`dimension`), and everything that does not depend on
    it lives here: the reference point and length, the net preload wrench, the
    equilibrium test, K_tot (Eq. 6), and the terms the verdict takes
    (:func:`graspnb.model.definiteness.verdict_terms`). Every field is indexed
    ``[grasp, contact]``: ``position`` and ``direction`` (m, n, d) [mm], ``stiffness``
    (m, n) [N/mm] and ``preload`` (m, n) [N].
    """

    #: 2 in the plane, 3 in space.
    dimension: int = 0
    #: Names of the motion coordinates of the stiffness matrices, in order.
    coordinates: tuple = ()
    #: How a motion is printed in a reason, e.g. ``(dx, dy, dtheta)``.
    motion_text: str = ""
    #: Index of the normal displacement in a contact's local motion (the row of its spring).
    normal_axis: int = 0

    def __len__(self):
        return self.position.shape[0]

    @property
    def n_contacts(self) -> int:
        return self.position.shape[1]

    @property
    def rigid(self) -> np.ndarray:
        """Shape (m, n): contacts with infinite stiffness (constraints)."""
        return np.isinf(self.stiffness)

    def reference(self) -> tuple[np.ndarray, np.ndarray]:
        """The point and length that make every verdict independent of frame and unit.

        Returns
        -------
        centroid : numpy.ndarray, shape (m, d)  [mm]
            Mean of the contact points.
        length : numpy.ndarray, shape (m,)  [mm]
            RMS distance of the contact points from it (1 mm where all coincide).
        """
        # Computed once: the equilibrium test and the verdict both need it, and the
        # positions are read-only. The arrays returned are read-only too.
        cached = self.__dict__.get("_reference")
        if cached is None:
            cached = centroid_and_length(self.position)
            for array in cached:
                array.setflags(write=False)
            object.__setattr__(self, "_reference", cached)
        return cached

    def net_wrench(self, about: str = "O") -> np.ndarray:
        """Net preload wrench on the object: ``(F, M)`` [N, N mm].

        Shape (m, 3) in the plane, ``(F_x, F_y, M)``; (m, 6) in space,
        ``(F_x, F_y, F_z, M_x, M_y, M_z)``. ``about``: ``'O'``, or ``'centroid'`` (the
        contacts' centroid, as :meth:`equilibrium_residual` takes it: far from O, the
        moment about O loses the digits of a small net moment).
        """
        if about not in ("O", "centroid"):
            raise ValueError(f"about must be 'O' or 'centroid', got {about!r}")
        force = self.preload[..., None] * self.direction
        arm = self.position if about == "O" else self.position - self.reference()[0][:, None]
        return np.concatenate([force.sum(axis=1), _moment(arm, force).sum(axis=1)], axis=-1)

    def equilibrium_residual(self) -> np.ndarray:
        """Net preload wrench relative to the total preload, shape (m,), dimensionless.

        ``max(|F_net|, |M_net| / L) / sum(F_n0)``, with the moment about the contacts'
        centroid and L of :meth:`Grasps.reference`: the same in every frame and unit.
        """
        centroid, length = self.reference()
        force = self.preload[..., None] * self.direction
        moment = _moment(self.position - centroid[:, None], force).sum(axis=1)
        net = _norm(force.sum(axis=1))
        total = self.preload.sum(axis=1)
        residual = np.maximum(net, _norm(moment) / length)
        return np.where(total > 0, residual / np.where(total > 0, total, 1.0), 0.0)

    def in_equilibrium(self) -> np.ndarray:
        """Shape (m,): the preloads balance to ``equilibrium_tolerance``."""
        return self.equilibrium_residual() <= self.equilibrium_tolerance

    def check_equilibrium(self) -> None:
        """Raise ``ValueError``, naming the first unbalanced grasp, unless all are in equilibrium.

        Only about an equilibrium is K_tot a stiffness (and symmetric).
        """
        balanced = self.in_equilibrium()
        if not balanced.all():
            i = int(np.flatnonzero(~balanced)[0])
            units = "N, N, N mm" if self.dimension == 2 else "N, N, N, N mm, N mm, N mm"
            raise ValueError(
                f"{np.sum(~balanced)} of {len(self)} grasps are not in equilibrium (the first "
                f"is grasp {i}, net wrench {np.round(self.net_wrench()[i], 12).tolist()} "
                f"{units}, relative residual {self.equilibrium_residual()[i]:.2e} > "
                f"equilibrium_tolerance {self.equilibrium_tolerance:g}), so K_tot is not a "
                "stiffness about an equilibrium")

    def stiffness_matrices(self, require_equilibrium: bool = True,
                           rigid_as_zero: bool = False) -> np.ndarray:
        r""":math:`\mathbf{K}_{tot} = \sum_i \mathbf{T}_i^T \mathbf{K}_i \mathbf{T}_i`, Eq. 6.

        Parameters
        ----------
        require_equilibrium : bool
            K_tot is the tangent stiffness about an equilibrium only when the preloads
            balance; otherwise ``ValueError``, unless this is False (then the sum is
            returned as it is, for study: it is not symmetric).
        rigid_as_zero : bool
            Leave out the normal stiffness of rigid contacts (their preload terms stay).
            Without it a rigid contact raises ``ValueError``.

        Returns
        -------
        numpy.ndarray, shape (m, 3, 3) or (m, 6, 6)
            About O, order :attr:`coordinates`, [N/mm, N, N mm].
        """
        self._check_stiffness(require_equilibrium, rigid_as_zero)
        return congruence(self.transformations(),
                          self.local_stiffnesses(rigid_as_zero=True)).sum(axis=1)

    def _check_stiffness(self, require_equilibrium: bool, rigid_as_zero: bool) -> None:
        if self.rigid.any() and not rigid_as_zero:
            raise ValueError(f"contacts {_first_bad(self.rigid)} are rigid (stiffness=inf), so "
                             "K_tot is not finite; use graspnb.reduced_stiffness(grasp) (rigid "
                             "contacts as constraints), or pass rigid_as_zero=True")
        if require_equilibrium:
            self.check_equilibrium()

    def variants(self, contact: int, finger_radii=None, object_radii=None, stiffness=None,
                 offset=None):
        """Versions of grasp 0 with one field of one contact set to many values.

        Give one of the keywords, an array with one row per variant; the other contacts
        and fields stay as they are. The radii are those of ``radii_inside``.

        Parameters
        ----------
        contact : int
            From 0.
        finger_radii, object_radii : array_like, shape (m, 1) in the plane, (m, 2) in space
            [mm]; give both (0 sharp, inf flat, negative concave).
        stiffness : array_like, shape (m,)  [N/mm]
        offset : array_like, shape (m,)  [mm]
            Moves the contact point along its normal (the preload stays on its line).

        Returns
        -------
        An array of the same class, of m grasps.
        """
        given = [v for v in (finger_radii, stiffness, offset) if v is not None]
        m = len(given[0])
        j = int(contact)
        fields = {name: np.repeat(getattr(self, name)[:1], m, axis=0)
                  for name in self._field_names}
        if finger_radii is not None:
            self._set_radii(fields, j, np.asarray(finger_radii, dtype=float),
                            np.asarray(object_radii, dtype=float))
        if stiffness is not None:
            fields["stiffness"][:, j] = stiffness
        if offset is not None:
            fields["position"][:, j] = self.position[0, j] + np.asarray(
                offset, dtype=float)[:, None] * self.direction[0, j]
        return type(self)(**fields, equilibrium_tolerance=self.equilibrium_tolerance)

    def normal_rows(self) -> np.ndarray:
        """Each contact's row of its normal displacement per motion about O, (m, n, 3 or 6).

        A rigid contact's row is a first-order constraint (select them with :attr:`rigid`).
        """
        return self.transformations()[..., self.normal_axis, :]


@dataclass(frozen=True, eq=False)
class GraspArray(Grasps):
    """Many grasps with the same number of contacts, as arrays (the batch form of :class:`Grasp`).

    Every field is indexed ``[grasp, contact]``; the units and conventions are
    those of :class:`Contact`. Maps and surveys build one of these instead of
    a list of :class:`Grasp`, and every numeric result of a single grasp is
    computed by the same array code.

    Parameters
    ----------
    position : array_like, shape (m, n, 2)  [mm]
        Contact points in frame O.
    direction : array_like, shape (m, n, 2)
        Directions of the fingers' forces on the object; normalised here.
    finger_curvature, object_curvature : array_like, shape (m, n)  [1/mm]
        :math:`K_A, K_B`, signed, ``inf`` for a sharp point (not both),
        :math:`K_A + K_B > 0`.
    stiffness : array_like, shape (m, n)  [N/mm]
        :math:`k_n \\ge 0`, ``inf`` for a rigid contact.
    preload : array_like, shape (m, n)  [N]
        :math:`F_{n0} \\ge 0`, finite.
    equilibrium_tolerance : float
        Relative tolerance of :meth:`Grasps.in_equilibrium`.
    """

    position: np.ndarray
    direction: np.ndarray
    finger_curvature: np.ndarray
    object_curvature: np.ndarray
    stiffness: np.ndarray
    preload: np.ndarray
    equilibrium_tolerance: float = 1e-9

    dimension = 2
    coordinates = ("x", "y", "theta")
    motion_text = "(dx, dy, dtheta)"
    normal_axis = 1
    _field_names = ("position", "direction", "finger_curvature", "object_curvature",
                    "stiffness", "preload")

    def __post_init__(self):
        position = _real(self.position, "position")
        if position.ndim != 3 or position.shape[-1] != 2 or 0 in position.shape[:2]:
            raise ValueError("position must have shape (m, n, 2) with m, n >= 1, got "
                             f"{position.shape}")
        shape = position.shape[:2]
        direction = _real(self.direction, "direction", shape + (2,))
        fields = _checked(position, direction, *(_real(getattr(self, name), name, shape)
                                                 for name in ("finger_curvature",
                                                              "object_curvature", "stiffness",
                                                              "preload")))
        tolerance = _validate.real(self.equilibrium_tolerance, "equilibrium_tolerance",
                                   minimum=0.0)
        set_ = object.__setattr__
        for name, array in zip(("position", "direction", "finger_curvature", "object_curvature",
                                "stiffness", "preload"), fields, strict=True):
            array.setflags(write=False)
            set_(self, name, array)
        set_(self, "equilibrium_tolerance", tolerance)

    @classmethod
    def from_grasps(cls, grasps) -> GraspArray:
        """Stack grasps that have the same number of contacts."""
        grasps = list(grasps)
        if not grasps or not all(isinstance(g, Grasp) for g in grasps):
            raise ValueError("grasps must be a non-empty sequence of graspnb.Grasp")
        sizes = {len(g) for g in grasps}
        if len(sizes) != 1:
            raise ValueError("grasps must all have the same number of contacts, got "
                             f"{sorted(sizes)}")
        cs = [g.contacts for g in grasps]
        return cls(np.array([[c.position for c in row] for row in cs]),
                   np.array([[c.direction for c in row] for row in cs]),
                   *(np.array([[getattr(c, name) for c in row] for row in cs]) for name in (
                       "finger_curvature", "object_curvature", "stiffness", "preload")),
                   equilibrium_tolerance=max(g.equilibrium_tolerance for g in grasps))

    def grasp(self, index: int) -> Grasp:
        """Grasp ``index`` as a :class:`~graspnb.model.grasp.Grasp`."""
        i = int(index)
        return Grasp([Contact(self.position[i, j], self.direction[i, j],
                              self.finger_curvature[i, j], self.object_curvature[i, j],
                              self.stiffness[i, j], self.preload[i, j])
                      for j in range(self.n_contacts)], self.equilibrium_tolerance)

    def replace(self, **fields) -> GraspArray:
        """A copy with some fields replaced (validated again); arrays broadcast to (m, n)."""
        shape = self.position.shape[:2]
        for name in ("finger_curvature", "object_curvature", "stiffness", "preload"):
            if name in fields:
                fields[name] = np.broadcast_to(_real(fields[name], name), shape)
        return dataclasses.replace(self, **fields)

    def transformations(self, about: str = "O") -> np.ndarray:
        r""":math:`\mathbf{T}_i` of Eq. 7 for every contact, shape (m, n, 3, 3).

        Parameters
        ----------
        about : {'O', 'centroid'}
            ``'O'``: the paper's Eq. 7, motions ``(dx [mm], dy [mm], dtheta [rad])``
            about O. ``'centroid'``: motions ``(dx, dy, L dtheta)`` [mm] about the
            centroid of the contacts, L of :meth:`Grasps.reference`.
        """
        if about not in ("O", "centroid"):
            raise ValueError(f"about must be 'O' or 'centroid', got {about!r}")
        return np.ascontiguousarray(self._transformations_first(about).transpose(3, 2, 0, 1))

    def _transformations_first(self, about: str) -> np.ndarray:
        """:meth:`transformations` with the matrix axes first, shape (3, 3, n, m)."""
        # Transposed once here, so that every entry below is a contiguous (n, m) array.
        p = np.ascontiguousarray(self.position.transpose(2, 1, 0))
        if about == "centroid":
            centroid, length = self.reference()
            p = p - centroid.T[:, None, :]
        n = np.ascontiguousarray(self.direction.transpose(2, 1, 0))
        angle = np.arctan2(n[0], n[1])
        c, s = np.cos(angle), np.sin(angle)
        # The entries of Eq. 7 (graspnb.model._numeric_forms.transformation) with its cosine
        # and sine evaluated once; a test checks that they are the generated form's, bit for
        # bit.
        T = np.empty((3, 3, *angle.shape))
        T[0, 0], T[0, 1], T[0, 2] = c, -s, -(s * p[0] + c * p[1])
        T[1, 0], T[1, 1], T[1, 2] = s, c, c * p[0] - s * p[1]
        T[2, :2], T[2, 2] = 0.0, 1.0
        if about == "centroid":
            T[:, 2] /= length  # the column of dtheta: (dx, dy, L dtheta)
        return T

    def local_stiffnesses(self, rigid_as_zero: bool = False) -> np.ndarray:
        r""":math:`\mathbf{K}_i` of Eq. 5 for every contact, shape (m, n, 3, 3)."""
        k = np.where(self.rigid, 0.0, self.stiffness) if rigid_as_zero else self.stiffness
        return local_stiffness_array(self.finger_curvature, self.object_curvature, k,
                                     self.preload)

    def contact_terms(self, active=None) -> tuple[np.ndarray, np.ndarray]:
        """Each contact's local stiffness split into springs and the preload-driven rest.

        :math:`\\mathbf{K}_i = \\mathrm{diag}(k_x, k_y, k_\\theta) + \\mathbf{G}_i`: for the
        frictionless contact of Eq. 5 the only spring is the normal one, :math:`k_y = k_n`.
        The stability analysis keeps the springs apart (an infinite one is a
        constraint) and sums the rest.

        Parameters
        ----------
        active : array_like of bool, shape (m, n), optional
            Contacts to keep; the others contribute nothing.

        Returns
        -------
        G : numpy.ndarray, shape (m, n, 3, 3)  [N/mm, N, N mm]
        springs : numpy.ndarray, shape (m, n, 3)  [N/mm, N/mm, N mm]
            Along the local x, y and theta axes; ``inf`` for a constraint.
        """
        G, springs = GraspArray._eq5_terms(self, active)
        return (np.ascontiguousarray(G.transpose(3, 2, 0, 1)),
                np.ascontiguousarray(springs.transpose(2, 1, 0)))

    def _eq5_terms(self, active):
        """:meth:`contact_terms` of Eq. 5, the matrix axes first: (3, 3, n, m), (3, n, m)."""
        def last(array):  # contact by contact, grasps along the contiguous axis
            return np.ascontiguousarray(array.T if active is None
                                        else np.where(active, array, 0.0).T)

        f = last(self.preload)
        G = local_stiffness_array(np.ascontiguousarray(self.finger_curvature.T),
                                  np.ascontiguousarray(self.object_curvature.T), 0.0, f,
                                  first=True)
        springs = np.zeros((3, *f.shape))
        springs[1] = last(self.stiffness)
        return G, springs

    def _local_terms(self, active):
        """The contact terms the verdict takes, the matrix axes first (:meth:`_eq5_terms`)."""
        return self._eq5_terms(active)

    def stiffness_matrices(self, require_equilibrium: bool = True, rigid_as_zero: bool = False,
                           about: str = "O") -> np.ndarray:
        r""":math:`\mathbf{K}_{tot}` of Eq. 6 (see :meth:`Grasps.stiffness_matrices`).

        ``about``: ``'O'`` [N/mm, N, N mm], order (x, y, theta); ``'centroid'``: [N/mm]
        throughout (see :meth:`transformations`).
        """
        T = self.transformations(about)
        self._check_stiffness(require_equilibrium, rigid_as_zero)
        return congruence(T, self.local_stiffnesses(rigid_as_zero=True)).sum(axis=1)

    def radii_inside(self, contact: int, finger_radii, object_radii) -> np.ndarray:
        """Which finger and object radii [mm], shape (m, 1) each, put contact ``contact``
        inside the model (:func:`graspnb.model.curvature.inside_model`), shape (m,)."""
        return inside_model(curvature_from_radius(np.asarray(finger_radii)[:, 0]),
                            curvature_from_radius(np.asarray(object_radii)[:, 0]))

    def why_radii_outside(self, contact: int, finger_radii, object_radii) -> str:
        """Why one pair of radii (shape (1,) each) is outside the model, in words."""
        ka, kb = curvature_from_radius([finger_radii[0], object_radii[0]])
        return why_outside(ka, kb) or "outside the model"

    def _set_radii(self, fields, j, finger, obj):
        fields["finger_curvature"][:, j] = curvature_from_radius(finger[:, 0])
        fields["object_curvature"][:, j] = curvature_from_radius(obj[:, 0])

    def cancellation(self) -> np.ndarray:
        """Shape (m, n): digits lost where the two curvatures nearly cancel (1: none).

        :math:`(|K_A| + |K_B|) / (K_A + K_B)`: large for a concave surface round a convex one
        of nearly its curvature, 1 for a convex pair and for a sharp point.
        """
        ka, kb = self.finger_curvature, self.object_curvature
        finite = np.isfinite(ka) & np.isfinite(kb)
        return np.where(finite, (np.abs(ka) + np.abs(kb)) / np.where(finite, ka + kb, 1.0), 1.0)

    def _verdict_frame(self):
        """``(centroid, length, T, T_bar, turn)`` of the verdict (see
        :func:`graspnb.model.definiteness.verdict_terms`): T about the centroid in
        (dx, dy, L dtheta), shape (3, 3, n, m), and a bound on its entries that holds in
        every frame."""
        centroid, length = self.reference()
        T = self._transformations_first("centroid")
        T_bar = np.abs(T)
        T_bar[:2, :2] = 1.0  # |cos|, |sin| <= 1
        return centroid, length, T, T_bar, None

    def _verdict_springs(self, T, active):
        """``(G_local, b, k, rows)``: the preload-driven local terms (3, 3, n, m), a spring
        row (s, 3, m) in the coordinates of T and its stiffness (s, m) for each local axis
        of each contact, contact by contact, and ``rows = 3 n``, their number. The axes
        with no spring in any grasp (k = 0: a row that adds exactly nothing) are left out.
        """
        G_local, springs = self._local_terms(active)
        axes = np.flatnonzero(np.any(springs != 0, axis=(1, 2)))
        _, _, n, m = T.shape
        # Contiguous: einsum's order of summation follows the layout.
        b = np.ascontiguousarray(T[axes].transpose(2, 0, 1, 3)).reshape(n * axes.size, 3, m)
        k = np.ascontiguousarray(springs[axes].transpose(1, 0, 2)).reshape(n * axes.size, m)
        return G_local, b, k, 3 * n


class Grasp:
    """A planar grasp: any number of :class:`Contact` on one rigid object.

    Parameters
    ----------
    contacts : sequence of Contact
    equilibrium_tolerance : float
        Relative tolerance on the net preload wrench for :meth:`Grasps.in_equilibrium`.
    """

    def __init__(self, contacts, equilibrium_tolerance: float = 1e-9):
        if isinstance(contacts, Contact) or not hasattr(contacts, "__iter__"):
            raise ValueError("contacts must be a sequence of graspnb.Contact (a list, even for "
                             f"one), got {type(contacts).__name__}")
        contacts = list(contacts)
        if not contacts:
            raise ValueError("contacts must hold at least one Contact")
        for i, c in enumerate(contacts):
            if not isinstance(c, Contact):
                raise ValueError(f"contacts[{i}] must be a graspnb.Contact, got {type(c).__name__}")
        self.contacts = tuple(contacts)
        self.equilibrium_tolerance = _validate.real(equilibrium_tolerance,
                                                    "equilibrium_tolerance", minimum=0.0)
        self._array = None

    def __len__(self):
        return len(self.contacts)

    def __repr__(self):
        return f"Grasp({len(self)} contacts, rigid={[c.rigid for c in self.contacts]})"

    def as_array(self) -> GraspArray:
        """This grasp as a :class:`GraspArray` of one (the code path every result goes through)."""
        if self._array is None:
            self._array = GraspArray.from_grasps([self])
        return self._array

    def net_wrench(self) -> np.ndarray:
        """Sum of the preload wrenches ``(F_x, F_y, M_O)`` [N, N, N mm] on the object."""
        return self.as_array().net_wrench()[0]

    def equilibrium_residual(self) -> float:
        """Net preload wrench relative to the total preload, dimensionless.

        See :meth:`GraspArray.equilibrium_residual`.
        """
        return float(self.as_array().equilibrium_residual()[0])

    def in_equilibrium(self) -> bool:
        """Whether the preloads balance, to the relative ``equilibrium_tolerance``.

        The test is the same in every frame and unit: the net force and the net
        moment about the contacts' centroid divided by their RMS distance from it,
        relative to the sum of the preloads.
        """
        return bool(self.as_array().in_equilibrium()[0])

    def stiffness_matrix(self, require_equilibrium: bool = True,
                         rigid_as_zero: bool = False) -> np.ndarray:
        r""":math:`\mathbf{K}_{tot} = \sum_i \mathbf{T}_i^T \mathbf{K}_i \mathbf{T}_i`, paper Eq. 6.

        Parameters
        ----------
        require_equilibrium : bool
            K_tot is the tangent stiffness about an equilibrium only when the
            preloads balance; otherwise a ``ValueError`` is raised, unless this
            is False (then the sum is returned as it is, for study).
        rigid_as_zero : bool
            Leave out the normal stiffness of rigid contacts (their preload
            terms stay). Without it a rigid contact raises ``ValueError``.

        Returns
        -------
        numpy.ndarray, shape (3, 3)  [N/mm, N, N mm], about O, order (x, y, theta)
        """
        return self.as_array().stiffness_matrices(require_equilibrium, rigid_as_zero)[0]

    def constraint_rows(self) -> np.ndarray:
        """Rows of the rigid contacts' first-order constraints about O, shape (m, 3).

        A rigid contact allows no indentation: :math:`\\Delta y_i = 0`, the second
        row of :math:`\\mathbf{T}_i`.
        """
        T = self.as_array().transformations()[0]
        return T[[c.rigid for c in self.contacts], 1].reshape(-1, 3)

    def moved(self, rotation: float, translation) -> Grasp:
        """The whole grasp after a rigid motion [rad, mm]."""
        return Grasp([c.moved(rotation, translation) for c in self.contacts],
                     self.equilibrium_tolerance)
