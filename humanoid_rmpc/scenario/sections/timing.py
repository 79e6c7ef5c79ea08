"""``[timing]``: the physics step, the tracking period τ, the MPC period T and its horizon N."""

from __future__ import annotations

from dataclasses import dataclass

from humanoid_rmpc.scenario.fields import Table, check_multiple
from humanoid_rmpc.scenario.spec import Section, integer, number


@dataclass(frozen=True)
class Timing:
    sim_dt: float = number(
        "sim_dt_s",
        0.001,
        unit="s",
        low=1e-4,
        high=0.01,
        meaning="physics step; on the full body it must be the MJCF model's timestep",
        why="MuJoCo humanoids step at 0.5–10 ms",
    )
    tau: float = number(
        "tau_s",
        0.005,
        unit="s",
        low=5e-4,
        high=0.05,
        meaning="τ, Table I: the tracking law's (and the whole-body QP's) period, a multiple of "
        "sim_dt_s",
        why="control loops of 2 kHz to 20 Hz",
    )
    mpc_period: float = number(
        "mpc_period_s",
        0.1,
        unit="s",
        low=1e-3,
        high=1.0,
        meaning="T, Table I: the MPC's period, a multiple of tau_s",
        why="the LIPM's time constant 1/ω is ~0.3 s: an MPC period beyond 1 s is not control",
    )
    horizon: int = integer(
        "horizon",
        16,
        low=1,
        high=100,
        meaning="N, Table I: MPC steps of T; the preview N·T must not exceed 12/ω",
        why="a QP of 2N variables solved every T; the condensed Hessian's condition number "
        "grows like e^{2ωNT} (measured: 6e7 for OL, 2e12 for RCL at ωNT = 11.2, numerically "
        "indefinite at 19.6), hence also N·T ≤ 12/ω (3.4 s at ω = 3.5 1/s; Table I: 1.6 s)",
    )

    @property
    def ticks_per_mpc(self) -> int:
        return round(self.mpc_period / self.tau)

    @property
    def steps_per_tick(self) -> int:
        return round(self.tau / self.sim_dt)


PREVIEW_LIMIT = 12.0  # [-] largest ω·N·T (see the horizon's ``why``)

SECTION = Section(
    "timing",
    Timing,
    "Rates are integer multiples of one another: sim_dt_s divides tau_s, tau_s divides "
    "mpc_period_s. The preview N·T (horizon × mpc_period_s) is at most 12/ω, ω = sqrt(g / c^z).",
)


def read_timing(t: Table) -> Timing:
    out = Timing(**t.section(Timing))
    t.finish()
    check_multiple(t.name("tau_s"), out.tau, out.sim_dt, "timing.sim_dt_s")
    check_multiple(t.name("mpc_period_s"), out.mpc_period, out.tau, "timing.tau_s")
    return out
