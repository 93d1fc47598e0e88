"""One fluid velocity at each point of a periodic seam, not one per side: the two patches' point values, averaged.

A point of a periodic patch and its image on the partner patch are one point of the flow, but a file holds a
value for each, interpolated from the cells on its own side only: VTK's OpenFOAM reader averages the cells
around a boundary point, which for a seam point are half of them (pipeCyclic: the radial velocity 0.4 m from the
axis is +0.02 m/s in the sector, +0.10 m/s on side1 and -0.04 m/s on side2), and foamToVTK's export gives the
seam's wall corners the coupled patch's value instead of the wall's.  A particle crossing the seam then meets a
jump in the fluid velocity that the flow does not have, and the cells next to a seam draw their deposit from it.

``make_seams_continuous`` replaces the value at each seam point x of patch a by the mean of its own and the
partner side's value at its image (interpolated on b's faces at Q x + t, rotated back by Q^T), and likewise for
the points of b, and repeats that until a pass changes no value by more than ``TOLERANCE`` of the mean speed (at
most ``MAX_PASSES`` passes).  Where the two sides are meshed alike (a conformal seam: every point has a point as
its image) one pass gives both sides the same value, the mean of the two one-sided estimates (the average of the
cells on both sides, when the sides have as many cells).  Where they are not (cyclicAMI: pipeCyclic's side1
refined, 400 faces against 250), the passes converge to values that each side's faces interpolate alike: the
mean jump across the tutorial's seam falls from 0.12 to 0.0015 m/s (tests/tracking/test_periodic.py).  What is
left is where the two sides split a face along different diagonals.  A point on the axis of a rotation is on
both patches and its own image: its velocity converges to the axial one (the only one that the rotation leaves
alone), by a factor cos(angle / 2) per pass.  Where a seam meets a still wall (one whose own points, those on no
other patch, are all at rest in the file) its points on the wall are set to the wall's velocity, 0, and kept
there: foamToVTK gives a wall's edge points the neighbouring patch's value (pipeCyclic's seam corners up to
0.8 m/s, which left the column of wall faces beside side1 without deposit).  A wedge one cell thick has no wall
point off its seam, so nothing says its wall is still: its foamToVTK export keeps the seam's values on the wall
(up to 0.8 m/s), and the case folder is the better reading.  Cell-centre values are exact cell
values and stay as they are; cell data used as given (piecewise constant) has no point values and is left alone.
The flow is changed in place, once: every tracker on it then sees the same field.
"""

from __future__ import annotations

import numpy as np

from bouncestick.jit import njit

from .flow import _interp
from .locate import locate_beside, record_vertices

MAX_PASSES = 100   # of the averaging; a conformal seam agrees after one, pipeCyclic's after ~35
TOLERANCE = 1e-5   # of the mean speed: a pass that changes no value by more has converged
# how far off the partner's tets (barycentric) a seam point's image may lie and still take a value from them: the
# file's coordinate round-off, not an interface's gaps (a value at a point moved across the gap would drift the
# averaging: 0.037 m/s in the two-ring test's exact linear field, against nothing with the gaps left out)
IMAGE_REACH = 1e-3


@njit(cache=True, error_model="numpy")
def _image_tets(Y, F, tets, on_partner, g_origin, g_inv_h, g_dims, g_start, g_items, tol):
    """The tet beside the partner patch at each point of Y (moved in place into its closure, as the push's
    periodic images are: locate.locate_beside), or -1.  ``on_partner``: 1 at the partner's points, else 0."""
    out = np.empty(Y.shape[0], dtype=np.int64)
    for p in range(Y.shape[0]):
        out[p] = locate_beside(Y[p], F, tets, on_partner, 1, g_origin, g_inv_h, g_dims, g_start, g_items, tol)
    return out


def patch_points(flow, patch: int) -> np.ndarray:
    """Vertex ids of the boundary faces of patch index ``patch``."""
    tm = flow.mesh
    tris = tm.btri[flow.face_patch[tm.btri_face] == patch]
    return np.unique(tris)


def _images(flow, points, Q, t, partner, wraps=()):
    """The images Q x + t of ``points`` on patch index ``partner`` (moved into the closures of the tets beside
    it), their tets (-1: none) and the rotation of each that maps velocities back (Q, or for an image one period
    on or back of a sliding interface, by ``wraps`` ((Q, t) each), the two together)."""
    g = flow.grid
    vertices = record_vertices(flow.F)
    on_partner = np.zeros(len(flow.mesh.points), dtype=np.int64)
    on_partner[patch_points(flow, partner)] = 1
    Y = np.ascontiguousarray(flow.mesh.points[points] @ Q.T + t)
    tets = _image_tets(Y, flow.F, vertices, on_partner, g.origin, g.inv_h, g.dims, g.start, g.items, IMAGE_REACH)
    back = np.repeat(Q[None], len(points), axis=0)
    for Qw, tw in wraps:
        miss = np.flatnonzero(tets < 0)
        if not len(miss):
            break
        Yw = np.ascontiguousarray(Y[miss] @ Qw.T + tw)
        tw_ = _image_tets(Yw, flow.F, vertices, on_partner, g.origin, g.inv_h, g.dims, g.start, g.items,
                          IMAGE_REACH)
        hit = tw_ >= 0
        Y[miss[hit]], tets[miss[hit]], back[miss[hit]] = Yw[hit], tw_[hit], Qw @ Q
    return Y, tets, back


def _still_wall_corners(flow, walls, seam, speed):
    """Seam points on a wall whose own points (those on no other patch) all have zero velocity (a still no-slip
    wall, as the file gives it): those points, and the largest speed the file gave them.  A wall's edge points
    shared with another patch are left out of the test: foamToVTK gives them the other patch's value (pipeCyclic's
    wall corners at the inlet: 0.78 m/s)."""
    tm, U = flow.mesh, flow.U
    # each boundary point's patches, once: (point, patch) pairs of the boundary triangles' corners
    n_patch = len(flow.patch_names) + 1
    keys = np.unique(tm.btri.ravel().astype(np.int64) * n_patch + np.repeat(flow.face_patch[tm.btri_face], 3))
    pairs = np.column_stack([keys // n_patch, keys % n_patch])
    patches_at = np.bincount(pairs[:, 0], minlength=len(tm.points))
    corners, largest = [], 0.0
    for w in walls:
        points = pairs[pairs[:, 1] == w, 0]
        on = np.intersect1d(points, seam)
        off = points[patches_at[points] == 1]
        # still: its own points at rest in the file (a wall with none, e.g. one cell thick between a seam and a
        # symmetry plane, or a wedge's, says nothing: it may move, and is left to the averaging)
        if len(on) and len(off) and np.abs(U[off]).max() <= TOLERANCE * max(speed, 1e-300):
            corners.append(on)
            largest = max(largest, float(np.linalg.norm(U[on], axis=1).max()))
    return (np.unique(np.concatenate(corners)) if corners else np.zeros(0, np.int64)), largest


def make_seams_continuous(flow, pairs, walls=(), max_passes: int = MAX_PASSES) -> list[str]:
    """Make the point velocities of each periodic pair's two patches agree with the other side's (see the module).
    ``pairs``: (patch a, patch b, Q, t[, wrap]) with x_b = Q x_a + t, and for a sliding interface the (Q, t) of its
    periodic pair, by which an image off b lands on b's copy one period on or back (None: none); ``walls``: the
    wall patches' indices.  Done once per
    flow: a second call (another tracker on the same flow) changes nothing.  Returns a line per pair saying how much
    the values moved."""
    done = getattr(flow, "seams_made_continuous", None)
    if done is not None or flow.interp_mode != 0:
        return list(done or [])
    if not flow.U.flags.writeable:  # the values of a flow-cache entry, mapped read-only
        flow.U = flow.U.copy()
    U, tets_of = flow.U, flow.mesh.tets
    speed = float(np.mean(np.linalg.norm(U, axis=1)))
    pairs = [tuple(p) + (None,) * (5 - len(p)) for p in pairs]
    ends = [(patch_points(flow, flow.patch_index(a)), patch_points(flow, flow.patch_index(b)))
            for a, b, *_ in pairs]
    seam = np.unique(np.concatenate([np.concatenate(e) for e in ends])) if ends else np.zeros(0, np.int64)
    # where a seam meets a still wall the velocity is the wall's, 0 (foamToVTK gives these points the coupled
    # patch's value: pipeCyclic's up to 0.8 m/s); they stay 0 and the seam's other points are averaged with them
    corners, corner_speed = _still_wall_corners(flow, walls, seam, speed)
    U[corners] = 0.0
    sides = []  # (points, their images, the images' tets, the rotation back to the points' side) per side
    for (pa, pb), (a, b, Q, t, wrap) in zip(ends, pairs, strict=True):
        wraps = () if wrap is None else (wrap, (wrap[0].T, -wrap[0].T @ wrap[1]))
        for points, Qs, ts, partner in ((pa, Q, t, b), (pb, Q.T, -Q.T @ t, a)):
            points = np.setdiff1d(points, corners)
            Y, tets, back = _images(flow, points, Qs, ts, flow.patch_index(partner), wraps)
            found = tets >= 0
            back = back[found]
            one = len(back) == 0 or bool(np.all(back == back[0]))  # one rotation back for the whole side
            sides.append((points[found], Y[found], tets[found], back[0] if one else back, int((~found).sum())))
    read = [U[side[0]].copy() for side in sides]
    for _ in range(max_passes):  # each side's values: the mean of its own and the other side's, until they agree
        new = []
        for points, Y, tets, back, _missing in sides:
            other = np.empty((len(points), 3))
            _interp(flow.F, tets_of, U, tets, Y, other)
            # rows: v @ Q is Q^T v, the velocity turned back
            turned = other @ back if back.ndim == 2 else np.einsum("ni,nij->nj", other, back)
            new.append(0.5 * (U[points] + turned))
        change = max((float(np.abs(v - U[side[0]]).max()) for v, side in zip(new, sides, strict=True) if len(v)),
                     default=0.0)
        for v, side in zip(new, sides, strict=True):
            U[side[0]] = v
        if change <= TOLERANCE * max(speed, 1e-300):
            break
    notes = []
    for k, (a, b, *_) in enumerate(pairs):
        two = sides[2 * k: 2 * k + 2]
        moved = np.concatenate([np.linalg.norm(U[s[0]] - r, axis=1) for s, r in zip(two, read[2 * k: 2 * k + 2],
                                                                                    strict=True)])
        largest = float(moved.max()) if len(moved) else 0.0
        change = ("the two sides agree" if largest <= TOLERANCE * max(speed, 1e-300) else
                  f"largest change {largest:.3g} m/s, mean {np.mean(moved):.3g} m/s; mean speed {speed:.3g} m/s")
        missing = two[0][4] + two[1][4]
        on_wall = np.intersect1d(corners, np.concatenate(ends[k]))
        notes.append(f"periodic {a!r} <-> {b!r}: the fluid velocity at the {len(two[0][0])} + {len(two[1][0])} "
                     f"seam points made one across the seam ({change})"
                     + (f"; {missing} points without an image left as read" if missing else "")
                     + (f"; {len(on_wall)} points on a still wall set to 0" + (
                         f" (the file gave up to {corner_speed:.3g} m/s)" if corner_speed > 0 else "")
                        if len(on_wall) else ""))
    flow.seams_made_continuous = notes
    return notes
