"""Footstep plan: support polygons per phase, swing trajectories, load ramps, disturbances."""

from __future__ import annotations

import numpy as np
import pytest

from humanoid_rmpc.plan.footsteps import FootstepPlan
from humanoid_rmpc.plan.swing import (
    LANDING_CLEARANCE,
    LANDING_CREEP,
    LANDING_SPEED,
    LIFT_SHARE,
    LOWER_MIN,
    SWING_MOVE,
    swing_height,
)
from humanoid_rmpc.scenario.schema import parse_scenario
from humanoid_rmpc.sim.disturbance import DisturbanceSchedule
from humanoid_rmpc.theory.margins import uncertainty_box


@pytest.fixture
def walk(scenario_data):
    scenario = parse_scenario(scenario_data("paper_s3_walk"))
    return scenario, FootstepPlan(scenario.plan, 0.24, 0.14)


def test_support_polygons_are_the_soles_and_their_hull(walk):
    _, plan = walk
    first = plan.phases[0]
    assert first.support == "both"
    np.testing.assert_allclose(first.polygon.area(), 0.24 * (0.2 + 0.14))  # hull of two soles
    single = plan.phases[1]  # support right, left swings
    assert single.support == "right"
    np.testing.assert_allclose(single.polygon.area(), 0.24 * 0.14)
    assert single.polygon.contains(np.array([0.0, -0.1]))
    # After the shift both feet moved 0.5 m to the left.
    last = plan.phases[-1]
    np.testing.assert_allclose(last.centre, [0.0, 0.6])


def test_phase_lookup_boundaries(walk):
    _, plan = walk
    assert plan.phase_index(0.0) == 0
    assert plan.phase_index(0.999) == 0
    assert plan.phase_index(1.0) == 1
    assert plan.phase_index(1e6) == len(plan.phases) - 1
    np.testing.assert_array_equal(plan.phase_indices(np.array([0.0, 1.0, 1.85])), [0, 1, 2])
    # one time at a time (bisect) and many at once (searchsorted) agree, at and beside every
    # phase boundary and its 1e-9 s tolerance
    ends = np.array([p.end for p in plan.phases[:-1]])
    times = np.concatenate(
        [np.linspace(-0.1, ends[-1] + 1.0, 997), *(ends + d for d in (-2e-9, -1e-9, 0.0, 2e-9))]
    )
    np.testing.assert_array_equal([plan.phase_index(t) for t in times], plan.phase_indices(times))


def test_swing_trajectory_derivatives_match_finite_differences(walk):
    _, plan = walk
    h = 1e-5
    for t in np.linspace(5.03, 5.77, 15):  # support right, left foot swings 0.35 → 0.6
        target = plan.contact_targets(t).left
        before, after = plan.contact_targets(t - h).left, plan.contact_targets(t + h).left
        assert not target.in_contact
        np.testing.assert_allclose(
            target.velocity, (after.position - before.position) / (2 * h), atol=1e-6
        )
        np.testing.assert_allclose(
            target.acceleration, (after.velocity - before.velocity) / (2 * h), atol=1e-4
        )
    lift, land = plan.contact_targets(5.0).left, plan.contact_targets(5.7999).left
    np.testing.assert_allclose(lift.position, [0.0, 0.35, 0.0], atol=1e-9)
    depth = LANDING_SPEED * LANDING_CREEP - LANDING_CLEARANCE  # [m] below the floor at touchdown
    np.testing.assert_allclose(land.position, [0.0, 0.6, -depth], atol=1e-6)
    # The last LANDING_CREEP: straight down at LANDING_SPEED, through z = 0 after
    # LANDING_CLEARANCE / LANDING_SPEED, so the sole meets the floor slowly and a little early.
    for t in np.linspace(5.8 - LANDING_CREEP, 5.7999, 7):
        target = plan.contact_targets(t).left
        np.testing.assert_allclose(target.velocity, [0.0, 0.0, -LANDING_SPEED], atol=1e-12)
        np.testing.assert_allclose(target.acceleration, 0.0, atol=1e-9)
    touch = 5.8 - LANDING_CREEP + LANDING_CLEARANCE / LANDING_SPEED
    assert plan.contact_targets(touch).left.position[2] == pytest.approx(0.0, abs=1e-12)
    assert 0.0 < 5.8 - touch < LANDING_CREEP
    assert plan.contact_targets(5.4).left.position[2] == pytest.approx(0.05)  # swing height
    # The foot moves sideways only once lifted (none at 10 % of the step) and is done before the
    # creep: at 85 % it is at its landing x, y, still above the floor and coming down.
    np.testing.assert_allclose(plan.contact_targets(5.08).left.position[:2], [0.0, 0.35])
    end = plan.contact_targets(5.0 + 0.8 * SWING_MOVE[1]).left
    np.testing.assert_allclose(end.position[:2], [0.0, 0.6])
    assert end.position[2] > LANDING_CLEARANCE and 5.0 + 0.8 * SWING_MOVE[1] < 5.8 - LANDING_CREEP


@pytest.mark.parametrize("duration", [0.3, 0.45, 0.6, 0.8, 1.2])
def test_the_descent_is_never_shorter_than_lower_min_where_the_step_allows(duration):
    """The height profile's descent (from the swing height to the creep's start, LANDING_CREEP
    before the touchdown) lasts max(LIFT_SHARE·d, LOWER_MIN), but never starts before the lift
    ends; it is C² at both ends (finite differences) and monotone."""
    height, h = 0.05, 1e-8
    lift = LIFT_SHARE * duration
    creep = duration - LANDING_CREEP
    start = max(creep - max(lift, LOWER_MIN), lift)
    ts = np.linspace(0.0, duration - 1e-4, 2001)
    z, dz, ddz = np.array([swing_height(t, duration, height) for t in ts]).T
    up = (ts >= lift) & (ts <= start)
    np.testing.assert_allclose(z[up], height, rtol=0.0, atol=1e-12)  # lifted, then held
    assert np.all(z[(ts < lift - 1e-3) | (ts > start + 1e-3)] < height)  # rising, descending
    assert np.all(np.diff(z[ts > start]) <= 1e-15)  # down all the way through the creep
    for t in (lift, start, creep):  # the joints of the pieces: position, rate, acceleration
        lo, hi = swing_height(t - h, duration, height), swing_height(t + h, duration, height)
        np.testing.assert_allclose(lo[:2], hi[:2], atol=1e-5)
        assert abs(lo[2] - hi[2]) < 1e-3
    np.testing.assert_allclose(dz[1:-1], np.gradient(z, ts)[1:-1], atol=2e-3)
    assert swing_height(creep, duration, height)[0] == pytest.approx(LANDING_CLEARANCE)
    if creep - lift >= LOWER_MIN:  # room for the slow descent: it takes LOWER_MIN at least
        assert creep - start >= LOWER_MIN - 1e-12


def test_force_transfer_ramps_in_double_support(scenario_data):
    data = scenario_data("paper_s3_walk")
    data["plan"]["load_ramp_s"] = 0.1
    plan = FootstepPlan(parse_scenario(data).plan, 0.24, 0.14)
    # 0.8-1.0 s: double support before the right-support step: the left foot unloads.
    assert plan.contact_targets(0.5).left.weight == 1.0
    assert plan.contact_targets(0.95).left.weight == pytest.approx(0.5)
    assert plan.contact_targets(0.95).right.weight == 1.0
    # 1.8-2.0 s: the left foot has just landed and loads up, the right foot unloads for step 2.
    assert plan.contact_targets(1.85).left.weight == pytest.approx(0.5)
    assert plan.contact_targets(1.95).right.weight == pytest.approx(0.5)


def test_disturbance_schedule_is_reproducible_and_inside_W(scenario_data):
    scenario = parse_scenario(scenario_data("paper_s2_uncertainty"))
    W = uncertainty_box((0.0, 0.0), (-0.05, 0.05))
    mass, omega = 58.0, 3.5
    a = DisturbanceSchedule(scenario.disturbances, W, mass, omega, 0.005, 0.1)
    b = DisturbanceSchedule(scenario.disturbances, W, mass, omega, 0.005, 0.1)
    forces = a.forces(0, 1400)
    np.testing.assert_array_equal(forces, b.forces(0, 1400))
    np.testing.assert_array_equal(forces[700], a.force(700))
    assert np.all(forces[:200] == 0.0)
    np.testing.assert_allclose(forces[200:600], [[0.0, 0.05 * mass * omega**2]] * 400)
    v = -forces / (mass * omega**2)
    assert np.all(np.abs(v[:, 1]) <= 0.05 + 1e-15) and np.all(v[:, 0] == 0.0)
    # random every T: constant over each period of 20 ticks; random every τ: changes every tick
    random_T = forces[600:1000].reshape(20, 20, 2)
    assert np.all(random_T == random_T[:, :1, :])
    assert np.count_nonzero(np.diff(forces[1000:1400, 1])) > 390


def _walk_plan(scenario_data, **walk):
    data = scenario_data("paper_s3_walk")
    del data["plan"]["phases"]
    data["plan"]["walk"] = {"steps": 8, "stride_m": [0.15, 0.0], **walk}
    data["disturbance"] = []
    return FootstepPlan(parse_scenario(data).plan, 0.24, 0.14)


@pytest.mark.parametrize(
    ("stride", "turn", "body", "yaw"),
    [
        ([0.15, 0.0], 0.0, [1.2, 0.0], 0.0),  # forward
        ([0.0, 0.1], 0.0, [0.0, 0.8], 0.0),  # lateral
        ([0.1, 0.05], 0.0, [0.8, 0.4], 0.0),  # diagonal
        ([0.0, 0.0], np.pi / 8, [0.0, 0.0], np.pi),  # turning in place
    ],
)
def test_walk_shorthand_ends_with_the_feet_square_to_the_body(
    scenario_data, stride, turn, body, yaw
):
    plan = _walk_plan(scenario_data, stride_m=stride, turn_rad=turn)
    last = plan.phases[-1]
    assert last.support == "both" and len(plan.phases) == 1 + 2 * 9
    left, right = last.feet["left"], last.feet["right"]
    np.testing.assert_allclose(0.5 * (left.xy + right.xy), body, atol=1e-12)
    np.testing.assert_allclose([left.yaw, right.yaw], [yaw, yaw], atol=1e-12)
    np.testing.assert_allclose(
        left.xy - right.xy, 0.2 * np.array([-np.sin(yaw), np.cos(yaw)]), atol=1e-12
    )
    for phase in plan.phases:  # rotated soles: every single-support polygon is one sole
        if phase.support != "both":
            np.testing.assert_allclose(phase.polygon.area(), 0.24 * 0.14, rtol=1e-9)
            pose = phase.feet[phase.support]
            assert phase.polygon.contains(
                pose.xy + 0.119 * np.array([np.cos(pose.yaw), np.sin(pose.yaw)])
            )
    # alternation: supports never repeat between consecutive single-support phases
    singles = [p.support for p in plan.phases if p.support != "both"]
    assert all(a != b for a, b in zip(singles, singles[1:], strict=False))
