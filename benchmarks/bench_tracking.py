"""Tracker benchmark: particle-steps per second on a generated ~1e6-cell mesh, the share of time in
location (tet walk + wall tests), interpolation and integration, and the accuracy-cost trade of the
integration schemes.

    python benchmarks/bench_tracking.py                        # 1e6 tets, 1e5 particles, Courant 0.3
    python benchmarks/bench_tracking.py --cells 2e4 --particles 2e3 --steps 50   # small run
    python benchmarks/bench_tracking.py --accuracy             # error vs particle-steps/s per scheme

The mesh (a box split into Kuhn tetrahedra, or hexahedra with --cell-type hex) is generated here and
never written to disk.  The flow is a 3-D Taylor-Green cell, tangent to all six walls, 10 m/s in a
0.1 m box; particles are 10 um, 2500 kg/m3 (Stokes number ~0.08) with Schiller-Naumann drag, gravity and
restitution walls.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings

import numba
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from bouncestick import jit  # noqa: E402  (the run's kernels: numba's or the ahead-of-time module's)
from tracking import FlowField, Restitution, Tracker, meshgen  # noqa: E402
from tracking.forces import drag_tau  # noqa: E402
from tracking.locate import bary, walk  # noqa: E402
from tracking.mesh import VolumeMesh  # noqa: E402

KUHN = ((0, 1, 3, 7), (0, 3, 2, 7), (0, 2, 6, 7), (0, 6, 4, 7), (0, 4, 5, 7), (0, 5, 1, 7))


def box_mesh(n, size, cell_type):
    """Structured n^3 box of side `size`, as Kuhn tetrahedra (6 per brick) or hexahedra."""
    g = np.linspace(0.0, size, n + 1)
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    pts = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    i, j, k = np.meshgrid(np.arange(n), np.arange(n), np.arange(n), indexing="ij")
    i, j, k = i.ravel(), j.ravel(), k.ravel()

    def nid(a, b, c):
        return ((i + a) * (n + 1) + (j + b)) * (n + 1) + (k + c)

    corner = np.stack([nid(a, b, c) for c in (0, 1) for b in (0, 1) for a in (0, 1)], axis=1)
    if cell_type == "hex":
        conn = corner[:, [0, 1, 3, 2, 4, 5, 7, 6]]
        blocks = [("hexahedron", conn, np.arange(len(conn)))]
    else:
        conn = np.concatenate([corner[:, list(t)] for t in KUHN])
        blocks = [("tetra", conn, np.arange(len(conn)))]
    return VolumeMesh(pts, blocks, source=f"generated {cell_type} box n={n}")


def taylor_green(p, size, U0):
    x, y, z = (np.pi * p[:, q] / size for q in range(3))
    return U0 * np.column_stack([np.sin(x) * np.cos(y) * np.cos(z), np.cos(x) * np.sin(y) * np.cos(z),
                                 -2 * np.cos(x) * np.cos(y) * np.sin(z)])


# ---------------------------------------------------------------- isolated kernels for the breakdown
@numba.njit(parallel=True, cache=True)
def k_interp(X, tet, F, tets, U, reps, out):
    for p in numba.prange(X.shape[0]):
        lam = np.empty(4)
        G = np.empty((3, 3))
        acc = 0.0
        for _ in range(reps):
            k = tet[p]
            bary(F, k, X[p, 0], X[p, 1], X[p, 2], lam)
            for q in range(3):
                out[p, q] = (lam[0] * U[tets[k, 0], q] + lam[1] * U[tets[k, 1], q] + lam[2] * U[tets[k, 2], q]
                             + lam[3] * U[tets[k, 3], q])
                for m in range(3):
                    g = 0.0
                    for i in range(3):
                        g += (U[tets[k, i + 1], q] - U[tets[k, 0], q]) * F[k, 3 + 3 * i + m]
                    G[q, m] = g
            acc += G[0, 0]
        out[p, 0] += 0.0 * acc


@numba.njit(parallel=True, cache=True)
def k_integrate(V, Uf, d, rp, rho, mu, dt, reps, out):
    """Forces (Schiller-Naumann drag, gravity) and the two exponential updates of 'analytic2', written
    with scalars as in the push."""
    for p in numba.prange(V.shape[0]):
        v0, v1, v2 = V[p, 0], V[p, 1], V[p, 2]
        u0, u1, u2 = Uf[p, 0], Uf[p, 1], Uf[p, 2]
        h = dt[p]
        acc = 0.0
        for it in range(reps):
            uu0 = u0 + 1e-9 * it
            s = np.sqrt((uu0 - v0) ** 2 + (u1 - v1) ** 2 + (u2 - v2) ** 2)
            tau = drag_tau(2, d, rp, rho, mu, s, 1.0)
            e = -np.expm1(-h / tau)
            a2 = -9.81 * (1.0 - rho / rp)
            w0, w1, w2 = uu0, u1, u2 + a2 * tau
            D0 = w0 * h + (v0 - w0) * tau * e
            D1 = w1 * h + (v1 - w1) * tau * e
            D2 = w2 * h + (v2 - w2) * tau * e
            b0, b1, b2 = 0.01 * D0 / h, 0.01 * D1 / h, 0.01 * D2 / h
            x0 = (w0 - b0 * tau) * h + 0.5 * b0 * h * h + (v0 - w0 + b0 * tau) * tau * e
            x1 = (w1 - b1 * tau) * h + 0.5 * b1 * h * h + (v1 - w1 + b1 * tau) * tau * e
            x2 = (w2 - b2 * tau) * h + 0.5 * b2 * h * h + (v2 - w2 + b2 * tau) * tau * e
            acc += x0 + x1 + x2
        out[p, 0] = acc


@numba.njit(parallel=True, cache=True)
def k_walk(X, Dsp, tet, F, nbr, near, reps, out):
    for p in numba.prange(X.shape[0]):
        lam = np.empty(4)
        dl = np.empty(4)
        acc = 0
        for _ in range(reps):
            k2, s, bt, nr = walk(F, nbr, near, tet[p], X[p], Dsp[p], 1.0, lam, dl)
            acc += k2
        out[p] = acc


def run_throughput(args):
    jit.set_num_threads(args.threads)
    n = max(2, int(round((args.cells / (6 if args.cell_type == "tet" else 1)) ** (1 / 3))))
    size, U0 = 0.1, 10.0
    t0 = time.perf_counter()
    vm = box_mesh(n, size, args.cell_type)
    vm.point_data["U"] = taylor_green(vm.points, size, U0)
    flow = FlowField(vm, velocity="U", density=1.2, viscosity=1.8e-5)
    t_setup = time.perf_counter() - t0
    ntet, ncell = len(flow.mesh.tets), flow.n_cells
    print(f"mesh: {ncell} {args.cell_type} cells ({ntet} tets), built in {t_setup:.1f} s; "
          f"threads {jit.get_num_threads()}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        tr = Tracker(flow, patch_types={"unnamed": "wall"}, drag="schiller_naumann", gravity=(0, 0, -9.81),
                     scheme=args.scheme, courant=args.courant, default_wall_model=Restitution(0.8, 0.9),
                     max_steps=args.steps, record_impacts=False)
    rng = np.random.default_rng(0)
    npart = int(args.particles)
    X = rng.uniform(0.02 * size, 0.98 * size, (npart, 3))
    tr.run(X[:100], 10e-6, 2500.0)  # compile / warm up
    load0 = os.getloadavg()[0]
    t0, c0 = time.perf_counter(), time.process_time()
    res = tr.run(X, 10e-6, 2500.0)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    steps = res.stats["particle_steps"]
    push = wall - res.stats["wall_model_seconds"]
    print(f"run: {npart} particles x {args.steps} steps max, Courant {args.courant}, scheme {args.scheme}")
    print(f"  fates: {res.counts}")
    print(f"  {steps} particle-steps in {wall:.2f} s (push {push:.2f} s, wall models "
          f"{res.stats['wall_model_seconds']:.2f} s, {res.stats['batches']} batches)")
    print(f"  PARTICLE-STEPS/S: {steps / wall:.3e} overall, {steps / push:.3e} in the push")
    print(f"  CPU time {cpu:.2f} s on {jit.get_num_threads()} threads -> {steps / cpu:.3e} steps per CPU-second "
          f"(= {jit.get_num_threads() * steps / cpu:.3e} steps/s if the cores were free; load average "
          f"{load0:.2f} before, {os.getloadavg()[0]:.2f} after)")

    # ---- breakdown 1: cycle counters inside the fused push (a separate, profiled run of the same work)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        trp = Tracker(flow, patch_types={"unnamed": "wall"}, drag="schiller_naumann", gravity=(0, 0, -9.81),
                      scheme=args.scheme, courant=args.courant, default_wall_model=Restitution(0.8, 0.9),
                      max_steps=args.steps, record_impacts=False, profile=True)
    trp.run(X[:100], 10e-6, 2500.0)
    rp_ = trp.run(X, 10e-6, 2500.0)
    cyc = rp_.stats["cycles"]
    ctot = sum(cyc.values())
    print("  in-kernel share (cycle counters, profiled run): "
          + ", ".join(f"{k} {100 * v / ctot:.0f}% ({v / rp_.stats['particle_steps']:.0f} cycles/step)"
                      for k, v in cyc.items()))
    print("    interpolation = barycentric coordinates, velocity and gradient; integration = forces, time step,"
          " exponential update; location = tet walk, wall sweeps, reflections, events")

    # ---- breakdown 2 on the final states: the same work in isolated kernels
    act = res.fate == 0
    Xa = np.ascontiguousarray(res.position[act])
    Va = np.ascontiguousarray(res.velocity[act])
    ta = flow.locate(Xa)
    ok = ta >= 0
    Xa, Va, ta = Xa[ok], Va[ok], ta[ok]
    Uf = flow.velocity_at(Xa)
    spd = np.maximum(np.linalg.norm(Va, axis=1), np.linalg.norm(Uf, axis=1))
    dt = args.courant * flow.tet_L[ta] / np.maximum(spd, 1e-12)
    Dsp = np.ascontiguousarray(Va * dt[:, None])
    near = tr.walls.near_wall(flow.mesh.points, tr.rec_tets, 5e-6, flow.grid)
    reps = 20
    out3 = np.zeros((len(Xa), 3))
    outi = np.zeros(len(Xa), dtype=np.int64)
    k_interp(Xa[:10], ta[:10], flow.F, flow.mesh.tets, flow.U, 1, out3[:10])
    k_integrate(Va[:10], Uf[:10], 10e-6, 2500.0, 1.2, 1.8e-5, dt[:10], 1, out3[:10])
    k_walk(Xa[:10], Dsp[:10], ta[:10], flow.F, flow.mesh.nbr, near, 1, outi[:10])
    times = {}
    for name, fn in (("interpolation", lambda: k_interp(Xa, ta, flow.F, flow.mesh.tets, flow.U, reps, out3)),
                     ("integration", lambda: k_integrate(Va, Uf, 10e-6, 2500.0, 1.2, 1.8e-5, dt, reps, out3)),
                     ("location", lambda: k_walk(Xa, Dsp, ta, flow.F, flow.mesh.nbr, near, reps, outi))):
        c0 = time.process_time()
        fn()
        times[name] = (time.process_time() - c0) / (reps * len(Xa))
    tot = sum(times.values())
    per_step = cpu / max(steps, 1)
    print(f"  CPU time per particle-step: fused push {per_step * 1e9:.0f} ns; the same work in isolated kernels "
          + ", ".join(f"{k} {v * 1e9:.0f} ns ({100 * v / tot:.0f}%)" for k, v in times.items()))
    print(f"  (the rest of the fused step, {max(per_step - tot, 0) * 1e9:.0f} ns: time-step selection, wall "
          f"sweeps near walls, bookkeeping, cache misses and branch mispredictions that repeated isolated "
          f"kernels do not see)")


def run_accuracy(args):
    """Error at T vs particle-steps/s for each scheme in solid-body rotation (exact solution)."""
    jit.set_num_threads(args.threads)
    m = meshgen.annulus((16, 96, 1), r_in=0.2, r_out=1.0, height=0.1, jitter=0.06)
    m.point_data["U"] = np.column_stack([-m.points[:, 1], m.points[:, 0], 0 * m.points[:, 0]])
    flow = FlowField.from_meshio(m)
    rng = np.random.default_rng(1)
    npart = int(min(args.particles, 20000))
    th = rng.uniform(0, 2 * np.pi, npart)
    z0 = 0.5 * np.exp(1j * th)
    X = np.column_stack([z0.real, z0.imag, np.full(npart, 0.05)])
    d = 10e-6
    tau = rng.choice([0.01, 0.03, 0.1], npart)
    rho = 18 * 1.8e-5 * tau / d**2
    T = 3.0
    zT = np.empty(npart, complex)
    for t_ in np.unique(tau):
        s = np.roots([t_, 1.0, -1j])
        sel = tau == t_
        c = np.linalg.solve(np.array([[1, 1], s]), np.vstack([z0[sel], 1j * z0[sel]]))
        zT[sel] = c[0] * np.exp(s[0] * T) + c[1] * np.exp(s[1] * T)
    print(f"accuracy: solid-body rotation, {npart} particles, St = 0.01/0.03/0.1, T = 3 rad; "
          f"error = |x - x_exact| / |x_exact|")
    print(f"{'scheme':>10} {'courant':>8} {'tol':>7} {'steps/particle':>15} {'mean rel err':>13} "
          f"{'max rel err':>12} {'steps/s':>10}")
    patch = {"bottom": "symmetry", "top": "symmetry", "inner": "wall", "outer": "wall"}
    for scheme, cour, tol in [("analytic", 0.3, None), ("analytic", 0.1, None), ("analytic", 0.03, None),
                              ("analytic2", 0.3, None), ("analytic2", 0.1, None), ("analytic2", 0.03, None),
                              ("adaptive", 0.3, 1e-2), ("adaptive", 0.3, 1e-3), ("adaptive", 0.3, 1e-4)]:
        tr = Tracker(flow, patch_types=patch, slip_correction=False, scheme=scheme, courant=cour,
                     tol=tol or 1e-3, max_time=T, record_impacts=False)
        tr.run(X[:10], d, rho[:10])
        res = tr.run(X, d, rho)
        zs = res.position[:, 0] + 1j * res.position[:, 1]
        err = np.abs(zs - zT) / np.abs(zT)
        st = res.stats
        print(f"{scheme:>10} {cour:>8} {tol or '':>7} {st['particle_steps'] / npart:>15.1f} "
              f"{err.mean():>13.2e} {err.max():>12.2e} {st['steps_per_second']:>10.3e}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cells", type=float, default=1e6, help="target number of cells (default 1e6)")
    ap.add_argument("--particles", type=float, default=1e5)
    ap.add_argument("--steps", type=int, default=100, help="steps per particle")
    ap.add_argument("--courant", type=float, default=0.3)
    ap.add_argument("--scheme", default="analytic2", choices=["analytic", "analytic2", "adaptive"])
    ap.add_argument("--cell-type", default="tet", choices=["tet", "hex"])
    ap.add_argument("--threads", type=int, default=min(2, jit.max_threads()))
    ap.add_argument("--accuracy", action="store_true", help="run the scheme accuracy-cost study instead")
    args = ap.parse_args(argv)
    if args.accuracy:
        run_accuracy(args)
    else:
        run_throughput(args)


if __name__ == "__main__":
    main()
