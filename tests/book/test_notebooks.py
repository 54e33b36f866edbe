"""House rules for the chapters: committed clean, thin, importing the installed package."""

import ast
import base64
import json
import os
import re
import shutil
from pathlib import Path

import pytest

BOOK = Path(__file__).resolve().parents[2] / "book"
NOTEBOOKS = sorted(BOOK.glob("*.ipynb"))
TOC = (BOOK.parent / "_toc.yml").read_text()


def cells(path, kind=None):
    nb = json.loads(path.read_text())
    return [c for c in nb["cells"] if kind is None or c["cell_type"] == kind]


def source(cell):
    return "".join(cell["source"])


def test_there_are_chapters():
    assert len(NOTEBOOKS) >= 4


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_committed_without_outputs(path):
    dirty = [i for i, c in enumerate(cells(path, "code"))
             if c.get("outputs") or c.get("execution_count") is not None]
    assert dirty == [], f"strip the outputs of cells {dirty}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_imports_installed_package_without_path_hacks(path):
    code = [source(c) for c in cells(path, "code")]
    assert not any("sys.path" in s for s in code)
    first = code[0].strip().splitlines()
    # The inline backend is pinned so that figures show even where MPLBACKEND is set.
    assert first[0] == "%matplotlib inline"
    statements = ast.parse("\n".join(first[1:])).body
    assert all(isinstance(s, (ast.Import, ast.ImportFrom)) for s in statements)
    last = statements[-1]
    assert isinstance(last, ast.ImportFrom) and last.module.startswith("graspnb"), \
        "graspnb imports come last"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_opens_with_title_and_purpose(path):
    first = source(cells(path)[0]).strip().splitlines()
    assert first[0].startswith("# ")
    assert any("Eq" in line or "paper" in line for line in first[1:])


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_chapter_asserts_something(path):
    assert any("assert" in source(c) for c in cells(path, "code"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_chapter_is_in_the_toc(path):
    assert f"book/{path.stem}" in TOC


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_cell_has_a_unique_id(path):
    """nbformat warns of a cell without an id, and the chapters run with warnings as errors
    (a cell added by a script without one failed every run of its chapter)."""
    ids = [c.get("id") for c in cells(path)]
    assert all(isinstance(i, str) and i for i in ids) and len(set(ids)) == len(ids)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_figures_come_from_the_plotting_module(path):
    """Sizes come from plotting.figure (column width), images from plotting.png."""
    code = "\n".join(source(c) for c in cells(path, "code"))
    assert "figsize" not in code and "plt.subplots" not in code
    captioned = [c for c in cells(path, "code")
                 if "figure" in c.get("metadata", {}).get("mystnb", {})]
    for cell in captioned:
        last = source(cell).strip().splitlines()[-1]
        # Or a player that a plotting function made in this cell (its output is the figure).
        player = re.fullmatch(r"\w+", last) and re.search(
            rf"^{last} = plotting\.(stability_explorer|grasp_animation)\(", source(cell), re.M)
        assert "plotting.png(" in last or player, source(cell)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_captions_name_the_papers_figures(path):
    """Book figures are numbered by the book; a caption says "the paper's Fig. N"."""
    for cell in cells(path, "code"):
        figure = cell.get("metadata", {}).get("mystnb", {}).get("figure")
        if figure:
            caption = figure["caption"]
            assert not re.match(r"\s*Fig\. \d", caption), caption
            bare = re.findall(r"(?<!paper's )\bFig\. \d", caption)
            assert bare == [], caption


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_nothing_points_outside_the_repository(path):
    text = path.read_text()
    assert "GEOMETRY.md" not in text and "../shared" not in text


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_outputs_are_shown_where_they_are_made(path):
    """No glue: an output glued with display=False shows nowhere in Jupyter, and one pasted
    as well as displayed would show twice in the book. Captions go in the cell's metadata."""
    text = "\n".join(source(c) for c in cells(path))
    assert "glue(" not in text and "{glue" not in text


def _executed(path, tmp_path):
    """``path`` executed as JupyterLab would (nbclient, in a copy): the copy that nbmake ran
    in ``make test`` (``$GRASPNB_EXECUTED_CHAPTERS``, when it holds this chapter's cells),
    so that no chapter runs twice; else run here."""
    import nbclient
    import nbformat

    source = nbformat.read(path, as_version=4)
    folder = os.environ.get("GRASPNB_EXECUTED_CHAPTERS")
    if folder and (Path(folder) / path.name).is_file():
        executed = nbformat.read(Path(folder) / path.name, as_version=4)
        assert [c.source for c in executed.cells] == [c.source for c in source.cells], \
            f"{folder}/{path.name} is not an executed copy of {path}"
        return executed
    for name in ("book", "examples"):  # as the Makefile copies them for nbmake
        shutil.copytree(BOOK.parent / name, tmp_path / name)
    copy = tmp_path / "book" / path.name
    nbclient.NotebookClient(source, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(copy.parent)}}).execute()
    return source


@pytest.mark.slow
@pytest.mark.chapters
def test_chapter_1_shows_its_explorer_when_run_in_jupyter(tmp_path):
    """Executed as JupyterLab would (nbclient, in a copy), the explorer is its cell's output."""
    notebook = _executed(BOOK / "01_introduction.ipynb", tmp_path)
    shown = [(cell, output) for cell in notebook.cells if cell.cell_type == "code"
             for output in cell.outputs
             if 'class="graspnb-player"' in output.get("data", {}).get("text/html", "")]
    assert len(shown) == 1, "the explorer must be shown once"
    cell, output = shown[0]
    assert output.output_type == "execute_result"
    assert cell.metadata["mystnb"]["figure"]["name"] == "fig-explorer"  # numbered in the book
    player = output["data"]["text/html"]
    assert player.count('type="range"') == 2 and "<svg" in player and "<script>" in player
    assert len(output["data"]["text/plain"]) < 200  # a summary, not the frames
    # The explorer keeps its keys from JupyterLab's notebook shortcuts (arrows move a slider).
    assert 'root.addEventListener("keydown"' in player
    # Figures drawn at twice the density they are shown at: Jupyter sizes the image from
    # the output's metadata, as the book does.
    images = [output for cell in notebook.cells if cell.cell_type == "code"
              for output in cell.outputs if "image/png" in output.get("data", {})]
    assert images
    for image in images:
        data = base64.b64decode(image["data"]["image/png"])
        width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
        shown = image["metadata"]["image/png"]
        assert (shown["width"], shown["height"]) == (round(width / 2), round(height / 2))


# --- One notation (book/notation.md) ------------------------------------------------------

NOTATION = BOOK / "notation.md"


def test_notation_page_is_in_the_toc():
    assert NOTATION.is_file() and "book/notation" in TOC


def _heading_slugs(path):
    """The anchors MyST gives a notebook's headings (``myst_heading_anchors``): the slug of
    the heading's text without its math, which MyST leaves out."""
    import re

    from myst_parser.mdit_to_docutils.base import default_slugify

    return {default_slugify(re.sub(r"\$[^$]*\$", "", m.group(1))) for c in cells(path, "markdown")
            for m in re.finditer(r"^#{1,3} (.+)$", source(c), re.M)}


def test_notation_page_links_to_headings_that_exist():
    import re

    links = re.findall(r"\]\(([\w.]+\.ipynb)#([\w-]+)\)", NOTATION.read_text())
    assert len(links) >= 10
    for name, anchor in links:
        assert anchor in _heading_slugs(BOOK / name), (name, anchor)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_curvatures_are_K_A_and_K_B(path):
    """The notation page's symbols: no chapter writes a curvature as kappa."""
    assert "\\kappa" not in path.read_text()
