"""Discrete random walk (DRW, 'eddy interaction model') of Gosman & Ioannides (1983, "Aspects of computer
simulation of liquid-fueled combustors", J. Energy 7, 482-490; AIAA paper 81-0323, 1981), in the form the
ANSYS Fluent Theory Guide documents it (chapter "Discrete Phase", section "Stochastic Tracking: The Discrete
Random Walk Model"; its equation numbers change between releases, so the equations are quoted here).

A particle meets a succession of eddies.  Each eddy has a frozen fluctuation u' whose components are
drawn independently from N(0, 2k/3) (isotropic turbulence, Fluent eq. u' = zeta sqrt(<u'^2>),
<u'^2> = 2k/3), and lives
    tau_e = 2 T_L                              (fixed lifetime, Fluent "tau_e = 2 T_L"), or
    tau_e = -T_L ln(r),  r ~ U(0, 1)           (random lifetime, Fluent "random eddy lifetime"),
with the fluid Lagrangian integral time T_L = C_L k / epsilon (C_L = 0.15 for k-epsilon models, Fluent).
The interaction ends early when the particle crosses the eddy: the crossing time
    t_cross = -tau_p ln(1 - L_e / (tau_p |u - u_p|)),   L_e = tau_e sqrt(2k/3)
(Fluent eq. for t_cross, after Gosman & Ioannides), with no crossing limit where the logarithm's argument is
<= 0 (the particle cannot leave the eddy before it dies).  The interaction time is min(tau_e, t_cross).

Tracer diffusivity (checked in tests/tracking/test_dispersion.py): a tracer keeps u' for tau_e, so for
uncorrelated eddies the displacement variance grows as <u'^2> <tau_e^2> / <tau_e> per unit time, i.e.
D = <u'^2> tau_e / 2 = (2k/3) T_L for the fixed lifetime and D = <u'^2> 2 T_L^2 / (2 T_L) = (2k/3) T_L for
the exponential one (Taylor 1921 with the triangular resp. exponential autocorrelation).
"""

from __future__ import annotations

import math

import numpy as np

from bouncestick.jit import njit

from .streams import normal, uniform

LIFETIMES = {"fixed": 0, "random": 1}


@njit(cache=True, error_model="numpy", inline="always")
def new_eddy(k, eps, time_scale, random_lifetime, key, counter):
    """The fluctuation (3 components) and the lifetime tau_e of eddy number `counter` of the stream `key`,
    for the local k and epsilon.  No turbulence (k or epsilon <= 0): u' = 0, tau_e = 0."""
    if not (k > 0.0 and eps > 0.0):
        return 0.0, 0.0, 0.0, 0.0
    rms = math.sqrt(2.0 * k / 3.0)  # <u'^2> = 2k/3 per component (isotropy)
    z0, z1, z2 = normal(key, counter, 0), normal(key, counter, 1), normal(key, counter, 2)
    t_lagrangian = time_scale * k / eps  # T_L = C_L k / epsilon
    if random_lifetime:
        tau_e = -t_lagrangian * math.log(uniform(key, counter, 4))  # tau_e = -T_L ln(r)
    else:
        tau_e = 2.0 * t_lagrangian  # tau_e = 2 T_L
    return rms * z0, rms * z1, rms * z2, tau_e


@njit(cache=True, error_model="numpy", inline="always")
def interaction_time(tau_e, k, tau_p, slip):
    """min(tau_e, t_cross), t_cross = -tau_p ln(1 - L_e / (tau_p |u - u_p|)), L_e = tau_e sqrt(2k/3);
    tau_e where the argument of the logarithm is <= 0, or without drag."""
    if not (tau_p < np.inf and tau_p > 0.0 and slip > 0.0):
        return tau_e
    length = tau_e * math.sqrt(2.0 * k / 3.0)
    arg = 1.0 - length / (tau_p * slip)
    if arg <= 0.0:
        return tau_e
    return min(tau_e, -tau_p * math.log(arg))
