"""Start-up: the numeric paths never import sympy (it costs about half a second)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import EXAMPLES

import graspnb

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


def _import_graph() -> dict:
    """Every module of graspnb and the graspnb modules it imports (those inside functions
    included), read from the source with ast."""
    import ast

    root = Path(graspnb.__file__).parent
    modules = {}
    for path in root.rglob("*.py"):
        parts = path.relative_to(root.parent).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    graph = {name: set() for name in modules}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                base = package.split(".")[:len(package.split(".")) - node.level + 1] \
                    if node.level else []
                target = ".".join(base + ([node.module] if node.module else []))
                subs = [f"{target}.{a.name}" for a in node.names
                        if f"{target}.{a.name}" in modules]
                found = subs + ([target] if len(subs) < len(node.names) else [])
            elif isinstance(node, ast.Import):
                found = [a.name for a in node.names]
            else:
                continue
            graph[name] |= {m for m in found if m in modules and m != name}
    return graph


def test_no_module_imports_a_module_that_imports_it():
    """Found: the planar and spatial twins of the grasp-file reader, report and --critical
    imported each other (three cycles). One module per job, for both dimensions."""
    graph = _import_graph()
    reach = {}

    def reachable(start):
        if start not in reach:
            seen, todo = set(), list(graph[start])
            while todo:
                m = todo.pop()
                if m not in seen:
                    seen.add(m)
                    todo += graph[m]
            reach[start] = seen
        return reach[start]

    cycles = sorted(m for m in graph if m in reachable(m))
    assert cycles == []


def test_no_planar_and_spatial_twin_modules():
    """One grasp file module per job, one verdict module: no ``_spatial*`` twins."""
    root = Path(graspnb.__file__).parent
    assert sorted(p.name for p in (root / "grasp_file").glob("*spatial*")) == []
    assert not (root / "model" / "spatial_stability.py").exists()
