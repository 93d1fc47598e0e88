"""Benchmark of the DEM plugin on the paper's NH4 case (4.90 um NH4 on molybdenum, 10 m/s, normal).

    python benchmarks/bench_dem.py [--repeat 200] [--batch 2000] [--rounds 30]

Prints, for the adaptive integrator (default) and the paper's Verlet scheme at f_dt = 1e-4, the time per
impact on one core (the compiled batch kernel on one thread, short batches alternating between the two, the
best of --rounds each), their ratio, for the paper's normal impact and for
the same impact at 30 deg (friction and rolling at work), the single-call time, the batch throughput on all
cores, and the cost of each physics family (time with it switched off over time with all on), all measured in
this one run so that the ratios are meaningful on a noisy machine. The paper reports ~4 s per impact for
~25,000 steps; issue 11's target: <= 20 us per impact and >= 75x Verlet at f_dt = 1e-4.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from bouncestick import (
    ImpactModel,
    jit,  # the run's kernels: numba's or the ahead-of-time module's
)
from bouncestick.solver import N_OUT, resolve_batch

CASE = dict(diameter=4.9e-6, speed=10.0, angle=90.0)


def time_single(model: ImpactModel, repeat: int) -> float:
    model.impact(**CASE)  # compile / load cache
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        model.impact(**CASE)
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples)


def time_batch(model: ImpactModel, n: int, threads: int, angle: float = CASE["angle"]) -> float:
    jit.set_num_threads(threads)
    d = np.full(n, CASE["diameter"])
    v = np.full(n, CASE["speed"])
    a = np.full(n, angle)
    model.impact_batch(d[:4], v[:4], a[:4])
    t0 = time.perf_counter()
    model.impact_batch(d, v, a)
    return time.perf_counter() - t0


def time_kernel(model: ImpactModel, n: int, angle: float) -> float:
    """Seconds of one call of the compiled batch kernel (bouncestick.solver.resolve_batch) on n impacts, one
    thread: the DEM's own cost, without impact_batch's fixed ~0.3 ms of Python checks per call."""
    jit.set_num_threads(1)
    d = np.full(n, 0.5 * CASE["diameter"])
    v = np.full(n, CASE["speed"])
    a = np.full(n, np.radians(angle))
    s = np.zeros(n)
    out = np.zeros((n, N_OUT))
    pair, flags = model.pair_vector(), model.flag_vector()
    resolve_batch(d[:2], v[:2], a[:2], s[:2], pair, flags, out[:2])
    t0 = time.perf_counter()
    resolve_batch(d, v, a, s, pair, flags, out)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=200)
    ap.add_argument("--batch", type=int, default=2000, help="impacts per batch for the throughput lines")
    ap.add_argument("--rounds", type=int, default=30, help="alternating rounds of short batches (~5 ms each side) "
                    "for the per-impact figures; the best of each side is reported (on a shared host a core's "
                    "speed drifts by up to 1.5x within seconds: short batches and many rounds find its unloaded "
                    "speed, for both integrators alike)")
    args = ap.parse_args()
    model = ImpactModel.from_names("NH4", "molybdenum")
    verlet = model.with_(integrator="verlet", fdt=1e-4)
    cores = jit.max_threads()
    ra, rv = model.impact(**CASE), verlet.impact(**CASE)
    print(f"NH4 4.90 um on molybdenum, 10 m/s, normal; machine: {os.cpu_count()} CPUs, numba threads = {cores}")
    print(f"  adaptive, tolerance {model.tolerance:g}: {ra.steps} steps, CoR_n = {ra.cor_n:.6f}")
    print(f"  verlet, f_dt = {verlet.fdt:g}: {rv.steps} steps, CoR_n = {rv.cor_n:.6f}")
    n_a, n_v = 200, 2  # ~5 ms of work each: Verlet at 1e-4 takes ~3 ms per impact, the adaptive ~20-40 us
    for angle in (CASE["angle"], 30.0):
        ta, tv = [], []
        for _ in range(args.rounds):  # alternate, best of the rounds each
            ta.append(time_kernel(model, n_a, angle) / n_a)
            tv.append(time_kernel(verlet, n_v, angle) / n_v)
        print(f"one core, kernel, {angle:g} deg: adaptive {min(ta) * 1e6:.2f} us/impact, verlet {min(tv) * 1e6:.1f} "
              f"us/impact: ratio {min(tv) / min(ta):.0f}x (goal >= 75x, <= 20 us)")
    r = ra
    t1 = time_single(model, args.repeat)
    print(f"single impact, one core (median of {args.repeat}): {t1 * 1e3:.3f} ms "
          f"({t1 / r.steps * 1e9:.1f} ns/step; paper: ~4 s)")
    tb1 = time_batch(model, args.batch, 1)
    tbn = time_batch(model, args.batch, cores)
    print(f"batch of {args.batch}, 1 thread:  {args.batch / tb1:,.0f} impacts/s ({tb1 / args.batch * 1e3:.3f} ms each)")
    print(f"batch of {args.batch}, {cores} threads: {args.batch / tbn:,.0f} impacts/s "
          f"(speed-up {tb1 / tbn:.2f} x over 1 thread)")
    jit.set_num_threads(cores)
    print("cost of each family (time without it / time with all on, single impacts):")
    for fam in sorted(model.families):
        t = time_single(model.with_(families=model.families - {fam}), max(args.repeat // 4, 10))
        print(f"  without {fam:<16} {t / t1:5.2f}")


if __name__ == "__main__":
    main()
