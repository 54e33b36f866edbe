"""``python -m graspnb balance``: preloads that balance a file, and the corrected file."""

import json
import math

import pytest
from conftest import EXAMPLES, FLAT_12, fig1_text, run_cli, write

from graspnb import grasp_file

#: Fig. 1 with contacts 1 and 2 at 45 degrees: balance needs 3 sqrt(2) N at contact 3.
FORTY_FIVE = fig1_text(point1="[-30.0, 0.0]", normal1="[1.0, 1.0]", point2="[30.0, 0.0]",
                       normal2="[-1.0, 1.0]", point3="[0.0, 30.0]", preload3="1.0", **FLAT_12)


def test_balance_finds_the_designers_preload(tmp_path):
    """A user had to work out by hand that a 45 degree flat finger needs 3 sqrt(2) N."""
    path = write(tmp_path, FORTY_FIVE)
    out = run_cli("balance", path, "--contact", "1", "--preload", "3")
    assert out.returncode == 0, out.stderr
    fixed = grasp_file.parse_grasp(out.stdout, equilibrium_tolerance=1e-12)
    preloads = [c.preload for c in fixed.grasp.contacts]
    # Contact 3 along -y holds the y parts of contacts 1 and 2: 2 * 3 / sqrt(2).
    assert preloads == pytest.approx([3.0, 3.0, 3 * math.sqrt(2)], rel=1e-12)
    assert "# " in out.stdout.splitlines()[0]  # the summary is a TOML comment
    assert "normal = [1.0, 1.0]" in out.stdout  # the rest of the file as it was


def test_balance_writes_a_new_file_never_the_input(tmp_path):
    path = write(tmp_path, FORTY_FIVE)
    before = path.read_text()
    out = run_cli("balance", path, "--output", path)
    assert out.returncode == 2 and "is the input file" in out.stderr
    assert path.read_text() == before
    target = tmp_path / "fixed.toml"
    out = run_cli("balance", path, "--total", "10", "--output", target, "--json")
    result = json.loads(out.stdout)
    assert out.returncode == 0 and result["output"] == str(target)
    assert sum(result["preloads"]) == pytest.approx(10.0)
    assert grasp_file.read_grasp_file(target).grasp.in_equilibrium()


def test_three_lines_that_do_not_meet_cannot_balance(tmp_path):
    text = fig1_text(point3="[5.0, 50.0]", **FLAT_12)
    out = run_cli("balance", write(tmp_path, text))
    assert out.returncode == 2 and "do not meet in one point" in out.stderr
    assert out.stderr.count("\n") == 1


def test_a_contact_that_would_have_to_pull_is_named(tmp_path):
    # Contact 3 pushes up instead of down: the y parts cannot balance with pushes alone.
    text = fig1_text(normal3="[0.0, 1.0]", **FLAT_12)
    out = run_cli("balance", write(tmp_path, text))
    assert out.returncode == 2 and "would have to pull" in out.stderr


def test_more_contacts_take_the_balance_nearest_the_file(tmp_path):
    loaded = grasp_file.read_grasp_file(EXAMPLES / "four_fingers.toml")
    result = grasp_file.balance(loaded)
    assert result["freedom"] == 1 or result["freedom"] >= 1
    given = [c.preload for c in loaded.grasp.contacts]
    assert result["preloads"] == pytest.approx(given, rel=1e-5)  # it balanced already
