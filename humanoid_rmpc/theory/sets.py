"""Convex polytopes in H-representation P = {x ∈ R^d | H x ≤ h}: intervals (d=1), polygons (d=2).

Rows are normalised to unit outward normals on entry, so h_i is the signed distance of facet i
from the origin and a Pontryagin difference is a shift of each half-plane (footnote 2 of the
paper). Operations that need vertices (Minkowski sum, linear maps, signed distance) exist for
d ≤ 2; the support function, containment, Pontryagin difference, emptiness and the gauge also
work for any d (with scipy's LP where no closed form exists).

Lower-dimensional sets are represented exactly: a point or a segment in R² gets a correct
H-representation (two opposite rows fix its line, two more its ends), ``vertices()`` returns one
or two rows for them, and their area is 0. Sets are assumed bounded; ``vertices()`` raises
ValueError for an unbounded H-representation. Vertices closer than ~1e-11 (relative to the
set's size) to the line through their neighbours are dropped, so a polygon rebuilt from its
H-representation may differ from the exact one by that much. Polytopes compare by identity: use
``contains_set`` both ways for set equality.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

from humanoid_rmpc.errors import EmptySetError

_REL_TOL = 1e-11  # relative tolerance for degeneracy, duplicates and vertex feasibility [-]
_PAIRWISE_MAX_ROWS = 64  # up to this many rows, 2-D vertices come from all row pairs (no LP)


def _as_points(x: np.ndarray | float, dim: int) -> tuple[np.ndarray, bool]:
    """Points as an (n, dim) array, and whether a single point (dim,) or a scalar was given."""
    pts = np.asarray(x, dtype=float)
    single = pts.ndim == 0 or (pts.ndim == 1 and pts.size == dim)
    if pts.ndim == 1 and not single and dim == 1:
        return pts[:, None], False
    if not single and (pts.ndim != 2 or pts.shape[1] != dim):
        raise ValueError(f"points must have shape ({dim},) or (n, {dim}), got {pts.shape}")
    return pts.reshape(-1, dim), single


def _perp(v: np.ndarray) -> np.ndarray:
    """Rotate 2-D vectors (..., 2) by +90°."""
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def _hull_2d(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise vertices of conv(points) in R², without duplicates or collinear points.

    Returns one row for a point, two for a segment, three or more for a polygon.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    scale = max(float(np.abs(pts).max()), 1e-300)
    centre = pts.mean(axis=0)
    rel = pts - centre
    extent = float(np.linalg.norm(rel, axis=1).max())
    if extent <= _REL_TOL * scale:
        return centre[None, :]
    _, _, vt = np.linalg.svd(rel, full_matrices=False)
    thickness = float(np.abs(rel @ vt[1]).max())
    if thickness > _REL_TOL * scale:
        try:
            verts = pts[ConvexHull(pts).vertices]
        except QhullError:
            verts = None
        if verts is not None:
            verts = _drop_collinear(verts, _REL_TOL * scale)
            if len(verts) >= 3:
                return verts
    along = rel @ vt[0]
    return pts[[int(np.argmin(along)), int(np.argmax(along))]]


def _drop_collinear(verts: np.ndarray, tol: float) -> np.ndarray:
    """Remove vertices of a ccw polygon lying within tol of the line through their neighbours."""
    changed = True
    while changed and len(verts) >= 3:
        prev, nxt = np.roll(verts, 1, axis=0), np.roll(verts, -1, axis=0)
        edge = nxt - prev
        length = np.linalg.norm(edge, axis=1)
        cross = np.abs(edge[:, 0] * (verts - prev)[:, 1] - edge[:, 1] * (verts - prev)[:, 0])
        dist = np.where(length > 0.0, cross / np.maximum(length, 1e-300), 0.0)
        flat = np.flatnonzero(dist <= tol)
        changed = flat.size > 0
        if changed:
            verts = np.delete(verts, flat[0], axis=0)
    return verts


def _rows_from_ccw_vertices(verts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Minimal H-representation of the polygon (or segment, or point) with these ccw vertices."""
    if len(verts) == 1:
        p = verts[0]
        return np.vstack([np.eye(2), -np.eye(2)]), np.concatenate([p, -p])
    if len(verts) == 2:
        a, b = verts
        t = (b - a) / np.linalg.norm(b - a)
        n = _perp(t)
        return np.array([n, -n, t, -t]), np.array([n @ a, -(n @ a), t @ b, -(t @ a)])
    edges = np.roll(verts, -1, axis=0) - verts
    normals = -_perp(edges)  # outward for a ccw polygon: (e_y, -e_x)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return normals, np.einsum("ij,ij->i", normals, verts)


def _bounded_2d(H: np.ndarray) -> bool:
    """True iff the unit normals positively span R² (every direction is blocked by some row)."""
    if len(H) < 3:
        return False
    ang = np.sort(np.arctan2(H[:, 1], H[:, 0]))
    gaps = np.diff(np.concatenate([ang, [ang[0] + 2.0 * np.pi]]))
    return bool(gaps.max() < np.pi - 1e-12)


def _pairwise_vertices(H: np.ndarray, h: np.ndarray, tol: float) -> np.ndarray:
    """Feasible intersections of all row pairs of {H x ≤ h} (chunked to bound memory)."""
    ii, jj = np.triu_indices(len(h), 1)
    found = []
    for start in range(0, len(ii), 4096):
        i, j = ii[start : start + 4096], jj[start : start + 4096]
        det = H[i, 0] * H[j, 1] - H[i, 1] * H[j, 0]
        ok = np.abs(det) > 1e-12
        i, j, det = i[ok], j[ok], det[ok]
        x = (h[i] * H[j, 1] - h[j] * H[i, 1]) / det
        y = (H[i, 0] * h[j] - H[j, 0] * h[i]) / det
        pts = np.stack([x, y], axis=1)
        found.append(pts[(pts @ H.T <= h + tol).all(axis=1)])
    return np.concatenate(found) if found else np.zeros((0, 2))


def _chebyshev(H: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre and radius of the largest ball in {H x ≤ h} (unit rows); radius < 0 means empty."""
    d = H.shape[1]
    cost = np.zeros(d + 1)
    cost[-1] = -1.0
    res = linprog(
        cost, A_ub=np.hstack([H, np.ones((len(h), 1))]), b_ub=h, bounds=[(None, None)] * (d + 1)
    )
    if res.status != 0:
        raise ValueError(f"Chebyshev-centre LP failed (status {res.status}): the set is unbounded")
    return res.x[:d], float(res.x[-1])


def _vertices_2d(H: np.ndarray, h: np.ndarray) -> np.ndarray:
    if not _bounded_2d(H):
        raise ValueError("vertices of an unbounded H-representation (normals do not span R²)")
    scale = max(float(np.abs(h).max()), 1e-12)
    tol = _REL_TOL * scale
    if len(h) > _PAIRWISE_MAX_ROWS:
        centre, radius = _chebyshev(H, h)
        if radius < -tol:
            return np.zeros((0, 2))
        if (
            radius > 1e3 * tol
        ):  # full-dimensional: dual points H_i / slack_i, facets = hull vertices
            slack = h - H @ centre
            dual = ConvexHull(H / slack[:, None]).vertices
            a, b = dual, np.roll(dual, -1)
            mats = np.stack([H[a], H[b]], axis=1)
            pts = np.linalg.solve(mats, np.stack([h[a], h[b]], axis=1)[..., None])[..., 0]
            return _hull_2d(pts)
    pts = _pairwise_vertices(H, h, tol)
    return pts if len(pts) == 0 else _hull_2d(pts)


@dataclass(frozen=True, eq=False)
class Polytope:
    """{x ∈ R^d | H x ≤ h}; H (m, d) with unit rows, h (m,) [units of x]. Copied, validated."""

    H: np.ndarray
    h: np.ndarray

    def __post_init__(self) -> None:
        H = np.array(self.H, dtype=float)
        h = np.array(self.h, dtype=float).reshape(-1)
        if H.ndim != 2 or H.shape[1] < 1:
            raise ValueError(f"H must be a 2-D array (m, d) with d ≥ 1, got shape {H.shape}")
        if h.shape != (H.shape[0],):
            raise ValueError(f"h must have shape ({H.shape[0]},), got {h.shape}")
        if not (np.isfinite(H).all() and np.isfinite(h).all()):
            raise ValueError("H and h must be finite")
        norms = np.linalg.norm(H, axis=1)
        zero = norms <= 1e-14 * max(float(norms.max(initial=0.0)), 1e-300)
        if np.any(zero & (h < 0.0)):  # 0·x ≤ h < 0: infeasible, kept as x ≤ -1 and x ≥ 1
            eye = np.eye(H.shape[1])
            H, h = np.vstack([eye, -eye]), -np.ones(2 * H.shape[1])
        else:
            H, h = H[~zero] / norms[~zero, None], h[~zero] / norms[~zero]
        if H.shape[1] == 1 and len(h) > 0:  # an interval: keep the tightest bound on each side
            up, down = H[:, 0] > 0, H[:, 0] < 0
            sides = [(1.0, h[up].min())] if up.any() else []
            sides += [(-1.0, h[down].min())] if down.any() else []
            H = np.array([[sign] for sign, _ in sides])
            h = np.array([offset for _, offset in sides])
        H.setflags(write=False)
        h.setflags(write=False)
        object.__setattr__(self, "H", H)
        object.__setattr__(self, "h", h)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def _with_vertices(cls, H: np.ndarray, h: np.ndarray, verts: np.ndarray) -> Polytope:
        poly = cls(H, h)
        verts = np.array(verts, dtype=float)
        verts.setflags(write=False)
        poly.__dict__["_vertices"] = verts  # pre-fill the cache; the instance stays immutable
        return poly

    @classmethod
    def interval(cls, lo: float, hi: float) -> Polytope:
        """[lo, hi] ⊂ R."""
        if not lo <= hi:
            raise ValueError(f"interval needs lo ≤ hi, got [{lo}, {hi}]")
        return cls(np.array([[1.0], [-1.0]]), np.array([hi, -lo]))

    @classmethod
    def box(cls, lo: np.ndarray, hi: np.ndarray) -> Polytope:
        """Axis-aligned box {lo ≤ x ≤ hi} in R^d."""
        lo, hi = np.atleast_1d(np.asarray(lo, float)), np.atleast_1d(np.asarray(hi, float))
        if lo.shape != hi.shape or lo.ndim != 1 or np.any(lo > hi):
            raise ValueError(f"box needs lo ≤ hi of equal shape (d,), got {lo} and {hi}")
        eye = np.eye(len(lo))
        return cls(np.vstack([eye, -eye]), np.concatenate([hi, -lo]))

    @classmethod
    def rectangle(cls, center: np.ndarray, half_extents: np.ndarray, yaw: float = 0.0) -> Polytope:
        """Rectangle in R² (a foot sole): centre [m], half length/width [m], yaw [rad]."""
        c, half = np.asarray(center, float).reshape(2), np.asarray(half_extents, float).reshape(2)
        if np.any(half < 0.0):
            raise ValueError(f"half_extents must be ≥ 0 m, got {half}")
        rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
        corners = c + (np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half) @ rot.T
        if np.all(half > 0.0):
            H = np.vstack([rot.T, -rot.T])
            return cls._with_vertices(
                H, np.concatenate([H[:2] @ c + half, H[2:] @ c + half]), corners
            )
        return cls.from_vertices(corners)

    @classmethod
    def from_vertices(cls, points: np.ndarray) -> Polytope:
        """Convex hull of points (n, d), d ∈ {1, 2}; collinear points give a segment."""
        pts = np.asarray(points, dtype=float)
        pts = pts[:, None] if pts.ndim == 1 else pts
        if pts.ndim != 2 or len(pts) == 0 or not np.isfinite(pts).all():
            raise ValueError(
                f"points must be a finite (n, d) array with n ≥ 1, got shape {pts.shape}"
            )
        if pts.shape[1] == 1:
            return cls.interval(float(pts.min()), float(pts.max()))
        if pts.shape[1] != 2:
            raise NotImplementedError("from_vertices supports d = 1 and d = 2")
        verts = _hull_2d(pts)
        return cls._with_vertices(*_rows_from_ccw_vertices(verts), verts)

    @classmethod
    def from_zonotope(cls, center: np.ndarray, generators: np.ndarray) -> Polytope:
        """{c + G θ | θ ∈ [-1, 1]^g} exactly, for G (d, g) with d ∈ {1, 2}.

        In 2-D each generator direction gives the facet pair ±n (n ⟂ g_j) with support offset
        h(n) = n·c + Σ_j |n·g_j|; parallel generators are merged first. No hull is computed.
        """
        c = np.atleast_1d(np.asarray(center, dtype=float))
        G = np.asarray(generators, dtype=float).reshape(len(c), -1)
        if len(c) == 1:
            r = float(np.abs(G).sum())
            return cls.interval(float(c[0]) - r, float(c[0]) + r)
        if len(c) != 2:
            raise NotImplementedError("from_zonotope supports d = 1 and d = 2")
        gens = _merge_parallel(G.T)
        if len(gens) == 0:
            return cls.from_vertices(c[None, :])
        if len(gens) == 1:
            return cls.from_vertices(np.array([c - gens[0], c + gens[0]]))
        normals = _perp(gens) / np.linalg.norm(gens, axis=1, keepdims=True)
        H = np.vstack([normals, -normals])
        h = H @ c + np.abs(H @ gens.T).sum(axis=1)
        # ccw vertices: from c - Σg, walk +2g_j in increasing angle, then -2g_j
        steps = 2.0 * np.vstack([gens, -gens])
        verts = c - gens.sum(axis=0) + np.vstack([np.zeros(2), np.cumsum(steps, axis=0)[:-1]])
        return cls._with_vertices(H, h, verts)

    # ------------------------------------------------------------------ queries
    @property
    def dim(self) -> int:
        return int(self.H.shape[1])

    def bounds(self) -> tuple[float, float]:
        """(lo, hi) of an interval (d = 1); ±inf for a missing side."""
        if self.dim != 1:
            raise ValueError(f"bounds() is for intervals (d = 1), this set has d = {self.dim}")
        up, down = self.H[:, 0] > 0, self.H[:, 0] < 0
        hi = float(self.h[up].min()) if up.any() else np.inf
        lo = float(-self.h[down].min()) if down.any() else -np.inf
        return lo, hi

    @cached_property
    def _vertices(self) -> np.ndarray:
        if self.dim == 1:
            lo, hi = self.bounds()
            if not (np.isfinite(lo) and np.isfinite(hi)):
                raise ValueError("vertices of an unbounded interval")
            v = np.zeros((0, 1)) if lo > hi else np.array([[lo]] if lo == hi else [[lo], [hi]])
        elif self.dim == 2:
            v = _vertices_2d(self.H, self.h)
        else:
            raise NotImplementedError("vertices() supports d = 1 and d = 2")
        v.setflags(write=False)
        return v

    def vertices(self) -> np.ndarray:
        """Vertices: 2-D counter-clockwise without duplicates, 1-D [[lo], [hi]]; (0, d) if empty."""
        return self._vertices.copy()

    def is_empty(self) -> bool:
        if self.dim <= 2:
            return len(self._vertices) == 0
        return _chebyshev(self.H, self.h)[1] < -_REL_TOL * max(float(np.abs(self.h).max()), 1e-12)

    def support(self, direction: np.ndarray) -> float | np.ndarray:
        """h_P(d) = max_{x ∈ P} d·x for d (dim,) → float, or for many directions (n, dim) → (n,)."""
        dirs, single = _as_points(direction, self.dim)
        if self.dim <= 2:
            verts = self._vertices
            if len(verts) == 0:
                vals = np.full(len(dirs), -np.inf)
            else:
                vals = (dirs @ verts.T).max(axis=1)
        else:
            vals = np.array([self._support_lp(d) for d in dirs])
        return float(vals[0]) if single else vals

    def _support_lp(self, direction: np.ndarray) -> float:
        res = linprog(-direction, A_ub=self.H, b_ub=self.h, bounds=[(None, None)] * self.dim)
        if res.status == 2:
            return -np.inf
        if res.status != 0:
            raise ValueError(f"support LP failed (status {res.status}): the set may be unbounded")
        return float(-res.fun)

    def contains(self, points: np.ndarray, tol: float = 1e-9) -> bool | np.ndarray:
        """Whether H x ≤ h + tol: one point → bool, many (n, dim) → bool array (n,)."""
        pts, single = _as_points(points, self.dim)
        inside = (pts @ self.H.T <= self.h + tol).all(axis=1)
        return bool(inside[0]) if single else inside

    def contains_set(self, other: Polytope, tol: float = 1e-9) -> bool:
        """other ⊆ self (up to tol on every row's support offset)."""
        self._check_dim(other)
        if other.is_empty():
            return True
        if len(self.h) == 0:
            return True
        return bool(np.all(np.asarray(other.support(self.H)) <= self.h + tol))

    def chebyshev_center(self) -> tuple[np.ndarray, float]:
        """Centre and radius of the largest inscribed ball (radius < 0: empty set)."""
        return _chebyshev(self.H, self.h)

    def centroid(self) -> np.ndarray:
        """Centre of mass: area centroid (2-D), mean of a segment's ends, interval midpoint."""
        verts = self._require_nonempty("centroid")
        if self.dim == 1 or len(verts) < 3:
            return verts.mean(axis=0)
        x, y = verts[:, 0], verts[:, 1]
        xn, yn = np.roll(x, -1), np.roll(y, -1)
        cross = x * yn - xn * y
        area = cross.sum() / 2.0
        return np.array([((x + xn) * cross).sum(), ((y + yn) * cross).sum()]) / (6.0 * area)

    def area(self) -> float:
        """Area of a 2-D polygon [units²] (0 for a segment or a point)."""
        if self.dim != 2:
            raise ValueError(f"area() is for d = 2, this set has d = {self.dim}")
        verts = self._vertices
        if len(verts) < 3:
            return 0.0
        x, y = verts[:, 0], verts[:, 1]
        return float(0.5 * (x * np.roll(y, -1) - np.roll(x, -1) * y).sum())

    def signed_distance(self, point: np.ndarray) -> float | np.ndarray:
        """Euclidean distance to the boundary: > 0 inside, < 0 outside (exact in 1-D and 2-D)."""
        if self.dim > 2:
            raise NotImplementedError("signed_distance supports d = 1 and d = 2")
        pts, single = _as_points(point, self.dim)
        verts = self._require_nonempty("signed_distance")
        # exact inside: redundant rows lie farther (reduced over the first axis: numpy reduces
        # a short last axis ~30× slower)
        slack = (self.h[:, None] - self.H @ pts.T).min(axis=0)
        if self.dim == 1:
            dist = slack  # min(x - lo, hi - x): also minus the distance outside
        else:
            dist = slack.copy()
            out = slack < 0.0
            if np.any(out):  # the exact distance is only needed outside
                dist[out] = -_distance_to_polygon(pts[out], verts)
        return float(dist[0]) if single else dist

    def gauge(self, x: np.ndarray, center: np.ndarray | None = None) -> float | np.ndarray:
        """Minkowski functional of x − c w.r.t. P − c: ≤ 1 iff x ∈ P. c must be interior.

        The default centre is the centroid (the centre of symmetry of a symmetric set).
        """
        c = self.centroid() if center is None else np.asarray(center, float).reshape(self.dim)
        slack = self.h - self.H @ c
        if slack.size == 0 or slack.min() <= _REL_TOL * max(float(np.abs(self.h).max()), 1e-12):
            raise ValueError(f"gauge centre {c} is not in the interior of the set")
        pts, single = _as_points(x, self.dim)
        vals = np.maximum(((pts - c) @ self.H.T / slack).max(axis=1), 0.0)
        return float(vals[0]) if single else vals

    # ------------------------------------------------------------------ operations
    def translate(self, t: np.ndarray) -> Polytope:
        """P + t."""
        t = np.asarray(t, dtype=float).reshape(self.dim)
        out = Polytope(self.H, self.h + self.H @ t)
        if "_vertices" in self.__dict__:
            out.__dict__["_vertices"] = self._vertices + t
        return out

    def scale(self, s: float) -> Polytope:
        """s P = {s x | x ∈ P} (s < 0 reflects, s = 0 gives {0})."""
        if s == 0.0:
            return Polytope.box(np.zeros(self.dim), np.zeros(self.dim))
        return Polytope(np.sign(s) * self.H, abs(s) * self.h)

    def linear_map(self, M: np.ndarray) -> Polytope:
        """Image M P for M (k, d), k ≤ 2 (via vertices, or H M⁻¹ for an invertible square M)."""
        M = np.asarray(M, dtype=float)
        if M.ndim != 2 or M.shape[1] != self.dim or M.shape[0] not in (1, 2):
            raise ValueError(f"M must have shape (1 or 2, {self.dim}), got {M.shape}")
        k = M.shape[0]
        if k == self.dim and np.linalg.cond(M) < 1e10:
            out = Polytope(self.H @ np.linalg.inv(M), self.h)
            if "_vertices" in self.__dict__:
                verts = self._vertices @ M.T
                if k == 2 and np.linalg.det(M) < 0:
                    verts = verts[::-1]
                out.__dict__["_vertices"] = verts
            return out
        if k == 1:  # an interval from two support values: works for any d
            row = M[0]
            lo, hi = -float(self.support(-row)), float(self.support(row))
            return Polytope.interval(lo, hi)
        verts = self._require_nonempty("linear_map")
        return Polytope.from_vertices(verts @ M.T)

    def minkowski_sum(self, other: Polytope) -> Polytope:
        """P ⊕ Q: 1-D interval sum; 2-D support offsets on the union of both sets' normals."""
        self._check_dim(other)
        va, vb = self._require_nonempty("minkowski_sum"), other._require_nonempty("minkowski_sum")
        if self.dim == 1:
            (lo_a, hi_a), (lo_b, hi_b) = self.bounds(), other.bounds()
            return Polytope.interval(lo_a + lo_b, hi_a + hi_b)
        if self.dim != 2:
            raise NotImplementedError("minkowski_sum supports d = 1 and d = 2")
        # Facet normals of P ⊕ Q are facet normals of P or Q (or normals of a segment operand);
        # ±e1, ±e2 close the set when both operands are collinear segments or points.
        dirs = [self.H, other.H, np.vstack([np.eye(2), -np.eye(2)])]
        for verts in (va, vb):
            if len(verts) == 2:
                n = _perp(verts[1] - verts[0])
                dirs.append(np.array([n, -n]) / np.linalg.norm(n))
        H = np.vstack(dirs)
        h = (H @ va.T).max(axis=1) + (H @ vb.T).max(axis=1)
        return _reduced_2d(H, h)

    def pontryagin_difference(self, other: Polytope) -> Polytope:
        """P ⊖ Q = {x | x + Q ⊆ P} = {x | H x ≤ h − h_Q(H_i)}; EmptySetError when empty."""
        self._check_dim(other)
        other._require_nonempty("pontryagin_difference")
        shift = np.asarray(other.support(self.H), dtype=float).reshape(-1)
        out = Polytope(self.H, self.h - shift)
        if out.is_empty():
            raise EmptySetError(self._why_empty(other))
        return _reduced_2d(out.H, out.h) if self.dim == 2 else out

    # ------------------------------------------------------------------ helpers
    def _why_empty(self, other: Polytope) -> str:
        if self.dim == 1:
            (lo, hi), (lo_q, hi_q) = self.bounds(), other.bounds()
            return (
                f"Pontryagin difference [{lo:.6g}, {hi:.6g}] ⊖ [{lo_q:.6g}, {hi_q:.6g}] is empty: "
                f"the subtracted interval (width {hi_q - lo_q:.6g}) is wider than {hi - lo:.6g}"
            )
        width_p = np.asarray(self.support(self.H)) + np.asarray(self.support(-self.H))
        width_q = np.asarray(other.support(self.H)) + np.asarray(other.support(-self.H))
        i = int(np.argmin(width_p - width_q))
        return (
            f"Pontryagin difference of {self.dim}-D sets is empty: the subtracted set does not fit "
            f"inside the other in any translation (along normal {np.round(self.H[i], 6).tolist()} "
            f"its width is {width_q[i]:.6g} against {width_p[i]:.6g})"
        )

    def _check_dim(self, other: Polytope) -> None:
        if other.dim != self.dim:
            raise ValueError(f"dimension mismatch: {self.dim}-D set and {other.dim}-D set")

    def _require_nonempty(self, what: str) -> np.ndarray:
        if self.dim > 2:
            if self.is_empty():
                raise EmptySetError(f"{what} of an empty set")
            return np.zeros((0, self.dim))
        verts = self._vertices
        if len(verts) == 0:
            raise EmptySetError(f"{what} of an empty set")
        return verts

    def __repr__(self) -> str:
        return f"Polytope(dim={self.dim}, rows={len(self.h)})"


def _merge_parallel(gens: np.ndarray) -> np.ndarray:
    """Zonotope generators (g, 2), parallel ones summed, oriented to angles in [0, π), sorted."""
    norms = np.linalg.norm(gens, axis=1)
    gens = gens[norms > 1e-14 * max(float(norms.max(initial=0.0)), 1e-300)]
    if len(gens) == 0:
        return np.zeros((0, 2))
    ang = np.arctan2(gens[:, 1], gens[:, 0])  # (-π, π]
    flip = (ang <= -1e-12) | (ang >= np.pi - 1e-12)
    gens = np.where(flip[:, None], -gens, gens)
    ang = np.where(flip, ang - np.sign(ang) * np.pi, ang)  # now in (-1e-12, π - 1e-12]
    order = np.argsort(ang, kind="stable")
    gens, ang = gens[order], ang[order]
    groups = np.concatenate([[0], np.cumsum(np.diff(ang) > 1e-12)])
    merged = np.zeros((int(groups[-1]) + 1, 2))
    np.add.at(merged, groups, gens)
    return merged


def _distance_to_polygon(pts: np.ndarray, verts: np.ndarray) -> np.ndarray:
    """Euclidean distance from points (n, 2) to the boundary of a ccw polygon / segment / point."""
    a = verts
    b = np.roll(verts, -1, axis=0) if len(verts) > 2 else verts[::-1]
    ab = b - a  # (e, 2)
    ap = pts[:, None, :] - a[None, :, :]  # (n, e, 2)
    denom = np.maximum((ab * ab).sum(axis=1), 1e-300)
    t = np.clip((ap * ab).sum(axis=2) / denom, 0.0, 1.0)
    closest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(pts[:, None, :] - closest, axis=2).min(axis=1)


def _reduced_2d(H: np.ndarray, h: np.ndarray) -> Polytope:
    """{H x ≤ h} in R² with only facet rows kept (rows tight at two vertices), vertices cached."""
    poly = Polytope(H, h)
    verts = poly._vertices
    if len(verts) == 0:
        return poly
    if len(verts) < 3:
        return Polytope._with_vertices(*_rows_from_ccw_vertices(verts), verts)
    scale = max(float(np.abs(poly.h).max()), 1e-12)
    tight = np.abs(verts @ poly.H.T - poly.h) <= 1e3 * _REL_TOL * scale
    keep = np.flatnonzero(tight.sum(axis=0) >= 2)
    if len(keep) < 3 or not _bounded_2d(poly.H[keep]):
        return Polytope._with_vertices(*_rows_from_ccw_vertices(verts), verts)
    Hk, hk = poly.H[keep], poly.h[keep]
    ang = np.arctan2(Hk[:, 1], Hk[:, 0])
    order = np.lexsort((hk, ang))
    Hk, hk, ang = Hk[order], hk[order], ang[order]
    first = np.concatenate([[True], np.diff(ang) > 1e-12])
    return Polytope._with_vertices(Hk[first], hk[first], verts)
