"""The command line, run as a user runs it."""

import json
import subprocess
import sys

import pytest

from graspnb.studies.paper import CASES


def run(*args):
    return subprocess.run([sys.executable, "-m", "graspnb", *args], capture_output=True,
                          text=True, timeout=120)


def test_table1_text():
    out = run("table1")
    assert out.returncode == 0, out.stderr
    for case in CASES:
        assert case in out.stdout
    assert "r > 60.06666667" in out.stdout


def test_table1_json_schema():
    out = run("table1", "--k", "30", "inf", "30", "--preload", "3", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["k"] == [30.0, "inf", 30.0] and data["preload"] == 3.0
    assert [row["case"] for row in data["rows"]] == list(range(1, 9))
    ffp = data["rows"][3]
    assert set(ffp) == {"case", "shapes", "rigid", "finite"}
    assert ffp["rigid"] == {"relation": ">", "r": 60.0}
    assert ffp["finite"]["relation"] == ">"
    assert ffp["finite"]["r"] == pytest.approx(60 + 1 / 60, abs=1e-12)  # Table 2 row d
    assert "k_n1" in ffp["finite"]["expression"]


def test_threshold_json():
    out = run("threshold", "ffp", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data == {"shapes": "ffp", "k": [30.0, 30.0, 30.0], "preload": 3.0,
                    "method": "model", "relation": ">", "r_star": pytest.approx(60 + 4 / 60)}


def test_threshold_text():
    out = run("threshold", "ppf", "--k", "10", "20", "30", "--preload", "2")
    assert out.returncode == 0
    assert "ppf: stable for r <" in out.stdout


@pytest.mark.parametrize("args, word", [
    (["threshold", "fxp"], "SHAPES"),
    (["threshold", "ffp", "--k", "30", "-1", "30"], "stiffness"),
    (["threshold", "ffp", "--k", "30", "30"], "--k"),
    (["table1", "--preload", "abc"], "preload"),
    (["table1", "--preload", "0"], "preload"),
    (["threshold", "ffp", "--method", "guess"], "method"),
    ([], "command"),
    (["frobnicate"], "frobnicate"),
])
def test_usage_errors(args, word):
    out = run(*args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and word in lines[0] and "Traceback" not in out.stderr


def test_threshold_simulation_json():
    out = run("threshold", "ffp", "--method", "simulation", "--k", "inf", "inf", "30", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data) == {"shapes", "k", "preload", "method", "relation", "r_star", "spring_in",
                         "uncertainty", "steps", "seconds"}
    assert data["method"] == "simulation" and data["relation"] == ">"
    assert abs(data["r_star"] - 60.0) < 1e-6  # Table 2 row b
    assert data["steps"] > 0 and data["seconds"] > 0


def test_threshold_simulation_all_rigid_is_not_applicable():
    out = run("threshold", "ffp", "--method", "simulation", "--k", "inf", "inf", "inf")
    assert out.returncode == 1
    assert "N/A" in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_threshold_simulation_bad_spring_placement():
    out = run("threshold", "ffp", "--method", "simulation", "--spring-in", "hand")
    assert out.returncode == 2 and "spring-in" in out.stderr


def test_json_is_valid_for_tiny_stiffness():
    """Found: r* overflowed to Infinity, which is not JSON (and the exit status was 0)."""
    out = run("threshold", "ffp", "--k", "1e-310", "1e-310", "1e-310", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout, parse_constant=lambda name: pytest.fail(f"{name} in JSON"))
    assert data["r_star"] == "inf"


def test_rigid_stiffness_is_text_in_json():
    out = run("threshold", "ffp", "--k", "inf", "30", "inf", "--json")
    data = json.loads(out.stdout, parse_constant=lambda name: pytest.fail(f"{name} in JSON"))
    assert data["k"] == ["inf", 30.0, "inf"]


@pytest.mark.parametrize("args, word", [
    (["threshold", "ffp", "--k", "-inf", "30", "30"], "stiffness must be > 0"),
    (["threshold", "ffp", "--k", "-1e3", "30", "30"], "stiffness must be > 0"),
    (["threshold", "ffp", "--method", "simulation", "--bracket", "-inf", "100"], "finite"),
])
def test_negative_numbers_reach_the_checks(args, word):
    """Found: argparse took -inf and -1e3 for options ("expected 3 arguments")."""
    out = run(*args)
    assert out.returncode == 2 and word in out.stderr, out.stderr


def test_negative_exponent_bracket_is_parsed():
    from graspnb.cli import build_parser

    args = build_parser().parse_args(["threshold", "ffp", "--bracket", "-1e3", "100"])
    assert args.bracket == [-1000.0, 100.0]


def test_simulation_reports_its_uncertainty():
    out = run("threshold", "ffp", "--method", "simulation", "--k", "inf", "inf", "30", "--json")
    data = json.loads(out.stdout)
    assert 0 < data["uncertainty"] < 1e-6
    assert abs(data["r_star"] - 60.0) < 1e-6


def test_stiff_springs_need_a_smaller_time_step():
    """The step is checked against the fastest mode before anything runs, and the message
    says which option sets it."""
    out = run("threshold", "ffp", "--method", "simulation", "--k", "1e6", "1e6", "1e6",
              "--bracket", "50", "70")
    assert out.returncode == 2 and "--time-step" in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_time_step_option_is_checked():
    out = run("threshold", "ffp", "--method", "simulation", "--time-step", "0")
    assert out.returncode == 2 and "time step" in out.stderr


def test_not_applicable_still_prints_json():
    out = run("threshold", "ffp", "--method", "simulation", "--k", "inf", "inf", "inf", "--json")
    assert out.returncode == 1 and "N/A" in out.stderr
    data = json.loads(out.stdout)
    assert data["r_star"] is None and data["reason"].startswith("N/A")
