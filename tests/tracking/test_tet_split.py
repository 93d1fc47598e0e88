"""Warped cells: the faces' fans chosen again, the cell point moved (tracking/tet_split.py), on two stacked
hexahedra sharing a saddle face and on a snappyHexMesh mesh of OpenFOAM's cyclone tutorial."""

from pathlib import Path

import meshio
import numpy as np
import pytest

from tracking import FlowField, Stick, Tracker
from tracking.errors import MeshError
from tracking.mesh import VolumeMesh, decompose

CYCLONE = Path(__file__).resolve().parents[1] / "data" / "openfoam_cyclone"


def _stacked_hexes(top):
    """Two hexahedra on the unit square: the lower one from z = 0 to a saddle face (corners (1,0) and (0,1) at
    z = 0.05, (0,0) and (1,1) at 0.35), the upper one from it to the flat z = top.  The saddle's low corners have
    the smallest point ids, so the usual fan splits it along the low diagonal: a valley, which the lower cell's
    vertex mean (z = 0.1) lies above, so that one of its tets is negative."""
    at = {"m10": (1, 0, .05), "m01": (0, 1, .05), "m00": (0, 0, .35), "m11": (1, 1, .35),
          "b00": (0, 0, 0), "b10": (1, 0, 0), "b11": (1, 1, 0), "b01": (0, 1, 0),
          "t00": (0, 0, top), "t10": (1, 0, top), "t11": (1, 1, top), "t01": (0, 1, top)}
    names = list(at)
    i = {n: k for k, n in enumerate(names)}
    lower = [i[n] for n in ("b00", "b10", "b11", "b01", "m00", "m10", "m11", "m01")]
    upper = [i[n] for n in ("m00", "m10", "m11", "m01", "t00", "t10", "t11", "t01")]
    m = meshio.Mesh(np.array([at[n] for n in names], float), [("hexahedron", np.array([lower, upper]))])
    m.point_data["U"] = np.tile([0.0, 0.0, 1.0], (len(names), 1))
    return m


def _tet_volumes(tm):
    a, b, c, d = (tm.points[tm.tets[:, i]] for i in range(4))
    return np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a) / 6.0


def _saddle_triangles(tm, cell):
    return sorted(sorted(int(v) for v in t if v < 4) for t in tm.tets[tm.tet_cell == cell] if np.sum(t < 4) == 3)


def test_warped_face_is_fanned_from_an_apex_positive_on_both_sides():
    tm = decompose(VolumeMesh.from_meshio(_stacked_hexes(2.0)))
    vol = _tet_volumes(tm)
    assert vol.min() > 0.0
    assert vol.sum() == pytest.approx(2.0, rel=1e-12)  # the outer faces are planar: the exact volume
    # both cells split the saddle along its high diagonal (points 2 and 3): lower cell 0.25 (the valley's 0.15
    # is what the smallest-index fan gave), upper 1.75
    assert _saddle_triangles(tm, 0) == _saddle_triangles(tm, 1) == [[0, 2, 3], [1, 2, 3]]
    assert tm.cell_volume == pytest.approx([0.25, 1.75], rel=1e-12)
    # the cell points stay the vertex means
    assert np.allclose(tm.points[tm.centre_point], [[0.5, 0.5, 0.1], [0.5, 0.5, 1.1]])


def test_tangled_cell_gets_its_point_moved_inside_its_faces():
    # with the upper cell thin, its vertex mean (z = 0.3) lies below the high diagonal's roof: no apex is
    # positive on both sides, so the valley stays and the lower cell's point moves below it
    tm = decompose(VolumeMesh.from_meshio(_stacked_hexes(0.4)))
    vol = _tet_volumes(tm)
    assert vol.min() > 0.0
    assert vol.sum() == pytest.approx(0.4, rel=1e-12)
    assert _saddle_triangles(tm, 0) == _saddle_triangles(tm, 1) == [[0, 1, 2], [0, 1, 3]]
    assert tm.cell_volume == pytest.approx([0.15, 0.25], rel=1e-12)
    lower, upper = tm.points[tm.centre_point]
    assert np.allclose(upper, [0.5, 0.5, 0.3])
    assert not np.allclose(lower, [0.5, 0.5, 0.1])
    assert np.allclose(tm.cell_centre, [[0.5, 0.5, 0.1], [0.5, 0.5, 0.3]])  # the cells' centres are not moved


@pytest.mark.parametrize("top", [2.0, 0.4])
def test_tracers_cross_the_warped_face(top):
    flow = FlowField.from_meshio(_stacked_hexes(top), velocity="U", density=1.2, viscosity=1.8e-5)
    tr = Tracker(flow, patch_types={"unnamed": "symmetry"}, drag="stokes", max_time=1.0)
    g = np.linspace(0.05, 0.95, 7)
    X = np.array([[x, y, 0.01] for x in g for y in g])
    t_end = top - 0.02
    res = tr.run(X, 1e-7, 1000.0, velocities=np.tile([0.0, 0.0, 1.0], (len(X), 1)), max_time=t_end)
    assert res.counts == {"active": len(X), "stuck": 0, "escaped": 0, "lost": 0}
    assert np.allclose(res.position[:, 2], 0.01 + t_end, atol=1e-9)  # carried straight up at 1 m/s
    assert np.allclose(res.position[:, :2], X[:, :2], atol=1e-12)


def test_a_cell_that_folds_over_is_still_reported():
    pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, -1], [0, 1, 1]], float)
    m = meshio.Mesh(pts, [("hexahedron", np.arange(8)[None, :])])
    with pytest.raises(MeshError, match=r"1 inverted cell\(s\)"):
        decompose(VolumeMesh.from_meshio(m))


@pytest.mark.skipif(not (CYCLONE / "case.foam").exists(), reason="openfoam_cyclone data missing")
def test_snapped_cyclone_mesh_is_split_into_positive_tets_that_fill_it():
    """OpenFOAM's cyclone tutorial on a coarser background box (tests/data/openfoam_cyclone: snappyHexMesh,
    6 768 cells; checkMesh: Mesh OK). The smallest-index fans gave 9 snapped hexahedra at the vortex finder's lip
    tets of both signs, which the decomposition refused, and ~200 polyhedra too, which it accepted with their
    negative tets turned over (overlapping)."""
    flow = FlowField.from_file(CYCLONE, velocity="U", density=1.2, viscosity=1.88e-5)
    tm = flow.mesh
    assert tm.n_cells == 6768
    vol = _tet_volumes(tm)
    assert vol.min() > 0.0
    # the volume the boundary encloses (divergence theorem over the boundary triangles, normals into the fluid):
    # the tets fill it exactly once (turned-over tets would overlap and count twice)
    a, b, c = (tm.points[tm.btri[:, i]] for i in range(3))
    enclosed = -np.einsum("ij,ij->", np.cross(b - a, c - a), a) / 6.0
    assert vol.sum() == pytest.approx(enclosed, rel=1e-9)
    # dust started across the inlet, stick walls: every grain ends stuck, escaped or flying, none lost; the big
    # ones are flung at the walls, the small ones partly follow the flow up the vortex finder
    rng = np.random.default_rng(3)
    inlet = flow.face_patch == flow.patch_index("inlet")
    fc, fn = flow.face_centre[inlet], flow.face_normal[inlet]
    X = fc[rng.integers(0, len(fc), 300)] + 2e-3 * fn[0]
    tr = Tracker(flow, patch_types={"inlet": "inlet", "outlet": "outlet"}, drag="schiller_naumann",
                 gravity=(0, 0, -9.81), wall_models={"walls": Stick()}, max_time=2.0)
    d = np.repeat([1e-6, 30e-6], len(X) // 2)
    res = tr.run(X, d, 2650.0)
    assert res.counts["lost"] == 0
    small, big = res.fate[d == 1e-6], res.fate[d == 30e-6]
    assert np.mean(big == 1) > 0.9 and np.mean(small == 2) > 0.1


def _box_and_a_folded_hex(n):
    """An n x n x n block of unit hexahedra and, apart from it, the folded hexahedron of the test above."""
    g = np.arange(n + 1, dtype=float)
    pts = np.array([[x, y, z] for z in g for y in g for x in g])
    pid = lambda i, j, k: i + (n + 1) * (j + (n + 1) * k)  # noqa: E731
    hexes = [[pid(i, j, k), pid(i + 1, j, k), pid(i + 1, j + 1, k), pid(i, j + 1, k), pid(i, j, k + 1),
              pid(i + 1, j, k + 1), pid(i + 1, j + 1, k + 1), pid(i, j + 1, k + 1)]
             for k in range(n) for j in range(n) for i in range(n)]
    folded = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, -1], [0, 1, 1]], float)
    hexes.append(list(range(len(pts), len(pts) + 8)))
    m = meshio.Mesh(np.vstack([pts, folded + [n + 5.0, 0, 0]]), [("hexahedron", np.array(hexes))])
    m.point_data["U"] = np.tile([1.0, 0.0, 0.0], (len(m.points), 1))
    return m


def test_a_few_cells_no_repair_untangles_are_kept_with_a_note(tmp_path, monkeypatch):
    # 1 tangled cell of 1 001 (the share allowed is 1e-3 of the cells: OpenFOAM's snapped motorBike has 30 of
    # 353 525); with fewer cells it is refused, as the single folded hexahedron above
    m = _box_and_a_folded_hex(10)
    path = tmp_path / "m.vtu"
    m.write(path)
    fresh = FlowField.from_file(path, cache=False)
    note = [n for n in fresh.notes if "tangled cell(s)" in n]
    assert len(note) == 1 and "1 tangled cell(s) of 1001" in note[0] and "cell 1000 at (15.5" in note[0]
    # the note comes back with a cached entry
    monkeypatch.setenv("BOUNCESTICK_CACHE_DIR", str(tmp_path / "cache"))
    first, again = FlowField.from_file(path), FlowField.from_file(path)
    assert list((tmp_path / "cache").iterdir())
    assert again.notes == first.notes == fresh.notes
    with pytest.raises(MeshError, match=r"1 inverted cell\(s\)"):
        decompose(VolumeMesh.from_meshio(_box_and_a_folded_hex(9)))  # 1 of 730


def _hanging_point_pair():
    """Two stacked unit cubes as polyhedra whose shared top/bottom face and front faces meet along the edge
    (0,0,1)-(1,0,1) split by a hanging point m, snapped off the line (as snappyHexMesh leaves them): the usual fans
    of the faces that share the two edges p001-m-p101 all contain the triangle (p001, m, p101)."""
    import pyvista as pv

    names = ["p001", "m", "p101", "p000", "p100", "p110", "p010", "p011", "p111", "p002", "p102", "p112", "p012"]
    at = {"p001": (0, 0, 1), "m": (0.5, -0.02, 1.02), "p101": (1, 0, 1), "p000": (0, 0, 0), "p100": (1, 0, 0),
          "p110": (1, 1, 0), "p010": (0, 1, 0), "p011": (0, 1, 1), "p111": (1, 1, 1), "p002": (0, 0, 2),
          "p102": (1, 0, 2), "p112": (1, 1, 2), "p012": (0, 1, 2)}
    i = {n: k for k, n in enumerate(names)}

    def faces(*fs):
        return [[i[n] for n in f.split()] for f in fs]

    lower = faces("p000 p010 p110 p100", "p000 p100 p101 m p001", "p001 m p101 p111 p011", "p010 p011 p111 p110",
                  "p000 p001 p011 p010", "p100 p110 p111 p101")
    upper = faces("p001 p011 p111 p101 m", "p001 m p101 p102 p002", "p002 p102 p112 p012", "p011 p012 p112 p111",
                  "p001 p002 p012 p011", "p101 p111 p112 p102")
    cells = []
    for fs in (lower, upper):
        flat = [len(fs)] + [v for f in fs for v in [len(f)] + f]
        cells += [len(flat)] + flat
    grid = pv.UnstructuredGrid(np.array(cells), np.array([42, 42]), np.array([at[n] for n in names], float))
    grid.point_data["U"] = np.tile([0.0, 0.0, 1.0], (len(names), 1))
    return grid


def test_faces_that_share_two_edges_are_fanned_without_their_common_triangle(tmp_path):
    path = tmp_path / "hang.vtu"
    _hanging_point_pair().save(path)
    flow = FlowField.from_file(path, cache=False)
    tm = flow.mesh
    vol = _tet_volumes(tm)
    assert vol.min() > 0.0
    a, b, c = (tm.points[tm.btri[:, i]] for i in range(3))
    assert vol.sum() == pytest.approx(-np.einsum("ij,ij->", np.cross(b - a, c - a), a) / 6.0, rel=1e-12)
    # no triangle of the two cells' fans is (p001, m, p101) = points (0, 1, 2)
    tris = {tuple(sorted(int(v) for v in t if v < 13)) for t in tm.tets}
    assert (0, 1, 2) not in tris


def _cyclone_volume_mesh():
    import pyvista as pv

    reader = pv.POpenFOAMReader(str(CYCLONE / "case.foam"))
    reader.disable_all_patch_arrays()
    reader.enable_patch_array("internalMesh")
    return VolumeMesh.from_pyvista(reader.read()["internalMesh"], source="cyclone")


@pytest.mark.skipif(not (CYCLONE / "case.foam").exists(), reason="openfoam_cyclone data missing")
def test_apexes_weighed_in_one_pass_are_those_weighed_face_by_face():
    """tet_split._best_apexes weighs the fans of many faces at once; face by face (each apex's fan joined to each
    of the face's cells, the least smallest tet over them, the largest of those, ties to the smallest vertex id)
    it gives the same (quality, position) for every face of 300 cells of the snapped cyclone mesh, hexahedra,
    prisms and polyhedra, with and without a restriction of the allowed apexes."""
    from tracking.mesh import FACE_TEMPLATES
    from tracking.tet_split import CellFaces, _best_apexes, fan_from, smallest_tet

    vm = _cyclone_volume_mesh()
    tm = decompose(vm)
    cf = CellFaces(vm, FACE_TEMPLATES)
    rng = np.random.default_rng(5)
    items = []
    for c in rng.choice(vm.n_cells, 300, replace=False).tolist():
        for f in cf.faces(c):
            allowed = None if rng.random() < 0.5 else sorted(rng.choice(len(f), 2, replace=False).tolist())
            items.append((f, c, allowed))
    assert {len(f) for f, _, _ in items} >= {3, 4, 5}
    got = _best_apexes(cf, items, tm.points, tm.cell_centre)
    for (f, c, allowed), (q, j) in zip(items, got, strict=True):
        key = tuple(sorted(f))
        sides = [s for s in cf.cells_with(f) if s == c or key in cf.face_keys(s)]
        k = len(f)
        rows = np.repeat(np.asarray(f)[None, :], k, axis=0)
        quality = np.min([smallest_tet(rows, fan_from(rows, np.arange(k)), tm.points,
                                       np.repeat(tm.cell_centre[s][None, :], k, axis=0)) for s in sides], axis=0)
        want = max(range(k) if allowed is None else allowed, key=lambda i: (quality[i], -f[i]))
        assert (q, j) == (quality[want], want)


@pytest.mark.skipif(not (CYCLONE / "case.foam").exists(), reason="openfoam_cyclone data missing")
def test_a_repair_rewrites_the_tets_of_the_faces_it_names_as_a_fresh_fan_would():
    """CellSplit.set_apexes rewrites the rows of the named faces only: the result equals a fresh fan of every
    face, each named one fanned from its apex instead, and the rows of the other faces are unchanged."""
    from tracking.mesh import FACE_TEMPLATES
    from tracking.tet_split import CellSplit, fan, fan_from

    vm = _cyclone_volume_mesh()
    centre_point = len(vm.points) + np.arange(vm.n_cells)
    split = CellSplit(vm, FACE_TEMPLATES, vm.points, centre_point)
    before = split.tets.copy()
    apex = {}
    for faces, _, _ in split.groups[::3]:  # a face of every third group, from its second-smallest vertex
        f = faces[len(faces) // 2]
        apex[tuple(sorted(f.tolist()))] = int(np.sort(f)[1])
    split.set_apexes(apex)
    changed = np.zeros(len(before), dtype=bool)
    for faces, rows, cpt in split.groups:
        tris = fan(faces, vm.points)
        if faces.shape[1] > 3:  # (a triangle is its own fan)
            for i, f in enumerate(faces.tolist()):
                if tuple(sorted(f)) in apex:
                    tris[i] = fan_from(faces[i:i + 1], np.array([f.index(apex[tuple(sorted(f))])]))[0]
        assert np.array_equal(split.tets[rows], CellSplit._tets(tris, cpt))
        changed[rows.ravel()] = (split.tets[rows] != before[rows]).any(axis=2).ravel()
    assert 0 < changed.sum() < 0.01 * len(before)
    assert split.apex == apex
