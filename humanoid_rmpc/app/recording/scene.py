"""The 3-D world of the recording: the plan and the ground plane (static), and per tick the
support polygons, CoM, CP, CoP, tube, push, per-foot contact forces, and per MPC period the
MPC's plan over its horizon. Each ``log_*`` takes a piece of the run log (the whole log, or one
MPC period while streaming) and the state it needs from the previous piece."""

from __future__ import annotations

import numpy as np
import rerun as rr

from humanoid_rmpc.app.palette import rgb
from humanoid_rmpc.app.recording.columns import (
    durations,
    ground,
    ring,
    send_arrows,
    send_points,
)
from humanoid_rmpc.plan.footsteps import OTHER, FootPose, sole_polygon
from humanoid_rmpc.theory.sets import Polytope

PUSH_SCALE = 0.01  # [m/N] push arrow length per newton
FORCE_SCALE = 0.001  # [m/N] contact force arrow length per newton (the weight: ~0.57 m)
GROUND_MARGIN = 0.5  # [m] the ground plane reaches this far beyond the footsteps
SIDES = ("left", "right")


def cp_tube(setup) -> Polytope:
    """[1 ω⁻¹]Z: the set of CP errors ξ − ξ_ref of states in the tube Z (15) [m]. With
    δ_a = G [w1_a, w2_a] and w1, w2 ∈ W, it is g1·W ⊕ g2·W with g = [1, ω⁻¹] G."""
    margins = setup.margins
    g = np.array([1.0, 1.0 / setup.omega]) @ margins.tube_generators
    tube = Polytope.from_vertices(np.zeros((1, 2)))
    for gain in g:
        if abs(gain) > 1e-12:
            tube = tube.minkowski_sum(margins.tube_set.linear_map(gain * np.eye(2)))
    return tube


def planned_soles(setup) -> list[tuple[str, FootPose]]:
    """Every distinct (side, pose) the plan puts a sole at, in plan order."""
    soles: dict[tuple, tuple[str, FootPose]] = {}
    for phase in setup.plan.phases:
        poses = list(phase.feet.items())
        if phase.land is not None:
            poses.append((OTHER[phase.support], phase.land))
        for side, pose in poses:
            key = (side, round(pose.x, 9), round(pose.y, 9), round(pose.yaw, 9))
            soles.setdefault(key, (side, pose))
    return list(soles.values())


def log_plan(rec: rr.RecordingStream, setup, floor_height: float = 0.0) -> None:
    """Static: the view coordinates, the ground plane, every planned sole, the tube outline."""
    plan = setup.plan
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True, strict=True)
    soles = planned_soles(setup)
    outlines = [sole_polygon(p, plan.foot_length, plan.foot_width) for _, p in soles]
    strips = [ring(o, floor_height) for o in outlines]
    rec.log(
        "world/footsteps",
        rr.LineStrips3D(
            strips, colors=[rgb(side) for side, _ in soles], radii=rr.Radius.ui_points(1.0)
        ),
        static=True,
        strict=True,
    )
    corners = np.vstack([o.vertices() for o in outlines])
    lo, hi = corners.min(axis=0) - GROUND_MARGIN, corners.max(axis=0) + GROUND_MARGIN
    thickness = 0.002  # [m] a thin slab whose top face is the floor
    rec.log(
        "world/ground",
        rr.Boxes3D(
            centers=[[*(lo + hi) / 2, floor_height - thickness / 2]],
            half_sizes=[[*(hi - lo) / 2, thickness / 2]],
            colors=[rgb("ground")],
            fill_mode=rr.components.FillMode.Solid,
        ),
        static=True,
        strict=True,
    )
    rec.log(
        "world/tube",
        rr.LineStrips3D([ring(cp_tube(setup))], colors=rgb("reference_cp"), radii=0.0005),
        static=True,
        strict=True,
    )


def style_ground(rec: rr.RecordingStream, full_body: bool) -> None:
    """Static styling of the per-tick items (logged once, before any piece)."""
    for path in ("world/support", "world/tightened"):
        color = rgb(path.split("/")[-1])
        rec.log(
            path, rr.LineStrips3D.from_fields(colors=color, radii=0.002), static=True, strict=True
        )
    for name, radius in (("com", 0.02), ("capture_point", 0.012), ("cop", 0.012)):
        rec.log(
            f"world/{name}",
            rr.Points3D.from_fields(colors=rgb(name), radii=radius),
            static=True,
            strict=True,
        )
    rec.log(
        "world/cop_reference",
        rr.Points3D.from_fields(colors=rgb("cop_reference"), radii=0.008),
        static=True,
        strict=True,
    )
    rec.log(
        "world/push",
        rr.Arrows3D.from_fields(colors=rgb("push"), labels=[f"push ({100 * PUSH_SCALE:g} cm/N)"]),
        static=True,
        strict=True,
    )
    for name, label in (("cop_plan", "MPC plan p_ref"), ("cp_plan", "MPC plan ξ_ref")):
        color = rgb("cop_reference" if name == "cop_plan" else "reference_cp")
        rec.log(
            f"world/mpc/{name}",
            rr.LineStrips3D.from_fields(colors=color, radii=0.003, labels=[label]),
            static=True,
            strict=True,
        )
    if full_body:
        for side in SIDES:
            rec.log(
                f"world/contacts/{side}/cop",
                rr.Points3D.from_fields(colors=rgb(side), radii=0.008),
                static=True,
                strict=True,
            )
            rec.log(
                f"world/contacts/{side}/force",
                rr.Arrows3D.from_fields(colors=rgb(side)),
                static=True,
                strict=True,
            )


def log_ground(rec: rr.RecordingStream, setup, log: dict, previous_phase: int | None) -> None:
    """The per-tick ground items of a piece of the log: 𝒫 and 𝒫 ⊖ 𝒩 ⊖ KZ where the phase
    changes (from ``previous_phase``, the phase before the piece), points, tube, push."""
    t = log["time"]
    if len(t) == 0:
        return
    phases = log["phase"].astype(int)
    before = -1 if previous_phase is None else previous_phase
    changes = np.flatnonzero(np.diff(phases, prepend=before) != 0)
    if len(changes):
        for path, polygons in (
            ("world/support", setup.plan.polygons()),
            ("world/tightened", setup.tightened),
        ):
            strips = [ring(polygons[phases[k]]) for k in changes]
            rec.send_columns(
                path,
                indexes=[durations(t[changes])],
                columns=rr.LineStrips3D.columns(strips=strips),
                strict=True,
            )
    com = ground(log["com"], setup.scenario.robot.com_height)
    reference_cp = log["reference"][:, :, 0] + log["reference"][:, :, 1] / setup.omega
    send_points(rec, "world/com", t, com)
    send_points(rec, "world/capture_point", t, ground(log["capture_point"]))
    send_points(rec, "world/cop", t, ground(log["cop"]))
    send_points(rec, "world/cop_reference", t, ground(log["cop_reference"]))
    rec.send_columns(
        "world/tube",
        indexes=[durations(t)],
        columns=rr.Transform3D.columns(translation=ground(reference_cp)),
        strict=True,
    )
    send_arrows(rec, "world/push", t, com, ground(PUSH_SCALE * log["push"]))


def log_contacts(rec: rr.RecordingStream, log: dict, floor_height: float = 0.0) -> None:
    """Per foot: its CoP on the floor and its contact force as an arrow from there
    (``FORCE_SCALE`` m per N); nothing while the foot is unloaded."""
    if "sole_force" not in log:
        return
    t = log["time"]
    for i, side in enumerate(SIDES):
        cop = ground(log["sole_cop"][:, i], floor_height)
        send_points(rec, f"world/contacts/{side}/cop", t, cop)
        send_arrows(
            rec, f"world/contacts/{side}/force", t, cop, FORCE_SCALE * log["sole_force"][:, i]
        )


def log_mpc_plan(rec: rr.RecordingStream, mpc: dict) -> None:
    """At each MPC period: p_ref^0..N−1 and ξ_ref^0..N of its solution as ground strips."""
    times = np.asarray(mpc["mpc_time"], dtype=float)
    ok = np.isfinite(np.asarray(mpc["mpc_solve_us"], dtype=float))
    if not ok.any():
        return
    for name in ("cop_plan", "cp_plan"):
        plans = np.asarray(mpc[f"mpc_{name}"])[ok]
        rec.send_columns(
            f"world/mpc/{name}",
            indexes=[durations(times[ok])],
            columns=rr.LineStrips3D.columns(strips=[ground(p) for p in plans]),
            strict=True,
        )
