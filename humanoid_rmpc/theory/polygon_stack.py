"""Many points, each against its own polygon of a few: signed distances in one array operation.

A run's per-tick CoP margins (each tick's support polygon), capture-point margins (each tick's
reachable hull) and the LIPM's fall check (each tick's support polygon) all measure thousands
of points against a few tens of polygons, the ticks of one phase in a block. The least slack
of a point's half-planes is its exact signed distance inside (unit normals: the nearest edge is
the nearest half-plane), and outside it is minus the largest violation, a lower bound of the
distance; there the exact Euclidean distance comes from each polygon's
:meth:`~humanoid_rmpc.theory.sets.Polytope.signed_distance`, where it is needed.
"""

from __future__ import annotations

import numpy as np

from humanoid_rmpc.theory.sets import Polytope

BLOCKS = 256  # more runs of one polygon than this: rows gathered per point instead


class PolygonStack:
    """``polygons`` (2-D, unit-normal rows, as ``Polytope`` reduces them), with their rows."""

    def __init__(self, polygons: list[Polytope]) -> None:
        self.polygons = tuple(polygons)
        self._rows = [(p.H.copy(), p.h[:, None].copy()) for p in self.polygons]
        rows = max(len(p.h) for p in self.polygons)  # and stacked, padded with free rows
        self._H = np.zeros((2, rows, len(self.polygons)))
        self._h = np.full((rows, len(self.polygons)), np.inf)
        for i, polygon in enumerate(self.polygons):
            self._H[:, : len(polygon.h), i] = polygon.H.T
            self._h[: len(polygon.h), i] = polygon.h
        # a point of each polygon: outside, the distance is at most the distance to it
        self._inner = np.array([p.vertices().mean(axis=0) for p in self.polygons])

    def slacks(self, points: np.ndarray, which: np.ndarray) -> np.ndarray:
        """Least slack [m] of each point (n, 2) in polygon ``which`` (n,): the signed distance
        inside (> 0); outside, minus the largest violation (the point is at least that far).
        A run's ticks come in blocks of one phase: one product per block (points in no
        order: the rows of each point's polygon gathered)."""
        starts = np.flatnonzero(np.diff(which)) + 1
        if len(starts) > BLOCKS:
            H, h = self._H[:, :, which], self._h[:, which]
            return (h - H[0] * points[:, 0] - H[1] * points[:, 1]).min(axis=0)
        slack = np.empty(len(points))
        for a, b in zip(np.r_[0, starts], np.r_[starts, len(points)], strict=True):
            H, h = self._rows[int(which[a])]
            slack[a:b] = (h - H @ points[a:b].T).min(axis=0)
        return slack

    def margins(self, points: np.ndarray, which: np.ndarray) -> np.ndarray:
        """Signed distances [m] (> 0 inside) of points (n, 2) to polygon ``which`` (n,) each:
        exact inside and outside."""
        margin = self.slacks(points, which)
        self._exact_outside(margin, points, which, margin < 0.0)
        return margin

    def first_beyond(self, points: np.ndarray, which: np.ndarray, distance: float) -> int | None:
        """Index of the first point more than ``distance`` [m] outside its polygon, or None.
        Exact distances only where the largest violation alone does not decide."""
        slack = self.slacks(points, which)
        beyond = slack < -distance  # violation > distance: certainly farther
        unsure = (slack < 0.0) & ~beyond
        if unsure.any():  # no farther than a point of the polygon: certainly not
            gap = points[unsure] - self._inner[which[unsure]]
            unsure[unsure] = np.einsum("ij,ij->i", gap, gap) > distance**2
        if unsure.any():
            self._exact_outside(slack, points, which, unsure)
            beyond |= unsure & (slack < -distance)
        hits = np.flatnonzero(beyond)
        return int(hits[0]) if hits.size else None

    def _exact_outside(self, margin, points, which, outside) -> None:
        """Replace ``margin`` where ``outside`` by the exact signed distance (rare: grouped by
        polygon)."""
        if not outside.any():
            return
        for i in np.unique(which[outside]):
            ticks = outside & (which == i)
            margin[ticks] = self.polygons[int(i)].signed_distance(points[ticks])
