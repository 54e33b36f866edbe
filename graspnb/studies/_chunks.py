"""Surveys in chunks: each chunk its own random stream, shared among worker processes.

Chunk i draws from the seed's i-th spawned stream (``SeedSequence(seed, spawn_key=(i,))``),
made only when the chunk runs, so the numbers depend on the seed and the sample size, never
on how many processes share the work.
"""

from __future__ import annotations

import numpy as np


def chunk_sizes(samples: int, chunk: int) -> list:
    """``samples`` split into chunks of ``chunk`` (the last one shorter)."""
    return [chunk] * (samples // chunk) + ([samples % chunk] if samples % chunk else [])


def stream(seed: int, i: int) -> np.random.SeedSequence:
    """The random stream of chunk ``i``."""
    return np.random.SeedSequence(seed, spawn_key=(i,))


def run_chunks(function, jobs, workers: int) -> list:
    """``[function(*job) for job in jobs]``, on ``workers`` processes, in order.

    'spawn' is safe with numpy's threads on every Python; this process takes its share of
    the chunks (every ``workers``-th) while the others start.
    """
    if workers <= 1 or len(jobs) <= 1:
        return [function(*job) for job in jobs]
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    results = [None] * len(jobs)
    with ProcessPoolExecutor(workers - 1,
                             mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = {i: pool.submit(function, *job) for i, job in enumerate(jobs) if i % workers}
        for i in range(0, len(jobs), workers):
            results[i] = function(*jobs[i])
        for i, future in futures.items():
            results[i] = future.result()
    return results
