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
(with :data:`LARGE_MOTION`, whose larger overlap outlasts a long swing).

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
from ..model.curvature import radius_of
from ..model.grasp import Contact, Grasp, tangent
from .base import (
    GROOVE,
    SPRING_BASE,
    Model,
    SimulationSettings,
    as_pair,
    check_grasp,
    degrees_of_freedom,
)
from .geometry import cross, distance, edges, inside, segment_distance

#: pymunk's default collision bias, (1 - 0.1)^60: 0.18 % of an overlap beyond
#: the slop is left after one (simulated) time unit, here 1 ms.
PYMUNK_COLLISION_BIAS = (1.0 - 0.1) ** 60

_FINGERS = pymunk.ShapeFilter(group=1)  # fingers never collide with one another
_SETTINGS = SimulationSettings()  # the default, shared with the other models


@dataclass(frozen=True)
class CollisionSettings:
    """Geometry and pymunk collision settings of a :class:`CollisionModel`.

    Attributes
    ----------
    overlap : float  [mm]
        How far each finger is pressed into the object at the start. pymunk
        makes a contact only where shapes overlap; the overlap shifts the
        contact geometry by about this much where neither surface is flat.
    collision_slop : float  [mm]
        Overlap that pymunk leaves alone. Above ``overlap``, no position
        correction acts at rest: each contact is then purely pymunk's
        velocity constraint, and the start is exact (with a slop below the
        overlap pymunk pushes the shapes apart, and the rest pose drifts by
        about the overlap, 1e-7 mm).
    collision_bias : float
        Fraction of an overlap beyond the slop that pymunk leaves after one
        simulated time unit, which is 1 ms here (pymunk's docs say "second":
        it counts in whatever unit the step is given in). Only active after
        impacts in the large motions; the default is pymunk's.
    iterations : int or None
        pymunk solver iterations per step; None takes ``SimulationSettings``.
    face_half_width : float  [mm]
        Half-width of the object's face at a pointed or round tip.
    vertex_half_angle : float  [rad]
        Half the interior angle of the object's corner at a flat finger.
    piece_depth : float  [mm]
        Depth of the convex piece that carries each contact's face or corner.
    finger_length : float  [mm]
        Length of a pointed finger's triangle; half-length of a flat finger.
    finger_half_angle : float  [rad]
        Half the apex angle of a pointed finger's triangle.
    clearance : float  [mm]
        Every other part of the object stays at least this far from the
        fingers at rest.
    bar_half_width : float  [mm]
        Half-width of the bars that join the pieces of a non-convex object.
    """

    overlap: float = 1e-7
    collision_slop: float = 1e-6
    collision_bias: float = PYMUNK_COLLISION_BIAS
    iterations: int | None = None
    face_half_width: float = 10.0
    vertex_half_angle: float = math.pi / 4
    piece_depth: float = 5.0
    finger_length: float = 3.0
    finger_half_angle: float = math.pi / 6
    clearance: float = 0.5
    bar_half_width: float = 1.0

    def __post_init__(self):
        for name in ("overlap", "collision_slop", "face_half_width", "piece_depth",
                     "finger_length", "clearance", "bar_half_width"):
            _validate.real(getattr(self, name), name, minimum=0.0, strict=True)
        bias = _validate.real(self.collision_bias, "collision_bias", minimum=0.0, strict=True)
        if not bias < 1.0:
            raise ValueError(f"collision_bias must be in (0, 1), got {bias}")
        for name in ("vertex_half_angle", "finger_half_angle"):
            angle = _validate.real(getattr(self, name), name, minimum=0.0, strict=True)
            if not angle < math.pi / 2:
                raise ValueError(f"{name} must be in (0, pi/2) rad, got {angle}")
        if self.iterations is not None and (isinstance(self.iterations, bool) or not isinstance(
                self.iterations, int) or self.iterations < 1):
            raise ValueError(f"iterations must be None or an integer >= 1, got "
                             f"{self.iterations!r}")


#: Settings for kicks of any size (:meth:`CollisionModel.run`, :func:`basin_of_attraction`).
#: pymunk's contacts are velocity constraints: each step zeroes the normal
#: velocity at the contact, and the position update then misses the curvature
#: of the path, so a contact that turns loses overlap at about half its normal
#: acceleration times the step per unit time (1e-5 mm/ms for a corner 20 mm
#: from the centre turning at 0.01 rad/ms). Once the overlap is gone the
#: contact opens for a step and closes with a small impact. 1e-3 mm of
#: overlap outlasts every motion of the book; basins change by less than
#: 0.5 % between 1e-4 and 1e-2 mm (by 4 % at 1e-7 mm, where contacts chatter).
LARGE_MOTION = CollisionSettings(overlap=1e-3, collision_slop=2e-3)


def _velocity(velocity) -> np.ndarray:
    return _validate.vector(velocity, "velocity", 3,
                            "numbers (vx [mm/ms], vy [mm/ms], omega [rad/ms])")


@dataclass(frozen=True)
class ObjectPart:
    """One convex shape of the object, in the object frame (O at rest).

    Attributes
    ----------
    vertices : numpy.ndarray, shape (k, 2)  [mm]
        Corners of the core polygon (pymunk takes their convex hull).
    radius : float  [mm]
        pymunk's ``Poly`` radius: the shape is the core inflated by this.
    """

    vertices: np.ndarray
    radius: float = 0.0

    def __post_init__(self):
        try:
            vertices = np.array(self.vertices, dtype=float)
        except (TypeError, ValueError):
            raise ValueError("vertices must be an array of shape (k, 2) [mm], got "
                             f"{self.vertices!r}") from None
        if vertices.ndim != 2 or vertices.shape[1] != 2 or len(vertices) == 0 or not np.all(
                np.isfinite(vertices)):
            raise ValueError(f"vertices must be finite, of shape (k, 2) with k >= 1 [mm], got "
                             f"shape {vertices.shape}")
        object.__setattr__(self, "vertices", vertices)
        object.__setattr__(self, "radius", _validate.real(self.radius, "radius", minimum=0.0))


@dataclass(frozen=True)
class _Piece:
    """The part that carries one contact's face or corner, and its points on the contact line."""

    part: ObjectPart
    touching: np.ndarray  # shape (m, 2): face ends, or the corner (the centre if rounded)


@dataclass(frozen=True)
class FingerShape:
    """One finger's collision shape in the world frame at rest.

    Attributes
    ----------
    kind : {'triangle', 'circle', 'segment'}
        A pointed tip (the triangle's first corner is the tip), a round tip,
        or a flat finger.
    points : numpy.ndarray, shape (3, 2), (1, 2) or (2, 2)  [mm]
        The triangle's corners, the circle's centre, or the segment's ends.
    radius : float  [mm]
        The circle's radius (0 otherwise).
    reference : numpy.ndarray, shape (2,)  [mm]
        Where the finger's slider sits: the origin of the finger's frame.
    """

    kind: str
    points: np.ndarray
    radius: float
    reference: np.ndarray


def _contact_kinds(contact: Contact, i: int) -> tuple[str, str]:
    ka, kb = contact.finger_curvature, contact.object_curvature
    if ka < 0 or kb < 0:
        raise ValueError(f"grasp.contacts[{i}]: CollisionModel takes convex surfaces only "
                         f"(pymunk shapes are convex), got K_A = {ka}, K_B = {kb} 1/mm")
    finger = "flat" if ka == 0 else ("pointed" if math.isinf(ka) else "round")
    obj = "face" if kb == 0 else ("corner" if math.isinf(kb) else "rounded")
    return finger, obj


def _finger(contact: Contact, i: int, tip_radius: float, cs: CollisionSettings) -> FingerShape:
    finger, obj = _contact_kinds(contact, i)
    p, n = contact.position, contact.direction
    t = tangent(n)
    # The overlap goes into the flat surface (see the module docstring).
    reference = p + cs.overlap * n if obj != "face" else p.copy()
    length = cs.finger_length
    if finger == "flat":
        return FingerShape("segment", np.array([reference - length * t, reference + length * t]),
                       0.0, reference)
    radius = tip_radius if finger == "pointed" else radius_of(contact.finger_curvature)
    if radius == 0.0:
        half = length * math.tan(cs.finger_half_angle)
        base = reference - length * n
        return FingerShape("triangle", np.array([reference, base + half * t, base - half * t]),
                       0.0, reference)
    return FingerShape("circle", (reference - radius * n)[None, :], radius, reference)


def _probe(contact: Contact, finger: FingerShape):
    """How to measure the gap at a contact: a point and a radius on one side.

    A flat finger measures the distance to the object's corner (or the
    centre of its rounding, less the radius); any other finger measures from
    its tip (or its circle's centre, less the radius) to the object.
    """
    if finger.kind == "segment":
        kb = contact.object_curvature
        radius = radius_of(kb)
        return "object", contact.position + radius * contact.direction, radius
    return "finger", finger.points[0] - finger.reference, finger.radius


def _piece(contact: Contact, i: int, cs: CollisionSettings) -> _Piece:
    """The convex piece that carries contact i's face or corner (object frame)."""
    _, obj = _contact_kinds(contact, i)
    p, n = contact.position, contact.direction
    t = tangent(n)
    h = cs.piece_depth
    if obj == "face":
        face = p - cs.overlap * n  # pressed out by the overlap, towards the finger
        w = cs.face_half_width
        ends = np.array([face - w * t, face + w * t])
        return _Piece(ObjectPart(np.vstack([ends, ends[::-1] + h * n])), ends)
    beta = cs.vertex_half_angle
    leg = h / math.cos(beta)
    radius = radius_of(contact.object_curvature)
    apex = p + radius * n  # the centre of a rounded corner
    vertices = np.array([apex, apex + leg * (math.cos(beta) * n + math.sin(beta) * t),
                         apex + leg * (math.cos(beta) * n - math.sin(beta) * t)])
    return _Piece(ObjectPart(vertices, radius), apex[None, :])


def _hull_parts(grasp: Grasp, pieces, cs: CollisionSettings):
    """One convex Poly through every contact's face or corner, if it touches nothing else.

    A convex object touches finger i only at contact i exactly when every
    other corner lies on the object's side of contact i's tangent line; here
    by at least the clearance. Rounded corners stay separate parts (their
    radius is not the hull's), and the hull takes their cores. Returns None
    if no such hull exists.
    """
    for i, c in enumerate(grasp.contacts):
        for j, piece in enumerate(pieces):
            points = piece.part.vertices
            if j == i:  # its own points on the contact line are the contact
                keep = [not any(np.allclose(q, tp) for tp in piece.touching) for q in points]
                points = points[np.array(keep)]
            height = (points - c.position) @ c.direction - piece.part.radius * (j != i)
            if height.size and np.min(height) < cs.clearance:
                return None
    parts = [ObjectPart(np.vstack([piece.part.vertices for piece in pieces]))]
    return parts + [piece.part for piece in pieces if piece.part.radius > 0]


def _hub_parts(grasp: Grasp, pieces, fingers, cs: CollisionSettings):
    """Pieces joined by straight bars to one hub: a non-convex object of convex parts.

    The hub is the point nearest the pieces' middle from which every bar
    keeps the clearance from every finger.
    """
    c, bw = cs.clearance, cs.bar_half_width
    for i, piece in enumerate(pieces):
        for j, f in enumerate(fingers):
            if j != i and distance(piece.part.vertices, piece.part.radius, f.points,
                                    f.radius) < c:
                raise ValueError(
                    f"the object's piece at contact {i + 1} comes within {c:g} mm (clearance) "
                    f"of finger {j + 1} (contacts and fingers counted from 1): the contacts "
                    "are too close for these piece sizes and tip radii; make the tip radius "
                    "(--tip-radius), face_half_width or piece_depth smaller")
    anchors = np.array([cn.position + cs.piece_depth * cn.direction
                        for cn in grasp.contacts])
    centre = anchors.mean(axis=0)
    reach = float(np.max(np.linalg.norm(anchors - centre, axis=1))) + 40.0
    axis = np.linspace(-reach, reach, 61)
    grid = (centre + np.stack(np.meshgrid(axis, axis), axis=-1)).reshape(-1, 2)
    grid = grid[np.argsort(np.linalg.norm(grid - centre, axis=1), kind="stable")]
    ok = np.ones(len(grid), dtype=bool)
    for f in fingers:
        f0, f1 = edges(f.points)
        for a in anchors:  # each bar: a segment from its anchor to the hub, bw wide
            d = segment_distance(a, grid[:, None], f0[None], f1[None]).min(axis=1)
            ok &= d >= f.radius + bw + c
        d = segment_distance(grid[:, None], grid[:, None], f0[None], f1[None]).min(axis=1)
        ok &= d >= f.radius + math.sqrt(2.0) * bw + c  # the hub, a square
        ok &= ~inside(grid, f.points)
    if not ok.any():
        radii = sorted({round(f.radius, 9) for f in fingers if f.radius > 0})
        hint = (f"round tips of radius {', '.join(f'{r:g}' for r in radii)} mm leave no room: "
                "give a smaller tip radius (--tip-radius), or " if radii else "")
        raise ValueError("could not build an object that touches each finger only at its "
                         f"contact (no hub for straight bars keeps the clearance); {hint}pass "
                         "object_parts")
    hub = grid[np.argmax(ok)]
    parts = [piece.part for piece in pieces]
    for a in anchors:
        along = hub - a
        side = bw * np.array([-along[1], along[0]]) / max(float(np.hypot(*along)), 1e-300)
        parts.append(ObjectPart(np.array([a + side, hub + side, hub - side, a - side])))
    parts.append(ObjectPart(hub + bw * np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0],
                                                 [1.0, -1.0]])))
    return parts


def _shape_for(part: ObjectPart, body):
    shape = pymunk.Poly(body, [as_pair(v) for v in part.vertices], radius=part.radius)
    shape.friction = 0.0
    return shape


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
        The object's convex shapes in the object frame. By default one convex
        hull through every contact when that touches no finger elsewhere, else
        a piece per contact joined by bars to a hub (a non-convex object of
        several convex shapes on one body).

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
                 collision: CollisionSettings = CollisionSettings(), tip_radius: float = 0.0,
                 object_parts=None):
        check_grasp(grasp)
        if not isinstance(settings, SimulationSettings):
            raise ValueError("settings must be a SimulationSettings")
        if not isinstance(collision, CollisionSettings):
            raise ValueError("collision must be a CollisionSettings")
        self.tip_radius = _validate.real(tip_radius, "tip_radius", minimum=0.0)
        self.grasp, self.settings, self.collision = grasp, settings, collision
        self.dof = degrees_of_freedom(grasp)
        self._fingers = tuple(_finger(c, i, self.tip_radius, collision)
                              for i, c in enumerate(grasp.contacts))
        self._probes = [_probe(c, f) for c, f in zip(grasp.contacts, self._fingers, strict=True)]
        if object_parts is None:
            pieces = [_piece(c, i, collision) for i, c in enumerate(grasp.contacts)]
            parts = _hull_parts(grasp, pieces, collision)
            self.object_kind = "convex" if parts is not None else "non-convex"
            if parts is None:
                parts = _hub_parts(grasp, pieces, self._fingers, collision)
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
        space.add(*(_shape_for(part, body) for part in self.object_parts))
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
