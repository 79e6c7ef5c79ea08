"""``[robot]``: the robot (``model``), its LIPM constants (Table I) and its sole size.

The constants left out are the model's, filled in when a run is set up
(:mod:`humanoid_rmpc.app.robot_params`); on the full body one that is given must agree with the
model. For the
default hrp2_like the model's values are Table I's: m = 58 kg, c^z = 0.8 m, 𝒫 = [−0.07, 0.07] m
(a 0.24 × 0.14 m sole).
"""

from __future__ import annotations

from dataclasses import dataclass

from humanoid_rmpc.robots import DEFAULT_ROBOT, ROBOT_NAMES
from humanoid_rmpc.scenario.fields import Table
from humanoid_rmpc.scenario.spec import Section, choice, number

MODELS = "the model's"  # how the reference prints a default taken from the robot's model


@dataclass(frozen=True)
class RobotParams:
    model: str = choice(
        "model",
        ROBOT_NAMES,
        DEFAULT_ROBOT,
        meaning="the robot (humanoid_rmpc/robots): hrp2_like (the HRP-2-like MJCF of "
        "models/hrp2_like), talos (PAL's TALOS) or g1 (Unitree's G1), both URDFs of "
        "example-robot-data; its model gives the constants below that are left out",
    )
    mass: float | None = number(
        "mass_kg",
        None,
        default_text=MODELS,
        unit="kg",
        low=1.0,
        high=1000.0,
        meaning="m, Table I: the mass that turns a push f into v = −f/(mω²) (27) (full body: "
        "within 1 % of the model's)",
        why="from the smallest humanoids (a few kg) to the heaviest legged robots",
    )
    com_height: float | None = number(
        "com_height_m",
        None,
        default_text=MODELS,
        unit="m",
        low=0.05,
        high=3.0,
        meaning="c^z, Table I: the LIPM's constant CoM height (the model's: the CoM above the "
        "soles at its stand posture; full body: within 5 mm of it)",
        why="from a toy robot's CoM to well above a human's (about 1 m)",
    )
    gravity: float = number(
        "gravity_m_s2",
        9.81,
        unit="m/s^2",
        low=0.1,
        high=30.0,
        meaning="g, Table I; ω = sqrt(g / c^z)",
        why="from a small moon's to above Jupiter's (24.8 m/s^2)",
    )
    foot_length: float | None = number(
        "foot_length_m",
        None,
        default_text=MODELS,
        unit="m",
        low=0.02,
        high=1.0,
        meaning="sole size along the foot's x axis (full body: within 1 mm of the model's)",
    )
    foot_width: float | None = number(
        "foot_width_m",
        None,
        default_text=MODELS,
        unit="m",
        low=0.02,
        high=1.0,
        meaning="sole size along the foot's y axis (full body: within 1 mm of the model's; "
        "hrp2_like's 0.14 m is 𝒫 = [−0.07, 0.07] m of Table I)",
    )


SECTION = Section(
    "robot",
    RobotParams,
    "The robot, its LIPM constants (Table I) and its sole rectangle. A constant left out is the "
    "model's (hrp2_like's are Table I's: m = 58 kg, c^z = 0.8 m, 0.24 × 0.14 m soles; "
    "`humanoid-rmpc margins SCENARIO` prints those in use). On the full body one given must "
    "agree with the model (mass within 1 %, c^z within 5 mm, soles within 1 mm), so that ω, k, "
    "KZ, W_max and f_max are the simulated robot's; on the LIPM the point mass is the plant and "
    "a value given is its own.",
)


def read_robot(t: Table) -> RobotParams:
    out = RobotParams(**t.section(RobotParams))
    t.finish()
    return out
