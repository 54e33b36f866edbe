"""Time one MuJoCo threshold of a spatial grasp: median of a few runs.

The grasp: an ellipsoid (20, 15, 12) mm held by six sphere tips at its axis ends; r*
is the critical tip radius of the long-axis pair (model: 7.683721 mm). Run with
``PYTHONPATH=. python benchmarks/spatial_mujoco.py``.
"""

import statistics
import time

import numpy as np

from graspnb.dynamics.spatial import Ellipsoid, SpatialModel
from graspnb.dynamics.threshold import resolved_threshold
from graspnb.studies import ellipsoids

SEMI = np.array([20.0, 15.0, 12.0])


def make(r):
    points, _ = ellipsoids.axis_grasp(SEMI)
    grasp = ellipsoids.ellipsoid_grasp(
        SEMI[None], np.eye(3)[None], np.zeros((1, 3)), points[None],
        np.array([[r, r, 50.0, 50.0, 50.0, 50.0]]), np.full((1, 6), 20.0),
        np.array([[1.0, 1.0, 1.5, 1.5, 1.5, 1.5]]))
    return SpatialModel(grasp, Ellipsoid(tuple(SEMI)))


def main(repeats: int = 3):
    seconds, found = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        found = resolved_threshold(make, (7.0, 8.0), make(7.0).resolution)
        seconds.append(time.perf_counter() - start)
    print(f"r* = {found.r_star:.5f} mm (+- {found.uncertainty:.1e}), "
          f"{len(found.evaluations)} evaluations, {found.steps} steps; "
          f"median {statistics.median(seconds):.2f} s of {repeats} "
          f"({found.steps / statistics.median(seconds):.3g} steps/s)")


if __name__ == "__main__":
    main()
