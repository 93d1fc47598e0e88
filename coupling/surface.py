"""A surface of polygons (or polylines) with cell, point and field arrays, and its VTK XML PolyData writer.

The deposition map, the flow's boundary and the trajectories are written as ``.vtp`` files that ParaView and
pyvista open. Building them as ``pyvista.PolyData`` made every run import VTK (~0.7 s and ~70 MB) just to
write three files, so a run builds them as :class:`SurfaceMesh` instead: the same attributes the pictures and
profiles read by duck typing (``points``, ``faces``, ``cell_data``, ``field_data``, ``n_cells``), and a
writer of the VTK XML format (VTK file formats, "XML File Formats", PolyData; binary arrays, base64 of a
UInt64 byte count followed by the little-endian data). ``to_pyvista()`` gives the PolyData where VTK is
needed anyway (drawing the map).

>>> import numpy as np
>>> s = SurfaceMesh(np.eye(3), faces=np.array([3, 0, 1, 2]))
>>> s.cell_data["area"] = np.array([0.866])
>>> (s.n_points, s.n_cells)
(3, 1)
"""

from __future__ import annotations

import base64
import os
from pathlib import Path

import numpy as np

_VTK_TYPES = {np.dtype(np.float64): "Float64", np.dtype(np.float32): "Float32", np.dtype(np.int64): "Int64",
              np.dtype(np.int32): "Int32", np.dtype(np.uint8): "UInt8", np.dtype(np.int8): "Int8",
              np.dtype(np.uint64): "UInt64", np.dtype(np.bool_): "UInt8"}


class SurfaceMesh:
    """Points (n, 3) [m] and cells in VTK's flat form: ``faces`` (polygons) or ``lines`` (polylines), each
    cell written as its vertex count followed by its vertex ids; ``cell_data``, ``point_data`` and
    ``field_data`` are plain dicts of numpy arrays (strings allowed in ``field_data``). A surface holds
    polygons or polylines; with both, VTK's cell order applies (lines first, then polygons)."""

    def __init__(self, points=None, faces=None, lines=None):
        self.points = np.zeros((0, 3)) if points is None else np.asarray(points, float).reshape(-1, 3)
        self.faces = np.zeros(0, np.int64) if faces is None else np.asarray(faces, np.int64)
        self.lines = np.zeros(0, np.int64) if lines is None else np.asarray(lines, np.int64)
        self.cell_data: dict[str, np.ndarray] = {}
        self.point_data: dict[str, np.ndarray] = {}
        self.field_data: dict[str, np.ndarray] = {}
        self._polys = _split(self.faces)
        self._lines = _split(self.lines)

    @classmethod
    def from_polygons(cls, points, connectivity, offsets) -> SurfaceMesh:
        """Polygons given as VTK's (connectivity, offsets) arrays: cell i is
        ``connectivity[offsets[i-1]:offsets[i]]`` (offsets[-1] = 0)."""
        connectivity, offsets = np.asarray(connectivity, np.int64), np.asarray(offsets, np.int64)
        counts = np.diff(np.r_[0, offsets])
        flat = np.empty(len(connectivity) + len(offsets), np.int64)
        heads = np.r_[0, offsets[:-1]] + np.arange(len(offsets))
        flat[heads] = counts
        keep = np.ones(flat.size, bool)
        keep[heads] = False
        flat[keep] = connectivity
        out = cls(points)
        out.faces, out._polys = flat, (connectivity, offsets)
        return out

    @property
    def n_points(self) -> int:
        return len(self.points)

    @property
    def n_cells(self) -> int:
        return len(self._polys[1]) + len(self._lines[1])

    def copy(self) -> SurfaceMesh:
        out = SurfaceMesh(self.points.copy(), self.faces.copy(), self.lines.copy())
        for mine, theirs in ((self.cell_data, out.cell_data), (self.point_data, out.point_data),
                             (self.field_data, out.field_data)):
            theirs.update({k: np.array(v, copy=True) for k, v in mine.items()})
        return out

    def to_pyvista(self):
        """The same surface as a pyvista.PolyData (imports VTK)."""
        import pyvista as pv

        kw = {}
        if self.faces.size:
            kw["faces"] = self.faces
        if self.lines.size:
            kw["lines"] = self.lines
        out = pv.PolyData(self.points, **kw) if self.n_points else pv.PolyData()
        for k, v in self.cell_data.items():
            out.cell_data[k] = v
        for k, v in self.point_data.items():
            out.point_data[k] = v
        for k, v in self.field_data.items():
            out.field_data[k] = v
        return out

    def save(self, path) -> None:
        """Write a VTK XML PolyData file (``.vtp``), in place of ``path`` (written to a sibling first and moved:
        a reader never sees half a file)."""
        path = Path(path)
        if path.suffix != ".vtp":
            raise ValueError(f"{path}: a SurfaceMesh is written as .vtp (VTK XML PolyData), not {path.suffix!r}")
        n_poly, n_line = len(self._polys[1]), len(self._lines[1])
        for where, data, n in (("cell", self.cell_data, self.n_cells), ("point", self.point_data, self.n_points)):
            for k, v in data.items():
                if len(v) != n:
                    raise ValueError(f"{where} array {k!r} has {len(v)} rows for {n} {where}s")
        out = ['<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" '
               'header_type="UInt64">\n<PolyData>\n<FieldData>\n']
        for k, v in self.field_data.items():
            out.append(_field_array(k, np.asarray(v)))
        out.append(f'</FieldData>\n<Piece NumberOfPoints="{self.n_points}" NumberOfVerts="0" '
                   f'NumberOfLines="{n_line}" NumberOfStrips="0" NumberOfPolys="{n_poly}">\n<PointData>\n')
        out += [_data_array(k, v) for k, v in self.point_data.items()]
        out.append("</PointData>\n<CellData>\n")
        out += [_data_array(k, v) for k, v in self.cell_data.items()]
        out.append("</CellData>\n<Points>\n" + _data_array("Points", self.points) + "</Points>\n")
        for tag, (conn, offsets) in (("Lines", self._lines), ("Polys", self._polys)):
            out.append(f"<{tag}>\n" + _data_array("connectivity", conn) + _data_array("offsets", offsets)
                       + f"</{tag}>\n")
        out.append("</Piece>\n</PolyData>\n</VTKFile>\n")
        tmp = path.with_name(f".{path.name}.{os.getpid()}.part")
        tmp.write_text("".join(out))
        os.replace(tmp, path)


def _split(flat: np.ndarray):
    """VTK's flat cell list (count, ids..., count, ids...) as (connectivity, offsets) arrays."""
    flat = np.asarray(flat, np.int64)
    if flat.size == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    heads = _heads(flat)
    keep = np.ones(flat.size, bool)
    keep[heads] = False
    return flat[keep], np.cumsum(flat[heads])


def _heads(flat: np.ndarray) -> np.ndarray:
    """Positions of the cell counts in a flat VTK cell list."""
    out, pos, n = [], 0, flat.size
    if n and np.all(flat[::int(flat[0]) + 1] == flat[0]) and n % (int(flat[0]) + 1) == 0:
        return np.arange(0, n, int(flat[0]) + 1)  # every cell has the same count (triangles, quads)
    while pos < n:
        out.append(pos)
        pos += int(flat[pos]) + 1
    if pos != n:
        raise ValueError("a VTK cell list whose counts run past its end")
    return np.asarray(out, np.int64)


def _encode(a: np.ndarray) -> str:
    raw = np.ascontiguousarray(a).astype(a.dtype.newbyteorder("<"), copy=False).tobytes()
    return base64.b64encode(np.uint64(len(raw)).tobytes() + raw).decode("ascii")


def _data_array(name: str, a) -> str:
    a = np.asarray(a)
    if a.dtype == np.bool_:
        a = a.astype(np.uint8)
    vtk = _VTK_TYPES.get(a.dtype)
    if vtk is None:
        raise ValueError(f"array {name!r}: dtype {a.dtype} has no VTK type here")
    comps = 1 if a.ndim == 1 else int(np.prod(a.shape[1:]))
    return (f'<DataArray type="{vtk}" Name="{name}" NumberOfComponents="{comps}" format="binary">\n'
            f"{_encode(a.reshape(len(a), comps) if a.ndim > 1 else a)}\n</DataArray>\n")


def _field_array(name: str, a: np.ndarray) -> str:
    if a.dtype.kind in "US":  # VTK's string arrays: each string's bytes then a 0, written as numbers
        values = [str(s) for s in a.ravel()]
        codes = " ".join(" ".join(str(b) for b in s.encode()) + " 0" if s else "0" for s in values)
        return (f'<Array type="String" Name="{name}" NumberOfTuples="{len(values)}" format="ascii">\n'
                f"{codes}\n</Array>\n")
    a = a if a.ndim else a.reshape(1)
    comps = 1 if a.ndim == 1 else int(np.prod(a.shape[1:]))
    text = _data_array(name, a)
    return text.replace("<DataArray ", f'<DataArray NumberOfTuples="{len(a)}" ', 1) if comps else text
