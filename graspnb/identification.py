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

from . import _validate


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
    y = np.asarray(record, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    if y.ndim != 2 or not np.all(np.isfinite(y)):
        raise ValueError("record must be a finite array of shape (n_samples,) or "
                         "(n_samples, n_channels)")
    n = y.shape[0]
    if isinstance(order, bool) or not isinstance(order, int) or order < 1:
        raise ValueError(f"order must be a positive integer, got {order!r}")
    L = min(n // 3, 200) if pencil is None else pencil
    if not (order <= L <= n - order):
        raise ValueError(f"pencil must satisfy order <= pencil <= n_samples - order "
                         f"({order} <= {L} <= {n - order}); record more samples")
    # One Hankel block per channel, stacked: all channels share the poles.
    blocks = [np.lib.stride_tricks.sliding_window_view(y[:, c], L + 1) for c in range(y.shape[1])]
    Y = np.vstack(blocks)
    scale = np.max(np.abs(Y))
    if scale == 0:
        raise ValueError("record is identically zero: nothing to identify")
    # The dominant right singular vectors of Y, from its small Gram matrix:
    # a tall SVD would cost ten times more, and squaring the condition number
    # is harmless for the few strong modes of a noise-free record.
    Y = Y / scale
    _, vectors = np.linalg.eigh(Y.T @ Y)
    V = vectors[:, -order:]  # shape (L + 1, order)
    return np.linalg.eigvals(np.linalg.pinv(V[:-1]) @ V[1:])


def slow_mode_eigenvalue(poles, dt: float) -> float:
    r"""Stiffness-to-inertia ratio :math:`\lambda` [1/time²] of the slowest mode.

    The slow mode is the pole nearest :math:`z = 1` with its partner: its
    complex conjugate if it oscillates, else the next real pole nearest 1.
    Returns :math:`\mathrm{Re}\,(1 - z_1)(1 - z_2) / \Delta t^2`: positive for a
    stable mode, negative for a diverging one.
    """
    z = np.asarray(poles, dtype=complex)
    if z.ndim != 1 or z.size < 2:
        raise ValueError("poles must hold at least two poles")
    step = _validate.real(dt, "dt", minimum=0.0, strict=True)
    order = np.argsort(np.abs(1.0 - z))
    z1 = z[order[0]]
    if abs(z1.imag) > 1e-9 * abs(z1):
        z2 = np.conj(z1)
    else:
        real = [z[i] for i in order[1:] if abs(z[i].imag) <= 1e-9 * abs(z[i])]
        if not real:
            raise ValueError("a real slow pole has no real partner among the poles")
        z2 = real[0]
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
