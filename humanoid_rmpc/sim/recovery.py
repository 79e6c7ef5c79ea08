"""When the full body recovers with its angular momentum: the trigger of ``[plant]
momentum_recovery``.

Beyond W the paper's guarantee is gone and what keeps the robot up is its capture point, which
follows the CoM. Recovering, the whole-body QP prices the horizontal L̇ low
(``WbcConfig.recovery_angular_momentum_weight``): the CoM follows the LIPM and the angular
momentum takes what the sole cannot (the hip strategy). Within W it never recovers, so no margin
and no 𝒩 measured within W depends on it. :class:`RecoveryTrigger` decides it per tick:

- ``adapted``: in the MPC periods in which footstep adaptation left the planned footsteps' QP
  (moved, retimed, held, inserted or relaxed: ``TickCommand.beyond_w``);
- ``tube`` (the default): those, and, with footstep adaptation on, every tick whose tracking
  error δ = x − x_ref has left the tube: its gauge in Z more than ``gauge_margin`` above 1. The
  invariance of Z (15) holds for every disturbance in W_t, so an error outside Z says that the
  disturbance has left W_t (or 𝒩), whatever its origin, within a tick or two of a strong push:
  before the MPC's next period (up to T later) finds the planned footsteps infeasible, and
  without an estimate of the force. Within W the gauge stays ≤ 1.02 (walk_forward on 50 seeds,
  the slow test's bound), so a 5 % margin never fires there. On one sole, once fired it holds
  for at least one MPC period T: at the start of a period RCL's initial reference puts the
  error back on the boundary of Z (gauge 1) while the push goes on, which would otherwise leave
  one tick of nominal weights at every period start. On both soles it recovers only on the ticks
  outside the tube, not held: held for T there, it left a standing run (push_recovery_stepping,
  RCL) with a tick of no sole loaded, and not recovering at all left one too (a 200 N push
  backwards: the dead-beat law's CoP 0.5–1.2 m behind the heels, which the QP met by pressing
  the soles down for friction, raising the CoM 6 cm, then unloading them to bring it back).
  Without footstep adaptation the scenario is the paper's controller and nothing is added (CL's
  divergence after its relaxed periods stays the paper's);
- ``push``: those of ``adapted``, and, on one sole, every tick whose external-force estimate
  lies more than ``force_margin`` beyond W (5 N, 14 % of the paper's 35.6 N: the estimates of
  pushes inside W stayed inside W on walk_forward, where they reach W's corners). On both soles
  the CoP has the hull of the soles, and recovering there on the force alone left standing runs
  with a tick or two of no sole loaded;
- ``off``: never.

The tracking error of a tick is the one the tracking law acts on: the state measured at the
tick's start against the reference of the tick (the run log's ``tube_gauge``).
"""

from __future__ import annotations

import numpy as np

from humanoid_rmpc.control.force_prediction import ForcePrediction
from humanoid_rmpc.plan.contacts import ContactTargets
from humanoid_rmpc.scenario.sections.plant import RECOVERIES as MODES
from humanoid_rmpc.sim.plant import TickCommand
from humanoid_rmpc.theory.margins import RobustMargins

GAUGE_MARGIN = 0.05  # [-] the tube gauge above 1 that counts as outside (module docstring)
FORCE_MARGIN = 5.0  # [N] the force estimate beyond W that counts as beyond (module docstring)


class RecoveryTrigger:
    """Per tick: whether the whole-body QP recovers (module docstring)."""

    def __init__(
        self,
        mode: str,
        push_bound: ForcePrediction | None = None,
        tube: RobustMargins | None = None,
        period: float = 0.1,
        gauge_margin: float = GAUGE_MARGIN,
        force_margin: float = FORCE_MARGIN,
    ) -> None:
        """``period``: the MPC period T [s], the least time a ``tube`` trigger holds."""
        if mode not in MODES:
            raise ValueError(f"unknown momentum recovery {mode!r} (one of {MODES})")
        if mode == "push" and push_bound is None:
            raise ValueError("momentum recovery 'push' needs the bound of W (push_bound)")
        self.mode = mode
        self.push_bound = push_bound if mode == "push" else None
        self.tube = tube if mode == "tube" else None
        self.gauge_limit = 1.0 + gauge_margin
        self.force_margin = force_margin
        self.period = period
        self._until = -np.inf  # [s] a tube trigger holds until then
        self._error = np.zeros((2, 2))  # δ per axis: (c − c_ref, ċ − ċ_ref)

    def __call__(
        self,
        time: float,
        command: TickCommand,
        contacts: ContactTargets,
        force: np.ndarray,
        com: np.ndarray,
        com_velocity: np.ndarray,
    ) -> bool:
        """At the tick starting at ``time`` [s]; ``force``: the external-force estimate (3,) [N];
        ``com``, ``com_velocity``: the state the tick's command was computed from (world, [m],
        [m/s])."""
        if self.mode == "off":
            return False
        if command.beyond_w:
            return True
        one_sole = contacts.left.in_contact != contacts.right.in_contact
        if self.tube is not None:
            error = self._error
            error[:, 0] = com[:2]
            error[:, 0] -= command.com_reference
            error[:, 1] = com_velocity[:2]
            error[:, 1] -= command.com_velocity_reference
            if self.tube.tube_gauge(error) > self.gauge_limit:
                if not one_sole:
                    return True
                self._until = time + self.period
            return time < self._until - 1e-9
        if self.push_bound is not None and one_sole:
            return self.push_bound.beyond(force[:2]) > self.force_margin
        return False
