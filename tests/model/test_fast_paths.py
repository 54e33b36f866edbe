"""The short cuts of the batch verdicts are exact special cases of the general computations.

Each fast path of graspnb.model.definiteness (and of the terms the grasps supply) against
the computation it stands for: the entrywise Jacobi against LAPACK and against itself on
one grasp; the stiff-term sort skipped only where nothing can be stiff; the congruence
sums without the zero entries; Eq. 5 and Eq. 7 filled entry by entry against their
generated forms; the spatial transformations and preload terms against the public arrays;
norms, one grasp and many.
"""

import numpy as np
import pytest

from graspnb import assess_many
from graspnb.model import _batch, _numeric_forms, definiteness
from graspnb.model.contact import local_stiffness_array
from graspnb.model.grasp import _numeric_transformation, congruence
from graspnb.model.spatial import (
    _preload_terms,
    _scaled_transformations,
    stiffness_from_kinematics,
    transformation_array,
    turn_scale,
)
from graspnb.studies import spatial_survey
from graspnb.studies.survey import sample_grasps

EPS = np.finfo(float).eps


def _symmetric(rng, f, m, kind):
    A = rng.normal(size=(f, f, m))
    A = A + A.transpose(1, 0, 2)
    if kind == "graded":  # soft among stiff: scales from 1 to 1e12
        d = 10.0 ** rng.uniform(0, 12, (f, m))
        A = A * np.sqrt(d[:, None] * d[None, :])
    elif kind == "dominant":
        A = 0.05 * A + np.eye(f)[:, :, None] * rng.uniform(1, 100, (1, f, m))
    elif kind == "degenerate":  # repeated eigenvalues and exact zeros
        Q = np.linalg.qr(rng.normal(size=(m, f, f)))[0]
        w = rng.choice([0.0, 1.0, 2.0], (m, f))
        A = np.einsum("mij,mj,mkj->ikm", Q, w, Q)
        A = 0.5 * (A + A.transpose(1, 0, 2))
    return A


@pytest.mark.parametrize("f", [1, 2, 3, 6])
@pytest.mark.parametrize("kind", ["random", "graded", "dominant", "degenerate"])
def test_jacobi_agrees_with_lapack(f, kind):
    rng = np.random.default_rng(f)
    A = _symmetric(rng, f, 500, kind)
    values, vectors = _batch.jacobi_eigh(A)
    reference = np.linalg.eigvalsh(A.transpose(2, 0, 1)).T
    size = np.max(np.abs(reference), axis=0)
    assert np.all(np.diff(values, axis=0) >= 0)
    assert np.all(np.abs(values - reference) <= 50 * f * EPS * size + 1e-300)
    # Orthonormal eigenvectors, A v = lambda v to rounding.
    V = vectors.transpose(2, 0, 1)
    np.testing.assert_allclose(np.swapaxes(V, 1, 2) @ V, np.broadcast_to(np.eye(f), V.shape),
                               atol=50 * f * EPS)
    residual = A.transpose(2, 0, 1) @ V - V * values.T[:, None, :]
    assert np.all(np.abs(residual) <= 50 * f * EPS * size[:, None, None] + 1e-300)


def test_jacobi_keeps_the_small_eigenvalues_of_a_graded_matrix():
    """Relative accuracy where LAPACK has only absolute accuracy (Demmel and Veselic)."""
    rng = np.random.default_rng(3)
    m = 200
    d = np.stack([np.full(m, 1e16), np.full(m, 1e8), np.ones(m)])
    C = rng.uniform(0.1, 0.5, (3, 3, m))
    C = 0.5 * (C + C.transpose(1, 0, 2))
    C[[0, 1, 2], [0, 1, 2]] = 1.0  # scaled diagonally dominant
    A = np.sqrt(d[:, None] * d[None, :]) * C
    values, _ = _batch.jacobi_eigh(A)
    # The smallest is about det(A) / (product of the two others), to the relative digits.
    exact = np.linalg.det(C.transpose(2, 0, 1)) * np.prod(d, axis=0) / (values[1] * values[2])
    np.testing.assert_allclose(values[0], exact, rtol=1e-8)


def test_jacobi_of_one_grasp_is_its_jacobi_in_a_batch():
    """Each grasp rotates until it has converged, and no more: the batch changes nothing,
    nor do the blocks the batch is cut into."""
    rng = np.random.default_rng(4)
    A = np.concatenate([_symmetric(rng, 3, 6000, kind) for kind in
                        ("random", "graded", "dominant", "degenerate")], axis=2)
    values, vectors = _batch.jacobi_eigh(A)
    assert A.shape[2] > _batch.BLOCK
    for i in rng.choice(A.shape[2], 40, replace=False):
        w, v = _batch.jacobi_eigh(A[:, :, i:i + 1])
        assert np.array_equal(w[:, 0], values[:, i])
        assert np.array_equal(v[:, :, 0], vectors[:, :, i])


def test_jacobi_of_one_matrix_in_floats_is_its_jacobi_on_arrays():
    """A batch of one is rotated in Python floats: the same operations, the same bits."""
    rng = np.random.default_rng(16)
    cases = [_symmetric(rng, f, 300, kind) for f in (1, 2, 3, 6)
             for kind in ("random", "graded", "dominant", "degenerate")]
    special = np.zeros((3, 3, 4))
    special[:, :, 1] = np.diag([1e300, 1.0, -1e-300])
    special[0, 1, 1] = special[1, 0, 1] = 1e150
    special[:, :, 2] = [[0.0, 1e-300, 0.0], [1e-300, -0.0, 2.0], [0.0, 2.0, 0.0]]
    special[:, :, 3] = [[1e308, 1e-308, 0.0], [1e-308, -1e308, 0.0], [0.0, 0.0, 5e-324]]
    for A in cases + [special]:
        for order in (True, False):
            values, vectors = _batch.jacobi_eigh(A, order=order)
            for i in range(A.shape[2]):
                w, v = _batch.jacobi_eigh(A[:, :, i:i + 1], order=order)
                assert np.array_equal(w[:, 0], values[:, i])
                assert np.array_equal(v[:, :, 0], vectors[:, :, i])


def test_the_lowest_of_unordered_eigenvalues():
    rng = np.random.default_rng(5)
    for f in (1, 2, 3, 5):
        A = _symmetric(rng, f, 300, "degenerate" if f > 1 else "random")
        values, vectors = _batch.jacobi_eigh(A, order=False)
        low, x, second = definiteness._lowest(values, vectors)
        ordered = np.sort(values, axis=0)
        assert np.array_equal(low, ordered[0])
        assert np.array_equal(second, ordered[1] if f > 1 else np.full(300, np.inf))
        np.testing.assert_allclose(np.abs(np.einsum("ijm,jm->im", A, x)),
                                   np.abs(low * x), atol=1e-13)


def test_the_stiff_term_sort_is_skipped_only_where_nothing_can_be_stiff():
    rng = np.random.default_rng(6)
    m, s = 4000, 7
    mags = 10.0 ** rng.uniform(-3, 3, (s, m))
    huge = rng.random((s, m)) < 0.1
    mags = np.where(huge, mags * 10.0 ** rng.uniform(0, 40, (s, m)), mags)
    mags[:, :50] = 0.0
    fixed = 10.0 ** rng.uniform(-4, 2, m)
    fixed[:20] = 0.0
    marks = definiteness._stiff_marks(mags, fixed)
    assert marks.any() and not marks.all()
    assert np.array_equal(marks, definiteness.stiff_terms(mags.T, fixed).T)


def test_the_rolling_terms_are_computed_where_their_bound_allows_a_stiff_one():
    """The bound of the spatial split is at least the magnitude it stands for."""
    g = spatial_survey.sample_geometry(np.random.default_rng(7), 300)
    for tip in (0.0, 5.0, 1e9, np.inf):
        grasps = g.grasps(tip)
        T = grasps._verdict_frame()[2]
        preload = grasps.preload.T
        every = np.arange(len(grasps))
        magnitude = definiteness._rolling_terms(grasps, T, preload, every)[4]
        bound = definiteness._rolling_bound(grasps, T, preload)
        assert np.all(magnitude <= bound)


def _planar_cases():
    """Pointed and flat tips, and round ones of radii from 1e-300 to 1e300 mm."""
    rng = np.random.default_rng(8)
    g = sample_grasps("mixed", 4, 500, seed=8).grasps
    shape = g.preload.shape
    round_ = rng.random(shape) < 0.5
    return [g, g.replace(
        finger_curvature=np.where(round_, 10.0 ** rng.uniform(-300, 300, shape),
                                  g.finger_curvature),
        object_curvature=np.where(round_, rng.choice([0.0, 0.3], shape), g.object_curvature))]


def test_eq5_entry_by_entry_is_its_generated_form():
    """The per-entry choice of the pointed, flat and finite forms, bit for bit."""
    for g in _planar_cases():
        ka, kb, k, f = g.finger_curvature, g.object_curvature, g.stiffness, g.preload
        K = local_stiffness_array(ka, kb, k, f)
        assert np.array_equal(local_stiffness_array(ka, kb, k, f, first=True),
                              np.moveaxis(K, (-2, -1), (0, 1)))
        pointed, flat = np.isinf(ka), np.isinf(kb)
        finite = ~(pointed | flat)
        scale = np.where(finite, np.maximum(np.abs(ka), np.abs(kb)), 1.0)
        with np.errstate(over="ignore"):
            forms = {
                "pointed": _numeric_forms.local_stiffness_pointed(kb, k, f),
                "flat": _numeric_forms.local_stiffness_flat(ka, k, f),
                "finite": _numeric_forms.local_stiffness_finite(
                    scale, np.where(finite, ka / scale, 1.0), np.where(finite, kb / scale, 1.0),
                    k, f)}
        for name, where in (("pointed", pointed), ("flat", flat), ("finite", finite)):
            for index, entry in enumerate(forms[name]):
                want = np.broadcast_to(entry, ka.shape)[where]
                assert np.array_equal(K[..., index // 3, index % 3][where], want)


def test_eq7_with_one_cosine_is_its_generated_form():
    for g in _planar_cases():
        p, n = g.position, g.direction
        angle = np.arctan2(n[..., 0], n[..., 1])
        c, s = np.cos(angle), np.sin(angle)
        generated = _numeric_transformation()(angle, -(c * p[..., 0] - s * p[..., 1]),
                                              -(s * p[..., 0] + c * p[..., 1]))
        assert np.array_equal(g.transformations(), generated)
        assert np.array_equal(g._transformations_first("O"), generated.transpose(2, 3, 1, 0))


def test_congruence_sums_without_the_zero_entries():
    rng = np.random.default_rng(9)
    T = rng.normal(size=(3, 3, 4, 50))
    K = rng.normal(size=(3, 3, 4, 50)) * (rng.random((3, 3, 1, 1)) < 0.5)
    K[1, 1, 2, 3] = np.inf  # an overflowing term: the careful product of congruence
    T[:, 1, 2, 3] = 0.0
    for A in (K, np.where(np.isinf(K), 0.0, K), np.zeros_like(K)):
        for absolute in (False, True):
            B = np.abs(A) if absolute else A
            want = congruence(T.transpose(3, 2, 0, 1), B.transpose(3, 2, 0, 1)).sum(axis=1)
            got = definiteness._congruence_sum(T, A, absolute).transpose(2, 0, 1)
            np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13)


def test_the_spatial_terms_are_the_public_arrays():
    g = spatial_survey.sample_geometry(np.random.default_rng(10), 200).grasps(5.0)
    centroid, length = g.reference()
    arms = g.position - centroid[:, None]
    turn, _ = turn_scale(arms, length)
    T = transformation_array(arms, g.frames())
    T[..., 3:] = T[..., 3:] @ turn[:, None]
    np.testing.assert_allclose(_scaled_transformations(
        np.ascontiguousarray(arms.transpose(2, 1, 0)), g.frames(), turn.transpose(1, 2, 0)),
        T.transpose(2, 3, 1, 0), rtol=0, atol=1e-14)
    # J^(-1/2) with J the contacts' second moment, against LAPACK's.
    J = (np.sum(arms**2, axis=-1).mean(axis=1)[:, None, None] * np.eye(3)
         - np.einsum("mni,mnj->mij", arms, arms) / arms.shape[1])
    j, U = np.linalg.eigh(J)
    np.testing.assert_allclose(turn, (U / np.sqrt(j)[:, None, :]) @ np.swapaxes(U, 1, 2),
                               rtol=1e-13, atol=1e-16)
    K = stiffness_from_kinematics(g.kinematics(), 0.0, g.preload)
    assert np.array_equal(_preload_terms(g.kinematics(), g.preload), K.transpose(2, 3, 1, 0))


def test_sums_term_by_term_whatever_the_batch():
    rng = np.random.default_rng(15)
    for shape in ((3, 50), (9, 50), (40, 50), (40, 4, 50), (3, 3, 50), (6, 6, 50)):
        x = rng.normal(size=shape) * 10.0 ** rng.uniform(-8, 8, shape)
        axes = 2 if len(shape) == 3 and shape[0] == shape[1] else 1
        batch = _batch.sum_leading(x, axes)
        for m in (1, 2, 3):
            for i in range(0, 50 - m, 7):
                part = _batch.sum_leading(x[..., i:i + m], axes)
                assert np.array_equal(part, batch[..., i:i + m])


def test_norms_component_by_component_are_numpys():
    from graspnb.model.grasp import _norm

    rng = np.random.default_rng(11)
    for d in (1, 2, 3):
        v = rng.normal(size=(100, 5, d)) * 10.0 ** rng.uniform(-200, 200, (100, 5, 1))
        v[0] = 0.0
        big = np.max(np.abs(v), axis=-1)
        safe = np.where(big > 0, big, 1.0)
        want = np.where(big > 0, safe * np.sqrt(np.sum((v / safe[..., None]) ** 2, axis=-1)),
                        0.0)
        assert np.array_equal(_norm(v), want)


def test_one_grasp_alone_is_the_same_grasp_in_a_batch():
    """The same numbers for a grasp alone and among others (no stiff terms here: their
    split is decided batch by batch)."""
    for grasps in (sample_grasps("mixed", 3, 400, seed=12).grasps,
                   sample_grasps("pointed", 5, 400, seed=13, distribution="central").grasps,
                   spatial_survey.sample_geometry(np.random.default_rng(14), 100).grasps(5.0)):
        batch = assess_many(grasps)
        for i in range(0, len(grasps), 37):
            one = assess_many(_one(grasps, slice(i, i + 1)))
            for field in ("status", "dof", "margin", "relative_margin", "tolerance",
                          "eigenvalues", "modes"):
                assert np.array_equal(getattr(one, field)[0], getattr(batch, field)[i],
                                      equal_nan=field in ("eigenvalues", "modes")), field


def _one(grasps, rows):
    """Grasps ``rows`` of ``grasps``, with their fields' very bits (validating them again
    would normalise the directions anew, and np.hypot rounds a lone vector otherwise than
    many)."""
    fields = {name: getattr(grasps, name) for name in grasps._field_names}
    part = type(grasps)(**{name: (value[rows] if value is not None else None)
                           for name, value in fields.items()},
                        equilibrium_tolerance=grasps.equilibrium_tolerance)
    for name, value in fields.items():
        if value is not None:
            object.__setattr__(part, name, value[rows])
    if hasattr(grasps, "_frames"):
        for name in ("_frames", "_kinematics", "_cancellation", "_compliance_det"):
            object.__setattr__(part, name, getattr(grasps, name)[rows])
    return part
