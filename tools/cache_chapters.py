"""Execute the chapters into the jupyter-cache that the books are built from.

Both books are built in jupyter-book's ``cache`` mode from one cache folder, named after a
checksum of everything a chapter's outputs depend on besides the chapter itself: the
package, the examples, the book's extensions and the lock (the Makefile's ``STATE``). A
change anywhere there gives a new, empty folder, so no page can come from another state of
the code. Within the folder, jupyter-cache matches each chapter by its code cells and their
metadata: a chapter whose code changed is missing from the cache, one whose text alone
changed is not (its outputs are the same).

``execute`` runs the chapters with nbmake, side by side, on copies (never in ``book/``: in
``WORK_DIR/book``, with the examples beside them, as the chapters expect), and stores the
executed copies in the cache; nbmake adds timing metadata to every cell it runs, so each
executed cell gets its chapter's own metadata back before it is stored. ``make test`` runs
every chapter (``--all``: it tests them, each once); ``make book`` only those the cache lacks.
Those that pass are stored even when another fails. The chapters that took longest when last
executed here start first (``chapter-seconds.json`` beside the caches), and an idle worker
takes a chapter queued for the other, so that both finish close together. ``check`` fails
when the cache lacks a chapter: the books are built only from a full cache, so jupyter-book
never executes one.
Beside ``CACHE_DIR``, only the caches of the two other states used last are kept.

Usage:
  ``python tools/cache_chapters.py execute [--all] [--workers N] SOURCE_DIR CACHE_DIR WORK_DIR``
  ``python tools/cache_chapters.py missing SOURCE_DIR CACHE_DIR``  (prints one chapter a line)
  ``python tools/cache_chapters.py check SOURCE_DIR CACHE_DIR``  (status 1 if one is missing)
  ``python tools/cache_chapters.py store SOURCE_DIR EXECUTED_DIR CACHE_DIR``
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from xml.etree import ElementTree

import nbformat
from jupyter_cache import get_cache
from jupyter_cache.base import CacheBundleIn

#: Copied beside the chapters: what they read (``../examples/...``).
BESIDE = ("examples",)
#: How many caches (of the last states used) are kept.
KEEP = 3
#: The seconds each chapter took when it was last executed here (beside the caches): the
#: longest start first, so that the two workers finish together.
SECONDS = "chapter-seconds.json"
#: The order before any run has been timed here: the longest on this project's machine
#: (2026-12-24), the others after them by name. Only the order matters.
LONGEST = ("10_beyond_the_plane", "09_collision_check", "06_tip_radius",
           "11_designing_a_grasp", "05_dynamic_check", "08_contacts_that_stick")


def missing(source: Path, cache_dir: Path) -> list[Path]:
    """The chapters of ``source`` that the cache has no execution of."""
    cache = get_cache(str(cache_dir))
    lacking = []
    for path in sorted(source.glob("*.ipynb")):
        try:
            cache.match_cache_notebook(nbformat.read(path, as_version=4))
        except KeyError:
            lacking.append(path)
    return lacking


def store(source: Path, executed: Path, cache_dir: Path, names=None) -> int:
    """Store the executed copies in ``executed`` (those named, or all) in the cache."""
    notebooks = sorted(executed.glob("*.ipynb"))
    if names is not None:
        notebooks = [p for p in notebooks if p.name in names]
    if not notebooks:
        print(f"no executed chapters in {executed}", file=sys.stderr)
        return 2
    cache = get_cache(str(cache_dir))
    for path in notebooks:
        notebook = nbformat.read(path, as_version=4)
        original = nbformat.read(source / path.name, as_version=4)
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


def prune(cache_dir: Path, keep: int = KEEP) -> None:
    """Mark ``cache_dir`` as used now and remove all but the ``keep`` caches (of other states
    beside it) used last: a branch switched back to finds its cache, the disk stays bounded."""
    cache_dir.mkdir(parents=True, exist_ok=True)
    os.utime(cache_dir)
    others = [p for p in cache_dir.parent.iterdir() if p.is_dir() and p.name.isdigit()]
    others.sort(key=lambda p: (p == cache_dir, p.stat().st_mtime), reverse=True)
    for other in others[keep:]:
        shutil.rmtree(other)


def _read_seconds(seconds_file: Path) -> dict:
    """The chapters' recorded seconds (``SECONDS``); none when the file is missing or broken."""
    try:
        seconds = json.loads(seconds_file.read_text())
    except (OSError, ValueError):
        return {}
    return seconds if isinstance(seconds, dict) else {}


def longest_first(chapters: list[Path], seconds_file: Path) -> list[Path]:
    """The chapters, those that took longest when last timed first (see ``SECONDS``)."""
    seconds = _read_seconds(seconds_file)

    def expected(path):
        known = seconds.get(path.name)
        if isinstance(known, (int, float)):
            return -float(known), path.name
        hint = LONGEST.index(path.stem) if path.stem in LONGEST else len(LONGEST)
        return -1e9 + hint, path.name  # not yet timed: before every timed one

    return sorted(chapters, key=expected)


def _record_seconds(report: Path, seconds_file: Path) -> None:
    if not report.is_file():
        return
    seconds = _read_seconds(seconds_file)
    for case in ElementTree.parse(report).getroot().iter("testcase"):
        seconds[case.get("name")] = round(float(case.get("time", 0.0)), 1)
    seconds_file.write_text(json.dumps(seconds, indent=1, sort_keys=True) + "\n")


def execute(source: Path, cache_dir: Path, work: Path, every: bool, workers: int) -> int:
    start = time.perf_counter()
    prune(cache_dir)
    chapters = sorted(source.glob("*.ipynb")) if every else missing(source, cache_dir)
    if not chapters:
        print(f"every chapter is in {cache_dir}: none executed")
        return 0
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    shutil.copytree(source, work / source.name)
    for name in BESIDE:
        if (source.parent / name).is_dir():
            shutil.copytree(source.parent / name, work / name)
    seconds_file = cache_dir.parent / SECONDS
    chapters = longest_first(chapters, seconds_file)
    copies = [work / source.name / path.name for path in chapters]
    print(f"executing {len(copies)} of {len(list(source.glob('*.ipynb')))} chapters: "
          + " ".join(path.stem for path in chapters), flush=True)
    workers = max(0, min(workers, len(copies)))
    report = work / "nbmake.xml"
    # worksteal: an idle worker takes the next chapter queued on the other.
    command = [sys.executable, "-m", "pytest", "--nbmake", "--overwrite", "-p",
               "no:cacheprovider", "-n", str(workers if workers > 1 else 0),
               *(["--dist", "worksteal"] if workers > 1 else []),
               f"--junitxml={report}", *map(str, copies)]
    done = subprocess.run(command)
    _record_seconds(report, seconds_file)
    # The chapters that passed are stored even when another failed: the next run executes
    # only the failed ones.
    passed = _passed(report) & {path.name for path in chapters}
    status = store(source, work / source.name, cache_dir, passed) if passed else 0
    print(f"executed {len(copies)} chapters ({len(passed)} passed, cached) in "
          f"{time.perf_counter() - start:.1f} s")
    return done.returncode or status


def _passed(report: Path) -> set[str]:
    """The notebooks that nbmake's items passed, from its JUnit report."""
    if not report.is_file():
        return set()
    passed = set()
    for case in ElementTree.parse(report).getroot().iter("testcase"):
        if not any(child.tag in ("failure", "error", "skipped") for child in case):
            passed.add(case.get("name"))
    return passed


def check(source: Path, cache_dir: Path) -> int:
    """Status 1, naming them, if the cache lacks a chapter: a book is never built from a
    cache that would make jupyter-book execute a chapter itself (in ``book/``)."""
    lacking = missing(source, cache_dir) if cache_dir.is_dir() else sorted(source.glob("*.ipynb"))
    if lacking:
        print(f"{cache_dir} has no run of " + ", ".join(p.name for p in lacking)
              + " (did nbmake fail on it?)", file=sys.stderr)
        return 1
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("execute", help="execute chapters into the cache")
    run.add_argument("--all", action="store_true", help="every chapter, cached or not")
    run.add_argument("--workers", type=int, default=2)
    run.add_argument("source", type=Path)
    run.add_argument("cache", type=Path)
    run.add_argument("work", type=Path)
    lack = commands.add_parser("missing", help="the chapters the cache lacks")
    lack.add_argument("source", type=Path)
    lack.add_argument("cache", type=Path)
    full = commands.add_parser("check", help="status 1 if the cache lacks a chapter")
    full.add_argument("source", type=Path)
    full.add_argument("cache", type=Path)
    keep = commands.add_parser("store", help="store executed copies in the cache")
    keep.add_argument("source", type=Path)
    keep.add_argument("executed", type=Path)
    keep.add_argument("cache", type=Path)
    args = parser.parse_args(argv)
    if args.command == "execute":
        return execute(args.source, args.cache, args.work, args.all, args.workers)
    if args.command == "check":
        return check(args.source, args.cache)
    if args.command == "missing":
        for path in missing(args.source, args.cache):
            print(path.name)
        return 0
    return store(args.source, args.executed, args.cache)


if __name__ == "__main__":
    sys.exit(main())
