"""The point of a convex polygon nearest to a given point (a CoP saturated on its sole, a force
estimate clipped to W)."""

from __future__ import annotations

import numpy as np


def nearest_point(polygon, point: np.ndarray) -> np.ndarray:
    """The point of a convex polygon nearest to ``point`` (2,) [m] (itself when inside)."""
    if np.all(polygon.H @ point <= polygon.h):
        return point
    verts = polygon.vertices()
    ends = np.roll(verts, -1, axis=0)
    edges = ends - verts
    lengths = (edges * edges).sum(axis=1)  # zero for a degenerate polygon's repeated vertices
    along = ((point - verts) * edges).sum(axis=1)
    share = np.clip(np.divide(along, lengths, out=np.zeros_like(along), where=lengths > 0), 0, 1)
    closest = verts + share[:, None] * edges
    return closest[np.argmin(((closest - point) ** 2).sum(axis=1))]
