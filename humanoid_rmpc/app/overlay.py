"""The controller's quantities drawn into a MuJoCo scene as extra geoms: the support polygon 𝒫,
𝒫 ⊖ 𝒩 ⊖ KZ, the measured CoP, the capture point, the CoM's ground projection and the push
arrow (``PUSH_SCALE`` m per N), in the colours of :mod:`humanoid_rmpc.app.palette`.

One drawing for every picture of the full body: the snapshot and the video draw a logged tick
(:func:`frame_at`), the live viewer the tick that was just simulated (``LiveView.frame`` in
:mod:`humanoid_rmpc.app.viewer`).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from humanoid_rmpc.app.palette import rgba01

PUSH_SCALE = 0.01  # [m/N] push arrow length per newton
GROUND_LIFT = 0.003  # [m] overlays sit this far above the floor (no z-fighting)
ARROW_LIFT = 0.02  # [m] height of the push arrow drawn on the ground (seen from above)
HEAD_LENGTH = 0.06  # [m] of the push arrow's head


@dataclass(frozen=True)
class OverlayFrame:
    """What is drawn for one tick; positions are world x, y [m]."""

    support: np.ndarray  # (m, 2) vertices of 𝒫, counter-clockwise
    tightened: np.ndarray  # (m', 2) vertices of 𝒫 ⊖ 𝒩 ⊖ KZ
    cop: np.ndarray | None  # (2,) measured CoP; None when no foot carries load
    capture_point: np.ndarray  # (2,) ξ
    com: np.ndarray  # (2,) CoM ground projection
    com_height: float  # [m] where the push arrow ends (at the CoM)
    push: np.ndarray  # (2,) [N]


def frame_at(result, k: int) -> OverlayFrame:
    """The overlay of tick ``k`` of a run's log (``result``: a RunResult)."""
    log, setup = result.log, result.setup
    phase = int(log["phase"][k])
    cop = log["cop"][k]
    return OverlayFrame(
        support=setup.plan.phases[phase].polygon.vertices(),
        tightened=setup.tightened[phase].vertices(),
        cop=cop if np.all(np.isfinite(cop)) else None,
        capture_point=log["capture_point"][k],
        com=log["com"][k],
        com_height=setup.scenario.robot.com_height,
        push=log["push"][k],
    )


def _add(scene: mujoco.MjvScene, kind, size, pos, rgba) -> mujoco.MjvGeom | None:
    """Append one geom to ``scene`` (None when the scene is full)."""
    if scene.ngeom >= scene.maxgeom:
        return None
    geom = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(
        geom,
        kind,
        np.asarray(size, float),
        np.asarray(pos, float),
        np.eye(3).ravel(),
        np.asarray(rgba, np.float32),
    )
    scene.ngeom += 1
    return geom


def _segment(scene, kind, width: float, a, b, rgba) -> None:
    geom = _add(scene, kind, np.zeros(3), np.zeros(3), rgba)
    if geom is not None:
        mujoco.mjv_connector(geom, kind, width, np.asarray(a, float), np.asarray(b, float))


def _polygon(scene, vertices: np.ndarray, rgba, z: float, width: float = 0.004) -> None:
    pts = np.column_stack([vertices, np.full(len(vertices), z)])
    for a, b in zip(pts, np.roll(pts, -1, axis=0), strict=True):
        _segment(scene, mujoco.mjtGeom.mjGEOM_CAPSULE, width, a, b, rgba)


def push_arrow(frame: OverlayFrame, on_ground: bool) -> tuple[np.ndarray, np.ndarray] | None:
    """(start, end) [m] of the push arrow, pointing at the CoM along f; None without a push.
    ``on_ground``: drawn just above the floor (visible from above), else ending at the CoM."""
    if float(np.hypot(*frame.push)) <= 1e-9:
        return None
    height = ARROW_LIFT if on_ground else frame.com_height
    end = np.array([*frame.com, height])
    return end - np.array([*frame.push, 0.0]) * PUSH_SCALE, end


def draw(scene: mujoco.MjvScene, frame: OverlayFrame, push_on_ground: bool = False) -> None:
    """Append the overlay of ``frame`` to ``scene`` (call after ``mjv_updateScene``)."""
    _polygon(scene, frame.support, rgba01("support"), GROUND_LIFT)
    _polygon(scene, frame.tightened, rgba01("tightened"), GROUND_LIFT + 0.001)
    sphere = mujoco.mjtGeom.mjGEOM_SPHERE
    z = GROUND_LIFT + 0.002
    if frame.cop is not None:
        _add(scene, sphere, [0.015] * 3, [*frame.cop, z], rgba01("cop"))
    _add(scene, sphere, [0.012] * 3, [*frame.capture_point, z], rgba01("capture_point"))
    _add(scene, sphere, [0.012] * 3, [*frame.com, z], rgba01("com"))
    arrow = push_arrow(frame, push_on_ground)
    if arrow is not None:
        _arrow(scene, *arrow, rgba01("push"))


def _arrow(scene, start: np.ndarray, end: np.ndarray, rgba) -> None:
    """A capsule shaft and a short arrow head at ``end``: MuJoCo draws nothing for an arrow
    geom longer than about the model's extent (a 2 m push arrow vanished), a capsule of any
    length."""
    length = float(np.linalg.norm(end - start))
    head = min(HEAD_LENGTH, length)
    neck = end - (end - start) * (head / length)
    if length > head:
        _segment(scene, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.006, start, neck, rgba)
    _segment(scene, mujoco.mjtGeom.mjGEOM_ARROW, 0.012, neck, end, rgba)


def draw_scale_bar(scene: mujoco.MjvScene, origin, length: float, rgba) -> None:
    """A ground ruler from ``origin`` (x, y) [m] along +x, ``length`` [m], ticks every 0.01 m."""
    z = GROUND_LIFT
    a = np.array([origin[0], origin[1], z])
    _segment(scene, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.002, a, a + [length, 0.0, 0.0], rgba)
    for i in range(int(round(length / 0.01)) + 1):
        tall = 0.012 if i % 5 == 0 else 0.006
        p = a + [0.01 * i, 0.0, 0.0]
        _segment(scene, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.0012, p, p + [0.0, tall, 0.0], rgba)
