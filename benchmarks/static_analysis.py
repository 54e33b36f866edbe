"""Wall-clock benchmark of the static analysis and the commands (benchmarks/RESULTS.md).

Run from the repository root with the project's venv:

    .venv/bin/python benchmarks/static_analysis.py [--repeat 5] [--baseline DIR] [--chapter]
                                                   [--book] [--test]

Commands are timed side by side in one run, interleaved, and the median is quoted, since the
machines are shared and noisy. ``--baseline DIR`` runs the same commands against another
checkout of the package (``git worktree add DIR <commit>``), imported from DIR through
PYTHONPATH, so that before and after are measured in the same minutes. ``--chapter`` also
executes chapter 4 (the stability chapter) under nbmake, in both trees. ``--book`` times a clean
``make book`` and ``--test`` a whole ``make test`` (venv present); both are slow.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run(command, tree: Path) -> float:
    env = dict(os.environ, PYDEVD_DISABLE_FILE_VALIDATION="1")
    if tree != ROOT:
        env["PYTHONPATH"] = str(tree)
    start = time.perf_counter()
    subprocess.run(command, cwd=tree, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL, env=env)
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--baseline", type=Path, help="another checkout to compare against")
    parser.add_argument("--chapter", action="store_true", help="also execute chapter 4")
    parser.add_argument("--book", action="store_true", help="also time a clean make book")
    parser.add_argument("--test", action="store_true", help="also time make test")
    args = parser.parse_args()
    py = [sys.executable]
    cases = {  # name: (command, runs in the baseline too, target [s])
        "python -m graspnb table1": (py + ["-m", "graspnb", "table1"], True, 3.0),
        "python -m graspnb threshold ffp": (py + ["-m", "graspnb", "threshold", "ffp"], True,
                                            None),
        "python -m graspnb analyze examples/table1_case4_ffp.toml": (
            py + ["-m", "graspnb", "analyze", "examples/table1_case4_ffp.toml"], False, 1.0),
        "python -m graspnb survey (200,000 grasps)": (py + ["-m", "graspnb", "survey"], False,
                                                      5.0),
    }
    if args.chapter:
        cases["chapter 4 under nbmake"] = (py + ["-m", "pytest", "-q", "--nbmake", "-p",
                                                 "no:cacheprovider",
                                                 "book/04_stability.ipynb"], True, None)
    trees = [ROOT] + ([args.baseline.resolve()] if args.baseline else [])
    times = {(name, tree): [] for name in cases for tree in trees}
    for _ in range(args.repeat):
        for name, (command, both, _) in cases.items():
            for tree in trees:
                if tree == ROOT or both:
                    times[name, tree].append(run(command, tree))
    once = {}
    if args.book:
        once["make book (clean, venv present)"] = (run(["make", "book"], ROOT), 60.0)
    if args.test:
        once["make test (venv present)"] = (run(["make", "test"], ROOT), None)
    print(f"{'command':58s} {'median [s]':>10s} {'min [s]':>8s} {'baseline [s]':>12s} "
          f"{'target':>7s}")
    for name, (_, both, target) in cases.items():
        now = times[name, ROOT]
        before = times.get((name, trees[-1])) if len(trees) > 1 and both else None
        base = f"{statistics.median(before):12.2f}" if before else f"{'—':>12s}"
        goal = f"{target:7.0f}" if target else f"{'—':>7s}"
        print(f"{name:58s} {statistics.median(now):10.2f} {min(now):8.2f} {base} {goal}")
    for name, (seconds, target) in once.items():
        goal = f"{target:7.0f}" if target else f"{'—':>7s}"
        print(f"{name:58s} {seconds:10.2f} {'':8s} {'—':>12s} {goal}")


if __name__ == "__main__":
    main()
