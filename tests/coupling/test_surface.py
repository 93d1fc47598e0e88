"""coupling.surface: the .vtp files a run writes without VTK must read back in VTK exactly as written."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

from coupling.surface import SurfaceMesh


def test_polygons_and_every_array_kind_read_back_exactly(tmp_path):
    rng = np.random.default_rng(1)
    s = SurfaceMesh(rng.random((6, 3)), faces=[3, 0, 1, 2, 4, 1, 2, 3, 4, 5, 0, 2, 3, 4, 5])
    s.cell_data["patch"] = np.array([0, 1, 1], np.int64)
    s.cell_data["area"] = rng.random(3)
    s.cell_data["vector"] = rng.random((3, 3))
    s.cell_data["count32"] = np.array([1, 2, 3], np.int32)
    s.point_data["t"] = rng.random(6).astype(np.float32)
    s.field_data["patch_names"] = np.array(["inlet", "wall", ""], dtype=str)
    s.field_data["injected"] = np.array([16000], np.int64)
    s.field_data["flow_direction"] = np.array([1.0, 0.0, 0.0])
    s.save(tmp_path / "s.vtp")
    r = pv.read(tmp_path / "s.vtp")
    assert (r.n_points, r.n_cells) == (6, 3)
    assert np.array_equal(r.points, s.points)  # float64 points, bit for bit
    assert np.array_equal(r.faces, s.faces)
    for k, v in s.cell_data.items():
        assert r.cell_data[k].dtype == v.dtype and np.array_equal(r.cell_data[k], v), k
    assert np.array_equal(r.point_data["t"], s.point_data["t"])
    assert list(r.field_data["patch_names"]) == ["inlet", "wall", ""]
    assert np.array_equal(r.field_data["injected"], [16000])
    assert np.array_equal(r.field_data["flow_direction"], [1.0, 0.0, 0.0])
    # the same content as pyvista's own writer gives
    s.to_pyvista().save(tmp_path / "ref.vtp")
    ref = pv.read(tmp_path / "ref.vtp")
    assert np.array_equal(ref.points, r.points) and np.array_equal(ref.faces, r.faces)
    assert sorted(ref.cell_data) == sorted(r.cell_data) and sorted(ref.field_data) == sorted(r.field_data)


def test_polylines_and_the_empty_surface(tmp_path):
    s = SurfaceMesh(np.arange(15.0).reshape(5, 3), lines=[3, 0, 1, 2, 2, 3, 4])
    s.point_data["time"] = np.arange(5.0)
    s.save(tmp_path / "lines.vtp")
    r = pv.read(tmp_path / "lines.vtp")
    assert np.array_equal(r.lines, [3, 0, 1, 2, 2, 3, 4]) and r.n_cells == 2
    assert np.array_equal(r.point_data["time"], np.arange(5.0))
    e = SurfaceMesh()
    e.cell_data["patch"] = np.zeros(0, np.int64)
    e.field_data["patch_names"] = np.array(["cylinder"], dtype=str)
    e.save(tmp_path / "empty.vtp")
    r = pv.read(tmp_path / "empty.vtp")
    assert r.n_cells == 0 and list(r.field_data["patch_names"]) == ["cylinder"]


def test_from_polygons_is_the_flat_cell_list():
    a = SurfaceMesh(np.zeros((5, 3)), faces=[3, 0, 1, 2, 4, 1, 2, 3, 4])
    b = SurfaceMesh.from_polygons(np.zeros((5, 3)), [0, 1, 2, 1, 2, 3, 4], [3, 7])
    assert np.array_equal(a.faces, b.faces) and a.n_cells == b.n_cells == 2


def test_wrong_rows_and_suffix_are_errors(tmp_path):
    s = SurfaceMesh(np.zeros((3, 3)), faces=[3, 0, 1, 2])
    s.cell_data["area"] = np.ones(2)
    with pytest.raises(ValueError, match="'area' has 2 rows for 1 cell"):
        s.save(tmp_path / "s.vtp")
    with pytest.raises(ValueError, match="not '.vtu'"):
        SurfaceMesh().save(tmp_path / "s.vtu")
    with pytest.raises(ValueError, match="run past its end"):
        SurfaceMesh(np.zeros((3, 3)), faces=[4, 0, 1, 2])
