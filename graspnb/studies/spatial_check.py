r"""The MuJoCo check of spatial grasps, side by side with the model.

The dynamic check (:mod:`graspnb.dynamics.spatial`) never sees the verdict; this module
puts the two next to each other:

- :func:`model_eigenvalue`: the model's generalised eigenvalue, the smallest
  :math:`\lambda` of :math:`\mathbf{K}_{tot} v = \lambda \mathbf{M} v`, with
  :math:`\mathbf{M}` the inertia that the object's pose sees in the simulation (the
  object about O, plus each sprung slider, which follows its contact's compression);
- :func:`model_threshold`: where the verdict changes along a one-parameter family of
  spatial grasps, by the one search (:func:`graspnb.model.search.search`);
- :func:`compare_threshold`: the MuJoCo threshold from simulated motion alone
  (:func:`graspnb.dynamics.threshold.resolved_threshold`) beside the model's.

Units: mm, g, ms, N.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..dynamics.spatial import SpatialModel, SpatialSettings, inertia_tensor
from ..dynamics.threshold import SimulatedThreshold, resolved_threshold
from ..model.search import Evaluation, NoSingleChange, search
from ..model.spatial import SpatialGraspArray
from ..model.stability import assess_many

_FIELDS = ("position", "direction", "finger_radii", "object_radii", "stiffness", "preload",
           "finger_axis", "object_axis")


def mass_matrix(grasp: SpatialGraspArray, settings: SpatialSettings) -> np.ndarray:
    """The inertia [g, g mm, g mm²] that the object's pose (about O) sees in the scene.

    The object (mass, inertia about its centre of mass, the centre's offset), plus each
    sprung slider: it moves by its contact's compression, the contact's constraint row
    times the motion (rigid fingers are fixed).
    """
    s = settings
    c = np.asarray(s.centre_of_mass, dtype=float)
    C = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    M = np.zeros((6, 6))
    M[:3, :3] = s.object_mass * np.eye(3)
    M[:3, 3:], M[3:, :3] = -s.object_mass * C, s.object_mass * C
    M[3:, 3:] = inertia_tensor(s.object_inertia) - s.object_mass * C @ C
    for row, rigid in zip(grasp.normal_rows()[0], grasp.rigid[0], strict=True):
        if not rigid:
            M += s.slider_mass * np.outer(row, row)
    return M


def model_eigenvalue(grasp: SpatialGraspArray, settings: SpatialSettings) -> float:
    """The smallest :math:`\\lambda` [1/ms²] of :math:`\\mathbf{K}_{tot} v = \\lambda\\mathbf{M}v`.

    Springs only (no rigid contact), one grasp in equilibrium.
    """
    K = grasp.stiffness_matrices()[0]
    L_inv = np.linalg.inv(np.linalg.cholesky(mass_matrix(grasp, settings)))
    A = L_inv @ K @ L_inv.T
    return float(np.linalg.eigvalsh(0.5 * (A + A.T))[0])


def _stack(grasps) -> SpatialGraspArray:
    first = grasps[0]
    return SpatialGraspArray(*(np.concatenate([getattr(g, f) for g in grasps]) for f in _FIELDS),
                             equilibrium_tolerance=first.equilibrium_tolerance)


def model_threshold(make_grasp: Callable[[float], SpatialGraspArray], bracket):
    """Where the verdict on ``make_grasp(r)`` changes in ``bracket``: the one change.

    Returns
    -------
    graspnb.model.search.Change
        ``value`` [the parameter's unit], ``uncertainty``, ``stable_above``.
    """
    def evaluate(_rows, x):
        x = np.asarray(x, dtype=float)
        verdicts = assess_many(_stack([make_grasp(float(v)) for v in x.ravel()]),
                               spectrum=False, higher_order=False)
        return Evaluation.from_verdicts(verdicts, shape=x.shape)

    lo, hi = bracket
    found = search(evaluate, (lo, hi), scale=0.5 * (hi - lo), samples=41, points=3)
    if len(found.changes) != 1:
        raise NoSingleChange(f"the verdict changes {len(found.changes)} times in {bracket}")
    return found.changes[0]


@dataclass(frozen=True)
class Comparison:
    """A threshold found by MuJoCo and by the model.

    Attributes
    ----------
    simulated : SimulatedThreshold
    model : float
        The model's value [the parameter's unit].
    error : float
        ``simulated.r_star - model``.
    """

    simulated: SimulatedThreshold
    model: float
    error: float


def compare_threshold(make_grasp, shape, bracket, model_bracket,
                      settings: SpatialSettings | None = None) -> Comparison:
    """MuJoCo's threshold in ``bracket`` beside the model's (searched in ``model_bracket``).

    ``bracket`` must hold only the one change and lie where the slow mode is the one
    that changes sign (see :func:`graspnb.dynamics.threshold.resolved_threshold`).
    """
    settings = SpatialSettings() if settings is None else settings
    model = model_threshold(make_grasp, model_bracket).value

    def make(r):
        return SpatialModel(make_grasp(r), shape, settings)

    found = resolved_threshold(make, bracket, make(bracket[0]).resolution)
    return Comparison(found, model, found.r_star - model)
