"""The scenario's robot constants, filled in from the named robot's model and checked against it.

``robot.mass_kg``, ``robot.com_height_m``, ``robot.foot_length_m`` / ``foot_width_m`` and
``plant.fall_base_height_m`` may be left out of a scenario: they are then the model's
(:mod:`humanoid_rmpc.robot.dimensions`), so ω, k, KZ, W_max and f_max follow from the robot.
On the full body a value that is given must agree with the model (the LIPM of another robot
would be controlling this one); a disagreement is a one-line :class:`ScenarioError` naming the
field. On the LIPM plant (7) the point mass is the plant: a value given is its constant, as in the
paper's scenarios (Table I) — only those left out come from the model, which is then loaded.
"""

from __future__ import annotations

from dataclasses import replace

from humanoid_rmpc.errors import ModelError, ScenarioError
from humanoid_rmpc.robot.dimensions import robot_dimensions
from humanoid_rmpc.scenario.schema import Scenario

MASS_TOLERANCE = 0.01  # [-] relative
COM_HEIGHT_TOLERANCE = 0.005  # [m]
FOOT_TOLERANCE = 1e-3  # [m]


def resolve_robot(scenario: Scenario) -> Scenario:
    """``scenario`` with every robot constant left out taken from the model of
    ``robot.model``, every one given checked against it on the full body."""
    r = scenario.robot
    full_body = scenario.plant.kind == "humanoid"
    attributes = ("mass", "com_height", "foot_length", "foot_width")
    if not full_body and all(getattr(r, a) is not None for a in attributes):
        return scenario  # the LIPM's own constants, nothing to take from the model
    try:
        dims = robot_dimensions(r.model)
    except ModelError as exc:
        raise ScenarioError("robot.model", r.model, f"a loadable robot model ({exc})") from None
    name = r.model
    checks = (
        ("mass", "mass_kg", dims.mass, MASS_TOLERANCE * dims.mass, "kg", "mass"),
        ("com_height", "com_height_m", dims.com_height, COM_HEIGHT_TOLERANCE, "m", "CoM height"),
        ("foot_length", "foot_length_m", dims.sole_length, FOOT_TOLERANCE, "m", "sole length"),
        ("foot_width", "foot_width_m", dims.sole_width, FOOT_TOLERANCE, "m", "sole width"),
    )
    values = {}
    for attr, key, model_value, tolerance, unit, what in checks:
        given = getattr(r, attr)
        if given is None:
            values[attr] = model_value
        elif full_body and abs(given - model_value) > tolerance:
            raise ScenarioError(
                f"robot.{key}",
                given,
                f"the {name} model's {what}, {model_value:.4g} {unit} (±{tolerance:.2g} {unit}; "
                "leave the field out to take the model's)",
            )
        else:
            values[attr] = given
    plant = scenario.plant
    if plant.fall_base_height is None:
        plant = replace(plant, fall_base_height=dims.fall_base_height)
    return replace(scenario, robot=replace(r, **values), plant=plant)
