"""How the deposit on the cyclone depends on the near-wall velocity and on the step (docs/tracking.md "Near-wall
velocity"): the fraction of quartz grains stuck and the tracking time, per near_wall_velocity, courant number and
integration scheme, on the cyclone flow of make_flows.sh.

    cases/openfoam_tutorials/make_flows.sh cyclone           # run/cyclone (once)
    python cases/openfoam_tutorials/study_near_wall.py [--count 200]

The set-up is peer_cyclone.py's: quartz (2650 kg/m3) of 1, 3, 10 and 30 um, `count` of each, started at random
points just inside the inlet at (-10, 0, 0) m/s, for 1 s, Schiller-Naumann drag without slip correction, no
gravity, stick walls.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from tracking import FlowField, Stick, Tracker

FLOW = Path(__file__).resolve().parent / "run" / "cyclone"
DIAMETERS = (1e-6, 3e-6, 10e-6, 30e-6)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--count", type=int, default=200)
    args = ap.parse_args(argv)
    flow = FlowField.from_file(FLOW, density=1.2, viscosity=1.88e-5)
    rng = np.random.default_rng(1)
    n = args.count
    X = np.column_stack([np.full(n, 0.549), rng.uniform(0.26, 0.44, n), rng.uniform(0.61, 0.99, n)])
    V = np.tile([-10.0, 0.0, 0.0], (n, 1))
    print(f"{'near_wall_velocity':>18} {'courant':>7} {'scheme':>9}   stuck for " + ", ".join(
        f"{d * 1e6:g}" for d in DIAMETERS) + " um   tracking [s]")
    for mode in ("linear", "quadratic"):
        for courant in (0.3, 0.1, 0.03):
            for scheme in ("analytic", "analytic2"):
                tr = Tracker(flow, patch_types={"inlet": "inlet", "outlet": "outlet"}, drag="schiller_naumann",
                             slip_correction=False, wall_models={"walls": Stick()}, max_time=1.0, courant=courant,
                             scheme=scheme, near_wall_velocity=mode)
                tr.run(X[:2], DIAMETERS[0], 2650.0, velocities=V[:2])  # compiled / loaded
                t0 = time.perf_counter()
                stuck = [tr.run(X, d, 2650.0, velocities=V).counts["stuck"] / n for d in DIAMETERS]
                print(f"{mode:>18} {courant:>7} {scheme:>9}   " + ", ".join(f"{s:.3f}" for s in stuck)
                      + f"   {time.perf_counter() - t0:.2f}", flush=True)


if __name__ == "__main__":
    main()
