"""Both sides of the peer comparisons (benchmarks/bench_openfoam.py, cases/openfoam_tutorials/peer_pipeCyclic.py,
peer_squareBend.py and peer_cyclone.py): the dictionaries of an icoUncoupledKinematicParcelFoam run that tracks
one-way parcels through a frozen flow (as the solver's hopper tutorial: no equations are solved), the parcels'
stick fates read back from patchPostProcessing, the bouncestick scene of the same run (``peer_scene``), a timer of
either process with its peak memory, and the whole alternating run of a tutorial with stick walls
(``stick_peer``)."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HEADER = """FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    location    "{loc}";
    object      {obj};
}}
"""


def foam(cls, loc, obj, body):
    return HEADER.format(cls=cls, loc=loc, obj=obj) + body


def of_env():
    env = dict(os.environ)
    env.setdefault("WM_PROJECT_DIR", "/usr/share/openfoam")
    return env


#: Run by ``python -S`` between a benchmark and the process it times: spawns the command, waits for it, and writes
#: "wall CPU maxrss_kB exit_code" to the file descriptor given. Why a launcher: Linux counts in a child's ru_maxrss
#: the memory of the process it was spawned from (the copy that exec replaces), so every process started by a
#: benchmark that holds 160 MB (numpy, pyvista, the cases it built) "peaked" at 160 MB or more, whatever it used.
#: The launcher's own ~10 MB is the floor now, the same for both codes.
_LAUNCHER = r"""
import os, sys, time
fd, cmd = int(sys.argv[1]), sys.argv[2:]
t = time.perf_counter()
pid = os.posix_spawnp(cmd[0], cmd, os.environ)
_, status, ru = os.wait4(pid, 0)
wall = time.perf_counter() - t
os.write(fd, f"{wall} {ru.ru_utime + ru.ru_stime} {ru.ru_maxrss} {os.waitstatus_to_exitcode(status)}".encode())
"""


def timed_process(cmd, env, marks=()):
    """Run cmd; returns (wall seconds, peak RSS MB, {mark: seconds after start of the first line containing it},
    stdout text); the CPU seconds (user + system, all threads) in timed_process.cpu. The wall time and peak
    memory are the process's own, taken by a small launcher (:data:`_LAUNCHER`)."""
    r, w = os.pipe()
    t0 = time.perf_counter()
    try:
        p = subprocess.Popen([sys.executable, "-S", "-c", _LAUNCHER, str(w), *map(str, cmd)], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, env=env, bufsize=1, pass_fds=(w,))
    finally:
        os.close(w)
    seen, lines = {}, []
    for line in p.stdout:
        lines.append(line)
        for m in marks:
            if m not in seen and line.startswith(m):
                seen[m] = time.perf_counter() - t0
    p.wait()
    with os.fdopen(r, "rb") as f:
        report = f.read().decode().split()
    text = "".join(lines)
    if p.returncode or len(report) != 4 or int(report[3]):
        sys.exit(f"{cmd[0]} failed ({report[3] if len(report) == 4 else p.returncode}):\n{text[-4000:]}")
    wall, cpu, rss_kb = float(report[0]), float(report[1]), float(report[2])
    timed_process.cpu = cpu
    return wall, rss_kb / 1024.0, seen, text


def peer_arguments(doc: str, argv=None, count=200, seed=1, reader_help=None):
    """The command line of a tutorial's peer script: --count (parcels per diameter), --rounds, --seed, --workdir,
    and --reader case|vtk (which of the tutorial's two forms bouncestick reads)."""
    import argparse

    ap = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--count", type=int, default=count, help=f"parcels per diameter (default {count})")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--seed", type=int, default=seed)
    ap.add_argument("--workdir", help="keep the cases here (default: a temporary folder, removed)")
    ap.add_argument("--reader", choices=["case", "vtk"], default="case",
                    help=reader_help or "bouncestick reads the case folder (default) or its foamToVTK export")
    return ap.parse_args(argv)


def alternating(rounds: int, first="openfoam", second="bouncestick"):
    """(round, who) for ``rounds`` rounds of the two codes, their order swapped each round, so that a drift of
    the machine's load hits both alike."""
    for r in range(rounds):
        for who in ((first, second) if r % 2 == 0 else (second, first)):
            yield r, who


def peer_workdir(flow: Path, tutorial: str, workdir, points) -> Path:
    """The folder of a peer run on the tutorial flow ``flow`` (``workdir``, or a new temporary one), with the start
    points in starts.csv; exits with what to do when the flow or OpenFOAM's parcel solver is missing."""
    import tempfile

    if not (flow / "constant" / "polyMesh").is_dir():
        sys.exit(f"{flow} not found: run cases/openfoam_tutorials/make_flows.sh {tutorial} first")
    if shutil.which("icoUncoupledKinematicParcelFoam") is None:
        sys.exit("icoUncoupledKinematicParcelFoam not found (apt-get install -y openfoam)")
    work = Path(workdir or tempfile.mkdtemp(prefix=f"peer_{tutorial}_"))
    work.mkdir(parents=True, exist_ok=True)
    np.savetxt(work / "starts.csv", points, delimiter=",", header="x,y,z", comments="")
    return work


def copy_frozen_flow(flow: Path, case: Path) -> None:
    """A fresh ``case`` with the mesh (constant/polyMesh) and the latest velocity (as 0/U) of the OpenFOAM case
    ``flow``: the frozen field a one-way parcel run reads."""
    if case.exists():
        shutil.rmtree(case)
    (case / "constant").mkdir(parents=True)
    shutil.copytree(flow / "constant" / "polyMesh", case / "constant" / "polyMesh")
    times = sorted((d for d in flow.iterdir() if d.is_dir() and re.fullmatch(r"[0-9.]+", d.name)),
                   key=lambda d: float(d.name))
    (case / "0").mkdir()
    shutil.copy(times[-1] / "U", case / "0" / "U")
    moved = times[-1] / "polyMesh" / "points"  # a moving mesh (mixerVesselAMI2D's rotor): the points at that time
    if moved.is_file():
        shutil.copy(moved, case / "constant" / "polyMesh" / "points")


def write_system(case: Path, end_time: float, delta_t: float) -> None:
    """system/: no schemes (nothing is solved), linear interpolation, a controlDict that writes once at the end."""
    (case / "system").mkdir(parents=True, exist_ok=True)
    schemes = "".join(f"{k}Schemes {{ default none; }}\n" for k in ("ddt", "grad", "div", "laplacian"))
    (case / "system" / "fvSchemes").write_text(foam("dictionary", "system", "fvSchemes", f"""
{schemes}interpolationSchemes {{ default linear; }}
"""))
    (case / "system" / "fvSolution").write_text(foam("dictionary", "system", "fvSolution", "\nsolvers { }\n"))
    (case / "system" / "controlDict").write_text(foam("dictionary", "system", "controlDict", f"""
application     icoUncoupledKinematicParcelFoam;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         {end_time};
deltaT          {delta_t};
writeControl    runTime;
writeInterval   {end_time};
purgeWrite      0;
writeFormat     binary;
writePrecision  10;
writeCompression off;
timeFormat      general;
timePrecision   6;
runTimeModifiable false;
"""))


def write_constant(case: Path, rho_inf: float, nu: float) -> None:
    """constant/: the fluid's density and kinematic viscosity, laminar, no gravity."""
    (case / "constant").mkdir(parents=True, exist_ok=True)
    (case / "constant" / "transportProperties").write_text(foam("dictionary", "constant", "transportProperties", f"""
rhoInf          {rho_inf:g};
transportModel  Newtonian;
nu              {nu:g};
"""))
    (case / "constant" / "turbulenceProperties").write_text(
        foam("dictionary", "constant", "turbulenceProperties", "\nsimulationType laminar;\n"))
    (case / "constant" / "g").write_text(foam("uniformDimensionedVectorField", "constant", "g", """
dimensions      [0 1 -2 0 0 0 0];
value           (0 0 0);
"""))


def write_cloud(case: Path, diameters, points, u0, rho_p: float, interactions: str, post_patches: str) -> None:
    """constant/kinematicCloudProperties: one parcel (of one particle) of each diameter at each point, started at
    ``u0`` at time 0; sphereDrag, analytical integration, maxCo 0.3, cellPoint velocity; ``interactions`` the
    localInteraction patch list (every patch must be named), or None: standardWallInteraction, every wall sticks
    (localInteraction must name an AMI's patches too and then takes them for walls: mixerVesselAMI2D's parcels
    piled up outside its interface, 324 of 381 active ones within 5 mm of it, with a rebound entry there);
    ``post_patches`` those whose hits patchPostProcessing records (what :func:`stuck_per_diameter` reads)."""
    body = "\n".join(f"({p[0]:.17g} {p[1]:.17g} {p[2]:.17g})" for p in points)
    (case / "constant" / "positions").write_text(
        foam("vectorField", "constant", "positions", f"\n{len(points)}\n(\n{body}\n)\n"))
    models = "\n".join(f"""        model{i}
        {{
            type            manualInjection;
            massTotal       0;
            parcelBasisType fixed;
            nParticle       1;
            SOI             0;
            positionsFile   "positions";
            U0              ({u0[0]:g} {u0[1]:g} {u0[2]:g});
            sizeDistribution
            {{
                type        fixedValue;
                fixedValueDistribution {{ value {d:g}; }}
            }}
        }}""" for i, d in enumerate(diameters))
    if interactions is None:
        interaction_model = "    patchInteractionModel standardWallInteraction;\n" \
                            "    standardWallInteractionCoeffs { type stick; }"
    else:
        interaction_model = ("    patchInteractionModel localInteraction;\n    localInteractionCoeffs\n    {\n"
                             f"        patches\n        (\n{interactions}\n        );\n    }}")
    (case / "constant" / "kinematicCloudProperties").write_text(
        foam("dictionary", "constant", "kinematicCloudProperties", f"""
solution
{{
    active          true;
    coupled         false;
    transient       yes;
    cellValueSourceCorrection off;
    maxCo           0.3;
    sourceTerms {{ schemes {{ }} }}
    interpolationSchemes
    {{
        rho             cell;
        U               cellPoint;
        mu              cell;
    }}
    integrationSchemes {{ U analytical; }}
}}

constantProperties
{{
    rho0            {rho_p};
    youngsModulus   7e10;
    poissonsRatio   0.17;
}}

subModels
{{
    particleForces {{ sphereDrag; }}
    injectionModels
    {{
{models}
    }}
    dispersionModel none;
{interaction_model}
    surfaceFilmModel none;
    stochasticCollisionModel none;
    collisionModel none;
}}

cloudFunctions
{{
    patchPostProcessing1
    {{
        type            patchPostProcessing;
        maxStoredParcels 100000000;
        patches         ({post_patches});
    }}
}}
"""))


def stuck_per_diameter(case: Path, diameters) -> np.ndarray:
    """The parcels of each diameter that patchPostProcessing recorded (a stick wall records each once)."""
    stuck = np.zeros(len(diameters), dtype=np.int64)
    for post in (case / "postProcessing").rglob("*.post"):
        lines = post.read_text().splitlines()
        head = [ln for ln in lines if ln.startswith("#")]
        cols = head[-1].lstrip("#").split() if head else []
        if "d" not in cols:
            continue
        d = np.array([float(ln.split()[cols.index("d")]) for ln in lines if ln.strip() and not ln.startswith("#")])
        for i, di in enumerate(diameters):
            stuck[i] += int(np.count_nonzero(np.isclose(d, di, rtol=1e-6)))
    return stuck


def peer_scene(flow: str, boundaries: str, diameters, count: int, points_file, velocity, rho: float, mu: float,
               max_time: float, max_steps: int, out_dir) -> str:
    """The bouncestick scene of a peer run: quartz of ``diameters`` started ``count`` times each from the points of
    ``points_file`` at ``velocity``, Schiller-Naumann drag without slip correction, stick walls, analytical
    integration at Courant 0.3 (OpenFOAM's maxCo), no pictures. ``flow``: the [flow] table's file (and any more)
    lines; ``boundaries``: the [boundaries] table's lines."""
    return f"""[flow]
{flow}
velocity = "U"
density = {rho!r}
viscosity = {mu!r}

[boundaries]
{boundaries}

[particles]
material = "quartz"
diameters = [{", ".join(repr(d) for d in diameters)}]
count = {count}
injection = {{ points_file = "{points_file}" }}
velocity = [{", ".join(repr(float(v)) for v in velocity)}]
seed = 1

[physics]
drag = "schiller_naumann"
slip_correction = false

[wall]
model = "stick"

[numerics]
max_time = {max_time!r}
courant = 0.3
integrator = "analytic"
max_steps = {max_steps}

[output]
directory = "{out_dir}"
picture = false
"""


def on_wall(case: Path, env, diameters, within: float, patch="walls"):
    """Per diameter, OpenFOAM's parcels that end on the wall patches (``patch``: a regular expression of their
    names): stuck (inactive), or still active with their centre within ``within`` of their diameter of them (zero-
    area faces, as on an axis, left out): (on the wall, of which active), from foamToVTK's export of the last time.
    OpenFOAM's parcels are points: one carried onto a wall by a velocity that vanishes there comes to rest on it
    without its centre crossing the face, and so without the 'stick' fate (peer_cyclone.py, peer_pipeCyclic.py)."""
    import pyvista as pv

    subprocess.run(["foamToVTK", "-case", str(case), "-latestTime"], capture_output=True, env=env, check=True)
    cloud = next((case / "VTK" / "lagrangian").rglob("*.vtp"))
    walls = [p for p in (case / "VTK").rglob("*.vtp") if "lagrangian" not in str(p) and re.fullmatch(patch, p.stem)]
    m = pv.read(cloud)
    w = pv.merge([pv.read(p) for p in walls]).extract_surface(algorithm=None).triangulate().compute_cell_sizes()
    w = w.extract_cells(np.flatnonzero(w.cell_data["Area"] > 1e-12)).extract_surface(algorithm="dataset_surface")
    dist = np.abs(pv.PolyData(np.asarray(m.points, float)).compute_implicit_distance(w)["implicit_distance"])
    d = np.asarray(m.point_data["d"], float)
    active = np.asarray(m.point_data["active"]) > 0
    there = ~active | (dist <= within * d)
    count = np.array([int(np.count_nonzero(there & np.isclose(d, di, rtol=1e-6))) for di in diameters])
    resting = np.array([int(np.count_nonzero(active & there & np.isclose(d, di, rtol=1e-6))) for di in diameters])
    return count, resting


def openfoam_fates(log: str, stuck) -> dict:
    """stuck / escaped / active from an OpenFOAM run's last cloud report (active = parcels in the system not
    stuck)."""
    in_system = int(re.findall(r"Current number of parcels\s*=\s*(\d+)", log)[-1])
    escaped = int(re.findall(r"Parcel fate: system.*?\n\s*-\s*escape\s*=\s*(\d+)", log, flags=re.S)[-1])
    return {"stuck": int(np.sum(stuck)), "escaped": escaped, "active": in_system - int(np.sum(stuck))}


def stick_peer(flow: Path, tutorial: str, *, diameters, points, count: int, velocity, end_time: float,
               delta_t: float, rho: float, nu: float, walls: str, interactions: str, rounds: int, workdir=None,
               reader="case", boundaries=None) -> dict:
    """One peer run with stick walls on the OpenFOAM case ``flow``: quartz of ``diameters`` from ``points``
    (``count`` per diameter) at ``velocity`` until ``end_time``, OpenFOAM (``interactions``: its localInteraction
    patch list, ``walls``: the wall patch whose hits it records, or a regular expression of several) and
    bouncestick (``boundaries``: the scene's [boundaries] lines, by default ``walls`` a wall, inlet and outlet;
    the case folder, or with
    ``reader="vtk"`` its foamToVTK export: ``flow``/VTK/<case>_<T>.vtm), alternating for ``rounds`` after a
    warm-up of ours; prints each round (whole process, peak RSS, stuck per diameter, fates), the ratios per round
    and the capture per diameter of both (OpenFOAM's stuck and touching: :func:`on_wall`) with their difference
    in binomial standard errors. Returns
    {"openfoam": [(wall, rss, stuck, fates)...], "bouncestick": [...]}. The folder is removed unless given."""
    work = peer_workdir(flow, tutorial, workdir, points)
    file = flow if reader == "case" else sorted((flow / "VTK").glob("*.vtm"))[-1]
    scene = work / "scene.toml"
    boundaries = boundaries or f'walls = ["{walls}"]\noutlets = ["outlet"]\ninlets = ["inlet"]'
    scene.write_text(peer_scene(f'file = "{file}"', boundaries, diameters, count, work / "starts.csv", velocity,
                                rho, rho * nu, end_time, 10_000_000, work / "results"))
    ours = [sys.executable, "-m", "bouncestick_cli", "run", str(scene), "--quiet"]
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1]))
    timed_process(ours, env)  # warm-up: kernels, the prepared mesh in the cache
    rows = {"openfoam": [], "bouncestick": []}
    for r, who in alternating(rounds):
        if who == "openfoam":
            case = work / "openfoam"
            copy_frozen_flow(flow, case)
            write_system(case, end_time, delta_t)
            write_constant(case, rho, nu)
            write_cloud(case, diameters, points, velocity, 2650.0, interactions,
                        f'"{walls}"' if re.search(r"[|.*()]", walls) else walls)  # (a quoted name: a regex)
            wall, rss, _, log = timed_process(["icoUncoupledKinematicParcelFoam", "-case", str(case)], of_env())
            stuck = stuck_per_diameter(case, diameters)
            fates = openfoam_fates(log, stuck)
        else:
            wall, rss, _, _ = timed_process(ours, env)
            summary = json.loads((work / "results" / "summary.json").read_text())
            stuck = np.array([row["stuck"] for row in summary["per_diameter"]])
            fates = {k: summary["fates"][k] for k in ("stuck", "escaped", "active", "lost")}
        rows[who].append((wall, rss, stuck, fates))
        print(f"round {r + 1}, {who:11s}: whole process {wall:6.2f} s, peak RSS {rss:5.0f} MB, stuck per "
              f"diameter {stuck.tolist()}, fates {fates}", flush=True)
    of, bs = rows["openfoam"], rows["bouncestick"]
    touching, resting = on_wall(work / "openfoam", of_env(), diameters, within=0.5, patch=walls)
    pairs = list(zip(of, bs, strict=True))
    print("whole process OpenFOAM / bouncestick per round: " + ", ".join(f"{a[0] / b[0]:.2f}" for a, b in pairs))
    print("peak RSS bouncestick / OpenFOAM per round: " + ", ".join(f"{b[1] / a[1]:.2f}" for a, b in pairs))
    print(f"capture ({count} per diameter): bouncestick stuck (the sphere touched the wall); OpenFOAM stuck (its "
          f"centre crossed a wall face) and touching (stuck, or active with its centre within its radius of the wall)")
    for i, d in enumerate(diameters):
        pa, pt, pb = of[-1][2][i] / count, touching[i] / count, bs[-1][2][i] / count
        se = np.sqrt(max(pt * (1 - pt) + pb * (1 - pb), 1e-12) / count)
        print(f"  d = {d * 1e6:6.1f} um: OpenFOAM stuck {pa:.3f}, touching {pt:.3f} ({resting[i]} active); "
              f"bouncestick {pb:.3f}; bouncestick - OpenFOAM touching {pb - pt:+.3f} = {(pb - pt) / se:+.1f} "
              f"standard errors")
    if not workdir:
        shutil.rmtree(work, ignore_errors=True)
    return rows
