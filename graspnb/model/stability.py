r"""Stability of a grasp: positive definiteness of the tangent stiffness.

A grasp is stable when :math:`\mathbf{K}_{tot}` (paper Eq. 6) is positive
definite. Rigid contacts are constraints: the object can only move in the
null space of their constraint rows, and the stiffness that matters is the
reduced :math:`\mathbf{N}^T \mathbf{K} \mathbf{N}` on that space, with
:math:`\mathbf{K}` the sum of Eq. 6 without the rigid contacts' normal
stiffness (their preload terms stay).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .. import _validate
from .grasp import Grasp, GraspArray
from .search import Evaluation, NoSingleChange, Threshold, search, verdict_codes

_EPS = np.finfo(float).eps
#: Status of a verdict; ``stable`` is True for the first two.
STATUSES = ("stable", "immobilised", "unstable", "marginal", "undetermined")


@dataclass(frozen=True)
class ReducedStiffness:
    r"""Stiffness on the motions that the rigid contacts allow, about the contacts' centroid.

    Attributes
    ----------
    matrix : numpy.ndarray, shape (n, n)  [N/mm]
        :math:`\mathbf{N}^T \mathbf{K} \mathbf{N}` per mm of RMS displacement of
        the contact points (see :func:`assess_many`), in the basis below, which
        is its eigenvectors: a diagonal matrix.
    basis : numpy.ndarray, shape (3, n)
        The allowed motions as columns ``(dx [mm], dy [mm], dtheta [rad])`` about
        O, each with an RMS contact displacement of 1 mm.
    full : numpy.ndarray, shape (3, 3)  [N/mm, N, N mm]
        :math:`\mathbf{K}` about O before the reduction (rigid contacts' normal
        stiffness left out).
    """

    matrix: np.ndarray
    basis: np.ndarray
    full: np.ndarray

    @property
    def dof(self) -> int:
        """Number of first-order degrees of freedom left by the rigid contacts."""
        return self.basis.shape[1]


@dataclass(frozen=True, eq=False)
class StabilityArray:
    """Verdicts on many grasps (see :func:`assess_many`); every field is indexed by grasp.

    Attributes
    ----------
    status : numpy.ndarray of str, shape (m,)
        One of :data:`STATUSES`.
    stable : numpy.ndarray of bool, shape (m,)
        ``status`` is ``'stable'`` or ``'immobilised'``.
    dof : numpy.ndarray of int, shape (m,)
        First-order degrees of freedom left by the rigid contacts.
    margin : numpy.ndarray, shape (m,)  [N/mm]
        Smallest eigenvalue of the stiffness per mm of RMS contact displacement
        (``inf`` when immobilised).
    relative_margin : numpy.ndarray, shape (m,)
        Smallest eigenvalue of the equilibrated, dimensionless stiffness that
        decides the verdict (``inf`` when immobilised). Its sign is the same in
        every frame, its size is not (the equilibration depends on the frame: a
        turn of the grasp changes it by a few per cent), so it is not a property
        of the grasp; ``margin`` is.
    tolerance : numpy.ndarray, shape (m,)
        Rounding bound on ``relative_margin``: within it the verdict is ``marginal``.
    eigenvalues : numpy.ndarray, shape (m, 3)  [N/mm]
        Ascending, ``nan`` past ``dof``.
    modes : numpy.ndarray, shape (m, 3, 3)
        Matching motions ``(dx [mm], dy [mm], dtheta [rad])`` about O as columns,
        each of 1 mm RMS contact displacement, ``nan`` past ``dof``.
    unloaded : numpy.ndarray of bool, shape (m, n)
        Contacts with zero preload (free to separate).
    """

    status: np.ndarray
    stable: np.ndarray
    dof: np.ndarray
    margin: np.ndarray
    relative_margin: np.ndarray
    tolerance: np.ndarray
    eigenvalues: np.ndarray
    modes: np.ndarray
    unloaded: np.ndarray

    def __len__(self):
        return self.status.shape[0]


def _frobenius(M):
    return np.sqrt(np.sum(M**2, axis=(-2, -1)))


def _congruence_sum(T, K):
    r"""Eq. 6: :math:`\sum_i \mathbf{T}_i^T \mathbf{K}_i \mathbf{T}_i` over axis 1 (contacts)."""
    return (np.swapaxes(T, -1, -2) @ K @ T).sum(axis=1)


def _jacobi_eigh(K, sweeps: int = 8):
    """Eigenvalues (ascending) and eigenvectors of symmetric matrices, shape (m, f, f).

    Cyclic two-sided Jacobi with Rutishauser's updates: unlike LAPACK's eigh, it
    keeps the relative accuracy of the small eigenvalues of a graded matrix (a
    soft motion among very stiff springs), because each rotation changes the
    diagonal only by t * a_pq (Demmel and Veselic 1992). f <= 3 converges in a
    few sweeps.
    """
    A = np.array(K, dtype=float)
    m, f, _ = A.shape
    V = np.broadcast_to(np.eye(f), A.shape).copy()
    rows = np.arange(m)
    for _ in range(sweeps):
        # Converged when every coupling is negligible against its own two diagonal
        # entries (not against the largest: a soft pair among stiff springs still counts).
        scale = np.sqrt(np.abs(np.diagonal(A, axis1=1, axis2=2)))
        off = ~np.eye(f, dtype=bool)
        pair = (scale[:, :, None] * scale[:, None, :])[:, off]
        if np.all(np.abs(A)[:, off] <= 1e-3 * _EPS * pair):
            break
        for p in range(f - 1):
            for q in range(p + 1, f):
                apq = A[:, p, q]
                app, aqq = A[:, p, p], A[:, q, q]
                rotate = apq != 0
                # t = tan of the rotation angle; a denominator that overflows (entries near
                # the largest float) is a rotation of 0, its limit.
                delta = aqq - app
                sign = np.where(delta >= 0, 1.0, -1.0)
                with np.errstate(over="ignore"):
                    t = np.where(rotate, 2 * apq * sign / np.where(
                        rotate, np.abs(delta) + np.hypot(delta, 2 * apq), 1.0), 0.0)
                c = 1.0 / np.sqrt(1.0 + t**2)
                s_ = t * c
                A[:, p, p] = app - t * apq
                A[:, q, q] = aqq + t * apq
                A[:, p, q] = A[:, q, p] = 0.0
                for r in range(f):
                    if r in (p, q):
                        continue
                    arp, arq = A[:, r, p].copy(), A[:, r, q].copy()
                    A[:, r, p] = A[:, p, r] = c * arp - s_ * arq
                    A[:, r, q] = A[:, q, r] = s_ * arp + c * arq
                vp, vq = V[:, :, p].copy(), V[:, :, q].copy()
                V[:, :, p] = c[:, None] * vp - s_[:, None] * vq
                V[:, :, q] = s_[:, None] * vp + c[:, None] * vq
    values = np.diagonal(A, axis1=1, axis2=2)
    order = np.argsort(values, axis=1)
    return values[rows[:, None], order], V[rows[:, None, None], np.arange(f)[None, :, None],
                                            order[:, None, :]]


#: A spring (or a preload term along one axis of a contact) this many times stiffer than
#: everything else is handled as its exact limit plus the rest (see :func:`_split_stiff`).
_STIFF_RATIO = 1e8


@dataclass(frozen=True, eq=False)
class _Terms:
    """The stiffness of every grasp about its contacts' centroid, as the verdict takes it.

    ``b`` holds rows (one per spring) of the displacement along the spring per unit
    motion ``(dx, dy, L dtheta)``; ``k`` their stiffness (``inf``: a constraint);
    ``G`` the sum of the remaining, preload-driven terms and ``A_G`` a bound on the
    magnitudes summed into it. ``stiff`` marks the springs far stiffer than the rest.
    """

    centroid: np.ndarray  # (m, 2)
    length: np.ndarray  # (m,)
    T: np.ndarray  # (m, n, 3, 3)
    b: np.ndarray  # (m, s, 3)
    k: np.ndarray  # (m, s)
    stiff: np.ndarray  # (m, s)
    G: np.ndarray  # (m, 3, 3)
    A_G: np.ndarray  # (m, 3, 3)
    gamma: np.ndarray  # (m,)
    spring_norm: np.ndarray  # (m,)


@dataclass(frozen=True, eq=False)
class _Verdicts:
    """The second-order test of every grasp (the fields of :class:`StabilityArray`)."""

    status: np.ndarray
    dof: np.ndarray
    margin: np.ndarray
    relative_margin: np.ndarray
    tolerance: np.ndarray
    eigenvalues: np.ndarray
    modes: np.ndarray


def _terms(grasps: GraspArray, active, shared=None) -> _Terms:
    """Springs and the rest of every contact, about the centroid (step 1 of :func:`assess_many`).

    ``shared`` (a dict, see :func:`assess_variants`) keeps what depends only on the points.
    """
    m, n = grasps.position.shape[:2]
    shared = {} if shared is None else shared
    if "T" not in shared:
        shared["reference"] = grasps.reference()
        shared["T"] = grasps.transformations("centroid")
    centroid, length = shared["reference"]
    T = shared["T"]
    # Each contact: springs along its local x, y, theta (inf: a constraint) and the
    # preload-driven part G_i (for Eq. 5, the normal spring k_n e_y e_y^T and the rest).
    G_local, springs = grasps.contact_terms(active)
    b = T.reshape(m, 3 * n, 3)
    k = springs.reshape(m, 3 * n)
    G_local, b, k, stiff = _split_stiff(T, G_local, b, k)
    G = _congruence_sum(T, G_local)
    # Magnitudes of the terms summed; |cos|, |sin| <= 1 keeps the bound the same in any frame.
    T_bar = np.abs(T)
    T_bar[..., :2, :2] = 1.0
    A_G = _congruence_sum(T_bar, np.abs(G_local))
    # Conditioning of the data: points given far from their centroid, and K_A + K_B
    # cancelling on a concave surface, cost digits before any of this starts.
    far = 1.0 + np.max(np.hypot(*grasps.position.transpose(2, 0, 1)), axis=1) / length
    ka, kb = grasps.finger_curvature, grasps.object_curvature
    finite = np.isfinite(ka) & np.isfinite(kb)
    cancel = np.where(finite, (np.abs(ka) + np.abs(kb)) / np.where(finite, ka + kb, 1.0), 1.0)
    gamma = (20 * n + 10) * _EPS * far * np.max(cancel, axis=1)
    soft = np.where(np.isinf(k) | stiff, 0.0, np.abs(k))
    spring_norm = 10 * _EPS * far * np.sqrt(np.sum(soft * np.sum(b**2, axis=-1), axis=1))
    return _Terms(centroid, length, T, b, k, stiff, G, A_G, gamma, spring_norm)


def _split_stiff(T, G_local, b, k):
    """Take springs and preload terms far stiffer than the rest out of the sum.

    A spring of stiffness 1e100 among ones of 30 N/mm, or the turn of a tip of radius
    1e30 mm (its preload term :math:`F_{n0}/(K_A + K_B)` about the contact), cannot be
    summed with the rest in floating point: the soft motions lose every digit. Such a
    term (``_STIFF_RATIO`` times every other term, or more) is kept as a spring of its
    own, signed, along its row; the verdict then works in a basis split into the motions
    it does not touch (exactly, so its size never meets the rest) and those it does. As
    its stiffness grows, the verdict and the margin tend to those of the constraint. An
    overflowing (``inf``) preload term is that constraint.

    Returns
    -------
    G_local, b, k, stiff
        ``b`` and ``k`` with two more rows per contact (its local x and theta
        preload terms, zero unless stiff).
    """
    m = b.shape[0]
    diagonal = np.stack([G_local[..., 0, 0], G_local[..., 2, 2]], axis=-1)  # (m, n, 2)
    rows = T[..., [0, 2], :]  # (m, n, 2, 3)
    size = np.sum(b**2, axis=-1)
    finite_k = np.where(np.isinf(k), 0.0, k)
    spring_mag = finite_k * size
    geometric_mag = np.abs(np.where(np.isinf(diagonal), 0.0, diagonal)) * np.sum(
        rows**2, axis=-1)
    off = np.abs(G_local[..., 0, 2]) + np.abs(G_local[..., 2, 0]) + np.abs(G_local[..., 0, 1])
    fixed = np.max(off * np.sqrt(np.sum(rows[..., 0, :] ** 2, axis=-1)
                                 * np.sum(rows[..., 1, :] ** 2, axis=-1)), axis=1)
    mags = np.concatenate([spring_mag, geometric_mag.reshape(m, -1)], axis=1)
    overflow = np.isinf(diagonal).reshape(m, -1)
    stiff = np.zeros(mags.shape, dtype=bool)
    if mags.shape[1] > 1:
        order = np.argsort(-mags, axis=1)
        M = np.take_along_axis(mags, order, axis=1)
        rest = np.maximum(np.concatenate([M[:, 1:], np.zeros((m, 1))], axis=1), fixed[:, None])
        split = (M > _STIFF_RATIO * rest) & (M > 0)
        # The lowest valid split: every term above it is stiff.
        last = np.where(split.any(axis=1), M.shape[1] - 1 - np.argmax(split[:, ::-1], axis=1),
                        -1)
        ranks = np.empty_like(order)
        np.put_along_axis(ranks, order, np.arange(M.shape[1])[None, :], axis=1)
        stiff = ranks <= last[:, None]
    stiff |= np.concatenate([np.zeros(spring_mag.shape, dtype=bool), overflow], axis=1)
    n_springs = k.shape[1]
    geometric_stiff = stiff[:, n_springs:].reshape(diagonal.shape)
    if not geometric_stiff.any():
        return G_local, b, k, stiff[:, :n_springs] & ~np.isinf(k)
    weights = np.where(geometric_stiff, diagonal, 0.0)
    weights = np.where(np.isneginf(weights), -np.finfo(float).max, weights)
    G_local = G_local.copy()
    G_local[..., 0, 0] = np.where(geometric_stiff[..., 0], 0.0, G_local[..., 0, 0])
    G_local[..., 2, 2] = np.where(geometric_stiff[..., 1], 0.0, G_local[..., 2, 2])
    b = np.concatenate([b, rows.reshape(m, -1, 3)], axis=1)
    k = np.concatenate([k, weights.reshape(m, -1)], axis=1)
    stiff = stiff & ~np.isinf(k)
    return G_local, b, k, stiff


def _free_motions(terms: _Terms, equilibrium_tolerance: float):
    """First-order degrees of freedom left by the constraints (step 2 of :func:`assess_many`).

    Rigid springs are first-order constraints ``b . q = 0``. Returns ``dof`` (m,) and a
    basis ``V`` (m, 3, 3) with the free motions first.
    """
    b, k = terms.b, terms.k
    m = b.shape[0]
    rigid = np.isinf(k)
    C = np.where(rigid[..., None], b, 0.0)
    if C.shape[1] < 3:
        C = np.concatenate([C, np.zeros((m, 3 - C.shape[1], 3))], axis=1)
    dof = np.full(m, 3)
    V = np.broadcast_to(np.eye(3), (m, 3, 3)).copy()
    constrained = np.flatnonzero(rigid.any(axis=1))  # most grasps of a survey have none
    if constrained.size:
        _, sv, Vt = np.linalg.svd(C[constrained])
        top = sv[:, 0]
        rank_tol = max(100 * _EPS, 10.0 * np.sqrt(C.shape[1]) * equilibrium_tolerance)
        dof[constrained] = 3 - np.sum(sv > rank_tol * top[:, None], axis=1)
        V[constrained] = np.swapaxes(Vt, 1, 2)[:, :, ::-1]
    return dof, V


def _reduced(terms: _Terms, g, Y, shared=None):
    """Stiffness on the free motions ``Y`` (3, f) of grasps ``g`` (step 3).

    Returns the basis W (columns: motions about the centroid, orthonormal), the
    stiffness K in it [N/mm], the magnitudes A of the terms summed into K, the
    weighted spring rows S and the asymmetric part left by inexact balance.
    """
    b, k, stiff = terms.b[g], terms.k[g], terms.stiff[g]
    soft = np.where(np.isinf(k) | stiff, 0.0, k)
    root_k = np.sqrt(soft)
    key = ("basis", Y.shape[2])
    reuse = (shared is not None and not stiff.any() and key in shared
             and np.array_equal(shared[key][0], g) and np.array_equal(shared[key][1], k))
    if reuse:  # the same springs on the same free motions: the same basis
        W, S, stiff_part, stiff_bound, stiff_columns = shared[key][2:]
    elif not stiff.any():
        # A basis adapted to the springs: the right singular vectors of the weighted
        # rows B. Their products with the rows are formed before squaring, so a soft
        # motion among very stiff springs keeps its digits (error k u^2, not k u).
        # The eigenvectors of B^T B are as accurate (to u) wherever each squared
        # singular value is either negligible or well above u times the largest; only
        # grasps with a spring scale in between pay for the SVD.
        B = root_k[..., None] * (b @ Y)
        gram, Ws = np.linalg.eigh(np.swapaxes(B, 1, 2) @ B)
        ratio = gram / np.maximum(gram[:, -1:], np.finfo(float).tiny)
        between = np.any((ratio > 1e-15) & (ratio < 1e-6), axis=1)
        if between.any():
            Ws[between] = np.swapaxes(np.linalg.svd(B[between])[2], 1, 2)
        W = Y @ Ws
        stiff_part = stiff_bound = 0.0
        stiff_columns = np.zeros(W.shape[::2], dtype=bool)
        S = root_k[..., None] * (b @ W)
        if shared is not None:
            shared[key] = (g, k, W, S, stiff_part, stiff_bound, stiff_columns)
    else:
        # The stiff rows' range R and null space N within Y: their stiffness is summed
        # on R only, so it never meets the soft terms on N (see _split_stiff).
        C = np.where(stiff[..., None], b @ Y, 0.0)
        _, sv, Qt = np.linalg.svd(C)
        W = Y @ np.swapaxes(Qt, 1, 2)
        rank = sv > 1e-12 * np.maximum(sv[:, :1], np.finfo(float).tiny)
        stiff_columns = np.zeros(W.shape[::2], dtype=bool)
        stiff_columns[:, :rank.shape[1]] = rank
        R = stiff_columns[:, None, :] & stiff_columns[:, :, None]
        rows = np.where(stiff[..., None], b @ W, 0.0)
        w = np.where(stiff, k, 0.0)
        stiff_part = np.where(R, np.einsum("ms,msi,msj->mij", w, rows, rows), 0.0)
        stiff_bound = np.where(R, np.einsum("ms,msi,msj->mij", np.abs(w), np.abs(rows),
                                            np.abs(rows)), 0.0)
    if stiff.any():
        S = root_k[..., None] * (b @ W)
    Gw = np.swapaxes(W, 1, 2) @ terms.G[g] @ W
    K = np.swapaxes(S, 1, 2) @ S + 0.5 * (Gw + np.swapaxes(Gw, 1, 2)) + stiff_part
    skew = 0.5 * (Gw - np.swapaxes(Gw, 1, 2))  # a net force left by inexact balance
    absW = np.abs(W)
    A = (np.swapaxes(np.abs(S), 1, 2) @ np.abs(S) + np.swapaxes(absW, 1, 2) @ terms.A_G[g]
         @ absW + stiff_bound)
    return W, K, A, S, skew, stiff_columns


def _decide(terms: _Terms, g, K, A, S, skew, stiff_columns):
    """The sign of the smallest eigenvalue and its rounding bound (step 4).

    Returns the smallest eigenvalue of the equilibrated D K D (``relative_margin``)
    and its bound (``tolerance``).
    """
    f = K.shape[1]
    eps = terms.spring_norm[g][:, None]
    column = np.sqrt(np.sum(S**2, axis=1))
    E = (terms.gamma[g][:, None, None] * A + eps[:, :, None] * (column[:, :, None]
         + column[:, None, :]) + eps[:, :, None] ** 2)
    diagonal = np.diagonal(A, axis1=1, axis2=2) + eps**2
    row = np.max(A, axis=2)
    scale = np.where(diagonal > 0, diagonal, row)
    # A motion that nothing resists (free to slide along frictionless fingers) has
    # only rounding in its row; scaling that up to 1 would swamp every other motion,
    # so no scale goes below the working precision of the largest (of the motions that
    # no stiff term touches: those are resolved apart, see _split_stiff).
    soft_scale = np.where(stiff_columns & ~np.all(stiff_columns, axis=1, keepdims=True), 0.0,
                          scale)
    floor = _EPS * np.max(soft_scale, axis=1, keepdims=True)
    scale = np.maximum(scale, floor)
    d = 1.0 / np.sqrt(np.where(scale > 0, scale, 1.0))
    dd = d[:, :, None] * d[:, None, :]
    hat, x = np.linalg.eigh(dd * K)
    # Perturbation bound of the smallest eigenvalue: |x|^T |E| |x| to first order,
    # plus |E|^2 / gap (Weyl's |E| when the gap is too small). Errors in a coupling
    # between a soft and a stiff motion enter only at second order.
    E_hat = dd * E + 10 * _EPS * dd * A
    size = _frobenius(E_hat)
    x0 = np.abs(x[:, :, 0])
    first = np.einsum("mi,mij,mj->m", x0, E_hat, x0)
    gap = hat[:, 1] - hat[:, 0] if f > 1 else np.full(K.shape[0], np.inf)
    bound = np.where(size < 0.5 * gap, first + size**2 / np.where(gap > 0, gap, 1.0), size)
    return hat[:, 0], bound + _frobenius(dd * skew)


def _spectrum(terms: _Terms, g, K, W):
    """Eigenvalues [N/mm] of K and its modes about O (step 5)."""
    w, vectors = np.linalg.eigh(K)
    # LAPACK loses the small eigenvalues of a graded matrix (soft among very stiff
    # springs); Jacobi keeps them. Only those grasps pay for it.
    diag = np.abs(np.diagonal(K, axis1=1, axis2=2))
    graded = np.max(diag, axis=1) / 1e4 > np.maximum(np.min(diag, axis=1), 1e-300)
    if graded.any():
        w[graded], vectors[graded] = _jacobi_eigh(K[graded])
    modes_c = W @ vectors
    # An eigenvector's sign is arbitrary: turn each mode so that it rotates positively
    # (or, for a translation, moves along its largest component), and drop -0.
    largest = np.take_along_axis(modes_c, np.argmax(np.abs(modes_c[:, :2]), axis=1)[:, None],
                                 axis=1)[:, 0]
    lead = np.where(np.abs(modes_c[:, 2]) > 1e-9, modes_c[:, 2], largest)
    modes_c = modes_c * np.where(lead < 0, -1.0, 1.0)[:, None, :] + 0.0
    # Back to motions about O: dtheta = (L dtheta) / L; O moves by dtheta x (O - c).
    centroid, length = terms.centroid[g], terms.length[g]
    theta = modes_c[:, 2] / length[:, None]
    modes = np.stack([modes_c[:, 0] + theta * centroid[:, 1:2],
                      modes_c[:, 1] - theta * centroid[:, 0:1], theta], axis=1) + 0.0
    return w, modes


def _definiteness(grasps: GraspArray, active, spectrum: bool = True,
                  shared=None) -> _Verdicts:
    """Second-order test of every grasp with only the contacts where ``active`` (m, n).

    See :func:`assess_many` for the method; each step is a function above. Without
    ``spectrum`` the eigenvalues and modes are left ``nan`` (the verdict alone).
    """
    m = len(grasps)
    terms = _terms(grasps, active, shared)
    dof, V = _free_motions(terms, grasps.equilibrium_tolerance)
    status = np.full(m, "immobilised", dtype=object)
    margin = np.full(m, np.inf)
    low = np.full(m, np.inf)
    tolerance = np.zeros(m)
    values = np.full((m, 3), np.nan)
    modes = np.full((m, 3, 3), np.nan)
    for f in (1, 2, 3):
        g = np.flatnonzero(dof == f)
        if g.size == 0:
            continue
        W, K, A, S, skew, stiff_columns = _reduced(terms, g, V[g][:, :, :f], shared)
        low[g], tolerance[g] = _decide(terms, g, K, A, S, skew, stiff_columns)
        if spectrum:
            w, modes[g, :, :f] = _spectrum(terms, g, K, W)
            values[g, :f] = w
            margin[g] = w[:, 0]
        else:
            margin[g] = np.nan
        status[g] = np.select([low[g] > tolerance[g], low[g] < -tolerance[g]],
                              ["stable", "unstable"], "marginal")
    return _Verdicts(status.astype(str), dof, margin, low, tolerance, values, modes)


def assess_many(grasps: GraspArray) -> StabilityArray:
    r"""Verdicts on many grasps at once: positive definiteness of K_tot (Eq. 6).

    The grasp is stable when the tangent stiffness is positive definite on the
    motions its rigid contacts allow. The test is the same in every frame and
    unit of length or force:

    1. K is assembled about the centroid c of the contact points, with a
       rotation measured as its arc length :math:`L\,\Delta\theta` at the RMS
       distance L of the contacts from c. Then every entry is in N/mm, and the
       Euclidean norm of a motion is the RMS displacement of the contact
       points; a rigid motion of the grasp turns K by an orthogonal
       congruence and a change of unit scales it.
    2. Rigid contacts are first-order constraints :math:`\Delta y_i = 0`; their
       null space (rank decided relative to the equilibrium tolerance) holds
       the free motions, ``dof`` of them. None left is first-order form
       closure: the grasp is *immobilised*, stable for any large stiffness.
    3. The sign is decided on :math:`\hat{K} = D K D`, with D from a bound A on
       the magnitudes of the terms that Eq. 6 sums (so a stiff translation
       and a soft rotation are resolved alike), restricted to the free motions.
       Its smallest eigenvalue is ``relative_margin``; within ``tolerance`` of
       zero the verdict is *marginal*. The tolerance is the standard rounding
       bound :math:`\gamma\,\|D A D\|_F` of such a sum, grown by the
       conditioning of the data, plus any asymmetry left by preloads that
       balance only to the equilibrium tolerance.
    4. A contact with zero preload can separate, so it is not the two-sided
       spring of the linear model. Leaving such contacts out gives a stiffness
       that the real grasp exceeds in every direction: if that is positive
       definite the grasp is stable. If K with them is not, it is not stable.
       With one such contact the even quadratic form makes the first test
       exact; with two or more, a grasp between the two is *undetermined* by
       the linear model.

    Parameters
    ----------
    grasps : GraspArray
        All in equilibrium (``ValueError`` otherwise).

    Returns
    -------
    StabilityArray
    """
    if not isinstance(grasps, GraspArray):
        raise ValueError(f"grasps must be a graspnb.GraspArray, got {type(grasps).__name__}")
    return _assess(grasps, True, None)


def assess_variants(variants, spectrum: bool = True) -> list:
    """:func:`assess_many` on versions of the same grasps that differ only in curvatures.

    The tip shapes of a paired survey, say: the same points, directions, springs and
    preloads, other finger (or object) curvatures. The work that depends only on the
    points and the springs (the contacts' transformations, the basis adapted to the
    springs) is done once; every verdict is the one :func:`assess_many` gives.

    Parameters
    ----------
    variants : sequence of GraspArray
        Of one class and shape, with equal ``position``, ``direction``, ``stiffness``
        and ``preload`` (and springs, for sticking contacts).
    spectrum : bool
        Compute the eigenvalues, ``margin`` and modes (False: the verdict alone, faster;
        those fields are ``nan``).

    Returns
    -------
    list of StabilityArray
    """
    variants = list(variants)
    if not variants or not all(isinstance(v, GraspArray) for v in variants):
        raise ValueError("variants must be a non-empty sequence of graspnb.GraspArray")
    first = variants[0]
    for v in variants[1:]:
        if type(v) is not type(first) or not all(
                np.array_equal(getattr(v, name), getattr(first, name)) for name in (
                    "position", "direction", "stiffness", "preload")) or not np.array_equal(
                v.contact_terms()[1], first.contact_terms()[1]):
            raise ValueError("variants must share their points, directions, springs and "
                             "preloads, and differ only in curvatures")
    shared = {}
    return [_assess(v, spectrum, shared) for v in variants]


def _assess(grasps: GraspArray, spectrum: bool, shared) -> StabilityArray:
    grasps.check_equilibrium()
    v = _definiteness(grasps, np.ones(grasps.preload.shape, dtype=bool), spectrum, shared)
    status, dof, margin, low, tol = v.status, v.dof, v.margin, v.relative_margin, v.tolerance
    values, modes = v.eigenvalues, v.modes
    unloaded = grasps.preload == 0
    some = unloaded.any(axis=1)
    if some.any():
        without = _definiteness(grasps, ~unloaded, spectrum)
        holds = np.isin(without.status, ("stable", "immobilised"))
        single = unloaded.sum(axis=1) == 1
        fails = status == "unstable"
        # Leaving them out is exact with one unloaded contact (see the docstring).
        use = some & (holds | (single & ~fails))
        status = np.where(use, without.status, status)
        status = np.where(some & ~use & ~fails, "undetermined", status)
        dof, margin, low, tol = (np.where(use, w, v) for w, v in zip(
            (without.dof, without.margin, without.relative_margin, without.tolerance),
            (dof, margin, low, tol), strict=True))
        values = np.where(use[:, None], without.eigenvalues, values)
        modes = np.where(use[:, None, None], without.modes, modes)
    stable = np.isin(status, ("stable", "immobilised"))
    return StabilityArray(status, stable, dof, margin, low, tol, values, modes, unloaded)


def reduced_stiffness(grasp: Grasp) -> ReducedStiffness:
    """Reduced stiffness of a grasp in equilibrium (rigid contacts as constraints).

    The same reduction as :func:`assess_stability`, in its frame-free coordinates.
    """
    if not isinstance(grasp, Grasp):
        raise ValueError(f"grasp must be a graspnb.Grasp, got {type(grasp).__name__}")
    full = grasp.stiffness_matrix(rigid_as_zero=True)
    verdict = assess_many(grasp.as_array())
    dof = int(verdict.dof[0])
    basis = verdict.modes[0][:, :dof]
    return ReducedStiffness(np.diag(verdict.eigenvalues[0][:dof]), basis, full)


@dataclass(frozen=True)
class Stability:
    """Verdict on one grasp.

    Attributes
    ----------
    stable : bool
        True when ``status`` is ``'stable'`` or ``'immobilised'``.
    status : str
        One of :data:`STATUSES`: ``'immobilised'`` is first-order form closure
        (the rigid contacts leave no motion); ``'marginal'`` is singular to
        rounding; ``'undetermined'`` needs more than the linear model (two or
        more contacts with zero preload, which can separate).
    reason : str
        Why, in words.
    eigenvalues : numpy.ndarray, shape (dof,)  [N/mm]
        Of the stiffness on the free motions, per mm of RMS displacement of the
        contact points; ascending. The same in every frame (and scaled by a
        change of unit as a stiffness is).
    modes : numpy.ndarray, shape (3, dof)
        The matching motions ``(dx [mm], dy [mm], dtheta [rad])`` about O as
        columns, each moving the contact points by 1 mm RMS.
    dof : int
        First-order degrees of freedom left by the rigid contacts.
    relative_margin : float
        Dimensionless smallest eigenvalue that decides the verdict (see
        :func:`assess_many`); ``tolerance`` is its rounding bound. Only its sign,
        against the bound, means something for the grasp: its size depends on the
        frame (``margin`` does not).
    tolerance : float
    unloaded : tuple of int
        Indices (from 0) of the contacts with zero preload; ``reason`` counts them from 1.
    """

    stable: bool
    status: str
    reason: str
    eigenvalues: np.ndarray
    modes: np.ndarray
    dof: int
    relative_margin: float
    tolerance: float
    unloaded: tuple = ()

    @property
    def margin(self) -> float:
        """Smallest eigenvalue [N/mm] per mm of RMS contact displacement (inf when immobilised)."""
        return float(self.eigenvalues[0]) if self.eigenvalues.size else math.inf

    @classmethod
    def from_verdicts(cls, verdicts: StabilityArray, index: int, rigid: int) -> Stability:
        """Grasp ``index`` of a batch of verdicts, with its reason in words.

        ``rigid`` is the number of its constraints (rigid contacts), named in the reason.
        """
        v, i = verdicts, int(index)
        dof, status = int(v.dof[i]), str(v.status[i])
        unloaded = tuple(int(j) for j in np.flatnonzero(v.unloaded[i]))
        modes, eigenvalues = v.modes[i][:, :dof], v.eigenvalues[i][:dof]
        reason = _reason(status, dof, float(v.margin[i]), modes[:, 0] if dof else None,
                         unloaded, rigid)
        return cls(bool(v.stable[i]), status, reason, eigenvalues, modes, dof,
                   float(v.relative_margin[i]), float(v.tolerance[i]), unloaded)


def _reason(status, dof, margin, mode, unloaded, n_rigid):
    mode = (np.round(mode, 6) + 0.0).tolist() if mode is not None else None  # no -0.0
    names = ", ".join(str(i + 1) for i in unloaded)  # people count contacts from 1
    free = (f"unloaded contact(s) {names} (zero preload, free to separate) left out; "
            if unloaded else "")
    if status == "immobilised":
        return (f"immobilised: the {n_rigid} rigid contacts leave no motion to first order "
                "(first-order form closure), so the grasp is stable for any large stiffness")
    if status == "stable":
        return (f"{free}positive definite on {dof} DOF (smallest stiffness {margin:.6g} N/mm "
                "per mm of RMS contact motion)")
    if status == "unstable":
        return (f"{free}not positive definite: stiffness {margin:.6g} N/mm < 0 along the "
                f"motion (dx, dy, dtheta) = {mode} about O")
    if status == "marginal":
        return (f"{free}marginal: K is singular to rounding (smallest stiffness {margin:.3g} "
                f"N/mm, within what rounding can decide) along the motion {mode}")
    return (f"undetermined: positive definite only while the unloaded contacts (counted from 1) "
            f"{names} stay pressed, and they can separate (zero preload); the "
            "linear model cannot decide")


def assess_stability(grasp: Grasp) -> Stability:
    """Whether the grasp is stable, and why (positive definiteness of K_tot, Eq. 6).

    The same computation as :func:`assess_many`, for one grasp.

    Parameters
    ----------
    grasp : Grasp
        In equilibrium; otherwise ``ValueError``.
    """
    if not isinstance(grasp, Grasp):
        raise ValueError(f"grasp must be a graspnb.Grasp, got {type(grasp).__name__}")
    rigid = sum(c.rigid for c in grasp.contacts)
    return Stability.from_verdicts(assess_many(grasp.as_array()), 0, rigid)


def is_stable(grasp: Grasp) -> bool:
    """True when :func:`assess_stability` finds the grasp stable."""
    return assess_stability(grasp).stable


def grasp_family(make_grasp: Callable[[float], Grasp]) -> Callable:
    """The ``evaluate`` of :func:`graspnb.model.search.search` for ``r -> Grasp``.

    Each call builds the grasps of its values and decides them in one
    :func:`assess_many` batch (one per number of contacts, if that varies).
    """
    def evaluate(_rows, x):
        x = np.asarray(x, dtype=float)
        grasps = [make_grasp(float(v)) for v in x.ravel()]
        for g in grasps:
            if not isinstance(g, Grasp):
                raise ValueError(f"make_grasp must return a graspnb.Grasp, got "
                                 f"{type(g).__name__}")
        status = np.empty(len(grasps), dtype=object)
        statistic = np.empty(len(grasps))
        tolerance = np.empty(len(grasps))
        sizes = np.array([len(g) for g in grasps])
        for size in np.unique(sizes):
            at = np.flatnonzero(sizes == size)
            v = assess_many(GraspArray.from_grasps([grasps[i] for i in at]))
            status[at], statistic[at], tolerance[at] = v.status, v.relative_margin, v.tolerance
        code = verdict_codes(status.astype(str))
        finite = np.isfinite(statistic)
        return Evaluation(code.reshape(x.shape),
                          np.where(finite, statistic, np.nan).reshape(x.shape),
                          np.where(finite, tolerance, np.nan).reshape(x.shape))

    return evaluate


def critical_distance(make_grasp: Callable[[float], Grasp], bracket=(-1000.0, 1000.0),
                      samples: int = 201, xtol: float = 1e-12) -> Threshold:
    """Critical distance r* of a grasp parametrised by r, found numerically.

    :func:`graspnb.model.search.search` on the verdicts of ``make_grasp(r)``:
    the one change between stable and unstable in ``bracket``.

    Parameters
    ----------
    make_grasp : callable
        ``r [mm] -> Grasp``, in equilibrium for every r.
    bracket : (float, float)  [mm]
        Finite.
    samples : int
        Even steps of the search grid (at least 3; the grid also has even ratios).
    xtol : float
        Relative resolution of the bisection (> 0).

    Returns
    -------
    Threshold
        ``r_star``, ``relation`` ('>' or '<') and ``uncertainty`` [mm].

    Raises
    ------
    graspnb.model.search.NoSingleChange
        If the stability does not change exactly once inside ``bracket`` (a
        ``ValueError``; its message says what the range holds).
    """
    if not callable(make_grasp):
        raise ValueError("make_grasp must be a callable r -> Grasp")
    if isinstance(bracket, (str, bytes)) or not hasattr(bracket, "__len__") or len(bracket) != 2:
        raise ValueError(f"bracket must be two numbers (low, high) [mm], got {bracket!r}")
    lo = _validate.real(bracket[0], "bracket[0]")
    hi = _validate.real(bracket[1], "bracket[1]")
    if not lo < hi:
        raise ValueError(f"bracket must be (low, high) with low < high, got {tuple(bracket)}")
    samples = _validate.count(samples, "samples", minimum=3)
    # The scale is the bracket's, in r's unit (the grasp may be in other units). Each value
    # builds its grasp in Python, so fewer points per round (more rounds) cost fewer grasps.
    found = search(grasp_family(make_grasp), (lo, hi), scale=0.5 * (hi - lo), samples=samples,
                   xtol=xtol, points=3)
    if len(found.changes) != 1:
        raise NoSingleChange(f"the stability changes {len(found.changes)} times in bracket "
                             f"{(lo, hi)}; {found.describe('r', 'mm')}")
    return found.changes[0]


def margin_curve(make_grasp: Callable[[float], Grasp], r_values) -> np.ndarray:
    """:attr:`Stability.margin` [N/mm] for each r (inf where immobilised), in one batch."""
    grasps = [make_grasp(float(v)) for v in np.ravel(r_values)]
    return assess_many(GraspArray.from_grasps(grasps)).margin


def reduced_stiffness_symbolic(K, constraint_rows=()):
    """Symbolic reduced stiffness :math:`N^T K N`; ``N`` spans the null space of the rows."""
    import sympy as sp

    if not constraint_rows:
        return K
    N = sp.Matrix.hstack(*sp.Matrix.vstack(*constraint_rows).nullspace())
    if N.shape[1] == 0:
        return sp.zeros(0, 0)
    return (N.T * K * N).applyfunc(sp.simplify)


def threshold_symbolic(K_reduced, r):
    """Exact r* of a reduced stiffness whose determinant is linear in ``r``.

    Returns
    -------
    (relation, r_star) : (str, sympy expression)
        Stable for ``r <relation> r_star``, where ``det`` grows on the stable side.
    """
    import sympy as sp

    if K_reduced.shape[0] == 0:
        raise ValueError("no degree of freedom: there is no critical distance (N/A)")
    det = sp.expand(sp.together(K_reduced.det()))
    numerator, denominator = sp.fraction(sp.cancel(det))
    if r in denominator.free_symbols:
        raise ValueError("det(K) must be polynomial in r")
    poly = sp.Poly(numerator, r)
    if poly.degree() != 1:
        raise ValueError(f"det(K) must be linear in r, it has degree {poly.degree()}")
    slope, offset = poly.all_coeffs()
    r_star = sp.factor(sp.simplify(-offset / slope))
    sign = sp.sign(sp.simplify(slope / denominator))
    if sign not in (1, -1):
        raise ValueError(f"cannot decide the sign of d det/dr = {slope / denominator}")
    return (">" if sign == 1 else "<"), r_star
