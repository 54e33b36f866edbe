"""The environment is locked: requirements.lock pins everything, requirements.txt's direct
pins are in it at the same versions, and pyproject declares every import of the package."""

import ast
import re
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;#]+)\s*(#.*)?$")
#: Import names that differ from their distribution's.
DISTRIBUTION = {"PIL": "pillow", "mujoco": "mujoco", "tomlkit": "tomlkit"}


def name(text):
    return re.sub(r"[-_.]+", "-", text).lower()


def pins(path):
    found = {}
    for line in path.read_text().splitlines():
        line = line.strip()
        if not line or line.startswith("#") or line == "-e .":
            continue
        match = PIN.match(line)
        assert match, f"{path.name}: not a pin: {line!r}"
        found[name(match[1])] = match[2]
    return found


def test_the_lock_pins_every_line():
    assert len(pins(ROOT / "requirements.lock")) > 50


def test_every_direct_pin_is_in_the_lock_at_the_same_version():
    lock, direct = pins(ROOT / "requirements.lock"), pins(ROOT / "requirements.txt")
    assert {k: v for k, v in direct.items() if lock.get(k) != v} == {}


@pytest.mark.slow
def test_pyproject_declares_every_import_of_the_package():
    declared = {name(re.split(r"[<>=!~\[ ]", d)[0]) for d in tomllib.loads(
        (ROOT / "pyproject.toml").read_text())["project"]["dependencies"]}
    imported = set()
    for path in (ROOT / "graspnb").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                imported |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                imported.add(node.module.split(".")[0])
    third_party = {m for m in imported if m not in sys.stdlib_module_names and m != "graspnb"}
    missing = {m for m in third_party if name(DISTRIBUTION.get(m, m)) not in declared}
    assert missing == set()
    # ... and each declared dependency has a direct pin, so the lock covers it.
    assert declared <= set(pins(ROOT / "requirements.txt"))


def test_make_and_ci_install_from_the_lock():
    makefile = (ROOT / "Makefile").read_text()
    assert "-r requirements.lock" in makefile and "--no-deps -e ." in makefile
    assert re.search(r"STAMP := .*requirements\.lock", makefile)
    assert "make test" in (ROOT / ".ci" / "run").read_text()
