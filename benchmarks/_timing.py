"""Timing helpers shared by the benchmark scripts (imported from their own folder)."""

from __future__ import annotations

import resource
import statistics
import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def children_cpu() -> float:
    """User and system time [s] of this process's finished children (and theirs)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def wall(command, repeat):
    """Wall-clock times [s] of ``repeat`` runs of a command, from the repository root."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run(command, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        times.append(time.perf_counter() - start)
    return times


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
