r"""Preloads that balance: the contact forces whose net wrench on the object vanishes.

Contact i pushes along its unit normal :math:`n_i` at :math:`p_i` with
:math:`F_{n0,i} \ge 0`. The preloads balance when :math:`\mathbf{W} F = 0`, with the
wrench matrix's columns :math:`(n_i, (p_i - c) \times n_i / L)` (moments about the
contacts' centroid c, divided by their RMS distance L, so that the test is the same
in every frame and unit). The balancing preloads are the positive vectors of the null
space of :math:`\mathbf{W}`:

* three contacts balance only when their lines of action meet in one point (or are
  parallel): then the null space is one line, and the preloads follow from one of
  them (for the paper's Fig. 1 with flat fingers at 45 degrees, say, the third is
  :math:`3\sqrt{2}` times a 3 N preload);
* with more contacts there are many; :func:`balancing_preloads` takes the one
  nearest to the given preloads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Balance:
    """Balancing preloads of one grasp's geometry.

    Attributes
    ----------
    preloads : numpy.ndarray, shape (n,)  [N], or None
        Positive preloads in equilibrium, or None when there are none.
    freedom : int
        Dimension of the balancing preloads (0: none balance, 1: unique up to scale).
    reason : str
        What was found, in words (why none, when there are none).
    """

    preloads: np.ndarray | None
    freedom: int
    reason: str


def wrench_matrix(position, direction) -> np.ndarray:
    """The 3 x n matrix of unit contact wrenches about the centroid, moments divided by L."""
    p = np.asarray(position, dtype=float)
    n = np.asarray(direction, dtype=float)
    n = n / np.hypot(n[:, 0], n[:, 1])[:, None]
    c = p.mean(axis=0)
    length = math.sqrt(float(np.mean(np.sum((p - c) ** 2, axis=1)))) or 1.0
    arm = p - c
    return np.vstack([n[:, 0], n[:, 1], (arm[:, 0] * n[:, 1] - arm[:, 1] * n[:, 0]) / length])


def lines_meet(p0, n0, p1, n1):
    """Where the line through ``p0`` along ``n0`` meets the one through ``p1`` along ``n1``.

    Parameters
    ----------
    p0, n0, p1, n1 : array_like, shape (..., 2)  [mm], directions of any length

    Returns
    -------
    point : numpy.ndarray, shape (..., 2)  [mm]
        ``p0`` where the lines are parallel (``ok`` False).
    ok : numpy.ndarray of bool, shape (...)
        The lines are not parallel (the sine of their angle above 1e-9).
    """
    p0, n0, p1, n1 = (np.asarray(v, dtype=float) for v in (p0, n0, p1, n1))
    det = n0[..., 0] * n1[..., 1] - n0[..., 1] * n1[..., 0]
    size = np.hypot(n0[..., 0], n0[..., 1]) * np.hypot(n1[..., 0], n1[..., 1])
    ok = np.abs(det) > 1e-9 * size
    rel = p1 - p0
    along = (rel[..., 0] * n1[..., 1] - rel[..., 1] * n1[..., 0]) / np.where(ok, det, 1.0)
    return p0 + np.where(ok, along, 0.0)[..., None] * n0, ok


def _meeting_points(position, direction):
    """Where each pair of lines of action meets (None for parallel lines)."""
    out = []
    for i in range(len(position)):
        for j in range(i + 1, len(position)):
            point, ok = lines_meet(position[i], direction[i], position[j], direction[j])
            out.append((i, j, point if ok else None))
    return out


def balancing_preloads(position, direction, preloads=None, fix=None,
                       total: float | None = None, tolerance: float = 1e-9) -> Balance:
    """Positive preloads that balance contacts at ``position`` pushing along ``direction``.

    Parameters
    ----------
    position, direction : array_like, shape (n, 2)  [mm]
        Contact points and the directions of the fingers' forces (any length).
    preloads : array_like, shape (n,), optional  [N]
        Preloads to stay near when there is more than one balance (default: equal).
    fix : (int, float), optional
        ``(contact from 0, preload [N])``: that contact keeps this preload.
    total : float, optional  [N]
        The preloads sum to this (default: the sum of ``preloads``, else n).
    tolerance : float
        Relative size below which a singular value of the wrench matrix counts as zero.

    Returns
    -------
    Balance
    """
    p = np.asarray(position, dtype=float)
    d = np.asarray(direction, dtype=float)
    n = p.shape[0]
    if p.shape != (n, 2) or d.shape != (n, 2) or n < 1:
        raise ValueError(f"position and direction must have shape (n, 2), got {p.shape} and "
                         f"{d.shape}")
    if fix is not None and total is not None:
        raise ValueError("give fix or total, not both")
    given = np.ones(n) if preloads is None else np.asarray(preloads, dtype=float)
    W = wrench_matrix(p, d)
    _, sv, Vt = np.linalg.svd(W)
    rank = int(np.sum(sv > tolerance * max(sv[0], 1e-300)))
    N = Vt[rank:].T  # (n, freedom)
    freedom = N.shape[1]
    unit = d / np.hypot(d[:, 0], d[:, 1])[:, None]
    if freedom == 0:
        if n == 3:
            meet = _meeting_points(p, unit)
            where = ", ".join(f"{i + 1}&{j + 1} at ({x[0]:.4g}, {x[1]:.4g})" if x is not None
                              else f"{i + 1}&{j + 1} parallel" for i, j, x in meet)
            why = ("the three lines of action do not meet in one point (pairs meet: "
                   f"{where}), and three forces balance only when they do; move a contact "
                   "or turn a normal")
        elif n < 3:
            why = ("two forces balance only when they are opposed along one line" if n == 2
                   else "one force cannot balance")
        else:
            why = "no combination of these contact forces has zero net force and moment"
        return Balance(None, 0, why)
    if freedom == 1:
        v = N[:, 0] * (1.0 if N[np.argmax(np.abs(N[:, 0])), 0] > 0 else -1.0)
    else:
        v = N @ (N.T @ given)
        if not np.all(v > 0):
            v = N @ (N.T @ np.ones(n))
    if not np.all(v > tolerance * np.max(np.abs(v))):
        pulls = ", ".join(str(i + 1) for i in np.flatnonzero(v <= tolerance * np.max(
            np.abs(v))))
        return Balance(None, freedom, f"no positive preloads balance this geometry: contact(s) "
                                      f"{pulls} would have to pull on the object")
    v = np.where(v > 0, v, 0.0)
    if fix is not None:
        j, value = fix
        scale = float(value) / v[int(j)]
    else:
        target = float(np.sum(given)) if total is None else float(total)
        scale = target / float(np.sum(v))
    if not (math.isfinite(scale) and scale > 0):
        raise ValueError(f"the given preload or total must be finite and > 0, got scale {scale}")
    how = "unique up to their scale" if freedom == 1 else (
        f"one of a {freedom}-dimensional family; the nearest to the given preloads")
    return Balance(v * scale, freedom, f"balancing preloads ({how})")
