"""The set-up of one impact that every integrator shares: mass, adhesion constants, the velocity components,
the squeeze-film loss on approach and the contact time scale."""

import math

from bouncestick.jit import njit

from . import layout as L
from .normal import sticking_velocity
from .squeeze_film import film_speed_loss


@njit(cache=True)
def contact_time_scale(radius, density, e_star, speed):
    """T_c = 2 R (rho^2 / (V E^2))^(1/5) (paper eq 4, with E* for E_p: see docs/physics.md)."""
    return 2.0 * radius * (density * density / (speed * e_star * e_star)) ** 0.2


@njit(cache=True)
def approach(radius, speed, angle, pair, flags):
    """(mass, inertia, gamma, pull_off, c_adh, vn0, vt0, dv_film, vn1, v_ref, t_c) of an impact at ``speed``
    and ``angle`` (radians from the wall plane). dv_film: the squeeze film's speed loss (eqs 21, 22); vn1:
    the normal speed left at contact (eq 21); vn1 <= 0: the film stopped the particle, and t_c is 0. With
    adhesion, slow impacts are resolved on the adhesive time scale: v_ref = max(vn1, the sticking velocity)
    sets t_c (eq 4)."""
    e_star = pair[L.E_STAR]
    rho = pair[L.RHO]
    mass = 4.0 / 3.0 * math.pi * radius**3 * rho
    inertia = 0.4 * mass * radius * radius
    gamma = pair[L.GAMMA] if flags[L.ADHESION] == 1 else 0.0
    pull_off = 1.5 * math.pi * gamma * radius
    c_adh = math.sqrt(2.0 * math.pi * gamma / e_star)
    vn0 = speed * math.sin(angle)
    vt0 = speed * math.cos(angle)
    if vt0 < 1e-12 * speed:
        vt0 = 0.0  # cos(pi/2) is 6e-17 in floating point: a normal impact has no tangential velocity
    dv_film = 0.0
    if flags[L.SQUEEZE_FILM] == 1:
        dv_film = film_speed_loss(pair[L.GAS_VISCOSITY], rho, radius, pair[L.GAP], pair[L.X0_RATIO] * radius)
    vn1 = vn0 - dv_film
    if vn1 <= 0.0:
        return mass, inertia, gamma, pull_off, c_adh, vn0, vt0, dv_film, vn1, vn1, 0.0
    v_ref = vn1
    if gamma > 0.0:
        v_ref = max(v_ref, sticking_velocity(radius, rho, e_star, gamma))
    t_c = contact_time_scale(radius, rho, e_star, v_ref)
    return mass, inertia, gamma, pull_off, c_adh, vn0, vt0, dv_film, vn1, v_ref, t_c
