"""``[plant]``: the LIPM of (7) or the full body in MuJoCo, and what counts as a fall."""

from __future__ import annotations

from dataclasses import dataclass

from humanoid_rmpc.errors import ScenarioError
from humanoid_rmpc.robots import ROBOT_NAMES
from humanoid_rmpc.scenario.fields import Table
from humanoid_rmpc.scenario.spec import Section, boolean, choice, integer, number

PLANTS = ("lipm", "humanoid")
RECOVERIES = ("adapted", "push", "off", "tube")
WBC_SOLVERS = ("proxsuite", "daqp")  # control.wbc_support.SOLVERS


@dataclass(frozen=True)
class PlantParams:
    kind: str = choice("kind", PLANTS, "lipm", meaning="the point-mass LIPM (7) or the full body")
    divergence: float = number(
        "divergence_m",
        0.5,
        unit="m",
        low=0.0,
        high=10.0,
        low_open=True,
        meaning="LIPM: the run stops when the capture point is this far outside the support "
        "polygon; the failure (diverged) is reported from the tick the CP left it",
    )
    friction: float = number(
        "friction",
        0.7,
        low=0.05,
        high=2.0,
        meaning="full body: μ of the whole-body QP's friction cones [-]",
        why="from ice (~0.05) to rubber on concrete (~1) and beyond",
    )
    wbc_solver: str = choice(
        "wbc_solver",
        WBC_SOLVERS,
        "proxsuite",
        meaning="full body: the whole-body QP's solver — ProxSuite (the design's), or DAQP "
        "(an exact active-set method; the same torques to 1e-3 N·m, faster on these QPs: "
        "README, Performance)",
    )
    fall_base_height: float | None = number(
        "fall_base_height_m",
        None,
        default_text="the robot's",
        unit="m",
        low=0.0,
        high=3.0,
        low_open=True,
        meaning="full body: the base below this height is a fall (the robot's description: "
        "hrp2_like 0.45 m, its pelvis standing at 0.72 m; talos 0.6 m; g1 0.4 m)",
    )
    settle: float = number(
        "settle_s",
        0.5,
        unit="s",
        low=0.0,
        high=10.0,
        meaning="full body: stand under the whole-body QP this long before the clock starts",
    )
    momentum_recovery: str = choice(
        "momentum_recovery",
        RECOVERIES,
        "tube",
        meaning="full body, beyond W: the whole-body QP prices the horizontal rate of change of "
        "angular momentum low (1 instead of 100 on (N·m)²), so that the CoM follows the LIPM "
        "and the angular momentum takes what the sole cannot (the hip strategy) — adapted: in "
        "the periods in which footstep adaptation leaves the planned footsteps' QP; tube: also, "
        "with footstep adaptation on, on the ticks the tracking error is outside the tube Z "
        "(its gauge above 1.05: the disturbance has left W), held for a period on one sole; "
        "push: also, on one sole, "
        "from the tick the momentum observer's force estimate lies more than 5 N beyond W "
        "(measured worse on faster gaits: README); off: never. Within W nothing changes",
    )
    model_error: bool = boolean(
        "model_error",
        False,
        meaning="LIPM: realise a CoP error drawn uniformly in 𝒩 every τ",
    )
    seed: int = integer("seed", 0, low=0, meaning="LIPM: seed of the model-error draws")
    cop_saturation: bool = boolean(
        "cop_saturation",
        False,
        meaning="LIPM: a commanded CoP outside the support polygon is applied at its nearest "
        "point of the polygon (a sole cannot push outside itself); off, the CoP is applied as "
        "commanded, the paper's linear analysis",
    )


SECTION = Section(
    "plant",
    PlantParams,
    "A run fails (exit 1) when the plant falls: on the full body the base below "
    "fall_base_height_m or a body other than a sole touching the ground, or MuJoCo reporting an "
    "unstable simulation (bad qacc, qpos or qvel: it resets itself); on the LIPM the capture "
    "point leaving the hull of the current and every later support polygon — with the CoP "
    "inside 𝒫 it cannot come back, only a push could bring it back — reported as diverged with "
    "the time it left (the run goes on until divergence_m, for the figure). The simulated robot "
    "is `robot.model`; a `model` key here (an older schema's MJCF path) is refused with a "
    "pointer to it.",
)


def read_plant(t: Table) -> PlantParams:
    if t.has("model"):  # the key of an older schema: say where the robot is named now
        raise ScenarioError(
            t.name("model"),
            t.raw("model"),
            f"the robot is named by robot.model now (one of {', '.join(ROBOT_NAMES)})",
        )
    out = PlantParams(**t.section(PlantParams))
    t.finish()
    return out
