"""Every option bounded up front: what would take too long or too much is refused first."""

import pytest
from conftest import run_cli


@pytest.mark.parametrize("args, words", [
    # Found: --workers 1000 would start a process (and a numpy) per chunk.
    (["survey", "--workers", "1000", "--samples", "100"], "cores; give at most"),
    # Found: the table of pairs grows as the square of the count of radii.
    (["survey", "--paired", "--tip-radii", *map(str, range(1, 30)), "--samples", "10"],
     "give at most 10"),
    (["survey", "--paired", "--tip-radii", "2", "2", "--samples", "10"], "must be distinct"),
])
def test_survey_options_are_bounded(args, words):
    out = run_cli(*args)
    assert out.returncode == 2 and words in out.stderr and out.stderr.count("\n") == 1
