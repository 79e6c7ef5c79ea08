"""What the recording shows beyond the paper's figures, read back with rerun's reader: the event
log, the MPC's plan over its horizon, the ground plane, per-foot contact wrenches and CoPs, joint
positions and torques, the palette's colours; and the live stream (``--spawn``) carrying the
same recording as the file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import rerun as rr
from test_recording import Recording, ns, scalars

from humanoid_rmpc.app import cli
from humanoid_rmpc.app import recording as recording_module
from humanoid_rmpc.app.controller import build_setup, horizon_polygons
from humanoid_rmpc.app.events import run_events
from humanoid_rmpc.app.palette import rgb
from humanoid_rmpc.app.recording import FORCE_SCALE, LiveRecording, blueprint, record_run
from humanoid_rmpc.app.runner import run
from humanoid_rmpc.robot.loading import load_robot
from humanoid_rmpc.scenario.schema import load_scenario

ROOT = Path(__file__).resolve().parents[1]
F32 = 2e-6  # [m] float32 positions


def packed(name: str) -> int:
    """Rerun's u32 RGBA of a palette colour."""
    r, g, b = rgb(name)
    return (r << 24) | (g << 16) | (b << 8) | 255


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    """Scenario 3 on the LIPM (nine steps, a constant push from 7 s), recorded."""
    result = run(build_setup(load_scenario(ROOT / "scenarios/paper_s3_walk.toml")))
    path = tmp_path_factory.mktemp("walk") / "walk.rrd"
    record_run(result, path)
    return result, Recording(path)


@pytest.fixture(scope="module")
def body(pushed_standing, tmp_path_factory):
    path = tmp_path_factory.mktemp("body") / "body.rrd"
    record_run(pushed_standing, path)
    return pushed_standing, Recording(path)


def text_log(rec: Recording) -> list[tuple[int, str, str]]:
    t, texts = rec.temporal("/events", "TextLog:text")
    _, levels = rec.temporal("/events", "TextLog:level")
    return [(int(a), b[0], c[0]) for a, b, c in zip(t, texts, levels, strict=True)]


def test_event_log_of_a_walk(walk):
    """Scenario 3: the constant push starts at 7 s and never ends; every planned landing is a
    touchdown entry; no relaxation, no fall."""
    result, rec = walk
    entries = text_log(rec)
    assert [e for e in entries if "push starts" in e[1]] == [
        (ns(7.0), "push starts: f = (+0.0, +35.6) N, peak 35.6 N", "INFO")
    ]
    assert not [e for e in entries if "push ends" in e[1] or e[2] != "INFO"]
    landings = [p.end for p in result.setup.plan.phases if p.land is not None and p.end <= 12.0]
    touchdowns = [t for t, text, _ in entries if text.startswith("touchdown")]
    np.testing.assert_array_equal(touchdowns, ns(np.array(landings)))
    assert len(landings) == 9


def test_event_log_of_a_fall(tmp_path):
    """CL-MPC in scenario 2: each relaxed period is a warning at its MPC time, the fall an
    error at the fall time."""
    scenario = load_scenario(ROOT / "scenarios/paper_s2_uncertainty.toml")
    result = run(build_setup(scenario.with_overrides("cl", None)))
    path = tmp_path / "fall.rrd"
    record_run(result, path)
    entries = text_log(Recording(path))
    relaxed = result.log["mpc_time"][result.log["mpc_relaxed"].astype(bool)]
    warnings = [t for t, _, level in entries if level == "WARN"]
    np.testing.assert_array_equal(warnings, ns(relaxed))
    assert len(warnings) == 15
    errors = [(t, text) for t, text, level in entries if level == "ERROR"]
    assert errors == [(ns(result.fall_time), result.stop_reason)]
    assert len(entries) == len(run_events(result))


def test_mpc_plan_obeys_the_tightened_constraints(walk):
    """At every MPC period the recorded p_ref^0..N−1 is the log's, p_ref^0 is the reference CoP
    the tracking law then used, each p_ref^j lies in the tightened polygon of step j (19) and the
    terminal ξ_ref^N in the terminal one (29) (none of this run's periods was relaxed)."""
    result, rec = walk
    log, setup = result.log, result.setup
    t, cop_plans = rec.temporal("/world/mpc/cop_plan", "LineStrips3D:strips")
    _, cp_plans = rec.temporal("/world/mpc/cp_plan", "LineStrips3D:strips")
    np.testing.assert_array_equal(t, ns(log["mpc_time"]))
    assert not log["mpc_relaxed"].any()
    N = setup.scenario.timing.horizon
    reference_cp = log["reference"][:, :, 0] + log["reference"][:, :, 1] / setup.omega
    for i, when in enumerate(log["mpc_time"]):
        cop = np.array(cop_plans[i][0])
        cp = np.array(cp_plans[i][0])
        assert cop.shape == (N, 3) and cp.shape == (N + 1, 3)
        np.testing.assert_allclose(cop[:, :2], log["mpc_cop_plan"][i], atol=F32)
        k = round(when / setup.scenario.timing.tau)
        np.testing.assert_allclose(log["mpc_cop_plan"][i][0], log["cop_reference"][k], atol=1e-12)
        np.testing.assert_allclose(log["mpc_cp_plan"][i][0], reference_cp[k], atol=1e-9)
        polygons, terminal = horizon_polygons(setup, when)
        for j, polygon in enumerate(polygons):
            assert polygon.signed_distance(log["mpc_cop_plan"][i][j][None])[0] >= -1e-6
        assert terminal.signed_distance(log["mpc_cp_plan"][i][N][None])[0] >= -1e-6


def test_ground_plane_under_everything(walk):
    result, rec = walk
    centre = np.array(rec.static("/world/ground", "Boxes3D:centers")[0])
    half = np.array(rec.static("/world/ground", "Boxes3D:half_sizes")[0])
    assert centre[2] + half[2] == pytest.approx(0.0, abs=1e-9)  # its top face is the floor
    lo, hi = centre[:2] - half[:2], centre[:2] + half[:2]
    cop = result.log["cop"]
    assert np.all(cop >= lo) and np.all(cop <= hi)
    soles = np.array(rec.static("/world/footsteps", "LineStrips3D:strips"), dtype=object)
    corners = np.vstack([np.array(s)[:, :2] for s in soles])
    assert np.all(corners >= lo) and np.all(corners <= hi)


def test_foot_wrenches_add_up_to_the_measured_cop(body):
    """Per foot, the recorded contact force and CoP: the feet's normal forces carry the weight
    once settled, and the force-weighted mean of the two foot CoPs is the measured CoP (the
    CoP's definition), at every tick both feet are loaded."""
    result, rec = body
    log = result.log
    forces = {}
    for side in ("left", "right"):
        t, values = scalars_rows(rec, f"/plots/contacts/{side}")
        np.testing.assert_array_equal(t, ns(log["time"]))
        forces[side] = values
        i = 0 if side == "left" else 1
        np.testing.assert_array_equal(values[:, :3], log["sole_force"][:, i])
        np.testing.assert_array_equal(values[:, 3], log["sole_moment_z"][:, i])
    weight = result.setup.scenario.robot.mass * 9.81
    fz = forces["left"][:, 2] + forces["right"][:, 2]
    assert np.median(fz) == pytest.approx(weight, rel=0.02)
    cops = {}
    for side in ("left", "right"):
        t, points = rec.temporal(f"/world/contacts/{side}/cop", "Points3D:positions")
        cops[side] = np.array([p[0] if p else [np.nan] * 3 for p in points])[:, :2]
    both = np.all(np.isfinite(cops["left"]) & np.isfinite(cops["right"]), axis=1)
    assert both.mean() > 0.95
    fl, fr = forces["left"][both, 2:3], forces["right"][both, 2:3]
    mean = (fl * cops["left"][both] + fr * cops["right"][both]) / (fl + fr)
    np.testing.assert_allclose(mean, log["cop"][both], atol=1e-5)  # float32 positions
    # the force arrows start at the foot's CoP and are the force, FORCE_SCALE m per N
    _, vectors = rec.temporal("/world/contacts/left/force", "Arrows3D:vectors")
    arrows = np.array([v[0] for v in vectors if v])
    np.testing.assert_allclose(arrows, FORCE_SCALE * log["sole_force"][:, 0], rtol=1e-5, atol=F32)


def scalars_rows(rec: Recording, entity: str) -> tuple[np.ndarray, np.ndarray]:
    t, values = rec.temporal(entity, "Scalars:scalars")
    return t, np.array(values)


def test_joint_series_are_the_robots_joints(body):
    """One entity per quantity with one named series per actuated joint; torques within the
    model's limits; positions equal the logged MuJoCo configuration's joints."""
    result, rec = body
    log = result.log
    robot = load_robot()
    names = rec.static("/plots/joints/torque", "SeriesLines:names")
    assert tuple(names) == robot.joint_names and len(names) == 30
    _, torque = scalars_rows(rec, "/plots/joints/torque")
    np.testing.assert_array_equal(torque, log["joint_torques"])
    assert np.all(np.abs(torque) <= robot.torque_limits + 1e-9)
    assert np.abs(torque).max() > 10.0  # the legs hold the body up
    _, position = scalars_rows(rec, "/plots/joints/position")
    joints = np.array([robot.q_from_mj(q)[robot.actuated_q_indices] for q in log["qpos"]])
    np.testing.assert_allclose(position, joints, atol=1e-12)


def test_recording_uses_the_palette(body):
    _, rec = body
    for entity, component, name in (
        ("/world/cop", "Points3D:colors", "cop"),
        ("/world/capture_point", "Points3D:colors", "capture_point"),
        ("/world/push", "Arrows3D:colors", "push"),
        ("/world/support", "LineStrips3D:colors", "support"),
        ("/world/contacts/left/cop", "Points3D:colors", "left"),
        ("/plots/x/cop", "SeriesLines:colors", "cop"),
        ("/plots/x/cop_command", "SeriesLines:colors", "cop_command"),
    ):
        assert rec.static(entity, component) == [packed(name)], entity


def _live_run(tmp_path: Path, connect):
    scenario = load_scenario(ROOT / "scenarios/paper_s3_walk.toml")
    setup = build_setup(scenario)
    stream = LiveRecording(setup, connect=connect)
    result = run(setup, observer=stream)
    stream.finish(result)
    return result


def test_live_stream_sends_each_period_as_it_runs(tmp_path):
    """Streaming: after every MPC period new data has left the stream (not only at the end)."""
    sinks, sizes = [], []

    class Counting(LiveRecording):
        def period(self, rows, mpc):
            super().period(rows, mpc)
            sizes.append(len(sinks[0].drain_as_bytes()))

    scenario = load_scenario(ROOT / "scenarios/paper_s1_shift.toml")
    setup = build_setup(scenario)
    stream = Counting(setup, connect=lambda rec: sinks.append(rec.memory_recording()))
    result = run(setup, observer=stream)
    assert len(sizes) == len(result.log["mpc_time"]) > 10
    assert min(sizes) > 0


def test_live_stream_is_the_recording_of_the_file(tmp_path):
    """The stream (to a file sink here, to a spawned viewer with --spawn) holds the same series,
    3-D items and events as ``record_run``'s file of the same run."""
    live = tmp_path / "live.rrd"
    result = _live_run(tmp_path, lambda rec: rec.save(live, default_blueprint=blueprint()))
    record_run(result, tmp_path / "file.rrd")
    a, b = Recording(live), Recording(tmp_path / "file.rrd")
    assert set(a.chunks) == set(b.chunks)
    for entity in ("/plots/y/capture_point", "/plots/x/cop", "/plots/solver/mpc_solve_us"):
        ta, va = scalars(a, entity)
        tb, vb = scalars(b, entity)
        np.testing.assert_array_equal(ta, tb)
        np.testing.assert_array_equal(va, vb)
    for entity, component in (
        ("/world/support", "LineStrips3D:strips"),
        ("/world/mpc/cp_plan", "LineStrips3D:strips"),
        ("/world/push", "Arrows3D:vectors"),
        ("/events", "TextLog:text"),
    ):
        ta, va = a.temporal(entity, component)
        tb, vb = b.temporal(entity, component)
        np.testing.assert_array_equal(ta, tb)
        assert va == vb, entity


def test_cli_spawn_streams_to_the_viewer(tmp_path, monkeypatch):
    """``run --spawn``: the stream goes to ``spawn_viewer``'s sink (here a file, not a GUI)."""
    sink = tmp_path / "spawned.rrd"
    monkeypatch.setattr(
        recording_module, "spawn_viewer", lambda rec: rec.save(sink, default_blueprint=blueprint())
    )
    previous = rr.strict_mode()
    code = cli.main(["run", str(ROOT / "scenarios/paper_s1_shift.toml"), "--spawn", "--quiet"])
    rr.set_strict_mode(previous)
    assert code == 0
    rec = Recording(sink)
    t, cp = scalars(rec, "/plots/y/capture_point")
    assert len(t) == round(load_scenario(ROOT / "scenarios/paper_s1_shift.toml").duration / 0.005)
    assert "/run" in rec.chunks and "/world/mpc/cop_plan" in rec.chunks
