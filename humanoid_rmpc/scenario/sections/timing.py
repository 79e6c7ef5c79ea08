"""``[timing]``: the physics step, the tracking period τ, the MPC period T and its horizon N."""

from __future__ import annotations

from dataclasses import dataclass

from humanoid_rmpc.errors import ScenarioError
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
        meaning="N, Table I: MPC steps of T; the preview N·T is at most 10 s",
        why="bounds the work of a run: duration_s / T MPC periods, each one QP of ~2N "
        "variables and ~2N two-sided rows (measured on the LIPM here: N = 100 builds its MPC in "
        "~1 s and takes 0.5-2 ms a period; N = 200 took ~2 s and ~20 ms a period); the QP's "
        "conditioning does not grow with N (capture-point form)",
    )

    @property
    def ticks_per_mpc(self) -> int:
        return round(self.mpc_period / self.tau)

    @property
    def steps_per_tick(self) -> int:
        return round(self.tau / self.sim_dt)


# [s] the longest preview N·T: the longest measured (README's horizon sweep, N = 100 at
# T = 0.1 s, every solution certified); ~35 LIPM time constants 1/ω at Table I's ω = 3.5 1/s
# and 6× Table I's 1.6 s: a longer preview adds plan lookahead and work, not control.
PREVIEW_MAX = 10.0

SECTION = Section(
    "timing",
    Timing,
    "Rates are integer multiples of one another: sim_dt_s divides tau_s, tau_s divides "
    "mpc_period_s. The preview N·T (horizon × mpc_period_s) is at most 10 s: the longest "
    "measured (README, horizon sweep), ~35 time constants 1/ω at Table I's ω; a longer preview "
    "adds work, not control.",
)


def read_timing(t: Table) -> Timing:
    out = Timing(**t.section(Timing))
    t.finish()
    check_multiple(t.name("tau_s"), out.tau, out.sim_dt, "timing.sim_dt_s")
    check_multiple(t.name("mpc_period_s"), out.mpc_period, out.tau, "timing.tau_s")
    preview = out.horizon * out.mpc_period
    if preview > PREVIEW_MAX * (1.0 + 1e-12):
        raise ScenarioError(
            t.name("horizon"),
            out.horizon,
            f"the preview N·T = {out.horizon} × {out.mpc_period:g} s = {preview:g} s must be "
            f"<= {PREVIEW_MAX:g} s",
        )
    return out
