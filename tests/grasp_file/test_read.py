"""Reading and checking grasp files: every kind of bad file is a one-line error."""

import math

import numpy as np
import pytest
from conftest import EXAMPLES, FIG1, FLAT_12, fig1_text, run_cli, write

from graspnb import grasp_file
from graspnb.model.grasp import SMALLEST_PRELOAD


def test_every_example_is_covered():
    names = {p.name for p in EXAMPLES.glob("*.toml")}
    assert len(sorted(EXAMPLES.glob("table1_case*.toml"))) == 8
    assert {"fig6_pinch_pointed.toml", "fig6_pinch_flat.toml", "four_fingers.toml",
            "concave_tip.toml", "fig1_ffp_r50.toml", "fig1_ffp_rigid_r70.toml"} <= names


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.stem)
def test_every_example_reads(path):
    loaded = grasp_file.read_grasp_file(path)
    if loaded.spatial:  # tests/grasp_file/test_spatial_files.py checks these further
        assert loaded.n_contacts >= 2 and loaded.grasps.in_equilibrium().all()
    else:
        assert len(loaded.grasp) >= 2 and loaded.grasp.in_equilibrium()


def test_the_fig1_text_of_these_tests_is_a_valid_grasp():
    loaded = grasp_file.parse_grasp(fig1_text())
    assert len(loaded.grasp) == 3 and loaded.finger_radius == (0.0, 0.0, 0.0)


BAD_FILES = {
    "missing field": (fig1_text().replace("preload = 3.0\n", "", 1), 1, "preload", "missing"),
    "unknown field (typo)": (fig1_text().replace("finger_radius", "finger_raduis", 1), 1,
                             "finger_raduis", "did you mean 'finger_radius'"),
    "unknown top-level key": ("contacts = 3\n" + fig1_text(), None, "contacts",
                              "unknown key"),
    "string instead of a number": (fig1_text(stiffness2='"stiff"'), 2, "stiffness",
                                   "a string"),
    "inf in quotes": (fig1_text(stiffness2='"inf"'), 2, "stiffness", "without quotes"),
    "boolean": (fig1_text(preload3="true"), 3, "preload", "a boolean"),
    "nan in a point": (fig1_text(point2="[nan, 1.0]"), 2, "point", "finite"),
    "inf in a point": (fig1_text(point1="[inf, 1.0]"), 1, "point", "finite"),
    "negative stiffness": (fig1_text(stiffness3="-30.0"), 3, "stiffness", ">= 0"),
    "negative preload": (fig1_text(preload2="-3.0"), 2, "preload", ">= 0"),
    "infinite preload": (fig1_text(preload2="inf"), 2, "preload", "finite"),
    "nan radius": (fig1_text(finger_radius3="nan"), 3, "finger_radius", "nan"),
    "-inf radius": (fig1_text(object_radius3="-inf"), 3, "object_radius", "flat surface is inf"),
    "normal of 3 numbers": (fig1_text(normal3="[0.0, -1.0, 0.0]"), 3, "normal", "3 values"),
    "normal not an array": (fig1_text(normal3="1.0"), 3, "normal", "2 finite numbers"),
    "zero normal": (fig1_text(normal3="[0, 0]"), 3, "normal", "[0, 0]"),
    "point on a point": (fig1_text(object_radius3="0.0"), 3,
                         "finger_radius and object_radius", "point on a point"),
    "flat on flat": (fig1_text(finger_radius3="inf"), 3, "finger_radius and object_radius",
                     "cannot roll"),
    "concave round a tighter convex": (fig1_text(finger_radius3="-5.0", object_radius3="10.0"),
                                       3, "finger_radius and object_radius", "cannot roll"),
    "non-ASCII digits in a key": (fig1_text().replace("preload = 3.0", "preload\u0663 = 3.0", 1),
                                  None, None, "TOML syntax error"),
    "no contacts": ('name = "nothing"\n', None, None, "no contacts"),
    "one table, not an array": ("[contact]\npoint = [0.0, 0.0]\n", None, "contact",
                                "[[contact]]"),
    "preloads out of equilibrium": (fig1_text(preload3="4.0"), "1-3", "preload",
                                    "not in equilibrium"),
    "TOML syntax error": (fig1_text().replace("stiffness = 30.0", "stiffness = = 30", 1),
                          None, None, "line 7: TOML syntax error"),
    "TOML syntax error at the end": (fig1_text() + "[[contact]\n", None, None,
                                     "line 25: TOML syntax error"),
    "tolerance out of range": ("equilibrium_tolerance = 2.0\n" + fig1_text(), None,
                               "equilibrium_tolerance", "[0, 1)"),
}


@pytest.mark.parametrize("case", BAD_FILES)
def test_bad_file_is_one_line_naming_file_contact_and_field(tmp_path, case):
    """Exit status 2 and one line on stderr that names the file, the contact and the field."""
    text, contact, field, words = BAD_FILES[case]
    path = write(tmp_path, text)
    out = run_cli("analyze", path)
    assert out.returncode == 2
    err = out.stderr
    assert err.count("\n") == 1 and str(path) in err and words in err, err
    if contact is not None:
        assert (f"contact {contact}:" if isinstance(contact, int) else
                f"contacts {contact}:") in err
    if field is not None:
        assert f": {field}:" in err


def test_missing_file(tmp_path):
    path = tmp_path / "nowhere.toml"
    out = run_cli("analyze", path)
    assert out.returncode == 2
    err = out.stderr
    assert err.count("\n") == 1 and str(path) in err and "cannot read" in err



def test_typed_digits_need_the_file_tolerance():
    """With 6-digit numbers the grasp balances to ~1e-7: refused at 1e-9, accepted at 1e-6."""
    text = fig1_text()
    assert grasp_file.parse_grasp(text).equilibrium_tolerance == 1e-6
    with pytest.raises(grasp_file.GraspFileError, match="not in equilibrium"):
        grasp_file.parse_grasp(text, equilibrium_tolerance=1e-9)
    with pytest.raises(grasp_file.GraspFileError, match="not in equilibrium"):
        grasp_file.parse_grasp("equilibrium_tolerance = 1e-9\n" + text)



def test_a_byte_order_mark_is_accepted(tmp_path):
    """Found: a UTF-8 BOM (which Windows editors write) gave 'Invalid statement (line 1)'."""
    path = tmp_path / "bom.toml"
    path.write_bytes("\ufeff".encode() + fig1_text().encode())
    assert len(grasp_file.read_grasp_file(path).grasp) == 3


def test_preloads_that_underflow_are_named(tmp_path):
    """Found: preloads of 5e-324 N were 'not in equilibrium'; they underflow float64."""
    text = fig1_text(preload1="5e-324", preload2="5e-324", preload3="5e-324")
    out = run_cli("analyze", write(tmp_path, text))
    assert out.returncode == 2 and "underflows" in out.stderr and "contact 1: preload" in \
        out.stderr
    assert out.stderr.count("\n") == 1
    # Above the limit the same grasp balances and reads.
    scale = f"{SMALLEST_PRELOAD * 10:g}"
    loaded = grasp_file.parse_grasp(fig1_text(preload1=scale, preload2=scale, preload3=scale))
    assert loaded.grasp.in_equilibrium()


def test_the_unbalanced_file_error_points_to_balance(tmp_path):
    out = run_cli("analyze", write(tmp_path, fig1_text(preload3="4.0")))
    assert out.returncode == 2 and "graspnb balance" in out.stderr
    assert "lines of action must meet" in out.stderr


#: Fig. 1 (flat fingers on two vertices, a pointed tip on the top face) in its object.
OUTLINE_POLYGON = """
[outline]
polygon = {vertices = [[-25.980762, -15.0], [25.980762, -15.0], [15.0, 50.0], [-15.0, 50.0]]}
"""


def test_an_outline_is_read_and_checked():
    loaded = grasp_file.parse_grasp(fig1_text(**FLAT_12) + OUTLINE_POLYGON)
    assert loaded.outline.kind == "polygon" and loaded.outline.vertices.shape == (4, 2)
    circle = grasp_file.parse_grasp(
        fig1_text(point1="[-30.0, 0.0]", normal1="[1.0, 0.0]", point2="[30.0, 0.0]",
                  normal2="[-1.0, 0.0]", point3="[0.0, 30.0]", preload3="0.0",
                  object_radius1="30.0", object_radius2="30.0", object_radius3="30.0")
        + "[outline]\ncircle = {centre = [0.0, 0.0], radius = 30.0}\n")
    assert circle.outline.kind == "circle"
    assert all(circle.outline.check(c.position, c.direction, 30.0) == []
               for c in circle.grasp.contacts)


@pytest.mark.parametrize("outline, words", [
    ("[outline]\nsquare = {side = 3.0}\n", "unknown shape; a planar file gives polygon"),
    ("[outline]\npolygon = {vertices = [[0.0, 0.0], [1.0, 0.0]]}\n", "at least 3"),
    ("[outline]\ncircle = {centre = [0.0, 0.0], radius = -1.0}\n", "radius must be"),
    ("[outline]\nellipse = {centre = [0.0, 0.0], axes = [40.0, 0.0]}\n", "axes must be"),
    ("[outline]\ncircle = {centre = [0.0, 0.0], radius = 5.0}\n",
     "point: is [-25.98076, -15], but the outline's (circle) there is"),
    # Found: a planar outline checked only the contact points, so a tilted normal and a
    # wrong object radius passed. A pointed tip on a face pushes along the face's normal,
    # and a contact on a vertex has object radius 0:
    ("[outline]\npolygon = {vertices = [[-40.0, -15.0], [40.0, -15.0], [0.0, 50.0]]}\n",
     "contact 1: normal: is [0.866025, 0.5], but the outline's (polygon) there is [0, 1]"),
    (OUTLINE_POLYGON, "contact 1: object_radius: is inf, but the outline's (polygon) there "
                      "is 0"),
])
def test_a_bad_outline_is_one_line(tmp_path, outline, words):
    out = run_cli("analyze", write(tmp_path, fig1_text() + outline))
    assert out.returncode == 2 and words in out.stderr and out.stderr.count("\n") == 1


def test_a_file_with_too_many_contacts_is_refused_with_the_limit(tmp_path):
    """Found: --critical on 100,000 contacts ended in a MemoryError traceback."""
    n = grasp_file.MAX_CONTACTS + 1
    angle = 2 * np.pi * np.arange(n) / n
    text = "".join(f"[[contact]]\npoint = [{math.cos(a)!r}, {math.sin(a)!r}]\n"
                   f"normal = [{-math.cos(a)!r}, {-math.sin(a)!r}]\nfinger_radius = 0.0\n"
                   "object_radius = 1.0\nstiffness = 30.0\npreload = 1.0\n" for a in angle)
    out = run_cli("analyze", write(tmp_path, text))
    assert out.returncode == 2 and f"at most {grasp_file.MAX_CONTACTS}" in out.stderr


def test_fig1_of_the_conftest_matches_the_example():
    example = grasp_file.read_grasp_file(EXAMPLES / "fig1_ffp_r50.toml").grasp
    ours = grasp_file.parse_grasp(fig1_text(finger_radius1="inf", object_radius1="0.0",
                                            finger_radius2="inf", object_radius2="0.0")).grasp
    for a, b in zip(example.contacts, ours.contacts, strict=True):
        np.testing.assert_array_equal(a.position, b.position)
    assert len(FIG1) == 3
