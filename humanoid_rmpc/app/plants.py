"""The plant of a scenario: the paper's LIPM (7), or the full body in MuJoCo."""

from __future__ import annotations

import numpy as np

from humanoid_rmpc.app.controller import ControllerSetup
from humanoid_rmpc.sim.lipm_plant import LipmPlant
from humanoid_rmpc.sim.plant import Plant

__all__ = ["make_plant"]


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
            saturates=s.plant.cop_saturation,
        )
    from humanoid_rmpc.sim.humanoid_setup import make_humanoid_plant

    return make_humanoid_plant(setup)
