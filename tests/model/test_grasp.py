"""Grasp assembly, paper Eqs. 6-9, and the invariants of K_tot."""

import math

import numpy as np
import pytest
import sympy as sp
from conftest import random_equilibrium_grasp

from graspnb import Contact, Grasp, assess_stability
from graspnb.model.grasp import transformation_symbolic
from graspnb.model.potential import grasp_potential
from graspnb.studies import paper
from graspnb.studies.paper import F_n0, k1, k2, k3, r


def test_eq7_transformation():
    assert transformation_symbolic() == paper.PAPER_EQ7


def test_eq8_ffp_stiffness_matrix():
    """Eq. 8: K_tot of case ffp equals the printed matrix."""
    derived = paper.fig1_stiffness_symbolic("ffp")
    assert sp.simplify(derived - paper.PAPER_EQ8) == sp.zeros(3, 3)


def test_eq9_ffp_determinant():
    derived = paper.fig1_stiffness_symbolic("ffp").det()
    assert sp.simplify(derived - paper.PAPER_EQ9) == 0


@pytest.mark.parametrize("case", paper.CASES)
def test_fig1_is_symmetric_for_every_case(case):
    K = paper.fig1_stiffness_symbolic(case)
    assert sp.simplify(K - K.T) == sp.zeros(3, 3)


@pytest.mark.parametrize("case", paper.CASES)
def test_numeric_fig1_equals_symbolic(case):
    values = {k1: 20.0, k2: 30.0, k3: 45.0, F_n0: 3.0, r: 37.5}
    expected = np.array(paper.fig1_stiffness_symbolic(case).subs(values), dtype=float)
    grasp = paper.fig1_grasp(case, k=(20.0, 30.0, 45.0), preload=3.0, distance=37.5)
    np.testing.assert_allclose(grasp.stiffness_matrix(), expected, rtol=1e-12, atol=1e-12)


def test_fig1_geometry_recovered_from_eq8():
    """Eq. 8 fixes every frame but d_y1 + d_y2 = 60; Table 1 case 5 splits it 30/30."""
    from_eq8, with_case5 = paper.recover_fig1_frames()
    assert len(from_eq8) == 1 and len(with_case5) == 1
    d_y1, d_y2 = sp.symbols("d_y1 d_y2", real=True)
    assert sp.simplify(from_eq8[0][d_y1] + d_y2 - 60) == 0
    solution = {str(key): value for key, value in with_case5[0].items()}
    expected = {"s_1": sp.sqrt(3) / 2, "c_1": sp.Rational(1, 2), "d_x1": 0, "d_y1": 30,
                "s_2": -sp.sqrt(3) / 2, "c_2": sp.Rational(1, 2), "d_x2": 0, "d_y2": 30,
                "s_3": 0, "c_3": -1, "d_x3": 0}
    assert solution == expected


def test_fig1_frames_follow_from_positions():
    """Fig. 1 as recovered in chapter 1: (Phi, d) = (pi/3, 0, 30), (-pi/3, 0, 30), (pi, 0, r)."""
    frames = [c.frame() for c in paper.fig1_grasp("ffp", distance=60.0).contacts]
    np.testing.assert_allclose(frames, [(math.pi / 3, 0, 30), (-math.pi / 3, 0, 30),
                                        (math.pi, 0, 60)], atol=1e-12)


@pytest.mark.parametrize("seed", range(8))
def test_symmetric_iff_preloads_balance(seed):
    rng = np.random.default_rng(seed)
    grasp = random_equilibrium_grasp(rng)
    K = grasp.stiffness_matrix()
    assert np.max(np.abs(K - K.T)) < 1e-9 * np.max(np.abs(K))
    # Break the balance by scaling one preload: K_tot loses its symmetry.
    c = grasp.contacts[0]
    unbalanced = Grasp([Contact(c.position, c.direction, c.finger_curvature,
                                c.object_curvature, c.stiffness, 1.5 * c.preload + 1.0),
                        *grasp.contacts[1:]])
    K_off = unbalanced.stiffness_matrix(require_equilibrium=False)
    assert np.max(np.abs(K_off - K_off.T)) > 1e-6 * np.max(np.abs(K_off))


def test_asymmetry_is_the_net_wrench():
    """Why symmetry needs equilibrium: K - K^T is made of the net preload wrench."""
    rng = np.random.default_rng(11)
    grasp = random_equilibrium_grasp(rng, n_contacts=3, curved=False)
    c = grasp.contacts[2]
    moved = Grasp([*grasp.contacts[:2], Contact(c.position, c.direction, c.finger_curvature,
                                                c.object_curvature, c.stiffness, c.preload + 2)])
    K = moved.stiffness_matrix(require_equilibrium=False)
    fx, fy, _ = moved.net_wrench()
    np.testing.assert_allclose((K - K.T)[:2, 2], [fy, -fx], atol=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_stiffness_is_hessian_of_contact_potential(seed):
    """At equilibrium K_tot = Hessian of V = sum F w + k w^2 / 2 (the contact potential)."""
    rng = np.random.default_rng(100 + seed)
    grasp = random_equilibrium_grasp(rng, n_contacts=3 + seed % 3)
    q = sp.symbols("x y theta", real=True)
    V = grasp_potential(grasp.contacts, q, backend=sp)
    at_rest = dict.fromkeys(q, 0)
    H = np.array(sp.hessian(V, q).subs(at_rest), dtype=float)
    gradient = np.array([V.diff(v).subs(at_rest) for v in q], dtype=float)
    K = grasp.stiffness_matrix()
    assert np.max(np.abs(gradient)) < 1e-9 * np.max(np.abs(K))  # an equilibrium
    np.testing.assert_allclose(K, H, rtol=1e-9, atol=1e-9 * np.max(np.abs(K)))


@pytest.mark.parametrize("case", paper.CASES)
@pytest.mark.parametrize("distance", [-70.0, -0.03, 0.03, 59.9, 60.1, 80.0])
def test_stability_invariant_under_rigid_motion(case, distance):
    grasp = paper.fig1_grasp(case, distance=distance)
    moved = grasp.moved(0.7, (12.0, -5.0))
    before, after = assess_stability(grasp), assess_stability(moved)
    assert before.stable == after.stable
    assert np.sum(before.eigenvalues > 0) == np.sum(after.eigenvalues > 0)


@pytest.mark.parametrize("seed", range(6))
def test_random_grasp_stability_invariant_under_rigid_motion(seed):
    rng = np.random.default_rng(200 + seed)
    grasp = random_equilibrium_grasp(rng, n_contacts=4)
    moved = grasp.moved(rng.uniform(-np.pi, np.pi), rng.uniform(-50, 50, 2))
    assert assess_stability(grasp).stable == assess_stability(moved).stable


def test_net_wrench_of_fig1_is_zero():
    np.testing.assert_allclose(paper.fig1_grasp("ffp").net_wrench(), 0.0, atol=1e-12)


def test_unbalanced_grasp_refuses_stiffness():
    c = Contact((0, 0), (0, 1), math.inf, 0.0, 30.0, 3.0)
    with pytest.raises(ValueError, match="not in equilibrium"):
        Grasp([c]).stiffness_matrix()


def test_rigid_contact_refuses_full_stiffness():
    with pytest.raises(ValueError, match="rigid.*reduced_stiffness"):
        paper.fig1_grasp("ffp", k=(math.inf, 30.0, 30.0)).stiffness_matrix()


@pytest.mark.parametrize("kwargs, name", [
    ({"position": (0.0, math.nan)}, "position"),
    ({"position": (0.0, 1.0, 2.0)}, "position"),
    ({"position": "origin"}, "position"),
    ({"direction": (0.0, 0.0)}, "direction"),
    ({"direction": (math.inf, 0.0)}, "direction"),
    ({"stiffness": -1.0}, "stiffness"),
    ({"preload": -0.5}, "preload"),
    ({"finger_curvature": 0.0, "object_curvature": 0.0}, "must be > 0"),
])
def test_contact_bad_input(kwargs, name):
    args = {"position": (0.0, 1.0), "direction": (0.0, 1.0), "finger_curvature": math.inf,
            "object_curvature": 0.0, "stiffness": 30.0, "preload": 3.0}
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        Contact(**args)


def test_grasp_bad_input():
    with pytest.raises(ValueError, match="at least one"):
        Grasp([])
    with pytest.raises(ValueError, match=r"contacts\[0\]"):
        Grasp([(0, 0)])
    one = Contact((0, 1), (0, -1), math.inf, 0.0, 30.0, 3.0)
    with pytest.raises(ValueError, match="sequence of graspnb.Contact"):
        Grasp(one)


@pytest.mark.parametrize("kwargs, name", [
    ({"shapes": "ffx"}, "shapes"), ({"shapes": "ff"}, "shapes"), ({"shapes": 3}, "shapes"),
    ({"k": (30.0, 30.0)}, "k must have 3"), ({"k": (30.0, -1.0, 30.0)}, r"k\[1\]"),
    ({"k": (30.0, 0.0, 30.0)}, r"k\[1\]"), ({"preload": 0.0}, "preload"),
    ({"distance": math.inf}, "distance"),
])
def test_fig1_bad_input(kwargs, name):
    args = {"shapes": "ffp"} | kwargs
    with pytest.raises(ValueError, match=name):
        paper.fig1_grasp(**args)


@pytest.mark.parametrize("seed", range(5))
def test_contact_force_is_minus_gradient_of_potential(seed):
    """The force a simulation applies is -dV/dq, at a pose away from rest."""
    from graspnb.model.potential import contact_generalized_force

    rng = np.random.default_rng(300 + seed)
    grasp = random_equilibrium_grasp(rng, n_contacts=4, curved=seed % 2 == 0)
    q = sp.symbols("x y theta", real=True)
    pose = tuple(rng.uniform(-0.5, 0.5, 3) * (1, 1, 0.1))
    V = grasp_potential(grasp.contacts, q, backend=sp)
    expected = np.array([-V.diff(v).subs(dict(zip(q, pose, strict=True))) for v in q],
                        dtype=float)
    found = np.sum([contact_generalized_force(c, pose) for c in grasp.contacts], axis=0)
    np.testing.assert_allclose(found, expected, rtol=1e-9, atol=1e-9 * np.max(np.abs(expected)))
