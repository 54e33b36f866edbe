"""Benchmark of the collision check (results in benchmarks/RESULTS.md, *Collision check*).

    .venv/bin/python benchmarks/collision.py [--repeat 3] [--settings] [--chapter]

Prints, side by side in one process and as medians over ``--repeat`` runs:

* every threshold of Table 1 (finite k) and Table 2 rows b-e found from
  pymunk's own contacts, against the model's r*, with its wall time;
* r*(rho) of three tip-radius families (round tip 3 on a face for ffp and ppp,
  a flat finger 3 on a rounded corner for ppf), against graspnb's static model
  (critical_distance on the same grasp with the finite curvature);
* steps per second of the project's recording loop against a bare pymunk loop
  over the same space;
* with ``--settings``, how collision_slop, collision_bias, the overlap, the
  solver iterations, the time step and a stiff spring in place of a fixed
  finger change the rest pose and r*;
* with ``--chapter``, the wall time of executing book/09_collision_check.ipynb.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import statistics
import time
from pathlib import Path

import numpy as np
from _timing import steps_per_second  # from this folder

from graspnb import Grasp
from graspnb.dynamics.base import SimulationError, SimulationSettings
from graspnb.dynamics.collision import CollisionModel
from graspnb.dynamics.collision_scene import CollisionSettings
from graspnb.dynamics.threshold import simulated_threshold
from graspnb.model.families import critical_distance
from graspnb.studies import paper
from graspnb.studies.paper import fig1_collision_model
from graspnb.studies.tables import derive_threshold

ROOT = Path(__file__).resolve().parents[1]
BRACKET = (-100.0, 100.0)
INF = math.inf


def threshold_cases():
    cases = [(f"Table 1 {shapes}", shapes, (30.0,) * 3) for shapes in paper.CASES]
    for row in paper.PAPER_TABLE_2[1:]:
        k = tuple(INF if v is paper.sp.oo else float(v) for v in row.k)
        cases.append((f"Table 2 row {row.row}", "ffp", k))
    return cases


def accuracy(repeat):
    print(f"{'threshold':16s} {'k [N/mm]':11s} {'model r*':>15s} {'collision r*':>15s} "
          f"{'error [mm]':>10s} {'steps':>6s} {'wall [s]':>8s} {'CPU [s]':>7s}")
    worst, slowest = 0.0, 0.0
    for name, shapes, k in threshold_cases():
        model = derive_threshold(shapes, k, 3.0).r_star
        wall, cpu = [], []
        for _ in range(repeat):
            start = time.process_time()
            found = simulated_threshold(lambda d, s=shapes, k=k: fig1_collision_model(s, k, 3.0, d),
                                        BRACKET)
            cpu.append(time.process_time() - start)
            wall.append(found.seconds)
        error = found.r_star - model
        worst, slowest = max(worst, abs(error)), max(slowest, statistics.median(wall))
        ks = ",".join("inf" if math.isinf(v) else f"{v:g}" for v in k)
        print(f"{name:16s} {ks:11s} {model:15.10f} {found.r_star:15.10f} {error:10.1e} "
              f"{found.steps:6d} {statistics.median(wall):8.2f} {statistics.median(cpu):7.2f}")
    print(f"largest |error| {worst:.1e} mm (target 1e-4, aim 1e-6); slowest threshold "
          f"{slowest:.2f} s wall, median (target 5 s)")


def round_tip3(shapes, radius, family):
    """Fig. 1 with tip 3 round on the object's face, or a flat finger 3 on a rounded corner."""
    def make(d):
        contacts = list(paper.fig1_grasp(shapes, distance=d).contacts)
        change = ({"finger_curvature": 1.0 / radius} if family == "face"
                  else {"object_curvature": 1.0 / radius})
        contacts[2] = dataclasses.replace(contacts[2], **change)
        return Grasp(contacts)
    return make


def tip_radius_curves(repeat):
    print(f"\n{'tip-radius curve':34s} {'rho [mm]':>8s} {'model r*':>15s} {'collision r*':>15s} "
          f"{'error [mm]':>10s} {'median [s]':>10s}")
    worst = 0.0
    for shapes, family, label in (("ffp", "face", "ffp, round tip 3 on the face"),
                                  ("ppp", "face", "ppp, round tip 3 on the face"),
                                  ("ppf", "vertex", "ppf, flat finger 3, rounded corner")):
        for radius in (0.05, 0.5, 2.0, 5.0):
            make = round_tip3(shapes, radius, family)
            model = critical_distance(make, BRACKET).r_star
            times = []
            for _ in range(repeat):
                found = simulated_threshold(lambda d, m=make: CollisionModel(m(d)), BRACKET)
                times.append(found.seconds)
            worst = max(worst, abs(found.r_star - model))
            print(f"{label:34s} {radius:8.2f} {model:15.10f} {found.r_star:15.10f} "
                  f"{found.r_star - model:10.1e} {statistics.median(times):10.2f}")
    print(f"largest |error| {worst:.1e} mm")


def speed():
    print(f"\n{'steps per second (median of 5)':44s} {'project':>10s} {'bare':>10s} {'ratio':>6s}")
    long = dataclasses.replace(SimulationSettings(), growth_limit=1e9)
    for name, model in (
            ("row b: two fixed fingers, one slider", fig1_collision_model(
                "ffp", (INF, INF, 30.0), 3.0, 60.1, settings=long)),
            ("row e: three sliders, convex object", fig1_collision_model(
                "ffp", (30.0,) * 3, 3.0, 60.1, settings=long)),
            ("ppp at r = -80: non-convex, 7 shapes", fig1_collision_model(
                "ppp", (30.0,) * 3, 3.0, -80.0, settings=long))):
        project, bare = steps_per_second(model)
        print(f"{name:44s} {project:10.0f} {bare:10.0f} {project / bare:6.2f}")


def settings_study():
    print("\nsettings (Table 2 row b: fixed fingers 1, 2; row e: three sliders); "
          "drift: largest rest motion over 20 ms without a kick")
    print(f"{'setting':44s} {'row':>3s} {'drift [mm]':>10s} {'r* error [mm]':>13s}")

    def one(label, row, k, collision=None, settings=None):
        collision = CollisionSettings() if collision is None else collision
        settings = SimulationSettings() if settings is None else settings
        model_r = derive_threshold("ffp", k, 3.0).r_star
        try:
            drift = np.max(np.abs(fig1_collision_model("ffp", k, 3.0, 65.0, settings=settings,
                                                       collision=collision).record(0.0, 2000)))
            found = simulated_threshold(lambda d: fig1_collision_model(
                "ffp", k, 3.0, d, settings=settings, collision=collision), (40.0, 80.0),
                max_uncertainty=INF)
            print(f"{label:44s} {row:>3s} {drift:10.1e} {found.r_star - model_r:13.1e}")
        except SimulationError as err:
            print(f"{label:44s} {row:>3s} {'':10s} error: {type(err).__name__}")

    for row, k in (("b", (INF, INF, 30.0)), ("e", (30.0,) * 3)):
        one("default: overlap 1e-7, slop 1e-6 mm", row, k)
        one("slop 1e-8 mm (below the overlap)", row, k, CollisionSettings(collision_slop=1e-8))
        one("slop 0.1 mm (pymunk's default)", row, k, CollisionSettings(collision_slop=0.1))
        one("slop 1e-8 mm, collision_bias 0.5 per ms", row, k,
            CollisionSettings(collision_slop=1e-8, collision_bias=0.5))
        one("overlap 1e-3, slop 2e-3 mm (LARGE_MOTION)", row, k,
            CollisionSettings(overlap=1e-3, collision_slop=2e-3))
        one("iterations 10", row, k, CollisionSettings(iterations=10))
        one("iterations 20", row, k, CollisionSettings(iterations=20))
        one("time step 0.005 ms (8000 steps)", row, k,
            settings=SimulationSettings(time_step=0.005, steps=8000))
    # A rigid contact as a stiff spring instead of a fixed finger: r* is the
    # finite-k model's, off row b by about 2 F / (3 K), and the step must shrink.
    stiff = 1e4
    k = (stiff, stiff, 30.0)
    settings = SimulationSettings(time_step=0.002, steps=20_000)
    found = simulated_threshold(lambda d: fig1_collision_model("ffp", k, 3.0, d, settings=settings),
                                (40.0, 80.0))
    print(f"row b with k1 = k2 = {stiff:g} N/mm springs (time step 0.002 ms): r* off row b by "
          f"{found.r_star - 60.0:.2e} mm (finite-k model: "
          f"{derive_threshold('ffp', k, 3.0).r_star - 60.0:.2e}), {found.seconds:.1f} s")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--settings", action="store_true")
    parser.add_argument("--chapter", action="store_true")
    args = parser.parse_args()
    accuracy(args.repeat)
    tip_radius_curves(args.repeat)
    speed()
    if args.settings:
        settings_study()
    if args.chapter:
        import nbformat
        from nbclient import NotebookClient

        path = ROOT / "book" / "09_collision_check.ipynb"
        nb = nbformat.read(path, as_version=4)
        start = time.perf_counter()
        NotebookClient(nb, timeout=900, resources={"metadata": {"path": str(path.parent)}}
                       ).execute()
        print(f"\nchapter 09_collision_check executed in {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main()
