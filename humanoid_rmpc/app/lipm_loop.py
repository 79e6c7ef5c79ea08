"""The closed loop on the LIPM plant, a period at a time, with the per-tick log built once at the
end (``runner.run`` takes this path for the LIPM; a test checks it against tick by tick).

Per MPC period the loop does only what feeds back: the MPC solve from (x, propagated x_ref), and
the state and reference at the period's end in closed form (``sim.lipm_batch``). Each period's
start state, x_ref^0 and p_ref are kept; after the run every tick's state, CoPs, capture point
and tube gauge follow from them in a few array operations, and so does the fall check: the
first tick after which the capture point lies more than ``divergence`` outside the support
polygon ends the run there. (A cheap check on each period's end state stops the loop early once
the capture point is clearly gone, so a falling run does not go on to its end.)
"""

from __future__ import annotations

import numpy as np

from humanoid_rmpc.app.controller import ControllerSetup
from humanoid_rmpc.app.horizon import RunHorizons
from humanoid_rmpc.app.run_log import complete_log
from humanoid_rmpc.control.mpc import MpcInfeasible, RobustMpc
from humanoid_rmpc.errors import SolverError
from humanoid_rmpc.sim.disturbance import DisturbanceSchedule
from humanoid_rmpc.sim.lipm_batch import LipmBatch
from humanoid_rmpc.sim.lipm_plant import LipmPlant


def _support_rows(setup: ControllerSetup, phases: np.ndarray) -> list[tuple]:
    """Each period's support polygon (H, h) for the early stop."""
    return [(p.H, p.h) for p in (setup.plan.phases[int(i)].polygon for i in phases)]


def run_lipm(
    setup: ControllerSetup,
    plant: LipmPlant,
    mpc: RobustMpc,
    schedule: DisturbanceSchedule,
    state: np.ndarray,
    progress=None,
    keep_mpc_inputs: bool = False,
):
    """Returns (log, mpc log, stop reason, fell, fall time, kept MpcInputs)."""
    s = setup.scenario
    timing = s.timing
    tau, per = timing.tau, timing.ticks_per_mpc
    n_ticks = round(s.duration / tau)
    batch = LipmBatch(plant, setup.margins.gain, schedule.forces(0, n_ticks), per)
    K = batch.periods
    horizons = RunHorizons(setup, K)
    period_phases = horizons.phases[:K]
    support = _support_rows(setup, period_phases)
    cp_row = np.array([1.0, 1.0 / setup.omega])
    gone = plant.divergence  # [m] early stop: a supporting half-plane farther than this
    starts = np.empty((K, 2, 2))
    references = np.empty((K, 2, 2))
    cop_refs = np.empty((K, 2))
    solve_us = np.full(K, np.nan)
    relaxed = np.zeros(K, dtype=bool)
    N = timing.horizon
    cop_plan = np.full((K, N, 2), np.nan)  # [m] each period's p_ref^0..N−1
    cp_plan = np.full((K, N + 1, 2), np.nan)  # [m] and ξ_ref^0..N
    x, reference = state, state.copy()  # tracker.reset(x, c): x_ref = x, p_ref = c
    kept = []
    stop, done = "completed", K
    for k in range(K):
        data = horizons.mpc_input(k, x, reference)
        if keep_mpc_inputs:
            kept.append(data)
        try:
            solution = mpc.solve(data)
        except (MpcInfeasible, SolverError) as exc:
            stop, done = f"MPC failed at t = {k * timing.mpc_period:.3f} s ({exc.status})", k
            break
        solve_us[k] = solution.solve_time_us
        relaxed[k] = solution.relaxed
        cop_plan[k] = solution.cop_reference
        predicted = solution.predicted  # (N + 1, axis, [c, ċ])
        cp_plan[k] = predicted[:, :, 0] + predicted[:, :, 1] / setup.omega
        x_ref0, p_ref = solution.initial_reference, solution.cop_reference[0]
        starts[k], references[k], cop_refs[k] = x, x_ref0, p_ref
        x, reference = batch.end_of_period(k, x, x_ref0, p_ref)
        if progress is not None:
            progress(min((k + 1) * per, n_ticks), n_ticks)
        H, h = support[k]
        if (H @ (x @ cp_row) - h).max() > gone:
            done = k + 1
            break
    periods = done
    ticks = min(periods * per, n_ticks)
    states, refs, commands, cops, after = batch.series(
        starts[:periods], references[:periods], cop_refs[:periods], ticks
    )
    # Fall: the first tick after which ξ is more than `divergence` outside 𝒫 of its period.
    tick_phase = np.repeat(period_phases[:periods], per)[:ticks]
    fall = None
    for phase in np.unique(tick_phase):
        index = np.flatnonzero(tick_phase == phase)
        polygon = setup.plan.phases[int(phase)].polygon
        coarse = (after[index] @ polygon.H.T - polygon.h).max(axis=1) > 0.0
        if coarse.any():
            candidates = index[coarse]
            out = -polygon.signed_distance(after[candidates]) > plant.divergence
            if out.any():
                first = int(candidates[np.argmax(out)])
                fall = first if fall is None else min(fall, first)
    fell = fall is not None
    if fell:
        ticks = fall + 1
        periods = fall // per + 1
        stop = f"fell at t = {ticks * tau:.3f} s"
    if ticks:  # the plant ends after its last logged tick
        plant.finish(_state_after(batch, starts, references, cop_refs, ticks), cops[ticks - 1])
    plant.time, plant.fell = ticks * tau, fell
    log = {
        "time": np.arange(ticks) * tau,
        "com": states[:ticks, :, 0],
        "com_velocity": states[:ticks, :, 1],
        "cop_command": commands[:ticks],
        "cop": cops[:ticks],
        "push": batch.pushes[:ticks],
        "reference": refs[:ticks],
        "cop_reference": np.repeat(cop_refs[:periods], per, axis=0)[:ticks],
        "desired_cop": np.repeat(horizons.desired[:periods], per, axis=0)[:ticks],
        "phase": tick_phase[:ticks],
    }
    logged = done + 1 if stop.startswith("MPC failed") else periods  # a failed period: logged
    mpc_log = {
        "mpc_time": np.arange(logged) * timing.mpc_period,
        "mpc_solve_us": solve_us[:logged],
        "mpc_relaxed": relaxed[:logged],
        "mpc_cop_plan": cop_plan[:logged],
        "mpc_cp_plan": cp_plan[:logged],
        "mpc_force_offset": np.zeros((logged, 2)),  # nothing predicted in closed form
    }
    return complete_log(setup, log), mpc_log, stop, fell, (ticks * tau if fell else None), kept


def _state_after(batch, starts, references, cop_refs, ticks):
    """The plant state after tick ``ticks`` − 1."""
    k, i = divmod(ticks, batch.per)
    if i == 0:
        k, i = k - 1, batch.per
    ref = batch.ref_free[i] @ references[k].T
    ref = ref.T + cop_refs[k][:, None] * batch.ref_forced[i]
    err = (starts[k] - references[k]) @ batch.err_free[i].T + batch.err_pushed[k, i]
    return ref + err
