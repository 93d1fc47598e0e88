"""Speed-accuracy trade of the DEM: error vs run time per impact, for f_dt, Richardson extrapolation, and the
adaptive integrator (default) against its tolerance.

The measurement is benchmarks/bench_accuracy.py (NH4 on molybdenum and alumina on glass against f_dt = 1e-6);
this study plots it, adds the sticking velocity of the 4.90 um NH4/molybdenum case against f_dt, and states
the recommended default: the largest f_dt whose error stays below 1e-3 in both cases with a 4x margin.

    python cases/paper/speed_accuracy.py        # writes results/speed_accuracy.{csv,png}
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402

np, plt = C.np, C.plt
TOLERANCE = 1e-3  # 0.1 % of a CoR, far below the scatter of rebound experiments
MARGIN = 4.0


def main(reduced: bool = False, outdir=None) -> dict:
    out = C.outdir_path(outdir)
    bench = C.load_bench()
    rows = bench.measure(reduced)
    fdts = sorted({r["fdt"] for r in rows if r["scheme"] != "adaptive"}, reverse=True)
    # sticking velocity of NH4 4.90 um on molybdenum against f_dt
    ref_fdt = 1e-5 if reduced else 1e-6
    base = C.nh4_model("molybdenum")
    vs_ref = C.critical_velocity(base.with_(integrator="verlet", fdt=ref_fdt), 4.9e-6, n_bisect=20)
    vs = {f: C.critical_velocity(base.with_(integrator="verlet", fdt=f), 4.9e-6, n_bisect=20) for f in fdts}
    C.write_csv(
        out / "speed_accuracy.csv",
        ["case", "scheme", "fdt", "error", "seconds_per_impact"],
        [[r[k] for r in rows] for k in ("case", "scheme", "fdt", "error", "seconds_per_impact")],
    )
    C.write_csv(
        out / "speed_accuracy_sticking.csv",
        ["fdt", "v_stick_m_s", "relative_error"],
        [fdts, [vs[f] for f in fdts], [vs[f] / vs_ref - 1 for f in fdts]],
    )
    f_rec, e_rec = bench.recommend(rows, TOLERANCE / MARGIN)
    cost = {(r["case"], r["scheme"], r["fdt"]): r["seconds_per_impact"] for r in rows}
    err = {(r["case"], r["scheme"], r["fdt"]): r["error"] for r in rows}
    cases = sorted({r["case"] for r in rows})
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.3))
    for k, (case, color) in enumerate(zip(cases, ("tab:blue", "tab:orange"), strict=False)):
        for scheme, ls in (("verlet", "o-"), ("richardson", "s--"), ("adaptive", "^:")):
            fs = sorted({r["fdt"] for r in rows if r["scheme"] == scheme and r["case"] == case}, reverse=True)
            ax1.loglog(
                [cost[(case, scheme, f)] * 1e3 for f in fs],
                [max(err[(case, scheme, f)], 1e-9) for f in fs],
                ls,
                color=color,
                ms=4,
                label=f"{case}, {scheme}",
            )
        for f in (1e-2, 1e-3, 1e-4, 1e-5):
            if (case, "verlet", f) in cost:
                ax1.annotate(
                    f"{f:.0e}",
                    (cost[(case, "verlet", f)] * 1e3, err[(case, "verlet", f)]),
                    fontsize=7,
                    textcoords="offset points",
                    xytext=(3, 3),
                )
        for tol in (1e-3, 3e-6, 1e-7):
            if (case, "adaptive", tol) in cost:
                # the two cases' adaptive points sit side by side: one case labelled on the left, one on the right
                left = k % 2 == 1
                ax1.annotate(f"tol {tol:.0e}", (cost[(case, "adaptive", tol)] * 1e3, err[(case, "adaptive", tol)]),
                             fontsize=7, color=color, textcoords="offset points", xytext=(-5 if left else 5, -3),
                             ha="right" if left else "left")
    ax1.axhline(TOLERANCE, color="grey", lw=0.7, ls=":")
    ax1.set(
        xlabel="run time per impact, ms (1 thread)",
        ylabel=f"max error vs f_dt = {ref_fdt:g}",
        title=f"adaptive (default) against Verlet\nVerlet's recommended f_dt = {f_rec:g} (error {e_rec:.1e})",
    )
    ax1.legend(fontsize=7)
    ax2.semilogx(fdts, [abs(vs[f] / vs_ref - 1) + 1e-12 for f in fdts], "o-")
    ax2.set_yscale("log")
    ax2.invert_xaxis()
    ax2.set(
        xlabel="$f_{\\Delta t}$",
        ylabel="|V_stick / V_stick,ref - 1|",
        title=f"NH4 4.90 um on Mo: V_stick,ref = {vs_ref:.4f} m/s",
    )
    C.savefig(fig, out / "speed_accuracy.png")
    return {
        "rows": rows,
        "recommended_fdt": f_rec,
        "recommended_error": e_rec,
        "v_stick": vs,
        "v_stick_ref": vs_ref,
        "cost": cost,
        "error": err,
    }


if __name__ == "__main__":
    r = main()
    f = r["recommended_fdt"]
    c = r["cost"]
    e = r["error"]
    for case in ("nh4_molybdenum", "alumina_glass"):
        a, b = (case, "verlet", f), (case, "verlet", 1e-4)
        print(
            f"{case}: f_dt {f:g}: error {e[a]:.2e}, {c[a] * 1e3:.3f} ms/impact; "
            f"f_dt 1e-4: error {e[b]:.2e}, {c[b] * 1e3:.3f} ms/impact"
        )
        for tol in (1e-4, 1e-5, 3e-6, 1e-6):
            k = (case, "adaptive", tol)
            if k in c:
                print(f"{case}: adaptive tolerance {tol:g}: error {e[k]:.2e}, {c[k] * 1e3:.4f} ms/impact "
                      f"({c[b] / c[k]:.0f}x faster than f_dt 1e-4)")
    print("V_stick relative error at recommended f_dt:", r["v_stick"][f] / r["v_stick_ref"] - 1)
