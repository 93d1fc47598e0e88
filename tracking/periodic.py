"""Periodic boundaries: a particle whose centre leaves through one patch of a pair comes back in through the other.

A turbine blade row is meshed as one passage with its sides periodic (OpenFOAM ``cyclic`` / ``cyclicAMI``,
Fluent's periodic zones); a duct or a channel piece may be periodic along its length.  Each pair (a, b) has one
rigid transform x_b = Q x_a + t: a rotation by an angle about an axis through a centre (t = c - Q c) or a
translation (Q = I).  At a crossing the push maps the crossing point and the rest of the step's displacement with
it, rotates the velocity and the spin by Q (and the DRW eddy velocity), finds the tet at the mapped point and
walks on (tracking/push.py); the way back (b to a) is the inverse.  The step's integration is not redone: as at a
symmetry plane, the step was integrated in the frame it started in and its end is carried over.

Where the transform comes from, in this order:

* ``rotation_axis`` (and ``rotation_centre``, default the origin) given for the pair: a rotation; its angle is
  ``rotation_angle_deg`` if given, else the one that takes a's area-weighted centroid to b's (a rigid motion maps
  centroids onto centroids, whatever the shape of the surfaces);
* ``translation`` given: that translation;
* an OpenFOAM case's ``constant/polyMesh/boundary``: ``transform rotational`` with ``rotationAxis`` /
  ``rotationCentre`` (``rotationAngle`` if written), ``transform translational`` with ``separationVector``;
* two plane patches that are not parallel (OpenFOAM's two ``wedge`` patches of an axisymmetric case, a sector's
  flat sides): the rotation about the line where their planes meet (``wedge_axis``), its angle from the centroids;
* otherwise the translation between the two centroids; none where that is under a tenth of a face
  (``COINCIDENT``): the two patches lie on one another, an interface between two separately meshed zones
  (OpenFOAM's ``cyclicAMI`` between a rotor's and a stator's zones).  Each side's facets cut a curved interface
  at other points, so a crossing point's image may lie a little outside the partner's mesh, or inside a tet of the
  side it came from: it is placed in the nearest tet beside the partner patch (``locate.locate_beside``).

The transform is checked before any tracking: a's face centres, mapped, must lie on b's surface (within half
the size of b's faces near them) with a's fluid side mapped outside b (the particle goes on into b's fluid), and
the same with a and b swapped; otherwise the error names the pair, the transform and what does not fit.

Sign convention: the angle turns a onto b, right-handed about the axis (positive counter-clockwise looking
down the axis towards the origin); gravity is not rotated (a rotating passage with gravity is not periodic).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass

import numpy as np

from .errors import InputError, PatchError, three_numbers
from .foam_dict import read_without_comments, vector_entry


@dataclass(frozen=True)
class PeriodicPair:
    """Two patches joined periodically; the transform maps a onto b (see the module's docstring)."""

    a: str
    b: str
    rotation_axis: tuple | None = None
    rotation_centre: tuple | None = None
    rotation_angle_deg: float | None = None
    translation: tuple | None = None
    source: str = "scene"  # where the transform came from, for the messages
    wedge: bool = False     # OpenFOAM's two wedge patches: a rotation about the line where their planes meet
    wrap: tuple | None = None  # an interface's periodic pair (OpenFOAM's cyclicPeriodicAMI, its periodicPatch):
    # an image off the partner patch goes on to the partner's periodic copy, one period on or back

    @classmethod
    def parse(cls, item, where="periodic"):
        """A pair from ``("a", "b")`` or ``{"patches": ["a", "b"], "rotation_axis": [...], ...}``."""
        if isinstance(item, PeriodicPair):
            return item
        opts = {}
        if isinstance(item, dict):
            opts = dict(item)
            patches = opts.pop("patches", None)
        else:
            patches = item
        if (not isinstance(patches, list | tuple) or len(patches) != 2
                or not all(isinstance(p, str) for p in patches) or patches[0] == patches[1]):
            raise InputError(f"{where}: a pair is two different patch names, e.g. [\"side1\", \"side2\"]; got "
                             f"{patches!r}")
        unknown = set(opts) - {"rotation_axis", "rotation_centre", "rotation_angle_deg", "translation", "wrap"}
        if unknown:
            raise InputError(f"{where} {list(patches)}: unknown keys {sorted(unknown)}; use rotation_axis, "
                             f"rotation_centre, rotation_angle_deg, translation or wrap")
        if "wrap" in opts:  # a sliding interface: no transform where the two sides overlap, the periodic pair's off
            wrap = opts["wrap"]
            if (not isinstance(wrap, list | tuple) or len(wrap) != 2 or not all(isinstance(p, str) for p in wrap)
                    or wrap[0] == wrap[1]):
                raise InputError(f"{where} {list(patches)} wrap: the periodic pair that an image off the other "
                                 f"side wraps by, two patch names, e.g. [\"back\", \"front\"]; got {wrap!r}")
            if any(opts.get(k) is not None for k in ("rotation_axis", "rotation_angle_deg", "translation")):
                raise InputError(f"{where} {list(patches)}: a pair with wrap (a sliding interface) has no "
                                 f"transform of its own")
            opts["wrap"] = tuple(wrap)
            opts["translation"] = (0.0, 0.0, 0.0)
        for key in ("rotation_axis", "rotation_centre", "translation"):
            if opts.get(key) is not None:
                opts[key] = _vector(opts[key], f"{where} {list(patches)} {key}")
        if opts.get("rotation_axis") is not None and np.linalg.norm(opts["rotation_axis"]) == 0:
            raise InputError(f"{where} {list(patches)} rotation_axis: must not be zero")
        angle = opts.get("rotation_angle_deg")
        if angle is not None and (isinstance(angle, bool) or not isinstance(angle, int | float)
                                  or not math.isfinite(angle)):
            raise InputError(f"{where} {list(patches)} rotation_angle_deg: a number of degrees, got {angle!r}")
        if opts.get("translation") is not None and opts.get("rotation_axis") is not None:
            raise InputError(f"{where} {list(patches)}: give rotation_axis or translation, not both")
        if opts.get("rotation_axis") is None and (opts.get("rotation_centre") is not None or angle is not None):
            raise InputError(f"{where} {list(patches)}: rotation_centre and rotation_angle_deg need rotation_axis")
        return cls(patches[0], patches[1], **opts)


def _vector(v, what):
    return tuple(float(x) for x in three_numbers(v, what))


def read_openfoam_pairs(case) -> list[PeriodicPair]:
    """The cyclic / cyclicAMI pairs of an OpenFOAM case (constant/polyMesh/boundary), with their transforms."""
    case = os.fspath(case)
    path = os.path.join(case if os.path.isdir(case) else os.path.dirname(case), "constant", "polyMesh", "boundary")
    if not os.path.isfile(path):
        return []
    text = read_without_comments(path)
    entries, wedges = {}, []
    for m in re.finditer(r"(\w[\w.:-]*)\s*\{([^{}]*)\}", text):
        body = m.group(2)
        kind = re.search(r"\btype\s+(\w+)\s*;", body)
        if kind and kind.group(1) in ("cyclic", "cyclicAMI", "cyclicPeriodicAMI"):
            entries[m.group(1)] = body
        elif kind and kind.group(1) == "wedge":
            wedges.append(m.group(1))
    pairs, seen = [], set()
    if len(wedges) == 2:  # an axisymmetric case: its two wedge planes are one seam, turned by the wedge's angle
        pairs.append(PeriodicPair(wedges[0], wedges[1], source=f"{path} ({wedges[0]}, {wedges[1]}: type wedge)",
                                  wedge=True))
    for name, body in entries.items():
        nb = re.search(r"\bneighbourPatch\s+([\w.:-]+)\s*;", body)
        if name in seen or nb is None:
            continue
        other = nb.group(1)
        seen.update((name, other))

        def vec(key, body=body):
            parts = vector_entry(body, key)
            return tuple(float(x) for x in parts) if parts else None

        transform = re.search(r"\btransform\s+(\w+)\s*;", body)
        transform = transform.group(1) if transform else None
        kind = re.search(r"\btype\s+(\w+)\s*;", body).group(1)
        src = f"{path} ({name}: type {kind}, transform {transform})"
        periodic = re.search(r"\bperiodicPatch\s+([\w.:-]+)\s*;", body)
        if kind == "cyclicPeriodicAMI" and periodic is not None:
            # a sliding interface whose sides need not overlap: what leaves one side off the other's extent comes
            # in through the other's periodic copy (the two patches coincide where they overlap: no transform)
            wrap_nb = re.search(r"\bneighbourPatch\s+([\w.:-]+)\s*;", entries.get(periodic.group(1), ""))
            if wrap_nb is None:
                raise PatchError(f"{src}: its periodicPatch {periodic.group(1)!r} is no cyclic patch with a "
                                 f"neighbourPatch in {path}")
            pairs.append(PeriodicPair(name, other, translation=(0.0, 0.0, 0.0), source=src,
                                      wrap=(periodic.group(1), wrap_nb.group(1))))
        elif transform == "rotational" or vec("rotationAxis") is not None:
            ang = re.search(r"\brotationAngle\s+([-+0-9.eE]+)\s*;", body)
            pairs.append(PeriodicPair(name, other, rotation_axis=vec("rotationAxis"),
                                      rotation_centre=vec("rotationCentre") or (0.0, 0.0, 0.0),
                                      rotation_angle_deg=float(ang.group(1)) if ang else None, source=src))
        elif transform == "translational" and vec("separationVector") is not None:
            # OpenFOAM's separationVector points from this patch to its neighbour ... as the translation a -> b
            pairs.append(PeriodicPair(name, other, translation=vec("separationVector"), source=src))
        else:
            pairs.append(PeriodicPair(name, other, source=src))
    return pairs


def rotation_matrix(axis, angle):
    """Rodrigues: the right-handed rotation by ``angle`` (radians) about the unit vector ``axis``."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


def _patch_faces(flow, name):
    i = flow.patch_index(name)
    faces = np.flatnonzero(flow.face_patch == i)
    if len(faces) == 0:
        raise PatchError(f"periodic patch {name!r} has no faces")
    tm = flow.mesh
    return tm.face_centre[faces], tm.face_normal[faces], tm.face_area[faces]


def _mean_normal(n, a) -> np.ndarray:
    """The area-weighted mean of a patch's face normals, as a unit vector."""
    m = (n * a[:, None]).sum(axis=0)
    return m / np.linalg.norm(m)


def _planes_meet(na, aa, nb, ab) -> bool:
    """Both patches are planes (every face normal within ~0.1° of the mean) and not parallel."""
    if min(np.linalg.norm((na * aa[:, None]).sum(axis=0)) / aa.sum(),
           np.linalg.norm((nb * ab[:, None]).sum(axis=0)) / ab.sum()) < 1e-6:
        return False  # a closed surface (a full ring's interface, mixerVesselAMI2D): its normals sum to nothing
    means = [_mean_normal(n, a) for n, a in ((na, aa), (nb, ab))]
    if min((na @ means[0]).min(), (nb @ means[1]).min()) < 1.0 - 2e-6:
        return False
    return bool(np.linalg.norm(np.cross(*means)) > 1e-6)


def wedge_axis(ca, na, aa, cb, nb, ab, where):
    """(axis, a point on it) of two planar patches: the line where their planes meet (OpenFOAM's wedge)."""
    planes = []
    for c, n, a in ((ca, na, aa), (cb, nb, ab)):
        normal = _mean_normal(n, a)
        offset = float(normal @ ((c * a[:, None]).sum(axis=0) / a.sum()))
        if np.abs(c @ normal - offset).max() > 1e-6 * max(np.ptp(c, axis=0).max(), 1e-300):
            raise PatchError(f"{where}: the wedge patches must be planes; give the pair's rotation_axis")
        planes.append((normal, offset))
    axis = np.cross(planes[0][0], planes[1][0])
    if np.linalg.norm(axis) < 1e-9:
        raise PatchError(f"{where}: the two wedge planes are parallel; give the pair's translation")
    axis /= np.linalg.norm(axis)
    axis *= np.sign(axis[np.argmax(np.abs(axis))])  # its main component positive: +x, not -x, in the notes
    point = np.linalg.solve(np.array([planes[0][0], planes[1][0], axis]), [planes[0][1], planes[1][1], 0.0])
    size = max(np.ptp(np.concatenate([ca, cb]), axis=0).max(), 1e-300)
    axis[np.abs(axis) < 1e-12] = 0.0
    point[np.abs(point) < 1e-9 * size] = 0.0  # the round-off of a point on a coordinate axis
    return axis, point


def pair_transform(flow, pair: PeriodicPair, wrap=None):
    """(Q, t, text): x_b = Q x_a + t for the pair, checked against the two patches' faces; ``wrap`` (Q, t) of
    the pair's periodic pair (PeriodicPair.wrap), under which a face may land on b one period on or back."""
    ca, na, aa = _patch_faces(flow, pair.a)
    cb, nb, ab = _patch_faces(flow, pair.b)
    if pair.rotation_axis is None and pair.translation is None and (pair.wedge or _planes_meet(na, aa, nb, ab)):
        # a wedge, or two plane sides that are not parallel: the rotation about the line where the planes meet
        axis, point = wedge_axis(ca, na, aa, cb, nb, ab, f"periodic pair {pair.a!r} -> {pair.b!r} ({pair.source})")
        pair = PeriodicPair(pair.a, pair.b, tuple(axis), tuple(point), None, None, pair.source, pair.wedge)
    ga = (ca * aa[:, None]).sum(axis=0) / aa.sum()  # area-weighted centroids
    gb = (cb * ab[:, None]).sum(axis=0) / ab.sum()
    if pair.rotation_axis is not None:
        k = np.asarray(pair.rotation_axis, float)
        k = k / np.linalg.norm(k)
        c = np.asarray(pair.rotation_centre or (0.0, 0.0, 0.0), float)
        if pair.rotation_angle_deg is not None:
            angle = math.radians(pair.rotation_angle_deg)
        else:
            ra, rb = ga - c, gb - c
            ra, rb = ra - (ra @ k) * k, rb - (rb @ k) * k
            if min(np.linalg.norm(ra), np.linalg.norm(rb)) < 1e-9 * max(np.ptp(ca, axis=0).max(), 1e-300):
                raise PatchError(f"periodic pair {pair.a!r}, {pair.b!r}: a centroid lies on the rotation axis, so "
                                 f"the angle cannot be found from it; give rotation_angle_deg")
            angle = math.atan2(k @ np.cross(ra, rb), ra @ rb)
        Q = rotation_matrix(k, angle)
        t = c - Q @ c
        text = f"rotation by {math.degrees(angle):.6g} deg about the axis {_xyz(k)} through {_xyz(c)} m"
    else:
        Q = np.eye(3)
        t = np.asarray(pair.translation, float) if pair.translation is not None else gb - ga
        t = np.where(np.abs(t) < 1e-12 * np.linalg.norm(t), 0.0, t)  # centroids' round-off off the axes
        text = f"translation by {_xyz(t)} m"
        if pair.translation is None and np.linalg.norm(t) < COINCIDENT * np.sqrt(np.mean(aa)):
            # the two patches lie on one another: an interface between two meshes (OpenFOAM's cyclicAMI between
            # a rotor's and a stator's zones, transform noOrdering).  The centroids differ by how each side's
            # facets cut the curved surface (annularThermalMixer: 1.1e-6 m on 2.3 mm faces); no translation
            t = np.zeros(3)
            text = "none: the two patches coincide (an interface between two meshes)"
    others = []
    if pair.wrap is not None and wrap is not None:
        Qw, tw = wrap
        others = [(Qw, tw), (Qw.T, -Qw.T @ tw)]  # (Q = I, t = 0 here: they compose either way round)
        text = (f"none where the two patches overlap, the rest one period on or back by {pair.wrap[0]!r} <-> "
                f"{pair.wrap[1]!r} (a sliding interface)")
    _check(pair.a, pair.b, Q, t, ca, na, aa, cb, nb, ab, text, pair.source, others)
    _check(pair.b, pair.a, Q.T, -Q.T @ t, cb, nb, ab, ca, na, aa, text + " (inverse)", pair.source, others)
    return Q, t, text


def _xyz(v):
    return "(" + ", ".join(f"{float(x):.6g}" for x in v) + ")"


PTAB_WIDTH = 13  # a row of the push's table: Q row by row, t, and the row a sliding interface's images wrap by
COINCIDENT = 0.1  # centroids closer than this many face sizes: the patches coincide (no transform)
BRUTE_FORCE_PAIRS = 2 * 10**7  # below this many point pairs, nearest neighbours without scipy.spatial


def _nearest(points, targets):
    """(distance, index) of the nearest of ``targets`` to each of ``points``.  Seams of up to a few thousand faces
    (BRUTE_FORCE_PAIRS) by chunks of all distances, ~0.1 s at most: importing scipy.spatial for a KD-tree costs
    0.4 s, a tenth of a small periodic run."""
    if len(points) * len(targets) > BRUTE_FORCE_PAIRS:
        from scipy.spatial import cKDTree

        return cKDTree(targets).query(points)
    dist, index = np.empty(len(points)), np.empty(len(points), np.int64)
    chunk = max(1, BRUTE_FORCE_PAIRS // (20 * max(len(targets), 1)))
    for start in range(0, len(points), chunk):
        d2 = ((points[start:start + chunk, None, :] - targets[None, :, :]) ** 2).sum(axis=2)
        index[start:start + chunk] = np.argmin(d2, axis=1)
        dist[start:start + chunk] = np.sqrt(d2[np.arange(len(d2)), index[start:start + chunk]])
    return dist, index


def _check(a, b, Q, t, ca, na, aa, cb, nb, ab, text, source, others=()):
    """a's faces mapped by (Q, t) lie on b, and a's fluid side maps outside b (normals into the fluid opposite).
    "On b": the mapped centre within 0.75 of the larger of its face's and the nearest b face's size from that
    face's centre (the two sides may be meshed differently, as OpenFOAM's cyclicAMI allows); or, mapped on by one
    of ``others`` ((Q, t) each: a sliding interface's periodic copies), on b there."""
    mapped = ca @ Q.T + t
    dist, j = _nearest(mapped, cb)
    turn = np.repeat(Q[None], len(ca), axis=0)
    for Qo, to in others:
        d, k = _nearest(mapped @ Qo.T + to, cb)
        better = d < dist
        dist, j = np.where(better, d, dist), np.where(better, k, j)
        turn[better] = Qo @ Q
    size = np.sqrt(np.maximum(ab[j], aa))
    far = dist > 0.75 * size + 1e-9 * np.sqrt(ab.sum())
    how = f"the {text} (from {source})"
    if np.any(far):
        i = int(np.argmax(dist / size))
        raise PatchError(f"periodic pair {a!r} -> {b!r}: {int(far.sum())} of {len(ca)} faces of {a!r} do not land "
                         f"on {b!r} under {how}; e.g. the face at {_xyz(ca[i])} m maps to {_xyz(mapped[i])} m, "
                         f"{dist[i]:.3g} m from the nearest face of {b!r}. Give "
                         f"the pair's rotation_axis (and rotation_centre) or translation")
    facing = np.einsum("ij,ij->i", np.einsum("ikl,il->ik", turn, na), nb[j])
    if np.median(facing) > -0.5:
        raise PatchError(f"periodic pair {a!r} -> {b!r}: under {how} the fluid beside {a!r} maps onto the fluid "
                         f"beside {b!r} (the normals do not face each other: median cosine {np.median(facing):.2f}); "
                         f"the transform goes the wrong way round (check the sign of rotation_angle_deg or "
                         f"translation)")


def resolve_pairs(flow, pairs, patch_types):
    """The run's periodic pairs: those given (``pairs``: PeriodicPair, ``(a, b)`` or dicts), then the OpenFOAM
    case's cyclic pairs of patches not named in them.  A given pair without a transform takes the file's for the
    same two patches.  ``patch_types`` is the resolved type of every patch: each 'periodic' patch must be in
    exactly one pair, and each patch of a pair must be 'periodic'."""
    given = [PeriodicPair.parse(p) for p in (pairs or [])]
    case = getattr(flow, "openfoam_case", None) or flow.source  # an export in its case: the case's pairs
    from_file = {frozenset((p.a, p.b)): p for p in read_openfoam_pairs(case)}
    out, named = [], {}
    for p in given:
        for name in (p.a, p.b):
            flow.patch_index(name)  # exists
            if name in named:
                raise InputError(f"periodic: patch {name!r} is in two pairs ({named[name]} and {[p.a, p.b]})")
            named[name] = [p.a, p.b]
        f = from_file.get(frozenset((p.a, p.b)))
        if f is not None and p.rotation_axis is None and p.translation is None:
            p = f if f.a == p.a else _swapped(f)
        out.append(p)
    for key, f in from_file.items():
        if not (key & set(named)) and all(patch_types.get(n) == "periodic" for n in key):
            out.append(f)
            named.update({n: [f.a, f.b] for n in key})
    for name, kind in patch_types.items():
        if kind == "periodic" and name not in named:
            raise InputError(f"patch {name!r} is periodic but has no partner: give the pair, e.g. periodic = "
                             f"[[{name!r}, 'other_side']]")
    for name in named:
        if patch_types.get(name) != "periodic":
            raise InputError(f"patch {name!r} is in a periodic pair but has type {patch_types.get(name)!r}")
    return out


def _swapped(p: PeriodicPair) -> PeriodicPair:
    """The same pair seen from b: the inverse transform."""
    if p.rotation_axis is not None:
        ang = None if p.rotation_angle_deg is None else -p.rotation_angle_deg
        return PeriodicPair(p.b, p.a, p.rotation_axis, p.rotation_centre, ang, None, p.source, p.wedge, p.wrap)
    tr = None if p.translation is None else tuple(-x for x in p.translation)
    return PeriodicPair(p.b, p.a, None, None, None, tr, p.source, p.wedge, p.wrap)


def kernel_table(flow, pairs):
    """(ptab, leaving, texts): the push's table, one row (Q row by row, then t, then the first row of the pair a
    sliding interface's images wrap by, or -1) per direction of each pair, the
    patch index each row's crossings leave through, and a line per pair saying its transform."""
    rows, leaving, texts = [], [], []
    index = {frozenset((p.a, p.b)): i for i, p in enumerate(pairs)}
    found = {}  # pair index: (Q, t), the pairs without a wrap first (a sliding interface's check needs its wrap's)
    for i in sorted(range(len(pairs)), key=lambda i: pairs[i].wrap is not None):
        p = pairs[i]
        wrap = None
        if p.wrap is not None:
            k = index.get(frozenset(p.wrap))
            if k is None or pairs[k].wrap is not None:
                raise PatchError(f"periodic pair {p.a!r} -> {p.b!r} ({p.source}): its periodic patches "
                                 f"{list(p.wrap)} are not a periodic pair of the run")
            Qk, tk, _ = found[k]
            wrap = (Qk, tk) if pairs[k].a == p.wrap[0] else (Qk.T, -Qk.T @ tk)
        found[i] = best_transform(flow, p, wrap)
    for i, p in enumerate(pairs):
        Q, t, text = found[i]
        # the last column: the first row of the pair an image off the partner wraps by (-1: none)
        w = -1.0 if p.wrap is None else float(2 * index[frozenset(p.wrap)])
        rows.append(np.concatenate([Q.ravel(), t, [w]]))
        leaving.append(flow.patch_index(p.a))
        Qi = Q.T
        rows.append(np.concatenate([Qi.ravel(), -Qi @ t, [w]]))
        leaving.append(flow.patch_index(p.b))
        texts.append(f"periodic {p.a!r} -> {p.b!r}: {text}")
    ptab = np.ascontiguousarray(np.array(rows, dtype=np.float64).reshape(-1, PTAB_WIDTH))
    return ptab, leaving, texts


def best_transform(flow, p: PeriodicPair, wrap=None):
    """pair_transform; for a transform read from an OpenFOAM file, whose sign conventions for rotationAngle and
    separationVector this module does not rely on, the opposite sign is tried when the first does not fit."""
    try:
        return pair_transform(flow, p, wrap)
    except PatchError as first:
        if p.source == "scene" or (p.rotation_angle_deg is None and p.translation is None):
            raise
        flipped = PeriodicPair(p.a, p.b, p.rotation_axis, p.rotation_centre,
                               None if p.rotation_angle_deg is None else -p.rotation_angle_deg,
                               None if p.translation is None else tuple(-x for x in p.translation), p.source,
                               p.wedge, p.wrap)
        try:
            return pair_transform(flow, flipped, wrap)
        except PatchError:
            raise first from None
