"""The Python API: the README's example runs as printed, and load() is the CLI's loader."""

from __future__ import annotations

import doctest
import re
from pathlib import Path

import numpy as np
import pytest

from humanoid_rmpc import api
from humanoid_rmpc.errors import ScenarioError

ROOT = Path(__file__).resolve().parents[1]


def _readme_example() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text[text.index("## Python API") :]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_the_readme_example_runs_and_says_what_it_prints(capsys):
    namespace: dict = {}
    exec(compile(_readme_example(), "README.md", "exec"), namespace)
    run = namespace["run"]
    printed = capsys.readouterr().out.splitlines()
    assert printed[0].startswith("1 diverged at t = 1.920 s")  # as the comment says
    # Scenario 2 with CL-MPC: the CoP stays in the foot (𝒫 = [-0.07, 0.07] m) while the CP runs off.
    cop, cp = run.log["cop"], run.log["capture_point"]
    assert cop.shape == (len(run.log["time"]), 2) and np.all(np.abs(cop[:, 1]) <= 0.07 + 1e-6)
    assert cp[-1, 1] > 0.07 + 0.4  # far outside, and then stopped by divergence_m (0.5 m)
    assert run.exit_code == 1 and run.summary["cop_inside"] and run.summary["fell"]


def test_the_module_docstring_example():
    assert doctest.testmod(api, raise_on_error=False).failed == 0


def test_load_takes_a_name_or_a_path_and_overrides_as_mapping_or_strings():
    by_name = api.load("walk_forward", {"uncertainty.push_max_n": 20, "plan.walk.steps": 4})
    by_path = api.load(
        ROOT / "scenarios" / "walk_forward.toml",
        ["uncertainty.push_max_n=20", "plan.walk.steps=4"],
    )
    assert by_name == by_path.__class__(**{**by_path.__dict__, "source": by_name.source})
    assert by_name.uncertainty.push_max == 20.0 and len(by_name.plan.phases) == 1 + 2 * 5
    assert {s.name for s in api.shipped()} >= {"walk_forward", "paper_s1_shift"}


def test_load_refuses_bad_input_with_the_cli_message():
    with pytest.raises(
        ScenarioError, match=r"^uncertainty\.push_max_n: must be in \[0, 100000\] N"
    ):
        api.load("walk_forward", {"uncertainty.push_max_n": -1.0})
    with pytest.raises(
        ScenarioError, match=r"^plan\.walk\.stride_m\[0\]: expected a finite number"
    ):
        api.load("walk_forward", {"plan.walk.stride_m": (float("nan"), 0.0)})
    with pytest.raises(ScenarioError, match=r"^--scheme"):
        api.load("walk_forward", scheme="mpc")
