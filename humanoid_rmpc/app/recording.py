"""The Rerun recording of a run (``humanoid-rmpc run ... --rrd PATH``), written for rerun-sdk 0.41.

Every rerun call of the package lives in this module (the SDK's API moves between versions). One
dedicated :class:`rerun.RecordingStream` per recording writes straight to the file (no viewer, no
network), so recordings made in parallel never mix. Styling is logged once as static data; every
time series is sent as columns on the ``sim_time`` timeline (a duration), one ``send_columns`` per
entity — never one call per tick.

Entity tree (metres, world frame x forward, y left, z up):

    run                          text: scenario, scheme, plant, outcome, scales
    world                        view coordinates
    world/footsteps              every sole rectangle of the plan as run (static)
    world/footsteps_planned      with footstep adaptation: the scenario's planned landings (static)
    world/landings               ... each landing point the footstep QP chose, when it chose it
    world/sole_targets/{left,right}  ... both sole targets every tick (retargeted swings)
    world/support                𝒫 of the current plan phase, on the ground (at phase changes)
    world/tightened              𝒫 ⊖ 𝒩 ⊖ KZ (19) of the current phase
    world/com                    CoM at z = com_height (every tick)
    world/capture_point          ξ = c + ċ/ω on the ground
    world/cop                    measured (humanoid) / applied (LIPM) CoP
    world/cop_reference          p_ref
    world/tube                   [1 ω⁻¹]Z, the tube's CP projection (static), moved to ξ_ref
    world/push                   the push f as an arrow at the CoM, PUSH_SCALE m per N, while f ≠ 0
    world/robot/<body>           the body's world pose at ROBOT_RATE (when the log has qpos)
    world/robot/<body>/<geom>    the body's MuJoCo geoms in the body frame (static)
    plots/{y,x}/<series>         the paper's figures per axis: CP, CoP, desired, bounds
    plots/tracking/{tube_gauge,limit}    gauge of x − x_ref with respect to Z, ≤ 1 inside the tube
    plots/support_margin/cop     signed distance of the CoP to 𝒫 [m], > 0 inside
    plots/solver/{mpc_solve_us,mpc_relaxed,wbc_solve_us}  [µs]
    plots/push/{x,y,norm}        [N]
"""

from __future__ import annotations

import os
import uuid
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from humanoid_rmpc.app.plot import axis_bounds
from humanoid_rmpc.app.recording_robot import ROBOT_RATE, log_robot
from humanoid_rmpc.app.runner import RunResult
from humanoid_rmpc.plan.footsteps import OTHER, FootPose, sole_polygon
from humanoid_rmpc.theory.sets import Polytope

if TYPE_CHECKING:
    from humanoid_rmpc.robot.model import RobotModel

TIMELINE = "sim_time"
APPLICATION_ID = "humanoid_rmpc"
PUSH_SCALE = 0.01  # [m/N] push arrow length per newton
AXES = {"y": 1, "x": 0}  # entity name -> world axis; lateral first, as in the paper's figures

COLORS = {
    "capture_point": (255, 140, 0),
    "reference_cp": (255, 215, 0),
    "cop": (30, 144, 255),
    "cop_command": (135, 206, 250),
    "cop_reference": (0, 206, 209),
    "desired_cop": (50, 205, 50),
    "support": (170, 170, 170),
    "tightened": (0, 170, 0),
    "com": (186, 85, 211),
    "push": (220, 20, 60),
    "planned": (150, 150, 150),
    "left": (90, 140, 255),
    "right": (255, 110, 110),
}
# Per-axis series of the paper's figures: entity name -> (legend, colour, piecewise constant).
AXIS_SERIES = {
    "support_min": ("support 𝒫 min", "support", True),
    "support_max": ("support 𝒫 max", "support", True),
    "tightened_min": ("𝒫 ⊖ 𝒩 ⊖ KZ min", "tightened", True),
    "tightened_max": ("𝒫 ⊖ 𝒩 ⊖ KZ max", "tightened", True),
    "desired_cop": ("desired p_d", "desired_cop", True),
    "cop_reference": ("reference CoP p_ref", "cop_reference", True),
    "cop_command": ("CoP command p", "cop_command", False),
    "cop": ("CoP ({kind})", "cop", False),
    "reference_cp": ("reference CP ξ_ref", "reference_cp", False),
    "capture_point": ("CP ξ", "capture_point", False),
}


def _durations(seconds: np.ndarray) -> rr.TimeColumn:
    """The ``sim_time`` column of times [s], rounded to the nanosecond (not truncated)."""
    ns = np.round(np.asarray(seconds, dtype=float) * 1e9).astype(np.int64)
    return rr.TimeColumn(TIMELINE, duration=ns.astype("timedelta64[ns]"))


def _ground(xy: np.ndarray, z: float = 0.0) -> np.ndarray:
    """(n, 2) horizontal positions [m] lifted to (n, 3) at height z [m]."""
    xy = np.asarray(xy, dtype=float)
    return np.column_stack([xy, np.full(len(xy), z)])


def _ring(polygon: Polytope) -> np.ndarray:
    """The closed outline (m + 1, 3) of a 2-D polygon on the ground."""
    v = polygon.vertices()
    return _ground(np.vstack([v, v[:1]]))


def _send_points(rec: rr.RecordingStream, path: str, times: np.ndarray, xyz: np.ndarray) -> None:
    """One point per time; rows with a non-finite coordinate (no measurement) are left empty."""
    ok = np.all(np.isfinite(xyz), axis=1)
    if not ok.any():
        return
    columns = rr.Points3D.columns(positions=xyz[ok]).partition(ok.astype(int))
    rec.send_columns(path, indexes=[_durations(times)], columns=columns, strict=True)


def _send_scalars(
    rec: rr.RecordingStream,
    path: str,
    times: np.ndarray,
    values: np.ndarray,
    name: str,
    color: tuple[int, int, int],
    step: bool = False,
) -> None:
    """A styled time series; non-finite samples are dropped."""
    style = rr.SeriesLines(
        names=name,
        colors=color,
        widths=1.5,
        interpolation_mode="StepAfter" if step else None,
    )
    rec.log(path, style, static=True, strict=True)
    values = np.asarray(values, dtype=float)
    ok = np.isfinite(values)
    if ok.any():
        rec.send_columns(
            path,
            indexes=[_durations(times[ok])],
            columns=rr.Scalars.columns(scalars=values[ok]),
            strict=True,
        )


def cp_tube(result: RunResult) -> Polytope:
    """[1 ω⁻¹]Z: the set of CP errors ξ − ξ_ref of states in the tube Z (15) [m]. With
    δ_a = G [w1_a, w2_a] and w1, w2 ∈ W, it is g1·W ⊕ g2·W with g = [1, ω⁻¹] G."""
    margins = result.setup.margins
    g = np.array([1.0, 1.0 / result.setup.omega]) @ margins.tube_generators
    tube = Polytope.from_vertices(np.zeros((1, 2)))
    for gain in g:
        if abs(gain) > 1e-12:
            tube = tube.minkowski_sum(margins.tube_set.linear_map(gain * np.eye(2)))
    return tube


def log_plan(rec: rr.RecordingStream, result: RunResult) -> None:
    """Static: the view coordinates, every planned sole, the tube outline."""
    plan = result.setup.plan
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True, strict=True)
    soles: dict[tuple, tuple[str, FootPose]] = {}  # distinct (side, pose), in plan order
    for phase in plan.phases:
        poses = list(phase.feet.items())
        if phase.land is not None:
            poses.append((OTHER[phase.support], phase.land))
        for side, pose in poses:
            key = (side, round(pose.x, 9), round(pose.y, 9), round(pose.yaw, 9))
            soles.setdefault(key, (side, pose))
    strips = [_ring(sole_polygon(p, plan.foot_length, plan.foot_width)) for _, p in soles.values()]
    colors = [COLORS[side] for side, _ in soles.values()]
    rec.log(
        "world/footsteps",
        rr.LineStrips3D(strips, colors=colors, radii=rr.Radius.ui_points(1.0)),
        static=True,
        strict=True,
    )
    rec.log(
        "world/tube",
        rr.LineStrips3D([_ring(cp_tube(result))], colors=COLORS["reference_cp"], radii=0.0005),
        static=True,
        strict=True,
    )


def log_ground(rec: rr.RecordingStream, result: RunResult) -> None:
    """The per-tick ground items: polygons at phase changes, points, tube, push arrow."""
    log, setup = result.log, result.setup
    t = log["time"]
    if len(t) == 0:
        return
    phases = log["phase"].astype(int)
    changes = np.flatnonzero(np.diff(phases, prepend=-1) != 0)
    for path, polygons, color in (
        ("world/support", setup.plan.polygons(), COLORS["support"]),
        ("world/tightened", setup.tightened, COLORS["tightened"]),
    ):
        rec.log(
            path, rr.LineStrips3D.from_fields(colors=color, radii=0.002), static=True, strict=True
        )
        strips = [_ring(polygons[phases[k]]) for k in changes]
        rec.send_columns(
            path,
            indexes=[_durations(t[changes])],
            columns=rr.LineStrips3D.columns(strips=strips),
            strict=True,
        )
    com_height = setup.scenario.robot.com_height  # [m]
    com = _ground(log["com"], com_height)
    reference_cp = log["reference"][:, :, 0] + log["reference"][:, :, 1] / setup.omega
    for path, xyz, radius in (
        ("world/com", com, 0.02),
        ("world/capture_point", _ground(log["capture_point"]), 0.012),
        ("world/cop", _ground(log["cop"]), 0.012),
        ("world/cop_reference", _ground(log["cop_reference"]), 0.008),
    ):
        color = COLORS[path.split("/")[-1]]
        rec.log(path, rr.Points3D.from_fields(colors=color, radii=radius), static=True, strict=True)
        _send_points(rec, path, t, xyz)
    rec.send_columns(
        "world/tube",
        indexes=[_durations(t)],
        columns=rr.Transform3D.columns(translation=_ground(reference_cp)),
        strict=True,
    )
    push = log["push"]  # [N]
    pushing = np.linalg.norm(push, axis=1) > 0.0
    rec.log(
        "world/push",
        rr.Arrows3D.from_fields(
            colors=COLORS["push"], labels=[f"push ({100 * PUSH_SCALE:g} cm per N)"]
        ),
        static=True,
        strict=True,
    )
    if pushing.any():
        arrows = rr.Arrows3D.columns(
            origins=com[pushing], vectors=_ground(PUSH_SCALE * push[pushing])
        ).partition(pushing.astype(int))
        rec.send_columns("world/push", indexes=[_durations(t)], columns=arrows, strict=True)


def log_series(rec: rr.RecordingStream, result: RunResult) -> None:
    """The time-series panels: per axis the paper's figure, tube gauge, margins, solves, push."""
    log, setup = result.log, result.setup
    t = log["time"]
    phases = log["phase"].astype(int)
    reference_cp = log["reference"][:, :, 0] + log["reference"][:, :, 1] / setup.omega
    measured = "measured" if setup.scenario.plant.kind != "lipm" else "applied"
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
        for key, (legend, color, step) in AXIS_SERIES.items():
            label = legend.format(kind=measured)
            _send_scalars(rec, f"plots/{name}/{key}", t, values[key], label, COLORS[color], step)
    _send_scalars(
        rec, "plots/tracking/tube_gauge", t, log["tube_gauge"], "tube gauge", COLORS["cop"]
    )
    if len(t):
        ends = np.array([t[0], t[-1]])
        _send_scalars(rec, "plots/tracking/limit", ends, np.ones(2), "Z boundary", (200, 0, 0))
    _send_scalars(
        rec, "plots/support_margin/cop", t, log["support_margin"], "CoP margin to 𝒫", COLORS["cop"]
    )
    mpc_t, solve = log["mpc_time"], log["mpc_solve_us"]
    _send_scalars(rec, "plots/solver/mpc_solve_us", mpc_t, solve, "MPC QP [µs]", (255, 165, 0))
    relaxed = log["mpc_relaxed"].astype(bool)
    if relaxed.any():
        rec.log(
            "plots/solver/mpc_relaxed",
            rr.SeriesPoints(names="relaxed MPC solve", colors=(200, 0, 0), markers="cross"),
            static=True,
            strict=True,
        )
        rec.send_columns(
            "plots/solver/mpc_relaxed",
            indexes=[_durations(mpc_t[relaxed])],
            columns=rr.Scalars.columns(scalars=np.nan_to_num(solve[relaxed])),
            strict=True,
        )
    wbc = log.get("wbc_solve_us")
    if wbc is not None and len(wbc) == len(t):
        _send_scalars(rec, "plots/solver/wbc_solve_us", t, wbc, "whole-body QP [µs]", (0, 128, 255))
    push = log["push"]
    for key, values, color in (
        ("x", push[:, 0], (255, 99, 71)),
        ("y", push[:, 1], (65, 105, 225)),
        ("norm", np.linalg.norm(push, axis=1), (120, 120, 120)),
    ):
        _send_scalars(rec, f"plots/push/{key}", t, values, f"push f_{key} [N]", color)


def log_adaptation(rec: rr.RecordingStream, result: RunResult) -> None:
    """Footstep adaptation: the scenario's planned soles beside the ones stepped on (static),
    each landing point the footstep QP chose at the period it chose it, and both sole targets
    every tick (a swing retargeted in flight bends towards its new landing point)."""
    adaptation, log = result.adaptation, result.log
    if adaptation is None or len(log["time"]) == 0:
        return
    planned = adaptation.planned
    rings = [
        _ring(sole_polygon(phase.land, planned.foot_length, planned.foot_width))
        for phase in planned.phases
        if phase.land is not None
    ]
    if rings:
        rec.log(
            "world/footsteps_planned",
            rr.LineStrips3D(rings, colors=COLORS["planned"], radii=rr.Radius.ui_points(0.5)),
            static=True,
            strict=True,
        )
    plan = result.setup.plan
    times, points, colors = [], [], []
    for t, _, footsteps in adaptation.events:
        for phase, landing in footsteps.items():
            side = OTHER[plan.phases[phase].support]
            times.append(t)
            points.append([*landing, 0.002])
            colors.append(COLORS[side])
    if times:
        columns = rr.Points3D.columns(positions=points, colors=colors, radii=[0.01] * len(times))
        rec.send_columns(
            "world/landings", indexes=[_durations(np.array(times))], columns=columns, strict=True
        )
    t = log["time"]
    for side in ("left", "right"):
        targets = np.array([plan.contact_targets(ti).foot(side).position for ti in t])
        rec.log(
            f"world/sole_targets/{side}",
            rr.Points3D.from_fields(colors=COLORS[side], radii=0.006),
            static=True,
            strict=True,
        )
        _send_points(rec, f"world/sole_targets/{side}", t, targets)


def log_summary(rec: rr.RecordingStream, result: RunResult) -> None:
    s, log = result.setup.scenario, result.log
    margin = float(np.min(log["support_margin"])) if len(log["support_margin"]) else float("nan")
    half = np.abs(cp_tube(result).vertices()).max(axis=0)
    text = "\n".join(
        [
            f"# {s.name}",
            s.description,
            "",
            f"- {s.mpc.scheme.upper()}-MPC on the {s.plant.kind} plant, {s.duration:g} s planned",
            f"- outcome: {result.stop_reason}",
            f"- smallest CoP margin to the support polygon: {1000 * margin:.2f} mm",
            f"- CP tube [1 ω⁻¹]Z half-widths: x {1000 * half[0]:.2f} mm, y {1000 * half[1]:.2f} mm",
            f"- push arrows: {100 * PUSH_SCALE:g} cm per N, drawn at the CoM",
            f"- robot poses at {ROBOT_RATE:g} Hz, everything else every τ = "
            f"{1000 * s.timing.tau:g} ms",
        ]
    )
    rec.log("run", rr.TextDocument(text, media_type="text/markdown"), static=True, strict=True)


def blueprint() -> rrb.Blueprint:
    """The layout the recording opens with: the 3-D world beside the paper's figures."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Tabs(
                rrb.Spatial3DView(origin="world", name="world"),
                rrb.TextDocumentView(origin="run", name="run"),
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="plots/y", name="lateral y [m]"),
                rrb.TimeSeriesView(origin="plots/x", name="forward x [m]"),
                rrb.Horizontal(
                    rrb.Tabs(
                        rrb.TimeSeriesView(origin="plots/tracking", name="tube gauge [-]"),
                        rrb.TimeSeriesView(origin="plots/support_margin", name="CoP margin [m]"),
                    ),
                    rrb.TimeSeriesView(origin="plots/solver", name="solve times [µs]"),
                    rrb.TimeSeriesView(origin="plots/push", name="push [N]"),
                ),
                row_shares=[2, 2, 1],
            ),
            column_shares=[2, 3],
        ),
        rrb.TimePanel(timeline=TIMELINE),
    )


def record_run(result: RunResult, path: Path, robot: RobotModel | None = None) -> None:
    """Write the recording of ``result`` to ``path`` (.rrd), atomically. ``robot`` (a
    :class:`~humanoid_rmpc.robot.model.RobotModel`) poses a logged ``qpos``; loaded if needed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.partial")
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=uuid.uuid4())
    try:
        rec.save(partial, default_blueprint=blueprint())
        with rec:
            rec.send_recording_name(result.setup.scenario.name)
            log_summary(rec, result)
            log_plan(rec, result)
            log_ground(rec, result)
            log_adaptation(rec, result)
            log_series(rec, result)
            qpos = result.log.get("qpos")
            if qpos is not None:
                if robot is None:
                    from humanoid_rmpc.robot.model import load_robot

                    robot = load_robot()
                log_robot(rec, robot.mj_model, result.log["time"], qpos)
        os.replace(partial, path)
    finally:
        partial.unlink(missing_ok=True)
