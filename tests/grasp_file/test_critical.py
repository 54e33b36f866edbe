"""``--critical``: the stable set of one field of one contact, through the one search.

Each "Found:" below was reproduced on the tree before the search was one (it failed
there) and is checked here against an answer that does not come from the search: the
paper's Table 1, a dense scan of verdicts, or an independent high-precision K_tot.
"""

import json
import math

import mpmath as mp
import numpy as np
import pytest
from conftest import EXAMPLES, FLAT_12, fig1_text, run_cli, write

from graspnb import Contact, Grasp, assess_many, assess_stability, grasp_file
from graspnb.grasp_file import _critical
from graspnb.model import search
from graspnb.model.contact import F_n0
from graspnb.model.grasp import GraspArray
from graspnb.studies import paper, tips

TABLE1_FILES = sorted(EXAMPLES.glob("table1_case*.toml"))
# Six or seven typed digits (0.866025, 25.980762) move r* by about 1e-5 mm.
FILE_DIGITS = 1e-4
FIG1_R50 = EXAMPLES / "fig1_ffp_r50.toml"


def printed_table1(shapes):
    row = next(r for r in paper.PAPER_TABLE_1 if r.shapes == shapes)
    values = {paper.k1: 30, paper.k2: 30, paper.k3: 30, F_n0: 3}
    return row.finite.relation, float(row.finite.value.subs(values))


@pytest.mark.parametrize("path", TABLE1_FILES, ids=lambda p: p.stem)
def test_table1_examples_critical_offset_is_the_paper_threshold(path):
    """Contact 3 pushes along -y: an offset s along its normal puts it at r = 30 - s."""
    relation, r_star = printed_table1(path.stem.split("_")[-1])
    found = grasp_file.critical(grasp_file.read_grasp_file(path), "contact.3.offset")
    assert len(found["changes"]) == 1
    assert 30.0 - found["value"] == pytest.approx(r_star, abs=FILE_DIGITS)
    assert found["stable_when"] == ("<" if relation == ">" else ">")


def test_issue_example_critical_tip_radius():
    """ffp at r = 50 mm: a tip radius above 60 + 4 eps - 50 = 10.0667 mm makes it stable."""
    out = run_cli("analyze", FIG1_R50, "--json", "--critical", "contact.3.finger_radius")
    assert out.returncode == 0, out.stderr
    found = json.loads(out.stdout)["critical"]
    assert found["parameter"] == "contact.3.finger_radius"
    assert found["value"] == pytest.approx(60 + 4 * 0.1 / 6 - 50, abs=FILE_DIGITS)
    assert found["stable_when"] == ">" and found["unit"] == "mm"
    # Every radius searched, flat included: negative radii on a flat face cannot roll,
    # and a flat finger (inf) on the flat face is outside the model too.
    # JSON has null for an infinity, and beside it where and of which sign (the manual, *JSON*).
    assert found["bracket"] == [None, None] and found["bracket_infinite"] == [-1, 1]
    assert found["excluded"][-1] == [None, None] and found["excluded_infinite"][-1] == [1, 1]
    text = run_cli("analyze", FIG1_R50, "--critical", "contact.3.finger_radius").stdout
    assert "stable for contact.3.finger_radius > 10.0666" in text and "UNSTABLE" in text


def _with_contact3(grasp, **fields):
    c = grasp.contacts[2]
    values = {"position": c.position, "direction": c.direction,
              "finger_curvature": c.finger_curvature, "object_curvature": c.object_curvature,
              "stiffness": c.stiffness, "preload": c.preload} | fields
    return Grasp([*grasp.contacts[:2], Contact(**values)], grasp.equilibrium_tolerance)


def test_a_bounded_stable_set_is_not_reported_as_a_half_line():
    """Found: 'stable for contact.3.object_radius > -247.615488 mm', exit 0, though every
    object_radius > 0 is unstable (R = 0, a point on a point, is outside the model)."""
    loaded = grasp_file.read_grasp_file(FIG1_R50)
    for radius, margin in ((50.0, -0.126), (1e4, -0.0216), (math.inf, -0.0211)):
        verdict = assess_stability(_with_contact3(loaded.grasp,
                                                  object_curvature=1.0 / radius))
        assert verdict.status == "unstable" and verdict.margin == pytest.approx(margin,
                                                                               abs=5e-4)
    found = grasp_file.critical(loaded, "contact.3.object_radius")
    assert len(found["stable_set"]) == 1
    low, high = found["stable_set"][0]
    assert low == pytest.approx(-247.6155, abs=1e-3) and high == 0.0
    assert found["stable_set_ends"] == [["change", "excluded"]]
    assert found["excluded"] == [[0.0, 0.0]]
    assert found["excluded_reason"] == ["a point on a point has no contact normal"]
    assert [c["stable_side"] for c in found["changes"]] == ["above", "below"]
    assert found["value"] is None and found["stable_when"] is None  # two changes
    text = grasp_file.format_critical(found)[0]
    assert "stable for -247.615488 < contact.3.object_radius < 0 mm" in text
    assert "contact.3.object_radius = 0" in text


ELLIPSE = EXAMPLES / "ellipse_three_fingers.toml"


@pytest.mark.slow
def test_the_stable_set_of_an_ellipse_grasp_matches_a_dense_scan():
    """Every interval of the stable set against 200,000 verdicts on an even grid, taken
    without the search."""
    loaded = grasp_file.read_grasp_file(ELLIPSE)
    found = grasp_file.critical(loaded, "contact.2.object_radius", bracket=(-200.0, 200.0))
    family = _critical._Family(loaded, 1, "object_radius")
    x = np.linspace(-200.0, 200.0, 200_001)
    codes = family(None, x[None, :]).code[0]
    inside = np.zeros(x.shape, dtype=bool)
    for low, high in found["stable_set"]:
        inside |= (x >= low) & (x <= high)
    near = np.zeros(x.shape, dtype=bool)
    for change in found["changes"]:
        near |= np.abs(x - change["value"]) <= 2e-3
    mismatch = ((codes == search.STABLE) != inside) & (codes != search.EXCLUDED)
    assert not np.any(mismatch & ~near)
    assert len(found["stable_set"]) >= 2  # more than one stable interval, as for the issue


@pytest.mark.parametrize("args, words", [
    # Found: "stable throughout", though the valid part (0 to 5) is unstable.
    (["--critical", "contact.3.finger_radius", "--bracket", "-5", "5"],
     "unstable for every valid value"),
    # Found: "stable throughout", though every k from 0 to 10 is unstable.
    (["--critical", "contact.1.stiffness", "--bracket", "-10", "10"],
     "unstable for every valid value"),
])
def test_no_change_states_the_verdict_of_the_valid_values(args, words):
    out = run_cli("analyze", FIG1_R50, *args)
    assert out.returncode == 1 and words in out.stderr and "outside the model" in out.stderr
    assert out.stderr.count("\n") == 1
    data = json.loads(run_cli("analyze", FIG1_R50, *args, "--json").stdout)
    assert data["critical"] is None and data["critical_search"]["stable_set"] == []
    assert data["stable"] is False  # the verdict still reaches a script


def test_a_huge_bracket_still_finds_the_change():
    """Found: --bracket -1e300 1e300 missed the change at 10.07 mm."""
    found = grasp_file.critical(grasp_file.read_grasp_file(FIG1_R50), "contact.3.finger_radius",
                                bracket=(-1e300, 1e300))
    assert found["value"] == pytest.approx(10.0667, abs=1e-3)


def test_a_huge_offset_bracket_excludes_what_float64_cannot_evaluate():
    """Found: offsets of +-1e300 overflowed the squares of the positions (RuntimeWarnings, which
    the test configuration turns into errors) and gave a false end of the stable set at -1.6e154."""
    found = grasp_file.critical(grasp_file.read_grasp_file(FIG1_R50), "contact.3.offset",
                                bracket=(-1e300, 1e300))
    assert found["value"] == pytest.approx(-10.0667, abs=1e-3)
    limit = _critical.MAX_OFFSET
    assert found["stable_set"] == [[pytest.approx(-limit, rel=1e-12), pytest.approx(-10.0667,
                                                                                     abs=1e-3)]]
    assert found["excluded"] == [[-1e300, pytest.approx(-limit, rel=1e-12)],
                                 [pytest.approx(limit, rel=1e-12), 1e300]]
    assert all("overflow float64" in why for why in found["excluded_reason"])


def test_the_default_range_scales_with_the_grasp(tmp_path):
    """Found: the Fig. 1 file in micrometres said 'stable throughout'; its r* = 10066.7 um
    fell outside the fixed default bracket of +-1e4."""
    text = FIG1_R50.read_text()
    for old, new in (("25.980762", "25980.762"), ("-15.0", "-15000.0"), ("50.0]", "50000.0]"),
                     ("stiffness = 30.0", "stiffness = 0.03")):
        text = text.replace(old, new)
    found = grasp_file.critical(grasp_file.parse_grasp(text), "contact.3.finger_radius")
    assert found["value"] == pytest.approx(10066.7, abs=0.1) and found["stable_when"] == ">"
    assert grasp_file.critical(grasp_file.parse_grasp(text), "contact.3.offset")["value"] == \
        pytest.approx(-10066.7, abs=0.1)


def test_two_changes_give_the_stable_set(tmp_path):
    """Two finite radii give two thresholds in r; the stable set has both, and each matches
    the closed-form roots (graspnb.studies.tips.fig1_roots)."""
    text = fig1_text(finger_radius3="-100.0", object_radius3="80.0", **FLAT_12)
    loaded = grasp_file.parse_grasp(text, "cradle.toml")
    found = grasp_file.critical(loaded, "contact.3.offset", bracket=(-200.0, 200.0))
    roots, _, _ = tips.fig1_roots("ff", -100.0, 80.0)
    values = sorted(50.0 - c["value"] for c in found["changes"])
    np.testing.assert_allclose(values, sorted(roots[np.isfinite(roots)]), atol=FILE_DIGITS)
    assert found["value"] is None and len(found["changes"]) == 2
    one = grasp_file.critical(loaded, "contact.3.offset", bracket=(-40.0, 0.0))
    assert 50.0 - one["value"] == pytest.approx(roots[0], abs=FILE_DIGITS)


def test_critical_stiffness_against_table_1(tmp_path):
    """ffp at r = 60.05 mm with k2 = k3 = 30 N/mm: Table 1's r* = 60 + (F/3)(k1 + 150) /
    (60 k1 + 900) falls below 60.05 exactly when k1 > 52.5 N/mm."""
    path = write(tmp_path, fig1_text(point3="[0.0, 60.05]", **FLAT_12))
    found = grasp_file.critical(grasp_file.read_grasp_file(path), "contact.1.stiffness")
    # dr*/dk1 = -4.9e-4 mm per N/mm there, so the typed digits (1e-5 mm) allow 0.1 N/mm.
    assert found["value"] == pytest.approx(52.5, abs=0.1) and found["stable_when"] == ">"
    assert found["unit"] == "N/mm" and found["stable_set_ends"] == [["change", "bracket"]]


def test_critical_object_radius_of_a_groove(tmp_path):
    """ffp with rigid contacts at r = 50 mm: a pointed tip 3 in a concave groove of the object
    of radius rho_B < 0 adds F r (rho_B - r) / rho_B, which beats the flat tips' -60 F when
    rho_B > -r^2 / (60 - r) = -250 mm; a convex object (rho_B > 0) only makes it worse."""
    text = fig1_text(stiffness1="inf", stiffness2="inf", stiffness3="inf", **FLAT_12)
    found = grasp_file.critical(grasp_file.read_grasp_file(write(tmp_path, text)),
                                "contact.3.object_radius")
    (low, high), = found["stable_set"]
    assert low == pytest.approx(-250.0, abs=0.01) and high == 0.0


# --- the uncertainty covers the real error -----------------------------------------------


def _mp_stiffness(contacts):
    """K_tot of Eqs. 5-7 in 40-digit arithmetic, typed in from the paper (no graspnb)."""
    K = mp.zeros(3, 3)
    for p, n, ka, kb, k, F in contacts:
        angle = mp.atan2(n[0], n[1])
        c, s = mp.cos(angle), mp.sin(angle)
        dx, dy = -(c * p[0] - s * p[1]), -(s * p[0] + c * p[1])
        T = mp.matrix([[c, -s, dy], [s, c, -dx], [0, 0, 1]])
        if ka == mp.inf:
            Ki = mp.matrix([[-F * kb, 0, F], [0, k, 0], [0, 0, 0]])
        elif kb == mp.inf:
            Ki = mp.matrix([[-F * ka, 0, 0], [0, k, 0], [-F, 0, 0]])
        else:
            total = ka + kb
            Ki = mp.matrix([[-F * ka * kb / total, 0, F * ka / total], [0, k, 0],
                            [-F * kb / total, 0, F / total]])
        K += T.T * Ki * T
    return K


def _mp_contacts(grasp, field, j, x):
    out = []
    for i, c in enumerate(grasp.contacts):
        p = [mp.mpf(float(v)) for v in c.position]
        n = [mp.mpf(float(v)) for v in c.direction]
        ka = mp.inf if math.isinf(c.finger_curvature) else mp.mpf(c.finger_curvature)
        kb = mp.inf if math.isinf(c.object_curvature) else mp.mpf(c.object_curvature)
        k, F = mp.mpf(c.stiffness), mp.mpf(c.preload)
        if i == j:
            if field == "finger_radius":
                ka = mp.inf if x == 0 else 1 / x
            elif field == "object_radius":
                kb = mp.inf if x == 0 else 1 / x
            elif field == "stiffness":
                k = x
            else:
                p = [p[0] + x * n[0], p[1] + x * n[1]]
        out.append((p, n, ka, kb, k, F))
    return out


def _file_of(grasp):
    def number(v):
        return "inf" if math.isinf(v) else repr(float(v))

    parts = ["equilibrium_tolerance = 1e-9\n"]
    for c in grasp.contacts:
        radius = [0.0 if math.isinf(k) else math.inf if k == 0 else 1.0 / k
                  for k in (c.finger_curvature, c.object_curvature)]
        parts.append(f"[[contact]]\npoint = [{number(c.position[0])}, {number(c.position[1])}]\n"
                     f"normal = [{number(c.direction[0])}, {number(c.direction[1])}]\n"
                     f"finger_radius = {number(radius[0])}\nobject_radius = {number(radius[1])}"
                     f"\nstiffness = {number(c.stiffness)}\npreload = {number(c.preload)}\n")
    return "".join(parts)


CASES = [("ffp", 50.0, (0.0, (0.0, 0.0))), ("ffp", 50.0, (2.0, (1e4, -1e4))),
         ("ppf", 50.0, (0.0, (0.0, 0.0))), ("fpp", -20.0, (1.0, (3e3, 4e3)))]


@pytest.mark.slow
@pytest.mark.parametrize("field, j", [("finger_radius", 2), ("object_radius", 2),
                                      ("offset", 2), ("offset", 1), ("finger_radius", 0)])
@pytest.mark.parametrize("shapes, r, move", CASES, ids=lambda v: str(v))
def test_the_uncertainty_covers_the_real_error(shapes, r, move, field, j):
    """Found: the printed uncertainty was the bisection's half-width (+-1.9e-11), far below
    the real float64 error. Each change against the root of det K_tot in 40 digits for the
    same float data; the bound must cover the error and not exceed 1e-7 mm here."""
    mp.mp.dps = 40
    grasp = paper.fig1_grasp(shapes, (30.0,) * 3, 3.0, r).moved(*move)
    loaded = grasp_file.parse_grasp(_file_of(grasp))
    try:
        found = grasp_file.critical(loaded, f"contact.{j + 1}.{field}")
    except grasp_file.CriticalNotFound:
        pytest.skip("no change of this field for this case")
    checked = 0
    for change in found["changes"]:
        if change["through"] != "verdict":
            continue
        root = mp.findroot(lambda x: mp.det(_mp_stiffness(_mp_contacts(loaded.grasp, field, j,
                                                                       x))),
                           mp.mpf(change["value"]))
        error = abs(float(root) - change["value"])
        assert error <= change["uncertainty"] <= 1e-7
        checked += 1
    assert checked


# --- bounded runs ------------------------------------------------------------------------


def test_a_search_on_a_large_file_is_chunked(monkeypatch):
    """Found: --critical on 10,000 contacts took 3.2 GB; batches now hold at most
    BATCH_CONTACTS contact entries, and the answer does not depend on the chunking."""
    loaded = grasp_file.read_grasp_file(FIG1_R50)
    whole = grasp_file.critical(loaded, "contact.3.finger_radius")
    largest = []
    original = _critical.assess_many

    def spy(batch, **options):
        largest.append(batch.position.shape[0] * batch.position.shape[1])
        return original(batch, **options)

    monkeypatch.setattr(_critical, "BATCH_CONTACTS", {2: 30, 3: 30})
    monkeypatch.setattr(_critical, "assess_many", spy)
    chunked = grasp_file.critical(loaded, "contact.3.finger_radius")
    assert max(largest) <= 30 and len(largest) > 100
    assert chunked["value"] == whole["value"] and chunked["stable_set"] == whole["stable_set"]


def _circle_text(n: int, d: int = 2, first_finger: str = "0.0") -> str:
    """n pointed tips round a circle (d = 2) or a sphere's equator (d = 3), pushing to its
    centre with equal preloads: a balanced grasp of any size (the first finger's radius
    as given)."""
    lines = []
    for i in range(n):
        t = 2 * math.pi * i / n
        point = [30 * math.cos(t), 30 * math.sin(t)] + [0.0] * (d - 2)
        normal = [-math.cos(t), -math.sin(t)] + [0.0] * (d - 2)
        lines += ["[[contact]]", f"point = {point!r}", f"normal = {normal!r}",
                  f"finger_radius = {first_finger if i == 0 else '0.0'}",
                  "object_radius = 30.0", "stiffness = 30.0", "preload = 1.0"]
    return "\n".join(lines) + "\n"


@pytest.mark.slow
@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("field", ["stiffness", "object_radius", "offset"])
def test_the_memory_of_a_search_is_linear_in_the_contact_count(d, field):
    """Found: --critical contact.N.stiffness and object_radius took 3.6 GB on 500 contacts,
    growing as the square of the count (a full SVD made an s x s matrix per grasp, s a few
    rows per contact); 10,000 contacts asked for 67 GiB. A search's batches of variants of a
    200- or 2000-contact grasp now stay within 200 MB (one was 4 GB in the plane)."""
    import tracemalloc

    for n in (200, 2000):
        loaded = grasp_file.parse_grasp(_circle_text(n, d, "inf"))
        family = _critical._Family(loaded, 0, field)
        values = {"stiffness": np.geomspace(1.0, 1e12, 500), "offset": np.linspace(-5, 5, 500),
                  "object_radius": np.geomspace(1e-3, 1e300, 500)}[field]
        tracemalloc.start()
        try:
            family(None, values[:max(2, 100_000 // n)])
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
        assert peak < 200e6, (n, peak)


def test_a_search_that_would_take_too_long_is_refused(monkeypatch):
    monkeypatch.setattr(_critical, "SECONDS_PER_CONTACT", 1.0)
    out = run_cli("analyze", FIG1_R50, "--critical", "contact.3.offset")
    assert out.returncode == 2 and "would take about" in out.stderr


def test_every_threshold_goes_through_the_one_search(monkeypatch):
    """critical_distance, the tip-radius boundaries, --critical and the preload scale."""
    from graspnb.model import families
    from graspnb.studies import box

    calls = []
    original = search.search

    def spy(*args, **kwargs):
        calls.append(1)
        return original(*args, **kwargs)

    for module in (families, tips, _critical, box):
        monkeypatch.setattr(module, "search", spy)
    families.critical_distance(lambda d: paper.fig1_grasp("ffp", distance=d), (0.0, 100.0))
    tips.fig1_boundaries("ff", [1.0], [math.inf], r_range=(0.0, 100.0))
    grasp_file.critical(grasp_file.read_grasp_file(FIG1_R50), "contact.3.finger_radius")
    box.critical_preload_scale(box.box_grasp(5.0), 0.1)
    assert len(calls) == 4


def test_the_file_family_is_one_batch_per_call():
    """Many values of a field are one assess_many batch: the same verdicts one by one."""
    loaded = grasp_file.read_grasp_file(FIG1_R50)
    family = _critical._Family(loaded, 2, "finger_radius")
    x = np.array([[0.0, 1.0, 10.0, 11.0, 1e6, -1.0, math.inf]])
    batch = family(None, x)
    for value, code in zip(x[0], batch.code[0], strict=True):
        if value < 0 or math.isinf(value):
            assert code == search.EXCLUDED
            continue
        one = assess_many(GraspArray.from_grasps([_with_contact3(
            loaded.grasp, finger_curvature=math.inf if value == 0 else 1.0 / value)]))
        assert search.verdict_codes(one.status)[0] == code
