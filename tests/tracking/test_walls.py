"""Wall contact, rebounds, symmetry, fates and the wall-model interface."""

import numpy as np
import pytest

from tracking import Impacts, Rebounds, Restitution, Specular, Stick, Tracker, meshgen

from .conftest import flow_from

ALL_WALLS = {n: "wall" for n in ("-x", "+x", "-y", "+y", "-z", "+z")}


def still(m):
    return flow_from(m, lambda p: np.zeros((len(p), 3)))


@pytest.fixture(scope="module")
def closed_box():
    return still(meshgen.box((8, 6, 5), jitter=0.0, seed=2))


def test_closed_box_million_wall_hits_loses_nothing(closed_box):
    rng = np.random.default_rng(7)
    n = 2000
    d = rng.choice([1e-6, 1e-4, 2e-2], n)
    r = d / 2
    X = rng.uniform(0.05, 0.95, (n, 3))
    V = rng.normal(size=(n, 3))
    V /= np.linalg.norm(V, axis=1)[:, None]
    tr = Tracker(closed_box, patch_types=ALL_WALLS, drag=None, default_wall_model=Specular(), courant=0.5,
                 max_time=345.0)
    res = tr.run(X, d, 2500.0, velocities=V)
    assert res.counts == {"active": n, "stuck": 0, "escaped": 0, "lost": 0}
    assert len(res.impacts) >= 1_000_000
    # every particle is inside the box and outside the contact distance of every wall
    lo = np.minimum(res.position, 1 - res.position).min(axis=1)
    assert np.all(lo >= r * (1 - 1e-9))
    # specular: speed conserved; each impact is at one radius from a wall
    assert np.allclose(np.linalg.norm(res.velocity, axis=1), 1.0)
    P = res.impacts.position
    dist = np.minimum(P, 1 - P).min(axis=1)
    assert np.allclose(dist, res.impacts.diameter / 2, rtol=1e-9, atol=1e-12)
    assert np.all((res.impacts.angle > 0) & (res.impacts.angle <= 90))


def _fin_box():
    # [0,2] x [0,1] x [0,0.1]; a solid fin one cell thick at x in [1.0, 1.1], y < 0.8
    nx, ny, nz = 20, 10, 1
    base = meshgen.box_kinds(nx)
    kinds = np.array([[[("X" if (i == 10 and j < 8) else base(i, j, k)) for k in range(nz)]
                       for j in range(ny)] for i in range(nx)])
    return still(meshgen.box((nx, ny, nz), hi=(2.0, 1.0, 0.1), jitter=0.0, kinds=kinds))


@pytest.mark.parametrize("courant", [0.3, 25.0])
def test_no_tunnelling_through_a_wall_one_cell_thick(courant):
    flow = _fin_box()
    tr = Tracker(flow, patch_types={"+x": "outlet", "-z": "symmetry", "+z": "symmetry", "-x": "wall",
                                    "-y": "wall", "+y": "wall", "unnamed": "wall"},
                 drag=None, courant=courant, max_time=10.0)
    r = 0.01
    y0 = np.r_[np.linspace(0.02, 0.78, 77), 0.8 + np.array([-0.5, 0.0, 0.3, 0.7, 0.95, 1.05, 1.5]) * r,
               np.linspace(0.83, 0.98, 16)]
    n = len(y0)
    X = np.column_stack([np.full(n, 0.3), y0, np.full(n, 0.05)])
    res = tr.run(X, 2 * r, 2000.0, velocities=np.tile([7.0, 0.0, 0.0], (n, 1)))
    assert res.counts["lost"] == 0
    blocked = y0 < 0.8 + r
    assert np.all(res.fate[blocked] == 1)
    assert np.all(res.fate[~blocked] == 2)
    assert {res.patch_names[p] for p in res.patch[blocked]} == {"unnamed"}
    # contact on the face, or on the fin's top edge (a circle of radius r around it)
    dy = np.clip(y0[blocked] - 0.8, 0, None)
    x_exact = 1.0 - np.sqrt(r**2 - dy**2)
    assert np.allclose(res.position[blocked, 0], x_exact, atol=1e-9)
    # contact normal: the face normal, or from the fin's top edge to the centre
    log = res.impacts
    order = np.argsort(log.particle)
    n_exact = np.column_stack([-np.sqrt(r**2 - dy**2), dy, 0 * dy]) / r
    assert np.allclose(log.wall_normal[order], n_exact, atol=1e-7)
    assert np.allclose(log.angle[order], np.degrees(np.arcsin(np.sqrt(r**2 - dy**2) / r)), atol=1e-5)


def test_restitution_rebound_and_impact_log(closed_box):
    # towards the floor y=0 at 30 degrees from the wall plane
    v0 = np.array([np.cos(np.radians(30)), -np.sin(np.radians(30)), 0.0])
    d = 1e-3
    X = np.array([[0.2, 0.3, 0.5]])
    tr = Tracker(closed_box, patch_types=ALL_WALLS, drag=None, wall_models={"-y": Restitution(0.5, 0.8)},
                 max_time=0.7)
    res = tr.run(X, d, 1000.0, velocities=v0[None, :])
    log = res.impacts
    assert len(log) == 1 and log.patch_names[log.patch[0]] == "-y"
    assert log.angle[0] == pytest.approx(30.0)
    assert log.speed[0] == pytest.approx(1.0)
    assert np.allclose(log.wall_normal[0], [0, 1, 0])
    tc = (0.3 - d / 2) / v0[1] * -1
    assert log.time[0] == pytest.approx(tc, rel=1e-12)
    v1 = np.array([0.8 * v0[0], 0.5 * -v0[1], 0.0])
    assert np.allclose(res.velocity[0], v1)
    xc = X[0] + v0 * tc
    assert np.allclose(res.position[0], xc + v1 * (0.7 - tc), atol=1e-6)


def test_bouncing_to_rest_then_sliding_under_gravity(closed_box):
    d = 1e-3
    tr = Tracker(closed_box, patch_types=ALL_WALLS, drag=None, gravity=(0, -9.81, 0),
                 default_wall_model=Restitution(0.5, 1.0), max_time=0.6)
    res = tr.run([[0.2, 0.05, 0.5]], d, 1000.0, velocities=[[1.0, 0.0, 0.0]])
    assert res.counts["active"] == 1
    assert len(res.impacts) > 10
    assert res.position[0, 1] == pytest.approx(d / 2, abs=1e-6)  # resting on the floor
    assert res.position[0, 0] == pytest.approx(0.2 + 0.6, abs=1e-6)  # sliding without friction
    assert res.velocity[0, 0] == pytest.approx(1.0)


def test_symmetry_plane_reflects_the_centre():
    flow = still(meshgen.box((6, 6, 3), jitter=0.06))
    tr = Tracker(flow, patch_types={**ALL_WALLS, "+x": "symmetry"}, drag=None, courant=2.0, max_time=1.0)
    res = tr.run([[0.5, 0.5, 0.5]], 1e-2, 1000.0, velocities=[[0.8, 0.1, 0.0]])
    assert res.counts["active"] == 1 and len(res.impacts) == 0
    assert np.allclose(res.position[0], [1.0 - 0.3, 0.6, 0.5], atol=1e-12)
    assert np.allclose(res.velocity[0], [-0.8, 0.1, 0.0])


class SpeedThreshold:
    """A Python wall model: sticks below a normal impact speed, else specular; records what it saw."""

    def __init__(self, v_stick):
        self.v_stick = v_stick
        self.seen = []

    def resolve(self, impacts: Impacts) -> Rebounds:
        self.seen.append(impacts)
        vn = impacts.normal_velocity
        stuck = -vn < self.v_stick
        v = impacts.velocity - 2 * vn[:, None] * impacts.wall_normal
        return Rebounds(stuck, v, None)


def test_python_wall_model_batches_and_fates(closed_box):
    model = SpeedThreshold(0.5)
    tr = Tracker(closed_box, patch_types=ALL_WALLS, drag=None, wall_models={"-x": model},
                 default_wall_model=Stick(), max_time=5.0)
    n = 40
    vx = -np.linspace(0.1, 1.0, n)
    X = np.column_stack([np.full(n, 0.5), np.linspace(0.2, 0.8, n), np.full(n, 0.5)])
    res = tr.run(X, 1e-4, np.linspace(1000, 3000, n), velocities=np.column_stack([vx, 0 * vx, 0 * vx]))
    slow = -vx < 0.5
    assert np.all(res.fate[slow] == 1) and np.all(res.patch[slow] == res.patch_names.index("-x"))
    # fast ones bounced off -x and stuck on +x (default Stick)
    assert np.all(res.fate[~slow] == 1) and np.all(res.patch[~slow] == res.patch_names.index("+x"))
    assert res.patch_counts["-x"]["stuck"] + res.patch_counts["+x"]["stuck"] == n
    imp = model.seen[0]
    assert isinstance(imp, Impacts) and imp.spin is None
    assert np.allclose(imp.wall_normal, [1, 0, 0])
    assert np.allclose(imp.diameter, 1e-4)
    assert np.allclose(imp.density, np.linspace(1000, 3000, n)[imp.particle])
    assert np.allclose(imp.time, (0.5 - 0.5e-4) / -vx[imp.particle])
    log = res.impacts
    assert len(log) == n + np.count_nonzero(~slow)
    assert log.stuck.sum() == n


def test_injection_outside_mesh_is_reported_lost(closed_box):
    tr = Tracker(closed_box, patch_types=ALL_WALLS, drag=None, max_time=0.1)
    res = tr.run([[0.5, 0.5, 0.5], [1.5, 0.5, 0.5]], 1e-5, 1000.0, velocities=np.zeros((2, 3)))
    assert res.counts == {"active": 1, "stuck": 0, "escaped": 0, "lost": 1}
    assert "not inside the mesh" in res.lost_reason[1]


@pytest.mark.parametrize("courant", [0.3, 3.0, 30.0])
def test_random_shots_stick_at_one_radius_at_any_courant(courant):
    flow = still(meshgen.box((8, 8, 8), jitter=0.06, seed=9))  # flat outer walls, jittered interior
    rng = np.random.default_rng(int(courant * 10))
    n = 5000
    X = rng.uniform(0.001, 0.999, (n, 3))
    d = 10 ** rng.uniform(-6, -2.5, n)
    tr = Tracker(flow, patch_types=ALL_WALLS, drag=None, courant=courant, max_time=10.0)
    res = tr.run(X, d, 2000.0, velocities=rng.normal(size=(n, 3)))
    assert res.counts["lost"] == 0 and res.counts["stuck"] >= n - 10
    start = np.minimum(X, 1 - X).min(axis=1)
    ok = (res.fate == 1) & (start > d / 2)  # those not injected overlapping a wall
    dist = np.minimum(res.position, 1 - res.position).min(axis=1)
    assert np.allclose(dist[ok], d[ok] / 2, rtol=1e-8)


def test_results_do_not_depend_on_threads_or_batching(closed_box):
    import numba

    rng = np.random.default_rng(5)
    n = 500
    X = rng.uniform(0.05, 0.95, (n, 3))
    V = rng.normal(size=(n, 3))
    tr = Tracker(closed_box, patch_types=ALL_WALLS, drag="stokes", gravity=(0, -9.81, 0),
                 default_wall_model=Restitution(0.6, 0.8), max_time=1.0)
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = tr.run(X, 50e-6, 2000.0, velocities=V)
    finally:
        numba.set_num_threads(old)
    every = tr.run(X, 50e-6, 2000.0, velocities=V)
    half = tr.run(X[::2], 50e-6, 2000.0, velocities=V[::2])
    assert np.array_equal(one.position, every.position) and np.array_equal(one.fate, every.fate)
    assert np.array_equal(every.position[::2], half.position)
    assert one.counts["lost"] == 0 and len(one.impacts) == len(every.impacts) > 0


@pytest.mark.parametrize("rmax", [0.0, 0.013, 0.2])
def test_near_wall_flags_found_from_the_walls_are_the_brute_force_ones(rmax):
    """The near-wall flags, found from the wall triangles through the tet grid, are exactly those of testing every
    tet's box grown by rmax against every wall triangle's box (the same float expressions), on a jittered mesh
    with walls on three sides only."""
    flow = still(meshgen.box((7, 6, 5), jitter=0.1, seed=3))
    kinds = dict.fromkeys(flow.patch_names, "symmetry") | {"-x": "wall", "+y": "wall", "+z": "wall"}
    tr = Tracker(flow, patch_types=kinds)
    W, tm = tr.walls, flow.mesh
    got = W.near_wall(tm.points, tr.rec_tets, rmax, flow.grid)
    P = tm.points[tm.tets]
    lo, hi = P.min(axis=1) - rmax, P.max(axis=1) + rmax
    tlo, thi = W.tlo[W.ids], W.thi[W.ids]
    overlap = ~((tlo[None] > hi[:, None]) | (thi[None] < lo[:, None])).any(axis=2)
    want = overlap.any(axis=1)
    assert 0 < want.sum() < len(want) or rmax == 0.2
    assert np.array_equal(got, want)


def groove(angle_deg=30.0):
    """A box sheared so that its -x face leans over the floor: along z, a groove of angle_deg between the floor
    (y = 0) and that face (through x = y cot(angle)); every side a wall."""
    c = 1.0 / np.tan(np.radians(angle_deg))
    return still(meshgen.mixed_block((6, 4, 6), meshgen.box_kinds(6), lambda u, v, w: (u + c * v, v, 2.0 * w)))


@pytest.mark.parametrize("angle_deg", [3.0, 10.0, 30.0, 60.0])
def test_a_grain_pressed_into_a_groove_slides_along_its_crease(angle_deg):
    """Gravity into a groove of 3 to 60 degrees, and 2 m/s2 along it. The walls are frictionless (e_t = 1) and
    their normals have no z part, so z(t) = z0 + g_z t^2 / 2 exactly (g_z buoyant: (1 - 1.2/2500) 2 m/s2), and
    the grain ends in the groove touching both walls, r / sin(angle / 2) from the crease. Steps of 1 ms: a contact
    is found on the step's straight chord, ~a dt^2 / 8 off the parabola. Sliding along each wall in turn, the
    rest of a step bounced between the two, losing a factor cos(angle) of its part into the walls per leg: in the
    3-degree groove that ran into the 1000-leg limit of every step, and the wedged grain stayed where it was
    (z 0.303 m instead of 0.550 m; the motorBike tutorial's crevices). It now slides along the crease
    (tracking/push.py)."""
    half = np.radians(angle_deg / 2)
    bisector = np.array([np.cos(half), np.sin(half), 0.0])
    g = np.array([0.0, 0.0, 2.0]) - 9.81 * bisector
    d, t_end, z0, gz = 1e-3, 0.5, 0.3, 2.0 * (1.0 - 1.2 / 2500.0)
    tr = Tracker(groove(angle_deg), patch_types=ALL_WALLS, drag=None, gravity=tuple(g),
                 default_wall_model=Restitution(0.3, 1.0), max_time=t_end, max_step=1e-3)
    res = tr.run([0.02 * bisector + [0.0, 0.0, z0]], d, 2500.0, velocities=[[0.0, 0.0, 0.0]])
    assert res.counts["active"] == 1 and len(res.impacts) >= 20  # then it slides (max_bounces)
    assert res.position[0, 2] == pytest.approx(z0 + 0.5 * gz * t_end**2, abs=1e-5)
    assert res.velocity[0, 2] == pytest.approx(gz * t_end, rel=1e-9)
    assert np.linalg.norm(res.position[0, :2]) == pytest.approx(0.5 * d / np.sin(half), rel=1e-2)
    assert res.steps[0] == pytest.approx(500, abs=30)
