r"""From contacts to the grasp: paper Eqs. 6–7, for any number of planar contacts.

A grasp is a list of :class:`Contact`. Each contact is given in the global
frame O by where it touches the object and the direction in which the finger
pushes; :meth:`Contact.frame` turns that into the paper's
:math:`(\Phi_i, d_{x_i}, d_{y_i})` of Fig. 2 (see ``GEOMETRY.md``: the local
:math:`y_i` axis is :math:`(\sin\Phi_i, \cos\Phi_i)` and the contact point is
:math:`p_i = -R(\Phi_i)^T d_i`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import numpy as np
import sympy as sp

from . import _validate
from .contact import check_curvatures, local_stiffness

phi, d_x, d_y = sp.symbols("Phi_i d_x_i d_y_i", real=True)


def transformation_symbolic(angle=phi, dx=d_x, dy=d_y):
    r"""Transformation matrix :math:`\mathbf{T}_i`, paper Eq. 7.

    .. math::
        \mathbf{T}_i = \begin{bmatrix} \cos\Phi_i & -\sin\Phi_i & d_{y_i} \\
        \sin\Phi_i & \cos\Phi_i & -d_{x_i} \\ 0 & 0 & 1 \end{bmatrix}

    It maps the object's motion :math:`(\Delta x, \Delta y, \Delta\theta)` about
    O to its motion at :math:`O_i` in the local frame.
    """
    return sp.Matrix([[sp.cos(angle), -sp.sin(angle), dy],
                      [sp.sin(angle), sp.cos(angle), -dx],
                      [0, 0, 1]])


def grasp_stiffness_symbolic(transformations, local_stiffnesses):
    r""":math:`\mathbf{K}_{tot} = \sum_i \mathbf{T}_i^T \mathbf{K}_i \mathbf{T}_i`, paper Eq. 6."""
    if len(transformations) != len(local_stiffnesses):
        raise ValueError("transformations and local_stiffnesses must have the same length, got "
                         f"{len(transformations)} and {len(local_stiffnesses)}")
    K = sp.zeros(3, 3)
    for T, K_i in zip(transformations, local_stiffnesses, strict=True):
        K += T.T * K_i * T
    return K.applyfunc(sp.simplify)


@cache
def _numeric_transformation():
    return sp.lambdify((phi, d_x, d_y), transformation_symbolic(), modules="numpy")


@dataclass(frozen=True)
class Contact:
    """One frictionless contact of a planar grasp.

    Parameters
    ----------
    position : array_like, shape (2,)  [mm]
        Contact point in the global frame O.
    direction : array_like, shape (2,)
        Direction of the finger's force on the object; normalised here.
    finger_curvature : float  [1/mm]
        :math:`K_A`, signed (negative is concave); ``inf`` for a pointed tip.
    object_curvature : float  [1/mm]
        :math:`K_B`, signed; ``inf`` at a vertex of the object.
    stiffness : float  [N/mm]
        Normal stiffness :math:`k_n \\ge 0`; ``inf`` for a rigid contact.
    preload : float  [N]
        Initial contact force :math:`F_{n0} \\ge 0`.
    """

    position: np.ndarray
    direction: np.ndarray
    finger_curvature: float
    object_curvature: float
    stiffness: float
    preload: float

    def __post_init__(self):
        position = _validate.vector2(self.position, "position")
        direction = _validate.vector2(self.direction, "direction")
        norm = float(np.hypot(*direction))
        if norm == 0.0:
            raise ValueError("direction must be a non-zero vector (the line of the contact force)")
        ka, kb = check_curvatures(self.finger_curvature, self.object_curvature)
        set_ = object.__setattr__
        set_(self, "position", position)
        set_(self, "direction", direction / norm)
        set_(self, "finger_curvature", ka)
        set_(self, "object_curvature", kb)
        set_(self, "stiffness", _validate.real(self.stiffness, "stiffness", allow_inf=True,
                                               minimum=0.0))
        set_(self, "preload", _validate.real(self.preload, "preload", minimum=0.0))

    @property
    def rigid(self) -> bool:
        """True for infinite normal stiffness: the contact is a constraint."""
        return math.isinf(self.stiffness)

    def frame(self) -> tuple[float, float, float]:
        r"""The paper's :math:`(\Phi_i, d_{x_i}, d_{y_i})` [rad, mm, mm] of this contact."""
        nx, ny = self.direction
        angle = math.atan2(nx, ny)
        c, s = math.cos(angle), math.sin(angle)
        px, py = self.position
        return angle, -(c * px - s * py), -(s * px + c * py)

    def transformation(self) -> np.ndarray:
        """Numeric :math:`\\mathbf{T}_i` of Eq. 7, shape (3, 3)."""
        return np.array(_numeric_transformation()(*self.frame()), dtype=float)

    def local_stiffness(self, rigid_as_zero: bool = False) -> np.ndarray:
        """Numeric :math:`\\mathbf{K}_i` of Eq. 5; a rigid contact's k can be left out."""
        k = 0.0 if (rigid_as_zero and self.rigid) else self.stiffness
        return local_stiffness(self.finger_curvature, self.object_curvature, k, self.preload)

    def preload_wrench(self) -> np.ndarray:
        """Wrench ``(F_x, F_y, M_O)`` [N, N, N mm] of the preload on the object about O."""
        fx, fy = self.preload * self.direction
        px, py = self.position
        return np.array([fx, fy, px * fy - py * fx])

    def moved(self, rotation: float, translation) -> Contact:
        """The same contact after a rigid motion of the whole grasp [rad, mm]."""
        c, s = math.cos(rotation), math.sin(rotation)
        R = np.array([[c, -s], [s, c]])
        shift = _validate.vector2(translation, "translation")
        return Contact(R @ self.position + shift, R @ self.direction, self.finger_curvature,
                       self.object_curvature, self.stiffness, self.preload)


class Grasp:
    """A planar grasp: any number of :class:`Contact` on one rigid object.

    Parameters
    ----------
    contacts : sequence of Contact
    equilibrium_tolerance : float
        Relative tolerance on the net preload wrench for :meth:`in_equilibrium`.
    """

    def __init__(self, contacts, equilibrium_tolerance: float = 1e-9):
        contacts = list(contacts)
        if not contacts:
            raise ValueError("contacts must hold at least one Contact")
        for i, c in enumerate(contacts):
            if not isinstance(c, Contact):
                raise ValueError(f"contacts[{i}] must be a graspnb.Contact, got {type(c).__name__}")
        self.contacts = tuple(contacts)
        self.equilibrium_tolerance = _validate.real(equilibrium_tolerance,
                                                    "equilibrium_tolerance", minimum=0.0)

    def __len__(self):
        return len(self.contacts)

    def __repr__(self):
        return f"Grasp({len(self)} contacts, rigid={[c.rigid for c in self.contacts]})"

    def net_wrench(self) -> np.ndarray:
        """Sum of the preload wrenches ``(F_x, F_y, M_O)`` [N, N, N mm] on the object."""
        return sum(c.preload_wrench() for c in self.contacts)

    def _wrench_scale(self) -> float:
        size = max(1.0, max(float(np.hypot(*c.position)) for c in self.contacts))
        return max(sum(c.preload for c in self.contacts), 1e-300) * size

    def in_equilibrium(self) -> bool:
        """Whether the preloads balance, to the relative ``equilibrium_tolerance``."""
        residual = float(np.max(np.abs(self.net_wrench())))
        return residual <= self.equilibrium_tolerance * self._wrench_scale()

    def stiffness_matrix(self, require_equilibrium: bool = True,
                         rigid_as_zero: bool = False) -> np.ndarray:
        r""":math:`\mathbf{K}_{tot} = \sum_i \mathbf{T}_i^T \mathbf{K}_i \mathbf{T}_i`, paper Eq. 6.

        Parameters
        ----------
        require_equilibrium : bool
            K_tot is the tangent stiffness about an equilibrium only when the
            preloads balance; otherwise a ``ValueError`` is raised, unless this
            is False (then the sum is returned as it is, for study).
        rigid_as_zero : bool
            Leave out the normal stiffness of rigid contacts (their preload
            terms stay). Without it a rigid contact raises ``ValueError``.

        Returns
        -------
        numpy.ndarray, shape (3, 3)  [N/mm, N, N mm], about O, order (x, y, theta)
        """
        rigid = [i for i, c in enumerate(self.contacts) if c.rigid]
        if rigid and not rigid_as_zero:
            raise ValueError(f"contacts {rigid} are rigid (stiffness=inf), so K_tot is not "
                             "finite; use graspnb.reduced_stiffness(grasp) instead")
        if require_equilibrium and not self.in_equilibrium():
            raise ValueError("the preloads are not in equilibrium (net wrench "
                             f"{np.round(self.net_wrench(), 12).tolist()} N, N, N mm), so K_tot "
                             "is not a stiffness about an equilibrium")
        K = np.zeros((3, 3))
        for c in self.contacts:
            T = c.transformation()
            K += T.T @ c.local_stiffness(rigid_as_zero=True) @ T
        return K

    def constraint_rows(self) -> np.ndarray:
        """Rows of the rigid contacts' first-order constraints, shape (m, 3).

        A rigid contact allows no indentation: :math:`\\Delta y_i = 0`, the second
        row of :math:`\\mathbf{T}_i`.
        """
        rows = [c.transformation()[1] for c in self.contacts if c.rigid]
        return np.array(rows).reshape(-1, 3)

    def moved(self, rotation: float, translation) -> Grasp:
        """The whole grasp after a rigid motion [rad, mm]."""
        return Grasp([c.moved(rotation, translation) for c in self.contacts],
                     self.equilibrium_tolerance)
