"""A run's per-tick log: the series every plant path records, and those derived from them once,
over the whole run (capture point, CoP margin to 𝒫, tube gauge)."""

from __future__ import annotations

import numpy as np

from humanoid_rmpc.app.controller import ControllerSetup

# Per-tick series of a run's log, with their shapes per tick.
TICK_SERIES = {
    "time": (),  # [s]
    "com": (2,),  # [m]
    "com_velocity": (2,),  # [m/s]
    "capture_point": (2,),  # ξ [m]
    "cop": (2,),  # measured (humanoid) / applied (LIPM) CoP [m]
    "cop_command": (2,),  # tracking-law CoP p [m]
    "cop_reference": (2,),  # p_ref [m]
    "reference": (2, 2),  # x_ref per axis [c, ċ]
    "desired_cop": (2,),  # p_d [m]
    "support_margin": (),  # signed distance of the CoP to 𝒫 [m], > 0 inside
    "tube_gauge": (),  # gauge of x − x_ref w.r.t. Z [-], ≤ 1 inside the tube
    "push": (2,),  # [N] scheduled, plus any push an observer measured (the viewer's drag)
    "phase": (),  # plan phase index
}
RECORDED = ("time", "com", "com_velocity", "cop", "cop_command", "push", "reference")
# Per MPC period (index mpc_time): the QP's solve time, whether (29) was relaxed, its plan over
# the horizon: p_ref^0..N−1 and ξ_ref^0..N of the predicted x_ref^j (NaN when it failed), and
# the predicted force's CoP-equivalent offset v̂_b [m] of its step 0 (``[mpc]
# force_prediction``; zero when nothing was predicted).
MPC_SERIES = (
    "mpc_time",
    "mpc_solve_us",
    "mpc_relaxed",
    "mpc_cop_plan",
    "mpc_cp_plan",
    "mpc_force_offset",
)


def period_rows(mpc_log: dict[str, list], solution, omega: float, N: int) -> None:
    """Append one period's MPC_SERIES but ``mpc_time``: solve time, relaxation and plan of an
    ``MpcSolution``, or NaN, False and NaN plans when the period's MPC failed (None)."""
    if solution is None:
        mpc_log["mpc_solve_us"].append(np.nan)
        mpc_log["mpc_relaxed"].append(False)
    else:
        mpc_log["mpc_solve_us"].append(solution.solve_time_us)
        mpc_log["mpc_relaxed"].append(solution.relaxed)
    offset = None if solution is None else solution.applied_offset
    mpc_log["mpc_force_offset"].append(np.zeros(2) if offset is None else offset.copy())
    plan_rows(mpc_log, solution, omega, N)


def plan_rows(mpc_log: dict[str, list], solution, omega: float, N: int) -> None:
    """Append one period's MPC plan (an ``MpcSolution``, or None when it failed): p_ref^j
    (N, 2) and ξ_ref^j = c + ċ/ω (N + 1, 2) [m]."""
    if solution is None:
        mpc_log["mpc_cop_plan"].append(np.full((N, 2), np.nan))
        mpc_log["mpc_cp_plan"].append(np.full((N + 1, 2), np.nan))
        return
    mpc_log["mpc_cop_plan"].append(solution.cop_reference.copy())
    predicted = solution.predicted  # (N + 1, axis, [c, ċ])
    mpc_log["mpc_cp_plan"].append(predicted[:, :, 0] + predicted[:, :, 1] / omega)


def complete_log(setup: ControllerSetup, log: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Add the derived series to a log holding RECORDED, cop_reference, desired_cop and phase
    per tick (any number of ticks, zero included)."""
    com, vel, ref, cop = log["com"], log["com_velocity"], log["reference"], log["cop"]
    n = len(com)
    log["capture_point"] = com + vel / setup.omega
    airborne = np.isnan(cop).any(axis=1)  # no foot on the ground: no CoP, counted as outside
    margin = np.full(n, -np.inf)
    grounded = ~airborne
    if grounded.any():
        phases = log["phase"].astype(np.intp)
        margin[grounded] = setup.support_stack.margins(cop[grounded], phases[grounded])
    log["support_margin"] = margin
    errors = np.stack([com - ref[:, :, 0], vel - ref[:, :, 1]], axis=-1)
    log["tube_gauge"] = setup.margins.tube_gauges(errors) if n else np.zeros(0)
    for key, shape in TICK_SERIES.items():
        if key not in log or len(log[key]) == 0:
            log[key] = np.zeros((0, *shape))
    return log
