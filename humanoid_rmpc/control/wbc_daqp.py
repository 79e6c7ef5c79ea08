"""The whole-body QP solved by DAQP (dual active set), an option beside the ProxSuite default.

:class:`DaqpDenseQp` has the arrays and calls of :class:`~humanoid_rmpc.control.qp_proxsuite.
DenseQp` (H, g, A, b, C, l, u filled in place, ``solve``, ``solution``, the counters), so the
whole-body controller builds the same problem for either (``WbcConfig.solver``). DAQP takes the
equalities as rows of its constraint matrix with equal bounds (sense 5): the stacked rows [A; C]
and bounds [b; l], [b; u] of the layout are handed over as they are. H and the rows change every
tick, so each solve updates them (DAQP refactors H and rebuilds its least-distance form) and
starts from the previous solve's working set; a new support starts from the equalities alone.
DAQP solves to its primal tolerance (1e-6 on the rows, in the rows' units) exactly on the active
set it finds; tests/test_wbc_solvers.py checks that its torques and wrenches are ProxSuite's.

A failed solve is retried once from a fresh workspace, then raises
:class:`~humanoid_rmpc.errors.SolverError` with DAQP's exit flag and a copy of the problem.
"""

from __future__ import annotations

import daqp
import numpy as np

from humanoid_rmpc.control.qp_backends.daqp_backend import EXIT
from humanoid_rmpc.control.qp_proxsuite import NO_BOUND, QpProblem
from humanoid_rmpc.errors import SolverError

EQUALITY = 5  # DAQP's sense of an equality row


def _status(flag: int) -> str:
    return f"DAQP_EXIT_{flag} ({EXIT.get(flag, 'unknown')})"


class DaqpDenseQp:
    """A DAQP QP with ``n`` variables, ``n_eq`` equalities and ``n_in`` two-sided rows."""

    def __init__(self, n: int, n_eq: int, n_in: int) -> None:
        self.H = np.zeros((n, n))
        self.g = np.zeros(n)
        self.rows = np.zeros((n_eq + n_in, n))  # [A; C]
        self.lower = np.concatenate([np.zeros(n_eq), np.full(n_in, -NO_BOUND)])  # [b; l]
        self.upper = np.concatenate([np.zeros(n_eq), np.full(n_in, NO_BOUND)])  # [b; u]
        self.A, self.C = self.rows[:n_eq], self.rows[n_eq:]
        self.b, self.l, self.u = self.lower[:n_eq], self.lower[n_eq:], self.upper[n_eq:]
        self.n_eq = n_eq
        self._upper_b = self.upper[:n_eq]
        self._sense = np.zeros(n_eq + n_in, dtype=np.intc)
        self._sense[:n_eq] = EQUALITY
        self._model: daqp.Model | None = None
        self._x = np.zeros(n)
        self._multipliers = np.zeros(n_eq + n_in)
        self._iterations = 0
        self.solves = 0
        self.retries = 0  # failed solves redone from a fresh workspace
        self.failures = 0  # solves that raised

    def problem(self) -> QpProblem:
        """A copy of the current data."""
        return QpProblem(
            *(x.copy() for x in (self.H, self.g, self.A, self.b, self.C, self.l, self.u))
        )

    def _attempt(self, fresh: bool) -> tuple[int, np.ndarray, dict]:
        """Set up (``fresh``: a new workspace, no working set) or update, then solve."""
        np.copyto(self._upper_b, self.b)  # an equality row: b on both sides
        if fresh or self._model is None:
            model = daqp.Model()
            flag, _ = model.setup(self.H, self.g, self.rows, self.upper, self.lower, self._sense)
            if flag < 0:
                self._model = None
                return flag, self._x, {}
            self._model = model
        else:
            flag = self._model.update(
                H=self.H, f=self.g, A=self.rows, bupper=self.upper, blower=self.lower
            )
            if flag < 0:
                self._model = None
                return flag, self._x, {}
        x, _, flag, info = self._model.solve()
        return flag, x, info

    def solve(self, initial: np.ndarray | None = None) -> np.ndarray:
        """Solve the current data from the last working set (``initial`` given: the support
        changed, start afresh); return the primal solution (valid until the next solve)."""
        flag, x, info = self._attempt(fresh=initial is not None)
        self.solves += 1
        if flag < 1:
            self.retries += 1
            flag, x, info = self._attempt(fresh=True)
        if flag < 1:
            self.failures += 1
            self._model = None
            raise SolverError(
                f"whole-body QP not solved by DAQP ({EXIT.get(flag, 'unknown')})",
                status=_status(flag),
                problem=self.problem(),
            )
        self._x = x
        self._multipliers = info["lam"]
        self._iterations = int(info["iterations"])
        return x

    @property
    def solution(self) -> np.ndarray:
        """Primal solution x of the last solve."""
        return self._x

    @property
    def iterations(self) -> int:
        return self._iterations

    @property
    def equality_multipliers(self) -> np.ndarray:
        return self._multipliers[: self.n_eq]

    @property
    def inequality_multipliers(self) -> np.ndarray:
        """Positive where an upper bound is active, negative where a lower bound is."""
        return self._multipliers[self.n_eq :]
