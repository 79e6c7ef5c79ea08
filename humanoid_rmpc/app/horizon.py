"""What the MPC sees of the plan over its horizon, for every period of a run, computed once.

Period k starts at t = kT; its steps j = 0 … N−1 cover [t + jT, t + (j+1)T). Every step of the
run lies on one grid iT, so the phases and desired CoPs of the whole run are two lookups on that
grid, and period k's horizon is a slice of them (the same as ``controller.horizon_polygons``
and ``horizon_desired`` at t, without their per-period searches).
"""

from __future__ import annotations

from functools import cache

import numpy as np

from humanoid_rmpc.app.controller import ControllerSetup
from humanoid_rmpc.control.force_prediction import ForcePrediction
from humanoid_rmpc.control.mpc import MpcInput
from humanoid_rmpc.theory.sets import Polytope


@cache
def _at_rest(N: int) -> np.ndarray:
    """ċ_d = 0 over N steps [m/s] (read-only, shared): the desired CP is at rest."""
    zero = np.zeros((N, 2))
    zero.setflags(write=False)
    return zero


def predicted_offset(predict: ForcePrediction | None, plant, time: float) -> np.ndarray | None:
    """v̂_b over the horizon (N + 1, 2) of the plant's current force estimate (``[mpc]
    force_prediction``) for the period starting at ``time`` [s], or None when nothing is
    predicted (no prediction, inside W, or not beyond it for long enough)."""
    if predict is None:
        return None
    return predict.horizon_offsets(plant.external_force(), time)


def horizon_input(
    state: np.ndarray,
    reference: np.ndarray,
    polygons: list[Polytope],
    desired: np.ndarray,
    force_offset: np.ndarray | None = None,
) -> MpcInput:
    """The MPC problem of a horizon: the N tightened ``polygons`` of its steps (the last one also
    terminal) and p_d at its N + 1 step times ``desired`` (N + 1, 2) [m] — p_d of steps 0 … N−1,
    and c_d of states 1 … N, the desired CP at rest, p_d one step later; ``force_offset`` the
    predicted force's v̂_b (None: none)."""
    return MpcInput(
        state=state,
        reference_state=reference,
        polygons=polygons,
        terminal_polygon=polygons[-1],
        desired_cop=desired[:-1],
        desired_com=desired[1:],
        desired_com_velocity=_at_rest(len(polygons)),
        force_offset=force_offset,
    )


class RunHorizons:
    def __init__(self, setup: ControllerSetup, periods: int) -> None:
        timing = setup.scenario.timing
        self.horizon = N = timing.horizon
        times = timing.mpc_period * np.arange(periods + N + 1)
        self.phases = setup.plan.phase_indices(times)  # plan phase of each step of the grid
        self.tightened = [setup.tightened[i] for i in self.phases]
        self.desired = setup.plan.desired_cops(times)  # (periods + N + 1, 2) p_d [m]
        self.desired.setflags(write=False)

    def mpc_input(
        self,
        k: int,
        state: np.ndarray,
        reference: np.ndarray,
        force_offset: np.ndarray | None = None,
    ) -> MpcInput:
        """Period k's MPC problem from the measured ``state`` and the tracker's ``reference``
        (and the predicted force's v̂_b, if any)."""
        N = self.horizon
        desired = self.desired[k : k + N + 1]
        return horizon_input(state, reference, self.polygons(k), desired, force_offset)

    def polygons(self, k: int) -> list[Polytope]:
        """The N tightened polygons of period k (the last one is also the terminal one)."""
        return self.tightened[k : k + self.horizon]
