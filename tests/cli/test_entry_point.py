"""``python -m graspnb`` as a separate process: the entry point itself, as a user runs it."""

import json
import subprocess
import sys

import pytest
from conftest import EXAMPLES, fig1_text, write

#: Simulations and subprocesses: `make quick` leaves these out, `make test` runs them.
pytestmark = pytest.mark.slow


def run(*args):
    return subprocess.run([sys.executable, "-m", "graspnb", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def test_an_answer_is_status_0_with_json_on_stdout():
    out = run("analyze", EXAMPLES / "fig1_ffp_r50.toml", "--json")
    assert out.returncode == 0 and json.loads(out.stdout)["status"] == "unstable"


def test_bad_input_is_status_2_and_one_line(tmp_path):
    path = write(tmp_path, fig1_text(stiffness2="-1"))
    out = run("analyze", path)
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.count("\n") == 1 and "contact 2: stiffness:" in out.stderr


def test_no_answer_is_status_1():
    out = run("threshold", "ffp", "--method", "simulation", "--k", "inf", "inf", "inf")
    assert out.returncode == 1 and "N/A" in out.stderr
