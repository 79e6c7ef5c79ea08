"""Every robot read by MuJoCo and Pinocchio: agreement, conversions, Jacobians; hrp2_like's README.

The agreement tests run on each robot of :mod:`humanoid_rmpc.robots` (hrp2_like from its MJCF,
TALOS and G1 from example-robot-data's URDFs); the tests after them are about hrp2_like's files.
"""

from __future__ import annotations

import copy
import re
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from humanoid_rmpc.errors import ModelError
from humanoid_rmpc.robot.loading import DEFAULT_SCENE, load_robot
from humanoid_rmpc.robot.model import RobotModel
from humanoid_rmpc.robots import ROBOT_NAMES

MODELS = Path(__file__).resolve().parents[1] / "models"
SCENES = sorted(MODELS.glob("*/scene.xml"))
TOL = 1e-9  # [m], [kg]: the two libraries compute the same kinematics to rounding


@pytest.fixture(scope="module", params=ROBOT_NAMES)
def robot(request) -> RobotModel:
    """Each robot in turn."""
    return load_robot(request.param)


@pytest.fixture(scope="module")
def hrp2() -> RobotModel:
    return load_robot("hrp2_like")


def random_state(robot: RobotModel, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A MuJoCo (qpos, qvel): joints uniform within limits, any base pose, random velocities."""
    m = robot.mj_model
    qpos = robot.stand_qpos.copy()
    qpos[:3] += rng.uniform(-0.5, 0.5, 3)
    quat = rng.normal(size=4)
    qpos[3:7] = quat / np.linalg.norm(quat)
    for j in range(m.njnt):
        if int(m.jnt_type[j]) == int(mujoco.mjtJoint.mjJNT_HINGE):
            qpos[m.jnt_qposadr[j]] = rng.uniform(*m.jnt_range[j])
    return qpos, rng.normal(size=m.nv)


def mj_kinematics(robot: RobotModel, qpos: np.ndarray, qvel: np.ndarray | None = None):
    data = mujoco.MjData(robot.mj_model)
    data.qpos[:] = qpos
    if qvel is not None:
        data.qvel[:] = qvel
    mujoco.mj_forward(robot.mj_model, data)
    mujoco.mj_subtreeVel(robot.mj_model, data)
    return data


def free_joint_map(robot: RobotModel, qpos: np.ndarray) -> np.ndarray:
    """T with qvel = T v: the base linear velocity is rotated body → world, the rest is permuted."""
    T = np.zeros((robot.nv, robot.nv))
    q = robot.q_from_mj(qpos)
    for i in range(robot.nv):
        T[:, i] = robot.v_to_mj(q, np.eye(robot.nv)[i])
    return T


SIZES = {  # (mass [kg], nq, nv, actuated joints)
    "hrp2_like": (58.0, 37, 36, 30),
    "talos": (90.272192, 37, 36, 30),  # the URDF's link masses summed; grippers locked
    "g1": (33.34114202, 36, 35, 29),
}


def test_mass_and_sizes_agree(robot: RobotModel) -> None:
    m = robot.mj_model
    mass, nq, nv, nu = SIZES[robot.description.name]
    assert robot.mass == pytest.approx(mass, abs=TOL)
    assert float(np.sum(m.body_mass)) == pytest.approx(robot.mass, abs=TOL)
    # same sizes; the known difference is the quaternion order, one extra coordinate per free joint
    assert (robot.nq, robot.nv) == (m.nq, m.nv) == (nq, nv)
    assert robot.nq - robot.nv == 1
    assert robot.nu == m.nu == nu == len(robot.joint_names)
    assert set(robot.joint_names) == {m.joint(j).name for j in range(1, m.njnt)}
    assert robot.pin_model.gravity.linear == pytest.approx(m.opt.gravity)


def test_stand_keyframe_places_com_over_the_sole_midpoint(hrp2: RobotModel) -> None:
    robot = hrp2
    data = mj_kinematics(robot, robot.stand_qpos)
    com = data.subtree_com[0]
    soles = {side: data.site_xpos[sid] for side, sid in robot.sole_site_ids.items()}
    assert soles["left"] == pytest.approx([0.0, 0.1, 0.0], abs=1e-6)
    assert soles["right"] == pytest.approx([0.0, -0.1, 0.0], abs=1e-6)
    assert com == pytest.approx([0.0, 0.0, 0.80], abs=1e-6)
    for sid in robot.sole_site_ids.values():  # soles flat and aligned with the world axes
        assert data.site_xmat[sid].reshape(3, 3) == pytest.approx(np.eye(3), abs=1e-6)
    base_rot = data.xmat[robot.mj_model.body(robot.base_body_name).id].reshape(3, 3)
    assert base_rot == pytest.approx(np.eye(3), abs=1e-9)
    assert robot.sole_half_extents == pytest.approx((0.12, 0.07), abs=1e-12)
    # knees slightly bent, within their limits
    knee = robot.stand_q[robot.actuated_q_indices[robot.joint_names.index("left_knee")]]
    assert 0.2 < knee < 1.2


@pytest.mark.parametrize("seed", range(10))
def test_com_and_frames_agree_at_random_configurations(robot: RobotModel, seed: int) -> None:
    qpos, _ = random_state(robot, np.random.default_rng(seed))
    data = mj_kinematics(robot, qpos)
    q = robot.q_from_mj(qpos)
    pdata = robot.pin_model.createData()
    com = pin.centerOfMass(robot.pin_model, pdata, q)
    pin.updateFramePlacements(robot.pin_model, pdata)
    assert np.max(np.abs(com - data.subtree_com[0])) < TOL
    m = robot.mj_model
    sites = [m.site(i).name for i in range(m.nsite)]
    assert {"left_sole", "right_sole"} <= set(sites)
    for name in sites:
        placement = pdata.oMf[robot.frame_id(name)]
        sid = robot.site_id(name)
        assert np.max(np.abs(placement.translation - data.site_xpos[sid])) < TOL
        assert np.max(np.abs(placement.rotation - data.site_xmat[sid].reshape(3, 3))) < TOL
    bodies = 0  # every moving body: its frame is Pinocchio's body frame of the same name
    for b in range(1, m.nbody):
        name = m.body(b).name
        if m.body_jntnum[b] == 0 or not robot.pin_model.existFrame(name, pin.FrameType.BODY):
            continue
        placement = pdata.oMf[robot.pin_model.getFrameId(name, pin.FrameType.BODY)]
        assert np.max(np.abs(placement.translation - data.xpos[b])) < TOL, name
        assert np.max(np.abs(placement.rotation - data.xmat[b].reshape(3, 3))) < TOL, name
        bodies += 1
    assert bodies == robot.nu + 1  # one body per hinge, and the base


@pytest.mark.parametrize("seed", range(5))
def test_conversions_round_trip(robot: RobotModel, seed: int) -> None:
    qpos, qvel = random_state(robot, np.random.default_rng(seed))
    q = robot.q_from_mj(qpos)
    v = robot.v_from_mj(qpos, qvel)
    assert robot.q_to_mj(q) == pytest.approx(qpos, abs=1e-15)
    assert robot.v_to_mj(q, v) == pytest.approx(qvel, abs=1e-12)
    assert np.linalg.norm(q[3:7]) == pytest.approx(1.0, abs=1e-12)
    # the base linear velocity changes frame (world in MuJoCo, body in Pinocchio), not its norm
    assert np.linalg.norm(v[:3]) == pytest.approx(np.linalg.norm(qvel[:3]), abs=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_com_and_sole_velocities_agree(robot: RobotModel, seed: int) -> None:
    qpos, qvel = random_state(robot, np.random.default_rng(100 + seed))
    data = mj_kinematics(robot, qpos, qvel)
    q, v = robot.q_from_mj(qpos), robot.v_from_mj(qpos, qvel)
    pdata = robot.pin_model.createData()
    pin.centerOfMass(robot.pin_model, pdata, q, v)
    assert np.max(np.abs(pdata.vcom[0] - data.subtree_linvel[0])) < TOL
    pin.forwardKinematics(robot.pin_model, pdata, q, v)
    for side, fid in robot.sole_frame_ids.items():
        twist = pin.getFrameVelocity(robot.pin_model, pdata, fid, pin.LOCAL_WORLD_ALIGNED)
        mj_twist = np.zeros(6)  # [angular, linear], world axes, at the site
        mujoco.mj_objectVelocity(
            robot.mj_model, data, mujoco.mjtObj.mjOBJ_SITE, robot.sole_site_ids[side], mj_twist, 0
        )
        assert np.max(np.abs(twist.linear - mj_twist[3:])) < TOL
        assert np.max(np.abs(twist.angular - mj_twist[:3])) < TOL


@pytest.mark.parametrize("seed", range(3))
def test_foot_jacobians_match_finite_differences(robot: RobotModel, seed: int) -> None:
    m = robot.mj_model
    qpos, _ = random_state(robot, np.random.default_rng(200 + seed))
    q = robot.q_from_mj(qpos)
    pdata = robot.pin_model.createData()
    pin.computeJointJacobians(robot.pin_model, pdata, q)
    pin.updateFramePlacements(robot.pin_model, pdata)
    h = 1e-6  # [s] central differences: truncation O(h²), rounding O(1e-16 / h)
    data = mujoco.MjData(m)
    for side, fid in robot.sole_frame_ids.items():
        J = pin.getFrameJacobian(robot.pin_model, pdata, fid, pin.LOCAL_WORLD_ALIGNED)
        sid = robot.sole_site_ids[side]
        J_fd = np.zeros((6, robot.nv))
        for i in range(robot.nv):
            qvel = robot.v_to_mj(q, np.eye(robot.nv)[i])
            poses = []
            for sign in (1.0, -1.0):
                data.qpos[:] = qpos
                mujoco.mj_integratePos(m, data.qpos, qvel, sign * h)
                mujoco.mj_kinematics(m, data)
                poses.append((data.site_xpos[sid].copy(), data.site_xmat[sid].reshape(3, 3).copy()))
            (p_plus, r_plus), (p_minus, r_minus) = poses
            J_fd[:3, i] = (p_plus - p_minus) / (2 * h)
            J_fd[3:, i] = pin.log3(r_plus @ r_minus.T) / (2 * h)  # world-frame angular rate
        assert np.max(np.abs(J - J_fd)) < 1e-6


@pytest.mark.parametrize("seed", range(3))
def test_mass_matrix_and_bias_forces_agree(robot: RobotModel, seed: int) -> None:
    """M_pin = Tᵀ M_mj T and b_pin = Tᵀ b_mj with qvel = T v (armature included in both)."""
    qpos, qvel = random_state(robot, np.random.default_rng(300 + seed))
    data = mj_kinematics(robot, qpos, qvel)
    M_mj = np.zeros((robot.nv, robot.nv))
    mujoco.mj_fullM(robot.mj_model, data, M_mj)
    q, v = robot.q_from_mj(qpos), robot.v_from_mj(qpos, qvel)
    T = free_joint_map(robot, qpos)
    M_pin = pin.crba(robot.pin_model, robot.pin_model.createData(), q)
    assert np.max(np.abs(M_pin - T.T @ M_mj @ T)) < 1e-9
    # qvel = T(q) v, so qacc = T v̇ + Ṫ v: the bias differs by M_mj Ṫ v (a_to_mj at v̇ = 0)
    b_pin = pin.rnea(robot.pin_model, robot.pin_model.createData(), q, v, np.zeros(robot.nv))
    frame_rate = robot.a_to_mj(q, v, np.zeros(robot.nv))
    assert np.max(np.abs(frame_rate)) > 1e-3  # the correction matters at these velocities
    assert np.max(np.abs(b_pin - T.T @ (data.qfrc_bias + M_mj @ frame_rate))) < 1e-9
    bias_mj = data.qfrc_bias + M_mj @ frame_rate
    assert np.max(np.abs(b_pin - robot.force_from_mj(qpos, bias_mj))) < 1e-9


def test_euler_step_is_the_implicitfast_step(robot: RobotModel) -> None:
    """A robot with damped hinges runs MuJoCo's Euler integrator, which then integrates the
    joint damping implicitly (M + h D): with joint damping the only velocity-dependent force
    (motors of fixed gain), that is implicitfast's step. Standing on the floor (sole contacts)
    with random joint velocities and torques, 100 steps of each agree bit for bit, while an
    explicit damping (eulerdamp off) parts them. A robot without damping (G1) keeps
    implicitfast."""
    m = robot.mj_model
    damped = bool((m.dof_damping[6:] > 0).any())
    if not damped:
        assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        return
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER
    implicit = copy.deepcopy(m)
    implicit.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    explicit = copy.deepcopy(m)
    explicit.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_EULERDAMP)
    velocities = np.random.default_rng(3).uniform(-0.5, 0.5, m.nv - 6)  # [rad/s]
    torques = np.random.default_rng(7).uniform(-0.05, 0.05, robot.nu) * robot.torque_limits
    runs = []
    for model in (m, implicit, explicit):
        data = mujoco.MjData(model)
        data.qpos[:] = robot.stand_qpos
        data.qvel[6:] = velocities
        data.ctrl[:] = robot.ctrl_from_joint_torques(torques)  # [N m]
        trace = []
        for _ in range(100):
            mujoco.mj_step(model, data)
            trace.append(np.concatenate([data.qpos, data.qvel, data.qacc]))
        assert data.ncon > 0  # standing on its soles
        runs.append(np.array(trace))
    euler, implicitfast, undamped = runs
    assert np.array_equal(euler, implicitfast)
    assert np.abs(undamped - implicitfast).max() > 1e-9


@pytest.mark.parametrize("seed", range(3))
def test_forward_dynamics_agree(robot: RobotModel, seed: int) -> None:
    """Pinocchio's ABA with the actuator torques and joint damping gives MuJoCo's qacc.

    Contacts are disabled (the random base poses may put links through the floor); MuJoCo's
    qacc after mj_forward is the explicit one (implicit damping acts inside the integrator only)."""
    m = copy.deepcopy(robot.mj_model)
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    rng = np.random.default_rng(400 + seed)
    qpos, qvel = random_state(robot, rng)
    tau = rng.uniform(-0.9, 0.9, robot.nu) * robot.torque_limits  # [N m]
    data = mujoco.MjData(m)
    data.qpos[:], data.qvel[:] = qpos, qvel
    data.ctrl[:] = robot.ctrl_from_joint_torques(tau)
    mujoco.mj_forward(m, data)
    assert data.ncon == 0
    q, v = robot.q_from_mj(qpos), robot.v_from_mj(qpos, qvel)
    tau_full = -robot.dof_damping * v  # [N m] viscous joint friction
    tau_full[robot.actuated_v_indices] += tau
    a = pin.aba(robot.pin_model, robot.pin_model.createData(), q, v, tau_full)
    assert np.max(np.abs(robot.a_to_mj(q, v, a) - data.qacc)) < 1e-7
    assert np.max(np.abs(robot.a_from_mj(qpos, qvel, data.qacc) - a)) < 1e-7


def test_joint_torques_reach_the_right_joints(robot: RobotModel) -> None:
    """ctrl_from_joint_torques → MuJoCo qfrc_actuator lands on the dof of each named joint."""
    m = robot.mj_model
    dof_order = [robot.joint_names.index(m.joint(m.actuator_trnid[a, 0]).name) for a in range(m.nu)]
    if robot.description.name == "hrp2_like":  # this model's actuator order is not its dof order
        assert dof_order != sorted(dof_order)
    rng = np.random.default_rng(7)
    tau = rng.uniform(-0.9, 0.9, robot.nu) * robot.torque_limits  # [N m] within limits
    data = mujoco.MjData(m)
    data.qpos[:] = robot.stand_qpos
    data.ctrl[:] = robot.ctrl_from_joint_torques(tau)
    mujoco.mj_forward(m, data)
    generalized = robot.force_from_mj(data.qpos, data.qfrc_actuator)
    expected = np.zeros(robot.nv)
    expected[robot.actuated_v_indices] = tau
    assert generalized == pytest.approx(expected, abs=1e-12)
    assert robot.joint_torques_from_ctrl(data.ctrl) == pytest.approx(tau, abs=1e-12)
    for k, name in enumerate(robot.joint_names):
        assert robot.torque_limits[k] == m.actuator(name).forcerange[1]
        pin_joint = robot.pin_model.joints[robot.pin_model.getJointId(name)]
        assert pin_joint.idx_v == robot.actuated_v_indices[k]


def test_inertias_are_those_of_the_link_geoms(hrp2: RobotModel) -> None:
    robot = hrp2
    m = robot.mj_model
    for b in range(1, m.nbody):
        name = m.body(b).name
        geom = m.geom(f"{name}_geom")
        mass, size = m.body_mass[b], geom.size
        if int(geom.type[0]) == int(mujoco.mjtGeom.mjGEOM_BOX):
            sx, sy, sz = 2 * size
            expected = mass / 12 * np.array([sy**2 + sz**2, sx**2 + sz**2, sx**2 + sy**2])
        else:
            assert int(geom.type[0]) == int(mujoco.mjtGeom.mjGEOM_CYLINDER)
            r, h = size[0], 2 * size[1]
            expected = mass * np.array([(3 * r**2 + h**2) / 12, (3 * r**2 + h**2) / 12, r**2 / 2])
        assert m.body_ipos[b] == pytest.approx(geom.pos, abs=1e-12), name
        assert m.body_iquat[b] == pytest.approx([1, 0, 0, 0], abs=1e-12), name
        assert np.sort(m.body_inertia[b]) == pytest.approx(np.sort(expected), rel=1e-5), name
        assert mass > 0 and np.all(expected > 0), name


def test_collision_filter_soles_touch_the_floor_links_never_each_other(robot: RobotModel) -> None:
    m = robot.mj_model

    def collide(a: int, b: int) -> bool:
        ct, ca = m.geom_contype, m.geom_conaffinity
        return bool((ct[a] & ca[b]) or (ct[b] & ca[a]))

    robot_geoms = sorted(robot.robot_geom_ids)
    colliding = [g for g in robot_geoms if m.geom_contype[g] or m.geom_conaffinity[g]]
    assert not any(collide(a, b) for a in colliding for b in colliding)
    assert all(collide(g, robot.floor_geom_id) for g in colliding)
    for side, geoms in robot.sole_geom_ids.items():
        assert len(geoms) == 4
        for g in geoms:
            assert m.geom_friction[g, 0] == 1.0 and m.geom_priority[g] > 0
            assert m.geom(g).name.startswith(f"{side}_sole")
    # at stand only the sole geoms touch the floor
    data = mj_kinematics(robot, robot.stand_qpos)
    touching = {int(data.contact[i].geom2) for i in range(data.ncon)}
    touching |= {int(data.contact[i].geom1) for i in range(data.ncon)}
    assert touching - {robot.floor_geom_id} <= set(sum(robot.sole_geom_ids.values(), ()))


@pytest.mark.parametrize("path", SCENES + [MODELS / "hrp2_like" / "hrp2_like.xml"], ids=str)
def test_every_scene_steps_one_second_without_warning(path: Path) -> None:
    m = mujoco.MjModel.from_xml_path(str(path))
    assert m.opt.timestep == 0.001
    data = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, data, m.key("stand").id)
    for _ in range(int(round(1.0 / m.opt.timestep))):  # unactuated: the robot falls over
        mujoco.mj_step(m, data)
    assert [w.number for w in data.warning] == [0] * len(data.warning)
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))
    if path.name == "scene.xml":
        robot = load_robot(path)
        assert robot.floor_geom_id is not None
        assert data.qpos[2] > 0.0  # the base stays above the floor: contacts hold


def test_load_robot_errors_name_the_problem(tmp_path: Path) -> None:
    with pytest.raises(ModelError, match="robot scene file not found: .*nowhere.xml"):
        load_robot(tmp_path / "nowhere.xml")
    scene = tmp_path / "scene.xml"
    scene.write_text('<mujoco><include file="missing_robot.xml"/></mujoco>')
    with pytest.raises(ModelError, match="included file.*missing_robot.xml"):
        load_robot(scene)
    robot = load_robot(DEFAULT_SCENE)
    with pytest.raises(ModelError, match=r"tau_joints must have shape \(30,\), got \(29,\)"):
        robot.ctrl_from_joint_torques(np.zeros(29))


# ---- README tables ----------------------------------------------------------------------------


def _printed(text: str) -> tuple[float, float]:
    """The number in a table cell and half a unit of its last printed digit (its precision)."""
    match = re.search(r"-?\d+(?:\.(\d+))?", text)
    assert match, text
    decimals = len(match.group(1) or "")
    return float(match.group(0)), 0.5 * 10.0**-decimals


def _table_rows(readme: str, header_start: str) -> list[list[str]]:
    lines = readme.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(header_start))
    rows = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        rows.append([cell.strip() for cell in line.strip("|").split("|")])
    return rows


def model_height(robot: RobotModel) -> float:
    """[m] top of the highest geom minus bottom of the lowest, all joints at zero."""
    m = robot.mj_model
    data = mj_kinematics(robot, m.qpos0)
    tops, bottoms = [], []
    for g in sorted(robot.robot_geom_ids):
        rot = data.geom_xmat[g].reshape(3, 3)
        centre = data.geom_xpos[g] + rot @ m.geom_aabb[g, :3]
        reach = np.abs(rot[2]) @ m.geom_aabb[g, 3:]
        tops.append(centre[2] + reach)
        bottoms.append(centre[2] - reach)
    return max(tops) - min(bottoms)


def test_readme_tables_match_the_model(hrp2: RobotModel) -> None:
    robot = hrp2
    readme = (MODELS / "hrp2_like" / "README.md").read_text()
    stand = mj_kinematics(robot, robot.stand_qpos)
    soles = [stand.site_xpos[sid] for sid in robot.sole_site_ids.values()]
    hx, hy = robot.sole_half_extents
    computed = {
        "Total mass": [robot.mass],
        "Height": [model_height(robot)],
        "CoM height at `stand`": [stand.subtree_com[0][2]],
        "Actuated joints": [robot.nu],
        "Sole length × width": [2 * hx, 2 * hy],
        "Distance between sole centres at `stand`": [np.linalg.norm(soles[0] - soles[1])],
    }
    summary = {row[0]: row[1] for row in _table_rows(readme, "| Quantity")}
    assert set(summary) == set(computed)
    for quantity, values in computed.items():
        cells = summary[quantity].split("×")
        assert len(cells) == len(values), quantity
        for cell, value in zip(cells, values, strict=True):
            printed, precision = _printed(cell)
            assert abs(printed - value) <= precision + 1e-12, (quantity, printed, value)

    m = robot.mj_model
    joints = _table_rows(readme, "| Joint")
    assert [row[0].strip("`") for row in joints] == list(robot.joint_names)
    for name, lower, upper, torque, armature, damping in joints:
        joint = m.joint(name.strip("`"))
        for cell, value in (
            (lower, np.degrees(joint.range[0])),
            (upper, np.degrees(joint.range[1])),
            (torque, m.actuator(name.strip("`")).forcerange[1]),
            (armature, joint.armature[0]),
            (damping, m.dof_damping[joint.dofadr[0]]),
        ):
            printed, precision = _printed(cell)
            assert abs(printed - value) <= max(precision, 1e-4), (name, cell, value)
