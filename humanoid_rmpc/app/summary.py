"""The summary JSON of a run and the exit code derived from it.

Exit codes: 0 the run completed and the CoP never left the support polygon; 1 it failed (fell,
diverged, the CoP left 𝒫 beyond the plant's contact tolerance, the MPC failed, or the simulation
blew up); 2 bad input.

The summary is strict JSON: a quantity that does not exist or is not finite is ``null``, never
``NaN`` or ``Infinity`` (the README says what null means for each key).
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np

from humanoid_rmpc.app.runner import RunResult

# The LIPM applies the commanded CoP exactly, so its CoP can only leave 𝒫 by the MPC's QP primal
# tolerance (DAQP: 1e-6 on rows in metres; a worst-case constant v puts the CoP exactly on the edge
# of 𝒫 in exact arithmetic). The humanoid's CoP is measured from MuJoCo contact forces at the
# sole-corner spheres: trusted to one sphere radius (tests/test_humanoid_scenarios.py says why).
COP_TOLERANCE = {"lipm": 1e-6, "humanoid": 5e-3}  # [m]


def _stats(values: np.ndarray) -> dict[str, float | None]:
    values = values[np.isfinite(values)] if values.size else values
    if values.size == 0:
        return {"median": None, "p99": None}
    return {
        "median": float(np.median(values)),
        "p99": float(np.percentile(values, 99)),
    }


def summarize(result: RunResult) -> dict:
    s = result.setup.scenario
    log = result.log
    duration = float(len(log["time"]) * s.timing.tau)
    margin = float(np.min(log["support_margin"])) if log["support_margin"].size else None
    pushes = log["push"] if log["push"].size else np.zeros((0, 2))
    magnitudes = np.linalg.norm(pushes, axis=1) if pushes.size else np.zeros(0)
    changes = np.count_nonzero(np.any(np.diff(pushes, axis=0, prepend=0.0) != 0.0, axis=1))
    relaxed = log["mpc_relaxed"].astype(bool) if log["mpc_relaxed"].size else np.zeros(0, bool)
    failed = log["mpc_failed"].astype(bool) if log["mpc_failed"].size else np.zeros(0, bool)
    kz = result.setup.margins.control_margin()
    summary = {
        "scenario": s.name,
        "scheme": s.mpc.scheme,
        "plant": s.plant.kind,
        "duration_s": duration,
        "completed": bool(result.completed),
        "fell": bool(result.fell),
        "fall_time_s": result.fall_time,
        "diverged": result.diverged_time is not None,
        "diverged_time_s": result.diverged_time,
        "stop_reason": result.stop_reason,
        "cop_min_margin_m": margin,
        "cop_inside": bool(margin is not None and margin >= -COP_TOLERANCE[s.plant.kind]),
        "tube_max_gauge": float(np.max(log["tube_gauge"])) if log["tube_gauge"].size else None,
        "cp_final_m": log["capture_point"][-1].tolist() if len(log["capture_point"]) else None,
        "mpc_solves": int(len(log["mpc_time"])),
        "mpc_failures": int(np.count_nonzero(relaxed | failed)),
        "mpc_relaxed": int(np.count_nonzero(relaxed)),
        "mpc_solver": s.mpc.solver,
        "mpc_solve_us": _stats(log["mpc_solve_us"]),
        "pushes": {
            "count": int(changes),
            "max_n": float(np.max(magnitudes)) if magnitudes.size else 0.0,
        },
        "margins": {
            "k": result.setup.margins.k,
            "kz_y_m": [-kz.support(np.array([0.0, -1.0])), kz.support(np.array([0.0, 1.0]))],
            "f_max_n": result.setup.push_limit,
        },
        "wall_s": result.wall_time,
        "realtime_factor": duration / result.wall_time if result.wall_time > 0 else None,
    }
    if result.adaptation is not None:
        summary["adaptation"] = adaptation_summary(result)
    for key in ("wbc_solve_us", "plant_tick_us"):
        if key in log and log[key].size:
            summary[key] = _stats(log[key])
    if "wbc_failed_solves" in log and log["wbc_failed_solves"].size:
        summary["wbc_failures"] = int(log["wbc_failed_solves"][-1])
    if "wbc_recovering" in log:  # [s] of ticks the whole-body QP recovered (beyond W)
        summary["wbc_recovery_s"] = float(np.count_nonzero(log["wbc_recovering"]) * s.timing.tau)
    return strict(summary)


def adaptation_summary(result: RunResult) -> dict:
    """What footstep adaptation did: MPC periods per decision, steps inserted, landings moved
    (against the scenario's plan: the same phase, or an inserted step)."""
    from humanoid_rmpc.app.stepping_loop import MODES

    modes = result.log["mpc_mode"].astype(int)
    counts = {f"{mode}_periods": int(np.count_nonzero(modes == i)) for i, mode in enumerate(MODES)}
    planned, plan = result.adaptation.planned.phases, result.setup.plan
    pairs = [  # (planned phase, the phase it became), inserted phases left out
        (planned[k], phase)
        for i, phase in enumerate(plan.phases)
        if (k := plan.origin(i, len(planned))) is not None
    ]
    shifts = [
        float(np.hypot(a.land.x - b.land.x, a.land.y - b.land.y))
        for a, b in pairs
        if a.land is not None and b.land is not None
    ]
    moved = [d for d in shifts if d > 1e-9]
    retimed = sum(
        1
        for a, b in pairs
        if a.land is not None and abs((a.end - a.start) - (b.end - b.start)) > 1e-9
    )
    decided = {phase for _, _, footsteps in result.adaptation.events for phase in footsteps}
    return {
        **counts,
        "inserted_steps": result.adaptation.inserted_steps,
        "steps_decided": len(decided),  # steps whose landing the footstep QP chose
        "landings_moved": len(moved),  # landings off the plan (later ones keep their strides)
        "steps_retimed": retimed,
        "double_supports_held": len(plan.holds),  # each entry held by at least one period T
        "held_s": float(sum(plan.holds.values())),  # [s] the double supports lasted longer
        "max_landing_shift_m": max(moved, default=0.0),
    }


def strict(value):
    """``value`` with every non-finite float (NaN, ±inf) replaced by None, recursively."""
    if isinstance(value, dict):
        return {k: strict(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [strict(v) for v in value]
    if isinstance(value, float | np.floating):
        return float(value) if np.isfinite(value) else None
    return value


def exit_code(summary: dict) -> int:
    ok = (
        summary["completed"]
        and not summary["fell"]
        and not summary.get("diverged", False)
        and summary["cop_inside"]
    )
    return 0 if ok else 1


def write_json_atomic(path: Path, data: dict) -> None:
    """Write ``data`` to ``path`` through a temporary file: nothing half-written on failure."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(data, f, indent=2, allow_nan=False)
            f.write("\n")
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # a normal file's mode, not mkstemp's private 0600
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
