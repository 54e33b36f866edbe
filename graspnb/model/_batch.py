"""Small symmetric matrices of many grasps at once, the grasps along the last axis.

The layout of :mod:`graspnb.model.definiteness`: a batch of f x f matrices has shape
(f, f, m), each entry a contiguous array of m grasps, so that the work is a few dozen
operations on long arrays, and every grasp's numbers are its own (one grasp alone rounds
as it does in a batch).
"""

from __future__ import annotations

import math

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


#: Contact entries (grasps times contacts) of one batch of perturbed or varied grasps, by
#: dimension, for the searches and samples that judge many variants of one grasp: bounds
#: their memory to about 200 MB (measured: 0.75 to 1.3 kB an entry in the plane, 2.9 to
#: 7.6 kB in space).
BATCH_CONTACTS = {2: 100_000, 3: 25_000}
#: At most this many matrices are rotated one by one in Python floats (see
#: :func:`_jacobi_one`): numpy's cost per call would dominate.
FEW = 4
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
    if m <= FEW:
        values, vectors = np.empty((f, m)), np.empty((f, f, m))
        for g in range(m):
            values[:, g], vectors[:, :, g] = _jacobi_one(
                [[float(K[min(i, j), max(i, j), g]) for j in range(f)] for i in range(f)],
                sweeps)
        if not order:
            return values, vectors
        index = np.argsort(values, axis=0)
        return (np.take_along_axis(values, index, axis=0),
                np.take_along_axis(vectors, index[None], axis=1))
    if m > BLOCK:
        values, vectors = np.empty((f, m)), np.empty((f, f, m))
        for start in range(0, m, BLOCK):
            part = slice(start, start + BLOCK)
            values[:, part], vectors[:, :, part] = jacobi_eigh(K[:, :, part], sweeps, order)
        return values, vectors
    # Lists of rows, a[i][j] and a[j][i] the same array: the couplings of row r with p and
    # q are its entries r, p and r, q whichever is the larger index.
    a = [[None] * f for _ in range(f)]
    for i in range(f):
        for j in range(i, f):
            a[i][j] = a[j][i] = np.array(K[i, j], dtype=float)
    v = [[np.full(m, float(i == j)) for j in range(f)] for i in range(f)]
    pairs = [(p, q) for p in range(f - 1) for q in range(p + 1, f)]
    for _ in range(sweeps):
        root = [np.sqrt(np.abs(a[i][i])) for i in range(f)]
        rotated = False
        for p, q in pairs:
            # Converged when every coupling is negligible against its own two diagonal
            # entries (not against the largest: a soft pair among stiff springs still counts).
            rotate = np.abs(a[p][q]) > (1e-3 * _EPS) * (root[p] * root[q])
            if not rotate.any():
                continue
            rotated = True
            apq = a[p][q] * rotate  # 0 where this pair is left alone: t = 0 there
            # t = tan of the rotation angle, from cot(2 angle) = theta: scale-free, so no
            # entry overflows or underflows (theta past 1e154: t = 0, its limit). "+ 0.0"
            # turns -0 into 0, so that the sign of a zero never picks the direction.
            with np.errstate(over="ignore"):
                theta = (0.5 * a[q][q] - 0.5 * a[p][p] + 0.0) / (apq + ~rotate)
                t = np.sqrt(1.0 + theta * theta)
            t += np.abs(theta)
            t = rotate * np.copysign(1.0 / t, theta)
            c = 1.0 / np.sqrt(1.0 + t * t)
            s = t * c
            shift = t * apq
            a[p][p] = a[p][p] - shift
            a[q][q] = a[q][q] + shift
            a[p][q] = a[q][p] = a[p][q] - apq
            for r in range(f):
                if r != p and r != q:
                    a[r][p], a[r][q] = _rotation(a[r][p], a[r][q], c, s)
                    a[p][r], a[q][r] = a[r][p], a[r][q]
            for row in v:
                row[p], row[q] = _rotation(row[p], row[q], c, s)
        if not rotated:
            break
    values = np.stack([a[i][i] for i in range(f)])
    vectors = np.stack([np.stack(row) for row in v])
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


def _jacobi_one(a, sweeps):
    """:func:`jacobi_eigh` of one matrix (a list of rows), in Python floats.

    The same operations in the same order as on arrays (IEEE arithmetic and square roots
    round alike in both), so the same numbers, without numpy's cost per call on arrays of
    one: a test compares them bit for bit.
    """
    f = len(a)
    v = [[float(i == j) for j in range(f)] for i in range(f)]
    pairs = [(p, q) for p in range(f - 1) for q in range(p + 1, f)]
    tiny = 1e-3 * _EPS
    for _ in range(sweeps):
        root = [math.sqrt(abs(a[i][i])) for i in range(f)]
        rotated = False
        for p, q in pairs:
            apq = a[p][q]
            if not abs(apq) > tiny * (root[p] * root[q]):
                continue
            rotated = True
            theta = (0.5 * a[q][q] - 0.5 * a[p][p] + 0.0) / apq
            t = math.sqrt(1.0 + theta * theta)
            t = math.copysign(1.0 / (t + abs(theta)), theta)
            c = 1.0 / math.sqrt(1.0 + t * t)
            s = t * c
            shift = t * apq
            a[p][p] = a[p][p] - shift
            a[q][q] = a[q][q] + shift
            a[p][q] = a[q][p] = a[p][q] - apq
            for r in range(f):
                if r != p and r != q:
                    x, y = a[r][p], a[r][q]
                    a[r][p] = a[p][r] = c * x - s * y
                    a[r][q] = a[q][r] = s * x + c * y
            for row in v:
                x, y = row[p], row[q]
                row[p], row[q] = c * x - s * y, s * x + c * y
        if not rotated:
            break
    return [a[i][i] for i in range(f)], v

