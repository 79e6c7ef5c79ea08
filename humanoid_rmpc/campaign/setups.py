"""A worker's setups, built once per distinct controller and reused by the runs that share it.

The runs of a campaign mostly differ in what happens to the robot — the disturbance sequences,
their seeds, the duration, the plant's seed — not in the controller: the robot, the timing, the
MPC, W and 𝒩 and the plan are those of the base scenario or of a few axis values. Everything
:func:`~humanoid_rmpc.app.controller.build_setup` computes from them (the mRPI set and margins,
the tightened soles, the MPC's horizon maps and rows) is read-only during a run, so a worker
builds it once per distinct controller and gives each run its own scenario on top
(``dataclasses.replace``). On 10 ms LIPM runs that is a third of the run's time.

The MPC formulation's polygon registry is a cache of rows per polygon: a run that registers a
polygon (footstep adaptation) adds rows that a later run may find ready, with the same values.
A setup the theory refuses raises each time (not cached): the row says why.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import replace

from humanoid_rmpc.app.controller import ControllerSetup, build_setup, setup_key
from humanoid_rmpc.app.robot_params import resolve_robot
from humanoid_rmpc.scenario.schema import Scenario

CAPACITY = 16  # distinct controllers kept per worker (a campaign has a few: schemes × W values)


class SetupCache:
    """Setups by :func:`~humanoid_rmpc.app.controller.setup_key`, least recently used dropped
    beyond ``capacity``."""

    def __init__(self, capacity: int = CAPACITY) -> None:
        self.capacity = capacity
        self._setups: OrderedDict[tuple, ControllerSetup] = OrderedDict()
        self.hits = self.misses = 0

    def setup(self, scenario: Scenario) -> ControllerSetup:
        key = setup_key(scenario)
        cached = self._setups.get(key)
        if cached is None:
            self.misses += 1
            built = build_setup(scenario)
            self._setups[key] = built
            if len(self._setups) > self.capacity:
                self._setups.popitem(last=False)
            return built
        self.hits += 1
        self._setups.move_to_end(key)
        return replace(cached, scenario=resolve_robot(scenario))
