"""Pictures of a run (coupling.pictures) on synthetic deposition maps built here: the camera is never
edge-on, profiles put the stagnation point at 0° and arc length from the upstream end, the Wilson interval
matches hand values, and renders are written headless without VTK's X-server warning."""

import csv
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv

from bouncestick_cli import main
from coupling.pictures.capture import plot_capture_efficiency, wilson_interval
from coupling.pictures.figure import decade_scale, scaled_label
from coupling.pictures.mapdata import face_geometry, polygon_geometry, polygons, thin_axis
from coupling.pictures.overview import outside_note
from coupling.pictures.profiles import plot_profiles, wall_profiles
from coupling.pictures.render import _clipped, _focus_box, _view, render_map, use_log_scale
from coupling.pictures.view import choose_view, projected_fraction

ROOT = Path(__file__).resolve().parents[2]


# ---- synthetic maps: polygons with normals (right-hand rule) into the fluid -------------------------------

def make_map(points, polys, deposit, patch=None, names=("wall",), flow=(1.0, 0.0, 0.0), thin=-1, injected=1000):
    """A deposition map of the contract: per-face deposit per area [kg/m^2] gives stuck mass and counts."""
    points = np.asarray(points, float)
    polys = [np.asarray(p, np.int64) for p in polys]
    offsets = np.concatenate([[0], np.cumsum([len(p) for p in polys])])
    _, _, area = polygon_geometry(points, offsets, np.concatenate(polys))
    dep = pv.PolyData(points, faces=np.concatenate([np.r_[len(p), p] for p in polys]))
    per_area = np.asarray(deposit, float) * np.ones(len(polys))
    stuck = np.round(per_area / max(per_area.max(), 1e-300) * 20).astype(np.int64)
    dep.cell_data["area"] = area
    dep.cell_data["impacts"] = 2 * stuck + 1
    dep.cell_data["stuck"] = stuck
    dep.cell_data["stuck_mass"] = per_area * area
    dep.cell_data["stuck_mass_per_area"] = per_area
    dep.cell_data["patch"] = np.zeros(len(polys), np.int64) if patch is None else np.asarray(patch, np.int64)
    dep.field_data["patch_names"] = np.array(names, dtype=str)
    dep.field_data["flow_direction"] = np.asarray(flow, float) / np.linalg.norm(flow)
    dep.field_data["thin_axis"] = np.array([thin])
    dep.field_data["injected"] = np.array([max(injected, int(stuck.sum()))])
    dep.field_data["stuck_total"] = np.array([int(stuck.sum())])
    return dep


def grid_quads(nu, nv, outward=True):
    """Quads of an nu x nv vertex grid (u fastest); ``outward`` flips the vertex order."""
    quads = []
    for j in range(nv - 1):
        for i in range(nu - 1):
            a, b, c, d = j * nu + i, j * nu + i + 1, (j + 1) * nu + i + 1, (j + 1) * nu + i
            quads.append([a, b, c, d] if outward else [a, d, c, b])
    return quads


def plate(n=12, size=0.01):
    """A square plate in z = 0 facing +z, a Gaussian deposit in its middle."""
    x, y = np.meshgrid(np.linspace(0, size, n), np.linspace(0, size, n))
    points = np.column_stack([x.ravel(), y.ravel(), np.zeros(n * n)])
    quads = grid_quads(n, n)
    centres = points[np.array(quads)].mean(axis=1)
    deposit = 1e-3 * np.exp(-(((centres[:, :2] - size / 2) / (0.2 * size)) ** 2).sum(axis=1))
    return make_map(points, quads, deposit, flow=(0.0, 1.0, -1.0))


def cylinder(radius=5e-3, length=20e-3, n_theta=48, n_z=6, triangles=False, flow=(1.0, 0.0, 0.0), thin=-1,
             deposit="front", close=True):
    """A cylinder about z facing outward (flow outside); deposit ~ max(0, -n.flow)^2 on the upstream face."""
    theta = np.linspace(0, 2 * np.pi, n_theta, endpoint=False)
    z = np.linspace(0, length, n_z)
    t, zz = np.meshgrid(theta, z)
    points = np.column_stack([radius * np.cos(t).ravel(), radius * np.sin(t).ravel(), zz.ravel()])
    polys = []
    for j in range(n_z - 1):
        for i in range(n_theta if close else n_theta - 1):
            a, b = j * n_theta + i, j * n_theta + (i + 1) % n_theta
            c, d = b + n_theta, a + n_theta
            polys += [[a, b, c], [a, c, d]] if triangles else [[a, b, c, d]]
    f = np.asarray(flow, float) / np.linalg.norm(flow)
    centres = points[np.array([p[:3] for p in polys])].mean(axis=1)
    normals = centres * np.array([1.0, 1.0, 0.0])
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    front = np.maximum(0.0, -(normals @ f)) ** 2
    dep = 1e-3 * (front if deposit == "front" else np.ones(len(polys)) if deposit == "all" else 0.0 * front)
    return make_map(points, polys, dep, flow=flow, thin=thin)


def bend(r_in=0.02, r_out=0.05, height=0.03, n_theta=24, n_z=6, n_r=6):
    """A 90° bend of a square duct about z: outer, inner, floor and ceiling walls (fluid inside); the deposit
    is on the outer wall, where inertia throws the particles."""
    theta = np.linspace(0, np.pi / 2, n_theta)
    z = np.linspace(0, height, n_z)
    r = np.linspace(r_in, r_out, n_r)
    points, polys, patch = [], [], []

    def add(xyz, quads, pid):
        base = sum(len(p) for p in points)
        points.append(xyz)
        polys.extend([[base + i for i in q] for q in quads])
        patch.extend([pid] * len(quads))

    for pid, radius, outward in ((0, r_out, False), (1, r_in, True)):  # outer faces in, inner faces out
        t, zz = np.meshgrid(theta, z)
        add(np.column_stack([radius * np.cos(t).ravel(), radius * np.sin(t).ravel(), zz.ravel()]),
            grid_quads(n_theta, n_z, outward), pid)
    for pid, level, up in ((2, 0.0, True), (3, height, False)):  # floor faces +z, ceiling faces -z
        rr, t = np.meshgrid(r, theta)
        add(np.column_stack([(rr * np.cos(t)).ravel(), (rr * np.sin(t)).ravel(), np.full(rr.size, level)]),
            grid_quads(n_r, n_theta, up), pid)
    points = np.concatenate(points)
    deposit = np.where(np.asarray(patch) == 0, 1e-3, 0.0)
    return make_map(points, polys, deposit, patch=patch, names=("outer", "inner", "floor", "ceiling"),
                    flow=(0.0, 1.0, 0.0))


def channel(length=0.1, height=0.02, thickness=1e-3, n=30, flow=(1.0, 0.0, 0.0), seed=0):
    """A 2-D channel (thin z): lower wall (faces +y) and upper wall (faces -y), uneven spacing, shuffled."""
    rng = np.random.default_rng(seed)
    x = np.sort(np.r_[0.0, rng.uniform(0, length, n - 2), length])
    points, polys, patch = [], [], []
    for pid, y, sign in ((0, 0.0, 1), (1, height, -1)):
        base = len(points)
        for xi in x:
            points += [[xi, y, 0.0], [xi, y, thickness]]
        for i in range(n - 1):
            lo0, hi0, lo1, hi1 = base + 2 * i, base + 2 * i + 1, base + 2 * i + 2, base + 2 * i + 3
            polys.append([lo0, hi0, hi1, lo1] if sign > 0 else [lo0, lo1, hi1, hi0])
            patch.append(pid)
    order = rng.permutation(len(polys))
    deposit = np.linspace(1e-3, 1e-5, len(polys))
    return make_map(points, [polys[i] for i in order], deposit[order], patch=np.asarray(patch)[order],
                    names=("lowerWall", "upperWall"), flow=flow, thin=2)


def ellipse_ribbon(a=10e-3, b=3e-3, n=80, thickness=1e-3):
    """A 2-D elliptic body (thin z) facing outward, flow +x: a closed wall that is not a circle."""
    theta = np.linspace(0, 2 * np.pi, n, endpoint=False)
    points = np.concatenate([np.column_stack([a * np.cos(theta), b * np.sin(theta), np.full(n, z)])
                             for z in (0.0, thickness)])
    polys = [[i, (i + 1) % n, (i + 1) % n + n, i + n] for i in range(n)]
    return make_map(points, polys, np.full(n, 1e-4), thin=2)


def boundary_box(lo, hi, wall: pv.PolyData):
    """All boundary faces of a box around a wall: the wall (type 0), inlet x-min (1), outlet x-max (2), the
    four other sides symmetry (3)."""
    box = pv.Box(bounds=(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]))
    centres = box.cell_centers().points
    kind = np.where(np.isclose(centres[:, 0], lo[0]), 1, np.where(np.isclose(centres[:, 0], hi[0]), 2, 3))
    out = (box + pv.PolyData(wall.points, faces=wall.faces)).clean()
    out.cell_data["patch_type"] = np.r_[kind, np.zeros(wall.n_cells, int)]
    out.cell_data["patch"] = np.r_[kind, np.zeros(wall.n_cells, int)]
    return out


# ---- the camera -------------------------------------------------------------------------------------------

def view_fraction(dep):
    centres, normals, areas = face_geometry(dep)
    w = np.asarray(dep.cell_data["stuck_mass_per_area"])
    direction, up = choose_view(centres, normals, areas, w, dep.points,
                                prefer=-np.asarray(dep.field_data["flow_direction"]))
    assert np.isclose(np.linalg.norm(direction), 1.0) and np.isclose(np.linalg.norm(up), 1.0)
    assert abs(direction @ up) < 1e-9
    return projected_fraction(normals, areas, w, direction), direction


def test_view_plate_face_on_but_slightly_oblique():
    fraction, direction = view_fraction(plate())
    assert fraction > 0.9
    assert direction[2] < 0.999  # raised a little to show depth, never flat-on or edge-on


@pytest.mark.parametrize("triangles", [False, True])
def test_view_cylinder_front_deposit(triangles):
    fraction, direction = view_fraction(cylinder(triangles=triangles))
    assert fraction > 0.45
    assert direction[0] < -0.8  # from upstream: the deposit faces -flow


def test_view_cylinder_nothing_stuck_uses_geometry_from_upstream():
    dep = cylinder(deposit="none")
    centres, normals, areas = face_geometry(dep)
    direction, _ = choose_view(centres, normals, areas, np.zeros(dep.n_cells), dep.points,
                               prefer=-np.array([1.0, 0.0, 0.0]))
    assert projected_fraction(normals, areas, None, direction) > 0.9 / np.pi  # a cylinder shows 1/pi at best
    assert direction[0] < -0.8


def test_view_bend_outer_wall():
    fraction, direction = view_fraction(bend())
    assert fraction > 0.5
    assert direction[0] < 0 and direction[1] < 0  # from the bend's centre side, looking at the outer wall


# ---- profiles ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("flow_deg", [0.0, 30.0])
def test_profile_cylinder_ribbon_angle_from_stagnation(flow_deg):
    flow = (np.cos(np.radians(flow_deg)), np.sin(np.radians(flow_deg)), 0.0)
    dep = cylinder(n_theta=72, n_z=2, length=1e-3, flow=flow, thin=2)
    (profile,) = wall_profiles(dep)
    assert profile.kind == "angle" and np.isclose(profile.radius, 5e-3, rtol=1e-9)
    assert np.all(np.diff(profile.angle) > 0) and profile.angle.min() >= -180 and profile.angle.max() <= 180
    peak = profile.angle[np.argmax(profile.columns["stuck_mass_per_area"])]
    assert abs(peak) <= 2.5 + 1e-9  # the deposit peaks at the stagnation point (half a 5° face away at most)
    assert np.isclose(profile.columns["area"].sum(), dep.cell_data["area"].sum())
    assert np.isclose(profile.columns["stuck_mass"].sum(), dep.cell_data["stuck_mass"].sum())
    assert thin_axis(dep) == 2


def test_profile_channel_arc_length_from_upstream():
    dep = channel()
    profiles = wall_profiles(dep)
    assert sorted(p.patch for p in profiles) == ["lowerWall", "upperWall"]
    for p in profiles:
        assert p.kind == "arc_length" and np.isclose(p.length, 0.1)
        assert np.all(np.diff(p.s) > 0) and 0 < p.s[0] < p.s[-1] < 0.1
        assert p.columns["stuck_mass_per_area"][0] > p.columns["stuck_mass_per_area"][-1]  # 1e-3 at x = 0
    reverse = wall_profiles(channel(flow=(-1.0, 0.0, 0.0)))
    assert reverse[0].columns["stuck_mass_per_area"][0] < reverse[0].columns["stuck_mass_per_area"][-1]


def test_profile_closed_non_circle_signed_from_stagnation():
    (p,) = wall_profiles(ellipse_ribbon())
    assert p.kind == "signed_arc_length" and p.angle is None
    assert -p.length / 2 - 1e-12 <= p.s.min() < 0 < p.s.max() <= p.length / 2 + 1e-12
    assert np.abs(p.s).min() < p.length / 80  # the faces either side of the stagnation point are nearest 0
    side = np.sign(p.s)
    assert abs(side.sum()) <= 1  # as many faces on either side of the stagnation point (a symmetric body)


def test_profile_3d_cylinder_binned_by_angle():
    dep = cylinder(n_theta=36, n_z=8)
    (p,) = wall_profiles(dep)
    assert p.kind == "angle" and len(p.s) == 36
    assert np.isclose(p.columns["area"].sum(), dep.cell_data["area"].sum())
    assert abs(p.angle[np.argmax(p.columns["stuck_mass_per_area"])]) <= 5.0 + 1e-9
    assert wall_profiles(bend()) == []  # a duct bend has no natural line


def test_plot_profiles_png_and_csv(tmp_path):
    profiles = plot_profiles(channel(), tmp_path / "profile.png")
    assert (tmp_path / "profile.png").stat().st_size > 10_000
    rows = list(csv.DictReader((tmp_path / "deposition_profile.csv").open()))
    assert len(rows) == sum(len(p.s) for p in profiles)
    assert {"patch", "chain", "s_m", "angle_deg", "area_m2", "stuck_mass_kg", "impacts"} <= set(rows[0])


def test_a_faint_spike_does_not_flatten_the_bins(tmp_path, monkeypatch):
    """One face holding 100x the deposit of its neighbours (a single grain on a small face: angledDuct's inlet
    duct, 455 against bins of at most 45): the left axis shows the bold bins whole and the faint line up to
    FAINT_HEADROOM x the highest bin; the cut values are marked at the top and named in the legend. Without the
    spike nothing is cut and the axis shows every line."""
    import coupling.pictures.profiles as profiles

    figures = []
    monkeypatch.setattr(profiles, "save", lambda fig, path: figures.append(fig))
    dep = channel(n=2000)  # 40 bins of ~50 faces: the spike lifts its bin ~3x
    for spike in (False, True):
        if spike:
            i = int(np.argmax(dep.cell_data["stuck_mass_per_area"]))
            for name in ("stuck_mass_per_area", "stuck_mass"):
                values = np.asarray(dep.cell_data[name]).copy()
                values[i] *= 100.0
                dep.cell_data[name] = values
        plot_profiles(dep, tmp_path / "profile.png")
        ax = figures[-1].axes[0]
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        top = ax.get_ylim()[1]
        bold = max(float(np.nanmax(s.get_data()[0])) for s in ax.patches if hasattr(s, "get_data"))
        faint = max(float(np.nanmax(line.get_ydata())) for line in ax.get_lines())
        if not spike:
            assert faint <= top and not any("cut at the top" in x for x in labels)
        else:
            assert np.isclose(top, profiles.FAINT_HEADROOM * bold)
            assert faint > 5 * top  # without the cut the spike set the scale, the bins in its lowest fifth
            assert labels[3].startswith("stuck mass per area per wall face (triangles: cut at the top, up to ")
            assert len(labels) == 2 + 3  # no entry more: the legend's room is laid out before drawing


def test_one_stuck_particle_per_bin_reads_singular(tmp_path, monkeypatch):
    """The bins' legend entry counts "1 stuck particle per bin" (OpenFOAM's rotorDisk: 8 grains in 8 bins read "1
    stuck particles per bin"), and several walls or other counts keep the plural."""
    import coupling.pictures.profiles as profiles

    figures = []
    monkeypatch.setattr(profiles, "save", lambda fig, path: figures.append(fig))
    n = 400  # one open wall of n faces along x (a ribbon one cell thick in z)
    x = np.linspace(0.0, 0.1, n + 1)
    points = [[xi, 0.0, z] for xi in x for z in (0.0, 1e-3)]
    polys = [[2 * i, 2 * i + 1, 2 * i + 3, 2 * i + 2] for i in range(n)]
    dep = make_map(points, polys, np.full(n, 1e-6), thin=2)
    for stuck_total, word in ((8, "particle"), (40, "particles")):  # 8 bins at least
        stuck = np.zeros(dep.n_cells, np.int64)
        stuck[np.linspace(0, n - 1, stuck_total).astype(int)] = 1
        dep.cell_data["stuck"] = stuck
        dep.cell_data["stuck_mass"] = stuck * 1e-12
        dep.cell_data["stuck_mass_per_area"] = stuck * 1e-12 / np.asarray(dep.cell_data["area"])
        plot_profiles(dep, tmp_path / "profile.png")
        labels = [t.get_text() for t in figures[-1].axes[0].get_legend().get_texts()]
        bins = [x for x in labels if "even bins" in x]
        assert len(bins) == 1 and bins[0].endswith(f" stuck {word} per bin)"), bins


def test_the_bins_legend_says_each_figure_once():
    """profiles.bins_label: one bin count and one figure where the walls share them, the walls without a stuck
    particle left out of the figures (mixerVesselAMI2D: "in 8, 8, 8, 8 even bins (0, 0, 0, 0 stuck particles per
    bin)" with its 4 stuck grains on unbinned baffles)."""
    from coupling.pictures.profiles import bins_label

    assert bins_label([(8, 0.0)] * 4) == "in 8 even bins (no particle stuck on them)"
    assert bins_label([(8, 1.0), (8, 0.0)]) == "in 8 even bins (1 stuck particle per bin)"
    assert bins_label([(8, 2.5), (8, 2.5)]) == "in 8 even bins (2.5 stuck particles per bin)"
    assert bins_label([(8, 0.5), (12, 3.0)]) == "in 8, 12 even bins (0.5, 3 stuck particles per bin)"


def test_binned_profile_is_the_area_weighted_mean_of_its_faces():
    """The bold curve of a profile: even bins of the arc length, as many as give ~8 stuck particles each (8 to
    40), each the area-weighted mean of its faces (here the channel's faces of uneven length, so the mean of the
    faces' values is not it); a wall with fewer than twice as many faces as bins is drawn face by face."""
    from coupling.pictures.profiles import STUCK_PER_BIN, binned_profile

    dep = channel(n=400)
    p = wall_profiles(dep)[0]
    edges, binned = binned_profile(p, ["stuck_mass_per_area", "impacts_per_area"])
    stuck = p.columns["stuck"].sum()
    assert len(edges) - 1 == int(min(max(8, round(stuck / STUCK_PER_BIN)), 40))
    assert edges[0] == 0.0 and np.isclose(edges[-1], 0.1)
    which = np.clip(np.searchsorted(edges, p.s, side="right") - 1, 0, len(edges) - 2)
    for b in range(len(edges) - 1):
        rows = which == b
        area = p.columns["area"][rows]
        assert np.isclose(binned["stuck_mass_per_area"][b], p.columns["stuck_mass"][rows].sum() / area.sum())
        assert np.isclose(binned["impacts_per_area"][b], p.columns["impacts"][rows].sum() / area.sum())
    coarse = wall_profiles(channel(n=30))[0]  # 29 faces: 8 bins would be more than half of them
    assert binned_profile(coarse, ["stuck_mass_per_area"]) == (None, {})


def test_profile_legend_names_each_line_style_once_and_fits_the_figure(tmp_path, monkeypatch):
    """Two binned walls: the legend has a colour per wall and one entry per line style (bold: the left axis's
    field in bins, faint: per face, dashed: the right axis), no two entries drawn alike (a solid black "left"
    entry beside a bold black "bins" one read as two curves that the plot does not have), and it lies inside the
    figure (four columns of long labels ran off both sides)."""
    import coupling.pictures.profiles as profiles

    figures = []
    monkeypatch.setattr(profiles, "save", lambda fig, path: figures.append(fig))
    plot_profiles(channel(n=400), tmp_path / "profile.png")
    fig = figures[0]
    fig.canvas.draw()
    legend = fig.axes[0].get_legend()
    lines = legend.get_lines()
    looks = [(str(line.get_color()), line.get_linewidth(), line.get_linestyle(), line.get_alpha()) for line in lines]
    assert len(set(looks)) == len(looks) == 2 + 3
    labels = [t.get_text() for t in legend.get_texts()]
    assert labels[:2] == ["lowerWall", "upperWall"]
    assert labels[2].startswith("stuck mass per area (left), in ") and "even bins" in labels[2]
    assert labels[3] == "stuck mass per area per wall face" and labels[4] == "impacts per area (right)"
    box, page = legend.get_window_extent(), fig.bbox
    assert page.x0 <= box.x0 and box.x1 <= page.x1 and page.y0 <= box.y0 and box.y1 <= page.y1


# ---- capture efficiency -----------------------------------------------------------------------------------

def test_wilson_interval_hand_values():
    low, high = wilson_interval([0, 5, 10, 0], [10, 10, 10, 0])
    assert np.allclose(low, [0.0, 0.2366, 0.7225, 0.0], atol=1e-4)
    assert np.allclose(high, [0.2775, 0.7634, 1.0, 1.0], atol=1e-4)


def test_capture_efficiency_csv(tmp_path):
    rows = [{"diameter": d, "injected": 2000, "stuck": k, "escaped": 2000 - k, "active": 0, "lost": 0,
             "capture_efficiency": k / 2000} for d, k in ((1e-6, 0), (5e-6, 5), (20e-6, 400))]
    plot_capture_efficiency(rows, tmp_path / "c.png", tmp_path / "capture_efficiency.csv", title="test")
    table = list(csv.DictReader((tmp_path / "capture_efficiency.csv").open()))
    assert list(table[0]) == ["diameter_m", "injected", "stuck", "escaped", "active", "lost",
                              "capture_efficiency", "ci95_low", "ci95_high"]
    assert float(table[0]["ci95_high"]) == pytest.approx(1.9171e-3, rel=1e-3)  # 0 of 2000: z²/(n + z²)
    assert (tmp_path / "c.png").stat().st_size > 10_000


def test_capture_counts_stay_inside_the_axes(tmp_path, monkeypatch):
    """A diameter that nearly all sticks (98/100, its bar ending at 0.996): its count is drawn inside the axes,
    clear of the title (the squareBendHot scene's 5 um count ran into it), and the y ticks stop at 1."""
    import coupling.pictures.capture as capture

    figures = []
    monkeypatch.setattr(capture, "save", lambda fig, path: figures.append(fig))
    rows = [{"diameter": d, "injected": 100, "stuck": k, "escaped": 100 - k, "active": 0, "lost": 0,
             "capture_efficiency": k / 100} for d, k in ((1e-6, 12), (5e-6, 98), (50e-6, 0))]
    plot_capture_efficiency(rows, tmp_path / "c.png", tmp_path / "c.csv", title="a title")
    fig = figures[0]
    fig.canvas.draw()
    ax = fig.axes[0]
    box = ax.get_window_extent()
    title = ax.title.get_window_extent()
    counts = [t for t in ax.texts if "/" in t.get_text()]
    assert len(counts) == 3
    for t in counts:
        e = t.get_window_extent()
        assert box.y0 <= e.y0 and e.y1 <= box.y1 and e.y1 < title.y0, t.get_text()
    assert max(ax.get_yticks()) == pytest.approx(1.0)


# ---- rendering --------------------------------------------------------------------------------------------

def colours_in(png):
    from matplotlib.image import imread

    image = imread(png)[..., :3]
    return len(np.unique((image * 255).astype(np.uint8).reshape(-1, 3), axis=0))


def test_log_scale_beyond_two_decades():
    assert use_log_scale(np.array([0.0, 1e-6, 1e-3]), None)
    assert not use_log_scale(np.array([0.0, 1e-5, 1e-3]), None)
    assert not use_log_scale(np.array([1e-6, 1e-3]), False)


def test_render_headless_without_x_warning(tmp_path):
    """`bouncestick show --screenshot` in a fresh process with no DISPLAY: a PNG, and nothing on stderr."""
    dep = bend()
    dep.save(tmp_path / "deposition.vtp")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "VTK_DEFAULT_OPENGL_WINDOW")}
    run = subprocess.run([sys.executable, "-m", "bouncestick_cli", "show", str(tmp_path), "--screenshot",
                          str(tmp_path / "map.png")], capture_output=True, text=True, env=env, cwd=ROOT, timeout=120)
    assert run.returncode == 0, run.stderr
    assert "bad X server" not in run.stderr and "warn" not in run.stderr.lower()
    assert colours_in(tmp_path / "map.png") > 50


def test_zoom_takes_in_every_deposit():
    """A long channel: most of the mass stuck near its outlet, a few fine particles (1e-6 of it per area) at
    its inlet. The map may zoom only on a box that holds every face with a deposit, however light: the
    pitzDaily tutorial's map zoomed on the contraction cut away the deposits at both walls' upstream ends."""
    dep = channel(length=0.3, n=80)
    centres, _, area = face_geometry(dep)
    x = centres[:, 0]
    heavy = np.where(x > 0.27, 1e-3, 0.0)
    for per_area, zoomed in ((heavy, True), (heavy + np.where(x < 0.015, 1e-9, 0.0), False)):
        box = _focus_box(dep, per_area * area)
        seen = np.all((centres >= box[:, 0] - 1e-12) & (centres <= box[:, 1] + 1e-12), axis=1)
        assert seen[per_area > 0].all(), f"{int((~seen[per_area > 0]).sum())} deposit faces outside the view"
        assert (np.ptp(box[0]) < 0.6 * 0.3) == zoomed  # a local deposit is still zoomed on


def test_3d_zoom_says_what_it_leaves_out(tmp_path):
    """3-D (a long duct would hide a bend behind its own walls): the map may zoom on 95 % of the mass, but then
    counts what it leaves out (particles, walls, where) and draws the overview."""
    dep = channel(length=0.3, n=80)
    dep.field_data["thin_axis"] = np.array([-1])
    centres, _, area = face_geometry(dep)
    x = centres[:, 0]
    light = x < 0.015
    per_area = np.where(x > 0.27, 1e-3, np.where(light, 1e-9, 0.0))
    dep.cell_data["stuck_mass_per_area"] = per_area
    dep.cell_data["stuck_mass"] = per_area * area
    dep.cell_data["stuck"] = np.where(per_area > 0, np.where(light, 1, 20), 0)
    box = _focus_box(dep, per_area * area, every_deposit=False)
    assert np.ptp(box[0]) < 0.6 * 0.3
    outside = (per_area > 0) & ~np.all((centres >= box[:, 0]) & (centres <= box[:, 1]), axis=1)
    assert (outside == light).all()
    note = outside_note(dep, outside, centres / 1e-3, "mm")
    assert note.startswith(f"not in this view: {int(light.sum())} stuck particles") and " mm " in note
    assert "lowerWall" in note and "upperWall" in note
    assert render_map(dep, tmp_path / "map.png") == tmp_path / "map.png" and colours_in(tmp_path / "map.png") > 50


def test_polygons_of_mixed_sizes():
    faces = np.r_[3, 0, 1, 2, 4, 2, 3, 4, 5, 5, 1, 2, 3, 4, 9]
    mixed = pv.PolyData(np.random.default_rng(0).random((10, 3)), faces=faces)

    class Legacy:  # any object with a legacy faces array, as the pictures read it without VTK
        faces = np.asarray(mixed.faces)

    for surface in (mixed, Legacy()):
        offsets, conn = polygons(surface)
        assert offsets.tolist() == [0, 3, 7, 12] and conn.tolist() == [0, 1, 2, 2, 3, 4, 5, 1, 2, 3, 4, 9]


def test_render_2d_section_with_context_and_nothing_stuck(tmp_path):
    dep = cylinder(n_theta=72, n_z=2, length=1e-3, thin=2)
    context = boundary_box((-0.03, -0.02, 0.0), (0.06, 0.02, 1e-3), dep)
    assert render_map(dep, tmp_path / "ribbon.png", boundary=context) == tmp_path / "ribbon.png"
    assert colours_in(tmp_path / "ribbon.png") > 50
    nothing = cylinder(deposit="none")
    render_map(nothing, tmp_path / "nothing.png", log=True)
    assert (tmp_path / "nothing.png").stat().st_size > 5_000


def test_plotting_libraries_imported_only_to_draw():
    """The picture modules (and the run driver that calls them) import neither matplotlib nor VTK's rendering:
    a run without pictures, or any other command, does not pay for them."""
    modules = ["coupling.run", "coupling.cli"] + [f"coupling.pictures.{m}" for m in
                                                  ("render", "section", "profiles", "capture", "overview", "figure",
                                                   "files")]
    code = (f"import sys, {', '.join(modules)}; "
            "print(sorted(m for m in ('matplotlib', 'pyvista.plotting', 'vtkmodules.vtkRenderingCore') "
            "if m in sys.modules))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=300,
                         env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "[]"


def test_scaled_labels_read_without_mathtext():
    assert decade_scale([0.0, 6.2e-3]) == -3 and decade_scale([5.7e7]) == 6 and decade_scale([0.5, 250.0]) == 0
    assert scaled_label("deposition flux [kg/(m² s)]", -3) == "deposition flux [10⁻³ kg/(m² s)]"
    assert scaled_label("impact rate per area [1/(m² s)]", 9) == "impact rate per area [10⁹/(m² s)]"
    assert scaled_label("stuck", 3) == "stuck [10³]"


# ---- `bouncestick show` -----------------------------------------------------------------------------------

def run_show(capsys, *args):
    code = main(["show", *map(str, args)])
    err = capsys.readouterr().err
    return code, err


def test_show_rejects_bad_input_in_one_line(tmp_path, capsys):
    plate().save(tmp_path / "deposition.vtp")
    for args in ([tmp_path, "--screenshot", tmp_path / "x.txt"],
                 [tmp_path, "--field", "colour", "--screenshot", tmp_path / "x.png"],
                 [tmp_path / "missing", "--screenshot", tmp_path / "x.png"]):
        code, err = run_show(capsys, *args)
        assert code == 2 and err.count("\n") == 1 and err.startswith("bouncestick: error:"), err
    corrupt = tmp_path / "corrupt"
    corrupt.mkdir()
    (corrupt / "deposition.vtp").write_bytes(b"<VTKFile type='PolyData'>\x00\x01 garbage")
    code, err = run_show(capsys, corrupt, "--screenshot", tmp_path / "x.png")
    assert code == 2 and err.count("\n") == 1, err


def test_show_without_display_asks_for_a_screenshot(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.setattr(sys, "platform", "linux")
    plate().save(tmp_path / "deposition.vtp")
    code, err = run_show(capsys, tmp_path, "--no-log")
    assert code == 2 and err.count("\n") == 1 and "--screenshot" in err, err


def test_wide_2d_section_gets_a_picture_of_its_shape(tmp_path):
    """A channel 10x longer than high is drawn in a picture less tall than the default (the pitzDaily map was
    a thin strip between two empty halves), with the deposit rows filling most of its width; a round section
    keeps the default 1200 x 900."""
    from matplotlib.image import imread

    wide = channel(length=0.2, height=0.02)
    render_map(wide, tmp_path / "wide.png")
    image = imread(tmp_path / "wide.png")[..., :3]
    assert image.shape[1] == 1200 and 560 <= image.shape[0] <= 700
    coloured = np.ptp(image, axis=2) > 0.25  # the colour map's hues, not the greys and the white background
    cols = np.flatnonzero(coloured[: int(0.75 * image.shape[0])].any(axis=0))  # above the colour bar
    assert cols.max() - cols.min() > 0.7 * image.shape[1]
    round_section = cylinder(n_theta=72, n_z=2, length=1e-3, thin=2)
    render_map(round_section, tmp_path / "round.png")
    assert imread(tmp_path / "round.png").shape[:2] == (900, 1200)


def test_zoomed_2d_fluid_fill_is_cut_at_the_box_not_by_whole_cells():
    """A far field of large cells (two quads 0..10 x 0..10 m) zoomed to a 3 x 2 m box: the fill covers the box
    exactly (whole cells by their centres would keep both 10 m quads, or neither)."""
    fill = pv.PolyData(np.array([[0, 0, 0], [5, 0, 0], [10, 0, 0], [0, 10, 0], [5, 10, 0], [10, 10, 0]], float),
                       faces=np.array([4, 0, 1, 4, 3, 4, 1, 2, 5, 4]))
    box = np.array([[4.0, 7.0], [1.0, 3.0], [-0.001, 0.001]])
    cut = _clipped(fill, box, skip_axis=2)
    assert np.allclose(np.array(cut.bounds).reshape(3, 2)[:2], box[:2])
    assert cut.area == pytest.approx(6.0)


def test_2d_section_with_a_flow_near_an_axis_is_drawn_along_the_axis():
    """An aerofoil at 8 deg incidence: x runs left to right (the picture's axes are the model's, the arrow shows
    the 8 deg); a flow at 45 deg still runs left to right itself; view along the thin axis z."""
    def flow_at(deg):
        return np.array([np.cos(np.radians(deg)), np.sin(np.radians(deg)), 0.0])

    for deg, up in ((8.0, [0.0, 1.0, 0.0]), (-15.0, [0.0, 1.0, 0.0]), (172.0, [0.0, -1.0, 0.0]),
                    (45.0, [-np.sin(np.radians(45.0)), np.cos(np.radians(45.0)), 0.0])):
        direction, view_up = _view(None, 2, flow_at(deg))
        assert np.allclose(direction, [0.0, 0.0, 1.0]) and np.allclose(view_up, up), deg


def test_2d_section_along_axes_is_drawn_without_vtk_and_a_turned_one_with_it(tmp_path):
    """A 2-D section whose flow runs along an axis is drawn with matplotlib (coupling/pictures/section.py): no
    VTK rendering module is imported, and the picture has the deposit's colours, the map's size, the title;
    a section whose flow is at 45 deg is turned with it, which VTK's camera draws."""
    code = (
        "import sys\n"
        "from tests.coupling.test_pictures import cylinder, boundary_box\n"
        "from coupling.pictures.render import render_map\n"
        "dep = cylinder(n_theta=72, n_z=2, length=1e-3, thin=2, flow=FLOW)\n"
        "context = boundary_box((-0.03, -0.02, 0.0), (0.06, 0.02, 1e-3), dep)\n"
        "render_map(dep, sys.argv[1], boundary=context)\n"
        "print(sorted(m for m in ('pyvista.plotting', 'vtkmodules.vtkRenderingCore') if m in sys.modules))\n")
    from matplotlib.image import imread

    turned = "['pyvista.plotting', 'vtkmodules.vtkRenderingCore']"
    for flow, vtk in (((1.0, 0.0, 0.0), "[]"), ((1.0, 1.0, 0.0), turned)):
        png = tmp_path / f"section_{vtk == '[]'}.png"
        run = subprocess.run([sys.executable, "-c", code.replace("FLOW", repr(flow)), str(png)], capture_output=True,
                             text=True, cwd=ROOT, timeout=300, env=dict(os.environ, PYTHONPATH=str(ROOT)))
        assert run.returncode == 0, run.stderr
        assert run.stdout.strip().splitlines()[-1] == vtk
        assert colours_in(png) > 50
        height, width = imread(png).shape[:2]
        assert width == 1200 and height >= 560


def floor_with_a_block(n=17, size=4.0, block_height=1.5):
    """A floor (faces +z) of size x size m with, on it, a block's four sides and top (faces outward) up to
    block_height: the motorBike tutorial's lowerWall and bike, the deposit on the floor only."""
    g = np.linspace(-size / 2, size / 2, n)
    points = [[x, y, 0.0] for y in g for x in g]
    polys = grid_quads(n, n)
    b = len(points)
    points += [[x, y, z] for z in (0.0, block_height) for y in (-0.25, 0.25) for x in (-0.5, 0.5)]
    polys += [[b + i for i in q] for q in ([4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5])]
    deposit = np.r_[np.full(len(polys) - 5, 1e-3), np.zeros(5)]
    return make_map(points, polys, deposit, patch=np.r_[np.zeros(len(polys) - 5), np.ones(5)],
                    names=("lowerWall", "bike"))


def test_axis_labels_beyond_the_walls_are_not_clipped(tmp_path, monkeypatch):
    """A floor seen from above, its axis box reaching up a block on it: the camera's clipping range fitted to
    the walls cut away every tick label and title of the x axis under the floor (the motorBike tutorial's
    map).  The range is widened to the axis box (render._clip_around): under the floor's lower edge there are
    then separate marks (tick labels "-2" .. "2", "x [m]") beside the axis line and its ticks, one mark only
    with the walls' range."""
    from matplotlib.image import imread
    from scipy import ndimage

    import coupling.pictures.render as R

    def marks_under_the_floor(png):
        image = imread(png)[..., :3]
        floor = (image[..., 0] > 0.6) & (image[..., 1] > 0.55) & (image[..., 2] < 0.4)  # the deposit's yellow
        floor[int(0.75 * len(image)):] = False  # (not the colour bar's)
        rows, cols = np.flatnonzero(floor.any(axis=1)), np.flatnonzero(floor.any(axis=0))
        band = image[rows.max() + 5: rows.max() + 90, cols.min() - 40: cols.max() + 40].max(axis=2) < 0.8
        return ndimage.label(band, structure=np.ones((3, 3)))[1]

    dep = floor_with_a_block()
    assert render_map(dep, tmp_path / "map.png") == tmp_path / "map.png"
    monkeypatch.setattr(R, "_clip_around", lambda camera, box: None)
    render_map(dep, tmp_path / "clipped.png")
    assert marks_under_the_floor(tmp_path / "map.png") >= 6
    assert marks_under_the_floor(tmp_path / "clipped.png") <= 2


def test_round_ticks_are_multiples_of_a_round_step_inside_the_range():
    """render.round_ticks (the 2-D maps' ticks): multiples of a 1-2-2.5-5 step inside the range, no more than
    the room; keeping every k-th of a round range's ticks gave 5, 2, -1, -4 on the airFoil2D tutorial's map."""
    from coupling.pictures.render import round_ticks

    assert round_ticks(-4.0, 5.0, 5).tolist() == [-4.0, -2.0, 0.0, 2.0, 4.0]
    assert round_ticks(-20.0, 20.0, 5).tolist() == [-20.0, -10.0, 0.0, 10.0, 20.0]
    rng = np.random.default_rng(4)
    for _ in range(500):
        span = 10.0 ** rng.uniform(-6, 3)  # a map from a micron to a kilometre across, anywhere within 1000 spans
        low = span * rng.uniform(-1e3, 1e3)
        high = low + span
        room = int(rng.integers(2, 12))
        ticks = round_ticks(low, high, room)
        assert 2 <= len(ticks) <= max(room, 3)  # (3 where no round step gives 2)
        assert ticks.min() >= low - 1e-9 * (high - low) and ticks.max() <= high + 1e-9 * (high - low)
        step = np.diff(ticks)
        assert np.allclose(step, step[0], rtol=1e-9)
        mantissa = step[0] / 10.0 ** np.floor(np.log10(step[0]) + 1e-6)
        assert min(abs(mantissa - m) for m in (1.0, 2.0, 2.5, 5.0)) < 1e-6  # (differences of k * step)


def test_an_empty_map_says_how_many_particles_hit_the_walls_and_rebounded(tmp_path):
    """Nothing stuck, but particles hit the walls (the airFoil2D tutorial's quartz on steel at 25 m/s: 41 impacts,
    all rebounds): the picture's notes say how many and which field maps them; with no impact, nothing is said."""
    from coupling.pictures.render import rebounds_note

    dep = channel()
    zero = np.zeros(dep.n_cells)
    for name in ("stuck_mass_per_area", "stuck_mass", "stuck"):
        dep.cell_data[name] = zero.astype(dep.cell_data[name].dtype)
    dep.cell_data["impacts"] = np.zeros(dep.n_cells, np.int64)
    dep.field_data["stuck_total"] = np.array([0])
    assert rebounds_note("stuck_mass_per_area", dep) is None
    dep.cell_data["impacts"][:3] = [2, 1, 38]
    assert rebounds_note("stuck_mass_per_area", dep) == (
        "41 wall impacts, every one a rebound: `bouncestick show RESULTS --field impacts` maps them")
    assert rebounds_note("impacts", dep) is None  # (a map of the impacts shows them)
    assert render_map(dep, tmp_path / "map.png") == tmp_path / "map.png"


def test_axis_ranges_widen_further_before_giving_up_round_ends():
    """render.nice_range: round ends within 15 % of the span where they exist (as before), else within 25 % or
    40 %: the motorBike's floor box, x from -0.654 to 2.04 m and y from -1.067 to 1.265 m, got the unround end
    labels -0.6541 / 2.04 and -1.067 / 1.265 when only 15 % was tried."""
    from coupling.pictures.render import nice_range

    assert nice_range(0.0, 9.2) == (0.0, 10.0, 5)  # within 15 %: unchanged
    for low, high in ((-0.6541, 2.04), (-1.067, 1.265)):
        start, stop, count = nice_range(low, high)
        step = (stop - start) / (count - 1)
        assert start <= low and stop >= high and max(low - start, stop - high) <= 0.4 * (high - low)
        assert np.allclose([start / step, stop / step], np.round([start / step, stop / step]))  # round ends
        assert min(abs(step / 10.0 ** np.floor(np.log10(step)) - m) for m in (1, 2, 2.5, 5)) < 1e-9


def test_an_axis_left_out_draws_no_labels_ticks_or_title():
    """render._axes leaves out an axis seen end-on (here z, the camera looking down it); pyvista's show_zaxis=False
    hid only its line's visibility flag, and VTK still drew its labels, ticks and title squashed at a corner of
    the map (the motorBike's floor seen from above)."""
    import coupling.pictures.render as R

    plotter = pv.Plotter(off_screen=True, window_size=(600, 450))
    box = np.array([[-2.0, 2.0], [-2.0, 2.0], [0.0, 1.5]])
    direction, up = np.array([0.1, 0.3, 0.95]), np.array([0.0, 0.95, -0.3])
    direction /= np.linalg.norm(direction)
    up -= direction * (up @ direction)
    up /= np.linalg.norm(up)
    notes = R._axes(plotter, box, [5, 5, 4], direction, up, 90.0, "m")
    assert notes == ["seen from +z: the z axis, end-on, left out"]  # the picture says from which side
    cube = plotter.renderer.cube_axes_actor
    assert cube.GetXAxisLabelVisibility() and cube.GetYAxisTickVisibility()
    assert not (cube.GetZAxisLabelVisibility() or cube.GetZAxisTickVisibility() or cube.GetZAxisMinorTickVisibility())
    assert cube.GetZTitle().strip() == "" and cube.GetXTitle() == "x [m]"
    plotter.close()


@pytest.mark.parametrize("depth, shown", [(0.05, False), (1.5, True)])
def test_an_axis_too_short_on_screen_is_left_out(depth, shown):
    """A thin 3-D duct seen from 40° off its depth (OpenFOAM's TJunction: 20 mm deep in a 440 mm picture): its
    depth axis spans a few pixels, and its end labels and title piled up there; under MIN_AXIS_PX it is left out
    as an end-on axis is. The same view of a deep box keeps it."""
    import coupling.pictures.render as R

    plotter = pv.Plotter(off_screen=True, window_size=(600, 450))
    box = np.array([[-2.0, 2.0], [-2.0, 2.0], [0.0, depth]])
    tilt = np.radians(40.0)
    direction = np.array([0.0, np.sin(tilt), np.cos(tilt)])  # |direction_z| 0.77: not end-on
    up = np.array([0.0, np.cos(tilt), -np.sin(tilt)])
    pixels = 90.0  # per metre: z of 0.05 m is 0.05 sin(40°) 90 = 3 px on screen, of 1.5 m 87 px
    notes = R._axes(plotter, box, [5, 5, 3], direction, up, pixels, "m")
    assert notes == ([] if shown else ["the z axis left out: too short on screen"])
    cube = plotter.renderer.cube_axes_actor
    assert cube.GetXAxisLabelVisibility() and cube.GetYAxisLabelVisibility()
    assert bool(cube.GetZAxisLabelVisibility()) == shown
    assert (cube.GetZTitle() == "z [m]") == shown
    plotter.close()


def test_labels_thin_to_both_ends_only_when_the_ticks_would_crowd():
    """render._thin_labels keeps a 3-D axis's labels evenly spaced from end to end: the fewest skips that fit the
    room (9 ticks in room for 6: every other one). 8 ticks have 7 intervals, which thin only to the two ends: the
    motorBike's x axis showed just -1 and 2.5; now every tick where all fit at 40 pixels a label (room counts 60)."""
    from coupling.pictures.render import _thin_labels

    assert _thin_labels(9, 6) == 5 and _thin_labels(5, 6) == 5 and _thin_labels(10, 4) == 4
    assert _thin_labels(8, 6) == 8  # 8 <= 1.5 * 6
    assert _thin_labels(8, 4) == 2  # they would crowd: the ends only, as before
    assert _thin_labels(3, 1) == 2


def test_a_deposit_left_to_the_overview_does_not_choose_the_camera(tmp_path, monkeypatch):
    """A block (the bike) on a long floor of large faces: the deposit on the block's -y side, and one light grain
    on a floor face far downstream, which the 3-D zoom leaves to the overview. Weighed by area, that one floor face
    (16 m2) outweighed the block's side (1.5 m2) and the camera looked straight down on the block (the motorBike
    tutorial's map, its 14 grains on the bike hidden); the view is chosen from the faces in the zoom's box."""
    import coupling.pictures.render as R

    xs, ys = np.linspace(-2.0, 14.0, 5), np.linspace(-8.0, 8.0, 5)
    points = [[x, y, 0.0] for y in ys for x in xs]
    polys = grid_quads(5, 5)
    b = len(points)
    points += [[x, y, z] for z in (0.0, 1.5) for y in (-0.25, 0.25) for x in (-0.5, 0.5)]
    polys += [[b + i for i in q] for q in ([4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5])]
    deposit = np.zeros(len(polys))
    deposit[len(polys) - 4] = 1e-3  # the block's -y side
    deposit[7] = 1e-7  # a floor face at x 10..14, y -4..0
    dep = make_map(points, polys, deposit, patch=np.r_[np.zeros(16), np.ones(5)], names=("lowerWall", "bike"))
    centres, _, area = face_geometry(dep)
    box = _focus_box(dep, deposit * area, every_deposit=False)
    in_focus = np.all((centres >= box[:, 0]) & (centres <= box[:, 1]), axis=1)
    assert in_focus[len(polys) - 4] and not in_focus[7]
    flow = np.array([1.0, 0.0, 0.0])
    assert _view(dep, -1, flow)[0][2] > 0.8  # every deposit weighed by area: from above
    direction = _view(dep, -1, flow, in_focus)[0]
    assert direction[1] < -0.5 and direction[2] < 0.5, direction  # the block's side, from -y

    seen = []
    monkeypatch.setattr(R, "_view", lambda *a: seen.append(_view(*a)[0]) or _view(*a))
    assert render_map(dep, tmp_path / "map.png") == tmp_path / "map.png"
    assert np.allclose(seen[0], direction)


def test_a_section_normal_to_y_is_drawn_with_z_growing_upward(tmp_path, monkeypatch):
    """A 2-D case one cell thick in y with the flow along x (OpenFOAM's rhoSimpleFoam aerofoilNACA0012): looked at
    along +y with x to the right, z grew downward on the picture ("-0.06" at the top). The section is the same
    seen from either side, so it is drawn from the side where z grows upward; and a zero tick reads "0", not
    "-0"."""
    import coupling.pictures.section as S

    dep = cylinder(n_theta=72, n_z=2, length=1e-3, thin=2)
    p = np.asarray(dep.points)
    dep.points = np.column_stack([p[:, 0], -p[:, 2], p[:, 1]])  # turned 90 degrees about x: thin y, the section x-z
    dep.field_data["thin_axis"] = np.array([1])
    seen = {}
    real = S._axes
    monkeypatch.setattr(S, "_axes", lambda ax, box, counts, kr, ku, fx, fy, *a: seen.update(axes=(kr, ku, fx, fy))
                        or real(ax, box, counts, kr, ku, fx, fy, *a))
    assert S.draw_section(dep, tmp_path / "section.png") == tmp_path / "section.png"
    assert seen["axes"] == (0, 2, False, False)  # x to the right, z up, neither reversed
    assert S._formatter()(-0.0, None) == "0" and S._formatter()(-0.025, None) == "\u22120.025"


def test_a_narrow_section_zoom_grows_toward_the_frame_within_the_walls():
    """fill_frame: a zoom box narrower than the picture's frame widens (at most MAX_FILL times), centred on itself
    where the walls allow, else against their end; a wide one grows in height; a box already of the frame's shape,
    or the walls' whole width, stays."""
    from coupling.pictures.section import MAX_FILL, fill_frame

    walls = np.array([[-1.7, 4.0], [-0.1, 0.0], [-2.0, 2.0]])  # the aerofoilNACA0012 tutorial, thin y
    lead = np.array([[-0.02, 0.06], [-0.1, 0.0], [-0.07, 0.07]])  # its leading edge: 0.08 wide, 0.14 tall
    grown = fill_frame(lead, walls, 0, 2, aspect=3.0)
    assert np.ptp(grown[0]) == pytest.approx(MAX_FILL * 0.08) and 0.5 * grown[0].sum() == pytest.approx(0.02)
    assert np.array_equal(grown[1:], lead[1:])
    assert np.ptp(fill_frame(lead, walls, 0, 2, aspect=1.0)[0]) == pytest.approx(0.14)  # to the frame's shape
    at_end = fill_frame(np.array([[-1.7, -1.62], [-0.1, 0.0], [-0.07, 0.07]]), walls, 0, 2, aspect=3.0)
    assert at_end[0, 0] == -1.7 and np.ptp(at_end[0]) == pytest.approx(MAX_FILL * 0.08)
    wide = fill_frame(np.array([[0.0, 3.0], [-0.1, 0.0], [-0.1, 0.1]]), walls, 0, 2, aspect=3.0)
    assert np.ptp(wide[2]) == pytest.approx(MAX_FILL * 0.2) and np.array_equal(wide[0], [0.0, 3.0])
    assert np.array_equal(fill_frame(walls, walls, 0, 2, aspect=3.0), walls)


def test_round_axis_ends_survive_float32_coordinates():
    """A wall at 100 mm read from float32 (foamToVTK's files: 0.1000000015 m) is 100.0000015 mm: its axis ends at
    100, not at the next round step (mixerVessel2D's section was drawn from -150 to 150 mm)."""
    from coupling.pictures.render import nice_range

    assert nice_range(-100.0000015, 100.0000015) == (-100.0, 100.0, 5)
    assert nice_range(-105.0, 105.0)[:2] == (-150.0, 150.0)  # a real excess still widens


def test_a_closed_vessel_has_no_flow_direction():
    """No inlet and a swirl whose mean velocity is nothing against its speed (OpenFOAM's mixerVessel2D): no flow
    direction, so its section is drawn along the axes with no arrow, not turned after the residue of the mean; a
    closed box with a mean flow keeps its direction."""
    import tracking
    from coupling.run import flow_direction
    from tracking import meshgen

    mesh = meshgen.box((6, 6, 2), lo=(-1.0, -1.0, 0.0), hi=(1.0, 1.0, 0.2), jitter=0.0, kinds=lambda i, j, k: "H")
    types = {name: "wall" for name in ("-x", "+x", "-y", "+y", "-z", "+z")}
    p = mesh.points
    for u, want in ((np.column_stack([-p[:, 1], p[:, 0], 0 * p[:, 0]]), np.zeros(3)),
                    (np.tile([0.3, 0.4, 0.0], (len(p), 1)) + 0.01 * np.column_stack([-p[:, 1], p[:, 0], 0 * p[:, 0]]),
                     np.array([0.6, 0.8, 0.0]))):
        mesh.point_data["U"] = u
        flow = tracking.FlowField.from_meshio(mesh, velocity="U")
        assert np.allclose(flow_direction(flow, types), want, atol=1e-9)


def test_a_baffle_in_a_2d_section_gets_a_band_on_each_side():
    """A baffle (a wall of zero thickness, fluid on both sides: mixerVessel2D's stator baffles) is two faces back to
    back. Their normals cancelled at the shared vertices, the bands had no width, and the deposit on them could not
    be seen; each side now gets its band, laid along its own normal."""
    from coupling.pictures.render import band_quads

    x = np.linspace(0.0, 0.05, 6)
    points = [[v, 0.0, z] for z in (0.0, 1e-3) for v in x]
    up = [[i, i + 6, i + 7, i + 1] for i in range(5)]  # normal +y (right-hand rule: (0, 0, 1) x (1, 0, 0))
    down = [q[::-1] for q in up]
    dep = make_map(points, up + down, np.full(10, 1e-4), thin=2)
    quads = band_quads(dep, 2, 2e-3)
    _, normals, _ = face_geometry(dep)
    offset = (quads[:, 3] - quads[:, 0] + quads[:, 2] - quads[:, 1]) / 2  # along the band's width
    assert np.allclose(offset, 2e-3 * normals, atol=1e-12)
    assert np.allclose(normals[:5], [0, 1, 0]) and np.allclose(normals[5:], [0, -1, 0])


def test_a_profile_without_a_flow_direction_says_where_it_is_measured_from(tmp_path, monkeypatch):
    """A 2-D map with no flow direction (a closed vessel): its chains are measured from their low-x end, and the
    axis says so ("arc length from the end at -x") instead of "from the upstream end"."""
    import coupling.pictures.profiles as P

    seen = []
    real = P._x_label
    monkeypatch.setattr(P, "_x_label", lambda kind, unit, reference=None: seen.append(reference)
                        or real(kind, unit, reference))
    dep = channel()
    plot_profiles(dep, tmp_path / "with_flow.png")
    dep.field_data["flow_direction"] = np.zeros(3)
    plot_profiles(dep, tmp_path / "closed.png")
    assert seen == [None, "-x"] and real("arc_length", "mm", "-x") == "arc length from the end at -x [mm]"


@pytest.mark.parametrize("screen_up", [True, False])
def test_the_flow_label_keeps_off_its_arrow(screen_up):
    """render._arrow_label_place: an arrow running up the screen (OpenFOAM's TJunction seen from above) gets its
    label beside it, clear of the shaft and the head, left-justified; a level arrow gets it above its middle."""
    from coupling.pictures.render import _arrow_label_place

    up, right = np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0])
    flow = np.array([0.2, 0.98, 0.0]) if screen_up else np.array([0.98, 0.2, 0.0])
    flow /= np.linalg.norm(flow)
    tail, length, size = np.zeros(3), 1.0, 10.0
    point, across, along = _arrow_label_place(flow, tail, length, up, right, size)
    middle = 0.5 * length * flow
    if screen_up:
        assert (across, along) == ("left", "center")
        assert (point - middle) @ right >= 0.05 * size  # to the right of the shaft's middle
        assert abs((point - middle) @ up) < 1e-12
    else:
        assert (across, along) == ("center", "bottom")
        assert (point - middle) @ up > 0.0 and abs((point - middle) @ right) < 1e-12


@pytest.mark.parametrize("flow", [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.6, 0.0, 0.8]])
def test_the_flow_arrow_lies_wholly_above_the_wall(flow):
    """render._arrow_place: tail and head above the top of the wall's box on the screen, by 0.1 of its size at
    least, whichever way the flow runs.  A flow up the screen (annularThermalMixer's +z seen from -y) had its tail
    started at the box's bottom, and the lift, which assumed a tail at mid-height, left the arrow inside the
    shaft, hidden."""
    from coupling.pictures.render import _arrow_place, _corners

    corners = _corners(np.array([[-60.0, 60.0], [-5.0, 5.0], [0.0, 125.0]]))
    up, size = np.array([0.0, 0.0, 1.0]), 125.0
    flow = np.asarray(flow) / np.linalg.norm(flow)
    tail, length = _arrow_place(flow, corners, up, size)
    top = corners[:, 2].max()
    assert min(tail @ up, (tail + length * flow) @ up) >= top + 0.1 * size - 1e-9
    assert min(tail @ up, (tail + length * flow) @ up) <= top + 0.1 * size + 1e-9  # and no higher


def test_the_lines_of_a_wall_cut_into_several_are_named_by_where_they_run(tmp_path, monkeypatch):
    """A wall that the section cuts into several lines (here the channel's two walls as one patch; OpenFOAM's
    mixerVessel2D: its stator's ring arcs and each side of its baffles): each line's legend entry says where it
    runs, from the end its arc length starts at, in the section's axes and the plot's unit ("(chain 1)" named
    nothing)."""
    import coupling.pictures.profiles as profiles

    figures = []
    monkeypatch.setattr(profiles, "save", lambda fig, path: figures.append(fig))
    dep = channel(n=60)
    dep.cell_data["patch"] = np.zeros(dep.n_cells, np.int64)
    dep.field_data["patch_names"] = np.array(["wall"])
    plot_profiles(dep, tmp_path / "profile.png")
    labels = [t.get_text() for t in figures[0].axes[0].get_legend().get_texts()]
    walls = sorted(x for x in labels if x.startswith("wall "))
    assert walls == ["wall (0, 0)\u2192(100, 0) mm", "wall (0, 20)\u2192(100, 20) mm"]
    assert figures[0].axes[0].get_xlabel().endswith("; a wall's lines named by their ends (x, y)")


def test_an_empty_3d_map_puts_its_nothing_stuck_line_above_the_notes(tmp_path):
    """The large 'nothing stuck' line (black) sits above the notes (dark grey, #333333) at the lower left; it was
    drawn at VTK's lower edge, over the notes (SRFmixer from its case folder: 10 impacts, all rebounds)."""
    import matplotlib.image

    dep = bend()  # a 3-D map (VTK); a thin 2-D case is a section drawn by matplotlib, which placed it right
    zero = np.zeros(dep.n_cells)
    for name in ("stuck_mass_per_area", "stuck_mass", "stuck"):
        dep.cell_data[name] = zero.astype(dep.cell_data[name].dtype)
    dep.cell_data["impacts"] = np.zeros(dep.n_cells, np.int64)
    dep.cell_data["impacts"][:3] = [2, 1, 7]
    dep.field_data["stuck_total"] = np.array([0])
    render_map(dep, tmp_path / "map.png")
    img = matplotlib.image.imread(tmp_path / "map.png")[..., :3]
    black = np.all(img < 0.08, axis=2)  # the message's strokes; the notes' antialiased grey never gets this dark
    notes_band = black[-18:]  # the one note line at the bottom
    assert notes_band.sum() == 0
    assert black[-90:-18].sum() > 200  # the message is there, just above
