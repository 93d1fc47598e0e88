"""Initial particle positions and velocities from a scene's [particles] table.

Patch injection draws each particle's face with probability proportional to the face's inflowing mass flux
rho u.n A (u and rho interpolated just inside the face centre; faces with outflow or no flux get none), then a
point uniformly by area on that face. ``wall_margin`` keeps every start at least wall_margin + the particle
radius from every wall face: patch and disk points closer than that are drawn again, explicit points are an
error. Explicit points: each diameter class starts from all of them, in order, count/len(points) times.
Random starts are drawn per block of :data:`BLOCK` particles, each block from its own stream (:class:`Injector`).
"""

from __future__ import annotations

import numpy as np

from .scene import check_count, check_seed
from .schema import SceneError

#: Trial points drawn per diameter class, at most, before a wall_margin that leaves (almost) no room is an error.
MAX_TRIALS = 2_000_000


def _closest_distance(p, a, b, c):
    """Distance from points p (m, 3) to triangles (a, b, c) (m, 3 each), pairwise (Ericson, Real-Time Collision
    Detection 5.1.5: the closest point by Voronoi region of the triangle)."""
    ab, ac, ap = b - a, c - a, p - a
    bp, cp = p - b, p - c

    def dot(x, y):
        return np.einsum("ij,ij->i", x, y)

    d1, d2, d3, d4, d5, d6 = dot(ab, ap), dot(ac, ap), dot(ab, bp), dot(ac, bp), dot(ab, cp), dot(ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = va + vb + vc
        q = a + ab * (vb / denom)[:, None] + ac * (vc / denom)[:, None]  # interior (face region)
        regions = [  # in reverse order of Ericson's tests, so that the earlier test wins
            ((va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0),
             lambda: b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))[:, None]),
            ((vb <= 0) & (d2 >= 0) & (d6 <= 0), lambda: a + ac * (d2 / (d2 - d6))[:, None]),
            ((d6 >= 0) & (d5 <= d6), lambda: c),
            ((vc <= 0) & (d1 >= 0) & (d3 <= 0), lambda: a + ab * (d1 / (d1 - d3))[:, None]),
            ((d3 >= 0) & (d4 <= d3), lambda: b),
            ((d1 <= 0) & (d2 <= 0), lambda: a),
        ]
        for mask, point in regions:
            if mask.any():
                q = np.where(mask[:, None], point(), q)
    return np.linalg.norm(p - q, axis=1)


BRUTE_FORCE_PAIRS = 2 * 10**7  # points x wall triangles (per 2 000 points) below which no KD-tree is built


class WallDistance:
    """Distance from points to the wall faces of a flow (its boundary triangles on wall patches), for points
    near the walls: :meth:`nearest` is exact within ``reach`` and +inf beyond."""

    def __init__(self, flow, walls):
        tm = flow.mesh
        ids = [flow.patch_names.index(p) for p in walls]
        sel = np.flatnonzero(np.isin(flow.face_patch[tm.btri_face], ids))
        self.tri = tm.points[tm.btri[sel]]  # (m, 3, 3)
        self.patch = flow.face_patch[tm.btri_face[sel]]
        self.names = flow.patch_names
        self.tree = None  # built (and scipy imported) when many points come near many wall triangles
        if len(sel):
            self.tri_lo, self.tri_hi = self.tri.min(axis=1), self.tri.max(axis=1)
            self.lo, self.hi = self.tri_lo.min(axis=0), self.tri_hi.max(axis=0)
            self.centre = self.tri.mean(axis=1)
            self.tri_radius = np.linalg.norm(self.tri - self.centre[:, None], axis=2).max(axis=1)
            self.rmax = float(self.tri_radius.max())

    def _candidates(self, X, reach):
        """(point, triangle) index pairs that may lie within ``reach`` (one per point) of each other.  Only the
        triangles whose boxes come within the largest reach of the points' box can (an inlet next to a long
        duct's walls meets a few rows of them); among those, the pairs whose centres are within reach + the
        triangle's circumradius: all distances at once for up to BRUTE_FORCE_PAIRS pairs (importing
        scipy.spatial for a KD-tree costs 0.4 s, a tenth of a small run), else the KD-tree of all centres."""
        far = float(reach.max())
        box = np.flatnonzero(np.all((self.tri_hi >= X.min(axis=0) - far) & (self.tri_lo <= X.max(axis=0) + far),
                                    axis=1))
        if len(box) == 0:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        if len(X) * len(box) <= BRUTE_FORCE_PAIRS:
            centre = self.centre[box]
            radius = reach + float(self.tri_radius[box].max())
            rows, tris = [], []
            block = max(1, 10**6 // len(box))  # ~24 MB of differences at a time
            for s in range(0, len(X), block):
                d2 = ((X[s:s + block, None, :] - centre[None, :, :]) ** 2).sum(axis=2)
                r, t = np.nonzero(d2 <= (radius[s:s + block] ** 2)[:, None])
                rows.append(r + s)
                tris.append(box[t])
            return np.concatenate(rows), np.concatenate(tris)
        if self.tree is None:
            from scipy.spatial import cKDTree

            self.tree = cKDTree(self.centre)
        lists = self.tree.query_ball_point(X, reach + self.rmax)
        counts = np.fromiter((len(x) for x in lists), np.int64, len(lists))
        tri = np.concatenate([np.asarray(x, np.int64) for x in lists if x]) if counts.sum() else np.zeros(0, np.int64)
        return np.repeat(np.arange(len(lists)), counts), tri

    def nearest(self, X, reach):
        """(distance, wall patch index) of each point's nearest wall triangle among those that may lie within
        ``reach`` (a number or one per point); (+inf, -1) where none does."""
        X = np.asarray(X, float).reshape(-1, 3)
        dist = np.full(len(X), np.inf)
        patch = np.full(len(X), -1, np.int64)
        if len(self.tri) == 0 or len(X) == 0:
            return dist, patch
        reach = np.broadcast_to(np.asarray(reach, float), (len(X),))
        # a point farther than reach outside the box of all wall triangles is farther than reach from each
        near = np.flatnonzero(np.all((X >= self.lo - reach[:, None]) & (X <= self.hi + reach[:, None]), axis=1))
        for s in range(0, len(near), 2000):
            part = near[s:s + 2000]
            row, tri = self._candidates(X[part], reach[part])
            if len(tri) == 0:
                continue
            point = part[row]
            d = _closest_distance(X[point], self.tri[tri, 0], self.tri[tri, 1], self.tri[tri, 2])
            order = np.lexsort((d, point))
            first = order[np.r_[True, point[order][1:] != point[order][:-1]]]
            dist[point[first]] = d[first]
            patch[point[first]] = self.patch[tri[first]]
        return dist, patch


def _density_at(flow, X, tet):
    """Fluid density at points X (in tets ``tet``): the constant, or the density array interpolated as the
    tracker does (barycentric in the tet, or the cell value for cell data as given)."""
    if isinstance(flow.density, float):
        return np.full(len(X), flow.density)
    col = np.ascontiguousarray(flow.props[:, [flow.density]])
    if flow.interp_mode == 1:
        out = col[flow.mesh.tet_cell[np.maximum(tet, 0)], 0]
        out[tet < 0] = np.nan
        return out
    from tracking.flow import _interp

    out = np.empty((len(X), 1))
    _interp(flow.F, flow.mesh.tets, col, np.asarray(tet, np.int64), np.ascontiguousarray(X), out)
    return out[:, 0]


def face_mass_flux(flow, faces) -> np.ndarray:
    """Mass flux into the fluid through boundary faces [kg/s]: rho (u . n) A with u and rho interpolated at
    1e-3 sqrt(A) inside the face centre (n into the fluid, so inflow is positive)."""
    tm = flow.mesh
    n, area = tm.face_normal[faces], tm.face_area[faces]
    x = np.ascontiguousarray(tm.face_centre[faces] + n * (1e-3 * np.sqrt(area))[:, None])
    tet = flow.locate(x)
    q = np.einsum("ij,ij->i", flow.velocity_at(x, tet), n) * _density_at(flow, x, tet) * area
    return np.where(np.isfinite(q), q, 0.0)


def patch_sampler(flow, patch: str):
    """The inflow-weighted sampler of a boundary patch: (draw(m, rng) -> (points, face ids), faces, face mass
    flux). Raises a SceneError for an unknown patch, one without faces, or one with no inflow."""
    if patch not in flow.patch_names:
        raise SceneError(f"[particles] injection patch {patch!r} does not exist; patches are {list(flow.patch_names)}")
    tm = flow.mesh
    pid = flow.patch_names.index(patch)
    faces = np.flatnonzero(flow.face_patch == pid)
    if faces.size == 0:
        raise SceneError(f"[particles] injection patch {patch!r} has no faces")
    q = face_mass_flux(flow, faces)
    inflow = np.clip(q, 0.0, None)
    if not inflow.sum() > 0:
        raise SceneError(f"[particles] injection patch {patch!r} has no inflow: the mass flux rho u.n into the domain "
                         f"is {q.sum():.3g} kg/s over its {faces.size} faces (none flows in); inject on an inlet")
    # per triangle: the face's inflow per area times the triangle's area (uniform by area within a face)
    per_area = np.zeros(tm.n_faces)
    per_area[faces] = inflow / tm.face_area[faces]
    sel = np.flatnonzero(flow.face_patch[tm.btri_face] == pid)
    a, b, c = (tm.points[tm.btri[sel, i]] for i in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    w = area * per_area[tm.btri_face[sel]]
    keep = w > 0
    sel, a, b, c, area, w = sel[keep], a[keep], b[keep], c[keep], area[keep], w[keep]
    p = w / w.sum()

    def draw(m, rng):
        k = rng.choice(sel.size, size=m, p=p)
        u, v = rng.random(m), rng.random(m)
        flip = u + v > 1
        u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
        pts = a[k] + u[:, None] * (b[k] - a[k]) + v[:, None] * (c[k] - a[k])
        # into the fluid by a small fraction of the local face size, so that the point locates in a cell
        pts += flow.btri_normal[sel[k]] * (1e-4 * np.sqrt(area[k]))[:, None]
        return pts, tm.btri_face[sel[k]]

    return draw, faces, q


def _disk_sampler(disk: dict):
    c = np.asarray(disk["centre"], float)
    nrm = np.asarray(disk["normal"], float)
    nrm = nrm / np.linalg.norm(nrm)
    helper = np.array([1.0, 0.0, 0.0]) if abs(nrm[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(nrm, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(nrm, e1)

    def draw(m, rng):
        r = disk["radius"] * np.sqrt(rng.random(m))
        phi = 2 * np.pi * rng.random(m)
        return c + r[:, None] * (np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2), None

    return draw


def _sample_clear(draw, n, rng, walls, clearance, what):
    """n points from ``draw`` at least ``clearance`` from every wall face (farther points are drawn again:
    the distribution is ``draw``'s, restricted to the clear region)."""
    pts, _ = draw(n, rng)
    if walls is None or clearance <= 0 or n == 0:
        return pts
    ok = walls.nearest(pts, clearance)[0] >= clearance
    tried, accepted = n, int(ok.sum())
    out = [pts[ok]]
    while accepted < n:
        if tried >= MAX_TRIALS or (accepted == 0 and tried >= 20_000):
            raise SceneError(f"[particles] {what}: {'no' if accepted == 0 else 'too few'} start points are at least "
                             f"wall_margin + particle radius = {clearance:.3g} m from the walls ({accepted} of "
                             f"{tried} tried); make wall_margin smaller")
        rate = max(accepted, 1) / tried
        m = int(min(MAX_TRIALS - tried, 4 * tried, 1.2 * (n - accepted) / rate + 64))  # at most 4x the last
        pts, _ = draw(m, rng)
        ok = walls.nearest(pts, clearance)[0] >= clearance
        tried += m
        accepted += int(ok.sum())
        out.append(pts[ok])
    return np.concatenate(out)[:n]


def _wall_patches(flow, patch_types):
    types = patch_types if patch_types is not None else flow.resolve_patch_types()
    return [p for p, k in types.items() if k == "wall"]


#: Particles per injection block. Block j of diameter class c holds that class's particles j*BLOCK ... and is
#: drawn from its own random stream, seeded by (seed, c, j): a particle's start depends only on the seed and its
#: index, never on how a run splits the cloud into chunks or workers (docs/large_clouds.md).
BLOCK = 1000


class Injector:
    """The injected cloud, block by block: ``count`` particles per diameter class, classes one after another
    (global particle id = class * count + index in the class). Set-up checks everything that does not need
    the random draws (count, seed, injection patch, explicit points); :meth:`block` draws one block.
    ``patch_types`` (the resolved type of every patch) names the walls that ``wall_margin`` keeps the starts
    from (default: the flow's own types)."""

    def __init__(self, flow, particles: dict, count: int | None = None, seed: int | None = None,
                 patch_types=None):
        self.flow = flow
        self.diam = np.asarray(particles["diameters"], float)
        # --count / --seed override the scene after it was validated: check them as the scene's keys are
        self.count = check_count(particles["count"] if count is None else count, particles,
                                 "[particles] count" if count is None else "--count")
        self.seed = check_seed(particles["seed"] if seed is None else seed,
                               "[particles] seed" if seed is None else "--seed")
        self.n = self.count * self.diam.size
        self.per_class = -(-self.count // BLOCK)  # blocks per diameter class
        self.n_blocks = self.per_class * self.diam.size
        inj = particles["injection"]
        self.margin = float(inj.get("wall_margin", 0.0))
        self.walls = WallDistance(flow, _wall_patches(flow, patch_types))
        self.velocity = particles["velocity"]
        self.points = None
        if "points" in inj:
            self.points = np.asarray(inj["points"], float).reshape(-1, 3)
            _check_points_clear(flow, self.walls, self.points, self.margin + 0.5 * self.diam.max(), self.margin,
                                self.diam.max(), inj)
            self._check_inside(self.points)
        elif "patch" in inj:
            self.draw, self.what = patch_sampler(flow, inj["patch"])[0], f"injection patch {inj['patch']!r}"
        else:
            self.draw, self.what = _disk_sampler(inj["disk"]), "injection disk"

    def block_range(self, b: int) -> tuple[int, int, int, int]:
        """(class, first global id, end global id, first index in the class) of block ``b``."""
        c, j = divmod(int(b), self.per_class)
        first = j * BLOCK
        return c, c * self.count + first, c * self.count + min(first + BLOCK, self.count), first

    def block(self, b: int):
        """Positions (m, 3), velocities (m, 3), diameters (m,), class index (m,) and global ids (m,) of block b."""
        c, start, stop, first = self.block_range(b)
        m = stop - start
        if self.points is not None:  # every class: the points in order, repeated
            pos = self.points[np.arange(first, first + m) % len(self.points)]
        else:
            rng = np.random.default_rng([self.seed, c, first // BLOCK])
            pos = _sample_clear(self.draw, m, rng, self.walls, self.margin + 0.5 * self.diam[c], self.what)
        tet = self._check_inside(pos)
        if self.velocity == "fluid":
            vel = self.flow.velocity_at(pos, tet)
        else:
            vel = np.tile(np.asarray(self.velocity, float), (m, 1))
        return pos, vel, np.full(m, self.diam[c]), np.full(m, c, np.int64), np.arange(start, stop, dtype=np.int64)

    def _check_inside(self, pos):
        tet = self.flow.locate(pos)
        if np.any(tet < 0):
            bad = np.flatnonzero(tet < 0)
            raise SceneError(f"[particles] {bad.size} injection point(s) lie outside the flow mesh, "
                             f"first at {np.round(pos[bad[0]], 6).tolist()}")
        return tet


def inject(flow, particles: dict, count: int | None = None, seed: int | None = None, patch_types=None):
    """Positions (n, 3), velocities (n, 3), diameters (n,) and class index (n,) of the whole injected cloud
    (every block of :class:`Injector`, in order)."""
    inj = Injector(flow, particles, count, seed, patch_types)
    parts = [inj.block(b) for b in range(inj.n_blocks)]
    return tuple(np.concatenate([p[i] for p in parts]) for i in range(4))


def _check_points_clear(flow, walls, pts, clearance, margin, dmax, inj):
    dist, patch = walls.nearest(pts, clearance)
    bad = np.flatnonzero(dist < clearance)
    if bad.size:
        i = bad[0]
        source = f" of {inj['points_file'].name}" if "points_file" in inj else ""
        raise SceneError(f"[particles] {bad.size} injection point(s){source} lie closer to a wall than wall_margin "
                         f"({margin:g} m) + the largest particle radius ({0.5 * dmax:g} m): point {i} "
                         f"{np.round(pts[i], 9).tolist()} is {dist[i]:.3g} m from wall patch "
                         f"{flow.patch_names[patch[i]]!r}")
