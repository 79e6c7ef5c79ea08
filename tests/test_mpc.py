"""The OL/CL/RCL MPC QPs: KKT optimality, constraints (19), (29), (30), backends, relaxation, and
the capture-point formulation against the condensed one it replaced."""

from __future__ import annotations

import numpy as np
import pytest
from condensed_mpc import condensed_qp, condensed_solution

from humanoid_rmpc import api
from humanoid_rmpc.app.controller import build_mpc, build_setup, horizon_desired, horizon_polygons
from humanoid_rmpc.control.mpc import MpcInfeasible, MpcInput
from humanoid_rmpc.control.qp import distance_bound, kkt_residuals, make_backend
from humanoid_rmpc.errors import SolverError
from humanoid_rmpc.scenario.schema import parse_scenario
from humanoid_rmpc.theory.lipm import lipm_matrices


def _setup(scenario_data, name="paper_s3_walk", timing=None, **mpc):
    data = scenario_data(name)
    data["mpc"].update(mpc)
    data["timing"].update(timing or {})
    return build_setup(parse_scenario(data))


def _input(setup, t, state, reference=None):
    polygons, terminal = horizon_polygons(setup, t)
    cop, com = horizon_desired(setup, t)
    return MpcInput(
        state=np.asarray(state, dtype=float),
        reference_state=np.asarray(reference if reference is not None else state, dtype=float),
        polygons=polygons,
        terminal_polygon=terminal,
        desired_cop=cop,
        desired_com=com,
        desired_com_velocity=np.zeros_like(cop),
    )


STATES = [
    (0.0, [[0.0, 0.0], [0.0, 0.0]]),
    (1.0, [[0.01, 0.02], [-0.05, -0.15]]),  # starting the first step
    (4.3, [[0.0, 0.01], [0.33, 0.05]]),  # mid shift, on the left foot at y = 0.35 m
]


@pytest.mark.parametrize("scheme", ["ol", "cl", "rcl"])
@pytest.mark.parametrize(("t", "state"), STATES)
def test_solution_is_kkt_optimal_and_satisfies_19_29_30(scenario_data, scheme, t, state):
    setup = _setup(scenario_data, scheme=scheme)
    mpc = build_mpc(setup)
    data = _input(setup, t, state)
    problem = mpc.build(data)
    result = mpc._backend.solve(*problem)
    res = kkt_residuals(*problem, result)
    assert max(res.values()) < 1e-9, res
    assert distance_bound(*problem, result) < 1e-7  # |u − u*|, whitened
    sol = mpc.solve(data)
    assert not sol.relaxed
    for j, polygon in enumerate(data.polygons):  # (19)
        assert np.all(polygon.H @ sol.cop_reference[j] <= polygon.h + 1e-6)
    xi_n = sol.predicted[-1, :, 0] + sol.predicted[-1, :, 1] / setup.omega  # (29)
    assert np.all(data.terminal_polygon.H @ xi_n <= data.terminal_polygon.h + 1e-6)
    x0 = np.asarray(state)
    if scheme == "cl":  # (31)
        np.testing.assert_allclose(sol.initial_reference, x0)
    elif scheme == "rcl":  # (30): x^0 − x_ref^0 ∈ Z
        assert setup.margins.tube_gauge(x0 - sol.initial_reference) <= 1 + 1e-9
    # The prediction follows (9) at the MPC period.
    A, B = lipm_matrices(setup.omega, setup.scenario.timing.mpc_period)
    for j in range(mpc.horizon):
        np.testing.assert_allclose(
            sol.predicted[j + 1],
            sol.predicted[j] @ A.T + np.outer(sol.cop_reference[j], B),
            atol=1e-12,
        )


@pytest.mark.parametrize("scheme", ["ol", "cl", "rcl"])
@pytest.mark.parametrize(("t", "state"), STATES)
def test_equals_the_condensed_formulation_where_that_is_well_conditioned(
    scenario_data, scheme, t, state
):
    """N·T = 1.6 s: the condensed Hessian's condition number is 8e2 (OL/CL) to 2e7 (RCL), and
    both forms are the same QP in other variables, so their optima must agree."""
    setup = _setup(scenario_data, scheme=scheme)
    mpc = build_mpc(setup)
    data = _input(setup, t, state)
    H, g, C, l, u = condensed_qp(mpc, data)
    assert np.linalg.cond(H) < 1e8
    z = make_backend("daqp", *C.shape[::-1]).solve(H, g, C, l, u).z  # exact active set
    cop, x0 = condensed_solution(mpc, data, z)
    sol = mpc.solve(data)
    np.testing.assert_allclose(sol.cop_reference, cop, atol=1e-7)
    np.testing.assert_allclose(sol.initial_reference, x0, atol=1e-7)


@pytest.mark.parametrize("scheme", ["cl", "rcl"])
def test_conditioning_does_not_grow_with_the_horizon(scenario_data, scheme):
    conds, condensed = [], []
    for horizon in (16, 32, 64, 100):
        setup = _setup(scenario_data, scheme=scheme, timing={"horizon": horizon})
        mpc = build_mpc(setup)
        conds.append(mpc.cost.condition_number())
        condensed.append(np.linalg.cond(condensed_qp(mpc, _input(setup, 0.0, STATES[0][1]))[0]))
    assert max(conds) < 1.05 * min(conds)  # bounded: it converges as N grows
    assert condensed[2] > 1e15  # e^{2ωNT}: the condensed form is numerically singular at N = 64


def test_long_horizon_the_condensed_form_could_not_solve(scenario_data):
    """RCL at T = 0.1 s, N = 64 (6.4 s) over a whole walking run: DAQP cannot even set up the
    condensed QP (its Hessian is numerically indefinite), while every capture-point QP is solved
    with a certified distance to its optimum below 1e-6 m."""
    setup = _setup(scenario_data, scheme="rcl", timing={"horizon": 64})
    from humanoid_rmpc.app.runner import run

    result = run(setup, keep_mpc_inputs=True)
    assert result.completed and not result.log["mpc_relaxed"].any()
    mpc = build_mpc(setup)
    metres = max(mpc.sensitivity().values())
    for data in result.mpc_inputs[::10]:
        problem = mpc.build(data)
        solution = make_backend("daqp", mpc.n, mpc.m).solve(*problem)
        assert distance_bound(*problem, solution) * metres < 1e-6
    H, g, C, l, u = condensed_qp(mpc, result.mpc_inputs[0])
    with pytest.raises(SolverError):
        make_backend("daqp", H.shape[0], C.shape[0]).solve(H, g, C, l, u)


def test_infeasible_terminal_constraint_is_relaxed_or_reported(scenario_data):
    """CL-MPC from a state whose CP runs out of the tightened foot: (29) cannot hold."""
    setup = _setup(scenario_data, "paper_s2_uncertainty", scheme="cl")
    state = [[0.0, 0.0], [0.03, 0.05]]  # ξ_y = 0.044 m, beyond 𝒫 ⊖ KZ = [−0.019, 0.019]
    sol = build_mpc(setup).solve(_input(setup, 0.0, state))
    assert sol.relaxed and sol.terminal_violation > 1e-3
    strict = _setup(scenario_data, "paper_s2_uncertainty", scheme="cl", on_infeasible="fail")
    with pytest.raises(MpcInfeasible, match="infeasible"):
        build_mpc(strict).solve(_input(strict, 0.0, state))
    # Just beyond the margin (ξ_y = 0.0195 m > 0.01912 m), CL is infeasible but RCL is not: it
    # starts its reference up to [1 ω⁻¹]Z = (e^{ωτ} − 1)W ≈ ±0.88 mm away from the measured CP.
    near = [[0.0, 0.0], [0.0195, 0.0]]
    assert build_mpc(setup).solve(_input(setup, 0.0, near)).relaxed
    rcl = _setup(scenario_data, "paper_s2_uncertainty", scheme="rcl")
    sol = build_mpc(rcl).solve(_input(rcl, 0.0, near))
    assert not sol.relaxed
    assert rcl.margins.tube_gauge(np.asarray(near) - sol.initial_reference) <= 1 + 1e-9


@pytest.mark.parametrize("scheme", ["ol", "rcl"])
def test_reused_daqp_workspace_matches_cold_solves_over_a_run(scenario_data, scheme):
    """The loop's DAQP workspace starts each period from the last active set and only updates
    the data that changed; over the QPs of a whole walking run it must equal cold solves."""
    from humanoid_rmpc.app.runner import run

    setup = _setup(scenario_data, scheme=scheme)
    inputs = run(setup, keep_mpc_inputs=True).mpc_inputs
    mpc = build_mpc(setup)
    warm = make_backend("daqp", mpc.n, mpc.m)
    for data in inputs:
        problem = mpc.build(data)
        cold = make_backend("daqp", mpc.n, mpc.m).solve(*problem)
        np.testing.assert_allclose(warm.solve(*problem).z, cold.z, atol=1e-9)
    assert len(inputs) == 120


def test_relaxed_qp_is_the_least_violation_of_the_one_sided_terminal_rows(scenario_data):
    """Two-sided terminal rows with one slack each give the optimum of the one-sided rows with
    one slack each (the condensed relaxation): compared on CL after a push."""
    setup = _setup(scenario_data, "paper_s2_uncertainty", scheme="cl")
    mpc = build_mpc(setup)
    data = _input(setup, 0.0, [[0.0, 0.0], [0.03, 0.05]])
    sol = mpc.solve(data)
    H, g, C, l, u = condensed_qp(mpc, data)
    terminal = slice(len(u) - len(data.terminal_polygon.h), len(u))
    k, n, rho = terminal.stop - terminal.start, H.shape[0], mpc.relax_weight
    Hr = np.block([[H, np.zeros((n, k))], [np.zeros((k, n)), rho * np.eye(k)]])
    gr = np.concatenate([g, rho * np.ones(k)])
    Cr = np.block([[C, np.zeros((len(u), k))], [np.zeros((k, n)), -np.eye(k)]])
    Cr[terminal, n:] = -np.eye(k)
    ur = np.concatenate([u, np.zeros(k)])
    z = make_backend("daqp", n + k, len(ur)).solve(Hr, gr, Cr, np.full(len(ur), -np.inf), ur).z
    cop, _ = condensed_solution(mpc, data, z)
    np.testing.assert_allclose(sol.cop_reference, cop, atol=1e-7)
    assert sol.terminal_violation == pytest.approx(z[n:].max(), rel=1e-7)


def test_scenarios_offer_exactly_the_backends_that_pass_the_paper_scenarios():
    from humanoid_rmpc.control.qp import MPC_SOLVERS
    from humanoid_rmpc.scenario.schema import SOLVERS

    assert SOLVERS == MPC_SOLVERS == ("daqp",)


def test_daqp_never_reports_infeasible_what_a_cold_solve_solves(monkeypatch):
    """From the working set of the QP before, DAQP declared a feasible QP infeasible (measured:
    the footstep QPs of walk_push_stepping at N = 32 on the LIPM, a sustained 80 N lateral push);
    the backend then solves it again from an empty working set. Every infeasibility it reports
    over that run must be one a fresh cold solve of the same data reports too."""
    import daqp

    from humanoid_rmpc.control.qp import QpInfeasible
    from humanoid_rmpc.control.qp_backends import daqp_backend

    reported, rescued = [], []
    solve_within = daqp_backend.Backend.solve_within

    def checked(self, H, g, C, lower, upper):
        before = self.cold_retries
        try:
            result = solve_within(self, H, g, C, lower, upper)
        except QpInfeasible:
            sense = np.zeros(len(lower), dtype=np.intc)
            reported.append(daqp.solve(H, g, C, upper, lower, sense)[2])  # its exit flag
            raise
        rescued.append(self.cold_retries > before)  # infeasible warm, solved from empty
        return result

    monkeypatch.setattr(daqp_backend.Backend, "solve_within", checked)
    overrides = [
        "timing.horizon=32",
        "plant.cop_saturation=true",
        "plan.adapt.enabled=true",
        "disturbance[0].start_s=2.065",
        "disturbance[0].end_s=3.065",
        "disturbance[0].force_n=[0.0, -80.0]",
    ]
    api.simulate(api.load("walk_push_stepping", overrides, plant="lipm", duration=4.0))
    assert reported and set(reported) == {-1}  # each reported infeasible QP is infeasible cold
    assert any(rescued)  # and the run had QPs the warm workspace alone declared infeasible


@pytest.mark.parametrize("feasible", [True, False])
def test_daqp_cycling_is_reported_infeasible_only_where_an_lp_finds_no_point(monkeypatch, feasible):
    """DAQP can cycle on an infeasible QP instead of declaring it (measured: a fixed-footstep QP
    1 mm from feasible after a 200 N push, from any working set). A solve that still cycles
    after the cold retry is reported infeasible when the feasibility LP of its constraints has
    no solution, and as a solver failure when it has one."""
    import daqp

    from humanoid_rmpc.control.qp import QpInfeasible
    from humanoid_rmpc.control.qp_backends import daqp_backend
    from humanoid_rmpc.errors import SolverError

    workspace = daqp.Model

    class Cycling:  # a DAQP workspace whose every solve ends cycling
        def __init__(self):
            self.model = workspace()

        def setup(self, *args):
            return self.model.setup(*args)

        def update(self, **kwargs):
            return self.model.update(**kwargs)

        def solve(self):
            x, fval, _, info = self.model.solve()
            return x, fval, -2, info

    monkeypatch.setattr(daqp, "Model", Cycling)
    backend = daqp_backend.Backend(2, 2)
    H, g = np.eye(2), np.zeros(2)
    C = np.array([[1.0, 0.0], [1.0, 1.0]])
    inf = daqp_backend.INF
    if feasible:  # x₀ ≥ 1, x₀ + x₁ ≤ 0: x = (1, −1)
        lower, upper = np.array([1.0, -inf]), np.array([inf, 0.0])
    else:  # x₀ ≥ 1, x₀ ≤ 0
        C[1] = [1.0, 0.0]
        lower, upper = np.array([1.0, -inf]), np.array([inf, 0.0])
    for _ in range(2):  # the first solve sets up, the second is warm (cold retry, then the LP)
        with pytest.raises(SolverError if feasible else QpInfeasible):
            backend.solve_within(H, g, C, lower, upper)
    assert backend.cold_retries == 1


def test_a_held_double_support_after_a_200_n_push_runs_to_its_end():
    """walk_push_stepping on the LIPM (CoP saturating on 𝒫), 200 N for 0.2 s at 225° from
    t = 4.045 s, a run of the push campaign: a period's fixed-footstep QP on the held plan is
    1 mm from feasible and DAQP cycles on it from any working set. Reported infeasible, the
    period goes on to the footstep QPs and the relaxation instead of stopping the run."""
    force = [round(float(200.0 * np.cos(np.radians(225.0))), 6)] * 2
    overrides = [
        "plant.cop_saturation=true",
        "plan.adapt.enabled=true",
        "disturbance[0].start_s=4.045",
        "disturbance[0].end_s=4.245",
        f"disturbance[0].force_n={force}",
    ]
    run = api.simulate(api.load("walk_push_stepping", overrides, plant="lipm", duration=7.3))
    assert "MPC failed" not in run.summary["stop_reason"], run.summary["stop_reason"]
    assert run.summary["stop_reason"] == "completed" or run.summary["fell"]
