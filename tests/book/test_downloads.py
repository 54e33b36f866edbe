"""What a reader can take away from the built book: the example files and the survey data."""

import base64
import csv
import io
import os
import re
from pathlib import Path

import pytest

pytestmark = pytest.mark.book

ROOT = Path(__file__).resolve().parents[2]
HTML = Path(os.environ.get("GRASPNB_BOOK_HTML") or ROOT / "_build" / "html")
IN_CI = os.environ.get("CI", "").lower() == "true"


def _page(name):
    path = HTML / "book" / f"{name}.html"
    if not path.is_file():
        if IN_CI:
            pytest.fail(f"{path} is missing (required under CI=true)")
        pytest.skip(f"{path} is missing: build the book first (make book)")
    return path.read_text(encoding="utf-8")


def _downloads(page):
    return re.findall(r'href="(\.\./_downloads/[^"]+\.toml)"', page)


@pytest.mark.parametrize("name, planar", [("06_tip_radius", True),
                                          ("10_beyond_the_plane", False)])
def test_the_example_files_download_from_the_pages_that_use_them(name, planar):
    links = _downloads(_page(name))
    shipped = {p.name: p.read_bytes() for p in (ROOT / "examples").glob("*.toml")}
    found = {Path(link).name: (HTML / "book" / link).resolve() for link in links}
    assert found and set(found) <= set(shipped)
    for file, path in found.items():
        assert path.read_bytes() == shipped[file], file  # the file itself, as shipped
    spatial = {"ellipsoid_six_flat.toml", "sphere_six_fingers.toml"}
    assert (spatial & set(found)) == (set() if planar else spatial)
    if planar:
        assert {"fig1_ffp_r50.toml", "concave_tip.toml"} <= set(found)


def test_the_spatial_survey_downloads_as_csv():
    page = _page("10_beyond_the_plane")
    found = re.search(r'<a download="spatial_survey.csv" href="data:text/csv;base64,([^"]+)"',
                      page)
    assert found
    rows = list(csv.reader(io.StringIO(base64.b64decode(found.group(1)).decode())))
    header, body = rows[0], rows[1:]
    assert header[0] == "geometry" and "flat, springs rigid" in header and len(body) == 10_000
    assert {cell for row in body for cell in row[1:]} <= {"0", "1"}


def test_the_front_page_ships_the_repository_it_was_built_from():
    """No public address to link to: the front page links to the repository's own files at
    the commit the book was built from, every file git tracks there and nothing else."""
    import subprocess
    import tarfile

    page = _page("index")
    found = re.search(r'<a href="(\.\./_downloads/graspnb-source\.tar\.gz)" download>'
                      r'graspnb-source\.tar\.gz</a>, commit ([0-9a-f]{12})', page)
    assert found, "the front page names no source archive"
    link, commit = found.groups()
    with tarfile.open(HTML / "book" / link, "r:gz") as archive:
        names = {m.name.removeprefix("graspnb/") for m in archive.getmembers() if m.isfile()}
    tracked = subprocess.run(["git", "-C", str(ROOT), "ls-tree", "-r", "--name-only", commit],
                             capture_output=True, text=True)
    if tracked.returncode != 0:
        pytest.skip(f"commit {commit} is not in this repository")
    assert names == set(tracked.stdout.split())
    assert {"README.md", "Makefile", "graspnb/__init__.py", "_toc.yml"} <= names
