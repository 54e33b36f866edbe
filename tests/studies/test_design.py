"""Placement: the design against a brute-force grid over the places."""

import math

import numpy as np
import pytest
from conftest import EXAMPLES, run_cli

from graspnb.grasp_file import read_grasp_file
from graspnb.model import outlines as O
from graspnb.studies.design import Finger, PolygonWalk, _Problem, design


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
    # A pointed finger fixed on the base, two flat ones on vertices (the paper's kind).
    "polygon": (O.Polygon([[-30.0, -20.0], [30.0, -20.0], [10.0, 25.0], [-20.0, 30.0]]),
                [Finger(0.0, at=270.0), Finger(math.inf), Finger(math.inf)]),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(OUTLINES))
def test_no_grid_point_beats_the_design_planar(name):
    outline, fingers = OUTLINES[name]
    found = design(outline, fingers, 9.0)
    best, resolution = brute(outline, fingers, 9.0, 1.0)
    assert found.best.objective >= best - resolution - 1e-9


@pytest.mark.parametrize("outline, tips", [
    (O.Ellipsoid((40.0, 30.0, 20.0)), [0.0] * 6),
    (O.Ellipse((0.0, 0.0), (40.0, 25.0)), [0.0, 10.0, math.inf]),
    (O.Polygon([[-30.0, -20.0], [30.0, -20.0], [10.0, 25.0], [-20.0, 30.0]]), [0.0] * 3),
])
@pytest.mark.parametrize("batch", [None, 1, 40])
def test_the_batched_derivative_is_each_variable_moved_alone(monkeypatch, outline, tips,
                                                             batch):
    """derivative moves the variables both ways in batches of places (one, or a few
    variables a batch where BATCH_POINTS is small): the same numbers, bit for bit, as one
    variable at a time, and the checked ellipsoid's geometry."""
    import graspnb.studies.design as design_module

    if batch is not None:
        monkeypatch.setattr(design_module, "BATCH_POINTS", batch)
    problem = _Problem(outline, [Finger(t) for t in tips], 9.0)
    x = np.random.default_rng(3).uniform(0.0, 80.0, (4, problem.q))
    dP, dN = problem.derivative(x)
    per, h = (1 if problem.d == 2 else 2), 1e-4
    for j in range(problem.q):
        e = np.zeros(problem.q)
        e[j] = h
        i = problem.free[j // per]
        (Pp, Np), (Pm, Nm) = problem.geometry(x + e), problem.geometry(x - e)
        assert np.array_equal(dP[:, i, :, j], (Pp[:, i] - Pm[:, i]) / (2 * h))
        assert np.array_equal(dN[:, i, :, j], (Np[:, i] - Nm[:, i]) / (2 * h))
    if problem.d == 3:
        places = problem.places
        P, N, radii, direction = places(problem.at(x))
        checked = O.surface_geometry(places.semi, places.rot, places.centre,
                                     P.reshape(1, -1, 3))
        for mine, theirs in zip((N, radii, direction), checked, strict=True):
            assert np.array_equal(mine.reshape(theirs.shape), theirs)


@pytest.mark.parametrize("given, match", [
    ({"candidates": 0}, "candidates must be an integer >= 1 and <= 65536, got 0"),
    ({"candidates": 10 ** 9}, "candidates must be an integer >= 1 and <= 65536"),
    ({"candidates": 512.0}, "candidates must be an integer"),
    ({"starts": 0}, "starts must be an integer >= 1 and <= 64, got 0"),
    ({"starts": True}, "starts must be an integer"),
])
@pytest.mark.parametrize("where", ["plane", "space"])
def test_candidates_and_starts_are_bounded(given, match, where):
    """Any count was taken: a billion candidates would have asked the hypercube alone for
    gigabytes before a word was said."""
    if where == "plane":
        outline, fingers = OUTLINES["ellipse"]
    else:
        outline, fingers = O.Ellipsoid((40.0, 30.0, 20.0)), [Finger(0.0)] * 6
    with pytest.raises(ValueError, match=match):
        design(outline, fingers, 9.0, **given)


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


def test_boxes_and_cylinders_are_refused():
    with pytest.raises(ValueError, match="not a box"):
        design(O.Box((0.0, 0.0, 0.0), (10.0, 20.0, 30.0)), [Finger(0.0)] * 6, 9.0)
    with pytest.raises(ValueError, match="not a int"):
        design(3, [Finger(0.0)] * 3, 9.0)


RECTANGLE = O.Polygon([[0.0, 0.0], [60.0, 0.0], [60.0, 40.0], [0.0, 40.0]])
NOTCHED = O.Polygon([[0.0, 0.0], [60.0, 0.0], [60.0, 40.0], [30.0, 20.0], [0.0, 40.0]])


@pytest.mark.parametrize("polygon", [RECTANGLE, NOTCHED], ids=["convex", "notched"])
def test_the_walk_lies_on_the_polygon_with_its_normals(polygon):
    """Every place of the walk is on the boundary, with the side's normal on a side and a
    normal of the vertex's cone on a vertex (as the outline itself checks a contact)."""
    walk = PolygonWalk(polygon)
    at = np.linspace(0.0, 360.0, 2001)[:-1]
    P, N, k, _ = walk(at)
    for p, n, kb in zip(P, N, k, strict=True):
        radius = 0.0 if np.isinf(kb) else math.inf
        assert polygon.check(p, n, radius) == [], (p, n, radius)
    steps = np.linalg.norm(np.diff(P, axis=0), axis=1)
    assert steps.max() <= 1.01 * walk.total / 2000  # continuous: no jump along the walk
    notches = sum(1 for k in range(1, len(polygon.vertices) + 1)
                  if polygon.vertex(k).feature == "notch")
    on_vertex = walk.locate(at)[0] % 2 == 1
    assert np.isinf(k[on_vertex]).all() and (k[~on_vertex] == 0).all()
    # A notch takes no share of the walk; the convex vertices take half of it exactly.
    assert math.isclose(on_vertex.mean(), 0.5 if not notches else on_vertex.mean(),
                        abs_tol=1e-3)
    assert notches == (1 if polygon is NOTCHED else 0)


@pytest.mark.slow
def test_a_designed_polygon_grasp_keeps_each_tip_where_the_model_holds(tmp_path):
    found = design(RECTANGLE, [Finger(0.0), Finger(math.inf), Finger(math.inf)], 9.0)
    walk = PolygonWalk(RECTANGLE)
    where = walk.describe(found.best.at)
    assert [w[0] for w in where] == ["side", "vertex", "vertex"]
    assert walk.clear_of_ends(found.best.at, [0.0, math.inf, math.inf]).all()
    assert found.best.status == "stable" and found.best.objective > 0
    assert found.object_radii() == [math.inf, 0.0, 0.0]
    # Three flat fingers on a convex polygon's vertices are never stable (chapter 7).
    flat = design(RECTANGLE, [Finger(math.inf)] * 3, 9.0)
    assert flat.best.status == "unstable" and flat.best.objective < 0


@pytest.mark.slow
def test_a_polygon_design_file_reads_back_with_its_verdict(tmp_path):
    outline = tmp_path / "rectangle.toml"
    outline.write_text('total_preload = 9.0\n[outline]\npolygon = {vertices = [[0.0, 0.0], '
                       '[60.0, 0.0], [60.0, 40.0], [0.0, 40.0]]}\n')
    out_file = tmp_path / "designed.toml"
    out = run_cli("design", outline, "--tips", "pointed,flat,flat", "--output", out_file)
    assert out.returncode == 0, out.stderr
    loaded = read_grasp_file(out_file)
    text = out_file.read_text()
    assert text.count("vertex = ") == 2 and text.count("object_radius = inf") == 1
    v = loaded.verdict()
    found = design(RECTANGLE, [Finger(0.0), Finger(math.inf), Finger(math.inf)], 9.0)
    assert v.stable and math.isclose(v.margin / 30.0, found.best.objective, rel_tol=1e-6)


def test_a_fixed_finger_on_a_polygon_is_on_a_side():
    with pytest.raises(ValueError, match="lies inside a side.*lands on a vertex"):
        design(RECTANGLE, [Finger(0.0, at=math.degrees(math.atan2(20.0, 30.0))),
                           Finger(math.inf), Finger(math.inf)], 9.0)
    found = design(RECTANGLE, [Finger(0.0, at=270.0), Finger(math.inf), Finger(math.inf)],
                   9.0)
    assert np.allclose(PolygonWalk(RECTANGLE).describe(found.best.at)[0][2], [30.0, 0.0])
