"""A swing foot whose landing point or touchdown time changes during the swing: the trajectory
re-planned from the foot's current state.

The planned swing (:func:`humanoid_rmpc.plan.swing.swing_target`) moves the sole horizontally
(x, y and yaw) by a minimum-jerk blend from its lift-off pose to its landing pose over
``SWING_MOVE`` of the step, and its height by :func:`~humanoid_rmpc.plan.swing.swing_height`
(lift, descent, a slow landing creep through the touchdown).

- Landing point moved at time t_r into the step: from t_r on the horizontal motion is the
  quintic from the sole target's (pose, velocity, acceleration) at t_r to the new landing point
  at rest at the end of the horizontal motion. Pose, velocity and acceleration are continuous
  at t_r, and the sole arrives when it would have arrived at the old point. Before the motion
  has started the sole rests at its lift-off point, and the blend simply aims at the new point.
  The height does not depend on the landing point: unchanged, creep and touchdown included.
- Touchdown moved (the step's duration changed to d' at t_r): the horizontal motion as above,
  ending where a step of d' ends it, and the height the quintic from its state at t_r to the
  state at which the landing creep starts (LANDING_CREEP before d'), then the same creep.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from humanoid_rmpc.plan.contacts import FootTarget
from humanoid_rmpc.plan.swing import (
    LANDING_CLEARANCE,
    LANDING_CREEP,
    LANDING_SPEED,
    SWING_MOVE,
    min_jerk,
    quintic,
    stretched,
)
from humanoid_rmpc.plan.swing import swing_height as height_profile

ZERO = np.zeros(3)


def move_window(duration: float) -> tuple[float, float]:
    """[s] start and end of the horizontal motion into a step of ``duration`` [s]."""
    end = min(SWING_MOVE[1], 1.0 - LANDING_CREEP / duration)  # done before the creep
    return SWING_MOVE[0] * duration, end * duration


@dataclass(frozen=True)
class Retarget:
    """The horizontal motion from ``time`` [s] into the step on: a quintic from ``start`` to
    rest at ``land`` at ``end`` [s] (or the planned blend aimed at ``land``, when the sole had
    not started moving and the motion still ends as planned)."""

    time: float  # [s] into the step
    start: tuple[np.ndarray, np.ndarray, np.ndarray]  # (3,) (x, y, yaw), rates, accelerations
    land: np.ndarray  # (3,) [m, m, rad] the landing pose
    end: float  # [s] into the step: the horizontal motion ends


@dataclass(frozen=True)
class Retime:
    """The height from ``time`` [s] into a step whose touchdown moved to ``duration`` [s]."""

    time: float  # [s]
    start: tuple[float, float, float]  # height [m], its velocity and acceleration
    duration: float  # [s] the step's new length


@dataclass(frozen=True)
class SwingPath:
    """One swing from ``lift`` to ``land`` (x, y, yaw) over ``duration`` [s] as planned, with
    the changes made since (in time order)."""

    lift: tuple[float, float, float]
    land: tuple[float, float, float]
    duration: float  # [s] as planned
    height: float  # [m]
    retargets: tuple[Retarget, ...] = ()
    retimes: tuple[Retime, ...] = ()

    @property
    def length(self) -> float:
        """[s] the step's duration now."""
        return self.retimes[-1].duration if self.retimes else self.duration

    @property
    def landing(self) -> np.ndarray:
        """(2,) [m] where the sole lands now."""
        return (self.retargets[-1].land if self.retargets else np.array(self.land))[:2].copy()

    def horizontal(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(pose, rate, acceleration) (3,) of the sole target's (x, y, yaw), ``t`` [s] in."""
        start, end = move_window(self.duration)
        segment = None
        for r in self.retargets:
            if r.time <= t:
                segment = r
        if segment is None or (segment.time <= start and segment.end == end):
            land = np.array(self.land) if segment is None else segment.land
            lift = np.array(self.lift)
            d = self.duration
            b, db, ddb = stretched(
                min_jerk, float(np.clip(t / d, 0.0, 1.0)), SWING_MOVE[0], end / d
            )
            delta = land - lift
            return lift + b * delta, db * delta / d, ddb * delta / d**2
        if t >= segment.end:
            return segment.land.copy(), ZERO.copy(), ZERO.copy()
        rest = (segment.land, ZERO, ZERO)
        p, v, a = quintic(segment.start, rest, segment.end - segment.time, t - segment.time)
        return np.asarray(p), np.asarray(v), np.asarray(a)

    def vertical(self, t: float) -> tuple[float, float, float]:
        """Height of the sole target [m], its velocity and acceleration, ``t`` [s] in."""
        retime = None
        for r in self.retimes:
            if r.time <= t:
                retime = r
        if retime is None:
            return height_profile(t, self.duration, self.height)
        creep = retime.duration - LANDING_CREEP
        if t < creep:
            rest = (LANDING_CLEARANCE, -LANDING_SPEED, 0.0)
            return quintic(retime.start, rest, creep - retime.time, t - retime.time)
        z = LANDING_CLEARANCE - LANDING_SPEED * (min(t, retime.duration) - creep)
        return z, -LANDING_SPEED, 0.0

    def retargeted(self, t: float, land: np.ndarray) -> SwingPath:
        """This swing landing at ``land`` (2,) [m] instead (yaw kept), decided ``t`` [s] into
        the step (before the end of its horizontal motion)."""
        return self._moved(t, land, self.length)

    def retimed(self, t: float, duration: float, land: np.ndarray) -> SwingPath:
        """This swing landing at ``land`` (2,) [m] after ``duration`` [s] in all, decided ``t``
        [s] into the step (before the new landing creep would start)."""
        if duration - LANDING_CREEP <= t:
            raise ValueError(f"a step of {duration:.3f} s has begun its landing creep at {t:.3f} s")
        moved = self._moved(t, land, duration)
        state = tuple(float(v) for v in self.vertical(t))
        kept = tuple(r for r in self.retimes if r.time < t)
        return replace(moved, retimes=(*kept, Retime(float(t), state, float(duration))))

    def _moved(self, t: float, land, duration: float) -> SwingPath:
        _, end = move_window(duration)
        if t >= end:
            raise ValueError(f"retarget at {t:.3f} s: the horizontal motion ends at {end:.3f} s")
        state = self.horizontal(t)
        pose = np.array([*np.asarray(land, dtype=float).reshape(2), self.land[2]])
        kept = tuple(r for r in self.retargets if r.time < t)
        return replace(self, retargets=(*kept, Retarget(float(t), state, pose, end)))

    def target(self, t: float) -> FootTarget:
        """The swing foot's target ``t`` [s] into the step."""
        p, v, a = self.horizontal(t)
        z, dz, ddz = self.vertical(t)
        return FootTarget(
            position=np.array([p[0], p[1], z]),
            velocity=np.array([v[0], v[1], dz]),
            acceleration=np.array([a[0], a[1], ddz]),
            yaw=float(p[2]),
            yaw_rate=float(v[2]),
            yaw_acceleration=float(a[2]),
            in_contact=False,
            weight=0.0,
        )
