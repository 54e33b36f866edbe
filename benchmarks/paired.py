"""Wall-clock benchmark of the paired survey (issue target: 200,000 geometries x 5 tips <= 10 s
with 2 workers), side by side with today's 200,000-grasp survey in the same run.

Run from the repository root with the project's venv:

    .venv/bin/python benchmarks/paired.py [--repeat 3] [--objects smooth polygon ...]

Each row is the whole command (imports included), interleaved round by round so that the
machine's load falls on every row alike; medians and minima over ``--repeat`` rounds.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys

from _timing import wall  # from this folder

SAMPLES = 200_000


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--objects", nargs="+",
                        default=["smooth", "polygon", "rounded", "ellipse", "superellipse"])
    args = parser.parse_args()
    base = [sys.executable, "-m", "graspnb", "survey", "--samples", str(SAMPLES),
            "--workers", "2"]
    commands = {"survey (today's: mixed tips on polygons)": base}
    for family in args.objects:
        commands[f"survey --paired --object {family} (5 tips)"] = base + [
            "--paired", "--object", family]
    print(f"load average (1 min) at start: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    times = {name: [] for name in commands}
    for _ in range(args.repeat):
        for name, command in commands.items():
            times[name] += wall(command, 1)
    print(f"{'command, 200000 samples, 2 workers':52s} {'median [s]':>10s} {'min [s]':>8s}")
    for name, values in times.items():
        print(f"{name:52s} {statistics.median(values):10.2f} {min(values):8.2f}")


if __name__ == "__main__":
    main()
