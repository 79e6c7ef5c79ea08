"""The robot registry and the URDF robots (TALOS, G1) built from example-robot-data.

What the loader adds to a package's URDF is checked against the package's own files, read here
independently of the loader: effort limits from the URDF's XML, the sole rectangle against the
foot mesh's footprint, the stand against the SRDF posture. The robot constants of a scenario
come from the named model and a contradiction is a one-line error; each robot stands 5 s under
the whole-body QP with the CoM held and the measured CoP in the support polygon.
"""

from __future__ import annotations

import importlib.metadata
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial import ConvexHull

from humanoid_rmpc.app.controller import build_setup
from humanoid_rmpc.app.runner import run
from humanoid_rmpc.app.summary import COP_TOLERANCE, summarize
from humanoid_rmpc.errors import ModelError, ScenarioError
from humanoid_rmpc.robot.dimensions import robot_dimensions
from humanoid_rmpc.robot.loading import load_robot
from humanoid_rmpc.robot.urdf_scene import SOLE_CONTACT, sole_centres
from humanoid_rmpc.robots import ROBOT_NAMES, ROBOTS, description
from humanoid_rmpc.robots.description import UrdfSource
from humanoid_rmpc.scenario.schema import parse_scenario

URDF_ROBOTS = [name for name, d in ROBOTS.items() if isinstance(d.source, UrdfSource)]
TOL = 1e-9  # [m], [rad]


@pytest.fixture(scope="module", params=URDF_ROBOTS)
def robot(request):
    return load_robot(request.param)


def urdf_joints(robot) -> dict[str, ET.Element]:
    root = ET.parse(robot.description.source.path()).getroot()
    return {j.get("name"): j for j in root.findall("joint")}  # not those of <transmission>


def test_registry_names_and_unknown_robot():
    assert ROBOT_NAMES == ("hrp2_like", "talos", "g1")
    assert URDF_ROBOTS == ["talos", "g1"]
    with pytest.raises(
        ModelError, match=r"^unknown robot 'asimo' \(known: hrp2_like, talos, g1\)$"
    ):
        description("asimo")


def test_urdfs_are_found_through_the_installed_package():
    for name in URDF_ROBOTS:
        source = ROBOTS[name].source
        for relative in (source.package_dir, source.urdf, source.srdf or ""):
            assert not Path(relative).is_absolute() and ".." not in Path(relative).parts
        dist = importlib.metadata.distribution(source.distribution)
        assert source.root() == Path(str(dist.locate_file(source.package_dir)))
        assert source.path().is_file() and source.path().is_relative_to(source.root())


def test_motors_have_the_urdf_effort_limits_and_no_dry_friction(robot):
    joints = urdf_joints(robot)
    m = robot.mj_model
    assert m.nu == len(robot.joint_names)
    for k, name in enumerate(robot.joint_names):
        effort = float(joints[name].find("limit").get("effort"))
        assert robot.torque_limits[k] == effort
        assert m.actuator(name).ctrlrange == pytest.approx([-effort, effort])
        assert m.actuator(name).forcerange == pytest.approx([-effort, effort])
    assert np.all(m.dof_frictionloss == 0.0)
    for name in robot.description.locked_joints:  # in neither library
        assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name) < 0
        assert not robot.pin_model.existJointName(name)


def test_sole_rectangle_lies_in_the_foot_mesh_footprint(robot):
    """The sole corners are inside the convex hull of the foot's (visual) mesh's lowest 2 mm, and
    the sole plane is within 1 mm of the mesh's lowest point."""
    m, desc = robot.mj_model, robot.description
    for side, centre in sole_centres(desc).items():
        body = m.body(desc.soles.links[("left", "right").index(side)]).id
        meshes = [
            g
            for g in range(m.ngeom)
            if m.geom_bodyid[g] == body and m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH
        ]
        assert len(meshes) == 1 and m.geom_contype[meshes[0]] == m.geom_conaffinity[meshes[0]] == 0
        g = meshes[0]
        mesh = m.geom_dataid[g]
        vertices = m.mesh_vert[m.mesh_vertadr[mesh] : m.mesh_vertadr[mesh] + m.mesh_vertnum[mesh]]
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, m.geom_quat[g])
        points = vertices @ rot.reshape(3, 3).T + m.geom_pos[g]  # in the foot body's frame
        bottom = points[:, 2].min()
        assert abs(centre[2] - bottom) < 1e-3
        hull = ConvexHull(points[points[:, 2] < bottom + 2e-3][:, :2])
        hx, hy = desc.soles.length / 2, desc.soles.width / 2
        corners = centre[:2] + np.array([[hx, hy], [hx, -hy], [-hx, hy], [-hx, -hy]])
        assert np.all(corners @ hull.equations[:, :2].T + hull.equations[:, 2] <= 0.0), side


def test_sole_contacts_are_those_of_hrp2_like(robot):
    reference = load_robot("hrp2_like").mj_model
    ref = reference.geom("left_sole_front_left")
    m = robot.mj_model
    for geoms in robot.sole_geom_ids.values():
        assert len(geoms) == 4
        for g in geoms:
            geom = m.geom(g)
            assert geom.type == ref.type and geom.size == pytest.approx(ref.size)
            for key in ("friction", "solref", "solimp", "condim", "priority"):
                assert getattr(geom, key) == pytest.approx(getattr(ref, key)), key
                assert getattr(geom, key) == pytest.approx(np.atleast_1d(SOLE_CONTACT[key]))
    hx, hy = robot.sole_half_extents
    assert (2 * hx, 2 * hy) == pytest.approx(
        (robot.description.soles.length, robot.description.soles.width), abs=1e-12
    )


def test_stand_has_flat_soles_and_the_com_above_their_midpoint(robot):
    m = robot.mj_model
    data = mujoco.MjData(m)
    data.qpos[:] = robot.stand_qpos
    mujoco.mj_forward(m, data)
    d = robot.description.stand.feet_half_distance
    for side, sign in (("left", 1.0), ("right", -1.0)):
        sid = robot.sole_site_ids[side]
        assert data.site_xpos[sid] == pytest.approx([0.0, sign * d, 0.0], abs=TOL)
        assert data.site_xmat[sid].reshape(3, 3) == pytest.approx(np.eye(3), abs=TOL)
    assert data.subtree_com[0][:2] == pytest.approx([0.0, 0.0], abs=TOL)
    base = data.xmat[robot.root_body_id].reshape(3, 3)
    assert base == pytest.approx(np.eye(3), abs=TOL)
    # only the sole spheres touch the floor, at zero distance
    geoms = {int(g) for c in data.contact[: data.ncon] for g in (c.geom1, c.geom2)}
    assert geoms - {robot.floor_geom_id} <= set(sum(robot.sole_geom_ids.values(), ()))
    # knees bent, well inside their range; the fall height well below the stand
    dims = robot_dimensions(robot.description.name)
    assert robot.description.fall_base_height < 0.7 * dims.base_height
    for k, name in enumerate(robot.joint_names):
        q = robot.stand_q[robot.actuated_q_indices[k]]
        assert robot.joint_lower[k] <= q <= robot.joint_upper[k], name


def test_talos_stand_is_the_srdf_half_sitting_levelled():
    """The stand moves TALOS' half-sitting joints by at most 0.03 rad (the legs only)."""
    robot = load_robot("talos")
    desc = robot.description
    srdf = desc.source.root() / desc.source.srdf
    model = robot.pin_model.copy()
    pin.loadReferenceConfigurations(model, str(srdf), False)
    half_sitting = model.referenceConfigurations["half_sitting"]
    change = np.abs(pin.difference(model, half_sitting, robot.stand_q)[6:])
    assert change.max() < 0.03
    legs = np.array(["leg_" in name for name in robot.joint_names])
    order = np.argsort(robot.actuated_v_indices)
    assert np.all(change[robot.actuated_v_indices[order] - 6][~legs[order]] < TOL)


def test_urdf_scenes_step_one_second_without_warning(robot):
    m = robot.mj_model
    data = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, data, m.key("stand").id)
    for _ in range(1000):  # unactuated: the robot falls over
        mujoco.mj_step(m, data)
    assert [w.number for w in data.warning] == [0] * len(data.warning)
    assert np.all(np.isfinite(data.qpos)) and data.qpos[2] > 0.0


# ---- scenario constants from the model ---------------------------------------------------------


def standing_scenario(name: str, duration: float = 5.0, **robot) -> dict:
    soles = robot_dimensions(name).stand_soles
    return {
        "description": f"{name} stands",
        "duration_s": duration,
        "robot": {"model": name, **robot},
        "uncertainty": {"push_max_n": 0.0},
        "plan": {
            "left_foot": list(soles["left"]),
            "right_foot": list(soles["right"]),
            "phases": [{"duration_s": duration, "support": "both"}],
        },
        "plant": {"kind": "humanoid"},
    }


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_left_out_robot_constants_come_from_the_model(name):
    dims = robot_dimensions(name)
    setup = build_setup(parse_scenario(standing_scenario(name)))
    r = setup.scenario.robot
    assert r.mass == dims.mass and r.com_height == dims.com_height
    assert (r.foot_length, r.foot_width) == (dims.sole_length, dims.sole_width)
    assert setup.omega == pytest.approx(np.sqrt(9.81 / dims.com_height), rel=1e-12)
    assert setup.scenario.plant.fall_base_height == description(name).fall_base_height


def test_hrp2_like_constants_are_table_I():
    dims = robot_dimensions("hrp2_like")
    assert dims.mass == pytest.approx(58.0, abs=1e-9)
    assert dims.com_height == pytest.approx(0.8, abs=1e-6)
    assert (dims.sole_length, dims.sole_width) == pytest.approx((0.24, 0.14), abs=1e-12)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("mass_kg", 58.0, r"^robot\.mass_kg: the talos model's mass, 90\.27 kg .*, got 58\.0$"),
        ("com_height_m", 0.8, r"^robot\.com_height_m: the talos model's CoM height, 0\.8768 m"),
        ("foot_width_m", 0.14, r"^robot\.foot_width_m: the talos model's sole width, 0\.12 m"),
    ],
)
def test_constants_contradicting_the_model_are_one_line_errors(field, value, message):
    data = standing_scenario("talos", **{field: value})
    with pytest.raises(ScenarioError, match=message) as error:
        build_setup(parse_scenario(data))
    assert "\n" not in str(error.value)


def test_unknown_robot_and_the_old_plant_model_key_are_refused():
    with pytest.raises(ScenarioError, match=r"^robot\.model: expected one of hrp2_like, talos, g1"):
        parse_scenario(standing_scenario("talos") | {"robot": {"model": "asimo"}})
    data = standing_scenario("talos")
    data["plant"]["model"] = "models/hrp2_like/scene.xml"
    with pytest.raises(ScenarioError, match=r"^plant\.model: the robot is named by robot\.model"):
        parse_scenario(data)


# ---- standing under the whole-body QP ----------------------------------------------------------


@pytest.mark.parametrize("name", URDF_ROBOTS)
def test_stands_five_seconds_under_the_whole_body_qp(name):
    """No push, both feet: the CoM stays within 1 mm of where it started (horizontally) and of
    c_z (vertically), the base upright, the measured CoP in the support polygon at every tick."""
    result = run(build_setup(parse_scenario(standing_scenario(name))))
    summary = summarize(result)
    assert summary["completed"] and not summary["fell"]
    assert summary["wbc_failures"] == 0 and summary["mpc_failures"] == 0
    log = result.log
    assert log["time"][-1] == pytest.approx(5.0 - 0.005)
    assert np.all(log["support_margin"] >= -COP_TOLERANCE["humanoid"])
    assert np.all(log["support_margin"] > 0.05)  # and well inside: the CoP stays central
    assert np.max(np.abs(log["com"] - log["com"][0])) < 1e-3
    robot = load_robot(name)
    m = robot.mj_model
    data = mujoco.MjData(m)
    c_z = result.setup.scenario.robot.com_height
    for qpos in log["qpos"][::100]:
        data.qpos[:] = qpos
        mujoco.mj_kinematics(m, data)
        mujoco.mj_comPos(m, data)
        assert abs(data.subtree_com[robot.root_body_id][2] - c_z) < 1e-3
        tilt = np.arccos(np.clip(data.xmat[robot.root_body_id][8], -1.0, 1.0))
        assert tilt < np.radians(1.0)


def test_the_lipm_keeps_the_constants_it_is_given():
    """On the LIPM plant the point mass is the plant: a mass, c_z or sole given is its own (the
    paper's Table I, or any other), and only those left out come from the robot's model."""
    data = standing_scenario("talos") | {"plant": {"kind": "lipm"}}
    data["robot"] = {"model": "talos", "mass_kg": 58.0, "com_height_m": 0.8}
    setup = build_setup(parse_scenario(data))
    r, dims = setup.scenario.robot, robot_dimensions("talos")
    assert (r.mass, r.com_height) == (58.0, 0.8)
    assert (r.foot_length, r.foot_width) == (dims.sole_length, dims.sole_width)
    assert setup.omega == pytest.approx(np.sqrt(9.81 / 0.8), rel=1e-12)
    data["plant"] = {"kind": "humanoid"}  # the same constants on TALOS' full body: refused
    with pytest.raises(ScenarioError, match=r"^robot\.mass_kg: the talos model's mass"):
        build_setup(parse_scenario(data))
