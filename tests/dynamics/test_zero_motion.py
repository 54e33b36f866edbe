"""Reading a kicked motion of zero stiffness from its path alone (graspnb.dynamics.zero_motion)."""

import math

import numpy as np
import pytest

from graspnb.dynamics.base import RunTooLong
from graspnb.dynamics.collision import CollisionModel
from graspnb.dynamics.spatial import SpatialSettings
from graspnb.dynamics.zero_motion import classify, planar_zero_motion, spatial_zero_motion
from graspnb.studies import paper

T = np.linspace(0.0, 100.0, 1001)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_an_oscillation_returns_at_its_half_period(sign):
    z = classify(T, sign * 2.0 * np.sin(0.1 * T), sign * 0.2, 5.0)
    assert z.kind == "returns"
    assert abs(z.half_period - math.pi / 0.1) < 1e-3 and abs(z.amplitude - 2.0) < 1e-3


def test_a_constant_speed_drifts():
    z = classify(T, 0.03 * T, 0.03, 5.0)
    assert z.kind == "drifts" and abs(z.drift_speed - 0.03) < 1e-12


def test_a_growing_motion_leaves_and_a_drift_past_the_bound_does_not():
    z = classify(T, 0.01 * np.sinh(0.1 * T), 0.001, 5.0)
    assert z.kind == "leaves" and z.exit_speed > 1.5 * 0.001
    assert classify(T, 0.1 * T, 0.1, 5.0).kind == "drifts"  # past it, but not faster
    assert classify(T, 0.1 * T, 0.08, 5.0).kind == "undecided"  # faster, not leaving


def test_a_return_slower_than_the_record_is_undecided():
    assert classify(T, 2.0 * np.sin(0.01 * T), 0.02, 5.0).kind == "undecided"


@pytest.mark.parametrize("args, match", [
    ((T, T[:-1], 1.0, 1.0), "one length"),
    ((T[::-1], T, 1.0, 1.0), "time must increase"),
    ((T, T, 0.0, 1.0), "speed must be nonzero"),
    ((T, T, 1.0, 0.0), "bound must be > 0"),
    ((T, T, math.nan, 1.0), "speed"),
    ((T, np.full_like(T, math.nan), 1.0, 1.0), "s "),
    ((T[:2], T[:2], 1.0, 1.0), ">= 3"),
])
def test_classify_refuses_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        classify(*args)


@pytest.fixture(scope="module")
def pinch_model():
    return CollisionModel(paper.fig6_grasp("p"))


@pytest.mark.parametrize("kwargs, error, match", [
    ({"direction": (0, 0, 0)}, ValueError, "direction must not be zero"),
    ({"direction": (0, 1)}, ValueError, "direction"),
    ({"speed": 0.0}, ValueError, "speed must be nonzero"),
    ({"bound": -1.0}, ValueError, "bound"),
    ({"duration": 0.0}, ValueError, "duration"),
    ({"duration": 1e9}, RunTooLong, "more than"),
])
def test_planar_zero_motion_refuses_bad_input(pinch_model, kwargs, error, match):
    args = {"direction": (0.0, 1.0, 0.0), "speed": 0.01, "duration": 10.0, "bound": 5.0,
            **kwargs}
    with pytest.raises(error, match=match):
        planar_zero_motion(pinch_model, **args)


def test_planar_zero_motion_needs_a_collision_model():
    with pytest.raises(ValueError, match="model must be a CollisionModel"):
        planar_zero_motion(paper.fig6_grasp("p"), (0, 1, 0), 0.01, 10.0, 5.0)


def test_the_kick_is_about_O_when_the_centre_of_mass_is_elsewhere():
    """The pinch's slide along y, with the centre of mass off O: a pure slide still."""
    import dataclasses

    from graspnb.dynamics.base import SimulationSettings

    settings = dataclasses.replace(SimulationSettings(), centre_of_mass=(0.0, 3.0))
    model = CollisionModel(paper.fig6_grasp("p"), settings)
    z = planar_zero_motion(model, (0.0, 1.0, 0.0), 0.01, 50.0, 5.0)
    assert z.kind == "drifts" and abs(z.drift_speed - 0.01) < 1e-6


@pytest.mark.parametrize("kwargs, error, match", [
    ({"direction": np.zeros(6)}, ValueError, "direction must not be zero"),
    ({"direction": np.ones(3)}, ValueError, "direction"),
    ({"speed": 0.0}, ValueError, "speed must be nonzero"),
    ({"bound": 0.0}, ValueError, "bound"),
    ({"duration": 1e12}, RunTooLong, "more than"),
    ({"settings": "fast"}, ValueError, "settings must be a SpatialSettings"),
])
def test_spatial_zero_motion_refuses_bad_input(kwargs, error, match):
    from graspnb.studies.beyond_first_order import sphere_grasp

    grasp, shape = sphere_grasp()
    args = {"direction": np.eye(6)[3], "speed": 0.002, "duration": 10.0, "bound": 5.0,
            "settings": SpatialSettings(), **kwargs}
    with pytest.raises(error, match=match):
        spatial_zero_motion(grasp, shape, **args)
