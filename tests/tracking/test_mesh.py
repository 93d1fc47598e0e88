from pathlib import Path
from types import SimpleNamespace

import meshio
import numpy as np
import pytest
import pyvista as pv

from tracking import FlowField, FlowFieldError, MeshError, PatchError, Tracker, meshgen
from tracking.mesh import VolumeMesh, _polyhedra, decompose
from tracking.tet_split import fan as _fan

CYCLONE = Path(__file__).resolve().parents[1] / "data" / "openfoam_cyclone"


def test_mixed_box_decomposition_is_conforming_and_exact(unit_box):
    kinds = {c.type for c in unit_box.cells}
    assert {"hexahedron", "pyramid", "tetra", "wedge"} <= kinds
    tm = decompose(VolumeMesh.from_meshio(unit_box))
    assert tm.cell_volume.sum() == pytest.approx(1.0, rel=1e-12)
    assert tm.face_area.sum() == pytest.approx(6.0, rel=1e-12)
    # every boundary face normal points into the fluid (towards its cell centre)
    inward = np.einsum("ij,ij->i", tm.face_normal, tm.cell_centre[tm.face_cell] - tm.face_centre)
    assert np.all(inward > 0)
    # neighbour relation is symmetric
    nbr = tm.nbr
    t, i = np.nonzero(nbr >= 0)
    assert np.all(np.any(nbr[nbr[t, i]] == t[:, None], axis=1))
    # boundary faces = the surface cells the generator wrote
    nsurf = sum(len(c.data) for c in unit_box.cells if c.type in ("triangle", "quad"))
    assert tm.n_faces == nsurf


def test_annulus_volume():
    m = meshgen.annulus((6, 24, 2), r_in=1.0, r_out=3.0, height=0.5)
    tm = decompose(VolumeMesh.from_meshio(m))
    # polygonal annulus: exact volume of the polygon ring
    n = 24
    poly = 0.5 * n * np.sin(2 * np.pi / n)
    assert tm.cell_volume.sum() == pytest.approx(poly * (9 - 1) * 0.5, rel=1e-9)


def test_patches_from_tagged_surface_cells():
    m = meshgen.box((4, 3, 2))
    m.point_data["U"] = np.zeros((len(m.points), 3))
    flow = FlowField.from_meshio(m)
    assert set(flow.patch_names) == {"-x", "+x", "-y", "+y", "-z", "+z"}
    for name, axis, sign in (("-x", 0, 1), ("+x", 0, -1), ("+z", 2, -1)):
        sel = flow.face_patch == flow.patch_index(name)
        assert sel.any()
        assert np.allclose(flow.face_normal[sel, axis], sign)


def test_gmsh_file_with_physical_groups(tmp_path):
    m = meshgen.box((4, 3, 2))
    tags = m.cell_data["patch"]
    m.cell_data = {"gmsh:physical": tags, "gmsh:geometrical": tags}
    m.point_data["U"] = np.tile([1.0, 0, 0], (len(m.points), 1))
    path = tmp_path / "box.msh"
    meshio.write(path, m, file_format="gmsh22", binary=True)
    flow = FlowField.from_file(path, velocity="U")
    assert {"-x", "+x"} <= set(flow.patch_names)
    assert "unnamed" not in flow.patch_names


def test_vtu_cell_data_and_patch_files(tmp_path):
    m = meshgen.box((4, 3, 2))
    grid = pv.from_meshio(meshio.Mesh(m.points, [c for c in m.cells if c.type not in ("triangle", "quad")]))
    ncell = grid.n_cells
    grid.cell_data["U"] = np.tile([2.0, 0.0, 0.0], (ncell, 1))
    grid.cell_data["rho"] = np.full(ncell, 1.1)
    path = tmp_path / "box.vtu"
    grid.save(path)
    # one patch from a separate surface file: the x=1 face, re-triangulated
    plane = pv.Plane(center=(1.0, 0.5, 0.5), direction=(1, 0, 0), i_size=1, j_size=1).triangulate()
    plane.save(tmp_path / "out.vtp")
    flow = FlowField.from_file(path, velocity="U", density="rho", patch_files={"outlet": tmp_path / "out.vtp"})
    sel = flow.face_patch == flow.patch_index("outlet")
    assert np.allclose(flow.face_centre[sel, 0], 1.0) and sel.sum() > 0
    assert np.allclose(flow.velocity_at([[0.3, 0.4, 0.5]]), [[2.0, 0, 0]])
    with pytest.raises(FlowFieldError, match="rho"):
        FlowField.from_file(path, velocity="U", density="nope")


def test_errors_name_the_problem(tmp_path):
    with pytest.raises(FlowFieldError, match="not found"):
        FlowField.from_file(tmp_path / "missing.vtu")
    m = meshgen.box((3, 3, 2))
    m.point_data["U"] = np.zeros((len(m.points), 3))
    m.point_data["T"] = np.ones(len(m.points))
    with pytest.raises(FlowFieldError, match=r"'Vel' not found.*'T', 'U'"):
        FlowField.from_meshio(m, velocity="Vel")
    m.point_data["U"][7, 1] = np.nan
    with pytest.raises(FlowFieldError, match=r"1 non-finite.*point \[7\]"):
        FlowField.from_meshio(m, velocity="U")
    m.point_data["U"][7, 1] = 0.0
    flow = FlowField.from_meshio(m, velocity="U")
    with pytest.raises(PatchError, match=r"'inlett' does not exist; patches are"):
        Tracker(flow, patch_types={"inlett": "inlet"}, max_time=1.0)
    with pytest.raises(PatchError, match="not one of"):
        Tracker(flow, patch_types={"-x": "exit"}, max_time=1.0)


def _hex_mesh(z_top):
    pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                    [0, 0, z_top[0]], [1, 0, z_top[1]], [1, 1, z_top[2]], [0, 1, z_top[3]]], float)
    m = meshio.Mesh(pts, [("hexahedron", np.arange(8)[None, :])])
    m.point_data["U"] = np.zeros((8, 3))
    return m


def test_degenerate_and_inverted_cells_are_reported():
    FlowField.from_meshio(_hex_mesh([1, 1, 1, 1]))
    with pytest.raises(MeshError, match=r"1 degenerate cell\(s\).*cell 0 at"):
        FlowField.from_meshio(_hex_mesh([0, 0, 0, 0]))
    with pytest.raises(MeshError, match=r"1 inverted cell\(s\)"):
        FlowField.from_meshio(_hex_mesh([1, 1, -1, 1]))


def test_polyhedron_cells(tmp_path):
    # two unit cubes: one hexahedron, one polyhedron, sharing a face
    pts = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1, 2)], float)

    def pid(x, y, z):
        return x + 3 * y + 6 * z

    hexa = [pid(0, 0, 0), pid(1, 0, 0), pid(1, 1, 0), pid(0, 1, 0), pid(0, 0, 1), pid(1, 0, 1), pid(1, 1, 1),
            pid(0, 1, 1)]
    c = [pid(1, 0, 0), pid(2, 0, 0), pid(2, 1, 0), pid(1, 1, 0), pid(1, 0, 1), pid(2, 0, 1), pid(2, 1, 1),
         pid(1, 1, 1)]
    faces = [[c[0], c[3], c[2], c[1]], [c[4], c[5], c[6], c[7]], [c[0], c[1], c[5], c[4]],
             [c[1], c[2], c[6], c[5]], [c[2], c[3], c[7], c[6]], [c[3], c[0], c[4], c[7]]]
    flat = [len(faces)] + [v for f in faces for v in [len(f)] + f]
    cells = np.array([8] + hexa + [len(flat)] + flat)
    grid = pv.UnstructuredGrid(cells, np.array([12, 42]), pts)
    grid.point_data["U"] = np.tile([1.0, 0.0, 0.0], (len(pts), 1))
    flow = FlowField.from_pyvista(grid)
    assert flow.mesh.cell_volume.sum() == pytest.approx(2.0)
    assert flow.mesh.n_faces == 10
    assert np.allclose(flow.velocity_at([[1.5, 0.5, 0.5], [0.2, 0.9, 0.1]]), [[1, 0, 0], [1, 0, 0]])


def inner_yz(p):
    return np.all((p[:, 1:] > 0.01) & (p[:, 1:] < 0.99), axis=1)


def test_cell_data_modes_and_xdmf(tmp_path):
    """Cell data as given (piecewise constant) or interpolated (cellPoint); XDMF through meshio."""
    m = meshgen.box((6, 4, 3), jitter=0.06)
    vol = [c for c in m.cells if c.type not in ("triangle", "quad")]
    mv = meshio.Mesh(m.points, vol)
    centres = [m.points[c.data].mean(axis=1) for c in vol]
    mv.cell_data["U"] = [np.column_stack([1 + 2 * c[:, 0], 0 * c[:, 0], 0 * c[:, 0]]) for c in centres]
    path = tmp_path / "box.xdmf"
    mv.write(path)
    P = np.array([[0.33, 0.41, 0.52], [0.71, 0.2, 0.8]])
    const = FlowField.from_file(path, velocity="U", cell_data_to_points=False)
    cellpoint = FlowField.from_file(path, velocity="U")
    cell = const.mesh.tet_cell[const.locate(P)]
    assert np.allclose(const.velocity_at(P), const.U[cell])  # the value of the containing cell
    # a linear field: cell-centre values are exact and the least-squares vertex values too
    assert np.allclose(cellpoint.velocity_at(P)[:, 0], 1 + 2 * P[:, 0], atol=1e-9)
    pts = m.points
    inner = np.all((pts > 0.01) & (pts < 0.99), axis=1)
    assert np.allclose(cellpoint.U[: len(pts)][inner, 0], 1 + 2 * pts[inner, 0], atol=1e-6)
    # on a boundary face the centres of a hex layer are coplanar: no normal gradient, a weighted mean
    face = (pts[:, 0] < 1e-12) & inner_yz(pts)
    assert np.all((cellpoint.U[: len(pts)][face, 0] > 1.0) & (cellpoint.U[: len(pts)][face, 0] < 1.0 + 2 / 6))
    assert np.allclose(cellpoint.mesh.points[cellpoint.mesh.centre_point[cell]][:, 0],
                       const.mesh.cell_centre[cell][:, 0])
    with pytest.raises(FlowFieldError, match="cell_data_to_points=False needs"):
        m.point_data["V"] = np.zeros((len(m.points), 3))
        FlowField.from_meshio(m, velocity="V", cell_data_to_points=False)


def test_fan_avoids_slivers_the_same_way_from_both_sides():
    """A quad face whose edge 0-1 carries a hanging mid-edge point (refineHexMesh), nudged off the edge by float32
    round-off (~1e-7 of the coordinates): fanned from its smallest vertex it has a sliver (a triangle of ~1e-7 of
    the face's area, whose tet made the walk bounce between two tets); the fan chosen instead has none, and the
    two cells of the face, which list its vertices in opposite orders, get the same triangles."""
    x = 10.0  # coordinates of ~10 m: float32 rounding ~1e-6 m
    pts = np.array([[x, 0.0, 0.0], [x + 0.1, 0.0, 0.0], [x + 0.1, 0.1, 0.0], [x, 0.1, 0.0],
                    [x + 0.05, 1e-7 * x, 0.0]])  # 4: the hanging point on edge 0-1, off by float32 round-off
    face = np.array([[0, 4, 1, 2, 3]])
    old = np.array([[0, 4, 1], [0, 1, 2], [0, 2, 3]])  # the smallest-vertex fan: (0, 4, 1) is the sliver

    def areas(tris):
        a, b, c = (pts[tris[:, i]] for i in range(3))
        return np.linalg.norm(np.cross(b - a, c - a), axis=1) / 2

    assert 1e-8 < areas(old).min() / areas(old).sum() < 1e-4  # above the old threshold (1e-8), a sliver all the same
    tris = _fan(face, pts)[0]
    assert areas(tris).min() / areas(tris).sum() > 0.1
    back = _fan(face[:, ::-1].copy(), pts)[0]
    assert sorted(map(sorted, tris.tolist())) == sorted(map(sorted, back.tolist()))


@pytest.mark.skipif(not (CYCLONE / "case.foam").exists(), reason="openfoam_cyclone data missing")
def test_polyhedra_read_from_the_grids_face_arrays_match_pyvistas_cells():
    """The polyhedra of a snappyHexMesh mesh (OpenFOAM's cyclone tutorial, 789 of them) read from VTK's face
    arrays in one pass give the faces that pyvista's cell objects give one by one (30x slower), in the same order."""
    reader = pv.POpenFOAMReader(str(CYCLONE / "case.foam"))
    reader.disable_all_patch_arrays()
    reader.enable_patch_array("internalMesh")
    grid = reader.read()["internalMesh"]
    ids = np.flatnonzero(np.asarray(grid.celltypes) == 42)
    assert len(ids) > 100
    by_cell = [(int(i), [list(map(int, f.point_ids)) for f in grid.get_cell(int(i)).faces]) for i in ids]
    assert _polyhedra(grid, ids) == by_cell
    # a VTK without those arrays (before 9.4): cell by cell
    assert _polyhedra(SimpleNamespace(get_cell=grid.get_cell, n_cells=grid.n_cells), ids[:20]) == by_cell[:20]


def test_morton_codes_interleave_the_coordinates_bits():
    """mesh._spread_bits (five shift-and-mask passes) puts bit i of a 20-bit coordinate at bit 3 i, as moving the
    bits one by one does; the Morton order of points on a 4 x 4 x 4 lattice visits each 2 x 2 x 2 octant whole."""
    from tracking.mesh import _morton_order, _spread_bits

    q = np.random.default_rng(2).integers(0, 2**20, 10_000).astype(np.uint64)
    one_by_one = np.zeros(len(q), dtype=np.uint64)
    for bit in range(20):
        one_by_one |= ((q >> np.uint64(bit)) & np.uint64(1)) << np.uint64(3 * bit)
    assert np.array_equal(_spread_bits(q), one_by_one)
    g = np.arange(4.0)
    pts = np.array([[x, y, z] for z in g for y in g for x in g])
    octant = (pts[_morton_order(pts)] >= 2).astype(int) @ [1, 2, 4]
    assert np.array_equal(octant, np.repeat(np.arange(8), 8))
