"""The numbers a scenario takes from a robot model: mass, CoM height, sole size, stand soles.

They are what the theory needs from the robot (ω = √(g / c_z), v = −f / (m ω²), 𝒫 from the sole
rectangle), computed once per robot and process from the loaded model, so that a scenario
naming a robot gets them from the model and a scenario contradicting them is refused.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import mujoco
import numpy as np

from humanoid_rmpc.robot.loading import load_robot
from humanoid_rmpc.robot.model import SIDES


@dataclass(frozen=True)
class RobotDimensions:
    name: str
    mass: float  # [kg]
    com_height: float  # [m] CoM above the soles at the stand keyframe
    sole_length: float  # [m]
    sole_width: float  # [m]
    stand_soles: dict[str, tuple[float, float, float]]  # side -> sole centre (x, y, yaw) [m, rad]
    fall_base_height: float  # [m]
    base_height: float  # [m] the base at the stand keyframe


@functools.cache
def robot_dimensions(name: str) -> RobotDimensions:
    """The :class:`RobotDimensions` of the robot ``name`` (raises ModelError like load_robot)."""
    robot = load_robot(name)
    m = robot.mj_model
    data = mujoco.MjData(m)
    data.qpos[:] = robot.stand_qpos
    mujoco.mj_kinematics(m, data)
    mujoco.mj_comPos(m, data)
    soles = {}
    for side in SIDES:
        sid = robot.sole_site_ids[side]
        rot = data.site_xmat[sid].reshape(3, 3)
        x, y, _ = data.site_xpos[sid]
        soles[side] = (float(x), float(y), float(np.arctan2(rot[1, 0], rot[0, 0])))
    ground = np.mean([data.site_xpos[sid][2] for sid in robot.sole_site_ids.values()])
    hx, hy = robot.sole_half_extents
    return RobotDimensions(
        name=name,
        mass=robot.mass,
        com_height=float(data.subtree_com[robot.root_body_id][2] - ground),
        sole_length=2.0 * hx,
        sole_width=2.0 * hy,
        stand_soles=soles,
        fall_base_height=robot.description.fall_base_height,
        base_height=float(data.xpos[robot.root_body_id][2] - ground),
    )
