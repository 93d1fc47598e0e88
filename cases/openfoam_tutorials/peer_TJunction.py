"""Against the peer on a branching duct: OpenFOAM's icoUncoupledKinematicParcelFoam and ``bouncestick run`` on the
TJunction tutorial's flow (3 875 hexahedra, frozen at its last time), the same parcels, alternating, whole
process: wall time and peak memory of each, and where the parcels end.

    cases/openfoam_tutorials/make_flows.sh TJunction         # run/TJunction (once, ~11 s)
    python cases/openfoam_tutorials/peer_TJunction.py [--count 200] [--rounds 2] [--workdir DIR] [--reader vtk]

Both codes track quartz (2650 kg/m3) of 5, 20 and 80 um, `count` of each, started at the same random points just
inside the inlet (x = 1 mm, |y| <= 8 mm, 2 <= z <= 18 mm) at (7.4, 0, 0) m/s (the inlet's mean velocity), for 0.5 s,
in the frozen field (rho 1.2 kg/m3, nu 1e-5 m2/s, the tutorial's): sphereDrag (OpenFOAM) / schiller_naumann
(ours), no gravity, analytical integration with u frozen over a step, maxCo / courant 0.3, cellPoint
interpolation (ours from the case folder); walls stick, the inlet and both outlets let parcels escape.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
FLOW = HERE / "run" / "TJunction"
sys.path.insert(0, str(HERE.parents[1] / "benchmarks"))

import foam_lagrangian as fl  # noqa: E402  (benchmarks/: the OpenFOAM side of every peer run)


def starts(count, seed):
    rng = np.random.default_rng(seed)
    return np.column_stack([np.full(count, 0.001), rng.uniform(-0.008, 0.008, count), rng.uniform(0.002, 0.018, count)])


def main(argv=None):
    args = fl.peer_arguments(__doc__, argv)
    fl.stick_peer(FLOW, "TJunction", diameters=(5e-6, 20e-6, 80e-6), points=starts(args.count, args.seed),
                  count=args.count, velocity=(7.4, 0.0, 0.0), end_time=0.5, delta_t=1e-4, rho=1.2, nu=1e-5,
                  walls="defaultFaces", interactions="""            defaultFaces { type stick; }
            "(inlet|outlet1|outlet2)" { type escape; }""", rounds=args.rounds, workdir=args.workdir,
                  reader=args.reader,
                  boundaries='walls = ["defaultFaces"]\noutlets = ["outlet1", "outlet2"]\ninlets = ["inlet"]')


if __name__ == "__main__":
    main()
