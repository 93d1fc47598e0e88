"""near_wall_velocity (tracking/push.py _wall_normal_quadratic): a tracer carried straight at a wall through the
wall tets of a hex layer, against the closed forms of the linear and the quadratic near-wall velocity."""

import math
from pathlib import Path

import numpy as np
import pytest

from tracking import FlowField, Stick, Tracker, meshgen
from tracking.errors import InputError

from .conftest import flow_from

W = 1.0  # m/s towards the wall z = 0, at every point off it
H = 0.25  # the first layer's height: its cell centres, at z_c = H/2, carry the vertex mean -W/2
TYPES = {"-z": "wall", "+z": "inlet", "-x": "symmetry", "+x": "symmetry", "-y": "symmetry", "+y": "symmetry"}


def _layer_flow():
    m = meshgen.box((4, 4, 4), jitter=0.0, kinds=lambda i, j, k: "H")
    return flow_from(m, lambda p: np.where(p[:, 2:3] > 0.0, [[0.0, 0.0, -W]], 0.0), density=1.2, viscosity=1.8e-5)


def _run(mode, t):
    flow = _layer_flow()
    # linear: u(t) along the step from the tet gradient (analytic2, exact for this linear field up to the
    # exponential's round-off); quadratic: u frozen over steps of 1 % of the way to the wall (the tet gradient
    # does not carry the near-wall correction)
    tr = Tracker(flow, patch_types=TYPES, drag="stokes", slip_correction=False, courant=0.01, near_wall_velocity=mode,
                 scheme="analytic2" if mode == "linear" else "analytic", max_time=t)
    # above points of the wall faces' fan triangles near the face centres (0.375, 0.375): in the wall tets, the
    # cell centre their only vertex off the wall (lambda_c = z / z_c)
    X = np.array([[0.375 + a, 0.375 + b, 0.06] for a, b in ((0.02, 0.05), (0.05, 0.02), (-0.02, -0.05))])
    res = tr.run(X, 1e-7, 1000.0, velocities=np.tile([0.0, 0.0, -W / 2 * 0.06 / (H / 2)], (len(X), 1)))
    assert np.allclose(res.position[:, :2], X[:, :2], atol=1e-12)  # straight down
    return res


def _heights(mode, t):
    res = _run(mode, t)
    assert res.counts == {"active": 3, "stuck": 0, "escaped": 0, "lost": 0}
    return res.position[:, 2]


@pytest.mark.parametrize("t", [0.1, 0.5])
def test_linear_interpolation_brings_the_tracer_down_exponentially(t):
    zc, z0 = H / 2, 0.06
    # dz/dt = -(W/2) z/z_c: z = z0 exp(-W t / (2 z_c))
    assert _heights("linear", t) == pytest.approx(z0 * math.exp(-W * t / (2 * zc)), rel=0.02)


@pytest.mark.parametrize("t", [0.1, 0.5, 5.0])
def test_quadratic_near_wall_velocity_brings_it_down_as_one_over_t(t):
    zc, z0 = H / 2, 0.06
    # dz/dt = -(W/2) (z/z_c)^2: 1/z = 1/z0 + W t / (2 z_c^2); steps of `courant` of the way to the wall
    exact = 1.0 / (1.0 / z0 + W * t / (2 * zc * zc))
    assert _heights("quadratic", t) == pytest.approx(exact, rel=0.02)
    if t == 5.0:  # the linear interpolation's tracer has touched the wall (its radius 5e-8 m) by then
        lin = _run("linear", t)
        assert lin.counts["stuck"] == 3
        assert lin.time == pytest.approx(2 * zc / W * math.log(z0 / 5e-8), rel=0.01)


def test_bad_near_wall_velocity_is_refused():
    with pytest.raises(InputError, match="near_wall_velocity='cubic'"):
        Tracker(_layer_flow(), patch_types=TYPES, near_wall_velocity="cubic", max_time=1.0)


CYCLONE = Path(__file__).resolve().parents[1] / "data" / "openfoam_cyclone"


@pytest.mark.skipif(not (CYCLONE / "case.foam").exists(), reason="openfoam_cyclone data missing")
def test_on_the_snapped_cyclone_fewer_tracers_reach_the_wall():
    """OpenFOAM's cyclone tutorial on a coarse box (tests/data/openfoam_cyclone, first cells ~50 mm): the wall
    cells' centre velocities have normal components, which the linear interpolation carries down to the wall."""
    flow = FlowField.from_file(CYCLONE, density=1.2, viscosity=1.88e-5)
    rng = np.random.default_rng(1)
    X = np.column_stack([np.full(200, 0.549), rng.uniform(0.26, 0.44, 200), rng.uniform(0.61, 0.99, 200)])
    stuck = {}
    for mode in ("linear", "quadratic"):
        tr = Tracker(flow, patch_types={"inlet": "inlet", "outlet": "outlet"}, drag="schiller_naumann",
                     wall_models={"walls": Stick()}, near_wall_velocity=mode, max_time=1.0)
        res = tr.run(X, 1e-6, 2650.0, velocities=np.tile([-10.0, 0.0, 0.0], (len(X), 1)))
        assert res.counts["lost"] == 0
        stuck[mode] = res.counts["stuck"]
    assert stuck["quadratic"] < 0.5 * stuck["linear"]
    assert tr.wall_point_normal.shape == (len(flow.mesh.points), 3)
    on = np.linalg.norm(tr.wall_point_normal, axis=1) > 0
    assert np.allclose(np.linalg.norm(tr.wall_point_normal[on], axis=1), 1.0)
