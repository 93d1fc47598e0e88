"""Against the peer on a large snapped mesh: OpenFOAM's icoUncoupledKinematicParcelFoam and ``bouncestick run`` on
the motorBike tutorial (snappyHexMesh with layers: 353 525 cells, 37 864 of them polyhedra, 68 wall patches of the
bike and the floor; potentialFoam's flow, 20 m/s along x, make_flows.sh motorBike), the same parcels, alternating,
whole process: wall time and peak memory of each, and where the parcels end.

    cases/openfoam_tutorials/make_flows.sh motorBike        # run/motorBike (once, ~4 min)
    python cases/openfoam_tutorials/peer_motorBike.py [--count 100] [--rounds 2] [--workdir DIR] [--reader vtk]

Both codes track quartz (2650 kg/m3) of 10, 50 and 200 um, `count` of each, started at the same random points
1 m upstream of the bike's front wheel (x = -1 m, |y| <= 0.5 m, 0.2 <= z <= 1.4 m) at (20, 0, 0) m/s, for 0.3 s,
in the frozen field (air: rho 1.2 kg/m3, nu 1.5e-5 m2/s as the tutorial's; no gravity): sphereDrag (OpenFOAM) /
schiller_naumann (ours), analytical integration with u frozen over a step, maxCo / courant 0.3, cellPoint
interpolation (ours from the case folder, or with --reader vtk from its foamToVTK export); the bike and the floor
stick, inlet and outlet let parcels escape, the tunnel's top and sides (the tutorial's slip patches) reflect them.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
FLOW = HERE / "run" / "motorBike"
sys.path.insert(0, str(HERE.parents[1] / "benchmarks"))

import foam_lagrangian as fl  # noqa: E402  (benchmarks/: the OpenFOAM side of every peer run)


def starts(count, seed):
    rng = np.random.default_rng(seed)
    return np.column_stack([np.full(count, -1.0), rng.uniform(-0.5, 0.5, count), rng.uniform(0.2, 1.4, count)])


def main(argv=None):
    args = fl.peer_arguments(__doc__, argv, count=100)
    fl.stick_peer(FLOW, "motorBike", diameters=(10e-6, 50e-6, 200e-6), points=starts(args.count, args.seed),
                  count=args.count, velocity=(20.0, 0.0, 0.0), end_time=0.3, delta_t=1e-3, rho=1.2, nu=1.5e-5,
                  walls="lowerWall|motorBike_.*", interactions="""            "(lowerWall|motorBike_.*)" { type stick; }
            "(inlet|outlet)" { type escape; }
            "(upperWall|frontAndBack)" { type rebound; e 1; mu 0; }""", rounds=args.rounds, workdir=args.workdir,
                  reader=args.reader, boundaries='outlets = ["outlet"]\ninlets = ["inlet"]\n'
                                                 'symmetry = ["frontAndBack", "upperWall"]')


if __name__ == "__main__":
    main()
