"""Turbulent dispersion (tracking/dispersion): DRW and CRW tracer diffusivity against the exact expressions,
dispersion off = the trajectories of the code before dispersion existed, reproducible random streams
(threads, batching), and the errors on bad k / epsilon / omega fields."""

import os
import warnings

import numba
import numpy as np
import pytest

from tracking import FlowField, FlowFieldError, InputError, Restitution, Tracker, meshgen
from tracking import Tracker as _Tracker
from tracking.dispersion import DispersionState

HERE = os.path.dirname(os.path.abspath(__file__))
SIGMA2, T_L = 0.01, 0.01  # <u'^2> = 2k/3 [m2/s2] and T_L = C_L k/epsilon [s] of the homogeneous box below
K_HOM, EPS_HOM = 1.5 * SIGMA2, 0.15 * 1.5 * SIGMA2 / T_L


def homogeneous_box(side="symmetry", k=K_HOM, eps=EPS_HOM, omega=None):
    """6 x 2 x 2 m box, uniform U = (1, 0, 0) m/s, constant k and epsilon (or omega)."""
    m = meshgen.box((6, 4, 4), lo=(0, -1, -1), hi=(6.0, 1, 1), jitter=0.05, seed=4)
    n = len(m.points)
    m.point_data["U"] = np.tile([1.0, 0, 0], (n, 1))
    m.point_data["k"] = np.full(n, k)
    if omega is None:
        m.point_data["epsilon"] = np.full(n, eps)
    else:
        m.point_data["omega"] = np.full(n, omega)
    flow = FlowField.from_meshio(m)
    types = {"-x": "inlet", "+x": "outlet"} | {p: side for p in ("-y", "+y", "-z", "+z")}
    return flow, types


@pytest.fixture(scope="module")
def hom():
    return homogeneous_box()


def mean_square_displacement(res, X, T):
    """Mean over particles of the squared displacement from the mean-flow path, averaged over the 3
    components, and its standard error (from the particles' own scatter: the per-particle mean of the three
    components is one independent sample)."""
    dx = res.position - X - np.array([1.0, 0.0, 0.0]) * T
    q = (dx**2).mean(axis=1)
    return q.mean(), q.std() / np.sqrt(len(q))


@pytest.mark.parametrize("lifetime", ["fixed", "random"])
def test_drw_tracer_diffusivity(hom, lifetime):
    """Tracers (tau_p = 3e-4 T_L) in homogeneous turbulence.  Fixed lifetime tau_e = 2 T_L, eddies
    uncorrelated: at t = m tau_e the displacement variance per component is exactly <u'^2> tau_e t (sum of m
    Gaussian eddy displacements), i.e. D = <u'^2> tau_e / 2 = (2k/3) T_L.  Exponential lifetime (mean T_L):
    the velocity seen is a Poisson-renewed, memoryless signal with autocorrelation <u'^2> exp(-t/T_L), so
    the variance is 2 <u'^2> T_L^2 (t/T_L - 1 + exp(-t/T_L)) (Taylor 1921), D = (2k/3) T_L.
    20 000 tracers, T = 100 T_L: the standard error of the mean square is 0.58 % (exactly sqrt(2/(3N)) for
    the Gaussian fixed case); we require agreement within 4 standard errors."""
    flow, types = hom
    n, T = 20000, 100 * T_L
    X = np.tile([0.5, 0.0, 0.0], (n, 1))
    tr = Tracker(flow, patch_types=types, drag="stokes", slip_correction=False, dispersion="drw",
                 dispersion_lifetime=lifetime, seed=7, max_time=T)
    res = tr.run(X, 1e-6, 1000.0)
    assert res.counts["active"] == n
    msd, se = mean_square_displacement(res, X, T)
    if lifetime == "fixed":
        exact = SIGMA2 * 2 * T_L * T
        assert np.all(res.dispersion_state.counter == 50)  # T / tau_e eddies, one step each
    else:
        exact = 2 * SIGMA2 * T_L**2 * (T / T_L - 1 + np.exp(-T / T_L))
        assert abs(res.dispersion_state.counter.mean() - T / T_L) < 4 * np.sqrt(T / T_L / n) + 1.0
    assert se / exact < 0.01
    assert abs(msd - exact) < 4 * se, (msd, exact, se)


def test_crw_tracer_diffusivity_far_from_walls(hom):
    """CRW without walls: eta is an Ornstein-Uhlenbeck process with time T_L, advanced exactly over steps of
    h = 0.3 T_L (courant x T_L) and held over each step.  The sampled AR(1) velocity (rho = exp(-h/T_L)) gives
    the displacement variance h^2 <u'^2> [M (1+rho)/(1-rho) - 2 rho (1 - rho^M)/(1-rho)^2] after M steps, i.e.
    D -> (2k/3) T_L (1 + O((h/T_L)^2)), 0.7 % above at h = 0.3 T_L."""
    flow, types = hom
    n, T = 20000, 100 * T_L
    X = np.tile([0.5, 0.0, 0.0], (n, 1))
    tr = Tracker(flow, patch_types=types, drag="stokes", slip_correction=False, dispersion="crw", seed=7,
                 max_time=T)
    res = tr.run(X, 1e-6, 1000.0)
    msd, se = mean_square_displacement(res, X, T)
    h = 0.3 * T_L
    rho, M = np.exp(-h / T_L), T / h
    exact = h**2 * SIGMA2 * (M * (1 + rho) / (1 - rho) - 2 * rho * (1 - rho**M) / (1 - rho) ** 2)
    assert abs(exact / (2 * SIGMA2 * T_L * T) - 1) < 0.01
    assert se / exact < 0.01
    assert abs(msd - exact) < 4 * se, (msd, exact, se)


def off_case_runs(tracking):
    """The scenario of the reference file tests/data/dispersion_off_reference.npz, written by this function
    with the tracker of commit 32e990f (before dispersion existed)."""
    m = tracking.meshgen.box((8, 6, 5), jitter=0.05, seed=11)
    p = m.points
    m.point_data["U"] = np.column_stack([1.0 + 0.5 * np.sin(np.pi * p[:, 1]), 0.8 * (p[:, 2] - 0.5),
                                         -0.8 * (p[:, 1] - 0.5)])
    flow = tracking.FlowField.from_meshio(m, velocity="U")
    types = {"-x": "inlet", "+x": "outlet", "-y": "wall", "+y": "wall", "-z": "wall", "+z": "wall"}
    rng = np.random.default_rng(3)
    n = 300
    X = np.column_stack([rng.uniform(0.05, 0.5, n), rng.uniform(0.05, 0.95, n), rng.uniform(0.05, 0.95, n)])
    d = rng.choice([20e-6, 50e-6, 100e-6], n)
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name, kw in (("a2", dict(drag="schiller_naumann", gravity=(0, -9.81, 0), scheme="analytic2")),
                         ("ad", dict(drag="schiller_naumann", lift="saffman_mei", magnus=True, rotational_drag=True,
                                     scheme="adaptive"))):
            tr = tracking.Tracker(flow, patch_types=types, wall_models={w: tracking.Restitution(0.7, 0.9)
                                  for w in ("-y", "+y", "-z", "+z")}, max_time=2.0, **kw)
            res = tr.run(X, d, 2000.0)
            out[name + "_position"] = res.position
            out[name + "_velocity"] = res.velocity
            out[name + "_time"] = res.time
            out[name + "_steps"] = res.steps
            out[name + "_fate"] = res.fate
            out[name + "_impacts"] = np.array(len(res.impacts))
    return out


def test_dispersion_off_gives_the_old_trajectories():
    """The tracks of the tracker before dispersion (1396 and 671 wall impacts, SN drag with gravity /
    Saffman-Mei lift, Magnus and rotational drag, analytic2 and adaptive): every step count, fate and impact
    count exactly, the end states to round-off.

    Bit for bit holds only on the CPU that wrote the file: numba compiles for the host CPU and glibc picks its
    exp/pow/expm1 code by CPU feature, so on an AMD EPYC (2026-12-17) the same code ended 125 of 300 positions
    up to 2.9e-16 m away (velocities 1.6e-13 m/s, times 7.8e-16 s) with the same steps, fates and impacts.  The
    tolerances are ~1000x that; any change of the arithmetic that dispersion-off must not make (an extra
    random or force term) moves the steps and the end states by far more.

    One deliberate change since (2026-12-17, the groove rule of tracking/push.py): particles 4, 28 and 172 of
    "a2" slide out along the edge where the -y and +z walls meet, and the slide no longer leaves them a velocity
    into the first of the two walls (0.39 m/s into +z before). Their end velocities and times in the file are
    those of the new rule (times 4e-6 to 1e-4 s earlier); their steps, fates and positions, and every other
    particle, are as written by 32e990f.

    A second (2026-12-17, tracking/push.py MAX_RECEDING): a contact whose velocity leaves the wall is no longer an
    impact.  The old run sent 530 of its 1123 "a2" impacts and 260 of 549 "ad" ones to the wall model receding,
    and the Restitution wall turned them into the wall.  Exactly the 53 "a2" and 26 "ad" particles that had such
    contacts changed; their rows (steps, positions, velocities, times) and the impact counts (1123 -> 1396,
    549 -> 671: they bounce on instead of being pushed into the wall and sliding) are the new code's.  Every fate
    is unchanged, and every other particle is as written by 32e990f."""
    import tracking
    import tracking.meshgen  # noqa: F401

    ref = np.load(os.path.join(HERE, "..", "data", "dispersion_off_reference.npz"))
    out = off_case_runs(tracking)
    for key in ref.files:
        if key.endswith(("_steps", "_fate", "_impacts")):
            assert np.array_equal(out[key], ref[key]), key
        else:  # positions in a unit box (m), velocities ~1 m/s, times <= 2 s
            atol = {"position": 1e-13, "velocity": 1e-10, "time": 1e-13}[key.split("_", 1)[1]]
            np.testing.assert_allclose(out[key], ref[key], rtol=0, atol=atol, err_msg=key)


@pytest.fixture(scope="module")
def walled():
    """A turbulent box with walls on four sides and shear: rebounds, wall distances, gradients."""
    m = meshgen.box((8, 6, 5), jitter=0.05, seed=12)
    p = m.points
    n = len(m.points)
    m.point_data["U"] = np.column_stack([1.0 + 0.5 * np.sin(np.pi * p[:, 1]), 0.2 * (p[:, 2] - 0.5),
                                         -0.2 * (p[:, 1] - 0.5)])
    m.point_data["k"] = 0.02 + 0.05 * p[:, 1] * (1 - p[:, 1])
    m.point_data["omega"] = np.full(n, 30.0)
    flow = FlowField.from_meshio(m)
    types = {"-x": "inlet", "+x": "outlet", "-y": "wall", "+y": "wall", "-z": "wall", "+z": "wall"}
    return flow, types


@pytest.mark.parametrize("model", ["drw", "crw"])
def test_same_seed_same_tracks_on_any_threads_and_batches(walled, model):
    """Counter-based streams: 1 or 2 numba threads, one call or the cloud split unevenly into three calls
    (global ids passed), give the same tracks, bit for bit; another seed gives other tracks."""
    flow, types = walled
    rng = np.random.default_rng(5)
    n = 400
    X = rng.uniform(0.05, 0.6, (n, 3))
    d = rng.choice([5e-6, 30e-6], n)
    tr = Tracker(flow, patch_types=types, drag="schiller_naumann", dispersion=model, seed=3,
                 default_wall_model=Restitution(0.7, 0.9), max_time=0.5)
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = tr.run(X, d, 2000.0)
    finally:
        numba.set_num_threads(old)
    every = tr.run(X, d, 2000.0)
    assert one.counts["lost"] == 0 and len(one.impacts) > 0
    assert np.array_equal(one.position, every.position) and np.array_equal(one.velocity, every.velocity)
    assert np.array_equal(one.dispersion_state.fluctuation, every.dispersion_state.fluctuation)
    pos = np.zeros_like(X)
    first, second = np.arange(0, n, 3), np.arange(1, n, 3)[:50]
    for ids in (first, second, np.setdiff1d(np.arange(n), np.r_[first, second])):
        part = tr.run(X[ids], d[ids], 2000.0, ids=ids)
        pos[ids] = part.position
    assert np.array_equal(pos, every.position)
    other = Tracker(flow, patch_types=types, drag="schiller_naumann", dispersion=model, seed=4,
                    default_wall_model=Restitution(0.7, 0.9), max_time=0.5).run(X, d, 2000.0)
    assert not np.array_equal(other.position, every.position)


def test_state_carries_across_calls(walled):
    """A particle tracked in two calls (state and time passed on) continues its eddy: the second call does
    not redraw it (counter unchanged until the eddy ends) and the tracks stay finite."""
    flow, types = walled
    X = np.tile([0.3, 0.5, 0.5], (50, 1))
    tr = Tracker(flow, patch_types=types, dispersion="drw", seed=1, max_time=0.05)
    a = tr.run(X, 1e-6, 1000.0)
    st = a.dispersion_state
    assert np.all(st.counter >= 1) and np.all(np.isfinite(st.fluctuation))
    b = tr.run(a.position, 1e-6, 1000.0, velocities=a.velocity, times=a.time, max_time=0.1,
               dispersion_state=st.take(np.arange(50)))
    assert np.all(b.dispersion_state.counter >= st.counter) and b.counts["lost"] == 0
    with pytest.raises(InputError, match="dispersion_state"):
        tr.run(X[:3], 1e-6, 1000.0, dispersion_state=DispersionState.fresh(4))
    with pytest.raises(InputError, match="ids"):
        tr.run(X[:3], 1e-6, 1000.0, ids=[0, 1, -2])


def test_omega_is_epsilon_over_cmu_k():
    """omega gives epsilon = 0.09 k omega: the same tracks as the equivalent epsilon field."""
    omega = 40.0
    fe, types = homogeneous_box(eps=0.09 * K_HOM * omega)
    fo, _ = homogeneous_box(omega=omega)
    X = np.tile([0.5, 0.0, 0.0], (200, 1))
    kw = dict(patch_types=types, dispersion="drw", seed=2, max_time=0.3)
    a = Tracker(fe, **kw).run(X, 1e-6, 1000.0)
    b = Tracker(fo, turbulence={"k": "k", "omega": "omega"}, **kw).run(X, 1e-6, 1000.0)
    assert np.allclose(a.position, b.position, rtol=0, atol=1e-12)


def test_bad_turbulence_fields_are_clear_errors():
    m = meshgen.box((3, 3, 3), jitter=0.0)
    n = len(m.points)
    m.point_data["U"] = np.zeros((n, 3))
    k = np.full(n, 0.1)
    k[7] = -0.003
    m.point_data["k"] = k
    m.point_data["epsilon"] = np.full(n, 1.0)
    eps_nan = np.full(n, 1.0)
    eps_nan[4] = np.nan
    m.point_data["eps_nan"] = eps_nan
    m.point_data["k_ok"] = np.full(n, 0.1)
    eps_zero = np.full(n, 1.0)
    eps_zero[5] = 0.0
    m.point_data["eps_zero"] = eps_zero
    flow = FlowField.from_meshio(m)
    walls = {p: "wall" for p in flow.patch_names}

    def Tracker(flow, **kw):  # noqa: N802 (the tracker, with the box's patches typed)
        return _Tracker(flow, patch_types=walls, **kw)

    with pytest.raises(FlowFieldError, match=r"k array 'k' has 1 negative point values, the lowest -0.003"):
        Tracker(flow, dispersion="drw")
    with pytest.raises(FlowFieldError, match=r"'eps_nan' has 1 non-finite"):
        Tracker(flow, dispersion="drw", turbulence={"k": "k_ok", "epsilon": "eps_nan"})
    with pytest.raises(FlowFieldError, match=r"epsilon array 'eps_zero' is 0 at 1 points where k > 0"):
        Tracker(flow, dispersion="crw", turbulence={"k": "k_ok", "epsilon": "eps_zero"})
    with pytest.raises(FlowFieldError, match=r"'nope' not found.*it has point data"):
        Tracker(flow, dispersion="drw", turbulence={"k": "nope"})
    with pytest.raises(InputError, match="not both"):
        Tracker(flow, dispersion="drw", turbulence={"k": "k_ok", "epsilon": "epsilon", "omega": "epsilon"})
    with pytest.raises(InputError, match="dispersion="):
        Tracker(flow, dispersion="lrw", turbulence={"k": "k_ok"})
    with pytest.raises(InputError, match="dispersion_lifetime"):
        Tracker(flow, dispersion="drw", turbulence={"k": "k_ok"}, dispersion_lifetime="long")
    Tracker(flow, dispersion="drw", turbulence={"k": "k_ok"})  # k_ok + 'epsilon' found by name: fine


def test_wall_distance_is_exact_against_brute_force():
    """The hierarchy's branch and bound = the minimum over all triangles (random soup of triangles of very
    different sizes, points near and far); the point-triangle distance itself against dense sampling."""
    from tracking.dispersion.wall_distance import _closest_on_triangle, nearest_wall

    @numba.njit
    def brute(P, tri):
        out = np.full(len(P), np.inf)
        for i in range(len(P)):
            for t in range(len(tri)):
                c0, c1, c2 = _closest_on_triangle(P[i, 0], P[i, 1], P[i, 2], tri[t, 0], tri[t, 1], tri[t, 2])
                out[i] = min(out[i], np.sqrt((P[i, 0] - c0) ** 2 + (P[i, 1] - c1) ** 2 + (P[i, 2] - c2) ** 2))
        return out

    rng = np.random.default_rng(0)
    nt = 300
    centres = rng.uniform(-1, 1, (nt, 3))
    size = 10 ** rng.uniform(-3, 0, nt)
    tri = centres[:, None, :] + size[:, None, None] * rng.normal(size=(nt, 3, 3))
    nrm = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    P = np.vstack([rng.uniform(-1.5, 1.5, (400, 3)), tri[:50, 0] + 1e-4 * rng.normal(size=(50, 3))])
    d, direction, near = nearest_wall(P, tri, nrm)
    assert np.array_equal(d, brute(P, tri))
    assert np.allclose(np.linalg.norm(direction, axis=1), 1.0)
    a, b = np.meshgrid(np.linspace(0, 1, 301), np.linspace(0, 1, 301))
    inside = a + b <= 1
    for i in range(20):  # sampled distance >= exact, and within the sampling resolution of it
        t = tri[i]
        pts = t[0] + a[inside][:, None] * (t[1] - t[0]) + b[inside][:, None] * (t[2] - t[0])
        sampled = np.linalg.norm(pts - P[i], axis=1).min()
        exact = np.linalg.norm(P[i] - np.array(_closest_on_triangle(P[i, 0], P[i, 1], P[i, 2], t[0], t[1], t[2])))
        assert exact <= sampled + 1e-15 and sampled - exact < 0.01 * np.ptp(t, axis=0).max()


CHANNEL = os.path.join(HERE, "..", "..", "cases", "channel_deposition")


@pytest.fixture(scope="module")
def channel():
    import sys

    sys.path.insert(0, CHANNEL)
    import run_study

    flow, meta = run_study.load()
    return run_study, flow, meta


def test_channel_friction_velocity_and_well_mixed_tracers(channel):
    """On the OpenFOAM channel (Launder-Sharma, first cell y+ 0.2): u_tau from the first cell by Spalding's law
    equals boundaryFoam's; tracers (tau+ = 0.1) released uniformly stay uniform near the wall with the CRW
    (its drift correction: the well-mixed condition), while the isotropic DRW, without one, piles them up in
    the viscous sublayer (the cause of its overprediction of deposition at small tau+)."""
    run_study, flow, meta = channel
    tr = Tracker(flow, patch_types=run_study.TYPES, dispersion="crw")
    assert np.allclose(tr.turb[:, 6], meta["u_tau"], rtol=1e-3)
    y_plus = meta["u_tau"] / meta["nu"]
    share = {}
    for model, n, t_plus in (("crw", 3000, 500.0), ("drw", 1000, 300.0)):
        t_dep, _, X = run_study.deposition(flow, meta, model, 0.1, n, t_plus, seed=2)
        air = ~np.isfinite(t_dep)
        y = X[air, 1] - flow.lo[1]
        wall_units = np.minimum(y, 2 * meta["h"] - y) * y_plus
        share[model] = np.mean(wall_units < 10.0) / (10.0 / meta["Re_tau"])  # C(y+ < 10) / C_uniform
    assert 0.7 < share["crw"] < 1.4, share  # 3000 tracers: ~80 expected below y+ 10 (Poisson 11 %)
    assert share["drw"] > 4.0, share


def test_channel_deposition_study_reduced(channel, tmp_path):
    """run_study.py --reduced: V+ against Wood's (1981) correlation.  The DRW overpredicts by orders of magnitude
    at small tau+ (no near-wall anisotropy, no drift correction); the CRW is far below it there; both approach
    the inertia-moderated plateau at tau+ = 100; the CRW follows 4.5e-4 tau+^2 at tau+ = 10."""
    run_study, _, _ = channel
    rows = run_study.main(["--reduced", "--output", str(tmp_path)])
    assert (tmp_path / "deposition_velocity.csv").is_file() and (tmp_path / "deposition_velocity.png").is_file()
    v = {(r["model"], r["tau_plus"]): r["V_plus"] for r in rows}
    wood = run_study.wood_1981
    assert v["drw", 0.3] > 100 * wood(0.3)
    assert v["crw", 0.3] < 0.1 * v["drw", 0.3]
    for model in ("drw", "crw"):
        assert 0.5 * wood(100) < v[model, 100.0] < 2 * wood(100)
    assert wood(10) / 3 < v["crw", 10.0] < 3 * wood(10)


@pytest.mark.slow
def test_channel_deposition_study_full(channel, tmp_path):
    """The full study (8 tau+ values; DRW, CRW, CRW + Saffman-Mei lift; t+ = 4000; ~20 min on 2 cores)."""
    run_study, _, _ = channel
    rows = run_study.main(["--output", str(tmp_path)])
    v = {(r["model"], r["tau_plus"]): r["V_plus"] for r in rows}
    wood = run_study.wood_1981
    assert all(v["drw", tp] > 30 * wood(tp) for tp in (0.1, 0.3, 1.0))  # DRW: the known overprediction
    assert all(v["crw", tp] < 0.1 * v["drw", tp] for tp in (0.1, 0.3, 1.0, 3.0))
    assert wood(5) / 3 < v["crw", 5.0] < 3 * wood(5)
    for tp in (10.0, 30.0, 100.0):
        assert wood(tp) / 2 < v["crw", tp] < 2 * wood(tp)
    assert 0.5 * wood(100) < v["drw", 100.0] < 2 * wood(100)
    assert v["crw+lift", 5.0] > v["crw", 5.0]  # the shear lift drives lagging particles to the wall


@pytest.mark.parametrize("model", ["drw", "crw"])
def test_cell_data_as_given(channel, model):
    """With the flow's cell data used as given (piecewise constant), k and epsilon are per cell too and the
    models run (no gradient of k: the CRW's drift comes from the wall-distance profiles alone)."""
    run_study, _, meta = channel
    flow = FlowField.from_file(os.path.join(CHANNEL, "export", "channel.vtm"), density=1.2, viscosity=1.8e-5,
                               cell_data_to_points=False)
    tr = Tracker(flow, patch_types=run_study.TYPES, drag="stokes", dispersion=model, seed=1, max_time=0.01)
    assert tr.turb.shape[0] == flow.n_cells
    rng = np.random.default_rng(1)
    X = np.column_stack([rng.uniform(0, 0.1, 300), rng.uniform(-0.0099, 0.0099, 300), np.full(300, 0.01)])
    res = tr.run(X, 10e-6, 920.0)
    assert res.counts["lost"] == 0 and np.all(np.isfinite(res.position))
    off = Tracker(flow, patch_types=run_study.TYPES, drag="stokes", max_time=0.01).run(X, 10e-6, 920.0)
    moved = np.abs(res.position[:, 1] - off.position[:, 1])  # the fluctuations move particles across the channel
    assert np.median(moved) > 1e-5 and np.all(res.dispersion_state.counter > 0)


def test_crw_rms_slopes_are_the_derivatives_of_the_profiles():
    """The CRW's drift uses analytic d sigma/dy, d sigma/dk (eq. 3 blended into sqrt(2k/3)): against central
    differences, across the viscous sublayer, the buffer layer and the blend region 100 < y+ < 200."""
    from tracking.dispersion.crw import rms, rms_and_slopes

    nu, ut = 1.5e-5, 0.55
    for yp in (0.3, 2.0, 7.0, 30.0, 99.0, 120.0, 150.0, 199.0, 250.0):
        for kp in (0.01, 0.5, 3.0):
            y, k = yp * nu / ut, kp * ut**2
            _, _, sn_y, sn_k, st_y, st_k = rms_and_slopes(y, k, ut, nu)
            hy, hk = 1e-6 * y, 1e-6 * k
            fd = ((rms(y + hy, k, ut, nu)[0] - rms(y - hy, k, ut, nu)[0]) / (2 * hy),
                  (rms(y, k + hk, ut, nu)[0] - rms(y, k - hk, ut, nu)[0]) / (2 * hk),
                  (rms(y + hy, k, ut, nu)[1] - rms(y - hy, k, ut, nu)[1]) / (2 * hy),
                  (rms(y, k + hk, ut, nu)[1] - rms(y, k - hk, ut, nu)[1]) / (2 * hk))
            assert np.allclose((sn_y, sn_k, st_y, st_k), fd, rtol=1e-3, atol=1e-9 * ut / (nu / ut)), (yp, kp)


def test_counter_based_normals():
    """AS 241 = CPython's statistics.NormalDist.inv_cdf (the same algorithm) over the body and both tails; the
    normals of many particles' streams have mean 0, variance 1, kurtosis 3 and no correlation between slots,
    counters or neighbouring particle ids (within 4 standard errors)."""
    import statistics

    from tracking.dispersion.streams import inverse_normal_cdf, normals3

    rng = np.random.default_rng(0)
    ps = np.r_[rng.uniform(size=500), 10 ** -rng.uniform(1, 15, 200), 1 - 10 ** -rng.uniform(1, 15, 200), 2.0**-54]
    nd = statistics.NormalDist()
    assert all(abs(inverse_normal_cdf(p) - nd.inv_cdf(p)) <= 1e-15 * max(1.0, abs(nd.inv_cdf(p))) for p in ps)
    npid, ncount = 300, 300
    Z = np.empty((npid, ncount, 3))
    out = np.empty(3)
    for pid in range(npid):
        for c in range(ncount):
            normals3(11, pid, c, out)
            Z[pid, c] = out
    z = Z.ravel()
    n = len(z)
    assert abs(z.mean()) < 4 / np.sqrt(n) and abs(z.var() - 1) < 4 * np.sqrt(2 / n)
    assert abs((z**4).mean() - 3) < 4 * np.sqrt(96 / n)
    m = npid * ncount
    for a, b in ((Z[:, :, 0], Z[:, :, 1]), (Z[:, :-1, 0], Z[:, 1:, 0]), (Z[:-1, :, 0], Z[1:, :, 0])):
        assert abs(np.corrcoef(a.ravel(), b.ravel())[0, 1]) < 4 / np.sqrt(m)


def test_scene_keys_and_chunking(tmp_path):
    """[flow] k / epsilon, [physics] dispersion: the run gives each particle its global id and carries its eddy
    state between chunks, so the tracks do not depend on how the run splits the cloud; [particles] seed seeds
    the streams (another seed: other tracks); epsilon and omega together are a scene error."""
    from coupling.run import run_scene
    from coupling.scene import SceneError, load_scene

    vtm = os.path.join(CHANNEL, "export", "channel.vtm")
    text = f"""
[flow]
file = {vtm!r}
k = "k"
epsilon = "epsilon"
viscosity = 1.8e-5
[boundaries]
walls = ["lowerWall", "upperWall"]
inlets = ["inlet"]
outlets = ["outlet"]
symmetry = ["front", "back"]
[particles]
material = "quartz"
diameters = [3e-6, 20e-6]
count = 40
injection = {{ patch = "inlet" }}
seed = 5
[physics]
drag = "stokes"
dispersion = "drw"
[wall]
model = "stick"
[numerics]
max_time = 0.02
[output]
picture = false
"""
    (tmp_path / "scene.toml").write_text(text)
    scene = load_scene(tmp_path / "scene.toml")
    assert scene.physics["dispersion"] == "drw" and scene.flow["epsilon"] == "epsilon"
    one = run_scene(scene, output_dir=tmp_path / "a", chunk_size=1, progress=None).track
    three = run_scene(scene, output_dir=tmp_path / "b", chunk_size=100, progress=None).track
    assert np.array_equal(one.position, three.position) and np.array_equal(one.fate, three.fate)
    other = run_scene(load_scene(tmp_path / "scene.toml", {"particles.seed": 6}), output_dir=tmp_path / "c",
                      chunk_size=1, progress=None).track
    assert not np.array_equal(other.position, one.position)
    (tmp_path / "bad.toml").write_text(text.replace('epsilon = "epsilon"', 'epsilon = "epsilon"\nomega = "w"'))
    with pytest.raises(SceneError, match="epsilon or omega, not both"):
        load_scene(tmp_path / "bad.toml")
