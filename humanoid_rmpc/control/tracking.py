"""The reference integrator (9) and the tracking law (10) at the tracking period τ.

Between MPC updates the reference follows x_ref⁺ = A_τ x_ref + B_τ p_ref with p_ref held, and the
CoP sent to the plant is p = p_ref − n + K (x − x_ref); the model error n is not measured, so it is
compensated as zero and its bound 𝒩 enters the margins (19) instead. When the MPC predicts an
external force (``control.force_prediction``), the reference is integrated with the effective CoP
p_ref + v̂_b it was planned with.
"""

from __future__ import annotations

import numpy as np

from humanoid_rmpc.theory.lipm import lipm_matrices


class TrackingController:
    """Holds the reference state of both axes and applies the dead-beat tracking law."""

    def __init__(self, omega: float, tau: float, gain: np.ndarray) -> None:
        self.A, self.B = lipm_matrices(omega, tau)
        self.gain = np.asarray(gain, dtype=float).copy()  # (2,) K
        self.reference = np.zeros((2, 2))  # x_ref per axis [c, ċ]
        self.cop_reference = np.zeros(2)  # p_ref [m]
        self.effective_cop = self.cop_reference  # p_ref + v̂_b [m], what x_ref is integrated with

    def reset(
        self,
        reference: np.ndarray,
        cop_reference: np.ndarray,
        force_offset: np.ndarray | None = None,
    ) -> None:
        """New reference from the MPC: x_ref^0 and p_ref^0 (and the v̂_b (2,) of step 0 it was
        planned with)."""
        self.reference = np.array(reference, dtype=float).reshape(2, 2)
        self.cop_reference = np.array(cop_reference, dtype=float).reshape(2)
        self.effective_cop = (
            self.cop_reference if force_offset is None else self.cop_reference + force_offset
        )

    def cop(self, state: np.ndarray) -> np.ndarray:
        """p = p_ref + K (x − x_ref) for both axes [m] (eq. 10)."""
        return self.cop_reference + (np.asarray(state) - self.reference) @ self.gain

    def advance(self) -> None:
        """x_ref ← A_τ x_ref + B_τ p_ref (eq. 9), p_ref + v̂_b under a predicted force."""
        self.reference = self.reference @ self.A.T + np.outer(self.effective_cop, self.B)
