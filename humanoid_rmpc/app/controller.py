"""Everything a run needs, built once from a validated scenario: ω, margins, plan, MPC, tracking.

Building is where the theory meets the scenario: the robot's constants come from its model,
and a W (or 𝒩) so large that 𝒫 ⊖ 𝒩 ⊖ KZ is empty for one of the plan's support polygons is
reported here as a :class:`ScenarioError` naming the uncertainty field — before anything is
simulated or written.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from humanoid_rmpc.app.divergence import ReachableSupport
from humanoid_rmpc.app.feasibility import empty_margin_error
from humanoid_rmpc.app.robot_params import resolve_robot
from humanoid_rmpc.control.force_prediction import ForcePrediction
from humanoid_rmpc.control.mpc import MpcFormulation, MpcWeights, RobustMpc
from humanoid_rmpc.control.mpc_constraints import COMMON_ROWS, PAIR_TOL, two_sided_rows
from humanoid_rmpc.errors import EmptySetError, ScenarioError
from humanoid_rmpc.plan.footsteps import FootstepPlan
from humanoid_rmpc.plan.reach import Reach, unreachable_step
from humanoid_rmpc.scenario.schema import PlanParams, Scenario
from humanoid_rmpc.theory.lipm import natural_frequency
from humanoid_rmpc.theory.margins import (
    RobustMargins,
    max_push,
    push_disc,
    robust_margins,
    uncertainty_box,
)
from humanoid_rmpc.theory.polygon_stack import PolygonStack
from humanoid_rmpc.theory.sets import Polytope

# [m] a margin_boundary p_d lies on the boundary of 𝒫 ⊖ 𝒩 ⊖ KZ up to rounding
INITIAL_TOLERANCE = 1e-9


@dataclass(frozen=True)
class ControllerSetup:
    scenario: Scenario
    omega: float  # [1/s]
    margins: RobustMargins
    plan: FootstepPlan
    tightened: tuple[Polytope, ...]  # 𝒫 ⊖ 𝒩 ⊖ KZ per plan phase
    push_limit: float  # [N] f_max of (26)-(27) for the smallest support polygon
    formulation: MpcFormulation | None = None  # the MPC's run-independent part (build_mpc)

    @cached_property
    def reachable_support(self) -> ReachableSupport:
        """Per plan phase i, the hull of the support polygons of phases i, i+1, … (the LIPM's
        divergence criterion, ``app.divergence``): built on first use, once per setup."""
        return ReachableSupport(self.plan.polygons())

    @cached_property
    def support_stack(self) -> PolygonStack:
        """The plan's support polygons (phase i: ``support_stack.polygons[i]``) stacked, for the
        CoP margins and the LIPM's fall check over a whole run at once: once per setup."""
        return PolygonStack(self.plan.polygons())


def uncertainty_sets(scenario: Scenario, omega: float) -> tuple[Polytope, Polytope]:
    """W and 𝒩 of the scenario as 2-D sets [m]."""
    u = scenario.uncertainty
    if u.push_max is not None:
        W = push_disc(u.push_max, scenario.robot.mass, omega)
    else:
        W = uncertainty_box(u.w_x, u.w_y)
    N = uncertainty_box(u.model_error_x, u.model_error_y)
    return W, N


def setup_key(scenario: Scenario) -> tuple:
    """The parts of a scenario that :func:`build_setup` reads (the plant's kind decides whether
    the robot's constants come from its model): two scenarios with the same key have the same
    setup but for its ``scenario``. Keep it in step with :func:`build_setup`."""
    s = scenario
    return (s.robot, s.timing, s.mpc, s.uncertainty, s.plan, s.plant.kind)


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
    T = scenario.timing.mpc_period
    plan = FootstepPlan(scenario.plan, robot.foot_length, robot.foot_width, T)
    tightened = []
    for i, polygon in enumerate(plan.polygons()):
        try:
            tightened.append(margins.tighten(polygon))
        except EmptySetError:
            limit = max_push(polygon, robot.mass, omega, scenario.timing.tau)
            raise empty_margin_error(scenario, omega, polygon, i, limit) from None
    if any(o.margin_boundary is not None for o in scenario.plan.desired):
        plan = FootstepPlan(
            resolve_desired(scenario.plan, plan, tightened), robot.foot_length, robot.foot_width, T
        )
    _check_initial_desired(scenario, plan, tightened[0])
    if scenario.plan.adapt.enabled:
        _check_reach(scenario, plan)
    push_limit = min(max_push(p, robot.mass, omega, scenario.timing.tau) for p in plan.polygons())
    setup = ControllerSetup(scenario, omega, margins, plan, tuple(tightened), push_limit)
    return replace(setup, formulation=mpc_formulation(setup))


def _check_initial_desired(scenario: Scenario, plan: FootstepPlan, tightened: Polytope) -> None:
    """p_d at t = 0 must lie in 𝒫 ⊖ 𝒩 ⊖ KZ of the first phase: the LIPM starts at rest above it,
    and from outside that set (19) and (29) cannot both hold from the first period on."""
    desired = plan.desired_cop(0.0)
    outside = -float(tightened.signed_distance(desired))
    if outside > INITIAL_TOLERANCE:
        first = [i for i, o in enumerate(scenario.plan.desired) if o.start == 0.0]
        field = "plan.desired"  # no override at t = 0: the first support's centre
        if first:
            key = "cop_m" if scenario.plan.desired[first[-1]].cop is not None else "margin_boundary"
            field = f"plan.desired[{first[-1]}].{key}"
        raise ScenarioError(
            field,
            [round(float(v), 6) for v in desired],
            f"the desired CoP at t = 0 must lie in 𝒫 ⊖ 𝒩 ⊖ KZ of the first phase "
            f"({outside * 1e3:.1f} mm outside)",
        )


def _check_reach(scenario: Scenario, plan: FootstepPlan) -> None:
    """With footstep adaptation every planned step must be reachable (the footstep QP holds
    the steps it moves to the same reach), and so must the standing stance (an inserted step
    starts from it)."""
    adapt = scenario.plan.adapt
    reach = Reach(adapt.reach_forward, adapt.reach_width)
    out = unreachable_step(plan, reach)
    if out is not None:
        i, what, offset, bound = out
        key = "reach_forward_m" if what == "forward" else "reach_width_m"
        raise ScenarioError(
            f"plan.adapt.{key}",
            list(getattr(adapt, key[:-2])),
            f"a reach that holds every planned step (phase {i} lands {offset:.3f} m "
            f"{what}, beyond {bound:.3f} m)",
        )
    last = plan.phases[-1]
    if last.support == "both":
        left, right = last.feet["left"], last.feet["right"]
        normals, lo, hi = reach.rows(right.yaw, "left")
        offset = normals @ (left.xy - right.xy)
        if np.any(offset < lo - 1e-9) or np.any(offset > hi + 1e-9):
            raise ScenarioError(
                "plan.adapt.reach_width_m",
                list(adapt.reach_width),
                f"a reach that holds the final stance ({offset[0]:.3f} m forward, "
                f"{offset[1]:.3f} m wide)",
            )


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


def mpc_formulation(setup: ControllerSetup, min_rows: int = 0) -> MpcFormulation:
    """The scheme's horizon maps, cost factor and every plan polygon's rows, built once (with
    at least ``min_rows`` rows per step, for polygons the plan does not have yet)."""
    s = setup.scenario
    normals = [two_sided_rows(p)[0] for p in setup.tightened]
    rows = max(len(n) for n in normals)  # (19)'s rows per step
    common = _common_normals(normals)
    if common is not None:
        rows = max(rows, len(common))
    rows = max(rows, min_rows)
    formulation = MpcFormulation(
        scheme=s.mpc.scheme,
        margins=setup.margins,
        period=s.timing.mpc_period,
        horizon=s.timing.horizon,
        weights=MpcWeights(s.mpc.cop_weight, s.mpc.com_weight, s.mpc.com_velocity_weight),
        max_rows=rows,
        relax_weight=s.mpc.relax_weight,
    )
    if common is not None:  # one shape for the whole plan: C never changes during a run
        formulation.constraints.use_common_rows(common)
    formulation.constraints.register(setup.tightened)
    return formulation


def _common_normals(normals: list[np.ndarray]) -> np.ndarray | None:
    """The distinct rows of the plan's polygons' two-sided normals (``two_sided_rows``), sorted
    as it sorts them, when there are at most COMMON_ROWS of them (a walk of one heading), else
    None."""
    found: list[np.ndarray] = []
    for rows in normals:
        for n in rows:
            if not any(np.abs(n - m).max() < PAIR_TOL for m in found):
                found.append(n)
    if len(found) > COMMON_ROWS:
        return None
    found.sort(key=lambda n: np.arctan2(n[1], n[0]))
    return np.array(found).reshape(-1, 2)


def build_mpc(setup: ControllerSetup) -> RobustMpc:
    """A new MPC (fresh solver state) on the setup's formulation."""
    s = setup.scenario
    f = setup.formulation or mpc_formulation(setup)
    return RobustMpc(
        scheme=f.scheme,
        margins=f.margins,
        period=f.period,
        horizon=f.horizon,
        weights=f.weights,
        max_rows=f.max_rows,
        solver=s.mpc.solver,
        on_infeasible=s.mpc.on_infeasible,
        relax_weight=f.relax_weight,
        formulation=f,
    )


def force_prediction(setup: ControllerSetup) -> ForcePrediction | None:
    """What the run's MPC predicts of the plant's force estimate (``[mpc] force_prediction``):
    its part beyond W, or nothing (None)."""
    s = setup.scenario
    if s.mpc.force_prediction == "none":
        return None
    return ForcePrediction(
        setup.margins.W,
        s.robot.mass,
        setup.omega,
        s.timing.horizon,
        after=s.mpc.force_prediction_after_s,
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
