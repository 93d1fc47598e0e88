"""Against the peer on a 3-D hex tutorial mesh: OpenFOAM's icoUncoupledKinematicParcelFoam and ``bouncestick run``
on the squareBend tutorial's flow (112 000 hexahedra), the same parcels, alternating, whole process: wall time and
peak memory of each, and where the parcels end.

    cases/openfoam_tutorials/make_flows.sh squareBend        # run/squareBend (once)
    python cases/openfoam_tutorials/peer_squareBend.py [--count 200] [--rounds 2] [--workdir DIR] [--reader vtk]

Both codes track quartz (2650 kg/m3) of 1, 10 and 50 um, `count` of each, started at the same random points just
inside the inlet (x = -49 mm, 30 <= y <= 70 mm, |z| <= 20 mm) at (10, 0, 0) m/s, for 0.2 s, in the frozen converged
field (air: rho 1.2 kg/m3, nu 1.5e-5 m2/s): sphereDrag (OpenFOAM) / schiller_naumann (ours), no gravity,
analytical integration with u frozen over a step, maxCo / courant 0.3, cellPoint interpolation (ours from the
case folder); walls stick, inlet and outlet let parcels escape. Our peak memory is that of a cloud that crosses
the whole mesh: every tet record it enters is paged in (12 tets per hexahedron, 128 bytes each: 172 MB for
this mesh; docs/tracking.md).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
FLOW = HERE / "run" / "squareBend"
sys.path.insert(0, str(HERE.parents[1] / "benchmarks"))

import foam_lagrangian as fl  # noqa: E402  (benchmarks/: the OpenFOAM side of every peer run)


def starts(count, seed):
    rng = np.random.default_rng(seed)
    return np.column_stack([np.full(count, -0.049), rng.uniform(0.03, 0.07, count), rng.uniform(-0.02, 0.02, count)])


def main(argv=None):
    args = fl.peer_arguments(__doc__, argv)
    fl.stick_peer(FLOW, "squareBend", diameters=(1e-6, 10e-6, 50e-6), points=starts(args.count, args.seed),
                  count=args.count, velocity=(10.0, 0.0, 0.0), end_time=0.2, delta_t=1e-4, rho=1.2, nu=1.5e-5,
                  walls="walls", interactions="""            walls { type stick; }
            "(inlet|outlet)" { type escape; }""", rounds=args.rounds, workdir=args.workdir, reader=args.reader)


if __name__ == "__main__":
    main()
