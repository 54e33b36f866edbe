"""The development loops, timed side by side with a baseline tree (benchmarks/RESULTS.md).

Run from the repository root with the project's venv:

    .venv/bin/python benchmarks/dev_loops.py --baseline DIR [--repeat 3] [--loops quick test book]
                                             [--chapter 09_collision_check] [--logs DIR]

``quick``: ``make quick`` here and in the baseline, alternating, ``--repeat`` times each.
``test``: ``make -k test`` likewise (``-k`` so that a failing stage does not hide the time of
the others; the exit status is reported). ``book``: here, in this order, ``make book-fresh``
(no cache), ``make book`` with nothing changed, with one chapter's code changed (a comment
added to its first code cell; ``--chapter``, by default the slowest), and with the package
changed (a comment added to ``graspnb/__init__.py``); each change is undone right after its
run. The baseline's ``make book`` (every chapter executed, as it always does) runs between
them. For every run: the wall time, the exit status, the load average (1 min) just before
it, and for ``make book`` how many chapters it executed. Each run's output goes to
``--logs``. ``PYTHONPATH`` is set to each tree, so that a venv shared between trees imports
the tree under test. The machine is shared and noisy: compare only numbers from one run.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import time
from pathlib import Path

from _timing import children_cpu  # from this folder (make and everything it ran)

ROOT = Path(__file__).resolve().parents[1]


def load() -> str:
    return f"{os.getloadavg()[0]:.2f}"


def run(tree: Path, target: list[str], logs: Path, label: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree))
    before = load()
    start, cpu = time.perf_counter(), children_cpu()
    done = subprocess.run(["make", *target], cwd=tree, env=env, capture_output=True, text=True)
    seconds, cpu = time.perf_counter() - start, children_cpu() - cpu
    log = logs / f"{label}.log"
    log.write_text(done.stdout + "\n--- stderr ---\n" + done.stderr)
    executed = re.findall(r"executing (\d+) of (\d+) chapters", done.stdout)
    if "none executed" in done.stdout:
        executed = [("0", "all")]
    result = {"label": label, "tree": str(tree), "target": " ".join(target),
              "seconds": seconds, "cpu": cpu, "status": done.returncode, "load": before,
              "executed": executed[0][0] if executed else None,
              # myst-nb executing a chapter itself (none should: the cache has them all)
              "built_executing": done.stdout.count("Executing notebook"), "log": str(log)}
    print(f"{label:40s} {seconds:8.1f} s  CPU {cpu:7.1f} s  status {done.returncode}  "
          f"load {before}"
          + (f"  executed {result['executed']}" if result["executed"] is not None else ""),
          flush=True)
    return result


def change(path: Path, edit):
    original = path.read_bytes()
    path.write_text(edit(path.read_text()))
    return lambda: path.write_bytes(original)


def comment_first_code_cell(text: str) -> str:
    # The first code cell's source list opens with "%matplotlib inline\n".
    marker = '"%matplotlib inline\\n",'
    assert marker in text
    return text.replace(marker, marker + '\n    "# benchmarks/dev_loops.py\\n",', 1)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", type=Path, required=True)
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--loops", nargs="*", default=["quick", "test", "book"])
    parser.add_argument("--chapter", default="09_collision_check")
    parser.add_argument("--logs", type=Path, default=ROOT / "_build" / "dev_loops")
    args = parser.parse_args()
    args.logs.mkdir(parents=True, exist_ok=True)
    base = args.baseline.resolve()
    results = []
    print(f"start: {subprocess.run(['uptime'], capture_output=True, text=True).stdout.strip()}")
    for loop in args.loops:
        for k in range(args.repeat):
            if loop == "quick":
                results.append(run(ROOT, ["quick"], args.logs, f"quick {k} this tree"))
                results.append(run(base, ["quick"], args.logs, f"quick {k} baseline"))
            elif loop == "test":
                results.append(run(ROOT, ["-k", "test"], args.logs, f"test {k} this tree"))
                results.append(run(base, ["-k", "test"], args.logs, f"test {k} baseline"))
            elif loop == "book":
                results.append(run(ROOT, ["book-fresh"], args.logs, f"book {k} fresh"))
                results.append(run(base, ["book"], args.logs, f"book {k} baseline a"))
                results.append(run(ROOT, ["book"], args.logs, f"book {k} nothing changed"))
                undo = change(ROOT / "book" / f"{args.chapter}.ipynb", comment_first_code_cell)
                try:
                    results.append(run(ROOT, ["book"], args.logs,
                                       f"book {k} one chapter changed ({args.chapter})"))
                finally:
                    undo()
                results.append(run(base, ["book"], args.logs, f"book {k} baseline b"))
                undo = change(ROOT / "graspnb" / "__init__.py",
                              lambda text: text + "# benchmarks/dev_loops.py\n")
                try:
                    results.append(run(ROOT, ["book"], args.logs, f"book {k} code changed"))
                finally:
                    undo()
                results.append(run(ROOT, ["book"], args.logs,
                                   f"book {k} nothing changed, after undoing"))
    print(f"end: {subprocess.run(['uptime'], capture_output=True, text=True).stdout.strip()}")
    groups = {}
    for r in results:
        groups.setdefault(re.sub(r" \d+ ", " ", r["label"]), []).append(r)
    print("\n| run | median [s] | runs [s] | CPU [s] | exit status | load (1 min) before "
          "| chapters executed |")
    print("|---|---|---|---|---|---|---|")
    for label, rs in groups.items():
        times = [r["seconds"] for r in rs]
        print(f"| {label} | {statistics.median(times):.1f} | "
              f"{', '.join(f'{t:.1f}' for t in times)} | "
              f"{', '.join(format(r['cpu'], '.0f') for r in rs)} | "
              f"{', '.join(str(r['status']) for r in rs)} | {', '.join(r['load'] for r in rs)} | "
              f"{', '.join(str(r['executed']) for r in rs if r['executed'] is not None)} |")


if __name__ == "__main__":
    main()
