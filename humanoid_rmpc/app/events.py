"""What happened during a run, as timed events read from its log: pushes starting and ending,
MPC periods whose terminal constraint (29) had to be relaxed, footstep adaptation's decisions,
touchdowns, the fall.

A push is any non-zero horizontal force in the log's ``push`` (scheduled pulses and random
draws, and pushes made with the live viewer's mouse alike); a push interval runs from the
first tick it is non-zero to the first tick it is zero again. A touchdown on the full body is
measured: a sole's normal force rising above ``TOUCHDOWN_FORCE`` after the sole was off the
floor (below ``AIRBORNE_FORCE``) for at least ``AIRBORNE_TIME`` in a row since it last carried
more than ``TOUCHDOWN_FORCE``; a sole kept lightly loaded on the floor (a double support's
trailing sole at its minimum force, a held landing sole) does not touch down again. On the
LIPM (no soles) it is the plan's landing time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from humanoid_rmpc.plan.footsteps import OTHER
from humanoid_rmpc.robot.contact import MIN_NORMAL_FORCE

TOUCHDOWN_FORCE = 20.0  # [N] ~3.5 % of the weight: above a held landing sole's ~2 N
AIRBORNE_FORCE = MIN_NORMAL_FORCE  # [N] below this a sole is off the floor (its CoP undefined)
AIRBORNE_TIME = 0.05  # [s] a sole must have been off the floor this long before a touchdown


@dataclass(frozen=True)
class Event:
    time: float  # [s]
    kind: str  # "push_start" | "push_end" | "mpc_relaxed" | "mpc_failed" | "adaptation" |
    # "touchdown" | "fall"
    text: str
    level: str  # "info" | "warn" | "error" (Rerun's text-log levels)


def push_intervals(time: np.ndarray, push: np.ndarray) -> list[tuple[float, float, float]]:
    """(start, end, peak |f| [N]) of each stretch of ticks with a non-zero push; ``end`` is the
    first tick without it (or one tick after the log's last)."""
    on = np.linalg.norm(push, axis=1) > 0.0 if len(push) else np.zeros(0, bool)
    if not on.any():
        return []
    tau = float(time[1] - time[0]) if len(time) > 1 else 0.0
    edges = np.diff(np.concatenate([[False], on, [False]]).astype(int))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    norms = np.linalg.norm(push, axis=1)
    out = []
    for a, b in zip(starts, ends, strict=True):
        end = float(time[b]) if b < len(time) else float(time[-1]) + tau
        out.append((float(time[a]), end, float(norms[a:b].max())))
    return out


def touchdowns(time: np.ndarray, sole_force: np.ndarray) -> list[tuple[float, int]]:
    """(time [s], sole index 0 left / 1 right) of each measured touchdown."""
    out = []
    if len(time) < 2:
        return out
    tau = float(time[1] - time[0])
    need = max(1, round(AIRBORNE_TIME / tau))
    for side in range(sole_force.shape[1]):
        loaded = sole_force[:, side] > TOUCHDOWN_FORCE
        off = sole_force[:, side] < AIRBORNE_FORCE
        run, longest = 0, 0  # ticks off the floor in a row; the longest since last loaded
        for k in range(len(time)):
            run = run + 1 if off[k] else 0
            longest = max(longest, run)
            if loaded[k]:
                if longest >= need and k > 0:
                    out.append((float(time[k]), side))
                run, longest = 0, 0
    return sorted(out)


ADAPTATION_TEXT = {
    "adapted": "landings moved",
    "retimed": "the swing in flight lands sooner",
    "held": "a double support held longer",
    "inserted": "a step inserted",
    "relaxed": "feet kept, the fixed footsteps' QP relaxed (nothing to move, or moving them "
    "would violate (29) more)",
}


def adaptation_events(result) -> list[Event]:
    """One event per MPC period that footstep adaptation decided (every mode but "fixed"), with
    the landings the footstep QP chose then (final plan's phases: foot, x, y [m])."""
    adaptation = result.adaptation
    if adaptation is None:
        return []
    from humanoid_rmpc.app.stepping_loop import MODES

    log, plan = result.log, result.setup.plan
    landings = {round(t, 9): steps for t, _, steps in adaptation.events}
    out = []
    for when, mode in zip(log["mpc_time"], log["mpc_mode"].astype(int), strict=True):
        name = MODES[mode]
        if name == "fixed":
            continue
        text = f"footstep adaptation, {name}: {ADAPTATION_TEXT[name]}"
        steps = landings.get(round(float(when), 9), {})
        if steps:
            where = ", ".join(
                f"{OTHER[plan.phases[i].support]} ({xy[0]:+.3f}, {xy[1]:+.3f}) m"
                for i, xy in sorted(steps.items())
            )
            text += f"; landings: {where}"
        out.append(Event(float(when), "adaptation", text, "info"))
    return out


def run_events(result) -> list[Event]:
    """Every event of ``result`` (a RunResult), in time order."""
    log, setup = result.log, result.setup
    t = log["time"]
    events: list[Event] = []
    for start, end, peak in push_intervals(t, log["push"]):
        k = int(np.searchsorted(t, start))
        fx, fy = log["push"][k]
        text = f"push starts: f = ({fx:+.1f}, {fy:+.1f}) N, peak {peak:.1f} N"
        events.append(Event(start, "push_start", text, "info"))
        if end <= t[-1] + 1e-12:
            events.append(Event(end, "push_end", f"push ends (peak {peak:.1f} N)", "info"))
    relaxed = log["mpc_relaxed"].astype(bool)
    for when in log["mpc_time"][relaxed]:
        text = "MPC period relaxed: terminal constraint (29) infeasible, least violation used"
        events.append(Event(float(when), "mpc_relaxed", text, "warn"))
    failed = log.get("mpc_failed")
    if failed is not None:
        for when in log["mpc_time"][failed.astype(bool)]:
            events.append(Event(float(when), "mpc_failed", result.stop_reason, "error"))
    events += adaptation_events(result)
    sides = ("left", "right")
    if "sole_normal_force" in log and len(log["sole_normal_force"]) == len(t):
        for when, side in touchdowns(t, log["sole_normal_force"]):
            events.append(Event(when, "touchdown", f"touchdown: {sides[side]} sole", "info"))
    elif len(t):
        for phase in setup.plan.phases:
            if phase.land is not None and t[0] < phase.end <= t[-1]:
                landing = OTHER[phase.support]
                events.append(
                    Event(phase.end, "touchdown", f"touchdown: {landing} sole (planned)", "info")
                )
    if result.fell and result.fall_time is not None:
        events.append(Event(result.fall_time, "fall", result.stop_reason, "error"))
    return sorted(events, key=lambda e: e.time)
