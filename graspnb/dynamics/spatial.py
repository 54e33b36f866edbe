r"""The dynamic check of spatial grasps in MuJoCo: the slow mode from simulated motion alone.

The scene is the physical version of the exact potential of
``tests/model/test_spatial_potential.py``: the object is a free rigid body (an ellipsoid
or a box, no gravity); each finger is a body on a slide joint along its contact normal at
rest, whose spring (joint ``stiffness`` :math:`k_n`, ``springref`` :math:`F_{n0}/k_n`)
pushes with the preload at the rest pose; a rigid finger is fixed to the world. Contacts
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
``solimp = (d, d, ...)``, ``d = impedance``; in one direction its acceleration obeys
:math:`a_1 + d\,k\,r = (1 - d)\,a_0`. It penetrates by about :math:`(1-d)\,a_0 / (d\,k)`
at rest, and the slow mode sees a fraction :math:`1 - d` of the unconstrained dynamics
along the contact normals: both shift r* by small terms that vanish as ``d -> 1``
(measured in the tests and benchmarks/spatial_mujoco.py).

Step. MuJoCo's ``Euler`` integrator is semi-implicit (symplectic) Euler: velocities from
the forces at the start of the step, positions from the new velocities; its joint
damping is implicit, so every damping here is 0. Then each mode's poles obey
:math:`(1 - z_1)(1 - z_2) = \lambda\,\Delta t^2` exactly (:mod:`.identification`), for
any time step below the stability limit.

Collider. MuJoCo 3.3's native convex collider reports the normal of a sphere on an
ellipsoid off by about 1e-8 whatever the pose; the slow mode's torques are that small
for the kicks here, and it moved r* by -0.95 % (with the masses). libccd's error is
about 1e-7 of the rotation, so it is used (``native_ccd=False``).

The slow mode. The object is kicked by a velocity along ``kick_direction``, ± kicked
records of its pose (translation [mm] and rotation vector times ``rotation_scale``
[mm], or the coordinates chosen) are fitted with the matrix pencil, and the pair of
poles nearest 1 gives :math:`\lambda`, the slow mode's eigenvalue of stiffness over
inertia [1/ms²]. Near r* it is resolved only if it turns by about a radian in a record
(:attr:`SpatialModel.resolution`): search r* with
:func:`graspnb.dynamics.threshold.resolved_threshold`. Nothing here evaluates the
model's stiffness.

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
    RunTooLong,
    SlowMode,
    StepTooLarge,
    check_record_length,
    slow_mode_from_records,
)

#: MuJoCo's largest impedance (mjMAXIMP).
MAX_IMPEDANCE = 0.9999
#: Steps per second, both records counted, measured on this project's (shared, 2-core)
#: machine with 6 fingers (benchmarks/spatial_mujoco.py: 2.78e4), for the up-front estimates.
STEPS_PER_SECOND = 2.8e4
#: The slow mode is resolved (its poles paired) if it turns by at least this [rad] in a
#: record's fitted window: measured, the axis grasp's pair failed at 0.9 rad and was
#: paired at 2.3 rad (tests/dynamics/test_spatial_mujoco.py).
RESOLVED_TURN = 1.6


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
    contact_stiffness: float = 1e3
    impedance: float = 0.99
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
              ) -> str:
    """The MJCF of a grasp: the object, the fingers on their sliders, the contacts.

    Parameters
    ----------
    grasp : SpatialGraspArray
        One grasp (``len(grasp) == 1``), positions in frame O [mm]; its preloads should
        balance for the scene to start at rest.
    shape : Ellipsoid or Box
        The object's surface, on which the contact points should lie.
    settings : SpatialSettings

    Returns
    -------
    str
        MJCF. The object's body is ``object`` (a free joint, its frame O at rest), finger
        i's body ``finger<i>`` and its joint ``slide<i>`` (absent for a rigid finger).
    """
    _check_inputs(grasp, shape, settings)
    s = settings
    k_c, d = s.contact_stiffness, s.impedance
    default = (f'<geom condim="1" solref="{-k_c!r} 0" solimp="{d!r} {d!r} 0.001 0.5 2" '
               'friction="0 0 0" gap="0"/>')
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
        f'      <geom name="object" {shape.geom()} contype="1" conaffinity="2" margin="0"/>',
        '    </body>',
    ]
    for i in range(grasp.n_contacts):
        p, n = grasp.position[0, i], grasp.direction[0, i]
        k, f = float(grasp.stiffness[0, i]), float(grasp.preload[0, i])
        tip = _tip(grasp.finger_radii[0, i], i)
        if tip == "flat":
            h = s.flat_half_width
            thick = 0.5 * h
            centre = p - (s.flat_margin + thick) * n
            geom = (f'type="box" size="{h!r} {h!r} {thick!r}" pos="{_list(centre)}" '
                    f'quat="{_list(_quaternion(_frame(n)))}" margin="{s.flat_margin!r}"')
        else:
            radius = s.pointed_radius if tip == "pointed" else float(grasp.finger_radii[0, i, 0])
            margin = s.margin_fraction * radius
            centre = p - radius * n
            geom = (f'type="sphere" size="{radius - margin!r}" pos="{_list(centre)}" '
                    f'margin="{margin!r}"')
        geom = f'<geom name="tip{i}" {geom} contype="2" conaffinity="1"/>'
        if math.isinf(k):
            lines.append(f'    <body name="finger{i}">{geom}</body>')
            continue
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
    lines += ['  </worldbody>', '</mujoco>']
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
        self.xml = scene_xml(grasp, shape, settings)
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
        :math:`k_i` over its slider's mass (:math:`a_i = 1/m_s`; the object only lowers
        it, the preloads' small geometric terms are left out).
        """
        s = self.settings
        k = self.grasp.stiffness[0]
        springs = float(np.sum(k[np.isfinite(k)])) / s.slider_mass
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

        The scene is built with every contact just touching, where MuJoCo's soft contact
        does not yet act; it carries the preload once it penetrates by a small depth
        (the softness). Starting from the sliders pushed in by the one-contact estimate
        of that depth, Newton steps on the net generalized forces (differences over
        ``mj_forward``) find the rest pose.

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
        softness = (1.0 - s.impedance) / (s.impedance * s.contact_stiffness)
        for j in range(1, m.njnt):
            push = m.jnt_stiffness[j] * m.qpos_spring[m.jnt_qposadr[j]] / s.slider_mass
            data.qpos[m.jnt_qposadr[j]] = 2.0 * softness * push + 1e-12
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
        total = float(np.sum(self.grasp.preload))
        # Steps far below the depth, so that no contact lets go in the differences.
        h = 1e-3 * softness * max(1.0, float(np.abs(a).max()) / s.slider_mass)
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

        Raises
        ------
        RecordTooShort
            If the records cannot resolve the slow mode.
        StepTooLarge
            If the motion diverges through a mode that flips sign every step.
        """
        s = self.settings
        order = 2 * self.dof + s.extra_poles
        check_record_length(s.steps // s.decimation, s.time_step * s.decimation, s.settle,
                            order)
        plus, minus = self.records((1.0, -1.0))
        return slow_mode_from_records(plus, minus, s.steps, s.time_step, order, s.settle,
                                      s.growth_limit, s.decimation)

    def slow_mode_eigenvalue(self) -> tuple[float, int]:
        r""":math:`\lambda` [1/ms²] of the slowest mode, and the steps simulated."""
        found = self.slow_mode_estimate()
        return found.eigenvalue, found.steps


def timed_estimate(model: SpatialModel) -> tuple[SlowMode, float]:
    """The slow mode and the wall time [s] it took (for the benchmarks)."""
    start = time.perf_counter()
    found = model.slow_mode_estimate()
    return found, time.perf_counter() - start
