"""Periodic boundaries (tracking/periodic.py): translation and rotation against exact solutions, the transforms
read from an OpenFOAM case (the pipeCyclic tutorial's cyclicAMI sides, meshed differently on the two sides),
and the errors of a transform that does not fit."""

import warnings
from pathlib import Path

import numpy as np
import pytest

from tracking import FlowField, Tracker, meshgen
from tracking.errors import InputError, PatchError
from tracking.locate import record_vertices

CASE = Path(__file__).resolve().parents[1] / "data" / "openfoam_pipecyclic"


def test_translational_periodic_exact():
    """Uniform oblique flow through a box whose -y and +y faces are joined: particles moving with the flow leave
    through the outlet at y = (y0 + u_y t) mod 1 after crossing the periodic faces twice or three times."""
    m = meshgen.box((10, 8, 3), hi=(1.0, 1.0, 0.2), jitter=0.06, seed=1)
    U = np.array([1.0, 2.3, 0.0])
    m.point_data["U"] = np.tile(U, (len(m.points), 1))
    flow = FlowField.from_meshio(m, velocity="U", density=1.2, viscosity=1.8e-5)
    types = {"-x": "inlet", "+x": "outlet", "-z": "symmetry", "+z": "symmetry"}
    tr = Tracker(flow, patch_types=types, periodic=[("-y", "+y")], drag="stokes", slip_correction=False,
                 max_time=5.0)
    assert tr.periodic_notes == ["periodic '-y' -> '+y': translation by (0, 1, 0) m",
                                 "periodic '-y' <-> '+y': the fluid velocity at the 44 + 44 seam points made one "
                                 "across the seam (the two sides agree)"]
    y0 = np.linspace(0.05, 0.95, 7)
    X = np.column_stack([np.full(7, 0.05), y0, np.full(7, 0.1)])
    res = tr.run(X, 10e-6, 2500.0, velocities=np.tile(U, (7, 1)))
    assert res.counts["escaped"] == 7
    assert np.all(res.patch == flow.patch_index("+x"))
    np.testing.assert_allclose(res.position[:, 0], 1.0, atol=1e-12)
    np.testing.assert_allclose(res.position[:, 1], (y0 + 2.3 * 0.95) % 1.0, atol=1e-12)
    np.testing.assert_allclose(res.time, 0.95, atol=1e-12)
    np.testing.assert_allclose(res.velocity, np.tile(U, (7, 1)), atol=1e-12)


def _solid_body(T, z0, tau, omega=1.0):
    """Exact position and velocity (complex x + iy) at T of Stokes particles released with the fluid velocity in
    solid-body rotation u = omega e_z x r: tau z'' + z' = i omega z (as benchmarks/bench_tracking.py --accuracy)."""
    zT, vT = np.empty(len(z0), complex), np.empty(len(z0), complex)
    for t_ in np.unique(tau):
        s = np.roots([t_, 1.0, -1j * omega])
        sel = tau == t_
        c = np.linalg.solve(np.array([[1, 1], s]), np.vstack([z0[sel], 1j * omega * z0[sel]]))
        zT[sel] = c[0] * np.exp(s[0] * T) + c[1] * np.exp(s[1] * T)
        vT[sel] = c[0] * s[0] * np.exp(s[0] * T) + c[1] * s[1] * np.exp(s[1] * T)
    return zT, vT


def _rotating(m):
    m.point_data["U"] = np.column_stack([-m.points[:, 1], m.points[:, 0], 0 * m.points[:, 0]])
    return FlowField.from_meshio(m, velocity="U", density=1.2, viscosity=1.8e-5)


@pytest.fixture(scope="module")
def sector_flow():
    return _rotating(meshgen.sector((16, 24, 1), r_in=1.0, r_out=5.0, height=0.2, angle_deg=90.0))


def test_rotational_sector_matches_exact_solution(sector_flow):
    """Inertial particles in solid-body rotation for 3 rad in a 90-degree sector with periodic sides: the tracked
    position and velocity are the exact ones turned back into the sector by whole periods, as accurate as the same
    run in the full annulus (both ~2e-5 of the radius: the integrator's error)."""
    rng = np.random.default_rng(1)
    n = 50
    z0 = rng.uniform(2.0, 3.0, n) * np.exp(1j * rng.uniform(0.05, 1.5, n))
    d = 10e-6
    tau = rng.choice([0.01, 0.03, 0.1], n)
    rho = 18 * 1.8e-5 * tau / d**2
    X = np.column_stack([z0.real, z0.imag, np.full(n, 0.1)])
    zT, vT = _solid_body(3.0, z0, tau)
    types = {"inner": "wall", "outer": "wall", "bottom": "symmetry", "top": "symmetry"}
    tr = Tracker(sector_flow, patch_types=types, periodic=[{"patches": ["side1", "side2"], "rotation_axis": [0, 0, 1]}],
                 slip_correction=False, drag="stokes", max_time=3.0)
    assert tr.periodic_notes[0] == ("periodic 'side1' -> 'side2': rotation by 90 deg about the axis (0, 0, 1) "
                                    "through (0, 0, 0) m")
    res = tr.run(X, d, rho)
    assert res.counts["active"] == n
    turns = np.floor(np.angle(zT) % (2 * np.pi) / (np.pi / 2))
    assert set(turns) >= {1.0, 2.0}  # every particle crossed the periodic sides once or twice
    back = np.exp(-1j * turns * np.pi / 2)
    z = res.position[:, 0] + 1j * res.position[:, 1]
    v = res.velocity[:, 0] + 1j * res.velocity[:, 1]
    err = np.abs(z - zT * back) / np.abs(zT)
    assert err.max() < 1e-4, err.max()
    assert (np.abs(v - vT * back) / np.abs(vT)).max() < 1e-3
    full = _rotating(meshgen.annulus((16, 96, 1), r_in=1.0, r_out=5.0, height=0.2, jitter=0.06))
    ref = Tracker(full, patch_types=types, slip_correction=False, drag="stokes", max_time=3.0).run(X, d, rho)
    err_full = np.abs(ref.position[:, 0] + 1j * ref.position[:, 1] - zT) / np.abs(zT)
    assert err.mean() < 2.0 * err_full.mean()


def test_transform_errors(sector_flow):
    types = {"inner": "wall", "outer": "wall", "bottom": "symmetry", "top": "symmetry"}
    # no axis, two flat patches at an angle that are not images of each other: the rotation about their common
    # line does not take one onto the other
    with pytest.raises(PatchError, match=r"faces of 'top' do not land on 'side1' under the rotation"):
        Tracker(sector_flow, patch_types={**types, "side2": "symmetry", "top": "periodic"},
                periodic=[("side1", "top")])
    # an angle that turns side1 away from side2
    with pytest.raises(PatchError, match="do not land"):
        Tracker(sector_flow, patch_types=types,
                periodic=[{"patches": ["side1", "side2"], "rotation_axis": [0, 0, 1], "rotation_angle_deg": -90}])
    # a periodic patch without its partner
    with pytest.raises(InputError, match="'side2' is periodic but has no partner"):
        Tracker(sector_flow, patch_types={**types, "side1": "wall", "side2": "periodic"})
    with pytest.raises(InputError, match="unknown keys"):
        Tracker(sector_flow, patch_types=types, periodic=[{"patches": ["side1", "side2"], "axis": [0, 0, 1]}])
    with pytest.raises(InputError, match="two different patch names"):
        Tracker(sector_flow, patch_types=types, periodic=[("side1", "side1")])


@pytest.fixture(scope="module")
def pipe_flows():
    case = FlowField.from_file(CASE, velocity="U", density=1.2, viscosity=1.8e-5)
    vtk = FlowField.from_file(CASE / "VTK" / "openfoam_pipecyclic_241.vtm", velocity="U", density=1.2,
                              viscosity=1.8e-5)
    return case, vtk


def test_openfoam_cyclicAMI_case(pipe_flows):
    """The tutorial's case folder: side1/side2 are periodic from constant/polyMesh/boundary (cyclicAMI,
    rotational about x; 400 faces on side1, 250 on side2), the angle found from the patches; the foamToVTK export
    gets the same transform, with the axis given or from the case it lies in. Tracers started across the inlet
    end stuck or escaped (none lost: every image of a crossing is found although the two sides are meshed
    differently and the file's coordinates are float32), all inside the sector."""
    case, vtk = pipe_flows
    assert case.patch_file_types["side1"] == case.patch_file_types["side2"] == "periodic"
    assert (np.count_nonzero(case.face_patch == case.patch_index("side1")),
            np.count_nonzero(case.face_patch == case.patch_index("side2"))) == (400, 250)
    io = {"inlet": "inlet", "outlet": "outlet"}
    tr = Tracker(case, patch_types=io, slip_correction=False, max_time=30.0)
    note = "periodic 'side1' -> 'side2': rotation by -90 deg about the axis (1, 0, 0) through (0, 0, 0) m"
    assert tr.periodic_notes[0] == note
    tv = Tracker(vtk, patch_types={**io, "walls": "wall"}, slip_correction=False, max_time=30.0,
                 periodic=[{"patches": ["side1", "side2"], "rotation_axis": [1, 0, 0]}])
    assert tv.periodic_notes[0] == note
    # the export lies in its case (VTK/): the pair and its transform come from the case's boundary file, as the
    # patch types do (mixerVesselAMI2D's export stopped at "patch 'AMI1' is periodic but has no partner")
    assert vtk.patch_file_types["side1"] == "periodic"
    assert Tracker(vtk, patch_types={**io, "walls": "wall"}).periodic_notes[0] == note
    rng = np.random.default_rng(0)
    n = 200
    r = 0.45 * np.sqrt(rng.uniform(0, 1, n))
    th = np.radians(rng.uniform(-44, 44, n))
    X = np.column_stack([np.full(n, 0.02), r * np.sin(th), r * np.cos(th)])
    for t in (tr, tv):
        res = t.run(X, 1e-6, 2650.0)
        assert res.counts["lost"] == 0 and res.counts["active"] == 0
        assert res.counts["stuck"] + res.counts["escaped"] == n
        angle = np.degrees(np.arctan2(res.position[:, 1], res.position[:, 2]))
        assert np.all(np.abs(angle) <= 45.0 + 1e-4)
        # the swirl (2 rad/s for the ~10 s of a pass) turns the tracers through many periods: the ends are spread
        # over the whole sector, not piled at one side
        assert np.ptp(angle[res.fate == 2]) > 60.0


def _seam_points(flow, name):
    from tracking.seams import patch_points

    return patch_points(flow, flow.patch_index(name))


@pytest.mark.parametrize("kind", ["translation", "rotation"])
def test_seam_velocities_are_the_mean_of_both_sides(kind):
    """A conformal seam whose two sides were given one-sided values (the exact field plus d on side a, minus the
    image of d on side b): after the tracker's set-up both hold the exact field (their mean), the other points
    are as read, and the push's records carry the new values."""
    if kind == "translation":
        m = meshgen.box((6, 5, 3), hi=(1.0, 1.0, 0.3), jitter=0.05, seed=2)
        m.point_data["U"] = np.tile([1.0, 2.3, 0.0], (len(m.points), 1))
        flow = FlowField.from_meshio(m, velocity="U", density=1.2, viscosity=1.8e-5)
        a, b, Q = "-y", "+y", np.eye(3)
        kw = {"patch_types": {"-x": "inlet", "+x": "outlet", "-z": "symmetry", "+z": "symmetry"},
              "periodic": [("-y", "+y")]}
    else:
        flow = _rotating(meshgen.sector((6, 8, 1), r_in=1.0, r_out=5.0, height=0.2, angle_deg=90.0))
        a, b, Q = "side1", "side2", np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
        kw = {"patch_types": {"inner": "wall", "outer": "wall", "bottom": "symmetry", "top": "symmetry"},
              "periodic": [{"patches": ["side1", "side2"], "rotation_axis": [0, 0, 1]}]}
    exact = flow.U.copy()
    pa, pb = _seam_points(flow, a), _seam_points(flow, b)
    d = np.array([0.3, -0.2, 0.1])
    flow.U[pa] += d
    flow.U[pb] -= d @ Q.T  # the image of d on b's side
    tr = Tracker(flow, slip_correction=False, **kw)
    assert "made one across the seam (largest change 0.374 m/s" in tr.periodic_notes[1]  # |d|
    np.testing.assert_allclose(flow.U, exact, atol=1e-12)
    tm = flow.mesh
    assert np.array_equal(record_vertices(flow.F), tm.tets)  # the push reads flow.U through these
    Tracker(flow, slip_correction=False, **kw)  # a second tracker on the same flow: nothing moves again
    np.testing.assert_allclose(flow.U, exact, atol=1e-12)


def test_cyclicAMI_seam_jump_shrinks():
    """pipeCyclic's sides are meshed differently (400 and 250 faces): the fluid velocity at random points of side1's
    triangles and the velocity on side2 at their images (rotated back) differ by 0.12 m/s on average as read from
    the case folder (VTK's OpenFOAM reader averages the cells of one side), at 90 % of the points by more than
    0.01 m/s. After the tracker's set-up the mean difference is under a fiftieth of that, and 98 % of the points
    agree to 0.01 m/s (what is left: a few triangles where the seam meets the inlet or the outlet, split along
    other diagonals on the two sides)."""
    from tracking.flow import _interp
    from tracking.locate import record_vertices
    from tracking.seams import _image_tets, patch_points

    flow = FlowField.from_file(CASE, velocity="U", density=1.2, viscosity=1.8e-5)
    rot = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])  # side1 -> side2: -90 deg about x
    g = flow.grid
    tm = flow.mesh
    tris = tm.btri[flow.face_patch[tm.btri_face] == flow.patch_index("side1")]
    w = np.random.default_rng(3).dirichlet(np.ones(3), len(tris))
    X = np.einsum("ij,ijk->ik", w, tm.points[tris])  # a random point on each triangle of side1

    def beside(name):
        on = np.zeros(len(tm.points), dtype=np.int64)
        on[patch_points(flow, flow.patch_index(name))] = 1
        return on

    def jump():
        out = []
        for Y, R, side in ((X.copy(), np.eye(3), "side1"), (X @ rot.T, rot, "side2")):
            Y = np.ascontiguousarray(Y)
            tets = _image_tets(Y, flow.F, record_vertices(flow.F), beside(side), g.origin, g.inv_h, g.dims, g.start,
                               g.items, 1e-3)
            assert (tets >= 0).all()
            v = np.empty((len(Y), 3))
            _interp(flow.F, tm.tets, flow.U, tets, Y, v)
            out.append(v @ R)  # back in side1's frame
        return np.linalg.norm(out[0] - out[1], axis=1)

    before = jump()
    Tracker(flow, patch_types={"inlet": "inlet", "outlet": "outlet"}, slip_correction=False)
    after = jump()
    assert before.mean() > 0.1 and (before > 0.01).mean() > 0.9
    assert after.mean() < before.mean() / 50 and (after > 0.01).mean() < 0.02
    # the axis is on both sides and its own image: the velocity there is along it (what a 90-degree turn keeps)
    axis = np.flatnonzero(np.hypot(tm.points[:, 1], tm.points[:, 2]) < 1e-9)
    assert len(axis) > 10
    assert np.abs(flow.U[axis, 1:]).max() < 1e-4 * np.abs(flow.U[axis, 0]).max()


def test_nearest_faces_without_and_with_a_kd_tree(monkeypatch):
    """periodic._nearest: the chunked brute force (small seams, no scipy.spatial import) and the KD-tree (large
    seams) find the same nearest points and distances as scipy's cKDTree."""
    from scipy.spatial import cKDTree

    import tracking.periodic as periodic

    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(700, 3)), rng.normal(size=(900, 3))
    dist, index = cKDTree(b).query(a)
    for limit in (periodic.BRUTE_FORCE_PAIRS, 700 * 900, 10):  # brute force (chunks of 1 111, 35 rows), KD-tree
        monkeypatch.setattr(periodic, "BRUTE_FORCE_PAIRS", limit)
        d, i = periodic._nearest(a, b)
        assert np.array_equal(i, index) and np.allclose(d, dist, rtol=0, atol=1e-12)


@pytest.mark.parametrize("still", [True, False])
def test_seam_points_on_a_still_wall_take_its_velocity(still):
    """Where a seam meets a wall whose own points (on no other patch) are all at rest, the seam's points on it get
    the wall's velocity, 0 (foamToVTK gives them the coupled patch's value); a moving wall (here solid-body
    rotation, the walls at r = 1 and 5 moving with it) is left to the averaging."""
    m = meshgen.sector((6, 8, 2), r_in=1.0, r_out=5.0, height=0.2, angle_deg=90.0)
    r = np.hypot(m.points[:, 0], m.points[:, 1])
    if still:
        m.point_data["U"] = np.column_stack([0 * r, 0 * r, (r - 1.0) * (5.0 - r)])  # axial, 0 at both walls
    else:
        m.point_data["U"] = np.column_stack([-m.points[:, 1], m.points[:, 0], 0 * r])
    flow = FlowField.from_meshio(m, velocity="U", density=1.2, viscosity=1.8e-5)
    exact = flow.U.copy()
    seam = np.union1d(_seam_points(flow, "side1"), _seam_points(flow, "side2"))
    corners = seam[np.isclose(r[seam], 1.0) | np.isclose(r[seam], 5.0)]
    flow.U[corners] += np.array([0.0, 0.0, 0.7])  # the exporter's junk, the same on both sides
    types = {"inner": "wall", "outer": "wall", "bottom": "symmetry", "top": "symmetry"}
    tr = Tracker(flow, patch_types=types, slip_correction=False,
                 periodic=[{"patches": ["side1", "side2"], "rotation_axis": [0, 0, 1]}])
    if still:
        assert tr.periodic_notes[1].endswith(f"{len(corners)} points on a still wall set to 0 (the file gave up to "
                                             "0.7 m/s)")
        np.testing.assert_allclose(flow.U, exact, atol=1e-12)
    else:
        assert "still wall" not in tr.periodic_notes[1]
        np.testing.assert_allclose(flow.U[corners], exact[corners] + [0.0, 0.0, 0.7], atol=1e-12)


WEDGE = Path(__file__).resolve().parents[1] / "data" / "openfoam_pipewedge"


def test_wedge_axis_is_where_the_two_planes_meet():
    """tracking.periodic.wedge_axis on the sides of a 5-degree sector about z through (0.3, -0.2): that axis
    and a point of it; parallel planes and a curved patch are errors that say what to give."""
    from tracking.periodic import _patch_faces, wedge_axis

    m = meshgen.sector((4, 6, 2), r_in=1.0, r_out=5.0, height=0.2, angle_deg=5.0)
    m.points[:, :2] += (0.3, -0.2)
    flow = _rotating(m)
    a, b = _patch_faces(flow, "side1"), _patch_faces(flow, "side2")
    axis, point = wedge_axis(*a, *b, "here")
    assert abs(abs(axis[2]) - 1.0) < 1e-9
    assert np.allclose(point[:2], (0.3, -0.2), atol=1e-9)
    with pytest.raises(PatchError, match="parallel"):
        wedge_axis(*a, *a, "here")
    with pytest.raises(PatchError, match="must be planes"):
        wedge_axis(*_patch_faces(flow, "outer"), *b, "here")


def test_openfoam_wedge_is_a_periodic_pair():
    """An axisymmetric OpenFOAM case (tests/data/openfoam_pipewedge: pipeCyclic's swirling pipe as a 5-degree
    wedge one cell thick): its two wedge patches are one periodic pair turned by the wedge's angle about the line
    where their planes meet (not mirrors: a mirror reverses a grain's swirl at every crossing, and the swirl then
    throws every grain at the wall). Tracers started across the inlet stay in the wedge, none lost, and the swirl
    (-2 rad/s about x for a ~10 s pass) turns them through many wedges: their circumferential velocity at the end
    keeps the swirl's sign."""
    flow = FlowField.from_file(WEDGE, velocity="U", density=1000.0, viscosity=1e-3)
    assert flow.patch_file_types["side1"] == flow.patch_file_types["side2"] == "periodic"
    tr = Tracker(flow, patch_types={"inlet": "inlet", "outlet": "outlet"}, slip_correction=False, max_time=30.0)
    assert tr.periodic_notes[0].startswith("periodic 'side1' -> 'side2': rotation by -5.0000")
    assert "about the axis (1, 0, -0)" in tr.periodic_notes[0] or "about the axis (1, 0, 0)" in tr.periodic_notes[0]
    rng = np.random.default_rng(0)
    n = 100
    r = 0.45 * np.sqrt(rng.uniform(0.01, 1, n))
    th = np.radians(rng.uniform(-2.4, 2.4, n))
    X = np.column_stack([np.full(n, 0.02), r * np.sin(th), r * np.cos(th)])
    res = tr.run(X, 1e-6, 2650.0)
    assert res.counts["lost"] == 0 and res.counts["active"] == 0
    angle = np.degrees(np.arctan2(res.position[:, 1], res.position[:, 2]))
    assert np.all(np.abs(angle) <= 2.5 + 1e-4)
    escaped = res.fate == 2
    assert escaped.sum() > 20
    pos, vel = res.position[escaped], res.velocity[escaped]
    swirl = (pos[:, 1] * vel[:, 2] - pos[:, 2] * vel[:, 1])  # (r x v) . x: negative for omega = -2 rad/s about x
    assert np.mean(swirl < 0) > 0.9


def test_flat_sides_at_an_angle_need_no_axis():
    """A pair of flat sides that are not parallel (a sector's, or a foamToVTK export of a wedge case, whose types
    are lost) is the rotation about their common line without a rotation_axis; the exported wedge gets the case
    folder's transform."""
    flow = _rotating(meshgen.sector((6, 8, 1), r_in=1.0, r_out=5.0, height=0.2, angle_deg=30.0))
    types = {"inner": "wall", "outer": "wall", "bottom": "symmetry", "top": "symmetry"}
    tr = Tracker(flow, patch_types=types, periodic=[("side1", "side2")], slip_correction=False)
    assert tr.periodic_notes[0] == ("periodic 'side1' -> 'side2': rotation by 30 deg about the axis (0, 0, 1) "
                                    "through (0, 0, 0) m")
    vtk = FlowField.from_file(WEDGE / "VTK" / "openfoam_pipewedge_806.vtm", velocity="U", density=1000.0,
                              viscosity=1e-3)
    tv = Tracker(vtk, patch_types={"inlet": "inlet", "outlet": "outlet", "walls": "wall"}, slip_correction=False,
                 periodic=[("side1", "side2")])
    assert tv.periodic_notes[0].startswith("periodic 'side1' -> 'side2': rotation by -5.0000")


def test_a_particle_moving_along_a_seam_is_not_trapped_on_it():
    """foamToVTK's export of the wedge has no swirl at the wedge planes, so tracers there move along the seam. The
    image of a crossing point is moved off the partner's face (locate.inset): before, a tracer started at r =
    0.3318 m reached a plane at x = 0.72 m and then crossed back and forth between the two patches without moving
    (x = 0.726 m after 1 s, 1 000 legs a step), and the run took minutes. Tracers in the flow's ~1 m/s core
    travel ~1 m in 1 s."""
    vtk = FlowField.from_file(WEDGE / "VTK" / "openfoam_pipewedge_806.vtm", velocity="U", density=1000.0,
                              viscosity=1e-3)
    tr = Tracker(vtk, patch_types={"inlet": "inlet", "outlet": "outlet", "walls": "wall"}, slip_correction=False,
                 periodic=[("side1", "side2")], max_time=1.0)
    rng = np.random.default_rng(4)
    r = np.r_[0.3318, rng.uniform(0.25, 0.35, 19)]
    th = np.radians(np.r_[0.0, rng.uniform(-2.4, 2.4, 19)])
    X = np.column_stack([np.full(len(r), 0.02), r * np.sin(th), r * np.cos(th)])
    res = tr.run(X, 10e-6, 2650.0)
    assert res.counts["active"] == len(r)
    assert res.position[:, 0].min() > 0.9


def _two_rings(n_in, n_out, r_if=3.0):
    """An annulus r 1..5 in two rings meshed apart (their own points at r = r_if, n_in and n_out cells around):
    the inner ring's patch 'if_in' and the outer ring's 'if_out' lie on one circle, each a polygon inscribed in
    it with other vertices, as a rotor's and a stator's zones meet at an AMI."""
    rings = [meshgen.annulus((6, n_in, 1), r_in=1.0, r_out=r_if, jitter=0.0),
             meshgen.annulus((6, n_out, 1), r_in=r_if, r_out=5.0, jitter=0.0, seed=1)]
    m = _meshed_apart(rings, [{"outer": "if_in"}, {"inner": "if_out"}])
    m.point_data["U"] = np.column_stack([-m.points[:, 1], m.points[:, 0], 0 * m.points[:, 0]])
    return FlowField.from_meshio(m, velocity="U", density=1.2, viscosity=1.8e-5)


def _meshed_apart(meshes, renames):
    """meshgen meshes side by side, each with its own points, their patches renamed (``renames``, one dict each)."""
    import meshio

    points, blocks, tags, names, off = [], [], [], {}, 0
    for m, ren in zip(meshes, renames, strict=True):
        back = {int(v[0]): ren.get(k, k) for k, v in m.field_data.items()}
        points.append(m.points)
        for block, tag in zip(m.cells, m.cell_data["patch"], strict=True):
            blocks.append((block.type, block.data + off))
            tags.append(np.array([names.setdefault(back[int(t)], len(names) + 1) if t > 0 else 0 for t in tag]))
        off += len(m.points)
    return meshio.Mesh(np.vstack(points), blocks, cell_data={"patch": tags},
                       field_data={k: np.array([v, 2]) for k, v in names.items()})


def test_interface_between_two_meshes_matches_exact_solution():
    """Two rings meshed apart meet at r = 3 (96 and 80 facets: each one's vertices lie off the other's facets,
    in gaps of up to the 96-gon's sagitta 3 (1 - cos(pi/96)) = 1.6e-3, 0.6 % of the cells' radial size, and in
    overlaps).  A pair of coincident patches is an interface: no transform, and the image of a crossing point goes
    into the nearest tet beside the partner (locate.locate_beside).  Inertial particles in solid-body rotation
    spiral out across it (29 of 40): none is lost, and each ends where the exact solution puts it, within the
    placement's shift at its one crossing (straight onto the partner's face: at most the gap, 5.3e-4 of the
    radius) and the integrator's error (5.7e-5 for those that do not cross).  Measured: 3.7e-4.  On the old code
    (the centroids' 1e-16 m apart taken as a translation, the image located in any tet within 1e-3, the one it
    came from included) none was lost, but the worst ended 1.44 radii from the exact position."""
    flow = _two_rings(96, 80)
    types = {"inner": "wall", "outer": "wall", "bottom": "symmetry", "top": "symmetry"}
    tr = Tracker(flow, patch_types=types, periodic=[("if_in", "if_out")], slip_correction=False, drag="stokes",
                 max_time=3.0)
    assert tr.periodic_notes[0] == "periodic 'if_in' -> 'if_out': none: the two patches coincide (an interface " \
                                   "between two meshes)"
    rng = np.random.default_rng(3)
    n = 40
    z0 = rng.uniform(2.3, 2.95, n) * np.exp(1j * rng.uniform(0.0, 2 * np.pi, n))
    d = 10e-6
    tau = rng.choice([0.05, 0.1], n)
    rho = 18 * 1.8e-5 * tau / d**2
    X = np.column_stack([z0.real, z0.imag, np.full(n, 0.1)])
    zT, _ = _solid_body(3.0, z0, tau)
    res = tr.run(X, d, rho)
    assert res.counts["lost"] == 0 and res.counts["active"] == n
    crossed = np.abs(zT) > 3.0
    assert crossed.sum() >= 20
    z = res.position[:, 0] + 1j * res.position[:, 1]
    err = np.abs(z - zT) / np.abs(zT)
    assert err.max() < 5.3e-4 + 5.7e-5, err.max()


def test_a_closed_interface_is_no_pair_of_planes():
    """periodic._planes_meet on a full ring's interface, whose face normals sum to exactly zero (the
    mixerVesselAMI2D tutorial's AMI): not two planes, and no 0/0 on the way (it printed "warning: invalid value
    encountered in divide")."""
    from tracking.periodic import _planes_meet

    n = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0], [0, -1.0, 0]])
    a = np.ones(4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _planes_meet(n, a, -n, a) is False


def test_sliding_interface_wraps_by_its_periodic_pair():
    """Two channels periodic in y (period 1) meet at x = 1, meshed apart, the second slid by 0.3 in y (OpenFOAM's
    cyclicPeriodicAMI: the oscillatingInletPeriodicAMI2D tutorial's inlet channel moves up and down along its
    outlet channel).  Where the two sides overlap a crossing goes straight on; below y = 0.3 it comes in through
    the second channel's periodic copy one period on.  Tracers in the uniform oblique flow (1, 0.37, 0) leave at
    x = 2 at y = y0 + 0.37 t brought into the second channel's period [0.3, 1.3), exactly (1e-9: the images lie on
    the partner's faces, which are planes)."""
    left = meshgen.box((8, 6, 2), hi=(1.0, 1.0, 0.2), jitter=0.05, seed=2)
    right = meshgen.box((7, 5, 2), lo=(1.0, 0.3, 0.0), hi=(2.0, 1.3, 0.2), jitter=0.05, seed=3)
    m = _meshed_apart([left, right], [{"+x": "if_a", "-y": "ly0", "+y": "ly1", "-z": "lz0", "+z": "lz1"},
                                      {"-x": "if_b", "-y": "ry0", "+y": "ry1", "-z": "rz0", "+z": "rz1"}])
    U = np.array([1.0, 0.37, 0.0])
    m.point_data["U"] = np.tile(U, (len(m.points), 1))
    flow = FlowField.from_meshio(m, velocity="U", density=1.2, viscosity=1.8e-5)
    types = {"-x": "inlet", "+x": "outlet", **{f"{s}z{i}": "symmetry" for s in "lr" for i in "01"}}
    pairs = [("ly0", "ly1"), ("ry0", "ry1"), {"patches": ["if_a", "if_b"], "wrap": ["ry0", "ry1"]}]
    tr = Tracker(flow, patch_types=types, periodic=pairs, drag="stokes", slip_correction=False, max_time=5.0)
    assert tr.periodic_notes[2] == ("periodic 'if_a' -> 'if_b': none where the two patches overlap, the rest one "
                                    "period on or back by 'ry0' <-> 'ry1' (a sliding interface)")
    n = 25
    y0 = np.linspace(0.02, 0.98, n)
    X = np.column_stack([np.full(n, 0.05), y0, np.full(n, 0.1)])
    res = tr.run(X, 10e-6, 2500.0, velocities=np.tile(U, (n, 1)))
    assert res.counts["escaped"] == n
    np.testing.assert_allclose(res.position[:, 0], 2.0, atol=1e-9)
    np.testing.assert_allclose(res.position[:, 1], (y0 + 0.37 * 1.95 - 0.3) % 1.0 + 0.3, atol=1e-9)
    np.testing.assert_allclose(res.time, 1.95, atol=1e-9)
    # and the same runs backwards: the flow reversed, from x = 1.95 back to the inlet at x = 0
    back = Tracker(flow, patch_types={**types, "-x": "outlet", "+x": "inlet"}, periodic=pairs, drag="stokes",
                   slip_correction=False, max_time=5.0)
    flow.U *= -1.0
    Xb = np.column_stack([np.full(n, 1.95), 0.3 + y0, np.full(n, 0.1)])
    res = back.run(Xb, 10e-6, 2500.0, velocities=np.tile(-U, (n, 1)))
    flow.U *= -1.0
    assert res.counts["escaped"] == n
    np.testing.assert_allclose(res.position[:, 1], (0.3 + y0 - 0.37 * 1.95) % 1.0, atol=1e-9)
