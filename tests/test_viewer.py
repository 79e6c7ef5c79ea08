"""The live view (``run --view``) without a display: its pacing, its drawing and its bookkeeping
of the viewer's mouse drag as a push, driven through a stand-in for MuJoCo's passive viewer
that does on ``sync()`` what the real one does to the simulation (clear ``xfrc_applied``, then
``mjv_applyPerturbForce`` of the current drag)."""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
import pytest
from test_model_standing import contact_by_contact

from humanoid_rmpc.app.controller import build_setup
from humanoid_rmpc.app.events import run_events
from humanoid_rmpc.app.palette import rgba01
from humanoid_rmpc.app.runner import make_plant, run
from humanoid_rmpc.app.viewer import LiveView, Pacer, perturbation_push
from humanoid_rmpc.errors import HumanoidRmpcError
from humanoid_rmpc.robot.contact import measured_cop
from humanoid_rmpc.robot.loading import load_robot
from humanoid_rmpc.scenario.schema import load_scenario

ROOT = Path(__file__).resolve().parents[1]
DRAG = (0.3, 0.5)  # [s] of simulated time the stand-in's mouse drags the torso
OFFSET = np.array([0.0, 0.03, 0.0])  # [m] mouse point relative to the grabbed point: +y


class FakeClock:
    """Wall time that only moves when slept on, or by ``cost`` [s] per reading after a tick."""

    def __init__(self) -> None:
        self.now, self.slept = 0.0, 0.0

    def clock(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        assert seconds >= 0.0
        self.now += seconds
        self.slept += seconds


class FakeViewer:
    """What the runner sees of ``mujoco.viewer.Handle``; drags ``body`` during DRAG."""

    def __init__(self, model, data, body: int, close_after: int | None = None) -> None:
        self.m, self.d, self.body = model, data, body
        self.user_scn = mujoco.MjvScene(model, maxgeom=200)
        self.pert = mujoco.MjvPerturb()
        self.syncs: list[dict] = []
        self.close_after = close_after

    def is_running(self) -> bool:
        return self.close_after is None or len(self.syncs) < self.close_after

    def lock(self):
        return contextlib.nullcontext()

    def sync(self) -> None:
        m, d, pert = self.m, self.d, self.pert
        dragging = DRAG[0] <= d.time < DRAG[1]
        if dragging and not pert.active:  # grab the body 0.1 m above its frame origin
            pert.select, pert.active = self.body, int(mujoco.mjtPertBit.mjPERT_TRANSLATE)
            pert.localpos[:] = [0.0, 0.0, 0.1]
            pert.localmass, pert.scale = float(m.body_subtreemass[self.body]), 1.0
            grabbed = d.xpos[self.body] + d.xmat[self.body].reshape(3, 3) @ pert.localpos
            pert.refselpos[:] = grabbed + OFFSET
        elif not dragging:
            pert.active = 0
        d.xfrc_applied[:] = 0.0  # Simulate::Sync, passive: clear, then apply the drag
        mujoco.mjv_applyPerturbForce(m, d, pert)
        geoms = [self.user_scn.geoms[i] for i in range(self.user_scn.ngeom)]
        self.syncs.append(
            {
                "time": float(d.time),
                "push": d.xfrc_applied[:, :2].sum(axis=0).copy(),
                "geoms": [(np.array(g.rgba), np.array(g.pos), int(g.type)) for g in geoms],
            }
        )


def test_pacer_holds_simulated_time_to_wall_time():
    fake = FakeClock()
    pacer = Pacer(2.0, clock=fake.clock, sleep=fake.sleep)
    for k in range(1, 201):  # 1 s simulated in 5 ms ticks, each costing 1 ms of wall time
        fake.now += 0.001
        pacer.wait(0.005 * k)
    assert fake.now == pytest.approx(0.001 + (1.0 - 0.005) / 2.0, abs=1e-9)  # 2x real time
    assert pacer.restarts == 0
    slow = FakeClock()
    pacer = Pacer(1.0, clock=slow.clock, sleep=slow.sleep)
    for k in range(1, 201):  # each 5 ms tick costs 10 ms: never sleeps, re-anchors
        slow.now += 0.010
        pacer.wait(0.005 * k)
    assert slow.slept == 0.0 and pacer.restarts >= 3
    with pytest.raises(HumanoidRmpcError, match="--speed"):
        Pacer(0.0)


def test_perturbation_push_is_the_free_joints_translational_force():
    """Σ_b xfrc_applied[b, :2] is the horizontal generalised force on the free joint, i.e. the
    force that accelerates the CoM, wherever the wrenches act; the scheduled push applied at the
    CoM with mj_applyFT gives the same for the same force."""
    robot = load_robot()
    m = robot.mj_model
    d = mujoco.MjData(m)
    d.qpos[:] = robot.stand_qpos
    mujoco.mj_forward(m, d)
    rng = np.random.default_rng(3)
    bodies = rng.choice(np.arange(1, m.nbody), size=4, replace=False)
    d.xfrc_applied[bodies] = rng.uniform(-40.0, 40.0, size=(4, 6))
    qfrc = np.zeros(m.nv)  # what mj_step makes of xfrc_applied: each wrench at its body's CoM
    for b in bodies:
        f, torque = d.xfrc_applied[b, :3], d.xfrc_applied[b, 3:]
        mujoco.mj_applyFT(m, d, f, torque, d.xipos[b], int(b), qfrc)
    push = perturbation_push(d.xfrc_applied)
    np.testing.assert_allclose(qfrc[:2], push, atol=1e-9)  # free joint: world-frame force
    at_com = np.zeros(m.nv)
    root = robot.root_body_id
    force = np.array([*push, 0.0])
    mujoco.mj_applyFT(m, d, force, np.zeros(3), d.subtree_com[root], root, at_com)
    np.testing.assert_allclose(at_com[:2], push, atol=1e-9)


def test_measured_cop_ignores_a_viewer_drag_on_a_foot():
    """The viewer's drag written by mjv_applyPerturbForce on a foot is not a contact force: the
    measured CoP and foot forces equal the contact-by-contact definition while it acts."""
    robot = load_robot()
    m = robot.mj_model
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("stand").id)
    foot = int(m.site_bodyid[robot.sole_site_ids["left"]])
    viewer = FakeViewer(m, d, foot)
    d.time = DRAG[0]
    checked = 0
    for _ in range(50):
        viewer.sync()
        assert np.abs(d.xfrc_applied[foot, :3]).max() > 1.0  # the drag acts on the foot
        mujoco.mj_step(m, d)
        measured, reference = measured_cop(m, d, robot), contact_by_contact(robot, d)
        for side, sums in reference["sums"].items():
            np.testing.assert_allclose(measured.feet[side].force, sums[:3], atol=1e-9)
            if sums[2] > 1.0:
                np.testing.assert_allclose(measured.feet[side].cop, sums[3:] / sums[2], atol=1e-12)
                checked += 1
    assert checked > 50


@pytest.fixture(scope="module")
def dragged():
    """0.8 s of push_recovery_standing with the live view: no scheduled push before 1 s, the
    stand-in viewer drags the torso towards +y from 0.3 to 0.5 s, at 4x real time."""
    scenario = replace(load_scenario(ROOT / "scenarios/push_recovery_standing.toml"), duration=0.8)
    setup = build_setup(scenario)
    plant = make_plant(setup)
    torso = plant.model.body("torso_link").id
    viewer = FakeViewer(plant.model, plant.data, torso)
    clock = FakeClock()
    view = LiveView(viewer, setup, plant.data, Pacer(4.0, clock.clock, clock.sleep))
    result = run(setup, plant=plant, observer=view)
    return result, viewer, view, clock


def test_drag_is_logged_as_the_push_it_applies(dragged):
    result, viewer, _, _ = dragged
    log = result.log
    assert result.completed
    sync_times = np.array([s["time"] for s in viewer.syncs])
    pushes = np.array([s["push"] for s in viewer.syncs])
    # each tick's logged push is the drag the last sync before the tick wrote
    last = np.searchsorted(sync_times - 1e-9, log["time"], side="right") - 1  # d.time drifts
    expected = np.where(last[:, None] >= 0, pushes[np.maximum(last, 0)], 0.0)
    np.testing.assert_allclose(log["push"], expected, atol=1e-12)
    dragging = np.linalg.norm(log["push"], axis=1) > 0
    assert dragging.any()
    t_on = log["time"][dragging]
    tick = 0.005
    sync_gap = np.diff(sync_times).max()  # [s] of simulated time between syncs
    assert DRAG[0] - tick <= t_on[0] <= DRAG[0] + sync_gap + tick
    assert DRAG[1] - tick <= t_on[-1] <= DRAG[1] + sync_gap + tick
    assert np.all(log["push"][dragging, 1] > 0.0)  # towards +y, the drag's direction
    # the robot feels it: to hold the CoM against f the ground reaction moves the CoP by
    # f / (m ω²) towards +y (the LIPM's balance; the drag also turns the body about the CoM,
    # since it pulls the torso, so only the direction and size are checked)
    setup = result.setup
    lipm_shift = log["push"][dragging, 1] / (setup.scenario.robot.mass * setup.omega**2)
    shift = log["cop"][dragging, 1] - log["com"][dragging, 1]
    settled = slice(len(shift) // 4, None)  # after the CoP's first rise
    assert np.all(shift[settled] > 0.5 * lipm_shift[settled])
    assert np.all(shift[settled] < 2.0 * lipm_shift[settled])
    # the events tell it like a scheduled push
    kinds = [(e.kind, e.time) for e in run_events(result)]
    assert ("push_start", t_on[0]) in kinds
    assert any(kind == "push_end" and abs(when - t_on[-1] - tick) < 1e-9 for kind, when in kinds)


def test_momentum_observer_sees_the_drag_as_the_logged_push(dragged):
    """The whole-body QP's external force f̂ (the momentum observer's estimate after each tick)
    holds the drag once: its horizontal part equals the tick's logged push (the drag the plant
    was not handed again), and without a drag it is zero; so the QP compensates the drag as it
    compensates a scheduled push at the CoM, neither missing it nor counting it twice."""
    result, _, _, _ = dragged
    log = result.log
    estimate = log["external_force"][:, :2]  # [N]
    dragging = np.linalg.norm(log["push"], axis=1) > 0
    assert dragging.sum() > 10
    # Newton's law of the whole robot holds to MuJoCo's implicitly damped step (its velocity
    # derivatives enter qacc): measured 0.02 N on a 92 N drag
    error = np.abs(estimate - log["push"]).max()  # [N]
    assert error < 1e-3 * np.abs(log["push"]).max()
    # and zero without a drag, to the same discrepancy: measured 3e-5 N in the tick after the
    # 92 N drag ends (the whole-body QP leaving its recovery weights, the joints' accelerations
    # jump), below 1e-7 N elsewhere
    assert np.abs(estimate[~dragging]).max() < 1e-6 * np.abs(log["push"]).max()


def test_overlay_drawn_at_every_sync(dragged):
    result, viewer, view, _ = dragged
    log = result.log
    cop_rgba = np.array(rgba01("cop"), dtype=np.float32)
    push_rgba = np.array(rgba01("push"), dtype=np.float32)
    support = result.setup.plan.phases[0].polygon.vertices()
    assert len(viewer.syncs) > 10
    for sync in viewer.syncs[1:]:
        # geoms present at a sync were drawn for the tick just simulated (time = that tick's end)
        k = int(np.argmin(np.abs(log["time"] + 0.005 - sync["time"])))
        cops = [pos for rgba, pos, _ in sync["geoms"] if np.allclose(rgba, cop_rgba)]
        assert len(cops) == 1
        np.testing.assert_allclose(cops[0][:2], log["cop"][k], atol=1e-6)  # float32
        arrows = [g for g in sync["geoms"] if g[2] == int(mujoco.mjtGeom.mjGEOM_ARROW)]
        pushing = np.linalg.norm(log["push"][k]) > 0
        assert len(arrows) == int(pushing)
        if pushing:
            assert np.allclose(arrows[0][0], push_rgba)
        # the support polygon's edges: capsule centres at the edge midpoints
        mids = (support + np.roll(support, -1, axis=0)) / 2
        centres = np.array([pos[:2] for rgba, pos, kind in sync["geoms"]
                            if kind == int(mujoco.mjtGeom.mjGEOM_CAPSULE)])  # fmt: skip
        for mid in mids:
            assert np.min(np.linalg.norm(centres - mid, axis=1)) < 1e-6  # float32


def test_run_is_paced_and_synced_at_the_frame_rate(dragged):
    result, viewer, view, clock = dragged
    duration = len(result.log["time"]) * 0.005  # [s]
    assert clock.now == pytest.approx((duration - 0.005) / 4.0, abs=1e-9)
    # a sync once 1/60 s of wall time has passed: at 4x real time a 5 ms tick is 1.25 ms of
    # wall time, so every 14th tick (17.5 ms)
    assert view.syncs == len(viewer.syncs)
    assert abs(len(viewer.syncs) - (1 + clock.now / 0.0175)) <= 1


def test_closing_the_viewer_stops_the_run():
    scenario = replace(load_scenario(ROOT / "scenarios/push_recovery_standing.toml"), duration=0.5)
    setup = build_setup(scenario)
    plant = make_plant(setup)
    clock = FakeClock()
    viewer = FakeViewer(plant.model, plant.data, 1, close_after=5)
    view = LiveView(viewer, setup, plant.data, Pacer(1.0, clock.clock, clock.sleep))
    result = run(setup, plant=plant, observer=view)
    assert not result.completed and "viewer closed" in result.stop_reason
    assert len(result.log["time"]) < 100


def test_view_without_a_display_is_one_line_exit_2(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    summary = tmp_path / "s.json"
    out = subprocess.run(
        [sys.executable, "-m", "humanoid_rmpc.app.cli", "run",
         str(ROOT / "scenarios/push_recovery_standing.toml"), "--view", "--summary", str(summary)],
        capture_output=True, text=True, env=env, cwd=ROOT, timeout=120,
    )  # fmt: skip
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "--view: no display" in lines[0], out.stderr
    assert not summary.exists()
