"""The three MPC schemes of Section V (OL-MPC, CL-MPC, RCL-MPC), one QP each.

Per horizontal axis the reference follows (9) at the MPC period T, with p_ref piecewise constant:
x_ref^{j+1} = A_T x_ref^j + B_T p_ref^j. The objective (28) and the constraints (19), (29), (30)
make one QP per period, written in the capture points ξ^1 … ξ^N of the reference
(:mod:`~humanoid_rmpc.control.mpc_prediction`: conditioning independent of the horizon):

    z = [ξ_x (N), ξ_y (N), w1 (2), w2 (2) (RCL only)], solved in whitened u = R z (H = I)

- OL-MPC: x_ref^0 = the previous reference propagated (given);
- CL-MPC: x_ref^0 = the measured state x^0 (31);
- RCL-MPC: x_ref^0 = x^0 − (g1 w1 + g2 w2) per axis with w1, w2 ∈ W_t (W, or W ⊕ 𝒩), which
  is exactly x^0 − x_ref^0 ∈ Z (30) for the dead-beat gain (Z = g1 W ⊕ g2 W, see
  ``theory.invariant``).

Constraints (:mod:`~humanoid_rmpc.control.mpc_constraints`): H_j p_ref^j ≤ h̃_j (19) for the
tightened support polygon of each step, and the terminal capture point H_N ξ_ref^N ≤ h̃_N (29).
If that QP is infeasible and ``on_infeasible`` is "relax", the terminal rows get non-negative
slacks s with an exact penalty ρ(Σs + ½|s|²): the least-violation relaxation, reported as
``relaxed`` and counted by the caller.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from humanoid_rmpc.control.mpc_constraints import HorizonConstraints
from humanoid_rmpc.control.mpc_prediction import HorizonCost, MpcWeights, axis_maps
from humanoid_rmpc.control.qp import QpInfeasible, QpResult, make_backend
from humanoid_rmpc.errors import SolverError
from humanoid_rmpc.theory.margins import RobustMargins
from humanoid_rmpc.theory.sets import Polytope

__all__ = ["MpcInfeasible", "MpcInput", "MpcSolution", "MpcWeights", "RobustMpc"]


@dataclass(frozen=True)
class MpcInput:
    """What changes from one MPC period to the next. Arrays are (axes x, y) first."""

    state: np.ndarray  # (2, 2) measured x^0 = [c, ċ] per axis
    reference_state: np.ndarray  # (2, 2) previous reference propagated to now (OL)
    polygons: list[Polytope]  # N tightened support polygons 𝒫_j ⊖ 𝒩 ⊖ KZ (19)
    terminal_polygon: Polytope  # tightened polygon of the terminal CP (29)
    desired_cop: np.ndarray  # (N, 2) p_d for steps 0..N−1 [m]
    desired_com: np.ndarray  # (N, 2) c_d for states 1..N [m]
    desired_com_velocity: np.ndarray  # (N, 2) ċ_d for states 1..N [m/s]
    # (N + 1, 2) v̂_b [m]: the predicted force's CoP-equivalent offset beyond W at steps 0 … N−1
    # and at the terminal state N (``control.force_prediction``); None: nothing predicted
    force_offset: np.ndarray | None = None


@dataclass(frozen=True)
class MpcSolution:
    cop_reference: np.ndarray  # (N, 2) p_ref^j [m]
    initial_reference: np.ndarray  # (2, 2) x_ref^0 per axis
    predicted: np.ndarray  # (N + 1, 2, 2) x_ref^j per axis
    relaxed: bool  # the terminal constraint had to be relaxed
    terminal_violation: float  # [m] max slack used (0 when not relaxed)
    solve_time_us: float  # [µs] the QP backend's call (update and solve)
    iterations: int
    force_offset: np.ndarray | None = None  # (N + 1, 2) v̂_b [m] it was solved with (None: none)

    @property
    def applied_offset(self) -> np.ndarray | None:
        """v̂_b of step 0 (2,) [m], which the tracking reference is integrated with, or None."""
        return None if self.force_offset is None else self.force_offset[0]


class MpcInfeasible(SolverError):
    """The MPC QP is infeasible and the scenario asked not to relax it."""


class MpcFormulation:
    """What one scheme's QP needs that does not change between runs: the horizon maps, the cost
    and its Cholesky factor, the constraint rows of every polygon (built once per setup)."""

    def __init__(
        self,
        scheme: str,
        margins: RobustMargins,
        period: float,
        horizon: int,
        weights: MpcWeights,
        max_rows: int,
        relax_weight: float = 1e4,
    ) -> None:
        if scheme not in ("ol", "cl", "rcl"):
            raise ValueError(f"unknown scheme {scheme!r}")
        self.scheme = scheme
        self.margins = margins
        self.period = period  # [s] T
        self.horizon = N = horizon
        self.weights = weights
        self.max_rows = M = max_rows
        self.relax_weight = relax_weight
        rcl = scheme == "rcl"
        self.maps = maps = axis_maps(
            margins.omega, period, N, margins.tube_generators if rcl else None
        )
        self.cost = HorizonCost(maps, weights, N)
        self.constraints = HorizonConstraints(
            maps, self.cost, N, M, margins.tube_set if rcl else None, relax_weight
        )
        self.n, self.m = self.cost.n, self.constraints.m
        self.identity = np.eye(self.n)
        self.identity_relaxed = np.eye(self.n + M)
        # Outputs from (z of one axis, x^0 of that axis): p^0..p^{N−1}, then c^0..c^N, ċ^0..ċ^N.
        n_y = maps.n_y
        out = np.vstack([maps.cop, maps.com, maps.com_velocity])
        self.out_y, self.out_x0 = out[:, :n_y].T.copy(), out[:, n_y:].T.copy()
        # The same from the whitened u directly: u @ out_u → (2 axes · (3N + 2)).
        Rinv = self.cost.factor_inverse
        self.out_u = np.hstack([Rinv[index, :].T @ self.out_y for index in self.cost.index])
        self.planned: dict = {}  # QP data of planned runs (control.mpc_planned)


class RobustMpc:
    """One scheme's QP, built once with fixed sizes and solved every MPC period (one per run:
    its backends keep the previous period's working set)."""

    def __init__(
        self,
        scheme: str,
        margins: RobustMargins,
        period: float,
        horizon: int,
        weights: MpcWeights,
        max_rows: int,
        solver: str = "daqp",
        on_infeasible: str = "relax",
        relax_weight: float = 1e4,
        formulation: MpcFormulation | None = None,
    ) -> None:
        f = formulation or MpcFormulation(
            scheme, margins, period, horizon, weights, max_rows, relax_weight
        )
        if (f.scheme, f.horizon, f.max_rows) != (scheme, horizon, max_rows):
            raise ValueError("the formulation was built for another scheme, horizon or rows")
        self.formulation = f
        self.scheme, self.margins, self.period, self.weights = scheme, margins, period, weights
        self.horizon, self.max_rows = horizon, max_rows
        self.on_infeasible = on_infeasible
        self.relax_weight = f.relax_weight
        self.maps, self.cost, self.constraints = f.maps, f.cost, f.constraints
        self.n, self.m = f.n, f.m
        self.n_w = 4 if scheme == "rcl" else 0
        self._identity, self._identity_relaxed = f.identity, f.identity_relaxed
        self._out_y, self._out_x0, self._out_u = f.out_y, f.out_x0, f.out_u
        self._sequences: dict[tuple[int, ...], tuple] = {}
        self._backend = make_backend(solver, self.n, self.m)
        self._relaxed_backend = make_backend(solver, self.n + max_rows, self.m + 2 * max_rows)

    def initial_reference_offset(self, data: MpcInput) -> np.ndarray:
        """x_ref^0 for OL/CL, or the point x^0 around which RCL chooses it."""
        return data.reference_state if self.scheme == "ol" else data.state

    def build(self, data: MpcInput) -> tuple[np.ndarray, ...]:
        """The whitened QP (H = I, g, C, l, u) of this period (exposed for tests)."""
        return self._build(data)[0]

    def _build(self, data: MpcInput):
        x0 = self.initial_reference_offset(data)
        offset = data.force_offset
        cop, com = data.desired_cop, data.desired_com
        if offset is not None:  # solved in the effective CoP p + v̂_b (control.force_prediction)
            cop, com = cop + offset[:-1], com + offset[1:]
        g = self.cost.whitened_gradient(x0, cop, com, data.desired_com_velocity)
        entry = self.constraints.sequence(data.polygons, data.terminal_polygon, self._sequences)
        lo, hi = self.constraints.bounds(entry, x0, offset)
        return (self._identity, g, entry.C, lo, hi), entry

    def relaxed_problem(self, problem: tuple, entry: tuple) -> tuple[np.ndarray, ...]:
        """The least-violation QP over [u, u_s] (terminal rows with slacks)."""
        _, g, _, lo, hi = problem
        c = self.constraints
        gr = np.concatenate([g, np.full(self.max_rows, c.relax_scale)])
        return (self._identity_relaxed, gr, c.relaxed(entry), *c.relaxed_bounds(lo, hi))

    def solve(self, data: MpcInput) -> MpcSolution:
        problem, entry = self._build(data)
        try:
            result = self._backend.solve(*problem)
        except QpInfeasible as exc:
            return self.relax(data, exc, (problem, entry))
        return self.solution_from(data, result, relaxed=False)

    def relax(self, data: MpcInput, exc: QpInfeasible, built=None) -> MpcSolution:
        """After the QP of ``data`` was found infeasible (``exc``): the least-violation QP's
        solution, or MpcInfeasible when the scenario does not relax."""
        if self.on_infeasible != "relax":
            raise MpcInfeasible("MPC infeasible", exc.status, exc.problem) from exc
        problem, entry = built if built is not None else self._build(data)
        result = self._relaxed_backend.solve(*self.relaxed_problem(problem, entry))
        return self.solution_from(data, result, relaxed=True)

    def decision(self, u: np.ndarray) -> np.ndarray:
        """z = R⁻¹ u: the capture points ξ^1..N per axis, then RCL's w1, w2."""
        return self.cost.factor_inverse @ u[: self.n]

    def sensitivity(self) -> dict[str, float]:
        """How far p_ref [m], c_ref [m] and ċ_ref [m/s] (any step, either axis) can move per unit
        of |Δu| in the whitened variables: max row norms of their maps (turns a certified
        distance to the optimum, :func:`~humanoid_rmpc.control.qp.distance_bound`, into metres)."""
        N, Rinv = self.horizon, self.cost.factor_inverse
        rows = np.vstack([self._out_y.T @ Rinv[index, :] for index in self.cost.index])
        norms = np.linalg.norm(rows.reshape(2, 3 * N + 2, self.n), axis=2).max(axis=0)
        return {
            "cop": float(norms[:N].max()),
            "com": float(norms[N : 2 * N + 1].max()),
            "com_velocity": float(norms[2 * N + 1 :].max()),
        }

    def solution_from(self, data: MpcInput, result: QpResult, relaxed: bool = False) -> MpcSolution:
        """The MpcSolution of a backend result on :meth:`build`'s QP (or the relaxed one)."""
        N = self.horizon
        x0 = self.initial_reference_offset(data)
        out = (result.z[: self.n] @ self._out_u).reshape(2, -1) + x0 @ self._out_x0  # (2, 3N+2)
        cop = out[:, :N].T
        if data.force_offset is not None:
            cop = cop - data.force_offset[:-1]
        predicted = out[:, N:].reshape(2, 2, N + 1).transpose(2, 0, 1)
        violation = 0.0
        if relaxed:
            violation = (
                float(np.max(result.z[self.n :], initial=0.0)) / self.constraints.relax_scale
            )
        return MpcSolution(
            cop_reference=cop,
            initial_reference=predicted[0],
            predicted=predicted,
            relaxed=relaxed,
            terminal_violation=violation,
            solve_time_us=result.solve_time_us,
            iterations=result.iterations,
            force_offset=data.force_offset,
        )
