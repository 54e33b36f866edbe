import os

os.environ.setdefault("MPLBACKEND", "Agg")  # before anything imports pyplot

import numpy as np
import pytest

from graspnb import Contact, Grasp


def random_equilibrium_grasp(rng, n_contacts=4, curved=True, rigid=()):
    """A random grasp whose positive preloads balance (rejection sampling).

    The preloads are the null vector of the 3 x n wrench matrix; draws are
    repeated until it has one sign. Curvatures are random and finite (some
    concave) with K_A + K_B > 0, or the pointed/flat limits when not curved.
    """
    for _ in range(10_000):
        points = rng.uniform(-40.0, 40.0, (n_contacts, 2))
        if n_contacts == 3:  # three forces balance only when their lines meet
            meet = rng.uniform(-20.0, 20.0, 2)
            normals = (meet - points) / np.linalg.norm(meet - points, axis=1)[:, None]
        else:
            angles = rng.uniform(0.0, 2 * np.pi, n_contacts)
            normals = np.c_[np.cos(angles), np.sin(angles)]
        W = np.array([normals[:, 0], normals[:, 1],
                      points[:, 0] * normals[:, 1] - points[:, 1] * normals[:, 0]])
        null = np.linalg.svd(W)[2][-1]
        if np.all(null > 0.05) or np.all(null < -0.05):
            break
    else:  # pragma: no cover
        raise RuntimeError("no equilibrium grasp found")
    preloads = 5.0 * np.abs(null) / np.abs(null).max()
    contacts = []
    for i in range(n_contacts):
        if curved:
            while True:
                ka, kb = rng.uniform(-0.2, 0.5, 2)
                if ka + kb > 0.02 and min(abs(ka), abs(kb)) > 1e-3:
                    break
        else:
            ka, kb = (np.inf, 0.0) if rng.random() < 0.5 else (0.0, np.inf)
        k = np.inf if i in rigid else rng.uniform(5.0, 50.0)
        contacts.append(Contact(points[i], normals[i], ka, kb, k, preloads[i]))
    return Grasp(contacts)


@pytest.fixture
def rng():
    return np.random.default_rng(0)
