"""Writing output files safely: never over an input, never somewhere other than asked.

Every file the package writes goes through :func:`write_atomic` (``--plot``,
``balance --output``, the code generator), after :func:`output_path` has checked
the path before any work. The rules:

* The path must name a file: not empty, not ``-``, not ending in a slash, not a
  directory, not a device or other special file; its suffix must be one the writer
  makes, so that nothing (matplotlib, say) adds a suffix behind the user's back.
* It is never one of the inputs, however it is reached: through a symbolic link, a
  hard link (the same file under another name), ``..`` or a relative path.
* A target that is read-only (no write permission bit at all, or not writable by this
  user), or in a folder that is, is refused with one line saying that nothing was
  written: a replacing write would otherwise go through, since replacing a file needs
  only the folder's permission (and root ignores permission bits).
* The data go to a temporary file in the target's own folder, are flushed to disk
  (``fsync``) and then replace the target in one step (``os.replace``), so a failed
  write leaves the old file as it was and a reader never sees half a file.
* The new file keeps the permission bits (and, where allowed, the owner) of the file
  it replaces; a new file gets the bits that the umask leaves of 0666, as ``open``
  would give it.
* A symbolic link as the target is followed: the file it points to is replaced and
  the link stays. A target with other hard links is replaced under this name only
  (the other names keep the old content), as every atomic write does.
"""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path

_ANY_WRITE = stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH


def _is_input(target: Path, inputs) -> bool:
    """Whether ``target`` is one of ``inputs`` by path (links resolved) or by inode."""
    for source in inputs:
        source = Path(source)
        try:
            if target.exists() and source.exists() and os.path.samefile(target, source):
                return True
        except OSError:
            pass
        if target.resolve() == source.resolve():
            return True
    return False


def _read_only(path: Path) -> bool:
    """No write bit at all (root ignores the bits, so they are read as the user's intent),
    or not writable by this process (``os.access``: ownership, a read-only file system)."""
    mode = path.stat().st_mode
    return not mode & _ANY_WRITE or not os.access(path, os.W_OK)


def output_path(path, inputs=(), suffixes=(".png",), what: str = "output") -> Path:
    """Check ``path`` for writing, before any work; return it as a Path.

    Parameters
    ----------
    path : str or os.PathLike
        Where the user asked for the output.
    inputs : sequence of path
        Files the command reads: the output may not be any of them.
    suffixes : tuple of str
        Lower-case suffixes the writer makes (``'.png'``).
    what : str
        The option's name, for the messages (``'--plot'``).

    Returns
    -------
    pathlib.Path
        The path as given (a symbolic link is followed only when writing).

    Raises
    ------
    ValueError
        One line naming ``what``, the path, why, and that nothing was written.
    """
    text = os.fspath(path) if path is not None else ""
    text = text.decode() if isinstance(text, bytes) else str(text)
    accepted = " or ".join(suffixes)
    if text.strip() in ("", "-"):
        raise ValueError(f"{what}: give a file name ending in {accepted}, got {text!r}")
    if text.endswith(("/", os.sep)) or (os.altsep and text.endswith(os.altsep)):
        raise ValueError(f"{what}: {text} ends in a slash, so it names a folder; give a file "
                         f"name ending in {accepted} (nothing was written)")
    target = Path(text)
    if target.is_dir():
        raise ValueError(f"{what}: {text} is a directory; give a file name ending in {accepted} "
                         "(nothing was written)")
    if target.suffix.lower() not in suffixes:
        raise ValueError(f"{what}: {text} must end in {accepted} (the format written)")
    check_target(target, inputs, what)
    return target


def check_target(target: Path, inputs=(), what: str = "output") -> Path:
    """The checks of :func:`output_path` that depend on the file system's state now.

    Run again just before writing, since a long computation lies between the two.

    Returns
    -------
    pathlib.Path
        The file that will be replaced or created: ``target`` with links resolved.

    Raises
    ------
    ValueError
        The target is an input, not a regular file, read-only, or its folder is missing
        or read-only.
    """
    text = str(target)
    if _is_input(target, inputs):
        raise ValueError(f"{what}: {text} is the input file; give another name (nothing "
                         "was written)")
    real = target.resolve()
    if real.exists() and not real.is_file():
        raise ValueError(f"{what}: {text} is not a regular file (nothing was written)")
    folder = real.parent
    if not folder.is_dir():
        if target.is_symlink():
            raise ValueError(f"{what}: {text} is a link to {real}, whose folder does not exist "
                             "(nothing was written)")
        raise ValueError(f"{what}: the folder of {text} does not exist (nothing was written)")
    if real.exists() and _read_only(real):
        raise ValueError(f"{what}: {text} is read-only; make it writable or give another "
                         "name (nothing was written)")
    if _read_only(folder) or not os.access(folder, os.X_OK):
        raise ValueError(f"{what}: the folder {folder} is read-only; give a file name in a "
                         "folder you can write (nothing was written)")
    return real


def _new_file_mode() -> int:
    """0666 less the process's umask: what ``open(path, 'w')`` gives a new file."""
    mask = os.umask(0o022)  # reading the umask means setting it; put it straight back
    os.umask(mask)
    return 0o666 & ~mask


def write_atomic(target, data: bytes, what: str = "output", inputs=()) -> Path:
    """Write ``data`` to ``target`` whole or not at all (the module's rules).

    Parameters
    ----------
    target : path
        Checked by :func:`output_path` first (its checks of the file system are run
        again here).
    data : bytes
    what : str
        The option's name, for the messages.
    inputs : sequence of path
        Files the command read: never written over.

    Returns
    -------
    pathlib.Path
        The file written (links resolved).

    Raises
    ------
    ValueError
        One line naming ``what`` and the reason; the old file, if any, is untouched and
        no temporary file is left behind.
    """
    real = check_target(Path(target), inputs, what)
    folder = real.parent
    try:
        old = real.stat()
    except FileNotFoundError:
        old = None
    mode = stat.S_IMODE(old.st_mode) if old is not None else _new_file_mode()
    try:
        handle, temporary = tempfile.mkstemp(dir=folder, prefix=f".{real.name}.",
                                             suffix=".part")
    except OSError as err:
        raise ValueError(f"{what}: cannot write in {folder}: {err.strerror or err} (nothing "
                         "was written)") from None
    try:
        with os.fdopen(handle, "wb") as out:
            os.fchmod(out.fileno(), mode)  # mkstemp makes 0600
            if old is not None and (old.st_uid, old.st_gid) != (os.geteuid(), os.getegid()):
                try:  # keep the owner where we may (root may; others keep their own)
                    os.fchown(out.fileno(), old.st_uid, old.st_gid)
                except OSError:
                    pass
            out.write(data)
            out.flush()
            os.fsync(out.fileno())
        os.replace(temporary, real)
    except OSError as err:
        raise ValueError(f"{what}: cannot write {target}: {err.strerror or err} (nothing "
                         "was written)") from None
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)
    try:  # the rename itself reaches the disk with the folder's entry
        directory = os.open(folder, os.O_RDONLY)
    except OSError:
        return real
    try:
        os.fsync(directory)
    except OSError:
        pass  # some file systems cannot sync a folder; the data are synced already
    finally:
        os.close(directory)
    return real
