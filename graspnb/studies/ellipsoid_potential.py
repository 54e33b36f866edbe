r"""The exact potential of an ellipsoid held by fingers on springs (40-digit mpmath).

An independent route to the spatial :math:`\mathbf{K}_{tot}`: nothing here uses the contact
model of :mod:`graspnb.model.spatial`, only the geometry of the moved ellipsoid. Each
finger slides along a fixed axis, the inward contact normal :math:`\mathbf{n}_i` at rest, on
a spring of stiffness :math:`k_i` with preload :math:`F_i`. For a pose of the object
(translation :math:`\mathbf{t}`, rotation :math:`\mathbf{R} = \exp[\boldsymbol\phi]_\times`
about O; the ellipsoid's form becomes :math:`\mathbf{A}' = \mathbf{R}\mathbf{A}\mathbf{R}^T`
and its centre :math:`\mathbf{c}' = \mathbf{R}\mathbf{c} + \mathbf{t}`), the finger's
compression :math:`s_i` is how far its tip is pushed back along its axis to stay on the
surface:

- pointed: where the axis meets the moved ellipsoid, the outer root of
  :math:`(\mathbf{p}_i - s\,\mathbf{n}_i - \mathbf{c}')^T\mathbf{A}'(\mathbf{p}_i -
  s\,\mathbf{n}_i - \mathbf{c}') = 1`;
- a sphere of radius :math:`\rho`: where the axis meets the surface offset by
  :math:`\rho` (the closest point of the ellipsoid to the tip's centre, by Newton);
- flat (the face normal to the axis): the support function,
  :math:`s = -\mathbf{n}_i\cdot\mathbf{c}' + \sqrt{\mathbf{n}_i^T\mathbf{A}'^{-1}
  \mathbf{n}_i} + \mathbf{n}_i\cdot\mathbf{p}_i`.

.. math:: V(\mathbf{t}, \boldsymbol\phi) = \sum_i F_i s_i + \tfrac12 k_i s_i^2 .

Measured along the axis rather than the common normal, :math:`s_i` agrees with the
overlap of a fixed finger to second order, so at an equilibrium the Hessian of V is
:math:`\mathbf{K}_{tot}` (:meth:`HeldEllipsoid.hessian`, central differences at 40 digits
with a step of 1e-12), and a rigid finger's first-order constraint is
:math:`\nabla s_i \cdot \Delta q = 0` (:meth:`HeldEllipsoid.compression_gradient`).

Units: mm, N, rad.
"""

from __future__ import annotations

from dataclasses import dataclass

import mpmath as mp
import numpy as np

#: Tip kinds.
TIPS = ("pointed", "round", "flat")
DIGITS = 40
_STEP = "1e-12"


def _vec(v):
    return mp.matrix([mp.mpf(float(x)) for x in v])


def _dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def rotation(phi):
    """:math:`\\exp[\\phi]_\\times` by Rodrigues' formula (mpmath)."""
    angle = mp.sqrt(sum(c**2 for c in phi))
    K = mp.matrix([[0, -phi[2], phi[1]], [phi[2], 0, -phi[0]], [-phi[1], phi[0], 0]])
    if angle == 0:
        return mp.eye(3)
    return mp.eye(3) + mp.sin(angle) / angle * K + (1 - mp.cos(angle)) / angle**2 * K * K


@dataclass(frozen=True)
class HeldEllipsoid:
    """An ellipsoid held by fingers on springs along fixed axes.

    Parameters
    ----------
    semi_axes : array_like, shape (3,)  [mm]
    rotation : array_like, shape (3, 3)
        Columns: the semi-axes' directions in frame O.
    centre : array_like, shape (3,)  [mm]
    points, normals : array_like, shape (n, 3)
        Contact points on the surface [mm] and inward unit normals (the fingers' axes).
    tips : sequence of {'pointed', 'round', 'flat'}
        The words of :data:`graspnb.model.curvature.TIP_WORDS` (round: a sphere).
    tip_radius : array_like, shape (n,)  [mm]
        Used for round tips.
    stiffness, preload : array_like, shape (n,)  [N/mm], [N]
        Finite (a rigid finger is a constraint: see :meth:`compression_gradient`).
    """

    semi_axes: np.ndarray
    rotation: np.ndarray
    centre: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    tips: tuple
    tip_radius: np.ndarray
    stiffness: np.ndarray
    preload: np.ndarray

    def __post_init__(self):
        for tip in self.tips:
            if tip not in TIPS:
                raise ValueError(f"tips must each be one of {TIPS}, got {tip!r}")
        n = len(self.tips)
        for name in ("points", "normals"):
            if np.shape(getattr(self, name)) != (n, 3):
                raise ValueError(f"{name} must have shape ({n}, 3), one row per tip")
        for name in ("tip_radius", "stiffness", "preload"):
            if np.shape(getattr(self, name)) != (n,):
                raise ValueError(f"{name} must have shape ({n},), one value per tip")
        if not np.all(np.isfinite(self.stiffness)):
            raise ValueError("stiffness must be finite: a rigid finger has no potential")

    def compressions(self, pose) -> list:
        """Each spring's compression :math:`s_i` [mm] at ``pose`` (t [mm], phi [rad])."""
        t, phi = pose[:3], pose[3:]
        R = rotation(phi)
        Q = mp.matrix(np.asarray(self.rotation, dtype=float).tolist())
        axes = [mp.mpf(float(a)) for a in self.semi_axes]
        A = R * Q * mp.diag([1 / a**2 for a in axes]) * Q.T * R.T
        A_inv = R * Q * mp.diag([a**2 for a in axes]) * Q.T * R.T
        c = R * _vec(self.centre) + mp.matrix(list(t))
        out = []
        for p, n, tip, r in zip(self.points, self.normals, self.tips, self.tip_radius,
                                strict=True):
            p, n = _vec(p), _vec(n)
            if tip == "flat":
                out.append(-_dot(n, c) + mp.sqrt(_dot(n, A_inv * n)) + _dot(n, p))
            elif tip == "pointed":
                d = p - c
                a2, a1, a0 = _dot(n, A * n), _dot(n, A * d), _dot(d, A * d) - 1
                out.append((a1 + mp.sqrt(a1**2 - a2 * a0)) / a2)
            else:
                out.append(_sphere_compression(A, c, p, n, mp.mpf(float(r))))
        return out

    def potential(self, pose):
        """V at ``pose`` [N mm] (mpmath)."""
        return sum(mp.mpf(float(f)) * s + mp.mpf(float(k)) * s**2 / 2 for f, k, s in zip(
            self.preload, self.stiffness, self.compressions(pose), strict=True))

    def hessian(self) -> np.ndarray:
        """Hessian of V at rest [N/mm, N, N mm], order (x, y, z, phi_x, phi_y, phi_z)."""
        with mp.workdps(DIGITS):
            h = mp.mpf(_STEP)

            def V(*steps):
                pose = [mp.mpf(0)] * 6
                for i, sign in steps:
                    pose[i] += sign * h
                return self.potential(pose)

            V0 = V()
            H = np.zeros((6, 6))
            for i in range(6):
                H[i, i] = float((V((i, 1)) - 2 * V0 + V((i, -1))) / h**2)
                for j in range(i):
                    H[i, j] = H[j, i] = float((V((i, 1), (j, 1)) - V((i, 1), (j, -1))
                                               - V((i, -1), (j, 1)) + V((i, -1), (j, -1)))
                                              / (4 * h**2))
            return H

    def compression_gradient(self) -> np.ndarray:
        """:math:`\\partial s_i / \\partial q` at rest, shape (n, 6), by central differences."""
        with mp.workdps(DIGITS):
            h = mp.mpf(_STEP)
            rows = np.zeros((len(self.tips), 6))
            for j in range(6):
                plus, minus = [mp.mpf(0)] * 6, [mp.mpf(0)] * 6
                plus[j], minus[j] = h, -h
                rows[:, j] = [float((a - b) / (2 * h)) for a, b in zip(
                    self.compressions(plus), self.compressions(minus), strict=True)]
            return rows


def _sphere_compression(A, c, p, n, r):
    """s with dist(p - (r + s) n, ellipsoid) = r, by Newton on (mu, s).

    The closest point of the ellipsoid to the tip's centre z is x = (I + mu A)^-1 z with
    x^T A x = 1, and its distance is mu |A x|.
    """
    x0 = p - c
    mu, s = r / mp.sqrt(_dot(A * x0, A * x0)), mp.mpf(0)
    for _ in range(50):
        M = mp.eye(3) + mu * A
        x = mp.lu_solve(M, p - (r + s) * n - c)
        Ax = A * x
        residual = mp.matrix([_dot(x, Ax) - 1, mu**2 * _dot(Ax, Ax) - r**2])
        dx_dmu, dx_ds = -mp.lu_solve(M, Ax), -mp.lu_solve(M, n)
        AAx = A * Ax
        jacobian = mp.matrix([[2 * _dot(Ax, dx_dmu), 2 * _dot(Ax, dx_ds)],
                              [2 * mu * _dot(Ax, Ax) + 2 * mu**2 * _dot(AAx, dx_dmu),
                               2 * mu**2 * _dot(AAx, dx_ds)]])
        step = mp.lu_solve(jacobian, residual)
        mu, s = mu - step[0], s - step[1]
        if abs(step[1]) < mp.mpf(10) ** (-mp.mp.dps + 2) * r:
            return s
    raise RuntimeError("sphere tip: Newton did not converge")  # pragma: no cover
