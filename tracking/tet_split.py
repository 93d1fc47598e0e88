"""How cells are split into tets (tracking/mesh.py ``decompose``): the fan of each face, and the repairs of warped
cells.

A face polygon is fanned from one of its vertices, the apex; each triangle joined to the cell centre is a tet. The
two cells sharing a face must split it identically (the tet mesh is conforming), so the apex may depend only on the
face, never on which cell asks.

:func:`fan` takes the face's smallest vertex index as apex (OpenFOAM's tet decomposition likewise fans each face
from one base point), or a better apex where that fan has a sliver.  On warped cells (snappyHexMesh's snapped
layers, where a face's four corners are far from a plane) the smallest-index fan can put one tet on the wrong side
of the cell centre: the cell's tets then have volumes of both signs and the walk through them is not defined.
:func:`better_apexes` chooses, for the faces of such cells, the apex whose tets are positive on both sides of the
face, as OpenFOAM's ``polyMeshTetDecomposition::findBasePoint`` does (the first base point whose tets on the owner
and the neighbour side pass a quality test; here the apex with the largest smallest tet).  Where no apex is
positive on both sides, :func:`kernel_points` moves the cell's own point (the vertex mean, which no other cell
uses) to the point of the cell that lies farthest inside all its face triangles, if there is one.
"""

from __future__ import annotations

import numpy as np


def fan(faces, points=None, rtol=1e-4):
    """Fan-triangulate faces (n, k): returns (n, k-2, 3).

    The apex is the face's smallest vertex index (so the two cells sharing a face split it identically), unless
    that fan has a sliver, a triangle of less than rtol of the face's area, as it does where three consecutive
    vertices are (nearly) collinear: the hanging mid-edge points of refineHexMesh and snappyHexMesh, and
    polyDualMesh's faces.  Then the apex is the vertex whose fan's smallest triangle is largest (ties: the
    smallest index), the same choice for both cells since it depends only on the face (OpenFOAM's tet
    decomposition likewise chooses a face base point that gives valid tets, polyMeshTetDecomposition::
    findBasePoint).  The threshold is not a round-off one: coordinates read as float32 (OpenFOAM's and many VTK
    readers) put a collinear point ~1e-7 of the coordinates off its line, and the sliver tet fanned from it (a
    barycentric frame ~1e4 times too steep, pipeCyclic's refined cells) made the walk step back and forth
    between it and its neighbour until it gave up.  The repairs' apexes (:func:`better_apexes`,
    :func:`apexes_without`) override both rules face by face (:meth:`CellSplit.set_apexes`).
    """
    n, k = faces.shape
    rot = np.argmin(faces, axis=1)
    tris = fan_from(faces, rot)
    if points is None or k == 3:
        return tris
    smallest, total = fan_areas(tris, points)
    bad = smallest <= rtol * total
    if bad.any():
        sub = faces[bad]
        order = np.argsort(sub, axis=1, kind="stable")  # candidate apexes by increasing vertex index
        best = order[:, 0].copy()
        best_q = smallest[bad]
        for c in range(1, k):
            q = fan_areas(fan_from(sub, order[:, c]), points)[0]
            better = q > best_q
            best = np.where(better, order[:, c], best)
            best_q = np.where(better, q, best_q)
        rot[np.flatnonzero(bad)] = best  # a face with no good apex keeps its best fan; the volume check reports it
        tris = fan_from(faces, rot)
    return tris


def fan_from(faces, rot):
    n, k = faces.shape
    idx = (rot[:, None] + np.arange(k)[None, :]) % k
    f = np.take_along_axis(faces, idx, axis=1)
    tris = np.empty((n, k - 2, 3), dtype=np.int64)
    tris[:, :, 0] = f[:, :1]
    tris[:, :, 1] = f[:, 1:-1]
    tris[:, :, 2] = f[:, 2:]
    return tris


def fan_areas(tris, points):
    """Per face (row of a fan): (its smallest triangle's area, the total), bit for bit the same from both cells of
    the face (each triangle's vertices taken in index order, the areas summed in increasing order), so that the
    two cells choose the same apex even where two apexes tie."""
    t = np.sort(tris, axis=2)
    a, b, c = (points[t[:, :, i]] for i in range(3))
    area = np.linalg.norm(np.cross(b - a, c - a), axis=2) / 2.0
    return area.min(axis=1), np.sort(area, axis=1).sum(axis=1)


def smallest_tet(faces, tris, points, centres) -> np.ndarray:
    """Per face (row of ``faces``, (n, k) vertex ids, with its fan ``tris`` (n, k-2, 3)): the smallest tet of the
    fan joined to the point ``centres[i]``, as a fraction of the face's pyramid on that point (the polygon's
    vector area dotted with centre - face centre); > 0 when every tet lies on the side of the face the centre is
    on, whichever way the face is oriented. A face whose pyramid is flat gets -inf."""
    p = points[faces]
    area = 0.5 * np.cross(p - p[:, :1], np.roll(p, -1, axis=1) - p[:, :1]).sum(axis=1)  # vector area (n, 3)
    pyramid = np.einsum("ij,ij->i", area, centres - p.mean(axis=1))
    a, b, d = (points[tris[:, :, i]] for i in range(3))
    vol = np.einsum("ijk,ijk->ij", 0.5 * np.cross(b - a, d - a), centres[:, None, :] - a)  # same scale as pyramid
    with np.errstate(divide="ignore", invalid="ignore"):
        q = (vol / pyramid[:, None]).min(axis=1)
    return np.where(pyramid != 0.0, q, -np.inf)


def better_apexes(cell_faces: CellFaces, points, cell_centre, cells) -> dict:
    """Apexes for the faces of ``cells`` (cells whose tets have volumes of both signs, or a near-zero one) whose
    fan from the usual apex has a tet that is not positive: {sorted vertex tuple: apex vertex}, the apex of the
    largest smallest tet over the face's two cells (ties: the smallest vertex id), for the faces where that tet is
    positive.  A face where none is stays as it was, and the decomposition reports its cell."""
    by_size = {}  # the cells' polygons by vertex count, each with its own cell: the fans checked at once
    for c in map(int, cells):
        for f in cell_faces.faces(c):
            if len(f) > 3:
                by_size.setdefault(len(f), []).append((c, f))
    flagged = []
    for items in by_size.values():
        faces = np.array([f for _, f in items], dtype=np.int64)
        q = smallest_tet(faces, fan(faces, points), points, cell_centre[[c for c, _ in items]])
        flagged += [items[i] for i in np.flatnonzero(~(q > 0.0))]
    items, seen = [], set()
    for c, f in flagged:
        key = tuple(sorted(f))
        if key not in seen:
            seen.add(key)
            items.append((f, c, None))
    return {tuple(sorted(f)): f[j] for (f, _, _), (q, j) in zip(items, _best_apexes(cell_faces, items, points,
                                                                                    cell_centre), strict=True)
            if q > 0.0}


def _best_apexes(cell_faces: CellFaces, items, points, cell_centre) -> list:
    """For each (face f, cell c, allowed apex positions or None for all) of ``items``: (its smallest tet, position in
    f) of the allowed apex whose fan's smallest tet (:func:`smallest_tet`) is largest over the face's cells (c and
    the other cell with this face); ties: the smallest vertex id, so that either cell of the face makes the same
    choice.  The fans of all faces of one size are weighed in one pass (one face at a time was 30 s on the
    motorBike tutorial's 36 000 faces)."""
    sides = []
    for f, c, _ in items:
        key = tuple(sorted(f))
        sides.append([s for s in cell_faces.cells_with(f) if s == c or key in cell_faces.face_keys(s)])
    out = [None] * len(items)
    by_size = {}
    for i, (f, _, _) in enumerate(items):
        by_size.setdefault(len(f), []).append(i)
    for k, idx in by_size.items():
        faces = np.array([items[i][0] for i in idx], dtype=np.int64).reshape(len(idx), k)
        allowed = np.ones((len(idx), k), dtype=bool)
        for r, i in enumerate(idx):
            if items[i][2] is not None:
                allowed[r] = False
                allowed[r, list(items[i][2])] = True
        pair_row = np.array([r for r, i in enumerate(idx) for _ in sides[i]], dtype=np.int64)
        pair_cell = np.array([s for i in idx for s in sides[i]], dtype=np.int64)
        rows = np.repeat(faces[pair_row], k, axis=0)  # each face once per apex position, per side
        q_pair = smallest_tet(rows, fan_from(rows, np.tile(np.arange(k), len(pair_row))), points,
                              np.repeat(cell_centre[pair_cell], k, axis=0)).reshape(len(pair_row), k)
        q = np.full((len(idx), k), np.inf)
        np.minimum.at(q, pair_row, q_pair)
        best = np.where(allowed, q, -np.inf).max(axis=1)
        tied = allowed & (q == best[:, None])
        j = np.argmin(np.where(tied, faces, np.iinfo(np.int64).max), axis=1)
        for r, i in enumerate(idx):
            out[i] = (float(q[r, j[r]]), int(j[r]))
    return out


def duplicate_fan_triangles(tets, tet_cell, in_polyhedron) -> np.ndarray:
    """(cell, a, b, c) rows: fan triangles that two faces of one polyhedron both give (their tets' first three
    vertices; the fourth is the cell point). Two faces sharing two consecutive edges a-m-b (a hanging point m of
    snappyHexMesh, off the line a-b) both contain the triangle (a, m, b) when fanned from a or b; the two tets on
    it cancel and the face matching finds it shared by more than two tets."""
    sel = np.flatnonzero(in_polyhedron)
    if not len(sel):
        return np.zeros((0, 4), dtype=np.int64)
    a, b, c = tets[sel, 0], tets[sel, 1], tets[sel, 2]
    lo, hi = np.minimum(np.minimum(a, b), c), np.maximum(np.maximum(a, b), c)
    key = np.column_stack([tet_cell[sel], lo, a + b + c - lo - hi, hi])
    key = key[np.lexsort(key.T[::-1])]  # rows sorted as np.unique(axis=0) sorts them (which was 8x slower)
    same = np.all(key[1:] == key[:-1], axis=1)
    first = np.flatnonzero(same & ~np.concatenate([[False], same[:-1]]))  # the first row of each repeated run
    return key[first]


def apexes_without(cell_faces: CellFaces, points, cell_centre, triangles) -> dict:
    """Apexes for the faces whose fans give one of ``triangles`` (rows of three vertex ids: a triangle two faces of a
    polyhedron both give, :func:`duplicate_fan_triangles`, or that more than two tets share): for each face of
    each cell that has the triangle's three vertices, of the apexes whose fan does not contain the triangle, the
    one whose smallest tet is largest over the face's two cells (ties: the smallest vertex id). {sorted vertex
    tuple: apex vertex}."""
    items, seen = [], set()
    for tri in np.asarray(triangles).tolist():
        tri = set(tri)
        for c in cell_faces.cells_with(sorted(tri)):
            for f in cell_faces.faces(int(c)):
                key = tuple(sorted(f))
                if len(f) == 3 or key in seen or not tri <= set(f):
                    continue
                k = len(f)
                fans = fan_from(np.repeat(np.asarray(f, dtype=np.int64)[None, :], k, axis=0), np.arange(k))
                free = [j for j in range(k) if not any(set(t) == tri for t in fans[j].tolist())]
                if free:
                    seen.add(key)
                    items.append((f, int(c), free))
    return {tuple(sorted(f)): f[j] for (f, _, _), (_, j) in zip(items, _best_apexes(cell_faces, items, points,
                                                                                    cell_centre), strict=True)}


class CellFaces:
    """A volume mesh's cells as face lists (vertex ids), and the cells around a vertex, built only when some cell
    needs its faces' apexes chosen again (:func:`better_apexes`)."""

    def __init__(self, vm, templates):
        n = vm.n_cells
        self.vm, self.templates = vm, templates
        self.block = np.full(n, -1, dtype=np.int64)
        self.row = np.full(n, -1, dtype=np.int64)
        verts, cells = [], []
        for b, (_, conn, ids) in enumerate(vm.blocks):
            self.block[ids] = b
            self.row[ids] = np.arange(len(ids))
            verts.append(conn.ravel())
            cells.append(np.repeat(ids, conn.shape[1]))
        self.poly = {int(cid): [list(map(int, f)) for f in faces] for cid, faces in vm.polyhedra}
        for cid, faces in self.poly.items():
            u = np.unique(np.concatenate([np.asarray(f, dtype=np.int64) for f in faces]))
            verts.append(u)
            cells.append(np.full(len(u), cid, dtype=np.int64))
        v, c = np.concatenate(verts), np.concatenate(cells)
        order = np.argsort(v, kind="stable")
        self._v, self._c = v[order], c[order]

    def faces(self, c: int) -> list:
        if c in self.poly:
            return self.poly[c]
        kind, conn, _ = self.vm.blocks[self.block[c]]
        cv = conn[self.row[c]]
        return [cv[list(t)].tolist() for t in self.templates[kind]]

    def face_keys(self, c: int) -> set:
        return {tuple(sorted(f)) for f in self.faces(c)}

    def cells_with(self, face) -> list:
        """The cells that have every vertex of ``face`` (the face's one or two cells, in increasing order)."""
        common = None
        for v in face:
            lo, hi = np.searchsorted(self._v, [v, v + 1])
            cs = set(self._c[lo:hi].tolist())
            common = cs if common is None else common & cs
        return sorted(common)


def kernel_points(tets, tet_cell, points, cells, centre_point, orientation) -> np.ndarray:
    """For each cell of ``cells`` (whose tets are not all positive): the point inside all its face triangles (its
    tets (tri, point) then all have the orientation ``orientation[c]``, +1 or -1) that lies farthest from the
    nearest, by a linear programme (the Chebyshev centre of the triangles' half-spaces); it is moved there in
    ``points`` when that distance is positive.  Returns the cells whose point moved.  The tets' last column is
    the cell point (as :class:`CellSplit` builds them)."""
    from scipy.optimize import linprog  # only meshes with such cells pay for the import

    moved = []
    rows = np.flatnonzero(np.isin(tet_cell, cells))
    by_cell = np.split(rows[np.argsort(tet_cell[rows], kind="stable")],
                       np.cumsum(np.bincount(tet_cell[rows])[np.unique(tet_cell[rows])])[:-1])
    for group in by_cell:
        c = int(tet_cell[group[0]])
        if centre_point[c] < 0 or np.any(tets[group, 3] != centre_point[c]):
            continue  # a tet cell, or tets not built around the cell point
        # the constraints in the order of their triangles' vertex ids, not of the tets' numbering: the point found
        # then depends only on the cell (HiGHS may end at another point of a tied optimum for another row order)
        group = group[np.lexsort(np.sort(tets[group, :3], axis=1).T[::-1])]
        a, b, d = (points[tets[group, i]] for i in range(3))
        n = orientation[c] * np.cross(b - a, d - a)  # points to the side where the tet is positive
        norm = np.linalg.norm(n, axis=1)
        keep = norm > 0.0
        n, a, norm = n[keep], a[keep], norm[keep]
        size = float(np.ptp(a, axis=0).max())
        res = linprog(np.array([0.0, 0.0, 0.0, -1.0]), A_ub=np.column_stack([-n, norm]),
                      b_ub=-np.einsum("ij,ij->i", n, a), bounds=[(None, None)] * 3 + [(None, size)], method="highs")
        if res.status == 0 and res.x[3] > 1e-6 * size:
            points[centre_point[c]] = res.x[:3]
            moved.append(c)
    return np.array(moved, dtype=np.int64)


class CellSplit:
    """The tets of every cell of a volume mesh, fanned once (:func:`fan`) and rewritten face by face when a repair
    names new apexes (:meth:`set_apexes`): the layout (which rows of ``tets`` each face owns) never changes, so a
    repair costs its faces, not another split of the whole mesh.  Rows: the tetra blocks' cells as they are, then
    block by block each face template's fans, then the polyhedra's faces in file order; a face's tets are
    (tri[0], tri[2], tri[1], cell point).  ``tets``, ``tet_cell``, ``tet_gf`` (the global face id of each tet's
    face), ``face_layout`` ((first global face id, kind, conn) per block) and ``poly_faces`` ({global face id of a
    polyhedron face: its vertex list})."""

    def __init__(self, vm, templates, pts0, centre_point):
        tet_list, cell_list, gf_list = [], [], []
        self.groups = []  # (faces (n, k), their rows in tets (n, k-2), the cells' points (n,))
        gf_next, rows_next = 0, 0
        self.face_layout, self.poly_faces, self.apex = [], {}, {}
        for kind, conn, ids in vm.blocks:
            if len(conn) == 0:
                continue
            self.face_layout.append((gf_next, kind, conn))
            if kind == "tetra":
                tet_list.append(conn.copy())
                cell_list.append(ids)
                gf_list.append(gf_next + 4 * np.arange(len(conn)))  # + opposite-vertex index later
                gf_next += 4 * len(conn)
                rows_next += len(conn)
                continue
            ntmpl = len(templates[kind])
            for fi, tmpl in enumerate(templates[kind]):
                faces = conn[:, list(tmpl)]
                nc, k = faces.shape
                rows = rows_next + np.arange(nc * (k - 2)).reshape(nc, k - 2)
                self.groups.append((faces, rows, centre_point[ids]))
                tet_list.append(self._tets(fan(faces, pts0), centre_point[ids]).reshape(-1, 4))
                cell_list.append(np.repeat(ids, k - 2))
                gf_list.append(np.repeat(gf_next + fi + ntmpl * np.arange(nc), k - 2))
                rows_next += nc * (k - 2)
            gf_next += ntmpl * len(conn)
        self.face_layout.append((gf_next, "polyhedron", None))
        if vm.polyhedra:  # all polyhedron faces at once, fanned in groups of equal size, tets in face order
            pf = [f for _, faces in vm.polyhedra for f in faces]
            self.poly_faces = dict(enumerate(pf, start=gf_next))
            pf_cell = np.repeat(np.array([c for c, _ in vm.polyhedra], dtype=np.int64),
                                [len(faces) for _, faces in vm.polyhedra])
            pf_len = np.fromiter(map(len, pf), dtype=np.int64, count=len(pf))
            tri_start = np.zeros(len(pf) + 1, dtype=np.int64)
            np.cumsum(pf_len - 2, out=tri_start[1:])
            t = np.empty((tri_start[-1], 4), dtype=np.int64)
            for k in np.unique(pf_len):
                sel = np.flatnonzero(pf_len == k)
                faces = np.array([pf[j] for j in sel], dtype=np.int64).reshape(len(sel), k)
                rows = tri_start[sel][:, None] + np.arange(k - 2)
                cpt = centre_point[pf_cell[sel]]
                self.groups.append((faces, rows_next + rows, cpt))
                t[rows] = self._tets(fan(faces, pts0), cpt)
            tet_list.append(t)
            cell_list.append(np.repeat(pf_cell, pf_len - 2))
            gf_list.append(np.repeat(gf_next + np.arange(len(pf)), pf_len - 2))
        self.tets = np.concatenate(tet_list)
        self.tet_cell = np.concatenate(cell_list)
        self.tet_gf = np.concatenate(gf_list)

    @staticmethod
    def _tets(tris, cell_point):
        t = np.empty(tris.shape[:2] + (4,), dtype=np.int64)
        t[:, :, 0] = tris[:, :, 0]
        t[:, :, 1] = tris[:, :, 2]
        t[:, :, 2] = tris[:, :, 1]
        t[:, :, 3] = cell_point[:, None]
        return t

    def set_apexes(self, apex: dict) -> np.ndarray:
        """Fan the faces ``apex`` names ({sorted vertex tuple: apex vertex}) from those apexes, in both cells; the
        choices are kept in ``self.apex``.  Returns the rows of ``tets`` written."""
        self.apex.update(apex)
        written = []
        for faces, rows, cpt in self.groups:
            k = faces.shape[1]
            named = {key for key in apex if len(key) == k}
            if not named or k == 3:  # (a triangle is its own fan, whichever vertex it starts from: as in fan)
                continue
            firsts = np.array(sorted({key[0] for key in named}), dtype=faces.dtype)
            sel = [i for i in np.flatnonzero(np.isin(faces.min(axis=1), firsts)).tolist()  # a few rows
                   if tuple(sorted(faces[i].tolist())) in named]
            if not sel:
                continue
            rot = np.array([int(np.flatnonzero(faces[i] == apex[tuple(sorted(faces[i].tolist()))])[0]) for i in sel])
            self.tets[rows[sel]] = self._tets(fan_from(faces[sel], rot), cpt[sel])
            written.append(rows[sel].ravel())
        return np.concatenate(written) if written else np.zeros(0, dtype=np.int64)
