"""Clouds of any size: peak memory and wall time of ``bouncestick run`` on the shipped cylinder case against the
particle count, with and without trajectories, and throughput against Dask workers (in-process, LocalCluster
of 1 and of 2 workers).

Each run is its own process (``python -m bouncestick_cli run``), measured from outside: wall time, and peak
resident memory (ru_maxrss of the child from ``os.wait4``; RSS is also sampled every few seconds), and CPU
seconds (user + system of the run and of the processes it reaped: a LocalCluster's workers), which, unlike the
wall time, does not depend on what else the machine runs. Before the
first timed point a run with trajectories and impacts on every diameter class loads (or compiles) every numba
kernel and fills the prepared-mesh cache. A run that passes ``--time-limit`` is stopped with SIGINT (it exits
130 keeping its checkpoint): it is recorded as partial, with the particles of its checkpointed chunks, its
throughput between the first and last checkpointed chunk and a linear projection of its wall time, labelled as
such. A run whose output passes ``--max-disk-gb`` (or when the disk has less than 5 GB free) is killed.
Writes benchmarks/results/clouds.json and clouds.png; ``--merge`` adds the new rows to those already in
clouds.json (same particles and variant: replaced), so long runs can be made one at a time.

    python benchmarks/bench_clouds.py                                  # 1e4, 3e4, 1e5 particles; Dask at 2e5
    python benchmarks/bench_clouds.py --counts 1e6 --dask-count 0 --merge
    python benchmarks/bench_clouds.py --counts 1e7 --variants traj --time-limit 6000 --dask-count 0 --merge
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "cases" / "cylinder_crossflow"
N_CLASSES = 8  # diameter classes of the shipped scene


def scene(folder: Path, trajectories: bool) -> Path:
    text = (CASE / "scene.toml").read_text().replace('"export/', f'"{(CASE / "export").as_posix()}/')
    text = re.sub(r"\[output\][^\[]*", "[output]\npicture = false\n"
                  + ("trajectories = true\n" if trajectories else "") + "\n", text, count=1)
    path = folder / f"scene_{'traj' if trajectories else 'plain'}.toml"
    path.write_text(text)
    return path


def _rss_mb(pid: int) -> float | None:
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return None
    m = re.search(r"VmRSS:\s+(\d+) kB", text)
    return int(m.group(1)) / 1024 if m else None


def _size_gb(folder: Path) -> float:
    total = 0
    for dirpath, _, files in os.walk(folder):
        for f in files:
            try:
                total += os.path.getsize(os.path.join(dirpath, f))
            except OSError:
                pass
    return total / 1e9


def _checkpointed(out: Path) -> tuple[int, list[float]]:
    """Particles in the checkpointed chunks of an interrupted run, and the chunk files' times."""
    import numpy as np

    files = sorted((out / ".incomplete-run" / "checkpoint").glob("chunk-*.npz"))
    n = 0
    for f in files:
        with np.load(f) as z:
            n += int(z["n"])
    return n, sorted(f.stat().st_mtime for f in files)


def run(scene_path: Path, total: int, out: Path, *extra, time_limit=None, max_disk_gb=20.0, log=None,
        env=None) -> dict:
    count = max(1, total // N_CLASSES)
    cmd = [sys.executable, "-m", "bouncestick_cli", "run", str(scene_path), "--count", str(count), "--output",
           str(out), "--quiet", *extra]
    err = open(out.parent / f"{out.name}.stderr", "w+")
    load0 = os.getloadavg()[0]
    t = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, env=None if env is None else {**os.environ, **env})
    trace, stopped, last = [], None, 0.0
    while True:
        pid, status, usage = os.wait4(p.pid, os.WNOHANG)
        if pid:
            break
        now = time.perf_counter() - t
        if now - last >= 5:
            last = now
            rss = _rss_mb(p.pid)
            if rss is not None:
                trace.append((round(now, 1), round(rss, 1)))
            if log is not None:
                log.write(f"{time.strftime('%H:%M:%S')} {now:8.0f} s  RSS {rss} MB  load {os.getloadavg()[0]:.1f}\n")
                log.flush()
            if out.exists() and (_size_gb(out) > max_disk_gb or shutil.disk_usage(out).free < 5e9):
                p.kill()
                stopped = "disk"
            elif time_limit is not None and now > time_limit and stopped is None:
                p.send_signal(signal.SIGINT)  # exits 130 keeping the checkpoint
                stopped = "time"
        time.sleep(0.5)
    wall = time.perf_counter() - t
    rc = os.waitstatus_to_exitcode(status)
    p.returncode = rc
    err.seek(0)
    stderr = err.read()
    err.close()
    row = {"particles": count * N_CLASSES, "wall_s": wall, "peak_rss_mb": usage.ru_maxrss / 1024,
           "cpu_s": usage.ru_utime + usage.ru_stime,  # the run and the processes it waited for (Dask workers)
           "rss_trace": trace, "load_start": load0, "load_end": os.getloadavg()[0], "completed": rc == 0}
    if rc == 0:
        summary = json.loads((out / "summary.json").read_text())
        row.update(run_wall_s=summary["wall_time_s"], impacts=summary["impacts"], chunks=summary["chunks"],
                   output_gb=_size_gb(out))
    elif stopped == "time" and rc == 130:
        done, times = _checkpointed(out)
        rate = (done - done / max(len(times), 1)) / (times[-1] - times[0]) if len(times) > 1 else float("nan")
        row.update(particles_done=done, chunks_done=len(times), throughput_per_s=rate,
                   projected_wall_s=wall * row["particles"] / max(done, 1), output_gb=_size_gb(out))
    else:
        raise SystemExit(f"run failed (exit {rc}, stopped: {stopped}; {' '.join(cmd)}):\n{stderr[-2000:]}")
    shutil.rmtree(out, ignore_errors=True)
    return row


def describe(r: dict) -> str:
    head = f"{r['particles']:>10,d} particles  trajectories {'on ' if r['trajectories'] else 'off'}  "
    if r["completed"]:
        return (head + f"wall {r['wall_s']:8.1f} s  CPU {r['cpu_s']:7.0f} s  peak RSS {r['peak_rss_mb']:6.0f} MB  "
                f"({r['impacts']} impacts, "
                f"{r['chunks']} chunks, load {r['load_start']:.1f}-{r['load_end']:.1f})")
    return (head + f"PARTIAL: stopped after {r['wall_s']:.0f} s with {r['particles_done']:,d} particles in "
            f"{r['chunks_done']} chunks, peak RSS {r['peak_rss_mb']:.0f} MB, {r['throughput_per_s']:.0f} particles/s; "
            f"projected wall {r['projected_wall_s'] / 3600:.1f} h (linear)")


#: the Dask comparison's variants: (name, --scheduler, environment). "cores shared": each of N workers runs
#: cores / N numba threads, so every variant uses the whole machine (the default). "1 thread": every process runs
#: one numba thread (NUMBA_NUM_THREADS=1, inherited by the LocalCluster's workers), so that the throughput can
#: only grow with the number of workers: this isolates how Dask scales from how numba's threads do.
DASK_VARIANTS = (
    ("in-process", None, None),
    ("local:1", "local:1", None),
    ("local:2", "local:2", None),
    ("local:1, 1 thread", "local:1", {"NUMBA_NUM_THREADS": "1"}),
    ("local:2, 1 thread each", "local:2", {"NUMBA_NUM_THREADS": "1"}),
)


def dask_runs(scenes, total: int, tmp: Path, repeats: int) -> dict:
    size = ["--chunk-size", str(max(1000, total // 40 // 1000 * 1000))]  # ~40 chunks: both workers stay busy
    times = {name: [] for name, _, _ in DASK_VARIANTS}
    cpu = {k: [] for k in times}
    loads = []
    for rep in range(repeats):  # alternating, so that the machine's load falls on all of them alike
        for i, (how, sched, env) in enumerate(DASK_VARIANTS):
            extra = [] if sched is None else ["--scheduler", sched]
            r = run(scenes[False], total, tmp / f"d{i}_{rep}", *extra, *size, env=env)
            times[how].append(r["wall_s"])
            cpu[how].append(r["cpu_s"])
            loads += [r["load_start"], r["load_end"]]
            print(f"{how:>22}  {r['particles']:,d} particles  wall {r['wall_s']:.1f} s  CPU {r['cpu_s']:.0f} s  "
                  f"(load {r['load_start']:.1f}-{r['load_end']:.1f})", flush=True)
    best = {w: min(t) for w, t in times.items()}
    d = {"particles": total, "chunk_size": int(size[1]), "wall_s": times, "cpu_s": cpu,
         "load": [min(loads), max(loads)],
         "speedup_2_vs_1": best["local:1"] / best["local:2"],
         "speedup_2_vs_1_one_thread": best["local:1, 1 thread"] / best["local:2, 1 thread each"],
         "local2_vs_in_process": best["in-process"] / best["local:2"]}
    print(f"throughput Dask local:2 / local:1 = {d['speedup_2_vs_1']:.2f} with the cores shared, "
          f"{d['speedup_2_vs_1_one_thread']:.2f} with one numba thread per worker; local:2 / in-process = "
          f"{d['local2_vs_in_process']:.2f} (best of {repeats} each; load average {d['load'][0]:.1f}-"
          f"{d['load'][1]:.1f} on {os.cpu_count()} CPUs)")
    return d


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--counts", type=float, nargs="*", default=[1e4, 3e4, 1e5], help="total particles per run")
    ap.add_argument("--variants", choices=["both", "plain", "traj"], default="both",
                    help="without trajectories, with them sampled, or both (default)")
    ap.add_argument("--chunk-size", type=int, default=None, help="--chunk-size of the runs (default the scene's)")
    ap.add_argument("--time-limit", type=float, default=None, help="stop a run after this many seconds (partial)")
    ap.add_argument("--max-disk-gb", type=float, default=20.0, help="kill a run whose output grows past this")
    ap.add_argument("--dask-count", type=float, default=2e5, help="particles of the Dask runs (0: skip)")
    ap.add_argument("--dask-repeats", type=int, default=2, help="runs of each Dask variant (best is kept)")
    ap.add_argument("--merge", action="store_true", help="add to the rows already in clouds.json")
    ap.add_argument("--add", type=Path, nargs="*", default=[], help="also merge the rows of these clouds.json")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results")
    ap.add_argument("--log", type=Path, default=None, help="append an RSS/load line every 5 s to this file")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    extra = ["--chunk-size", str(args.chunk_size)] if args.chunk_size else []
    variants = {"both": (False, True), "plain": (False,), "traj": (True,)}[args.variants]
    log = open(args.log, "a") if args.log else None
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_clouds_") as tmp:
        tmp = Path(tmp)
        scenes = {False: scene(tmp, False), True: scene(tmp, True)}
        t = time.perf_counter()  # warm-up, not measured: every kernel loaded or compiled, the mesh cache filled
        if args.counts or args.dask_count > 0:
            run(scenes[True], 2000, tmp / "warm")
        print(f"warm-up (kernels, prepared-mesh cache): {time.perf_counter() - t:.0f} s", flush=True)
        for total in sorted(int(c) for c in args.counts):
            for traj in variants:
                r = run(scenes[traj], total, tmp / f"o{total}{traj}", *extra, time_limit=args.time_limit,
                        max_disk_gb=args.max_disk_gb, log=log)
                r["trajectories"] = traj
                rows.append(r)
                print(describe(r), flush=True)
        dask = None
        if args.dask_count > 0:
            try:
                import distributed  # noqa: F401
            except ImportError:
                print('Dask not installed (pip install -e ".[dask]"): no worker comparison')
            else:
                dask = dask_runs(scenes, int(args.dask_count), tmp, args.dask_repeats)
    old = {}  # read at the end: runs of another invocation that ended meanwhile are kept
    if args.merge and (args.out / "clouds.json").is_file():
        old = json.loads((args.out / "clouds.json").read_text())
    for extra_file in args.add:  # results of runs made by another invocation (--out elsewhere)
        more = json.loads(extra_file.read_text())
        old["runs"] = [r for r in old.get("runs", []) if (r["particles"], r["trajectories"]) not in
                       {(m["particles"], m["trajectories"]) for m in more["runs"]}] + more["runs"]
        old["dask"] = more.get("dask") or old.get("dask")
    dask = dask or old.get("dask")
    new = {(r["particles"], r["trajectories"]) for r in rows}
    rows = sorted([r for r in old.get("runs", []) if (r["particles"], r["trajectories"]) not in new] + rows,
                  key=lambda r: (r["trajectories"], r["particles"]))
    result = {"case": "cases/cylinder_crossflow/scene.toml", "cpus": os.cpu_count(), "runs": rows, "dask": dask}
    (args.out / "clouds.json").write_text(json.dumps(result, indent=1))
    plot(result, args.out / "clouds.png")
    if dask:
        print(f"Dask LocalCluster 2 vs 1 workers: {dask['speedup_2_vs_1']:.2f}x throughput at "
              f"{dask['particles']:,d} particles with the cores shared, "
              f"{dask.get('speedup_2_vs_1_one_thread', float('nan')):.2f}x with one numba thread per worker "
              f"(load {dask['load'][0]:.1f}-{dask['load'][1]:.1f})")
    print(f"wrote {args.out / 'clouds.json'} and {args.out / 'clouds.png'}")
    return 0


def _count_label(n: int) -> str:
    e = len(str(n)) - 1
    m = n / 10**e
    return f"{m:.0f}e{e}" if abs(m - round(m)) < 1e-9 else f"{m:.1f}e{e}"


def plot(result: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    d = result.get("dask")
    fig, axes = plt.subplots(1, 3 if d else 2, figsize=(14 if d else 10, 4.4))
    a, b = axes[0], axes[1]
    counts = sorted({r["particles"] for r in result["runs"]}) or [1]
    for traj, style, color in ((False, "o-", "C0"), (True, "s--", "C1")):
        rs = [r for r in result["runs"] if r["trajectories"] == traj]
        label = "trajectories sampled" if traj else "no trajectories"
        full = [r for r in rs if r["completed"]]
        part = [r for r in rs if not r["completed"]]
        a.plot([r["particles"] for r in full], [r["peak_rss_mb"] for r in full], style, color=color, label=label)
        b.plot([r["particles"] for r in full], [r["wall_s"] for r in full], style, color=color, label=label)
        # stopped runs (--time-limit): open markers, one legend entry per variant, each point labelled with
        # what it tracked, the two variants' labels on opposite sides so that they cannot overlap
        for i, r in enumerate(part):
            a.plot(r["particles"], r["peak_rss_mb"], style[0], color=color, mfc="none", ms=9,
                   label=f"{label}: stopped early" if i == 0 else None)
            b.plot(r["particles"], r["projected_wall_s"], style[0], color=color, mfc="none", ms=9,
                   label=f"{label}: projected (linear)" if i == 0 else None)
            a.annotate(f"{_count_label(r['particles_done'])} tracked", (r["particles"], r["peak_rss_mb"]),
                       textcoords="offset points", xytext=(0, 10 if traj else -16), ha="center", fontsize=8,
                       color=color)
    for ax in (a, b):
        ax.set_xscale("log")
        ax.set_xticks(counts)
        ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: _count_label(int(round(x)))))
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("particles in the run")
        ax.grid(True, which="major", alpha=0.4)
        ax.legend(fontsize=8, loc="lower right" if ax is a else "upper left")
    top = max([r["peak_rss_mb"] for r in result["runs"]] + [1])
    a.set_ylim(0, top * 1.35)
    a.set_ylabel("peak resident memory [MB]")
    a.set_title("peak memory of the run process", fontsize=10)
    if result["runs"]:
        b.set_yscale("log")
        b.yaxis.set_major_locator(LogLocator(subs=(1, 2, 5)))
        b.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:g}"))
        b.yaxis.set_minor_formatter(NullFormatter())
    b.set_ylabel("wall time of the run [s]")
    b.set_title("wall time of the run process", fontsize=10)
    title = f"bouncestick run on {result['case']}, {result['cpus']} CPUs shared with other jobs"
    if d:
        c = axes[2]
        names = list(d["wall_s"])
        best = [min(d["wall_s"][k]) for k in names]
        rate = [d["particles"] / w for w in best]
        colors = ["C2" if k == "in-process" else ("C4" if "thread" not in k else "C5") for k in names]
        bars = c.bar(range(len(names)), rate, color=colors)
        c.set_xticks(range(len(names)), [k.replace(", ", ",\n") for k in names], fontsize=8)
        for bar, w in zip(bars, best, strict=True):
            c.annotate(f"{w:.0f} s", (bar.get_x() + bar.get_width() / 2, bar.get_height()), ha="center",
                       va="bottom", fontsize=9)
        c.set_ylabel("particles per second (best run)")
        c.set_ylim(0, max(rate) * 1.25)
        ratios = f"local:2 / local:1 = {d['speedup_2_vs_1']:.2f}x (cores shared)"
        if "speedup_2_vs_1_one_thread" in d:
            ratios += f", {d['speedup_2_vs_1_one_thread']:.2f}x (1 thread each)"
        c.set_title(f"Dask, {d['particles']:,d} particles (load average {d['load'][0]:.1f}-{d['load'][1]:.1f})\n"
                    + ratios, fontsize=9)
        title += f"; Dask LocalCluster 2 vs 1 workers: {d['speedup_2_vs_1']:.2f}x throughput"
        if "speedup_2_vs_1_one_thread" in d:
            title += f" (cores shared), {d['speedup_2_vs_1_one_thread']:.2f}x (one numba thread per worker)"
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    raise SystemExit(main())
