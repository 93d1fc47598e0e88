"""Small generated meshes that mix hexahedra, pyramids, tetrahedra and wedges (for tests and benchmarks).

A structured block of nx*ny*nz 'bricks' is mapped by a coordinate function.  Each brick is one of
  'H'  one hexahedron,
  'W'  two wedges (prisms extruded along k, split along the brick's (0,0)-(1,1) diagonal),
  'C'  a centre node joined to every brick face: a pyramid on a quad face, two tetrahedra on a face
       split into triangles,
  'T'  six tetrahedra (Kuhn split, every face split along its min-corner/max-corner diagonal),
  'X'  no cell (a hole: solid; its faces become unnamed boundary faces, i.e. walls).
Faces are shared conformingly: a 'C' brick splits a face exactly when its neighbour does.
Boundary faces are returned as surface cells tagged with patch ids (like Gmsh physical groups).
"""

from __future__ import annotations

import numpy as np

KUHN = ((0, 1, 3, 7), (0, 3, 2, 7), (0, 2, 6, 7), (0, 6, 4, 7), (0, 4, 5, 7), (0, 5, 1, 7))


def mixed_block(shape, kinds, mapping=None, periodic_j=False, jitter=0.0, seed=0, patch_of=None):
    """Build a conforming mixed-element mesh.

    shape: (nx, ny, nz) bricks; kinds: callable (i, j, k) -> 'H' | 'W' | 'C' | 'T' or an array of those;
    mapping: callable (u, v, w) arrays in [0,1] -> (x, y, z) arrays; periodic_j joins j=ny to j=0;
    jitter: random displacement of interior nodes as a fraction of the local spacing;
    patch_of: callable (face centre (3,), outward axis label like '-x', '+k') -> patch name.
    Returns a meshio.Mesh with volume cells and tagged boundary surface cells ('patch' cell data,
    names in field_data).
    """
    import meshio

    nx, ny, nz = shape
    nyn = ny if periodic_j else ny + 1
    ii, jj, kk = np.meshgrid(np.arange(nx + 1), np.arange(nyn), np.arange(nz + 1), indexing="ij")
    u, v, w = ii / nx, jj / ny, kk / nz
    if jitter > 0:
        rng = np.random.default_rng(seed)
        interior = (ii > 0) & (ii < nx) & (kk > 0) & (kk < nz)
        if not periodic_j:
            interior &= (jj > 0) & (jj < ny)
        for arr, n in ((u, nx), (v, ny), (w, nz)):
            arr += np.where(interior, rng.uniform(-jitter, jitter, arr.shape) / n, 0.0)
    if mapping is None:
        x, y, z = u, v, w
    else:
        x, y, z = mapping(u, v, w)
    points = [np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)]
    npts = points[0].shape[0]

    def nid(i, j, k):
        if periodic_j:
            j = j % ny
        return (i * nyn + j) * (nz + 1) + k

    if callable(kinds):
        kind = np.array([[[kinds(i, j, k) for k in range(nz)] for j in range(ny)] for i in range(nx)])
    else:
        kind = np.asarray(kinds)

    def kind_at(i, j, k):
        if periodic_j:
            j = j % ny
        if 0 <= i < nx and 0 <= j < ny and 0 <= k < nz and kind[i, j, k] != "X":
            return kind[i, j, k]
        return None

    # face split decision: face given by axis a and its min corner (i,j,k); returns diagonal or None
    def split(a, i, j, k):
        lo = [i, j, k]
        hi = list(lo)
        hi[a] -= 1
        n1, n2 = kind_at(*lo), kind_at(*hi)
        ks = {n1, n2} - {None}
        if "T" in ks:
            return "kuhn"
        if "H" in ks:
            return None
        if "W" in ks:
            return "w" if a == 2 else None
        return "kuhn" if (i + 2 * j + 3 * k + a) % 3 == 0 else None

    # quad corners of face (axis a, plane index at lo), in a fixed cyclic order, and its 2 tris if split
    def face_quad(a, i, j, k):
        if a == 0:
            q = [(i, j, k), (i, j + 1, k), (i, j + 1, k + 1), (i, j, k + 1)]
        elif a == 1:
            q = [(i, j, k), (i + 1, j, k), (i + 1, j, k + 1), (i, j, k + 1)]
        else:
            q = [(i, j, k), (i + 1, j, k), (i + 1, j + 1, k), (i, j + 1, k)]
        return [nid(*c) for c in q]

    def face_tris(a, i, j, k, how):
        q = face_quad(a, i, j, k)
        # both 'kuhn' and 'w' cut along corner 0 - corner 2 (min corner to max corner of the face)
        return [(q[0], q[1], q[2]), (q[0], q[2], q[3])]

    cells = {"hexahedron": [], "wedge": [], "pyramid": [], "tetra": []}
    centres = []
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                kd = kind[i, j, k]
                if kd == "X":
                    continue
                c = [nid(i + a, j + b, k + d) for d in (0, 1) for b in (0, 1) for a in (0, 1)]
                # c index = a + 2b + 4d
                if kd == "H":
                    cells["hexahedron"].append([c[0], c[1], c[3], c[2], c[4], c[5], c[7], c[6]])
                elif kd == "W":
                    cells["wedge"].append([c[0], c[1], c[3], c[4], c[5], c[7]])
                    cells["wedge"].append([c[0], c[3], c[2], c[4], c[7], c[6]])
                elif kd == "T":
                    for t in KUHN:
                        cells["tetra"].append([c[t[0]], c[t[1]], c[t[2]], c[t[3]]])
                else:
                    ctr = npts + len(centres)
                    centres.append((i, j, k))
                    for a in range(3):
                        for side in (0, 1):
                            lo = [i, j, k]
                            lo[a] += side
                            how = split(a, *lo)
                            if how is None:
                                cells["pyramid"].append(face_quad(a, *lo) + [ctr])
                            else:
                                for t in face_tris(a, *lo, how):
                                    cells["tetra"].append(list(t) + [ctr])
    allpts = points[0]
    if centres:
        cidx = np.array(centres)
        cpts = []
        for off in np.ndindex(2, 2, 2):
            ids = [nid(i + off[0], j + off[1], k + off[2]) for i, j, k in cidx]
            cpts.append(allpts[ids])
        allpts = np.vstack([allpts, np.mean(cpts, axis=0)])

    # boundary faces
    surf = {"triangle": [], "quad": []}
    tags = {"triangle": [], "quad": []}
    names = {}
    for a, n in ((0, nx), (1, ny), (2, nz)):
        if a == 1 and periodic_j:
            continue
        for side, plane in ((0, 0), (1, n)):
            label = ("-" if side == 0 else "+") + "xyz"[a]
            rng_ = [range(nx), range(ny), range(nz)]
            rng_[a] = [plane]
            for i in rng_[0]:
                for j in rng_[1]:
                    for k in rng_[2]:
                        q = face_quad(a, i, j, k)
                        centre = allpts[q].mean(axis=0)
                        name = patch_of(centre, label) if patch_of else label
                        tag = names.setdefault(name, len(names) + 1)
                        how = split(a, i, j, k)
                        if how is None:
                            surf["quad"].append(q)
                            tags["quad"].append(tag)
                        else:
                            for t in face_tris(a, i, j, k, how):
                                surf["triangle"].append(list(t))
                                tags["triangle"].append(tag)
    blocks, cdata = [], []
    for name, conn in cells.items():
        if conn:
            blocks.append((name, np.array(conn, dtype=np.int64)))
            cdata.append(np.zeros(len(conn), dtype=np.int64))
    for name, conn in surf.items():
        if conn:
            blocks.append((name, np.array(conn, dtype=np.int64)))
            cdata.append(np.array(tags[name], dtype=np.int64))
    field_data = {nm: np.array([tag, 2]) for nm, tag in names.items()}
    return meshio.Mesh(allpts, blocks, cell_data={"patch": cdata}, field_data=field_data)


def box_kinds(nx):
    """Bands along i: hexahedra, centre-split bricks (pyramids + tets), Kuhn tets, again centre-split,
    wedges (a Kuhn brick may not touch a wedge or a hex brick)."""

    def f(i, j, k):
        return "HCTCW"[5 * i // nx]

    return f


def box(shape=(8, 8, 2), lo=(0.0, 0.0, 0.0), hi=(1.0, 1.0, 1.0), jitter=0.06, seed=0, patch_of=None,
        kinds=None):
    """A mixed-element box [lo, hi]."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)

    def mapping(u, v, w):
        return lo[0] + (hi[0] - lo[0]) * u, lo[1] + (hi[1] - lo[1]) * v, lo[2] + (hi[2] - lo[2]) * w

    return mixed_block(shape, box_kinds(shape[0]) if kinds is None else kinds, mapping, jitter=jitter, seed=seed,
                       patch_of=patch_of)


def annulus(shape=(12, 48, 1), r_in=1.0, r_out=5.0, height=0.2, grading=1.0, jitter=0.06, seed=0,
            kinds=None):
    """A mixed-element annulus around the z axis; patches 'inner', 'outer', 'bottom', 'top'.

    Kinds are set in sectors of the angle so that the inner wall is lined with every cell type.
    grading > 1 clusters the radial layers at the inner wall (geometric).
    """
    nx, ny, nz = shape

    def mapping(u, v, w):
        if grading != 1.0:
            s = (grading**u - 1.0) / (grading - 1.0)
        else:
            s = u
        r = r_in + (r_out - r_in) * s
        th = 2 * np.pi * v
        return r * np.cos(th), r * np.sin(th), height * w

    def kinds_default(i, j, k):
        return "HCTCWC"[(6 * j // ny) % 6]

    def patch_of(centre, label):
        return {"-x": "inner", "+x": "outer", "-z": "bottom", "+z": "top"}[label]

    return mixed_block(shape, kinds_default if kinds is None else kinds, mapping, periodic_j=True,
                       jitter=jitter, seed=seed, patch_of=patch_of)


def sector(shape=(8, 12, 1), r_in=1.0, r_out=5.0, height=0.2, angle_deg=90.0, jitter=0.06, seed=0):
    """A mixed-element sector of an annulus around the z axis, from theta = 0 to angle_deg; patches 'inner',
    'outer', 'bottom', 'top', 'side1' (theta = 0) and 'side2' (theta = angle_deg): a rotationally periodic
    passage when the sides are joined."""
    nx, ny, nz = shape
    span = np.radians(angle_deg)

    def mapping(u, v, w):
        r = r_in + (r_out - r_in) * u
        return r * np.cos(span * v), r * np.sin(span * v), height * w

    def patch_of(centre, label):
        return {"-x": "inner", "+x": "outer", "-y": "side1", "+y": "side2", "-z": "bottom", "+z": "top"}[label]

    return mixed_block(shape, box_kinds(nx), mapping, jitter=jitter, seed=seed, patch_of=patch_of)
