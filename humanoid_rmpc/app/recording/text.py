"""Text in the recording: the run's description (a static document) and the event log (push
start and end, relaxed MPC periods, touchdowns, the fall) as text-log entries on the timeline."""

from __future__ import annotations

import numpy as np
import rerun as rr

from humanoid_rmpc.app.events import Event
from humanoid_rmpc.app.recording.columns import durations
from humanoid_rmpc.app.recording.robot import ROBOT_RATE
from humanoid_rmpc.app.recording.scene import FORCE_SCALE, PUSH_SCALE, cp_tube

LEVELS = {"info": "INFO", "warn": "WARN", "error": "ERROR"}


def log_events(rec: rr.RecordingStream, events: list[Event]) -> None:
    if not events:
        return
    rec.send_columns(
        "events",
        indexes=[durations(np.array([e.time for e in events]))],
        columns=rr.TextLog.columns(
            text=[e.text for e in events], level=[LEVELS[e.level] for e in events]
        ),
        strict=True,
    )


def log_summary(rec: rr.RecordingStream, setup, log: dict, outcome: str) -> None:
    s = setup.scenario
    margin = float(np.min(log["support_margin"])) if len(log["support_margin"]) else float("nan")
    half = np.abs(cp_tube(setup).vertices()).max(axis=0)
    lines = [
        f"# {s.name}",
        s.description,
        "",
        f"- {s.mpc.scheme.upper()}-MPC on the {s.plant.kind} plant, {s.duration:g} s planned",
        f"- outcome: {outcome}",
        f"- smallest CoP margin to the support polygon: {1000 * margin:.2f} mm",
        f"- CP tube [1 ω⁻¹]Z half-widths: x {1000 * half[0]:.2f} mm, y {1000 * half[1]:.2f} mm",
        f"- push arrows: {100 * PUSH_SCALE:g} cm per N, drawn at the CoM",
        f"- robot poses at {ROBOT_RATE:g} Hz, everything else every τ = {1000 * s.timing.tau:g} ms",
    ]
    if s.plant.kind != "lipm":
        lines.append(
            f"- contact force arrows: {1000 * FORCE_SCALE:g} mm per N, from each foot's CoP"
        )
    text = "\n".join(lines)
    rec.log("run", rr.TextDocument(text, media_type="text/markdown"), static=True, strict=True)
