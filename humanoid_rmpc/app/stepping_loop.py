"""The closed loop with footstep adaptation (``[plan.adapt] enabled``), tick by tick on any plant.

Per period: the :class:`~humanoid_rmpc.app.stepping.FootstepAdapter` decides the MPC solution
and, when footsteps move, the plan; the plant's ticks then take their contact targets and support
polygon from the plan as it now is (a swing in flight follows its re-planned path). While the
plan is still the scenario's, the fixed QP gets exactly the input of a run without adaptation.
After the run the log's derived series (CoP margin, divergence) are computed against the final
plan: the soles where they actually were.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from humanoid_rmpc.app.controller import ControllerSetup, force_prediction
from humanoid_rmpc.app.horizon import RunHorizons, predicted_offset
from humanoid_rmpc.app.run_log import MPC_SERIES, period_rows
from humanoid_rmpc.app.stepping import FootstepAdapter
from humanoid_rmpc.control.mpc import MpcInfeasible
from humanoid_rmpc.errors import SolverError
from humanoid_rmpc.plan.footsteps import FootstepPlan

MODES = ("fixed", "adapted", "retimed", "inserted", "relaxed", "held")


@dataclass(frozen=True)
class Adaptation:
    """What adaptation did in a run."""

    planned: FootstepPlan  # the scenario's plan
    events: tuple  # (time [s], mode, {final plan phase: (2,) landing [m]}) per period it moved feet
    inserted_steps: int


def run_stepping(setup: ControllerSetup, loop, x, progress, keep_mpc_inputs):
    """Returns (log, mpc log, stop, fell, fall time, kept inputs, final setup, Adaptation)."""
    timing = setup.scenario.timing
    tracker = loop.tracker
    tracker.reset(x, x[:, 0])
    adapter = FootstepAdapter(setup)
    n_ticks, periods, per = loop.n_ticks, loop.periods, timing.ticks_per_mpc
    horizons = RunHorizons(setup, periods)
    predict = force_prediction(setup)
    # MPC_SERIES and the period's decision, an index into MODES
    mpc_log: dict[str, list] = {key: [] for key in (*MPC_SERIES, "mpc_mode")}
    events, kept = [], []
    stop, fell, fall_time = "completed", False, None
    for k in range(periods):
        first = k * per
        t = first * timing.tau
        data = None
        offset = predicted_offset(predict, loop.plant, t)
        if not adapter.changed:
            data = horizons.mpc_input(k, x, tracker.reference, offset)
        mpc_log["mpc_time"].append(t)
        try:
            decision = adapter.decide(t, x, tracker.reference, data, offset)
        except (MpcInfeasible, SolverError) as exc:
            mpc_log["mpc_mode"].append(0)
            period_rows(mpc_log, None, setup.omega, timing.horizon)
            stop = f"MPC failed at t = {t:.3f} s ({exc.status})"
            break
        solution = decision.solution
        if keep_mpc_inputs:
            kept.append((t, x.copy(), tracker.reference.copy(), decision.mode))
        mpc_log["mpc_mode"].append(MODES.index(decision.mode))
        period_rows(mpc_log, solution, setup.omega, timing.horizon)
        if decision.footsteps:  # by phase identity: an insertion moves later indices on
            ids = adapter.plan.ids
            events.append((t, decision.mode, {ids[p]: xy for p, xy in decision.footsteps.items()}))
        loop.plan = adapter.plan
        loop.beyond_w = decision.mode != "fixed"
        tracker.reset(
            solution.initial_reference, solution.cop_reference[0], solution.applied_offset
        )
        last = min(first + per, n_ticks)
        phase = adapter.plan.phase_index(t)
        x, fell, fall_time, ended = loop.period(x, first, last, phase, mpc_log)
        if progress is not None:
            progress(last, n_ticks)
        if ended is not None:
            stop = ended or stop
            break
    plan = adapter.plan
    tightened = tuple(adapter.builder.tightened(plan, i) for i in range(len(plan.phases)))
    final = replace(setup, plan=plan, tightened=tightened)
    loop.setup = final
    index = {phase_id: i for i, phase_id in enumerate(plan.ids)}
    events = [(t, mode, {index[p]: xy for p, xy in steps.items()}) for t, mode, steps in events]
    adaptation = Adaptation(setup.plan, tuple(events), plan.inserted)
    return loop.log(), mpc_log, stop, fell, fall_time, kept, final, adaptation
