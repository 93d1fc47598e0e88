"""Deposition maps on every mesh kind: one polygon per wall face in cyclic order, its true area, per-area
fields that integrate back to the run's mass balance, and boundary faces that no patch covers.

Face areas are compared with VTK's own polygon area (vtkPolygon, Newell's formula) of the written map to
1e-9 relative: the faces here are planar, where the two are the same number up to round-off. Patch areas are
compared with the exact geometric area to 1e-9 relative (1e-6 for the float32 coordinates of OpenFOAM's
exports, whose points carry ~6e-8 relative error).
"""

import json
from pathlib import Path

import meshio
import numpy as np
import pytest
import pyvista as pv

from bouncestick_cli import main
from coupling.run import boundary_surface, run_scene
from coupling.scene import SceneError, load_scene
from tracking import FlowField, PatchError, meshgen
from tracking.mesh import FACE_TEMPLATES

from .conftest import channel_scene

DATA = Path(__file__).resolve().parents[1] / "data"
CHANNEL = DATA / "openfoam_channel"


def vtk_area(surface: pv.PolyData) -> np.ndarray:
    return surface.compute_cell_sizes(length=False, area=True, volume=False).cell_data["Area"]


def written(surface) -> pv.PolyData:
    """``surface`` as written to a .vtp file by the run (coupling.surface's writer) and read back by VTK."""
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        surface.save(Path(folder) / "s.vtp")
        return pv.read(Path(folder) / "s.vtp")


def check_map_faces(flow: FlowField, exact_patch_area: dict, rtol_patch=1e-9):
    """Every boundary face, in the written .vtp file: area > 0, VTK's area of the polygon = the tracker's face
    area, the polygon's right-hand normal into the fluid; per patch the areas add up to the exact patch area."""
    faces = np.arange(flow.mesh.n_faces)
    surf = written(boundary_surface(flow, faces))
    area = vtk_area(surf)
    assert surf.n_cells == flow.mesh.n_faces
    assert np.all(area > 0)
    np.testing.assert_allclose(area, flow.mesh.face_area, rtol=1e-9)
    np.testing.assert_allclose(surf.cell_data["area"], flow.mesh.face_area, rtol=0)
    normals = surf.compute_normals(cell_normals=True, point_normals=False, auto_orient_normals=False,
                                   consistent_normals=False, split_vertices=False).cell_data["Normals"]
    assert np.all(np.einsum("ij,ij->i", normals, flow.mesh.face_normal) > 1 - 1e-9)
    for name, exact in exact_patch_area.items():
        sel = flow.face_patch == flow.patch_index(name)
        assert area[sel].sum() == pytest.approx(exact, rel=rtol_patch), name


def as_polyhedra(m: meshio.Mesh) -> pv.UnstructuredGrid:
    """The hexahedra of a meshio mesh written as VTK polyhedron cells (type 42): face streams from the hex
    face templates (outward normals)."""
    hexa = np.concatenate([c.data for c in m.cells if c.type == "hexahedron"])
    cells, types = [], []
    for h in hexa:
        faces = [[int(h[i]) for i in tmpl] for tmpl in FACE_TEMPLATES["hexahedron"]]
        stream = [len(faces)] + [v for f in faces for v in [len(f), *f]]
        cells += [len(stream), *stream]
        types.append(42)
    grid = pv.UnstructuredGrid(np.array(cells), np.array(types, np.uint8), m.points)
    grid.point_data["U"] = np.tile([1.0, 0.0, 0.0], (grid.n_points, 1))
    return grid


BOX_PATCHES = {"-x": "inlet", "+x": "outlet", "-y": "bottom", "+y": "top", "-z": "back", "+z": "front"}
BOX_AREAS = {"inlet": 0.5 * 0.25, "outlet": 0.5 * 0.25, "bottom": 2.0 * 0.25, "top": 2.0 * 0.25,
             "back": 2.0 * 0.5, "front": 2.0 * 0.5}


def box(kind, jitter=0.1):
    return meshgen.box((8, 4, 2), lo=(0, 0, 0), hi=(2.0, 0.5, 0.25), jitter=jitter, seed=3, kinds=lambda *_: kind,
                       patch_of=lambda c, label: BOX_PATCHES[label])


@pytest.mark.parametrize("kind", ["H", "W", "T", "C"], ids=["hexahedra", "prisms", "tetrahedra", "pyramids+tets"])
def test_generated_meshes_give_true_face_polygons(kind):
    m = box(kind)
    m.point_data["U"] = np.tile([1.0, 0.0, 0.0], (len(m.points), 1))
    check_map_faces(FlowField.from_meshio(m), BOX_AREAS)


def test_polyhedral_cells_give_true_face_polygons():
    m = box("H", jitter=0.0)
    flow = FlowField.from_pyvista(as_polyhedra(m))
    assert flow.patch_names == ("unnamed",)  # a bare VTU has no patches
    total = sum(BOX_AREAS.values())
    check_map_faces(flow, {"unnamed": total})


def test_openfoam_channel_case_and_its_exports():
    """The real OpenFOAM channel (hexahedra): case folder, foamToVTK's XML .vtm and its legacy export."""
    walls = 2 * 0.1 * 0.001  # y = 0 and y = 10 mm, 100 mm long, 1 mm deep
    exact = {"walls": walls, "inlet": 0.01 * 0.001, "outlet": 0.01 * 0.001}
    case = FlowField.from_file(CHANNEL)
    check_map_faces(case, {**exact, "frontAndBack": 2 * 0.1 * 0.01}, rtol_patch=1e-6)
    vtm = FlowField.from_file(CHANNEL / "VTK_xml" / "openfoam_channel_215.vtm")
    assert set(vtm.patch_names) == {"inlet", "outlet", "walls", "unnamed"}
    check_map_faces(vtm, {**exact, "unnamed": 2 * 0.1 * 0.01}, rtol_patch=1e-6)
    # foamToVTK leaves out the empty patch: its faces are recognised as the 2-D front and back, not walls
    assert vtm.thin_axis == 2 and vtm.patch_file_types["unnamed"] == "symmetry"
    assert len(vtm.notes) == 2 and "800 boundary faces" in vtm.notes[0] and "symmetry" in vtm.notes[0]
    # the export lies in its case (VTK_xml/): the types its polyMesh/boundary gives are taken from there
    assert vtm.patch_file_types["walls"] == "wall" and vtm.patch_file_types["inlet"] is None
    assert "the types of 1 of its patches from" in vtm.notes[1] and "polyMesh/boundary" in vtm.notes[1]
    with pytest.raises(PatchError, match=r"patch 'inlet' \(OpenFOAM type patch\) of .*VTK_xml"):
        vtm.resolve_patch_types({"outlet": "outlet"})
    legacy = FlowField.from_file(CHANNEL / "VTK" / "openfoam_channel_215.vtk", patch_files={
        p: CHANNEL / "VTK" / p / f"{p}_215.vtk" for p in ("inlet", "outlet", "walls")})
    check_map_faces(legacy, {**exact, "unnamed": 2 * 0.1 * 0.01}, rtol_patch=1e-6)


def test_an_export_outside_its_case_has_no_patch_types(tmp_path):
    """foamToVTK's .vtm copied out of its case folder: nothing says what its patches are, and a run must be told
    (the error names each untyped patch); inside the case the walls' type came from the case."""
    import shutil

    shutil.copytree(CHANNEL / "VTK_xml", tmp_path / "export")
    flow = FlowField.from_file(tmp_path / "export" / "openfoam_channel_215.vtm", cache=False)
    assert flow.patch_file_types["walls"] is None and len(flow.notes) == 1
    with pytest.raises(PatchError, match=r"patches 'inlet', 'outlet', 'walls' of .* have no type"):
        flow.resolve_patch_types({})


@pytest.mark.parametrize("route", ["case", "vtm"])
def test_openfoam_polyhedral_case(route):
    """A real polyhedral OpenFOAM mesh (polyDualMesh of a 30 x 10 x 10 mm duct): faces with collinear
    vertices, which a fan from the smallest vertex splits into zero-area triangles, read and mapped."""
    path = DATA / "openfoam_polyduct"
    flow = FlowField.from_file(path if route == "case" else path / "VTK" / "openfoam_polyduct_145.vtm")
    assert len(flow.volume.polyhedra) > 100
    check_map_faces(flow, {"walls": 4 * 0.03 * 0.01, "inlet": 1e-4, "outlet": 1e-4}, rtol_patch=1e-6)




@pytest.mark.parametrize("route", ["case", "vtm"])
def test_channel_scene_map_integrates_to_the_mass_balance(tmp_path, route):
    """Dust settling in the real channel onto its lower wall: per-area fields finite, and
    sum(flux * area) = mdot * captured mass / injected mass, sum(stuck_mass) = captured mass."""
    file = CHANNEL if route == "case" else CHANNEL / "VTK_xml" / "openfoam_channel_215.vtm"
    (tmp_path / "s.toml").write_text(channel_scene(file=file.as_posix()))
    res = run_scene(load_scene(tmp_path / "s.toml"), progress=None)
    dep = pv.read(res.output_dir / "deposition.vtp")
    summary = json.loads((res.output_dir / "summary.json").read_text())
    d = np.asarray(res.scene.particles["diameters"])
    mass_of = 2600.0 * np.pi / 6 * d**3
    injected = float((mass_of * 60).sum())
    captured = sum(row["stuck"] * m for row, m in zip(summary["per_diameter"], mass_of, strict=True))
    assert summary["fates"]["stuck"] > 20  # most of the cloud settles in 100 mm
    for name in ("area", "stuck_mass_per_area", "deposition_flux", "impact_rate_per_area"):
        assert np.all(np.isfinite(dep.cell_data[name])), name
    assert dep.cell_data["area"].sum() == pytest.approx(2e-4, rel=1e-6)
    assert dep.cell_data["stuck_mass"].sum() == pytest.approx(captured, rel=1e-12)
    flux_integral = float((dep.cell_data["deposition_flux"] * dep.cell_data["area"]).sum())
    assert flux_integral == pytest.approx(2e-6 * captured / injected, rel=1e-12)
    impacts = float((dep.cell_data["impact_rate_per_area"] * dep.cell_data["area"]).sum())
    assert impacts == pytest.approx(summary["impacts"] * 2e-6 / injected, rel=1e-12)
    walls = summary["per_patch"]["walls"]
    assert walls["area_m2"] == pytest.approx(2e-4, rel=1e-6)
    assert walls["mean_deposition_flux_kg_m2_s"] == pytest.approx(flux_integral / walls["area_m2"], rel=1e-12)
    assert sum(row["per_patch"]["walls"]["stuck"] for row in summary["per_diameter"]) == walls["stuck"]
    if route == "vtm":
        assert any("symmetry" in note for note in summary["notes"])


def test_uncovered_faces_of_a_3d_mesh_stop_the_run(tmp_path):
    """A patch file set that misses faces of a 3-D mesh: exit 2, one line that says how many, where, and
    the [boundaries] key; nothing is written."""
    m = box("H")
    vol = meshio.Mesh(m.points, [c for c in m.cells if c.type == "hexahedron"],
                      point_data={"U": np.tile([1.0, 0.0, 0.0], (len(m.points), 1))})
    vol.write(tmp_path / "flow.vtu")
    surf = pv.read(tmp_path / "flow.vtu").extract_surface(algorithm=None)
    centres = surf.cell_centers().points
    for name, sel in (("inlet", centres[:, 0] < 1e-9), ("outlet", centres[:, 0] > 2 - 1e-9)):
        surf.extract_cells(np.flatnonzero(sel)).extract_surface(algorithm=None).save(tmp_path / f"{name}.vtp")
    scene = tmp_path / "s.toml"
    scene.write_text(f"""
[flow]
file = "flow.vtu"
patch_files = {{ inlet = "inlet.vtp", outlet = "outlet.vtp" }}
[boundaries]
inlets = ["inlet"]
outlets = ["outlet"]
[particles]
material = "quartz"
diameters = [1e-5]
count = 4
injection = {{ patch = "inlet" }}
[wall]
model = "stick"
[output]
directory = "{(tmp_path / 'out').as_posix()}"
""")
    with pytest.raises(SceneError, match=r"96 boundary faces .* are in no patch \(x 0\.\.2, y 0\.\.0\.5, z 0\.\.0\.25"
                                         r" m\); assign them a type in \[boundaries\]"):
        run_scene(load_scene(scene), progress=None)
    assert main(["run", str(scene), "--quiet"]) == 2
    assert not (tmp_path / "out").exists()
    # typed in the scene, the faces are walls of the map
    scene.write_text(scene.read_text().replace('outlets = ["outlet"]', 'outlets = ["outlet"]\nwalls = ["unnamed"]'))
    res = run_scene(load_scene(scene), progress=None)
    assert res.deposition.cell_data["area"].sum() == pytest.approx(2 * (2 * 0.5 + 2 * 0.25), rel=1e-9)


def test_docs_describe_every_map_array():
    """docs/scenes.md has a row, with its unit, for every cell array the map writes."""
    from coupling.deposition import MAP_FIELDS

    text = (Path(__file__).resolve().parents[2] / "docs" / "scenes.md").read_text()
    for name in MAP_FIELDS:
        assert f"| `{name}` |" in text, name


def test_impact_log_collection_and_staged_outputs(tmp_path):
    """impacts.h5 says what produced it and carries the velocity vectors (rebound = restitution law applied
    to the incoming velocity, to round-off); results.vtm opens the map and the boundary; a second run into the
    same folder leaves only its own files and no private folder."""
    import h5py

    text = channel_scene(file=CHANNEL.as_posix()).replace('model = "stick"',
                                                                 'model = "restitution"\ne_n = 0.5\ne_t = 0.9')
    text = text.replace("[output]\npicture = false",
                        "[output]\npicture = false\ntrajectories = true\ntrajectory_interval = 0.1")
    (tmp_path / "s.toml").write_text(text)
    res = run_scene(load_scene(tmp_path / "s.toml"), progress=None)
    out = res.output_dir
    with h5py.File(out / "impacts.h5") as f:
        assert f.attrs["scene"] == text and f.attrs["bouncestick_version"]
        models = json.loads(f.attrs["wall_models"])
        assert models["walls"]["model"] == "restitution" and "0.5" in models["walls"]["parameters"]
        assert json.loads(f.attrs["units"])["velocity_out"] == "m/s"
        g = f["impacts"]
        v_in, v_out, speed = g["velocity_in"][()], g["velocity_out"][()], g["speed"][()]
        patch = g["patch"][()]
    assert len(v_in) > 20
    np.testing.assert_allclose(np.linalg.norm(v_in, axis=1), speed, rtol=1e-12)
    # every impact here is on the channel walls y = 0 or y = 10 mm: normal along y
    normal = np.where(res.impacts["position"][:, 1:2] < 0.005, 1.0, -1.0) * np.array([0.0, 1.0, 0.0])
    assert set(patch.tolist()) == {res.track.patch_names.index("walls")}
    vn_in, vn_out = (np.einsum("ij,ij->i", v, normal) for v in (v_in, v_out))
    np.testing.assert_allclose(vn_out, -0.5 * vn_in, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(v_out - vn_out[:, None] * normal, 0.9 * (v_in - vn_in[:, None] * normal),
                               rtol=1e-9, atol=1e-12)
    collection = pv.read(out / "results.vtm")
    assert collection.n_blocks == 3
    assert collection[0].n_cells == res.deposition.n_cells and "patch_type" in collection[1].cell_data
    # a second run without trajectories: the first run's trajectory files go, nothing private stays
    (tmp_path / "s.toml").write_text(text.replace("trajectories = true", "trajectories = false"))
    run_scene(load_scene(tmp_path / "s.toml"), progress=None)
    names = sorted(p.name for p in out.iterdir())
    assert names == ["boundary.vtp", "deposition.vtp", "impacts.h5", "results.vtm", "summary.json"]
    assert json.loads((out / "summary.json").read_text())["completed"] is True


def test_scene_without_walls_writes_an_empty_map(tmp_path):
    """Symmetry all round (no wall patch): the run completes, the map is empty and the counts add up."""
    text = channel_scene(count=5).replace('walls = ["walls"]', 'symmetry = ["walls"]')
    text = text.replace("[output]\npicture = false", "[output]\npicture = true")
    (tmp_path / "s.toml").write_text(text)
    res = run_scene(load_scene(tmp_path / "s.toml"), progress=None)
    assert res.deposition.n_cells == 0 and pv.read(res.output_dir / "deposition.vtp").n_cells == 0
    assert res.summary["fates"]["stuck"] == 0 and sum(res.summary["fates"].values()) == 10
    assert (res.output_dir / "capture_efficiency.png").is_file()


def test_face_surface_is_the_loop_built_surface():
    """coupling.deposition.face_surface (array operations) gives the same PolyData as wall_surface fed with one
    vertex list per face (the loop it replaced): points, polygons, patch and area, on a mixed-element mesh
    (triangular and quadrilateral faces) and on a scattered subset of its faces."""
    from coupling.deposition import face_surface, wall_surface

    m = meshgen.box((5, 3, 2), jitter=0.05, seed=3)
    m.point_data["U"] = np.tile([1.0, 0.0, 0.0], (len(m.points), 1))
    flow = FlowField.from_meshio(m)
    tm = flow.mesh
    rng = np.random.default_rng(0)
    for faces in (np.arange(tm.n_faces), np.sort(rng.choice(tm.n_faces, tm.n_faces // 3, replace=False))):
        polys = [tm.face_verts[tm.face_vert_start[f]:tm.face_vert_start[f + 1]] for f in faces]
        used = np.unique(np.concatenate(polys))
        remap = np.full(len(tm.points), -1, np.int64)
        remap[used] = np.arange(used.size)
        ref = wall_surface(tm.points[used], [remap[p] for p in polys], flow.face_patch[faces], flow.patch_names,
                           tm.face_area[faces])
        new = face_surface(tm.points, tm.face_verts, tm.face_vert_start, faces, flow.face_patch[faces],
                           flow.patch_names, tm.face_area[faces])
        assert len({len(p) for p in polys}) > 1  # faces of several sizes
        assert np.array_equal(np.asarray(ref.points), np.asarray(new.points))
        assert np.array_equal(np.asarray(ref.faces), np.asarray(new.faces))
        for k in ("patch", "area"):
            assert np.array_equal(np.asarray(ref.cell_data[k]), np.asarray(new.cell_data[k]))
    empty = face_surface(tm.points, tm.face_verts, tm.face_vert_start, [], flow.face_patch[:0], flow.patch_names,
                         tm.face_area[:0])
    assert empty.n_cells == 0 and empty.n_points == 0
