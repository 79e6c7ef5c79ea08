"""Footstep adaptation on the full body: nothing changes within W, and a recovery step the
whole-body QP follows (the swing retargeted and retimed in flight, the sole landing where the
adapted plan put it)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from humanoid_rmpc import api
from humanoid_rmpc.app.summary import COP_TOLERANCE
from humanoid_rmpc.robot.loading import load_robot


def test_within_w_the_adapted_full_body_run_is_the_fixed_run():
    """walk_forward's first 3 s (the first step, random pushes in W): the fixed RCL QP is
    feasible every period, so the adapted run is the fixed one, tick for tick. To round-off:
    two full-body runs in one process differ by up to ~1e-15 m from the first tick on (the
    summation order of vectorised reductions follows the arrays' memory alignment), and any
    different decision of the controller would show as millimetres."""
    fixed = api.simulate(api.load("walk_forward", duration=3.0))
    adapted = api.simulate(api.load("walk_forward", ["plan.adapt.enabled=true"], duration=3.0))
    assert fixed.exit_code == adapted.exit_code == 0
    assert not adapted.log["mpc_mode"].any() and not adapted.result.adaptation.events
    for key in ("com", "com_velocity", "cop", "reference", "qpos"):
        np.testing.assert_allclose(adapted.log[key], fixed.log[key], rtol=0, atol=1e-9, err_msg=key)


def _soles(log) -> dict[str, np.ndarray]:
    """Measured sole centres (ticks, 3) [m] from the logged MuJoCo configurations."""
    robot = load_robot()
    data = mujoco.MjData(robot.mj_model)
    out = {side: [] for side in ("left", "right")}
    for q in log["qpos"]:
        data.qpos[:] = q
        mujoco.mj_kinematics(robot.mj_model, data)
        for side in out:
            out[side].append(data.site_xpos[robot.sole_site_ids[side]].copy())
    return {side: np.array(v) for side, v in out.items()}


def _saved(name: str, losing: list[list[str]], duration: float = 6.0, overrides=()):
    """The first ``duration`` s of ``name``: it falls with each of the ``losing`` override lists,
    and as shipped (with ``overrides``) walks on with exit code 0, the measured CoP in the
    support polygon at every tick; returns that run."""
    for lost in losing:
        assert api.simulate(api.load(name, [*overrides, *lost], duration=duration)).summary["fell"]
    run = api.simulate(api.load(name, list(overrides), duration=duration))
    assert run.exit_code == 0, run.summary["stop_reason"]
    assert run.summary["cop_min_margin_m"] >= -COP_TOLERANCE["humanoid"]
    return run


def test_full_body_recovery_step_beyond_w():
    """walk_push_stepping: 150 N for 0.2 s (30 N·s) to the right while the right foot swings.
    With fixed footsteps the robot falls; with adaptation the right foot's touchdown comes
    sooner and farther out, the whole-body QP follows the re-planned swing, the sole lands
    where the adapted plan says, and the walk goes on with the measured CoP in the support
    polygon at every tick. The angular momentum recovers only in the adapted periods
    (``adapted``), so that the step is what saves it; with the default (``tube``, recovering
    from the tick after the push starts) the robot walks on too, but the right sole meets the
    floor ~0.1 s before its retimed touchdown (the CoP then outside the planned single support,
    inside the soles on the ground: exit code 1)."""
    adapted = ["plant.momentum_recovery=adapted"]
    run = _saved("walk_push_stepping", [["plan.adapt.enabled=false"]], overrides=adapted)
    tube = api.simulate(api.load("walk_push_stepping", duration=6.0))
    assert tube.summary["stop_reason"] == "completed" and not tube.summary["fell"]
    assert tube.summary["adaptation"]["max_landing_shift_m"] > 0.05
    adaptation = run.summary["adaptation"]
    assert adaptation["steps_decided"] >= 1 and adaptation["max_landing_shift_m"] > 0.05
    plan = run.result.setup.plan
    phase = plan.phases[3]  # the right swing in flight during the push
    planned = run.result.adaptation.planned.phases[3]
    assert phase.land.y < planned.land.y - 0.05
    soles = _soles(run.log)
    t = run.log["time"]
    landed = np.searchsorted(t, phase.end + 0.05)
    np.testing.assert_allclose(soles["right"][landed, :2], [phase.land.x, phase.land.y], atol=5e-3)
    swing = (t >= phase.start) & (t < phase.end)
    targets = np.array([plan.contact_targets(ti).right.position for ti in t[swing]])
    error = np.linalg.norm(soles["right"][swing] - targets, axis=1)
    assert error.max() < 0.02  # [m] the sole follows its retargeted path


def test_full_body_sustained_lateral_push_survived_with_the_force_predicted():
    """walk_push_stepping pushed to the right with 80 N for 1 s (80 N·s, 1.6 f_max) from
    t = 3.895 s, as the sustained-push campaign does (docs/campaigns/). Adaptation alone falls:
    the MPC plans for v ∈ W around zero while the capture point runs out under the push. With
    the momentum observer's estimate predicted beyond W (``mpc.force_prediction``) the robot
    walks on, its measured CoP in the support polygon at every tick."""
    push = ["disturbance[0].start_s=3.895", "disturbance[0].end_s=4.895"]
    push.append("disturbance[0].force_n=[0.0, -80.0]")
    alone = api.simulate(api.load("walk_push_stepping", push, duration=7.9))
    assert alone.summary["fell"]
    predicted = api.simulate(
        api.load("walk_push_stepping", [*push, "mpc.force_prediction=beyond_w"], duration=7.9)
    )
    assert predicted.exit_code == 0, predicted.summary["stop_reason"]
    assert predicted.summary["cop_min_margin_m"] >= -COP_TOLERANCE["humanoid"]
    offsets = np.asarray(predicted.log["mpc_force_offset"])
    assert offsets[:, 1].max() > 0.05  # v̂_b: the 80 N less W, along +y


def test_full_body_within_w_the_predicted_force_changes_nothing():
    """walk_forward's first 3 s (random pushes inside W): the momentum observer's estimate never
    leaves W (it is Newton's law on the free flyer, exact), nothing is predicted, and the run is
    the run without prediction, to the round-off two full-body runs differ by (see above)."""
    plain = api.simulate(api.load("walk_forward", duration=3.0))
    predicted = api.simulate(
        api.load("walk_forward", ["mpc.force_prediction=beyond_w"], duration=3.0)
    )
    assert np.abs(plain.log["push"]).max() > 25.0
    assert not np.asarray(predicted.log["mpc_force_offset"]).any()
    for key in ("com", "cop", "qpos"):
        np.testing.assert_allclose(
            predicted.log[key], plain.log[key], rtol=0, atol=1e-9, err_msg=key
        )


def test_full_body_double_support_held_after_a_push_towards_the_next_stance_foot():
    """walk_push_hold: 150 N for 0.2 s to the right from t = 2.7 s, as the right foot comes down
    (its landing frozen) at the end of the left single support (one of the campaign's pushes,
    docs/campaigns/): the push carries the capture point towards the right foot, the next stance
    foot, beyond which the left foot cannot land (no crossing). With fixed footsteps, and with
    adaptation but no double support held (``hold_max_s = 0``), the robot falls; held, both soles
    stay down while the CoP between them brings the capture point back, the walk goes on and the
    measured CoP stays in the support polygon at every tick."""
    held = _saved("walk_push_hold", [["plan.adapt.enabled=false"], ["plan.adapt.hold_max_s=0"]])
    adaptation = held.summary["adaptation"]
    assert adaptation["double_supports_held"] >= 1 and adaptation["inserted_steps"] == 0
    plan, planned = held.result.setup.plan, held.result.adaptation.planned
    i = planned.phase_index(2.85)  # the double support after the right foot lands
    assert planned.phases[i].support == plan.phases[i].support == "both"
    hold_max = held.scenario.plan.adapt.hold_max
    assert planned.phases[i].end + 0.1 - 1e-9 <= plan.phases[i].end
    assert plan.phases[i].end <= planned.phases[i].end + hold_max + 1e-9


@pytest.mark.parametrize(
    "overrides",
    [["plant.momentum_recovery=push"], ["plant.momentum_recovery=tube", "plan.adapt.enabled=true"]],
    ids=["push", "tube"],
)
def test_full_body_within_w_momentum_recovery_changes_nothing(overrides):
    """walk_forward's first 3 s (random pushes in W): the force estimate never lies beyond W,
    the tracking error never leaves the tube and no period leaves the planned footsteps, so the
    whole-body QP never recovers and the run is the run without momentum recovery, to the
    round-off two full-body runs differ by (with the earliest recoveries: on the force estimate,
    ``push``, and on the tube's gauge with footstep adaptation on, ``tube``)."""
    on = api.simulate(api.load("walk_forward", overrides, duration=3.0))
    off = api.simulate(api.load("walk_forward", ["plant.momentum_recovery=off"], duration=3.0))
    assert np.abs(on.log["push"]).max() > 25.0
    assert on.log["tube_gauge"].max() > 0.9  # the pushes take the error to the tube's edge
    assert not on.log["wbc_recovering"].any() and on.summary["wbc_recovery_s"] == 0.0
    for key in ("com", "cop", "qpos"):
        np.testing.assert_allclose(on.log[key], off.log[key], rtol=0, atol=1e-9, err_msg=key)


def test_full_body_angular_momentum_takes_a_push_no_stepping_survives():
    """walk_push_momentum: 150 N for 0.2 s to the left early in the left single support, a push
    no stepping of the LIPM survives (tests/test_push_viability.py has the bound). Fixed
    footsteps fall, and so does adaptation with the whole-body QP's momentum recovery off, or
    on only from the first period whose planned footsteps are infeasible (``adapted``); with
    the recovery from the tick the force estimate leaves W (the file's ``push``) the robot walks
    on, the measured CoP in the support polygon at every tick, and the QP is back on its
    nominal weights within 1 s of the push's end. So it does with the recovery from the tick the
    tracking error leaves the tube (``tube``, the default), recovering through the push."""
    run = _saved(
        "walk_push_momentum",
        [
            ["plan.adapt.enabled=false"],
            ["plant.momentum_recovery=off"],
            ["plant.momentum_recovery=adapted"],
        ],
    )
    tube = api.simulate(
        api.load("walk_push_momentum", ["plant.momentum_recovery=tube"], duration=6.0)
    )
    assert tube.exit_code == 0, tube.summary["stop_reason"]
    assert tube.summary["cop_min_margin_m"] >= -COP_TOLERANCE["humanoid"]
    start = tube.scenario.disturbances[0].start
    t, on = tube.log["time"], tube.log["wbc_recovering"] > 0
    assert not on[t < start].any() and on[(t > start + 0.006) & (t < start + 0.2)].all()
    t, recovering = run.log["time"], run.log["wbc_recovering"] > 0
    start = run.scenario.disturbances[0].start
    assert not recovering[t < start].any()
    assert recovering[(t > start + 0.006) & (t < start + 0.2)].all()
    assert not recovering[t > start + 1.2].any()
    tau = run.scenario.timing.tau
    assert run.summary["wbc_recovery_s"] == pytest.approx(recovering.sum() * tau)
    assert run.summary["wbc_recovery_s"] >= 0.2 - tau  # the push's 0.2 s, less the tick's lag


def test_full_body_standing_200_n_backwards_recovered_on_both_soles():
    """push_recovery_stepping with its 200 N, 0.2 s push turned backwards (the standing
    campaign's 180° run). The tracking law then asks for a CoP 0.5–1.2 m behind the heels.
    Without momentum recovery (``adapted``: no period leaves the planned footsteps here) the QP
    presses the soles down to get the friction, the CoM rises and the soles unload to bring it
    back: at some tick neither sole is loaded (no CoP). With the default (``tube``) the QP
    recovers on both soles while the tracking error is outside the tube: the trunk takes the
    angular momentum instead (the CoM, measured: never above its standing height, 2 cm below
    at most, against 6.5 cm above without), and the
    measured CoP is in the support polygon at every tick, with no step taken."""
    push = [
        "disturbance[0].start_s=1.0",
        "disturbance[0].end_s=1.2",
        "disturbance[0].force_n=[-200.0, 0.0]",
    ]
    lost = api.simulate(
        api.load("push_recovery_stepping", [*push, "plant.momentum_recovery=adapted"], duration=2.0)
    )
    assert not lost.summary["fell"] and not lost.summary["cop_inside"]
    assert (lost.log["sole_normal_force"].sum(axis=1) < 1.0).any()  # a tick with no sole loaded
    run = api.simulate(api.load("push_recovery_stepping", push, duration=2.0))
    assert run.exit_code == 0, run.summary["stop_reason"]
    assert run.summary["cop_min_margin_m"] >= -COP_TOLERANCE["humanoid"]
    assert run.result.adaptation.inserted_steps == 0
    t, on = run.log["time"], run.log["wbc_recovering"] > 0
    assert not on[t < 1.0].any() and on[(t > 1.0) & (t < 1.3)].any()
    assert not on[t > 1.6].any()  # back to the nominal QP once the error is in the tube
