r"""The dynamic check of spatial grasps in MuJoCo: the slow mode from simulated motion alone.

The scene is the physical version of the exact potential of
``tests/model/test_spatial_potential.py``: the object is a free rigid body (an ellipsoid
or a box, no gravity); each finger is a body on a slide joint along its contact normal at
rest, whose spring (joint ``stiffness``, :math:`k_n` in series with the contact, see
below) pushes with the preload at the rest pose; a rigid finger is fixed to the world. Contacts
are MuJoCo's own, frictionless (``condim`` 1).

Tips. A sphere tip of radius R is a sphere geom of radius ``(1 - margin_fraction) R``
with contact ``margin`` ``margin_fraction R``: MuJoCo's contact then acts where the
geoms' distance equals the margin, which is the contact of a sphere of radius R, and
the convex collider finds the normal from a separation (distance), more precisely than
from a penetration. A pointed tip (radii 0) is a sphere of radius
``settings.pointed_radius``: compare it with the model *at that radius*. A flat tip (radii
``inf``) is a box whose face lies ``flat_margin`` behind the contact plane, with that
margin. Tips of two different radii are refused (MuJoCo has no such primitive).

Contact softness. The contact is a soft constraint: ``solref = (-contact_stiffness, 0)``
(no damping: the step below is exact only for undamped motion) and a constant impedance
``solimp = (d, d, ...)``, ``d = impedance``. MuJoCo's contact force is
:math:`f = R^{-1}(a_{ref} - J\,\ddot q)` with :math:`a_{ref} = -K d\,r` (r: the distance
less the margin, :math:`K = k_c / d^2`) and :math:`R = (1 - d)/d\;\hat A`, where
:math:`\hat A` is the sum of the two bodies' ``body_invweight0`` (fixed at compile time).
At rest it is a spring of stiffness :math:`K_c = K d / R = k_c / ((1 - d)\hat A)` [N/mm]
(about 9e4 N/mm here) in series with the finger's; the term in :math:`\ddot q` only adds
inertia, which does not move a threshold (where :math:`\lambda = 0` the motion is static).
Left alone, the series pair is softer than the model's :math:`k_n`, by :math:`k_n / K_c`,
the contacts penetrate by :math:`F_{n0} / K_c` (a sphere tip then acts as one smaller by
that), and the preloads at rest fall by :math:`k_n F_{n0} / K_c`: with equal springs these
scale every contact alike and nearly cancel in r*, with unequal ones they do not (+0.9 %
on a grasp whose r* is sensitive to the springs). So each contact's :math:`K_c` is read from
its constraint row (:func:`contact_stiffness`) and compensated (``compensate``): the finger
spring is :math:`k_f = 1/(1/k_n - 1/K_c)`, so that the series pair is :math:`k_n`; the
contact's margin is widened by the rest penetration :math:`F_{n0}/K_c`, so that at the rest
pose (every ``qpos`` 0) the tip's centre stands where the model has it and the contact
carries :math:`F_{n0}`, which the spring (``springref`` :math:`F_{n0}/k_f`) balances. Only a
rigid finger keeps its contact's compliance (nothing in series can cancel it).

Step. MuJoCo's ``Euler`` integrator is semi-implicit (symplectic) Euler: velocities from
the forces at the start of the step, positions from the new velocities; its joint
damping is implicit, so every damping here is 0. Then each mode's poles obey
:math:`(1 - z_1)(1 - z_2) = \lambda\,\Delta t^2` exactly (:mod:`.identification`), for
any time step below the stability limit.

Collider. MuJoCo 3.3's native convex collider reports the normal of a sphere on an
ellipsoid off by about 1e-8 whatever the pose; the slow mode's torques are that small
for the kicks here, and it moved r* by -0.95 % (with the masses). libccd's error is
about 1e-7 of the rotation, so it is used (``native_ccd=False``). But libccd (MPR)
measures the penetration along the line between the two geoms' centres: off the
ellipsoid's axes, where that line is not the normal, its depth was off by up to 6 % of
the rest penetration (forces off by as much) and its normal by 5e-7. So each contact is
an explicit pair of its tip and a patch of the object, an ellipsoid osculating it at the
contact and centred on its normal (``patches``; :meth:`Ellipsoid.patch`), where the depth
and normal are exact to 1e-14: the threshold is a static, second-order property, which
only the point, normal and curvatures at each contact decide. What is left is of the
order of :math:`F_{n0}^2/K_c`: as the object moves the centres' line tilts, and the
collider's normal with it by the depth over the radii; it moved r* by -1.2e-5 at
:math:`K_c` = 2.3e4 N/mm and falls as :math:`1/K_c` (benchmarks/RESULTS.md).

The slow mode. The object is kicked by a velocity along ``kick_direction``, ± kicked
records of its pose (translation [mm] and rotation vector times ``rotation_scale``
[mm], or the coordinates chosen) are fitted with the matrix pencil, and the pair of
poles nearest 1 gives :math:`\lambda`, the slow mode's eigenvalue of stiffness over
inertia [1/ms²]; the record is checked for a slower motion the pair leaves out (a
neutral drift), and a diverging mode is measured from its growing pole
(:meth:`SpatialModel.slow_mode_estimate`). Near r* it is resolved only if it turns by
about a radian in a record (:attr:`SpatialModel.resolution`): search r* with
:func:`graspnb.dynamics.threshold.scanned_threshold` (blind, over a range from the
geometry) or :func:`graspnb.dynamics.threshold.resolved_threshold` (in a bracket).
Nothing here evaluates the model's stiffness.

Units: mm, ms, g, N (1 g mm/ms² = 1 N); inertia g mm².
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import mujoco
import mujoco.rollout
import numpy as np

from .. import _validate
from ..model.curvature import tip_kind
from ..model.spatial import COORDINATES, SpatialGraspArray
from .base import (
    RecordTooShort,
    RunTooLong,
    SlowMode,
    StepTooLarge,
    _decimated,
    check_record_length,
    slow_mode_from_records,
)
from .identification import matrix_pencil_poles_and_halves, pair_eigenvalue, slow_mode_poles

#: MuJoCo's largest impedance (mjMAXIMP).
MAX_IMPEDANCE = 0.9999
#: Steps per second, both records counted, measured on this project's (shared, 2-core)
#: machine with 6 fingers (benchmarks/spatial_mujoco.py: 2.78e4), for the up-front estimates.
STEPS_PER_SECOND = 2.8e4
#: The slow mode is resolved (its poles paired) if it turns by at least this [rad] in a
#: record's fitted window: measured, the axis grasp's pair failed at 0.9 rad and was
#: paired at 2.3 rad (tests/dynamics/test_spatial_mujoco.py).
RESOLVED_TURN = 1.6
#: Poles nearer 1 than the slow mode's pair are a slower motion if they carry at least this
#: share of its amplitude: the neutral slide of examples/ellipsoid_four_flat.toml carried
#: 125 times the pair's, fitting artefacts at most 1e-3 of the largest (measured).
SLOWER_SHARE = 0.1


def _rotation(value, name):
    Q = _validate.real_array(value, name, (3, 3))
    if not (np.all(np.isfinite(Q)) and np.allclose(Q.T @ Q, np.eye(3), atol=1e-9)
            and np.linalg.det(Q) > 0):
        raise ValueError(f"{name} must be a rotation matrix (orthogonal, det +1; columns: the "
                         f"shape's axes in frame O), got {Q.tolist()}")
    return Q


def _quaternion(Q) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(Q, dtype=float).ravel())
    return q


@dataclass(frozen=True)
class Ellipsoid:
    """An ellipsoidal object: semi-axes [mm] along the columns of ``rotation``, about ``centre``.

    The conventions of :mod:`graspnb.studies.ellipsoids`; frame O is the world frame.
    """

    semi_axes: tuple
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    centre: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        axes = _validate.vector(self.semi_axes, "semi_axes", 3, "positive numbers [mm]")
        if not np.all(axes > 0):
            raise ValueError(f"semi_axes must be 3 positive numbers [mm], got {axes.tolist()}")
        object.__setattr__(self, "semi_axes", tuple(axes))
        object.__setattr__(self, "rotation", _rotation(self.rotation, "rotation"))
        object.__setattr__(self, "centre", tuple(_validate.vector(self.centre, "centre", 3)))

    def geom(self) -> str:
        return (f'type="ellipsoid" size="{_list(self.semi_axes)}" pos="{_list(self.centre)}" '
                f'quat="{_list(_quaternion(self.rotation))}"')

    def surface(self, point, normal=None) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        r"""The surface's geometry at a point of it: how far off it is, normal, curvatures.

        With :math:`\mathbf{A} = \mathbf{Q}\,\mathrm{diag}(a^{-2}, b^{-2}, c^{-2})\,\mathbf{Q}^T`
        and :math:`\mathbf{g} = \mathbf{A}(\mathbf{p} - \mathbf{c})`: the outward normal is
        :math:`\mathbf{g}/|\mathbf{g}|` and the shape operator
        :math:`\mathbf{E}^T\mathbf{A}\mathbf{E}/|\mathbf{g}|` on a tangent basis
        :math:`\mathbf{E}` (of the plane normal to ``normal``, outward, if given: a grasp's
        own normal, which may differ from the surface's by its rounding).

        Returns
        -------
        off : float
            :math:`|(\mathbf{p} - \mathbf{c})^T\mathbf{A}(\mathbf{p} - \mathbf{c}) - 1|`,
            about twice the relative distance from the surface.
        normal : numpy.ndarray, shape (3,)
            Outward.
        radii : numpy.ndarray, shape (2,)  [mm]
            The principal radii of curvature, ascending.
        directions : numpy.ndarray, shape (3, 2)
            Their unit tangents (columns).
        """
        x = np.asarray(point, dtype=float) - np.asarray(self.centre)
        A = self.rotation @ np.diag(np.asarray(self.semi_axes) ** -2.0) @ self.rotation.T
        g = A @ x
        normal = g / np.linalg.norm(g) if normal is None else np.asarray(normal, dtype=float)
        E = _frame(normal)[:, :2]
        curvatures, vectors = np.linalg.eigh(E.T @ A @ E / np.linalg.norm(g))
        return (abs(float(x @ A @ x) - 1.0), normal, 1.0 / curvatures[::-1],
                E @ vectors[:, ::-1])

    def patch(self, point, normal=None) -> str:
        r"""An ellipsoid geom osculating this one at a point of it, centred on its normal.

        Semi-axes :math:`\sqrt{c\rho_1}, \sqrt{c\rho_2}` along the principal directions and
        :math:`c = \sqrt{\rho_1\rho_2}` along the normal (outward; ``normal`` if given, as
        for :meth:`surface`): the same point, normal and principal curvatures (a sphere
        stays itself). MuJoCo's convex collider (libccd's MPR) measures the penetration
        along the line between the two geoms' centres; on this patch that line is the
        contact's normal, where it is exact.
        """
        _, u, (r1, r2), t = self.surface(point, normal)
        c = math.sqrt(r1 * r2)
        frame = np.c_[t, u]
        if np.linalg.det(frame) < 0:
            frame[:, 1] *= -1.0
        return (f'type="ellipsoid" size="{_list([math.sqrt(c * r1), math.sqrt(c * r2), c])}" '
                f'pos="{_list(np.asarray(point, dtype=float) - c * u)}" '
                f'quat="{_list(_quaternion(frame))}"')


@dataclass(frozen=True)
class Box:
    """A box object: half sizes [mm] along the columns of ``rotation``, about ``centre``."""

    half_sizes: tuple
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    centre: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        half = _validate.vector(self.half_sizes, "half_sizes", 3, "positive numbers [mm]")
        if not np.all(half > 0):
            raise ValueError(f"half_sizes must be 3 positive numbers [mm], got {half.tolist()}")
        object.__setattr__(self, "half_sizes", tuple(half))
        object.__setattr__(self, "rotation", _rotation(self.rotation, "rotation"))
        object.__setattr__(self, "centre", tuple(_validate.vector(self.centre, "centre", 3)))

    def geom(self) -> str:
        return (f'type="box" size="{_list(self.half_sizes)}" pos="{_list(self.centre)}" '
                f'quat="{_list(_quaternion(self.rotation))}"')

    def patch(self, point, normal=None) -> None:
        """None: a box's contacts are with the box itself (MuJoCo's box colliders are exact)."""
        return None


SHAPES = (Ellipsoid, Box)
INTEGRATORS = ("Euler", "implicitfast", "implicit", "RK4")


def _list(values) -> str:
    return " ".join(repr(float(v)) for v in values)


@dataclass(frozen=True)
class SpatialSettings:
    """Numerical settings of the MuJoCo scene and its records.

    Attributes
    ----------
    time_step : float  [ms]
    steps : int
        Length of one record (fewer if the motion grows past ``growth_limit``).
    kick : float  [mm/ms]
        Initial velocity of the object along ``kick_direction``. The ± kicked records'
        odd part cancels even nonlinear terms; odd ones bias lambda by terms in kick².
    kick_direction : 6 numbers
        ``(vx, vy, vz, wx, wy, wz)`` per unit kick [1, 1, 1, 1/mm, 1/mm, 1/mm] (angular
        velocities are these over ``rotation_scale``); generic by default.
    coordinates : tuple of str
        The object's pose coordinates recorded and fitted
        (:data:`graspnb.model.spatial.COORDINATES`); leave out motions that are neutral and
        not kicked (a sphere's rotations).
    rotation_scale : float  [mm]
        The rotation channels are the rotation vector times this.
    object_mass : float  [g]
    object_inertia : 3 or 6 numbers  [g mm²]
        About the centre of mass, world axes: ``(Ixx, Iyy, Izz)`` or ``(Ixx, Iyy, Izz,
        Ixy, Ixz, Iyz)``.
    centre_of_mass : 3 numbers  [mm]
        In frame O (the object's frame at rest).
    slider_mass : float  [g]
        Mass of each sprung finger.
    contact_stiffness : float  [1/ms²]
        ``k`` of ``solref = (-k, 0)``: the contact's reference stiffness per unit
        effective mass.
    impedance : float
        Constant solimp impedance ``d`` in (0, 0.9999].
    pointed_radius : float  [mm]
        Radius of the sphere that stands for a pointed tip.
    margin_fraction : float
        Share of a sphere tip's radius taken by the contact margin, in [0, 1).
    flat_margin, flat_half_width : float  [mm]
        A flat tip's margin and the half width of its box face.
    integrator : {'Euler', 'implicitfast', 'implicit', 'RK4'}
        MuJoCo's; only 'Euler' gives :math:`(1-z_1)(1-z_2) = \\lambda\\,\\Delta t^2`.
    solver_tolerance, ccd_tolerance : float
        MuJoCo's constraint solver and convex collider tolerances.
    native_ccd : bool
        Use MuJoCo's native convex collider (its default) instead of libccd. Off: the
        native one's contact normal of a sphere on an ellipsoid is off by about 1e-8
        whatever the pose (noise that swamps the slow mode's small torques), libccd's
        by about 1e-7 of the rotation (both measured by the MuJoCo tests).
    growth_limit : float  [mm]
        A record stops once a channel moves more than this (the motion stays linear).
    extra_poles : int
        Poles fitted beyond two per degree of freedom.
    settle : float  [ms]
        Start of the record left out of the fit.
    decimation : int
        The fit sees means over blocks of this many steps (the slow mode is far slower
        than the step; see :func:`graspnb.dynamics.base.slow_mode_from_records`).
    max_steps : float
        Steps one estimate (two records) may take; more is refused (RunTooLong).
    patches : bool
        Each contact against its own patch of an ellipsoid object, osculating it there
        (:meth:`Ellipsoid.patch`), instead of the whole ellipsoid: libccd measures the
        penetration along the line between the geoms' centres, off by up to a few % of
        it (and the normal by ~3e-7) where that line is not the normal, as at any contact
        off the ellipsoid's axes; the threshold needs only the surface's curvatures there.
    compensate : bool
        Cancel each contact's own compliance (see the module's docstring): the finger
        springs and margins are set so that the series pair is the model's :math:`k_n`,
        at the model's rest pose, with the model's preloads. Off: the scene of the bare
        springs, softer and deeper by :math:`1/K_c` (to measure what that does).
    """

    time_step: float = 0.02
    steps: int = 8000
    kick: float = 1e-5
    kick_direction: tuple = (0.6, -0.5, 0.4, 0.7, 0.3, -0.55)
    coordinates: tuple = COORDINATES
    rotation_scale: float = 20.0
    object_mass: float = 1.0
    object_inertia: tuple = (100.0, 120.0, 140.0)
    centre_of_mass: tuple = (0.0, 0.0, 0.0)
    slider_mass: float = 0.1
    contact_stiffness: float = 2e3
    impedance: float = 0.995
    pointed_radius: float = 0.5
    margin_fraction: float = 0.9
    flat_margin: float = 1.0
    flat_half_width: float = 6.0
    integrator: str = "Euler"
    solver_tolerance: float = 1e-15
    ccd_tolerance: float = 1e-15
    native_ccd: bool = False
    growth_limit: float = 0.01
    extra_poles: int = 8
    settle: float = 0.0
    decimation: int = 25
    max_steps: float = 2e6
    patches: bool = True
    compensate: bool = True

    def __post_init__(self):
        for name in ("time_step", "kick", "rotation_scale", "object_mass", "slider_mass",
                     "contact_stiffness", "pointed_radius", "flat_margin", "flat_half_width",
                     "solver_tolerance", "ccd_tolerance", "growth_limit", "max_steps"):
            _validate.real(getattr(self, name), name, minimum=0.0, strict=True,
                           allow_inf=name == "max_steps")
        _validate.real(self.settle, "settle", minimum=0.0)
        _validate.count(self.steps, "steps", minimum=200)
        _validate.count(self.extra_poles, "extra_poles", minimum=0)
        _validate.count(self.decimation, "decimation", minimum=1)
        d = _validate.real(self.impedance, "impedance", minimum=0.0, strict=True)
        if d > MAX_IMPEDANCE:
            raise ValueError(f"impedance must be in (0, {MAX_IMPEDANCE}] (MuJoCo's largest), "
                             f"got {d}")
        m = _validate.real(self.margin_fraction, "margin_fraction", minimum=0.0)
        if not m < 1.0:
            raise ValueError(f"margin_fraction must be in [0, 1), got {m}")
        direction = _validate.vector(self.kick_direction, "kick_direction", 6)
        coords = self.coordinates
        if (isinstance(coords, str) or not hasattr(coords, "__len__") or not coords
                or any(c not in COORDINATES for c in coords) or len(set(coords)) != len(coords)):
            raise ValueError(f"coordinates must be distinct names from {COORDINATES}, got "
                             f"{coords!r}")
        object.__setattr__(self, "coordinates", tuple(coords))
        if not direction[[COORDINATES.index(c) for c in coords]].any():
            raise ValueError("kick_direction must kick at least one of the recorded "
                             f"coordinates {tuple(coords)}, got {tuple(direction)}")
        inertia = np.asarray(self.object_inertia, dtype=object)
        if inertia.shape not in ((3,), (6,)):
            raise ValueError("object_inertia must be 3 numbers (Ixx, Iyy, Izz) or 6 (Ixx, Iyy, "
                             f"Izz, Ixy, Ixz, Iyz) [g mm^2], got {self.object_inertia!r}")
        I6 = _validate.vector(self.object_inertia, "object_inertia", inertia.shape[0])
        if not np.all(np.linalg.eigvalsh(inertia_tensor(I6)) > 0):
            raise ValueError(f"object_inertia must be positive definite, got {I6.tolist()}")
        _validate.vector(self.centre_of_mass, "centre_of_mass", 3)
        _validate.choice(self.integrator, "integrator", INTEGRATORS)
        for name in ("patches", "compensate"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")


def inertia_tensor(values) -> np.ndarray:
    """The 3 x 3 inertia tensor [g mm²] of ``SpatialSettings.object_inertia``."""
    v = np.asarray(values, dtype=float)
    tensor = np.diag(v[:3])
    if v.size == 6:
        tensor[0, 1] = tensor[1, 0] = v[3]
        tensor[0, 2] = tensor[2, 0] = v[4]
        tensor[1, 2] = tensor[2, 1] = v[5]
    return tensor


DEFAULT_SETTINGS = SpatialSettings()


def _tip(radii, index) -> str:
    r1, r2 = float(radii[0]), float(radii[1])
    if r1 != r2:
        raise ValueError(f"finger_radii[{index}] must be two equal radii (a sphere, 0 pointed, "
                         f"inf flat): MuJoCo has no tip with two radii, got {[r1, r2]}")
    kind = tip_kind(r1)
    if kind == "concave":
        raise ValueError(f"finger_radii[{index}] must not be negative (a concave tip): MuJoCo's "
                         f"geoms are convex, got {r1}")
    return kind


def _frame(n) -> np.ndarray:
    """A rotation whose third column is the unit vector n."""
    e = np.eye(3)[np.argmin(np.abs(n))]
    x = e - (e @ n) * n
    x /= np.linalg.norm(x)
    return np.c_[x, np.cross(n, x), n]


def scene_xml(grasp: SpatialGraspArray, shape, settings: SpatialSettings = DEFAULT_SETTINGS,
              compliance=None) -> str:
    """The MJCF of a grasp: the object, the fingers on their sliders, the contacts.

    Parameters
    ----------
    grasp : SpatialGraspArray
        One grasp (``len(grasp) == 1``), positions in frame O [mm]; its preloads should
        balance for the scene to start at rest.
    shape : Ellipsoid or Box
        The object's surface, on which the contact points should lie.
    settings : SpatialSettings
    compliance : array_like, shape (n_contacts,), optional  [mm/N]
        Each contact's own compliance :math:`1/K_c` to compensate
        (:func:`contact_stiffness`); default 0, the bare springs: finger i's spring is
        :math:`k_n`, its tip just touches at ``qpos`` 0, where the spring pushes with
        :math:`F_{n0}`. Otherwise the spring is :math:`1/(1/k_n - c_i)` and the contact's
        margin is wider by :math:`c_i F_{n0}`: at ``qpos`` 0 the contact carries
        :math:`F_{n0}` too.

    Returns
    -------
    str
        MJCF. The object's body is ``object`` (a free joint, its frame O at rest), finger
        i's body ``finger<i>``, its joint ``slide<i>`` (absent for a rigid finger) and its
        tip's geom ``tip<i>``.

    Raises
    ------
    ValueError
        Also if a spring is too stiff to compensate: :math:`k_n c_i` must be below 1/2.
    """
    _check_inputs(grasp, shape, settings)
    s = settings
    n_contacts = grasp.n_contacts
    c = np.zeros(n_contacts) if compliance is None else _validate.vector(
        compliance, "compliance", n_contacts)
    if not np.all(c >= 0):
        raise ValueError(f"compliance must be >= 0 [mm/N], got {c.tolist()}")
    k_c, d = s.contact_stiffness, s.impedance
    # Every contact is an explicit pair (a tip with its patch, or with the object).
    default = '<geom contype="0" conaffinity="0" condim="1" friction="0 0 0"/>'
    soft = f'condim="1" solref="{-k_c!r} 0" solimp="{d!r} {d!r} 0.001 0.5 2" gap="0"'
    inertia = np.asarray(s.object_inertia, dtype=float)
    full = inertia if inertia.size == 6 else np.r_[inertia, 0.0, 0.0, 0.0]
    lines = [
        '<mujoco model="spatial grasp">',
        f'  <option timestep="{s.time_step!r}" gravity="0 0 0" integrator="{s.integrator}" '
        f'tolerance="{s.solver_tolerance!r}" iterations="200" ls_tolerance="1e-12" '
        f'ccd_tolerance="{s.ccd_tolerance!r}" ccd_iterations="500" jacobian="dense">',
        f'    <flag nativeccd="{"enable" if s.native_ccd else "disable"}"/>',
        '  </option>',
        f'  <default>{default}</default>',
        '  <worldbody>',
        '    <body name="object" pos="0 0 0">',
        '      <freejoint name="object"/>',
        f'      <inertial pos="{_list(s.centre_of_mass)}" mass="{s.object_mass!r}" '
        f'fullinertia="{_list(full)}"/>',
        f'      <geom name="object" {shape.geom()} margin="0"/>',
    ]
    partners = []
    for i in range(n_contacts):
        # On the grasp's own point and normal (the finger's axis), the shape's curvatures.
        patch = shape.patch(grasp.position[0, i], -grasp.direction[0, i]) if s.patches else None
        if patch is None:
            partners.append("object")
            continue
        off, normal, _, _ = shape.surface(grasp.position[0, i])
        wrong = float(np.linalg.norm(normal + grasp.direction[0, i]))
        if not (off < 2e-5 and wrong < 1e-5):  # a grasp file's own check is to 1e-5
            raise ValueError(f"contact {i} is not on the shape's surface with its normal: "
                             f"off by {off:.2g} (level set, twice the relative distance), "
                             f"normal by {wrong:.2g} (at most 2e-5 and 1e-5)")
        lines.append(f'      <geom name="patch{i}" {patch} margin="0"/>')
        partners.append(f"patch{i}")
    lines.append('    </body>')
    pairs = []
    for i in range(n_contacts):
        p, n = grasp.position[0, i], grasp.direction[0, i]
        k, f = float(grasp.stiffness[0, i]), float(grasp.preload[0, i])
        tip = _tip(grasp.finger_radii[0, i], i)
        # The contact carries f at rest once it is this much inside its margin.
        depth = float(c[i]) * f
        if tip == "flat":
            h = s.flat_half_width
            thick = 0.5 * h
            centre = p - (s.flat_margin + thick) * n
            margin = s.flat_margin
            geom = (f'type="box" size="{h!r} {h!r} {thick!r}" pos="{_list(centre)}" '
                    f'quat="{_list(_quaternion(_frame(n)))}"')
        else:
            radius = s.pointed_radius if tip == "pointed" else float(grasp.finger_radii[0, i, 0])
            margin = s.margin_fraction * radius
            centre = p - radius * n
            geom = f'type="sphere" size="{radius - margin!r}" pos="{_list(centre)}"'
        pairs.append(f'    <pair name="contact{i}" geom1="{partners[i]}" geom2="tip{i}" {soft} '
                     f'margin="{margin + depth!r}"/>')
        geom = f'<geom name="tip{i}" {geom}/>'
        if math.isinf(k):
            lines.append(f'    <body name="finger{i}">{geom}</body>')
            continue
        if not k * c[i] < 0.5:
            raise ValueError(
                f"stiffness[{i}] = {k:g} N/mm is too stiff for the contact's own stiffness "
                f"{1.0 / c[i]:.4g} N/mm to be compensated (it must be more than twice the "
                "spring's): raise contact_stiffness (and lower time_step) or soften the spring")
        k = 1.0 / (1.0 / k - float(c[i]))  # in series with the contact: the model's k_n
        lines += [
            f'    <body name="finger{i}" pos="0 0 0">',
            f'      <inertial pos="{_list(centre)}" mass="{s.slider_mass!r}" '
            f'diaginertia="{_list([s.slider_mass] * 3)}"/>',
            # The spring pushes along n with F_n0 at the rest pose q = 0.
            f'      <joint name="slide{i}" type="slide" axis="{_list(n)}" stiffness="{k!r}" '
            f'springref="{f / k!r}" damping="0" armature="0"/>',
            f'      {geom}',
            '    </body>',
        ]
    lines += ['  </worldbody>', '  <contact>', *pairs, '  </contact>', '</mujoco>']
    return "\n".join(lines) + "\n"


def _check_inputs(grasp, shape, settings):
    if not isinstance(grasp, SpatialGraspArray) or len(grasp) != 1:
        raise ValueError("grasp must be a SpatialGraspArray of one grasp (index it with "
                         f"grasp.replace or build it with m = 1), got {grasp!r}")
    if not isinstance(shape, SHAPES):
        raise ValueError(f"shape must be an Ellipsoid or a Box, got {type(shape).__name__}")
    if not isinstance(settings, SpatialSettings):
        raise ValueError(f"settings must be a SpatialSettings, got {type(settings).__name__}")
    k = grasp.stiffness[0]
    if np.any(k == 0):
        raise ValueError(f"stiffness must be > 0 or inf for the scene (fingers "
                         f"{np.flatnonzero(k == 0).tolist()} have 0): a spring is what pushes")
    for i in range(grasp.n_contacts):
        _tip(grasp.finger_radii[0, i], i)


def contact_stiffness(grasp: SpatialGraspArray, shape,
                      settings: SpatialSettings = DEFAULT_SETTINGS) -> np.ndarray:
    r"""Each contact's own stiffness :math:`K_c` [N/mm] in MuJoCo's soft contact, from its row.

    The scene of the bare springs (:func:`scene_xml` without ``compliance``), every tip's
    margin widened by a millionth so that each contact is active at ``qpos`` 0, one
    ``mj_forward``; then :math:`K_c = K I / R` from contact i's constraint row (K and I of
    ``efc_KBIP``, ``efc_R``): with :math:`a_{ref} = -K I r` and
    :math:`f = R^{-1}(a_{ref} - J\ddot q)` the force at rest is :math:`-K_c r`. MuJoCo
    computes R from the bodies' ``body_invweight0``, fixed at compile time, so
    :math:`K_c` depends on the masses and the softness settings, not on the pose or the
    springs; it is :math:`k_c / ((1 - d)\hat A)` (module docstring), read from MuJoCo
    rather than from that formula.

    Parameters
    ----------
    grasp, shape, settings
        As for :func:`scene_xml`.

    Returns
    -------
    numpy.ndarray, shape (n_contacts,)  [N/mm]

    Raises
    ------
    ValueError
        If a tip does not make exactly one contact with the object at the rest pose.
    """
    model = mujoco.MjModel.from_xml_string(scene_xml(grasp, shape, settings))
    tips = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"tip{i}")
            for i in range(grasp.n_contacts)]
    model.pair_margin[:] *= 1.0 + 1e-6
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    KBIP = data.efc_KBIP.reshape(-1, 4)
    found = [[] for _ in tips]
    for row in range(data.nefc):
        if data.efc_type[row] != mujoco.mjtConstraint.mjCNSTR_CONTACT_FRICTIONLESS:
            continue
        for geom in data.contact[data.efc_id[row]].geom:
            if geom in tips:
                found[tips.index(geom)].append(KBIP[row, 0] * KBIP[row, 2] / data.efc_R[row])
    bad = [i for i, rows in enumerate(found) if len(rows) != 1]
    if bad:
        raise ValueError(f"tips {bad} make {[len(found[i]) for i in bad]} contacts with the "
                         "object at the rest pose, not one each: is every contact point on "
                         "the shape's surface, and every normal the surface's?")
    return np.array([rows[0] for rows in found])


def _rotation_vectors(quaternions) -> np.ndarray:
    """Rotation vectors [rad] of unit quaternions (w, x, y, z), shape (..., 3)."""
    w, v = quaternions[..., :1], quaternions[..., 1:]
    sign = np.where(w < 0, -1.0, 1.0)
    w, v = w * sign, v * sign
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    angle = 2.0 * np.arctan2(norm, w)
    return v * np.where(norm > 0, angle / np.where(norm > 0, norm, 1.0), 2.0)


class SpatialModel:
    """A spatial grasp in MuJoCo, kicked from rest; the slow mode from its recorded pose.

    Parameters
    ----------
    grasp : SpatialGraspArray
        One grasp (see :func:`scene_xml`).
    shape : Ellipsoid or Box
    settings : SpatialSettings

    Raises
    ------
    ValueError
        For bad arguments (naming the argument).
    StepTooLarge
        If ``time_step`` is beyond the stability limit of the stiffest mode.
    RunTooLong
        If an estimate (two records) would take more than ``settings.max_steps`` steps.
    """

    #: Used by :func:`graspnb.dynamics.threshold.simulated_threshold` for its estimate.
    steps_per_second = STEPS_PER_SECOND

    def __init__(self, grasp: SpatialGraspArray, shape, settings: SpatialSettings =
                 DEFAULT_SETTINGS):
        #: Each contact's own stiffness [N/mm] (:func:`contact_stiffness`).
        self.contact_stiffness = contact_stiffness(grasp, shape, settings)
        self.xml = scene_xml(grasp, shape, settings, 1.0 / self.contact_stiffness
                             if settings.compensate else None)
        self.grasp, self.shape, self.settings = grasp, shape, settings
        self.sliders = int(np.sum(~grasp.rigid[0]))
        # Every contact is a stiff spring, not a constraint: 6 + sliders modes in all, of
        # which those along the coordinates left out stay still.
        self.dof = len(settings.coordinates) + self.sliders
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        if 2.0 * settings.steps > settings.max_steps:
            raise RunTooLong(
                f"an estimate takes 2 records of {settings.steps} steps, {2 * settings.steps} "
                f"steps (about {2 * settings.steps / self.steps_per_second:.3g} s), more than "
                f"max_steps = {settings.max_steps:.3g}")
        self._check_time_step()

    @property
    def resolution(self) -> float:
        r"""Smallest :math:`|\lambda|` [1/ms²] the records resolve: ``(RESOLVED_TURN / T)²``.

        T [ms] is the fitted window; for :func:`~graspnb.dynamics.threshold.resolved_threshold`.
        """
        s = self.settings
        window = s.steps * s.time_step - s.settle
        return (RESOLVED_TURN / window) ** 2

    def fastest_rate(self) -> float:
        r"""Upper bound [rad/ms] on the angular frequency of the stiffest modes.

        :math:`\omega^2 \le d\,k_c + \sum_i k_i a_i`: a contact's soft constraint adds
        :math:`d\,k_c` in its own direction whatever the masses, and each finger spring
        :math:`k_i` (as built: compensated, a little stiffer than :math:`k_n`) over its
        slider's mass (:math:`a_i = 1/m_s`; the object only lowers it, the preloads' small
        geometric terms are left out).
        """
        s = self.settings
        springs = float(np.sum(self.model.jnt_stiffness)) / s.slider_mass
        return math.sqrt(s.impedance * s.contact_stiffness + springs)

    def _check_time_step(self):
        omega, dt = self.fastest_rate(), self.settings.time_step
        if omega * dt >= 2.0:
            raise StepTooLarge(
                f"time_step {dt:g} ms is too large for the stiffness: the contacts and springs "
                f"have omega up to {omega:.4g} rad/ms and symplectic Euler is stable only for "
                f"omega * time_step < 2; use time_step < {2.0 / omega:.3g} ms (or a smaller "
                "contact_stiffness)")

    def equilibrium(self) -> tuple[np.ndarray, float]:
        """The scene's rest pose: qpos where the accelerations vanish, by Newton's method.

        Compensated (``settings.compensate``), the rest pose is ``qpos`` 0 by construction
        (:func:`scene_xml`), and Newton's method only polishes what the collider's
        distances leave. Otherwise each slider starts pushed in by its share
        :math:`F_{n0}/(k_n + K_c)` of the preload's compression, and the object moves
        where the unequal forces balance. Newton steps on the net generalized forces
        (differences over ``mj_forward``).

        Returns
        -------
        qpos : numpy.ndarray, shape (nq,)
        residual : float  [N, N mm]
            Largest generalized force left at it.
        """
        if getattr(self, "_equilibrium", None) is not None:
            return self._equilibrium
        m, s = self.model, self.settings
        data = mujoco.MjData(m)
        preload = self.grasp.preload[0]
        depth = preload / self.contact_stiffness  # each contact's rest penetration [mm]
        if not s.compensate:
            sprung = np.flatnonzero(~self.grasp.rigid[0])
            k = self.grasp.stiffness[0, sprung]
            data.qpos[7:] = preload[sprung] / (k + self.contact_stiffness[sprung])
        nv = m.nv

        def force(qpos):  # M qacc: the net generalized force, whatever the masses
            data.qpos[:] = qpos
            data.qvel[:] = 0.0
            mujoco.mj_forward(m, data)
            out = np.empty(nv)
            mujoco.mj_mulM(m, data, out, data.qacc)
            return out

        qpos = data.qpos.copy()
        a = force(qpos)
        total = float(np.sum(preload))
        # Steps far below the penetrations, so that no contact lets go in the differences.
        h = 1e-3 * float(np.min(depth[depth > 0], initial=1e-6))
        for _ in range(40):
            if np.abs(a).max() < 1e-12 * total:
                break
            J = np.empty((nv, nv))
            for k in range(nv):
                trial = qpos.copy()
                mujoco.mj_integratePos(m, trial, np.eye(nv)[k] * h, 1.0)
                J[:, k] = (force(trial) - a) / h
            step = np.linalg.lstsq(J, -a, rcond=None)[0]
            for _ in range(30):  # halve the step until the force drops (no contact lets go)
                trial = qpos.copy()
                mujoco.mj_integratePos(m, trial, step, 1.0)
                new = force(trial)
                if np.abs(new).max() < np.abs(a).max():
                    break
                step = step / 2
            else:
                break
            qpos, a = trial, new
        self._equilibrium = (qpos, float(np.abs(a).max()))
        return self._equilibrium

    def _initial_state(self, data, kick_sign):
        s = self.settings
        mujoco.mj_resetData(self.model, data)
        data.qpos[:] = self.equilibrium()[0]
        v = kick_sign * s.kick * np.asarray(s.kick_direction, dtype=float)
        mask = np.isin(COORDINATES, s.coordinates)
        v = np.where(mask, v, 0.0)
        data.qvel[:3] = v[:3]
        data.qvel[3:6] = v[3:] / s.rotation_scale  # body frame = world frame at rest
        mujoco.mj_forward(self.model, data)
        if data.nefc and kick_sign != 0.0:
            # Keep the contacts closed: the kick's part that would open or press a contact
            # (by MuJoCo's own contact Jacobian) would excite the stiff contact modes, whose
            # swing soon exceeds the rest penetration and lets go. Remove it, in the
            # metric of the mass matrix (the sliders then move with the object).
            J = data.efc_J.reshape(data.nefc, self.model.nv)
            M = np.empty((self.model.nv, self.model.nv))
            mujoco.mj_fullM(self.model, M, data.qM)
            MinvJT = np.linalg.solve(M, J.T)
            qvel = data.qvel.copy()
            qvel -= MinvJT @ np.linalg.solve(J @ MinvJT, J @ qvel)
            data.qvel[:] = qvel
            mujoco.mj_forward(self.model, data)
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        state = np.empty(mujoco.mj_stateSize(self.model, spec))
        mujoco.mj_getState(self.model, data, state, spec)
        return state

    def channels(self, states) -> np.ndarray:
        """The recorded coordinates of MuJoCo full-physics states, shape (..., n)."""
        qpos = states[..., 1:1 + self.model.nq]  # after the time
        pose = np.concatenate([qpos[..., :3], self.settings.rotation_scale *
                               _rotation_vectors(qpos[..., 3:7])], axis=-1)
        return pose[..., [COORDINATES.index(c) for c in self.settings.coordinates]]

    def records(self, kick_signs=(1.0, -1.0), steps: int | None = None) -> list:
        """Run from rest plus kicks, all at once; the channels at every step.

        Parameters
        ----------
        kick_signs : sequence of float
            Sign (and scale) of each run's kick; 0 for none.
        steps : int, optional
            Default ``settings.steps``.

        Returns
        -------
        list of numpy.ndarray, shape (n_i + 1, n_channels)
            Measured from the rest pose [mm]. Records stop (together) in the chunk where
            one grows past ``growth_limit``.

        Raises
        ------
        StepTooLarge
            If the motion became infinite or NaN.
        """
        s = self.settings
        steps = s.steps if steps is None else _validate.count(steps, "steps", minimum=1)
        datas = [mujoco.MjData(self.model) for _ in kick_signs]
        start = np.array([self._initial_state(d, k) for d, k in zip(datas, kick_signs,
                                                                      strict=True)])
        rest = self.channels(self._initial_state(datas[0], 0.0))
        rows = [self.channels(start)[:, None, :]]
        chunk, done, state = 1000, 0, start
        stop = None
        while done < steps:
            n = min(chunk, steps - done)
            out, _ = mujoco.rollout.rollout(self.model, datas, state, nstep=n)
            ch = self.channels(out)
            rows.append(ch)
            done += n
            state = out[:, -1, :]
            moved = np.abs(ch - rest).max(axis=(0, 2)) if ch.size else np.zeros(0)
            over = np.flatnonzero(~(moved <= s.growth_limit))
            if over.size:
                stop = done - n + int(over[0]) + 1
                break
        record = np.concatenate(rows, axis=1)
        if stop is not None:
            record = record[:, :stop + 1]
        if not np.all(np.isfinite(record)):
            raise StepTooLarge(f"the simulated motion became infinite or NaN: time_step "
                               f"{s.time_step:g} ms is too large for the stiffness")
        return [r - rest for r in record]

    def record(self, kick_sign: float = 1.0, steps: int | None = None) -> np.ndarray:
        """One record (see :meth:`records`)."""
        return self.records((kick_sign,), steps)[0]

    def slow_mode_estimate(self) -> SlowMode:
        """The slow mode's eigenvalue [1/ms²], with its noise, from ± kicked records.

        The shared fit (:func:`graspnb.dynamics.base.slow_mode_from_records`), checked
        against the record for a slower motion it left unpaired, and refined for a
        diverging mode (from its growing pole; for a record cut short, its strongest).

        Raises
        ------
        RecordTooShort
            If the records cannot resolve the slow mode (also: a slower motion that they
            resolve but the fit cannot pair).
        StepTooLarge
            If the motion diverges through a mode that flips sign every step.
        """
        s = self.settings
        order = 2 * self.dof + s.extra_poles
        check_record_length(s.steps // s.decimation, s.time_step * s.decimation, s.settle,
                            order)
        plus, minus = self.records((1.0, -1.0))
        found = slow_mode_from_records(plus, minus, s.steps, s.time_step, order, s.settle,
                                       s.growth_limit, s.decimation)
        if found.grew:
            return self._grown(0.5 * (plus - minus), found, order)
        return self._slowest(0.5 * (plus - minus), found, order)

    def _poles(self, response, order):
        """The decimated response's poles (record, halves) and their amplitudes in it."""
        s = self.settings
        y = _decimated(response[round(s.settle / s.time_step):], s.decimation)
        if len(y) < 2 * max(100, 3 * order):
            return None
        poles, *halves = matrix_pencil_poles_and_halves(y, order)
        V = poles[None, :] ** np.arange(len(y))[:, None]
        c = np.linalg.lstsq(V, y.astype(complex), rcond=None)[0]
        amplitude = np.linalg.norm(c, axis=1) * np.maximum(1.0, np.abs(poles) ** len(y))
        return poles, halves, amplitude

    def _diverging(self, z) -> float:
        """lambda [1/ms²] of a real growing pole z (per block) and its exact reciprocal."""
        s = self.settings
        g = abs(complex(z).real) ** (1.0 / s.decimation)
        return (1.0 - g) * (1.0 - 1.0 / g) / s.time_step**2

    def _grown(self, response, found: SlowMode, order: int) -> SlowMode:
        """A record cut short by a growing mode: lambda from its strongest growing pole.

        The shared fit takes the growing pole nearest 1, which a fitting artefact just
        above 1 can be (it reported -2e-5 for -1.55e-3 1/ms^2, measured), or, with none,
        a paired mode; the mode that grew past ``growth_limit`` is the one that dominates
        the record.

        Raises
        ------
        RecordTooShort
            If the record grew but shows no growing pole.
        """
        fitted = self._poles(response, order) if self.settings.decimation > 1 else None
        if fitted is None:
            return found
        poles, _, amplitude = fitted
        growing = np.flatnonzero((np.abs(poles.imag) <= 1e-9 * np.abs(poles))
                                 & (poles.real > 1.0))
        if growing.size == 0:
            raise RecordTooShort("the motion grew past growth_limit, but the fit shows no "
                                 "growing mode: the record is not understood")
        strongest = poles[growing[np.argmax(amplitude[growing])]]
        return SlowMode(self._diverging(strongest), 0.0, found.steps, True)

    def _slowest(self, response, found: SlowMode, order: int) -> SlowMode:
        r"""The slow mode found, checked against the record, and a diverging one refined.

        A diverging slow mode. Its poles are real, :math:`z` and :math:`1/z` exactly (the
        scene is conservative and the step symplectic), but the decaying one fades from
        the record, and the pair the fit finds is often not reciprocal enough to be
        paired: so wherever the record holds a growing real pole (carrying at least
        ``SLOWER_SHARE`` of the paired mode's amplitude), :math:`\lambda = (1 - z)(1 -
        1/z)/\Delta t^2` from the strongest alone, in the record and in each half (its
        noise), is ten times steadier than from the pair.

        A slower motion left unpaired. The fit pairs only reciprocal poles
        (:func:`~graspnb.dynamics.identification.slow_mode_poles`): a motion that nothing
        resists, a drift, gives two real poles about 1 that are not, and the fit would
        report the next mode instead. So the poles at most 0.7 times as far from 1 as the
        pair found (half its :math:`\lambda`) are weighed by their amplitudes in the
        record (least squares on the decimated response): carrying at least
        ``SLOWER_SHARE`` of the pair's, they are a slower motion. Inside the resolution
        circle, :math:`|1 - z| < \sqrt{\text{resolution}}\,\Delta t` per sample, it
        turns by less than a resolved mode: its eigenvalue (from the two nearest poles,
        with itself as the noise) stands for the slow mode. Outside it, the record is not
        understood (RecordTooShort).
        """
        s = self.settings
        every, dt = s.decimation, s.time_step
        poles, halves, amplitude = self._poles(response, order)
        w1, w2 = slow_mode_poles(poles, reciprocal=True)
        own = [int(np.argmin(np.abs(poles - w))) for w in (w1, w2)]
        pair = float(np.max(amplitude[own]))
        real = np.abs(poles.imag) <= 1e-9 * np.abs(poles)
        circle = math.sqrt(self.resolution) * dt * every
        # Growing, and not a drift's pole (which lies inside the resolution circle).
        growing = np.flatnonzero(real & (poles.real > 1.0) & (amplitude >= SLOWER_SHARE * pair)
                                 & (np.abs(1.0 - poles) >= circle))
        # A drift (a neutral motion given a speed: a double pole at 1) is fitted as two real
        # poles either side of 1, about as far, that are no reciprocal pair; a diverging
        # mode of this conservative scene has its partner at 1/z, or none it excites.
        below = poles[real & (poles.real < 1.0) & (amplitude >= SLOWER_SHARE * pair)].real
        growing = np.array([g for g in growing if not np.any(
            (np.abs(1.0 - below) >= 0.5 * abs(1.0 - poles[g]))
            & (np.abs(1.0 - below) <= 2.0 * abs(1.0 - poles[g]))
            & (np.abs(poles[g].real * below - 1.0) > 0.01 * abs(1.0 - poles[g])))], dtype=int)
        if growing.size:
            grow = poles[growing[np.argmax(amplitude[growing])]]
            value = self._diverging(grow)
            noise = max(abs(value - self._diverging(h[np.argmin(np.abs(h - grow))]))
                        for h in halves)
            return SlowMode(value, noise, found.steps, False)
        # Slower by at least a factor 2 in lambda: a mode about as slow is a neighbour.
        slower = np.flatnonzero((np.abs(1.0 - poles) < 0.7 * abs(1.0 - w1))
                                & (amplitude >= SLOWER_SHARE * pair))
        slower = slower[~np.isin(slower, own)]
        if slower.size:
            nearest = slower[np.argsort(np.abs(1.0 - poles[slower]))]
            z = poles[nearest]
            if nearest.size < 2 or not np.all(np.abs(1.0 - z[:2]) < circle):
                raise RecordTooShort(
                    f"the record holds a motion slower than the slow mode's pair (poles "
                    f"{', '.join(f'{v:.6g}' for v in z[:2])} per {every} steps, "
                    f"{amplitude[nearest[0]] / pair:.3g} times its amplitude) that is not a "
                    "conservative pair and turns faster than the resolution: the fit cannot "
                    "resolve it")
            a, b = (complex(v) ** (1.0 / every) for v in z[:2])
            value = pair_eigenvalue(a, b, dt)
            return SlowMode(value, abs(value), found.steps, False)
        if abs(w1.imag) > 1e-9 * abs(w1):
            return found
        grow = w1 if abs(w1) > abs(w2) else w2
        value = self._diverging(grow)
        noise = max(abs(value - self._diverging(h[np.argmin(np.abs(h - grow))]))
                    for h in halves)
        return SlowMode(value, noise, found.steps, False)

    def slow_mode_eigenvalue(self) -> tuple[float, int]:
        r""":math:`\lambda` [1/ms²] of the slowest mode, and the steps simulated."""
        found = self.slow_mode_estimate()
        return found.eigenvalue, found.steps


def timed_estimate(model: SpatialModel) -> tuple[SlowMode, float]:
    """The slow mode and the wall time [s] it took (for the benchmarks)."""
    start = time.perf_counter()
    found = model.slow_mode_estimate()
    return found, time.perf_counter() - start
