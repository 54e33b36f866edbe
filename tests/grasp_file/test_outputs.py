"""What analyze writes beside the report: the drawing (never over an input) and the
dynamic check."""

import json

import pytest
from conftest import EXAMPLES, fig1_text, run_cli, write

from graspnb import grasp_file

PNG = b"\x89PNG\r\n\x1a\n"


def test_plot_writes_a_png_and_says_so(tmp_path):
    target = tmp_path / "grasp.png"
    out = run_cli("analyze", EXAMPLES / "concave_tip.toml", "--plot", target)
    assert out.returncode == 0, out.stderr
    assert target.read_bytes()[:8] == PNG
    assert f"plot written to {target}" in out.stderr
    assert "drawn at the contacts only" in out.stderr  # the file gives no outline


@pytest.mark.parametrize("suffix, magic", [(".svg", b"<?xml"), (".pdf", b"%PDF")])
def test_plot_writes_the_format_of_its_suffix(tmp_path, suffix, magic):
    target = tmp_path / f"grasp{suffix}"
    assert run_cli("analyze", EXAMPLES / "fig1_ffp_r50.toml", "--plot", target).returncode == 0
    assert target.read_bytes().startswith(magic)


def test_plot_never_writes_over_the_grasp_file(tmp_path):
    """Found: `cp fig1_ffp_r50.toml g.png; analyze g.png --plot g.png` exited 0 and the grasp
    file was a PNG."""
    for name in ("g.png", "g.svg"):
        path = write(tmp_path, (EXAMPLES / "fig1_ffp_r50.toml").read_text(), name)
        before = path.read_bytes()
        out = run_cli("analyze", path, "--plot", path)
        assert out.returncode == 2 and "is the input file" in out.stderr
        assert path.read_bytes() == before


@pytest.mark.parametrize("target, words", [
    ("", "give a file name"), ("-", "give a file name"), (".", "is a directory"),
    ("/dev/full", "must end in"), ("grasp", "must end in"), ("grasp.jpeg", "must end in"),
    ("no/such/folder/grasp.png", "does not exist"),
])
def test_plot_refuses_a_path_it_would_not_write_exactly(tmp_path, monkeypatch, target, words):
    """Found: --plot '', a directory, - and /dev/full each wrote a .png somewhere else."""
    monkeypatch.chdir(tmp_path)
    out = run_cli("analyze", EXAMPLES / "fig1_ffp_r50.toml", "--plot", target)
    assert out.returncode == 2 and words in out.stderr and out.stderr.count("\n") == 1
    assert out.stdout == "" and list(tmp_path.iterdir()) == []


def test_plot_draws_the_outline_of_the_file(tmp_path):
    target = tmp_path / "ellipse.png"
    out = run_cli("analyze", EXAMPLES / "ellipse_three_fingers.toml", "--plot", target)
    assert out.returncode == 0 and "contacts only" not in out.stderr
    assert target.read_bytes()[:8] == PNG


@pytest.mark.slow
@pytest.mark.parametrize("name", ["fig1_ffp_r50.toml", "concave_tip.toml"])
def test_simulation_confirms_the_verdict(name):
    """The force model's slow mode: its sign is the verdict, and with the object's mass
    matrix m diag(1, 1, L^2) about the centroid, m lambda is the static margin itself."""
    out = run_cli("analyze", EXAMPLES / name, "--simulate", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    simulation = report["simulation"]
    assert simulation["agrees"] is True
    assert (simulation["eigenvalue"] > 0) == report["stable"]
    # The record's fit resolves lambda to about 2e-6 relative on these grasps.
    assert simulation["mass"] * simulation["eigenvalue"] == pytest.approx(report["margin"],
                                                                          rel=1e-5)
    text = grasp_file.format_report(report, grasp_file.read_grasp_file(EXAMPLES / name))
    assert "slow-mode eigenvalue" in text and "agrees with" in text


@pytest.mark.slow
def test_simulation_calls_the_frictionless_pinch_marginal_not_stable():
    """Found: the pointed pinch of the paper's Fig. 6, which slides freely along its fingers
    (K has the eigenvalue 0), was called stable by --simulate from a slow-mode eigenvalue of
    1e-9 1/ms^2 that lies within its own noise, and said to disagree with the static
    verdict, marginal."""
    out = run_cli("analyze", EXAMPLES / "fig6_pinch_pointed.toml", "--simulate", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    simulation = report["simulation"]
    # Statically an exact symmetry (neutral); simulated, a slow mode of zero eigenvalue.
    assert report["status"] == "neutral (symmetry)"
    assert simulation["stable"] is False and simulation["agrees"] is True
    assert simulation["status"] == "marginal"
    assert abs(simulation["mass"] * simulation["eigenvalue"]) <= 3.0 * simulation["noise"]
    text = grasp_file.format_report(report)
    assert "(marginal: zero within its noise" in text and "agrees with" in text


def test_rigid_contacts_cannot_be_simulated(tmp_path):
    text = fig1_text(stiffness1="inf", stiffness2="inf", stiffness3="inf")
    out = run_cli("analyze", write(tmp_path, text), "--simulate")
    assert out.returncode == 1 and "simulation: not run" in out.stdout
    report = json.loads(run_cli("analyze", write(tmp_path, text), "--json").stdout)
    assert report["rigid_contacts"] == [1, 2, 3] and report["dof"] == 1


# --- --plot of a spatial file ----------------------------------------------------------------


def test_plot_draws_a_spatial_file_in_three_views(tmp_path):
    """`analyze ellipsoid_six_flat.toml --plot out.png` through the command line's main."""
    import io

    from PIL import Image

    from graspnb import cli, plotting

    target = tmp_path / "out.png"
    assert cli.main(["analyze", str(EXAMPLES / "ellipsoid_six_flat.toml"), "--plot",
                     str(target)]) == 0
    data = target.read_bytes()
    assert data[:8] == PNG
    with Image.open(io.BytesIO(data)) as image:
        image.load()  # decodes
        width, height = image.size
    # The book's column at its resolution, cropped tight with savefig's 0.1 inch pad on each
    # side; the views as tall as they need.
    assert abs(width - plotting.COLUMN_WIDTH * plotting.DPI) <= 0.2 * plotting.DPI + 1
    assert 300 <= height <= 3 * plotting.COLUMN_WIDTH * plotting.DPI


@pytest.mark.parametrize("suffix, magic", [(".svg", b"<?xml"), (".pdf", b"%PDF")])
@pytest.mark.parametrize("name", ["ellipsoid_four_flat", "fig1_ffp_spatial_r70"])
def test_plot_writes_a_spatial_file_in_the_format_of_its_suffix(tmp_path, name, suffix, magic):
    """fig1_ffp_spatial_r70 has no [ellipsoid]: its object is drawn at the contacts only."""
    target = tmp_path / f"grasp{suffix}"
    out = run_cli("analyze", EXAMPLES / f"{name}.toml", "--plot", target)
    assert out.returncode == 0, out.stderr
    assert f"plot written to {target}" in out.stderr
    assert target.read_bytes().startswith(magic)


def test_plot_refuses_a_bad_path_for_a_spatial_file_before_any_work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = run_cli("analyze", EXAMPLES / "sphere_six_fingers.toml", "--plot", "grasp.jpeg")
    assert out.returncode == 2 and "must end in" in out.stderr and out.stderr.count("\n") == 1
    assert out.stdout == "" and list(tmp_path.iterdir()) == []


def test_the_spatial_drawing_uses_the_verdict_and_the_ellipsoid():
    import matplotlib.pyplot as plt

    from graspnb.grasp_file._outputs import _spatial_drawing

    loaded = grasp_file.read_grasp_file(EXAMPLES / "ellipsoid_four_flat.toml")
    fig = _spatial_drawing(loaded)
    try:
        (title,) = [t for t in fig.texts if t.get_gid() == "title"]
        text = title.get_text().replace("\n", " ")
        assert loaded.name in text and "neutral (symmetry): margin" in text
        assert "contacts only" not in text  # the [ellipsoid] is the outline
        assert any(a.get_gid() == "mode outline" for a in fig.axes[0].patches)
    finally:
        plt.close(fig)


def test_the_drawn_outline_lies_on_the_ellipsoid_and_reaches_its_axes():
    import numpy as np

    from graspnb.model.outlines import Ellipsoid

    semi = np.array([40.0, 30.0, 20.0])
    c, s = np.cos(0.5), np.sin(0.5)
    axes = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    centre = np.array([1.0, -2.0, 3.0])
    points = Ellipsoid(semi, axes, centre).boundary_points(2000)
    body = (points - centre) @ axes.T / semi  # on the unit sphere
    np.testing.assert_allclose(np.linalg.norm(body, axis=1), 1.0, rtol=1e-12)
    # Spread over the surface: out to within 2 per cent of each semi-axis both ways.
    assert np.all(body.min(axis=0) < -0.98) and np.all(body.max(axis=0) > 0.98)
