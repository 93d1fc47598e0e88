"""Point location: a uniform-grid index of tet bounding boxes, barycentric coordinates, and the
OpenFOAM-style walk from tet to neighbour along a straight displacement.

The walk works in each tet's barycentric coordinates lambda(s) = lambda(p) + s * dlambda for the
segment p + s*D: it leaves the tet through the face i whose lambda_i reaches zero first.  A step
therefore costs O(number of tets crossed), never a global search; the grid is used only to inject
particles and as a fall-back when a walk does not converge (e.g. degenerate round-off at an edge).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bouncestick.jit import intrinsic, njit, prange

MAX_WALK = 2000  # tets crossed in one leg before the walk gives up and re-locates from the grid


#: width of the per-tet record of the push (tracking/push.py), in float64 columns: the barycentric frame in
#: columns 0..11 (v0, then the rows of M), and in columns 12..15 eight int32: the neighbours across faces 0..3
#: (int32 columns 24..27) and the four vertex ids (28..31).  128 bytes, two cache lines; the velocities are read
#: from the flow's point table through the vertex ids (a tet's vertices are its neighbours' too, so those rows
#: are mostly in cache already), and the cell size from the flow's tet_L
RECORD_WIDTH = 16
NBR_COLUMN = 24     # first int32 column of the neighbours
VERTEX_COLUMN = 28  # first int32 column of the vertex ids


def tet_records(frames, nbr, tets):
    """The per-tet records (:data:`RECORD_WIDTH` columns) with the frames, neighbours and vertex ids, rows
    aligned to 64-byte cache lines.  The flow keeps its frames here (and the cache stores them so), so that a
    tracker neither builds its records nor holds a second copy of the frames."""
    nt = len(frames)
    if nt and (max(int(np.abs(nbr).max()), int(tets.max())) >= 2**31 - 1):
        raise ValueError(f"{nt} tets: the records hold neighbour and vertex ids as int32 (at most 2**31 - 2)")
    raw = np.zeros(nt * RECORD_WIDTH + 8)
    off = (-raw.ctypes.data % 64) // 8
    rec = raw[off:off + nt * RECORD_WIDTH].reshape(nt, RECORD_WIDTH)
    rec[:, :12] = frames[:, :12]
    ints = rec.view(np.int32)
    ints[:, NBR_COLUMN:NBR_COLUMN + 4] = nbr
    ints[:, VERTEX_COLUMN:VERTEX_COLUMN + 4] = tets
    return rec


def record_neighbours(rec):
    """The neighbours (nt, 4) int32 inside the records: a view, no copy (face i's neighbour, or -1 - the
    boundary triangle crossed there)."""
    return rec.view(np.int32)[:, NBR_COLUMN:NBR_COLUMN + 4]


def record_vertices(rec):
    """The vertex ids (nt, 4) int32 inside the records: a view, no copy."""
    return rec.view(np.int32)[:, VERTEX_COLUMN:VERTEX_COLUMN + 4]


@njit(cache=True, error_model="numpy")
def tet_frames(points, tets):
    """Per tet: v0 (3) and the 3x3 matrix M with lambda_{1..3} = M (x - v0), as (nt, 12)."""
    nt = tets.shape[0]
    out = np.empty((nt, 12))
    for t in range(nt):
        a = points[tets[t, 0]]
        e = np.empty((3, 3))
        for k in range(3):
            for q in range(3):
                e[q, k] = points[tets[t, k + 1], q] - a[q]
        # inverse of the edge matrix e (columns = edges)
        det = (e[0, 0] * (e[1, 1] * e[2, 2] - e[1, 2] * e[2, 1])
               - e[0, 1] * (e[1, 0] * e[2, 2] - e[1, 2] * e[2, 0])
               + e[0, 2] * (e[1, 0] * e[2, 1] - e[1, 1] * e[2, 0]))
        inv = 1.0 / det
        out[t, 0] = a[0]
        out[t, 1] = a[1]
        out[t, 2] = a[2]
        out[t, 3] = (e[1, 1] * e[2, 2] - e[1, 2] * e[2, 1]) * inv
        out[t, 4] = (e[0, 2] * e[2, 1] - e[0, 1] * e[2, 2]) * inv
        out[t, 5] = (e[0, 1] * e[1, 2] - e[0, 2] * e[1, 1]) * inv
        out[t, 6] = (e[1, 2] * e[2, 0] - e[1, 0] * e[2, 2]) * inv
        out[t, 7] = (e[0, 0] * e[2, 2] - e[0, 2] * e[2, 0]) * inv
        out[t, 8] = (e[0, 2] * e[1, 0] - e[0, 0] * e[1, 2]) * inv
        out[t, 9] = (e[1, 0] * e[2, 1] - e[1, 1] * e[2, 0]) * inv
        out[t, 10] = (e[0, 1] * e[2, 0] - e[0, 0] * e[2, 1]) * inv
        out[t, 11] = (e[0, 0] * e[1, 1] - e[0, 1] * e[1, 0]) * inv
    return out


@intrinsic
def prefetch_row(typingctx, arr, row, col):
    """Hint the memory system to fetch the cache line holding arr[row, col] (llvm.prefetch, read, keep in
    all levels); no effect on results, no fault for any address."""
    # numba's modules here, not at import: a process that runs the ahead-of-time kernels never imports numba
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    sig = types.void(arr, row, col)

    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [args[1], args[2]], wraparound=False)
        i8p, i32 = ir.IntType(8).as_pointer(), ir.IntType(32)
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32]),
                                            "llvm.prefetch.p0")
        builder.call(fn, [builder.bitcast(ptr, i8p), i32(0), i32(3), i32(1)])
        return context.get_dummy_value()

    return sig, codegen


@njit(cache=True, error_model="numpy", inline="always")
def bary(F, t, x0, x1, x2, lam):
    d0 = x0 - F[t, 0]
    d1 = x1 - F[t, 1]
    d2 = x2 - F[t, 2]
    l1 = F[t, 3] * d0 + F[t, 4] * d1 + F[t, 5] * d2
    l2 = F[t, 6] * d0 + F[t, 7] * d1 + F[t, 8] * d2
    l3 = F[t, 9] * d0 + F[t, 10] * d1 + F[t, 11] * d2
    lam[0] = 1.0 - l1 - l2 - l3
    lam[1] = l1
    lam[2] = l2
    lam[3] = l3


@njit(cache=True, error_model="numpy", inline="always")
def dbary(F, t, d0, d1, d2, dl):
    """Change of the barycentric coordinates along the vector d."""
    l1 = F[t, 3] * d0 + F[t, 4] * d1 + F[t, 5] * d2
    l2 = F[t, 6] * d0 + F[t, 7] * d1 + F[t, 8] * d2
    l3 = F[t, 9] * d0 + F[t, 10] * d1 + F[t, 11] * d2
    dl[0] = -l1 - l2 - l3
    dl[1] = l1
    dl[2] = l2
    dl[3] = l3


# ---------------------------------------------------------------------- uniform grid (CSR)
@njit(cache=True, error_model="numpy")
def _grid_fill(lo, hi, origin, inv_h, dims):
    n = lo.shape[0]
    nb = dims[0] * dims[1] * dims[2]
    count = np.zeros(nb + 1, dtype=np.int64)
    for it in range(2):
        if it == 1:
            for b in range(nb):
                count[b + 1] += count[b]
            items = np.empty(count[nb], dtype=np.int32)
            fill = count[:-1].copy()
        for e in range(n):
            i0 = min(max(int((lo[e, 0] - origin[0]) * inv_h[0]), 0), dims[0] - 1)
            j0 = min(max(int((lo[e, 1] - origin[1]) * inv_h[1]), 0), dims[1] - 1)
            k0 = min(max(int((lo[e, 2] - origin[2]) * inv_h[2]), 0), dims[2] - 1)
            i1 = min(max(int((hi[e, 0] - origin[0]) * inv_h[0]), 0), dims[0] - 1)
            j1 = min(max(int((hi[e, 1] - origin[1]) * inv_h[1]), 0), dims[1] - 1)
            k1 = min(max(int((hi[e, 2] - origin[2]) * inv_h[2]), 0), dims[2] - 1)
            for i in range(i0, i1 + 1):
                for j in range(j0, j1 + 1):
                    for k in range(k0, k1 + 1):
                        b = (i * dims[1] + j) * dims[2] + k
                        if it == 0:
                            count[b + 1] += 1
                        else:
                            items[fill[b]] = e
                            fill[b] += 1
    return count, items


@dataclass
class Grid:
    origin: np.ndarray
    inv_h: np.ndarray
    dims: np.ndarray
    start: np.ndarray
    items: np.ndarray

    @classmethod
    def build(cls, lo, hi, domain_lo, domain_hi, target_bins):
        ext = np.maximum(domain_hi - domain_lo, 1e-300)
        pad = 1e-9 * ext.max()
        origin = domain_lo - pad
        ext = ext + 2 * pad
        h = (ext.prod() / max(target_bins, 1)) ** (1.0 / 3.0)
        if len(lo):
            # bins no smaller than twice a typical box along each axis: on a thin (one cell thick, 2-D) mesh the
            # volume rule alone gives in-plane bins much finer than the cells, and each box then lands in ~20
            # bins (36 MB of items for 252k tets); with this floor a box overlaps a few bins.
            h = np.maximum(h, 2.0 * np.median(hi - lo, axis=0))
        dims = np.maximum(1, np.minimum(np.ceil(ext / h), 1024)).astype(np.int64)
        inv_h = dims / ext
        start, items = _grid_fill(np.ascontiguousarray(lo), np.ascontiguousarray(hi), origin, inv_h, dims)
        return cls(origin, inv_h, dims, start, items)


@njit(cache=True, error_model="numpy")
def locate_point(x, F, g_origin, g_inv_h, g_dims, g_start, g_items, tol):
    """Tet containing x (largest minimum barycentric coordinate among grid candidates), or -1."""
    i = int((x[0] - g_origin[0]) * g_inv_h[0])
    j = int((x[1] - g_origin[1]) * g_inv_h[1])
    k = int((x[2] - g_origin[2]) * g_inv_h[2])
    if i < 0 or j < 0 or k < 0 or i >= g_dims[0] or j >= g_dims[1] or k >= g_dims[2]:
        return -1
    lam = np.empty(4)
    best, bestv = _best_in_bin(x, F, g_start, g_items, (i * g_dims[1] + j) * g_dims[2] + k, lam)
    if bestv < -tol:
        return -1
    return best


@njit(cache=True, error_model="numpy", inline="always")
def _best_in_bin(x, F, g_start, g_items, b, lam):
    """(tet, its least barycentric coordinate at x) for the first candidate of grid bin b that contains x, else
    the candidate whose least coordinate is largest; (-1, -inf) for an empty bin."""
    best = -1
    bestv = -np.inf
    for q in range(g_start[b], g_start[b + 1]):
        t = g_items[q]
        bary(F, t, x[0], x[1], x[2], lam)
        m = min(min(lam[0], lam[1]), min(lam[2], lam[3]))
        if m > bestv:
            bestv = m
            best = t
            if m >= 0.0:
                break
    return best, bestv


@njit(cache=True, error_model="numpy")
def locate_into(x, F, g_origin, g_inv_h, g_dims, g_start, g_items, tol):
    """The tet at a point that may lie a round-off outside the mesh, and the point moved into it.

    For the periodic image of a crossing point (tracking/periodic.py): the two patches of a pair agree only to the
    precision of the file's coordinates (float32 from OpenFOAM's and many VTK readers: ~1e-7 of the coordinates,
    more than locate_point's tolerance in small cells).  The grid bin is clamped into the grid; among its tets,
    the one whose least barycentric coordinate is largest, if that is >= -tol; x is moved to the point of that
    tet's closure with the negative coordinates set to 0 and the others scaled to sum 1 (a shift of the order of
    the mismatch); a tet that contains x is taken as it is, as locate_point does.  Returns the tet, or -1 (x
    unchanged)."""
    i = min(max(int((x[0] - g_origin[0]) * g_inv_h[0]), 0), g_dims[0] - 1)
    j = min(max(int((x[1] - g_origin[1]) * g_inv_h[1]), 0), g_dims[1] - 1)
    k = min(max(int((x[2] - g_origin[2]) * g_inv_h[2]), 0), g_dims[2] - 1)
    lam = np.empty(4)
    best, bestv = _best_in_bin(x, F, g_start, g_items, (i * g_dims[1] + j) * g_dims[2] + k, lam)
    if best < 0 or bestv < -tol:
        return -1
    if bestv >= 0.0:
        return best
    _clamp_into(x, F, best, lam)
    return best


@njit(cache=True, error_model="numpy")
def locate_beside(x, F, tets, pmask, bit, g_origin, g_inv_h, g_dims, g_start, g_items, tol):
    """The tet beside a patch (nearest_beside: a vertex of it on the patch, ``pmask[point] & bit``; a periodic
    partner's, tracking/push.py) at or nearest a point just off it, and the point moved into that tet's closure
    (move_into); -1 (x unchanged) where none of those tets has a least barycentric coordinate >= -tol.

    For the image of a crossing point on the partner patch.  The two sides of an AMI interface are meshed apart,
    so each one's facets cut the curved surface at other points: the image of a point of one side's facet lies
    up to the facets' sagitta off the other side's, outside its mesh (annularThermalMixer's rotor-stator AMI, a
    cylinder of 48 mm: a few micrometres, ~1 % of the tets' height there), or inside a tet of the side it came
    from, which is therefore never a candidate."""
    best, bestv, _ = nearest_beside(x, F, tets, pmask, bit, g_origin, g_inv_h, g_dims, g_start, g_items)
    if best < 0 or bestv < -tol:
        return -1
    move_into(x, F, best)
    return best


@njit(cache=True, error_model="numpy")
def nearest_beside(x, F, tets, pmask, bit, g_origin, g_inv_h, g_dims, g_start, g_items):
    """(tet, its least barycentric coordinate at x, how far x lies outside it [m]) of the tets beside a patch
    that contains x (0 m) or, where none does, that lies nearest it (by the farthest of its faces' planes that x
    is behind: _outside; the largest least coordinate instead picked tets up to twice as far in the test of two
    rings); (-1, -inf, inf) where there is none.  Beside the patch: a vertex of the
    tet is one of its points, ``pmask[point] & bit``.  A point at the patch's edge, where it meets the next patch
    (an interface's end walls), lies in a tet of that next patch's face, which touches the patch only there: in a
    test of two rings one cell deep, 40 of the 192 interface points were inside a tet with a face on the other
    side.  The side a crossing came from is never one of these: an interface's two sides share no point.  The
    candidates: the tets of x's grid bin (clamped into the grid), and of the 26 bins around it where none of
    those contains x (a point at a bin's edge)."""
    i = min(max(int((x[0] - g_origin[0]) * g_inv_h[0]), 0), g_dims[0] - 1)
    j = min(max(int((x[1] - g_origin[1]) * g_inv_h[1]), 0), g_dims[1] - 1)
    k = min(max(int((x[2] - g_origin[2]) * g_inv_h[2]), 0), g_dims[2] - 1)
    lam = np.empty(4)
    best, bestv, bestd = -1, -np.inf, np.inf
    for ring in range(2):
        for di in range(-ring, ring + 1):
            for dj in range(-ring, ring + 1):
                for dk in range(-ring, ring + 1):
                    if ring == 1 and di == 0 and dj == 0 and dk == 0:
                        continue
                    a, b, c = i + di, j + dj, k + dk
                    if a < 0 or b < 0 or c < 0 or a >= g_dims[0] or b >= g_dims[1] or c >= g_dims[2]:
                        continue
                    cell = (a * g_dims[1] + b) * g_dims[2] + c
                    for q in range(g_start[cell], g_start[cell + 1]):
                        t = g_items[q]
                        if not (pmask[tets[t, 0]] & bit or pmask[tets[t, 1]] & bit or pmask[tets[t, 2]] & bit
                                or pmask[tets[t, 3]] & bit):
                            continue
                        bary(F, t, x[0], x[1], x[2], lam)
                        m = min(min(lam[0], lam[1]), min(lam[2], lam[3]))
                        if m >= 0.0:
                            return t, m, 0.0
                        d = _outside(F, t, lam)
                        if d < bestd:
                            bestd, bestv, best = d, m, t
    return best, bestv, bestd


@njit(cache=True, error_model="numpy", inline="always")
def _outside(F, t, lam):
    """How far a point with barycentric coordinates lam (not all >= 0) lies outside tet t: the largest distance
    behind one of its faces' planes, -lam_f / |grad lam_f| (a lower bound of the distance to the tet)."""
    d = 0.0
    for f in range(4):
        if lam[f] < 0.0:
            if f == 0:
                g0 = F[t, 3] + F[t, 6] + F[t, 9]
                g1 = F[t, 4] + F[t, 7] + F[t, 10]
                g2 = F[t, 5] + F[t, 8] + F[t, 11]
            else:
                g0, g1, g2 = F[t, 3 * f], F[t, 3 * f + 1], F[t, 3 * f + 2]
            d = max(d, -lam[f] / np.sqrt(g0 * g0 + g1 * g1 + g2 * g2))
    return d


@njit(cache=True, error_model="numpy")
def move_into(x, F, t):
    """Move a point near tet t into its closure: straight onto the plane of each face it lies behind (the
    shortest move, the gap itself; setting the coordinate to 0 and scaling the others moves it towards the
    opposite vertex, up to twice as far in the test of two rings), then what round-off leaves as locate_into
    does.  A point inside t stays where it is."""
    lam = np.empty(4)
    for _ in range(3):
        bary(F, t, x[0], x[1], x[2], lam)
        f = 0
        for q in range(1, 4):
            if lam[q] < lam[f]:
                f = q
        if lam[f] >= 0.0:
            return
        if f == 0:  # the gradient of lambda_f: row f - 1 of the frame's matrix; of lambda_0, minus their sum
            g0 = -(F[t, 3] + F[t, 6] + F[t, 9])
            g1 = -(F[t, 4] + F[t, 7] + F[t, 10])
            g2 = -(F[t, 5] + F[t, 8] + F[t, 11])
        else:
            g0, g1, g2 = F[t, 3 * f], F[t, 3 * f + 1], F[t, 3 * f + 2]
        c = -lam[f] / (g0 * g0 + g1 * g1 + g2 * g2)
        x[0] += c * g0
        x[1] += c * g1
        x[2] += c * g2
    _clamp_into(x, F, t, lam)


@njit(cache=True, error_model="numpy", inline="always")
def _clamp_into(x, F, t, lam):
    """Move x to the point of tet t's closure with its negative barycentric coordinates set to 0 and the others
    scaled to sum 1 (lam: scratch)."""
    bary(F, t, x[0], x[1], x[2], lam)
    tot = 0.0
    for q in range(4):
        lam[q] = max(lam[q], 0.0)
        tot += lam[q]
    _point_at(F, t, lam[1] / tot, lam[2] / tot, lam[3] / tot, x)


@njit(cache=True, error_model="numpy", inline="always")
def _point_at(F, t, l1, l2, l3, x):
    """x = x0 + J (l1, l2, l3): the point of tet t with barycentric coordinates (1 - l1 - l2 - l3, l1, l2, l3),
    J the inverse of the frame's matrix (its rows in F[t, 3:12])."""
    m00, m01, m02 = F[t, 3], F[t, 4], F[t, 5]
    m10, m11, m12 = F[t, 6], F[t, 7], F[t, 8]
    m20, m21, m22 = F[t, 9], F[t, 10], F[t, 11]
    det = m00 * (m11 * m22 - m12 * m21) - m01 * (m10 * m22 - m12 * m20) + m02 * (m10 * m21 - m11 * m20)
    x[0] = F[t, 0] + ((m11 * m22 - m12 * m21) * l1 - (m01 * m22 - m02 * m21) * l2
                      + (m01 * m12 - m02 * m11) * l3) / det
    x[1] = F[t, 1] + (-(m10 * m22 - m12 * m20) * l1 + (m00 * m22 - m02 * m20) * l2
                      - (m00 * m12 - m02 * m10) * l3) / det
    x[2] = F[t, 2] + ((m10 * m21 - m11 * m20) * l1 - (m00 * m21 - m01 * m20) * l2
                      + (m00 * m11 - m01 * m10) * l3) / det


@njit(cache=True, error_model="numpy")
def inset(x, F, t, frac, lam):
    """Move x, a point of tet t's closure, the fraction ``frac`` of the way to the tet's centroid: its barycentric
    coordinates (1 - frac) lam + frac / 4, none of them 0.  For the periodic image of a crossing point, which
    locate_into leaves on the partner's face: a particle moving along the seam (no swirl at a wedge's planes in
    a foamToVTK export) would otherwise leave through that face again at once, round-off deciding the side, and
    go back and forth between the two patches without moving."""
    bary(F, t, x[0], x[1], x[2], lam)
    _point_at(F, t, (1.0 - frac) * lam[1] + 0.25 * frac, (1.0 - frac) * lam[2] + 0.25 * frac,
              (1.0 - frac) * lam[3] + 0.25 * frac, x)


@njit(cache=True, error_model="numpy", parallel=True, split=("X",))
def locate_many(X, F, g_origin, g_inv_h, g_dims, g_start, g_items, tol):
    out = np.empty(X.shape[0], dtype=np.int64)
    for p in prange(X.shape[0]):
        out[p] = locate_point(X[p], F, g_origin, g_inv_h, g_dims, g_start, g_items, tol)
    return out


@njit(cache=True, error_model="numpy")
def walk(F, nbr, near_wall, tet, p, D, smax, lam, dl, have_lam=False):
    """Walk the point p + s*D from s=0 (in tet) towards s=smax.

    Returns (tet, s, btri, near): btri >= 0 if a boundary triangle is crossed at s (tet is then the
    tet on the fluid side), btri = -1 if smax is reached, btri = -2 if the walk did not converge.
    near is True if any tet visited is flagged near a wall.  have_lam: lam already holds the barycentric
    coordinates of p in tet.  (Written with scalars: helpers taking arrays cost reference counting.)
    """
    p0, p1, p2 = p[0], p[1], p[2]
    D0, D1, D2 = D[0], D[1], D[2]
    s = 0.0
    near = near_wall[tet]
    if have_lam:
        a0, a1, a2, a3 = lam[0], lam[1], lam[2], lam[3]
    for it in range(MAX_WALK):
        if it > 0 or not have_lam:
            q0, q1, q2 = p0 - F[tet, 0], p1 - F[tet, 1], p2 - F[tet, 2]
            a1 = F[tet, 3] * q0 + F[tet, 4] * q1 + F[tet, 5] * q2
            a2 = F[tet, 6] * q0 + F[tet, 7] * q1 + F[tet, 8] * q2
            a3 = F[tet, 9] * q0 + F[tet, 10] * q1 + F[tet, 11] * q2
            a0 = 1.0 - a1 - a2 - a3
        b1 = F[tet, 3] * D0 + F[tet, 4] * D1 + F[tet, 5] * D2
        b2 = F[tet, 6] * D0 + F[tet, 7] * D1 + F[tet, 8] * D2
        b3 = F[tet, 9] * D0 + F[tet, 10] * D1 + F[tet, 11] * D2
        b0 = -b1 - b2 - b3
        sexit = np.inf
        fexit = -1
        if b0 < 0.0:
            sexit = -a0 / b0
            fexit = 0
        if b1 < 0.0 and -a1 / b1 < sexit:
            sexit = -a1 / b1
            fexit = 1
        if b2 < 0.0 and -a2 / b2 < sexit:
            sexit = -a2 / b2
            fexit = 2
        if b3 < 0.0 and -a3 / b3 < sexit:
            sexit = -a3 / b3
            fexit = 3
        if sexit >= smax:
            lam[0], lam[1], lam[2], lam[3] = a0, a1, a2, a3
            dl[0], dl[1], dl[2], dl[3] = b0, b1, b2, b3
            return tet, smax, -1, near
        if sexit > s:
            s = sexit
        nb = np.int64(nbr[tet, fexit])  # the push's nbr: the int32 view into the records, in the same row
        if nb < 0:
            return tet, s, -1 - nb, near
        tet = nb
        near = near or near_wall[tet]
    return tet, s, -2, near
