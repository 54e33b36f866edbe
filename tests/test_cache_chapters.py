"""The order in which tools/cache_chapters.py starts the chapters (only speed depends on it)."""

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("cache_chapters",
                                               ROOT / "tools" / "cache_chapters.py")
cache_chapters = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cache_chapters)

CHAPTERS = [Path(f"book/{name}.ipynb") for name in
            ("01_introduction", "05_dynamic_check", "09_collision_check", "10_beyond_the_plane",
             "appendix_numerics")]


def test_untimed_chapters_start_with_the_known_longest(tmp_path):
    order = cache_chapters.longest_first(CHAPTERS, tmp_path / "none.json")
    assert [p.stem for p in order] == ["10_beyond_the_plane", "09_collision_check",
                                       "05_dynamic_check", "01_introduction",
                                       "appendix_numerics"]


def test_timed_chapters_start_longest_first_and_untimed_ones_before_them(tmp_path):
    seconds = tmp_path / "seconds.json"
    seconds.write_text(json.dumps({"01_introduction.ipynb": 300.0, "05_dynamic_check.ipynb": 2,
                                   "09_collision_check.ipynb": 40.5,
                                   "appendix_numerics.ipynb": "long"}))
    order = [p.stem for p in cache_chapters.longest_first(CHAPTERS, seconds)]
    # Not timed (or timed as no number): before the timed ones, the known longest first.
    assert order == ["10_beyond_the_plane", "appendix_numerics", "01_introduction",
                     "09_collision_check", "05_dynamic_check"]


def test_a_broken_record_of_seconds_falls_back_to_the_names(tmp_path):
    for text in ("{not json", "[1, 2]", ""):
        seconds = tmp_path / "seconds.json"
        seconds.write_text(text)
        assert cache_chapters.longest_first(CHAPTERS, seconds) == \
            cache_chapters.longest_first(CHAPTERS, tmp_path / "none.json")


def test_the_seconds_of_a_report_are_recorded_and_kept_for_the_others(tmp_path):
    report = tmp_path / "nbmake.xml"
    report.write_text('<testsuites><testsuite><testcase name="05_dynamic_check.ipynb" '
                      'time="61.23"/></testsuite></testsuites>')
    seconds = tmp_path / "seconds.json"
    seconds.write_text(json.dumps({"01_introduction.ipynb": 9.0}))
    cache_chapters._record_seconds(report, seconds)
    assert json.loads(seconds.read_text()) == {"01_introduction.ipynb": 9.0,
                                               "05_dynamic_check.ipynb": 61.2}
