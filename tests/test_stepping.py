"""Footstep adaptation in the closed loop on the LIPM: nothing changes within W; beyond it, a
push that fixed footsteps cannot survive is survived by moving (and retiming) steps, and a push
while standing by two inserted steps, after which the robot stands again."""

from __future__ import annotations

import numpy as np
import pytest

from humanoid_rmpc import api
from humanoid_rmpc.app.controller import build_setup
from humanoid_rmpc.app.runner import run
from humanoid_rmpc.app.stepping_loop import MODES
from humanoid_rmpc.app.summary import adaptation_summary
from humanoid_rmpc.plan.reach import Reach


def _run(name, overrides=(), duration=None, **kw):
    scenario = api.load(name, list(overrides), plant="lipm", duration=duration)
    return run(build_setup(scenario), **kw)


@pytest.mark.parametrize(
    ("name", "duration"), [("walk_forward", 8.0), ("push_recovery_standing", 9.0)]
)
def test_within_w_the_adapted_run_is_the_fixed_run(name, duration):
    """walk_forward's random pushes and push_recovery_standing's pulses stay in W: the fixed
    RCL QP stays feasible every period, so the adapted run never moves a footstep and is the
    fixed run, tick for tick (both stepped tick by tick, the same arithmetic)."""
    fixed = _run(name, duration=duration, closed_form=False)
    adapted = _run(name, ["plan.adapt.enabled=true"], duration=duration)
    assert fixed.completed and adapted.completed
    assert not adapted.adaptation.events and adapted.adaptation.inserted_steps == 0
    assert not adapted.log["mpc_mode"].any()  # every period: the fixed-footstep QP
    for key in ("com", "com_velocity", "cop", "reference", "cop_reference", "support_margin"):
        np.testing.assert_array_equal(adapted.log[key], fixed.log[key], err_msg=key)
    for a, b in zip(adapted.setup.plan.phases, fixed.setup.plan.phases, strict=True):
        assert a.land == b.land and a.start == b.start and a.end == b.end


def _reachable(result) -> bool:
    adapt = result.setup.scenario.plan.adapt
    reach = Reach(adapt.reach_forward, adapt.reach_width)
    for phase in result.setup.plan.phases:
        if phase.land is None:
            continue
        stance = phase.feet[phase.support]
        swing = "left" if phase.support == "right" else "right"
        if not reach.contains(stance.xy, stance.yaw, swing, [phase.land.x, phase.land.y]):
            return False
    return True


SATURATED = ["plant.cop_saturation=true"]


def test_a_push_fixed_footsteps_cannot_survive_is_survived_by_stepping():
    """walk_push_stepping: 150 N for 0.2 s to the right while the right foot swings, on a LIPM
    whose CoP saturates on the support polygon. With fixed footsteps the capture point leaves
    the support for good; with adaptation the right foot lands farther out and the walk goes
    on, every landing within reach of the sole it steps from."""
    fixed = _run("walk_push_stepping", [*SATURATED, "plan.adapt.enabled=false"], duration=6.0)
    assert fixed.diverged_time is not None and fixed.diverged_time < 2.6
    adapted = _run("walk_push_stepping", SATURATED, duration=6.0)
    assert adapted.completed and adapted.diverged_time is None, adapted.stop_reason
    moved = {phase for _, _, footsteps in adapted.adaptation.events for phase in footsteps}
    assert 3 in moved  # the right foot's step in flight during the push
    planned, actual = adapted.adaptation.planned.phases[3].land, adapted.setup.plan.phases[3].land
    assert actual.y < planned.y - 0.05  # farther right
    assert _reachable(adapted)
    assert adapted.log["support_margin"].min() >= -1e-9  # the applied CoP in the soles' polygon


def _lost_without(push, switch_off, mode, duration):
    """walk_push_stepping under ``push``: the capture point leaves the support with
    ``switch_off`` set, and the run completes without it, some period deciding ``mode``."""
    without = _run("walk_push_stepping", [*push, switch_off], duration=duration)
    assert without.diverged_time is not None
    adapted = _run("walk_push_stepping", push, duration=duration)
    assert adapted.completed and adapted.diverged_time is None, adapted.stop_reason
    assert (adapted.log["mpc_mode"].astype(int) == MODES.index(mode)).any()
    return adapted


def test_retiming_lands_sooner_where_moving_the_landing_alone_fails():
    """The same push 0.1 s earlier in the step: moving the landing point alone is not enough
    (the capture point outruns the lateral reach before the planned touchdown); landing sooner
    is."""
    push = ["disturbance[0].start_s=2.0", "disturbance[0].end_s=2.2", *SATURATED]
    adapted = _lost_without(push, "plan.adapt.retime=false", "retimed", duration=6.0)
    assert adapted.setup.plan.phases[3].end < adapted.adaptation.planned.phases[3].end - 0.1


def test_the_next_stance_foot_steps_first_where_moving_and_retiming_fail():
    """150 N for 0.2 s to the left from t = 4.55 s, late in the left single support: neither
    moving nor retiming the coming steps keeps the QP feasible, and without ``step_first`` the
    capture point leaves the support. With it, in the double support after the right foot lands,
    the right foot (the next single support's stance foot) steps once first; the planned left
    step follows, and the walk goes on with every landing within reach. (Double supports are
    not held here, ``hold_max_s = 0``: holding one is another way out of this push.)"""
    push = ["disturbance[0].start_s=4.55", "disturbance[0].end_s=4.75", *SATURATED]
    push += ["disturbance[0].force_n=[0.0, 150.0]", "plan.adapt.hold_max_s=0"]
    without = _run("walk_push_stepping", [*push, "plan.adapt.step_first=false"], duration=7.8)
    assert without.diverged_time is not None and without.adaptation.inserted_steps == 0
    adapted = _run("walk_push_stepping", push, duration=7.8)
    assert adapted.completed and adapted.diverged_time is None, adapted.stop_reason
    assert adapted.adaptation.inserted_steps == 1
    inserted = [t for t, mode, _ in adapted.adaptation.events if mode == "inserted"]
    assert len(inserted) == 1 and 4.8 <= inserted[0] < 5.0  # in the double support
    plan, planned = adapted.setup.plan, adapted.adaptation.planned
    i = plan.phase_index(inserted[0])
    assert plan.phases[i + 1].support == "left"  # the right foot steps first
    assert [p.support for p in plan.phases[i + 2 : i + 4]] == ["both", "right"]
    assert len(plan.phases) == len(planned.phases) + 2
    # events name the final plan's phases: the inserted step's landing, where it landed
    steps = next(steps for t, mode, steps in adapted.adaptation.events if mode == "inserted")
    np.testing.assert_allclose(steps[i + 1], plan.landing(i + 1), atol=1e-12)
    summary = adaptation_summary(adapted)
    assert summary["inserted_steps"] == 1 and summary["steps_decided"] >= 2
    assert _reachable(adapted)
    assert adapted.log["support_margin"].min() >= -1e-9


def test_a_double_support_held_longer_brings_the_capture_point_back():
    """The step-first test's push (150 N to the left, late in the left single support), with no
    step inserted first: without holding the double support the capture point leaves the
    support. Holding the double support after the right foot lands (``hold_max_s``) keeps both
    soles down while the CoP between them brings the capture point back; the left foot then
    steps out to the left, and the walk goes on, every landing within reach, the applied CoP in
    the support polygon at every tick."""
    push = ["disturbance[0].start_s=4.55", "disturbance[0].end_s=4.75", *SATURATED]
    push += ["disturbance[0].force_n=[0.0, 150.0]", "plan.adapt.step_first=false"]
    held = _lost_without(push, "plan.adapt.hold_max_s=0", "held", duration=7.8)
    plan, planned = held.setup.plan, held.adaptation.planned
    i = planned.phase_index(4.9)  # the double support after the right foot lands
    assert planned.phases[i].support == "both" and held.adaptation.inserted_steps == 0
    extra = plan.phases[i].end - planned.phases[i].end
    hold_max = held.setup.scenario.plan.adapt.hold_max
    assert 0.1 - 1e-9 <= extra <= hold_max + 1e-9
    summary = adaptation_summary(held)
    assert summary["double_supports_held"] == 1
    assert summary["held_s"] == pytest.approx(extra, abs=1e-9)
    assert plan.landing(i + 1)[1] > planned.phases[i + 1].land.y + 0.05  # the left foot steps out
    assert _reachable(held)
    assert held.log["support_margin"].min() >= -1e-9


def test_a_candidate_without_a_least_violation_solution_is_passed_over(monkeypatch):
    """The push of the step-first test, with every footstep QP that needs its least-violation
    relaxation made to have none (its QP infeasible as well, as measured at N = 32 after large
    pushes): those candidates are passed over, and with none left the period takes the fixed
    QP's relaxation (feet kept, as with nothing to move), so the run goes on — here to the fall
    that stepping would have avoided — instead of stopping with an MPC failure."""
    from humanoid_rmpc.control import footstep_mpc
    from humanoid_rmpc.control.qp import QpInfeasible

    refused = []

    class NoSolution:
        def solve(self, *problem):
            refused.append(problem[2].shape)
            raise QpInfeasible("no least-violation solution", "infeasible", problem)

    monkeypatch.setattr(footstep_mpc.FootstepMpc, "_backend_relaxed", lambda self, st: NoSolution())
    push = ["disturbance[0].start_s=4.55", "disturbance[0].end_s=4.75", *SATURATED]
    push.append("disturbance[0].force_n=[0.0, 150.0]")
    result = _run("walk_push_stepping", push, duration=7.8)
    assert refused  # candidates were refused
    assert "MPC failed" not in result.stop_reason and result.fell, result.stop_reason
    modes = result.log["mpc_mode"].astype(int)
    pushed = result.log["mpc_time"] >= 4.6
    assert (modes[pushed] == MODES.index("relaxed")).any()
    assert not result.log["mpc_failed"].any()


@pytest.mark.parametrize("angle", [0, 45, 90, 135, 180, 225, 270, 315])
def test_standing_push_is_recovered_with_two_steps_and_the_robot_stands_again(angle):
    """push_recovery_stepping: 200 N for 0.2 s (40 N·s), four times W's force, from standing:
    fixed footsteps diverge (except sideways, where the ankles hold it in the double
    support); with adaptation at most two steps are inserted, and at the end the robot stands
    on both feet with its capture point inside them, at rest."""
    a = np.radians(angle)
    force = [round(float(200.0 * np.cos(a)), 6), round(float(200.0 * np.sin(a)), 6)]
    push = [f"disturbance[0].force_n={force}", *SATURATED]
    adapted = _run("push_recovery_stepping", push)
    assert adapted.completed and adapted.diverged_time is None, adapted.stop_reason
    assert adapted.adaptation.inserted_steps <= 2
    last = adapted.setup.plan.phases[-1]
    assert last.support == "both"
    cp = adapted.log["capture_point"][-1]
    assert last.polygon.signed_distance(cp) > 0.0
    assert np.abs(adapted.log["com_velocity"][-1]).max() < 0.01  # [m/s]
    assert _reachable(adapted)
    fixed = _run("push_recovery_stepping", [*push, "plan.adapt.enabled=false"])
    assert (fixed.diverged_time is None) == (angle in (90, 270))
