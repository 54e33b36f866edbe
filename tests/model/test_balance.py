"""Balancing preloads from the geometry (graspnb.model.balance)."""

import math

import numpy as np
import pytest

from graspnb.model.balance import balancing_preloads, wrench_matrix
from graspnb.studies import paper


def test_fig1_preloads_are_equal():
    g = paper.fig1_grasp("ffp", distance=50.0)
    found = balancing_preloads([c.position for c in g.contacts],
                               [c.direction for c in g.contacts], fix=(2, 3.0))
    np.testing.assert_allclose(found.preloads, 3.0, rtol=1e-12)
    assert found.freedom == 1


def test_the_balance_is_in_the_null_space_in_every_frame():
    rng = np.random.default_rng(5)
    p = rng.uniform(-30, 30, (5, 2))
    n = -p / np.linalg.norm(p, axis=1)[:, None] + rng.normal(0, 0.2, (5, 2))
    found = balancing_preloads(p, n, total=10.0)
    if found.preloads is None:
        pytest.skip("this draw has no positive balance")
    assert np.sum(found.preloads) == pytest.approx(10.0)
    np.testing.assert_allclose(wrench_matrix(p, n) @ found.preloads, 0.0, atol=1e-12)
    turn = math.radians(40)
    R = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
    moved = balancing_preloads(p @ R.T + 1e3, n @ R.T, total=10.0)
    np.testing.assert_allclose(moved.preloads, found.preloads, rtol=1e-8)


def test_three_lines_that_miss_have_no_balance():
    found = balancing_preloads([[-1, 0], [1, 0], [0.1, 1]], [[1, 1], [-1, 1], [0, -1]])
    assert found.preloads is None and "do not meet in one point" in found.reason


def test_bad_input():
    with pytest.raises(ValueError, match="shape"):
        balancing_preloads([[0, 0]], [[1, 0], [0, 1]])
    with pytest.raises(ValueError, match="fix or total"):
        balancing_preloads([[0, 0]] * 3, [[1, 0]] * 3, fix=(0, 1.0), total=3.0)
