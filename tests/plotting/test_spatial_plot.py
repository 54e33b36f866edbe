"""plot_spatial_grasp: orthographic views of a spatial grasp, checked through their Axes."""

import itertools
import logging

import matplotlib.pyplot as plt
import numpy as np
import pytest
from conftest import EXAMPLES
from matplotlib.lines import Line2D
from matplotlib.patches import FancyArrowPatch, Polygon
from matplotlib.text import Text

from graspnb import assess_many, plotting
from graspnb.grasp_file import read_grasp_file
from graspnb.model.spatial import SpatialGraspArray
from graspnb.studies import paper

AXIS = {"x": 0, "y": 1, "z": 2}


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def example(name):
    """An example file's grasp, verdict and outline's surface points (None without one)."""
    loaded = read_grasp_file(EXAMPLES / f"{name}.toml")
    outline = None if loaded.outline is None else loaded.outline.boundary_points(1500)
    return loaded.grasps, assess_many(loaded.grasps), outline


def antipodal(pairs, radius=25.0, scale=1.0, unloaded=False, finger_radius=5.0, seed=1):
    """Round fingers in antipodal pairs on a sphere (equal preloads balance), and one more,
    unloaded, on top when ``unloaded``."""
    d = np.random.default_rng(seed).normal(size=(pairs, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    points = np.vstack([d, -d, [[0.0, 0.0, 1.0]]] if unloaded else [d, -d]) * radius
    n = len(points)
    preload = np.full(n, 3.0)
    if unloaded:
        preload[-1] = 0.0
    return SpatialGraspArray((scale * points)[None], (-points / radius)[None],
                             np.full((1, n, 2), scale * finger_radius),
                             np.full((1, n, 2), scale * radius), np.full((1, n), 30.0),
                             preload[None])


def sphere_points(radius=25.0, scale=1.0, count=600):
    d = np.random.default_rng(0).normal(size=(count, 3))
    return scale * radius * d / np.linalg.norm(d, axis=1)[:, None]


def immobilised():
    """Seven rigid pointed fingers on a cube's faces whose wrenches positively span R^6
    (first-order form closure), their preloads the positive null vector."""
    rng = np.random.default_rng(0)
    while True:
        faces = rng.integers(0, 6, 7)
        points, normals = np.zeros((7, 3)), np.zeros((7, 3))
        for i, f in enumerate(faces):
            axis, sign = f // 2, 1 - 2 * (f % 2)
            points[i] = rng.uniform(-16.0, 16.0, 3)
            points[i, axis] = 20.0 * sign
            normals[i, axis] = -sign
        W = np.c_[normals, np.cross(points, normals)].T
        null = np.linalg.svd(W)[2][-1]
        if np.linalg.matrix_rank(W) == 6 and (np.all(null > 0.05) or np.all(null < -0.05)):
            break
    return SpatialGraspArray(points[None], normals[None], np.zeros((1, 7, 2)),
                             np.full((1, 7, 2), np.inf), np.full((1, 7), np.inf),
                             (3.0 * np.abs(null) / np.abs(null).max())[None])


def by_gid(ax, prefix):
    return [a for a in [*ax.patches, *ax.lines, *ax.texts]
            if (a.get_gid() or "").startswith(prefix)]


def projected(ax, points):
    u, v = ax.get_label()
    return np.asarray(points)[..., [AXIS[u], AXIS[v]]]


def inside_limits(ax, points2):
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    return bool(np.all((points2[:, 0] >= x0) & (points2[:, 0] <= x1) &
                       (points2[:, 1] >= y0) & (points2[:, 1] <= y1)))


def label_boxes(ax):
    """The window extents [px] of each number's circle and of its text, by contact."""
    renderer = ax.figure.canvas.get_renderer()
    labels = sorted(by_gid(ax, "label "), key=lambda t: int(t.get_gid().split()[1]))
    return ([t.get_bbox_patch().get_window_extent(renderer) for t in labels],
            [Text.get_window_extent(t, renderer) for t in labels])


def overlapping(a, b) -> bool:
    return min(a.x1, b.x1) - max(a.x0, b.x0) > 0 and min(a.y1, b.y1) - max(a.y0, b.y0) > 0


# --- the views -------------------------------------------------------------------------


def test_three_views_labelled_in_mm_with_equal_aspect_and_one_scale():
    grasps, verdict, outline = example("ellipsoid_six_flat")
    axes = plotting.plot_spatial_grasp(grasps, verdict, outline)
    assert [ax.get_label() for ax in axes] == ["xy", "xz", "yz"]
    assert [(ax.get_xlabel(), ax.get_ylabel()) for ax in axes] == [
        ("x [mm]", "y [mm]"), ("x [mm]", "z [mm]"), ("y [mm]", "z [mm]")]
    fig = axes[0].figure
    fig.canvas.draw()
    scales = []
    for ax in axes:
        assert ax.get_aspect() == 1.0
        box = ax.get_window_extent()
        sx = box.width / np.ptp(ax.get_xlim())
        sy = box.height / np.ptp(ax.get_ylim())
        assert sx == pytest.approx(sy, rel=1e-3)  # equal aspect as drawn
        scales.append(sx)
    # One scale for the views, to the per cent the layout leaves (docstring).
    assert max(scales) / min(scales) < 1.03
    assert fig.get_figwidth() == plotting.COLUMN_WIDTH


@pytest.mark.parametrize("width, grid", [(5.0, "third angle"), (4.0, "stacked")])
def test_three_views_make_a_third_angle_drawing_or_a_stack(width, grid):
    grasps, verdict, outline = example("ellipsoid_six_flat")
    top, front, side = plotting.plot_spatial_grasp(grasps, verdict, outline, width=width)
    t, f, s = (ax.get_position() for ax in (top, front, side))
    assert t.y0 > f.y1  # the top view above the front view
    if grid == "third angle":
        assert s.x0 > f.x1 and abs(s.y0 - f.y0) < 0.05  # the side view beside the front
    else:
        assert f.y0 > s.y1 and abs(s.x0 - f.x0) < 0.05  # stacked


@pytest.mark.parametrize("name", ["ellipsoid_six_flat", "ellipsoid_four_flat",
                                  "sphere_six_fingers", "fig1_ffp_spatial_r70"])
def test_limits_hold_every_contact_finger_and_the_silhouette(name):
    grasps, verdict, outline = example(name)
    for ax in plotting.plot_spatial_grasp(grasps, verdict, outline):
        assert inside_limits(ax, projected(ax, grasps.position[0]))
        for patch in ax.patches:
            if isinstance(patch, Polygon):
                assert inside_limits(ax, patch.get_xy()), patch.get_gid()
        if outline is not None:
            assert inside_limits(ax, projected(ax, outline))


def test_the_silhouette_is_the_hull_of_the_outline_seen_along_the_view():
    grasps, verdict, outline = example("ellipsoid_six_flat")
    for ax in plotting.plot_spatial_grasp(grasps, verdict, outline):
        (silhouette,) = by_gid(ax, "object")
        drawn = silhouette.get_xy()
        points = projected(ax, outline)
        # The hull's vertices are outline points, and it spans the projection.
        assert np.min(np.linalg.norm(points[:, None] - drawn[None], axis=2), axis=0).max() == 0
        np.testing.assert_allclose(drawn.min(axis=0), points.min(axis=0), atol=1e-9)
        np.testing.assert_allclose(drawn.max(axis=0), points.max(axis=0), atol=1e-9)


@pytest.mark.parametrize("name", ["ellipsoid_six_flat", "sphere_six_fingers",
                                  "fig1_ffp_spatial_r70"])
def test_one_finger_arrow_and_number_per_contact_in_each_view(name):
    grasps, verdict, outline = example(name)
    n = grasps.n_contacts
    for ax in plotting.plot_spatial_grasp(grasps, verdict, outline):
        for i in range(1, n + 1):
            assert len(by_gid(ax, f"finger {i}")) == 1
            assert len([a for a in by_gid(ax, f"force {i}") if a.get_gid() == f"force {i}"]) == 1
            (label,) = [t for t in by_gid(ax, "label ") if t.get_gid() == f"label {i}"]
            assert label.get_text() == str(i)
            assert label.get_fontsize() >= plotting.SMALLEST_FONT


def test_a_force_along_the_view_is_a_symbol_and_a_finger_behind_is_dashed():
    """Fingers 5 and 6 of the six-flat ellipsoid press at z = +20 and -20: seen from +z, 5
    pushes into the view in front of the object, 6 out of it from behind."""
    grasps, verdict, outline = example("ellipsoid_six_flat")
    top = plotting.plot_spatial_grasp(grasps, verdict, outline)[0]
    (force5,), (force6,) = by_gid(top, "force 5"), by_gid(top, "force 6")
    assert isinstance(force5, Line2D) and isinstance(force6, Line2D)
    assert force5.get_marker() is not force6.get_marker()
    (front,), (behind,) = by_gid(top, "finger 5"), by_gid(top, "finger 6")
    assert front.get_fill() and front.get_linestyle() == "solid"
    assert not behind.get_fill() and behind.get_linestyle() != "solid"
    assert behind.get_zorder() < front.get_zorder()  # what is in front hides what is behind
    (side_force,) = by_gid(top, "force 1")
    assert isinstance(side_force, FancyArrowPatch)


@pytest.mark.slow
@pytest.mark.parametrize("name, width", list(itertools.product(
    ["ellipsoid_six_flat", "sphere_six_fingers", "fig1_ffp_spatial_r70"], [5.0, 4.0])))
def test_numbers_do_not_overlap_each_other_and_stay_in_their_view(name, width):
    """Six fingers on an ellipsoid's axes: two of them meet in each view's centre."""
    grasps, verdict, outline = example(name)
    axes = plotting.plot_spatial_grasp(grasps, verdict, outline, width=width)
    axes[0].figure.canvas.draw()
    for ax in axes:
        circles, texts = label_boxes(ax)
        assert len(circles) == grasps.n_contacts
        for boxes in (circles, texts):
            for a, b in itertools.combinations(boxes, 2):
                assert not overlapping(a, b), ax.get_label()
        frame = ax.bbox
        for c in circles:
            assert frame.x0 - 0.5 <= c.x0 and c.x1 <= frame.x1 + 0.5
            assert frame.y0 - 0.5 <= c.y0 and c.y1 <= frame.y1 + 0.5


@pytest.mark.slow
@pytest.mark.parametrize("name", ["ellipsoid_six_flat", "fig1_ffp_spatial_r70"])
def test_book_and_phone_widths_keep_the_smallest_font(name):
    grasps, verdict, outline = example(name)
    for width in (plotting.COLUMN_WIDTH, 4.0):
        with plotting.style():
            axes = plotting.plot_spatial_grasp(grasps, verdict, outline, width=width)
            out = plotting.png(axes[0].figure)
        assert out.smallest_font >= plotting.SMALLEST_FONT
        w, h = out.shown
        assert width * plotting.DPI - 20 <= w <= width * plotting.DPI + 10  # tight crop
        assert h <= 3 * plotting.COLUMN_WIDTH * plotting.DPI


# --- the tips --------------------------------------------------------------------------


def side_finger(finger_radii):
    """One finger pressing down (-z) at O on a sphere of radius 20 mm, seen from the front
    (xz): its outline [mm]; the finger is above z = 0, the object below."""
    grasps = SpatialGraspArray([[[0.0, 0.0, 0.0]]], [[[0.0, 0.0, -1.0]]], [[finger_radii]],
                               [[[20.0, 20.0]]], [[30.0]], [[0.0]])
    (ax,) = plotting.plot_spatial_grasp(grasps, views=("xz",))
    (finger,) = by_gid(ax, "finger 1")
    return finger.get_xy()


def area(polygon):
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1)))


def test_a_pointed_finger_is_a_cone_with_its_apex_at_the_contact():
    outline = side_finger([0.0, 0.0])
    assert np.min(np.linalg.norm(outline, axis=1)) < 1e-9
    assert outline[:, 1].min() >= -1e-9  # all of it on the finger's side


def test_a_round_finger_is_drawn_at_its_radius():
    radius = 3.0
    outline = side_finger([radius, radius])
    arc = outline[outline[:, 1] < radius - 1e-6]  # the tip, below its sphere's centre
    # A polygon through points of the sphere (sampled every 10 degrees of its profile, so
    # the vertices that are not on the profile lie within 1 - cos 5 degrees of it).
    distance = np.hypot(arc[:, 0], arc[:, 1] - radius)
    assert np.all(distance <= radius * (1 + 1e-12))
    assert np.all(distance >= radius * np.cos(np.radians(5)))
    assert np.ptp(outline[:, 0]) == pytest.approx(2 * radius, rel=1e-12)


def test_a_flat_finger_is_a_plate_across_the_normal():
    outline = side_finger([np.inf, np.inf])
    face = outline[np.abs(outline[:, 1]) < 1e-9]
    assert np.ptp(face[:, 0]) == pytest.approx(np.ptp(outline[:, 0]))  # its face is its width
    assert np.ptp(outline[:, 0]) > np.ptp(outline[:, 1])  # wider across than deep


def test_a_concave_finger_is_a_cup_round_the_object():
    outline = side_finger([-40.0, -40.0])
    assert outline[:, 1].min() < 0  # its rim reaches past the contact, round the object
    hull = np.array(plotting._spatial._hull(outline))
    assert area(outline) < 0.97 * area(hull)  # hollow: not convex


# --- the motion ------------------------------------------------------------------------


def test_no_verdict_draws_no_motion_and_says_so():
    grasps, _, outline = example("ellipsoid_four_flat")
    axes = plotting.plot_spatial_grasp(grasps, outline=outline)
    assert not any(by_gid(ax, "mode") for ax in axes)
    (title,) = [t for t in axes[0].figure.texts if t.get_gid() == "title"]
    assert "no verdict" in title.get_text()


def test_the_least_stable_motion_is_drawn_at_the_stated_scale():
    """Four flat fingers: the object slides along its long axis (0.866, 0.5, 0) unresisted."""
    grasps, verdict, outline = example("ellipsoid_four_flat")
    axes = plotting.plot_spatial_grasp(grasps, verdict, outline, mode_scale=3.0)
    for ax in axes:
        (moved,), (still,) = by_gid(ax, "mode outline"), by_gid(ax, "object")
        shift = moved.get_xy()[:-1].mean(axis=0) - still.get_xy()[:-1].mean(axis=0)
        np.testing.assert_allclose(shift, projected(ax, 3.0 * verdict.modes[0][:3, 0]),
                                   atol=1e-6)
    legend = axes[0].figure.legends[0]
    assert any("3 mm" in t.get_text() for t in legend.get_texts())


def test_an_immobilised_grasp_is_drawn_without_a_motion():
    grasps = immobilised()
    verdict = assess_many(grasps)
    assert verdict.status[0] == "immobilised" and verdict.dof[0] == 0
    axes = plotting.plot_spatial_grasp(grasps, verdict, sphere_points(20.0))
    assert not any(by_gid(ax, "mode") for ax in axes)
    (title,) = [t for t in axes[0].figure.texts if t.get_gid() == "title"]
    assert title.get_text().startswith("immobilised")


def test_without_an_outline_the_surface_is_drawn_at_each_contact_and_the_title_says_so():
    grasps, verdict, _ = example("fig1_ffp_spatial_r70")
    axes = plotting.plot_spatial_grasp(grasps, verdict)
    for ax in axes:
        assert len(by_gid(ax, "object")) == grasps.n_contacts
    (title,) = [t for t in axes[0].figure.texts if t.get_gid() == "title"]
    assert "contacts only" in title.get_text().replace("\n", " ")


def test_an_outline_object_gives_its_boundary_points():
    class Sphere:
        def boundary_points(self, count):
            return sphere_points(25.0, count=count)

    grasps, verdict, _ = example("sphere_six_fingers")
    axes = plotting.plot_spatial_grasp(grasps, verdict, Sphere())
    (silhouette,) = by_gid(axes[0], "object")
    farthest = np.hypot(*sphere_points(25.0, count=1500)[:, :2].T).max()
    assert np.hypot(*silhouette.get_xy().T).max() == farthest


# --- sizes -----------------------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("n", [1, 2, 3, 7, 50])
def test_one_to_fifty_contacts(n):
    grasps = antipodal(n // 2, unloaded=n % 2 == 1)
    assert grasps.n_contacts == n
    axes = plotting.plot_spatial_grasp(grasps, assess_many(grasps),
                                       None if n == 1 else sphere_points())
    axes[0].figure.canvas.draw()
    for ax in axes:
        assert len(by_gid(ax, "label ")) == n
        assert np.all(np.isfinite([*ax.get_xlim(), *ax.get_ylim()]))
        assert inside_limits(ax, projected(ax, grasps.position[0]))


@pytest.mark.slow
@pytest.mark.parametrize("scale", [1e6 / 25, 1e-6 / 25])
def test_huge_and_tiny_grasps_are_drawn_with_finite_limits_and_no_warning(scale, caplog):
    grasps = antipodal(3, scale=scale)
    with caplog.at_level(logging.WARNING):
        with plotting.style():
            axes = plotting.plot_spatial_grasp(grasps, assess_many(grasps),
                                               sphere_points(scale=scale))
            plotting.png(axes[0].figure)
    assert not caplog.records  # matplotlib logs, not warns, about limits it ignores
    for ax in axes:
        limits = np.array([*ax.get_xlim(), *ax.get_ylim()])
        assert np.all(np.isfinite(limits))
        assert inside_limits(ax, projected(ax, grasps.position[0]))
        assert np.ptp(ax.get_xlim()) < 10 * 25 * scale


def test_other_views_and_a_given_figure():
    grasps, verdict, outline = example("ellipsoid_six_flat")
    fig = plt.figure(figsize=(5.0, 4.0))
    axes = plotting.plot_spatial_grasp(grasps, verdict, outline, fig=fig, views=("zy", "yx"))
    assert [ax.get_label() for ax in axes] == ["zy", "yx"]
    assert axes[0].figure is fig and tuple(fig.get_size_inches()) == (5.0, 4.0)
    assert (axes[0].get_xlabel(), axes[0].get_ylabel()) == ("z [mm]", "y [mm]")
    left, right = (ax.get_position() for ax in axes)
    assert right.x0 > left.x1  # side by side: the grid that draws them largest in 5 x 4


def test_a_figure_too_small_for_the_views_is_refused():
    grasps, verdict, outline = example("ellipsoid_six_flat")
    with pytest.raises(ValueError, match="fig is too small"):
        plotting.plot_spatial_grasp(grasps, verdict, outline, fig=plt.figure(figsize=(2, 1.5)))


# --- bad arguments ---------------------------------------------------------------------


def bad_calls():
    from graspnb.model.stability import assess_many

    grasps, verdict, outline = example("ellipsoid_six_flat")
    planar = paper.fig1_grasp("ffp")
    return {
        "planar grasp": ((planar,), {}, "grasps"),
        "grasps not a grasp": (("grasp.toml",), {}, "grasps"),
        "outline (k, 2)": ((grasps,), {"outline": outline[:, :2]}, "outline"),
        "outline of 3 points": ((grasps,), {"outline": outline[:3]}, "outline"),
        "outline with nan": ((grasps,), {"outline": np.full((10, 3), np.nan)}, "outline"),
        "unknown view": ((grasps,), {"views": ("xy", "xw")}, "views"),
        "repeated view": ((grasps,), {"views": ("xy", "xy")}, "views"),
        "four views": ((grasps,), {"views": ("xy", "xz", "yz", "zx")}, "views"),
        "no views": ((grasps,), {"views": ()}, "views"),
        "planar verdict": ((grasps, assess_many(planar.as_array())), {}, "verdict"),
        "negative mode_scale": ((grasps, verdict), {"mode_scale": -1.0}, "mode_scale"),
        "nan mode_scale": ((grasps, verdict), {"mode_scale": float("nan")}, "mode_scale"),
        "index out of range": ((grasps,), {"index": 1}, "index"),
        "index a float": ((grasps,), {"index": 0.0}, "index"),
        "figure with axes": ((grasps,), {"fig": plt.subplots()[0]}, "fig"),
        "too wide": ((grasps,), {"width": 8.0}, "width"),
    }


@pytest.mark.parametrize("case", list(bad_calls()))
def test_bad_arguments_are_refused_in_one_line_naming_the_argument(case):
    args, kwargs, name = bad_calls()[case]
    before = plt.get_fignums()
    with pytest.raises(ValueError, match=name) as err:
        plotting.plot_spatial_grasp(*args, **kwargs)
    assert "\n" not in str(err.value)
    assert plt.get_fignums() == before  # no figure left behind
