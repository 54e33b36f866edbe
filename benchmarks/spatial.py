"""Wall-clock benchmark of the spatial verdicts (issue target: a survey of 100,000 six-finger
ellipsoid grasps in at most 5 s on 2 workers), with the per-grasp loop beside it.

Run from the repository root with the project's venv:

    .venv/bin/python benchmarks/spatial.py [--repeat 3] [--loop 2000]

Rows, interleaved round by round so that the machine's load falls on each alike:

- ``spatial_survey`` of 100,000 geometries with one tip shape (sampling included) on 1 and
  2 workers, and with its three tip shapes on 2 workers;
- the same verdicts one grasp at a time (``assess_many`` on arrays of one), timed on
  ``--loop`` grasps and scaled to 100,000.

Medians and minima over ``--repeat`` rounds.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from graspnb.model.spatial import SpatialGraspArray
from graspnb.model.stability import assess_many
from graspnb.studies import spatial_survey as ss

SAMPLES = 100_000
FIELDS = ("position", "direction", "finger_radii", "object_radii", "stiffness", "preload",
          "finger_axis", "object_axis")


def _survey(workers, tips):
    start = time.perf_counter()
    ss.spatial_survey(SAMPLES, seed=1, workers=workers, tips=tips)
    return time.perf_counter() - start


def _loop(n):
    grasps = ss.sample_geometry(np.random.default_rng(2), n).grasps(0.0)
    start = time.perf_counter()
    for i in range(n):
        one = SpatialGraspArray(*(getattr(grasps, f)[i:i + 1] for f in FIELDS),
                                equilibrium_tolerance=1e-8)
        assess_many(one, spectrum=False)
    return (time.perf_counter() - start) * SAMPLES / n


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--loop", type=int, default=2000)
    args = parser.parse_args()
    rows = {"survey, 1 tip, 1 worker": lambda: _survey(1, {"pointed": 0.0}),
            "survey, 1 tip, 2 workers": lambda: _survey(2, {"pointed": 0.0}),
            "survey, 3 tips, 2 workers": lambda: _survey(2, None),
            f"per-grasp loop (x {SAMPLES // args.loop})": lambda: _loop(args.loop)}
    print(f"load average (1 min) at start: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    times = {name: [] for name in rows}
    for _ in range(args.repeat):
        for name, run in rows.items():
            times[name].append(run())
    print(f"{'100,000 six-finger grasps':36s} {'median [s]':>10s} {'min [s]':>8s}")
    for name, values in times.items():
        print(f"{name:36s} {statistics.median(values):10.2f} {min(values):8.2f}")


if __name__ == "__main__":
    main()
