"""The per-tick state exchange with MuJoCo, in preallocated buffers.

:class:`StateExchange` does what :class:`~humanoid_rmpc.robot.model.RobotModel`'s conversions do
(``q_from_mj``, ``v_from_mj``, ``ctrl_from_joint_torques``) for the one MuJoCo state the plant
owns, into buffers of its own: the conversions are index maps (a permutation of the coordinates, the
quaternion reordered) plus one rotation per free joint (world → body for its linear velocity), so
they are gathered once into index arrays from the model's own conversions applied to probe
vectors, and each tick is one gather per vector and the free joints' rotations. A test checks
that they agree with the model's conversions to rounding.
"""

from __future__ import annotations

import mujoco
import numpy as np

from humanoid_rmpc.aligned import aligned_zeros
from humanoid_rmpc.robot.model import RobotModel

_FREE = int(mujoco.mjtJoint.mjJNT_FREE)


def _permutation(values: np.ndarray) -> np.ndarray:
    """The integer permutation a conversion applied to ``arange`` produced."""
    index = np.rint(values).astype(np.intp)
    if not np.array_equal(index, values) or len(set(index.tolist())) != len(index):
        raise ValueError("the conversion is not a permutation of the coordinates")
    return index


class StateExchange:
    """MuJoCo ``qpos``/``qvel`` → Pinocchio ``q``/``v`` and joint torques → ``ctrl`` of one
    ``mujoco.MjData``, into buffers owned by this object (:attr:`q`, :attr:`v`)."""

    def __init__(self, robot: RobotModel, mj_data: mujoco.MjData) -> None:
        m = robot.mj_model
        self.data = mj_data
        self.q = aligned_zeros(robot.nq)
        self.v = aligned_zeros(robot.nv)
        # free joints: (MuJoCo qpos address, dof address, Pinocchio v index of the linear part)
        self._free: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        probe_qpos = np.zeros(robot.nq)
        for j in range(m.njnt):
            if int(m.jnt_type[j]) == _FREE:
                probe_qpos[m.jnt_qposadr[j] + 3] = 1.0  # identity quaternion: no rotation
        probe_v = robot.v_from_mj(probe_qpos, np.arange(robot.nv, dtype=float))
        self._q_gather = _permutation(robot.q_from_mj(np.arange(robot.nq, dtype=float)))
        self._v_gather = _permutation(probe_v)
        for j in range(m.njnt):
            if int(m.jnt_type[j]) != _FREE:
                continue
            qadr, dadr = int(m.jnt_qposadr[j]), int(m.jnt_dofadr[j])
            iv = int(np.flatnonzero(self._v_gather == dadr)[0])
            self._free.append(
                (mj_data.qpos[qadr + 3 : qadr + 7], mj_data.qvel[dadr : dadr + 3], iv)
            )
        # ctrl = τ[gather] / gear: the gear from unit torques, the gather from torques 0, 1, …
        self._inverse_gear = robot.ctrl_from_joint_torques(np.ones(robot.nu))  # [1/-]
        self._ctrl_gather = _permutation(
            robot.ctrl_from_joint_torques(np.arange(robot.nu, dtype=float)) / self._inverse_gear
        )
        self._unit_gear = bool(np.all(self._inverse_gear == 1.0))
        # MjData's arrays keep their buffers for its lifetime: views taken once
        self._qpos, self._qvel, self._ctrl = mj_data.qpos, mj_data.qvel, mj_data.ctrl

    def read(self) -> tuple[np.ndarray, np.ndarray]:
        """(q, v) of the MuJoCo state now (views of this object's buffers, overwritten by the next
        call): ``q_from_mj(qpos)``, ``v_from_mj(qpos, qvel)``."""
        v = self.v
        self.q[:] = self._qpos[self._q_gather]  # (fancy indexing beats np.take(out=) here)
        v[:] = self._qvel[self._v_gather]
        for quat, linear, iv in self._free:
            # Rᵀ ṗ with R of the unit quaternion (w, x, y, z), written out (as rotation_from_wxyz)
            w, x, y, z = quat.tolist()
            px, py, pz = linear.tolist()
            r00, r01, r02 = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
            r10, r11, r12 = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
            r20, r21, r22 = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
            v[iv] = r00 * px + r10 * py + r20 * pz
            v[iv + 1] = r01 * px + r11 * py + r21 * pz
            v[iv + 2] = r02 * px + r12 * py + r22 * pz
        return self.q, v

    def write_torques(self, joint_torques: np.ndarray) -> None:
        """``ctrl`` ← ``ctrl_from_joint_torques(joint_torques)`` (actuated-dof order [N·m])."""
        if self._unit_gear:
            self._ctrl[:] = joint_torques[self._ctrl_gather]
        else:
            np.multiply(joint_torques[self._ctrl_gather], self._inverse_gear, out=self._ctrl)
