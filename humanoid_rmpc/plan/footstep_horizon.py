"""The MPC horizon of an adaptive plan: which soles support each step, and which are variables.

Period k starts at t; step j covers [t + jT, t + (j+1)T) and lies in one plan phase. A
*placement* is one sole on the ground: a foot already down at t, or the landing of a swing of
the plan. A landing is a decision variable of the footstep QP when it is used by a step of the
horizon and at least ``freeze`` [s] are left before its touchdown; its reachable region is
relative to the placement it steps from (:mod:`humanoid_rmpc.plan.reach`).

Each step's CoP constraint is written relative to an *anchor*, a convex combination Σ λ_i f_i
of its placements, which is also the desired CoP p_d of (28):

- single support on sole f: p − f ∈ 𝒫_sole ⊖ 𝒩 ⊖ KZ, the sole's yaw from the plan, λ = 1;
- double support with a variable sole: p − ((1−λ) f_a + λ f_b) ∈ ((1−λ)𝒫_a + λ𝒫_b) ⊖ 𝒩 ⊖ KZ with
  λ the plan's CoP transfer at that step (p_d = (1−λ) f_a + λ f_b). Linear in (p, f_a, f_b), and
  inside the hull of the two soles ((1−λ)x_a + λx_b lies in it for x_a, x_b in the soles); for
  two soles of one yaw the set is one sole's rectangle sliding from one foot to the other with
  the planned transfer. The conservatism: the whole hull (walk_forward: 0.39 × 0.34 m) is
  replaced by a 0.24 × 0.14 m window around the transfer point;
- double support with both soles known (on the ground, or frozen): the tightened hull itself,
  as with fixed footsteps (no conservatism where nothing is decided).

The terminal constraint (29) on ξ^N uses the last step's support, so it moves with the last
footstep. A structure key (what the QP's matrices depend on) lets the QP reuse them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from humanoid_rmpc.plan.adaptive_plan import AdaptivePlan
from humanoid_rmpc.plan.footsteps import OTHER, sole_polygon
from humanoid_rmpc.plan.reach import Reach
from humanoid_rmpc.theory.margins import RobustMargins
from humanoid_rmpc.theory.sets import Polytope

KEY_DECIMALS = 9  # λ and yaws rounded in structure keys


@dataclass(frozen=True)
class Placement:
    """One sole on the ground at some step of the horizon."""

    side: str  # "left" | "right"
    position: np.ndarray  # (2,) [m] where it is (fixed) or is planned to land (variable)
    yaw: float  # [rad] from the plan
    phase: int  # plan phase whose swing lands it (−1: on the ground since before the plan)
    variable: bool  # a decision variable of the footstep QP
    stance: int = -1  # variable: index of the placement it steps from
    stride: np.ndarray | None = None  # variable: planned offset from that placement [m]
    reach: tuple | None = None  # variable: (normals (2, 2), lo (2,), hi (2,)) on the offset


@dataclass(frozen=True)
class StepSupport:
    """The CoP constraint of one step: H (p − Σ λ_i f_i) ∈ [lo, hi] when ``relative``, else
    H p ∈ [lo, hi] (a fixed polygon); p_d = Σ λ_i f_i either way."""

    placements: tuple[int, ...]
    weights: tuple[float, ...]  # λ_i, summing to 1
    polygon: Polytope  # tightened: relative to the anchor, or absolute
    relative: bool
    phase: int


@dataclass(frozen=True)
class FootstepHorizon:
    time: float  # [s] t of the period
    placements: tuple[Placement, ...]
    steps: tuple[StepSupport, ...]  # N
    variables: tuple[int, ...]  # placement index of each footstep variable, in time order
    key: tuple  # what the QP's matrices depend on

    def landing_phases(self) -> tuple[int, ...]:
        """The plan phase whose swing lands each footstep variable."""
        return tuple(self.placements[i].phase for i in self.variables)


class HorizonBuilder:
    """Builds a period's :class:`FootstepHorizon` from an adaptive plan; the tightened sole
    shapes are built once per (yaws, λ) and kept (the QP keys its matrices on them)."""

    def __init__(
        self,
        margins: RobustMargins,
        period: float,
        horizon: int,
        reach: Reach,
        freeze: float,
        foot_length: float,
        foot_width: float,
    ) -> None:
        self.margins = margins
        self.period, self.horizon = period, horizon
        self.reach, self.freeze = reach, freeze
        self.foot = (foot_length, foot_width)
        self._shapes: dict[tuple, Polytope] = {}
        self._hulls: dict[int, tuple[object, Polytope]] = {}  # id(phase) → (phase, tightened)

    def relative_shape(self, yaws: tuple[float, ...], weights: tuple[float, ...]) -> Polytope:
        """(Σ λ_i 𝒫_i) ⊖ 𝒩 ⊖ KZ for soles centred at the origin with the given yaws."""
        key = (*np.round(yaws, KEY_DECIMALS), *np.round(weights, KEY_DECIMALS))
        shape = self._shapes.get(key)
        if shape is None:
            from humanoid_rmpc.plan.footsteps import FootPose

            soles = [sole_polygon(FootPose(0.0, 0.0, y), *self.foot).vertices() for y in yaws]
            points = soles[0] * weights[0]
            for verts, w in zip(soles[1:], weights[1:], strict=True):
                points = (points[:, None, :] + w * verts[None, :, :]).reshape(-1, 2)
            shape = self._shapes[key] = self.margins.tighten(Polytope.from_vertices(points))
        return shape

    def tightened(self, plan: AdaptivePlan, phase: int) -> Polytope:
        """𝒫 ⊖ 𝒩 ⊖ KZ of a plan phase (kept per phase object)."""
        p = plan.phases[phase]
        entry = self._hulls.get(id(p))
        if entry is None or entry[0] is not p:
            if len(self._hulls) > 4096:
                self._hulls.clear()
            entry = self._hulls[id(p)] = (p, self.margins.tighten(p.polygon))
        return entry[1]

    def build(self, plan: AdaptivePlan, t: float) -> FootstepHorizon:
        N, T = self.horizon, self.period
        times = t + T * np.arange(N)
        phases = plan.phase_indices(times)
        desired = plan.desired_cops(times)
        placements: list[Placement] = []
        index: dict[tuple[str, int], int] = {}  # (side, landing phase) → placement

        def placement(side: str, p: int) -> int:
            """The placement of ``side`` on the ground during phase p."""
            source = -1
            for q in range(p - 1, -1, -1):  # the last swing of this side before p
                if plan.phases[q].land is not None and plan.phases[q].support == OTHER[side]:
                    source = q
                    break
            key = (side, source)
            if key in index:
                return index[key]
            pose = plan.phases[p].feet[side]
            variable = source >= 0 and plan.phases[source].end - t > self.freeze - 1e-9
            stance, stride, rows = -1, None, None
            if variable:
                stance = placement(OTHER[side], source)
                stance_yaw = placements[stance].yaw
                stride = plan.strides[source]
                rows = self.reach.rows(stance_yaw, side)
            index[key] = len(placements)
            placements.append(
                Placement(side, pose.xy, pose.yaw, source, variable, stance, stride, rows)
            )
            return index[key]

        steps = []
        for j in range(N):
            p = int(phases[j])
            phase = plan.phases[p]
            if phase.support != "both":
                i = placement(phase.support, p)
                shape = self.relative_shape((placements[i].yaw,), (1.0,))
                steps.append(StepSupport((i,), (1.0,), shape, True, p))
                continue
            a, b = placement("left", p), placement("right", p)
            ca, cb = placements[a].position, placements[b].position
            span = cb - ca
            lam = float(np.clip((desired[j] - ca) @ span / (span @ span), 0.0, 1.0))
            weights = (1.0 - lam, lam)
            if placements[a].variable or placements[b].variable:
                yaws = (placements[a].yaw, placements[b].yaw)
                shape = self.relative_shape(yaws, weights)
                steps.append(StepSupport((a, b), weights, shape, True, p))
            else:
                steps.append(StepSupport((a, b), weights, self.tightened(plan, p), False, p))
        variables = tuple(i for i, pl in enumerate(placements) if pl.variable)
        return FootstepHorizon(
            t, tuple(placements), tuple(steps), variables, _key(placements, steps)
        )


def _key(placements, steps) -> tuple:
    feet = tuple(
        (
            pl.variable,
            pl.stance,
            None if pl.reach is None else pl.reach[0].round(KEY_DECIMALS).tobytes(),
        )
        for pl in placements
    )
    supports = tuple(
        (
            s.placements,
            tuple(round(w, KEY_DECIMALS) for w in s.weights),
            id(s.polygon) if s.relative else s.polygon.H.round(KEY_DECIMALS).tobytes(),
            s.relative,
        )
        for s in steps
    )
    return feet, supports
