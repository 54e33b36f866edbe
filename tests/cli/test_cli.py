"""The command line's logic, in this process (the entry point: test_entry_point.py)."""

import json

import numpy as np
import pytest
from conftest import EXAMPLES, fig1_text, run_cli, write

from graspnb.cli import build_parser
from graspnb.studies.paper import CASES

run = run_cli


@pytest.mark.slow
def test_table1_text():
    out = run("table1")
    assert out.returncode == 0, out.stderr
    for case in CASES:
        assert case in out.stdout
    assert "r > 60.06666667" in out.stdout


@pytest.mark.slow
def test_table1_json_schema():
    out = run("table1", "--k", "30", "inf", "30", "--preload", "3", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["k"] == [30.0, None, 30.0] and data["k_infinite"] == [0, 1, 0]  # rigid
    assert data["preload"] == 3.0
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


@pytest.mark.slow
def test_threshold_simulation_json():
    out = run("threshold", "ffp", "--method", "simulation", "--k", "inf", "inf", "30", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data) == {"shapes", "k", "k_infinite", "preload", "method", "relation", "r_star",
                         "spring_in", "uncertainty", "steps", "seconds"}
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
    """Found: r* overflowed to Infinity, which is not JSON (and the exit status was 0);
    then it was the string "inf". A number that is not finite is null."""
    out = run("threshold", "ffp", "--k", "1e-310", "1e-310", "1e-310", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout, parse_constant=lambda name: pytest.fail(f"{name} in JSON"))
    assert data["r_star"] is None and data["r_star_infinite"] == 1


def test_rigid_stiffness_is_null_in_json():
    out = run("threshold", "ffp", "--k", "inf", "30", "inf", "--json")
    data = json.loads(out.stdout, parse_constant=lambda name: pytest.fail(f"{name} in JSON"))
    assert data["k"] == [None, 30.0, None] and data["k_infinite"] == [1, 0, 1]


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
    args = build_parser().parse_args(["threshold", "ffp", "--bracket", "-1e3", "100"])
    assert args.bracket == [-1000.0, 100.0]


@pytest.mark.slow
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


@pytest.mark.parametrize("args, words", [
    (["--critical", "contact.4.stiffness"], "contact 4 does not exist (the file has 3"),
    (["--critical", "contact.0.stiffness"], "contact 0 does not exist"),
    (["--critical", "contact.2.radius"], "unknown field"),
    # Found: a contact written with non-ASCII digits was accepted.
    (["--critical", "contact.\u0663.stiffness"], "digits 0-9"),
    (["--critical", "stiffness"], "contact.N.FIELD"),
    (["--critical", "contact.3.preload"], "changing this preload alone unbalances"),
    (["--critical", "contact.3.offset", "--bracket", "5", "-5"], "LO < HI"),
    (["--bracket", "0", "1"], "--bracket needs --critical"),
    (["--equilibrium-tolerance", "-1"], "equilibrium tolerance"),
])
def test_bad_analyze_command_lines(tmp_path, args, words):
    out = run("analyze", write(tmp_path, fig1_text()), *args)
    assert out.returncode == 2
    err = out.stderr
    assert err.count("\n") == 1 and words in err, err




@pytest.mark.parametrize("args, words", [
    # Found: --bracket and --time-step were ignored without a word under --method model.
    (["threshold", "ffp", "--bracket", "0", "100"], "--bracket applies to --method simulation"),
    (["threshold", "ffp", "--time-step", "0.005"], "--time-step applies to --method"),
    # Found: a bracket of +-1e9 mm blamed the time step.
    (["threshold", "ffp", "--method", "simulation", "--bracket", "-1e9", "1e9"],
     "far larger than its contacts"),
    # Found: a time step of 1e-5 ms (4e6 steps a record) ran for minutes.
    (["threshold", "ffp", "--method", "simulation", "--time-step", "1e-5"],
     "more than max_steps"),
    (["threshold", "ffp", "--method", "simulation", "--time-step", "1e-9"],
     "more than max_steps"),
    # Found: 1e12 samples spawned every chunk's seed up front, and memory grew.
    (["survey", "--samples", "1000000000000"], "would take about"),
    # Found: 64 contacts failed with "high is out of bounds for int64"; 20 hung.
    (["survey", "--contacts", "101"], "from 3 to 100"),
    (["survey", "--tips", "flat", "--contacts", "9"], "distinct vertices"),
    (["balance", EXAMPLES / "fig1_ffp_r50.toml", "--contact", "4", "--preload", "3"],
     "contact 4 does not exist"),
    # The spatial survey: bounded up front, and the planar options refused, not ignored.
    (["survey", "--spatial", "--samples", "1000000000"], "would take about"),
    (["survey", "--spatial", "--object", "ellipse"], "--object does not apply with --spatial"),
    (["survey", "--spatial", "--contacts", "5"], "--contacts does not apply with --spatial"),
    (["survey", "--spatial", "--friction", "stick"], "--friction does not apply"),
    (["survey", "--spatial", "--paired"], "--paired does not apply with --spatial"),
    (["survey", "--spatial", "--tip-radii", "0"], "tip radius must be finite and > 0"),
    # Found: -1 was refused as "must be >= 0" and 0 as "must be > 0": one rule, one message.
    (["survey", "--paired", "--tip-radii", "-1"], "tip radius must be finite and > 0"),
    (["survey", "--spatial", "--tip-radii", "5", "5"], "distinct"),
    # Found: thousands of --tip-radii grew the paired table as the square of their count.
    (["survey", "--spatial", "--tip-radii", *map(str, range(1, 13))], "give at most 10"),
    (["survey", "--paired", "--tip-radii", *map(str, range(1, 2001))], "give at most 10"),
    (["balance", EXAMPLES / "fig1_ffp_r50.toml", "--contact", "1"], "together"),
    (["balance", EXAMPLES / "ellipsoid_six_flat.toml", "--contact", "7", "--preload", "3"],
     "contact 7 does not exist"),
    (["balance", EXAMPLES / "ellipsoid_six_flat.toml", "--total", "-2"],
     "preload must be finite and > 0"),
    (["balance", EXAMPLES / "fig1_ffp_r50.toml", "--contact", "1", "--preload", "1e999"],
     "preload must be finite and > 0"),
    (["balance", EXAMPLES / "fig1_ffp_r50.toml", "--contact", "1", "--preload", "3",
      "--total", "9"], "not both"),
    (["balance", EXAMPLES / "no_such_file.toml"], "cannot read the file"),
])
def test_bad_runs_are_refused_before_they_start(args, words):
    out = run(*args)
    assert out.returncode == 2 and words in out.stderr, out.stderr
    assert out.stderr.count("\n") == 1 and "Traceback" not in out.stderr


def test_the_spatial_survey_on_the_command_line():
    """survey --spatial: every tip shape at the same six-finger ellipsoid grasps, text and
    JSON; the numbers are the library's (graspnb.studies.spatial_survey) for the seed."""
    from graspnb.studies import spatial_survey

    out = run("survey", "--spatial", "--samples", "600", "--workers", "1", "--tip-radii",
              "2", "8", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert list(data["tips"]) == ["pointed", "round 2 mm", "round 8 mm", "flat"]
    direct = spatial_survey.spatial_survey(600, 0, 1, {"pointed": 0.0, "round 2 mm": 2.0,
                                                       "round 8 mm": 8.0, "flat": np.inf})
    assert {k: v["stable"] for k, v in data["tips"].items()} == direct.stable
    assert data["samples"] == 600 and "pointed - flat" in data["paired"]
    text = run("survey", "--spatial", "--samples", "600", "--workers", "1")
    assert text.returncode == 0 and "round 5 mm" in text.stdout
    assert f"{direct.stable['pointed']:>8}" in text.stdout


@pytest.mark.parametrize("name", ["fig1_ffp_r50", "four_fingers", "ellipsoid_six_flat",
                                  "fig1_ffp_spatial_r70", "sphere_six_fingers"])
def test_balance_exits_0_on_every_balanced_example_and_changes_nothing(name):
    out = run("balance", EXAMPLES / f"{name}.toml", "--json")
    assert out.returncode == 0 and out.stderr == "", out.stderr
    result = json.loads(out.stdout)
    assert result["preloads"] == pytest.approx(result["given"], rel=1e-6)
    assert result["unloaded"] == [] and result["at_floor"] == []


def test_balance_with_no_balance_exits_2_in_one_line(tmp_path):
    text = fig1_text(point3="[5.0, 50.0]")
    out = run("balance", write(tmp_path, text), "--output", tmp_path / "new.toml")
    assert out.returncode == 2 and out.stdout == "" and out.stderr.count("\n") == 1
    assert "no preloads balance" in out.stderr and "Traceback" not in out.stderr
    assert not (tmp_path / "new.toml").exists()


def test_many_contacts_survey_in_bounded_time():
    """Found: --contacts 20 (also 40, 63) hung in rejection sampling."""
    out = run("survey", "--contacts", "64", "--samples", "300", "--json", "--workers", "1")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["samples"] == 300 and data["acceptance"] > 0.5


def test_a_simulation_that_does_not_converge_is_no_answer(monkeypatch):
    """Found: every ValueError exited 2 (usage error), a simulation that did not converge
    too; it is status 1, no answer."""
    from graspnb.dynamics import base, threshold

    def fail(*args, **kwargs):
        raise base.NotConverged("r* did not converge in 3 evaluations")

    monkeypatch.setattr(threshold, "simulated_threshold", fail)
    out = run("threshold", "ffp", "--method", "simulation")
    assert out.returncode == 1 and "no answer" in out.stderr


def test_help_states_the_exit_statuses():
    out = run("--help")
    assert out.returncode == 0 and "exit status: 0 an answer; 1 no answer" in out.stdout
    assert "any grasp written in a file" in out.stdout
