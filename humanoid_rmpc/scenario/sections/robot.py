"""``[robot]``: the LIPM constants of Table I and the sole size."""

from __future__ import annotations

from dataclasses import dataclass

from humanoid_rmpc.scenario.fields import Table
from humanoid_rmpc.scenario.spec import Section, number


@dataclass(frozen=True)
class RobotParams:
    mass: float = number(
        "mass_kg",
        58.0,
        unit="kg",
        low=1.0,
        high=1000.0,
        meaning="m, Table I: the mass that turns a push f into v = −f/(mω²) (27)",
        why="from the smallest humanoids (a few kg) to the heaviest legged robots",
    )
    com_height: float = number(
        "com_height_m",
        0.8,
        unit="m",
        low=0.05,
        high=3.0,
        meaning="c^z, Table I: the LIPM's constant CoM height",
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
    foot_length: float = number(
        "foot_length_m",
        0.24,
        unit="m",
        low=0.02,
        high=1.0,
        meaning="sole size along the foot's x axis",
    )
    foot_width: float = number(
        "foot_width_m",
        0.14,
        unit="m",
        low=0.02,
        high=1.0,
        meaning="sole size along the foot's y axis (𝒫 = [−0.07, 0.07] m of Table I)",
    )


SECTION = Section(
    "robot",
    RobotParams,
    "The LIPM constants (Table I) and the sole rectangle. On the full body the mass must be the "
    "model's (within 1 %).",
)


def read_robot(t: Table) -> RobotParams:
    out = RobotParams(**t.section(RobotParams))
    t.finish()
    return out
