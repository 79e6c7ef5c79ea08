"""The whole-body QP of one support (the set of soles in contact): its layout, built once.

For a support S (no sole, one, or both) the decision variables are x = [q̈ (nv), λ_k for k in S]
(one wrench per contact sole, scaled by :data:`WRENCH_SCALE`), and the rows

- equalities (6 + 6|S|): the floating-base dynamics M_u q̈ + h_u = Σ J_u,kᵀ λ_k (+ f̂), then per
  contact the sole acceleration J_k q̈ + J̇_k v = −K_d v_k;
- inequalities (17|S| + n_a): per contact its 17 cone rows K λ_k (row 0 the f_z bounds, the
  others ≤ 0, constant), then the joint-position rows on q̈_a (identity, constant);
- the torque rows τ_min ≤ M_a q̈ + h_a − Σ J_a,kᵀ λ_k ≤ τ_max (n_a), held apart
  (:attr:`SupportQp.torque_rows`): the QP of every tick is solved without them, and its solution
  checked against them — its torques are computed from these rows anyway. The QP without them is
  a relaxation of the QP with them, so where its optimum satisfies them it is the optimum of the
  whole QP (strictly convex: the only one); where it does not, the whole QP (:attr:`SupportQp.full`,
  these rows between the cone and the joint rows) is solved instead, from that point. Walking,
  no torque limit is ever active (none in the 833 QPs of 4 s of `walk_forward`), and the
  tick's QP is 64 rows instead of 94 in double support: 13 % less solve time on those QPs.

A sole that swings has no wrench variables: λ = 0 exactly, with no equality rows and no cone
rows for it (the earlier fixed-size QP kept its 6 variables, 6 equalities λ = 0 and 17 slack cone
rows). Each support's QP is built once, with its constant blocks; :class:`SupportQp` holds the
views of its arrays that a tick fills in place.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from humanoid_rmpc.aligned import aligned_zeros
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
    torque_wrench: np.ndarray  # torque_rows[:, λ_k]: −J_a,kᵀ (scaled)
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
        self.solver, self.settings = solver, settings or ProxQpSettings()
        na, nc = nv - 6, len(support)
        self.nv, self.na, self.n = nv, na, nv + WRENCH * nc
        self.n_eq = 6 + WRENCH * nc
        n_in = CONE_ROWS * nc + na
        self.qp = qp = make_solver(solver, self.n, self.n_eq, n_in, self.settings)
        limits = slice(CONE_ROWS * nc, n_in)
        qp.C[limits, 6:nv] = np.eye(na)
        self.limit_l, self.limit_u = qp.l[limits], qp.u[limits]
        self.base_q, self.base_b = qp.A[:6, :nv], qp.b[:6]
        self.torque_rows = aligned_zeros((na, self.n))  # [M_a, −J_a,kᵀ s …]
        self.torque_q = self.torque_rows[:, :nv]
        self.torque_l, self.torque_u = np.zeros(na), np.zeros(na)
        self.joint_torques = np.zeros(na)  # τ − h_a of the last solution: torque_rows x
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
                    self.torque_rows[:, cols],
                    qp.A[rows, :nv],
                    qp.b[rows],
                    (qp.l[row0 : row0 + 1], qp.u[row0 : row0 + 1]),
                )
            )
        self.full = None  # the QP with the torque rows, made when first needed
        self.full_solves = 0  # ticks whose torque rows were active: the full QP solved
        self._full_last = False  # the last solve was the full QP's (warm-start from it)
        self.iterations = 0  # of the last solve (both QPs where the full one was solved)
        self.x = np.zeros(self.n)  # the last solution, full length (valid after a solve)

    @property
    def retries(self) -> int:
        """Failed solves redone from scratch, by either QP."""
        return self.qp.retries + (self.full.retries if self.full is not None else 0)

    def solve(self, initial: np.ndarray | None = None) -> np.ndarray:
        """The QP's solution x (and :attr:`x`): from the QP without the torque rows where its
        torques are within their limits (up to the solver's tolerance), else from the full QP
        started there (``initial``: a primal point from another support's solution)."""
        qp = self.qp
        x = qp.solve(initial) if initial is not None else qp.solve()
        self.iterations = qp.iterations
        tau, tol = self.joint_torques, self.settings.eps_abs
        np.matmul(self.torque_rows, x, out=tau)
        if (tau < self.torque_l - tol).any() or (tau > self.torque_u + tol).any():
            x = self._solve_full(x)
            np.matmul(self.torque_rows, x, out=tau)
            self.full_solves += 1
            self._full_last = True
        else:
            self._full_last = False
        self.x[:] = x
        return self.x

    def _solve_full(self, start: np.ndarray) -> np.ndarray:
        """The whole QP, its rows [A; cone; torque rows; joint rows], from ``start`` (or, after
        a full solve last tick, from that solve's result)."""
        qp, nc, na = self.qp, len(self.support), self.na
        full = self.full
        if full is None:
            n_in = CONE_ROWS * nc + 2 * na
            full = self.full = make_solver(self.solver, self.n, self.n_eq, n_in, self.settings)
        cone, torque = CONE_ROWS * nc, CONE_ROWS * nc + na
        np.copyto(full.H, qp.H)
        np.copyto(full.g, qp.g)
        np.copyto(full.A, qp.A)
        np.copyto(full.b, qp.b)
        full.C[:cone], full.l[:cone], full.u[:cone] = qp.C[:cone], qp.l[:cone], qp.u[:cone]
        full.C[cone:torque], full.l[cone:torque], full.u[cone:torque] = (
            self.torque_rows,
            self.torque_l,
            self.torque_u,
        )
        full.C[torque:], full.l[torque:], full.u[torque:] = qp.C[cone:], qp.l[cone:], qp.u[cone:]
        x = full.solve() if self._full_last else full.solve(start)
        self.iterations += full.iterations
        return x

    def initial_guess(self, previous: SupportQp) -> np.ndarray:
        """A primal point for this support from another support's last solution: its q̈, and
        the wrenches of the soles both supports share (zero for a new contact)."""
        x, nv = previous.x, self.nv
        guess = np.zeros(self.n)
        guess[:nv] = x[:nv]
        for blocks in self.contacts:
            for old in previous.contacts:
                if old.side == blocks.side:
                    guess[blocks.variables] = x[old.variables]
        return guess
