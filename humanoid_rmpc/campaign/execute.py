"""One run of a campaign, on a worker: scenario → setup → closed loop → summary → one table row.

The run's scenario was validated when the campaign was expanded; here it is parsed again (the
worker may be another machine) and built — once per distinct controller in this process
(:mod:`humanoid_rmpc.campaign.setups`), the runs that share it reusing it. A setup the
theory refuses — a W for which 𝒫 ⊖ 𝒩 ⊖ KZ (19) is empty, e.g. W designed for a push beyond
f_max — is an outcome, not an error: the row says ``status = "rejected"`` with the message,
and the run counts as not survived (no controller exists for it). Anything else that raises
propagates, so that the executor can retry the run once and then record an error row
(:func:`error_row`).
"""

from __future__ import annotations

import json
import os
import time
from collections import deque
from collections.abc import Callable
from typing import Any

import numpy as np

from humanoid_rmpc import __version__
from humanoid_rmpc.app.runner import run
from humanoid_rmpc.app.summary import exit_code, summarize
from humanoid_rmpc.campaign.grid import RunSpec
from humanoid_rmpc.campaign.setups import SetupCache
from humanoid_rmpc.errors import ScenarioError
from humanoid_rmpc.scenario.schema import Scenario, parse_scenario

# Test-only fault injection, read by the executors in the submitting process and passed with each
# run: "exit:<run_id>" ends the worker process (os._exit) when it starts that run,
# "raise:<run_id>" makes the run raise; several comma-separated. Unset in normal use.
FAULT_ENV = "HUMANOID_RMPC_CAMPAIGN_FAULT"

MAX_ATTEMPTS = 2  # a failed run is retried once
OnRow = Callable[[dict], None]
SETUPS = SetupCache()  # this process's setups, shared by its runs (campaign/setups.py)

# Columns every row has, after the run id and the axis values (store.py types them).
OUTCOME_COLUMNS = (
    "scenario",
    "scheme",
    "plant",
    "status",  # "ran" | "rejected" (the setup refused W) | "error" (raised / worker died twice)
    "survived",  # ran, completed, no fall, CoP inside 𝒫 at every tick (the CLI's exit code 0)
    "completed",
    "fell",
    "fall_time_s",
    "stop_reason",
    "cop_min_margin_m",
    "cop_inside",
    "tube_max_gauge",
    "mpc_solves",
    "mpc_relaxed",
    "mpc_failures",
    "wbc_failures",
    "push_max_n",
    "f_max_n",
    "duration_s",
    "disturbance_seeds",
    "plant_seed",
    "message",
    "attempts",
    "wall_s",
    "version",
)


def faults() -> str:
    return os.environ.get(FAULT_ENV, "")


def _fault(run_id: str, fault: str) -> None:
    for item in filter(None, fault.split(",")):
        mode, _, target = item.partition(":")
        if target == run_id:
            if mode == "exit":
                os._exit(17)
            if mode == "raise":
                raise RuntimeError(f"fault injected into run {run_id}")


def _seeds(scenario: Scenario) -> str:
    return json.dumps([d.seed for d in scenario.disturbances if d.kind != "constant"])


def _row(spec: RunSpec, scenario: Scenario, **outcome: Any) -> dict:
    row = {"run_id": spec.run_id, "index": spec.index, **spec.values}
    row |= dict.fromkeys(OUTCOME_COLUMNS)
    row |= {
        "scenario": scenario.name,
        "scheme": scenario.mpc.scheme,
        "plant": scenario.plant.kind,
        "duration_s": scenario.duration,
        "disturbance_seeds": _seeds(scenario),
        "plant_seed": scenario.plant.seed,
        "attempts": 1,
        "version": __version__,
    }
    row |= outcome
    return row


def _field(summary: dict, dotted: str) -> Any:
    value: Any = summary
    for part in dotted.split("."):
        value = value.get(part) if isinstance(value, dict) else None
    return json.dumps(value) if isinstance(value, list | dict) else value


def run_one(spec: RunSpec, record: tuple[str, ...] = (), fault: str = "") -> dict:
    """Simulate one run; returns its row (see OUTCOME_COLUMNS)."""
    _fault(spec.run_id, fault)
    start = time.perf_counter()
    scenario = parse_scenario(spec.scenario_data(), name=spec.name)
    try:
        setup = SETUPS.setup(scenario)
    except ScenarioError as exc:
        return _row(
            spec,
            scenario,
            status="rejected",
            survived=False,
            completed=False,
            fell=False,
            stop_reason="rejected",
            message=str(exc),
            wall_s=time.perf_counter() - start,
        )
    summary = summarize(run(setup))
    row = _row(
        spec,
        scenario,
        status="ran",
        survived=exit_code(summary) == 0,
        completed=summary["completed"],
        fell=summary["fell"],
        fall_time_s=summary["fall_time_s"],
        stop_reason=summary["stop_reason"],
        cop_min_margin_m=summary["cop_min_margin_m"],
        cop_inside=summary["cop_inside"],
        tube_max_gauge=summary["tube_max_gauge"],
        mpc_solves=summary["mpc_solves"],
        mpc_relaxed=summary["mpc_relaxed"],
        mpc_failures=summary["mpc_failures"],
        wbc_failures=summary.get("wbc_failures"),
        push_max_n=summary["pushes"]["max_n"],
        f_max_n=summary["margins"]["f_max_n"],
        wall_s=time.perf_counter() - start,
    )
    for field in record:
        row[f"summary.{field}"] = _field(summary, field)
    return {k: (float(v) if isinstance(v, np.floating) else v) for k, v in row.items()}


def error_row(spec: RunSpec, message: str, attempts: int) -> dict:
    """The row of a run that raised (or killed its worker) on every attempt."""
    scenario = parse_scenario(spec.scenario_data(), name=spec.name)
    return _row(
        spec,
        scenario,
        status="error",
        survived=False,
        stop_reason="error",
        message=message.splitlines()[0][:500] if message else "error",
        attempts=attempts,
    )


def failure_message(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


def run_batch(specs: list[RunSpec], record: tuple[str, ...] = (), fault: str = "") -> list:
    """Several runs in one task: [(row, None) or (None, message)] per run, in order; a run that
    raises does not stop the others."""
    out = []
    for spec in specs:
        try:
            out.append((run_one(spec, record, fault), None))
        except Exception as exc:
            out.append((None, failure_message(exc)))
    return out


class BatchSizer:
    """How many runs one task holds so that it simulates about ``target_s``, from the wall times
    of the last 50 runs (one run per task until a time is known; ``most`` at most)."""

    def __init__(self, target_s: float, most: int = 64) -> None:
        self.target_s, self.most = target_s, most
        self.walls: deque[float] = deque(maxlen=50)  # [s]

    def add(self, wall_s: float | None) -> None:
        self.walls.append(wall_s or 0.0)

    def size(self) -> int:
        if not self.walls:
            return 1
        mean = sum(self.walls) / len(self.walls)
        return max(1, min(self.most, int(self.target_s / max(mean, 1e-3))))


class Attempts:
    """Counts each run's attempts; records the error row once they are used up."""

    def __init__(self, on_row: OnRow) -> None:
        self.on_row = on_row
        self.failures: dict[str, int] = {}
        self.rows = 0  # rows handed to on_row
        self._seen = 0

    def finished(self, spec: RunSpec, row: dict) -> None:
        row["attempts"] = self.failures.get(spec.run_id, 0) + 1
        self.rows += 1
        self.on_row(row)

    def progress(self) -> bool:
        """Whether any row was recorded since the last call."""
        seen, self._seen = self._seen, self.rows
        return self.rows > seen

    def failed(self, spec: RunSpec, message: str) -> bool:
        """Count a failure; True if the run is to be tried again."""
        n = self.failures.get(spec.run_id, 0) + 1
        self.failures[spec.run_id] = n
        if n < MAX_ATTEMPTS:
            return True
        self.rows += 1
        self.on_row(error_row(spec, message, n))
        return False
