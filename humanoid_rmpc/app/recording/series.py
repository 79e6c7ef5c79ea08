"""The time-series panels of the recording: per axis the paper's figure, the tube gauge, the CoP
margin, solve times, the push, per-foot contact wrenches, joint positions and torques.

:func:`style_series` logs the static styling once; :func:`log_series` sends the values of a
piece of the run log (the whole log, or one MPC period while streaming)."""

from __future__ import annotations

import numpy as np
import rerun as rr

from humanoid_rmpc.app.palette import rgb
from humanoid_rmpc.app.plot import axis_bounds
from humanoid_rmpc.app.recording.columns import send_scalars, style_scalars

AXES = {"y": 1, "x": 0}  # entity name -> world axis; lateral first, as in the paper's figures
# Per-axis series of the paper's figures: entity name -> (legend, palette colour, step).
AXIS_SERIES = {
    "support_min": ("support 𝒫 min", "support", True),
    "support_max": ("support 𝒫 max", "support", True),
    "tightened_min": ("𝒫 ⊖ 𝒩 ⊖ KZ min", "tightened", True),
    "tightened_max": ("𝒫 ⊖ 𝒩 ⊖ KZ max", "tightened", True),
    "desired_cop": ("desired p_d", "desired_cop", True),
    "cop_reference": ("reference CoP p_ref", "cop_reference", True),
    "cop_command": ("commanded CoP p (10)", "cop_command", False),
    "cop": ("{kind} CoP", "cop", False),
    "reference_cp": ("reference CP ξ_ref", "reference_cp", False),
    "capture_point": ("CP ξ", "capture_point", False),
}
WRENCH = ("f_x [N]", "f_y [N]", "f_z [N]", "τ_z about the foot CoP [N·m]")
SIDES = ("left", "right")


def style_series(
    rec: rr.RecordingStream, full_body: bool, joint_names: tuple[str, ...] | None
) -> None:
    measured = "measured" if full_body else "applied"
    for name in AXES:
        for key, (legend, color, step) in AXIS_SERIES.items():
            label = legend.format(kind=measured)
            style_scalars(rec, f"plots/{name}/{key}", label, rgb(color), step)
    style_scalars(rec, "plots/tracking/tube_gauge", "tube gauge", rgb("tube_gauge"))
    style_scalars(rec, "plots/tracking/limit", "Z boundary", rgb("limit"))
    style_scalars(rec, "plots/support_margin/cop", "CoP margin to 𝒫", rgb("cop"))
    style_scalars(rec, "plots/solver/mpc_solve_us", "MPC QP [µs]", rgb("mpc_solve"))
    rec.log(
        "plots/solver/mpc_relaxed",
        rr.SeriesPoints(names="relaxed MPC solve", colors=rgb("relaxed"), markers="cross"),
        static=True,
        strict=True,
    )
    for key in ("x", "y", "norm"):
        style_scalars(rec, f"plots/push/{key}", f"push f_{key} [N]", rgb(f"push_{key}"))
    for key in ("x", "y"):  # [mpc] force_prediction: logged only when something was predicted
        label = f"predicted f_{key} beyond W [N]"
        style_scalars(rec, f"plots/push/predicted_{key}", label, rgb(f"predicted_{key}"), True)
    if not full_body:
        return
    style_scalars(rec, "plots/solver/wbc_solve_us", "whole-body QP [µs]", rgb("wbc_solve"))
    for side in SIDES:
        names = [f"{side} {w}" for w in WRENCH]
        style_scalars(rec, f"plots/contacts/{side}", names, [rgb(side)] * 4)
    if joint_names is not None:
        colors = [_hue(i / len(joint_names)) for i in range(len(joint_names))]
        style_scalars(rec, "plots/joints/position", list(joint_names), colors, width=1.0)
        style_scalars(rec, "plots/joints/torque", list(joint_names), colors, width=1.0)


def _hue(h: float) -> tuple[int, int, int]:
    """A saturated colour of hue h ∈ [0, 1) (one per joint)."""
    import colorsys

    r, g, b = colorsys.hsv_to_rgb(h, 0.75, 0.95)
    return round(255 * r), round(255 * g), round(255 * b)


def log_series(rec: rr.RecordingStream, setup, log: dict, mpc: dict) -> None:
    """The values of a piece of the run log: ``log`` per tick, ``mpc`` per MPC period."""
    t = log["time"]
    phases = log["phase"].astype(int)
    reference_cp = log["reference"][:, :, 0] + log["reference"][:, :, 1] / setup.omega
    for name, axis in AXES.items():
        support = axis_bounds(setup.plan.polygons(), axis)[phases]
        tight = axis_bounds(setup.tightened, axis)[phases]
        values = {
            "support_min": support[:, 0],
            "support_max": support[:, 1],
            "tightened_min": tight[:, 0],
            "tightened_max": tight[:, 1],
            "desired_cop": log["desired_cop"][:, axis],
            "cop_reference": log["cop_reference"][:, axis],
            "cop_command": log["cop_command"][:, axis],
            "cop": log["cop"][:, axis],
            "reference_cp": reference_cp[:, axis],
            "capture_point": log["capture_point"][:, axis],
        }
        for key in AXIS_SERIES:
            send_scalars(rec, f"plots/{name}/{key}", t, values[key])
    send_scalars(rec, "plots/tracking/tube_gauge", t, log["tube_gauge"])
    send_scalars(rec, "plots/support_margin/cop", t, log["support_margin"])
    mpc_t, solve = np.asarray(mpc["mpc_time"]), np.asarray(mpc["mpc_solve_us"], dtype=float)
    send_scalars(rec, "plots/solver/mpc_solve_us", mpc_t, solve)
    relaxed = np.asarray(mpc["mpc_relaxed"]).astype(bool)
    if relaxed.any():
        send_scalars(rec, "plots/solver/mpc_relaxed", mpc_t[relaxed], np.nan_to_num(solve[relaxed]))
    wbc = log.get("wbc_solve_us")
    if wbc is not None and len(wbc) == len(t):
        send_scalars(rec, "plots/solver/wbc_solve_us", t, wbc)
    push = log["push"]
    for key, values in (("x", push[:, 0]), ("y", push[:, 1]), ("norm", np.hypot(*push.T))):
        send_scalars(rec, f"plots/push/{key}", t, values)
    offset = np.asarray(mpc.get("mpc_force_offset", np.zeros((0, 2))), dtype=float).reshape(-1, 2)
    if offset.any():  # the force the MPC predicted, −mω² v̂_b, per period
        predicted = offset * -(setup.scenario.robot.mass * setup.omega**2)
        for axis, key in enumerate(("x", "y")):
            send_scalars(rec, f"plots/push/predicted_{key}", mpc_t, predicted[:, axis])
    if "sole_force" in log:
        for i, side in enumerate(SIDES):
            wrench = np.column_stack([log["sole_force"][:, i], log["sole_moment_z"][:, i]])
            send_scalars(rec, f"plots/contacts/{side}", t, wrench)
    if "joint_positions" in log:
        send_scalars(rec, "plots/joints/position", t, log["joint_positions"])
        send_scalars(rec, "plots/joints/torque", t, log["joint_torques"])
