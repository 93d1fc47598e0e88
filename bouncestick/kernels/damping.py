"""Viscoelastic normal damping (paper eqs 18-19): F_nd = -eta_n v_n, eta_n = alpha(e0) sqrt(m k_n).

alpha(e) is the polynomial fit of Tsuji, Tanaka & Ishida (1992) as quoted by Marshall (2009) eq 53,
within about 1 % of alpha = sqrt(5/2) (-ln e) / sqrt(pi^2 + ln^2 e).

Convention: k_n = (4/3) E* a (paper eq 19) and m the particle mass. Tsuji's fit was made for the
coefficient of the Hertz law in a reduced-mass convention that differs from this by a factor sqrt(2);
with eta = alpha sqrt(m k_n) the elastic + damping impact returns e0 = 0.5 as about 0.62. We therefore
multiply by sqrt(2), as LAMMPS gran_sub_mod_damping.cpp (tsuji) does "for effective mass convention",
and check e0 recovery for several e0 in tests/bouncestick/test_damping.py. The damping force is a
dashpot and may pull near the end of contact; see docs/physics.md.
"""

import math

from bouncestick.jit import njit

EFFECTIVE_MASS_FACTOR = math.sqrt(2.0)


@njit(cache=True)
def alpha_tsuji(e0):
    """Tsuji et al. (1992) alpha(e0), Marshall (2009) eq 53. alpha(1) = 0 (no damping)."""
    if e0 >= 1.0:
        return 0.0
    e = e0
    return 1.2728 - 4.2783 * e + 11.087 * e**2 - 22.348 * e**3 + 27.467 * e**4 - 18.022 * e**5 + 4.8218 * e**6


@njit(cache=True)
def damping_coefficient(alpha, mass, contact_radius, e_star):
    """eta_n = alpha sqrt(m k_n), k_n = (4/3) E* a (paper eqs 18-19); alpha includes the sqrt(2)."""
    return alpha * math.sqrt(mass * 4.0 / 3.0 * e_star * contact_radius)
