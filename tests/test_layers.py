"""The package's layers, checked: what each subpackage may import (lazy imports included).

- ``graspnb.model`` (contact, grasp, stability, potential, friction) imports nothing above it.
- ``graspnb.dynamics`` (the pymunk models and the identification of their motion) uses the
  grasp's data and the contact potential, never the stability analysis it is meant to check,
  nor the paper's results or the studies.
- ``graspnb.studies`` (the paper, its tables, tip radii, surveys) may use both.
- The command line, grasp files, plotting and formatting sit on top; nothing below imports them.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "graspnb"
ALLOWED = {
    "graspnb.model": {"graspnb.model", "graspnb._validate"},
    "graspnb.dynamics": {"graspnb.dynamics", "graspnb._validate", "graspnb.model.grasp",
                         "graspnb.model.potential"},
    "graspnb.studies": {"graspnb.studies", "graspnb.model", "graspnb.dynamics",
                        "graspnb._validate"},
}
MODULES = sorted(p for p in PACKAGE.rglob("*.py") if p.parent != PACKAGE)


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(source: str, package: str) -> set[str]:
    """Every graspnb module that ``source`` (in ``package``) imports, anywhere, absolute."""
    found = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("graspnb")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("graspnb"):
                continue
            if node.module is None or target in ("graspnb", "graspnb.model", "graspnb.dynamics",
                                                 "graspnb.studies"):
                found |= {f"{target}.{a.name}" for a in node.names}
            else:
                found.add(target)
    return found


def allowed(layer: str, target: str) -> bool:
    return any(target == a or target.startswith(a + ".") for a in ALLOWED[layer])


@pytest.mark.parametrize("path", MODULES, ids=lambda p: module_name(p))
def test_module_imports_only_from_its_layer_and_below(path):
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    layer = ".".join(name.split(".")[:2])
    bad = sorted(t for t in imports(path.read_text(), package) if not allowed(layer, t))
    assert bad == [], f"{module_name(path)} imports {bad}"


def test_every_module_sits_in_a_layer():
    top = {p.stem for p in PACKAGE.glob("*.py")}
    assert top == {"__init__", "__main__", "_validate", "cli", "formatting", "grasp_file",
                   "plotting"}
    assert {p.parent.name for p in MODULES} == {"model", "dynamics", "studies"}


def test_the_checker_sees_a_violation():
    """The import walk finds lazy and relative imports (so the test above can fail)."""
    lazy = "def f():\n    from ..model.stability import assess_stability\n"
    found = imports(lazy, "graspnb.dynamics")
    assert found == {"graspnb.model.stability"}
    assert not allowed("graspnb.dynamics", "graspnb.model.stability")
    assert imports("from .. import plotting\n", "graspnb.studies") == {"graspnb.plotting"}


def test_nothing_that_ships_points_outside_the_repository():
    """A user who clones the repository has no ../shared/ and no GEOMETRY.md."""
    root = PACKAGE.parent
    shipped = [p for p in root.rglob("*") if p.is_file() and p.suffix in {
        ".py", ".ipynb", ".md", ".toml", ".yml", ".cff", ".bib", ".txt", ".cfg", ".css"}
        and not {".git", ".venv", "_build"} & set(p.parts) and ".egg-info" not in str(p)]
    offenders = [str(p.relative_to(root)) for p in shipped
                 if p != Path(__file__) and ("GEOMETRY.md" in p.read_text()
                                             or "../shared" in p.read_text())]
    # The checks that look for these words are allowed to name them.
    assert sorted(offenders) == ["tests/test_book_offline.py", "tests/test_notebooks.py"]
