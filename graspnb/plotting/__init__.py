"""The book's plotting: one subpackage, one module per job, re-exported here.

* ``_figures``: the style (``graspnb.mplstyle``), column-width figures, and PNGs that
  record their smallest font size;
* ``_grasps``: drawing grasps, their tips and their least stable motion, and the
  paper's schematic figures;
* ``_spatial``: spatial grasps in orthographic views (:func:`plot_spatial_grasp`);
* ``_charts``: the chapters' charts (stability regions, margins, maps, surveys);
* ``_widgets``: kernel-free interactive figures (the page template is ``player.html``).

Every ``plot_*`` helper takes ``ax=None`` (a new figure when None), draws, and
returns the Axes; none calls ``plt.show()``. Wrap calls in :func:`style` for the
book's look; nothing here changes matplotlib's global state on import. Sizes are
chosen for the page, not per notebook. The palette is Okabe and Ito's, safe for
colour-blind readers, and stable/unstable always has a second cue (hatching,
markers or a written label).
"""

from ._charts import (
    mark_points,
    plot_box_threshold,
    plot_fractions,
    plot_margin,
    plot_paired_curvature,
    plot_stability_map,
    plot_stability_regions,
    plot_survey,
    plot_threshold_shift,
    plot_time_response,
    plot_zero_motions,
    stability_map_handles,
)
from ._figures import (
    COLUMN_WIDTH,
    DPI,
    FINGER_COLOUR,
    FONT_KEY,
    FORCE_COLOUR,
    MODE_COLOUR,
    OBJECT_COLOUR,
    OKABE_ITO,
    OUTSIDE_COLOUR,
    OUTSIDE_HATCH,
    PIXEL_RATIO,
    SERIES_STYLES,
    SMALLEST_FONT,
    STABLE_COLOUR,
    UNSTABLE_COLOUR,
    UNSTABLE_HATCH,
    FigurePNG,
    figure,
    figure_size,
    overlapping_texts,
    png,
    png_text,
    series_style,
    smallest_font_size,
    style,
)
from ._grasps import (
    local_surfaces,
    object_outline,
    plot_collision_scene,
    plot_contact_frame,
    plot_grasp,
    plot_grasp_mode,
    plot_limit_cases,
    plot_sampled_grasp,
    plot_slip_roll,
    plot_spring_placement,
)
from ._spatial import plot_spatial_grasp
from ._widgets import FramePlayer, grasp_animation, refined_grid, stability_explorer

__all__ = [
    "COLUMN_WIDTH", "DPI", "FINGER_COLOUR", "FONT_KEY", "FORCE_COLOUR", "MODE_COLOUR",
    "OBJECT_COLOUR", "OKABE_ITO", "OUTSIDE_COLOUR", "OUTSIDE_HATCH", "PIXEL_RATIO", "SERIES_STYLES",
    "SMALLEST_FONT", "STABLE_COLOUR", "UNSTABLE_COLOUR", "UNSTABLE_HATCH", "FigurePNG",
    "FramePlayer", "figure", "figure_size", "grasp_animation", "local_surfaces",
    "mark_points", "object_outline", "overlapping_texts", "plot_box_threshold",
    "plot_collision_scene",
    "plot_contact_frame", "plot_fractions", "plot_grasp", "plot_grasp_mode",
    "plot_limit_cases", "plot_margin", "plot_paired_curvature", "plot_sampled_grasp",
    "plot_slip_roll", "plot_spatial_grasp",
    "plot_spring_placement", "plot_stability_map", "plot_stability_regions", "plot_survey",
    "plot_threshold_shift", "plot_time_response", "plot_zero_motions", "png", "png_text",
    "refined_grid",
    "series_style",
    "smallest_font_size", "stability_explorer", "stability_map_handles", "style",
]

# Each object is documented, and referred to, where users import it from: here.
for _name in __all__:
    _obj = globals()[_name]
    if callable(_obj) and getattr(_obj, "__module__", "").startswith(__name__ + "._"):
        _obj.__module__ = __name__
del _name, _obj
