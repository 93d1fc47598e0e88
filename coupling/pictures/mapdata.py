"""What a deposition map says: face geometry, fields with labels and units, and the run's field data.

Reads the map by duck typing (``points``, ``faces``, ``cell_data``, ``field_data`` of a pyvista.PolyData)
and imports no pyvista itself. Old maps lack some arrays and field data; each reader here says what it
falls back to, so a picture of an old run still comes out.
"""

from __future__ import annotations

import numpy as np

from bouncestick.errors import InputError

from ..deposition import MAP_FIELDS

# Fields a picture can derive when the map does not store them (old maps): (unit, meaning).
DERIVED_FIELDS = {
    "stuck_mass_per_area": MAP_FIELDS["stuck_mass_per_area"],
    "impacts_per_area": ("1/m^2", "wall impacts / face area (simulated cloud)"),
}

# Fields that measure what stuck: when they are zero everywhere the picture says "nothing stuck".
DEPOSIT_FIELDS = ("stuck", "stuck_mass", "stuck_mass_per_area", "deposition_flux", "sticking_efficiency")

# patch_type codes of the boundary surface (VTK stores ints more readily than strings)
WALL, INLET, OUTLET, SYMMETRY = 0, 1, 2, 3


def polygons(surface) -> tuple[np.ndarray, np.ndarray]:
    """(offsets, connectivity) of the surface's polygons: polygon i is connectivity[offsets[i]:offsets[i+1]].

    A VTK surface hands its cell array over as it stores it (offsets and connectivity); anything else with a
    legacy ``faces`` array [n, i0, ..., i(n-1), n, ...] is unpacked, in one reshape when every polygon has the
    same size (a mesh of quads or of triangles).
    """
    polys = surface.GetPolys() if hasattr(surface, "GetPolys") else None
    if polys is not None and hasattr(polys, "GetOffsetsArray"):
        from vtkmodules.util.numpy_support import vtk_to_numpy

        return (vtk_to_numpy(polys.GetOffsetsArray()).astype(np.int64),
                vtk_to_numpy(polys.GetConnectivityArray()).astype(np.int64))
    flat = np.asarray(surface.faces, dtype=np.int64)
    if len(flat) == 0:
        return np.zeros(1, np.int64), np.zeros(0, np.int64)
    n = int(flat[0])
    if len(flat) % (n + 1) == 0 and np.all(flat[:: n + 1] == n):
        rows = flat.reshape(-1, n + 1)
        return np.arange(len(rows) + 1, dtype=np.int64) * n, rows[:, 1:].ravel()
    sizes, starts, i, values = [], [], 0, flat.tolist()
    while i < len(values):  # mixed sizes: one step per polygon
        sizes.append(values[i])
        starts.append(i + 1)
        i += values[i] + 1
    sizes = np.asarray(sizes, np.int64)
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    take = np.repeat(np.asarray(starts, np.int64) - offsets[:-1], sizes) + np.arange(offsets[-1])
    return offsets, flat[take]


def polygon_geometry(points: np.ndarray, offsets: np.ndarray, conn: np.ndarray):
    """Centres (vertex mean), unit normals and areas of polygons, by Newell's vector area.

    The normal follows the right-hand rule of the vertex order, which on our maps points into the fluid.
    """
    points = np.asarray(points, float)
    sizes = np.diff(offsets)
    if len(sizes) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0)
    owner = np.repeat(np.arange(len(sizes)), sizes)
    nxt = np.arange(len(conn)) + 1
    nxt[offsets[1:] - 1] = offsets[:-1]  # the last vertex of each polygon closes onto its first
    p, q = points[conn], points[conn[nxt]]
    vector_area = 0.5 * np.add.reduceat(np.cross(p, q), offsets[:-1], axis=0)
    areas = np.linalg.norm(vector_area, axis=1)
    normals = vector_area / np.maximum(areas, 1e-300)[:, None]
    centres = np.zeros((len(sizes), 3))
    np.add.at(centres, owner, p)
    return centres / sizes[:, None], normals, areas


def face_geometry(surface):
    """(centres, normals, areas) of the map's faces; areas from the 'area' array when the map has it."""
    offsets, conn = polygons(surface)
    centres, normals, areas = polygon_geometry(surface.points, offsets, conn)
    if "area" in surface.cell_data:
        areas = np.asarray(surface.cell_data["area"], float)
    return centres, normals, areas


def available_fields(dep) -> list[str]:
    """Fields a picture can show: the stored cell arrays plus those derivable from them."""
    names = set(dep.cell_data.keys())
    if "stuck_mass" in names:
        names.add("stuck_mass_per_area")
    if "impacts" in names:
        names.add("impacts_per_area")
    return sorted(names - {"patch"})


def field_values(dep, name: str) -> np.ndarray:
    """Per-face values of ``name``, derived from the stored arrays where an old map lacks it."""
    if name in dep.cell_data and name != "patch":
        return np.asarray(dep.cell_data[name], float)
    if name in ("stuck_mass_per_area", "impacts_per_area") and name in available_fields(dep):
        per_face = "stuck_mass" if name == "stuck_mass_per_area" else "impacts"
        area = face_geometry(dep)[2]
        return np.asarray(dep.cell_data[per_face], float) / np.maximum(area, 1e-300)
    raise InputError(f"field must be one of {', '.join(available_fields(dep))}; got {name!r}")


def pretty_unit(unit: str) -> str:
    """'kg/(m^2 s)' -> 'kg/(m² s)', 'deg' -> '°': units as printed in a paper."""
    return unit.replace("^-1", "⁻¹").replace("^2", "²").replace("^3", "³").replace("deg", "°")


def field_label(name: str) -> str:
    """Axis or colour-bar label: the quantity in words and its unit, e.g. 'stuck mass per area [kg/m²]'."""
    unit = (MAP_FIELDS.get(name) or DERIVED_FIELDS.get(name) or ("", ""))[0]
    words = name.replace("_", " ")
    return f"{words} [{pretty_unit(unit)}]" if unit else words


def patch_names(dep) -> list[str]:
    """Patch names by index; 'patch N' where an old map has no names."""
    index = np.asarray(dep.cell_data["patch"], np.int64) if "patch" in dep.cell_data else np.zeros(0, np.int64)
    if "patch_names" in dep.field_data:
        names = [str(s) for s in np.asarray(dep.field_data["patch_names"]).ravel()]
    else:
        names = []
    top = int(index.max()) + 1 if len(index) else 0
    return names + [f"patch {i}" for i in range(len(names), top)]


def field_datum(dep, name: str):
    """One field-data value (the first element), or None when the map does not have it."""
    if name not in dep.field_data:
        return None
    value = np.asarray(dep.field_data[name]).ravel()
    return value if name == "flow_direction" else (value[0].item() if len(value) else None)


def flow_direction(dep, boundary=None) -> np.ndarray | None:
    """Unit vector of the mean inlet flow: the map's field data, else inlet -> outlet of the boundary, else None."""
    value = field_datum(dep, "flow_direction")
    if value is not None and len(value) == 3 and np.linalg.norm(value) > 0:
        return np.asarray(value, float) / np.linalg.norm(value)
    if boundary is not None and "patch_type" in boundary.cell_data:
        kind = np.asarray(boundary.cell_data["patch_type"])
        if (kind == INLET).any() and (kind == OUTLET).any():
            centres, _, areas = face_geometry(boundary)
            inlet = np.average(centres[kind == INLET], axis=0, weights=areas[kind == INLET])
            outlet = np.average(centres[kind == OUTLET], axis=0, weights=areas[kind == OUTLET])
            if np.linalg.norm(outlet - inlet) > 0:
                return (outlet - inlet) / np.linalg.norm(outlet - inlet)
    return None


def thin_axis(dep) -> int:
    """0/1/2 when the flow mesh is one cell thick along that axis (a 2-D case), else -1.

    Old maps have no 'thin_axis' field data: then a wall whose vertices sit on just two planes of one axis,
    with every face normal perpendicular to it, is taken as the ribbon of a 2-D mesh.
    """
    value = field_datum(dep, "thin_axis")
    if value is not None:
        return int(value)
    points = np.asarray(dep.points, float)
    if len(points) == 0:
        return -1
    size = float(np.ptp(points, axis=0).max())
    _, normals, _ = face_geometry(dep)
    for axis in range(3):
        levels = np.unique(np.round(points[:, axis] / max(size, 1e-300), 9))
        if len(levels) == 2 and np.all(np.abs(normals[:, axis]) < 1e-6):
            return axis
    return -1


def particle_counts(dep) -> tuple[int | None, int]:
    """(injected, stuck): injected from the field data (None when absent), stuck from it or the 'stuck' array."""
    injected = field_datum(dep, "injected")
    stuck = field_datum(dep, "stuck_total")
    if stuck is None:
        stuck = int(np.asarray(dep.cell_data["stuck"]).sum()) if "stuck" in dep.cell_data else 0
    return (None if injected is None else int(injected)), int(stuck)


def length_unit(size: float) -> tuple[str, float]:
    """A unit in which a part of ``size`` metres reads as 1..1000: ('m', 1), ('mm', 1e-3) or ('µm', 1e-6)."""
    if size >= 1.0:
        return "m", 1.0
    if size >= 1e-3:
        return "mm", 1e-3
    return "µm", 1e-6


def section_segments(dep, axis: int) -> tuple[np.ndarray, np.ndarray]:
    """Each wall face of a 2-D ribbon as its edge on the lower plane of the thin ``axis``: (start, end), (F, 3).

    The face's vertices are dropped onto the lower plane and the two farthest apart kept: for the quads of
    a one-cell-thick mesh these are the face's two lower vertices; a ribbon split into triangles gives the
    same segment for both halves of a quad.
    """
    offsets, conn = polygons(dep)
    points = np.asarray(dep.points, float).copy()
    points[:, axis] = points[:, axis].min()
    sizes = np.diff(offsets)
    start, end = np.zeros((len(sizes), 3)), np.zeros((len(sizes), 3))
    for k in np.unique(sizes):  # faces grouped by vertex count, so each group is one array
        rows = np.flatnonzero(sizes == k)
        verts = points[conn[offsets[rows][:, None] + np.arange(k)]]  # (m, k, 3)
        dist = np.linalg.norm(verts[:, :, None, :] - verts[:, None, :, :], axis=-1).reshape(len(rows), -1)
        i, j = np.divmod(np.argmax(dist, axis=1), k)
        start[rows], end[rows] = verts[np.arange(len(rows)), i], verts[np.arange(len(rows)), j]
    return start, end
