"""The capture threshold as the step or tolerance shrinks (issue 11 item 2): NH4 4.9 um on molybdenum.

    python cases/capture_band/run.py [--outdir DIR]      # ~1 min: results/capture_band.{csv,png}

For a grazing (2 deg) and a normal (90 deg) impact, with every family on (the issue's case: at 2 deg the
threshold near 51.9 m/s is the squeeze film holding a weak rebound, outcome stuck_film_rebound) and with the
squeeze film off (then both are the adhesive capture, stuck_contact), the threshold speed V* (stuck below,
rebound above) is bisected to 1e-9 relative for Verlet at f_dt = 0.05 ... 1e-5 and for the adaptive integrator at
tolerance 0.1 ... 1e-8. The relative offset of each V* from the reference (adaptive at 1e-8, which agrees with
Verlet at 1e-5 to the digits listed in docs/physics.md, "Capture band") is the half-width of the band in which
the outcome can differ from the converged one.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from bouncestick import ImpactModel  # noqa: E402

HERE = Path(__file__).resolve().parent
DIAMETER = 4.9e-6
FDTS = (5e-2, 2e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5)
TOLERANCES = (1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8)
#: (angle, squeeze film on) and a bracket of the threshold speed, m/s (a coarse scan over 0.05-300 m/s at
#: tolerance 1e-8 finds one outcome change per case, inside these)
CASES = {(2.0, True): (45.0, 60.0), (90.0, True): (1.5, 2.2), (2.0, False): (42.0, 56.0), (90.0, False): (1.4, 2.0)}


def threshold(model: ImpactModel, angle: float, lo: float, hi: float, rel: float = 1e-9) -> float:
    """The speed in [lo, hi] where the outcome changes from stuck (below) to rebound (above), by bisection."""
    if not model.impact(DIAMETER, lo, angle).stuck or model.impact(DIAMETER, hi, angle).stuck:
        raise ValueError(f"no stuck -> rebound change in [{lo}, {hi}] m/s at {angle} deg")
    while hi - lo > rel * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if model.impact(DIAMETER, mid, angle).stuck else (lo, mid)
    return 0.5 * (lo + hi)


def model(film: bool) -> ImpactModel:
    return ImpactModel.from_names("NH4", "molybdenum", without=() if film else ("squeeze_film",))


def run(outdir=None) -> list[dict]:
    t0 = time.perf_counter()
    out = Path(outdir) if outdir else HERE / "results"
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for (angle, film), (lo, hi) in CASES.items():
        m = model(film)
        ref = threshold(m.with_(tolerance=1e-8), angle, lo, hi)
        for integrator, values in (("verlet", FDTS), ("adaptive", TOLERANCES)):
            for s in values:
                numerics = {"integrator": "verlet", "fdt": s} if integrator == "verlet" else {"tolerance": s}
                v = threshold(m.with_(**numerics), angle, lo, hi)
                rows.append({"angle": angle, "squeeze_film": film, "integrator": integrator, "setting": s,
                             "threshold": v, "reference": ref, "offset": v / ref - 1.0})
    with open(out / "capture_band.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    _plot(rows, out / "capture_band.png")
    print(f"{time.perf_counter() - t0:.0f} s")
    return rows


def _plot(rows, path):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, integrator, xl in ((axes[0], "verlet", "$f_{\\Delta t}$"), (axes[1], "adaptive", "tolerance")):
        for (angle, film), style in zip(CASES, ("o-", "s-", "o--", "s--"), strict=True):
            sel = [r for r in rows if r["integrator"] == integrator and r["angle"] == angle
                   and r["squeeze_film"] == film and not (integrator == "adaptive" and r["setting"] == 1e-8)]
            x = np.array([r["setting"] for r in sel])
            y = np.abs([r["offset"] for r in sel])
            ax.loglog(x, y, style, mfc="none",
                      label=f"{angle:g} deg, {'all families' if film else 'no squeeze film'}")
        ax.set(xlabel=xl, ylabel="|V*/V*$_{ref}$ - 1|", title=f"capture threshold, {integrator}")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--outdir", default=None)
    args = ap.parse_args(argv)
    for r in run(args.outdir):
        print(f"{r['angle']:4g} deg film {r['squeeze_film']!s:5} {r['integrator']:8} {r['setting']:7g}  "
              f"V* {r['threshold']:.9g} m/s  offset {r['offset']:+.2e}")


if __name__ == "__main__":
    main()
