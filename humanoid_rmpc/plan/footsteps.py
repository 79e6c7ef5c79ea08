"""Footstep plan: contact phases in time, the support polygon 𝒫 at any time, desired CoP/CoM,
and swing-foot trajectories.

A plan is a sequence of phases (double support, or single support on one foot while the other
swings to its landing pose). Phase durations are multiples of the MPC period T, so 𝒫 is constant
over every MPC interval. The last phase lasts forever.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

import numpy as np

from humanoid_rmpc.plan.contacts import ContactTargets, FootTarget, standing_foot
from humanoid_rmpc.plan.swing import lifted_target, swing_target
from humanoid_rmpc.scenario.schema import PlanParams
from humanoid_rmpc.theory.sets import Polytope

OTHER = {"left": "right", "right": "left"}


@dataclass(frozen=True)
class FootPose:
    x: float  # [m]
    y: float  # [m]
    yaw: float  # [rad]

    @property
    def xy(self) -> np.ndarray:
        return np.array([self.x, self.y])


@dataclass(frozen=True)
class PlannedPhase:
    start: float  # [s]
    end: float  # [s] (inf for the last phase)
    support: str  # "left" | "right" | "both"
    feet: dict[str, FootPose]  # poses at the phase start (the swing foot: its lift-off pose)
    land: FootPose | None  # swing foot landing pose (single support only)
    polygon: Polytope  # 𝒫 during the phase
    centre: np.ndarray  # (2,) desired CoP: stance sole centre, or the midpoint in double support


def sole_polygon(pose: FootPose, length: float, width: float) -> Polytope:
    """The rectangle of one sole [m] at ``pose``."""
    return Polytope.rectangle(pose.xy, (length / 2.0, width / 2.0), yaw=pose.yaw)


class FootstepPlan:
    """The contact schedule of a scenario's ``[plan]``, queried by time."""

    def __init__(
        self, params: PlanParams, foot_length: float, foot_width: float, period: float = 0.1
    ) -> None:
        """``period`` [s] is the MPC period T, the step of the CoP transfer (``cop_transfer``)."""
        self.period = period
        self.cop_transfer = params.cop_transfer  # [s]
        self.foot_length = foot_length  # [m]
        self.foot_width = foot_width  # [m]
        self.swing_height = params.swing_height  # [m]
        self.load_ramp = params.load_ramp  # [s]
        feet = {
            "left": FootPose(*params.left_foot),
            "right": FootPose(*params.right_foot),
        }
        self.phases: list[PlannedPhase] = []
        self._durations: list[float] = []
        t = 0.0
        for i, p in enumerate(params.phases):
            end = t + p.duration if i < len(params.phases) - 1 else float("inf")
            land = FootPose(*p.land) if p.land is not None else None
            if p.support == "both":
                polygon = Polytope.from_vertices(
                    np.vstack([self._sole(feet[s]).vertices() for s in ("left", "right")])
                )
                centre = 0.5 * (feet["left"].xy + feet["right"].xy)
            else:
                polygon = self._sole(feet[p.support])
                centre = feet[p.support].xy
            self.phases.append(PlannedPhase(t, end, p.support, dict(feet), land, polygon, centre))
            self._durations.append(p.duration)
            if land is not None:
                feet[OTHER[p.support]] = land
            t = end
        self.desired = params.desired
        self._ends = np.array([p.end for p in self.phases])
        self._end_list = self._ends.tolist()  # for one time at a time (bisect, no numpy call)
        self._centres = np.array([p.centre for p in self.phases])
        self._transfers = self._transfer_ends()
        self._stance_feet: dict[tuple[int, str], FootTarget] = {}  # (phase, side): _stance

    def _sole(self, pose: FootPose) -> Polytope:
        return sole_polygon(pose, self.foot_length, self.foot_width)

    def phase_index(self, t: float) -> int:
        """Index of the phase active at time t [s] (intervals are [start, end))."""
        return min(bisect.bisect_right(self._end_list, float(t) + 1e-9), len(self.phases) - 1)

    def phase_indices(self, times: np.ndarray) -> np.ndarray:
        """:meth:`phase_index` of many times at once."""
        index = np.searchsorted(self._ends, np.asarray(times) + 1e-9, side="right")
        return np.minimum(index, len(self.phases) - 1)

    def desired_cops(self, times: np.ndarray) -> np.ndarray:
        """:meth:`desired_cop` of many times at once, (n, 2) [m]."""
        times = np.asarray(times, dtype=float)
        index = self.phase_indices(times)
        out = self._centres[index]
        if self.cop_transfer > 0.0:
            self._transfer(times, index, out)
        for o in self.desired:
            if o.cop is None:
                raise ValueError("margin_boundary overrides must be resolved (resolve_desired)")
            out[times + 1e-9 >= o.start] = o.cop
        return out

    def _transfer_ends(self) -> np.ndarray:
        """Per phase, (from, to) of the CoP transfer (2, 2) [m]: the stance sole centres before
        and after a double support (the support's midpoint where there is none); single support
        phases transfer nothing (from = to = their centre)."""
        ends = np.repeat(self._centres[:, None, :], 2, axis=1)
        for i, phase in enumerate(self.phases):
            if phase.support != "both":
                continue
            if i > 0 and self.phases[i - 1].support != "both":
                ends[i, 0] = self._centres[i - 1]
            if i + 1 < len(self.phases) and self.phases[i + 1].support != "both":
                ends[i, 1] = self._centres[i + 1]
        return ends

    def _transfer(self, times: np.ndarray, index: np.ndarray, out: np.ndarray) -> None:
        """p_d during the CoP transfer (``PlanParams.cop_transfer``), written into ``out``."""
        starts = np.array([self.phases[i].start for i in index])
        ends = np.array([self.phases[i].end for i in index])
        window = np.minimum(self.cop_transfer, ends - starts)
        steps = np.maximum(np.round(window / self.period), 1.0)
        # the last phase lasts forever: its transfer (to the final midpoint) comes first
        window_start = np.where(np.isinf(ends), starts, ends - window)
        done = np.floor((times - window_start) / self.period + 1e-9) + 1.0
        share = np.clip(done / steps, 0.0, 1.0)[:, None]
        ends_of = self._transfers[index]
        out[:] = ends_of[:, 0] + share * (ends_of[:, 1] - ends_of[:, 0])

    def phase(self, t: float) -> PlannedPhase:
        return self.phases[self.phase_index(t)]

    def support_polygon(self, t: float) -> Polytope:
        """𝒫 at time t [s]."""
        return self.phase(t).polygon

    def desired_cop(self, t: float) -> np.ndarray:
        """p_d at time t [s]: the override in force, else the centre of the support."""
        return self.desired_cops(np.array([t]))[0]

    def polygons(self) -> list[Polytope]:
        """Every distinct support polygon of the plan (for validating margins)."""
        return [p.polygon for p in self.phases]

    def contact_targets(self, t: float) -> ContactTargets:
        """Both feet's targets at time t [s], with force-transfer ramps in double support."""
        i = self.phase_index(t)
        phase = self.phases[i]
        feet: dict[str, FootTarget] = {}
        for side in ("left", "right"):
            pose = phase.feet[side]
            if phase.support in (side, "both"):
                weight = 1.0
                if phase.support == "both":
                    weight = self._load_weight(i, side, t)
                if weight == 1.0:  # the phase's stance foot, fully loadable: one per phase
                    feet[side] = self._stance(i, side)
                else:
                    feet[side] = standing_foot([pose.x, pose.y, 0.0], pose.yaw, weight)
            else:
                feet[side] = self._swing(i, pose, t)
        return ContactTargets(left=feet["left"], right=feet["right"])

    def _stance(self, i: int, side: str) -> FootTarget:
        """The stance foot ``side`` of phase i at full load share (built once; immutable)."""
        key = (i, side)
        foot = self._stance_feet.get(key)
        if foot is None:
            pose = self.phases[i].feet[side]
            foot = self._stance_feet[key] = standing_foot([pose.x, pose.y, 0.0], pose.yaw)
        return foot

    def _load_weight(self, i: int, side: str, t: float) -> float:
        """Share of the load ``side`` may take in double support phase i: ramps to 0 before it
        lifts off and from 0 after it lands, each over the plan's load_ramp."""
        phase = self.phases[i]
        weight = 1.0
        nxt = self.phases[i + 1] if i + 1 < len(self.phases) else None
        ramp = self.load_ramp
        if ramp <= 0.0:
            return weight
        if nxt is not None and nxt.support == OTHER[side]:
            weight = min(weight, (phase.end - t) / ramp)
        prev = self.phases[i - 1] if i > 0 else None
        if prev is not None and prev.support == OTHER[side] and prev.land is not None:
            weight = min(weight, (t - phase.start) / ramp)
        return float(np.clip(weight, 0.0, 1.0))

    def _swing(self, i: int, lift: FootPose, t: float) -> FootTarget:
        """The swing foot of phase i at time t [s] (:mod:`humanoid_rmpc.plan.swing`)."""
        phase = self.phases[i]
        lift_pose = (lift.x, lift.y, lift.yaw)
        if phase.land is None:
            return lifted_target(lift_pose, t - phase.start, self.swing_height)
        land = (phase.land.x, phase.land.y, phase.land.yaw)
        return swing_target(lift_pose, land, self._durations[i], t - phase.start, self.swing_height)
