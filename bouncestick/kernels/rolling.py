"""Dominik-Tielens rolling adhesion (paper eqs 26-27; Dominik & Tielens 1995).

M_r = -4 F_c xi (a / a_0)^(3/2), with xi the time integral of the rolling velocity R Omega, capped at
|xi| <= xi_crit. a_0 is the zero-load JKR radius. The paper's eq 27 writes a_0 = (9 pi gamma R^2 / E*)^(1/3),
the zero-load radius in the surface-energy convention (F_c = 3 pi gamma R); in our work-of-adhesion
convention it is a_0 = (9 pi Gamma R^2 / (2 E*))^(1/3).
"""

import math

from bouncestick.jit import njit


@njit(cache=True)
def zero_load_radius(radius, e_star, gamma):
    """JKR contact radius at zero load, a_0 = (9 pi Gamma R^2 / (2 E*))^(1/3)."""
    return (4.5 * math.pi * gamma * radius * radius / e_star) ** (1.0 / 3.0)


@njit(cache=True)
def rolling_moment(xi, contact_radius, pull_off, a0):
    """M_r = -4 F_c xi (a/a_0)^(3/2) (paper eq 26)."""
    x = contact_radius / a0
    return -4.0 * pull_off * xi * x * math.sqrt(x)


@njit(cache=True)
def advance_rolling_displacement(xi, rolling_velocity, dt, xi_crit):
    """xi += R Omega dt, limited in magnitude to xi_crit (the contact then rolls with the particle)."""
    xi = xi + rolling_velocity * dt
    if xi > xi_crit:
        return xi_crit
    if xi < -xi_crit:
        return -xi_crit
    return xi
