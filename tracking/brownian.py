"""Brownian motion of sub-micron particles: Li & Ahmadi's (1992) white-noise force, integrated exactly.

Li & Ahmadi (1992, "Dispersion and deposition of spherical particles from point sources in a turbulent
channel flow", Aerosol Sci. Technol. 16, 209-226, section 2) model the Brownian force per unit mass as a
Gaussian white noise n(t) of spectral intensity

    S0 = 216 nu k_B T / (pi^2 rho d^5 (rho_p/rho)^2 Cc),

drawn per time step as n_i = G_i sqrt(pi S0 / dt) (G_i standard normals) and held over the step.  That
sampling is only right for dt << tau_p: the particle must relax over many steps for its velocity variance to
reach k_B T / m.  With Stokes drag tau = rho_p d^2 Cc / (18 mu) the noise intensity is pi S0 = 2 k_B T/(m tau)
(the fluctuation-dissipation relation; m = rho_p pi d^3 / 6), so that the drag-plus-noise equation

    dv = (w - v) / tau dt + sqrt(pi S0) dW        (w = u + a tau, frozen over the step)

is an Ornstein-Uhlenbeck process.  It is linear with additive noise, so its solution over a step of length h
is the existing deterministic (exact/ETD) step plus a zero-mean Gaussian increment (x', v') per component that
does not depend on the state, with (sigma^2 = k_B T / m, e = h / tau, Chandrasekhar 1943, Rev. Mod. Phys. 15,
1-89, chapter II; sampled as in Gillespie 1996, Phys. Rev. E 54, 2084-2091):

    Var v'     = sigma^2 (1 - e^{-2e})
    Cov x', v' = sigma^2 tau (1 - e^{-e})^2
    Var x'     = 2 sigma^2 tau^2 [e - 2 (1 - e^{-e}) + (1 - e^{-2e}) / 2]

i.e. v' = sigma sqrt(1 - e^{-2e}) z1 and x' = tau tanh(e/2) v' + sigma tau sqrt(2 (e - 2 tanh(e/2))) z2
(the regression of x' on v' and the conditional variance, simplified).  This is exact for any h / tau: the
velocity variance is k_B T/m, and the mean-square displacement from rest is
2 D [t - 2 tau (1 - e^{-t/tau}) + tau (1 - e^{-2t/tau}) / 2] per component, with
D = sigma^2 tau = k_B T Cc / (3 pi mu d) (Stokes-Einstein with Cunningham)
whatever the step, so Li &
Ahmadi's dt << tau_p condition is not needed.  What remains is the condition that keeps the frozen-field step
valid: the rms random displacement per step stays within `courant` of the cell size (step_limit).

Random numbers: the particle's counter-based stream (tracking.dispersion.streams, key of (seed, particle id)),
keyed per step by the bit pattern of the step's start time (unique per step of a particle; t does not depend
on threads or batches), so no extra state is carried between tracker calls.
"""

from __future__ import annotations

import math

import numpy as np

from bouncestick.jit import intrinsic, njit

from .dispersion.streams import mix64

K_B = 1.380649e-23  # J/K, Boltzmann's constant (exact in the 2019 SI)
BROWNIAN_DOMAIN = np.uint64(0x42524F574E49414E)  # "BROWNIAN": keeps these keys apart from the dispersion's


@intrinsic
def _float_bits(typingctx, x):
    """The IEEE-754 bit pattern of a float64, as uint64."""
    # numba's modules here, not at import: a process that runs the ahead-of-time kernels never imports numba
    from llvmlite import ir
    from numba import types
    if not (isinstance(x, types.Float) and x.bitwidth == 64):
        return None
    sig = types.uint64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


@njit(cache=True, error_model="numpy", inline="always")
def step_key(key, t):
    """The stream key of a particle's step that starts at time t (key: stream_key(seed, pid))."""
    return mix64(key ^ _float_bits(t) ^ BROWNIAN_DOMAIN)


@njit(cache=True, error_model="numpy", inline="always")
def spectral_intensity(d, rho_p, rho, mu, T, cc):
    """Li & Ahmadi (1992): S0 = 216 nu k_B T / (pi^2 rho d^5 (rho_p/rho)^2 Cc) [m^2/s^3]."""
    nu = mu / rho
    s = rho_p / rho
    return 216.0 * nu * K_B * T / (math.pi**2 * rho * d**5 * s * s * cc)


@njit(cache=True, error_model="numpy", inline="always")
def thermal_variance(d, rho_p, T):
    """sigma^2 = k_B T / m, m = rho_p pi d^3 / 6: the velocity variance per component at equilibrium."""
    return K_B * T / (rho_p * math.pi / 6.0 * d * d * d)


@njit(cache=True, error_model="numpy", inline="always")
def ou_coefficients(h, tau, s2):
    """(a_v, c_xv, a_x) of the exact Ornstein-Uhlenbeck increment over h: v' = a_v z1, x' = c_xv v' + a_x z2
    (z1, z2 independent standard normals), for relaxation time tau and equilibrium variance s2."""
    e = h / tau
    a_v = math.sqrt(s2 * -math.expm1(-2.0 * e))
    th = math.tanh(0.5 * e)
    if e < 0.1:  # e - 2 tanh(e/2) = e^3/12 - e^5/120 + 17 e^7/20160 - 31 e^9/362880 (+ 1e-12 relative at 0.1)
        e2 = e * e
        r = e * e2 * (1.0 / 12.0 - e2 * (1.0 / 120.0 - e2 * (17.0 / 20160.0 - e2 * (31.0 / 362880.0))))
    else:
        r = e - 2.0 * th
    return a_v, tau * th, tau * math.sqrt(2.0 * s2 * r)


@njit(cache=True, error_model="numpy", inline="always")
def step_limit(s2, tau, length):
    """The longest step whose rms random displacement (3-D) is at most `length`: 3 Var x'(h) <= length^2.
    Var x' <= min(2 s2 h^3 / (3 tau), 2 s2 tau h), so either bound suffices; the larger is returned."""
    return max((length * length * tau / (2.0 * s2)) ** (1.0 / 3.0), length * length / (6.0 * s2 * tau))
