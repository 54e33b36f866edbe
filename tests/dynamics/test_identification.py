"""The matrix-pencil identification on synthetic symplectic-Euler records."""

import numpy as np
import pytest

from graspnb.dynamics.identification import matrix_pencil_poles, slow_mode_eigenvalue

#: Simulations and subprocesses: `make quick` leaves these out, `make test` runs them.
pytestmark = pytest.mark.slow


def symplectic_euler(M, C, K, x0, v0, dt, steps):
    """x_{n+1} = x_n + dt v_{n+1}, v_{n+1} = v_n + dt M^-1 (-K x_n - C v_n)."""
    Minv = np.linalg.inv(M)
    x, v = np.array(x0, float), np.array(v0, float)
    out = [x.copy()]
    for _ in range(steps):
        v = v + dt * Minv @ (-K @ x - C @ v)
        x = x + dt * v
        out.append(x.copy())
    return np.array(out)


@pytest.mark.parametrize("lam", [4.0, 0.3, 1e-3, -1e-3, -0.5])
@pytest.mark.parametrize("damping", [0.0, 0.05])
def test_one_mode_eigenvalue_is_exact(lam, damping):
    dt = 0.01
    # 10 time units: long enough to see the slow modes, short enough that
    # the fast-growing one does not swamp the record.
    record = symplectic_euler(np.eye(1), damping * np.eye(1), lam * np.eye(1), [0.0], [1e-8],
                              dt, 1000)
    found = slow_mode_eigenvalue(matrix_pencil_poles(record, 2), dt)
    assert found == pytest.approx(lam, rel=1e-7, abs=1e-12)


@pytest.mark.parametrize("lam_slow", [2e-3, -2e-3])
def test_slow_mode_among_fast_ones(lam_slow):
    """Two coupled DOF: a fast spring mode and a slow one, both seen in both channels."""
    dt = 0.01
    M = np.diag([1.0, 3.0])
    modes = np.array([[1.0, 0.4], [-0.3, 1.0]])
    K = np.linalg.inv(modes).T @ np.diag([lam_slow, 25.0]) @ np.linalg.inv(modes)
    K = 0.5 * (K + K.T)
    record = symplectic_euler(M, np.zeros((2, 2)), K, [0, 0], [1e-8, -2e-8], dt, 4000)
    found = slow_mode_eigenvalue(matrix_pencil_poles(record, 4), dt)
    expected = np.min(np.real(np.linalg.eigvals(np.linalg.solve(M, K))))
    assert np.sign(found) == np.sign(lam_slow)
    # Symplectic Euler shifts the slow eigenvalue only through its coupling to the fast mode.
    assert found == pytest.approx(expected, rel=1e-3)


@pytest.mark.parametrize("kwargs, name", [
    ({"record": np.zeros(100), "order": 2}, "identically zero"),
    ({"record": np.ones(100), "order": 0}, "order"),
    ({"record": np.ones(5), "order": 4}, "pencil"),
    ({"record": [np.nan] * 20, "order": 2}, "finite"),
])
def test_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        matrix_pencil_poles(**kwargs)


def test_bad_dt():
    with pytest.raises(ValueError, match="dt"):
        slow_mode_eigenvalue([1.0, 0.9], 0.0)


def test_growing_mode_from_a_short_record():
    dt, lam = 0.01, -2.0
    record = symplectic_euler(np.eye(1), np.zeros((1, 1)), lam * np.eye(1), [0.0], [1e-8], dt,
                              300)
    from graspnb.dynamics.identification import growing_mode_eigenvalue

    assert growing_mode_eigenvalue(matrix_pencil_poles(record, 2), dt) == pytest.approx(lam,
                                                                                       rel=1e-6)
    with pytest.raises(ValueError, match="no growing pole"):
        growing_mode_eigenvalue([0.5, 0.9], dt)


def test_reciprocal_pairs_pass_over_a_decaying_transient():
    """A solver's decaying transient can lie nearer z = 1 than a conservative slow mode.

    Symplectic Euler on a conservative system gives pole pairs z1 z2 = 1; with
    ``reciprocal`` only those count, so the transient is not taken for the slow mode.
    """
    from graspnb.dynamics.identification import slow_mode_poles

    dt, lam = 0.01, 0.05  # |1 - z| of the mode: sqrt(lam) dt = 2.2e-3
    mode = symplectic_euler(np.eye(1), np.zeros((1, 1)), lam * np.eye(1), [0.0], [1e-6], dt,
                            3000)
    transient = 1e-6 * 0.999 ** np.arange(len(mode))  # |1 - z| = 1e-3
    record = mode + transient[:, None]
    poles = matrix_pencil_poles(record, 4)
    assert slow_mode_eigenvalue(poles, dt) != pytest.approx(lam, rel=0.5)  # fooled
    assert slow_mode_eigenvalue(poles, dt, reciprocal=True) == pytest.approx(lam, rel=1e-6)
    z1, z2 = slow_mode_poles(poles, reciprocal=True)
    assert abs(z1 * z2 - 1.0) < 1e-8


def test_reciprocal_pairs_must_exist():
    with pytest.raises(ValueError, match="reciprocal"):
        slow_mode_eigenvalue([0.9, 0.8, 0.5 + 0.1j, 0.5 - 0.1j], 0.01, reciprocal=True)


@pytest.mark.parametrize("tolerance", [0.0, -1.0, np.nan])
def test_bad_tolerance(tolerance):
    with pytest.raises(ValueError, match="tolerance"):
        slow_mode_eigenvalue([0.9, 0.8], 0.01, reciprocal=True, tolerance=tolerance)


def test_halves_in_one_pass_match_separate_fits():
    """The noise estimate's three fits share one pass over the record, with no other change."""
    from graspnb.dynamics.identification import matrix_pencil_poles_and_halves

    dt = 0.01
    M = np.diag([1.0, 3.0])
    K = np.array([[26.0, -3.0], [-3.0, 0.5]])
    record = symplectic_euler(M, np.zeros((2, 2)), K, [0, 0], [1e-8, -2e-8], dt, 3001)
    half = len(record) // 2
    together = matrix_pencil_poles_and_halves(record, 4)
    apart = [matrix_pencil_poles(part, 4, pencil=200)
             for part in (record, record[:half], record[half:])]
    for got, expected in zip(together, apart, strict=True):
        np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(expected), atol=1e-12)
