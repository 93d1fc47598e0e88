"""The wall grid's dense bins split into sub-grids (tracking.contact.refine_wall_grid): the sweeps and the
near-wall flags find exactly what testing every wall triangle finds."""

import numba
import numpy as np
import pytest

from tracking import contact
from tracking.contact import WallIndex, sphere_triangle, sweep


@numba.njit(cache=False)
def brute_sweep(p, D, r, smax, TRI, TN, ids):
    """The earliest contact over every wall triangle (ties to the lower id), with the sweep's own box test."""
    best, btri = np.inf, -1
    n0 = n1 = n2 = 0.0
    for t in ids:
        s, m0, m1, m2 = sphere_triangle(p[0], p[1], p[2], D[0], D[1], D[2], r, min(smax, best),
                                        TRI[t, 0], TRI[t, 1], TRI[t, 2], TRI[t, 3], TRI[t, 4], TRI[t, 5],
                                        TRI[t, 6], TRI[t, 7], TRI[t, 8], TN[t, 0], TN[t, 1], TN[t, 2])
        if s < best or (s == best and s < np.inf and t < btri):
            best, btri, n0, n1, n2 = s, t, m0, m1, m2
    return best, btri, n0, n1, n2


def cluster_on_a_floor(seed=0):
    """Two large floor triangles over the unit square and 3 000 triangles 2-6 mm across, turned every way, in a
    5 cm cube above it: OpenFOAM's motorBike tutorial in miniature (a small body of fine faces in a large
    domain, so that the uniform grid puts hundreds of them in a bin)."""
    rng = np.random.default_rng(seed)
    floor = np.array([[[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 0, 0], [1, 1, 0], [0, 1, 0]]], float)
    centres = 0.45 + 0.05 * rng.random((3000, 1, 3))
    small = centres + rng.uniform(-3e-3, 3e-3, (3000, 3, 3))
    tris = np.concatenate([floor, small])
    points = tris.reshape(-1, 3)
    btri = np.arange(len(points)).reshape(-1, 3)
    normals = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    wall = np.ones(len(tris), bool)
    wall[rng.random(len(tris)) < 0.1] = False  # some boundary triangles are not walls
    return points, btri, normals, wall


def test_dense_bins_are_split_and_the_sweeps_find_the_brute_force_contacts():
    points, btri, normals, wall = cluster_on_a_floor()
    W = WallIndex(points, btri, normals, wall, np.zeros(3), np.ones(3))
    g = W.grid
    coarse = np.diff(g.start)
    dense = (coarse == 1) & (g.items[g.start[:-1]] < 0)
    assert dense.sum() >= 1  # the cluster's bins are split; unsplit, one bin would list hundreds
    assert max(np.diff(contact.Grid.build(W.tlo[W.ids], W.thi[W.ids], np.zeros(3), np.ones(3),
                                         4 * len(W.ids)).start)) > 5 * contact.DENSE_BIN
    rng = np.random.default_rng(1)
    out_n = np.zeros(3)
    found = 0
    for _ in range(4000):
        p = 0.44 + 0.07 * rng.random(3)
        if rng.random() < 0.2:
            p[2] = rng.uniform(0.0, 0.01)  # near the floor
        D = rng.normal(size=3) * rng.choice([1e-3, 1e-2, 5e-2])
        r = rng.choice([0.0, 1e-4, 2e-3])
        smax = rng.choice([1.0, 0.5])
        s, tri = sweep(p, D, r, smax, W.TRI, W.TN, W.tlo, W.thi, g.origin, g.inv_h, g.dims, g.start, g.items, out_n)
        want = brute_sweep(p, D, r, smax, W.TRI, W.TN, W.ids)
        assert (s, tri) == want[:2]
        if tri >= 0:
            assert np.array_equal(out_n, want[2:])
            found += 1
    assert found > 500  # the segments hit something often enough to test it


@pytest.mark.parametrize("dense_bin", [2, 32])
def test_near_wall_flags_through_sub_grids_are_the_brute_force_ones(dense_bin, monkeypatch):
    """The near-wall flags through split bins (every bin of more than 2 triangles split) are those of testing
    every tet's grown box against every wall triangle's box."""
    from tracking import Tracker, meshgen

    from .conftest import flow_from

    monkeypatch.setattr(contact, "DENSE_BIN", dense_bin)
    flow = flow_from(meshgen.box((7, 6, 5), jitter=0.1, seed=3), lambda p: np.zeros((len(p), 3)))
    kinds = dict.fromkeys(flow.patch_names, "symmetry") | {"-x": "wall", "+y": "wall", "+z": "wall"}
    tr = Tracker(flow, patch_types=kinds)
    W, tm = tr.walls, flow.mesh
    assert ((W.grid.items < 0).sum() > 0) == (dense_bin == 2)
    got = W.near_wall(tm.points, tr.rec_tets, 0.013, flow.grid)
    P = tm.points[tm.tets]
    lo, hi = P.min(axis=1) - 0.013, P.max(axis=1) + 0.013
    tlo, thi = W.tlo[W.ids], W.thi[W.ids]
    want = (~((tlo[None] > hi[:, None]) | (thi[None] < lo[:, None])).any(axis=2)).any(axis=1)
    assert 0 < want.sum() < len(want)
    assert np.array_equal(got, want)
