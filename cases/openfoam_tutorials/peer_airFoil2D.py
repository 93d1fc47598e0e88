"""Against the peer on a 2-D RANS aerofoil: OpenFOAM's icoUncoupledKinematicParcelFoam and ``bouncestick run`` on
the airFoil2D tutorial's flow (simpleFoam, Spalart-Allmaras; 10 720 hexahedra one cell thick, the front and back
'empty'), the same parcels, alternating, whole process: wall time and peak memory of each, and where the parcels
end.

    cases/openfoam_tutorials/make_flows.sh airFoil2D        # run/airFoil2D (once, ~10 s)
    python cases/openfoam_tutorials/peer_airFoil2D.py [--count 200] [--rounds 2] [--workdir DIR] [--reader vtk]

Both codes track quartz (2650 kg/m3) of 0.1, 0.5, 1 and 2 mm, `count` of each, started at the same random points
on a line 12.5 m (0.36 chord) upstream of the leading edge (x = -30 m, |y| <= 8 m, the mid-plane z = 0.025 m) at
the free stream's (25.75, 3.62, 0) m/s, for 4 s (the gas passes the 35 m chord in ~1.4 s), in the frozen field
(air: rho 1.2 kg/m3, nu 1e-5 m2/s as the tutorial's; the mean flow only): sphereDrag (OpenFOAM) /
schiller_naumann (ours), no gravity, analytical integration with u frozen over a step, maxCo / courant 0.3,
cellPoint interpolation (ours from the case folder, or with --reader vtk from its foamToVTK export); the aerofoil
sticks, inlet and outlet (the far field) let parcels escape. At this chord only the large grains leave the
streamlines: Stokes numbers tau U / c (Stokes drag) 0.09, 2.3, 9 and 36.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
FLOW = HERE / "run" / "airFoil2D"
sys.path.insert(0, str(HERE.parents[1] / "benchmarks"))

import foam_lagrangian as fl  # noqa: E402  (benchmarks/: the OpenFOAM side of every peer run)


def starts(count, seed):
    rng = np.random.default_rng(seed)
    return np.column_stack([np.full(count, -30.0), rng.uniform(-8.0, 8.0, count), np.full(count, 0.025)])


def main(argv=None):
    args = fl.peer_arguments(__doc__, argv)
    fl.stick_peer(FLOW, "airFoil2D", diameters=(1e-4, 5e-4, 1e-3, 2e-3), points=starts(args.count, args.seed),
                  count=args.count, velocity=(25.75, 3.62, 0.0), end_time=4.0, delta_t=1e-2, rho=1.2, nu=1e-5,
                  walls="walls", interactions="""            walls { type stick; }
            "(inlet|outlet)" { type escape; }""", rounds=args.rounds, workdir=args.workdir, reader=args.reader)


if __name__ == "__main__":
    main()
