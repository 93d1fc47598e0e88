"""Distance along a duct from its inlet (coupling/pictures/duct_path.py), the coordinate of the deposition profile
of 3-D ducts that are not of revolution: exact in a straight duct, the centreline's length in the OpenFOAM
squareBend tutorial's bend (a mesh nobody here wrote), none for a body in the flow; and the profile picture."""

import json
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv

from coupling.pictures.duct_path import duct_path_distance, rim_counts
from coupling.pictures.mapdata import INLET, OUTLET, WALL, face_geometry
from coupling.pictures.profiles import plot_profiles, wall_profiles

from .conftest import hot_bend_scene


def grid(corner, du, dv, nu, nv):
    """Quads of the parallelogram corner + [0, 1] du + [0, 1] dv, nu x nv of them: (points, faces)."""
    u, v = np.meshgrid(np.linspace(0.0, 1.0, nu + 1), np.linspace(0.0, 1.0, nv + 1), indexing="ij")
    pts = np.asarray(corner) + u.reshape(-1, 1) * np.asarray(du) + v.reshape(-1, 1) * np.asarray(dv)
    idx = np.arange((nu + 1) * (nv + 1)).reshape(nu + 1, nv + 1)
    quads = np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], axis=-1).reshape(-1, 4)
    return pts, quads


def surface(parts):
    """PolyData of grids, duplicate points merged, with cell array 'part'."""
    pts, faces, part, base = [], [], [], 0
    for k, (p, q) in enumerate(parts):
        pts.append(p)
        faces.append(q + base)
        part += [k] * len(q)
        base += len(p)
    flat = np.hstack([np.full((sum(len(f) for f in faces), 1), 4), np.vstack(faces)]).ravel()
    s = pv.PolyData(np.vstack(pts), flat)
    s.cell_data["part"] = np.array(part)
    return s.clean()


def straight_duct(length=2.0, side=0.2, n=5, m=40, jitter=0.0):
    along = (length, 0, 0)
    walls = [grid((0, 0, 0), along, (0, 0, side), m, n), grid((0, side, 0), along, (0, 0, side), m, n),
             grid((0, 0, 0), along, (0, side, 0), m, n), grid((0, 0, side), along, (0, side, 0), m, n)]
    ends = [grid((0, 0, 0), (0, side, 0), (0, 0, side), n, n), grid((length, 0, 0), (0, side, 0), (0, 0, side), n, n)]
    boundary = surface(walls + ends)
    if jitter:  # move the interior wall points along the duct (the rims stay where the inlet and outlet are)
        rng = np.random.default_rng(4)
        x = boundary.points[:, 0]
        inner = (x > 1e-9) & (x < length - 1e-9)
        boundary.points[inner, 0] += rng.uniform(-jitter, jitter, inner.sum()) * length / m
    part = boundary.cell_data["part"]
    boundary.cell_data["patch_type"] = np.where(part == 4, INLET, np.where(part == 5, OUTLET, WALL))
    dep = boundary.extract_cells(np.flatnonzero(part < 4)).extract_surface(algorithm=None)
    dep.cell_data["patch"] = np.zeros(dep.n_cells, int)
    return dep, boundary


@pytest.mark.parametrize("jitter", [0.0, 0.3])
def test_straight_duct_distance_is_the_axial_coordinate(jitter):
    """phi = x / L is harmonic on the four flat walls, the path is the axis: every face's distance is its x
    (to round-off on a regular mesh; on the jittered one, faces 50 mm long moved by up to 15 mm, within
    2.5 mm)."""
    dep, boundary = straight_duct(jitter=jitter)
    distance, length = duct_path_distance(dep, boundary)
    x = face_geometry(dep)[0][:, 0]
    assert length == pytest.approx(2.0, abs=1e-9 if not jitter else 2e-3)
    np.testing.assert_allclose(distance, x, atol=1e-9 if not jitter else 2.5e-3)


def test_a_wall_touching_no_inlet_is_not_a_duct():
    dep, boundary = straight_duct()
    boundary.cell_data["patch_type"] = np.where(boundary.cell_data["patch_type"] == INLET, WALL,
                                                boundary.cell_data["patch_type"])
    assert duct_path_distance(dep, boundary) is None
    assert duct_path_distance(dep, None) is None


@pytest.fixture(scope="module")
def hot_run(tmp_path_factory):
    """The squareBend tutorial (compressible, coarse test copy): a scene's deposition map and boundary."""
    from coupling.run import run_scene
    from coupling.scene import load_scene

    out = tmp_path_factory.mktemp("hot")
    path = out / "scene.toml"
    path.write_text(hot_bend_scene(out / "run", diameters="[5e-6, 10e-6]", count=30))
    run_scene(load_scene(path), progress=None)
    return pv.read(out / "run" / "deposition.vtp"), pv.read(out / "run" / "boundary.vtp"), out


def test_squarebend_distance_follows_the_centreline(hot_run):
    """The tutorial's duct: a 50 mm inlet leg, a 180-degree bend of centreline radius 50 mm (inner 25, outer 75)
    and a 500 mm outlet leg, 707.1 mm along the centreline. The path's length is that within 1 %; every face's
    distance is its centreline distance within one face (the coarse copy's faces are 10 mm along the duct; on
    the tutorial's own mesh, 2.5 mm faces, the largest error was 6.9 mm and the 95th percentile 3.6 mm)."""
    dep, boundary, _ = hot_run
    distance, length = duct_path_distance(dep, boundary)
    assert np.isfinite(distance).all()
    assert length == pytest.approx(0.05 + 0.05 * np.pi + 0.5, rel=0.01)
    c = face_geometry(dep)[0]
    bend = c[:, 0] > 0
    angle = np.arctan2(c[:, 1], c[:, 0])  # +90 deg at the bend's entry, -90 at its exit
    expected = np.where(bend, 0.05 + 0.05 * (np.pi / 2 - angle),
                        np.where(c[:, 1] > 0, 0.05 + c[:, 0], 0.05 + 0.05 * np.pi - c[:, 0]))
    assert np.abs(distance - expected).max() < 0.0101


def test_profile_along_the_duct(hot_run):
    """deposition_profile.png/.csv along the duct; its rows' areas add up to the wall's; every stuck particle is
    in a row."""
    import csv

    dep, boundary, out = hot_run
    profiles = plot_profiles(dep, out / "profile.png", boundary=boundary)
    assert [p.kind for p in profiles] == ["duct_distance"]
    p = profiles[0]
    assert p.columns["area"].sum() == pytest.approx(np.asarray(dep.cell_data["area"]).sum(), rel=1e-12)
    assert p.columns["stuck"].sum() == np.asarray(dep.cell_data["stuck"]).sum() > 0
    assert (out / "profile.png").stat().st_size > 10_000
    rows = list(csv.DictReader((out / "deposition_profile.csv").open()))
    assert {r["kind"] for r in rows} == {"duct_distance"} and len(rows) == len(p.s)
    assert wall_profiles(dep) == []  # without the boundary surface: no inlet or outlet known, no duct profile


def test_a_branching_duct_gets_no_duct_profile(tmp_path):
    """OpenFOAM's TJunction tutorial (tests/data/openfoam_tjunction: one inlet leg, two outlet legs): the level
    sets in the two legs are a ring in each, their centroid between the legs, so one distance along the duct would
    place the legs' faces up to 200 mm short of where they are (0-211 mm for a 410 mm path); the two outlet rims
    are found and the walls get no duct profile, while the run's map and capture curve are drawn as usual."""
    from coupling.run import run_scene
    from coupling.scene import load_scene

    case = Path(__file__).resolve().parents[1] / "data" / "openfoam_tjunction"
    path = tmp_path / "tj.toml"
    path.write_text(f"""[flow]
file = "{case.as_posix()}"
[boundaries]
walls = ["defaultFaces"]
inlets = ["inlet"]
outlets = ["outlet1", "outlet2"]
[particles]
material = "quartz"
diameters = [20e-6]
count = 30
injection = {{ patch = "inlet" }}
velocity = "fluid"
[wall]
model = "stick"
[numerics]
max_time = 1.0
[output]
directory = "{(tmp_path / 'run').as_posix()}"
""")
    run_scene(load_scene(path), progress=None)
    out = tmp_path / "run"
    dep, boundary = pv.read(out / "deposition.vtp"), pv.read(out / "boundary.vtp")
    assert np.asarray(dep.cell_data["stuck"]).sum() > 0
    assert duct_path_distance(dep, boundary) is None
    assert wall_profiles(dep, boundary) == []
    assert not (out / "deposition_profile.png").exists()
    assert (out / "deposition.png").exists() and (out / "capture_efficiency.png").exists()
    assert rim_counts(dep, boundary) == (1, 2)
    summary = json.loads((out / "summary.json").read_text())
    assert any(n.startswith("no deposition_profile.png: the walls run from 1 inlet rim(s) to 2 outlet rim(s)")
               for n in summary["notes"])


def annular_duct(length=2.0, r_hub=0.5, r_casing=1.0, n_around=48, m=40, n_radial=4, sector_deg=360.0):
    """The hub and casing of an annular duct along x (a full turn, or a sector with flat sides as walls of no
    interest here), its annular inlet at x = 0 and outlet at x = length: (map of hub + casing, boundary)."""
    closed = sector_deg >= 360.0
    n_th = n_around if closed else n_around + 1  # a full turn: the last column is the first (no crack)
    th = np.radians(np.arange(n_th) * sector_deg / n_around)
    x = np.linspace(0.0, length, m + 1)

    def quads(rows):
        idx = np.arange(rows * n_th).reshape(rows, n_th)
        nxt = np.roll(idx, -1, axis=1) if closed else idx[:, 1:]
        idx = idx if closed else idx[:, :-1]
        return np.stack([idx[:-1], idx[1:], nxt[1:], nxt[:-1]], axis=-1).reshape(-1, 4)

    parts = []
    for r in (r_hub, r_casing):
        X, T = np.meshgrid(x, th, indexing="ij")
        parts.append((np.column_stack([X.ravel(), r * np.cos(T.ravel()), r * np.sin(T.ravel())]), quads(m + 1)))
    radii = np.linspace(r_hub, r_casing, n_radial + 1)
    for x0 in (0.0, length):
        R, T = np.meshgrid(radii, th, indexing="ij")
        parts.append((np.column_stack([np.full(R.size, x0), (R * np.cos(T)).ravel(), (R * np.sin(T)).ravel()]),
                      quads(n_radial + 1)))
    boundary = surface(parts)
    part = boundary.cell_data["part"]
    boundary.cell_data["patch_type"] = np.where(part == 2, INLET, np.where(part == 3, OUTLET, WALL))
    dep = boundary.extract_cells(np.flatnonzero(part < 2)).extract_surface(algorithm=None)
    dep.cell_data["patch"] = np.asarray(dep.cell_data["part"])
    return dep, boundary


@pytest.mark.parametrize("sector_deg", [360.0, 90.0])
def test_annular_duct_distance_is_the_axial_coordinate(sector_deg):
    """A hub and a casing between one annular inlet and one outlet (the SRFSimpleFoam mixer tutorial's sector,
    which drew no profile, "2 inlet rim(s) to 2 outlet rim(s)"): one duct, each face's distance its x, to
    round-off on this regular mesh (phi = x / L is harmonic on both cylinders)."""
    dep, boundary = annular_duct(sector_deg=sector_deg)
    assert rim_counts(dep, boundary) == (2, 2)
    distance, length = duct_path_distance(dep, boundary)
    np.testing.assert_allclose(distance, face_geometry(dep)[0][:, 0], atol=1e-9)
    assert length == pytest.approx(2.0, abs=1e-9)


def test_two_ducts_side_by_side_are_not_an_annulus():
    """Two straight ducts beside each other also have a wall part with one rim at each end apiece, but two
    inlets and two outlets: no one distance along them."""
    a, ba = straight_duct()
    b, bb = straight_duct()
    for s in (b, bb):
        s.points[:, 1] += 1.0
    dep = a.merge(b).extract_surface(algorithm=None)
    dep.cell_data["patch"] = np.zeros(dep.n_cells, int)
    boundary = ba.merge(bb).extract_surface(algorithm=None)
    assert rim_counts(dep, boundary) == (2, 2)
    assert duct_path_distance(dep, boundary) is None
