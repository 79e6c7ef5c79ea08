"""The MPC of a run whose horizons are all known before it starts: a fixed plan and no
predicted force (the LIPM's closed-form loop, ``app.lipm_loop``).

From one period to the next :class:`~humanoid_rmpc.control.mpc.RobustMpc`'s QP changes through
x^0 (the gradient's x^0 term and the bounds of step 0) and through the horizon's polygons and
desired CoPs, which a fixed plan gives for the whole run. So everything but the x^0 terms is
computed for a block of periods at once (the whole run, when it is short): the gradients' p_d
and c_d parts (one matrix product), the bounds and C of each period's polygon sequence (gathered
from the polygons' padded rows, C one object per sequence of shapes), and the map from x^0 to
the shift of step 0's bounds. A period is then one small product for (g, l, u), the backend's
call, and the loop's own map to the numbers it feeds back (p_ref^0 and x_ref^0 per axis); every
period's plans over the horizon (p_ref and x_ref) follow after the run from the stored
solutions in one product.

The QP of every period is the one ``RobustMpc.build`` makes (tests compare them), solved by the
same backend; a period whose QP is infeasible goes through ``RobustMpc.relax`` as in its
``solve``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from humanoid_rmpc.control.mpc import MpcFormulation, RobustMpc
from humanoid_rmpc.control.qp import QpInfeasible
from humanoid_rmpc.control.qp_backends.daqp_backend import INF

PLANNED_RUNS = 4  # plans whose QP data a formulation keeps
BLOCK = 256  # periods of QP data prepared at once ((n + 2m)·5 floats each)


class PlannedQps(NamedTuple):
    """Every period's QP data of a planned run as affine maps of its x^0 (:func:`planned_qps`):
    (g, l, u) = maps[k] @ x^0 + base[k], x^0 flattened (c_x, ċ_x, c_y, ċ_y)."""

    maps: np.ndarray  # (K, n + 2m, 4): R⁻ᵀ g's x^0 term, then minus the bounds' x^0 term twice
    base: np.ndarray  # (K, n + 2m): the rest of g, l (clipped to ±INF) and u
    C: list[np.ndarray]  # per period (m, n), one object per sequence of shapes


def planned_qps(
    formulation: MpcFormulation,
    polygons: list,
    steps: np.ndarray,
    desired: np.ndarray,
    K: int,
    first: int = 0,
) -> PlannedQps:
    """The QP data of periods ``first`` … ``first + K − 1`` when step i of the run's grid
    (t = iT) has the polygon ``polygons[steps[i]]`` and the desired CoP ``desired[i]``. A whole
    run of at most BLOCK periods is kept on the formulation (built once per setup, like its
    polygons' rows) for the runs of the same plan."""
    whole = first == 0 and K <= BLOCK
    key = (id(polygons), np.asarray(steps).tobytes(), np.asarray(desired).tobytes(), K)
    cache = formulation.planned
    entry = cache.get(key) if whole else None
    if entry is not None and entry[0] is polygons:
        return entry[1]
    N, cost = formulation.horizon, formulation.cost
    window = first + np.arange(K)[:, None] + np.arange(N)[None, :]
    gradient = desired[window].reshape(K, 2 * N) @ cost.w_cop.T  # p_d of steps 0 … N−1
    if cost.w_com is not None:  # c_d of states 1 … N
        gradient += desired[window + 1].reshape(K, 2 * N) @ cost.w_com.T
    # (the desired CoM velocity is zero: its gradient term vanishes)
    rows = formulation.constraints.planned(polygons, steps, K, first)
    n = formulation.n
    maps = np.empty((K, n + 2 * formulation.m, 4))
    maps[:, :n] = cost.w_x0
    maps[:, n:] = -np.concatenate([rows.shift, rows.shift], axis=1)
    base = np.concatenate(
        [gradient, np.clip(rows.lo, -INF, INF), np.clip(rows.hi, -INF, INF)], axis=1
    )
    qps = PlannedQps(maps=maps, base=base, C=rows.C)
    if whole:
        if len(cache) >= PLANNED_RUNS:
            cache.clear()
        cache[key] = (polygons, qps)  # the entry keeps the polygons, so their id, alive
    return qps


class PlannedRun:
    """What :func:`planned_qps` needs for a run of K periods, handing out its QP data a block
    of at most BLOCK periods at a time (memory bounded whatever the run's length)."""

    def __init__(self, formulation, polygons, steps, desired, K: int) -> None:
        self.formulation, self.polygons = formulation, polygons
        self.steps, self.desired, self.periods = steps, desired, K

    def block(self, k: int) -> tuple[int, PlannedQps]:
        """(first period, QP data) of the block holding period k."""
        first = (k // BLOCK) * BLOCK
        count = min(BLOCK, self.periods - first)
        f = self.formulation
        return first, planned_qps(f, self.polygons, self.steps, self.desired, count, first)


class PlannedMpc:
    """``mpc`` over the K periods of a planned run (:func:`planned_qps`), on its DAQP backend."""

    def __init__(self, mpc: RobustMpc, run: PlannedRun) -> None:
        N, K, n, m = mpc.horizon, run.periods, mpc.n, mpc.m
        self.mpc, self.horizon, self.periods, self.n, self.m = mpc, N, K, n, m
        self.open_loop = mpc.scheme == "ol"  # x^0 of the QP: the reference (OL) or the state
        self._run = run
        self._first, self._count = 0, 0  # the periods whose QP data is loaded
        self._identity = mpc._identity
        backend = mpc._backend  # DAQP (bounds clipped once, in planned_qps), else any backend
        self._solve = getattr(backend, "solve_within", backend.solve)
        # y = (p_ref^0, c_ref^0, ċ_ref^0) of x then of y, affine in u and x^0 (per axis)
        f = mpc.formulation
        per_axis = 3 * N + 2
        columns = [0, N, 2 * N + 1]
        self.output_u = f.out_u[:, [a * per_axis + c for a in range(2) for c in columns]].copy()
        self.output_x0 = np.zeros((4, 6))  # x^0 flattened (c_x, ċ_x, c_y, ċ_y) → y
        for a in range(2):
            self.output_x0[2 * a : 2 * a + 2, 3 * a : 3 * a + 3] = f.out_x0[:, columns]
        self._u = np.zeros((K, n))
        self._x0 = np.zeros((K, 4))
        self._relaxed: dict[int, object] = {}  # k → MpcSolution of a relaxed period

    def _load(self, k: int) -> None:
        first, qps = self._run.block(k)
        self._maps, self._base, self._C = qps.maps, qps.base, qps.C
        self._first, self._count = first, len(qps.base)

    def problem(self, k: int, x0: np.ndarray) -> tuple[np.ndarray, ...]:
        """(g, C, l, u) of period k's QP (H = I) from its x^0 (4,) flattened."""
        n, m = self.n, self.m
        if not 0 <= k - self._first < self._count:
            self._load(k)
        i = k - self._first
        v = self._maps[i] @ x0
        v += self._base[i]
        return v[:n], self._C[i], v[n : n + m], v[n + m :]

    def solve(self, k: int, x0: np.ndarray):
        """The QpResult of period k from its x^0 (4,) flattened (c_x, ċ_x, c_y, ċ_y): the
        measured state, OL the tracker's reference; y = u @ output_u + x^0 @ output_x0. Raises
        QpInfeasible (then :meth:`relax`) or SolverError as the backend does."""
        g, C, lo, hi = self.problem(k, x0)
        result = self._solve(self._identity, g, C, lo, hi)
        self._u[k] = result.z
        self._x0[k] = x0
        return result

    def relax(self, k: int, data, exc: QpInfeasible):
        """The relaxed period k (``data``: its MpcInput), as ``RobustMpc.solve`` relaxes."""
        solution = self.mpc.relax(data, exc)
        self._relaxed[k] = solution
        return solution

    def plans(self, periods: int) -> tuple[np.ndarray, np.ndarray]:
        """p_ref^0 … p_ref^{N−1} (periods, N, 2) and x_ref^0 … x_ref^N (periods, N + 1, 2, 2) of
        the first ``periods`` periods, as ``RobustMpc.solution_from`` gives them."""
        N, f = self.horizon, self.mpc.formulation
        out = (self._u[:periods] @ f.out_u).reshape(periods, 2, -1)
        out += self._x0[:periods].reshape(-1, 2, 2) @ f.out_x0  # (periods, axis, 3N + 2)
        cop = out[:, :, :N].transpose(0, 2, 1)
        predicted = out[:, :, N:].reshape(periods, 2, 2, N + 1).transpose(0, 3, 1, 2)
        for k, solution in self._relaxed.items():
            if k < periods:
                cop[k], predicted[k] = solution.cop_reference, solution.predicted
        return cop, predicted
