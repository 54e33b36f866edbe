"""Links to chapters read "chapter 6", not the chapter's title run into the sentence."""

import re
from pathlib import Path

import pytest

BOOK = Path(__file__).resolve().parents[2] / "book"
PAGES = sorted([*BOOK.glob("*.ipynb"), *BOOK.glob("*.md")])
# {doc}`06_tip_radius`, with no text of its own: Sphinx prints the chapter's title.
BARE = re.compile(r"\{doc\}`(\d\d_\w+)`")
NAMED = re.compile(r"\{doc\}`(?:[Cc]hapters? )?(\d+) <(\d\d)_\w+>`")


@pytest.mark.parametrize("path", PAGES, ids=lambda p: p.name)
def test_links_to_chapters_name_the_chapter_by_number(path):
    text = path.read_text(encoding="utf-8")
    if path.name == "index.md":  # the list of chapters, by title on purpose
        return
    assert BARE.findall(text) == []
    for number, target in NAMED.findall(text):
        assert int(number) == int(target), (number, target)
