"""The chapters' charts: stability regions and margins against r, stability maps,
surveys with their intervals, and the box threshold."""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Polygon

from ..studies.survey import TIPS
from ._figures import (
    OKABE_ITO,
    OUTSIDE_COLOUR,
    OUTSIDE_HATCH,
    SMALLEST_FONT,
    STABLE_COLOUR,
    UNSTABLE_COLOUR,
    UNSTABLE_HATCH,
    _axes,
    series_style,
)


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


def plot_zero_motions(motions, ax=None, title=None, bound: float | None = None):
    """Paths s(t) [mm] kicked along a zero direction, one line per kick.

    Parameters
    ----------
    motions : sequence of graspnb.dynamics.zero_motion.ZeroMotion
    title : str, optional
        The panel's title (the case, say).
    bound : float, optional  [mm]
        Drawn as dotted lines at ±bound; each path is drawn up to where it first passes it,
        and the y axis ends a little beyond it. The legend sits below the axes, clear of
        the paths.
    """
    ax = _axes(ax)
    top = 0.0
    for i, z in enumerate(motions):
        style = series_style(i)
        end = len(z.s)
        if bound is not None:
            past = np.flatnonzero(np.abs(z.s) > bound)
            end = int(past[0]) + 1 if past.size else end
        top = max(top, float(np.abs(z.s[:end]).max()))
        ax.plot(z.time[:end], z.s[:end], color=style["color"], ls=style["ls"],
                label=f"kick {z.speed:g} mm/ms: {z.kind}")
    if bound is not None:
        for sign in (1.0, -1.0):
            ax.axhline(sign * bound, color="black", lw=0.8, ls=":")
        limit = 1.15 * min(top, bound) if top > 0 else bound
        ax.set_ylim(-limit, limit)
    ax.set_xlabel("$t$ [ms]")
    ax.set_ylabel("$s$ [mm]")
    if title:
        ax.set_title(title)
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.2), frameon=False)
    return ax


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


def stability_map_handles(outside: bool = True) -> list:
    """Legend entries of :func:`plot_stability_map` (for a legend shared by several panels)."""
    handles = [Polygon(np.zeros((3, 2)), facecolor=STABLE_COLOUR, label="stable"),
               Polygon(np.zeros((3, 2)), facecolor="white", edgecolor=UNSTABLE_COLOUR,
                       hatch=UNSTABLE_HATCH, label="unstable")]
    if outside:
        handles.append(Polygon(np.zeros((3, 2)), facecolor=OUTSIDE_COLOUR, edgecolor="#7f7f7f",
                               hatch=OUTSIDE_HATCH, label="outside the model"))
    return handles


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
    for i, tips in enumerate(TIPS):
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


def plot_paired_curvature(result, ax=None, legend: bool = True, minimum: int = 30):
    """A paired survey's stable fraction of each tip shape against the contacts' curvature.

    Parameters
    ----------
    result : graspnb.studies.paired.PairedResult
    minimum : int
        Bins with fewer geometries a shape can touch are left out.

    The x axis is the bins' middle of L / rho_B (the grasp's size over the object's radius
    of curvature at the contacts, the median over them); the last, open bin is drawn at
    1.5 times its lower edge.
    """
    from ..studies.statistics import wilson_interval

    ax = _axes(ax)
    edges = np.asarray(result.curvature["bins"], dtype=float)
    middle = np.where(np.isinf(edges[:, 1]), 1.5 * edges[:, 0], edges.mean(axis=1))
    for i, name in enumerate(result.tips):
        row = result.curvature[name]
        keep = [b for b, t in enumerate(row["touching"]) if t >= minimum]
        if not keep:
            continue
        plot_fractions(middle[keep], [row["fraction"][b] for b in keep],
                       [wilson_interval(row["stable"][b], row["touching"][b]) for b in keep],
                       ax=ax, label=name, series=i, offset=0.02 * (i - 2),
                       xlabel=r"$L / \rho_B$")
    if legend:
        ax.legend(loc="best")
    return ax


def plot_box_threshold(tangential, radius, ax=None, simulated=None, half_width=None):
    r"""The box pinch's threshold tip radius against the tangential stiffness.

    Parameters
    ----------
    tangential, radius : array_like  [N/mm], [mm]
        The model's :math:`\rho_A^*(k_t)`; stable above the line.
    simulated : sequence of (k_t, rho_A*) pairs, optional
        Thresholds found from simulated motion, drawn as markers.
    half_width : float, optional  [mm]
        Drawn as the line rho_A = a (the rule without tangential stiffness).
    """
    ax = _axes(ax)
    k, R = np.asarray(tangential, float), np.asarray(radius, float)
    ax.plot(k, R, color=STABLE_COLOUR, label="model: $\\rho_A^* = a - k_t a^2 / F_{n0}$")
    ax.fill_between(k, 0.0, np.maximum(R, 0.0), facecolor="none", hatch=UNSTABLE_HATCH,
                    edgecolor=UNSTABLE_COLOUR, lw=0, label="not restoring")
    if half_width is not None:
        ax.axhline(half_width, color="black", ls=":", lw=1, label="$\\rho_A = a$")
    if simulated:
        points = np.asarray(simulated, float)
        ax.plot(points[:, 0], points[:, 1], ls="none", marker="o", ms=6, mfc="white",
                mec=OKABE_ITO["black"], label="pymunk")
    # Room above the curves for the legend, which would otherwise sit on the data.
    top = max(float(np.nanmax(R)), half_width or 0.0)
    ax.set_ylim(0.0, 1.9 * top)
    ax.set_xlabel("tangential stiffness $k_t$ [N/mm]")
    ax.set_ylabel("threshold tip radius $\\rho_A^*$ [mm]")
    ax.legend(loc="upper right")
    return ax
