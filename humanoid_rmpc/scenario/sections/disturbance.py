"""``[[disturbance]]``: the phases of the push schedule (the bounded force f on the CoM)."""

from __future__ import annotations

from dataclasses import dataclass

from humanoid_rmpc.errors import ScenarioError
from humanoid_rmpc.scenario.fields import Table, check_on_grid
from humanoid_rmpc.scenario.spec import (
    DURATION_MAX,
    Section,
    choice,
    integer,
    number,
    vector,
)

DISTURBANCE_KINDS = ("constant", "random_T", "random_tau")
RANDOM_ONLY = ("scale", "seed")
CONSTANT_ONLY = ("force_n", "v_m")


@dataclass(frozen=True)
class DisturbancePhase:
    start: float = number(
        "start_s",
        unit="s",
        low=0.0,
        high=DURATION_MAX,
        meaning="start of the phase [start, end), on the τ grid (a phase starting at or after "
        "duration_s never acts)",
    )
    end: float = number(
        "end_s",
        unit="s",
        low=0.0,
        high=DURATION_MAX,
        low_open=True,
        meaning="end of the phase (exclusive), on the τ grid, > start_s",
    )
    kind: str = choice(
        "kind",
        DISTURBANCE_KINDS,
        meaning="constant: a fixed force; random_T / random_tau: a new force uniform in "
        "scale·W every T / every τ",
    )
    force: tuple[float, float] | None = vector(
        "force_n",
        2,
        None,
        unit="N",
        low=-1e8,
        high=1e8,
        meaning="constant: the push f (x, y) on the CoM; give this or v_m",
        why="far beyond any push a robot survives (this one weighs 570 N), so that what the "
        "plant does with an absurd push — a fall, or MuJoCo's blow-up, reported as such — is "
        "what a run shows",
    )
    v: tuple[float, float] | None = vector(
        "v_m",
        2,
        None,
        unit="m",
        low=-100.0,
        high=100.0,
        meaning="constant: the push as its CoP-equivalent v, f = −mω²v (27); give this or force_n",
        why="as force_n, expressed as a CoP offset",
    )
    scale: float = number(
        "scale",
        1.0,
        low=0.0,
        high=100.0,
        meaning="random: draws are uniform in scale·W (scale > 1 exceeds the design W) [-]",
    )
    seed: int = integer(
        "seed",
        0,
        low=0,
        meaning="random: seed of the phase's draws (`run --seed S` sets phase i's to S + i)",
    )


SECTION = Section(
    "disturbance[]",
    DisturbancePhase,
    "An array of tables; phases may overlap (their forces add up). A constant phase takes "
    "exactly one of force_n, v_m and no scale/seed; a random phase takes scale and seed and "
    "neither force_n nor v_m. Draws are seeded per phase and indexed by period, so a schedule "
    "is reproducible.",
)


def read_disturbance(t: Table, tau: float) -> DisturbancePhase:
    kind = t.field(DisturbancePhase, "kind")
    given = ("force_n" if t.has("force_n") else None, "v_m" if t.has("v_m") else None)
    for key in RANDOM_ONLY if kind == "constant" else CONSTANT_ONLY:
        if t.has(key):
            raise ScenarioError(
                t.name(key),
                t.raw(key),
                f"{key} is for {'random' if kind == 'constant' else 'constant'} phases only",
            )
    phase = DisturbancePhase(**t.section(DisturbancePhase))
    t.finish()
    if kind == "constant" and given == (None, None):
        raise ScenarioError(t.name("force_n"), None, "a constant phase needs force_n (or v_m)")
    if kind == "constant" and None not in given:
        raise ScenarioError(t.name("v_m"), list(phase.v), "give either force_n or v_m, not both")
    if phase.end <= phase.start:
        raise ScenarioError(t.name("end_s"), phase.end, f"must be > start_s = {phase.start} s")
    check_on_grid(t.name("start_s"), phase.start, tau, "timing.tau_s")
    check_on_grid(t.name("end_s"), phase.end, tau, "timing.tau_s")
    return phase
