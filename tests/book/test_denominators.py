"""Tables that say their denominators, and chapter 4 agreeing with chapter 7's theorem."""

from pathlib import Path

import pytest
from test_conclusions import outputs, rows
from test_notebooks import _executed

BOOK = Path(__file__).resolve().parents[2] / "book"


@pytest.mark.slow
@pytest.mark.chapters
@pytest.mark.parametrize("chapter, name", [("07_general_claims", "tab-paired"),
                                           ("08_contacts_that_stick", "tab-paired-stick")])
def test_a_tip_that_touches_few_geometries_shows_how_many(chapter, name, tmp_path):
    """Rounded polygons: a flat finger touches only the geometries with all three contacts on
    rounded corners; its cell gives that count, never a bare fraction."""
    table = rows(outputs(_executed(BOOK / f"{chapter}.ipynb", tmp_path), name))
    rounded = [row for row in table if row[0].startswith("rounded")]
    assert rounded
    for row in rounded:
        fraction, _, count = row[-1].partition("<br>of ")
        assert count and 0 < int(count) < 10_000 and float(fraction) <= 1.0, row


@pytest.mark.slow
@pytest.mark.chapters
def test_chapter_4_marks_where_a_convex_object_can_touch(tmp_path):
    table = rows(outputs(_executed(BOOK / "04_stability.ipynb", tmp_path), "tab-convex-range"))
    within = {row[0].strip("*"): row[2] for row in table}
    assert within["fff"] == "none" and within["ppp"].endswith("(all)")
    assert "r \\ge -15" in outputs(_executed(BOOK / "04_stability.ipynb", tmp_path / "again"))
