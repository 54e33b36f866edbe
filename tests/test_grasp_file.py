"""Grasp files and ``python -m graspnb analyze``, run as a user runs them.

The examples are checked against results that do not come from the file reader: the paper's
Table 1 for the eight limit cases, and the Hessian of the contact potential
(graspnb.model.potential, which uses neither Eq. 5 nor Eq. 7) for the others. Every error class
of a bad file is a test.
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from graspnb import cli, grasp_file
from graspnb.model.contact import F_n0
from graspnb.model.potential import grasp_potential
from graspnb.studies import paper, tips

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TABLE1_FILES = sorted(EXAMPLES.glob("table1_case*.toml"))
R_TABLE1_FILES = 30.0  # [mm] the r stated in those files
# Six or seven typed digits (0.866025, 25.980762) move r* by about 1e-5 mm; see the tests.
FILE_DIGITS = 1e-4


def run(*args):
    return subprocess.run([sys.executable, "-m", "graspnb", *args], capture_output=True,
                          text=True, timeout=120)


def printed_table1(shapes):
    """Table 1's finite column at k = 30 N/mm, F_n0 = 3 N: (relation, r*)."""
    row = next(r for r in paper.PAPER_TABLE_1 if r.shapes == shapes)
    values = {paper.k1: 30, paper.k2: 30, paper.k3: 30, F_n0: 3}
    return row.finite.relation, float(row.finite.value.subs(values))


def test_every_example_is_covered():
    names = {p.name for p in EXAMPLES.glob("*.toml")}
    assert len(TABLE1_FILES) == 8
    assert {"fig6_pinch_pointed.toml", "fig6_pinch_flat.toml", "four_fingers.toml",
            "concave_tip.toml", "fig1_ffp_r50.toml", "fig1_ffp_rigid_r70.toml"} <= names


@pytest.mark.parametrize("path", TABLE1_FILES, ids=lambda p: p.stem)
def test_table1_examples_agree_with_the_paper(path):
    """Verdict at r = 30 mm and the critical offset of contact 3, against Table 1 as printed."""
    shapes = path.stem.split("_")[-1]
    relation, r_star = printed_table1(shapes)
    out = run("analyze", str(path), "--json", "--critical", "contact.3.offset")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    stable = R_TABLE1_FILES > r_star if relation == ">" else R_TABLE1_FILES < r_star
    assert report["stable"] is stable and report["status"] == ("stable" if stable else "unstable")
    # Contact 3 pushes along -y: an offset s along its normal puts it at r = 30 - s.
    found = report["critical"]
    assert R_TABLE1_FILES - found["value"] == pytest.approx(r_star, abs=FILE_DIGITS)
    assert found["stable_when"] == ("<" if relation == ">" else ">")


def test_issue_example_critical_tip_radius():
    """ffp at r = 50 mm: a tip radius above 60 + 4 eps - 50 = 10.0667 mm makes it stable."""
    path = EXAMPLES / "fig1_ffp_r50.toml"
    out = run("analyze", str(path), "--json", "--critical", "contact.3.finger_radius")
    assert out.returncode == 0, out.stderr
    found = json.loads(out.stdout)["critical"]
    assert found["parameter"] == "contact.3.finger_radius"
    assert found["value"] == pytest.approx(60 + 4 * 0.1 / 6 - 50, abs=FILE_DIGITS)
    assert found["stable_when"] == ">" and found["unit"] == "mm"
    text = run("analyze", str(path), "--critical", "contact.3.finger_radius").stdout
    assert "critical: stable for contact.3.finger_radius > 10.0666" in text
    assert "UNSTABLE" in text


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
    ("fig6_pinch_pointed.toml", "marginal"),
    ("fig6_pinch_flat.toml", "unstable"),
])
def test_other_examples_agree_with_the_contact_potential(name, expected):
    """The verdict against the Hessian of V (a second route, no Eq. 5 or 7)."""
    out = run("analyze", str(EXAMPLES / name), "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    values = hessian_verdict(grasp_file.read_grasp_file(EXAMPLES / name).grasp)
    # The Hessian's smallest eigenvalue is clearly negative, clearly positive, or zero (a
    # free slide without friction, Fig. 6) to rounding.
    from_potential = ("unstable" if values[0] < -1e-9 else
                      "marginal" if values[0] < 1e-9 else "stable")
    assert from_potential == expected
    assert report["status"] == expected


def test_pinch_slides_freely_along_the_fingers():
    """Fig. 6 with pointed tips: the one motion with no stiffness is the slide along y."""
    report = grasp_file.analyze(grasp_file.read_grasp_file(EXAMPLES / "fig6_pinch_pointed.toml"))
    dx, dy, dtheta = report["least_stable_motion"]
    assert abs(dy) == pytest.approx(1.0) and abs(dx) < 1e-12 and abs(dtheta) < 1e-12


def test_json_report_is_consistent():
    """K about O, the per-contact terms and the least stable motion fit together."""
    path = EXAMPLES / "four_fingers.toml"
    loaded = grasp_file.read_grasp_file(path)
    out = run("analyze", str(path), "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    for key in ("stable", "reason", "dof", "in_equilibrium", "net_wrench", "stiffness_matrix",
                "contributions", "status", "margin"):
        assert key in report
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
    out = run("analyze", str(EXAMPLES / "concave_tip.toml"))
    assert out.returncode == 0, out.stderr
    assert "verdict: STABLE" in out.stdout and "stiffness matrix about O" in out.stdout
    assert "-100" in out.stdout  # the concave tip's radius, as written


def test_plot_writes_a_png(tmp_path):
    target = tmp_path / "grasp.png"
    out = run("analyze", str(EXAMPLES / "concave_tip.toml"), "--plot", str(target))
    assert out.returncode == 0, out.stderr
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("name", ["fig1_ffp_r50.toml", "concave_tip.toml"])
def test_simulation_confirms_the_verdict(name):
    """The force model's slow mode: its sign is the verdict, and with the object's mass
    matrix m diag(1, 1, L^2) about the centroid, m lambda is the static margin itself."""
    out = run("analyze", str(EXAMPLES / name), "--simulate", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    simulation = report["simulation"]
    assert simulation["agrees"] is True
    assert (simulation["eigenvalue"] > 0) == report["stable"]
    # The record's fit resolves lambda to about 2e-6 relative on these grasps.
    assert simulation["mass"] * simulation["eigenvalue"] == pytest.approx(report["margin"],
                                                                          rel=1e-5)
    text = grasp_file.format_report(report, grasp_file.read_grasp_file(EXAMPLES / name))
    assert "slow-mode eigenvalue" in text and "agrees with" in text


def write(tmp_path, text, name="grasp.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


CONTACT = """
[[contact]]
point = {point}
normal = {normal}
finger_radius = {finger_radius}
object_radius = {object_radius}
stiffness = {stiffness}
preload = {preload}
"""
FIG1 = ({"point": "[-25.980762, -15.0]", "normal": "[0.866025, 0.5]"},
        {"point": "[25.980762, -15.0]", "normal": "[-0.866025, 0.5]"},
        {"point": "[0.0, 50.0]", "normal": "[0.0, -1.0]"})
DEFAULTS = {"finger_radius": "0.0", "object_radius": "inf", "stiffness": "30.0",
            "preload": "3.0"}
#: Fingers 1 and 2 flat, as in the paper's Fig. 1 (the defaults make every tip pointed).
FLAT_12 = {"finger_radius1": "inf", "object_radius1": "0.0", "finger_radius2": "inf",
           "object_radius2": "0.0"}


def fig1_text(**changes):
    """Fig. 1 as a grasp file; ``changes`` maps 'FIELD3' (contact 3) etc. to new TOML text."""
    parts = []
    for i, base in enumerate(FIG1, start=1):
        fields = DEFAULTS | base
        fields |= {key[:-1]: value for key, value in changes.items() if key.endswith(str(i))}
        parts.append(CONTACT.format(**fields))
    return "".join(parts)


def test_the_fig1_text_of_these_tests_is_a_valid_grasp(tmp_path):
    out = run("analyze", str(write(tmp_path, fig1_text())), "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["contacts"] == 3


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
def test_bad_file_is_one_line_naming_file_contact_and_field(tmp_path, capsys, case):
    """Exit status 2 and one line on stderr that names the file, the contact and the field."""
    text, contact, field, words = BAD_FILES[case]
    path = write(tmp_path, text)
    assert cli.main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(path) in err and words in err, err
    if contact is not None:
        assert (f"contact {contact}:" if isinstance(contact, int) else
                f"contacts {contact}:") in err
    if field is not None:
        assert f": {field}:" in err


def test_missing_file(tmp_path, capsys):
    path = tmp_path / "nowhere.toml"
    assert cli.main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(path) in err and "cannot read" in err


@pytest.mark.parametrize("args, words", [
    (["--critical", "contact.4.stiffness"], "contact 4 does not exist (the file has 3"),
    (["--critical", "contact.0.stiffness"], "contact 0 does not exist"),
    (["--critical", "contact.2.radius"], "unknown field"),
    (["--critical", "stiffness"], "contact.N.FIELD"),
    (["--critical", "contact.3.preload"], "changing this preload alone unbalances"),
    (["--critical", "contact.3.offset", "--bracket", "5", "-5"], "LO < HI"),
    (["--bracket", "0", "1"], "--bracket needs --critical"),
    (["--equilibrium-tolerance", "-1"], "equilibrium tolerance"),
])
def test_bad_command_lines(tmp_path, capsys, args, words):
    path = write(tmp_path, fig1_text())
    try:
        status = cli.main(["analyze", str(path), *args])
    except SystemExit as stop:  # argparse's own errors
        status = stop.code
    assert status == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err, err


def test_no_change_in_the_bracket_is_status_1(tmp_path, capsys):
    path = write(tmp_path, fig1_text())
    status = cli.main(["analyze", str(path), "--critical", "contact.3.offset", "--bracket",
                       "-5", "5"])
    assert status == 1 and "does not change" in capsys.readouterr().err
    status = cli.main(["analyze", str(path), "--critical", "contact.3.offset", "--bracket",
                       "-5", "5", "--json"])
    report = json.loads(capsys.readouterr().out)  # the verdict still reaches a script
    assert status == 1 and report["critical"] is None and "stable" in report


def test_two_changes_in_the_bracket_are_refused(tmp_path):
    """Two finite radii give two thresholds in r; the search names both and asks for one."""
    text = fig1_text(finger_radius3="-100.0", object_radius3="80.0", **FLAT_12)
    loaded = grasp_file.parse_grasp(text, "cradle.toml")
    with pytest.raises(grasp_file.CriticalNotFound, match="changes 2 times"):
        grasp_file.critical(loaded, "contact.3.offset", bracket=(-200.0, 200.0))
    one = grasp_file.critical(loaded, "contact.3.offset", bracket=(-40.0, 0.0))
    roots, _, _ = tips.fig1_roots("ff", -100.0, 80.0)
    assert 50.0 - one["value"] == pytest.approx(roots[0], abs=FILE_DIGITS)


def test_typed_digits_need_the_file_tolerance():
    """With 6-digit numbers the grasp balances to ~1e-7: refused at 1e-9, accepted at 1e-6."""
    text = fig1_text()
    assert grasp_file.parse_grasp(text).equilibrium_tolerance == 1e-6
    with pytest.raises(grasp_file.GraspFileError, match="not in equilibrium"):
        grasp_file.parse_grasp(text, equilibrium_tolerance=1e-9)
    with pytest.raises(grasp_file.GraspFileError, match="not in equilibrium"):
        grasp_file.parse_grasp("equilibrium_tolerance = 1e-9\n" + text)


def test_real_process_exit_status_and_one_line(tmp_path):
    """The same as a user sees it: a separate process, status 2, one line."""
    path = write(tmp_path, fig1_text(stiffness2="-1"))
    out = run("analyze", str(path))
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.count("\n") == 1 and "contact 2: stiffness:" in out.stderr
    out = run("analyze", str(write(tmp_path, fig1_text()).with_name("grasp.toml")),
              "--critical", "contact.7.offset")
    assert out.returncode == 2 and "contact 7 does not exist" in out.stderr


def test_rigid_contacts_cannot_be_simulated(tmp_path):
    text = fig1_text(stiffness1="inf", stiffness2="inf", stiffness3="inf")
    out = run("analyze", str(write(tmp_path, text)), "--simulate")
    assert out.returncode == 1 and "simulation: not run" in out.stdout
    report = json.loads(run("analyze", str(write(tmp_path, text)), "--json").stdout)
    assert report["rigid_contacts"] == [1, 2, 3] and report["dof"] == 1


def test_critical_stiffness_against_table_1(tmp_path):
    """ffp at r = 60.05 mm with k2 = k3 = 30 N/mm: Table 1's r* = 60 + (F/3)(k1 + 150) /
    (60 k1 + 900) falls below 60.05 exactly when k1 > 52.5 N/mm."""
    path = write(tmp_path, fig1_text(point3="[0.0, 60.05]", **FLAT_12))
    found = grasp_file.critical(grasp_file.read_grasp_file(path), "contact.1.stiffness")
    # dr*/dk1 = -4.9e-4 mm per N/mm there, so the typed digits (1e-5 mm) allow 0.1 N/mm.
    assert found["value"] == pytest.approx(52.5, abs=0.1) and found["stable_when"] == ">"
    assert found["unit"] == "N/mm"


def test_critical_object_radius_of_a_groove(tmp_path):
    """ffp with rigid contacts at r = 50 mm: a pointed tip 3 in a concave groove of the object
    of radius rho_B < 0 adds F r (rho_B - r) / rho_B, which beats the flat tips' -60 F when
    rho_B > -r^2 / (60 - r) = -250 mm."""
    text = fig1_text(stiffness1="inf", stiffness2="inf", stiffness3="inf", **FLAT_12)
    loaded = grasp_file.read_grasp_file(write(tmp_path, text))
    found = grasp_file.critical(loaded, "contact.3.object_radius")
    assert found["value"] == pytest.approx(-250.0, abs=0.01) and found["stable_when"] == ">"


@pytest.mark.parametrize("module", ["graspnb.studies.tips", "graspnb.grasp_file"])
def test_no_sympy_at_module_level(module):
    """The analyze path imports tips and grasp_file; they import sympy only inside functions."""
    import ast
    import importlib

    source = Path(importlib.import_module(module).__file__).read_text()
    names = set()
    for node in ast.parse(source).body:
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            names.add((node.module or "").split(".")[0])
    assert "sympy" not in names and "paper" not in names


def test_rigid_contacts_through_o_add_no_spring_term():
    """Found: every rigid contact printed k_theta = inf, though the lines meet at O (to the
    file's precision), where a rotation does not load them."""
    out = run("analyze", str(EXAMPLES / "fig1_ffp_rigid_r70.toml"), "--json")
    report = json.loads(out.stdout)
    assert report["dof"] == 1 and report["stable"]
    springs = [row["rotational_stiffness_spring"] for row in report["contributions"]]
    assert springs == [0.0, 0.0, 0.0]
    text = run("analyze", str(EXAMPLES / "fig1_ffp_rigid_r70.toml")).stdout
    assert "constraint " not in text.split("per contact")[1]
