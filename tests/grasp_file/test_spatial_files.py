"""Spatial grasp files: reading, checking, the examples, and the command line on them."""

import math

import numpy as np
import pytest
from conftest import EXAMPLES, run_cli, write

from graspnb import grasp_file
from graspnb.model.spatial import SpatialGraspArray
from graspnb.studies import ellipsoids

SPATIAL_EXAMPLES = ("ellipsoid_six_pointed", "ellipsoid_six_flat", "ellipsoid_four_flat",
                    "sphere_six_fingers", "fig1_ffp_spatial_r70")
#: The ellipsoid of the ellipsoid examples: semi-axes [mm], turned 30 degrees about z.
AXES = np.array([40.0, 30.0, 20.0])
_T = math.radians(30.0)
TURN = np.array([[math.cos(_T), -math.sin(_T), 0.0], [math.sin(_T), math.cos(_T), 0.0],
                 [0.0, 0.0, 1.0]])


def example(name):
    return grasp_file.read_grasp_file(EXAMPLES / f"{name}.toml")


@pytest.mark.parametrize("name", SPATIAL_EXAMPLES)
def test_every_spatial_example_reads_and_balances(name):
    loaded = example(name)
    assert loaded.spatial and isinstance(loaded.grasps, SpatialGraspArray)
    assert loaded.grasps.in_equilibrium().all()
    assert "stable" in header(name).lower()


def header(name) -> str:
    """The example's first comment: what it shows, and its verdict."""
    lines = (EXAMPLES / f"{name}.toml").read_text().splitlines()
    assert lines[0].startswith("# ")
    return " ".join(line[2:] for line in lines[:lines.index(next(
        line for line in lines if not line.startswith("#")))])


def test_every_example_is_planar_or_listed_here():
    spatial = {p.stem for p in EXAMPLES.glob("*.toml")
               if grasp_file.read_grasp_file(p).spatial}
    assert spatial == set(SPATIAL_EXAMPLES)


@pytest.mark.parametrize("name, finger, ends", [
    ("ellipsoid_six_pointed", 0.0, slice(0, 6)),
    ("ellipsoid_six_flat", math.inf, slice(0, 6)),
    ("ellipsoid_four_flat", math.inf, slice(2, 6)),
])
def test_ellipsoid_examples_agree_with_the_exact_geometry(name, finger, ends):
    """The typed numbers (12 digits) are those of graspnb.studies.ellipsoids."""
    loaded = example(name)
    points, normals = ellipsoids.axis_grasp(AXES, TURN, np.zeros(3))
    points, normals = points[ends], normals[ends]
    normal, radii, direction = ellipsoids.surface_geometry(AXES, TURN, np.zeros(3), points)
    g = loaded.grasps
    np.testing.assert_allclose(g.position[0], points, atol=1e-9)
    np.testing.assert_allclose(g.direction[0], normals, atol=1e-11)
    np.testing.assert_allclose(g.direction[0], normal, atol=1e-11)
    np.testing.assert_allclose(np.array(loaded.object_radii), radii, rtol=1e-11)
    # A principal direction has no sign.
    dots = np.abs(np.sum(np.array(loaded.object_direction) * direction, axis=1))
    np.testing.assert_allclose(dots, 1.0, atol=1e-11)
    assert set(np.array(loaded.finger_radii).ravel()) == {finger}
    # The same grasp built by the study's own constructor has the same stiffness.
    built = ellipsoids.ellipsoid_grasp(AXES, TURN, np.zeros(3), points[None],
                                       np.full((1, len(points)), finger), 30.0, 3.0)
    np.testing.assert_allclose(g.stiffness_matrices()[0], built.stiffness_matrices()[0],
                               rtol=1e-9, atol=1e-9 * np.abs(built.stiffness_matrices()).max())


def test_fig1_spatial_example_is_the_planar_fig1_at_r70_in_its_plane():
    """Its planar block is the planar file's K_tot (contacts 1-3 at r = 70 mm)."""
    from graspnb.model.spatial import PLANAR

    planar = grasp_file.parse_grasp((EXAMPLES / "fig1_ffp_r50.toml").read_text().replace(
        "point = [0.0, 50.0]", "point = [0.0, 70.0]"))
    spatial = example("fig1_ffp_spatial_r70")
    three = spatial.grasps.position[:, :3]
    assert np.all(spatial.grasps.position[0, :3, 2] == 0)
    K_planar = planar.grasp.as_array().stiffness_matrices()[0]
    only_three = SpatialGraspArray(three, spatial.grasps.direction[:, :3],
                                   spatial.grasps.finger_radii[:, :3],
                                   spatial.grasps.object_radii[:, :3],
                                   spatial.grasps.stiffness[:, :3], spatial.grasps.preload[:, :3],
                                   spatial.grasps.finger_axis[:, :3],
                                   spatial.grasps.object_axis[:, :3], 1e-6)
    K = only_three.stiffness_matrices()[0]
    np.testing.assert_allclose(K[np.ix_(PLANAR, PLANAR)], K_planar, rtol=1e-12, atol=1e-9)
    # The two fingers out of the plane press along one line at the centroid: balanced.
    centroid = three[0].mean(axis=0)
    np.testing.assert_allclose(spatial.grasps.position[0, 3:, :2], [centroid[:2]] * 2,
                               atol=1e-6)


# --- Mistakes: each one line, naming the file, the contact and the field -------------------

CONTACT = """
[[contact]]
point = {point}
normal = {normal}
{finger}
{object}
stiffness = 30.0
preload = 3.0
"""
#: The sphere of sphere_six_fingers.toml: six contacts at the ends of three axes.
ENDS = [([25.0, 0.0, 0.0], [-1.0, 0.0, 0.0]), ([-25.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ([0.0, 25.0, 0.0], [0.0, -1.0, 0.0]), ([0.0, -25.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, 25.0], [0.0, 0.0, -1.0]), ([0.0, 0.0, -25.0], [0.0, 0.0, 1.0])]


def sphere_text(**changes):
    """Six round tips on a sphere; ``changes`` maps 'FIELD1' (contact 1) to new TOML lines."""
    parts = []
    for i, (point, normal) in enumerate(ENDS, start=1):
        fields = {"point": str(point), "normal": str(normal), "finger": "finger_radius = 5.0",
                  "object": "object_radius = 25.0"}
        fields |= {k[:-1]: v for k, v in changes.items() if k.endswith(str(i))}
        parts.append(CONTACT.format(**fields))
    return "".join(parts)


def test_the_sphere_text_of_these_tests_is_valid():
    loaded = grasp_file.parse_grasp(sphere_text())
    assert loaded.spatial and loaded.finger_radii == ((5.0, 5.0),) * 6


BAD = {
    "radii without a direction": (
        sphere_text(object1="object_radii = [20.0, 30.0]"), 1, "object_direction",
        "the radii 20 and 30 differ"),
    "direction along the normal": (
        sphere_text(object1="object_radii = [20.0, 30.0]\nobject_direction = [1.0, 0.0, 0.0]"),
        1, "object_direction", "90 degrees out of the tangent plane"),
    "direction a little off the tangent plane": (
        sphere_text(object1="object_radii = [20.0, 30.0]\nobject_direction = [0.1, 1.0, 0.0]"),
        1, "object_direction", "5.71 degrees out of the tangent plane"),
    "2-D and 3-D contacts mixed": (
        sphere_text(point2="[-25.0, 0.0]", normal2="[1.0, 0.0]"), 2, "point",
        "has 2 components but contact 1's has 3"),
    "object_radii of one number": (sphere_text(object3="object_radii = [20.0]"), 3,
                                   "object_radii", "got 1 values"),
    "object_radii a number": (sphere_text(object3="object_radii = 20.0"), 3, "object_radii",
                              "object_radius = r"),
    "finger_radii with finger_radius": (
        sphere_text(finger4="finger_radius = 5.0\nfinger_radii = [5.0, 6.0]"), 4,
        "finger_radius and finger_radii", "not both"),
    "finger_direction with finger_radius": (
        sphere_text(finger4="finger_radius = 5.0\nfinger_direction = [0.0, 0.0, 1.0]"), 4,
        "finger_direction", "only with finger_radii"),
    "point of 3, normal of 2": (sphere_text(normal5="[0.0, 0.0]"), 5, "normal",
                                "got 2 values (the points have 3: a spatial file)"),
    "zero normal": (sphere_text(normal5="[0.0, 0.0, 0.0]"), 5, "normal", "[0, 0, 0]"),
    "no object surface": (sphere_text(object6=""), 6, "object_radius", "missing"),
    "flat on flat": (sphere_text(finger2="finger_radius = inf", object2="object_radius = inf"),
                     2, "finger and object radii", "flat on flat in every direction"),
    "pointed tip on an edge": (
        sphere_text(finger2="finger_radius = 0.0",
                    object2="object_radii = [0.0, inf]\nobject_direction = [0.0, 1.0, 0.0]"),
        2, "finger and object radii", "sharp on sharp along one principal direction"),
    "a sphere in a tighter cup": (sphere_text(finger2="finger_radius = -20.0"), 2,
                                  "finger and object radii", "tighter"),
    "typo": (sphere_text(object1="object_raduis = 25.0"), 1, "object_raduis",
             "did you mean 'object_radius'"),
    "friction": (sphere_text(finger1='finger_radius = 5.0\nfriction = "stick"'), 1, "friction",
                 "planar files only"),
    "unbalanced": (sphere_text().replace("preload = 3.0", "preload = 4.0", 1), "1-6", "preload",
                   "net wrench (F_x, F_y, F_z, M_x, M_y, M_z) about the contacts' centroid = "
                   "(-1, 0, 0, 0, 0, 0)"),
    "outline": ("[outline]\ncircle = {centre = [0.0, 0.0], radius = 25.0}\n" + sphere_text(),
                None, "outline.circle", "is a planar shape: a spatial file gives ellipsoid"),
}


@pytest.mark.parametrize("name", BAD)
def test_a_mistake_is_one_line_naming_contact_and_field(name):
    text, contact, field, phrase = BAD[name]
    with pytest.raises(grasp_file.GraspFileError) as caught:
        grasp_file.parse_grasp(text, "bad.toml")
    message = str(caught.value)
    assert "\n" not in message and message.startswith("bad.toml: ")
    assert caught.value.contact == contact and caught.value.field == field
    assert phrase in message, message


@pytest.mark.parametrize("name", ["radii without a direction", "2-D and 3-D contacts mixed",
                                  "flat on flat", "unbalanced"])
def test_the_command_line_says_the_mistake_in_one_line(tmp_path, name):
    path = write(tmp_path, BAD[name][0])
    out = run_cli("analyze", path)
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.count("\n") == 1 and str(path) in out.stderr
    assert BAD[name][3] in out.stderr


def test_a_direction_typed_with_six_digits_is_tangent_enough():
    text = sphere_text(object3="object_radii = [20.0, 30.0]\n"
                               "object_direction = [0.866025, 0.0, 0.5]")
    loaded = grasp_file.parse_grasp(text)
    assert loaded.object_direction[2] == (0.866025, 0.0, 0.5)


def test_equal_radii_need_no_direction_and_are_one_radius():
    a = grasp_file.parse_grasp(sphere_text(object1="object_radii = [25.0, 25.0]"))
    b = grasp_file.parse_grasp(sphere_text())
    np.testing.assert_array_equal(a.grasps.stiffness_matrices(), b.grasps.stiffness_matrices())


def test_planar_files_stay_planar():
    loaded = example("fig1_ffp_r50")
    assert not loaded.spatial and len(loaded.grasp) == 3


# --- The report ---------------------------------------------------------------------------

#: The verdict each example's first comment states (checked against the model below).
STATES = {"ellipsoid_six_pointed": "unstable", "ellipsoid_six_flat": "stable",
          "ellipsoid_four_flat": "neutral (symmetry)", "sphere_six_fingers": "neutral (symmetry)",
          "fig1_ffp_spatial_r70": "stable"}


@pytest.mark.parametrize("name", SPATIAL_EXAMPLES)
def test_each_example_gives_the_verdict_its_comment_states(name):
    from graspnb.model.stability import assess_many

    loaded = example(name)
    report = grasp_file.analyze(loaded)
    found = assess_many(loaded.grasps)
    assert report["status"] == found.status[0] == STATES[name]
    assert ("NOT stable" in header(name)) == (not report["stable"])
    assert report["dof"] == 6 and report["margin"] == found.margin[0]
    np.testing.assert_array_equal(report["stiffness_matrix"],
                                  loaded.grasps.stiffness_matrices(rigid_as_zero=True)[0])
    np.testing.assert_array_equal(report["net_wrench"], loaded.grasps.net_wrench()[0])
    np.testing.assert_array_equal(report["least_stable_motion"], found.modes[0][:, 0])


def test_the_sphere_is_free_to_turn_about_its_centre():
    """Three eigenvalues at rounding level, all rotations; the translations held."""
    report = grasp_file.analyze(example("sphere_six_fingers"))
    values = np.array(report["eigenvalues"])
    assert np.sum(np.abs(values) < 1e-9 * values.max()) == 3
    mode = np.array(report["least_stable_motion"])
    assert np.allclose(mode[:3], 0.0) and np.linalg.norm(mode[3:]) > 0


def test_the_command_line_report_and_json(tmp_path):
    import json

    path = EXAMPLES / "ellipsoid_six_pointed.toml"
    out = run_cli("analyze", path)
    assert out.returncode == 0, out.stderr
    assert "verdict: UNSTABLE (not stable)" in out.stdout
    assert "stiffness matrix about O, order x, y, z, phi_x, phi_y, phi_z" in out.stdout
    assert "phi_y = " in out.stdout and "M_z = " in out.stdout
    out = run_cli("analyze", path, "--json")
    data = json.loads(out.stdout)
    assert out.returncode == 0 and data["spatial"] and np.shape(data["stiffness_matrix"]) == (6, 6)
    assert data["reason"] == grasp_file.analyze(example("ellipsoid_six_pointed"))["reason"]


@pytest.mark.parametrize("option, file, phrase", [
    (["--simulate"], "fig1_ffp_spatial_r70", "add an [outline] with ellipsoid"),
])
def test_simulate_refuses_a_spatial_file_without_its_object_in_one_line(tmp_path, option, file,
                                                                          phrase):
    out = run_cli("analyze", EXAMPLES / f"{file}.toml", *option)
    assert out.returncode == 2 and out.stdout == "" and out.stderr.count("\n") == 1
    assert option[0] in out.stderr and phrase in out.stderr


# --- --critical through the one search ------------------------------------------------------


def scan(loaded, index, values, field):
    """Verdict codes of the file's grasp with one field of contact ``index`` set to ``values``,
    each built and judged on its own (no search)."""
    from graspnb.model.search import verdict_codes
    from graspnb.model.stability import assess_many

    codes = []
    for x in values:
        g = loaded.grasps
        finger, position = np.array(g.finger_radii), np.array(g.position)
        if field == "finger_radius":
            finger[0, index] = x
        else:
            position[0, index] += x * g.direction[0, index]
        one = SpatialGraspArray(position, g.direction, finger, g.object_radii, g.stiffness,
                                g.preload, g.finger_axis, g.object_axis, g.equilibrium_tolerance)
        codes.append(int(verdict_codes(assess_many(one).status)[0]))
    return np.array(codes)


@pytest.mark.parametrize("name, text, lo, hi", [
    ("ellipsoid_six_flat", "contact.1.finger_radius", 0.0, 20.0),
    ("fig1_ffp_spatial_r70", "contact.3.offset", 0.0, 20.0),
])
def test_critical_agrees_with_a_dense_scan_of_the_verdict(name, text, lo, hi):
    loaded = example(name)
    found = grasp_file.critical(loaded, text, (lo, hi))
    assert len(found["changes"]) == 1
    values = np.linspace(lo, hi, 397)  # no grid point on a change: no marginal verdict
    codes = scan(loaded, int(text.split(".")[1]) - 1, values, text.split(".")[2])
    flips = np.flatnonzero(np.diff(codes) != 0)
    assert flips.size == 1
    assert values[flips[0]] <= found["value"] <= values[flips[0] + 1]
    stable_above = codes[-1] == 1
    assert found["stable_when"] == (">" if stable_above else "<")


def test_critical_offset_of_the_fig1_spatial_example_is_the_papers_threshold():
    """Contact 3 at r = 70 - s; in its plane the grasp is the paper's: r* = 60 + 4 F/(6 k)."""
    found = grasp_file.critical(example("fig1_ffp_spatial_r70"), "contact.3.offset")
    assert 70.0 - found["value"] == pytest.approx(60.0 + 4 * 3.0 / (6 * 30.0), abs=1e-4)
    assert found["stable_when"] == "<"


def test_critical_one_principal_radius_excludes_values_outside_the_model():
    found = grasp_file.critical(example("ellipsoid_six_flat"), "contact.5.object_radii.2")
    assert found["excluded"] and all(found["excluded_reason"])
    assert found["changes"]


@pytest.mark.parametrize("text, phrase", [
    ("contact.1.object_radii.3", "one of finger_radius, finger_radii.1"),
    ("contact.1.object_radii", "did you mean"),
    ("contact.9.stiffness", "does not exist"),
    ("contact.1.preload", "unbalances"),
    ("contact.one.stiffness", "must be contact.N.FIELD"),
])
def test_critical_refuses_a_bad_field_in_one_line(text, phrase):
    out = run_cli("analyze", EXAMPLES / "ellipsoid_six_flat.toml", "--critical", text)
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and phrase in out.stderr


def test_balance_balances_a_spatial_file(tmp_path):
    """Found: balance refused spatial files (more in tests/grasp_file/test_balance_file.py)."""
    path = write(tmp_path, BAD["unbalanced"][0])
    out = run_cli("balance", path, "--output", tmp_path / "new.toml")
    assert out.returncode == 0, out.stderr
    assert grasp_file.read_grasp_file(tmp_path / "new.toml").grasps.in_equilibrium().all()


@pytest.mark.parametrize("tiny", [1e-300, 1e-200, 1e-100])
def test_a_tiny_radius_is_the_sharp_limit(tiny):
    """A radius near the smallest float is read and judged like 0 (homogeneous curvatures)."""
    sharp = grasp_file.analyze(grasp_file.parse_grasp(
        sphere_text(object2="object_radius = 0.0"), "a.toml"))
    near = grasp_file.analyze(grasp_file.parse_grasp(
        sphere_text(object2=f"object_radius = {tiny!r}"), "b.toml"))
    assert near["status"] == sharp["status"]
    np.testing.assert_allclose(near["stiffness_matrix"], sharp["stiffness_matrix"], atol=1e-12)
