r"""The collision check: pymunk's own contacts, unilateral and nonlinear.

The models of :mod:`graspnb.dynamics.simulation` keep every contact closed: a joint or
a potential stands for it. :class:`CollisionModel` shares none of that. The
object is one pymunk body made of convex ``Poly`` shapes; each finger is a
shape of its own, and pymunk's collision detection finds where they touch
and along which normal, every step, from the shapes alone:

* a **pointed** tip (:math:`K_A = \infty`) is the sharp corner of a small
  triangular finger polygon, or a ``Circle`` of radius ``tip_radius`` if that
  is not 0 (a round tip, whose radius moves r*);
* a **round** tip (finite :math:`K_A > 0`) is a ``Circle`` of radius
  :math:`1/K_A`;
* a **flat** finger (:math:`K_A = 0`) is a ``Segment``;
* the object has a flat face where :math:`K_B = 0`, a sharp corner where
  :math:`K_B = \infty`, and a corner rounded through the ``Poly`` radius
  :math:`1/K_B` in between.

A contact with finite stiffness is a finger on a slider, sprung along its
axis (the spring in the finger, the paper's Fig. 5, right); a rigid contact
is a fixed finger, a shape on the static body, so that k is exactly infinite
and the time step is not limited by a stiff spring. Friction is 0. A contact
pushes and never pulls, and opens when the shapes part.

Units are mm, ms, g and N, as in :mod:`graspnb.dynamics.simulation`; pymunk counts its
bias constants per simulated *second*, which here is the ms (see
:class:`CollisionSettings`). The run starts in exact equilibrium: each finger
pressed into the object by a tiny overlap (contacts form only where shapes
overlap) with its spring already at the preload. The overlap sits in the flat
surface of a contact where there is one, so that the sharp point that decides
the geometry is exactly where the grasp has it.

r* comes from motion alone with :func:`graspnb.dynamics.threshold.simulated_threshold`,
the same search as for the other models; nothing here evaluates a stiffness
matrix or a printed formula. Beyond the linear model, :meth:`CollisionModel.run`
follows a kick of any size with the engine's own contact forces and gaps,
:meth:`CollisionModel.held` says whether the grasp comes back from it, and
:func:`basin_of_attraction` bisects for the largest kick it comes back from
(with :data:`~graspnb.dynamics.collision_scene.LARGE_MOTION`, whose larger overlap
outlasts a long swing).

The object's shape must be valid for every r a search tries: one convex hull
through every contact where that touches no finger elsewhere, else a convex
piece at each contact joined by straight bars to a hub (a non-convex object of
several convex shapes on one body). Each build is checked with pymunk's own
collision query: every finger touches the object only at its contact, along
its normal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from .. import _validate
from ..model.grasp import Grasp
from .base import (
    GROOVE,
    SPRING_BASE,
    Model,
    SimulationSettings,
    as_pair,
    check_grasp,
    degrees_of_freedom,
)
from .collision_scene import (
    CollisionSettings,
    FingerShape,
    ObjectPart,
    finger_shape,
    hub_parts,
    hull_parts,
    object_piece,
    probe,
    rounded_hull,
    shape_for,
)
from .geometry import cross

_FINGERS = pymunk.ShapeFilter(group=1)  # fingers never collide with one another
_SETTINGS = SimulationSettings()  # the default, shared with the other models
_COLLISION = CollisionSettings()


def _velocity(velocity) -> np.ndarray:
    return _validate.vector(velocity, "velocity", 3,
                            "numbers (vx [mm/ms], vy [mm/ms], omega [rad/ms])")


class CollisionModel(Model):
    """A grasp in pymunk with pymunk's own collision contacts (see the module docstring).

    Parameters
    ----------
    grasp : Grasp
        In equilibrium; convex surfaces (:math:`K_A, K_B \\ge 0`).
    settings : SimulationSettings
        Time step, record length, kick, masses, as for the other models.
    collision : CollisionSettings
    tip_radius : float  [mm]
        Radius of every pointed tip (:math:`K_A = \\infty`): 0 is a sharp
        corner, more is a circle, which the grasp's model calls a round tip
        of curvature ``1 / tip_radius``.
    object_parts : sequence of ObjectPart, optional
        The object's convex shapes in the object frame. By default: where the
        object has one radius R at every contact, one Poly of radius R about the
        contacts' centres of curvature (:func:`~.collision_scene.rounded_hull`) if
        that is convex with each contact on its own arc; else one convex hull through
        every contact when that touches no finger elsewhere; else a piece per contact
        joined by bars to a hub (a non-convex object of several convex shapes on one
        body).

    Attributes
    ----------
    dof : int
        Degrees of freedom, ``3 -`` the number of rigid contacts (each slider
        adds one and its contact takes one).
    object_parts : tuple of ObjectPart
        The object's shapes, as built and checked.
    object_kind : {'convex', 'non-convex', 'given'}
    fingers : tuple of FingerShape
        The fingers' shapes at rest, one per contact.

    Raises
    ------
    NoDegreeOfFreedom
        If every contact is rigid.
    StepTooLarge
        If the time step is too large for the finger springs.
    ValueError
        If an object shape touches a finger anywhere but at its contact, or a
        finger misses its contact, or the geometry cannot be built.
    """

    spring_in = "finger"  # where the springs sit (Fig. 5, right); the only placement here

    def __init__(self, grasp: Grasp, settings: SimulationSettings = _SETTINGS,
                 collision: CollisionSettings = _COLLISION, tip_radius: float = 0.0,
                 object_parts=None):
        check_grasp(grasp)
        if not isinstance(settings, SimulationSettings):
            raise ValueError("settings must be a SimulationSettings")
        if not isinstance(collision, CollisionSettings):
            raise ValueError("collision must be a CollisionSettings")
        self.tip_radius = _validate.real(tip_radius, "tip_radius", minimum=0.0)
        self.grasp, self.settings, self.collision = grasp, settings, collision
        self.dof = degrees_of_freedom(grasp)
        self._fingers = tuple(finger_shape(c, i, self.tip_radius, collision)
                              for i, c in enumerate(grasp.contacts))
        self._probes = [probe(c, f) for c, f in zip(grasp.contacts, self._fingers, strict=True)]
        if object_parts is None:
            pieces = [object_piece(c, i, collision) for i, c in enumerate(grasp.contacts)]
            parts = rounded_hull(grasp) or hull_parts(grasp, pieces, collision)
            self.object_kind = "convex" if parts is not None else "non-convex"
            if parts is None:
                parts = hub_parts(grasp, pieces, self._fingers, collision)
        else:
            if isinstance(object_parts, (str, bytes)) or not hasattr(object_parts, "__iter__"):
                raise ValueError("object_parts must be a sequence of ObjectPart, got "
                                 f"{object_parts!r}")
            parts = list(object_parts)
            if not parts or not all(isinstance(p, ObjectPart) for p in parts):
                raise ValueError("object_parts must be a non-empty sequence of ObjectPart")
            self.object_kind = "given"
        self.object_parts = tuple(parts)
        self.fingers = self._fingers  # public, for drawing
        self._check_time_step()
        self._check_contacts()

    # --- building ---------------------------------------------------------

    def _scene(self):
        """A fresh space at rest: (space, object body, finger shapes, sliders)."""
        s, cs = self.settings, self.collision
        space = pymunk.Space()
        space.iterations = cs.iterations or s.iterations
        space.collision_slop = cs.collision_slop
        space.collision_bias = cs.collision_bias
        body = self._object_body(space)
        space.add(*(shape_for(part, body) for part in self.object_parts))
        static = space.static_body
        shapes, sliders = [], []
        for c, f in zip(self.grasp.contacts, self._fingers, strict=True):
            n = c.direction
            if c.rigid:  # a fixed finger: an exactly rigid, one-sided contact
                holder, offset = static, np.zeros(2)
            else:  # a finger on a slider, sprung along its axis, already at the preload
                holder = pymunk.Body(s.slider_mass, math.inf)
                holder.position = as_pair(f.reference)
                offset = f.reference
                q = f.reference
                space.add(holder,
                          pymunk.GrooveJoint(static, holder, as_pair(q - GROOVE * n),
                                             as_pair(q + GROOVE * n), (0.0, 0.0)),
                          pymunk.DampedSpring(static, holder, as_pair(q - SPRING_BASE * n),
                                              (0.0, 0.0),
                                              SPRING_BASE + c.preload / c.stiffness,
                                              c.stiffness, 0.0))
            shape = self._finger_shape(f, holder, offset)
            space.add(shape)
            shapes.append(shape)
            sliders.append(None if c.rigid else holder)
        return space, body, shapes, sliders

    @staticmethod
    def _finger_shape(f: FingerShape, holder, offset):
        local = f.points - offset
        if f.kind == "segment":
            shape = pymunk.Segment(holder, as_pair(local[0]), as_pair(local[1]), 0.0)
        elif f.kind == "circle":
            shape = pymunk.Circle(holder, f.radius, as_pair(local[0]))
        else:
            shape = pymunk.Poly(holder, [as_pair(v) for v in local], radius=0.0)
        shape.friction = 0.0
        shape.filter = _FINGERS
        return shape

    def _check_contacts(self):
        """Each finger touches the object only at its contact, along its normal.

        Checked with pymunk's own collision queries on the built scene.
        """
        space, body, shapes, _ = self._scene()
        for shape in space.shapes:
            shape.cache_bb()  # places the shapes where their bodies are
        tol = 10.0 * self.collision.overlap + 1e-9
        for i, (c, finger) in enumerate(zip(self.grasp.contacts, shapes, strict=True)):
            touched = False
            # space.shape_query, not Shape.shapes_collide, which fails on shapes
            # that do not touch (pymunk 7.4).
            for hit in space.shape_query(finger):
                if hit.shape.body is not body:
                    continue
                found = hit.contact_point_set
                for point in found.points:
                    at = np.array([point.point_a.x, point.point_a.y])
                    normal = np.array([found.normal.x, found.normal.y])
                    if (np.linalg.norm(at - c.position) > tol or float(normal @ c.direction) <= 0
                            or abs(float(cross(normal, c.direction))) > 1e-9):
                        raise ValueError(
                            f"finger {i + 1} (from 1) touches the object at "
                            f"{at.round(6).tolist()} mm with "
                            f"normal {normal.round(6).tolist()}, not only at its contact "
                            f"{c.position.round(6).tolist()} along "
                            f"{c.direction.round(6).tolist()}")
                    touched = True
            if not touched:
                raise ValueError(f"finger {i + 1} (from 1) does not touch the object at its "
                                 f"contact {c.position.round(6).tolist()} mm")

    def _start(self, body, velocity):
        # A velocity given as a force over the first step (see build_space).
        s = self.settings
        vx, vy, omega = (float(v) for v in velocity)
        body.force = (s.object_mass * vx / s.time_step, s.object_mass * vy / s.time_step)
        body.torque = s.object_moment * omega / s.time_step

    def run(self, velocity, duration: float, every: int = 1, damping: float = 1.0
            ) -> CollisionRun:
        """Simulate from rest after a kick of any size, with contact forces and gaps.

        Parameters
        ----------
        velocity : (float, float, float)
            Initial ``(vx [mm/ms], vy [mm/ms], omega [rad/ms])`` of the object's
            centre of mass, imposed over the first step (the contacts take
            their share of it, as in an impact).
        duration : float  [ms]
        every : int
            Record every this many steps.
        damping : float
            pymunk's space damping: the fraction of every velocity left after
            1 ms (1 is none, the conservative grasp).

        Returns
        -------
        CollisionRun
        """
        v = _velocity(velocity)
        duration = _validate.real(duration, "duration", minimum=0.0, strict=True)
        if isinstance(every, bool) or not isinstance(every, int) or every < 1:
            raise ValueError(f"every must be an integer >= 1, got {every!r}")
        damping = _validate.real(damping, "damping", minimum=0.0, strict=True)
        if damping > 1.0:
            raise ValueError(f"damping must be in (0, 1] (1 is none), got {damping}")
        dt = self.settings.time_step
        space, body, shapes, _ = self._scene()
        space.damping = damping
        self._start(body, v)
        index = {shape: i for i, shape in enumerate(shapes)}
        normal = [c.direction for c in self.grasp.contacts]
        # A flat finger's face point in its holder's frame (the slider's or the world's).
        reference = [np.zeros(2) if not c.rigid else f.reference
                     for c, f in zip(self.grasp.contacts, self._fingers, strict=True)]
        object_shapes = [sh for sh in space.shapes if sh.body is body]
        m = len(shapes)
        times, poses, forces, gaps = [], [], [], []
        impulse = [0.0] * m

        def collect(arbiter):
            a, b = arbiter.shapes
            i = index.get(a, index.get(b))
            if i is not None:
                impulse[i] += abs(arbiter.total_impulse)

        def gap(i):
            side, point, radius = self._probes[i]
            if side == "object":  # a flat finger: the corner's height above its face
                corner = np.array(body.local_to_world(as_pair(point)))
                face = np.array(shapes[i].body.local_to_world(as_pair(reference[i])))
                return float((corner - face) @ normal[i]) - radius
            probe = shapes[i].body.local_to_world(as_pair(point))
            return min(sh.point_query(probe).distance for sh in object_shapes) - radius

        steps = max(1, round(duration / dt))
        for step in range(steps + 1):
            if step:
                space.step(dt)
            if step % every:
                continue
            impulse[:] = [0.0] * m
            if step:
                body.each_arbiter(collect)
            x, y = body.position
            times.append(step * dt)
            poses.append((x, y, body.angle))
            forces.append([j / dt for j in impulse])
            gaps.append([gap(i) for i in range(m)])
        return CollisionRun(np.array(times), np.array(poses), np.array(forces), np.array(gaps))

    def held(self, velocity, duration: float = 100.0, translation: float = 1.0,
             rotation: float = 0.5) -> bool:
        """Does the grasp come back from a kick: does the object stay near its rest pose?

        The grasp is conservative, so a kick it recovers from leaves the
        object moving about its rest pose for ever; one it does not recover
        from throws the object out, or turns it over.

        Parameters
        ----------
        velocity : (float, float, float)
            As in :meth:`run`.
        duration : float  [ms]
        translation : float  [mm]
            Largest excursion of O along x or y that still counts as held.
        rotation : float  [rad]
            Largest rotation that still counts as held.
        """
        v = _velocity(velocity)
        duration = _validate.real(duration, "duration", minimum=0.0, strict=True)
        translation = _validate.real(translation, "translation", minimum=0.0, strict=True)
        rotation = _validate.real(rotation, "rotation", minimum=0.0, strict=True)
        dt = self.settings.time_step
        space, body, _, _ = self._scene()
        self._start(body, v)
        step = space.step
        for _ in range(max(1, round(duration / dt))):
            step(dt)
            x, y = body.position
            if not (abs(x) <= translation and abs(y) <= translation
                    and abs(body.angle) <= rotation):
                return False
        return True

    def build_space(self, kick_sign):
        s = self.settings
        space, body, _, _ = self._scene()
        # The kick is a force over the first step, which pymunk applies after
        # moving the bodies and before solving the contacts: the contacts see
        # it at once, and the first step moves nothing they have not seen (a
        # velocity set before the step would move the object into or away
        # from the fingers for one step, a constant offset in the record).
        self._start(body, [kick_sign * s.kick * float(c) for c in s.kick_direction])

        return space, self.pose_channels(body)


@dataclass(frozen=True)
class CollisionRun:
    """A motion simulated with the engine's own contacts (:meth:`CollisionModel.run`).

    Attributes
    ----------
    time : numpy.ndarray, shape (n,)  [ms]
    pose : numpy.ndarray, shape (n, 3)
        ``(x [mm], y [mm], theta [rad])`` of the object frame's origin O,
        from rest.
    force : numpy.ndarray, shape (n, m)  [N]
        Normal force of each contact, from pymunk's contact impulses over the
        step; 0 while a contact is open.
    gap : numpy.ndarray, shape (n, m)  [mm]
        Distance between each finger and the object, measured from the sharp
        (or more curved) side; about minus the overlap while in contact.
    """

    time: np.ndarray
    pose: np.ndarray
    force: np.ndarray
    gap: np.ndarray


@dataclass(frozen=True)
class Basin:
    """The largest kick a grasp comes back from, between two simulated kicks.

    Attributes
    ----------
    held : float
        Largest kick size simulated from which the grasp came back (0 if it
        did not come back from the smallest one tried).
    lost : float
        Smallest kick size simulated from which it did not.
    direction : tuple of 3 floats
        The kick is ``size * direction`` as ``(vx [mm/ms], vy [mm/ms], omega
        [rad/ms])``; sizes are in the unit of the direction's largest entry.
    runs : int
        Simulations used.
    """

    held: float
    lost: float
    direction: tuple
    runs: int

    @property
    def size(self) -> float:
        """The geometric middle of ``held`` and ``lost`` (0 if nothing was held)."""
        return math.sqrt(self.held * self.lost)


def basin_of_attraction(model: CollisionModel, direction=(0.0, 0.0, 1.0), low: float = 1e-6,
                        high: float = 1.0, rtol: float = 0.02, duration: float = 100.0,
                        translation: float = 1.0, rotation: float = 0.5) -> Basin:
    """Bisect the kick size between one the grasp comes back from and one it does not.

    Parameters
    ----------
    model : CollisionModel
    direction : (float, float, float)
        Kick direction ``(vx, vy, omega)``; the default is a pure spin.
    low, high : float
        Kick sizes to start from, ``0 < low < high``; the grasp must not come
        back from ``high``.
    rtol : float
        Stop when ``lost / held`` is below ``1 + rtol`` (geometric bisection).
    duration, translation, rotation
        What counts as coming back (see :meth:`CollisionModel.held`).

    Returns
    -------
    Basin
        ``held = 0`` if the grasp does not come back even from ``low``.
    """
    if not isinstance(model, CollisionModel):
        raise ValueError(f"model must be a CollisionModel, got {type(model).__name__}")
    d = _velocity(direction)
    if not d.any():
        raise ValueError("direction must not be zero")
    low = _validate.real(low, "low", minimum=0.0, strict=True)
    high = _validate.real(high, "high", minimum=low, strict=True)
    rtol = _validate.real(rtol, "rtol", minimum=0.0, strict=True)
    runs = 0

    def held(size):
        nonlocal runs
        runs += 1
        return model.held(size * d, duration, translation, rotation)

    if not held(low):
        return Basin(0.0, low, tuple(d), runs)
    if held(high):
        raise ValueError(f"the grasp comes back even from the kick high = {high:g}; give a "
                         "larger high")
    while high / low > 1.0 + rtol:
        middle = math.sqrt(low * high)
        if held(middle):
            low = middle
        else:
            high = middle
    return Basin(low, high, tuple(d), runs)
