"""Against the peer on a 3-D hex tutorial mesh: OpenFOAM's icoUncoupledKinematicParcelFoam and ``bouncestick run``
on the squareBend tutorial's flow (112 000 hexahedra), the same parcels, alternating, whole process: wall time and
peak memory of each, and where the parcels end.

    cases/openfoam_tutorials/make_flows.sh squareBend        # run/squareBend (once)
    python cases/openfoam_tutorials/peer_squareBend.py [--count 200] [--rounds 2] [--workdir DIR]

Both codes track quartz (2650 kg/m3) of 1, 10 and 50 um, `count` of each, started at the same random points just
inside the inlet (x = -49 mm, 30 <= y <= 70 mm, |z| <= 20 mm) at (10, 0, 0) m/s, for 0.2 s, in the frozen converged
field (air: rho 1.2 kg/m3, nu 1.5e-5 m2/s): sphereDrag (OpenFOAM) / schiller_naumann (ours), no gravity,
analytical integration with u frozen over a step, maxCo / courant 0.3, cellPoint interpolation (ours from the
case folder); walls stick, inlet and outlet let parcels escape. Our peak memory is that of a cloud that crosses
the whole mesh: every tet record it enters is paged in (12 tets per hexahedron, 128 bytes each: 172 MB for
this mesh; docs/tracking.md).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
FLOW = HERE / "run" / "squareBend"
DIAMETERS = (1e-6, 10e-6, 50e-6)
END_TIME = 0.2
sys.path.insert(0, str(ROOT / "benchmarks"))

import foam_lagrangian as fl  # noqa: E402  (benchmarks/: the OpenFOAM side of every peer run)


def starts(count, seed):
    rng = np.random.default_rng(seed)
    return np.column_stack([np.full(count, -0.049), rng.uniform(0.03, 0.07, count), rng.uniform(-0.02, 0.02, count)])


def write_openfoam(case: Path, points):
    fl.copy_frozen_flow(FLOW, case)
    fl.write_system(case, END_TIME, 1e-4)
    fl.write_constant(case, 1.2, 1.5e-5)
    fl.write_cloud(case, DIAMETERS, points, (10.0, 0.0, 0.0), 2650.0, """            walls { type stick; }
            "(inlet|outlet)" { type escape; }""", "walls")


def openfoam_fates(log: str, stuck) -> dict:
    """stuck / escaped / active from the log's last cloud report (active = parcels in the system not stuck)."""
    in_system = int(re.findall(r"Current number of parcels\s*=\s*(\d+)", log)[-1])
    escaped = int(re.findall(r"Parcel fate: system.*?\n\s*-\s*escape\s*=\s*(\d+)", log, flags=re.S)[-1])
    return {"stuck": int(np.sum(stuck)), "escaped": escaped, "active": in_system - int(np.sum(stuck))}


def scene_text(points_file, count, out_dir):
    return fl.peer_scene(f'file = "{FLOW}"', 'walls = ["walls"]\noutlets = ["outlet"]\ninlets = ["inlet"]', DIAMETERS,
                      count, points_file, (10.0, 0.0, 0.0), 1.2, 1.8e-5, END_TIME, 10_000_000, out_dir)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--count", type=int, default=200, help="parcels per diameter (default 200)")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workdir", help="keep the cases here (default: a temporary folder, removed)")
    args = ap.parse_args(argv)
    pts = starts(args.count, args.seed)
    work = fl.peer_workdir(FLOW, "squareBend", args.workdir, pts)
    scene = work / "scene.toml"
    scene.write_text(scene_text(work / "starts.csv", args.count, work / "results"))
    ours = [sys.executable, "-m", "bouncestick_cli", "run", str(scene), "--quiet"]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    fl.timed_process(ours, env)  # warm-up: kernels, the prepared mesh in the cache
    rows = {"openfoam": [], "bouncestick": []}
    for r, who in fl.alternating(args.rounds):
        if who == "openfoam":
            write_openfoam(work / "openfoam", pts)
            wall, rss, _, log = fl.timed_process(["icoUncoupledKinematicParcelFoam", "-case", str(work / "openfoam")],
                                              fl.of_env())
            stuck = fl.stuck_per_diameter(work / "openfoam", DIAMETERS)
            fates = openfoam_fates(log, stuck)
        else:
            wall, rss, _, _ = fl.timed_process(ours, env)
            summary = json.loads((work / "results" / "summary.json").read_text())
            stuck = np.array([row["stuck"] for row in summary["per_diameter"]])
            fates = {k: summary["fates"][k] for k in ("stuck", "escaped", "active", "lost")}
        rows[who].append((wall, rss))
        print(f"round {r + 1}, {who:11s}: whole process {wall:6.2f} s, peak RSS {rss:5.0f} MB, stuck per "
              f"diameter {stuck.tolist()}, fates {fates}", flush=True)
    time_ratio = [a[0] / b[0] for a, b in zip(rows["openfoam"], rows["bouncestick"], strict=True)]
    rss_ratio = [b[1] / a[1] for a, b in zip(rows["openfoam"], rows["bouncestick"], strict=True)]
    print("whole process OpenFOAM / bouncestick per round: " + ", ".join(f"{x:.2f}" for x in time_ratio))
    print("peak RSS bouncestick / OpenFOAM per round: " + ", ".join(f"{x:.2f}" for x in rss_ratio))
    if not args.workdir:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
