"""Stability maps as one batch against the per-grasp loop, and the analyze command.

Run from the repository root with the project's venv:

    .venv/bin/python benchmarks/maps.py [--size 400] [--repeat 3] [--loop-grasps 4000]
                                        [--full-loop] [--analyze]

The map is the Fig. 1 grasp (contacts 1 and 2 flat, k = 30 N/mm, F_n0 = 3 N) on a grid of
``size`` x ``size`` points over the geometry of tip 3 (tip radius on a face, then vertex radius
under a flat finger) and r, as in chapter 6. The batch builds one GraspArray and calls
assess_many once. The loop calls assess_stability on each Grasp (built beforehand); by default it
runs on an evenly strided subset of the grid and its time is scaled to the whole grid
(``--full-loop`` runs all of it). Both run side by side in one process; medians are quoted,
since the machine is shared. ``--analyze`` also times ``python -m graspnb analyze`` on a
three-contact file, imports included.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from _timing import wall  # from this folder

from graspnb import assess_stability
from graspnb.studies import tips

ROOT = Path(__file__).resolve().parents[1]


def grid(size):
    t = (np.arange(size) + 0.5) / size * 2.0
    r = np.linspace(-150.0, 150.0, size)
    finger, obj = tips.path_radii(t)
    return finger[None, :], obj[None, :], r[:, None]


def batch(size):
    finger, obj, r = grid(size)
    return tips.stability_map("ff", finger, obj, r)


def loop(size, count):
    """assess_stability grasp by grasp on ``count`` evenly strided grid points."""
    finger, obj, r = (np.ravel(v) for v in np.broadcast_arrays(*grid(size)))
    picks = np.linspace(0, finger.size - 1, min(count, finger.size)).round().astype(int)
    array = tips.fig1_tip_array("ff", finger[picks], obj[picks], r[picks])
    grasps = [array.grasp(i) for i in range(len(array))]  # built before the clock starts
    start = time.perf_counter()
    status = [assess_stability(g).status for g in grasps]
    return time.perf_counter() - start, picks, status


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=400)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--loop-grasps", type=int, default=4000)
    parser.add_argument("--full-loop", action="store_true")
    parser.add_argument("--analyze", action="store_true")
    args = parser.parse_args()
    n = args.size**2
    count = n if args.full_loop else args.loop_grasps
    batch_times, loop_times = [], []
    for _ in range(args.repeat):  # side by side, so that both see the same machine load
        start = time.perf_counter()
        result = batch(args.size)
        batch_times.append(time.perf_counter() - start)
        seconds, picks, status = loop(args.size, count)
        loop_times.append(seconds / len(picks))
        # The two paths must agree before their times mean anything.
        assert list(result.status.ravel()[picks]) == status
    batch_s = statistics.median(batch_times)
    per_grasp = statistics.median(loop_times)
    print(f"| what | measured (median of {args.repeat}) |")
    print("|---|---|")
    print(f"| {args.size} x {args.size} map, one batch (GraspArray + assess_many) | "
          f"{batch_s:.2f} s ({batch_s / n * 1e6:.1f} us per grasp; min {min(batch_times):.2f} s)"
          " |")
    scaled = "" if count >= n else f", scaled from {len(picks)} grasps"
    print(f"| same map, per-grasp loop (assess_stability on each) | {per_grasp * n:.1f} s "
          f"({per_grasp * 1e6:.0f} us per grasp{scaled}) |")
    print(f"| ratio loop / batch | {per_grasp * n / batch_s:.0f} |")
    print(f"| verdicts compared between the two paths | {len(picks)} per run, all equal |")
    if args.analyze:
        example = str(ROOT / "examples" / "fig1_ffp_r50.toml")
        commands = {
            "python -c 'import graspnb'": [sys.executable, "-c", "import graspnb"],
            "python -m graspnb analyze fig1_ffp_r50.toml": [sys.executable, "-m", "graspnb",
                                                            "analyze", example],
            "... --json": [sys.executable, "-m", "graspnb", "analyze", example, "--json"],
            "... --critical contact.3.finger_radius": [
                sys.executable, "-m", "graspnb", "analyze", example, "--critical",
                "contact.3.finger_radius"],
        }
        repeat = max(5, args.repeat)
        for name, command in commands.items():
            times = wall(command, repeat)
            print(f"| `{name}` (with imports) | {statistics.median(times):.2f} s median of "
                  f"{repeat} (min {min(times):.2f}) |")


if __name__ == "__main__":
    main()
