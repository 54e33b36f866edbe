"""Benchmark of the dynamic check (targets and results in benchmarks/RESULTS.md).

    .venv/bin/python benchmarks/dynamic_check.py [--repeat 3] [--chapter] [--tests]
                                                 [--sweep] [--baseline DIR] [--single-thread]

Prints, for every threshold, the simulated r*, its error against the model,
its uncertainty and the wall time; the steps per second of the project's
recording loop against a bare pymunk loop over the same space, side by side in
one process; with ``--chapter`` the wall time of executing the dynamic chapter,
with ``--tests`` that of the simulation tests, and with ``--sweep`` the largest
error over a sweep of centre of mass, inertia, masses and step size.

``--baseline DIR`` times an older tree against this one, side by side: the
thresholds, and with ``--chapter`` or ``--tests`` the chapter and the tests
(each tree its own). Each repeat runs both trees in fresh processes, one after
the other, so that both see the same load. Make the older tree with

    mkdir DIR && git archive COMMIT graspnb book tests pyproject.toml | tar -x -C DIR

Medians throughout, since the machines are shared and noisy.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from _timing import children_cpu, steps_per_second  # from this folder

ROOT = Path(__file__).resolve().parents[1]
BRACKET = (-100.0, 100.0)
INF = math.inf
TESTS = ("tests/test_simulation.py", "tests/test_identification.py")


def thresholds():
    """(name, shapes, k, make_model) for Table 2 rows b-e and the Table 1 cases."""
    from graspnb.dynamics.simulation import ForceModel
    from graspnb.studies import paper
    from graspnb.studies.paper import fig1_model

    rows = []
    for row in paper.PAPER_TABLE_2[1:]:
        k = tuple(INF if v is paper.sp.oo else float(v) for v in row.k)
        for where in ("finger", "object"):
            rows.append((f"Table 2 row {row.row}, springs in the {where}", "ffp", k,
                         lambda d, k=k, w=where: fig1_model("ffp", k, 3.0, d, w)))
    for shapes in paper.CASES:
        k = (30.0,) * 3
        rows.append((f"Table 1 {shapes}, constraint model", shapes, k,
                     lambda d, s=shapes: fig1_model(s, (30.0,) * 3, 3.0, d)))
        rows.append((f"Table 1 {shapes}, force model", shapes, k,
                     lambda d, s=shapes: ForceModel(paper.fig1_grasp(s, distance=d))))
    return rows


def sweep():
    """(name, shapes, k, make_model): Table 2 rows b-e and the force model, settings varied."""
    from graspnb.dynamics.base import SimulationSettings
    from graspnb.dynamics.simulation import ForceModel
    from graspnb.studies import paper
    from graspnb.studies.paper import fig1_model

    changes = {
        "centre (10, 0)": dict(centre_of_mass=(10.0, 0.0)),
        "centre (-6, 8), moment 10": dict(centre_of_mass=(-6.0, 8.0), object_moment=10.0),
        "centre (0, 10), moment 1000": dict(centre_of_mass=(0.0, 10.0), object_moment=1000.0),
        "centre (5, 5), object 0.2 g": dict(centre_of_mass=(5.0, 5.0), object_mass=0.2),
        "centre (-7, 0), object 5 g": dict(centre_of_mass=(-7.0, 0.0), object_mass=5.0),
        "centre (-5, -5), sliders 0.02 g": dict(centre_of_mass=(-5.0, -5.0), slider_mass=0.02),
        "centre (8, 3), sliders 1 g": dict(centre_of_mass=(8.0, 3.0), slider_mass=1.0),
        "centre (10, 0), step 0.005 ms": dict(centre_of_mass=(10.0, 0.0), time_step=0.005,
                                              steps=8000),
        "centre (0, -10), step 0.02 ms": dict(centre_of_mass=(0.0, -10.0), time_step=0.02,
                                              steps=2000),
    }
    rows = []
    for label, change in changes.items():
        s = dataclasses.replace(SimulationSettings(), **change)
        for row in paper.PAPER_TABLE_2[1:]:
            k = tuple(INF if v is paper.sp.oo else float(v) for v in row.k)
            for where in ("finger", "object"):
                rows.append((f"{label}: row {row.row}, {where}", "ffp", k,
                             lambda d, k=k, w=where, s=s: fig1_model("ffp", k, 3.0, d, w, s)))
        rows.append((f"{label}: force model", "ffp", (30.0,) * 3,
                     lambda d, s=s: ForceModel(paper.fig1_grasp("ffp", distance=d), s)))
    return rows


def run_thresholds(cases, repeat=1):
    """Simulated r* of each case: name -> (r*, error [mm], uncertainty [mm], seconds list)."""
    from graspnb.dynamics.threshold import simulated_threshold
    from graspnb.studies.tables import derive_threshold

    out = {}
    for name, shapes, k, make in cases:
        model_r = derive_threshold(shapes, k, 3.0).r_star
        times, cpu, found = [], [], None
        for _ in range(repeat):
            start = time.process_time()
            found = simulated_threshold(make, BRACKET)
            cpu.append(time.process_time() - start)
            times.append(found.seconds)
        out[name] = (found.r_star, found.r_star - model_r,
                     getattr(found, "uncertainty", math.nan), times, cpu)
    return out


def chapter_seconds(tree: Path) -> tuple[float, float]:
    """Wall time and CPU time (the kernel's) [s] of executing the tree's chapter 5."""
    import nbformat
    from nbclient import NotebookClient

    path = tree / "book" / "05_dynamic_check.ipynb"
    nb = nbformat.read(path, as_version=4)
    start, cpu = time.perf_counter(), children_cpu()
    NotebookClient(nb, timeout=600, resources={"metadata": {"path": str(path.parent)}}).execute()
    return time.perf_counter() - start, children_cpu() - cpu


def tests_seconds(tree: Path) -> tuple[float, float]:
    """Wall and CPU time [s] of the tree's simulation tests against the tree's own package."""
    start, cpu = time.perf_counter(), children_cpu()
    subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                    f"--rootdir={tree}", *(str(tree / t) for t in TESTS)],
                   cwd="/", env=_env(tree), check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start, children_cpu() - cpu


SINGLE_THREAD = {name: "1" for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                                         "MKL_NUM_THREADS")}


def _env(tree: Path) -> dict:
    # The tree's package first; the worker runs from "/", so no other graspnb is on the path.
    return {**os.environ, "PYTHONPATH": str(tree)}


def _worker(tree: Path, what: str) -> dict:
    """Time one item in a fresh process that imports the tree's package."""
    done = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--worker", what,
                           "--tree", str(tree)], cwd="/", env=_env(tree), check=True,
                          capture_output=True, text=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def compare(baseline: Path, repeat: int, chapter: bool, tests: bool):
    trees = {"this tree": ROOT, "baseline": baseline.resolve()}
    items = ["thresholds"] + (["chapter"] if chapter else []) + (["tests"] if tests else [])
    results = {what: {tree: [] for tree in trees} for what in items}
    for _ in range(repeat):
        for what in items:
            for tree, path in trees.items():
                results[what][tree].append(_worker(path, what))
    print(f"side by side, median of {repeat}: this tree ({ROOT}) against baseline ({baseline});"
          " wall time, CPU time in brackets")
    print(f"\n{'threshold':40s} {'this tree [s]':>15s} {'baseline [s]':>15s}"
          f" {'error [mm]':>10s} {'baseline':>9s}")

    def both(values):
        return (f"{statistics.median(v[0] for v in values):6.2f} "
                f"({statistics.median(v[1] for v in values):5.2f})")

    runs = results["thresholds"]
    for name in runs["this tree"][0]:
        now = [run[name] for run in runs["this tree"]]
        then = [run[name] for run in runs["baseline"]]
        print(f"{name:40s} {both([v[3:] for v in now]):>15s} {both([v[3:] for v in then]):>15s}"
              f" {now[-1][1]:10.1e} {then[-1][1]:9.1e}")
    total = {tree: [[sum(v[i] for v in run.values()) for i in (3, 4)] for run in runs[tree]]
             for tree in trees}
    print(f"{'sum over the thresholds':40s} {both(total['this tree']):>15s} "
          f"{both(total['baseline']):>15s}")
    for what, label in (("chapter", "chapter 05_dynamic_check executed"),
                        ("tests", "simulation tests (each tree its own)")):
        if what in results:
            now = [r["seconds"] for r in results[what]["this tree"]]
            then = [r["seconds"] for r in results[what]["baseline"]]
            print(f"{label:40s} {both(now):>15s} {both(then):>15s}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--chapter", action="store_true")
    parser.add_argument("--tests", action="store_true")
    parser.add_argument("--sweep", action="store_true")
    parser.add_argument("--baseline", type=Path)
    parser.add_argument("--single-thread", action="store_true",
                        help="one BLAS thread (on a loaded machine, spinning BLAS threads "
                             "dominate the small fits' wall and CPU times)")
    parser.add_argument("--worker", choices=("thresholds", "chapter", "tests"),
                        help=argparse.SUPPRESS)
    parser.add_argument("--tree", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.single_thread:  # before numpy is imported here or in any worker
        os.environ.update(SINGLE_THREAD)

    if args.worker == "thresholds":
        found = run_thresholds(thresholds())
        print(json.dumps({name: [r, e, u, t[0], c[0]] for name, (r, e, u, t, c) in
                          found.items()}))
        return
    if args.worker == "chapter":
        print(json.dumps({"seconds": chapter_seconds(args.tree)}))
        return
    if args.worker == "tests":
        print(json.dumps({"seconds": tests_seconds(args.tree)}))
        return
    if args.baseline is not None:
        compare(args.baseline, args.repeat, args.chapter, args.tests)
        return

    from graspnb.studies.paper import fig1_model

    print(f"{'threshold':44s} {'r* simulated':>16s} {'error [mm]':>10s} {'uncert. [mm]':>12s}"
          f" {'median [s]':>10s}")
    worst = 0.0
    for name, (r_star, error, uncertainty, times, _) in run_thresholds(thresholds(),
                                                                        args.repeat).items():
        worst = max(worst, abs(error))
        print(f"{name:44s} {r_star:16.10f} {error:10.1e} {uncertainty:12.1e} "
              f"{statistics.median(times):10.2f}")
    print(f"largest |error|: {worst:.1e} mm (target 1e-6)")

    if args.sweep:
        print(f"\n{'sweep (default settings, one change each)':56s} {'error [mm]':>10s}"
              f" {'uncert. [mm]':>12s}")
        worst = 0.0
        for name, (_, error, uncertainty, *_) in run_thresholds(sweep()).items():
            worst = max(worst, abs(error))
            print(f"{name:56s} {error:10.1e} {uncertainty:12.1e}")
        print(f"largest |error| over the sweep: {worst:.1e} mm (target 1e-6)")

    print(f"\n{'steps per second (median of 5)':44s} {'project':>10s} {'bare':>10s} {'ratio':>6s}")
    for name, model in (
            ("ffp row b, springs in the finger", fig1_model("ffp", (INF, INF, 30.0), 3.0, 60.1)),
            ("ffp row d, springs in the object",
             fig1_model("ffp", (30.0, INF, 30.0), 3.0, 60.1, "object")),
            ("ffp row e, springs in the finger", fig1_model("ffp", (30.0,) * 3, 3.0, 60.1))):
        project, bare = steps_per_second(model)
        print(f"{name:44s} {project:10.0f} {bare:10.0f} {project / bare:6.2f}")

    if args.chapter:
        wall, cpu = chapter_seconds(ROOT)
        print(f"\nchapter 05_dynamic_check executed in {wall:.1f} s (CPU {cpu:.1f} s; "
              "target 30 s)")
    if args.tests:
        wall, cpu = tests_seconds(ROOT)
        print(f"simulation tests ran in {wall:.1f} s (CPU {cpu:.1f} s)")


if __name__ == "__main__":
    main()
