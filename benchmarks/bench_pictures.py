"""Cost of a run's pictures (deposition.png, deposition_profile.png, capture_efficiency.png): this checkout
against an older commit, on the same results, in alternating fresh processes.

    python benchmarks/bench_pictures.py                        # the shipped cylinder, against 42eafce, 3 rounds
    python benchmarks/bench_pictures.py --results DIR --baseline REV --rounds 5

Each child process draws the pictures as ``bouncestick run`` does (``coupling.run._pictures``, on the
run's deposition.vtp, boundary.vtp and summary.json) and times, like ``bouncestick run --profile``, the
plotting imports (matplotlib's figure and Agg canvas; a 3-D map's VTK counts as drawing) and the drawing
separately. The baseline is that
commit's bouncestick/, tracking/ and coupling/, extracted with ``git archive`` into a temporary folder and
put first on PYTHONPATH. Without ``--results`` the shipped case is run once first (with this checkout).
Printed: the median of the rounds for each, and the ratio baseline / this checkout per round.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "cases" / "cylinder_crossflow" / "scene.toml"
BASELINE = "42eafce"  # main before the pictures were made cheaper (fixed margins, no mathtext, no probe)


def child(results: Path, out: Path) -> None:
    t = time.perf_counter()
    from coupling.pictures.files import read_surface
    from coupling.run import _pictures

    dep = _as_run_surface(read_surface(results / "deposition.vtp"))
    boundary = _as_run_surface(read_surface(results / "boundary.vtp", "flow boundary", needs=("patch", "patch_type")))
    summary = json.loads((results / "summary.json").read_text())
    times = {"read the results": time.perf_counter() - t}
    t = time.perf_counter()
    import matplotlib.backends.backend_agg  # noqa: F401  (as coupling/profile.py times them)
    import matplotlib.figure  # noqa: F401

    times["plotting imports"] = time.perf_counter() - t
    t = time.perf_counter()
    _pictures(SimpleNamespace(path=SCENE), dep, boundary, summary, out)
    times["drawing"] = time.perf_counter() - t
    times["imports + drawing"] = times["plotting imports"] + times["drawing"]
    print("@@" + json.dumps(times))


def _as_run_surface(poly):
    """The .vtp read back as the surface a run hands to its pictures (coupling.surface.SurfaceMesh, the run's
    own, since 2026-12-16; its pyvista form before)."""
    try:
        from coupling.surface import SurfaceMesh
    except ImportError:
        return poly
    out = SurfaceMesh(poly.points, poly.faces)
    out.cell_data.update({k: poly.cell_data[k] for k in poly.cell_data})
    out.field_data.update({k: poly.field_data[k] for k in poly.field_data})
    return out


def baseline_tree(rev: str) -> Path:
    folder = Path(tempfile.mkdtemp(prefix="bench_pictures_base_"))
    archive = subprocess.run(["git", "archive", rev, "bouncestick", "tracking", "coupling"], cwd=ROOT,
                             capture_output=True, check=True).stdout
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(folder, filter="data")
    return folder


def run_child(tree: Path, results: Path) -> dict:
    out = tempfile.mkdtemp(prefix="bench_pictures_out_")
    env = dict(os.environ, PYTHONPATH=str(tree))
    t = time.perf_counter()
    p = subprocess.run([sys.executable, __file__, "--child", "--results", str(results), "--out", out],
                       capture_output=True, text=True, env=env, cwd=tree)
    if p.returncode:
        sys.exit(f"child failed ({p.returncode}):\n{p.stderr[-3000:]}")
    times = json.loads(next(x for x in p.stdout.splitlines() if x.startswith("@@"))[2:])
    times["process wall"] = time.perf_counter() - t
    return times


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", help="a run's output folder (default: run the shipped case first)")
    ap.add_argument("--baseline", default=BASELINE, help=f"git revision to compare with (default {BASELINE})")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(Path(args.results), Path(args.out))
        return
    results = Path(args.results) if args.results else Path(tempfile.mkdtemp(prefix="bench_pictures_run_"))
    if not args.results:
        subprocess.run([sys.executable, "-m", "bouncestick_cli", "run", str(SCENE), "--output", str(results),
                        "--quiet"], check=True, cwd=ROOT, env=dict(os.environ, PYTHONPATH=str(ROOT)))
    trees = {f"baseline {args.baseline}": baseline_tree(args.baseline), "this checkout": ROOT}
    rounds = {label: [] for label in trees}
    for _ in range(args.rounds):
        for label, tree in trees.items():
            rounds[label].append(run_child(tree, results))
    keys = list(next(iter(rounds.values()))[0])
    labels = list(trees)
    print(f"\npictures of {results}, {args.rounds} rounds alternating (median, seconds)")
    print(f"{'':<20}" + "".join(f"{lab:>24}" for lab in labels) + f"{'ratio per round':>30}")
    for k in keys:
        med = [sorted(r[k] for r in rounds[lab])[args.rounds // 2] for lab in labels]
        ratio = [a[k] / max(b[k], 1e-9) for a, b in zip(*rounds.values(), strict=True)]
        print(f"{k:<20}" + "".join(f"{m:>24.2f}" for m in med) + f"{', '.join(f'{x:.2f}' for x in ratio):>30}")


if __name__ == "__main__":
    main()
