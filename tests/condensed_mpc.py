"""The condensed MPC QP (decision variables p_ref and RCL's w), built directly from (9): the
formulation the capture-point one replaced, kept as an independent reference for tests.

A predicted force (``data.force_offset``, v̂_b^j per step and v̂_b^N at the end) is written here
as what it is physically, without the effective-CoP change of variables of
``control.force_prediction``: the dynamics are forced by p^j + v̂_b^j, the CoPs p stay in the
polygons of (19), c_d^j is the CoM at rest over p_d under the force (p_d + v̂_b^j), and (29)
asks that the CoP holding ξ^N at rest, ξ^N − v̂_b^N, lie in the terminal polygon."""

from __future__ import annotations

import numpy as np

from humanoid_rmpc.control.mpc import MpcInput, RobustMpc
from humanoid_rmpc.control.mpc_prediction import W_REGULARISATION
from humanoid_rmpc.theory.lipm import lipm_matrices


def condensed_qp(mpc: RobustMpc, data: MpcInput):
    """(H, g, C, l, u) over z = [p_x (N), p_y (N), w1 (2), w2 (2)] with one-sided rows."""
    N, w, rcl = mpc.horizon, mpc.weights, mpc.scheme == "rcl"
    omega = mpc.margins.omega
    A, B = lipm_matrices(omega, mpc.period)
    n_y = N + (2 if rcl else 0)
    x0 = mpc.initial_reference_offset(data)
    # States 1..N of one axis: x^j = A^j x_ref^0 + Σ_{i<j} A^{j−1−i} B p^i, x_ref^0 = x^0 − G w.
    free = np.array([np.linalg.matrix_power(A, j) for j in range(1, N + 1)])  # (N, 2, 2)
    forced = np.zeros((N, 2, n_y))
    for j in range(N):
        for i in range(j + 1):
            forced[j, :, i] = np.linalg.matrix_power(A, j - i) @ B
        if rcl:
            forced[j, :, N:] = -free[j] @ mpc.margins.tube_generators
    offset = np.zeros((N + 1, 2)) if data.force_offset is None else np.asarray(data.force_offset)
    # the states' part forced by v̂_b: x^{j+1} gets Σ_{i≤j} A^{j−i} B v̂_b^i, per axis (2, N, 2)
    pushed = np.array([forced[:, :, :N] @ offset[:N, a] for a in range(2)])
    n = 2 * n_y
    index = [
        list(range(a * N, (a + 1) * N)) + ([2 * N + a, 2 * N + 2 + a] if rcl else [])
        for a in range(2)
    ]
    H, g = np.zeros((n, n)), np.zeros(n)
    pick = np.eye(N, n_y)
    for a in range(2):
        com, vel = forced[:, 0, :], forced[:, 1, :]
        c_free = free[:, 0, :] @ x0[a] + pushed[a, :, 0]
        v_free = free[:, 1, :] @ x0[a] + pushed[a, :, 1]
        Ha = 2 * (w.cop * pick.T @ pick + w.com * com.T @ com + w.com_velocity * vel.T @ vel)
        ga = 2 * (
            w.cop * pick.T @ (-data.desired_cop[:, a])
            + w.com * com.T @ (c_free - data.desired_com[:, a] - offset[1:, a])
            + w.com_velocity * vel.T @ (v_free - data.desired_com_velocity[:, a])
        )
        H[np.ix_(index[a], index[a])] += Ha
        g[index[a]] += ga
    if rcl:
        H[2 * N :, 2 * N :] += W_REGULARISATION * np.eye(4)
    rows, bounds = [], []
    for j, poly in enumerate(data.polygons):  # (19)
        for hrow, hval in zip(poly.H, poly.h, strict=True):
            r = np.zeros(n)
            r[index[0][j]], r[index[1][j]] = hrow
            rows.append(r)
            bounds.append(hval)
    cp = np.array([1.0, 1.0 / omega])
    for hrow, hval in zip(data.terminal_polygon.H, data.terminal_polygon.h, strict=True):  # (29)
        r = np.zeros(n)
        constant = 0.0  # of H_N (ξ^N − v̂_b)
        for a in range(2):
            r[index[a]] += hrow[a] * (cp @ forced[-1])
            constant += hrow[a] * (cp @ (free[-1] @ x0[a] + pushed[a, -1]) - offset[N, a])
        rows.append(r)
        bounds.append(hval - constant)
    if rcl:  # (30)
        W = mpc.margins.tube_set
        for k in range(2):
            for hrow, hval in zip(W.H, W.h, strict=True):
                r = np.zeros(n)
                r[2 * N + 2 * k : 2 * N + 2 * k + 2] = hrow
                rows.append(r)
                bounds.append(hval)
    C, u = np.array(rows), np.array(bounds)
    return H, g, C, np.full(len(u), -np.inf), u


def condensed_solution(mpc: RobustMpc, data: MpcInput, z: np.ndarray):
    """(p_ref (N, 2), x_ref^0 (2, 2)) of a condensed solution z."""
    N = mpc.horizon
    cop = np.column_stack([z[:N], z[N : 2 * N]])
    x0 = mpc.initial_reference_offset(data).copy()
    if mpc.scheme == "rcl":
        G = mpc.margins.tube_generators
        for a in range(2):
            x0[a] -= G @ np.array([z[2 * N + a], z[2 * N + 2 + a]])
    return cop, x0
