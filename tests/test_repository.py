"""What ships stands alone: nothing points outside the repository."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_nothing_that_ships_points_outside_the_repository():
    """A user who clones the repository has no ../shared/ and no GEOMETRY.md."""
    shipped = [p for p in ROOT.rglob("*") if p.is_file() and p.suffix in {
        ".py", ".ipynb", ".md", ".toml", ".yml", ".cff", ".bib", ".txt", ".cfg", ".css",
        ".html"} and not {".git", ".venv", "_build", ".jupyter_cache"} & set(p.parts)
        and ".egg-info" not in str(p)]
    offenders = [str(p.relative_to(ROOT)) for p in shipped
                 if p != Path(__file__) and ("GEOMETRY.md" in p.read_text()
                                             or "../shared" in p.read_text())]
    # The checks that look for these words are allowed to name them.
    assert sorted(offenders) == ["tests/book/test_book_offline.py",
                                 "tests/book/test_notebooks.py"]
