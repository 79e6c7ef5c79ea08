"""The Python entry point: load a scenario, override fields, run it, read its summary and log.

>>> from humanoid_rmpc import api
>>> scenario = api.load("paper_s2_uncertainty", overrides={"mpc.scheme": "ol"}, duration=3.0)
>>> run = api.simulate(scenario)
>>> run.summary["completed"], run.exit_code   # the CLI's summary JSON and exit code
(True, 0)
>>> run.log["cop"].shape                       # (ticks, 2) [m]; keys: runner.TICK_SERIES
(600, 2)

``load`` takes a shipped scenario's name (``api.shipped()``) or a path, and validates exactly
like ``humanoid-rmpc run``: ``overrides`` are ``--set`` (a mapping of dotted field paths to
values, or ``"key.path=value"`` strings), ``seed`` is ``--seed``, ``duration`` is ``--duration``,
``scheme`` / ``plant`` are ``--scheme`` / ``--plant``. Bad input raises
:class:`~humanoid_rmpc.errors.ScenarioError` with the CLI's one-line message.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from humanoid_rmpc.scenario.library import ShippedScenario, resolve
from humanoid_rmpc.scenario.library import shipped as _shipped
from humanoid_rmpc.scenario.overrides import Path as FieldPath
from humanoid_rmpc.scenario.overrides import parse_override, parse_path
from humanoid_rmpc.scenario.schema import Scenario, load_scenario

__all__ = ["Run", "Scenario", "load", "shipped", "simulate"]


@dataclass(frozen=True)
class Run:
    """A finished run."""

    scenario: Scenario
    summary: dict  # the summary JSON (strict: null where a value does not exist or is not finite)
    log: dict[str, np.ndarray]  # per-tick series (time [s], com, cop, capture_point, … [m])
    exit_code: int  # as the CLI's: 0 completed with the CoP in 𝒫, 1 failed
    result: Any  # the runner's RunResult (the setup: ω, margins, plan, tightened polygons)


def shipped() -> list[ShippedScenario]:
    """The scenarios in ``scenarios/``: name, description, path."""
    return _shipped()


def _overrides(overrides: Mapping[str, Any] | Iterable[str]) -> list[tuple[FieldPath, Any]]:
    if isinstance(overrides, Mapping):
        return [(parse_path(key, "overrides"), _toml(value)) for key, value in overrides.items()]
    if isinstance(overrides, str):
        overrides = [overrides]
    return [parse_override(text) for text in overrides]


def _toml(value: Any) -> Any:
    """A Python value as the parsed TOML holds it (tuples and arrays become lists)."""
    if isinstance(value, tuple | list | np.ndarray):
        return [_toml(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def load(
    scenario: str | Path,
    overrides: Mapping[str, Any] | Iterable[str] = (),
    *,
    seed: int | None = None,
    duration: float | None = None,
    scheme: str | None = None,
    plant: str | None = None,
) -> Scenario:
    """A validated scenario from a shipped name or a path, with its fields overridden."""
    changes = _overrides(overrides)
    if duration is not None:
        changes.append((("duration_s",), _toml(duration)))
    out = load_scenario(resolve(scenario), changes, seed=seed)
    return out.with_overrides(scheme, plant)


def simulate(scenario: Scenario, progress: bool = False) -> Run:
    """Run a scenario to its end, a fall or a failure (what ``humanoid-rmpc run`` does)."""
    from humanoid_rmpc.app.controller import build_setup
    from humanoid_rmpc.app.progress import progress_bar
    from humanoid_rmpc.app.runner import run
    from humanoid_rmpc.app.summary import exit_code, summarize

    setup = build_setup(scenario)
    with progress_bar(scenario.duration, enabled=progress) as bar:
        result = run(setup, progress=bar)
    summary = summarize(result)
    return Run(scenario, summary, result.log, exit_code(summary), result)
