"""Coverage of the paired survey's 95 % intervals over replicate surveys (issue 24).

Run from the repository root with the project's venv:

    PYTHONPATH=$PWD .venv/bin/python benchmarks/coverage.py [--chapter 7 8] [--replicates 100]
        [--objects ellipse smooth ...] [--extend]

Runs :func:`graspnb.studies.coverage.replicate_coverage` for every setting a chapter prints
(chapter 7: frictionless, *uniform* springs; chapter 8: *central* springs, frictionless and
sticking; every family, 10,000 geometries, seeds 1, 2, ...), stores the counts in
``graspnb/studies/data/coverage.json`` (the chapters read them, and check that their own
survey is its first replicate) and prints each interval's coverage.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from graspnb.studies import coverage
from graspnb.studies.objects import FAMILIES

OUT = Path(__file__).resolve().parents[1] / "graspnb" / "studies" / "data" / "coverage.json"
SETTINGS = {"7": [("none", "uniform")], "8": [("none", "central"), ("stick", "central")]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--chapter", nargs="+", default=["7", "8"], choices=sorted(SETTINGS))
    parser.add_argument("--replicates", type=int, default=100)
    parser.add_argument("--objects", nargs="+", default=list(FAMILIES))
    parser.add_argument("--extend", action="store_true",
                        help="keep the stored replicates and run the seeds after them, up to "
                             "--replicates in all")
    args = parser.parse_args()
    print(f"load average (1 min) at start: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    stored = json.loads(OUT.read_text()) if OUT.exists() else {}
    for chapter in args.chapter:
        for friction, springs in SETTINGS[chapter]:
            for family in args.objects:
                name = coverage.key(family, friction, springs)
                before = (coverage.ReplicateCounts.from_dict(stored[name])
                          if args.extend and name in stored else None)
                if before is not None and before.replicates >= args.replicates:
                    continue
                first = 1 if before is None else before.seeds[-1] + 1
                counts = coverage.replicate_coverage(
                    family, 3, 10_000, args.replicates - first + 1, first, friction=friction,
                    springs=springs)
                if before is not None:
                    counts = before.extended(counts)
                stored[name] = counts.as_dict()
                OUT.write_text(json.dumps(stored, separators=(",", ":")) + "\n")
                found = counts.coverage()
                pair = found["pairs"]["pointed vs flat"]
                old = found["conditional"]["pointed vs flat"]
                print(f"{family}, {friction}, {springs}: {counts.replicates} replicates, "
                      f"{counts.seconds:.0f} s; pointed vs flat: score {pair['covered']}/"
                      f"{pair['replicates']}, conditional {old['covered']}/{old['replicates']}"
                      f"; lowest over pairs {coverage.lowest(found['pairs'].values()):.3f}, "
                      f"tips {coverage.lowest(found['tips'].values()):.3f}, bins "
                      f"{coverage.lowest(r for b in found['bins'].values() for r in b):.3f}",
                      flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
