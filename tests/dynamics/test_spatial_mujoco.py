"""The MuJoCo check of spatial grasps against the model's K_tot (the comparison lives here)."""

import dataclasses

import numpy as np
import pytest

from graspnb.dynamics.base import RunTooLong, StepTooLarge
from graspnb.dynamics.spatial import (
    Box,
    Ellipsoid,
    SpatialModel,
    SpatialSettings,
    scene_xml,
)
from graspnb.dynamics.threshold import resolved_threshold, simulated_threshold
from graspnb.studies import ellipsoids
from graspnb.studies.spatial_check import mass_matrix, model_eigenvalue

SEMI = (20.0, 15.0, 12.0)
PRELOAD = (1.0, 1.0, 1.5, 1.5, 1.5, 1.5)
SETTINGS = SpatialSettings()


def axis_grasp(r, semi=SEMI, others=50.0, k=20.0, preload=PRELOAD):
    """Six sphere tips at the axis ends; the pair on the long axis has radius r [mm]."""
    semi = np.asarray(semi, dtype=float)
    points, _ = ellipsoids.axis_grasp(semi)
    radii = np.array([r, r] + [others] * 4)
    grasp = ellipsoids.ellipsoid_grasp(semi[None], np.eye(3)[None], np.zeros((1, 3)),
                                       points[None], radii[None], np.full((1, 6), k),
                                       np.asarray(preload, dtype=float)[None])
    return grasp, Ellipsoid(tuple(semi))


def pair_grasp(r, semi=SEMI, pair=0, others=50.0, k=20.0, preload=PRELOAD):
    """Six sphere tips at the axis ends; the pair on axis ``pair`` has radius r [mm]."""
    semi = np.asarray(semi, dtype=float)
    points, _ = ellipsoids.axis_grasp(semi)
    radii = np.full(6, others)
    radii[2 * pair:2 * pair + 2] = r
    grasp = ellipsoids.ellipsoid_grasp(semi[None], np.eye(3)[None], np.zeros((1, 3)),
                                       points[None], radii[None], np.full((1, 6), k),
                                       np.asarray(preload, dtype=float)[None])
    return grasp, Ellipsoid(tuple(semi))


def model_threshold(make, lo, hi):
    """Bisection on the sign of K_tot's smallest eigenvalue."""
    f_lo = np.linalg.eigvalsh(make(lo)[0].stiffness_matrices()[0])[0]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        f = np.linalg.eigvalsh(make(mid)[0].stiffness_matrices()[0])[0]
        if np.sign(f) == np.sign(f_lo):
            lo, f_lo = mid, f
        else:
            hi = mid
    return 0.5 * (lo + hi)


def test_rest_pose_is_an_equilibrium():
    """The soft contacts carry the preloads at a rest pose a softness away from the model's."""
    model = SpatialModel(*axis_grasp(12.0))
    qpos, residual = model.equilibrium()
    assert residual < 1e-8  # N, N mm
    assert np.abs(qpos[:3]).max() < 1e-9  # mm: the object stays where the model has it
    # Each slider moved in by the contacts' penetration, about (1 - d) a0 / (d k) = 1e-4 mm.
    assert np.all(np.abs(qpos[7:]) < 1e-3)
    drift = np.abs(model.record(0.0)).max()
    assert drift < 1e-6  # mm over 160 ms, unkicked


@pytest.mark.slow
@pytest.mark.parametrize("changes, tolerance", [
    ({}, 2e-3),
    ({"object_mass": 5.0}, 2e-3),
    ({"slider_mass": 0.3}, 2e-3),
    ({"object_inertia": (300.0, 200.0, 500.0)}, 1e-2),
    ({"centre_of_mass": (0.0, 0.0, 0.5)}, 1e-2),
])
def test_identified_eigenvalue_is_the_generalised_eigenvalue(changes, tolerance):
    """lambda from the simulated pose alone against K_tot v = lambda M v (measured 4e-4-6e-3)."""
    s = dataclasses.replace(SETTINGS, **changes)
    grasp, shape = axis_grasp(12.0)
    found = SpatialModel(grasp, shape, s).slow_mode_estimate()
    expected = model_eigenvalue(grasp, s)
    assert not found.grew
    assert abs(found.eigenvalue / expected - 1.0) < tolerance


def test_the_sign_of_the_slow_mode_follows_the_model():
    grasp, shape = axis_grasp(5.0)
    assert model_eigenvalue(grasp, SETTINGS) < 0
    assert SpatialModel(grasp, shape).slow_mode_estimate().eigenvalue < 0


def mujoco_threshold(make, bracket, settings=SETTINGS, relation=">"):
    found = resolved_threshold(lambda r: SpatialModel(*make(r), settings), bracket,
                               SpatialModel(*make(bracket[0]), settings).resolution)
    assert found.relation == relation
    return found


# r* of the long-axis pair's tip radius [mm]: measured within 5e-6 of the model's
# (7.683748 vs 7.683721 for the first, from the line between the last bracket's ends);
# with MuJoCo's native collider it was -0.95 % and moved with the masses (its contact
# normal is off by ~1e-8 whatever the pose).
GRASPS = {
    "long pair of (20, 15, 12)": (lambda r: pair_grasp(r), (7.0, 8.0)),
    "long pair of (25, 12, 10)": (lambda r: pair_grasp(r, (25.0, 12.0, 10.0)), (16.0, 17.6)),
    "long pair of (18, 14, 11)": (lambda r: pair_grasp(r, (18.0, 14.0, 11.0)), None),
    "long pair of (22, 16, 10)": (lambda r: pair_grasp(r, (22.0, 16.0, 10.0)), None),
    "long pair, others 80 mm": (lambda r: pair_grasp(r, others=80.0), None),
}
LONG_RECORDS = dataclasses.replace(SETTINGS, steps=16000)
#: Thresholds of other kinds: (make, model bisection bracket, placement factors around the
#: model's r* (only to place the bracket), settings, relation). Measured errors in the
#: report of the test's print; the line between the last bracket's ends was off by up to
#: 9e-5 for the middle and short pairs (lambda(r) curved), the parabola by ~1e-6.
OTHER_KINDS = {
    # The middle and short axes' pairs: their radius, the long pair at 50 mm.
    "middle pair's radius": (lambda r: pair_grasp(r, pair=1), (0.5, 49.0), (0.92, 1.04),
                             SETTINGS, ">"),
    "short pair's radius": (lambda r: pair_grasp(r, pair=2), (0.5, 49.0), (0.92, 1.04),
                            SETTINGS, ">"),
    # Unequal preloads: the long pair's 0.7 N against 1 N. A rotation at 0.004 1/ms^2 lies
    # next to the slow one: 160 ms records took it for the slow mode at 9.29 mm, 320 ms
    # records (resolution 2.5e-5) separate them.
    "long pair's radius, preloads 0.7 and 1 N": (
        lambda r: pair_grasp(r, preload=(0.7, 0.7, 1.0, 1.0, 1.0, 1.0)), (0.5, 49.0),
        (0.92, 1.04), LONG_RECORDS, ">"),
    # The long semi-axis a [mm] with the long pair's tips at 8 mm: stable for a < a*. Below
    # a* - 0.25 mm another rotation (0.0059 1/ms^2) is the slowest: a narrow bracket, and
    # long records (with the default ones a change of 1e-14 mm in a* made the fit take
    # the other mode at one point).
    "long semi-axis, tips 8 mm": (lambda a: pair_grasp(8.0, (a, 15.0, 12.0)), (16.0, 30.0),
                                  (0.99, 1.01), LONG_RECORDS, "<"),
}


def _bracket(make, bracket):
    if bracket is not None:
        return bracket
    r = model_threshold(make, 0.5, 49.0)  # only to place a bracket around it
    return (0.92 * r, 1.04 * r)


@pytest.mark.slow
@pytest.mark.parametrize("name", list(GRASPS))
def test_threshold_of_a_pair_tip_radius(name):
    make, bracket = GRASPS[name]
    expected = model_threshold(make, 0.5, 49.0)
    found = mujoco_threshold(make, _bracket(make, bracket))
    print(f"{name}: MuJoCo {found.r_star:.7f} model {expected:.7f} mm, "
          f"{found.r_star / expected - 1:+.2e}, {found.seconds:.1f} s")
    assert abs(found.r_star / expected - 1.0) < 1e-4
    assert found.uncertainty < 1e-3 * expected


@pytest.mark.slow
@pytest.mark.parametrize("name", list(OTHER_KINDS))
def test_threshold_of_other_kinds(name):
    """Other pairs, unequal preloads, a semi-axis: MuJoCo's r* against the model's."""
    make, model_bracket, (lo, hi), settings, relation = OTHER_KINDS[name]
    expected = model_threshold(make, *model_bracket)
    found = mujoco_threshold(make, (lo * expected, hi * expected), settings, relation)
    print(f"{name}: MuJoCo {found.r_star:.7f} model {expected:.7f} mm, "
          f"{found.r_star / expected - 1:+.2e} (+- {found.uncertainty:.1e} mm), "
          f"{found.seconds:.1f} s")
    assert abs(found.r_star / expected - 1.0) < 2e-5
    assert found.uncertainty < 1e-3 * expected


@pytest.mark.slow
@pytest.mark.parametrize("changes", [
    {"object_mass": 5.0, "object_inertia": (300.0, 200.0, 500.0)},
    {"object_mass": 0.5, "object_inertia": (60.0, 90.0, 40.0, 5.0, -3.0, 2.0)},
    {"centre_of_mass": (0.5, -0.3, 0.4)},
    {"time_step": 0.01, "steps": 16000, "decimation": 50},
])
def test_threshold_does_not_depend_on_masses_or_step(changes):
    """The threshold is static: the masses, centre of mass and step must not move it."""
    expected = model_threshold(pair_grasp, 2.0, 20.0)
    found = mujoco_threshold(pair_grasp, (7.0, 8.0), dataclasses.replace(SETTINGS, **changes))
    print(f"{changes}: MuJoCo {found.r_star:.6f} model {expected:.6f} mm, "
          f"{found.r_star / expected - 1:+.2e}")
    assert abs(found.r_star / expected - 1.0) < 1e-4


def test_scene_has_a_body_per_sprung_finger_and_a_fixed_rigid_one():
    grasp, shape = axis_grasp(12.0)
    stiffness = np.array(grasp.stiffness)
    stiffness[0, 0] = np.inf
    xml = scene_xml(grasp.replace(stiffness=stiffness), shape)
    assert 'name="slide0"' not in xml and 'name="slide1"' in xml
    assert xml.count('type="slide"') == 5
    assert 'condim="1"' in xml


def test_box_object_scene_compiles():
    grasp, _ = axis_grasp(12.0)
    model = SpatialModel(grasp, Box((20.0, 15.0, 12.0)))
    assert model.model.ngeom == 7


@pytest.mark.parametrize("make, match", [
    (lambda g, sh: SpatialModel(g, "sphere"), "shape must be an Ellipsoid or a Box"),
    (lambda g, sh: SpatialModel(g, sh, "fast"), "settings must be a SpatialSettings"),
    (lambda g, sh: SpatialModel(g.replace(finger_radii=np.broadcast_to([5.0, 6.0], (1, 6, 2))),
                                sh), "two equal radii"),
    (lambda g, sh: SpatialModel(g.replace(stiffness=0.0), sh), "stiffness must be > 0"),
    (lambda g, sh: Ellipsoid((1.0, -2.0, 3.0)), "semi_axes"),
    (lambda g, sh: Ellipsoid((1.0, 2.0, 3.0), rotation=2 * np.eye(3)), "rotation"),
    (lambda g, sh: SpatialSettings(impedance=1.0), "impedance"),
    (lambda g, sh: SpatialSettings(coordinates=("x", "q")), "coordinates"),
    (lambda g, sh: SpatialSettings(integrator="Verlet"), "integrator"),
    (lambda g, sh: SpatialSettings(object_inertia=(1.0, 2.0)), "object_inertia"),
    (lambda g, sh: SpatialSettings(margin_fraction=1.0), "margin_fraction"),
    (lambda g, sh: SpatialSettings(steps=10), "steps"),
])
def test_bad_input(make, match):
    grasp, shape = axis_grasp(12.0)
    with pytest.raises(ValueError, match=match):
        make(grasp, shape)


def test_step_too_large_and_run_too_long_are_refused_up_front():
    grasp, shape = axis_grasp(12.0)
    with pytest.raises(StepTooLarge, match="use time_step <"):
        SpatialModel(grasp, shape, SpatialSettings(time_step=0.1))
    with pytest.raises(RunTooLong, match="max_steps"):
        SpatialModel(grasp, shape, SpatialSettings(steps=10_000, max_steps=1e4))
    with pytest.raises(RunTooLong, match="about"):
        simulated_threshold(lambda r: SpatialModel(*axis_grasp(r)), bracket=(6.0, 10.0),
                            max_steps=1e5)
    with pytest.raises(RunTooLong, match="about"):
        resolved_threshold(lambda r: SpatialModel(*axis_grasp(r)), (7.0, 8.0), 1e-4,
                           max_steps=1e5)


def _closest_on_ellipsoid(c, semi, R):
    """The exact closest point [mm] of an ellipsoid about 0 (axes R's columns) to c."""
    cb, a2, t = R.T @ c, np.asarray(semi) ** 2, 0.0
    for _ in range(100):  # Newton on the Lagrange multiplier t
        x = cb * a2 / (a2 + t)
        t -= (np.sum(x ** 2 / a2) - 1.0) / np.sum(-2.0 * cb ** 2 * a2 / (a2 + t) ** 3)
    return R @ (cb * a2 / (a2 + t))


@pytest.mark.parametrize("native, limit", [(False, 1e-10), (True, 1e-6)])
def test_contact_normals_after_a_small_rotation(native, limit):
    """libccd's normal is exact to ~1e-11 after 2e-5 rad; the native one is off by ~1e-8."""
    import mujoco
    grasp, shape = axis_grasp(12.0)
    model = SpatialModel(grasp, shape, dataclasses.replace(SETTINGS, native_ccd=native))
    m, data = model.model, mujoco.MjData(model.model)
    qpos = model.equilibrium()[0].copy()
    mujoco.mj_integratePos(m, qpos, np.r_[0, 0, 0, 1e-5, 2e-5, -1e-5, np.zeros(m.nv - 6)], 1.0)
    data.qpos[:] = qpos
    mujoco.mj_forward(m, data)
    R = data.xmat[1].reshape(3, 3)
    errors = []
    for c in data.contact[:data.ncon]:
        tip = c.geom[1] if c.geom[0] == 0 else c.geom[0]
        centre = data.geom_xpos[tip]
        exact = centre - _closest_on_ellipsoid(centre - data.xpos[1], shape.semi_axes, R)
        exact /= np.linalg.norm(exact)
        errors.append(min(np.linalg.norm(c.frame[:3] - exact), np.linalg.norm(c.frame[:3] + exact)))
    assert data.ncon == 6
    if native:
        assert max(errors) > 1e-10  # documents why libccd is used: fails if native improves
    else:
        assert max(errors) < limit


def sphere_grasp(radius=25.0, tip=5.0, k=30.0, preload=3.0):
    """Six sphere tips of radius ``tip`` at the axis ends of a sphere [mm]."""
    R = np.full(3, radius)
    points, _ = ellipsoids.axis_grasp(R)
    grasp = ellipsoids.ellipsoid_grasp(R[None], np.eye(3)[None], np.zeros((1, 3)), points[None],
                                       np.full((1, 6), tip), np.full((1, 6), k),
                                       np.full((1, 6), preload))
    return grasp, Ellipsoid(tuple(R))


@pytest.mark.parametrize("axis", range(6))
def test_sphere_rotations_are_neutral_and_translations_held(axis):
    """A sphere's three rotations: |lambda| far below the resolution; translations ~ K/M.

    Each motion kicked alone; the model (49.67 1/ms^2 for the translations) only to
    compare. Measured: rotations |lambda| ~ 1e-15, translations 49.71 from the zero
    crossings. Translations turn by 3.5 rad per 25-step block, past the fit's Nyquist
    limit (it gave an alias, 29.1): they are fitted at 5 steps a block.
    """
    grasp, shape = sphere_grasp()
    direction = np.eye(6)[axis]
    s = dataclasses.replace(SETTINGS, kick_direction=tuple(direction),
                            decimation=25 if axis >= 3 else 5)
    model = SpatialModel(grasp, shape, s)
    found = model.slow_mode_estimate()
    assert not found.grew
    if axis >= 3:
        assert abs(found.eigenvalue) < 1e-3 * model.resolution
    else:
        M = mass_matrix(grasp, s)
        expected = grasp.stiffness_matrices()[0][axis, axis] / M[axis, axis]
        assert found.eigenvalue > 1e4 * model.resolution
        assert abs(found.eigenvalue / expected - 1.0) < 3e-3
