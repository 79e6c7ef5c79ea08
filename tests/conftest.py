"""Shared fixtures: scenario paths and a loader that applies overrides to a scenario file."""

from __future__ import annotations

import os
import tomllib
from pathlib import Path

import pytest

# Offscreen rendering (snapshot, video tests) through EGL, chosen before any test imports
# MuJoCo: its default GLFW needs a display, which CI does not have.
os.environ.setdefault("MUJOCO_GL", "egl")

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


def _load(name: str) -> dict:
    return tomllib.loads((SCENARIOS / f"{name}.toml").read_text(encoding="utf-8"))


@pytest.fixture
def scenario_data():
    """Parsed TOML of a shipped scenario, as a dict the test may modify."""
    return _load


def lipm_walk_data(load, scheme: str = "rcl", **adapt) -> dict:
    """walk_forward on the LIPM, W for 20 N (wider tightened soles than the file's 35.6 N), no
    pushes, footstep adaptation on with ``adapt``'s fields (``load``: ``scenario_data``)."""
    data = load("walk_forward")
    data["plant"] = {"kind": "lipm"}
    data["mpc"]["scheme"] = scheme
    data["uncertainty"]["push_max_n"] = 20.0
    data["disturbance"] = []
    data["plan"]["adapt"] = {"enabled": True, **adapt}
    return data


@pytest.fixture(scope="session")
def lipm_walk_inputs():
    """The MPC inputs of :func:`lipm_walk_data`'s undisturbed walk with fixed footsteps, per
    period (RCL)."""
    from humanoid_rmpc.app.controller import build_setup
    from humanoid_rmpc.app.runner import run
    from humanoid_rmpc.scenario.schema import parse_scenario

    data = lipm_walk_data(_load)
    data["plan"]["adapt"] = {"enabled": False}
    return run(build_setup(parse_scenario(data)), keep_mpc_inputs=True).mpc_inputs


@pytest.fixture(scope="session")
def pushed_standing():
    """1.3 s of ``push_recovery_standing`` on the full body (RCL): standing on both feet, a
    45 N pulse along +x from 1.0 to 1.2 s. Shared by the picture and recording tests."""
    from dataclasses import replace

    from humanoid_rmpc.app.controller import build_setup
    from humanoid_rmpc.app.runner import run
    from humanoid_rmpc.scenario.schema import load_scenario

    scenario = replace(load_scenario(SCENARIOS / "push_recovery_standing.toml"), duration=1.3)
    return run(build_setup(scenario))
