"""FlowField: a frozen CFD solution on its tet decomposition, with named boundary patches."""

from __future__ import annotations

import contextlib
import io
import logging
import os
import re
import time as _time
import warnings

import numpy as np

from bouncestick.jit import njit, prange

from . import cache as _cache
from .errors import FlowFieldError, PatchError
from .foam_dict import moving_parts, read_without_comments
from .gas import Sutherland, case_of_export
from .locate import Grid, bary, locate_many, tet_frames, tet_records
from .mesh import (
    PreparedVolume,
    VolumeMesh,
    cell_to_point,
    decompose,
    extend_to_tet_points,
    pack_tetmesh,
    read_volume,
    unpack_tetmesh,
)
from .series import SUFFIX as SERIES_SUFFIX
from .series import legacy_patch_files, series_entry

PATCH_KINDS = ("wall", "inlet", "outlet", "symmetry", "periodic")
UNCOVERED = "unnamed"  # the patch of the boundary faces that no patch of the file or patch files covers
OPENFOAM_TYPES = {"wall": "wall", "symmetryPlane": "symmetry", "symmetry": "symmetry", "empty": "symmetry",
                  "wedge": "periodic", "patch": None, "cyclic": "periodic", "cyclicAMI": "periodic",
                  "cyclicPeriodicAMI": "periodic"}


@njit(cache=True, error_model="numpy", parallel=True, split=("tet", "X", "out"))
def _interp(F, tets, values, tet, X, out):
    for p in prange(X.shape[0]):
        lam = np.empty(4)
        t = tet[p]
        if t < 0:
            out[p] = np.nan
            continue
        bary(F, t, X[p, 0], X[p, 1], X[p, 2], lam)
        for c in range(values.shape[1]):
            out[p, c] = (lam[0] * values[tets[t, 0], c] + lam[1] * values[tets[t, 1], c]
                         + lam[2] * values[tets[t, 2], c] + lam[3] * values[tets[t, 3], c])


def thin_axis(points, rtol=1e-6):
    """The axis (0, 1, 2) along which a mesh is one cell thick (its points lie on exactly two planes normal to
    it, as in OpenFOAM's 2-D cases), else -1. Only axis-aligned thin directions are detected.

    >>> import numpy as np
    >>> p = np.array([[x, y, z] for x in (0, 1, 2) for y in (0, 1) for z in (0.0, 0.01)])
    >>> thin_axis(p), thin_axis(np.random.default_rng(0).random((50, 3)))
    (2, -1)
    """
    points = np.asarray(points, float)
    if len(points) == 0:
        return -1
    ext = np.ptp(points, axis=0)
    tol = rtol * max(float(ext.max()), 1e-300)
    for ax in np.argsort(ext):
        z = np.sort(points[:, ax])
        levels = 1 + int(np.count_nonzero(np.diff(z) > tol))
        if levels == 2 and ext[ax] < 0.5 * np.sort(ext)[1]:
            return int(ax)
    return -1


def _list_arrays(vm):
    return f"point data {sorted(vm.point_data)}, cell data {sorted(vm.cell_data)}"


_PAD = np.iinfo(np.int64).max


def _face_keys(start, verts, width=None):
    """(n, width) sorted vertex ids of the faces of a CSR (start, verts), padded at the end with _PAD."""
    n = len(start) - 1
    lens = np.diff(start)
    width = int(lens.max(initial=0)) if width is None else width
    keys = np.full((n, max(width, 1)), _PAD, dtype=np.int64)
    rows = np.repeat(np.arange(n), lens)
    keys[rows, np.arange(len(verts)) - start[rows]] = verts
    keys.sort(axis=1)
    return keys


_MIX = np.array([0x9E3779B97F4A7C15, 0xC2B2AE3D27D4EB4F, 0x165667B19E3779F9, 0xD6E8FEB86659FD93,
                 0xFF51AFD7ED558CCD, 0xC4CEB9FE1A85EC53, 0x27D4EB2F165667C5, 0x94D049BB133111EB], dtype=np.uint64)


def _row_hash(rows):
    """A 64-bit hash of each row of an integer (or uint64 bit pattern) array."""
    h = np.zeros(len(rows), dtype=np.uint64)
    with np.errstate(over="ignore"):
        for j in range(rows.shape[1]):
            h ^= rows[:, j].view(np.uint64) * _MIX[j % len(_MIX)] + np.uint64(j + 1)
            h = ((h << np.uint64(29)) | (h >> np.uint64(35))) * _MIX[(j + 3) % len(_MIX)]
    return h


class _RowIndex:
    """Rows of a 2-D array found by value: sorted 64-bit hashes, every hit checked against the row itself."""

    def __init__(self, rows):
        self.rows = np.ascontiguousarray(rows)
        h = _row_hash(self.rows)
        self.order = np.argsort(h, kind="stable")  # equal rows: the first one first
        self.sorted = h[self.order]

    def find(self, q):
        """Index of the first row equal to each row of q (same width), else -1."""
        q = np.ascontiguousarray(q)
        if len(q) == 0 or len(self.rows) == 0:
            return np.full(len(q), -1, dtype=np.int64)
        hq = _row_hash(q)
        pos = np.minimum(np.searchsorted(self.sorted, hq), len(self.sorted) - 1)
        cand = self.order[pos]
        ok = (self.sorted[pos] == hq) & np.all(self.rows[cand] == q, axis=1)
        return np.where(ok, cand, -1)


def _match_rows(index, keys):
    """For each row of keys (sorted vertex ids, _PAD-padded) the face of ``index`` with the same vertices, or -1."""
    w = index.rows.shape[1]
    if keys.shape[1] > w:  # faces with more vertices than any of the mesh's: none can match
        wide = np.any(keys[:, w:] != _PAD, axis=1)
        keys = keys[:, :w]
    else:
        wide = np.zeros(len(keys), dtype=bool)
        keys = np.pad(keys, ((0, 0), (0, w - keys.shape[1])), constant_values=_PAD)
    out = index.find(keys)
    out[wide] = -1
    return out


def _coordinate_rows(points):
    """Coordinates as uint64 bit patterns (-0.0 written as 0.0), for exact matching."""
    return (np.ascontiguousarray(points, dtype=np.float64) + 0.0).view(np.uint64).reshape(-1, 3)


class _PointMapper:
    """Surface points to the mesh's boundary points they coincide with: the boundary point with the same
    coordinates, else (a float32 copy, another exporter's rounding) the nearest one within 1e-3 of the shortest
    boundary edge at that point."""

    def __init__(self, tm):
        self.tm = tm
        self.ids = np.unique(tm.face_verts)
        self.exact = _RowIndex(_coordinate_rows(tm.points[self.ids]))
        self.tree = None

    def __call__(self, points):
        points = np.asarray(points, dtype=np.float64)
        j = self.exact.find(_coordinate_rows(points))
        out = np.where(j >= 0, self.ids[np.maximum(j, 0)], -1)
        miss = np.flatnonzero(j < 0)
        if miss.size:
            if self.tree is None:
                from scipy.spatial import cKDTree

                tm = self.tm
                fvs, fv = tm.face_vert_start, tm.face_verts
                nxt = np.arange(len(fv)) + 1
                nxt[fvs[1:] - 1] = fvs[:-1]
                edge = np.linalg.norm(tm.points[fv] - tm.points[fv[nxt]], axis=1)
                shortest = np.full(len(tm.points), np.inf)
                np.minimum.at(shortest, fv, edge)
                self.tol = 1e-3 * shortest[self.ids]
                self.tree = cKDTree(tm.points[self.ids])
            dist, k = self.tree.query(points[miss], k=1)
            first = self.exact.find(self.exact.rows[k])  # of two points at one place, the first (as above)
            out[miss] = np.where(dist <= self.tol[k], self.ids[first], -1)
        return out


def _match_surface(surf, mapper, keys, normals=False):
    """Boundary face of the mesh for each polygon of the surface (-1: none), how many matched, and with
    ``normals`` each polygon's area vector by its vertex order (Newell; else None)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    polys = surf.GetPolys()
    if polys is None or polys.GetNumberOfCells() == 0:
        return np.zeros(0, dtype=np.int64), 0, np.zeros((0, 3))
    start = vtk_to_numpy(polys.GetOffsetsArray()).astype(np.int64)
    conn = vtk_to_numpy(polys.GetConnectivityArray()).astype(np.int64)
    ids = mapper(surf.points)[conn]
    sk = _face_keys(start, ids)
    ok = ~np.any(sk < 0, axis=1)
    faces = np.full(len(sk), -1, dtype=np.int64)
    faces[ok] = _match_rows(keys, sk[ok])
    area = None
    if normals:
        p = np.asarray(surf.points, dtype=np.float64)[conn]
        nxt = np.arange(len(conn)) + 1
        nxt[start[1:] - 1] = start[:-1]
        area = np.add.reduceat(0.5 * np.cross(p, p[nxt]), start[:-1], axis=0)
    return faces, int(np.count_nonzero(faces >= 0)), area


def _twin_faces(tm, mapper):
    """Each boundary face's twin: the other face on the same points, side by side (a baffle split into two
    patches, OpenFOAM's ``mergeOrSplitBaffles -split``, duplicates its points), else -1; and the faces' keys by
    the first point at each place (the ids the mapper gives a surface's points), for matching.  (None, None)
    where no two boundary points coincide (then no face has a twin and the keys are the faces' own).

    The twins' vertex ids differ, so matching a patch by the points it coincides with finds one of the two for
    both patches: annularThermalMixer's rotorBlades_slave got none of its 540 faces, statorBlades 4 007 of the
    two sides' 4 256, and 574 faces no patch.  The faces beside a baffle on its second side share its second
    copy of the points, so by their own ids they matched no patch face either: 34 faces of the same mesh,
    warped corner quads of the outer wall and the shaft that the geometric fallback missed too.  ``mapper`` (a
    _PointMapper of tm) holds the boundary points and their coordinate index already."""
    ids, exact = mapper.ids, mapper.exact
    first = exact.find(exact.rows)
    if np.all(first == np.arange(len(ids))):
        return None, None
    canon = np.arange(len(tm.points))
    canon[ids] = ids[first]
    ck = _face_keys(tm.face_vert_start, canon[tm.face_verts])
    f0 = _RowIndex(ck).find(ck)
    twin = np.full(len(ck), -1, dtype=np.int64)
    dup = np.flatnonzero(f0 != np.arange(len(ck)))
    twin[dup] = f0[dup]
    twin[f0[dup]] = dup
    return twin, ck


def _side_of_twins(faces, area, twin, face_normal, best):
    """The matched faces that have a twin, moved to the twin on the patch's side: a patch's polygons face out of
    the fluid (OpenFOAM's order), the mesh's face normals into it; and to the other twin where that one is
    already another patch's (a surface of any vertex order: each side still gets one)."""
    m = np.flatnonzero(faces >= 0)
    f = faces[m]
    g = twin[f]
    has = g >= 0
    wrong = has & (np.einsum("ij,ij->i", area[m], face_normal[f]) > 0.0)
    f, g = np.where(wrong, g, f), np.where(wrong, f, g)
    taken = has & (best[f] == 0.0) & (best[np.where(has, g, f)] > 0.0)
    faces[m] = np.where(taken, g, f)
    return faces


class FlowField:
    """A frozen flow field.  Build it with :meth:`from_file`, :meth:`from_openfoam`, :meth:`from_meshio`
    or :meth:`from_pyvista`.

    velocity: array name (point or cell data).  density, viscosity: constants [kg/m3], [Pa s] or array
    names; viscosity also a ``tracking.gas.Sutherland`` law on the flow's temperature array.
    cell_data_to_points: None (default) uses point data at the mesh vertices when the file has them (else
    inverse-distance interpolation of the cell data) and the cell values at the cell centres (OpenFOAM's
    cellPoint interpolation); True always interpolates the cell data to the vertices;
    False uses the cell data as given (piecewise constant per cell).
    """

    def __init__(self, volume: VolumeMesh, velocity="U", density=1.2, viscosity=1.8e-5,
                 cell_data_to_points=None, patch_surfaces=None, patch_file_types=None):
        self.volume = volume
        self.source = volume.source
        self.mesh = tm = decompose(volume)
        self._mesh_notes = list(tm.notes)
        self._set_fields(velocity, density, viscosity, cell_data_to_points)
        self.tet_L = np.ascontiguousarray(np.cbrt(tm.cell_volume)[tm.tet_cell])
        # the frames inside the push's per-tet records (locate.tet_records): location and interpolation read
        # columns 0..11, a tracker pushes with the whole rows (its neighbours and vertex ids too)
        self.F = tet_records(tet_frames(tm.points, tm.tets), tm.nbr, tm.tets)
        self.lo = tm.points.min(axis=0)
        self.hi = tm.points.max(axis=0)
        self.grid = Grid.build(self.tet_lo, self.tet_hi, self.lo, self.hi, len(tm.tets))
        pa, pb, pc = (tm.points[tm.btri[:, i]] for i in range(3))
        n = np.cross(pb - pa, pc - pa)
        self.btri_normal = np.ascontiguousarray(n / np.linalg.norm(n, axis=1)[:, None])
        self._assign_patches(patch_surfaces or {}, patch_file_types or {})
        # keep the named arrays, drop the cell blocks, boundary cells and reader objects: the tet mesh has it all
        self.volume = PreparedVolume.of(volume, tm)
        self.cache_info = {"cache": "off"}
        self.cache_key = None

    def _set_fields(self, velocity, density, viscosity, cell_data_to_points):
        self.velocity_name = velocity
        self.interp_mode = 0
        self.cell_data_to_points = cell_data_to_points
        U = self._resolve(velocity, 3, "velocity")
        self.U = U
        self.props = np.zeros((0, 0))
        self.density = self.viscosity = None
        self.gas_notes = []  # how density and viscosity were obtained, where not plainly given (the run prints them)
        cols = []
        for key, val, unit in (("density", density, "kg/m3"), ("viscosity", viscosity, "Pa s")):
            if isinstance(val, Sutherland) and key == "viscosity":
                cols.append(self._sutherland(val))
                setattr(self, key, len(cols) - 1)
            elif isinstance(val, str):
                arr = self._resolve(val, 1, key)
                if np.any(arr <= 0):
                    raise FlowFieldError(f"{key} array {val!r} in {self.source} has non-positive values "
                                         f"(min {arr.min():g} {unit})")
                cols.append(arr.reshape(-1))
                setattr(self, key, len(cols) - 1)
            else:
                ok = isinstance(val, int | float | np.number) and not isinstance(val, bool)
                if not (ok and np.isfinite(val) and val > 0):
                    raise FlowFieldError(f"{key} must be a number > 0 ({unit}) or an array name, got {val!r}")
                setattr(self, key, float(val))
        if cols:
            self.props = np.ascontiguousarray(np.stack(cols, axis=1))
        if not isinstance(density, str) and "rho" in self.volume.point_data.keys() | self.volume.cell_data.keys():
            self.gas_notes.append(f"{self.source} has a density array 'rho' but [flow] density is the constant "
                                  f"{density:g} kg/m3; density = \"rho\" uses the field's")

    def _sutherland(self, law):
        """The viscosity at the tet points from the law and the flow's temperature array."""
        if law.As is None:
            raise FlowFieldError("viscosity: the Sutherland law needs As and Ts: give them, or read the flow from "
                                 "an OpenFOAM case folder (or its foamToVTK export inside it) whose "
                                 "constant/thermophysicalProperties has them")
        T = self._resolve(law.temperature, 1, "viscosity: temperature").reshape(-1)
        if np.any(T <= 0):
            raise FlowFieldError(f"viscosity: temperature array {law.temperature!r} in {self.source} has "
                                 f"non-positive values (min {T.min():g} K); the Sutherland law needs kelvin")
        mu = law.viscosity(T)
        self.gas_notes.append(f"{law.describe()}: {mu.min():.4g}..{mu.max():.4g} Pa s at {T.min():.5g}.."
                              f"{T.max():.5g} K")
        return mu

    # ------------------------------------------------------------------ the prepared arrays (tracking.cache)
    _ARRAYS = ("F", "lo", "hi", "tet_L", "btri_normal", "face_patch")

    @property
    def tet_lo(self) -> np.ndarray:
        """(nt, 3) lower corners of the tets' bounding boxes, computed when asked (not kept: 24 bytes per tet)."""
        return np.ascontiguousarray(self.mesh.points[self.mesh.tets].min(axis=1))

    @property
    def tet_hi(self) -> np.ndarray:
        """(nt, 3) upper corners of the tets' bounding boxes, computed when asked."""
        return np.ascontiguousarray(self.mesh.points[self.mesh.tets].max(axis=1))

    def _prepared(self):
        """(arrays, header): everything the preparation computed from the files, as plain arrays and JSON."""
        arrays = {}
        pack_tetmesh(self.mesh, arrays)
        for name in self._ARRAYS:
            arrays["ff_" + name] = getattr(self, name)
        g = self.grid
        for name in ("origin", "inv_h", "dims", "start", "items"):
            arrays["grid_" + name] = getattr(g, name)
        vol = self.volume
        for prefix, data in (("pd", vol.point_data), ("cd", vol.cell_data)):
            for i, arr in enumerate(data.values()):
                arrays[f"{prefix}{i}"] = np.asarray(arr)
        for name, arr in vol.poly.items():
            arrays["poly_" + name] = arr
        header = {"point_data": list(vol.point_data), "cell_data": list(vol.cell_data), "n_cells": vol.n_cells,
                  "patch_names": list(self.patch_names), "patch_file_types": self.patch_file_types,
                  "thin_axis": self.thin_axis, "uncovered": self._uncovered_info, "mesh_notes": self._mesh_notes}
        return arrays, header

    @classmethod
    def _from_prepared(cls, arrays, header, source, velocity="U", density=1.2, viscosity=1.8e-5,
                       cell_data_to_points=None):
        self = cls.__new__(cls)
        self.source = source
        self.mesh = tm = unpack_tetmesh(arrays)
        for name in cls._ARRAYS:
            setattr(self, name, arrays["ff_" + name])
        self.grid = Grid(*(arrays["grid_" + name] for name in ("origin", "inv_h", "dims", "start", "items")))
        pdata = {name: arrays[f"pd{i}"] for i, name in enumerate(header["point_data"])}
        cdata = {name: arrays[f"cd{i}"] for i, name in enumerate(header["cell_data"])}
        poly = {name: arrays["poly_" + name] for name in ("cell", "face_start", "vert_start", "verts")}
        self.volume = PreparedVolume(tm.points[: tm.n_orig_points], pdata, cdata, header["n_cells"], source, poly)
        self.patch_names = tuple(header["patch_names"])
        self.patch_file_types = dict(header["patch_file_types"])
        self.thin_axis = int(header["thin_axis"])
        self._mesh_notes = list(header.get("mesh_notes", []))
        self._describe_uncovered(header["uncovered"])
        self._set_fields(velocity, density, viscosity, cell_data_to_points)
        self.cache_info = {"cache": "hit"}
        self.cache_key = None
        return self

    # ------------------------------------------------------------------ arrays
    def _resolve(self, name, ncomp, what):
        vm, tm = self.volume, self.mesh
        pd = vm.point_data.get(name)
        cd = vm.cell_data.get(name)
        if pd is None and cd is None:
            raise FlowFieldError(f"{what} array {name!r} not found in {self.source}; it has {_list_arrays(vm)}")

        def shaped(arr, where, n):
            arr = np.asarray(arr, dtype=np.float64)
            if ncomp == 3:
                if arr.ndim != 2 or arr.shape[1] not in (2, 3):
                    raise FlowFieldError(f"{what} array {name!r} ({where}) has shape {arr.shape}, expected ({n}, 3)")
                if arr.shape[1] == 2:
                    arr = np.column_stack([arr, np.zeros(len(arr))])
            else:
                arr = arr.reshape(len(arr), -1)
                if arr.shape[1] != 1:
                    raise FlowFieldError(f"{what} array {name!r} ({where}) has {arr.shape[1]} components, expected 1")
            if len(arr) != n:
                raise FlowFieldError(f"{what} array {name!r} ({where}) has {len(arr)} values for {n} {where}s")
            bad = ~np.all(np.isfinite(arr), axis=1)
            if bad.any():
                i = np.nonzero(bad)[0]
                locs = vm.points[i[:3]] if where == "point" else tm.cell_centre[i[:3]]
                raise FlowFieldError(f"{what} array {name!r} has {len(i)} non-finite (NaN/inf) {where} values, "
                                     f"first at {where} {i[:3].tolist()} at {np.round(locs, 6).tolist()}")
            return arr

        if pd is not None:
            pd = shaped(pd, "point", len(vm.points))
        if cd is not None:
            cd = shaped(cd, "cell", vm.n_cells)
        mode = self.cell_data_to_points
        if mode is False:
            if cd is None:
                raise FlowFieldError(f"cell_data_to_points=False needs {what} {name!r} as cell data; "
                                     f"it is point data only")
            self.interp_mode = 1
            return np.ascontiguousarray(cd)
        if mode is True:
            if cd is None:
                raise FlowFieldError(f"cell_data_to_points=True needs {what} {name!r} as cell data")
            return extend_to_tet_points(tm, cell_to_point(tm, cd), cd)
        vertex = pd if pd is not None else cell_to_point(tm, cd)
        return extend_to_tet_points(tm, vertex, cd)

    def array(self, name, ncomp=1):
        """Any other array (temperature, k, epsilon, omega, ...), read on request at the tet points."""
        return self._resolve(name, ncomp, name)

    # ------------------------------------------------------------------ patches
    def _assign_patches(self, surfaces, file_types):
        tm = self.mesh
        nf = tm.n_faces
        face_patch = np.full(nf, -1, dtype=np.int64)
        names = []
        keys = None  # the boundary faces by their sorted vertex ids (_RowIndex), built on first use
        # (1) boundary cells stored in the file (Gmsh physical groups / a cell-data array): vertex sets
        for cells, tags in self.volume.surfaces:
            tags = np.asarray(tags, dtype=np.int64)
            if np.all(tags < 0):
                continue
            if keys is None:
                keys = _RowIndex(_face_keys(tm.face_vert_start, tm.face_verts))
            start = np.zeros(len(cells) + 1, dtype=np.int64)
            np.cumsum([len(c) for c in cells], out=start[1:])
            flat = np.fromiter((v for c in cells for v in c), dtype=np.int64, count=int(start[-1]))
            match = _match_rows(keys, _face_keys(start, flat))
            sel = np.flatnonzero((tags >= 0) & (match >= 0))
            for tag in tags[sel][np.sort(np.unique(tags[sel], return_index=True)[1])]:  # first-seen order
                name = self.volume.tag_names.get(int(tag), f"patch_{int(tag)}")
                if name not in names:
                    names.append(name)
            index = np.array([names.index(self.volume.tag_names.get(int(t), f"patch_{int(t)}")) for t in tags[sel]],
                             dtype=np.int64)
            f = match[sel]
            _, last = np.unique(f[::-1], return_index=True)  # a face named twice keeps its last cell's tag
            last = len(f) - 1 - last
            face_patch[f[last]] = index[last]
        # (2) patch surfaces (OpenFOAM patches, separate surface files): the surface face with the same vertices
        # (where the surface's points are the volume's), else the nearest surface within tolerance
        if surfaces:
            diag = float(np.linalg.norm(self.hi - self.lo))
            tol = 1e-4 * np.sqrt(tm.face_area) + 1e-9 * diag
            best = np.full(nf, np.inf)
            mapper = twin = None
            for name, surf in surfaces.items():
                if name not in names:
                    names.append(name)
                if surf.n_cells == 0:
                    continue
                if keys is None:
                    keys = _RowIndex(_face_keys(tm.face_vert_start, tm.face_verts))
                if mapper is None:
                    mapper = _PointMapper(tm)
                    twin, canonical_keys = _twin_faces(tm, mapper)
                    if canonical_keys is not None:  # a surface's points map to the first point at each place
                        keys = _RowIndex(canonical_keys)
                faces, n_matched, area = _match_surface(surf, mapper, keys, normals=twin is not None)
                if twin is not None:
                    faces = _side_of_twins(faces, area, twin, tm.face_normal, best)
                hit = faces[(faces >= 0)]
                hit = hit[0.0 < best[hit]]
                best[hit] = 0.0
                face_patch[hit] = names.index(name)
                if n_matched == surf.n_cells:
                    continue  # every face of the surface is a face of the mesh: nothing else lies on it
                cand = np.flatnonzero(best > 0.0)
                if cand.size == 0:
                    continue
                cell, closest = surf.find_closest_cell(tm.face_centre[cand], return_closest_point=True)
                dist = np.linalg.norm(closest - tm.face_centre[cand], axis=1)
                ok = (dist <= tol[cand]) & (dist < best[cand])
                if twin is not None:  # of two twins at the surface, only the one on its side (_side_of_twins)
                    ok &= ~((twin[cand] >= 0) & (np.einsum("ij,ij->i", area[cell], tm.face_normal[cand]) > 0.0))
                best[cand[ok]] = dist[ok]
                face_patch[cand[ok]] = names.index(name)
        self.thin_axis = thin_axis(tm.points[: tm.n_orig_points])
        uncovered = face_patch < 0
        n_unc = int(uncovered.sum())
        names = [n for n in names if n != UNCOVERED] + ([UNCOVERED] if n_unc else [])
        if n_unc:
            face_patch[uncovered] = len(names) - 1
        self.patch_names = tuple(names)
        self.face_patch = face_patch
        self.patch_file_types = {n: file_types.get(n) for n in names}
        info = {"n": n_unc}
        if n_unc:
            self.patch_file_types[UNCOVERED] = None
            ax = self.thin_axis
            if ax >= 0 and np.all(np.abs(tm.face_normal[uncovered, ax]) > 1.0 - 1e-6):
                # a 2-D case exported without its 'empty' front and back patch (foamToVTK leaves it out)
                self.patch_file_types[UNCOVERED] = "symmetry"
                info["axis"] = ax
            else:
                fs = np.flatnonzero(uncovered)
                cnt = tm.face_vert_start[fs + 1] - tm.face_vert_start[fs]
                verts = tm.face_verts[np.repeat(tm.face_vert_start[fs], cnt) + np.arange(cnt.sum())
                                      - np.repeat(np.cumsum(cnt) - cnt, cnt)]
                info["lo"] = tm.points[verts].min(axis=0).tolist()
                info["hi"] = tm.points[verts].max(axis=0).tolist()
        self._describe_uncovered(info)

    def _describe_uncovered(self, info):
        """flow.notes and flow.uncovered for the boundary faces that no patch covers (info from _assign_patches)."""
        self._uncovered_info = info
        self.notes = list(getattr(self, "_mesh_notes", []))  # one-line remarks on how the field was read (the run
        # driver prints them)
        self.uncovered = ""  # where the boundary faces that no patch covers are, if they need a type
        n_unc = info["n"]
        if not n_unc:
            return
        if "axis" in info:
            self.notes.append(f"{self.source}: {n_unc} boundary faces in no patch are the front and back "
                              f"planes of a one-cell-thick 2-D mesh (normal to {'xyz'[info['axis']]}); treated as "
                              f"symmetry (patch {UNCOVERED!r})")
        else:
            lo, hi = info["lo"], info["hi"]
            box = ", ".join(f"{'xyz'[k]} {lo[k]:.4g}..{hi[k]:.4g}" for k in range(3))
            self.uncovered = f"{n_unc} boundary faces of {self.source} are in no patch ({box} m)"

    def patch_index(self, name):
        if name not in self.patch_names:
            raise PatchError(f"patch {name!r} does not exist; patches are {list(self.patch_names)}")
        return self.patch_names.index(name)

    def resolve_patch_types(self, patch_types=None):
        """Type of every patch: the user's choice, else the file's (OpenFOAM wall -> wall; symmetryPlane,
        symmetry, empty -> symmetry; cyclic, cyclicAMI, wedge -> periodic, paired by tracking/periodic.py). A
        patch with neither is a PatchError naming it, never a silent wall: an OpenFOAM inlet or outlet has type
        'patch', which says neither (nor does a Gmsh group or a patch file). The error's ``untyped`` attribute
        maps each such patch to its OpenFOAM type (or None)."""
        patch_types = dict(patch_types or {})
        for name, kind in patch_types.items():
            self.patch_index(name)
            if kind not in PATCH_KINDS:
                raise PatchError(f"patch {name!r}: type {kind!r} is not one of {PATCH_KINDS}")
        if self.uncovered and UNCOVERED not in patch_types:
            raise PatchError(f"{self.uncovered}; give them a type: patch_types={{{UNCOVERED!r}: 'wall'}} "
                             f"(or 'symmetry', 'outlet', 'inlet')")
        out = {name: patch_types.get(name) or self.patch_file_types.get(name) for name in self.patch_names}
        untyped = [name for name, kind in out.items() if kind is None]
        if untyped:
            # the types written in an OpenFOAM case's polyMesh/boundary, to say what the file calls them
            case = getattr(self, "openfoam_case", None)
            raw = read_openfoam_boundary(case) if case else {}
            src = os.fspath(self.source)
            names = ", ".join(repr(n) + (f" (OpenFOAM type {raw[n]})" if n in raw else "") for n in untyped)
            err = PatchError(f"patch{'es' if len(untyped) > 1 else ''} {names} of {src} "
                             f"{'have' if len(untyped) > 1 else 'has'} no type; give each one in patch_types "
                             f"({', '.join(PATCH_KINDS)}), e.g. patch_types={{{untyped[0]!r}: 'inlet'}}")
            err.untyped = {n: raw.get(n) for n in untyped}
            raise err
        return out

    @property
    def face_centre(self):
        return self.mesh.face_centre

    @property
    def face_normal(self):
        """Unit normals of the boundary faces, into the fluid."""
        return self.mesh.face_normal

    @property
    def n_cells(self):
        return self.mesh.n_cells

    # ------------------------------------------------------------------ queries
    def locate(self, X):
        """Tet index of each point (-1 outside the mesh)."""
        X = np.ascontiguousarray(np.asarray(X, dtype=np.float64).reshape(-1, 3))
        g = self.grid
        return locate_many(X, self.F, g.origin, g.inv_h, g.dims, g.start, g.items, 1e-9)

    def velocity_at(self, X, tet=None):
        """Interpolated fluid velocity at points X (NaN outside the mesh); tet: their tets if known."""
        X = np.ascontiguousarray(np.asarray(X, dtype=np.float64).reshape(-1, 3))
        tet = self.locate(X) if tet is None else np.asarray(tet, dtype=np.int64)
        if self.interp_mode == 1:
            out = self.U[self.mesh.tet_cell[np.maximum(tet, 0)]].copy()
            out[tet < 0] = np.nan
            return out
        out = np.empty((len(X), 3))
        _interp(self.F, self.mesh.tets, self.U, tet, X, out)
        return out

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_meshio(cls, mesh, patch_array=None, **kw):
        return cls(VolumeMesh.from_meshio(mesh, patch_array=patch_array), **kw)

    @classmethod
    def from_pyvista(cls, grid, **kw):
        return cls(VolumeMesh.from_pyvista(grid), **kw)

    @classmethod
    def from_file(cls, path, velocity="U", density=1.2, viscosity=1.8e-5, patch_files=None, patch_array=None,
                  cell_data_to_points=None, time=None, cache=None):
        """Read a volume mesh (VTU, legacy VTK, XDMF, Gmsh, ... or an OpenFOAM case folder / .foam file, or a
        ParaView ``.series`` file: its latest time's file, or the one at ``time``).

        patch_files: {patch name: surface file} whose faces name boundary faces of the mesh.
        patch_array: name of the integer cell-data array tagging boundary cells stored in the file
        (default: 'gmsh:physical' if present).
        cache: use the on-disk cache of prepared meshes (tracking.cache; default: on unless
        $BOUNCESTICK_CACHE=0).
        """
        path = os.fspath(path)
        if not os.path.exists(path):
            raise FlowFieldError(f"flow field file not found: {path!r}")
        if os.path.isdir(path) or path.endswith(".foam"):
            return cls.from_openfoam(path, velocity=velocity, density=density, viscosity=viscosity,
                                     cell_data_to_points=cell_data_to_points, time=time, patch_files=patch_files,
                                     cache=cache)
        if path.endswith(SERIES_SUFFIX):  # foamToVTK's VTK/<case>.vtm.series: one file per written time
            target, t, n = series_entry(path, time)
            flow = cls.from_file(target, velocity=velocity, density=density, viscosity=viscosity,
                                 patch_files=patch_files, patch_array=patch_array,
                                 cell_data_to_points=cell_data_to_points, cache=cache)
            which = f"time {t:g}" + (" (the latest of " + str(n) + " times)" if time is None and n > 1 else "")
            flow.notes.append(f"{path}: {which}, read from {os.path.basename(target)}")
            return flow
        found = {} if patch_files else legacy_patch_files(path)  # foamToVTK -legacy: VTK/<patch>/<patch>_<T>.vtk
        patch_files = patch_files or found or None
        case_dir = case_of_export(path) if isinstance(viscosity, Sutherland) and viscosity.As is None else None
        if case_dir:
            viscosity = viscosity.for_case(case_dir)  # a foamToVTK export inside its case folder
        fields = dict(velocity=velocity, density=density, viscosity=viscosity, cell_data_to_points=cell_data_to_points)
        multiblock = path.lower().endswith((".vtm", ".vtmb"))
        options = {"reader": "multiblock" if multiblock else "volume", "patch_array": patch_array}
        key, flow = cls._cached(path, _referenced(path), patch_files, options, cache, fields)
        if flow is None:
            t0 = _time.perf_counter()
            if multiblock:
                vm, surfaces = read_multiblock(path)
                surfaces.update(_read_surfaces(patch_files))
                flow = cls(vm, patch_surfaces=surfaces, **fields)
            else:
                vm = _read_volume_file(path, patch_array)
                surfaces = _read_surfaces(patch_files)
                flow = cls(vm, patch_surfaces=surfaces, **fields)
            flow._store(key, t0, cache)
        if found:
            flow.notes.append(f"{path}: patches {', '.join(found)} from foamToVTK's legacy export beside it "
                              f"({os.path.relpath(next(iter(found.values())), os.path.dirname(path))}, ...)")
        flow._types_from_case(case_of_export(path, BOUNDARY_FILE), path)
        return flow

    def _types_from_case(self, case, path):
        """A file exported from an OpenFOAM case and lying in it (foamToVTK's VTK/ folder) carries its patches'
        names but not their types: those the case's constant/polyMesh/boundary gives are taken from there (read
        each run, not cached), and a note says so.  The case's patch types also name what the file calls the
        patches that stay untyped (inlets and outlets, 'patch')."""
        self.openfoam_case = case
        if case is None:
            return
        types = read_openfoam_boundary_types(case)
        filled = [n for n in self.patch_names if self.patch_file_types.get(n) is None and types.get(n)]
        for name in filled:
            self.patch_file_types[name] = types[name]
        if filled:
            self.notes.append(f"{path}: the types of {len(filled)} of its patches from "
                              f"{os.path.join(case, BOUNDARY_FILE)} (the OpenFOAM case this export lies in)")
        self.notes += moving_parts(case)

    @classmethod
    def _cached(cls, source, files, patch_files, options, flag, fields):
        """(key, flow): the flow from the cache if an entry for these files and options exists (key None: the
        cache is off or the files cannot be hashed; flow None: prepare it)."""
        if not _cache.enabled(flag):
            return None, None
        t0 = _time.perf_counter()
        try:
            files = list(files)
            for name, f in sorted(dict(patch_files or {}).items()):
                files.append(f"<patch {name}>:")
                files.extend(_referenced(os.fspath(f)))
        except OSError:
            return None, None
        key = _cache.make_key(files, options)
        if key is None:
            return None, None
        t_hash = _time.perf_counter() - t0
        entry = _cache.load(key)
        if entry is None:
            return key, None
        flow = cls._from_prepared(*entry, source=source, **fields)
        flow.cache_info = {"cache": "hit", "file": str(_cache.entry_path(key)), "hash_s": t_hash,
                           "load_s": _time.perf_counter() - t0 - t_hash}
        flow.cache_key = key
        return key, flow

    def _store(self, key, t0, flag):
        """Write the prepared arrays to the cache (when on); note the timings in cache_info."""
        info = {"cache": "off" if key is None else "miss", "prepare_s": _time.perf_counter() - t0}
        if key is not None:
            t1 = _time.perf_counter()
            where = _cache.store(key, *self._prepared())
            info.update(file=str(where) if where else None, store_s=_time.perf_counter() - t1)
        self.cache_info = info
        self.cache_key = key  # (None: the cache is off; the tracker keeps its near-wall flags beside the entry)
        return self

    @classmethod
    def from_openfoam(cls, case, velocity="U", density=1.2, viscosity=1.8e-5, cell_data_to_points=None,
                      time=None, patch_files=None, cache=None):
        """An OpenFOAM case folder (internal mesh + named patches; patch types from polyMesh/boundary)."""
        case = os.fspath(case)
        if not os.path.exists(case):
            raise FlowFieldError(f"OpenFOAM case not found: {case!r}")
        if os.path.isdir(case):
            foams = [f for f in os.listdir(case) if f.endswith(".foam")]
            fname = os.path.join(case, foams[0] if foams else "case.foam")
            casedir = case
        else:
            foams = []
            fname, casedir = case, os.path.dirname(case)
        if isinstance(viscosity, Sutherland):
            viscosity = viscosity.for_case(casedir or ".")
        fields = dict(velocity=velocity, density=density, viscosity=viscosity, cell_data_to_points=cell_data_to_points)
        options = {"reader": "openfoam", "time": time}
        key, flow = cls._cached(case, _cache.openfoam_files(casedir or ".", time), patch_files, options, cache,
                                fields)
        if flow is None:
            t0 = _time.perf_counter()
            if os.path.isdir(case) and not foams:
                open(fname, "a").close()
            vm, surfaces, read_notes = read_openfoam_case(fname, time, source=case)
            surfaces.update(_read_surfaces(patch_files))
            flow = cls(vm, patch_surfaces=surfaces, patch_file_types=read_openfoam_boundary_types(casedir),
                       **fields)
            flow._mesh_notes += read_notes  # (kept in the cache entry: a cached run says it too)
            flow.notes += read_notes
            flow._store(key, t0, cache)
        flow.openfoam_case = casedir or "."  # (whose polyMesh/boundary names the types of untyped patches)
        flow.notes += moving_parts(flow.openfoam_case)
        return flow


def read_openfoam_case(fname, time=None, source=None):
    """An OpenFOAM case through pyvista's reader (``fname``: its .foam file): the internal mesh with its fields at
    the latest time (or ``time``) and the patches, as (VolumeMesh, {patch name: PolyData}, notes: the field
    files the reader could not parse)."""
    import pyvista as pv

    with _vtk_errors_caught() as caught:  # (the reader parses the field files from its first query on)
        reader = pv.POpenFOAMReader(fname)
        reader.disable_all_patch_arrays()
        reader.enable_patch_array("internalMesh")
        patches = [p for p in reader.patch_array_names if p.startswith("patch/") or p.startswith("boundary/")]
        for p in patches:
            reader.enable_patch_array(p)
        if hasattr(reader, "decompose_polyhedra"):
            reader.decompose_polyhedra = False
        if hasattr(reader, "cell_to_point_creation"):
            reader.cell_to_point_creation = True
        times = reader.time_values
        if times:
            reader.set_active_time_value(times[-1] if time is None else float(time))
        data = reader.read()
    unread = _unreadable_files(caught)
    internal = data["internalMesh"]
    surfaces = {}
    bnd = data["boundary"] if "boundary" in data.keys() else None
    if bnd is not None:
        for name in bnd.keys():
            blk = bnd[name]
            surfaces[name] = blk if isinstance(blk, pv.PolyData) else blk.extract_surface(algorithm=None)
    vm = VolumeMesh.from_pyvista(internal, source=source or fname)
    notes = []
    if unread:
        when = f" of time {reader.active_time_value:g}" if times else ""
        notes.append(f"{source or fname}: VTK's OpenFOAM reader could not read {len(unread)} field file(s){when}, "
                     f"so their fields are not in the flow: " + "; ".join(unread) + ". (It expands no '#include' "
                     "or '$macro', which a tutorial's 0/ files use; the times a solver writes, and foamToVTK's "
                     "export of this one, read.)")
    return vm, surfaces, notes


@contextlib.contextmanager
def _vtk_errors_caught():
    """VTK's error messages caught instead of printed (each one twice on stderr, through VTK's logger and
    pyvista's): yields pyvista's catcher, whose ``events`` hold them."""
    import pyvista as pv
    from vtkmodules.vtkCommonCore import vtkLogger

    level = vtkLogger.GetCurrentVerbosityCutoff()
    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
    try:
        with pv.VtkErrorCatcher(raise_errors=False, send_to_logging=False) as caught:
            yield caught
    finally:
        vtkLogger.SetStderrVerbosity(level)


def _unreadable_files(caught) -> list:
    """["file (line n: what)"] for each field file the OpenFOAM reader could not parse (other errors as given)."""
    unread = []
    for event in caught.events:
        m = re.search(r"Error reading line (\d+) of (\S+): (.*)", event.alert)
        unread.append(f"{os.path.basename(m.group(2))} (line {m.group(1)}: {m.group(3).strip()})" if m else
                      event.alert.strip()[:200])
    return unread


def _referenced(path):
    """The files a flow or patch file is read from (tracking.cache.referenced_files); unreadable: just itself."""
    try:
        return _cache.referenced_files(path)
    except OSError:
        return [path]


def read_multiblock(path):
    """A VTK multiblock file (.vtm), as foamToVTK writes it: the volume blocks (e.g. 'internal') are the mesh,
    every surface block is a patch named by its block name (foamToVTK: 'boundary/<patch>').

    Returns (VolumeMesh, {patch name: PolyData}). Several volume blocks (cell zones, regions) are merged.
    """
    import pyvista as pv

    data = _read_vtk(path, "flow field file")
    volumes, surfaces = [], {}

    def walk(block, name):
        if block is None:
            return
        if isinstance(block, pv.MultiBlock):
            for key in block.keys():
                walk(block[key], key)
            return
        if block.n_cells == 0:
            return
        if isinstance(block, pv.PolyData):
            surfaces[name] = block
            return
        dims = {pv.CellType(int(t)).name for t in np.unique(block.celltypes)}
        if any(t in _VOLUME_CELL_NAMES for t in dims):
            volumes.append(block)
        else:
            surfaces[name] = block.extract_surface(algorithm=None)

    walk(data, "")
    if not volumes:
        raise FlowFieldError(f"{path!r} has no block with volume cells; its blocks are "
                             f"{sorted(surfaces) or 'empty'}")
    grid = volumes[0] if len(volumes) == 1 else pv.merge(volumes, merge_points=True)
    return VolumeMesh.from_pyvista(grid, source=path), surfaces


_VOLUME_CELL_NAMES = {"TETRA", "HEXAHEDRON", "WEDGE", "PYRAMID", "VOXEL", "POLYHEDRON", "QUADRATIC_TETRA",
                      "QUADRATIC_HEXAHEDRON", "QUADRATIC_WEDGE", "QUADRATIC_PYRAMID", "TRIQUADRATIC_HEXAHEDRON"}


@contextlib.contextmanager
def _quiet_readers():
    """Read a file without VTK's or meshio's error spew on the terminal; yields a dict of lists that receive,
    one line each, VTK's error messages ("vtk") and what was printed ("printed": meshio), so that the caller
    can raise one clear error.

    VTK prints through its output window (replaced here by a string window), its logger (stderr verbosity
    off), pyvista's observer (Python logging and warnings); meshio prints to stdout/stderr and may exit."""
    import vtk

    errors: dict[str, list[str]] = {"vtk": [], "printed": []}
    window = vtk.vtkStringOutputWindow()
    old_window = vtk.vtkOutputWindow.GetInstance()
    cutoff = vtk.vtkLogger.GetCurrentVerbosityCutoff()
    disabled = logging.root.manager.disable
    out, err = io.StringIO(), io.StringIO()
    vtk.vtkOutputWindow.SetInstance(window)
    vtk.vtkLogger.SetStderrVerbosity(vtk.vtkLogger.VERBOSITY_OFF)
    logging.disable(logging.CRITICAL)
    try:
        with warnings.catch_warnings(), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            warnings.simplefilter("ignore")
            yield errors
    finally:
        logging.disable(disabled)
        vtk.vtkLogger.SetStderrVerbosity(cutoff)
        vtk.vtkOutputWindow.SetInstance(old_window)
        for block in re.split(r"\n\s*\n", window.GetOutput()):
            lines = block.strip().splitlines()
            if lines and lines[0].startswith("ERROR"):
                text = " ".join(x.strip() for x in lines[1:]) or lines[0]
                errors["vtk"].append(re.sub(r"^\w+ \(0x[0-9a-fA-F]+\): ", "", text))
        # meshio prints a reader's error per line on stdout, and its own last word on stderr (wrapped by rich)
        errors["printed"].extend(x.strip() for x in out.getvalue().splitlines() if x.strip())
        last = " ".join(x.strip() for x in re.sub(r"\x1b\[[0-9;]*m", "", err.getvalue()).splitlines() if x.strip())
        if last:
            errors["printed"].append(last)


def _unreadable(path, what, reason):
    return FlowFieldError(f"cannot read {what} {os.fspath(path)!r}: {reason}")


def _read_vtk(path, what):
    """pv.read, quietly; a file VTK cannot parse, or that holds no cells, is a FlowFieldError naming it."""
    import pyvista as pv

    path = os.fspath(path)
    if os.path.isfile(path) and os.path.getsize(path) == 0:
        raise _unreadable(path, what, "the file is empty")
    with _quiet_readers() as printed:
        try:
            data = pv.read(path)
        except Exception as exc:  # VTK and pyvista raise several types on a corrupt or unknown file
            data, failure = None, str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        else:
            failure = None
    errors = printed["vtk"] or ([failure] if failure else [])
    if errors:
        raise _unreadable(path, what, errors[0] + " (truncated, corrupt or not that format?)")
    if data is None or (len(data) == 0 if isinstance(data, pv.MultiBlock) else data.n_cells == 0):
        raise _unreadable(path, what, "it holds no cells")
    return data


def _read_volume_file(path, patch_array=None):
    """:func:`tracking.mesh.read_volume` with one clear error for a file that cannot be read (empty, truncated,
    garbage), and nothing on the terminal from VTK or meshio."""
    from .mesh import VolumeMesh

    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    if ext in (".vtu", ".vtk", ".vtp") and patch_array is None:
        import pyvista as pv

        data = _read_vtk(path, "flow field file")
        if isinstance(data, pv.MultiBlock):
            data = data.combine()
        return VolumeMesh.from_pyvista(data, source=path)
    if os.path.isfile(path) and os.path.getsize(path) == 0:
        raise _unreadable(path, "flow field file", "the file is empty")
    with _quiet_readers() as printed:
        try:
            return read_volume(path, patch_array=patch_array)
        except FlowFieldError:
            raise
        except (Exception, SystemExit) as exc:  # meshio raises many types, and exits on an unknown format
            failure = exc
    errors = printed["vtk"] + printed["printed"]
    reason = errors[-1] if errors else (str(failure) or type(failure).__name__)
    raise _unreadable(path, "flow field file", re.sub(r"^Error:\s*", "", reason)) from None


def _read_surfaces(patch_files):
    """{patch name: PolyData} from surface files. A file that cannot be read, that is empty, or that is not a
    surface (a volume mesh, lines, points) is an error naming the patch and the file."""
    if not patch_files:
        return {}
    import pyvista as pv
    import vtk

    cell_dimension = getattr(vtk, "vtkCellTypeUtilities", vtk.vtkCellTypes).GetDimension  # VTK >= 9.6 / older
    out = {}
    for name, path in dict(patch_files).items():
        path = os.fspath(path)
        if not os.path.isfile(path):
            raise FlowFieldError(f"patch file for {name!r} not found: {path!r}")
        data = _read_vtk(path, f"patch file for {name!r}")
        if isinstance(data, pv.MultiBlock):
            data = data.combine()
        types = np.asarray(data.cast_to_unstructured_grid().celltypes)
        dim = {int(t): cell_dimension(int(t)) for t in np.unique(types)}
        if any(d != 2 for d in dim.values()):
            kinds = sorted(pv.CellType(t).name for t in dim)
            n3 = int(np.isin(types, [t for t, d in dim.items() if d == 3]).sum())
            what = f"a volume mesh ({n3} volume cells)" if n3 else "not made of faces only"
            raise FlowFieldError(f"patch file for {name!r}: {path!r} is not a surface: it is {what}, cell types "
                                 f"{kinds}; give a surface file (.vtp, .stl, .obj, ...) of the patch's faces")
        out[name] = data if isinstance(data, pv.PolyData) else data.extract_surface(algorithm=None)
    return out


def read_openfoam_boundary_types(case):
    """{patch: our type or None} from constant/polyMesh/boundary (wall, symmetry*, empty, wedge, cyclic*,
    patch)."""
    return {name: OPENFOAM_TYPES.get(kind) for name, kind in read_openfoam_boundary(case).items()}


BOUNDARY_FILE = os.path.join("constant", "polyMesh", "boundary")


def read_openfoam_boundary(case):
    """{patch: its OpenFOAM type} from the case's constant/polyMesh/boundary ({} if there is none)."""
    path = os.path.join(case, BOUNDARY_FILE)
    if not os.path.exists(path):
        return {}
    text = read_without_comments(path)
    out = {}
    # a patch name is an OpenFOAM word: snappyHexMesh names them after the surface's regions, with ':', '%', ...
    for m in re.finditer(r"([^\s{};\"()/]+)\s*\{([^{}]*)\}", text):
        name, body = m.group(1), m.group(2)
        t = re.search(r"\btype\s+(\w+)\s*;", body)
        if name == "FoamFile" or t is None:
            continue
        out[name] = t.group(1)
    return out
