"""The per-tick state exchange with MuJoCo agrees with the model's conversions."""

from __future__ import annotations

import mujoco
import numpy as np

from humanoid_rmpc.robot.loading import load_robot
from humanoid_rmpc.robot.state import StateExchange


def test_state_exchange_matches_the_model_conversions():
    """q, v read from MuJoCo's qpos, qvel (any base orientation, any velocity) are the model's
    q_from_mj, v_from_mj to rounding, and the ctrl written is ctrl_from_joint_torques."""
    robot = load_robot()
    data = mujoco.MjData(robot.mj_model)
    exchange = StateExchange(robot, data)
    rng = np.random.default_rng(0)
    for _ in range(20):
        qpos = robot.stand_qpos.copy()
        quat = rng.standard_normal(4)
        qpos[3:7] = quat / np.linalg.norm(quat)
        qpos[7:] += 0.1 * rng.standard_normal(robot.nq - 7)
        data.qpos[:] = qpos
        data.qvel[:] = rng.standard_normal(robot.nv)
        q, v = exchange.read()
        np.testing.assert_array_equal(q, robot.q_from_mj(data.qpos))
        np.testing.assert_allclose(v, robot.v_from_mj(data.qpos, data.qvel), rtol=0, atol=1e-15)
        tau = rng.uniform(-50.0, 50.0, robot.nu)  # [N·m]
        exchange.write_torques(tau)
        np.testing.assert_array_equal(data.ctrl, robot.ctrl_from_joint_torques(tau))
        np.testing.assert_allclose(robot.joint_torques_from_ctrl(data.ctrl), tau, atol=1e-12)
