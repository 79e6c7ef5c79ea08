"""The paper's claims on the full body: the HRP-2-like model in MuJoCo under the whole-body QP.

Contact tolerance: the measured CoP comes from MuJoCo's contact forces at the 4 sole-corner
spheres (5 mm radius, centred on the sole's corners), whose contact points lie under the corners;
the CoP of their forces is inside the sole up to the soft contact's penetration and the moment of
tangential forces (well under a millimetre while standing). Walking adds where the soles are: the
CoP is checked against the *planned* support polygon, and the soles land within 0.1 mm and 0.03°
of their planned poses in the runs below (walk_forward, walk_turn, humanoid_s3_walk), tilted by
under 0.1° (a sphere's contact point moves by r sin θ < 0.01 mm). The stated tolerance, one
sphere radius, is 5 mm (``app.summary.COP_TOLERANCE``); the runs below keep a positive margin.

Walking scenarios (scenarios/walk_forward.toml, walk_turn.toml, push_recovery_standing.toml,
humanoid_s3_walk.toml): RCL-MPC keeps the robot up with the measured CoP in the planned polygon at
every tick, the soles land where planned and are on the floor when their touchdown comes (no
slam), a swinging sole never touches the floor before its landing approach (no scuffing), and the
𝒩 written in each file bounds the CoP gap and the LIPM residual the runs measure. On scenario 3
CL-MPC diverges after the constant push while OL and RCL walk on; exceed_w fails cleanly.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import mujoco
import numpy as np
import pytest

from humanoid_rmpc.app.controller import build_setup
from humanoid_rmpc.app.model_error import measure
from humanoid_rmpc.app.runner import run
from humanoid_rmpc.app.summary import COP_TOLERANCE, exit_code, summarize
from humanoid_rmpc.control.wbc import WbcConfig
from humanoid_rmpc.plan.swing import LANDING_CREEP
from humanoid_rmpc.scenario.schema import parse_scenario

TOL = COP_TOLERANCE["humanoid"]  # [m]
ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
TAU = 0.005  # [s] the scenarios' tracking period
WALKING = ("walk_forward", "walk_fast", "walk_turn", "push_recovery_standing", "humanoid_s3_walk")


def scenario_run(name: str, scheme: str | None = None, seed: int | None = None):
    """Run a shipped scenario (optionally another scheme, or another seed for its random
    pushes); return (result, summary)."""
    data = tomllib.loads((SCENARIOS / f"{name}.toml").read_text(encoding="utf-8"))
    if scheme is not None:
        data["mpc"]["scheme"] = scheme
    if seed is not None:
        for phase in data.get("disturbance", []):
            if phase["kind"] != "constant":
                phase["seed"] = seed
    result = run(build_setup(parse_scenario(data, name=name)))
    summary = summarize(result)
    json.dumps(summary, allow_nan=False)  # strict JSON: null, never NaN or Infinity
    return result, summary


@pytest.fixture(scope="module")
def s2_runs():
    return {s: scenario_run("humanoid_s2_uncertainty", s) for s in ("ol", "cl", "rcl")}


@pytest.mark.parametrize("scheme", ["ol", "rcl"])
def test_s2_full_body_ol_and_rcl_stay_up_with_the_measured_cop_in_the_sole(s2_runs, scheme):
    result, summary = s2_runs[scheme]
    assert summary["completed"] and not summary["fell"] and exit_code(summary) == 0
    assert summary["cop_min_margin_m"] >= -TOL
    assert summary["tube_max_gauge"] <= 1 + 1e-6  # δ ∈ Z(W ⊕ 𝒩) at every τ
    assert summary["pushes"]["max_n"] > 30.0  # the constant push of 35.6 N and random ones
    assert summary["mpc_failures"] == 0
    log = result.log
    single = log["time"] >= 1.0  # on the left foot: the measured CoP in that sole
    assert np.all(log["support_margin"][single] >= -TOL)


def test_s2_full_body_cl_loses_balance(s2_runs):
    """CL-MPC: (29) is infeasible from the first MPC period of the constant push on (relaxed),
    the state diverges and the robot falls before the random pushes every τ begin (7 s)."""
    result, summary = s2_runs["cl"]
    assert summary["fell"] and exit_code(summary) == 1
    assert 3.0 < summary["fall_time_s"] < 7.0
    log = result.log
    relaxed = log["mpc_time"][log["mpc_relaxed"].astype(bool)]
    assert 3.0 <= relaxed[0] <= 3.2
    rcl = s2_runs["rcl"][0].log
    assert not rcl["mpc_relaxed"].any()  # the same pushes leave RCL-MPC's (29) feasible


def test_s2_measured_model_error_is_inside_the_scenario_N(s2_runs):
    """𝒩 in the scenario file bounds what the full body actually does (g and e)."""
    for scheme in ("ol", "rcl"):
        result, _ = s2_runs[scheme]
        u = result.setup.scenario.uncertainty
        bounds = measure(result, settle=0.0).hull
        declared = np.array([u.model_error_x, u.model_error_y])
        assert np.all(bounds[:, 0] >= declared[:, 0]) and np.all(bounds[:, 1] <= declared[:, 1])


# ---- walking ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def walking_runs():
    """RCL-MPC on each walking scenario as shipped."""
    return {name: scenario_run(name) for name in WALKING}


@pytest.fixture(scope="module")
def s3_runs(walking_runs):
    out = {s: scenario_run("humanoid_s3_walk", s) for s in ("ol", "cl")}
    out["rcl"] = walking_runs["humanoid_s3_walk"]
    return out


def base_yaw(qpos: np.ndarray) -> float:
    """Heading [rad] of the free-joint quaternion (w, x, y, z) of a MuJoCo qpos."""
    w, x, y, z = qpos[3:7]
    return float(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


PUSHES = {  # [N] the largest push each scenario applies (random draws: at least this)
    "walk_forward": 30.0,  # uniform in W (35.6 N): up to 36.3 N
    "walk_fast": 20.0,  # uniform in W: up to 25 N
    "walk_turn": 15.0,  # uniform in W: up to 20 N
    "push_recovery_standing": 45.0,  # pulses
    "humanoid_s3_walk": 35.5,  # the constant v = −0.05 m: 35.56 N
}


@pytest.mark.parametrize("name", WALKING)
def test_rcl_walks_with_the_measured_cop_in_the_polygon_at_every_tick(walking_runs, name):
    result, summary = walking_runs[name]
    assert summary["completed"] and not summary["fell"] and exit_code(summary) == 0
    log = result.log
    assert np.all(log["support_margin"] >= -TOL)  # every tick, touchdowns included
    assert summary["wbc_failures"] == 0 and summary["mpc_failures"] == 0
    assert summary["pushes"]["max_n"] >= PUSHES[name] - 1e-6
    # the robot went where the plan goes: the CoM ends over the final support, facing its way
    final = result.setup.plan.phases[-1]
    np.testing.assert_allclose(log["com"][-1], final.centre, atol=0.03)  # [m]
    heading = np.mean([pose.yaw for pose in final.feet.values()])
    assert abs(base_yaw(log["qpos"][-1]) - heading) < 0.05  # [rad] (walk_turn: π/2)


@pytest.mark.parametrize("name", WALKING)
def test_measured_model_error_is_inside_the_scenario_N(walking_runs, name):
    """The 𝒩 written in the file bounds the CoP gap g and the LIPM residual e of this run."""
    result, _ = walking_runs[name]
    u = result.setup.scenario.uncertainty
    bounds = measure(result, settle=0.0).hull
    declared = np.array([u.model_error_x, u.model_error_y])
    assert np.all(bounds[:, 0] >= declared[:, 0]) and np.all(bounds[:, 1] <= declared[:, 1])


@pytest.mark.parametrize("name", ("walk_forward", "walk_fast", "walk_turn", "humanoid_s3_walk"))
def test_soles_land_where_planned_on_the_floor_and_never_scuff(walking_runs, name):
    """Every landing sole meets the floor during its creep (plan.swing), before its planned
    touchdown, and is held there by the QP until then without a slam; it is placed within 0.2 mm
    and 0.1° of its planned pose, and carries nothing while it swings above its landing
    approach."""
    result, _ = walking_runs[name]
    log, plan = result.log, result.setup.plan
    robot_model = mujoco.MjModel.from_xml_path(str(ROOT / "models/hrp2_like/scene.xml"))
    data = mujoco.MjData(robot_model)
    force = log["sole_normal_force"]  # [N] (left, right) at the end of each tick
    landing_height = WbcConfig().landing_height
    touchdowns = 0
    for i, phase in enumerate(plan.phases[1:], start=1):
        swing = plan.phases[i - 1]
        if phase.support != "both" or swing.land is None:
            continue
        side = "left" if swing.support == "right" else "right"
        k = ("left", "right").index(side)
        first, last = round(swing.start / TAU), round(phase.start / TAU) - 1
        creep = round((phase.start - LANDING_CREEP) / TAU)
        touched = np.flatnonzero(force[first + 1 : last + 1, k] > 0.05) + first + 1  # [N]
        assert touched.size and creep <= touched[0] < last  # met the floor in the creep, early
        held = log["held_touchdowns"]
        assert held[last] > held[touched[0] - 1]  # held by the QP before the touchdown
        # [N] a touch, not a slam: under 3.5 % of the weight (met at 10 mm/s, the sole took 25-75 N)
        assert force[touched[0] : last + 1, k].max() < 20.0
        for j in range(first + 1, last):
            target = plan.contact_targets(log["time"][j]).foot(side)
            if target.position[2] > landing_height or target.velocity[2] > 0.0:
                assert force[j, k] == 0.0, f"{side} sole touched the floor at {log['time'][j]} s"
        data.qpos[:] = log["qpos"][last + 20]  # 0.1 s into the double support
        mujoco.mj_kinematics(robot_model, data)
        site = mujoco.mj_name2id(robot_model, mujoco.mjtObj.mjOBJ_SITE, f"{side}_sole")
        rotation = data.site_xmat[site].reshape(3, 3)
        assert np.linalg.norm(data.site_xpos[site][:2] - swing.land.xy) < 2e-4  # [m]
        assert abs(np.arctan2(rotation[1, 0], rotation[0, 0]) - swing.land.yaw) < np.radians(0.1)
        touchdowns += 1
    assert touchdowns >= 9
    assert log["held_touchdowns"][-1] >= touchdowns  # each touchdown was held at least a tick


def test_s3_full_body_cl_diverges_after_the_push_ol_and_rcl_walk_on(s3_runs):
    """Paper scenario 3 on the full body. OL and RCL complete the nine steps with the measured
    CoP in the polygon; CL-MPC's terminal constraint (29) becomes infeasible once the robot
    stands on one foot under the constant push (from 10 s), it is relaxed and the robot falls.
    RCL never needs the relaxation. (No OL overshoot, as on the LIPM plant: see README.)"""
    for scheme in ("ol", "rcl"):
        result, summary = s3_runs[scheme]
        assert summary["completed"] and exit_code(summary) == 0, scheme
        assert np.all(result.log["support_margin"] >= -TOL)
    assert not s3_runs["rcl"][0].log["mpc_relaxed"].any()
    result, summary = s3_runs["cl"]
    assert summary["fell"] and exit_code(summary) == 1
    assert summary["fall_time_s"] > 7.0  # after the push began
    log = result.log
    relaxed = log["mpc_time"][log["mpc_relaxed"].astype(bool)]
    assert relaxed[0] >= 7.0 and summary["fall_time_s"] > relaxed[0]
    ok = log["time"] < 7.0  # before the push CL walks like the others
    assert np.all(log["support_margin"][ok] >= -TOL)


def test_exceed_w_fails_cleanly_through_the_cli(tmp_path):
    """150 N for 1 s against a design for 35 N: exit code 1, "fell": true, no traceback."""
    summary_path = tmp_path / "exceed_w.json"
    proc = subprocess.run(
        [sys.executable, "-m", "humanoid_rmpc.app.cli", "run", str(SCENARIOS / "exceed_w.toml")]
        + ["--quiet", "--summary", str(summary_path)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert proc.returncode == 1, proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr
    summary = json.loads(summary_path.read_text())
    assert summary["fell"] and not summary["completed"]
    assert 1.0 < summary["fall_time_s"] < 5.0  # after the push began
    assert summary["pushes"]["max_n"] == pytest.approx(150.0)


# ---- walk_forward on 50 seeds and walk_fast on 20 (slow) ---------------------------------------


def _seed_outcome(args):
    """(seed, completed and up, min CoP margin [m], max tube gauge, relaxed periods)."""
    name, scheme, seed = args
    result, summary = scenario_run(name, scheme, seed)
    up = summary["completed"] and not summary["fell"]
    margin = float(np.min(result.log["support_margin"]))
    gauge = float(np.max(result.log["tube_gauge"]))
    return seed, up, margin, gauge, summary["mpc_relaxed"]


def _campaign(name, scheme, seeds):
    with ProcessPoolExecutor(max_workers=2) as pool:
        return list(pool.map(_seed_outcome, [(name, scheme, seed) for seed in seeds]))


@pytest.mark.slow
def test_walk_forward_50_seeds_paper_w_rcl_stays_in_the_sole_and_the_tube(request):
    """walk_forward, W designed for the paper's 35.6 N and pushes drawn in it, redrawn every T,
    on seeds 1-50: RCL-MPC never falls, keeps the measured CoP in the support polygon at every
    tick, the tracking error in the tube (gauge ≤ 1.02) and never relaxes (29). OL and CL on
    seeds 1-10 are printed (run with ``pytest -m slow -s``)."""
    if "slow" not in (request.config.getoption("markexpr") or ""):
        pytest.skip("slow campaign (70 full-body runs): run with -m slow")
    rows = _campaign("walk_forward", "rcl", range(1, 51))
    print("\nwalk_forward RCL, seeds 1-50 (seed, up, min margin [mm], max gauge, relaxed):")
    for seed, up, margin, gauge, relaxed in rows:
        print(f"  {seed:3d} {up!s:5} {1e3 * margin:+7.2f} {gauge:.4f} {relaxed}")
    for scheme in ("ol", "cl"):
        others = _campaign("walk_forward", scheme, range(1, 11))
        ups = sum(up for _, up, *_ in others)
        print(
            f"  {scheme.upper()}: {ups}/10 up, min margin "
            f"{1e3 * min(m for _, _, m, _, _ in others):+.2f} mm"
        )
    assert all(up for _, up, *_ in rows)
    assert min(margin for _, _, margin, _, _ in rows) >= -TOL
    assert max(gauge for *_, gauge, _ in rows) <= 1.02
    assert sum(relaxed for *_, relaxed in rows) == 0


@pytest.mark.slow
def test_walk_fast_20_seeds_rcl_stays_up_with_the_cop_in_the_polygon(request):
    """walk_fast (0.25 m strides, 0.6 s single and 0.1 s double supports), W for 25 N with its
    own measured 𝒩 and pushes drawn in it, seeds 1-20: RCL-MPC never falls, keeps the measured
    CoP in the support polygon at every tick, the tracking error in the tube (gauge ≤ 1.02) and
    never relaxes (29)."""
    if "slow" not in (request.config.getoption("markexpr") or ""):
        pytest.skip("slow campaign (20 full-body runs): run with -m slow")
    rows = _campaign("walk_fast", "rcl", range(1, 21))
    assert all(up for _, up, *_ in rows)
    assert min(margin for _, _, margin, _, _ in rows) >= -TOL
    assert max(gauge for *_, gauge, _ in rows) <= 1.02
    assert sum(relaxed for *_, relaxed in rows) == 0
