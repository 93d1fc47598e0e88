"""The 3-D deposition map as a picture, drawn off screen with pyvista (``render_map``).

What the picture shows: the wall faces coloured by one field of the map (default stuck mass per area),
faces where it is zero in light grey ("no deposit"), the rest of the flow's boundary as faint grey context,
an arrow labelled "flow" upstream of the wall, axes labelled in a unit that reads well (mm for a 10 mm part),
and a colour bar titled with the quantity and its unit. The colour scale is logarithmic when the positive
values span more than two decades (deposits usually do: a stagnation line and a few stray particles).

The camera (``view.choose_view``) looks at the deposit from the fluid side, at the most area of faces with a
deposit (their presence, not their mass); it depends on the deposit alone, not on the field shown, so every field
of a run is drawn from the same place. A sparse deposit whose faces would be specks is drawn in patches
(``patches``).

2-D cases (a one-cell-thick mesh, ``thin_axis`` >= 0): the wall is a ribbon one cell thick. Seen from any
side of the ribbon, half of a cylinder's wall is hidden behind the other half; stretching the thickness does
not change that. So the picture looks along the thin axis at the section instead (orthographic, flow left to
right) and draws each wall face as a coloured band laid into the fluid along its normal: the whole deposit
around the wall is seen at once, in the section the CFD engineer knows, with the fluid region of the
boundary drawn as a pale fill. The band's width is for display only, and the picture says so.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from bouncestick.errors import InputError

from . import use_egl_without_display
from .mapdata import (
    DEPOSIT_FIELDS,
    WALL,
    face_geometry,
    field_label,
    field_values,
    flow_direction,
    length_unit,
    particle_counts,
    polygons,
    section_segments,
    thin_axis,
)
from .overview import MAIN_VIEW_CENTRE, MAIN_VIEW_WIDTH, add_overview, outside_note
from .patches import SPECK_PX, speck_patches
from .view import choose_view

NO_DEPOSIT = "#d9d9d9"       # light grey: wall faces where the field is zero
CONTEXT = "#9a9a9a"          # the rest of the boundary
FLUID_FILL = "#eef3f8"       # the fluid region of a 2-D section
SNAP_DEG = 20.0              # a 2-D section whose flow is this close to a coordinate axis is drawn along that axis
FLOW_ARROW = "#2b6cb0"
LOG_DECADES = 2.0            # auto log scale beyond this many decades of positive values
BAND_PIXELS = 12             # 2-D: width of the wall band in the picture
# 3-D walls: a third of the light ambient, so a wall seen at a grazing angle stays light grey and the colours on
# it readable (VTK's default, all diffuse, shaded squareBendHot's outer leg wall dark grey under dark patches)
WALL_LIGHT = {True: {"ambient": 0.35, "diffuse": 0.65}, False: {}}
# fields that are per unit area: a patch shows their area-weighted mean (counts and masses are not drawn in patches)
MAX_DOTS = 200   # a sparse deposit with at most this many faces in view: a dot on each (``_patched``)
DOT_PX = 11.0
PER_AREA_FIELDS = ("stuck_mass_per_area", "deposition_flux", "impacts_per_area", "impact_rate_per_area")


def _colormap():
    """Inferno without its last tenth: the palest yellow vanishes on a white background."""
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap

    return ListedColormap(colormaps["inferno"](np.linspace(0.0, 0.9, 256)), name="inferno_dark_top")


def use_log_scale(values: np.ndarray, log: bool | None) -> bool:
    """``log`` when given; else True when the positive values span more than two decades."""
    positive = values[np.isfinite(values) & (values > 0)]
    if log is not None:
        return bool(log) and len(positive) > 0
    return bool(len(positive) > 1 and positive.max() > 10.0**LOG_DECADES * positive.min())


def _default_title(field: str, dep) -> str:
    injected, stuck = particle_counts(dep)
    words = field.replace("_", " ")
    return f"{words} on the walls: {stuck:,} of {injected:,} particles stuck" if injected else f"{words} on the walls"


def _nothing_message(field: str, dep) -> str:
    injected, _ = particle_counts(dep)
    if field in DEPOSIT_FIELDS:
        return f"nothing stuck: 0 of {injected:,} particles" if injected else "nothing stuck"
    return f"{field.replace('_', ' ')} is zero on every wall face"


def rebounds_note(field: str, dep) -> str | None:
    """Under an empty deposit map where particles hit the walls and all rebounded: how many, and which field shows
    where (the airFoil2D tutorial's quartz on steel: 41 impacts, none stuck)."""
    hits = int(np.sum(dep.cell_data["impacts"])) if "impacts" in dep.cell_data.keys() else 0
    if field not in DEPOSIT_FIELDS or not hits:
        return None
    return (f"{hits:,} wall impact{'s' if hits > 1 else ''}, every one a rebound: "
            f"`bouncestick show RESULTS --field impacts` maps them")


def zoom_note(dep, field: str) -> str:
    """The note under a map zoomed on every face with a deposit (or where ``field`` is not zero)."""
    if field not in DEPOSIT_FIELDS:
        return "zoomed on the faces where it is not zero (all in view); walls beyond are cut away"
    stuck = particle_counts(dep)[1]
    held = "the one stuck particle" if stuck == 1 else f"all {stuck:,} stuck particles"
    return f"zoomed on the deposit ({held} in view); walls beyond are cut away"


def _band_width(dep, axis: int, window_size) -> float:
    """2-D: the band width [m] that is BAND_PIXELS wide once the section fills the picture as ``_fit_camera``
    fits it (height 62 % of the picture plus room for the flow arrow, width 85 %)."""
    extent = np.delete(np.ptp(np.asarray(dep.points, float), axis=0), axis)
    height = max(1.25 * extent.min() / 0.62, extent.max() / (0.85 * window_size[0] / window_size[1]))
    return BAND_PIXELS / window_size[1] * height


def _band_surface(pv, dep, axis: int, width: float):
    """2-D: the wall bands (``band_quads``) as a PolyData of quads."""
    quads = band_quads(dep, axis, width)
    n = len(quads)
    cells = np.column_stack([np.full(n, 4), np.arange(4 * n).reshape(-1, 4)]).ravel()
    return pv.PolyData(quads.reshape(-1, 3), faces=cells)


def band_quads(dep, axis: int, width: float) -> np.ndarray:
    """2-D: each wall face's edge on the lower plane, widened into the fluid along the wall normal, (F, 4, 3).
    The offset at a vertex is the mean normal of its faces on the same side of the wall, so neighbouring quads
    share edges. (Over all faces, the two sides of a baffle, a wall of zero thickness with fluid on both sides,
    cancelled: mixerVessel2D's stator baffles were drawn as bare lines, and their deposit, 322 of its 385 stuck
    particles, could not be seen.)"""
    start, end = section_segments(dep, axis)
    normals = face_geometry(dep)[1]
    size = max(float(np.ptp(np.asarray(dep.points, float), axis=0).max()), 1e-300)
    ends = np.concatenate([start, end])
    both = np.concatenate([normals, normals])
    _, first, node = np.unique(np.round(ends / (1e-9 * size)).astype(np.int64), axis=0, return_index=True,
                               return_inverse=True)
    node = node.ravel()
    side = np.einsum("ij,ij->i", both, both[first][node]) < 0.0  # facing away from the vertex's first face
    node = 2 * node + side
    mean = np.zeros((node.max() + 1, 3))
    np.add.at(mean, node, both)
    mean /= np.maximum(np.linalg.norm(mean, axis=1), 1e-300)[:, None]
    offset = width * mean[node]
    n = len(start)
    return np.stack([start, end, end + offset[n:], start + offset[:n]], axis=1)


def _subset(surface, rows):
    """The cells ``rows`` of a surface, as a new PolyData."""
    return surface.extract_cells(np.asarray(rows, np.int64)).extract_surface(algorithm="dataset_surface")


def section_fill_rows(boundary, axis: int) -> np.ndarray:
    """2-D: the boundary faces that make the fluid region of the section, those on the lower plane of ``axis``."""
    centres, normals, _ = face_geometry(boundary)
    low = np.asarray(boundary.points)[:, axis].min()
    size = float(np.ptp(np.asarray(boundary.points), axis=0).max())
    return np.flatnonzero((np.abs(normals[:, axis]) > 0.99) & (centres[:, axis] < low + 1e-6 * size))


def _context(pv, boundary, axis: int):
    """(fill, outline) of the non-wall boundary: 2-D, the fluid region on the lower plane and its outline;
    3-D, the inlet/outlet/symmetry faces and their feature edges."""
    if boundary is None or boundary.n_cells == 0:
        return None, None
    kind = np.asarray(boundary.cell_data["patch_type"]) if "patch_type" in boundary.cell_data else None
    if axis >= 0:
        rows = section_fill_rows(boundary, axis)
    else:
        rows = np.flatnonzero(kind != WALL) if kind is not None else np.zeros(0, np.int64)
    if len(rows) == 0:
        return None, None
    fill = _subset(boundary, rows)
    outline = fill.extract_feature_edges(feature_angle=30.0, boundary_edges=True, non_manifold_edges=False,
                                         manifold_edges=False)
    return fill, outline


def _inside(surface, box: np.ndarray, skip_axis: int = -1):
    """The cells of ``surface`` whose centres lie in ``box`` (3, 2), with their cell data (``skip_axis``: a
    2-D section's thin axis, not tested: the fluid fill and the wall bands lie on planes a little apart)."""
    centres = np.asarray(surface.cell_centers().points, float)
    test = [i for i in range(3) if i != skip_axis]
    inside = np.all((centres[:, test] >= box[test, 0]) & (centres[:, test] <= box[test, 1]), axis=1)
    return surface.extract_cells(np.flatnonzero(inside)).extract_surface(algorithm="dataset_surface")


def _clipped(surface, box: np.ndarray, skip_axis: int):
    """``surface`` cut exactly at ``box`` (3, 2) in the plane of a 2-D section (``skip_axis`` its thin axis): the
    fluid fill of a zoomed section, whose far-field cells are large (whole cells by their centres, as the wall
    bands are cut, left a jagged fill on a coarse mesh)."""
    bounds = np.array(box, float)
    lo, hi = surface.bounds[2 * skip_axis], surface.bounds[2 * skip_axis + 1]
    pad = 1.0 + abs(hi - lo)
    bounds[skip_axis] = (lo - pad, hi + pad)
    return surface.clip_box(bounds.ravel().tolist(), invert=False, crinkle=False)


def _scaled(surface, factor: float):
    out = surface.copy(deep=True)
    out.points = np.asarray(surface.points, float) / factor
    return out


def _section_window(dep, axis: int, window_size) -> tuple[int, int]:
    """A 2-D section wider than it is tall gets a picture of its own shape: the height that its band
    (``_fit_camera``: 62 % of the height, 85 % of the width) needs for the section plus the flow arrow above it
    (~0.16 of the width), with 10 % to spare, between SECTION_MIN_HEIGHT and the default height. A wide channel
    is then not a thin strip between two empty halves of the picture."""
    extent = np.delete(np.ptp(np.asarray(dep.points, float), axis=0), axis)
    ratio = extent.min() / max(extent.max(), 1e-300) + 0.16
    height = 1.1 * ratio * 0.85 * window_size[0] / 0.62
    return window_size[0], int(round(min(max(height, SECTION_MIN_HEIGHT), window_size[1])))


DEFAULT_WINDOW = (1200, 900)
SECTION_MIN_HEIGHT = 560  # the title, the colour bar and two lines of notes keep their room


def render_map(dep, path=None, field: str = "stuck_mass_per_area", log: bool | None = None, boundary=None,
               title: str | None = None, window_size=None) -> Path | None:
    """Draw the deposition map: a PNG at ``path``, or an interactive window when ``path`` is None.

    Parameters
    ----------
    dep : pyvista.PolyData, the deposition map (one polygon per wall face, normals into the fluid)
    path : PNG file to write; None opens a window (needs a display)
    field : cell array to colour by (derived per-area fields work on old maps)
    log : True/False for a log/linear colour scale; None: log when the values span more than two decades
    boundary : optional pyvista.PolyData of all boundary faces (cell arrays 'patch', 'patch_type'), as context
    title : text at the top; None: the field and how many particles stuck
    window_size : picture size in pixels; default 1200 x 900, less tall for a 2-D section wider than it is tall
    """
    if path is not None and Path(path).suffix.lower() != ".png":
        raise InputError(f"picture file must end in .png, got {str(path)!r}")
    if path is None and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        raise InputError("no display to open a window on (DISPLAY is not set); write a picture with --screenshot "
                         "FILE.png")
    if dep.n_cells == 0:
        raise InputError("the deposition map has no wall faces to draw")
    if path is not None:  # a 2-D section drawn along coordinate axes: matplotlib, no VTK (coupling/pictures/section.py)
        from .section import draw_section

        drawn = draw_section(dep, path, field, log, boundary, title, window_size)
        if drawn is not None:
            return drawn
        from .unwrapped import draw_unwrapped  # the inside of a duct of revolution: unrolled flat, no VTK

        drawn = draw_unwrapped(dep, path, field, log, title, window_size)
        if drawn is not None:
            return drawn
    use_egl_without_display()
    import pyvista as pv

    if not hasattr(dep, "GetPolys"):  # the run's own surfaces (coupling.surface): VTK needs its own
        dep = dep.to_pyvista()
    if boundary is not None and not hasattr(boundary, "GetPolys"):
        boundary = boundary.to_pyvista()
    values = field_values(dep, field)
    axis = thin_axis(dep)
    size_m = float(np.ptp(np.asarray(dep.points, float), axis=0).max())
    unit, factor = length_unit(size_m)
    flow = flow_direction(dep, boundary)
    notes = []

    if window_size is None:
        window_size = _section_window(dep, axis, DEFAULT_WINDOW) if axis >= 0 else DEFAULT_WINDOW
    # geometry in display units (mm for a 10 mm part), so that the axes read in that unit
    if axis >= 0:
        band = _band_width(dep, axis, window_size)
        wall = _scaled(_band_surface(pv, dep, axis, band), factor)
        notes.append(f"2-D section; the wall drawn {band / factor:.2g} {unit} thick")
    else:
        wall = _scaled(dep, factor)
    fill, outline = _context(pv, boundary, axis)
    fill = _scaled(fill, factor) if fill is not None else None
    outline = _scaled(outline, factor) if outline is not None else None
    positive = np.isfinite(values) & (values > 0)
    wall.cell_data["value"] = np.where(positive, values, np.nan)
    centres, normals, areas = face_geometry(dep)
    focus = _focus_box(wall, np.where(positive, values, 0.0) * areas, every_deposit=axis >= 0)
    shown = centres / factor
    in_focus = ~np.any((shown < focus[:, 0] - 1e-9) | (shown > focus[:, 1] + 1e-9), axis=1)
    direction, up = _view(dep, axis, flow, in_focus)
    plane = [i for i in range(3) if i != axis]  # a 2-D section's band lies on its lower plane: test in-plane
    outside = positive & ~np.all((shown[:, plane] >= focus[plane, 0]) & (shown[:, plane] <= focus[plane, 1]), axis=1)
    dots = None
    if axis < 0 and field in PER_AREA_FIELDS and positive.any():
        values, positive, dots = _patched(wall, values, positive, focus, in_focus, outside, shown, normals,
                                          areas / factor**2, flow, direction, up, window_size, unit, notes)
    whole = wall
    if not np.allclose(focus, np.array(wall.bounds).reshape(3, 2)):
        # walls outside the box would come between the camera and the deposit, or fill the picture's edges
        wall = _inside(wall, focus, axis)
        outline = _inside(outline, focus, axis) if outline is not None else None
        fill = _clipped(fill, focus, axis) if fill is not None else None
        if outside.any():
            deposit = field in DEPOSIT_FIELDS
            notes.append(f"zoomed on 95 % of {'the deposit' if deposit else 'it'}; walls beyond are cut away")
            notes.append(outside_note(dep, outside, shown, unit, deposit))
        else:
            notes.append(zoom_note(dep, field))

    plotter = _plotter(pv, path is not None, window_size)
    # 3-D: faces seen from behind are culled, so the camera sees into a duct through its near walls
    culling = "back" if axis < 0 else None
    if positive.any():
        log_scale = use_log_scale(values, log)
        clim, n_labels, fmt = _colour_range(values[positive], log_scale)
        plotter.add_mesh(wall, scalars="value", cmap=_colormap(), clim=clim, log_scale=log_scale,
                         nan_color=NO_DEPOSIT, show_scalar_bar=False, lighting=axis < 0, culling=culling,
                         **WALL_LIGHT[axis < 0])
        if dots is not None:
            plotter.add_points(pv.PolyData(dots[0]), scalars=dots[1], cmap=_colormap(), clim=clim,
                               log_scale=log_scale, render_points_as_spheres=True, point_size=DOT_PX,
                               show_scalar_bar=False)
        bar = plotter.add_scalar_bar(title=" ", vertical=False, position_x=0.42, position_y=0.05, width=0.54,
                                     height=0.06, n_labels=n_labels, fmt=fmt, color="black", label_font_size=14)
        bar.SetTextPositionToPrecedeScalarBar()  # tick labels under the bar; its title is a text above it
        plotter.add_text(field_label(field) + ("   (log scale)" if log_scale else ""), position=(0.42, 0.115),
                         viewport=True, font_size=12, color="black")
        if not positive.all():
            notes.append("light grey: no deposit" if field in DEPOSIT_FIELDS else "light grey: zero")
    else:
        plotter.add_mesh(wall, color=NO_DEPOSIT, lighting=axis < 0, culling=culling, **WALL_LIGHT[axis < 0])
        notes.append(rebounds_note(field, dep))  # the 'nothing stuck' line goes above the notes, once they are all in
    _add_context(plotter, fill, outline, axis, size_m / factor)

    axis_box, axis_counts = _axis_box(focus)
    corners, size = _fit_corners(focus, flow, up)
    if flow is not None:
        _flow_arrow(pv, plotter, flow, corners[:-3], up, size, direction)
    else:
        notes.append("flow direction not in the map")
    aspect = window_size[0] / window_size[1]
    if outside.any():  # the main view on the left, the overview of the whole wall on the right
        height = _fit_camera(plotter, corners, direction, up, parallel=axis >= 0, aspect=aspect,
                             width=MAIN_VIEW_WIDTH, middle_x=MAIN_VIEW_CENTRE)
        add_overview(pv, plotter, whole, focus, shown[outside], direction, up)
    else:
        height = _fit_camera(plotter, corners, direction, up, parallel=axis >= 0, aspect=aspect)
    pixels = window_size[1] / height  # per display length unit, in the focal plane
    notes += _axes(plotter, axis_box, axis_counts, direction, up, pixels, unit)
    plotter.add_text(title if title is not None else _default_title(field, dep), position="upper_left",
                     font_size=14, color="black")
    notes = [n for n in notes if n]
    if notes:
        plotter.add_text("\n".join(notes), position="lower_left", font_size=10, color="#333333")
    if not positive.any():  # centred above the notes' lines (10 pt, ~16 px each), as section.py places it
        lines = sum(n.count("\n") + 1 for n in notes)
        text = plotter.add_text(_nothing_message(field, dep), position=(0.5, (12 + 16 * lines) / window_size[1]),
                                viewport=True, font_size=22, color="black")
        text.GetTextProperty().SetJustificationToCentered()
    if path is None:
        plotter.show()
        return None
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    plotter.screenshot(str(path))
    plotter.close()
    return path


def _patched(wall, values, positive, focus, inside, outside, shown, normals, areas, flow, direction, up, window_size,
             unit, notes):
    """3-D: a sparse deposit drawn in patches instead of specks (``patches``), at the scale the camera will
    have (the corners ``render_map`` fits: the focus box, its axes and the flow arrow), over the faces ``inside``
    the focus box; updates the wall's 'value' array and the notes. Returns (values, positive, dots), as drawn:
    ``dots`` (points, values) or None.

    Where at most MAX_DOTS faces in view have a deposit, each gets a dot DOT_PX wide instead, coloured by its own
    value, lifted off the wall by its radius, and the faces keep their values: on a body of fine faces a patch
    holds only the few faces that face its way (OpenFOAM's motorBike tutorial's 14 grains on the bike were a few
    specks), and a patch's mean beside the dot's own value would read as a second, lighter deposit."""
    corners, _ = _fit_corners(focus, flow, up)
    width = MAIN_VIEW_WIDTH if outside.any() else 0.85
    height = _fit_height(corners, direction, up, False, window_size[0] / window_size[1], width)
    px = window_size[1] / height  # pixels per display length unit
    patched = speck_patches(shown[inside], normals[inside], areas[inside], values[inside], px)
    if patched is None:
        return values, positive, None
    own = inside & positive
    if own.sum() <= MAX_DOTS:
        notes.append(f"sparse deposit: a dot on each of the {int(own.sum()):,} faces with a deposit "
                     f"(faces under {SPECK_PX:.0f} pixels wide)")
        return values, positive, (shown[own] + normals[own] * (0.5 * DOT_PX / px), values[own])
    values = np.full(len(values), np.nan)
    values[inside], side = patched
    positive = np.isfinite(values) & (values > 0)
    wall.cell_data["value"] = values  # the whole wall's faces, before the zoom cuts it
    notes.append(f"sparse deposit: each face shows the mean over its {side:.2g} {unit} patch of wall")
    return values, positive, None


def _plotter(pv, off_screen: bool, window_size):
    """A white pyvista Plotter. Off screen, pyvista's first Plotter of a process probes for OpenGL by making
    a render window and a context of its own (a third of a second with Mesa) only to warn when there is
    none; the window made here is the probe (without OpenGL it fails with VTK's own message)."""
    saved = os.environ.get("ALLOW_PLOTTING")
    if off_screen:
        os.environ["ALLOW_PLOTTING"] = "true"
    try:
        plotter = pv.Plotter(off_screen=off_screen, window_size=list(window_size))
    finally:
        if saved is None:
            os.environ.pop("ALLOW_PLOTTING", None)
        else:
            os.environ["ALLOW_PLOTTING"] = saved
    plotter.background_color = "white"
    return plotter


def _colour_range(positive: np.ndarray, log_scale: bool):
    """(clim, number of colour-bar labels, label format). Log: whole decades, a label on every one, or every
    other, ..., up to five labels. Linear: from zero to a round value, up to six labels."""
    low, high = float(positive.min()), float(positive.max())
    if log_scale:
        lo, hi = np.floor(np.log10(low)), np.ceil(np.log10(high))
        hi = max(hi, lo + 1)
        step = max(1, int(np.ceil((hi - lo) / 4)))  # at most five labels: more crowd into the bar
        hi = lo + step * np.ceil((hi - lo) / step)
        return [10.0**lo, 10.0**hi], int((hi - lo) / step) + 1, "%.0e"
    high = high if high > 0 else 1.0
    for step in sorted(m * 10.0**e for e in range(int(np.floor(np.log10(high))) - 1, int(np.log10(high)) + 2)
                       for m in (1.0, 2.0, 2.5, 5.0)):
        count = int(np.ceil(high / step - 1e-9)) + 1
        if count <= 6:  # round labels from zero, the top one just above the largest value
            return [0.0, step * (count - 1)], count, "%.1e" if (high < 1e-2 or high >= 1e4) else "%.4g"
    return [0.0, high], 5, "%.2g"


def _add_context(plotter, fill, outline, axis: int, size: float) -> None:
    """The rest of the boundary, faint: 2-D, the fluid region behind the wall bands and its outline; 3-D, the
    outline of the inlets, outlets and symmetry planes only (translucent faces would wash out the deposit
    behind them, and VTK's translucent pass draws the colour bar over its own labels)."""
    if fill is not None and axis >= 0:
        fill.points[:, axis] -= 0.01 * size  # just behind the wall bands: no z-fighting
        plotter.add_mesh(fill, color=FLUID_FILL, lighting=False)
    if outline is not None and outline.n_points:
        if axis >= 0:
            outline.points[:, axis] += 0.001 * size
        plotter.add_mesh(outline, color=CONTEXT, line_width=1.5)


def _view(dep, axis: int, flow, in_focus=None):
    """2-D: along the thin axis, flow left to right (or the coordinate axis within SNAP_DEG of it). 3-D:
    ``choose_view`` on the deposit (area where none), from the upstream side, seeing the flow across the picture;
    only the faces ``in_focus`` (the main view's box) count: a deposit the zoom leaves to the overview does not
    choose the camera (the motorBike tutorial: one 0.004 m2 floor face 5 m downstream outweighed the 14 faces of
    0.0003 m2 on the bike, and the bike was seen from straight above)."""
    if axis >= 0:
        direction = np.eye(3)[axis]
        right = flow
        if flow is not None:  # a flow within SNAP_DEG of a coordinate axis (an aerofoil at incidence): that axis
            # runs left to right, so the picture's axes are the model's; the arrow keeps the flow's own angle
            inplane = np.array(flow, float)
            inplane[axis] = 0.0
            k = int(np.argmax(np.abs(inplane)))
            if abs(inplane[k]) >= np.cos(np.radians(SNAP_DEG)) * np.linalg.norm(inplane):
                right = np.sign(inplane[k]) * np.eye(3)[k]
        across = np.cross(direction, right) if right is not None else np.zeros(3)
        up = across / np.linalg.norm(across) if np.linalg.norm(across) > 1e-6 else np.eye(3)[(axis + 2) % 3]
        return direction, up
    centres, normals, areas = face_geometry(dep)
    deposit = field_values(dep, "stuck_mass_per_area") if "stuck_mass" in dep.cell_data else None
    if deposit is not None:  # the wall that shows the most faces with a deposit, not the heaviest few grains
        deposit = (np.nan_to_num(deposit) > 0).astype(float)
        if in_focus is not None and (deposit * in_focus).any():
            deposit = deposit * in_focus
    return choose_view(centres, normals, areas, deposit, np.asarray(dep.points),
                       prefer=None if flow is None else -flow, flow=flow)


def _corners(bounds: np.ndarray) -> np.ndarray:
    return np.array([[bounds[0, i], bounds[1, j], bounds[2, k]] for i in (0, 1) for j in (0, 1) for k in (0, 1)])


def _arrow_place(flow, corners, up, size):
    """(tail, length) of the flow arrow: above the wall on the screen, from its upstream end.  The whole arrow
    goes above the wall's top: a flow with a part up the screen starts it low at the upstream end, which the lift
    must make good (annularThermalMixer, flow +z seen from -y: the arrow was drawn inside the shaft, hidden)."""
    length = 0.2 * size
    centre = corners.mean(axis=0)
    upstream = (corners - centre) @ flow
    above = (corners - centre) @ up
    start = flow * upstream.min()
    low = min(start @ up, start @ up + length * (flow @ up))  # the arrow's lower end, up the screen
    return centre + start + up * (above.max() + 0.1 * size - low), length


def _fit_corners(focus, flow, up) -> tuple[np.ndarray, float]:
    """(the points the camera fits, the box's size): the focus box's corners, its axes' at round ticks, and
    (with a flow) the flow arrow's tail, head and label, which go above the axes' round ticks, not on their top
    label.  The last three rows are the arrow's."""
    corners = _corners(focus)
    size = float(np.ptp(corners, axis=0).max())
    corners = np.concatenate([corners, _corners(_axis_box(focus)[0])])
    if flow is not None:
        tail, length = _arrow_place(flow, corners, up, size)
        corners = np.concatenate([corners, [tail, tail + length * flow, tail + 0.1 * size * up]])
    return corners, size


def _flow_arrow(pv, plotter, flow, corners, up, size, direction) -> None:
    """An arrow along the mean inlet flow, above the wall on the screen from its upstream end, labelled
    'flow' (where ``_fit_corners`` placed it)."""
    tail, length = _arrow_place(flow, corners, up, size)
    plotter.add_mesh(pv.Arrow(start=tail, direction=flow, scale=length, tip_length=0.3, tip_radius=0.1,
                              shaft_radius=0.035), color=FLOW_ARROW)
    point, across, along = _arrow_label_place(flow, tail, length, up, np.cross(up, direction), size)
    plotter.add_point_labels(np.array([point]), ["flow"], font_size=16, bold=True, text_color=FLOW_ARROW,
                             shape=None, show_points=False, always_visible=True,
                             justification_horizontal=across, justification_vertical=along)


def _arrow_label_place(flow, tail, length, up, right, size):
    """Where the arrow's label goes: (point, horizontal and vertical justification). Above the arrow's middle,
    unless the arrow runs within 45° of the screen's vertical, where a label above its middle sat on the shaft
    and the head (OpenFOAM's TJunction seen from above: "flow" under the arrowhead); then beside it, to the
    right."""
    middle = tail + 0.5 * length * np.asarray(flow, float)
    s_up, s_right = float(flow @ up), float(flow @ right)
    if abs(s_up) > abs(s_right):
        return middle + 0.06 * size * right, "left", "center"
    return middle + 0.04 * size * up, "center", "bottom"


def _fit_height(corners, direction, up, parallel: bool, aspect: float, width: float = 0.85) -> float:
    """The picture's height in display length units that ``_fit_camera`` gives these corners."""
    rel = corners - 0.5 * (corners.min(axis=0) + corners.max(axis=0))
    # in perspective the near corners (and their axis labels) come out larger than the focal-plane fit:
    # a narrower band keeps them clear of the colour bar below and the title above
    band = 0.62 if parallel else 0.5
    return max(np.ptp(rel @ up) / band, np.ptp(rel @ np.cross(up, direction)) / (width * aspect))


def _fit_camera(plotter, corners, direction, up, parallel: bool, aspect: float, width: float = 0.85,
                middle_x: float = 0.5) -> float:
    """Look along -direction at the middle of ``corners`` and fit them in the band 0.25..0.87 of the picture's
    height: below it the colour bar, above it the title, and room around it for the axis labels; across, in
    ``width`` of the picture's width about ``middle_x`` (fractions). Returns the picture's height in display
    length units (at the focal point)."""
    right = np.cross(up, direction)  # screen right: the camera looks along -direction
    centre = 0.5 * (corners.min(axis=0) + corners.max(axis=0))
    rel = corners - centre
    middle = 0.56 if parallel else 0.6
    half_height = _fit_height(corners, direction, up, parallel, aspect, width) / 2.0
    # the band's middle, as fractions of the height and width
    focal = centre - up * (2.0 * half_height * (middle - 0.5)) - right * (2.0 * half_height * aspect * (middle_x - 0.5))
    camera = plotter.camera
    if parallel:
        plotter.enable_parallel_projection()
        camera.parallel_scale = half_height
        distance = 10.0 * half_height + np.ptp(rel @ direction)
    else:
        angle = np.radians(camera.view_angle / 2.0)
        distance = half_height / np.tan(angle) + 0.5 * np.ptp(rel @ direction)
    plotter.camera_position = [focal + direction * distance, focal, up]
    plotter.renderer.ResetCameraClippingRange()
    return 2.0 * half_height


def nice_range(low: float, high: float) -> tuple[float, float, int]:
    """Axis range widened to round ticks (a 1-2-2.5-5 step, 3 to 10 labels, about five preferred), by at most
    15 % of the span at each end, else 25 %, else 40 %: (start, stop, number of labels).  The exact range when none
    fits.  (At 15 % only, the motorBike's floor, x from -0.654 to 2.04 m, got the labels -0.6541 and 2.04.)"""
    span = high - low
    if span <= 0:
        return low, high, 1
    for most in (0.15, 0.25, 0.4):
        best = None
        for e in range(int(np.floor(np.log10(span))) - 2, int(np.floor(np.log10(span))) + 2):
            for m in (1.0, 2.0, 2.5, 5.0):
                step = m * 10.0**e
                # (1e-6 of a step: float32 coordinates, as foamToVTK writes, put a wall at 100.0000015 mm, and
                # a tolerance of 1e-9 widened mixerVessel2D's +-100 mm to +-150)
                start, stop = np.floor(low / step + 1e-6) * step, np.ceil(high / step - 1e-6) * step
                count = int(round((stop - start) / step)) + 1
                widened = max(low - start, stop - high) / span
                if 3 <= count <= 10 and widened <= most and (best is None or abs(count - 5) < best[0]):
                    best = (abs(count - 5), float(start), float(stop), count)
        if best is not None:
            return best[1:]
    return low, high, 2


def round_ticks(low: float, high: float, room: int) -> np.ndarray:
    """The multiples in [low, high] of the smallest 1-2-2.5-5 step that gives at most ``room`` of them (two at
    least): the ticks of a matplotlib axis, where the ends need no label.  (Keeping every k-th of nice_range's
    ticks, so that both ends stay labelled, gave steps of 3: 5, 2, -1, -4 on the airFoil2D tutorial's map.)"""
    span = high - low
    if not span > 0:
        return np.array([low])
    tiny = 1e-9 * span
    sparsest = np.array([low, high])
    for e in range(int(np.floor(np.log10(span))) - 3, int(np.floor(np.log10(span))) + 2):
        for m in (1.0, 2.0, 2.5, 5.0):
            step = m * 10.0**e
            first, last = np.ceil((low - tiny) / step), np.floor((high + tiny) / step)
            if last - first + 1 < 2:
                return sparsest  # (no round step gives two to ``room``: the sparsest that gives two or more)
            sparsest = np.arange(first, last + 1) * step
            if last - first + 1 <= room:
                return sparsest
    return sparsest


def _face_bounds(surface) -> tuple[np.ndarray, np.ndarray]:
    """(low, high), (F, 3) each: the bounding box of every face of ``surface``."""
    offsets, conn = polygons(surface)
    corners = np.asarray(surface.points, float)[conn]
    if len(offsets) < 2:
        return np.zeros((0, 3)), np.zeros((0, 3))
    return np.minimum.reduceat(corners, offsets[:-1], axis=0), np.maximum.reduceat(corners, offsets[:-1], axis=0)


def _focus_box(wall, mass: np.ndarray, every_deposit: bool = True) -> np.ndarray:
    """The part of the wall to fill the picture with, (3, 2), when it is under 60 % of the wall's size; else
    (and when nothing stuck) the whole wall. First choice: the box around every face with ``mass`` > 0, grown by
    half its size (a twentieth of the wall's at least), so that no deposit is cut away however little it
    weighs (a few fine particles stuck far from the main deposit are part of the answer: an injection or a
    recirculation to look at). When that is no zoom and ``every_deposit`` is False (3-D, where a long duct
    would hide a bend's deposit behind its own walls): the box holding 95 % of the mass, grown alike; the
    picture then says what it leaves out and shows it in an overview (``overview``). A 2-D section hides
    nothing, so it is drawn whole instead. A compact body is never cut."""
    bounds = np.array(wall.bounds, float).reshape(3, 2)
    mass = np.asarray(mass, float)
    if not (mass > 0).any():
        return bounds
    size = np.ptp(bounds, axis=1).max()

    def grown(box):
        grow = max(0.5 * np.ptp(box, axis=1).max(), 0.05 * size)
        return np.column_stack([np.maximum(box[:, 0] - grow, bounds[:, 0]), np.minimum(box[:, 1] + grow, bounds[:, 1])])

    low, high = _face_bounds(wall)
    box = grown(np.column_stack([low[mass > 0].min(axis=0), high[mass > 0].max(axis=0)]))
    if np.ptp(box, axis=1).max() < 0.6 * size or every_deposit:
        return box if np.ptp(box, axis=1).max() < 0.6 * size else bounds
    centres = 0.5 * (low + high)
    edges = []
    for i in range(3):
        order = np.argsort(centres[:, i])
        cumulative = np.cumsum(mass[order]) / mass.sum()
        edges.append([centres[order[np.searchsorted(cumulative, 0.025)], i],
                      centres[order[min(np.searchsorted(cumulative, 0.975), len(order) - 1)], i]])
    box = grown(np.asarray(edges))
    return box if np.ptp(box, axis=1).max() < 0.6 * size else bounds


def _axis_box(bounds: np.ndarray) -> tuple[np.ndarray, list[int]]:
    """Bounds (3, 2) widened to round ticks, and the number of labels on each axis."""
    ranges = [nice_range(*b) for b in bounds]
    return np.array([r[:2] for r in ranges]), [r[2] for r in ranges]


def _thin_labels(count: int, room: int) -> int:
    """Fewest skips of the round ticks that leave at most ``room`` labels (the ends, at least); where only the two
    ends would be left (7 intervals, a prime number, on the motorBike's x axis) but every tick fits at two thirds
    of the spacing ``room`` assumes (40 pixels a label instead of 60), every tick."""
    for skip in range(1, count):
        if (count - 1) % skip == 0 and (count - 1) // skip + 1 <= max(room, 2):
            labels = (count - 1) // skip + 1
            return count if labels == 2 < count <= 1.5 * room else labels
    return 2


#: An axis shorter than this on screen is left out: its two end labels and its title would pile up (OpenFOAM's
#: TJunction, a duct 20 mm deep seen from 25° off its depth: "20", "0" and "z [mm]" in 10 pixels).
MIN_AXIS_PX = 48


def _axes(plotter, box, counts, direction, up, pixels: float, unit: str) -> list[str]:
    """Cube axes on ``box`` (round ticks), titled with the length unit, a label every 60 pixels at most; an
    axis seen nearly end-on (a 2-D section's thin axis, a 3-D axis within 25° of the line of sight) or shorter
    than MIN_AXIS_PX on screen is left out: its labels would pile up. Returns the notes that say, in 3-D, which
    axis was left out and why: with it the picture no longer shows from which side it is seen (OpenFOAM's
    angledDuct, drawn from +y with y end-on)."""
    size = float(np.ptp(box, axis=1).max())
    right = np.cross(up, direction)
    flat = plotter.camera.parallel_projection
    kwargs, notes = {}, []
    for i, name in enumerate("xyz"):
        along = np.eye(3)[i] * (box[i, 1] - box[i, 0])
        on_screen = np.hypot(along @ up, along @ right) * pixels
        kwargs[f"{name}title"] = f"{name} [{unit}]"
        kwargs[f"n_{name}labels"] = _thin_labels(counts[i], int(on_screen // 60) + 1)
        end_on = abs(direction[i]) > np.cos(np.radians(25.0))
        if end_on or box[i, 1] - box[i, 0] < 1e-6 * size or on_screen < MIN_AXIS_PX:
            kwargs[f"show_{name}axis"] = False
            if not flat:
                notes.append(f"seen from {'+' if direction[i] > 0 else chr(0x2212)}{name}: the {name} axis, end-on, "
                             f"left out" if end_on else f"the {name} axis left out: too short on screen")
    # a 2-D section (parallel projection) needs VTK's 2-D axis mode: its 3-D mode scales the labels up
    cube = plotter.show_bounds(bounds=box.ravel(), grid=False, location="outer", ticks="outside",
                               font_size=16 if flat else 11, color="black", fmt="%.4g", use_2d=flat,
                               use_3d_text=False, **kwargs)
    for name in "xyz":  # an axis left out: VTK still drew its labels, ticks and title, squashed, at a corner
        if kwargs.get(f"show_{name}axis", True) is False:
            axis = name.upper()
            getattr(cube, f"Set{axis}AxisLabelVisibility")(0)
            getattr(cube, f"Set{axis}AxisTickVisibility")(0)
            getattr(cube, f"Set{axis}AxisMinorTickVisibility")(0)
            getattr(cube, f"Set{axis}Title")(" ")  # (an empty title is a VTK error)
    _clip_around(plotter.camera, box)
    return notes


def _clip_around(camera, box) -> None:
    """Widen the camera's clipping range to hold the axis box and its labels: the range fitted to the walls cut
    away the labels beyond them (the motorBike tutorial's floor seen from above: no tick label on x or y).  The
    labels stand off the box by a share of the camera's distance, hence the range from half the box's nearest
    depth to twice its farthest (a depth ratio of ~4 loses nothing of the depth buffer's precision)."""
    position, view = np.asarray(camera.position), np.asarray(camera.direction)
    depth = (_corners(box) - position) @ view
    near, far = camera.clipping_range
    far = max(far, 2.0 * depth.max())
    camera.clipping_range = (max(min(near, 0.5 * depth.min()), 1e-3 * far), far)
