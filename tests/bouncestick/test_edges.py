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
