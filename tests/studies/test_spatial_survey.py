"""The paired survey of six-finger ellipsoid grasps: reproducible, bounded, one code path."""

import numpy as np
import pytest

from graspnb.model.spatial import SpatialGraspArray
from graspnb.model.stability import assess_many
from graspnb.studies import spatial_survey as ss


def test_sampled_grasps_balance_and_follow_the_stated_distribution():
    g = ss.sample_geometry(np.random.default_rng(0), 3000)
    assert g.points.shape == (3000, 6, 3)
    grasps = g.grasps(0.0)
    assert np.all(grasps.equilibrium_residual() < 1e-10)
    np.testing.assert_allclose(g.semi_axes[:, 0], ss.SIZE)
    ratio = g.semi_axes[:, 1:] / g.semi_axes[:, :-1]
    assert ratio.min() >= 1 / 3 and ratio.max() <= 1
    # log-uniform: the median ratio is the geometric mean of the ends, 1/sqrt(3)
    np.testing.assert_allclose(np.median(ratio), 3**-0.5, rtol=0.05)
    np.testing.assert_allclose(g.preload.max(axis=1), ss.PRELOAD)
    assert 10 <= g.stiffness.min() and g.stiffness.max() <= 100


def test_the_batch_is_the_per_grasp_verdict():
    g = ss.sample_geometry(np.random.default_rng(1), 60)
    for r in ss.TIPS.values():
        batch = assess_many(g.grasps(r), spectrum=False)
        grasps = g.grasps(r)
        for i in range(len(grasps)):
            one = assess_many(SpatialGraspArray(*(
                getattr(grasps, f)[i:i + 1] for f in (
                    "position", "direction", "finger_radii", "object_radii", "stiffness",
                    "preload", "finger_axis", "object_axis")), equilibrium_tolerance=1e-8),
                spectrum=False)
            assert one.status[0] == batch.status[i]


@pytest.mark.slow
def test_the_numbers_depend_on_the_seed_not_on_the_workers():
    one = ss.spatial_survey(25_000, seed=3, workers=1)
    two = ss.spatial_survey(25_000, seed=3, workers=2)
    assert one.stable == two.stable and one.samples == 25_000
    other = ss.spatial_survey(25_000, seed=4, workers=1)
    assert other.stable != one.stable


@pytest.mark.slow
def test_on_a_smooth_convex_object_flat_tips_hold_whenever_pointed_ones_do():
    """A flat tip's local stiffness exceeds a pointed one's at the same point (convex object)."""
    r = ss.spatial_survey(20_000, seed=5, workers=1)
    pair = r.paired["pointed - flat"]
    assert pair["first_only"] == 0 and pair["second_only"] > 0
    assert r.fraction["flat"] > r.fraction["round 5 mm"] > r.fraction["pointed"]


def test_a_run_beyond_the_allowed_time_is_refused_with_its_estimate():
    with pytest.raises(ValueError, match=r"about .* s .*at most about"):
        ss.spatial_survey(10**12)
    for bad, match in (({"samples": 0}, "samples"), ({"workers": 0}, "workers"),
                       ({"tips": {}}, "tips")):
        with pytest.raises(ValueError, match=match):
            ss.spatial_survey(**({"samples": 10} | bad))
