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
    share = np.clip(((point - verts) * edges).sum(axis=1) / (edges * edges).sum(axis=1), 0.0, 1.0)
    closest = verts + share[:, None] * edges
    return closest[np.argmin(((closest - point) ** 2).sum(axis=1))]
