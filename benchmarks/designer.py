"""The designer's commands timed (benchmarks/RESULTS.md, "Tolerances and placement").

Run from the repository root with the project's venv:

    .venv/bin/python benchmarks/designer.py [--repeat 3]

Each command runs ``--repeat`` times, interleaved with a baseline in the same run: ``analyze``
of the same file without ``--tolerance`` (the start-up, the reading and the verdict that
every command pays). Wall times include the interpreter's start-up, as a user waits for them;
the load average (1 min) before each round is printed. The targets (issue 26): 2 s for
``--tolerance`` with 10^4 samples, 10 s for ``design`` on a 3-contact planar outline, 60 s on
the 6-contact ellipsoid, on this machine's 2 workers.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys

from _timing import wall

PY = sys.executable
TOLERANCE = ["--tolerance", "position=0.2", "normal=1deg", "radius=5%", "preload=10%",
             "stiffness=20%"]
COMMANDS = {
    "baseline: analyze ellipse_three_fingers": ["analyze", "examples/ellipse_three_fingers.toml"],
    "analyze ellipse_three_fingers --tolerance (10^4 samples)":
        ["analyze", "examples/ellipse_three_fingers.toml", *TOLERANCE],
    "analyze table1_case3_ppf --tolerance (10^4 samples)":
        ["analyze", "examples/table1_case3_ppf.toml", *TOLERANCE],
    "design outlines/ellipse_three": ["design", "examples/outlines/ellipse_three.toml"],
    "design outlines/quadrilateral_three": ["design",
                                            "examples/outlines/quadrilateral_three.toml"],
    "design outlines/ellipsoid_six": ["design", "examples/outlines/ellipsoid_six.toml"],
}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    times = {name: [] for name in COMMANDS}
    for round_ in range(args.repeat):
        print(f"round {round_ + 1}: load {os.getloadavg()[0]:.2f}", flush=True)
        for name, command in COMMANDS.items():
            times[name] += wall([PY, "-m", "graspnb", *command], 1)
    print("\n| command | times [s] | median [s] |\n|---|---|---|")
    for name, values in times.items():
        shown = ", ".join(f"{v:.2f}" for v in values)
        print(f"| {name} | {shown} | {statistics.median(values):.2f} |")


if __name__ == "__main__":
    main()
