"""Frames of a full-body run rendered offscreen by MuJoCo, with the controller's quantities drawn
on the ground: the support polygon (grey), 𝒫 ⊖ 𝒩 ⊖ KZ (green), the measured CoP (red), the
capture point (black), the CoM's ground projection (blue) and the push (orange arrow, 1 cm per N).

Needs an offscreen OpenGL (MuJoCo's ``MUJOCO_GL=egl`` or ``osmesa``); the CLI sets ``egl`` when
asked for a snapshot and reports a missing one as a one-line error.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from humanoid_rmpc.app.runner import RunResult
from humanoid_rmpc.errors import HumanoidRmpcError

PUSH_SCALE = 0.01  # [m/N]
COLOURS = {
    "support": (0.35, 0.35, 0.35, 1.0),
    "tightened": (0.1, 0.7, 0.2, 1.0),
    "cop": (0.9, 0.1, 0.1, 1.0),
    "capture_point": (0.0, 0.0, 0.0, 1.0),
    "com": (0.1, 0.3, 0.9, 1.0),
    "push": (1.0, 0.55, 0.0, 1.0),
}


def _add(scene, kind, size, pos, mat, rgba):
    import mujoco

    if scene.ngeom >= scene.maxgeom:
        return None
    geom = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(
        geom,
        kind,
        np.asarray(size, float),
        np.asarray(pos, float),
        np.asarray(mat, float).ravel(),
        np.asarray(rgba, np.float32),
    )
    scene.ngeom += 1
    return geom


def _segment(scene, kind, width, a, b, rgba):
    import mujoco

    geom = _add(scene, kind, np.zeros(3), np.zeros(3), np.eye(3), rgba)
    if geom is not None:
        mujoco.mjv_connector(geom, kind, width, np.asarray(a, float), np.asarray(b, float))


def _polygon(scene, vertices, rgba, z=0.002):
    import mujoco

    pts = np.column_stack([vertices, np.full(len(vertices), z)])
    for a, b in zip(pts, np.roll(pts, -1, axis=0), strict=True):
        _segment(scene, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.004, a, b, rgba)


def _overlay(scene, result: RunResult, k: int) -> None:
    import mujoco

    log, setup = result.log, result.setup
    phase = int(log["phase"][k])
    _polygon(scene, setup.plan.phases[phase].polygon.vertices(), COLOURS["support"])
    _polygon(scene, setup.tightened[phase].vertices(), COLOURS["tightened"], z=0.003)
    sphere = mujoco.mjtGeom.mjGEOM_SPHERE
    for key, radius in (("cop", 0.015), ("capture_point", 0.012)):
        point = log[key][k]
        if np.all(np.isfinite(point)):
            _add(scene, sphere, [radius] * 3, [*point, 0.004], np.eye(3), COLOURS[key])
    com = log["com"][k]
    _add(scene, sphere, [0.012] * 3, [*com, 0.004], np.eye(3), COLOURS["com"])
    push = log["push"][k]
    if np.linalg.norm(push) > 1e-9:
        height = setup.scenario.robot.com_height
        start = np.array([*com, height]) - np.array([*push, 0.0]) * PUSH_SCALE
        _segment(scene, mujoco.mjtGeom.mjGEOM_ARROW, 0.01, start, [*com, height], COLOURS["push"])


def render_snapshot(
    result: RunResult,
    path: Path,
    times: list[float] | None = None,
    size: tuple[int, int] = (480, 400),
) -> None:
    """A row of frames of the run at ``times`` [s] (default: four, spread over the run)."""
    log = result.log
    if "qpos" not in log or len(log["qpos"]) == 0:
        raise HumanoidRmpcError("--snapshot needs a full-body run (--plant humanoid)")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import mujoco

    from humanoid_rmpc.robot.loading import load_robot

    robot = load_robot(result.setup.scenario.robot.model)
    model = robot.mj_model
    body_geoms = list(robot.robot_geom_ids)
    alpha = {0: 0.45, 1: 0.0}  # side view: see through the robot; top view: ground only
    data = mujoco.MjData(model)
    t = log["time"]
    times = times or list(np.linspace(t[0], t[-1], 4))
    try:
        renderer = mujoco.Renderer(model, size[1], size[0])
    except Exception as exc:  # no offscreen OpenGL on this machine
        raise HumanoidRmpcError(
            f"--snapshot: MuJoCo cannot render offscreen here ({exc})"
        ) from None
    # framed for the robot's size: for hrp2_like (c_z = 0.8 m) the side view looks at 0.45 m
    # from 2.2 m, the top view from 0.7 m
    scale = result.setup.scenario.robot.com_height / 0.8
    side, top = mujoco.MjvCamera(), mujoco.MjvCamera()
    side.distance, side.elevation, side.azimuth = 2.2 * scale, -30.0, 150.0
    top.distance, top.elevation, top.azimuth = 0.7 * scale, -89.9, 90.0  # looking down, x up
    fig, axes = plt.subplots(2, len(times), figsize=(3.2 * len(times), 5.6), squeeze=False)
    for column, when in enumerate(times):
        k = int(np.clip(np.searchsorted(t, when), 0, len(t) - 1))
        data.qpos[:] = log["qpos"][k]
        mujoco.mj_forward(model, data)
        for row, camera in enumerate((side, top)):
            model.geom_rgba[body_geoms, 3] = alpha[row]
            camera.lookat[:] = [*log["com"][k], 0.45 * scale if row == 0 else 0.0]
            renderer.update_scene(data, camera)
            _overlay(renderer.scene, result, k)
            axes[row, column].imshow(renderer.render())
            axes[row, column].axis("off")
        push = np.linalg.norm(log["push"][k])
        title = f"t = {t[k]:.2f} s" + (f", push {push:.0f} N" if push > 0 else "")
        axes[0, column].set_title(title, fontsize=9)
    renderer.close()
    s = result.setup.scenario
    fig.suptitle(
        f"{s.name} — {s.mpc.scheme.upper()}-MPC on the full body. Ground: support polygon "
        "(grey), tightened (green), CoP (red), CP (black), CoM (blue), push (orange)",
        fontsize=9,
    )
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
