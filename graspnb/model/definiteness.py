r"""The numerical test of a verdict: is K_tot positive definite, beyond rounding?

The steps of :func:`graspnb.model.stability.assess_many`, each a function, the same in
the plane and in space: the contacts' terms about the centroid (:func:`verdict_terms`,
with terms far stiffer than the rest taken out as exact limits, :func:`_split_planar` and
:func:`_split_spatial`), the motions the rigid contacts leave free (:func:`_free_motions`),
the stiffness on them in a basis adapted to the springs (:func:`_reduced`), and the sign
of its smallest eigenvalue against a derived rounding bound (:func:`_decide`);
:func:`_spectrum` adds the eigenvalues and modes. :func:`definiteness` runs them on a
batch of grasps.

Layout: inside this module the matrix (or row) axes come first and the grasps last, on
the contiguous axis: a batch of d x d matrices has shape (d, d, m), the contacts'
transformations (d, d, n, m), the spring rows (s, d, m). Each step is then a few
operations on long arrays (``einsum`` over the small axes, the entrywise rotations of
``graspnb.model._batch.jacobi_eigh``) instead of one small matrix call per grasp, and
one grasp and many take the same path. :class:`Verdicts` has the grasps first again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._batch import BLOCK, jacobi_eigh, sum_leading
from .grasp import Grasps, _norm, congruence

_EPS = np.finfo(float).eps
#: Status codes of :func:`decide`, in this order (a subset of
#: :data:`graspnb.model.stability.STATUSES`).
_NAMES = np.array(("stable", "immobilised", "unstable", "marginal"))
_STABLE, _IMMOBILISED, _UNSTABLE, _MARGINAL = range(4)


def _frobenius(M):
    return np.sqrt(sum_leading(M**2, 2))


def _diagonal(M):
    """The diagonals of matrices (f, f, m), shape (f, m)."""
    f = M.shape[0]
    return M[np.arange(f), np.arange(f)]


def _transpose(M):
    return M.transpose(1, 0, *range(2, M.ndim))


def _lowest(values, vectors):
    """The smallest eigenvalue (m,), its eigenvector (f, m) and the next eigenvalue (m,)
    (``inf`` for f = 1), from unordered ones (f, m) and (f, f, m)."""
    f = values.shape[0]
    low = np.argmin(values, axis=0)
    first = np.take_along_axis(values, low[None], axis=0)[0]
    x = np.take_along_axis(vectors, low[None, None], axis=1)[:, 0]
    if f == 1:
        return first, x, np.full(first.shape, np.inf)
    if f == 2:
        return first, x, np.maximum(values[0], values[1])
    if f == 3:  # the median, by comparisons only
        a, b, c = values
        return first, x, np.maximum(np.minimum(a, b), np.minimum(np.maximum(a, b), c))
    return first, x, np.partition(values, 1, axis=0)[1]


#: A spring (or a preload term along one axis of a contact) this many times stiffer than
#: everything else is handled as its exact limit plus the rest (see :func:`_split_planar`
#: and :func:`_split_spatial`).
STIFF_RATIO = 1e8


@dataclass(frozen=True, eq=False)
class Terms:
    """The stiffness of every grasp about its contacts' centroid, as the verdict takes it.

    ``b`` holds rows (one per spring, contact by contact) of the displacement along the
    spring per unit motion ``(dx, dy, L dtheta)``; ``k`` their stiffness (``inf``: a
    constraint); ``G`` the sum of the remaining, preload-driven terms and ``A_G`` a bound
    on the magnitudes summed into it. ``stiff`` marks the springs far stiffer than the
    rest. ``rows`` is the number of spring rows the rank of the constraints is judged
    against: one per local axis of every contact (and per preload term taken out), the
    rows of axes with no spring in any grasp included, though ``b`` leaves them out (they
    add exactly nothing).
    """

    centroid: np.ndarray  # (m, d)
    length: np.ndarray  # (m,)
    b: np.ndarray  # (s, d, m)
    k: np.ndarray  # (s, m)
    stiff: np.ndarray  # (s, m)
    G: np.ndarray  # (d, d, m)
    A_G: np.ndarray  # (d, d, m)
    gamma: np.ndarray  # (m,)
    spring_norm: np.ndarray  # (m,)
    rows: int
    #: In space, the rotation vector per unit of the rotation coordinates, (3, 3, m);
    #: None in the plane (there it is 1 / length).
    turn: np.ndarray | None = None
    #: Each contact's local motion per unit motion in the verdict's coordinates,
    #: (d, d, n, m): row ``normal_axis`` of contact i is its compression row.
    T: np.ndarray | None = None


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


def _congruence_sum(T, K, absolute: bool = False):
    """``sum_i T_i^T K_i T_i`` over the contacts: T and K (d, d, n, m), result (d, d, m).

    With ``absolute``, of ``|K_i|`` instead. Entries of K that are zero in every contact add
    exact zeros and are left out; an entry beyond float64 takes the careful product of
    :func:`graspnb.model.grasp.congruence` (no NaN from its zeros).
    """
    if not np.isfinite(K).all():
        K = np.abs(K) if absolute else K
        return congruence(T.transpose(3, 2, 0, 1), K.transpose(3, 2, 0, 1)).sum(
            axis=1).transpose(1, 2, 0)
    d, _, n, m = K.shape
    entries = [divmod(int(e), d) for e in np.flatnonzero(np.any(K != 0, axis=(2, 3)))]
    out = np.zeros((d, d, m))
    if not entries:
        return out
    rows = sorted({p for p, _ in entries})
    # In blocks of grasps that stay in the cache (each grasp's sum is its own).
    step = max(1, BLOCK // (4 * n))
    def by_row(x):  # (p, d, n, m) -> (p n, d, m): one axis of terms to sum, in order
        return np.ascontiguousarray(x.transpose(0, 2, 1, 3)).reshape(-1, d, x.shape[-1])

    for start in range(0, m, step):
        part = slice(start, start + step)
        Tp = T[..., part]
        # The products K T, row by row, from the entries of K that are not zero everywhere.
        KT = {}
        for p, q in entries:
            Kpq = K[p, q, :, part]
            term = (np.abs(Kpq) if absolute else Kpq) * Tp[q]
            KT[p] = term if p not in KT else KT[p] + term
        out[..., part] = np.einsum("sam,sbm->abm", by_row(Tp[rows]),
                                   by_row(np.stack([KT[p] for p in rows])))
    return out


def verdict_terms(grasps: Grasps, active, shared=None) -> Terms:
    """Springs and the rest of every contact, about the centroid, in the plane or in space.

    Step 1 of :func:`graspnb.model.stability.assess_many`. The grasp gives its frame
    (``_verdict_frame``: T about the centroid in coordinates whose norm is the RMS contact
    motion, and a frame-free bound on T's entries, both (d, d, n, m)) and its contact
    terms (``_verdict_springs``); terms far stiffer than the rest are taken out as exact
    limits (:func:`_split_planar` or :func:`_split_spatial`: the terms that can grow
    without bound differ). ``shared`` (a dict, see
    :func:`graspnb.model.stability.assess_variants`) keeps what depends only on the points.
    """
    shared = {} if shared is None else shared
    if "frame" not in shared:
        shared["frame"] = grasps._verdict_frame()
    centroid, length, T, T_bar, turn = shared["frame"]
    G_local, b, k, rows = grasps._verdict_springs(T, active)
    split = _split_planar if grasps.dimension == 2 else _split_spatial
    G_local, b, k, stiff, rows = split(grasps, T, G_local, b, k, rows, active)
    G = _congruence_sum(T, G_local)
    A_G = _congruence_sum(T_bar, G_local, absolute=True)
    # Conditioning of the data: points given far from their centroid, and curvatures
    # cancelling on a concave surface, cost digits before any of this starts.
    if "far" not in shared:
        shared["far"] = 1.0 + np.max(_norm(grasps.position), axis=1) / length
    far = shared["far"]
    n = grasps.n_contacts
    gamma = (20 * n + 10) * _EPS * far * np.max(grasps.cancellation(), axis=1)
    soft = np.where(np.isinf(k) | stiff, 0.0, np.abs(k))
    spring_norm = 10 * _EPS * far * np.sqrt(sum_leading(soft * np.sum(b**2, axis=1)))
    return Terms(centroid, length, b, k, stiff, G, A_G, gamma, spring_norm, rows, turn, T)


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


def _stiff_marks(mags, fixed) -> np.ndarray:
    """:func:`stiff_terms` of terms (t, m), the grasps last.

    A term can be stiff only when the largest is :data:`STIFF_RATIO` times ``fixed`` or
    more (it beats every split the smaller ones make), so only those grasps are sorted:
    in most batches none.
    """
    stiff = np.zeros(mags.shape, dtype=bool)
    if mags.shape[0] > 1:
        some = np.flatnonzero(np.max(mags, axis=0) > STIFF_RATIO * fixed)
        if some.size:
            stiff[:, some] = stiff_terms(mags[:, some].T, fixed[some]).T
    return stiff


def _split_planar(grasps, T, G_local, b, k, rows, active):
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
    G_local, b, k, stiff, rows
        ``b`` and ``k`` with two more rows per contact where a preload term is stiff
        somewhere in the batch (its local x and theta preload terms, zero unless stiff).
    """
    _, _, n, m = T.shape
    diagonal = np.stack([G_local[0, 0], G_local[2, 2]])  # (2, n, m)
    local_rows = T[[0, 2]]  # (2, 3, n, m): the rows of the local x and theta axes
    size = np.sum(local_rows**2, axis=1)
    spring_mag = np.where(np.isinf(k), 0.0, k) * np.sum(b**2, axis=1)
    overflow = np.isinf(diagonal)
    geometric_mag = np.abs(np.where(overflow, 0.0, diagonal)) * size
    off = np.abs(G_local[0, 2]) + np.abs(G_local[2, 0]) + np.abs(G_local[0, 1])
    fixed = np.max(off * np.sqrt(size[0] * size[1]), axis=0)
    stiff = _stiff_marks(np.concatenate([spring_mag, geometric_mag.reshape(2 * n, m)]), fixed)
    s = k.shape[0]
    geometric_stiff = stiff[s:].reshape(2, n, m) | overflow
    if not geometric_stiff.any():
        return G_local, b, k, stiff[:s] & ~np.isinf(k), rows
    weights = np.where(geometric_stiff, diagonal, 0.0)
    weights = np.where(np.isneginf(weights), -np.finfo(float).max, weights)
    G_local = G_local.copy()
    G_local[0, 0] = np.where(geometric_stiff[0], 0.0, G_local[0, 0])
    G_local[2, 2] = np.where(geometric_stiff[1], 0.0, G_local[2, 2])

    def by_contact(x):  # (2, ..., n, m) -> (n * 2, ..., m), as the springs are ordered
        return np.moveaxis(x, -2, 0).reshape(2 * n, *x.shape[1:-2], m)

    b = np.concatenate([b, by_contact(local_rows)])
    k = np.concatenate([k, by_contact(weights)])
    stiff = np.concatenate([stiff[:s], by_contact(geometric_stiff)]) & ~np.isinf(k)
    return G_local, b, k, stiff, rows + 2 * n


def _split_spatial(grasps, T, G_local, b, k, rows, active):
    r"""Springs and rolling terms far stiffer than the rest, taken out as exact limits.

    As in the plane (:func:`_split_planar`). Of a contact's preload terms only
    the rolling block :math:`\mathbf{K}_{rr} = F_{n0}\mathbf{J}\mathbf{P}\mathbf{J}^T`
    (:math:`\mathbf{P}` the relative compliance) is unbounded: a flat finger on a nearly
    flat face rolls with stiffness :math:`F_{n0}\rho_B`. With :math:`\mathbf{P}`'s
    eigenvalues :math:`p_1 \ge p_2` (:math:`p_2 = \det\mathbf{P}/p_1`, exactly) and
    directions :math:`q_1, q_2`, a term :math:`F_{n0} p_1` that is
    :data:`STIFF_RATIO` times every other term becomes a signed
    spring along its row :math:`(0, \mathbf{J}q_1, 0)^T\mathbf{T}_i`, and the block keeps
    :math:`F_{n0} p_2 (\mathbf{J}q_2)(\mathbf{J}q_2)^T`, so the two never meet in a sum.
    """
    _, _, n, m = T.shape
    preload = np.where(active, grasps.preload, 0.0).T  # (n, m)
    spring_mag = np.where(np.isinf(k), 0.0, k) * np.sum(b**2, axis=1)
    rows_size = {}

    def size(i):  # |row i of T|^2, (n, m)
        if i not in rows_size:
            rows_size[i] = np.sum(T[i] ** 2, axis=0)
        return rows_size[i]

    # The largest of the other preload terms, each by its rows' sizes (the entries that are
    # zero in every contact count nothing).
    rough = np.zeros((n, m))
    for i in range(6):
        for j in range(6):
            if 3 <= i < 5 and 3 <= j < 5 or not G_local[i, j].any():
                continue
            rough = np.maximum(rough, np.abs(G_local[i, j]) * np.sqrt(size(i) * size(j)))
    fixed = np.max(rough, axis=0)
    # The rolling terms need P's eigen-decomposition only where one can be stiff (the
    # largest term beats STIFF_RATIO times fixed): elsewhere a bound of them is enough.
    with np.errstate(invalid="ignore"):
        top = np.maximum(np.max(spring_mag, axis=0, initial=0.0),
                         np.max(_rolling_bound(grasps, T, preload), axis=0))
        some = np.flatnonzero(~(top <= STIFF_RATIO * fixed))
    springs = np.zeros(k.shape, dtype=bool)
    if some.size == 0:
        return G_local, b, k, springs, rows
    p1, Jq2, row, weight, geometric_mag = _rolling_terms(grasps, T, preload, some)
    overflow = np.isinf(weight)
    marks = stiff_terms(np.concatenate([spring_mag[:, some], geometric_mag]).T, fixed[some]).T
    springs[:, some] = marks[:n] & ~np.isinf(k[:, some])
    geometric = marks[n:] | overflow
    if not geometric.any():
        return G_local, b, k, springs, rows
    with np.errstate(invalid="ignore", divide="ignore"):
        p2 = np.where(p1 > 0, grasps.relative_compliance_det()[some].T / np.where(p1 > 0, p1,
                                                                                  1.0), 0.0)
    kept = (preload[:, some] * p2) * Jq2[:, None] * Jq2[None, :]
    G_local = G_local.copy()
    G_local[3:5, 3:5, :, some] = np.where(geometric, kept, G_local[3:5, 3:5, :, some])
    extra_rows, extra_k = np.zeros((n, 6, m)), np.zeros((n, m))
    extra_rows[..., some] = np.where(geometric[:, None], row.transpose(1, 0, 2), 0.0)
    extra_k[:, some] = np.where(geometric, weight, 0.0)
    extra_stiff = np.zeros((n, m), dtype=bool)
    extra_stiff[:, some] = geometric & ~overflow
    return (G_local, np.concatenate([b, extra_rows]), np.concatenate([k, extra_k]),
            np.concatenate([springs, extra_stiff]), rows + n)


def _rolling_terms(grasps, T, preload, some):
    """Each contact's largest rolling term, for the grasps ``some`` (see :func:`_split_spatial`).

    Returns ``p1`` (the larger eigenvalue of P), ``J q2`` (2, n, m_some), the term's row
    (6, n, m_some), its weight ``F p1`` (``inf`` past the largest float) and magnitude.
    """
    P = grasps.relative_compliance()[some].transpose(2, 3, 1, 0)  # (2, 2, n, m_some)
    a, d = P[0, 0], P[1, 1]
    c = 0.5 * (P[0, 1] + P[1, 0])
    # Halves first: entries near the largest float must not overflow in a sum.
    diff = 0.5 * a - 0.5 * d
    half = np.hypot(diff, c)
    p1 = 0.5 * a + 0.5 * d + half
    # The eigenvector of p1 from whichever row is the larger (stable for any split).
    first = np.abs(diff + half) >= np.abs(half - diff)
    q = np.where(first, np.stack([diff + half, c]), np.stack([c, half - diff]))
    norm = np.hypot(q[0], q[1])  # no squares: entries may be huge
    q = np.where(norm > 0, q / np.where(norm > 0, norm, 1.0), np.array([1.0, 0.0])[:, None, None])
    Jq1 = np.stack([-q[1], q[0]])  # J q1
    Jq2 = np.stack([-Jq1[1], Jq1[0]])
    row = Jq1[0] * T[3][..., some] + Jq1[1] * T[4][..., some]  # (0, J q1, 0)^T T_i
    with np.errstate(over="ignore"):
        weight = preload[:, some] * p1  # inf past the largest float: that roll is a constraint
    magnitude = np.where(np.isinf(weight), 0.0, np.abs(weight)) * np.sum(row**2, axis=0)
    return p1, Jq2, row, weight, magnitude


def _rolling_bound(grasps, T, preload):
    """An upper bound (n, m) of the magnitudes of :func:`_rolling_terms`, from P's entries.

    ``p1`` is at most ``|P_11| + |P_22| + |P_12|`` and ``|row|^2`` at most ``|T_3|^2 +
    |T_4|^2`` (``J q1`` is a unit vector); 1 % more covers their rounding.
    """
    X = grasps.kinematics()
    P11, P22, P12 = X[..., 0, 3].T, -X[..., 1, 2].T, 0.5 * (X[..., 1, 3].T - X[..., 0, 2].T)
    with np.errstate(over="ignore", invalid="ignore"):
        return 1.01 * np.abs(preload) * (np.abs(P11) + np.abs(P22) + np.abs(P12)) * (
            np.sum(T[3] ** 2, axis=0) + np.sum(T[4] ** 2, axis=0))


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
    constraints ``b . q = 0``. Returns ``dof`` (m,) and a basis ``V`` (d, d, m) with the
    free motions first (d = 3 in the plane, 6 in space), or None where no grasp has a
    constraint (the identity).
    """
    b, k = terms.b, terms.k
    _, d, m = b.shape
    rigid = np.isinf(k)
    dof = np.full(m, d)
    constrained = np.flatnonzero(rigid.any(axis=0))  # most grasps of a survey have none
    if constrained.size == 0:
        return dof, None
    V = np.zeros((d, d, m))
    V[np.arange(d), np.arange(d)] = 1.0
    C = np.where(rigid[:, None, constrained], b[:, :, constrained], 0.0).transpose(2, 0, 1)
    sv, Vt = _right_svd(C)
    top = sv[:, 0]
    rank_tol = max(100 * _EPS, 10.0 * np.sqrt(max(terms.rows, d)) * equilibrium_tolerance)
    dof[constrained] = d - np.sum(sv > rank_tol * top[:, None], axis=1)
    V[:, :, constrained] = Vt[:, ::-1].transpose(2, 1, 0)
    return dof, V


def _part(array, g):
    """The grasps ``g`` (None: all) of an array with the grasps last."""
    return array if g is None else array[..., g]


def _reduced(terms: Terms, g, Y, shared=None):
    """Stiffness on the free motions ``Y`` (d, f, m_g) of grasps ``g`` (step 3).

    ``g`` None is every grasp, ``Y`` None the identity (no constraint). Returns the basis
    W (d, f, m_g; columns: motions about the centroid, orthonormal), the stiffness K in
    it [N/mm], the magnitudes A of the terms summed into K, the weighted spring rows S and
    the asymmetric part left by inexact balance.
    """
    b, k, stiff = _part(terms.b, g), _part(terms.k, g), _part(terms.stiff, g)
    soft = np.where(np.isinf(k) | stiff, 0.0, k)
    root_k = np.sqrt(soft)[:, None]
    f = b.shape[1] if Y is None else Y.shape[1]
    key = ("basis", f)
    any_stiff = stiff.any()
    reuse = (shared is not None and not any_stiff and key in shared
             and _same_rows(shared[key][0], g) and np.array_equal(shared[key][1], k))
    if reuse:  # the same springs on the same free motions: the same basis
        W, S, stiff_part, stiff_bound, stiff_columns = shared[key][2:]
    elif not any_stiff:
        # A basis adapted to the springs: the right singular vectors of the weighted
        # rows B. Their products with the rows are formed before squaring, so a soft
        # motion among very stiff springs keeps its digits (error k u^2, not k u).
        # The eigenvectors of B^T B are as accurate (to u) wherever each squared
        # singular value is either negligible or well above u times the largest; only
        # grasps with a spring scale in between pay for the SVD.
        B = root_k * (b if Y is None else np.einsum("sim,ifm->sfm", b, Y))
        gram, Ws = jacobi_eigh(np.einsum("sim,sjm->ijm", B, B), order=False)
        ratio = gram / np.maximum(np.max(gram, axis=0), np.finfo(float).tiny)
        between = np.flatnonzero(np.any((ratio > 1e-15) & (ratio < 1e-6), axis=0))
        if between.size:
            Ws[:, :, between] = _right_svd(B[:, :, between].transpose(2, 0, 1))[1].transpose(
                2, 1, 0)
        W = Ws if Y is None else np.einsum("ikm,kjm->ijm", Y, Ws)
        stiff_part = stiff_bound = 0.0
        stiff_columns = np.zeros(W.shape[1:], dtype=bool)
        S = root_k * np.einsum("sim,ijm->sjm", b, W)
        if shared is not None:
            shared[key] = (g, k, W, S, stiff_part, stiff_bound, stiff_columns)
    else:
        # The stiff rows' range R and null space N within Y: their stiffness is summed
        # on R only, so it never meets the soft terms on N (see _split_planar).
        C = np.where(stiff[:, None], b if Y is None else np.einsum("sim,ifm->sfm", b, Y), 0.0)
        sv, Qt = _right_svd(C.transpose(2, 0, 1))
        Q = Qt.transpose(2, 1, 0)
        W = Q if Y is None else np.einsum("ikm,kjm->ijm", Y, Q)
        # The rank of the stiff rows on the free motions, relative to the rows themselves
        # (not only to their projections): a stiff row that the constraints leave no part
        # of projects to the rounding of Y, which its stiffness must not amplify. Without
        # constraints (Y the identity) the largest singular value is the larger one.
        size = np.max(np.where(stiff, np.sqrt(np.sum(b**2, axis=1)), 0.0), axis=0)
        top = np.maximum(np.maximum(sv[:, 0], size), np.finfo(float).tiny)
        stiff_columns = (sv > 1e-12 * top[:, None]).T
        R = stiff_columns[None, :] & stiff_columns[:, None]
        rows = np.where(stiff[:, None], np.einsum("sim,ijm->sjm", b, W), 0.0)
        w = np.where(stiff, k, 0.0)
        stiff_part = np.where(R, np.einsum("sm,sim,sjm->ijm", w, rows, rows), 0.0)
        stiff_bound = np.where(R, np.einsum("sm,sim,sjm->ijm", np.abs(w), np.abs(rows),
                                            np.abs(rows)), 0.0)
        S = root_k * np.einsum("sim,ijm->sjm", b, W)
    Gw = np.einsum("aim,ajm->ijm", W, np.einsum("abm,bjm->ajm", _part(terms.G, g), W))
    K = (np.einsum("sim,sjm->ijm", S, S) + 0.5 * (Gw + _transpose(Gw))) + stiff_part
    skew = 0.5 * (Gw - _transpose(Gw))  # a net force left by inexact balance
    absW, absS = np.abs(W), np.abs(S)
    A = (np.einsum("sim,sjm->ijm", absS, absS) + np.einsum(
        "aim,ajm->ijm", absW, np.einsum("abm,bjm->ajm", _part(terms.A_G, g), absW))
        + stiff_bound)
    return W, K, A, S, skew, stiff_columns


def _same_rows(a, b) -> bool:
    return (a is None and b is None) or (a is not None and b is not None
                                         and np.array_equal(a, b))


def _decide(terms: Terms, g, K, A, S, skew, stiff_columns, spectrum: bool = False):
    """The sign of the smallest eigenvalue and its rounding bound (step 4).

    Returns the smallest eigenvalue of the equilibrated D K D (``relative_margin``)
    and its bound (``tolerance``), shape (m_g,) each, and with ``spectrum`` the
    eigenvalues and eigenvectors of K, unordered (for :func:`_spectrum`; both
    eigenproblems in one call of ``graspnb.model._batch.jacobi_eigh``, each grasp's
    its own).
    """
    f, _, m = K.shape
    eps = _part(terms.spring_norm, g)
    column = np.sqrt(sum_leading(S**2))
    E = (_part(terms.gamma, g) * A + eps * (column[:, None] + column[None, :]) + eps**2)
    diagonal = _diagonal(A) + eps**2
    row = np.max(A, axis=1)
    scale = np.where(diagonal > 0, diagonal, row)
    # A motion that nothing resists (free to slide along frictionless fingers) has
    # only rounding in its row; scaling that up to 1 would swamp every other motion,
    # so no scale goes below the working precision of the largest (of the motions that
    # no stiff term touches: those are resolved apart, see _split_planar).
    soft_scale = np.where(stiff_columns & ~np.all(stiff_columns, axis=0), 0.0, scale)
    floor = _EPS * np.max(soft_scale, axis=0)
    scale = np.maximum(scale, floor)
    d = 1.0 / np.sqrt(np.where(scale > 0, scale, 1.0))
    dd = d[:, None] * d[None, :]
    if spectrum:
        values, vectors = jacobi_eigh(np.concatenate([dd * K, K], axis=-1), order=False)
        low, x, second = _lowest(values[:, :m], vectors[..., :m])
        eigen = values[:, m:], vectors[..., m:]
    else:
        low, x, second = _lowest(*jacobi_eigh(dd * K, order=False))
        eigen = None
    # Perturbation bound of the smallest eigenvalue: |x|^T |E| |x| to first order,
    # plus |E|^2 / gap (Weyl's |E| when the gap is too small). Errors in a coupling
    # between a soft and a stiff motion enter only at second order.
    E_hat = dd * E + 10 * _EPS * dd * A
    size = _frobenius(E_hat)
    x0 = np.abs(x)
    first = np.einsum("im,ijm,jm->m", x0, E_hat, x0)
    gap = second - low
    bound = np.where(size < 0.5 * gap, first + size**2 / np.where(gap > 0, gap, 1.0), size)
    return low, bound + _frobenius(dd * skew), eigen


def _spectrum(terms: Terms, g, W, values, vectors):
    """Eigenvalues [N/mm] of K (f, m_g), ascending, and its modes about O (d, f, m_g)
    (step 5), from K's eigenvalues and eigenvectors in any order.

    Jacobi (``graspnb.model._batch.jacobi_eigh``) keeps the small eigenvalues of a
    graded matrix (soft among very stiff springs), which LAPACK loses.
    """
    index = np.argsort(values, axis=0)
    w = np.take_along_axis(values, index, axis=0)
    vectors = np.take_along_axis(vectors, index[None], axis=1)
    modes_c = np.einsum("ikm,kjm->ijm", W, vectors)
    # Motions (translations, L * rotations) about the centroid: (dx, dy, L dtheta) in the
    # plane, (dx, dy, dz, L dphi) in space.
    d = modes_c.shape[0]
    move, turn = (slice(0, 2), slice(2, 3)) if d == 3 else (slice(0, 3), slice(3, 6))
    # An eigenvector's sign is arbitrary: turn each mode so that its largest rotation (or,
    # for a translation, its largest component) is positive, and drop -0.
    big, largest = _largest(modes_c[turn]), _largest(modes_c[move])
    lead = np.where(np.abs(big) > 1e-9, big, largest)
    modes_c = modes_c * np.where(lead < 0, -1.0, 1.0) + 0.0
    # Back to motions about O: the rotation is (L phi) / L; O moves by phi x (O - c).
    centroid = terms.centroid if g is None else terms.centroid[g]
    if terms.turn is None:
        phi = modes_c[turn] / _part(terms.length, g)
        shift = np.stack([phi[0] * centroid[:, 1], -phi[0] * centroid[:, 0]])
    else:
        phi = np.einsum("ijm,jfm->ifm", _part(terms.turn, g), modes_c[turn])
        shift = -np.cross(phi, centroid.T[:, None, :], axis=0)
    modes = np.concatenate([modes_c[move] + shift, phi]) + 0.0
    return w, modes


def _largest(x):
    """The entry of largest magnitude along the first axis (the first of equal ones)."""
    out = x[0]
    for part in x[1:]:
        out = np.where(np.abs(part) > np.abs(out), part, out)
    return out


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
    _, d, m = terms.b.shape
    dof, V = _free_motions(terms, equilibrium_tolerance)
    code = np.full(m, _IMMOBILISED)
    margin = np.full(m, np.inf)
    low = np.full(m, np.inf)
    tolerance = np.zeros(m)
    values = np.full((m, d), np.nan)
    modes = np.full((m, d, d), np.nan)
    for f in range(1, d + 1):
        g = np.flatnonzero(dof == f)
        if g.size == 0:
            continue
        Y = None if V is None else V[:, :f, g]
        if g.size == m:
            g = None  # every grasp: no copies
        W, K, A, S, skew, stiff_columns = _reduced(terms, g, Y, shared)
        at = slice(None) if g is None else g
        low[at], tolerance[at], eigen = _decide(terms, g, K, A, S, skew, stiff_columns,
                                                spectrum)
        if spectrum:
            w, mode = _spectrum(terms, g, W, *eigen)
            values[at, :f] = w.T
            modes[at, :, :f] = mode.transpose(2, 0, 1)
            margin[at] = w[0]
        else:
            margin[at] = np.nan
        code[at] = np.where(low[at] > tolerance[at], _STABLE,
                            np.where(low[at] < -tolerance[at], _UNSTABLE, _MARGINAL))
    return Verdicts(_NAMES[code], dof, margin, low, tolerance, values, modes)
