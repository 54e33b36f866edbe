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
    parser.add_argument("--surveys", action="store_true",
                        help="the surveys of pointed tips on faces and flat fingers on vertices "
                             "(chapters 7 and 8, the appendix) instead of the paired ones")
    parser.add_argument("--report", action="store_true",
                        help="print the stored study's coverages as a Markdown table, run nothing")
    parser.add_argument("--extend", action="store_true",
                        help="keep the stored replicates and run the seeds after them, up to "
                             "--replicates in all")
    args = parser.parse_args()
    stored = json.loads(OUT.read_text()) if OUT.exists() else {}
    if args.report:
        report(stored)
        return 0
    print(f"load average (1 min) at start: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    if args.surveys:
        return surveys(stored, args.replicates)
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


def surveys(stored, replicates):
    """Every survey of chapters 7 and 8 with finite springs (and rigid ones with three
    frictionless contacts, the rest of the rigid ones are all immobilised): 3000 grasps."""
    from graspnb.studies import survey

    settings = [(friction, "finite", distribution, n, tips) for friction in survey.FRICTIONS
                for distribution in survey.DISTRIBUTIONS for n in (3, 4, 5)
                for tips in survey.TIPS]
    settings += [("none", "rigid", d, 3, tips) for d in survey.DISTRIBUTIONS
                 for tips in survey.TIPS]
    for friction, stiffness, distribution, n, tips in settings:
        name = coverage.survey_key(tips, n, friction, stiffness, distribution)
        if name in stored and len(stored[name]["stable"]) >= replicates:
            continue
        found = coverage.survey_coverage(tips, n, friction, 3000, replicates, 1, stiffness,
                                         distribution)
        stored[name] = {"seeds": list(range(1, replicates + 1)), "samples": found["samples"],
                        "stable": found["stable"].tolist()}
        OUT.write_text(json.dumps(stored, separators=(",", ":")) + "\n")
        print(f"{name}: {found['covered']}/{found['replicates']}", flush=True)
    return 0


def report(stored):
    """One row per stored setting: the printed difference's coverage (score interval, and the
    conditional one it replaced), and the Wilson intervals' (pooled, and the lowest)."""
    print("| setting | replicates | pointed − flat, score | conditional | Wilson, tips: all "
          "(lowest) | Wilson, bins: all (lowest) | other pairs, score: all (lowest) |")
    print("|---|---|---|---|---|---|---|")

    def share(record):
        return f"{record['covered']}/{record['replicates']}" if record["replicates"] else "–"

    for name, data in stored.items():
        if name.startswith("survey/"):
            continue
        counts = coverage.ReplicateCounts.from_dict(data)
        found = counts.coverage()
        bins = [r for b in found["bins"].values() for r in b]
        others = [r for k, r in found["pairs"].items() if k != "pointed vs flat"]
        cells = [name, str(counts.replicates), share(found["pairs"]["pointed vs flat"]),
                 share(found["conditional"]["pointed vs flat"])]
        for records in (found["tips"].values(), bins, others):
            total = coverage.pooled(records)
            cells.append(f"{total['coverage']:.3f} ({coverage.lowest(records):.3f})")
        print("| " + " | ".join(cells) + " |")
    found = {name: coverage.stored_survey(*name.split("/")[1:]) for name in stored
             if name.startswith("survey/")}
    if found:
        total = coverage.pooled(found.values())
        print(f"\nSurveys (Wilson): {len(found)} settings, {total['covered']}/"
              f"{total['replicates']} = {total['coverage']:.3f}; lowest "
              f"{coverage.lowest(found.values()):.3f}")


if __name__ == "__main__":
    sys.exit(main())
