"""Footstep adaptation, one decision per MPC period (``[plan.adapt]``).

1. The fixed-footstep QP (:class:`~humanoid_rmpc.control.mpc.RobustMpc`) on the current plan.
   Feasible: its solution is used and the plan is kept. Within W the RCL QP is recursively
   feasible (the paper's guarantee), so an adapted run whose pushes stay in W is the fixed run.
2. Infeasible while walking (or in any phase but the last): the footstep QP
   (:class:`~humanoid_rmpc.control.footstep_mpc.FootstepMpc`) moves the landing points of the
   horizon that are not frozen; the plan takes them (later landings move with the last one) and
   a swing in flight is re-planned from its current state. If that alone leaves it
   infeasible, the candidates with the step's timing changed compete (rank 1): the swing in
   flight touching down sooner (``retime``), or the double support under way (in a single
   support: the next one) lasting longer (``hold_max``, by multiples of T): with both soles down
   the CoP can be anywhere between them, and where the capture point is still inside that
   polygon but beyond what the next single support can hold (a push towards the foot that is
   about to lift off), waiting brings it back before the lift-off.
   Still infeasible in a double support while walking (``step_first``): a step of the next
   single support's stance foot is inserted first, then the planned step follows — for a push
   towards that foot, which the other foot cannot step beyond without crossing, or one that
   the planned step's timing cannot catch (the inserted step may be shorter).
3. Standing (the plan's last phase, double support), infeasible or with the capture point
   outside the support polygon (with the CoP inside it, the CP cannot come back): two steps
   are inserted — a recovery step with either foot, the footstep QP choosing where it lands and
   which foot (both are solved; the feasible one of lower cost wins, else the smaller terminal
   violation), then a closing step to beside it — and the robot stands again.

If even the footstep QP is infeasible, its least-violation relaxation is used (counted as
relaxed) when it violates the terminal constraint (29) less than the fixed QP's relaxation
does, and the fixed QP's relaxation otherwise (feet kept); with no footstep left to move (all
frozen), the fixed QP's relaxation is used.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from humanoid_rmpc.app.controller import ControllerSetup, build_mpc, mpc_formulation
from humanoid_rmpc.app.horizon import horizon_input
from humanoid_rmpc.control.footstep_mpc import FootstepInput, FootstepMpc
from humanoid_rmpc.control.mpc import MpcInfeasible, MpcInput, MpcWeights, RobustMpc
from humanoid_rmpc.plan.adaptive_plan import AdaptivePlan
from humanoid_rmpc.plan.footstep_horizon import HorizonBuilder
from humanoid_rmpc.plan.reach import Reach


@dataclass(frozen=True)
class Decision:
    solution: object  # MpcSolution or FootstepSolution
    mode: str  # "fixed" | "adapted" | "retimed" | "inserted" | "relaxed" (fixed, nothing to move)
    footsteps: dict  # plan phase → (2,) landing the QP chose (adapted/inserted)


class FootstepAdapter:
    """The adaptive plan of one run and the two QPs that decide it."""

    def __init__(self, setup: ControllerSetup) -> None:
        s = setup.scenario
        robot, adapt, m = s.robot, s.plan.adapt, s.mpc
        self.setup = setup
        self.period, self.horizon = s.timing.mpc_period, s.timing.horizon
        self.adapt = adapt
        self.plan = AdaptivePlan(s.plan, robot.foot_length, robot.foot_width, self.period)
        self.changed = False  # the plan differs from the scenario's
        self.force_offset: np.ndarray | None = None  # v̂_b of the period being decided
        self.builder = HorizonBuilder(
            setup.margins,
            self.period,
            self.horizon,
            Reach(adapt.reach_forward, adapt.reach_width),
            adapt.freeze,
            robot.foot_length,
            robot.foot_width,
        )
        self.fixed = build_mpc(setup)
        self.fixed.on_infeasible = "fail"
        self.relax = m.on_infeasible == "relax"
        self._wide: RobustMpc | None = None  # the fixed QP with rows for any adapted hull
        self.stepper = FootstepMpc(
            m.scheme,
            setup.margins,
            self.period,
            self.horizon,
            MpcWeights(m.cop_weight, m.com_weight, m.com_velocity_weight),
            adapt.stride_weight,
            solver=m.solver,
            on_infeasible=m.on_infeasible,
            relax_weight=m.relax_weight,
        )

    # ---- the fixed-footstep QP on the current plan --------------------------------------------

    def fixed_input(self, t: float, state, reference) -> MpcInput:
        plan, T, N = self.plan, self.period, self.horizon
        times = t + T * np.arange(N + 1)
        phases = plan.phase_indices(times[:N])
        polygons = [self.builder.tightened(plan, int(p)) for p in phases]
        data = horizon_input(state, reference, polygons, plan.desired_cops(times))
        return data if self.force_offset is None else replace(data, force_offset=self.force_offset)

    def _fixed_mpc(self) -> RobustMpc:
        """The scenario's MPC while the plan is the scenario's; afterwards one whose polygons may
        have more rows (a double support of two soles offset both ways, or of two yaws)."""
        if not self.changed:
            return self.fixed
        if self._wide is None:
            yaws = {p.yaw for phase in self.plan.phases for p in phase.feet.values()}
            rows = 3 if len(yaws) == 1 else 8
            f = mpc_formulation(self.setup, max(rows, self.fixed.max_rows))
            s = self.setup.scenario
            self._wide = RobustMpc(
                f.scheme,
                f.margins,
                f.period,
                f.horizon,
                f.weights,
                f.max_rows,
                solver=s.mpc.solver,
                on_infeasible="fail",
                relax_weight=f.relax_weight,
                formulation=f,
            )
        return self._wide

    # ---- one period ---------------------------------------------------------------------------

    def decide(
        self,
        t: float,
        state: np.ndarray,
        reference: np.ndarray,
        data=None,
        force_offset: np.ndarray | None = None,
    ) -> Decision:
        """The period's MPC solution; the plan is updated in place when footsteps move.
        ``data`` is the fixed QP's input when the caller has it (the scenario's horizons, with
        ``force_offset`` in it); ``force_offset`` v̂_b is the predicted force's (both QPs)."""
        self.force_offset = force_offset
        mpc = self._fixed_mpc()
        data = (
            data if data is not None and not self.changed else self.fixed_input(t, state, reference)
        )
        standing = self._standing(t)
        try:
            solution = mpc.solve(data)
        except MpcInfeasible:
            solution = None
        if solution is not None and not (standing and self._cp_outside(t, state)):
            return Decision(solution, "fixed", {})
        if standing:
            return self._insert(t, state, reference, solution, data)
        timings = [
            (rank, plan, "adapted" if rank == 0 else "retimed") for rank, plan in self._timings(t)
        ]
        timings += [(1, plan, "held") for plan in self._holds(t)]
        best = self._best(t, state, reference, timings, skip_fixed=True)
        if best is None or best[3].relaxed:  # still infeasible: the other foot first?
            firsts = ((2, plan, "inserted") for plan in self._steps_first(t))
            best = self._best(t, state, reference, firsts, best)
        if best is None:  # nothing left to move: the fixed QP, relaxed
            return self._fixed_relaxed(mpc, data)
        step = best[3]
        if step.relaxed:  # moving feet must make the terminal constraint less violated
            kept = self._fixed_relaxed(mpc, data)
            if kept.solution.terminal_violation <= step.terminal_violation:
                return kept
        return self._take(t, best)

    def _best(self, t: float, state, reference, candidates, best=None, skip_fixed=False):
        """The best of ``best`` and the footstep QPs of the ``candidates`` (rank, plan, mode):
        feasible first, then the least violation of (29), the rank, the cost — as (key, plan,
        horizon, solution, mode), or None. ``skip_fixed``: plans without a footstep variable
        are not candidates."""
        for rank, plan, mode in candidates:
            hz = self.builder.build(plan, t)
            if skip_fixed and not hz.variables:
                continue
            try:
                step = self.stepper.solve(FootstepInput(state, reference, hz, self.force_offset))
            except MpcInfeasible:  # not even its least-violation QP: not a candidate
                continue
            key = (step.relaxed, step.terminal_violation, rank, step.cost)
            if best is None or key < best[0]:
                best = (key, plan, hz, step, mode)
        return best

    def _take(self, t: float, best) -> Decision:
        """Adopt the plan of a :meth:`_best` candidate, its landings moved to the QP's."""
        _, plan, hz, step, mode = best
        self.plan, self.changed = plan, True
        footsteps = dict(zip(hz.landing_phases(), step.footsteps, strict=True))
        self._move(t, footsteps)
        return Decision(step, mode, footsteps)

    def _timings(self, t: float):
        """(rank, plan) of the timings tried: the planned one (rank 0), then the swing in flight
        touching down sooner, on the grid of T from ``retime_lead`` after t on (rank 1): a step
        is retimed only when moving its landing point alone leaves the QP infeasible."""
        yield 0, self.plan
        i = self.plan.phase_index(t)
        phase = self.plan.phases[i]
        if phase.land is None or not phase.start < t or not self.adapt.retime:
            return
        end = t + max(self.adapt.retime_lead, self.adapt.freeze)
        end = t + self.period * np.ceil((end - t) / self.period - 1e-9)
        while end < phase.end - 1e-9:
            yield 1, self.plan.retimed(t, i, float(end))
            end += self.period

    def _holds(self, t: float):
        """The plans with the double support of t (or the next one) held longer, by multiples of
        T, each double support by at most ``hold_max`` in all: both soles stay down while the
        CoP between them brings the capture point back before the next lift-off."""
        i = self.plan.hold_phase(t)
        if i is None:
            return
        left = self.adapt.hold_max - self.plan.holds.get(i, 0.0)
        for k in range(1, int(np.floor(left / self.period + 1e-9)) + 1):
            yield self.plan.held(t, k * self.period)

    def _singles(self) -> list[float]:
        """Single supports of an inserted step [s]: the planned one, then (retiming allowed)
        shorter ones on the grid of T down to ``retime_lead``."""
        a, T = self.adapt, self.period
        shortest = T * np.ceil(max(a.retime_lead, a.freeze) / T - 1e-9)
        singles = [a.step_single_support]
        if a.retime:
            singles += list(np.arange(shortest, a.step_single_support - 1e-9, T))
        return singles

    def _steps_first(self, t: float):
        """Walking, in a double support: the plans with one step of the next single support's
        stance foot inserted first, each single support of :meth:`_singles`."""
        i = self.plan.phase_index(t)
        phases = self.plan.phases
        if not self.adapt.step_first or phases[i].support != "both" or i == len(phases) - 1:
            return
        swing = phases[i + 1].support
        if swing == "both":
            return
        for single in self._singles():
            yield self.plan.with_step_first(t, swing, float(single), self.adapt.step_double_support)

    def _fixed_relaxed(self, mpc: RobustMpc, data: MpcInput) -> Decision:
        if not self.relax:
            raise MpcInfeasible("MPC infeasible and no footstep left to move", "infeasible", None)
        mpc.on_infeasible = "relax"
        try:
            return Decision(mpc.solve(data), "relaxed", {})
        finally:
            mpc.on_infeasible = "fail"

    def _standing(self, t: float) -> bool:
        i = self.plan.phase_index(t)
        return i == len(self.plan.phases) - 1 and self.plan.phases[i].support == "both"

    def _cp_outside(self, t: float, state: np.ndarray) -> bool:
        capture_point = state[:, 0] + state[:, 1] / self.setup.omega
        return bool(self.plan.support_polygon(t).signed_distance(capture_point) < 0.0)

    def _insert(self, t: float, state, reference, fixed_solution, data) -> Decision:
        """Steps inserted from standing: either foot, each step's single support the planned
        one (rank 0) or shorter down to ``retime_lead`` (rank 1), on the grid of T."""
        a = self.adapt
        candidates = (
            (
                int(single != a.step_single_support),
                self.plan.with_steps(t, swing, float(single), a.step_double_support),
                "inserted",
            )
            for swing in ("left", "right")
            for single in self._singles()
        )
        best = self._best(t, state, reference, candidates)  # None: not even a relaxed one
        if best is None or best[3].relaxed:
            if fixed_solution is not None:  # stepping would not do better
                return Decision(fixed_solution, "fixed", {})
            kept = self._fixed_relaxed(self._fixed_mpc(), data)  # step only if that
            if best is None or kept.solution.terminal_violation <= best[3].terminal_violation:
                return kept  # violates (29) less
        return self._take(t, best)

    def _move(self, t: float, footsteps: dict) -> None:
        plan = self.plan.moved(t, footsteps)
        if plan is not self.plan:
            self.plan, self.changed = plan, True
