r"""Radius and curvature of a contact surface, and which pairs the model covers.

Everything in graspnb that turns a radius into a curvature, or asks whether a finger
and an object can touch as the model of Eq. 5 needs, calls this module.

Conventions: a radius :math:`\rho` [mm] is signed, negative for a concave surface;
0 is a sharp point and ``inf`` a flat surface. The curvature is :math:`K = 1/\rho`
[1/mm], so a sharp point has :math:`K = \infty` and a flat surface :math:`K = 0`.
A finger of curvature :math:`K_A` and an object of curvature :math:`K_B` are inside
the model when they are not both sharp and :math:`K_A + K_B > 0`: otherwise the
contact cannot roll (a flat finger on a flat face, or a concave surface round a
tighter convex one).
"""

from __future__ import annotations

import math

import numpy as np

#: What a surface is at a contact, by its signed radius: the one vocabulary.
SURFACE_KINDS = ("sharp", "convex", "flat", "concave")
#: The same kinds said of a finger's tip.
TIP_WORDS = {"sharp": "pointed", "convex": "round", "flat": "flat", "concave": "concave"}
#: The object-side words of :data:`SURFACE_KINDS`.
OBJECT_WORDS = {"sharp": "vertex", "convex": "convex", "flat": "face", "concave": "concave"}


def surface_kind(radius) -> np.ndarray:
    """What a surface is, by its signed radius [mm]: one of :data:`SURFACE_KINDS`.

    ``0`` is ``'sharp'`` (a point, an edge, a vertex), ``inf`` is ``'flat'``, a positive
    radius ``'convex'``, a negative one ``'concave'``. Every part of graspnb that asks what
    kind of tip or surface a contact has asks this function (its words for a tip or an
    object: :data:`TIP_WORDS`, :data:`OBJECT_WORDS`).

    Parameters
    ----------
    radius : array_like  [mm]
        Not ``nan`` or ``-inf`` (``ValueError``).

    Returns
    -------
    numpy.ndarray of str, the shape of ``radius`` (a 0-d array for a number: ``str()`` it)
    """
    rho = checked_radii(radius, "radius")
    return np.select([rho == 0, np.isinf(rho), rho > 0], ["sharp", "flat", "convex"],
                     "concave").astype(str)


def curvature_kind(curvature) -> np.ndarray:
    """:func:`surface_kind` of a signed curvature [1/mm] (``inf`` sharp, 0 flat)."""
    return surface_kind(radius_from_curvature(curvature))


#: What a finger tip is, by its radius or its two principal radii (:func:`tip_kind`).
TIP_KINDS = ("pointed", "edge", "round", "flat", "concave")


def tip_kind(radius) -> str:
    """A finger's tip in words, one of :data:`TIP_KINDS`.

    From one radius [mm], or a spatial tip's two principal radii: ``'concave'`` if a radius
    is negative, ``'pointed'`` if every radius is 0, ``'flat'`` if every one is ``inf``,
    ``'edge'`` if one is 0 and the other not (sharp across one direction only), else
    ``'round'`` (a sphere, a barrel, or a cylinder when one radius is ``inf``).
    """
    kinds = {str(k) for k in np.ravel(surface_kind(radius))}
    if "concave" in kinds:
        return "concave"
    if kinds == {"sharp"}:
        return "pointed"
    if kinds == {"flat"}:
        return "flat"
    return "edge" if "sharp" in kinds else "round"


def checked_radii(radius, name: str) -> np.ndarray:
    """Signed radii [mm] as floats: numbers, 0 (sharp) or inf (flat); not nan or -inf."""
    values = np.asarray(radius)
    if values.dtype == bool or not np.issubdtype(values.dtype, np.number) or np.iscomplexobj(
            values):
        raise ValueError(f"{name} must be real numbers [mm], got {radius!r}")
    values = values.astype(float)
    if np.any(np.isnan(values)) or np.any(values == -np.inf):
        raise ValueError(f"{name} must be a radius [mm]: a number, 0 (sharp) or inf (flat); "
                         f"negative is concave; got {radius!r}")
    return values


def curvature_from_radius(radius, name: str = "radius") -> np.ndarray:
    """Signed curvature [1/mm] of a signed radius [mm]: 0 -> inf (sharp), inf -> 0 (flat).

    Parameters
    ----------
    radius : array_like  [mm]
        0 is a sharp point, ``inf`` flat, negative concave; not ``nan`` or ``-inf``.
    name : str
        Named in the error for bad input.

    Returns
    -------
    numpy.ndarray, same shape  [1/mm]
    """
    rho = checked_radii(radius, name)
    with np.errstate(divide="ignore", over="ignore"):
        return np.where(rho == 0, np.inf, 1.0 / np.where(rho == 0, 1.0, rho))


def radius_from_curvature(curvature) -> np.ndarray:
    """Signed radius [mm] of a signed curvature [1/mm]; inverse of :func:`curvature_from_radius`."""
    kappa = np.asarray(curvature, dtype=float)
    with np.errstate(divide="ignore", over="ignore"):
        return np.where(kappa == 0, np.inf, 1.0 / np.where(kappa == 0, 1.0, kappa))


def radius_of(curvature: float) -> float:
    """Signed radius [mm] of one curvature [1/mm]: inf -> 0 (sharp), 0 -> inf (flat).

    Plain floats, for code that runs every simulation step; arrays:
    :func:`radius_from_curvature`.
    """
    k = float(curvature)
    return 0.0 if k == math.inf else (math.inf if k == 0.0 else 1.0 / k)


def curvature_of(radius: float) -> float:
    """Signed curvature [1/mm] of one radius [mm]: 0 -> inf (sharp), inf -> 0 (flat)."""
    rho = float(radius)
    return math.inf if rho == 0.0 else (0.0 if math.isinf(rho) else 1.0 / rho)


def inside_model(finger_curvature, object_curvature) -> np.ndarray:
    """Where a finger and an object of these curvatures [1/mm] are inside the model.

    Not both sharp (``inf``), and :math:`K_A + K_B > 0`; ``nan`` and ``-inf`` are outside.
    Arrays broadcast.
    """
    ka, kb = np.broadcast_arrays(np.asarray(finger_curvature, dtype=float),
                                 np.asarray(object_curvature, dtype=float))
    sharp = np.isposinf(ka) | np.isposinf(kb)
    with np.errstate(invalid="ignore"):
        total = np.where(sharp, np.inf, ka + kb)
        return ~(np.isposinf(ka) & np.isposinf(kb)) & (total > 0) & ~np.isnan(ka) & \
            ~np.isnan(kb) & (ka > -np.inf) & (kb > -np.inf)


def inside_model_radii(finger_radius, object_radius) -> np.ndarray:
    """:func:`inside_model` for radii [mm] (0 sharp, inf flat, negative concave)."""
    return inside_model(curvature_from_radius(finger_radius, "finger_radius"),
                        curvature_from_radius(object_radius, "object_radius"))


def why_outside(finger_curvature: float, object_curvature: float) -> str | None:
    """Why one pair of curvatures [1/mm] is outside the model, in words (None if inside)."""
    ka, kb = float(finger_curvature), float(object_curvature)
    if math.isnan(ka) or math.isnan(kb) or ka == -math.inf or kb == -math.inf:
        return "a curvature must be a number in (-inf, inf] [1/mm]"
    if ka == math.inf and kb == math.inf:
        return "a point on a point has no contact normal"
    if not (ka == math.inf or kb == math.inf) and not ka + kb > 0:
        if ka == 0 and kb == 0:
            return "a flat finger on a flat face cannot roll"
        return ("the contact cannot roll: 1/finger_radius + 1/object_radius <= 0, a flat "
                "finger on a flat or concave face, or a concave surface round a tighter one")
    return None


def check_pair(finger_curvature, object_curvature, where=None) -> None:
    """Raise ``ValueError`` unless every pair of curvatures [1/mm] is inside the model.

    ``where(index)`` names an entry of an array in the message (None: one contact).
    """
    ka, kb = np.broadcast_arrays(np.asarray(finger_curvature, dtype=float),
                                 np.asarray(object_curvature, dtype=float))
    if ka.size == 1 and why_outside(ka.flat[0], kb.flat[0]) is None:
        return  # one contact inside the model: the checks below would all pass
    at = (lambda i: "") if where is None else where
    for name, array in (("finger_curvature", ka), ("object_curvature", kb)):
        bad = np.isnan(array) | (array == -np.inf)
        if bad.any():
            i = _first(bad)
            raise ValueError(f"{name}{at(i)} must be a curvature [1/mm] in (-inf, inf], got "
                             f"{array[i]}")
    both = np.isposinf(ka) & np.isposinf(kb)
    if both.any():
        raise ValueError(f"finger_curvature and object_curvature{at(_first(both))} cannot both "
                         "be inf (a point on a point has no contact normal)")
    with np.errstate(invalid="ignore"):
        total = np.where(np.isposinf(ka) | np.isposinf(kb), np.inf, ka + kb)
    bad = ~(total > 0)
    if bad.any():
        i = _first(bad)
        raise ValueError(f"finger_curvature + object_curvature must be > 0 so that the contact "
                         f"can roll, got {ka[i]} + {kb[i]}{' at ' + at(i) if at(i) else ''}; a "
                         "flat finger on a flat or concave face is outside the model")


def _first(mask) -> tuple:
    return tuple(int(i) for i in np.argwhere(mask)[0]) if mask.ndim else ()
