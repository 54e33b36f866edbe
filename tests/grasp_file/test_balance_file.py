"""``python -m graspnb balance``: preloads that balance a file, and the corrected file.

Planar and spatial files; the corrected text is checked against the input with the
preload values blanked (every other byte must be the input's).
"""

import json
import math
import re

import numpy as np
import pytest
from conftest import EXAMPLES, FLAT_12, fig1_text, run_cli, write

from graspnb import grasp_file

#: Fig. 1 with contacts 1 and 2 at 45 degrees: balance needs 3 sqrt(2) N at contact 3.
FORTY_FIVE = fig1_text(point1="[-30.0, 0.0]", normal1="[1.0, 1.0]", point2="[30.0, 0.0]",
                       normal2="[-1.0, 1.0]", point3="[0.0, 30.0]", preload3="1.0", **FLAT_12)
#: A number after ``preload =`` (any quoting of the key).
PRELOAD_VALUE = re.compile(r'((?:"preload"|\'preload\'|preload)\s*=\s*)[-+0-9.eE]+')


def blanked(text):
    return PRELOAD_VALUE.sub(r"\1#", text)


def preloads_of(text):
    loaded = grasp_file.parse_grasp(text, equilibrium_tolerance=0.5)
    grasps = loaded.grasps if loaded.spatial else loaded.grasp.as_array()
    return grasps.preload[0]


def ok(out):
    assert out.returncode == 0, out.stderr
    assert "Traceback" not in out.stderr
    return out


def refused(out, words):
    assert out.returncode == 2, out.stdout
    assert words in out.stderr, out.stderr
    assert out.stderr.count("\n") == 1 and "Traceback" not in out.stderr
    return out


def test_balance_finds_the_designers_preload(tmp_path):
    """A user had to work out by hand that a 45 degree flat finger needs 3 sqrt(2) N."""
    path = write(tmp_path, FORTY_FIVE)
    out = ok(run_cli("balance", path, "--contact", "1", "--preload", "3"))
    fixed = grasp_file.parse_grasp(out.stdout, equilibrium_tolerance=1e-12)
    preloads = [c.preload for c in fixed.grasp.contacts]
    # Contact 3 along -y holds the y parts of contacts 1 and 2: 2 * 3 / sqrt(2).
    assert preloads == pytest.approx([3.0, 3.0, 3 * math.sqrt(2)], rel=1e-12)
    assert "# " in out.stdout.splitlines()[0]  # the summary is a TOML comment
    assert "normal = [1.0, 1.0]" in out.stdout  # the rest of the file as it was


def test_balance_writes_a_new_file_never_the_input(tmp_path):
    path = write(tmp_path, FORTY_FIVE)
    before = path.read_text()
    refused(run_cli("balance", path, "--output", path), "is the input file")
    assert path.read_text() == before
    target = tmp_path / "fixed.toml"
    out = ok(run_cli("balance", path, "--total", "10", "--output", target, "--json"))
    result = json.loads(out.stdout)
    assert result["output"] == str(target)
    assert sum(result["preloads"]) == pytest.approx(10.0)
    assert grasp_file.read_grasp_file(target).grasp.in_equilibrium()
    assert set(result) >= {"file", "preloads", "freedom", "reason", "residual", "text",
                           "unloaded", "at_floor", "floor", "change", "given", "spatial"}


def test_three_lines_that_do_not_meet_cannot_balance(tmp_path):
    text = fig1_text(point3="[5.0, 50.0]", **FLAT_12)
    refused(run_cli("balance", write(tmp_path, text)), "do not meet in one point")


def test_a_contact_that_would_have_to_pull_is_named(tmp_path):
    # Contact 3 pushes up instead of down: the y parts cannot balance with pushes alone.
    text = fig1_text(normal3="[0.0, 1.0]", **FLAT_12)
    refused(run_cli("balance", write(tmp_path, text)), "would have to pull")


def test_more_contacts_take_the_balance_nearest_the_file(tmp_path):
    loaded = grasp_file.read_grasp_file(EXAMPLES / "four_fingers.toml")
    result = grasp_file.balance(loaded)
    assert result["freedom"] == 2  # two pairs, each along one line
    given = [c.preload for c in loaded.grasp.contacts]
    assert result["preloads"] == pytest.approx(given, rel=1e-12)  # it balanced already
    assert result["change"] < 1e-12 and result["text"] == loaded.text


#: The 6-digit grasp of tests/model/test_balance.py: lines through (3, 7).
HAND = "".join(f"""
[[contact]]
point = {point}
normal = {normal}
finger_radius = 0.0
object_radius = inf
stiffness = 30.0
preload = {preload}
""" for point, normal, preload in (("[25.0, 35.0]", "[-0.617822, -0.786318]", "1.60597"),
                                   ("[-35.0, 4.0]", "[0.996898, 0.078702]", "4.130709"),
                                   ("[23.0, 1.0]", "[-0.957826, 0.287348]", "3.26332")))


def test_a_six_digit_concurrent_grasp_that_analyze_accepts_balances(tmp_path):
    """Found: refused with "pairs meet: 1&2 at (3, 7), 1&3 at (3, 7), 2&3 at (3, 7)"."""
    path = write(tmp_path, HAND)
    ok(run_cli("analyze", path))
    out = ok(run_cli("balance", path, "--json"))
    result = json.loads(out.stdout)
    assert result["residual"] < 1e-6 and result["freedom"] == 1
    assert result["preloads"] == pytest.approx([1.60597, 4.130709, 3.26332], rel=1e-6)
    ok(run_cli("analyze", write(tmp_path, result["text"], "new.toml")))


def test_lines_that_miss_are_said_to_miss_with_different_points(tmp_path):
    """Found: the message listed one point three times as where the lines "do not meet"."""
    path = write(tmp_path, "equilibrium_tolerance = 1e-9\n" + HAND)
    out = refused(run_cli("balance", path), "do not meet in one point")
    points = re.findall(r"\d&\d at \(([^)]*)\)", out.stderr)
    assert len(points) == 3 and len(set(points)) == 3, out.stderr
    assert "a tolerance of 6.7e-07 or more would count them as meeting" in out.stderr
    # And so it does.
    ok(run_cli("balance", write(tmp_path, "equilibrium_tolerance = 6.7e-7\n" + HAND, "b.toml")))


def test_five_contacts_that_balance_are_balanced(tmp_path):
    """Found: "no positive preloads balance" for a 5-contact grasp with positive balances."""
    rows = (([-37.0, 30.1], [0.979, -0.205]), ([-2.6, 3.8], [-0.548, -0.837]),
            ([-14.2, 20.1], [-0.9, 0.436]), ([-38.0, -10.2], [-0.989, -0.149]),
            ([-37.6, -30.2], [0.697, -0.717]))
    text = "".join(f"[[contact]]\npoint = {p}\nnormal = {n}\nfinger_radius = 0.0\n"
                   "object_radius = inf\nstiffness = 30.0\npreload = 1.0\n\n" for p, n in rows)
    result = json.loads(ok(run_cli("balance", write(tmp_path, text), "--json")).stdout)
    assert min(result["preloads"]) > 0 and sum(result["preloads"]) == pytest.approx(5.0)
    assert result["at_floor"] == [2] and result["floor"] == pytest.approx(0.01)
    assert "held at the floor" in result["reason"]


#: Valid TOML that `analyze` reads and the line-by-line rewrite could not.
FORMS = {
    "inline array": (
        'name = "inline"\n'
        "contact = [\n"
        "  {point = [-30.0, 0.0], normal = [1.0, 1.0], finger_radius = inf, "
        "object_radius = 0.0, stiffness = 30.0, preload = 3.0},  # one\n"
        "  {point = [30.0, 0.0], normal = [-1.0, 1.0], finger_radius = inf, "
        "object_radius = 0.0, stiffness = 30.0, preload = 3.0},\n"
        "  {point = [0.0, 30.0], normal = [0.0, -1.0], finger_radius = 0.0, "
        "object_radius = inf, stiffness = 30.0, preload = 1},\n"
        "]  # the end\n"),
    "quoted key": FORTY_FIVE.replace("preload = 1.0", '"preload" = 1.0   # typed by hand'),
    "multi-line name": ('name = """Fig. 1 at 45 degrees, as typed in its [[contact]] tables:\n'
                        '[[contact]]\npreload = 3.0\n"""\n' + FORTY_FIVE),
    "literal key and CRLF": FORTY_FIVE.replace("preload = 3.0", "'preload'=3.0 # N").replace(
        "\n", "\r\n"),
    "BOM": "\ufeff# written on Windows\n" + FORTY_FIVE,
}


@pytest.mark.parametrize("form", FORMS)
def test_every_toml_form_is_rewritten_and_only_the_preloads_change(tmp_path, form):
    """Found: tracebacks on an inline contact array, a quoted key, a multi-line name."""
    text = FORMS[form]
    path = tmp_path / "grasp.toml"
    path.write_bytes(text.encode("utf-8"))
    grasp_file.read_grasp_file(path, require_equilibrium=False)  # analyze reads it
    target = tmp_path / "new.toml"
    ok(run_cli("balance", path, "--contact", "1", "--preload", "3", "--output", target))
    new = target.read_bytes().decode("utf-8")
    assert blanked(new) == blanked(text)  # comments, keys, layout, line ends: byte for byte
    assert preloads_of(new) == pytest.approx([3.0, 3.0, 3 * math.sqrt(2)], rel=1e-12)
    assert grasp_file.read_grasp_file(target).grasp.in_equilibrium()


def test_corrected_text_refuses_what_it_cannot_rewrite():
    with pytest.raises(ValueError, match="2 values but the text has 3 contacts"):
        grasp_file.corrected_text(FORTY_FIVE, [1.0, 2.0])
    with pytest.raises(ValueError, match="not TOML"):
        grasp_file.corrected_text("[[contact]\n", [1.0])
    with pytest.raises(ValueError, match=r"preloads\[1\] must be finite"):
        grasp_file.corrected_text(FORTY_FIVE, [1.0, math.nan, 1.0])


def perturbed(name, values):
    """An example file with its preloads typed as ``values``."""
    text = (EXAMPLES / name).read_text()
    parts = re.split(r"(?m)^preload = 3\.0", text)
    assert len(parts) == len(values) + 1
    return parts[0] + "".join(f"preload = {v}" + rest for v, rest in zip(values, parts[1:],
                                                                         strict=True))


def test_a_spatial_file_is_balanced(tmp_path):
    """Found: spatial files were refused, though their "not in equilibrium" error sends
    users to balance. Six flat fingers at the ends of an ellipsoid's axes: each opposed
    pair must be equal, and the least change takes each pair's mean."""
    path = write(tmp_path, perturbed("ellipsoid_six_flat.toml", [3.0, 3.5, 2.0, 3.0, 4.0, 2.5]))
    refused(run_cli("analyze", path), "graspnb balance")
    out = ok(run_cli("balance", path, "--json"))
    result = json.loads(out.stdout)
    assert result["spatial"] and result["freedom"] == 3
    np.testing.assert_allclose(result["preloads"], [3.25, 3.25, 2.5, 2.5, 3.25, 3.25],
                               rtol=1e-12)
    assert blanked(result["text"]) == blanked(path.read_text())
    analysed = ok(run_cli("analyze", write(tmp_path, result["text"], "new.toml"), "--json"))
    assert json.loads(analysed.stdout)["stable"]


@pytest.mark.parametrize("options, expected", [
    # The file's total, 16 N: the least change from (3, 3, 4) with 1 = 2 = 3 is their mean.
    ([], [10 / 3, 10 / 3, 10 / 3, 3.0, 3.0]),
    # The file's preloads scaled by 6/4, then the least change with contact 3 at 6 N.
    (["--contact", "3", "--preload", "6"], [6.0, 6.0, 6.0, 4.5, 4.5]),
    # Scaled by 30/16: (5.625, 5.625, 7.5, 5.625, 5.625), then the same.
    (["--total", "30"], [6.25, 6.25, 6.25, 5.625, 5.625]),
])
def test_a_spatial_file_takes_every_option(tmp_path, options, expected):
    # Contact 3 (the planar fingers' third) typed 4 N: the in-plane forces no longer balance.
    path = write(tmp_path, perturbed("fig1_ffp_spatial_r70.toml", [3.0, 3.0, 4.0, 3.0, 3.0]))
    result = json.loads(ok(run_cli("balance", path, "--json", *options)).stdout)
    # Fingers 1-3 meet at one point: their forces balance only with 1 = 2 = 3 (to six
    # digits); 4 and 5 press along one line, at any equal preloads.
    np.testing.assert_allclose(result["preloads"], expected, rtol=1e-5)
    if "--contact" in options:
        assert result["preloads"][2] == 6.0
    ok(run_cli("analyze", write(tmp_path, result["text"], "new.toml")))


@pytest.mark.parametrize("options", [
    ["--contact", "2", "--preload", "2.5"],
    ["--total", "12"],
])
def test_a_planar_file_takes_every_option(tmp_path, options):
    path = write(tmp_path, FORTY_FIVE)
    result = json.loads(ok(run_cli("balance", path, "--json", *options)).stdout)
    F = np.array(result["preloads"])
    if "--total" in options:
        assert F.sum() == pytest.approx(12.0, rel=1e-13)
    else:
        assert F[1] == 2.5
    np.testing.assert_allclose(F / F[0], [1.0, 1.0, math.sqrt(2)], rtol=1e-12)


def test_contacts_no_balance_loads_are_set_to_zero_and_named(tmp_path):
    """A pinch along x and a third finger across it: the third cannot be loaded."""
    text = fig1_text(point1="[-10.0, 0.0]", normal1="[1.0, 0.0]", point2="[10.0, 0.0]",
                     normal2="[-1.0, 0.0]", point3="[0.0, 10.0]")
    result = json.loads(ok(run_cli("balance", write(tmp_path, text), "--json")).stdout)
    assert result["unloaded"] == [3] and result["preloads"] == [4.5, 4.5, 0.0]
    assert "contact(s) 3 unloaded" in result["reason"]
    refused(run_cli("balance", write(tmp_path, text), "--contact", "3", "--preload", "1"),
            "contact 3 is unloaded in every balance")


def test_a_tolerance_no_rounding_meets_is_said(tmp_path):
    text = "equilibrium_tolerance = 0.0\n" + FORTY_FIVE.replace("0.0, 30.0", "0.0, 31.0")
    refused(run_cli("balance", write(tmp_path, text)), "do not read back in equilibrium")


@pytest.mark.parametrize("options, words", [
    (["--contact", "0", "--preload", "3"], "contact must be an integer >= 1"),
    (["--contact", "99", "--preload", "3"], "contact 99 does not exist"),
    (["--contact", "x", "--preload", "3"], "contact must be an integer"),
    (["--contact", "1"], "together"),
    (["--preload", "3"], "together"),
    (["--contact", "1", "--preload", "-1"], "preload must be finite and > 0"),
    (["--contact", "1", "--preload", "nan"], "preload must be finite and > 0"),
    (["--contact", "1", "--preload", "inf"], "preload must be finite and > 0"),
    (["--total", "0"], "preload must be finite and > 0"),
    (["--total", "abc"], "preload must be a number"),
    (["--contact", "1", "--preload", "3", "--total", "9"], "not both"),
])
@pytest.mark.parametrize("example", ["fig1_ffp_r50.toml", "ellipsoid_six_flat.toml"])
def test_bad_options_are_refused_in_one_line(tmp_path, options, words, example):
    target = tmp_path / "new.toml"
    refused(run_cli("balance", EXAMPLES / example, "--output", target, *options), words)
    assert not target.exists()


def test_a_file_with_every_preload_zero_needs_a_scale(tmp_path):
    text = FORTY_FIVE.replace("preload = 3.0", "preload = 0.0").replace("preload = 1.0",
                                                                        "preload = 0.0")
    path = write(tmp_path, text)
    refused(run_cli("balance", path), "every preload is 0")
    result = json.loads(ok(run_cli("balance", path, "--total", "6", "--json")).stdout)
    assert sum(result["preloads"]) == pytest.approx(6.0)
