"""Deposit along a wall, the picture a paper prints: per-area deposit against arc length or angle.

Where a wall is a line: in a 2-D case (a one-cell-thick mesh), each wall face is the edge it leaves on the
lower plane of the thin axis; the edges of a patch are chained into polylines (a patch may give several).

    open chain     arc length s from its upstream end (the end with the smaller coordinate along the flow)
    closed circle  (relative rms residual of a circle fit < 1e-3: a cylinder) angle from the stagnation point,
                   0° facing -flow_direction, signed -180..180°, positive on the side of thin_axis × flow
    other closed   (a leading edge, an airfoil) signed arc length from the stagnation point, the most upstream
                   point, positive along the side of thin_axis × flow up to the most downstream point

Bodies of revolution in 3-D: a wall patch whose normals all lie in one plane and whose face centres,
projected on that plane, lie on a circle (relative rms < 1e-2) that they face out of, over half a turn at
least (a cylinder across a 3-D domain; not the curved walls of a duct bend), is binned
by angle about its axis, one bin per angular column of faces, mass and area summed per bin. The inside of a
duct of revolution (a pipe, a periodic sector of one, a cone: ``unwrapped.duct_of_revolution``) is binned by
distance along its axis, one bin per axial column of faces (up to 200 even bins on an unstructured wall),
each row the circumferential sum. Other 3-D walls that run from an inlet to an outlet (a duct bend, a
passage; the boundary surface says where the inlets and outlets are) are binned by the distance along the duct
from the inlet (``duct_path``: a harmonic coordinate from the inlet rim to the outlet rim, turned into length
along the path of its level sets' centroids), 200 even bins or fewer on a coarse wall. A wall that touches no
inlet or no outlet (a body in the flow that is not of revolution) has no natural line; it gets no profile,
and ``wall_profiles`` leaves it out.

Each profile row sums its faces: area, stuck mass, impacts; per-area values are sums / area (fluxes are
area-weighted), so the rows' areas add up to the patch's.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from dataclasses import field as dataclass_field
from pathlib import Path

import numpy as np

from .figure import decade_scale, new_figure, save, scaled_label
from .mapdata import (
    face_geometry,
    field_label,
    field_values,
    length_unit,
    particle_counts,
    patch_names,
    section_segments,
    thin_axis,
)
from .mapdata import flow_direction as map_flow_direction

CIRCLE_RMS_2D = 1e-3
CIRCLE_RMS_3D = 1e-2
RATE_FIELDS = ("deposition_flux", "impact_rate_per_area")   # per-area rates on the map: area-weighted


@dataclass
class Profile:
    """One wall line: rows in order along it, each summing one or more wall faces.

    kind: 'arc_length' (open chain), 'angle' (circle or body of revolution), 'signed_arc_length' (other
    closed chain), 'axial_distance' (the inside of a duct of revolution), 'duct_distance' (any other duct). s [m]
    is the arc length of each row's midpoint (for circles R times the angle in rad; for a duct of revolution
    the distance along the axis from its upstream end, for another duct the distance along it from the inlet);
    angle [deg] is set for 'angle' profiles only.
    """

    patch: str
    chain: int
    kind: str
    s: np.ndarray
    angle: np.ndarray | None
    columns: dict = dataclass_field(default_factory=dict)   # 'area', 'stuck_mass', 'impacts', per-area values, ...
    length: float = 0.0                           # chain length [m] (circumference for closed chains)
    radius: float | None = None
    row_width: float | None = None                # [m] rows of even width (a duct's distance), else per face
    where: np.ndarray | None = None               # a 2-D chain's place [m]: open, its start and end (2, 3); closed,
    #                                               its centroid (1, 3); what names it when a wall has several

    def coordinate(self) -> np.ndarray:
        return self.angle if self.kind == "angle" else self.s


def _columns(dep, groups: np.ndarray, count: int, areas: np.ndarray) -> dict:
    """Per-row sums over the faces of each row (``groups``: row of each face, -1 for none)."""
    ok = groups >= 0
    rows = groups[ok]

    def total(values):
        return np.bincount(rows, weights=np.asarray(values, float)[ok], minlength=count)

    area = total(areas)
    safe = np.maximum(area, 1e-300)
    out = {"area": area}
    for name in ("stuck_mass", "stuck", "impacts"):
        if name in dep.cell_data:
            out[name] = total(dep.cell_data[name])
    if "stuck_mass" in out:
        out["stuck_mass_per_area"] = out["stuck_mass"] / safe
    if "impacts" in out:
        out["impacts_per_area"] = out["impacts"] / safe
    for name in RATE_FIELDS:
        if name in dep.cell_data:
            out[name] = total(np.asarray(dep.cell_data[name], float) * areas) / safe
    return out


def _fit_circle(uv: np.ndarray) -> tuple[np.ndarray, float, float]:
    """Least-squares circle through 2-D points: centre, radius, relative rms residual."""
    a = np.column_stack([uv, np.ones(len(uv))])
    coef = np.linalg.lstsq(a, (uv**2).sum(axis=1), rcond=None)[0]
    centre = coef[:2] / 2.0
    radius = float(np.sqrt(max(coef[2] + centre @ centre, 0.0)))
    residual = np.linalg.norm(uv - centre, axis=1) - radius
    return centre, radius, float(np.sqrt(np.mean(residual**2)) / max(radius, 1e-300))


def _chains(a: np.ndarray, b: np.ndarray) -> list[tuple[list[int], list[int], bool]]:
    """Chains of the graph with edges (a[i], b[i]): (nodes in order, edges in order, closed)."""
    incident: dict[int, list[int]] = {}
    for e, (i, j) in enumerate(zip(a, b, strict=True)):
        incident.setdefault(int(i), []).append(e)
        incident.setdefault(int(j), []).append(e)
    used = np.zeros(len(a), bool)

    def walk(node, edge):
        nodes, edges = [node], []
        while not used[edge]:
            used[edge] = True
            edges.append(edge)
            node = int(b[edge]) if int(a[edge]) == node else int(a[edge])
            nodes.append(node)
            if len(incident[node]) != 2:
                break
            edge = next(e for e in incident[node] if e != edge)
        return nodes, edges

    out = []
    for node, edges in incident.items():  # open chains start and end where the line ends or branches
        if len(edges) != 2:
            for e in edges:
                if not used[e]:
                    nodes, chain = walk(node, e)
                    out.append((nodes, chain, False))
    for e in range(len(a)):  # what is left are loops
        if not used[e]:
            nodes, chain = walk(int(a[e]), e)
            out.append((nodes, chain, True))
    return out


def _in_plane_flow(flow, axis_vector) -> np.ndarray:
    """The flow direction projected on the plane normal to ``axis_vector`` (a default axis when unknown)."""
    f = np.array([1.0, 0.0, 0.0]) if flow is None else np.asarray(flow, float)
    f = f - (f @ axis_vector) * axis_vector
    if np.linalg.norm(f) < 1e-6:
        f = np.roll(axis_vector, 1)
    return f / np.linalg.norm(f)


def _profiles_2d(dep, axis: int, flow) -> list[Profile]:
    start, end = section_segments(dep, axis)
    _, _, areas = face_geometry(dep)
    size = float(np.ptp(np.asarray(dep.points, float), axis=0).max())
    keys = np.round(np.concatenate([start, end]) / (1e-9 * max(size, 1e-300))).astype(np.int64)
    node_xyz_key, node_of = np.unique(keys, axis=0, return_inverse=True)
    node_xyz = np.zeros((len(node_xyz_key), 3))
    node_xyz[node_of.ravel()] = np.concatenate([start, end])
    na, nb = node_of.ravel()[: len(start)], node_of.ravel()[len(start):]
    thin = np.eye(3)[axis]
    f = _in_plane_flow(flow, thin)
    across = np.cross(thin, f)  # positive side of angles and signed arc lengths
    patch = np.asarray(dep.cell_data["patch"], np.int64) if "patch" in dep.cell_data else np.zeros(len(start), int)
    names = patch_names(dep)
    out = []
    for p in np.unique(patch):
        faces = np.flatnonzero(patch == p)
        # faces with the same edge (a ribbon split into triangles) share one segment of the chain
        pair = np.sort(np.column_stack([na[faces], nb[faces]]), axis=1)
        segs, seg_of_face = np.unique(pair, axis=0, return_inverse=True)
        seg_of_face = seg_of_face.ravel()
        for k, (nodes, edges, closed) in enumerate(_chains(segs[:, 0], segs[:, 1])):
            xyz = node_xyz[nodes]
            seg_len = np.linalg.norm(np.diff(xyz, axis=0), axis=1)
            s_mid = np.concatenate([[0.0], np.cumsum(seg_len)])[:-1] + 0.5 * seg_len
            total = float(seg_len.sum())
            angle, radius, kind = None, None, "arc_length"
            where = xyz.mean(axis=0)[None] if closed else xyz[[0, -1]]
            if not closed:
                if xyz[-1] @ f < xyz[0] @ f - 1e-9 * size:  # measure from the upstream end
                    s_mid = total - s_mid
                    where = where[::-1]
            else:
                uv = np.column_stack([xyz @ f, xyz @ across])
                centre, r, rms = _fit_circle(uv[:-1])
                mid = 0.5 * (uv[:-1] + uv[1:])
                if rms < CIRCLE_RMS_2D:
                    d = mid - centre
                    angle = np.degrees(np.arctan2(d[:, 1], -d[:, 0]))  # 0 at the point facing -flow
                    kind, radius, s_mid = "angle", r, r * np.radians(angle)
                else:
                    kind, s_mid = "signed_arc_length", _signed_from_stagnation(uv[:-1], seg_len)
            row = np.full(len(start), -1)  # the profile row of each face of the map
            position = np.full(len(segs), -1)
            position[edges] = np.arange(len(edges))
            row[faces] = position[seg_of_face]
            cols = _columns(dep, row, len(edges), areas)
            order = np.argsort(angle if angle is not None else s_mid, kind="stable")
            out.append(Profile(names[p], k, kind, s_mid[order], None if angle is None else angle[order],
                               {c: v[order] for c, v in cols.items()}, total, radius, where=where))
    return out


def _signed_from_stagnation(uv: np.ndarray, seg_len: np.ndarray) -> np.ndarray:
    """Closed chain (nodes uv, edge i from node i to i+1 mod n): signed arc length of each edge midpoint from
    the most upstream node, positive along the side of +v (thin_axis × flow) up to the most downstream node."""
    n = len(uv)
    stag, trail = int(np.argmin(uv[:, 0])), int(np.argmax(uv[:, 0]))
    order = (np.arange(n) + stag) % n  # edges in loop order from the stagnation node
    lengths = seg_len[order]
    s_fwd = np.cumsum(lengths) - 0.5 * lengths
    perimeter = float(lengths.sum())
    s_trail = float(lengths[: (trail - stag) % n].sum())
    forward_side = s_fwd <= s_trail
    forward_v = uv[(order[forward_side] + 1) % n, 1].mean() - uv[stag, 1] if forward_side.any() else 1.0
    sign = 1.0 if forward_v >= 0 else -1.0
    signed = np.where(forward_side, sign * s_fwd, -sign * (perimeter - s_fwd))
    out = np.empty(n)
    out[order] = signed
    return out


def _profiles_revolution(dep, flow) -> list[Profile]:
    centres, normals, areas = face_geometry(dep)
    patch = np.asarray(dep.cell_data["patch"], np.int64) if "patch" in dep.cell_data else np.zeros(len(areas), int)
    names = patch_names(dep)
    out = []
    for p in np.unique(patch):
        faces = np.flatnonzero(patch == p)
        w = areas[faces] / max(areas[faces].sum(), 1e-300)
        scatter = (normals[faces] * w[:, None]).T @ normals[faces]
        eigval, eigvec = np.linalg.eigh(scatter)
        if not (eigval[0] < 0.02 and eigval[1] > 0.15):  # normals must fan out in one plane: a cylinder
            continue
        axis = eigvec[:, 0] * np.sign(eigvec[np.argmax(np.abs(eigvec[:, 0])), 0])
        if flow is not None and abs(np.asarray(flow) @ axis) > 0.9:  # a pipe along the flow has no stagnation
            continue
        f = _in_plane_flow(flow, axis)
        across = np.cross(axis, f)
        uv = np.column_stack([centres[faces] @ f, centres[faces] @ across])
        centre, radius, rms = _fit_circle(uv)
        d = uv - centre
        outward = (normals[faces] @ np.column_stack([f, across]) * d).sum(axis=1) / np.linalg.norm(d, axis=1)
        angle = np.degrees(np.arctan2(d[:, 1], -d[:, 0]))
        covered = len(np.unique(np.floor((angle + 180.0) / 10.0)))
        # a body in the flow: on a circle, facing out of it (a duct's concave wall faces in), half round at least
        if rms >= CIRCLE_RMS_3D or np.average(outward, weights=areas[faces]) < 0.9 or covered < 18:
            continue
        # one bin per angular column of faces (up to 1° bins on very fine meshes)
        step = 1.0 if len(np.unique(np.round(angle, 2))) > 360 else 0.01
        column, bin_of_face = np.unique(np.round(angle / step) * step, return_inverse=True)
        row = np.full(len(areas), -1)
        row[faces] = bin_of_face.ravel()
        cols = _columns(dep, row, len(column), areas)
        mean_angle = np.bincount(bin_of_face.ravel(), weights=angle * areas[faces]) / cols["area"]
        out.append(Profile(names[p], 0, "angle", radius * np.radians(mean_angle), mean_angle, cols,
                           2 * np.pi * radius, radius))
    return out


def _profiles_duct(dep, flow) -> list[Profile]:
    """Each wall patch of a duct of revolution against the distance along the axis (from the wall's upstream
    end, the axis oriented along the flow), one row per axial column of faces."""
    from .unwrapped import duct_of_revolution

    duct = duct_of_revolution(dep, flow)
    if duct is None:
        return []
    centres, _, areas = face_geometry(dep)
    ends = (np.asarray(dep.points, float) - duct.centre) @ duct.axis
    along = (centres - duct.centre) @ duct.axis - ends.min()  # from the wall's upstream edge
    columns = np.unique(np.round(along / max(np.ptp(along), 1e-300), 6))
    if len(columns) > 400:  # an unstructured wall: even bins
        edges = np.linspace(0.0, np.ptp(along), 201)
        column_of = np.clip(np.searchsorted(edges, along, side="right") - 1, 0, 199)
    else:
        column_of = np.searchsorted(columns, np.round(along / max(np.ptp(along), 1e-300), 6))
    patch = np.asarray(dep.cell_data["patch"], np.int64) if "patch" in dep.cell_data else np.zeros(len(areas), int)
    names = patch_names(dep)
    out = []
    for p in np.unique(patch):
        faces = np.flatnonzero(patch == p)
        used, row_of = np.unique(column_of[faces], return_inverse=True)
        row = np.full(len(areas), -1)
        row[faces] = row_of.ravel()
        cols = _columns(dep, row, len(used), areas)
        s = np.bincount(row_of.ravel(), weights=along[faces] * areas[faces]) / cols["area"]
        out.append(Profile(names[p], 0, "axial_distance", s, None, cols, float(np.ptp(ends)),
                           float(np.average(duct.radius[faces], weights=areas[faces]))))
    return out


def _profiles_duct_path(dep, boundary) -> list[Profile]:
    """Each wall patch of a duct from an inlet to an outlet against the distance along it from the inlet
    (``duct_path``), in even bins (200, or a fifth of the patch's faces on a coarse wall)."""
    from .duct_path import duct_path_distance

    found = duct_path_distance(dep, boundary)
    if found is None:
        return []
    along, length = found
    centres, _, areas = face_geometry(dep)
    patch = np.asarray(dep.cell_data["patch"], np.int64) if "patch" in dep.cell_data else np.zeros(len(areas), int)
    names = patch_names(dep)
    out = []
    for p in np.unique(patch):
        faces = np.flatnonzero((patch == p) & np.isfinite(along))
        if not len(faces):
            continue
        count = int(min(200, max(10, len(faces) // 5)))
        edges = np.linspace(0.0, length, count + 1)
        used, row_of = np.unique(np.clip(np.searchsorted(edges, along[faces], side="right") - 1, 0, count - 1),
                                 return_inverse=True)
        row = np.full(len(areas), -1)
        row[faces] = row_of.ravel()
        cols = _columns(dep, row, len(used), areas)
        s = np.bincount(row_of.ravel(), weights=along[faces] * areas[faces]) / cols["area"]
        out.append(Profile(names[p], 0, "duct_distance", s, None, cols, length, row_width=length / count))
    return out


def wall_profiles(dep, boundary=None) -> list[Profile]:
    """Profiles of every wall patch that is a line (2-D case), a body of revolution, the inside of a duct of
    revolution or (with the ``boundary`` surface, for its inlets and outlets) any other duct (3-D); see the
    module."""
    axis = thin_axis(dep)
    flow = map_flow_direction(dep)
    if axis >= 0:
        return _profiles_2d(dep, axis, flow)
    return _profiles_revolution(dep, flow) or _profiles_duct(dep, flow) or _profiles_duct_path(dep, boundary)


def _x_label(kind: str, unit: str, reference: str | None = None) -> str:
    """The x axis's title; ``reference`` (e.g. "-x"): the map has no flow direction (a closed vessel), and lengths
    and angles are measured from that side instead of from upstream."""
    if reference is not None and kind in ("angle", "arc_length", "signed_arc_length"):
        return {"angle": f"angle from the point facing {reference} [°]",
                "arc_length": f"arc length from the end at {reference} [{unit}]",
                "signed_arc_length": f"arc length from the point facing {reference} [{unit}]"}[kind]
    return {"angle": "angle from the stagnation point [°]",
            "arc_length": f"arc length from the upstream end [{unit}]",
            "axial_distance": f"distance along the axis from the upstream end [{unit}]",
            "duct_distance": f"distance along the duct from the inlet [{unit}]",
            "signed_arc_length": f"arc length from the stagnation point [{unit}]"}[kind]


def write_profile_csv(profiles: list[Profile], path) -> Path:
    """One row per profile row: patch, chain, kind, s_m, angle_deg (empty unless an angle profile), area, sums
    and per-area values."""
    names = ["area", "stuck_mass", "stuck_mass_per_area", "deposition_flux", "stuck", "impacts",
             "impacts_per_area", "impact_rate_per_area"]
    names = [n for n in names if any(n in p.columns for p in profiles)]
    units = {"area": "m2", "stuck_mass": "kg", "stuck_mass_per_area": "kg_m2", "deposition_flux": "kg_m2_s",
             "impacts_per_area": "1_m2", "impact_rate_per_area": "1_m2_s"}
    path = Path(path)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["patch", "chain", "kind", "s_m", "angle_deg"] + [f"{n}_{units[n]}" if n in units else n
                                                                    for n in names])
        for p in profiles:
            for i in range(len(p.s)):
                angle = "" if p.angle is None else f"{p.angle[i]:.6g}"
                w.writerow([p.patch, p.chain, p.kind, f"{p.s[i]:.9g}", angle]
                           + [f"{p.columns[n][i]:.9g}" if n in p.columns else "" for n in names])
    return path


STUCK_PER_BIN = 8              # the bold curve of a profile: bins holding this many stuck particles on average
MIN_BINS, MAX_BINS = 8, 40


def binned_profile(p: Profile, names, factor: float = 1.0):
    """(edges, {name: per-area value per bin}) of a profile cut into even bins of its coordinate (angle in deg,
    else length / ``factor``), as many as give ~STUCK_PER_BIN stuck particles per bin (MIN_BINS to MAX_BINS);
    (None, {}) when that is over half its rows (a coarse wall is drawn row by row).  Each bin's value is the
    area-weighted mean of its rows (sum of mass or rate times area over the bin's area), NaN where a bin has no
    face.  One face per row is noise where a few particles stick on a fine mesh; the bins are the curve to read."""
    x = p.angle if p.kind == "angle" else p.s / factor
    stuck = float(np.sum(p.columns.get("stuck", 0.0)))
    count = int(min(max(MIN_BINS, round(stuck / STUCK_PER_BIN)), MAX_BINS))
    if count > len(x) / 2:  # a coarse wall: its rows are the bins (even bins across them would alias)
        return None, {}
    lo, hi = (-180.0, 180.0) if p.kind == "angle" else (float(min(x.min(), 0.0)) if p.kind != "signed_arc_length"
                                                        else float(x.min()), float(x.max()))
    if p.kind in ("arc_length", "axial_distance", "duct_distance"):
        hi = max(hi, p.length / factor)
    edges = np.linspace(lo, hi, count + 1) if hi > lo else np.array([lo, lo + 1.0])
    which = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, len(edges) - 2)
    area = np.bincount(which, weights=p.columns["area"], minlength=len(edges) - 1)
    out = {}
    for name in names:
        if name in p.columns:
            total = np.bincount(which, weights=p.columns[name] * p.columns["area"], minlength=len(edges) - 1)
            out[name] = np.where(area > 0, total / np.maximum(area, 1e-300), np.nan)
    return edges, out


def bins_label(binned_walls) -> str:
    """How the bold curves are binned, for the legend: "in 8 even bins (2.5 stuck particles per bin)", one figure
    where every binned wall has the same, else a list, and the walls without a stuck particle left out of the
    particles per bin.  Listing every wall's figures read "in 8, 8, 8, 8 even bins (0, 0, 0, 0 stuck particles per
    bin)" for the mixerVesselAMI2D tutorial's rotor and ring, whose 4 stuck grains all lay on unbinned baffles."""
    bins = sorted({b for b, _ in binned_walls})
    per_bin = [f"{n:.2g}" for _, n in binned_walls if n > 0]
    text = f"in {', '.join(str(b) for b in bins)} even bins"
    if not per_bin:
        return text + " (no particle stuck on them)"
    if len(set(per_bin)) == 1:
        per_bin = per_bin[:1]
    return text + f" ({', '.join(per_bin)} stuck {'particle' if per_bin == ['1'] else 'particles'} per bin)"


#: walls drawn each as its own line in deposition_profile.png; past it, the walls with the most stuck mass get a
#: line each and the rest one line together (OpenFOAM's motorBike tutorial has 68 wall patches)
MAX_WALL_LINES = 8


def grouped_for_plot(these: list[Profile]) -> list[Profile]:
    """The profiles of one kind as drawn: all of them, or, past MAX_WALL_LINES, the MAX_WALL_LINES - 1 with the
    most stuck mass and one profile of the rest's rows together ("N other walls"; its bins are area-weighted over
    them, as a wall's over its faces)."""
    if len(these) <= MAX_WALL_LINES:
        return these
    mass = [float(np.sum(q.columns.get("stuck_mass", q.columns.get("stuck", np.zeros(1))))) for q in these]
    ranked = [these[i] for i in np.argsort(mass, kind="stable")[::-1]]
    keep, rest = ranked[: MAX_WALL_LINES - 1], ranked[MAX_WALL_LINES - 1:]
    names = set.intersection(*(set(q.columns) for q in rest))
    x = np.concatenate([q.coordinate() for q in rest])
    o = np.argsort(x, kind="stable")
    angle = np.concatenate([q.angle for q in rest])[o] if rest[0].kind == "angle" else None
    merged = Profile(patch=f"{len(rest)} other walls", chain=0, kind=rest[0].kind,
                     s=np.concatenate([q.s for q in rest])[o], angle=angle,
                     columns={k: np.concatenate([q.columns[k] for q in rest])[o] for k in names},
                     length=max(q.length for q in rest))
    return keep + [merged]


#: The faint per-face line may run this far above the highest bold value before it is cut at the axis top: a
#: single grain on a small face (angledDuct's inlet duct: 455 against bins of at most 45) would otherwise set the
#: scale and flatten the bins, which are the profile to read.  (The cylinder's faint peaks are 2.6x its bins: not
#: cut.)
FAINT_HEADROOM = 3.0


def _chain_label(p: Profile, axis: int, unit: str, factor: float) -> str:
    """A line of a wall that a 2-D section cuts into several (mixerVessel2D's stator: its ring's arcs and each side
    of its four baffles), named by where it runs in the section's two axes: "stator (-100, 0)->(-75, 0) mm" from
    the end its arc length starts at, or "around (...)" for a closed one (the x label names the two axes);
    "(chain k)" where it has no place."""
    if p.where is None or axis < 0:
        return f"{p.patch} (chain {p.chain})"
    a, b = [i for i in range(3) if i != axis]

    def num(v):  # (rounded: a float32 wall at 0 is -1e-17, and -0 would read "-0")
        return f"{round(float(v) / factor, 6) + 0.0:.3g}".replace("-", "\u2212")

    pts = [f"({num(w[a])}, {num(w[b])})" for w in p.where]
    where = f"around {pts[0]}" if len(pts) == 1 else f"{pts[0]}\u2192{pts[1]}"
    return f"{p.patch} {where} {unit}"


def _fit_legend(fig, ax, handles) -> None:
    """The legend under the axes in two columns, at 8 pt or smaller until it fits the figure's width (long wall
    names beside the bins' entry ran off both sides: mixerVessel2D's six named baffle sides)."""
    renderer = fig.canvas.get_renderer()
    for size in (8.0, 7.5, 7.0, 6.5, 6.0):
        legend = ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, fontsize=size,
                           frameon=False)
        if legend.get_window_extent(renderer).width <= 0.98 * fig.bbox.width:
            return


def _finite_max(values) -> float:
    """The largest finite value, 0 for none (a bin without faces is NaN)."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    return float(v.max()) if v.size else 0.0


def _clip_faint_lines(ax, faint, bold_top) -> float:
    """Sets the left axis to show the bold lines whole and the faint ones up to FAINT_HEADROOM x the bold top;
    marks each faint value cut there with a faint triangle at the top edge. Returns the highest value cut (0
    when nothing is)."""
    highest = max((_finite_max(y) for _, y, _ in faint), default=0.0)
    if bold_top <= 0.0 or highest <= FAINT_HEADROOM * bold_top:
        return 0.0
    top = FAINT_HEADROOM * bold_top
    ax.set_ylim(0.0, top)
    for x, y, colour in faint:
        cut = y > top
        if cut.any():
            ax.plot(x[cut], np.full(int(cut.sum()), 0.97 * top), ls="none", marker="^", ms=5, color=colour,
                    alpha=0.6, clip_on=False)
    return highest


def plot_profiles(dep, path, field: str | None = None, csv_path=None, boundary=None) -> list[Profile]:
    """Deposit per area along each wall line (solid) and impacts per area (dashed, right axis); PNG at
    ``path`` and the data as ``deposition_profile.csv`` beside it (or at ``csv_path``).

    ``field``: default ``deposition_flux`` when the map has it, else ``stuck_mass_per_area``. Returns the
    profiles; writes nothing when no wall is a line, a body of revolution or a duct. ``boundary``: the run's
    boundary surface (boundary.vtp), for the inlets and outlets of a duct.
    """
    profiles = wall_profiles(dep, boundary)
    if not profiles:
        return profiles
    reference = None  # no flow direction: the 2-D profiles are measured from the default axis's low side
    if map_flow_direction(dep) is None and thin_axis(dep) >= 0:
        f = _in_plane_flow(None, np.eye(3)[thin_axis(dep)])
        reference = "-" + "xyz"[int(np.argmax(np.abs(f)))]
    field = field or ("deposition_flux" if "deposition_flux" in dep.cell_data else "stuck_mass_per_area")
    field_values(dep, field)  # unknown field: InputError naming the choices
    second = "impact_rate_per_area" if (field == "deposition_flux" and "impact_rate_per_area" in
                                        profiles[0].columns) else "impacts_per_area"
    from matplotlib import rcParams
    from matplotlib.lines import Line2D

    unit, factor = length_unit(max(p.length for p in profiles))
    kinds = [k for k in ("angle", "arc_length", "signed_arc_length", "axial_distance", "duct_distance")
             if any(p.kind == k for p in profiles)]
    # margins [in]: tick labels and titles left and right, the title on top, x label and legend under each (two
    # columns: a colour per wall, then up to three line styles; ~0.2 in per row of the legend at 8 pt)
    drawn = {k: grouped_for_plot([q for q in profiles if q.kind == k]) for k in kinds}
    legend_rows = max(-(-(len(drawn[k]) + 3) // 2) for k in kinds)
    under = 0.56 + 0.2 * legend_rows
    fig, axes = new_figure(8.5, (3.3 + under) * len(kinds), left=0.85, right=0.95, top=0.4, bottom=under,
                           rows=len(kinds), gap=under + 0.15)
    colours = rcParams["axes.prop_cycle"].by_key()["color"]
    several = {p.patch for p in profiles if p.chain > 0}
    for ax, kind in zip(axes, kinds, strict=True):
        twin = ax.twinx()
        twin.set_zorder(ax.get_zorder() - 1)  # the impacts behind the deposit
        ax.patch.set_visible(False)
        handles = []
        these = drawn[kind]
        left = decade_scale(np.concatenate([q.columns.get(field, np.zeros(1)) for q in these]))
        right = decade_scale(np.concatenate([q.columns.get(second, np.zeros(1)) for q in these]))
        binned_walls = []  # (bins, stuck per bin) of each binned wall
        bold_top, faint = 0.0, []  # the highest bold (or unbinned) value; the faint lines (x, y, colour)
        for i, p in enumerate(these):
            x = p.angle if kind == "angle" else p.s / factor
            colour = colours[i % len(colours)]
            label = _chain_label(p, thin_axis(dep), unit, factor) if p.patch in several else p.patch
            edges, binned = binned_profile(p, [field, second], factor)
            grey = "0.55" if len(these) == 1 else colour  # one wall: impacts in grey; several: in its colour
            if edges is not None:  # per face, faint; its bins bold
                y = p.columns.get(field, np.zeros_like(x)) / 10.0**left
                ax.plot(x, y, color=colour, lw=0.8, alpha=0.35)
                faint.append((x, y, colour))
                ax.stairs(binned[field] / 10.0**left, edges, color=colour, lw=2.0, baseline=None)
                bold_top = max(bold_top, _finite_max(binned[field]) / 10.0**left)
                if second in binned:
                    twin.stairs(binned[second] / 10.0**right, edges, color=grey, lw=1.0, ls="--", baseline=None)
                binned_walls.append((len(edges) - 1, float(np.sum(p.columns.get("stuck", 0.0))) / (len(edges) - 1)))
            else:
                y = p.columns.get(field, np.zeros_like(x)) / 10.0**left
                ax.plot(x, y, color=colour, lw=1.8)
                bold_top = max(bold_top, _finite_max(y))
                if second in p.columns:
                    twin.plot(x, p.columns[second] / 10.0**right, color=grey, lw=1.0, ls="--")
            handles.append(Line2D([], [], color=colour, lw=1.8, label=label))
        # the line styles, one entry each (a solid black "left" entry beside a bold black "bins" one read as two
        # curves that the plot does not have): bold = the left axis's field in bins, faint = per row, dashed = right
        name = field.replace("_", " ")
        clipped = _clip_faint_lines(ax, faint, bold_top)
        if binned_walls:
            handles.append(Line2D([], [], color="k", lw=2.0, label=f"{name} (left), {bins_label(binned_walls)}"))
            widths = {q.row_width for q in these}
            row = ("per wall face" if widths == {None} else
                   f"per {max(w for w in widths if w) / factor:.2g} {unit} of duct")
            cut = f" (triangles: cut at the top, up to {clipped:.3g})" if clipped else ""
            handles.append(Line2D([], [], color="k", lw=0.8, alpha=0.35, marker="^" if clipped else None, ms=5,
                                  label=f"{name} {row}{cut}"))
        else:
            handles.append(Line2D([], [], color="k", lw=1.8, label=name + " (left)"))
        handles.append(Line2D([], [], color="0.55" if len(these) == 1 else "k", lw=1.0, ls="--",
                              label=second.replace("_", " ") + " (right)"))
        named = [p for p in these if p.patch in several and p.where is not None and thin_axis(dep) >= 0]
        pair = "".join("xyz"[i] for i in range(3) if i != thin_axis(dep))
        ax.set_xlabel(_x_label(kind, unit, reference)
                      + (f"; a wall's lines named by their ends ({pair[0]}, {pair[1]})" if named else ""))
        ax.set_ylabel(scaled_label(field_label(field), left))
        twin.set_ylabel(scaled_label(field_label(second), right))
        ax.set_ylim(bottom=0.0)
        twin.set_ylim(bottom=0.0)
        if kind == "angle":
            ax.set_xlim(-180, 180)
            ax.set_xticks(np.arange(-180, 181, 45))
        ax.grid(True, alpha=0.3)
        # under the axes: a legend inside would hide the peaks it names
        _fit_legend(fig, ax, handles)
    injected, stuck = particle_counts(dep)
    count = f": {stuck:,} of {injected:,} particles stuck" if injected else ""
    axes[0].set_title(f"deposit along the walls{count}", fontsize=11)
    save(fig, path)
    write_profile_csv(profiles, csv_path or Path(path).with_name("deposition_profile.csv"))
    return profiles
