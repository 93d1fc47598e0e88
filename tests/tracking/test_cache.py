"""The on-disk cache of prepared flow fields (tracking.cache): a cached flow tracks bit for bit like a fresh one;
an entry is rebuilt when the flow file, a patch file or a reader option changes; a corrupt entry is ignored and
rebuilt; cache=False and BOUNCESTICK_CACHE=0 bypass it."""

import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from tracking import FlowField, Restitution, Tracker
from tracking import cache as C
from tracking.mesh import TETMESH_ARRAYS

DATA = Path(__file__).resolve().parents[1] / "data"
CYLINDER = Path(__file__).resolve().parents[2] / "cases" / "cylinder_crossflow" / "export"


@pytest.fixture(autouse=True)
def cache_dir(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("BOUNCESTICK_CACHE_DIR", str(folder))
    monkeypatch.delenv("BOUNCESTICK_CACHE", raising=False)
    return folder


def channel(tmp_path):
    """A copy of the OpenFOAM channel (legacy VTK export with patch files), so that files can be changed."""
    src = DATA / "openfoam_channel" / "VTK"
    dst = tmp_path / "channel"
    shutil.copytree(src, dst)
    return dst / "openfoam_channel_215.vtk", {p: dst / p / f"{p}_215.vtk" for p in ("inlet", "outlet", "walls")}


def same_flow(a, b):
    for name in TETMESH_ARRAYS:
        x, y = getattr(a.mesh, name), getattr(b.mesh, name)
        assert x.dtype == y.dtype and np.array_equal(x, y), name
    assert a.mesh.n_orig_points == b.mesh.n_orig_points
    assert len(a.mesh.cell_vertices) == len(b.mesh.cell_vertices)
    for (c1, i1), (c2, i2) in zip(a.mesh.cell_vertices, b.mesh.cell_vertices, strict=True):
        assert np.array_equal(c1, c2) and np.array_equal(i1, i2)
    for name in ("F", "lo", "hi", "tet_L", "btri_normal", "face_patch", "U", "props"):
        x, y = getattr(a, name), getattr(b, name)
        # bytes, not values: the records hold int32 ids in float64 columns (some read as NaN)
        assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes(), name
    for name in ("origin", "inv_h", "dims", "start", "items"):
        assert np.array_equal(getattr(a.grid, name), getattr(b.grid, name)), name
    assert a.patch_names == b.patch_names and a.patch_file_types == b.patch_file_types
    assert (a.thin_axis, a.notes, a.uncovered, a.interp_mode) == (b.thin_axis, b.notes, b.uncovered, b.interp_mode)
    assert sorted(a.volume.point_data) == sorted(b.volume.point_data)
    assert sorted(a.volume.cell_data) == sorted(b.volume.cell_data)
    assert a.volume.n_cells == b.volume.n_cells and a.volume.polyhedra == b.volume.polyhedra


def track(flow, n=300, seed=3):
    types = {p: "wall" for p in flow.patch_names}
    types.update({p: k for p, k in (("inlet", "inlet"), ("outlet", "outlet")) if p in flow.patch_names})
    tr = Tracker(flow, patch_types=types, drag="schiller_naumann", gravity=(0.0, -9.81, 0.0),
                 wall_models={p: Restitution(0.7, 0.9) for p, k in types.items() if k == "wall"}, max_time=0.05)
    rng = np.random.default_rng(seed)
    lo, hi = flow.lo, flow.hi
    X = lo + (hi - lo) * (0.05 + 0.9 * rng.random((n, 3)))
    return tr.run(X, rng.uniform(2e-6, 40e-6, n), 2500.0)


def same_tracks(r1, r2):
    for name in ("fate", "patch", "face", "position", "velocity", "time", "steps"):
        assert np.array_equal(getattr(r1, name), getattr(r2, name)), name
    for name in ("particle", "time", "position", "velocity", "angle", "stuck"):
        assert np.array_equal(getattr(r1.impacts, name), getattr(r2.impacts, name)), name


@pytest.mark.parametrize("case", ["legacy", "vtm", "openfoam_case", "polyhedra"])
def test_cached_flow_is_bit_identical(case, tmp_path, cache_dir):
    patches = None
    if case == "legacy":
        path, patches = channel(tmp_path)
    elif case == "vtm":
        path = DATA / "openfoam_channel" / "VTK_xml" / "openfoam_channel_215.vtm"
    elif case == "openfoam_case":
        shutil.copytree(DATA / "openfoam_channel", tmp_path / "case")
        path = tmp_path / "case"
    else:
        path = DATA / "openfoam_polyduct"
    fresh = FlowField.from_file(path, patch_files=patches, cache=False)
    assert fresh.cache_info["cache"] == "off" and not cache_dir.exists()
    first = FlowField.from_file(path, patch_files=patches)
    assert first.cache_info["cache"] == "miss" and len(list(cache_dir.glob("flow-*.arrays"))) == 1
    cached = FlowField.from_file(path, patch_files=patches)
    assert cached.cache_info["cache"] == "hit"
    same_flow(fresh, cached)
    same_flow(first, cached)
    same_tracks(track(fresh), track(cached))


def test_shipped_case_cached(cache_dir):
    """The shipped cylinder: patch faces matched by their vertices, the same as the fresh reading, bit for bit."""
    patches = {n: CYLINDER / "patches" / f"{n}.vtp" for n in ("inlet", "outlet", "cylinder", "sides", "frontAndBack")}
    fresh = FlowField.from_file(CYLINDER / "flow.vtu", patch_files=patches)
    cached = FlowField.from_file(CYLINDER / "flow.vtu", patch_files=patches)
    assert (fresh.cache_info["cache"], cached.cache_info["cache"]) == ("miss", "hit")
    same_flow(fresh, cached)
    counts = np.bincount(cached.face_patch, minlength=len(cached.patch_names))
    assert dict(zip(cached.patch_names, counts.tolist(), strict=True)) == {
        "inlet": 92, "outlet": 92, "cylinder": 192, "sides": 256, "frontAndBack": 41984}


def test_rebuilt_when_a_file_changes(tmp_path):
    path, patches = channel(tmp_path)
    a = FlowField.from_file(path, patch_files=patches)
    assert FlowField.from_file(path, patch_files=patches).cache_info["cache"] == "hit"
    # the flow file: velocity doubled
    import pyvista as pv

    grid = pv.read(path)
    for data in (grid.point_data, grid.cell_data):
        if "U" in data:
            data["U"] = 2.0 * np.asarray(data["U"])
    grid.save(path, binary=True)
    b = FlowField.from_file(path, patch_files=patches)
    assert b.cache_info["cache"] == "miss"
    np.testing.assert_allclose(b.U, 2.0 * a.U, rtol=1e-6, atol=1e-12)
    assert FlowField.from_file(path, patch_files=patches).cache_info["cache"] == "hit"
    # the patch files: the inlet's and the outlet's contents swapped, so their faces swap patches
    inlet, outlet = patches["inlet"].read_bytes(), patches["outlet"].read_bytes()
    patches["inlet"].write_bytes(outlet)
    patches["outlet"].write_bytes(inlet)
    c = FlowField.from_file(path, patch_files=patches)
    assert c.cache_info["cache"] == "miss"
    for p, q in (("inlet", "outlet"), ("outlet", "inlet")):
        assert np.array_equal(c.face_patch == c.patch_index(p), a.face_patch == a.patch_index(q))
        assert np.any(c.face_patch == c.patch_index(p))
    # a reader option (which file is which patch) changes the key too
    d = FlowField.from_file(path, patch_files={"inlet": patches["walls"], "walls": patches["inlet"]})
    assert d.cache_info["cache"] == "miss"


def test_rebuilt_when_an_openfoam_field_changes(tmp_path):
    case = tmp_path / "case"
    shutil.copytree(DATA / "openfoam_channel", case)
    a = FlowField.from_file(case)
    assert FlowField.from_file(case).cache_info["cache"] == "hit"
    u = case / "215" / "U"
    u.write_text(u.read_text().replace("internalField   nonuniform", "internalField nonuniform", 1) + "\n")
    assert FlowField.from_file(case).cache_info["cache"] == "miss"
    # a newer time directory is what the reader reads: a new key
    shutil.copytree(case / "215", case / "300")
    assert FlowField.from_file(case).cache_info["cache"] == "miss"
    assert FlowField.from_file(case, time=215).cache_info["cache"] == "miss"
    same_flow(a, FlowField.from_file(case, time=215))


@pytest.mark.parametrize("damage", ["truncated", "garbage", "empty", "wrong_key"])
def test_corrupt_entry_is_ignored_and_rebuilt(damage, tmp_path, cache_dir):
    path, patches = channel(tmp_path)
    fresh = FlowField.from_file(path, patch_files=patches)
    (entry,) = cache_dir.glob("flow-*.arrays")
    raw = entry.read_bytes()
    if damage == "truncated":
        entry.write_bytes(raw[: len(raw) // 2])
    elif damage == "garbage":
        entry.write_bytes(b"\x93NUMPY not really" + bytes(range(256)) * 10)
    elif damage == "empty":
        entry.write_bytes(b"")
    else:  # a valid file of another entry under this name
        other = FlowField.from_file(DATA / "openfoam_polyduct")
        shutil.copyfile(Path(other.cache_info["file"]), entry)
    again = FlowField.from_file(path, patch_files=patches)
    assert again.cache_info["cache"] == "miss"
    same_flow(fresh, again)
    assert FlowField.from_file(path, patch_files=patches).cache_info["cache"] == "hit"


def test_bypass(tmp_path, cache_dir, monkeypatch):
    path, patches = channel(tmp_path)
    monkeypatch.setenv("BOUNCESTICK_CACHE", "0")
    assert FlowField.from_file(path, patch_files=patches).cache_info["cache"] == "off"
    assert not cache_dir.exists()
    monkeypatch.delenv("BOUNCESTICK_CACHE")
    assert FlowField.from_file(path, patch_files=patches, cache=False).cache_info["cache"] == "off"
    assert not cache_dir.exists()
    assert FlowField.from_file(path, patch_files=patches).cache_info["cache"] == "miss"


def test_unwritable_cache_is_not_an_error(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("BOUNCESTICK_CACHE_DIR", str(blocker / "sub"))  # a folder inside a file: cannot exist
    path, patches = channel(tmp_path)
    flow = FlowField.from_file(path, patch_files=patches)
    assert flow.cache_info["cache"] == "miss" and flow.cache_info["file"] is None


def test_missing_patch_file_still_names_it(tmp_path):
    path, patches = channel(tmp_path)
    patches["walls"].unlink()
    with pytest.raises(Exception, match="patch file for 'walls' not found"):
        FlowField.from_file(path, patch_files=patches)


def test_prune_keeps_the_newest(tmp_path, cache_dir):
    cache_dir.mkdir()
    for i in range(4):  # an entry of the old .npz format (never read again) is pruned like the others
        p = cache_dir / (f"flow-{i}.arrays" if i else "flow-0.npz")
        p.write_bytes(b"x" * 1000)
        os.utime(p, (1000 + i, 1000 + i))
    C.prune(max_mb=0.0025)
    assert sorted(p.name for p in cache_dir.glob("flow-*")) == ["flow-2.arrays", "flow-3.arrays"]


@pytest.mark.parametrize("change", ["rounded", "triangulated"])
def test_patch_matching_falls_back(change, tmp_path, monkeypatch):
    """Patch files whose points are not the mesh's bit for bit (another exporter's rounding) map by nearest
    point; patch faces that are not the mesh's faces (triangulated quads) are found by the geometric query: the
    same patches as given."""
    import pyvista as pv

    import tracking.flow as FL

    path, patches = channel(tmp_path)
    ref = FlowField.from_file(path, patch_files=patches, cache=False)
    for name, f in patches.items():
        surf = pv.read(f)
        if change == "rounded":
            rng = np.random.default_rng(0)
            surf.points = np.asarray(surf.points, dtype=np.float64) + rng.uniform(-1e-9, 1e-9, surf.points.shape)
        else:
            surf = surf.triangulate()
        out = tmp_path / f"{name}_{change}.vtp"
        surf.save(out)
        patches[name] = out
    calls = {"nearest": 0, "geometric": 0}
    match = FL._match_surface

    def counted(surf, mapper, keys, **kw):
        faces, n, area = match(surf, mapper, keys, **kw)
        calls["nearest"] += mapper.tree is not None
        calls["geometric"] += n < surf.n_cells
        return faces, n, area

    monkeypatch.setattr(FL, "_match_surface", counted)
    flow = FlowField.from_file(path, patch_files=patches, cache=False)
    assert flow.patch_names == ref.patch_names
    assert np.array_equal(flow.face_patch, ref.face_patch)
    assert calls == ({"nearest": 3, "geometric": 0} if change == "rounded" else {"nearest": 0, "geometric": 3})


@pytest.mark.parametrize("module", ["mesh.py", "tet_split.py", "flow.py", "locate.py", "foam_dict.py", "series.py"])
def test_the_preparation_code_is_part_of_the_key(module, monkeypatch):
    """An edit of any module that prepares the mesh (the tet split's repairs of warped cells included) makes a new
    key, so that no entry prepared by other code is ever loaded."""
    before = C._code_digest()
    original = C._digest_file

    def edited(path, h):
        original(path, h)
        if Path(path).name == module:
            h.update(b"# an edit")

    monkeypatch.setattr(C, "_digest_file", edited)
    monkeypatch.setattr(C, "_code_hash", None)
    assert C._code_digest() != before


def test_near_wall_flags_are_kept_beside_the_entry(tmp_path, cache_dir, monkeypatch):
    """The tracker's near-wall flags are kept beside the flow's entry (near-<key>.npy, one bit per tet) and the
    next run on the same flow loads them instead of computing them (the same flags and tracks bit for bit);
    larger particles get flags of their own; a damaged file is computed again; with the cache off nothing is
    written."""
    import tracking.contact as K

    path, patches = channel(tmp_path)
    calls = []
    real = K.near_wall_flags
    monkeypatch.setattr(K, "near_wall_flags", lambda *a: calls.append(1) or real(*a))
    first = track(FlowField.from_file(path, patch_files=patches))  # a miss: the flow and the flags are stored
    assert len(calls) == 1 and len(list(cache_dir.glob("near-*.npy"))) == 1
    flow = FlowField.from_file(path, patch_files=patches)
    same_tracks(first, track(flow))
    assert len(calls) == 1  # loaded, not computed
    tr = Tracker(flow, patch_types={"inlet": "inlet", "outlet": "outlet", "walls": "wall"})
    got = tr.walls.near_wall(flow.mesh.points, tr.rec_tets, 20e-6, flow.grid, flow.cache_key)
    w, g = tr.walls.grid, flow.grid
    want = real(flow.mesh.points, tr.rec_tets, 20e-6, tr.walls.ids, tr.walls.tlo, tr.walls.thi, w.origin, w.inv_h,
                w.dims, w.start, w.items, g.origin, g.inv_h, g.dims, g.start, g.items)
    assert np.array_equal(got, want) and 0 < got.sum() < len(got)
    track(flow, seed=4)  # other diameters, another largest radius: flags of its own
    assert len(calls) == 3 and len(list(cache_dir.glob("near-*.npy"))) == 3
    for side in cache_dir.glob("near-*.npy"):
        side.write_bytes(b"not an array")
    same_tracks(first, track(FlowField.from_file(path, patch_files=patches)))
    assert len(calls) == 4
    for side in cache_dir.glob("near-*.npy"):
        side.unlink()
    same_tracks(first, track(FlowField.from_file(path, patch_files=patches, cache=False)))
    assert len(calls) == 5 and not list(cache_dir.glob("near-*.npy"))
