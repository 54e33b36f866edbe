"""Wall-clock benchmark of the static analysis (issue targets in README.md).

Run from the repository root with the project's venv:

    .venv/bin/python benchmarks/static_analysis.py [--repeat 5] [--book] [--test]

Commands are timed side by side in one run and the median is quoted, since
the machines are shared and noisy. ``--book`` times a clean ``make book``
(venv present) and ``--test`` a whole ``make test``; both are slow.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def wall(command, repeat, before=None):
    times = []
    for _ in range(repeat):
        if before:
            before()
        start = time.perf_counter()
        subprocess.run(command, cwd=ROOT, check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        times.append(time.perf_counter() - start)
    return times


def clean_book():
    shutil.rmtree(ROOT / "_build", ignore_errors=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--book", action="store_true", help="also time a clean make book")
    parser.add_argument("--test", action="store_true", help="also time make test")
    args = parser.parse_args()
    cases = {
        "python -m graspnb table1": ([sys.executable, "-m", "graspnb", "table1"], args.repeat,
                                     None, 3.0),
        "python -m graspnb threshold ffp": ([sys.executable, "-m", "graspnb", "threshold",
                                             "ffp"], args.repeat, None, 3.0),
    }
    if args.book:
        cases["make book (clean _build, venv present)"] = (["make", "book"], 1, clean_book, 60.0)
    if args.test:
        cases["make test (venv present)"] = (["make", "test"], 1, None, 180.0)
    print(f"{'command':42s} {'runs':>4s} {'median [s]':>10s} {'min [s]':>8s} {'target [s]':>10s}")
    for name, (command, repeat, before, target) in cases.items():
        times = wall(command, repeat, before)
        print(f"{name:42s} {repeat:4d} {statistics.median(times):10.2f} {min(times):8.2f} "
              f"{target:10.0f}")


if __name__ == "__main__":
    main()
