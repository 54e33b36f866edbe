"""Sampled grasps with contacts at zero preload, of every kind, for the tests of the verdict.

Each family is a balanced grasp (from the surveys' samplers) with one to three more contacts
at zero preload appended: the balance is untouched. The same seed gives the same grasps, so
that ``unloaded_before.json`` (the verdicts of the code before the exact test of unloaded
contacts) can be compared with today's.
"""

from __future__ import annotations

import numpy as np

from graspnb.model.friction import StickingGraspArray
from graspnb.model.grasp import GraspArray
from graspnb.studies import ellipsoids
from graspnb.studies.survey import sample_grasps

INF = np.inf


def _planar_extra(rng, m, u, rigid_share):
    angle = rng.uniform(0, 2 * np.pi, (m, u))
    radius = rng.uniform(25.0, 60.0, (m, u))
    position = radius[..., None] * np.stack([np.cos(angle), np.sin(angle)], -1)
    tilt = angle + np.pi + rng.uniform(-0.4, 0.4, (m, u))
    direction = np.stack([np.cos(tilt), np.sin(tilt)], -1)
    finger = rng.choice([INF, 0.0, 0.1, 0.03], (m, u))
    obj = rng.choice([0.0, 1 / 40, 1 / 80, INF], (m, u))
    obj = np.where((finger == 0) & (obj == 0), 1 / 40, obj)
    obj = np.where(np.isinf(finger) & np.isinf(obj), 0.0, obj)
    k = np.where(rng.random((m, u)) < rigid_share, INF, rng.uniform(10.0, 100.0, (m, u)))
    return position, direction, finger, obj, k


def planar(kind: str, stiffness: str, samples: int, seed: int, extra=(1, 2, 3)):
    """Sampled planar grasps (survey tips ``kind``, ``stiffness`` 'finite' or 'rigid') with
    ``u`` unloaded contacts appended, u cycling through ``extra``; a list of GraspArray."""
    rng = np.random.default_rng(seed)
    out = []
    for u in extra:
        base = sample_grasps(kind, 3, samples, rng, stiffness).grasps
        m = len(base)
        position, direction, finger, obj, k = _planar_extra(rng, m, u, 0.3)
        out.append(GraspArray(np.concatenate([base.position, position], 1),
                              np.concatenate([base.direction, direction], 1),
                              np.concatenate([base.finger_curvature, finger], 1),
                              np.concatenate([base.object_curvature, obj], 1),
                              np.concatenate([base.stiffness, k], 1),
                              np.concatenate([base.preload, np.zeros((m, u))], 1),
                              base.equilibrium_tolerance))
    return out


def sticking(samples: int, seed: int):
    """Planar mixed grasps with unloaded contacts, every contact sticking (k_t sampled)."""
    rng = np.random.default_rng(seed)
    out = []
    for grasps in planar("mixed", "finite", samples, seed + 1):
        k_t = rng.uniform(5.0, 50.0, grasps.preload.shape)
        out.append(StickingGraspArray.from_grasps(grasps, k_t, INF))
    return out


def spatial(samples: int, seed: int, extra=(1, 2, 3)):
    """Six-finger ellipsoid grasps (three antipodal pairs) with ``u`` unloaded fingers more."""
    rng = np.random.default_rng(seed)
    out = []
    for u in extra:
        axes = rng.uniform(10.0, 40.0, (samples, 3))
        Q = np.linalg.qr(rng.normal(size=(samples, 3, 3)))[0]
        keep, points, weights = ellipsoids.antipodal_pairs(rng, axes, Q)
        axes, Q = axes[keep], Q[keep]
        m = keep.size
        more = ellipsoids.surface_point(axes, Q, np.zeros((m, 3)), rng.normal(size=(m, u, 3)))
        points = np.concatenate([points, more], 1)
        tips = rng.choice([0.0, 3.0, 8.0, 30.0, INF], (m, 6 + u))
        k = np.where(rng.random((m, 6 + u)) < 0.25, INF, rng.uniform(10.0, 100.0, (m, 6 + u)))
        preload = np.concatenate([4.0 * weights, np.zeros((m, u))], 1)
        out.append(ellipsoids.ellipsoid_grasp(axes, Q, np.zeros((m, 3)), points, tips, k,
                                              preload))
    return out


def families():
    """Every family, by name: a list of grasp arrays each."""
    return {
        **{f"planar {kind} {stiffness}": planar(kind, stiffness, 250, seed)
           for seed, (kind, stiffness) in enumerate(
               [(k, s) for k in ("mixed", "pointed", "flat") for s in ("finite", "rigid")])},
        "sticking": sticking(200, 40),
        "spatial": spatial(300, 50),
    }
