"""Time one MuJoCo threshold of a spatial grasp: median of a few runs.

The grasp: an ellipsoid (20, 15, 12) mm held by six sphere tips at its axis ends; r*
is the critical tip radius of the long-axis pair (model: 7.683721 mm). Then the contact
softness series: r* for several contact stiffnesses (solref) and impedances (solimp), to
show it converges to the model's as the contact stiffens. Run with
``PYTHONPATH=. python benchmarks/spatial_mujoco.py`` (``--softness`` for the series only).
"""

import dataclasses
import statistics
import sys
import time

import numpy as np

from graspnb.dynamics.spatial import DEFAULT_SETTINGS, Ellipsoid, SpatialModel
from graspnb.dynamics.threshold import resolved_threshold
from graspnb.studies import ellipsoids

SEMI = np.array([20.0, 15.0, 12.0])


#: The model's r* [mm] (bisection of K_tot's smallest eigenvalue, tests/dynamics).
MODEL_R_STAR = 7.683721


def make(r, settings=DEFAULT_SETTINGS):
    points, _ = ellipsoids.axis_grasp(SEMI)
    grasp = ellipsoids.ellipsoid_grasp(
        SEMI[None], np.eye(3)[None], np.zeros((1, 3)), points[None],
        np.array([[r, r, 50.0, 50.0, 50.0, 50.0]]), np.full((1, 6), 20.0),
        np.array([[1.0, 1.0, 1.5, 1.5, 1.5, 1.5]]))
    return SpatialModel(grasp, Ellipsoid(tuple(SEMI)), settings)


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


#: (contact_stiffness [1/ms^2], impedance): the chosen setting is (1e3, 0.99).
SOFTNESS = ((250.0, 0.99), (500.0, 0.99), (1e3, 0.99), (2e3, 0.99), (4e3, 0.99),
            (1e3, 0.95), (1e3, 0.98))


def softness_series(levels=SOFTNESS):
    """r* at each contact softness, and its error against the model's."""
    rows = []
    for k_c, d in levels:
        s = dataclasses.replace(DEFAULT_SETTINGS, contact_stiffness=k_c, impedance=d)
        try:
            found = resolved_threshold(lambda r, s=s: make(r, s), (7.0, 8.0),
                                       make(7.0, s).resolution)
            text = (f"r* = {found.r_star:.7f} mm, {found.r_star / MODEL_R_STAR - 1:+.2e} "
                    f"(+- {found.uncertainty:.1e} mm), {found.seconds:.1f} s")
        except Exception as err:  # noqa: BLE001 - a level that fails is reported, not fatal
            found, text = None, f"failed: {type(err).__name__}: {err}"
        print(f"contact_stiffness {k_c:g} 1/ms^2, impedance {d:g}: {text}", flush=True)
        rows.append((k_c, d, None if found is None else found.r_star))
    return rows


if __name__ == "__main__":
    if "--softness" not in sys.argv:
        main()
    softness_series()
