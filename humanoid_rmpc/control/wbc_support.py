"""The whole-body QP of one support (the set of soles in contact): its layout, built once.

For a support S (no sole, one, or both) the decision variables are x = [q̈ (nv), λ_k for k in S]
(one wrench per contact sole, scaled by :data:`WRENCH_SCALE`), and the rows

- equalities (6 + 6|S|): the floating-base dynamics M_u q̈ + h_u = Σ J_u,kᵀ λ_k (+ f̂), then per
  contact the sole acceleration J_k q̈ + J̇_k v = −K_d v_k;
- inequalities (17|S| + 2 n_a): per contact its 17 cone rows K λ_k (row 0 the f_z bounds, the
  others ≤ 0, constant), then the torque rows τ_min ≤ M_a q̈ + h_a − Σ J_a,kᵀ λ_k ≤ τ_max, then
  the joint-position rows on q̈_a (identity, constant).

A sole that swings has no wrench variables: λ = 0 exactly, with no equality rows and no cone
rows for it (the earlier fixed-size QP kept its 6 variables, 6 equalities λ = 0 and 17 slack cone
rows). Each support's QP is built once, with its constant blocks; :class:`SupportQp` holds the
views of its arrays that a tick fills in place.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from humanoid_rmpc.control.qp_proxsuite import NO_BOUND, DenseQp, ProxQpSettings

WRENCH = 6
CONE_ROWS = 17  # f_z bounds, 4 friction, 4 CoP, 8 yaw
WRENCH_SCALE = 100.0  # [N], [N·m]: the QP's wrench variables are λ / WRENCH_SCALE (conditioning)
SOLVERS = ("proxsuite", "daqp")


def contact_cone(friction: float, half_length: float, half_width: float) -> np.ndarray:
    """The 17 × 6 matrix K of a rectangular sole's wrench cone; row 0 is f_z, rows 1.. are ≤ 0.

    Rows 1-4: friction pyramid ±f_x, ±f_y ≤ μ' f_z with μ' = μ/√2; rows 5-8: CoP in the sole
    ±τ_x ≤ l_y f_z, ±τ_y ≤ l_x f_z; rows 9-16: the yaw bounds of the corner-force cone,
    τ_z ≥ −μ'(X+Y) f_z + |Y f_x − μ' τ_x| + |X f_y − μ' τ_y| and
    τ_z ≤ μ'(X+Y) f_z − |Y f_x + μ' τ_x| − |X f_y + μ' τ_y| (X = l_x, Y = l_y) [Caron 2015].
    """
    mu = friction / np.sqrt(2.0)
    X, Y = half_length, half_width
    rows = [[0, 0, 1, 0, 0, 0]]
    rows += [
        [1, 0, -mu, 0, 0, 0],
        [-1, 0, -mu, 0, 0, 0],
        [0, 1, -mu, 0, 0, 0],
        [0, -1, -mu, 0, 0, 0],
    ]
    rows += [[0, 0, -Y, 1, 0, 0], [0, 0, -Y, -1, 0, 0], [0, 0, -X, 0, 1, 0], [0, 0, -X, 0, -1, 0]]
    for s1 in (1.0, -1.0):
        for s2 in (1.0, -1.0):
            rows.append([s1 * Y, s2 * X, -mu * (X + Y), -s1 * mu, -s2 * mu, -1.0])
            rows.append([s1 * Y, s2 * X, -mu * (X + Y), s1 * mu, s2 * mu, 1.0])
    return np.array(rows, dtype=float)


class ContactBlocks(NamedTuple):
    """Views of a support QP's arrays that belong to one contact sole."""

    side: str
    variables: slice  # its λ in x
    base_wrench: np.ndarray  # A[:6, λ_k]: −J_u,kᵀ (scaled)
    torque_wrench: np.ndarray  # C[torque rows, λ_k]: −J_a,kᵀ (scaled)
    rows_q: np.ndarray  # A[contact rows, q̈]
    rows_b: np.ndarray  # b[contact rows]
    force_bounds: tuple[np.ndarray, np.ndarray]  # (l, u)[cone row 0]: f_z bounds (scaled)


def make_solver(solver: str, n: int, n_eq: int, n_in: int, settings: ProxQpSettings):
    """A dense QP of these sizes for ``solver`` (:data:`SOLVERS`): ProxSuite, the default, or
    DAQP (:mod:`humanoid_rmpc.control.wbc_daqp`); both expose the same arrays and calls."""
    if solver == "proxsuite":
        return DenseQp(n, n_eq, n_in, settings)
    if solver == "daqp":
        from humanoid_rmpc.control.wbc_daqp import DaqpDenseQp

        return DaqpDenseQp(n, n_eq, n_in)
    raise ValueError(f"unknown whole-body QP solver {solver!r} (expected one of {SOLVERS})")


class SupportQp:
    """The QP of one support: sizes, constant blocks and per-tick views (module docstring)."""

    def __init__(
        self,
        support: tuple[str, ...],
        nv: int,
        cone: np.ndarray,
        wrench_regularisation: np.ndarray,
        solver: str = "proxsuite",
        settings: ProxQpSettings | None = None,
    ) -> None:
        self.support = support
        na, nc = nv - 6, len(support)
        self.n = nv + WRENCH * nc
        n_in = CONE_ROWS * nc + 2 * na
        self.qp = qp = make_solver(solver, self.n, 6 + WRENCH * nc, n_in, settings)
        torque = slice(CONE_ROWS * nc, CONE_ROWS * nc + na)
        limits = slice(CONE_ROWS * nc + na, n_in)
        qp.C[limits, 6:nv] = np.eye(na)
        self.limit_l, self.limit_u = qp.l[limits], qp.u[limits]
        self.base_q, self.base_b = qp.A[:6, :nv], qp.b[:6]
        self.torque_rows = qp.C[torque]
        self.torque_q = qp.C[torque, :nv]
        self.torque_l, self.torque_u = qp.l[torque], qp.u[torque]
        self.hessian_q = qp.H[:nv, :nv]
        self.hessian_diagonal = qp.H.reshape(-1)[: nv * (self.n + 1) : self.n + 1]  # (nv,) view
        self.gradient_q = qp.g[:nv]
        self.contacts: list[ContactBlocks] = []
        for k, side in enumerate(support):
            cols = slice(nv + WRENCH * k, nv + WRENCH * (k + 1))
            rows = slice(6 + WRENCH * k, 6 + WRENCH * (k + 1))
            cone_rows = slice(CONE_ROWS * k, CONE_ROWS * (k + 1))
            qp.C[cone_rows, cols] = cone
            qp.l[cone_rows] = -NO_BOUND
            qp.u[cone_rows] = 0.0  # rows 1..: K λ ≤ 0; row 0 gets its f_z bounds every tick
            qp.H[cols, cols] = np.diag(wrench_regularisation)  # constant
            row0 = CONE_ROWS * k
            self.contacts.append(
                ContactBlocks(
                    side,
                    cols,
                    qp.A[:6, cols],
                    qp.C[torque, cols],
                    qp.A[rows, :nv],
                    qp.b[rows],
                    (qp.l[row0 : row0 + 1], qp.u[row0 : row0 + 1]),
                )
            )
        self.x = np.zeros(self.n)  # the last solution, full length (valid after a solve)

    def initial_guess(self, nv: int, previous: SupportQp, x: np.ndarray) -> np.ndarray:
        """A primal point for this support from another support's solution ``x``: its q̈, and
        the wrenches of the soles both supports share (zero for a new contact)."""
        guess = np.zeros(self.n)
        guess[:nv] = x[:nv]
        for blocks in self.contacts:
            for old in previous.contacts:
                if old.side == blocks.side:
                    guess[blocks.variables] = x[old.variables]
        return guess
