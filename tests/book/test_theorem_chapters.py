"""Chapters 7 and 10 say what is proven and what is sampled (issue 24): the sources, statically.

Each check fails on the book before the fix; the numbers themselves are asserted by the chapters
when they run.
"""

import json
from pathlib import Path

BOOK = Path(__file__).resolve().parents[2] / "book"


def text(name, kind=None):
    cells = json.loads((BOOK / name).read_text())["cells"]
    return "\n".join("".join(c["source"]) for c in cells if kind is None or c["cell_type"] == kind)


def test_chapter_7_tests_no_significance_where_a_theorem_decides():
    source = text("07_general_claims.ipynb")
    assert "McNemar" not in source and "p_value" not in source
    assert "flatter_tip.planar_difference_symbolic()" in source  # the theorem, derived
    assert "sticking_difference_symbolic()" in source


def test_chapter_7_drops_the_false_sentences():
    prose = " ".join(text("07_general_claims.ipynb").split())
    assert "good or bad" not in prose and "for better or worse" not in prose
    assert "(inside the osculating circles)" not in prose
    assert "Not one geometry of any family is stable with a smaller tip" not in prose


def test_chapter_7_shows_the_radii_below_the_polygons_size_and_the_curved_superellipses():
    source = text("07_general_claims.ipynb", "code")
    assert "RADII = (10.0, 20.0, 30.0, 60.0, 200.0)" in source
    assert ".below_radius" in source
    assert "of {row['touching']}" in source  # a denominator, not a bare 0.000
    assert '"always", "–", "–", "–", "never"' not in source  # no literal result cells


def test_chapter_10_cites_the_theorem_and_shows_the_turned_tips():
    source = text("10_beyond_the_plane.ipynb")
    assert "Chapter 7 found" not in source
    assert "eq-flatter-tip" in source and "flatter_tip.turned_tips(" in source
    assert "flatter_tip.turned_pair(" in source and "spatial_difference_symbolic()" in source
    assert "### Beyond first order, in MuJoCo" in source  # left as it was
