"""OpenFOAM's icoUncoupledKinematicParcelFoam against ``bouncestick run`` on the same frozen field and particles.

    python benchmarks/bench_openfoam.py                          # 2 000 and 20 000 parcels, 2 rounds
    python benchmarks/bench_openfoam.py --parcels 2000 --rounds 3 --workdir /tmp/bench_of   # keep the cases

The field is the shipped cylinder in cross-flow (cases/cylinder_crossflow: 20 992 hexahedra, one cell thick).
The OpenFOAM case is built here: the committed blockMeshDict gives the same mesh (its cells are matched to
export/flow.vtu's by their centres), 0/U holds flow.vtu's cell velocities with the case's boundary conditions
(inlet 15 m/s, no-slip cylinder, symmetry sides, empty front and back; zeroGradient outlet), laminar,
rhoInf 1.2 kg/m3, nu 1.5e-5 m2/s (mu 1.8e-5 Pa s), no gravity.  Both codes track the same parcels (one particle
each): quartz (2650 kg/m3) of 2, 3, 5 and 10 um, started at the same points just inside the inlet
(x = -0.05 m + 0.1 mm, |y| <= 10 mm, z = 0) at (15, 0, 0) m/s, until 0.05 s; the cylinder is a sticking wall,
inlet and outlet let parcels escape, the sides reflect them.

Physics on each side, as close as the two codes allow:

| | OpenFOAM v1912 | bouncestick |
|---|---|---|
| drag | sphereDrag: Cd Re = 24 (1 + Re^(2/3)/6) | schiller_naumann: 24 (1 + 0.15 Re^0.687), no slip correction |
| integration | analytical (u frozen over a step) | analytic (the same) |
| step | maxCo 0.3 (sub-cycles inside deltaT = 1 ms) | courant 0.3 |
| interpolation | cellPoint | cell values at the centres, the VTK reader's point values at the vertices |
| walls | localInteraction: cylinder stick, inlet/outlet escape | [wall] model = "stick" |

(OpenFOAM has no plain Stokes drag; the two laws differ by < 1 % at Re_p < 1 and ~4 % at Re_p = 10.)

Timed, alternating OpenFOAM and bouncestick round by round: the whole process (wall time, peak RSS from
wait4), and the loop each reports: OpenFOAM from its "Starting time loop" line to "End" (timestamps of its
output lines as they arrive), bouncestick the tracking (push and wall model: ``phase_times_s.tracking`` of the run's
summary.json).  Our whole process is the plain command a user types, ``bouncestick run SCENE --output DIR --quiet``
(``python -m bouncestick_cli``, the entry point's module: no wrapper, no profiler).
bouncestick runs warm, as after the README's install command: numba's kernels, the prepared mesh and the modules'
Python bytecode are cached (a first run is timed separately).
Capture (stuck / injected) per diameter is compared with its binomial standard error.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import foam_lagrangian as fl  # noqa: E402  (benchmarks/: the OpenFOAM side of every peer run)

CASE = ROOT / "cases" / "cylinder_crossflow"
DIAMETERS = (2e-6, 3e-6, 5e-6, 10e-6)
RHO_P = 2650.0  # quartz (bouncestick's materials library)
END_TIME = 0.05


def build_mesh(template: Path):
    """blockMesh of the cylinder case once; returns the permutation OpenFOAM cell -> flow.vtu cell."""
    import pyvista as pv
    from scipy.spatial import cKDTree

    fl.write_system(template, END_TIME, 1e-3)
    (template / "constant").mkdir(exist_ok=True)
    shutil.copy(CASE / "system" / "blockMeshDict", template / "system" / "blockMeshDict")
    log = subprocess.run(["blockMesh", "-case", str(template)], capture_output=True, text=True, env=fl.of_env())
    if log.returncode:
        sys.exit(f"blockMesh failed:\n{log.stdout[-2000:]}{log.stderr[-2000:]}")
    (template / "case.foam").touch()
    reader = pv.POpenFOAMReader(str(template / "case.foam"))
    reader.disable_all_patch_arrays()
    reader.enable_patch_array("internalMesh")
    mesh = reader.read()["internalMesh"]
    vtu = pv.read(CASE / "export" / "flow.vtu")
    dist, perm = cKDTree(np.asarray(vtu.cell_centers().points)).query(np.asarray(mesh.cell_centers().points))
    if mesh.n_cells != vtu.n_cells or dist.max() > 1e-7 or len(np.unique(perm)) != len(perm):
        sys.exit(f"the blockMesh mesh ({mesh.n_cells} cells) is not flow.vtu's ({vtu.n_cells}); max distance "
                 f"{dist.max():.3g} m")
    return perm, np.asarray(vtu.cell_data["U"], dtype=np.float64)


def write_case(case: Path, template: Path, perm, U, points):
    """An OpenFOAM case in ``case``: the template's mesh, the frozen field, the particles at ``points``."""
    if case.exists():
        shutil.rmtree(case)
    shutil.copytree(template, case, ignore=shutil.ignore_patterns("*.foam", "log.*"))
    (case / "0").mkdir(exist_ok=True)
    cells = U[perm]
    rows = "\n".join(f"({u[0]:.9g} {u[1]:.9g} {u[2]:.9g})" for u in cells)
    (case / "0" / "U").write_text(fl.foam("volVectorField", "0", "U", f"""
dimensions      [0 1 -1 0 0 0 0];
internalField   nonuniform List<vector>
{len(cells)}
(
{rows}
)
;
boundaryField
{{
    inlet        {{ type fixedValue; value uniform (15 0 0); }}
    outlet       {{ type zeroGradient; }}
    cylinder     {{ type noSlip; }}
    sides        {{ type symmetry; }}
    frontAndBack {{ type empty; }}
}}
"""))
    fl.write_constant(case, 1.2, 1.5e-5)
    fl.write_cloud(case, DIAMETERS, points, (15.0, 0.0, 0.0), RHO_P, """            cylinder { type stick; }
            "(inlet|outlet)" { type escape; }
            sides { type rebound; e 1; mu 0; }""", "cylinder")


def scene_text(points_file, count, out_dir):
    export = CASE / "export"
    patches = ", ".join(f'{n} = "{export / "patches" / (n + ".vtp")}"'
                        for n in ("inlet", "outlet", "cylinder", "sides", "frontAndBack"))
    return fl.peer_scene(f'file = "{export / "flow.vtu"}"\npatch_files = {{ {patches} }}',
                      'walls = ["cylinder"]\noutlets = ["outlet"]\ninlets = ["inlet"]\nsymmetry = ["sides", '
                      '"frontAndBack"]', DIAMETERS, count, points_file, (15.0, 0.0, 0.0), 1.2, 1.8e-5, END_TIME,
                      1_000_000, out_dir)


def run_openfoam(case: Path):
    wall, rss, seen, text = fl.timed_process(["icoUncoupledKinematicParcelFoam", "-case", str(case)], fl.of_env(),
                                          marks=("Starting time loop", "End"))
    (case / "log.icoUncoupledKinematicParcelFoam").write_text(text)
    loop = seen.get("End", wall) - seen.get("Starting time loop", 0.0)
    stuck = fl.stuck_per_diameter(case, DIAMETERS)
    total = re.findall(r"patch cylinder.*?\n\s*-\s*stick\s*=\s*(\d+)", text, flags=re.S)
    return {"wall": wall, "cpu": fl.timed_process.cpu, "rss": rss, "loop": loop, "stuck": stuck.tolist(),
            "stuck_total_log": int(total[-1]) if total else None}


KERNELS = {"aot": "ahead-of-time module", "jit": "numba"}


def run_ours(scene: Path, out: Path, cache_dir: Path, kernels: str = "aot"):
    env = dict(os.environ, BOUNCESTICK_CACHE_DIR=str(cache_dir), BOUNCESTICK_KERNELS=kernels)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    cmd = [sys.executable, "-m", "bouncestick_cli", "run", str(scene), "--output", str(out), "--quiet"]
    wall, rss, _, _ = fl.timed_process(cmd, env)
    summary = json.loads((out / "summary.json").read_text())
    if summary.get("kernels") != KERNELS[kernels]:
        sys.exit(f"bouncestick ran {summary.get('kernels')!r} kernels, not the {KERNELS[kernels]!r} asked for")
    stuck = [row["stuck"] for row in summary["per_diameter"]]
    return {"wall": wall, "cpu": fl.timed_process.cpu, "rss": rss, "loop": summary["phase_times_s"]["tracking"],
            "stuck": stuck, "fates": summary["fates"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--parcels", type=int, nargs="+", default=[2000, 20000], help="parcels in all (default 2000 20000)")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--workdir", help="keep the cases here (default: a temporary folder, removed)")
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--kernels", choices=sorted(KERNELS), default="aot",
                    help="ours on the ahead-of-time module `bouncestick compile` builds (default, as after the "
                         "README's install command) or on numba's cached kernels")
    args = ap.parse_args()
    if shutil.which("icoUncoupledKinematicParcelFoam") is None:
        sys.exit("icoUncoupledKinematicParcelFoam not found (OpenFOAM v1912: apt-get install -y openfoam)")
    work = Path(args.workdir or tempfile.mkdtemp(prefix="bench_openfoam_"))
    work.mkdir(parents=True, exist_ok=True)
    cache_dir = work / "bouncestick-cache"
    print(f"work folder {work}", flush=True)
    perm, U = build_mesh(work / "template")
    # as the README's install step: `bouncestick compile` (numba's cache, the ahead-of-time module in this cache
    # folder, the modules' bytecode)
    env = dict(os.environ, BOUNCESTICK_CACHE_DIR=str(cache_dir), BOUNCESTICK_KERNELS="jit")
    argv = [sys.executable, "-m", "bouncestick_cli", "compile"]
    argv += [] if args.kernels == "aot" else ["--no-ahead-of-time"]
    if subprocess.run(argv, env=env, stdout=subprocess.DEVNULL).returncode:
        sys.exit("bouncestick compile failed")
    rng = np.random.default_rng(args.seed)
    report = []
    for total in args.parcels:
        count = total // len(DIAMETERS)
        pts = np.column_stack([np.full(count, -0.05 + 1e-4), rng.uniform(-0.01, 0.01, count), np.zeros(count)])
        case = work / f"openfoam_{total}"
        write_case(case, work / "template", perm, U, pts)
        scene = work / f"scene_{total}.toml"
        starts = work / f"starts_{total}.csv"  # the same points, as a user with thousands of them gives them
        starts.write_text("x,y,z\n" + "".join(f"{p[0]!r},{p[1]!r},{p[2]!r}\n" for p in pts.tolist()))
        scene.write_text(scene_text(starts, count, work / f"results_{total}"))
        # warm-up: fills the prepared-mesh cache
        first = run_ours(scene, work / f"results_{total}", cache_dir, args.kernels)
        runs = {"openfoam": [], "bouncestick": []}
        for r, who in fl.alternating(args.rounds):
            res = run_openfoam(case) if who == "openfoam" else run_ours(scene, work / f"results_{total}", cache_dir,
                                                                               args.kernels)
            runs[who].append(res)
            print(f"  {total:>6} parcels, round {r + 1}, {who:<11}: whole {res['wall']:6.2f} s (CPU "
                  f"{res['cpu']:6.2f} s), loop "
                  f"{res['loop']:6.2f} s, peak RSS {res['rss']:5.0f} MB, stuck {res['stuck']}, load average "
                  f"{os.getloadavg()[0]:.1f}", flush=True)
        report.append((total, count, first, runs))
    print("\nratios from the same rounds (OpenFOAM / bouncestick for times, bouncestick / OpenFOAM for memory)")
    for total, count, first, runs in report:
        of, us = runs["openfoam"], runs["bouncestick"]
        whole = [a["wall"] / b["wall"] for a, b in zip(of, us, strict=True)]
        loop = [a["loop"] / b["loop"] for a, b in zip(of, us, strict=True)]
        mem = [b["rss"] / a["rss"] for a, b in zip(of, us, strict=True)]
        cpu = [a["cpu"] / b["cpu"] for a, b in zip(of, us, strict=True)]
        print(f"{total} parcels: whole process {', '.join(f'{x:.2f}' for x in whole)} (CPU time "
              f"{', '.join(f'{x:.2f}' for x in cpu)}); loop only "
              f"{', '.join(f'{x:.2f}' for x in loop)}; peak RSS {', '.join(f'{x:.2f}' for x in mem)}")
        print(f"   OpenFOAM whole {np.median([a['wall'] for a in of]):.2f} s (loop "
              f"{np.median([a['loop'] for a in of]):.2f} s, {np.median([a['rss'] for a in of]):.0f} MB); "
              f"bouncestick whole {np.median([b['wall'] for b in us]):.2f} s (tracking "
              f"{np.median([b['loop'] for b in us]):.2f} s, {np.median([b['rss'] for b in us]):.0f} MB); "
              f"bouncestick's warm-up run {first['wall']:.2f} s")
        a, b = np.array(of[-1]["stuck"], float), np.array(us[-1]["stuck"], float)
        for i, d in enumerate(DIAMETERS):
            pa, pb = a[i] / count, b[i] / count
            se = np.sqrt(max(pa * (1 - pa) + pb * (1 - pb), 1e-300) / count)
            print(f"   d = {d * 1e6:4.1f} um: capture OpenFOAM {pa:.4f}, bouncestick {pb:.4f}, difference "
                  f"{pb - pa:+.4f} = {(pb - pa) / se if se > 0 else 0.0:+.1f} standard errors")
    if not args.workdir:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
