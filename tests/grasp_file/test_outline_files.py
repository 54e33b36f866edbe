"""Grasp files with an ``[outline]``: every contact checked against it, or placed on it.

The outlines' geometry itself is tested in tests/model/test_outlines.py (against
independent exact references); here, what a file makes of it, in both dimensions.
"""

import math

import numpy as np
import pytest
from conftest import run_cli, write

from graspnb import grasp_file
from graspnb.model import outlines

#: One outline of every kind, as the [outline] table's text, and the model's object.
OUTLINES = {
    "polygon": ("polygon = {vertices = [[-30.0, -20.0], [30.0, -20.0], [10.0, 25.0], "
                "[-20.0, 20.0]]}",
                outlines.Polygon([[-30.0, -20.0], [30.0, -20.0], [10.0, 25.0], [-20.0, 20.0]])),
    "circle": ("circle = {centre = [1.0, 2.0], radius = 30.0}",
               outlines.Circle([1.0, 2.0], 30.0)),
    "ellipse": ("ellipse = {centre = [0.0, 0.0], axes = [40.0, 25.0], angle = 0.3}",
                outlines.Ellipse([0.0, 0.0], [40.0, 25.0], 0.3)),
    "rounded_polygon": ("rounded_polygon = {vertices = [[-30.0, -20.0], [30.0, -20.0], "
                        "[0.0, 30.0]], radius = 6.0}",
                        outlines.RoundedPolygon([[-30.0, -20.0], [30.0, -20.0], [0.0, 30.0]],
                                                6.0)),
    "superellipse": ("superellipse = {centre = [0.0, 0.0], axes = [30.0, 20.0], exponent = 4.0}",
                     outlines.Superellipse([0.0, 0.0], [30.0, 20.0], 4.0)),
    "ellipsoid": ("ellipsoid = {semi_axes = [40.0, 30.0, 20.0], centre = [1.0, 0.0, -2.0]}",
                  outlines.Ellipsoid([40.0, 30.0, 20.0], None, [1.0, 0.0, -2.0])),
    "sphere": ("sphere = {centre = [0.0, 0.0, 0.0], radius = 25.0}",
               outlines.Sphere([0.0, 0.0, 0.0], 25.0)),
    "cylinder": ("cylinder = {centre = [0.0, 0.0, 0.0], axis = [0.0, 0.0, 1.0], radius = 20.0, "
                 "length = 60.0}",
                 outlines.Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 20.0, 60.0)),
    "box": ("box = {centre = [0.0, 0.0, 0.0], sides = [40.0, 30.0, 20.0]}",
            outlines.Box([0.0, 0.0, 0.0], [40.0, 30.0, 20.0])),
}
#: Places on each outline where the surface has a normal (rays from the centre).
AT = {"polygon": [0.0, 100.0, 200.0, 300.0], "circle": [0.0, 123.4, 250.0],
      "ellipse": [10.0, 95.0, 210.0, 333.0], "rounded_polygon": [0.0, 90.0, 215.0, 330.0],
      "superellipse": [0.0, 33.7, 45.0, 181.0, 290.0],
      "ellipsoid": [[0.0, 0.0], [35.0, 20.0], [200.0, -50.0]],
      "sphere": [[0.0, 90.0], [10.0, 10.0]], "cylinder": [[30.0, 0.0], [0.0, 80.0]],
      "box": [[0.0, 0.0], [90.0, 0.0], [0.0, -90.0]]}


def _contact(at, extra="") -> str:
    at_text = repr(at) if not isinstance(at, list) else f"[{at[0]!r}, {at[1]!r}]"
    return (f"[[contact]]\nat = {at_text}\nfinger_radius = 0.0\nstiffness = 30.0\n"
            f"preload = 1.0\n{extra}\n")


def _file(kind, contacts) -> str:
    return f"[outline]\n{OUTLINES[kind][0]}\n\n" + "".join(contacts)


@pytest.mark.parametrize("kind", OUTLINES)
def test_a_placed_contact_gets_the_outlines_point_normal_and_radius(kind):
    """Every outline kind: the contacts' point, normal and object radius (radii) are the
    outline's place, exactly (the place itself is checked against exact references in
    tests/model/test_outlines.py)."""
    loaded = grasp_file.parse_grasp(_file(kind, [_contact(a) for a in AT[kind]]),
                                    require_equilibrium=False)
    outline = OUTLINES[kind][1]
    g = loaded.grasps
    assert loaded.outline.kind == kind and len(loaded.placed) == len(AT[kind])
    for j, at in enumerate(AT[kind]):
        place = outline.place(at)
        np.testing.assert_array_equal(g.position[0, j], place.point)
        # (the model normalises the direction again: an ulp)
        np.testing.assert_allclose(g.direction[0, j], place.normal, rtol=0, atol=4e-16)
        if outline.dimension == 2:
            assert loaded.object_radius[j] == place.object_radius
            expected = 0.0 if math.isinf(place.object_radius) else 1.0 / place.object_radius
            assert g.object_curvature[0, j] == expected
        else:
            assert sorted(loaded.object_radii[j]) == sorted(place.object_radii)
            assert sorted(g.object_radii[0, j]) == sorted(place.object_radii)


def test_the_report_shows_what_was_placed():
    text = _file("ellipse", [_contact(a) for a in AT["ellipse"]])
    loaded = grasp_file.parse_grasp(text, require_equilibrium=False)
    report = grasp_file.analyze(loaded) if loaded.grasps.in_equilibrium()[0] else None
    rows = [{"contact": i, field: value, "feature": p.feature} for i, field, value, p in
            loaded.placed]
    assert rows[0] == {"contact": 1, "at": 10.0, "feature": "curve"}
    assert report is None  # these places do not balance: balance then analyze does
    balanced = grasp_file.balance(grasp_file.parse_grasp(text, require_equilibrium=False))
    loaded = grasp_file.parse_grasp(balanced["text"])
    report = grasp_file.analyze(loaded)
    assert [p["contact"] for p in report["placed"]] == [1, 2, 3, 4]
    assert report["placed"][2]["object_radius"] == loaded.object_radius[2]
    assert "contact 3 placed on the ellipse at 210 degrees (curve)" in grasp_file.format_report(
        report, loaded)


def test_a_vertex_has_no_normal_so_the_contact_gives_one():
    square = "polygon = {vertices = [[0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0]]}"
    base = f"[outline]\n{square}\n\n"
    flat = "finger_radius = inf\nstiffness = 30.0\npreload = 1.0\n"
    with pytest.raises(grasp_file.GraspFileError, match="contact 1: normal: lands on a vertex"):
        grasp_file.parse_grasp(base + f"[[contact]]\nvertex = 1\n{flat}",
                               require_equilibrium=False)
    loaded = grasp_file.parse_grasp(base + f"[[contact]]\nvertex = 1\nnormal = [1.0, 1.0]\n{flat}",
                                    require_equilibrium=False)
    assert loaded.grasps.position[0, 0].tolist() == [0.0, 0.0]
    assert loaded.object_radius == (0.0,)
    with pytest.raises(grasp_file.GraspFileError, match="contact 1: normal: normal .* rad from "
                                                        "the inward normals allowed"):
        grasp_file.parse_grasp(base + f"[[contact]]\nvertex = 1\nnormal = [1.0, -0.5]\n{flat}",
                               require_equilibrium=False)
    # A ray from the centre through a corner lands on the vertex too.
    with pytest.raises(grasp_file.GraspFileError, match="lands on a vertex"):
        grasp_file.parse_grasp(base + f"[[contact]]\nat = 225.0\n{flat}",
                               require_equilibrium=False)


@pytest.mark.parametrize("text, contact, field, words", [
    (_contact(30.0), 1, "at", "needs an [outline]"),
    (f"[outline]\n{OUTLINES['circle'][0]}\n" + _contact(30.0, "vertex = 1"), 1,
     "at and vertex", "not both"),
    (f"[outline]\n{OUTLINES['circle'][0]}\n" + _contact(30.0).replace("at = 30.0",
                                                                       "vertex = 1"), 1,
     "vertex", "is for a polygon's vertices"),
    (f"[outline]\n{OUTLINES['polygon'][0]}\n" + _contact(30.0).replace("at = 30.0",
                                                                       "vertex = 9"), 1,
     "vertex", "9"),
    (f"[outline]\n{OUTLINES['circle'][0]}\n" + _contact([10.0, 20.0]), 1, "at",
     "a polar angle [degrees] in a planar file"),
    (f"[outline]\n{OUTLINES['sphere'][0]}\n" + _contact(10.0), 1, "at",
     "[azimuth, elevation] [degrees] in a spatial file"),
    (f"[outline]\n{OUTLINES['circle'][0]}\n" + _contact(30.0).replace("at = 30.0", 'at = "N"'),
     1, "at", "a string"),
    (f"[outline]\n{OUTLINES['circle'][0]}\n" + _contact(30.0).replace("at = 30.0",
                                                                       "at = inf"), 1, "at",
     "finite"),
])
def test_a_bad_placement_is_one_line(text, contact, field, words):
    with pytest.raises(grasp_file.GraspFileError) as caught:
        grasp_file.parse_grasp(text, "bad.toml", require_equilibrium=False)
    error = caught.value
    assert "\n" not in str(error) and error.contact == contact and error.field == field
    assert words in str(error), str(error)


def _given(kind, at, **fields) -> str:
    """A contact written in full at ``at`` on the outline, with fields replaced."""
    place = OUTLINES[kind][1].place(at)
    values = {"point": place.point.tolist(), "normal": place.normal.tolist(),
              "finger_radius": 0.0, "stiffness": 30.0, "preload": 1.0}
    if place.dimension == 2:
        values["object_radius"] = place.object_radius
    else:
        values["object_radii"] = list(place.object_radii)
        values["object_direction"] = place.object_direction.tolist()
    values = {k: v for k, v in (values | fields).items() if v is not None}

    def toml(v):
        return (f"[{', '.join(toml(x) for x in v)}]" if isinstance(v, list) else
                "inf" if v == math.inf else repr(float(v)))

    return "[[contact]]\n" + "".join(f"{k} = {toml(v)}\n" for k, v in values.items()) + "\n"


@pytest.mark.parametrize("kind, at, fields, field, words", [
    # Found: planar outlines checked only the points: a wrong object radius, 5 mm where the
    # ellipse has 64 mm, changed the margin tenfold with no warning, and a tilted normal
    # was accepted.
    ("ellipse", 270.0, {"object_radius": 5.0}, "object_radius", "is 5, but the outline's"),
    ("ellipse", 270.0, {"normal": [0.1, 1.0]}, "normal", "is [0.1, 1], but the outline's"),
    ("ellipse", 270.0, {"point": [0.0, -26.0]}, "point", "is [0, -26], but the outline's"),
    ("circle", 90.0, {"object_radius": -30.0}, "object_radius", "is -30"),
    ("polygon", 100.0, {"object_radius": 3.0}, "object_radius", "is 3, but the outline's "
                                                                "(polygon) there is inf"),
    ("rounded_polygon", 0.0, {"object_radius": 6.0}, "object_radius", "there is inf"),
    ("superellipse", 45.0, {"normal": [-1.0, -0.9]}, "normal", "but the outline's"),
    ("sphere", [10.0, 10.0], {"object_radii": [20.0, 25.0]}, "object_radii", "is [20, 25]"),
    ("sphere", [35.0, 20.0], {"normal": [-0.8, -0.5, -0.2], "object_radius": 25.0,
                              "object_radii": None, "object_direction": None},
     "normal", "(sphere) there"),
    ("box", [0.0, 0.0], {"object_radii": [40.0, 1e9]}, "object_radii", "there is [inf, inf]"),
    ("cylinder", [30.0, 0.0], {"point": [17.0, 10.0, 0.0]}, "point", "(cylinder) there is"),
])
def test_a_contact_that_disagrees_with_the_outline_is_one_line(kind, at, fields, field, words):
    """One line naming the contact, the field, the value given and the outline's."""
    text = f"[outline]\n{OUTLINES[kind][0]}\n\n" + _given(kind, at, **fields)
    with pytest.raises(grasp_file.GraspFileError) as caught:
        grasp_file.parse_grasp(text, "bad.toml", require_equilibrium=False)
    error = caught.value
    assert "\n" not in str(error) and error.contact == 1 and error.field == field
    assert words in str(error) and "geometry_tolerance" in str(error), str(error)


def test_a_principal_direction_turned_is_refused():
    place = OUTLINES["ellipsoid"][1].place([35.0, 20.0])
    d = np.cross(place.normal, place.object_direction)  # the other principal direction
    turned = (np.cos(0.2) * place.object_direction + np.sin(0.2) * d).tolist()
    text = (f"[outline]\n{OUTLINES['ellipsoid'][0]}\n\n"
            + _given("ellipsoid", [35.0, 20.0], object_direction=turned))
    with pytest.raises(grasp_file.GraspFileError, match="contact 1: object_direction: is"):
        grasp_file.parse_grasp(text, require_equilibrium=False)


@pytest.mark.parametrize("kind", OUTLINES)
def test_contacts_typed_with_seven_digits_agree_with_their_outline(kind):
    """What a person types (7 significant digits) meets the default geometry_tolerance."""
    def rounded(v):
        return [float(f"{x:.7g}") for x in v] if isinstance(v, list) else float(f"{v:.7g}")

    contacts = []
    for at in AT[kind]:
        place = OUTLINES[kind][1].place(at)
        fields = {"point": rounded(place.point.tolist()),
                  "normal": rounded(place.normal.tolist())}
        if place.dimension == 2:
            fields["object_radius"] = rounded(place.object_radius)
        else:
            fields["object_radii"] = rounded(list(place.object_radii))
            fields["object_direction"] = rounded(place.object_direction.tolist())
        contacts.append(_given(kind, at, **fields))
    loaded = grasp_file.parse_grasp(f"[outline]\n{OUTLINES[kind][0]}\n\n" + "".join(contacts),
                                    require_equilibrium=False)
    assert loaded.n_contacts == len(AT[kind])


@pytest.mark.parametrize("size", [1e-200, 1e-90, 1e-20, 1e20, 1e140, 1e200])
def test_huge_and_tiny_outlines_are_judged_as_outlines(size):
    """Found: an outline of radius 1e200 turned the point check into NaN, which passed.

    Three pointed tips round a circle, their springs scaled with it (k R fixed, a change of
    unit): neutral at every size (the circle turns freely, an exact symmetry). Past 1e150 mm
    from O, or within 1e-100 mm of each other, the grasp itself is refused with the reason
    (its terms hold the squares of the positions, and of a turn's unit)."""
    circle = f"circle = {{centre = [0.0, 0.0], radius = {size!r}}}"
    contacts = "".join(
        f"[[contact]]\nat = {a!r}\nfinger_radius = 0.0\nstiffness = {900 / size!r}\n"
        "preload = 1.0\n\n" for a in (0.0, 120.0, 240.0))
    text = f"[outline]\n{circle}\n\n{contacts}"
    wrong = (f"[[contact]]\npoint = [{size!r}, 0.0]\nnormal = [-1.0, 0.1]\nfinger_radius = 0.0\n"
             f"object_radius = {size!r}\nstiffness = 30.0\npreload = 1.0\n")
    with pytest.raises(grasp_file.GraspFileError, match="contact 1: normal: is"):
        grasp_file.parse_grasp(f"[outline]\n{circle}\n\n{wrong}", require_equilibrium=False)
    off = wrong.replace(f"point = [{size!r}, 0.0]", f"point = [{size * 1.1!r}, 0.0]").replace(
        "[-1.0, 0.1]", "[-1.0, 0.0]")
    with pytest.raises(grasp_file.GraspFileError, match="contact 1: point: is"):
        grasp_file.parse_grasp(f"[outline]\n{circle}\n\n{off}", require_equilibrium=False)
    if size > 1e150 or size < 1e-100:
        words = "more than 1e.150 mm from O" if size > 1 else "less than 1e-100 mm"
        with pytest.raises(grasp_file.GraspFileError, match=words):
            grasp_file.parse_grasp(text)
        return
    loaded = grasp_file.parse_grasp(text)
    np.testing.assert_allclose(np.linalg.norm(loaded.grasps.position[0] / size, axis=1), 1.0,
                               rtol=1e-15)
    assert loaded.object_radius == (size,) * 3
    report = grasp_file.analyze(loaded)
    assert report["status"] == "neutral (symmetry)"
    assert "turns about (0, 0) (the circle's centre)" in report["reason"]


def test_the_geometry_tolerance_is_the_files():
    radius = OUTLINES["ellipse"][1].place(270.0).object_radius * 1.01
    text = f"[outline]\n{OUTLINES['ellipse'][0]}\n\n" + _given("ellipse", 270.0,
                                                                object_radius=radius)
    with pytest.raises(grasp_file.GraspFileError, match="geometry_tolerance 1e-05"):
        grasp_file.parse_grasp(text, require_equilibrium=False)
    loose = grasp_file.parse_grasp("geometry_tolerance = 0.01\n" + text,
                                   require_equilibrium=False)
    assert loose.geometry_tolerance == 0.01 and loose.object_radius == (radius,)
    for bad in ("-1.0", "1.0", '"tight"', "nan"):
        with pytest.raises(grasp_file.GraspFileError, match="geometry_tolerance"):
            grasp_file.parse_grasp(f"geometry_tolerance = {bad}\n" + text,
                                   require_equilibrium=False)


def test_the_older_ellipsoid_table_is_the_same_outline():
    new = f"[outline]\n{OUTLINES['ellipsoid'][0]}\n\n" + _contact([35.0, 20.0])
    old = ("[ellipsoid]\nsemi_axes = [40.0, 30.0, 20.0]\ncentre = [1.0, 0.0, -2.0]\n\n"
           + _contact([35.0, 20.0]))
    a, b = (grasp_file.parse_grasp(t, require_equilibrium=False) for t in (new, old))
    np.testing.assert_array_equal(a.grasps.position, b.grasps.position)
    assert a.ellipsoid.semi_axes == b.ellipsoid.semi_axes == (40.0, 30.0, 20.0)
    with pytest.raises(grasp_file.GraspFileError, match="not both"):
        grasp_file.parse_grasp(new.replace("[[contact]]", old.split("\n\n")[0] + "\n\n[[contact]]",
                                           1), require_equilibrium=False)


def test_the_command_line_reads_a_placed_spatial_file(tmp_path):
    """A sphere held by six fingers placed on it, through analyze and balance."""
    places = [[0.0, 0.0], [180.0, 0.0], [90.0, 0.0], [270.0, 0.0], [0.0, 90.0], [0.0, -90.0]]
    text = _file("sphere", [_contact(a).replace("finger_radius = 0.0", "finger_radius = 5.0")
                            for a in places])
    out = run_cli("analyze", write(tmp_path, text), "--json")
    assert out.returncode == 0, out.stderr
    import json

    data = json.loads(out.stdout)
    assert data["dimension"] == 3 and data["outline"] == "sphere" and len(data["placed"]) == 6
    assert data["status"] == "neutral (symmetry)"  # a sphere's turns are free
