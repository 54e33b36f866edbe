"""Where a convex object can touch all three contacts of the paper's Fig. 1."""

import math

import numpy as np
import pytest
import sympy as sp

from graspnb.studies import paper


def contacts(r):
    g = paper.fig1_grasp("fff", distance=r)
    return (np.array([c.position for c in g.contacts]),
            np.array([c.direction for c in g.contacts]))


def test_the_symbolic_contacts_are_the_numeric_grasp():
    for r in (-40.0, 0.0, 60.0):
        position, direction = contacts(r)
        for (p, n), q, m in zip(paper.fig1_contacts_symbolic(r), position, direction,
                                strict=True):
            np.testing.assert_allclose(np.array(p, dtype=float).ravel(), q, atol=1e-12)
            np.testing.assert_allclose(np.array(n, dtype=float).ravel(), m, atol=1e-12)


def test_the_bound_is_minus_15_mm():
    relation, bound = paper.fig1_convex_range_symbolic()
    assert relation == ">=" and bound == sp.Integer(-15)


def object_through(position, direction, samples=801):
    """The intersection of the contacts' supporting half-planes, within a 200 mm square,
    on a grid: its points, to check that it holds every contact on its boundary."""
    x = np.linspace(-100, 100, samples)
    X, Y = np.meshgrid(x, x)
    grid = np.stack([X.ravel(), Y.ravel()], axis=1)
    inside = np.all(np.sum((grid[:, None] - position[None]) * direction[None], axis=2) >= 0,
                    axis=1)
    return grid[inside]


@pytest.mark.parametrize("r", [-60.0, -30.0, -15.5, -15.0, -14.0, 0.0, 60.0, 100.0])
def test_margins_agree_with_a_built_object(r):
    position, direction = contacts(r)
    possible = np.all(paper.convex_touch_margins(position, direction) >= -1e-12)
    relation, bound = paper.fig1_convex_range_symbolic()
    assert possible == (r >= float(bound))
    if possible:
        # The half-planes' intersection has interior and every contact on its boundary.
        region = object_through(position, direction)
        assert len(region) > 100
        for p in position:
            assert np.min(np.hypot(*(region - p).T)) < 0.36  # the grid step is 0.25 mm
    else:
        # Some contact lies strictly outside another's half-plane: no convex object.
        gaps = np.sum((position[None, :] - position[:, None]) * direction[:, None], axis=2)
        assert gaps.min() < 0 and math.isclose(gaps.min(), r + 15.0)


def test_bad_shapes_are_refused():
    with pytest.raises(ValueError, match="position and direction"):
        paper.convex_touch_margins(np.zeros((3, 2)), np.zeros((2, 2)))
