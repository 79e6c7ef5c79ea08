"""Footstep adaptation in the recording: the scenario's planned soles beside the ones stepped on,
the landing points the footstep QP chose, and both sole targets every tick.

    world/footsteps_planned          the scenario's planned landings (static, grey)
    world/landings                   each landing point the footstep QP chose, when it chose it
    world/sole_targets/{left,right}  both sole targets every tick (retargeted swings)
"""

from __future__ import annotations

import numpy as np
import rerun as rr

from humanoid_rmpc.app.palette import rgb
from humanoid_rmpc.app.recording.columns import durations, ring, send_points
from humanoid_rmpc.plan.footsteps import OTHER, sole_polygon

SIDES = ("left", "right")


def log_adaptation(rec: rr.RecordingStream, result, floor_height: float = 0.0) -> None:
    """What footstep adaptation did in ``result`` (nothing without ``[plan.adapt]``): a swing
    retargeted in flight bends towards its new landing point."""
    adaptation, log = result.adaptation, result.log
    if adaptation is None or len(log["time"]) == 0:
        return
    planned = adaptation.planned
    rings = [
        ring(sole_polygon(phase.land, planned.foot_length, planned.foot_width), floor_height)
        for phase in planned.phases
        if phase.land is not None
    ]
    if rings:
        rec.log(
            "world/footsteps_planned",
            rr.LineStrips3D(rings, colors=rgb("planned"), radii=rr.Radius.ui_points(0.5)),
            static=True,
            strict=True,
        )
    plan = result.setup.plan
    times, points, colors = [], [], []
    for t, _, footsteps in adaptation.events:
        for phase, landing in footsteps.items():
            times.append(t)
            points.append([*landing, floor_height + 0.002])
            colors.append(rgb(OTHER[plan.phases[phase].support]))
    if times:
        columns = rr.Points3D.columns(positions=points, colors=colors, radii=[0.01] * len(times))
        rec.send_columns(
            "world/landings", indexes=[durations(np.array(times))], columns=columns, strict=True
        )
    t = log["time"]
    for side in SIDES:
        targets = np.array([plan.contact_targets(ti).foot(side).position for ti in t])
        rec.log(
            f"world/sole_targets/{side}",
            rr.Points3D.from_fields(colors=rgb(side), radii=0.006),
            static=True,
            strict=True,
        )
        send_points(rec, f"world/sole_targets/{side}", t, targets)
