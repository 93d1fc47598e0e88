"""Physics-switch benchmark: the cost of each switch of issue 9 when on, as tracking throughput against all off,
on the same mesh and particles, as ratios in one run.

    python benchmarks/bench_physics.py                                  # 2e5 tets, 2e4 particles, 2 ms
    python benchmarks/bench_physics.py --cells 1e6 --particles 1e5      # the size of bench_tracking.py
    python benchmarks/bench_physics.py --configs off,drw                # a subset

Configurations (each one switch on, everything else as 'off'):
  off       Schiller-Naumann drag, gravity, restitution walls (bench_tracking.py's set-up)
  drw       + turbulent dispersion, discrete random walk ([physics] dispersion = "drw")
  crw       + turbulent dispersion, continuous random walk with near-wall statistics ("crw")
  heating   + gas temperature and particle heating (Ranz-Marshall; [flow] temperature)
  thermophoresis  + the Talbot et al. (1980) force in the gas temperature gradient ([physics] thermophoresis;
            it needs the gas temperature, so heating is on too)
  brownian  + Brownian motion (Li & Ahmadi 1992; [physics] brownian; at the gas temperature, so heating is on too)
  kinetic_mfp  + the slip correction at the local mean free path ([physics] mean_free_path = { law = "kinetic" };
            on the gas temperature, without heating the particles)
  near_wall_quadratic  + the wall-normal velocity ~ d^2 in the tets on the walls, and steps limited to courant of
            the way to the wall ([physics] near_wall_velocity = "quadratic")

The mesh and flow are bench_tracking.py's (Kuhn-split box, 3-D Taylor-Green cell, 10 m/s in a 0.1 m box, walls
all round, 10 um particles of 2500 kg/m3), with a RANS-like turbulence field added, k = 1.5 (0.1 |U|)^2 + 0.01
m2/s2 (10 % intensity), epsilon = C_mu^(3/4) k^(3/2) / l with l = 0.01 m, and a gas temperature T = 300 K +
10^4 K/m x (300-1300 K across the box, 10^4 K/m; particles start at 300 K, c_p 800 J/kg/K, k_p 1.4 W/m/K).
Each configuration runs
`--repeats` times, interleaved (off, drw, crw, heating, ..., off, ...), so that a change of machine load hits all of
them.  The table gives particle-steps per CPU-second (median, range) and the ratio to 'off'.  Runs are
time-limited (max_time = --time, the same physical time for every configuration) and the configurations take
different steps (the DRW ends a step at each eddy's end, the CRW resolves T_L), so the table gives both the cost
per particle-step and the cost per particle for the same physical time, each as a ratio to 'off'.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from bench_tracking import box_mesh, taylor_green  # noqa: E402

from bouncestick import jit  # noqa: E402  (the run's kernels: numba's or the ahead-of-time module's)
from tracking import FlowField, Restitution, Tracker  # noqa: E402
from tracking.gas import KineticMeanFreePath  # noqa: E402

HEAT_CAPACITY, T0, K_P = 800.0, 300.0, 1.4  # particles: J/kg/K, K at the start, W/m/K
#: configuration -> (extra Tracker keywords, extra run keywords)
CONFIGS = {
    "off": ({}, {}),
    "drw": ({"dispersion": "drw", "seed": 1}, {}),
    "crw": ({"dispersion": "crw", "seed": 1}, {}),
    "heating": ({"temperature": "T"}, {"temperatures": T0, "heat_capacity": HEAT_CAPACITY}),
    "thermophoresis": ({"temperature": "T", "thermophoresis": True, "particle_conductivity": K_P},
                       {"temperatures": T0, "heat_capacity": HEAT_CAPACITY}),
    "brownian": ({"temperature": "T", "brownian": True, "seed": 1},
                 {"temperatures": T0, "heat_capacity": HEAT_CAPACITY}),
    "kinetic_mfp": ({"mean_free_path": KineticMeanFreePath()}, {}),
    "near_wall_quadratic": ({"near_wall_velocity": "quadratic"}, {}),
}


def build_flow(cells: float, size: float = 0.1, u0: float = 10.0) -> FlowField:
    n = max(2, int(round((cells / 6) ** (1 / 3))))
    vm = box_mesh(n, size, "tet")
    U = taylor_green(vm.points, size, u0)
    vm.point_data["U"] = U
    k = 1.5 * (0.1 * np.linalg.norm(U, axis=1)) ** 2 + 0.01
    vm.point_data["k"] = k
    vm.point_data["epsilon"] = 0.09**0.75 * k**1.5 / 0.01
    vm.point_data["T"] = T0 + 1e4 * vm.points[:, 0]
    return FlowField(vm, velocity="U", density=1.2, viscosity=1.8e-5)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cells", type=float, default=2e5, help="target number of tets (default 2e5)")
    ap.add_argument("--particles", type=float, default=2e4)
    ap.add_argument("--time", type=float, default=2e-3, help="s of particle time per run (default 2 ms)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=min(2, jit.max_threads()))
    ap.add_argument("--configs", default=",".join(CONFIGS), help=f"comma list of {', '.join(CONFIGS)} "
                                                                "('off' is always run: the ratios' base)")
    args = ap.parse_args(argv)
    names = ["off", *[c for c in args.configs.split(",") if c and c != "off"]]
    unknown = [c for c in names if c not in CONFIGS]
    if unknown:
        ap.error(f"unknown configuration {unknown[0]!r}; choose from {', '.join(CONFIGS)}")
    jit.set_num_threads(args.threads)
    size = 0.1
    t0 = time.perf_counter()
    flow = build_flow(args.cells, size)
    print(f"mesh: {len(flow.mesh.tets)} tets, built in {time.perf_counter() - t0:.1f} s; threads "
          f"{jit.get_num_threads()}; {int(args.particles)} particles, {args.time * 1e3:g} ms each")
    trackers = {}
    for name in names:
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            trackers[name] = Tracker(flow, patch_types={"unnamed": "wall"}, drag="schiller_naumann",
                                     gravity=(0, 0, -9.81), default_wall_model=Restitution(0.8, 0.9),
                                     max_time=args.time, record_impacts=False, **CONFIGS[name][0])
        print(f"  set-up {name}: {time.perf_counter() - t0:.2f} s")
    rng = np.random.default_rng(0)
    X = rng.uniform(0.02 * size, 0.98 * size, (int(args.particles), 3))
    for name in names:  # compile / warm up
        trackers[name].run(X[:100], 10e-6, 2500.0, **CONFIGS[name][1])
    rate = {m: [] for m in names}
    per_particle = {m: [] for m in names}
    steps = {}
    load0 = os.getloadavg()[0]
    for _ in range(args.repeats):
        for name in names:
            c0 = time.process_time()
            res = trackers[name].run(X, 10e-6, 2500.0, **CONFIGS[name][1])
            cpu = time.process_time() - c0
            s = res.stats["particle_steps"]
            steps[name] = s / len(X)
            rate[name].append(s / cpu)
            per_particle[name].append(cpu / len(X))
    print(f"load average {load0:.2f} before, {os.getloadavg()[0]:.2f} after; CPU time (all threads)")
    print(f"{'config':>20} {'steps/particle':>15} {'steps/CPU-s (median, range)':>34} {'ratio':>6} "
          f"{'CPU us/particle':>16} {'ratio':>6}")
    base_r, base_p = np.median(rate["off"]), np.median(per_particle["off"])
    for name in names:
        r, pp = np.median(rate[name]), np.median(per_particle[name])
        print(f"{name:>20} {steps[name]:>15.1f} {r:>12.3e} ({min(rate[name]):.2e}-{max(rate[name]):.2e}) "
              f"{r / base_r:>6.2f} {pp * 1e6:>16.2f} {pp / base_p:>6.2f}")


if __name__ == "__main__":
    main()
