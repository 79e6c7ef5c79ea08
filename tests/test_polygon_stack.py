"""Many points against their own polygons at once (theory.polygon_stack) against each polygon's
own signed distance, for ticks in blocks of one polygon (a run) and in no order."""

from __future__ import annotations

import numpy as np
import pytest

from humanoid_rmpc.theory.polygon_stack import BLOCKS, PolygonStack
from humanoid_rmpc.theory.sets import Polytope


def _polygons(rng, count: int) -> list[Polytope]:
    out = []
    for _ in range(count):
        angles = np.sort(rng.uniform(0.0, 2.0 * np.pi, rng.integers(3, 9)))
        radius = rng.uniform(0.05, 0.3)
        centre = rng.uniform(-1.0, 1.0, 2)
        points = centre + radius * np.column_stack([np.cos(angles), np.sin(angles)])
        out.append(Polytope.from_vertices(points))
    return out


@pytest.mark.parametrize("ordered", [True, False])
def test_margins_and_first_beyond_are_each_polygons_signed_distance(ordered):
    rng = np.random.default_rng(3)
    polygons = _polygons(rng, 25)
    stack = PolygonStack(polygons)
    n = 6000
    if ordered:  # runs of one polygon, as a run's ticks in their phases
        which = np.repeat(rng.integers(0, 25, 60), 100)
        assert np.count_nonzero(np.diff(which)) <= BLOCKS
    else:
        which = rng.integers(0, 25, n)
        assert np.count_nonzero(np.diff(which)) > BLOCKS
    centres = np.array([p.vertices().mean(axis=0) for p in polygons])
    points = centres[which] + rng.normal(scale=0.12, size=(n, 2))
    expected = np.array(
        [polygons[i].signed_distance(p) for i, p in zip(which, points, strict=True)]
    )
    assert (expected < 0).sum() > 1000 and (expected > 0).sum() > 1000
    np.testing.assert_allclose(stack.margins(points, which), expected, atol=1e-12)
    slack = stack.slacks(points, which)
    np.testing.assert_allclose(slack[expected > 0], expected[expected > 0], atol=1e-12)
    assert np.all(slack[expected < 0] >= expected[expected < 0] - 1e-12)  # a lower bound
    for distance in (0.0, 0.1, 0.2, 0.4, 10.0):
        beyond = np.flatnonzero(-expected > distance)
        first = int(beyond[0]) if beyond.size else None
        assert stack.first_beyond(points, which, distance) == first, distance
