"""``[plan.adapt]``: footstep adaptation — where the next soles land is decided by the MPC when
the planned footsteps cannot hold the robot (Herdt et al. 2010 on the tightened soles).

The geometry below is the HRP-2-like model's (``models/hrp2_like``): 0.30 m thigh and shank
(0.6 m hip to ankle), hip joints 0.06 m either side of the pelvis, ankles 0.105 m above the sole,
the hips 0.555 m above the ankles at the 0.8 m CoM height of the LIPM (held constant).
"""

from __future__ import annotations

from dataclasses import dataclass

from humanoid_rmpc.errors import ScenarioError
from humanoid_rmpc.scenario.fields import Table, check_multiple, check_on_grid
from humanoid_rmpc.scenario.spec import Section, boolean, interval, number

STEP_WHY = "a humanoid's step phases last tenths of a second; 2 s is no longer a recovery step"


@dataclass(frozen=True)
class AdaptParams:
    enabled: bool = boolean(
        "enabled",
        False,
        meaning="the MPC may move the landing points of the coming steps and insert steps from "
        "standing when the planned footsteps leave its QP infeasible",
    )
    reach_forward: tuple[float, float] = interval(
        "reach_forward_m",
        (-0.30, 0.30),
        unit="m",
        low=-1.0,
        high=1.0,
        meaning="a landing sole centre relative to the stance sole centre, along the stance "
        "sole's heading: ±0.30 m puts each ankle 0.15 m before or behind its hip with the hips "
        "midway, 0.575 m of the 0.6 m leg, a 15° hip pitch (its range: −125° … +42°)",
    )
    reach_width: tuple[float, float] = interval(
        "reach_width_m",
        (0.16, 0.45),
        unit="m",
        low=0.0,
        high=1.0,
        meaning="a landing sole centre relative to the stance sole centre, across the stance "
        "sole's heading towards the swing foot's side: at least the 0.14 m sole width plus "
        "0.02 m between the soles' inner edges (no crossing, no collision); at most 0.45 m, the "
        "widest stance walked on the full body (humanoid_s3_walk), 0.165 m from each hip joint",
    )
    stride_weight: float = number(
        "stride_weight",
        1.0,
        unit="1/m^2",
        low=0.0,
        high=1e6,
        low_open=True,
        meaning="weight of each footstep's deviation from its planned offset to the footstep "
        "before it (the stride kept, not the absolute position), beside (28)'s α1 on the CoP",
        why="positive: it is what fixes a footstep where the CoP terms leave it free; six "
        "decades above the CoP's unit weight keep the QP's Hessian far from overflow",
    )
    freeze: float = number(
        "freeze_s",
        0.2,
        unit="s",
        low=0.0,
        high=2.0,
        meaning="a swing foot's landing point stops moving this long before its touchdown; "
        "after a move the swing trajectory is re-planned from the foot's current position, "
        "velocity and acceleration to reach the new point by the end of the horizontal motion",
        why="the horizontal motion ends with the landing creep, 0.1 s before touchdown: 0.2 s "
        "leaves it at least 0.1 s to reach a moved point",
    )
    retime: bool = boolean(
        "retime",
        True,
        meaning="a swing in flight may also touch down sooner (at least retime_lead_s after "
        "the decision, on the grid of T) when moving landing points alone leaves the QP "
        "infeasible; its height and horizontal motion are re-planned from their current state",
    )
    step_first: bool = boolean(
        "step_first",
        True,
        meaning="walking, in a double support, when neither moving nor retiming the coming "
        "steps makes the QP feasible: a step of the next single support's stance foot may be "
        "inserted first (single support from step_single_support_s down to retime_lead_s, then "
        "step_double_support_s), and the planned step follows",
    )
    hold_max: float = number(
        "hold_max_s",
        0.6,
        unit="s",
        low=0.0,
        high=2.0,
        meaning="walking, when moving the coming landing points leaves the QP infeasible: the "
        "double support under way (or the next one) may last up to this much longer in all, on "
        "the grid of T, so that the CoP between both soles brings the capture point back before "
        "the next lift-off; 0: never. The capture point moves away from the CoP at ω|ξ − p| "
        "(0.1 m/s at 3 cm, faster as it goes): 0.6 s carries it across a sole's width (0.14 m) "
        "from 3 cm away",
        why=STEP_WHY,
    )
    retime_lead: float = number(
        "retime_lead_s",
        0.3,
        unit="s",
        low=0.0,
        high=2.0,
        low_open=True,
        meaning="the soonest a retimed touchdown may come after the decision",
        why="the sole must come down from the swing height (0.05 m) in at least 0.2 s before "
        "the 0.1 s landing creep (a planned step's descent takes 0.24 s)",
    )
    step_single_support: float = number(
        "step_single_support_s",
        0.6,
        unit="s",
        low=0.0,
        high=2.0,
        low_open=True,
        meaning="single support of each step inserted from standing, a multiple of T",
        why=STEP_WHY,
    )
    step_double_support: float = number(
        "step_double_support_s",
        0.1,
        unit="s",
        low=0.0,
        high=2.0,
        low_open=True,
        meaning="double support between the inserted steps (recovery, then the closing step "
        "that brings the feet back beside each other), a multiple of T",
        why=STEP_WHY,
    )


SECTION = Section(
    "plan.adapt",
    AdaptParams,
    "Footstep adaptation (off by default). Every MPC period the fixed-footstep QP is solved "
    "first, and used when feasible: within W the RCL QP stays feasible, so the plan is kept "
    "exactly. When it is infeasible the footstep QP moves the landing points of the horizon that "
    "are not frozen, each within reach of the sole it steps from (later planned landings move "
    "with the last one: strides kept); if that alone leaves it infeasible, the swing in flight "
    "may also touch down sooner (retime), the double support under way or the next one may "
    "last longer (hold_max_s), and in a double support the next stance foot may step first "
    "(step_first). Standing (the plan's last phase, double support), when the QP is "
    "infeasible or the capture point has left the support polygon, a recovery step and a closing "
    "step are inserted (either foot, single supports from step_single_support_s down to "
    "retime_lead_s) and the robot stands again. The desired CoP follows the feet: no "
    "`[[plan.desired]]` overrides; every planned step and the final stance must be within reach.",
)


def read_adapt(t: Table, period: float) -> AdaptParams:
    out = AdaptParams(**t.section(AdaptParams))
    t.finish()
    for key, value in (
        ("step_single_support_s", out.step_single_support),
        ("step_double_support_s", out.step_double_support),
    ):
        if out.enabled:  # (the defaults need not fit a T they are not used with)
            check_multiple(t.name(key), value, period, "the MPC period T")
    if out.enabled:
        check_on_grid(t.name("hold_max_s"), out.hold_max, period, "the MPC period T")
    if out.reach_width[0] <= 0.0:
        raise ScenarioError(t.name("reach_width_m"), list(out.reach_width), "a lower bound > 0 m")
    if not out.reach_forward[0] <= 0.0 <= out.reach_forward[1]:
        raise ScenarioError(
            t.name("reach_forward_m"), list(out.reach_forward), "an interval containing 0 m"
        )
    return out
