"""The closed loop: MPC every T, tracking law (10) every τ, the plant, and the run's log.

Order inside one tick k (time t = kτ): measure x; every T solve the MPC from (x, propagated
x_ref) and reset the reference to (x_ref^0, p_ref^0); send p = p_ref + K(x − x_ref) with the
plan's contact targets and the push f(k) to the plant; advance the reference by (9).

The LIPM plant runs a period at a time in closed form (``app.lipm_loop``); any other plant is
stepped tick by tick here. Both paths log the same quantities (``app.run_log``), and a test
checks that they agree on the LIPM.

A run ends at its duration, or fails: the plant falls, the MPC fails, the simulation itself fails
(a plant's measurement says so: MuJoCo blew up), or — on the LIPM — the capture point diverges
(:mod:`humanoid_rmpc.app.divergence`, computed once over the run's log): reported at the tick it
left, while the run goes on until the plant's fall criterion (``plant.divergence_m``) so that the
figure shows the divergence.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from humanoid_rmpc.app.controller import ControllerSetup, build_mpc
from humanoid_rmpc.app.divergence import divergence
from humanoid_rmpc.app.horizon import RunHorizons
from humanoid_rmpc.app.lipm_loop import run_lipm
from humanoid_rmpc.app.run_log import RECORDED, TICK_SERIES, complete_log
from humanoid_rmpc.control.mpc import MpcInfeasible, MpcInput
from humanoid_rmpc.control.tracking import TrackingController
from humanoid_rmpc.errors import SolverError
from humanoid_rmpc.sim.disturbance import DisturbanceSchedule
from humanoid_rmpc.sim.lipm_plant import LipmPlant
from humanoid_rmpc.sim.plant import Measurement, Plant, TickCommand

__all__ = ["TICK_SERIES", "RunResult", "make_plant", "run"]


@dataclass(frozen=True)
class RunResult:
    setup: ControllerSetup
    log: dict[str, np.ndarray]  # TICK_SERIES, mpc_* per MPC period, and plant extras
    completed: bool  # ran the whole duration and did not fail
    fell: bool
    fall_time: float | None  # [s]
    stop_reason: str
    wall_time: float  # [s]
    mpc_inputs: tuple = ()  # every period's MpcInput, when run(..., keep_mpc_inputs=True)
    diverged_time: float | None = None  # [s] LIPM: the capture point left for good (see above)
    failure: str | None = None  # the simulation itself failed (MuJoCo blew up), from the plant


def make_plant(setup: ControllerSetup) -> Plant:
    s = setup.scenario
    if s.plant.kind == "lipm":
        start = setup.plan.desired_cop(0.0)
        u = s.uncertainty
        error = None
        if s.plant.model_error:
            # −n ∈ 𝒩 and the plant realises p + n: g = n is drawn in −𝒩.
            error = (
                -np.array([u.model_error_x[1], u.model_error_y[1]]),
                -np.array([u.model_error_x[0], u.model_error_y[0]]),
            )
        return LipmPlant(
            s.robot.mass,
            s.robot.com_height,
            setup.omega,
            s.timing.tau,
            start,
            s.plant.divergence,
            model_error=error,
            seed=s.plant.seed,
        )
    from humanoid_rmpc.sim.humanoid_setup import make_humanoid_plant

    return make_humanoid_plant(setup)


def _state(m: Measurement) -> np.ndarray:
    """x = [[c_x, ċ_x], [c_y, ċ_y]] of a measurement."""
    (cx, cy), (vx, vy) = m.com[:2].tolist(), m.com_velocity[:2].tolist()
    return np.array([[cx, vx], [cy, vy]])


class _Loop:
    """One run's mutable state; ``run`` below is the only entry point.

    The per-tick log is written into arrays allocated once for the whole run (a row per tick,
    the plant's own record included), trimmed to the ticks that ran by :meth:`log`."""

    def __init__(self, setup: ControllerSetup, plant: Plant, n_ticks: int = 0) -> None:
        s = setup.scenario
        self.setup, self.plant = setup, plant
        self.tau = s.timing.tau
        self.tracker = TrackingController(setup.omega, self.tau, setup.margins.gain)
        self.schedule = DisturbanceSchedule(
            s.disturbances,
            setup.margins.W,
            s.robot.mass,
            setup.omega,
            self.tau,
            s.timing.mpc_period,
        )
        self.failure: str | None = None  # the plant's, when its simulation failed
        keys = (*RECORDED, "cop_reference", "desired_cop", "phase")
        self._rows = {key: np.zeros((n_ticks, *TICK_SERIES[key])) for key in keys}
        self._rows["phase"] = np.zeros(n_ticks, dtype=int)
        self._extras: dict[str, np.ndarray] = {}  # the plant's record, allocated on first use
        self._n_ticks = n_ticks
        self._done = 0  # ticks logged

    def tick_by_tick(self, x: np.ndarray, first: int, last: int, phase: int):
        """Step the plant one tick at a time; returns (x, fell, fall_time)."""
        setup, tracker, omega = self.setup, self.tracker, self.setup.omega
        support = setup.plan.phases[phase].polygon
        com_height = setup.scenario.robot.com_height
        rows, extras = self._rows, self._extras
        times, coms, velocities = rows["time"], rows["com"], rows["com_velocity"]
        commands, pushes, cops, references = (
            rows["cop_command"],
            rows["push"],
            rows["cop"],
            rows["reference"],
        )
        record = getattr(self.plant, "tick_record", None)
        contact_targets, force, step = (
            setup.plan.contact_targets,
            self.schedule.force,
            self.plant.step,
        )
        measurement = None
        for k in range(first, last):
            t = k * self.tau
            cop = tracker.cop(x)
            reference = tracker.reference
            command = TickCommand(
                cop=cop,
                cop_reference=tracker.cop_reference.copy(),
                com_reference=reference[:, 0].copy(),
                com_velocity_reference=reference[:, 1].copy(),
                com_height=com_height,
                omega=omega,
                contacts=contact_targets(t),
                support=support,
            )
            push = force(k)
            references[k] = reference
            measurement = step(command, push)
            if measurement.failure is not None:  # the tick's outcome is unknown: not logged
                self.failure = measurement.failure
                break
            times[k] = t
            coms[k] = x[:, 0]
            velocities[k] = x[:, 1]
            commands[k] = cop
            pushes[k] = push
            applied = measurement.cop
            cops[k] = applied if applied is not None else np.nan
            if record is not None:
                for key, value in record().items():
                    column = extras.get(key)
                    if column is None:
                        value = np.asarray(value)
                        column = extras[key] = np.zeros((self._n_ticks, *value.shape), value.dtype)
                    column[k] = value
            self._done = k + 1
            tracker.advance()
            x = _state(measurement)
            if measurement.fell:
                break
        if self._done > first:
            self._finish_block(first, self._done, phase)
        fell = measurement is not None and measurement.fell and self.failure is None
        return x, fell, measurement.time if fell else None

    def _finish_block(self, first: int, last: int, phase: int) -> None:
        """The period's per-period series, with what the derived series need (``run_log``)."""
        rows = self._rows
        rows["cop_reference"][first:last] = self.tracker.cop_reference
        rows["desired_cop"][first:last] = self.setup.plan.desired_cop(rows["time"][first])
        rows["phase"][first:last] = phase

    def log(self) -> dict[str, np.ndarray]:
        n = self._done
        out = {key: value[:n].copy() for key, value in self._rows.items()}
        for key in sorted(self._extras):
            out[key] = self._extras[key][:n].copy()
        return complete_log(self.setup, out)


def run(
    setup: ControllerSetup,
    plant: Plant | None = None,
    progress=None,
    closed_form: bool = True,
    keep_mpc_inputs: bool = False,
) -> RunResult:
    """Simulate the scenario of ``setup`` to its end, a fall, or an MPC failure.

    ``closed_form`` lets the LIPM run a period at a time (``app.lipm_loop``); ``keep_mpc_inputs``
    keeps each period's MPC problem data (for benchmarks and solver tests).
    """
    plant = plant if plant is not None else make_plant(setup)
    loop = _Loop(setup, plant, round(setup.scenario.duration / setup.scenario.timing.tau))
    mpc = build_mpc(setup)
    x = _state(plant.measure())
    start = time.perf_counter()
    if closed_form and isinstance(plant, LipmPlant):
        log, mpc_log, stop, fell, fall_time, kept = run_lipm(
            setup, plant, mpc, loop.schedule, x, progress, keep_mpc_inputs
        )
    else:
        log, mpc_log, stop, fell, fall_time, kept = _run_ticks(
            setup, loop, mpc, x, progress, keep_mpc_inputs
        )
    diverged = None
    if setup.scenario.plant.kind == "lipm":  # after a fall, the state after the fall's tick too
        after = (fall_time, _state(plant.measure())) if fell else None
        log["capture_point_margin"], diverged = divergence(setup, log, after)
    wall = time.perf_counter() - start
    log.update({key: np.asarray(value) for key, value in mpc_log.items()})
    log["mpc_failed"] = np.isnan(log["mpc_solve_us"])
    if diverged is not None:
        left = (
            f"diverged at t = {diverged:.3f} s: the capture point left the support "
            "polygon (with the CoP inside it, it cannot come back)"
        )
        stop = left if stop == "completed" else f"{left}; {stop}"
    return RunResult(
        setup=setup,
        log=log,
        completed=stop == "completed",
        fell=fell,
        fall_time=fall_time,
        stop_reason=stop,
        wall_time=wall,
        mpc_inputs=tuple(kept),
        diverged_time=diverged,
        failure=loop.failure,
    )


def _run_ticks(setup: ControllerSetup, loop: _Loop, mpc, x, progress, keep_mpc_inputs):
    """The loop for any plant, stepped tick by tick."""
    timing = setup.scenario.timing
    tracker = loop.tracker
    tracker.reset(x, x[:, 0])
    n_ticks = round(setup.scenario.duration / timing.tau)
    per = timing.ticks_per_mpc
    periods = -(-n_ticks // per)
    horizons = RunHorizons(setup, periods)
    mpc_log: dict[str, list] = {"mpc_time": [], "mpc_solve_us": [], "mpc_relaxed": []}
    stop, fell, fall_time = "completed", False, None
    zero_velocity = np.zeros((timing.horizon, 2))
    kept: list[MpcInput] = []
    for k in range(periods):
        first = k * per
        t = first * timing.tau
        polygons = horizons.polygons(k)
        data = MpcInput(
            state=x,
            reference_state=tracker.reference,
            polygons=polygons,
            terminal_polygon=polygons[-1],
            desired_cop=horizons.desired_cop(k),
            desired_com=horizons.desired_com(k),
            desired_com_velocity=zero_velocity,
        )
        mpc_log["mpc_time"].append(t)
        if keep_mpc_inputs:
            kept.append(data)
        try:
            solution = mpc.solve(data)
        except (MpcInfeasible, SolverError) as exc:
            mpc_log["mpc_solve_us"].append(np.nan)
            mpc_log["mpc_relaxed"].append(False)
            stop = f"MPC failed at t = {t:.3f} s ({exc.status})"
            break
        mpc_log["mpc_solve_us"].append(solution.solve_time_us)
        mpc_log["mpc_relaxed"].append(solution.relaxed)
        tracker.reset(solution.initial_reference, solution.cop_reference[0])
        last = min(first + per, n_ticks)
        x, fell, fall_time = loop.tick_by_tick(x, first, last, int(horizons.phases[k]))
        if progress is not None:
            progress(last, n_ticks)
        if loop.failure is not None:
            stop = loop.failure
            break
        if fell:
            stop = f"fell at t = {fall_time:.3f} s"
            break
    return loop.log(), mpc_log, stop, fell, fall_time, kept
