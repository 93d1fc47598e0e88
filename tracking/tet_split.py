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


def fan(faces, points=None, rtol=1e-4, apex=None):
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
    between it and its neighbour until it gave up.

    ``apex``: {sorted vertex tuple of a face: its apex vertex} (from :func:`better_apexes`), which overrides both
    rules for the faces it names.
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
    if apex:
        named = {key for key in apex if len(key) == k}
        firsts = np.array(sorted({key[0] for key in named}), dtype=faces.dtype)
        for i in np.flatnonzero(np.isin(faces.min(axis=1), firsts)):  # a few rows: the faces that were named
            key = tuple(sorted(faces[i].tolist()))
            if key in named:
                rot[i] = int(np.flatnonzero(faces[i] == apex[key])[0])
    if bad.any() or apex:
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


def fan_quality(face, points, centres) -> np.ndarray:
    """For each apex position j of the polygon ``face`` (k vertex ids, either orientation): :func:`smallest_tet`
    of its fan from vertex j, the least over the points ``centres`` (the face's one or two cell centres)."""
    face = np.asarray(face, dtype=np.int64)
    k = len(face)
    rows = np.repeat(face[None, :], k, axis=0)
    tris = fan_from(rows, np.arange(k))
    return np.min([smallest_tet(rows, tris, points, np.repeat(c[None, :], k, axis=0))
                   for c in np.atleast_2d(centres)], axis=0)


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
    out = {}
    for c, f in flagged:
        key = tuple(sorted(f))
        if key in out:
            continue
        q, j = _best_apex(cell_faces, f, c, points, cell_centre, range(len(f)))
        if q > 0.0:
            out[key] = f[j]
    return out


def _best_apex(cell_faces: CellFaces, f, c: int, points, cell_centre, allowed) -> tuple[float, int]:
    """(its smallest tet, position in f) of the apex among the positions ``allowed`` whose fan's smallest tet
    (:func:`fan_quality`) is largest over the face's cells (c and the other cell with this face); ties: the
    smallest vertex id, so that either cell of the face makes the same choice."""
    key = tuple(sorted(f))
    sides = [s for s in cell_faces.cells_with(f) if s == c or key in cell_faces.face_keys(s)]
    q = fan_quality(f, points, cell_centre[sides])
    j = max(allowed, key=lambda j: (q[j], -f[j]))
    return float(q[j]), int(j)


def duplicate_fan_triangles(tets, tet_cell, in_polyhedron) -> np.ndarray:
    """(cell, a, b, c) rows: fan triangles that two faces of one polyhedron both give (their tets' first three
    vertices; the fourth is the cell point). Two faces sharing two consecutive edges a-m-b (a hanging point m of
    snappyHexMesh, off the line a-b) both contain the triangle (a, m, b) when fanned from a or b; the two tets on
    it cancel and the face matching finds it shared by more than two tets."""
    sel = np.flatnonzero(in_polyhedron)
    if not len(sel):
        return np.zeros((0, 4), dtype=np.int64)
    key = np.column_stack([tet_cell[sel], np.sort(tets[sel, :3], axis=1)])
    rows, count = np.unique(key, axis=0, return_counts=True)
    return rows[count > 1]


def apexes_without(cell_faces: CellFaces, points, cell_centre, triangles) -> dict:
    """Apexes for the faces whose fans give one of ``triangles`` (rows of three vertex ids: a triangle two faces of a
    polyhedron both give, :func:`duplicate_fan_triangles`, or that more than two tets share): for each face of
    each cell that has the triangle's three vertices, of the apexes whose fan does not contain the triangle, the
    one whose smallest tet is largest over the face's two cells (ties: the smallest vertex id). {sorted vertex
    tuple: apex vertex}."""
    out = {}
    for tri in np.asarray(triangles).tolist():
        tri = set(tri)
        for c in cell_faces.cells_with(sorted(tri)):
            for f in cell_faces.faces(int(c)):
                key = tuple(sorted(f))
                if len(f) == 3 or key in out or not tri <= set(f):
                    continue
                k = len(f)
                fans = fan_from(np.repeat(np.asarray(f, dtype=np.int64)[None, :], k, axis=0), np.arange(k))
                free = [j for j in range(k) if not any(set(t) == tri for t in fans[j].tolist())]
                if free:
                    out[key] = f[_best_apex(cell_faces, f, int(c), points, cell_centre, free)[1]]
    return out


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
    the cell point (as :func:`tracking.mesh._split_cells` builds them)."""
    from scipy.optimize import linprog  # only meshes with such cells pay for the import

    moved = []
    rows = np.flatnonzero(np.isin(tet_cell, cells))
    by_cell = np.split(rows[np.argsort(tet_cell[rows], kind="stable")],
                       np.cumsum(np.bincount(tet_cell[rows])[np.unique(tet_cell[rows])])[:-1])
    for group in by_cell:
        c = int(tet_cell[group[0]])
        if centre_point[c] < 0 or np.any(tets[group, 3] != centre_point[c]):
            continue  # a tet cell, or tets not built around the cell point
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
