"""Drawing spatial grasps: orthographic views of the object, the fingers by kind, their forces
and numbers, and the least stable motion."""

from __future__ import annotations

import math
import warnings

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.legend_handler import HandlerPatch, HandlerTuple
from matplotlib.lines import Line2D
from matplotlib.patches import FancyArrow, FancyArrowPatch, Patch, Polygon
from matplotlib.path import Path
from matplotlib.transforms import Bbox

from ..dynamics.geometry import convex_hull
from ..model.curvature import tip_kind
from ..model.grasp import centroid_and_length
from ..model.spatial import SpatialGraspArray
from ._figures import (
    COLUMN_WIDTH,
    DPI,
    FINGER_COLOUR,
    FORCE_COLOUR,
    MODE_COLOUR,
    OBJECT_COLOUR,
    SMALLEST_FONT,
    STABLE_COLOUR,
    UNSTABLE_COLOUR,
    figure_size,
)

#: View names: the horizontal then the vertical coordinate. The viewer looks along
#: ``-(u x v)``: "xy" is seen from +z (top), "xz" from -y (front), "yz" from +x (side).
_VIEW_NAMES = ("xy", "yx", "xz", "zx", "yz", "zy")
#: Points sampled from an outline object's ``boundary_points``.
_OUTLINE_COUNT = 1500
#: Drawn sizes per finger length: half-width of a flat tip, half-width of a pointed
#: finger's back, largest drawn tip radius, depth of a flat plate.
_FLAT_HALF, _CONE_HALF, _ROUND_MAX, _PLATE_DEPTH = 0.45, 0.3, 0.6, 0.5
#: Smallest drawn depth of a concave tip's cup, per its half-width (a mark, not a measure).
_CUP_DEPTH = 0.3
#: A normal whose part in the view plane is shorter than this is drawn end on (a
#: symbol, not a foreshortened arrow).
_END_ON = 0.35
#: Length of a force arrow, per finger length: past a flat plate's back.
_ARROW = 0.75
#: Largest turn [rad] the drawn motion makes: past it the drawn shift is made smaller.
_LARGEST_TURN = 0.5
#: Label circles' padding (fraction of the font size) and the gap [px] between them.
_LABEL_PAD, _LABEL_GAP = 0.12, 2.0
#: Symbols of a force along the view: towards the viewer (a dot) and away (a cross).
_TOWARDS = Path.make_compound_path(Path.unit_circle(), Path.circle((0.0, 0.0), 0.16))
_AWAY = Path.make_compound_path(
    Path.unit_circle(), Path([(-0.7, -0.7), (0.7, 0.7)]), Path([(-0.7, 0.7), (0.7, -0.7)]))
#: Font size [pt] of the title (the style's title size).
_TITLE_SIZE = 12.5
#: What the legend calls each kind of finger tip.
_KIND_NAMES = {"pointed": "pointed tip", "round": "round tip", "flat": "flat tip",
               "edge": "edge (sharp across)", "concave": "concave tip"}


# ---------------------------------------------------------------------------------------
# Arguments


def _checked_grasps(grasps, index) -> int:
    if not isinstance(grasps, SpatialGraspArray):
        hint = (" (a planar grasp: draw it with plot_grasp_mode)"
                if type(grasps).__name__ in ("Grasp", "GraspArray") else "")
        raise ValueError("grasps must be a graspnb.model.spatial.SpatialGraspArray, got "
                         f"{type(grasps).__name__}{hint}")
    if isinstance(index, bool) or not isinstance(index, (int, np.integer)) or not (
            -len(grasps) <= index < len(grasps)):
        raise ValueError(f"index must be an int in 0..{len(grasps) - 1} (the grasp drawn), "
                         f"got {index!r}")
    return int(index) % len(grasps)


def _checked_verdict(verdict, m: int):
    if verdict is None:
        return None
    modes = np.asarray(getattr(verdict, "modes", None), dtype=object)
    if modes.shape != (m, 6, 6) or not all(hasattr(verdict, f) for f in ("status", "margin",
                                                                          "dof")):
        raise ValueError(f"verdict must be the StabilityArray of assess_many(grasps): modes "
                         f"of shape ({m}, 6, 6), got {type(verdict).__name__} with modes of "
                         f"shape {modes.shape}")
    return verdict


def _checked_outline(outline):
    if outline is None:
        return None
    if hasattr(outline, "boundary_points"):
        outline = outline.boundary_points(_OUTLINE_COUNT)
    try:
        points = np.asarray(outline, dtype=float)
    except (TypeError, ValueError):
        points = np.empty((0,))
    if points.ndim != 2 or points.shape[1] != 3 or len(points) < 4 or not np.all(
            np.isfinite(points)):
        raise ValueError("outline must be None, at least 4 finite surface points of shape "
                         f"(k, 3) [mm] or an object with boundary_points(count), got shape "
                         f"{points.shape}")
    return points


def _checked_views(views) -> tuple:
    names = (views,) if isinstance(views, str) else tuple(views) if isinstance(
        views, (tuple, list)) else None
    if (names is None or not 1 <= len(names) <= 3 or len(set(names)) != len(names)
            or not all(isinstance(v, str) and v in _VIEW_NAMES for v in names)):
        raise ValueError(f"views must be 1 to 3 distinct names of {', '.join(_VIEW_NAMES)}, "
                         f"got {views!r}")
    return names


def _view_basis(name: str):
    """``(e_u, e_v, e_d)``: the view's horizontal, vertical and towards-the-viewer axes."""
    eye = np.eye(3)
    e_u, e_v = eye["xyz".index(name[0])], eye["xyz".index(name[1])]
    return e_u, e_v, np.cross(e_u, e_v)


# ---------------------------------------------------------------------------------------
# Geometry in 3-D [mm], frame O


def _tangent(axis, normal, fallback):
    """A unit principal direction in the tangent plane (its normal part removed)."""
    a = np.asarray(axis, dtype=float) - float(np.dot(axis, normal)) * normal
    length = float(np.linalg.norm(a))
    return a / length if length > 1e-9 else fallback


def _disc(half1: float, half2: float, rings: int = 10, spokes: int = 32):
    """Points ``(u1, u2)`` filling an ellipse of half-axes ``half1, half2``.

    The rings are spaced evenly in angle on a quarter circle (sin of equal steps), so that
    a spherical cap seen from its side shows its arc in even steps.
    """
    angle = np.linspace(0.0, 2 * math.pi, spokes, endpoint=False)
    scale = np.sin(np.linspace(0.0, 0.5 * math.pi, rings))
    return (np.outer(scale, half1 * np.cos(angle)).ravel(),
            np.outer(scale, half2 * np.sin(angle)).ravel())


def _sphere_sag(u, radius: float):
    """How far a sphere of ``radius`` falls behind its tangent plane at offset ``u``."""
    if 0 < abs(radius) < math.inf:
        r = abs(radius)
        return math.copysign(1.0, radius) * (r - np.sqrt(np.maximum(r * r - u * u, 0.0)))
    return np.zeros_like(u)


def _finger_solid(p, n, e1, radii, length: float) -> np.ndarray:
    """Points [mm] of a finger's convex body, shape (k, 3): its tip surface and its back.

    Along each principal direction the tip is a point (radius 0), a flat face (``inf``;
    also a concave one, whose cup :func:`_cup_polygon` draws) or an arc of its radius
    (at most ``_ROUND_MAX`` finger lengths); the back is a cone's base behind a sharp
    direction. A flat tip on both axes is a short plate.
    """
    e2 = np.cross(n, e1)
    tip, back = [], []
    for r in radii:
        if r == 0:
            tip.append(0.0)
            back.append(_CONE_HALF * length)
        elif math.isinf(r) or r < 0:
            tip.append(_FLAT_HALF * length)
            back.append(_FLAT_HALF * length)
        else:
            tip.append(min(r, _ROUND_MAX * length))
            back.append(max(tip[-1], _CONE_HALF * length))
    depth = _PLATE_DEPTH * length if all(math.isinf(r) for r in radii) else length
    u1, u2 = _disc(tip[0], tip[1])
    sag = sum(_sphere_sag(u, r) for u, r in ((u1, radii[0]), (u2, radii[1]))
              if 0 < r < math.inf)
    front = p + np.outer(u1, e1) + np.outer(u2, e2) - np.outer(sag, n)
    b1, b2 = _disc(back[0], back[1], rings=2)
    rear = p - depth * n + np.outer(b1, e1) + np.outer(b2, e2)
    return np.vstack([front, rear])


def _cup_polygon(p, n, e1, radii, length: float, depth_axis) -> np.ndarray | None:
    """A concave tip seen from the side [mm], shape (k, 3): its cup and its back.

    None when the view looks along the finger, or the tip is not concave across the
    view (then its convex body is drawn).
    """
    side = np.cross(n, depth_axis)
    if np.linalg.norm(side) < _END_ON:
        return None
    side /= np.linalg.norm(side)
    e2 = np.cross(n, e1)
    # Euler: the curvature along a tangent from the principal ones (sharp or flat: 0 here).
    curvature = sum(float(np.dot(side, e)) ** 2 / r for e, r in zip((e1, e2), radii,
                                                                    strict=True)
                    if r != 0 and math.isfinite(r))
    if not curvature < 0:
        return None
    half = _FLAT_HALF * length
    s = np.linspace(-half, half, 25)
    # The rim reaches round the object: as deep as the radius makes it, but deep enough to
    # see (a cup of a large radius is nearly flat) and never past the object.
    depth = min(max(-0.5 * curvature * half * half, _CUP_DEPTH * half), 0.6 * half)
    rise = depth * (s / half) ** 2
    cup = p + np.outer(s, side) + np.outer(rise, n)
    rear = p - length * n
    return np.vstack([cup, rear + half * side, rear - half * side])


def _surface_patch(p, n, e1, radii, half: float) -> np.ndarray:
    """Points [mm] of the object's surface near a contact, shape (k, 3).

    The object lies on the side the finger pushes towards (+n): a face is flat, an edge
    or vertex a wedge opening into the object, a curved surface an arc of its radius.
    """
    e2 = np.cross(n, e1)
    extent = [half if r == 0 or math.isinf(r) else min(half, abs(r)) for r in radii]
    v1, v2 = _disc(*extent)
    rise = np.zeros_like(v1)
    for v, r in ((v1, radii[0]), (v2, radii[1])):
        rise += 0.75 * np.abs(v) if r == 0 else _sphere_sag(v, r)
    return p + np.outer(v1, e1) + np.outer(v2, e2) + np.outer(rise, n)


def _rotated(points, rotation_vector) -> np.ndarray:
    """``points`` (k, 3) turned by a rotation vector [rad] about O (Rodrigues)."""
    angle = float(np.linalg.norm(rotation_vector))
    if angle == 0:
        return np.array(points, dtype=float)
    k = np.asarray(rotation_vector, dtype=float) / angle
    c, s = math.cos(angle), math.sin(angle)
    return (points * c + np.cross(k, points) * s
            + np.outer(points @ k, k) * (1.0 - c))


def _hull(points2) -> np.ndarray:
    """Convex hull of 2-D points, shape (h, 2): vertices taken from ``points2`` exactly.

    Computed in unit size (the hull's rounding is absolute), at any scale.
    """
    centre = points2.mean(axis=0)
    scale = float(np.max(np.abs(points2 - centre)))
    if not scale > 0:
        return points2[:1]
    unit = (points2 - centre) / scale
    hull = np.asarray(convex_hull(unit), dtype=float).reshape(-1, 2)
    if len(hull) == 0:  # pragma: no cover - only for a single distinct point
        return points2[:1]
    # The hull's vertices come back rounded: use the points they round.
    nearest = np.argmin(np.sum((unit[None] - hull[:, None]) ** 2, axis=2), axis=1)
    return points2[nearest]


# ---------------------------------------------------------------------------------------
# What is drawn: the 3-D scene, computed once for all views


def _drawing_size(position, outline, radii) -> float:
    """The length [mm] the drawing is sized by: the contacts' RMS distance from their centroid.

    When the contacts do not spread (one contact), the outline's size, else the largest
    finite nonzero radius at the contacts, else 1 mm.
    """
    if np.ptp(position, axis=0).max() > 0:
        return float(centroid_and_length(position[None])[1][0])
    if outline is not None and np.ptp(outline, axis=0).max() > 0:
        return float(np.ptp(outline, axis=0).max()) / 4
    finite = np.abs(radii[np.isfinite(radii) & (radii != 0)])
    return float(finite.max()) if finite.size else 1.0


class _Scene:
    """One grasp's geometry for drawing: contacts, fingers, object, motion [mm]."""

    def __init__(self, grasps, index, verdict, outline, mode_scale):
        self.position = grasps.position[index]
        self.direction = grasps.direction[index]
        frames = grasps.frames()[index]
        self.n = len(self.position)
        self.finger_radii = grasps.finger_radii[index]
        self.kinds = [tip_kind(r) for r in self.finger_radii]
        self.finger_axis = [_tangent(a, d, f[:, 0]) for a, d, f in zip(
            grasps.finger_axis[index], self.direction, frames, strict=True)]
        object_axis = [_tangent(a, d, f[:, 0]) for a, d, f in zip(
            grasps.object_axis[index], self.direction, frames, strict=True)]
        self.size = _drawing_size(self.position, outline, np.concatenate(
            [self.finger_radii, grasps.object_radii[index]]))
        self.length = 0.4 * self.size  # drawn finger length
        self.outline = outline
        self.patches = None if outline is not None else [
            _surface_patch(p, d, a, r, 0.6 * self.length) for p, d, a, r in zip(
                self.position, self.direction, object_axis, grasps.object_radii[index],
                strict=True)]
        self.solids = [_finger_solid(p, d, a, r, self.length) for p, d, a, r in zip(
            self.position, self.direction, self.finger_axis, self.finger_radii, strict=True)]
        self.verdict = verdict
        self.moved = None
        if verdict is not None and int(verdict.dof[index]) > 0:
            self._motion(np.asarray(verdict.modes[index][:, 0], dtype=float), mode_scale)

    def _motion(self, mode, mode_scale):
        """The least stable motion, scaled so that the contacts move ``mode_scale`` at most."""
        t, phi = mode[:3], mode[3:]
        shift = np.linalg.norm(t + np.cross(phi, self.position), axis=1).max()
        wanted = 0.25 * self.size if mode_scale is None else mode_scale
        scale = wanted / shift if shift > 0 else 0.0
        if scale * np.linalg.norm(phi) > _LARGEST_TURN:
            scale = _LARGEST_TURN / np.linalg.norm(phi)
        self.mode_shift = float(scale * shift)

        def move(points):
            return _rotated(points, scale * phi) + scale * t

        self.moved = move
        self.moved_position = move(self.position)

    def surfaces(self, moved: bool = False) -> list:
        """The object's drawn surface: the outline points, or one patch per contact."""
        pieces = [self.outline] if self.outline is not None else self.patches
        return [self.moved(p) for p in pieces] if moved else pieces


# ---------------------------------------------------------------------------------------
# One view: its geometry first (for the layout), then its artists


class _View:
    """One orthographic view of a scene: what it draws [mm in the view], then its Axes."""

    def __init__(self, name: str, scene: _Scene):
        self.name, self.scene = name, scene
        self.e_u, self.e_v, self.e_d = _view_basis(name)
        s = scene
        self.surfaces = [_hull(self.project(piece)) for piece in s.surfaces()]
        self.moved_surfaces, self.mode_arrows = [], []
        if s.moved is not None:
            self.moved_surfaces = [_hull(self.project(p)) for p in s.surfaces(moved=True)]
            start, end = self.project(s.position), self.project(s.moved_position)
            self.mode_arrows = [(i, a, b) for i, (a, b) in enumerate(
                zip(start, end, strict=True), start=1) if np.hypot(*(b - a)) > 0.08 *
                s.mode_shift]
        # Per finger: (outline, hidden, force: ('arrow', tail) or ('towards'/'away', None)).
        self.fingers = [self._finger(i) for i in range(s.n)]
        self.hidden = any(f[1] for f in self.fingers)
        self.end_on = any(f[2][0] != "arrow" for f in self.fingers)
        self.ax = None

    def project(self, points) -> np.ndarray:
        points = np.atleast_2d(points)
        return np.c_[points @ self.e_u, points @ self.e_v]

    def _finger(self, i: int):
        s = self.scene
        p, n = s.position[i], s.direction[i]
        hidden = float(n @ self.e_d) > 1e-6  # the contact faces away: behind the object
        cup = (_cup_polygon(p, n, s.finger_axis[i], s.finger_radii[i], s.length, self.e_d)
               if s.kinds[i] == "concave" else None)
        outline = self.project(cup) if cup is not None else _hull(self.project(s.solids[i]))
        if float(np.hypot(*self.project(n)[0])) >= _END_ON:
            force = ("arrow", self.project(p - _ARROW * s.length * n)[0])
        else:
            force = ("towards" if float(n @ self.e_d) > 0 else "away", None)
        return outline, hidden, force

    def extent(self) -> np.ndarray:
        """``(u_min, u_max, v_min, v_max)`` [mm] of everything drawn."""
        points = np.vstack([*self.surfaces, *self.moved_surfaces, self.project(
            self.scene.position), *(b[None] for _, _, b in self.mode_arrows),
            *(f[0] for f in self.fingers)])
        low, high = points.min(axis=0), points.max(axis=0)
        return np.array([low[0], high[0], low[1], high[1]])

    def render(self, ax):
        """Draw into ``ax``: everything but the contact numbers (:func:`_number_contacts`)."""
        self.ax = ax
        s = self.scene
        for hull in self.surfaces:
            ax.add_patch(Polygon(hull, closed=True, fc=OBJECT_COLOUR, ec="black", lw=1.0,
                                 zorder=1, gid="object"))
        for hull in self.moved_surfaces:
            ax.add_patch(Polygon(hull, closed=True, fill=False, ec=MODE_COLOUR, lw=1.6,
                                 ls="--", zorder=6, gid="mode outline"))
        for i, a, b in self.mode_arrows:
            ax.add_patch(FancyArrowPatch(a, b, arrowstyle="-|>", mutation_scale=9, lw=1.3,
                                         color=MODE_COLOUR, zorder=6, shrinkA=0, shrinkB=0,
                                         gid=f"mode {i}"))
        contacts = self.project(s.position)
        for number, ((outline, hidden, (force, tail)), p2) in enumerate(
                zip(self.fingers, contacts, strict=True), start=1):
            style = ({"fill": False, "ls": (0, (3, 2)), "ec": "black"} if hidden else
                     {"fc": FINGER_COLOUR, "ec": "black"})
            # Hidden lines under visible ones: a finger behind shows where nothing is in front.
            ax.add_patch(Polygon(outline, closed=True, lw=0.9, zorder=2 if hidden else 3,
                                 gid=f"finger {number}", **style))
            if force == "arrow":
                ax.add_patch(FancyArrowPatch(tail, p2, arrowstyle="-|>", mutation_scale=8,
                                             shrinkA=0, shrinkB=0,
                                             color=FORCE_COLOUR, alpha=0.55 if hidden else 1.0,
                                             zorder=2.5 if hidden else 5,
                                             gid=f"force {number}"))
            else:
                ax.plot(*p2, ls="none", marker=_TOWARDS if force == "towards" else _AWAY,
                        ms=10, mew=1.3, mfc="white", mec=FORCE_COLOUR,
                        zorder=2.5 if hidden else 5, gid=f"force {number}")
        ax.set_label(self.name)
        ax.set_xlabel(f"{self.name[0]} [mm]")
        ax.set_ylabel(f"{self.name[1]} [mm]")
        # While the layout runs the box fills its cell (the decorations are placed for it);
        # the final window, one scale for all views, is set afterwards.
        ax.set_aspect("equal", adjustable="datalim")

    def label_places(self):
        """Per contact: ``(number, contact, anchor, way, end_on)`` [mm in the view].

        A number goes beyond its finger's back (``anchor``), outwards along ``way``; an
        end-on finger's beside it, the front one up-right and the back one down-left.
        """
        s = self.scene
        out = []
        for number, ((outline, hidden, (force, _)), p, n) in enumerate(
                zip(self.fingers, s.position, s.direction, strict=True), start=1):
            p2 = self.project(p)[0]
            if force == "arrow":
                way = -self.project(n)[0]
                way /= np.hypot(*way)
                # The finger's back: the farthest of its outline and its arrow's tail.
                reach = max(float(np.max((outline - p2) @ way)), _ARROW * s.length * float(
                    np.hypot(*self.project(n)[0])))
                out.append((number, p2, p2 + reach * way, way, False))
            else:
                reach = float(np.max(np.hypot(*(outline - p2).T)))
                way = np.array([-1.0, -1.0] if hidden else [1.0, 1.0]) / math.sqrt(2)
                out.append((number, p2, p2 + reach * way, way, True))
        return out

    def obstacles(self) -> np.ndarray:
        """Points [mm in the view] no number may cover: contacts, force tails, finger backs."""
        s = self.scene
        points = [self.project(s.position)]
        points += [tail[None] for _, _, (force, tail) in self.fingers if force == "arrow"]
        points += [anchor[None] for _, _, anchor, _, end_on in self.label_places()
                   if not end_on]
        return np.vstack(points)


def _number_contacts(view: _View, renderer) -> list:
    """Number each contact: a circle beside its finger, clear of the other circles.

    Placed in pixels once the layout is fixed. The preferred place is beyond the finger's
    back (beside an end-on finger); else the first place around the contact, ring by ring,
    inside the axes, overlapping no earlier circle and covering no contact, force tail or
    finger back (a leader line then joins it to its contact). Returns the annotations.
    """
    ax = view.ax
    to_px = ax.transData.transform
    frame = ax.bbox
    obstacles = to_px(view.obstacles())
    placed, annotations = [], []
    for number, contact, anchor, way, end_on in view.label_places():
        ann = ax.annotate(str(number), contact, xytext=(0.0, 0.0), textcoords="offset points",
                          ha="center", va="center", fontsize=SMALLEST_FONT, zorder=8,
                          gid=f"label {number}", annotation_clip=False,
                          bbox={"boxstyle": f"circle,pad={_LABEL_PAD}", "fc": "white",
                                "ec": "black", "lw": 0.6},
                          arrowprops={"arrowstyle": "-", "lw": 0.7, "color": "0.3",
                                      "shrinkA": 0, "shrinkB": 2})
        ann.update_positions(renderer)
        ann.update_bbox_position_size(renderer)
        box = ann.get_bbox_patch().get_window_extent(renderer)
        w, h = box.width + _LABEL_GAP, box.height + _LABEL_GAP
        c = to_px(contact)
        start = to_px(anchor) + np.asarray(way) * (0.5 * max(w, h) + _LABEL_GAP)
        k, centre, box = _best_place(c, start, w, h, frame, placed, obstacles)
        placed.append(box)
        ann.xyann = tuple((centre - c) * 72.0 / ax.figure.dpi)
        # A leader only where the number is not plainly at its finger's back.
        ann.arrow_patch.set_visible(k > 0 or end_on)
        annotations.append(ann)
    return annotations


def _best_place(c, start, w, h, frame, placed, obstacles):
    """``(k, centre, box)``: the first good candidate place of a ``w`` x ``h`` px box.

    Candidates: ``start``, then rings round the contact ``c`` from ``start``'s distance
    outwards, each swept from ``start``'s direction both ways. Good: inside ``frame``,
    clear of ``placed`` and of ``obstacles``; else the least bad.
    """
    offset = start - c
    reach = max(float(np.hypot(*offset)), 0.5 * max(w, h) + 3.0)
    angle0 = math.atan2(offset[1], offset[0]) if np.any(offset) else math.pi / 4
    candidates = [start]
    for ring in range(4):
        r = reach + ring * 0.9 * max(w, h)
        for step in range(0 if ring else 1, 13):
            for sign in ((1,) if step in (0, 12) else (1, -1)):
                a = angle0 + sign * step * math.pi / 12
                candidates.append(c + r * np.array([math.cos(a), math.sin(a)]))
    best, best_cost = None, math.inf
    for k, centre in enumerate(candidates):
        box = Bbox.from_bounds(centre[0] - w / 2, centre[1] - h / 2, w, h)
        inside = (box.x0 >= frame.x0 and box.x1 <= frame.x1 and box.y0 >= frame.y0
                  and box.y1 <= frame.y1)
        overlap = sum(_overlap_area(box, b) for b in placed)
        covered = int(np.sum((np.abs(obstacles[:, 0] - centre[0]) < w / 2) &
                             (np.abs(obstacles[:, 1] - centre[1]) < h / 2)))
        if inside and overlap == 0 and covered == 0:
            return k, centre, box
        cost = (0 if inside else 1e9) + 1e6 * overlap + 1e3 * covered + k
        if cost < best_cost:
            best, best_cost = (k, centre, box), cost
    return best


def _overlap_area(a: Bbox, b: Bbox) -> float:
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return w * h if w > 0 and h > 0 else 0.0


# ---------------------------------------------------------------------------------------
# Layout, legend, title


def _grid_for_width(n_views: int, width: float):
    """``(rows, cols, cells, spare)``: the grid of a new figure ``width`` inch wide.

    Views side by side need about 2.3 inch each; three that do not fit in a row make a
    third-angle drawing (the first view above the second, the third beside it) with the
    title in the free corner ``spare``; on narrow figures the views are stacked.
    """
    if n_views == 1 or width >= 2.3 * n_views:
        return _row(n_views)
    if width >= 4.6:
        return _row(2) if n_views == 2 else _THIRD_ANGLE
    return _stack(n_views)


def _row(n: int):
    return 1, n, [(0, k) for k in range(n)], None


def _stack(n: int):
    return n, 1, [(k, 0) for k in range(n)], None


_THIRD_ANGLE = (2, 2, [(0, 0), (1, 0), (1, 1)], (0, 1))


def _ratios(grid, spans):
    """Column widths and row heights [mm]: each as wide (tall) as its widest (tallest) view."""
    rows, cols, cells, _ = grid
    col_w = [max([spans[k, 0] for k, c in enumerate(cells) if c[1] == j] or [spans[:, 0].max()])
             for j in range(cols)]
    row_h = [max([spans[k, 1] for k, c in enumerate(cells) if c[0] == i] or [spans[:, 1].max()])
             for i in range(rows)]
    return col_w, row_h


def _inch_per_mm(grid, spans, width: float, height: float, room: float, above: float,
                 legend: float) -> float:
    """Scale [inch/mm] at which a grid of views fits a figure, roughly (decorations guessed)."""
    rows, cols, _, spare = grid
    col_w, row_h = _ratios(grid, spans)
    across = (width - cols * (_DECORATION_WIDTH + room) - 0.1) / sum(col_w)
    down = (height - rows * (_DECORATION_HEIGHT + room) - (0.0 if spare else above) - legend
            ) / sum(row_h)
    return min(across, down)


class _GlyphHandler(HandlerPatch):
    """A legend key that draws a finger of one kind, pointing right (at the object)."""

    def __init__(self, kind: str):
        super().__init__()
        self.kind = kind

    def create_artists(self, legend, orig_handle, xdescent, ydescent, width, height, fontsize,
                       trans):
        radii = {"pointed": (0.0, 0.0), "round": (0.55, 0.55), "flat": (math.inf, math.inf),
                 "edge": (math.inf, 0.0), "concave": (-1.2, -1.2)}[self.kind]
        # Seen a little from above its flat direction (an edge's blade shows its taper).
        n, e1, up = np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.5, 0.866]), np.array([0, 0, 1.0])
        tip = np.zeros(3)
        cup = _cup_polygon(tip, n, e1, radii, 1.0, up) if self.kind == "concave" else None
        shape = (cup if cup is not None else _finger_solid(tip, n, e1, radii, 1.0))[:, :2]
        outline = shape if cup is not None else _hull(shape)
        low, high = outline.min(axis=0), outline.max(axis=0)
        scale = min(width / (high[0] - low[0]), height / max(high[1] - low[1], 1e-9))
        mid = np.array([width / 2 - xdescent, height / 2 - ydescent])
        points = mid + scale * (outline - 0.5 * (low + high))
        patch = Polygon(points, closed=True, fc=FINGER_COLOUR, ec="black", lw=0.9,
                        transform=trans)
        return [patch]


def _arrow_key(legend, orig_handle, xdescent, ydescent, width, height, fontsize):
    return FancyArrow(-xdescent, height / 2 - ydescent, width, 0.0, width=0.12 * height,
                      head_width=0.6 * height, head_length=0.35 * width,
                      length_includes_head=True, color=FORCE_COLOUR)


def _legend_entries(scene: _Scene, views) -> tuple:
    """Legend handles, labels and handler map for what the views show."""
    handles, labels, handlers = [], [], {}
    handles.append(Patch(fc=OBJECT_COLOUR, ec="black", lw=1.0))
    labels.append("object near contacts" if scene.outline is None else "object")
    for kind in _KIND_NAMES:
        if kind in scene.kinds:
            handle = Patch(fc=FINGER_COLOUR, ec="black")
            handles.append(handle)
            labels.append(_KIND_NAMES[kind])
            handlers[handle] = _GlyphHandler(kind)
    arrow = Patch(color=FORCE_COLOUR)
    handles.append(arrow)
    labels.append("finger force")
    handlers[arrow] = HandlerPatch(patch_func=_arrow_key)
    if any(v.end_on for v in views):
        handles.append(tuple(Line2D([], [], ls="none", marker=path, ms=10, mew=1.3,
                                    mfc="white", mec=FORCE_COLOUR)
                             for path in (_TOWARDS, _AWAY)))
        labels.append("force out of,\ninto the view")
    if any(v.hidden for v in views):
        handles.append(Patch(fill=False, ec="black", ls=(0, (3, 2)), lw=0.9))
        labels.append("finger behind")
    if scene.moved is not None:
        handles.append(Line2D([], [], color=MODE_COLOUR, ls="--", lw=1.6))
        labels.append(f"least stable motion\n(contacts moved\n{scene.mode_shift:.3g} mm at most)")
    handlers[tuple] = HandlerTuple(ndivide=None, pad=0.4)
    return handles, labels, handlers


def _title(scene: _Scene, index: int, name) -> tuple:
    """The title's lines and colour (the verdict's)."""
    lines, colour = [], "black"
    if name:
        lines.append(str(name))
    v = scene.verdict
    if v is not None:
        colour = STABLE_COLOUR if bool(v.stable[index]) else UNSTABLE_COLOUR
        # No break inside "margin -1.2e-3 N/mm" (no-break spaces).
        lines.append(f"{v.status[index]}: margin\u00a0{float(v.margin[index]):.3g}\u00a0N/mm")
    else:
        lines.append(f"{scene.n} contact{'s' if scene.n != 1 else ''}, no verdict given")
    if scene.outline is None:
        lines.append("(no outline: object drawn at the contacts only)")
    return "\n".join(lines), colour


# ---------------------------------------------------------------------------------------


def plot_spatial_grasp(grasps, verdict=None, outline=None, fig=None, views=("xy", "xz", "yz"),
                       mode_scale: float | None = None, index: int = 0, name=None,
                       width: float = COLUMN_WIDTH):
    """Draw a spatial grasp in orthographic views: object, fingers, forces, least stable motion.

    Each view projects the grasp along a coordinate axis: the object's silhouette (the
    convex hull of the outline's projection), each finger by the kind of its tip (pointed:
    a cone; round: a sphere of its radius on a shank; flat: a short plate across the
    normal; an edge, sharp across one direction: a blade; concave: a cup open towards the
    object), its force on the object as an arrow (a dot or a cross in a circle when the
    force points out of or into the view), and the contact's number in a circle, placed
    clear of the other numbers. A finger whose contact faces away from the viewer lies
    behind the object: it is drawn dashed, under what is in front. With a verdict whose
    grasp has free motions (``dof > 0``), the least stable motion
    (``verdict.modes[index][:, 0]``) moves the object's drawn surface (dashed) and each
    contact (an arrow), scaled so that the contacts move ``mode_scale`` mm at most, which
    the legend states. The views have equal aspect and one scale.

    Parameters
    ----------
    grasps : graspnb.model.spatial.SpatialGraspArray
        Spatial grasps (m of them); one is drawn.
    verdict : StabilityArray, optional
        :func:`graspnb.assess_many` of ``grasps``: modes of
        shape (m, 6, 6), columns ``(dx, dy, dz [mm], phi_x, phi_y, phi_z [rad])`` about O.
        The title gives its status and margin [N/mm].
    outline : array_like, shape (k, 3), or object with ``boundary_points(count)``, optional
        Points [mm] of the object's surface in frame O, k >= 4 (the object is convex: a
        view draws the hull of their projection). None: only small patches of the surface
        at the contacts are drawn, and the title says so.
    fig : matplotlib.figure.Figure, optional
        An empty figure to fill (its size is kept). Default: a new figure ``width`` inch
        wide, as tall as the views need.
    views : sequence of str
        One to three of ``'xy', 'yx', 'xz', 'zx', 'yz', 'zy'``: the horizontal then the
        vertical coordinate. The viewer looks along ``-(u x v)``: ``'xy'`` from +z,
        ``'xz'`` from -y, ``'yz'`` from +x. Three views on a figure 4.6 to 6.9 inch wide
        make a third-angle drawing (the first above the second, the third beside it, the
        title in the free corner); narrower figures stack the views, wider ones set them
        side by side.
    mode_scale : float, optional  [mm]
        Largest drawn displacement of a contact. Default: 0.25 times the drawing's size,
        the contacts' RMS distance from their centroid (for a single contact: a quarter of
        the outline's extent, or its largest finite radius). Smaller when the motion would
        turn the object by more than 0.5 rad. Fingers are drawn 0.4 times that size long.
    index : int
        Which grasp of ``grasps`` to draw.
    name : str, optional
        A first title line (a grasp file's ``name``).
    width : float  [inch]
        Width of a new figure (``fig`` None), at most ``COLUMN_WIDTH``.

    Returns
    -------
    numpy.ndarray of matplotlib Axes, shape (len(views),)
        The views in the order of ``views``; each has ``get_label()`` its view's name. The
        drawn artists carry gids: ``'object'``, ``'finger i'``, ``'force i'``,
        ``'label i'`` (the annotation numbering contact i, from 1), ``'mode outline'``,
        ``'mode i'``, ``'title'``.

    Notes
    -----
    The numbers are placed in display space once the layout is fixed (the figure's
    layout engine is then set to none): resizing the figure afterwards can make them
    overlap.
    """
    index = _checked_grasps(grasps, index)
    verdict = _checked_verdict(verdict, len(grasps))
    outline = _checked_outline(outline)
    names = _checked_views(views)
    if mode_scale is not None:
        if isinstance(mode_scale, bool) or not isinstance(mode_scale, (int, float, np.number)):
            raise ValueError(f"mode_scale must be a number > 0 [mm], got {mode_scale!r}")
        mode_scale = float(mode_scale)
        if not (math.isfinite(mode_scale) and mode_scale > 0):
            raise ValueError(f"mode_scale must be a finite number > 0 [mm], got {mode_scale!r}")
    if fig is not None and not (isinstance(fig, Figure) and not fig.axes):
        raise ValueError(f"fig must be an empty matplotlib Figure, got {fig!r}")
    if fig is None:
        figure_size(1.0, width)  # the width checked before any work
    scene = _Scene(grasps, index, verdict, outline, mode_scale)
    own = fig is None
    if own:
        fig = plt.figure(figsize=(width, 4.0), dpi=DPI)
    try:
        return _draw(fig, scene, names, index, name, own)
    except BaseException:
        if own:
            plt.close(fig)
        raise


#: Room [inch] the labels and ticks of one view take beside it and below it.
_DECORATION_WIDTH, _DECORATION_HEIGHT = 0.8, 0.6


def _draw(fig, scene: _Scene, names, index: int, name, own: bool):
    width = fig.get_figwidth()
    views = [_View(v, scene) for v in names]
    extents = np.array([view.extent() for view in views])
    spans = np.c_[extents[:, 1] - extents[:, 0], extents[:, 3] - extents[:, 2]]
    spans = np.maximum(spans, 0.2 * max(float(spans.max()), scene.size))
    title, colour = _title(scene, index, name)
    handles, labels, handlers = _legend_entries(scene, views)
    legend_cols = 2 if width >= 4.4 else 1
    lines = [label.count("\n") + 1 for label in labels]
    legend = 0.25 + 0.22 * max(sum(lines[k::legend_cols]) for k in range(legend_cols))
    above = 0.1 + 0.22 * sum(math.ceil(len(line) * 0.55 * _TITLE_SIZE / (72 * width))
                             for line in title.split("\n"))
    room = 2 * _ROOM * _circle_inches(scene.n)  # beside each view, for the numbers
    if own:  # the width decides the grid, the grid the height
        grid = _grid_for_width(len(names), width)
        col_w, row_h = _ratios(grid, spans)
        height = _inch_per_mm(grid, spans, width, 3 * COLUMN_WIDTH, room, above, legend) * sum(
            row_h) + grid[0] * (_DECORATION_HEIGHT + room) + (0.0 if grid[3] else above) + legend
        fig.set_figheight(min(max(height, 2.0), 3 * COLUMN_WIDTH))
    else:  # the grid that draws the views largest in the figure given
        grids = [_row(len(names)), _stack(len(names))] + ([_THIRD_ANGLE] if len(names) == 3
                                                          else [])
        grid = max(grids, key=lambda g: _inch_per_mm(g, spans, width, fig.get_figheight(),
                                                     room, above, legend))
    rows, cols, cells, spare = grid
    col_w, row_h = _ratios(grid, spans)
    fig.set_layout_engine("constrained")
    grid = fig.add_gridspec(rows, cols, width_ratios=col_w, height_ratios=row_h)
    for view, (i, j) in zip(views, cells, strict=True):
        view.render(fig.add_subplot(grid[i, j]))
    pad = 0.12 * max(max(col_w), max(row_h))
    for view, (i, j), e in zip(views, cells, extents, strict=True):  # for the layout only
        _set_window(view.ax, e, col_w[j] + 2 * pad, row_h[i] + 2 * pad, auto=None)
    renderer = fig.canvas.get_renderer()
    if spare is None:  # above the views, wrapped to the figure's width before the layout
        heading = fig.suptitle("", color=colour, fontsize=_TITLE_SIZE, gid="title")
        _wrap(heading, title, fig.bbox.width - 12.0, renderer)
    fig.legend(handles, labels, handler_map=handlers, loc="outside lower center",
               ncols=legend_cols, fontsize=SMALLEST_FONT, handleheight=1.3, frameon=False,
               columnspacing=1.2)
    # One scale [px/mm] for every view: the largest at which each view's drawing, with
    # room for the numbers on each side, fits its cell. Laid out twice, the second time
    # with the final limits, so that the decorations fit their tick labels.
    margin = 2 * _ROOM * _circle_size(fig, renderer, scene.n)
    for final in (False, True):
        with warnings.catch_warnings():
            warnings.filterwarnings("error", message="constrained_layout not applied")
            try:
                fig.draw_without_rendering()
            except UserWarning:
                what = "width" if own else "fig"
                raise ValueError(f"{what} is too small for {len(names)} views with their "
                                 "title and legend: make the figure larger") from None
        if final:
            # Keep this layout and the limits it was made for (the aspect adjusted them to
            # the cells by a hair, so the views' scales agree to about a per cent).
            fig.set_layout_engine("none")
            for view in views:
                view.ax.set_adjustable("box")
                view.ax.set_autoscale_on(False)
            break
        cells_px = [v.ax.get_position(original=True).transformed(fig.transFigure)
                    for v in views]
        scale = min(min((box.width - margin) / col_w[j], (box.height - margin) / row_h[i])
                    for box, (i, j) in zip(cells_px, cells, strict=True))
        if not scale > 0:  # cells too small for the room: fit the drawing alone
            scale = min(min(box.width / col_w[j], box.height / row_h[i])
                        for box, (i, j) in zip(cells_px, cells, strict=True))
        for view, box, e in zip(views, cells_px, extents, strict=True):
            _set_window(view.ax, e, box.width / scale, box.height / scale, auto=None)
    if spare is not None:  # in the free corner: right of the first column, atop the first row
        top = views[0].ax.get_tightbbox(renderer).y1
        left = min(v.ax.get_tightbbox(renderer).x0 for v, c in zip(views, cells, strict=True)
                   if c[1] == spare[1])
        heading = fig.text(left / fig.bbox.width, top / fig.bbox.height, "", color=colour,
                           fontsize=_TITLE_SIZE, ha="left", va="top", gid="title")
        _wrap(heading, title, fig.bbox.width - left - 6.0, renderer)
    for view in views:
        view.ax.apply_aspect()
        _number_contacts(view, renderer)
    return np.array([v.ax for v in views], dtype=object)


#: Room beside a view for the numbers, in circles: a number beyond a finger that reaches
#: the edge sticks out by a whole circle; with less, it moves round its contact instead.
_ROOM = 1.0


def _circle_inches(n: int) -> float:
    """Rough diameter [inch] of a number's circle, before a renderer can measure it."""
    return (0.6 * len(str(n)) + 2 * _LABEL_PAD) * SMALLEST_FONT / 72 + _LABEL_GAP / DPI


def _circle_size(fig, renderer, n: int) -> float:
    """Diameter [px] of the largest number's circle (``n`` contacts)."""
    text = fig.text(0, 0, "0" * len(str(n)), fontsize=SMALLEST_FONT,
                    bbox={"boxstyle": f"circle,pad={_LABEL_PAD}"})
    try:
        text.update_bbox_position_size(renderer)
        box = text.get_bbox_patch().get_window_extent(renderer)
        return float(max(box.width, box.height)) + _LABEL_GAP
    finally:
        text.remove()


def _set_window(ax, extent, width: float, height: float, auto: bool | None = False):
    """Limits of ``width`` x ``height`` mm centred on ``extent`` (u0, u1, v0, v1) [mm].

    ``auto=None`` leaves autoscaling on, so an aspect adjusted by the data limits may
    change them without complaint.
    """
    cu, cv = 0.5 * (extent[0] + extent[1]), 0.5 * (extent[2] + extent[3])
    ax.set_xlim(cu - 0.5 * width, cu + 0.5 * width, auto=auto)
    ax.set_ylim(cv - 0.5 * height, cv + 0.5 * height, auto=auto)


def _wrap(text, lines: str, width_px: float, renderer):
    """Set ``text`` to ``lines``, each wrapped at words to at most ``width_px`` wide."""
    out = []
    for line in lines.split("\n"):
        words = line.split(" ")
        current = words[0]
        for word in words[1:]:
            text.set_text(f"{current} {word}")
            if text.get_window_extent(renderer).width <= width_px:
                current = f"{current} {word}"
            else:
                out.append(current)
                current = word
        out.append(current)
    text.set_text("\n".join(out))
