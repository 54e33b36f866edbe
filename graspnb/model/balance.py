r"""Preloads that balance: the contact forces whose net wrench on the object vanishes.

Contact i pushes along its unit normal :math:`n_i` at :math:`p_i` with
:math:`F_i \ge 0`, in the plane (d = 2) or in space (d = 3). The preloads balance when
:math:`\mathbf{W} F = 0`, with the wrench matrix's columns
:math:`(n_i, (p_i - c) \times n_i / L)`: moments about the contacts' centroid c, divided
by their RMS distance L, so that every decision is the same in every frame and unit
(3 rows in the plane, 6 in space). The relative residual of preloads F,
:math:`\max(|\text{force}|, |\text{moment}|) / \sum F` with the two parts of
:math:`\mathbf{W} F`, is the one the grasp readers test against their
``equilibrium_tolerance``.

:func:`balancing_preloads` works in three steps, one code path for both dimensions:

1. **Rank to the tolerance.** A singular value of :math:`\mathbf{W}` at most the
   tolerance counts as zero: every F in the null space that is left balances the real
   grasp to :math:`\text{tolerance} \cdot \|F\|_2 / \|F\|_1 \le \text{tolerance}`, so
   numbers typed with six digits balance when their lines meet to six digits. Given
   preloads that balance to the tolerance already are never refused.
2. **Existence by a linear program** (HiGHS): the largest t with
   :math:`\mathbf{W} F = 0`, :math:`\sum F = 1`, :math:`F_i \ge t`. Above the
   tolerance, balances with every contact pushing exist; within it, only with some
   contacts unloaded, and the program's reduced costs say which (they are set to 0
   and the rest solved again); below it, none, and the reason is given in words.
3. **The least change.** The balance returned is the nearest, in the Euclidean norm,
   to the given preloads (default: equal) scaled to the requested total or fixed
   preload, among the balances with every loaded contact at or above a floor:
   :data:`FLOOR` of the mean preload (or of the fixed one), or half the largest floor
   the geometry allows if that is less. A contact at zero preload does not press on
   the object, and the linear verdict then holds only for motions that push into it;
   so while balances with every contact pushing exist, none is returned unloaded, and
   the contacts held at the floor are named. The problem has few equality constraints
   (3 or 6, and the scale) and one bound per contact, so its dual has at most 7
   variables: Newton steps on the contacts above the floor, each with an exact line
   search along the dual's piecewise-linear slope, reach the final set of contacts at
   the floor, where the last step solves the constraints to rounding. Memory and
   time grow linearly with the number of contacts.

For the paper's Fig. 1 with flat fingers at 45 degrees, say, the third preload is
:math:`3\sqrt{2}` times a 3 N preload.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import _validate

#: Singular values and load shares below this count as zero whatever the tolerance:
#: the rounding of the wrench matrix (about 1e-16 times its norm, at most sqrt(2 n))
#: stays well under it up to :data:`MAX_CONTACTS` contacts.
ROUNDING = 1e-12
#: Every loaded contact keeps at least this fraction of the reference preload (the mean
#: preload, or the fixed contact's), when the geometry allows it (else half of the
#: largest floor it allows): a contact at zero preload does not press on the object, so
#: the linear verdict of the grasp would hold only for motions that push into it.
FLOOR = 0.01
#: Most contacts balanced: time and memory grow linearly, to about 1-5 s and 200 MB here
#: (10 times a grasp file's limit of 10,000 contacts).
MAX_CONTACTS = 100_000
#: Measured cost per contact (rounded up), for the estimate when there are too many.
_SECONDS_PER_CONTACT, _BYTES_PER_CONTACT = 5e-5, 2500


@dataclass(frozen=True)
class Balance:
    """Balancing preloads of one grasp's geometry.

    Attributes
    ----------
    preloads : numpy.ndarray, shape (n,)  [N], or None
        Preloads in equilibrium (>= 0, the ``unloaded`` contacts 0), or None when none
        balance.
    freedom : int
        Dimension of the family of balances the preloads were chosen from (1: unique up
        to scale; with ``unloaded`` contacts, those of the others); 0 when none balance,
        or when the given preloads were kept as they balance to the tolerance already
        and no exact balance is near them.
    reason : str
        What was found, in words (why none, when there are none).
    unloaded : tuple of int
        Contacts (from 0) that no balance can load (to the tolerance): their preload is 0.
    at_floor : tuple of int
        Contacts (from 0) held at ``floor``: the least change would load them less.
    floor : float  [N]
        The smallest preload allowed to a loaded contact (see :data:`FLOOR`).
    residual : float or None
        Relative residual of ``preloads`` (net force, and net moment about the
        centroid divided by L, over their sum): below ``tolerance``.
    change : float or None  [N]
        Euclidean distance of ``preloads`` from ``reference``.
    reference : numpy.ndarray, shape (n,)  [N], or None
        The preloads that the balance stays nearest to.
    """

    preloads: np.ndarray | None
    freedom: int
    reason: str
    unloaded: tuple = ()
    at_floor: tuple = ()
    floor: float = 0.0
    residual: float | None = None
    change: float | None = None
    reference: np.ndarray | None = field(default=None, repr=False)


def _geometry(position, direction) -> tuple[np.ndarray, np.ndarray]:
    """Checked points (n, d) and unit normals (n, d), d = 2 or 3."""
    p = _validate.real_array(position, "position")
    n = _validate.real_array(direction, "direction")
    if p.ndim != 2 or p.shape[1] not in (2, 3) or p.shape[0] < 1:
        raise ValueError(f"position must have shape (n, 2) or (n, 3), n >= 1, got {p.shape}")
    if n.shape != p.shape:
        raise ValueError(f"direction must have the shape of position {p.shape}, got {n.shape}")
    if p.shape[0] > MAX_CONTACTS:
        k = p.shape[0]
        raise ValueError(
            f"position has {k} contacts: at most {MAX_CONTACTS} are balanced (this would take "
            f"about {k * _SECONDS_PER_CONTACT:.0f} s and {k * _BYTES_PER_CONTACT / 1e9:.1f} "
            "GB)")
    for name, v in (("position", p), ("direction", n)):
        bad = np.flatnonzero(~np.isfinite(v).all(axis=1))
        if bad.size:
            raise ValueError(f"{name}[{bad[0]}] must be finite, got {v[bad[0]].tolist()}")
    big = np.abs(n).max(axis=1)
    if not np.all(big > 0):
        i = int(np.flatnonzero(~(big > 0))[0])
        raise ValueError(f"direction[{i}] must not be zero: it is the normal's direction")
    unit = n / big[:, None]  # scaled first, so that no length overflows
    unit /= np.linalg.norm(unit, axis=1)[:, None]
    scale = float(np.abs(p).max())
    if scale > 1e150:
        raise ValueError(f"position must be at most 1e150 mm from the origin, got {scale:.3g}")
    return p, unit


def _wrench(p: np.ndarray, unit: np.ndarray) -> np.ndarray:
    """The wrench matrix of checked points and unit normals, shape (3, n) or (6, n)."""
    arm = p - p.mean(axis=0)
    length = math.sqrt(float(np.mean(np.sum(arm**2, axis=1)))) or 1.0
    arm = arm / length
    if p.shape[1] == 2:
        moment = (arm[:, 0] * unit[:, 1] - arm[:, 1] * unit[:, 0])[None]
    else:
        moment = np.cross(arm, unit).T
    return np.vstack([unit.T, moment])


def wrench_matrix(position, direction) -> np.ndarray:
    """Unit contact wrenches about the centroid, moments divided by L.

    Parameters
    ----------
    position : array_like, shape (n, d)  [mm]
        Contact points, d = 2 (planar) or 3 (spatial).
    direction : array_like, shape (n, d)
        Directions of the fingers' forces on the object (any length, not zero).

    Returns
    -------
    numpy.ndarray, shape (3, n) or (6, n)  [dimensionless]
        Column i is :math:`(n_i, (p_i - c) \\times n_i / L)`, with c the centroid of the
        points and L their RMS distance from it (1 mm where all coincide); in the plane
        the moment is the scalar z component.
    """
    return _wrench(*_geometry(position, direction))


def _residual(W: np.ndarray, F: np.ndarray, d: int) -> float:
    """Relative residual of preloads F: the readers' ``equilibrium_residual``."""
    total = float(np.sum(F))
    if not total > 0:
        return 0.0
    net = W @ F
    return max(float(np.linalg.norm(net[:d])), float(np.linalg.norm(net[d:]))) / total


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


@dataclass(frozen=True)
class _Space:
    """The wrench matrix of some contacts to the tolerance: W = U S V^T, rank r kept."""

    U: np.ndarray  # (m, r)
    s: np.ndarray  # (r,) kept singular values
    A: np.ndarray  # (r, k) orthonormal rows: A F = 0 is the balance
    smallest: float  # the largest singular value dropped or, with none, the smallest kept

    @property
    def freedom(self) -> int:
        return self.A.shape[1] - self.A.shape[0]


def _space(W: np.ndarray, eps: float) -> _Space:
    U, s, Vt = np.linalg.svd(W, full_matrices=False)
    r = int(np.sum(s > eps))
    smallest = float(s[r]) if r < s.size else float(s[-1]) if s.size else 0.0
    return _Space(U[:, :r], s[:r], Vt[:r], smallest)


def _most_even(A: np.ndarray, scale: np.ndarray):
    """The largest t with ``A F = 0``, ``scale @ F = sum(scale)``, ``F >= t`` (an LP).

    With ``scale`` all ones, t is the smallest preload per the mean; with one 1, per
    that contact's (preloads of order 1 keep HiGHS's absolute tolerances relative).
    Returns ``(t, F, mu)``, ``mu`` the reduced costs of ``F >= t`` (>= 0; where t is 0,
    the contacts that bound it), or None when no F has ``scale @ F = sum(scale)``.
    """
    from scipy import sparse
    from scipy.optimize import linprog

    r, k = A.shape
    # F = g + t with g >= 0: bounds, not k inequality rows, keep HiGHS fast.
    rows = sparse.vstack([sparse.csr_matrix(np.c_[A, A.sum(axis=1)]),
                          sparse.csr_matrix(np.r_[scale, scale.sum()][None])]).tocsc()
    result = linprog(np.r_[np.zeros(k), -1.0], A_eq=rows,
                     b_eq=np.r_[np.zeros(r), float(scale.sum())],
                     bounds=[(0, None)] * k + [(None, None)], method="highs")
    if result.status == 2:  # infeasible
        return None
    if result.status != 0:  # pragma: no cover - bounded, and HiGHS solves it
        raise RuntimeError(f"the balance's linear program failed: {result.message}")
    t = float(result.x[-1])
    return t, result.x[:k] + t, np.asarray(result.lower.marginals[:k])


def _pushing_motion(space: _Space):
    """A motion z (wrench space) with W^T z > 0 at every contact, or None (a small LP)."""
    from scipy.optimize import linprog

    r, k = space.A.shape
    if r == 0:
        return None
    # max s with A^T y >= s, |y| <= 1: y in the kept row space, then z = U S^-1 y.
    rows = np.c_[-space.A.T, np.ones(k)]
    result = linprog(np.r_[np.zeros(r), -1.0], A_ub=rows, b_ub=np.zeros(k),
                     bounds=[(-1, 1)] * r + [(None, 1)], method="highs")
    if result.status != 0 or not -result.fun > 0:
        return None
    return space.U @ (result.x[:r] / space.s)


def _line_maximum(x: np.ndarray, c: np.ndarray, low: np.ndarray, cb: float) -> float:
    """The alpha >= 0 that maximises the dual along a direction (exactly).

    Along ``lambda + alpha d`` the dual's slope is ``cb - c @ max(low, x + alpha c)``
    (``c = B^T d``, ``cb = d @ b``): piecewise linear and nonincreasing, with a break
    where a contact reaches its floor. The breaks are swept in order, the slope kept
    as ``a0 - a1 alpha`` on each piece, and its zero solved on the piece it lies in.
    """
    moving = c != 0
    free = (x > low) | ((x == low) & (c > 0))  # on the piece just after alpha = 0
    a0 = cb - float(c[free] @ x[free]) - float(c[~free] @ low[~free])
    a1 = float(c[free] @ c[free])
    with np.errstate(divide="ignore", invalid="ignore"):
        at = np.where(moving, (low - x) / np.where(moving, c, 1.0), -1.0)
    ahead = np.flatnonzero(at > 0)
    order = ahead[np.argsort(at[ahead], kind="stable")]
    breaks = at[order]
    # Past its break a contact joins (+1) or leaves (-1) the set above the floor.
    sign = np.where(c[order] > 0, 1.0, -1.0)
    d0 = sign * (c[order] * low[order] - c[order] * x[order])
    d1 = sign * c[order] ** 2
    a0s = a0 + np.r_[0.0, np.cumsum(d0)]
    a1s = a1 + np.r_[0.0, np.cumsum(d1)]
    ends = np.r_[breaks, np.inf]
    starts = np.r_[0.0, breaks]
    # The slope at the end of each piece; the first piece where it is <= 0 holds the zero.
    with np.errstate(invalid="ignore"):
        slope_end = np.where(np.isinf(ends), np.where(a1s > 0, -np.inf, a0s), a0s - a1s * ends)
    piece = int(np.argmax(slope_end <= 0)) if np.any(slope_end <= 0) else -1
    if piece < 0:
        raise RuntimeError("the least-change problem is unbounded: no balance meets the floor")
    if a1s[piece] > 0:
        return float(min(max(a0s[piece] / a1s[piece], starts[piece]), ends[piece]))
    return float(starts[piece])


def _least_change(B: np.ndarray, b: np.ndarray, R: np.ndarray, low: np.ndarray) -> np.ndarray:
    """The F nearest R (Euclidean) with ``B F = b`` and ``F >= low``.

    ``B`` has few rows (m <= 7) and the problem must have a feasible point. The dual,
    ``max_lambda q(lambda)`` with ``F(lambda) = max(low, R + B^T lambda)``, is concave
    and piecewise quadratic in m variables, with gradient ``b - B F``. Each step takes
    the Newton direction on the contacts above the floor (or, where the residual has a
    part that they cannot move, the gradient in those directions) and the exact
    maximum of the dual along it (:func:`_line_maximum`). Once the set above the floor
    is the final one, the Newton step solves ``B F = b`` on it, to rounding.
    ``F(lambda)`` meets the bounds and the complementarity of the KKT conditions by
    construction; ``B F = b`` is what is iterated to.
    """
    m = B.shape[0]
    lam = np.zeros(m)
    for _ in range(500):
        x = R + B.T @ lam
        F = np.maximum(x, low)
        g = B @ F - b
        # Rounding of each row: a few units of its terms' sizes.
        if np.all(np.abs(g) <= 1e-13 * (np.abs(B) @ np.abs(F) + np.abs(b))):
            return F
        Bf = B[:, x > low]
        values, Q = np.linalg.eigh(Bf @ Bf.T)
        big = values > 1e-12 * max(float(values[-1]), 1e-300)
        h = Q.T @ g
        null = np.where(big, 0.0, h)
        if float(null @ null) > 1e-6 * float(h @ h):
            d = -(Q @ null)  # the free contacts cannot move these: climb there first
        else:
            d = -(Q @ np.where(big, h / np.where(big, values, 1.0), 0.0))
        alpha = _line_maximum(x, B.T @ d, low, float(d @ b))
        if alpha == 0.0:  # pragma: no cover - at the maximum to rounding
            break
        lam = lam + alpha * d
    x = R + B.T @ lam
    F = np.maximum(x, low)
    if np.all(np.abs(B @ F - b) <= 1e-10 * (np.abs(B) @ np.abs(F) + np.abs(b))):
        return F  # pragma: no cover - converged but for the last bits
    raise RuntimeError("the least-change solve did not converge in 500 steps; please report "
                       "this grasp")  # pragma: no cover - tested on thousands of grasps


def _numbers(indices) -> str:
    return ", ".join(str(int(i) + 1) for i in indices)


def _up(x: float) -> str:
    """``x`` rounded up to two significant digits (a tolerance that is enough)."""
    if not x > 0:
        return "0"
    unit = 10.0 ** (math.floor(math.log10(x)) - 1)
    return f"{math.ceil(x / unit * (1 - 1e-12)) * unit:.2g}"


def _three_lines(p, unit, eps, space) -> str:
    """Why three planar lines of action do not balance, never contradicting the rank."""
    length = math.sqrt(float(np.mean(np.sum((p - p.mean(axis=0)) ** 2, axis=1)))) or 1.0
    pairs = [(0, 1, 2), (0, 2, 1), (1, 2, 0)]
    meets = [lines_meet(p[i], unit[i], p[j], unit[j]) for i, j, _ in pairs]
    parallel = [f"{i + 1}&{j + 1}" for (i, j, _), (_, ok) in zip(pairs, meets, strict=True)
                if not ok]
    # Distance of each pair's meeting point from the third line: at least sigma_min * L.
    miss = [abs(float((x - p[k])[0] * unit[k][1] - (x - p[k])[1] * unit[k][0]))
            for (_, _, k), (x, ok) in zip(pairs, meets, strict=True) if ok]
    accept = _up(space.smallest)
    if parallel:
        return (f"lines of action {' and '.join(parallel)} are parallel and the third crosses "
                "them, and three forces balance only when their lines meet in one point or "
                "are all parallel; turn a normal")
    # Significant digits enough to tell the meeting points apart, at any scale.
    scale = max(max(abs(float(v)) for v in x) for x, _ in meets) or length
    digits = min(17, max(4, 2 + math.ceil(math.log10(scale / max(min(miss), 1e-300 * scale)))))
    def shown(v):  # rounding noise of the grasp's scale printed as 0
        return f"{0.0 if abs(v) < 1e-12 * scale else v:.{digits}g}"

    where = ", ".join(f"{i + 1}&{j + 1} at ({shown(x[0])}, {shown(x[1])})"
                      for (i, j, _), (x, _) in zip(pairs, meets, strict=True))
    return (f"the three lines of action do not meet in one point (pairs meet: {where}; each "
            f"meeting point is at least {min(miss):.3g} mm from the third line, "
            f"{min(miss) / length:.3g} of the grasp's size, more than the tolerance "
            f"{eps:g}), and three forces balance only when they do; move a contact or turn "
            f"a normal (a tolerance of {accept} or more would count them as meeting)")


def _two_forces(p, unit) -> str:
    opposed = math.degrees(math.acos(min(1.0, max(-1.0, float(-unit[0] @ unit[1])))))
    rel = p[1] - p[0]
    apart = float(np.linalg.norm(rel - (rel @ unit[0]) * unit[0]))
    return ("two forces balance only when they are opposed along one line: here the normals "
            f"are {opposed:.3g} degrees from opposed and contact 2 is {apart:.3g} mm off "
            "contact 1's line of action")


def _motion_words(z: np.ndarray, p: np.ndarray) -> str:
    """A motion of the object (wrench-space z) in words: translation and turn."""
    d = p.shape[1]
    c = p.mean(axis=0)
    length = math.sqrt(float(np.mean(np.sum((p - c) ** 2, axis=1)))) or 1.0
    v, w = z[:d], z[d:] / length  # [mm], [rad] per the same unit of motion
    size = max(float(np.linalg.norm(v)), float(np.linalg.norm(w)) * length)
    v, w = v / size, w / size
    centre = ", ".join(f"{x:.4g}" for x in c)
    parts = []
    if np.linalg.norm(v) > 1e-6:
        along = np.round(v / np.linalg.norm(v), 3) + 0.0
        parts.append("moves it along (" + ", ".join(f"{x:.3g}" for x in along) + ")")
    if np.linalg.norm(w) * length > 1e-6:
        if d == 2:
            turn = "counterclockwise" if w[0] > 0 else "clockwise"
            parts.append(f"turns it {turn} about the centroid ({centre})")
        else:
            axis = ", ".join(f"{x:.3g}" for x in np.round(w / np.linalg.norm(w), 3) + 0.0)
            parts.append(f"turns it about the axis ({axis}) through the centroid ({centre})")
    return " and ".join(parts)


def _why_none(p, unit, W, space, eps, keep) -> str:
    """Why no balance loads the contacts ``keep`` (none of them pulling)."""
    n, d = p.shape
    k = len(keep)
    if space.freedom == 0 and k == n:
        if n == 1:
            return "one force cannot balance"
        if n == 2:
            return _two_forces(p, unit)
        if n == 3 and d == 2:
            return _three_lines(p, unit, eps, space)
        special = (" (in space fewer than 7 contacts balance only in special positions: "
                   "lines of action through one point, or in one plane and meeting, or "
                   "opposed pairs)" if d == 3 and n < 7 else "")
        return (f"no combination of these {n} contact forces has zero net force and moment: "
                "their wrenches are independent (the smallest singular value of the wrench "
                f"matrix is {space.smallest:.3g}, above the tolerance {eps:g}"
                + (f"; a tolerance of {_up(space.smallest)} or more would count it as zero"
                   if space.smallest < 1e-2 else "") + f"){special}")
    if space.freedom == 1:
        v = _null_vector(space)
        v = v if np.sum(v > 0) >= np.sum(v < 0) else -v
        pulls = np.asarray(keep)[v < 0]
        return (f"the one balance (up to scale) needs contact(s) {_numbers(pulls)} to pull: "
                "they would have to pull on the object")
    z = _pushing_motion(space)
    if z is None:  # pragma: no cover - Gordan's theorem gives one when no balance exists
        return "no positive preloads balance this geometry: some contact would have to pull"
    return ("no balance has every contact pushing: the contact forces all push the object "
            f"the same way (each does positive work on the motion that {_motion_words(z, p)}),"
            " so only a contact that would have to pull could cancel them")


def _null_vector(space: _Space) -> np.ndarray:
    """The null vector of a space with freedom 1."""
    Q = np.linalg.qr(space.A.T, mode="complete")[0]
    return Q[:, -1]


def _scale(n, given, fix, total):
    """``(s, sigma)``: the preloads meet ``s @ F = sigma``."""
    if fix is not None and total is not None:
        raise ValueError("give fix or total, not both")
    if fix is not None:
        if isinstance(fix, (str, bytes)) or not hasattr(fix, "__len__") or len(fix) != 2:
            raise ValueError(f"fix must be (contact from 0, preload [N]), got {fix!r}")
        j = _validate.count(fix[0], "fix[0] (the contact, from 0)", 0, n - 1)
        value = _validate.real(fix[1], "fix[1] (its preload [N])", minimum=0.0, strict=True)
        s = np.zeros(n)
        s[j] = 1.0
        return s, value
    if total is not None:
        return np.ones(n), _validate.real(total, "total [N]", minimum=0.0, strict=True)
    given_total = float(np.sum(given)) if given is not None else 0.0
    return np.ones(n), given_total if given_total > 0 else float(n)


def balancing_preloads(position, direction, preloads=None, fix=None,
                       total: float | None = None, tolerance: float = 1e-9) -> Balance:
    """Preloads that balance contacts at ``position`` pushing along ``direction``.

    Parameters
    ----------
    position : array_like, shape (n, d)  [mm]
        Contact points, d = 2 (planar) or 3 (spatial), 1 <= n <= :data:`MAX_CONTACTS`.
    direction : array_like, shape (n, d)
        Directions of the fingers' forces on the object (any length, not zero).
    preloads : array_like, shape (n,), optional  [N]
        Finite, >= 0: the balance is the least change from these, scaled to the
        requested scale (default: equal preloads).
    fix : (int, float), optional
        ``(contact from 0, preload [N] > 0)``: that contact keeps this preload.
    total : float, optional  [N]
        The preloads sum to this (> 0). Default, without ``fix``: the sum of
        ``preloads``, else n (1 N each).
    tolerance : float
        Relative equilibrium tolerance in [0, 1) (grasp files: their
        ``equilibrium_tolerance``, 1e-6 unless they say): a singular value of the
        wrench matrix, or a contact's share of the total load, at most this (or at
        most :data:`ROUNDING`, if larger) counts as zero. The preloads returned balance
        to ``tolerance * |F|_2 / |F|_1`` or better; when none can in the null space
        that is left, given ``preloads`` that already balance to ``tolerance`` are
        kept (scaled), so that a file the readers accept is never refused.

    Returns
    -------
    Balance
        ``preloads`` None (with the reason in words) when none balance.

    Raises
    ------
    ValueError
        For bad input, naming the argument.
    """
    p, unit = _geometry(position, direction)
    n, d = p.shape
    eps = max(_validate.real(tolerance, "tolerance", minimum=0.0), ROUNDING)
    if not tolerance < 1:
        raise ValueError(f"tolerance must be in [0, 1), got {tolerance}")
    given = None
    if preloads is not None:
        given = _validate.real_array(preloads, "preloads", (n,))
        if not (np.isfinite(given).all() and (given >= 0).all()):
            i = int(np.flatnonzero(~(np.isfinite(given) & (given >= 0)))[0])
            raise ValueError(f"preloads[{i}] must be finite and >= 0 [N], got {given[i]}")
    s, sigma = _scale(n, given, fix, total)
    W = _wrench(p, unit)
    keep = np.arange(n)
    unloaded: list[int] = []
    found = None
    while keep.size:
        space = _space(W[:, keep], eps)
        even = _most_even(space.A, np.ones(keep.size)) if space.freedom else None
        # The smallest share of the total load that every contact can carry.
        share = -math.inf if even is None else even[0] / keep.size
        if share < -eps:
            break
        if share > eps:
            found = (space, keep, even[0])
            break
        # Balances exist only with the contacts that bound the share unloaded (to the
        # tolerance): those with a positive reduced cost.
        mu, F = even[2], even[1]
        drop = mu >= 1e-6 * float(mu.max()) if mu.max() > 0 else F <= F.min()
        unloaded.extend(int(i) for i in keep[drop])
        keep = keep[~drop]
    reference = _reference(given, s, sigma, n)
    if found is None or (fix is not None and s[list(unloaded)].any()):
        # What the readers accept is not refused (their test is the same residual).
        if given is not None and float(s @ given) > 0 and _residual(W, given, d) <= tolerance:
            return _kept(W, given, d, reference, tolerance)
        if found is not None:
            j = int(np.flatnonzero(s)[0])
            why = (f"contact {j + 1} is unloaded in every balance (to the tolerance), so it "
                   "cannot keep the given preload; fix another contact or give the total")
        elif unloaded and keep.size == 0:
            why = ("no balance loads any contact (to the tolerance): the contacts "
                   f"{_numbers(unloaded)} would all be unloaded")
        else:
            why = _why_none(p, unit, W, _space(W[:, keep], eps), eps, keep)
            if unloaded:
                why = f"with contact(s) {_numbers(unloaded)} unloaded, {why}"
        return Balance(None, 0, why, tuple(unloaded))
    return _solve(W, d, found, unloaded, s, sigma, reference, eps, fix is not None)


def _reference(given, s, sigma, n) -> np.ndarray:
    """The preloads to stay near: the given ones at the requested scale."""
    if given is None or not float(s @ given) > 0:
        return np.full(n, sigma / float(s.sum())) if given is None else given.copy()
    return given * (sigma / float(s @ given))


def _kept(W, given, d, reference, tolerance) -> Balance:
    """The given preloads, already balanced to the tolerance, at the requested scale."""
    F = reference
    residual = _residual(W, F, d)
    zero = tuple(int(i) for i in np.flatnonzero(F == 0))
    note = f"; contact(s) {_numbers(zero)} unloaded" if zero else ""
    return Balance(F, 0, "the given preloads already balance to the tolerance (relative "
                   f"residual {residual:.2g} <= {tolerance:g}) and no exact balance is near "
                   f"them: kept{note}", zero, (), 0.0, residual,
                   float(np.linalg.norm(F - reference)), reference)


def _solve(W, d, found, unloaded, s, sigma, reference, eps, fixed) -> Balance:
    """The least change among the balances of ``found``, every loaded contact >= the floor."""
    space, keep, per_mean = found
    n = W.shape[1]
    s_k = s[keep]
    # The largest floor at this scale, per the mean preload (or the fixed one).
    largest = _most_even(space.A, s_k)[0] if fixed else per_mean
    floor = min(FLOOR, 0.5 * largest) * sigma / float(s_k.sum())
    B = np.vstack([space.A, s_k[None]])
    b = np.r_[np.zeros(space.A.shape[0]), sigma]
    # The problem is homogeneous in the preloads: solved at unit scale, so that a total
    # near the largest float never overflows in the solver's squares.
    F_k = sigma * _least_change(B, b / sigma, reference[keep] / sigma,
                                np.full(keep.size, floor / sigma))
    F = np.zeros(n)
    F[keep] = F_k
    if fixed:  # exactly the preload asked for
        F[np.flatnonzero(s)[0]] = sigma
    at_floor = tuple(int(i) for i in keep[F_k <= floor])
    residual = _residual(W, F, d)
    if space.freedom == 1:
        how = "unique up to their scale"
    else:
        how = (f"one of a {space.freedom}-dimensional family; the nearest to the given "
               "preloads")
    notes = []
    if unloaded:
        notes.append(f"contact(s) {_numbers(unloaded)} unloaded: no balance loads them (to "
                     "the tolerance), and a contact with no preload does not press on the "
                     "object")
    if at_floor:
        notes.append(f"contact(s) {_numbers(at_floor)} held at the floor {floor:.3g} N (the "
                     "nearest balance would load them less)")
    reason = f"balancing preloads ({how})" + "".join(f"; {x}" for x in notes)
    return Balance(F, space.freedom, reason, tuple(sorted(unloaded)), at_floor, floor,
                   residual, float(np.linalg.norm(F - reference)), reference)
