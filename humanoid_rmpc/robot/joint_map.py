"""Joints of one robot in MuJoCo and Pinocchio, and every conversion of state vectors between them.

Conventions held here and nowhere else in the package:

- Configuration. MuJoCo ``qpos`` and Pinocchio ``q`` both start a free joint with the base position
  [m] in the world frame, then its unit quaternion: (w, x, y, z) in MuJoCo, (x, y, z, w) in
  Pinocchio. Ball joints differ the same way. Hinge and slide coordinates are matched by joint name.
- Velocity. A MuJoCo free joint has ``qvel = [ṗ (world frame), ω (body frame)]``; Pinocchio's
  free flyer has ``v = [Rᵀ ṗ, ω]`` (both in the body frame). Other dofs are matched by joint name.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin

from humanoid_rmpc.errors import ModelError

FREE, BALL = int(mujoco.mjtJoint.mjJNT_FREE), int(mujoco.mjtJoint.mjJNT_BALL)
SLIDE, HINGE = int(mujoco.mjtJoint.mjJNT_SLIDE), int(mujoco.mjtJoint.mjJNT_HINGE)


def rotation_from_wxyz(quat: np.ndarray) -> np.ndarray:
    """Rotation matrix (3×3) of a unit quaternion in MuJoCo's (w, x, y, z) order."""
    w, x, y, z = quat
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


class JointMap:
    """Index maps between the joints of a MuJoCo model and a Pinocchio model of one robot, matched
    by name, and the conversions of configurations, velocities, accelerations and forces."""

    def __init__(self, mj_model: mujoco.MjModel, pin_model: pin.Model) -> None:
        self.mj_model = mj_model
        self.pin_model = pin_model
        self.nq = int(pin_model.nq)
        self.nv = int(pin_model.nv)
        if mj_model.nq != self.nq or mj_model.nv != self.nv:
            raise ModelError(
                f"MuJoCo has nq={mj_model.nq}, nv={mj_model.nv} but Pinocchio has "
                f"nq={self.nq}, nv={self.nv}: the scene adds joints the robot file lacks"
            )
        self._map_joints()

    def _map_joints(self) -> None:
        m, p = self.mj_model, self.pin_model
        q_pin, q_mj, v_pin, v_mj = [], [], [], []
        self._free: list[tuple[int, int, int, int]] = []  # (pin idx_q, pin idx_v, qadr, dofadr)
        self._ball: list[tuple[int, int, int, int]] = []
        self._pin_v_of_mj_joint: dict[int, int] = {}
        for j in range(1, p.njoints):
            name = p.names[j]
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
            if jid < 0:
                raise ModelError(f"Pinocchio joint {name!r} has no MuJoCo joint of that name")
            jtype, qadr, dadr = (
                int(m.jnt_type[jid]),
                int(m.jnt_qposadr[jid]),
                int(m.jnt_dofadr[jid]),
            )
            iq, iv = int(p.idx_qs[j]), int(p.idx_vs[j])
            expected = {FREE: (7, 6), BALL: (4, 3), SLIDE: (1, 1), HINGE: (1, 1)}[jtype]
            if (p.nqs[j], p.nvs[j]) != expected:
                raise ModelError(
                    f"joint {name!r}: Pinocchio has nq={p.nqs[j]}, nv={p.nvs[j]}, "
                    f"expected {expected} for MuJoCo joint type {jtype}"
                )
            self._pin_v_of_mj_joint[jid] = iv
            if jtype == FREE:
                self._free.append((iq, iv, qadr, dadr))
            elif jtype == BALL:
                self._ball.append((iq, iv, qadr, dadr))
            else:
                q_pin.append(iq)
                q_mj.append(qadr)
                v_pin.append(iv)
                v_mj.append(dadr)
        self._q_pin, self._q_mj = np.array(q_pin, dtype=int), np.array(q_mj, dtype=int)
        self._v_pin, self._v_mj = np.array(v_pin, dtype=int), np.array(v_mj, dtype=int)
        self.base_body_name: str | None = None
        if self._free:
            free_jid = int(np.flatnonzero(m.jnt_type == FREE)[0])
            self.base_body_name = mujoco.mj_id2name(
                m, mujoco.mjtObj.mjOBJ_BODY, int(m.jnt_bodyid[free_jid])
            )
        # viscous joint damping [N m s/rad] per Pinocchio dof (MuJoCo integrates it implicitly)
        self.dof_damping = self.qvel_to_v_order(np.asarray(m.dof_damping, dtype=float))

    def qvel_to_v_order(self, per_dof: np.ndarray) -> np.ndarray:
        """Reorder a per-dof quantity (not a velocity) from MuJoCo dof order to Pinocchio order."""
        out = np.zeros(self.nv)
        out[self._v_pin] = per_dof[self._v_mj]
        for joints, n in ((self._free, 6), (self._ball, 3)):
            for _, iv, _, dadr in joints:
                out[iv : iv + n] = per_dof[dadr : dadr + n]
        return out

    def q_from_mj(self, qpos: np.ndarray) -> np.ndarray:
        """Pinocchio configuration q (nq,) of a MuJoCo qpos (nq,)."""
        qpos = np.asarray(qpos, dtype=float)
        q = np.empty(self.nq)
        q[self._q_pin] = qpos[self._q_mj]
        for iq, _, qadr, _ in self._free:
            q[iq : iq + 3] = qpos[qadr : qadr + 3]
            q[iq + 3 : iq + 6] = qpos[qadr + 4 : qadr + 7]
            q[iq + 6] = qpos[qadr + 3]
        for iq, _, qadr, _ in self._ball:
            q[iq : iq + 3] = qpos[qadr + 1 : qadr + 4]
            q[iq + 3] = qpos[qadr]
        return q

    def q_to_mj(self, q: np.ndarray) -> np.ndarray:
        """MuJoCo qpos (nq,) of a Pinocchio configuration q (nq,)."""
        q = np.asarray(q, dtype=float)
        qpos = np.empty(self.nq)
        qpos[self._q_mj] = q[self._q_pin]
        for iq, _, qadr, _ in self._free:
            qpos[qadr : qadr + 3] = q[iq : iq + 3]
            qpos[qadr + 3] = q[iq + 6]
            qpos[qadr + 4 : qadr + 7] = q[iq + 3 : iq + 6]
        for iq, _, qadr, _ in self._ball:
            qpos[qadr] = q[iq + 3]
            qpos[qadr + 1 : qadr + 4] = q[iq : iq + 3]
        return qpos

    def v_from_mj(self, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        """Pinocchio velocity v (nv,) of a MuJoCo state (free-joint linear part: world → body)."""
        qpos, qvel = np.asarray(qpos, dtype=float), np.asarray(qvel, dtype=float)
        v = np.empty(self.nv)
        v[self._v_pin] = qvel[self._v_mj]
        for _, iv, qadr, dadr in self._free:
            rot = rotation_from_wxyz(qpos[qadr + 3 : qadr + 7])
            v[iv : iv + 3] = rot.T @ qvel[dadr : dadr + 3]
            v[iv + 3 : iv + 6] = qvel[dadr + 3 : dadr + 6]
        for _, iv, _, dadr in self._ball:
            v[iv : iv + 3] = qvel[dadr : dadr + 3]
        return v

    def v_to_mj(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """MuJoCo qvel (nv,) of a Pinocchio state (free-joint linear part: body → world)."""
        q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
        qvel = np.empty(self.nv)
        qvel[self._v_mj] = v[self._v_pin]
        for iq, iv, _, dadr in self._free:
            quat_wxyz = np.array([q[iq + 6], q[iq + 3], q[iq + 4], q[iq + 5]])
            qvel[dadr : dadr + 3] = rotation_from_wxyz(quat_wxyz) @ v[iv : iv + 3]
            qvel[dadr + 3 : dadr + 6] = v[iv + 3 : iv + 6]
        for _, iv, _, dadr in self._ball:
            qvel[dadr : dadr + 3] = v[iv : iv + 3]
        return qvel

    def force_from_mj(self, qpos: np.ndarray, qfrc: np.ndarray) -> np.ndarray:
        """Pinocchio generalized force (nv,) of a MuJoCo one (e.g. ``qfrc_actuator``).

        Power is invariant, qfrcᵀ qvel = τᵀ v with qvel = T v, so τ = Tᵀ qfrc; T is a rotation on
        the base linear block and a permutation elsewhere, so Tᵀ = T⁻¹: the velocity map applies.
        """
        return self.v_from_mj(qpos, qfrc)

    def a_to_mj(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """MuJoCo qacc (nv,) of a Pinocchio acceleration a = v̇ at the state (q, v).

        The free-joint frame change depends on q, so qacc ≠ T a: the base linear part is
        p̈ = R (v̇_lin + ω × v_lin) with v_lin, ω in the body frame.
        """
        q, v, a = (np.asarray(x, dtype=float) for x in (q, v, a))
        qacc = self.v_to_mj(q, a)
        for iq, iv, _, dadr in self._free:
            quat_wxyz = np.array([q[iq + 6], q[iq + 3], q[iq + 4], q[iq + 5]])
            rot = rotation_from_wxyz(quat_wxyz)
            qacc[dadr : dadr + 3] += rot @ np.cross(v[iv + 3 : iv + 6], v[iv : iv + 3])
        return qacc

    def a_from_mj(self, qpos: np.ndarray, qvel: np.ndarray, qacc: np.ndarray) -> np.ndarray:
        """Pinocchio acceleration v̇ (nv,) of a MuJoCo qacc at the state (qpos, qvel)."""
        a = self.v_from_mj(qpos, qacc)
        v = self.v_from_mj(qpos, qvel)
        for _, iv, _, _ in self._free:
            a[iv : iv + 3] -= np.cross(v[iv + 3 : iv + 6], v[iv : iv + 3])
        return a
