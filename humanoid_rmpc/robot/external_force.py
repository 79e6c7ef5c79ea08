"""The external force on the robot other than the feet's contacts: a momentum observer.

Newton for the whole robot, m c̈ = Σ f_contact + f_ext + m g, gives the external force as

    f̂_ext = ṗ − Σ f_contact − m g,

with ṗ the rate of the total linear momentum. A robot computes it from its foot force sensors and
its floating-base estimate; here it is read from the MuJoCo step just taken: for a free root joint,
whose translational dofs move every body, the translational rows of the equations of motion are
exactly Newton's law of the whole robot, M q̈ + c = Σ Jᵀ f, so

    f̂_ext = (M q̈ + qfrc_bias)[0:3] − qfrc_constraint[0:3] − qfrc_passive[0:3] − qfrc_actuator[0:3]

(``qfrc_bias`` holds −m g; contacts and joint limits are in ``qfrc_constraint``). The estimate is
that of the step just taken: one MuJoCo step (1 ms) late, noise-free. Only the force is observed:
a push at the CoM has no moment about it.
"""

from __future__ import annotations

import mujoco
import numpy as np


class ExternalForceObserver:
    """f̂_ext [N] (world frame) after each ``mj_step``."""

    def __init__(self, mj_model: mujoco.MjModel, root_dof: int = 0) -> None:
        if int(mj_model.jnt_type[mj_model.dof_jntid[root_dof]]) != int(mujoco.mjtJoint.mjJNT_FREE):
            raise ValueError("the momentum observer needs a free root joint")
        self.model = mj_model
        self._rows = slice(root_dof, root_dof + 3)
        self._inertial = np.zeros(mj_model.nv)
        self.force = np.zeros(3)  # [N] the last estimate
        self._data: mujoco.MjData | None = None
        self._views: tuple[np.ndarray, ...] = ()

    def update(self, mj_data: mujoco.MjData) -> np.ndarray:
        """The external force during the step just taken [N] (a view, valid until the next call)."""
        if mj_data is not self._data:  # an MjData keeps its buffers: its row views, once
            rows = self._rows
            self._data = mj_data
            self._views = (
                mj_data.qacc,
                self._inertial[rows],
                mj_data.qfrc_bias[rows],
                mj_data.qfrc_constraint[rows],
                mj_data.qfrc_passive[rows],
                mj_data.qfrc_actuator[rows],
            )
        qacc, inertial, bias, constraint, passive, actuator = self._views
        mujoco.mj_mulM(self.model, mj_data, self._inertial, qacc)
        # three rows: in floats (the same operations, in the same order, as on the arrays)
        ix, iy, iz = inertial.tolist()
        bx, by, bz = bias.tolist()
        cx, cy, cz = constraint.tolist()
        px, py, pz = passive.tolist()
        ax, ay, az = actuator.tolist()
        f = self.force
        f[0] = ix + bx - cx - px - ax
        f[1] = iy + by - cy - py - ay
        f[2] = iz + bz - cz - pz - az
        return f

    def reset(self) -> None:
        self.force.fill(0.0)
