"""A streaming run's chunks: checkpointed on disk as they complete (:class:`Checkpoint`) and merged, in chunk
order, into the run's outputs (:class:`Merger`): impacts.h5 and trajectories.h5 are appended chunk by chunk,
the deposition map and the summary are accumulated. Nothing here grows with the particle count except the
files (docs/large_clouds.md).

A chunk is a dict of arrays (:meth:`coupling.engine.Engine.track`): 'start', 'n' (its global ids are
start ... start + n - 1), per particle 'fate', 'patch', 'face'; its impacts 'imp_<column>' sorted by
(particle, time); 'lost_*' for lost particles; 'traj_*' trajectory samples; 'model_stats'.

The merge is independent of how the cloud was chunked: integer tallies are exact, and the only float sums
(impact speed and angle per wall face) are added one impact at a time in global (particle, time) order, the
same order whatever the chunk size, worker count or resume.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import h5py
import numpy as np

from bouncestick.errors import InputError

from .outputs import IMPACT_UNITS


class Checkpoint:
    """Completed chunks of a run in its private working folder: ``checkpoint/chunk-NNNNNN.npz``, each written
    under a temporary name and renamed, so a chunk file is complete or absent; ``checkpoint/run.json`` says which
    run they belong to (scene text, count, seed, chunking, version). ``resume``: keep the chunks of the same
    run; a checkpoint of another run is an error (start afresh without --resume)."""

    def __init__(self, folder: Path, fingerprint: dict, resume: bool):
        self.folder = Path(folder) / "checkpoint"
        meta = self.folder / "run.json"
        self.resumed = 0
        if resume and meta.is_file():
            try:
                old = json.loads(meta.read_text())
            except (OSError, ValueError):
                old = None
            if old != fingerprint:
                differ = sorted(k for k in fingerprint if not isinstance(old, dict) or old.get(k) != fingerprint[k])
                where = str(Path(folder).parent)
                raise InputError(f"--resume: the checkpoint in {where!r} is of another run (different "
                                 f"{', '.join(differ)}); run without --resume to start afresh")
            self.resumed = len(list(self.folder.glob("chunk-*.npz")))
            return
        shutil.rmtree(self.folder, ignore_errors=True)
        self.folder.mkdir(parents=True)
        tmp = meta.with_suffix(".tmp")
        tmp.write_text(json.dumps(fingerprint, indent=1))
        os.replace(tmp, meta)

    def path(self, k: int) -> Path:
        return self.folder / f"chunk-{k:06d}.npz"

    def has(self, k: int) -> bool:
        return self.path(k).is_file()

    def save(self, k: int, chunk: dict) -> None:
        tmp = self.folder / f".chunk-{k:06d}.tmp"
        with open(tmp, "wb") as f:
            np.savez(f, **chunk)
        os.replace(tmp, self.path(k))

    def load(self, k: int) -> dict:
        with np.load(self.path(k)) as z:
            return {name: z[name] for name in z.files}


class Merger:
    """Folds chunks, in order, into impacts.h5 / trajectories.h5 in ``folder`` and into the tallies of the
    deposition map and the summary. ``keep``: also keep every per-particle array (RunResult.track)."""

    def __init__(self, folder: Path, engine, attrs: dict, keep: bool):
        from .run import boundary_surface

        flow = self.flow = engine.flow
        self.count = engine.injector.count
        self.diam = engine.injector.diam
        self.names = list(flow.patch_names)
        wall_ids = [self.names.index(p) for p in engine.walls]
        faces = np.flatnonzero(np.isin(flow.face_patch, wall_ids))
        self.surface = boundary_surface(flow, faces)
        self.face_index = np.full(flow.mesh.n_faces, -1, np.int64)
        self.face_index[faces] = np.arange(faces.size)
        rows, P, C = faces.size, len(self.names), self.diam.size
        self.impacts_f = np.zeros(rows, np.int64)
        self.speed_sum = np.zeros(rows)
        self.angle_sum = np.zeros(rows)
        self.stuck_fc = np.zeros((rows, C), np.int64)  # stuck particles per map row and diameter class
        self.fate_c = np.zeros((C, 4), np.int64)
        self.impacts_pc = np.zeros((P, C), np.int64)
        self.stuck_pc = np.zeros((P, C), np.int64)
        self.escaped_pc = np.zeros((P, C), np.int64)
        self.lost: list[tuple[str, list]] = []  # the first 20 lost particles (reason, position)
        self.model_stats = np.zeros(3)
        self.steps = 0
        self.chunks = 0
        self.n_impacts = 0
        self.kept: list[dict] | None = [] if keep else None
        self.h5 = h5py.File(folder / "impacts.h5", "w", rdcc_nbytes=0)  # whole chunks only (_Growing)
        for key, value in attrs.items():
            self.h5.attrs[key] = json.dumps(value) if isinstance(value, dict | list) else value
        self.h5.attrs["units"] = json.dumps(IMPACT_UNITS)
        g = self.h5.create_group("impacts")
        g.attrs["patch_names"] = np.array(self.names, dtype=h5py.string_dtype())
        from tracking.fates import ImpactLog

        from .engine import impact_table

        empty = impact_table(ImpactLog.concatenate([], flow.patch_names), [])
        self.impacts = {k: _Growing(g, k, np.asarray(empty[k]), unit) for k, unit in IMPACT_UNITS.items()}
        self.traj = None
        if engine.trajectories:
            self.traj = h5py.File(folder / "trajectories.h5", "w", rdcc_nbytes=0)
            t = self.traj.create_group("trajectories")
            self.traj_ds = {k: _Growing(t, k, np.zeros(shape, dtype), unit) for k, shape, dtype, unit in
                            (("particle", 0, np.int64, ""), ("time", 0, float, "s"), ("position", (0, 3), float, "m"),
                             ("diameter", 0, float, "m"))}

    def add(self, r: dict) -> None:
        n, C = int(r["n"]), self.diam.size
        ids = int(r["start"]) + np.arange(n)
        klass = ids // self.count
        fate, patch, face = r["fate"].astype(np.int64), r["patch"], r["face"]
        self.fate_c += np.bincount(klass * 4 + fate, minlength=C * 4).reshape(C, 4)
        P = len(self.names)
        for fate_id, table in ((1, self.stuck_pc), (2, self.escaped_pc)):
            sel = fate == fate_id
            table += np.bincount(patch[sel] * C + klass[sel], minlength=P * C).reshape(P, C)
        stuck = fate == 1
        rows = self.face_index[face[stuck]]
        ok = rows >= 0
        np.add.at(self.stuck_fc, (rows[ok], klass[stuck][ok]), 1)
        ipatch, iclass = r["imp_patch"], r["imp_particle"] // self.count
        self.impacts_pc += np.bincount(ipatch * C + iclass, minlength=P * C).reshape(P, C)
        rows = self.face_index[r["imp_face"]] if len(r["imp_face"]) else np.zeros(0, np.int64)
        ok = rows >= 0
        np.add.at(self.impacts_f, rows[ok], 1)
        np.add.at(self.speed_sum, rows[ok], r["imp_speed"][ok])  # one at a time, in global impact order
        np.add.at(self.angle_sum, rows[ok], r["imp_angle"][ok])
        for reason, pos in zip(r["lost_reason"][:20 - len(self.lost)], r["lost_position"], strict=False):
            self.lost.append((str(reason), pos.tolist()))
        self.model_stats += r["model_stats"]
        self.steps += int(r["steps_total"])
        self.n_impacts += len(r["imp_particle"])
        for k, ds in self.impacts.items():
            ds.append(r[f"imp_{k}"])
        if self.traj is not None and "traj_particle" in r:
            pid = r["traj_particle"]
            for k, v in (("particle", pid), ("time", r["traj_time"]), ("position", r["traj_position"]),
                         ("diameter", self.diam[pid // self.count])):
                self.traj_ds[k].append(v)
        if self.kept is not None:
            self.kept.append(r)
        self.chunks += 1


    def close(self) -> None:
        """Write the rows still held and close the files (again: nothing)."""
        for f, growing in ((self.h5, self.impacts), (self.traj, getattr(self, "traj_ds", {}))):
            if f is not None and f.id.valid:
                try:
                    for ds in growing.values():
                        ds.flush()
                finally:
                    f.close()

    def deposition(self, mass_flow_rate, class_mass):
        """The deposition map (PolyData) from the tallies."""
        from .deposition import deposition_from_sums

        injected_mass = float(self.count * class_mass.sum())
        return deposition_from_sums(self.surface, self.impacts_f, self.speed_sum, self.angle_sum,
                                    self.stuck_fc.sum(axis=1), self.stuck_fc @ class_mass, injected_mass,
                                    mass_flow_rate)


#: rows of one HDF5 chunk of the growing datasets, and of the most rows an appender holds before writing them
CHUNK_ROWS = 16384


class _Growing:
    """A dataset that grows along its first axis (chunked, gzip: the stored values are exact), written in whole
    chunks: appended rows are held until they fill CHUNK_ROWS and written chunk-aligned, the rest at
    :meth:`flush`. HDF5 then compresses each chunk once and never reads one back, so the file needs no chunk
    cache (it is opened with rdcc_nbytes=0). Writing each run chunk's few hundred rows straight into the
    dataset kept about one HDF5 chunk per dataset resident for every chunk filled (HDF5's chunk cache and the
    C heap): RSS grew ~13.5 MB per 65,536 impacts, with the cloud, not the run chunk (+55 MB in a 1e7-particle
    run). Held rows: at most CHUNK_ROWS per dataset (~3.4 MB for the 17 impact arrays)."""

    def __init__(self, group, name, empty: np.ndarray, unit: str):
        shape = empty.shape
        self.ds = group.create_dataset(name, shape=shape, maxshape=(None, *shape[1:]), dtype=empty.dtype,
                                       chunks=(CHUNK_ROWS, *shape[1:]), compression="gzip")
        self.ds.attrs["units"] = unit
        self.parts: list[np.ndarray] = []
        self.held = 0

    def append(self, values) -> None:
        values = np.array(values, dtype=self.ds.dtype)  # a copy: the caller's arrays may change
        if len(values) == 0:
            return
        self.parts.append(values)
        self.held += len(values)
        if self.held >= CHUNK_ROWS:
            self._write(self.held // CHUNK_ROWS * CHUNK_ROWS)

    def flush(self) -> None:
        if self.held:
            self._write(self.held)

    def _write(self, rows: int) -> None:
        held = np.concatenate(self.parts) if len(self.parts) > 1 else self.parts[0]
        n = self.ds.shape[0]
        self.ds.resize(n + rows, axis=0)
        self.ds[n:] = held[:rows]
        rest = held[rows:]
        self.parts = [rest] if len(rest) else []
        self.held = len(rest)
