"""The unrolled map of a duct of revolution (coupling/pictures/unwrapped.py): which walls are ducts, and where
each face lands in (distance along the axis, angle about it), against the closed form of synthetic pipes."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from coupling.pictures.mapdata import polygon_geometry
from coupling.pictures.unwrapped import duct_of_revolution, unrolled_polygons
from tests.coupling.test_pictures import bend, colours_in, cylinder, make_map, plate

ROOT = Path(__file__).resolve().parents[2]


def rotation_to(axis):
    """A rotation taking +x onto ``axis`` (columns: the images of x, y, z)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    helper = np.array([0.0, 0.0, 1.0]) if abs(a[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    b = np.cross(helper, a)
    b /= np.linalg.norm(b)
    return np.column_stack([a, b, np.cross(a, b)]) if abs(a[0]) < 1.0 - 1e-12 else np.eye(3) * np.sign(a[0])


def pipe(radius=0.05, length=0.4, n_theta=36, n_x=20, from_deg=0.0, to_deg=360.0, cone=0.0, inward=True,
         axis=(1.0, 0.0, 0.0), centre=(0.0, 0.0, 0.0), flow=None, deposit=None):
    """A pipe (or cone: radius grows by ``cone`` per metre) about ``axis`` through ``centre``, from angle
    ``from_deg`` to ``to_deg`` about +x from +y before the rotation; faces into the fluid (toward the axis when
    ``inward``). ``deposit(x, theta_deg)`` per area at the face centres; default 1e-3 on one patch."""
    full = np.isclose(to_deg - from_deg, 360.0)
    theta = np.radians(np.linspace(from_deg, to_deg, n_theta, endpoint=not full))
    x = np.linspace(0.0, length, n_x)
    t, xx = np.meshgrid(theta, x)
    r = radius + cone * xx
    local = np.column_stack([xx.ravel(), (r * np.cos(t)).ravel(), (r * np.sin(t)).ravel()])
    rot = rotation_to(axis)
    points = local @ rot.T + np.asarray(centre, float)
    polys = []
    for j in range(n_x - 1):
        for i in range(n_theta if full else n_theta - 1):
            a, b = j * n_theta + i, j * n_theta + (i + 1) % n_theta
            polys.append([a, b, b + n_theta, a + n_theta])
    polys = np.array(polys)
    offsets = np.arange(len(polys) + 1) * 4
    centres, normals, _ = polygon_geometry(points, offsets, polys.ravel())
    outward = ((centres - np.asarray(centre)) @ rot)[:, 1:]
    facing_out = (normals @ rot)[:, 1:] * outward
    flip = (facing_out.sum(axis=1) > 0) == inward
    polys[flip] = polys[flip][:, ::-1]
    lc = (centres - np.asarray(centre)) @ rot
    values = deposit(lc[:, 0], np.degrees(np.arctan2(lc[:, 2], lc[:, 1]))) if deposit else np.full(len(polys), 1e-3)
    return make_map(points, polys, values, flow=flow if flow is not None else rot[:, 0])


@pytest.mark.parametrize("axis", [(1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.3, 0.5, 0.8)])
def test_pipe_axis_and_centre_found(axis):
    a = np.asarray(axis) / np.linalg.norm(axis)
    centre = np.array([0.2, -0.1, 0.05])
    duct = duct_of_revolution(pipe(axis=a, centre=centre), flow=a)
    assert duct is not None
    assert np.allclose(duct.axis, a, atol=1e-9)
    offset = centre - (centre @ a) * a  # the axis point nearest the origin
    assert np.allclose(duct.centre, offset, atol=1e-9)
    assert np.allclose(duct.radius, 0.05 * np.cos(np.pi / 36), rtol=1e-9)  # face centres: the chords' middles
    assert duct.rms < 1e-9


def test_cone_and_sector_are_ducts_bodies_and_flat_walls_are_not():
    assert duct_of_revolution(pipe(cone=0.2)) is not None           # a diffuser
    assert duct_of_revolution(pipe(from_deg=45, to_deg=135, n_theta=10)) is not None  # a periodic sector
    assert duct_of_revolution(pipe(inward=False)) is None            # a hub: the 3-D picture sees it
    assert duct_of_revolution(cylinder()) is None                     # a body in the flow, seen from outside
    assert duct_of_revolution(bend()) is None                         # a square bend: flat floor, convex inner wall
    assert duct_of_revolution(plate()) is None


def test_flow_orients_the_axis_and_the_angle_is_right_handed_about_it():
    duct = duct_of_revolution(pipe(), flow=np.array([-1.0, 0.0, 0.0]))
    assert np.allclose(duct.axis, [-1.0, 0.0, 0.0])
    assert np.allclose(duct.e1, [0.0, 1.0, 0.0]) and np.allclose(duct.e2, [0.0, 0.0, -1.0])
    duct = duct_of_revolution(pipe(), flow=np.array([1.0, 0.0, 0.0]))
    assert np.allclose(duct.e1, [0.0, 1.0, 0.0]) and np.allclose(duct.e2, [0.0, 0.0, 1.0])


def test_faces_land_at_their_axial_position_and_angle():
    """Every polygon's corners at (x, angle about +x from +y) of the pipe's own vertices, a sector of 45..135
    degrees keeps its range, and a full turn repeats across -180/180 the faces that straddle it."""
    dep = pipe(from_deg=45, to_deg=135, n_theta=10, n_x=5, length=0.4)
    duct = duct_of_revolution(dep)
    polys, faces, shown, full = unrolled_polygons(dep, duct)
    assert not full and shown == pytest.approx((45.0, 135.0))
    assert len(polys) == dep.n_cells and np.array_equal(faces, np.arange(dep.n_cells))
    corners = np.concatenate(polys)
    assert np.allclose(np.unique(np.round(corners[:, 0], 9)), np.linspace(0, 0.4, 5))
    assert np.allclose(np.unique(np.round(corners[:, 1], 9)), np.linspace(45, 135, 10))

    dep = pipe(n_theta=36, from_deg=5.0, to_deg=365.0)  # vertices at 5, 15, ..., 175, -175, ...: a face across 180
    polys, faces, shown, full = unrolled_polygons(dep, duct_of_revolution(dep))
    assert full and shown == (-180.0, 180.0)
    twice = np.bincount(faces, minlength=dep.n_cells)
    assert set(twice) == {1, 2} and (twice == 2).sum() == dep.n_cells // 36  # one column of faces
    for p in polys:
        assert np.ptp(p[:, 1]) == pytest.approx(10.0)  # no polygon jumps across the cut


def test_axial_position_is_the_coordinate_or_the_distance_from_the_upstream_end():
    """Along a coordinate axis the polygons carry the vertices' own coordinate whichever way the flow runs (a
    pipe from x = 0.1 to 0.5 with the flow toward -x: x from 0.1 to 0.5, drawn falling to the right); along an
    oblique axis, the distance along it from the wall's upstream end (0 to the length)."""
    for flow in ((1.0, 0.0, 0.0), (-1.0, 0.0, 0.0)):
        dep = pipe(n_x=5, length=0.4, centre=(0.1, 0.0, 0.0), flow=flow)
        polys, _, _, _ = unrolled_polygons(dep, duct_of_revolution(dep, np.array(flow)))
        assert np.allclose(np.unique(np.round(np.concatenate(polys)[:, 0], 9)), np.linspace(0.1, 0.5, 5))
    a = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
    dep = pipe(n_x=5, length=0.4, axis=a, centre=(0.2, -0.1, 0.05), flow=-a)
    polys, _, _, _ = unrolled_polygons(dep, duct_of_revolution(dep, -a))
    assert np.allclose(np.unique(np.round(np.concatenate(polys)[:, 0], 9)), np.linspace(0.0, 0.4, 5))


def test_one_column_of_faces_is_a_sector_not_a_turn():
    """A 5-degree wedge, one face across (OpenFOAM's axisymmetric mesh): a sector of 87.5..92.5 degrees with
    ticks every degree, not a full turn with the faces as a line across it."""
    from coupling.pictures.unwrapped import _angle_ticks

    dep = pipe(from_deg=87.5, to_deg=92.5, n_theta=2)
    polys, faces, shown, full = unrolled_polygons(dep, duct_of_revolution(dep))
    assert not full and shown == pytest.approx((87.5, 92.5)) and len(polys) == dep.n_cells
    assert np.allclose(_angle_ticks(*shown), [88.0, 89.0, 90.0, 91.0, 92.0])


def test_sector_across_the_cut_is_kept_whole():
    """A sector from 150 to 240 degrees (across 180) is one range, not two pieces at the ends of -180..180."""
    dep = pipe(from_deg=150, to_deg=240, n_theta=10)
    polys, _, shown, full = unrolled_polygons(dep, duct_of_revolution(dep))
    assert not full and shown[1] - shown[0] == pytest.approx(90.0)
    assert shown == pytest.approx((150.0, 240.0)) or shown == pytest.approx((-210.0, -120.0))


def test_pipe_map_is_drawn_unrolled_without_vtk(tmp_path):
    """render_map of a pipe's deposit: the unrolled picture (matplotlib only), with the deposit's colours."""
    code = (
        "import sys\n"
        "from tests.coupling.test_unwrapped import pipe\n"
        "from coupling.pictures.render import render_map\n"
        "dep = pipe(deposit=lambda x, t: 1e-3 * (x < 0.1) + 1e-7 * (t > 0))\n"
        "render_map(dep, sys.argv[1])\n"
        "print(sorted(m for m in ('pyvista.plotting', 'vtkmodules.vtkRenderingCore') if m in sys.modules))\n")
    png = tmp_path / "pipe.png"
    run = subprocess.run([sys.executable, "-c", code, str(png)], capture_output=True, text=True, cwd=ROOT,
                         timeout=300, env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip().splitlines()[-1] == "[]"
    assert colours_in(png) > 50


def test_duct_profile_is_the_circumferential_sum_along_the_axis(tmp_path):
    """wall_profiles of a pipe whose deposit grows along it: one row per axial column of faces, at the column's
    middle from the upstream end (the flow runs toward -x here, so the end at x = 0.4), the per-area deposit of
    the column, and the rows' areas adding up to the wall's."""
    from coupling.pictures.profiles import plot_profiles, wall_profiles

    dep = pipe(n_x=9, length=0.4, flow=(-1.0, 0.0, 0.0), deposit=lambda x, t: 1e-3 * (1.0 + x))
    (profile,) = wall_profiles(dep)
    assert profile.kind == "axial_distance" and profile.length == pytest.approx(0.4)
    middles = np.arange(8) * 0.05 + 0.025
    assert np.allclose(profile.s, middles)
    assert np.allclose(profile.columns["stuck_mass_per_area"], 1e-3 * (1.0 + 0.4 - middles))
    assert profile.columns["area"].sum() == pytest.approx(np.asarray(dep.cell_data["area"]).sum())
    plot_profiles(dep, tmp_path / "profile.png")
    assert (tmp_path / "profile.png").stat().st_size > 10_000
    assert (tmp_path / "deposition_profile.csv").read_text().count("axial_distance") == 8
