"""Speed-accuracy benchmark of the DEM: error against a converged reference vs run time per impact.

Two cases: NH4 4.90 um on molybdenum (paper Table 1; speeds 2-100 m/s at 30, 60, 90 deg) and 5 mm alumina on
float glass at 3.9 m/s (Table 2; angles 5-85 deg). For each time-step factor f_dt, the error of an impact is

    max(|CoR_n - CoR_n,ref|, |CoR_t - CoR_t,ref|, |Omega - Omega_ref| R / V_0)

(all dimensionless; a stick/bounce disagreement counts as 1), and the case error is the maximum over its
impacts. "Richardson" combines two runs, 2 X(f/2) - X(f), which cancels the first-order error of the
explicit scheme (its separation is detected to within one step) at the cost of both runs,
cost(f) + cost(f/2). "adaptive" is the default integrator at each tolerance (its rows' f_dt column holds the
tolerance). Cost is wall-clock seconds per impact on one thread, in calls of >= 20 ms (the case's impacts
repeated), measured in this run: compare ratios only.

    python benchmarks/bench_accuracy.py [--reduced]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from bouncestick import (
    ImpactModel,
    jit,  # the run's kernels: numba's or the ahead-of-time module's
)

FDTS = (5e-2, 2e-2, 1e-2, 5e-3, 2e-3, 1e-3, 5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5)
FDTS_REDUCED = (2e-2, 1e-2, 1e-3, 1e-4)
#: tolerances of the adaptive integrator (rows with scheme "adaptive"; their "fdt" column holds the tolerance)
TOLERANCES = (1e-2, 1e-3, 1e-4, 1e-5, 3e-6, 1e-6, 1e-7, 1e-8)
TOLERANCES_REDUCED = (1e-3, 1e-5, 3e-6, 1e-7)


def cases():
    """{name: (model, diameter, speeds, angles)} with the impacts of each case as flat arrays."""
    nh4 = ImpactModel.from_names("NH4", "molybdenum", gas_viscosity=1.5e-5, gap=1e-9)
    v, a = np.meshgrid([2.0, 5.0, 10.0, 30.0, 100.0], [30.0, 60.0, 90.0])
    glass = ImpactModel.from_names("alumina", "float_glass", without=("squeeze_film",))
    ga = np.array([5.0, 15.0, 30.0, 45.0, 60.0, 75.0, 85.0])
    return {
        "nh4_molybdenum": (nh4, 4.9e-6, v.ravel(), a.ravel()),
        "alumina_glass": (glass, 5e-3, np.full(ga.shape, 3.9), ga),
    }


def run(model, d, v, a):
    r = model.impact_batch(d, v, a)
    return np.stack([r["cor_n"], r["cor_t"], r["omega"] * 0.5 * d / v, r["stuck"].astype(float)])


def error(x, ref):
    """Case error: max over impacts of the largest dimensionless deviation (1 if stick/bounce differ)."""
    dev = np.max(np.abs(x[:3] - ref[:3]), axis=0)
    dev = np.where((x[3] == 1.0) & (ref[3] == 1.0), 0.0, dev)  # both stuck: the spin at capture is no result
    dev = np.where(x[3] != ref[3], 1.0, dev)
    return float(np.max(dev))


def cost(model, d, v, a, min_time=0.2, repeat=3, call_time=0.02):
    """Seconds per impact on one thread: the best call of those made in ``repeat`` x ``min_time`` seconds,
    with the case's impacts repeated so that one ``impact_batch`` call lasts at least ``call_time``: the call's
    fixed cost (its Python checks and the thread launch, ~0.3-0.5 ms) is then a few per cent of what is
    measured, as in a tracked cloud's large batches. On the bare 7 or 15 impacts of a case it was most of the
    adaptive integrator's measured cost. The best call, not the mean over calls: on a shared host a core's speed
    drifts by up to 1.5x within seconds, and the mean of 0.2 s moved the adaptive figures by 1.5x from run to
    run; the fastest of many short calls is each scheme's unloaded speed, alike for all."""
    model.impact_batch(d, v[:1], a[:1])
    threads = jit.get_num_threads()
    jit.set_num_threads(1)
    try:
        t0 = time.perf_counter()
        model.impact_batch(d, v, a)
        repeats = max(1, math.ceil(call_time / max(time.perf_counter() - t0, 1e-9)))
        v, a = np.tile(v, repeats), np.tile(a, repeats)
        best = math.inf
        t_end = time.perf_counter() + repeat * min_time
        while True:
            t0 = time.perf_counter()
            model.impact_batch(d, v, a)
            t1 = time.perf_counter()
            best = min(best, (t1 - t0) / v.size)
            if t1 >= t_end:
                break
    finally:
        jit.set_num_threads(threads)
    return best


def measure(reduced: bool = False) -> list[dict]:
    """Rows: case, scheme ('verlet', 'richardson' or 'adaptive'), fdt (the tolerance for 'adaptive'), error,
    seconds_per_impact."""
    fdts = FDTS_REDUCED if reduced else FDTS
    ref_fdt = 1e-5 if reduced else 1e-6
    rows = []
    for name, (model, d, v, a) in cases().items():
        ref = run(model.with_(integrator="verlet", fdt=ref_fdt), d, v, a)
        runs, costs = {}, {}
        for f in sorted(set(fdts) | {f / 2 for f in fdts}):
            if f < ref_fdt * 1.5:
                continue
            m = model.with_(integrator="verlet", fdt=f)
            runs[f] = run(m, d, v, a)
            costs[f] = cost(m, d, v, a, min_time=0.03 if reduced else 0.2, repeat=2 if reduced else 3)
        for tol in TOLERANCES_REDUCED if reduced else TOLERANCES:
            m = model.with_(tolerance=tol)
            rows.append(
                {
                    "case": name,
                    "scheme": "adaptive",
                    "fdt": tol,
                    "error": error(run(m, d, v, a), ref),
                    "seconds_per_impact": cost(m, d, v, a, min_time=0.03 if reduced else 0.2,
                                               repeat=2 if reduced else 3),
                }
            )
        for f in fdts:
            rows.append(
                {
                    "case": name,
                    "scheme": "verlet",
                    "fdt": f,
                    "error": error(runs[f], ref),
                    "seconds_per_impact": costs[f],
                }
            )
            if f / 2 in runs:
                x = 2 * runs[f / 2] - runs[f]
                x[3] = runs[f / 2][3]
                rows.append(
                    {
                        "case": name,
                        "scheme": "richardson",
                        "fdt": f,
                        "error": error(x, ref),
                        "seconds_per_impact": costs[f] + costs[f / 2],
                    }
                )
    return rows


def recommend(rows, tolerance=1e-3, scheme="verlet"):
    """Largest f_dt whose error is below ``tolerance`` in every case (and its worst error)."""
    ok = {}
    for r in rows:
        if r["scheme"] == scheme:
            ok.setdefault(r["fdt"], []).append(r["error"])
    good = [f for f, errs in ok.items() if max(errs) < tolerance]
    if not good:
        return math.nan, math.nan
    f = max(good)
    return f, max(ok[f])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--reduced", action="store_true", help="few time steps, reference f_dt = 1e-5")
    args = p.parse_args(argv)
    rows = measure(args.reduced)
    print(f"{'case':16s} {'scheme':10s} {'f_dt':>8s} {'error':>10s} {'ms/impact':>10s}")
    for r in rows:
        print(
            f"{r['case']:16s} {r['scheme']:10s} {r['fdt']:8.0e} {r['error']:10.2e} "
            f"{r['seconds_per_impact'] * 1e3:10.3f}"
        )
    f, e = recommend(rows)
    print(f"largest f_dt with error < 1e-3 in both cases: {f:g} (worst error {e:.2e})")
    t, e = recommend(rows, scheme="adaptive")
    print(f"largest tolerance with error < 1e-3 in both cases: {t:g} (worst error {e:.2e})")


if __name__ == "__main__":
    main()
