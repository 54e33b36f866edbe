"""Contacts that stick: the derivation against typed-in forms, Eq. 5 as a limit, the box
anchor (Kao and Cutkosky 1989), the numeric parts, and the pymunk check."""

import math

import numpy as np
import pytest
import sympy as sp

from graspnb import Contact, Grasp, assess_many
from graspnb.dynamics.simulation import simulated_threshold
from graspnb.dynamics.sticking import StickingForceModel, sticking_contact_force
from graspnb.model import friction
from graspnb.model.contact import K_A, K_B, TIP_CURVATURES, F_n0, k_n
from graspnb.model.friction import k_r, k_t
from graspnb.model.grasp import grasp_stiffness_symbolic, transformation_symbolic
from graspnb.studies import box, paper, survey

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
    K_i = friction.sticking_stiffness_array(g.finger_curvature, g.object_curvature,
                                            g.stiffness, s.tangential_stiffness, np.inf,
                                            g.preload)
    T = g.transformations()
    K_tot = np.einsum("mnji,mnjk,mnkl->mil", T, K_i, T)
    for i in range(len(g)):
        K_sim, rest = _hessian_of_simulated_force(g.grasp(i), s.tangential_stiffness[i])
        assert np.max(np.abs(rest)) < 1e-12 * np.sum(g.preload[i])
        np.testing.assert_allclose(K_sim, K_tot[i], rtol=0, atol=1e-8 * np.abs(K_tot[i]).max())


def test_equivalent_frictionless_grasp_has_the_sticking_stiffness():
    s = survey.sample_grasps("mixed", 4, 200, seed=3)
    g = s.grasps
    for kr in (np.inf, 5.0, 0.0):
        eq = friction.equivalent_frictionless(g, s.tangential_stiffness, kr)
        assert eq.n_contacts == 12 and np.all(eq.in_equilibrium())
        T = g.transformations()
        K_i = friction.sticking_stiffness_array(g.finger_curvature, g.object_curvature,
                                                g.stiffness, s.tangential_stiffness, kr,
                                                g.preload)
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


# --- the box anchor ---------------------------------------------------------------------

R, w = box.R_tip, box.w_box


def test_box_threshold_is_kao_cutkosky_without_tangential_stiffness():
    """Rigid fingers, rolling contacts, no k_t: restoring only when R > w."""
    assert box.box_threshold_symbolic().subs(k_t, 0) == w


def test_box_threshold_with_tangential_stiffness():
    assert sp.simplify(box.box_threshold_symbolic() - (w - k_t * w**2 / F_n0)) == 0
    finite = box.box_threshold_symbolic(k_r)
    assert sp.simplify(sp.limit(finite, k_r, sp.oo) - (w - k_t * w**2 / F_n0)) == 0


def test_frictionless_box_turns_back_for_any_tip_but_slides_freely():
    K = box.box_stiffness_symbolic("none")
    assert K[1, 1] == 0 and sp.simplify(K[2, 2] - 2 * F_n0 * (R + w)) == 0


@pytest.mark.parametrize("kt", [0.0, 0.05, 0.1])
def test_box_verdicts_change_at_the_threshold(kt):
    r_star = 20.0 - kt * 400 / 3.0
    for radius, stable in ((r_star * 0.98, False), (r_star * 1.02 + 0.01, True)):
        g = box.box_grasp(radius)
        v = friction.assess_sticking(g.as_array(), kt)
        if kt == 0:  # sliding sideways is neutral: never stable; the rotation decides
            assert not v.stable[0]
            rotation = v.eigenvalues[0][np.argmax(np.abs(v.modes[0][2]))]
            assert bool(rotation > 0) is stable
        else:
            assert bool(v.stable[0]) is stable


def test_box_grasp_rejects_bad_input():
    with pytest.raises(ValueError, match="tip_radius"):
        box.box_grasp(-1.0)
    with pytest.raises(ValueError, match="half_width"):
        box.box_grasp(1.0, 0.0)


# --- Table 1 and Fig. 6 under sticking --------------------------------------------------

def _fig1_sticking(shapes, k, kt, preload):
    frames = [(a, dx, paper.r if dy is paper.r else dy) for a, dx, dy in paper.FIG1_FRAMES]
    T = [transformation_symbolic(*f) for f in frames]
    K = [friction.sticking_stiffness_symbolic(*TIP_CURVATURES[s], ki, kt, sp.oo, preload)
         for s, ki in zip(shapes, k, strict=True)]
    return grasp_stiffness_symbolic(T, K)


def test_table1_cases_all_coincide_when_contacts_stick():
    K = {shapes: _fig1_sticking(shapes, (paper.k1, paper.k2, paper.k3), k_t, F_n0)
         for shapes in paper.CASES}
    assert all(K[s] == K["ffp"] for s in paper.CASES)


def test_table1_sticking_with_rigid_normals_is_stable_for_all_r_above_a_tangential_stiffness():
    """K_theta_theta = k_t (1800 + r^2) - F_n0 (60 + r): positive for every r iff
    k_t > F_n0 (240 + sqrt(86400)) / 14400 (its discriminant in r is negative)."""
    K = _fig1_sticking("ffp", (0, 0, 0), k_t, F_n0)
    rows = [transformation_symbolic(*f)[1, :] for f in paper.FIG1_FRAMES]
    from graspnb.model.stability import reduced_stiffness_symbolic

    Kr = reduced_stiffness_symbolic(K, rows)
    assert sp.expand(Kr[0, 0] - (k_t * (1800 + paper.r**2) - F_n0 * (60 + paper.r))) == 0
    critical = F_n0 * (240 + sp.sqrt(86400)) / 14400
    discriminant = sp.discriminant(Kr[0, 0], paper.r)
    assert sp.simplify(discriminant.subs(k_t, critical)) == 0


@pytest.mark.parametrize("tip", ["p", "f"])
def test_fig6_pinch_sticks_stably_above_F_over_w(tip):
    """Both pinches become pins on springs: rotation stiffness 2 (k_t w^2 - F_n0 w)."""
    base = paper.fig6_grasp(tip)
    for kt, stable in ((0.14, False), (0.16, True)):
        v = friction.assess_sticking(base.as_array(), kt)
        assert bool(v.stable[0]) is stable


def test_critical_preload_scale_of_the_box():
    """Rotation 2 F R - 2 w (F - k_t w) vanishes at F* = k_t w^2 / (w - R)."""
    g = box.box_grasp(5.0)
    th = box.critical_preload_scale(g, 0.1)
    assert th.relation == "<"
    assert th.r_star * 3.0 == pytest.approx(0.1 * 400 / 15, rel=1e-9)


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


# --- grasp files: friction = "stick" ----------------------------------------------------

PINCH = """
name = "Fig. 6 pinch, sticking"
[[contact]]
point = [-20.0, 0.0]
normal = [1.0, 0.0]
finger_radius = 0.0
object_radius = inf
stiffness = 30.0
preload = 3.0
{extra}
[[contact]]
point = [20.0, 0.0]
normal = [-1.0, 0.0]
finger_radius = 0.0
object_radius = inf
stiffness = 30.0
preload = 3.0
{extra}
"""


@pytest.mark.parametrize("kt, stable", [(0.14, False), (0.16, True)])
def test_grasp_file_with_sticking_contacts(kt, stable):
    from graspnb.grasp_file import analyze, format_report, parse_grasp

    loaded = parse_grasp(PINCH.format(extra=f'friction = "stick"\ntangential_stiffness = {kt}'))
    report = analyze(loaded)
    assert report["stable"] is stable and report["sticking_contacts"] == [1, 2]
    expected = friction.assess_sticking(loaded.grasp.as_array(), kt)
    assert report["status"] == expected.status[0]
    K = np.array(report["stiffness_matrix"])
    assert K[1, 1] == pytest.approx(2 * kt) and K[2, 2] == pytest.approx(2 * kt * 400 - 120)
    assert sum(r["least_stable_motion_share"] for r in report["contributions"]) == \
        pytest.approx(report["margin"], rel=1e-9, abs=1e-12)
    assert "sticking contacts" in format_report(report, loaded)
    frictionless = analyze(parse_grasp(PINCH.format(extra="")))
    assert frictionless["sticking_contacts"] == []
    assert abs(frictionless["stiffness_matrix"][1][1]) < 1e-12  # nothing holds it sideways


def test_grasp_file_critical_and_simulation_with_sticking_contacts():
    """--critical moves contact 1 along its normal with the sticking springs kept; the verdict
    on either side of the value found agrees with assess_sticking; the simulation agrees."""
    from graspnb.grasp_file import critical, parse_grasp, simulate

    loaded = parse_grasp(PINCH.format(extra='friction = "stick"\ntangential_stiffness = 0.16'))
    found = critical(loaded, "contact.1.offset", (0.0, 10.0))
    assert found["stable_when"] == "<"
    for offset, stable in ((found["value"] - 1e-6, True), (found["value"] + 1e-6, False)):
        contacts = list(loaded.grasp.contacts)
        c = contacts[0]
        contacts[0] = Contact(c.position + offset * c.direction, c.direction,
                              c.finger_curvature, c.object_curvature, c.stiffness, c.preload)
        moved = Grasp(contacts)
        assert friction.assess_sticking_grasp(moved, 0.16).stable is stable
    sim = simulate(loaded, True)
    assert sim["stable"] is True and sim["agrees"] is True


@pytest.mark.parametrize("extra, field", [
    ('friction = "slip"', "friction"),
    ('friction = "stick"', "tangential_stiffness"),
    ("tangential_stiffness = 5.0", "tangential_stiffness"),
    ('friction = "stick"\ntangential_stiffness = -1.0', "tangential_stiffness"),
    ('friction = "stick"\ntangential_stiffness = 1.0\nrotational_stiffness = "inf"',
     "rotational_stiffness"),
    ('frictoin = "stick"', "frictoin")])
def test_grasp_file_rejects_bad_friction_fields(extra, field):
    from graspnb.grasp_file import GraspFileError, parse_grasp

    with pytest.raises(GraspFileError, match=field) as caught:
        parse_grasp(PINCH.format(extra=extra))
    assert caught.value.contact == 1
