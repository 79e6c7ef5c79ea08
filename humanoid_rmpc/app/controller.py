"""Everything a run needs, built once from a validated scenario: ω, margins, plan, MPC, tracking.

Building is where the theory meets the scenario: the robot's constants come from its model,
and a W (or 𝒩) so large that 𝒫 ⊖ 𝒩 ⊖ KZ is empty for one of the plan's support polygons is
reported here as a :class:`ScenarioError` naming the uncertainty field — before anything is
simulated or written.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from humanoid_rmpc.app.robot_params import resolve_robot
from humanoid_rmpc.control.mpc import MpcWeights, RobustMpc
from humanoid_rmpc.errors import EmptySetError, ScenarioError
from humanoid_rmpc.plan.footsteps import FootstepPlan
from humanoid_rmpc.scenario.schema import PlanParams, Scenario
from humanoid_rmpc.theory.lipm import natural_frequency
from humanoid_rmpc.theory.margins import (
    RobustMargins,
    max_push,
    push_disc,
    robust_margins,
    uncertainty_box,
)
from humanoid_rmpc.theory.sets import Polytope


@dataclass(frozen=True)
class ControllerSetup:
    scenario: Scenario
    omega: float  # [1/s]
    margins: RobustMargins
    plan: FootstepPlan
    tightened: tuple[Polytope, ...]  # 𝒫 ⊖ 𝒩 ⊖ KZ per plan phase
    push_limit: float  # [N] f_max of (26)-(27) for the smallest support polygon


def uncertainty_sets(scenario: Scenario, omega: float) -> tuple[Polytope, Polytope]:
    """W and 𝒩 of the scenario as 2-D sets [m]."""
    u = scenario.uncertainty
    if u.push_max is not None:
        W = push_disc(u.push_max, scenario.robot.mass, omega)
    else:
        W = uncertainty_box(u.w_x, u.w_y)
    N = uncertainty_box(u.model_error_x, u.model_error_y)
    return W, N


def build_setup(scenario: Scenario) -> ControllerSetup:
    """Everything a run of ``scenario`` needs; its robot constants are completed from (and
    checked against) the named robot's model first (:mod:`humanoid_rmpc.app.robot_params`)."""
    scenario = resolve_robot(scenario)
    robot = scenario.robot
    omega = natural_frequency(robot.com_height, robot.gravity)
    W, N = uncertainty_sets(scenario, omega)
    margins = robust_margins(
        omega, scenario.timing.tau, W, N, scenario.uncertainty.model_error_in_tube
    )
    plan = FootstepPlan(scenario.plan, robot.foot_length, robot.foot_width)
    tightened = []
    for i, polygon in enumerate(plan.polygons()):
        try:
            tightened.append(margins.tighten(polygon))
        except EmptySetError:
            u = scenario.uncertainty
            field, value = (
                ("uncertainty.push_max_n", u.push_max)
                if u.push_max is not None
                else ("uncertainty.w_y_m", [list(u.w_x), list(u.w_y)])
            )
            limit = max_push(polygon, robot.mass, omega, scenario.timing.tau)
            raise ScenarioError(
                field,
                value,
                f"W too large: 𝒫 ⊖ 𝒩 ⊖ KZ (19) is empty for the support polygon of plan phase "
                f"{i}; W must fit in W_max = −e^(−ωτ)𝒫 (26), i.e. pushes up to {limit:.1f} N",
            ) from None
    if any(o.margin_boundary is not None for o in scenario.plan.desired):
        plan = FootstepPlan(
            resolve_desired(scenario.plan, plan, tightened), robot.foot_length, robot.foot_width
        )
    push_limit = min(max_push(p, robot.mass, omega, scenario.timing.tau) for p in plan.polygons())
    return ControllerSetup(scenario, omega, margins, plan, tuple(tightened), push_limit)


def resolve_desired(
    params: PlanParams, plan: FootstepPlan, tightened: list[Polytope]
) -> PlanParams:
    """Replace each ``margin_boundary`` override by the point where the ray from the support
    centre along that direction leaves 𝒫 ⊖ 𝒩 ⊖ KZ (the paper's "boundary of the control safety
    margin", which Section VI rounds to 0.019 m)."""
    resolved = []
    for o in params.desired:
        if o.margin_boundary is None:
            resolved.append(o)
            continue
        i = plan.phase_index(o.start)
        centre = plan.phases[i].centre
        d = np.asarray(o.margin_boundary, dtype=float)
        d = d / np.linalg.norm(d)
        P = tightened[i]
        rates = P.H @ d
        slack = P.h - P.H @ centre
        reach = min(s / r for s, r in zip(slack, rates, strict=True) if r > 1e-12)
        resolved.append(replace(o, cop=tuple(centre + reach * d), margin_boundary=None))
    return replace(params, desired=tuple(resolved))


def build_mpc(setup: ControllerSetup) -> RobustMpc:
    s = setup.scenario
    rows = max(p.H.shape[0] for p in setup.tightened)
    return RobustMpc(
        scheme=s.mpc.scheme,
        margins=setup.margins,
        period=s.timing.mpc_period,
        horizon=s.timing.horizon,
        weights=MpcWeights(s.mpc.cop_weight, s.mpc.com_weight, s.mpc.com_velocity_weight),
        max_rows=rows,
        solver=s.mpc.solver,
        on_infeasible=s.mpc.on_infeasible,
        relax_weight=s.mpc.relax_weight,
    )


def horizon_polygons(setup: ControllerSetup, t: float) -> tuple[list[Polytope], Polytope]:
    """Tightened polygons of the N MPC steps from time t [s], and the terminal one."""
    T, N = setup.scenario.timing.mpc_period, setup.scenario.timing.horizon
    phases = setup.plan.phase_indices(t + T * np.arange(N))
    polygons = [setup.tightened[i] for i in phases]
    return polygons, polygons[-1]


def horizon_desired(setup: ControllerSetup, t: float) -> tuple[np.ndarray, np.ndarray]:
    """p_d for steps 0..N−1 and c_d (= the desired CP, at rest) for states 1..N [m]."""
    T, N = setup.scenario.timing.mpc_period, setup.scenario.timing.horizon
    desired = setup.plan.desired_cops(t + T * np.arange(N + 1))
    return desired[:N], desired[1:]
