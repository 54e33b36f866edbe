r"""Contacts without preload, decided exactly: one-sided springs, one-sided constraints.

A contact at zero preload pushes only while it is pressed. A spring of stiffness
:math:`k` along the normal row :math:`b` (the object's displacement at the contact along
the finger's force, per unit motion q, in the verdict's coordinates) stores
:math:`\tfrac12 k \max(0, -b\cdot q)^2`: it is pressed when :math:`b\cdot q < 0`. A rigid
contact at zero preload allows :math:`b\cdot q \ge 0` (the object leaves it, or slides or
rolls on it) and nothing else. The energy of the grasp to second order is then

.. math::
   \begin{aligned}
   E(q) = {}& \tfrac12 q^T \mathbf{K}_L q \\
   &+ \sum_{i\ \mathrm{unloaded}} \tfrac12 k_i \max(0, -b_i\cdot q)^2 ,
   \end{aligned}

on the cone of motions that the rigid unloaded contacts allow (:math:`\mathbf{K}_L`: the
loaded contacts, with their rigid contacts as two-sided constraints, as in the linear
test). E is piecewise quadratic: on each *piece* (a set P of the unloaded springs pressed)
it is the quadratic form :math:`Q_P = \mathbf{K}_L + \sum_{i\in P} k_i b_i b_i^T` on a
polyhedral cone. The grasp is stable when E is positive on the unit sphere of its cone,
unstable when it is negative somewhere there; its **margin** is the minimum of E's form
on that sphere (the norm is the RMS contact motion, as everywhere in the verdict): the
smallest stiffness of the grasp along any motion it can make.

**The exact minimum** (:func:`piecewise`). The minimum of a quadratic form on a
polyhedral cone's unit sphere lies in the relative interior of one face of the cone (the
motions on which some constraints hold with equality), and there it is the smallest
eigenvalue of the form restricted to the face's subspace, with its eigenvector. So every
*face* is enumerated: each unloaded spring pressed, free or touching (:math:`b\cdot q = 0`),
each unloaded rigid contact free or touching, fewer touching than there are free motions.
A face is a linear test of its own (the touching contacts as constraints, the pressed
springs as two-sided springs), decided by :func:`graspnb.model.definiteness.decide` with
its rounding bound; its least stiff motion is a *candidate* when it (or its opposite)
satisfies the face's inequalities. The grasp is stable when every candidate is stable
beyond rounding, unstable when a candidate that holds its inequalities to rounding is
unstable beyond rounding, and otherwise marginal; its margin is the least candidate.
Where no face has a candidate the cone is only the origin: the unloaded rigid contacts
immobilise the grasp to first order (checked by a linear programme).

**Second order** (:func:`second_order`). Where that minimum is zero because the grasp has
no stiffness at all on the motions its rigid contacts leave free to first order (every
contact rigid and without preload, say), the curvature of the contacts decides (Rimon and
Burdick): contact forces :math:`\lambda \ge 0` that balance (:math:`\sum\lambda_j b_j = 0`)
make the preload-driven stiffness :math:`\mathbf{G}(\lambda) = \sum_j \lambda_j
\mathbf{G}_j` (:math:`\mathbf{G}_j` the contact's preload term at 1 N). If some balance
makes it positive definite on the first-order free motions, no motion keeps every contact
without pressing it: the grasp is *immobilised at second order*. The best balance
maximises the smallest eigenvalue of :math:`\mathbf{G}(\lambda)` there, a concave function
of :math:`\lambda` on a polytope (:math:`\sum\lambda = 1` N); it is found by Kelley's
cutting planes, each a small linear programme whose value bounds the maximum from above,
so the optimum is certified to the rounding bound. Otherwise the motions that no balance
holds are counted, and the grasp is marginal (the best is zero to rounding) or unstable
(negative: every balance of contact forces would push the object away along a motion).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass

import numpy as np

from .definiteness import Terms, decide, verdict_terms
from .grasp import Grasps, congruence

_EPS = np.finfo(float).eps
FREE, PRESSED, TOUCHING = 0, 1, 2

#: Longest piecewise test accepted [s], estimated from the count of faces (a piece and its
#: touching contacts, per grasp, summed over the batch); more is refused up front.
MAX_SECONDS = 60.0
#: Measured cost of one face in a batch [s], in the plane and in space (about 11 us and
#: 125 us here, rounded up): eight unloaded springs on one spatial grasp are 6,432 faces,
#: about 2 s; on one planar grasp, 3,072 faces, about 0.2 s.
SECONDS_PER_FACE = {2: 1.5e-5, 3: 1.5e-4}
#: Most cutting planes of the second-order test (each a linear programme of a few variables).
MAX_CUTS = 200


@dataclass(frozen=True, eq=False)
class UnloadedVerdicts:
    """Verdicts on grasps with contacts at zero preload (every field indexed by grasp).

    ``status``, ``dof``, ``margin``, ``relative_margin``, ``tolerance``, ``eigenvalues``,
    ``modes`` as in :class:`graspnb.model.stability.StabilityArray`; here ``margin``
    [N/mm] is the minimum of the piecewise energy's form on the unit sphere of the
    allowed motions, ``modes[:, :, 0]`` its motion, and ``eigenvalues`` those of the face
    on which it lies (``nan`` past that face's dimension).

    Attributes
    ----------
    pressed : numpy.ndarray of bool, shape (m, n)
        Unloaded springs that the least stiff motion presses.
    order : numpy.ndarray of int, shape (m,)
        1: decided by the piecewise energy; 2: by the contacts' curvature.
    curvature : numpy.ndarray, shape (m,)  [1/mm]
        Second order: the largest, over balancing contact forces of 1 N in all, of the
        smallest curvature stiffness [N/mm per N] on the free motions (``nan``: not tested).
    free_left : numpy.ndarray of int, shape (m,)
        Second order: free motions that the best balance leaves without positive
        curvature stiffness.
    note : numpy.ndarray of str, shape (m,)
        Why a verdict is ``undetermined`` (empty otherwise).
    """

    status: np.ndarray
    dof: np.ndarray
    margin: np.ndarray
    relative_margin: np.ndarray
    tolerance: np.ndarray
    eigenvalues: np.ndarray
    modes: np.ndarray
    pressed: np.ndarray
    order: np.ndarray
    curvature: np.ndarray
    free_left: np.ndarray
    note: np.ndarray


def take(grasps: Grasps, index) -> Grasps:
    """Grasps ``index`` of a batch, as an array of the same class (validated again)."""
    index = np.asarray(index, dtype=int)
    m = len(grasps)
    fields = {}
    for f in dataclasses.fields(grasps):
        value = getattr(grasps, f.name)
        if isinstance(value, np.ndarray) and value.ndim >= 1 and value.shape[0] == m:
            value = value[index]
        fields[f.name] = value
    return type(grasps)(**fields)


def face_states(u: int, r: int, d: int) -> np.ndarray:
    """Every face for ``u`` unloaded springs and ``r`` unloaded rigid contacts.

    Shape (F, u + r) of FREE, PRESSED or TOUCHING (springs first); fewer than ``d``
    touching (a face with ``d`` or more is a point, or the same subspace as a smaller one).
    """
    rows = [s for s in itertools.product((FREE, PRESSED, TOUCHING), repeat=u)]
    rigid = [s for s in itertools.product((FREE, TOUCHING), repeat=r)]
    states = np.array([a + b for a in rows for b in rigid], dtype=np.int8).reshape(-1, u + r)
    return states[np.sum(states == TOUCHING, axis=1) < d]


def count_faces(u: int, r: int, d: int) -> int:
    """Number of rows of :func:`face_states`, without listing them."""
    return sum(math.comb(u, a) * 2 ** (u - a) * math.comb(r, b)
               for a in range(u + 1) for b in range(r + 1) if a + b < d)


def estimate_seconds(grasps: Grasps) -> float:
    """About how long :func:`piecewise` takes on these grasps [s]."""
    unloaded = grasps.preload == 0
    rigid = grasps.rigid
    d = 3 if grasps.dimension == 2 else 6
    u = np.sum(unloaded & ~rigid, axis=1)
    r = np.sum(unloaded & rigid, axis=1)
    pairs, counts = np.unique(np.stack([u, r], 1), axis=0, return_counts=True)
    faces = sum(count_faces(int(a), int(b), d) * int(c) for (a, b), c in zip(
        pairs, counts, strict=True) if a + b)
    return faces * SECONDS_PER_FACE[grasps.dimension]


def check_size(grasps: Grasps) -> None:
    """Refuse, with the estimate, a batch whose test would take over :data:`MAX_SECONDS`."""
    seconds = estimate_seconds(grasps)
    if seconds > MAX_SECONDS:
        unloaded = grasps.preload == 0
        d = 3 if grasps.dimension == 2 else 6
        u = np.sum(unloaded & ~grasps.rigid, axis=1)
        r = np.sum(unloaded & grasps.rigid, axis=1)
        worst = int(np.argmax(u + r))
        raise ValueError(
            f"the piecewise test of the contacts at zero preload would take about "
            f"{seconds:.0f} s, more than the {MAX_SECONDS:.0f} s allowed (grasp {worst} of "
            f"{len(grasps)} has {u[worst]} unloaded springs and {r[worst]} unloaded rigid "
            f"contacts: {count_faces(int(u[worst]), int(r[worst]), d)} faces of its "
            "energy); give contacts at zero preload a preload, or assess fewer grasps at once")


#: Fields of :class:`Terms` indexed by grasp first; the others have the grasp last.
_GRASP_FIRST = ("centroid", "length", "gamma", "spring_norm")


def _repeat(terms: Terms, rep) -> dict:
    out = {}
    for f in dataclasses.fields(terms):
        value = getattr(terms, f.name)
        if isinstance(value, np.ndarray):
            value = value[rep] if f.name in _GRASP_FIRST else value[..., rep]
        out[f.name] = value
    return out


def _faces_terms(terms: Terms, rows, touching) -> Terms:
    """The terms of every grasp on each face: ``touching`` (F, c) contacts held to b.q = 0.

    ``rows`` (mg, c, d) are the candidates' normal rows; the batch is face-major
    (index ``face * mg + grasp``).
    """
    mg = terms.length.shape[0]
    F, c = touching.shape
    rep = np.tile(np.arange(mg), F)
    fields = _repeat(terms, rep)
    extra_k = np.where(np.repeat(touching, mg, axis=0), np.inf, 0.0).T  # (c, F mg)
    fields["b"] = np.concatenate([fields["b"], rows[rep].transpose(1, 2, 0)], axis=0)
    fields["k"] = np.concatenate([fields["k"], extra_k], axis=0)
    fields["stiff"] = np.concatenate([fields["stiff"], np.zeros((c, F * mg), dtype=bool)], 0)
    fields["rows"] = terms.rows + c
    return Terms(**fields)


def _normal_rows(terms: Terms, axis, cols, grid):
    """Rows ``axis`` of contacts ``cols`` (mg, c) of grasps ``grid`` (mg, 1), (mg, c, d)."""
    return terms.T[axis][:, cols, grid].transpose(1, 2, 0)


def _slack(w, states):
    """How well each face's motion (or its opposite) keeps its inequalities [mm per mm].

    ``w`` (F, mg, c) is the compression of each candidate contact along the face's least
    stiff motion; returns the best slack (F, mg) (``inf`` without inequalities) and the
    sign (+1 or -1) of the motion that has it.
    """
    need = np.where(states == PRESSED, 1.0, np.where(states == FREE, -1.0, 0.0))[:, None, :]
    constrained = need != 0
    plus = np.min(np.where(constrained, need * w, np.inf), axis=-1)
    minus = np.min(np.where(constrained, -need * w, np.inf), axis=-1)
    return np.maximum(plus, minus), np.where(plus >= minus, 1.0, -1.0)


def piecewise(grasps: Grasps) -> UnloadedVerdicts:
    """The exact verdict of grasps that have contacts at zero preload (see the module notes).

    Parameters
    ----------
    grasps : GraspArray or SpatialGraspArray
        In equilibrium, each with at least one contact at zero preload; estimated to take
        at most :data:`MAX_SECONDS` (:func:`check_size`; ``ValueError`` otherwise).

    Returns
    -------
    UnloadedVerdicts
    """
    check_size(grasps)
    m, n = grasps.preload.shape
    d = 3 if grasps.dimension == 2 else 6
    unloaded = grasps.preload == 0
    rigid = grasps.rigid
    soft_u, rigid_u = unloaded & ~rigid, unloaded & rigid
    u_count, r_count = soft_u.sum(axis=1), rigid_u.sum(axis=1)
    out = _empty(m, n, d)
    rows_O = grasps.normal_rows()  # (m, n, d) about O: the compression is -row . mode
    centroid, length = grasps.reference()
    far = 1.0 + np.sqrt(np.sum(centroid**2, axis=1)) / length
    for u, r in {(int(a), int(b)) for a, b in zip(u_count, r_count, strict=True)}:
        gi = np.flatnonzero((u_count == u) & (r_count == r))
        _piecewise_group(take(grasps, gi), gi, u, r, d, rows_O[gi], far[gi], out)
    status = out["status"]
    todo = np.flatnonzero(status == "marginal")
    if todo.size:
        second = second_order(take(grasps, todo))
        for j, i in enumerate(todo):
            if second[j] is not None:
                for key, value in second[j].items():
                    out[key][i] = value
    return UnloadedVerdicts(**{k: (v.astype(str) if k in ("status", "note") else v)
                               for k, v in out.items()})


def _empty(m, n, d) -> dict:
    return {"status": np.full(m, "undetermined", dtype=object), "dof": np.zeros(m, dtype=int),
            "margin": np.full(m, np.nan), "relative_margin": np.full(m, np.nan),
            "tolerance": np.full(m, np.nan), "eigenvalues": np.full((m, d), np.nan),
            "modes": np.full((m, d, d), np.nan), "pressed": np.zeros((m, n), dtype=bool),
            "order": np.ones(m, dtype=int), "curvature": np.full(m, np.nan),
            "free_left": np.zeros(m, dtype=int), "note": np.full(m, "", dtype=object)}


def _piecewise_group(sub, gi, u, r, d, rows_O, far, out):
    """:func:`piecewise` for grasps ``gi`` that share u unloaded springs and r rigid ones."""
    mg, n = sub.preload.shape
    unloaded = sub.preload == 0
    soft_u, rigid_u = unloaded & ~sub.rigid, unloaded & sub.rigid
    cols = np.concatenate([np.nonzero(soft_u)[1].reshape(mg, u),
                           np.nonzero(rigid_u)[1].reshape(mg, r)], axis=1).astype(int)
    states = face_states(u, r, d)
    grid = np.arange(mg)[:, None]
    parts = []
    for pressed in itertools.product((False, True), repeat=u):
        pressed = np.array(pressed, dtype=bool)
        mine = np.all((states[:, :u] == PRESSED) == pressed[None, :], axis=1)
        if not mine.any():
            continue
        face = states[mine]
        active = ~unloaded
        active[grid, cols[:, :u]] |= pressed[None, :]
        terms = verdict_terms(sub, active)
        rows = _normal_rows(terms, sub.normal_axis, cols, grid)  # in the verdict's frame
        v = decide(_faces_terms(terms, rows, face == TOUCHING), sub.equilibrium_tolerance,
                   True)
        parts.append((face, v))
    face = np.concatenate([p[0] for p in parts])
    F = face.shape[0]

    def stack(name):
        return np.concatenate([getattr(p[1], name).reshape((p[0].shape[0], mg)
                                                            + getattr(p[1], name).shape[1:])
                               for p in parts])

    status, dof, margin = stack("status"), stack("dof"), stack("margin")
    low, tol = stack("relative_margin"), stack("tolerance")
    values, modes = stack("eigenvalues"), stack("modes")
    mode = modes[..., 0]  # (F, mg, d) about O, 1 mm RMS
    with np.errstate(invalid="ignore"):
        w = -np.einsum("gcd,fgd->fgc", np.take_along_axis(rows_O, cols[..., None], 1), mode)
    slack, sign = _slack(np.nan_to_num(w), face)
    # The slack is decided to the rounding of the motion about O (its size grows with the
    # distance from O) and, for the faces whose least stiff motion is nearly degenerate, to
    # the uncertainty of that motion (rounding over the gap to the next stiffness).
    rounding = 1e3 * _EPS * far[None, :] * math.sqrt(n)
    scale = np.max(np.where(np.isnan(values), 0.0, np.abs(values)), axis=-1)
    gap = values[..., 1] - values[..., 0] if d > 1 else np.full((F, mg), np.inf)
    with np.errstate(invalid="ignore", divide="ignore"):
        loose = np.clip(1e2 * _EPS * far[None, :] * scale / np.where(gap > 0, gap, np.nan),
                        rounding, 1e-6)
    loose = np.where(np.isnan(loose), 1e-6, loose)
    has = dof > 0
    accepted = has & (slack >= -loose)
    robust = has & (slack >= -rounding)
    stable_face = status == "stable"
    any_accepted = accepted.any(axis=0)
    stable = any_accepted & np.all(stable_face | ~accepted, axis=0)
    unstable_face = robust & (status == "unstable")
    unstable = unstable_face.any(axis=0)
    pick_set = np.where(unstable[None, :], unstable_face, accepted)
    pick = np.argmin(np.where(pick_set, margin, np.inf), axis=0)
    g = np.arange(mg)
    verdict = np.where(unstable, "unstable", np.where(stable, "stable", "marginal"))
    bilateral = dof[np.flatnonzero(np.all(face != TOUCHING, axis=1))[0]]
    chosen_sign = sign[pick, g]
    chosen_modes = modes[pick, g].copy()
    chosen_modes[:, :, 0] *= chosen_sign[:, None]
    pressed_now = np.zeros((mg, n), dtype=bool)
    chosen_w = w[pick, g] * chosen_sign[:, None]
    pressed_now[grid, cols] = (face[pick][:, :] == PRESSED) & (chosen_w > 0)
    out["status"][gi] = verdict
    out["dof"][gi] = bilateral
    out["margin"][gi] = margin[pick, g]
    out["relative_margin"][gi] = low[pick, g]
    out["tolerance"][gi] = tol[pick, g]
    out["eigenvalues"][gi] = values[pick, g]
    out["modes"][gi] = chosen_modes
    out["pressed"][gi] = pressed_now
    # No candidate: the cone of allowed motions is the origin, or rounding lost the minimum.
    none = np.flatnonzero(~any_accepted)
    for j in none:
        i = gi[j]
        if bilateral[j] == 0 or _cone_is_origin(sub, j, cols[j, u:]):
            out["status"][i] = "immobilised"
            out["margin"][i] = out["relative_margin"][i] = math.inf
            out["tolerance"][i] = 0.0
            out["eigenvalues"][i] = np.nan
            out["modes"][i] = np.nan
            out["pressed"][i] = False
        else:
            out["status"][i] = "undetermined"
            out["note"][i] = ("rounding leaves no motion of least stiffness on any face of "
                              "the piecewise energy")


def _verdict_rows(sub, j, contacts):
    terms = verdict_terms(take(sub, [j]), np.ones((1, sub.n_contacts), dtype=bool))
    return terms, terms.T[sub.normal_axis][:, np.asarray(contacts, dtype=int), 0].T


def _null_basis(rows, d, tol):
    if rows.shape[0] == 0:
        return np.eye(d)
    _, sv, Vt = np.linalg.svd(np.concatenate([rows, np.zeros((max(0, d - rows.shape[0]), d))]),
                              full_matrices=True)
    rank = int(np.sum(sv > tol * max(sv[0], np.finfo(float).tiny)))
    return Vt[rank:].T


def _cone_is_origin(sub, j, rigid_cols) -> bool:
    """Whether the rigid unloaded contacts ``rigid_cols`` and the loaded rigid ones allow no
    motion of grasp ``j`` but 0 (first-order form closure), by a linear programme."""
    from scipy.optimize import linprog

    d = 3 if sub.dimension == 2 else 6
    loaded_rigid = np.flatnonzero(sub.rigid[j] & (sub.preload[j] > 0))
    terms, rows = _verdict_rows(sub, j, np.concatenate([loaded_rigid, rigid_cols]).astype(int))
    tol = max(100 * _EPS, 10.0 * math.sqrt(max(1, rows.shape[0])) * sub.equilibrium_tolerance)
    N = _null_basis(rows[:loaded_rigid.size], d, tol)
    if N.shape[1] == 0:
        return True
    B = rows[loaded_rigid.size:] @ N  # allowed: B y >= 0
    if B.shape[0] == 0:
        return False
    # Largest total separation with |y| <= 1: zero only when every allowed motion keeps
    # every contact; then the cone is the subspace where all of them stay, zero or not.
    res = linprog(-B.sum(axis=0), A_ub=-B, b_ub=np.zeros(B.shape[0]),
                  bounds=[(-1, 1)] * N.shape[1], method="highs")
    if res.status != 0 or -res.fun > tol * np.abs(B).sum():
        return False
    return _null_basis(B, N.shape[1], tol).shape[1] == 0


def _about_O(terms: Terms, x):
    """Motions ``x`` (d, k) in the verdict's coordinates of grasp 0 as motions about O."""
    d = x.shape[0]
    c, length = terms.centroid[0], terms.length[0]
    if d == 3:
        phi = x[2:3] / length
        shift = np.stack([phi[0] * c[1], -phi[0] * c[0]])
        return np.concatenate([x[:2] + shift, phi]) + 0.0
    phi = terms.turn[..., 0] @ x[3:]
    shift = -np.cross(phi.T, c).T
    return np.concatenate([x[:3] + shift, phi]) + 0.0


def second_order(grasps: Grasps) -> list:
    """Rimon and Burdick's second-order test of grasps whose first-order minimum is zero.

    For each grasp: the rigid contacts' balancing forces, the motions they leave free to
    first order, and, where the grasp has no first-order stiffness on them, the best
    balance's curvature stiffness (see the module notes).

    Returns
    -------
    list
        Per grasp, None (the test does not apply: the verdict stays marginal) or a dict
        of the fields of :class:`UnloadedVerdicts` that it decides.
    """
    return [_second_order_one(take(grasps, [j])) for j in range(len(grasps))]


def _balances(rows, tol):
    """Contacts that some balance of nonnegative forces loads, and one such balance.

    ``rows`` (c, d); returns (support mask (c,), lambda (c,) summing to 1, or None).
    """
    from scipy.optimize import linprog

    c, d = rows.shape
    if c == 0:
        return np.zeros(0, dtype=bool), None
    # Variables (lambda, t): maximise sum t, t <= lambda, t <= 1, |sum lambda_j b_j| <=
    # tol * sum lambda (balance to the data's precision), lambda >= 0.
    eye = np.eye(c)
    A_ub = np.block([[-eye, eye], [rows.T - tol, np.zeros((d, c))],
                     [-rows.T - tol, np.zeros((d, c))]])
    b_ub = np.zeros(c + 2 * d)
    res = linprog(-np.r_[np.zeros(c), np.ones(c)], A_ub=A_ub, b_ub=b_ub,
                  bounds=[(0, None)] * c + [(0, 1)] * c, method="highs")
    if res.status != 0:
        return np.zeros(c, dtype=bool), None
    t = res.x[c:]
    support = t > 1e-9
    if not support.any():
        return support, None
    lam = res.x[:c]
    return support, lam / lam.sum()


def _second_order_one(one: Grasps):
    d = 3 if one.dimension == 2 else 6
    n = one.n_contacts
    rigid = np.flatnonzero(one.rigid[0])
    if rigid.size == 0:
        return None
    terms, rows = _verdict_rows(one, 0, rigid)
    tol_b = max(100 * _EPS, 10.0 * math.sqrt(max(1, rigid.size)) * one.equilibrium_tolerance)
    support, lam0 = _balances(rows, tol_b * np.max(np.abs(rows)))
    if lam0 is None:
        return None
    loaded = one.preload[0, rigid] > 0
    N = _null_basis(rows[support | loaded], d, tol_b)
    f = N.shape[1]
    if f == 0:
        return None
    # The grasp must have no first-order stiffness on these motions: springs and preload
    # terms all vanish there, to rounding.
    k = np.where(np.isinf(terms.k[:, 0]), 0.0, terms.k[:, 0])
    b = terms.b[:, :, 0]
    G = terms.G[..., 0]
    K1 = (b.T * k) @ b + 0.5 * (G + G.T)
    A1 = (np.abs(b).T * np.abs(k)) @ np.abs(b) + terms.A_G[..., 0]
    bound = 1e3 * terms.gamma[0] * float(np.max(np.abs(N).T @ A1 @ np.abs(N))) + 1e3 * _EPS * \
        float(np.max(np.abs(K1), initial=0.0))
    if np.any(terms.stiff[:, 0]) or float(np.max(np.abs(N.T @ K1 @ N))) > bound:
        return None
    # Each rigid contact's preload term at 1 N, on the free motions.
    unit = one.replace(preload=np.where(one.rigid, 1.0, 0.0))
    G_local = unit.contact_terms()[0][0]
    M = []
    for j in rigid:
        Gj = congruence(terms.T[:, :, j, 0], G_local[j])
        if not np.all(np.isfinite(Gj)):
            return None
        M.append(N.T @ (0.5 * (Gj + Gj.T)) @ N)
    M = np.array(M)  # (c, f, f)
    size = float(np.max(np.sqrt(np.sum(M**2, axis=(1, 2)))))
    far = 1.0 + float(np.sqrt(np.sum(terms.centroid[0] ** 2)) / terms.length[0])
    tol2 = max(1e3 * (n + 1) * _EPS * far, 10 * tol_b) * max(size, np.finfo(float).tiny)
    best, lam_best, upper, converged = _maximise(M, rows, tol_b * np.max(np.abs(rows)), lam0,
                                                 tol2)
    values, vectors = np.linalg.eigh(np.einsum("j,jab->ab", lam_best, M))
    modes = _about_O(terms, N @ vectors)
    out = {"order": 2, "dof": f, "curvature": best, "relative_margin": best / max(size, 1e-300),
           "tolerance": tol2 / max(size, 1e-300), "pressed": np.zeros(n, dtype=bool)}
    eigen = np.full(d, np.nan)
    eigen[:f] = 0.0  # no first-order stiffness on the free motions (checked above)
    mode_array = np.full((d, d), np.nan)
    mode_array[:, :f] = modes
    out |= {"eigenvalues": eigen, "modes": mode_array}
    if best > tol2:
        return out | {"status": "immobilised at second order", "margin": math.inf,
                      "free_left": 0}
    left = int(np.sum(values <= tol2))
    if upper < -tol2:
        return out | {"status": "unstable", "margin": 0.0, "free_left": left}
    if upper <= tol2:
        return out | {"status": "marginal", "margin": 0.0, "free_left": left}
    return out | {"status": "undetermined", "margin": 0.0, "free_left": left,
                  "note": (f"the second-order test did not converge in {MAX_CUTS} cutting "
                           f"planes: the best balance's curvature stiffness lies between "
                           f"{best:.3g} and {upper:.3g} per mm, about zero"
                           if not converged else "")}


def _maximise(M, rows, tol, lam0, tol2):
    r"""Largest :math:`\min\operatorname{eig}\sum_j\lambda_j M_j` over balances of 1 N.

    Kelley's cutting planes: :math:`v^T M(\lambda) v` bounds the smallest eigenvalue from
    above for every v, and is linear in :math:`\lambda`, so each eigenvector gives a cut;
    the linear programme over the cuts bounds the maximum from above, the eigenvalue at
    its solution from below. Returns (lower, its lambda, upper, converged).
    """
    from scipy.optimize import linprog

    c, d = rows.shape
    cuts = []
    lam = lam0
    lower, lam_best, upper = -math.inf, lam0, math.inf
    # Variables (lambda, t): maximise t.
    A_bal = np.block([[rows.T - tol, np.zeros((d, 1))], [-rows.T - tol, np.zeros((d, 1))]])
    for _ in range(MAX_CUTS):
        values, vectors = np.linalg.eigh(np.einsum("j,jab->ab", lam, M))
        if values[0] > lower:
            lower, lam_best = float(values[0]), lam
        # A cut for every eigenvector near the bottom: the optimum is often a multiple one.
        near = values <= values[0] + max(abs(values[0]), tol2)
        for v in vectors[:, near].T:
            cuts.append(np.einsum("a,jab,b->j", v, M, v))
        A_cut = np.hstack([-np.array(cuts), np.ones((len(cuts), 1))])
        res = linprog(np.r_[np.zeros(c), -1.0], A_ub=np.vstack([A_cut, A_bal]),
                      b_ub=np.zeros(len(cuts) + 2 * d),
                      A_eq=np.r_[np.ones(c), 0.0][None, :], b_eq=[1.0],
                      bounds=[(0, None)] * c + [(None, None)], method="highs")
        if res.status != 0:
            break
        upper = min(upper, -float(res.fun))
        if upper - lower <= 0.5 * tol2:
            return lower, lam_best, upper, True
        lam = res.x[:c]
    return lower, lam_best, upper, upper - lower <= 0.5 * tol2
