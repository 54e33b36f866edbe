import contextlib
import io
import os
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")  # before anything imports pyplot

import numpy as np
import pytest

from graspnb import Contact, Grasp


def random_equilibrium_grasp(rng, n_contacts=4, curved=True, rigid=()):
    """A random grasp whose positive preloads balance (rejection sampling).

    The preloads are the null vector of the 3 x n wrench matrix; draws are
    repeated until it has one sign. Curvatures are random and finite (some
    concave) with K_A + K_B > 0, or the pointed/flat limits when not curved.
    """
    for _ in range(10_000):
        points = rng.uniform(-40.0, 40.0, (n_contacts, 2))
        if n_contacts == 3:  # three forces balance only when their lines meet
            meet = rng.uniform(-20.0, 20.0, 2)
            normals = (meet - points) / np.linalg.norm(meet - points, axis=1)[:, None]
        else:
            angles = rng.uniform(0.0, 2 * np.pi, n_contacts)
            normals = np.c_[np.cos(angles), np.sin(angles)]
        W = np.array([normals[:, 0], normals[:, 1],
                      points[:, 0] * normals[:, 1] - points[:, 1] * normals[:, 0]])
        null = np.linalg.svd(W)[2][-1]
        if np.all(null > 0.05) or np.all(null < -0.05):
            break
    else:  # pragma: no cover
        raise RuntimeError("no equilibrium grasp found")
    preloads = 5.0 * np.abs(null) / np.abs(null).max()
    contacts = []
    for i in range(n_contacts):
        if curved:
            while True:
                ka, kb = rng.uniform(-0.2, 0.5, 2)
                if ka + kb > 0.02 and min(abs(ka), abs(kb)) > 1e-3:
                    break
        else:
            ka, kb = (np.inf, 0.0) if rng.random() < 0.5 else (0.0, np.inf)
        k = np.inf if i in rigid else rng.uniform(5.0, 50.0)
        contacts.append(Contact(points[i], normals[i], ka, kb, k, preloads[i]))
    return Grasp(contacts)


@pytest.fixture
def rng():
    return np.random.default_rng(0)


@dataclass
class Run:
    """What a command printed and returned (the fields of ``subprocess.CompletedProcess``)."""

    returncode: int
    stdout: str
    stderr: str


def run_cli(*args) -> Run:
    """``python -m graspnb ARGS`` in this process: the logic of the command line, fast.

    The entry point itself (a separate process) is tested in tests/cli/test_entry_point.py.
    """
    from graspnb import cli

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = cli.main([str(a) for a in args])
        except SystemExit as stop:  # argparse's own errors and --help
            status = stop.code if isinstance(stop.code, int) else 2
    return Run(status, out.getvalue(), err.getvalue())


EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def write(tmp_path, text, name="grasp.toml"):
    """Write a grasp file as a user would, and return its path."""
    path = tmp_path / name
    path.write_text(text)
    return path


#: One [[contact]] table of a grasp file, to be formatted.
CONTACT = """
[[contact]]
point = {point}
normal = {normal}
finger_radius = {finger_radius}
object_radius = {object_radius}
stiffness = {stiffness}
preload = {preload}
"""
#: Fig. 1 at r = 50 mm with six typed digits, as in examples/fig1_ffp_r50.toml.
FIG1 = ({"point": "[-25.980762, -15.0]", "normal": "[0.866025, 0.5]"},
        {"point": "[25.980762, -15.0]", "normal": "[-0.866025, 0.5]"},
        {"point": "[0.0, 50.0]", "normal": "[0.0, -1.0]"})
DEFAULTS = {"finger_radius": "0.0", "object_radius": "inf", "stiffness": "30.0",
            "preload": "3.0"}
#: Fingers 1 and 2 flat, as in the paper's Fig. 1 (the defaults make every tip pointed).
FLAT_12 = {"finger_radius1": "inf", "object_radius1": "0.0", "finger_radius2": "inf",
           "object_radius2": "0.0"}


def fig1_text(**changes):
    """Fig. 1 as a grasp file; ``changes`` maps 'FIELD3' (contact 3) etc. to new TOML text."""
    parts = []
    for i, base in enumerate(FIG1, start=1):
        fields = DEFAULTS | base
        fields |= {key[:-1]: value for key, value in changes.items() if key.endswith(str(i))}
        parts.append(CONTACT.format(**fields))
    return "".join(parts)
