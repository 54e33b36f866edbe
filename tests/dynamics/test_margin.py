"""The static margin measured from simulated motion, and the collision model's rounded hull."""

import math

import numpy as np
import pytest
from conftest import EXAMPLES

from graspnb import Contact, Grasp, assess_stability
from graspnb.dynamics.collision import CollisionModel
from graspnb.dynamics.collision_scene import rounded_hull
from graspnb.dynamics.margin import RESOLVED, MeasuredMargin, measured_margin
from graspnb.grasp_file import read_grasp_file
from graspnb.studies import paper
from graspnb.studies.survey import sample_grasps


@pytest.fixture(scope="module")
def ellipse():
    return read_grasp_file(EXAMPLES / "ellipse_three_fingers.toml").grasp.as_array()


@pytest.mark.slow
@pytest.mark.parametrize("finger_curvature, stable", [(math.inf, False), (0.0, True)])
def test_force_model_measures_the_margin_of_the_ellipse_reversal(ellipse, finger_curvature,
                                                                 stable):
    grasp = ellipse.replace(finger_curvature=finger_curvature).grasp(0)
    static = assess_stability(grasp)
    found = measured_margin(grasp, "force")
    assert static.stable == found.stable == stable
    assert found.margin == pytest.approx(static.margin, rel=1e-5)


def test_a_margin_within_its_noise_is_marginal_whatever_its_sign():
    """Found: the sign of any eigenvalue was a verdict, so the pointed Fig. 6 pinch, whose
    slide along the fingers nothing resists, came out stable from a fit of 1e-9 1/ms^2."""
    pinch = measured_margin(paper.fig6_grasp("p"), "force")
    assert abs(pinch.margin) <= RESOLVED * pinch.noise
    assert pinch.status == "marginal" and not pinch.stable
    assert measured_margin(paper.fig6_grasp("f"), "force").status == "unstable"
    made = {"method": "force", "eigenvalue": 1e-9, "margin": 1e-9, "mass": 1.0, "steps": 2,
            "seconds": 0.0}
    assert MeasuredMargin(**made, noise=1e-9).status == "marginal"
    assert MeasuredMargin(**made, noise=1e-10).status == "stable"
    made |= {"eigenvalue": -1e-9, "margin": -1e-9}
    assert MeasuredMargin(**made, noise=0.0).status == "unstable"  # grew: its sign is certain


def locally_round(radius, count=6):
    s = sample_grasps("pointed", 3, count, seed=0)
    return s.grasps.replace(object_curvature=1.0 / radius)


def test_rounded_hull_is_exact_where_the_arcs_fit_and_refused_where_they_do_not():
    small = locally_round(3.0)
    grasp = small.replace(finger_curvature=0.0).grasp(3)
    parts = rounded_hull(grasp)
    assert parts is not None and len(parts) == 1 and parts[0].radius == pytest.approx(3.0)
    model = CollisionModel(grasp)
    assert model.object_kind == "convex"
    static = assess_stability(grasp)
    found = measured_margin(grasp, "collision")
    assert found.margin == pytest.approx(static.margin, rel=1e-4)
    # Radius 30 mm at these points: another contact's arc reaches farther out.
    assert all(rounded_hull(locally_round(30.0).grasp(i)) is None for i in range(6))
    # Different radii: no single rounded Poly.
    mixed = Grasp([c if i else Contact(c.position, c.direction, c.finger_curvature, 0.5,
                                       c.stiffness, c.preload)
                   for i, c in enumerate(grasp.contacts)])
    assert rounded_hull(mixed) is None


def test_measured_margin_refuses_what_it_cannot_simulate(ellipse):
    grasp = ellipse.grasp(0)
    with pytest.raises(ValueError, match="method"):
        measured_margin(grasp, "finite elements")
    with pytest.raises(ValueError, match="grasp must be"):
        measured_margin(ellipse, "force")
    with pytest.raises(ValueError, match="tangential_stiffness"):
        measured_margin(grasp, "collision", tangential_stiffness=[1.0, 1.0, 1.0])
    rigid = ellipse.replace(stiffness=np.array([[np.inf, 30.0, 30.0]])).grasp(0)
    with pytest.raises(ValueError, match="rigid"):
        measured_margin(rigid)
