"""Figure infrastructure: the book's style, column-width figures, and PNGs that record
their smallest font size (so the book's tests can check how large text is shown)."""

from __future__ import annotations

import io
from contextlib import contextmanager
from dataclasses import dataclass
from importlib import resources

import matplotlib
import matplotlib.pyplot as plt
from matplotlib.text import Text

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


#: Fill and hatch of geometry outside the contact model (a flat finger on a flat face, a
#: concave surface round a tighter one).
OUTSIDE_COLOUR = "#d9d9d9"


OUTSIDE_HATCH = ".."


#: Width of a book figure [inch]. At ``DPI`` it is 500 px: shown at its
#: natural size in the 1280 px layout (column about 690 px) and shrunk to about
#: 355 px on a 400 px phone, where 11.5 pt text is still 11 CSS px.
COLUMN_WIDTH = 5.0


#: Resolution of the book's figures as shown [CSS px per inch of figure].
DPI = 100


#: Image pixels per CSS px of a book figure (``png``): drawn at ``DPI * PIXEL_RATIO`` and
#: shown at ``DPI``, a figure is as sharp on a high-density screen (2 device px per CSS
#: px) as its text and lines are on any other.
PIXEL_RATIO = 2


#: Smallest font size any book figure uses [pt].
SMALLEST_FONT = 11.5


#: Key of the PNG text chunk that records a figure's smallest font size [pt].
FONT_KEY = "graspnb:smallest-font-pt"


#: Line styles and markers that keep overlapping series apart without colour.
SERIES_STYLES = (("-", "o"), ("--", "s"), (":", "^"), ("-.", "D"), ("-", "v"), ("--", "P"),
                 (":", "X"), ("-.", "*"))


@contextmanager
def style():
    """Context manager with the book's matplotlib style (``graspnb.mplstyle``)."""
    with resources.as_file(resources.files(__package__) / "graspnb.mplstyle") as path:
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
        At most ``COLUMN_WIDTH``.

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


def _png_bytes(fig, dpi: int, quantize: bool = False, tight: bool = True,
               compress: bool = False) -> bytes:
    # tight=False keeps the figure's own pixels, for pictures that others draw over.
    out = io.BytesIO()
    crop = {"bbox_inches": "tight", "pad_inches": 0.05} if tight else {}
    with style():
        smallest = smallest_font_size(fig)
        fig.savefig(out, format="png", dpi=dpi, **crop,
                    metadata={FONT_KEY: f"{smallest:g}", "graspnb:dpi": str(dpi)})
    data = out.getvalue()
    if quantize:
        data = _quantized(data, 64, dpi)
    elif compress:
        data = _quantized(data, 256, dpi, faithful=True)
    return data


#: Mean error [of 255 levels] beyond which a figure keeps its full colours (``compress``).
_PALETTE_ERROR = 1.0


#: More distinct colours than this, and a figure is shaded: it keeps them all.
_MANY_COLOURS = 8192


def _quantized(data: bytes, colours: int, dpi: int, faithful: bool = False) -> bytes:
    """A palette PNG of ``colours`` colours (much smaller for line art), keeping the text
    chunks. ``faithful``: where the palette would shift the picture visibly (shading, a
    smooth colour map: a mean error over ``_PALETTE_ERROR``), full colour, losslessly."""
    import numpy as np
    from PIL import Image, PngImagePlugin

    image = Image.open(io.BytesIO(data))
    info = PngImagePlugin.PngInfo()
    for key, value in image.text.items():
        info.add_text(key, value)
    rgb = image.convert("RGB")  # the book's figures are opaque
    if not faithful:
        # Octree keeps the palette's few exact colours (median cut blends them), smaller.
        small = rgb.quantize(colors=colours, method=Image.Quantize.FASTOCTREE)
    elif rgb.getcolors(_MANY_COLOURS) is None:  # shading: no palette would do
        small = rgb
    else:
        # Maximum coverage keeps white and the lines exact (octree shifts them a level).
        small = rgb.quantize(colors=colours, method=Image.Quantize.MAXCOVERAGE)
        error = np.abs(np.asarray(small.convert("RGB"), dtype=np.int16)
                       - np.asarray(rgb, dtype=np.int16)).mean()
        if error > _PALETTE_ERROR:
            small = rgb
    out = io.BytesIO()
    small.save(out, format="PNG", optimize=True, pnginfo=info, dpi=(dpi, dpi))
    return out.getvalue()


@dataclass(frozen=True)
class FigurePNG:
    """A rendered figure: shows as an image in a notebook and in the book.

    Attributes
    ----------
    data : bytes
        The PNG; its text chunk ``FONT_KEY`` holds the smallest font size, and
        ``graspnb:dpi`` the density it was drawn at (``dpi * ratio``).
    smallest_font : float  [pt]
    dpi : int
        The density it is shown at [CSS px per inch].
    ratio : int
        Image pixels per CSS px: the notebook and the book show the image at
        ``size / ratio``.
    """

    data: bytes
    smallest_font: float
    dpi: int
    ratio: int = 1

    def _repr_png_(self):
        if self.ratio == 1:
            return self.data
        width, height = self.shown
        return self.data, {"width": width, "height": height}

    @property
    def size(self) -> tuple[int, int]:
        """``(width, height)`` [px] of the image."""
        return _png_size(self.data)

    @property
    def shown(self) -> tuple[int, int]:
        """``(width, height)`` [CSS px] at which it is shown."""
        width, height = self.size
        return round(width / self.ratio), round(height / self.ratio)


def _png_size(data: bytes) -> tuple[int, int]:
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def overlapping_texts(fig, dpi: int = DPI * PIXEL_RATIO) -> list:
    """Pairs of drawn texts of ``fig`` whose boxes overlap (overprinted labels): a list of
    ``(text, text)``, empty when every label stands apart.

    The figure is drawn to measure as :func:`png` draws it (the book's style, ``dpi`` image
    pixels per inch): text widths do not scale exactly with the resolution, and labels a
    few pixels apart on screen can touch in the image."""
    shown = fig.dpi
    try:
        fig.set_dpi(dpi)
        with style():
            fig.canvas.draw()
            return _overlaps(fig, fig.canvas.get_renderer())
    finally:
        fig.set_dpi(shown)


def _overlaps(fig, renderer) -> list:
    hidden = set()  # what matplotlib does not draw: ticks outside the view, axes turned off
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            if not ax.axison:
                ticks = axis.get_major_ticks() + axis.get_minor_ticks()
                hidden.update(id(t) for tick in ticks for t in (tick.label1, tick.label2))
                hidden.add(id(axis.label))
                continue
            low, high = sorted(axis.get_view_interval())
            slack = 1e-9 * max(abs(low), abs(high), 1.0)
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                if not low - slack <= tick.get_loc() <= high + slack:
                    hidden.update(map(id, (tick.label1, tick.label2)))
    texts = [t for t in fig.findobj(Text)
             if t.get_visible() and t.get_text().strip() and id(t) not in hidden]
    boxes = [(t.get_text(), t.get_window_extent(renderer)) for t in texts]
    return [(a, b) for k, (a, box_a) in enumerate(boxes) for b, box_b in boxes[k + 1:]
            if box_a.overlaps(box_b)]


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


def png(fig, dpi: int = DPI, ratio: int = PIXEL_RATIO) -> FigurePNG:
    """Render ``fig`` for the book and close it.

    The notebook shows the returned object as its cell's output (a caption in
    the cell's metadata makes it a numbered figure), at ``dpi``, drawn with
    ``ratio`` image pixels per CSS px (sharp on high-density screens). The PNG
    records the figure's smallest font size and the density it was drawn at, so
    that a test can check how large the text is shown on a page.
    """
    if not (isinstance(ratio, int) and ratio >= 1):
        raise ValueError(f"ratio must be a positive int, got {ratio!r}")
    try:
        data = _png_bytes(fig, dpi * ratio, compress=ratio > 1)
        return FigurePNG(data, float(png_text(data)[FONT_KEY]), dpi, ratio)
    finally:
        plt.close(fig)


def _axes(ax, **subplot_kw):
    if ax is None:
        _, ax = figure(subplot_kw=subplot_kw)
    return ax


def series_style(i: int) -> dict:
    """Colour, line style and marker of series ``i`` (Okabe-Ito order)."""
    colours = [OKABE_ITO[k] for k in ("blue", "vermillion", "bluish green", "orange",
                                      "reddish purple", "sky blue", "black", "yellow")]
    ls, marker = SERIES_STYLES[i % len(SERIES_STYLES)]
    return {"color": colours[i % len(colours)], "ls": ls, "marker": marker}
