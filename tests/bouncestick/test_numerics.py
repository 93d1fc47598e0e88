"""Numerics: time-step convergence, energy bound, stability at the extremes."""

import itertools
import math

import numpy as np
import pytest

from bouncestick import ImpactModel, Pair

CASES = [
    ("NH4", "molybdenum", 4.9e-6, 10.0, 90.0),  # the paper's NH4 case, all families
    ("alumina", "al7178", 5e-3, 3.9, 45.0),  # plastic, oblique, microslip
    ("ard", "alumina", 10e-6, 2.5, 45.0),  # adhesive, rolling, near the critical velocity
]


@pytest.mark.parametrize("particle, wall, d, v, angle", CASES)
def test_time_step_convergence(particle, wall, d, v, angle):
    """Verlet, f_dt = 1e-4 (its default) vs 1e-5: CoR_n, CoR_t and Omega agree within 1e-4 relative (measured
    <= 1e-5). The scheme is second order in the smooth parts; the branch switches are first order in f_dt."""
    m = ImpactModel.from_names(particle, wall, integrator="verlet")
    a, b = m.impact(d, v, angle), m.with_(fdt=1e-5).impact(d, v, angle)
    assert a.cor_n == pytest.approx(b.cor_n, rel=1e-4)
    assert a.cor_t == pytest.approx(b.cor_t, rel=1e-4, abs=1e-12)
    assert a.omega == pytest.approx(b.omega, rel=1e-4, abs=1e-12)
    assert b.steps == pytest.approx(10 * a.steps, rel=0.01)


def kinetic_energy(m_p, radius, vn, vt, omega):
    return 0.5 * m_p * (vn**2 + vt**2) + 0.5 * 0.4 * m_p * radius**2 * omega**2


def test_no_energy_gain_without_adhesion():
    """Without adhesion nothing in the model can give energy back beyond what came in: a random sweep of
    speed, angle, spin, e0, friction and diameter never leaves with more kinetic energy (translation + spin)
    than it brought. Both integrators project the rebound onto the bound (kernels/energy.py, docs/physics.md):
    slack 1e-12, the rounding of the energies computed here. test_edges.py covers every allowed f_dt/tolerance."""
    rng = np.random.default_rng(7)
    n = 300
    d = 10 ** rng.uniform(-6.5, -2.5, n)
    v = 10 ** rng.uniform(-1, 2.3, n)
    ang = rng.uniform(1, 90, n)
    base = ImpactModel.from_names("alumina", "al7178")
    for e0, mu, numerics in [(1.0, 0.18, {}), (0.6, 0.5, {}), (1.0, 0.18, {"tolerance": 0.1}),
                             (1.0, 0.18, {"integrator": "verlet"})]:
        m = base.with_(pair=Pair(0.0, mu, e0), families=base.families - {"adhesion"}, **numerics)
        spin = rng.uniform(-1, 1, n) * v / (d / 2)
        res = m.impact_batch(d, v, ang, spin)
        mass = m.particle_mass(d)
        th = np.radians(ang)
        e_in = kinetic_energy(mass, d / 2, v * np.sin(th), v * np.cos(th), spin)
        spin_out = np.where(res["stuck"], 0, res["omega"])
        e_out = kinetic_energy(mass, d / 2, res["vn_rebound"], res["vt_rebound"], spin_out)
        assert (e_out <= e_in * (1 + 1e-12)).all(), np.max(e_out / e_in)


def test_extremes_are_finite_and_bounded():
    """Diameter 0.1 um - 5 mm, speed 0.1 - 300 m/s, angle 1 - 90 deg, e0 0.05 - 1, Gamma 0 - 5 J/m2:
    finite results, 0 <= CoR_n <= 1 (+1e-9: integrator energy error of a perfectly elastic impact),
    no contact left unresolved (no 'stuck_timeout'), and steps <= max_contact_time / f_dt = 1e6, the hard
    bound; the largest count measured here is ~7e4 (heavily damped, strongly adhesive, sub-micron)."""
    base = ImpactModel.from_names("NH4", "molybdenum")
    dd, vv, aa = (x.ravel() for x in np.meshgrid(np.geomspace(1e-7, 5e-3, 5), np.geomspace(0.1, 300, 5),
                                                 np.array([1.0, 20.0, 60.0, 90.0])))
    for e0, gamma in itertools.product([0.05, 0.5, 1.0], [0.0, 0.3, 5.0]):
        m = base.with_(pair=Pair(gamma, 0.3, e0))
        res = m.impact_batch(dd, vv, aa, 0.0)
        for key in ("cor_n", "cor_t", "omega", "contact_time", "max_overlap", "max_normal_force"):
            assert np.isfinite(res[key]).all(), key
        assert (res["cor_n"] >= 0).all() and (res["cor_n"] <= 1 + 1e-9).all()
        assert (res["outcome"] != "stuck_timeout").all()
        assert res["steps"].max() <= math.ceil(m.max_contact_time / m.fdt)
        assert res["steps"].max() < 150_000
