"""coupling.injection.WallDistance: exact distance to the nearest wall triangle within reach, +inf beyond; the
candidates by all distances (few points and triangles) or by a k-d tree (and scipy) only when many points come
within reach of the walls' bounding box."""

import numpy as np
import pytest

import coupling.injection
from coupling.injection import WallDistance, _closest_distance
from tracking import FlowField, meshgen


def within_reach_is_exact(walls, X, reach, dist, far):
    """Against the distance to every wall triangle: exact within reach, never closer than reach beyond it (+inf
    or exact); more than 50 points within reach and more than ``far`` beyond. Returns the mask within reach."""
    tri = walls.tri
    brute = np.array([_closest_distance(np.repeat(x[None], len(tri), 0), tri[:, 0], tri[:, 1], tri[:, 2]).min()
                      for x in X])
    inside = brute < reach
    assert inside.sum() > 50 and (~inside).sum() > far
    assert np.allclose(dist[inside], brute[inside], rtol=1e-12, atol=0)
    assert np.all(dist[~inside] >= reach[~inside])
    return inside


@pytest.mark.parametrize("pairs", [coupling.injection.BRUTE_FORCE_PAIRS, 0])  # all distances, the k-d tree
def test_nearest_wall_is_brute_force_within_reach(pairs, monkeypatch):
    monkeypatch.setattr(coupling.injection, "BRUTE_FORCE_PAIRS", pairs)
    m = meshgen.box((4, 3, 2), lo=(0, 0, 0), hi=(1.0, 0.6, 0.4), jitter=0.05, seed=5)
    m.point_data["U"] = np.tile([1.0, 0.0, 0.0], (len(m.points), 1))
    flow = FlowField.from_meshio(m)
    walls = WallDistance(flow, ["-y"])  # the wall y = 0 only
    rng = np.random.default_rng(1)
    X = rng.uniform((-0.2, -0.3, -0.2), (1.2, 0.9, 0.6), (400, 3))
    reach = rng.uniform(0.01, 0.3, len(X))
    dist, patch = walls.nearest(X, reach)
    inside = within_reach_is_exact(walls, X, reach, dist, far=50)
    assert np.all(patch[inside] == flow.patch_names.index("-y"))
    assert (walls.tree is not None) == (pairs == 0)  # the k-d tree only when the pairs are too many
    far = WallDistance(flow, ["-y"])
    d_far, p_far = far.nearest(X[:, :] + np.array([0.0, 5.0, 0.0]), 0.1)  # all far above the wall
    assert np.all(np.isinf(d_far)) and np.all(p_far == -1) and far.tree is None  # no tree was built


def test_only_the_walls_near_the_points_are_candidates(monkeypatch):
    """Start points at one end of a long duct meet a few rows of its wall triangles: the pairs are drawn from
    those, so the all-distances path serves them where all the duct's triangles would have needed the k-d tree
    (angledDuct's inlet: 1 500 points against 8 800 wall triangles took 0.57 s)."""
    m = meshgen.box((40, 3, 3), lo=(0, 0, 0), hi=(4.0, 0.3, 0.3), jitter=0.05, seed=2)
    m.point_data["U"] = np.tile([1.0, 0.0, 0.0], (len(m.points), 1))
    flow = FlowField.from_meshio(m)
    walls = WallDistance(flow, ["-y", "+y", "-z", "+z"])
    rng = np.random.default_rng(3)
    X = rng.uniform((0.0, 0.0, 0.0), (0.05, 0.3, 0.3), (300, 3))  # a slab at the inlet x = 0
    reach = np.full(len(X), 0.04)
    near_rows = int(np.sum(walls.tri_lo[:, 0] <= 0.05 + 0.04))
    assert 0 < near_rows < len(walls.tri) / 10
    monkeypatch.setattr(coupling.injection, "BRUTE_FORCE_PAIRS", len(X) * len(walls.tri) // 4)
    dist, _ = walls.nearest(X, reach)
    assert walls.tree is None  # all the duct's triangles would exceed the limit and build the tree
    within_reach_is_exact(walls, X, reach, dist, far=20)
