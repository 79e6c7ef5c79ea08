"""Safety margins of the robust MPC, eqs. (19), (25)-(27), (29), (30), for both horizontal axes.

The uncertainty v ∈ W and the model error −n ∈ 𝒩 are 2-D sets of CoP-equivalent offsets [m]
(x, y). With the dead-beat gain (22), K(A+BK) = 0, hence KZ = KB·W (20)-(21) and

    KB = k (1 − cosh ωτ − sinh ωτ) = −k (e^{ωτ} − 1) = −e^{ωτ}.

The paper prints (25) as KZ = −e^{−ωτ}W; the mathematics (and Table I's KZ = ±0.051 m for
W = ±0.05 m) give −e^{ωτ}W, which is what the code uses. (26), W_max = −e^{−ωτ}𝒫, is the
consistent inverse and is correct as printed.

Tightening is done with support functions: a Pontryagin difference shifts each half-plane,
h̃ᵢ = hᵢ − h_𝒩(Hᵢ) − h_KZ(Hᵢ), so no vertex enumeration is needed.

Model error. The paper's tracking law (10) compensates n, so the tube Z is built from W alone.
This implementation does not measure n: the plant realises p + n with −n ∈ 𝒩 unknown, the error
follows δ⁺ = (A+BK)δ + B(v + n), and the tube must be built from W ⊕ 𝒩 (``tube_set``). With
``model_error_in_tube`` (the default) Z = g₁(W ⊕ 𝒩) ⊕ g₂(W ⊕ 𝒩), KZ = KB(W ⊕ 𝒩), and (19) is
𝒫 ⊖ 𝒩 ⊖ KB(W ⊕ 𝒩). With 𝒩 = {0} (the LIPM plant) both readings coincide.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from humanoid_rmpc.errors import EmptySetError
from humanoid_rmpc.theory.invariant import deadbeat_gain, deadbeat_tube_generators
from humanoid_rmpc.theory.lipm import lipm_matrices
from humanoid_rmpc.theory.sets import Polytope

DISC_SIDES = 16  # sides of the polygon circumscribing a disc of pushes


def uncertainty_box(w_x: tuple[float, float], w_y: tuple[float, float]) -> Polytope:
    """W as an interval per axis [m] (possibly flat, e.g. no uncertainty on x)."""
    return Polytope.box(np.array([w_x[0], w_y[0]]), np.array([w_x[1], w_y[1]]))


def push_disc(push_max: float, mass: float, omega: float, sides: int = DISC_SIDES) -> Polytope:
    """W for a push of any horizontal direction with |f| ≤ push_max [N]: the regular polygon
    circumscribing the disc of radius push_max / (m ω²) (27), so the disc is inside W."""
    radius = push_max / (mass * omega**2) / np.cos(np.pi / sides)
    angles = 2.0 * np.pi * (np.arange(sides) + 0.5) / sides
    return Polytope.from_vertices(radius * np.column_stack([np.cos(angles), np.sin(angles)]))


@dataclass(frozen=True)
class RobustMargins:
    """Everything the MPC needs from the theory for one (ω, τ, W, 𝒩)."""

    omega: float  # [1/s]
    tau: float  # [s]
    gain: np.ndarray  # (2,) K = k [1, ω⁻¹] (22)
    W: Polytope  # 2-D uncertainty set [m]
    N: Polytope  # 2-D model-error set 𝒩 [m]
    kb: float  # KB [-] = −e^{ωτ}
    tube_generators: np.ndarray  # (2, 2) G: per axis Z = G[:, 0]·W_t ⊕ G[:, 1]·W_t (15)
    tube_set: Polytope  # W_t: the disturbance set of the tube, W or W ⊕ 𝒩 (see module doc)

    @property
    def k(self) -> float:
        """The scalar k of (22)."""
        return float(self.gain[0])

    def control_margin_support(self, direction: np.ndarray) -> float:
        """h_KZ(d) = h_W_t(KB·d), the support function of KZ = KB·W_t."""
        return self.tube_set.support(self.kb * np.asarray(direction, dtype=float))

    def control_margin(self) -> Polytope:
        """KZ = KB·W_t as a polytope [m], exactly in H-representation (also for a flat W_t)."""
        return Polytope(np.sign(self.kb) * self.tube_set.H, abs(self.kb) * self.tube_set.h)

    def tighten(self, polygon: Polytope) -> Polytope:
        """𝒫 ⊖ 𝒩 ⊖ KZ of (19) and (29); raises EmptySetError when nothing is left."""
        H, h = polygon.H, polygon.h
        shift = np.array([self.N.support(row) + self.control_margin_support(row) for row in H])
        tightened = Polytope(H, h - shift)
        if tightened.is_empty():
            raise EmptySetError(
                "P ⊖ N ⊖ KZ is empty: the uncertainty W (or the model error N) is too large "
                "for this support polygon"
            )
        return tightened

    def tube_gauge(self, error: np.ndarray) -> float:
        """Gauge of δ with respect to Z (both axes): ≤ 1 iff δ ∈ Z. W must contain 0."""
        return float(self.tube_gauges(np.asarray(error, dtype=float).reshape(1, 2, 2))[0])

    def tube_gauges(self, errors: np.ndarray) -> np.ndarray:
        """:meth:`tube_gauge` of each of n errors (n, 2 axes, 2)."""
        errors = np.asarray(errors, dtype=float)
        if self._gauge_rows is not None:  # W_t with the origin inside: one product
            values = self._gauge_rows @ errors.reshape(-1, 4).T  # (rows · generators, n)
            return values.max(axis=0, initial=0.0)
        # (n, axis, state) @ G⁻ᵀ → (n, axis, generator); both generators' coordinates at once.
        coords = errors @ self._tube_inverse.T
        points = coords.transpose(0, 2, 1).reshape(-1, 2)  # (n · 2 generators, axis)
        return _gauges(self.tube_set, points).reshape(-1, 2).max(axis=1)

    @cached_property
    def _gauge_rows(self) -> np.ndarray | None:
        """When every row of W_t has h > 0: the gauge of δ is max(0, max_{j, r} (H_r / h_r) ·
        (G⁻¹ δ)_j), each generator j's coordinates of δ per axis; as rows over δ flattened
        (c_x, ċ_x, c_y, ċ_y): (rows · 2 generators, 4). None for a flat W_t (rows with h = 0)."""
        P = self.tube_set
        if not np.all(P.h > 1e-12):
            return None
        scaled = P.H / P.h[:, None]  # (rows, axis)
        inverse = self._tube_inverse  # (generator, state)
        # row (r, j), column (a, s): scaled[r, a] · inverse[j, s]
        return np.einsum("ra,js->rjas", scaled, inverse).reshape(-1, 4)

    @cached_property
    def _tube_inverse(self) -> np.ndarray:
        return np.linalg.inv(self.tube_generators)


def _gauges(P: Polytope, points: np.ndarray, tol: float = 1e-12) -> np.ndarray:
    """Minkowski functional min{t ≥ 0 : x ∈ tP} of each point (n, 2), for a set P containing the
    origin, possibly flat (rows with h = 0: any positive H x puts the point out, gauge inf)."""
    values = P.H @ points.T  # (rows, n): reduced over its first axis (numpy reduces a short
    positive = P.h > tol  # last axis ~30× slower)
    gauge = (values[positive] / P.h[positive, None]).max(axis=0, initial=0.0)
    if positive.all():
        return gauge
    flat = (values[~positive] > 1e-12).any(axis=0)
    return np.where(flat, np.inf, gauge)


def robust_margins(
    omega: float, tau: float, W: Polytope, N: Polytope, model_error_in_tube: bool = True
) -> RobustMargins:
    """Margins for the dead-beat gain (22) at tracking period τ [s]."""
    A, B = lipm_matrices(omega, tau)
    gain = deadbeat_gain(omega, tau)
    return RobustMargins(
        omega=omega,
        tau=tau,
        gain=gain,
        W=W,
        N=N,
        kb=float(gain @ B),
        tube_generators=deadbeat_tube_generators(omega, tau),
        tube_set=W.minkowski_sum(N) if model_error_in_tube else W,
    )


def max_uncertainty(polygon: Polytope, omega: float, tau: float) -> Polytope:
    """W_max = −e^{−ωτ}(𝒫 − centre) of (26): the largest W with 𝒫 ⊖ KZ non-empty (𝒩 = {0})."""
    centre = polygon.vertices().mean(axis=0)
    return polygon.translate(-centre).linear_map(-np.exp(-omega * tau) * np.eye(2))


def max_push(polygon: Polytope, mass: float, omega: float, tau: float) -> float:
    """f_max [N]: the largest |f| of a push of any direction whose v = −f/(mω²) stays in W_max."""
    w_max = max_uncertainty(polygon, omega, tau)
    radius = min(w_max.h / np.linalg.norm(w_max.H, axis=1))
    return float(radius * mass * omega**2)
