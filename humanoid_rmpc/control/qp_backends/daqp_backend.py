"""DAQP (dual active set) through its reusable workspace (``daqp.Model``).

Set up once; then only the data that changed is updated: the gradient and bounds every period,
C and H when they are new array objects. DAQP factors H once and works on the least-distance
problem with M = C R⁻¹; with the MPC's whitened H = I that is a scaled copy of C. Each solve
starts from the previous working set (tests check it against cold solves over whole runs); one
declared infeasible from there is solved again from an empty working set before it is reported
(as is one that cycles; :attr:`Backend.cold_retries` counts them). One that still cycles is
reported infeasible where the feasibility LP of its constraints has no solution, and as a solver
failure otherwise. Every return value is checked: setup, update and solve.
"""

from __future__ import annotations

import time

import daqp
import numpy as np

from humanoid_rmpc.control.qp import QpInfeasible, QpResult
from humanoid_rmpc.errors import SolverError

INF = 1e30  # DAQP treats |bound| >= 1e30 as absent
EXIT = {
    1: "optimal",
    2: "soft optimal",
    -1: "infeasible",
    -2: "cycling",
    -3: "unbounded",
    -4: "iteration limit",
    -5: "non-convex",
    -6: "overdetermined initial working set",
    -7: "time limit",
    -8: "unsupported problem",
}


def _status(flag: int) -> str:
    return f"exitflag {flag} ({EXIT.get(flag, 'unknown')})"


def _feasible(C: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> bool:
    """Whether lower ≤ C x ≤ upper has a solution (HiGHS on the feasibility LP; bounds at ±INF
    are absent). Used only where DAQP cycles: measured on a fixed-footstep QP 1 mm from feasible
    (its least violation) after a 200 N push, where DAQP cycled from any working set."""
    from scipy.optimize import linprog

    rows = np.vstack([C, -C])
    bounds = np.concatenate([upper, -lower])
    keep = bounds < INF
    result = linprog(
        np.zeros(C.shape[1]),
        A_ub=rows[keep],
        b_ub=bounds[keep],
        bounds=[(None, None)] * C.shape[1],
        method="highs",
    )
    return result.status != 2  # 2: infeasible


class Backend:
    name = "daqp"

    def __init__(self, n: int, m: int) -> None:
        self.n, self.m = n, m
        self._sense = np.zeros(m, dtype=np.intc)
        self._model: daqp.Model | None = None
        self._H = self._C = None
        self.cold_retries = 0  # solves infeasible or cycling from the last working set, redone

    def solve(self, H, g, C, l, u) -> QpResult:
        return self.solve_within(H, g, C, np.maximum(l, -INF), np.minimum(u, INF))

    def solve_within(self, H, g, C, lower, upper) -> QpResult:
        """:meth:`solve` with bounds already within ±INF (infinite ones given as ∓INF)."""
        if C is not self._C and C.shape != (self.m, self.n):
            raise ValueError(f"C has shape {C.shape}, expected {(self.m, self.n)}")
        t0 = time.perf_counter()
        warm = self._model is not None
        if self._model is None:
            model = daqp.Model()
            flag, _ = model.setup(H, g, C, upper, lower, self._sense)
            if flag < 0:
                raise SolverError("DAQP setup failed", _status(flag), (H, g, C, lower, upper))
            self._model = model
        else:
            if C is not self._C and H is not self._H:
                flag = self._model.update(H=H, A=C, f=g, bupper=upper, blower=lower)
            elif C is not self._C:
                flag = self._model.update(A=C, f=g, bupper=upper, blower=lower)
            elif H is not self._H:
                flag = self._model.update(H=H, f=g, bupper=upper, blower=lower)
            else:
                flag = self._model.update(f=g, bupper=upper, blower=lower)
            if flag < 0:
                self._model = None  # set up afresh next time
                raise SolverError("DAQP update failed", _status(flag), (H, g, C, lower, upper))
        self._H, self._C = H, C
        z, _, flag, info = self._model.solve()
        if flag in (-1, -2) and warm:
            # from the previous working set DAQP can declare a feasible QP infeasible (measured on
            # footstep QPs at N = 32, tests/test_mpc.py) or cycle (a fixed-footstep QP of a plan
            # whose double support was held, after a 200 N push): solved again from an empty
            # working set
            self.cold_retries += 1
            if self._model.update(sense=np.zeros(self.m, dtype=np.intc)) < 0:
                self._model = None
                raise SolverError(
                    "DAQP update failed", "working set reset", (H, g, C, lower, upper)
                )
            z, _, flag, info = self._model.solve()
        elapsed = (time.perf_counter() - t0) * 1e6
        if flag == -2 and not _feasible(C, lower, upper):
            flag = -1  # it cycled on an infeasible QP (an LP says so) instead of declaring it
        if flag == -1:
            raise QpInfeasible("DAQP: the QP is infeasible", "infeasible", (H, g, C, lower, upper))
        if flag < 1:
            raise SolverError("DAQP failed", _status(flag), (H, g, C, lower, upper))
        return QpResult(z, info["lam"], "solved", int(info["iterations"]), elapsed)
