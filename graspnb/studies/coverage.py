r"""How often the paired survey's intervals cover what they estimate, by replicate surveys.

A 95 % interval is worth its name only if, over surveys drawn as the book draws them,
about 95 % of them contain the quantity estimated. :func:`replicate_coverage` runs
:func:`~graspnb.studies.paired.paired_survey` with ``replicates`` seeds (``seed``,
``seed + 1``, ...; the book's own survey is the first) and keeps each survey's counts:
per tip shape the stable and touching geometries (overall and in each curvature bin), per
pair of shapes the discordant ones. :meth:`ReplicateCounts.coverage` then asks, of each
replicate and each printed interval (the Wilson interval of a fraction, the score interval
of a difference, :mod:`graspnb.studies.statistics`), whether it contains the *truth*,
estimated by pooling every **other** replicate (leave one out: the truth is independent of
the survey it judges, and 59 or more surveys pool many times its sample).

For comparison it also judges the interval given the discordant count that the surveys
printed before (the Clopper–Pearson interval of the discordant split, mapped), which
ignores how that count varies.

The geometries of one survey are independent (each is drawn on its own object), so the
intervals' assumptions hold; coverage short of 95 % would show a wrong interval, not
dependent samples.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .. import _validate
from .paired import CURVATURE_BINS, TIP_RADII, paired_survey
from .statistics import clopper_pearson, paired_difference_interval, wilson_interval

#: The share of replicates an interval must cover for the book to print it (of 60 or more).
REQUIRED = 0.93
#: Slack [fraction] when asking whether an interval contains the truth (a truth exactly at a
#: bound, such as a fraction of 1 by a theorem, is covered).
TOLERANCE = 1e-12


@dataclass(frozen=True)
class ReplicateCounts:
    """The counts of ``replicates`` paired surveys of one setting (:func:`replicate_coverage`).

    Attributes
    ----------
    object, friction, springs : str
    contacts, samples : int
        Per survey.
    seeds : tuple of int
    tips : dict
        Tip name -> ``stable``, ``touching``: int arrays, shape (replicates,).
    pairs : dict
        "A vs B" -> ``pairs``, ``first_only``, ``second_only``: int arrays, shape
        (replicates,).
    bins : dict
        Tip name -> ``stable``, ``touching``: int arrays, shape (replicates, bins) in the
        bins of :data:`~graspnb.studies.paired.CURVATURE_BINS`.
    seconds : float
    """

    object: str
    contacts: int
    friction: str
    springs: str
    samples: int
    seeds: tuple
    tips: dict
    pairs: dict
    bins: dict
    seconds: float

    @property
    def replicates(self) -> int:
        return len(self.seeds)

    def coverage(self) -> dict:
        """Each interval's coverage over the replicates, against the leave-one-out truth.

        Returns
        -------
        dict
            ``'tips'``: tip name -> record; ``'pairs'``: "A vs B" -> record, with the
            ``'conditional'`` interval's record beside it; ``'bins'``: tip name -> list of
            records, one per curvature bin. A record has ``covered``, ``replicates`` (those
            with an interval and a truth: the shape touched some geometry in it and in the
            others) and ``coverage`` (their ratio, None without any).
        """
        tips = {name: _proportion(c["stable"], c["touching"]) for name, c in self.tips.items()}
        bins = {name: [_proportion(c["stable"][:, b], c["touching"][:, b])
                       for b in range(c["stable"].shape[1])] for name, c in self.bins.items()}
        pairs = {name: _difference(c["first_only"], c["second_only"], c["pairs"])
                 for name, c in self.pairs.items()}
        return {"tips": tips, "pairs": {k: v[0] for k, v in pairs.items()},
                "conditional": {k: v[1] for k, v in pairs.items()}, "bins": bins}

    def matches(self, result, replicate: int = 0) -> bool:
        """Whether a :class:`~graspnb.studies.paired.PairedResult` has the counts of one
        replicate (the first by default: a chapter's own survey, seed 1), in every tip,
        pair and curvature bin."""
        i = _validate.count(replicate, "replicate", 0, self.replicates - 1)
        if (result.object, result.contacts, result.friction, result.springs,
                result.samples) != (self.object, self.contacts, self.friction, self.springs,
                                    self.samples) or set(result.tips) != set(self.tips):
            return False
        same = all(result.tips[name][k] == int(c[k][i]) for name, c in self.tips.items()
                   for k in c)
        same &= all(result.pairs[name][k] == int(c[k][i]) for name, c in self.pairs.items()
                    for k in c)
        same &= all(result.curvature[name][k] == c[k][i].tolist()
                    for name, c in self.bins.items() for k in c)
        return bool(same)

    def extended(self, more: ReplicateCounts) -> ReplicateCounts:
        """These replicates followed by ``more`` (the same setting, the seeds after these)."""
        if (more.object, more.contacts, more.friction, more.springs, more.samples) != (
                self.object, self.contacts, self.friction, self.springs, self.samples) or \
                more.seeds[0] != self.seeds[-1] + 1 or set(more.tips) != set(self.tips):
            raise ValueError("more must continue these replicates: the same setting and "
                             f"tips, seeds from {self.seeds[-1] + 1}")

        def join(a, b):
            return {name: {k: np.concatenate([a[name][k], b[name][k]]) for k in a[name]}
                    for name in a}

        return ReplicateCounts(self.object, self.contacts, self.friction, self.springs,
                               self.samples, self.seeds + more.seeds, join(self.tips, more.tips),
                               join(self.pairs, more.pairs), join(self.bins, more.bins),
                               self.seconds + more.seconds)

    def as_dict(self) -> dict:
        """JSON-ready; ``from_dict`` reads it back."""
        def lists(group):
            return {name: {k: np.asarray(v).tolist() for k, v in c.items()}
                    for name, c in group.items()}

        return {"object": self.object, "contacts": self.contacts, "friction": self.friction,
                "springs": self.springs, "samples": self.samples, "seeds": list(self.seeds),
                "tips": lists(self.tips), "pairs": lists(self.pairs), "bins": lists(self.bins),
                "seconds": self.seconds}

    @classmethod
    def from_dict(cls, data: dict) -> ReplicateCounts:
        def arrays(group):
            return {name: {k: np.asarray(v, dtype=np.int64) for k, v in c.items()}
                    for name, c in group.items()}

        return cls(data["object"], int(data["contacts"]), data["friction"], data["springs"],
                   int(data["samples"]), tuple(int(s) for s in data["seeds"]),
                   arrays(data["tips"]), arrays(data["pairs"]), arrays(data["bins"]),
                   float(data["seconds"]))


def _record(covered, usable) -> dict:
    k, r = int(np.sum(covered & usable)), int(np.sum(usable))
    return {"covered": k, "replicates": r, "coverage": k / r if r else None}


def _proportion(stable, touching) -> dict:
    """Coverage of the Wilson interval of stable/touching against the others' pooled ratio."""
    stable, touching = np.asarray(stable), np.asarray(touching)
    rest_stable, rest_touching = stable.sum() - stable, touching.sum() - touching
    usable = (touching > 0) & (rest_touching > 0)
    covered = np.zeros(stable.shape, dtype=bool)
    for i in np.flatnonzero(usable):
        low, high = wilson_interval(int(stable[i]), int(touching[i]))
        truth = rest_stable[i] / rest_touching[i]
        covered[i] = low - TOLERANCE <= truth <= high + TOLERANCE
    return _record(covered, usable)


def conditional_interval(first_only: int, second_only: int, pairs: int) -> tuple:
    """The interval of the difference given the discordant count d = b + c (the one the
    surveys printed before): the Clopper–Pearson interval of b/d, mapped by (d/n)(2p - 1)."""
    d = first_only + second_only
    if d == 0:
        return 0.0, 0.0
    low, high = clopper_pearson(first_only, d)
    return d / pairs * (2 * low - 1), d / pairs * (2 * high - 1)


def _difference(first_only, second_only, pairs):
    """Coverage of the score interval, and of the conditional one, of (b - c)/n."""
    b, c, n = (np.asarray(x) for x in (first_only, second_only, pairs))
    rest = (b.sum() - b, c.sum() - c, n.sum() - n)
    usable = (n > 0) & (rest[2] > 0)
    score, given = np.zeros(n.shape, dtype=bool), np.zeros(n.shape, dtype=bool)
    for i in np.flatnonzero(usable):
        truth = (rest[0][i] - rest[1][i]) / rest[2][i]
        for covered, interval in ((score, paired_difference_interval),
                                  (given, conditional_interval)):
            low, high = interval(int(b[i]), int(c[i]), int(n[i]))
            covered[i] = low - TOLERANCE <= truth <= high + TOLERANCE
    return _record(score, usable), _record(given, usable)


def replicate_coverage(object: str, contacts: int = 3, samples: int = 10_000,
                       replicates: int = 60, seed: int = 1, tip_radii=TIP_RADII,
                       friction: str = "none", springs: str = "uniform",
                       workers: int = 1) -> ReplicateCounts:
    """Run ``replicates`` paired surveys (seeds ``seed`` to ``seed + replicates - 1``).

    Parameters
    ----------
    object, contacts, samples, tip_radii, friction, springs, workers
        As :func:`~graspnb.studies.paired.paired_survey` (``samples`` per survey).
    replicates : int
        At least 2 (each replicate's truth pools the others).
    seed : int
        The first survey's seed (the book's surveys use 1).

    Returns
    -------
    ReplicateCounts
        :meth:`ReplicateCounts.coverage` gives the coverages.
    """
    r = _validate.count(replicates, "replicates", minimum=2)
    first = _validate.count(seed, "seed", 0)
    start = time.perf_counter()
    runs = [paired_survey(object, contacts, samples, first + i, tip_radii, friction, springs,
                          workers) for i in range(r)]
    head = runs[0]

    def stack(rows, keys):
        return {k: np.array([row[k] for row in rows], dtype=np.int64) for k in keys}

    tips = {name: stack([run.tips[name] for run in runs], ("stable", "touching"))
            for name in head.tips}
    pairs = {name: stack([run.pairs[name] for run in runs],
                         ("pairs", "first_only", "second_only")) for name in head.pairs}
    bins = {name: stack([run.curvature[name] for run in runs], ("stable", "touching"))
            for name in head.tips}
    assert all(len(b["stable"][0]) == len(CURVATURE_BINS) - 1 for b in bins.values())
    return ReplicateCounts(head.object, head.contacts, head.friction, head.springs, head.samples,
                           tuple(first + i for i in range(r)), tips, pairs, bins,
                           time.perf_counter() - start)


def lowest(records) -> float:
    """The lowest coverage among records (those with replicates), ``math.nan`` if none."""
    values = [x["coverage"] for x in records if x["replicates"]]
    return min(values) if values else math.nan


def pooled(records) -> dict:
    """``covered``, ``replicates`` and ``coverage`` summed over records (intervals x
    replicates): the share of all the intervals that covered their truth."""
    k = sum(x["covered"] for x in records)
    r = sum(x["replicates"] for x in records)
    return {"covered": k, "replicates": r, "coverage": k / r if r else None}


def key(object: str, friction: str = "none", springs: str = "uniform") -> str:
    """The name of a setting in the stored counts (:func:`stored`)."""
    return f"{object}/{friction}/{springs}"


def stored(object: str, friction: str = "none", springs: str = "uniform") -> ReplicateCounts:
    """The counts of the book's replicate study of one setting (``benchmarks/coverage.py``
    writes them; a chapter checks that its own survey is the first replicate)."""
    data = _stored_data()
    name = key(object, friction, springs)
    if name not in data:
        raise ValueError(f"object: no stored replicate study for {name!r}; stored are "
                         f"{sorted(data)}")
    return ReplicateCounts.from_dict(data[name])


def survey_coverage(tips: str, contacts: int, friction: str = "none", samples: int = 3000,
                    replicates: int = 60, seed: int = 1, stiffness: str = "finite",
                    distribution: str = "uniform") -> dict:
    """Coverage of the Wilson interval of :func:`graspnb.studies.survey.survey` (pointed tips
    on faces, flat fingers on vertices), over ``replicates`` surveys with seeds ``seed``,
    ``seed + 1``, ... (the book's use 1), each against the others' pooled fraction.

    Returns
    -------
    dict
        ``stable`` (int array, per replicate), ``samples``, and the record of
        :meth:`ReplicateCounts.coverage` (``covered``, ``replicates``, ``coverage``).
    """
    from .survey import survey

    r = _validate.count(replicates, "replicates", minimum=2)
    first = _validate.count(seed, "seed", 0)
    runs = [survey(tips, contacts, friction, samples, first + i, stiffness, distribution)
            for i in range(r)]
    stable = np.array([run.stable for run in runs], dtype=np.int64)
    return {"stable": stable, "samples": runs[0].samples,
            **_proportion(stable, np.full(r, runs[0].samples))}


def survey_key(tips: str, contacts: int, friction: str, stiffness: str, distribution: str) -> str:
    """The name of a survey setting in the stored counts (:func:`stored_survey`)."""
    return f"survey/{tips}/{contacts}/{friction}/{stiffness}/{distribution}"


def _stored_data() -> dict:
    import json
    from importlib import resources

    return json.loads(resources.files(__package__).joinpath("data", "coverage.json").read_text())


def stored_survey(tips: str, contacts, friction: str = "none", stiffness: str = "finite",
                  distribution: str = "uniform") -> dict:
    """The book's replicate study of one survey setting (``benchmarks/coverage.py
    --surveys``): ``stable`` per replicate (seeds 1, 2, ...), ``samples``, and the coverage
    record of its Wilson interval. A chapter checks that its own survey is the first."""
    name = survey_key(tips, int(contacts), friction, stiffness, distribution)
    data = _stored_data()
    if name not in data:
        raise ValueError(f"tips: no stored replicate study for {name!r}")
    stable = np.asarray(data[name]["stable"], dtype=np.int64)
    samples = int(data[name]["samples"])
    return {"stable": stable, "samples": samples,
            **_proportion(stable, np.full(stable.size, samples))}


def surveys_coverage(results: dict) -> dict:
    """The measured coverage of the Wilson intervals of a chapter's surveys.

    Parameters
    ----------
    results : dict
        ``(friction, stiffness, distribution, contacts, tips)`` ->
        :class:`~graspnb.studies.survey.SurveyResult`, each run with seed 1 (the first
        replicate of the stored study, :func:`stored_survey`, which this checks).

    Returns
    -------
    dict
        ``pooled`` (the record over every setting and replicate), ``lowest`` (the lowest
        setting's coverage), ``replicates`` (the fewest of any setting), ``settings``.
        Rigid grasps with sticking contacts, or with four or more contacts, are always
        immobilised (checked): their interval reaches the truth, 1, and they are left out.
    """
    studies = []
    for (friction, stiffness, distribution, n, tips), result in results.items():
        if stiffness == "rigid" and (friction == "stick" or n > 3):
            if result.stable != result.samples:
                raise ValueError(f"results: rigid {tips} with {n} contacts ({friction}) are "
                                 "not all immobilised")
            continue
        study = stored_survey(tips, n, friction, stiffness, distribution)
        if study["stable"][0] != result.stable or study["samples"] != result.samples:
            raise ValueError(f"results: the {tips}, {n}-contact survey ({friction}, "
                             f"{stiffness}, {distribution}) is not the stored study's first "
                             "replicate (seed 1)")
        studies.append(study)
    return {"pooled": pooled(studies), "lowest": lowest(studies),
            "replicates": min(s["replicates"] for s in studies), "settings": len(studies)}
