"""Writing output files safely: never over an input, never somewhere other than asked.

A path is refused unless it names a file (not a directory, ``-`` or an empty
string) with a suffix the writer makes, so that nothing (matplotlib, say) adds a
suffix behind the user's back; it is refused when it is one of the inputs. The data
go to a temporary file beside the target first and then replace it, so a failed
write leaves the old file as it was.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def output_path(path, inputs=(), suffixes=(".png",), what: str = "output") -> Path:
    """Check ``path`` for writing; return it as a Path.

    Raises
    ------
    ValueError
        Naming ``what``, the path and what is accepted.
    """
    text = str(path) if path is not None else ""
    accepted = " or ".join(suffixes)
    if text.strip() in ("", "-"):
        raise ValueError(f"{what}: give a file name ending in {accepted}, got {text!r}")
    target = Path(text)
    if target.is_dir():
        raise ValueError(f"{what}: {text} is a directory; give a file name ending in {accepted}")
    if target.suffix.lower() not in suffixes:
        raise ValueError(f"{what}: {text} must end in {accepted} (the format written)")
    for source in inputs:
        source = Path(source)
        if target.exists() and source.exists() and os.path.samefile(target, source) or \
                target.resolve() == source.resolve():
            raise ValueError(f"{what}: {text} is the input file; give another name (nothing "
                             "was written)")
    if target.exists() and not target.is_file():
        raise ValueError(f"{what}: {text} is not a regular file; give a file name ending in "
                         f"{accepted}")
    if not target.resolve().parent.is_dir():
        raise ValueError(f"{what}: the folder of {text} does not exist")
    return target


def write_atomic(target: Path, data: bytes, what: str = "output") -> None:
    """Write ``data`` to ``target`` through a temporary file in the same folder."""
    folder = target.resolve().parent
    try:
        handle, temporary = tempfile.mkstemp(dir=folder, prefix=f".{target.name}.",
                                             suffix=".part")
    except OSError as err:
        raise ValueError(f"{what}: cannot write in {folder}: {err.strerror or err}") from None
    try:
        with os.fdopen(handle, "wb") as out:
            out.write(data)
        os.replace(temporary, target)
    except OSError as err:
        raise ValueError(f"{what}: cannot write {target}: {err.strerror or err}") from None
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)
