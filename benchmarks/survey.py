"""Wall-clock benchmark of the survey of random grasps (issue target: 200,000 grasps <= 5 s).

Run from the repository root with the project's venv:

    .venv/bin/python benchmarks/survey.py [--repeat 5] [--loop 2000] [--contacts 3]

Times, side by side in one run, with medians over ``--repeat`` runs:

* the whole command ``python -m graspnb survey --samples 200000`` (imports included),
  with two worker processes and with one;
* inside one process: sampling, the batch verdicts (``assess_many`` in the survey's
  chunks), and the per-grasp loop (``assess_stability`` on each grasp, on the first
  ``--loop`` grasps, quoted per grasp and extrapolated to 200,000).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

from _timing import wall  # from this folder

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = 200_000


def median_time(function, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--loop", type=int, default=2000, help="grasps in the per-grasp loop")
    parser.add_argument("--contacts", type=int, default=3)
    parser.add_argument("--tips", default="mixed")
    args = parser.parse_args()

    from graspnb import assess_many, assess_stability
    from graspnb.studies import survey

    load = os.getloadavg()[0]
    print(f"load average (1 min) at start: {load:.2f} on {os.cpu_count()} cores")
    command = [sys.executable, "-m", "graspnb", "survey", "--samples", str(SAMPLES),
               "--tips", args.tips, "--contacts", str(args.contacts)]
    rows = []
    for workers in (2, 1):
        times = wall(command + ["--workers", str(workers)], args.repeat)
        rows.append((f"survey command, {workers} worker(s), imports included",
                     statistics.median(times), min(times)))

    chunks = [survey.CHUNK] * (SAMPLES // survey.CHUNK)

    def sample():
        return [survey.sample_grasps(args.tips, args.contacts, size, seed=i)
                for i, size in enumerate(chunks)]

    t_sample, sampled = median_time(sample, args.repeat)
    t_batch, _ = median_time(lambda: [assess_many(s.grasps) for s in sampled], args.repeat)
    first = sampled[0].grasps
    count = min(args.loop, len(first))

    def loop():
        return [assess_stability(first.grasp(i)).status for i in range(count)]

    t_loop, statuses = median_time(loop, max(1, args.repeat // 2))
    batch_status = assess_many(first).status[:count]
    assert list(batch_status) == statuses, "batch and loop disagree"
    per_loop = t_loop / count
    per_batch = t_batch / SAMPLES
    rows += [(f"sampling {SAMPLES} grasps (one process)", t_sample, None),
             (f"batch verdicts, assess_many on {SAMPLES} (one process)", t_batch, None),
             (f"per-grasp loop, assess_stability, {count} grasps", t_loop, None),
             (f"per-grasp loop extrapolated to {SAMPLES}", per_loop * SAMPLES, None)]
    print(f"{'what':62s} {'median [s]':>10s} {'min [s]':>8s}")
    for name, median, low in rows:
        print(f"{name:62s} {median:10.2f} {'' if low is None else f'{low:8.2f}'}")
    print(f"per grasp: batch {1e6 * per_batch:.1f} us, loop {1e6 * per_loop:.0f} us, "
          f"loop / batch = {per_loop / per_batch:.0f}")


if __name__ == "__main__":
    main()
