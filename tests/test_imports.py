"""Start-up: the numeric paths never import sympy (it costs about half a second)."""

import json
import subprocess
import sys

import pytest
from conftest import EXAMPLES

#: Simulations and subprocesses: `make quick` leaves these out, `make test` runs them.
pytestmark = pytest.mark.slow


def modules_after(code: str) -> set:
    """The modules loaded after running ``code`` in a fresh interpreter."""
    script = code + "\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=120, check=True)
    return set(json.loads(out.stdout.strip().splitlines()[-1]))


@pytest.mark.parametrize("code", [
    "import graspnb",
    "import graspnb.grasp_file, graspnb.studies.survey, graspnb.model.friction",
    "from graspnb.model import spatial; from graspnb.grasp_file import read_grasp_file; "
    f"spatial.from_planar(read_grasp_file({str(EXAMPLES / 'fig1_ffp_r50.toml')!r}).grasp)"
    ".stiffness_matrices()",
    "import numpy as np; from graspnb.studies import ellipsoids; "
    "from graspnb import assess_many; "
    "p, _ = ellipsoids.axis_grasp(np.array([[3.0, 2, 1]])); assess_many("
    "ellipsoids.ellipsoid_grasp([[3.0, 2, 1]], [np.eye(3)], [[0.0] * 3], p, 0.0, 30.0, 3.0))",
    f"from graspnb import cli; cli.main(['analyze', {str(EXAMPLES / 'fig1_ffp_r50.toml')!r}])",
    f"from graspnb import cli; cli.main(['analyze', {str(EXAMPLES / 'fig1_ffp_r50.toml')!r},"
    " '--critical', 'contact.3.finger_radius'])",
    f"from graspnb import cli; cli.main(['analyze', {str(EXAMPLES / 'ellipsoid_six_flat.toml')!r},"
    " '--critical', 'contact.1.finger_radius'])",
    "from graspnb import cli; cli.main(['survey', '--samples', '2000', '--workers', '1'])",
    "from graspnb import cli; cli.main(['survey', '--samples', '2000', '--workers', '1', "
    "'--friction', 'stick'])",
])
def test_no_sympy_on_the_numeric_paths(code):
    """Found: `import graspnb` loaded sympy (0.47-0.66 s); the two tests said to check it
    read only the modules' own import lines."""
    assert "sympy" not in modules_after(code)


def test_a_derivation_still_imports_sympy_when_it_runs():
    assert "sympy" in modules_after("from graspnb.model.contact import local_stiffness_symbolic"
                                    "\nlocal_stiffness_symbolic()")
