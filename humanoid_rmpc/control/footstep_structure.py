"""The matrices of the footstep QP (:mod:`~humanoid_rmpc.control.footstep_mpc`) for one horizon
structure: what depends only on which soles support which step, which are variables and the
sole shapes, built once per structure.

Per axis a the variables are y_a = [ξ_a (N), w_a (2, RCL), f_a (F)] and the data
d_a = [x^0_a (2), the fixed soles' coordinates (Q), the planned strides (F)] (and a predicted
force's v̂_b^0 … v̂_b^N (N + 1), when there is one). Every cost residual
is a row over (y_a, d_a) (weighted by the square root of its weight):

- CoP: p^j − Σ λ_i f_i (the desired CoP follows the feet), α1;
- CoM: c^{j+1} − the next step's anchor, α2; CoM velocity ċ^{j+1}, α3;
- stride: f_i − f_stance(i) − Δ_i, α_f;

so H_a = 2AᵀA (plus a tiny weight on w) and g_a = 2AᵀE d_a, whitened by H_a = R_aᵀR_a. Every
constraint is a polygon's two-sided rows applied to a 2-D affine function of (y, d): p^j (minus
its anchor for a sole-relative polygon) for (19), ξ^N for (29), w1, w2 for (30), f_i − f_stance
for reachability. In whitened u: rows C over u = [u_x, u_y] and shifts S over d = [d_x, d_y].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from humanoid_rmpc.control.mpc import MpcWeights
from humanoid_rmpc.control.mpc_constraints import two_sided_rows
from humanoid_rmpc.control.mpc_prediction import W_REGULARISATION, AxisMaps
from humanoid_rmpc.plan.footstep_horizon import FootstepHorizon


class RowCache:
    """Two-sided rows of polygons, kept per polygon object."""

    def __init__(self, size: int = 4096) -> None:
        self.size = size
        self._rows: dict[int, tuple] = {}  # id(polygon) → (polygon, rows)

    def __call__(self, polygon):
        entry = self._rows.get(id(polygon))
        if entry is None or entry[0] is not polygon:
            if len(self._rows) > self.size:
                self._rows.clear()
            entry = self._rows[id(polygon)] = (polygon, two_sided_rows(polygon))
        return entry[1]


@dataclass
class Structure:
    """The matrices of one horizon structure (see the module docstring)."""

    n_y: int
    n_d: int
    A: np.ndarray  # (r, n_y) weighted cost residuals over y_a
    E: np.ndarray  # (r, n_d) ... over d_a
    Rinv: np.ndarray  # (n_y, n_y) R_a⁻¹
    Gw: np.ndarray  # (n_y, n_d) whitened gradient map R_a⁻ᵀ 2AᵀE
    C: np.ndarray  # (m, 2 n_y) whitened rows
    S: np.ndarray  # (m, 2 n_d) row shifts: bounds − S [d_x, d_y]
    lo: np.ndarray  # (m,)
    hi: np.ndarray  # (m,)
    absolute: list  # (row slice, step index) of rows whose bounds come from a fixed polygon
    terminal: slice
    fixed: np.ndarray  # placement index of each fixed sole
    out_u: np.ndarray  # (n_y, 3N + 2) u_a → p^0…p^{N−1}, c^0…c^N, ċ^0…ċ^N of axis a
    steps_u: np.ndarray  # (n_y, F) u_a → f_a
    residual_u: np.ndarray  # (n_y, r) u_a → the cost residuals' y part
    identity: np.ndarray  # (2 n_y, 2 n_y) H = I
    relaxed_C: np.ndarray | None = None


def build_structure(
    hz: FootstepHorizon,
    maps: AxisMaps,
    weights: MpcWeights,
    stride_weight: float,
    tube: tuple | None,
    out_y: np.ndarray,
    rows: RowCache,
    offsets: bool = False,
) -> Structure:
    """The matrices of the footstep QP for one horizon structure. ``maps`` are the axis maps
    of the scheme (with RCL's tube generators), ``tube`` the two-sided rows of W_t (RCL, else
    None), ``out_y`` the outputs (p, c, ċ) over [ξ, w] of one axis. With ``offsets`` the data
    end with a predicted force's v̂_b^0 … v̂_b^N (``control.force_prediction``): the variables'
    CoPs are the effective ones, p_e = p + v̂_b, and every CoP term of the cost and the
    constraints (and c_d, the CoM at rest over p_d under the force) reads p = p_e − v̂_b."""
    N = len(hz.steps)
    n_w, w = maps.n_y - N, weights
    variables = hz.variables
    fixed = np.array([i for i, p in enumerate(hz.placements) if not p.variable], dtype=int)
    F, Q = len(variables), len(fixed)
    n_y, n_d = N + n_w + F, 2 + Q + F + (N + 1 if offsets else 0)
    k = N + n_w

    def force(j):  # −v̂_b^j as a row over d_a (zero without offsets)
        rd = np.zeros(n_d)
        if offsets:
            rd[2 + Q + F + j] = -1.0
        return rd

    var_col = {i: k + c for c, i in enumerate(variables)}
    fixed_col = {int(i): 2 + c for c, i in enumerate(fixed)}

    def anchor(step):  # Σ λ_i f_i as rows over y_a and d_a
        ry, rd = np.zeros(n_y), np.zeros(n_d)
        for i, lam in zip(step.placements, step.weights, strict=True):
            if i in var_col:
                ry[var_col[i]] += lam
            else:
                rd[fixed_col[i]] += lam
        return ry, rd

    def state_row(row):  # a row of axis_maps over [ξ, w, x0] split into (y_a, d_a)
        ry, rd = np.zeros(n_y), np.zeros(n_d)
        ry[:k], rd[:2] = row[:k], row[k:]
        return ry, rd

    A, E = [], []

    def residual(weight, pair):
        if weight > 0.0:
            A.append(np.sqrt(weight) * pair[0])
            E.append(np.sqrt(weight) * pair[1])

    anchors = [anchor(s) for s in hz.steps]
    for j in range(N):
        py, pd = state_row(maps.cop[j])
        residual(w.cop, (py - anchors[j][0], pd - anchors[j][1] + force(j)))
        cy, cd = state_row(maps.com[j + 1])
        nxt = anchors[min(j + 1, N - 1)]
        residual(w.com, (cy - nxt[0], cd - nxt[1] + force(j + 1)))
        residual(w.com_velocity, state_row(maps.com_velocity[j + 1]))
    for c, i in enumerate(variables):
        ry, rd = np.zeros(n_y), np.zeros(n_d)
        ry[k + c] = 1.0
        stance = hz.placements[i].stance
        if stance in var_col:
            ry[var_col[stance]] -= 1.0
        else:
            rd[fixed_col[stance]] -= 1.0
        rd[2 + Q + c] = -1.0
        residual(stride_weight, (ry, rd))
    A, E = np.array(A), np.array(E)
    H = 2.0 * A.T @ A
    H[N:k, N:k] += W_REGULARISATION * np.eye(n_w)
    Rinv = np.linalg.inv(np.linalg.cholesky(H).T)
    Gw = Rinv.T @ (2.0 * A.T @ E)

    rows_C, rows_S, lo, hi, absolute = [], [], [], [], []

    def add(normals, row_lo, row_hi, ly, ld):
        lw = ly @ Rinv
        rows_C.append(np.hstack([np.outer(normals[:, 0], lw), np.outer(normals[:, 1], lw)]))
        rows_S.append(np.hstack([np.outer(normals[:, 0], ld), np.outer(normals[:, 1], ld)]))
        lo.append(row_lo)
        hi.append(row_hi)

    count = 0
    for j, step in enumerate(hz.steps):
        normals, row_lo, row_hi = rows(step.polygon)
        py, pd = state_row(maps.cop[j])
        pd = pd + force(j)
        if step.relative:
            py, pd = py - anchors[j][0], pd - anchors[j][1]
        else:
            absolute.append((slice(count, count + len(normals)), j))
        add(normals, row_lo, row_hi, py, pd)
        count += len(normals)
    last = hz.steps[-1]
    normals, row_lo, row_hi = rows(last.polygon)
    ty, td = np.zeros(n_y), force(N)
    ty[N - 1] = 1.0  # ξ^N (− v̂_b^N: the CoP that holds it at rest)
    if last.relative:
        ty, td = ty - anchors[-1][0], td - anchors[-1][1]
    else:
        absolute.append((slice(count, count + len(normals)), N))
    add(normals, row_lo, row_hi, ty, td)
    terminal = slice(count, count + len(normals))
    count += len(normals)
    if tube is not None:
        for c in range(2):
            ly = np.zeros(n_y)
            ly[N + c] = 1.0
            add(*tube, ly, np.zeros(n_d))
    for c, i in enumerate(variables):
        p = hz.placements[i]
        ly, ld = np.zeros(n_y), np.zeros(n_d)
        ly[k + c] = 1.0
        if p.stance in var_col:
            ly[var_col[p.stance]] -= 1.0
        else:
            ld[fixed_col[p.stance]] -= 1.0
        add(*p.reach, ly, ld)
    return Structure(
        out_u=(out_y @ Rinv[:k]).T.copy(),
        steps_u=Rinv[k:].T.copy(),
        residual_u=(A @ Rinv).T.copy(),
        identity=np.eye(2 * n_y),
        n_y=n_y,
        n_d=n_d,
        A=A,
        E=E,
        Rinv=Rinv,
        Gw=Gw,
        C=np.vstack(rows_C),
        S=np.vstack(rows_S),
        lo=np.concatenate(lo),
        hi=np.concatenate(hi),
        absolute=absolute,
        terminal=terminal,
        fixed=fixed,
    )
