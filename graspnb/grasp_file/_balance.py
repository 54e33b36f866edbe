"""``python -m graspnb balance``: preloads that balance a grasp file's geometry."""

from __future__ import annotations

import math
import re

import numpy as np

from ..model.balance import balancing_preloads
from ._read import GraspFile, GraspFileError, parse_grasp

_PRELOAD = re.compile(r"^(\s*preload\s*=\s*)([^#\r\n]*?)(\s*(?:#.*)?)$")
_TABLE = re.compile(r"^\s*\[\[\s*contact\s*\]\]\s*(?:#.*)?$")


def _number(value: float) -> str:
    return repr(float(value)) if math.isfinite(value) else "inf"


def corrected_text(text: str, preloads) -> str:
    """The file's text with each contact's ``preload = ...`` set to the new values."""
    lines = text.splitlines(keepends=True)
    index, done = -1, set()
    for k, line in enumerate(lines):
        body = line.rstrip("\r\n")
        if _TABLE.match(body):
            index += 1
            continue
        match = _PRELOAD.match(body)
        if match and index >= 0 and index not in done:
            end = line[len(body):]
            lines[k] = f"{match.group(1)}{_number(preloads[index])}{match.group(3)}{end}"
            done.add(index)
    if len(done) != len(preloads):  # pragma: no cover - every contact has one preload line
        raise RuntimeError("could not find every contact's preload line")
    return "".join(lines)


def balance(grasp_file: GraspFile, contact: int | None = None, preload: float | None = None,
            total: float | None = None) -> dict:
    """Balancing preloads for the file's geometry, and the corrected file.

    Parameters
    ----------
    grasp_file : GraspFile
        Read with ``require_equilibrium=False``.
    contact, preload : int (from 1) and float [N], optional
        That contact keeps this preload.
    total : float, optional  [N]
        The preloads sum to this. Default (neither given): the file's total.

    Returns
    -------
    dict
        ``file``, ``preloads`` [N] (one per contact, from contact 1), ``freedom``
        (1: unique up to scale; more: the nearest to the file's), ``reason``,
        ``residual`` (relative, of the corrected grasp) and ``text`` (the file
        with the new preloads).

    Raises
    ------
    GraspFileError
        When no positive preloads balance (the message says why), or for bad options.
    """
    if grasp_file.spatial:
        raise GraspFileError(grasp_file.path, "balances planar files only; this file is spatial "
                             "(its points have 3 components): set its preloads so that the net "
                             "force and moment vanish (the analyze error gives the net wrench)",
                             field="balance")
    contacts = grasp_file.grasp.contacts
    n = len(contacts)
    if (contact is None) != (preload is None):
        raise GraspFileError(grasp_file.path, "give --contact N and --preload F together",
                             field="--contact")
    fix = None
    if contact is not None:
        if not 1 <= contact <= n:
            raise GraspFileError(grasp_file.path, f"contact {contact} does not exist (the file "
                                 f"has {n} contacts, numbered 1 to {n})", field="--contact")
        fix = (contact - 1, preload)
    given = np.array([c.preload for c in contacts])
    if fix is None and total is None and not given.sum() > 0:
        raise GraspFileError(grasp_file.path, "every preload is 0: give --total F or "
                             "--contact N --preload F to set the scale", field="preload")
    for name, value in (("--preload", preload), ("--total", total)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise GraspFileError(grasp_file.path, f"must be finite and > 0 [N], got {value}",
                                 field=name)
    found = balancing_preloads([c.position for c in contacts], [c.direction for c in contacts],
                               given if given.sum() > 0 else None, fix, total)
    if found.preloads is None:
        raise GraspFileError(grasp_file.path, f"no preloads balance: {found.reason}",
                             field="preload")
    text = corrected_text(grasp_file.text, found.preloads)
    checked = parse_grasp(text, grasp_file.path, grasp_file.equilibrium_tolerance)
    return {"file": grasp_file.path, "preloads": found.preloads.tolist(),
            "freedom": found.freedom, "reason": found.reason,
            "residual": checked.grasp.equilibrium_residual(), "text": text}
