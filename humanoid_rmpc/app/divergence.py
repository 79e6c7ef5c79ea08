"""The LIPM's divergence criterion: a capture point that has left the support for good.

ξ̇ = ω(ξ − p): with the CoP p in a convex set P, the distance of ξ outside P grows (for the
half-plane separating ξ from P, d/dt (nᵀξ − h) = ω(nᵀξ − nᵀp) ≥ ω(nᵀξ − h) > 0). Every CoP the
plan allows from phase i on lies in the hull of the support polygons of phases i, i+1, …, so a
capture point outside that hull cannot come back by the CoP (only a push could): the run has
diverged at the tick it left. With fixed feet the hull is the support polygon itself.

Computed once over a run's log (every tick's capture point against the hull of its period's
phase, in one array operation; the hulls are built once per setup), and for the state after a
fall's tick, which the log does not keep.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from humanoid_rmpc.theory.polygon_stack import PolygonStack
from humanoid_rmpc.theory.sets import Polytope

if TYPE_CHECKING:
    from humanoid_rmpc.app.controller import ControllerSetup

# [m] the CP may sit on the edge of the hull (a worst-case v puts the CoP exactly on the edge of
# 𝒫); only beyond the MPC's QP tolerance it has left (app.summary.COP_TOLERANCE).
CP_TOLERANCE = 1e-6


def reachable_hulls(polygons: list[Polytope]) -> list[Polytope]:
    """Per plan phase i, the convex hull of the support polygons of phases i, i+1, …."""
    out = [polygons[-1]]
    for polygon in reversed(polygons[:-1]):
        out.append(Polytope.from_vertices(np.vstack([polygon.vertices(), out[-1].vertices()])))
    return out[::-1]


class ReachableSupport(PolygonStack):
    """The reachable hulls of a plan (``polygons[i]`` for phase i), stacked for distances over a
    whole run at once (:class:`~humanoid_rmpc.theory.polygon_stack.PolygonStack`)."""

    def __init__(self, polygons: list[Polytope]) -> None:
        super().__init__(reachable_hulls(polygons))


def divergence(
    setup: ControllerSetup,
    log: dict[str, np.ndarray],
    fall: tuple[float, np.ndarray] | None = None,
) -> tuple[np.ndarray, float | None]:
    """(capture-point margin per tick [m], the time [s] the run diverged or None) of a run's log
    (``time``, ``capture_point``, ``phase``); ``fall`` is (time [s], state (2, 2) [c, ċ] per
    axis) after the last logged tick when the run ended by a fall there."""
    times, phases = log["time"], log["phase"].astype(int)
    if not len(times):
        return np.zeros(0), None
    support = setup.reachable_support
    margin = support.margins(log["capture_point"], phases)
    out = np.flatnonzero(margin < -CP_TOLERANCE)
    if out.size:
        return margin, float(times[out[0]])
    if fall is not None:
        t, state = fall
        capture_point = state[:, 0] + state[:, 1] / setup.omega
        if support.polygons[phases[-1]].signed_distance(capture_point) < -CP_TOLERANCE:
            return margin, float(t)
    return margin, None
