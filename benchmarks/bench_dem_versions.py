"""The DEM of this working tree against the DEM of another git revision, in one process.

    python benchmarks/bench_dem_versions.py --base HEAD~3            # NH4 4.90 um on Mo, 10 m/s, 90 and 30 deg
    python benchmarks/bench_dem_versions.py --base 79622c7 --angles 90 --rounds 50

On a shared host the speed of a core drifts by up to 1.5x within seconds and between processes, which hides a
10-20 % change in two separate runs of bench_dem.py. Here both versions are loaded side by side: the base
revision's ``bouncestick/`` is extracted with ``git archive`` into a temporary folder as the package
``bouncestick_base`` (its imports are relative, so it runs as it was), both are compiled, and batches of
``--batch`` impacts on one thread alternate between the two for ``--rounds`` rounds of ``--repeat`` batches.
The best batch of each is reported, with the ratio new / base, and the results of the two are compared (the
largest |dCoR_n| and the outcomes), so that a speed-up that changes the answer shows. The base version compiles
its kernels in the temporary folder (about a minute).
"""

from __future__ import annotations

import argparse
import importlib
import io
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np

from bouncestick import jit  # the run's kernels: numba's or the ahead-of-time module's

ROOT = Path(__file__).resolve().parent.parent


def extract_base(rev: str, into: Path) -> None:
    """bouncestick/ of git revision ``rev`` as the package ``into/bouncestick_base``."""
    try:
        tar = subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", rev, "bouncestick"],
                             check=True, capture_output=True).stdout
    except subprocess.CalledProcessError as e:
        sys.exit(f"bench_dem_versions: git archive {rev!r} failed: {e.stderr.decode().strip()}")
    with tarfile.open(fileobj=io.BytesIO(tar)) as t:
        try:
            t.extractall(into, filter="data")
        except TypeError:  # Python < 3.11.4: no extraction filters (the archive is our own repository's)
            t.extractall(into)
    (into / "bouncestick").rename(into / "bouncestick_base")


def batch_runner(package: str, particle: str, wall: str):
    """A function running one batch through ``package``'s resolve_batch, and the model."""
    mod = importlib.import_module(package)
    solver = importlib.import_module(package + ".solver")
    model = mod.ImpactModel.from_names(particle, wall)
    pair, flags = model.pair_vector(), model.flag_vector()

    def run(d, v, a, s, out):
        solver.resolve_batch(d, v, a, s, pair, flags, out)

    return run, solver.N_OUT


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, help="git revision to compare with (e.g. HEAD~1, a commit)")
    ap.add_argument("--pair", default="NH4/molybdenum")
    ap.add_argument("--diameter", type=float, default=4.9e-6)
    ap.add_argument("--speed", type=float, default=10.0)
    ap.add_argument("--angles", type=float, nargs="+", default=[90.0, 30.0])
    ap.add_argument("--batch", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--repeat", type=int, default=10)
    args = ap.parse_args()
    particle, wall = args.pair.split("/")
    jit.set_num_threads(1)
    with tempfile.TemporaryDirectory(prefix="bench_dem_versions_") as tmp:
        extract_base(args.base, Path(tmp))
        sys.path.insert(0, tmp)
        sys.path.insert(0, str(ROOT))
        runners = {"base": batch_runner("bouncestick_base", particle, wall),
                   "new": batch_runner("bouncestick", particle, wall)}
        print(f"{args.pair}, d {args.diameter:g} m, {args.speed:g} m/s; base {args.base} against the working tree; "
              f"batches of {args.batch} on one thread, best of {args.rounds} x {args.repeat}")
        n = args.batch
        for angle in args.angles:
            d = np.full(n, 0.5 * args.diameter)
            v = np.full(n, args.speed)
            a = np.full(n, np.radians(angle))
            s = np.zeros(n)
            outs, best = {}, {}
            for key, (run, n_out) in runners.items():
                outs[key] = np.zeros((n, n_out))
                run(d[:2], v[:2], a[:2], s[:2], outs[key][:2])  # compile or load
                best[key] = np.inf
            for _ in range(args.rounds):
                for key, (run, _) in runners.items():
                    for _ in range(args.repeat):
                        t0 = time.perf_counter()
                        run(d, v, a, s, outs[key])
                        best[key] = min(best[key], time.perf_counter() - t0)
            b, w = best["base"] / n * 1e6, best["new"] / n * 1e6
            dcor = float(np.max(np.abs(outs["new"][:, 2] - outs["base"][:, 2])))
            same = bool(np.array_equal(outs["new"][:, 0], outs["base"][:, 0]))
            print(f"{angle:g} deg: base {b:.2f} us/impact, new {w:.2f} us/impact, new/base {w / b:.3f}; "
                  f"max |dCoR_n| {dcor:.1e}, same outcomes {same}")


if __name__ == "__main__":
    main()
