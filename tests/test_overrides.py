"""Field overrides applied to a scenario before validation."""

from pathlib import Path

import pytest

from humanoid_rmpc.errors import ScenarioError
from humanoid_rmpc.scenario.overrides import apply_overrides, parse_override
from humanoid_rmpc.scenario.schema import load_scenario, read_scenario_data

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def test_overrides_reach_the_validated_scenario():
    path = SCENARIOS / "walk_forward.toml"
    base = load_scenario(path)
    changed = load_scenario(
        path,
        [
            parse_override("uncertainty.push_max_n=20"),
            parse_override("mpc.scheme=ol"),
            parse_override("disturbance[0].seed=4"),
        ],
    )
    assert changed.uncertainty.push_max == 20.0
    assert changed.mpc.scheme == "ol"
    assert changed.disturbances[0].seed == 4
    assert base.disturbances[0].seed != 4 or base.uncertainty.push_max != 20.0
    # the file's own data is not modified
    assert read_scenario_data(path) == read_scenario_data(path)
    assert load_scenario(path).uncertainty.push_max == base.uncertainty.push_max


def test_an_overridden_value_is_validated_like_the_file():
    path = SCENARIOS / "walk_forward.toml"
    with pytest.raises(ScenarioError, match=r"^timing\.horizon: must be an integer in \[1, 100\]"):
        load_scenario(path, [parse_override("timing.horizon=0")])
    with pytest.raises(ScenarioError, match=r"^mpc\.schme: unknown key"):
        load_scenario(path, [parse_override("mpc.schme=ol")])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("no_equals_sign", r"^--set: key\.path=value"),
        ("a..b=1", r"^--set: a dotted field path"),
        ("a.b=[1, ", r"^--set: a TOML value"),
    ],
)
def test_malformed_overrides_are_one_line_errors(text, message):
    with pytest.raises(ScenarioError, match=message):
        parse_override(text)


def test_an_array_element_must_exist():
    data = {"disturbance": [{"seed": 1}]}
    with pytest.raises(ScenarioError, match=r"^disturbance\[3\]: no such element"):
        apply_overrides(data, [parse_override("disturbance[3].seed=2")])
    assert apply_overrides(data, [parse_override("disturbance[0].seed=2")]) == {
        "disturbance": [{"seed": 2}]
    }


def test_another_mpc_period_is_not_refused_for_adaptation_fields_left_unused():
    """[plan.adapt]'s inserted-step durations must be multiples of T only when adaptation is on:
    paper_s3_walk at T = 0.2 s (adaptation off, its defaults of 0.1 s unused) loads and runs;
    walk_push_stepping (adaptation on) at T = 0.2 s is refused, naming the field."""
    from humanoid_rmpc import api

    run = api.simulate(api.load("paper_s3_walk", {"timing.mpc_period_s": 0.2}, duration=2.0))
    assert run.summary["completed"] and run.summary["mpc_solves"] == 10
    with pytest.raises(ScenarioError, match=r"^plan\.adapt\.step_double_support_s: "):
        api.load("walk_push_stepping", {"timing.mpc_period_s": 0.2}, plant="lipm")
