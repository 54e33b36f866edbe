"""Contacts at zero preload, decided exactly (graspnb.model.unloaded), against an
independent exact-energy computation (exact_energy), and the defects that this fixed."""

import json
import math
import time
from pathlib import Path

import numpy as np
import pytest
from exact_energy import expected_status, planar_check, spatial_check
from scipy.optimize import minimize
from unloaded_cases import families, planar

from graspnb import Contact, Grasp, assess_stability
from graspnb.model.grasp import GraspArray
from graspnb.model.potential import contact_overlap
from graspnb.model.search import verdict_codes
from graspnb.model.stability import STABLE_STATUSES, STATUSES, VERDICT_WORDS, assess_many
from graspnb.model.unloaded import MAX_SECONDS, count_faces, estimate_seconds, face_states
from graspnb.studies import ellipsoids, paper
from graspnb.studies.ellipsoid_potential import HeldEllipsoid

INF = math.inf
HERE = Path(__file__).parent

# The exact energy's Hessian is by central differences (step 1e-4 mm: error about 1e-8 of
# the stiffness) and its minimum by SLSQP to ftol 1e-15; the verdict's margin is exact to
# rounding. So margins agree to 1e-6 of the largest spring (N/mm), and a minimum within
# 1e-7 of it counts as zero.
RTOL = 1e-6


def _pinch(*extra):
    """The paper's Fig. 6 pinch (pointed tips, free along y) with more contacts."""
    return Grasp(list(paper.fig6_grasp("p").contacts) + list(extra))


def _below(x=0.0, k=30.0, tilt=0.0):
    return Contact((x, -10.0), (math.sin(tilt), 1.0), INF, 0.0, k, 0.0)


def _above(x=0.0, k=30.0, tilt=0.0):
    return Contact((x, 10.0), (math.sin(tilt), -1.0), INF, 0.0, k, 0.0)


def _fig1(distance, *extra):
    return Grasp(list(paper.fig1_grasp("ffp", distance=distance).contacts) + list(extra))


BUILT = {
    "two opposite springs": _pinch(_below(), _above()),
    "two springs on one side": _pinch(_below(-3.0), _below(3.0)),
    "two springs, tilted, one side": _pinch(_below(-3.0, tilt=0.5), _below(3.0, tilt=-0.5)),
    "three springs": _pinch(_below(-3.0, tilt=0.3), _below(3.0), _above(1.0, k=80.0)),
    "four springs": _pinch(_below(-3.0), _below(3.0, tilt=0.2), _above(-2.0), _above(2.0)),
    "opposite rigid": _pinch(_below(k=INF), _above(k=INF)),
    "one side rigid": _pinch(_below(-3.0, k=INF), _below(3.0, k=INF)),
    "rigid and spring": _pinch(_below(k=INF), _above(k=50.0, tilt=0.3)),
    "fig1 r=50 held by two below": _fig1(50.0, Contact((-5, -30), (0, 1), 0.0, INF, 30.0, 0.0),
                                      Contact((5, -30), (0, 1), 0.0, INF, 30.0, 0.0)),
    "fig1 stable, three round": _fig1(80.0, Contact((-20, -25), (0.6, 0.8), 0.1, 0.02, 30.0, 0),
                                      Contact((25, 0), (-1, 0), 0.05, 0.02, 40.0, 0.0),
                                      Contact((0, 70), (0, -1), INF, 0.0, INF, 0.0)),
    "fig1 unstable, four": _fig1(50.0, *[Contact((30 * math.cos(a), 30 * math.sin(a)),
                                                 (-math.cos(a), -math.sin(a)), INF, 0.02,
                                                 20.0 + 10 * j, 0.0)
                                         for j, a in enumerate((0.3, 1.9, 3.5, 5.0))]),
}


def _scale(stiffness):
    finite = np.asarray(stiffness, float)
    return max(1.0, float(np.max(np.where(np.isinf(finite), 0.0, finite))))


def _agree(verdict_status, margin, minimum, scale):
    expected = expected_status(minimum, scale)
    if expected != verdict_status:
        return False
    return math.isinf(minimum) or abs(margin - minimum) <= RTOL * scale


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(BUILT))
def test_built_planar_grasps_equal_the_exact_energy(name):
    grasp = BUILT[name]
    verdict = assess_stability(grasp)
    minimum, _ = planar_check(grasp)
    scale = _scale([c.stiffness for c in grasp.contacts])
    assert _agree(verdict.status, verdict.margin, minimum, scale), (verdict.reason, minimum)
    assert verdict.status != "undetermined"


def test_the_built_grasps_cover_each_outcome():
    found = {assess_stability(g).status for g in BUILT.values()}
    assert {"stable", "unstable", "marginal"} <= found


@pytest.mark.slow
def test_sampled_planar_grasps_equal_the_exact_energy():
    """Every kind of planar sample, 1 to 3 unloaded contacts, springs finite and rigid."""
    checked = 0
    for kind in ("mixed", "flat", "pointed"):
        for stiffness in ("finite", "rigid"):
            for grasps in planar(kind, stiffness, 4, 11):
                v = assess_many(grasps)
                for i in range(len(grasps)):
                    minimum, _ = planar_check(grasps.grasp(i), samples=4000, starts=10)
                    scale = _scale(grasps.stiffness[i])
                    assert _agree(v.status[i], v.margin[i], minimum, scale), (
                        kind, stiffness, i, v.status[i], v.margin[i], minimum)
                    checked += 1
    assert checked >= 60


def _spatial_case(seed, u, rigid_share=0.25):
    rng = np.random.default_rng(seed)
    m = 3
    axes = rng.uniform(10.0, 40.0, (m, 3))
    Q = np.linalg.qr(rng.normal(size=(m, 3, 3)))[0]
    keep, points, weights = ellipsoids.antipodal_pairs(rng, axes, Q)
    axes, Q, m = axes[keep], Q[keep], keep.size
    more = ellipsoids.surface_point(axes, Q, np.zeros((m, 3)), rng.normal(size=(m, u, 3)))
    points = np.concatenate([points, more], 1)
    tips = rng.choice([0.0, 3.0, 30.0, INF], (m, 6 + u))
    k = np.where(rng.random((m, 6 + u)) < rigid_share, INF,
                 rng.uniform(10.0, 100.0, (m, 6 + u)))
    preload = np.concatenate([4.0 * weights, np.zeros((m, u))], 1)
    return axes, Q, points, tips, k, preload


@pytest.mark.slow
@pytest.mark.parametrize("u", [2, 4])
def test_spatial_grasps_equal_the_exact_energy(u):
    axes, Q, points, tips, k, preload = _spatial_case(3 + u, u)
    v = assess_many(ellipsoids.ellipsoid_grasp(axes, Q, np.zeros((len(axes), 3)), points,
                                               tips, k, preload))
    for i in range(len(axes)):
        minimum, _ = spatial_check(axes[i], Q[i], np.zeros(3), points[i], tips[i], k[i],
                                   preload[i], samples=20000, starts=20)
        assert _agree(v.status[i], v.margin[i], minimum, _scale(k[i])), (
            i, v.status[i], v.margin[i], minimum)


@pytest.mark.slow
def test_the_axis_grasp_with_one_unloaded_pair_equals_the_exact_energy():
    """Six fingers at the axis ends, the long axis's pair unloaded: along that axis one of
    the two is always pressed, so with flat fingers the grasp holds (it was called
    'undetermined')."""
    axes = np.array([30.0, 20.0, 12.0])
    points, _ = ellipsoids.axis_grasp(axes[None])
    preload = np.array([0.0, 0.0, 3.0, 3.0, 3.0, 3.0])
    for tip in (0.0, INF, 5.0):
        g = ellipsoids.ellipsoid_grasp(axes[None], np.eye(3)[None], np.zeros((1, 3)), points,
                                       tip, 30.0, preload)
        v = assess_many(g)
        minimum, _ = spatial_check(axes, np.eye(3), np.zeros(3), points[0], [tip] * 6,
                                   [30.0] * 6, preload, samples=20000, starts=20)
        assert _agree(v.status[0], v.margin[0], minimum, 30.0), (tip, v.status, minimum)


# --- second order ---------------------------------------------------------------------

def _ellipse(a, b, k=INF):
    """Pointed rigid fingers at the four ends of an ellipse's axes, no preload."""
    return Grasp([Contact((a, 0), (-1, 0), INF, a / b**2, k, 0.0),
                  Contact((-a, 0), (1, 0), INF, a / b**2, k, 0.0),
                  Contact((0, b), (0, -1), INF, b / a**2, k, 0.0),
                  Contact((0, -b), (0, 1), INF, b / a**2, k, 0.0)])


def _blocked(overlaps, poses):
    """For each small pose, whether some finger would penetrate (so it cannot be made)."""
    return np.array([max(o(p) for o in overlaps) > 0 for p in poses])


def test_a_planar_ellipse_held_by_rigid_unloaded_fingers_is_immobilised_at_second_order():
    """Four rigid fingers at the axis ends, no preload: turning leaves every contact to
    first order, but the ellipse's long radius swings into the short axis's fingers. The
    exact overlaps confirm it: every small motion makes some finger penetrate."""
    grasp = _ellipse(30.0, 20.0)
    v = assess_stability(grasp)
    assert v.status == "immobilised at second order" and v.stable and v.order == 2
    assert v.dof == 1 and v.curvature > 0 and math.isinf(v.margin)
    assert "Rimon and Burdick" in v.reason and "stay pressed" not in v.reason
    rng = np.random.default_rng(1)
    poses = rng.normal(size=(3000, 3)) * np.array([1e-3, 1e-3, 1e-4])
    overlaps = [lambda p, c=c: contact_overlap(c, tuple(p)) for c in grasp.contacts]
    assert _blocked(overlaps, poses).all()
    # The curvature stiffness, independently: the best balance (the short axis's pair,
    # 1/2 N each) times the second derivative of its overlaps along the unit turn
    # (1 mm RMS at the contacts: dtheta = 1 / L).
    L = math.sqrt((2 * 30.0**2 + 2 * 20.0**2) / 4)
    h = 1e-3  # the overlaps' rounding, 1e-16 of 30 mm, over h^2, stays below 1e-6
    second = sum(0.5 * (contact_overlap(c, (0, 0, h / L)) + contact_overlap(c, (0, 0, -h / L)))
                 / h**2 for c in grasp.contacts[2:])
    np.testing.assert_allclose(v.curvature, second, rtol=1e-5)


def test_a_circle_turns_freely_at_second_order():
    v = assess_stability(_ellipse(20.0, 20.0))
    assert v.status == "marginal" and v.order == 2 and v.free_left == 1 and v.margin == 0.0
    assert abs(v.modes[2, 0]) > 0 and np.allclose(v.modes[:2, 0], 0.0)  # the turn
    assert "marginal at second order" in v.reason


def _held(axes, points, tips="pointed"):
    normals = ellipsoids.surface_geometry(axes[None], np.eye(3)[None], np.zeros((1, 3)),
                                          points[None])[0][0]
    return HeldEllipsoid(axes, np.eye(3), np.zeros(3), points, normals, (tips,) * 6,
                         np.ones(6), np.zeros(6), np.zeros(6))


def test_the_six_finger_ellipsoid_without_preload_is_immobilised_at_second_order():
    """Found: with every finger rigid and unloaded, K is 0 on the three free turns and the
    reason said 'positive definite only while the unloaded contacts stay pressed'. The
    contacts' curvature holds every turn; the exact compressions confirm it."""
    axes = np.array([30.0, 20.0, 12.0])
    points, _ = ellipsoids.axis_grasp(axes[None])
    g = ellipsoids.ellipsoid_grasp(axes[None], np.eye(3)[None], np.zeros((1, 3)), points, 0.0,
                                   INF, 0.0)
    v = assess_stability(g)
    assert v.status == "immobilised at second order" and v.stable and v.dof == 3
    assert "stay pressed" not in v.reason and v.curvature > 0
    held = _held(axes, points[0])
    rng = np.random.default_rng(2)
    poses = rng.normal(size=(300, 6)) * np.r_[[1e-3] * 3, [1e-4] * 3]
    assert all(max(float(s) for s in held.compressions(list(p))) > 0 for p in poses)
    # The best balance, independently: equal forces within each pair (1 N in all), the
    # second derivatives of the compressions along the free turns, a fine grid.
    J = sum(np.eye(3) * (p @ p) - np.outer(p, p) for p in points[0]) / 6
    turns = np.linalg.inv(np.linalg.cholesky(J)).T  # unit RMS contact motion
    h = 1e-4
    H = np.zeros((6, 3, 3))
    for i in range(3):
        for j in range(3):
            def at(a, b, i=i, j=j):
                pose = [0.0] * 6
                pose[3:] = list(a * h * turns[:, i] + b * h * turns[:, j])
                return np.array([float(s) for s in held.compressions(pose)])
            H[:, i, j] = (at(1, 1) - at(1, -1) - at(-1, 1) + at(-1, -1)) / (4 * h * h)
    def smallest(xy):
        x, y = np.clip(xy, 0, 1)
        if x + y > 1:
            return 1.0
        w = np.repeat([x, y, 1 - x - y], 2) / 2
        return -np.linalg.eigvalsh(np.einsum("j,jab->ab", w, H))[0]

    grid = [(x, y) for x in np.linspace(0, 1, 51) for y in np.linspace(0, 1, 51) if x + y <= 1]
    start = min(grid, key=smallest)
    best = -minimize(smallest, start, method="Nelder-Mead",
                     options={"xatol": 1e-10, "fatol": 1e-14}).fun
    # Central differences of the compressions (step 1e-4 mm) are good to about 1e-6.
    assert abs(v.curvature - best) <= 1e-5 * best


def test_a_sphere_without_preload_turns_freely():
    axes = np.array([20.0, 20.0, 20.0])
    points, _ = ellipsoids.axis_grasp(axes[None])
    g = ellipsoids.ellipsoid_grasp(axes[None], np.eye(3)[None], np.zeros((1, 3)), points, 0.0,
                                   INF, 0.0)
    v = assess_stability(g)
    assert v.status == "marginal" and v.free_left == 3 and v.margin == 0.0


# --- the defects, the words, the limits ---------------------------------------------------

def _all_families():
    return [(name, a) for name, arrays in families().items() for a in arrays]


@pytest.fixture(scope="module")
def sampled():
    return [(name, a, assess_many(a)) for name, a in _all_families()]


@pytest.mark.slow
def test_no_verdict_changes_but_undecided_ones(sampled):
    """Against the verdicts of the code before this test (unloaded_before.json, the same
    seeded samples): only 'undetermined' or 'marginal' change, to a decided status, or
    'stable' becomes 'immobilised' (stable too: the unloaded rigid contacts close the cone
    of motions that the loaded ones leave; before, they were left out)."""
    before = json.loads((HERE / "unloaded_before.json").read_text())
    changed, total = {}, 0
    start = {name: 0 for name in before}
    for name, grasps, v in sampled:
        old = before[name][start[name]:start[name] + len(grasps)]
        start[name] += len(grasps)
        for a, b in zip(old, v.status.tolist(), strict=True):
            total += 1
            if a != b:
                assert a in ("undetermined", "marginal") or (a, b) == ("stable",
                                                                     "immobilised"), (name, a, b)
                changed[(a, b)] = changed.get((a, b), 0) + 1
    assert total >= 5000 and all(start[n] == len(before[n]) for n in before)
    assert "undetermined" not in {b for _, b in changed}
    was = sum(s == "undetermined" for s in sum(before.values(), []))
    assert sum(n for (a, _), n in changed.items() if a == "undetermined") == was > 1500


@pytest.mark.slow
def test_no_positive_margin_beside_a_verdict_that_is_not_stable(sampled):
    """Found: an exactly unstable grasp printed the margin +0.0194 beside 'undetermined'."""
    for _, _, v in sampled:
        assert not np.any((v.margin > 0) & ~v.stable)
        assert np.all(np.isin(v.status, STATUSES))
        assert np.array_equal(v.stable, np.isin(v.status, STABLE_STATUSES))
        decided = v.order == 1
        assert np.all(np.where(decided & (v.status == "unstable"), v.margin < 0, True))


def test_two_unloaded_contacts_on_one_side_leave_the_grasp_free():
    """Before: 'undetermined' beside the two-sided test's margin +2.58 N/mm. Both below:
    the object can go up, leaving both, with zero stiffness: marginal, margin 0."""
    v = assess_stability(BUILT["two springs on one side"])
    assert v.status == "marginal" and v.margin == 0.0 and not v.pressed
    assert "unloaded contact(s) 3, 4" in v.reason and "zero to rounding" in v.reason


@pytest.mark.slow
def test_undetermined_grasps_that_are_unstable_say_so(sampled):
    """Found: an exactly unstable grasp printed a positive margin (+0.0194) beside
    'undetermined'. Every sampled grasp that was undetermined and is unstable has a
    negative margin, found on the piecewise energy, and a reason that says so."""
    before = json.loads((HERE / "unloaded_before.json").read_text())
    start = {name: 0 for name in before}
    found = 0
    for name, grasps, v in sampled:
        old = np.array(before[name][start[name]:start[name] + len(grasps)])
        start[name] += len(grasps)
        now = (old == "undetermined") & (v.status == "unstable")
        assert np.all(v.margin[now] < 0) and np.all(v.order[now] == 1)
        found += int(now.sum())
    assert found > 500
    v = assess_stability(BUILT["fig1 unstable, four"])
    assert v.status == "unstable" and v.margin < 0 and "not positive" in v.reason
    assert "pressing unloaded contact(s) 4, 7" in v.reason


def test_every_status_has_a_search_code():
    codes = verdict_codes(np.array(STATUSES))
    assert codes.tolist() == [1 if s in STABLE_STATUSES else -1 if s == "unstable" else 0
                              for s in STATUSES]
    with pytest.raises(ValueError, match="unknown verdict status"):
        verdict_codes(["undecided"])


def test_the_words_are_documented():
    """Every word the tool can print, in the README's list and in analyze --help."""
    import subprocess
    import sys

    readme = " ".join((HERE.parent.parent / "README.md").read_text().split())
    out = subprocess.run([sys.executable, "-m", "graspnb", "analyze", "--help"],
                         capture_output=True, text=True, check=True).stdout
    help_text = " ".join(out.split())
    for word in VERDICT_WORDS:
        assert f"`{word}`" in readme, word
        assert word in help_text, word


def test_faces_are_counted_and_too_many_refused():
    for u, r, d in ((2, 0, 3), (3, 2, 6), (8, 0, 6), (0, 6, 6)):
        assert face_states(u, r, d).shape[0] == count_faces(u, r, d)
    base = paper.fig1_grasp("ffp", distance=80.0).contacts
    many = list(base) + [Contact((40 * math.cos(a), 40 * math.sin(a)),
                                 (-math.cos(a), -math.sin(a)), INF, 0.0, 30.0, 0.0)
                         for a in np.linspace(0, 6, 14)]
    grasps = GraspArray.from_grasps([Grasp(many)] * 400)
    assert estimate_seconds(grasps) > MAX_SECONDS
    with pytest.raises(ValueError, match=r"would take about \d+ s, more than the 60 s"):
        assess_many(grasps)


@pytest.mark.slow
@pytest.mark.parametrize("u", [2, 5, 8])
def test_many_unloaded_contacts_are_decided(u):
    """Up to eight unloaded springs on a spatial grasp: decided, quickly."""
    axes, Q, points, tips, k, preload = _spatial_case(20 + u, u, rigid_share=0.0)
    g = ellipsoids.ellipsoid_grasp(axes, Q, np.zeros((len(axes), 3)), points, tips, k, preload)
    start = time.perf_counter()
    v = assess_many(g)
    assert time.perf_counter() - start < 30
    assert not np.any(v.status == "undetermined")
