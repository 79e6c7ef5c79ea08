"""The MPC with footstep variables (Herdt et al. 2010) on the robust margins, one QP a period.

Decision variables, per horizontal axis a: the capture points ξ^1 … ξ^N of the reference (as in
:mod:`~humanoid_rmpc.control.mpc`), RCL's tube coordinates w1, w2, and the positions f_1 … f_F
of the footsteps of the horizon that are not frozen (:mod:`humanoid_rmpc.plan.footstep_horizon`):

    y_a = [ξ_a (N), w_a (2, RCL), f_a (F)],   z = [y_x, y_y],   solved in whitened u = R z.

Per period the data are d_a = [x^0_a (2), the fixed soles' coordinates (Q), the planned
strides (F)]; every cost residual and constraint row is affine in (y, d), with matrices that
depend only on the horizon's structure (which soles support which step, which are variables,
the sole shapes): they are built once per structure and kept, so a period costs two small
matrix-vector products and the backend's solve.

Cost: (28) with p_d, c_d following the feet (p_d^j = the step's anchor Σ λ_i f_i), plus the
stride term α_f |f_i − f_stance(i) − Δ_i|² (Δ_i the planned offset from the sole it steps
from). Constraints, each a two-sided row:

- (19) in the sole's frame: H_j (p^j − Σ λ_i f_i) ∈ [lo_j, hi_j] (or H_j p^j for a double
  support whose soles are both known);
- (29) on ξ^N in the last step's support, which moves with its footstep;
- (30) w1, w2 ∈ W_t (RCL);
- reachability: f_i − f_stance(i) in the stance sole's frame (:mod:`humanoid_rmpc.plan.reach`).

As in the fixed-footstep MPC, an infeasible QP can be relaxed on the terminal rows (least
violation, exact penalty ρ(Σs + ½|s|²)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from humanoid_rmpc.control.footstep_structure import RowCache, Structure, build_structure
from humanoid_rmpc.control.mpc import MpcInfeasible, MpcSolution, MpcWeights
from humanoid_rmpc.control.mpc_constraints import two_sided_rows
from humanoid_rmpc.control.mpc_prediction import axis_maps
from humanoid_rmpc.control.qp import QpInfeasible, make_backend
from humanoid_rmpc.plan.footstep_horizon import FootstepHorizon
from humanoid_rmpc.theory.margins import RobustMargins

CACHE_SIZE = 256  # horizon structures kept (a walking gait goes through a few dozen)


@dataclass(frozen=True)
class FootstepInput:
    state: np.ndarray  # (2, 2) measured x^0 per axis [c, ċ]
    reference_state: np.ndarray  # (2, 2) previous reference propagated to now (OL)
    horizon: FootstepHorizon
    force_offset: np.ndarray | None = None  # (N + 1, 2) v̂_b [m] per step (MpcInput's)


@dataclass(frozen=True)
class FootstepSolution(MpcSolution):
    footsteps: np.ndarray = None  # (F, 2) [m] the footstep variables, in time order
    cost: float = 0.0  # value of the objective (without the relaxation's penalty)


class FootstepMpc:
    """The footstep QP of one scheme, solved every period (its backends keep their working
    sets); matrices are kept per horizon structure."""

    def __init__(
        self,
        scheme: str,
        margins: RobustMargins,
        period: float,
        horizon: int,
        weights: MpcWeights,
        stride_weight: float,
        solver: str = "daqp",
        on_infeasible: str = "relax",
        relax_weight: float = 1e4,
    ) -> None:
        if scheme not in ("ol", "cl", "rcl"):
            raise ValueError(f"unknown scheme {scheme!r}")
        self.scheme, self.margins, self.period, self.horizon = scheme, margins, period, horizon
        self.weights, self.stride_weight = weights, stride_weight
        self.solver, self.on_infeasible = solver, on_infeasible
        self.relax_scale = float(np.sqrt(relax_weight))
        rcl = scheme == "rcl"
        self.n_w = 2 if rcl else 0
        self.maps = axis_maps(
            margins.omega, period, horizon, margins.tube_generators if rcl else None
        )
        self.tube = two_sided_rows(margins.tube_set) if rcl else None
        out = np.vstack([self.maps.cop, self.maps.com, self.maps.com_velocity])
        k = horizon + self.n_w
        self._out_y, self._out_x0 = out[:, :k].copy(), out[:, k:].copy()
        self._structures: dict[tuple, Structure] = {}
        self._backends: dict[tuple[int, int], object] = {}
        self._polygon_rows = RowCache()

    # ---- structure -----------------------------------------------------------------------

    def structure(self, horizon: FootstepHorizon, offsets: bool = False) -> Structure:
        """The matrices of this horizon's structure (built on first sight), with data columns
        for a predicted force's offsets when ``offsets``."""
        key = (horizon.key, offsets)
        entry = self._structures.get(key)
        if entry is None:
            if len(self._structures) >= CACHE_SIZE:
                self._structures.clear()
            entry = self._structures[key] = build_structure(
                horizon,
                self.maps,
                self.weights,
                self.stride_weight,
                self.tube,
                self._out_y,
                self._polygon_rows,
                offsets,
            )
        return entry

    # ---- one period ----------------------------------------------------------------------

    def data(self, data: FootstepInput, st: Structure) -> np.ndarray:
        """d per axis (2, n_d): [x^0, fixed soles, strides (, v̂_b^0 … v̂_b^N)]."""
        hz = data.horizon
        x0 = data.reference_state if self.scheme == "ol" else data.state
        parts = [x0]
        if len(st.fixed):
            parts.append(np.array([hz.placements[i].position for i in st.fixed]).T)
        if hz.variables:
            parts.append(np.array([hz.placements[i].stride for i in hz.variables]).T)
        if data.force_offset is not None:
            parts.append(np.asarray(data.force_offset).T)
        return np.hstack(parts)

    def build(self, data: FootstepInput) -> tuple:
        """The whitened QP (H = I, g, C, l, u) of this period, and its structure."""
        st = self.structure(data.horizon, data.force_offset is not None)
        d = self.data(data, st)
        g = (st.Gw @ d.T).T.ravel()
        lo, hi = st.lo.copy(), st.hi.copy()
        for rows, j in st.absolute:  # a fixed double-support hull: bounds of this period
            step = data.horizon.steps[min(j, self.horizon - 1)]
            _, lo[rows], hi[rows] = self._polygon_rows(step.polygon)
        shift = st.S @ d.ravel()
        return (st.identity, g, st.C, lo - shift, hi - shift), st, d

    def _backend(self, n: int, m: int):
        backend = self._backends.get((n, m))
        if backend is None:
            backend = self._backends[(n, m)] = make_backend(self.solver, n, m)
        return backend

    def solve(self, data: FootstepInput) -> FootstepSolution:
        problem, st, d = self.build(data)
        _, g, C, lo, hi = problem
        try:
            result = self._backend(*C.shape[::-1]).solve(*problem)
            relaxed = False
        except QpInfeasible as exc:
            if self.on_infeasible != "relax":
                raise MpcInfeasible("footstep MPC infeasible", exc.status, exc.problem) from exc
            try:
                result = self._backend_relaxed(st).solve(*self.relaxed_problem(problem, st))
            except QpInfeasible as hard:  # rows other than (29)'s (the CoP's, the reach) conflict
                raise MpcInfeasible(
                    "footstep MPC infeasible with (29) relaxed", hard.status, hard.problem
                ) from hard
            relaxed = True
        return self.solution(data, st, d, result, relaxed)

    def relaxed_problem(self, problem: tuple, st: Structure) -> tuple:
        """The least-violation QP over [u, u_s], u_s = √ρ s on the terminal rows."""
        _, g, C, lo, hi = problem
        t, k = st.terminal, st.terminal.stop - st.terminal.start
        m, n = C.shape
        if st.relaxed_C is None:
            R = np.zeros((m + 2 * k, n + k))
            R[:m, :n] = C
            R[t, n:] = -np.eye(k) / self.relax_scale
            R[m : m + k, :n] = C[t]
            R[m : m + k, n:] = np.eye(k) / self.relax_scale
            R[m + k :, n:] = np.eye(k)
            st.relaxed_C = R
        lower, upper = lo.copy(), hi.copy()
        lower[t] = -np.inf
        lower = np.concatenate([lower, lo[t], np.zeros(k)])
        upper = np.concatenate([upper, np.full(2 * k, np.inf)])
        gr = np.concatenate([g, np.full(k, self.relax_scale)])
        return np.eye(n + k), gr, st.relaxed_C, lower, upper

    def _backend_relaxed(self, st: Structure):
        m, n = st.C.shape
        k = st.terminal.stop - st.terminal.start
        return self._backend(n + k, m + 2 * k)

    def solution(self, data, st: Structure, d, result, relaxed: bool) -> FootstepSolution:
        N = self.horizon
        n = 2 * st.n_y
        u = result.z[:n].reshape(2, st.n_y)
        out = u @ st.out_u + d[:, :2] @ self._out_x0.T  # (2, 3N + 2)
        predicted = out[:, N:].reshape(2, 2, N + 1).transpose(2, 0, 1)
        residual = u @ st.residual_u + d @ st.E.T
        violation = 0.0
        if relaxed:
            violation = float(np.max(result.z[n:], initial=0.0)) / self.relax_scale
        cop = out[:, :N].T  # effective CoPs p + v̂_b when a force is predicted
        if data.force_offset is not None:
            cop = cop - data.force_offset[:-1]
        return FootstepSolution(
            cop_reference=cop,
            initial_reference=predicted[0],
            predicted=predicted,
            relaxed=relaxed,
            terminal_violation=violation,
            solve_time_us=result.solve_time_us,
            iterations=result.iterations,
            force_offset=data.force_offset,
            footsteps=(u @ st.steps_u).T,
            cost=float(np.vdot(residual, residual)),
        )
