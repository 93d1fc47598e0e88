"""What bounds the push: a model of one tracking step, advanced for one particle at a time or for two and four
particles in lock step, with the step's two libm calls (Schiller-Naumann's Re^0.687 and expm1) or with cheap
stand-ins for them; and the throughput of the elementary functions alone.

    python benchmarks/bench_push_bound.py               # rows of 2 000 tets (in L2) and 200 000 (in DRAM)
    python benchmarks/bench_push_bound.py --rounds 7

The model step is the push's arithmetic without its branches (tracking/push.py ``_advance``, scheme
``analytic``): barycentric coordinates from the tet's frame, the interpolated velocity, slip, Re, the
Schiller-Naumann relaxation time, the Courant step, the exponential update of v and x, the new barycentric
coordinates and a move to the neighbour the row names when one is negative (a random tet here, so that on the
large table every move is a cache miss whose address comes from the row before, as in a walk).  The rows are
256-byte records with the vertex velocities inside, the push's layout when this study was made (2026-12-17; the
push's rows are 128 bytes since, the velocities read from the point table: tracking/locate.py).  What the study
decides (whether a particle's chain of operations or the instruction stream bounds a step) does not depend on
the row's width.

If a particle's chain of dependent operations bounded the step, two or four particles advanced in one loop
body would overlap their chains and take less time per step; if the instructions themselves (their count and
the libm calls) bound it, they take the same time.  Every variant computes the same trajectories (checked).
"""

from __future__ import annotations

import argparse
import math
import time

import numba
import numpy as np

MU, RHO, D, RHO_P, COURANT = 1.8e-5, 1.2, 10e-6, 2500.0, 0.3


def make_step(libm: bool):
    if libm:
        @numba.njit(inline="always")
        def factor(re):
            return 1.0 + 0.15 * re**0.687

        @numba.njit(inline="always")
        def phi(r):
            return -math.expm1(-r)
    else:  # the same data dependence, a few flops: what the step costs without the two calls
        @numba.njit(inline="always")
        def factor(re):
            return 1.0 + 0.15 * re / (1.0 + 0.001 * re)

        @numba.njit(inline="always")
        def phi(r):
            return r / (1.0 + r)

    @numba.njit(inline="always")
    def step(x0, x1, x2, v0, v1, v2, F, k):
        d0, d1, d2 = x0 - F[k, 0], x1 - F[k, 1], x2 - F[k, 2]
        l1 = F[k, 3] * d0 + F[k, 4] * d1 + F[k, 5] * d2
        l2 = F[k, 6] * d0 + F[k, 7] * d1 + F[k, 8] * d2
        l3 = F[k, 9] * d0 + F[k, 10] * d1 + F[k, 11] * d2
        l0 = 1.0 - l1 - l2 - l3
        u0 = l0 * F[k, 12] + l1 * F[k, 15] + l2 * F[k, 18] + l3 * F[k, 21]
        u1 = l0 * F[k, 13] + l1 * F[k, 16] + l2 * F[k, 19] + l3 * F[k, 22]
        u2 = l0 * F[k, 14] + l1 * F[k, 17] + l2 * F[k, 20] + l3 * F[k, 23]
        s0, s1, s2 = u0 - v0, u1 - v1, u2 - v2
        re = RHO * math.sqrt(s0 * s0 + s1 * s1 + s2 * s2) * D / MU
        tau = RHO_P * D * D / (18.0 * MU) / factor(re)
        spd = math.sqrt(max(v0 * v0 + v1 * v1 + v2 * v2, u0 * u0 + u1 * u1 + u2 * u2))
        dt = COURANT * F[k, 28] / spd
        e = phi(dt / tau)
        nv0, nv1, nv2 = u0 + (v0 - u0) * (1.0 - e), u1 + (v1 - u1) * (1.0 - e), u2 + (v2 - u2) * (1.0 - e)
        nx0 = x0 + u0 * dt + (v0 - u0) * tau * e
        nx1 = x1 + u1 * dt + (v1 - u1) * tau * e
        nx2 = x2 + u2 * dt + (v2 - u2) * tau * e
        d0, d1, d2 = nx0 - F[k, 0], nx1 - F[k, 1], nx2 - F[k, 2]
        m1 = F[k, 3] * d0 + F[k, 4] * d1 + F[k, 5] * d2
        m2 = F[k, 6] * d0 + F[k, 7] * d1 + F[k, 8] * d2
        m3 = F[k, 9] * d0 + F[k, 10] * d1 + F[k, 11] * d2
        nk = np.int64(F[k, 24]) if min(min(1.0 - m1 - m2 - m3, m1), min(m2, m3)) < 0.0 else k
        # the synthetic field has no geometry to stay in: step back by v dt (the same work every step)
        return nx0 - nv0 * dt, nx1 - nv1 * dt, nx2 - nv2 * dt, nv0, nv1, nv2, nk

    @numba.njit
    def one(F, X, V, K, nsteps):
        for p in range(X.shape[0]):
            x0, x1, x2, v0, v1, v2, k = X[p, 0], X[p, 1], X[p, 2], V[p, 0], V[p, 1], V[p, 2], K[p]
            for _ in range(nsteps):
                x0, x1, x2, v0, v1, v2, k = step(x0, x1, x2, v0, v1, v2, F, k)
            X[p, 0], X[p, 1], X[p, 2], V[p, 0], V[p, 1], V[p, 2], K[p] = x0, x1, x2, v0, v1, v2, k

    @numba.njit
    def two(F, X, V, K, nsteps):
        for p in range(0, X.shape[0], 2):
            q = p + 1
            a0, a1, a2, av0, av1, av2, ka = X[p, 0], X[p, 1], X[p, 2], V[p, 0], V[p, 1], V[p, 2], K[p]
            b0, b1, b2, bv0, bv1, bv2, kb = X[q, 0], X[q, 1], X[q, 2], V[q, 0], V[q, 1], V[q, 2], K[q]
            for _ in range(nsteps):
                a0, a1, a2, av0, av1, av2, ka = step(a0, a1, a2, av0, av1, av2, F, ka)
                b0, b1, b2, bv0, bv1, bv2, kb = step(b0, b1, b2, bv0, bv1, bv2, F, kb)
            X[p, 0], X[p, 1], X[p, 2], V[p, 0], V[p, 1], V[p, 2], K[p] = a0, a1, a2, av0, av1, av2, ka
            X[q, 0], X[q, 1], X[q, 2], V[q, 0], V[q, 1], V[q, 2], K[q] = b0, b1, b2, bv0, bv1, bv2, kb

    @numba.njit
    def four(F, X, V, K, nsteps):
        S = np.empty((4, 6))
        kk = np.empty(4, np.int64)
        for p in range(0, X.shape[0], 4):
            for j in range(4):
                for c in range(3):
                    S[j, c], S[j, 3 + c] = X[p + j, c], V[p + j, c]
                kk[j] = K[p + j]
            for _ in range(nsteps):
                for j in range(4):
                    S[j, 0], S[j, 1], S[j, 2], S[j, 3], S[j, 4], S[j, 5], kk[j] = step(
                        S[j, 0], S[j, 1], S[j, 2], S[j, 3], S[j, 4], S[j, 5], F, kk[j])
            for j in range(4):
                for c in range(3):
                    X[p + j, c], V[p + j, c] = S[j, c], S[j, 3 + c]
                K[p + j] = kk[j]

    return {"1 particle": one, "2 in lock step": two, "4 in lock step": four}


def records(nt, rng):
    """Synthetic 256-byte rows: frames of O(1/h) for h = 1 mm, vertex velocities ~10 m/s, a random neighbour."""
    F = np.zeros((nt, 32))
    F[:, 0:3] = rng.random((nt, 3)) * 1e-3
    F[:, 3:12] = rng.normal(size=(nt, 9)) * 1e3
    F[:, 12:24] = 10.0 + rng.random((nt, 12))
    F[:, 24] = rng.integers(0, nt, nt)
    F[:, 28] = 1e-3
    return F


def _throughput(op):
    """A kernel summing op over independent arguments: the throughput of op, calls overlapping."""
    @numba.njit
    def run(a, n):
        s = 0.0
        for i in range(n):
            s += op(a[i & 1023])
        return s
    return run


OPS = {"x**0.687 (pow)": numba.njit(lambda x: x**0.687), "expm1": numba.njit(lambda x: math.expm1(-x)),
       "exp": numba.njit(lambda x: math.exp(-x)), "log": numba.njit(lambda x: math.log(x))}


@numba.njit
def _sqrt_chain(n):
    x = 1.3
    for _ in range(n):
        x = 1.0 + math.sqrt(x)
    return x


@numba.njit
def _div_chain(n):
    x = 1.3
    for _ in range(n):
        x = 1.0 + 1.0 / x
    return x


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--particles", type=int, default=4000)
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--tets", default="2000,200000", help="sizes of the record table, comma-separated")
    args = ap.parse_args()
    numba.set_num_threads(1)
    rng = np.random.default_rng(0)
    a = rng.random(1024) * 10 + 0.1
    n = 10_000_000
    print("elementary operations, ns each (one thread; throughput of independent calls, or latency of a chain)")
    kernels = [(name, _throughput(op), (a,)) for name, op in OPS.items()]
    for name, f, fargs in kernels + [("sqrt, chained", _sqrt_chain, ()), ("division, chained", _div_chain, ())]:
        f(*fargs, 10)
        best = min(_timed(f, *fargs, n) for _ in range(3)) / n * 1e9
        print(f"  {name:<20s} {best:6.1f}")
    variants = {"libm calls": make_step(True), "stand-ins": make_step(False)}
    for nt in (int(float(s)) for s in args.tets.split(",")):
        F = records(nt, rng)
        n_p = args.particles - args.particles % 4
        X0 = F[rng.integers(0, nt, n_p), 0:3].copy()
        V0 = np.full((n_p, 3), 10.0)
        K0 = rng.integers(0, nt, n_p)
        times = {(v, k): [] for v in variants for k in variants[v]}
        for fs in variants.values():
            for f in fs.values():
                f(F, X0.copy(), V0.copy(), K0.copy(), 2)  # compile
        for _ in range(args.rounds):  # interleaved: a change of load hits every variant
            for v, fs in variants.items():
                ref = None
                for k, f in fs.items():
                    X, V, K = X0.copy(), V0.copy(), K0.copy()
                    t = _timed(f, F, X, V, K, args.steps)
                    times[v, k].append(t / (n_p * args.steps) * 1e9)
                    if ref is None:
                        ref = (X, K)
                    elif not (np.array_equal(X, ref[0]) and np.array_equal(K, ref[1])):
                        raise SystemExit(f"{v} / {k}: trajectories differ from one particle at a time")
        print(f"\nmodel step, {nt} tets ({nt * 256 / 2**20:.1f} MB of rows), {n_p} particles x {args.steps} steps, "
              f"ns per step on one thread (median of {args.rounds}, range)")
        for v, fs in variants.items():
            base = np.median(times[v, "1 particle"])
            for k in fs:
                t = times[v, k]
                print(f"  {v:<11s} {k:<15s} {np.median(t):7.1f}  ({min(t):.1f}-{max(t):.1f})  "
                      f"{base / np.median(t):.2f}x one particle")


def _timed(f, *args):
    t = time.perf_counter()
    f(*args)
    return time.perf_counter() - t


if __name__ == "__main__":
    main()
