"""The plotting module: helpers return Axes that hold what they claim."""

import math

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.patches import Polygon

from graspnb import paper, plotting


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


def test_stability_regions_colours_the_stable_side():
    ax = plotting.plot_stability_regions([("ffp", ">", 60.0), ("ppf", "<", 60.0)],
                                         r_range=(-100, 100))
    bars = ax.patches
    assert len(bars) == 4
    stable_ffp = bars[0]
    assert stable_ffp.get_x() == 60.0 and stable_ffp.get_width() == 40.0
    assert matplotlib.colors.to_hex(stable_ffp.get_facecolor()) == plotting.STABLE_COLOUR
    stable_ppf = bars[2]
    assert stable_ppf.get_x() == -100.0 and stable_ppf.get_width() == 160.0


def test_margin_and_shift_plots():
    ax = plotting.plot_margin([0, 1, 2], [-1, 0, 1], r_star=1.0, label="x")
    assert ax.get_xlabel() == "r [mm]" and len(ax.lines) == 3
    ax = plotting.plot_threshold_shift([1e-3, 1e-2], [1e-3, 1e-2])
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"


def test_contact_and_slip_roll_figures():
    assert plotting.plot_contact_frame().patches
    axes = plotting.plot_slip_roll()
    assert len(axes) == 2 and all(len(ax.patches) == 3 for ax in axes)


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
    assert ax.get_xlabel() == "t [ms]" and len(ax.lines) == 1


def test_animation_is_a_small_gif():
    poses = np.c_[np.zeros(10), np.zeros(10), np.linspace(0.0, 0.3, 10)]
    gif = plotting.grasp_animation_gif(paper.fig1_grasp("ffp"), poses, frames=5)
    assert gif[:6] in (b"GIF87a", b"GIF89a") and len(gif) < 100_000
    with pytest.raises(ValueError, match="poses"):
        plotting.grasp_animation_gif(paper.fig1_grasp("ffp"), np.zeros((4, 2)))
