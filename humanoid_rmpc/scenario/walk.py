"""``[plan.walk]``: a walk described by its stride, expanded into the plan's phases.

A body frame starts midway between the initial soles, heading along the mean of their yaws. Each
step advances it by ``stride_m`` (forward, left) in its own frame and turns it by ``turn_rad``;
the swing foot lands at half the initial foot spacing beside it. Feet alternate, the first swing
foot is ``first_swing``; after the last step a final step brings the trailing foot beside the
other. Forward, lateral, diagonal and turning walks are all one stride and turn each.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from humanoid_rmpc.scenario.spec import choice, integer, number, vector

OTHER = {"left": "right", "right": "left"}
PHASE_WHY = "a humanoid's step phases last tenths of a second; 10 s is standing still"


@dataclass(frozen=True)
class WalkParams:
    steps: int = integer(
        "steps",
        low=1,
        high=1000,
        meaning="number of strides (a closing step that brings the feet together is added)",
        why="a run lasts at most 600 s",
    )
    stride: tuple[float, float] = vector(
        "stride_m",
        2,
        unit="m",
        low=-1.0,
        high=1.0,
        meaning="body displacement per step, (forward, left) in the body's frame",
        why="beyond a humanoid's leg length",
    )
    turn: float = number(
        "turn_rad",
        0.0,
        unit="rad",
        low=-math.pi / 2,
        high=math.pi / 2,
        meaning="body yaw change per step",
    )
    first_swing: str = choice(
        "first_swing", ("left", "right"), "left", meaning="the foot of the first step"
    )
    single_support: float = number(
        "single_support_s",
        0.8,
        unit="s",
        low=0.0,
        high=10.0,
        low_open=True,
        meaning="duration of each step's single support, a multiple of T",
        why=PHASE_WHY,
    )
    double_support: float = number(
        "double_support_s",
        0.2,
        unit="s",
        low=0.0,
        high=10.0,
        low_open=True,
        meaning="duration of each double support between steps, a multiple of T",
        why=PHASE_WHY,
    )
    initial_double_support: float = number(
        "initial_double_support_s",
        1.0,
        unit="s",
        low=0.0,
        high=60.0,
        low_open=True,
        meaning="double support before the first step, a multiple of T",
    )


def walk_phases(walk: WalkParams, left_foot, right_foot) -> list[tuple[float, str, tuple | None]]:
    """(duration [s], support, land pose (x, y, yaw) | None) for every phase of the walk."""
    left, right = np.asarray(left_foot, float), np.asarray(right_foot, float)
    yaw = 0.5 * (left[2] + right[2])
    body = 0.5 * (left[:2] + right[:2])
    half = 0.5 * float(np.linalg.norm(left[:2] - right[:2]))
    phases: list[tuple[float, str, tuple | None]] = [(walk.initial_double_support, "both", None)]
    swing = walk.first_swing
    for step in range(walk.steps + 1):
        closing = step == walk.steps
        if not closing:
            c, s = np.cos(yaw), np.sin(yaw)
            body = body + np.array(
                [c * walk.stride[0] - s * walk.stride[1], s * walk.stride[0] + c * walk.stride[1]]
            )
            yaw += walk.turn
        side = 1.0 if swing == "left" else -1.0
        lateral = np.array([-np.sin(yaw), np.cos(yaw)]) * half * side
        land = (*(body + lateral), yaw)
        phases.append((walk.single_support, OTHER[swing], tuple(float(v) for v in land)))
        phases.append((walk.double_support, "both", None))
        swing = OTHER[swing]
    return phases
