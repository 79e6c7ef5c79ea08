"""Dense inequality-constrained QP backends behind one interface.

    minimise ½ zᵀ H z + gᵀ z   subject to   l ≤ C z ≤ u

Each backend is set up once with fixed sizes and re-solved with new data every MPC period. A
failed solve raises :class:`SolverError` with the backend's status; it never returns None.
Rows without a lower bound carry ``l = -inf``.

- ``daqp``: dual active-set (DAQP), the MPC default: exact active-set solutions, ~10-20 µs here.
- ``proxsuite``: ProxQP dense (ProxSuite), cold-started with no preconditioning and tight
  tolerances (DESIGN.md: warm starts from the previous result gave wrong answers on this QP).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from humanoid_rmpc.errors import SolverError

INF = 1e30  # DAQP treats |bound| >= 1e30 as absent


@dataclass(frozen=True)
class QpResult:
    z: np.ndarray  # primal solution
    multipliers: np.ndarray  # multipliers of the rows of C (>0: upper bound active, <0: lower)
    status: str
    iterations: int
    solve_time_us: float  # [µs] wall time of the solver call


class QpInfeasible(SolverError):
    """The QP has no feasible point (as declared by the backend)."""


class DaqpBackend:
    """DAQP through its reusable workspace (``daqp.Model``): set up once, then only the data
    that changed is updated (the gradient and bounds every period, C and H when they are new
    arrays). DAQP starts from the previous active set; tests check it against cold solves."""

    name = "daqp"

    def __init__(self, n: int, m: int) -> None:
        import daqp

        self._daqp = daqp
        self.n, self.m = n, m
        self._sense = np.zeros(m, dtype=np.int32)
        self._model = None
        self._H = self._C = None

    def solve(self, H, g, C, l, u) -> QpResult:
        lower = np.maximum(l, -INF)
        upper = np.minimum(u, INF)
        t0 = time.perf_counter()
        if self._model is None:
            model = self._daqp.Model()
            flag, _ = model.setup(H, g, C, upper, lower, self._sense)
            if flag < 0:  # e.g. a Hessian that is not numerically positive definite
                raise SolverError("DAQP setup failed", f"exitflag {flag}", (H, g, C, l, u))
            self._model = model
        else:
            update = {"f": g, "bupper": upper, "blower": lower}
            if C is not self._C:
                update["A"] = C
            if H is not self._H:
                update["H"] = H
            flag = self._model.update(**update)
            if flag is not None and flag < 0:
                raise SolverError("DAQP update failed", f"exitflag {flag}", (H, g, C, l, u))
        self._H, self._C = H, C
        z, _, flag, info = self._model.solve()
        elapsed = (time.perf_counter() - t0) * 1e6
        if flag == -1:
            raise QpInfeasible("DAQP: the QP is infeasible", "infeasible", (H, g, C, l, u))
        if flag < 1:
            raise SolverError("DAQP failed", f"exitflag {flag}", (H, g, C, l, u))
        return QpResult(
            np.array(z),
            np.array(info["lam"]),
            "solved",
            int(info["iterations"]),
            elapsed,
        )


class ProxsuiteBackend:
    name = "proxsuite"

    def __init__(self, n: int, m: int) -> None:
        import proxsuite

        self._proxqp = proxsuite.proxqp
        self.n, self.m = n, m
        qp = self._proxqp.dense.QP(n, 0, m)
        qp.settings.eps_abs = 1e-9
        qp.settings.eps_rel = 0.0
        qp.settings.eps_primal_inf = 1e-9
        qp.settings.eps_dual_inf = 1e-9
        qp.settings.max_iter = 2000
        qp.settings.verbose = False
        qp.settings.initial_guess = self._proxqp.InitialGuess.NO_INITIAL_GUESS
        self._qp = qp
        self._initialised = False

    def solve(self, H, g, C, l, u) -> QpResult:
        proxqp = self._proxqp
        qp = self._qp
        lower = np.where(np.isfinite(l), l, -np.inf)
        t0 = time.perf_counter()
        if self._initialised:
            qp.update(H, g, None, None, C, lower, u, update_preconditioner=False)
        else:
            qp.init(H, g, None, None, C, lower, u, compute_preconditioner=False)
            self._initialised = True
        qp.solve()
        elapsed = (time.perf_counter() - t0) * 1e6
        status = qp.results.info.status
        if status == proxqp.QPSolverOutput.PROXQP_PRIMAL_INFEASIBLE:
            raise QpInfeasible("ProxSuite: the QP is infeasible", str(status), (H, g, C, l, u))
        if status != proxqp.QPSolverOutput.PROXQP_SOLVED:
            raise SolverError("ProxSuite failed", str(status), (H, g, C, l, u))
        return QpResult(
            np.array(qp.results.x),
            np.array(qp.results.z),
            "solved",
            int(qp.results.info.iter),
            elapsed,
        )


def make_backend(name: str, n: int, m: int) -> DaqpBackend | ProxsuiteBackend:
    """A backend for QPs of n variables and m inequality rows."""
    if name == "daqp":
        return DaqpBackend(n, m)
    if name == "proxsuite":
        return ProxsuiteBackend(n, m)
    raise ValueError(f"unknown QP backend {name!r} (expected daqp or proxsuite)")


def kkt_residuals(H, g, C, l, u, result: QpResult) -> dict[str, float]:
    """Stationarity, primal feasibility and complementarity of a solution (for tests)."""
    z, y = result.z, result.multipliers
    cz = C @ z
    stationarity = np.max(np.abs(H @ z + g + C.T @ y), initial=0.0)
    primal = max(
        np.max(cz - u, initial=0.0), np.max(np.where(np.isfinite(l), l - cz, 0.0), initial=0.0)
    )
    upper_gap = np.where(y > 0, u - cz, 0.0)
    lower_gap = np.where(y < 0, np.where(np.isfinite(l), cz - l, np.inf), 0.0)
    complementarity = np.max(np.abs(y) * np.abs(upper_gap + lower_gap), initial=0.0)
    return {
        "stationarity": float(stationarity),
        "primal": float(primal),
        "complementarity": float(complementarity),
    }
