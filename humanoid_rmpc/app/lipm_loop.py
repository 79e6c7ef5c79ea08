"""The closed loop on the LIPM plant, a period at a time, with the per-tick log built once at the
end (``runner.run`` takes this path for the LIPM; a test checks it against tick by tick).

Per MPC period the loop does only what feeds back: the MPC solve from (x, propagated x_ref), its
QPs' state-independent parts prepared for the whole run (``control.mpc_planned``), and the state
and reference at the period's end in closed form (``sim.lipm_batch``). Each period's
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
from humanoid_rmpc.control.mpc_planned import PlannedMpc, PlannedRun
from humanoid_rmpc.control.qp import QpInfeasible
from humanoid_rmpc.errors import SolverError
from humanoid_rmpc.sim.disturbance import DisturbanceSchedule
from humanoid_rmpc.sim.lipm_batch import LipmBatch
from humanoid_rmpc.sim.lipm_plant import LipmPlant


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
    support = setup.support_stack.polygons  # phase i's support polygon: support[i]
    gone = plant.divergence  # [m] early stop: a supporting half-plane farther than this
    starts = np.empty((K, 4))  # per period: x^0 flattened (c_x, ċ_x, c_y, ċ_y)
    outputs = np.empty((K, 14))  # and p_ref^0, x_ref^0 and the period's end (_fused)
    solve_us = np.full(K, np.nan)
    relaxed = np.zeros(K, dtype=bool)
    N = timing.horizon
    plan = PlannedRun(mpc.formulation, setup.tightened, horizons.phases, horizons.desired, K)
    planned = PlannedMpc(mpc, plan)
    open_loop = planned.open_loop
    fused = [_fused(planned, *batch.end_maps(k)) for k in sorted({0, K - 1}) if K]
    fused_of = [fused[0]] * (K - 1) + [fused[-1]] if K else []  # the last may be shorter
    end_pushes = batch.end_pushes
    capture = np.kron(np.eye(2), [1.0, 1.0 / setup.omega])  # (2, 4): ξ of a flat state
    x = state.ravel().copy()  # tracker.reset(x, c): x_ref = x, p_ref = c
    reference = x.copy()
    kept = []
    stop, done = "completed", K
    for k in range(K):
        if keep_mpc_inputs:
            kept.append(horizons.mpc_input(k, x.reshape(2, 2), reference.reshape(2, 2)))
        M_u, M_x0, M_x, M_y, X = fused_of[k]
        try:
            try:
                result = planned.solve(k, reference if open_loop else x)
            except QpInfeasible as exc:  # relaxed (or MpcInfeasible, as RobustMpc.solve)
                data = horizons.mpc_input(k, x.reshape(2, 2), reference.reshape(2, 2))
                solution = planned.relax(k, data, exc)
                out = _first_outputs(solution) @ M_y
                out += x @ X
                solve_us[k], relaxed[k] = solution.solve_time_us, True
            else:
                out = result.z @ M_u
                if open_loop:
                    out += reference @ M_x0
                    out += x @ X
                else:
                    out += x @ M_x
                solve_us[k] = result.solve_time_us
        except (MpcInfeasible, SolverError) as exc:
            stop, done = f"MPC failed at t = {k * timing.mpc_period:.3f} s ({exc.status})", k
            break
        starts[k], outputs[k] = x, out
        reference = out[6:10]
        x = out[10:] + end_pushes[k]
        if progress is not None:
            progress(min((k + 1) * per, n_ticks), n_ticks)
        polygon = support[period_phases[k]]
        if (polygon.H @ (capture @ x) - polygon.h).max() > gone:
            done = k + 1
            break
    periods = done
    starts = starts.reshape(K, 2, 2)
    references = outputs[:, 2:6].reshape(K, 2, 2)
    cop_refs = outputs[:, :2]
    ticks = min(periods * per, n_ticks)
    states, refs, commands, cops, after = batch.series(
        starts[:periods], references[:periods], cop_refs[:periods], ticks
    )
    # Fall: the first tick after which ξ is more than `divergence` outside 𝒫 of its period.
    tick_phase = np.repeat(period_phases[:periods], per)[:ticks]
    fall = setup.support_stack.first_beyond(after, tick_phase, plant.divergence)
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
    cop_plan = np.full((logged, N, 2), np.nan)  # [m] each period's p_ref^0..N−1
    cp_plan = np.full((logged, N + 1, 2), np.nan)  # [m] and ξ_ref^0..N
    solved = min(logged, done)
    planned_cops, predicted = planned.plans(solved)  # predicted: (·, N + 1, axis, [c, ċ])
    cop_plan[:solved] = planned_cops
    cp_plan[:solved] = predicted[..., 0] + predicted[..., 1] / setup.omega
    mpc_log = {
        "mpc_time": np.arange(logged) * timing.mpc_period,
        "mpc_solve_us": solve_us[:logged],
        "mpc_relaxed": relaxed[:logged],
        "mpc_cop_plan": cop_plan,
        "mpc_cp_plan": cp_plan,
        "mpc_force_offset": np.zeros((logged, 2)),  # nothing predicted in closed form
    }
    return complete_log(setup, log), mpc_log, stop, fell, (ticks * tau if fell else None), kept


def _fused(planned: PlannedMpc, ref_map, forced, err_map) -> tuple:
    """A period's outputs o = (p_ref^0 (2), x_ref^0 (4), x_ref and x at the period's end less
    the pushes' part (4 + 4)), affine in the QP's u, x^0 and the start state x (flattened
    (c_x, ċ_x, c_y, ċ_y)): o = u M_u + x^0 M_x0 + x X (CL, RCL: x^0 = x, o = u M_u + x M_x);
    from the first outputs y (p, c, ċ of x then of y: PlannedMpc's) o = y M_y + x X."""
    M_y, X = np.zeros((6, 14)), np.zeros((4, 14))
    for a in range(2):
        p, xr = 3 * a, slice(3 * a + 1, 3 * a + 3)
        ref, end = slice(6 + 2 * a, 8 + 2 * a), slice(10 + 2 * a, 12 + 2 * a)
        M_y[p, a] = 1.0
        M_y[xr, 2 + 2 * a : 4 + 2 * a] = np.eye(2)
        M_y[xr, ref] = ref_map  # x_ref^n = x_ref^0 A^n + p_ref F_n
        M_y[p, ref] = forced
        M_y[:, end] = M_y[:, ref]  # x^n = x_ref^n + (x − x_ref^0) A_cl^n (+ the pushes)
        M_y[xr, end] -= err_map
        X[2 * a : 2 * a + 2, end] = err_map
    M_u, M_x0 = planned.output_u @ M_y, planned.output_x0 @ M_y
    return M_u, M_x0, M_x0 + X, M_y, X


def _first_outputs(solution) -> np.ndarray:
    """y (6,) = (p_ref^0, c_ref^0, ċ_ref^0) of x then of y, of an MpcSolution."""
    p, x = solution.cop_reference[0], solution.initial_reference
    return np.array([p[0], x[0, 0], x[0, 1], p[1], x[1, 0], x[1, 1]])


def _state_after(batch, starts, references, cop_refs, ticks):
    """The plant state after tick ``ticks`` − 1."""
    k, i = divmod(ticks, batch.per)
    if i == 0:
        k, i = k - 1, batch.per
    ref = batch.ref_free[i] @ references[k].T
    ref = ref.T + cop_refs[k][:, None] * batch.ref_forced[i]
    err = (starts[k] - references[k]) @ batch.err_free[i].T + batch.err_pushed[k, i]
    return ref + err
