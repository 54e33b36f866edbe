"""The analyze report: verdicts of the examples against results that do not come from the
file reader (the paper's Table 1, and the Hessian of the contact potential, which uses
neither Eq. 5 nor Eq. 7), and the per-contact terms."""

import json
import math

import numpy as np
import pytest
import sympy as sp
from conftest import EXAMPLES, run_cli

from graspnb import assess_stability, grasp_file
from graspnb.model.contact import F_n0
from graspnb.model.contributions import contributions
from graspnb.model.potential import contact_overlap, grasp_potential
from graspnb.studies import paper

TABLE1_FILES = sorted(EXAMPLES.glob("table1_case*.toml"))
R_TABLE1_FILES = 30.0  # [mm] the r stated in those files


def printed_table1(shapes):
    """Table 1's finite column at k = 30 N/mm, F_n0 = 3 N: (relation, r*)."""
    row = next(r for r in paper.PAPER_TABLE_1 if r.shapes == shapes)
    values = {paper.k1: 30, paper.k2: 30, paper.k3: 30, F_n0: 3}
    return row.finite.relation, float(row.finite.value.subs(values))


@pytest.mark.parametrize("path", TABLE1_FILES, ids=lambda p: p.stem)
def test_table1_examples_agree_with_the_paper(path):
    shapes = path.stem.split("_")[-1]
    relation, r_star = printed_table1(shapes)
    report = grasp_file.analyze(grasp_file.read_grasp_file(path))
    stable = R_TABLE1_FILES > r_star if relation == ">" else R_TABLE1_FILES < r_star
    assert report["stable"] is stable and report["status"] == ("stable" if stable else "unstable")


def hessian_verdict(grasp):
    """Signs of the eigenvalues of the contact potential's Hessian at rest (exact, sympy)."""
    pose = sp.symbols("x y theta", real=True)
    V = grasp_potential(grasp.contacts, pose, backend=sp)
    H = np.array(sp.hessian(V, pose).subs(dict.fromkeys(pose, 0)), dtype=float)
    # Compare in units where a rotation moves the contacts about as far as a translation.
    _, length = grasp.as_array().reference()
    scale = np.diag([1.0, 1.0, 1.0 / float(length[0])])
    return np.linalg.eigvalsh(scale @ H @ scale) / np.abs(H).max()


@pytest.mark.parametrize("name, expected", [
    ("four_fingers.toml", "stable"),
    ("concave_tip.toml", "stable"),
    ("fig1_ffp_r50.toml", "unstable"),
    ("fig6_pinch_pointed.toml", "marginal"),  # zero: beyond it, a symmetry (neutral)
    ("fig6_pinch_flat.toml", "unstable"),
])
def test_other_examples_agree_with_the_contact_potential(name, expected):
    """The verdict against the Hessian of V (a second route, no Eq. 5 or 7)."""
    loaded = grasp_file.read_grasp_file(EXAMPLES / name)
    report = grasp_file.analyze(loaded)
    values = hessian_verdict(loaded.grasp)
    # The Hessian's smallest eigenvalue is clearly negative, clearly positive, or zero (a
    # free slide without friction, Fig. 6) to rounding.
    from_potential = ("unstable" if values[0] < -1e-9 else
                      "marginal" if values[0] < 1e-9 else "stable")
    assert from_potential == expected
    assert report["status"] == ("neutral (symmetry)" if expected == "marginal" else expected)


def test_pinch_slides_freely_along_the_fingers():
    """Fig. 6 with pointed tips: the one motion with no stiffness is the slide along y."""
    report = grasp_file.analyze(grasp_file.read_grasp_file(EXAMPLES / "fig6_pinch_pointed.toml"))
    dx, dy, dtheta = report["least_stable_motion"]
    assert abs(dy) == pytest.approx(1.0) and abs(dx) < 1e-12 and abs(dtheta) < 1e-12


def test_json_report_is_consistent():
    """K about O, the per-contact terms and the least stable motion fit together."""
    path = EXAMPLES / "four_fingers.toml"
    loaded = grasp_file.read_grasp_file(path)
    out = run_cli("analyze", path, "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    for key in ("stable", "reason", "dof", "in_equilibrium", "net_wrench", "stiffness_matrix",
                "contributions", "status", "margin", "scaled_margin"):
        assert key in report
    assert "relative_margin" not in report  # frame-dependent: not reported as a property
    assert report["in_equilibrium"] is True and report["dof"] == 3
    K = np.array(report["stiffness_matrix"])
    np.testing.assert_allclose(K, loaded.grasp.stiffness_matrix(), rtol=1e-12)
    rows = report["contributions"]
    assert [r["contact"] for r in rows] == [1, 2, 3, 4]
    assert sum(r["rotational_stiffness"] for r in rows) == pytest.approx(K[2, 2], rel=1e-12)
    assert sum(r["least_stable_motion_share"] for r in rows) == pytest.approx(
        report["margin"], rel=1e-9)
    q = np.array(report["least_stable_motion"])
    assert q @ K @ q == pytest.approx(report["margin"], rel=1e-9)


def test_pointed_tip_on_a_face_contributes_its_distance_times_the_preload():
    """Table 1's +-F_n0 d terms, as reported per contact about O for ffp at r = 50 mm."""
    report = grasp_file.analyze(grasp_file.read_grasp_file(EXAMPLES / "fig1_ffp_r50.toml"))
    terms = [r["rotational_stiffness_preload"] for r in report["contributions"]]
    np.testing.assert_allclose(terms, [-3 * 30, -3 * 30, 3 * 50], rtol=1e-5)


def test_text_report_is_readable():
    out = run_cli("analyze", EXAMPLES / "concave_tip.toml")
    assert out.returncode == 0, out.stderr
    assert "verdict: STABLE" in out.stdout and "stiffness matrix about O" in out.stdout
    assert "-100" in out.stdout  # the concave tip's radius, as written
    assert "relative" not in out.stdout.split("\n")[2]  # no frame-dependent number as a property


def test_tied_contacts_are_named_together():
    """Found: 'contact 1 destabilises the least stable motion most' while 1 and 2 tie."""
    out = run_cli("analyze", EXAMPLES / "fig1_ffp_r50.toml")
    assert "contacts 1 and 2 destabilise the least stable motion most" in out.stdout


def test_rigid_contacts_through_o_add_no_spring_term():
    """Found: every rigid contact printed k_theta = inf, though the lines meet at O (to the
    file's precision), where a rotation does not load them."""
    out = run_cli("analyze", EXAMPLES / "fig1_ffp_rigid_r70.toml", "--json")
    report = json.loads(out.stdout)
    assert report["dof"] == 1 and report["stable"]
    springs = [row["rotational_stiffness_spring"] for row in report["contributions"]]
    assert springs == [0.0, 0.0, 0.0]
    text = run_cli("analyze", EXAMPLES / "fig1_ffp_rigid_r70.toml").stdout
    assert "constraint " not in text.split("per contact")[1]


def _shares(grasp):
    verdict = assess_stability(grasp)
    return np.array([row["least_stable_motion_share"]
                     for row in contributions(grasp.as_array(), verdict)])


@pytest.mark.parametrize("rotation, translation", [
    (0.0, (0.0, -20.0 / 3.0)), (0.0, (0.0, -100.0)), (0.6458, (0.0, 0.0)),
    (2.0, (1e4, -1e4)),
])
def test_shares_are_the_same_in_every_frame(rotation, translation):
    """Found: the shares were said to depend on the point rotations are measured about
    (+0.105 about O, +0.118 about the centroid, +0.314 about (0, 100) for contact 3). That
    holds for the coordinate Hessian of each contact's energy; the reported share is the
    second derivative along the motion as a rigid motion, and does not change."""
    grasp = grasp_file.read_grasp_file(EXAMPLES / "fig1_ffp_r50.toml").grasp
    np.testing.assert_allclose(_shares(grasp.moved(rotation, translation)), _shares(grasp),
                               rtol=1e-9, atol=1e-12)


def test_a_share_is_the_energy_along_the_motion_as_a_rigid_motion():
    """The share against a second difference of the exact overlap energy (no Eq. 5 or 7)
    along the least stable motion, taken as a turn about its fixed centre."""
    grasp = grasp_file.read_grasp_file(EXAMPLES / "fig1_ffp_r50.toml").grasp
    dx, dy, dtheta = assess_stability(grasp).modes[:, 0]
    centre = np.array([-dy / dtheta, dx / dtheta])  # the point that does not move

    def pose(t):
        c, s = math.cos(dtheta * t), math.sin(dtheta * t)
        origin = centre - np.array([[c, -s], [s, c]]) @ centre
        return (origin[0], origin[1], dtheta * t)

    h = 1e-3
    for contact, share in zip(grasp.contacts, _shares(grasp), strict=True):
        def energy(t, c=contact):
            w = contact_overlap(c, pose(t))
            return c.preload * w + 0.5 * c.stiffness * w * w

        second = (energy(h) - 2 * energy(0.0) + energy(-h)) / h**2
        assert second == pytest.approx(share, rel=1e-5)


@pytest.mark.parametrize("radius", ["1e100", "1e308"])
def test_a_huge_tip_radius_keeps_the_springs_in_the_report(radius):
    """Found: with tip 3's radius 1e308 the report's matrix came out of inf * 0 as NaN (with
    RuntimeWarnings, which the test configuration turns into errors), and with 1e100 the one
    noise floor for the whole matrix printed the springs' 45 N/mm as 0."""
    text = (EXAMPLES / "fig1_ffp_r50.toml").read_text()
    assert text.count("finger_radius = 0.0") == 1
    loaded = grasp_file.parse_grasp(text.replace("finger_radius = 0.0",
                                                 f"finger_radius = {radius}"))
    report = grasp_file.analyze(loaded)
    K = np.array(report["stiffness_matrix"])
    assert not np.isnan(K).any() and K[2, 2] == pytest.approx(3.0 * float(radius))
    np.testing.assert_allclose(K[:2, :2], [[45.0, 0.0], [0.0, 45.0]], rtol=1e-6, atol=1e-9)
    assert K[0, 2] == pytest.approx(-3.00031, abs=1e-5)
    assert K[2, 0] == pytest.approx(-3.00031, abs=1e-5)
    lines = grasp_file.format_report(report, loaded).splitlines()
    at = lines.index(next(line for line in lines if line.startswith("stiffness matrix")))
    assert lines[at + 1].split()[0] == "45" and lines[at + 2].split()[1] == "45"
    assert report["stable"] and report["margin"] == pytest.approx(45.0, rel=1e-3)


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.stem)
def test_one_report_for_both_dimensions(path):
    """The same keys for planar and spatial files; one eigenvalue per degree of freedom.

    Found: the spatial JSON padded its eigenvalues with the string "nan" past the
    degrees of freedom, and had no per-contact shares."""
    loaded = grasp_file.read_grasp_file(path)
    report = grasp_file.analyze(loaded)
    planar = grasp_file.analyze(grasp_file.read_grasp_file(EXAMPLES / "fig1_ffp_r50.toml"))
    assert report.keys() == planar.keys()
    assert report["dimension"] == loaded.dimension == (3 if loaded.spatial else 2)
    assert len(report["eigenvalues"]) == report["dof"]
    assert all(math.isfinite(v) for v in report["eigenvalues"])
    shares = [row["least_stable_motion_share"] for row in report["contributions"]]
    if report["dof"] and report["status"] != "undetermined":
        assert math.isclose(sum(shares), report["margin"], rel_tol=1e-6,
                            abs_tol=1e-12 * max(abs(v) for v in report["eigenvalues"]))
    text = grasp_file.format_report(report, loaded)
    assert text.count("\n") >= 8 and ("spatial" in text.splitlines()[0]) == loaded.spatial
