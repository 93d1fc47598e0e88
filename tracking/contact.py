"""Wall contact of a moving sphere: the first s in [0, smax] at which the sphere of radius r centred on
p + s*D touches a wall triangle (face interior from the fluid side, edges, vertices).

Triangles of wall patches are binned in a uniform grid; a per-tet flag marks the tets whose bounding box,
grown by the largest particle radius, overlaps a wall triangle's box, so that steps far from walls skip
the test entirely.
"""

from __future__ import annotations

import numba
import numpy as np

from .locate import Grid


@numba.njit(cache=True, error_model="numpy", inline="always")
def _dot(a0, a1, a2, b0, b1, b2):
    return a0 * b0 + a1 * b1 + a2 * b2


@numba.njit(cache=True, error_model="numpy", inline="always")
def _first_approach_root(qa, qb, qc):
    """Smallest s >= 0 with qa s^2 + 2 qb s + qc = 0 while approaching, or inf. qc <= 0: already in contact,
    which counts (s = 0) only if the distance is decreasing (qb < 0)."""
    if qc <= 0.0:
        return 0.0 if qb < 0.0 else np.inf
    if qa > 0.0:
        disc = qb * qb - qa * qc
        if disc >= 0.0:
            s = (-qb - np.sqrt(disc)) / qa
            if s >= 0.0:
                return s
    return np.inf


@numba.njit(cache=True, error_model="numpy")
def sphere_triangle(p, D, r, smax, TRI, TN, t, out_n):
    """First contact parameter s (or inf) of the sphere p + s*D against wall triangle t (TRI[t] the
    9 coordinates, TN[t] the unit normal; indexed in place, since array views cost reference counting).

    A contact counts only if the distance is decreasing (approach). out_n receives the contact normal
    (from the touched point towards the centre, i.e. into the fluid).
    """
    best = np.inf
    dn = D[0] * TN[t, 0] + D[1] * TN[t, 1] + D[2] * TN[t, 2]
    d0 = (p[0] - TRI[t, 0]) * TN[t, 0] + (p[1] - TRI[t, 1]) * TN[t, 1] + (p[2] - TRI[t, 2]) * TN[t, 2]
    d1 = d0 + smax * dn
    # the whole triangle lies in its plane: a segment staying farther than r from the plane misses it
    if (d0 > r and d1 > r) or (d0 < -r and d1 < -r):
        return best
    # --- face interior, from the fluid side
    if dn < 0.0 and d0 >= 0.0:
        if d0 <= r:
            s = 0.0
        else:
            s = (r - d0) / dn
        if s <= smax:
            q0 = p[0] + s * D[0] - d0 * TN[t, 0] - s * dn * TN[t, 0]
            q1 = p[1] + s * D[1] - d0 * TN[t, 1] - s * dn * TN[t, 1]
            q2 = p[2] + s * D[2] - d0 * TN[t, 2] - s * dn * TN[t, 2]
            # barycentric test in the plane
            e10, e11, e12 = TRI[t, 3] - TRI[t, 0], TRI[t, 4] - TRI[t, 1], TRI[t, 5] - TRI[t, 2]
            e20, e21, e22 = TRI[t, 6] - TRI[t, 0], TRI[t, 7] - TRI[t, 1], TRI[t, 8] - TRI[t, 2]
            w0, w1, w2 = q0 - TRI[t, 0], q1 - TRI[t, 1], q2 - TRI[t, 2]
            d11 = _dot(e10, e11, e12, e10, e11, e12)
            d12 = _dot(e10, e11, e12, e20, e21, e22)
            d22 = _dot(e20, e21, e22, e20, e21, e22)
            dw1 = _dot(w0, w1, w2, e10, e11, e12)
            dw2 = _dot(w0, w1, w2, e20, e21, e22)
            den = d11 * d22 - d12 * d12
            if den > 0.0:
                b1 = (d22 * dw1 - d12 * dw2) / den
                b2 = (d11 * dw2 - d12 * dw1) / den
                if b1 >= 0.0 and b2 >= 0.0 and b1 + b2 <= 1.0:
                    out_n[0], out_n[1], out_n[2] = TN[t, 0], TN[t, 1], TN[t, 2]
                    return s
    DD = D[0] * D[0] + D[1] * D[1] + D[2] * D[2]
    r2 = r * r
    # --- edges (capsule side)
    for k in range(3):
        a = 3 * k
        b = 3 * ((k + 1) % 3)
        e0, e1, e2 = TRI[t, b] - TRI[t, a], TRI[t, b + 1] - TRI[t, a + 1], TRI[t, b + 2] - TRI[t, a + 2]
        m0, m1, m2 = p[0] - TRI[t, a], p[1] - TRI[t, a + 1], p[2] - TRI[t, a + 2]
        ee = _dot(e0, e1, e2, e0, e1, e2)
        md = _dot(m0, m1, m2, e0, e1, e2)
        nd = _dot(D[0], D[1], D[2], e0, e1, e2)
        qa = ee * DD - nd * nd
        qb = ee * _dot(m0, m1, m2, D[0], D[1], D[2]) - md * nd
        qc = ee * _dot(m0, m1, m2, m0, m1, m2) - md * md - r2 * ee
        s = _first_approach_root(qa, qb, qc)
        if s <= smax and s < best:
            te = (md + s * nd) / ee
            if 0.0 <= te <= 1.0:
                c0 = p[0] + s * D[0] - TRI[t, a] - te * e0
                c1 = p[1] + s * D[1] - TRI[t, a + 1] - te * e1
                c2 = p[2] + s * D[2] - TRI[t, a + 2] - te * e2
                cl = np.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
                if cl > 0.0:
                    best = s
                    out_n[0], out_n[1], out_n[2] = c0 / cl, c1 / cl, c2 / cl
    # --- vertices
    for k in range(3):
        a = 3 * k
        m0, m1, m2 = p[0] - TRI[t, a], p[1] - TRI[t, a + 1], p[2] - TRI[t, a + 2]
        qb = _dot(m0, m1, m2, D[0], D[1], D[2])
        qc = _dot(m0, m1, m2, m0, m1, m2) - r2
        s = _first_approach_root(DD, qb, qc)
        if s <= smax and s < best:
            c0, c1, c2 = m0 + s * D[0], m1 + s * D[1], m2 + s * D[2]
            cl = np.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
            if cl > 0.0:
                best = s
                out_n[0], out_n[1], out_n[2] = c0 / cl, c1 / cl, c2 / cl
    return best


@numba.njit(cache=True, error_model="numpy")
def sweep(p, D, r, smax, TRI, TN, tlo, thi, g_origin, g_inv_h, g_dims, g_start, g_items, out_n, tmp_n):
    """Earliest wall contact of the sphere along p + s*D, s in [0, smax]: returns (s, tri) or (inf, -1)."""
    lo = np.empty(3)
    hi = np.empty(3)
    for q in range(3):
        a = p[q]
        b = p[q] + smax * D[q]
        lo[q] = min(a, b) - r
        hi[q] = max(a, b) + r
    i0 = min(max(int((lo[0] - g_origin[0]) * g_inv_h[0]), 0), g_dims[0] - 1)
    j0 = min(max(int((lo[1] - g_origin[1]) * g_inv_h[1]), 0), g_dims[1] - 1)
    k0 = min(max(int((lo[2] - g_origin[2]) * g_inv_h[2]), 0), g_dims[2] - 1)
    i1 = min(max(int((hi[0] - g_origin[0]) * g_inv_h[0]), 0), g_dims[0] - 1)
    j1 = min(max(int((hi[1] - g_origin[1]) * g_inv_h[1]), 0), g_dims[1] - 1)
    k1 = min(max(int((hi[2] - g_origin[2]) * g_inv_h[2]), 0), g_dims[2] - 1)
    best = np.inf
    btri = -1
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            for k in range(k0, k1 + 1):
                b = (i * g_dims[1] + j) * g_dims[2] + k
                for q in range(g_start[b], g_start[b + 1]):
                    t = g_items[q]
                    if (tlo[t, 0] > hi[0] or thi[t, 0] < lo[0] or tlo[t, 1] > hi[1] or thi[t, 1] < lo[1]
                            or tlo[t, 2] > hi[2] or thi[t, 2] < lo[2]):
                        continue
                    s = sphere_triangle(p, D, r, min(smax, best), TRI, TN, t, tmp_n)
                    if s < best or (s == best and s < np.inf and t < btri):
                        best = s
                        btri = t
                        out_n[0], out_n[1], out_n[2] = tmp_n[0], tmp_n[1], tmp_n[2]
    return best, btri


@numba.njit(cache=True, error_model="numpy", inline="always")
def _box_near_wall(points, tets, e, rmax, tlo, thi, w_origin, w_inv_h, w_dims, w_start, w_items):
    """Does tet e's bounding box, grown by rmax, overlap the box of a wall triangle of the wall grid (w_*)?"""
    lo0 = lo1 = lo2 = np.inf
    hi0 = hi1 = hi2 = -np.inf
    for v in range(4):
        q = tets[e, v]
        lo0, hi0 = min(lo0, points[q, 0]), max(hi0, points[q, 0])
        lo1, hi1 = min(lo1, points[q, 1]), max(hi1, points[q, 1])
        lo2, hi2 = min(lo2, points[q, 2]), max(hi2, points[q, 2])
    lo0, lo1, lo2 = lo0 - rmax, lo1 - rmax, lo2 - rmax
    hi0, hi1, hi2 = hi0 + rmax, hi1 + rmax, hi2 + rmax
    i0 = min(max(int((lo0 - w_origin[0]) * w_inv_h[0]), 0), w_dims[0] - 1)
    j0 = min(max(int((lo1 - w_origin[1]) * w_inv_h[1]), 0), w_dims[1] - 1)
    k0 = min(max(int((lo2 - w_origin[2]) * w_inv_h[2]), 0), w_dims[2] - 1)
    i1 = min(max(int((hi0 - w_origin[0]) * w_inv_h[0]), 0), w_dims[0] - 1)
    j1 = min(max(int((hi1 - w_origin[1]) * w_inv_h[1]), 0), w_dims[1] - 1)
    k1 = min(max(int((hi2 - w_origin[2]) * w_inv_h[2]), 0), w_dims[2] - 1)
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            for k in range(k0, k1 + 1):
                b = (i * w_dims[1] + j) * w_dims[2] + k
                for q in range(w_start[b], w_start[b + 1]):
                    t = w_items[q]
                    if not (tlo[t, 0] > hi0 or thi[t, 0] < lo0 or tlo[t, 1] > hi1 or thi[t, 1] < lo1
                            or tlo[t, 2] > hi2 or thi[t, 2] < lo2):
                        return True
    return False


@numba.njit(cache=True, error_model="numpy", parallel=True)
def near_wall_flags(points, tets, rmax, wall_ids, tlo, thi, w_origin, w_inv_h, w_dims, w_start, w_items,
                    g_origin, g_inv_h, g_dims, g_start, g_items):
    """Per tet: does its bounding box, grown by rmax, overlap a wall triangle's box (the wall grid w_*)?  Only
    the tets in the cells of the mesh's locator grid (g_*: each tet listed in the cells its box overlaps) that
    a wall triangle's grown box reaches are tested: the others cannot overlap one, and are not read (a test of
    every tet read all their vertex ids, 43 MB of pages on squareBend's 1.3 million tets).  The tet boxes are
    computed from the vertices (not stored: 48 bytes per tet that only this set-up step reads)."""
    nb = g_dims[0] * g_dims[1] * g_dims[2]
    reached = np.zeros(nb, dtype=np.bool_)
    ext = 0.0
    for q in range(3):
        ext = max(ext, g_dims[q] / g_inv_h[q])
    slack = 1e-9 * ext  # the cells marked reach past the grown boxes: the test decides, not the cells
    for w in range(wall_ids.shape[0]):
        t = wall_ids[w]
        i0 = min(max(int((tlo[t, 0] - rmax - slack - g_origin[0]) * g_inv_h[0]), 0), g_dims[0] - 1)
        j0 = min(max(int((tlo[t, 1] - rmax - slack - g_origin[1]) * g_inv_h[1]), 0), g_dims[1] - 1)
        k0 = min(max(int((tlo[t, 2] - rmax - slack - g_origin[2]) * g_inv_h[2]), 0), g_dims[2] - 1)
        i1 = min(max(int((thi[t, 0] + rmax + slack - g_origin[0]) * g_inv_h[0]), 0), g_dims[0] - 1)
        j1 = min(max(int((thi[t, 1] + rmax + slack - g_origin[1]) * g_inv_h[1]), 0), g_dims[1] - 1)
        k1 = min(max(int((thi[t, 2] + rmax + slack - g_origin[2]) * g_inv_h[2]), 0), g_dims[2] - 1)
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                for k in range(k0, k1 + 1):
                    reached[(i * g_dims[1] + j) * g_dims[2] + k] = True
    n_reached = 0
    for b in range(nb):  # (not np.flatnonzero: loading a cached kernel that calls it imports numba.np.arraymath,
        n_reached += reached[b]  # and with it scipy.linalg, 0.45 s of every run)
    cells = np.empty(n_reached, dtype=np.int64)
    n_reached = 0
    for b in range(nb):
        if reached[b]:
            cells[n_reached] = b
            n_reached += 1
    state = np.zeros(tets.shape[0], dtype=np.int8)  # 0 not tested, 1 tested: far, 2 tested: near
    for c in numba.prange(cells.shape[0]):
        b = cells[c]
        for q in range(g_start[b], g_start[b + 1]):
            e = g_items[q]
            if state[e] == 0:  # (two threads may test a tet of two cells at once: the same answer, the same byte)
                near = _box_near_wall(points, tets, e, rmax, tlo, thi, w_origin, w_inv_h, w_dims, w_start, w_items)
                state[e] = 2 if near else 1
    return state == 2


class WallIndex:
    """Wall triangles (coordinates, unit normals into the fluid, boxes) and their grid."""

    def __init__(self, points, btri, btri_normal, wall_mask, domain_lo, domain_hi):
        self.ids = ids = np.nonzero(wall_mask)[0]
        nb = len(btri)
        # Indexed by boundary triangle, filled for the wall triangles only: the sweeps and the near-wall flags read
        # no other row (grid items are wall triangles), and a run's walls are usually a small part of its boundary
        # (the cylinder case: 384 of 85 232 triangles; filling every row was 23 ms of each run's start-up).
        # np.zeros maps fresh pages, so the rows never written cost no memory.
        self.TRI = np.zeros((nb, 9))
        self.TRI[ids] = points[btri[ids]].reshape(len(ids), 9)
        self.TN = np.ascontiguousarray(btri_normal)
        # (corner by corner: one gather, and elementwise min/max of three (n, 3) arrays instead of a reduction
        # along the middle axis of (n, 3, 3) twice, 4x faster)
        a, b, c = self.TRI[ids, 0:3], self.TRI[ids, 3:6], self.TRI[ids, 6:9]
        self.tlo = np.zeros((nb, 3))
        self.thi = np.zeros((nb, 3))
        self.tlo[ids] = np.minimum(np.minimum(a, b), c)
        self.thi[ids] = np.maximum(np.maximum(a, b), c)
        n = max(len(ids), 1)
        self.grid = Grid.build(self.tlo[self.ids], self.thi[self.ids], domain_lo, domain_hi, 4 * n)
        # grid items are indices into ids: map them to triangle ids
        self.grid.items = self.ids[self.grid.items] if len(self.ids) else self.grid.items
        self._flags = {}

    def near_wall(self, points, tets, rmax, tet_grid):
        """Per tet of the mesh (``points``, ``tets``, its locator grid ``tet_grid``): may a sphere of radius rmax
        in it touch a wall?"""
        key = float(rmax)
        if key not in self._flags:
            if len(self.ids) == 0:
                self._flags = {key: np.zeros(len(tets), dtype=np.bool_)}
            else:
                w, g = self.grid, tet_grid
                self._flags = {key: near_wall_flags(points, tets, rmax, self.ids, self.tlo, self.thi, w.origin,
                                                    w.inv_h, w.dims, w.start, w.items, g.origin, g.inv_h, g.dims,
                                                    g.start, g.items)}
        return self._flags[key]
