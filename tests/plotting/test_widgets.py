"""The kernel-free players: the explorer's grid and layers, the animation's readouts."""

import math
import re
from unittest import mock

import matplotlib.axes
import matplotlib.pyplot as plt
import numpy as np
import pytest

from graspnb import plotting
from graspnb.studies import paper

PNG = b"\x89PNG\r\n\x1a\n" + b"\0" * 8 + (500).to_bytes(4, "big") + (640).to_bytes(4, "big")
R_STAR = 60.0 + 4 * paper.epsilon(3.0, 30.0)  # case ffp with a pointed tip 3 [mm]


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def _tip_grasp(r, radius):
    c1, c2, c3 = paper.fig1_grasp("ffp", distance=r).contacts
    curvature = math.inf if radius == 0 else 1.0 / radius
    return type(paper.fig1_grasp("ffp"))([c1, c2, type(c3)(c3.position, c3.direction, curvature,
                                                           0.0, c3.stiffness, c3.preload)])


# --- The grid of r ------------------------------------------------------------------------

def test_refined_grid_has_whole_steps_and_fine_ones_near_each_point():
    near = (R_STAR, R_STAR - 30.0)
    grid = plotting.refined_grid(0.0, 100.0, 1.0, near=near, fine_step=0.1, half_width=0.5)
    assert grid[0] == 0.0 and grid[-1] == 100.0
    steps = np.diff(grid)
    assert steps.min() > 0 and steps.max() <= 1.0 + 1e-9
    assert set(np.arange(101.0)) <= set(grid)  # every whole mm
    for point in near:
        window = grid[np.abs(grid - point) <= 0.5]
        assert len(window) == 10 and np.allclose(np.diff(window), 0.1)
    assert len(grid) == 101 + 2 * 9  # each window adds 9 values between whole mm
    # r* = 60.07 mm lies between two neighbouring positions, 0.1 mm apart.
    assert {60.0, 60.1} <= set(grid) and not any(60.0 < v < 60.1 for v in grid)
    assert all(re.fullmatch(r"\d+(\.\d)?", f"{v:g}") for v in grid)  # readouts as typed


def test_refined_grid_without_points_is_the_coarse_grid():
    np.testing.assert_array_equal(plotting.refined_grid(0.0, 10.0, 2.5, fine_step=0.5),
                                  [0.0, 2.5, 5.0, 7.5, 10.0])


@pytest.mark.parametrize("kwargs, name", [
    ({"step": 0.25}, "step"), ({"step": -1.0}, "step"), ({"fine_step": 0.0}, "fine_step"),
    ({"stop": 0.0}, "stop"), ({"half_width": -0.1}, "half_width"), ({"near": [math.nan]}, "near"),
    ({"start": math.inf}, "start"), ({"step": "1"}, "step")])
def test_refined_grid_rejects_bad_input(kwargs, name):
    arguments = {"start": 0.0, "stop": 10.0, "step": 1.0, "near": (), "fine_step": 0.1,
                 "half_width": 0.5} | kwargs
    with pytest.raises(ValueError, match=name):
        plotting.refined_grid(**arguments)


# --- The player ---------------------------------------------------------------------------

def _player(**changes):
    fields = {"frames": (PNG, PNG), "shape": (2, 3), "captions": tuple("abcdef"),
              "sliders": ({"name": "R", "values": ["0", "1"]},
                          {"name": "r", "values": ["1", "2", "3"]}),
              "image_of": (0, 0, 0, 1, 1, 1), "layers": tuple(f"<circle r='{k}'/>" for k in
                                                               range(6)),
              "layer_defs": "<defs></defs>"} | changes
    return plotting.FramePlayer(**fields)


def test_player_shares_images_and_draws_a_layer_per_position():
    player = _player()
    assert player.positions == 6
    assert player.nbytes == 2 * len(PNG) + len("<defs></defs>") + 6 * len("<circle r='0'/>")
    html = player._repr_html_()
    assert html.count("data:image/png;base64,") == 2 + 1  # the images, and the one shown
    assert "<g data-role=\"layer\"><circle r='0'/></g>" in html
    assert '"imageOf": [0, 0, 0, 1, 1, 1]' in html
    assert len(repr(player)) < 200  # not the frames' bytes (the notebook's text/plain)


def test_player_keeps_its_keys_from_jupyterlab():
    """JupyterLab's notebook shortcuts take the arrow keys (ArrowLeft: the heading above) from
    a focused slider unless the player keeps them: its root stops their propagation, and only
    theirs (checked by hand in JupyterLab 4.5.11 with jupyterlab-myst 2.7.0)."""
    import re

    html = _player()._repr_html_()
    assert re.search(r'<input type="range"', html)  # focusable, moved by the arrow keys
    script = html[html.index("<script>"):]
    assert 'root.addEventListener("keydown"' in script and "e.stopPropagation()" in script
    keys = re.search(r"var KEYS = \[(.*?)\];", script, re.S).group(1)
    assert set(re.findall(r'"([^"]+)"', keys)) == {
        "ArrowLeft", "ArrowRight", "ArrowUp", "ArrowDown", "Home", "End", "PageUp", "PageDown",
        " ", "Enter"}


@pytest.mark.parametrize("changes, name", [
    ({"image_of": (0, 0, 0, 1, 1, 2)}, "image_of"), ({"image_of": (0, 0)}, "image_of"),
    ({"image_of": ()}, "frames"), ({"layers": ("",) * 5}, "layers"),
    ({"layers": (), "layer_defs": "<defs/>"}, "layer_defs"), ({"captions": ("a",)}, "captions"),
    ({"shape": (2, 0)}, "shape"), ({"frames": ()}, "frames"), ({"frame_ms": 0}, "frame_ms"),
    ({"start": (0, 3)}, "start")])
def test_player_rejects_bad_input(changes, name):
    with pytest.raises(ValueError, match=name):
        _player(**changes)


# --- The explorer -------------------------------------------------------------------------

@pytest.mark.slow
def test_stability_explorer_computes_every_position_and_draws_what_changes():
    r_values = plotting.refined_grid(40.0, 80.0, 20.0, near=(R_STAR,), fine_step=0.1,
                                     half_width=0.1)
    np.testing.assert_array_equal(r_values, [40.0, 60.0, 60.1, 80.0])
    player = plotting.stability_explorer(_tip_grasp, r_values, tip_radii=(0.0, 30.0),
                                         r_star=lambda R: R_STAR - R)
    assert player.shape == (2, 4) and player.positions == 8
    assert len(player.frames) == 2 and player.image_of == (0,) * 4 + (1,) * 4
    assert [s["values"] for s in player.sliders] == [["0", "30"], ["40", "60", "60.1", "80"]]
    # ffp is stable above r* = 60 - R + 4 eps: with a pointed tip, unstable up to 60.0 mm.
    verdicts = [re.search(r"<b>(\w+)</b>", c).group(1) for c in player.captions]
    assert verdicts == ["unstable", "unstable", "stable", "stable"] + ["stable"] * 4
    assert "<i>r</i> = 60.1 mm, tip radius 0 mm" in player.captions[2]
    assert "threshold <i>r</i>* = 60.07 mm" in player.captions[2]
    assert len(set(player.layers)) == 8
    for layer, verdict, r in zip(player.layers, verdicts, np.tile(r_values, 2), strict=True):
        assert f"{verdict} at <tspan class='i'>r</tspan> = {r:g} mm" in layer
        assert layer.count("<polygon") == 2  # the object, and its least stable motion
    # Finger 3 moves with r, exactly: its picture is shifted in proportion to r.
    shifts = [float(re.search(r"<use href='#g\w+-0-2' x='[-\d.]+' y='([-\d.]+)'", layer)
                    .group(1)) for layer in player.layers[:4]]
    per_mm = shifts[3] / (80.0 - 40.0)
    np.testing.assert_allclose(shifts, per_mm * (r_values - 40.0), atol=0.06)
    assert per_mm < -1  # up the page, by more than a pixel per mm
    for frame in player.frames:
        assert float(plotting.png_text(frame)[plotting.FONT_KEY]) >= plotting.SMALLEST_FONT
    html = player._repr_html_()
    assert html.count('type="range"') == 2 and "http" not in html.replace(
        'xmlns="http', "")
    # The two backgrounds, the one shown, and per radius a picture of finger 3 and of O.
    assert html.count("data:image/png;base64,") == 2 + 1 + 2 * 2


def _turning_tip(r, radius):
    return _tip_grasp(r, r / 10.0)


@pytest.mark.parametrize("kwargs, name", [
    ({"r_values": [50.0, 40.0]}, "r_values"), ({"r_values": [40.0, math.nan]}, "r_values"),
    ({"tip_radii": (-1.0,)}, "tip_radii"), ({"mode_scale": 0.0}, "mode_scale"),
    ({"r_star": 60.0}, "r_star"), ({"start_r": math.nan}, "start_r"),
    ({"make_grasp": None}, "make_grasp"), ({"make_grasp": lambda r, R: "grasp"}, "make_grasp"),
    ({"make_grasp": _turning_tip}, "finger 3")])
def test_stability_explorer_rejects_bad_input(kwargs, name):
    arguments = {"make_grasp": _tip_grasp, "r_values": [40.0, 50.0]} | kwargs
    with pytest.raises(ValueError, match=name):
        plotting.stability_explorer(**arguments)


# --- The animation ------------------------------------------------------------------------

def test_grasp_animation_plays_the_record_with_moving_fingers():
    grasp = paper.fig1_grasp("ffp")
    t = np.linspace(0.0, 100.0, 11)
    poses = np.c_[np.zeros(11), np.zeros(11), np.linspace(0.0, 0.3, 11)]
    offsets = np.c_[np.zeros(11), np.zeros(11), np.linspace(0.0, 3.0, 11)]
    player = plotting.grasp_animation(grasp, t, poses, finger_offsets=offsets, frames=3)
    assert player.play and player.shape == (3,)
    assert player.captions[-1] == "t = 100.0 ms, rotation +0.300 rad"
    assert len(set(player.frames)) == 3
    html = player._repr_html_()
    assert 'data-role="play"' in html and html.count('type="range"') == 1
    with pytest.raises(ValueError, match="finger_offsets"):
        plotting.grasp_animation(grasp, t, poses, finger_offsets=offsets[:, :2])
    with pytest.raises(ValueError, match="times_ms"):
        plotting.grasp_animation(grasp, t[:-1], poses)
    with pytest.raises(ValueError, match="grasp"):
        plotting.grasp_animation(None, t, poses)


def test_grasp_animation_shows_one_time_in_its_slider_title_and_caption():
    # 12.56 ms once read "13" on the slider, "t = 13 ms" in the title, "12.6 ms" below.
    t = np.array([0.0, 12.56, 25.04, 37.55])
    poses = np.c_[np.zeros(4), np.zeros(4), np.linspace(0.0, 0.1, 4)]
    titles = []
    original = matplotlib.axes.Axes.set_title

    def record(ax, label, *args, **kwargs):
        titles.append(label)
        return original(ax, label, *args, **kwargs)

    with mock.patch.object(matplotlib.axes.Axes, "set_title", record):
        player = plotting.grasp_animation(paper.fig1_grasp("ffp"), t, poses, frames=4)
    readouts = player.sliders[0]["values"]
    assert readouts == ["0.0", "12.6", "25.0", "37.5"]  # Python rounds 37.55 (a binary 37.549…)
    for readout, title, caption in zip(readouts, titles, player.captions, strict=True):
        assert title == f"$t$ = {readout} ms"
        assert caption.startswith(f"t = {readout} ms,")
