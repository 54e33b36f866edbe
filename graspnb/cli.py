"""Command line: ``python -m graspnb table1 | threshold | analyze | balance | survey``.

Exit status (``EXIT_*`` below; the book's manual and every ``--help`` say the same):

* 0 an answer;
* 1 no answer (the paper's N/A, no change of verdict in the range searched, a
  simulation that did not converge), with the reason on stderr and, with ``--json``,
  the verdict still on stdout;
* 2 bad usage or bad input (a file that cannot be read or written included), or work
  refused up front as too long or too large, with one line on stderr;
* 3 an internal error: a bug of graspnb's, one line naming the exception and asking
  for a report (``GRASPNB_DEBUG=1`` re-raises it, with its traceback);
* 130 interrupted (Ctrl-C), one line.

No command prints a traceback. JSON has no NaN or infinity: a number that is not
finite is written as ``null`` (:func:`_json_safe`; what null means for each key is in
the book's manual, ``book/manual.ipynb``).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import traceback

import numpy as np

# argparse takes "-1e3" or "-inf" for an option unless told that they are numbers.
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-inf(inity)?$", re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message):  # one line, status 2, no usage dump
        self.exit(2, f"{self.prog}: error: {message}\n")


#: Suffix of the key beside one holding infinite numbers: where they are, and their sign.
INFINITE_SUFFIX = "_infinite"


def _infinite_marks(value):
    """``value``'s shape with +1 / -1 at its infinite numbers and 0 elsewhere; None if none.

    Dictionaries inside are left to themselves (they get their own marks), shown as 0.
    """
    if isinstance(value, (float, np.floating)) and math.isinf(value):
        return 1 if value > 0 else -1
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        marks = [_infinite_marks(v) for v in value]
        if any(m is not None for m in marks):
            return [_zeros(v) if m is None else m for m, v in zip(marks, value, strict=True)]
    return None


def _zeros(value):
    if isinstance(value, np.ndarray):
        value = value.tolist()
    return [_zeros(v) for v in value] if isinstance(value, (list, tuple)) else 0


def _json_safe(value):
    """``value`` ready for JSON: every number that is not finite made ``None`` (null).

    JSON has no NaN or infinity, and a string such as ``"inf"`` in place of a number
    would make every reader test types. An infinity still carries meaning (a rigid
    stiffness, a flat radius, an unbounded end of an interval, an immobilised grasp's
    margin), so beside each key whose value holds one, the key ``KEY_infinite`` has the
    value's shape with +1 or -1 at the infinite entries and 0 elsewhere: a reader gets
    the number back as ``sign * inf``. A null with no mark (0 or no ``KEY_infinite``) is
    not a number: a value that does not exist (an eigenvalue of a motion that rigid
    contacts remove). numpy scalars and arrays become plain numbers and lists.
    """
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.ndarray):
        return _json_safe(value.tolist())
    if isinstance(value, dict):
        out = {}
        for key, item in value.items():
            out[key] = _json_safe(item)
            marks = _infinite_marks(item)
            if marks is not None and isinstance(key, str):
                out[key + INFINITE_SUFFIX] = marks
        return out
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def _dumps(data) -> str:
    """One JSON document: numbers or null, never NaN/Infinity tokens or "inf" strings."""
    return json.dumps(_json_safe(data), allow_nan=False)


def _number(text: str, name: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None


def _length(text: str) -> float:
    value = _number(text, "bracket")
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"bracket must be finite [mm], got {text!r}")
    return value


def _stiffness(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"stiffness must be a number > 0 [N/mm] or inf, "
                                         f"got {text!r}") from None
    if math.isnan(value) or not value > 0:
        raise argparse.ArgumentTypeError(f"stiffness must be > 0 [N/mm] or inf, got {text!r}")
    return value


def _preload(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"preload must be a number > 0 [N], got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"preload must be finite and > 0 [N], got {text!r}")
    return value


def _round_radius(text: str) -> float:
    value = _number(text, "tip radius")
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"each tip radius must be finite and > 0 [mm] "
                                         f"(pointed and flat are always tried), got {text!r}")
    return value


def _radius(text: str) -> float:
    value = _number(text, "tip radius")
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"tip radius must be finite and >= 0 [mm], got {text!r}")
    return value


def _time_step(text: str) -> float:
    value = _number(text, "time step")
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"time step must be finite and > 0 [ms], got {text!r}")
    return value


def _shapes(text: str) -> str:
    if len(text) != 3 or set(text) - {"p", "f"}:
        raise argparse.ArgumentTypeError("SHAPES must be 3 letters, each p (pointed) or f "
                                         f"(flat), for fingers 1-3, such as ffp; got {text!r}")
    return text


def _common(parser):
    parser.add_argument("--k", nargs=3, type=_stiffness, default=[30.0, 30.0, 30.0],
                        metavar=("K1", "K2", "K3"),
                        help="normal stiffness of contacts 1-3 [N/mm]; inf is rigid (default 30)")
    parser.add_argument("--preload", type=_preload, default=3.0, metavar="F",
                        help="preload F_n0 at every contact [N] (default 3)")
    parser.add_argument("--json", action="store_true", help="print JSON")


EPILOG = ("exit status: 0 an answer; 1 no answer (N/A, no change of verdict in the range, "
          "not converged); 2 bad usage or bad input, or work refused up front as too long "
          "(one line on stderr); 3 an internal error (a bug: one line naming it; "
          "GRASPNB_DEBUG=1 shows the traceback); 130 interrupted. JSON: numbers or null "
          "(null for a number that is not finite: see the book's manual)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m graspnb", epilog=EPILOG,
                     description="Howard-Kumar stability of planar grasps (frictionless "
                                 "contacts, or contacts that stick): any grasp written in a "
                                 "file, preloads that balance it, surveys of random grasps, "
                                 "and the paper's Table 1 and thresholds for its Fig. 1 "
                                 "grasp.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    table = sub.add_parser(
        "table1", epilog=EPILOG,
        help="the paper's Table 1 (its Fig. 1 grasp), derived from the model",
        description="The paper's Table 1, derived: for each of the eight choices of tips "
                    "(p pointed, f flat) of its Fig. 1 grasp, the distances r of contact 3 "
                    "from O (signed) at which the grasp is stable, with rigid contacts and with "
                    "the stiffness given.")
    _common(table)
    threshold = sub.add_parser(
        "threshold", epilog=EPILOG,
        help="critical distance r* of the paper's Fig. 1 grasp, for one set of tips",
        description="The distance r* of contact 3 from O (signed) at which the verdict of the "
                    "paper's Fig. 1 grasp changes, for the tips SHAPES, and the side that is "
                    "stable. For a grasp of your own, use analyze GRASP.toml --critical "
                    "contact.N.FIELD.")
    threshold.add_argument("shapes", type=_shapes, metavar="SHAPES",
                           help="tips of fingers 1-3: three letters, each p (pointed) or f "
                                "(flat), such as ffp")
    threshold.add_argument("--method", choices=["model", "simulation", "collision"],
                           default="model",
                           help="how r* is found: the Howard-Kumar model (default), the "
                                "pymunk simulation, or pymunk's own collision contacts")
    threshold.add_argument("--spring-in", choices=["finger", "object"], default="finger",
                           help="with --method simulation: where the springs sit (Fig. 5)")
    threshold.add_argument("--tip-radius", type=_radius, default=None, metavar="R",
                           help="with --method collision: radius of the pointed tips [mm] "
                                "(default 0, a sharp corner)")
    threshold.add_argument("--time-step", type=_time_step, default=None, metavar="DT",
                           help="with --method simulation or collision: time step [ms] "
                                "(default 0.01; the record stays 40 ms long)")
    threshold.add_argument("--bracket", nargs=2, type=_length, default=None,
                           metavar=("LO", "HI"),
                           help="with --method simulation or collision: range of r [mm] searched "
                                "(default -100 100)")
    _common(threshold)
    _analyze_parser(sub)
    _balance_parser(sub)
    _design_parser(sub)
    _survey_parser(sub)
    return parser


def _design_parser(sub):
    design = sub.add_parser(
        "design", help="where to put the fingers on an object's outline",
        description="Places the fingers of an outline file ([outline], the fingers' tips and "
                    "springs, total_preload, optionally fixed fingers with at) on a smooth "
                    "outline (circle, ellipse, rounded polygon, superellipse, ellipsoid, "
                    "sphere), balanced, to maximise the margin per mean finger stiffness "
                    "(scale-free), or with --objective tolerance the nearest-failure distance "
                    "for --tolerance; prints the grasp file (contacts placed with at) with the "
                    "optimum, how it was found and the runner-up basins in comments.",
        epilog="exit status: 0 a design; 2 bad usage, bad input, or no placement holds; 3 an "
               "internal error (a bug: one line naming it; GRASPNB_DEBUG=1 shows the "
               "traceback); 130 interrupted")
    design.add_argument("file", metavar="OUTLINE.toml",
                        help="an outline file (see the book's manual)")
    design.add_argument("--tips", metavar="TIPS",
                        help="the fingers' tips, comma-separated: pointed, flat, round:R or R "
                             "[mm] (default: the file's contacts)")
    design.add_argument("--objective", choices=["margin", "tolerance"], default="margin",
                        help="margin (default): margin / mean stiffness; tolerance: the "
                             "nearest-failure distance of --tolerance")
    design.add_argument("--tolerance", nargs="+", metavar="FIELD=VALUE",
                        help="with --objective tolerance: as for analyze --tolerance")
    design.add_argument("--seed", type=_positive_int("seed", 0), default=0, metavar="S")
    design.add_argument("--output", metavar="GRASP.toml",
                        help="write the grasp file here (never over the input) instead of "
                             "printing it")
    design.add_argument("--json", action="store_true", help="print JSON")


def _toml_output(args):
    """The checked ``--output`` path of a command that writes a grasp file, or None."""
    from . import grasp_file
    from ._writing import output_path

    if args.output is None:
        return None
    try:
        return output_path(args.output, [args.file], (".toml",), "--output")
    except ValueError as err:
        raise grasp_file.GraspFileError(args.file, str(err).removeprefix("--output: "),
                                        field="--output") from None


def _design(args) -> int:
    from . import grasp_file
    from ._writing import write_atomic

    target = _toml_output(args)
    if args.tolerance is not None and args.objective != "tolerance":
        raise ValueError("--tolerance needs --objective tolerance")
    result = grasp_file.design(args.file, args.tips, args.objective, args.tolerance,
                               args.seed)
    if target is not None:
        write_atomic(target, result["text"].encode("utf-8"), "--output", inputs=[args.file])
        result["output"] = str(target)
    if args.json:
        print(_dumps(result))
    elif target is not None:
        print(f"{args.file}: {result['objective']} {result['value']:.6g} ({result['status']}); "
              f"grasp file written to {target}")
    else:
        print(result["text"], end="")
    return 0


def _bound(text: str) -> float:
    value = _number(text, "bracket")
    if math.isnan(value):
        raise argparse.ArgumentTypeError(f"bracket must be a number, got {text!r}")
    return value


def _tolerance(text: str) -> float:
    value = _number(text, "equilibrium tolerance")
    if not 0 <= value < 1:
        raise argparse.ArgumentTypeError(f"equilibrium tolerance must be in [0, 1), got {text!r}")
    return value


def _analyze_parser(sub):
    analyze = sub.add_parser(
        "analyze", help="stability of a grasp written in a TOML file",
        epilog="verdicts: stable, immobilised, immobilised at second order, stable at fourth "
               "order (these four are stable); unstable; marginal; neutral (symmetry); "
               "undetermined (with its reason); with --critical, the values whose verdict "
               "is neither stable nor unstable are called undecided (see the book's "
               "manual). " + EPILOG,
        description="The verdict of a grasp written in a TOML file, planar or spatial (points "
                    "of 3 components), any number of contacts: its margin, its least stable "
                    "motion, its stiffness matrix (3 x 3, or 6 x 6 in space) and, in the "
                    "plane, each contact's share; optionally where the verdict changes as one "
                    "field varies, and in the plane a drawing and a check by simulation.")
    analyze.add_argument("file", metavar="GRASP.toml",
                         help="one [[contact]] table per contact (see the book's manual)")
    analyze.add_argument("--json", action="store_true", help="print JSON")
    analyze.add_argument("--critical", metavar="contact.N.FIELD",
                         help="find where the verdict changes as one field of contact N varies: "
                              "finger_radius, object_radius, stiffness or offset (along the "
                              "normal); in a spatial file also finger_radii.1, finger_radii.2, "
                              "object_radii.1, object_radii.2 (one principal radius; "
                              "finger_radius and object_radius there make the surface a "
                              "sphere); a preload cannot change alone (see balance)")
    analyze.add_argument("--bracket", nargs=2, type=_bound, metavar=("LO", "HI"),
                         help="with --critical: the range searched, in the field's unit "
                              "(radii and stiffness may use inf; default: every radius, "
                              "stiffness 0 to inf, offset +-10 times the grasp's size)")
    analyze.add_argument("--plot", metavar="OUT.png",
                         help="draw the grasp and its least stable motion (.png, .svg or "
                              ".pdf; never over the grasp file); a spatial grasp in three "
                              "views")
    analyze.add_argument("--simulate", action="store_true",
                         help="check the verdict by simulation, in a frame and unit of its "
                              "own: the pymunk force model (plane, every contact finite) or "
                              "MuJoCo (space, with [ellipsoid]); a run estimated above 60 s "
                              "is refused")
    analyze.add_argument("--equilibrium-tolerance", type=_tolerance, metavar="TOL",
                         help="relative tolerance on the net preload wrench (default: the "
                              "file's, else 1e-6)")
    analyze.add_argument("--tolerance", nargs="+", metavar="FIELD=VALUE",
                         help="how much error the grasp tolerates: any of position=0.2 "
                              "(mm, each coordinate), normal=1deg (or rad, each tilt), "
                              "radius=5%% (or mm), stiffness=20%% (or N/mm), preload=10%% "
                              "(or N); prints the nearest change of verdict (the smallest "
                              "perturbation in the max-norm with each tolerance 1) and the "
                              "fraction of random perturbations within them that keep the "
                              "verdict; preloads are balanced again")
    analyze.add_argument("--samples", type=_positive_int("samples", 1), metavar="N",
                         help="with --tolerance: random perturbations (default 10000)")
    analyze.add_argument("--seed", type=_positive_int("seed", 0), metavar="S",
                         help="with --tolerance: seed of the random perturbations "
                              "(default 0)")


def _balance_parser(sub):
    balance = sub.add_parser(
        "balance", help="preloads that balance a grasp file's geometry",
        description="Prints preloads that balance the file's contacts, planar or spatial "
                    "(net force and moment zero to the file's equilibrium_tolerance), and the "
                    "file with them, as TOML (the summary in comments; only the preload "
                    "values change). Of the balances it takes the least change from the "
                    "file's preloads, every contact kept at 1% of the mean preload or more "
                    "where the geometry allows; contacts that no balance loads are set to 0 "
                    "and named. Three planar contacts balance only when their lines of "
                    "action meet in one point (or are parallel).",
        epilog="exit status: 0 preloads that balance; 2 bad usage, bad input, or no "
               "preloads balance (one line on stderr that says why); 3 an internal error (a "
               "bug: one line naming it; GRASPNB_DEBUG=1 shows the traceback); 130 "
               "interrupted")
    balance.add_argument("file", metavar="GRASP.toml",
                         help="a grasp file (see the book's manual)")
    balance.add_argument("--contact", type=_positive_int("contact", 1), metavar="N",
                         help="with --preload: contact N (from 1) keeps this preload")
    balance.add_argument("--preload", type=_preload, metavar="F",
                         help="with --contact: its preload [N]")
    balance.add_argument("--total", type=_preload, metavar="F",
                         help="the preloads sum to F [N] (default: the file's total; not "
                              "with --contact)")
    balance.add_argument("--output", metavar="NEW.toml",
                         help="write the corrected file here (never over the input) instead "
                              "of printing it")
    balance.add_argument("--json", action="store_true", help="print JSON")


def _positive_int(name: str, minimum: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be an integer >= {minimum}, "
                                             f"got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{name} must be an integer >= {minimum}, "
                                             f"got {text!r}")
        return value

    return parse


def _survey_parser(sub):
    import os

    from .studies.objects import FAMILIES
    from .studies.survey import DISTRIBUTIONS, FRICTIONS, STIFFNESSES, TIPS

    survey = sub.add_parser("survey", epilog=EPILOG,
                            help="fraction of random grasps that are stable")
    survey.add_argument("--tips", choices=TIPS, default="mixed",
                        help="pointed tips on faces, flat fingers on vertices, or both "
                             "(default mixed)")
    survey.add_argument("--contacts", type=_positive_int("contacts", 3), default=3,
                        metavar="N", help="contacts per grasp, 3 to 100 (default 3)")
    survey.add_argument("--friction", choices=FRICTIONS, default="none",
                        help="frictionless contacts, or contacts that stick and roll "
                             "(default none)")
    survey.add_argument("--samples", type=_positive_int("samples", 1), default=200_000,
                        metavar="N", help="grasps sampled (default 200000)")
    survey.add_argument("--seed", type=_positive_int("seed", 0), default=0, metavar="S",
                        help="random seed; the same seed gives the same numbers (default 0)")
    survey.add_argument("--stiffness", choices=STIFFNESSES, default="finite",
                        help="finite or rigid contacts (default finite)")
    survey.add_argument("--distribution", choices=DISTRIBUTIONS, default="uniform",
                        help="how grasps are drawn (see graspnb.studies.survey; with --paired "
                             "only the springs, central being softer; default uniform)")
    survey.add_argument("--paired", action="store_true",
                        help="try every tip shape (pointed, round, flat) at the same contact "
                             "points of one object (see graspnb.studies.paired)")
    survey.add_argument("--spatial", action="store_true",
                        help="the spatial survey: six fingers in three antipodal pairs on "
                             "random ellipsoids, every tip shape at the same points "
                             "(see graspnb.studies.spatial_survey); with --samples, --seed, "
                             "--tip-radii, --workers")
    survey.add_argument("--object", choices=FAMILIES, default=None,
                        help="with --paired: the objects' family (default smooth)")
    survey.add_argument("--tip-radii", nargs="+", type=_round_radius, default=None, metavar="R",
                        help="with --paired: the round tips' radii [mm], between pointed and "
                             "flat (default 1 5 20)")
    survey.add_argument("--workers", type=_positive_int("workers", 1),
                        default=min(2, os.cpu_count() or 1), metavar="W",
                        help="processes sharing the work; the numbers do not depend on it "
                             "(default: 2 where there are two cores)")
    survey.add_argument("--json", action="store_true", help="print JSON")


def _survey(args) -> int:
    from .studies.survey import survey

    cores = os.cpu_count() or 1
    if args.workers > max(cores, 2):  # each worker is a process with its own numpy
        raise ValueError(f"--workers {args.workers}: this machine has {cores} cores; give at "
                         f"most {max(cores, 2)} (more processes only add memory and start-up)")
    if args.spatial:
        return _spatial_survey(args)
    if args.paired:
        return _paired(args)
    for option, value in (("--object", args.object), ("--tip-radii", args.tip_radii)):
        if value is not None:
            raise ValueError(f"{option} needs --paired or --spatial (without them the survey "
                             "puts pointed tips on faces and flat fingers on vertices of "
                             "polygons)")
    result = survey(args.tips, args.contacts, args.friction, args.samples, args.seed,
                    args.stiffness, args.distribution, args.workers)
    if args.json:
        print(_dumps(result.as_dict()))
        return 0
    low, high = result.ci95
    print(f"{result.tips} tips, {result.contacts} contacts, friction {result.friction}, "
          f"{result.stiffness} stiffness, {result.distribution} distribution: "
          f"{result.stable} of {result.samples} stable, fraction {result.fraction:.4f} "
          f"(95% Wilson interval {low:.4f} to {high:.4f}); {result.seconds:.2f} s")
    return 0


def _paired(args) -> int:
    from .studies.paired import TIP_RADII, paired_survey

    given = {"--tips": args.tips != "mixed", "--stiffness": args.stiffness != "finite"}
    for option, used in given.items():
        if used:
            raise ValueError(f"{option} does not apply with --paired (every tip shape is "
                             f"tried at the same points, with finite springs)")
    if args.contacts > 10:
        raise ValueError(f"with --paired, contacts must be 3 to 10, got {args.contacts}")
    radii = _tip_radii(args, TIP_RADII)
    result = paired_survey(args.object or "smooth", args.contacts, args.samples, args.seed,
                           radii, args.friction, args.distribution, args.workers)
    if args.json:
        print(_dumps(result.as_dict()))
        return 0
    print(f"{result.samples} geometries on {result.object} objects, {result.contacts} "
          f"contacts, friction {result.friction}, {result.springs} springs: every tip shape "
          f"at the same points "
          f"({result.seconds:.2f} s)")
    width = max(len(name) for name in result.tips)
    print(f"{'tip':<{width}}  {'stable':>8}  {'of':>8}  {'fraction':>8}  95% Wilson      "
          f"cannot touch")
    for name, row in result.tips.items():
        if row["touching"]:
            low, high = row["ci95"]
            print(f"{name:<{width}}  {row['stable']:>8}  {row['touching']:>8}  "
                  f"{row['fraction']:>8.4f}  {low:.4f}-{high:.4f}  {row['cannot_touch']:>12}")
        else:
            print(f"{name:<{width}}  {'-':>8}  {0:>8}  {'-':>8}  {'-':<13}  "
                  f"{row['cannot_touch']:>12}")
    print("paired differences (first minus second, where both touch; 95% score interval):")
    for pair, row in result.pairs.items():
        if row["difference"] is None:
            print(f"  {pair}: no geometry both can touch")
            continue
        low, high = row["ci95"]
        print(f"  {pair}: {row['first_only']} vs {row['second_only']} discordant of "
              f"{row['pairs']}, difference {row['difference']:+.4f} "
              f"({low:+.4f} to {high:+.4f})")
    return 0


#: Most round-tip radii a survey tries (each one is a column, and the paired survey
#: compares every pair of tip shapes: the table grows as the square of the count).
MAX_TIP_RADII = 10


def _tip_radii(args, default) -> tuple:
    radii = tuple(args.tip_radii) if args.tip_radii is not None else default
    bad = [r for r in radii if not 0 < r < math.inf]
    if bad:
        raise ValueError(f"--tip-radii must be finite radii > 0 [mm] (pointed and flat are "
                         f"always tried), got {_k_text(bad)}")
    if len(radii) > MAX_TIP_RADII:
        shapes = len(radii) + 2
        raise ValueError(f"--tip-radii: {len(radii)} radii give {shapes} tip shapes and "
                         f"{shapes * (shapes - 1) // 2} pairs to compare; give at most "
                         f"{MAX_TIP_RADII}")
    if len(set(radii)) != len(radii):
        raise ValueError(f"--tip-radii must be distinct, got {_k_text(radii)}")
    return radii


def _spatial_survey(args) -> int:
    from .studies import spatial_survey

    given = {"--paired": args.paired, "--tips": args.tips != "mixed",
             "--stiffness": args.stiffness != "finite", "--object": args.object is not None,
             "--contacts": args.contacts != 3, "--friction": args.friction != "none",
             "--distribution": args.distribution != "uniform"}
    for option, used in given.items():
        if used:
            raise ValueError(f"{option} does not apply with --spatial (the spatial survey "
                             "holds random ellipsoids in six frictionless fingers on finite "
                             "springs, every tip shape at the same points)")
    radii = _tip_radii(args, (5.0,))
    tips = {"pointed": 0.0, **{f"round {r:g} mm": r for r in radii}, "flat": math.inf}
    result = spatial_survey.spatial_survey(args.samples, args.seed, args.workers, tips)
    if args.json:
        print(_dumps({"samples": result.samples, "tips": {name: {
            "finger_radius": radius, "stable": result.stable[name],
            "fraction": result.fraction[name], "ci95": list(result.interval[name])}
            for name, radius in tips.items()}, "paired": result.paired,
            "seconds": result.seconds}))
        return 0
    print(f"{result.samples} six-finger grasps of random ellipsoids (aspect up to 9), every "
          f"tip shape at the same points ({result.seconds:.2f} s)")
    width = max(len(name) for name in tips)
    print(f"{'tip':<{width}}  {'stable':>8}  {'of':>8}  {'fraction':>8}  95% Wilson")
    for name in tips:
        low, high = result.interval[name]
        print(f"{name:<{width}}  {result.stable[name]:>8}  {result.samples:>8}  "
              f"{result.fraction[name]:>8.4f}  {low:.4f}-{high:.4f}")
    for pair, row in result.paired.items():
        low, high = row["ci95"]
        print(f"paired difference {pair}: {row['first_only']} vs {row['second_only']} "
              f"discordant of {row['pairs']}, difference {row['difference']:+.4f} "
              f"({low:+.4f} to {high:+.4f})")
    return 0


def _k_text(k):
    return ", ".join("inf" if math.isinf(v) else f"{v:g}" for v in k)


def _table1(args) -> int:
    from .studies.tables import derive_table1

    rows = derive_table1(args.k, args.preload)
    if args.json:
        print(_dumps({"k": list(args.k), "preload": args.preload, "rows": rows}))
        return 0
    print(f"Table 1 (derived): stable range of r [mm]; finite column with k = "
          f"({_k_text(args.k)}) N/mm, F_n0 = {args.preload:g} N")
    header = f"{'case':>4}  {'fingers':<7}  {'k -> inf':<12}  {'k given':<18}  r* for finite k"
    print(header)
    print("-" * len(header))
    for row in rows:
        rigid, finite = row["rigid"], row["finite"]
        print(f"{row['case']:>4}  {row['shapes']:<7}  "
              f"{'r ' + rigid['relation'] + ' ' + format(rigid['r'], 'g'):<12}  "
              f"{'r ' + finite['relation'] + ' ' + format(finite['r'], '.10g'):<18}  "
              f"{finite['expression']}")
    return 0


#: r [mm] beyond which a simulated bracket is far outside the Fig. 1 grasp (30 mm).
BRACKET_LIMIT = 1e4


def _threshold(args) -> int:
    extra = {}
    if args.method == "model":
        given = [name for name, value in (("--bracket", args.bracket), ("--time-step",
                 args.time_step), ("--spring-in", None if args.spring_in == "finger" else 1))
                 if value is not None]
        if given:
            print(f"python -m graspnb threshold: error: {', '.join(given)} applies to --method "
                  "simulation or collision only (the model's r* is exact)", file=sys.stderr)
            return 2
    if args.bracket is None:
        args.bracket = [-100.0, 100.0]
    if args.tip_radius is not None and args.method != "collision":
        print("python -m graspnb threshold: error: --tip-radius applies to --method collision "
              "only", file=sys.stderr)
        return 2
    if args.method == "collision" and args.spring_in != "finger":
        print("python -m graspnb threshold: error: the collision model has its springs in the "
              "fingers (--spring-in finger)", file=sys.stderr)
        return 2
    if args.method == "model":
        from .studies.tables import derive_threshold

        result = derive_threshold(args.shapes, args.k, args.preload)
        relation, r_star = result.relation, result.r_star
    else:
        from .dynamics.base import NoDegreeOfFreedom, SimulationSettings, StepTooLarge
        from .dynamics.threshold import simulated_threshold
        from .studies.paper import fig1_collision_model, fig1_model

        settings = SimulationSettings()
        if args.time_step is not None:  # the same 40 ms record, in more or fewer steps
            steps = max(200, round(settings.steps * settings.time_step / args.time_step))
            settings = SimulationSettings(time_step=args.time_step, steps=steps)

        def make(d):
            if args.method == "collision":
                return fig1_collision_model(args.shapes, args.k, args.preload, d, tip_radius,
                                            settings=settings)
            return fig1_model(args.shapes, args.k, args.preload, d, args.spring_in, settings)

        tip_radius = 0.0 if args.tip_radius is None else args.tip_radius
        try:
            make(0.0)
            found = simulated_threshold(make, tuple(args.bracket))
        except NoDegreeOfFreedom as err:
            print(f"python -m graspnb threshold: N/A: {err}", file=sys.stderr)
            if args.json:  # a script still gets one object, with the answer N/A
                print(_dumps({"shapes": args.shapes, "k": list(args.k), "preload": args.preload,
                              "method": args.method, "relation": None, "r_star": None,
                              "reason": f"N/A: {err}"}))
            return 1
        except StepTooLarge as err:
            far = max(abs(v) for v in args.bracket)
            if far > BRACKET_LIMIT:
                raise ValueError(f"--bracket {args.bracket[0]:g} {args.bracket[1]:g}: at r = "
                                 f"{far:g} mm the grasp is far larger than its contacts' "
                                 f"30 mm, and the model cannot resolve it ({err}); give a "
                                 f"bracket within +-{BRACKET_LIMIT:g} mm") from None
            raise ValueError(f"{err} (give it with --time-step)") from None
        relation, r_star = found.relation, found.r_star
        extra = {"spring_in": args.spring_in, "uncertainty": found.uncertainty,
                 "steps": found.steps, "seconds": found.seconds}
        if args.method == "collision":
            extra["tip_radius"] = tip_radius
    if args.json:
        print(_dumps({"shapes": args.shapes, "k": list(args.k), "preload": args.preload,
                          "method": args.method, "relation": relation, "r_star": r_star,
                          **extra}))
    else:
        how = args.method if not extra else (
            f"{args.method}, springs in the {args.spring_in}, "
            + (f"pointed tips of radius {extra['tip_radius']:g} mm, " if "tip_radius" in extra
               else "") + f"{extra['steps']} steps, {extra['seconds']:.2f} s")
        spread = f" ± {extra['uncertainty']:.1g}" if "uncertainty" in extra else ""
        print(f"{args.shapes}: stable for r {relation} {r_star:.12g}{spread} mm "
              f"(k = {_k_text(args.k)} N/mm, F_n0 = {args.preload:g} N, {how})")
    return 0


def _analyze(args) -> int:
    from . import grasp_file

    if args.bracket is not None and args.critical is None:
        raise ValueError("--bracket needs --critical contact.N.FIELD")
    if args.tolerance is None and (args.samples is not None or args.seed is not None):
        raise ValueError("--samples and --seed need --tolerance FIELD=VALUE ...")
    loaded = grasp_file.read_grasp_file(args.file, args.equilibrium_tolerance)
    if args.tolerance is not None:  # bad tolerances refused before any work
        grasp_file.parse_tolerances(args.tolerance, args.file)
    if args.simulate:  # a run too long, or a spatial file without its object: refused now
        from .grasp_file._outputs import simulate_refusal

        why = simulate_refusal(loaded)
        if why is not None:
            raise grasp_file.GraspFileError(args.file, why, field="--simulate")
    if args.plot is not None:  # refuse a bad path, or a drawing too long, before any work
        from ._writing import output_path
        from .grasp_file._outputs import plot_refusal

        why = plot_refusal(loaded)
        if why is not None:
            raise grasp_file.GraspFileError(args.file, why, field="--plot")

        try:
            output_path(args.plot, [args.file], grasp_file.PLOT_SUFFIXES, "--plot")
        except ValueError as err:
            raise grasp_file.GraspFileError(args.file, str(err).removeprefix("--plot: "),
                                            field="--plot") from None
    report = grasp_file.analyze(loaded)
    status = 0
    if args.critical is not None:
        try:
            report["critical"] = grasp_file.critical(loaded, args.critical, args.bracket)
        except grasp_file.CriticalNotFound as err:
            print(f"python -m graspnb analyze: {err}", file=sys.stderr)
            if args.json:  # the verdict still reaches a script, with no critical value
                print(_dumps(report | {"critical": None, "critical_reason": str(err),
                                       "critical_search": err.result}))
            return 1
    if args.simulate:
        report["simulation"] = grasp_file.simulate(loaded, report["stable"], report["status"])
        simulated = report["simulation"]
        # Not run, or run without deciding: no confirmation either way.
        status = 1 if simulated["eigenvalue"] is None or simulated.get(
            "status") == "undecided" else 0
    if args.tolerance is not None:
        report["tolerance"] = grasp_file.tolerance(
            loaded, args.tolerance, grasp_file.DEFAULT_SAMPLES if args.samples is None
            else args.samples, 0 if args.seed is None else args.seed)
    if args.plot is not None:
        report["plot"] = grasp_file.plot(loaded, args.plot)
        print(f"python -m graspnb analyze: plot written to {report['plot']}"
              + ("" if loaded.outline or loaded.ellipsoid else " (no [outline] in the file: "
                 "the object is drawn at the contacts only)"), file=sys.stderr)
    text = None if args.json else grasp_file.format_report(report, loaded)
    if text is not None and "tolerance" in report:
        text += "\n" + report["tolerance"]["text"]
    print(_dumps(report) if args.json else text)
    return status


def _balance(args) -> int:
    from . import grasp_file
    from ._writing import write_atomic

    loaded = grasp_file.read_grasp_file(args.file, require_equilibrium=False)
    target = _toml_output(args)
    result = grasp_file.balance(loaded, args.contact, args.preload, args.total)
    if target is not None:
        # The reader drops a byte-order mark; the copy keeps the input's bytes.
        with open(args.file, "rb") as raw:
            bom = raw.read(3) == b"\xef\xbb\xbf"
        write_atomic(target, (b"\xef\xbb\xbf" if bom else b"") + result["text"].encode("utf-8"),
                     "--output", inputs=[args.file])
        result["output"] = str(target)
    if args.json:
        print(_dumps(result))
        return 0
    summary = [f"{args.file}: {result['reason']}; relative residual {result['residual']:.1e}",
               *(f"contact {i}: preload {f:.10g} N (was {was:g})" for i, (f, was) in
                 enumerate(zip(result["preloads"], result["given"], strict=True), start=1))]
    if target is not None:
        summary.append(f"corrected file written to {target}")
        print("\n".join(summary))
    else:
        print("\n".join("# " + line for line in summary))
        print(result["text"], end="" if result["text"].endswith("\n") else "\n")
    return 0


#: Exit statuses (the module's docstring).
EXIT_ANSWER, EXIT_NO_ANSWER, EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
#: Environment variable that makes an internal error re-raise, with its traceback.
DEBUG_VARIABLE = "GRASPNB_DEBUG"


def _one_line(text, limit: int = 400) -> str:
    """``text`` on one line (whitespace runs made one space), at most ``limit`` characters."""
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _in_toml_reader(err: BaseException) -> bool:
    """Whether ``err`` was raised inside the standard library's TOML reader."""
    return any("tomllib" in frame.filename for frame in traceback.extract_tb(err.__traceback__))


def _internal(command: str, err: BaseException) -> int:
    """One line for an error that is graspnb's own, not the user's; status 3."""
    if os.environ.get(DEBUG_VARIABLE, "") not in ("", "0"):
        raise err
    what = type(err).__name__
    detail = _one_line(err) or "(no message)"
    print(f"python -m graspnb {command}: internal error: {what}: {detail}. This is a bug in "
          f"graspnb: please report it with the command line and the grasp file "
          f"({DEBUG_VARIABLE}=1 shows the traceback)", file=sys.stderr)
    return EXIT_INTERNAL


def _stdout_gone() -> None:
    """The reader stopped reading (``| head``): send what is left to /dev/null, quietly."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass  # a stdout without a file descriptor (a test's StringIO) has nothing to flush


def main(argv=None) -> int:
    """Run one command; return its exit status (the module's docstring).

    argparse's own errors and ``--help`` leave by ``SystemExit`` (status 2 and 0).
    Everything else is caught here, so that no command prints a traceback: bad input
    (``ValueError``, ``OSError``) is status 2 with one line, an unexpected exception is
    status 3 with one line naming it (``GRASPNB_DEBUG=1`` re-raises it instead), and
    Ctrl-C is status 130.
    """
    try:
        args = build_parser().parse_args(argv)
    except KeyboardInterrupt:
        print("python -m graspnb: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    from .errors import NoAnswer

    command = args.command
    try:
        return {"table1": _table1, "threshold": _threshold, "analyze": _analyze,
                "balance": _balance, "design": _design, "survey": _survey}[command](args)
    except NoAnswer as err:  # a well-put question with no answer here
        print(f"python -m graspnb {command}: no answer: {_one_line(err)}", file=sys.stderr)
        return EXIT_NO_ANSWER
    except ValueError as err:  # validation of the model's input
        print(f"python -m graspnb: error: {_one_line(err, 2000)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:  # the reader stopped reading (| head): not an error of ours
        _stdout_gone()
        return EXIT_ANSWER
    except KeyboardInterrupt:
        print(f"python -m graspnb {command}: interrupted (Ctrl-C); no output file was left "
              "half-written", file=sys.stderr)
        return EXIT_INTERRUPTED
    except RecursionError as err:
        if _in_toml_reader(err):  # a file nested deeper than the reader can follow
            print(f"python -m graspnb: error: {getattr(args, 'file', '')}: its TOML is "
                  "nested too deeply to read (arrays or tables within each other); a grasp "
                  "file nests at most three levels", file=sys.stderr)
            return EXIT_BAD_INPUT
        return _internal(command, err)
    except OSError as err:  # a file or stream the system cannot read or write
        where = f"{err.filename}: " if err.filename else ""
        print(f"python -m graspnb {command}: error: {where}{_one_line(err.strerror or err)}",
              file=sys.stderr)
        return EXIT_BAD_INPUT
    except MemoryError as err:
        print(f"python -m graspnb {command}: internal error: MemoryError: ran out of memory, "
              "which the up-front estimates should have refused. This is a bug in graspnb: "
              "please report it with the command line and the grasp file (GRASPNB_DEBUG=1 "
              "shows the traceback)", file=sys.stderr)
        if os.environ.get(DEBUG_VARIABLE, "") not in ("", "0"):
            raise err
        return EXIT_INTERNAL
    except Exception as err:  # noqa: BLE001  (FloatingPointError, TypeError, ...: ours)
        return _internal(command, err)
