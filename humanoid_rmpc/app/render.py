"""Offscreen frames of a logged full-body run, shared by ``--snapshot`` and ``--video``.

Two views per tick, both following the CoM: a side view that frames the whole robot (drawn see
through, so the ground overlay shows) with the push arrow ending at the CoM, and a top view of
the ground only (robot hidden), looking straight down, with the push arrow drawn on the ground
and a 0.1 m ruler. The top view is a perspective camera at height d above the floor, so on the
floor plane it is metric: :meth:`FrameRenderer.top_extent` gives the (x, y) [m] its edges show.

Needs an offscreen OpenGL: MuJoCo's ``MUJOCO_GL=egl`` (set by the CLI) or ``osmesa``. A missing
one is a one-line :class:`HumanoidRmpcError` (:func:`check_offscreen` tells before a run).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from humanoid_rmpc.app.overlay import GROUND_LIFT, draw, draw_scale_bar, frame_at
from humanoid_rmpc.errors import HumanoidRmpcError, one_line

SIDE_ALPHA = 0.45  # [-] robot opacity in the side view
SIDE_AZIMUTH = 150.0  # [deg] from behind-left
SIDE_ELEVATION = -15.0  # [deg]
FRAME_MARGIN = 0.12  # [m] space kept around the robot in the side view
TOP_HEIGHT = 1.0  # [m] top camera above the floor: shows ±0.41 m vertically
SCALE_LENGTH = 0.1  # [m] the ruler in the top view


def open_renderer(model: mujoco.MjModel, height: int, width: int, option: str) -> mujoco.Renderer:
    """A MuJoCo offscreen renderer, or a one-line error naming ``option`` and ``MUJOCO_GL``."""
    import os
    import sys

    gl = os.environ.get("MUJOCO_GL", "glfw").lower()
    no_display = not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    if gl == "glfw" and no_display and sys.platform.startswith("linux"):  # GLFW would abort
        raise HumanoidRmpcError(
            f"{option}: MuJoCo renders through GLFW (MUJOCO_GL unset or glfw) and there is no "
            "display; expected MUJOCO_GL=egl or MUJOCO_GL=osmesa"
        )
    try:
        return mujoco.Renderer(model, height, width)
    except Exception as exc:  # no offscreen OpenGL here (no EGL / OSMesa library, no device)
        gl = os.environ.get("MUJOCO_GL", "(unset)")
        first = one_line(str(exc), 200) if str(exc).strip() else type(exc).__name__
        raise HumanoidRmpcError(
            f"{option}: MuJoCo cannot render offscreen here (MUJOCO_GL={gl}: {first}); "
            "expected an EGL or OSMesa OpenGL (MUJOCO_GL=egl or MUJOCO_GL=osmesa)"
        ) from None


def check_offscreen(option: str) -> None:
    """Raise the one-line error of :func:`open_renderer` now, before anything is simulated."""
    model = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
    open_renderer(model, 16, 16, option).close()


def robot_height(model: mujoco.MjModel, qpos: np.ndarray, geoms: list[int]) -> float:
    """Top of the robot's geoms above the floor at ``qpos`` [m] (bounding spheres)."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    return float(np.max(data.geom_xpos[geoms, 2] + model.geom_rbound[geoms]))


class FrameRenderer:
    """Side and top views of the ticks of ``result`` (a RunResult with a ``qpos`` log)."""

    def __init__(self, result, model: mujoco.MjModel, robot_geoms, size=(480, 400), option=""):
        self.result, self.model = result, model
        self.width, self.height = size
        self.geoms = sorted(robot_geoms)
        self.opacity = model.geom_rgba[self.geoms, 3].copy()
        self.data = mujoco.MjData(model)
        self.renderer = open_renderer(model, self.height, self.width, option)
        fovy = math.radians(float(model.vis.global_.fovy))
        self.half_fov = math.tan(fovy / 2.0)
        top = robot_height(model, result.log["qpos"][0], self.geoms)
        # the side camera looks at mid-height; the robot's half height plus a margin fits the
        # vertical field of view (and the horizontal one, for narrow frames)
        self.side_target = top / 2.0  # [m]
        reach = (top / 2.0 + FRAME_MARGIN) / (self.half_fov * min(1.0, self.width / self.height))
        self.side = mujoco.MjvCamera()
        self.side.distance = reach / math.cos(math.radians(SIDE_ELEVATION))
        self.side.elevation, self.side.azimuth = SIDE_ELEVATION, SIDE_AZIMUTH
        self.top = mujoco.MjvCamera()
        self.top.distance, self.top.elevation, self.top.azimuth = TOP_HEIGHT, -90.0, 90.0

    def _pose(self, k: int) -> None:
        self.data.qpos[:] = self.result.log["qpos"][k]
        mujoco.mj_forward(self.model, self.data)

    def side_scene(self, k: int) -> None:
        """The renderer's scene: the robot at tick k seen by the side camera (no overlay)."""
        self._pose(k)
        self.side.lookat[:] = [*self.result.log["com"][k], self.side_target]
        self.renderer.update_scene(self.data, self.side)

    def side_view(self, k: int) -> np.ndarray:
        """(height, width, 3) uint8: the whole robot at tick k, see through, with the overlay."""
        self.model.geom_rgba[self.geoms, 3] = SIDE_ALPHA * self.opacity
        try:
            self.side_scene(k)
            draw(self.renderer.scene, frame_at(self.result, k))
            return self.renderer.render().copy()
        finally:
            self.model.geom_rgba[self.geoms, 3] = self.opacity

    def top_extent(self, k: int) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) [m] of the floor the top view of tick k shows
        (x to the right, y up the image)."""
        cx, cy = self.result.log["com"][k]
        half_y = (TOP_HEIGHT - GROUND_LIFT) * self.half_fov
        half_x = half_y * self.width / self.height
        return cx - half_x, cx + half_x, cy - half_y, cy + half_y

    def top_view(self, k: int) -> np.ndarray:
        """(height, width, 3) uint8: the floor at tick k from above, the overlay, the ruler."""
        self._pose(k)
        self.model.geom_rgba[self.geoms, 3] = 0.0
        try:
            self.top.lookat[:] = [*self.result.log["com"][k], 0.0]
            self.renderer.update_scene(self.data, self.top)
            draw_scale_bar(self.renderer.scene, self.scale_origin(k), SCALE_LENGTH, (1, 1, 1, 1))
            draw(self.renderer.scene, frame_at(self.result, k), push_on_ground=True)
            return self.renderer.render().copy()
        finally:
            self.model.geom_rgba[self.geoms, 3] = self.opacity

    def scale_origin(self, k: int) -> tuple[float, float]:
        """Where the ruler starts [m]: the lower left corner of the top view, inset."""
        x0, _, y0, _ = self.top_extent(k)
        return x0 + 0.04, y0 + 0.04

    def close(self) -> None:
        self.renderer.close()

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def frame_renderer(result, size=(480, 400), option: str = "") -> FrameRenderer:
    """The :class:`FrameRenderer` of a full-body run, on the scenario's own robot model."""
    log = result.log
    if "qpos" not in log or len(log["qpos"]) == 0:
        raise HumanoidRmpcError(f"{option} needs a full-body run (--plant humanoid)")
    from humanoid_rmpc.robot.loading import load_robot

    robot = load_robot(result.setup.scenario.robot.model)
    return FrameRenderer(result, robot.mj_model, robot.robot_geom_ids, size, option)
