"""Volume meshes: reading, tet decomposition, connectivity, boundary faces and patches.

Every cell is split into tetrahedra the way OpenFOAM's tet decomposition does it: each face is fan-
triangulated from its vertex with the smallest global index (so the two cells sharing a face split it
identically) and each face triangle is joined to the cell centre. Tetrahedral cells are kept as they are.
Warped cells, where that split gives tets of both signs, are split again (tracking/tet_split.py). The tracker
walks through this conforming tet mesh; every tet remembers its parent cell.

Conventions: boundary triangle normals point INTO the fluid.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from .errors import FlowFieldError, MeshError
from .tet_split import CellFaces, CellSplit, apexes_without, better_apexes, duplicate_fan_triangles, kernel_points

# Faces of the linear VTK cells, ordered with outward normals (right-hand rule).
FACE_TEMPLATES = {
    "tetra": ((0, 1, 3), (1, 2, 3), (2, 0, 3), (0, 2, 1)),
    "hexahedron": ((0, 4, 7, 3), (1, 2, 6, 5), (0, 1, 5, 4), (3, 7, 6, 2), (0, 3, 2, 1), (4, 5, 6, 7)),
    "wedge": ((0, 1, 2), (3, 5, 4), (0, 3, 4, 1), (1, 4, 5, 2), (2, 5, 3, 0)),
    "pyramid": ((0, 3, 2, 1), (0, 1, 4), (1, 2, 4), (2, 3, 4), (3, 0, 4)),
}
NODES = {"tetra": 4, "hexahedron": 8, "wedge": 6, "pyramid": 5}
# VTK cell type ids -> our names (quadratic cells use their corner nodes; voxel is reordered to hex).
VTK_TYPES = {10: "tetra", 24: "tetra", 12: "hexahedron", 25: "hexahedron", 29: "hexahedron",
             13: "wedge", 26: "wedge", 32: "wedge", 14: "pyramid", 27: "pyramid", 11: "voxel",
             42: "polyhedron"}
VTK_SURFACE = {5: 3, 9: 4, 22: 3, 23: 4, 28: 4, 7: 0}  # type -> corner count (0 = polygon)
MESHIO_VOLUME = {"tetra": "tetra", "tetra10": "tetra", "hexahedron": "hexahedron",
                 "hexahedron20": "hexahedron", "hexahedron27": "hexahedron", "wedge": "wedge",
                 "wedge15": "wedge", "wedge18": "wedge", "pyramid": "pyramid", "pyramid13": "pyramid",
                 "pyramid14": "pyramid"}
MESHIO_SURFACE = {"triangle": 3, "triangle6": 3, "quad": 4, "quad8": 4, "quad9": 4, "polygon": 0}


@dataclass
class VolumeMesh:
    """A volume mesh as read from a file, before decomposition.

    ``blocks`` is a list of ``(kind, conn, cell_ids)``; ``polyhedra`` a list of ``(cell_id, faces)``;
    ``point_data``/``cell_data`` are indexed by point id / original cell id; ``surfaces`` holds boundary
    cells found in the file as ``(list_of_vertex_lists, tags)`` with ``tag_names`` ``{tag: name}``.
    """

    points: np.ndarray
    blocks: list
    polyhedra: list = field(default_factory=list)
    point_data: dict = field(default_factory=dict)
    cell_data: dict = field(default_factory=dict)
    surfaces: list = field(default_factory=list)
    tag_names: dict = field(default_factory=dict)
    source: str = "<memory>"

    @property
    def n_cells(self):
        return sum(len(b[2]) for b in self.blocks) + len(self.polyhedra)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_meshio(cls, m, patch_array=None, source="<meshio>"):
        points = np.ascontiguousarray(np.asarray(m.points, dtype=np.float64))
        if points.shape[1] == 2:
            points = np.column_stack([points, np.zeros(len(points))])
        blocks, polys, surf_cells, surf_tags = [], [], [], []
        cell_data = {}
        names = list(m.cell_data.keys())
        ncell = 0
        vol_rows = {name: [] for name in names}
        if patch_array is None:
            for cand in ("gmsh:physical", "patch", "patches", "boundary_id", "medit:ref"):
                if cand in m.cell_data:
                    patch_array = cand
                    break
        for bi, cb in enumerate(m.cells):
            ctype = cb.type
            if ctype in MESHIO_VOLUME:
                kind = MESHIO_VOLUME[ctype]
                conn = np.asarray(cb.data, dtype=np.int64)[:, : NODES[kind]]
                ids = np.arange(ncell, ncell + len(conn))
                blocks.append((kind, np.ascontiguousarray(conn), ids))
                ncell += len(conn)
                for name in names:
                    vol_rows[name].append(np.asarray(m.cell_data[name][bi]))
            elif ctype.startswith("polyhedron"):
                for faces in cb.data:
                    polys.append((ncell, [list(map(int, f)) for f in faces]))
                    ncell += 1
                for name in names:
                    vol_rows[name].append(np.asarray(m.cell_data[name][bi]))
            elif ctype in MESHIO_SURFACE:
                k = MESHIO_SURFACE[ctype]
                data = cb.data if k == 0 else np.asarray(cb.data)[:, :k]
                surf_cells.extend([list(map(int, f)) for f in data])
                if patch_array is not None and patch_array in m.cell_data:
                    surf_tags.append(np.asarray(m.cell_data[patch_array][bi]).reshape(len(data), -1)[:, 0])
                else:
                    surf_tags.append(np.full(len(data), -1))
        for name in names:
            if vol_rows[name]:
                cell_data[name] = np.concatenate(vol_rows[name], axis=0)
        surfaces = []
        if surf_cells:
            surfaces.append((surf_cells, np.concatenate(surf_tags).astype(np.int64)))
        tag_names = {}
        for name, val in (m.field_data or {}).items():
            val = np.atleast_1d(val)
            if len(val) >= 1:
                tag_names[int(val[0])] = name
        pdata = {k: np.asarray(v) for k, v in m.point_data.items()}
        return cls(points, blocks, polys, pdata, cell_data, surfaces, tag_names, source)

    @classmethod
    def from_pyvista(cls, grid, source="<pyvista>"):
        import pyvista as pv

        if not isinstance(grid, pv.UnstructuredGrid):
            grid = grid.cast_to_unstructured_grid()
        points = np.ascontiguousarray(np.asarray(grid.points, dtype=np.float64))
        ctypes = np.asarray(grid.celltypes)
        conn = np.asarray(grid.cell_connectivity, dtype=np.int64)
        off = np.asarray(getattr(grid, "cell_offsets", None) if hasattr(grid, "cell_offsets") else grid.offset,
                         dtype=np.int64)
        blocks, polys, surf_cells = [], [], []
        unknown = sorted(set(np.unique(ctypes).tolist()) - set(VTK_TYPES) - set(VTK_SURFACE) - {1, 2, 3, 4})
        if unknown:
            raise MeshError(f"{source}: unsupported VTK cell type(s) {unknown}")
        for t in np.unique(ctypes):
            t = int(t)
            ids = np.nonzero(ctypes == t)[0]
            if t in VTK_TYPES and VTK_TYPES[t] not in ("polyhedron",):
                kind = VTK_TYPES[t]
                k = 8 if kind == "voxel" else NODES[kind]
                rows = conn[off[ids][:, None] + np.arange(k)]
                if kind == "voxel":
                    rows = rows[:, [0, 1, 3, 2, 4, 5, 7, 6]]
                    kind = "hexahedron"
                blocks.append((kind, np.ascontiguousarray(rows), ids))
            elif t == 42:
                polys += _polyhedra(grid, ids)
            elif t in VTK_SURFACE:
                for i in ids:
                    k = VTK_SURFACE[t] or (off[i + 1] - off[i])
                    surf_cells.append(conn[off[i]: off[i] + k].tolist())
        pdata = {k: np.asarray(grid.point_data[k]) for k in grid.point_data.keys()}
        cdata = {k: np.asarray(grid.cell_data[k]) for k in grid.cell_data.keys()}
        surfaces = []
        if surf_cells:
            surfaces.append((surf_cells, np.full(len(surf_cells), -1, dtype=np.int64)))
        return cls(points, blocks, polys, pdata, cdata, surfaces, {}, source)


def _polyhedra(grid, ids) -> list:
    """[(cell id, its faces as vertex-id lists)] of the polyhedra ``ids`` of a pyvista grid: from the grid's face
    arrays where VTK has them (9.4 on; 1 s for the motorBike tutorial's 37 864 polyhedra), else cell by cell
    through pyvista's cell objects (30 s for those)."""
    try:
        fc = np.asarray(grid.polyhedron_face_connectivity).tolist()
        fo = np.asarray(grid.polyhedron_face_offsets).tolist()
        lc = np.asarray(grid.polyhedron_face_location_connectivity).tolist()
        lo = np.asarray(grid.polyhedron_face_location_offsets).tolist()
    except (AttributeError, TypeError):
        fc = None
    if fc is None or len(lo) != grid.n_cells + 1:
        return [(int(i), [list(map(int, f.point_ids)) for f in grid.get_cell(int(i)).faces]) for i in ids]
    return [(i, [fc[fo[f]:fo[f + 1]] for f in lc[lo[i]:lo[i + 1]]]) for i in ids.tolist()]


def read_volume(path, patch_array=None):
    """Read a volume mesh file with pyvista (VTK formats) or meshio (everything else)."""
    path = os.fspath(path)
    if not os.path.exists(path):
        raise FlowFieldError(f"flow field file not found: {path!r}")
    ext = os.path.splitext(path)[1].lower()
    if ext in (".vtu", ".vtk", ".vtm", ".vtp") and patch_array is None:
        import pyvista as pv

        data = pv.read(path)
        if isinstance(data, pv.MultiBlock):
            data = data.combine()
        return VolumeMesh.from_pyvista(data, source=path)
    import meshio

    try:
        m = meshio.read(path)
    except Exception as exc:  # meshio raises many types
        raise FlowFieldError(f"cannot read flow field file {path!r}: {exc}") from exc
    return VolumeMesh.from_meshio(m, patch_array=patch_array, source=path)


# ---------------------------------------------------------------------- decomposition
@dataclass
class TetMesh:
    """The conforming tet decomposition the tracker walks through."""

    points: np.ndarray  # (np, 3) original points followed by cell centres
    n_orig_points: int
    tets: np.ndarray  # (nt, 4) int64, positive orientation
    tet_cell: np.ndarray  # (nt,) original cell id
    centre_point: np.ndarray  # (ncell,) index of the centre point of each cell, -1 for tet cells
    nbr: np.ndarray  # (nt, 4) neighbour across the face opposite vertex i; -1-b for boundary tri b
    btri: np.ndarray  # (nb, 3) boundary triangles, normal into the fluid
    btri_face: np.ndarray  # (nb,) boundary face id
    face_tri_start: np.ndarray  # (nf+1,) CSR of boundary triangles per face (sorted by face)
    face_tris: np.ndarray
    face_vert_start: np.ndarray  # (nf+1,) CSR of boundary face vertices
    face_verts: np.ndarray
    face_centre: np.ndarray  # (nf, 3) mean of the face's vertices
    face_normal: np.ndarray  # (nf, 3) unit, into the fluid
    face_area: np.ndarray
    face_cell: np.ndarray  # (nf,) owner cell
    cell_volume: np.ndarray  # (ncell,)
    cell_centre: np.ndarray  # (ncell, 3)
    cell_vertices: list  # per block: (conn, ids) to average point values into cell centres
    notes: list = field(default_factory=list)  # what the split says of the mesh (tangled cells it kept)

    @property
    def n_faces(self):
        return len(self.face_centre)

    @property
    def n_cells(self):
        return len(self.cell_volume)


# fields of a TetMesh stored as plain arrays (tracking.cache); cell_vertices is packed per block
TETMESH_ARRAYS = ("points", "tets", "tet_cell", "centre_point", "nbr", "btri", "btri_face", "face_tri_start",
                  "face_tris", "face_vert_start", "face_verts", "face_centre", "face_normal", "face_area",
                  "face_cell", "cell_volume", "cell_centre")


def pack_tetmesh(tm: TetMesh, out: dict, prefix="tm_"):
    """The TetMesh as named arrays in ``out`` (no objects): the inverse of :func:`unpack_tetmesh`."""
    for name in TETMESH_ARRAYS:
        out[prefix + name] = getattr(tm, name)
    out[prefix + "n_orig_points"] = np.array(tm.n_orig_points, dtype=np.int64)
    for i, (conn, ids) in enumerate(tm.cell_vertices):
        out[f"{prefix}cv{i}_conn"] = conn
        out[f"{prefix}cv{i}_ids"] = ids
    out[prefix + "n_cv"] = np.array(len(tm.cell_vertices), dtype=np.int64)


def unpack_tetmesh(arrays: dict, prefix="tm_") -> TetMesh:
    kw = {name: arrays[prefix + name] for name in TETMESH_ARRAYS}
    n_cv = int(arrays[prefix + "n_cv"])
    cv = [(arrays[f"{prefix}cv{i}_conn"], arrays[f"{prefix}cv{i}_ids"]) for i in range(n_cv)]
    return TetMesh(n_orig_points=int(arrays[prefix + "n_orig_points"]), cell_vertices=cv, **kw)


class PreparedVolume:
    """What a FlowField keeps of the volume mesh it was read from, once the tet mesh is built: the point and
    cell arrays by name (read on request, e.g. k and epsilon), the points (a view of the tet mesh's), the cell
    count and the source.  The cell blocks, boundary cells and reader objects are dropped; the polyhedra's
    faces are kept packed and listed on request (``polyhedra``, as in :class:`VolumeMesh`)."""

    blocks = ()
    surfaces = ()

    def __init__(self, points, point_data, cell_data, n_cells, source, poly=None):
        self.points = points
        self.point_data = point_data
        self.cell_data = cell_data
        self.n_cells = int(n_cells)
        self.source = source
        self.tag_names = {}
        empty = np.zeros(0, dtype=np.int64)
        self.poly = poly or {"cell": empty, "face_start": np.zeros(1, np.int64), "vert_start": np.zeros(1, np.int64),
                             "verts": empty}

    @classmethod
    def of(cls, vm: VolumeMesh, tm: TetMesh):
        cells = [c for c, _ in vm.polyhedra]
        faces = [f for _, fs in vm.polyhedra for f in fs]
        face_start = np.zeros(len(cells) + 1, dtype=np.int64)
        np.cumsum([len(fs) for _, fs in vm.polyhedra], out=face_start[1:])
        vert_start = np.zeros(len(faces) + 1, dtype=np.int64)
        np.cumsum([len(f) for f in faces], out=vert_start[1:])
        verts = np.array([v for f in faces for v in f], dtype=np.int64)
        poly = {"cell": np.array(cells, dtype=np.int64), "face_start": face_start, "vert_start": vert_start,
                "verts": verts}
        return cls(tm.points[: tm.n_orig_points], dict(vm.point_data), dict(vm.cell_data), vm.n_cells, vm.source,
                   poly)

    @property
    def polyhedra(self):
        p = self.poly
        fs, vs, v = p["face_start"], p["vert_start"], p["verts"]
        return [(int(c), [v[vs[f]:vs[f + 1]].tolist() for f in range(fs[i], fs[i + 1])])
                for i, c in enumerate(p["cell"])]


#: tangled cells that no repair untangles are kept (with a note) while they are at most this share of the mesh's
#: cells (the snapped motorBike tutorial: 30 of 353 525 once its shared fan triangles are fanned away); more,
#: and the mesh is refused as inverted
TANGLED_SHARE = 1e-3


def _cell_error(kind, ids, centres, what):
    ids = np.asarray(ids)
    show = ", ".join(f"cell {int(i)} at ({c[0]:.4g}, {c[1]:.4g}, {c[2]:.4g})"
                     for i, c in zip(ids[:5], centres[ids[:5]], strict=True))
    more = "" if len(ids) <= 5 else f" and {len(ids) - 5} more"
    return MeshError(f"{len(ids)} {kind} cell(s) ({what}): {show}{more}")


def decompose(vm: VolumeMesh) -> TetMesh:
    pts0 = vm.points
    npt0 = len(pts0)
    ncell = vm.n_cells
    if ncell == 0:
        raise MeshError(f"{vm.source}: the mesh has no volume cells (tetra/hexahedron/wedge/pyramid/polyhedron)")
    cell_centre = np.zeros((ncell, 3))
    is_tetcell = np.zeros(ncell, dtype=bool)
    cell_vertices = []
    for kind, conn, ids in vm.blocks:
        if len(conn) == 0:
            continue
        if conn.max() >= npt0 or conn.min() < 0:
            raise MeshError(f"{vm.source}: {kind} connectivity refers to point ids outside 0..{npt0 - 1}")
        cell_centre[ids] = pts0[conn].mean(axis=1)
        cell_vertices.append((conn, ids))
        if kind == "tetra":
            is_tetcell[ids] = True
    by_size = {}  # polyhedra grouped by vertex count: one (conn, ids) block per size, not one per cell
    for cid, faces in vm.polyhedra:
        verts = np.unique(np.concatenate([np.asarray(f) for f in faces]))
        cell_centre[cid] = pts0[verts].mean(axis=0)
        rows, cids = by_size.setdefault(len(verts), ([], []))
        rows.append(verts)
        cids.append(cid)
    for k in sorted(by_size):
        rows, cids = by_size[k]
        cell_vertices.append((np.array(rows, dtype=np.int64).reshape(len(rows), k), np.array(cids, dtype=np.int64)))
    centre_point = np.full(ncell, -1, dtype=np.int64)
    nontet = np.nonzero(~is_tetcell)[0]
    centre_point[nontet] = npt0 + np.arange(len(nontet))
    points = np.vstack([pts0, cell_centre[nontet]])

    # a polyhedron whose two faces share two consecutive edges (a hanging point of snappyHexMesh between them)
    # can get the same fan triangle from both: those faces are fanned again without it. A warped cell (snapped
    # layers) can get tets of both signs: then its faces are fanned again from apexes positive on both sides, and
    # a cell still tangled gets its point moved inside its faces (tracking/tet_split.py). The mesh is split once;
    # a repair rewrites the tets of the faces it fans again, and the checks are made again after each.
    poly_cells = np.zeros(ncell, dtype=bool)
    for cid, _ in vm.polyhedra:
        poly_cells[cid] = True
    split = CellSplit(vm, FACE_TEMPLATES, pts0, centre_point)
    tets, tet_cell = split.tets, split.tet_cell  # (rewritten in place by the repairs)
    poly_tet = poly_cells[tet_cell] if len(vm.polyhedra) else None
    apex, done, faces_of = split.apex, set(), None  # (the apexes the repairs chose, {sorted face: vertex})
    vol6 = _six_volumes(points, tets)  # (kept up to date row by row: a repair changes a few tets)
    while True:
        cell_volume = np.bincount(tet_cell, weights=vol6, minlength=ncell) / 6.0
        scale = np.abs(cell_volume)[tet_cell] * 6.0
        degenerate = np.abs(vol6) <= 1e-10 * np.maximum(scale, 1e-300)
        neg = vol6 < 0
        nneg = np.bincount(tet_cell, weights=neg.astype(float), minlength=ncell)
        ntet = np.bincount(tet_cell, minlength=ncell)
        mixed = (nneg > 0) & (nneg < ntet)
        bad = np.union1d(np.unique(tet_cell[degenerate]), np.flatnonzero(mixed))
        twice = duplicate_fan_triangles(tets, tet_cell, poly_tet) if poly_tet is not None else ()
        if len(twice) and len(done) < 6:  # (a repair of another kind can make new ones: checked after each repair)
            done.add(f"shared{len(done)}")
            faces_of = faces_of or CellFaces(vm, FACE_TEMPLATES)
            fixed = apexes_without(faces_of, points, cell_centre, twice[:, 1:])
            if fixed and any(apex.get(k) != v for k, v in fixed.items()):
                rows = split.set_apexes(fixed)
                vol6[rows] = _six_volumes(points, tets[rows])
                continue
        if len(bad) and "apex" not in done:
            done.add("apex")
            faces_of = faces_of or CellFaces(vm, FACE_TEMPLATES)
            better = {k: v for k, v in better_apexes(faces_of, points, cell_centre, bad).items() if k not in apex}
            if better:
                rows = split.set_apexes(better)
                vol6[rows] = _six_volumes(points, tets[rows])
                continue
        if len(bad) and "point" not in done:
            done.add("point")
            moved = kernel_points(tets, tet_cell, points, bad, centre_point, np.where(cell_volume < 0, -1.0, 1.0))
            if len(moved):
                rows = np.flatnonzero(np.isin(tet_cell, moved))
                vol6[rows] = _six_volumes(points, tets[rows])
                continue
        # the face matching: a triangle that more than two tets share (the fans of faces that share two
        # consecutive edges, in different cells) is fanned away too
        triangles, order, same = _tet_faces(tets, len(points))
        triple = same[1:] & same[:-1]
        if triple.any() and len(done) < 8:
            done.add(f"triple{len(done)}")
            faces_of = faces_of or CellFaces(vm, FACE_TEMPLATES)
            fixed = apexes_without(faces_of, points, cell_centre,
                                   np.unique(triangles(order[np.flatnonzero(triple)]), axis=0))
            if fixed and any(apex.get(k) != v for k, v in fixed.items()):
                rows = split.set_apexes(fixed)
                vol6[rows] = _six_volumes(points, tets[rows])
                continue
        break
    del triangles
    # renumber the tets along a Morton (Z-order) curve of their centres: a walk then touches memory that
    # neighbouring steps and neighbouring particles share (once, on the final split; the face matching's sorted
    # rows follow the tets to their new numbers)
    perm = _morton_order(points[tets].mean(axis=1))
    tets = np.ascontiguousarray(tets[perm])
    tet_cell, tet_gf = tet_cell[perm], split.tet_gf[perm]
    neg, degenerate = neg[perm], degenerate[perm]
    cell_volume = np.bincount(tet_cell, weights=vol6[perm], minlength=ncell) / 6.0  # (summed in the tets' order)
    face_layout, poly_faces = split.face_layout, split.poly_faces
    del split
    tet_is_cell = is_tetcell[tet_cell]
    new_number = np.empty_like(perm)
    new_number[perm] = np.arange(len(perm))
    order = 4 * new_number[order // 4] + order % 4
    # ---- orientation, degenerate and inverted cells
    if degenerate.any():
        bad = np.unique(tet_cell[degenerate])
        raise _cell_error("degenerate", bad, cell_centre, "zero or near-zero volume")
    notes = []
    tangled = np.flatnonzero(mixed)
    if len(tangled) and (len(tangled) > TANGLED_SHARE * ncell and not poly_cells[tangled].all()):
        raise _cell_error("inverted", np.flatnonzero(mixed & ~poly_cells), cell_centre,
                          "tangled: its tet decomposition has volumes of both signs")
    if len(tangled):  # a few snapped cells (or polyhedra) that no repair untangles: kept, and said
        show = ", ".join(f"cell {int(i)} at ({c[0]:.4g}, {c[1]:.4g}, {c[2]:.4g})"
                         for i, c in zip(tangled[:3], cell_centre[tangled[:3]], strict=True))
        notes.append(f"{vm.source}: {len(tangled)} tangled cell(s) of {ncell} that no fan or moved point untangles "
                     f"(tracking/tet_split.py) are tracked with their negative tets turned over, so a particle's "
                     f"walk through them is approximate: {show}" + (" ..." if len(tangled) > 3 else ""))
    # all-negative cells use the mirrored node ordering convention: just flip them (and polyhedra per tet)
    swap = neg
    tets[swap, 1], tets[swap, 2] = tets[swap, 2].copy(), tets[swap, 1].copy()
    cell_volume = np.abs(cell_volume)

    # ---- face matching (the sort done in the loop above, before the flips: a flipped tet's faces opposite its
    # vertices 1 and 2 swapped places with them, rows 4t+1 and 4t+2)
    nt = len(tets)
    opp = np.array([[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]])
    local = order % 4
    moved_face = swap[order // 4] & ((local == 1) | (local == 2))
    order = np.where(moved_face, order - local + 3 - local, order)
    if np.any(same[1:] & same[:-1]):
        i = np.nonzero(same[1:] & same[:-1])[0][0]
        t = order[i] // 4
        raise MeshError(f"{vm.source}: a face is shared by more than two cells near cell {int(tet_cell[t])} "
                        f"at {cell_centre[tet_cell[t]]}")
    nbr = np.full(4 * nt, -1, dtype=np.int64)
    ia = np.nonzero(same)[0]
    fa, fb = order[ia], order[ia + 1]
    nbr[fa] = fb // 4
    nbr[fb] = fa // 4
    bpos = np.nonzero(nbr < 0)[0]  # boundary tet faces
    btet, bloc = bpos // 4, bpos % 4
    nb = len(bpos)
    nbr[bpos] = -1 - np.arange(nb)
    nbr = nbr.reshape(nt, 4)
    # each boundary triangle must be a cell face
    inner = ~tet_is_cell[btet] & (bloc != 3)
    if inner.any():
        t = btet[np.nonzero(inner)[0][0]]
        raise MeshError(f"{vm.source}: non-conforming mesh: an internal face near cell {int(tet_cell[t])} "
                        f"at {cell_centre[tet_cell[t]]} has no neighbour")
    gf = tet_gf[btet] + np.where(tet_is_cell[btet], bloc, 0)
    ufaces, btri_face = np.unique(gf, return_inverse=True)
    btri = tets[btet[:, None], opp[bloc]]  # (nb, 3)
    # orient into the fluid (towards the opposite vertex)
    pa, pb, pc = (points[btri[:, i]] for i in range(3))
    nrm = np.cross(pb - pa, pc - pa)
    pd = points[tets[btet, bloc]]
    flip = np.einsum("ij,ij->i", nrm, pd - pa) < 0
    btri[flip, 1], btri[flip, 2] = btri[flip, 2].copy(), btri[flip, 1].copy()
    nrm[flip] *= -1
    nf = len(ufaces)
    order_f = np.argsort(btri_face, kind="stable")
    face_tri_start = np.zeros(nf + 1, dtype=np.int64)
    np.cumsum(np.bincount(btri_face, minlength=nf), out=face_tri_start[1:])
    face_tris = order_f.astype(np.int64)
    area2 = np.linalg.norm(nrm, axis=1)
    face_area = np.bincount(btri_face, weights=area2, minlength=nf) / 2.0
    fn = np.stack([np.bincount(btri_face, weights=nrm[:, k], minlength=nf) for k in range(3)], axis=1)
    fn /= np.maximum(np.linalg.norm(fn, axis=1), 1e-300)[:, None]
    fvs, fv = _face_polygons(ufaces, face_layout, poly_faces, btri, face_tri_start, face_tris, points, fn)
    cnt = np.diff(fvs)
    fc = np.stack([np.bincount(np.repeat(np.arange(nf), cnt), weights=points[fv, k], minlength=nf)
                   for k in range(3)], axis=1) / cnt[:, None]
    face_cell = tet_cell[btet[face_tris[face_tri_start[:-1]]]]
    return TetMesh(points, npt0, tets, tet_cell, centre_point, nbr, np.ascontiguousarray(btri),
                   btri_face.astype(np.int64), face_tri_start, face_tris, fvs, fv, fc, fn, face_area,
                   face_cell, cell_volume, cell_centre, cell_vertices, notes)


def _six_volumes(points, tets):
    """Six times the signed volume of each tet (a, b, c, d): (b - a) x (c - a) . (d - a)."""
    a, b, c, d = (points[tets[:, i]] for i in range(4))
    return np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a)


def _tet_faces(tets, n_points):
    """(triangles, order, same): a function giving the sorted vertex triples of rows of the tets' faces (row 4 t + i:
    the face of tet t opposite its vertex i), the rows in the triples' sorted order, and whether each row in that
    order has the same triple as the next (the order within equal triples is arbitrary)."""
    opp = np.array([[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]])
    a, b, c = (tets[:, opp[:, j]].ravel() for j in range(3))  # (4nt,) each, row = 4*t + i
    lo, hi = np.minimum(np.minimum(a, b), c), np.maximum(np.maximum(a, b), c)
    mid = a + b + c - lo - hi
    del a, b, c
    if n_points < 2**21:  # the triple packed in one int64 (three columns sorted at once were 2.5x slower)
        key = (lo << 42) | (mid << 21) | hi
        del lo, mid, hi
        order = np.argsort(key)
        sk = key[order]
        mask = 2**21 - 1
        return (lambda rows: np.column_stack([key[rows] >> 42, (key[rows] >> 21) & mask, key[rows] & mask]),
                order, sk[1:] == sk[:-1])
    tri = np.column_stack([lo, mid, hi])
    order = np.lexsort((hi, mid, lo))
    st = tri[order]
    return (lambda rows: tri[rows]), order, np.all(st[1:] == st[:-1], axis=1)


def _morton_order(c):
    """Order of the points c (n, 3) along a Morton curve: each coordinate quantised to 20 bits over the points' box,
    the bits interleaved (bit i of axis a at bit 3 i + a of the code), codes sorted (stable)."""
    lo, hi = c.min(axis=0), c.max(axis=0)
    q = ((c - lo) / np.maximum(hi - lo, 1e-300) * (2**20 - 1)).astype(np.uint64)
    code = _spread_bits(q[:, 0])
    code |= _spread_bits(q[:, 1]) << np.uint64(1)
    code |= _spread_bits(q[:, 2]) << np.uint64(2)
    return np.argsort(code, kind="stable")


def _spread_bits(v):
    """Bit i of v (uint64 < 2**21) moved to bit 3 i: five shift-and-mask passes instead of one per bit."""
    v = v & np.uint64(0x1FFFFF)
    for shift, mask in ((32, 0x1F00000000FFFF), (16, 0x1F0000FF0000FF), (8, 0x100F00F00F00F00F),
                        (4, 0x10C30C30C30C30C3), (2, 0x1249249249249249)):
        v = (v | (v << np.uint64(shift))) & np.uint64(mask)
    return v


def _face_polygons(ufaces, face_layout, poly_faces, btri, face_tri_start, face_tris, points, normal):
    """The boundary faces as polygons: CSR (start, vertices), vertices in the cell face's cyclic order,
    turned so that the right-hand rule gives the normal into the fluid.

    The vertex order is taken from the cell's face template (or the polyhedron's face list), never from
    the fan triangles: the set of fan-triangle vertices in order of appearance is not cyclic for a quad
    fanned from its smallest vertex, and a polygon drawn in that order is a bow-tie of zero area.
    """
    nf = len(ufaces)
    lens = np.zeros(nf, dtype=np.int64)
    groups = []  # (face rows, (rows, k) vertex array)
    starts = np.array([g[0] for g in face_layout], dtype=np.int64)
    block = np.searchsorted(starts, ufaces, side="right") - 1
    for bi, (g0, kind, conn) in enumerate(face_layout):
        rows = np.flatnonzero(block == bi)
        if rows.size == 0:
            continue
        if kind == "polyhedron":
            for r in rows:
                verts = np.asarray(poly_faces[int(ufaces[r])], dtype=np.int64)[None, :]
                groups.append((np.array([r]), verts))
            continue
        if kind == "tetra":  # the face is one boundary triangle: any order of three vertices is cyclic
            groups.append((rows, btri[face_tris[face_tri_start[rows]]]))
            continue
        nft = len(FACE_TEMPLATES[kind])
        local = ufaces[rows] - g0
        cell, fi = local // nft, local % nft
        for j, tmpl in enumerate(FACE_TEMPLATES[kind]):
            sel = fi == j
            if sel.any():
                groups.append((rows[sel], conn[cell[sel]][:, list(tmpl)]))
    for rows, verts in groups:
        lens[rows] = verts.shape[1]
    start = np.zeros(nf + 1, dtype=np.int64)
    np.cumsum(lens, out=start[1:])
    out = np.empty(start[-1], dtype=np.int64)
    for rows, verts in groups:
        out[start[rows][:, None] + np.arange(verts.shape[1])] = verts
    # Newell's normal of each polygon; reverse the polygons that face out of the fluid
    face_of = np.repeat(np.arange(nf), lens)
    nxt = np.arange(len(out)) + 1
    nxt[start[1:] - 1] = start[:-1]
    cr = np.cross(points[out], points[out[nxt]])
    newell = np.stack([np.bincount(face_of, weights=cr[:, k], minlength=nf) for k in range(3)], axis=1)
    flip = np.einsum("ij,ij->i", newell, normal) < 0
    if flip.any():
        pos = np.arange(len(out)) - start[face_of]
        rev = flip[face_of]
        src = np.where(rev, start[face_of] + lens[face_of] - 1 - pos, np.arange(len(out)))
        out = out[src]
    return start, out


# ---------------------------------------------------------------------- point values
def cell_to_point(tm: TetMesh, values):
    """Cell-centre values to mesh points by an inverse-distance-weighted least-squares linear fit over the
    cells sharing each point (exact for linear fields wherever the surrounding centres span 3-D, also at
    boundary points).  Where they do not (box corners, one-cell-thick 2-D meshes) a small ridge on the
    gradient leaves the unresolved directions flat, i.e. a weighted mean.
    """
    values = np.asarray(values, dtype=np.float64)
    shape = values.shape[1:]
    v2 = values.reshape(len(values), -1)
    npt = tm.n_orig_points
    M = np.zeros((npt, 4, 4))
    rhs = np.zeros((npt, 4, v2.shape[1]))
    for conn, ids in tm.cell_vertices:
        dx = tm.cell_centre[ids][:, None, :] - tm.points[conn]  # (nc, k, 3)
        d = np.linalg.norm(dx, axis=2)
        w = 1.0 / np.maximum(d, 1e-300)
        phi = np.concatenate([np.ones(dx.shape[:2] + (1,)), dx], axis=2)
        flat = conn.ravel()
        pw = (phi * w[:, :, None]).reshape(-1, 4)
        ph = phi.reshape(-1, 4)
        for a in range(4):
            for b in range(a, 4):
                np.add.at(M[:, a, b], flat, pw[:, a] * ph[:, b])
            vals = np.repeat(v2[ids][:, None, :], conn.shape[1], axis=1).reshape(-1, v2.shape[1])
            for c in range(v2.shape[1]):
                np.add.at(rhs[:, a, c], flat, pw[:, a] * vals[:, c])
    iu = np.triu_indices(4, 1)
    M[:, iu[1], iu[0]] = M[:, iu[0], iu[1]]
    # scale the gradient unknowns by the local spacing for a well-conditioned pseudo-inverse
    h = np.sqrt(np.maximum(M[:, 1, 1] + M[:, 2, 2] + M[:, 3, 3], 1e-300) / np.maximum(M[:, 0, 0], 1e-300))
    S = np.ones((npt, 4))
    S[:, 1:] = 1.0 / h[:, None]
    Ms = M * S[:, :, None] * S[:, None, :]
    # a small ridge on the gradient unknowns only: points whose cells do not determine a gradient
    # direction (corners, one-cell-thick meshes) get no gradient there, i.e. a weighted mean
    ridge = 1e-6 * Ms[:, 0, 0] + 1e-300
    for q in (1, 2, 3):
        Ms[:, q, q] += ridge
    Ms[:, 0, 0] += 1e-300
    sol = np.linalg.solve(Ms, rhs * S[:, :, None])
    out = sol[:, 0, :]
    unused = M[:, 0, 0] == 0
    out[unused] = 0.0
    return out.reshape((npt,) + shape)


def centre_values(tm: TetMesh, point_values):
    """Mean of a cell's vertex values, for the cell-centre points."""
    pv = np.asarray(point_values, dtype=np.float64)
    out = np.zeros((tm.n_cells,) + pv.shape[1:])
    for conn, ids in tm.cell_vertices:
        out[ids] = pv[conn].mean(axis=1)
    return out


def extend_to_tet_points(tm: TetMesh, vertex_values, cell_values=None):
    """Values at all tet points: mesh vertices, then cell centres (cell value if given, else vertex mean)."""
    cv = centre_values(tm, vertex_values) if cell_values is None else np.asarray(cell_values, np.float64)
    nontet = tm.centre_point >= 0
    return np.ascontiguousarray(np.concatenate([np.asarray(vertex_values, np.float64), cv[nontet]], axis=0))
