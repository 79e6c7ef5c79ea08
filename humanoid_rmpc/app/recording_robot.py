"""The robot in the Rerun recording: each MuJoCo geom as a rerun archetype in its body's frame
(static), and each body's world pose over the run (from MuJoCo's forward kinematics of the
logged configurations). Part of :mod:`humanoid_rmpc.app.recording` (the SDK's calls stay in
these two modules)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import rerun as rr

if TYPE_CHECKING:
    import mujoco

ROBOT_RATE = 50.0  # [Hz] robot poses are recorded at this rate; everything else every tick τ


def _durations(seconds: np.ndarray) -> rr.TimeColumn:
    from humanoid_rmpc.app.recording import _durations as durations

    return durations(seconds)


def _geom_archetype(m: mujoco.MjModel, g: int):
    """The rerun archetype of MuJoCo geom g in its body's frame, or None (plane, height field)."""
    import mujoco

    from humanoid_rmpc.robot.model import rotation_from_wxyz

    kind = int(m.geom_type[g])
    size, pos = np.array(m.geom_size[g]), np.array(m.geom_pos[g])
    quat = np.array(m.geom_quat[g])[[1, 2, 3, 0]]  # MuJoCo (w, x, y, z) -> rerun (x, y, z, w)
    color = np.round(255 * np.array(m.geom_rgba[g])).astype(np.uint8)
    solid = rr.components.FillMode.Solid
    G = mujoco.mjtGeom
    if kind == int(G.mjGEOM_BOX):
        return rr.Boxes3D(
            half_sizes=[size], centers=[pos], quaternions=[quat], colors=[color], fill_mode=solid
        )
    if kind in (int(G.mjGEOM_SPHERE), int(G.mjGEOM_ELLIPSOID)):
        half = np.full(3, size[0]) if kind == int(G.mjGEOM_SPHERE) else size
        return rr.Ellipsoids3D(
            half_sizes=[half], centers=[pos], quaternions=[quat], colors=[color], fill_mode=solid
        )
    if kind == int(G.mjGEOM_CYLINDER):
        return rr.Cylinders3D(
            lengths=[2 * size[1]],
            radii=[size[0]],
            centers=[pos],
            quaternions=[quat],
            colors=[color],
            fill_mode=solid,
        )
    if kind == int(G.mjGEOM_CAPSULE):  # rerun's capsule runs from its origin along +z
        start = pos - rotation_from_wxyz(m.geom_quat[g])[:, 2] * size[1]
        return rr.Capsules3D(
            lengths=[2 * size[1]],
            radii=[size[0]],
            translations=[start],
            quaternions=[quat],
            colors=[color],
            fill_mode=solid,
        )
    if kind == int(G.mjGEOM_MESH):
        mesh = int(m.geom_dataid[g])
        v0, nv = int(m.mesh_vertadr[mesh]), int(m.mesh_vertnum[mesh])
        f0, nf = int(m.mesh_faceadr[mesh]), int(m.mesh_facenum[mesh])
        vertices = m.mesh_vert[v0 : v0 + nv] @ rotation_from_wxyz(m.geom_quat[g]).T + pos
        return rr.Mesh3D(
            vertex_positions=vertices,
            triangle_indices=m.mesh_face[f0 : f0 + nf],
            albedo_factor=color,
        )
    return None


def log_robot(
    rec: rr.RecordingStream,
    mj_model: mujoco.MjModel,
    times: np.ndarray,
    qpos: np.ndarray,
    rate: float = ROBOT_RATE,
) -> None:
    """The robot's geoms (static, per body) and each body's world pose from MuJoCo's forward
    kinematics of the logged configurations ``qpos`` (n, nq) at ``times`` [s], subsampled to
    ``rate`` [Hz]."""
    import mujoco

    m = mj_model
    qpos = np.asarray(qpos, dtype=float)
    if qpos.ndim != 2 or qpos.shape != (len(times), m.nq):
        raise ValueError(f"qpos must be ({len(times)}, {m.nq}) to match the log, got {qpos.shape}")
    if len(times) == 0:
        return
    dt = float(times[1] - times[0]) if len(times) > 1 else 1.0  # [s]
    frames = np.arange(0, len(times), max(1, round(1.0 / (rate * dt))))
    paths = {}
    for g in range(m.ngeom):
        body = int(m.geom_bodyid[g])
        archetype = _geom_archetype(m, g) if body > 0 else None
        if archetype is None:
            continue
        if body not in paths:
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, body) or f"body_{body}"
            paths[body] = f"world/robot/{rr.escape_entity_path_part(name)}"
        geom = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom_{g}"
        rec.log(f"{paths[body]}/{rr.escape_entity_path_part(geom)}", archetype, static=True)
    d = mujoco.MjData(m)
    positions = np.empty((len(frames), m.nbody, 3))
    quaternions = np.empty((len(frames), m.nbody, 4))
    for i, k in enumerate(frames):
        d.qpos[:] = qpos[k]
        mujoco.mj_kinematics(m, d)
        positions[i] = d.xpos
        quaternions[i] = d.xquat
    quaternions = quaternions[:, :, [1, 2, 3, 0]]  # (w, x, y, z) -> (x, y, z, w)
    index = _durations(times[frames])
    for body, path in paths.items():
        columns = rr.Transform3D.columns(
            translation=positions[:, body], quaternion=quaternions[:, body]
        )
        rec.send_columns(path, indexes=[index], columns=columns, strict=True)
