"""The sticking force model in pymunk (graspnb.dynamics.sticking) against the model."""


import math

import numpy as np
import pytest

from graspnb import Contact, Grasp
from graspnb.dynamics.sticking import StickingForceModel, sticking_contact_force
from graspnb.dynamics.threshold import simulated_threshold
from graspnb.model import friction
from graspnb.studies import box, survey

#: Simulations and subprocesses: `make quick` leaves these out, `make test` runs them.
pytestmark = pytest.mark.slow


def _hessian_of_simulated_force(grasp, tangential, h=1e-6):
    """-dQ/dq of the pymunk model's force at rest, by central differences."""
    def Q(q):
        return np.sum([sticking_contact_force(c, kt, q)
                       for c, kt in zip(grasp.contacts, tangential, strict=True)], axis=0)

    K = np.zeros((3, 3))
    for j in range(3):
        e = np.eye(3)[j] * h
        K[:, j] = -(Q(e) - Q(-e)) / (2 * h)
    return K, Q(np.zeros(3))




@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("round_tips", [False, True])
def test_stiffness_is_the_jacobian_of_the_simulated_force(seed, round_tips):
    """Two routes: Eq. 6 with the sticking K_i, and the pymunk model's force (world
    coordinates, rolling written from the geometry) differentiated at rest."""
    s = survey.sample_grasps("mixed", 3 + seed % 2, 3, seed=seed, distribution="central")
    g = s.grasps
    if round_tips:  # round tips on faces, rounded vertices under flat fingers
        g = g.replace(finger_curvature=np.where(s.pointed, 1 / 15, 0.0),
                      object_curvature=np.where(s.pointed, 0.0, 1 / 4))
    K_i = np.sum(friction.sticking_stiffness_parts(g.finger_curvature, g.object_curvature,
                                            g.stiffness, s.tangential_stiffness, np.inf,
                                            g.preload), axis=0)
    T = g.transformations()
    K_tot = np.einsum("mnji,mnjk,mnkl->mil", T, K_i, T)
    for i in range(len(g)):
        K_sim, rest = _hessian_of_simulated_force(g.grasp(i), s.tangential_stiffness[i])
        assert np.max(np.abs(rest)) < 1e-12 * np.sum(g.preload[i])
        np.testing.assert_allclose(K_sim, K_tot[i], rtol=0, atol=1e-8 * np.abs(K_tot[i]).max())



# --- the dynamic check ------------------------------------------------------------------

def test_simulated_box_threshold():
    """r* of the pymunk model (tips rolling on the faces) against R* = w - k_t w^2 / F_n0."""
    found = simulated_threshold(lambda radius: StickingForceModel(box.box_grasp(radius),
                                                                  0.1), bracket=(1.0, 19.0))
    assert found.relation == ">"
    assert found.r_star == pytest.approx(20 - 0.1 * 400 / 3, abs=max(1e-6, found.uncertainty))


def test_sticking_model_rejects_bad_input():
    g = box.box_grasp(5.0)
    with pytest.raises(ValueError, match="tangential"):
        StickingForceModel(g, -1.0)
    with pytest.raises(ValueError, match="Grasp"):
        StickingForceModel(g.as_array(), 1.0)
    concave = Grasp([Contact((-1, 0), (1, 0), -0.05, 0.1, 30.0, 1.0),
                     Contact((1, 0), (-1, 0), math.inf, 0.0, 30.0, 1.0)])
    with pytest.raises(ValueError, match="convex"):
        StickingForceModel(concave, 1.0)

