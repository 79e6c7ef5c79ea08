"""Swing-foot trajectories: lift, move, lower, and a slow creep onto the floor.

A swing foot going to a landing pose rises over the first ``LIFT_SHARE`` of the step (minimum
jerk), moves horizontally while clear of the ground (``SWING_MOVE``), and comes down over a
``LIFT_SHARE`` of the step that ends ``LANDING_CREEP`` before the planned touchdown. The descent
does not end at rest on the floor: it ends at ``LANDING_CLEARANCE`` above the floor, moving down at
``LANDING_SPEED``, and the target then keeps creeping down at that speed through the floor
(``LANDING_CLEARANCE − LANDING_SPEED · LANDING_CREEP`` below it at the touchdown). The sole so
meets the floor about ``LANDING_CLEARANCE / LANDING_SPEED`` after the creep starts, a little before
the planned touchdown whatever its tracking error of a few hundredths of a millimetre, and at
that slow speed: a minimum-jerk descent to rest aimed 0.04 mm below the floor met it at ~10 mm/s,
and the stiff sole contact answered with 25-75 N spikes on the landing foot (a CoP error of up to
20 mm for a millisecond or two). The descent takes at least ``LOWER_MIN``, starting earlier in
short steps (after the lift, while the sole still moves horizontally), so that the sole reaches
the creep without overshooting its clearance.
"""

from __future__ import annotations

import numpy as np

from humanoid_rmpc.plan.contacts import FootTarget

LIFT_TIME = 0.5  # [s] time to lift a foot that has no landing pose (standing on one foot)
LIFT_SHARE = 0.3  # [-] share of a step spent lifting (and lowering) the swing foot
# [-] share of a step over which the swing foot moves horizontally (ending before the creep)
SWING_MOVE = (0.15, 0.85)
LANDING_SPEED = 1.25e-3  # [m/s] descent speed when the sole meets the floor
LANDING_CREEP = 0.1  # [s] duration of the constant-speed creep that ends at the touchdown
LANDING_CLEARANCE = 1e-4  # [m] height of the sole target when the creep starts
# [s] shortest descent: the sole's overshoot below its target at the end of the descent grows
# with the descent's deceleration (~h/D²): with 0.05 m in 0.18 s (a 0.6 s step) it reached the
# creep 0.07 mm below its target at −6 mm/s and, on one landing in thirteen, hit the floor at the
# creep's start (134 N); in 0.24 s (a 0.8 s step) −3.3 mm/s, the creep kept (≤ 18 N)
LOWER_MIN = 0.24


def min_jerk(s: float) -> tuple[float, float, float]:
    """Position, first and second derivative in s of the minimum-jerk blend 10s³ − 15s⁴ + 6s⁵."""
    return (
        10 * s**3 - 15 * s**4 + 6 * s**5,
        30 * s**2 - 60 * s**3 + 30 * s**4,
        60 * s - 180 * s**2 + 120 * s**3,
    )


def stretched(profile, s: float, start: float, end: float) -> tuple[float, float, float]:
    """``profile`` (0 → 1 on [0, 1]) run over [start, end] of the phase instead, with its
    derivatives in s."""
    span = end - start
    u = min(max((s - start) / span, 0.0), 1.0)
    if u <= 0.0 or u >= 1.0:
        return (0.0 if u <= 0.0 else 1.0), 0.0, 0.0
    p, dp, ddp = profile(u)
    return p, dp / span, ddp / span**2


def quintic(
    start: tuple[float, float, float], end: tuple[float, float, float], duration: float, t: float
) -> tuple[float, float, float]:
    """The quintic from (position, velocity, acceleration) ``start`` at 0 to ``end`` at
    ``duration`` [s], evaluated at t ∈ [0, duration]: (position, velocity, acceleration)."""
    p0, v0, a0 = start
    p1, v1, a1 = end
    T = duration
    # residual of the cubic part fixed by the start conditions, matched at the end
    d = p1 - (p0 + v0 * T + 0.5 * a0 * T**2)
    dv = v1 - (v0 + a0 * T)
    da = a1 - a0
    c3 = (10 * d - 4 * dv * T + 0.5 * da * T**2) / T**3
    c4 = (-15 * d + 7 * dv * T - da * T**2) / T**4
    c5 = (6 * d - 3 * dv * T + 0.5 * da * T**2) / T**5
    return (
        p0 + v0 * t + 0.5 * a0 * t**2 + c3 * t**3 + c4 * t**4 + c5 * t**5,
        v0 + a0 * t + 3 * c3 * t**2 + 4 * c4 * t**3 + 5 * c5 * t**4,
        a0 + 6 * c3 * t + 12 * c4 * t**2 + 20 * c5 * t**3,
    )


def swing_height(t: float, duration: float, height: float) -> tuple[float, float, float]:
    """Height of the sole target [m] with its velocity and acceleration, ``t`` [s] into a step of
    ``duration`` [s] that lifts the sole to ``height`` [m] (module docstring)."""
    lift = LIFT_SHARE * duration
    if t <= lift:
        z, dz, ddz = stretched(min_jerk, t / duration, 0.0, LIFT_SHARE)
        return height * z, height * dz / duration, height * ddz / duration**2
    creep_start = duration - LANDING_CREEP
    lower_start = max(creep_start - max(lift, LOWER_MIN), lift)
    if t < lower_start:
        return height, 0.0, 0.0
    if t < creep_start:
        return quintic(
            (height, 0.0, 0.0),
            (LANDING_CLEARANCE, -LANDING_SPEED, 0.0),
            creep_start - lower_start,
            t - lower_start,
        )
    return LANDING_CLEARANCE - LANDING_SPEED * (min(t, duration) - creep_start), -LANDING_SPEED, 0.0


def swing_target(
    lift: tuple[float, float, float],
    land: tuple[float, float, float],
    duration: float,
    t: float,
    height: float,
) -> FootTarget:
    """The swing foot from its lift-off pose ``lift`` (x, y, yaw) to ``land``, ``t`` [s] into a
    step of ``duration`` [s]: horizontal motion and yaw by minimum jerk over ``SWING_MOVE``,
    height by :func:`swing_height`."""
    s = min(max(t / duration, 0.0), 1.0)
    move_end = min(SWING_MOVE[1], 1.0 - LANDING_CREEP / duration)  # done before the creep
    b, db, ddb = stretched(min_jerk, s, SWING_MOVE[0], move_end)
    z, dz, ddz = swing_height(t, duration, height)
    # scalar arithmetic (one tick's target: numpy's per-call cost would dominate)
    x0, y0, yaw0 = float(lift[0]), float(lift[1]), float(lift[2])
    dx, dy, dyaw = float(land[0]) - x0, float(land[1]) - y0, float(land[2]) - yaw0
    squared = duration**2
    return FootTarget(
        position=np.array([x0 + b * dx, y0 + b * dy, z]),
        velocity=np.array([db * dx / duration, db * dy / duration, dz]),
        acceleration=np.array([ddb * dx / squared, ddb * dy / squared, ddz]),
        yaw=yaw0 + b * dyaw,
        yaw_rate=db * dyaw / duration,
        yaw_acceleration=ddb * dyaw / duration**2,
        in_contact=False,
        weight=0.0,
    )


def lifted_target(lift: tuple[float, float, float], t: float, height: float) -> FootTarget:
    """A foot with no landing pose: lifted to ``height`` [m] over LIFT_TIME and held there."""
    s = min(max(t / LIFT_TIME, 0.0), 1.0)
    b, db, ddb = min_jerk(s)
    return FootTarget(
        position=np.array([lift[0], lift[1], height * b]),
        velocity=np.array([0.0, 0.0, height * db / LIFT_TIME]),
        acceleration=np.array([0.0, 0.0, height * ddb / LIFT_TIME**2]),
        yaw=lift[2],
        yaw_rate=0.0,
        yaw_acceleration=0.0,
        in_contact=False,
        weight=0.0,
    )
