"""A grasp file moved, turned or written in another length unit: the same grasp."""

import math
import tomllib

import numpy as np


def _rotation(angle_degrees: float, dimension: int) -> np.ndarray:
    a = math.radians(angle_degrees)
    if dimension == 2:
        return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    axis = np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K  # Rodrigues


def _value(v) -> str:
    if isinstance(v, str):
        return '"' + v + '"'
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    v = float(v)
    return ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)


def moved_text(path, shift=0.0, degrees=0.0, unit=1.0) -> str:
    """The grasp file at ``path`` turned by ``degrees``, shifted by ``shift`` [mm] along
    every axis and written in a length unit ``1 / unit`` mm (unit 1000: micrometres):
    positions and radii times ``unit``, stiffness divided by it, preloads kept. Its
    planar ``[outline]`` is left out (a drawing is not needed here); a spatial file's
    ellipsoid or sphere is written as an ``[ellipsoid]`` table, moved with the grasp."""
    with open(path, "rb") as handle:
        data = tomllib.load(handle)
    d = len(data["contact"][0]["point"])
    R, offset = _rotation(degrees, d), np.full(d, float(shift))
    lines = [f"{key} = {_value(data[key])}" for key in ("name", "equilibrium_tolerance")
             if key in data]
    shape = data.get("outline", {})
    if "sphere" in shape:
        shape = {"ellipsoid": {"semi_axes": [shape["sphere"]["radius"]] * 3,
                               "centre": shape["sphere"].get("centre", [0.0, 0.0, 0.0])}}
    e = data.get("ellipsoid", shape.get("ellipsoid"))
    if e is not None:
        axes = np.array(e.get("axes", np.eye(3))) @ R.T
        centre = R @ np.array(e.get("centre", [0.0, 0.0, 0.0])) + offset
        lines += ["[ellipsoid]", f"semi_axes = {_value(np.array(e['semi_axes']) * unit)}",
                  f"axes = {_value(axes)}", f"centre = {_value(centre * unit)}"]
    for c in data["contact"]:
        lines.append("[[contact]]")
        for key, v in c.items():
            if key == "point":
                v = (R @ np.array(v, dtype=float) + offset) * unit
            elif key in ("normal", "finger_direction", "object_direction"):
                v = R @ np.array(v, dtype=float)
            elif "radi" in key:
                v = np.array(v, dtype=float) * unit
            elif key in ("stiffness", "tangential_stiffness"):
                v = float(v) / unit
            elif key == "rotational_stiffness":
                v = float(v) * unit
            lines.append(f"{key} = {_value(v)}")
    return "\n".join(lines) + "\n"
