"""Periodic boundaries against the peer: OpenFOAM's icoUncoupledKinematicParcelFoam and ``bouncestick run`` on the
pipeCyclic tutorial's flow (a 90-degree sector of a swirling water pipe, sides cyclicAMI: every particle that
reaches a side goes on in the other), the same parcels, alternating, whole process.

    cases/openfoam_tutorials/make_flows.sh pipeCyclic        # run/pipeCyclic (once)
    python cases/openfoam_tutorials/peer_pipeCyclic.py [--count 300] [--rounds 2] [--workdir DIR] [--reader vtk]

Both codes track quartz (2650 kg/m3) of 10, 100 and 500 um, `count` of each, started at the same random points
just inside the inlet (x = 0.02 m, r <= 0.45 m, |angle| <= 44 deg) at (1, 0, 0) m/s, for 40 s, in the frozen
converged field: drag sphereDrag (OpenFOAM) / schiller_naumann (ours, within ~4 % of it up to Re_p 10), no
gravity, analytical integration with u frozen over a step, maxCo / courant 0.3, cellPoint interpolation (ours
from the case folder: VTK's OpenFOAM reader's point values); walls stick, inlet and outlet let parcels escape,
side1/side2 periodic (OpenFOAM: cyclicAMI, ours: the same patches from constant/polyMesh/boundary). Printed:
capture (stuck / injected) per diameter with the difference in binomial standard errors, and the whole-process
wall time of each, OpenFOAM / bouncestick per round.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
FLOW = HERE / "run" / "pipeCyclic"
DIAMETERS = (10e-6, 100e-6, 500e-6)
RHO_P = 2650.0
END_TIME = 40.0
sys.path.insert(0, str(ROOT / "benchmarks"))

import foam_lagrangian as fl  # noqa: E402  (benchmarks/: the OpenFOAM side of every peer run)


def starts(count, seed):
    rng = np.random.default_rng(seed)
    r = 0.45 * np.sqrt(rng.uniform(0.0, 1.0, count))
    th = np.radians(rng.uniform(-44.0, 44.0, count))
    return np.column_stack([np.full(count, 0.02), r * np.sin(th), r * np.cos(th)])


def write_openfoam(case: Path, points):
    fl.copy_frozen_flow(FLOW, case)
    fl.write_system(case, END_TIME, 0.1)
    fl.write_constant(case, 1000.0, 1e-6)  # water, the tutorial's nu
    fl.write_cloud(case, DIAMETERS, points, (1.0, 0.0, 0.0), RHO_P, """            walls { type stick; }
            "(inlet|outlet)" { type escape; }
            "(side1|side2)" { type none; }  // none: left to the cyclicAMI patch, which carries the parcel over""",
                "walls")


def run_openfoam(case: Path):
    env = fl.of_env()
    wall, rss, _, log = fl.timed_process(["icoUncoupledKinematicParcelFoam", "-case", str(case)], env)
    (case / "log.icoUncoupledKinematicParcelFoam").write_text(log)
    stuck = fl.stuck_per_diameter(case, DIAMETERS)
    return wall, rss, stuck, log, fl.on_wall(case, env, DIAMETERS, within=1e-3)


def scene_text(points_file, count, out_dir, reader="case"):
    flow = FLOW if reader == "case" else next((FLOW / "VTK").glob("pipeCyclic_*.vtm"))
    boundaries = 'walls = ["walls"]\noutlets = ["outlet"]\ninlets = ["inlet"]'
    if reader == "vtk":  # the export carries no patch types
        boundaries += '\nperiodic = [{ patches = ["side1", "side2"], rotation_axis = [1.0, 0.0, 0.0] }]'
    return fl.peer_scene(f'file = "{flow}"', boundaries, DIAMETERS, count, points_file, (1.0, 0.0, 0.0), 1000.0, 1.0e-3,
                      END_TIME, 10_000_000, out_dir)


def run_ours(scene: Path, out: Path):
    wall, rss, _, _ = fl.timed_process([sys.executable, "-m", "bouncestick_cli", "run", str(scene), "--quiet"],
                                    dict(os.environ, PYTHONPATH=str(ROOT)))
    s = json.loads((out / "summary.json").read_text())
    return wall, rss, np.array([row["stuck"] for row in s["per_diameter"]]), s


def main(argv=None):
    args = fl.peer_arguments(__doc__, argv, count=300, seed=5,
                             reader_help="bouncestick reads the case folder (default) or its foamToVTK export (point "
                                         "values from OpenFOAM's own cell-to-point interpolation)")
    pts = starts(args.count, args.seed)
    work = fl.peer_workdir(FLOW, "pipeCyclic", args.workdir, pts)
    write_openfoam(work / "openfoam", pts)
    scene = work / "scene.toml"
    scene.write_text(scene_text(work / "starts.csv", args.count, work / "results", args.reader))
    run_ours(scene, work / "results")  # warm-up: kernels, the prepared mesh
    walls = {"openfoam": [], "bouncestick": []}
    for r, who in fl.alternating(args.rounds):
        if who == "openfoam":
            write_openfoam(work / "openfoam", pts)
            wall, rss, of_stuck, log, (of_wall, of_resting) = run_openfoam(work / "openfoam")
        else:
            wall, rss, our_stuck, summary = run_ours(scene, work / "results")
        walls[who].append(wall)
        print(f"round {r + 1}, {who:11s}: whole process {wall:6.2f} s, peak RSS {rss:5.0f} MB", flush=True)
    n = args.count
    print(f"\ncapture per diameter ({n} parcels each). OpenFOAM: stuck = its 'stick' fate (patchPostProcessing on "
          f"'walls'); on the wall = stuck, or still active but resting on the wall (its point parcels)")
    for i, (d, b) in enumerate(zip(DIAMETERS, our_stuck, strict=True)):
        pa, pw, pb = of_stuck[i] / n, of_wall[i] / n, b / n
        se = np.sqrt(max(pw * (1 - pw) + pb * (1 - pb), 1e-12) / n)
        print(f"  d = {d * 1e6:5.0f} um: OpenFOAM stuck {pa:.3f}, on the wall {pw:.3f} ({of_resting[i]} resting "
              f"active); bouncestick stuck {pb:.3f}; bouncestick - OpenFOAM on the wall {pb - pw:+.3f} = "
              f"{(pb - pw) / se:+.1f} standard errors")
    warned = log.count("Particle crossed between cyclicAMI patches")
    print(f"OpenFOAM warnings 'Particle crossed between cyclicAMI patches ... to a location outside of the mesh': "
          f"{warned}")
    lost = summary["fates"]["lost"]
    print(f"bouncestick fates {summary['fates']} (lost {lost}); notes: {summary['notes']}")
    ratio = [a / b for a, b in zip(walls["openfoam"], walls["bouncestick"], strict=True)]
    print("whole process OpenFOAM / bouncestick per round: " + ", ".join(f"{x:.2f}" for x in ratio))
    if not args.workdir:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
