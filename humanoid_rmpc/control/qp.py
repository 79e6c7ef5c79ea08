"""Dense inequality-constrained QP backends behind one interface.

    minimise ½ zᵀ H z + gᵀ z   subject to   l ≤ C z ≤ u

Each backend (one module each under :mod:`humanoid_rmpc.control.qp_backends`) is set up once
with fixed sizes and re-solved with new data every MPC period; a backend may skip re-reading
H or C when it is handed the same array object as last time (the MPC caches them). A failed
setup or solve raises :class:`SolverError` with the backend's status; it never returns None.
Rows without a lower bound carry ``l = -inf``.

- ``daqp``: dual active set (DAQP), the MPC's solver: exact active-set solutions; with the
  MPC's H = I its setup is a copy of C, so a new constraint matrix costs O(m n);
- ``proxsuite``: ProxQP dense (ProxSuite), ``piqp``: proximal interior point (PIQP, dense), and
  ``clarabel``: interior point (Clarabel, a new solver per QP): measured side by side in the
  benchmarks, not offered to scenarios (see each module for why).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from humanoid_rmpc.errors import SolverError

# Backends a scenario may name (each passes the paper scenarios over whole runs, tested), and
# all of them, the measured ones included.
MPC_SOLVERS = ("daqp",)
BACKENDS = {
    name: f"humanoid_rmpc.control.qp_backends.{name}_backend"
    for name in ("daqp", "proxsuite", "piqp", "clarabel")
}


@dataclass(frozen=True)
class QpResult:
    z: np.ndarray  # primal solution
    multipliers: np.ndarray  # multipliers of the rows of C (>0: upper bound active, <0: lower)
    status: str
    iterations: int
    solve_time_us: float  # [µs] wall time of the solver call (data update and solve)


class QpInfeasible(SolverError):
    """The QP has no feasible point (as declared by the backend)."""


class QpBackend(Protocol):
    name: str

    def solve(self, H, g, C, l, u) -> QpResult: ...


def make_backend(name: str, n: int, m: int) -> QpBackend:
    """A backend for QPs of n variables and m inequality rows."""
    if name not in BACKENDS:
        raise ValueError(f"unknown QP backend {name!r} (expected one of {', '.join(BACKENDS)})")
    return importlib.import_module(BACKENDS[name]).Backend(n, m)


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
    dual = max(
        np.max(np.where(np.isfinite(u), 0.0, y), initial=0.0),
        np.max(np.where(np.isfinite(l), 0.0, -y), initial=0.0),
    )  # a multiplier of the wrong sign for a row without that bound
    return {
        "stationarity": float(stationarity),
        "primal": float(primal),
        "complementarity": float(complementarity),
        "dual": float(dual),
    }


def distance_bound(H, g, C, l, u, result: QpResult) -> float:
    """A certified bound on |z − z*| for a strictly convex QP, from a primal-dual pair.

    With r = Hz + g + Cᵀy the stationarity residual, y₊ = max(y, 0), y₋ = max(−y, 0), the
    duality gap of (z, y) is ½ rᵀH⁻¹r + y₊ᵀ(u − Cz) + y₋ᵀ(Cz − l) (no cancellation: every term
    is small at a solution), and for a feasible z strong convexity gives
    ½ λ_min(H) |z − z*|² ≤ gap. Infinite when a multiplier has no bound to push on."""
    z, y = result.z, result.multipliers
    y_up, y_low = np.maximum(y, 0.0), np.maximum(-y, 0.0)
    if np.any((y_up > 0) & ~np.isfinite(u)) or np.any((y_low > 0) & ~np.isfinite(l)):
        return float("inf")
    cz = C @ z
    r = H @ z + g + C.T @ y
    up = np.where(y_up > 0, u - cz, 0.0)
    low = np.where(y_low > 0, cz - l, 0.0)
    gap = 0.5 * r @ np.linalg.solve(H, r) + y_up @ np.abs(up) + y_low @ np.abs(low)
    return float(np.sqrt(2.0 * gap / np.linalg.eigvalsh(H)[0]))
