"""Tolerances: the perturbed grasps, the sampled fraction against a loop, the nearest
change against dense random search."""

import math

import numpy as np
import pytest
from conftest import EXAMPLES

from graspnb import assess_stability
from graspnb.grasp_file import read_grasp_file
from graspnb.model.search import STABLE, verdict_codes
from graspnb.studies import tolerance as T

LOOSE = T.Tolerances(position=1.0, normal=math.radians(2), radius=0.1, relative={"radius"})
FULL = T.Tolerances(position=0.2, normal=math.radians(1), radius=0.05, stiffness=0.2,
                    preload=0.1, relative={"radius", "stiffness", "preload"})


def model(name, tolerances):
    f = read_grasp_file(EXAMPLES / f"{name}.toml")
    planar = f.dimension == 2
    return T.ToleranceModel(f.grasps, tolerances, f.finger_radius if planar else None,
                            f.object_radius if planar else None)


def test_tolerances_refuse_what_has_no_meaning():
    with pytest.raises(ValueError, match="at least one"):
        T.Tolerances()
    with pytest.raises(ValueError, match="below 100"):
        T.Tolerances(stiffness=1.0, relative={"stiffness"})
    with pytest.raises(ValueError, match="90 degrees"):
        T.Tolerances(normal=2.0)
    with pytest.raises(ValueError, match=">= 0"):
        T.Tolerances(position=-1.0)
    with pytest.raises(ValueError, match="change sign"):
        model("ellipse_three_fingers", T.Tolerances(radius=30.0))


def test_zero_perturbation_is_the_grasp_and_stays_balanced():
    m = model("concave_tip", FULL)
    batch, ok = m.grasps(np.zeros((1, m.size)))
    assert ok.all()
    f = read_grasp_file(EXAMPLES / "concave_tip.toml")
    assert np.allclose(batch.position, f.grasps.position)
    assert np.allclose(batch.preload, f.grasps.preload, rtol=1e-6)
    x = np.random.default_rng(3).uniform(-1, 1, (50, m.size))
    batch, ok = m.grasps(x)
    assert ok.all() and np.all(batch.equilibrium_residual() < 1e-9)


@pytest.mark.parametrize("name", ["concave_tip", "ellipse_three_fingers",
                                  "ellipsoid_four_flat"])
def test_sampled_fraction_agrees_with_a_loop_over_assess_stability(name):
    """The batch and one grasp at a time give the same verdict on every sample."""
    m = model(name, LOOSE if name != "concave_tip" else FULL)
    drawn = T.sampled(m, 150, seed=4)
    batch, ok = m.grasps(drawn.x)
    codes = np.full(drawn.samples, 2)
    for row, i in enumerate(np.flatnonzero(ok)):
        one = batch.grasp(i) if batch.dimension == 2 else type(batch)(
            *(getattr(batch, k)[row:row + 1] for k in (
                "position", "direction", "finger_radii", "object_radii", "stiffness",
                "preload", "finger_axis", "object_axis")), batch.equilibrium_tolerance)
        codes[i] = verdict_codes([assess_stability(one).status])[0]
    assert np.array_equal(codes, drawn.code)
    base = verdict_codes([read_grasp_file(EXAMPLES / f"{name}.toml").verdict().status])[0]
    assert drawn.kept == int(np.sum(codes == base))
    lo, hi = drawn.interval
    assert lo <= drawn.fraction <= hi


def test_sampled_refuses_huge_counts():
    with pytest.raises(ValueError, match="at most"):
        T.sampled(model("concave_tip", FULL), T.MAX_SAMPLES + 1)


def test_nearest_change_is_on_the_change_and_sampled_points_inside_keep_it():
    m = model("concave_tip", FULL)
    near = T.nearest_change(m, T.sampled(m, 2000))
    assert near.base_code == STABLE and 0.3 < near.distance < 0.5
    codes = m.verdicts(np.array([0.98, 1.02])[:, None] * near.x[None])[0]
    assert codes[0] == STABLE and codes[1] != STABLE


@pytest.mark.slow
@pytest.mark.parametrize("name, tolerances", [
    ("table1_case1_ppp", LOOSE), ("table1_case3_ppf", LOOSE), ("table1_case4_ffp", LOOSE),
    ("fig1_ffp_r50", LOOSE), ("ellipse_three_fingers", LOOSE), ("concave_tip", FULL),
    ("four_fingers", LOOSE)])
def test_nothing_closer_in_a_dense_random_search(name, tolerances):
    """10^5 uniform samples in the box of the distance found: none changes the verdict."""
    m = model(name, tolerances)
    near = T.nearest_change(m, T.sampled(m, 10_000))
    size = near.searched if near.distance is None else near.distance
    x = np.random.default_rng(11).uniform(-1, 1, (100_000, m.size)) * size * 0.999
    assert np.all(m.verdicts(x)[0] == near.base_code)
