"""The Rerun recording of a run: a file after the run (``run --rrd PATH``, :func:`record_run`)
or a live stream to a viewer while it runs (``run --spawn``, :class:`LiveRecording`).

Every rerun call of the package lives in this package (the SDK's API moves between versions):
``columns`` (time columns, series), ``scene`` (the 3-D world), ``robot`` (the robot's geoms and
poses), ``series`` (the plots), ``text`` (description, event log), ``adaptation`` (footstep
adaptation: planned and adapted soles, swing targets), ``blueprint`` (the layout).
One dedicated :class:`rerun.RecordingStream` per recording, so recordings made in parallel
never mix. Styling is logged once as static data; every time series is sent as columns on the
``sim_time`` timeline (a duration), one ``send_columns`` per entity and piece of the log.

Entity tree (metres, world frame x forward, y left, z up):

    run                          text: scenario, scheme, plant, outcome, scales
    events                       text log: push start/end, relaxed MPC period, touchdown, fall
    world                        view coordinates
    world/ground                 the floor plane (static)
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
    world/mpc/{cop_plan,cp_plan} the MPC's p_ref^0..N−1 and ξ_ref^0..N at each period
    world/contacts/<side>/{cop,force}  each foot's CoP and contact force (FORCE_SCALE m per N)
    world/robot/<body>           the body's world pose at ROBOT_RATE (when the log has qpos)
    world/robot/<body>/<geom>    the body's MuJoCo geoms in the body frame (static)
    plots/{y,x}/<series>         the paper's figures per axis: CP, CoP, desired, bounds
    plots/tracking/{tube_gauge,limit}    gauge of x − x_ref with respect to Z, ≤ 1 inside the tube
    plots/support_margin/cop     signed distance of the CoP to 𝒫 [m], > 0 inside
    plots/solver/{mpc_solve_us,mpc_relaxed,wbc_solve_us}  [µs]
    plots/push/{x,y,norm}        [N]
    plots/push/predicted_{x,y}   [N] the force the MPC predicted, per period (force_prediction)
    plots/contacts/<side>        f_x, f_y, f_z [N] and τ_z [N·m] about the foot's CoP
    plots/joints/{position,torque}  one series per actuated joint [rad], [N·m]
"""

from __future__ import annotations

import os
import uuid
from pathlib import Path

import numpy as np
import rerun as rr

from humanoid_rmpc.app.events import run_events
from humanoid_rmpc.app.observer import RunObserver
from humanoid_rmpc.app.recording.adaptation import log_adaptation
from humanoid_rmpc.app.recording.blueprint import blueprint
from humanoid_rmpc.app.recording.columns import TIMELINE, send_scalars
from humanoid_rmpc.app.recording.robot import ROBOT_RATE, log_geoms, log_poses
from humanoid_rmpc.app.recording.scene import (
    FORCE_SCALE,
    PUSH_SCALE,
    cp_tube,
    log_contacts,
    log_ground,
    log_mpc_plan,
    log_plan,
    style_ground,
)
from humanoid_rmpc.app.recording.series import log_series, style_series
from humanoid_rmpc.app.recording.text import log_events, log_summary
from humanoid_rmpc.app.run_log import MPC_SERIES
from humanoid_rmpc.errors import HumanoidRmpcError

__all__ = [
    "FORCE_SCALE",
    "PUSH_SCALE",
    "ROBOT_RATE",
    "TIMELINE",
    "LiveRecording",
    "Recorder",
    "blueprint",
    "cp_tube",
    "record_run",
]
APPLICATION_ID = "humanoid_rmpc"
MPC_KEYS = MPC_SERIES  # the per-period series of the run log


class Recorder:
    """Writes one run into ``rec``: :meth:`start` (static data), :meth:`add` for each piece of
    the log, :meth:`finish` (text, events). ``robot``: anything with ``mj_model`` (and, for the
    full body, ``joint_names`` and ``floor_geom_id``), to pose a logged ``qpos``."""

    def __init__(self, rec: rr.RecordingStream, setup, robot=None) -> None:
        self.rec, self.setup, self.robot = rec, setup, robot
        self.tick = setup.scenario.timing.tau  # [s]
        self.previous_phase: int | None = None
        self.first_time: float | None = None
        self.floor = 0.0  # [m]
        if robot is not None and getattr(robot, "floor_geom_id", None) is not None:
            self.floor = float(robot.mj_model.geom_pos[robot.floor_geom_id, 2])

    def start(self) -> None:
        rec, setup = self.rec, self.setup
        full_body = setup.scenario.plant.kind != "lipm"
        rec.send_recording_name(setup.scenario.name)
        log_plan(rec, setup, self.floor)
        style_ground(rec, full_body)
        style_series(rec, full_body, getattr(self.robot, "joint_names", None))
        if self.robot is not None:
            log_geoms(rec, self.robot.mj_model)

    def add(self, log: dict[str, np.ndarray], mpc: dict[str, np.ndarray]) -> None:
        """One piece of the run log: per-tick rows ``log``, per-period rows ``mpc``."""
        rec, setup = self.rec, self.setup
        t = log["time"]
        if len(t) and self.first_time is None:
            self.first_time = float(t[0])
        log_ground(rec, setup, log, self.previous_phase)
        log_contacts(rec, log, self.floor)
        log_mpc_plan(rec, mpc)
        log_series(rec, setup, log, mpc)
        if "qpos" in log and self.robot is not None:
            log_poses(rec, self.robot.mj_model, t, log["qpos"], self.tick)
        if len(t):
            self.previous_phase = int(log["phase"][-1])

    def finish(self, result) -> None:
        t = result.log["time"]
        if len(t):
            ends = np.array([t[0], t[-1]])
            send_scalars(self.rec, "plots/tracking/limit", ends, np.ones(2))
        log_summary(self.rec, result.setup, result.log, result.stop_reason)
        log_events(self.rec, run_events(result))
        log_adaptation(self.rec, result, self.floor)


def split_log(log: dict[str, np.ndarray]) -> tuple[dict, dict]:
    """The run log's per-tick series and its per-MPC-period series."""
    mpc = {key: log[key] for key in MPC_KEYS if key in log}
    ticks = {key: value for key, value in log.items() if not key.startswith("mpc_")}
    return ticks, mpc


def load_run_robot(setup):
    """The robot model of a full-body scenario (its ``robot.model``)."""
    from humanoid_rmpc.robot.loading import load_robot

    return load_robot(setup.scenario.robot.model)


def record_run(result, path: Path, robot=None) -> None:
    """Write the recording of ``result`` to ``path`` (.rrd), atomically. ``robot`` (a
    :class:`~humanoid_rmpc.robot.model.RobotModel`) poses a logged ``qpos``; loaded if needed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.partial")
    if robot is None and "qpos" in result.log:
        robot = load_run_robot(result.setup)
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=uuid.uuid4())
    try:
        rec.save(partial, default_blueprint=blueprint())
        with rec:
            recorder = Recorder(rec, result.setup, robot)
            recorder.start()
            recorder.add(*split_log(result.log))
            recorder.finish(result)
        rec.flush()
        os.replace(partial, path)
    finally:
        partial.unlink(missing_ok=True)


def spawn_viewer(rec: rr.RecordingStream) -> None:
    """Start a Rerun viewer and stream ``rec`` to it (one-line error if it cannot start)."""
    try:
        rec.spawn(default_blueprint=blueprint())
    except Exception as exc:  # no viewer binary, no display, port taken
        raise HumanoidRmpcError(f"--spawn: cannot start the Rerun viewer ({exc})") from None


class LiveRecording(RunObserver):
    """Streams the recording while the run goes, one MPC period at a time (``run --spawn``).
    ``connect(rec)`` attaches the stream to its sink: by default a spawned viewer."""

    def __init__(self, setup, robot=None, connect=None) -> None:
        self.rec = rr.RecordingStream(APPLICATION_ID, recording_id=uuid.uuid4())
        (connect or spawn_viewer)(self.rec)
        if robot is None and setup.scenario.plant.kind != "lipm":
            robot = load_run_robot(setup)
        self.recorder = Recorder(self.rec, setup, robot)
        self.recorder.start()

    def period(self, rows: dict[str, np.ndarray], mpc: dict[str, np.ndarray]) -> None:
        self.recorder.add(rows, {key: np.asarray([value]) for key, value in mpc.items()})
        self.rec.flush()

    def finish(self, result) -> None:
        """The run's text and event log, once it is over."""
        self.recorder.finish(result)
        self.rec.flush()
