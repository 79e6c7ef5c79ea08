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

An observer (:class:`~humanoid_rmpc.app.observer.RunObserver`: the live viewer, the live Rerun
stream) watches the run: it may add a push of its own to the log (the viewer's mouse drag, which
MuJoCo applies itself), sees every tick and every period, and may stop the run. An observer that
needs the ticks (the viewer) makes the LIPM run tick by tick; one that only watches periods (the
stream) gets the closed-form LIPM run's periods as soon as the run is computed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from humanoid_rmpc.app.controller import ControllerSetup, build_mpc, force_prediction
from humanoid_rmpc.app.divergence import divergence
from humanoid_rmpc.app.horizon import RunHorizons, predicted_offset
from humanoid_rmpc.app.lipm_loop import run_lipm
from humanoid_rmpc.app.observer import RunObserver
from humanoid_rmpc.app.plants import make_plant
from humanoid_rmpc.app.run_log import MPC_SERIES, RECORDED, TICK_SERIES, complete_log, period_rows
from humanoid_rmpc.app.stepping_loop import Adaptation, run_stepping
from humanoid_rmpc.control.mpc import MpcInfeasible, MpcInput
from humanoid_rmpc.control.tracking import TrackingController
from humanoid_rmpc.errors import SolverError
from humanoid_rmpc.sim.disturbance import DisturbanceSchedule
from humanoid_rmpc.sim.lipm_plant import LipmPlant
from humanoid_rmpc.sim.plant import Measurement, Plant, TickCommand

__all__ = ["MPC_SERIES", "TICK_SERIES", "RunResult", "make_plant", "run"]


@dataclass(frozen=True)
class RunResult:
    setup: ControllerSetup
    log: dict[str, np.ndarray]  # TICK_SERIES, mpc_* per MPC period, and plant extras
    completed: bool  # ran the whole duration and did not fail
    fell: bool
    fall_time: float | None  # [s]
    stop_reason: str
    wall_time: float  # [s]
    # every period's MpcInput, when run(..., keep_mpc_inputs=True); with footstep adaptation
    # (t, x, x_ref, decision) per period (the QP then depends on the plan as it was)
    mpc_inputs: tuple = ()
    diverged_time: float | None = None  # [s] LIPM: the capture point left for good (see above)
    failure: str | None = None  # the simulation itself failed (MuJoCo blew up), from the plant
    adaptation: Adaptation | None = None  # what footstep adaptation did ([plan.adapt])


def _state(m: Measurement) -> np.ndarray:
    """x = [[c_x, ċ_x], [c_y, ċ_y]] of a measurement."""
    (cx, cy), (vx, vy) = m.com[:2].tolist(), m.com_velocity[:2].tolist()
    return np.array([[cx, vx], [cy, vy]])


class _Loop:
    """One run's mutable state; ``run`` below is the only entry point.

    The per-tick log is written into arrays allocated once for the whole run (a row per tick,
    the plant's own record included), trimmed to the ticks that ran by :meth:`log`."""

    def __init__(self, setup: ControllerSetup, plant: Plant, observer: RunObserver) -> None:
        s = setup.scenario
        self.setup, self.plant, self.observer = setup, plant, observer
        self.stopped = False  # the observer asked to stop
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
        self.plan = setup.plan  # contact targets and supports (an adaptive plan changes it)
        self.beyond_w = False  # this period left the planned footsteps' QP (footstep adaptation)
        self.n_ticks = n_ticks = round(s.duration / s.timing.tau)
        self.periods = -(-n_ticks // s.timing.ticks_per_mpc)  # the last one may be short
        keys = (*RECORDED, "cop_reference", "desired_cop", "phase")
        self._rows = {key: np.zeros((n_ticks, *TICK_SERIES[key])) for key in keys}
        self._rows["phase"] = np.zeros(n_ticks, dtype=int)
        # the plant's own per-tick record (``record_columns``/``record``), allocated once
        columns = getattr(plant, "record_columns", None)
        self._extras: dict[str, np.ndarray] = columns(n_ticks) if columns is not None else {}
        self._done = 0  # ticks logged
        self._block = (0, 0)  # the ticks of the last period that logged any

    def tick_by_tick(self, x: np.ndarray, first: int, last: int, phase: int):
        """Step the plant one tick at a time; returns (x, fell, fall_time)."""
        setup, tracker, omega, observer = self.setup, self.tracker, self.setup.omega, self.observer
        support = self.plan.phases[phase].polygon
        com_height = setup.scenario.robot.com_height
        rows = self._rows
        times, coms, velocities = rows["time"], rows["com"], rows["com_velocity"]
        commands, pushes, cops, references = (
            rows["cop_command"],
            rows["push"],
            rows["cop"],
            rows["reference"],
        )
        record = getattr(self.plant, "record", None)
        contact_targets, force, step = (
            self.plan.contact_targets,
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
                beyond_w=self.beyond_w,
            )
            push = force(k)
            other = observer.external_push()  # applied by the simulator itself (see run)
            references[k] = reference
            measurement = step(command, push)
            if measurement.failure is not None:  # the tick's outcome is unknown: not logged
                self.failure = measurement.failure
                break
            times[k] = t
            coms[k] = x[:, 0]
            velocities[k] = x[:, 1]
            commands[k] = cop
            pushes[k] = push if other is None else push + other
            applied = measurement.cop
            cops[k] = applied if applied is not None else np.nan
            if record is not None:
                record(k)
            self._done = k + 1
            tracker.advance()
            x = _state(measurement)
            if measurement.fell:
                break
            if not observer.tick(phase, measurement, pushes[k]):
                self.stopped = True
                break
        if self._done > first:
            self._finish_block(first, self._done, phase)
        fell = measurement is not None and measurement.fell and self.failure is None
        return x, fell, measurement.time if fell else None

    def _finish_block(self, first: int, last: int, phase: int) -> None:
        """The period's per-period series, with what the derived series need (``run_log``)."""
        rows = self._rows
        rows["cop_reference"][first:last] = self.tracker.cop_reference
        rows["desired_cop"][first:last] = self.plan.desired_cop(rows["time"][first])
        rows["phase"][first:last] = phase
        self._block = (first, last)

    def period(self, x: np.ndarray, first: int, last: int, phase: int, mpc_log: dict):
        """One MPC period's ticks, shown to the observer; returns (x, fell, fall_time, ended):
        ``ended`` None to go on, else the stop reason ("" when the observer stopped the run)."""
        x, fell, fall_time = self.tick_by_tick(x, first, last, phase)
        rows = self.period_rows(first) if type(self.observer) is not RunObserver else None
        if rows is not None:
            self.observer.period(rows, {key: value[-1] for key, value in mpc_log.items()})
        if self.failure is not None:
            return x, fell, fall_time, self.failure
        if fell:
            return x, fell, fall_time, f"fell at t = {fall_time:.3f} s"
        return x, fell, fall_time, "" if self.stopped else None

    def period_rows(self, first: int) -> dict[str, np.ndarray] | None:
        """A copy of the rows of the period that started at tick ``first`` with its derived
        series (for an observer), or None when that period logged no tick."""
        start, end = self._block
        if start != first or end == start:
            return None
        out = {key: value[start:end].copy() for key, value in self._rows.items()}
        for key, value in self._extras.items():
            out[key] = value[start:end].copy()
        return complete_log(self.setup, out)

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
    observer: RunObserver | None = None,
) -> RunResult:
    """Simulate the scenario of ``setup`` to its end, a fall, or an MPC failure (or until the
    ``observer`` stops it).

    ``closed_form`` lets the LIPM run a period at a time (``app.lipm_loop``); ``keep_mpc_inputs``
    keeps each period's MPC problem data (for benchmarks and solver tests).

    A push the ``observer`` reports (:meth:`RunObserver.external_push`: the viewer's drag, which
    MuJoCo applies through ``xfrc_applied``) is added to the tick's logged push only; the plant
    is not given it again, so it acts once, and the log holds it once.
    """
    plant = plant if plant is not None else make_plant(setup)
    observer = observer if observer is not None else RunObserver()
    loop = _Loop(setup, plant, observer)
    x = _state(plant.measure())
    start = time.perf_counter()
    adaptation = None
    if setup.scenario.plan.adapt.enabled:  # the plan changes during the run: tick by tick
        log, mpc_log, stop, fell, fall_time, kept, setup, adaptation = run_stepping(
            setup, loop, x, progress, keep_mpc_inputs
        )
    elif (
        closed_form
        and isinstance(plant, LipmPlant)
        and not plant.saturates
        and not observer.needs_ticks
        and setup.scenario.mpc.force_prediction == "none"
    ):
        mpc = build_mpc(setup)
        log, mpc_log, stop, fell, fall_time, kept = run_lipm(
            setup, plant, mpc, loop.schedule, x, progress, keep_mpc_inputs
        )
        _replay_periods(observer, log, mpc_log, setup.scenario.timing.ticks_per_mpc)
    else:
        mpc = build_mpc(setup)
        log, mpc_log, stop, fell, fall_time, kept = _run_ticks(
            setup, loop, mpc, x, progress, keep_mpc_inputs
        )
    diverged = None
    if setup.scenario.plant.kind == "lipm":  # after a fall, the state after the fall's tick too
        after = (fall_time, _state(plant.measure())) if fell else None
        log["capture_point_margin"], diverged = divergence(setup, log, after)
    if loop.stopped:
        when = log["time"][-1] + setup.scenario.timing.tau  # [s]
        stop = f"stopped at t = {when:.3f} s ({observer.stop_reason})"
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
        adaptation=adaptation,
    )


def _replay_periods(observer: RunObserver, log: dict, mpc_log: dict, per: int) -> None:
    """Hand a closed-form run's periods to ``observer`` one by one, as the tick path does."""
    if type(observer) is RunObserver:
        return
    ticks = len(log["time"])
    tick_keys = [key for key, value in log.items() if len(value) == ticks]
    for k in range(len(mpc_log["mpc_time"])):
        rows = {key: log[key][k * per : (k + 1) * per] for key in tick_keys}
        if len(rows["time"]):
            observer.period(rows, {key: value[k] for key, value in mpc_log.items()})


def _run_ticks(setup: ControllerSetup, loop: _Loop, mpc, x, progress, keep_mpc_inputs):
    """The loop for any plant, stepped tick by tick."""
    timing = setup.scenario.timing
    tracker = loop.tracker
    tracker.reset(x, x[:, 0])
    n_ticks, periods, per = loop.n_ticks, loop.periods, timing.ticks_per_mpc
    horizons = RunHorizons(setup, periods)
    predict = force_prediction(setup)
    mpc_log: dict[str, list] = {key: [] for key in MPC_SERIES}
    stop, fell, fall_time = "completed", False, None
    kept: list[MpcInput] = []
    for k in range(periods):
        first = k * per
        t = first * timing.tau
        offset = predicted_offset(predict, loop.plant, t)
        data = horizons.mpc_input(k, x, tracker.reference, offset)
        mpc_log["mpc_time"].append(t)
        if keep_mpc_inputs:
            kept.append(data)
        try:
            solution = mpc.solve(data)
        except (MpcInfeasible, SolverError) as exc:
            period_rows(mpc_log, None, setup.omega, timing.horizon)
            stop = f"MPC failed at t = {t:.3f} s ({exc.status})"
            break
        period_rows(mpc_log, solution, setup.omega, timing.horizon)
        tracker.reset(
            solution.initial_reference, solution.cop_reference[0], solution.applied_offset
        )
        last = min(first + per, n_ticks)
        x, fell, fall_time, ended = loop.period(x, first, last, int(horizons.phases[k]), mpc_log)
        if progress is not None:
            progress(last, n_ticks)
        if ended is not None:
            stop = ended or stop
            break
    return loop.log(), mpc_log, stop, fell, fall_time, kept
