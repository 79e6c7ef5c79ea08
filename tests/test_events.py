"""Events read from a run's log: push intervals, and touchdowns measured from the soles' normal
forces on the full body, where the plan says the feet land."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from humanoid_rmpc.app.controller import build_setup
from humanoid_rmpc.app.events import push_intervals, run_events
from humanoid_rmpc.app.runner import run
from humanoid_rmpc.scenario.schema import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def test_push_intervals_start_and_end_on_ticks():
    t = np.arange(10) * 0.005
    push = np.zeros((10, 2))
    push[2:5] = [3.0, 4.0]
    push[7:] = [0.0, -1.0]  # still pushing at the end of the log
    expected = [(0.01, 0.025, 5.0), (0.035, 0.05, 1.0)]
    assert push_intervals(t, push) == [pytest.approx(e, abs=1e-12) for e in expected]
    assert push_intervals(t, np.zeros((10, 2))) == []


def test_measured_touchdowns_are_the_planned_landings():
    """Walking in place (2.3 s: one step of each foot): each measured touchdown is a sole
    landing at the plan's landing time, a few ms early (the swing sole is aimed slightly below
    the floor, see ``humanoid_plant``), and no other touchdown is reported."""
    scenario = replace(load_scenario(ROOT / "scenarios/walk_in_place.toml"), duration=3.1)
    result = run(build_setup(scenario))
    assert result.completed
    plan = result.setup.plan
    planned = [
        (phase.end, "right" if phase.support == "left" else "left")
        for phase in plan.phases
        if phase.land is not None and phase.end <= 3.1
    ]
    assert len(planned) == 2
    measured = [(e.time, e.text.split()[1]) for e in run_events(result) if e.kind == "touchdown"]
    assert [side for _, side in measured] == [side for _, side in planned]
    for (when, _), (landing, _) in zip(measured, planned, strict=True):
        assert landing - 0.03 <= when <= landing + 0.005, (when, landing)


def test_footstep_adaptation_decisions_are_events_with_the_landings_chosen():
    """walk_push_stepping on the LIPM, the held-double-support test's push (150 N to the left late
    in the left single support, no step inserted first): every period footstep adaptation decided
    is one event at its MPC time naming the decision, the periods that held the double support
    among them, each with the landings the footstep QP chose then, as the run's adaptation
    recorded them; a run without adaptation has none."""
    from humanoid_rmpc import api
    from humanoid_rmpc.app.stepping_loop import MODES

    push = [
        "disturbance[0].start_s=4.55",
        "disturbance[0].end_s=4.75",
        "disturbance[0].force_n=[0.0, 150.0]",
        "plant.cop_saturation=true",
        "plan.adapt.step_first=false",
    ]
    result = run(build_setup(api.load("walk_push_stepping", push, plant="lipm", duration=7.8)))
    events = [e for e in run_events(result) if e.kind == "adaptation"]
    modes = result.log["mpc_mode"].astype(int)
    decided = result.log["mpc_time"][modes != 0]
    assert len(events) == len(decided) > 0
    np.testing.assert_allclose([e.time for e in events], decided, atol=1e-12)
    held = result.log["mpc_time"][modes == MODES.index("held")]
    assert len(held) and all(
        "held" in e.text for e in events if np.isclose(held, e.time, atol=1e-12).any()
    )
    plan = result.setup.plan
    for when, _, steps in result.adaptation.events:
        (event,) = [e for e in events if abs(e.time - when) < 1e-12]
        for i, xy in steps.items():
            foot = "right" if plan.phases[i].support == "left" else "left"
            assert f"{foot} ({xy[0]:+.3f}, {xy[1]:+.3f}) m" in event.text
    fixed = run(
        build_setup(
            api.load(
                "walk_push_stepping",
                [*push, "plan.adapt.enabled=false"],
                plant="lipm",
                duration=6.0,
            )
        )
    )
    assert not [e for e in run_events(fixed) if e.kind == "adaptation"]


def test_a_lightly_loaded_sole_on_the_floor_does_not_touch_down_again():
    """Full body, walk_push_hold (150 N to the right at 2.7 s): the double support
    after the right foot lands is held, its left sole at a few tens of newtons, above and below
    the 20 N touchdown threshold. The measured touchdowns are the landings of the final plan
    only (each within 30 ms before its landing time, as walking in place measures them)."""
    from humanoid_rmpc import api

    run = api.simulate(api.load("walk_push_hold", duration=5.0))
    assert run.exit_code == 0 and run.summary["adaptation"]["double_supports_held"] >= 1
    plan, t = run.result.setup.plan, run.log["time"]
    left = run.log["sole_normal_force"][:, 0]
    held = plan.phases[plan.phase_index(2.85)]
    during = (t > held.start + 0.1) & (t < held.end)
    assert left[during].min() < 20.0 < left[during].max()  # crosses the threshold, on the floor
    planned = [
        (phase.end, "right" if phase.support == "left" else "left")
        for phase in plan.phases
        if phase.land is not None and t[0] < phase.end <= t[-1]
    ]
    measured = [
        (e.time, e.text.split()[1]) for e in run_events(run.result) if e.kind == "touchdown"
    ]
    assert [side for _, side in measured] == [side for _, side in planned]
    for (when, _), (landing, _) in zip(measured, planned, strict=True):
        assert landing - 0.03 <= when <= landing + 0.005, (when, landing)
