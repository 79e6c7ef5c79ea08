"""Loading a robot by name (:mod:`humanoid_rmpc.robots`) into MuJoCo and Pinocchio, checked.

An MJCF robot (``hrp2_like``): the scene (world, floor, light) is loaded into MuJoCo and the
robot file it includes into Pinocchio (Pinocchio's MJCF parser does not follow ``<include>``),
so both read the same robot description. A URDF robot (``talos``, ``g1``): both read the
package's URDF, see :mod:`humanoid_rmpc.robot.urdf_scene`. Either way the two libraries must
agree on the mass and the CoM at the ``stand`` keyframe before the model is returned.
"""

from __future__ import annotations

import copy
import functools
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from humanoid_rmpc.errors import ModelError
from humanoid_rmpc.robot.joint_map import JointMap
from humanoid_rmpc.robot.model import STAND_KEY, RobotModel
from humanoid_rmpc.robot.stand import posture_configuration, stand_configuration
from humanoid_rmpc.robot.urdf_scene import build_mujoco, build_pinocchio
from humanoid_rmpc.robots import DEFAULT_ROBOT, ROBOTS, description
from humanoid_rmpc.robots.description import RobotDescription, UrdfSource

DEFAULT_SCENE = description(DEFAULT_ROBOT).source.path()
_AGREEMENT_TOL = 1e-9  # [kg], [m]: MuJoCo and Pinocchio must agree to rounding


def _robot_file(scene_path: Path) -> Path:
    """The file Pinocchio reads: the scene's one included robot file, or the scene itself."""
    try:
        root = ET.parse(scene_path).getroot()
    except ET.ParseError as exc:
        raise ModelError(f"{scene_path}: not well-formed XML ({exc})") from exc
    includes = [scene_path.parent / inc.get("file", "") for inc in root.iter("include")]
    missing = [str(p) for p in includes if not p.is_file()]
    if missing:
        raise ModelError(f"{scene_path}: included file(s) not found: {missing}")
    with_bodies = [p for p in includes if ET.parse(p).getroot().find("worldbody/body") is not None]
    if root.find("worldbody/body") is not None:
        with_bodies.append(scene_path)
    if len(with_bodies) != 1:
        raise ModelError(
            f"{scene_path}: expected exactly one file defining the robot's bodies, got "
            f"{[str(p) for p in with_bodies]}"
        )
    return with_bodies[0]


def load_robot(robot: str | Path | None = None) -> RobotModel:
    """Load a robot into MuJoCo and Pinocchio, check they agree, map indices.

    ``robot`` is a name of :mod:`humanoid_rmpc.robots` (default ``hrp2_like``) or the path of an
    MJCF scene (or robot file). Raises :class:`ModelError` when a file is missing or the two
    libraries disagree on the model.
    """
    if robot is None:
        robot = DEFAULT_ROBOT
    if isinstance(robot, str) and robot in ROBOTS:
        desc = description(robot)
        if isinstance(desc.source, UrdfSource):
            return _load_urdf(desc)
        return _load_mjcf(desc.source.path(), desc)
    return _load_mjcf(Path(robot), None)


def _load_mjcf(path: Path, desc: RobotDescription | None) -> RobotModel:
    if not path.is_file():
        raise ModelError(f"robot scene file not found: {path}")
    robot_file = _robot_file(path)
    try:
        mj_model = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        raise ModelError(f"MuJoCo cannot load {path}: {exc}") from exc
    try:
        pin_model = pin.buildModelFromMJCF(str(robot_file))
    except (RuntimeError, ValueError) as exc:
        raise ModelError(f"Pinocchio cannot load {robot_file}: {exc}") from exc
    pin_model.gravity.linear = np.array(mj_model.opt.gravity)
    robot = RobotModel(mj_model, pin_model, path, desc)
    _check_agreement(robot)
    return robot


@functools.cache
def _built_urdf(name: str) -> tuple[mujoco.MjModel, pin.Model]:
    """MuJoCo and Pinocchio models of a URDF robot with its computed ``stand`` keyframe, built
    once per process (compiling the meshes takes 0.1-0.4 s); callers get copies."""
    desc = description(name)
    pin_model = build_pinocchio(desc)
    mj_model = build_mujoco(desc, pin_model.nq)
    pin_model.gravity.linear = np.array(mj_model.opt.gravity)
    stand = desc.stand
    if stand.srdf_state is not None:
        posture = _srdf_posture(desc, pin_model)
    else:
        posture = posture_configuration(pin_model, dict(stand.posture))
    q = stand_configuration(
        pin_model,
        (pin_model.getFrameId("left_sole"), pin_model.getFrameId("right_sole")),
        pin_model.getFrameId(desc.base_frame),
        posture,
        stand.feet_half_distance,
    )
    mj_model.key_qpos[mj_model.key(STAND_KEY).id] = JointMap(mj_model, pin_model).q_to_mj(q)
    return mj_model, pin_model


def _srdf_posture(desc: RobotDescription, pin_model: pin.Model) -> np.ndarray:
    """The SRDF's reference configuration ``stand.srdf_state`` (joints the model lacks, e.g.
    locked ones, are skipped)."""
    srdf = desc.source.root() / desc.source.srdf
    try:
        pin.loadReferenceConfigurations(pin_model, str(srdf), False)
    except (RuntimeError, ValueError) as exc:
        raise ModelError(f"Pinocchio cannot read {srdf}: {exc}") from exc
    state = desc.stand.srdf_state
    if state not in pin_model.referenceConfigurations:
        raise ModelError(f"{srdf}: no group_state {state!r}")
    return np.array(pin_model.referenceConfigurations[state])


def _load_urdf(desc: RobotDescription) -> RobotModel:
    mj_model, pin_model = _built_urdf(desc.name)
    robot = RobotModel(copy.deepcopy(mj_model), pin_model.copy(), desc.source.path(), desc)
    _check_agreement(robot)
    return robot


def _check_agreement(robot: RobotModel) -> None:
    """Mass and whole-body CoM at the stand keyframe must agree between MuJoCo and Pinocchio."""
    root = robot._root_body()
    mj_mass = float(robot.mj_model.body_subtreemass[root])
    if abs(mj_mass - robot.mass) > _AGREEMENT_TOL * max(1.0, mj_mass):
        raise ModelError(
            f"total mass: MuJoCo {mj_mass} kg, Pinocchio {robot.mass} kg "
            "(give every body an explicit <inertial>)"
        )
    data = mujoco.MjData(robot.mj_model)
    data.qpos[:] = robot.stand_qpos
    mujoco.mj_kinematics(robot.mj_model, data)
    mujoco.mj_comPos(robot.mj_model, data)
    pin_com = pin.centerOfMass(robot.pin_model, robot.pin_model.createData(), robot.stand_q)
    gap = float(np.max(np.abs(pin_com - data.subtree_com[root])))
    if gap > _AGREEMENT_TOL:
        raise ModelError(f"CoM at {STAND_KEY!r}: MuJoCo and Pinocchio differ by {gap} m")
