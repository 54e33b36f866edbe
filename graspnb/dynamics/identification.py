r"""System identification of a recorded free response (groundwork for the dynamic check).

A linear system stepped by symplectic Euler has a sampled free response
:math:`y_n = \sum_j c_j z_j^n`. The matrix-pencil method finds the poles
:math:`z_j` from the record alone. For one mode with stiffness-to-inertia ratio
:math:`\lambda` and any linear damping, symplectic Euler gives exactly

.. math:: (1 - z_1)(1 - z_2) = \lambda\,\Delta t^2 ,

so :math:`\lambda` changes sign exactly where the mode loses stability,
whatever the step size; :func:`slow_mode_eigenvalue` uses it on the pair of
poles nearest :math:`z = 1`. Nothing here knows about the grasp model.
"""

from __future__ import annotations

import numpy as np

from .. import _validate


def _checked_record(record, order) -> np.ndarray:
    y = np.asarray(record, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    if y.ndim != 2 or not np.all(np.isfinite(y)):
        raise ValueError("record must be a finite array of shape (n_samples,) or "
                         "(n_samples, n_channels)")
    if isinstance(order, bool) or not isinstance(order, int) or order < 1:
        raise ValueError(f"order must be a positive integer, got {order!r}")
    if not np.any(y):
        raise ValueError("record is identically zero: nothing to identify")
    return y


def _check_pencil(L, order, n):
    if not (order <= L <= n - order):
        raise ValueError(f"pencil must satisfy order <= pencil <= n_samples - order "
                         f"({order} <= {L} <= {n - order}); record more samples")


def _hankel_rows(y, L):
    """The Hankel windows of every channel, shape (n_channels, n - L, L + 1), scaled to max 1."""
    return np.lib.stride_tricks.sliding_window_view(y.T / np.max(np.abs(y)), L + 1, axis=1)


def _gram(windows):
    Y = windows.reshape(-1, windows.shape[-1])  # channels stacked: a copy, for BLAS
    return Y.T @ Y


def _poles_from_gram(gram, order):
    # The dominant right singular vectors of the stacked Hankel matrix Y, from
    # its small Gram matrix: a tall SVD would cost ten times more, and
    # squaring the condition number is harmless for the few strong modes of a
    # noise-free record.
    _, vectors = np.linalg.eigh(gram)
    V = vectors[:, -order:]  # shape (L + 1, order)
    return np.linalg.eigvals(np.linalg.pinv(V[:-1]) @ V[1:])


def matrix_pencil_poles(record, order: int, pencil: int | None = None) -> np.ndarray:
    """Discrete poles of a sampled free response.

    Parameters
    ----------
    record : array_like, shape (n_samples,) or (n_samples, n_channels)
        Equally spaced samples; channels share the poles.
    order : int
        Number of poles to fit (two per mode).
    pencil : int, optional
        Pencil parameter L, ``order <= L <= n_samples - order``; default
        ``min(n_samples // 3, 200)``, plenty for records without noise.

    Returns
    -------
    numpy.ndarray, shape (order,), complex
    """
    y = _checked_record(record, order)
    n = y.shape[0]
    L = min(n // 3, 200) if pencil is None else pencil
    _check_pencil(L, order, n)
    # One Hankel block per channel, stacked: all channels share the poles.
    return _poles_from_gram(_gram(_hankel_rows(y, L)), order)


def matrix_pencil_poles_and_halves(record, order: int, pencil: int | None = None):
    """Poles of a record and, separately, of its first and second halves, in one pass.

    The same as :func:`matrix_pencil_poles` on the record and on each half
    (with one pencil parameter for all three), at about the cost of the first:
    the halves' Hankel rows are the record's, less the few that straddle the
    middle. How far the poles move between the three fits tells how well the
    record determines them.

    Parameters
    ----------
    record : array_like, shape (n_samples,) or (n_samples, n_channels)
    order : int
    pencil : int, optional
        Default ``min(n_samples // 6, 200)``, the default of a half.

    Returns
    -------
    tuple of three numpy.ndarray, shape (order,), complex
        Poles of the whole record, of its first half and of its second half.
    """
    y = _checked_record(record, order)
    h = y.shape[0] // 2
    L = min(h // 3, 200) if pencil is None else pencil
    _check_pencil(L, order, h)
    rows = _hankel_rows(y, L)
    first, middle, second = _gram(rows[:, :h - L]), _gram(rows[:, h - L:h]), _gram(rows[:, h:])
    return tuple(_poles_from_gram(g, order) for g in (first + middle + second, first, second))


def slow_mode_poles(poles, reciprocal: bool = False,
                    tolerance: float = 0.01) -> tuple[complex, complex]:
    """The slow mode's pair of poles: the pole nearest :math:`z = 1` and its partner.

    The partner is its complex conjugate if it oscillates, else the next real
    pole nearest 1.

    Parameters
    ----------
    poles : array_like, shape (n,), complex
    reciprocal : bool
        The record comes from a conservative system stepped by a symplectic
        method, whose modes are pairs :math:`z_1 z_2 = 1` (conjugates on the
        unit circle, or real :math:`z` and :math:`1/z`). Only such pairs count,
        to within ``tolerance`` times :math:`|1 - z_1|`, and a real pole's
        partner is the real pole nearest :math:`1/z_1`; that keeps decaying
        transients (of a constraint solver, say) and fitting artefacts, which
        can lie nearer 1, from being taken for the slow mode.
    tolerance : float
        See ``reciprocal``.

    Returns
    -------
    (complex, complex)

    Raises
    ------
    ValueError
        If the nearest pole has no partner (with ``reciprocal``: if no pair is
        reciprocal).
    """
    z = np.asarray(poles, dtype=complex)
    if z.ndim != 1 or z.size < 2:
        raise ValueError("poles must hold at least two poles")
    tol = _validate.real(tolerance, "tolerance", minimum=0.0, strict=True)
    is_real = np.abs(z.imag) <= 1e-9 * np.abs(z)
    for i in np.argsort(np.abs(1.0 - z)):
        z1 = z[i]
        if not is_real[i]:
            z2 = np.conj(z1)
        else:
            others = [j for j in np.flatnonzero(is_real) if j != i]
            if not others:
                if reciprocal:
                    continue
                raise ValueError("a real slow pole has no real partner among the poles")
            target = 1.0 / z1.real if reciprocal and z1.real != 0.0 else 1.0
            z2 = z[min(others, key=lambda j: abs(z[j] - target))]
        if reciprocal and not abs(z1 * z2 - 1.0) <= tol * abs(1.0 - z1):
            continue
        return complex(z1), complex(z2)
    raise ValueError("no pair of reciprocal poles (z, 1/z) among the poles")


def slow_mode_eigenvalue(poles, dt: float, reciprocal: bool = False,
                         tolerance: float = 0.01) -> float:
    r"""Stiffness-to-inertia ratio :math:`\lambda` [1/time²] of the slowest mode.

    Returns :math:`\mathrm{Re}\,(1 - z_1)(1 - z_2) / \Delta t^2` for the pair
    of :func:`slow_mode_poles` (same ``reciprocal`` and ``tolerance``):
    positive for a stable mode, negative for a diverging one. ``dt`` is the
    sampling step [time].
    """
    step = _validate.real(dt, "dt", minimum=0.0, strict=True)
    z1, z2 = slow_mode_poles(poles, reciprocal, tolerance)
    return pair_eigenvalue(z1, z2, step)


def pair_eigenvalue(z1: complex, z2: complex, dt: float) -> float:
    r""":math:`\lambda = \mathrm{Re}\,(1 - z_1)(1 - z_2) / \Delta t^2` [1/time²] of one pair."""
    step = _validate.real(dt, "dt", minimum=0.0, strict=True)
    return float(np.real((1.0 - z1) * (1.0 - z2))) / step**2


def growing_mode_eigenvalue(poles, dt: float) -> float:
    r""":math:`\lambda` [1/time²] of the fastest-growing mode, for records cut short.

    A record of a diverging mode is dominated by its growing pole
    :math:`z_g > 1`; the decaying partner is too faint to fit. Without damping
    symplectic Euler pairs them as :math:`z_g` and :math:`1/z_g`, so
    :math:`\lambda = (1 - z_g)(1 - 1/z_g)/\Delta t^2 < 0`. Only its sign and
    size far from the threshold matter; near it the full record is used.
    """
    z = np.asarray(poles, dtype=complex)
    step = _validate.real(dt, "dt", minimum=0.0, strict=True)
    real = z[np.abs(z.imag) < 1e-9 * np.abs(z)].real
    growing = real[real > 1.0]
    if growing.size == 0:
        raise ValueError("no growing pole in the record")
    zg = float(np.max(growing))
    return (1.0 - zg) * (1.0 - 1.0 / zg) / step**2
