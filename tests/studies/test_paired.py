"""The paired survey: geometries on curved objects, every tip at the same points, counts."""

import math

import numpy as np
import pytest

from graspnb import assess_many
from graspnb.studies import paired
from graspnb.studies.objects import FAMILIES, SIZE


@pytest.fixture(scope="module", params=FAMILIES)
def geometry(request):
    return paired.sample_geometry(request.param, 3, 400, seed=5)


def frame(geometry):
    """Contact points and outward normals in each object's own frame (turned back)."""
    turn = geometry.objects.parameters["turn"]
    if np.ndim(turn) == 2:
        turn = turn[:, 0]
    c, s = np.cos(-turn)[:, None], np.sin(-turn)[:, None]

    def back(v):
        return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)

    return back(geometry.position), back(-geometry.direction)


def test_contacts_lie_on_the_boundary_with_its_normal_and_curvature(geometry):
    q = geometry.objects.parameters
    family = geometry.objects.family
    if family in ("polygon", "rounded"):
        # On a face line of the object with that face's normal, or on a rounding arc.
        V, count = q["vertices"], q["count"]
        p, n = geometry.position, geometry.direction
        gap = np.sum((V[:, None] - p[:, :, None]) * n[:, :, None], axis=-1)
        valid = np.arange(V.shape[1])[None, None] < count[:, None, None]
        on_face = np.min(np.where(valid, np.abs(gap), np.inf), axis=-1) < 1e-9
        assert np.all(np.where(valid, gap, 0.0) >= -1e-9 - (family == "rounded") * SIZE)
        on_face &= np.isinf(geometry.object_radius)
        centre = p + geometry.object_radius[..., None] * n
        near = np.min(np.hypot(*(centre[:, :, None] - q["centre"][:, None]).transpose(
            3, 0, 1, 2)), axis=-1)
        on_arc = np.isfinite(geometry.object_radius) & (near < 1e-9)
        assert np.all(on_face | on_arc)
        if family == "polygon":
            assert np.all(on_face)
        return
    p, out = frame(geometry)
    if family == "ellipse":
        a, b = q["a"][:, None], q["b"][:, None]
        np.testing.assert_allclose((p[..., 0] / a) ** 2 + (p[..., 1] / b) ** 2, 1.0, rtol=1e-9)
        gradient = np.stack([p[..., 0] / a**2, p[..., 1] / b**2], axis=-1)
        expected = gradient / np.hypot(gradient[..., 0], gradient[..., 1])[..., None]
        np.testing.assert_allclose(out, expected, atol=1e-9)
        t = np.arctan2(p[..., 1] / b, p[..., 0] / a)
        radius = (a**2 * np.sin(t) ** 2 + b**2 * np.cos(t) ** 2) ** 1.5 / (a * b)
        np.testing.assert_allclose(geometry.object_radius, radius, rtol=1e-9)
    elif family == "superellipse":
        a, b, e = q["a"][:, None], q["b"][:, None], q["p"][:, None]
        np.testing.assert_allclose(np.abs(p[..., 0] / a) ** e + np.abs(p[..., 1] / b) ** e, 1.0,
                                   rtol=1e-9)
        g = np.stack([np.sign(p[..., 0]) * np.abs(p[..., 0] / a) ** (e - 1) / a,
                      np.sign(p[..., 1]) * np.abs(p[..., 1] / b) ** (e - 1) / b], axis=-1)
        np.testing.assert_allclose(out, g / np.hypot(g[..., 0], g[..., 1])[..., None],
                                   atol=1e-8)
    else:  # smooth: p . u = h(phi) and rho = h + h'' at the normal's angle phi
        phi = np.arctan2(out[..., 1], out[..., 0])
        k = np.arange(2, 6)
        h = q["R"][:, None] + np.sum(q["a"][:, None] * np.cos(k * phi[..., None])
                                     + q["b"][:, None] * np.sin(k * phi[..., None]), axis=-1)
        d2h = -np.sum(k**2 * (q["a"][:, None] * np.cos(k * phi[..., None])
                              + q["b"][:, None] * np.sin(k * phi[..., None])), axis=-1)
        np.testing.assert_allclose(np.sum(p * out, axis=-1), h, rtol=1e-9)
        np.testing.assert_allclose(geometry.object_radius, h + d2h, rtol=1e-9)


def test_preloads_are_positive_usable_and_balance(geometry):
    f, p, n = geometry.preload, geometry.position, geometry.direction
    assert np.all(f > 0) and np.all(f.min(axis=1) >= 0.01 * f.max(axis=1) * (1 - 1e-12))
    np.testing.assert_allclose(f.mean(axis=1), 3.0)
    force = np.sum(f[..., None] * n, axis=1)
    moment = np.sum(f * (p[..., 0] * n[..., 1] - p[..., 1] * n[..., 0]), axis=1)
    scale = np.sum(f, axis=1) * SIZE
    assert np.all(np.abs(force).max(axis=1) < 1e-9 * np.sum(f, axis=1))
    assert np.all(np.abs(moment) < 1e-9 * scale)
    assert np.all(geometry.stiffness > 0) and np.all(np.isfinite(geometry.stiffness))
    indentation = f.mean(axis=1, keepdims=True) / geometry.stiffness
    assert np.all((indentation > 0.03 - 1e-9) & (indentation < 3.0 + 1e-9))


@pytest.mark.parametrize("family", ["ellipse", "rounded", "smooth"])
def test_more_contacts_balance_too(family):
    g = paired.sample_geometry(family, 5, 200, seed=2)
    f, p, n = g.preload, g.position, g.direction
    assert np.all(f > 0)
    np.testing.assert_allclose(np.sum(f[..., None] * n, axis=1), 0.0, atol=1e-9 * 15)
    moment = np.sum(f * (p[..., 0] * n[..., 1] - p[..., 1] * n[..., 0]), axis=1)
    np.testing.assert_allclose(moment, 0.0, atol=1e-9 * 15 * SIZE)


def test_tips_that_cannot_touch_are_counted_not_dropped():
    g = paired.sample_geometry("polygon", 3, 100, seed=1)
    valid, grasps = g.grasps(math.inf)  # a flat finger on a straight face: no single point
    assert not valid.any() and grasps is None
    valid, grasps = g.grasps(0.0)
    assert valid.all() and len(grasps) == 100
    result = paired.paired_survey("polygon", 3, 300, seed=1, tip_radii=(2.0,))
    assert result.tips["flat"] == {"stable": 0, "touching": 0, "cannot_touch": 300,
                                   "fraction": None, "ci95": None}
    # The paper's limit case is a theorem: a sharp tip on a face is always stable.
    assert result.tips["pointed"]["stable"] == 300


def direct_codes(family, samples, seed, radii, friction="none", springs="uniform"):
    """The survey's chunks drawn again, every shape judged by assess_many on its own."""
    codes = []
    sizes = [paired.CHUNK] * (samples // paired.CHUNK) + [samples % paired.CHUNK] * bool(
        samples % paired.CHUNK)
    for i, size in enumerate(sizes):
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i,)))
        geometry = paired.sample_geometry(family, 3, size, rng, springs)
        rows = np.full((len(radii), size), -1)
        for j, radius in enumerate(radii):
            valid, grasps = geometry.grasps(radius, friction)
            if grasps is not None:
                if friction == "stick":
                    from graspnb.model.friction import assess_sticking
                    verdict = assess_sticking(grasps, geometry.tangential_stiffness[valid])
                else:
                    verdict = assess_many(grasps)
                rows[j, valid] = verdict.stable
        codes.append(rows)
    return np.concatenate(codes, axis=1)


@pytest.mark.parametrize("family, friction", [("smooth", "none"), ("ellipse", "none"),
                                              ("rounded", "stick")])
def test_counts_match_a_direct_count(monkeypatch, family, friction):
    monkeypatch.setattr(paired, "CHUNK", 250)
    radii = (0.0, 4.0, math.inf)
    result = paired.paired_survey(family, 3, 600, seed=3, tip_radii=(4.0,), friction=friction)
    codes = direct_codes(family, 600, 3, radii, friction)
    names = paired.tip_names((4.0,))
    for name, row in zip(names, codes, strict=True):
        tip = result.tips[name]
        assert tip["stable"] == int(np.sum(row == 1))
        assert tip["touching"] == int(np.sum(row >= 0))
        assert tip["cannot_touch"] == int(np.sum(row < 0))
    both = (codes[0] >= 0) & (codes[2] >= 0)
    pair = result.pairs["pointed vs flat"]
    assert pair["first_only"] == int(np.sum(both & (codes[0] == 1) & (codes[2] == 0)))
    assert pair["second_only"] == int(np.sum(both & (codes[0] == 0) & (codes[2] == 1)))
    assert sum(result.curvature["count"]) == 600


def test_below_radius_counts_the_geometries_without_nearly_straight_contacts(monkeypatch):
    monkeypatch.setattr(paired, "CHUNK", 250)
    result = paired.paired_survey("superellipse", 3, 600, seed=3, tip_radii=(4.0,))
    codes = direct_codes("superellipse", 600, 3, (0.0, 4.0, math.inf))
    largest = np.concatenate([np.max(np.abs(paired.sample_geometry(
        "superellipse", 3, size, np.random.default_rng(np.random.SeedSequence(3, spawn_key=(i,))),
        "uniform").object_radius), axis=1) for i, size in enumerate((250, 250, 100))])
    curved = largest < paired.NEARLY_STRAIGHT
    below = result.below_radius
    assert below["radius"] == paired.NEARLY_STRAIGHT and below["count"] == int(curved.sum())
    assert 0 < below["count"] < 600  # superellipses have nearly straight parts, and curved ones
    for name, row in zip(paired.tip_names((4.0,)), codes, strict=True):
        assert below[name]["stable"] == int(np.sum(curved & (row == 1)))
        assert below[name]["touching"] == int(np.sum(curved & (row >= 0)))


@pytest.mark.slow
def test_same_seed_same_numbers_for_any_number_of_workers(monkeypatch):
    monkeypatch.setattr(paired, "CHUNK", 200)
    runs = [paired.paired_survey("smooth", 3, 700, seed=9, tip_radii=(5.0,), workers=w)
            for w in (1, 2, 3)]
    first = runs[0].as_dict()
    for run in runs[1:]:
        other = run.as_dict()
        for key in ("tips", "pairs", "curvature", "acceptance"):
            assert other[key] == first[key]
    other = paired.paired_survey("smooth", 3, 700, seed=10, tip_radii=(5.0,)).as_dict()
    assert other["tips"] != first["tips"]


def test_larger_tips_are_never_less_stable_on_smooth_objects():
    """At the same points the preload term grows with the tip's radius (chapter 6)."""
    result = paired.paired_survey("smooth", 3, 2000, seed=4)
    for pair, row in result.pairs.items():
        assert row["first_only"] == 0, pair  # pointed < round 1 < ... < flat, never reversed
    assert result.tips["flat"]["fraction"] > result.tips["pointed"]["fraction"] + 0.05


@pytest.mark.parametrize("kwargs, word", [
    ({"object": "cube"}, "object"), ({"contacts": 2}, "contacts"), ({"contacts": 11}, "contacts"),
    ({"samples": 0}, "samples"), ({"tip_radii": (0.0,)}, "tip_radii"),
    ({"tip_radii": (math.inf,)}, "tip_radii"), ({"friction": "glue"}, "friction"),
    ({"springs": "hard"}, "springs"), ({"samples": 10**9}, "would take about"),
])
def test_paired_survey_rejects_bad_arguments(kwargs, word):
    with pytest.raises(ValueError, match=word):
        paired.paired_survey(**kwargs)


def test_result_json_has_what_the_command_line_promises():
    out = paired.paired_survey("ellipse", 3, 200, seed=0).as_dict()
    assert {"object", "tip_radii", "seconds", "tips", "pairs", "springs"} <= set(out)
    for tip in out["tips"].values():
        assert {"stable", "fraction", "ci95", "cannot_touch"} <= set(tip)
    for pair in out["pairs"].values():
        assert {"first_only", "second_only", "ci95"} <= set(pair) and "p_value" not in pair


# --- the command line ------------------------------------------------------------------

def test_paired_command_json_matches_the_function():
    import json

    from conftest import run_cli

    out = run_cli("survey", "--paired", "--object", "superellipse", "--samples", "400",
                  "--seed", "2", "--tip-radii", "3", "--json", "--workers", "1")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    again = paired.paired_survey("superellipse", 3, 400, seed=2, tip_radii=(3.0,)).as_dict()
    assert data["tips"] == again["tips"] and data["pairs"] == again["pairs"]
    assert data["object"] == "superellipse" and data["tip_radii"] == [3.0]
    assert list(data["tips"]) == ["pointed", "round 3 mm", "flat"]


def test_paired_command_text():
    from conftest import run_cli

    out = run_cli("survey", "--paired", "--samples", "300", "--friction", "stick",
                  "--distribution", "central")
    assert out.returncode == 0, out.stderr
    assert "300 geometries on smooth objects" in out.stdout and "central springs" in out.stdout
    assert "pointed vs flat:" in out.stdout and "discordant" in out.stdout
    assert "McNemar" not in out.stdout and "p =" not in out.stdout


@pytest.mark.parametrize("args, word", [
    (["--object", "ellipse"], "--object needs --paired"),
    (["--tip-radii", "2"], "--tip-radii needs --paired"),
    (["--paired", "--tips", "pointed"], "--tips does not apply"),
    (["--paired", "--stiffness", "rigid"], "--stiffness does not apply"),
    (["--paired", "--contacts", "11"], "3 to 10"),
    (["--paired", "--tip-radii", "0"], "tip radius must be finite and > 0"),
    (["--paired", "--tip-radii", "inf"], "tip radius"),
    (["--paired", "--object", "cube"], "invalid choice"),
    (["--paired", "--samples", "100000000"], "would take about"),
])
def test_paired_command_rejects_bad_arguments(args, word):
    from conftest import run_cli

    out = run_cli("survey", *args)
    assert out.returncode == 2 and word in out.stderr, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
