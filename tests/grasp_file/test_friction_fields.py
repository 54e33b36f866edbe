"""Grasp files with sticking contacts: friction = "stick"."""



import numpy as np
import pytest

from graspnb import Contact, Grasp
from graspnb.model import friction

# --- grasp files: friction = "stick" ----------------------------------------------------

PINCH = """
name = "Fig. 6 pinch, sticking"
[[contact]]
point = [-20.0, 0.0]
normal = [1.0, 0.0]
finger_radius = 0.0
object_radius = inf
stiffness = 30.0
preload = 3.0
{extra}
[[contact]]
point = [20.0, 0.0]
normal = [-1.0, 0.0]
finger_radius = 0.0
object_radius = inf
stiffness = 30.0
preload = 3.0
{extra}
"""


@pytest.mark.parametrize("kt, stable", [(0.14, False), (0.16, True)])
def test_grasp_file_with_sticking_contacts(kt, stable):
    from graspnb.grasp_file import analyze, format_report, parse_grasp

    loaded = parse_grasp(PINCH.format(extra=f'friction = "stick"\ntangential_stiffness = {kt}'))
    report = analyze(loaded)
    assert report["stable"] is stable and report["sticking_contacts"] == [1, 2]
    expected = friction.assess_sticking(loaded.grasp.as_array(), kt)
    assert report["status"] == expected.status[0]
    K = np.array(report["stiffness_matrix"])
    assert K[1, 1] == pytest.approx(2 * kt) and K[2, 2] == pytest.approx(2 * kt * 400 - 120)
    assert sum(r["least_stable_motion_share"] for r in report["contributions"]) == \
        pytest.approx(report["margin"], rel=1e-9, abs=1e-12)
    assert "sticking contacts" in format_report(report, loaded)
    frictionless = analyze(parse_grasp(PINCH.format(extra="")))
    assert frictionless["sticking_contacts"] == []
    assert abs(frictionless["stiffness_matrix"][1][1]) < 1e-12  # nothing holds it sideways


@pytest.mark.slow
def test_grasp_file_critical_and_simulation_with_sticking_contacts():
    """--critical moves contact 1 along its normal with the sticking springs kept; the verdict
    on either side of the value found agrees with assess_sticking; the simulation agrees."""
    from graspnb.grasp_file import critical, parse_grasp, simulate

    loaded = parse_grasp(PINCH.format(extra='friction = "stick"\ntangential_stiffness = 0.16'))
    found = critical(loaded, "contact.1.offset", (0.0, 10.0))
    assert found["stable_when"] == "<"
    for offset, stable in ((found["value"] - 1e-6, True), (found["value"] + 1e-6, False)):
        contacts = list(loaded.grasp.contacts)
        c = contacts[0]
        contacts[0] = Contact(c.position + offset * c.direction, c.direction,
                              c.finger_curvature, c.object_curvature, c.stiffness, c.preload)
        moved = Grasp(contacts)
        assert friction.assess_sticking_grasp(moved, 0.16).stable is stable
    sim = simulate(loaded, True)
    assert sim["stable"] is True and sim["agrees"] is True


@pytest.mark.parametrize("extra, field", [
    ('friction = "slip"', "friction"),
    ('friction = "stick"', "tangential_stiffness"),
    ("tangential_stiffness = 5.0", "tangential_stiffness"),
    ('friction = "stick"\ntangential_stiffness = -1.0', "tangential_stiffness"),
    ('friction = "stick"\ntangential_stiffness = 1.0\nrotational_stiffness = "inf"',
     "rotational_stiffness"),
    ('frictoin = "stick"', "frictoin")])
def test_grasp_file_rejects_bad_friction_fields(extra, field):
    from graspnb.grasp_file import GraspFileError, parse_grasp

    with pytest.raises(GraspFileError, match=field) as caught:
        parse_grasp(PINCH.format(extra=extra))
    assert caught.value.contact == 1

