"""The closed loop: MPC every T, tracking law (10) every τ, the plant, and the run's log.

Order inside one tick k (time t = kτ): measure x; every T solve the MPC from (x, propagated
x_ref) and reset the reference to (x_ref^0, p_ref^0); send p = p_ref + K(x − x_ref) with the
plan's contact targets and the push f(k) to the plant; advance the reference by (9).

The LIPM plant evolves a whole MPC period in closed form (``LipmPlant.run_period``); any other
plant is stepped tick by tick. Both paths log the same quantities, and a test checks that they
agree on the LIPM.

An observer (:class:`~humanoid_rmpc.app.observer.RunObserver`: the live viewer, the live Rerun
stream) watches the run: it may add a push of its own to the log (the viewer's mouse drag, which
MuJoCo applies itself), sees every tick and every period, and may stop the run.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from humanoid_rmpc.app.controller import (
    ControllerSetup,
    build_mpc,
    horizon_desired,
    horizon_polygons,
)
from humanoid_rmpc.app.observer import RunObserver
from humanoid_rmpc.app.plants import make_plant
from humanoid_rmpc.control.mpc import MpcInfeasible, MpcInput, MpcSolution
from humanoid_rmpc.control.tracking import TrackingController
from humanoid_rmpc.errors import SolverError
from humanoid_rmpc.sim.disturbance import DisturbanceSchedule
from humanoid_rmpc.sim.plant import Measurement, Plant, TickCommand

# Per-tick series of a run's log, with their shapes per tick.
TICK_SERIES = {
    "time": (),  # [s]
    "com": (2,),  # [m]
    "com_velocity": (2,),  # [m/s]
    "capture_point": (2,),  # ξ [m]
    "cop": (2,),  # measured (humanoid) / applied (LIPM) CoP [m]
    "cop_command": (2,),  # tracking-law CoP p [m]
    "cop_reference": (2,),  # p_ref [m]
    "reference": (2, 2),  # x_ref per axis [c, ċ]
    "desired_cop": (2,),  # p_d [m]
    "support_margin": (),  # signed distance of the CoP to 𝒫 [m], > 0 inside
    "tube_gauge": (),  # gauge of x − x_ref w.r.t. Z [-], ≤ 1 inside the tube
    "push": (2,),  # [N] scheduled, plus any push an observer measured (the viewer's mouse)
    "phase": (),  # plan phase index
}
# Per MPC period (index mpc_time): the QP's solve time, whether (29) was relaxed, and its plan
# over the horizon: p_ref^0..N−1 and ξ_ref^0..N of the predicted x_ref^j (NaN when it failed).
MPC_SERIES = ("mpc_time", "mpc_solve_us", "mpc_relaxed", "mpc_cop_plan", "mpc_cp_plan")


@dataclass(frozen=True)
class RunResult:
    setup: ControllerSetup
    log: dict[str, np.ndarray]  # TICK_SERIES, mpc_* per MPC period, and plant extras
    completed: bool  # ran the whole duration
    fell: bool
    fall_time: float | None  # [s]
    stop_reason: str
    wall_time: float  # [s]
    mpc_inputs: tuple = ()  # every period's MpcInput, when run(..., keep_mpc_inputs=True)


def _state(m: Measurement) -> np.ndarray:
    return np.column_stack([m.com[:2], m.com_velocity[:2]])


class _Loop:
    """One run's mutable state; ``run`` below is the only entry point."""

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
        self.blocks: list[dict[str, np.ndarray]] = []

    def tick_by_tick(self, x: np.ndarray, first: int, last: int, phase: int):
        """Step the plant one tick at a time; returns (x, fell, fall_time)."""
        setup, tracker, omega = self.setup, self.tracker, self.setup.omega
        support = setup.plan.phases[phase].polygon
        rows = {key: [] for key in TICK_SERIES}
        record = getattr(self.plant, "tick_record", None)
        measurement = None
        for k in range(first, last):
            t = k * self.tau
            cop = tracker.cop(x)
            command = TickCommand(
                cop=cop,
                cop_reference=tracker.cop_reference.copy(),
                com_reference=tracker.reference[:, 0].copy(),
                com_velocity_reference=tracker.reference[:, 1].copy(),
                com_height=setup.scenario.robot.com_height,
                omega=omega,
                contacts=setup.plan.contact_targets(t),
                support=support,
            )
            push = self.schedule.force(k)
            other = self.observer.external_push()  # applied by the simulator itself
            rows["reference"].append(tracker.reference.copy())
            rows["time"].append(t)
            rows["com"].append(x[:, 0].copy())
            rows["com_velocity"].append(x[:, 1].copy())
            rows["cop_command"].append(cop)
            rows["push"].append(push if other is None else push + other)
            measurement = self.plant.step(command, push)
            applied = measurement.cop
            rows["cop"].append(applied if applied is not None else np.full(2, np.nan))
            if record is not None:
                for key, value in record().items():
                    rows.setdefault(key, []).append(value)
            tracker.advance()
            x = _state(measurement)
            if measurement.fell:
                break
            if not self.observer.tick(phase, measurement, rows["push"][-1]):
                self.stopped = True
                break
        self._finish_block(rows, phase)
        fell = measurement is not None and measurement.fell
        return x, fell, measurement.time if fell else None

    def closed_form(self, x: np.ndarray, first: int, last: int, phase: int):
        """The LIPM's whole period at once (same log as ``tick_by_tick``)."""
        tracker, plant = self.tracker, self.plant
        pushes = self.schedule.forces(first, last)
        support = self.setup.plan.phases[phase].polygon
        states, refs, cops, fall = plant.run_period(
            tracker.reference, tracker.cop_reference, tracker.gain, pushes, support
        )
        n = len(cops)
        rows = {
            "time": np.arange(first, first + n) * self.tau,
            "com": states[:, :, 0],
            "com_velocity": states[:, :, 1],
            "cop_command": cops,
            "cop": cops,
            "push": pushes[:n],
            "reference": refs,
        }
        tracker.reference = refs[-1] @ tracker.A.T + np.outer(tracker.cop_reference, tracker.B)
        self._finish_block(rows, phase)
        x = _state(plant.measure())
        return x, fall is not None, plant.time if fall is not None else None

    def _finish_block(self, rows: dict, phase: int) -> None:
        """Derived series of one period (same for both paths)."""
        setup = self.setup
        block = {key: np.asarray(value) for key, value in rows.items() if len(value)}
        n = len(block["time"])
        com, vel, ref = block["com"], block["com_velocity"], block["reference"]
        block["capture_point"] = com + vel / setup.omega
        block["cop_reference"] = np.tile(self.tracker.cop_reference, (n, 1))
        block["desired_cop"] = np.tile(setup.plan.desired_cop(block["time"][0]), (n, 1))
        cop = block["cop"]
        airborne = np.isnan(cop).any(axis=1)  # no foot on the ground: no CoP, counted as outside
        margin = np.full(n, -np.inf)
        if not airborne.all():
            margin[~airborne] = setup.plan.phases[phase].polygon.signed_distance(cop[~airborne])
        block["support_margin"] = margin
        errors = np.stack([com - ref[:, :, 0], vel - ref[:, :, 1]], axis=-1)
        block["tube_gauge"] = setup.margins.tube_gauges(errors)
        block["phase"] = np.full(n, phase)
        self.blocks.append(block)

    def log(self, mpc: dict[str, list]) -> dict[str, np.ndarray]:
        out = {}
        for key, shape in TICK_SERIES.items():
            parts = [b[key] for b in self.blocks]
            out[key] = np.concatenate(parts) if parts else np.zeros((0, *shape))
        extras = {key for b in self.blocks for key in b} - set(TICK_SERIES)
        for key in sorted(extras):
            out[key] = np.concatenate([b[key] for b in self.blocks if key in b])
        out.update({key: np.asarray(value) for key, value in mpc.items()})
        return out


def _plan_rows(mpc_log: dict[str, list], solution: MpcSolution | None, omega: float, N: int):
    """Append one period's MPC plan: p_ref^j (N, 2) and ξ_ref^j = c + ċ/ω (N + 1, 2) [m]."""
    if solution is None:
        mpc_log["mpc_cop_plan"].append(np.full((N, 2), np.nan))
        mpc_log["mpc_cp_plan"].append(np.full((N + 1, 2), np.nan))
        return
    mpc_log["mpc_cop_plan"].append(solution.cop_reference.copy())
    predicted = solution.predicted  # (N + 1, axis, [c, ċ])
    mpc_log["mpc_cp_plan"].append(predicted[:, :, 0] + predicted[:, :, 1] / omega)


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

    ``keep_mpc_inputs`` keeps each period's MPC problem data (for benchmarks and solver tests).
    """
    s = setup.scenario
    timing = s.timing
    plant = plant if plant is not None else make_plant(setup)
    observer = observer if observer is not None else RunObserver()
    loop = _Loop(setup, plant, observer)
    mpc = build_mpc(setup)
    tracker = loop.tracker
    x = _state(plant.measure())
    tracker.reset(x, x[:, 0])
    n_ticks = round(s.duration / timing.tau)
    per = timing.ticks_per_mpc
    batched = closed_form and hasattr(plant, "run_period") and not observer.needs_ticks
    mpc_log: dict[str, list] = {key: [] for key in MPC_SERIES}
    stop, fell, fall_time = "completed", False, None
    zero_velocity = np.zeros((timing.horizon, 2))
    kept: list[MpcInput] = []
    start = time.perf_counter()
    for first in range(0, n_ticks, per):
        t = first * timing.tau
        polygons, terminal = horizon_polygons(setup, t)
        desired_cop, desired_com = horizon_desired(setup, t)
        data = MpcInput(
            state=x,
            reference_state=tracker.reference,
            polygons=polygons,
            terminal_polygon=terminal,
            desired_cop=desired_cop,
            desired_com=desired_com,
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
            _plan_rows(mpc_log, None, setup.omega, timing.horizon)
            stop = f"MPC failed at t = {t:.3f} s ({exc.status})"
            break
        mpc_log["mpc_solve_us"].append(solution.solve_time_us)
        mpc_log["mpc_relaxed"].append(solution.relaxed)
        _plan_rows(mpc_log, solution, setup.omega, timing.horizon)
        tracker.reset(solution.initial_reference, solution.cop_reference[0])
        last = min(first + per, n_ticks)
        phase = setup.plan.phase_index(t)
        step = loop.closed_form if batched else loop.tick_by_tick
        x, fell, fall_time = step(x, first, last, phase)
        observer.period(loop.blocks[-1], {key: value[-1] for key, value in mpc_log.items()})
        if progress is not None:
            progress(last, n_ticks)
        if fell:
            stop = f"fell at t = {fall_time:.3f} s"
            break
        if loop.stopped:
            when = loop.blocks[-1]["time"][-1] + timing.tau  # [s]
            stop = f"stopped at t = {when:.3f} s ({observer.stop_reason})"
            break
    wall = time.perf_counter() - start
    log = loop.log(mpc_log)
    log["mpc_failed"] = np.isnan(log["mpc_solve_us"])
    return RunResult(
        setup=setup,
        log=log,
        completed=stop == "completed",
        fell=fell,
        fall_time=fall_time,
        stop_reason=stop,
        wall_time=wall,
        mpc_inputs=tuple(kept),
    )
