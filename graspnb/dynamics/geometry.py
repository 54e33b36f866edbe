"""Plane geometry for the dynamic check: distances between convex shapes, and hulls.

Plain numpy, no pymunk: the collision model (:mod:`graspnb.dynamics.collision`) uses it
to build objects that touch each finger only at its contact, and the drawings use the
hull.
"""

from __future__ import annotations

import numpy as np


def segment_distance(a0, a1, b0, b1):
    """Distance [mm] between segments a0a1 and b0b1 (either may be a point), broadcast."""
    a0, a1, b0, b1 = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (a0, a1, b0, b1)))
    d1, d2, r = a1 - a0, b1 - b0, a0 - b0
    a = np.sum(d1 * d1, axis=-1)
    e = np.sum(d2 * d2, axis=-1)
    b = np.sum(d1 * d2, axis=-1)
    c = np.sum(d1 * r, axis=-1)
    f = np.sum(d2 * r, axis=-1)
    safe_a, safe_e = np.where(a > 0, a, 1.0), np.where(e > 0, e, 1.0)
    denom = a * e - b * b
    # Closest points of the two lines, clamped to the segments (Ericson, Real-Time
    # Collision Detection, 5.1.9), with the point cases a = 0 or e = 0.
    s = np.where(denom > 1e-14 * a * e, np.clip((b * f - c * e) / np.where(denom > 0, denom, 1.0),
                                                0.0, 1.0), 0.0)
    s = np.where(e > 0, s, np.clip(-c / safe_a, 0.0, 1.0))
    u = np.where(e > 0, (b * s + f) / safe_e, 0.0)
    clamped = np.clip(u, 0.0, 1.0)
    s = np.where((u != clamped) & (e > 0), np.clip((b * clamped - c) / safe_a, 0.0, 1.0), s)
    s = np.where(a > 0, s, 0.0)
    clamped = np.where(a > 0, clamped, np.clip(f / safe_e, 0.0, 1.0))
    gap = (a0 + s[..., None] * d1) - (b0 + clamped[..., None] * d2)
    return np.sqrt(np.sum(gap * gap, axis=-1))


def edges(vertices: np.ndarray):
    """Edges of a polygon (a point is one degenerate edge, a segment one edge)."""
    if len(vertices) <= 2:
        return vertices[:1], vertices[-1:]
    return vertices, np.roll(vertices, -1, axis=0)


def cross(u, v):
    """z-component of the cross product of planar vectors, broadcast."""
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def inside(points, vertices) -> np.ndarray:
    """Which points (shape (..., 2)) lie in a convex polygon (never in a point or segment)."""
    points = np.asarray(points, dtype=float)
    if len(vertices) < 3:
        return np.zeros(points.shape[:-1], dtype=bool)
    a, b = edges(vertices)
    turns = cross(b - a, points[..., None, :] - a)
    return np.all(turns >= 0, axis=-1) | np.all(turns <= 0, axis=-1)


def distance(vertices_a, radius_a, vertices_b, radius_b) -> float:
    """Distance [mm] between two convex shapes given as cores and radii (0 if they overlap)."""
    a0, a1 = edges(vertices_a)
    b0, b1 = edges(vertices_b)
    d = float(np.min(segment_distance(a0[:, None], a1[:, None], b0[None], b1[None])))
    if inside(vertices_a[0], vertices_b) or inside(vertices_b[0], vertices_a):
        d = 0.0
    return max(0.0, d - radius_a - radius_b)


def turn(a, b, c) -> float:
    """z of (b - a) x (c - a): positive for a left turn."""
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def convex_hull(points: np.ndarray) -> np.ndarray:
    pts = sorted(map(tuple, np.round(points, 9)))

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and turn(out[-2], out[-1], p) <= 0:
                out.pop()
            out.append(p)
        return out[:-1]

    return np.array(half(pts) + half(pts[::-1]))
