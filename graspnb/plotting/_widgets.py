"""Kernel-free interactive figures: precomputed frames switched by a few lines of
JavaScript (the page template is ``player.html`` beside this module), so that the static
book needs no kernel and loads nothing else."""

from __future__ import annotations

import base64
import hashlib
import html
import io
import json
import math
import re
import string
from dataclasses import dataclass
from importlib import resources

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import to_hex
from matplotlib.patches import Patch

from ..model.grasp import Grasp
from ._figures import (
    DPI,
    MODE_COLOUR,
    OBJECT_COLOUR,
    SMALLEST_FONT,
    STABLE_COLOUR,
    UNSTABLE_COLOUR,
    UNSTABLE_HATCH,
    _png_bytes,
    _png_size,
    figure,
    style,
)
from ._grasps import _draw_finger, _draw_origin, _moved, object_outline, plot_grasp


def _poses(poses) -> np.ndarray:
    poses = np.asarray(poses, dtype=float)
    if poses.ndim != 2 or poses.shape[1] != 3 or len(poses) < 2 or not np.all(np.isfinite(poses)):
        raise ValueError("poses must be finite with shape (n, 3), n >= 2 "
                         "(x [mm], y [mm], theta [rad])")
    return poses


def _is_index(value) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


@dataclass(frozen=True)
class FramePlayer:
    """Precomputed frames and the controls that switch between them, as one HTML block.

    Shown by Jupyter and by the book through ``_repr_html_``: the frames are
    PNG data URIs and a few lines of inline JavaScript, so the page needs no
    kernel and loads nothing else. Each combination of slider positions (a
    *position*) shows an image, and optionally an SVG layer drawn over it, so
    that many positions can share one image and draw only what differs.

    Attributes
    ----------
    frames : tuple of bytes
        PNG images: one per position, in the order of ``numpy.ndindex(shape)``,
        unless ``image_of`` says which one each position shows.
    shape : tuple of int
        Positions along each slider: one slider per axis.
    sliders : tuple of dict
        Per axis: ``name`` (the label, HTML) and ``values`` (the text shown for
        each position).
    captions : tuple of str
        A line of text (HTML) under the picture, per position.
    play : bool
        Add play/pause for the first slider (an animation).
    frame_ms : int
        Display time of a frame when playing.
    title : str
        Accessible name of the figure.
    start : tuple of int
        The slider positions shown first (default: all at 0).
    image_of : tuple of int
        Per position, the index in ``frames`` of its image (default: one image
        per position).
    layers : tuple of str
        Per position, SVG markup drawn over the image, in the image's pixels
        (default: none).
    layer_defs : str
        SVG markup shared by the layers (``<defs>``, ``<style>``), placed once
        before them.
    """

    frames: tuple
    shape: tuple
    sliders: tuple
    captions: tuple
    play: bool = False
    frame_ms: int = 80
    title: str = "interactive figure"
    start: tuple = ()
    image_of: tuple = ()
    layers: tuple = ()
    layer_defs: str = ""

    def __post_init__(self):
        if not self.shape or not all(_is_index(n) and n >= 1 for n in self.shape):
            raise ValueError(f"shape must be positive ints, got {self.shape!r}")
        positions = int(np.prod(self.shape))
        if not self.frames or not all(isinstance(f, bytes) for f in self.frames):
            raise ValueError("frames must be PNG images (bytes), at least one")
        if self.image_of:
            if len(self.image_of) != positions or not all(
                    _is_index(k) and 0 <= k < len(self.frames) for k in self.image_of):
                raise ValueError(f"image_of must give each of the {positions} positions an "
                                 f"index into the {len(self.frames)} frames")
        elif len(self.frames) != positions:
            raise ValueError(f"shape {self.shape} needs {positions} frames and captions, got "
                             f"{len(self.frames)} and {len(self.captions)}")
        if len(self.captions) != positions:
            raise ValueError(f"shape {self.shape} needs {positions} captions, got "
                             f"{len(self.captions)}")
        if self.layers and (len(self.layers) != positions
                            or not all(isinstance(x, str) for x in self.layers)):
            raise ValueError(f"layers must be {positions} strings of SVG, one per position")
        if not isinstance(self.layer_defs, str) or (self.layer_defs and not self.layers):
            raise ValueError("layer_defs must be a string of SVG, and needs layers")
        if len(self.sliders) != len(self.shape):
            raise ValueError("one slider per axis of shape")
        for axis, slider in zip(self.shape, self.sliders, strict=True):
            if len(slider["values"]) != axis:
                raise ValueError(f"slider {slider['name']!r} needs {axis} values")
        if self.start and (len(self.start) != len(self.shape) or not all(
                0 <= s < n for s, n in zip(self.start, self.shape, strict=True))):
            raise ValueError(f"start must give a position on each of the {len(self.shape)} "
                             f"sliders, got {self.start!r}")
        if not (_is_index(self.frame_ms) and self.frame_ms > 0):
            raise ValueError(f"frame_ms must be a positive int, got {self.frame_ms!r}")

    @property
    def positions(self) -> int:
        """Number of slider positions (combinations), each with its own caption."""
        return int(np.prod(self.shape))

    @property
    def nbytes(self) -> int:
        """Size of the pictures [bytes]: the PNG frames before base64, and the SVG layers."""
        return (sum(len(f) for f in self.frames) + len(self.layer_defs.encode())
                + sum(len(x.encode()) for x in self.layers))

    def __repr__(self):
        # The default would print every frame's bytes (the notebook's text/plain output).
        return (f"FramePlayer({self.title!r}: {self.positions} positions, shape {self.shape}, "
                f"{len(self.frames)} images, {self.nbytes} bytes)")

    def _repr_html_(self):
        seed = b"".join(self.frames[:3]) + repr(self.shape).encode()
        seed += "".join(self.captions[:3] + self.layers[:3]).encode()
        uid = f"graspnb-player-{hashlib.sha1(seed).hexdigest()[:10]}"
        images = [f"data:image/png;base64,{base64.b64encode(f).decode()}" for f in self.frames]
        width, height = _png_size(self.frames[0])
        start = list(self.start) or [0] * len(self.shape)
        first = int(np.ravel_multi_index(start, self.shape))
        shown = self.image_of[first] if self.image_of else first
        overlay = ""
        if self.layers:
            overlay = (f'<svg viewBox="0 0 {width} {height}" aria-hidden="true" '
                       'style="position:absolute;left:0;top:0;width:100%;height:100%">'
                       f'{self.layer_defs}<g data-role="layer">{self.layers[first]}</g></svg>')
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
                           "captions": list(self.captions), "ms": self.frame_ms,
                           "imageOf": [int(k) for k in self.image_of] or None,
                           "layers": list(self.layers) or None}, ensure_ascii=False)
        data = data.replace("</", "<\\/")  # keep "</script>" out of the JSON block
        page = string.Template(resources.files(__package__).joinpath("player.html").read_text())
        return page.substitute(uid=uid, title=html.escape(self.title), src=images[shown],
                               width=width, height=height, overlay=overlay,
                               caption=self.captions[first], controls="".join(controls),
                               data=data)


def _plain(text: str) -> str:
    return re.sub(r"<[^>]+>", "", text)


def _frame(fig) -> bytes:
    try:
        return _png_bytes(fig, DPI, quantize=True)
    finally:
        plt.close(fig)


def refined_grid(start: float, stop: float, step: float, near=(), fine_step: float = 0.1,
                 half_width: float = 0.5) -> np.ndarray:
    """Values from ``start`` to ``stop`` every ``step``, and every ``fine_step`` within
    ``half_width`` of each value in ``near``: a slider's positions that can close in on
    a few points (each r* of :func:`stability_explorer`).

    Every value is a whole multiple of ``fine_step`` from ``start``, rounded to 10
    decimals, so that ``f"{value:g}"`` prints it as typed (60.1, not 60.099999).

    Parameters
    ----------
    start, stop : float
        The range, both included when ``stop - start`` is a whole number of steps.
    step : float
        The coarse step; a whole multiple of ``fine_step``.
    near : sequence of float
        Points to refine about (those outside the range refine nothing).
    fine_step : float
    half_width : float
        Reach of the refinement on either side of each point (>= 0).

    Returns
    -------
    numpy.ndarray
        Increasing values.
    """
    values = {"start": start, "stop": stop, "step": step, "fine_step": fine_step,
              "half_width": half_width}
    for name, value in values.items():
        if not (isinstance(value, (int, float, np.number)) and math.isfinite(value)):
            raise ValueError(f"{name} must be a finite number, got {value!r}")
    if not stop > start:
        raise ValueError(f"stop must be above start, got start={start!r}, stop={stop!r}")
    if not fine_step > 0:
        raise ValueError(f"fine_step must be > 0, got {fine_step!r}")
    if not step > 0 or abs(step / fine_step - round(step / fine_step)) > 1e-9:
        raise ValueError(f"step must be a positive whole multiple of fine_step "
                         f"({fine_step!r}), got {step!r}")
    if not half_width >= 0:
        raise ValueError(f"half_width must be >= 0, got {half_width!r}")
    near = np.asarray(near, dtype=float).ravel()
    if not np.all(np.isfinite(near)):
        raise ValueError(f"near must be finite values, got {near!r}")
    ratio = round(step / fine_step)
    last = math.floor((stop - start) / fine_step + 1e-9)  # the last fine index in range
    ticks = set(range(0, last + 1, ratio))
    for point in near:
        low = math.ceil((point - half_width - start) / fine_step - 1e-9)
        high = math.floor((point + half_width - start) / fine_step + 1e-9)
        ticks.update(range(max(low, 0), min(high, last) + 1))
    return np.round(start + fine_step * np.array(sorted(ticks), dtype=float), 10)


def _number(value: float) -> str:
    """Three significant figures, a true minus sign, powers of ten in HTML."""
    if not math.isfinite(value):
        return "∞" if value > 0 else "−∞" if value < 0 else "undefined"
    text = f"{value:.3g}"
    if "e" in text:
        mantissa, power = text.split("e")
        text = f"{mantissa} × 10<sup>{int(power)}</sup>"
    return text.replace("-", "−")


def _moving_contacts(row) -> list:
    """Indices of the contacts that move along ``row``: each must keep its direction and
    curvatures and only translate, so that one picture of its finger serves every r."""
    first = row[0].contacts
    moving = []
    for grasp in row:
        if len(grasp.contacts) != len(first):
            raise ValueError("make_grasp must give the same number of contacts at every r")
    for k, c0 in enumerate(first):
        same = all(np.allclose(g.contacts[k].direction, c0.direction, rtol=0, atol=1e-12)
                   and g.contacts[k].finger_curvature == c0.finger_curvature
                   for g in row)
        if not same:
            raise ValueError(f"make_grasp must move finger {k + 1} along r without turning it "
                             "or changing its tip (its direction and curvature change)")
        if any(not np.allclose(g.contacts[k].position, c0.position, rtol=0, atol=1e-9)
               for g in row):
            moving.append(k)
    return moving


def _sprite(fig, ax, draw):
    """What ``draw(axes)`` draws in axes placed and scaled as ``ax``, alone on a
    transparent image the size of ``fig``: the PNG cropped to it, and where its
    top-left corner lies in ``fig``'s pixels (None when it draws nothing)."""
    from PIL import Image

    scratch = plt.figure(figsize=fig.get_size_inches(), dpi=fig.dpi)
    try:
        copy = scratch.add_axes(ax.get_position())
        copy.set_xlim(ax.get_xlim())
        copy.set_ylim(ax.get_ylim())
        copy.set_axis_off()
        for artist in draw(copy):
            artist.set_clip_on(False)
        scratch.patch.set_alpha(0.0)
        scratch.canvas.draw()
        corners = np.array([ax.get_xlim(), ax.get_ylim()]).T
        if not np.allclose(copy.transData.transform(corners), ax.transData.transform(corners),
                           atol=1e-6):  # pragma: no cover - a matplotlib layout change
            raise RuntimeError("the sprite's axes do not line up with the figure's")
        rgba = np.array(scratch.canvas.buffer_rgba())
    finally:
        plt.close(scratch)
    rows = np.flatnonzero(rgba[..., 3].any(axis=1))
    cols = np.flatnonzero(rgba[..., 3].any(axis=0))
    if rows.size == 0:
        return None
    crop = rgba[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1]
    out = io.BytesIO()
    Image.fromarray(crop, "RGBA").save(out, format="PNG", optimize=True)
    return out.getvalue(), int(cols[0]), int(rows[0])


def _pixels(transform, points, height) -> np.ndarray:
    """Data coordinates to the pixels of an image ``height`` px tall (y down)."""
    xy = transform.transform(np.atleast_2d(points))
    return np.c_[xy[:, 0], height - xy[:, 1]]


def _svg_points(pixels) -> str:
    return " ".join(f"{x:.1f},{y:.1f}" for x, y in pixels)


#: Sizes in the explorer's pictures, as matplotlib draws them [pt] (1 pt = DPI / 72 px).
_PT = DPI / 72.0
_FINGER_LENGTH = 14.0
_LAYER_STYLE = (
    "<style>"
    f".graspnb-player .o{{fill:{to_hex(OBJECT_COLOUR)};stroke:#000;stroke-width:{_PT:.2f};"
    "stroke-linejoin:round}"
    f".graspnb-player .g{{fill:none;stroke:{to_hex(MODE_COLOUR)};"
    f"stroke-width:{1.8 * _PT:.2f};stroke-dasharray:{3.7 * 1.8 * _PT:.2f} {1.6 * 1.8 * _PT:.2f}}}"
    f".graspnb-player .m{{stroke:#000;stroke-width:{_PT:.2f}}}"
    f".graspnb-player .s{{fill:{to_hex(STABLE_COLOUR)}}}"
    f".graspnb-player .u{{fill:{to_hex(UNSTABLE_COLOUR)}}}"
    f".graspnb-player .t{{font-family:'DejaVu Sans',Verdana,sans-serif;"
    f"font-size:{11 * _PT:.2f}px;text-anchor:middle;dominant-baseline:central}}"
    ".graspnb-player .i{font-style:italic}"
    "</style>")


def stability_explorer(make_grasp, r_values, tip_radii=(0.0,), mode_scale: float = 8.0,
                       r_star=None, start_r=None):
    """A slider over r (and the tip radius of finger 3): the grasp, its least stable
    motion and its stability margin, computed by the model at every position.

    Each position draws the grasp at r with the object displaced along its least
    stable motion (``assess_stability(grasp).modes[:, 0]``, scaled so that its
    largest point moves ``mode_scale`` mm), and under it the margin against r
    for the current tip radius with the current r marked; the caption gives the
    verdict and the margin. The page keeps one picture per tip radius (the axes,
    the fingers that stay put, the margin curve) and draws over it, per position,
    what changes with r: the object's outline and its motion, the fingers that move
    (each a picture of its own, moved to its contact), the marked margin and the
    verdict. So r can take fine steps, :func:`refined_grid`, at little cost.

    Parameters
    ----------
    make_grasp : callable (r [mm], tip_radius [mm]) -> Grasp
        A finger that moves with r must move without turning or changing its tip.
    r_values : array_like, shape (n,)  [mm]
        Increasing; any spacing.
    tip_radii : sequence of float  [mm]
        0 is a pointed tip.
    mode_scale : float  [mm]
    r_star : callable tip_radius -> float, optional
        The critical distance to mark, per radius [mm].
    start_r : float, optional  [mm]
        Show the position nearest this r first (with the first tip radius).

    Returns
    -------
    FramePlayer
        One image per tip radius, an SVG layer and a caption per (tip radius, r).
    """
    from ..model.stability import assess_stability

    if not callable(make_grasp):
        raise ValueError(f"make_grasp must be callable (r, tip_radius) -> Grasp, "
                         f"got {make_grasp!r}")
    r_values = np.asarray(r_values, dtype=float)
    radii = np.asarray(tip_radii, dtype=float)
    if (r_values.ndim != 1 or r_values.size < 2 or not np.all(np.isfinite(r_values))
            or not np.all(np.diff(r_values) > 0)):
        raise ValueError("r_values must be finite and increasing, at least 2 values [mm]")
    if radii.ndim != 1 or radii.size < 1 or np.any(radii < 0) or not np.all(np.isfinite(radii)):
        raise ValueError("tip_radii must be finite values >= 0 [mm]")
    if not (isinstance(mode_scale, (int, float)) and math.isfinite(mode_scale)
            and mode_scale > 0):
        raise ValueError(f"mode_scale must be > 0 [mm], got {mode_scale!r}")
    if r_star is not None and not callable(r_star):
        raise ValueError(f"r_star must be callable tip_radius -> r* [mm], got {r_star!r}")
    if start_r is not None and not (isinstance(start_r, (int, float))
                                    and math.isfinite(start_r)):
        raise ValueError(f"start_r must be a finite number [mm], got {start_r!r}")
    grasps = [[make_grasp(float(r), float(R)) for r in r_values] for R in radii]
    for row in grasps:
        for grasp in row:
            if not isinstance(grasp, Grasp):
                raise ValueError(f"make_grasp must return a graspnb.Grasp, got "
                                 f"{type(grasp).__name__}")
    results = [[assess_stability(g) for g in row] for row in grasps]
    margins = np.array([[s.margin for s in row] for row in results])
    thresholds = [None if r_star is None else float(r_star(float(R))) for R in radii]
    finite = margins[np.isfinite(margins)]
    low, high = (float(finite.min()), float(finite.max())) if finite.size else (-1.0, 1.0)
    pad = 0.08 * (high - low if high > low else 1.0)
    texts = [f"{r:g}" for r in r_values]
    pictures = []  # per radius: background, sprites, and how to place what changes
    with style():
        for j, row in enumerate(grasps):
            moving = _moving_contacts(row)
            fig, (top, bottom) = figure(2, 1, height=6.4,
                                        gridspec_kw={"height_ratios": (1.9, 1.0)})
            try:
                for k, c in enumerate(row[0].contacts):
                    if k not in moving:
                        _draw_finger(top, k + 1, c, _FINGER_LENGTH)
                top.set_aspect("equal")
                top.set_xlim(-48, 48)
                top.set_ylim(-32, float(r_values.max()) + 28)
                top.set_xlabel("x [mm]")
                top.set_ylabel("y [mm]")
                ghost = Patch(fill=False, ec=MODE_COLOUR, lw=1.8, ls="--",
                              label="least stable motion (scaled)")
                top.legend(handles=[ghost], loc="upper left", fontsize=SMALLEST_FONT,
                           frameon=False, borderaxespad=0.0)
                # Room for the verdict, which the layer writes at this place.
                longest = max(texts, key=len)
                top.set_title(f"unstable at $r$ = {longest} mm", color="none")
                bottom.plot(r_values, margins[j], color="black", ls="-", lw=1.4)
                bottom.fill_between(r_values, low - pad, high + pad, where=margins[j] <= 0,
                                    facecolor="white", edgecolor=UNSTABLE_COLOUR,
                                    hatch=UNSTABLE_HATCH, lw=0, label="unstable")
                bottom.axhline(0.0, color="black", lw=0.8)
                if thresholds[j] is not None:
                    bottom.axvline(thresholds[j], color="black", ls=":", lw=1)
                bottom.set_ylim(low - pad, high + pad)
                bottom.set_xlabel("$r$ [mm]")
                bottom.set_ylabel("margin [N/mm]")
                bottom.legend(loc="lower right", fontsize=SMALLEST_FONT, frameon=True)
                fig.tight_layout()
                background = _png_bytes(fig, DPI, quantize=True, tight=False)
                height = fig.bbox.height
                box = top.title.get_window_extent(fig.canvas.get_renderer())
                title_at = (0.5 * (box.x0 + box.x1), height - 0.5 * (box.y0 + box.y1))
                sprites = {k: _sprite(fig, top, lambda ax, k=k, c=row[0].contacts[k]:
                                      _draw_finger(ax, k + 1, c, _FINGER_LENGTH))
                           for k in moving}
                sprites["O"] = _sprite(fig, top, _draw_origin)
                pictures.append({"background": background, "height": height,
                                 "top": top.transData.frozen(),
                                 "bottom": bottom.transData.frozen(),
                                 "title": title_at, "sprites": sprites, "moving": moving})
            finally:
                plt.close(fig)
    backgrounds = tuple(p["background"] for p in pictures)
    prefix = "g" + hashlib.sha1(b"".join(backgrounds)).hexdigest()[:7]  # ids unique per page
    defs = []
    for j, picture in enumerate(pictures):
        for key, sprite in picture["sprites"].items():
            if sprite is not None:
                data, x, y = sprite
                w, h = _png_size(data)
                defs.append(f'<image id="{prefix}-{j}-{key}" x="{x}" y="{y}" width="{w}" '
                            f'height="{h}" href="data:image/png;base64,'
                            f'{base64.b64encode(data).decode()}"/>')
    layer_defs = _LAYER_STYLE + "<defs>" + "".join(defs) + "</defs>"
    layers, captions, image_of = [], [], []
    for j, R in enumerate(radii):
        picture = pictures[j]
        height, top, bottom = picture["height"], picture["top"], picture["bottom"]
        first = grasps[j][0]
        for i, r in enumerate(r_values):
            grasp, result, margin = grasps[j][i], results[j][i], float(margins[j, i])
            stable = result.stable is True
            verdict = "stable" if stable else result.status
            tone = "s" if stable else "u"
            outline = object_outline(grasp)
            # Single quotes: the layers travel in JSON, which would escape double ones.
            parts = [f"<polygon class='o' points='{_svg_points(_pixels(top, outline, height))}'/>"]
            for k in picture["moving"]:
                if picture["sprites"][k] is not None:
                    shift = (_pixels(top, grasp.contacts[k].position, height)
                             - _pixels(top, first.contacts[k].position, height))[0]
                    parts.append(f"<use href='#{prefix}-{j}-{k}' x='{shift[0]:.1f}' "
                                 f"y='{shift[1]:.1f}'/>")
            if picture["sprites"]["O"] is not None:
                parts.append(f"<use href='#{prefix}-{j}-O'/>")
            mode = np.asarray(result.modes[:, 0], dtype=float)
            if np.all(np.isfinite(mode)):
                # The largest displacement of the outline under the motion, to first order.
                moved = mode[:2] + mode[2] * np.c_[-outline[:, 1], outline[:, 0]]
                reach = float(np.max(np.hypot(moved[:, 0], moved[:, 1])))
                scale = mode_scale / reach if reach > 0 else 0.0
                ghost = _pixels(top, _moved(outline, scale * mode), height)
                parts.append(f"<polygon class='g' points='{_svg_points(ghost)}'/>")
            if math.isfinite(margin):
                (cx, cy), = _pixels(bottom, (r, margin), height)
                parts.append(f"<circle class='m {tone}' cx='{cx:.1f}' cy='{cy:.1f}' "
                             f"r='{4 * _PT:.1f}'/>")
            x, y = picture["title"]
            parts.append(f"<text class='t {tone}' x='{x:.1f}' y='{y:.1f}'>{verdict} at "
                         f"<tspan class='i'>r</tspan> = {texts[i]} mm</text>")
            layers.append("".join(parts))
            image_of.append(j)
            caption = (f"<i>r</i> = {texts[i]} mm, tip radius {R:g} mm: <b>{verdict}</b>, "
                       f"margin {_number(margin)} N/mm")
            if thresholds[j] is not None:
                caption += f" (threshold <i>r</i>* = {thresholds[j]:.2f} mm)"
            captions.append(caption)
    # Positions are radius-major, matching the slider order below.
    sliders = [{"name": "tip radius of finger 3 [mm]", "values": [f"{R:g}" for R in radii]},
               {"name": "<i>r</i> [mm]", "values": texts}]
    shape = (int(radii.size), int(r_values.size))
    start = (0, 0 if start_r is None else int(np.argmin(np.abs(r_values - start_r))))
    if radii.size == 1:
        sliders, shape, start = sliders[1:], shape[1:], start[1:]
    return FramePlayer(backgrounds, shape, tuple(sliders), tuple(captions),
                       title="stability explorer: the grasp against r", start=start,
                       image_of=tuple(image_of), layers=tuple(layers), layer_defs=layer_defs)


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
        Captioned per frame with the time and the rotation; the slider, the
        picture's title and the caption show the same time, to 0.1 ms.
    """
    if not isinstance(grasp, Grasp):
        raise ValueError(f"grasp must be a graspnb.Grasp, got {type(grasp).__name__}")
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
    # One text per frame for its time, so the three readouts never disagree.
    stamps = [f"{times[i]:.1f}" for i in picks]
    images, captions = [], []
    with style():
        for i, stamp in zip(picks, stamps, strict=True):
            fig, ax = figure(height=4.6, width=4.0)
            offsets = None if finger_offsets is None else finger_offsets[i]
            plot_grasp(grasp, ax=ax, show_lines=False, labels=True, pose=poses[i],
                       finger_offsets=offsets, forces=False)
            ax.set_xlim(*xlim)
            ax.set_ylim(*ylim)
            ax.set_title(f"$t$ = {stamp} ms")
            fig.tight_layout()
            images.append(_frame(fig))
            captions.append(f"t = {stamp} ms, rotation {poses[i, 2]:+.3f} rad")
    slider = {"name": "<i>t</i> [ms]", "values": stamps}
    return FramePlayer(tuple(images), (frames,), (slider,), tuple(captions), play=True,
                       frame_ms=frame_ms, title="animation of the grasp")
