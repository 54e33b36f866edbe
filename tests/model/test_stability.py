"""Verdicts that do not depend on the frame or the units, and honest edge cases.

Positive definiteness is invariant under a rigid motion of the whole grasp
and under a change of length or force unit, so every clear verdict and every
critical distance must be too. The regression cases are the ones found on
grasps other than Fig. 1.
"""

import math

import numpy as np
import pytest
from conftest import random_equilibrium_grasp

from graspnb import Contact, Grasp, assess_stability, critical_distance
from graspnb.model.grasp import GraspArray
from graspnb.model.stability import STATUSES, assess_many
from graspnb.studies import paper

INF = math.inf


def rescaled(grasp, length=1.0, force=1.0):
    """The same grasp in other units: lengths times ``length``, forces times ``force``."""
    return Grasp([Contact(c.position * length, c.direction, c.finger_curvature / length,
                          c.object_curvature / length, c.stiffness * force / length,
                          c.preload * force) for c in grasp.contacts],
                 grasp.equilibrium_tolerance)


def mixed_grasp(rng, n_contacts):
    """A random equilibrium grasp whose tips are pointed, flat, or finite (convex, concave)."""
    grasp = random_equilibrium_grasp(rng, n_contacts=n_contacts, curved=True)
    contacts = []
    for c in grasp.contacts:
        kind = rng.integers(3)
        ka, kb = ((INF, 0.0), (0.0, INF), (c.finger_curvature, c.object_curvature))[kind]
        k = INF if rng.random() < 0.25 else c.stiffness
        contacts.append(Contact(c.position, c.direction, ka, kb, k, c.preload))
    return Grasp(contacts)


TRANSFORMS = {
    "moved 1e4 mm": lambda g: g.moved(0.0, (1e4, -1e4)),
    "turned and moved": lambda g: g.moved(2.1, (-3e3, 7e2)),
    "in metres": lambda g: rescaled(g, length=1e-3),
    "in micrometres": lambda g: rescaled(g, length=1e3),
    "in kN": lambda g: rescaled(g, force=1e-3),
}


def test_fig1_far_from_o_is_still_stable():
    """Found: ffp at r = 80 was called marginal once O sat 1000 mm away."""
    grasp = paper.fig1_grasp("ffp", (30.0,) * 3, 3.0, 80.0)
    assert assess_stability(grasp).status == "stable"
    assert assess_stability(grasp.moved(0.0, (1000.0, 1000.0))).status == "stable"


@pytest.mark.parametrize("name", TRANSFORMS)
@pytest.mark.parametrize("n_contacts", [3, 4, 5])
def test_clear_verdicts_survive_frame_and_unit_changes(name, n_contacts):
    """Found: about 40% of clear verdicts flipped when moved by up to 1e4 mm or rescaled."""
    rng = np.random.default_rng(100 * n_contacts + len(name))
    grasps = [mixed_grasp(rng, n_contacts) for _ in range(40)]
    before = [assess_stability(g) for g in grasps]
    after = [assess_stability(TRANSFORMS[name](g)) for g in grasps]
    clear = [i for i, v in enumerate(before) if v.status in ("stable", "unstable", "immobilised")]
    assert len(clear) >= 30
    assert [after[i].status for i in clear] == [before[i].status for i in clear]
    # The margin is a stiffness per mm of RMS contact motion: the same in every frame,
    # and scaled as force / length by a change of unit.
    factor = {"in metres": 1e3, "in micrometres": 1e-3, "in kN": 1e-3}.get(name, 1.0)
    for i in clear:
        if before[i].dof:
            assert after[i].margin == pytest.approx(before[i].margin * factor, rel=1e-6, abs=0)


def fig1_family(shapes, k, transform):
    return lambda r: transform(paper.fig1_grasp(shapes, k, 3.0, r))


@pytest.mark.slow
@pytest.mark.parametrize("name", TRANSFORMS)
@pytest.mark.parametrize("shapes, k", [("ffp", (30.0,) * 3), ("ffp", (30.0, INF, 30.0)),
                                       ("pfp", (30.0,) * 3), ("ppf", (12.0, 45.0, 80.0))])
def test_critical_distance_survives_frame_and_unit_changes(name, shapes, k):
    """Found: moved by (1e3, 1e3) mm, ffp gave r* = 60.0717 for 60.0667; by 1e4 mm, 13 mm off."""
    exact = paper.fig1_threshold_symbolic(shapes, k=tuple(v if v < INF else paper.sp.oo
                                                          for v in k), preload=3)
    expected = float(exact[1])
    found = critical_distance(fig1_family(shapes, k, lambda g: g), bracket=(-100.0, 100.0))
    moved = critical_distance(fig1_family(shapes, k, TRANSFORMS[name]), bracket=(-100.0, 100.0))
    assert found.relation == moved.relation == exact[0]
    assert moved.r_star == pytest.approx(expected, rel=1e-9, abs=1e-9)
    assert moved.r_star == pytest.approx(found.r_star, rel=1e-9, abs=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
def test_random_critical_distance_survives_units(seed):
    """r* of random three-contact grasps, one contact moved along its own normal (which
    keeps the equilibrium), in mm and in micrometres, far from O."""
    rng = np.random.default_rng(700 + seed)
    checked = 0
    while checked < 3:
        grasp = mixed_grasp(rng, 3)
        j = int(rng.integers(3))

        def family(r, grasp=grasp, j=j, length=1.0):
            contacts = list(grasp.contacts)
            c = contacts[j]
            contacts[j] = Contact(c.position + r * c.direction, c.direction,
                                  c.finger_curvature, c.object_curvature, c.stiffness,
                                  c.preload)
            return rescaled(Grasp(contacts).moved(1.0, (3e3, 4e3)), length=length)

        try:
            found = critical_distance(family, bracket=(-100.0, 100.0), samples=41)
        except ValueError:
            continue  # no single change in this bracket: draw another
        in_um = critical_distance(lambda r, f=family: f(r / 1e3, length=1e3),
                                  bracket=(-1e5, 1e5), samples=41)
        assert in_um.relation == found.relation
        assert in_um.r_star / 1e3 == pytest.approx(found.r_star, rel=1e-9, abs=1e-9)
        checked += 1


@pytest.mark.parametrize("k", [1e6, 1e10, 1e14, 1e20])
def test_very_stiff_contacts_approach_the_rigid_verdict(k):
    """Found: with k = 1e14 N/mm, ffp at r = 70 was called marginal."""
    stiff = assess_stability(paper.fig1_grasp("ffp", (k,) * 3, 3.0, 70.0))
    rigid = assess_stability(paper.fig1_grasp("ffp", (INF,) * 3, 3.0, 70.0))
    assert stiff.status == rigid.status == "stable"
    # The soft rotation keeps its digits among the stiff springs (shift O(F/k)).
    assert stiff.margin == pytest.approx(rigid.margin, rel=max(1e-9, 1e3 / k))


def test_exact_threshold_is_marginal():
    verdict = assess_stability(paper.fig1_grasp("ffp", (INF,) * 3, 3.0, 60.0))
    assert verdict.status == "marginal" and not verdict.stable
    assert abs(verdict.relative_margin) <= verdict.tolerance < 1e-12


def four_rigid_contacts(k=INF, preload=1.0):
    # The normals do not all meet; the vertical pair and the horizontal pair are couples
    # that cancel.
    return Grasp([Contact((-0.3, -1), (0, 1), INF, 0.0, k, preload),
                  Contact((0.3, 1), (0, -1), INF, 0.0, k, preload),
                  Contact((-1, 0.2), (1, 0), INF, 0.0, k, preload),
                  Contact((1, 0.8), (-1, 0), INF, 0.0, k, preload)])


def test_rigid_contacts_that_leave_no_motion_are_stable():
    """Found: first-order form closure was called N/A; every large finite k is stable."""
    verdict = assess_stability(four_rigid_contacts())
    assert verdict.stable and verdict.status == "immobilised" and verdict.dof == 0
    assert "form closure" in verdict.reason
    for k in (1e3, 1e6, 1e9):
        assert assess_stability(four_rigid_contacts(k)).status == "stable"


def pinch_with_unloaded(*sides):
    """The paper's Fig. 6 pinch (pointed tips), free along y, with zero-preload contacts
    pressing along y from the given sides (+1 below, -1 above)."""
    contacts = list(paper.fig6_grasp("p").contacts)
    for side in sides:
        contacts.append(Contact((0.0, -10.0 * side), (0.0, side), INF, 0.0, 30.0, 0.0))
    return Grasp(contacts)


def test_unloaded_contact_is_never_silently_stable():
    """Found: a contact with zero preload counted as a two-sided spring."""
    alone = assess_stability(paper.fig6_grasp("p"))
    assert alone.status == "neutral (symmetry)"  # free to slide along the fingers
    one = assess_stability(pinch_with_unloaded(+1))
    # Two-sided, the spring would hold y; one-sided, it lets the object go up.
    assert not one.stable and one.unloaded == (2,) and "unloaded" in one.reason
    # From both sides, every motion along y presses one of them (found: 'undetermined').
    two = assess_stability(pinch_with_unloaded(+1, -1))
    assert two.stable and two.status == "stable" and two.unloaded == (2, 3)


def test_a_free_motion_does_not_hide_an_unstable_one():
    """Found: the flat pinch, eigenvalues (-0.3, 0, 60) N/mm, was called marginal: the
    motion nothing resists (sliding along the fingers) was scaled up to swamp the rest."""
    verdict = assess_stability(paper.fig6_grasp("f"))
    assert verdict.status == "unstable"
    np.testing.assert_allclose(verdict.eigenvalues, [-0.3, 0.0, 60.0], atol=1e-12)


def test_unloaded_contact_that_is_not_needed():
    contacts = list(paper.fig1_grasp("ffp", distance=80.0).contacts)
    contacts.append(Contact((0.0, -30.0), (0.0, 1.0), 0.0, INF, 30.0, 0.0))
    verdict = assess_stability(Grasp(contacts))
    assert verdict.status == "stable" and verdict.unloaded == (3,)
    assert "unloaded" in verdict.reason


def test_unloaded_contact_cannot_rescue_an_unstable_grasp():
    contacts = list(paper.fig1_grasp("ffp", distance=50.0).contacts)
    contacts.append(Contact((0.0, -30.0), (0.0, 1.0), 0.0, INF, 30.0, 0.0))
    assert assess_stability(Grasp(contacts)).status == "unstable"


@pytest.mark.parametrize("n_contacts", [3, 4, 5])
def test_batch_and_single_agree(n_contacts):
    """One code path for one grasp and many: assess_many against assess_stability."""
    rng = np.random.default_rng(n_contacts)
    grasps = [mixed_grasp(rng, n_contacts) for _ in range(30)]
    batch = assess_many(GraspArray.from_grasps(grasps))
    for i, grasp in enumerate(grasps):
        single = assess_stability(grasp)
        assert batch.status[i] == single.status and batch.dof[i] == single.dof
        assert batch.margin[i] == pytest.approx(single.margin, rel=1e-12)
    assert set(batch.status) <= set(STATUSES)
    # Three contacts leave the rotation about the meeting point soft: both verdicts occur.
    # (Four or more random springs make every motion stiff, so those are nearly all stable.)
    expected = {"stable", "unstable"} if n_contacts == 3 else {"stable"}
    assert expected <= set(batch.status)


def test_huge_direction_does_not_overflow():
    """Found: a direction of (1.7e308, 1.7e308) became (0, 0) and was accepted."""
    c = Contact((0.0, 0.0), (1.7e308, 1.7e308), INF, 0.0, 30.0, 3.0)
    np.testing.assert_allclose(c.direction, [math.sqrt(0.5)] * 2, rtol=1e-15)


def test_huge_curvature_is_finite():
    """Found: a curvature of 1e300 gave -inf in K_i."""
    K = Contact((0.0, 0.0), (0.0, 1.0), 1e300, 1e10, 30.0, 3.0).local_stiffness()
    assert np.all(np.isfinite(K))
    np.testing.assert_allclose(K[0, 0], -3.0 * 1e10, rtol=1e-12)  # -F K_A K_B / (K_A + K_B)


@pytest.mark.parametrize("position", [(True, False), np.array([True, False]), "xy"])
def test_bool_or_text_position_is_refused(position):
    """Found: (True, False) was accepted as a position."""
    with pytest.raises(ValueError, match="position"):
        Contact(position, (0.0, 1.0), INF, 0.0, 30.0, 3.0)


@pytest.mark.parametrize("kwargs, name", [
    ({"xtol": math.nan}, "xtol"), ({"xtol": 0.0}, "xtol"), ({"bracket": 5.0}, "bracket"),
    ({"bracket": (1.0, 2.0, 3.0)}, "bracket"), ({"bracket": "ab"}, "bracket"),
])
def test_critical_distance_bad_settings(kwargs, name):
    """Found: NaN xtol silently gave a wrong answer; a scalar bracket raised a TypeError."""
    with pytest.raises(ValueError, match=name):
        critical_distance(lambda d: paper.fig1_grasp("ffp", distance=d), **kwargs)


@pytest.mark.parametrize("field, value, match", [
    ("stiffness", -1.0, r"stiffness\[\(0, 1\)\]"),
    ("preload", math.nan, r"preload\[\(0, 1\)\]"),
    ("finger_curvature", -math.inf, "finger_curvature"),
])
def test_grasp_array_names_the_bad_entry(field, value, match):
    array = GraspArray.from_grasps([paper.fig1_grasp("ffp")])
    values = np.array(getattr(array, field))
    values[0, 1] = value
    with pytest.raises(ValueError, match=match):
        array.replace(**{field: values})


def test_grasp_array_round_trip():
    grasps = [paper.fig1_grasp(s, distance=70.0) for s in paper.CASES]
    array = GraspArray.from_grasps(grasps)
    assert len(array) == 8 and array.n_contacts == 3
    np.testing.assert_array_equal(array.grasp(3).stiffness_matrix(), grasps[3].stiffness_matrix())
    with pytest.raises(ValueError, match="same number of contacts"):
        GraspArray.from_grasps([grasps[0], paper.fig6_grasp("p")])
