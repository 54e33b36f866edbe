"""``analyze --tolerance``: the parsing of the tolerances, the report, the exit statuses."""

import json
import math

import pytest
from conftest import EXAMPLES, run_cli

from graspnb.grasp_file import GraspFileError, parse_tolerances


def test_units_and_relative_tolerances():
    t = parse_tolerances(["position=0.2mm", "normal=1deg", "radius=5%", "stiffness=2N/mm",
                          "preload=10%"])
    assert t.position == 0.2 and math.isclose(t.normal, math.radians(1))
    assert t.relative == {"radius", "preload"} and t.stiffness == 2.0
    assert parse_tolerances(["normal=0.01rad"]).normal == 0.01


@pytest.mark.parametrize("item, words", [
    ("posit=1", "did you mean 'position'"), ("normal=1", "give the unit"),
    ("radius=-1", ">= 0"), ("radius=nan", ">= 0"), ("preload=inf", ">= 0"),
    ("stiffness=100%", "below 100"), ("position=5%", "percentage"),
    ("normal=95deg", "90 degrees"), ("radius=3kg", "the unit is mm"), ("position", "FIELD=VALUE")])
@pytest.mark.parametrize("name", ["fig1_ffp_r50", "ellipsoid_six_flat"])
def test_bad_tolerances_are_one_line(item, words, name):
    with pytest.raises(GraspFileError, match=words):
        parse_tolerances([item])
    out = run_cli("analyze", EXAMPLES / f"{name}.toml", "--tolerance", item)
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and words in out.stderr


def test_repeated_field_and_counts():
    with pytest.raises(GraspFileError, match="twice"):
        parse_tolerances(["position=1", "position=2"])
    out = run_cli("analyze", EXAMPLES / "fig1_ffp_r50.toml", "--tolerance", "position=1",
                  "--samples", "100000000")
    assert out.returncode == 2 and "--samples" in out.stderr
    out = run_cli("analyze", EXAMPLES / "fig1_ffp_r50.toml", "--samples", "10")
    assert out.returncode == 2 and "--tolerance" in out.stderr


def test_long_runs_are_refused_with_an_estimate():
    out = run_cli("analyze", EXAMPLES / "ellipsoid_six_flat.toml", "--tolerance",
                  "position=1", "--samples", "5000000")
    assert out.returncode == 2 and "would take about" in out.stderr


@pytest.mark.slow
def test_report_text_and_json():
    args = ("analyze", EXAMPLES / "concave_tip.toml", "--tolerance", "position=0.2",
            "normal=1deg", "radius=5%", "preload=10%", "stiffness=20%", "--samples", "2000")
    out = run_cli(*args)
    assert out.returncode == 0
    assert "nearest failure: 0.41" in out.stdout and "Wilson interval" in out.stdout
    data = json.loads(run_cli(*args, "--json").stdout)["tolerance"]
    assert data["norm"] == "max" and data["sampled"]["samples"] == 2000
    assert data["nearest"]["within_tolerances"] is True
    assert data["nearest"]["fields"][0]["unit"] in ("mm", "deg", "N", "N/mm")


@pytest.mark.slow
def test_spatial_file():
    out = run_cli("analyze", EXAMPLES / "ellipsoid_six_flat.toml", "--tolerance",
                  "position=0.5", "normal=1deg", "--samples", "500", "--json")
    data = json.loads(out.stdout)["tolerance"]
    assert out.returncode == 0 and data["nearest"]["distance"] is not None
    assert 4.0 < data["nearest"]["distance"] < 5.5 and data["nearest"]["to"] == "unstable"


GRASP_FILES = sorted(EXAMPLES.glob("*.toml"))


@pytest.mark.slow
@pytest.mark.parametrize("path", GRASP_FILES, ids=[p.stem for p in GRASP_FILES])
def test_every_example_has_its_tolerance(path):
    """--tolerance on every example grasp file, planar and spatial: a distance where the
    verdict has a margin to lose (0 where it has none), and a sampled share with its
    interval around it."""
    from graspnb.grasp_file import read_grasp_file, tolerance

    loaded = read_grasp_file(path)
    found = tolerance(loaded, ["position=0.2", "normal=1deg", "radius=5%", "preload=10%",
                               "stiffness=20%"], 300)
    near, drawn = found["nearest"], found["sampled"]
    status = loaded.verdict().status
    if status in ("stable", "unstable"):
        assert near["distance"] is None or near["distance"] > 0
    else:
        assert near["distance"] == 0
    low, high = drawn["interval"]
    assert 0 <= low <= drawn["fraction"] <= high <= 1 and drawn["samples"] == 300


def test_the_perturbations_that_change_the_verdict_say_what_they_become():
    """A neutral grasp keeps its verdict under almost no perturbation: the report says how
    many became stable, unstable or not held (it said only "0 of 500 keep the verdict")."""
    args = ("analyze", EXAMPLES / "sphere_six_fingers.toml", "--tolerance", "position=0.2",
            "--samples", "500")
    data = json.loads(run_cli(*args, "--json").stdout)["tolerance"]["sampled"]
    assert set(data["became"]) == {"stable", "unstable", "not_held"}  # not its own verdict
    assert sum(data["became"].values()) == data["samples"] - data["kept"] > 0
    text = run_cli(*args).stdout
    shown = [line for line in text.splitlines() if "the others became" in line]
    assert len(shown) == 1 and f"{data['became']['unstable']:,} unstable" in shown[0]
    kept_all = run_cli("analyze", EXAMPLES / "fig1_ffp_r50.toml", "--tolerance",
                       "position=0.2", "--samples", "200")
    assert "the others became" not in kept_all.stdout
