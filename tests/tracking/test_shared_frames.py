"""The flow keeps its barycentric frames, neighbours and vertex ids inside the push's per-tet records
(tracking.locate.tet_records), so that a tracker neither builds records nor holds a second copy of the frames,
and a flow loaded from the cache maps them from the file: location, interpolation and tracking must not
change."""

from __future__ import annotations

import numpy as np
import pytest

from tracking import FlowField, Tracker, meshgen
from tracking.locate import RECORD_WIDTH, record_neighbours, record_vertices, tet_frames

from .conftest import flow_from


def test_one_copy_of_the_frames_and_nothing_changes(tmp_path, monkeypatch):
    monkeypatch.setenv("BOUNCESTICK_CACHE_DIR", str(tmp_path))
    flow = flow_from(meshgen.box((6, 5, 4), jitter=0.05, seed=2), lambda p: np.c_[1.0 + p[:, 1], 0.2 * p[:, 0],
                                                                                   0.0 * p[:, 2]])
    tm = flow.mesh
    assert flow.F.shape == (len(tm.tets), RECORD_WIDTH) and flow.F.ctypes.data % 64 == 0
    assert np.array_equal(flow.F[:, :12], tet_frames(tm.points, tm.tets))
    assert flow.F.nbytes == 128 * len(tm.tets)  # two cache lines per tet
    nbr, verts = record_neighbours(flow.F), record_vertices(flow.F)
    assert nbr.dtype == verts.dtype == np.int32 and np.shares_memory(nbr, flow.F) and np.shares_memory(verts, flow.F)
    assert np.array_equal(nbr, tm.nbr) and np.array_equal(verts, tm.tets)
    rng = np.random.default_rng(3)
    X = rng.uniform(0.05, 0.95, (300, 3))
    frames = flow.F[:, :12].copy()
    tet, U = flow.locate(X), flow.velocity_at(X)
    kinds = dict.fromkeys(flow.patch_names, "symmetry") | {"-x": "inlet", "+x": "outlet"}
    runs = []
    for _ in range(2):
        tr = Tracker(flow, patch_types=kinds, slip_correction=False)
        assert flow.F is tr.rec and np.array_equal(flow.F[:, :12], frames)
        runs.append(tr.run(X, np.full(len(X), 20e-6), 2650.0, max_time=0.05))
        assert np.array_equal(flow.locate(X), tet) and np.array_equal(flow.velocity_at(X), U)
    a, b = runs
    assert np.array_equal(a.position, b.position) and np.array_equal(a.fate, b.fate)


def test_a_flow_without_records_is_refused():
    flow = flow_from(meshgen.box((3, 3, 3), seed=1), lambda p: np.ones_like(p))
    flow.F = np.ascontiguousarray(flow.F[:, :12])
    with pytest.raises(ValueError, match="per-tet records"):
        Tracker(flow, patch_types=dict.fromkeys(flow.patch_names, "wall"))


@pytest.mark.parametrize("velocity", ["U", "V"])
def test_cached_records_track_bit_identically(velocity, tmp_path, monkeypatch):
    """A flow loaded from the cache (its records mapped from the file, copy-on-write) tracks exactly as a flow
    prepared from the file, for the velocity array the entry was written with (U) and for another one (V), the
    file unchanged."""
    monkeypatch.setenv("BOUNCESTICK_CACHE_DIR", str(tmp_path / "cache"))
    mesh = meshgen.box((5, 4, 4), jitter=0.05, seed=4)
    p = mesh.points
    mesh.point_data["U"] = np.c_[1.0 + p[:, 1], 0.1 * p[:, 0], 0.0 * p[:, 2]]
    mesh.point_data["V"] = np.c_[0.5 - p[:, 2], 0.3 * p[:, 1], 0.2 * p[:, 0]]
    path = tmp_path / "box.vtu"
    mesh.write(path)
    assert FlowField.from_file(path).cache_info["cache"] == "miss"  # the entry: velocities of U
    (entry,) = (tmp_path / "cache").glob("flow-*.arrays")
    before = entry.read_bytes()
    fresh = FlowField.from_file(path, velocity=velocity, cache=False)
    cached = FlowField.from_file(path, velocity=velocity)
    assert cached.cache_info["cache"] == "hit"
    assert fresh.F.tobytes() == cached.F.tobytes()
    kinds = dict.fromkeys(fresh.patch_names, "wall")  # (the file keeps no patch names: one patch, sticking)
    X = np.random.default_rng(5).uniform(0.05, 0.95, (200, 3))
    res = [Tracker(f, patch_types=kinds).run(X, 10e-6, 2500.0, max_time=0.05) for f in (fresh, cached)]
    assert np.array_equal(res[0].position, res[1].position) and np.array_equal(res[0].velocity, res[1].velocity)
    assert np.array_equal(res[0].fate, res[1].fate)
    assert entry.read_bytes() == before
