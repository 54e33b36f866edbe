"""Huge and tiny values: the verdict and the margin tend to their limits.

Contact 3 of examples/fig1_ffp_r50.toml (a pointed tip on a flat face, 30 N/mm) is swept
over its stiffness and its radii. Found on the tree before: k = 1e100 was MARGINAL with a
margin of +3e35 N/mm, 1e23 marginal, 1e20 right but 2.6 % off; a finger radius of 1e30
was marginal (0.0), 1e100 marginal (-2e65), 1e308 "Eigenvalues did not converge".
"""

import math

import numpy as np
import pytest
from conftest import EXAMPLES

from graspnb import Contact, Grasp, assess_stability, grasp_file

BASE = grasp_file.read_grasp_file(EXAMPLES / "fig1_ffp_r50.toml").grasp


def with_contact3(**fields):
    c = BASE.contacts[2]
    values = {"position": c.position, "direction": c.direction,
              "finger_curvature": c.finger_curvature, "object_curvature": c.object_curvature,
              "stiffness": c.stiffness, "preload": c.preload} | fields
    return Grasp([*BASE.contacts[:2], Contact(**values)], BASE.equilibrium_tolerance)


RIGID = assess_stability(with_contact3(stiffness=math.inf))
@pytest.mark.parametrize("k", 10.0 ** np.arange(0, 301, 10))
def test_a_stiff_spring_tends_to_the_rigid_contact(k):
    verdict = assess_stability(with_contact3(stiffness=k))
    assert verdict.status == RIGID.status == "unstable"
    # The finite-k shift of the margin is O(F/k): below rounding beyond 1e8 N/mm.
    assert verdict.margin == pytest.approx(RIGID.margin, rel=max(1e-9, 10.0 / k))


@pytest.mark.parametrize("radius", 10.0 ** np.arange(-300, 301, 20))
def test_a_round_tip_on_a_face_tends_to_its_limits(radius):
    """Radius -> 0: the pointed tip. Radius -> inf: the turn about the tip is locked
    (its preload term F rho grows without bound), and what is left is the translations."""
    verdict = assess_stability(with_contact3(finger_curvature=1.0 / radius))
    pointed = assess_stability(BASE)
    if radius < 1e-6:
        assert verdict.status == "unstable"
        assert verdict.margin == pytest.approx(pointed.margin, rel=1e-6)
    elif radius > 1e9:
        assert verdict.status == "stable"
        assert verdict.margin == pytest.approx(44.99999, rel=1e-6)


def test_the_largest_radius_is_a_locked_turn():
    """1e308 mm overflows F_n0 / K_A to inf: the turn is a constraint, with no warning."""
    verdict = assess_stability(with_contact3(finger_curvature=1.0 / 1e308))
    assert verdict.status == "stable" and verdict.margin == pytest.approx(44.99999, rel=1e-6)


@pytest.mark.parametrize("radius", [-1e-300, -1e-10, 1e-300, 1e-10, 1e300, -1e300])
def test_a_tip_on_a_sharp_or_flat_object_tends_to_its_limits(radius):
    """Object radius -> 0+ (a sharp vertex under a point): hugely unstable, margin ~ -F/R.
    -> 0- (a sharp groove): the slide is locked. -> +-inf: the flat face."""
    verdict = assess_stability(with_contact3(object_curvature=1.0 / radius))
    if abs(radius) > 1e100:
        assert verdict.margin == pytest.approx(assess_stability(BASE).margin, rel=1e-9)
    elif radius > 0:
        assert verdict.status == "unstable" and verdict.margin < -1e9
    else:
        groove = assess_stability(with_contact3(object_curvature=-1e300))
        assert verdict.status == groove.status == "stable"
        assert verdict.margin == pytest.approx(groove.margin, rel=1e-6)


def test_the_scaled_margin_depends_on_the_frame_the_margin_does_not():
    """Found: relative_margin was printed as a property of the grasp, but a 37 degree turn
    takes it from -0.0774 to -0.0730. It decides the sign only; margin is the property."""
    turned = BASE.moved(math.radians(37.0), (0.0, 0.0))
    a, b = assess_stability(BASE), assess_stability(turned)
    assert a.margin == pytest.approx(b.margin, rel=1e-9)
    assert np.sign(a.relative_margin) == np.sign(b.relative_margin)
    assert a.relative_margin != pytest.approx(b.relative_margin, rel=1e-3)
    assert "relative" not in a.reason
