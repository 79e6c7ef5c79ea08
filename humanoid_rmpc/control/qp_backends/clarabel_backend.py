"""Clarabel (interior point, conic form), the reference solver of tests and benchmarks.

A new solver per QP (no state between calls) at tight tolerances: rows with l = u are
equalities (the zero cone), the others [C; −C] z + s = [u; −l], s ≥ 0, keeping only the bounds
that are finite.
"""

from __future__ import annotations

import time

import clarabel
import numpy as np
from scipy import sparse

from humanoid_rmpc.control.qp import QpInfeasible, QpResult
from humanoid_rmpc.errors import SolverError

EPS = 1e-12


class Backend:
    name = "clarabel"

    def __init__(self, n: int, m: int) -> None:
        self.n, self.m = n, m
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.tol_gap_abs = settings.tol_gap_rel = EPS
        settings.tol_feas = EPS
        settings.tol_ktratio = 1e-10
        settings.max_iter = 200
        self._settings = settings

    def solve(self, H, g, C, l, u) -> QpResult:
        eq = l == u
        up, low = np.isfinite(u) & ~eq, np.isfinite(l) & ~eq
        A = sparse.csc_matrix(np.vstack([C[eq], C[up], -C[low]]))
        b = np.concatenate([u[eq], u[up], -l[low]])
        cones = [clarabel.ZeroConeT(int(eq.sum())), clarabel.NonnegativeConeT(len(b) - eq.sum())]
        P = sparse.csc_matrix(np.triu(H))
        t0 = time.perf_counter()
        solver = clarabel.DefaultSolver(P, g, A, b, cones, self._settings)
        solution = solver.solve()
        elapsed = (time.perf_counter() - t0) * 1e6
        status = solution.status
        if status == clarabel.SolverStatus.PrimalInfeasible:
            raise QpInfeasible("Clarabel: the QP is infeasible", str(status), (H, g, C, l, u))
        if status != clarabel.SolverStatus.Solved:
            raise SolverError("Clarabel failed", str(status), (H, g, C, l, u))
        dual = np.asarray(solution.z)
        y = np.zeros(len(u))
        k, k_up = int(eq.sum()), int(eq.sum() + up.sum())
        y[eq] = dual[:k]
        y[up] += dual[k:k_up]
        y[low] -= dual[k_up:]
        return QpResult(np.asarray(solution.x), y, "solved", int(solution.iterations), elapsed)
