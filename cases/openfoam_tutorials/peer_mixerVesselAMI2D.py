"""Against the peer across a rotor-stator AMI: OpenFOAM's icoUncoupledKinematicParcelFoam and ``bouncestick run`` on
the mixerVesselAMI2D tutorial's flow (3 072 hexahedra in two zones meshed apart, joined by a cyclicAMI; the rotor's
mesh as the moving mesh left it at t = 1 s, frozen), the same parcels, alternating, whole process: wall time and
peak memory of each, and where the parcels end. A check of the interface crossing against OpenFOAM's.

    cases/openfoam_tutorials/make_flows.sh mixerVesselAMI2D   # run/mixerVesselAMI2D (once, ~6 s; needs m4)
    python cases/openfoam_tutorials/peer_mixerVesselAMI2D.py [--count 200] [--rounds 2] [--workdir DIR] [--reader vtk]

Both codes track quartz (2650 kg/m3) of 10, 50 and 200 um, `count` of each, started at rest at the same random
points 25-95 mm from the axis (both zones: the rotor's reaches 60 mm), for 10 s, in the frozen field (rho 1000
kg/m3, nu 1e-5 m2/s, the tutorial's): sphereDrag (OpenFOAM) / schiller_naumann (ours), no gravity, analytical
integration with u frozen over a step, maxCo / courant 0.3, cellPoint interpolation (ours from the case folder);
the rotor's and the stator's walls stick (OpenFOAM: standardWallInteraction; its localInteraction must name the
AMI's patches too, and then takes them for walls: with a rebound entry there its parcels piled up outside the
interface, 324 of 381 active ones within 5 mm of it).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
FLOW = HERE / "run" / "mixerVesselAMI2D"
sys.path.insert(0, str(HERE.parents[1] / "benchmarks"))

import foam_lagrangian as fl  # noqa: E402  (benchmarks/: the OpenFOAM side of every peer run)


def starts(count, seed):
    """Random points of the annulus 25-95 mm (uniform in area) between the rotor's hub and blades' gaps and the
    ring, mid-depth; a point within 3 mm of a blade or a baffle (their lines at 0, 90, 180, 270 and 45, ... deg)
    is drawn again."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        r = np.sqrt(rng.uniform(0.025**2, 0.095**2))
        th = rng.uniform(0.0, 2 * np.pi)
        gap = min(abs(((th - c) + np.pi) % (np.pi / 2) - np.pi / 4) for c in (np.pi / 4, 0.0)) * r
        if gap > 0.003:
            out.append((r * np.cos(th), r * np.sin(th), 0.005))
    return np.array(out)


def main(argv=None):
    args = fl.peer_arguments(__doc__, argv)
    fl.stick_peer(FLOW, "mixerVesselAMI2D", diameters=(10e-6, 50e-6, 200e-6), points=starts(args.count, args.seed),
                  count=args.count, velocity=(0.0, 0.0, 0.0), end_time=10.0, delta_t=2e-3, rho=1000.0, nu=1e-5,
                  walls="(rotor|stator)", interactions=None,  # standardWallInteraction: the AMI left to tracking
                  rounds=args.rounds, workdir=args.workdir, reader=args.reader,
                  boundaries='walls = ["rotor", "stator"]')


if __name__ == "__main__":
    main()
