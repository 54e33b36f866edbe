"""``design OUTLINE.toml``: a new user's probe with bad, huge, tiny and inconsistent outline
files in both dimensions, each a one-line error (exit 2) or a grasp file that reads back."""

import json
import math

import pytest
from conftest import EXAMPLES, run_cli, write

from graspnb.grasp_file import read_grasp_file

ELLIPSE = "total_preload = 9.0\n[outline]\nellipse = {axes = [40.0, 25.0]}\n"
SPHERE = "total_preload = 18.0\n[outline]\nsphere = {radius = 20.0}\n"
RECTANGLE = ("total_preload = 9.0\n[outline]\npolygon = {vertices = [[0.0, 0.0], [60.0, 0.0], "
             "[60.0, 40.0], [0.0, 40.0]]}\n")
FINGER = "[[contact]]\nfinger_radius = {radius}\n{extra}"
SIX = ("--tips", "pointed,pointed,pointed,pointed,pointed,pointed")


def one_line(out) -> bool:
    return out.returncode == 2 and out.stderr.count("\n") == 1 and "Traceback" not in out.stderr


@pytest.mark.parametrize("text, args, words", [
    (ELLIPSE.replace("9.0", "-9.0"), ("--tips", "0,0,0"), "total_preload: must be a number > 0"),
    (ELLIPSE.replace("40.0", "0.0"), ("--tips", "0,0,0"), "axes must be 2 finite numbers > 0"),
    (ELLIPSE + FINGER.format(radius='"flat"', extra=""), (), "got a string 'flat'"),
    ("stiffness = inf\n" + ELLIPSE, ("--tips", "0,0,0"), "every finger is rigid"),
    (ELLIPSE + FINGER.format(radius="0.0", extra="at = [30.0, 10.0]\n") * 3, (),
     "must be a polar angle [degrees] for a planar outline"),
    (SPHERE + FINGER.format(radius="0.0", extra="at = 30.0\n") * 6, (),
     "must be [azimuth, elevation] [degrees] for a spatial outline"),
    (SPHERE + FINGER.format(radius="0.0", extra="") * 2, ("--tips", "0,0,0"),
     "--tips gives 3 tips for the file's 2 contacts"),
    (ELLIPSE, ("--tips", "pointed"), "none of 2048 placements balances"),
    (ELLIPSE, ("--tips", ",".join(["0"] * 13)), "give 1 to 12 tips"),
    (ELLIPSE, ("--tips", "round:-2,0,0"), "a tip radius must be > 0"),
    ("colour = 1\n" + ELLIPSE, ("--tips", "0,0,0"), "unknown key at the top level"),
    (SPHERE.replace("18.0", "1e300"), SIX, "total_preload must be between"),
    (SPHERE.replace("18.0", "1e-300"), SIX, "total_preload must be between"),
    ("[outline]\nbox = {sides = [10.0, 20.0, 30.0]}\n", SIX, "not a box"),
    ("[outline]\ncylinder = {radius = 10.0, length = 30.0, axis = [0.0, 0.0, 1.0]}\n", SIX,
     "not a cylinder"),
    (RECTANGLE.replace("[60.0, 40.0]", "[0.0, 40.0], [60.0, 40.0]"), ("--tips", "0,inf,inf"),
     "simple polygon"),
    (RECTANGLE.replace("[60.0, 40.0], [0.0, 40.0]", "[60.0, 40.0, 1.0]"), ("--tips", "0,0,0"),
     "at least 3 points [x, y]"),
    (RECTANGLE + FINGER.format(radius="0.0", extra=f"at = {math.degrees(math.atan2(2, 3))!r}\n")
     + FINGER.format(radius="inf", extra="") * 2, (), "lands on a vertex"),
    (RECTANGLE.replace("[0.0, 40.0]]", ", ".join(
        f"[{-1.0 - k * 1e-3!r}, {40.0 - k * 8e-3!r}]" for k in range(5000)) + "]"),
     ("--tips", "0,inf,inf"), "at most 5000 vertices"),
])
def test_bad_outline_files_are_one_line(tmp_path, text, args, words):
    out = run_cli("design", write(tmp_path, text, "outline.toml"), *args)
    assert one_line(out) and words in out.stderr, out.stderr


@pytest.mark.slow
@pytest.mark.parametrize("scale", [1e-6, 1.0, 1e8], ids=["tiny", "mm", "huge"])
def test_a_polygon_at_any_scale_gives_a_file_that_reads_back(tmp_path, scale):
    """The same rectangle shrunk or grown: the designed file reads back to the verdict it
    reports (the fixed preload makes a tiny object unstable and a huge one barely stable)."""
    text = RECTANGLE
    for v in ("60.0", "40.0"):
        text = text.replace(v, repr(float(v) * scale))
    out_file = tmp_path / "designed.toml"
    out = run_cli("design", write(tmp_path, text, "outline.toml"), "--tips", "0,inf,inf",
                  "--output", out_file)
    assert out.returncode == 0, out.stderr
    verdict = read_grasp_file(out_file).verdict()
    assert ("(stable)" in out.stdout) == verdict.stable
    assert verdict.stable == (scale >= 1.0)


def test_the_output_never_overwrites_the_outline(tmp_path):
    path = write(tmp_path, ELLIPSE, "outline.toml")
    out = run_cli("design", path, "--tips", "0,0,0", "--output", path)
    assert one_line(out) and "is the input file" in out.stderr
    assert path.read_text() == ELLIPSE


OUTLINE_FILES = sorted((EXAMPLES / "outlines").glob("*.toml"))


@pytest.mark.slow
@pytest.mark.parametrize("path", OUTLINE_FILES, ids=[p.stem for p in OUTLINE_FILES])
def test_every_outline_example_designs_to_a_file_with_its_verdict(tmp_path, path):
    out_file = tmp_path / "designed.toml"
    out = run_cli("design", path, "--output", out_file, "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    verdict = read_grasp_file(out_file).verdict()
    assert verdict.status == report["status"]
    assert math.isclose(verdict.margin, report["margin"], rel_tol=1e-9, abs_tol=1e-12)
    symmetric = any(word in path.name for word in ("circle", "sphere"))
    assert verdict.status == ("neutral (symmetry)" if symmetric else "stable")


def test_the_outline_examples_cover_every_kind_design_takes():
    from graspnb.grasp_file._design import read_outline_file
    from graspnb.studies.design import KINDS

    kinds = {read_outline_file(p)[0].kind for p in OUTLINE_FILES}
    assert kinds == set(KINDS)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["ellipse_three", "quadrilateral_three"])
def test_the_tolerance_objective_reports_the_files_own_tolerance(tmp_path, name):
    """Found: when the most tolerant basin was not the first, the report gave its margin as
    its tolerance (0.0076 for a file whose nearest failure is at 1.42 tolerances)."""
    items = ("--tolerance", "position=0.2", "normal=1deg")
    path, out_file = EXAMPLES / "outlines" / f"{name}.toml", tmp_path / "designed.toml"
    out = run_cli("design", path, "--objective", "tolerance", *items, "--output", out_file,
                  "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    checked = json.loads(run_cli("analyze", out_file, *items, "--json").stdout)["tolerance"]
    assert math.isclose(report["value"], checked["nearest"]["distance"], rel_tol=1e-3)
    assert report["value"] == report["tolerance"]
    by_margin = run_cli("design", path, "--output", tmp_path / "margin.toml")
    assert by_margin.returncode == 0
    margin_best = json.loads(run_cli("analyze", tmp_path / "margin.toml", *items,
                                     "--json").stdout)["tolerance"]["nearest"]["distance"]
    assert report["value"] >= margin_best * (1 - 1e-3)


@pytest.mark.parametrize("text, words", [
    ("total_preload = " + "9" * 5000 + "\n" + ELLIPSE, "cannot be read as TOML"),
    ("a = [\n", "line 2: TOML syntax error"),
    ("a = " + "[" * 2000 + "]" * 2000 + "\n" + ELLIPSE, "nested too deeply"),
])
def test_an_outline_file_is_read_as_a_grasp_file_is(tmp_path, text, words):
    """Found: the outline reader had its own TOML reading, which let a 5000-digit integer
    through to a message without the file's name and read /dev/zero without end."""
    out = run_cli("design", write(tmp_path, text, "outline.toml"), "--tips", "0,0,0")
    assert one_line(out) and words in out.stderr and "outline.toml" in out.stderr


def test_a_device_is_refused_before_it_is_read():
    out = run_cli("design", "/dev/zero", "--tips", "0,0,0")
    assert one_line(out) and "not a regular file" in out.stderr
