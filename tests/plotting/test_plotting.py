"""The plotting module: helpers return Axes that hold what they claim."""

import math

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.patches import Circle, Polygon

from graspnb import plotting
from graspnb.studies import paper


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def test_plot_grasp_draws_object_fingers_and_lines():
    ax = plotting.plot_grasp(paper.fig1_grasp("ffp"))
    polygons = [p for p in ax.patches if isinstance(p, Polygon)]
    assert len(polygons) == 1 + 3  # the object and three fingers
    assert len(ax.lines) == 3 + 1  # three lines of action and the marker of O
    assert ax.get_aspect() == 1.0


def test_outline_has_a_vertex_at_each_flat_contact():
    grasp = paper.fig1_grasp("ffp")
    outline = plotting.object_outline(grasp)
    for c in grasp.contacts[:2]:  # flat fingers touch vertices
        assert np.min(np.linalg.norm(outline - c.position, axis=1)) < 1e-9


def test_limit_cases_one_axes_per_case():
    axes = plotting.plot_limit_cases({c: paper.fig1_grasp(c) for c in paper.CASES})
    assert [ax.get_title() for ax in axes] == list(paper.CASES)


def test_stability_regions_mark_the_stable_side_by_colour_and_the_other_by_hatching():
    ax = plotting.plot_stability_regions([("ffp", ">", 60.0), ("ppf", "<", 60.0)],
                                         r_range=(-100, 100))
    bars = ax.patches
    assert len(bars) == 4
    stable_ffp, unstable_ffp, stable_ppf, unstable_ppf = bars
    assert stable_ffp.get_x() == 60.0 and stable_ffp.get_width() == 40.0
    assert matplotlib.colors.to_hex(stable_ffp.get_facecolor()) == plotting.STABLE_COLOUR
    assert stable_ppf.get_x() == -100.0 and stable_ppf.get_width() == 160.0
    # The second cue: unstable bars are hatched, stable ones are not.
    assert [b.get_hatch() for b in bars] == [None, plotting.UNSTABLE_HATCH] * 2
    assert unstable_ppf.get_x() == 60.0 and unstable_ppf.get_width() == 40.0
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["stable", "unstable"]


def test_stability_regions_reject_an_unknown_relation():
    with pytest.raises(ValueError, match="relation"):
        plotting.plot_stability_regions([("ffp", ">=", 60.0)])


def test_margin_and_shift_plots_carry_units():
    ax = plotting.plot_margin([0, 1, 2], [-1, 0, 1], r_star=1.0, label="x")
    assert ax.get_xlabel() == "$r$ [mm]" and ax.get_ylabel().endswith("[N/mm]")
    assert len(ax.lines) == 3
    ax = plotting.plot_threshold_shift([1e-3, 1e-2], [1e-3, 1e-2])
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"


def test_contact_and_slip_roll_figures():
    assert plotting.plot_contact_frame().patches
    axes = plotting.plot_slip_roll()
    assert len(axes) == 2 and all(len(ax.patches) == 3 for ax in axes)


@pytest.mark.parametrize("radii", [(3.0, 2.0), (1.0, 4.0)])
def test_the_contact_figure_shows_both_circles_whole(radii):
    ax = plotting.plot_contact_frame(*radii)
    ax.figure.canvas.draw()
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    circles = [p for p in ax.patches if isinstance(p, Circle)]
    assert len(circles) == 2
    for c in circles:
        (cx, cy), r = c.center, c.radius
        assert x0 <= cx - r and cx + r <= x1 and y0 <= cy - r and cy + r <= y1, (c, ax.get_xlim())


def test_time_axes_have_units():
    ax = plotting.plot_time_response([0.0, 1.0], [0.0, 1e-3])
    assert ax.get_xlabel() == "$t$ [ms]" and ax.get_ylabel() == "$\\theta$ [rad]"


def test_zero_motions_draw_each_kick_within_the_bound():
    from graspnb.dynamics.zero_motion import classify

    t = np.linspace(0.0, 10.0, 101)
    motions = [classify(t, a * np.sin(t), a, 3.0) for a in (0.5, 1.0)]
    ax = plotting.plot_zero_motions(motions, title="two kicks", bound=3.0)
    labels = [line.get_label() for line in ax.get_lines()][:2]
    assert labels == ["kick 0.5 mm/ms: returns", "kick 1 mm/ms: returns"]
    assert ax.get_ylim() == pytest.approx((-1.15, 1.15), rel=1e-3) and ax.get_title() == "two kicks"


def test_colours_are_the_okabe_ito_palette():
    assert plotting.STABLE_COLOUR == "#0072b2" and plotting.UNSTABLE_COLOUR == "#d55e00"
    styles = {tuple(plotting.series_style(i).values()) for i in range(8)}
    assert len(styles) == 8  # eight series, each with its own colour, line and marker


def test_overlapping_texts_finds_an_overprinted_label():
    fig, ax = plt.subplots()
    ax.text(0.5, 0.5, "first")
    ax.text(0.5, 0.5, "second")
    ax.text(0.1, 0.9, "apart")
    try:
        assert plotting.overlapping_texts(fig) == [("first", "second")]
    finally:
        plt.close(fig)


def test_contact_frame_labels_stand_apart():
    """Fig. 2.1: no label printed over another (u_A and the overlap w once were)."""
    with plotting.style():
        fig, ax = plotting.figure(height=5.0, width=4.2)
        plotting.plot_contact_frame(ax=ax)
    try:
        assert plotting.overlapping_texts(fig) == []
    finally:
        plt.close(fig)


def test_figure_fits_the_column_and_refuses_more():
    fig, axes = plotting.figure(2, 1)
    assert tuple(fig.get_size_inches()) == (plotting.COLUMN_WIDTH, 6.8) and len(axes) == 2
    with pytest.raises(ValueError, match="width"):
        plotting.figure(width=plotting.COLUMN_WIDTH + 1)
    with pytest.raises(ValueError, match="ncols"):
        plotting.figure(1, 3)


def test_png_records_the_smallest_font_it_draws():
    with plotting.style():
        fig, ax = plotting.figure()
        ax.plot([0, 1], [0, 1])
        ax.set_xlabel("x [mm]")
        ax.text(0.5, 0.5, "small", fontsize=7.25)
        ax.text(0.5, 0.2, "", fontsize=3.0)  # empty text is not drawn
    image = plotting.png(fig)
    assert image.smallest_font == 7.25
    assert plotting.png_text(image.data)[plotting.FONT_KEY] == "7.25"
    width, _ = image.shown
    assert width <= plotting.COLUMN_WIDTH * plotting.DPI  # the tight bounding box only crops
    assert not plt.fignum_exists(fig.number)  # closed, so the inline backend shows it once


def test_png_is_drawn_at_twice_the_density_it_is_shown_at():
    """Sharp on a high-density screen: 2 image px per CSS px, shown at the column's size
    (the notebook's and the book's <img> read the width from the output's metadata)."""
    def drawn(**kwargs):
        with plotting.style():
            fig, ax = plotting.figure()
            ax.plot([0, 1], [0, 1])
            ax.set_xlabel("x [mm]")
        return plotting.png(fig, **kwargs)

    sharp, plain = drawn(), drawn(ratio=1)
    assert plotting.PIXEL_RATIO == 2 and sharp.ratio == 2
    assert all(abs(s - 2 * p) <= 2 for s, p in zip(sharp.size, plain.size, strict=True))
    assert all(abs(s - p) <= 1 for s, p in zip(sharp.shown, plain.shown, strict=True))
    data, metadata = sharp._repr_png_()
    assert data == sharp.data and (metadata["width"], metadata["height"]) == sharp.shown
    assert plain._repr_png_() == plain.data
    assert plotting.png_text(sharp.data)["graspnb:dpi"] == str(2 * plotting.DPI)
    with pytest.raises(ValueError, match="ratio"):
        drawn(ratio=1.5)


def test_compressed_figure_keeps_its_colours():
    """Line art goes to a palette only where the palette keeps it (white stays white)."""
    import io

    import numpy as np
    from PIL import Image

    with plotting.style():
        fig, ax = plotting.figure()
        ax.plot([0, 1], [0, 1], "o-")
        ax.set_xlabel("x [mm]")
    image = Image.open(io.BytesIO(plotting.png(fig).data))
    assert image.mode == "P"
    pixels = np.asarray(image.convert("RGB"))
    assert (pixels[0, 0] == 255).all()  # the corner is the figure's white


def test_png_ignores_tick_labels_outside_the_view():
    with plotting.style():
        fig, ax = plotting.figure()
        ax.plot([0, 10], [0, 10])
        ax.set_xlim(0, 10)
        ax.set_ylim(0, 10)
        ax.tick_params(labelsize=12)
        ax.set_xlabel("x [mm]", fontsize=12)
        ax.set_ylabel("y [mm]", fontsize=12)
    assert plotting.png(fig).smallest_font == 12


@pytest.mark.slow
def test_book_figures_keep_their_text_at_the_book_minimum():
    with plotting.style():
        figures = [plotting.plot_grasp(paper.fig1_grasp("ffp")).figure,
                   plotting.plot_slip_roll()[0].figure,
                   plotting.plot_spring_placement(paper.fig1_grasp("ffp"))[0].figure,
                   plotting.plot_limit_cases({c: paper.fig1_grasp(c) for c in paper.CASES})[0]
                   .figure,
                   plotting.plot_stability_regions([("ffp", ">", 60.0)]).figure]
    for fig in figures:
        assert plotting.png(fig).smallest_font >= plotting.SMALLEST_FONT


def test_spring_placement_draws_a_spring_in_the_object_and_in_the_finger():
    grasp = paper.fig1_grasp("ffp", k=(math.inf, math.inf, 30.0))
    left, right = plotting.plot_spring_placement(grasp)
    assert [left.get_title(), right.get_title()] == ["spring in the object", "spring in the finger"]
    p = grasp.contacts[2].position  # (0, 60): the object lies below it, the finger above
    for ax, side in ((left, -1), (right, +1)):
        spring = [line for line in ax.lines if len(line.get_xydata()) > 8]
        assert len(spring) == 1
        ys = spring[0].get_xydata()[:, 1]
        assert np.all(side * (ys - p[1]) > 0), "spring on the wrong side of the contact"
    with pytest.raises(ValueError, match="contact"):
        plotting.plot_spring_placement(grasp, contact=3)


def test_plot_grasp_moves_the_fingers_along_their_axes():
    grasp = paper.fig1_grasp("ffp")
    rest = plotting.plot_grasp(grasp).patches
    moved = plotting.plot_grasp(grasp, finger_offsets=(0.0, 0.0, 2.0)).patches
    fingers_rest = [p.get_xy() for p in rest if isinstance(p, Polygon)][1:]
    fingers_moved = [p.get_xy() for p in moved if isinstance(p, Polygon)][1:]
    np.testing.assert_allclose(fingers_moved[0], fingers_rest[0])
    np.testing.assert_allclose(fingers_moved[2] - fingers_rest[2],
                               np.tile(2.0 * grasp.contacts[2].direction,
                                       (len(fingers_rest[2]), 1)), atol=1e-12)
    with pytest.raises(ValueError, match="finger_offsets"):
        plotting.plot_grasp(grasp, finger_offsets=(1.0, 2.0))


def test_style_leaves_global_state_alone():
    grid = matplotlib.rcParams["axes.grid"]
    interactive = matplotlib.is_interactive()
    with plotting.style():
        assert matplotlib.rcParams["axes.grid"] is True
    assert matplotlib.rcParams["axes.grid"] == grid
    assert matplotlib.is_interactive() == interactive


def test_helpers_draw_into_a_given_axes():
    fig, ax = plt.subplots()
    assert plotting.plot_grasp(paper.fig1_grasp("ppp", distance=math.pi), ax=ax) is ax


def test_plot_grasp_draws_the_moved_object():
    grasp = paper.fig1_grasp("ffp")
    rest = plotting.plot_grasp(grasp).patches[0].get_xy()
    moved = plotting.plot_grasp(grasp, pose=(1.0, 2.0, 0.0)).patches[0].get_xy()
    np.testing.assert_allclose(moved - rest, np.tile([1.0, 2.0], (len(rest), 1)), atol=1e-12)


def test_time_response_axes():
    ax = plotting.plot_time_response([0.0, 1.0, 2.0], [0.0, 1e-8, 2e-8], label="x")
    assert ax.get_xlabel() == "$t$ [ms]" and len(ax.lines) == 1

