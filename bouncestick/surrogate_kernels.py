"""Compiled evaluation of a :class:`bouncestick.surrogate.DEMSurrogate` (numba, one thread).

A table is a tensor-product grid; each axis is interpolated either linearly (order 1) or by a C1 piecewise
cubic Hermite whose node slopes are those of the parabola through the node and its two neighbours (Bessel
slopes, one-sided at the ends: de Boor 1978, *A Practical Guide to Splines*, ch. IV). Both are linear in
the table values: on a cell, the weight of each of the 4 nodes around it is a cubic in the cell coordinate
t in [0, 1], whose coefficients are precomputed (:func:`axis_arrays`), so an evaluation is a weighted sum
over a 4-node stencil per axis, exact at the nodes.

The surrogate's two grids (docs/physics.md, "DEM surrogate"):

- the *boundary*: g = ln(V_c sin theta) on the base axes (ln d, theta, [spin ratio], [temperatures]);
  V_c is the capture speed (stuck below it, rebound above);
- the *rebound tables* (CoR_n, V_t3 / V, Omega R / V) on the base axes times the threshold coordinate
  xi = sqrt(ln(V / V_c) / ln(V_hi / V_c)) in [0, 1], V_hi = max(V_top, HI_RATIO V_c), which resolves the
  square-root rise of CoR_n just above V_c and never spans the stick/bounce boundary.
"""

from __future__ import annotations

import math

import numpy as np

from bouncestick.jit import njit

#: the rebound tables of a node whose capture speed is at or above the trained top speed V_top span
#: [V_c, HI_RATIO V_c]
HI_RATIO = 1.25

# Hermite basis on a cell as polynomials in t (coefficients of 1, t, t^2, t^3)
_H00 = np.array([1.0, 0.0, -3.0, 2.0])
_H01 = np.array([0.0, 0.0, 3.0, -2.0])
_H10 = np.array([0.0, 1.0, -2.0, 1.0])
_H11 = np.array([0.0, 0.0, -1.0, 1.0])


def _slope(nodes: np.ndarray, j: int) -> tuple[int, np.ndarray]:
    """(first node a, weights of nodes a..a+2) of the slope at node j: the derivative at x_j of the
    parabola through 3 nodes (centred; one-sided at the ends)."""
    n = len(nodes)
    a = 0 if j == 0 else (n - 3 if j == n - 1 else j - 1)
    xa, xb, xc, xj = nodes[a], nodes[a + 1], nodes[a + 2], nodes[j]
    return a, np.array([((xj - xb) + (xj - xc)) / ((xa - xb) * (xa - xc)),
                        ((xj - xa) + (xj - xc)) / ((xb - xa) * (xb - xc)),
                        ((xj - xa) + (xj - xb)) / ((xc - xa) * (xc - xb))])


def cell_coefficients(nodes, order: int) -> tuple[np.ndarray, np.ndarray]:
    """Per cell i of one axis: the first stencil node f_i (the stencil is f_i .. f_i + 3, nodes past the
    end carry zero weight) and coef (4 nodes, 4 powers of t) of the node weights on the cell."""
    x = np.asarray(nodes, float)
    n = len(x)
    cells = max(n - 1, 1)
    first = np.zeros(cells, np.int64)
    coef = np.zeros((cells, 4, 4))
    if n == 1:
        coef[0, 0, 0] = 1.0
        return first, coef
    for i in range(n - 1):
        if order == 1 or n == 2:
            first[i] = i
            coef[i, 0] = (1.0, -1.0, 0.0, 0.0)
            coef[i, 1] = (0.0, 1.0, 0.0, 0.0)
            continue
        f = max(0, min(i - 1, n - 4))
        first[i] = f
        h = x[i + 1] - x[i]
        coef[i, i - f] += _H00
        coef[i, i + 1 - f] += _H01
        for j, basis in ((i, _H10), (i + 1, _H11)):
            a, w = _slope(x, j)
            for q in range(3):
                coef[i, a + q - f] += h * w[q] * basis
    return first, coef


def axis_arrays(axes, orders):
    """The flat arrays the kernels take for a list of axes: grid (nodes, concatenated), starts, lens,
    inv_h (1 / spacing of a uniform axis, else 0), cell starts, stencil firsts, coefficients (cells, 4, 4)."""
    lens = np.array([len(x) for x in axes], np.int64)
    starts = np.concatenate([[0], np.cumsum(lens)[:-1]]).astype(np.int64)
    grid = np.concatenate([np.asarray(x, float) for x in axes])
    inv_h = np.zeros(len(axes))
    for j, x in enumerate(axes):
        dx = np.diff(x)
        if len(x) > 1 and np.allclose(dx, dx[0], rtol=1e-12, atol=0.0):
            inv_h[j] = (len(x) - 1) / (x[-1] - x[0])
    cc = [cell_coefficients(x, o) for x, o in zip(axes, orders, strict=True)]
    ncells = np.array([len(f) for f, _ in cc], np.int64)
    cstarts = np.concatenate([[0], np.cumsum(ncells)[:-1]]).astype(np.int64)
    firsts = np.concatenate([f for f, _ in cc])
    coef = np.concatenate([c for _, c in cc])
    return grid, starts, lens, inv_h, cstarts, firsts, coef


def padded_tables(tables: np.ndarray) -> np.ndarray:
    """The kernels' rebound tables: (3, base nodes..., n_xi) as one flat array, node-major (xi, then the 3
    quantities, vary fastest), followed by 3 xi rows of zeros that a stencil past the last node reads."""
    rows = np.asarray(tables, float).reshape(3, -1).T
    return np.concatenate([rows.ravel(), np.zeros(9)])


@njit(cache=True, inline="always")
def axis_weights(x, grid, start, n, inv_h, cstart, firsts, coef, w, r):
    """Stencil of one axis at x (clamped to the axis): fills w[r, :4], returns the first node. (A row index,
    not a row view w[r]: each view is a reference-count increment and decrement, atomic, which took a fifth
    of an evaluation.)"""
    if n == 1:
        w[r, 0] = 1.0
        w[r, 1] = 0.0
        w[r, 2] = 0.0
        w[r, 3] = 0.0
        return 0
    lo = grid[start]
    if inv_h > 0.0:  # uniform axis: the cell directly
        i = int(max(x - lo, 0.0) * inv_h)
        if i > n - 2:
            i = n - 2
    else:  # binary search for grid[i] <= x <= grid[i+1]
        i, b = 0, n - 1
        while b - i > 1:
            m = (i + b) // 2
            if grid[start + m] <= x:
                i = m
            else:
                b = m
    x0 = grid[start + i]
    t = (x - x0) / (grid[start + i + 1] - x0)
    t = min(max(t, 0.0), 1.0)
    c = cstart + i
    for q in range(4):
        w[r, q] = coef[c, q, 0] + t * (coef[c, q, 1] + t * (coef[c, q, 2] + t * coef[c, q, 3]))
    return firsts[c]


@njit(cache=True, inline="always")
def _node(first, q, n):
    """Index of stencil node q (clamped: nodes past the end have zero weight)."""
    j = first + q
    return j if j < n else n - 1


@njit(cache=True)
def stencil_widths(lens, cstarts, coef):
    """Nodes per axis that can carry weight: 1 + the last stencil node with a nonzero coefficient on any cell
    of the axis (1 for a single-node axis, 2 for a linear one, 3 for a cubic axis of 3 nodes, else 4). The
    stencil skips the others: a spin or temperature axis of 1 or 2 nodes costs 1x or 2x, not 4x."""
    nb = lens.shape[0]
    widths = np.ones(nb, np.int64)
    for j in range(nb):
        for i in range(max(lens[j] - 1, 1)):
            for q in range(4):
                for k in range(4):
                    if coef[cstarts[j] + i, q, k] != 0.0 and q + 1 > widths[j]:
                        widths[j] = q + 1
    return widths


@njit(cache=True, inline="always")
def _clamp(x, lo, hi):
    return lo if x < lo else (hi if x > hi else x)


@njit(cache=True)
def evaluate(d, v, a, s, temps, spin_axis, bounds, grid, starts, lens, inv_h, cstarts, firsts, coef, boundary,
             xi_axis, tables, out, flags):
    """Evaluate the surrogate for n impacts (one thread).

    d, v, a (deg), s (rad/s), temps (n, k): the impacts. bounds (3 + spin_axis + k, 4): for d, V, angle,
    [spin ratio], temperatures, the accepted range (the trained one widened by rounding) and the trained
    range (min, max, min, max); an input outside the first is clamped into the second and flagged in
    flags[i]: bits 0-3 d, V, angle, spin ratio (without a spin axis: a nonzero spin, then taken as 0),
    bit 4 + j temperature j. grid ... coef: the base axes (:func:`axis_arrays`); boundary: g per base node
    (C order); xi_axis: :func:`axis_arrays` of xi alone; tables: the rebound tables as
    :func:`padded_tables` gives them. out (n, 7): stuck, CoR_n, CoR_t, omega, V_n3, V_t3, ln V_c.
    """
    nb = lens.shape[0]
    strides = np.ones(nb, np.int64)
    for j in range(nb - 2, -1, -1):
        strides[j] = strides[j + 1] * lens[j + 1]
    xgrid, _, xlens, xinv_h, _, xfirsts, xcoef = xi_axis
    widths = stencil_widths(lens, cstarts, coef)
    evaluate_into(d, v, a, s, temps, spin_axis, bounds, grid, starts, lens, inv_h, cstarts, firsts, coef, boundary,
                  xgrid, xlens, xinv_h, xfirsts, xcoef, tables, out, flags, strides, widths,
                  np.zeros(4**nb, np.int64), np.zeros(4**nb), np.zeros((nb, 4)), np.zeros((1, 4)), np.zeros(nb),
                  np.zeros(4 ** (nb - 2), np.int64), np.zeros(4 ** (nb - 2)))


@njit(cache=True, _nrt=False, fastmath={"contract"})
def evaluate_into(d, v, a, s, temps, spin_axis, bounds, grid, starts, lens, inv_h, cstarts, firsts, coef, boundary,
                  xgrid, xlens, xinv_h, xfirsts, xcoef, tables, out, flags, strides, widths, idx, wt, W, wxi, point,
                  xo, xw):
    """:func:`evaluate` in preallocated work arrays. Compiled without reference counting (_nrt=False: nothing
    here allocates): the inlined stencil helpers' array arguments cost an atomic increment and decrement each,
    a fifth of an evaluation. fastmath "contract" only: a * b + c may become one fused multiply-add (rounded
    once, so no less accurate); without it LLVM emits no FMA at all. With the 12-accumulator table sum below,
    measured in one process against the loop before it (3 accumulators, no FMA): 0.7-0.8x the time, with and
    without a spin axis. Reassociation ("reassoc") was slower (1.15-1.3x) and float32 tables too (1.1x)."""
    n = d.shape[0]
    nb = lens.shape[0]
    nt = temps.shape[1]
    nxi = xlens[0]
    ln_top = math.log(bounds[1, 3])
    ln_hi_ratio = math.log(HI_RATIO)
    for i in range(n):
        flag = 0
        di, vi, ai = d[i], v[i], a[i]
        if di < bounds[0, 0] or di > bounds[0, 1]:
            flag |= 1
        if vi < bounds[1, 0] or vi > bounds[1, 1]:
            flag |= 2
        if ai < bounds[2, 0] or ai > bounds[2, 1]:
            flag |= 4
        di = _clamp(di, bounds[0, 2], bounds[0, 3])
        vi = _clamp(vi, bounds[1, 2], bounds[1, 3])
        ai = _clamp(ai, bounds[2, 2], bounds[2, 3])
        point[0] = math.log(di)
        point[1] = ai
        sr = s[i] * 0.5 * d[i] / v[i]
        if spin_axis:
            if sr < bounds[3, 0] or sr > bounds[3, 1]:
                flag |= 1 << 3
            point[2] = _clamp(sr, bounds[3, 2], bounds[3, 3])
        elif sr != 0.0:
            flag |= 1 << 3
        for j in range(nt):
            b = 3 + spin_axis + j
            t = temps[i, j]
            if t < bounds[b, 0] or t > bounds[b, 1]:
                flag |= 1 << (4 + j)
            point[2 + spin_axis + j] = _clamp(t, bounds[b, 2], bounds[b, 3])
        flags[i] = flag
        # the 4 x 4 stencil in (ln d, angle), times the extra axes' nodes where there are any
        f0 = axis_weights(point[0], grid, 0, lens[0], inv_h[0], cstarts[0], firsts, coef, W, 0)
        f1 = axis_weights(point[1], grid, starts[1], lens[1], inv_h[1], cstarts[1], firsts, coef, W, 1)
        if nb == 2:  # the common case (spin-free, temperature-free): the 4 x 4 stencil directly
            m = 0
            for p in range(4):
                row = _node(f0, p, lens[0]) * strides[0]
                for q in range(4):
                    idx[m] = row + _node(f1, q, lens[1])
                    wt[m] = W[0, p] * W[1, q]
                    m += 1
        elif nb == 3:  # one more axis (spin or a temperature): its stencil of widths[2] nodes directly. Three
            # branches, not one loop over the extra axes' combinations: in one process, one loop took 1.21x the
            # time without extra axes, 1.04x with one and 1.16x with two
            f2 = axis_weights(point[2], grid, starts[2], lens[2], inv_h[2], cstarts[2], firsts, coef, W, 2)
            width2 = widths[2]
            m = 0
            for p in range(4):
                row = _node(f0, p, lens[0]) * strides[0]
                for q in range(4):
                    row1 = row + _node(f1, q, lens[1]) * strides[1]
                    wpq = W[0, p] * W[1, q]
                    for u in range(width2):
                        idx[m] = row1 + _node(f2, u, lens[2])
                        wt[m] = wpq * W[2, u]
                        m += 1
        else:  # two or three extra axes (spin ratio, temperatures; linear): 4 x 4 x their combinations
            mc = 1  # the extra axes' combinations: offsets xo[:mc] and weights xw[:mc]
            xo[0] = 0
            xw[0] = 1.0
            for j in range(2, nb):
                fj = axis_weights(point[j], grid, starts[j], lens[j], inv_h[j], cstarts[j], firsts, coef, W, j)
                wj = widths[j]
                for e in range(mc - 1, -1, -1):  # expand, last entries first: none is overwritten before read
                    o0, w0 = xo[e], xw[e]
                    for c in range(wj - 1, -1, -1):
                        xo[e * wj + c] = o0 + _node(fj, c, lens[j]) * strides[j]
                        xw[e * wj + c] = w0 * W[j, c]
                mc *= wj
            m = 0
            for p in range(4):
                row = _node(f0, p, lens[0]) * strides[0]
                for q in range(4):
                    row1 = row + _node(f1, q, lens[1]) * strides[1]
                    wpq = W[0, p] * W[1, q]
                    for c in range(mc):
                        idx[m] = row1 + xo[c]
                        wt[m] = wpq * xw[c]
                        m += 1
        g = 0.0
        for e in range(m):
            g += wt[e] * boundary[idx[e]]
        th_c = math.radians(ai)
        sin_c = math.sin(th_c)
        ln_vc = g - math.log(sin_c)
        out[i, 6] = ln_vc
        lnv = math.log(vi)
        if lnv < ln_vc:
            out[i, 0] = 1.0
            for q in range(1, 6):
                out[i, q] = 0.0
            continue
        span = max(ln_top - ln_vc, ln_hi_ratio)
        xi = math.sqrt(min((lnv - ln_vc) / span, 1.0))
        fx = axis_weights(xi, xgrid, 0, nxi, xinv_h[0], 0, xfirsts, xcoef, wxi, 0)
        # the 4 xi nodes x 3 quantities of a base node are 12 contiguous values (tables is padded by 3 xi rows,
        # so a stencil past the last node reads zeros, with zero weight): sum them over the base stencil in 12
        # independent accumulators (no chain of dependent adds through one sum), then weight by xi once
        off = 3 * fx
        t0 = t1 = t2 = t3 = t4 = t5 = t6 = t7 = t8 = t9 = t10 = t11 = 0.0
        for e in range(m):
            w = wt[e]
            tb = tables[3 * nxi * idx[e] + off:]  # a view: constant indices into it need no wraparound test
            t0 += w * tb[0]
            t1 += w * tb[1]
            t2 += w * tb[2]
            t3 += w * tb[3]
            t4 += w * tb[4]
            t5 += w * tb[5]
            t6 += w * tb[6]
            t7 += w * tb[7]
            t8 += w * tb[8]
            t9 += w * tb[9]
            t10 += w * tb[10]
            t11 += w * tb[11]
        x0, x1, x2, x3 = wxi[0, 0], wxi[0, 1], wxi[0, 2], wxi[0, 3]
        cn = x0 * t0 + x1 * t3 + x2 * t6 + x3 * t9
        vt = x0 * t1 + x1 * t4 + x2 * t7 + x3 * t10
        om = x0 * t2 + x1 * t5 + x2 * t8 + x3 * t11
        cn = max(cn, 0.0)
        # the impact as given (d, V, angle, not clamped) scales the tabulated ratios
        if a[i] == ai:  # not clamped: the same angle (one sine and one conversion fewer)
            th, sin_th = th_c, sin_c
        else:
            th = math.radians(a[i])
            sin_th = math.sin(th)
        vt0 = v[i] * math.cos(th) if a[i] < 90.0 else 0.0
        out[i, 0] = 0.0
        out[i, 1] = cn
        out[i, 2] = vt * v[i] / vt0 if vt0 > 1e-12 * v[i] else 0.0
        out[i, 3] = om * v[i] / (0.5 * d[i])
        out[i, 4] = cn * v[i] * sin_th
        out[i, 5] = vt * v[i]
