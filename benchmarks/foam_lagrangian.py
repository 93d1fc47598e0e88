"""Both sides of the peer comparisons (benchmarks/bench_openfoam.py, cases/openfoam_tutorials/peer_pipeCyclic.py
and peer_squareBend.py): the dictionaries of an icoUncoupledKinematicParcelFoam run that tracks one-way parcels
through a frozen flow (as the solver's hopper tutorial: no equations are solved), the parcels' stick fates read
back from patchPostProcessing, the bouncestick scene of the same run (``peer_scene``), and a timer of either
process with its peak memory."""

from __future__ import annotations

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


def timed_process(cmd, env, marks=()):
    """Run cmd; returns (wall seconds, peak RSS MB, {mark: seconds after start of the first line containing it},
    stdout text); the CPU seconds (user + system, all threads) in timed_process.cpu."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env, bufsize=1)
    seen, lines = {}, []
    for line in p.stdout:
        lines.append(line)
        for m in marks:
            if m not in seen and line.startswith(m):
                seen[m] = time.perf_counter() - t0
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    timed_process.cpu = usage.ru_utime + usage.ru_stime
    p.returncode = os.waitstatus_to_exitcode(status)
    text = "".join(lines)
    if p.returncode:
        sys.exit(f"{cmd[0]} failed ({p.returncode}):\n{text[-4000:]}")
    return wall, usage.ru_maxrss / 1024.0, seen, text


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
    localInteraction patch list (every patch must be named), ``post_patches`` those whose hits patchPostProcessing
    records (what :func:`stuck_per_diameter` reads)."""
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
    patchInteractionModel localInteraction;
    localInteractionCoeffs
    {{
        patches
        (
{interactions}
        );
    }}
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
