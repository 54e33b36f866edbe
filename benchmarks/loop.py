"""The development loop and start-up, side by side with another tree (issue targets in RESULTS.md).

Run from the repository root with the project's venv:

    .venv/bin/python benchmarks/loop.py [--repeat 9] [--baseline DIR] [--make quick test]

Start-up: ``python -c "import numpy"`` against ``python -m graspnb analyze
examples/fig1_ffp_r50.toml`` (and the baseline's ``analyze``, when it has the file), interleaved,
medians quoted. ``--make`` times the named targets of this tree's Makefile and, with
``--baseline``, the same targets of the baseline's Makefile where it has them, each in its own
venv, alternating the two trees. The machines are shared and noisy: compare only numbers from
the same run.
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
EXAMPLE = "examples/fig1_ffp_r50.toml"


def timed(command, cwd: Path, env=None) -> float:
    start = time.perf_counter()
    done = subprocess.run(command, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                          env=env, text=True)
    seconds = time.perf_counter() - start
    if done.returncode not in (0, 1):  # analyze exits 1 for an unstable grasp
        raise SystemExit(f"{command} in {cwd} failed:\n{done.stderr[-2000:]}")
    return seconds


def has_target(tree: Path, target: str) -> bool:
    text = (tree / "Makefile").read_text()
    return any(line.startswith(f"{target}:") for line in text.splitlines())


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=9, help="start-up runs per command")
    parser.add_argument("--baseline", type=Path, help="another checkout to compare against")
    parser.add_argument("--make", nargs="*", default=[], help="Makefile targets to time")
    args = parser.parse_args()
    if args.repeat < 1:
        raise SystemExit("--repeat must be at least 1")
    trees = [ROOT] + ([args.baseline.resolve()] if args.baseline else [])
    env = dict(os.environ, PYDEVD_DISABLE_FILE_VALIDATION="1")
    py = sys.executable
    startup = {"python -c 'import numpy'": ([py, "-c", "import numpy"], ROOT, None),
               f"analyze {EXAMPLE}": ([py, "-m", "graspnb", "analyze", EXAMPLE], ROOT, None)}
    if args.baseline and (trees[1] / EXAMPLE).is_file():
        startup[f"baseline: analyze {EXAMPLE}"] = (
            [py, "-m", "graspnb", "analyze", EXAMPLE], trees[1],
            dict(env, PYTHONPATH=str(trees[1])))
    times = {name: [] for name in startup}
    for _ in range(args.repeat):
        for name, (command, cwd, extra) in startup.items():
            times[name].append(timed(command, cwd, extra or env))
    print(f"{'command':60s} {'median [s]':>10s} {'min [s]':>8s}")
    for name, values in times.items():
        print(f"{name:60s} {statistics.median(values):10.3f} {min(values):8.3f}")
    numpy = statistics.median(times["python -c 'import numpy'"])
    ours = statistics.median(times[f"analyze {EXAMPLE}"])
    print(f"analyze costs {ours - numpy:+.3f} s over importing numpy (target +0.25 s)")
    for target in args.make:
        for tree in trees:
            if not has_target(tree, target):
                print(f"make {target:10s} {str(tree):40s} (no such target)")
                continue
            seconds = timed(["make", target], tree, env)
            print(f"make {target:10s} {str(tree):40s} {seconds:10.1f} s")


if __name__ == "__main__":
    main()
