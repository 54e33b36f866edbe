"""``python -m graspnb balance``: preloads that balance a grasp file's geometry.

Planar and spatial files alike: the solver is :func:`graspnb.model.balance.balancing_preloads`,
at the file's equilibrium tolerance. The corrected file is the input rewritten by
tomlkit, which keeps every comment, key and layout; only the preload values change.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import tomlkit
from tomlkit.exceptions import TOMLKitError
from tomlkit.items import Float

from ..model.balance import balancing_preloads
from ..model.grasp import MAX_PRELOAD
from ._read import GraspFileError, parse_grasp

_BOM = "\ufeff"


def _contacts(grasp_file):
    """Points (n, d) [mm], unit normals (n, d) and preloads (n,) [N], d = 2 or 3."""
    grasps = grasp_file.grasps
    return grasps.position[0], grasps.direction[0], grasps.preload[0]


def _residual(grasp_file) -> float:
    """The file's relative equilibrium residual, planar or spatial."""
    grasps = grasp_file.grasps
    return float(grasps.equilibrium_residual()[0])


def corrected_text(text: str, preloads) -> str:
    """The file's text with each contact's preload set to the new values.

    Parameters
    ----------
    text : str
        A grasp file: ``[[contact]]`` tables or an inline array of tables, any key
        quoting, comments, multi-line strings, CRLF line ends, a leading byte-order mark.
    preloads : sequence of float, one per contact  [N]
        Finite and >= 0.

    Returns
    -------
    str
        The same text but for the preload values, written as the shortest decimal that
        reads back as the same float (comments after them kept).

    Raises
    ------
    ValueError
        When the text is not TOML, or its contacts do not match ``preloads``.
    """
    bom = text.startswith(_BOM)
    try:
        document = tomlkit.parse(text.removeprefix(_BOM))
    except TOMLKitError as err:
        raise ValueError(f"text is not TOML: {err}") from None
    tables = document.get("contact")
    values = [float(v) for v in preloads]
    if not isinstance(tables, list) or len(tables) != len(values):
        count = len(tables) if isinstance(tables, list) else 0
        raise ValueError(f"preloads has {len(values)} values but the text has {count} "
                         "contacts")
    for number, (table, value) in enumerate(zip(tables, values, strict=True), start=1):
        if not (math.isfinite(value) and value >= 0):
            raise ValueError(f"preloads[{number - 1}] must be finite and >= 0 [N], got {value}")
        if not isinstance(table, dict) or "preload" not in table:
            raise ValueError(f"contact {number} has no preload to set")
        # A new item with the old one's trivia keeps the comment and spacing after it.
        table["preload"] = Float(value, dataclasses.replace(table["preload"].trivia),
                                 repr(value))
    return (_BOM if bom else "") + document.as_string()


def balance(grasp_file, contact: int | None = None, preload: float | None = None,
            total: float | None = None) -> dict:
    """Balancing preloads for the file's geometry, and the corrected file.

    Parameters
    ----------
    grasp_file : GraspFile or SpatialGraspFile
        Read with ``require_equilibrium=False``.
    contact, preload : int (from 1) and float [N] > 0, optional
        That contact keeps this preload.
    total : float, optional  [N]
        The preloads sum to this (> 0). Default (neither given): the file's total.

    Returns
    -------
    dict
        ``file``; ``preloads`` [N] (one per contact, from contact 1); ``given`` [N] (the
        file's); ``freedom`` (1: unique up to scale; more: the least change from the
        file's); ``reason``; ``unloaded`` and ``at_floor`` (contact numbers from 1: no
        balance loads them, or they are held at ``floor`` [N]); ``change`` [N] (the
        Euclidean distance from the file's preloads at the new scale); ``residual``
        (relative, of the corrected file as read back) and ``text`` (the file with the
        new preloads).

    Raises
    ------
    GraspFileError
        When no preloads balance (the message says why), or for bad options.
    """
    position, direction, given = _contacts(grasp_file)
    path = grasp_file.path
    n = len(given)
    if (contact is None) != (preload is None):
        raise GraspFileError(path, "give --contact N and --preload F together",
                             field="--contact")
    fix = None
    if contact is not None:
        if isinstance(contact, bool) or not isinstance(contact, (int, np.integer)) \
                or not 1 <= contact <= n:
            raise GraspFileError(path, f"contact {contact} does not exist (the file has {n} "
                                 f"contacts, numbered 1 to {n})", field="--contact")
        fix = (int(contact) - 1, preload)
    if contact is not None and total is not None:
        raise GraspFileError(path, "give --contact N --preload F or --total F, not both",
                             field="--total")
    for name, value in (("--preload", preload), ("--total", total)):
        if value is not None and not (isinstance(value, (int, float, np.floating))
                                      and math.isfinite(value) and value > 0):
            raise GraspFileError(path, f"must be finite and > 0 [N], got {value}", field=name)
        largest = MAX_PRELOAD
        if value is not None and value > largest:
            raise GraspFileError(path, f"{value:g} N would give preloads above {MAX_PRELOAD:g} "
                                 "N, which a grasp file refuses (their products overflow "
                                 f"float64); give at most {largest:g} N, or forces in a larger "
                                 "unit", field=name)
    if fix is None and total is None and not given.sum() > 0:
        raise GraspFileError(path, "every preload is 0: give --total F or --contact N "
                             "--preload F to set the scale", field="preload")
    found = balancing_preloads(position, direction, given if given.sum() > 0 else None, fix,
                               total, tolerance=grasp_file.equilibrium_tolerance)
    if found.preloads is None:
        raise GraspFileError(path, f"no preloads balance: {found.reason}", field="preload")
    try:
        text = corrected_text(grasp_file.text, found.preloads)
    except ValueError as err:  # pragma: no cover - tomlkit reads what tomllib read
        raise GraspFileError(path, f"cannot rewrite the file: {err}", field="preload") from None
    try:
        checked = parse_grasp(text, path, grasp_file.equilibrium_tolerance)
    except GraspFileError as err:  # a tolerance of 0, say, that no rounding meets
        raise GraspFileError(path, f"the balanced preloads (relative residual "
                             f"{found.residual:.2g}) do not read back in equilibrium: {err}",
                             field="preload") from None
    return {"file": path, "spatial": bool(grasp_file.spatial),
            "preloads": found.preloads.tolist(), "given": given.tolist(),
            "freedom": found.freedom, "reason": found.reason,
            "unloaded": [i + 1 for i in found.unloaded],
            "at_floor": [i + 1 for i in found.at_floor], "floor": found.floor,
            "change": found.change, "residual": _residual(checked), "text": text}
