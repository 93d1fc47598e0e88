"""Step formulas for dv/dt = (u(t) - v)/tau + a, exact for the assumed u(t), hence stable for any dt/tau.

scheme 0 'analytic'  : u frozen at the start of the step (OpenFOAM's `analytical` integration), 1st order.
scheme 1 'analytic2' : u(t) = u0 + b t along the predicted path, b = grad(u) . D1/dt (exponential time
                       differencing, 2nd order); tau, a frozen over the step.
scheme 2 'adaptive'  : scheme 1 with the difference to scheme 0 as local error estimate; steps are
                       rejected and shrunk until |D2 - D1| <= tol * |D1| (relative error per step).
"""

from __future__ import annotations

import math

import numpy as np

from bouncestick.jit import njit

SCHEMES = {"analytic": 0, "analytic2": 1, "adaptive": 2}


@njit(cache=True, error_model="numpy", inline="always")
def phi(dt, tau):
    """(1 - exp(-dt/tau)) computed without cancellation; 1 for tau = 0+, 0 for no drag."""
    if tau == np.inf:
        return 0.0
    return -math.expm1(-dt / tau)


@njit(cache=True, error_model="numpy")
def etd(v0, u0, b, a, tau, dt, t, D, v):
    """Displacement D after time t (<= dt) and velocity v at t, for u(s) = u0 + b s.

    v(t) = w - b tau + b t + (v0 - w + b tau) e^{-t/tau},  w = u0 + a tau;
    x(t) - x0 = (w - b tau) t + b t^2/2 + (v0 - w + b tau) tau (1 - e^{-t/tau}).
    Without drag (tau = inf): v = v0 + a t, D = v0 t + a t^2/2.
    """
    etd_e(v0, u0, b, a, tau, t, phi(t, tau), D, v)


@njit(cache=True, error_model="numpy", inline="always")
def etd_e(v0, u0, b, a, tau, t, e, D, v):
    """etd with e = phi(t, tau) precomputed."""
    if tau == np.inf:
        for q in range(3):
            v[q] = v0[q] + a[q] * t
            D[q] = v0[q] * t + 0.5 * a[q] * t * t
        return
    for q in range(3):
        w = u0[q] + a[q] * tau - b[q] * tau
        c = v0[q] - w
        v[q] = w + b[q] * t + c * (1.0 - e)
        D[q] = w * t + 0.5 * b[q] * t * t + c * tau * e
