"""Placement: the design against a brute-force grid over the places."""

import math

import numpy as np
import pytest
from conftest import EXAMPLES, run_cli

from graspnb.grasp_file import read_grasp_file
from graspnb.model import outlines as O
from graspnb.studies.design import Finger, _Problem, design


def brute(outline, fingers, total, step):
    """The best score over a grid of every free finger's at (moved onto the balanced
    surface), and the largest change of score between neighbours (the grid's resolution)."""
    problem = _Problem(outline, fingers, total)
    if problem.d == 2:
        axes = [np.arange(0.0, 360.0, step)] * problem.q
    else:
        axes = [np.arange(0.0, 360.0, step), np.arange(-88.0, 88.1, step)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1)
    _, _, score, _, _ = problem.scores(grid.reshape(-1, problem.q))
    score = score.reshape(grid.shape[:-1])
    finite = np.where(np.isfinite(score), score, np.nan)
    jumps = [np.nanmax(np.abs(np.diff(finite, axis=k))) for k in range(finite.ndim)]
    return float(np.nanmax(finite)), float(max(jumps))


OUTLINES = {
    "circle": (O.Circle((0.0, 0.0), 30.0), [Finger(math.inf, at=270.0), Finger(math.inf),
                                            Finger(math.inf)]),
    "ellipse": (O.Ellipse((0.0, 0.0), (40.0, 25.0)), [Finger(0.0, at=270.0), Finger(0.0),
                                                      Finger(0.0)]),
    "rounded polygon": (O.RoundedPolygon([[-30.0, -20.0], [30.0, -20.0], [0.0, 35.0]], 5.0),
                        [Finger(10.0, at=270.0), Finger(10.0), Finger(10.0)]),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(OUTLINES))
def test_no_grid_point_beats_the_design_planar(name):
    outline, fingers = OUTLINES[name]
    found = design(outline, fingers, 9.0)
    best, resolution = brute(outline, fingers, 9.0, 1.0)
    assert found.best.objective >= best - resolution - 1e-9


@pytest.mark.slow
def test_no_grid_point_beats_the_design_on_an_ellipsoid():
    """Six flat fingers fixed where they balance (a basin of the six-finger design), a
    seventh, pointed, placed (seven balance on an open set of places)."""
    e = O.Ellipsoid((40.0, 30.0, 20.0))
    fixed = [(281.4791805776, -11.4871002442), (82.0839148589, -80.8890862116),
             (81.5030644104, 15.8910720823), (120.0772535758, -2.5242044206),
             (271.2072866688, 64.0392319636), (243.8552052375, 3.3914632087)]
    fingers = [Finger(math.inf, at=a) for a in fixed] + [Finger(0.0)]
    found = design(e, fingers, 21.0)
    best, resolution = brute(e, fingers, 21.0, 2.0)
    assert found.best.objective >= best - resolution - 1e-9


def test_design_writes_a_balanced_grasp_file(tmp_path):
    out_file = tmp_path / "designed.toml"
    out = run_cli("design", EXAMPLES / "outlines" / "ellipse_three.toml", "--tips",
                  "pointed,pointed,flat", "--output", out_file)
    assert out.returncode == 0, out.stderr
    loaded = read_grasp_file(out_file)
    assert len(loaded.placed) == 3 and loaded.verdict().stable
    assert math.isclose(float(loaded.grasps.preload.sum()), 9.0, rel_tol=1e-9)


@pytest.mark.parametrize("args, words", [
    (("--tips", "pointy,flat,flat"), "pointed, flat, round:R"),
    (("--tips", "0,0"), "--tips gives 2 tips"),
    (("--objective", "tolerance"), "needs --tolerance"),
])
def test_design_bad_input_is_one_line(args, words):
    out = run_cli("design", EXAMPLES / "outlines" / "ellipse_three.toml", *args)
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and words in out.stderr


def test_polygons_are_refused():
    with pytest.raises(ValueError, match="smooth outlines"):
        design(O.Polygon([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]]), [Finger(0.0)] * 3, 9.0)
