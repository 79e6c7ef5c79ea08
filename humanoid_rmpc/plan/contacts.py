"""What the plan tells the whole-body controller about each foot at one control tick."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SIDES = ("left", "right")


@dataclass(frozen=True)
class FootTarget:
    """Desired motion of one sole centre (the `*_sole` site) in the world frame.

    For a stance foot, velocity and acceleration are zero and the pose is where the sole lies.
    """

    position: np.ndarray  # (3,) sole centre [m]
    velocity: np.ndarray  # (3,) [m/s]
    acceleration: np.ndarray  # (3,) [m/s^2]
    yaw: float  # [rad] about world z
    yaw_rate: float  # [rad/s]
    yaw_acceleration: float  # [rad/s^2]
    in_contact: bool  # the foot is a support foot (a contact in the whole-body QP)
    weight: float  # [-] in [0, 1]: share of the vertical load this foot may carry (force ramps)
    min_force: float = 0.0  # [N] a contact must carry at least this (a sole held on the floor)


@dataclass(frozen=True)
class ContactTargets:
    """Both feet at one tick; ``support`` lists the sides in contact."""

    left: FootTarget
    right: FootTarget

    def foot(self, side: str) -> FootTarget:
        return self.left if side == "left" else self.right

    @property
    def support(self) -> tuple[str, ...]:
        return tuple(s for s in SIDES if self.foot(s).in_contact)


def standing_foot(
    position: np.ndarray, yaw: float = 0.0, weight: float = 1.0, min_force: float = 0.0
) -> FootTarget:
    """A stance foot at rest at ``position`` [m] with heading ``yaw`` [rad]."""
    zero = np.zeros(3)
    return FootTarget(
        position=np.asarray(position, dtype=float).copy(),
        velocity=zero,
        acceleration=zero,
        yaw=float(yaw),
        yaw_rate=0.0,
        yaw_acceleration=0.0,
        in_contact=True,
        weight=float(weight),
        min_force=float(min_force),
    )
