"""Measured contact: the Center of Pressure (CoP) from MuJoCo contact forces, and the fall flag.

The CoP is computed from the simulator's contact forces, never from a controller's plan. With
contact points r_i = (x_i, y_i, z_i) and world forces f_i on the robot, the CoP on the horizontal
ground plane z = z_0 is the point about which the horizontal moments of all contact forces vanish:

    p_x = Σ (x_i f_iz − (z_i − z_0) f_ix) / Σ f_iz,
    p_y = Σ (y_i f_iz − (z_i − z_0) f_iy) / Σ f_iz.

The sums are taken from MuJoCo's per-body contact wrenches (``cfrc_ext``) rather than contact by
contact: the same numbers (tests/test_model_standing.py checks them against ``mj_contactForce``
contact by contact) at ~15 µs a call instead of ~45 µs.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np

from humanoid_rmpc.robot.model import SIDES, RobotModel

MIN_NORMAL_FORCE = 1.0  # [N] below this a foot (or the robot) counts as unloaded: CoP undefined


class FootContact(NamedTuple):
    """Contact on one foot: total world force on the foot, its own CoP, and the free moment:
    the foot's contact wrench is (force, [0, 0, moment_z]) at (cop, z0)."""

    force: np.ndarray  # (3,) [N] world frame, sum of the foot's contact forces
    cop: np.ndarray | None  # (2,) [m] world x, y on the ground plane; None when unloaded
    moment_z: float = 0.0  # [N m] vertical moment about the CoP (0 when unloaded)


class ContactMeasurement(NamedTuple):
    """What the contact forces say at one instant."""

    cop: (
        np.ndarray | None
    )  # (2,) [m] CoP of all foot contacts on the ground plane; None if airborne
    normal_force: float  # [N] sum of the vertical contact forces on the feet
    feet: dict[str, FootContact]  # per side ("left", "right")
    other_contact: bool  # a robot geom that is not a foot geom touches something: a fall


def ground_height(robot: RobotModel, mj_data: mujoco.MjData) -> float:
    """Height z_0 [m] of the ground plane: the floor geom's, or 0 m without a floor."""
    if robot.floor_geom_id is None:
        return 0.0
    return float(mj_data.geom_xpos[robot.floor_geom_id, 2])


def measured_cop(
    mj_model: mujoco.MjModel,
    mj_data: mujoco.MjData,
    robot: RobotModel,
    min_normal_force: float = MIN_NORMAL_FORCE,
) -> ContactMeasurement:
    """CoP, total normal force and per-foot forces from the contacts of ``mj_data`` (after a step
    or ``mj_forward``). Contacts between two geoms of the robot are ignored.

    The contact forces of each foot are summed by MuJoCo: ``mj_rnePostConstraint`` fills
    ``cfrc_ext``, each body's external wrench from its contacts (elliptic or pyramidal cones
    alike), as [moment, force] about the robot's CoM ``subtree_com[root]`` in world axes; a foot's
    wrench is the sum over its bodies. ``cfrc_ext`` also holds the bodies' ``xfrc_applied``,
    which is taken out again; forces applied as ``qfrc_applied`` (the pushes) are not in it."""
    mujoco.mj_rnePostConstraint(mj_model, mj_data)
    z0 = ground_height(robot, mj_data)
    com = mj_data.subtree_com[robot.root_body_id]
    cx, cy, cz = com.tolist()
    wrenches = mj_data.cfrc_ext
    if mj_data.xfrc_applied.any():  # cfrc_ext includes them: keep the contacts' share only
        applied = mj_data.xfrc_applied[robot.foot_body_ids]  # [f, τ] at each body's CoM
        wrenches = wrenches.copy()
        arm = mj_data.xipos[robot.foot_body_ids] - com
        wrenches[robot.foot_body_ids, :3] -= applied[:, 3:] + np.cross(arm, applied[:, :3])
        wrenches[robot.foot_body_ids, 3:] -= applied[:, :3]
    per_foot = (robot.foot_body_weights @ wrenches).tolist()  # (2, 6)
    feet = {}
    total = [0.0, 0.0, 0.0, 0.0, 0.0]  # force [N], moment about the ground plane [N m]
    for k, side in enumerate(SIDES):
        mx, my, mz, fx, fy, fz = per_foot[k]
        # moment about the world origin, then the CoP on the plane z = z0 where the
        # horizontal moment vanishes: p_x = (z0 f_x − M_y) / f_z, p_y = (M_x + z0 f_y) / f_z
        moment_x = mx + cy * fz - cz * fy + z0 * fy
        moment_y = -(my + cz * fx - cx * fz) + z0 * fx
        for i, value in enumerate((fx, fy, fz, moment_y, moment_x)):
            total[i] += value
        if fz > min_normal_force:
            px, py = moment_y / fz, moment_x / fz
            cop = np.array([px, py])
            free = mz + (cx - px) * fy - (cy - py) * fx  # moment about the CoP's vertical
        else:
            cop, free = None, 0.0
        feet[side] = FootContact(force=np.array([fx, fy, fz]), cop=cop, moment_z=free)
    fz = total[2]
    cop = np.array([total[3] / fz, total[4] / fz]) if fz > min_normal_force else None
    return ContactMeasurement(
        cop=cop, normal_force=fz, feet=feet, other_contact=link_touches(mj_data, robot)
    )


def normal_forces(
    mj_model: mujoco.MjModel, mj_data: mujoco.MjData, robot: RobotModel
) -> tuple[float, float] | None:
    """The vertical contact force [N] on each foot (left, right), as :func:`measured_cop` sums
    it, without the CoP; None when a wrench is applied to a body (then use
    :func:`measured_cop`, which takes it out)."""
    if mj_data.xfrc_applied.any():
        return None
    mujoco.mj_rnePostConstraint(mj_model, mj_data)
    left, right = (robot.foot_body_weights @ mj_data.cfrc_ext[:, 5]).tolist()
    return left, right


def link_touches(mj_data: mujoco.MjData, robot: RobotModel) -> bool:
    """Whether a robot geom off the feet touches something that is not the robot."""
    pairs = mj_data.contact.geom[: mj_data.ncon].tolist()  # a few pairs: no numpy per pair
    links, robot_geoms = robot.link_geom_ids, robot.robot_geom_ids
    for a, b in pairs:
        if (a in links or b in links) and ((a in robot_geoms) != (b in robot_geoms)):
            return True
    return False


def sole_corners(robot: RobotModel, mj_data: mujoco.MjData, side: str) -> np.ndarray:
    """World x, y (4×2) [m] of a sole's contact rectangle corners, counter-clockwise."""
    hx, hy = robot.sole_half_extents
    sid = robot.sole_site_ids[side]
    rot = mj_data.site_xmat[sid].reshape(3, 3)
    local = np.array([[hx, hy, 0.0], [-hx, hy, 0.0], [-hx, -hy, 0.0], [hx, -hy, 0.0]])
    return (mj_data.site_xpos[sid] + local @ rot.T)[:, :2]
