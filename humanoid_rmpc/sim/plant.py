"""The interface every plant offers the closed loop: one call per tracking tick τ.

The loop (``humanoid_rmpc.app.runner``) computes the tracking-law CoP p = p_ref + K(x − x_ref)
(eq. 10, with n compensated as zero) every τ and hands it to the plant with the contact targets of
the plan and the external push for that tick. The LIPM plant applies p directly (eq. 7); the
humanoid plant turns it into a CoM acceleration target ω²(c − p) for its whole-body QP.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from humanoid_rmpc.plan.contacts import ContactTargets
from humanoid_rmpc.theory.sets import Polytope


@dataclass(frozen=True)
class Measurement:
    """What the controller reads back from a plant after a tick."""

    time: float  # [s]
    com: np.ndarray  # (3,) CoM position [m], world
    com_velocity: np.ndarray  # (3,) [m/s]
    cop: np.ndarray | None  # (2,) measured CoP [m]; None when no foot touches the ground
    fell: bool  # base too low or a non-foot body on the ground (humanoid); divergence (LIPM)
    failure: str | None = None  # the simulation itself failed (e.g. MuJoCo blew up): why, when


@dataclass(frozen=True)
class TickCommand:
    """One tracking tick's command, identical for every plant."""

    cop: np.ndarray  # (2,) tracking-law CoP p = p_ref + K δ [m] (eq. 10)
    cop_reference: np.ndarray  # (2,) p_ref [m]
    com_reference: np.ndarray  # (2,) c_ref [m]
    com_velocity_reference: np.ndarray  # (2,) ċ_ref [m/s]
    com_height: float  # [m] c^z of the LIPM
    omega: float  # [1/s]
    contacts: ContactTargets
    support: Polytope | None = None  # 𝒫 of this tick (the plan's support polygon)
    # the MPC left the planned footsteps' QP this period (footstep adaptation moved, retimed,
    # held, inserted or relaxed): beyond W; the full body may recover with its angular momentum
    beyond_w: bool = False


class Plant(Protocol):
    """A plant advances by one tracking period τ per :meth:`step`."""

    mass: float  # [kg]

    def measure(self) -> Measurement: ...

    def step(self, command: TickCommand, push_force: np.ndarray) -> Measurement:
        """Advance one τ with ``push_force`` (2,) [N] applied horizontally at the CoM."""
        ...

    def external_force(self) -> np.ndarray:
        """The plant's estimate of the horizontal external force during its last step (2,) [N]
        (what ``[mpc] force_prediction`` predicts)."""
        ...
