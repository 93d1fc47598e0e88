"""A 2-D section's deposition picture drawn with matplotlib: the PNG that a run writes for a one-cell-thick case.

It is the picture that ``render.render_map`` draws with VTK: the wall as coloured bands laid into the fluid, the
fluid region as a pale fill with its outline, the flow arrow, axes in a length unit that reads well, the colour
bar, the title and the notes.  It needs no VTK.  pyvista's plotting modules (VTK's rendering, and
``matplotlib.pyplot``, which pyvista imports) took ~1.2 s of a run to import, and VTK's off-screen render
~0.8 s, where the two line charts of a run need matplotlib anyway.

``draw_section`` draws a section whose picture axes are coordinate axes: its flow within ``render.SNAP_DEG`` of
one, or no flow direction in the map.  For any other map it returns None, and ``render_map`` draws it with VTK,
as it does every interactive window.
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np

from . import render as R
from .mapdata import (
    DEPOSIT_FIELDS,
    face_geometry,
    field_label,
    field_values,
    flow_direction,
    length_unit,
    polygons,
    thin_axis,
)

DPI = 100
# the layout, in pixels: the section between the colour bar and notes below and the title and flow arrow above
BOTTOM, LEFT, TOP = 180, 90, 100
MAX_FILL = 2.5  # a zoom box grows at most this many times along its short side to fill the frame (fill_frame)
BAR = (0.52, 50, 0.44, 22)  # colour bar: left (fraction), bottom (px), width (fraction), height (px)


def draw_section(dep, path, field: str = "stuck_mass_per_area", log: bool | None = None, boundary=None,
                 title: str | None = None, window_size=None) -> Path | None:
    """The PNG at ``path``; None when ``dep`` is not a 2-D section drawn along coordinate axes (the caller draws
    it with VTK). ``dep`` and ``boundary`` may be pyvista surfaces or the run's own (coupling.surface)."""
    axis = thin_axis(dep)
    if axis < 0 or dep.n_cells == 0:
        return None
    flow = flow_direction(dep, boundary)
    direction, up = R._view(dep, axis, flow)
    right = np.cross(up, direction)
    kr, ku = int(np.argmax(np.abs(right))), int(np.argmax(np.abs(up)))
    if abs(right[kr]) < 1.0 - 1e-9 or abs(up[ku]) < 1.0 - 1e-9:
        return None  # the section is turned with its flow: VTK's camera draws that
    if up[ku] < 0:  # seen from the thin axis's other side, the same section with its up-axis growing upward:
        up = -up    # the flow along x in an x-z section (thin y, rhoSimpleFoam's aerofoilNACA0012) put z downward
    values = field_values(dep, field)
    size_m = float(np.ptp(np.asarray(dep.points, float), axis=0).max())
    unit, factor = length_unit(size_m)
    window_size = window_size or R._section_window(dep, axis, R.DEFAULT_WINDOW)
    band = R._band_width(dep, axis, window_size)
    quads = R.band_quads(dep, axis, band) / factor
    notes = [f"2-D section; the wall drawn {band / factor:.2g} {unit} thick"]
    positive = np.isfinite(values) & (values > 0)
    n = len(quads)
    flat = quads.reshape(-1, 3)
    wall = SimpleNamespace(points=flat, faces=np.column_stack([np.full(n, 4), np.arange(4 * n).reshape(-1, 4)]).ravel(),
                           bounds=tuple(np.column_stack([flat.min(axis=0), flat.max(axis=0)]).ravel()))
    areas = face_geometry(dep)[2]
    w, h = window_size
    rise = 0.1 * w * abs(flow @ up) if flow is not None else 0.0  # the arrow's own height on the picture
    frame = (LEFT / w, BOTTOM / h, 1.0 - (LEFT + 0.05 * w) / w, 1.0 - (BOTTOM + TOP + rise) / h)
    bounds = np.array(wall.bounds).reshape(3, 2)
    focus = R._focus_box(wall, np.where(positive, values, 0.0) * areas, every_deposit=True)
    if not np.allclose(focus, bounds):
        notes.append(R.zoom_note(dep, field))
        focus = fill_frame(focus, bounds, kr, ku, frame[2] * w / (frame[3] * h))
    axis_box, counts = R._axis_box(focus)

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.collections import PolyCollection
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w / DPI, h / DPI), dpi=DPI, facecolor="white")
    FigureCanvasAgg(fig)
    ax = fig.add_axes(frame)
    ax.set_facecolor("white")
    _add_fill(ax, boundary, axis, factor, (kr, ku))
    colours, scale = face_colours(values, positive, log)
    ax.add_collection(PolyCollection(quads[:, :, [kr, ku]], facecolors=colours, edgecolors=colours, linewidths=0.3,
                                     zorder=2))
    _axes(ax, axis_box, counts, kr, ku, right[kr] < 0, up[ku] < 0, unit, (w, h))
    box = ax.get_position()
    if flow is not None:
        _flow_arrow(fig, box, np.array([flow @ right, flow @ up]), window_size)
    else:
        notes.append("flow direction not in the map")
    return finish(fig, path, dep, field, positive, scale, notes, title)


def fill_frame(focus: np.ndarray, bounds: np.ndarray, kr: int, ku: int, aspect: float) -> np.ndarray:
    """A zoom box (3, 2) grown along its shorter picture axis (kr across, ku up) toward the frame's shape (width /
    height = ``aspect``), by at most MAX_FILL times, as far as the walls' ``bounds`` reach, centred where they
    allow: drawn at equal scales, a box narrower than the picture left it mostly empty (the aerofoilNACA0012
    tutorial's leading edge, zoomed on, took a fifth of the picture's width). The cap keeps a thick body's zoom
    from turning into a view of its solid inside (airFoil2D's leading edge, 4 m of a 35 m chord)."""
    box = np.array(focus, float)
    width, height = np.ptp(box[kr]), np.ptp(box[ku])
    k, want = (kr, aspect * height) if width < aspect * height else (ku, width / aspect)
    lo, hi = bounds[k]
    want = min(want, hi - lo, MAX_FILL * np.ptp(box[k]))
    if want > np.ptp(box[k]):
        middle = 0.5 * (box[k, 0] + box[k, 1])
        start = min(max(middle - 0.5 * want, lo), hi - want)
        box[k] = (start, start + want)
    return box


def face_colours(values: np.ndarray, positive: np.ndarray, log: bool | None):
    """(RGBA of each face, colour scale): the map's colours where the field is positive, light grey elsewhere;
    the scale (norm, colour map, range, labels) is None when nothing is positive."""
    from matplotlib.colors import LogNorm, Normalize, to_rgba

    colours = np.tile(to_rgba(R.NO_DEPOSIT), (len(values), 1))
    if not positive.any():
        return colours, None
    log_scale = R.use_log_scale(values, log)
    clim, n_labels, fmt = R._colour_range(values[positive], log_scale)
    norm = LogNorm(*clim) if log_scale else Normalize(*clim)
    cmap = R._colormap()
    colours[positive] = cmap(norm(np.clip(values[positive], *clim)))
    return colours, SimpleNamespace(norm=norm, cmap=cmap, clim=clim, n_labels=n_labels, fmt=fmt, log=log_scale)


def finish(fig, path, dep, field: str, positive: np.ndarray, scale, notes: list[str], title: str | None) -> Path:
    """The colour bar (or the 'nothing stuck' line), the title and the notes, as ``render_map`` places them; the
    PNG written at ``path``."""
    from matplotlib.cm import ScalarMappable

    h = fig.get_figheight() * DPI
    if scale is not None:
        cax = fig.add_axes((BAR[0], BAR[1] / h, BAR[2], BAR[3] / h))
        bar = fig.colorbar(ScalarMappable(norm=scale.norm, cmap=scale.cmap), cax=cax, orientation="horizontal")
        lo, hi = scale.clim
        ticks = (np.logspace(np.log10(lo), np.log10(hi), scale.n_labels) if scale.log
                 else np.linspace(lo, hi, scale.n_labels))
        bar.set_ticks(ticks, labels=[scale.fmt % t for t in ticks])
        bar.ax.tick_params(labelsize=11)
        bar.ax.minorticks_off()  # a tick at every 2..9 of seven decades crowds the bar
        bar.outline.set_visible(False)
        fig.text(BAR[0], (BAR[1] + BAR[3] + 8) / h, field_label(field) + ("   (log scale)" if scale.log else ""),
                 fontsize=15, va="bottom")
        if not positive.all():
            notes.append("light grey: no deposit" if field in DEPOSIT_FIELDS else "light grey: zero")
    else:
        notes.append(R.rebounds_note(field, dep))
        notes = [n for n in notes if n]
        # above the notes' lines (10 pt, ~14 px each)
        fig.text(0.5, (18 + 14 * len(notes)) / h, R._nothing_message(field, dep), fontsize=22, ha="center",
                 va="bottom")
    fig.text(0.004, 0.995, title if title is not None else R._default_title(field, dep), fontsize=16, va="top")
    if notes:
        fig.text(0.004, 0.006, "\n".join(notes), fontsize=10, color="#333333", va="bottom")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    return path


def _add_fill(ax, boundary, axis, factor, plane) -> None:
    """The fluid region of the section (the boundary faces on its lower plane), pale, and its outline."""
    from matplotlib.collections import LineCollection, PolyCollection

    if boundary is None or boundary.n_cells == 0:
        return
    rows = R.section_fill_rows(boundary, axis)
    if len(rows) == 0:
        return
    offsets, conn = polygons(boundary)
    points = np.asarray(boundary.points, float)[:, list(plane)] / factor
    sizes = offsets[rows + 1] - offsets[rows]
    edges = []
    for k in np.unique(sizes):
        these = rows[sizes == k]
        verts = conn[offsets[these][:, None] + np.arange(k)]  # (m, k) vertex ids
        # without antialiasing the cells tile the region without seams, and thousands of them draw faster
        ax.add_collection(PolyCollection(points[verts], facecolors=R.FLUID_FILL, edgecolors="none",
                                         antialiased=False, zorder=0))
        edges.append(np.stack([verts, np.roll(verts, -1, axis=1)], axis=-1).reshape(-1, 2))
    edges = np.sort(np.concatenate(edges), axis=1)
    key = edges[:, 0] * (int(edges.max()) + 1) + edges[:, 1]
    unique, first, count = np.unique(key, return_index=True, return_counts=True)
    outline = edges[first[count == 1]]  # edges of one face only: the region's outline (walls, inlet, outlet)
    ax.add_collection(LineCollection(points[outline], colors=R.CONTEXT, linewidths=1.2, zorder=3))


def _axes(ax, box, counts, kr, ku, flip_x, flip_y, unit, size) -> None:
    """Round ticks on the box's two in-plane axes, a label every 60 pixels at most (as render's VTK axes), titled
    'x (mm)'; only the left and bottom spines."""
    names = "xyz"
    ax.set_xlim(*(box[kr][::-1] if flip_x else box[kr]))
    ax.set_ylim(*(box[ku][::-1] if flip_y else box[ku]))
    ax.set_aspect("equal", adjustable="box", anchor="C")
    ax.apply_aspect()  # the axes' size on the picture, for the number of labels
    pos = ax.get_position()
    # as many as the box's round range has (about five), fewer where they would come closer than 60 / 45 pixels
    ax.set_xticks(R.round_ticks(*box[kr], min(counts[kr], int(pos.width * size[0] // 60) + 1)))
    ax.set_yticks(R.round_ticks(*box[ku], min(counts[ku], int(pos.height * size[1] // 45) + 1)))
    ax.xaxis.set_major_formatter(_formatter())
    ax.yaxis.set_major_formatter(_formatter())
    ax.set_xlabel(f"{names[kr]} ({unit})", fontsize=13)
    ax.set_ylabel(f"{names[ku]} ({unit})", fontsize=13)
    ax.tick_params(labelsize=12, direction="out")
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)


def _formatter():
    from matplotlib.ticker import FuncFormatter

    return FuncFormatter(lambda v, _: f"{v + 0.0:.4g}".replace("-", "\u2212"))  # (+ 0.0: -0.0 read "-0")


def _flow_arrow(fig, box, flow2, window_size) -> None:
    """An arrow along the flow (its angle on the picture), above the section's upstream end, labelled 'flow'."""
    from matplotlib.patches import FancyArrowPatch

    colour = R.FLOW_ARROW
    f = flow2 / max(np.linalg.norm(flow2), 1e-300)
    w, h = window_size
    length = 0.1 * w  # pixels
    tail = np.array([box.x0 * w + 0.02 * w, box.y1 * h + 30 + max(0.0, -f[1]) * length])
    head = tail + length * f
    if f[0] < 0:  # a flow to the left starts at the right end
        tail, head = tail + np.array([box.width * w - 0.04 * w, 0.0]), head + np.array([box.width * w - 0.04 * w, 0.0])
    fig.add_artist(FancyArrowPatch(tuple(tail / (w, h)), tuple(head / (w, h)), transform=fig.transFigure,
                                   arrowstyle="simple,head_length=1.2,head_width=1.2,tail_width=0.45",
                                   mutation_scale=14, color=colour))
    mid = 0.5 * (tail + head) / (w, h)
    fig.text(mid[0], mid[1] + (14 + 0.5 * abs(f[1]) * length) / h, "flow", color=colour, fontsize=13,
             fontweight="bold", ha="center", va="bottom")
