"""Benchmark of the dynamic check (issue targets in README.md).

    .venv/bin/python benchmarks/dynamic_check.py [--repeat 3] [--chapter]

Prints, for every threshold, the simulated r*, its error against the model
and the wall time; the steps per second of the project's recording loop
against a bare pymunk loop over the same space, side by side in one process;
and with ``--chapter`` the wall time of executing the dynamic chapter.
Medians throughout, since the machines are shared and noisy.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from pathlib import Path

from graspnb import paper
from graspnb.simulation import ForceModel, fig1_model, simulated_threshold
from graspnb.tables import derive_threshold

ROOT = Path(__file__).resolve().parents[1]
BRACKET = (-100.0, 100.0)
INF = math.inf


def thresholds():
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


def steps_per_second(model, steps=20_000, repeat=5):
    """Project recording loop against a bare loop over the same space, interleaved."""
    project, bare = [], []
    for _ in range(repeat):
        start = time.perf_counter()
        model.record(+1.0, steps)
        project.append(steps / (time.perf_counter() - start))
        space, _ = model.build_space(+1.0)
        start = time.perf_counter()
        for _ in range(steps):
            space.step(model.settings.time_step)
        bare.append(steps / (time.perf_counter() - start))
    return statistics.median(project), statistics.median(bare)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--chapter", action="store_true")
    args = parser.parse_args()

    print(f"{'threshold':44s} {'r* simulated':>16s} {'error [mm]':>10s} {'median [s]':>10s}")
    worst = 0.0
    for name, shapes, k, make in thresholds():
        model_r = derive_threshold(shapes, k, 3.0).r_star
        times, found = [], None
        for _ in range(args.repeat):
            found = simulated_threshold(make, BRACKET)
            times.append(found.seconds)
        error = found.r_star - model_r
        worst = max(worst, abs(error))
        print(f"{name:44s} {found.r_star:16.10f} {error:10.1e} {statistics.median(times):10.2f}")
    print(f"largest |error|: {worst:.1e} mm (target 1e-6)")

    print(f"\n{'steps per second (median of 5)':44s} {'project':>10s} {'bare':>10s} {'ratio':>6s}")
    for name, model in (
            ("ffp row b, springs in the finger", fig1_model("ffp", (INF, INF, 30.0), 3.0, 60.1)),
            ("ffp row d, springs in the object",
             fig1_model("ffp", (30.0, INF, 30.0), 3.0, 60.1, "object")),
            ("ffp row e, springs in the finger", fig1_model("ffp", (30.0,) * 3, 3.0, 60.1))):
        project, bare = steps_per_second(model)
        print(f"{name:44s} {project:10.0f} {bare:10.0f} {project / bare:6.2f}")

    if args.chapter:
        import nbformat
        from nbclient import NotebookClient

        path = ROOT / "book" / "05_dynamic_check.ipynb"
        nb = nbformat.read(path, as_version=4)
        start = time.perf_counter()
        NotebookClient(nb, timeout=600, resources={"metadata": {"path": str(path.parent)}}
                       ).execute()
        print(f"\nchapter 05_dynamic_check executed in {time.perf_counter() - start:.1f} s "
              "(target 30 s)")


if __name__ == "__main__":
    main()
