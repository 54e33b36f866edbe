"""The book's one plotting module.

Every helper takes ``ax=None`` (a new figure when None), draws, and returns
the Axes; none calls ``plt.show()``. Wrap calls in :func:`style` for the
book's look; nothing here changes matplotlib's global state on import.
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from importlib import resources

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle, FancyArrowPatch, Polygon

from .grasp import Contact, Grasp

STABLE_COLOUR = "#2ca02c"
UNSTABLE_COLOUR = "#d62728"
FINGER_COLOUR = "#7f7f7f"
OBJECT_COLOUR = "#c6dbef"


@contextmanager
def style():
    """Context manager with the book's matplotlib style (``graspnb.mplstyle``)."""
    with resources.as_file(resources.files("graspnb") / "graspnb.mplstyle") as path:
        with plt.style.context(str(path)):
            try:
                yield
            finally:
                interactive = matplotlib.is_interactive()
    # The context restores every rcParam, "interactive" too; the inline backend
    # turns it on with the first figure, and turning it back off would stop
    # later figures from being shown.
    matplotlib.interactive(interactive)


def _axes(ax, **subplot_kw):
    if ax is None:
        _, ax = plt.subplots(subplot_kw=subplot_kw)
    return ax


def _tangent(n):
    return np.array([n[1], -n[0]])


def _is_pointed(contact: Contact) -> bool:
    return math.isinf(contact.finger_curvature)


def object_outline(grasp: Grasp, size: float = 12.0) -> np.ndarray:
    """A convex polygon [mm] that fits the contacts: a face under each pointed
    tip, a vertex against each flat finger. Drawing aid only; shape (m, 2)."""
    points = []
    for c in grasp.contacts:
        p, n, t = c.position, c.direction, _tangent(c.direction)
        if _is_pointed(c) or c.object_curvature == 0:
            points += [p + size * t, p - size * t, p + size * t + 0.3 * size * n,
                       p - size * t + 0.3 * size * n]
        else:
            points += [p, p + size * (n + 0.9 * t), p + size * (n - 0.9 * t)]
    return _convex_hull(np.array(points))


def _turn(a, b, c) -> float:
    """z of (b - a) x (c - a): positive for a left turn."""
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def _convex_hull(points: np.ndarray) -> np.ndarray:
    pts = sorted(map(tuple, np.round(points, 9)))

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and _turn(out[-2], out[-1], p) <= 0:
                out.pop()
            out.append(p)
        return out[:-1]

    return np.array(half(pts) + half(pts[::-1]))


def _finger_polygon(c: Contact, length: float) -> np.ndarray:
    p, n, t = c.position, c.direction, _tangent(c.direction)
    if _is_pointed(c):
        return np.array([p, p - length * n + 0.25 * length * t, p - length * n - 0.25 * length * t])
    half = 0.45 * length
    return np.array([p + half * t, p - half * t, p - half * t - 0.5 * length * n,
                     p + half * t - 0.5 * length * n])


def _moved(points, pose):
    x, y, theta = pose
    c, s = math.cos(theta), math.sin(theta)
    return points @ np.array([[c, s], [-s, c]]) + np.array([x, y])


def plot_grasp(grasp: Grasp, ax=None, finger_length: float = 14.0, show_lines: bool = True,
               labels: bool = True, pose=(0.0, 0.0, 0.0)):
    """Draw a grasp: object, fingers (pointed or flat), lines of action and frame O.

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
        Object pose to draw, about its rest pose (fingers stay put).
    """
    ax = _axes(ax)
    ax.add_patch(Polygon(_moved(object_outline(grasp), pose), closed=True,
                         facecolor=OBJECT_COLOUR, edgecolor="black", lw=1.0, zorder=1))
    for i, c in enumerate(grasp.contacts, start=1):
        ax.add_patch(Polygon(_finger_polygon(c, finger_length), closed=True,
                             facecolor=FINGER_COLOUR, edgecolor="black", lw=0.8, zorder=2))
        if show_lines:
            span = np.array([c.position - 1.2 * finger_length * c.direction,
                             c.position + (np.hypot(*c.position) + 10) * c.direction])
            ax.plot(span[:, 0], span[:, 1], ls="--", lw=0.8, color="black", zorder=3)
        ax.add_patch(FancyArrowPatch(c.position - 0.8 * finger_length * c.direction, c.position,
                                     arrowstyle="-|>", mutation_scale=10, color="#d62728",
                                     zorder=4))
        if labels:
            at = c.position - 1.35 * finger_length * c.direction
            ax.annotate(str(i), at, ha="center", va="center", fontsize=9,
                        bbox={"boxstyle": "circle", "fc": "white", "lw": 0.6})
    if labels:
        ax.plot([0], [0], "ko", ms=3, zorder=5)
        ax.annotate("O", (0, 0), xytext=(4, -10), textcoords="offset points")
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.autoscale_view()
    return ax


def plot_limit_cases(grasps: dict, axes=None):
    """Fig. 4: one small drawing per case; ``grasps`` maps a case name to a Grasp."""
    if axes is None:
        _, axes = plt.subplots(2, (len(grasps) + 1) // 2, figsize=(10, 5))
    axes = np.atleast_1d(axes).ravel()
    for ax, (name, grasp) in zip(axes, grasps.items(), strict=False):
        plot_grasp(grasp, ax=ax, finger_length=14.0, show_lines=False, labels=False)
        ax.set_title(name)
        ax.set_axis_off()
    return axes


def _arc(centre, radius, angle_from, angle_to, n=60):
    a = np.linspace(angle_from, angle_to, n)
    return centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a)


def plot_contact_frame(radius_finger: float = 3.0, radius_object: float = 2.0, ax=None):
    """Fig. 2: finger and object circles touching at O_i, the local frame and u_A, u_B, w."""
    ax = _axes(ax)
    ca, cb = np.array([0.0, -radius_finger]), np.array([0.0, radius_object])
    ax.add_patch(Circle(ca, radius_finger, fc=FINGER_COLOUR, ec="black", alpha=0.6))
    ax.add_patch(Circle(cb, radius_object, fc=OBJECT_COLOUR, ec="black", alpha=0.9))
    for vec, name in (((1.6, 0), "$x_i$"), ((0, 1.6), "$y_i$")):
        ax.add_patch(FancyArrowPatch((0, 0), vec, arrowstyle="-|>", mutation_scale=10))
        ax.annotate(name, vec, xytext=(3, 3), textcoords="offset points")
    ax.annotate("$O_i$", (0, 0), xytext=(-18, -12), textcoords="offset points")
    ax.annotate("finger A, $K_A = 1/R_A$", ca, ha="center")
    ax.annotate("object B, $K_B = 1/R_B$", cb, ha="center")
    x, y = _arc(ca, radius_finger, math.pi / 2, math.pi / 2 - 0.35)
    ax.plot(x, y, color="#d62728", lw=2.5)
    ax.annotate("$u_A$", (x[-1], y[-1]), xytext=(4, 0), textcoords="offset points")
    x, y = _arc(cb, radius_object, -math.pi / 2, -math.pi / 2 - 0.45)
    ax.plot(x, y, color="#1f77b4", lw=2.5)
    ax.annotate("$u_B$", (x[-1], y[-1]), xytext=(-16, 2), textcoords="offset points")
    ax.annotate("$w$: overlap along $-y_i$", (0, 0), xytext=(0.35, -0.8))
    ax.set_aspect("equal")
    ax.set_xlim(-4, 4)
    ax.set_ylim(-4.5, 4.5)
    ax.set_axis_off()
    return ax


def plot_slip_roll(radius_finger: float = 3.0, radius_object: float = 2.0, slip: float = 0.9,
                   roll: float = 0.45, axes=None):
    """Fig. 3: pure slip (left) and pure roll (right) of the object on the finger."""
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(9, 4))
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
        ax.plot(*(ca + radius_finger * e), "o", color="#d62728", ms=5, label="new contact")
        marker = cb + radius_object * np.array([s, -c])  # the object's old contact point
        ax.plot(*marker, "x", color="#1f77b4", ms=7, label="material point at old contact")
        ax.set_title(title)
        ax.set_aspect("equal")
        ax.set_xlim(-3.5, 3.5)
        ax.set_ylim(-4, 4.5)
        ax.set_axis_off()
    axes[0].legend(loc="lower left", fontsize=8)
    return axes


def plot_stability_regions(thresholds, r_range=(-100.0, 100.0), ax=None):
    """Stable (green) and unstable (red) ranges of r for several cases.

    Parameters
    ----------
    thresholds : sequence of (label, relation, r_star)
        Stable for ``r relation r_star``; ``relation`` is '>' or '<'.
    r_range : (float, float)  [mm]
    """
    ax = _axes(ax)
    lo, hi = r_range
    for row, (_label, relation, r_star) in enumerate(thresholds):
        stable = (r_star, hi) if relation == ">" else (lo, r_star)
        unstable = (lo, r_star) if relation == ">" else (r_star, hi)
        for (a, b), colour in ((stable, STABLE_COLOUR), (unstable, UNSTABLE_COLOUR)):
            ax.barh(row, b - a, left=a, height=0.6, color=colour, alpha=0.8)
        ax.plot([r_star, r_star], [row - 0.35, row + 0.35], color="black", lw=1)
    ax.set_yticks(range(len(thresholds)), [t[0] for t in thresholds])
    ax.invert_yaxis()
    ax.set_xlim(lo, hi)
    ax.set_xlabel("r [mm]")
    ax.grid(axis="y", visible=False)
    return ax


def plot_margin(r, margin, ax=None, label=None, r_star=None):
    """Smallest eigenvalue of the (reduced) stiffness against r, with r* marked."""
    ax = _axes(ax)
    (line,) = ax.plot(r, margin, label=label)
    if r_star is not None:
        ax.axvline(r_star, color=line.get_color(), ls=":", lw=1)
    ax.axhline(0.0, color="black", lw=0.8)
    ax.set_xlabel("r [mm]")
    ax.set_ylabel("smallest eigenvalue of K")
    return ax


def plot_threshold_shift(ratio, shift, ax=None, label=None, **line_kw):
    """Shift of r* from its rigid value [mm] against F_n0 / k_n [mm], log-log."""
    ax = _axes(ax)
    ax.loglog(ratio, np.abs(shift), label=label, **line_kw)
    ax.set_xlabel("$F_{n0}/k_n$ [mm]")
    ax.set_ylabel("$|r^* - r^*_{rigid}|$ [mm]")
    return ax


def plot_time_response(time_ms, rotation, ax=None, label=None, **line_kw):
    """Rotation of the object [rad] against time [ms] after a kick."""
    ax = _axes(ax)
    ax.plot(time_ms, rotation, label=label, **line_kw)
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("$\\theta$ [rad]")
    return ax


def grasp_animation_gif(grasp: Grasp, poses, frames: int = 30, size: float = 3.0,
                        dpi: int = 60, frame_ms: int = 80) -> bytes:
    """An animated GIF of the object moving through ``poses`` (no file is written).

    Parameters
    ----------
    grasp : Grasp
    poses : array_like, shape (n, 3)
        ``(x [mm], y [mm], theta [rad])`` over time; ``frames`` of them are drawn.
    size : float  [inch]
    dpi : int
    frame_ms : int
        Display time of a frame.

    Returns
    -------
    bytes
        The GIF, for ``IPython.display`` or a data URI.
    """
    import io

    from PIL import Image

    poses = np.asarray(poses, dtype=float)
    if poses.ndim != 2 or poses.shape[1] != 3 or len(poses) < 2:
        raise ValueError("poses must have shape (n, 3) with n >= 2")
    picks = np.linspace(0, len(poses) - 1, frames).round().astype(int)
    images = []
    fig, ax = plt.subplots(figsize=(size, size), dpi=dpi)
    try:
        for i in picks:
            ax.clear()
            plot_grasp(grasp, ax=ax, show_lines=False, labels=False, pose=poses[i])
            ax.set_xlim(-45, 45)
            ax.set_ylim(-35, 85)
            ax.set_axis_off()
            fig.canvas.draw()
            rgba = np.asarray(fig.canvas.buffer_rgba())
            frame = Image.fromarray(rgba).convert("RGB")
            images.append(frame.convert("P", palette=Image.Palette.ADAPTIVE, colors=32))
    finally:
        plt.close(fig)
    out = io.BytesIO()
    images[0].save(out, format="GIF", save_all=True, append_images=images[1:],
                   duration=frame_ms, loop=0, optimize=True)
    return out.getvalue()
