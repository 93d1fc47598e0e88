"""A sparse deposit on a large 3-D wall is drawn in patches, not specks (coupling/pictures/patches.py): the rule
and its arithmetic, and the picture of the hot squareBend tutorial's duct."""

import numpy as np
import pytest

from coupling.pictures.patches import PATCH_PX, SPECK_PX, speck_patches


def plate(n=40, size=1.0):
    """n x n faces of a unit plate z = 0 facing +z, and the floor of a second one facing -z at the same place."""
    g = (np.arange(n) + 0.5) * size / n
    x, y = np.meshgrid(g, g, indexing="ij")
    centres = np.column_stack([x.ravel(), y.ravel(), np.zeros(n * n)])
    return centres, np.tile([0.0, 0.0, 1.0], (n * n, 1)), np.full(n * n, (size / n) ** 2)


def test_large_faces_are_drawn_as_they_are():
    centres, normals, areas = plate()
    values = np.zeros(len(areas))
    values[7] = 1.0
    px = 1.01 * SPECK_PX * 40  # each face a little over SPECK_PX wide
    assert speck_patches(centres, normals, areas, values, px) is None


@pytest.mark.parametrize("share, patched", [(0.3, True), (0.6, False), (1.0, False)])
def test_a_dense_deposit_on_fine_faces_is_drawn_as_it_is(share, patched):
    """Faces 2 px wide: a deposit on at most DENSE_SHARE of them is specks and goes to patches; on more, the coloured
    faces make a surface and are drawn as they are (a 100 000-grain run on OpenFOAM's TJunction covered nearly
    every face and was drawn in patches as a "sparse deposit")."""
    from coupling.pictures.patches import DENSE_SHARE

    assert 0.3 < DENSE_SHARE <= 0.6
    centres, normals, areas = plate()
    rng = np.random.default_rng(4)
    values = np.where(rng.random(len(areas)) < share, 1.0, 0.0)
    assert (speck_patches(centres, normals, areas, values, 2.0 * 40) is not None) == patched


def test_specks_become_patches_that_keep_the_mass():
    """Faces 2 px wide, patches of PATCH_PX: each face shows its patch's area-weighted mean; the mass over the
    patched faces (value x area) is the mass that stuck; patches without a deposit stay 'no deposit'."""
    centres, normals, areas = plate()
    values = np.zeros(len(areas))
    rng = np.random.default_rng(2)
    hit = rng.choice(len(areas), 25, replace=False)
    values[hit] = rng.uniform(1.0, 5.0, 25)
    px = 2.0 * 40  # 2 px per face
    out, side = speck_patches(centres, normals, areas, values, px)
    assert side == pytest.approx(PATCH_PX / px)
    shown = np.isfinite(out)
    assert np.nansum(out * areas) == pytest.approx(np.sum(values * areas), rel=1e-12)
    assert shown[hit].all() and 25 < shown.sum() < len(areas)
    for f in hit:  # a patch: the faces in the same cube
        same = np.all(np.floor(centres / side) == np.floor(centres[f] / side), axis=1)
        assert np.allclose(out[same], np.sum(values[same] * areas[same]) / np.sum(areas[same]))


def test_walls_meeting_at_an_edge_stay_apart():
    """Two faces in one cube, one facing +z (the deposit) and one facing +y (none): the +y face stays empty."""
    centres = np.array([[0.1, 0.1, 0.0], [0.1, 0.0, 0.1]])
    normals = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
    areas = np.full(2, 1e-4)
    out, _ = speck_patches(centres, normals, areas, np.array([1.0, 0.0]), 100.0)  # faces 1 px, cube 0.12
    assert out[0] == pytest.approx(1.0) and np.isnan(out[1])


def test_a_long_duct_with_a_few_stuck_particles_is_drawn_in_patches(tmp_path, monkeypatch):
    """A 2 m duct of 5 mm faces drawn whole (~1.5 px per face) with 30 stuck faces: render_map draws patches
    (the picture's notes say so) and the picture has colour."""
    import coupling.pictures.render as render

    from .test_duct_path import straight_duct
    from .test_pictures import colours_in

    dep, boundary = straight_duct(length=2.0, side=0.2, n=40, m=400)
    area = np.asarray(dep.compute_cell_sizes()["Area"])
    mass = np.zeros(dep.n_cells)
    mass[np.random.default_rng(1).choice(dep.n_cells, 30, replace=False)] = 1e-9
    dep.cell_data["area"], dep.cell_data["stuck_mass"] = area, mass
    dep.cell_data["stuck"] = (mass > 0).astype(int)
    dep.field_data["thin_axis"] = np.array([-1])
    used = []
    real = render.speck_patches
    monkeypatch.setattr(render, "speck_patches", lambda *a: used.append(real(*a)) or used[-1])
    render.render_map(dep, tmp_path / "map.png", boundary=boundary)
    assert used and used[0] is not None
    assert colours_in(tmp_path / "map.png") > 50


def test_a_few_grains_on_a_body_of_fine_faces_get_a_dot_each(tmp_path, monkeypatch):
    """A ball of ~25 000 faces (~8 mm) seen whole with 12 faces of deposit on its upstream side: the patches
    hold only the faces that face their way, and the deposit was a few dark specks (OpenFOAM's motorBike
    tutorial, 14 grains on the bike). Each such face gets a dot DOT_PX wide in its own colour instead, lifted off
    the wall by the dot's radius, and keeps its value; the picture then shows the deposit's colour."""
    import pyvista as pv
    from matplotlib.image import imread

    import coupling.pictures.render as render

    from .test_pictures import make_map

    ball = pv.Sphere(radius=0.2, theta_resolution=160, phi_resolution=80).triangulate()
    polys = ball.faces.reshape(-1, 4)[:, 1:]
    centres = np.asarray(ball.cell_centers().points)
    deposit = np.zeros(len(polys))
    upstream = np.flatnonzero((centres[:, 0] < -0.15) & (np.abs(centres[:, 2]) < 0.1))
    deposit[np.random.default_rng(4).choice(upstream, 12, replace=False)] = 1e-6
    dep = make_map(ball.points, polys, deposit)
    dep.field_data["thin_axis"] = np.array([-1])
    seen = []
    real = render._patched
    monkeypatch.setattr(render, "_patched", lambda *a: seen.append(real(*a)) or seen[-1])

    def deposit_pixels(png):  # the one deposit colour (the colour bar's top), above the colour bar
        image = imread(png)[..., :3]
        top = np.array(render._colormap()(1.0)[:3])
        return int((np.abs(image[: int(0.75 * len(image))] - top).max(axis=2) < 0.12).sum())

    render.render_map(dep, tmp_path / "dots.png")
    points, values = seen[0][2]
    assert len(values) == 12 and np.all(values == 1e-6)
    lift = np.linalg.norm(points - centres[deposit > 0] / 1e-3, axis=1)  # display units: mm
    assert np.ptp(lift) < 1e-6 * lift.max() and lift.max() > 0
    monkeypatch.setattr(render, "MAX_DOTS", 0)
    render.render_map(dep, tmp_path / "patches.png")
    assert deposit_pixels(tmp_path / "dots.png") > 3 * max(deposit_pixels(tmp_path / "patches.png"), 10)
