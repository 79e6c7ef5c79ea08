"""The constraints of the three schemes, (19), (29), (30), as rows over the whitened variables.

A polygon's half-planes are paired with their opposites into two-sided rows lo ≤ n·x ≤ hi (a
sole, a double-support hull of two parallel soles and a symmetric W have only such pairs): half
the rows, and a flat W (no uncertainty along x) becomes an equality instead of two opposite
inequalities, with no interior. Rows, for N steps and polygons padded to M rows (a padding row
is −1 ≤ 0 · u ≤ 1, never active):

- (19)  H_j p^j ∈ [lo_j, hi_j], j = 0 … N−1: with p^j = (a ξ^j − ξ^{j+1})/(a − 1) only ξ^0
  (hence x^0) enters a bound, that of step 0;
- (29)  H_N ξ^N ∈ [lo_N, hi_N]: the terminal capture point, a decision variable itself;
- (30)  w1, w2 ∈ W_t (RCL only): the same rows every period.

In the whitened variables u = R z a row c of C becomes c R⁻¹. The rows of p_a^j R⁻¹ are computed
once, so a new polygon sequence costs one batched (M × 2)·(2 × n) product per step, O(N M n),
instead of the O(m n²) of C R⁻¹; a sequence seen before (standing, or the same steps again) is
taken from a cache, and the same C object lets a backend skip re-reading it.

Common rows: when a plan's polygons have at most COMMON_ROWS distinct normals between them (a
walk of one heading: the soles' two, and one more per kind of double-support hull), every
polygon is written in all of them (``use_common_rows``), its own rows with its bounds and the
others at its support pushed out by REDUNDANT_GAP, never active. The feasible sets are the same,
and every sequence of the plan's polygons has the same C: a backend keeps its factorisation and
working set from period to period instead of re-reading a new C whenever a phase enters the
horizon.

Relaxation: each terminal row gets a slack s ≥ 0, lo − s ≤ n·ξ^N ≤ hi + s, with the exact
penalty ρ(Σs + ½|s|²) (at most one side of a pair is violated, so this is the least violation
of the one-sided rows); whitened, u_s = √ρ s, so the relaxed QP keeps H = I.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from humanoid_rmpc.control.mpc_prediction import AxisMaps, HorizonCost
from humanoid_rmpc.theory.sets import Polytope

CACHE_SIZE = 64  # polygon sequences kept (a walking gait cycles through ~20)
PAIR_TOL = 1e-9  # unit normals this close to opposite make one two-sided row
# [m] a redundant row of the common rows lies this far outside the polygon's support: it can
# never be active (no degenerate vertex where three rows meet), and the set is unchanged
REDUNDANT_GAP = 1e-4
COMMON_ROWS = 6  # a plan with at most this many distinct two-sided normals shares them


class Sequence(NamedTuple):
    """The constraints of one polygon sequence, less the x^0 term of step 0's bounds."""

    C: np.ndarray  # (m, n) whitened rows (shared by sequences of the same shapes)
    lo: np.ndarray  # (m,)
    hi: np.ndarray  # (m,)
    first_rows: np.ndarray  # (M, 2) the normals of step 0
    rows: np.ndarray  # (N + 1, M, 2) the normals of every step and the terminal polygon
    relaxed: dict  # the relaxed QP's C, built when first needed
    polygons: tuple  # keeps the polygons (and so their ids) alive


class PlannedRows(NamedTuple):
    """The constraints of every period of a planned run (:meth:`HorizonConstraints.planned`)."""

    C: list[np.ndarray]  # per period (m, n), one object per sequence of shapes
    lo: np.ndarray  # (K, m) without the x^0 term of step 0
    hi: np.ndarray  # (K, m)
    shift: np.ndarray  # (K, m, 4) the x^0 term: lo − shift @ x^0 (rows past step 0: zero)


def two_sided_rows(polygon: Polytope) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(normals (k, 2), lo (k,), hi (k,)) with {x | lo ≤ normals x ≤ hi} = the polygon.

    Normals point into the half-plane x > 0 (or along +y) and are sorted by angle, so polygons
    of the same orientation get the same rows in the same order."""
    H, h = polygon.H, polygon.h
    rows, paired = [], set()
    for i in range(len(h)):
        if i in paired:
            continue
        n = H[i]
        forward = n[0] > PAIR_TOL or (abs(n[0]) <= PAIR_TOL and n[1] > 0)
        opposite = [j for j in range(i + 1, len(h)) if np.abs(H[j] + n).max() < PAIR_TOL]
        if opposite:
            j = opposite[0]
            paired.add(j)
            hi, lo = (h[i], -h[j]) if forward else (h[j], -h[i])
        else:
            hi, lo = (h[i], -np.inf) if forward else (np.inf, -h[i])
        rows.append((n if forward else -n, lo, hi))
    rows.sort(key=lambda r: np.arctan2(r[0][1], r[0][0]))
    return (
        np.array([r[0] for r in rows]).reshape(-1, 2),
        np.array([r[1] for r in rows]),
        np.array([r[2] for r in rows]),
    )


class HorizonConstraints:
    def __init__(
        self,
        maps: AxisMaps,
        cost: HorizonCost,
        horizon: int,
        max_rows: int,
        tube_set: Polytope | None,
        relax_weight: float,
    ) -> None:
        N, M, n = horizon, max_rows, cost.n
        self.horizon, self.max_rows, self.n = N, M, n
        Rinv, index, n_y = cost.factor_inverse, cost.index, maps.n_y
        self._cop_rows = np.stack(
            [maps.cop[:, :n_y] @ Rinv[index[axis], :] for axis in range(2)], axis=1
        )  # (N, 2 axes, n): p_a^j's row, whitened
        self._cop0_x0 = maps.cop[0, n_y:].copy()  # p_a^0 = … + this · x_a^0
        self._terminal_rows = Rinv[index[:, N - 1], :]  # (2, n): ξ_x^N, ξ_y^N
        tail, tail_lo, tail_hi = np.zeros((0, n)), np.zeros(0), np.zeros(0)
        if tube_set is not None:
            normals, lo, hi = two_sided_rows(tube_set)
            w1, w2 = Rinv[index[:, N], :], Rinv[index[:, N + 1], :]  # (2, n) each
            tail = np.vstack([normals @ w1, normals @ w2])
            tail_lo, tail_hi = np.concatenate([lo, lo]), np.concatenate([hi, hi])
        self._tail, self._tail_lo, self._tail_hi = tail, tail_lo, tail_hi
        self.m = N * M + M + len(tail)
        self.relax_scale = float(np.sqrt(relax_weight))  # u_s = √ρ s
        self._common: np.ndarray | None = None  # rows every polygon is written in, if any
        self._slots: dict[int, tuple[Polytope, int]] = {}  # id(polygon) → (polygon, slot)
        self._shapes: dict[bytes, int] = {}  # normals → shape
        self._slot_of: dict[int, int] = {}  # id(polygon) → slot, for the fast path
        self._slot_shape = np.zeros(0, dtype=np.intp)  # slot → shape
        self._rows = np.zeros((0, M, 2))  # padded two-sided rows per shape
        self._lo = np.zeros((0, M))
        self._hi = np.zeros((0, M))

    def use_common_rows(self, normals: np.ndarray) -> None:
        """Write every polygon whose normals are among ``normals`` (k ≤ max_rows, two-sided,
        as :func:`two_sided_rows` orients them) in all of them: its own rows, and redundant
        ones at its support pushed out by REDUNDANT_GAP. The feasible sets do not change, but
        all such polygons share one shape, so a run's C stays the same object from period to
        period (DAQP then never re-reads it). Call before the first polygon is registered."""
        if len(normals) > self.max_rows or self._slots:
            raise ValueError("common rows: too many for max_rows, or polygons already registered")
        self._common = np.asarray(normals, dtype=float).reshape(-1, 2)

    def _rows_of(self, polygon: Polytope) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        normals, lo, hi = two_sided_rows(polygon)
        common = self._common
        if common is None:
            return normals, lo, hi
        match = np.abs(normals[:, None, :] - common[None, :, :]).max(axis=2) < PAIR_TOL
        if not match.any(axis=1).all():  # a normal of its own: its own shape
            return normals, lo, hi
        own = match.argmax(axis=1)
        lows = -np.array([polygon.support(-n) for n in common]) - REDUNDANT_GAP
        highs = np.array([polygon.support(n) for n in common]) + REDUNDANT_GAP
        lows[own], highs[own] = lo, hi
        return common.copy(), lows, highs

    def register(self, polygons) -> None:
        """Precompute the rows of polygons the runs will use (else done on first sight)."""
        for polygon in polygons:
            self._slot(polygon)

    @property
    def terminal(self) -> slice:
        """The rows of (29)."""
        N, M = self.horizon, self.max_rows
        return slice(N * M, N * M + M)

    def _slot(self, polygon: Polytope) -> int:
        """Index of a polygon's padded bounds (registered on first sight; the registry keeps
        the polygon itself, so a reused id() cannot alias). Polygons with the same normals
        (soles of one orientation, hulls of one stance) share a shape: the same rows of C."""
        entry = self._slots.get(id(polygon))
        if entry is not None and entry[0] is polygon:
            return entry[1]
        normals, lo, hi = self._rows_of(polygon)
        k = len(normals)
        if k > self.max_rows:
            raise ValueError(f"polygon needs {k} rows, more than max_rows = {self.max_rows}")
        rows = np.zeros((self.max_rows, 2))
        rows[:k] = normals
        shape_key = np.round(rows, 12).tobytes()
        shape = self._shapes.setdefault(shape_key, len(self._shapes))
        if shape == len(self._rows):
            self._rows = np.concatenate([self._rows, rows[None]])
        slot = len(self._lo)
        lows, highs = -np.ones((1, self.max_rows)), np.ones((1, self.max_rows))
        lows[0, :k], highs[0, :k] = lo, hi
        self._lo = np.concatenate([self._lo, lows])
        self._hi = np.concatenate([self._hi, highs])
        self._slot_shape = np.append(self._slot_shape, shape)
        self._slots[id(polygon)] = (polygon, slot)
        self._slot_of[id(polygon)] = slot  # safe: _slots keeps the polygon, so its id, alive
        return slot

    def sequence(self, polygons: list[Polytope], terminal: Polytope, cache: dict) -> Sequence:
        """C, the bounds without the x^0 term and the rows of step 0 for a polygon sequence,
        kept in ``cache`` (one per solver, so that a run's cost does not depend on the runs
        before it): per sequence of polygons, and C per sequence of shapes (a periodic gait
        goes through the same few)."""
        key = (*map(id, polygons), id(terminal))
        entry = cache.get(key)
        if entry is not None:  # the entry holds the polygons alive: their ids are theirs
            return entry
        if len(polygons) != self.horizon:
            raise ValueError(f"expected {self.horizon} polygons, got {len(polygons)}")
        N = self.horizon
        try:  # registered polygons: one C-level lookup each
            slots = np.fromiter(map(self._slot_of.__getitem__, key), np.intp, N + 1)
        except KeyError:
            slots = np.array([self._slot(p) for p in (*polygons, terminal)])
        shapes, shaped = self._shaped(self._slot_shape[slots], cache)
        lo = np.concatenate([self._lo[slots].ravel(), self._tail_lo])
        hi = np.concatenate([self._hi[slots].ravel(), self._tail_hi])
        if len(cache) >= CACHE_SIZE:
            cache.clear()
            cache[shapes] = shaped
        entry = cache[key] = Sequence(
            shaped[0], lo, hi, shaped[1], shaped[3], shaped[2], (*polygons, terminal)
        )
        return entry

    def _shaped(self, shape_index: np.ndarray, cache: dict) -> tuple[bytes, tuple]:
        """(key, (C, step 0's normals, {}, every step's normals)) of a sequence of shapes
        (N + 1,), built on first sight and kept in ``cache``."""
        shapes = shape_index.tobytes()
        shaped = cache.get(shapes)
        if shaped is None:
            N, M = self.horizon, self.max_rows
            H = self._rows[shape_index]  # (N + 1, M, 2)
            C = np.empty((self.m, self.n))
            C[: N * M] = (H[:N] @ self._cop_rows).reshape(N * M, self.n)
            C[self.terminal] = H[N] @ self._terminal_rows
            C[N * M + M :] = self._tail
            shaped = cache[shapes] = (C, H[0], {}, H)
        return shapes, shaped

    def planned(
        self, polygons: list[Polytope], steps: np.ndarray, periods: int, first: int = 0
    ) -> PlannedRows:
        """The constraints of periods ``first`` … ``first + periods − 1`` of a run whose step i
        has the polygon ``polygons[steps[i]]`` (period k: steps k … k + N − 1, the last also
        terminal), gathered at once (``control.mpc_planned``)."""
        N, M, K = self.horizon, self.max_rows, periods
        slot = np.array([self._slot(p) for p in polygons], dtype=np.intp)
        window = first + np.arange(K)[:, None] + np.minimum(np.arange(N + 1), N - 1)[None, :]
        slots = slot[np.asarray(steps)[window]]  # (K, N + 1)
        tail = len(self._tail_lo)
        lo = np.empty((K, self.m))
        hi = np.empty((K, self.m))
        lo[:, : (N + 1) * M] = self._lo[slots].reshape(K, -1)
        hi[:, : (N + 1) * M] = self._hi[slots].reshape(K, -1)
        lo[:, self.m - tail :] = self._tail_lo
        hi[:, self.m - tail :] = self._tail_hi
        shape_index = self._slot_shape[slots]
        unique, which = np.unique(shape_index, axis=0, return_inverse=True)
        cache: dict = {}
        C = [self._shaped(row, cache)[1][0] for row in unique]
        # step 0's bounds less H_0 p^0's x^0 part: a map from x^0 (2 axes × [c, ċ]) per row
        first = self._rows[shape_index[:, 0]]  # (K, M, 2 axes)
        shift = np.zeros((K, self.m, 2, 2))
        shift[:, :M] = first[:, :, :, None] * self._cop0_x0
        return PlannedRows(
            C=[C[i] for i in np.ravel(which)], lo=lo, hi=hi, shift=shift.reshape(K, self.m, 4)
        )

    def bounds(
        self, entry: Sequence, x0: np.ndarray, offset: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """(l, u) of this period: step 0's rows less H_0 p^0's x^0 part; with a predicted
        force's ``offset`` v̂_b (N + 1, 2) [m], each polygon of (19) and (29) moved by its step's
        (its rows bound the effective CoP p + v̂_b, and the terminal CP that it holds at rest)."""
        shift = entry.first_rows @ (x0 @ self._cop0_x0)
        lo, hi = entry.lo.copy(), entry.hi.copy()
        lo[: self.max_rows] -= shift
        hi[: self.max_rows] -= shift
        if offset is not None:
            moved = np.einsum("jmk,jk->jm", entry.rows, offset).ravel()  # padding rows: zero
            lo[: len(moved)] += moved
            hi[: len(moved)] += moved
        return lo, hi

    def relaxed(self, entry: Sequence) -> np.ndarray:
        """C of the relaxed QP over [u, u_s]: the m rows (the terminal ones for their upper
        side, less u_s/√ρ), the terminal rows again for their lower side (plus u_s/√ρ), and
        u_s ≥ 0 (cached with the sequence)."""
        extra = entry.relaxed
        if "C" not in extra:
            M, m, n = self.max_rows, self.m, self.n
            C = np.zeros((m + 2 * M, n + M))
            C[:m, :n] = entry.C
            C[self.terminal, n:] = -np.eye(M) / self.relax_scale
            C[m : m + M, :n] = entry.C[self.terminal]
            C[m : m + M, n:] = np.eye(M) / self.relax_scale
            C[m + M :, n:] = np.eye(M)
            extra["C"] = C
        return extra["C"]

    def relaxed_bounds(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        M, t = self.max_rows, self.terminal
        terminal_lo = lo[t].copy()
        lo = lo.copy()
        lo[t] = -np.inf
        lower = np.concatenate([lo, terminal_lo, np.zeros(M)])
        upper = np.concatenate([hi, np.full(2 * M, np.inf)])
        return lower, upper
