"""Batch verdicts against minimal numpy computations of the same matrices, side by side.

Run from the repository root with the project's venv:

    PYTHONPATH=. .venv/bin/python benchmarks/verdicts.py [--samples 100000] [--repeat 5]
        [--tips mixed pointed] [--spatial pointed "round 5 mm" flat] [--loop 300]
        [--baseline DIR]

For each sample (planar: :func:`graspnb.studies.survey.sample_grasps`, three contacts;
spatial: :func:`graspnb.studies.spatial_survey.sample_geometry`, six fingers on ellipsoids)
it times, interleaved round by round, and prints the medians (and minima) per grasp:

* ``assess_many(grasps)`` (the spectrum too) and ``assess_many(grasps, spectrum=False)``;
* the planar *margin floor*: Eq. 6 assembled about the centroid, rotations scaled by the RMS
  contact distance L, symmetrised, Jacobi-equilibrated, its smallest eigenvalue by
  ``numpy.linalg.eigvalsh`` (a verdict and a margin, no rounding bound);
* the planar *sign floor*: the same matrix, Sylvester's criterion by closed-form minors (a
  verdict only);
* the spatial floor: K_tot (6 x 6) about the centroid in the verdict's coordinates
  (translations and J^(1/2) times rotations, J the contacts' second moment), from the
  contacts' kinematics that the grasp holds, and its ``eigvalsh``;
* with ``--loop``, ``assess_stability`` one grasp at a time on the first grasps;
* with ``--baseline DIR`` (another checkout, e.g. ``git archive`` of an older commit),
  that tree's ``assess_many`` on the same grasps, in the same rounds (its package is
  loaded under another name, so both run in this process).

The floors are written here for comparison only; they share no code with the verdict. The
agreement of their signs with the verdicts is printed (they have no marginal verdict, so
they can differ only where the verdict is not stable or unstable).
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np


def planar_matrix(g):
    """K_tot about the centroid in (dx, dy, L dtheta) for pointed and flat tips (m, 3, 3)."""
    p, u = g.position, g.direction
    q = p - p.mean(axis=1, keepdims=True)
    L = np.sqrt((q**2).sum(axis=-1).mean(axis=1))[:, None]
    angle = np.arctan2(u[..., 0], u[..., 1])
    c, s = np.cos(angle), np.sin(angle)
    dx = -(c * q[..., 0] - s * q[..., 1])
    dy = -(s * q[..., 0] + c * q[..., 1])
    T = np.zeros(p.shape[:2] + (3, 3))
    T[..., 0, 0], T[..., 0, 1], T[..., 0, 2] = c, -s, dy / L
    T[..., 1, 0], T[..., 1, 1], T[..., 1, 2] = s, c, -dx / L
    T[..., 2, 2] = 1.0 / L
    pointed = np.isinf(g.finger_curvature)
    K = np.zeros(p.shape[:2] + (3, 3))
    K[..., 1, 1] = g.stiffness
    K[..., 0, 2] = np.where(pointed, g.preload, 0.0)
    K[..., 2, 0] = np.where(pointed, 0.0, -g.preload)
    Kt = (np.swapaxes(T, -1, -2) @ K @ T).sum(axis=1)
    return 0.5 * (Kt + np.swapaxes(Kt, 1, 2))


def _equilibrated(K):
    d = 1.0 / np.sqrt(np.abs(np.diagonal(K, axis1=1, axis2=2)) + 1e-300)
    return K * d[:, :, None] * d[:, None, :]


def planar_sign_floor(g):
    """Positive definite by leading minors, shape (m,) of bool."""
    A = _equilibrated(planar_matrix(g))
    a, b, c = A[:, 0, 0], A[:, 1, 1], A[:, 2, 2]
    e, f, h = A[:, 0, 1], A[:, 0, 2], A[:, 1, 2]
    minor2 = a * b - e * e
    minor3 = a * (b * c - h * h) - e * (e * c - h * f) + f * (e * h - b * f)
    return (a > 0) & (minor2 > 0) & (minor3 > 0)


def planar_margin_floor(g):
    """Smallest eigenvalue of the equilibrated matrix, shape (m,)."""
    return np.linalg.eigvalsh(_equilibrated(planar_matrix(g)))[:, 0]


def spatial_floor(g):
    """Smallest eigenvalue of K_tot (6 x 6) about the centroid, rotations J^(1/2)-scaled."""
    p = g.position
    m, n, _ = p.shape
    a = p - p.mean(axis=1, keepdims=True)
    J = (np.sum(a**2, axis=-1).mean(axis=1)[:, None, None] * np.eye(3)
         - np.einsum("mni,mnj->mij", a, a) / n)
    j, U = np.linalg.eigh(J)
    turn = (U / np.sqrt(j)[:, None, :]) @ np.swapaxes(U, 1, 2)
    RT = np.swapaxes(g.frames(), -1, -2)
    cross = np.zeros((m, n, 3, 3))
    cross[..., 0, 1], cross[..., 0, 2], cross[..., 1, 2] = -a[..., 2], a[..., 1], -a[..., 0]
    cross -= np.swapaxes(cross, -1, -2)
    T = np.zeros((m, n, 6, 6))
    T[..., :3, :3] = RT
    T[..., :3, 3:] = -RT @ cross @ turn[:, None]
    T[..., 3:, 3:] = RT @ turn[:, None]
    # The local stiffness from the solved contact kinematics X: dF_t = -F g, dM_t = F J u.
    X, F = g.kinematics(), g.preload[..., None]
    K = np.zeros((m, n, 6, 6))
    K[..., 0:2, [0, 1, 3, 4]] = -F[..., None] * X[..., 2:4, :]
    K[..., 3, [0, 1, 3, 4]] = -F * X[..., 1, :]
    K[..., 4, [0, 1, 3, 4]] = F * X[..., 0, :]
    K[..., 2, 2] = g.stiffness
    Kt = (np.swapaxes(T, -1, -2) @ K @ T).sum(axis=1)
    return np.linalg.eigvalsh(0.5 * (Kt + np.swapaxes(Kt, 1, 2)))[:, 0]


def load_tree(path: Path, name: str = "graspnb_baseline"):
    """The graspnb package of another checkout, imported as ``name``."""
    spec = importlib.util.spec_from_file_location(
        name, path / "graspnb" / "__init__.py", submodule_search_locations=[str(path / "graspnb")])
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def as_baseline(base, grasps):
    """The same grasps as the baseline's arrays."""
    if grasps.dimension == 2:
        cls = importlib.import_module(f"{base.__name__}.model.grasp").GraspArray
    else:
        cls = importlib.import_module(f"{base.__name__}.model.spatial").SpatialGraspArray
    return cls(**{name: getattr(grasps, name) for name in grasps._field_names},
               equilibrium_tolerance=grasps.equilibrium_tolerance)


def rounds(functions, repeat):
    """Median and minimum time [s] of each function, called in turn ``repeat`` times."""
    times = {name: [] for name in functions}
    for f in functions.values():  # warm up
        f()
    for _ in range(repeat):
        for name, f in functions.items():
            start = time.perf_counter()
            f()
            times[name].append(time.perf_counter() - start)
    return {name: (statistics.median(t), min(t)) for name, t in times.items()}


def report(title, m, results, floor):
    print(f"\n{title}, {m} grasps (median, min per grasp; ratio of medians to {floor}):")
    base = results[floor][0]
    for name, (median, low) in results.items():
        print(f"  {name:34s} {median / m * 1e6:8.3f} us  ({low / m * 1e6:7.3f})"
              f"  {median / base:6.2f}x")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--tips", nargs="*", default=["mixed", "pointed"])
    parser.add_argument("--spatial", nargs="*", default=["pointed", "round 5 mm", "flat"])
    parser.add_argument("--loop", type=int, default=0, help="grasps timed one at a time")
    parser.add_argument("--baseline", type=Path, help="another checkout to time beside this one")
    args = parser.parse_args()

    from graspnb import assess_many, assess_stability
    from graspnb.studies import spatial_survey
    from graspnb.studies.survey import sample_grasps

    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} at the start, "
          f"{os.cpu_count()} cores")
    base = None if args.baseline is None else load_tree(args.baseline.resolve())

    def with_baseline(functions, g):
        if base is not None:
            old = as_baseline(base, g)
            functions["baseline assess_many"] = lambda: base.assess_many(old)
            functions["baseline (spectrum=False)"] = lambda: base.assess_many(old,
                                                                              spectrum=False)
        return functions

    m = args.samples
    for tips in args.tips:
        g = sample_grasps(tips, 3, m, seed=7).grasps
        results = rounds(with_baseline({
            "assess_many": lambda g=g: assess_many(g),
            "assess_many(spectrum=False)": lambda g=g: assess_many(g, spectrum=False),
            "margin floor (eigvalsh)": lambda g=g: planar_margin_floor(g),
            "sign floor (minors)": lambda g=g: planar_sign_floor(g),
        }, g), args.repeat)
        v = assess_many(g)
        agree = np.mean(v.stable == (planar_margin_floor(g) > 0))
        report(f"planar, {tips} tips (sign agreement {agree:.6f})", m, results,
               "margin floor (eigvalsh)")
        if args.loop:
            count = min(args.loop, m)
            single = [g.grasp(i) for i in range(count)]
            start = time.perf_counter()
            for grasp in single:
                assess_stability(grasp)
            print(f"  assess_stability, one grasp at a time: "
                  f"{(time.perf_counter() - start) / count * 1e6:.0f} us per grasp")
    geometry = spatial_survey.sample_geometry(np.random.default_rng(7), m)
    for tip in args.spatial:
        g = geometry.grasps(spatial_survey.TIPS[tip])
        results = rounds(with_baseline({
            "assess_many": lambda g=g: assess_many(g),
            "assess_many(spectrum=False)": lambda g=g: assess_many(g, spectrum=False),
            "spatial floor (eigvalsh)": lambda g=g: spatial_floor(g),
        }, g), args.repeat)
        v = assess_many(g)
        agree = np.mean(v.stable == (spatial_floor(g) > 0))
        report(f"spatial, {tip} tips (sign agreement {agree:.6f})", m, results,
               "spatial floor (eigvalsh)")
    print(f"\nload average {' '.join(f'{x:.2f}' for x in os.getloadavg())} at the end")


if __name__ == "__main__":
    main()
