"""The LIPM's divergence criterion: a capture point that has left the support for good.

ξ̇ = ω(ξ − p): with the CoP p in a convex set P, the distance of ξ outside P grows (for the
half-plane separating ξ from P, d/dt (nᵀξ − h) = ω(nᵀξ − nᵀp) ≥ ω(nᵀξ − h) > 0). Every CoP the
plan allows from phase i on lies in the hull of the support polygons of phases i, i+1, …, so a
capture point outside that hull cannot come back by the CoP (only a push could): the run has
diverged at the tick it left. With fixed feet the hull is the support polygon itself.
"""

from __future__ import annotations

import numpy as np

from humanoid_rmpc.theory.sets import Polytope

# [m] the CP may sit on the edge of the hull (a worst-case v puts the CoP exactly on the edge of
# 𝒫); only beyond the MPC's QP tolerance it has left (app.summary.COP_TOLERANCE).
CP_TOLERANCE = 1e-6


def reachable_hulls(polygons: list[Polytope]) -> list[Polytope]:
    """Per plan phase i, the convex hull of the support polygons of phases i, i+1, …."""
    out = [polygons[-1]]
    for polygon in reversed(polygons[:-1]):
        out.append(Polytope.from_vertices(np.vstack([polygon.vertices(), out[-1].vertices()])))
    return out[::-1]


class DivergenceWatch:
    """Watches the capture point of one run; ``time`` [s] is when it first left, or None."""

    def __init__(self, polygons: list[Polytope]) -> None:
        self.hulls = reachable_hulls(polygons)
        self.time: float | None = None

    def block(self, times: np.ndarray, capture_points: np.ndarray, phase: int) -> np.ndarray:
        """Signed distances [m] (> 0 inside) of a block of capture points (n, 2) of one plan
        phase to its reachable hull, recording the first tick outside."""
        margin = self.hulls[phase].signed_distance(capture_points)
        out = np.flatnonzero(margin < -CP_TOLERANCE)
        if self.time is None and out.size:
            self.time = float(times[out[0]])
        return margin

    def point(self, t: float, capture_point: np.ndarray, phase: int) -> None:
        """One capture point (the state after a fall, which the log does not keep)."""
        if self.time is None and self.hulls[phase].signed_distance(capture_point) < -CP_TOLERANCE:
            self.time = float(t)
