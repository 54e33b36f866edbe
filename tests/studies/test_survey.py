"""The survey of random grasps: what it samples, how it counts, and the claims it supports."""

import math

import numpy as np
import pytest

from graspnb import assess_many, assess_stability
from graspnb.model.potential import grasp_potential
from graspnb.studies import concurrent, survey

CASES = [(tips, n) for n in (3, 4, 5) for tips in survey.TIPS]


def cross(a, b):
    """z of the cross product of planar vectors (numpy's 2-D cross is deprecated)."""
    a, b = np.asarray(a), np.asarray(b)
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


@pytest.fixture(scope="module")
def samples():
    """A few hundred grasps of every kind and both distributions, drawn once."""
    return {(tips, n, dist): survey.sample_grasps(tips, n, 300, seed=7, distribution=dist)
            for tips, n in CASES for dist in survey.DISTRIBUTIONS}


# --- Wilson interval --------------------------------------------------------------------

@pytest.mark.parametrize("successes, trials", [(0, 10), (3, 10), (10, 10), (517, 1000),
                                               (1, 200_000)])
def test_wilson_interval_solves_its_defining_equation(successes, trials):
    """Each end p of the interval satisfies (p_hat - p)^2 = z^2 p (1 - p) / n (or is 0, 1)."""
    low, high = survey.wilson_interval(successes, trials)
    p_hat, z = successes / trials, 1.959963984540054
    for p in (low, high):
        if p in (0.0, 1.0) and p == p_hat:
            continue
        assert (p_hat - p) ** 2 == pytest.approx(z * z * p * (1 - p) / trials, rel=1e-9)
    assert low <= p_hat <= high


def test_wilson_interval_is_symmetric():
    low, high = survey.wilson_interval(30, 100)
    low2, high2 = survey.wilson_interval(70, 100)
    assert (low, high) == pytest.approx((1 - high2, 1 - low2), rel=1e-12)


@pytest.mark.parametrize("args", [(-1, 10), (11, 10), (1, 0), (1.5, 10), (True, 10)])
def test_wilson_interval_rejects_bad_counts(args):
    with pytest.raises(ValueError, match="successes|trials"):
        survey.wilson_interval(*args)


# --- what is sampled ------------------------------------------------------------------

@pytest.mark.parametrize("tips, n", CASES)
@pytest.mark.parametrize("distribution", survey.DISTRIBUTIONS)
def test_sampled_grasps_balance_with_usable_preloads(samples, tips, n, distribution):
    s = samples[tips, n, distribution]
    g = s.grasps
    assert len(g) == 300 and g.n_contacts == n
    assert np.all(g.equilibrium_residual() < 1e-12)
    f = g.preload
    assert np.all(f.min(axis=1) >= survey.MIN_PRELOAD_RATIO * f.max(axis=1))
    np.testing.assert_allclose(f.mean(axis=1), survey.MEAN_PRELOAD, rtol=1e-12)
    assert np.all(np.isfinite(g.stiffness)) and np.all(g.stiffness > 0)
    if tips == "pointed":
        assert s.pointed.all()
    elif tips == "flat":
        assert not s.pointed.any()
    else:
        assert np.all(s.pointed.any(axis=1) & ~s.pointed.all(axis=1))


def _polygon(s, i):
    return s.polygons.vertices[i, : s.polygons.count[i]]


@pytest.mark.parametrize("tips, n", CASES)
def test_contacts_sit_on_the_boundary_as_described(samples, tips, n):
    """Pointed: on a face, pushing along its inward normal. Flat: at a distinct vertex,
    pushing inside its normal cone, so that the finger's face leaves the polygon on one side."""
    s = samples[tips, n, "uniform"]
    for i in range(40):
        V = _polygon(s, i)
        edges = np.roll(V, -1, axis=0) - V
        assert np.all(cross(edges, np.roll(edges, -1, axis=0)) > 0)  # convex, CCW
        for j in range(n):
            p, d = s.grasps.position[i, j], s.grasps.direction[i, j]
            if s.pointed[i, j]:
                rel = p - V
                on_line = np.abs(cross(edges, rel)) / np.linalg.norm(edges, axis=1)
                face = int(np.argmin(on_line))
                assert on_line[face] < 1e-9
                along = np.dot(rel[face], edges[face]) / np.dot(edges[face], edges[face])
                assert 0 <= along <= 1
                inward = np.array([-edges[face, 1], edges[face, 0]]) / np.linalg.norm(
                    edges[face])
                np.testing.assert_allclose(d, inward, atol=1e-12)
            else:
                assert np.min(np.linalg.norm(V - p, axis=1)) < 1e-12
                assert np.all((V - p) @ d >= -1e-9)
        flats = s.grasps.position[i][~s.pointed[i]]
        assert len({tuple(np.round(q, 9)) for q in flats}) == len(flats)


@pytest.mark.parametrize("tips", survey.TIPS)
def test_three_contacts_have_concurrent_lines_of_action(samples, tips):
    g = samples[tips, 3, "central"].grasps
    meet = concurrent.meeting_points(g)
    for j in range(3):
        offset = meet - g.position[:, j]
        miss = np.abs(cross(g.direction[:, j], offset))
        assert np.all(miss <= 1e-9 * (1 + np.linalg.norm(offset, axis=1)))


def test_same_seed_same_grasps_and_different_seed_different():
    a = survey.sample_grasps("mixed", 4, 200, seed=3)
    b = survey.sample_grasps("mixed", 4, 200, seed=3)
    c = survey.sample_grasps("mixed", 4, 200, seed=4)
    for name in ("position", "direction", "stiffness", "preload"):
        np.testing.assert_array_equal(getattr(a.grasps, name), getattr(b.grasps, name))
    assert not np.array_equal(a.grasps.position, c.grasps.position)


@pytest.mark.parametrize("tips", ["pointed", "mixed"])
def test_a_small_sample_follows_the_same_distribution_as_a_large_one(tips):
    # Regression: candidates were kept group by group of vertex count, so a sample cut
    # short in its last batch kept the polygons with few vertices (100 grasps: triangles
    # and squares only).
    small = np.concatenate([survey.sample_grasps(tips, 3, 50, seed=s).polygons.count
                            for s in range(30)])
    large = survey.sample_grasps(tips, 3, 5000, seed=99).polygons.count
    assert small.size == 1500
    # Means of about 1500 and 5000 vertex counts (sd about 1.7): 0.3 is over 5 standard errors.
    assert abs(small.mean() - large.mean()) < 0.3
    assert set(np.unique(small)) == set(survey.VERTEX_COUNTS)


def test_rigid_stiffness_is_infinite_in_both_directions():
    s = survey.sample_grasps("flat", 3, 50, seed=1, stiffness="rigid")
    assert np.all(np.isinf(s.grasps.stiffness)) and np.all(np.isinf(s.tangential_stiffness))


def test_the_two_distributions_differ():
    a = survey.sample_grasps("pointed", 4, 2000, seed=1, distribution="uniform")
    b = survey.sample_grasps("pointed", 4, 2000, seed=1, distribution="central")

    def aspect(s):
        V = s.polygons.vertices
        centred = V - V.mean(axis=1, keepdims=True)
        w = np.linalg.eigvalsh(np.einsum("mvi,mvj->mij", centred, centred))
        return np.sqrt(w[:, 1] / w[:, 0])

    assert np.median(aspect(b)) > 1.2 * np.median(aspect(a))
    assert np.median(b.grasps.stiffness) < 0.2 * np.median(a.grasps.stiffness)


# --- the batch verdict ----------------------------------------------------------------

@pytest.mark.parametrize("tips, n", CASES)
@pytest.mark.parametrize("stiffness", survey.STIFFNESSES)
def test_batch_verdicts_match_one_grasp_at_a_time(tips, n, stiffness):
    s = survey.sample_grasps(tips, n, 40, seed=11, stiffness=stiffness, distribution="central")
    batch = assess_many(s.grasps)
    for i in range(len(s.grasps)):
        assert assess_stability(s.grasps.grasp(i)).status == batch.status[i], i


def _potential_hessian(grasp, h=1e-4):
    """Central differences of the contact potential (graspnb.model.potential) at rest."""
    def V(q):
        return grasp_potential(grasp.contacts, q)

    H = np.zeros((3, 3))
    scale = np.array([1.0, 1.0, 1.0 / 30.0])  # rotations of about a contact's arm
    for a in range(3):
        for b in range(3):
            ea, eb = np.eye(3)[a] * h * scale[a], np.eye(3)[b] * h * scale[b]
            H[a, b] = (V(ea + eb) - V(ea - eb) - V(eb - ea) + V(-ea - eb)) / (
                4 * h * h * scale[a] * scale[b])
    return H


@pytest.mark.parametrize("tips, n", CASES)
def test_batch_verdicts_match_the_potential_hessian(tips, n):
    """An independent route: the sign of the contact potential's Hessian (finite differences),
    where the margin is clear of the differencing error."""
    s = survey.sample_grasps(tips, n, 30, seed=5, distribution="central")
    batch = assess_many(s.grasps)
    checked = 0
    for i in range(len(s.grasps)):
        H = _potential_hessian(s.grasps.grasp(i))
        w = np.linalg.eigvalsh(0.5 * (H + H.T) / np.array([1, 1, 30.0])[:, None]
                               / np.array([1, 1, 30.0])[None, :])
        if abs(w[0]) < 1e-4 * abs(w[-1]):
            continue
        assert (w[0] > 0) == bool(batch.stable[i]), i
        checked += 1
    assert checked >= 20


# --- the claims -------------------------------------------------------------------------

@pytest.mark.parametrize("n", (3, 4, 5))
@pytest.mark.parametrize("stiffness", survey.STIFFNESSES)
def test_pointed_tips_are_always_stable(n, stiffness):
    """Preload term about any interior point: sum F_i d_i > 0 (d_i: distance to face i)."""
    s = survey.sample_grasps("pointed", n, 2000, seed=2, stiffness=stiffness)
    assert assess_many(s.grasps).stable.all()


@pytest.mark.parametrize("stiffness", survey.STIFFNESSES)
def test_three_flat_fingers_are_never_stable(stiffness):
    s = survey.sample_grasps("flat", 3, 2000, seed=2, stiffness=stiffness)
    assert not assess_many(s.grasps).stable.any()


@pytest.mark.parametrize("distribution", survey.DISTRIBUTIONS)
def test_rigid_three_contacts_follow_the_sign_of_the_preload_moment(distribution):
    """Rigid, 3 contacts: stable iff sum sigma_i F_i s_i > 0 about the meeting point."""
    s = survey.sample_grasps("mixed", 3, 3000, seed=9, stiffness="rigid",
                             distribution=distribution)
    moment = concurrent.preload_rotational_stiffness(s.grasps, s.pointed)
    verdict = assess_many(s.grasps)
    clear = np.abs(moment) > 1e-9 * np.sum(s.grasps.preload, axis=1) * survey.OBJECT_SIZE
    assert clear.mean() > 0.99
    np.testing.assert_array_equal(verdict.stable[clear], moment[clear] > 0)


def test_four_rigid_contacts_are_immobilised():
    s = survey.sample_grasps("flat", 4, 500, seed=2, stiffness="rigid")
    assert np.all(assess_many(s.grasps).status == "immobilised")


# --- the survey and its counting ------------------------------------------------------

def test_survey_counts_and_is_reproducible():
    a = survey.survey("mixed", 3, samples=3000, seed=1)
    b = survey.survey("mixed", 3, samples=3000, seed=1)
    assert a.stable == b.stable and a.ci95 == b.ci95
    assert a.stable == a.statuses.get("stable", 0) + a.statuses.get("immobilised", 0)
    assert sum(a.statuses.values()) == 3000
    assert a.fraction == a.stable / 3000
    assert a.ci95 == survey.wilson_interval(a.stable, 3000)
    assert 0 < a.fraction < 1


def test_survey_does_not_depend_on_the_number_of_workers(monkeypatch):
    monkeypatch.setattr(survey, "CHUNK", 400)
    one = survey.survey("mixed", 4, samples=1000, seed=2, workers=1)
    two = survey.survey("mixed", 4, samples=1000, seed=2, workers=2)
    assert one.statuses == two.statuses


def test_survey_with_sticking_contacts():
    result = survey.survey("flat", 3, friction="stick", samples=2000, seed=1,
                           distribution="central")
    assert 0.2 < result.fraction < 1  # no longer never stable, not always either


@pytest.mark.parametrize("kwargs, name", [
    ({"tips": "round"}, "tips"), ({"contacts": 2}, "contacts"), ({"contacts": 3.0}, "contacts"),
    ({"friction": "slip"}, "friction"), ({"samples": 0}, "samples"), ({"seed": -1}, "seed"),
    ({"stiffness": "soft"}, "stiffness"), ({"distribution": "gauss"}, "distribution"),
    ({"workers": 0}, "workers")])
def test_survey_rejects_bad_arguments(kwargs, name):
    with pytest.raises(ValueError, match=name):
        survey.survey(**{"samples": 10, **kwargs})


def test_survey_module_imports_no_sympy():
    import ast
    import inspect

    tree = ast.parse(inspect.getsource(survey))
    top = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
    names = [a.name for n in top for a in n.names] + [n.module or "" for n in top
                                                      if isinstance(n, ast.ImportFrom)]
    assert not any("sympy" in name or name == "friction" for name in names)
    assert math.isfinite(survey.OBJECT_SIZE)


# --- the command line -----------------------------------------------------------------

def run_cli(*args):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "graspnb", *args], capture_output=True,
                          text=True, timeout=300)


def test_survey_command_json():
    import json

    out = run_cli("survey", "--tips", "flat", "--contacts", "4", "--samples", "3000", "--seed",
                  "5", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert {"tips", "contacts", "friction", "samples", "stable", "fraction", "ci95",
            "seconds"} <= set(data)
    assert (data["tips"], data["contacts"], data["friction"], data["samples"]) == (
        "flat", 4, "none", 3000)
    again = survey.survey("flat", 4, "none", 3000, seed=5)
    assert data["stable"] == again.stable and data["ci95"] == list(again.ci95)
    assert data["fraction"] == again.fraction and data["seconds"] > 0


def test_survey_command_text_and_friction():
    out = run_cli("survey", "--friction", "stick", "--samples", "500", "--workers", "1")
    assert out.returncode == 0, out.stderr
    assert "mixed tips, 3 contacts, friction stick" in out.stdout and "Wilson" in out.stdout


@pytest.mark.parametrize("args, word", [
    (["--tips", "round"], "tips"), (["--contacts", "2"], "contacts"),
    (["--samples", "0"], "samples"), (["--seed", "x"], "seed"),
    (["--friction", "slip"], "friction"), (["--workers", "0"], "workers")])
def test_survey_command_rejects_bad_arguments(args, word):
    out = run_cli("survey", *args)
    assert out.returncode == 2 and word in out.stderr and len(out.stderr.splitlines()) == 1


def test_analyze_command_with_sticking_contacts(tmp_path):
    import json

    text = (tmp_path / "pinch.toml")
    body = "\n".join(f"""
[[contact]]
point = [{x}, 0.0]
normal = [{-x / 20.0}, 0.0]
finger_radius = 0.0
object_radius = inf
stiffness = 30.0
preload = 3.0
friction = "stick"
tangential_stiffness = 0.16
""" for x in (-20.0, 20.0))
    text.write_text(body)
    out = run_cli("analyze", str(text), "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["stable"] is True and report["sticking_contacts"] == [1, 2]


# --- the chapter's figures ------------------------------------------------------------

def test_plot_survey_draws_one_series_per_tip_kind_with_intervals():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from graspnb import plotting

    results = [survey.survey(tips, n, samples=300, seed=1) for tips in survey.TIPS
               for n in (3, 4)]
    ax = plotting.plot_survey(results)
    assert len(ax.containers) == 3  # one errorbar per kind of tip
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == list(survey.TIPS)
    line = ax.containers[0].lines[0]
    np.testing.assert_allclose(line.get_ydata(), [r.fraction for r in results[:2]])
    plt.close(ax.figure)


def test_plot_sampled_grasp_and_box_threshold():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from graspnb import plotting

    s = survey.sample_grasps("mixed", 3, 1, seed=0)
    V = s.polygons.vertices[0, : s.polygons.count[0]]
    ax = plotting.plot_sampled_grasp(V, s.grasps.position[0], s.grasps.direction[0],
                                     s.pointed[0], meet=concurrent.meeting_points(s.grasps)[0])
    assert len(ax.patches) >= 1 + 3 + 3  # polygon, fingers, force arrows
    plt.close(ax.figure)
    ax = plotting.plot_box_threshold([0.0, 0.1], [20.0, 6.67], simulated=[(0.1, 6.67)],
                                     half_width=20.0)
    assert ax.get_ylim()[0] == 0.0 and len(ax.get_legend().get_texts()) == 4
    plt.close(ax.figure)
