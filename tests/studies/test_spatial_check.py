"""The side-by-side of MuJoCo and the model: the model's half, against plain linear algebra."""

import numpy as np
import pytest

from graspnb.dynamics.spatial import SpatialSettings
from graspnb.model.search import NoSingleChange
from graspnb.studies import ellipsoids, spatial_check


def pair_grasp(r, semi=(20.0, 15.0, 12.0)):
    semi = np.asarray(semi)
    points, _ = ellipsoids.axis_grasp(semi)
    tips = np.array([r, r, 50.0, 50.0, 50.0, 50.0])
    return ellipsoids.ellipsoid_grasp(semi[None], np.eye(3)[None], np.zeros((1, 3)),
                                      points[None], tips[None], np.full((1, 6), 20.0),
                                      np.array([[1.0, 1.0, 1.5, 1.5, 1.5, 1.5]]))


def bisect(make, lo, hi):
    sign = np.sign(np.linalg.eigvalsh(make(lo).stiffness_matrices()[0])[0])
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if np.sign(np.linalg.eigvalsh(make(mid).stiffness_matrices()[0])[0]) == sign:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def test_the_model_threshold_is_where_the_smallest_eigenvalue_changes_sign():
    found = spatial_check.model_threshold(pair_grasp, (0.5, 49.0))
    assert abs(found.value - bisect(pair_grasp, 0.5, 49.0)) < 1e-9
    assert found.stable_above


def test_a_range_without_one_change_is_refused():
    with pytest.raises(NoSingleChange):
        spatial_check.model_threshold(pair_grasp, (10.0, 40.0))


def test_the_mass_matrix_is_the_kinetic_energy_of_the_moving_parts():
    """Kinetic energy of a velocity (v, w) about O: the object's plus each slider's."""
    s = SpatialSettings(object_mass=2.0, object_inertia=(50.0, 60.0, 70.0, 3.0, -2.0, 1.0),
                        centre_of_mass=(0.5, -0.4, 0.3), slider_mass=0.25)
    grasp = pair_grasp(12.0)
    M = spatial_check.mass_matrix(grasp, s)
    rng = np.random.default_rng(3)
    inertia = np.array([[50.0, 3.0, -2.0], [3.0, 60.0, 1.0], [-2.0, 1.0, 70.0]])
    for _ in range(5):
        q = rng.normal(size=6)
        v, w = q[:3], q[3:]
        centre = v + np.cross(w, s.centre_of_mass)
        energy = s.object_mass * centre @ centre + w @ inertia @ w
        for p, n in zip(grasp.position[0], grasp.direction[0], strict=True):
            energy += s.slider_mass * (n @ (v + np.cross(w, p))) ** 2
        np.testing.assert_allclose(q @ M @ q, energy, rtol=1e-12)


def test_the_generalised_eigenvalue_scales_with_the_inertia():
    grasp = pair_grasp(12.0)
    s = SpatialSettings()
    heavy = SpatialSettings(object_mass=2.0, object_inertia=(200.0, 240.0, 280.0),
                            slider_mass=0.2)
    np.testing.assert_allclose(spatial_check.model_eigenvalue(grasp, heavy),
                               spatial_check.model_eigenvalue(grasp, s) / 2, rtol=1e-12)


@pytest.mark.slow
def test_each_family_has_one_model_threshold_inside_its_scan():
    """The model side of the families: one change, of the stated relation, inside the
    scan's range (from the geometry alone)."""
    for name, family in spatial_check.families().items():
        found = spatial_check.model_threshold(lambda r, f=family: f.make(r)[0],
                                              family.model_bracket)
        assert found.stable_above == (family.relation == ">"), name
        assert family.grid[0] < found.value < family.grid[-1], name


def test_the_turned_families_are_balanced_off_the_axes_and_repeatable():
    make = spatial_check.antipodal_grasp_family(21)
    grasp, shape = make(9.0)
    again, _ = spatial_check.antipodal_grasp_family(21)(9.0)
    np.testing.assert_array_equal(grasp.position, again.position)
    assert grasp.in_equilibrium()[0]
    # Normals that miss the centre: the springs enter r*.
    miss = np.linalg.norm(np.cross(grasp.position[0], grasp.direction[0]), axis=1)
    assert miss.min() > 0.5
    assert not np.allclose(shape.rotation, np.eye(3))
    equal = grasp.replace(stiffness=np.full((1, 6), 20.0))
    assert abs(np.linalg.eigvalsh(equal.stiffness_matrices()[0])[0]
               - np.linalg.eigvalsh(grasp.stiffness_matrices()[0])[0]) > 1e-3
