"""Deposition maps on the wall surface (VTK PolyData, built as :class:`coupling.surface.SurfaceMesh`): one
polygon per wall face, with the cell arrays of :data:`MAP_FIELDS` (units and meanings; docs/scenes.md has the
same table). The pictures are drawn by :mod:`coupling.pictures`.

The flux treats the injected cloud as a sample of a steady stream of mass flow rate m_dot:
flux_f = m_dot * (stuck mass on f / injected mass) / area_f.
"""

from __future__ import annotations

import numpy as np

from .surface import SurfaceMesh

# Every cell array of deposition.vtp: (unit, meaning). Pictures and docs take their labels from here.
MAP_FIELDS = {
    "area": ("m^2", "area of the wall face"),
    "impacts": ("", "wall impacts on the face (simulated cloud)"),
    "stuck": ("", "particles stuck on the face (simulated cloud)"),
    "stuck_mass": ("kg", "mass stuck on the face (simulated cloud)"),
    "stuck_mass_per_area": ("kg/m^2", "stuck mass / face area (simulated cloud)"),
    "deposition_flux": ("kg/(m^2 s)", "deposited mass per area and time, for the scene's mass_flow_rate"),
    "impact_rate_per_area": ("1/(m^2 s)", "impacts per area and time, for the scene's mass_flow_rate"),
    "mean_impact_speed": ("m/s", "mean impact speed (0 where no impact)"),
    "mean_impact_angle": ("deg", "mean impingement angle from the wall plane (0 where no impact)"),
    "sticking_efficiency": ("", "stuck / impacts (0 where no impact)"),
    "patch": ("", "patch index into the field data 'patch_names'"),
}


def wall_surface(points: np.ndarray, faces: list[np.ndarray], face_patch: np.ndarray, patch_names,
                 area: np.ndarray | None = None) -> SurfaceMesh:
    """A surface of boundary faces given as vertex-index arrays (polygons in cyclic order), with the 'patch'
    cell array (and 'area' [m^2] when given: the tracker's face areas, exact for planar faces)."""
    if not faces:  # a scene without wall patches: an empty map (no points, no faces), still a valid file
        surf = SurfaceMesh()
        surf.cell_data["patch"] = np.zeros(0, np.int64)
        if area is not None:
            surf.cell_data["area"] = np.zeros(0)
        surf.field_data["patch_names"] = np.array(list(patch_names), dtype=str)
        return surf
    cells = np.concatenate([np.concatenate([[len(f)], f]) for f in faces]).astype(np.int64)
    surf = SurfaceMesh(np.asarray(points, float), faces=cells)
    surf.cell_data["patch"] = np.asarray(face_patch, np.int64)
    if area is not None:
        surf.cell_data["area"] = np.asarray(area, float)
    surf.field_data["patch_names"] = np.array(list(patch_names), dtype=str)
    return surf


def face_surface(points: np.ndarray, face_verts: np.ndarray, face_vert_start: np.ndarray, faces: np.ndarray,
                 face_patch: np.ndarray, patch_names, area: np.ndarray | None = None) -> SurfaceMesh:
    """:func:`wall_surface` of the mesh faces ``faces``, given in CSR form (face f's vertices are
    ``face_verts[face_vert_start[f]:face_vert_start[f + 1]]``), built with array operations: the same PolyData
    (points: the used vertices in increasing id order) without a Python loop over the faces."""
    faces = np.asarray(faces, np.int64)
    if faces.size == 0:
        return wall_surface(points[:0], [], face_patch, patch_names, area)
    start = np.asarray(face_vert_start, np.int64)[faces]
    count = np.asarray(face_vert_start, np.int64)[faces + 1] - start
    # per output entry: the face's vertex count, then its vertex ids
    row = np.cumsum(count + 1) - (count + 1)  # where each face's entry starts in the cells array
    verts = np.repeat(start - row - 1, count + 1) + np.arange(int((count + 1).sum()))
    head = np.zeros(len(verts), bool)
    head[row] = True
    vid = np.asarray(face_verts, np.int64)[verts[~head]]
    used, inverse = np.unique(vid, return_inverse=True)
    surf = SurfaceMesh.from_polygons(np.asarray(points, float)[used], inverse, np.cumsum(count))
    surf.cell_data["patch"] = np.asarray(face_patch, np.int64)
    if area is not None:
        surf.cell_data["area"] = np.asarray(area, float)
    surf.field_data["patch_names"] = np.array(list(patch_names), dtype=str)
    return surf


def deposition_map(surface: SurfaceMesh, face_index: np.ndarray, impact_face, impact_speed, impact_angle,
                   stuck_face, stuck_mass, injected_mass: float, mass_flow_rate: float | None) -> SurfaceMesh:
    """Add the deposition cell data (:data:`MAP_FIELDS`) to a copy of ``surface``, which carries 'area'.

    ``face_index`` maps a tracker boundary-face id to the row of ``surface`` (-1 if not on the map);
    impacts and stuck particles on faces that are not on the map are ignored (and counted by the caller).
    The cloud is a sample of a steady stream of ``mass_flow_rate`` [kg/s]: it stands for
    injected_mass / mass_flow_rate seconds of that stream, which turns counts into rates.
    """
    n = surface.n_cells
    rows = face_index[np.asarray(impact_face, np.int64)] if len(impact_face) else np.zeros(0, np.int64)
    ok = rows >= 0
    impacts = np.bincount(rows[ok], minlength=n).astype(np.int64)
    speed_sum = np.bincount(rows[ok], weights=np.asarray(impact_speed)[ok], minlength=n)
    angle_sum = np.bincount(rows[ok], weights=np.asarray(impact_angle)[ok], minlength=n)
    srows = face_index[np.asarray(stuck_face, np.int64)] if len(stuck_face) else np.zeros(0, np.int64)
    sok = srows >= 0
    stuck = np.bincount(srows[sok], minlength=n).astype(np.int64)
    mass = np.bincount(srows[sok], weights=np.asarray(stuck_mass)[sok], minlength=n)
    return deposition_from_sums(surface, impacts, speed_sum, angle_sum, stuck, mass, injected_mass, mass_flow_rate)


def deposition_from_sums(surface: SurfaceMesh, impacts, speed_sum, angle_sum, stuck, mass, injected_mass: float,
                         mass_flow_rate: float | None) -> SurfaceMesh:
    """The map from per-row tallies (a streaming run accumulates them chunk by chunk): impacts, the sums of
    their speeds and angles, stuck particles and stuck mass per row of ``surface``."""
    out = surface.copy()
    n = out.n_cells
    area = np.asarray(out.cell_data["area"], float)
    if n and not np.all(area > 0):
        bad = np.flatnonzero(~(area > 0))
        raise ValueError(f"{bad.size} wall faces have no area (first: row {bad[0]}); the map would divide by 0")
    hit = impacts > 0
    out.cell_data["impacts"] = impacts
    out.cell_data["stuck"] = stuck
    out.cell_data["stuck_mass"] = mass
    out.cell_data["stuck_mass_per_area"] = mass / area
    out.cell_data["mean_impact_speed"] = np.where(hit, speed_sum / np.maximum(impacts, 1), 0.0)
    out.cell_data["mean_impact_angle"] = np.where(hit, angle_sum / np.maximum(impacts, 1), 0.0)
    out.cell_data["sticking_efficiency"] = np.where(hit, stuck / np.maximum(impacts, 1), 0.0)
    if mass_flow_rate is not None and injected_mass > 0:
        per_second = mass_flow_rate / injected_mass  # simulated clouds per second of the real stream
        out.cell_data["deposition_flux"] = mass * per_second / area
        out.cell_data["impact_rate_per_area"] = impacts * per_second / area
    return out
