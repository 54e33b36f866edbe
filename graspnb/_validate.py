"""Input checks shared by the public functions.

Every public entry point validates its arguments here, so that bad input is
reported with the argument's name and the accepted range instead of failing
somewhere inside numpy or sympy.
"""

from __future__ import annotations

import math
from numbers import Real

import numpy as np


def real(value, name: str, *, allow_inf: bool = False, minimum: float | None = None,
         strict: bool = False, allow_negative_inf: bool = False) -> float:
    """Return ``value`` as a float after checking type, finiteness and range."""
    if isinstance(value, bool) or not isinstance(value, (Real, np.floating, np.integer)):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    x = float(value)
    if math.isnan(x):
        raise ValueError(f"{name} must be a number, got nan")
    if math.isinf(x) and not ((allow_inf and x > 0) or (allow_negative_inf and x < 0)):
        accepted = ("a number or +-inf" if allow_inf and allow_negative_inf else
                    "finite or +inf" if allow_inf else "finite")
        raise ValueError(f"{name} must be {accepted}, got {x}")
    if minimum is not None:
        if strict and not x > minimum:
            raise ValueError(f"{name} must be > {minimum}, got {x}")
        if not strict and not x >= minimum:
            raise ValueError(f"{name} must be >= {minimum}, got {x}")
    return x


def curvature(value, name: str) -> float:
    """A signed curvature [1/mm]: finite, or +inf for a sharp point."""
    if isinstance(value, bool) or not isinstance(value, (Real, np.floating, np.integer)):
        raise ValueError(f"{name} must be a real curvature [1/mm] in (-inf, inf], got {value!r}")
    x = float(value)
    if math.isnan(x) or x == -math.inf:
        raise ValueError(f"{name} must be a curvature [1/mm] in (-inf, inf], got {x}")
    return x


def vector2(value, name: str) -> np.ndarray:
    """A finite planar vector, shape (2,)."""
    raw = np.asarray(value, dtype=object) if not isinstance(value, np.ndarray) else value
    if isinstance(value, (str, bytes)) or any(
            isinstance(x, (bool, np.bool_, str, bytes)) for x in np.ravel(raw)):
        raise ValueError(f"{name} must be 2 finite numbers, got {value!r}")
    if isinstance(value, np.ndarray) and value.dtype == bool:
        raise ValueError(f"{name} must be 2 finite numbers, got {value!r}")
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be 2 finite numbers, got {value!r}") from None
    if v.shape != (2,):
        raise ValueError(f"{name} must have shape (2,), got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be finite, got {v.tolist()}")
    return v


def triple(values, name: str, check) -> tuple:
    """Three values (one per finger of Fig. 1), each passed through ``check``."""
    if isinstance(values, (str, bytes)) or not hasattr(values, "__len__"):
        raise ValueError(f"{name} must be a sequence of 3 values, got {values!r}")
    if len(values) != 3:
        raise ValueError(f"{name} must have 3 values (fingers 1, 2, 3), got {len(values)}")
    return tuple(check(v, f"{name}[{i}]") for i, v in enumerate(values))


def count(value, name: str, minimum: int = 0, maximum: int | None = None) -> int:
    """An integer (any integer type, not bool) in ``[minimum, maximum]``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if value < minimum or (maximum is not None and value > maximum):
        upper = f" and <= {maximum}" if maximum is not None else ""
        raise ValueError(f"{name} must be an integer >= {minimum}{upper}, got {value!r}")
    return int(value)


def per_contact(value, name: str, shape: tuple, dtype=float) -> np.ndarray:
    """One value, one per contact (shape ``(n,)``), or one per grasp and contact ``(m, n)``.

    Returns a read-only array of ``shape``; anything else (a list of the wrong length,
    say, which numpy would broadcast) is refused with the accepted shapes.
    """
    raw = np.asarray(value)
    if dtype is bool:
        if raw.dtype != bool:
            raise ValueError(f"{name} must be booleans, got dtype {raw.dtype}")
    elif raw.dtype == bool or not np.issubdtype(raw.dtype, np.number) or np.iscomplexobj(raw):
        raise ValueError(f"{name} must be real numbers, got dtype {raw.dtype}")
    m, n = shape
    if raw.shape not in ((), (n,), (m, n)):
        raise ValueError(f"{name} must be one value, one per contact (shape ({n},)) or one "
                         f"per grasp and contact ({m}, {n}), got shape {raw.shape}")
    array = np.broadcast_to(raw.astype(dtype), shape).copy()
    if dtype is not bool and np.isnan(array).any():
        raise ValueError(f"{name} must not be nan")
    array.setflags(write=False)
    return array


def real_array(values, name: str, shape=None, allow_nan: bool = False) -> np.ndarray:
    """A float array (no bools, strings, objects or complex numbers), optionally of ``shape``."""
    array = np.asarray(values)
    if array.dtype == bool or not np.issubdtype(array.dtype, np.number):
        raise ValueError(f"{name} must be an array of real numbers, got dtype {array.dtype}")
    if np.iscomplexobj(array):
        raise ValueError(f"{name} must be real, got complex values")
    array = array.astype(float)
    if shape is not None and array.shape != tuple(shape):
        raise ValueError(f"{name} must have shape {tuple(shape)}, got {array.shape}")
    if not allow_nan and np.isnan(array).any():
        raise ValueError(f"{name} must not be nan")
    return array


def vector(value, name: str, size: int, what: str = "numbers") -> np.ndarray:
    """``size`` finite numbers (no bools or strings), such as a velocity (vx, vy, omega)."""
    raw = np.asarray(value, dtype=object)
    if raw.shape != (size,) or any(isinstance(x, (bool, np.bool_, str, bytes)) for x in raw):
        raise ValueError(f"{name} must be {size} {what}, got {value!r}")
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {size} {what}, got {value!r}") from None
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def bracket(value, name: str = "bracket", unit: str = "mm", infinite: bool = False):
    """``(low, high)`` with ``low < high``; finite unless ``infinite``."""
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 2:
        raise ValueError(f"{name} must be two numbers (low, high) [{unit}], got {value!r}")
    lo = real(value[0], f"{name}[0]", allow_inf=infinite, allow_negative_inf=infinite)
    hi = real(value[1], f"{name}[1]", allow_inf=infinite, allow_negative_inf=infinite)
    if not lo < hi:
        raise ValueError(f"{name} must be (low, high) with low < high, got {tuple(value)}")
    return lo, hi


def choice(value, name: str, accepted) -> str:
    """One of ``accepted`` (strings)."""
    if not isinstance(value, str) or value not in accepted:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, accepted))}, got {value!r}")
    return value
