"""The MuJoCo check of spatial grasps: accuracy of blind thresholds, the bias before, timings.

Every threshold is found blind (:func:`graspnb.dynamics.threshold.scanned_threshold` over a
range from the geometry, :func:`graspnb.studies.spatial_check.families`); the model's r* is
computed afterwards, only to compare.

- ``--accuracy``: every family, MuJoCo's r* against the model's, with its uncertainty;
- ``--before``: the same with the bare scene of before (``compensate=False``: finger
  springs k_n in series with the contact; ``patches=False``: the whole ellipsoid, where
  libccd's depth is off the axes), for the families with unequal springs;
- ``--softness``: r* of one family with unequal springs off the axes as the contact
  stiffens (solref's k and solimp's impedance), compensated and not;
- ``--time``: one blind threshold (the long pair of (20, 15, 12)), median of ``--repeat``.

Run with ``PYTHONPATH=. python benchmarks/spatial_mujoco.py --accuracy --before --softness
--time`` (all by default).
"""

import argparse
import dataclasses
import os
import statistics
import time

from graspnb.dynamics.spatial import SpatialModel
from graspnb.studies import spatial_check

#: The families of the softness series: one whose r* the springs move, one that shows what
#: is left after the compensation.
SERIES = ("turned (20, 15, 12), seed 21, unequal springs", "short pair of (20, 15, 12)")
#: (contact_stiffness [1/ms^2], impedance, compensate, patches): the default is (2000, 0.995,
#: True, True), K_c = 9.2e4 N/mm; the scene before was (1000, 0.99, False, False), K_c =
#: 2.3e4 N/mm as at (500, 0.995).
SOFTNESS = ((500.0, 0.995, True, True), (1000.0, 0.995, True, True),
            (2000.0, 0.995, True, True), (2000.0, 0.999, True, True),
            (2000.0, 0.995, True, False), (2000.0, 0.995, False, True),
            (500.0, 0.995, False, False), (1000.0, 0.995, False, False),
            (2000.0, 0.995, False, False), (2000.0, 0.999, False, False),
            (1000.0, 0.99, False, False))


def row(name, family, settings):
    """One blind threshold against the model's: a table row (or the reason it failed)."""
    start = time.perf_counter()
    try:
        found = spatial_check.compare_threshold(family.make, family.grid, family.model_bracket,
                                                settings)
    except Exception as err:  # noqa: BLE001 - a grasp that fails is reported, not fatal
        return f"| {name} | — | failed: {type(err).__name__}: {err} | | | |"
    s = found.simulated
    return (f"| {name} | {found.model:.7f} | {s.r_star:.7f} | {found.error / found.model:+.2e} "
            f"| {s.uncertainty / found.model:.1e} | {len(s.evaluations)}, "
            f"{time.perf_counter() - start:.0f} s |")


HEADER = ("| grasp | model r* [mm] | MuJoCo r* [mm] | relative error | uncertainty (relative) "
          "| evaluations, time |\n|---|---|---|---|---|---|")


def accuracy(families, before=False):
    print(HEADER)
    for name, family in families.items():
        settings = family.settings
        if before:
            if not family.unequal_springs:
                continue
            settings = dataclasses.replace(settings, compensate=False, patches=False)
        print(row(name, family, settings), flush=True)


def softness(families):
    for name in SERIES:
        family = families[name]
        print(f"{name}:\n| contact_stiffness [1/ms²] | impedance | K_c [N/mm] | compensated "
              "| patches | model r* [mm] | MuJoCo r* [mm] | relative error | uncertainty "
              "(relative) | evaluations, time |\n|---|---|---|---|---|---|---|---|---|---|")
        for k_c, d, compensate, patches in SOFTNESS:
            settings = dataclasses.replace(family.settings, contact_stiffness=k_c, impedance=d,
                                           compensate=compensate, patches=patches)
            stiffness = SpatialModel(*family.make(family.grid[0]), settings).contact_stiffness
            text = row("", family, settings).removeprefix("|  |")
            print(f"| {k_c:g} | {d:g} | {stiffness.min():.3g} | {'yes' if compensate else 'no'} "
                  f"| {'yes' if patches else 'no'} |{text}", flush=True)


def timing(families, repeats):
    family = families["long pair of (20, 15, 12)"]
    seconds, found = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        found = spatial_check.compare_threshold(family.make, family.grid, family.model_bracket)
        seconds.append(time.perf_counter() - start)
    s = found.simulated
    median = statistics.median(seconds)
    print(f"long pair of (20, 15, 12), blind: r* = {s.r_star:.7f} mm (+- {s.uncertainty:.1e}), "
          f"model {found.model:.7f}; {len(s.evaluations)} evaluations, {s.steps} steps; median "
          f"{median:.1f} s of {repeats} (min {min(seconds):.1f} s, {s.steps / median:.3g} "
          "steps/s)")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for flag in ("accuracy", "before", "softness", "time"):
        parser.add_argument(f"--{flag}", action="store_true")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    every = not (args.accuracy or args.before or args.softness or args.time)
    families = spatial_check.families()
    print(f"load average at the start: {os.getloadavg()[0]:.2f}", flush=True)
    if args.time or every:
        timing(families, args.repeat)
    if args.accuracy or every:
        accuracy(families)
    if args.before or every:
        accuracy(families, before=True)
    if args.softness or every:
        softness(families)
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
