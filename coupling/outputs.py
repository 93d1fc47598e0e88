"""HDF5 logs of a run: impacts.h5 (one row per wall impact) and trajectories."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

IMPACT_UNITS = {"particle": "", "time": "s", "position": "m", "face": "", "patch": "", "diameter": "m",
                "speed": "m/s", "angle": "deg from wall plane", "stuck": "", "cor_n": "", "cor_t": "",
                "spin_in": "rad/s", "spin_out": "rad/s", "velocity_in": "m/s", "velocity_out": "m/s",
                "temperature": "K", "wall_temperature": "K"}


def write_impacts_h5(path: Path, table: dict, patch_names, attrs: dict | None = None) -> None:
    """Group 'impacts' with one dataset per column (units in each dataset's 'units' attribute).

    ``attrs`` become root attributes (strings, numbers; dicts are stored as JSON text); the root also gets
    'units', a JSON table of every column's unit. velocity_in is the particle velocity at contact,
    velocity_out the rebound velocity (0 where the particle stuck), both in the global frame.
    """
    import json

    with h5py.File(path, "w") as f:
        for key, value in (attrs or {}).items():
            f.attrs[key] = json.dumps(value) if isinstance(value, dict | list) else value
        f.attrs["units"] = json.dumps(IMPACT_UNITS)
        g = f.create_group("impacts")
        g.attrs["patch_names"] = np.array(list(patch_names), dtype=h5py.string_dtype())
        for k, unit in IMPACT_UNITS.items():
            ds = g.create_dataset(k, data=np.asarray(table[k]), compression="gzip" if len(table[k]) > 1000 else None)
            ds.attrs["units"] = unit


def read_impacts_h5(path) -> dict:
    with h5py.File(path, "r") as f:
        g = f["impacts"]
        out = {k: g[k][()] for k in g}
        out["patch_names"] = [s.decode() if isinstance(s, bytes) else str(s) for s in g.attrs["patch_names"]]
    return out


def write_trajectories(out: Path, samples, diameters, patch_names) -> None:
    """trajectories.h5 (one row per sample: particle, time, position) and trajectories.vtp (one polyline per
    particle, point data time and diameter). ``samples`` is a list of (times, particle ids, positions)."""
    pid = np.concatenate([s[1] for s in samples])
    t = np.concatenate([s[0] for s in samples])
    xyz = np.concatenate([s[2] for s in samples])
    order = np.lexsort((t, pid))
    pid, t, xyz = pid[order], t[order], xyz[order]
    with h5py.File(out / "trajectories.h5", "w") as f:
        g = f.create_group("trajectories")
        for name, data, unit in (("particle", pid, ""), ("time", t, "s"), ("position", xyz, "m"),
                                 ("diameter", np.asarray(diameters)[pid], "m")):
            g.create_dataset(name, data=data, compression="gzip").attrs["units"] = unit
    write_trajectory_lines(out / "trajectories.vtp", pid, t, xyz, np.asarray(diameters)[pid])


def write_trajectory_lines(path: Path, pid, t, xyz, diameter, periodic=None) -> None:
    """trajectories.vtp: one polyline per particle from samples sorted by (particle, time), broken where the
    particle went through a periodic pair between two samples (``periodic``: the tracker's rows Q | t,
    tracking/periodic.py): a sample is taken to be across a seam from the one before when it lies nearer that
    one's periodic image than that one itself, and the line is not drawn across the passage."""
    from .surface import SurfaceMesh

    xyz = np.asarray(xyz, float).reshape(-1, 3)
    new = np.r_[True, pid[1:] != pid[:-1]] if len(pid) else np.zeros(0, bool)
    if periodic is not None and len(periodic) and len(pid) > 1:
        a, b = xyz[:-1], xyz[1:]
        direct = np.linalg.norm(b - a, axis=1)
        image = np.min([np.linalg.norm(b - (a @ row[:9].reshape(3, 3).T + row[9:12]), axis=1) for row in periodic],
                       axis=0)
        new[1:] |= image < direct
    starts = np.flatnonzero(new)
    ends = np.r_[starts[1:], len(pid)]
    lines = np.concatenate([np.r_[e - s, np.arange(s, e)] for s, e in zip(starts, ends, strict=True)]) \
        if len(starts) else np.zeros(0, np.int64)
    poly = SurfaceMesh(xyz, lines=lines) if len(pid) else SurfaceMesh()
    poly.point_data["time"] = t
    poly.point_data["diameter"] = diameter
    poly.point_data["particle"] = pid
    poly.save(path)


# the files a run writes; a new run removes those of the previous run that it does not write itself
PRODUCT_FILES = ("summary.json", "deposition.vtp", "boundary.vtp", "impacts.h5", "trajectories.h5",
                 "trajectories.vtp", "results.vtm", "deposition.png", "deposition_profile.png",
                 "deposition_profile.csv", "capture_efficiency.png", "capture_efficiency.csv")


def _die_here_for_tests(point: str) -> None:
    """Tests of atomicity kill the run at a named point: env BOUNCESTICK_KILL_AT = "point" (SIGKILL) or
    "point:INT" (SIGINT, as Ctrl-C). Points: tracking (before the first chunk), chunk-N (N chunks checkpointed),
    merged-N (N chunks appended to impacts.h5, the file open), writing (deposition.vtp written, the rest not),
    written (every file written, before the move), commit (during the move). Honoured only under pytest
    (PYTEST_CURRENT_TEST set, as pytest does and its subprocesses inherit): a stray variable kills no real run."""
    import os
    import signal

    where, _, sig = os.environ.get("BOUNCESTICK_KILL_AT", "").partition(":")
    if where == point and os.environ.get("PYTEST_CURRENT_TEST"):
        os.kill(os.getpid(), signal.SIGINT if sig == "INT" else signal.SIGKILL)


class StagedOutput:
    """A run's files are written into a private folder inside the output directory (which also holds the run's
    checkpoint, :class:`coupling.chunks.Checkpoint`; ``resume`` keeps it) and moved into place
    only when all of them are complete; the output directory then holds either the previous complete results
    or the new complete ones, never a mix.

    The move is journalled: ``.commit`` names the private folder while its files are moved (``summary.json``
    last); a run killed during the move is rolled forward by the next run or ``show`` in that directory
    (:func:`recover`). ``.lock`` holds the process id of the run using the directory: a second run into it
    is refused while that process lives. Creating the object checks that the directory is writable.
    """

    #: the run's private working folder (the lock makes one run at a time per directory)
    WORKING = ".incomplete-run"

    def __init__(self, directory, resume: bool = False):
        import os
        import shutil

        from bouncestick.errors import InputError

        self.directory = Path(directory)
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            recover(self.directory)
            self._lock = _take_lock(self.directory)
            self.folder = self.directory / self.WORKING
            for stale in self.directory.glob(".incomplete-*"):  # left by killed runs: we hold the lock now
                if not (resume and stale == self.folder):
                    shutil.rmtree(stale, ignore_errors=True)
            self.resumable = resume and (self.folder / "checkpoint").is_dir()
            self.folder.mkdir(exist_ok=True)
        except OSError as exc:
            raise InputError(f"output directory {str(self.directory)!r} is not writable: {exc.strerror}") from None
        self._pid = os.getpid()
        self._keep = False

    def commit(self) -> None:
        import os

        journal = self.directory / ".commit"
        tmp = journal.with_name(".commit.tmp")
        tmp.write_text(self.folder.name)
        os.replace(tmp, journal)  # from here on the new results win, even if we are killed
        _die_here_for_tests("commit")
        _move_in(self.directory, self.folder)
        journal.unlink()

    def keep(self) -> None:
        """Leave the working folder (its checkpoint) for ``--resume``: an interrupted run."""
        self._keep = True

    def discard(self) -> None:
        import shutil

        if not self._keep:
            shutil.rmtree(self.folder, ignore_errors=True)
        self.release()

    def release(self) -> None:
        if getattr(self, "_lock", None) is not None:
            self._lock.unlink(missing_ok=True)
            self._lock = None


def _move_in(directory: Path, folder: Path) -> None:
    """Move the files of ``folder`` into ``directory`` (summary.json removed first, moved last; product files
    the new run did not write removed), then remove ``folder``. Idempotent: safe to redo after a kill."""
    import os
    import shutil

    new = sorted(p.name for p in folder.iterdir() if p.is_file()) if folder.is_dir() else []  # not checkpoint/
    marker = directory / "summary.json"
    if "summary.json" in new:
        marker.unlink(missing_ok=True)
        for name in PRODUCT_FILES:
            if name not in new:
                (directory / name).unlink(missing_ok=True)
    for name in new:
        if name != "summary.json":
            os.replace(folder / name, directory / name)
    if "summary.json" in new:
        os.replace(folder / "summary.json", marker)
    shutil.rmtree(folder, ignore_errors=True)


def recover(directory) -> bool:
    """Finish the move of a run that was killed while moving its results in (the journal ``.commit``).
    Returns True if there was one."""
    directory = Path(directory)
    journal = directory / ".commit"
    if not journal.is_file():
        return False
    _move_in(directory, directory / journal.read_text().strip())
    journal.unlink(missing_ok=True)
    return True


def _take_lock(directory: Path) -> Path:
    import os

    from bouncestick.errors import InputError

    lock = directory / ".lock"
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            try:
                pid = int(lock.read_text().strip() or 0)
            except (OSError, ValueError):
                pid = 0
            if pid > 0 and _alive(pid):
                raise InputError(f"output directory {str(directory)!r} is in use by another run (process {pid}); "
                                 f"wait for it, or choose another --output") from None
            lock.unlink(missing_ok=True)  # left by a run that was killed
            continue
        with os.fdopen(fd, "w") as f:
            f.write(str(os.getpid()))
        return lock
    raise InputError(f"cannot lock output directory {str(directory)!r}")


def _alive(pid: int) -> bool:
    import os

    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def write_collection(path: Path, files) -> None:
    """A ParaView/pyvista multiblock file (.vtm) that opens the given files (relative to its folder) together."""
    blocks = "\n".join(f"    <DataSet index='{i}' name='{Path(f).stem}' file='{f}'/>" for i, f in enumerate(files))
    Path(path).write_text("<?xml version='1.0'?>\n<VTKFile type='vtkMultiBlockDataSet' version='1.0'>\n"
                          f"  <vtkMultiBlockDataSet>\n{blocks}\n  </vtkMultiBlockDataSet>\n</VTKFile>\n")
