"""Balancing preloads from the geometry (graspnb.model.balance), planar and spatial.

The checks build their own wrench matrix (moments about the origin, another point and
scale than the package's) and their own linear program (inequality rows, not the
package's bounds), so that they share no code with what they check.
"""

import math
import time

import numpy as np
import pytest
from scipy.optimize import linprog, lsq_linear, minimize

from graspnb.model import balance as model
from graspnb.model.balance import balancing_preloads, wrench_matrix
from graspnb.studies import paper

#: Positive balances the LP calls existing (or not) by more than this share.
CLEAR = 1e-7


def own_wrench(p, n):
    """(3 or 6, k): forces and moments about the origin divided by the largest |p|."""
    p, n = np.asarray(p, float), np.asarray(n, float)
    u = n / np.linalg.norm(n, axis=1)[:, None]
    size = max(float(np.abs(p).max()), 1.0)
    if p.shape[1] == 2:
        moment = (p[:, 0] * u[:, 1] - p[:, 1] * u[:, 0])[None] / size
    else:
        moment = np.cross(p, u).T / size
    return np.vstack([u.T, moment])


def own_max_min_share(W):
    """Largest t with W F = 0, sum F = 1, F_i >= t (-inf: no F with sum 1 balances)."""
    m, k = W.shape
    result = linprog(np.r_[np.zeros(k), -1.0],
                     A_eq=np.vstack([np.c_[W, np.zeros(m)], np.r_[np.ones(k), 0.0]]),
                     b_eq=np.r_[np.zeros(m), 1.0], A_ub=np.c_[-np.eye(k), np.ones(k)],
                     b_ub=np.zeros(k), bounds=[(None, None)] * k + [(None, 1.0)],
                     method="highs")
    return -result.fun if result.status == 0 else -math.inf


def relative(W, F):
    return float(np.linalg.norm(W @ F)) / float(np.sum(F))


def check_least_change(W, F, R, floor, fixed=None):
    """KKT of min |F - R| with W F = 0, the scale, F >= floor: F - R = W^T y + a s + mu
    with mu >= 0, and mu = 0 where F is above the floor (a bounded least squares finds
    y, a and mu; its residual must vanish)."""
    k = len(F)
    s = np.ones(k) if fixed is None else np.eye(k)[fixed]
    at = F <= floor * (1 + 1e-9) + 1e-300
    if fixed is not None:
        at[fixed] = False
    basis = np.c_[W.T, s, np.eye(k)[:, at]]  # y, a free; mu >= 0
    lower = np.r_[np.full(W.shape[0] + 1, -np.inf), np.zeros(int(at.sum()))]
    fit = lsq_linear(basis, F - R, bounds=(lower, np.inf), method="bvls", tol=1e-14)
    size = float(np.abs(R).max() + np.abs(F).max())
    assert np.abs(basis @ fit.x - (F - R)).max() <= 1e-9 * size, "not a KKT point"
    assert F.min() >= floor * (1 - 1e-12)
    assert relative(W, F) <= 1e-9


def slsqp_least_change(W, R, total, floor):
    k = len(R)
    _, s, Vt = np.linalg.svd(W, full_matrices=False)
    W = Vt[: int(np.sum(s > 1e-10 * s[0]))]  # independent rows: SLSQP needs them
    result = minimize(lambda F: 0.5 * np.sum((F - R) ** 2), np.full(k, total / k),
                      jac=lambda F: F - R, method="SLSQP",
                      constraints=[{"type": "eq", "fun": lambda F: W @ F, "jac": lambda F: W},
                                   {"type": "eq", "fun": lambda F: np.sum(F) - total,
                                    "jac": lambda F: np.ones(k)}],
                      bounds=[(floor, None)] * k, options={"ftol": 1e-15, "maxiter": 1000})
    assert result.success, result.message
    return result.x


def random_grasp(rng, d, k):
    """A geometry from one of several families: balances often, sometimes, never."""
    kind = rng.choice(4, p=[0.3, 0.15, 0.35, 0.2])
    if kind == 0:  # normals roughly towards an interior point
        p = rng.uniform(-40, 40, (k, d))
        n = rng.uniform(-10, 10, d) - p
        n = n / np.linalg.norm(n, axis=1)[:, None] + rng.normal(0, 0.3, (k, d))
    elif kind == 1:  # any normals
        p = rng.uniform(-40, 40, (k, d))
        n = rng.normal(size=(k, d))
    elif kind == 2:  # lines through one point (in one plane for three in space)
        q = rng.uniform(-10, 10, d)
        n = rng.normal(size=(k, d))
        if d == 3 and k == 3:
            n[:, 2] = 0.0
        n /= np.linalg.norm(n, axis=1)[:, None]
        p = q - rng.uniform(10, 40, k)[:, None] * n
    else:  # a spatial grasp in one plane, or planar pairs of opposed fingers
        if d == 3:
            p2 = rng.uniform(-40, 40, (k, 2))
            n2 = -p2 / np.linalg.norm(p2, axis=1)[:, None] + rng.normal(0, 0.3, (k, 2))
            p, n = np.c_[p2, np.zeros(k)], np.c_[n2, np.zeros(k)]
        else:
            n = rng.normal(size=(k, d))
            n[1::2] = -n[0::2][: k // 2]
            p = rng.uniform(-40, 40, (k, d))
            p[1::2] = p[0::2][: k // 2] - rng.uniform(5, 40, (k // 2, 1)) * n[1::2]
    return p, n


@pytest.mark.slow
@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("k", [3, 4, 5, 6, 7, 8])
def test_a_positive_balance_is_found_whenever_one_exists(d, k):
    """Found: only two projections were tried, and 8 % of the refusals of random 5-contact
    grasps had positive balances. 170 grasps per dimension and count: 1020 in each."""
    rng = np.random.default_rng(1000 * d + k)
    agree = {"positive": 0, "none": 0, "borderline": 0}
    for draw in range(170):
        p, n = random_grasp(rng, d, k)
        given = rng.uniform(0.5, 5.0, k)
        found = balancing_preloads(p, n, given, total=10.0)
        W = own_wrench(p, n)
        t = own_max_min_share(W)
        if abs(t) <= CLEAR:
            agree["borderline"] += 1
            assert found.preloads is not None and found.unloaded, found.reason  # a pinch+1
            continue
        positive = found.preloads is not None and not found.unloaded
        assert positive == (t > CLEAR), (draw, t, found.reason)
        if not positive:
            agree["none"] += 1
            continue
        agree["positive"] += 1
        F = found.preloads
        assert relative(W, F) <= 1e-9 and F.min() > 0
        assert np.sum(F) == pytest.approx(10.0, rel=1e-12)
        assert found.residual <= 1e-9
        R = given * 10.0 / given.sum()
        np.testing.assert_allclose(found.reference, R, rtol=1e-12)
        check_least_change(W, F, R, found.floor)
        if draw % 4 == 0 and found.freedom > 1:
            np.testing.assert_allclose(F, slsqp_least_change(W, R, 10.0, found.floor),
                                       atol=1e-6 * 10.0)
    assert agree["positive"] >= 10 and agree["none"] >= 10, agree


def test_five_contacts_that_balance_are_not_refused():
    """Found: "no positive preloads balance ... contact 2 would have to pull" for a grasp
    whose balances are all positive in a 2-dimensional family."""
    p = [[-37.0, 30.1], [-2.6, 3.8], [-14.2, 20.1], [-38.0, -10.2], [-37.6, -30.2]]
    n = [[0.979, -0.205], [-0.548, -0.837], [-0.9, 0.436], [-0.989, -0.149], [0.697, -0.717]]
    W = own_wrench(p, n)
    assert own_max_min_share(W) > 0.04  # every contact can carry 4 % of the total
    found = balancing_preloads(p, n)
    assert found.preloads is not None and found.preloads.min() > 0 and found.freedom == 2
    assert relative(W, found.preloads) <= 1e-12 and sum(found.preloads) == pytest.approx(5.0)
    check_least_change(W, found.preloads, np.ones(5), found.floor)


def test_fig1_preloads_are_equal():
    g = paper.fig1_grasp("ffp", distance=50.0)
    found = balancing_preloads([c.position for c in g.contacts],
                               [c.direction for c in g.contacts], fix=(2, 3.0))
    np.testing.assert_allclose(found.preloads, 3.0, rtol=1e-12)
    assert found.freedom == 1 and found.preloads[2] == 3.0


@pytest.mark.parametrize("d", [2, 3])
def test_the_balance_is_the_same_in_every_frame_and_unit(d):
    rng = np.random.default_rng(5)
    p = rng.uniform(-30, 30, (20, d))
    n = -p / np.linalg.norm(p, axis=1)[:, None] + rng.normal(0, 0.1, (20, d))
    found = balancing_preloads(p, n, total=10.0)
    assert found.preloads is not None and not found.unloaded
    R = np.linalg.qr(rng.normal(size=(d, d)))[0]
    moved = balancing_preloads(1e-3 * (p @ R.T) + 1e3, 7.0 * n @ R.T, total=10.0)
    np.testing.assert_allclose(moved.preloads, found.preloads, rtol=1e-8)
    np.testing.assert_allclose(wrench_matrix(p, n) @ found.preloads, 0.0, atol=1e-12)


def test_the_wrench_matrix_has_3_rows_in_the_plane_and_6_in_space():
    W2 = wrench_matrix([[1.0, 0.0], [-1.0, 0.0]], [[-2.0, 0.0], [0.0, 3.0]])
    np.testing.assert_allclose(W2, [[-1, 0], [0, 1], [0, -1]], atol=1e-15)
    W3 = wrench_matrix([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    assert W3.shape == (6, 2)
    np.testing.assert_allclose(W3[3:, 0], [0, 0, 1]) and np.testing.assert_allclose(
        W3[3:, 1], [0, 1, 0])


#: Lines through (3, 7) typed with six digits, and preloads that `analyze` accepts
#: (relative residual 4.0e-7 < 1e-6): the smallest singular value is 6.7e-7.
HAND_POINTS = [[25.0, 35.0], [-35.0, 4.0], [23.0, 1.0]]
HAND_NORMALS = [[-0.617822, -0.786318], [0.996898, 0.078702], [-0.957826, 0.287348]]
HAND_PRELOADS = [1.60597, 4.130709, 3.26332]


def test_six_digit_concurrent_lines_balance_to_the_file_tolerance():
    """Found: refused (a singular value of 6.7e-7 is not zero to 1e-9) though `analyze`
    accepts the file, with "pairs meet: 1&2 at (3, 7), 1&3 at (3, 7), 2&3 at (3, 7)"."""
    W = own_wrench(HAND_POINTS, HAND_NORMALS)
    assert relative(W, np.array(HAND_PRELOADS)) < 1e-6
    found = balancing_preloads(HAND_POINTS, HAND_NORMALS, HAND_PRELOADS, tolerance=1e-6)
    assert found.freedom == 1 and found.residual < 0.5e-6
    np.testing.assert_allclose(found.preloads, HAND_PRELOADS, rtol=1e-6)
    # To a tighter tolerance the lines miss, and the message says by how much.
    tight = balancing_preloads(HAND_POINTS, HAND_NORMALS, HAND_PRELOADS, tolerance=1e-9)
    assert tight.preloads is None and "do not meet in one point" in tight.reason
    points = [part.split(")")[0] for part in tight.reason.split(" at (")[1:]]
    assert len(set(points)) == 3, tight.reason  # three different points, never (3, 7) thrice
    assert "at least 2.89e-05 mm from the third line" in tight.reason


def test_lines_that_meet_to_the_tolerance_balance_and_the_advice_is_right():
    # Line 3 moved 1e-3 mm off the point where 1 and 2 meet.
    p = np.array([[-30.0, 0.0], [30.0, 0.0], [1e-3, 30.0]])
    n = np.array([[1.0, 1.0], [-1.0, 1.0], [0.0, -1.0]])
    refused = balancing_preloads(p, n, tolerance=1e-6)
    assert refused.preloads is None
    enough = float(refused.reason.split("a tolerance of ")[1].split(" ")[0])
    accepted = balancing_preloads(p, n, tolerance=enough)
    assert accepted.preloads is not None and accepted.residual <= enough
    assert balancing_preloads(p, n, tolerance=enough * 0.9).preloads is None


def test_given_preloads_that_balance_to_the_tolerance_are_kept():
    """Where the smallest singular value is just above the tolerance but the given
    preloads balance within it (so `analyze` accepts them), they are not refused."""
    # Line 3 misses the point (0, 30) where lines 1 and 2 meet by 8e-5 mm.
    p = np.array([[-30.0, 0.0], [30.0, 0.0], [0.0, 40.0]])
    n = np.array([[1.0, 1.0], [-1.0, 1.0], [8e-6, -1.0]])
    W = own_wrench(p, n)
    v = np.linalg.svd(model.wrench_matrix(p, n))[2][-1]
    given = np.abs(v) / np.abs(v).sum() * 9.0
    sigma = np.linalg.svd(model.wrench_matrix(p, n))[1][-1]
    residual = model._residual(model.wrench_matrix(p, n), given, 2)
    assert 1e-6 < sigma and residual <= 1e-6, (sigma, residual)
    found = balancing_preloads(p, n, given, tolerance=1e-6)
    assert found.preloads is not None and "already balance to the tolerance" in found.reason
    np.testing.assert_allclose(found.preloads, given, rtol=1e-12)
    assert relative(W, found.preloads) < 2e-6


def test_three_lines_that_miss_have_no_balance():
    found = balancing_preloads([[-1, 0], [1, 0], [0.1, 1]], [[1, 1], [-1, 1], [0, -1]])
    assert found.preloads is None and "do not meet in one point" in found.reason
    assert "1&2 at (0, 1), 1&3 at (0.1, 1.1)" in found.reason


def test_a_contact_that_must_pull_is_named():
    found = balancing_preloads([[-30, 0], [30, 0], [0, 30]], [[1, 1], [-1, 1], [0, 1]])
    assert found.preloads is None and "contact(s) 3 to pull" in found.reason


def test_forces_that_all_push_one_way_say_which_way():
    p = [[0.0, 0.0], [0.0, 10.0], [5.0, 5.0], [-5.0, 2.0], [3.0, -4.0]]
    n = [[1.0, 0.1], [1.0, -0.2], [0.8, 0.3], [1.0, 0.0], [0.9, 0.5]]
    found = balancing_preloads(p, n)
    assert found.preloads is None and "all push the object the same way" in found.reason
    assert "the motion that moves it along (" in found.reason
    spatial = balancing_preloads([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1],
                                  [2, 0, 1], [0, 2, 2], [1, 2, 0]], [[0, 0, 1]] * 8)
    assert spatial.preloads is None and "same way" in spatial.reason


def test_two_forces_must_be_opposed_along_one_line():
    found = balancing_preloads([[0, 0], [10, 1]], [[1, 0], [-1, 0]])
    assert found.preloads is None and "opposed along one line" in found.reason
    assert "1 mm off contact 1's line" in found.reason
    ok = balancing_preloads([[0, 0, 0], [10, 0, 0]], [[1, 0, 0], [-1, 0, 0]], [1.0, 3.0])
    np.testing.assert_allclose(ok.preloads, [2.0, 2.0])
    assert "one force cannot balance" in balancing_preloads([[0, 0]], [[1, 0]]).reason


def test_the_floor_keeps_every_contact_pressing():
    """Two opposed pairs: the least change from (5, 5, 0, 0) would unload pair 3-4 while
    positive balances exist; the floor (1 % of the mean) keeps them pressing."""
    p = [[-10.0, 0.0], [10.0, 0.0], [0.0, -10.0], [0.0, 10.0]]
    n = [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]]
    found = balancing_preloads(p, n, [5.0, 5.0, 0.0, 0.0])
    assert found.floor == pytest.approx(0.025) and found.at_floor == (2, 3)
    np.testing.assert_allclose(found.preloads, [4.975, 4.975, 0.025, 0.025], rtol=1e-12)
    assert found.unloaded == () and "held at the floor" in found.reason
    check_least_change(own_wrench(p, n), found.preloads, np.array([5.0, 5, 0, 0]),
                       found.floor)


def test_contacts_no_balance_can_load_are_unloaded_and_named():
    # A pinch along x and a third finger across it, typed to six digits.
    p = [[-10.0, 0.0], [10.0, 0.0], [0.0, 10.0]]
    n = [[1.0, 0.0], [-1.0, 1e-7], [0.0, -1.0]]
    found = balancing_preloads(p, n, tolerance=1e-6)
    assert found.unloaded == (2,) and found.preloads[2] == 0.0
    np.testing.assert_allclose(found.preloads, [1.5, 1.5, 0.0], rtol=1e-6)
    assert "contact(s) 3 unloaded" in found.reason and found.residual <= 1e-6
    # The same in space: two opposed pairs and a fifth finger along one of them.
    p3 = [[-10, 0, 0], [10, 0, 0], [0, -10, 0], [0, 10, 0], [0, 0, 10]]
    n3 = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, -1]]
    spatial = balancing_preloads(p3, n3, [1.0, 2.0, 3.0, 4.0, 5.0])
    assert spatial.unloaded == (4,)
    # The pairs equal, the least change from (1, 2, 3, 4) with the total 15 kept.
    np.testing.assert_allclose(spatial.preloads, [2.75, 2.75, 4.75, 4.75, 0.0], rtol=1e-12)
    # A fixed contact that no balance loads cannot keep its preload.
    fixed = balancing_preloads(p, n, fix=(2, 1.0), tolerance=1e-6)
    assert fixed.preloads is None and "contact 3 is unloaded in every balance" in fixed.reason


@pytest.mark.parametrize("d", [2, 3])
def test_fix_and_total_set_the_scale(d):
    rng = np.random.default_rng(11 + d)
    p = rng.uniform(-30, 30, (20, d))
    n = -p / np.linalg.norm(p, axis=1)[:, None] + rng.normal(0, 0.1, (20, d))
    given = rng.uniform(1, 4, 20)
    fixed = balancing_preloads(p, n, given, fix=(3, 2.5))
    assert fixed.preloads[3] == 2.5 and fixed.preloads.min() > 0
    check_least_change(own_wrench(p, n), fixed.preloads, given * 2.5 / given[3],
                       fixed.floor, fixed=3)
    total = balancing_preloads(p, n, given, total=7.0)
    assert np.sum(total.preloads) == pytest.approx(7.0, rel=1e-13)
    default = balancing_preloads(p, n, given)
    assert np.sum(default.preloads) == pytest.approx(given.sum(), rel=1e-13)


@pytest.mark.parametrize("d", [2, 3])
def test_ten_thousand_contacts_in_bounded_time(d):
    rng = np.random.default_rng(d)
    p = rng.normal(0, 30, (10_000, d))
    n = -p / np.linalg.norm(p, axis=1)[:, None] + rng.normal(0, 0.3, (10_000, d))
    start = time.perf_counter()
    found = balancing_preloads(p, n, rng.uniform(1, 5, 10_000), tolerance=1e-6)
    assert time.perf_counter() - start < 10.0
    assert found.preloads.min() > 0 and relative(own_wrench(p, n), found.preloads) < 1e-12


@pytest.mark.parametrize("kwargs, words", [
    ({"position": [[0, 0]], "direction": [[1, 0], [0, 1]]}, "direction must have the shape"),
    ({"position": [[0, 0, 0, 0]], "direction": [[1, 0, 0, 0]]}, "position must have shape"),
    ({"position": [], "direction": []}, "position must have shape"),
    ({"position": [[0, np.nan]], "direction": [[1, 0]]}, "position must not be nan"),
    ({"position": [[0, np.inf]], "direction": [[1, 0]]}, r"position\[0\] must be finite"),
    ({"position": [[0, 0]], "direction": [[0, 0]]}, r"direction\[0\] must not be zero"),
    ({"position": [[0, 0]], "direction": [[np.inf, 0]]}, r"direction\[0\] must be finite"),
    ({"position": [["a", 0]], "direction": [[1, 0]]}, "position must be an array of real"),
    ({"position": [[1e200, 0]], "direction": [[1, 0]]}, "at most 1e150 mm"),
    ({"preloads": [1, 2]}, r"preloads must have shape \(3,\)"),
    ({"preloads": [1, -2, 3]}, r"preloads\[1\] must be finite and >= 0"),
    ({"preloads": [1, np.nan, 3]}, "preloads must not be nan"),
    ({"fix": (0, 1.0), "total": 3.0}, "fix or total"),
    ({"fix": (3, 1.0)}, r"fix\[0\] \(the contact, from 0\) must be an integer >= 0 and <= 2"),
    ({"fix": (True, 1.0)}, r"fix\[0\]"),
    ({"fix": (0, 0.0)}, r"fix\[1\] \(its preload \[N\]\) must be > 0"),
    ({"fix": 1}, "fix must be"),
    ({"total": -1.0}, r"total \[N\] must be > 0"),
    ({"total": math.inf}, r"total \[N\] must be finite"),
    ({"tolerance": 1.0}, r"tolerance must be in \[0, 1\)"),
    ({"tolerance": -1e-3}, "tolerance must be >= 0"),
])
def test_bad_input_is_named(kwargs, words):
    args = {"position": [[-1, 0], [1, 0], [0, 1]], "direction": [[1, 1], [-1, 1], [0, -1]]}
    with pytest.raises(ValueError, match=words):
        balancing_preloads(**(args | kwargs))


def test_too_many_contacts_are_refused_with_an_estimate():
    k = model.MAX_CONTACTS + 1
    with pytest.raises(ValueError, match=r"at most 100000 .* would take about \d+ s"):
        balancing_preloads(np.zeros((k, 2)), np.ones((k, 2)))


@pytest.mark.parametrize("scale", [1e-50, 1.0, 1e50])
def test_the_reason_for_no_balance_reads_at_every_scale(scale):
    """Found: at 1e-50 mm the meeting points printed as (-0.000000000000000, ...), at 1e50
    as 52-digit integers. They are printed with significant digits enough to differ."""
    p = np.array([[-1.0, 0.0], [1.0, 0.0], [0.1, 2.0]]) * scale
    n = np.array([[1.0, 1.0], [-1.0, 1.0], [0.0, -1.0]])
    reason = balancing_preloads(p, n).reason
    assert "1&2 at (0, " in reason and "1&3 at (" in reason
    assert "0.00000" not in reason and "e+" in reason if scale > 1 else True
    assert max(len(word) for word in reason.split()) < 30
