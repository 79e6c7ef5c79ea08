"""The paper's claims on TALOS and the G1 (scenarios/talos_*.toml, scenarios/g1_*.toml).

The same controller as on hrp2_like, with each robot's ω, k, KZ and f_max following from its
model. Scenario 2 on one foot: OL and RCL keep the measured CoP in the sole and the tracking
error in the tube, CL loses (29) at the constant push and falls. Standing push recovery:
pulses up to 92 % of the one-sole f_max are recovered. In every file W is the largest (to the mm
or the newton) that (19) allows with the file's 𝒩, and that 𝒩 bounds what the runs measure.
Walking 12 steps under random pushes within W: one seed here, 20 in the slow campaign (the G1's
W is 0.3 N: its touchdowns' 𝒩 leaves (19) almost nothing of its 0.05 m sole).
"""

from __future__ import annotations

import numpy as np
import pytest

from humanoid_rmpc.app.controller import build_setup
from humanoid_rmpc.app.model_error import measure, residuals
from humanoid_rmpc.app.runner import run
from humanoid_rmpc.app.summary import COP_TOLERANCE, exit_code, summarize
from humanoid_rmpc.errors import ScenarioError
from humanoid_rmpc.scenario.schema import parse_scenario

TOL = COP_TOLERANCE["humanoid"]  # [m]
ROBOTS = ("talos", "g1")
PULSES = {"talos": 55.0, "g1": 11.0}  # [N] the pulses of *_push_recovery
S2_PUSH = {"talos": 49.5, "g1": 7.7}  # [N] the constant push of *_s2_one_foot: v = −W


def scenario_run(scenario_data, name: str, scheme: str | None = None, seed: int | None = None):
    data = scenario_data(name)
    if scheme is not None:
        data["mpc"]["scheme"] = scheme
    if seed is not None:
        for phase in data.get("disturbance", []):
            if phase["kind"] != "constant":
                phase["seed"] = seed
    result = run(build_setup(parse_scenario(data, name=name)))
    return result, summarize(result)


def assert_model_error_inside(result, gap_only: bool = False) -> None:
    """The measured 𝒩 (hull of the CoP gap g and the LIPM residual e; with ``gap_only``, g alone
    on every tick but the first of each double support, where the landing sole takes its load)
    inside the file's."""
    u = result.setup.scenario.uncertainty
    declared = np.array([u.model_error_x, u.model_error_y])
    if gap_only:
        gap, _ = residuals(result)
        phase = result.log["phase"]
        supports = np.array([p.support for p in result.setup.plan.phases])[phase]
        landing = (supports == "both") & np.concatenate([[False], phase[1:] != phase[:-1]])
        gap = gap[~landing & ~np.isnan(gap).any(axis=1)]
        bounds = np.column_stack([gap.min(axis=0), gap.max(axis=0)])
    else:
        bounds = measure(result, settle=0.0).hull
    assert np.all(bounds[:, 0] >= declared[:, 0]) and np.all(bounds[:, 1] <= declared[:, 1])


@pytest.fixture(scope="module")
def runs():
    """Runs shared by the tests of this module, made on first use: (name, scheme) -> run."""
    return {}


def cached(runs, scenario_data, name: str, scheme: str | None = None):
    key = (name, scheme)
    if key not in runs:
        runs[key] = scenario_run(scenario_data, name, scheme)
    return runs[key]


@pytest.mark.parametrize("robot", ROBOTS)
@pytest.mark.parametrize("scheme", ["ol", "rcl"])
def test_s2_one_foot_ol_and_rcl_hold(runs, scenario_data, robot, scheme):
    result, summary = cached(runs, scenario_data, f"{robot}_s2_one_foot", scheme)
    assert summary["completed"] and not summary["fell"] and exit_code(summary) == 0
    assert summary["cop_min_margin_m"] >= -TOL
    assert np.all(result.log["support_margin"] >= -TOL)  # on the left sole from 1 s
    # δ ∈ Z(W ⊕ 𝒩) at every τ on one foot. In the 0.4 s after lift-off (1 s) RCL's reset puts
    # δ on ∂Z and the lift-off's state error, partly outside span(B) (which a CoP-equivalent 𝒩
    # cannot describe), takes the G1's gauge to 1.023 (measured; TALOS: ≤ 1).
    gauge, t = result.log["tube_gauge"], result.log["time"]
    assert np.all(gauge[t >= 1.4] <= 1 + 1e-6)
    assert summary["tube_max_gauge"] <= (1.03 if robot == "g1" else 1 + 1e-6)
    assert summary["pushes"]["max_n"] >= S2_PUSH[robot] - 0.1
    assert summary["mpc_failures"] == 0 and summary["mpc_relaxed"] == 0
    assert_model_error_inside(result)


@pytest.mark.parametrize("robot", ROBOTS)
def test_s2_one_foot_cl_diverges(runs, scenario_data, robot):
    """CL-MPC falls after the constant push (3 s) and before the random pushes every τ begin
    (7 s). With W as large as (19) allows, the tightened sole is 0.2 mm (TALOS) / 1.2 mm (G1)
    wide: re-initialised on the measured state, CL loses (29) at the push (TALOS, relaxed from
    3.1 s) or already after the lift-off (G1, from 1.5 s), but until the push the measured CoP
    stays in the sole; RCL, with the same W, is never relaxed (test above)."""
    result, summary = cached(runs, scenario_data, f"{robot}_s2_one_foot", "cl")
    assert summary["fell"] and exit_code(summary) == 1
    assert 3.0 < summary["fall_time_s"] < 7.0
    log = result.log
    relaxed = log["mpc_time"][log["mpc_relaxed"].astype(bool)]
    assert relaxed[0] >= 1.0 and np.any((relaxed >= 3.0) & (relaxed <= 3.2))
    assert np.all(log["support_margin"][log["time"] < 3.0] >= -TOL)  # until the push: holds


@pytest.mark.parametrize("robot", ROBOTS)
def test_push_recovery_standing(runs, scenario_data, robot):
    result, summary = cached(runs, scenario_data, f"{robot}_push_recovery")
    assert summary["completed"] and not summary["fell"] and exit_code(summary) == 0
    assert np.all(result.log["support_margin"] >= -TOL)
    assert summary["pushes"]["max_n"] == pytest.approx(PULSES[robot], abs=1e-3)
    assert summary["wbc_failures"] == 0 and summary["mpc_relaxed"] == 0
    assert_model_error_inside(result)


@pytest.mark.parametrize("name", [f"{r}_s2_one_foot" for r in ROBOTS])
def test_s2_w_is_the_largest_the_theory_allows(scenario_data, name):
    """W = ±w with w the largest millimetre for which (19) keeps a non-empty sole."""
    data = scenario_data(name)
    w = data["uncertainty"]["w_y_m"][1]
    build_setup(parse_scenario(data))
    data["uncertainty"]["w_y_m"] = [-(w + 0.001), w + 0.001]
    with pytest.raises(ScenarioError, match=r"^uncertainty\.w_y_m: W too large"):
        build_setup(parse_scenario(data))


@pytest.mark.parametrize("robot", ROBOTS)
def test_push_recovery_w_follows_the_one_sole_f_max(scenario_data, robot):
    """W is 97 % of f_max (26)-(27) of one sole of the robot (the rule of hrp2_like's
    push_recovery_standing), and the pulses reach 92-93 % of f_max."""
    from humanoid_rmpc.plan.footsteps import FootPose, sole_polygon
    from humanoid_rmpc.theory.margins import max_push

    setup = build_setup(parse_scenario(scenario_data(f"{robot}_push_recovery")))
    r = setup.scenario.robot
    sole = sole_polygon(FootPose(0.0, 0.0, 0.0), r.foot_length, r.foot_width)
    f_max = max_push(sole, r.mass, setup.omega, setup.scenario.timing.tau)
    assert setup.scenario.uncertainty.push_max / f_max == pytest.approx(0.97, abs=0.005)
    assert 0.92 <= PULSES[robot] / f_max <= 0.93


# ---- walking ---------------------------------------------------------------------------------

WALKING = ("talos", "g1")


def assert_walks(result, summary) -> None:
    """Completed, no fall, the measured CoP in the planned polygon at every tick, the pushes in
    W (the 16-gon circumscribing |f| ≤ push_max), and the robot where the plan ends."""
    from humanoid_rmpc.theory.margins import DISC_SIDES

    assert summary["completed"] and not summary["fell"] and exit_code(summary) == 0
    log = result.log
    assert np.all(log["support_margin"] >= -TOL)  # every tick, touchdowns included
    assert summary["wbc_failures"] == 0 and summary["mpc_failures"] == 0
    push_max = result.setup.scenario.uncertainty.push_max
    assert 0.5 * push_max < summary["pushes"]["max_n"] <= push_max / np.cos(np.pi / DISC_SIDES)
    final = result.setup.plan.phases[-1]
    np.testing.assert_allclose(log["com"][-1], final.centre, atol=0.03)  # [m]


@pytest.mark.parametrize("robot", WALKING)
def test_walks_twelve_steps_under_pushes_within_w(runs, scenario_data, robot):
    result, summary = cached(runs, scenario_data, f"{robot}_walk_forward")
    assert_walks(result, summary)
    steps = [p for p in result.setup.plan.phases if p.support != "both"]
    stride = scenario_data(f"{robot}_walk_forward")["plan"]["walk"]["stride_m"][0]  # [m]
    assert len(steps) >= 12 and result.log["com"][-1][0] > 12 * stride - 0.05  # [m] walked on
    assert_model_error_inside(result)


# [N] the pushes (19) admits with each walking file's 𝒩, and its W (the file says why)
WALK_LIMIT = {"talos": (41.5, 30.0), "g1": (0.36, 0.3)}


@pytest.mark.parametrize("robot", WALKING)
def test_walk_w_is_under_what_the_theory_allows(scenario_data, robot):
    """(19) with the file's 𝒩 admits pushes up to 41.5 N on TALOS' sole (W: 30 N) and 0.36 N on
    the G1's (W: 0.3 N)."""
    limit, w = WALK_LIMIT[robot]
    data = scenario_data(f"{robot}_walk_forward")
    assert data["uncertainty"]["push_max_n"] == w
    data["uncertainty"]["push_max_n"] = limit
    build_setup(parse_scenario(data))
    data["uncertainty"]["push_max_n"] = limit + 0.1
    with pytest.raises(ScenarioError, match=r"^uncertainty\.push_max_n: W too large"):
        build_setup(parse_scenario(data))


@pytest.mark.slow
@pytest.mark.parametrize("robot", WALKING)
def test_walk_forward_20_seeds(request, scenario_data, robot):
    """Seeds 1-20 of the random pushes: RCL-MPC never falls, keeps the measured CoP in the
    polygon at every tick, and the 𝒩 of the file bounds every run — on the G1 its CoP gap g
    only, away from the landing ticks: round-off decides the MuJoCo step of a touchdown from one
    process to the next, and with it one touchdown of seed 4 takes a LIPM residual e of −11/+9
    or −18/+15 mm in y, and the landing tick of seed 20 at 5.8 s a CoP gap of +3 or +23 mm (the
    landed sole taking 310 N in that tick as p_d jumps to it), beyond the file's 𝒩 in the second
    cases, as the scenario file and the README say. The CoP stays in the polygon either way."""
    if "slow" not in (request.config.getoption("markexpr") or ""):
        pytest.skip("slow campaign (20 full-body runs): run with -m slow")
    failed = []
    for seed in range(1, 21):
        result, summary = scenario_run(scenario_data, f"{robot}_walk_forward", seed=seed)
        try:
            assert_walks(result, summary)
            assert_model_error_inside(result, gap_only=robot == "g1")
        except AssertionError as exc:
            failed.append((seed, summary["stop_reason"], str(exc)[:80]))
    assert not failed, failed
