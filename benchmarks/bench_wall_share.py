"""Is the wall model on a run's critical path?  Per batch of a run's tracking: the push (numba, all cores) and
the wall-model call that resolves the batch's contacts, each with its wall time, CPU time and CPU utilisation
(CPU seconds / (wall seconds x threads)).

    python benchmarks/bench_wall_share.py                                        # shipped cylinder, 2 000 per class
    python benchmarks/bench_wall_share.py --scene cases/cylinder_crossflow/scene_cold_quartz.toml
    python benchmarks/bench_wall_share.py --scene cases/openfoam_tutorials/squareBend_case.toml --count 600

The tracker pushes every active particle to its next wall contact (or its fate), then hands all the contacts of
that batch to the wall models at once (the DEM's batch kernel runs them in parallel), then pushes the rebounds
again (tracking/tracker.py).  While one runs the other waits; what that costs is the part of each phase in which
a core has nothing to do, i.e. 1 - utilisation, and the wall model's share of the tracking time.  The run is
tracked once to load the kernels, then timed (``--rounds`` times).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numba

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default=str(ROOT / "cases" / "cylinder_crossflow" / "scene.toml"))
    ap.add_argument("--count", type=int, default=2000, help="particles per diameter class")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()

    import tracking.tracker as tracker_module
    from coupling.engine import Engine, RunSpec
    from coupling.scene import load_scene

    engine = Engine(RunSpec(load_scene(Path(args.scene)), count=args.count))
    log = []
    push, resolve = tracker_module.K.push, tracker_module.Tracker._resolve

    def timed_push(*a):
        w, c = time.perf_counter(), time.process_time()
        push(*a)
        log.append(("push", len(a[0]), time.perf_counter() - w, time.process_time() - c))

    def timed_resolve(self, hit, *a):
        w, c = time.perf_counter(), time.process_time()
        resolve(self, hit, *a)
        log.append(("wall model", len(hit), time.perf_counter() - w, time.process_time() - c))

    tracker_module.K.push, tracker_module.Tracker._resolve = timed_push, timed_resolve
    threads = numba.get_num_threads()
    engine.track(0, engine.injector.n_blocks)  # loads the kernels
    print(f"scene {args.scene}: {engine.n} particles, {threads} numba threads, load average "
          f"{os.getloadavg()[0]:.1f}")
    for r in range(args.rounds):
        log.clear()
        w0, c0 = time.perf_counter(), time.process_time()
        engine.track(0, engine.injector.n_blocks)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        print(f"round {r + 1}: tracking {wall:.2f} s wall, {cpu:.2f} s CPU (utilisation {cpu / wall / threads:.2f})")
        for kind in ("push", "wall model"):
            rows = [x for x in log if x[0] == kind]
            w, c = sum(x[2] for x in rows), sum(x[3] for x in rows)
            print(f"  {kind:<10s} {len(rows)} calls, {sum(x[1] for x in rows):>7,d} particles/contacts, "
                  f"{w:6.3f} s wall ({w / wall:5.1%} of tracking), {c:6.3f} s CPU, utilisation "
                  f"{c / max(w, 1e-12) / threads:.2f}")
        for kind, n, w, c in log:
            print(f"    {kind:<10s} {n:>7,d}  {w:7.3f} s wall  {c:7.3f} s CPU")


if __name__ == "__main__":
    main()
