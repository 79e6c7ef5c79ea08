"""The LIPM over the MPC horizon in capture-point coordinates, and the cost (28) on it.

Per horizontal axis the reference state x_ref = [c, ċ] splits into its unstable and stable
components, the capture point ξ = c + ċ/ω and s = c − ċ/ω. With p_ref constant over each MPC
period T, (9) reads

    ξ^{j+1} = a ξ^j + (1 − a) p^j,    s^{j+1} = b s^j + (1 − b) p^j,    a = e^{ωT}, b = e^{−ωT}.

The decision variables are the capture points ξ^1 … ξ^N themselves (and RCL's tube coordinates
w1, w2), not the CoPs: p^j = (a ξ^j − ξ^{j+1}) / (a − 1) is then a bidiagonal map, s a stable
convolution of p (coefficients (1 − b) b^i, summing to less than 1), and c = (ξ + s)/2,
ċ = ω(ξ − s)/2. Every map has entries bounded by (a + 1)/(a − 1) whatever the horizon, so the
Hessian's condition number does not grow with N. In the CoPs (the condensed form) ξ^j carries
a^j = e^{ωjT}: a condition number of 6e12 at N·T = 3.2 s. The change of variables is one-to-one
(given ξ^0), so both forms have the same optimum.

For the solvers the problem is then written in whitened variables u = R z (H = RᵀR, Cholesky,
once): ½|u|² + (R⁻ᵀg)ᵀu, with constraint rows C R⁻¹ assembled from precomputed rows of
R⁻¹ (:mod:`humanoid_rmpc.control.mpc_constraints`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

W_REGULARISATION = 1e-8  # weight on the tube coordinates w of RCL (they have no cost in (28))


@dataclass(frozen=True)
class MpcWeights:
    cop: float  # α1 [1/m²]
    com: float  # α2 [1/m²]
    com_velocity: float  # α3 [s²/m²]


@dataclass(frozen=True)
class AxisMaps:
    """Quantities of one axis as rows over e = [ξ^1 … ξ^N, (w1, w2), x^0 = (c^0, ċ^0)].

    x^0 is the point the scheme starts from (x_ref^0 for OL/CL, the measured state for RCL,
    whose x_ref^0 = x^0 − G w)."""

    cop: np.ndarray  # (N, ne) p^0 … p^{N−1} [m]
    com: np.ndarray  # (N + 1, ne) c^0 … c^N [m]
    com_velocity: np.ndarray  # (N + 1, ne) ċ^0 … ċ^N [m/s]
    capture_point: np.ndarray  # (N + 1, ne) ξ^0 … ξ^N [m]
    n_y: int  # decision variables of one axis: N ξ's, plus 2 tube coordinates for RCL


def axis_maps(
    omega: float, period: float, horizon: int, tube_generators: np.ndarray | None
) -> AxisMaps:
    """The affine maps of one axis (the same for x and y). ``tube_generators`` (2, 2) is G of
    RCL's x_ref^0 = x^0 − G w (None for OL/CL)."""
    N = horizon
    a, b = np.exp(omega * period), np.exp(-omega * period)
    n_w = 0 if tube_generators is None else 2
    n_y = N + n_w
    ne = n_y + 2
    cp_row = np.array([1.0, 1.0 / omega])  # ξ = cp_row · [c, ċ]
    st_row = np.array([1.0, -1.0 / omega])  # s = st_row · [c, ċ]
    xi = np.zeros((N + 1, ne))
    s = np.zeros((N + 1, ne))
    xi[0, n_y:] = cp_row
    s[0, n_y:] = st_row
    if tube_generators is not None:
        xi[0, N:n_y] = -cp_row @ tube_generators
        s[0, N:n_y] = -st_row @ tube_generators
    xi[1:, :N] = np.eye(N)
    cop = (a * xi[:-1] - xi[1:]) / (a - 1.0)
    for j in range(N):
        s[j + 1] = b * s[j] + (1.0 - b) * cop[j]
    return AxisMaps(
        cop=cop,
        com=0.5 * (xi + s),
        com_velocity=0.5 * omega * (xi - s),
        capture_point=xi,
        n_y=n_y,
    )


class HorizonCost:
    """(28) over both axes in the decision variables z = [ξ_x (N), ξ_y (N), w1 (2), w2 (2)],
    and its whitening u = R z.

    g(z) = ½ zᵀ H z + zᵀ(G_x0 x^0 + G_p p_d + G_c c_d + G_v ċ_d) + const, with x^0 (2 axes, 2)
    and the desired series (N, 2) flattened row-major.
    """

    def __init__(self, maps: AxisMaps, weights: MpcWeights, horizon: int) -> None:
        N, n_y = horizon, maps.n_y
        self.n = n = 2 * n_y
        # z index of each axis' [ξ^1..ξ^N, w1_a, w2_a]
        index = np.empty((2, n_y), dtype=int)
        for axis in range(2):
            index[axis, :N] = np.arange(axis * N, (axis + 1) * N)
            index[axis, N:] = 2 * N + axis + 2 * np.arange(n_y - N)
        self.index = index
        y, x0 = slice(0, n_y), slice(n_y, n_y + 2)
        P, C, V = maps.cop, maps.com[1:], maps.com_velocity[1:]
        w = weights
        Ha = 2.0 * (
            w.cop * P[:, y].T @ P[:, y]
            + w.com * C[:, y].T @ C[:, y]
            + w.com_velocity * V[:, y].T @ V[:, y]
        )
        Ga_x0 = 2.0 * (
            w.cop * P[:, y].T @ P[:, x0]
            + w.com * C[:, y].T @ C[:, x0]
            + w.com_velocity * V[:, y].T @ V[:, x0]
        )
        H = np.zeros((n, n))
        G_x0 = np.zeros((n, 4))
        G_p, G_c, G_v = (np.zeros((n, 2 * N)) for _ in range(3))
        for axis in range(2):
            idx = index[axis]
            H[np.ix_(idx, idx)] = Ha
            G_x0[idx, 2 * axis : 2 * axis + 2] = Ga_x0
            G_p[idx, axis::2] = -2.0 * w.cop * P[:, y].T
            G_c[idx, axis::2] = -2.0 * w.com * C[:, y].T
            G_v[idx, axis::2] = -2.0 * w.com_velocity * V[:, y].T
        H[2 * N :, 2 * N :] += W_REGULARISATION * np.eye(n - 2 * N)
        self.hessian = H
        R = np.linalg.cholesky(H).T  # H = Rᵀ R, R upper triangular
        self.factor = R
        self.factor_inverse = Rinv = np.linalg.solve(R, np.eye(n))  # R⁻¹, upper triangular
        # Whitened gradient maps R⁻ᵀ G (G_c dropped when α2 = 0: c_d then has no effect).
        self.w_x0 = Rinv.T @ G_x0
        self.w_cop = Rinv.T @ G_p
        self.w_com = Rinv.T @ G_c if w.com else None
        self.w_com_velocity = Rinv.T @ G_v if w.com_velocity else None

    def whitened_gradient(self, x0, desired_cop, desired_com, desired_com_velocity) -> np.ndarray:
        """R⁻ᵀ g of this period."""
        g = self.w_x0 @ x0.ravel()
        g += self.w_cop @ desired_cop.ravel()
        if self.w_com is not None:
            g += self.w_com @ desired_com.ravel()
        if self.w_com_velocity is not None:
            g += self.w_com_velocity @ desired_com_velocity.ravel()
        return g

    def condition_number(self) -> float:
        """cond(H) in these coordinates (for tests and the horizon benchmark)."""
        return float(np.linalg.cond(self.hessian))
