"""Distance along a duct from its inlet, for every wall face of any duct (a bend, a passage): the coordinate of
a 3-D duct's deposition profile (``profiles``), where no axis of revolution gives one.

The walls of a duct meet its inlet along one rim and its outlet along another. A function phi on the wall's
vertex graph that is harmonic (the graph Laplacian with weights 1/edge length) with phi = 0 on the inlet rim
and phi = 1 on the outlet rim has level sets that run around the duct, one per station: in a straight duct
phi is the axial coordinate over the length (a linear function is harmonic), in a bend of revolution the
angle through the bend over its turn (the angle is harmonic on the flat and the cylindrical walls alike).
phi is turned into a length by the path of its level sets' centroids, each face of a level set weighted by the
length of perimeter it covers (area times |grad phi|; weighting by area alone puts a bend's path 8 mm outside
its centreline in the squareBend tutorial, as the outer wall's band is wider): in a square bend of inner and
outer radius r_i and r_o that path runs at the mean radius (r_i + r_o)/2, the duct's centreline. Each face's
distance is that of the plane across the path, normal to its tangent, through the face, at the path's vertex
nearest the face among those whose phi lies within PHI_WINDOW of the face's (so a U-bend's legs, side by side,
are never confused): a station is then a plane across the duct, not a level set, which near a bend leans (the
outer wall lags). Faces in parts of the wall that touch neither rim (a strut inside the duct) get no distance.
A duct that branches or merges (OpenFOAM's TJunction tutorial: one inlet, two outlets) has more than one inlet
or outlet rim and no single distance along it: the level sets there are a ring in each branch, their centroid
lies between the branches, off the duct, and the branches' faces would be placed short of where they are (up to
200 mm there: its 410 mm path measured as 211 mm); such walls (and two ducts side by side) get no duct profile.
An annular duct's hub and casing are two parts of the wall with a rim each at the one inlet and the one outlet:
phi runs along both, and the stations' centroids lie on the annulus' centreline (``_one_annulus``).
"""

from __future__ import annotations

import numpy as np

from .mapdata import INLET, OUTLET, polygon_geometry, polygons

STATIONS = 100    # level sets of phi whose centroids trace the path, at most
PHI_WINDOW = 0.15  # a face is placed on the path's stations within this much phi of its own
SMOOTHING_PASSES = 3  # of the (1, 2, 1)/4 filter over the path's interior points
BLOCK = 20_000     # faces per block of the face-to-path distances (memory: BLOCK x STATIONS x 3 doubles)


def _rim_vertices(points: np.ndarray, boundary, kind: int) -> np.ndarray:
    """Indices of ``points`` that are vertices of the boundary's faces of patch type ``kind`` (exact match:
    the map and the boundary surface carry the same mesh points)."""
    if boundary is None or "patch_type" not in boundary.cell_data:
        return np.zeros(0, np.int64)
    offsets, conn = polygons(boundary)
    faces = np.flatnonzero(np.asarray(boundary.cell_data["patch_type"]) == kind)
    if not len(faces):
        return np.zeros(0, np.int64)
    sizes = np.diff(offsets)
    take = np.concatenate([conn[offsets[f]: offsets[f] + sizes[f]] for f in faces])
    rim = np.ascontiguousarray(np.asarray(boundary.points, float)[np.unique(take)])
    row = np.dtype((np.void, 3 * 8))  # a point's three coordinates as one key
    mine = np.ascontiguousarray(np.asarray(points, float)).view(row).ravel()
    return np.flatnonzero(np.isin(mine, rim.view(row).ravel())).astype(np.int64)


def duct_path_distance(dep, boundary) -> tuple[np.ndarray, float] | None:
    """(distance from the inlet along the duct for each wall face of ``dep``, NaN for faces in parts touching
    neither rim; the duct's length) or None when the walls share no vertex with an inlet or none with an
    outlet (a body in the flow, not a duct)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.sparse.linalg import spsolve

    points = np.asarray(dep.points, float)
    inlet, outlet = (_rim_vertices(points, boundary, k) for k in (INLET, OUTLET))
    inlet = np.setdiff1d(inlet, outlet)
    if not len(inlet) or not len(outlet):
        return None
    offsets, conn = polygons(dep)
    sizes = np.diff(offsets)
    W = _edge_graph(points, offsets, conn)
    n = len(points)
    _, part = connected_components(W, directed=False)
    if max(_rim_count(W, inlet), _rim_count(W, outlet)) > 1 and not _one_annulus(W, part, inlet, outlet, boundary):
        return None  # branching or merging, or several ducts: no one distance along them (see the module)
    # parts of the wall with no inlet or no outlet vertex have no phi (their system would be singular)
    good = np.isin(part, np.intersect1d(part[inlet], part[outlet]))
    fixed = np.zeros(n, bool)
    fixed[inlet] = fixed[outlet] = True
    phi = np.full(n, np.nan)
    phi[inlet], phi[outlet] = 0.0, 1.0
    free = np.flatnonzero(good & ~fixed)
    if len(free):
        L = (coo_matrix((np.asarray(W.sum(axis=1)).ravel(), (np.arange(n), np.arange(n))), shape=(n, n)) - W).tocsr()
        rhs = -L[free][:, np.flatnonzero(fixed)] @ phi[fixed]
        phi[free] = spsolve(L[free][:, free].tocsc(), rhs)
    phi[~good] = np.nan
    owner = np.repeat(np.arange(len(sizes)), sizes)
    face_phi = np.bincount(owner, weights=phi[conn], minlength=len(sizes)) / sizes
    centres, normals, areas = polygon_geometry(points, offsets, conn)
    known = np.isfinite(face_phi)
    if not known.any():
        return None
    # the centroids of STATIONS level-set bands, from the inlet rim's centroid to the outlet rim's, each face
    # weighted by the perimeter it covers: area x |grad phi|
    # no more stations than rows of faces along the duct (faces / faces around the inlet rim): a band narrower
    # than a face holds part of a row, and its centroid jumps from wall to wall
    stations = int(np.clip(len(sizes) / max(len(inlet), 1), 10, STATIONS))
    band = np.clip((face_phi[known] * stations).astype(np.int64), 0, stations - 1)
    across = areas[known] * _gradient_norm(points, offsets, conn, owner, phi, centres, normals, face_phi)[known]
    weight = np.bincount(band, weights=across, minlength=stations)
    centroid = np.stack([np.bincount(band, weights=across * centres[known, q], minlength=stations)
                         for q in range(3)], axis=1)
    used = weight > 0
    path = np.vstack([_rim_centroid(points, W, inlet), centroid[used] / weight[used, None],
                      _rim_centroid(points, W, outlet)])
    for _ in range(SMOOTHING_PASSES):  # the centroids scatter by a face or so across the duct; each zigzag adds length
        path[1:-1] = 0.25 * path[:-2] + 0.5 * path[1:-1] + 0.25 * path[2:]
    at = np.r_[0.0, (np.flatnonzero(used) + 0.5) / stations, 1.0]
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))]
    distance = np.full(len(sizes), np.nan)
    rows = np.flatnonzero(known)
    for start in range(0, len(rows), BLOCK):
        f = rows[start: start + BLOCK]
        distance[f] = _nearest_on_path(centres[f], face_phi[f], path, at, s)
    return distance, float(s[-1])


def _rim_centroid(points, W, rim) -> np.ndarray:
    """The centroid of a rim by length, as the stations' centroids are weighted by the perimeter their faces cover:
    each rim vertex weighted by half the rim edges at it.  The vertices' plain mean put a 90-degree annular
    sector's path ends at the mean radius of the hub's and the casing's arcs, each with as many vertices, and the
    path's bend there moved the faces near the ends by up to 0.03 of the duct's length."""
    E = W[rim][:, rim].tocoo()
    length = np.bincount(E.row, weights=1.0 / E.data, minlength=len(rim))  # each edge at both its ends
    if not (length > 0).any():
        return points[rim].mean(axis=0)
    return (points[rim] * length[:, None]).sum(axis=0) / length.sum()


def _one_annulus(W, part, inlet, outlet, boundary) -> bool:
    """The walls are the hub and the casing of one annular duct (or of a sector of one): each separate part of the
    wall that meets the inlet and the outlet meets each along one rim, and the inlet and the outlet are one
    surface each (an annulus between the rims).  Two ducts side by side have two inlets; a branching duct has
    two rims in one part.  The level sets of phi then run around both walls at each station, and their centroid
    is on the annulus' centreline (OpenFOAM's SRFSimpleFoam mixer: a 90-degree sector between a hub, with its
    blade, and a casing, which drew no profile: "2 inlet rim(s) to 2 outlet rim(s)")."""
    both = np.intersect1d(part[inlet], part[outlet])
    for c in both:
        if _rim_count(W, inlet[part[inlet] == c]) != 1 or _rim_count(W, outlet[part[outlet] == c]) != 1:
            return False
    return len(both) > 1 and _surface_count(boundary, INLET) == 1 and _surface_count(boundary, OUTLET) == 1


def _surface_count(boundary, kind: int) -> int:
    """The separate surfaces (connected through shared vertices) of the boundary's faces of patch type ``kind``."""
    from scipy.sparse.csgraph import connected_components

    offsets, conn = polygons(boundary)
    faces = np.flatnonzero(np.asarray(boundary.cell_data["patch_type"]) == kind)
    sizes = np.diff(offsets)[faces]
    sub_offsets = np.r_[0, np.cumsum(sizes)]
    sub_conn = np.concatenate([conn[offsets[f]: offsets[f + 1]] for f in faces]) if len(faces) else np.zeros(0, int)
    used = np.unique(sub_conn)
    W = _edge_graph(np.asarray(boundary.points, float), sub_offsets, sub_conn)
    return int(connected_components(W[used][:, used], directed=False)[0]) if len(used) else 0


def rim_counts(dep, boundary) -> tuple[int, int]:
    """(inlet rims, outlet rims) of the walls ``dep``: the separate loops of wall vertices on an inlet and on an
    outlet of ``boundary``; a duct that branches or merges has more than one of either."""
    points = np.asarray(dep.points, float)
    inlet, outlet = (_rim_vertices(points, boundary, k) for k in (INLET, OUTLET))
    W = _edge_graph(points, *polygons(dep))
    return _rim_count(W, np.setdiff1d(inlet, outlet)), _rim_count(W, outlet)


def _edge_graph(points, offsets, conn):
    """The wall's vertex graph: a symmetric sparse matrix with weight 1 / length on each edge of its faces."""
    from scipy.sparse import coo_matrix

    nxt = np.arange(len(conn)) + 1
    nxt[offsets[1:] - 1] = offsets[:-1]
    a, b = conn, conn[nxt]
    length = np.linalg.norm(points[a] - points[b], axis=1)
    ok = length > 0
    a, b, w = a[ok], b[ok], 1.0 / length[ok]
    n = len(points)
    W = coo_matrix((np.r_[w, w], (np.r_[a, b], np.r_[b, a])), shape=(n, n)).tocsr()
    W.sum_duplicates()
    return W


def _rim_count(W, rim) -> int:
    """The number of separate rims among the vertices ``rim`` (connected through the wall's edges between them)."""
    from scipy.sparse.csgraph import connected_components

    return int(connected_components(W[rim][:, rim], directed=False)[0]) if len(rim) else 0


def _gradient_norm(points, offsets, conn, owner, phi, centres, normals, face_phi) -> np.ndarray:
    """|grad phi| on each face: the least-squares gradient in the face's plane from its vertices' phi."""
    d = points[conn] - centres[owner]
    dphi = phi[conn] - face_phi[owner]
    M = np.zeros((len(centres), 3, 3))
    np.add.at(M, owner, d[:, :, None] * d[:, None, :])
    M += normals[:, :, None] * normals[:, None, :] * np.maximum(np.trace(M, axis1=1, axis2=2), 1e-300)[:, None, None]
    rhs = np.zeros((len(centres), 3))
    np.add.at(rhs, owner, d * np.nan_to_num(dphi)[:, None])
    g = np.linalg.solve(M, rhs[:, :, None])[:, :, 0]
    return np.where(np.isfinite(face_phi), np.linalg.norm(g, axis=1), 0.0)


def _nearest_on_path(x, phi, path, at, s) -> np.ndarray:
    """Arc length along ``path`` (its vertices at phi ``at``, arc lengths ``s``) of the station plane through
    each point x: the nearest path vertex among those within PHI_WINDOW of the point's phi, plus the offset along
    the path's tangent there (over two vertices each way: the centroids scatter by a fraction of a face, and a
    segment's own direction would turn that into an error of the duct's half width times its slope)."""
    k2 = np.minimum(np.arange(len(path)) + 2, len(path) - 1)
    k0 = np.maximum(np.arange(len(path)) - 2, 0)
    tangent = path[k2] - path[k0]
    tangent /= np.maximum(np.linalg.norm(tangent, axis=1), 1e-300)[:, None]
    gap = np.linalg.norm(x[:, None, :] - path[None], axis=2)
    gap = np.where(np.abs(at[None] - phi[:, None]) <= PHI_WINDOW, gap, np.inf)
    k = np.argmin(gap, axis=1)
    along = s[k] + np.einsum("fk,fk->f", x - path[k], tangent[k])
    return np.clip(along, 0.0, s[-1])
