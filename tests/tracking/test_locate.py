"""Point location and the tet walk on a mixed-element mesh."""

import numba
import numpy as np

from tracking import meshgen
from tracking.locate import bary, walk

from .conftest import flow_from


@numba.njit
def _walk_all(F, nbr, near, tet, X, D, out_tet, out_s, out_b):
    lam = np.empty(4)
    dl = np.empty(4)
    for p in range(X.shape[0]):
        k, s, b, _ = walk(F, nbr, near, tet[p], X[p], D[p], 1.0, lam, dl)
        out_tet[p], out_s[p], out_b[p] = k, s, b


@numba.njit
def _min_bary(F, tet, X):
    lam = np.empty(4)
    out = np.empty(X.shape[0])
    for p in range(X.shape[0]):
        bary(F, tet[p], X[p, 0], X[p, 1], X[p, 2], lam)
        out[p] = lam.min()
    return out


def test_locate_walk_and_linear_interpolation():
    m = meshgen.box((10, 6, 4), jitter=0.06, seed=4)
    flow = flow_from(m, lambda p: np.column_stack([1 + p[:, 0] - 2 * p[:, 2], 3 * p[:, 1], p[:, 0] * 0 + 0.5]))
    rng = np.random.default_rng(3)
    X = rng.uniform(0, 1, (4000, 3))
    tet = flow.locate(X)
    assert np.all(tet >= 0)
    assert np.all(_min_bary(flow.F, tet, X) >= -1e-9)
    assert np.all(flow.locate([[1.2, 0.5, 0.5], [0.5, -0.1, 0.5]]) == -1)
    # point data of a linear field: interpolation is exact on every cell type
    U = flow.velocity_at(X)
    assert np.allclose(U, np.column_stack([1 + X[:, 0] - 2 * X[:, 2], 3 * X[:, 1], 0 * X[:, 0] + 0.5]))
    # walks of all lengths (up to many cells), including along grid planes and through edges
    D = rng.normal(size=X.shape) * rng.choice([1e-3, 0.05, 0.5], (len(X), 1))
    D[:500] = np.array([0.3, 0.0, 0.0])  # along a direction of the grid
    X[:500, 1:] = np.round(X[:500, 1:] * 6) / 6  # on grid planes (edges of the bricks)
    X[:500, 2] = np.round(X[:500, 2] * 4) / 4
    X = np.clip(X, 0, 1)
    tet = flow.locate(X)
    out_t = np.empty(len(X), np.int64)
    out_s = np.empty(len(X))
    out_b = np.empty(len(X), np.int64)
    near = np.zeros(len(flow.mesh.tets), dtype=np.bool_)
    _walk_all(flow.F, flow.mesh.nbr, near, tet, X, D, out_t, out_s, out_b)
    assert np.all(out_b != -2)  # every walk converged
    end = X + out_s[:, None] * D
    inside = np.all((X + D >= 0) & (X + D <= 1), axis=1)
    # ends inside the box: reached, and the tet found contains the end point
    assert np.all(out_b[inside] == -1) and np.allclose(out_s[inside], 1.0)
    assert np.all(_min_bary(flow.F, out_t, end) >= -1e-9)
    # ends outside: stopped on the boundary (a coordinate at 0 or 1)
    out = ~inside
    on_bnd = np.min(np.minimum(np.abs(end[out]), np.abs(1 - end[out])), axis=1)
    assert np.all(out_b[out] >= 0) and np.all(on_bnd < 1e-9)
