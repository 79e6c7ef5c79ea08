"""The swing-foot task of the whole-body QP: feed-forward acceleration + PD on pose and yaw.

Rows J q̈ = a_ff + K_p (p* − p) + K_d (ṗ* − ṗ) − J̇ v for the sole's world-aligned linear and
angular motion (the angular target: K_p log₃(R*(ψ*) Rᵀ) − K_d ω − J̇ v, plus the plan's yaw
acceleration and K_d ψ̇* about z), weighted by √w. The torques are held for a tick while the
target's acceleration keeps changing, so its feed-forward is extrapolated
``WbcConfig.swing_feedforward_lead`` ticks ahead from its last two values (zero-order hold
compensation; without it the sole lags its target by ~0.05 mm at touchdown).
"""

from __future__ import annotations

import numpy as np

from humanoid_rmpc.control.wbc_config import WbcConfig
from humanoid_rmpc.control.wbc_tasks import RobotTerms, rotation_error, yaw_rotation
from humanoid_rmpc.plan.contacts import FootTarget


class SwingTask:
    """The 6 task rows of one sole, written in place into views of the QP's task matrix."""

    def __init__(
        self, side: str, task: np.ndarray, target: np.ndarray, scale: float, config: WbcConfig
    ) -> None:
        self.side = side
        self.task, self.target = task, target  # (6, nv), (6,) views, √weight included
        self.scale = scale  # √weight
        self.config = config
        # last tick's feed-forward (linear acceleration [m/s²], yaw acceleration [rad/s²]), None
        # when the sole was not swinging
        self._last: tuple[list[float], float] | None = None
        self._filled = False

    def stop(self) -> None:
        """The sole is a contact: no swing rows, no feed-forward history."""
        self._last = None
        if self._filled:
            self.task.fill(0.0)
            self.target.fill(0.0)
            self._filled = False

    def fill(self, terms: RobotTerms, foot: FootTarget) -> None:
        """The rows for the plan's target ``foot`` at the state of ``terms``."""
        cfg, scale = self.config, self.scale
        J, velocity, drift = terms.swing_terms(self.side)
        rotation, position = terms.sole_pose(self.side)
        ax, ay, az = foot.acceleration.tolist()
        yaw_acceleration = foot.yaw_acceleration
        last, self._last = self._last, ([ax, ay, az], yaw_acceleration)
        if last is not None:  # zero-order hold compensation (module docstring)
            lead = cfg.swing_feedforward_lead
            lx, ly, lz = last[0]
            ax, ay, az = ax + lead * (ax - lx), ay + lead * (ay - ly), az + lead * (az - lz)
            yaw_acceleration = yaw_acceleration + lead * (yaw_acceleration - last[1])
        np.multiply(J, scale, out=self.task)
        self._filled = True
        kp, kd = cfg.swing_kp, cfg.swing_kd
        tx, ty, tz = foot.position.tolist()
        sx, sy, sz = position.tolist()
        ux, uy, uz = foot.velocity.tolist()
        vx, vy, vz, wx, wy, wz = velocity.tolist()
        dx, dy, dz, ex, ey, ez = drift.tolist()
        rx, ry, rz = rotation_error(rotation, yaw_rotation(foot.yaw)).tolist()
        self.target[:] = (
            scale * (ax + kp * (tx - sx) + kd * (ux - vx) - dx),
            scale * (ay + kp * (ty - sy) + kd * (uy - vy) - dy),
            scale * (az + kp * (tz - sz) + kd * (uz - vz) - dz),
            scale * (kp * rx - (kd * wx + ex)),
            scale * (kp * ry - (kd * wy + ey)),
            scale * (kp * rz - (kd * wz + ez) + yaw_acceleration + kd * foot.yaw_rate),
        )
