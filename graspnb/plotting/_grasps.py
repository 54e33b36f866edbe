"""Drawing grasps: the object (its outline, or its surfaces at the contacts), the fingers
and their tips, lines of action, and the least stable motion; the paper's schematic figures."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle, FancyArrowPatch, Polygon
from matplotlib.transforms import offset_copy

from ..dynamics.geometry import convex_hull
from ..model.curvature import curvature_kind, radius_of
from ..model.grasp import Contact, Grasp, tangent
from ._figures import (
    DPI,
    FINGER_COLOUR,
    FORCE_COLOUR,
    MODE_COLOUR,
    OBJECT_COLOUR,
    OKABE_ITO,
    SMALLEST_FONT,
    STABLE_COLOUR,
    UNSTABLE_COLOUR,
    _axes,
    figure,
    figure_size,
)


def _kinds(contact: Contact) -> tuple[str, str]:
    """The finger's and the object's :func:`~graspnb.model.curvature.surface_kind`."""
    finger, obj = curvature_kind([contact.finger_curvature, contact.object_curvature])
    return str(finger), str(obj)


def _is_pointed(contact: Contact) -> bool:
    return _kinds(contact)[0] == "sharp"


def object_outline(grasp: Grasp, size: float = 12.0) -> np.ndarray:
    """A convex polygon [mm] that fits the contacts: a face under each pointed
    tip, a vertex against each flat finger. Drawing aid only; shape (m, 2)."""
    points = []
    for c in grasp.contacts:
        p, n, t = c.position, c.direction, tangent(c.direction)
        if _is_pointed(c) or _kinds(c)[1] == "flat":
            points += [p + size * t, p - size * t, p + size * t + 0.3 * size * n,
                       p - size * t + 0.3 * size * n]
        else:
            points += [p, p + size * (n + 0.9 * t), p + size * (n - 0.9 * t)]
    return convex_hull(np.array(points))


def local_surfaces(grasp: Grasp, size: float = 12.0) -> list:
    """The object's surface near each contact only, as polylines [mm] (no invented outline).

    A flat face is a segment along the tangent, a vertex a wedge opening into the
    object, a convex or concave surface an arc of its radius; each spans about
    ``size`` mm. The object lies on the side the finger pushes towards.
    """
    pieces = []
    for c in grasp.contacts:
        p, n, t = c.position, c.direction, tangent(c.direction)
        kb = c.object_curvature
        kind = _kinds(c)[1]
        if kind == "flat":
            pieces.append(np.array([p - 0.5 * size * t, p + 0.5 * size * t]))
        elif kind == "sharp":
            pieces.append(np.array([p + 0.5 * size * (n * 0.6 + t * 0.8), p,
                                    p + 0.5 * size * (n * 0.6 - t * 0.8)]))
        else:
            radius = radius_of(kb)  # negative: concave, the centre lies outside the object
            centre = p + radius * n
            half = min(0.5 * size / abs(radius), math.pi / 2)
            angles = np.linspace(-half, half, 41)
            start = -n if radius > 0 else n
            points = [centre + abs(radius) * (math.cos(a) * start + math.sin(a) * t)
                      for a in angles]
            pieces.append(np.array(points))
    return pieces


def _finger_polygon(c: Contact, length: float, offset: float = 0.0) -> np.ndarray:
    """Finger outline [mm]; ``offset`` moves it along its pushing direction."""
    p, n, t = c.position + offset * c.direction, c.direction, tangent(c.direction)
    if _is_pointed(c):
        return np.array([p, p - length * n + 0.25 * length * t, p - length * n - 0.25 * length * t])
    if c.finger_curvature > 0:  # a rounded tip: a half disc on a shank
        radius = min(radius_of(c.finger_curvature), 0.45 * length)
        centre = p - radius * n
        angles = np.linspace(0.0, math.pi, 25)
        arc = [centre + radius * (math.cos(a) * t + math.sin(a) * n) for a in angles]
        back = centre - length * n
        return np.array([*arc, back - radius * t, back + radius * t])
    half = 0.45 * length
    return np.array([p + half * t, p - half * t, p - half * t - 0.5 * length * n,
                     p + half * t - 0.5 * length * n])


def _moved(points, pose):
    x, y, theta = pose
    c, s = math.cos(theta), math.sin(theta)
    return points @ np.array([[c, s], [-s, c]]) + np.array([x, y])


def _finger_offsets(grasp: Grasp, offsets):
    if offsets is None:
        return np.zeros(len(grasp.contacts))
    offsets = np.asarray(offsets, dtype=float)
    if offsets.shape != (len(grasp.contacts),) or not np.all(np.isfinite(offsets)):
        raise ValueError(f"finger_offsets must be {len(grasp.contacts)} finite values [mm], "
                         f"got {offsets!r}")
    return offsets


def plot_grasp(grasp: Grasp, ax=None, finger_length: float = 14.0, show_lines: bool = True,
               labels: bool = True, pose=(0.0, 0.0, 0.0), finger_offsets=None, forces=True,
               fingers=None, outline=None):
    """Draw a grasp: object, fingers (pointed, flat or rounded), lines of action, O.

    Parameters
    ----------
    grasp : Grasp
    ax : matplotlib Axes, optional
    finger_length : float  [mm]
        Drawn size of the fingers.
    show_lines : bool
        Draw each contact force's line of action.
    labels : bool
        Number the fingers and mark O.
    pose : (float, float, float)  [mm, mm, rad]
        Object pose to draw, about its rest pose.
    finger_offsets : array_like, shape (n_contacts,), optional  [mm]
        Each finger moved along the direction it pushes (positive: towards the object).
    forces : bool
        Draw the contact forces as arrows.
    fingers : sequence of bool, optional
        Which fingers to draw (default: all).
    outline : array_like, shape (k, 2), or 'local', optional  [mm]
        The object's outline (a polygon), or ``'local'`` to draw only its surface
        near each contact (:func:`local_surfaces`). Default: a convex polygon that
        fits the contacts (:func:`object_outline`), a drawing aid.
    """
    ax = _axes(ax)
    offsets = _finger_offsets(grasp, finger_offsets)
    drawn = [True] * len(grasp.contacts) if fingers is None else [bool(f) for f in fingers]
    if len(drawn) != len(grasp.contacts):
        raise ValueError(f"fingers must have {len(grasp.contacts)} entries, got {len(drawn)}")
    if isinstance(outline, str) and outline == "local":
        for piece in local_surfaces(grasp, 0.9 * finger_length):
            ax.plot(*_moved(piece, pose).T, color="black", lw=1.6, zorder=1,
                    solid_capstyle="round")
    else:
        polygon = object_outline(grasp) if outline is None else _outline_points(outline)
        ax.add_patch(Polygon(_moved(polygon, pose), closed=True, facecolor=OBJECT_COLOUR,
                             edgecolor="black", lw=1.0, zorder=1))
    for i, (c, offset, draw) in enumerate(zip(grasp.contacts, offsets, drawn, strict=True),
                                          start=1):
        _draw_finger(ax, i, c, finger_length, offset, draw, show_lines, forces, labels)
    if labels:
        _draw_origin(ax)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.autoscale_view()
    return ax


def _draw_finger(ax, i: int, c: Contact, finger_length: float, offset: float = 0.0,
                 draw: bool = True, show_lines: bool = False, forces: bool = True,
                 labels: bool = True):
    """Finger ``i`` of :func:`plot_grasp`: its outline, line of action, force and number."""
    artists = []
    if draw:
        artists.append(ax.add_patch(Polygon(
            _finger_polygon(c, finger_length, offset), closed=True, facecolor=FINGER_COLOUR,
            edgecolor="black", lw=0.8, zorder=2)))
    if show_lines:
        span = np.array([c.position - 1.2 * finger_length * c.direction,
                         c.position + (np.hypot(*c.position) + 10) * c.direction])
        artists += ax.plot(span[:, 0], span[:, 1], ls="--", lw=0.8, color="black", zorder=3)
    if forces:
        artists.append(ax.add_patch(FancyArrowPatch(
            c.position - 0.8 * finger_length * c.direction, c.position, arrowstyle="-|>",
            mutation_scale=10, color=FORCE_COLOUR, zorder=4)))
    if labels:
        at = c.position - 1.35 * finger_length * c.direction
        artists.append(ax.annotate(str(i), at, ha="center", va="center", fontsize=SMALLEST_FONT,
                                   bbox={"boxstyle": "circle", "fc": "white", "lw": 0.6}))
    return artists


def _draw_origin(ax):
    """The point O where the lines of action meet, and its label."""
    return [*ax.plot([0], [0], "ko", ms=3, zorder=5),
            ax.annotate("O", (0, 0), xytext=(4, -12), textcoords="offset points")]


def _outline_points(outline) -> np.ndarray:
    if hasattr(outline, "boundary_points"):  # an outline of graspnb.model.outlines
        outline = outline.boundary_points()
    points = np.asarray(outline, dtype=float)
    if points.ndim != 2 or points.shape[1] != 2 or len(points) < 3 or not np.all(
            np.isfinite(points)):
        raise ValueError(f"outline must be 'local', a planar outline of "
                         f"graspnb.model.outlines or at least 3 finite points (k, 2) [mm], "
                         f"got shape {points.shape}")
    return points


def plot_limit_cases(grasps: dict, axes=None):
    """The paper's Fig. 4: one small drawing per case (``grasps`` maps a name to a Grasp).

    Four columns fit the book's column since the drawings carry only their names.
    """
    if axes is None:
        rows = (len(grasps) + 3) // 4
        _, axes = plt.subplots(rows, 4, figsize=figure_size(1.9 * rows), dpi=DPI)
    axes = np.atleast_1d(axes).ravel()
    for ax, (name, grasp) in zip(axes, grasps.items(), strict=False):
        plot_grasp(grasp, ax=ax, finger_length=14.0, show_lines=False, labels=False,
                   forces=False)
        ax.set_title(name, fontsize=12, style="italic")
        ax.set_axis_off()
    for ax in axes[len(grasps):]:
        ax.set_axis_off()
    return axes


def _arc(centre, radius, angle_from, angle_to, n=60):
    a = np.linspace(angle_from, angle_to, n)
    return centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a)


def plot_contact_frame(radius_finger: float = 3.0, radius_object: float = 2.0, ax=None):
    """The paper's Fig. 2: finger and object circles touching at O_i, the frame, u_A, u_B, w."""
    ax = _axes(ax)
    ca, cb = np.array([0.0, -radius_finger]), np.array([0.0, radius_object])
    ax.add_patch(Circle(ca, radius_finger, fc=FINGER_COLOUR, ec="black", alpha=0.6))
    ax.add_patch(Circle(cb, radius_object, fc=OBJECT_COLOUR, ec="black", alpha=0.9))
    for vec, name in (((1.6, 0), "$x_i$"), ((0, 1.6), "$y_i$")):
        ax.add_patch(FancyArrowPatch((0, 0), vec, arrowstyle="-|>", mutation_scale=10))
        ax.annotate(name, vec, xytext=(3, 3), textcoords="offset points")
    ax.annotate("$O_i$", (0, 0), xytext=(-20, -14), textcoords="offset points")
    ax.annotate("finger A\n$K_A = 1/R_A$", ca + np.array([0, -0.6]), ha="center")
    ax.annotate("object B\n$K_B = 1/R_B$", cb + np.array([0, 0.45 * radius_object]),
                ha="center")
    x, y = _arc(ca, radius_finger, math.pi / 2, math.pi / 2 - 0.35)
    ax.plot(x, y, color=OKABE_ITO["vermillion"], ls="-", lw=2.5)
    ax.annotate("$u_A$", (x[-1], y[-1]), xytext=(5, -6), textcoords="offset points")
    x, y = _arc(cb, radius_object, -math.pi / 2, -math.pi / 2 - 0.45)
    ax.plot(x, y, color=OKABE_ITO["blue"], lw=2.5, ls="--")
    ax.annotate("$u_B$", (x[-1], y[-1]), xytext=(-18, 2), textcoords="offset points")
    # Inside the finger, clear of the arcs and their labels.
    ax.annotate("$w$: overlap along $-y_i$", (0, 0), xytext=(0.0, -2.1), ha="center")
    ax.set_aspect("equal")
    # Both circles whole (the finger's reaches down to -2 radius_finger).
    ax.set_xlim(-max(radius_finger, radius_object) - 0.3, max(radius_finger, radius_object) + 1.5)
    ax.set_ylim(-2 * radius_finger - 0.3, 2 * radius_object + 0.6)
    ax.set_axis_off()
    return ax


def plot_slip_roll(radius_finger: float = 3.0, radius_object: float = 2.0, slip: float = 0.9,
                   roll: float = 0.45, axes=None):
    """The paper's Fig. 3: pure slip (left) and pure roll (right) of the object on the finger."""
    if axes is None:
        _, axes = figure(1, 2, height=3.0)
    ca = np.array([0.0, -radius_finger])
    moves = {"slip $\\Delta x_i$": (np.array([slip, 0.0]), 0.0),
             "roll $\\Delta\\theta_i$ about $O_i$": (np.zeros(2), roll)}
    for ax, (title, (shift, angle)) in zip(axes, moves.items(), strict=True):
        c, s = math.cos(angle), math.sin(angle)
        cb = shift + np.array([-s * radius_object, c * radius_object])
        ax.add_patch(Circle(ca, radius_finger, fc=FINGER_COLOUR, ec="black", alpha=0.6))
        ax.add_patch(Circle((0, radius_object), radius_object, fc="none", ec="black", ls=":"))
        ax.add_patch(Circle(cb, radius_object, fc=OBJECT_COLOUR, ec="black", alpha=0.9))
        e = (cb - ca) / np.linalg.norm(cb - ca)
        ax.plot(*np.c_[ca, cb], color="black", lw=0.8, ls="--")
        ax.plot(*(ca + radius_finger * e), "o", color=OKABE_ITO["vermillion"], ms=6,
                label="new contact point")
        marker = cb + radius_object * np.array([s, -c])  # the object's old contact point
        ax.plot(*marker, "x", color=OKABE_ITO["blue"], ms=8, mew=2,
                label="old contact point\n(on the object)")
        ax.set_title(title)
        ax.set_aspect("equal")
        ax.set_xlim(-3.5, 3.5)
        ax.set_ylim(-6.2, 4.5)
        ax.set_axis_off()
    axes[0].legend(loc="lower left", fontsize=SMALLEST_FONT, handletextpad=0.3,
                   borderaxespad=0.0)
    return axes


def _zigzag(start, end, turns: int = 5, width: float = 2.0) -> np.ndarray:
    """A spring drawn from ``start`` to ``end`` [mm], shape (m, 2)."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    axis = end - start
    side = np.array([-axis[1], axis[0]]) / np.linalg.norm(axis)
    s = np.linspace(0.0, 1.0, 2 * turns + 1)[1:-1]
    wiggle = width * np.where(np.arange(s.size) % 2 == 0, 1.0, -1.0)
    points = start + np.outer(s, axis) + np.outer(wiggle, side)
    return np.vstack([start, start + 0.1 * axis, points, end - 0.1 * axis, end])


def plot_spring_placement(grasp: Grasp, contact: int = 2, axes=None,
                          spring_length: float = 22.0):
    """The paper's Fig. 5: a finite stiffness at one contact, in the object or in the finger.

    Left, the spring sits in the object: a slider under the contact point is
    sprung along the object's normal and turns with the object. Right, it sits
    in the finger: the finger's tip slides along the finger's axis, which does
    not turn. The other contacts are drawn as they are (rigid in the paper's
    check).

    Parameters
    ----------
    grasp : Grasp
    contact : int
        Index (from 0) of the sprung contact; 2 is the paper's contact 3.
    axes : two Axes, optional
    spring_length : float  [mm]

    Returns
    -------
    numpy.ndarray of two Axes
    """
    if not (isinstance(contact, int) and 0 <= contact < len(grasp.contacts)):
        raise ValueError(f"contact must be an index in 0..{len(grasp.contacts) - 1}, "
                         f"got {contact!r}")
    if axes is None:
        _, axes = figure(1, 2, height=3.6)
    c = grasp.contacts[contact]
    p, n, t = c.position, c.direction, tangent(c.direction)
    L, w = spring_length, 0.18 * spring_length  # spring length and half width [mm]
    for ax, where in zip(axes, ("object", "finger"), strict=True):
        plot_grasp(grasp, ax=ax, show_lines=False, labels=False, forces=False,
                   fingers=[i != contact for i in range(len(grasp.contacts))])
        if where == "object":
            # A slider at the contact point, sprung along the normal in a groove that is
            # fixed to the object, so the spring turns with the object.
            depth = 0.3 * L
            block = np.array([p + w * t, p - w * t, p - w * t + depth * n, p + w * t + depth * n])
            spring = _zigzag(p + depth * n, p + (depth + L) * n, width=0.7 * w)
            for side in (-1.25 * w, 1.25 * w):
                groove = np.array([p + side * t, p + side * t + (depth + L) * n])
                ax.plot(*groove.T, color="black", ls="-", lw=1.2, zorder=6)
            ax.plot(*np.array([p + (depth + L) * n - 1.25 * w * t,
                               p + (depth + L) * n + 1.25 * w * t]).T,
                    color="black", ls="-", lw=1.2, zorder=6)
            ax.add_patch(Polygon(_finger_polygon(c, 14.0), closed=True, fc=FINGER_COLOUR,
                                 ec="black", lw=0.8, zorder=7))
        else:
            # The finger's tip slides along the finger's axis, which does not turn.
            tip_length = 0.3 * L
            block = np.array([p, p - tip_length * n + w * t, p - tip_length * n - w * t])
            spring = _zigzag(p - tip_length * n, p - (tip_length + L) * n, width=0.7 * w)
            base = p - (tip_length + L) * n
            body = np.array([base + 1.4 * w * t, base - 1.4 * w * t,
                             base - 1.4 * w * t - 0.5 * L * n, base + 1.4 * w * t - 0.5 * L * n])
            ax.add_patch(Polygon(body, closed=True, fc=FINGER_COLOUR, ec="black", lw=0.8,
                                 zorder=7))
        ax.add_patch(Polygon(block, closed=True, fc="white", ec="black", lw=0.9, zorder=7))
        ax.plot(*spring.T, color=OKABE_ITO["blue"], ls="-", lw=1.8, zorder=8)
        ax.set_title(f"spring in the {where}")
        ax.autoscale_view()
        ax.set_axis_off()
    return axes


def _concave_finger_polygon(c: Contact, length: float) -> np.ndarray:
    """A concave finger tip [mm]: a cradle whose centre lies on the object's side."""
    p, n, t = c.position, c.direction, tangent(c.direction)
    radius = -radius_of(c.finger_curvature)
    half = min(0.45 * length, 0.95 * radius)
    reach = math.asin(half / radius)
    centre = p + radius * n
    arc = [centre - radius * (math.cos(a) * n) + radius * math.sin(a) * t
           for a in np.linspace(-reach, reach, 25)]
    depth = 0.6 * length
    return np.array([*arc, arc[-1] - depth * n, arc[0] - depth * n])


def plot_grasp_mode(grasp: Grasp, stability, ax=None, mode_scale: float | None = None,
                    finger_length: float | None = None, outline=None):
    """The grasp with its tips (pointed, rounded, flat or concave) and its least stable motion.

    The object's outline is drawn again, dashed, moved along the least stable
    motion (``stability.modes[:, 0]``, scaled so that its farthest point moves
    ``mode_scale`` mm), and the point it turns about is marked when the motion
    turns the object.

    Parameters
    ----------
    grasp : Grasp
    stability : Stability
        Its verdict (:func:`graspnb.assess_stability`).
    mode_scale : float, optional  [mm]
        Default: 0.2 times the RMS distance of the contacts from their centroid.
    finger_length : float, optional  [mm]
        Drawn size of the fingers; default 0.35 times that distance.
    outline : array_like or 'local', optional
        As in :func:`plot_grasp`.
    """
    ax = _axes(ax)
    _, length = grasp.as_array().reference()
    size = float(length[0])
    finger_length = 0.35 * size if finger_length is None else float(finger_length)
    mode_scale = 0.2 * size if mode_scale is None else float(mode_scale)
    if not (finger_length > 0 and mode_scale > 0):
        raise ValueError("finger_length and mode_scale must be > 0 [mm]")
    concave = [c.finger_curvature < 0 for c in grasp.contacts]
    plot_grasp(grasp, ax=ax, finger_length=finger_length, show_lines=True, labels=True,
               fingers=[not bent for bent in concave], outline=outline)
    for c, bent in zip(grasp.contacts, concave, strict=True):
        if bent:
            ax.add_patch(Polygon(_concave_finger_polygon(c, finger_length), closed=True,
                                 facecolor=FINGER_COLOUR, edgecolor="black", lw=0.8, zorder=2))
    if stability.dof:
        mode = np.asarray(stability.modes[:, 0], dtype=float)
        local = isinstance(outline, str) and outline == "local"
        pieces = (local_surfaces(grasp, 0.9 * finger_length) if local else
                  [object_outline(grasp) if outline is None else _outline_points(outline)])
        drawn = np.concatenate(pieces)
        moved = mode[:2] + mode[2] * np.c_[-drawn[:, 1], drawn[:, 0]]
        reach = float(np.max(np.hypot(moved[:, 0], moved[:, 1])))
        scale = mode_scale / reach if reach > 0 else 0.0
        for k, piece in enumerate(pieces):
            label = "least stable motion (scaled)" if k == 0 else None
            if local:
                ax.plot(*_moved(piece, scale * mode).T, color=MODE_COLOUR, lw=1.8, ls="--",
                        zorder=6, label=label)
            else:
                ax.add_patch(Polygon(_moved(piece, scale * mode), closed=True, fill=False,
                                     ec=MODE_COLOUR, lw=1.8, ls="--", zorder=6, label=label))
        outline_points = drawn
        if abs(mode[2]) * size > 1e-6 * np.hypot(mode[0], mode[1]):
            pivot = np.array([-mode[1], mode[0]]) / mode[2]  # where dx, dy vanish
            if np.hypot(*pivot) < 6 * size + np.max(np.abs(outline_points)):
                ax.plot(*pivot, marker="X", ms=9, color=MODE_COLOUR, mec="black", ls="none",
                        zorder=7, label="it turns about")
        # Below the x label whatever the axes' height: an offset in points, not in axes units.
        below = offset_copy(ax.transAxes, fig=ax.figure, y=-42.0, units="points")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, 0.0), bbox_transform=below, ncol=2,
                  frameon=False, fontsize=SMALLEST_FONT, borderaxespad=0.2)
    good = stability.stable
    ax.set_title(f"{stability.status}: margin {stability.margin:.3g} N/mm",
                 color=STABLE_COLOUR if good else UNSTABLE_COLOUR)
    # Keep the fingers' numbers (drawn beyond the fingers) inside the view.
    ax.update_datalim([c.position - 1.6 * finger_length * c.direction for c in grasp.contacts])
    ax.autoscale_view()
    return ax


def _inflated(vertices: np.ndarray, radius: float, n: int = 24) -> np.ndarray:
    """Outline of a convex polygon (or point, or segment) inflated by ``radius``."""
    if radius <= 0:
        return convex_hull(vertices) if len(vertices) >= 3 else vertices
    angles = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    ring = radius * np.c_[np.cos(angles), np.sin(angles)]
    return convex_hull((vertices[:, None, :] + ring[None]).reshape(-1, 2))


def plot_collision_scene(model, ax=None, pose=(0.0, 0.0, 0.0), show_contacts: bool = True):
    """Draw a collision model: its object and fingers.

    The model is a ``graspnb.dynamics.collision.CollisionModel``.

    The object is drawn as pymunk sees it, one convex part at a time (a part's
    radius rounds it), at ``pose``; the fingers at rest.

    Parameters
    ----------
    model : ``graspnb.dynamics.collision.CollisionModel``
    ax : matplotlib Axes, optional
    pose : (float, float, float)
        ``(x [mm], y [mm], theta [rad])`` of the object's frame.
    show_contacts : bool
        Mark the contact points of the grasp.

    Returns
    -------
    matplotlib Axes
    """
    ax = _axes(ax)
    for part in model.object_parts:
        outline = _moved(_inflated(part.vertices, part.radius), pose)
        ax.add_patch(Polygon(outline, closed=True, fc=OBJECT_COLOUR, ec="black", lw=0.7,
                             zorder=2))
    for finger in model.fingers:
        if finger.kind == "segment":
            ax.plot(*finger.points.T, color="black", lw=2.5, solid_capstyle="butt", zorder=3)
        elif finger.kind == "circle":
            ax.add_patch(Circle(finger.points[0], finger.radius, fc=FINGER_COLOUR, ec="black",
                                lw=0.7, zorder=3))
        else:
            ax.add_patch(Polygon(finger.points, closed=True, fc=FINGER_COLOUR, ec="black",
                                 lw=0.7, zorder=3))
    if show_contacts:
        points = np.array([c.position for c in model.grasp.contacts])
        ax.plot(*points.T, ls="none", marker="o", ms=3.5, color=FORCE_COLOUR, zorder=4,
                label="contact points")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    return ax


def plot_sampled_grasp(vertices, position, direction, pointed, ax=None, meet=None,
                       finger: float = 8.0):
    """One sampled grasp: its polygon, tips (triangles on faces, bars at vertices),
    force arrows and dashed lines of action, and the meeting point if given.

    Parameters
    ----------
    vertices : array_like, shape (V, 2)  [mm]
    position, direction : array_like, shape (n, 2)
    pointed : array_like of bool, shape (n,)
    meet : array_like, shape (2,), optional  [mm]
    finger : float  [mm]
        Drawn size of a finger.
    """
    ax = _axes(ax)
    vertices = np.asarray(vertices, dtype=float)
    ax.add_patch(Polygon(vertices, closed=True, fc=OBJECT_COLOUR, ec="black", lw=0.8,
                         zorder=1))
    span = np.ptp(vertices, axis=0).max()
    for p, n, tip in zip(np.asarray(position, float), np.asarray(direction, float),
                         np.asarray(pointed, bool), strict=True):
        t = tangent(n)
        if tip:
            shape = np.array([p, p - finger * n + 0.35 * finger * t,
                              p - finger * n - 0.35 * finger * t])
        else:
            back = p - 0.25 * finger * n
            shape = np.array([p + 0.6 * finger * t, p - 0.6 * finger * t,
                              back - 0.6 * finger * t, back + 0.6 * finger * t])
        ax.add_patch(Polygon(shape, closed=True, fc=FINGER_COLOUR, ec="black", lw=0.6,
                             zorder=3))
        ax.plot(*np.array([p - 2 * span * n, p + 2 * span * n]).T, color=FORCE_COLOUR,
                ls="--", lw=0.7, zorder=2)
        ax.add_patch(FancyArrowPatch(p, p + 0.9 * finger * n, arrowstyle="-|>",
                                     mutation_scale=8, color=FORCE_COLOUR, lw=1.0, zorder=4))
    if meet is not None and np.all(np.isfinite(meet)):
        ax.plot(*meet, marker="o", ms=5, mfc="white", mec="black", zorder=5)
    ax.set_aspect("equal")
    pad = 0.45 * span
    low, high = vertices.min(axis=0) - pad, vertices.max(axis=0) + pad
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_xticks([])
    ax.set_yticks([])
    return ax
