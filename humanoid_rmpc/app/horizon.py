"""What the MPC sees of the plan over its horizon, for every period of a run, computed once.

Period k starts at t = kT; its steps j = 0 … N−1 cover [t + jT, t + (j+1)T). Every step of the
run lies on one grid iT, so the phases and desired CoPs of the whole run are two lookups on that
grid, and period k's horizon is a slice of them (the same as ``controller.horizon_polygons``
and ``horizon_desired`` at t, without their per-period searches).
"""

from __future__ import annotations

import numpy as np

from humanoid_rmpc.app.controller import ControllerSetup
from humanoid_rmpc.control.mpc import MpcInput
from humanoid_rmpc.theory.sets import Polytope


class RunHorizons:
    def __init__(self, setup: ControllerSetup, periods: int) -> None:
        timing = setup.scenario.timing
        self.horizon = N = timing.horizon
        times = timing.mpc_period * np.arange(periods + N + 1)
        self.phases = setup.plan.phase_indices(times)  # plan phase of each step of the grid
        self.tightened = [setup.tightened[i] for i in self.phases]
        self.desired = setup.plan.desired_cops(times)  # (periods + N + 1, 2) p_d [m]
        self.desired.setflags(write=False)
        self.zero_velocity = np.zeros((N, 2))  # ċ_d [m/s]: the desired CP is at rest
        self.zero_velocity.setflags(write=False)

    def mpc_input(self, k: int, state: np.ndarray, reference: np.ndarray) -> MpcInput:
        """Period k's MPC problem from the measured ``state`` and the tracker's ``reference``."""
        polygons = self.polygons(k)
        return MpcInput(
            state=state,
            reference_state=reference,
            polygons=polygons,
            terminal_polygon=polygons[-1],
            desired_cop=self.desired_cop(k),
            desired_com=self.desired_com(k),
            desired_com_velocity=self.zero_velocity,
        )

    def polygons(self, k: int) -> list[Polytope]:
        """The N tightened polygons of period k (the last one is also the terminal one)."""
        return self.tightened[k : k + self.horizon]

    def desired_cop(self, k: int) -> np.ndarray:
        """p_d of steps 0 … N−1 (N, 2) [m] (a read-only view)."""
        return self.desired[k : k + self.horizon]

    def desired_com(self, k: int) -> np.ndarray:
        """c_d of states 1 … N (N, 2) [m]: the desired CP at rest, p_d one step later."""
        return self.desired[k + 1 : k + 1 + self.horizon]
