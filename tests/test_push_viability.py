"""The one-axis push-survival bound (theory.push_viability, app.viability): the closed form
without steps, its schedules replayed by an independent integration, no random schedule doing
better than it, and the campaign's lateral 1 s pushes it rules out."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from humanoid_rmpc import api
from humanoid_rmpc.app.viability import axis_states, push_verdict, stepping_limits
from humanoid_rmpc.theory.push_viability import (
    AxisState,
    Step,
    Stepping,
    mirrored,
    push_offset,
    survivable,
)

OMEGA = math.sqrt(9.81 / 0.8)  # [1/s]
MASS = 58.0  # [kg]
LATERAL = Stepping(0.07, {"left": (0.16, 0.45), "right": (-0.45, -0.16)}, min_swing=0.3)
FEET = {"left": 0.1, "right": -0.1}  # [m]


def test_without_a_step_the_limit_is_the_closed_form():
    """Holding the CoP at the sole's edge P through a push of offset d for D seconds, ξ comes
    back iff (ξ₀ − P + d) e^{ωD} ≤ d: ξ₀* = P − d + d e^{−ωD}."""
    d, duration = push_offset(80.0, MASS, OMEGA), 1.0
    no_step = replace(LATERAL, min_swing=10.0)
    edge = FEET["left"] + LATERAL.half_extent
    limit = edge - d + d * math.exp(-OMEGA * duration)
    for swinging in ("right", None):
        inside = AxisState(limit - 1e-7, FEET, swinging, 0.05)
        outside = replace(inside, capture_point=limit + 1e-7)
        caught = survivable(OMEGA, inside, d, duration, no_step)
        assert caught.survivable and caught.captured_at == pytest.approx(duration)
        assert not survivable(OMEGA, outside, d, duration, no_step).survivable
    # within reach of ξ + d from the start: held at once
    held = survivable(OMEGA, AxisState(edge - d, FEET), d, duration, no_step)
    assert held.survivable and held.captured_at == 0.0 and held.steps == ()


def _replay(state: AxisState, d: float, duration: float, steps: tuple[Step, ...], until: float):
    """ξ(until) [m] and the feet then, integrated (RK45) with the CoP at min(ξ + d, P(t)), P(t)
    the furthest edge of the soles in contact under the schedule ``steps``."""
    feet = dict(state.feet)
    events = sorted(
        [(s.touchdown, "land", s) for s in steps] + [(s.lift_off, "lift", s) for s in steps],
        key=lambda e: (e[0], e[1] == "lift"),
    )
    flying = {state.swinging} if state.swinging else set()
    xi, t = state.capture_point, 0.0
    for time, kind, step in [*(e for e in events if e[0] >= 0.0), (until, "end", None)]:
        if time > t:
            support = max(y for side, y in feet.items() if side not in flying) + LATERAL.half_extent

            def rate(s, x, support=support):
                push = d if s < duration else 0.0
                p = min(x[0] + push, support)
                return [OMEGA * (x[0] - p + push)]

            breaks = [b for b in (duration,) if t < b < time]
            for a, b in zip([t, *breaks], [*breaks, time], strict=True):
                xi = solve_ivp(rate, (a, b), [xi], rtol=1e-11, atol=1e-13).y[0, -1]
            t = time
        if kind == "land":
            feet[step.side] = step.position
            flying.discard(step.side)
        elif kind == "lift":
            flying.add(step.side)
    return xi, feet, flying


@pytest.mark.parametrize("seed", range(12))
def test_a_schedule_it_finds_captures_the_capture_point_when_replayed(seed):
    """Random states and pushes the bound calls survivable: its schedule, integrated on its own,
    respects the swing time and the reach, and leaves ξ + d within the support when it says."""
    rng = np.random.default_rng(seed)
    found = 0
    while found < 3:
        swinging = rng.choice(["left", "right", "none"])
        state = AxisState(
            float(rng.uniform(0.0, 0.2)),
            FEET,
            None if swinging == "none" else str(swinging),
            float(rng.uniform(0.0, 0.4)),
        )
        d, duration = float(rng.uniform(0.02, 0.15)), float(rng.choice([0.2, 0.5, 1.0]))
        verdict = survivable(OMEGA, state, d, duration, LATERAL)
        if not verdict.survivable or not verdict.steps:
            continue
        found += 1
        positions = dict(state.feet)
        for step in verdict.steps:
            assert step.touchdown - step.lift_off >= LATERAL.min_swing - 1e-9
            lo, hi = LATERAL.reach[step.side]
            other = positions["right" if step.side == "left" else "left"]
            assert lo - 1e-12 <= step.position - other <= hi + 1e-12
            positions[step.side] = step.position
        xi, feet, flying = _replay(state, d, duration, verdict.steps, verdict.captured_at)
        support = max(y for side, y in feet.items() if side not in flying) + LATERAL.half_extent
        rest = d if verdict.captured_at < duration else 0.0
        assert xi + rest <= support + 1e-7, (state, d, duration, verdict)


def _random_schedule_captures(
    rng, state: AxisState, d: float, duration: float, stepping: Stepping, after: float
) -> bool:
    """One random schedule (swings and double supports a little longer than their minimum,
    either sole lifting, landings near the end of the reach) with the best CoP: does ξ ever
    become holdable?"""
    dt, horizon = 0.002, duration + after
    feet, flying, landed = dict(state.feet), state.swinging, None
    left_in_mode = state.elapsed  # [s] time in the current swing or double support
    plan_swing = stepping.min_swing + rng.exponential(0.005)
    plan_ds = rng.exponential(0.005)
    xi, t = state.capture_point, 0.0
    growth = math.exp(OMEGA * dt)
    while t < horizon:
        push = d if t < duration - 1e-12 else 0.0
        support = max(y for side, y in feet.items() if side != flying) + stepping.half_extent
        if xi + push <= support:
            return True
        if flying and left_in_mode >= plan_swing:  # touch down within reach of the other sole
            lo, hi = stepping.reach[flying]
            other = feet["right" if flying == "left" else "left"]
            feet[flying] = other + rng.uniform(max(lo, hi - 0.01), hi)
            landed, flying, left_in_mode, plan_ds = flying, None, 0.0, rng.exponential(0.005)
            continue
        if not flying and left_in_mode >= plan_ds:
            if landed is None:
                flying = str(rng.choice(["left", "right"]))
            else:
                flying = ("right" if landed == "left" else "left") if rng.random() < 0.9 else landed
            left_in_mode = 0.0
            plan_swing = stepping.min_swing + rng.exponential(0.005)
            continue
        a = support - push
        xi = a + (xi - a) * growth
        t += dt
        left_in_mode += dt
    return False


def test_no_random_schedule_survives_what_it_rules_out():
    """Random schedules near the best ones (a close-in step, then a quick wide one) on states
    just beyond the bound, with 0.22 s swings where steps do help: none captures ξ; just inside
    the bound the same search does (it can succeed)."""
    rng = np.random.default_rng(7)
    d = push_offset(80.0, MASS, OMEGA)
    quick = replace(LATERAL, min_swing=0.22)
    for swinging, elapsed in (("right", 0.045), (None, 0.095), ("left", 0.1)):

        def verdict(xi, swinging=swinging, elapsed=elapsed):
            state = AxisState(xi, FEET, swinging, elapsed)
            return survivable(OMEGA, state, d, 1.0, quick, after=0.3)

        lo, hi = 0.0, 0.2  # bisect the largest survivable ξ₀
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if verdict(mid).survivable else (lo, mid)
        assert verdict(lo).steps  # steps are needed there (beyond the no-step limit)
        beyond = AxisState(hi + 1e-4, FEET, swinging, elapsed)
        inside = AxisState(lo - 1e-2, FEET, swinging, elapsed)
        assert not any(
            _random_schedule_captures(rng, beyond, d, 1.0, quick, 0.3) for _ in range(400)
        )
        assert any(_random_schedule_captures(rng, inside, d, 1.0, quick, 0.3) for _ in range(400))


def test_shorter_swings_and_longer_reach_widen_what_survives():
    d = push_offset(80.0, MASS, OMEGA)
    state = AxisState(0.0864, FEET, "right", 0.045)
    assert not survivable(OMEGA, state, d, 1.0, LATERAL).survivable
    quick = survivable(OMEGA, state, d, 1.0, replace(LATERAL, min_swing=0.2))
    assert quick.survivable
    assert [s.side for s in quick.steps[:2]] == ["right", "left"]  # close in, then step out
    narrow = {"left": (0.16, 0.25), "right": (-0.25, -0.16)}
    assert not survivable(
        OMEGA, state, d, 1.0, replace(LATERAL, min_swing=0.2, reach=narrow)
    ).survivable


def test_mirrored_is_the_reflection():
    state = AxisState(0.03, FEET, "left", 0.1)
    once, stepping = mirrored(state, LATERAL)
    assert once.feet == {"left": -0.1, "right": 0.1} and once.capture_point == -0.03
    assert stepping.reach == {"left": (-0.45, -0.16), "right": (0.16, 0.45)}
    assert mirrored(once, stepping) == (state, LATERAL)
    # a push to the right on the left sole, reflected, with the soles' names swapped: the same
    # push to the left on the right sole (a case that needs steps)
    quick = replace(LATERAL, min_swing=0.2)
    towards_right = AxisState(-0.0864, FEET, "left", 0.045)
    reflected, stepping = mirrored(towards_right, quick)
    swapped = AxisState(0.0864, FEET, "right", 0.045)
    d = push_offset(80.0, MASS, OMEGA)
    a = survivable(OMEGA, swapped, d, 1.0, quick)
    b = survivable(OMEGA, reflected, d, 1.0, stepping)
    assert a.survivable and a.steps and a.captured_at > 0.0
    assert (a.survivable, a.captured_at) == (b.survivable, b.captured_at)
    assert a.margin == pytest.approx(b.margin, abs=1e-12)
    assert [(s.side, s.touchdown) for s in a.steps] == [
        ({"left": "right", "right": "left"}[s.side], s.touchdown) for s in b.steps
    ]


def test_bad_arguments_are_named():
    state = AxisState(0.0, FEET)
    with pytest.raises(ValueError, match="offset must be >= 0 m"):
        survivable(OMEGA, state, -0.1, 1.0, LATERAL)
    with pytest.raises(ValueError, match=r"reach\['left'\] must be \(lo, hi\)"):
        survivable(
            OMEGA,
            state,
            0.1,
            1.0,
            replace(LATERAL, reach={"left": (0.4, 0.2), "right": (-0.4, -0.2)}),
        )


# The lateral 80 N × 1 s campaign of the README (`push_campaign.py walk_push_stepping --force 80
# --push-s 1.0 --directions 4 --phases 5 --seed 1 --window 2 6`): its push starts.
CAMPAIGN_STARTS = (3.895, 4.045, 5.02, 5.805, 2.135)


def test_the_lateral_campaign_pushes_towards_the_stance_sole_are_beyond_any_stepping():
    """On walk_push_stepping's gait, 80 N for 1 s to the left as the left sole takes (or carries)
    the load, or to the right as the right one does, cannot be survived by any stepping with the
    adapter's shortest swing (0.3 s) and no crossing; the other five can. Swings of 0.2 s would
    save all ten."""
    s = api.load(
        "walk_push_stepping", ["disturbance[0].force_n=[0.0, 0.0]"], plant="lipm", duration=6.0
    )
    run = api.simulate(s)
    plan, times, xi = run.result.setup.plan, run.log["time"], run.log["capture_point"]
    verdicts = {}
    for start in CAMPAIGN_STARTS:
        k = int(np.argmin(np.abs(times - start)))
        for direction, force in ((90, [0.0, 80.0]), (270, [0.0, -80.0])):
            v = push_verdict(s, plan, start, xi[k], np.array(force), 1.0)
            verdicts[direction, start] = v.survivable
            assert v.axes[0].survivable  # nothing along x: the gait's own steps stop it
            assert push_verdict(
                s, plan, start, xi[k], np.array(force), 1.0, min_swing=0.2
            ).survivable
    lost = {key for key, ok in verdicts.items() if not ok}
    assert lost == {(90, 3.895), (90, 4.045), (90, 5.805), (90, 2.135), (270, 5.02)}


def test_scenario_limits_and_axis_states_come_from_the_scenario_and_its_plan():
    s = api.load("walk_push_stepping")
    x, y = stepping_limits(s)
    assert x.half_extent == pytest.approx(0.12) and y.half_extent == pytest.approx(0.07)
    assert x.reach["left"] == x.reach["right"] == (-0.3, 0.3)
    assert y.reach == {"left": (0.16, 0.45), "right": (-0.45, -0.16)}
    assert x.min_swing == y.min_swing == pytest.approx(0.3)  # retime_lead_s
    run = api.simulate(api.load("walk_push_stepping", duration=1.2))
    plan = run.result.setup.plan
    sx, sy = axis_states(plan, 1.05, np.array([0.01, 0.02]))
    assert sy.swinging == "left" and sy.elapsed == pytest.approx(0.05)  # left swings from 1.0 s
    assert sy.feet == {"left": 0.1, "right": -0.1} and sy.capture_point == 0.02
    assert sx.capture_point == 0.01
    turned = api.load("walk_turn")
    turn_run = api.simulate(api.load("walk_turn", plant="lipm", duration=6.0))
    yawed = [
        p.start
        for p in turn_run.result.setup.plan.phases
        if any(abs(f.yaw) > 0 for f in p.feet.values())
    ]
    with pytest.raises(ValueError, match="yaw at t = .* must be 0 rad"):
        axis_states(turn_run.result.setup.plan, yawed[0] + 0.01, np.zeros(2))
    assert turned.name == "walk_turn"
