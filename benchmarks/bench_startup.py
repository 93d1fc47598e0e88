"""Start-up breakdown of ``bouncestick run``: where the seconds of a run go before, around and after tracking.

    python benchmarks/bench_startup.py                       # shipped cylinder: cache off vs cache hit, 2 rounds
    python benchmarks/bench_startup.py --cold                # also first runs with empty numba caches, without
                                                             # and after `bouncestick compile` (the install step)
    python benchmarks/bench_startup.py --scene S.toml --count 200 --no-pictures --rounds 3

Each run is its own process (``bouncestick run`` as the CLI runs it, with timers wrapped around the driver's
steps); the configurations alternate round by round, so a busy machine slows all of them alike.  Printed per
configuration: imports, the flow (read, prepare, or load from the cache of prepared meshes), tracker set-up,
kernel load or compile (numba), tracking (push and wall model), outputs, pictures (their plotting imports
separately), the run's own wall time, and the whole process's wall time and peak RSS.  The cache of prepared
meshes goes to a private folder, so the user's cache is neither used nor changed.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "cases" / "cylinder_crossflow" / "scene.toml"


def child(args) -> None:
    """One ``bouncestick run`` with timers around the driver's steps; prints the timings as JSON."""
    t0 = time.perf_counter()
    times: dict[str, float] = {}
    import numpy as np  # noqa: F401

    times["import numpy"] = time.perf_counter() - t0
    t = time.perf_counter()
    from bouncestick import jit  # numba's kernels or the ahead-of-time module's (BOUNCESTICK_KERNELS)

    if jit.MODE == "jit":
        import numba  # noqa: F401

    times["import numba" if jit.MODE == "jit" else "choose the ahead-of-time module"] = time.perf_counter() - t
    t = time.perf_counter()
    import bouncestick_cli as bcli
    import coupling.run  # noqa: F401
    from coupling.profile import RunProfile
    from tracking.cache import tracking_kernels, uncompiled

    times["import the rest"] = time.perf_counter() - t
    times["imports"] = time.perf_counter() - t0
    from bouncestick.solver import resolve_batch

    kernels = uncompiled(tracking_kernels() + [resolve_batch])
    argv = ["run", args.scene, "--output", args.output]  # not --quiet: the compile notice goes to the progress stream
    if args.count:
        argv += ["--count", str(args.count)]
    if args.cache == "off":
        argv.append("--no-cache")
    # the same timers as `bouncestick run --profile` (coupling/profile.py)
    with RunProfile(pictures=not os.environ.get("BENCH_STARTUP_NO_PICTURES")) as prof:
        t = time.perf_counter()
        rc = bcli.main(argv)
        times["run_scene + CLI"] = time.perf_counter() - t
    if rc:
        sys.exit(rc)
    summary = json.loads((Path(args.output) / "summary.json").read_text())
    prof.add_wall_model(summary)
    times.update(prof.times)
    info = prof.cache_info
    times["run wall_time_s (summary)"] = summary["wall_time_s"]
    print("@@" + json.dumps({"times": times, "cache": info.get("cache"), "kernels": summary["kernels"],
                             "compiled": [d.py_func.__name__ for d in kernels], "fates": summary["fates"],
                             "impacts": summary["impacts"]}))
    from coupling.cli import _leave

    _leave(0)  # as the bouncestick command ends (coupling/cli.py): no interpreter teardown


def run_child(scene, count, cache, pictures, env_extra):
    out = tempfile.mkdtemp(prefix="bench_startup_")
    cmd = [sys.executable, __file__, "--child", "--scene", str(scene), "--output", out, "--cache", cache]
    if count:
        cmd += ["--count", str(count)]
    env = dict(os.environ, **env_extra)
    if not pictures:
        env["BENCH_STARTUP_NO_PICTURES"] = "1"
    t = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t
    stdout, stderr = p.stdout.read(), p.stderr.read()
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode:
        sys.exit(f"child failed ({p.returncode}):\n{stderr[-3000:]}")
    line = next(x for x in stdout.splitlines() if x.startswith("@@"))
    res = json.loads(line[2:])
    res["times"]["process wall"] = wall
    res["peak_rss_mb"] = usage.ru_maxrss / 1024.0
    res["stderr"] = stderr
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default=str(SCENE))
    ap.add_argument("--count", type=int, help="particles per diameter (default: the scene's)")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--cold", action="store_true", help="first a run with empty numba caches (a fresh install)")
    ap.add_argument("--no-pictures", action="store_true")
    ap.add_argument("--kernels", choices=("aot", "jit"), default="aot",
                    help="the warm runs on the ahead-of-time module (built first, as the README's install command "
                         "does; default) or on numba's cached kernels")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--output", help=argparse.SUPPRESS)
    ap.add_argument("--cache", default="on", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args)
        return
    sys.path.insert(0, str(ROOT))
    from bouncestick_cli.compile import compile_bytecode

    compile_bytecode()  # as the install step (`bouncestick compile`) does: the modules' bytecode exists
    cache = tempfile.mkdtemp(prefix="bench_startup_cache_")
    env = {"BOUNCESTICK_CACHE_DIR": cache, "BOUNCESTICK_KERNELS": "auto" if args.kernels == "aot" else "jit"}
    if args.kernels == "aot":  # the module, as `bouncestick compile` builds it (numba's cache as it is)
        env["BOUNCESTICK_KERNEL_DIR"] = tempfile.mkdtemp(prefix="bench_startup_kernels_")
        subprocess.run([sys.executable, "-m", "bouncestick_cli", "compile", str(args.scene)], check=True, cwd=ROOT,
                       env=dict(os.environ, **dict(env, BOUNCESTICK_KERNELS="jit")), stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
    pictures = not args.no_pictures
    results: dict[str, list] = {}
    if args.cold:
        numba_dir = tempfile.mkdtemp(prefix="bench_startup_numba_")
        cold_env = dict(env, NUMBA_CACHE_DIR=numba_dir, BOUNCESTICK_KERNELS="jit",  # nothing compiled: numba's
                        BOUNCESTICK_CACHE_DIR=tempfile.mkdtemp(prefix="bench_startup_cache_"))  # no mesh prepared
        for label in ("first run (empty numba cache, cache miss)", "second run (same numba cache, cache hit)"):
            r = run_child(args.scene, args.count, "on", pictures, cold_env)
            results[label] = [r]
            print(f"{label}: {r['times']['process wall']:.1f} s, compiling line printed: "
                  f"{'compiling kernels' in r['stderr']}", flush=True)
        # the README's install command: `bouncestick compile` after installing, then the first run. The compile
        # step gets a cache of prepared meshes of its own, so that the first run still prepares the flow
        compiled_env = dict(NUMBA_CACHE_DIR=tempfile.mkdtemp(prefix="bench_startup_numba_"),
                            BOUNCESTICK_CACHE_DIR=tempfile.mkdtemp(prefix="bench_startup_cache_"),
                            BOUNCESTICK_KERNEL_DIR=tempfile.mkdtemp(prefix="bench_startup_kernels_"),
                            BOUNCESTICK_KERNELS="auto" if args.kernels == "aot" else "jit")
        t = time.perf_counter()
        compile_argv = [sys.executable, "-m", "bouncestick_cli", "compile", str(args.scene)]
        compile_argv += [] if args.kernels == "aot" else ["--no-ahead-of-time"]
        subprocess.run(compile_argv, check=True, cwd=ROOT, env=dict(os.environ, **compiled_env),
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        compile_s = time.perf_counter() - t
        print(f"bouncestick compile (empty numba cache): {compile_s:.1f} s", flush=True)
        compiled_env["BOUNCESTICK_CACHE_DIR"] = tempfile.mkdtemp(prefix="bench_startup_cache_")
        label = "first run after compile (cache miss)"
        r = run_child(args.scene, args.count, "on", pictures, compiled_env)
        results[label] = [r]
        print(f"{label}: {r['times']['process wall']:.1f} s, compiling line printed: "
              f"{'compiling kernels' in r['stderr']}, kernels compiled: {r['compiled'] or 'none'}, kernels: "
              f"{r['kernels']}", flush=True)
    run_child(args.scene, args.count, "on", pictures, env)  # fills the cache of prepared meshes
    for _ in range(args.rounds):
        for label, mode in (("cache off", "off"), ("cache hit", "on")):
            results.setdefault(label, []).append(run_child(args.scene, args.count, mode, pictures, env))
    labels = list(results)
    keys = []
    for label in labels:
        for r in results[label]:
            keys += [k for k in r["times"] if k not in keys]
    order = ["imports", "import numpy", "import numba", "choose the ahead-of-time module", "import the rest",
             "flow (total)", "flow: read files",
             "flow: prepare: tet decomposition", "flow: prepare: patches", "flow: prepare: locator grid",
             "flow: read + prepare", "flow: cache: hash the files", "flow: cache: load the entry",
             "flow: cache: store the entry", "tracker set-up", "kernels: load the ahead-of-time module",
             "numba: load cached kernels", "numba: compile", "injection", "tracking (total)", "tracking: push",
             "tracking: wall model", "outputs: deposition map", "outputs: write files", "pictures: plotting imports",
             "pictures: drawing",
             "run wall_time_s (summary)", "run_scene + CLI", "process wall"]
    keys = [k for k in order if k in keys] + [k for k in keys if k not in order]
    print(f"\nscene {args.scene}, {args.rounds} rounds alternating (median of the rounds, seconds); kernels of "
          f"the warm runs: {results['cache hit'][0]['kernels']}")
    width = max(len(k) for k in keys) + 2
    print(" " * width + "".join(f"{lab[:28]:>30}" for lab in labels))

    def med(vals):
        vals = sorted(vals)
        return vals[len(vals) // 2] if vals else float("nan")

    for k in keys:
        row = [med([r["times"][k] for r in results[lab] if k in r["times"]]) for lab in labels]
        print(f"{k:<{width}}" + "".join(f"{v:>30.2f}" for v in row))
    print(f"{'peak RSS [MB]':<{width}}" + "".join(f"{med([r['peak_rss_mb'] for r in results[lab]]):>30.0f}"
                                               for lab in labels))
    if "cache off" in results and "cache hit" in results:
        pairs = list(zip(results["cache off"], results["cache hit"], strict=True))
        ratio = [a["times"]["process wall"] / b["times"]["process wall"] for a, b in pairs]
        flow = [a["times"]["flow (total)"] / max(b["times"]["flow (total)"], 1e-9) for a, b in pairs]
        print(f"whole process cache off / hit, per round: {', '.join(f'{x:.2f}' for x in ratio)}; "
              f"flow off / hit: {', '.join(f'{x:.1f}' for x in flow)}")
        fates = {json.dumps(r["fates"]) for lab in ("cache off", "cache hit") for r in results[lab]}
        print(f"same fates in every run: {len(fates) == 1}")
    if args.cold:
        a = results["first run (empty numba cache, cache miss)"][0]["times"]["process wall"]
        b = results["second run (same numba cache, cache hit)"][0]["times"]["process wall"]
        c = results["first run after compile (cache miss)"][0]["times"]["process wall"]
        warm = sorted(r["times"]["process wall"] for r in results["cache hit"])[len(results["cache hit"]) // 2]
        print(f"first run / warm run: {a / b:.2f} without `bouncestick compile` (both on numba's kernels); "
              f"{c / warm:.2f} after it (the README's install command; the compile step took {compile_s:.0f} s; "
              f"the warm runs on the {results['cache hit'][0]['kernels']})")


if __name__ == "__main__":
    main()
