"""Put chapters that nbmake executed into the cache the test book is built from.

``make test`` executes every chapter once: nbmake runs copies of them (in
``.chapters``, never in ``book/``) with ``--overwrite``, and this script stores those
executed copies in a jupyter-cache folder whose name is a checksum of the package, the
examples and the chapters (the Makefile's ``STATE``). The test book is then built in
``cache`` mode from that folder, so no chapter runs twice, and a page can never come from
another state of the package: a change anywhere gives a new, empty folder.

The cache matches a chapter by its code and its cells' metadata; nbmake adds timing
metadata to every cell it runs, so each executed cell gets its chapter's own metadata back.

Usage: ``python tools/cache_chapters.py SOURCE_DIR EXECUTED_DIR CACHE_DIR``
"""

from __future__ import annotations

import sys
from pathlib import Path

import nbformat
from jupyter_cache import get_cache
from jupyter_cache.base import CacheBundleIn


def main(source: str, executed: str, cache_dir: str) -> int:
    notebooks = sorted(Path(executed).glob("*.ipynb"))
    if not notebooks:
        print(f"no executed chapters in {executed}", file=sys.stderr)
        return 2
    cache = get_cache(cache_dir)
    for path in notebooks:
        notebook = nbformat.read(path, as_version=4)
        original = nbformat.read(Path(source) / path.name, as_version=4)
        if [c.source for c in original.cells] != [c.source for c in notebook.cells]:
            print(f"{path} is not an executed copy of {source}/{path.name}", file=sys.stderr)
            return 2
        for cell, mine in zip(notebook.cells, original.cells, strict=True):
            cell.metadata = mine.metadata
        if not any(cell.get("outputs") for cell in notebook.cells if cell.cell_type == "code"):
            print(f"{path} has no outputs: was it executed?", file=sys.stderr)
            return 2
        cache.cache_notebook_bundle(CacheBundleIn(notebook, str(path.resolve())),
                                    check_validity=False, overwrite=True)
    print(f"cached {len(notebooks)} executed chapters in {cache_dir}")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 4:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        sys.exit(2)
    sys.exit(main(*sys.argv[1:]))
