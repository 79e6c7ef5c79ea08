"""The LIPM's planned-run MPC (control.mpc_planned) against RobustMpc, period by period, and the
closed-form loop built on it (app.lipm_loop) against the tick-by-tick loop."""

from __future__ import annotations

import numpy as np
import pytest

from humanoid_rmpc.app.controller import build_mpc, build_setup
from humanoid_rmpc.app.horizon import RunHorizons
from humanoid_rmpc.app.runner import run
from humanoid_rmpc.control import mpc_planned
from humanoid_rmpc.control.mpc_planned import INF, PlannedMpc, PlannedRun
from humanoid_rmpc.scenario.schema import parse_scenario


def _setup(scenario_data, name, scheme):
    data = scenario_data(name)
    data["mpc"]["scheme"] = scheme
    data["plant"] = {"kind": "lipm"}
    return build_setup(parse_scenario(data, name=name))


@pytest.mark.parametrize(
    ("name", "scheme"), [("paper_s3_walk", "rcl"), ("walk_forward", "ol"), ("walk_forward", "cl")]
)
def test_every_period_is_robust_mpcs_qp_and_solution(scenario_data, name, scheme):
    """Along a whole run, each period's QP (gradient, C, bounds) built from the run's state is
    RobustMpc.build's for the same MpcInput, and its first outputs (p_ref^0, x_ref^0) are
    RobustMpc.solve's."""
    setup = _setup(scenario_data, name, scheme)
    result = run(setup, keep_mpc_inputs=True)
    inputs = result.mpc_inputs
    K = len(inputs)
    mpc, reference_mpc = build_mpc(setup), build_mpc(setup)
    horizons = RunHorizons(setup, K)
    plan = PlannedRun(mpc.formulation, setup.tightened, horizons.phases, horizons.desired, K)
    planned = PlannedMpc(mpc, plan)
    assert K > 100
    walking, previous = 0, None
    for k, data in enumerate(inputs):
        x0 = data.reference_state if scheme == "ol" else data.state
        x = x0.ravel()
        _, g, C, lo, hi = reference_mpc.build(data)
        g_k, C_k, lo_k, hi_k = planned.problem(k, x)
        np.testing.assert_allclose(g_k, g, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(C_k, C)
        np.testing.assert_allclose(lo_k, np.clip(lo, -INF, INF), atol=1e-14)
        np.testing.assert_allclose(hi_k, np.clip(hi, -INF, INF), atol=1e-14)
        expected = reference_mpc.solve(data)
        result_k = planned.solve(k, x)
        y = result_k.z @ planned.output_u + x @ planned.output_x0  # (p, c, ċ) of x, then of y
        np.testing.assert_allclose(y[[0, 3]], expected.cop_reference[0], atol=1e-9)
        np.testing.assert_allclose(y[[1, 2, 4, 5]], expected.initial_reference.ravel(), atol=1e-9)
        walking += k > 0 and not np.array_equal(lo_k, previous)
        previous = lo_k
    assert walking > 10  # the polygons changed from period to period while walking


@pytest.mark.parametrize(
    ("name", "scheme"),
    [("paper_s3_walk", "ol"), ("paper_s2_uncertainty", "cl"), ("walk_forward", "rcl")],
)
def test_the_closed_form_loop_is_the_tick_by_tick_loop(scenario_data, name, scheme, monkeypatch):
    """The planned MPC with each period's end in closed form (one affine map per period, the
    relaxed periods through RobustMpc.relax) gives the tick-by-tick run: OL (its x^0 is the
    reference), CL on scenario 2 (relaxed from the constant push on, then diverging) and RCL
    walking (its QP data in blocks of 32 periods, as a long run gets them)."""
    if name == "walk_forward":
        monkeypatch.setattr(mpc_planned, "BLOCK", 32)
    setup = _setup(scenario_data, name, scheme)
    a, b = run(setup), run(setup, closed_form=False)
    assert a.stop_reason == b.stop_reason and a.fell == b.fell
    if scheme == "cl":
        assert a.log["mpc_relaxed"].sum() > 5
    np.testing.assert_array_equal(a.log["mpc_relaxed"], b.log["mpc_relaxed"])
    assert a.diverged_time == b.diverged_time
    # round-off grows as e^{ωt} once the capture point has left (CL): compared until then
    until = np.inf if a.diverged_time is None else a.diverged_time
    ticks, periods = a.log["time"] < until, a.log["mpc_time"] < until
    for key in ("com", "com_velocity", "cop", "reference", "support_margin", "capture_point"):
        np.testing.assert_allclose(a.log[key][ticks], b.log[key][ticks], atol=1e-9, err_msg=key)
    for key in ("mpc_cop_plan", "mpc_cp_plan"):
        np.testing.assert_allclose(a.log[key][periods], b.log[key][periods], atol=1e-9, err_msg=key)


@pytest.mark.parametrize(
    ("name", "scheme"), [("walk_forward", "rcl"), ("paper_s2_uncertainty", "cl")]
)
def test_common_rows_leave_every_run_as_it_was(scenario_data, name, scheme, monkeypatch):
    """Writing every polygon of the plan in the plan's common normals (redundant rows pushed
    out, one C for the whole run) changes no period's solution: the same run as with each
    shape's own rows (C new whenever the sequence of shapes changes), relaxed periods included."""
    from humanoid_rmpc.app import controller

    common = run(_setup(scenario_data, name, scheme))
    mpc = build_mpc(_setup(scenario_data, name, scheme))
    assert len(mpc.constraints._shapes) == 1
    monkeypatch.setattr(controller, "COMMON_ROWS", 0)
    setup = _setup(scenario_data, name, scheme)
    assert len(build_mpc(setup).constraints._shapes) > 1 or name != "walk_forward"
    own = run(setup)
    np.testing.assert_array_equal(common.log["mpc_relaxed"], own.log["mpc_relaxed"])
    until = np.inf if common.diverged_time is None else common.diverged_time
    ticks, periods = common.log["time"] < until, common.log["mpc_time"] < until
    for key in ("com", "cop", "reference", "support_margin"):
        np.testing.assert_allclose(common.log[key][ticks], own.log[key][ticks], atol=1e-9)
    np.testing.assert_allclose(
        common.log["mpc_cop_plan"][periods], own.log["mpc_cop_plan"][periods], atol=1e-9
    )
