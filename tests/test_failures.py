"""Runs that fail say so, truthfully: MuJoCo's blow-up at the step it happens, a LIPM capture
point that cannot come back, whole-body QP failures counted (and silenced by --quiet), and every
summary strict JSON."""

from __future__ import annotations

import json
import logging
import math
import re

import numpy as np
import pytest

from humanoid_rmpc import api
from humanoid_rmpc.app.cli import main
from humanoid_rmpc.app.controller import build_setup
from humanoid_rmpc.control.wbc import WholeBodyController
from humanoid_rmpc.errors import SolverError
from humanoid_rmpc.scenario.library import shipped

TAU = 0.005  # [s]


def strict_json(text: str) -> dict:
    """json.loads that refuses NaN, Infinity and -Infinity."""

    def refuse(constant: str):
        raise ValueError(f"not strict JSON: {constant}")

    return json.loads(text, parse_constant=refuse)


def run_cli(args: list[str], capsys) -> tuple[int, str, str]:
    code = main(args)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_a_ten_million_newton_push_is_a_blow_up_at_the_step_it_happens(tmp_path, capsys):
    """A lateral 10⁷ N push on the standing full body: MuJoCo flags a bad qacc and resets the
    state itself. The run stops there with exit 1 and says so, at a time inside the push's
    first ticks (not the reset state's t ≈ 0, not a fall)."""
    summary_path = tmp_path / "s.json"
    push = 'disturbance=[{kind="constant", start_s=0.2, end_s=0.4, force_n=[0.0, 1e7]}]'
    code, _, err = run_cli(
        ["run", "humanoid_s1_shift", "--set", push, "--duration", "1.0", "--quiet"]
        + ["--summary", str(summary_path)],
        capsys,
    )
    summary = strict_json(summary_path.read_text())
    assert code == 1 and "Traceback" not in err
    reason = summary["stop_reason"]
    assert reason.startswith("simulation blew up at t = ") and "bad qacc" in reason, reason
    assert "MuJoCo reset the state" in reason
    when = float(re.search(r"t = ([\d.]+) s", reason).group(1))
    assert 0.2 < when <= 0.2 + 3 * TAU  # after the push started, within its first ticks
    assert not summary["fell"] and not summary["completed"]
    # The log ends at the last tick before the blow-up: no sample of the reset state.
    assert summary["duration_s"] <= when + 1e-9
    assert summary["pushes"]["max_n"] == pytest.approx(1e7)
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_a_capture_point_outside_the_support_cannot_come_back(capsys, tmp_path):
    """Paper scenario 2 with CL-MPC, stopped at 2.5 s: the CP leaves the foot at the first
    constant push (1.9 s) but is not yet divergence_m out at the end. Before, this exited 0 as
    completed; with fixed feet and the CoP in 𝒫, ξ̇ = ω(ξ − p) only drives it further out, so
    the run is reported as diverged, with the time it left, exit 1."""
    scenario = api.load("paper_s2_uncertainty", scheme="cl", duration=2.5)
    run = api.simulate(scenario)
    s, log = run.summary, run.log
    assert run.exit_code == 1 and s["diverged"] and not s["fell"] and not s["completed"]
    assert s["cop_inside"]  # the CoP stayed in 𝒫: only the CP is out
    assert s["stop_reason"].startswith(f"diverged at t = {s['diverged_time_s']:.3f} s")
    t, margin = log["time"], log["capture_point_margin"]
    left = t >= s["diverged_time_s"] - 1e-12
    assert margin[~left].min() >= -1e-6 and margin[left][0] < -1e-6
    # Once out, the distance outside grows at every tick (it cannot come back)...
    assert np.all(np.diff(margin[left]) < 0.0)
    # ...and still short of the plant's fall criterion at the end (that exited 0 before).
    assert -margin[-1] < scenario.plant.divergence
    code, _, _ = run_cli(
        ["run", "paper_s2_uncertainty", "--scheme", "cl", "--duration", "2.5", "--quiet"], capsys
    )
    assert code == 1


def test_capture_point_margins_over_a_run_are_each_hulls_signed_distance():
    """The run-at-once margins (stacked half-planes, exact distance outside) equal each reachable
    hull's own signed distance, inside and outside, on a 27-phase walk; every hull contains the
    support polygons of its phase and of all later ones."""
    setup = build_setup(api.load("walk_forward", plant="lipm"))
    support, polygons = setup.reachable_support, setup.plan.polygons()
    for i, hull in enumerate(support.polygons):
        for later in polygons[i:]:
            assert hull.signed_distance(later.vertices()).min() >= -1e-12
    rng = np.random.default_rng(0)
    phases = rng.integers(0, len(support.polygons), 4000)
    points = rng.uniform([-0.3, -0.3], [2.2, 0.3], (4000, 2))  # soles: x −0.12 … 1.92 m
    margin = support.margins(points, phases)
    hulls = [support.polygons[k] for k in phases]
    expected = np.array([h.signed_distance(p) for h, p in zip(hulls, points, strict=True)])
    assert (expected < 0).sum() > 500 and (expected > 0).sum() > 500  # both sides sampled
    np.testing.assert_allclose(margin, expected, atol=1e-12)


def test_a_huge_push_on_the_lipm_diverges_and_falls(capsys):
    run = api.simulate(
        api.load(
            "paper_s1_shift",
            {
                "disturbance": [
                    {"kind": "constant", "start_s": 1.0, "end_s": 2.0, "force_n": [0, 1e7]}
                ]
            },
        )
    )
    assert run.exit_code == 1 and run.summary["diverged"] and run.summary["fell"]
    assert 1.0 <= run.summary["diverged_time_s"] <= 1.0 + 2 * TAU
    strict_json(json.dumps(run.summary, allow_nan=False))


@pytest.fixture
def failing_wbc(monkeypatch):
    """The whole-body QP fails on every third call from t = 0.2 s on."""
    original = WholeBodyController.compute
    calls = {"n": 0}

    def compute(self, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] > 140 and calls["n"] % 3 == 0:  # after the 0.5 s settle and 0.2 s
            raise SolverError("whole-body QP not solved", status="TEST_FAILURE")
        return original(self, *args, **kwargs)

    monkeypatch.setattr(WholeBodyController, "compute", compute)
    return calls


@pytest.mark.parametrize("quiet", [False, True])
def test_whole_body_qp_warnings_are_rate_limited_and_quiet_silences_them(
    failing_wbc, tmp_path, capsys, caplog, quiet
):
    summary_path = tmp_path / "s.json"
    args = ["run", "humanoid_s1_shift", "--duration", "0.5", "--summary", str(summary_path)]
    with caplog.at_level(logging.WARNING, logger="humanoid_rmpc"):
        code, out, _ = run_cli(args + (["--quiet"] if quiet else []), capsys)
    summary = strict_json(summary_path.read_text())
    failures = summary["wbc_failures"]
    assert failures > 10  # every third tick from 0.2 s
    warnings = [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING]
    per_tick = sum("holding the previous torques" in w for w in warnings)
    counted = sum(f"{failures} whole-body QPs failed" in w for w in warnings)
    if quiet:
        assert warnings == [] and out == ""
    else:
        assert per_tick == 1 and counted == 1 and len(warnings) == 2  # the first, then a count


def test_every_shipped_scenario_writes_a_strict_json_summary(tmp_path, capsys):
    """Each shipped scenario through the CLI: the LIPM ones whole, the full-body ones for 1 s
    (exceed_w for 3 s, its fall at 2.2 s included; the whole runs are in the scenario tests,
    whose summaries are checked strict too)."""
    for scenario in shipped():
        path = tmp_path / f"{scenario.name}.json"
        loaded = api.load(scenario.name)
        full_body = loaded.plant.kind == "humanoid"
        duration = (3.0 if scenario.name == "exceed_w" else 1.0) if full_body else loaded.duration
        code, _, err = run_cli(
            ["run", scenario.name, "--quiet", "--duration", str(duration), "--summary", str(path)],
            capsys,
        )
        assert code in (0, 1), (scenario.name, err)
        summary = strict_json(path.read_text())
        for key, value in summary.items():
            assert not (isinstance(value, float) and not math.isfinite(value)), key


def test_a_failed_daqp_setup_raises_with_its_status():
    """DAQP's setup reports a Hessian that is not positive definite (what the condensed MPC
    produced at long horizons); the backend raises instead of solving from a broken workspace."""
    from humanoid_rmpc.control.qp import make_backend

    backend = make_backend("daqp", 2, 2)
    H = np.array([[1.0, 2.0], [2.0, 1.0]])  # eigenvalues 3 and -1
    with pytest.raises(
        SolverError, match=r"DAQP setup failed \(status: exitflag -5 \(non-convex\)\)"
    ):
        backend.solve(H, np.zeros(2), np.eye(2), -np.ones(2), np.ones(2))
