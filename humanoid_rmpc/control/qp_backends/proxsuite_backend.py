"""ProxQP dense (ProxSuite) for the MPC: one object of fixed sizes, updated every period.

Measured, not offered to scenarios (``benchmarks/bench_mpc_backends.py``): on the paper
scenarios it declares a few QPs infeasible whose feasible set is a point up to roundoff (the
CP held on the margin boundary in scenario 1, the worst-case constant push of scenario 2),
where DAQP accepts them within its primal tolerance.

No preconditioning (the MPC's whitened QP has H = I), no initial guess (warm starts from the
previous period returned points 2 mm off the optimum), the duality gap checked. Rows with
l = u (a flat uncertainty set's tube rows) are given as equalities, fixed at setup (a change
sets the solver up afresh).
"""

from __future__ import annotations

import time

import numpy as np
import proxsuite

from humanoid_rmpc.control.qp import QpInfeasible, QpResult
from humanoid_rmpc.errors import SolverError

proxqp = proxsuite.proxqp
EPS = 1e-8  # absolute tolerance on the primal and dual residuals (whitened units, ~ m)
GAP = 1e-9  # on the duality gap: without it, "solved" QPs were 2 mm off the optimum


class Backend:
    name = "proxsuite"

    def __init__(self, n: int, m: int) -> None:
        self.n, self.m = n, m
        self._qp = None
        self._eq: np.ndarray | None = None
        self._H = self._C = None

    def _setup(self, H, g, C, l, u, eq) -> None:
        qp = proxqp.dense.QP(self.n, int(eq.sum()), int((~eq).sum()))
        s = qp.settings
        s.eps_abs = EPS
        s.eps_rel = 0.0
        s.check_duality_gap = True
        s.eps_duality_gap_abs = GAP
        s.eps_duality_gap_rel = 0.0
        s.eps_primal_inf = 1e-9
        s.eps_dual_inf = 1e-9
        s.max_iter = 1000
        s.verbose = False
        s.initial_guess = proxqp.InitialGuess.NO_INITIAL_GUESS
        qp.init(H, g, C[eq], u[eq], C[~eq], l[~eq], u[~eq], compute_preconditioner=False)
        self._qp, self._eq = qp, eq

    def solve(self, H, g, C, l, u) -> QpResult:
        t0 = time.perf_counter()
        eq = l == u
        if self._qp is None or not np.array_equal(eq, self._eq):
            self._setup(H, g, C, l, u, eq)
        else:
            new_c = C is not self._C
            self._qp.update(
                H if H is not self._H else None,
                g,
                C[eq] if new_c else None,
                u[eq],
                C[~eq] if new_c else None,
                l[~eq],
                u[~eq],
                update_preconditioner=False,
            )
        self._H, self._C = H, C
        qp = self._qp
        qp.solve()
        elapsed = (time.perf_counter() - t0) * 1e6
        status = qp.results.info.status
        if status == proxqp.QPSolverOutput.PROXQP_PRIMAL_INFEASIBLE:
            raise QpInfeasible("ProxSuite: the QP is infeasible", str(status), (H, g, C, l, u))
        if status != proxqp.QPSolverOutput.PROXQP_SOLVED:
            raise SolverError("ProxSuite failed", str(status), (H, g, C, l, u))
        r = qp.results
        y = np.zeros(self.m)
        y[eq], y[~eq] = r.y, r.z
        return QpResult(r.x.copy(), y, "solved", int(r.info.iter), elapsed)
