r"""The numerical test of a verdict: is K_tot positive definite, beyond rounding?

The steps of :func:`graspnb.model.stability.assess_many`, each a function, the same in
the plane and in space: the contacts' terms about the centroid (:func:`verdict_terms`,
with terms far stiffer than the rest taken out as exact limits, :func:`_split_planar` and
:func:`_split_spatial`), the motions the rigid contacts leave free (:func:`_free_motions`),
the stiffness on them in a basis adapted to the springs (:func:`_reduced`), and the sign
of its smallest eigenvalue against a derived rounding bound (:func:`_decide`);
:func:`_spectrum` adds the eigenvalues and modes. :func:`definiteness` runs them on a
batch of grasps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .grasp import Grasps, _norm, congruence

_EPS = np.finfo(float).eps
_J = np.array([[0.0, -1.0], [1.0, 0.0]])


def _frobenius(M):
    return np.sqrt(np.sum(M**2, axis=(-2, -1)))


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
#: everything else is handled as its exact limit plus the rest (see :func:`_split_planar`
#: and :func:`_split_spatial`).
STIFF_RATIO = 1e8


@dataclass(frozen=True, eq=False)
class Terms:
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
    #: In space, the rotation vector per unit of the rotation coordinates, (m, 3, 3);
    #: None in the plane (there it is 1 / length).
    turn: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class Verdicts:
    """The second-order test of every grasp.

    The fields of :class:`graspnb.model.stability.StabilityArray`, before the unloaded
    contacts are taken into account.
    """

    status: np.ndarray
    dof: np.ndarray
    margin: np.ndarray
    relative_margin: np.ndarray
    tolerance: np.ndarray
    eigenvalues: np.ndarray
    modes: np.ndarray


def verdict_terms(grasps: Grasps, active, shared=None) -> Terms:
    """Springs and the rest of every contact, about the centroid, in the plane or in space.

    Step 1 of :func:`graspnb.model.stability.assess_many`. The grasp gives its frame
    (``_verdict_frame``: T about the centroid in coordinates whose norm is the RMS contact
    motion, and a frame-free bound on T's entries) and its contact terms
    (``_verdict_springs``); terms far stiffer than the rest are taken out as exact limits
    (:func:`_split_planar` or :func:`_split_spatial`: the terms that can grow without
    bound differ). ``shared`` (a dict, see :func:`graspnb.model.stability.assess_variants`)
    keeps what depends only on the points.
    """
    shared = {} if shared is None else shared
    if "frame" not in shared:
        shared["frame"] = grasps._verdict_frame()
    centroid, length, T, T_bar, turn = shared["frame"]
    G_local, b, k = grasps._verdict_springs(T, active)
    split = _split_planar if grasps.dimension == 2 else _split_spatial
    G_local, b, k, stiff = split(grasps, T, G_local, b, k, active)
    G = congruence(T, G_local).sum(axis=1)
    A_G = congruence(T_bar, np.abs(G_local)).sum(axis=1)
    # Conditioning of the data: points given far from their centroid, and curvatures
    # cancelling on a concave surface, cost digits before any of this starts.
    n = grasps.n_contacts
    far = 1.0 + np.max(_norm(grasps.position), axis=1) / length
    gamma = (20 * n + 10) * _EPS * far * np.max(grasps.cancellation(), axis=1)
    soft = np.where(np.isinf(k) | stiff, 0.0, np.abs(k))
    spring_norm = 10 * _EPS * far * np.sqrt(np.sum(soft * np.sum(b**2, axis=-1), axis=1))
    return Terms(centroid, length, T, b, k, stiff, G, A_G, gamma, spring_norm, turn)


def stiff_terms(mags, fixed) -> np.ndarray:
    """Which terms are far stiffer than all the rest, shape (m, s) of bool.

    ``mags`` (m, s) are the terms' magnitudes, ``fixed`` (m,) the largest of the terms
    that cannot be split off. A term is stiff when it and every term above it is
    :data:`STIFF_RATIO` times the next one (or ``fixed``), or more.
    """
    m = mags.shape[0]
    stiff = np.zeros(mags.shape, dtype=bool)
    if mags.shape[1] > 1:
        order = np.argsort(-mags, axis=1)
        M = np.take_along_axis(mags, order, axis=1)
        rest = np.maximum(np.concatenate([M[:, 1:], np.zeros((m, 1))], axis=1), fixed[:, None])
        split = (M > STIFF_RATIO * rest) & (M > 0)
        # The lowest valid split: every term above it is stiff.
        last = np.where(split.any(axis=1), M.shape[1] - 1 - np.argmax(split[:, ::-1], axis=1),
                        -1)
        ranks = np.empty_like(order)
        np.put_along_axis(ranks, order, np.arange(M.shape[1])[None, :], axis=1)
        stiff = ranks <= last[:, None]
    return stiff


def _split_planar(grasps, T, G_local, b, k, active):
    """Take springs and preload terms far stiffer than the rest out of the sum (the plane).

    A spring of stiffness 1e100 among ones of 30 N/mm, or the turn of a tip of radius
    1e30 mm (its preload term :math:`F_{n0}/(K_A + K_B)` about the contact), cannot be
    summed with the rest in floating point: the soft motions lose every digit. Such a
    term (``STIFF_RATIO`` times every other term, or more) is kept as a spring of its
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
    stiff = stiff_terms(mags, fixed)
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


def _split_spatial(grasps, T, G_local, b, k, active):
    r"""Springs and rolling terms far stiffer than the rest, taken out as exact limits.

    As in the plane (:func:`_split_planar`). Of a contact's preload terms only
    the rolling block :math:`\mathbf{K}_{rr} = F_{n0}\mathbf{J}\mathbf{P}\mathbf{J}^T`
    (:math:`\mathbf{P}` the relative compliance) is unbounded: a flat finger on a nearly
    flat face rolls with stiffness :math:`F_{n0}
ho_B`. With :math:`\mathbf{P}`'s
    eigenvalues :math:`p_1 \ge p_2` (:math:`p_2 = \det\mathbf{P}/p_1`, exactly) and
    directions :math:`q_1, q_2`, a term :math:`F_{n0} p_1` that is
    :data:`STIFF_RATIO` times every other term becomes a signed
    spring along its row :math:`(0, \mathbf{J}q_1, 0)^T\mathbf{T}_i`, and the block keeps
    :math:`F_{n0} p_2 (\mathbf{J}q_2)(\mathbf{J}q_2)^T`, so the two never meet in a sum.
    """
    m, n = k.shape
    preload = np.where(active, grasps.preload, 0.0)
    spring_mag = np.where(np.isinf(k), 0.0, k) * np.sum(b**2, axis=-1)
    P = grasps.relative_compliance()
    a, d = P[..., 0, 0], P[..., 1, 1]
    c = 0.5 * (P[..., 0, 1] + P[..., 1, 0])
    # Halves first: entries near the largest float must not overflow in a sum.
    diff = 0.5 * a - 0.5 * d
    half = np.hypot(diff, c)
    p1 = 0.5 * a + 0.5 * d + half
    # The eigenvector of p1 from whichever row is the larger (stable for any split).
    first = np.abs(diff + half) >= np.abs(half - diff)
    q = np.where(first[..., None], np.stack([diff + half, c], -1),
                 np.stack([c, half - diff], -1))
    norm = np.hypot(q[..., 0], q[..., 1])[..., None]  # no squares: entries may be huge
    q = np.where(norm > 0, q / np.where(norm > 0, norm, 1.0), np.array([1.0, 0.0]))
    Jq1 = q @ _J.T
    Jq2 = np.stack([-Jq1[..., 1], Jq1[..., 0]], axis=-1)
    local_row = np.zeros((m, n, 6))
    local_row[..., 3:5] = Jq1
    row = np.einsum("mnk,mnkj->mnj", local_row, T)
    with np.errstate(over="ignore"):
        weight = preload * p1  # inf past the largest float: then that roll is a constraint
    overflow = np.isinf(weight)
    geometric_mag = np.where(overflow, 0.0, np.abs(weight)) * np.sum(row**2, axis=-1)
    rows_size = np.sum(T**2, axis=-1)
    rest = G_local.copy()
    rest[..., 3:5, 3:5] = 0.0
    rough = np.max(np.abs(rest) * np.sqrt(rows_size[..., :, None] * rows_size[..., None, :]),
                   axis=(-2, -1))
    mags = np.concatenate([spring_mag, geometric_mag], axis=1)
    marks = stiff_terms(mags, np.max(rough, axis=1))
    springs, geometric = marks[:, :n] & ~np.isinf(k), marks[:, n:] | overflow
    if not geometric.any():
        return G_local, b, k, springs
    with np.errstate(invalid="ignore", divide="ignore"):
        p2 = np.where(p1 > 0, grasps.relative_compliance_det() / np.where(p1 > 0, p1, 1.0), 0.0)
    kept = (preload * p2)[..., None, None] * Jq2[..., :, None] * Jq2[..., None, :]
    G_local = G_local.copy()
    G_local[..., 3:5, 3:5] = np.where(geometric[..., None, None], kept, G_local[..., 3:5, 3:5])
    return (G_local, np.concatenate([b, np.where(geometric[..., None], row, 0.0)], axis=1),
            np.concatenate([k, np.where(geometric, weight, 0.0)], axis=1),
            np.concatenate([springs, geometric & ~overflow], axis=1))


def _right_svd(C):
    """Singular values (m, f) and right singular vectors (m, f, f) of C (m, s, f).

    Without the left ones: their s x s matrices (s rows: a few per contact) would grow as
    the square of the contact count (10,000 contacts: GBs per grasp).
    """
    m, s, f = C.shape
    if s < f:
        C = np.concatenate([C, np.zeros((m, f - s, f))], axis=1)
    _, sv, Vt = np.linalg.svd(C, full_matrices=False)
    return sv, Vt


def _free_motions(terms: Terms, equilibrium_tolerance: float):
    """First-order degrees of freedom left by the constraints.

    Step 2 of :func:`graspnb.model.stability.assess_many`. Rigid springs are first-order
    constraints ``b . q = 0``. Returns ``dof`` (m,) and a basis ``V`` (m, d, d) with the
    free motions first (d = 3 in the plane, 6 in space).
    """
    b, k = terms.b, terms.k
    m, _, d = b.shape
    rigid = np.isinf(k)
    C = np.where(rigid[..., None], b, 0.0)
    if C.shape[1] < d:
        C = np.concatenate([C, np.zeros((m, d - C.shape[1], d))], axis=1)
    dof = np.full(m, d)
    V = np.broadcast_to(np.eye(d), (m, d, d)).copy()
    constrained = np.flatnonzero(rigid.any(axis=1))  # most grasps of a survey have none
    if constrained.size:
        sv, Vt = _right_svd(C[constrained])
        top = sv[:, 0]
        rank_tol = max(100 * _EPS, 10.0 * np.sqrt(C.shape[1]) * equilibrium_tolerance)
        dof[constrained] = d - np.sum(sv > rank_tol * top[:, None], axis=1)
        V[constrained] = np.swapaxes(Vt, 1, 2)[:, :, ::-1]
    return dof, V


def _reduced(terms: Terms, g, Y, shared=None):
    """Stiffness on the free motions ``Y`` (d, f) of grasps ``g`` (step 3).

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
            Ws[between] = np.swapaxes(_right_svd(B[between])[1], 1, 2)
        W = Y @ Ws
        stiff_part = stiff_bound = 0.0
        stiff_columns = np.zeros(W.shape[::2], dtype=bool)
        S = root_k[..., None] * (b @ W)
        if shared is not None:
            shared[key] = (g, k, W, S, stiff_part, stiff_bound, stiff_columns)
    else:
        # The stiff rows' range R and null space N within Y: their stiffness is summed
        # on R only, so it never meets the soft terms on N (see _split_planar).
        C = np.where(stiff[..., None], b @ Y, 0.0)
        sv, Qt = _right_svd(C)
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


def _decide(terms: Terms, g, K, A, S, skew, stiff_columns):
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
    # no stiff term touches: those are resolved apart, see _split_planar).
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


def _spectrum(terms: Terms, g, K, W):
    """Eigenvalues [N/mm] of K and its modes about O (step 5)."""
    w, vectors = np.linalg.eigh(K)
    # LAPACK loses the small eigenvalues of a graded matrix (soft among very stiff
    # springs); Jacobi keeps them. Only those grasps pay for it.
    diag = np.abs(np.diagonal(K, axis1=1, axis2=2))
    graded = np.max(diag, axis=1) / 1e4 > np.maximum(np.min(diag, axis=1), 1e-300)
    if graded.any():
        w[graded], vectors[graded] = _jacobi_eigh(K[graded])
    modes_c = W @ vectors
    # Motions (translations, L * rotations) about the centroid: (dx, dy, L dtheta) in the
    # plane, (dx, dy, dz, L dphi) in space.
    d = modes_c.shape[1]
    move, turn = (slice(0, 2), slice(2, 3)) if d == 3 else (slice(0, 3), slice(3, 6))
    # An eigenvector's sign is arbitrary: turn each mode so that its largest rotation (or,
    # for a translation, its largest component) is positive, and drop -0.
    rot = modes_c[:, turn]
    big = np.take_along_axis(rot, np.argmax(np.abs(rot), axis=1)[:, None], axis=1)[:, 0]
    largest = np.take_along_axis(modes_c[:, move], np.argmax(np.abs(modes_c[:, move]),
                                                             axis=1)[:, None], axis=1)[:, 0]
    lead = np.where(np.abs(big) > 1e-9, big, largest)
    modes_c = modes_c * np.where(lead < 0, -1.0, 1.0)[:, None, :] + 0.0
    # Back to motions about O: the rotation is (L phi) / L; O moves by phi x (O - c).
    centroid, length = terms.centroid[g], terms.length[g]
    phi = (modes_c[:, turn] / length[:, None, None] if terms.turn is None
           else terms.turn[g] @ modes_c[:, turn])
    if d == 3:
        shift = np.stack([phi[:, 0] * centroid[:, 1:2], -phi[:, 0] * centroid[:, 0:1]], axis=1)
    else:
        shift = -np.cross(phi, centroid[:, :, None], axis=1)
    modes = np.concatenate([modes_c[:, move] + shift, phi], axis=1) + 0.0
    return w, modes


def definiteness(grasps: Grasps, active, spectrum: bool = True,
                  shared=None) -> Verdicts:
    """Second-order test of every grasp with only the contacts where ``active`` (m, n).

    See :func:`graspnb.model.stability.assess_many` for the method; each step is a
    function above. Without
    ``spectrum`` the eigenvalues and modes are left ``nan`` (the verdict alone).
    """
    return decide(verdict_terms(grasps, active, shared), grasps.equilibrium_tolerance, spectrum,
                  shared)


def decide(terms: Terms, equilibrium_tolerance: float, spectrum: bool = True,
           shared=None) -> Verdicts:
    """Steps 2 to 5 on the terms of a batch of grasps, planar (d = 3) or spatial (d = 6)."""
    m, _, d = terms.b.shape
    dof, V = _free_motions(terms, equilibrium_tolerance)
    status = np.full(m, "immobilised", dtype=object)
    margin = np.full(m, np.inf)
    low = np.full(m, np.inf)
    tolerance = np.zeros(m)
    values = np.full((m, d), np.nan)
    modes = np.full((m, d, d), np.nan)
    for f in range(1, d + 1):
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
    return Verdicts(status.astype(str), dof, margin, low, tolerance, values, modes)
