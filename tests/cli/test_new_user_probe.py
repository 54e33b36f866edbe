"""A new user's probe of the planar and spatial surfaces: every defect it found, as a test.

Each case was found by an independent probe of the command line and the library with bad,
huge, tiny and inconsistent input in both dimensions, and fails on the code before its fix.
"""

import json
import math
import os

import pytest
from conftest import EXAMPLES, run_cli, write

from graspnb import grasp_file

ELLIPSE = "[outline]\nellipse = {centre = [0.0, 0.0], axes = [40.0, 25.0]}\n\n"
SPHERE = "[outline]\nsphere = {centre = [0.0, 0.0, 0.0], radius = 25.0}\n\n"


def _tip(at, extra="", radius="0.0", preload="3.0") -> str:
    at = repr(at) if not isinstance(at, list) else f"[{at[0]!r}, {at[1]!r}]"
    return (f"[[contact]]\nat = {at}\n{extra}finger_radius = {radius}\nstiffness = 30.0\n"
            f"preload = {preload}\n\n")


def one_line(out) -> bool:
    return out.stderr.count("\n") == 1 and "Traceback" not in out.stderr


@pytest.mark.parametrize("text", [
    ELLIPSE + _tip(90) + _tip(0, "point = [0.0, -25.0]\nnormal = [0.0, 1.0]\n"
                               "object_radius = 64.0\n"),
    SPHERE + _tip([0, 90], radius="5.0") + _tip([0, 0], "point = [0.0, 0.0, -25.0]\n"
                                                "normal = [0.0, 0.0, 1.0]\n", radius="5.0"),
])
def test_at_with_a_point_elsewhere_is_refused(tmp_path, text):
    """Found: a contact with at = 0 and a point at the bottom was analysed at the bottom,
    while the report said it was placed at 0 degrees (silently wrong)."""
    out = run_cli("analyze", write(tmp_path, text))
    assert out.returncode == 2 and one_line(out)
    assert "contact 2: point: is" in out.stderr and "places the contact at" in out.stderr


@pytest.mark.parametrize("outline", [
    "ellipse = {axes = [1.0, 1e-300]}", "ellipse = {axes = [1e200, 1e-200]}",
    "superellipse = {axes = [1e200, 1e-200], exponent = 4.0}",
])
def test_an_outline_too_thin_for_float64_is_refused(tmp_path, outline):
    """Found: ZeroDivisionError (exit 3) for an ellipse of axes (1, 1e-300)."""
    out = run_cli("analyze", write(tmp_path, f"[outline]\n{outline}\n\n" + _tip(45)))
    assert out.returncode == 2 and one_line(out) and "within a ratio of" in out.stderr


def test_a_spatial_outline_too_thin_is_refused(tmp_path):
    text = "[outline]\nellipsoid = {semi_axes = [1e100, 1e-100, 1.0]}\n\n" + _tip([45, 10])
    out = run_cli("analyze", write(tmp_path, text))
    assert out.returncode == 2 and one_line(out) and "outline.ellipsoid" in out.stderr


@pytest.mark.parametrize("name", ["fig1_ffp_r50", "fig1_ffp_spatial_r70"])
@pytest.mark.parametrize("option", [["--total", "1e160"], ["--contact", "1", "--preload", "1e200"]])
def test_balance_beyond_the_largest_preload_is_refused(name, option):
    """Found: --total 1e160 ended in an internal error (exit 3) after overflow warnings."""
    out = run_cli("balance", EXAMPLES / f"{name}.toml", *option)
    assert out.returncode == 2 and one_line(out) and "give at most 1e+150 N" in out.stderr


def test_balance_at_a_huge_scale_is_exact():
    out = run_cli("balance", EXAMPLES / "fig1_ffp_r50.toml", "--total", "1e149", "--json")
    assert out.returncode == 0 and out.stderr == ""
    data = json.loads(out.stdout)
    assert math.isclose(sum(data["preloads"]), 1e149, rel_tol=1e-12)
    assert data["residual"] < 1e-12


@pytest.mark.parametrize("name", ["fig1_ffp_r50", "ellipsoid_six_flat"])
def test_preloads_near_the_largest_float_are_refused(tmp_path, name):
    """Found: preloads of 1.67e307 N (what balance --total 1e308 wrote) ended in
    "Eigenvalues did not converge" without naming the file, and in the plane in a NaN row."""
    text = (EXAMPLES / f"{name}.toml").read_text()
    text = "\n".join(line.split("#")[0].replace("preload = 3.0", "preload = 1.6e307")
                     for line in text.splitlines())
    out = run_cli("analyze", write(tmp_path, text))
    assert out.returncode == 2 and one_line(out)
    assert "contact 1: preload: 1.6e+307 N is more than 1e+150 N" in out.stderr


def test_a_large_spatial_drawing_is_refused_with_its_estimate(tmp_path):
    """Found: --plot of 10,000 spatial contacts ran for minutes and grew past 1.9 GB (the
    numbers were placed clear of each other, a cost that grows as the square)."""
    lines = []
    for i in range(7000):
        t = 2 * math.pi * i / 7000
        lines += ["[[contact]]", f"point = [{25 * math.cos(t)!r}, {25 * math.sin(t)!r}, 0.0]",
                  f"normal = [{-math.cos(t)!r}, {-math.sin(t)!r}, 0.0]",
                  "finger_radius = 5.0", "object_radius = 25.0", "stiffness = 30.0",
                  "preload = 1.0"]
    path = write(tmp_path, "\n".join(lines) + "\n")
    out = run_cli("analyze", path, "--plot", tmp_path / "out.png")
    assert out.returncode == 2 and one_line(out) and "would take about" in out.stderr
    assert not (tmp_path / "out.png").exists()


@pytest.mark.slow
def test_a_drawing_of_many_contacts_leaves_out_their_numbers():
    import matplotlib.pyplot as plt
    import numpy as np

    from graspnb import plotting
    from graspnb.model.spatial import SpatialGraspArray

    n = 80
    t = 2 * np.pi * np.arange(n) / n
    p = 25 * np.stack([np.cos(t), np.sin(t), np.zeros(n)], axis=-1)
    g = SpatialGraspArray(p[None], -p[None] / 25, np.full((1, n, 2), 5.0),
                          np.full((1, n, 2), 25.0), np.full((1, n), 30.0), np.ones((1, n)))
    axes = plotting.plot_spatial_grasp(g)
    try:
        texts = [t for ax in axes for t in ax.texts if (t.get_gid() or "").startswith("label")]
        title = " ".join(t.get_text() for t in axes[0].figure.texts) + \
            axes[0].figure.get_suptitle()
        assert texts == [] and "contacts not numbered: more than 60" in " ".join(title.split())
    finally:
        plt.close("all")


def test_critical_on_a_grasp_marginal_everywhere_is_no_answer():
    """Found: exit 2 with "the verdict changes 73 times on the grid of family 0 (more than
    max_boundaries=64)", no file named, and --json printed nothing. Since the zero
    directions are classified (the pinch's slide is a symmetry at every radius), the
    verdict no longer flips on rounding: it is undecided everywhere, which is no answer."""
    path = EXAMPLES / "fig6_pinch_pointed.toml"
    out = run_cli("analyze", path, "--critical", "contact.1.finger_radius", "--json")
    assert out.returncode == 1 and str(path) in out.stderr
    assert "undecided for every valid value" in out.stderr
    assert "family 0" not in out.stderr and "max_boundaries" not in out.stderr
    data = json.loads(out.stdout)
    assert data["critical"] is None
    assert "undecided for every valid value" in data["critical_reason"]


def test_placed_contacts_are_exact_at_a_tolerance_of_zero():
    """Found: geometry_tolerance = 0 refused contacts that graspnb itself placed with at."""
    text = ("geometry_tolerance = 0.0\n" + ELLIPSE + _tip(160.15830006718706)
            + _tip(19.841699932812942) + _tip(270, preload="4.0713068625"))
    loaded = grasp_file.parse_grasp(text)
    assert len(loaded.placed) == 3


NOTCHED = ("[outline]\npolygon = {vertices = [[0.0, 0.0], [40.0, 0.0], [40.0, 10.0], "
           "[10.0, 10.0], [10.0, 40.0], [0.0, 40.0]]}\n\n")


@pytest.mark.parametrize("contact", [
    "[[contact]]\nvertex = 4\nnormal = [-1.0, -1.0]\n",
    "[[contact]]\npoint = [10.0, 10.0]\nnormal = [-1.0, -1.0]\nobject_radius = 0.0\n",
])
def test_a_notch_is_outside_the_model_in_one_clear_line(contact):
    """Found: "object_radius: is -0, but the outline's (polygon) there is -0 (off by 3.14)"."""
    text = NOTCHED + contact + "finger_radius = 5.0\nstiffness = 30.0\npreload = 3.0\n"
    with pytest.raises(grasp_file.GraspFileError, match="notch of the outline") as caught:
        grasp_file.parse_grasp(text, require_equilibrium=False)
    assert "-0" not in str(caught.value)


def test_a_far_grasp_out_of_balance_shows_the_wrench_that_is_not_zero(tmp_path):
    """Found: "net wrench (F_x, F_y, M_O) about O = (0, 0, 0) N, N, N mm, relative residual
    4.85e-02": about O, 1.2e140 mm away, the moment's digits were lost."""
    contacts = [((-3.484897420681614, 0.1606882763597674, -0.9870052065924105), 4.494),
                ((3.868391613924844, -0.1606882763597674, 0.9870052065924105), 4.494),
                ((-29.452136365990103, 0.5347014655892233, 0.8450410301853613), 1.1427),
                ((-2.880441992489885, -0.5347014655892233, -0.8450410301853613), 1.1427)]
    text = "".join(f"[[contact]]\npoint = [{x!r}, 1.2e+140]\nnormal = [{nx!r}, {ny!r}]\n"
                   f"finger_radius = 0.0\nobject_radius = 50.0\nstiffness = 30.0\n"
                   f"preload = {f!r}\n" for (x, nx, ny), f in contacts)
    out = run_cli("analyze", write(tmp_path, text))
    assert out.returncode == 2 and one_line(out)
    assert "about the contacts' centroid = (0, 0, 6.9" in out.stderr


def test_one_contact_is_named_contact_not_contacts():
    text = "[[contact]]\npoint = [0.0, 0.0]\nnormal = [0.0, 1.0]\nfinger_radius = 0.0\n" \
           "object_radius = inf\nstiffness = 30.0\npreload = 3.0\n"
    with pytest.raises(grasp_file.GraspFileError) as caught:
        grasp_file.parse_grasp(text, "one.toml")
    assert str(caught.value).startswith("one.toml: contact 1: preload:")


def test_an_edge_is_named_with_its_article():
    text = ("[outline]\nbox = {centre = [0.0, 0.0, 0.0], sides = [20.0, 20.0, 20.0]}\n\n"
            + _tip([45.0, 0.0], radius="inf"))
    with pytest.raises(grasp_file.GraspFileError, match="lands on an edge of the outline"):
        grasp_file.parse_grasp(text, require_equilibrium=False)


def test_an_output_through_a_dangling_link_says_where_it_points(tmp_path):
    link = tmp_path / "new.toml"
    os.symlink(tmp_path / "missing" / "target.toml", link)
    out = run_cli("balance", EXAMPLES / "fig1_ffp_r50.toml", "--output", link)
    assert out.returncode == 2 and one_line(out) and "is a link to" in out.stderr


def test_analyze_of_an_unbalanced_file_read_for_balance_names_the_file():
    """Found: analyze(parse_grasp(text, require_equilibrium=False)) raised a bare ValueError
    from the model, naming no file."""
    text = (EXAMPLES / "fig1_ffp_r50.toml").read_text().replace("preload = 3.0", "preload = 4.0",
                                                                1)
    loaded = grasp_file.parse_grasp(text, "unbalanced.toml", require_equilibrium=False)
    with pytest.raises(grasp_file.GraspFileError, match="unbalanced.toml: contacts 1-3: preload"):
        grasp_file.analyze(loaded)
