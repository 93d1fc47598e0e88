"""Wall contact of a moving sphere: the first s in [0, smax] at which the sphere of radius r centred on
p + s*D touches a wall triangle (face interior from the fluid side, edges, vertices).

Triangles of wall patches are binned in a uniform grid; a per-tet flag marks the tets whose bounding box,
grown by the largest particle radius, overlaps a wall triangle's box, so that steps far from walls skip
the test entirely.

The grid has as many bins as 4x the wall triangles, over the whole domain; a wall of small triangles in a
small part of it (OpenFOAM's motorBike tutorial: the bike's 110 000 triangles in a 20 m tunnel, bins of
0.14 m) puts hundreds of triangles in a bin (952 at most), and every sweep near the bike tested them all
(11 000 particle-steps/s, 99.5 % of the push in location). A bin listing more than DENSE_BIN triangles is
therefore split into a sub-grid of m^3 bins (``refine_wall_grid``), encoded in the same two arrays: the bin
lists one negative item -(pos + 1), and ``items[pos]`` = m, ``items[pos + 1 : pos + m^3 + 2]`` the sub-bins'
start offsets into ``items``. A triangle is listed in every sub-bin its box reaches, indexed by the same
monotone map as the queries (``_sub_bin``), so a sweep tests the same triangles whose boxes meet its own box
as before, and picks the same one (the earliest contact, ties to the lower triangle id).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from bouncestick.jit import njit, prange

from . import cache as _cache
from .locate import Grid


@njit(cache=True, error_model="numpy", inline="always")
def _dot(a0, a1, a2, b0, b1, b2):
    return a0 * b0 + a1 * b1 + a2 * b2


@njit(cache=True, error_model="numpy", inline="always")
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


@njit(cache=True, error_model="numpy", inline="always")
def _edge_contact(p0, p1, p2, D0, D1, D2, DD, r2, smax, best, A0, A1, A2, B0, B1, B2):
    """Sphere against the capsule side of edge AB: (s, contact normal) when it comes before ``best``, else
    (best, 0, 0, 0)."""
    e0, e1, e2 = B0 - A0, B1 - A1, B2 - A2
    m0, m1, m2 = p0 - A0, p1 - A1, p2 - A2
    ee = _dot(e0, e1, e2, e0, e1, e2)
    md = _dot(m0, m1, m2, e0, e1, e2)
    nd = _dot(D0, D1, D2, e0, e1, e2)
    qa = ee * DD - nd * nd
    qb = ee * _dot(m0, m1, m2, D0, D1, D2) - md * nd
    qc = ee * _dot(m0, m1, m2, m0, m1, m2) - md * md - r2 * ee
    s = _first_approach_root(qa, qb, qc)
    if s <= smax and s < best:
        te = (md + s * nd) / ee
        if 0.0 <= te <= 1.0:
            c0 = p0 + s * D0 - A0 - te * e0
            c1 = p1 + s * D1 - A1 - te * e1
            c2 = p2 + s * D2 - A2 - te * e2
            cl = np.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
            if cl > 0.0:
                return s, c0 / cl, c1 / cl, c2 / cl
    return best, 0.0, 0.0, 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _vertex_contact(p0, p1, p2, D0, D1, D2, DD, r2, smax, best, A0, A1, A2):
    """Sphere against vertex A: (s, contact normal) when it comes before ``best``, else (best, 0, 0, 0)."""
    m0, m1, m2 = p0 - A0, p1 - A1, p2 - A2
    qb = _dot(m0, m1, m2, D0, D1, D2)
    qc = _dot(m0, m1, m2, m0, m1, m2) - r2
    s = _first_approach_root(DD, qb, qc)
    if s <= smax and s < best:
        c0, c1, c2 = m0 + s * D0, m1 + s * D1, m2 + s * D2
        cl = np.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
        if cl > 0.0:
            return s, c0 / cl, c1 / cl, c2 / cl
    return best, 0.0, 0.0, 0.0


@njit(cache=True, error_model="numpy", inline="always")
def sphere_triangle(p0, p1, p2, D0, D1, D2, r, smax, a0, a1, a2, b0, b1, b2, c0, c1, c2, n0, n1, n2):
    """First contact parameter s (or inf) of the sphere p + s*D against the wall triangle abc of unit normal n,
    and the contact normal (from the touched point towards the centre, i.e. into the fluid; 0 where s is inf).
    A contact counts only if the distance is decreasing (approach).

    Plain numbers only: a kernel that takes arrays has their reference counts raised and lowered on each call,
    with atomic operations on counters that all threads share. The sweep called it with five arrays for every
    candidate triangle, and on OpenFOAM's motorBike tutorial those atomic operations were a third of the run's
    samples (``perf``), the location 99.5 % of the push.
    """
    best = np.inf
    dn = D0 * n0 + D1 * n1 + D2 * n2
    d0 = (p0 - a0) * n0 + (p1 - a1) * n1 + (p2 - a2) * n2
    d1 = d0 + smax * dn
    # the whole triangle lies in its plane: a segment staying farther than r from the plane misses it
    if (d0 > r and d1 > r) or (d0 < -r and d1 < -r):
        return best, 0.0, 0.0, 0.0
    # --- face interior, from the fluid side
    if dn < 0.0 and d0 >= 0.0:
        if d0 <= r:
            s = 0.0
        else:
            s = (r - d0) / dn
        if s <= smax:
            q0 = p0 + s * D0 - d0 * n0 - s * dn * n0
            q1 = p1 + s * D1 - d0 * n1 - s * dn * n1
            q2 = p2 + s * D2 - d0 * n2 - s * dn * n2
            # barycentric test in the plane
            e10, e11, e12 = b0 - a0, b1 - a1, b2 - a2
            e20, e21, e22 = c0 - a0, c1 - a1, c2 - a2
            w0, w1, w2 = q0 - a0, q1 - a1, q2 - a2
            d11 = _dot(e10, e11, e12, e10, e11, e12)
            d12 = _dot(e10, e11, e12, e20, e21, e22)
            d22 = _dot(e20, e21, e22, e20, e21, e22)
            dw1 = _dot(w0, w1, w2, e10, e11, e12)
            dw2 = _dot(w0, w1, w2, e20, e21, e22)
            den = d11 * d22 - d12 * d12
            if den > 0.0:
                bb1 = (d22 * dw1 - d12 * dw2) / den
                bb2 = (d11 * dw2 - d12 * dw1) / den
                if bb1 >= 0.0 and bb2 >= 0.0 and bb1 + bb2 <= 1.0:
                    return s, n0, n1, n2
    DD = D0 * D0 + D1 * D1 + D2 * D2
    r2 = r * r
    o0 = o1 = o2 = 0.0
    # --- edges (capsule side): ab, bc, ca, then the vertices a, b, c
    s, m0, m1, m2 = _edge_contact(p0, p1, p2, D0, D1, D2, DD, r2, smax, best, a0, a1, a2, b0, b1, b2)
    if s < best:
        best, o0, o1, o2 = s, m0, m1, m2
    s, m0, m1, m2 = _edge_contact(p0, p1, p2, D0, D1, D2, DD, r2, smax, best, b0, b1, b2, c0, c1, c2)
    if s < best:
        best, o0, o1, o2 = s, m0, m1, m2
    s, m0, m1, m2 = _edge_contact(p0, p1, p2, D0, D1, D2, DD, r2, smax, best, c0, c1, c2, a0, a1, a2)
    if s < best:
        best, o0, o1, o2 = s, m0, m1, m2
    s, m0, m1, m2 = _vertex_contact(p0, p1, p2, D0, D1, D2, DD, r2, smax, best, a0, a1, a2)
    if s < best:
        best, o0, o1, o2 = s, m0, m1, m2
    s, m0, m1, m2 = _vertex_contact(p0, p1, p2, D0, D1, D2, DD, r2, smax, best, b0, b1, b2)
    if s < best:
        best, o0, o1, o2 = s, m0, m1, m2
    s, m0, m1, m2 = _vertex_contact(p0, p1, p2, D0, D1, D2, DD, r2, smax, best, c0, c1, c2)
    if s < best:
        best, o0, o1, o2 = s, m0, m1, m2
    return best, o0, o1, o2


@njit(cache=True, error_model="numpy")
def sweep(p, D, r, smax, TRI, TN, tlo, thi, g_origin, g_inv_h, g_dims, g_start, g_items, out_n):
    """Earliest wall contact of the sphere along p + s*D, s in [0, smax]: returns (s, tri) or (inf, -1)."""
    # the segment's box grown by r, in plain numbers (two np.empty(3) were an allocation and a free each call)
    p0, p1, p2, D0, D1, D2 = p[0], p[1], p[2], D[0], D[1], D[2]
    lo0, hi0 = min(p0, p0 + smax * D0) - r, max(p0, p0 + smax * D0) + r
    lo1, hi1 = min(p1, p1 + smax * D1) - r, max(p1, p1 + smax * D1) + r
    lo2, hi2 = min(p2, p2 + smax * D2) - r, max(p2, p2 + smax * D2) + r
    i0, i1, j0, j1, k0, k1 = _bin_range(lo0, hi0, lo1, hi1, lo2, hi2, g_origin[0], g_origin[1], g_origin[2],
                                        g_inv_h[0], g_inv_h[1], g_inv_h[2], g_dims[0], g_dims[1], g_dims[2])
    best = np.inf
    btri = -1
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            for k in range(k0, k1 + 1):
                b = (i * g_dims[1] + j) * g_dims[2] + k
                qa, qb = g_start[b], g_start[b + 1]
                pos, m = -1, 1
                si0 = si1 = sj0 = sj1 = sk0 = sk1 = 0
                if qb - qa == 1 and g_items[qa] < 0:  # a dense bin: its sub-bins that the box reaches
                    pos = -1 - g_items[qa]
                    m = g_items[pos]
                    si0, si1, sj0, sj1, sk0, sk1 = _sub_ranges(
                        lo0, hi0, lo1, hi1, lo2, hi2, g_origin[0], g_origin[1], g_origin[2], g_inv_h[0],
                        g_inv_h[1], g_inv_h[2], i, j, k, m)
                for si in range(si0, si1 + 1):
                    for sj in range(sj0, sj1 + 1):
                        for sk in range(sk0, sk1 + 1):
                            if pos >= 0:
                                sb = pos + 1 + (si * m + sj) * m + sk
                                qa, qb = g_items[sb], g_items[sb + 1]
                            for q in range(qa, qb):
                                t = g_items[q]
                                if (tlo[t, 0] > hi0 or thi[t, 0] < lo0 or tlo[t, 1] > hi1 or thi[t, 1] < lo1
                                        or tlo[t, 2] > hi2 or thi[t, 2] < lo2):
                                    continue
                                s, m0, m1, m2 = sphere_triangle(
                                    p0, p1, p2, D0, D1, D2, r, min(smax, best), TRI[t, 0], TRI[t, 1], TRI[t, 2],
                                    TRI[t, 3], TRI[t, 4], TRI[t, 5], TRI[t, 6], TRI[t, 7], TRI[t, 8],
                                    TN[t, 0], TN[t, 1], TN[t, 2])
                                if s < best or (s == best and s < np.inf and t < btri):
                                    best = s
                                    btri = t
                                    out_n[0], out_n[1], out_n[2] = m0, m1, m2
    return best, btri


@njit(cache=True, error_model="numpy", inline="always")
def _sub_bin(x, origin, inv_h, i, m):
    """Sub-bin (0 .. m-1) along one axis of coarse bin i split m ways, at coordinate x: a monotone map of x, the
    same for the triangles filled in (``refine_wall_grid``) and the boxes looked up."""
    return min(max(int((x - origin) * (inv_h * m)) - i * m, 0), m - 1)


@njit(cache=True, error_model="numpy", inline="always")
def _sub_ranges(lo0, hi0, lo1, hi1, lo2, hi2, o0, o1, o2, h0, h1, h2, i, j, k, m):
    """The sub-bins (first and last along each axis) of coarse bin (i, j, k), split m ways, that the box
    [lo, hi] reaches (``_sub_bin``); plain numbers only, as its callers are in the sweep's loop."""
    return (_sub_bin(lo0, o0, h0, i, m), _sub_bin(hi0, o0, h0, i, m), _sub_bin(lo1, o1, h1, j, m),
            _sub_bin(hi1, o1, h1, j, m), _sub_bin(lo2, o2, h2, k, m), _sub_bin(hi2, o2, h2, k, m))


@njit(cache=True, error_model="numpy", inline="always")
def _bin_range(lo0, hi0, lo1, hi1, lo2, hi2, o0, o1, o2, h0, h1, h2, n0, n1, n2):
    """The coarse bins (first and last along each axis, clamped to the grid of n bins) that the box [lo, hi]
    reaches in a grid of origin o and inverse bin size h; plain numbers only (its callers are hot loops)."""
    return (min(max(int((lo0 - o0) * h0), 0), n0 - 1), min(max(int((hi0 - o0) * h0), 0), n0 - 1),
            min(max(int((lo1 - o1) * h1), 0), n1 - 1), min(max(int((hi1 - o1) * h1), 0), n1 - 1),
            min(max(int((lo2 - o2) * h2), 0), n2 - 1), min(max(int((hi2 - o2) * h2), 0), n2 - 1))


@njit(cache=True, error_model="numpy", inline="always")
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
    i0, i1, j0, j1, k0, k1 = _bin_range(lo0, hi0, lo1, hi1, lo2, hi2, w_origin[0], w_origin[1], w_origin[2],
                                        w_inv_h[0], w_inv_h[1], w_inv_h[2], w_dims[0], w_dims[1], w_dims[2])
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            for k in range(k0, k1 + 1):
                b = (i * w_dims[1] + j) * w_dims[2] + k
                qa, qb = w_start[b], w_start[b + 1]
                pos, m = -1, 1
                si0 = si1 = sj0 = sj1 = sk0 = sk1 = 0
                if qb - qa == 1 and w_items[qa] < 0:  # a dense bin (refine_wall_grid)
                    pos = -1 - w_items[qa]
                    m = w_items[pos]
                    si0, si1, sj0, sj1, sk0, sk1 = _sub_ranges(
                        lo0, hi0, lo1, hi1, lo2, hi2, w_origin[0], w_origin[1], w_origin[2], w_inv_h[0],
                        w_inv_h[1], w_inv_h[2], i, j, k, m)
                for si in range(si0, si1 + 1):
                    for sj in range(sj0, sj1 + 1):
                        for sk in range(sk0, sk1 + 1):
                            if pos >= 0:
                                sb = pos + 1 + (si * m + sj) * m + sk
                                qa, qb = w_items[sb], w_items[sb + 1]
                            for q in range(qa, qb):
                                t = w_items[q]
                                if not (tlo[t, 0] > hi0 or thi[t, 0] < lo0 or tlo[t, 1] > hi1 or thi[t, 1] < lo1
                                        or tlo[t, 2] > hi2 or thi[t, 2] < lo2):
                                    return True
    return False


@njit(cache=True, error_model="numpy", parallel=True)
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
        i0, i1, j0, j1, k0, k1 = _bin_range(
            tlo[t, 0] - rmax - slack, thi[t, 0] + rmax + slack, tlo[t, 1] - rmax - slack, thi[t, 1] + rmax + slack,
            tlo[t, 2] - rmax - slack, thi[t, 2] + rmax + slack, g_origin[0], g_origin[1], g_origin[2], g_inv_h[0],
            g_inv_h[1], g_inv_h[2], g_dims[0], g_dims[1], g_dims[2])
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
    for c in prange(cells.shape[0]):
        b = cells[c]
        for q in range(g_start[b], g_start[b + 1]):
            e = g_items[q]
            if state[e] == 0:  # (two threads may test a tet of two cells at once: the same answer, the same byte)
                near = _box_near_wall(points, tets, e, rmax, tlo, thi, w_origin, w_inv_h, w_dims, w_start, w_items)
                state[e] = 2 if near else 1
    return state == 2


DENSE_BIN = 32      # a wall-grid bin listing more triangles than this gets a sub-grid
SUB_BIN_ITEMS = 8   # ... of m^3 bins, m = (its count / this)^(1/3), 2 .. MAX_SPLIT
MAX_SPLIT = 8


@njit(cache=True, error_model="numpy")
def refine_wall_grid(start, items, tlo, thi, origin, inv_h, dims, dense, per_sub, max_split):
    """(start, items) of the wall grid with every bin of more than ``dense`` triangles split into a sub-grid
    (module docstring): the coarse bins' lists first, then one block per dense bin, [m, m^3 + 1 offsets,
    the sub-bins' items]."""
    nb = dims[0] * dims[1] * dims[2]
    split = np.zeros(nb, dtype=np.int64)
    size = 0  # the coarse lists
    for b in range(nb):
        c = start[b + 1] - start[b]
        if c > dense:
            side = (c / per_sub) ** (1.0 / 3.0)
            split[b] = min(max(int(side) + (int(side) < side), 2), max_split)  # ceil
            size += 1
        else:
            size += c
    total = size
    out = np.empty(0, dtype=np.int64)
    out_start = np.empty(nb + 1, dtype=np.int64)
    q = 0  # the next free slot of the coarse lists
    pos = size  # where the next dense bin's block begins
    for it in range(2):
        if it == 1:
            out = np.empty(total, dtype=np.int64)
        for b in range(nb):
            m = split[b]
            if it == 1:
                out_start[b] = q
                if m == 0:
                    for e in range(start[b], start[b + 1]):
                        out[q] = items[e]
                        q += 1
                    continue
                out[q] = -1 - pos
                q += 1
                out[pos] = m
            elif m == 0:
                continue
            i = b // (dims[1] * dims[2])
            j = (b // dims[2]) % dims[1]
            k = b % dims[2]
            counts = np.zeros(m * m * m, dtype=np.int64)
            for e in range(start[b], start[b + 1]):
                t = items[e]
                i0, i1, j0, j1, k0, k1 = _sub_ranges(tlo[t, 0], thi[t, 0], tlo[t, 1], thi[t, 1], tlo[t, 2], thi[t, 2],
                                                     origin[0], origin[1], origin[2], inv_h[0], inv_h[1], inv_h[2],
                                                     i, j, k, m)
                for si in range(i0, i1 + 1):
                    for sj in range(j0, j1 + 1):
                        for sk in range(k0, k1 + 1):
                            counts[(si * m + sj) * m + sk] += 1
            if it == 0:
                total += 1 + m * m * m + 1
                for sb in range(m * m * m):  # (not counts.sum(): numba's array math, imported by every run)
                    total += counts[sb]
                continue
            offsets = pos + 1
            at = offsets + m * m * m + 1
            for sb in range(m * m * m):
                out[offsets + sb] = at
                at += counts[sb]
            out[offsets + m * m * m] = at
            for sb in range(m * m * m):
                counts[sb] = out[offsets + sb]  # now the next free slot of each sub-bin
            for e in range(start[b], start[b + 1]):
                t = items[e]
                i0, i1, j0, j1, k0, k1 = _sub_ranges(tlo[t, 0], thi[t, 0], tlo[t, 1], thi[t, 1], tlo[t, 2], thi[t, 2],
                                                     origin[0], origin[1], origin[2], inv_h[0], inv_h[1], inv_h[2],
                                                     i, j, k, m)
                for si in range(i0, i1 + 1):
                    for sj in range(j0, j1 + 1):
                        for sk in range(k0, k1 + 1):
                            sb = (si * m + sj) * m + sk
                            out[counts[sb]] = t
                            counts[sb] += 1
            pos = at
    out_start[nb] = q
    return out_start, out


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
        self.grid.items = self.ids[self.grid.items] if len(self.ids) else self.grid.items.astype(np.int64)
        g = self.grid
        if len(g.start) > 1 and np.diff(g.start).max() > DENSE_BIN:  # (else not even the kernel is loaded: ~20 ms)
            g.start, g.items = refine_wall_grid(g.start, g.items, self.tlo, self.thi, g.origin, g.inv_h, g.dims,
                                                DENSE_BIN, SUB_BIN_ITEMS, MAX_SPLIT)
        self._flags = {}

    def near_wall(self, points, tets, rmax, tet_grid, mesh_key=None):
        """Per tet of the mesh (``points``, ``tets``, its locator grid ``tet_grid``): may a sphere of radius rmax
        in it touch a wall?  With ``mesh_key`` (the flow's cache key) the flags are kept on disk beside the flow's
        entry, keyed by it, the wall triangles, rmax and this module's source (``tracking.cache.store_side``):
        computing them reads the grid cells and vertex ids of every tet near the walls, and on OpenFOAM's
        motorBike tutorial that paged in 610 MB of the mapped flow entry, 60 % of the run's peak memory."""
        key = float(rmax)
        if key not in self._flags:
            if len(self.ids) == 0:
                self._flags = {key: np.zeros(len(tets), dtype=np.bool_)}
                return self._flags[key]
            side = self._side_key(mesh_key, key) if mesh_key else None
            flags = _cache.load_side("near", side, len(tets)) if side else None
            if flags is None:
                w, g = self.grid, tet_grid
                flags = near_wall_flags(points, tets, rmax, self.ids, self.tlo, self.thi, w.origin, w.inv_h, w.dims,
                                        w.start, w.items, g.origin, g.inv_h, g.dims, g.start, g.items)
                if side:
                    _cache.store_side("near", side, flags)
            self._flags = {key: flags}
        return self._flags[key]

    def _side_key(self, mesh_key: str, rmax: float) -> str:
        h = hashlib.blake2b(digest_size=20)
        h.update(f"{mesh_key}\0{rmax!r}\0".encode())
        h.update(np.ascontiguousarray(self.ids, dtype=np.int64).tobytes())
        h.update(Path(__file__).read_bytes())  # the flags' meaning is this module's code
        return h.hexdigest()
