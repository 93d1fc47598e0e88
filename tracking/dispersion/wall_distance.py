"""Distance from points to the nearest wall, the direction away from it, and the friction velocity there.

Wall distance: the exact Euclidean distance from each point to the nearest wall triangle, by branch and
bound in a bounding-volume hierarchy of the wall triangles (a subtree is skipped only when its box is farther
than the best distance found, so the result is exact), with the exact point-triangle distance (closest point
on a triangle by Voronoi regions, Ericson 2005, "Real-Time Collision Detection", sec. 5.1.5).

Friction velocity u_tau per wall face, from the velocity at the owner cell's centre: Spalding's (1961) law of
the wall, valid from the viscous sublayer to the log layer (J. Appl. Mech. 28, 455, eq. for y+(u+)):
    y+ = u+ + exp(-kappa B) [exp(kappa u+) - 1 - kappa u+ - (kappa u+)^2/2 - (kappa u+)^3/6],
u+ = U_t/u_tau, y+ = y u_tau/nu, kappa = 0.41, B = 5.2; solved for u_tau by bisection.  On a low-Re mesh
(first cell at y+ < 1) this is u_tau = sqrt(nu U_t / y), the wall shear of the resolved profile.
"""

from __future__ import annotations

import math

import numpy as np

from bouncestick.jit import njit, prange

KAPPA, B_LOG = 0.41, 5.2  # von Karman constant and log-law intercept in Spalding's (1961) law


@njit(cache=True, error_model="numpy")
def _closest_on_triangle(p0, p1, p2, a, b, c):
    """Closest point to p on triangle abc (Ericson 2005, sec. 5.1.5, ClosestPtPointTriangle)."""
    ab0, ab1, ab2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    ac0, ac1, ac2 = c[0] - a[0], c[1] - a[1], c[2] - a[2]
    ap0, ap1, ap2 = p0 - a[0], p1 - a[1], p2 - a[2]
    d1 = ab0 * ap0 + ab1 * ap1 + ab2 * ap2
    d2 = ac0 * ap0 + ac1 * ap1 + ac2 * ap2
    if d1 <= 0.0 and d2 <= 0.0:
        return a[0], a[1], a[2]
    bp0, bp1, bp2 = p0 - b[0], p1 - b[1], p2 - b[2]
    d3 = ab0 * bp0 + ab1 * bp1 + ab2 * bp2
    d4 = ac0 * bp0 + ac1 * bp1 + ac2 * bp2
    if d3 >= 0.0 and d4 <= d3:
        return b[0], b[1], b[2]
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return a[0] + v * ab0, a[1] + v * ab1, a[2] + v * ab2
    cp0, cp1, cp2 = p0 - c[0], p1 - c[1], p2 - c[2]
    d5 = ab0 * cp0 + ab1 * cp1 + ab2 * cp2
    d6 = ac0 * cp0 + ac1 * cp1 + ac2 * cp2
    if d6 >= 0.0 and d5 <= d6:
        return c[0], c[1], c[2]
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return a[0] + w * ac0, a[1] + w * ac1, a[2] + w * ac2
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return b[0] + w * (c[0] - b[0]), b[1] + w * (c[1] - b[1]), b[2] + w * (c[2] - b[2])
    den = 1.0 / (va + vb + vc)
    v = vb * den
    w = vc * den
    return a[0] + ab0 * v + ac0 * w, a[1] + ab1 * v + ac1 * w, a[2] + ab2 * v + ac2 * w


LEAF = 4  # triangles per leaf of the bounding-volume hierarchy


@njit(cache=True, error_model="numpy")
def _build_bvh(tlo, thi, cen):
    """Bounding-volume hierarchy of triangles (boxes tlo/thi, centroids cen): median splits along the longest
    axis of the centroids' box, LEAF triangles per leaf.  Returns node boxes, children (-1 at leaves), the
    leaves' ranges into `order` (a permutation of the triangles)."""
    nt = tlo.shape[0]
    cap = 2 * nt + 1  # a binary tree with at most nt leaves
    lo = np.empty((cap, 3))
    hi = np.empty((cap, 3))
    left = np.full(cap, -1, np.int64)
    right = np.full(cap, -1, np.int64)
    start = np.zeros(cap, np.int64)
    count = np.zeros(cap, np.int64)
    order = np.arange(nt)
    stack = np.empty(128, np.int64)
    start[0], count[0] = 0, nt
    n_nodes = 1
    top = 0
    stack[0] = 0
    while top >= 0:
        nd = stack[top]
        top -= 1
        s0, c = start[nd], count[nd]
        for q in range(3):
            lo[nd, q], hi[nd, q] = np.inf, -np.inf
        clo = np.full(3, np.inf)
        chi = np.full(3, -np.inf)
        for i in range(s0, s0 + c):
            t = order[i]
            for q in range(3):
                lo[nd, q] = min(lo[nd, q], tlo[t, q])
                hi[nd, q] = max(hi[nd, q], thi[t, q])
                clo[q] = min(clo[q], cen[t, q])
                chi[q] = max(chi[q], cen[t, q])
        if c <= LEAF:
            continue
        ax = 0
        for q in range(1, 3):
            if chi[q] - clo[q] > chi[ax] - clo[ax]:
                ax = q
        sub = order[s0:s0 + c].copy()
        keys = np.empty(c)
        for i in range(c):
            keys[i] = cen[sub[i], ax]
        srt = np.argsort(keys, kind="mergesort")
        for i in range(c):
            order[s0 + i] = sub[srt[i]]
        half = c // 2
        left[nd], right[nd] = n_nodes, n_nodes + 1
        start[n_nodes], count[n_nodes] = s0, half
        start[n_nodes + 1], count[n_nodes + 1] = s0 + half, c - half
        stack[top + 1], stack[top + 2] = n_nodes, n_nodes + 1
        top += 2
        n_nodes += 2
    return lo[:n_nodes].copy(), hi[:n_nodes].copy(), left[:n_nodes].copy(), right[:n_nodes].copy(), \
        start[:n_nodes].copy(), count[:n_nodes].copy(), order


@njit(cache=True, error_model="numpy", inline="always")
def _box_dist2(p0, p1, p2, lo, hi, nd):
    """Squared distance from the point to node nd's box (0 inside)."""
    d0 = max(lo[nd, 0] - p0, 0.0, p0 - hi[nd, 0])
    d1 = max(lo[nd, 1] - p1, 0.0, p1 - hi[nd, 1])
    d2 = max(lo[nd, 2] - p2, 0.0, p2 - hi[nd, 2])
    return d0 * d0 + d1 * d1 + d2 * d2


@njit(cache=True, error_model="numpy", parallel=True, split=("P", "best_d", "best_t", "best_q"))
def _nearest(P, tri_pts, lo, hi, left, right, start, count, order, best_d, best_t, best_q):
    """Exact nearest triangle of each point: branch and bound down the hierarchy (a subtree is skipped when
    its box is farther than the best distance found), nearer child first."""
    for i in prange(P.shape[0]):
        p0, p1, p2 = P[i, 0], P[i, 1], P[i, 2]
        stack = np.empty(128, np.int64)
        top = 0
        stack[0] = 0
        bd2 = np.inf
        bt = -1
        q0 = q1 = q2 = 0.0
        while top >= 0:
            nd = stack[top]
            top -= 1
            if _box_dist2(p0, p1, p2, lo, hi, nd) > bd2:
                continue
            if left[nd] < 0:
                for j in range(start[nd], start[nd] + count[nd]):
                    t = order[j]
                    c0, c1, c2 = _closest_on_triangle(p0, p1, p2, tri_pts[t, 0], tri_pts[t, 1], tri_pts[t, 2])
                    dd = (p0 - c0) ** 2 + (p1 - c1) ** 2 + (p2 - c2) ** 2
                    if dd < bd2 or (dd == bd2 and t < bt):
                        bd2, bt, q0, q1, q2 = dd, t, c0, c1, c2
                continue
            a, b = left[nd], right[nd]
            da = _box_dist2(p0, p1, p2, lo, hi, a)
            db = _box_dist2(p0, p1, p2, lo, hi, b)
            if da < db:  # push the farther first: the nearer is searched first
                a, b = b, a
            stack[top + 1], stack[top + 2] = a, b
            top += 2
        best_d[i] = math.sqrt(bd2)
        best_t[i] = bt
        best_q[i, 0], best_q[i, 1], best_q[i, 2] = q0, q1, q2


def nearest_wall(P, tri_pts, tri_normal):
    """Exact distance from each point P (m, 3) to the nearest triangle of tri_pts (nt, 3, 3).

    Returns (distance (m,), unit direction from the nearest wall point towards P (m, 3) -- the triangle's
    normal where P lies on the wall --, index of the nearest triangle (m,)).  No triangles: inf, 0, -1.
    """
    P = np.ascontiguousarray(P, dtype=np.float64)
    m, nt = len(P), len(tri_pts)
    if nt == 0:
        return np.full(m, np.inf), np.zeros((m, 3)), np.full(m, -1, np.int64)
    tri_pts = np.ascontiguousarray(tri_pts, dtype=np.float64)
    tlo = np.ascontiguousarray(tri_pts.min(axis=1))
    thi = np.ascontiguousarray(tri_pts.max(axis=1))
    cen = np.ascontiguousarray(tri_pts.mean(axis=1))
    lo, hi, left, right, start, count, order = _build_bvh(tlo, thi, cen)
    best_d = np.empty(m)
    best_t = np.empty(m, np.int64)
    best_q = np.empty((m, 3))
    _nearest(P, tri_pts, lo, hi, left, right, start, count, order, best_d, best_t, best_q)
    direction = P - best_q
    with np.errstate(invalid="ignore", divide="ignore"):
        direction = direction / best_d[:, None]
    on_wall = best_d <= 1e-14 * max(float(np.ptp(tri_pts.reshape(-1, 3), axis=0).max()), 1e-300)
    direction[on_wall] = tri_normal[best_t[on_wall]]
    return best_d, np.ascontiguousarray(direction), best_t


def spalding_u_plus_to_y_plus(up):
    """Spalding's (1961) law of the wall y+(u+) (kappa 0.41, B 5.2)."""
    ku = KAPPA * up
    return up + math.exp(-KAPPA * B_LOG) * (np.exp(ku) - 1.0 - ku - ku**2 / 2.0 - ku**3 / 6.0)


def friction_velocity(u_t, y, nu):
    """u_tau from the wall-parallel speed u_t at wall distance y (arrays), by Spalding's law, bisection on
    log(u_tau).  u_t = 0 gives u_tau = 0."""
    u_t, y, nu = np.broadcast_arrays(np.asarray(u_t, float), np.asarray(y, float), np.asarray(nu, float))
    out = np.zeros(u_t.shape)
    ok = (u_t > 0) & (y > 0)
    if not ok.any():
        return out
    ut, yy, nn = u_t[ok], y[ok], nu[ok]
    # brackets: y+ >= u+ in Spalding's law, so u_tau >= sqrt(nu u_t / y) (the viscous-sublayer value, f <= 0
    # there); at twice max(u_t, that value) f > 0
    visc = np.sqrt(nn * ut / yy)
    lo = np.log(visc)
    hi = np.log(2.0 * np.maximum(ut, visc))
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        utau = np.exp(mid)
        f = yy * utau / nn - spalding_u_plus_to_y_plus(ut / utau)  # increasing in u_tau
        neg = f < 0
        lo = np.where(neg, mid, lo)
        hi = np.where(neg, hi, mid)
    out[ok] = np.exp(0.5 * (lo + hi))
    return out


def wall_friction_velocity(flow, wall_faces):
    """u_tau of each wall face (boundary face ids), from the flow at the centre of its owner cell."""
    tm = flow.mesh
    if len(wall_faces) == 0:
        return np.zeros(0)
    cell = tm.face_cell[wall_faces]
    xc = tm.cell_centre[cell]
    n = tm.face_normal[wall_faces]
    y = np.einsum("ij,ij->i", xc - tm.face_centre[wall_faces], n)
    uc = flow.velocity_at(xc)
    ut = np.linalg.norm(uc - np.einsum("ij,ij->i", uc, n)[:, None] * n, axis=1)
    nu = _kinematic_viscosity(flow, xc)
    return friction_velocity(np.nan_to_num(ut), np.abs(y), nu)


def _kinematic_viscosity(flow, X):
    """nu = mu / rho at points X (constants or the flow's property arrays)."""
    def prop(val):
        if isinstance(val, float):
            return np.full(len(X), val)
        tet = flow.locate(X)
        tm = flow.mesh
        if flow.interp_mode == 1:
            return flow.props[tm.tet_cell[np.maximum(tet, 0)], val]
        from ..locate import bary

        out = np.empty(len(X))
        lam = np.empty(4)
        for i, (x, t) in enumerate(zip(X, tet, strict=True)):
            bary(flow.F, max(int(t), 0), x[0], x[1], x[2], lam)
            out[i] = lam @ flow.props[tm.tets[max(int(t), 0)], val]
        return out

    return prop(flow.viscosity) / prop(flow.density)
