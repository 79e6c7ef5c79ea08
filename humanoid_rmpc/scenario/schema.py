"""The scenario file (TOML): every parameter of a run, with types, units and defaults in one place.

A scenario names the robot (``robot.model``) and its LIPM constants (Table I; by default the
model's), the rates, the MPC scheme and weights of (28), the uncertainty sets W and 𝒩, the
footstep plan, the disturbance schedule and the plant.
Units are part of the key names (``_s``, ``_m``, ``_kg``, ``_n``). See ``scenarios/*.toml``.
"""

from __future__ import annotations

import tomllib
from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from humanoid_rmpc.errors import ScenarioError
from humanoid_rmpc.robots import DEFAULT_ROBOT, ROBOT_NAMES
from humanoid_rmpc.scenario.fields import Table, check_multiple
from humanoid_rmpc.scenario.overrides import Path as OverridePath
from humanoid_rmpc.scenario.overrides import apply_overrides
from humanoid_rmpc.scenario.walk import WalkParams, walk_phases

SCHEMES = ("ol", "cl", "rcl")
PLANTS = ("lipm", "humanoid")
SOLVERS = ("daqp", "proxsuite")
SUPPORTS = ("left", "right", "both")
DISTURBANCE_KINDS = ("constant", "random_T", "random_tau")


@dataclass(frozen=True)
class RobotParams:
    """The robot and its LIPM constants. ``None``: taken from the model of ``model`` when the
    run is set up (``app.robot_params``); a value given must agree with the model. For the
    default hrp2_like the model's values are Table I's: m = 58 kg, c^z = 0.8 m, 𝒫 = [−0.07, 0.07]
    (a 0.24 × 0.14 m sole)."""

    model: str = DEFAULT_ROBOT  # a robot of humanoid_rmpc.robots
    mass: float | None = None  # [kg] m
    com_height: float | None = None  # [m] c^z: the CoM above the soles at the stand keyframe
    gravity: float = 9.81  # [m/s^2] g, Table I
    foot_length: float | None = None  # [m] sole size along the foot's x axis
    foot_width: float | None = None  # [m] sole size along the foot's y axis


@dataclass(frozen=True)
class Timing:
    sim_dt: float = 0.001  # [s] physics step (humanoid plant)
    tau: float = 0.005  # [s] τ, tracking period, Table I
    mpc_period: float = 0.1  # [s] T, MPC period, Table I
    horizon: int = 16  # N, Table I

    @property
    def ticks_per_mpc(self) -> int:
        return round(self.mpc_period / self.tau)

    @property
    def steps_per_tick(self) -> int:
        return round(self.tau / self.sim_dt)


@dataclass(frozen=True)
class MpcParams:
    scheme: str = "rcl"  # "ol" | "cl" | "rcl" (Section V)
    cop_weight: float = 1.0  # α1 of (28) [1/m^2]
    com_weight: float = 0.0  # α2 of (28) [1/m^2]
    com_velocity_weight: float = 0.01  # α3 of (28) [s^2/m^2]
    on_infeasible: str = "relax"  # "relax": least-violation terminal constraint | "fail"
    relax_weight: float = 1e4  # weight of the terminal-constraint violation when relaxed
    solver: str = "daqp"  # QP backend


@dataclass(frozen=True)
class Uncertainty:
    w_x: tuple[float, float] = (0.0, 0.0)  # [m] W on x, CoP-equivalent (v = −f/(mω²))
    w_y: tuple[float, float] = (-0.05, 0.05)  # [m] W on y, Table I
    push_max: float | None = None  # [N] if set, W is the disc |f| ≤ push_max (outer polygon)
    model_error_x: tuple[float, float] = (0.0, 0.0)  # [m] 𝒩 on x (−n ∈ 𝒩, eq. 6)
    model_error_y: tuple[float, float] = (0.0, 0.0)  # [m] 𝒩 on y
    model_error_in_tube: bool = True  # n is not compensated: the tube Z is built from W ⊕ 𝒩


@dataclass(frozen=True)
class Phase:
    duration: float  # [s], a multiple of T
    support: str  # "left" | "right" | "both"
    land: tuple[float, float, float] | None = None  # swing foot target (x [m], y [m], yaw [rad])


@dataclass(frozen=True)
class DesiredOverride:
    start: float  # [s]
    cop: tuple[float, float] | None = None  # p_d = ξ_d from this time on [m]
    # or: p_d = ξ_d on the boundary of 𝒫 ⊖ 𝒩 ⊖ KZ, along this direction from the support centre
    margin_boundary: tuple[float, float] | None = None


@dataclass(frozen=True)
class PlanParams:
    left_foot: tuple[float, float, float] = (0.0, 0.1, 0.0)  # initial sole centre x, y [m], yaw
    right_foot: tuple[float, float, float] = (0.0, -0.1, 0.0)
    swing_height: float = 0.05  # [m]
    # [s] force-transfer ramp of a stance foot's load bound before lift-off / after touch-down.
    # 0 by default: a ramp caps a foot's share of the load regardless of the commanded CoP, so
    # the whole-body QP cannot realise a CoP the MPC placed in double support during the ramp.
    load_ramp: float = 0.0
    phases: tuple[Phase, ...] = (Phase(duration=1.0, support="both"),)
    desired: tuple[DesiredOverride, ...] = ()


@dataclass(frozen=True)
class DisturbancePhase:
    start: float  # [s]
    end: float  # [s]
    kind: str  # "constant" | "random_T" | "random_tau"
    force: tuple[float, float] | None = None  # [N] for "constant" (or given as v, below)
    v: tuple[float, float] | None = None  # [m] for "constant": CoP-equivalent v, f = −mω²v (27)
    scale: float = 1.0  # random draws are uniform in scale·W
    seed: int = 0


@dataclass(frozen=True)
class PlantParams:
    kind: str = "lipm"  # "lipm" | "humanoid"
    divergence: float = 0.5  # [m] LIPM: CP this far outside 𝒫 counts as a fall
    friction: float = 0.7  # humanoid: μ of the whole-body QP's friction cones [-]
    # [m] humanoid: base below this height is a fall; None: the robot description's
    fall_base_height: float | None = None
    settle: float = 0.5  # [s] humanoid: stand under the whole-body QP before the clock starts
    model_error: bool = False  # LIPM: realise a CoP error drawn uniformly in 𝒩 every τ
    seed: int = 0  # LIPM: seed of those draws


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    duration: float  # [s]
    robot: RobotParams
    timing: Timing
    mpc: MpcParams
    uncertainty: Uncertainty
    plan: PlanParams
    disturbances: tuple[DisturbancePhase, ...]
    plant: PlantParams
    source: Path | None = None

    def with_overrides(self, scheme: str | None = None, plant: str | None = None) -> Scenario:
        """The CLI's --scheme / --plant, validated like the file's values."""
        out = self
        if scheme is not None:
            if scheme not in SCHEMES:
                raise ScenarioError("--scheme", scheme, f"expected one of {', '.join(SCHEMES)}")
            out = replace(out, mpc=replace(out.mpc, scheme=scheme))
        if plant is not None:
            if plant not in PLANTS:
                raise ScenarioError("--plant", plant, f"expected one of {', '.join(PLANTS)}")
            out = replace(out, plant=replace(out.plant, kind=plant))
        return out


def _optional_number(t: Table, key: str, unit: str) -> float | None:
    return t.number(key, unit=unit, positive=True) if t.has(key) else None


def _robot(t: Table) -> RobotParams:
    d = RobotParams()
    out = RobotParams(
        model=t.choice("model", ROBOT_NAMES, d.model),
        mass=_optional_number(t, "mass_kg", "kg"),
        com_height=_optional_number(t, "com_height_m", "m"),
        gravity=t.number("gravity_m_s2", d.gravity, unit="m/s^2", positive=True),
        foot_length=_optional_number(t, "foot_length_m", "m"),
        foot_width=_optional_number(t, "foot_width_m", "m"),
    )
    t.finish()
    return out


def _timing(t: Table) -> Timing:
    d = Timing()
    out = Timing(
        sim_dt=t.number("sim_dt_s", d.sim_dt, unit="s", positive=True),
        tau=t.number("tau_s", d.tau, unit="s", positive=True),
        mpc_period=t.number("mpc_period_s", d.mpc_period, unit="s", positive=True),
        horizon=t.integer("horizon", d.horizon, minimum=1),
    )
    t.finish()
    check_multiple(t.name("tau_s"), out.tau, out.sim_dt, "timing.sim_dt_s")
    check_multiple(t.name("mpc_period_s"), out.mpc_period, out.tau, "timing.tau_s")
    return out


def _mpc(t: Table) -> MpcParams:
    d = MpcParams()
    out = MpcParams(
        scheme=t.choice("scheme", SCHEMES, d.scheme),
        cop_weight=t.number("cop_weight", d.cop_weight, nonnegative=True),
        com_weight=t.number("com_weight", d.com_weight, nonnegative=True),
        com_velocity_weight=t.number(
            "com_velocity_weight", d.com_velocity_weight, nonnegative=True
        ),
        on_infeasible=t.choice("on_infeasible", ("relax", "fail"), d.on_infeasible),
        relax_weight=t.number("relax_weight", d.relax_weight, positive=True),
        solver=t.choice("solver", SOLVERS, d.solver),
    )
    t.finish()
    if out.cop_weight + out.com_weight + out.com_velocity_weight <= 0.0:
        raise ScenarioError(t.name("cop_weight"), 0.0, "at least one weight of (28) must be > 0")
    return out


def _uncertainty(t: Table) -> Uncertainty:
    d = Uncertainty()
    push_max = None
    if t.has("push_max_n"):
        if t.has("w_x_m") or t.has("w_y_m"):
            raise ScenarioError(
                t.name("push_max_n"), t.raw("push_max_n"), "give either push_max_n or w_x_m/w_y_m"
            )
        push_max = t.number("push_max_n", unit="N", nonnegative=True)
    out = Uncertainty(
        w_x=t.interval("w_x_m", d.w_x) if push_max is None else (0.0, 0.0),
        w_y=t.interval("w_y_m", d.w_y) if push_max is None else (0.0, 0.0),
        push_max=push_max,
        model_error_x=t.interval("model_error_x_m", d.model_error_x),
        model_error_y=t.interval("model_error_y_m", d.model_error_y),
        model_error_in_tube=t.boolean("model_error_in_tube", d.model_error_in_tube),
    )
    t.finish()
    for key, (lo, hi) in (("w_x_m", out.w_x), ("w_y_m", out.w_y)):
        if not lo <= 0.0 <= hi:
            raise ScenarioError(t.name(key), [lo, hi], "W must contain 0 (no uncertainty)")
    return out


def _walk(w: Table, timing: Timing) -> WalkParams:
    walk = WalkParams(
        steps=w.integer("steps", minimum=1),
        stride=w.vector("stride_m", 2, unit="m"),
        turn=w.number("turn_rad", 0.0, unit="rad"),
        first_swing=w.choice("first_swing", ("left", "right"), "left"),
        single_support=w.number("single_support_s", 0.8, unit="s", positive=True),
        double_support=w.number("double_support_s", 0.2, unit="s", positive=True),
        initial_double_support=w.number("initial_double_support_s", 1.0, unit="s", positive=True),
    )
    for key in ("single_support_s", "double_support_s", "initial_double_support_s"):
        check_multiple(w.name(key), w.number(key, 1.0), timing.mpc_period, "the MPC period T")
    w.finish()
    return walk


def _plan(t: Table, timing: Timing) -> PlanParams:
    d = PlanParams()
    phases = []
    if t.has("walk") and t.has("phases"):
        raise ScenarioError(t.name("walk"), "walk", "give either plan.walk or plan.phases")
    if t.has("walk"):
        walk = _walk(t.table("walk"), timing)
        left = t.vector("left_foot", 3, d.left_foot, unit="m, m, rad")
        right = t.vector("right_foot", 3, d.right_foot, unit="m, m, rad")
        for duration, support, land in walk_phases(walk, left, right):
            phases.append(Phase(duration=duration, support=support, land=land))
    for p in t.tables("phases", required=not t.has("walk")):
        support = p.choice("support", SUPPORTS)
        land = p.vector("land", 3, unit="m, m, rad") if p.has("land") else None
        phase = Phase(duration=p.number("duration_s", unit="s", positive=True), support=support)
        if land is not None:
            if support == "both":
                raise ScenarioError(
                    p.name("land"), list(land), "land is only for support left/right"
                )
            phase = replace(phase, land=land)
        check_multiple(p.name("duration_s"), phase.duration, timing.mpc_period, "the MPC period T")
        p.finish()
        phases.append(phase)
    if not phases:
        raise ScenarioError(t.name("phases"), [], "expected at least one phase")
    desired = []
    for o in t.tables("desired"):
        override = DesiredOverride(
            start=o.number("start_s", unit="s", nonnegative=True),
            cop=o.vector("cop_m", 2, unit="m") if o.has("cop_m") else None,
            margin_boundary=o.vector("margin_boundary", 2) if o.has("margin_boundary") else None,
        )
        o.finish()
        if (override.cop is None) == (override.margin_boundary is None):
            raise ScenarioError(o.name("cop_m"), None, "give exactly one of cop_m, margin_boundary")
        if override.margin_boundary is not None and not any(override.margin_boundary):
            raise ScenarioError(
                o.name("margin_boundary"), list(override.margin_boundary), "a non-zero direction"
            )
        desired.append(override)
    out = PlanParams(
        left_foot=t.vector("left_foot", 3, d.left_foot, unit="m, m, rad"),
        right_foot=t.vector("right_foot", 3, d.right_foot, unit="m, m, rad"),
        swing_height=t.number("swing_height_m", d.swing_height, unit="m", nonnegative=True),
        load_ramp=t.number("load_ramp_s", d.load_ramp, unit="s", nonnegative=True),
        phases=tuple(phases),
        desired=tuple(sorted(desired, key=lambda o: o.start)),
    )
    t.finish()
    return out


def _disturbances(tables: list[Table]) -> tuple[DisturbancePhase, ...]:
    out = []
    for t in tables:
        kind = t.choice("kind", DISTURBANCE_KINDS)
        phase = DisturbancePhase(
            start=t.number("start_s", unit="s", nonnegative=True),
            end=t.number("end_s", unit="s", positive=True),
            kind=kind,
            force=t.vector("force_n", 2, unit="N") if t.has("force_n") else None,
            v=t.vector("v_m", 2, unit="m") if t.has("v_m") else None,
            scale=t.number("scale", 1.0, nonnegative=True) if kind != "constant" else 1.0,
            seed=t.integer("seed", 0, minimum=0) if kind != "constant" else 0,
        )
        t.finish()
        if kind == "constant" and (phase.force is None) == (phase.v is None):
            raise ScenarioError(
                t.name("kind"), kind, "a constant phase needs exactly one of force_n, v_m"
            )
        if kind != "constant" and (phase.force is not None or phase.v is not None):
            raise ScenarioError(t.name("kind"), kind, "force_n / v_m are for constant phases only")
        if phase.end <= phase.start:
            raise ScenarioError(t.name("end_s"), phase.end, f"must be > start_s = {phase.start} s")
        out.append(phase)
    return tuple(out)


def _plant(t: Table) -> PlantParams:
    d = PlantParams()
    if t.has("model"):
        raise ScenarioError(
            t.name("model"),
            t.raw("model"),
            f"the robot is named by robot.model now (one of {', '.join(ROBOT_NAMES)})",
        )
    out = PlantParams(
        kind=t.choice("kind", PLANTS, d.kind),
        divergence=t.number("divergence_m", d.divergence, unit="m", positive=True),
        friction=t.number("friction", d.friction, positive=True),
        fall_base_height=_optional_number(t, "fall_base_height_m", "m"),
        settle=t.number("settle_s", d.settle, unit="s", nonnegative=True),
        model_error=t.boolean("model_error", d.model_error),
        seed=t.integer("seed", d.seed, minimum=0),
    )
    t.finish()
    return out


def parse_scenario(data: dict, name: str = "scenario", source: Path | None = None) -> Scenario:
    """Validate a scenario given as the dict of a parsed TOML file."""
    top = Table(data, "")
    timing = _timing(top.table("timing"))
    scenario = Scenario(
        name=top.string("name", name),
        description=top.string("description"),
        duration=top.number("duration_s", unit="s", positive=True),
        robot=_robot(top.table("robot")),
        timing=timing,
        mpc=_mpc(top.table("mpc")),
        uncertainty=_uncertainty(top.table("uncertainty")),
        plan=_plan(top.table("plan", required=True), timing),
        disturbances=_disturbances(top.tables("disturbance")),
        plant=_plant(top.table("plant")),
        source=source,
    )
    top.finish()
    return scenario


def read_scenario_data(path: str | Path) -> dict:
    """The parsed TOML of a scenario file, not yet validated."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError("scenario", str(path), f"a readable file ({exc.strerror})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(path.name, "TOML", f"valid TOML ({exc})") from None


def load_scenario(path: str | Path, overrides: Iterable[tuple[OverridePath, Any]] = ()) -> Scenario:
    """Read and validate a scenario file, with ``overrides`` (see
    :mod:`humanoid_rmpc.scenario.overrides`) applied first; every problem is a one-line
    :class:`ScenarioError`."""
    path = Path(path)
    data = apply_overrides(read_scenario_data(path), overrides)
    return parse_scenario(data, name=path.stem, source=path)
