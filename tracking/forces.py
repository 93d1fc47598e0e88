"""Force laws, as small stateless kernels.  Each returns a relaxation time or an acceleration.

Notation: u fluid velocity, v particle velocity, Ur = u - v (slip), d diameter, rho_p particle density,
rho, mu fluid density and dynamic viscosity, omega_f = curl u, omega_p particle spin.
"""

from __future__ import annotations

import math

import numpy as np

from bouncestick.jit import njit

DRAG_MODELS = {"none": 0, "stokes": 1, "schiller_naumann": 2}


@njit(cache=True, error_model="numpy", inline="always")
def cunningham(d, mfp):
    """Cunningham slip correction, Davies (1945) coefficients: Cc = 1 + Kn (1.257 + 0.400 exp(-1.10/Kn)),
    Kn = 2 lambda / d (lambda = gas mean free path)."""
    kn = 2.0 * mfp / d
    return 1.0 + kn * (1.257 + 0.4 * math.exp(-1.1 / kn))


@njit(cache=True, error_model="numpy", inline="always")
def drag_tau(model, d, rho_p, rho, mu, slip, cc):
    """Drag relaxation time tau with  dv/dt = (u - v) / tau.

    Stokes: tau = rho_p d^2 Cc / (18 mu).  Schiller & Naumann (1933): Cd = 24/Re (1 + 0.15 Re^0.687) for
    Re < 1000 and Cd = 0.44 above, i.e. tau = tau_Stokes / (Cd Re / 24).  Returns inf without drag.
    """
    return drag_tau_st(model, stokes_tau(rho_p, d, cc, mu), d, rho, mu, slip)


@njit(cache=True, error_model="numpy", inline="always")
def stokes_tau(rho_p, d, cc, mu):
    """The Stokes relaxation time rho_p d^2 Cc / (18 mu)."""
    return rho_p * d * d * cc / (18.0 * mu)


@njit(cache=True, error_model="numpy", inline="always")
def drag_tau_st(model, tau_st, d, rho, mu, slip):
    """drag_tau given the Stokes time tau_st = stokes_tau(rho_p, d, Cc, mu) (constant along a path when mu is:
    the push evaluates it once per particle)."""
    if model == 0:
        return np.inf
    tau = tau_st
    if model == 2:
        re = rho * slip * d / mu
        if re < 1000.0:
            f = 1.0 + 0.15 * re**0.687
        else:
            f = 0.44 * re / 24.0
        tau /= f
    return tau


@njit(cache=True, error_model="numpy", inline="always")
def saffman_mei_cl(d, rho, mu, slip, wf):
    """Lift coefficient Cl of Saffman (1965) with Mei's (1992) correction, in the form of OpenFOAM's
    SaffmanMeiLiftForce: a = (rho/rho_p) Cl (Ur x omega_f),  Cl = 3/(2 pi sqrt(Re_w)) Cld,
    Re_w = rho |omega_f| d^2 / mu, beta = Re_w / (2 Re_p), alpha = 0.3314 sqrt(beta),
    Cld = 6.46 [(1 - alpha) exp(-0.1 Re_p) + alpha]  (Re_p < 40),  6.46 * 0.0524 sqrt(beta Re_p) otherwise.
    The low-Re limit is Saffman's F = 1.615 mu d^2 |Ur| sqrt(|omega_f|/nu)."""
    rew = rho * wf * d * d / mu
    if rew <= 0.0:
        return 0.0
    rep = rho * slip * d / mu
    beta = 0.5 * rew / max(rep, 1e-300)
    if rep < 40.0:
        alpha = 0.3314 * math.sqrt(beta)
        cld = 6.46 * ((1.0 - alpha) * math.exp(-0.1 * rep) + alpha)
    else:
        cld = 6.46 * 0.0524 * math.sqrt(beta * rep)
    return 3.0 / (2.0 * math.pi * math.sqrt(rew)) * cld


@njit(cache=True, error_model="numpy", inline="always")
def magnus_coeff(d, rho, mu, slip, wrel):
    """Spin lift: F = (pi/8) d^2 rho C_LR |Ur| (Ur x Omega)/|Omega|, Omega = omega_p - omega_f/2.
    C_LR of Oesterle & Bui Dinh (1998): 0.45 + (Re_r/Re_p - 0.45) exp(-0.05684 Re_r^0.4 Re_p^0.3),
    Re_r = rho |Omega| d^2 / mu; its low-Re limit Re_r/Re_p is Rubinow & Keller (1961),
    F = (pi/8) d^3 rho (Ur x Omega).  Returns k such that a = k (Ur x Omega) for a particle of density
    rho_p = 1 (divide by rho_p)."""
    if wrel <= 0.0 or slip <= 0.0:
        return 0.0
    rep = rho * slip * d / mu
    rer = rho * wrel * d * d / mu
    clr = 0.45 + (rer / rep - 0.45) * math.exp(-0.05684 * rer**0.4 * rep**0.3)
    # a = F/m, m = rho_p pi d^3 / 6  ->  a = 0.75 rho C_LR |Ur| / (d |Omega|) (Ur x Omega) / rho_p
    return 0.75 * rho * clr * slip / (d * wrel)


@njit(cache=True, error_model="numpy", inline="always")
def rotation_tau(d, rho_p, rho, mu, wrel):
    """Spin relaxation time: I dOmega/dt = T,  T = -(rho/2) (d/2)^5 C_R |Omega| Omega,  I = m d^2/10.
    C_R = 64 pi / Re_r for Re_r <= 32 (Rubinow & Keller 1961, T = -pi mu d^3 Omega),
    C_R = 12.9 / sqrt(Re_r) + 128.4 / Re_r for 32 < Re_r (Dennis, Singh & Ingham 1980)."""
    rer = rho * wrel * d * d / mu
    if rer <= 32.0:
        return rho_p * d * d / (60.0 * mu)
    cr = 12.9 / math.sqrt(rer) + 128.4 / rer
    return 64.0 * math.pi * rho_p / (60.0 * rho * cr * wrel)


@njit(cache=True, error_model="numpy", inline="always")
def heating_tau(d, rho_p, cp_p, rho, mu, slip, k_g, cp_g):
    """Thermal relaxation time tau_T of a lumped (uniform-temperature) sphere, dT_p/dt = (T_g - T_p) / tau_T:
    m c_p dT_p/dt = h pi d^2 (T_g - T_p)  ->  tau_T = rho_p c_p d / (6 h),  h = Nu k_g / d, with the
    Ranz & Marshall (1952, eq. 4) Nusselt number Nu = 2 + 0.6 Re^(1/2) Pr^(1/3), Re = rho |Ur| d / mu,
    Pr = c_p,g mu / k_g."""
    re = rho * slip * d / mu
    nu = 2.0 + 0.6 * math.sqrt(re) * (cp_g * mu / k_g) ** (1.0 / 3.0)
    return rho_p * cp_p * d * d / (6.0 * nu * k_g)


# Talbot, Cheng, Schefer & Willis (1980), J. Fluid Mech. 101, 737-758: the constants of their fit
TALBOT_CS, TALBOT_CT, TALBOT_CM = 1.17, 2.18, 1.14


@njit(cache=True, error_model="numpy", inline="always")
def thermophoresis_coeff(d, rho_p, rho, mu, mfp, k_g, k_p, T):
    """c with the thermophoretic acceleration a = -c grad T (per unit particle mass).

    Talbot, Cheng, Schefer & Willis (1980, J. Fluid Mech. 101, 737-758, section 2: their interpolation
    formula between the free-molecule and the continuum (Brock 1962) limits):
        F = -6 pi d mu nu C_s (K + C_t Kn) / [(1 + 3 C_m Kn)(1 + 2 K + 2 C_t Kn)] grad T / T,
    nu = mu / rho, K = k_g / k_p, Kn = 2 lambda / d, C_s = 1.17, C_t = 2.18, C_m = 1.14 (their fitted
    constants); a = F / m, m = rho_p pi d^3 / 6, so c = 36 mu^2 f / (rho rho_p d^2 T), f the fraction above
    times C_s.  The force does not hold the slip correction; with Stokes drag (Cunningham Cc) the drift
    velocity is V = -2 nu C_s Cc (K + C_t Kn) / [...] grad T / T (the same paper)."""
    kn = 2.0 * mfp / d
    kk = k_g / k_p
    f = TALBOT_CS * (kk + TALBOT_CT * kn) / ((1.0 + 3.0 * TALBOT_CM * kn) * (1.0 + 2.0 * kk + 2.0 * TALBOT_CT * kn))
    return 36.0 * mu * mu * f / (rho * rho_p * d * d * T)
