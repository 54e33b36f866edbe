"""Contacts that stick (graspnb.model.friction): the derivation against typed-in forms, Eq. 5
as a limit, and the numeric parts."""



import numpy as np
import pytest
import sympy as sp

from graspnb import assess_many
from graspnb.model import friction
from graspnb.model.contact import K_A, K_B, TIP_CURVATURES, F_n0, k_n
from graspnb.model.friction import k_r, k_t
from graspnb.studies import paper, survey

#: The sticking contact's local stiffness, typed in by hand (module docstring).
PRINTED_STICKING = sp.Matrix([[k_t, 0, 0], [0, k_n, 0],
                              [-F_n0, 0, F_n0 * k_r / (F_n0 + (K_A + K_B) * k_r)]])


def test_sticking_stiffness_matches_the_typed_form():
    assert sp.simplify(friction.sticking_stiffness_symbolic() - PRINTED_STICKING) == sp.zeros(3)


def test_rolling_rest_pose_is_an_equilibrium():
    assert friction.rolling_is_in_equilibrium() == [0, -F_n0, 0, 0]
    assert sp.simplify(friction.rolling_stiffness_symbolic()
                       - (K_A + K_B) * (F_n0 + (K_A + K_B) * k_r)) == 0


def test_free_slip_with_the_finger_held_gives_eq5():
    """The same energy, frictionless (both arcs free) and k_t, k_r -> oo: paper Eq. 5."""
    assert sp.simplify(friction.sliding_stiffness_symbolic() - paper.PAPER_EQ5) == sp.zeros(3)


def test_flat_finger_without_tangential_stiffness_gives_eq5():
    """Dragging a flat finger along is the same as slipping on it: K_A = 0, k_t = 0, k_r = oo."""
    stick = friction.sticking_stiffness_symbolic(0, K_B, k_n, 0, sp.oo, F_n0)
    assert sp.simplify(stick - paper.PAPER_EQ5.subs(K_A, 0)) == sp.zeros(3)


def test_no_sticking_limit_gives_eq5_for_a_curved_finger():
    """For K_A != 0 the k_t -> 0 limit keeps -F_n0 in (theta, x) where Eq. 5 has
    -F_n0 K_B / (K_A + K_B), and lacks Eq. 5's slip terms in the x row."""
    difference = sp.simplify(friction.sticking_stiffness_symbolic(K_A, K_B, k_n, 0, sp.oo, F_n0)
                             - paper.PAPER_EQ5)
    assert sp.simplify(difference[2, 0] + F_n0 * K_A / (K_A + K_B)) == 0
    assert sp.simplify(difference[0, 0] - F_n0 * K_A * K_B / (K_A + K_B)) == 0


@pytest.mark.parametrize("rotational", [k_r, sp.oo, 0])
def test_pointed_and_flat_tips_stick_alike(rotational):
    """A point on a face and a vertex on a flat finger both become a pin on springs."""
    pointed = friction.sticking_stiffness_symbolic(*TIP_CURVATURES["p"], rotational=rotational)
    flat = friction.sticking_stiffness_symbolic(*TIP_CURVATURES["f"], rotational=rotational)
    assert pointed == flat == sp.Matrix([[k_t, 0, 0], [0, k_n, 0], [-F_n0, 0, 0]])


RANDOM = np.random.default_rng(0)
CURVATURES = [(0.1, 0.2), (-0.05, 0.3), (0.4, -0.1), (0.0, 0.25), (0.3, 0.0), (np.inf, 0.0),
              (0.0, np.inf), (np.inf, -0.02), (0.05, np.inf)]


@pytest.mark.parametrize("ka, kb", CURVATURES)
@pytest.mark.parametrize("kr", [0.0, 7.5, np.inf])
def test_numeric_parts_equal_the_derivation(ka, kb, kr):
    springs, geometric = friction.sticking_stiffness_parts(ka, kb, 30.0, 12.0, kr, 3.0)
    sym = lambda v: sp.oo if np.isinf(v) else sp.nsimplify(v)  # noqa: E731
    expected = np.array(friction.sticking_stiffness_symbolic(sym(ka), sym(kb), 30, 12, sym(kr),
                                                             3), dtype=float)
    np.testing.assert_allclose(springs + geometric, expected, rtol=1e-14, atol=1e-14)
    np.testing.assert_array_equal(springs, np.diag([12.0, 30.0, 0.0]))
    zero = friction.sticking_stiffness_parts(ka, kb, 30.0, 12.0, kr, 0.0)[1]
    np.testing.assert_array_equal(zero, np.zeros((3, 3)))  # the geometric part is the preload's


def test_numeric_parts_broadcast_and_keep_rigid_springs():
    springs, geometric = friction.sticking_stiffness_parts(
        np.array([[0.1], [np.inf]]), 0.0, np.inf, [1.0, np.inf, 3.0], np.inf, 2.0)
    assert springs.shape == geometric.shape == (2, 3, 3, 3)
    assert np.isinf(springs[..., 1, 1]).all() and np.isinf(springs[:, 1, 0, 0]).all()
    np.testing.assert_allclose(geometric[0, :, 2, 2], 2.0 / 0.1)


@pytest.mark.parametrize("kwargs, word", [
    ({"finger_curvature": np.inf, "object_curvature": np.inf}, "both"),
    ({"finger_curvature": -0.3, "object_curvature": 0.1}, "> 0"),
    ({"tangential": -1.0}, "tangential"), ({"rotational": np.nan}, "rotational"),
    ({"preload": -1.0}, "preload"), ({"normal": "a"}, "normal")])
def test_numeric_parts_reject_bad_input(kwargs, word):
    args = {"finger_curvature": 0.1, "object_curvature": 0.0, "normal": 30.0,
            "tangential": 10.0, "rotational": np.inf, "preload": 3.0, **kwargs}
    with pytest.raises(ValueError, match=word):
        friction.sticking_stiffness_parts(**args)


def test_equivalent_frictionless_grasp_has_the_sticking_stiffness():
    s = survey.sample_grasps("mixed", 4, 200, seed=3)
    g = s.grasps
    for kr in (np.inf, 5.0, 0.0):
        eq = friction.equivalent_frictionless(g, s.tangential_stiffness, kr)
        assert eq.n_contacts == 12 and np.all(eq.in_equilibrium())
        T = g.transformations()
        K_i = np.sum(friction.sticking_stiffness_parts(g.finger_curvature, g.object_curvature,
                                                g.stiffness, s.tangential_stiffness, kr,
                                                g.preload), axis=0)
        direct = np.einsum("mnji,mnjk,mnkl->mil", T, K_i, T)
        np.testing.assert_allclose(eq.stiffness_matrices(), direct, rtol=0,
                                   atol=1e-13 * np.abs(direct).max())


@pytest.mark.parametrize("stiffness", survey.STIFFNESSES)
@pytest.mark.parametrize("n", (3, 4, 5))
def test_two_routes_to_the_sticking_verdict_agree(n, stiffness):
    """Springs along the contact axes (StickingGraspArray) and the frictionless equivalent."""
    s = survey.sample_grasps("mixed", n, 400, seed=n, stiffness=stiffness, distribution="central")
    direct = friction.assess_sticking(s.grasps, s.tangential_stiffness)
    via = assess_many(friction.equivalent_frictionless(s.grasps, s.tangential_stiffness))
    np.testing.assert_array_equal(direct.status, via.status)
    np.testing.assert_array_equal(direct.dof, via.dof)


def test_sticking_array_keeps_frictionless_contacts_where_asked():
    s = survey.sample_grasps("mixed", 4, 50, seed=2)
    frictionless = friction.StickingGraspArray.from_grasps(s.grasps, 5.0, sticking=False)
    np.testing.assert_array_equal(frictionless.local_stiffnesses(), s.grasps.local_stiffnesses())
    np.testing.assert_array_equal(assess_many(frictionless).status,
                                  assess_many(s.grasps).status)
    with pytest.raises(ValueError, match="tangential_stiffness"):
        friction.StickingGraspArray.from_grasps(s.grasps, -1.0)
    with pytest.raises(ValueError, match="sticking"):
        friction.StickingGraspArray.from_grasps(s.grasps, 1.0, sticking=1.0)


def test_equivalent_frictionless_rejects_bad_input():
    g = survey.sample_grasps("flat", 3, 2, seed=0).grasps
    with pytest.raises(ValueError, match="tangential"):
        friction.equivalent_frictionless(g, -1.0)
    with pytest.raises(ValueError, match="GraspArray"):
        friction.equivalent_frictionless(g.grasp(0), 1.0)



def test_one_value_per_contact_or_one_for_all():
    """Found: sticking=[True] on a three-contact grasp broadcast silently, and a
    wrong-shape tangential gave numpy's broadcast message, naming no argument."""
    g = paper.fig1_grasp("ffp", distance=70.0)
    with pytest.raises(ValueError, match=r"sticking must be one value, one per contact"):
        friction.assess_sticking_grasp(g, tangential=5.0, sticking=[True])
    with pytest.raises(ValueError, match=r"tangential_stiffness must be one value"):
        friction.assess_sticking_grasp(g, tangential=[5.0, 5.0])
    every = friction.assess_sticking_grasp(g, tangential=5.0)
    listed = friction.assess_sticking_grasp(g, tangential=[5.0] * 3, sticking=[True] * 3)
    assert every.status == listed.status and every.margin == listed.margin
