"""The paper's plant: the LIPM of eq. (7) per horizontal axis, driven at τ.

x⁺ = A_τ x + B_τ (p + v), with the CoP p applied as commanded (the linear analysis of the paper,
no saturation: a CoP outside 𝒫 is recorded as such) and v = −f / (m ω²) the push (27).
The measured CoP is the applied one. A fall (divergence) is declared when the capture point
lies farther than ``divergence`` [m] outside the support polygon. Besides :meth:`step`, the
closed loop can run this plant a whole run at a time (``sim.lipm_batch``).

Optionally the applied CoP saturates on the support polygon (``saturates``): a commanded CoP
outside 𝒫 is applied at the nearest point of 𝒫, as a sole cannot push outside itself. The
paper's analysis has no saturation (the default); beyond W, where the tracking law commands a
CoP outside 𝒫, a saturating plant is the one whose fall means something. Such a plant is
stepped tick by tick (the closed form is linear).

Optionally the plant also realises a model error: the applied CoP is p + g with g drawn uniformly
in the box 𝒩 every τ (seeded), as the full body does with its unmodelled n; the robust margins
must then hold with the model error in the tube (``theory.margins``).
"""

from __future__ import annotations

import numpy as np

from humanoid_rmpc.sim.plant import Measurement, TickCommand
from humanoid_rmpc.theory.lipm import lipm_matrices, push_to_uncertainty
from humanoid_rmpc.theory.nearest import nearest_point


class LipmPlant:
    def __init__(
        self,
        mass: float,
        com_height: float,
        omega: float,
        tau: float,
        initial_com: np.ndarray,
        divergence: float,
        model_error: tuple[np.ndarray, np.ndarray] | None = None,
        seed: int = 0,
        saturates: bool = False,
    ) -> None:
        self.mass = mass  # [kg]
        self.com_height = com_height  # [m]
        self.omega = omega  # [1/s]
        self.tau = tau  # [s]
        self.divergence = divergence  # [m]
        self.A, self.B = lipm_matrices(omega, tau)
        self.state = np.zeros((2, 2))  # per axis [c, ċ]
        self.state[:, 0] = np.asarray(initial_com, dtype=float)[:2]
        self.time = 0.0
        self._cop: np.ndarray | None = None
        self._push = np.zeros(2)  # [N] the push of the last step
        self._fell = False
        self.model_error = model_error  # (lo (2,), hi (2,)) box of g [m], or None
        self._rng = np.random.default_rng(seed)
        self.saturates = saturates  # the applied CoP stays in the support polygon

    def draw_errors(self, n: int) -> np.ndarray:
        """The next n model-error draws g (n, 2) [m] (zeros without a model error); drawing a
        whole run at once gives the same draws as tick by tick."""
        if self.model_error is None:
            return np.zeros((n, 2))
        lo, hi = self.model_error
        return self._rng.uniform(lo, hi, size=(n, 2))

    @property
    def fell(self) -> bool:
        return self._fell

    @fell.setter
    def fell(self, value: bool) -> None:
        self._fell = bool(value)

    def finish(self, state: np.ndarray, cop: np.ndarray) -> None:
        """Where a run computed in closed form (``sim.lipm_batch``) left the plant."""
        self.state = np.array(state, dtype=float).reshape(2, 2)
        self._cop = np.array(cop, dtype=float).reshape(2)

    def measure(self) -> Measurement:
        return Measurement(
            time=self.time,
            com=np.array([*self.state[:, 0], self.com_height]),
            com_velocity=np.array([*self.state[:, 1], 0.0]),
            cop=None if self._cop is None else self._cop.copy(),
            fell=self._fell,
        )

    def external_force(self) -> np.ndarray:
        """f̂ (2,) [N]: the push of the last step, exactly (the LIPM has nothing else to
        observe; the full body's momentum observer is as exact, one MuJoCo step late)."""
        return self._push.copy()

    def step(self, command: TickCommand, push_force: np.ndarray) -> Measurement:
        self._push[:] = push_force[:2]
        v = push_to_uncertainty(push_force, self.mass, self.omega)
        self._cop = np.asarray(command.cop, dtype=float) + self.draw_errors(1)[0]
        if self.saturates:
            self._cop = nearest_point(command.support, self._cop)
        self.state = self.state @ self.A.T + np.outer(self._cop + v, self.B)
        self.time += self.tau
        capture_point = self.state[:, 0] + self.state[:, 1] / self.omega
        if -command.support.signed_distance(capture_point) > self.divergence:
            self._fell = True
        return self.measure()
