"""The runs of a campaign: every combination of the grid axes, times ``samples`` random draws.

A run is the base scenario with overrides, in this order: the campaign's ``[set]``, then the push
(a constant disturbance phase appended to the scenario's, and W designed for it if asked), then
the ``[axes]`` values. Each run's scenario is validated here, before anything runs, exactly as a
scenario file is (:func:`~humanoid_rmpc.scenario.schema.parse_scenario`); an error names the
campaign field the bad value came from.

The random draws of sample s come from ``default_rng([seed, s])``, whatever the grid point: the
runs of OL, CL and RCL see the same disturbance sequences, and a run's draws do not depend on how
many other runs the campaign has. A run's id is a hash of its overrides and axis values, so it is
the same on every machine and on every re-run of the same file.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from humanoid_rmpc.app.controller import build_setup
from humanoid_rmpc.campaign.spec import Axis, Campaign, Override
from humanoid_rmpc.errors import ScenarioError
from humanoid_rmpc.scenario.overrides import apply_overrides, path_name
from humanoid_rmpc.scenario.schema import Scenario, parse_scenario, read_scenario_data


@dataclass(frozen=True)
class RunSpec:
    run_id: str  # stable hash of the run's overrides and axis values
    index: int  # position in the campaign
    values: dict[str, Any]  # axis values and the push's derived columns
    base: dict  # the base scenario's TOML dict (with [set]), shared by all runs
    overrides: tuple[tuple[tuple, Any], ...]  # (path, value) applied to ``base``
    name: str  # the base scenario's name

    def scenario_data(self) -> dict:
        return apply_overrides(self.base, self.overrides)


@dataclass(frozen=True)
class CampaignRuns:
    base: Scenario  # the base scenario with [set]
    f_max: float  # [N] f_max (26)-(27) of the base scenario (its smallest support polygon)
    runs: tuple[RunSpec, ...]


def _attributed(exc: ScenarioError, overrides: list[Override]) -> ScenarioError:
    """The same error, naming the campaign field whose override the bad field came from."""
    for o in reversed(overrides):
        name = path_name(o.path)
        if exc.field == name or exc.field.startswith((name + ".", name + "[")):
            return ScenarioError(f"{o.origin} ({exc.field})", exc.value, exc.expected)
    return ScenarioError(f"scenario ({exc.field})", exc.value, exc.expected)


def _validated(data: dict, overrides: list[Override], name: str) -> tuple[dict, Scenario]:
    try:
        out = apply_overrides(data, [(o.path, o.value) for o in overrides])
        return out, parse_scenario(out, name=name)
    except ScenarioError as exc:
        raise _attributed(exc, overrides) from None


def _draw(axis: Axis, rng: np.random.Generator) -> Any:
    d = axis.random
    if d.kind == "uniform":
        return float(rng.uniform(d.values[0], d.values[1]))
    if d.kind == "integers":
        return int(rng.integers(d.values[0], d.values[1]))
    return d.values[int(rng.integers(len(d.values)))]


def _on_ticks(seconds: float, tau: float, least: int = 0) -> float:
    """``seconds`` rounded to the nearest multiple of the tick ``tau`` (at least ``least``)."""
    return round(max(least, round(seconds / tau)) * tau, 9)


def _push_overrides(values: dict, data: dict, duration: float, tau: float, f_max: float, unit: str):
    """The push's overrides and derived columns for one run. Its onset and duration are
    rounded to the tick τ (the plant applies a push tick by tick; a scenario's push times must
    lie on that grid), and the row holds the rounded values."""
    scale = f_max if unit == "f_max" else 1.0
    magnitude = values[f"push_magnitude_{unit}"] * scale  # [N]
    angle = math.radians(values["push_direction_deg"])
    onset = _on_ticks(values["push_onset_s"], tau)  # [s]
    length = _on_ticks(values["push_duration_s"], tau, least=1)  # [s]
    phase = {
        "kind": "constant",
        "start_s": onset,
        "end_s": onset + length,
        "force_n": [magnitude * math.cos(angle), magnitude * math.sin(angle)],
    }
    origin = "push"
    out = [Override(("disturbance",), [*data.get("disturbance", []), phase], origin)]
    if values["push_design_w"] == "per_push":
        u = {k: v for k, v in data.get("uncertainty", {}).items() if k not in ("w_x_m", "w_y_m")}
        u["push_max_n"] = magnitude
        out.append(Override(("uncertainty",), u, "push.design_w"))
    applied = max(0.0, min(onset + length, duration) - onset)  # [s] within the run
    derived = {
        "push_onset_s": onset,
        "push_duration_s": length,
        "push_magnitude_n": magnitude,
        "push_magnitude_f_max": magnitude / f_max,
        "push_impulse_ns": magnitude * applied,
    }
    return out, derived


def _run_id(overrides: list[Override], values: dict) -> str:
    text = json.dumps(
        {"overrides": [[list(o.path), o.value] for o in overrides], "values": values},
        sort_keys=True,
    )
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def expand(campaign: Campaign) -> CampaignRuns:
    """Every run of ``campaign``, validated; raises a one-line ScenarioError on a bad value."""
    name = campaign.scenario.stem
    base_data, base = _validated(read_scenario_data(campaign.scenario), list(campaign.fixed), name)
    try:
        f_max = build_setup(base).push_limit
    except ScenarioError as exc:
        raise _attributed(exc, list(campaign.fixed)) from None
    grid_axes = [a for a in campaign.axes if a.grid is not None]
    random_axes = campaign.random_axes
    runs: dict[str, RunSpec] = {}
    points = list(itertools.product(*(a.grid for a in grid_axes)))
    draws = []
    for s in range(campaign.samples):
        rng = np.random.default_rng([campaign.seed, s])
        draws.append({a.key: _draw(a, rng) for a in random_axes})
    index = 0
    for point in points:
        for drawn in draws:
            values = dict(zip((a.key for a in grid_axes), point, strict=True)) | drawn
            values = {a.key: values[a.key] for a in campaign.axes}  # the file's order
            overrides: list[Override] = []
            if campaign.push_unit is not None:
                push, derived = _push_overrides(
                    values, base_data, base.duration, base.timing.tau, f_max, campaign.push_unit
                )
                overrides += push
                values |= derived
            for axis in campaign.axes:
                if axis.path is not None:
                    overrides.append(Override(axis.path, values[axis.key], axis.origin))
            _validated(base_data, overrides, name)
            run_id = _run_id(overrides, values)
            if run_id not in runs:
                runs[run_id] = RunSpec(
                    run_id=run_id,
                    index=index,
                    values=values,
                    base=base_data,
                    overrides=tuple((o.path, o.value) for o in overrides),
                    name=base.name,
                )
                index += 1
    return CampaignRuns(base=base, f_max=f_max, runs=tuple(runs.values()))
