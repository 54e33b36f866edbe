"""The error of a grasp file that cannot be analysed, for every module that reads one."""

from __future__ import annotations

import difflib


class GraspFileError(ValueError):
    """A grasp file that cannot be analysed; ``str()`` is one line naming file, contact, field.

    Attributes
    ----------
    path : str
    contact : int or str or None
        The contact number (from 1), or a text such as ``"1-3"``.
    field : str or None
    """

    def __init__(self, path, message, contact=None, field=None):
        self.path, self.contact, self.field = str(path), contact, field
        where = [self.path]
        if contact is not None:
            where.append(f"contact {contact}" if isinstance(contact, int) else
                         f"contacts {contact}")
        if field is not None:
            where.append(field)
        super().__init__(": ".join(where) + ": " + " ".join(str(message).split()))


def _did_you_mean(word, choices) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``choices`` to a word not among them, or
    an empty string when none is close."""
    close = difflib.get_close_matches(word, list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _kind(value) -> str:
    return {bool: "a boolean", str: "a string", list: "an array", dict: "a table"}.get(
        type(value), type(value).__name__)
