"""The [outline] table of grasp files (graspnb.grasp_file._outline.parse_outline)."""

import math
import re
import tomllib

import numpy as np
import pytest

from graspnb.grasp_file._outline import FIELD_TEXTS, OUTLINE_FIELDS, REQUIRED, parse_outline
from graspnb.grasp_file._read import GraspFileError
from graspnb.model import outlines as ol


def table(text):
    """The value of the [outline] table of a file's text."""
    return tomllib.loads("[outline]\n" + text)["outline"]


GOOD = [
    (2, "polygon = {vertices = [[-30.0, -15.0], [30.0, -15.0], [0.0, 52.0]]}", ol.Polygon,
     {"vertices": [[-30.0, -15.0], [30.0, -15.0], [0.0, 52.0]]}),
    (2, "circle = {centre = [1.0, 2.0], radius = 30}", ol.Circle,
     {"centre": [1.0, 2.0], "radius": 30.0}),
    (2, "circle = {radius = 30.0}", ol.Circle, {"centre": [0.0, 0.0], "radius": 30.0}),
    (2, "ellipse = {centre = [0, 0], axes = [40, 25], angle = 0.5}", ol.Ellipse,
     {"centre": [0.0, 0.0], "axes": (40.0, 25.0), "angle": 0.5}),
    (2, "rounded_polygon = {vertices = [[0, 0], [40, 0], [40, 30], [0, 30]], radius = 5}",
     ol.RoundedPolygon, {"vertices": [[0, 0], [40, 0], [40, 30], [0, 30]], "radius": 5.0}),
    (2, "superellipse = {centre = [0, 0], axes = [40, 25], exponent = 4, angle = 0.1}",
     ol.Superellipse, {"axes": (40.0, 25.0), "exponent": 4.0, "angle": 0.1}),
    (3, "ellipsoid = {semi_axes = [40, 30, 20]}", ol.Ellipsoid,
     {"semi_axes": (40.0, 30.0, 20.0), "centre": [0.0, 0.0, 0.0]}),
    (3, "ellipsoid = {semi_axes = [40, 30, 20], axes = [[0, 1, 0], [1, 0, 0], [0, 0, 1]], "
        "centre = [1, 2, 3]}", ol.Ellipsoid,
     {"axes": [[0, 1, 0], [1, 0, 0], [0, 0, 1]], "centre": [1.0, 2.0, 3.0]}),
    (3, "sphere = {centre = [0, 0, 5], radius = 25}", ol.Sphere, {"radius": 25.0}),
    (3, "cylinder = {axis = [0, 0, 2], radius = 10, length = 40}", ol.Cylinder,
     {"axis": [0.0, 0.0, 1.0], "radius": 10.0, "length": 40.0}),
    (3, "box = {centre = [0, 0, 0], sides = [40, 30, 20]}", ol.Box,
     {"sides": (40.0, 30.0, 20.0), "axes": np.eye(3)}),
]


@pytest.mark.parametrize("dimension, text, cls, fields", GOOD, ids=[g[1].split(" ")[0] + str(i)
                                                                    for i, g in enumerate(GOOD)])
def test_every_kind_is_read(dimension, text, cls, fields):
    outline = parse_outline(table(text), "f.toml", dimension)
    assert type(outline) is cls and outline.kind in text and outline.dimension == dimension
    for name, value in fields.items():
        got = getattr(outline, name)
        if isinstance(value, float):
            assert got == value
        else:
            np.testing.assert_allclose(np.asarray(got, dtype=float), np.asarray(value, float))


def test_the_parsed_outline_places_contacts():
    outline = parse_outline(table("ellipse = {centre = [0.0, 0.0], axes = [40.0, 25.0]}"),
                            "f.toml", 2)
    assert outline.place(270.0).object_radius == 64.0
    assert outline.check([0.0, -25.0], [0.0, 1.0], 64.0) == []


def test_the_field_texts_list_every_field_of_every_kind():
    assert set(OUTLINE_FIELDS) == set(ol.KINDS) == set(FIELD_TEXTS) == set(REQUIRED)
    for kind, text in OUTLINE_FIELDS.items():
        for name in FIELD_TEXTS[kind]:
            assert f"{name} = " in text
        assert all(name in FIELD_TEXTS[kind] for name in REQUIRED[kind])


PLANAR = "a planar file gives polygon, circle, ellipse, rounded_polygon or superellipse"
SPATIAL = "a spatial file gives ellipsoid, sphere, cylinder or box"

BAD = [
    # The table itself.
    (2, "", "outline", rf"must be a table with one shape, such as ellipse = .*; {PLANAR}; got an "
                       "empty table"),
    (2, "circle = {radius = 1}\nellipse = {axes = [1, 2]}", "outline",
     r"got 2 keys \(circle, ellipse\)"),
    (2, 5, "outline", r"got int 5"),
    (2, "elipse = {axes = [1, 2]}", "outline.elipse",
     rf"unknown shape \(did you mean 'ellipse'\?\); {PLANAR}$"),
    (3, "bx = {sides = [1, 2, 3]}", "outline.bx", rf"unknown shape \(did you mean 'box'\?\); "
                                                  rf"{SPATIAL}$"),
    (2, "triangle = {}", "outline.triangle",
     rf"^f.toml: outline.triangle: unknown shape; {PLANAR}"),
    (2, "box = {sides = [1, 2, 3]}", "outline.box", rf"is a spatial shape: {PLANAR}$"),
    (3, "circle = {radius = 1}", "outline.circle", rf"is a planar shape: {SPATIAL}$"),
    (2, 'circle = "round"', "outline.circle", r"must be a table \{centre = .*radius = .*\}, got "
                                              r"a string 'round'"),
    # Fields.
    (2, "ellipse = {axis = [1, 2]}", "outline.ellipse",
     r"unknown field 'axis' \(did you mean 'axes'\?\); ellipse has the fields centre, axes, "
     r"angle: centre = "),
    (2, "circle = {centre = [0, 0]}", "outline.circle",
     r"missing: radius = a finite number > 0 \[mm\]$"),
    (3, "cylinder = {axis = [0, 0, 1], radius = 1}", "outline.cylinder",
     r"missing: length = a finite number > 0 \[mm\], between the caps"),
    (2, "polygon = {}", "outline.polygon", r"missing: vertices = at least 3 points"),
    # Numbers.
    (2, 'circle = {radius = "inf"}', "outline.circle",
     r"radius must be a finite number > 0 \[mm\], got a string 'inf' \(write inf without "
     r"quotes\)"),
    (2, "circle = {radius = true}", "outline.circle", r"radius must be .*, got a boolean True"),
    (2, "circle = {radius = -1}", "outline.circle", r"radius must be a finite number > 0 \[mm\], "
                                                    r"got -1.0$"),
    (2, "circle = {radius = inf}", "outline.circle", r"radius must be a finite number > 0"),
    (2, "circle = {radius = nan}", "outline.circle", r"radius must be a finite number > 0"),
    (2, "circle = {radius = 1e-320}", "outline.circle", r"radius must be at least 2.23e-308 mm"),
    (2, "circle = {radius = 1e308}", "outline.circle", r"radius is too large"),
    (2, f"circle = {{radius = 1{'0' * 400}}}", "outline.circle",
     r"got an integer of 401 digits \(too large for float64\)"),
    (2, "circle = {centre = [0, 0, 0], radius = 1}", "outline.circle",
     r"centre must be 2 finite numbers \[x, y\] \[mm\] \(optional: the origin\); got 3 values"),
    (2, "circle = {centre = 0, radius = 1}", "outline.circle", r"centre must be .*; got int 0"),
    (2, "circle = {centre = [0, nan], radius = 1}", "outline.circle",
     r"centre must be 2 finite numbers"),
    (2, "ellipse = {axes = [40, 0]}", "outline.ellipse", r"axes must be 2 finite numbers > 0"),
    (2, "ellipse = {axes = [40, 20], angle = inf}", "outline.ellipse",
     r"angle must be a finite number \[rad\]"),
    (2, "ellipse = {axes = [40, 20], angle = [1]}", "outline.ellipse",
     r"angle must be a finite number \[rad\], of the a axis from x \(optional: 0\), got an "
     r"array \[1\]"),
    (2, "superellipse = {axes = [40, 20], exponent = 1.5}", "outline.superellipse",
     r"exponent must be a finite number >= 2 \(2 is an ellipse\), got 1.5"),
    (2, "polygon = {vertices = [[0, 0], [1, 0]]}", "outline.polygon",
     r"vertices must be at least 3 points \[x, y\]; got 2"),
    (2, "polygon = {vertices = [[0, 0], [1, 0], [1]]}", "outline.polygon",
     r"vertices must be at least 3 points .*; got 1 values"),
    (2, "polygon = {vertices = [[0, 0], [2, 2], [2, 0], [0, 2]]}", "outline.polygon",
     r"vertices must make a simple polygon: side 1-2 and side 3-4 cross or touch"),
    (2, "polygon = {vertices = [[0, 0], [1, 0], [2, 0], [0, 1]]}", "outline.polygon",
     r"vertices 2 \[1.0, 0.0\] lies on the straight line between its neighbours"),
    (2, "rounded_polygon = {vertices = [[0, 0], [10, 0], [10, 10], [0, 10]], radius = 6}",
     "outline.rounded_polygon", r"radius 6 mm does not fit: .* the largest radius that fits is "
                                r"5 mm$"),
    (2, "rounded_polygon = {vertices = [[0, 0], [10, 0], [5, 2], [10, 10], [0, 10]], "
        "radius = 1}", "outline.rounded_polygon", r"vertices must make a convex polygon"),
    (3, "ellipsoid = {semi_axes = [40, 30]}", "outline.ellipsoid",
     r"semi_axes must be 3 finite numbers > 0 \[mm\]; got 2 values"),
    (3, "ellipsoid = {semi_axes = [40, 30, 20], axes = [[1, 0, 0], [0, 1, 0]]}",
     "outline.ellipsoid", r"axes must be 3 rows of 3 finite numbers, .*; got 2 values"),
    (3, "ellipsoid = {semi_axes = [40, 30, 20], axes = [[1, 0, 0], [0, 1, 0], [0, 1, 1]]}",
     "outline.ellipsoid", r"axes must be 3 rows of 3 finite numbers, orthonormal: .* off the "
                          r"identity by"),
    (3, "cylinder = {axis = [0, 0, 0], radius = 1, length = 2}", "outline.cylinder",
     r"axis must not be zero"),
    (3, "box = {sides = [40, 30, -20]}", "outline.box", r"sides must be 3 finite numbers > 0"),
]


@pytest.mark.parametrize("dimension, text, field, message", BAD,
                         ids=[f"bad-{i}" for i in range(len(BAD))])
def test_bad_tables_say_what_is_accepted_in_one_line(dimension, text, field, message):
    data = table(text) if isinstance(text, str) else text
    with pytest.raises(GraspFileError) as caught:
        parse_outline(data, "f.toml", dimension)
    error = caught.value
    assert error.field == field and error.path == "f.toml" and error.contact is None
    text = str(error)
    assert "\n" not in text and text.startswith(f"f.toml: {field}: ")
    assert re.search(message, text), text


def test_the_dimension_is_2_or_3():
    with pytest.raises(ValueError, match="dimension must be 2 or 3"):
        parse_outline({"circle": {"radius": 1.0}}, "f.toml", 4)


def test_an_angle_is_in_radians_and_inf_is_refused_where_a_length_is_due():
    outline = parse_outline(table(f"ellipse = {{axes = [40, 25], angle = {math.pi / 2}}}"),
                            "f.toml", 2)
    np.testing.assert_allclose(outline.place(90.0).point, [0.0, 40.0], atol=1e-13)
