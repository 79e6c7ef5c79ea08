"""``[mpc]``: the scheme of Section V, the weights of (28), what to do when a QP is infeasible."""

from __future__ import annotations

from dataclasses import dataclass

from humanoid_rmpc.errors import ScenarioError
from humanoid_rmpc.scenario.fields import Table
from humanoid_rmpc.scenario.spec import Section, choice, number

SCHEMES = ("ol", "cl", "rcl")
SOLVERS = ("daqp",)  # MPC QP backends (control.qp.MPC_SOLVERS; the others are only measured)
WEIGHT_WHY = (
    "(28) does not change when every weight is scaled alike; six decades above a unit weight "
    "keep the QP's Hessian far from overflow and loss of precision"
)


@dataclass(frozen=True)
class MpcParams:
    scheme: str = choice("scheme", SCHEMES, "rcl", meaning="OL-, CL- or RCL-MPC (Section V)")
    cop_weight: float = number(
        "cop_weight",
        1.0,
        unit="1/m^2",
        low=0.0,
        high=1e6,
        why=WEIGHT_WHY,
        meaning="α1 of (28): p_ref − p_d",
    )
    com_weight: float = number(
        "com_weight",
        0.0,
        unit="1/m^2",
        low=0.0,
        high=1e6,
        why=WEIGHT_WHY,
        meaning="α2 of (28): c_ref − c_d",
    )
    com_velocity_weight: float = number(
        "com_velocity_weight",
        0.01,
        unit="s^2/m^2",
        low=0.0,
        high=1e6,
        why=WEIGHT_WHY,
        meaning="α3 of (28): ċ_ref − ċ_d",
    )
    on_infeasible: str = choice(
        "on_infeasible",
        ("relax", "fail"),
        "relax",
        meaning="an infeasible QP: relax the terminal constraint (29) (least violation, "
        "counted in the summary) or stop the run (exit 1)",
    )
    relax_weight: float = number(
        "relax_weight",
        1e4,
        low=1.0,
        high=1e8,
        meaning="ρ of the exact penalty ρ(Σs + ½|s|²) on the relaxed terminal rows",
        why="an exact penalty must exceed the rows' multipliers (order 1 for unit weights); "
        "beyond 1e8 it swamps the tracking terms in double precision",
    )
    force_prediction: str = choice(
        "force_prediction",
        ("none", "beyond_w"),
        "none",
        meaning="what the MPC predicts of the plant's external-force estimate f̂, held over the "
        "horizon: nothing (the paper), or its part beyond W (a push inside W changes nothing; "
        "the tube rejects the rest, which lies in W: control.force_prediction)",
    )
    force_prediction_after_s: float = number(
        "force_prediction_after_s",
        0.0,
        unit="s",
        low=0.0,
        high=10.0,
        meaning="with force_prediction: predict the estimate beyond W only once it has lain "
        "beyond W at every period start for this long (0: from the first period it does)",
        why="a push shorter than this is left to the tube, the stepping and the angular "
        "momentum, as without prediction; sampled per MPC period",
    )
    solver: str = choice(
        "solver",
        SOLVERS,
        "daqp",
        meaning="QP backend of the MPC (DAQP; ProxSuite, PIQP and Clarabel are measured in the "
        "benchmarks, not offered)",
    )


SECTION = Section(
    "mpc",
    MpcParams,
    "At least one weight of (28) is > 0.",
)


def read_mpc(t: Table) -> MpcParams:
    out = MpcParams(**t.section(MpcParams))
    t.finish()
    if out.cop_weight + out.com_weight + out.com_velocity_weight <= 0.0:
        raise ScenarioError(t.name("cop_weight"), 0.0, "at least one weight of (28) must be > 0")
    return out
