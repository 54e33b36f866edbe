r"""Stability of a grasp: positive definiteness of the tangent stiffness.

A grasp is stable when :math:`\mathbf{K}_{tot}` (paper Eq. 6) is positive
definite. Rigid contacts are constraints: the object can only move in the
null space of their constraint rows, and the stiffness that matters is the
reduced :math:`\mathbf{N}^T \mathbf{K} \mathbf{N}` on that space, with
:math:`\mathbf{K}` the sum of Eq. 6 without the rigid contacts' normal
stiffness (their preload terms stay).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import sympy as sp

from . import _validate
from .grasp import Grasp


@dataclass(frozen=True)
class ReducedStiffness:
    """Stiffness on the motions that the rigid contacts allow.

    Attributes
    ----------
    matrix : numpy.ndarray, shape (n, n)
        :math:`\\mathbf{N}^T \\mathbf{K} \\mathbf{N}`.
    basis : numpy.ndarray, shape (3, n)
        Orthonormal columns :math:`\\mathbf{N}` spanning the allowed motions
        ``(dx [mm], dy [mm], dtheta [rad])`` about O.
    full : numpy.ndarray, shape (3, 3)
        :math:`\\mathbf{K}` before the reduction (rigid contacts' normal stiffness left out).
    """

    matrix: np.ndarray
    basis: np.ndarray
    full: np.ndarray

    @property
    def dof(self) -> int:
        """Number of first-order degrees of freedom left by the rigid contacts."""
        return self.basis.shape[1]


def reduced_stiffness(grasp: Grasp) -> ReducedStiffness:
    """Reduced stiffness of a grasp in equilibrium (rigid contacts as constraints)."""
    if not isinstance(grasp, Grasp):
        raise ValueError(f"grasp must be a graspnb.Grasp, got {type(grasp).__name__}")
    K = grasp.stiffness_matrix(rigid_as_zero=True)
    C = grasp.constraint_rows()
    if C.shape[0] == 0:
        return ReducedStiffness(K, np.eye(3), K)
    _, sv, Vt = np.linalg.svd(C)
    rank = int(np.sum(sv > 1e-12 * max(sv[0], 1.0)))
    N = Vt[rank:].T
    return ReducedStiffness(N.T @ K @ N, N, K)


@dataclass(frozen=True)
class Stability:
    """Verdict on one grasp.

    Attributes
    ----------
    stable : bool or None
        None when no degree of freedom is left (stability is not a question
        of stiffness then: the paper's N/A).
    reason : str
        Why, in words.
    eigenvalues : numpy.ndarray
        Eigenvalues of the symmetric reduced stiffness, ascending (mixed units:
        only their signs are frame- and unit-independent).
    modes : numpy.ndarray, shape (3, n)
        The matching motions ``(dx, dy, dtheta)`` about O, as columns.
    """

    stable: bool | None
    reason: str
    eigenvalues: np.ndarray
    modes: np.ndarray

    @property
    def margin(self) -> float:
        """Smallest eigenvalue of the reduced stiffness (nan when no DOF is left)."""
        return float(self.eigenvalues[0]) if self.eigenvalues.size else float("nan")


def assess_stability(grasp: Grasp, rtol: float = 1e-12) -> Stability:
    """Whether the grasp is stable, and why (positive definiteness of K).

    Parameters
    ----------
    grasp : Grasp
        In equilibrium; otherwise ``ValueError``.
    rtol : float
        An eigenvalue within ``rtol * max|K|`` of zero counts as zero (marginal).
    """
    red = reduced_stiffness(grasp)
    # Zero is judged against the scale of the whole K, not of the reduced block,
    # which is exactly zero at r* when only one DOF is left.
    scale = float(np.max(np.abs(red.full)))
    if red.dof == 0:
        return Stability(None, "no degree of freedom: the rigid contacts fix the object to "
                         "first order, so K says nothing about stability (N/A)",
                         np.empty(0), np.empty((3, 0)))
    K = 0.5 * (red.matrix + red.matrix.T)  # symmetric at equilibrium, up to rounding
    values, vectors = np.linalg.eigh(K)
    modes = red.basis @ vectors
    tol = rtol * max(scale, 1e-300)
    low, mode = values[0], np.round(modes[:, 0], 6).tolist()
    if low > tol:
        return Stability(True, f"positive definite on {red.dof} DOF (smallest eigenvalue "
                         f"{low:.6g})", values, modes)
    if low < -tol:
        return Stability(False, f"not positive definite: eigenvalue {low:.6g} < 0 along the "
                         f"motion (dx, dy, dtheta) = {mode}", values, modes)
    return Stability(False, f"marginal: K is singular along the motion {mode}", values, modes)


def is_stable(grasp: Grasp) -> bool:
    """True when :func:`assess_stability` finds K positive definite."""
    return assess_stability(grasp).stable is True


@dataclass(frozen=True)
class Threshold:
    """A critical distance and its stable side: stable for ``r <relation> r_star``."""

    r_star: float
    relation: str

    def __str__(self):
        return f"r {self.relation} {self.r_star:.12g}"


def critical_distance(make_grasp: Callable[[float], Grasp], bracket=(-1000.0, 1000.0),
                      samples: int = 201, xtol: float = 1e-12) -> Threshold:
    """Critical distance r* of a grasp parametrised by r, found numerically.

    The smallest eigenvalue of the reduced stiffness is sampled over
    ``bracket`` and the one sign change is refined by bisection.

    Parameters
    ----------
    make_grasp : callable
        ``r [mm] -> Grasp``, in equilibrium for every r.
    bracket : (float, float)  [mm]
    samples : int
        Grid points for locating the sign change (at least 3).
    xtol : float  [mm]
        Bisection stops when the interval is shorter than ``xtol * max(1, |r|)``.

    Raises
    ------
    ValueError
        If no degree of freedom is left, or the stability does not change
        exactly once inside ``bracket``.
    """
    if not callable(make_grasp):
        raise ValueError("make_grasp must be a callable r -> Grasp")
    lo = _validate.real(bracket[0], "bracket[0]")
    hi = _validate.real(bracket[1], "bracket[1]")
    if not lo < hi:
        raise ValueError(f"bracket must be (low, high) with low < high, got {bracket}")
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 3:
        raise ValueError(f"samples must be an integer >= 3, got {samples!r}")

    def margin(r):
        verdict = assess_stability(make_grasp(r))
        if verdict.stable is None:
            raise ValueError(f"at r = {r} the grasp has no degree of freedom: {verdict.reason}")
        return verdict.margin

    grid = np.linspace(lo, hi, samples)
    signs = np.sign([margin(r) for r in grid])
    changes = np.flatnonzero(signs[:-1] * signs[1:] < 0)
    if changes.size != 1:
        raise ValueError(f"the stability changes {changes.size} times in bracket {bracket}; "
                         "give a bracket that holds exactly one critical distance")
    a, b = grid[changes[0]], grid[changes[0] + 1]
    sign_a = signs[changes[0]]
    while b - a > xtol * max(1.0, abs(a)):
        mid = 0.5 * (a + b)
        if mid in (a, b):
            break
        if np.sign(margin(mid)) == sign_a:
            a = mid
        else:
            b = mid
    return Threshold(0.5 * (a + b), ">" if sign_a < 0 else "<")


def margin_curve(make_grasp: Callable[[float], Grasp], r_values) -> np.ndarray:
    """Smallest eigenvalue of the reduced stiffness for each r (nan where no DOF)."""
    return np.array([assess_stability(make_grasp(float(v))).margin for v in r_values])


def reduced_stiffness_symbolic(K, constraint_rows=()):
    """Symbolic reduced stiffness :math:`N^T K N`; ``N`` spans the null space of the rows."""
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
