"""Small symmetric matrices of many grasps at once, the grasps along the last axis.

The layout of :mod:`graspnb.model.definiteness`: a batch of f x f matrices has shape
(f, f, m), each entry a contiguous array of m grasps, so that the work is a few dozen
operations on long arrays, and every grasp's numbers are its own (one grasp alone rounds
as it does in a batch).
"""

from __future__ import annotations

import numpy as np

_EPS = np.finfo(float).eps


def grasps_last(x):
    """An array indexed by grasp first, (m, ...), as a contiguous (..., m)."""
    m = x.shape[0]
    return np.ascontiguousarray(x.reshape(m, -1).T).reshape(*x.shape[1:], m)


def sum_leading(x, axes: int = 1):
    """``x`` summed over its first ``axes`` axes, term by term in C order.

    numpy sums a contiguous run of eight or more terms pairwise, a strided one term by
    term: with the grasps last, a lone grasp's terms are contiguous, and it would round
    otherwise than in a batch.
    """
    x = x.reshape(-1, *x.shape[axes:])
    if x.shape[-1] > 1 or x.shape[0] < 8:
        return np.add.reduce(x, axis=0)
    total = x[0].copy()
    for part in x[1:]:
        total += part
    return total


#: Grasps per block of :func:`jacobi_eigh`: its two dozen working arrays then stay in the
#: cache (each grasp's rotations are its own, so the blocks change no number).
BLOCK = 8192


def jacobi_eigh(K, sweeps: int = 12, order: bool = True):
    """Eigenvalues and eigenvectors of symmetric matrices, shape (f, f, m).

    Cyclic two-sided Jacobi with Rutishauser's updates: unlike LAPACK's eigh, it
    keeps the relative accuracy of the small eigenvalues of a graded matrix (a
    soft motion among very stiff springs), because each rotation changes the
    diagonal only by t * a_pq (Demmel and Veselic 1992). Each entry is its own
    contiguous array of grasps, so a rotation is a few dozen operations on long
    arrays; f <= 3 converges in a few sweeps, f = 6 in about eight.

    Each grasp is rotated until every coupling is negligible against its own two
    diagonal entries, and then no more: its result does not depend on the others in the
    batch (a batch of one gives the same numbers).

    Returns
    -------
    values : numpy.ndarray, shape (f, m)
        Ascending (in the order of the diagonal they end on, with ``order=False``).
    vectors : numpy.ndarray, shape (f, f, m)
        Column j (``vectors[:, j]``) is the unit eigenvector of ``values[j]``.
    """
    f, _, m = K.shape
    if m > BLOCK:
        values, vectors = np.empty((f, m)), np.empty((f, f, m))
        for start in range(0, m, BLOCK):
            part = slice(start, start + BLOCK)
            values[:, part], vectors[:, :, part] = jacobi_eigh(K[:, :, part], sweeps, order)
        return values, vectors
    a = {(i, j): np.array(K[i, j], dtype=float) for i in range(f) for j in range(i, f)}
    v = {(i, j): np.full(m, float(i == j)) for i in range(f) for j in range(f)}
    pairs = [(p, q) for p in range(f - 1) for q in range(p + 1, f)]
    for _ in range(sweeps):
        root = [np.sqrt(np.abs(a[i, i])) for i in range(f)]
        rotated = False
        for p, q in pairs:
            # Converged when every coupling is negligible against its own two diagonal
            # entries (not against the largest: a soft pair among stiff springs still counts).
            rotate = np.abs(a[p, q]) > (1e-3 * _EPS) * (root[p] * root[q])
            if not rotate.any():
                continue
            rotated = True
            apq = a[p, q] * rotate  # 0 where this pair is left alone: t = 0 there
            # t = tan of the rotation angle, from cot(2 angle) = theta: scale-free, so no
            # entry overflows or underflows (theta past 1e154: t = 0, its limit).
            with np.errstate(over="ignore"):
                theta = (0.5 * a[q, q] - 0.5 * a[p, p]) / (apq + ~rotate)
                t = np.sqrt(1.0 + theta * theta)
            t += np.abs(theta)
            t = rotate * np.copysign(1.0 / t, theta)
            c = 1.0 / np.sqrt(1.0 + t * t)
            s = t * c
            shift = t * apq
            a[p, p] = a[p, p] - shift
            a[q, q] = a[q, q] + shift
            a[p, q] = a[p, q] - apq
            for r in range(f):
                if r in (p, q):
                    continue
                rp, rq = (min(r, p), max(r, p)), (min(r, q), max(r, q))
                a[rp], a[rq] = _rotation(a[rp], a[rq], c, s)
            for r in range(f):
                v[r, p], v[r, q] = _rotation(v[r, p], v[r, q], c, s)
        if not rotated:
            break
    values = np.stack([a[i, i] for i in range(f)])
    vectors = np.stack([np.stack([v[i, j] for j in range(f)]) for i in range(f)])
    if not order:
        return values, vectors
    index = np.argsort(values, axis=0)
    return (np.take_along_axis(values, index, axis=0),
            np.take_along_axis(vectors, index[None], axis=1))


def _rotation(x, y, c, s):
    """``(c x - s y, s x + c y)``."""
    first = c * x
    first -= s * y
    second = s * x
    second += c * y
    return first, second
