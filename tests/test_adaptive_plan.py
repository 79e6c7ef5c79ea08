"""The adaptive plan: a landing moved or a touchdown moved during the swing re-plans the swing
from its current state (no jump in position, velocity or acceleration) and keeps the landing
creep; later landings keep their strides; steps inserted from standing."""

from __future__ import annotations

import numpy as np
import pytest

from humanoid_rmpc.plan.adaptive_plan import AdaptivePlan
from humanoid_rmpc.plan.swing import LANDING_CLEARANCE, LANDING_CREEP, LANDING_SPEED
from humanoid_rmpc.scenario.schema import parse_scenario

FIELDS = ("position", "velocity", "acceleration")


def _plan(scenario_data, name="walk_forward") -> AdaptivePlan:
    s = parse_scenario(scenario_data(name))
    return AdaptivePlan(s.plan, s.robot.foot_length, s.robot.foot_width, s.timing.mpc_period)


def _targets(plan, side, times):
    return [plan.contact_targets(t).foot(side) for t in times]


def _assert_continuous(before, after, t, side, eps=1e-6):
    """``after`` (a plan changed at t) starts where ``before`` was at t, with the same velocity
    and acceleration, and moves smoothly on from there."""
    a, b = before.contact_targets(t).foot(side), after.contact_targets(t).foot(side)
    for f in FIELDS:
        np.testing.assert_allclose(getattr(a, f), getattr(b, f), atol=1e-12, err_msg=f)
    assert a.yaw == pytest.approx(b.yaw, abs=1e-12)
    assert a.yaw_rate == pytest.approx(b.yaw_rate, abs=1e-12)
    c = after.contact_targets(t + eps).foot(side)
    assert np.abs(c.position - b.position).max() < 2 * eps * max(1.0, np.abs(b.velocity).max())
    assert np.abs(c.velocity - b.velocity).max() < 2 * eps * max(1.0, np.abs(b.acceleration).max())


@pytest.mark.parametrize("t", [1.05, 1.2, 1.4, 1.55])  # left swing of walk_forward: [1.0, 1.8)
def test_moving_the_landing_in_flight_is_continuous_and_keeps_the_creep(scenario_data, t):
    plan = _plan(scenario_data)
    i = plan.phase_index(t)
    assert plan.phases[i].support == "right"
    new = np.array([0.22, 0.16])
    moved = plan.moved(t, {i: new})
    _assert_continuous(plan, moved, t, "left")
    phase = moved.phases[i]
    times = np.linspace(phase.start, phase.end - 1e-6, 161)
    for a, b in zip(_targets(plan, "left", times), _targets(moved, "left", times), strict=True):
        assert b.position[2] == pytest.approx(a.position[2], abs=1e-15)  # the height: unchanged
        assert b.velocity[2] == pytest.approx(a.velocity[2], abs=1e-15)
    end = moved.swings[i].retargets[-1].end
    for target in _targets(moved, "left", [phase.start + end, phase.end - 1e-6]):
        np.testing.assert_allclose(target.position[:2], new, atol=1e-12)
        np.testing.assert_allclose(target.velocity[:2], 0.0, atol=1e-12)
    stance = moved.contact_targets(phase.end + 0.05).left
    assert stance.in_contact
    np.testing.assert_allclose(stance.position[:2], new)


def test_moving_twice_chains_from_the_current_state(scenario_data):
    plan = _plan(scenario_data)
    once = plan.moved(1.3, {1: np.array([0.2, 0.2])})
    twice = once.moved(1.45, {1: np.array([0.1, 0.25])})
    _assert_continuous(once, twice, 1.45, "left")
    np.testing.assert_allclose(twice.landing(1), [0.1, 0.25])


@pytest.mark.parametrize(("t", "end"), [(1.2, 1.5), (1.3, 1.6), (1.45, 1.75)])
def test_a_sooner_touchdown_is_continuous_and_ends_with_the_same_creep(scenario_data, t, end):
    plan = _plan(scenario_data)
    i = plan.phase_index(t)
    retimed = plan.retimed(t, i, end)
    _assert_continuous(plan, retimed, t, "left")
    phase = retimed.phases[i]
    assert phase.end == pytest.approx(end)
    assert retimed.phases[i + 1].start == pytest.approx(end)  # later phases move with it
    assert retimed.phases[-1].start == pytest.approx(plan.phases[-1].start - (1.8 - end))
    creep = np.linspace(end - LANDING_CREEP, end - 1e-6, 11)
    for target, s in zip(_targets(retimed, "left", creep), creep - creep[0], strict=True):
        assert target.position[2] == pytest.approx(LANDING_CLEARANCE - LANDING_SPEED * s)
        assert target.velocity[2] == pytest.approx(-LANDING_SPEED)
        np.testing.assert_allclose(target.position[:2], plan.landing(i), atol=1e-12)
    heights = [f.position[2] for f in _targets(retimed, "left", np.linspace(t, end, 50))]
    assert min(heights) > LANDING_CLEARANCE - LANDING_SPEED * LANDING_CREEP - 1e-12


def test_later_landings_keep_their_strides(scenario_data):
    plan = _plan(scenario_data)
    moved = plan.moved(1.2, {1: plan.landing(1) + [0.05, 0.03]})
    for i, phase in enumerate(plan.phases):
        if phase.land is None:
            continue
        shift = moved.landing(i) - plan.landing(i)
        np.testing.assert_allclose(shift, [0.05, 0.03], atol=1e-12)
    assert moved.strides == plan.strides  # the planned strides, which the footstep QP keeps


def test_steps_inserted_from_standing(scenario_data):
    plan = _plan(scenario_data, "push_recovery_standing")
    inserted = plan.with_steps(1.0, "right", single=0.6, double=0.1)
    supports = [p.support for p in inserted.phases]
    assert supports == ["both", "left", "both", "right", "both"]
    durations = [p.end - p.start for p in inserted.phases[:4]]
    np.testing.assert_allclose(durations, [1.1, 0.6, 0.1, 0.6])
    assert inserted.phases[-1].end == np.inf and inserted.inserted == 2
    # the recovery step starts where the foot stands; the closing one beside it, as they stood
    np.testing.assert_allclose(inserted.landing(1), [0.0, -0.1])
    np.testing.assert_allclose(inserted.landing(3) - inserted.landing(1), [0.0, 0.2])
    with pytest.raises(ValueError, match="last phase"):
        _plan(scenario_data).with_steps(0.5, "right", 0.6, 0.1)
    # steps again at the start of the standing phase after the inserted ones: its start is a
    # sum of durations (2.4000000000000004 s) that the period's time (2.4 s) is a hair short of;
    # the plan's own phase lookup (to 1e-9 s) has it standing, and so must the insertion
    start = inserted.phases[-1].start
    t = round(start, 6)
    assert inserted.phase_index(t) == len(inserted.phases) - 1
    again = inserted.with_steps(t, "left", single=0.6, double=0.1)
    assert again.inserted == 4


def test_a_step_of_the_other_foot_inserted_first_while_walking(scenario_data):
    """walk_forward in the double support [2.8, 3.0) before the right single support (the left
    foot swings next): the right foot steps first, lifting off one period later and landing
    where it stands; then the planned left step, with its landing and stride, and every phase
    before keeps its index, start and end."""
    plan = _plan(scenario_data)
    i = plan.phase_index(2.85)
    assert plan.phases[i].support == "both" and plan.phases[i + 1].support == "right"
    first = plan.with_step_first(2.85, "right", single=0.4, double=0.1)
    for a, b in zip(first.phases[:i], plan.phases[:i], strict=True):
        assert (a.start, a.end, a.support, a.land) == (b.start, b.end, b.support, b.land)
    assert first.phases[i].end == pytest.approx(2.95)  # lift-off one period after t
    assert [p.support for p in first.phases[i : i + 4]] == ["both", "left", "both", "right"]
    np.testing.assert_allclose(first.landing(i + 1), plan.phases[i].feet["right"].xy)
    np.testing.assert_allclose(first.landing(i + 3), plan.landing(i + 1))  # the planned step
    assert first.phases[i + 3].start == pytest.approx(2.95 + 0.4 + 0.1)
    np.testing.assert_allclose(first.strides[i + 3], plan.strides[i + 1])
    assert first.inserted == 1
    P = len(plan.phases)  # identities: the planned phases keep theirs, the inserted get new ones
    assert first.ids == (*range(i + 1), P, P + 1, *range(i + 1, P))
    assert first.origin(i + 1, P) is None and first.origin(i + 3, P) == i + 1
    # the right foot stands still until it lifts off, then swings back onto its own spot
    targets = [first.contact_targets(t).right for t in np.arange(2.8, 3.35, 0.005)]
    assert all(tg.in_contact for tg in targets[:30]) and not targets[40].in_contact
    assert (
        max(np.abs(tg.position[:2] - plan.phases[i].feet["right"].xy).max() for tg in targets)
        < 1e-9
    )
    with pytest.raises(ValueError, match="stance foot"):
        plan.with_step_first(2.85, "left", 0.4, 0.1)
    with pytest.raises(ValueError, match="double support"):
        plan.with_step_first(2.5, "left", 0.4, 0.1)


@pytest.mark.parametrize("t", [2.85, 2.3])  # in the double support [2.8, 3.0), in the one before
def test_a_double_support_held_longer_moves_the_rest_of_the_walk_later(scenario_data, t):
    """walk_forward's double support [2.8, 3.0) held 0.3 s longer, decided in it or in the left
    single support before it: every phase before keeps its timing, the held one ends 0.3 s later,
    every later phase starts and ends 0.3 s later with the same support and landing, and the
    feet are where they were planned, standing through the longer double support."""
    plan = _plan(scenario_data)
    held = plan.held(t, 0.3)
    i = plan.phase_index(2.85)
    assert plan.phases[i].support == "both"
    for a, b in zip(held.phases[:i], plan.phases[:i], strict=True):
        assert (a.start, a.end, a.support, a.land) == (b.start, b.end, b.support, b.land)
    assert held.phases[i].start == plan.phases[i].start
    assert held.phases[i].end == pytest.approx(plan.phases[i].end + 0.3, abs=1e-12)
    for a, b in zip(held.phases[i + 1 : -1], plan.phases[i + 1 : -1], strict=True):
        assert (a.support, a.land) == (b.support, b.land)
        assert a.start == pytest.approx(b.start + 0.3, abs=1e-12)
        assert a.end == pytest.approx(b.end + 0.3, abs=1e-12)
    assert held.ids == plan.ids and held.inserted == plan.inserted
    assert held.hold_phase(t) == i and held.holds == {i: 0.3}  # counted, and summed
    assert held.held(t, 0.2).holds[i] == pytest.approx(0.5, abs=1e-12)
    first = held.with_step_first(2.85, "right", 0.4, 0.1)  # later indices move on by two
    assert first.holds == {i: 0.3}
    later_hold = plan.held(3.5, 0.1).with_step_first(2.85, "right", 0.4, 0.1)  # [3.8, 4.0)
    assert later_hold.holds == {plan.phase_index(3.9) + 2: 0.1}
    for tick in np.arange(2.8, 3.3, 0.005):  # both soles stay where they landed
        targets = held.contact_targets(tick)
        for side in ("left", "right"):
            foot = targets.foot(side)
            assert foot.in_contact
            np.testing.assert_allclose(foot.position[:2], plan.phases[i].feet[side].xy, atol=1e-12)
    later = plan.phases[i + 1].start + 0.1  # the next swing, 0.3 s later
    np.testing.assert_allclose(
        held.contact_targets(later + 0.3).foot("left").position,
        plan.contact_targets(later).foot("left").position,
        atol=1e-9,
    )
    with pytest.raises(ValueError, match="no double support"):
        plan.held(plan.phases[-1].start + 0.5, 0.3)  # standing: the last phase lasts forever
