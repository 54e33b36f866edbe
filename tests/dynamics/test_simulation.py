"""The dynamic check: thresholds from simulated motion against the paper (Tables 1 and 2).

The simulations use ``FAST_SETTINGS`` (shorter records) so that the suite
stays quick; the 1e-6 mm tolerance is the issue's target, and the measured
errors are two orders below it (benchmarks/dynamic_check.py).

A frictionless grasp with conservative springs is a conservative system, so
the simulated r* may not depend on inertia, centre of mass or step size: the
sweep below checks it, and settings under which the simulation cannot answer
must raise a SimulationError that names the cause, never return a number.
"""

import dataclasses
import math

import numpy as np
import pytest
import sympy as sp

from graspnb import Contact, Grasp
from graspnb.dynamics.base import (
    FAST_SETTINGS,
    NoDegreeOfFreedom,
    NotConverged,
    RecordTooShort,
    SimulationError,
    SimulationSettings,
    StepTooLarge,
    ThresholdOutsideBracket,
    growth_ratio,
)
from graspnb.dynamics.identification import matrix_pencil_poles
from graspnb.dynamics.simulation import ConstraintModel, ForceModel
from graspnb.dynamics.threshold import simulated_threshold
from graspnb.studies import paper
from graspnb.studies.paper import PAPER_TABLE_1, PAPER_TABLE_2, F_n0, fig1_model, k1, k2, k3

#: Simulations and subprocesses: `make quick` leaves these out, `make test` runs them.
pytestmark = pytest.mark.slow

TOLERANCE = 1e-6  # [mm], the target
BRACKET = (-100.0, 100.0)  # [mm] one search range for every case, chosen without the model
ROWS = [row for row in PAPER_TABLE_2 if row.threshold is not None]


def numeric_k(k):
    return tuple(math.inf if v is sp.oo else float(v) for v in k)


@pytest.mark.parametrize("spring_in", ["finger", "object"])
@pytest.mark.parametrize("row", ROWS, ids=lambda r: f"row-{r.row}")
def test_table2_rows_by_simulation(row, spring_in):
    k = numeric_k(row.k)
    found = simulated_threshold(
        lambda d: fig1_model("ffp", k, 3.0, d, spring_in, FAST_SETTINGS), bracket=BRACKET)
    assert found.relation == row.threshold.relation
    assert abs(found.r_star - float(row.threshold.value)) <= TOLERANCE
    assert 0.0 <= found.uncertainty <= TOLERANCE


def test_table2_row_a_is_not_applicable():
    with pytest.raises(NoDegreeOfFreedom, match="N/A"):
        fig1_model("ffp", (math.inf,) * 3, 3.0, 60.0)


CASES = {f"{row.case}-{row.shapes}": row for row in PAPER_TABLE_1}


def printed_finite(row, k=30.0, preload=3.0):
    return float(row.finite.value.subs({k1: k, k2: k, k3: k, F_n0: preload}))


@pytest.mark.parametrize("row", CASES.values(), ids=CASES.keys())
def test_table1_finite_cases_by_simulation(row):
    found = simulated_threshold(
        lambda d: fig1_model(row.shapes, (30.0,) * 3, 3.0, d, "finger", FAST_SETTINGS),
        bracket=BRACKET)
    assert found.relation == row.finite.relation
    assert abs(found.r_star - printed_finite(row)) <= TOLERANCE


@pytest.mark.parametrize("shapes", ["ffp", "pfp"])
def test_force_model_cross_check(shapes):
    row = next(r for r in PAPER_TABLE_1 if r.shapes == shapes)
    found = simulated_threshold(
        lambda d: ForceModel(paper.fig1_grasp(shapes, distance=d), FAST_SETTINGS),
        bracket=BRACKET)
    assert abs(found.r_star - printed_finite(row)) <= TOLERANCE


@pytest.mark.parametrize("centre", [(0.0, 0.0), (10.0, -6.0)])
@pytest.mark.parametrize("spring_in", ["finger", "object"])
@pytest.mark.parametrize("k", [(math.inf, math.inf, 30.0), (30.0, math.inf, 30.0),
                               (30.0, 30.0, 30.0)])
def test_equilibrium_holds_without_kick(k, spring_in, centre):
    settings = dataclasses.replace(SimulationSettings(), centre_of_mass=centre)
    record = fig1_model("ffp", k, 3.0, 65.0, spring_in, settings).record(kick_sign=0.0)
    assert len(record) == SimulationSettings().steps + 1
    assert np.max(np.abs(record)) < 1e-9


def test_force_model_equilibrium_holds():
    record = ForceModel(paper.fig1_grasp("ppf", distance=40.0)).record(kick_sign=0.0)
    assert np.max(np.abs(record)) < 1e-9


def test_plain_growth_check_either_side_of_threshold():
    """No fitting: 0.003 mm below r* the response grows, above it stays bounded."""
    r_star = printed_finite(PAPER_TABLE_1[3])  # ffp, stable above
    settings = dataclasses.replace(SimulationSettings(), growth_limit=10.0)
    below = growth_ratio(fig1_model("ffp", (30.0,) * 3, 3.0, r_star - 0.003, settings=settings),
                         100_000)
    above = growth_ratio(fig1_model("ffp", (30.0,) * 3, 3.0, r_star + 0.003, settings=settings),
                         100_000)
    assert below > 10.0 and above < 1.0


def ffp(settings=FAST_SETTINGS, k=(30.0,) * 3, spring_in="finger"):
    """r -> the constraint model of case ffp (Table 2 row e by default)."""
    return lambda d: fig1_model("ffp", k, 3.0, d, spring_in, settings)


def test_bracket_must_change_sign():
    with pytest.raises(ThresholdOutsideBracket, match="same sign"):
        simulated_threshold(ffp(), bracket=(70.0, 90.0))


@pytest.mark.parametrize("make, match", [
    (lambda: fig1_model("ffp", (30.0, -1.0, 30.0), 3.0, 60.0), r"k\[1\]"),
    (lambda: fig1_model("ffp", (30.0,) * 3, 3.0, 60.0, "hand"), "spring_in"),
    (lambda: ForceModel(paper.fig1_grasp("ffp", k=(math.inf, 30.0, 30.0))), "rigid"),
    (lambda: SimulationSettings(time_step=0.0), "time_step"),
    (lambda: SimulationSettings(steps=10), "steps"),
    (lambda: SimulationSettings(kick_direction=(0, 0, 0)), "kick_direction"),
])
def test_bad_input(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_constraint_model_needs_pointed_or_flat_tips():
    from graspnb import Contact, Grasp

    s3 = math.sqrt(3.0)
    contacts = [Contact((-15 * s3, -15), (s3 / 2, 0.5), 0.1, 0.2, 30.0, 3.0),
                Contact((15 * s3, -15), (-s3 / 2, 0.5), 0.1, 0.2, 30.0, 3.0),
                Contact((0, 60), (0, -1), 0.1, 0.2, 30.0, 3.0)]
    with pytest.raises(ValueError, match="ForceModel"):
        ConstraintModel(Grasp(contacts))


@pytest.mark.parametrize("tip, restores", [("p", True), ("f", False)])
def test_fig6_two_finger_squeeze(tip, restores):
    """Fig. 6: pointed tips restore a rotation, flat ones do not (rotation kicked only; the
    slide along the fingers has no stiffness, so neither pinch is stable as a grasp)."""
    settings = dataclasses.replace(FAST_SETTINGS, kick_direction=(0.0, 0.0, 1.0 / 30.0))
    lam, _ = ForceModel(paper.fig6_grasp(tip), settings).slow_mode_eigenvalue()
    assert (lam > 0) == restores
    # The model's rotational stiffness is +-2 F a; lambda = K_theta_theta / I.
    assert lam == pytest.approx((1 if restores else -1) * 2 * 3.0 * 20.0 / 100.0, rel=1e-6)


# --- The check holds beyond its defaults: masses, inertia, centre of mass, step ---
#
# The model's r* (the paper's printed values) is 60 mm (rows b, c), 60 + 1/60 (d) and
# 60 + 1/15 (e). For each setting the simulated eigenvalue must change sign within
# TOLERANCE of it: negative on the unstable side, positive on the stable side. That is
# |r*_simulated - r*_model| <= TOLERANCE without a search, at two evaluations a case.

OFF_CENTRE = (10.0, 0.0)  # [mm] the centre of mass 10 mm off O, where the normals meet
SWEEP = {  # settings -> the cases each is run on (every case and every setting at least once)
    "centre (10, 0)": (dict(centre_of_mass=OFF_CENTRE), ["d-finger", "e-finger", "c-object"]),
    "centre (-6, 8)": (dict(centre_of_mass=(-6.0, 8.0)), ["b-finger", "d-object", "force"]),
    "moment 10": (dict(object_moment=10.0, centre_of_mass=(3.0, -2.0)),
                  ["e-object", "c-finger"]),
    "moment 1000": (dict(object_moment=1000.0, centre_of_mass=(0.0, 10.0)),
                    ["d-finger", "b-object"]),
    "object mass 0.2": (dict(object_mass=0.2, centre_of_mass=(5.0, 5.0)),
                        ["e-finger", "force"]),
    "object mass 5": (dict(object_mass=5.0, centre_of_mass=(-7.0, 0.0)),
                      ["e-object", "b-finger"]),
    "slider mass 0.02": (dict(slider_mass=0.02, centre_of_mass=(-5.0, -5.0)),
                         ["d-finger", "e-object"]),
    "slider mass 1": (dict(slider_mass=1.0, centre_of_mass=(8.0, 3.0)),
                      ["e-finger", "d-object"]),
    "step 0.005 ms": (dict(time_step=0.005, steps=5000, centre_of_mass=OFF_CENTRE),
                      ["e-finger", "c-object"]),
    "step 0.02 ms": (dict(time_step=0.02, steps=1250, centre_of_mass=(0.0, -10.0)),
                     ["d-object", "force"]),
}
ROW_K = {row.row: numeric_k(row.k) for row in ROWS}
ROW_R = {row.row: float(row.threshold.value) for row in ROWS}


def sweep_model(case, settings):
    """'d-finger' -> r -> the constraint model of Table 2 row d; 'force' -> ffp by ForceModel."""
    if case == "force":
        return ROW_R["e"], lambda d: ForceModel(paper.fig1_grasp("ffp", distance=d), settings)
    row, spring_in = case.split("-")
    return ROW_R[row], ffp(settings, ROW_K[row], spring_in)


@pytest.mark.parametrize("name, case", [(name, case) for name, (_, cases) in SWEEP.items()
                                        for case in cases])
def test_threshold_does_not_depend_on_inertia_or_step(name, case):
    """Inertia changes how fast the modes move, never where the slow one turns unstable."""
    settings = dataclasses.replace(FAST_SETTINGS, **SWEEP[name][0])
    r_star, make = sweep_model(case, settings)
    below, _ = make(r_star - TOLERANCE).slow_mode_eigenvalue()
    above, _ = make(r_star + TOLERANCE).slow_mode_eigenvalue()
    assert below < 0.0 < above  # ffp is stable above r* in every row


@pytest.mark.parametrize("row", ["d", "e"])
def test_search_with_the_centre_of_mass_off_o(row):
    """The issue's failing case: springs in the fingers, centre of mass 10 mm off O."""
    settings = dataclasses.replace(FAST_SETTINGS, centre_of_mass=OFF_CENTRE)
    found = simulated_threshold(ffp(settings, ROW_K[row]), bracket=BRACKET)
    assert abs(found.r_star - ROW_R[row]) <= TOLERANCE


@pytest.mark.parametrize("spring_in", ["finger", "object"])
def test_off_centre_grasp_is_conservative(spring_in):
    """A stable grasp neither grows nor decays: its oscillating poles lie on |z| = 1.

    pymunk's groove joint does work when a lever arm is oblique to the groove; before the
    models compensated for it this grasp grew by a factor 1.019 per step.
    """
    settings = dataclasses.replace(SimulationSettings(), centre_of_mass=OFF_CENTRE)
    model = fig1_model("ffp", (30.0,) * 3, 3.0, 70.0, spring_in, settings)
    plus, minus = model.record(+1.0), model.record(-1.0)
    assert len(plus) == len(minus) == settings.steps + 1  # did not grow past the limit
    skip = round(settings.settle / settings.time_step)
    poles = matrix_pencil_poles(0.5 * (plus - minus)[skip:], 2 * model.dof)
    assert np.all(np.abs(np.abs(poles) - 1.0) < 1e-7)


def test_groove_partner_cancels_the_leak():
    """The mechanism: one sliding contact, lever arm oblique to the groove.

    pymunk's GrooveJoint solves for the impulse that would stop all relative motion and
    keeps its normal part; that stops the normal motion only if the normal is a principal
    direction of the joint's effective mass. Sliding then leaks into the normal direction.
    """
    import pymunk

    from graspnb.dynamics.simulation import _partner_offset

    def slide(partner_offset):
        space = pymunk.Space()
        space.iterations = 200
        body = pymunk.Body(1.0, 100.0)
        body.center_of_gravity = (10.0, 5.0)  # lever arm (-10, -5): oblique
        body.position = (0.0, 0.0)
        n, t = np.array([0.0, 1.0]), np.array([1.0, 0.0])
        if partner_offset is None:  # the ground holds the groove
            space.add(body, pymunk.GrooveJoint(space.static_body, body, (-20, 0), (20, 0),
                                               (0, 0)))
        else:  # a welded finger with the compensating centre of mass and moment
            rho = partner_offset(np.array([-10.0, -5.0]), n, t)
            finger = pymunk.Body(1e6, 100.0)
            finger.position = tuple(-rho)
            space.add(body, finger,
                      pymunk.PivotJoint(space.static_body, finger, tuple(-rho), (0, 0)),
                      pymunk.GearJoint(space.static_body, finger, 0.0, 1.0),
                      pymunk.GrooveJoint(finger, body, tuple(rho - 20 * t),
                                         tuple(rho + 20 * t), (0, 0)))
        body.velocity = (1e-6, 0.0)  # slides along the groove, nothing along its normal
        space.step(0.01)
        return body.velocity_at_local_point((0, 0)).y / 1e-6  # normal over sliding, after

    assert abs(slide(None)) > 0.1  # pymunk alone: 44 % of the sliding leaks
    assert abs(slide(_partner_offset)) < 1e-6  # what is left is second order in the motion


# --- Odd settings give a right answer or a clear error ---

def test_errors_are_value_errors():
    """The CLI reports ValueError as a usage error; every simulation error is one."""
    for error in (NoDegreeOfFreedom, StepTooLarge, RecordTooShort, ThresholdOutsideBracket,
                  NotConverged):
        assert issubclass(error, SimulationError) and issubclass(error, ValueError)


@pytest.mark.parametrize("max_evaluations", [2, 1, 0, -5, 3.0, True, "10"])
def test_max_evaluations_is_checked(max_evaluations):
    with pytest.raises(ValueError, match="max_evaluations"):
        simulated_threshold(ffp(), bracket=BRACKET, max_evaluations=max_evaluations)


@pytest.mark.parametrize("xtol", [math.nan, 0.0, -1e-8, math.inf, "1e-8"])
def test_xtol_is_checked(xtol):
    with pytest.raises(ValueError, match="xtol"):
        simulated_threshold(ffp(), bracket=BRACKET, xtol=xtol)


@pytest.mark.parametrize("bracket", [5.0, (60.0,), (0.0, 50.0, 100.0), "ab", (100.0, -100.0),
                                     (math.nan, 100.0), (-math.inf, 100.0), None])
def test_bracket_is_checked(bracket):
    with pytest.raises(ValueError, match="bracket"):
        simulated_threshold(ffp(), bracket=bracket)


def test_too_few_evaluations_to_converge():
    with pytest.raises(NotConverged, match="did not converge in 3 evaluations"):
        simulated_threshold(ffp(), bracket=BRACKET, max_evaluations=3)


def test_record_too_short_for_the_step():
    """0.4 ms of record (4000 steps of 1e-4 ms) cannot show a mode that takes tens of ms."""
    settings = dataclasses.replace(SimulationSettings(), time_step=1e-4)
    with pytest.raises(RecordTooShort, match="too short"):
        simulated_threshold(ffp(settings), bracket=BRACKET)


def test_record_too_short_for_a_heavy_object():
    """A 1e9 g object barely moves in 25 ms: its eigenvalue is below the fit's noise."""
    settings = dataclasses.replace(FAST_SETTINGS, object_mass=1e9)
    with pytest.raises(RecordTooShort, match="too short"):
        simulated_threshold(ffp(settings), bracket=BRACKET)


def test_uncertainty_is_reported_and_bounded():
    found = simulated_threshold(ffp(), bracket=BRACKET, max_uncertainty=math.inf)
    assert 0.0 < found.uncertainty <= TOLERANCE
    with pytest.raises(RecordTooShort, match="uncertain"):
        simulated_threshold(ffp(), bracket=BRACKET, max_uncertainty=found.uncertainty / 1e3)


@pytest.mark.parametrize("make", [
    lambda: fig1_model("ffp", (30.0,) * 3, 3.0, 60.0,
                       settings=dataclasses.replace(SimulationSettings(), time_step=0.3)),
    lambda: fig1_model("ffp", (1e6,) * 3, 3.0, 60.0),
    lambda: ForceModel(paper.fig1_grasp("ffp", distance=60.0),
                       dataclasses.replace(SimulationSettings(), time_step=0.3)),
])
def test_step_too_large_for_the_stiffness(make):
    with pytest.raises(StepTooLarge, match="too large for the stiffness"):
        make()


def test_diverging_record_is_reported_as_step_too_large(monkeypatch):
    """If the a priori bound let a step through, the diverging motion names the cause."""
    monkeypatch.setattr(ConstraintModel, "fastest_rate", lambda self: 0.0)
    settings = dataclasses.replace(SimulationSettings(), time_step=1.0)
    model = fig1_model("ffp", (30.0,) * 3, 3.0, 70.0, settings=settings)
    with pytest.raises(StepTooLarge, match="too large for the stiffness"):
        model.slow_mode_estimate()


def test_step_limit_is_the_stiffness_limit():
    """Just below the bound the step works and gives the right r*."""
    model = fig1_model("ffp", (30.0,) * 3, 3.0, 60.0)
    limit = 2.0 / model.fastest_rate()
    settings = dataclasses.replace(FAST_SETTINGS, time_step=0.9 * limit, steps=600)
    found = simulated_threshold(ffp(settings), bracket=BRACKET)
    assert abs(found.r_star - ROW_R["e"]) <= TOLERANCE


def pinwheel(tips, k):
    """Four contacts in equilibrium whose normals do not meet: every lever arm is oblique."""
    spots = [((-20.0, 5.0), (1.0, 0.0)), ((20.0, -5.0), (-1.0, 0.0)),
             ((5.0, -20.0), (0.0, 1.0)), ((-5.0, 20.0), (0.0, -1.0))]
    return Grasp([Contact(p, n, *((math.inf, 0.0) if tip == "p" else (0.0, math.inf)), kk, 3.0)
                  for (p, n), tip, kk in zip(spots, tips, k, strict=True)])


@pytest.mark.parametrize("centre", [(0.0, 0.0), (4.0, -3.0)])
@pytest.mark.parametrize("spring_in", ["finger", "object"])
@pytest.mark.parametrize("tips", ["pppp", "pfpf"])
def test_grasp_without_a_meeting_point_is_conservative(tips, spring_in, centre):
    """Beyond Fig. 1: no centre of mass puts every lever arm along a normal."""
    settings = dataclasses.replace(SimulationSettings(), centre_of_mass=centre)
    model = ConstraintModel(pinwheel(tips, (math.inf, 30.0, 30.0, 30.0)), spring_in, settings)
    plus, minus = model.record(+1.0), model.record(-1.0)
    assert len(plus) == len(minus) == settings.steps + 1
    skip = round(settings.settle / settings.time_step)
    poles = matrix_pencil_poles(0.5 * (plus - minus)[skip:], 2 * model.dof)
    assert np.all(np.abs(np.abs(poles) - 1.0) < 1e-7)


# --- The fingers' offsets (chapter 5's animation) --------------------------------------------

def contact_offsets(grasp, tips, pose):
    """Where each finger must be for its contact to stay closed, from the object's pose alone.

    A flat finger keeps the object's vertex on its face, a pointed tip stays on the object's
    face; each finger moves along its own axis ``n``. Exact for any pose, shape (n, contacts).
    """
    theta, shift = pose[:, 2], pose[:, :2]
    c, s = np.cos(theta), np.sin(theta)
    columns = []
    for contact, tip in zip(grasp.contacts, tips, strict=True):
        p, n = contact.position, contact.direction
        moved = shift + np.c_[c * p[0] - s * p[1], s * p[0] + c * p[1]] - p
        if tip == "f":
            columns.append(moved @ n)
        else:  # (p + offset n - object's face point) . (turned n) = 0
            turned = np.c_[c * n[0] - s * n[1], s * n[0] + c * n[1]]
            columns.append(np.einsum("ij,ij->i", moved, turned) / (turned @ n))
    return np.array(columns).T


@pytest.mark.parametrize("centre", [(0.0, 0.0), (10.0, -6.0)])
@pytest.mark.parametrize("k", [(30.0, 30.0, 30.0), (math.inf, 30.0, 30.0)])
def test_finger_offsets_keep_the_contacts_closed(k, centre):
    """The recorded sliders are where the contacts' kinematics puts the fingers."""
    settings = dataclasses.replace(SimulationSettings(), centre_of_mass=centre)
    model = fig1_model("ffp", k, 3.0, 70.0, settings=settings)
    t, pose, offsets = model.poses(fingers=True)
    assert offsets.shape == (len(t), 3) and np.all(offsets[0] == 0.0)
    expected = contact_offsets(model.grasp, model.tips, pose)
    settled = t >= settings.settle  # the solver projects the kick onto the joints first
    sprung = [not math.isinf(v) for v in k]
    assert np.all(offsets[:, [not s for s in sprung]] == 0.0)  # a rigid contact's finger
    moved = np.max(np.abs(offsets[:, sprung]), axis=0)
    assert np.all(moved > 1e-9), moved  # the kick is 1e-6 mm/ms
    # To 1e-4 of their motion (measured: 3e-5 at worst, the solver's residual; wrong
    # offsets, such as the slider's along another axis, are off by about their size).
    np.testing.assert_allclose(offsets[settled], expected[settled], rtol=0,
                               atol=1e-4 * moved.min())


def test_recording_the_fingers_does_not_change_the_motion():
    model = fig1_model("ffp", (30.0,) * 3, 3.0, 50.0, settings=FAST_SETTINGS)
    t, pose = model.poses()
    t_f, pose_f, offsets = model.poses(fingers=True)
    assert np.array_equal(t, t_f) and np.array_equal(pose, pose_f) and len(offsets) == len(t)


@pytest.mark.parametrize("make", [
    lambda: fig1_model("ffp", (30.0,) * 3, 3.0, 70.0, "object", FAST_SETTINGS),
    lambda: ForceModel(paper.fig1_grasp("ffp", distance=70.0), FAST_SETTINGS),
], ids=["spring-in-the-object", "force-model"])
def test_fixed_fingers_have_zero_offsets(make):
    t, pose, offsets = make().poses(fingers=True)
    assert offsets.shape == (len(t), 3) and np.all(offsets == 0.0) and np.abs(pose).max() > 0


def test_finger_offsets_are_refused_where_the_model_has_none():
    from graspnb.dynamics.sticking import StickingForceModel

    model = StickingForceModel(paper.fig6_grasp("p"), 1.0, FAST_SETTINGS)
    with pytest.raises(ValueError, match="StickingForceModel does not record"):
        model.poses(200, fingers=True)
    with pytest.raises(ValueError, match="fingers must be True or False"):
        fig1_model("ffp").poses(200, fingers="yes")
