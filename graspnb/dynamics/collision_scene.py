"""The collision model's scene: its settings, the object as convex parts, the fingers' shapes.

:class:`~graspnb.dynamics.collision.CollisionModel` builds its pymunk space from these. The
object is one convex hull through every contact's face or corner when such a hull touches
each finger only at its contact; otherwise it is a piece per contact joined by straight bars
to a hub that keeps a clearance from every finger. The plane geometry is
:mod:`graspnb.dynamics.geometry`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from .. import _validate
from ..model.curvature import OBJECT_WORDS, TIP_WORDS, curvature_kind, radius_of
from ..model.grasp import Contact, Grasp, tangent
from .base import as_pair
from .geometry import distance, edges, inside, segment_distance

#: pymunk's default collision bias, (1 - 0.1)^60: 0.18 % of an overlap beyond
#: the slop is left after one (simulated) time unit, here 1 ms.
PYMUNK_COLLISION_BIAS = (1.0 - 0.1) ** 60


@dataclass(frozen=True)
class CollisionSettings:
    """Geometry and pymunk collision settings of a collision model.

    See :class:`~graspnb.dynamics.collision.CollisionModel`.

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


#: Settings for kicks of any size (:meth:`~graspnb.dynamics.collision.CollisionModel.run`,
#: :func:`~graspnb.dynamics.collision.basin_of_attraction`).
#: pymunk's contacts are velocity constraints: each step zeroes the normal
#: velocity at the contact, and the position update then misses the curvature
#: of the path, so a contact that turns loses overlap at about half its normal
#: acceleration times the step per unit time (1e-5 mm/ms for a corner 20 mm
#: from the centre turning at 0.01 rad/ms). Once the overlap is gone the
#: contact opens for a step and closes with a small impact. 1e-3 mm of
#: overlap outlasts every motion of the book; basins change by less than
#: 0.5 % between 1e-4 and 1e-2 mm (by 4 % at 1e-7 mm, where contacts chatter).
LARGE_MOTION = CollisionSettings(overlap=1e-3, collision_slop=2e-3)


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
class Piece:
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


def contact_kinds(contact: Contact, i: int) -> tuple[str, str]:
    """The finger's and the object's kind in words (:data:`graspnb.model.curvature.TIP_WORDS`,
    :data:`~graspnb.model.curvature.OBJECT_WORDS`): convex ones only."""
    finger, obj = (str(k) for k in curvature_kind([contact.finger_curvature,
                                                   contact.object_curvature]))
    if "concave" in (finger, obj):
        raise ValueError(f"grasp.contacts[{i}]: CollisionModel takes convex surfaces only "
                         f"(pymunk shapes are convex), got K_A = {contact.finger_curvature}, "
                         f"K_B = {contact.object_curvature} 1/mm")
    return TIP_WORDS[finger], OBJECT_WORDS[obj]


def finger_shape(contact: Contact, i: int, tip_radius: float, cs: CollisionSettings) -> FingerShape:
    finger, obj = contact_kinds(contact, i)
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


def probe(contact: Contact, finger: FingerShape):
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


def object_piece(contact: Contact, i: int, cs: CollisionSettings) -> Piece:
    """The convex piece that carries contact i's face or corner (object frame)."""
    _, obj = contact_kinds(contact, i)
    p, n = contact.position, contact.direction
    t = tangent(n)
    h = cs.piece_depth
    if obj == "face":
        face = p - cs.overlap * n  # pressed out by the overlap, towards the finger
        w = cs.face_half_width
        ends = np.array([face - w * t, face + w * t])
        return Piece(ObjectPart(np.vstack([ends, ends[::-1] + h * n])), ends)
    beta = cs.vertex_half_angle
    leg = h / math.cos(beta)
    radius = radius_of(contact.object_curvature)
    apex = p + radius * n  # the centre of a rounded corner
    vertices = np.array([apex, apex + leg * (math.cos(beta) * n + math.sin(beta) * t),
                         apex + leg * (math.cos(beta) * n - math.sin(beta) * t)])
    return Piece(ObjectPart(vertices, radius), apex[None, :])


def hull_parts(grasp: Grasp, pieces, cs: CollisionSettings):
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


def rounded_hull(grasp: Grasp):
    r"""One rounded convex Poly when the object has the same radius R at every contact.

    pymunk's ``Poly`` of radius R is its core inflated by R: near the core's corner c its
    boundary is an arc of radius R about c. With the contacts' centres of curvature
    :math:`c_i = p_i + R\,n_i` as the core, contact i lies on corner i's arc exactly
    when :math:`c_i` is the core's farthest corner in the direction :math:`-n_i`: then
    the shape is convex, round with radius R at every contact, and touches each finger
    only there. Returns None otherwise (or when the radii differ).
    """
    radii = [radius_of(c.object_curvature) for c in grasp.contacts]
    if not all(0 < r < math.inf for r in radii) or max(radii) - min(radii) > 1e-12 * max(
            radii):
        return None
    R = radii[0]
    centres = np.array([c.position + R * c.direction for c in grasp.contacts])
    for i, c in enumerate(grasp.contacts):
        reach = (centres - centres[i]) @ (-c.direction)
        reach[i] = -math.inf
        if np.max(reach) > -1e-9 * R:  # another corner's arc reaches as far out
            return None
    return [ObjectPart(centres, R)]


def hub_parts(grasp: Grasp, pieces, fingers, cs: CollisionSettings):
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


def shape_for(part: ObjectPart, body):
    shape = pymunk.Poly(body, [as_pair(v) for v in part.vertices], radius=part.radius)
    shape.friction = 0.0
    return shape
