"""A zoomed 3-D map that leaves some deposit out of view says so: how much, on which walls, where, and shows
it in a small overview of the whole wall (``outside_note``, ``add_overview``).

A 3-D map zooms on the box that holds 95 % of the stuck mass when the box around every deposit would not be
a zoom (a long duct with its deposit in one bend and a few fine particles stuck along the inlet leg): the
whole duct would hide the bend behind the leg's walls and shrink the deposit to a speck. The faces it leaves
out are then counted in a note, and the overview (top right) shows the whole wall in grey, the zoomed box in
black and each face with a deposit outside it as a red dot.
"""

from __future__ import annotations

import numpy as np

from .mapdata import patch_names

OVERVIEW_VIEWPORT = (0.68, 0.40, 0.99, 0.78)   # x0, y0, x1, y1 of the picture, right of the main view
OVERVIEW_BACKGROUND = (0.955, 0.955, 0.955)
OUTSIDE_MARK = "#d62728"
MAIN_VIEW_WIDTH, MAIN_VIEW_CENTRE = 0.62, 0.34  # the main view's share of the width, and its middle, then


def _range(values: np.ndarray) -> str:
    lo, hi = float(values.min()), float(values.max())
    return f"{lo:.3g}" if np.isclose(lo, hi, rtol=1e-3, atol=1e-9 * max(abs(lo), abs(hi), 1.0)) else \
        f"{lo:.3g}…{hi:.3g}"


def outside_note(dep, outside: np.ndarray, centres: np.ndarray, unit: str, deposit: bool = True) -> str:
    """One line: what the view leaves out. ``outside``: faces of ``dep`` with a deposit (``deposit``; else
    with a non-zero value of the field drawn) outside the view; ``centres``: face centres in display units
    (``unit``)."""
    cells = dep.cell_data
    if deposit and "stuck" in cells:
        count = f"{int(np.asarray(cells['stuck'])[outside].sum()):,} stuck particles"
    else:
        count = f"{int(outside.sum()):,} faces " + ("with a deposit" if deposit else "where it is not zero")
    share = ""
    if deposit and "stuck_mass" in cells:
        mass = np.asarray(cells["stuck_mass"], float)
        if mass.sum() > 0:
            share = f" ({100.0 * mass[outside].sum() / mass.sum():.2g} % of the mass)"
    names = patch_names(dep)
    patches = np.unique(np.asarray(cells["patch"], np.int64)[outside]) if "patch" in cells else []
    on = ", ".join(names[p] for p in patches[:3]) + (f" and {len(patches) - 3} more" if len(patches) > 3 else "")
    where = ", ".join(f"{name} {_range(centres[outside, i])}" for i, name in enumerate("xyz"))
    return (f"not in this view: {count}{share}" + (f" on {on}" if on else "") + f" at {where} {unit}"
            " (red in the overview)")


def add_overview(pv, plotter, wall, focus: np.ndarray, marks: np.ndarray, direction, up) -> None:
    """The whole ``wall`` (display units) seen from ``direction``, small, at OVERVIEW_VIEWPORT: the zoomed box
    ``focus`` (3, 2) as a black outline and ``marks`` (M, 3), the faces with a deposit outside it, in red."""
    from vtkmodules.vtkRenderingCore import vtkLightKit, vtkRenderer

    inset = vtkRenderer()
    # lit as the main view is: a bare renderer's headlight leaves the walls seen at a grazing angle black
    vtkLightKit().AddLightsToRenderer(inset)
    inset.SetAutomaticLightCreation(False)
    inset.SetViewport(*OVERVIEW_VIEWPORT)
    inset.SetBackground(*OVERVIEW_BACKGROUND)
    actors = [plotter.add_mesh(wall, color="#c8c8c8", culling="back"),
              plotter.add_mesh(pv.Box(bounds=focus.ravel()), style="wireframe", color="black", line_width=2.0),
              plotter.add_mesh(pv.PolyData(np.asarray(marks, float)), color=OUTSIDE_MARK, point_size=7.0)]
    for actor in actors:  # drawn by the overview's renderer, not the main one
        plotter.remove_actor(actor, render=False)
        inset.AddActor(actor)
    plotter.ren_win.AddRenderer(inset)
    camera = inset.GetActiveCamera()
    centre = np.asarray(wall.center, float)
    camera.SetFocalPoint(*centre)
    camera.SetPosition(*(centre + np.asarray(direction, float) * float(np.ptp(np.asarray(wall.points), axis=0).max())))
    camera.SetViewUp(*np.asarray(up, float))
    inset.ResetCamera()
    camera.Zoom(1.15)
    x0, _, x1, y1 = OVERVIEW_VIEWPORT
    plotter.add_text("whole wall: black box = this view,\nred = outside it", position=(x0, y1 + 0.008),
                     viewport=True, font_size=9, color="#333333")
