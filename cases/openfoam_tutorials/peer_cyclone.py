"""Against the peer on a snapped mesh with swirl: OpenFOAM's icoUncoupledKinematicParcelFoam and ``bouncestick run``
on the cyclone flow of make_flows.sh (the tutorial lagrangian/MPPICFoam/cyclone's snappyHexMesh mesh, 30 819 cells:
hexahedra, prisms and polyhedra; a steady realizableKE simpleFoam flow, 10 m/s into the 0.2 m x 0.4 m inlet duct,
out through the vortex finder at the top), the same parcels, alternating, whole process: wall time and peak
memory of each, and where the parcels end.

    cases/openfoam_tutorials/make_flows.sh cyclone        # run/cyclone (once)
    python cases/openfoam_tutorials/peer_cyclone.py [--count 200] [--rounds 2] [--workdir DIR] [--reader vtk]

Both codes track quartz (2650 kg/m3) of 1, 3, 10 and 30 um, `count` of each, started at the same random points
just inside the inlet (x = 0.549 m, 0.26 <= y <= 0.44 m, 0.61 <= z <= 0.99 m) at (-10, 0, 0) m/s, for 1 s, in
the frozen field (air: rho 1.2 kg/m3, nu 1.568e-5 m2/s; the mean flow only, no turbulent dispersion):
sphereDrag (OpenFOAM) / schiller_naumann (ours), no gravity, analytical integration with u frozen over a step,
maxCo / courant 0.3, cellPoint interpolation (ours from the case folder, or with --reader vtk from its foamToVTK
export); walls stick, inlet and outlet let parcels escape. OpenFOAM's parcels are points: they stick when their
centre reaches the wall, ours when the sphere touches it.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
FLOW = HERE / "run" / "cyclone"
sys.path.insert(0, str(HERE.parents[1] / "benchmarks"))

import foam_lagrangian as fl  # noqa: E402  (benchmarks/: the OpenFOAM side of every peer run)


def starts(count, seed):
    rng = np.random.default_rng(seed)
    return np.column_stack([np.full(count, 0.549), rng.uniform(0.26, 0.44, count), rng.uniform(0.61, 0.99, count)])


def main(argv=None):
    args = fl.peer_arguments(__doc__, argv)
    fl.stick_peer(FLOW, "cyclone", diameters=(1e-6, 3e-6, 10e-6, 30e-6), points=starts(args.count, args.seed),
                  count=args.count, velocity=(-10.0, 0.0, 0.0), end_time=1.0, delta_t=1e-3, rho=1.2, nu=1.568e-5,
                  walls="walls", interactions="""            walls { type stick; }
            "(inlet|outlet)" { type escape; }""", rounds=args.rounds, workdir=args.workdir, reader=args.reader)


if __name__ == "__main__":
    main()
