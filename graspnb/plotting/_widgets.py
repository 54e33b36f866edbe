"""Kernel-free interactive figures: precomputed frames switched by a few lines of
JavaScript (the page template is ``player.html`` beside this module), so that the static
book needs no kernel and loads nothing else."""

from __future__ import annotations

import base64
import hashlib
import html
import json
import string
from dataclasses import dataclass
from importlib import resources

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon

from ..model.grasp import Grasp
from ._figures import (
    DPI,
    MODE_COLOUR,
    SMALLEST_FONT,
    STABLE_COLOUR,
    UNSTABLE_COLOUR,
    UNSTABLE_HATCH,
    _png_bytes,
    _png_size,
    figure,
    style,
)
from ._grasps import _moved, object_outline, plot_grasp


def _poses(poses) -> np.ndarray:
    poses = np.asarray(poses, dtype=float)
    if poses.ndim != 2 or poses.shape[1] != 3 or len(poses) < 2 or not np.all(np.isfinite(poses)):
        raise ValueError("poses must be finite with shape (n, 3), n >= 2 "
                         "(x [mm], y [mm], theta [rad])")
    return poses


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
        page = string.Template(resources.files(__package__).joinpath("player.html").read_text())
        return page.substitute(uid=uid, title=html.escape(self.title), src=images[first],
                               width=width, height=height, caption=self.captions[first],
                               controls="".join(controls), data=data)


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
    from ..model.stability import assess_stability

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
