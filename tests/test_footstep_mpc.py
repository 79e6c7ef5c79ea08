"""The MPC QP with footstep variables: KKT optimality, the CoP constraint in each sole's frame,
reachability, the terminal constraint on the moving last footstep, and the fixed-footstep QP
recovered exactly when every footstep is frozen."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import lipm_walk_data

from humanoid_rmpc.app.controller import build_setup
from humanoid_rmpc.app.stepping import FootstepAdapter
from humanoid_rmpc.control.footstep_mpc import FootstepInput
from humanoid_rmpc.control.qp import QpInfeasible, distance_bound, kkt_residuals
from humanoid_rmpc.plan.footsteps import FootPose, sole_polygon
from humanoid_rmpc.plan.reach import Reach
from humanoid_rmpc.scenario.schema import parse_scenario
from humanoid_rmpc.theory.lipm import lipm_matrices
from humanoid_rmpc.theory.sets import Polytope


def _setup(scenario_data, scheme="rcl", **adapt):
    return build_setup(parse_scenario(lipm_walk_data(scenario_data, scheme, **adapt)))


def _anchor(horizon, step, footsteps):
    """Σ λ_i f_i of a step with the solved footsteps (fixed soles where they are)."""
    where = {i: f for i, f in zip(horizon.variables, footsteps, strict=True)}
    points = [where.get(i, horizon.placements[i].position) for i in step.placements]
    return sum(w * p for w, p in zip(step.weights, points, strict=True))


# Pushed states: period k of the walk, velocity change [m/s] (x, y).
PUSHED = [
    (21, [0.3, 0.0]),  # right swing in flight, pushed forward: the forward reach binds
    (19, [0.2, -0.15]),  # double support before the second step, pushed forward and right
    (28, [0.2, 0.2]),  # double support, pushed forward and left
    (35, [-0.2, 0.1]),  # left swing, pushed back and left: two footsteps in the horizon
    (12, [0.0, 0.2]),  # left swing, pushed left beyond the lateral reach: relaxed
]


@pytest.mark.parametrize("scheme", ["ol", "cl", "rcl"])
def test_every_footstep_frozen_gives_the_fixed_footstep_qp(scenario_data, lipm_walk_inputs, scheme):
    """With a freeze longer than the horizon no footstep is a variable: the footstep QP is then
    the fixed-footstep QP (same cost, same constraints: the hull in double support), and the
    two must agree to roundoff over a closed-loop run's periods."""
    adapter = FootstepAdapter(_setup(scenario_data, scheme, freeze_s=2.0))
    for k, data in enumerate(lipm_walk_inputs[:80]):
        hz = adapter.builder.build(adapter.plan, 0.1 * k)
        assert not hz.variables
        step = adapter.stepper.solve(FootstepInput(data.state, data.reference_state, hz))
        fixed = adapter.fixed.solve(data)
        np.testing.assert_allclose(step.cop_reference, fixed.cop_reference, atol=1e-10)
        np.testing.assert_allclose(step.initial_reference, fixed.initial_reference, atol=1e-10)


@pytest.mark.parametrize("scheme", ["ol", "cl", "rcl"])
@pytest.mark.parametrize(("k", "push"), PUSHED)
def test_footstep_qp_is_kkt_optimal_with_the_cop_in_each_sole(
    scenario_data, lipm_walk_inputs, scheme, k, push
):
    setup = _setup(scenario_data, scheme)
    adapter = FootstepAdapter(setup)
    plan, margins = adapter.plan, setup.margins
    state = lipm_walk_inputs[k].state + np.column_stack([np.zeros(2), push])
    hz = adapter.builder.build(plan, 0.1 * k)
    assert hz.variables
    data = FootstepInput(state, state, hz)
    sol = adapter.stepper.solve(data)
    problem, st, _ = adapter.stepper.build(data)
    if sol.relaxed:  # (29) cannot hold from this state: the least-violation QP was solved
        problem = adapter.stepper.relaxed_problem(problem, st)
    result = adapter.stepper._backend(*problem[2].shape[::-1]).solve(*problem)
    res = kkt_residuals(*problem, result)
    scale = max(1.0, np.abs(problem[1]).max(), np.abs(result.multipliers).max())
    assert max(res.values()) < 1e-10 * scale, res  # relative to the gradient and multipliers
    if not sol.relaxed:  # certified distance to the optimum (whitened)
        assert distance_bound(*problem, result) < 1e-7
    assert sol.relaxed == (k == 12)  # the last state needs a step beyond the reach
    f = sol.footsteps
    reach = Reach(setup.scenario.plan.adapt.reach_forward, setup.scenario.plan.adapt.reach_width)
    where = {i: x for i, x in zip(hz.variables, f, strict=True)}
    for i in hz.variables:  # reachability from the sole each footstep steps from
        p = hz.placements[i]
        stance = hz.placements[p.stance]
        assert reach.contains(where.get(p.stance, stance.position), stance.yaw, p.side, where[i])
    length, width = setup.scenario.robot.foot_length, setup.scenario.robot.foot_width
    for j, step in enumerate(hz.steps):  # (19) in the world, with the solved footsteps
        cop = sol.cop_reference[j]
        if len(step.placements) == 1:  # the tightened sole at the solved position and yaw
            i = step.placements[0]
            pose = hz.placements[i]
            centre = where.get(i, pose.position)
            sole = margins.tighten(sole_polygon(FootPose(*centre, pose.yaw), length, width))
            assert np.all(sole.H @ cop <= sole.h + 1e-7), (j, cop, centre)
        else:  # inside the tightened hull of the two soles (the window is a subset of it)
            soles = [
                sole_polygon(
                    FootPose(*where.get(i, hz.placements[i].position), hz.placements[i].yaw),
                    length,
                    width,
                ).vertices()
                for i in step.placements
            ]
            hull = margins.tighten(Polytope.from_vertices(np.vstack(soles)))
            assert np.all(hull.H @ cop <= hull.h + 1e-7), (j, cop)
        if step.relative:
            window = step.polygon.translate(_anchor(hz, step, f))
            assert np.all(window.H @ cop <= window.h + 1e-7)
    xi = sol.predicted[-1, :, 0] + sol.predicted[-1, :, 1] / setup.omega  # (29)
    last = hz.steps[-1]
    terminal = last.polygon.translate(_anchor(hz, last, f)) if last.relative else last.polygon
    assert np.all(terminal.H @ xi <= terminal.h + 1e-7 + sol.terminal_violation)
    if scheme == "rcl":  # (30); the relaxed QP's scale is its penalty's multipliers (~2e6
        # here), and the KKT check above holds to 1e-10 of it: (30) to 1e-7, like the polygons
        tol = 1e-7 if sol.relaxed else 1e-9
        assert margins.tube_gauge(state - sol.initial_reference) <= 1 + tol
    A, B = lipm_matrices(setup.omega, setup.scenario.timing.mpc_period)
    for j in range(len(hz.steps)):  # (9)
        np.testing.assert_allclose(
            sol.predicted[j + 1],
            sol.predicted[j] @ A.T + np.outer(sol.cop_reference[j], B),
            atol=1e-12,
        )


def test_reachability_binds_with_its_multiplier(scenario_data, lipm_walk_inputs):
    """Pushed ever harder forward while the right foot swings: the footstep moves forward until
    the edge of its reach (0.20 m ahead of the left sole), and the reach row carries a positive
    multiplier exactly when the footstep is on that edge (the QP would step farther); the QP
    becomes infeasible only once the step is on the edge."""
    # a reach of 0.2 m (not the file's 0.3): its edge binds before the push is more than the
    # tightened soles of the steps after it can absorb (the QP is infeasible then)
    setup = _setup(scenario_data, "rcl", reach_forward_m=[-0.2, 0.2])
    adapter = FootstepAdapter(setup)
    k, edge = 21, setup.scenario.plan.adapt.reach_forward[1]
    steps, bound = [], []
    for push in np.linspace(0.0, 0.31, 8):
        state = lipm_walk_inputs[k].state + np.array([[0.0, push], [0.0, 0.0]])
        hz = adapter.builder.build(adapter.plan, 0.1 * k)
        data = FootstepInput(state, state, hz)
        problem, st, _ = adapter.stepper.build(data)
        try:
            result = adapter.stepper._backend(*problem[2].shape[::-1]).solve(*problem)
        except QpInfeasible:
            # a push no reachable footstep absorbs: only after the step has reached its edge
            assert steps and np.isclose(steps[-1], edge, atol=1e-9), (push, steps)
            break
        (i,) = hz.variables
        p = hz.placements[i]
        normals, lo, hi = p.reach
        z = st.Rinv @ result.z[: st.n_y], st.Rinv @ result.z[st.n_y :]  # y_x, y_y
        f = np.array([z[0][-1], z[1][-1]])
        forward = (normals @ (f - hz.placements[p.stance].position))[0]
        steps.append(forward)
        reach_rows = slice(len(st.lo) - 2, len(st.lo))
        bound.append(result.multipliers[reach_rows][0])
    steps, bound = np.array(steps), np.array(bound)
    assert np.all(np.diff(steps) > -1e-9)  # a harder push, a longer step
    at_edge = np.isclose(steps, edge, atol=1e-9)
    assert at_edge.any() and not at_edge.all()
    assert np.all((bound > 1e-9) == at_edge)
    assert np.all(steps <= edge + 1e-9)


def test_double_support_window_is_inside_the_hull_of_the_two_soles(scenario_data):
    """(1−λ)𝒫_a + λ𝒫_b ⊖ 𝒩 ⊖ KZ, placed at (1−λ)f_a + λf_b, lies in the tightened hull of the
    two soles for any placement of them (here: random ones, with different yaws)."""
    setup = _setup(scenario_data, "rcl")
    adapter = FootstepAdapter(setup)
    rng = np.random.default_rng(3)
    length, width = setup.scenario.robot.foot_length, setup.scenario.robot.foot_width
    for _ in range(20):
        yaws = tuple(rng.uniform(-0.4, 0.4, 2))
        lam = float(rng.uniform(0, 1))
        fa, fb = rng.uniform(-0.3, 0.3, 2), rng.uniform(-0.3, 0.3, 2)
        shape = adapter.builder.relative_shape(yaws, (1 - lam, lam))
        window = shape.translate((1 - lam) * fa + lam * fb)
        soles = [
            sole_polygon(FootPose(*f, y), length, width).vertices()
            for f, y in ((fa, yaws[0]), (fb, yaws[1]))
        ]
        hull = setup.margins.tighten(Polytope.from_vertices(np.vstack(soles)))
        assert hull.contains_set(window, tol=1e-9)
