"""``--simulate`` answers for the grasp, not for its frame or its unit, in both dimensions;
stiff springs cost steps (estimated and refused up front), never a wrong verdict."""

import json

import pytest
from conftest import EXAMPLES, run_cli, write
from moved import moved_text

from graspnb import grasp_file
from graspnb.dynamics import margin

#: The file moved 1e4 mm away and turned 37 degrees; written in micrometres; in metres.
MOVES = {"far and turned": {"shift": 1e4, "degrees": 37.0}, "micrometres": {"unit": 1e3},
         "metres": {"unit": 1e-3}, "all three": {"shift": 1e4, "degrees": 37.0, "unit": 1e3}}
PLANAR = ["fig1_ffp_r50.toml", "concave_tip.toml", "fig6_pinch_pointed.toml",
          "four_fingers.toml", "ellipse_three_fingers.toml"]
SPATIAL = ["ellipsoid_six_flat.toml", "ellipsoid_six_pointed.toml", "sphere_six_fingers.toml",
           "ellipsoid_four_flat.toml"]


def simulated(path):
    loaded = grasp_file.read_grasp_file(path)
    report = grasp_file.analyze(loaded)
    return report["status"], grasp_file.simulate(loaded, report["stable"], report["status"])


def check_every_frame(tmp_path, name):
    status, s = simulated(EXAMPLES / name)
    seen = {"as written": (status, s["status"], s["agrees"])}
    for label, move in MOVES.items():
        moved = write(tmp_path, moved_text(EXAMPLES / name, **move), f"{label}.toml")
        static, t = simulated(moved)
        seen[label] = (static, t["status"], t["agrees"])
    statuses = {v[1] for v in seen.values()}
    if len(statuses) > 1:  # the simulation depends on the frame: it confirms nothing
        assert all(v[2] is not True for v in seen.values()), seen
    else:
        assert len(set(seen.values())) == 1, seen
    return seen


@pytest.mark.slow
@pytest.mark.parametrize("name", PLANAR)
def test_the_planar_simulated_status_is_the_same_in_every_frame_and_unit(tmp_path, name):
    """Found: the pointed Fig. 6 pinch, moved 1e4 mm away and turned 37 degrees (or written
    in micrometres), was simulated as stable and said to disagree; the concave tip in
    micrometres could not be simulated at all."""
    seen = check_every_frame(tmp_path, name)
    assert all(v[2] is True for v in seen.values()), seen


@pytest.mark.slow
@pytest.mark.parametrize("name", SPATIAL)
def test_a_spatial_simulated_status_that_changes_with_the_frame_never_agrees(tmp_path, name):
    """Found: ellipsoid_four_flat.toml as written was simulated as marginal, agreeing with
    the verdict, and as stable (disagreeing) moved, turned or in micrometres."""
    seen = check_every_frame(tmp_path, name)
    if name != "ellipsoid_four_flat.toml":
        assert all(v[2] is True for v in seen.values()), seen


def stiff(tmp_path, k, contact=None, name="fig1_ffp_r50.toml"):
    text = (EXAMPLES / name).read_text()
    parts = text.split("stiffness = 30.0")
    out = parts[0]
    for i, part in enumerate(parts[1:], start=1):
        out += ("stiffness = 30.0" if contact not in (None, i) else f"stiffness = {k}") + part
    return write(tmp_path, out, f"stiff_{k}_{contact}.toml")


@pytest.mark.slow
@pytest.mark.parametrize("contact", [1, 3])
def test_one_stiff_spring_is_simulated_with_a_small_step_not_a_heavy_object(tmp_path,
                                                                              contact):
    """Found: with contact 3 at 1e6 N/mm the object's mass grew to 1e4 g, the record could
    no longer resolve the slow mode, and --simulate reported a faster one (m lambda = 45
    N/mm) as stable, against the unstable verdict."""
    out = run_cli("analyze", stiff(tmp_path, "1e6", contact), "--simulate", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    s = report["simulation"]
    assert report["status"] == s["status"] == s["turned_status"] == "unstable"
    assert s["agrees"] is True
    assert s["mass"] * s["eigenvalue"] == pytest.approx(report["margin"], rel=1e-4)


def test_the_stiff_spring_run_is_estimated_before_it_starts(tmp_path):
    plan = margin.force_plan(grasp_file.read_grasp_file(stiff(tmp_path, "1e6", 3)).grasp)
    assert plan.settings.time_step < 1e-4 and plan.refusal(runs=2) is None
    assert 1 < plan.seconds < margin.MAX_SECONDS / 2


@pytest.mark.parametrize("k", ["1e8", "1e12"])
def test_springs_too_stiff_to_simulate_in_time_are_refused_up_front(tmp_path, k):
    out = run_cli("analyze", stiff(tmp_path, k), "--simulate")
    assert out.returncode == 2 and out.stdout == "" and out.stderr.count("\n") == 1
    assert "--simulate: would take about" in out.stderr and "soften the stiffest" in out.stderr


def test_a_spatial_run_too_long_is_refused_up_front_with_both_frames(tmp_path):
    path = stiff(tmp_path, "3e6", name="sphere_six_fingers.toml")
    out = run_cli("analyze", path, "--simulate")
    assert out.returncode == 2 and "two runs of" in out.stderr


def test_the_canonical_frame_keeps_the_verdict_and_scales_the_margin():
    from graspnb import assess_stability

    grasp = grasp_file.read_grasp_file(EXAMPLES / "concave_tip.toml").grasp
    moved, _, scale = margin.canonical_grasp(grasp, turn=margin.TURN)
    centroid, length = moved.as_array().reference()
    assert abs(centroid).max() < 1e-12 and length[0] == pytest.approx(margin.STANDARD_SIZE)
    before, after = assess_stability(grasp), assess_stability(moved)
    assert before.status == after.status
    assert after.margin == pytest.approx(before.margin / scale, rel=1e-9)
