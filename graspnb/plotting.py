"""The book's one plotting module.

Every ``plot_*`` helper takes ``ax=None`` (a new figure when None), draws, and
returns the Axes; none calls ``plt.show()``. Wrap calls in :func:`style` for
the book's look; nothing here changes matplotlib's global state on import.

Sizes are chosen for the page, not per notebook: :func:`figure` makes
figures :data:`COLUMN_WIDTH` wide (panels side by side only when they carry
little text, otherwise stacked), and :func:`png` renders one with the
smallest font size it holds recorded in the image, so that the book's tests
can check the size text is shown at. The palette is Okabe and Ito's, safe for
colour-blind readers, and stable/unstable always has a second cue (hatching,
markers or a written label).

Two interactive figures work in the static HTML without a kernel: their
frames are rendered here, in the notebook, and a few lines of JavaScript
switch between them (:func:`stability_explorer`, :func:`grasp_animation`).
"""

from __future__ import annotations

import base64
import hashlib
import html
import io
import json
import math
from contextlib import contextmanager
from dataclasses import dataclass
from importlib import resources

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle, FancyArrowPatch, Polygon
from matplotlib.text import Text

from .model.grasp import Contact, Grasp

#: Okabe and Ito's colour-blind-safe palette.
OKABE_ITO = {"black": "#000000", "orange": "#e69f00", "sky blue": "#56b4e9",
             "bluish green": "#009e73", "yellow": "#f0e442", "blue": "#0072b2",
             "vermillion": "#d55e00", "reddish purple": "#cc79a7"}
STABLE_COLOUR = OKABE_ITO["blue"]
UNSTABLE_COLOUR = OKABE_ITO["vermillion"]
#: The second cue for unstable: a hatch on every unstable area.
UNSTABLE_HATCH = "////"
FINGER_COLOUR = "#9a9a9a"
OBJECT_COLOUR = "#cfe3f3"
FORCE_COLOUR = OKABE_ITO["vermillion"]
MODE_COLOUR = OKABE_ITO["reddish purple"]

#: Width of a book figure [inch]. At :data:`DPI` it is 500 px: shown at its
#: natural size in the 1280 px layout (column about 690 px) and shrunk to about
#: 370 px on a 400 px phone, where 9.5 pt text is still 9.7 CSS px.
COLUMN_WIDTH = 5.0
#: Resolution of the book's figures [dots per inch].
DPI = 100
#: Smallest font size any book figure uses [pt].
SMALLEST_FONT = 9.5
#: Key of the PNG text chunk that records a figure's smallest font size [pt].
FONT_KEY = "graspnb:smallest-font-pt"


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


def figure_size(height: float, width: float = COLUMN_WIDTH) -> tuple[float, float]:
    """``(width, height)`` [inch] of a book figure; ``width`` at most the column."""
    if not 0 < width <= COLUMN_WIDTH:
        raise ValueError(f"width must be in (0, {COLUMN_WIDTH}] inch, got {width!r}")
    if not 0 < height <= 3 * COLUMN_WIDTH:
        raise ValueError(f"height must be in (0, {3 * COLUMN_WIDTH}] inch, got {height!r}")
    return (float(width), float(height))


def figure(nrows: int = 1, ncols: int = 1, height: float | None = None,
           width: float = COLUMN_WIDTH, **subplots_kw):
    """A figure sized for the book's column, and its Axes (``plt.subplots``).

    Parameters
    ----------
    nrows, ncols : int
        Panels. More than two side by side make text too small on a phone:
        stack them instead (``ncols`` at most 2).
    height : float, optional  [inch]
        Default: 3.4 per row.
    width : float  [inch]
        At most :data:`COLUMN_WIDTH`.

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : Axes or numpy.ndarray of Axes
    """
    if not (isinstance(nrows, int) and nrows >= 1):
        raise ValueError(f"nrows must be a positive int, got {nrows!r}")
    if not (isinstance(ncols, int) and 1 <= ncols <= 2):
        raise ValueError(f"ncols must be 1 or 2 (stack more panels), got {ncols!r}")
    size = figure_size(3.4 * nrows if height is None else height, width)
    return plt.subplots(nrows, ncols, figsize=size, dpi=DPI, **subplots_kw)


def smallest_font_size(fig) -> float:
    """Smallest size [pt] of the text that ``fig`` draws (it is drawn first).

    Tick labels are only set when a figure is drawn, and those outside the
    view limits are kept but not drawn, so both are handled here.
    """
    fig.canvas.draw()
    hidden = set()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            tol = 1e-9 * max(1.0, abs(hi - lo))
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                if not lo - tol <= tick.get_loc() <= hi + tol:
                    hidden.update((id(tick.label1), id(tick.label2)))
    sizes = [t.get_fontsize() for t in fig.findobj(Text)
             if t.get_visible() and t.get_text().strip() and id(t) not in hidden]
    if not sizes:
        raise ValueError("the figure holds no visible text")
    return float(min(sizes))


def _png_bytes(fig, dpi: int, quantize: bool = False) -> bytes:
    out = io.BytesIO()
    with style():
        smallest = smallest_font_size(fig)
        fig.savefig(out, format="png", dpi=dpi, bbox_inches="tight", pad_inches=0.05,
                    metadata={FONT_KEY: f"{smallest:g}", "graspnb:dpi": str(dpi)})
    data = out.getvalue()
    if quantize:
        data = _quantized(data)
    return data


def _quantized(data: bytes) -> bytes:
    """A palette PNG (much smaller for line art), keeping the text chunks."""
    from PIL import Image, PngImagePlugin

    image = Image.open(io.BytesIO(data))
    info = PngImagePlugin.PngInfo()
    for key, value in image.text.items():
        info.add_text(key, value)
    small = image.convert("RGB").quantize(colors=48, method=Image.Quantize.MEDIANCUT)
    out = io.BytesIO()
    small.save(out, format="PNG", optimize=True, pnginfo=info, dpi=(DPI, DPI))
    return out.getvalue()


@dataclass(frozen=True)
class FigurePNG:
    """A rendered figure: shows as an image in a notebook and in the book.

    Attributes
    ----------
    data : bytes
        The PNG; its text chunk :data:`FONT_KEY` holds the smallest font size.
    smallest_font : float  [pt]
    dpi : int
    """

    data: bytes
    smallest_font: float
    dpi: int

    def _repr_png_(self):
        return self.data

    @property
    def size(self) -> tuple[int, int]:
        """``(width, height)`` [px] of the image."""
        return _png_size(self.data)


def _png_size(data: bytes) -> tuple[int, int]:
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def png_text(data: bytes) -> dict:
    """The text chunks (``tEXt``) of a PNG, as a dict; for checks of rendered figures."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("data is not a PNG")
    chunks, at = {}, 8
    while at + 8 <= len(data):
        length = int.from_bytes(data[at:at + 4], "big")
        kind = data[at + 4:at + 8]
        body = data[at + 8:at + 8 + length]
        if kind == b"tEXt":
            key, _, value = body.partition(b"\0")
            chunks[key.decode("latin-1")] = value.decode("latin-1")
        if kind == b"IEND":
            break
        at += 12 + length
    return chunks


def png(fig, dpi: int = DPI) -> FigurePNG:
    """Render ``fig`` for the book and close it.

    The notebook shows the returned object as its cell's output (a caption in
    the cell's metadata makes it a numbered figure). The PNG records the
    figure's smallest font size, so that a test can check how large the text
    is shown on a page.
    """
    try:
        data = _png_bytes(fig, dpi)
        return FigurePNG(data, float(png_text(data)[FONT_KEY]), dpi)
    finally:
        plt.close(fig)


def _axes(ax, **subplot_kw):
    if ax is None:
        _, ax = figure(subplot_kw=subplot_kw)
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


def local_surfaces(grasp: Grasp, size: float = 12.0) -> list:
    """The object's surface near each contact only, as polylines [mm] (no invented outline).

    A flat face is a segment along the tangent, a vertex a wedge opening into the
    object, a convex or concave surface an arc of its radius; each spans about
    ``size`` mm. The object lies on the side the finger pushes towards.
    """
    pieces = []
    for c in grasp.contacts:
        p, n, t = c.position, c.direction, _tangent(c.direction)
        kb = c.object_curvature
        if kb == 0:
            pieces.append(np.array([p - 0.5 * size * t, p + 0.5 * size * t]))
        elif math.isinf(kb):
            pieces.append(np.array([p + 0.5 * size * (n * 0.6 + t * 0.8), p,
                                    p + 0.5 * size * (n * 0.6 - t * 0.8)]))
        else:
            radius = 1.0 / kb  # negative: concave, the centre lies outside the object
            centre = p + radius * n
            half = min(0.5 * size / abs(radius), math.pi / 2)
            angles = np.linspace(-half, half, 41)
            start = -n if radius > 0 else n
            points = [centre + abs(radius) * (math.cos(a) * start + math.sin(a) * t)
                      for a in angles]
            pieces.append(np.array(points))
    return pieces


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


def _finger_polygon(c: Contact, length: float, offset: float = 0.0) -> np.ndarray:
    """Finger outline [mm]; ``offset`` moves it along its pushing direction."""
    p, n, t = c.position + offset * c.direction, c.direction, _tangent(c.direction)
    if _is_pointed(c):
        return np.array([p, p - length * n + 0.25 * length * t, p - length * n - 0.25 * length * t])
    if c.finger_curvature > 0:  # a rounded tip: a half disc on a shank
        radius = min(1.0 / c.finger_curvature, 0.45 * length)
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
        if draw:
            ax.add_patch(Polygon(_finger_polygon(c, finger_length, offset), closed=True,
                                 facecolor=FINGER_COLOUR, edgecolor="black", lw=0.8, zorder=2))
        if show_lines:
            span = np.array([c.position - 1.2 * finger_length * c.direction,
                             c.position + (np.hypot(*c.position) + 10) * c.direction])
            ax.plot(span[:, 0], span[:, 1], ls="--", lw=0.8, color="black", zorder=3)
        if forces:
            ax.add_patch(FancyArrowPatch(c.position - 0.8 * finger_length * c.direction,
                                         c.position, arrowstyle="-|>", mutation_scale=10,
                                         color=FORCE_COLOUR, zorder=4))
        if labels:
            at = c.position - 1.35 * finger_length * c.direction
            ax.annotate(str(i), at, ha="center", va="center", fontsize=SMALLEST_FONT,
                        bbox={"boxstyle": "circle", "fc": "white", "lw": 0.6})
    if labels:
        ax.plot([0], [0], "ko", ms=3, zorder=5)
        ax.annotate("O", (0, 0), xytext=(4, -12), textcoords="offset points")
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.autoscale_view()
    return ax


def _outline_points(outline) -> np.ndarray:
    points = np.asarray(outline, dtype=float)
    if points.ndim != 2 or points.shape[1] != 2 or len(points) < 3 or not np.all(
            np.isfinite(points)):
        raise ValueError(f"outline must be 'local' or at least 3 finite points (k, 2) [mm], "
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
        ax.set_title(name, fontsize=11, style="italic")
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
    ax.annotate("object B\n$K_B = 1/R_B$", cb + np.array([0, 0.1]), ha="center")
    x, y = _arc(ca, radius_finger, math.pi / 2, math.pi / 2 - 0.35)
    ax.plot(x, y, color=OKABE_ITO["vermillion"], ls="-", lw=2.5)
    ax.annotate("$u_A$", (x[-1], y[-1]), xytext=(4, -2), textcoords="offset points")
    x, y = _arc(cb, radius_object, -math.pi / 2, -math.pi / 2 - 0.45)
    ax.plot(x, y, color=OKABE_ITO["blue"], lw=2.5, ls="--")
    ax.annotate("$u_B$", (x[-1], y[-1]), xytext=(-18, 2), textcoords="offset points")
    ax.annotate("$w$: overlap along $-y_i$", (0, 0), xytext=(0.4, -0.9))
    ax.set_aspect("equal")
    ax.set_xlim(-4, 4.5)
    ax.set_ylim(-4.5, 4.6)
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
    p, n, t = c.position, c.direction, _tangent(c.direction)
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


def _regions(thresholds, r_range):
    lo, hi = r_range
    for row, (label, relation, r_star) in enumerate(thresholds):
        if relation not in (">", "<"):
            raise ValueError(f"relation must be '>' or '<', got {relation!r} for {label!r}")
        stable = (r_star, hi) if relation == ">" else (lo, r_star)
        unstable = (lo, r_star) if relation == ">" else (r_star, hi)
        yield row, label, r_star, stable, unstable


def plot_stability_regions(thresholds, r_range=(-100.0, 100.0), ax=None, legend: bool = True):
    """Stable (solid blue) and unstable (hatched vermillion) ranges of r for several cases.

    Parameters
    ----------
    thresholds : sequence of (label, relation, r_star)
        Stable for ``r relation r_star``; ``relation`` is '>' or '<'; r_star [mm].
    r_range : (float, float)  [mm]
    legend : bool
        Say which is which above the bars.
    """
    ax = _axes(ax)
    lo, hi = r_range
    for row, _label, r_star, stable, unstable in _regions(thresholds, r_range):
        ax.barh(row, stable[1] - stable[0], left=stable[0], height=0.6, color=STABLE_COLOUR,
                label="stable" if row == 0 else None)
        ax.barh(row, unstable[1] - unstable[0], left=unstable[0], height=0.6, facecolor="white",
                edgecolor=UNSTABLE_COLOUR, hatch=UNSTABLE_HATCH, lw=0.8,
                label="unstable" if row == 0 else None)
        ax.plot([r_star, r_star], [row - 0.38, row + 0.38], color="black", ls="-", lw=1.2)
    ax.set_yticks(range(len(thresholds)), [t[0] for t in thresholds])
    ax.invert_yaxis()
    ax.set_xlim(lo, hi)
    ax.set_xlabel("$r$ [mm]")
    ax.grid(axis="y", visible=False)
    if legend:
        ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2, frameon=False,
                  borderaxespad=0.2)
    return ax


#: Line styles and markers that keep overlapping series apart without colour.
SERIES_STYLES = (("-", "o"), ("--", "s"), (":", "^"), ("-.", "D"), ("-", "v"), ("--", "P"),
                 (":", "X"), ("-.", "*"))


def series_style(i: int) -> dict:
    """Colour, line style and marker of series ``i`` (Okabe-Ito order)."""
    colours = [OKABE_ITO[k] for k in ("blue", "vermillion", "bluish green", "orange",
                                      "reddish purple", "sky blue", "black", "yellow")]
    ls, marker = SERIES_STYLES[i % len(SERIES_STYLES)]
    return {"color": colours[i % len(colours)], "ls": ls, "marker": marker}


def plot_margin(r, margin, ax=None, label=None, r_star=None,
                ylabel="stability margin [N/mm]", **line_kw):
    """A stability margin against r [mm], with r* marked and the unstable side hatched."""
    ax = _axes(ax)
    r, margin = np.asarray(r, float), np.asarray(margin, float)
    kw = {"markevery": max(1, r.size // 8), "ms": 5, "mfc": "white"} | line_kw
    (line,) = ax.plot(r, margin, label=label, **kw)
    if r_star is not None:
        ax.axvline(r_star, color=line.get_color(), ls=":", lw=1)
    ax.axhline(0.0, color="black", lw=0.8)
    ax.set_xlabel("$r$ [mm]")
    ax.set_ylabel(ylabel)
    return ax


def plot_threshold_shift(ratio, shift, ax=None, label=None, **line_kw):
    """Shift of r* from its rigid value [mm] against F_n0 / k_n [mm], log-log."""
    ax = _axes(ax)
    kw = {"ms": 5, "mfc": "white"} | line_kw
    ax.loglog(ratio, np.abs(shift), label=label, **kw)
    ax.set_xlabel("$F_{n0}/k_n$ [mm]")
    ax.set_ylabel("$|r^* - r^*_\\mathrm{rigid}|$ [mm]")
    return ax


def plot_time_response(time_ms, rotation, ax=None, label=None, **line_kw):
    """Rotation of the object [rad] against time [ms] after a kick."""
    ax = _axes(ax)
    ax.plot(time_ms, rotation, label=label, **line_kw)
    ax.set_xlabel("$t$ [ms]")
    ax.set_ylabel("$\\theta$ [rad]")
    return ax


def grasp_animation_gif(grasp: Grasp, poses, frames: int = 30, size: float = 3.0,
                        dpi: int = 60, frame_ms: int = 80) -> bytes:
    """An animated GIF of the object moving through ``poses`` (no file is written).

    Kept for chapter 5 until it moves to :func:`grasp_animation`, which has
    play controls, a caption and moving fingers.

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
    from PIL import Image

    poses = _poses(poses)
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


def _poses(poses) -> np.ndarray:
    poses = np.asarray(poses, dtype=float)
    if poses.ndim != 2 or poses.shape[1] != 3 or len(poses) < 2 or not np.all(np.isfinite(poses)):
        raise ValueError("poses must be finite with shape (n, 3), n >= 2 "
                         "(x [mm], y [mm], theta [rad])")
    return poses


# --- Kernel-free interactive figures -------------------------------------------------


@dataclass(frozen=True)
class FramePlayer:
    """Precomputed frames and the controls that switch between them, as one HTML block.

    Shown by Jupyter and by the book through ``_repr_html_``: the frames are
    PNG data URIs and a few lines of inline JavaScript, so the page needs no
    kernel and loads nothing else.

    Attributes
    ----------
    frames : tuple of bytes
        PNG images, in the order of ``numpy.ndindex(shape)``.
    shape : tuple of int
        Frames along each slider: one slider per axis.
    sliders : tuple of dict
        Per axis: ``name`` (the label, HTML) and ``values`` (the text shown for
        each position).
    captions : tuple of str
        A line of text (HTML) under the picture, per frame.
    play : bool
        Add play/pause for the first slider (an animation).
    frame_ms : int
        Display time of a frame when playing.
    title : str
        Accessible name of the figure.
    start : tuple of int
        The slider positions shown first (default: all at 0).
    """

    frames: tuple
    shape: tuple
    sliders: tuple
    captions: tuple
    play: bool = False
    frame_ms: int = 80
    title: str = "interactive figure"
    start: tuple = ()

    def __post_init__(self):
        if int(np.prod(self.shape)) != len(self.frames) or len(self.captions) != len(self.frames):
            raise ValueError(f"shape {self.shape} needs {int(np.prod(self.shape))} frames and "
                             f"captions, got {len(self.frames)} and {len(self.captions)}")
        if len(self.sliders) != len(self.shape):
            raise ValueError("one slider per axis of shape")
        for axis, slider in zip(self.shape, self.sliders, strict=True):
            if len(slider["values"]) != axis:
                raise ValueError(f"slider {slider['name']!r} needs {axis} values")
        if self.start and (len(self.start) != len(self.shape) or not all(
                0 <= s < n for s, n in zip(self.start, self.shape, strict=True))):
            raise ValueError(f"start must give a position on each of the {len(self.shape)} "
                             f"sliders, got {self.start!r}")

    @property
    def nbytes(self) -> int:
        """Size of the frames [bytes], before base64."""
        return sum(len(f) for f in self.frames)

    def _repr_html_(self):
        digest = hashlib.sha1(b"".join(self.frames[:3]) + repr(self.shape).encode()).hexdigest()
        uid = f"graspnb-player-{digest[:10]}"
        images = [f"data:image/png;base64,{base64.b64encode(f).decode()}" for f in self.frames]
        width, height = _png_size(self.frames[0])
        start = list(self.start) or [0] * len(self.shape)
        first = int(np.ravel_multi_index(start, self.shape))
        controls = []
        if self.play:
            controls.append('<button type="button" data-role="play" '
                            'style="font:inherit;padding:0.1rem 0.6rem">&#9654; play</button>')
        for k, (axis, slider) in enumerate(zip(self.shape, self.sliders, strict=True)):
            controls.append(
                f'<label style="display:flex;flex-wrap:wrap;align-items:center;gap:0.4rem;'
                f'flex:1 1 14rem">{slider["name"]} '
                f'<input type="range" min="0" max="{axis - 1}" step="1" value="{start[k]}" '
                f'data-axis="{k}" aria-label="{html.escape(_plain(slider["name"]))}" '
                f'style="flex:1 1 8rem;min-width:6rem">'
                f'<output data-axis="{k}" style="min-width:4.5rem">'
                f'{html.escape(str(slider["values"][start[k]]))}</output></label>')
        data = json.dumps({"images": images, "shape": list(self.shape),
                           "values": [list(map(str, s["values"])) for s in self.sliders],
                           "captions": list(self.captions), "ms": self.frame_ms})
        data = data.replace("</", "<\\/")  # keep "</script>" out of the JSON block
        buttons = "".join(controls)
        return f"""<div class="graspnb-player" id="{uid}" role="group"
 aria-label="{html.escape(self.title)}" style="max-width:100%;margin:0.5rem 0">
<img src="{images[first]}" alt="{html.escape(self.title)}" width="{width}" height="{height}"
 style="display:block;max-width:100%;height:auto">
<div class="graspnb-caption" aria-live="polite" style="margin:0.3rem 0">{self.captions[first]}</div>
<div class="graspnb-controls" style="display:flex;flex-wrap:wrap;align-items:center;gap:0.5rem">
{buttons}</div>
<script type="application/json" class="graspnb-data">{data}</script>
<script>
(function () {{
  var root = document.getElementById("{uid}");
  if (!root || root.dataset.ready) return;
  root.dataset.ready = "1";
  var d = JSON.parse(root.querySelector(".graspnb-data").textContent);
  var img = root.querySelector("img"), cap = root.querySelector(".graspnb-caption");
  var inputs = root.querySelectorAll("input[type=range]");
  var outs = root.querySelectorAll("output");
  function show() {{
    var index = 0;
    for (var k = 0; k < inputs.length; k++) {{
      var v = Number(inputs[k].value);
      index = index * d.shape[k] + v;
      outs[k].textContent = d.values[k][v];
    }}
    img.src = d.images[index];
    cap.innerHTML = d.captions[index];
    root.dataset.frame = index;
  }}
  for (var k = 0; k < inputs.length; k++) inputs[k].addEventListener("input", show);
  var button = root.querySelector("[data-role=play]"), timer = null;
  if (button) button.addEventListener("click", function () {{
    if (timer) {{ clearInterval(timer); timer = null; button.innerHTML = "&#9654; play"; return; }}
    button.innerHTML = "&#10073;&#10073; pause";
    timer = setInterval(function () {{
      var s = inputs[0];
      s.value = (Number(s.value) + 1) % d.shape[0];
      show();
    }}, d.ms);
  }});
  show();
}})();
</script>
</div>"""


def _plain(text: str) -> str:
    import re

    return re.sub(r"<[^>]+>", "", text)


def _frame(fig) -> bytes:
    try:
        return _png_bytes(fig, DPI, quantize=True)
    finally:
        plt.close(fig)


def stability_explorer(make_grasp, r_values, tip_radii=(0.0,), mode_scale: float = 8.0,
                       r_star=None, start_r=None):
    """A slider over r (and the tip radius of finger 3): the grasp, its least stable
    motion and its stability margin, precomputed for the static book.

    Each frame draws the grasp at r with the object displaced along its least
    stable motion (``assess_stability(grasp).modes[:, 0]``, scaled so that its
    largest point moves ``mode_scale`` mm), and under it the margin against r
    for the current tip radius with the current r marked.

    Parameters
    ----------
    make_grasp : callable (r [mm], tip_radius [mm]) -> Grasp
    r_values : array_like, shape (n,)  [mm]
    tip_radii : sequence of float  [mm]
        0 is a pointed tip.
    mode_scale : float  [mm]
    r_star : callable tip_radius -> float, optional
        The critical distance to mark, per radius [mm].
    start_r : float, optional  [mm]
        Show the frame nearest this r first (with the first tip radius).

    Returns
    -------
    FramePlayer
    """
    from .model.stability import assess_stability

    r_values = np.asarray(r_values, dtype=float)
    radii = np.asarray(tip_radii, dtype=float)
    if r_values.ndim != 1 or r_values.size < 2 or not np.all(np.diff(r_values) > 0):
        raise ValueError("r_values must be increasing, at least 2 values [mm]")
    if radii.ndim != 1 or radii.size < 1 or np.any(radii < 0) or not np.all(np.isfinite(radii)):
        raise ValueError("tip_radii must be finite values >= 0 [mm]")
    if not mode_scale > 0:
        raise ValueError(f"mode_scale must be > 0 [mm], got {mode_scale!r}")
    results = [[assess_stability(make_grasp(float(r), float(R))) for r in r_values]
               for R in radii]
    margins = np.array([[s.margin for s in row] for row in results])
    frames, captions = [], []
    low = float(np.nanmin(margins))
    high = float(np.nanmax(margins))
    pad = 0.08 * (high - low if high > low else 1.0)
    with style():
        for j, R in enumerate(radii):
            threshold = None if r_star is None else r_star(float(R))
            for i, r in enumerate(r_values):
                grasp = make_grasp(float(r), float(R))
                result = results[j][i]
                fig, (top, bottom) = figure(2, 1, height=6.4,
                                            gridspec_kw={"height_ratios": (1.9, 1.0)})
                mode = np.asarray(result.modes[:, 0], dtype=float)
                outline = object_outline(grasp)
                # The largest displacement of the outline under the motion, to first order.
                moved = mode[:2] + mode[2] * np.c_[-outline[:, 1], outline[:, 0]]
                reach = float(np.max(np.hypot(moved[:, 0], moved[:, 1])))
                scale = mode_scale / reach if reach > 0 else 0.0
                plot_grasp(grasp, ax=top, show_lines=False, labels=True)
                ghost = _moved(outline, scale * mode)
                top.add_patch(Polygon(ghost, closed=True, fill=False, ec=MODE_COLOUR, lw=1.8,
                                      ls="--", zorder=6, label="least stable motion (scaled)"))
                top.set_xlim(-48, 48)
                top.set_ylim(-32, max(r_values) + 28)
                top.legend(loc="upper left", fontsize=SMALLEST_FONT, frameon=False,
                           borderaxespad=0.0)
                stable = result.stable is True
                top.set_title(("stable" if stable else "unstable") + f" at $r$ = {r:g} mm",
                              color=STABLE_COLOUR if stable else UNSTABLE_COLOUR)
                bottom.plot(r_values, margins[j], color="black", ls="-", lw=1.4)
                bottom.fill_between(r_values, low - pad, high + pad, where=margins[j] <= 0,
                                    facecolor="white", edgecolor=UNSTABLE_COLOUR,
                                    hatch=UNSTABLE_HATCH, lw=0, label="unstable")
                bottom.axhline(0.0, color="black", lw=0.8)
                if threshold is not None:
                    bottom.axvline(threshold, color="black", ls=":", lw=1)
                bottom.plot([r], [margins[j, i]], "o", ms=8, mfc=STABLE_COLOUR if stable
                            else UNSTABLE_COLOUR, mec="black", zorder=5)
                bottom.set_ylim(low - pad, high + pad)
                bottom.set_xlabel("$r$ [mm]")
                bottom.set_ylabel("margin [N/mm]")
                bottom.legend(loc="lower right", fontsize=SMALLEST_FONT, frameon=True)
                fig.tight_layout()
                frames.append(_frame(fig))
                verdict = "stable" if stable else "unstable"
                captions.append(f"r = {r:g} mm, tip radius {R:g} mm: <b>{verdict}</b>, "
                                f"margin {margins[j, i]:.3g} N/mm")
    # Frames are stored radius-major, matching the slider order below.
    sliders = [{"name": "tip radius of finger 3 [mm]", "values": [f"{R:g}" for R in radii]},
               {"name": "<i>r</i> [mm]", "values": [f"{r:g}" for r in r_values]}]
    shape = (radii.size, r_values.size)
    start = (0, 0 if start_r is None else int(np.argmin(np.abs(r_values - start_r))))
    if radii.size == 1:
        sliders, shape, start = sliders[1:], shape[1:], start[1:]
    return FramePlayer(tuple(frames), shape, tuple(sliders), tuple(captions),
                       title="stability explorer: the grasp against r", start=start)


def grasp_animation(grasp: Grasp, times_ms, poses, finger_offsets=None, frames: int = 48,
                    frame_ms: int = 100, xlim=(-48.0, 48.0), ylim=(-35.0, 88.0)):
    """An animation with play controls of the object (and the fingers) moving.

    Parameters
    ----------
    grasp : Grasp
        The grasp at rest.
    times_ms : array_like, shape (n,)  [ms]
    poses : array_like, shape (n, 3)
        The object's pose ``(x [mm], y [mm], theta [rad])`` about its rest pose.
    finger_offsets : array_like, shape (n, n_contacts), optional  [mm]
        Each finger's motion along the direction it pushes (for example a
        sprung finger tip's compression); None keeps the fingers at rest.
    frames : int
        Frames drawn, evenly spaced over the record (at least 2).
    frame_ms : int
        Display time of a frame when playing.
    xlim, ylim : (float, float)  [mm]
        The drawn window.

    Returns
    -------
    FramePlayer
        Captioned per frame with the time and the rotation.
    """
    poses = _poses(poses)
    times = np.asarray(times_ms, dtype=float)
    if times.shape != (len(poses),) or not np.all(np.isfinite(times)):
        raise ValueError(f"times_ms must have shape ({len(poses)},) like poses")
    if finger_offsets is not None:
        finger_offsets = np.asarray(finger_offsets, dtype=float)
        if finger_offsets.shape != (len(poses), len(grasp.contacts)):
            raise ValueError(f"finger_offsets must have shape ({len(poses)}, "
                             f"{len(grasp.contacts)}) [mm], got {finger_offsets.shape}")
    if not (isinstance(frames, int) and 2 <= frames <= 400):
        raise ValueError(f"frames must be an int in 2..400, got {frames!r}")
    if not (isinstance(frame_ms, int) and frame_ms > 0):
        raise ValueError(f"frame_ms must be a positive int, got {frame_ms!r}")
    picks = np.linspace(0, len(poses) - 1, frames).round().astype(int)
    images, captions = [], []
    with style():
        for i in picks:
            fig, ax = figure(height=4.6, width=4.0)
            offsets = None if finger_offsets is None else finger_offsets[i]
            plot_grasp(grasp, ax=ax, show_lines=False, labels=True, pose=poses[i],
                       finger_offsets=offsets, forces=False)
            ax.set_xlim(*xlim)
            ax.set_ylim(*ylim)
            ax.set_title(f"$t$ = {times[i]:.0f} ms")
            fig.tight_layout()
            images.append(_frame(fig))
            captions.append(f"t = {times[i]:.1f} ms, rotation {poses[i, 2]:+.3f} rad")
    slider = {"name": "<i>t</i> [ms]", "values": [f"{times[i]:.0f}" for i in picks]}
    return FramePlayer(tuple(images), (frames,), (slider,), tuple(captions), play=True,
                       frame_ms=frame_ms, title="animation of the grasp")


# --- Finite tip radii and grasp files (chapter 6, ``python -m graspnb analyze``) -----------

#: Fill and hatch of geometry outside the contact model (a flat finger on a flat face, a
#: concave surface round a tighter one).
OUTSIDE_COLOUR = "#d9d9d9"
OUTSIDE_HATCH = ".."


def plot_stability_map(x, y, stable, valid=None, ax=None, legend: bool = True):
    """A stability map: stable cells solid blue, unstable hatched vermillion, invalid grey.

    Parameters
    ----------
    x : array_like, shape (nx,)
    y : array_like, shape (ny,)
        Cell centres, increasing (any units; label the axes afterwards).
    stable : array_like of bool, shape (ny, nx)
    valid : array_like of bool, shape (ny, nx), optional
        Cells inside the contact model; the others are drawn grey and dotted.
    legend : bool
        Name the three fills.
    """
    ax = _axes(ax)
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    stable = np.asarray(stable, dtype=bool)
    if stable.shape != (y.size, x.size):
        raise ValueError(f"stable must have shape (len(y), len(x)) = {(y.size, x.size)}, "
                         f"got {stable.shape}")
    valid = np.ones(stable.shape, dtype=bool) if valid is None else np.asarray(valid, bool)
    if valid.shape != stable.shape:
        raise ValueError(f"valid must have the shape of stable {stable.shape}")
    field = np.where(valid, stable.astype(float), np.nan)
    fills = ax.contourf(x, y, field, levels=[-0.5, 0.5, 1.5],
                        colors=["white", STABLE_COLOUR], hatches=[UNSTABLE_HATCH, None])
    fills.set_hatchcolor(UNSTABLE_COLOUR)
    if not valid.all():
        outside = ax.contourf(x, y, (~valid).astype(float), levels=[0.5, 1.5],
                              colors=[OUTSIDE_COLOUR], hatches=[OUTSIDE_HATCH])
        outside.set_hatchcolor("#7f7f7f")
    if legend:
        handles = stability_map_handles(outside=not valid.all())
        ax.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 1.0),
                  ncol=len(handles), frameon=False, borderaxespad=0.2, handlelength=1.4,
                  columnspacing=1.0)
    ax.set_xlim(x[0], x[-1])
    ax.set_ylim(y[0], y[-1])
    ax.grid(False)
    return ax


def mark_points(ax, points, stable=None, fontsize: float = SMALLEST_FONT, offset=(4, 4)):
    """Mark labelled points, e.g. the paper's limit cases on a map.

    Parameters
    ----------
    ax : matplotlib Axes
    points : dict
        ``label -> (x, y)``.
    stable : dict, optional
        ``label -> bool``: a filled circle for stable, an open square for
        unstable (shape, not colour alone, tells them apart).
    offset : (float, float) or dict
        Label offset [points], one for all or ``label -> (dx, dy)``.
    """
    for label, (px, py) in points.items():
        good = None if stable is None else bool(stable[label])
        style = {None: {"marker": "D", "mfc": "black"},
                 True: {"marker": "o", "mfc": STABLE_COLOUR},
                 False: {"marker": "s", "mfc": "white"}}[good]
        ax.plot([px], [py], ls="none", ms=7, mec="black", mew=1.2, zorder=7, clip_on=False,
                **style)
        dx, dy = offset[label] if isinstance(offset, dict) else offset
        ax.annotate(label, (px, py), xytext=(dx, dy), textcoords="offset points",
                    fontsize=fontsize, style="italic", zorder=8,
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                          "alpha": 0.85})
    return ax


def _concave_finger_polygon(c: Contact, length: float) -> np.ndarray:
    """A concave finger tip [mm]: a cradle whose centre lies on the object's side."""
    p, n, t = c.position, c.direction, _tangent(c.direction)
    radius = -1.0 / c.finger_curvature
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
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, frameon=False,
                  fontsize=SMALLEST_FONT, borderaxespad=0.2)
    good = stability.stable
    ax.set_title(f"{stability.status}: margin {stability.margin:.3g} N/mm",
                 color=STABLE_COLOUR if good else UNSTABLE_COLOUR)
    # Keep the fingers' numbers (drawn beyond the fingers) inside the view.
    ax.update_datalim([c.position - 1.6 * finger_length * c.direction for c in grasp.contacts])
    ax.autoscale_view()
    return ax


def stability_map_handles(outside: bool = True) -> list:
    """Legend entries of :func:`plot_stability_map` (for a legend shared by several panels)."""
    handles = [Polygon(np.zeros((3, 2)), facecolor=STABLE_COLOUR, label="stable"),
               Polygon(np.zeros((3, 2)), facecolor="white", edgecolor=UNSTABLE_COLOUR,
                       hatch=UNSTABLE_HATCH, label="unstable")]
    if outside:
        handles.append(Polygon(np.zeros((3, 2)), facecolor=OUTSIDE_COLOUR, edgecolor="#7f7f7f",
                               hatch=OUTSIDE_HATCH, label="outside the model"))
    return handles


def _inflated(vertices: np.ndarray, radius: float, n: int = 24) -> np.ndarray:
    """Outline of a convex polygon (or point, or segment) inflated by ``radius``."""
    if radius <= 0:
        return _convex_hull(vertices) if len(vertices) >= 3 else vertices
    angles = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    ring = radius * np.c_[np.cos(angles), np.sin(angles)]
    return _convex_hull((vertices[:, None, :] + ring[None]).reshape(-1, 2))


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


# --- the survey of random grasps and contacts that stick (chapter 7) ----------------------

#: Series of the survey figures, one per kind of tip.
SURVEY_TIPS = ("pointed", "flat", "mixed")


def plot_fractions(x, fractions, ci95, ax=None, label=None, xlabel="", series: int = 0,
                   offset: float = 0.0):
    """Fractions with their 95% intervals as error bars, against ``x``.

    Parameters
    ----------
    x : array_like, shape (k,)
    fractions : array_like, shape (k,)
    ci95 : array_like, shape (k, 2)
        ``(low, high)`` of each fraction.
    series : int
        Style (:func:`series_style`).
    offset : float
        Added to ``x`` so that series at the same ``x`` do not hide each other.
    """
    ax = _axes(ax)
    x = np.asarray(x, dtype=float) + offset
    p = np.asarray(fractions, dtype=float)
    ci = np.asarray(ci95, dtype=float).reshape(-1, 2)
    spread = np.vstack([p - ci[:, 0], ci[:, 1] - p])
    look = series_style(series)
    ax.errorbar(x, p, yerr=np.maximum(spread, 0.0), color=look["color"], ls=look["ls"],
                marker=look["marker"], ms=5, mfc="white", capsize=3, label=label)
    ax.set_ylim(-0.04, 1.04)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("fraction stable")
    return ax


def plot_survey(results, ax=None, legend: bool = True):
    """Fraction of stable grasps against the number of contacts, one series per tip kind.

    Parameters
    ----------
    results : iterable of graspnb.studies.survey.SurveyResult
        Of one friction, stiffness and distribution.
    """
    ax = _axes(ax)
    results = list(results)
    for i, tips in enumerate(SURVEY_TIPS):
        mine = sorted((r for r in results if r.tips == tips), key=lambda r: r.contacts)
        if not mine:
            continue
        plot_fractions([r.contacts for r in mine], [r.fraction for r in mine],
                       [r.ci95 for r in mine], ax=ax, label=tips, series=i,
                       xlabel="contacts", offset=0.08 * (i - 1))
    ax.set_xticks(sorted({r.contacts for r in results}))
    if legend:
        ax.legend(loc="best")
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
        t = _tangent(n)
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


def plot_box_threshold(tangential, radius, ax=None, simulated=None, half_width=None):
    """The box pinch's threshold tip radius against the tangential stiffness.

    Parameters
    ----------
    tangential, radius : array_like  [N/mm], [mm]
        The model's :math:`R^*(k_t)`; stable above the line.
    simulated : sequence of (k_t, R*), optional
        Thresholds found from simulated motion, drawn as markers.
    half_width : float, optional  [mm]
        Drawn as the line R = w (the rule without tangential stiffness).
    """
    ax = _axes(ax)
    k, R = np.asarray(tangential, float), np.asarray(radius, float)
    ax.plot(k, R, color=STABLE_COLOUR, label="model: $R^* = w - k_t w^2 / F_{n0}$")
    ax.fill_between(k, 0.0, np.maximum(R, 0.0), facecolor="none", hatch=UNSTABLE_HATCH,
                    edgecolor=UNSTABLE_COLOUR, lw=0, label="not restoring")
    if half_width is not None:
        ax.axhline(half_width, color="black", ls=":", lw=1, label="$R = w$")
    if simulated:
        points = np.asarray(simulated, float)
        ax.plot(points[:, 0], points[:, 1], ls="none", marker="o", ms=6, mfc="white",
                mec=OKABE_ITO["black"], label="pymunk")
    # Room above the curves for the legend, which would otherwise sit on the data.
    top = max(float(np.nanmax(R)), half_width or 0.0)
    ax.set_ylim(0.0, 1.9 * top)
    ax.set_xlabel("tangential stiffness $k_t$ [N/mm]")
    ax.set_ylabel("threshold tip radius $R^*$ [mm]")
    ax.legend(loc="upper right")
    return ax
