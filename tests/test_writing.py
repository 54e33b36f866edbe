"""Every output file: whole or not at all, with the mode it replaces, never over an input."""

import os
import stat

import pytest
from conftest import EXAMPLES, run_cli, write

from graspnb import _writing

FIG1 = EXAMPLES / "fig1_ffp_r50.toml"
#: Both writers of the command line: a drawing and a corrected grasp file.
WRITERS = {"plot": (".png", lambda out, src=FIG1: ("analyze", src, "--plot", out)),
           "balance": (".toml", lambda out, src=FIG1: ("balance", src, "--output", out))}


def mode(path):
    return stat.S_IMODE(os.stat(path).st_mode)


@pytest.fixture
def umask_027():
    old = os.umask(0o027)
    yield
    os.umask(old)


@pytest.mark.parametrize("writer", WRITERS)
def test_an_overwritten_file_keeps_its_mode(tmp_path, writer):
    """Found: an overwritten 0644 file became 0600 (mkstemp's mode)."""
    suffix, args = WRITERS[writer]
    target = tmp_path / f"out{suffix}"
    target.write_bytes(b"old")
    target.chmod(0o644)
    assert run_cli(*args(target)).returncode == 0
    assert mode(target) == 0o644 and target.read_bytes() != b"old"


@pytest.mark.parametrize("writer", WRITERS)
def test_a_new_file_follows_the_umask(tmp_path, writer, umask_027):
    """Found: new outputs were 0600 whatever the umask."""
    suffix, args = WRITERS[writer]
    target = tmp_path / f"new{suffix}"
    assert run_cli(*args(target)).returncode == 0
    assert mode(target) == 0o640


@pytest.mark.parametrize("writer", WRITERS)
def test_a_read_only_target_is_refused_and_kept(tmp_path, writer):
    """Found: a 0444 target was overwritten without a word (replacing a file needs only the
    folder's permission, and root ignores the bits)."""
    suffix, args = WRITERS[writer]
    target = tmp_path / f"ro{suffix}"
    target.write_bytes(b"keep me")
    target.chmod(0o444)
    out = run_cli(*args(target))
    assert out.returncode == 2 and out.stderr.count("\n") == 1
    assert "is read-only" in out.stderr and "nothing was written" in out.stderr
    assert target.read_bytes() == b"keep me" and mode(target) == 0o444


@pytest.mark.parametrize("writer", WRITERS)
def test_a_target_in_a_read_only_folder_is_refused(tmp_path, writer):
    suffix, args = WRITERS[writer]
    folder = tmp_path / "locked"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        out = run_cli(*args(folder / f"out{suffix}"))
        assert out.returncode == 2 and "is read-only" in out.stderr
        assert list(folder.iterdir()) == []
    finally:
        folder.chmod(0o755)


@pytest.mark.parametrize("writer", WRITERS)
def test_a_trailing_slash_names_a_folder_and_is_refused(tmp_path, writer, monkeypatch):
    """Found: --plot out.png/ wrote out.png."""
    monkeypatch.chdir(tmp_path)
    suffix, args = WRITERS[writer]
    out = run_cli(*args(f"out{suffix}/"))
    assert out.returncode == 2 and "ends in a slash" in out.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("writer", WRITERS)
@pytest.mark.parametrize("link", ["symlink", "hardlink"])
def test_never_over_the_input_through_a_link(tmp_path, writer, link):
    suffix, args = WRITERS[writer]
    source = write(tmp_path, FIG1.read_text(), f"grasp{suffix}")
    before = source.read_bytes()
    alias = tmp_path / f"alias{suffix}"
    (alias.symlink_to if link == "symlink" else alias.hardlink_to)(source)
    out = run_cli(*args(alias, source))
    assert out.returncode == 2 and "is the input file" in out.stderr, out.stderr
    assert source.read_bytes() == before


def test_a_symlink_to_another_file_is_followed_and_kept(tmp_path):
    real = tmp_path / "real.toml"
    real.write_text("old")
    real.chmod(0o640)
    link = tmp_path / "link.toml"
    link.symlink_to(real)
    assert run_cli("balance", FIG1, "--output", link).returncode == 0
    assert link.is_symlink() and "[[contact]]" in real.read_text() and mode(real) == 0o640


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "out.toml"
    target.write_text("old")

    def fail(*args):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(ValueError, match="No space left on device.*nothing was written"):
        _writing.write_atomic(target, b"new", "--output")
    assert target.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["out.toml"]


def test_the_data_reach_the_disk_before_the_rename(tmp_path, monkeypatch):
    calls = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(os, "fsync", lambda fd: (calls.append("fsync"), real_fsync(fd)))
    monkeypatch.setattr(os, "replace", lambda a, b: (calls.append("replace"),
                                                     real_replace(a, b)))
    _writing.write_atomic(tmp_path / "out.png", b"data")
    assert calls[:2] == ["fsync", "replace"] and calls.count("fsync") == 2  # file, folder


@pytest.mark.parametrize("target, words", [
    ("out.png/", "ends in a slash"), ("", "give a file name"), (".", "is a directory"),
    ("/dev/null.png/", "ends in a slash"), ("x.jpeg", "must end in")])
def test_output_path_refusals(tmp_path, monkeypatch, target, words):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError, match=words):
        _writing.output_path(target, suffixes=(".png",), what="--plot")


def test_a_device_is_not_a_target():
    with pytest.raises(ValueError, match="not a regular file"):
        _writing.check_target(_writing.Path("/dev/null"))


def test_every_writer_of_the_package_goes_through_write_atomic():
    import re
    from pathlib import Path

    root = Path(_writing.__file__).parent
    # (savefig writes to memory, then write_atomic.)
    direct = re.compile(r"open\([^)]*['\"][wax]b?['\"]|\.write_(text|bytes)\(")
    offenders = [str(p.relative_to(root)) for p in root.rglob("*.py")
                 if p.name != "_writing.py" and direct.search(p.read_text())]
    assert offenders == []
