"""What ships stands alone: nothing points outside the repository."""

import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_nothing_that_ships_points_outside_the_repository():
    """A user who clones the repository has no ../shared/ and no GEOMETRY.md."""
    tracked = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                             cwd=ROOT, capture_output=True, text=True, check=True).stdout
    shipped = [ROOT / name for name in tracked.splitlines()
               if (ROOT / name).is_file() and Path(name).suffix in {
                   ".py", ".ipynb", ".md", ".toml", ".yml", ".cff", ".bib", ".txt", ".cfg",
                   ".css", ".html"}]
    offenders = [str(p.relative_to(ROOT)) for p in shipped
                 if p != Path(__file__) and ("GEOMETRY.md" in p.read_text()
                                             or "../shared" in p.read_text())]
    # The checks that look for these words are allowed to name them.
    assert sorted(offenders) == ["tests/book/test_book_offline.py",
                                 "tests/book/test_notebooks.py"]
