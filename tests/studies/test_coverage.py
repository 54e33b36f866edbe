"""Coverage of the paired survey's intervals over replicate surveys."""

import json

import numpy as np
import pytest

from graspnb.studies import coverage, paired, survey
from graspnb.studies.objects import FAMILIES
from graspnb.studies.statistics import paired_difference_interval, wilson_interval


@pytest.fixture(scope="module")
def small():
    return coverage.replicate_coverage("ellipse", 3, 300, 4, seed=7, tip_radii=(5.0,))


def test_replicates_are_the_paired_surveys_of_their_seeds(small):
    assert small.seeds == (7, 8, 9, 10) and small.replicates == 4
    for i, seed in enumerate(small.seeds):
        result = paired.paired_survey("ellipse", 3, 300, seed, (5.0,))
        assert small.matches(result, i)
        assert small.matches(result, (i + 1) % 4) == (small.tips["flat"]["stable"][i] ==
                                                      small.tips["flat"]["stable"][(i + 1) % 4])
        assert result.tips["flat"]["stable"] == small.tips["flat"]["stable"][i]
    other = paired.paired_survey("ellipse", 3, 300, 7, (5.0,), springs="central")
    assert not small.matches(other)
    with pytest.raises(ValueError, match="replicate"):
        small.matches(other, 4)


def test_coverage_judges_each_replicate_against_the_others(small):
    found = small.coverage()
    stable, touching = small.tips["pointed"]["stable"], small.tips["pointed"]["touching"]
    covered = 0
    for i in range(4):
        truth = (stable.sum() - stable[i]) / (touching.sum() - touching[i])
        low, high = wilson_interval(int(stable[i]), int(touching[i]))
        covered += low <= truth <= high
    assert found["tips"]["pointed"] == {"covered": covered, "replicates": 4,
                                        "coverage": covered / 4}
    pair = small.pairs["pointed vs flat"]
    b, c, n = pair["first_only"], pair["second_only"], pair["pairs"]
    covered = sum(
        paired_difference_interval(int(b[i]), int(c[i]), int(n[i]))[0]
        <= ((b.sum() - b[i]) - (c.sum() - c[i])) / (n.sum() - n[i])
        <= paired_difference_interval(int(b[i]), int(c[i]), int(n[i]))[1] for i in range(4))
    assert found["pairs"]["pointed vs flat"]["covered"] == covered
    assert len(found["bins"]["flat"]) == len(paired.CURVATURE_BINS) - 1
    total = coverage.pooled(found["tips"].values())
    assert total["replicates"] == 12 and 0 <= total["covered"] <= 12


def test_counts_survive_json(small):
    again = coverage.ReplicateCounts.from_dict(json.loads(json.dumps(small.as_dict())))
    assert again.coverage() == small.coverage() and again.seeds == small.seeds


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="replicates"):
        coverage.replicate_coverage("ellipse", replicates=1)
    with pytest.raises(ValueError, match="object"):
        coverage.stored("teapot")


@pytest.mark.slow
def test_the_stored_study_is_the_book_surveys_and_covers():
    """The stored counts (``benchmarks/coverage.py``) begin with the surveys the chapters
    run (checked here on the cheap families; each chapter checks its own), and on ellipses
    and smooth curves the printed difference interval covered in at least 93 % of 60 or
    more replicates."""
    for family in ("polygon", "rounded"):
        study = coverage.stored(family)
        assert study.matches(paired.paired_survey(family, 3, 10_000, 1))
    for family in ("rounded", "ellipse", "superellipse", "smooth"):  # chapter 7 prints these
        study = coverage.stored(family)
        record = study.coverage()["pairs"]["pointed vs flat"]
        assert study.replicates >= 60 and record["replicates"] >= 60
        if family in ("ellipse", "smooth"):  # the least (superellipses: RESULTS.md)
            assert record["coverage"] >= coverage.REQUIRED, family
    for family in FAMILIES:  # chapter 8 prints the Wilson intervals' coverage
        for friction in ("none", "stick"):
            assert coverage.stored(family, friction, "central").replicates >= 60


def test_survey_coverage_is_the_surveys_of_their_seeds():
    found = coverage.survey_coverage("flat", 4, "none", 200, 3, seed=5, distribution="central")
    assert found["stable"].tolist() == [survey.survey("flat", 4, "none", 200, s, "finite",
                                                      "central").stable for s in (5, 6, 7)]
    assert found["replicates"] == 3 and found["samples"] == 200


def test_a_chapter_survey_is_checked_against_the_stored_study():
    """Chapter 8's surveys begin the stored study; another seed, or a rigid grasp that is not
    immobilised, is refused."""
    run = survey.survey("flat", 4, "none", 3000, 1, "finite", "central")
    found = coverage.surveys_coverage({("none", "finite", "central", 4, "flat"): run})
    assert found["settings"] == 1 and found["replicates"] >= 60
    assert found["pooled"] == {k: coverage.stored_survey("flat", 4, "none", "finite",
                                                         "central")[k]
                               for k in ("covered", "replicates", "coverage")}
    other = survey.survey("flat", 4, "none", 3000, 2, "finite", "central")
    with pytest.raises(ValueError, match="first"):
        coverage.surveys_coverage({("none", "finite", "central", 4, "flat"): other})
    with pytest.raises(ValueError, match="immobilised"):
        coverage.surveys_coverage({("none", "rigid", "central", 4, "flat"): other})


@pytest.mark.slow
def test_a_small_replicate_study_measures_both_intervals():
    """60 surveys of 2000 geometries: the score interval covers about 95 % of them, the
    interval given the discordant count (flat is never the less stable, so it has almost no
    width) far fewer. The book's full study: benchmarks/RESULTS.md."""
    study = coverage.replicate_coverage("smooth", 3, 2000, 60, seed=1, tip_radii=())
    found = study.coverage()
    score = found["pairs"]["pointed vs flat"]
    given = found["conditional"]["pointed vs flat"]
    assert score["replicates"] == given["replicates"] == 60
    assert score["coverage"] >= 0.9 and given["coverage"] <= 0.5, (score, given)
    assert np.all(study.pairs["pointed vs flat"]["first_only"] == 0)


def test_replicates_extend_with_the_next_seeds(small):
    more = coverage.replicate_coverage("ellipse", 3, 300, 2, seed=11, tip_radii=(5.0,))
    joined = small.extended(more)
    assert joined.seeds == (7, 8, 9, 10, 11, 12)
    assert joined.matches(paired.paired_survey("ellipse", 3, 300, 12, (5.0,)), 5)
    with pytest.raises(ValueError, match="continue"):
        more.extended(small)
