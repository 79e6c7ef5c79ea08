"""The humanoid plant: standing, CoM shift, single support, pushes and falls in MuJoCo.

The loop closes as in the runner: the tracking law (10) with the dead-beat gain (22),
p = p_ref + K (x − x_ref), here with a LIPM-consistent reference (c_ref smooth,
p_ref = c_ref − c̈_ref / ω²) instead of the MPC's.
"""

from __future__ import annotations

import logging
import re

import mujoco
import numpy as np
import pytest

from humanoid_rmpc.errors import SolverError
from humanoid_rmpc.plan.contacts import ContactTargets, FootTarget, standing_foot
from humanoid_rmpc.plan.swing import LANDING_CREEP, swing_target
from humanoid_rmpc.robot.contact import sole_corners
from humanoid_rmpc.robot.loading import load_robot
from humanoid_rmpc.sim.humanoid_plant import HumanoidPlant
from humanoid_rmpc.sim.plant import TickCommand
from humanoid_rmpc.theory.invariant import deadbeat_gain
from humanoid_rmpc.theory.lipm import GRAVITY, push_to_uncertainty

COM_HEIGHT = 0.80  # [m]
OMEGA = np.sqrt(GRAVITY / COM_HEIGHT)  # [1/s]
TAU = 0.005  # [s]
GAIN = deadbeat_gain(OMEGA, TAU)  # dead-beat K of eq. (22)
SETTLE = 0.5  # [s] initial settling excluded from the standing drift
NOISE_GAP = 5e-3  # [m] a tenth of the paper's W = 0.05 m: a model error 𝒩 the MPC can absorb


@pytest.fixture(scope="module")
def robot():
    return load_robot()


def min_jerk(s: float) -> tuple[float, float, float]:
    """s ↦ (σ, σ', σ'') of the quintic 0 → 1 on [0, 1], flat outside."""
    if s <= 0.0 or s >= 1.0:
        return (0.0 if s <= 0.0 else 1.0), 0.0, 0.0
    return (
        10 * s**3 - 15 * s**4 + 6 * s**5,
        30 * s**2 - 60 * s**3 + 30 * s**4,
        60 * s - 180 * s**2 + 120 * s**3,
    )


def lifted_foot(position, height, profile, duration=0.5, sign=1.0) -> FootTarget:
    """A swing sole ``height`` [m] times the vertical ``profile`` (σ, σ', σ'') above
    ``position``, the profile running over ``duration`` [s] (``sign`` −1: coming down)."""
    s, ds, dds = profile
    return FootTarget(
        position + np.array([0.0, 0.0, height * s]),
        np.array([0.0, 0.0, sign * height * ds / duration]),
        np.array([0.0, 0.0, height * dds / duration**2]),
        0.0,
        0.0,
        0.0,
        False,
        0.0,
    )


def com_reference(t, start, duration, a, b):
    """CoM reference (c, ċ, c̈) moving a → b [m] on [start, start + duration] [s]."""
    s, ds, dds = min_jerk((t - start) / duration)
    return a + (b - a) * s, (b - a) * ds / duration, (b - a) * dds / duration**2


def command(meas, c_ref, cd_ref, cdd_ref, contacts) -> TickCommand:
    p_ref = c_ref - cdd_ref / OMEGA**2
    cop = p_ref + GAIN[0] * (meas.com[:2] - c_ref) + GAIN[1] * (meas.com_velocity[:2] - cd_ref)
    return TickCommand(cop, p_ref, c_ref, cd_ref, COM_HEIGHT, OMEGA, contacts)


def sole_positions(plant) -> dict[str, np.ndarray]:
    return {s: plant.data.site_xpos[plant.robot.sole_site_ids[s]].copy() for s in ("left", "right")}


def inside(point, corners, tol=1e-9) -> bool:
    """point inside the convex hull of corners (counter-clockwise polygon or any point set)."""
    from scipy.spatial import ConvexHull

    hull = ConvexHull(corners)
    return bool(np.all(hull.equations[:, :2] @ point + hull.equations[:, 2] <= tol))


def run(plant, seconds, reference, contacts_at, push_at=lambda t: np.zeros(2)):
    """Close the loop for ``seconds``; return per-tick arrays (time, com, cop, command cop)."""
    meas = plant.measure()
    rows = []
    for _ in range(int(round(seconds / TAU))):
        t = meas.time
        contacts = contacts_at(t)
        cmd = command(meas, *reference(t), contacts)
        meas = plant.step(cmd, push_at(t))
        cop = meas.cop if meas.cop is not None else np.full(2, np.nan)
        rows.append((meas.time, *meas.com, *cop, *cmd.cop, meas.fell))
        if meas.fell:
            break
    log = np.array(rows)
    return {
        "t": log[:, 0],
        "com": log[:, 1:4],
        "cop": log[:, 4:6],
        "cmd": log[:, 6:8],
        "fell": log[:, 8].astype(bool),
    }


# ---- measurement ---------------------------------------------------------------------------


def test_measurement_agrees_with_mujoco(robot):
    """CoM and CoM velocity (Pinocchio, from the converted state) equal MuJoCo's subtree values."""
    plant = HumanoidPlant(robot)
    rng = np.random.default_rng(0)
    qvel = 0.2 * rng.standard_normal(robot.nv)
    meas = plant.reset(robot.stand_qpos, qvel)
    d = plant.data
    mujoco.mj_forward(plant.model, d)
    root = plant.model.body(robot.base_body_name).id
    np.testing.assert_allclose(meas.com, d.subtree_com[root], atol=1e-12)
    mujoco.mj_subtreeVel(plant.model, d)
    np.testing.assert_allclose(meas.com_velocity, d.subtree_linvel[root], atol=1e-12)


def test_push_is_a_pure_force_at_the_com(robot):
    """qfrc_applied of the push does the power f · ṗ_c of a force f at the point of the base that
    coincides with the CoM, for any velocity: total force f, no moment about the CoM."""
    plant = HumanoidPlant(robot)
    d = plant.data
    rng = np.random.default_rng(1)
    plant._push[:] = [12.0, -35.0, 0.0]  # [N]
    plant.apply_push()
    root = plant.model.body(robot.base_body_name).id
    com, base = d.subtree_com[root], d.xpos[root]
    rotation = d.xmat[root].reshape(3, 3)
    for _ in range(5):
        qvel = rng.standard_normal(robot.nv)  # free joint: world linear, body angular
        point_velocity = qvel[:3] + np.cross(rotation @ qvel[3:6], com - base)
        np.testing.assert_allclose(d.qfrc_applied @ qvel, plant._push @ point_velocity)
    np.testing.assert_allclose(plant.measure().com, com, atol=1e-12)


def test_sensors_are_not_evaluated_and_change_nothing(robot):
    """By default the plant simulates with sensor evaluation off (it reads none): the same run
    as with the model's sensors on (a lateral push, 0.3 s) to rounding — two plants in one
    process differ by rounding anyway (numpy's SIMD sums depend on their arrays' alignment; a
    change of the dynamics would show as millimetres) —, sensordata left at zero where the
    sensors fill it; the robot's shared model keeps its sensors."""
    from humanoid_rmpc.sim.humanoid_plant import HumanoidPlantConfig

    assert robot.mj_model.nsensor > 0
    logs, plants = [], []
    for sensors in (False, True):
        plant = HumanoidPlant(robot, HumanoidPlantConfig(sensors=sensors))
        feet = sole_positions(plant)
        centre = 0.5 * (feet["left"][:2] + feet["right"][:2])
        contacts = ContactTargets(standing_foot(feet["left"]), standing_foot(feet["right"]))
        logs.append(
            run(
                plant,
                0.3,
                lambda t, c=centre: (c, np.zeros(2), np.zeros(2)),
                lambda t, c=contacts: c,
                lambda t: np.array([0.0, 30.0]),
            )
        )
        plants.append(plant)
    for key in ("com", "cop", "cmd"):  # [m]
        assert np.abs(logs[0][key] - logs[1][key]).max() < 1e-9
    assert np.abs(plants[0].data.qpos - plants[1].data.qpos).max() < 1e-9
    assert not plants[0].data.sensordata.any() and plants[1].data.sensordata.any()
    assert not robot.mj_model.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_SENSOR)


# ---- closed-loop behaviour -----------------------------------------------------------------


def test_standing_ten_seconds_holds_the_com_within_a_millimetre(robot):
    plant = HumanoidPlant(robot)
    feet = sole_positions(plant)
    centre = 0.5 * (feet["left"][:2] + feet["right"][:2])
    contacts = ContactTargets(standing_foot(feet["left"]), standing_foot(feet["right"]))
    log = run(plant, 10.0, lambda t: (centre, np.zeros(2), np.zeros(2)), lambda t: contacts)
    assert not log["fell"].any() and len(log["t"]) == 2000
    settled = log["t"] >= SETTLE
    com = log["com"][settled]
    drift = np.max(np.abs(com - com[0]), axis=0)
    assert np.all(drift < 1e-3), f"CoM drift {drift} m"
    polygon = np.vstack([sole_corners(robot, plant.data, s) for s in ("left", "right")])
    assert all(inside(p, polygon) for p in log["cop"])  # every tick, settling included
    assert plant.stats.failed_solves == 0


def test_com_shift_measured_cop_follows_the_command(robot):
    """CoM moved 2 cm forward and 4 cm left in 1.5 s: the measured CoP tracks the command."""
    plant = HumanoidPlant(robot)
    feet = sole_positions(plant)
    centre = 0.5 * (feet["left"][:2] + feet["right"][:2])
    target = centre + np.array([0.02, 0.04])
    contacts = ContactTargets(standing_foot(feet["left"]), standing_foot(feet["right"]))
    log = run(plant, 3.0, lambda t: com_reference(t, 0.5, 1.5, centre, target), lambda t: contacts)
    assert not log["fell"].any()
    gap = np.max(np.abs(log["cop"] - log["cmd"]))  # the model error n on the full body
    assert gap < NOISE_GAP, f"measured − commanded CoP up to {gap} m"
    np.testing.assert_allclose(log["com"][-1, :2], target, atol=1e-3)


def test_standing_on_one_foot(robot):
    """CoM over the left sole, right foot unloaded by its weight ramp, lifted 3 cm, held 3 s."""
    plant = HumanoidPlant(robot)
    feet = sole_positions(plant)
    centre = 0.5 * (feet["left"][:2] + feet["right"][:2])
    lift, t_unload, t_lift = 0.03, 1.8, 2.1  # [m], [s], [s]

    def contacts_at(t):
        if t < t_lift:
            weight = float(np.clip(1.0 - (t - t_unload) / (t_lift - t_unload), 0.0, 1.0))
            right = standing_foot(feet["right"], weight=weight)
        else:
            right = lifted_foot(feet["right"], lift, min_jerk((t - t_lift) / 0.5))
        return ContactTargets(standing_foot(feet["left"]), right)

    reference = lambda t: com_reference(t, 0.3, 1.5, centre, feet["left"][:2])  # noqa: E731
    log = run(plant, 5.6, reference, contacts_at)
    assert not log["fell"].any()
    single = log["t"] >= t_lift + 0.5
    left_sole = sole_corners(robot, plant.data, "left")
    assert all(inside(p, left_sole) for p in log["cop"][single])
    right_z = plant.data.site_xpos[robot.sole_site_ids["right"], 2]
    assert abs(right_z - (feet["right"][2] + lift)) < 2e-3
    assert plant.contact.feet["right"].cop is None  # the right foot carries nothing
    assert np.max(np.abs(log["cop"] - log["cmd"])) < NOISE_GAP
    assert plant.stats.failed_solves == 0


def test_lateral_push_shifts_the_cop_by_its_lipm_equivalent(robot):
    """35 N on the CoM for 1 s: the tracking law holds it with the CoP moved by −v = f/(mω²)."""
    plant = HumanoidPlant(robot)
    feet = sole_positions(plant)
    centre = 0.5 * (feet["left"][:2] + feet["right"][:2])
    contacts = ContactTargets(standing_foot(feet["left"]), standing_foot(feet["right"]))
    push = np.array([0.0, 35.0])  # [N]
    log = run(
        plant,
        2.5,
        lambda t: (centre, np.zeros(2), np.zeros(2)),
        lambda t: contacts,
        push_at=lambda t: push if 0.5 <= t < 1.5 else np.zeros(2),
    )
    assert not log["fell"].any()
    during = (log["t"] > 0.7) & (log["t"] < 1.5)
    expected = centre - push_to_uncertainty(push, plant.mass, OMEGA)  # ≈ 4.9 cm to the left
    np.testing.assert_allclose(log["cop"][during], np.tile(expected, (during.sum(), 1)), atol=2e-3)
    np.testing.assert_allclose(log["com"][-1, :2], centre, atol=1e-3)  # back after the push


def test_push_with_a_fixed_cop_command_topples_the_robot(robot):
    """Without the tracking feedback (p held at the centre) the 35 N push makes the CoM diverge
    as the LIPM says, c̈ = ω²(c − p) + f/m, and the fall is detected."""
    plant = HumanoidPlant(robot)
    feet = sole_positions(plant)
    centre = 0.5 * (feet["left"][:2] + feet["right"][:2])
    contacts = ContactTargets(standing_foot(feet["left"]), standing_foot(feet["right"]))
    meas, rows = plant.measure(), []
    while not meas.fell and meas.time < 3.0:
        cmd = TickCommand(centre, centre, centre, np.zeros(2), COM_HEIGHT, OMEGA, contacts)
        push = np.array([0.0, 35.0]) if 0.5 <= meas.time < 1.5 else np.zeros(2)
        meas = plant.step(cmd, push)
        rows.append((meas.time, meas.com[1]))
    t, com_y = np.array(rows).T
    assert meas.fell and 0.5 < meas.time < 3.0
    # while the CoP holds at p, the CoM follows the LIPM: c − p = f/(mω²) (cosh ω(t − t₀) − 1)
    early = (t >= 0.6) & (t <= 1.0)
    lipm = 35.0 / (plant.mass * OMEGA**2) * (np.cosh(OMEGA * (t[early] - 0.5)) - 1.0)
    np.testing.assert_allclose(com_y[early] - centre[1], lipm, atol=3e-3)


def test_large_push_is_detected_as_a_fall(robot):
    plant = HumanoidPlant(robot)
    feet = sole_positions(plant)
    centre = 0.5 * (feet["left"][:2] + feet["right"][:2])
    contacts = ContactTargets(standing_foot(feet["left"]), standing_foot(feet["right"]))
    log = run(
        plant,
        3.0,
        lambda t: (centre, np.zeros(2), np.zeros(2)),
        lambda t: contacts,
        push_at=lambda t: np.array([0.0, 400.0]) if 0.2 <= t < 0.7 else np.zeros(2),
    )
    assert log["fell"][-1] and not log["fell"][log["t"] < 0.2].any()
    assert plant.measure().fell


def test_a_blow_up_stops_the_tick_at_its_mujoco_step_with_no_resolve(robot):
    """A 10⁷ N lateral push on the standing robot: inside a pushed tick MuJoCo flags a bad qacc
    and resets the state. The tick stops at that MuJoCo step (its time lies inside the tick, on
    the 1 ms grid), the measurement carries the failure, and neither the observer nor a QP
    re-solve reads the reset state (the re-solve count does not move in that tick)."""
    plant = HumanoidPlant(robot)
    feet = sole_positions(plant)
    centre = 0.5 * (feet["left"][:2] + feet["right"][:2])
    contacts = ContactTargets(standing_foot(feet["left"]), standing_foot(feet["right"]))
    stand = TickCommand(centre, centre, centre, np.zeros(2), COM_HEIGHT, OMEGA, contacts)
    for _ in range(10):
        meas = plant.step(stand, np.zeros(2))
    for _ in range(5):
        start, resolves = meas.time, plant.stats.resolves
        meas = plant.step(stand, np.array([0.0, 1e7]))
        if meas.failure is not None:
            break
    assert meas.failure is not None, "no blow-up"
    assert meas.failure.startswith("simulation blew up at t = ") and "bad qacc" in meas.failure
    when = float(re.search(r"t = ([\d.]+) s", meas.failure).group(1))
    dt = plant.dt
    assert start < when <= start + TAU + 1e-9  # inside the tick...
    assert abs(when / dt - round(when / dt)) < 1e-6  # ...at a MuJoCo step
    assert plant.stats.resolves == resolves  # nothing solved again from the reset state
    assert plant.data.time < start  # MuJoCo did reset it
    assert meas.time == pytest.approx(start)  # the last measurement of the model's state


def test_failed_qps_are_counted_and_logged_and_torques_held(robot, caplog, monkeypatch):
    """A QP that raises: counted, logged with its status, the previous torques held."""
    plant = HumanoidPlant(robot)
    feet = sole_positions(plant)
    contacts = ContactTargets(standing_foot(feet["left"]), standing_foot(feet["right"]))
    stand = command(plant.measure(), np.zeros(2), np.zeros(2), np.zeros(2), contacts)
    plant.step(stand, np.zeros(2))
    ctrl_before = plant.data.ctrl.copy()

    def failing(*args):
        raise SolverError("whole-body QP not solved", status="PROXQP_PRIMAL_INFEASIBLE")

    monkeypatch.setattr(plant.wbc, "compute", failing)
    with caplog.at_level(logging.WARNING, logger="humanoid_rmpc.sim.humanoid_plant"):
        plant.step(stand, np.zeros(2))
    assert plant.stats.failed_solves == 1 and plant.stats.ticks == 2
    assert "PROXQP_PRIMAL_INFEASIBLE" in plant.stats.last_failure
    assert "holding the previous torques" in caplog.text
    np.testing.assert_array_equal(plant.data.ctrl, ctrl_before)


def test_a_landing_sole_is_held_on_the_floor_before_its_touchdown(robot):
    """On the left foot, the right sole lifted 2 cm and set down again along the plan's swing
    profile (:mod:`humanoid_rmpc.plan.swing`), whose target creeps onto the floor at
    LANDING_SPEED: the sole meets the floor before t_down, the QP holds it there with a tiny
    load share, and at t_down it becomes a full contact and the CoM moves back between the feet.
    The measured CoP follows the command at every tick, touchdown included."""
    plant = HumanoidPlant(robot)
    feet = sole_positions(plant)
    centre = 0.5 * (feet["left"][:2] + feet["right"][:2])
    lift, t_unload, t_lift, t_down = 0.02, 1.8, 2.1, 3.3  # [m], [s], [s], [s]
    pose = (feet["right"][0], feet["right"][1], 0.0)

    def contacts_at(t):
        if t < t_lift or t >= t_down - 1e-9:
            weight = float(np.clip(1.0 - (t - t_unload) / (t_lift - t_unload), 0.0, 1.0))
            right = standing_foot(feet["right"], weight=1.0 if t >= t_down - 1e-9 else weight)
        else:
            right = swing_target(pose, pose, t_down - t_lift, t - t_lift, lift)
        return ContactTargets(standing_foot(feet["left"]), right)

    def reference(t):
        if t < t_down:
            return com_reference(t, 0.3, 1.5, centre, feet["left"][:2])
        return com_reference(t, t_down + 0.2, 1.0, feet["left"][:2], centre)

    meas, rows = plant.measure(), []
    while meas.time < 5.0 and not meas.fell:
        t = meas.time
        cmd = command(meas, *reference(t), contacts_at(t))
        held = plant.stats.held_touchdowns
        meas = plant.step(cmd, np.zeros(2))
        right = plant.contact.feet["right"].force[2]
        rows.append((t, right, plant.stats.held_touchdowns > held, *(meas.cop - cmd.cop)))
    t, right, held, *gap = np.array(rows).T
    assert not meas.fell and plant.stats.failed_solves == 0
    approach = (t > t_down - 0.03) & (t < t_down - 1e-6)  # the last 30 ms of the descent
    assert held[approach].any() and not held[t < t_down - LANDING_CREEP].any()
    assert held[approach][-1]  # on the floor, held, when the planned touchdown comes
    assert right[(t > t_lift + 0.1) & (t < t_down - 0.05)].max() == 0.0  # no scuffing
    assert np.max(right[approach]) < 5.0  # [N] the touch itself and the hold: no slam
    assert np.max(np.abs(gap)) < NOISE_GAP
    np.testing.assert_allclose(meas.com[:2], centre, atol=2e-3)  # back between the feet
