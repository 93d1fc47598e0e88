"""DEM surrogate: error against resolution, training time, and impacts/s against the DEM, in one run.

    python benchmarks/bench_surrogate.py [--test 2000] [--pair NH4/molybdenum] [--fdt F] [--quick]

The DEM (default settings unless --fdt) is run on random impacts over the issue's range (1-10 um, 0.5-100
m/s, 5-90 deg, uniform in ln d, ln V, angle); each surrogate resolution (grid points in ln d, the threshold
coordinate xi, angle, spin ratio) is trained on the same DEM (all cores) and compared with it: stick/bounce
disagreement, and |error| percentiles of CoR_n, V_t3 / V and Omega R / V over impacts where both rebound.
The row with spin ratio points > 1 is tested on spinning impacts (|Omega0 R / V| <= 1). Two more rows: a pair
with temperature tables (hot_ard/alumina, particle temperature 1100-1200 K, a third or fourth base axis), on
impacts at random temperatures.

Speed: impacts/s of ``impact_batch`` on one thread for both (numba set to 1 thread for the DEM; the
surrogate's kernel is serial), as CPU time of this process (the machine may be shared): for the surrogate the
best of 20 calls on 2e5 impacts (short calls, so that a slow spell of the host spoils only some of them); the
ratio is the figure to quote.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from bouncestick import (
    ImpactModel,
    jit,  # the run's kernels: numba's or the ahead-of-time module's
)
from bouncestick.surrogate import DEFAULT_RESOLUTION, DEMSurrogate
from bouncestick.surrogate_train import compare, random_impacts

RESOLUTIONS = [(4, 6, 4, 1), (6, 10, 8, 1), DEFAULT_RESOLUTION, (14, 20, 16, 1), (10, 14, 12, 3), (10, 14, 12, 5),
               (10, 14, 12, 9), (10, 14, 12, 17)]
RANGES = dict(diameter=(1e-6, 1e-5), speed=(0.5, 100.0), angle=(5.0, 90.0))


def rate(fn, n: int, repeat: int = 3) -> float:
    """Impacts per CPU second of fn() (best of ``repeat``)."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return n / best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--test", type=int, default=2000, help="random impacts to compare with the DEM")
    ap.add_argument("--pair", default="NH4/molybdenum")
    ap.add_argument("--fdt", type=float, help="DEM time-step factor (default: the model's default)")
    ap.add_argument("--quick", action="store_true", help="only the default resolution")
    args = ap.parse_args()
    particle, wall = args.pair.split("/")
    dem = ImpactModel.from_names(particle, wall)
    if args.fdt:
        dem = dem.with_(fdt=args.fdt)
    dem.impact_batch([5e-6], [10.0], [45.0])
    numerics = f"f_dt = {dem.fdt:g}" if dem.integrator == "verlet" else f"tolerance {dem.tolerance:g}"
    print(f"{args.pair}, DEM {dem.integrator} ({numerics}); {args.test} random impacts over d {RANGES['diameter']} m, "
          f"V {RANGES['speed']} m/s, angle {RANGES['angle']} deg; load average {os.getloadavg()[0]:.1f} on "
          f"{os.cpu_count()} cores")
    sets = {}
    for spin in (False, True):
        ranges = {**RANGES, "spin_ratio": (-1.0, 1.0) if spin else (0.0, 0.0)}
        d, v, a, s, _ = random_impacts(args.test, ranges, seed=99)
        sets[spin] = (d, v, a, s, dem.impact_batch(d, v, a, s))

    d, v, a, s, _ = sets[False]
    k = min(args.test, 300)
    threads = jit.get_num_threads()
    jit.set_num_threads(1)
    dem_rate = rate(lambda: dem.impact_batch(d[:k], v[:k], a[:k]), k, repeat=1)
    jit.set_num_threads(threads)
    nbig = 2 * 10**5
    big = random_impacts(nbig, {**RANGES, "spin_ratio": (0.0, 0.0)}, seed=5)[:3]
    big_spin = random_impacts(nbig, {**RANGES, "spin_ratio": (-1.0, 1.0)}, seed=5)[:4]  # for spinning tables
    print(f"DEM: {dem_rate:,.0f} impacts/s on one thread ({1e6 / dem_rate:.1f} us per impact)")
    print(f"{'grid':>16} {'DEM runs':>9} {'train s':>8} {'impacts/s':>11} {'vs DEM':>8} {'stick≠':>7} "
          f"{'CoR_n p95/p99/max':>20} {'Vt3/V p95':>10} {'ΩR/V p95':>9}")
    for n in [DEFAULT_RESOLUTION] if args.quick else RESOLUTIONS:
        spin = n[3] > 1
        fast = DEMSurrogate.train(dem, n=n, check=0, **RANGES)
        dd, vv, aa, ss, ref = sets[spin]
        c = compare(fast.impact_batch(dd, vv, aa, ss), ref, dd, vv)
        inputs = big_spin if spin else big  # a spinning table timed on spinning impacts
        fast.impact_batch(*(x[:10] for x in inputs))
        r = rate(lambda f=fast, x=inputs: f.impact_batch(*x), nbig, repeat=20)
        print(f"{str(n):>16} {fast.info['dem_evaluations']:>9} {fast.info['train_seconds']:>8.1f} {r:>11,.0f} "
              f"{r / dem_rate:>7,.0f}x {c['disagreement']:>7.2%} {c['cor_n_p95']:>6.4f}/{c['cor_n_p99']:.4f}/"
              f"{c['cor_n_max']:.3f} {c['vt_ratio_p95']:>10.4f} {c['spin_ratio_p95']:>9.4f}")
    if args.quick:
        return
    hot = ImpactModel.from_names("hot_ard", "alumina")
    print(f"hot_ard/alumina (temperature tables), DEM {hot.integrator}, particle temperature 1100-1200 K:")
    rng = np.random.default_rng(7)
    for n in (DEFAULT_RESOLUTION, (10, 14, 12, 9)):
        spin = n[3] > 1
        fast = DEMSurrogate.train(hot, n=n, check=0, temperature=(1100.0, 1200.0), **RANGES)
        dd, vv, aa, ss, _ = random_impacts(args.test, {**RANGES, "spin_ratio": (-1.0, 1.0) if spin else (0.0, 0.0)},
                                           seed=99)
        tt = rng.uniform(1100.0, 1200.0, args.test)
        c = compare(fast.impact_batch(dd, vv, aa, ss, temperature=tt), hot.impact_batch(dd, vv, aa, ss, temperature=tt),
                    dd, vv)
        inputs = big_spin if spin else (*big, 0.0)
        tbig = rng.uniform(1100.0, 1200.0, nbig)
        fast.impact_batch(*(x[:10] if np.ndim(x) else x for x in inputs), temperature=tbig[:10])
        r = rate(lambda f=fast, x=inputs, t=tbig: f.impact_batch(*x, temperature=t), nbig, repeat=20)
        label = f"{n} x T[{len(fast.axes['temperature'])}]"
        print(f"{label:>16} {fast.info['dem_evaluations']:>9} {fast.info['train_seconds']:>8.1f} {r:>11,.0f} "
              f"{'':>8} {c['disagreement']:>7.2%} {c['cor_n_p95']:>6.4f}/{c['cor_n_p99']:.4f}/"
              f"{c['cor_n_max']:.3f} {c['vt_ratio_p95']:>10.4f} {c['spin_ratio_p95']:>9.4f}")


if __name__ == "__main__":
    main()
