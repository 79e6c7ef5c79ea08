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
    "push": (2,),  # [N]
    "phase": (),  # plan phase index
}
RECORDED = ("time", "com", "com_velocity", "cop", "cop_command", "push", "reference")


def complete_log(setup: ControllerSetup, log: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Add the derived series to a log holding RECORDED, cop_reference, desired_cop and phase
    per tick (any number of ticks, zero included)."""
    com, vel, ref, cop = log["com"], log["com_velocity"], log["reference"], log["cop"]
    n = len(com)
    log["capture_point"] = com + vel / setup.omega
    airborne = np.isnan(cop).any(axis=1)  # no foot on the ground: no CoP, counted as outside
    margin = np.full(n, -np.inf)
    phases = log["phase"]
    for phase in np.unique(phases):
        ticks = (phases == phase) & ~airborne
        if ticks.any():
            polygon = setup.plan.phases[int(phase)].polygon
            margin[ticks] = polygon.signed_distance(cop[ticks])
    log["support_margin"] = margin
    errors = np.stack([com - ref[:, :, 0], vel - ref[:, :, 1]], axis=-1)
    log["tube_gauge"] = setup.margins.tube_gauges(errors) if n else np.zeros(0)
    for key, shape in TICK_SERIES.items():
        if key not in log or len(log[key]) == 0:
            log[key] = np.zeros((0, *shape))
    return log
