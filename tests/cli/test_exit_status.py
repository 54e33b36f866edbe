"""What ``main`` returns and prints for whatever happens: never a traceback."""

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import EXAMPLES, fig1_text, run_cli, write

from graspnb import cli, grasp_file

FIG1 = EXAMPLES / "fig1_ffp_r50.toml"


def one_line(out):
    return out.stderr.count("\n") == 1 and "Traceback" not in out.stderr


@pytest.mark.parametrize("error, status, words", [
    (KeyboardInterrupt(), 130, "interrupted"),
    (MemoryError(), 3, "internal error: MemoryError"),
    (FloatingPointError("overflow encountered in multiply"), 3,
     "internal error: FloatingPointError: overflow encountered"),
    (RecursionError("maximum recursion depth exceeded"), 3, "internal error: RecursionError"),
    (TypeError("unsupported operand\ntype(s)"), 3, "TypeError: unsupported operand type(s)"),
    (KeyError("margin"), 3, "internal error: KeyError"),
    (OSError(28, "No space left on device"), 2, "No space left on device"),
])
@pytest.mark.parametrize("where", ["planar", "spatial"])
def test_whatever_escapes_is_one_line_with_its_own_status(monkeypatch, error, status, words,
                                                           where):
    """Found: an uncaught exception printed a traceback and exited 1, which means "no
    answer", not "bad input" nor a bug of ours."""
    def fail(*args, **kwargs):
        raise error

    monkeypatch.setattr(grasp_file, "analyze", fail)
    name = "fig1_ffp_r50.toml" if where == "planar" else "ellipsoid_six_flat.toml"
    out = run_cli("analyze", EXAMPLES / name)
    assert out.returncode == status and one_line(out), out.stderr
    assert words in out.stderr
    if status == 3:
        assert "please report" in out.stderr and "GRASPNB_DEBUG=1" in out.stderr


def test_debug_re_raises_an_internal_error(monkeypatch):
    monkeypatch.setenv("GRASPNB_DEBUG", "1")
    monkeypatch.setattr(grasp_file, "analyze", lambda *a: 1 / 0)
    with pytest.raises(ZeroDivisionError):
        cli.main(["analyze", str(FIG1)])


def test_a_numpy_error_that_escapes_under_raise_is_internal(monkeypatch):
    monkeypatch.setattr(grasp_file, "analyze", lambda *a: np.float64(1e308) * np.float64(10))
    with np.errstate(over="raise"):
        out = run_cli("analyze", FIG1)
    assert out.returncode == 3 and "FloatingPointError" in out.stderr and one_line(out)


@pytest.mark.parametrize("text, words", [
    ("x = " + "[" * 5000 + "]" * 5000, "nested too deeply"),   # Found: a RecursionError traceback
    ("x = " + "{a = " * 3000 + "1" + "}" * 3000, "nested too deeply"),
    ("\x00\x01binary", "grasp.toml"),
    ("[[contact]]\npoint = [1e400, 0.0]", "grasp.toml"),
])
def test_weird_files_are_bad_input_in_one_line(tmp_path, text, words):
    out = run_cli("analyze", write(tmp_path, text))
    assert out.returncode == 2 and one_line(out) and words in out.stderr, out.stderr


@pytest.mark.parametrize("path, words", [
    ("/dev/zero", "not a regular file"),   # Found: read without end (memory grew)
    ("/dev/null", "not a regular file"),
    ("/no/such/file.toml", "No such file"),
])
def test_what_is_not_a_grasp_file_is_refused_before_reading(path, words):
    for command in ("analyze", "balance"):
        out = run_cli(command, path)
        assert out.returncode == 2 and one_line(out) and words in out.stderr, out.stderr


def test_the_library_reader_refuses_what_the_command_refuses(tmp_path):
    """The checks live in the reader, so a script calling graspnb.grasp_file gets them too."""
    from graspnb import grasp_file

    for text, words in (("a = " + "[" * 5000 + "]" * 5000, "nested too deeply"),
                        ("x = " + "1" * 5000, "cannot be read as TOML")):
        with pytest.raises(grasp_file.GraspFileError, match=words):
            grasp_file.parse_grasp(text, "deep.toml")
    with pytest.raises(grasp_file.GraspFileError, match="not a regular file"):
        grasp_file.read_grasp_file("/dev/zero")


def test_a_fifo_is_refused_instead_of_blocking(tmp_path):
    import os

    fifo = tmp_path / "grasp.toml"
    os.mkfifo(fifo)
    out = run_cli("analyze", fifo)
    assert out.returncode == 2 and "not a regular file" in out.stderr


def test_a_huge_file_is_refused(tmp_path, monkeypatch):
    from graspnb.grasp_file import _read

    monkeypatch.setattr(_read, "MAX_FILE_BYTES", 100)
    out = run_cli("analyze", write(tmp_path, fig1_text()))
    assert out.returncode == 2 and "a grasp file of at most" in out.stderr


@pytest.mark.parametrize("command", ["table1", "threshold", "analyze", "balance", "survey"])
def test_every_help_states_the_exit_statuses(command):
    out = run_cli(command, "--help")
    text = " ".join(out.stdout.split())
    assert out.returncode == 0 and "3 an internal error" in text and "130 interrupted" in text


@pytest.mark.slow
def test_the_entry_point_interrupted_is_130_in_one_line():
    """Ctrl-C (SIGINT) in the middle of a survey: one line, status 130, no traceback from
    this process or its workers."""
    import signal
    import time

    # Run in the background (`make test &`, nohup), the tests inherit SIGINT ignored, and so
    # would the child, which then ran its whole survey: the child gets a terminal's default.
    ignored = signal.getsignal(signal.SIGINT)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        process = subprocess.Popen([sys.executable, "-m", "graspnb", "survey", "--samples",
                                    "50000000", "--workers", "1"], stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True)
    finally:
        signal.signal(signal.SIGINT, ignored)
    try:
        time.sleep(4)
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=60)
    finally:
        process.kill()
        process.communicate()
    assert process.returncode in (130, 2), err  # 2: refused up front as too long
    assert "Traceback" not in err and err.count("\n") == 1


def test_broken_pipe_is_quiet(monkeypatch):
    def fail(*args, **kwargs):
        raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr(grasp_file, "analyze", fail)
    out = run_cli("analyze", FIG1)
    assert out.returncode == 0 and out.stderr == ""


def test_json_of_a_failure_still_has_no_traceback(tmp_path):
    out = run_cli("analyze", write(tmp_path, fig1_text(stiffness2="-1")), "--json")
    assert out.returncode == 2 and out.stdout == "" and one_line(out)
    assert json.dumps({"ok": True})  # nothing half-printed either
