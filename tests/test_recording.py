"""The Rerun recording, read back with rerun's own reader (``rerun.chunk.RrdReader``).

Scenario 3 of the paper on the LIPM plant is recorded once; the tests check the entity tree and
the blueprint, that the series hold every tick of the run log with the log's values, that the
recorded geometry obeys the theory (CoP inside the recorded support polygon, CP inside the
recorded tube around ξ_ref, push arrow of f = m ω² |v|), and that the robot's recorded poses
reproduce MuJoCo's own forward kinematics geom by geom.
"""

from __future__ import annotations

import threading
import types
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
import pyarrow as pa
import pytest
import rerun as rr

from humanoid_rmpc.app.controller import build_setup
from humanoid_rmpc.app.recording import PUSH_SCALE, ROBOT_RATE, record_run
from humanoid_rmpc.app.runner import run
from humanoid_rmpc.robot.joint_map import rotation_from_wxyz
from humanoid_rmpc.robot.loading import load_robot
from humanoid_rmpc.scenario.schema import load_scenario

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
F32 = 2e-6  # [m] positions are stored as float32: ~1e-7 relative, a few metres at most


@pytest.fixture(autouse=True)
def _strict_rerun():
    """Any misuse of the rerun API raises instead of warning."""
    previous = rr.strict_mode()
    rr.set_strict_mode(True)
    yield
    rr.set_strict_mode(previous)


class Recording:
    """Every chunk of one recording, by entity path."""

    def __init__(self, path: Path) -> None:
        reader = rr.chunk.RrdReader(path)
        self.stores = reader.recordings()
        self.blueprints = reader.blueprints()
        self.chunks: dict[str, list] = {}
        for chunk in reader.stream():
            self.chunks.setdefault(chunk.entity_path, []).append(chunk)
        self.blueprint_batches = [
            c.to_record_batch() for c in reader.stream(store=self.blueprints[0])
        ]

    def temporal(self, entity: str, component: str) -> tuple[np.ndarray, list]:
        """(times [ns], values) of a component on the sim_time timeline, sorted by time."""
        times, values = [], []
        for chunk in self.chunks[entity]:
            batch = chunk.to_record_batch()
            if chunk.is_static or component not in batch.schema.names:
                continue
            times.append(batch.column("sim_time").cast(pa.int64()).to_numpy())
            values.extend(batch.column(component).to_pylist())
        t = np.concatenate(times)
        order = np.argsort(t, kind="stable")
        return t[order], [values[i] for i in order]

    def static(self, entity: str, component: str) -> list:
        for chunk in self.chunks[entity]:
            batch = chunk.to_record_batch()
            if chunk.is_static and component in batch.schema.names:
                return batch.column(component).to_pylist()[-1]
        raise KeyError(f"{entity} has no static {component}")


def ns(seconds: np.ndarray) -> np.ndarray:
    return np.round(np.asarray(seconds) * 1e9).astype(np.int64)


def scalars(rec: Recording, entity: str) -> tuple[np.ndarray, np.ndarray]:
    t, values = rec.temporal(entity, "Scalars:scalars")
    return t, np.array([v[0] for v in values])


def quat_matrix(xyzw) -> np.ndarray:
    x, y, z, w = xyzw
    return rotation_from_wxyz(np.array([w, x, y, z]) / np.linalg.norm(xyzw))


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    """Scenario 3 (12 s, nine steps, a constant push from 7 s) recorded once."""
    result = run(build_setup(load_scenario(SCENARIOS / "paper_s3_walk.toml")))
    path = tmp_path_factory.mktemp("rrd") / "walk.rrd"
    record_run(result, path)
    return result, Recording(path), path


@pytest.fixture(scope="module")
def short_run():
    """The first 0.2 s of scenario 3."""
    scenario = replace(load_scenario(SCENARIOS / "paper_s3_walk.toml"), duration=0.2)
    return run(build_setup(scenario))


def test_entity_tree_and_blueprint(walk):
    result, rec, path = walk
    assert path.is_file() and not list(path.parent.glob(".*partial"))
    assert len(rec.stores) == 1
    expected = {"/run", "/world", "/world/footsteps", "/world/support", "/world/tightened"}
    expected |= {f"/world/{p}" for p in ("com", "capture_point", "cop", "cop_reference")}
    expected |= {"/world/tube", "/world/push", "/plots/tracking/tube_gauge"}
    expected |= {"/plots/support_margin/cop", "/plots/solver/mpc_solve_us"}
    expected |= {f"/plots/push/{k}" for k in ("x", "y", "norm")}
    for axis in ("x", "y"):
        for series in ("capture_point", "cop", "desired_cop", "support_min", "support_max"):
            expected.add(f"/plots/{axis}/{series}")
        expected |= {f"/plots/{axis}/tightened_min", f"/plots/{axis}/tightened_max"}
    assert expected <= set(rec.chunks)
    # the LIPM log has no qpos and no whole-body QP: no robot, no WBC series
    assert not any(e.startswith("/world/robot") for e in rec.chunks)
    assert "/plots/solver/wbc_solve_us" not in rec.chunks
    # the blueprint: a 3-D view of the world and the time-series panels
    views = {}
    for batch in rec.blueprint_batches:
        names = batch.schema.names
        if "ViewBlueprint:class_identifier" in names:
            kind = batch.column("ViewBlueprint:class_identifier").to_pylist()[0][0]
            origin = batch.column("ViewBlueprint:space_origin").to_pylist()[0][0]
            views[origin] = kind
        if "TimePanelBlueprint:timeline" in names:
            assert batch.column("TimePanelBlueprint:timeline").to_pylist()[0][0] == "sim_time"
    assert views["world"] == "3D"
    for origin in ("plots/y", "plots/x", "plots/tracking", "plots/solver", "plots/push"):
        assert views[origin] == "TimeSeries"


def test_series_hold_every_tick_with_the_logged_values(walk):
    result, rec, _ = walk
    log = result.log
    n = len(log["time"])
    assert n == round(12.0 / 0.005)
    for axis, name in ((1, "y"), (0, "x")):
        t, cp = scalars(rec, f"/plots/{name}/capture_point")
        assert len(t) == n
        np.testing.assert_array_equal(t, ns(log["time"]))
        np.testing.assert_array_equal(cp, log["capture_point"][:, axis])  # float64, exact
        _, cop = scalars(rec, f"/plots/{name}/cop")
        np.testing.assert_array_equal(cop, log["cop"][:, axis])
    # spot values: the CP at 9.5 s (after the shift, under the constant push)
    t, cp_y = scalars(rec, "/plots/y/capture_point")
    k = int(np.flatnonzero(t == ns(9.5))[0])
    assert cp_y[k] == log["capture_point"][round(9.5 / 0.005), 1]
    # the same CP on the ground, and the CoM at its height
    t, points = rec.temporal("/world/capture_point", "Points3D:positions")
    xyz = np.array([p[0] for p in points])
    np.testing.assert_allclose(xyz[:, :2], log["capture_point"], atol=F32)
    assert np.all(xyz[:, 2] == 0.0)
    _, com = rec.temporal("/world/com", "Points3D:positions")
    np.testing.assert_allclose(np.array([p[0] for p in com])[:, 2], 0.8, atol=F32)
    # MPC solve times, one per MPC period T = 0.1 s
    t, solve = scalars(rec, "/plots/solver/mpc_solve_us")
    np.testing.assert_array_equal(t, ns(log["mpc_time"]))
    np.testing.assert_array_equal(solve, log["mpc_solve_us"])
    assert len(t) == 120


def test_recorded_cop_stays_in_the_recorded_support_polygon(walk):
    """Latest-at the recorded 𝒫 of each tick's phase, the recorded CoP is inside it, and the
    recorded tightened polygon 𝒫 ⊖ 𝒩 ⊖ KZ is inside 𝒫 by |KZ| = e^{ωτ}·0.05 m along y."""
    result, rec, _ = walk
    setup = result.setup
    t_poly, support = rec.temporal("/world/support", "LineStrips3D:strips")
    _, tight = rec.temporal("/world/tightened", "LineStrips3D:strips")
    starts = [p.start for p in setup.plan.phases if p.start < 12.0]  # phases starting in the run
    np.testing.assert_array_equal(t_poly, ns(starts))
    t_cop, cop = rec.temporal("/world/cop", "Points3D:positions")
    cop = np.array([p[0] for p in cop])[:, :2]
    active = np.searchsorted(t_poly, t_cop, side="right") - 1
    kz = np.exp(setup.omega * 0.005) * 0.05  # [m] the paper's KZ = ±0.051 m (Table I)
    for i, (outline, inner) in enumerate(zip(support, tight, strict=True)):
        ring, ring_tight = np.array(outline[0])[:, :2], np.array(inner[0])[:, :2]
        assert np.allclose(ring[0], ring[-1])  # closed
        polygon = setup.plan.phases[i].polygon
        np.testing.assert_allclose(ring[:-1], polygon.vertices(), atol=F32)
        points = cop[active == i]
        edges = np.roll(ring[:-1], -1, axis=0) - ring[:-1]
        # ccw outline: every point left of every edge (cross product ≥ 0), within float32
        cross = edges[:, 0] * (points[:, None, 1] - ring[:-1, 1]) - edges[:, 1] * (
            points[:, None, 0] - ring[:-1, 0]
        )
        assert np.all(cross >= -F32), f"CoP outside the recorded support polygon of phase {i}"
        assert ring_tight[:, 1].min() == pytest.approx(ring[:, 1].min() + kz, abs=F32)
        assert ring_tight[:, 1].max() == pytest.approx(ring[:, 1].max() - kz, abs=F32)
    _, low = scalars(rec, "/plots/y/support_min")
    _, tight_low = scalars(rec, "/plots/y/tightened_min")
    np.testing.assert_allclose(tight_low - low, kz, atol=1e-12)


def test_recorded_tube_holds_the_capture_point(walk):
    """The tube's CP projection for the dead-beat gain is (1 − e^{ωτ})W (the second generator of
    Z has no CP component), so ±(e^{ωτ} − 1)·0.05 m on y and nothing on x; it is recorded around
    ξ_ref every tick, and the CP stays inside it (the run's v sits on the edge of W)."""
    result, rec, _ = walk
    log, omega = result.log, result.setup.omega
    half = (np.exp(omega * 0.005) - 1.0) * 0.05  # [m]
    outline = np.array(rec.static("/world/tube", "LineStrips3D:strips")[0])
    np.testing.assert_allclose(np.abs(outline[:, 1]).max(), half, rtol=1e-6)
    np.testing.assert_allclose(outline[:, 0], 0.0, atol=1e-12)
    t, moves = rec.temporal("/world/tube", "Transform3D:translation")
    centre = np.array([m[0] for m in moves])
    assert len(t) == len(log["time"])
    reference_cp = log["reference"][:, :, 0] + log["reference"][:, :, 1] / omega
    np.testing.assert_allclose(centre[:, :2], reference_cp, atol=F32)
    _, points = rec.temporal("/world/capture_point", "Points3D:positions")
    error = np.array([p[0] for p in points])[:, :2] - centre[:, :2]
    assert np.all(np.abs(error[:, 1]) <= half + F32)
    assert np.all(np.abs(error[:, 0]) <= F32)
    assert np.abs(error[:, 1]).max() > 0.99 * half  # the push drives the CP to the tube's edge


def test_push_arrow_is_the_scaled_push_at_the_com(walk):
    """From 7 s the scenario's v = −0.05 m is a push f = m ω² · 0.05 = 35.56 N towards +y."""
    result, rec, _ = walk
    log, setup = result.log, result.setup
    t, vectors = rec.temporal("/world/push", "Arrows3D:vectors")
    _, origins = rec.temporal("/world/push", "Arrows3D:origins")
    assert len(t) == len(log["time"])
    pushing = np.array([len(v) == 1 for v in vectors])
    np.testing.assert_array_equal(pushing, log["time"] >= 7.0 - 1e-9)
    f = setup.scenario.robot.mass * setup.omega**2 * 0.05  # [N]
    arrows = np.array([v[0] for v in vectors if v])
    np.testing.assert_allclose(
        arrows, np.tile([0.0, PUSH_SCALE * f, 0.0], (len(arrows), 1)), atol=F32
    )
    starts = np.array([o[0] for o in origins if o])
    np.testing.assert_allclose(starts[:, :2], log["com"][pushing], atol=F32)
    np.testing.assert_allclose(starts[:, 2], 0.8, atol=F32)
    _, push_y = scalars(rec, "/plots/push/y")
    np.testing.assert_array_equal(push_y, log["push"][:, 1])


def test_parallel_recordings_do_not_mix(walk, short_run, tmp_path):
    result, _, _ = walk
    paths = [tmp_path / "a.rrd", tmp_path / "b.rrd"]
    threads = [
        threading.Thread(target=record_run, args=(r, p))
        for r, p in zip((result, short_run), paths, strict=True)
    ]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for r, p in zip((result, short_run), paths, strict=True):
        t, cp = scalars(Recording(p), "/plots/y/capture_point")
        np.testing.assert_array_equal(t, ns(r.log["time"]))
        np.testing.assert_array_equal(cp, r.log["capture_point"][:, 1])


def _perturbed_frames(robot, n: int) -> np.ndarray:
    """n configurations around the stand keyframe: a yawed, rolled, shifted base and every hinge
    moved, so that every body has a distinct, non-trivial orientation."""
    rng = np.random.default_rng(7)
    frames = np.tile(robot.stand_qpos, (n, 1))
    for k in range(n):
        yaw, roll = 0.3 + 0.1 * k, 0.05 * np.sin(k)
        q = np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
        r = np.array([np.cos(roll / 2), np.sin(roll / 2), 0.0, 0.0])
        mujoco.mju_mulQuat(q, q, r)
        frames[k, :3] += [0.01 * k, -0.02 * k, 0.0]
        frames[k, 3:7] = q
        frames[k, 7:] += rng.uniform(-0.3, 0.3, robot.nq - 7)
    return frames


def _check_geoms(rec: Recording, m, qpos: np.ndarray, times: np.ndarray) -> int:
    """Compose each recorded body pose with its recorded geoms and compare with MuJoCo's own
    geom_xpos / geom_xmat at every recorded frame; returns the number of geoms checked."""
    d = mujoco.MjData(m)
    stride = round(1.0 / (ROBOT_RATE * (times[1] - times[0])))
    frames = np.arange(0, len(times), stride)
    checked = 0
    for g in range(m.ngeom):
        body = int(m.geom_bodyid[g])
        if body == 0:
            continue
        entity = f"/world/robot/{m.body(body).name}"
        t, translation = rec.temporal(entity, "Transform3D:translation")
        _, rotation = rec.temporal(entity, "Transform3D:quaternion")
        np.testing.assert_array_equal(t, ns(times[frames]))
        geom = f"{entity}/{m.geom(g).name}"
        archetype = next(
            c.split(":")[0] for c in rec.chunks[geom][0].to_record_batch().schema.names if ":" in c
        )
        for i, k in enumerate(frames):
            d.qpos[:] = qpos[k]
            mujoco.mj_kinematics(m, d)
            p, R = np.array(translation[i][0]), quat_matrix(rotation[i][0])
            xpos, xmat = d.geom_xpos[g], d.geom_xmat[g].reshape(3, 3)
            h = m.geom_size[g][1]
            if archetype == "Mesh3D":
                local = np.array(rec.static(geom, "Mesh3D:vertex_positions"))
                mesh = int(m.geom_dataid[g])
                v0, nv = m.mesh_vertadr[mesh], m.mesh_vertnum[mesh]
                expected = m.mesh_vert[v0 : v0 + nv] @ xmat.T + xpos
                np.testing.assert_allclose(local @ R.T + p, expected, atol=1e-5)
                continue
            orientation = R @ quat_matrix(rec.static(geom, f"{archetype}:quaternions")[0])
            np.testing.assert_allclose(orientation, xmat, atol=1e-5)
            if archetype == "Capsules3D":  # both end-cap centres
                start = R @ np.array(rec.static(geom, "Capsules3D:translations")[0]) + p
                length = rec.static(geom, "Capsules3D:lengths")[0]
                np.testing.assert_allclose(start, xpos - h * xmat[:, 2], atol=1e-5)
                np.testing.assert_allclose(
                    start + length * orientation[:, 2], xpos + h * xmat[:, 2], atol=1e-5
                )
            else:
                centre = R @ np.array(rec.static(geom, f"{archetype}:centers")[0]) + p
                np.testing.assert_allclose(centre, xpos, atol=1e-5)
        checked += 1
    return checked


def test_robot_poses_reproduce_mujoco_kinematics(short_run, tmp_path):
    """A short log with qpos (perturbed stand keyframe): every body of the robot is recorded at
    ROBOT_RATE and every geom lands where MuJoCo's forward kinematics puts it."""
    robot = load_robot()
    m = robot.mj_model
    log = dict(short_run.log)
    n = len(log["time"])
    log["qpos"] = _perturbed_frames(robot, n)
    log["wbc_solve_us"] = np.linspace(60.0, 90.0, n)
    path = tmp_path / "robot.rrd"
    record_run(replace(short_run, log=log), path, robot=robot)
    rec = Recording(path)
    robot_geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] > 0]
    assert _check_geoms(rec, m, log["qpos"], log["time"]) == len(robot_geoms) == 39
    t, wbc = scalars(rec, "/plots/solver/wbc_solve_us")
    np.testing.assert_array_equal(wbc, log["wbc_solve_us"])
    # a configuration of the wrong size is refused, not drawn
    log["qpos"] = log["qpos"][:, :-1]
    with pytest.raises(ValueError, match="qpos must be"):
        record_run(replace(short_run, log=log), tmp_path / "bad.rrd", robot=robot)
    assert not (tmp_path / "bad.rrd").exists()


SHAPES_XML = """
<mujoco>
  <asset>
    <mesh name="tetra" vertex="0 0 0  0.1 0 0  0 0.08 0  0 0 0.06"/>
  </asset>
  <worldbody>
    <geom type="plane" size="1 1 0.1"/>
    <body name="base" pos="0 0 1">
      <freejoint/>
      <geom name="box" type="box" size="0.1 0.05 0.02" pos="0.1 0 0" euler="0.3 0 0.2"/>
      <geom name="capsule" type="capsule" fromto="0 0 0  0.2 0.1 0.1" size="0.02"/>
      <body name="arm" pos="0 0.2 0">
        <joint name="hinge" axis="0 1 0"/>
        <geom name="cylinder" type="cylinder" size="0.03 0.1" pos="0 0 -0.1" euler="0 0.4 0"/>
        <geom name="ellipsoid" type="ellipsoid" size="0.03 0.04 0.05" pos="0.05 0 0"
              euler="0.1 0.2 0.3"/>
        <geom name="ball" type="sphere" size="0.02" pos="0 0.05 0"/>
        <geom name="mesh" type="mesh" mesh="tetra" pos="0 0 0.1" euler="0.5 0 0"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def test_every_geom_shape_reproduces_mujoco(short_run, tmp_path):
    """Boxes, capsules, cylinders, ellipsoids, spheres and meshes, on a free body and a hinged
    child, land where MuJoCo puts them (capsule end caps, mesh vertices in the world)."""
    m = mujoco.MjModel.from_xml_string(SHAPES_XML)
    log = dict(short_run.log)
    n = len(log["time"])
    qpos = np.zeros((n, m.nq))
    angles = np.linspace(0.0, 1.0, n)
    qpos[:, :3] = np.column_stack([0.1 * angles, 0.0 * angles, 1.0 + angles])
    qpos[:, 3:7] = np.column_stack(
        [np.cos(angles), np.sin(angles) * 0.6, 0.0 * angles, np.sin(angles) * 0.8]
    )
    qpos[:, 7] = 2.0 * angles
    log["qpos"] = qpos
    path = tmp_path / "shapes.rrd"
    record_run(replace(short_run, log=log), path, robot=types.SimpleNamespace(mj_model=m))
    rec = Recording(path)
    assert _check_geoms(rec, m, qpos, log["time"]) == 6


def test_adaptation_records_planned_and_adapted_footsteps_and_the_retargeted_swing(tmp_path):
    """walk_push_stepping on the LIPM: the planned landings beside the ones stepped on, each
    landing point the footstep QP chose at the period it chose it, and the sole targets of
    every tick — moving at most a swing's speed per tick, ending on the adapted landing."""
    from humanoid_rmpc import api

    scenario = api.load(
        "walk_push_stepping", ["plant.cop_saturation=true"], plant="lipm", duration=4.0
    )
    result = run(build_setup(scenario))
    assert result.adaptation.events
    path = tmp_path / "adapted.rrd"
    record_run(result, path)
    rec = Recording(path)
    planned = rec.static("/world/footsteps_planned", "LineStrips3D:strips")
    landings = [p for p in result.adaptation.planned.phases if p.land is not None]
    assert len(planned) == len(landings)
    np.testing.assert_allclose(
        np.array(planned[1])[:4, :2].mean(axis=0),
        [landings[1].land.x, landings[1].land.y],
        atol=F32,
    )
    t, points = rec.temporal("/world/landings", "Points3D:positions")
    events = [(t_, xy) for t_, _, steps in result.adaptation.events for xy in steps.values()]
    np.testing.assert_array_equal(np.unique(t), ns(sorted({e[0] for e in events})))
    recorded = np.array([p for batch in points for p in batch])[:, :2]
    np.testing.assert_allclose(
        np.sort(recorded, axis=0), np.sort([e[1] for e in events], axis=0), atol=F32
    )
    t, texts = rec.temporal("/events", "TextLog:text")  # one line per period decided
    decided = result.log["mpc_time"][result.log["mpc_mode"].astype(int) != 0]
    logged = [int(a) for a, text in zip(t, texts, strict=True) if "adaptation" in text[0]]
    np.testing.assert_array_equal(logged, ns(decided))
    t, targets = rec.temporal("/world/sole_targets/right", "Points3D:positions")
    xyz = np.array([p[0] for p in targets])
    assert len(t) == len(result.log["time"])
    # no jump: a target moved by d in one tick shows as a second difference of d, while the
    # retargeted motion's is a τ² (the landing moved at 2.3 s, 0.2 s before touchdown, with
    # 0.1 s of horizontal motion left: a peak |a| of 91 m/s², 2.3 mm)
    assert np.abs(np.diff(xyz, n=2, axis=0)).max() < 5e-3
    phase = result.setup.plan.phases[3]  # the right swing moved by the push
    after = np.searchsorted(t, ns(phase.end + 0.05))
    np.testing.assert_allclose(xyz[after, :2], [phase.land.x, phase.land.y], atol=F32)


def test_the_predicted_force_is_recorded_beside_the_push(tmp_path):
    """walk_push_sustained on the LIPM: plots/push/predicted_y is the force the MPC predicted
    each period (the 80 N less W's 35.6 N, at the periods whose estimate saw the push), and a run
    that predicts nothing records no such series."""
    from humanoid_rmpc import api

    scenario = api.load(
        "walk_push_sustained", ["plant.cop_saturation=true"], plant="lipm", duration=6.0
    )
    result = run(build_setup(scenario))
    path = tmp_path / "predicted.rrd"
    record_run(result, path)
    t, predicted = scalars(Recording(path), "/plots/push/predicted_y")
    mpc_t = np.asarray(result.log["mpc_time"])
    np.testing.assert_array_equal(t, ns(mpc_t))
    pushed = (mpc_t > 3.85) & (mpc_t < 4.85)  # 3.9 … 4.8 s: the estimate is of the tick before
    np.testing.assert_allclose(predicted[pushed], -(80.0 - 35.6), atol=1e-3)
    assert not predicted[~pushed].any()
    record_run(run(build_setup(api.load("walk_forward", [], plant="lipm", duration=2.0))), path)
    styled = Recording(path).chunks["/plots/push/predicted_y"]
    assert all(chunk.is_static for chunk in styled)  # its style only, no values
