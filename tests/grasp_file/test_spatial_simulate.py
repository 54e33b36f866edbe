"""``analyze --simulate`` on spatial files: the [ellipsoid] table and the MuJoCo check."""

import json

import numpy as np
import pytest
from conftest import EXAMPLES, run_cli, write

from graspnb import grasp_file

#: The sphere example with its object in the older form, an [ellipsoid] table.
TABLE = "[ellipsoid]\nsemi_axes = [25.0, 25.0, 25.0]   # [mm]: a sphere\n"
SPHERE = (EXAMPLES / "sphere_six_fingers.toml").read_text().replace(
    "[outline]\nsphere = {centre = [0.0, 0.0, 0.0], radius = 25.0}   # [mm]\n", TABLE)
ELLIPSOID = (EXAMPLES / "ellipsoid_six_flat.toml").read_text()


def test_the_examples_give_their_ellipsoid():
    for name in ("ellipsoid_six_pointed", "ellipsoid_six_flat", "ellipsoid_four_flat"):
        assert grasp_file.read_grasp_file(EXAMPLES / f"{name}.toml").ellipsoid.semi_axes == (
            40.0, 30.0, 20.0)
    sphere = grasp_file.read_grasp_file(EXAMPLES / "sphere_six_fingers.toml")
    assert sphere.outline.kind == "sphere" and sphere.ellipsoid.semi_axes == (25.0,) * 3
    assert np.array_equal(sphere.ellipsoid.axes, np.eye(3))


@pytest.mark.parametrize("old, new, field, phrase", [
    (TABLE, TABLE.replace("25.0, 25.0, 25.0", "25.0, -25.0, 25.0"), "outline.ellipsoid",
     "semi_axes must be 3 finite numbers > 0"),
    (TABLE, TABLE.replace("25.0, 25.0, 25.0", "25.0, 25.0"), "outline.ellipsoid",
     "got 2 values"),
    (TABLE, TABLE + "axes = [[1, 0, 0], [0, 1, 0], [0, 0.1, 1]]\n", "outline.ellipsoid",
     "orthonormal"),
    (TABLE, TABLE + "center = [0, 0, 0]\n", "outline.ellipsoid", "did you mean 'centre'"),
    # Off the surface by 1e-3 mm, 4e-5 of 25 mm (the tolerance 1e-5).
    (TABLE, TABLE + "centre = [0.001, 0.0, 0.0]\n", "contact 1: point",
     "but the outline's (ellipsoid) there is [25.001, 0, 0]"),
    ("normal = [0.0, -1.0, 0.0]", "normal = [0.001, -1.0, 0.0]", "contact 3: normal",
     "the outline's (ellipsoid) there is [0, -1, 0] (off by 0.001"),
    ("object_radius = 25.0\nstiffness = 30.0\npreload = 3.0\n\n[[contact]]\npoint = [0.0, -25.0",
     "object_radius = 25.01\nstiffness = 30.0\npreload = 3.0\n\n[[contact]]\npoint = [0.0, -25.0",
     "contact 3: object_radius", "is 25.01, but the outline's (ellipsoid) there is [25, 25]"),
])
def test_a_bad_ellipsoid_table_is_one_line_naming_the_field(tmp_path, old, new, field, phrase):
    assert old in SPHERE
    path = write(tmp_path, SPHERE.replace(old, new, 1))
    with pytest.raises(grasp_file.GraspFileError) as err:
        grasp_file.read_grasp_file(path)
    message = str(err.value)
    assert "\n" not in message and f": {field}:" in message and phrase in message


def test_a_wrong_principal_direction_is_refused(tmp_path):
    text = ELLIPSOID.replace("object_direction = [0.0, 0.0, 1.0]   # tangent along the first "
                             "radius", "object_direction = [-0.5, 0.866025403784, 0.0]", 1)
    with pytest.raises(grasp_file.GraspFileError,
                       match=r"contact 1: object_direction: is \[-0.5, 0.8660254, 0\], but "
                             r"the outline's \(ellipsoid\) there is \[0, 0, 1\]"):
        grasp_file.read_grasp_file(write(tmp_path, text))


def test_a_planar_file_refuses_the_table(tmp_path):
    text = (EXAMPLES / "fig1_ffp_r50.toml").read_text() + "\n" + TABLE
    with pytest.raises(grasp_file.GraspFileError,
                       match="outline.ellipsoid: is a spatial shape: a planar file gives"):
        grasp_file.read_grasp_file(write(tmp_path, text))


def test_a_run_that_would_take_too_long_is_refused_up_front(tmp_path):
    path = write(tmp_path, SPHERE.replace("stiffness = 30.0", "stiffness = 3e6"))
    out = run_cli("analyze", path, "--simulate")
    assert out.returncode == 2 and out.stdout == "" and out.stderr.count("\n") == 1
    assert "--simulate: would take about" in out.stderr and "soften the springs" in out.stderr


@pytest.mark.slow
@pytest.mark.parametrize("name, status", [
    ("ellipsoid_six_pointed", "unstable"),  # pointed tips simulated as 0.5 mm spheres
    ("ellipsoid_six_flat", "stable"),
    ("sphere_six_fingers", "marginal"),  # three neutral rotations: lambda ~ 1e-16
    # The slide along the long axis under four flat faces is neutral: its drift is two real
    # poles about 1, no reciprocal pair, which the fit alone passed over for the next mode
    # (0.163 1/ms^2, "stable ... DISAGREES"); it is slower than the records resolve.
    ("ellipsoid_four_flat", "marginal"),
])
def test_simulate_confirms_the_examples_verdicts(name, status):
    out = run_cli("analyze", EXAMPLES / f"{name}.toml", "--simulate", "--json")
    assert out.returncode == 0, out.stderr
    s = json.loads(out.stdout)["simulation"]
    assert s["model"] == "mujoco" and s["status"] == status and s["agrees"] is True
    if name == "ellipsoid_six_pointed":
        # 0.5 mm in MuJoCo's frame, whose contacts lie 30 mm RMS from their centroid.
        grasp = grasp_file.read_grasp_file(EXAMPLES / f"{name}.toml").grasps.position[0]
        size = float(np.sqrt(np.mean(np.sum((grasp - grasp.mean(axis=0)) ** 2, axis=1))))
        assert s["pointed_radius"] == pytest.approx(0.5 * size / 30.0)
        assert s["pointed_verdict"] == "unstable"


@pytest.mark.slow
def test_simulate_report_says_mujoco_and_the_verdict():
    out = run_cli("analyze", EXAMPLES / "ellipsoid_six_flat.toml", "--simulate")
    assert out.returncode == 0
    line = [x for x in out.stdout.splitlines() if x.startswith("simulation")][0]
    assert "MuJoCo" in line and "agrees with the static verdict" in line


def _undecided(monkeypatch, estimates):
    """Run ``analyze --simulate --json`` on the flat example with these slow-mode results."""
    from graspnb.dynamics import spatial
    from graspnb.dynamics.base import RecordTooShort, SlowMode

    results = iter(estimates)

    def estimate(self):
        value = next(results)
        if isinstance(value, str):
            raise RecordTooShort(value)
        return SlowMode(value[0], value[1], 100, False)

    monkeypatch.setattr(spatial.SpatialModel, "slow_mode_estimate", estimate)
    json_run = run_cli("analyze", EXAMPLES / "ellipsoid_six_flat.toml", "--simulate", "--json")
    results = iter(estimates)
    text_run = run_cli("analyze", EXAMPLES / "ellipsoid_six_flat.toml", "--simulate")
    line = [x for x in text_run.stdout.splitlines() if x.startswith("simulation")][0]
    return json_run, json.loads(json_run.stdout)["simulation"], text_run, line


@pytest.mark.parametrize("estimates, phrase", [
    (["no pair of reciprocal poles"] * 2, "the fit found no slow mode: no pair of reciprocal"),
    ([(0.05, 0.1), (0.05, 0.1)], "within three times its noise 0.1, which is above the "
     "resolution"),
    ([(0.07, 1e-6), (1e-6, 1e-7)], "the two frames differ: stable here, marginal turned"),
    ([(0.07, 1e-6), "no pair of reciprocal poles"], "in the turned frame (37 degrees) the "
     "fit found no slow mode"),
])
def test_a_simulation_that_cannot_decide_says_so_with_status_1(monkeypatch, estimates, phrase):
    """Never "DISAGREES" (or "agrees") where the records do not resolve the slowest motion."""
    json_run, s, text_run, line = _undecided(monkeypatch, estimates)
    assert json_run.returncode == 1 and text_run.returncode == 1
    assert s["status"] == "undecided" and s["agrees"] is None and phrase in s["reason"]
    assert line.startswith("simulation (MuJoCo): could not decide") and phrase in line
    assert "agrees" not in line and "DISAGREES" not in line


@pytest.mark.parametrize("eigenvalue, noise, status", [
    (2e-3, 1e-6, "stable"), (-2e-3, 1e-6, "unstable"), (5e-5, 1e-6, "marginal"),
    (-5e-5, 3e-5, "marginal"), (5e-4, 2e-4, "undecided"), (1e-6, 1e-4, "undecided"),
])
def test_the_simulated_status_of_an_eigenvalue(eigenvalue, noise, status):
    from graspnb.grasp_file._outputs import spatial_status

    found, reason = spatial_status(eigenvalue, noise, 1e-4)
    assert found == status and (reason is None) == (status != "undecided")
