"""Capture efficiency (stuck / injected) against particle diameter, with 95 % Wilson score intervals.

A capture efficiency of 5 in 2000 is a count, and its uncertainty is that of a binomial proportion. The
Wilson (1927) score interval stays inside [0, 1] and is honest at k = 0 (where the normal approximation
gives a zero-width interval): 0 of 10 stuck still allows up to 28 %.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from .figure import new_figure, save

CSV_COLUMNS = ("diameter_m", "injected", "stuck", "escaped", "active", "lost", "capture_efficiency",
               "ci95_low", "ci95_high")


def wilson_interval(k, n, z: float = 1.96):
    """Wilson score interval of the proportion k/n (vectorised); n = 0 gives the whole range (0, 1).

    >>> [round(float(x), 4) for x in wilson_interval(5, 10)]
    [0.2366, 0.7634]
    """
    k, n = np.asarray(k, float), np.asarray(n, float)
    safe_n = np.where(n > 0, n, 1.0)
    p = k / safe_n
    z2 = z * z
    denominator = 1.0 + z2 / safe_n
    centre = (p + z2 / (2.0 * safe_n)) / denominator
    half = z / denominator * np.sqrt(np.maximum(p * (1.0 - p) / safe_n + z2 / (4.0 * safe_n**2), 0.0))
    # exact ends at k = 0 and k = n (centre - half is 0 there only up to round-off)
    low = np.where((n > 0) & (k > 0), np.clip(centre - half, 0.0, 1.0), 0.0)
    high = np.where((n > 0) & (k < n), np.clip(centre + half, 0.0, 1.0), 1.0)
    return low, high


def capture_table(per_diameter: list[dict]) -> list[dict]:
    """The rows of capture_efficiency.csv: counts, efficiency and its 95 % interval per diameter."""
    rows = []
    for r in sorted(per_diameter, key=lambda r: r["diameter"]):
        n, k = int(r["injected"]), int(r["stuck"])
        low, high = wilson_interval(k, n)
        rows.append({"diameter_m": float(r["diameter"]), "injected": n, "stuck": k,
                     "escaped": int(r.get("escaped", 0)), "active": int(r.get("active", 0)),
                     "lost": int(r.get("lost", 0)), "capture_efficiency": k / n if n else 0.0,
                     "ci95_low": float(low), "ci95_high": float(high)})
    return rows


def plot_capture_efficiency(per_diameter: list[dict], png_path, csv_path, title: str = "") -> list[dict]:
    """Capture efficiency against diameter (log axis, µm), 95 % Wilson error bars and "k/n" at each point;
    the table as CSV (columns ``CSV_COLUMNS``). Returns the table."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    rows = capture_table(per_diameter)
    csv_path = Path(csv_path)
    csv_path.parent.mkdir(parents=True, exist_ok=True)
    with csv_path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=CSV_COLUMNS)
        w.writeheader()
        w.writerows(rows)

    d = np.array([r["diameter_m"] for r in rows]) * 1e6
    eta = np.array([r["capture_efficiency"] for r in rows])
    low = np.array([r["ci95_low"] for r in rows])
    high = np.array([r["ci95_high"] for r in rows])
    # margins [in]: tick labels and the y label left, the title on top, the x label under
    fig, (ax,) = new_figure(7.0, 4.5, left=0.75, right=0.2, top=0.4 if title else 0.15, bottom=0.6)
    bars = [np.maximum(eta - low, 0.0), np.maximum(high - eta, 0.0)]
    ax.errorbar(d, eta, yerr=bars, fmt="o-", color="#2b6cb0", ecolor="#7a9cc6", capsize=4, lw=1.5, ms=5,
                label="stuck / injected, 95 % Wilson interval")
    top = float(high.max()) if len(high) else 1.0
    # room above the highest bar for its count: up to 1 when the bars stay under 0.88, else 1.12 (a count over a
    # bar that ends at 1 would run into the title), with ticks at most at 1
    ymax = (1.12 if top > 0.88 else 1.0) if top > 0.6 else 1.25 * top
    for x, y, r in zip(d, high, rows, strict=True):
        ax.annotate(f"{r['stuck']}/{r['injected']}", (x, y), xytext=(0, 4), textcoords="offset points",
                    ha="center", va="bottom", fontsize=8, color="#333333")
    ax.set_xscale("log")
    ax.set_ylim(0.0, max(ymax, 1e-3))
    if ymax > 1.0:
        ax.set_yticks(np.linspace(0.0, 1.0, 6))
    if len(d):
        ax.set_xlim(d.min() / 1.3, d.max() * 1.3)
    ax.set_xlabel("particle diameter [µm]")
    ax.set_ylabel("capture efficiency (stuck / injected)")
    ax.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))  # 1, 2, 5, 10, 20 µm: readable diameters
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=8)  # not over a point near the top left
    if title:
        ax.set_title(title, fontsize=11)
    save(fig, png_path)
    return rows
