"""The live view of a full-body run (``run --view``): MuJoCo's passive viewer on the simulated
robot, paced to real time (or ``--speed``), with the controller's quantities drawn in the scene,
and the viewer's own mouse drag (Ctrl + right button) as a push the run measures and logs.

The pieces are separate so that a test can drive them without a display:

- :class:`Pacer` holds simulated time to wall time (``clock`` and ``sleep`` injectable);
- :func:`perturbation_push` reads the horizontal push of ``data.xfrc_applied``;
- :class:`LiveView` is the run's observer around any viewer-like handle (``sync()``,
  ``is_running()``, ``lock()``, ``user_scn``): :func:`open_view` gives it MuJoCo's.

The drag. On every ``sync()`` MuJoCo's passive viewer clears ``xfrc_applied`` and writes the
drag's force (a spring from the grabbed point to the mouse, scaled by the body's mass) on the
grabbed body; ``mj_step`` applies it until the next sync. Its horizontal part is a push on the
whole body: whatever the body and the point, the CoM accelerates by f/m (the free joint's
translational generalised force is the sum of the forces), which is what the scheduled pushes
at the CoM are. So the run logs Σ_b xfrc_applied[b, :2] with the scheduled push. The drag's
moment about the CoM and its vertical part are not a push of the LIPM: they are model error
the run feels and the log does not call a push. The measured CoP takes ``xfrc_applied`` out of
the feet's wrenches (:func:`humanoid_rmpc.robot.contact.measured_cop`), so dragging a foot does
not move the measured CoP except through the contacts themselves.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable

import numpy as np

from humanoid_rmpc.app.observer import RunObserver
from humanoid_rmpc.app.overlay import OverlayFrame, draw
from humanoid_rmpc.errors import HumanoidRmpcError, ScenarioError

FRAME_RATE = 60.0  # [Hz] viewer syncs per wall-clock second, at most
MAX_LAG = 0.25  # [s] of wall time behind schedule after which pacing restarts from now


def check_speed(speed: float) -> None:
    """One-line error for a ``--speed`` that is not a finite number > 0."""
    if not (np.isfinite(speed) and speed > 0.0):
        raise ScenarioError("--speed", speed, "a finite number > 0 (simulated s per wall s)")


class Pacer:
    """Sleeps so that simulated time t [s] is reached at wall time start + t / speed."""

    def __init__(
        self,
        speed: float = 1.0,
        clock: Callable[[], float] = time.perf_counter,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        check_speed(speed)
        self.speed, self.clock, self.sleep = speed, clock, sleep
        self.origin: tuple[float, float] | None = None  # (wall, sim) [s] of the last anchor
        self.restarts = 0  # times the run fell behind by more than MAX_LAG

    def wait(self, sim_time: float) -> None:
        now = self.clock()
        if self.origin is None:
            self.origin = (now, sim_time)
            return
        wall0, sim0 = self.origin
        due = wall0 + (sim_time - sim0) / self.speed
        if due > now:
            self.sleep(due - now)
        elif now - due > MAX_LAG:  # slower than asked: do not race to catch up later
            self.origin = (now, sim_time)
            self.restarts += 1


def perturbation_push(xfrc_applied: np.ndarray) -> np.ndarray:
    """(2,) [N]: the horizontal force of the wrenches ``xfrc_applied`` (nbody, 6) on the bodies."""
    return np.asarray(xfrc_applied)[:, :2].sum(axis=0)


class LiveView(RunObserver):
    """The run's observer that shows it in ``handle`` (a passive-viewer-like object on the
    plant's ``data``) and measures the viewer's drag as a push."""

    needs_ticks = True

    def __init__(self, handle, setup, data, pacer: Pacer, frame_rate: float = FRAME_RATE):
        self.handle, self.setup, self.data, self.pacer = handle, setup, data, pacer
        self.sync_interval = 1.0 / frame_rate  # [s] of wall time between syncs
        self.last_sync: float | None = None
        self.syncs = 0
        self.polygons = {}  # phase -> (support, tightened) vertices
        self.last_frame: OverlayFrame | None = None

    def external_push(self) -> np.ndarray | None:
        push = perturbation_push(self.data.xfrc_applied)
        return push if push.any() else None

    def frame(self, phase: int, measurement, push: np.ndarray) -> OverlayFrame:
        if phase not in self.polygons:
            plan = self.setup.plan
            self.polygons[phase] = (
                plan.phases[phase].polygon.vertices(),
                self.setup.tightened[phase].vertices(),
            )
        support, tightened = self.polygons[phase]
        com, velocity = measurement.com[:2], measurement.com_velocity[:2]
        return OverlayFrame(
            support=support,
            tightened=tightened,
            cop=measurement.cop,
            capture_point=com + velocity / self.setup.omega,
            com=com,
            com_height=self.setup.scenario.robot.com_height,
            push=np.asarray(push, dtype=float),
        )

    def tick(self, phase: int, measurement, push: np.ndarray) -> bool:
        if not self.handle.is_running():
            self.stop_reason = "viewer closed"
            return False
        now = self.pacer.clock()
        if self.last_sync is None or now - self.last_sync >= self.sync_interval:
            self.last_frame = self.frame(phase, measurement, push)
            with self.handle.lock():
                scene = self.handle.user_scn
                scene.ngeom = 0
                draw(scene, self.last_frame)
            self.handle.sync()
            self.last_sync, self.syncs = now, self.syncs + 1
        self.pacer.wait(measurement.time)
        return True

    def hold(self) -> None:
        """After the run: keep the window (last frame and overlay) until the user closes it."""
        while self.handle.is_running():
            self.handle.sync()
            self.pacer.sleep(self.sync_interval)


def check_display() -> None:
    """A one-line error where the passive viewer cannot open a window (before any run)."""
    if sys.platform == "darwin":
        import mujoco.viewer

        if mujoco.viewer._MJPYTHON is None:
            raise HumanoidRmpcError("--view: on macOS the viewer needs `mjpython -m ...`")
        return
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise HumanoidRmpcError(
            "--view: no display (DISPLAY and WAYLAND_DISPLAY are unset); "
            "use --video PATH.mp4 or --snapshot PATH.png to see a run without one"
        )
    gl = os.environ.get("MUJOCO_GL", "glfw")
    if gl.lower() != "glfw":
        raise HumanoidRmpcError(f"--view: the viewer needs MUJOCO_GL=glfw, got MUJOCO_GL={gl}")
    import glfw

    if not glfw.init():  # the display is set but cannot be opened
        raise HumanoidRmpcError(f"--view: cannot open the display {os.environ.get('DISPLAY')}")


def open_view(setup, plant, speed: float = 1.0) -> LiveView:
    """MuJoCo's passive viewer on ``plant`` (a HumanoidPlant), camera on the pelvis."""
    check_display()
    import mujoco
    import mujoco.viewer

    pacer = Pacer(speed)
    handle = mujoco.viewer.launch_passive(
        plant.model, plant.data, show_left_ui=False, show_right_ui=False
    )  # Tab and Shift+Tab show MuJoCo's panels
    with handle.lock():  # see through the robot: the overlay lies on the floor under it
        handle.opt.flags[mujoco.mjtVisFlag.mjVIS_TRANSPARENT] = True
    handle.cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    handle.cam.trackbodyid = plant.robot.root_body_id
    handle.cam.distance, handle.cam.elevation, handle.cam.azimuth = 3.0, -15.0, 150.0
    return LiveView(handle, setup, plant.data, pacer)
