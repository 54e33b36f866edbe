"""The README: short, every command it shows real, every figure it states measured.

Its times are checked against the record in benchmarks/RESULTS.md (*The README's times*);
it states no other time and no count of tests. The manual (book/manual.ipynb) holds the
rest: every option of every command is named there.
"""

import json
import re
import shlex
from pathlib import Path

import pytest

from graspnb import cli

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
RESULTS = (ROOT / "benchmarks" / "RESULTS.md").read_text()
MANUAL = ROOT / "book" / "manual.ipynb"
#: "At most 10 KB": a newcomer reads it in two screens.
MAX_BYTES = 10_000


def test_readme_is_short():
    size = len(README.encode("utf-8"))
    assert size <= MAX_BYTES, f"README.md is {size} bytes; move details to book/manual.ipynb"


def _make_targets():
    text = (ROOT / "Makefile").read_text()
    return set(re.findall(r"^([A-Za-z][\w-]*):", text, re.M))


def _code_lines():
    """The lines of the README's fenced code blocks."""
    blocks = re.findall(r"^ *```[^\n]*\n(.*?)^ *```", README, re.S | re.M)
    return [line.strip() for block in blocks for line in block.splitlines() if line.strip()]


def test_every_make_command_is_a_target():
    named = set(re.findall(r"`make ([\w-]+)`", README))
    named |= {line.split()[1] for line in _code_lines() if line.startswith("make ")}
    assert {"book", "test", "quick"} <= named
    missing = named - _make_targets()
    assert missing == set(), f"the README names make targets the Makefile lacks: {missing}"


def _graspnb_commands():
    commands = []
    for line in _code_lines():
        found = re.match(r"(?:\S*/)?python\S* -m graspnb (.*)", line)
        if found:
            commands.append(shlex.split(found.group(1).split("#")[0]))
    return commands


def test_every_graspnb_command_parses_and_its_files_exist():
    commands = _graspnb_commands()
    assert len(commands) >= 2
    parser = cli.build_parser()
    for args in commands:
        if args == ["--help"]:
            continue
        parsed = parser.parse_args(args)  # argparse exits (status 2) on what it does not know
        if getattr(parsed, "file", None):
            assert (ROOT / parsed.file).is_file(), parsed.file
        if getattr(parsed, "critical", None):
            field = parsed.critical.rsplit(".", 1)[-1]
            assert field in {"finger_radius", "object_radius", "stiffness", "offset"}


def test_ci_runs_the_readmes_test_command():
    """`.ci/run` ends by running `make test`, the README's test command, and nothing else."""
    script = (ROOT / ".ci" / "run").read_text().splitlines()
    commands = [line.strip() for line in script
                if line.strip() and not line.lstrip().startswith("#")]
    assert commands[-1] == "make test"
    assert [line for line in _code_lines() if line.startswith("make test")]
    assert "`.ci/run`" in README and "then runs `make test`" in " ".join(README.split())


def test_the_manual_is_a_page_of_the_book_and_the_readme_points_to_it():
    assert MANUAL.is_file() and "book/manual.ipynb" in README
    toc = (ROOT / "_toc.yml").read_text()
    assert "- file: book/manual" in toc.split("caption: Reference")[1]


def _manual_text():
    cells = json.loads(MANUAL.read_text())["cells"]
    return "\n".join("".join(c["source"]) for c in cells)


def test_the_manual_names_every_option_of_every_command():
    text = _manual_text()
    parser = cli.build_parser()
    commands = next(a for a in parser._actions if a.dest == "command").choices
    for name, sub in commands.items():
        assert f'run("{name}", "--help"' in text, name
        flags = {f for a in sub._actions for f in a.option_strings if f.startswith("--")}
        unnamed = sorted(f for f in flags - {"--help"} if f"`{f}" not in text
                         and f'"{f}"' not in text)
        assert unnamed == [], (name, unnamed)


# --- Figures ------------------------------------------------------------------------------

#: A time the README states: a number with a unit of time.
TIME = re.compile(r"\b\d+(?:\.\d+)?\s?(?:ms|s|sec|seconds?|min|minutes?|h|hours?)\b")
#: A count of tests.
TEST_COUNT = re.compile(r"\b\d[\d,]*\s+(?:\w+\s+)?tests\b")


def _table_rows(text, heading):
    """The rows of the first table after ``heading``, as lists of cells."""
    section = text.split(heading, 1)[1]
    rows = []
    for line in section.splitlines():
        if line.startswith("|"):
            rows.append([c.strip() for c in line.strip("|").split("|")])
        elif rows:
            break
    return rows[2:]  # past the header and its rule


def _readme_times():
    return {row[0]: row[2] for row in _table_rows(README, "## Two commands")}


def _measured():
    """RESULTS.md's record: command -> (README's figure, measured wall time [s])."""
    rows = _table_rows(RESULTS, "## The README's times")
    out = {}
    for row in rows:
        seconds = re.match(r"(\d+(?:\.\d+)?) s", row[2])
        assert seconds, row
        out[row[0]] = (row[1], float(seconds.group(1)))
    return out


def _rounded(seconds: float) -> str:
    """How the README states a measured time: whole minutes from 90 s, else 5 s steps."""
    if seconds >= 90:
        return f"{round(seconds / 60)} min"
    return f"{max(5, 5 * round(seconds / 5))} s"


def test_the_readmes_times_are_the_measured_ones():
    stated, measured = _readme_times(), _measured()
    assert {"`make quick`", "`make book`"} <= set(stated)
    for command, figure in stated.items():
        assert command in measured, f"{command}: no measurement in benchmarks/RESULTS.md"
        recorded, seconds = measured[command]
        assert figure == recorded, (command, figure, recorded)
        assert figure == _rounded(seconds), (command, figure, seconds)


def test_the_readme_states_no_other_time_and_no_count_of_tests():
    # The table of measured times is the one place for them.
    prose = "\n".join(line for line in README.splitlines() if not line.startswith("| `make "))
    assert TIME.findall(prose) == [], "a time the README states must be in its measured table"
    assert TEST_COUNT.findall(README) == []


@pytest.mark.parametrize("text, found", [("took 45 s here", True), ("about 3 min", True),
                                         ("Python 3.11", False), ("Eqs. 1–9", False)])
def test_the_time_pattern(text, found):
    assert bool(TIME.search(text)) is found
