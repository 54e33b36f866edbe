"""The MuJoCo check of spatial grasps against the model's K_tot (the comparison lives here).

Every threshold is found blind (``scanned_threshold`` over a range from the geometry, or
``resolved_threshold`` in the bracket such a scan found); the model's r* is computed only
afterwards, to compare.
"""

import dataclasses

import mujoco
import numpy as np
import pytest

from graspnb.dynamics.base import RecordTooShort, RunTooLong, StepTooLarge
from graspnb.dynamics.spatial import (
    Box,
    Ellipsoid,
    SpatialModel,
    SpatialSettings,
    scene_xml,
)
from graspnb.dynamics.threshold import resolved_threshold, scanned_threshold, simulated_threshold
from graspnb.studies import ellipsoids, spatial_check
from graspnb.studies.spatial_check import (
    UNEQUAL_SPRINGS,
    antipodal_grasp_family,
    axis_pair_grasp,
    compare_threshold,
    mass_matrix,
    model_eigenvalue,
)

SEMI = (20.0, 15.0, 12.0)
PRELOAD = (1.0, 1.0, 1.5, 1.5, 1.5, 1.5)
SETTINGS = SpatialSettings()
FAMILIES = spatial_check.families()


def axis_grasp(r, semi=SEMI, others=50.0, k=20.0, preload=PRELOAD):
    """Six sphere tips at the axis ends; the pair on the long axis has radius r [mm]."""
    return axis_pair_grasp(r, semi, 0, others, k, preload)


def test_rest_pose_is_an_equilibrium():
    """Compensated, the scene rests at qpos 0: the object where the model has it."""
    model = SpatialModel(*axis_grasp(12.0))
    qpos, residual = model.equilibrium()
    assert residual < 1e-10  # N, N mm
    assert np.abs(qpos[:3]).max() < 1e-12 and np.abs(qpos[7:]).max() < 1e-12  # mm
    drift = np.abs(model.record(0.0)).max()
    assert drift < 1e-7  # mm over 160 ms, unkicked


def _rest_forces(model):
    data = mujoco.MjData(model.model)
    data.qpos[:] = model.equilibrium()[0]
    mujoco.mj_forward(model.model, data)
    return data


def test_the_contact_is_a_spring_in_series_and_is_compensated():
    """K_c = k_c / ((1 - d)(object's + slider's invweight0)), read from MuJoCo's rows; the
    finger spring is k_f = 1/(1/k_n - 1/K_c), and at rest every contact carries F_n0."""
    grasp, shape = axis_grasp(12.0, k=np.array(UNEQUAL_SPRINGS))
    model = SpatialModel(grasp, shape)
    m, s = model.model, SETTINGS
    weights = m.body_invweight0[1, 0] + m.body_invweight0[2:, 0]  # object + each slider
    np.testing.assert_allclose(model.contact_stiffness, s.contact_stiffness / (
        (1.0 - s.impedance) * weights), rtol=1e-12)
    np.testing.assert_allclose(weights, 1.0 / s.object_mass + 1.0 / (3.0 * s.slider_mass))
    k_f = m.jnt_stiffness[1:]
    np.testing.assert_allclose(1.0 / k_f + 1.0 / model.contact_stiffness,
                               1.0 / grasp.stiffness[0], rtol=1e-12)
    data = _rest_forces(model)
    np.testing.assert_allclose(data.efc_force, grasp.preload[0], rtol=1e-10)
    # The bare springs (the scene before): every preload falls by about k_n / K_c, unequally.
    bare = SpatialModel(grasp, shape, dataclasses.replace(SETTINGS, compensate=False))
    deficit = 1.0 - _rest_forces(bare).efc_force / grasp.preload[0]
    ratio = grasp.stiffness[0] / model.contact_stiffness
    assert np.all((deficit > 0.5 * ratio.min()) & (deficit < 1.5 * ratio.max()))


def test_a_spring_too_stiff_for_its_contact_is_refused():
    grasp, shape = axis_grasp(12.0, k=3e4)
    with pytest.raises(ValueError, match="too stiff for the contact's own stiffness"):
        SpatialModel(grasp, shape, dataclasses.replace(SETTINGS, contact_stiffness=500.0))


def _contact_errors(model, grasp):
    """Each contact's penetration and normal at rest against the design's [mm, 1]."""
    data = _rest_forces(model)
    names = [[mujoco.mj_id2name(model.model, mujoco.mjtObj.mjOBJ_GEOM, int(g))
              for g in c.geom] for c in data.contact[:data.ncon]]
    depth, normal = [], []
    for c, pair, row in zip(data.contact[:data.ncon], names, range(data.ncon), strict=True):
        i = int(next(n for n in pair if n.startswith("tip"))[3:])
        depth.append(abs(data.efc_pos[row] - data.efc_margin[row]
                         + grasp.preload[0, i] / model.contact_stiffness[i]))
        n = grasp.direction[0, i]
        normal.append(np.linalg.norm(c.frame[:3] * np.sign(c.frame[:3] @ n) - n))
    return max(depth), max(normal)


def test_patches_make_the_collider_exact_off_the_axes():
    """libccd measures the penetration along the line between the geoms' centres: off the
    ellipsoid's axes that line is not the normal, and its depth is off by ~5 % of the rest
    penetration (the normal by 1e-7); on each contact's osculating patch it is exact."""
    grasp, shape = antipodal_grasp_family(21)(9.0)
    depth, normal = _contact_errors(SpatialModel(grasp, shape), grasp)
    assert depth < 1e-12 and normal < 1e-12
    whole = SpatialModel(grasp, shape, dataclasses.replace(SETTINGS, patches=False))
    depth, normal = _contact_errors(whole, grasp)
    assert depth > 1e-3 * float(np.min(grasp.preload[0] / whole.contact_stiffness))
    assert normal > 1e-9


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


@pytest.mark.slow
def test_a_diverging_slow_mode_is_measured_from_its_growing_pole():
    """Just below r*: lambda < 0 as close to the model's as a stable one, and steady.

    From the growing pole and its exact reciprocal (the decaying one fades from the
    record), the record's and its halves' agree within 5e-3 of lambda.
    """
    grasp, shape = axis_grasp(7.62)
    found = SpatialModel(grasp, shape).slow_mode_estimate()
    expected = model_eigenvalue(grasp, SETTINGS)
    assert expected < 0 and not found.grew
    assert abs(found.eigenvalue / expected - 1.0) < 2e-3
    assert found.noise < 5e-3 * abs(expected)


def four_flat_grasp(semi=(40.0, 30.0, 20.0)):
    """Four flat fingers at the ends of the two short axes: nothing resists a slide along a."""
    semi = np.asarray(semi)
    points, _ = ellipsoids.axis_grasp(semi)
    grasp = ellipsoids.ellipsoid_grasp(semi[None], np.eye(3)[None], np.zeros((1, 3)),
                                       points[None, 2:], np.full((1, 4), np.inf),
                                       np.full((1, 4), 30.0), np.full((1, 4), 3.0))
    return grasp, Ellipsoid(tuple(semi))


def test_a_neutral_slide_is_not_taken_for_the_next_mode():
    """The slide's drift gives two real poles about 1 that are no reciprocal pair; the fit
    alone took the next mode (0.163 1/ms^2). It is slower than the records resolve."""
    grasp, shape = four_flat_grasp()
    s = dataclasses.replace(SETTINGS, object_inertia=(5000.0, 4000.0, 3000.0))
    assert abs(model_eigenvalue(grasp, s)) < 1e-12
    model = SpatialModel(grasp, shape, s)
    found = model.slow_mode_estimate()
    assert abs(found.eigenvalue) < model.resolution and 3 * found.noise <= model.resolution


def test_a_slower_motion_outside_the_resolution_is_not_resolved(monkeypatch):
    """The same drift, with records so long that it turns faster than their resolution."""
    import graspnb.dynamics.spatial as spatial

    grasp, shape = four_flat_grasp()
    s = dataclasses.replace(SETTINGS, object_inertia=(5000.0, 4000.0, 3000.0))
    model = SpatialModel(grasp, shape, s)
    monkeypatch.setattr(spatial.SpatialModel, "resolution", property(lambda self: 1e-12))
    with pytest.raises(RecordTooShort, match="slower than the slow mode's pair"):
        model.slow_mode_estimate()


def _simulated(name, settings=None):
    family = FAMILIES[name]
    found = compare_threshold(family.make, family.grid, family.model_bracket,
                              family.settings if settings is None else settings)
    simulated = found.simulated
    print(f"{name}: MuJoCo {simulated.r_star:.7f} (+- {simulated.uncertainty:.1e}) model "
          f"{found.model:.7f} mm, {found.error / found.model:+.2e}, scan bracket "
          f"{simulated.bracket}, {len(simulated.evaluations)} evaluations, "
          f"{simulated.seconds:.1f} s")
    return family, found


def _check_blind(name, family, found):
    assert found.simulated.relation == family.relation, name
    assert abs(found.error) < 1e-5 * found.model, name
    assert found.simulated.uncertainty < 1e-4 * found.model, name


#: The family that test_threshold_does_not_depend_on_masses_or_step finds blind (once).
MASSES = "turned (40, 30, 20), seed 0, unequal springs"


@pytest.mark.slow
@pytest.mark.parametrize("name", [name for name in FAMILIES if name != MASSES])
def test_threshold_found_blind_is_the_models(name):
    """Blind (a scan over the geometry's range, then the closing): within 1e-5 of the model.

    Among them four with unequal springs, three of them off the axes, where the springs
    move r* (the bare springs were off by up to 1 %; benchmarks/RESULTS.md). ``MASSES``,
    the fourth, is found blind in the next test.
    """
    _check_blind(name, *_simulated(name))


def test_the_families_have_unequal_springs_off_the_axes():
    unequal = [name for name, f in FAMILIES.items() if f.unequal_springs]
    assert len(FAMILIES) >= 8 and len(unequal) >= 4
    assert sum("turned" in name for name in unequal) >= 3


@pytest.mark.slow
def test_threshold_does_not_depend_on_masses_or_step():
    """The threshold is static: the masses, centre of mass and step must not move it.

    Found blind as built; with each change, the bracket that scan found is closed again
    (``resolved_threshold``, which refuses a bracket without a change of sign), so that
    the scan's eleven other points are not simulated four times more.
    """
    family, base = _simulated(MASSES)
    _check_blind(MASSES, family, base)
    for changes in ({"object_mass": 5.0, "object_inertia": (300.0, 200.0, 500.0)},
                    {"object_mass": 0.5, "object_inertia": (60.0, 90.0, 40.0, 5.0, -3.0, 2.0)},
                    {"centre_of_mass": (0.5, -0.3, 0.4)},
                    {"time_step": 0.01, "steps": 16000, "decimation": 50}):
        settings = dataclasses.replace(family.settings, **changes)
        low = base.simulated.bracket[0]
        found = resolved_threshold(lambda r, s=settings: SpatialModel(*family.make(r), s),
                                   base.simulated.bracket,
                                   SpatialModel(*family.make(low), settings).resolution, 14)
        print(f"{changes}: MuJoCo {found.r_star:.7f} (+- {found.uncertainty:.1e}), "
              f"{len(found.evaluations)} evaluations, {found.seconds:.1f} s")
        assert found.relation == family.relation, changes
        assert abs(found.r_star - base.model) < 1e-5 * base.model, changes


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
    with pytest.raises(RunTooLong, match="about"):  # the scan counts too
        scanned_threshold(lambda r: SpatialModel(*axis_grasp(r)), np.geomspace(1, 50, 13),
                          max_steps=3e5)


def _closest_on_ellipsoid(c, semi, R):
    """The exact closest point [mm] of an ellipsoid about 0 (axes R's columns) to c."""
    cb, a2, t = R.T @ c, np.asarray(semi) ** 2, 0.0
    for _ in range(100):  # Newton on the Lagrange multiplier t
        x = cb * a2 / (a2 + t)
        t -= (np.sum(x ** 2 / a2) - 1.0) / np.sum(-2.0 * cb ** 2 * a2 / (a2 + t) ** 3)
    return R @ (cb * a2 / (a2 + t))


@pytest.mark.parametrize("native, limit", [(False, 1e-10), (True, 1e-6)])
def test_contact_normals_after_a_small_rotation(native, limit):
    """libccd's normal is exact to ~1e-11 after 2e-5 rad; the native one is off by ~1e-8
    (each against the exact normal of the geom it touches: the patch at the contact)."""
    grasp, shape = axis_grasp(12.0)
    model = SpatialModel(grasp, shape, dataclasses.replace(SETTINGS, native_ccd=native))
    m, data = model.model, mujoco.MjData(model.model)
    qpos = model.equilibrium()[0].copy()
    mujoco.mj_integratePos(m, qpos, np.r_[0, 0, 0, 1e-5, 2e-5, -1e-5, np.zeros(m.nv - 6)], 1.0)
    data.qpos[:] = qpos
    mujoco.mj_forward(m, data)
    errors = []
    for c in data.contact[:data.ncon]:
        patch, tip = sorted(c.geom, key=lambda g: m.geom_bodyid[g])
        centre = data.geom_xpos[tip]
        R = data.geom_xmat[patch].reshape(3, 3)
        exact = centre - data.geom_xpos[patch] - _closest_on_ellipsoid(
            centre - data.geom_xpos[patch], m.geom_size[patch], R)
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
