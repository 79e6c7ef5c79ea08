"""Which pushes could any stepping survive? The bound of :mod:`humanoid_rmpc.theory.push_viability`
on a scenario's gait, per world axis.

A push f (world frame, constant for ``duration`` seconds) on a LIPM state of a run is split into
its two components; each axis is checked on its own with the scenario's stepping limits:

- the soles' half-extents along the axis (length along x, width along y);
- the reach of ``[plan.adapt]``: along x, either sole lands within ``reach_forward_m`` of the
  other; along y, the left sole lands ``reach_width_m`` to the left of the right one and the
  right sole as far to its right (no crossing);
- the shortest swing, lift-off to touchdown: ``min_swing`` [s], by default the soonest a retimed
  or inserted touchdown may come after the adapter decides (``retime_lead_s``), which no swing of
  the adapter undercuts.

A push is "not survivable" when either axis is not: no footstep sequence (none that obeys these
limits) and no CoP in the untightened soles brings the capture point back, even with the push
known in advance. The axes are checked independently (each may use its own schedule), so a
"survivable" verdict is a necessary condition only. The feet must be aligned with the world
axes (zero yaw) at the push start: the per-axis split of a sole and of the reach needs it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from humanoid_rmpc.plan.footsteps import OTHER, FootstepPlan
from humanoid_rmpc.scenario.schema import Scenario
from humanoid_rmpc.theory.lipm import natural_frequency
from humanoid_rmpc.theory.push_viability import (
    AxisState,
    Stepping,
    Verdict,
    mirrored,
    push_offset,
    survivable,
)

_YAW_TOLERANCE = 1e-9  # [rad]


class PushVerdict(NamedTuple):
    survivable: bool  # both axes
    axes: tuple[Verdict, Verdict]  # x, y (in the frame where the push is along +axis)


def stepping_limits(scenario: Scenario, min_swing: float | None = None) -> tuple[Stepping, ...]:
    """The x and y :class:`Stepping` of a scenario (its robot's soles, its ``[plan.adapt]``)."""
    robot, adapt = scenario.robot, scenario.plan.adapt
    swing = adapt.retime_lead if min_swing is None else float(min_swing)
    lo, hi = adapt.reach_forward
    x = Stepping(robot.foot_length / 2.0, {"left": (lo, hi), "right": (lo, hi)}, swing)
    lo, hi = adapt.reach_width
    y = Stepping(robot.foot_width / 2.0, {"left": (lo, hi), "right": (-hi, -lo)}, swing)
    return x, y


def axis_states(plan: FootstepPlan, t: float, capture_point: np.ndarray) -> tuple[AxisState, ...]:
    """The x and y :class:`AxisState` at time ``t`` [s] of the plan with the capture point ξ."""
    phase = plan.phase(t)
    for side, pose in phase.feet.items():
        if abs(pose.yaw) > _YAW_TOLERANCE:
            raise ValueError(
                f"the {side} sole's yaw at t = {t:.3f} s must be 0 rad for a per-axis bound, "
                f"got {pose.yaw:.4f}"
            )
    swinging = None if phase.support == "both" else OTHER[phase.support]
    elapsed = t - phase.start  # [s] since the lift-off, or since the double support began
    return tuple(
        AxisState(
            float(capture_point[k]),
            {side: float(pose.xy[k]) for side, pose in phase.feet.items()},
            swinging,
            elapsed,
        )
        for k in range(2)
    )


def push_verdict(
    scenario: Scenario,
    plan: FootstepPlan,
    t: float,
    capture_point: np.ndarray,
    force: np.ndarray,
    duration: float,
    min_swing: float | None = None,
    grid: float = 0.01,
    after: float = 2.0,
) -> PushVerdict:
    """Whether a push ``force`` [N] (world x, y) held for ``duration`` [s] from ``t`` [s], on the
    state with capture point ξ [m] (x, y) there, can be survived by any stepping."""
    robot = scenario.robot
    omega = natural_frequency(robot.com_height, robot.gravity)
    verdicts = []
    for state, stepping, f in zip(
        axis_states(plan, t, capture_point),
        stepping_limits(scenario, min_swing),
        force,
        strict=True,
    ):
        d = push_offset(float(f), robot.mass, omega)
        if d < 0.0:
            state, stepping = mirrored(state, stepping)
            d = -d
        verdicts.append(survivable(omega, state, d, duration, stepping, grid, after))
    x, y = verdicts
    return PushVerdict(x.survivable and y.survivable, (x, y))
