"""The tracking engine of a run: everything needed to track one chunk of the cloud (flow, wall models, tracker,
injector), built once per process, and :meth:`Engine.track` turning a chunk (a range of injection blocks)
into plain arrays: per-particle fates, the chunk's impacts sorted by (particle, time), trajectory samples.

A particle's start depends only on the seed and its index (:class:`coupling.injection.Injector`) and the
tracker treats particles independently (dispersion streams are named by the global particle id), so a chunk's
arrays do not depend on which other blocks share its chunk, on the chunk size or on the process that tracks
it: the in-process run and every Dask worker give the same numbers (docs/large_clouds.md).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

import numpy as np

from .injection import Injector

#: columns of the tracker's impact log kept beside impacts.h5's when the run keeps its full result
TRACKER_ONLY = ("wall_normal", "normal_speed")


@dataclass
class RunSpec:
    """What a process needs to build the engine: the validated scene and the run's options."""

    scene: object  # coupling.scene.Scene
    count: int | None = None
    seed: int | None = None
    keep: bool = False  # return full per-particle state (RunResult.track): small runs only
    threads: int | None = None  # numba threads in this process (Dask workers on one machine share its cores)

    @property
    def key(self) -> str:
        """Identifies the engine (a worker that already built it for this key reuses it)."""
        sc = self.scene
        text = sc.path.read_text() if sc.path.is_file() else ""
        doc = {"scene": str(sc.path), "text": text, "count": self.count, "seed": self.seed, "keep": self.keep,
               "flow": str(sc.flow["file"]), "output": {k: v for k, v in sc.output.items() if k != "directory"}}
        return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()[:20]


class Engine:
    """Flow, wall models, tracker and injector of a run. Building it validates everything that does not need
    the tracking: the flow file and patches, the wall models, the injection (a run builds it before it
    touches its output directory)."""

    def __init__(self, spec: RunSpec):
        from .checks import check_flow_arrays, check_temperature_ranges
        from .run import load_flow, make_tracker, make_wall_model, patch_types
        from .scene import SceneError

        if spec.threads:
            from bouncestick import jit

            jit.set_num_threads(spec.threads)
        self.spec = spec
        scene = self.scene = spec.scene
        flow = self.flow = load_flow(scene)
        check_flow_arrays(scene, flow)  # k, epsilon/omega, T: present and valid
        types = patch_types(scene, flow)
        self.types = flow.resolve_patch_types(types)
        self.walls = [p for p, k in self.types.items() if k == "wall"]
        max_speed = float(np.nanmax(np.linalg.norm(flow.U, axis=1))) if len(flow.U) else 100.0
        seed = scene.particles["seed"] if spec.seed is None else spec.seed
        self.models = {p: make_wall_model(scene.wall["patches"].get(p, scene.wall), scene, p, max_speed, seed)
                       for p in self.walls}
        for p in scene.wall["patches"]:
            if p not in self.walls:
                raise SceneError(f"[wall.patches.{p}] is not a wall patch; walls are {self.walls}")
        check_temperature_ranges(scene, flow, self.models)  # the DEM's temperature tables cover every impact
        self.tracker = make_tracker(scene, flow, types, self.models, seed)
        self.notes = (list(flow.notes) + flow.gas_notes + self.tracker.gas_notes  # how it was read, joined
                      + list(self.tracker.periodic_notes) + list(self.tracker.frame_notes))
        self.injector = Injector(flow, scene.particles, spec.count, spec.seed, self.types)
        material = scene.library.material(scene.particles["material"])
        self.rho_p = material.density
        self.heat_capacity = material.heat_capacity if self.tracker.temperature is not None else None
        out, t_end = scene.output, scene.numerics["max_time"]
        self.trajectories = bool(out["trajectories"])
        interval = out["trajectory_interval"] or t_end / 200
        self.sample_times = np.append(np.arange(interval, t_end, interval), t_end)
        self.t_end = t_end

    @property
    def n(self) -> int:
        return self.injector.n

    @property
    def class_mass(self) -> np.ndarray:
        """Mass of one particle of each diameter class [kg]."""
        return self.rho_p * np.pi / 6 * self.injector.diam**3

    def chunks(self, chunk_size: int) -> list[tuple[int, int]]:
        """The run's chunks as ranges of blocks [b0, b1): whole blocks, each chunk at most ``chunk_size``
        particles unless one block is larger."""
        inj = self.injector
        out, start, size = [], 0, 0
        for b in range(inj.n_blocks):
            _, lo, hi, _ = inj.block_range(b)
            if size and size + (hi - lo) > chunk_size:
                out.append((start, b))
                start, size = b, 0
            size += hi - lo
        out.append((start, inj.n_blocks))
        return out

    # ------------------------------------------------------------------
    def track(self, b0: int, b1: int) -> dict:
        """Track blocks [b0, b1) to max_time: the chunk's arrays (see :mod:`coupling.chunks`)."""
        from tracking.dispersion import DispersionState
        from tracking.fates import ACTIVE, ImpactLog

        inj = self.injector
        parts = [inj.block(b) for b in range(b0, b1)]
        pos, vel, diam, klass, ids = (np.concatenate([p[i] for p in parts]) for i in range(5))
        n = len(ids)
        tr = self.tracker
        st = {"pos": pos.copy(), "vel": vel.copy(), "t": np.zeros(n),
              "spin": np.zeros((n, 3)) if tr.spin_on else None, "temp": None}
        if tr.temperature is not None:  # particle temperature: injection value or the gas temperature there
            t_in = self.scene.particles["temperature"]
            temp0 = np.full(n, t_in, dtype=float) if t_in is not None else tr.gas_temperature_at(pos)
            temp0[~np.isfinite(temp0)] = 1.0  # outside the mesh: lost at injection, never used
            st["temp"] = temp0
        disp = DispersionState.fresh(n) if tr.dispersion is not None else None
        fate = np.full(n, ACTIVE, np.int8)
        patch = np.full(n, -1, np.int64)
        face = np.full(n, -1, np.int64)
        steps = np.zeros(n, np.int64)
        reasons = np.array([""] * n, dtype=object)
        before = {p: (m.impacts_resolved, m.seconds, m.out_of_range) for p, m in self.models.items()}
        logs, samples = [], []
        fields = ("particle", "time", "position", "face", "patch", "diameter", "velocity", "wall_normal", "speed",
                  "normal_speed", "angle", "stuck")
        # trajectories: the first trajectory_particles of each class, tracked in slices ending at the sample
        # times; every other particle in one call (slicing costs a tracker call per sample time)
        sampled = np.zeros(n, bool)
        if self.trajectories:
            sampled = ids - klass * inj.count < self.scene.output["trajectory_particles"]
        groups = [(np.flatnonzero(~sampled), np.array([self.t_end])), (np.flatnonzero(sampled), self.sample_times)]
        for local, times in groups:
            if local.size == 0:
                continue
            done = np.zeros(n, bool)
            if times.size > 1:
                samples.append((np.zeros(local.size), ids[local], pos[local].copy()))
            for t_end in times:
                live = local[~done[local]]
                if live.size == 0:
                    break
                gid = ids[live]
                for m in self.models.values():
                    m.particle_map = gid
                res = tr.run(st["pos"][live], diam[live], self.rho_p, velocities=st["vel"][live],
                             spins=None if st["spin"] is None else st["spin"][live], times=st["t"][live],
                             max_time=t_end, ids=gid, dispersion_state=None if disp is None else disp.take(live),
                             temperatures=None if st["temp"] is None else st["temp"][live],
                             heat_capacity=self.heat_capacity)
                if disp is not None:
                    disp.put(live, res.dispersion_state)
                log = {k: getattr(res.impacts, k) for k in fields}
                log["particle"] = gid[log["particle"]]
                logs.append(log)
                steps[live] += res.steps
                st["pos"][live], st["vel"][live], st["t"][live] = res.position, res.velocity, res.time
                if st["spin"] is not None and res.spin is not None:
                    st["spin"][live] = res.spin
                if st["temp"] is not None:
                    st["temp"][live] = res.temperature
                finished = (res.fate != ACTIVE) | (res.time < t_end * (1 - 1e-12))  # fate, or its step limit
                fate[live], patch[live], face[live], reasons[live] = res.fate, res.patch, res.face, res.lost_reason
                done[live[finished]] = True
                if times.size > 1:
                    samples.append((st["t"][live].copy(), gid, st["pos"][live].copy()))
        for m in self.models.values():
            m.particle_map = None
        imp = ImpactLog.concatenate(logs, self.flow.patch_names)
        table = impact_table(imp, [m.drain() for m in self.models.values()])
        order = np.lexsort((table["time"], table["particle"]))  # stable: a chunk's impacts in global order
        out = {"start": np.int64(ids[0]), "n": np.int64(n), "fate": fate, "patch": patch, "face": face,
               "steps_total": np.int64(steps.sum())}
        out.update({f"imp_{k}": np.asarray(v)[order] for k, v in table.items()})
        lost = np.flatnonzero(fate == 3)
        out["lost_index"] = lost
        out["lost_reason"] = np.array([str(r) for r in reasons[lost]], dtype=str)
        out["lost_position"] = st["pos"][lost]
        if samples:
            pid = np.concatenate([s[1] for s in samples])
            t = np.concatenate([s[0] for s in samples])
            xyz = np.concatenate([s[2] for s in samples])
            so = np.lexsort((t, pid))
            out.update(traj_particle=pid[so], traj_time=t[so], traj_position=xyz[so])
        stats = np.array([[m.impacts_resolved - before[p][0], m.seconds - before[p][1],
                           m.out_of_range - before[p][2]] for p, m in self.models.items()]).reshape(-1, 3)
        out["model_stats"] = stats.sum(axis=0)  # impacts resolved, seconds in the wall models, out of range
        if self.spec.keep:
            out.update(position=st["pos"], velocity=st["vel"], time=st["t"], steps=steps)
            if st["spin"] is not None:
                out["spin"] = st["spin"]
            if st["temp"] is not None:
                out["temperature"] = st["temp"]
            out["lost_reason_all"] = np.array([str(r) for r in reasons], dtype=str)
            for k in TRACKER_ONLY:
                out[f"trk_{k}"] = np.asarray(getattr(imp, k))[order]  # the table keeps the log's row order
        return out


def impact_table(imp, wall_logs) -> dict:
    """The tracker's impact log joined with the wall models' logs (CoR_n, CoR_t, spin before and after).

    Joined on (particle, time, occurrence): a chunk's tracker log and the models' logs list the same
    impacts; we sort both the same way. Rows in the tracker log's order."""
    wl = {k: np.concatenate([w[k] for w in wall_logs]) for k in wall_logs[0]} if wall_logs else None
    n = len(imp)
    table = {"particle": np.asarray(imp.particle, np.int64), "time": imp.time, "position": imp.position,
             "face": imp.face, "patch": imp.patch, "diameter": imp.diameter, "speed": imp.speed, "angle": imp.angle,
             "stuck": imp.stuck, "cor_n": np.full(n, np.nan), "cor_t": np.full(n, np.nan),
             "spin_in": np.zeros((n, 3)), "spin_out": np.zeros((n, 3)), "velocity_in": np.asarray(imp.velocity),
             "velocity_out": np.full((n, 3), np.nan), "temperature": np.full(n, np.nan),
             "wall_temperature": np.full(n, np.nan)}
    if wl is None or n == 0:
        return table
    if len(wl["particle"]) != n:
        raise RuntimeError(f"wall models resolved {len(wl['particle'])} impacts, the tracker logged {n}")
    a = np.lexsort((imp.time, imp.particle))
    key_b = wl["particle"]
    b = np.lexsort((wl["time"], key_b))
    if not (np.array_equal(imp.particle[a], key_b[b]) and np.array_equal(imp.time[a], wl["time"][b])):
        raise RuntimeError("could not match the wall models' impacts to the tracker's impact log")
    for k in ("cor_n", "cor_t", "spin_in", "spin_out", "velocity_out", "temperature", "wall_temperature"):
        table[k][a] = wl[k][b]
    return table
