"""The HRP-2-like robot stands 5 s on flat ground under a joint PD hold of its `stand` keyframe.

Measured from MuJoCo contact forces: the CoP stays in the soles' convex hull at every 1 ms step,
the feet carry the robot's weight and, once settled, the CoP sits under the CoM.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from scipy.spatial import ConvexHull

from humanoid_rmpc.robot.contact import ground_height, measured_cop, normal_forces, sole_corners
from humanoid_rmpc.robot.loading import load_robot
from humanoid_rmpc.robot.model import RobotModel

DURATION = 5.0  # [s]
# PD gains per joint, proportional to its torque limit: a joint reaches its limit at a 1/15 rad
# error; the derivative gain gives a 20 ms time constant kd / kp.
KP_PER_TORQUE = 15.0  # [1/rad]
KD_OVER_KP = 0.02  # [s]
# The sole spheres' centres are the sole corners, so on flat ground every contact point lies in
# the soles' rectangles; with the foot tilted by θ a 5 mm sphere's contact point moves out by
# r sin θ, under 0.1 mm for the < 1° tilts seen here. 1 mm is a generous bound on that.
HULL_TOL = 1e-3  # [m]
MAX_SINK = 2e-3  # [m] deepest sole penetration allowed
UPRIGHT_TILT = np.radians(5.0)  # [rad] base z axis from vertical


def stand_pd(robot: RobotModel, data: mujoco.MjData) -> None:
    """This step's controls: joint PD towards the stand keyframe (gains per torque limit)."""
    q = robot.q_from_mj(data.qpos)
    v = robot.v_from_mj(data.qpos, data.qvel)
    kp = KP_PER_TORQUE * robot.torque_limits  # [N m/rad]
    kd = KD_OVER_KP * kp  # [N m s/rad]
    q_ref = robot.stand_q[robot.actuated_q_indices]
    tau = kp * (q_ref - q[robot.actuated_q_indices]) - kd * v[robot.actuated_v_indices]
    data.ctrl[:] = robot.ctrl_from_joint_torques(tau)


def simulate_standing(robot: RobotModel) -> dict[str, np.ndarray]:
    """Hold the stand keyframe with joint PD for DURATION; log what the contacts measure."""
    m = robot.mj_model
    data = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, data, m.key("stand").id)
    mujoco.mj_forward(m, data)
    steps = int(round(DURATION / m.opt.timestep))
    keys = ("com", "cop", "normal", "hull_excess", "tilt", "sink", "other", "sole", "airborne")
    log: dict[str, list] = {k: [] for k in keys}
    for step in range(steps):
        stand_pd(robot, data)
        mujoco.mj_step(m, data)
        contact = measured_cop(m, data, robot)
        if contact.cop is None:  # the keyframe's soles touch at distance 0: the first contacts
            log["airborne"].append(step)  # appear after a few µm of fall
            continue
        log["com"].append(data.subtree_com[0].copy())
        log["cop"].append(contact.cop)
        log["normal"].append(contact.normal_force)
        hull = ConvexHull(
            np.vstack([sole_corners(robot, data, side) for side in ("left", "right")])
        )
        log["hull_excess"].append(
            np.max(hull.equations[:, :2] @ contact.cop + hull.equations[:, 2])
        )
        log["tilt"].append(np.arccos(np.clip(data.xmat[1][8], -1.0, 1.0)))
        log["sink"].append(-min([data.contact[i].dist for i in range(data.ncon)], default=0.0))
        log["other"].append(contact.other_contact)
        log["sole"].append(np.vstack([data.site_xpos[s] for s in robot.sole_site_ids.values()]))
    out = {k: np.array(val) for k, val in log.items()}
    out["steps"] = np.array(steps)
    out["mass"] = np.array(robot.mass)
    out["gravity"] = np.array(-m.opt.gravity[2])
    return out


@pytest.fixture(scope="module")
def standing_run() -> dict[str, np.ndarray]:
    return simulate_standing(load_robot())


def test_base_body_is_the_free_joint_body() -> None:
    robot: RobotModel = load_robot()
    assert robot.mj_model.body(1).name == robot.base_body_name  # data.xmat[1] is the base


def test_com_height_holds_and_base_stays_upright(standing_run: dict[str, np.ndarray]) -> None:
    com = standing_run["com"]
    assert np.all(np.abs(com[:, 2] - 0.80) < 0.01)
    assert np.all(standing_run["tilt"] < UPRIGHT_TILT)
    assert not np.any(standing_run["other"])  # only the soles touch the floor
    slip = np.abs(standing_run["sole"] - standing_run["sole"][0]).max()
    assert slip < 1e-3  # [m] the feet neither slide nor lift


def test_measured_cop_stays_in_the_support_hull(standing_run: dict[str, np.ndarray]) -> None:
    # the CoP exists at every step but the first few (≤ 3 ms of fall onto the floor)
    assert np.all(standing_run["airborne"] < 3)
    assert len(standing_run["cop"]) >= standing_run["steps"] - 3
    assert np.all(standing_run["hull_excess"] <= HULL_TOL)
    assert np.all(standing_run["sink"] < MAX_SINK)


def test_feet_carry_the_weight_and_the_cop_settles_under_the_com(
    standing_run: dict[str, np.ndarray],
) -> None:
    weight = float(standing_run["mass"] * standing_run["gravity"])  # [N]
    last = slice(-100, None)  # the last 0.1 s, once the PD hold has settled
    assert standing_run["normal"][last] == pytest.approx(weight, rel=1e-3)
    # static equilibrium: the ground reaction passes through the CoM, so CoP = CoM (x, y)
    gap = standing_run["cop"][last] - standing_run["com"][last, :2]
    assert np.max(np.abs(gap)) < 1e-3


def contact_by_contact(robot: RobotModel, data: mujoco.MjData) -> dict:
    """The CoP's definition, contact by contact with ``mj_contactForce`` (module doc of
    ``robot.contact``): per-foot world forces and moments about the ground plane, robot side."""
    m, z0 = robot.mj_model, ground_height(robot, data)
    sums = {side: np.zeros(5) for side in ("left", "right")}  # f (3) [N], moments (2) [N m]
    other, wrench = False, np.zeros(6)
    for i in range(data.ncon):
        c = data.contact[i]
        sides = [robot.foot_side_of_geom(g) for g in (c.geom1, c.geom2)]
        on_robot = [g in robot.robot_geom_ids for g in (c.geom1, c.geom2)]
        if on_robot[0] == on_robot[1]:
            continue
        mujoco.mj_contactForce(m, data, i, wrench)
        f = c.frame.reshape(3, 3).T @ wrench[:3] * (-1.0 if on_robot[0] else 1.0)
        side = sides[0] if on_robot[0] else sides[1]
        if side is None:
            other = True
            continue
        x, y, z = c.pos
        sums[side] += [*f, x * f[2] - (z - z0) * f[0], y * f[2] - (z - z0) * f[1]]
    return {"sums": sums, "other": other}


def test_measured_cop_is_the_contact_by_contact_definition() -> None:
    """On 0.4 s of a PD stand pushed at the pelvis and with wrenches applied to a foot (which are
    not contact forces), and with the pelvis put through the floor: per-foot forces, per-foot
    and total CoPs and the fall flag equal the contact-by-contact computation."""
    robot = load_robot()
    m = robot.mj_model
    data = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, data, m.key("stand").id)
    pelvis, left_foot = robot.root_body_id, m.site_bodyid[robot.sole_site_ids["left"]]
    checked = 0
    for step in range(400):
        stand_pd(robot, data)
        data.xfrc_applied[pelvis] = [60.0 * np.sin(step / 40.0), 80.0, 0.0, 0.0, 0.0, 5.0]
        data.xfrc_applied[left_foot] = [5.0, -3.0, 20.0, 1.0, -2.0, 0.5]
        mujoco.mj_step(m, data)
        measured, reference = measured_cop(m, data, robot), contact_by_contact(robot, data)
        total = sum(reference["sums"].values())
        assert measured.normal_force == pytest.approx(total[2], abs=1e-9)
        assert measured.other_contact == reference["other"]
        for side, sums in reference["sums"].items():
            foot = measured.feet[side]
            np.testing.assert_allclose(foot.force, sums[:3], atol=1e-9)
            if sums[2] > 1.0:
                np.testing.assert_allclose(foot.cop, sums[3:] / sums[2], atol=1e-12)
        if total[2] > 1.0:
            np.testing.assert_allclose(measured.cop, total[3:] / total[2], atol=1e-12)
            checked += 1
    assert checked > 390
    feet = [measured_cop(m, data, robot).feet[s].force[2] for s in ("left", "right")]
    assert max(feet) > 1.5 * min(feet)  # the push loaded one foot more than the other
    data.qpos[2] = 0.05  # the pelvis inside the floor: a fall
    mujoco.mj_forward(m, data)
    assert measured_cop(m, data, robot).other_contact and contact_by_contact(robot, data)["other"]


def test_normal_forces_are_the_measured_feet_forces() -> None:
    """The feet's vertical forces alone (the touchdown check of every MuJoCo step) equal the
    contact-by-contact sums on a PD stand rocked from side to side, and defer to the full
    measurement (None) while a wrench is applied to a body."""
    robot = load_robot()
    m = robot.mj_model
    data = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, data, m.key("stand").id)
    for step in range(200):
        stand_pd(robot, data)
        data.qfrc_applied[1] = 80.0 * np.sin(step / 20.0)  # [N] lateral, on the free joint
        mujoco.mj_step(m, data)
        forces = normal_forces(m, data, robot)
        reference = contact_by_contact(robot, data)["sums"]
        np.testing.assert_allclose(forces, [reference[s][2] for s in ("left", "right")], atol=1e-9)
    assert abs(forces[0] - forces[1]) > 10.0  # [N] the feet carry different loads
    data.xfrc_applied[robot.root_body_id] = [10.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    assert normal_forces(m, data, robot) is None
