"""Where a swing foot can land: the reachable region of its sole centre relative to the stance
sole's, a rectangle in the stance sole's frame (``[plan.adapt]``: reach_forward_m along the
stance heading, reach_width_m across it towards the swing side, which rules out crossing).

In the world frame the region is that rectangle rotated by the stance yaw, a polygon in the
offset f − f_stance; the footstep QP writes it as two two-sided rows on that offset.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from humanoid_rmpc.theory.sets import Polytope

SIDE_SIGN = {"left": 1.0, "right": -1.0}  # the swing foot's side, across the stance heading


@dataclass(frozen=True)
class Reach:
    forward: tuple[float, float]  # [m] along the stance sole's heading
    width: tuple[float, float]  # [m] across it, towards the swing foot's side (> 0)

    def rows(self, stance_yaw: float, swing_side: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(normals (2, 2), lo (2,), hi (2,)): lo ≤ normals (f − f_stance) ≤ hi [m] is the
        region of a ``swing_side`` foot stepping from a sole of heading ``stance_yaw`` [rad]."""
        c, s = np.cos(stance_yaw), np.sin(stance_yaw)
        sign = SIDE_SIGN[swing_side]
        normals = np.array([[c, s], [-s * sign, c * sign]])
        lo = np.array([self.forward[0], self.width[0]])
        hi = np.array([self.forward[1], self.width[1]])
        return normals, lo, hi

    def region(self, stance: np.ndarray, stance_yaw: float, swing_side: str) -> Polytope:
        """The landing region of the sole centre [m] (world frame) from a stance sole at
        ``stance`` (2,) [m]."""
        normals, lo, hi = self.rows(stance_yaw, swing_side)
        offset = normals @ np.asarray(stance, dtype=float)
        return Polytope(np.vstack([normals, -normals]), np.concatenate([hi + offset, -lo - offset]))

    def contains(self, stance: np.ndarray, stance_yaw: float, swing_side: str, landing) -> bool:
        """Whether ``landing`` (2,) [m] is reachable (up to 1e-9 m)."""
        normals, lo, hi = self.rows(stance_yaw, swing_side)
        offset = normals @ (np.asarray(landing, dtype=float) - np.asarray(stance, dtype=float))
        return bool(np.all(offset >= lo - 1e-9) and np.all(offset <= hi + 1e-9))


def unreachable_step(plan, reach: Reach) -> tuple[int, str, float, float] | None:
    """The first single-support phase of a plan whose landing is out of reach of its stance
    sole: (phase index, what is out ("forward" | "width"), the offset [m], the bound [m])."""
    for i, phase in enumerate(plan.phases):
        if phase.land is None:
            continue
        stance = phase.feet[phase.support]
        swing = "left" if phase.support == "right" else "right"
        normals, lo, hi = reach.rows(stance.yaw, swing)
        offset = normals @ (np.array([phase.land.x, phase.land.y]) - stance.xy)
        for k, what in enumerate(("forward", "width")):
            if offset[k] < lo[k] - 1e-9:
                return i, what, float(offset[k]), float(lo[k])
            if offset[k] > hi[k] + 1e-9:
                return i, what, float(offset[k]), float(hi[k])
    return None
