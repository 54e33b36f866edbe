"""The collision check: pymunk's own contacts against the model, and beyond it.

A few representative thresholds run here with ``FAST_SETTINGS``; the full set
(8 Table 1 cases, Table 2 rows b-e, three tip-radius curves) is in
benchmarks/collision.py, whose table is in benchmarks/RESULTS.md.
"""

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from graspnb import Contact, Grasp
from graspnb.dynamics.base import FAST_SETTINGS, NoDegreeOfFreedom, SimulationSettings
from graspnb.dynamics.collision import CollisionModel, basin_of_attraction
from graspnb.dynamics.collision_scene import LARGE_MOTION, CollisionSettings, ObjectPart
from graspnb.dynamics.simulation import ForceModel
from graspnb.dynamics.threshold import simulated_threshold
from graspnb.model.families import critical_distance
from graspnb.studies import paper, tips
from graspnb.studies.paper import fig1_collision_model
from graspnb.studies.tables import derive_threshold

#: Simulations and subprocesses: `make quick` leaves these out, `make test` runs them.
pytestmark = pytest.mark.slow

TOLERANCE = 1e-6  # [mm], the dynamic check's target (the issue asks 1e-4 at least)
BRACKET = (-100.0, 100.0)  # [mm] the search range of every case, as for the other models
INF = math.inf
EPSILON = paper.epsilon(3.0, 30.0)  # [mm] F_n0 / (6 k_n), Table 2


def fig1_round_tip3(shapes, distance, radius):
    """The Fig. 1 grasp with tip 3 round (radius [mm]) on the object's flat face."""
    return tips.fig1_tip_grasp(shapes[:2], radius, INF, distance)


@pytest.mark.parametrize("shapes, k", [
    ("ffp", (30.0, 30.0, 30.0)),  # Table 2 row e
    ("ffp", (INF, INF, 30.0)),  # row b: two fixed fingers
    ("ppp", (30.0, 30.0, 30.0)),  # r* = -60: a non-convex object
], ids=["row-e", "row-b", "ppp"])
def test_threshold_matches_the_model(shapes, k):
    found = simulated_threshold(
        lambda d: fig1_collision_model(shapes, k, 3.0, d, settings=FAST_SETTINGS), BRACKET)
    model = derive_threshold(shapes, k, 3.0)
    assert found.relation == model.relation
    assert abs(found.r_star - model.r_star) <= TOLERANCE


@pytest.mark.parametrize("k, change", [
    ((INF, INF, 30.0), {"centre_of_mass": (5.0, -3.0)}),
    ((30.0, 30.0, 30.0), {"object_mass": 5.0, "centre_of_mass": (-10.0, 8.0),
                          "slider_mass": 0.02}),
], ids=["row-b-off-centre", "row-e-heavy-off-centre"])
def test_threshold_does_not_depend_on_the_inertia(k, change):
    """A frictionless grasp on springs is conservative: its r* cannot depend on the masses.

    Each contact is pymunk's one-dimensional velocity constraint, solved
    exactly, so no joint leaks work when the centre of mass is off O.
    """
    settings = dataclasses.replace(FAST_SETTINGS, **change)
    found = simulated_threshold(
        lambda d: fig1_collision_model("ffp", k, 3.0, d, settings=settings), (40.0, 80.0))
    assert abs(found.r_star - derive_threshold("ffp", k, 3.0).r_star) <= TOLERANCE


def test_round_tip_moves_r_star_as_the_model_says():
    """A 0.5 mm round tip 3: the engine's r* is the model's for K_A = 1/0.5, not 60 + 4 eps."""
    radius = 0.5
    model = critical_distance(lambda d: fig1_round_tip3("ffp", d, radius), (40.0, 80.0))
    found = simulated_threshold(
        lambda d: fig1_collision_model("ffp", distance=d, tip_radius=radius,
                                       settings=FAST_SETTINGS), (40.0, 80.0))
    assert abs(found.r_star - model.r_star) <= TOLERANCE
    assert abs(found.r_star - (60.0 + 4 * EPSILON)) > 0.4  # the radius shows


def test_row_a_is_not_applicable():
    with pytest.raises(NoDegreeOfFreedom, match="N/A"):
        fig1_collision_model("ffp", (INF, INF, INF), 3.0, 60.0)


@pytest.mark.parametrize("shapes", paper.CASES)
def test_object_is_valid_over_the_bracket(shapes):
    """Each finger touches the object only at its contact, along its normal, for every r."""
    kinds = set()
    for r in np.linspace(*BRACKET, 9):
        model = fig1_collision_model(shapes, distance=float(r))  # checks with pymunk's queries
        kinds.add(model.object_kind)
    assert kinds == {"convex", "non-convex"}


def test_non_convex_object_is_several_shapes_on_one_body():
    model = fig1_collision_model("ppp", distance=-80.0)
    assert model.object_kind == "non-convex" and len(model.object_parts) > 3
    space, _ = model.build_space(0.0)
    bodies = {shape.body for shape in space.shapes if shape.body.body_type == shape.body.DYNAMIC
              and shape.body.mass == model.settings.object_mass}
    assert len(bodies) == 1


@pytest.mark.parametrize("shapes, k, r", [
    ("ffp", (30.0,) * 3, 65.0), ("ffp", (INF, INF, 30.0), 65.0),
    ("ppp", (30.0,) * 3, -80.0), ("fff", (30.0,) * 3, -80.0)])
def test_start_is_an_exact_equilibrium(shapes, k, r):
    """Springs at the preload and shapes overlapping slightly: nothing moves without a kick."""
    record = fig1_collision_model(shapes, k, 3.0, r).record(kick_sign=0.0)
    assert len(record) == SimulationSettings().steps + 1
    assert np.max(np.abs(record)) < 1e-10  # rounding only (1e-7 with the slop too small)


def test_engine_contact_forces_are_the_preloads_at_rest():
    run = fig1_collision_model("ffp", distance=62.0).run((0.0, 0.0, 0.0), 1.0, every=10)
    assert np.allclose(run.force[1:], 3.0, rtol=1e-9)
    assert np.allclose(run.gap, -CollisionSettings().overlap, rtol=1e-3)


def test_kick_moves_nothing_before_the_contacts_see_it():
    """The kick is a force over the first step: the pose after one step is still the rest."""
    record = fig1_collision_model("ffp", distance=65.0).record(+1.0, steps=200)
    assert np.all(record[1] == 0.0) and np.any(record[2] != 0.0)


def test_slop_below_the_overlap_moves_the_rest_pose():
    """Why collision_slop > overlap: else pymunk pushes the shapes apart and the start drifts."""
    rigid = (INF, INF, 30.0)
    exact = fig1_collision_model("ffp", rigid, 3.0, 65.0).record(kick_sign=0.0, steps=1000)
    pushed = fig1_collision_model("ffp", rigid, 3.0, 65.0, collision=CollisionSettings(
        collision_slop=1e-8)).record(kick_sign=0.0, steps=1000)
    assert np.max(np.abs(exact)) < 1e-10 < 1e-8 < np.max(np.abs(pushed))


# --- beyond the linear model -------------------------------------------------------------


def test_zero_preload_contact_separates():
    """Two pointed fingers squeeze along x; a third pushes up with no preload.

    Kicked up, the object leaves the third finger and never comes back: the
    engine's contact opens and its force is 0. A two-sided spring (the force
    model) pulls it back instead.
    """
    grasp = Grasp([Contact((-20.0, 0.0), (1.0, 0.0), INF, 0.0, 30.0, 3.0),
                   Contact((20.0, 0.0), (-1.0, 0.0), INF, 0.0, 30.0, 3.0),
                   Contact((0.0, -15.0), (0.0, 1.0), INF, 0.0, 30.0, 0.0)])
    engine = CollisionModel(grasp, collision=LARGE_MOTION)
    run = engine.run((0.0, 1e-3, 0.0), 20.0, every=10)
    assert np.all(run.force[5:, 2] == 0.0)
    assert run.gap[-1, 2] > 0.015 and np.all(np.diff(run.gap[5:, 2]) > 0)
    assert np.allclose(run.force[1:, :2], 3.0, rtol=1e-6)
    settings = dataclasses.replace(SimulationSettings(), kick=1e-3, kick_direction=(0.0, 1.0, 0.0),
                                   growth_limit=1.0)
    _, pose = ForceModel(grasp, settings).poses(2000)
    assert np.max(np.abs(pose[:, 1])) < 1e-3 and np.min(pose[:, 1]) < -1e-4  # comes back


def test_fig6_flat_pinch_opens_where_the_force_model_pulls():
    """Flat fingers on two corners: the contacts open near 0.1 rad and the object turns on.

    The force model's two-sided springs pull beyond that angle, so its
    rotation turns back before 0.15 rad.
    """
    grasp = paper.fig6_grasp("f")
    engine = CollisionModel(grasp, collision=dataclasses.replace(LARGE_MOTION, finger_length=10.0))
    run = engine.run((0.0, 0.0, 1e-3), 15.0, every=5)
    opened = np.argmax(run.force[1:, 0] == 0.0) + 1
    a, stretch = 20.0, 3.0 / 30.0  # half-width and F_n0 / k_n [mm]
    assert abs(run.pose[opened, 2] - math.acos(1.0 - stretch / a)) < 0.01
    assert run.pose[-1, 2] > 0.3
    settings = dataclasses.replace(SimulationSettings(), kick=1e-3, kick_direction=(0.0, 0.0, 1.0),
                                   growth_limit=1e9)
    _, pose = ForceModel(grasp, settings).poses(1500)
    assert 0.1 < np.max(np.abs(pose[:, 2])) < 0.15 and abs(pose[-1, 2]) < 0.1


def test_basin_grows_with_the_distance_from_r_star():
    r_star = 60.0 + 4 * EPSILON
    sizes = [basin_of_attraction(fig1_collision_model("ffp", distance=r_star + d,
                                                      collision=LARGE_MOTION),
                                 low=1e-4, high=0.3, rtol=0.1).size for d in (0.3, 3.0)]
    assert 0.005 < sizes[0] < sizes[1] < 0.1


def test_just_below_r_star_the_object_wobbles_but_stays():
    """Linearly unstable, yet the grasp holds the object: it tips a little either way.

    Further below, the tip reaches the angle at which a flat finger unloads,
    and the object is lost.
    """
    r_star = 60.0 + 4 * EPSILON
    near = fig1_collision_model("ffp", distance=r_star - 0.1, collision=LARGE_MOTION)
    far = fig1_collision_model("ffp", distance=r_star - 0.4, collision=LARGE_MOTION)
    assert near.held((0.0, 0.0, 1e-5), duration=150.0)
    assert not far.held((0.0, 0.0, 1e-5), duration=150.0)


# --- the command line --------------------------------------------------------------------


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "graspnb", *args], capture_output=True,
                          text=True, timeout=300)


def test_cli_threshold_collision_json():
    out = run_cli("threshold", "ffp", "--method", "collision", "--tip-radius", "0.05",
                  "--bracket", "50", "70", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["method"] == "collision" and data["tip_radius"] == 0.05
    assert data["spring_in"] == "finger" and data["steps"] > 0 and data["seconds"] > 0
    assert data["relation"] == ">"
    assert data["r_star"] == pytest.approx(60.0 + 4 * EPSILON - 0.05, abs=1e-6)


@pytest.mark.parametrize("args, status, message", [
    (("--method", "collision", "--k", "inf", "inf", "inf"), 1, "N/A"),
    (("--tip-radius", "0.1"), 2, "--method collision only"),
    (("--method", "collision", "--tip-radius", "-1"), 2, "tip radius"),
    (("--method", "collision", "--spring-in", "object"), 2, "springs in the"),
])
def test_cli_threshold_collision_errors(args, status, message):
    out = run_cli("threshold", "ffp", *args)
    assert out.returncode == status and message in out.stderr


# --- bad input ---------------------------------------------------------------------------


@pytest.mark.parametrize("make, match", [
    (lambda: CollisionSettings(overlap=0.0), "overlap"),
    (lambda: CollisionSettings(collision_bias=1.0), "collision_bias"),
    (lambda: CollisionSettings(vertex_half_angle=2.0), "vertex_half_angle"),
    (lambda: CollisionSettings(iterations=0), "iterations"),
    (lambda: fig1_collision_model("ffp", tip_radius=-1.0), "tip_radius"),
    (lambda: CollisionModel(paper.fig1_grasp("ffp"), settings=None), "settings"),
    (lambda: CollisionModel(paper.fig1_grasp("ffp"), collision=None), "collision"),
    (lambda: CollisionModel(paper.fig1_grasp("ffp"), object_parts="box"), "object_parts"),
    (lambda: ObjectPart([[0.0, 0.0, 1.0]]), "vertices"),
    (lambda: ObjectPart([[0.0, 0.0]], radius=-1.0), "radius"),
    (lambda: fig1_collision_model("ffp").run((0.0, 1.0), 1.0), "velocity"),
    (lambda: fig1_collision_model("ffp").run((0.0, 0.0, 0.0), 1.0, damping=2.0), "damping"),
    (lambda: basin_of_attraction(fig1_collision_model("ffp"), low=1.0, high=0.5), "high"),
    (lambda: basin_of_attraction("model"), "CollisionModel"),
])
def test_bad_input(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_concave_surfaces_are_refused():
    contacts = list(paper.fig1_grasp("ffp").contacts)
    contacts[2] = dataclasses.replace(contacts[2], finger_curvature=0.5, object_curvature=-0.1)
    with pytest.raises(ValueError, match="convex"):
        CollisionModel(Grasp(contacts))


def test_object_that_touches_a_finger_elsewhere_is_refused():
    """An object that also touches finger 1 away from its corner is caught by pymunk's query."""
    grasp = paper.fig1_grasp("ffp", distance=60.0)
    p1, n1 = grasp.contacts[0].position, grasp.contacts[0].direction
    s3 = math.sqrt(3.0)
    body = ObjectPart([(-15 * s3, -15.0), (15 * s3, -15.0), (10.0, 60.0), (-10.0, 60.0)])
    CollisionModel(grasp, object_parts=[body])  # the convex object of Fig. 1: fine
    along = np.array([n1[1], -n1[0]])  # finger 1's flat face runs along this
    stray = ObjectPart(p1 + 2.0 * along + 0.2 * np.array([[1, 1], [-1, 1], [-1, -1], [1, -1.0]]))
    with pytest.raises(ValueError, match=r"finger 1 \(from 1\) touches the object"):
        CollisionModel(grasp, object_parts=[body, stray])


def test_scene_drawing_has_every_shape():
    import matplotlib.pyplot as plt

    from graspnb import plotting

    model = fig1_collision_model("ppp", distance=-80.0, tip_radius=1.0)
    ax = plotting.plot_collision_scene(model)
    assert len(ax.patches) == len(model.object_parts) + len(model.fingers)
    plt.close(ax.figure)


def test_a_tip_too_large_to_fit_names_its_option():
    """Found: the clearance error counted contacts from 0 and did not name --tip-radius."""
    from conftest import run_cli

    out = run_cli("threshold", "ffp", "--method", "collision", "--tip-radius", "40")
    assert out.returncode == 2 and "--tip-radius" in out.stderr
    assert "contact 0" not in out.stderr and "finger 0" not in out.stderr
