"""Every number in the conclusions is one a chapter computes and asserts.

The conclusions page does not run. Each number it states is listed here with the chapter that
computes it and how this file knows: the chapter's code holds the check that nbmake runs
(``ASSERTED``), or the number is read from the executed chapter (``READ``, marker
``chapters``), where the chapter is one that may not change for this (chapter 7's table
beside the interval, chapter 9's printout, chapter 10).
"""

import json
import math
import re
from pathlib import Path

import pytest
from test_notebooks import _executed

BOOK = Path(__file__).resolve().parents[2] / "book"
CONCLUSIONS = (BOOK / "conclusions.md").read_text()

#: (text in the conclusions, chapter, code in that chapter that asserts it).
ASSERTED = [
    ("$d_{y_1} + d_{y_2} = 60$ mm", "01_introduction",
     "assert sp.simplify(from_eq8[0][d_y1] + d_y2 - 60) == 0"),
    ("into 30 mm and 30 mm", "01_introduction",
     'assert solution["d_y1"] == 30 and solution["d_y2"] == 30'),
    ("All sixteen entries", "04_stability",
     "assert sum(len(entries) for entries in derived.values()) == 16"),
    (r"$4\epsilon = \frac{2}{3}F_{n0}/k_n$", "04_stability", '"pfp, all finite": 2 / 3'),
    ("0.067 mm", "04_stability", "assert round(4 * EPSILON, 3) == 0.067"),
    ("a threshold of 60 mm", "04_stability", 'assert (relation, value) == (">", 60)'),
    ("over five decades", "04_stability",
     "assert math.isclose(math.log10(ratios[-1] / ratios[0]), 5.0)"),
    ("within $10^{-6}$ mm of the printed values", "05_dynamic_check", "TOLERANCE = 1e-6"),
    (r"lowers its threshold by exactly $\rho$", "06_tip_radius",
     'assert sp.diff(r_star, symbol) == (-1 if family == "face" else 1)'),
    (r"$r^* = 60 + 4\epsilon$ mm to $60 + 4\epsilon - \rho$ mm", "01_introduction",
     "abs(th.r_star - (60.0 - R + 4 * eps)) < 1e-9"),
    ("three smooth reversals", "07_general_claims", "assert len(cases) == 4 and worst < 1e-4"),
    ("within 0.1 of each other", "08_contacts_that_stick", "assert abs(p1 - f1) < 0.1"),
    (r"$r^*$ by a tip's radius, within $10^{-6}$ mm", "09_collision_check",
     "assert worst <= 1e-6"),
    ("0.1 mm below $r^*$", "09_collision_check", "assert lost.held == 0.0 and sharp.min() > 0"),
    ("about 0.3 mm below", "09_collision_check", "lost = basin(-0.3, 0.0)"),
    ("0.3 mm below $r^*$ it\n  is lost", "09_collision_check", "swings[-0.3] > 2 * THETA_U"),
    ("lets go at 0.100 rad", "09_collision_check",
     "assert abs(theta_open - math.acos(1.0 - 0.1 / 20.0)) < 0.01"),
    ("between one grasp in six and one\n  in nine with sharp tips", "10_beyond_the_plane",
     'assert 1 / 9 < changed["pointed"][0] / SAMPLES < 1 / 6'),
    ("roughly as $1/k_n$", "10_beyond_the_plane",
     "assert counts[0] >= 6 * counts[1] and counts[1] >= 6 * counts[2]"),
]

#: (text in the conclusions, chapter): checked on the executed chapter below.
READ = [
    ("the polygons' size (30 mm), are stable\n  in every case with flat fingers, and at that "
     "radius about half the time with sharp tips", "07_general_claims"),
    (r"$\theta_u$ = 0.082 rad", "09_collision_check"),
    ("(0.83 against 0.35)", "10_beyond_the_plane"),
    ("to about\n  $10^{-15}$", "10_beyond_the_plane"),
]


def code(chapter):
    nb = json.loads((BOOK / f"{chapter}.ipynb").read_text())
    return "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code")


def test_every_number_in_the_conclusions_is_listed():
    spans = []
    for text, *_ in ASSERTED + READ:
        start = CONCLUSIONS.find(text)
        assert start >= 0, f"the conclusions no longer say {text!r}"
        spans.append((start, start + len(text)))
    # Positions in the page, for every number outside roles and names.
    masked = re.sub(r"\{[a-z:]+\}`[^`]*`", lambda m: " " * len(m.group()), CONCLUSIONS)
    masked = re.sub(r"`[^`]*`", lambda m: " " * len(m.group()), masked)
    masked = re.sub(r"_\{[^}]*\}", lambda m: " " * len(m.group()), masked)  # F_{n0}: a name
    masked = re.sub(r"\b(chapters?|Chapter|Tables?|Fig\.|case|Eqs?\.|finger|tip)\s+\d+([–-]\d+)?"
                    r"( and \d+)?", lambda m: " " * len(m.group()), masked)
    unlisted = [CONCLUSIONS[max(0, m.start() - 30):m.end() + 10]
                for m in re.finditer(r"\d+(\.\d+)?", masked)
                if not any(a <= m.start() < b for a, b in spans)]
    assert unlisted == [], "numbers no chapter is known to assert: " + repr(unlisted)


@pytest.mark.parametrize("text, chapter, check", ASSERTED, ids=[a[0][:30] for a in ASSERTED])
def test_each_number_is_asserted_by_its_chapter(text, chapter, check):
    assert text in CONCLUSIONS
    assert check in code(chapter), f"{chapter} no longer runs {check!r} (for {text!r})"


def test_the_pinch_lets_go_where_its_springs_reach_zero():
    """0.100 rad is acos(1 - (F_n0/k_n)/a) at 0.1 mm over 20 mm, which chapter 9 asserts the
    engine finds to 0.01 rad."""
    assert f"{math.acos(1.0 - 0.1 / 20.0):.3f}" == "0.100"


def outputs(notebook, name=None):
    """The executed chapter's Markdown and text outputs, or those of the table ``name``."""
    texts = []
    for cell in notebook.cells:
        for output in cell.get("outputs", []):
            data = output.get("data", {})
            texts.append(str(data.get("text/markdown", "")) + str(output.get("text", "")))
    if name is None:
        return "\n".join(texts)
    tables = [t for t in texts if f":name: {name}\n" in t]
    assert len(tables) == 1, f"one table {name} in the executed chapter"
    return tables[0]


def rows(table):
    """Rows of a Markdown table: lists of cells, without the header and rule."""
    lines = [line for line in table.splitlines() if line.startswith("|")]
    return [[c.strip() for c in line.strip("|").split("|")] for line in lines[2:]]


def first_number(cell):
    found = re.search(r"\d+(\.\d+)?(?: \\times 10\^\{(−|-)?\d+\})?", cell)
    assert found, cell
    mantissa = float(re.match(r"\d+(\.\d+)?", found.group()).group())
    power = re.search(r"10\^\{(−|-)?(\d+)\}", found.group())
    if power:
        mantissa *= 10.0 ** (-int(power.group(2)) if power.group(1) else int(power.group(2)))
    return mantissa


@pytest.mark.slow
@pytest.mark.chapters
def test_numbers_read_from_the_executed_chapters(tmp_path):
    for text, _ in READ:
        assert text in CONCLUSIONS
    # Chapter 7: the survey's grasps made round at their contacts.
    table = rows(outputs(_executed(BOOK / "07_general_claims.ipynb", tmp_path / "7"),
                         "tab-locally-round"))
    radius = {first_number(row[0]): row for row in table}
    assert 30.0 in radius
    for rho, row in radius.items():
        if rho >= 30.0:
            assert row[-1].startswith("1.000"), row  # flat: stable in every case
    assert 0.4 <= first_number(radius[30.0][1]) <= 0.6  # sharp: about half
    # Chapter 9: the angle at which the flat fingers unload.
    printed = re.search(r"theta_u = (\d\.\d+) rad",
                        outputs(_executed(BOOK / "09_collision_check.ipynb", tmp_path / "9")))
    assert printed and round(float(printed.group(1)), 3) == 0.082
    # Chapter 10: pointed against flat in space, and the exact potential's Hessian.
    executed = _executed(BOOK / "10_beyond_the_plane.ipynb", tmp_path / "10")
    tips = {row[0]: first_number(row[2]) for row in rows(outputs(executed, "tab-spatial-tips"))}
    assert (round(tips["flat"], 2), round(tips["pointed"], 2)) == (0.83, 0.35)
    errors = [first_number(row[2]) for row in rows(outputs(executed, "tab-spatial-potential"))]
    assert len(errors) >= 4 and max(errors) < 1e-14 and max(errors) > 1e-16
