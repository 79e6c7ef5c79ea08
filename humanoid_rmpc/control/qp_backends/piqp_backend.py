"""PIQP (proximal interior point), dense, set up once and updated every period.

Measured, not offered to scenarios (``benchmarks/bench_mpc_backends.py``): its solutions were
up to 2e-5 m off the active-set optimum, and it failed the marginally feasible QPs of scenario 2.

Rows with l = u (a flat uncertainty set's tube rows) are handed to PIQP as equalities: an
interior point method needs an interior. Which rows those are is fixed at setup; a change
sets the solver up afresh.
"""

from __future__ import annotations

import time

import numpy as np
import piqp

from humanoid_rmpc.control.qp import QpInfeasible, QpResult
from humanoid_rmpc.errors import SolverError

EPS = 1e-10  # absolute tolerance on the residuals (whitened units, ~ m)


class Backend:
    name = "piqp"

    def __init__(self, n: int, m: int) -> None:
        self.n, self.m = n, m
        self._solver = None
        self._eq: np.ndarray | None = None
        self._H = self._C = None

    def _setup(self, H, g, C, l, u, eq) -> None:
        solver = piqp.DenseSolver()
        solver.settings.eps_abs = EPS
        solver.settings.eps_rel = 0.0
        solver.settings.eps_duality_gap_abs = EPS
        solver.settings.eps_duality_gap_rel = 0.0
        solver.settings.max_iter = 200
        solver.settings.verbose = False
        solver.setup(
            np.asfortranarray(H),
            g,
            np.asfortranarray(C[eq]),
            u[eq],
            np.asfortranarray(C[~eq]),
            l[~eq],
            u[~eq],
        )
        self._solver, self._eq = solver, eq

    def solve(self, H, g, C, l, u) -> QpResult:
        t0 = time.perf_counter()
        eq = l == u
        if self._solver is None or not np.array_equal(eq, self._eq):
            self._setup(H, g, C, l, u, eq)
        else:
            new_c = C is not self._C
            self._solver.update(
                P=np.asfortranarray(H) if H is not self._H else None,
                c=g,
                A=np.asfortranarray(C[eq]) if new_c else None,
                b=u[eq],
                G=np.asfortranarray(C[~eq]) if new_c else None,
                h_l=l[~eq],
                h_u=u[~eq],
            )
        self._H, self._C = H, C
        status = self._solver.solve()
        elapsed = (time.perf_counter() - t0) * 1e6
        if status == piqp.PIQP_PRIMAL_INFEASIBLE:
            raise QpInfeasible("PIQP: the QP is infeasible", str(status), (H, g, C, l, u))
        if status != piqp.PIQP_SOLVED:
            raise SolverError("PIQP failed", str(status), (H, g, C, l, u))
        r = self._solver.result
        # PIQP's Lagrangian: + yᵀ(A x − b) and z_u ≥ 0 for h_u, z_l ≥ 0 for h_l.
        y = np.zeros(self.m)
        y[eq] = r.y
        y[~eq] = np.asarray(r.z_u) - np.asarray(r.z_l)
        return QpResult(np.array(r.x), y, "solved", int(r.info.iter), elapsed)
