"""foamToVTK's exports as a user points at them (tracking/series.py): ParaView .series files (XML and legacy)
and the legacy export's patch files beside the internal mesh."""

import json
import os

import numpy as np
import pytest
import pyvista as pv

from tracking import FlowField, FlowFieldError
from tracking.series import legacy_patch_files, series_entry

HERE = os.path.dirname(os.path.abspath(__file__))
HOT = os.path.join(HERE, "..", "data", "openfoam_squarebendhot", "VTK")


def write_series(path, entries):
    path.write_text(json.dumps({"file-series-version": "1.0", "files": [{"name": n, "time": t} for n, t in entries]}))
    return str(path)


def test_the_latest_time_or_the_one_asked_for(tmp_path):
    for name in ("a_1.vtu", "a_5.vtu", "a_3.vtu"):
        (tmp_path / name).write_text("")
    s = write_series(tmp_path / "a.vtu.series", [("a_1.vtu", 1), ("a_5.vtu", 5), ("a_3.vtu", 3)])
    assert series_entry(s) == (str(tmp_path / "a_5.vtu"), 5.0, 3)
    assert series_entry(s, 3.0)[0] == str(tmp_path / "a_3.vtu")
    with pytest.raises(FlowFieldError, match="no file at time 4; the series has times 1, 5, 3"):
        series_entry(s, 4.0)
    (tmp_path / "bad.series").write_text("{not json")
    with pytest.raises(FlowFieldError, match="not a readable ParaView .series file"):
        series_entry(str(tmp_path / "bad.series"))
    s = write_series(tmp_path / "b.vtu.series", [("b_9.vtu", 9)])
    with pytest.raises(FlowFieldError, match=r"its file for time 9, 'b_9.vtu', does not exist"):
        series_entry(s)


def test_the_xml_export_read_through_its_series_is_the_vtm():
    """The compressible tutorial's VTK/openfoam_squarebendhot.vtm.series (foamToVTK v1912): the same flow as its
    .vtm, with a note saying which time and file."""
    via = FlowField.from_file(os.path.join(HOT, "openfoam_squarebendhot.vtm.series"), cache=False)
    direct = FlowField.from_file(os.path.join(HOT, "openfoam_squarebendhot_129.vtm"), cache=False)
    assert np.array_equal(via.U, direct.U) and via.patch_names == direct.patch_names
    assert any(n.endswith("time 129, read from openfoam_squarebendhot_129.vtm") for n in via.notes)


def test_a_legacy_export_with_its_series_and_patch_folders(tmp_path):
    """foamToVTK -legacy's layout, made from the tutorial's XML export: VTK/hot_129.vtk, VTK/<patch>/<patch>_129.vtk
    and a series that names its file "_129" (v1912's legacy series). The patches are found beside the internal
    mesh, the series' odd name is resolved, and the flow is the XML export's."""
    xml = pv.read(os.path.join(HOT, "openfoam_squarebendhot_129.vtm"))
    vtk = tmp_path / "VTK"
    vtk.mkdir()
    xml["internal"].save(vtk / "hot_129.vtk", binary=True)
    for patch in xml["boundary"].keys():
        (vtk / patch).mkdir()
        xml["boundary"][patch].save(vtk / patch / f"{patch}_129.vtk", binary=True)
    (vtk / "notapatch").mkdir()  # a folder without <name>_129.vtk is not a patch
    series = write_series(vtk / "hot.vtk.series", [("_129", 129)])
    assert sorted(legacy_patch_files(str(vtk / "hot_129.vtk"))) == ["inlet", "outlet", "walls"]
    flow = FlowField.from_file(series, cache=False)
    direct = FlowField.from_file(os.path.join(HOT, "openfoam_squarebendhot_129.vtm"), cache=False)
    assert sorted(flow.patch_names) == sorted(direct.patch_names) == ["inlet", "outlet", "walls"]
    np.testing.assert_allclose(flow.U, direct.U, rtol=0, atol=0)
    assert any("patches inlet, outlet, walls from foamToVTK's legacy export" in n for n in flow.notes)
    assert legacy_patch_files(os.path.join(HOT, "openfoam_squarebendhot_129.vtm")) == {}
