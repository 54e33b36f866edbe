"""The one verdict search (graspnb.model.search), on families whose answer is known."""

import math

import numpy as np
import pytest

from graspnb import Contact, Grasp, critical_distance
from graspnb.model import search
from graspnb.model.search import EXCLUDED, STABLE, UNDECIDED, UNSTABLE, Evaluation
from graspnb.studies import paper


def family(code_of, statistic_of=None, tolerance=1e-15):
    """An ``evaluate`` from a code function of x (and a statistic, default -x)."""
    def evaluate(_rows, x):
        x = np.asarray(x, dtype=float)
        code = np.vectorize(code_of, otypes=[int])(x)
        stat = np.where(np.isfinite(x), -np.tanh(x), np.nan) if statistic_of is None else \
            statistic_of(x)
        return Evaluation(code, stat, np.full(x.shape, tolerance))

    return evaluate


def test_a_step_is_found_to_the_resolution():
    step = math.pi
    found = search.search(family(lambda x: STABLE if x > step else UNSTABLE), (0.0, 10.0))
    change, = found.changes
    assert change.value == pytest.approx(step, abs=1e-11) and change.stable_above
    assert change.uncertainty < 1e-10
    assert [i.as_list() for i in found.stable] == [[change.value, 10.0]]


def test_a_band_of_undecided_verdicts_is_the_uncertainty():
    step = math.pi

    def code(x):
        return UNDECIDED if abs(x - step) < 1e-9 else (STABLE if x > step else UNSTABLE)

    change, = search.search(family(code), (0.0, 10.0)).changes
    assert change.value == pytest.approx(step, abs=1e-12)
    assert change.uncertainty == pytest.approx(1e-9, rel=1e-3)


def test_noisy_verdicts_in_a_band_end_in_bounded_rounds():
    """Rounding mixes verdicts near a change; two bisections per change, whatever the mix."""
    rng = np.random.default_rng(3)
    noise = {}

    def code(x):
        if abs(x - 1.0) < 1e-7:
            return int(noise.setdefault(x, rng.choice([STABLE, UNSTABLE, UNDECIDED])))
        return STABLE if x > 1.0 else UNSTABLE

    change, = search.search(family(code), (-5.0, 5.0)).changes
    assert abs(change.value - 1.0) <= change.uncertainty <= 2e-7


def test_an_excluded_value_splits_the_stable_set():
    """Stable for -3 < x < 0, x = 0 outside the model, unstable beyond: two changes."""
    def code(x):
        return EXCLUDED if x == 0 else (STABLE if -3 < x < 0 else UNSTABLE)

    found = search.search(family(code), (-math.inf, math.inf), special=(0.0,), scale=10.0)
    assert [i.as_list() for i in found.stable] == [[pytest.approx(-3.0, abs=1e-10), 0.0]]
    assert [i.as_list() for i in found.excluded] == [[0.0, 0.0]]
    assert [c.through for c in found.changes] == ["verdict", "excluded"]
    assert "stable for -3 < R < 0 mm" in found.describe("R", "mm")
    assert found.as_dict("mm")["value"] is None


def test_an_excluded_half_line_is_named_and_the_rest_keeps_its_verdict():
    found = search.search(family(lambda x: EXCLUDED if x < 0 else UNSTABLE), (-5.0, 5.0),
                          special=(0.0,))
    assert not found.changes and found.verdict == "unstable"
    (low, high), = [i.as_list() for i in found.excluded]
    assert low == -5.0 and high == 0.0
    assert "unstable for every valid value" in found.describe("k")
    with pytest.raises(search.NoSingleChange, match="unstable for every valid value"):
        found.single("k")


@pytest.mark.parametrize("where", [1e-250, 1e-8, 7.5, 3.3e7, 1e250])
def test_a_change_at_any_scale_is_found(where):
    """Even ratios over every decade find a change far from the scale given."""
    found = search.search(family(lambda x: STABLE if x > where else UNSTABLE),
                          (-math.inf, math.inf), scale=1.0)
    assert found.single().value == pytest.approx(where, rel=1e-11)


def test_many_families_in_one_batch_agree_with_one_at_a_time():
    steps = np.array([-40.0, 0.5, 3.0, 77.0])

    def evaluate(rows, x):
        code = np.where(x > steps[rows][:, None], STABLE, UNSTABLE)
        return Evaluation(code, np.where(code == STABLE, 1.0, -1.0) * np.abs(
            x - steps[rows][:, None]), np.full(x.shape, 1e-15))

    together = search.search(evaluate, (-100.0, 100.0), rows=steps.size)
    for i, step in enumerate(steps):
        alone = search.search(lambda _, x, i=i: evaluate(np.full(x.shape[0], i), x),
                              (-100.0, 100.0))
        assert together[i].single().value == alone.single().value == pytest.approx(step)


def test_verdict_codes_are_the_one_mapping():
    codes = search.verdict_codes(["stable", "immobilised", "unstable", "marginal",
                                  "undetermined", "stable at fourth order",
                                  "neutral (symmetry)"])
    assert codes.tolist() == [STABLE, STABLE, UNSTABLE, UNDECIDED, UNDECIDED, STABLE, UNDECIDED]


@pytest.mark.parametrize("kwargs, name", [
    ({"bracket": (1.0, 1.0)}, "low < high"), ({"bracket": (0.0, math.nan)}, "bracket"),
    ({"bracket": "ab"}, "bracket"), ({"scale": 0.0}, "scale"), ({"xtol": -1.0}, "xtol"),
    ({"samples": 2}, "samples"), ({"points": True}, "points"),
])
def test_bad_settings_are_named(kwargs, name):
    args = {"bracket": (0.0, 1.0)} | kwargs
    with pytest.raises(ValueError, match=name):
        search.search(family(lambda x: STABLE), args.pop("bracket"), **args)


def test_evaluate_must_return_an_evaluation():
    with pytest.raises(ValueError, match="Evaluation"):
        search.search(lambda _, x: x, (0.0, 1.0))


def test_critical_distance_is_the_search_of_r():
    """Table 2 row e, r* = 60 + 4 eps, through the same search, with its uncertainty."""
    found = critical_distance(lambda d: paper.fig1_grasp("ffp", distance=d), (0.0, 100.0))
    assert found.r_star == pytest.approx(60 + 4 * paper.PAPER_EPSILON, abs=1e-10)
    assert found.relation == ">" and 0 < found.uncertainty < 1e-9
    with pytest.raises(ValueError, match="changes 0 times"):
        critical_distance(lambda d: paper.fig1_grasp("ffp", distance=d), (70.0, 100.0))


def test_critical_distance_with_a_varying_number_of_contacts():
    """A family whose grasps differ in size is decided in one batch per size."""
    def make(r):
        g = paper.fig1_grasp("ffp", distance=r)
        if r < 0:
            extra = Contact((0.0, -40.0), (0.0, 1.0), math.inf, 0.0, 30.0, 0.0)
            return Grasp([*g.contacts, extra])
        return g

    assert critical_distance(make, (-50.0, 100.0)).r_star == pytest.approx(60.0667, abs=1e-3)
