"""The deposit on the inside of a duct of revolution, unrolled flat: distance along the axis against angle about it.

A 3-D camera sees a pipe's wall from inside through its near side, so it shows half of the wall at most, and a
long pipe comes out as a thin strip across the picture.  A duct of revolution (a pipe, a sector of one with
periodic sides, a cone, a casing) is drawn instead as the map a turbine engineer reads for a casing or a liner:
the wall unrolled about its axis, axial position left to right in the flow's direction, angle about the axis up
the picture, the whole wall at once.  The two scales are not equal (an angle against a length): the picture
fills its frame, and says so.

Which walls: every wall face (area-weighted) lies on one surface of revolution and faces its axis.  For an axis
direction a, the faces' normal lines must meet the axis: with m_f = a x n_f, the axis point c solves
m_f . c = m_f . p_f in least squares (weights: the areas), and the normals' circumferential components
n_f . (a x r_f) (r_f the unit radius of face f) must have an rms under ``CIRCUMFERENTIAL_RMS``.  The faces
must be side walls rather than end walls (mean |n . a| under ``AXIAL_MEAN``) and face the axis (n . r < 0 on
``CONCAVE_SHARE`` of the area): a body in the flow (a cylinder, whose outside a camera sees well) and an
annulus' hub are left to the 3-D picture.  The axes tried are the three coordinate axes and the principal axes
of the normals' scatter.

Angle: right-handed about the axis oriented along the flow (from the upstream end to the downstream end), from
the coordinate direction that follows the axis' main component (about x: from +y toward +z).  A sector (faces
over less than a full turn) keeps its own range; a full turn is cut at -180°/180° and the faces across the cut
are drawn on both sides of it.
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np

from . import render as R
from . import section as S
from .mapdata import face_geometry, field_values, flow_direction, length_unit, polygons, thin_axis

CIRCUMFERENTIAL_RMS = 0.05  # rms of n . (a x r) over the wall: ~3° of the normals out of the meridional planes
AXIAL_MEAN = 0.7            # mean |n . a|: above it the wall is mostly end walls (a disc is no duct)
CONCAVE_SHARE = 0.99        # of the wall's area facing the axis (n . r < -0.2)
WINDOW = (1200, 800)


def duct_of_revolution(dep, flow=None) -> SimpleNamespace | None:
    """The axis of the map's wall when it is the inside of a duct of revolution (see the module), else None:
    ``axis`` (unit, along ``flow`` when given), ``centre`` (the axis' point nearest the origin), ``e1``, ``e2``
    (0° and 90° of the angle), ``radius`` (each face's), ``rms`` (of the normals' circumferential parts)."""
    centres, normals, areas = face_geometry(dep)
    total = float(areas.sum())
    if len(areas) < 3 or total <= 0.0:
        return None
    size = float(np.ptp(np.asarray(dep.points, float), axis=0).max())
    w = areas / total
    candidates = list(np.eye(3)) + list(np.linalg.eigh((normals * w[:, None]).T @ normals)[1].T)
    best = None
    for a in candidates:
        m = np.cross(a, normals) * np.sqrt(w)[:, None]
        centre = np.linalg.lstsq(m, (m * centres).sum(axis=1), rcond=None)[0]  # minimum norm: c . a = 0
        r_vec = centres - centre
        r_vec -= np.outer(r_vec @ a, a)
        radius = np.linalg.norm(r_vec, axis=1)
        if (radius < 1e-6 * size).any():
            continue  # a face on the axis: no duct about this one
        r_hat = r_vec / radius[:, None]
        circumferential = np.einsum("ij,ij->i", normals, np.cross(a, r_hat))
        rms = float(np.sqrt(w @ circumferential**2))
        concave = float(w[np.einsum("ij,ij->i", normals, r_hat) < -0.2].sum())
        if rms < CIRCUMFERENTIAL_RMS and w @ np.abs(normals @ a) < AXIAL_MEAN and concave >= CONCAVE_SHARE and \
                (best is None or rms < best.rms):
            best = SimpleNamespace(axis=np.array(a, float), centre=centre, radius=radius, rms=rms)
    if best is None:
        return None
    a = best.axis
    if flow is not None and flow @ a < 0 or flow is None and a[np.argmax(np.abs(a))] < 0:
        a = -a
    k = int(np.argmax(np.abs(a)))
    e1 = np.eye(3)[(k + 1) % 3] - a[(k + 1) % 3] * a
    e1 /= np.linalg.norm(e1)
    best.axis, best.e1, best.e2 = a, e1, np.cross(a, e1)
    return best


def axial_coordinate(duct) -> int:
    """The coordinate axis (0, 1, 2) that the duct's axis is, or -1 for an oblique axis."""
    k = int(np.argmax(np.abs(duct.axis)))
    return k if abs(duct.axis[k]) > 1.0 - 1e-9 else -1


def unrolled_polygons(dep, duct) -> tuple[list[np.ndarray], np.ndarray, tuple[float, float], bool]:
    """Each face as a polygon in (axial position [m], angle [deg]), its face index, the angle range shown, and
    whether the wall is a full turn.  The axial position is the vertex's own coordinate when the axis is a
    coordinate axis (x for a pipe along x, whichever way the flow runs), else the distance along the axis from
    the wall's upstream end.  A face's vertex angles are taken about its centre's angle, so no polygon jumps
    across the cut; in a full turn the faces across -180°/180° appear twice."""
    offsets, conn = polygons(dep)
    points = np.asarray(dep.points, float) - duct.centre
    k = axial_coordinate(duct)
    along = np.asarray(dep.points, float)[:, k] if k >= 0 else points @ duct.axis - (points @ duct.axis).min()
    angle = np.degrees(np.arctan2(points @ duct.e2, points @ duct.e1))
    centres = face_geometry(dep)[0] - duct.centre
    middle = np.degrees(np.arctan2(centres @ duct.e2, centres @ duct.e1))
    sizes = np.diff(offsets)
    owner = np.repeat(np.arange(len(sizes)), sizes)
    spread = np.abs((angle[conn] - middle[owner] + 180.0) % 360.0 - 180.0)  # each vertex's angle from its face's
    width = 2.0 * np.maximum.reduceat(spread, offsets[:-1])                     # each face's angular width
    columns = np.unique(np.round(middle, 6))
    gaps = np.diff(np.r_[columns, columns[0] + 360.0])
    full = gaps.max() <= 1.5 * width.max()  # the faces tile the turn: no gap wider than a face (a wedge has one)
    if not full:  # a sector: cut the turn in its largest gap, then keep its middle within -180..180
        cut = columns[int(np.argmax(gaps))] + 0.5 * gaps.max()
        middle = (middle - cut) % 360.0 + cut
        middle -= 360.0 * np.round(np.average(middle, weights=face_geometry(dep)[2]) / 360.0)
    polys, faces = [], []
    for f in range(len(sizes)):
        ids = conn[offsets[f]:offsets[f + 1]]
        theta = middle[f] + (angle[ids] - middle[f] + 180.0) % 360.0 - 180.0
        shifts = [0.0] if not full else [0.0] + [s for s, out in ((-360.0, theta.max() > 180.0),
                                                                  (360.0, theta.min() < -180.0)) if out]
        for shift in shifts:
            polys.append(np.column_stack([along[ids], theta + shift]))
            faces.append(f)
    if full:
        shown = (-180.0, 180.0)
    else:
        every = np.concatenate([p[:, 1] for p in polys])
        shown = (float(every.min()), float(every.max()))
    return polys, np.asarray(faces, np.int64), shown, full


def _angle_ticks(low: float, high: float) -> np.ndarray:
    """Round angles: the finest step of 0.5, 1, 2, 2.5, 5, 10, 15, 30, 45 or 90° giving at most 9 ticks."""
    for step in (0.5, 1.0, 2.0, 2.5, 5.0, 10.0, 15.0, 30.0, 45.0, 90.0):
        ticks = np.arange(np.ceil(low / step - 1e-9) * step, high + 1e-9, step)
        if len(ticks) <= 9:
            return ticks
    return np.array([low, high])


def _axis_name(v: np.ndarray) -> str:
    """'+x' for a coordinate axis, else the vector."""
    k = int(np.argmax(np.abs(v)))
    if abs(v[k]) > 1.0 - 1e-9:
        return ("+" if v[k] > 0 else "\u2212") + "xyz"[k]
    return "(" + ", ".join(f"{c:.3g}" for c in v) + ")"


def draw_unwrapped(dep, path, field: str = "stuck_mass_per_area", log: bool | None = None,
                   title: str | None = None, window_size=None) -> Path | None:
    """The PNG at ``path``; None when the map's wall is not the inside of a duct of revolution (see the module),
    for the caller to draw in 3-D.  ``dep`` may be a pyvista surface or the run's own (coupling.surface)."""
    if thin_axis(dep) >= 0 or dep.n_cells == 0:
        return None
    flow = flow_direction(dep)
    duct = duct_of_revolution(dep, flow)
    if duct is None:
        return None
    values = field_values(dep, field)
    polys, faces, shown, full = unrolled_polygons(dep, duct)
    size_m = float(max(np.ptp(np.concatenate([p[:, 0] for p in polys])), duct.radius.max()))
    unit, factor = length_unit(size_m)
    k = axial_coordinate(duct)
    coordinate = k >= 0
    polys = [np.column_stack([p[:, 0] / factor, p[:, 1]]) for p in polys]
    positive = np.isfinite(values) & (values > 0)
    colours, scale = S.face_colours(values, positive, log)

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.collections import PolyCollection
    from matplotlib.figure import Figure

    w, h = window_size or WINDOW
    fig = Figure(figsize=(w / S.DPI, h / S.DPI), dpi=S.DPI, facecolor="white")
    FigureCanvasAgg(fig)
    ax = fig.add_axes((S.LEFT / w, S.BOTTOM / h, 1.0 - (S.LEFT + 0.05 * w) / w, 1.0 - (S.BOTTOM + S.TOP) / h))
    face_colour = colours[faces]
    ax.add_collection(PolyCollection(polys, facecolors=face_colour, edgecolors=face_colour, linewidths=0.3))
    ends = (min(p[:, 0].min() for p in polys), max(p[:, 0].max() for p in polys))
    backwards = coordinate and duct.axis[k] < 0  # the flow runs toward -x: x falls to the right
    ax.set_xlim(*(ends[::-1] if backwards else ends))
    ax.set_ylim(*shown)
    count = R.nice_range(*ends)[2]  # round ticks on the wall, about five, none closer than 70 pixels
    ax.set_xticks(R.round_ticks(*ends, min(count, int(ax.get_position().width * w // 70) + 1)))
    ax.set_yticks(_angle_ticks(*shown))
    ax.xaxis.set_major_formatter(S._formatter())
    ax.yaxis.set_major_formatter(S._formatter())
    ax.set_xlabel(f"{'xyz'[k]} ({unit})" if coordinate else f"distance along the axis ({unit})", fontsize=13)
    ax.set_ylabel(f"angle about {_axis_name(duct.axis)} from {_axis_name(duct.e1)} (°)", fontsize=13)
    ax.tick_params(labelsize=12, direction="out")
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    notes = []
    if flow is not None:
        S._flow_arrow(fig, ax.get_position(), np.array([1.0, 0.0]), (w, h))
    else:
        notes.append("flow direction not in the map")
    radius = duct.radius
    lo, hi = radius.min() / factor, radius.max() / factor
    radii = f"radius {lo:.3g} {unit}" if hi - lo < 0.01 * hi else f"radius {lo:.3g}\u2013{hi:.3g} {unit}"
    turn = "the full turn" if full else f"a {shown[1] - shown[0]:.0f}° sector"
    through = "" if np.linalg.norm(duct.centre) < 1e-6 * size_m else \
        f" through ({', '.join(f'{c / factor:.3g}' for c in duct.centre)}) {unit}"
    notes.append(f"wall unrolled: {turn} about {_axis_name(duct.axis)}{through}, {radii}")
    notes.append("angle and length drawn to different scales")
    return S.finish(fig, path, dep, field, positive, scale, notes, title)
