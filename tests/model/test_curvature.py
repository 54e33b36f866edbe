"""Radius and curvature: the one conversion, and the one check of a pair."""

import math

import numpy as np
import pytest

from graspnb.model import curvature
from graspnb.model.curvature import (
    curvature_from_radius,
    curvature_kind,
    surface_kind,
    tip_kind,
)


def test_radius_and_curvature_are_inverse():
    rho = np.array([0.0, 1e-300, 2.5, -7.0, math.inf, 1e300])
    kappa = curvature.curvature_from_radius(rho)
    assert kappa[0] == math.inf and kappa[4] == 0.0
    np.testing.assert_allclose(curvature.radius_from_curvature(kappa), rho, rtol=1e-15)


@pytest.mark.parametrize("ka, kb, inside", [
    (math.inf, 0.0, True), (0.0, math.inf, True), (math.inf, math.inf, False),
    (0.0, 0.0, False), (-0.1, 0.2, True), (-0.2, 0.1, False), (math.inf, -5.0, True),
    (math.nan, 1.0, False), (-math.inf, 1.0, False),
])
def test_the_pair_inside_the_model(ka, kb, inside):
    assert bool(curvature.inside_model(ka, kb)) is inside
    assert (curvature.why_outside(ka, kb) is None) is inside
    if inside:
        curvature.check_pair(ka, kb)
    else:
        with pytest.raises(ValueError):
            curvature.check_pair(ka, kb)


def test_the_check_names_the_entry_of_an_array():
    ka = np.array([[math.inf, 0.0]])
    kb = np.array([[0.0, 0.0]])
    with pytest.raises(ValueError, match=r"at \[\(0, 1\)\]"):
        curvature.check_pair(ka, kb, lambda i: f"[{i}]")


@pytest.mark.parametrize("radius", [[1.0, np.nan], -np.inf, "flat", [True]])
def test_bad_radii_are_named(radius):
    with pytest.raises(ValueError, match="radius"):
        curvature.curvature_from_radius(radius)


@pytest.mark.parametrize("radius, kind, tip", [
    (0.0, "sharp", "pointed"), (1e-300, "convex", "round"), (5.0, "convex", "round"),
    (np.inf, "flat", "flat"), (-3.0, "concave", "concave")])
def test_one_classifier_of_surfaces_and_tips(radius, kind, tip):
    """The one vocabulary: surface_kind for any surface, tip_kind for a finger's tip."""
    assert str(surface_kind(radius)) == kind and tip_kind(radius) == tip
    assert str(curvature_kind(curvature_from_radius(radius))) == kind


@pytest.mark.parametrize("radii, tip", [
    ((0.0, 0.0), "pointed"), ((np.inf, np.inf), "flat"), ((0.0, np.inf), "edge"),
    ((0.0, 5.0), "edge"), ((5.0, np.inf), "round"), ((5.0, 8.0), "round"),
    ((5.0, -8.0), "concave"), ((0.0, -1.0), "concave")])
def test_a_spatial_tip_is_named_by_both_radii(radii, tip):
    assert tip_kind(radii) == tip


def test_the_classifier_refuses_what_is_not_a_radius():
    with pytest.raises(ValueError, match="radius"):
        surface_kind([1.0, np.nan])
