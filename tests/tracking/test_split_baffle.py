"""A baffle split into two patches (OpenFOAM's ``createBaffles`` + ``mergeOrSplitBaffles -split``: its points
duplicated, a patch on each side, annularThermalMixer's rotor and stator blades): each side's boundary faces go to
the patch on that side (tracking.flow._twin_faces, _side_of_twins).  Matched by the points they coincide with,
both patches found the same side: one got every face, the other none, and the faces behind were in no patch."""

import numpy as np
import pytest
import pyvista as pv

from tracking import FlowField
from tracking.mesh import VolumeMesh


def two_blocks(warp=0.0):
    """Two 4x3x3 blocks of hexahedra meeting at x = 1 with their own points there (a split baffle); ``warp``
    moves the points across x by a smooth field of that amplitude, the same for both copies of a point."""
    blocks = []
    for x0 in (0.0, 1.0):
        g = pv.ImageData(dimensions=(5, 4, 4), spacing=(0.25, 1 / 3, 1 / 3), origin=(x0, 0.0, 0.0))
        g = g.cast_to_unstructured_grid()
        x, y, z = g.points.T
        g.points = np.column_stack([x, y + warp * np.sin(13 * x + 7 * z), z + warp * np.sin(11 * x + 5 * y)])
        blocks.append(g)
    grid = blocks[0].merge(blocks[1], merge_points=False)
    grid.point_data["U"] = np.tile([1.0, 0.0, 0.0], (grid.n_points, 1))
    surfaces = {}
    for name, block, side in (("left_side", blocks[0], 1.0), ("right_side", blocks[1], 1.0)):
        s = block.extract_surface(algorithm="dataset_surface")  # outward polygons, as OpenFOAM's patches
        at = np.isclose(s.cell_centers().points[:, 0], side)
        surfaces[name] = s.extract_cells(np.flatnonzero(at)).extract_surface(algorithm="dataset_surface")
    outer = grid.extract_surface(algorithm="dataset_surface")
    keep = ~np.isclose(outer.cell_centers().points[:, 0], 1.0)
    surfaces["walls"] = outer.extract_cells(np.flatnonzero(keep)).extract_surface(algorithm="dataset_surface")
    return grid, surfaces


@pytest.mark.parametrize("flip", [False, True])
def test_each_side_of_a_split_baffle_is_its_own_patch(flip):
    grid, surfaces = two_blocks()
    if flip:  # a surface of the other vertex order still leaves each side one patch
        surfaces["right_side"] = surfaces["right_side"].flip_faces()
    flow = FlowField(VolumeMesh.from_pyvista(grid), velocity="U", patch_surfaces=surfaces)
    tm = flow.mesh
    assert not flow.uncovered
    on = np.flatnonzero(np.isclose(tm.face_centre[:, 0], 1.0))
    assert len(on) == 2 * 9  # 3 x 3 quads on each side
    names = np.array(flow.patch_names)[flow.face_patch[on]]
    into_left = tm.face_normal[on, 0] < 0.0  # the fluid of the left block is at x < 1
    assert sorted(np.unique(names, return_counts=True)[1]) == [9, 9]
    if not flip:
        assert np.all(names[into_left] == "left_side") and np.all(names[~into_left] == "right_side")
    assert np.all(flow.face_patch[np.setdiff1d(np.arange(len(tm.face_centre)), on)]
                  == flow.patch_names.index("walls"))


def test_the_faces_beside_a_split_baffle_find_their_patch():
    """The wall faces of the second block that touch the baffle use its second copy of the baffle's points: they
    are matched by the first point at each place like the surface's.  The quads are warped (0.01 across 0.25 x
    0.33 faces), so the geometric fallback (1e-4 sqrt(area)) cannot find them: on the old code these 12 faces
    were in no patch (annularThermalMixer: 34 corner faces of its outer wall and shaft)."""
    grid, surfaces = two_blocks(warp=0.01)
    flow = FlowField(VolumeMesh.from_pyvista(grid), velocity="U", patch_surfaces=surfaces)
    tm = flow.mesh
    assert not flow.uncovered
    on = np.isclose(tm.face_centre[:, 0], 1.0)
    walls = flow.patch_names.index("walls")
    assert np.count_nonzero(flow.face_patch == walls) == len(tm.face_centre) - 18
    assert np.all(flow.face_patch[~on] == walls)
