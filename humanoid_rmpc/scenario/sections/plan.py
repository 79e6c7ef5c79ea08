"""``[plan]``: the initial soles, the contact phases (listed, or a ``[plan.walk]``) and overrides
of the desired CoP."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from humanoid_rmpc.errors import ScenarioError
from humanoid_rmpc.scenario.fields import Table, check_multiple
from humanoid_rmpc.scenario.sections.adapt import SECTION as ADAPT_SECTION
from humanoid_rmpc.scenario.sections.adapt import AdaptParams, read_adapt
from humanoid_rmpc.scenario.spec import (
    DURATION_MAX,
    POSITION_MAX,
    Section,
    choice,
    number,
    vector,
)
from humanoid_rmpc.scenario.walk import WalkParams, walk_phases

SUPPORTS = ("left", "right", "both")
POSE = {"unit": "m, m, rad", "low": (-POSITION_MAX, -POSITION_MAX, -2 * math.pi)}
POSE["high"] = (POSITION_MAX, POSITION_MAX, 2 * math.pi)


@dataclass(frozen=True)
class Phase:
    duration: float = number(
        "duration_s",
        unit="s",
        low=0.0,
        high=DURATION_MAX,
        low_open=True,
        meaning="a multiple of T; the last phase lasts until the end of the run",
    )
    support: str = choice("support", SUPPORTS, meaning="the foot (or feet) on the ground")
    land: tuple[float, float, float] | None = vector(
        "land", 3, None, **POSE, meaning="single support: the swing foot's target (x, y, yaw)"
    )


@dataclass(frozen=True)
class DesiredOverride:
    start: float = number(
        "start_s",
        unit="s",
        low=0.0,
        high=DURATION_MAX,
        meaning="p_d = ξ_d from this time on",
    )
    cop: tuple[float, float] | None = vector(
        "cop_m",
        2,
        None,
        unit="m",
        low=-POSITION_MAX,
        high=POSITION_MAX,
        meaning="the desired CoP; give this or margin_boundary",
    )
    margin_boundary: tuple[float, float] | None = vector(
        "margin_boundary",
        2,
        None,
        low=-1.0,
        high=1.0,
        meaning="a direction (x, y), not zero: p_d on the boundary of 𝒫 ⊖ 𝒩 ⊖ KZ along it from "
        "the support centre (Section VI's 0.019 m, exactly)",
    )


@dataclass(frozen=True)
class PlanParams:
    left_foot: tuple[float, float, float] = vector(
        "left_foot", 3, (0.0, 0.1, 0.0), **POSE, meaning="initial left sole centre x, y and yaw"
    )
    right_foot: tuple[float, float, float] = vector(
        "right_foot", 3, (0.0, -0.1, 0.0), **POSE, meaning="initial right sole centre"
    )
    swing_height: float = number(
        "swing_height_m", 0.05, unit="m", low=0.0, high=0.5, meaning="swing foot lift"
    )
    # 0 by default: a ramp caps a foot's share of the load regardless of the commanded CoP, so
    # the whole-body QP cannot realise a CoP the MPC placed in double support during the ramp.
    load_ramp: float = number(
        "load_ramp_s",
        0.0,
        unit="s",
        low=0.0,
        high=10.0,
        meaning="force-transfer ramp of a stance foot's load bound before lift-off and after "
        "touch-down",
    )
    cop_transfer: float = number(
        "cop_transfer_s",
        0.0,
        unit="s",
        low=0.0,
        high=10.0,
        meaning="over the last cop_transfer_s of each double support, p_d moves from the previous "
        "stance sole's centre to the next one's in equal steps per MPC period (reaching it for the "
        "last period), instead of sitting at the midpoint and jumping at lift-off; 0: jump; a "
        "multiple of T",
        why="a double support lasts a fraction of a second to a few seconds; a longer transfer "
        "is the whole double support",
    )
    phases: tuple[Phase, ...] = (Phase(duration=1.0, support="both"),)
    desired: tuple[DesiredOverride, ...] = ()
    adapt: AdaptParams = AdaptParams()


SECTIONS = (
    Section(
        "plan",
        PlanParams,
        "The contact phases come from exactly one of `[[plan.phases]]` and `[plan.walk]`. The "
        "last phase is held until the end of the run (a plan shorter than duration_s ends "
        "standing in its last phase; phases after duration_s are seen only by the MPC's "
        "horizon). Without an override p_d is the stance sole's centre (single support) or the "
        "midpoint of the soles (double support). On the full body the initial soles must be "
        "where the model's `stand` keyframe puts them (within 1 mm).",
    ),
    Section(
        "plan.walk",
        WalkParams,
        "A walk by its stride: phases initial double support, then per step single support "
        "and double support, and a closing step (`humanoid_rmpc/scenario/walk.py`).",
    ),
    ADAPT_SECTION,
    Section("plan.phases[]", Phase, "An array of tables, in time order."),
    Section(
        "plan.desired[]",
        DesiredOverride,
        "An array of tables: each sets p_d from its start on (the latest start in force wins; "
        "one starting at or after duration_s is seen only by the MPC's last horizons). The "
        "desired CoP at t = 0 must lie in 𝒫 ⊖ 𝒩 ⊖ KZ of the first phase.",
    ),
)


def read_walk(w: Table, timing_period: float) -> WalkParams:
    walk = WalkParams(**w.section(WalkParams))
    w.finish()
    for key, value in (
        ("single_support_s", walk.single_support),
        ("double_support_s", walk.double_support),
        ("initial_double_support_s", walk.initial_double_support),
    ):
        check_multiple(w.name(key), value, timing_period, "the MPC period T")
    return walk


def read_phase(p: Table, period: float) -> Phase:
    phase = Phase(**p.section(Phase))
    p.finish()
    if phase.land is not None and phase.support == "both":
        raise ScenarioError(p.name("land"), list(phase.land), "land is only for support left/right")
    check_multiple(p.name("duration_s"), phase.duration, period, "the MPC period T")
    return phase


def read_desired(o: Table) -> DesiredOverride:
    override = DesiredOverride(**o.section(DesiredOverride))
    o.finish()
    if (override.cop is None) == (override.margin_boundary is None):
        raise ScenarioError(o.name("cop_m"), None, "give exactly one of cop_m, margin_boundary")
    if override.margin_boundary is not None and not any(override.margin_boundary):
        raise ScenarioError(
            o.name("margin_boundary"), list(override.margin_boundary), "a non-zero direction"
        )
    return override


def read_plan(t: Table, period: float) -> PlanParams:
    """``[plan]`` with its phases (phase durations are multiples of the MPC period [s])."""
    if t.has("walk") and t.has("phases"):
        raise ScenarioError(t.name("walk"), "walk", "give either plan.walk or plan.phases")
    values = t.section(PlanParams)
    phases = []
    if t.has("walk"):
        walk = read_walk(t.table("walk"), period)
        for length, support, land in walk_phases(walk, values["left_foot"], values["right_foot"]):
            phases.append(Phase(duration=length, support=support, land=land))
    phases += [read_phase(p, period) for p in t.tables("phases", required=not t.has("walk"))]
    if not phases:
        raise ScenarioError(t.name("phases"), [], "expected at least one phase")
    desired = [read_desired(o) for o in t.tables("desired")]
    adapt = read_adapt(t.table("adapt"), period)
    t.finish()
    if adapt.enabled and desired:
        raise ScenarioError(
            t.name("desired"), len(desired), "no overrides with plan.adapt (p_d follows the feet)"
        )
    if values["cop_transfer"] > 0.0:
        check_multiple(t.name("cop_transfer_s"), values["cop_transfer"], period, "the MPC period T")
    return replace(
        PlanParams(**values),
        phases=tuple(phases),
        desired=tuple(sorted(desired, key=lambda o: o.start)),
        adapt=adapt,
    )
