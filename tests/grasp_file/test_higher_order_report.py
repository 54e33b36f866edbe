"""The report beyond second order: the new statuses, their reasons and numbers, from files.

Each verdict is checked against an energy written here from the file's own geometry
(mpmath), not against the module that decided it.
"""

import json
import math

import mpmath as mp
import numpy as np
import pytest
from conftest import EXAMPLES, run_cli, write

from graspnb import grasp_file

S3 = math.sqrt(3.0)


def threshold_file(r=60.0 + 4.0 / 60.0, outline=""):
    """The paper's Fig. 1 grasp (case ffp) with contact 3 at r, every number to 17 digits."""
    rows = [((-15 * S3, -15.0), (S3 / 2, 0.5), "inf", "0.0"),
            ((15 * S3, -15.0), (-S3 / 2, 0.5), "inf", "0.0"),
            ((0.0, r), (0.0, -1.0), "0.0", "inf")]
    text = 'name = "ffp at its threshold"\n' + outline
    for point, normal, finger, obj in rows:
        text += (f"\n[[contact]]\npoint = [{point[0]!r}, {point[1]!r}]\n"
                 f"normal = [{normal[0]!r}, {normal[1]!r}]\nfinger_radius = {finger}\n"
                 f"object_radius = {obj}\nstiffness = 30.0\npreload = 3.0\n")
    return text


def test_a_file_at_its_threshold_is_stable_at_fourth_order(tmp_path):
    path = write(tmp_path, threshold_file(), "threshold.toml")
    loaded = grasp_file.read_grasp_file(path)
    report = grasp_file.analyze(loaded)
    assert report["status"] == "stable at fourth order" and report["stable"] is True
    h = report["higher_order"]
    assert h["status"] == report["status"] and h["order"] == 4
    assert report["reason"].startswith("stable at fourth order: along the zero direction")
    assert "s^4 N mm" in report["reason"] and "positive definite on the other 2 DOF" in (
        report["reason"])
    assert h["quartic"] == pytest.approx(1.3859729301e-05, rel=1e-8)
    assert h["quartic"] > 1e6 * h["quartic_bound"] and h["cubic"] <= h["cubic_bound"]
    assert "no outline given" in h["surfaces"]
    text = grasp_file.format_report(report, loaded)
    assert "verdict: STABLE AT FOURTH ORDER (stable)" in text
    assert "beyond second order: cubic" in text and "quartic 1.386e-05" in text
    # Independently: the three contacts' energy along the reported direction, minimised
    # over the motions across it, is c s^4 (the flat fingers on vertices and the tip on a
    # face, written out).
    d = np.array(h["direction"])
    with mp.workdps(40):
        def E(q):
            x, y, t = q
            c, s = mp.cos(t), mp.sin(t)
            total = mp.mpf(0)
            for (p, n), kind in zip([((-15 * S3, -15.0), (S3 / 2, 0.5)),
                                     ((15 * S3, -15.0), (-S3 / 2, 0.5)),
                                     ((0.0, 60.0 + 4.0 / 60.0), (0.0, -1.0))],
                                    ("vertex", "vertex", "face"), strict=True):
                px, py = (mp.mpf(v) for v in p)
                nx, ny = (mp.mpf(v) for v in n)
                mx, my = c * px - s * py + x, s * px + c * py + y
                if kind == "vertex":
                    w = nx * (px - mx) + ny * (py - my)
                else:
                    ux, uy = -(c * nx - s * ny), -(s * nx + c * ny)
                    w = ux * (mx - px) + uy * (my - py)
                total += 3 * w + 15 * w * w
            return total

        across = [np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])]
        values = []
        for s in ("0.02", "0.01"):
            s = mp.mpf(s)
            a = [mp.mpf(0), mp.mpf(0)]
            for _ in range(6):  # Newton on the two motions across, central differences
                h_ = mp.mpf("1e-12")

                def f(a, s=s):
                    return E([s * d[i] + a[0] * across[0][i] + a[1] * across[1][i]
                              for i in range(3)])

                g = [(f([a[0] + h_, a[1]]) - f([a[0] - h_, a[1]])) / (2 * h_),
                     (f([a[0], a[1] + h_]) - f([a[0], a[1] - h_])) / (2 * h_)]
                f0 = f(a)
                H = mp.matrix([[(f([a[0] + h_, a[1]]) - 2 * f0 + f([a[0] - h_, a[1]])) / h_**2,
                                0], [0, (f([a[0], a[1] + h_]) - 2 * f0
                                         + f([a[0], a[1] - h_])) / h_**2]])
                H[0, 1] = H[1, 0] = (f([a[0] + h_, a[1] + h_]) - f([a[0] + h_, a[1] - h_])
                                     - f([a[0] - h_, a[1] + h_]) + f([a[0] - h_, a[1] - h_])
                                     ) / (4 * h_**2)
                step = mp.lu_solve(H, mp.matrix(g))
                a = [a[0] - step[0], a[1] - step[1]]
            values.append(f(a) / s**4)
    c = float((4 * values[1] - values[0]) / 3)
    assert c > 0 and c == pytest.approx(h["quartic"], rel=1e-6)


def test_the_json_report_carries_the_step_beyond(tmp_path):
    path = write(tmp_path, threshold_file(), "threshold.toml")
    out = run_cli("analyze", path, "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["status"] == "stable at fourth order" and data["stable"] is True
    assert data["higher_order"]["order"] == 4 and len(data["higher_order"]["direction"]) == 3
    out = run_cli("analyze", path)
    assert "verdict: STABLE AT FOURTH ORDER (stable); stable at fourth order:" in out.stdout
    assert "beyond second order:" in out.stdout


def test_a_clear_verdict_has_no_step_beyond():
    report = grasp_file.analyze(grasp_file.read_grasp_file(EXAMPLES / "fig1_ffp_r50.toml"))
    assert report["status"] == "unstable" and report["higher_order"] is None
    assert "beyond second order" not in grasp_file.format_report(report)


@pytest.mark.parametrize("name, words", [
    ("fig6_pinch_pointed", "slides along (0, 1)"),
    ("sphere_six_fingers", "turns about (0, 0, 0) (the sphere's centre)"),
    ("ellipsoid_four_flat", "slides along (0.866, 0.5, 0)"),
])
def test_the_examples_free_motions_are_named_symmetries(name, words):
    loaded = grasp_file.read_grasp_file(EXAMPLES / f"{name}.toml")
    report = grasp_file.analyze(loaded)
    assert report["status"] == "neutral (symmetry)" and report["stable"] is False
    h = report["higher_order"]
    assert words in report["reason"] and words in h["symmetry_words"]
    assert report["reason"].startswith("neutral (symmetry): the object ")
    assert "nothing resists it and nothing brings it back" in report["reason"]
    assert h["symmetry_residual"] < 1e-30
    assert ("object: its outline" in h["surfaces"]) == (loaded.outline is not None)
    text = grasp_file.format_report(report, loaded)
    assert "verdict: NEUTRAL (SYMMETRY) (not stable)" in text
    assert "beyond second order: symmetric: " + words in text


def test_the_sphere_example_is_unchanged_along_finite_turns():
    """Independently: the six round tips and the sphere of the file, turned 0.3 rad about
    its centre (and about a point off it, which does change the energy)."""
    loaded = grasp_file.read_grasp_file(EXAMPLES / "sphere_six_fingers.toml")
    g = loaded.grasps
    tips = [p - 5.0 * n for p, n in zip(g.position[0], g.direction[0], strict=True)]
    with mp.workdps(50):
        def energy(centre):
            total = mp.mpf(0)
            for tip in tips:
                gap = mp.sqrt(sum((mp.mpf(a) - b) ** 2 for a, b in zip(tip, centre, strict=True)))
                w = 30 - gap
                total += 3 * w + 15 * w * w
            return total

        from graspnb.model.higher_order import rotation_3d

        R = rotation_3d([mp.mpf("0.3"), mp.mpf("-0.1"), mp.mpf("0.2")])
        about_centre = [sum(R[i][j] * 0 for j in range(3)) for i in range(3)]
        off = [mp.mpf(1), mp.mpf(0), mp.mpf(0)]  # turn about (1, 0, 0): the centre moves
        moved = [off[i] + sum(R[i][j] * (0 - off[j]) for j in range(3)) for i in range(3)]
        rest = energy([mp.mpf(0)] * 3)
        assert abs(energy(about_centre) - rest) < 1e-40
        assert abs(energy(moved) - rest) > 1e-3


def test_an_outline_decides_with_its_own_surface(tmp_path):
    """The same threshold file with a polygon outline whose sides and vertices are the
    contacts' surfaces: the verdict and the quartic are the osculating ones (those surfaces
    are exact there), and the report says it took the outline."""
    top = 60.0 + 4.0 / 60.0
    # A triangle-like polygon: vertices at contacts 1 and 2, a flat top side through
    # contact 3 (wide enough that the tip is inside the side).
    outline = ("[outline]\npolygon = {vertices = [[" + repr(-15 * S3) + ", -15.0], ["
               + repr(15 * S3) + f", -15.0], [10.0, {top!r}], [-10.0, {top!r}]]}}\n")
    text = threshold_file(outline=outline)
    try:
        loaded = grasp_file.parse_grasp(text)
    except grasp_file.GraspFileError as err:  # pragma: no cover - the geometry must agree
        pytest.fail(str(err))
    report = grasp_file.analyze(loaded)
    h = report["higher_order"]
    assert report["status"] == "stable at fourth order"
    assert "object: its outline, a polygon" in h["surfaces"]
    assert h["quartic"] == pytest.approx(1.3859729301e-05, rel=1e-8)
