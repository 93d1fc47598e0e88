"""The DEM at the edges of its numerics (issue 11 item 2): no energy gain without adhesion at any allowed
setting of either integrator, and a capture decision that converges as f_dt or the tolerance shrinks."""

import itertools

import numpy as np
import pytest

from bouncestick import ImpactModel, Pair
from bouncestick.model import MAX_TOLERANCE

# f_dt up to the largest allowed (0.05) and the values where Verlet's raw elastic CoR_n is highest (scan of f_dt
# in docs/physics.md, "No energy gain": 1 + 3.9e-4 at 0.04625, 1 + 9.4e-5 at 0.02767, 1 + 4e-6 at 0.009155)
FDTS = (1e-3, 0.009155, 0.02767, 0.04625, 0.05)
TOLERANCES = (1e-8, 1e-6, 1e-3, MAX_TOLERANCE)
PAIRS = (("NH4", "molybdenum"), ("alumina", "al7178"), ("quartz", "hardened_steel"))
LAWS = (("cundall_strack", True), ("cundall_strack", False), ("mindlin", True), ("mindlin", False))


def _grid():
    d, v, a = np.geomspace(1e-7, 5e-3, 5), np.geomspace(0.1, 300, 6), np.array([1.0, 10.0, 45.0, 80.0, 90.0])
    dd, vv, aa = (x.ravel() for x in np.meshgrid(d, v, a, indexing="ij"))
    sign = np.resize([0.0, 1.0, -1.0], dd.size)  # no spin, backspin, forward roll at the tangential speed
    return dd, vv, aa, sign * vv * np.cos(np.radians(aa)) / (dd / 2)


@pytest.mark.parametrize("integrator", ["verlet", "adaptive"])
def test_no_energy_gain_at_any_setting(integrator):
    """Without adhesion, over diameters 0.1 um - 5 mm, speeds 0.1 - 300 m/s, angles 1 - 90 deg, with and without
    spin, damping (e0 = 1: none), plasticity, strong friction, both tangential laws with and without their
    dashpot (Verlet), and f_dt up to its bound 0.05 or tolerances up to 0.1: CoR_n <= 1 exactly and the rebound
    kinetic + rotational energy never exceeds the incoming (1e-12: rounding of the energies here). Without the
    projection (kernels/energy.py) Verlet's elastic impacts leave with CoR_n up to 1.0004 at f_dt = 0.05."""
    dd, vv, aa, spin = _grid()
    th = np.radians(aa)
    worst = 0.0
    settings = [{"integrator": "verlet", "fdt": f} for f in FDTS] if integrator == "verlet" else \
        [{"tolerance": t} for t in TOLERANCES]
    laws = LAWS if integrator == "verlet" else LAWS[:1]
    for (p, w), e0, plastic, mu, (law, damp) in itertools.product(PAIRS, (1.0, 0.6), (True, False), (0.3, 3.0),
                                                                  laws):
        base = ImpactModel.from_names(p, w)
        off = {"adhesion"} | (set() if plastic else {"plasticity"})
        for numerics in settings:
            m = base.with_(pair=Pair(0.0, mu, e0), families=base.families - off, tangential=law,
                           tangential_damping=damp, **numerics)
            res = m.impact_batch(dd, vv, aa, spin)
            assert (res["cor_n"] <= 1.0).all(), (p, w, e0, plastic, mu, law, damp, numerics, res["cor_n"].max())
            mass, r = m.particle_mass(dd), dd / 2
            e_in = 0.5 * mass * vv**2 + 0.2 * mass * r**2 * spin**2
            omega = np.where(res["stuck"], 0.0, res["omega"])
            e_out = 0.5 * mass * (res["vn_rebound"] ** 2 + res["vt_rebound"] ** 2) + 0.2 * mass * r**2 * omega**2
            tangential_in = mass * (vv * np.cos(th)) ** 2 + 0.4 * mass * r**2 * spin**2
            tangential_out = mass * res["vt_rebound"] ** 2 + 0.4 * mass * r**2 * omega**2
            assert (e_out <= e_in * (1 + 1e-12)).all(), (p, w, e0, plastic, mu, law, damp, numerics)
            assert (tangential_out <= tangential_in * (1 + 1e-12)).all(), (p, w, e0, plastic, mu, law, damp, numerics)
            worst = max(worst, float(np.max(e_out / e_in)))
    assert 0.999 < worst <= 1.0 + 1e-12  # the grid reaches the elastic limit, where a gain would show


def _threshold(model, angle, lo, hi, rel=1e-8):
    """The stuck -> rebound speed of NH4 4.9 um in [lo, hi], by bisection."""
    assert model.impact(4.9e-6, lo, angle).stuck and not model.impact(4.9e-6, hi, angle).stuck
    while hi - lo > rel * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if model.impact(4.9e-6, mid, angle).stuck else (lo, mid)
    return 0.5 * (lo + hi)


# grazing with every family on (the squeeze film holds a weak rebound near 51.92 m/s) and normal without the
# film (adhesive capture near 1.7285 m/s): (angle, families off, bracket in m/s)
THRESHOLDS = [(2.0, (), (45.0, 60.0)), (90.0, ("squeeze_film",), (1.4, 2.0))]


@pytest.mark.parametrize("angle, without, bracket", THRESHOLDS)
def test_capture_threshold_converges_with_the_step(angle, without, bracket):
    """Verlet's threshold speed V*(f_dt) converges to the reference (adaptive at tolerance 1e-8) at first
    order: V*/V*_ref - 1 = +0.078-0.082 f_dt measured (cases/capture_band; docs/physics.md, "Capture band"),
    so the band at f_dt = 1e-2 is +0.08 %: the issue's flip (51.94 m/s, 2 deg: stuck at 1e-2, rebound at 1e-5)
    is inside it."""
    m = ImpactModel.from_names("NH4", "molybdenum", without=without)
    ref = _threshold(m.with_(tolerance=1e-8), angle, *bracket)
    offsets = [_threshold(m.with_(integrator="verlet", fdt=f), angle, *bracket) / ref - 1 for f in (1e-2, 1e-3, 1e-4)]
    for f, off in zip((1e-2, 1e-3, 1e-4), offsets, strict=True):
        assert 0.05 * f < off < 0.1 * f, (f, offsets)  # first order, Verlet sticks a little more
    if angle == 2.0:
        assert ref < 51.94 < ref * (1 + offsets[0])
        assert m.with_(integrator="verlet", fdt=1e-2).impact(4.9e-6, 51.94, angle).stuck
        assert not m.with_(integrator="verlet", fdt=1e-4).impact(4.9e-6, 51.94, angle).stuck


@pytest.mark.parametrize("angle, without, bracket", THRESHOLDS)
def test_capture_threshold_converges_with_the_tolerance(angle, without, bracket):
    """The adaptive integrator's V*(tolerance) approaches V*(1e-8): within 2e-3 at every tolerance up to 0.1
    (the step is then limited by 0.25 T_c and the events, not by the tolerance), 1e-4 at 1e-5 and 1e-5 at the
    default 1e-6; and Verlet's at f_dt = 1e-5 agrees with the reference to 2e-6 (measured 3e-7 and 8e-7)."""
    m = ImpactModel.from_names("NH4", "molybdenum", without=without)
    ref = _threshold(m.with_(tolerance=1e-8), angle, *bracket)
    for tol, bound in ((MAX_TOLERANCE, 2e-3), (1e-3, 2e-3), (1e-5, 1e-4), (1e-6, 1e-5)):
        off = _threshold(m.with_(tolerance=tol), angle, *bracket) / ref - 1
        assert abs(off) < bound, (tol, off)
    verlet = _threshold(m.with_(integrator="verlet", fdt=1e-5), angle, *bracket, rel=1e-9)
    assert abs(verlet / ref - 1) < 2e-6
