"""Continuous random walk (CRW): a Langevin equation for the fluid velocity fluctuation seen by the particle,
with anisotropic near-wall statistics -- the model of Dehbi (2008, "Turbulent particle dispersion in arbitrary
wall-bounded geometries: a coupled CFD-Langevin-equation based approach", Int. J. Multiphase Flow 34,
819-828), after Iliopoulos & Hanratty (1999) and Mito & Hanratty (2002).

The fluctuation is carried in normalised form, eta_i = u'_i / sigma_i, in a local frame (e_s along the mean
flow parallel to the nearest wall, e_n the wall normal into the fluid, e_z = e_n x e_s):

    d eta_i = -eta_i dt / T_L + (d sigma_i / d x_i) dt + sqrt(2 / T_L) dW_i                    (1)

(Dehbi 2008, normalised Langevin equation with the drift correction).  For one inhomogeneous direction (the
wall normal) eq. (1) is exactly Thomson's (1987, J. Fluid Mech. 180, 529) well-mixed Gaussian model
du = [-u/T_L + sigma sigma' (1 + u^2/sigma^2)] dt + sqrt(2 sigma^2/T_L) dW written for eta = u/sigma (Ito:
d eta = du/sigma - u sigma' dy/sigma^2 with dy = u dt), so tracers stay well mixed: without the drift term
they would pile up where sigma_n is small, i.e. at the wall.  Over a step h with frozen coefficients,
eq. (1) is integrated exactly (Ornstein-Uhlenbeck):

    eta_i(t+h) = eta_i(t) e^{-h/T_L} + T_L (d sigma_i / d x_i) (1 - e^{-h/T_L}) + sqrt(1 - e^{-2h/T_L}) xi_i   (2)

with xi_i ~ N(0, 1) (Dehbi 2008, discretised form).

Statistics.  Far from walls the RANS field's isotropic sigma = sqrt(2k/3) and T_L = C_L k / epsilon (the DRW's
time scale: both models then give the tracer diffusivity (2k/3) T_L).  Near a wall (y+ = y u_tau / nu < 100)
the wall-normal rms, which controls deposition, follows the DNS-based fit of Kallio & Reeks (1989, Int. J.
Multiphase Flow 15, 433-446, eq. for v'+):

    sigma_n+ = 0.005 y+^2 / (1 + 0.002923 y+^2.128)                                            (3)

(sigma_n ~ y^2 at the wall, as the continuity equation requires), and the Lagrangian time their fit:

    T_L+ = 10 (y+ <= 5),   T_L+ = 7.122 + 0.5731 y+ - 0.00129 y+^2 (5 < y+ <= 200)               (4)

(Kallio & Reeks 1989; T_L+ = T_L u_tau^2 / nu).  Between y+ = 100 and 200 both blend smoothly (cubic
smoothstep weight w) into the isotropic RANS values: sigma_n = sigma_iso - w max(sigma_iso - sigma_n,KR, 0)
-- eq. (3) never raises sigma_n above sigma_iso --, T_L = w T_L,KR + (1 - w) C_L k/epsilon.  The two
wall-parallel components share the rest of the RANS k: sigma_s = sigma_z = sqrt(max(2k - sigma_n^2, 0) / 2)
(so that (sigma_s^2 + sigma_n^2 + sigma_z^2)/2 = k; this project's choice where Dehbi uses DNS fits for them
too: they matter little for deposition, where the wall-normal fluctuation decides).  The drift terms
d sigma_i / d x_i are the analytic derivatives of these profiles along e_i (through the wall distance and the
tet's gradient of k).
"""

from __future__ import annotations

import math

from bouncestick.jit import njit

Y_BLEND0, Y_BLEND1 = 100.0, 200.0  # y+ where the near-wall fits start blending into the RANS values, and end


@njit(cache=True, error_model="numpy", inline="always")
def near_wall_weight(yp):
    """1 for y+ <= 100, 0 for y+ >= 200, cubic smoothstep in between."""
    if yp <= Y_BLEND0:
        return 1.0
    if yp >= Y_BLEND1:
        return 0.0
    s = (yp - Y_BLEND0) / (Y_BLEND1 - Y_BLEND0)
    return 1.0 - s * s * (3.0 - 2.0 * s)


@njit(cache=True, error_model="numpy", inline="always")
def sigma_normal_plus(yp):
    """Wall-normal rms in wall units, Kallio & Reeks (1989): 0.005 y+^2 / (1 + 0.002923 y+^2.128), eq. (3)."""
    return 0.005 * yp * yp / (1.0 + 0.002923 * yp**2.128)


@njit(cache=True, error_model="numpy", inline="always")
def lagrangian_time_plus(yp):
    """Fluid Lagrangian integral time in wall units, Kallio & Reeks (1989), eq. (4)."""
    if yp <= 5.0:
        return 10.0
    return 7.122 + 0.5731 * yp - 0.00129 * yp * yp


@njit(cache=True, error_model="numpy", inline="always")
def rms(y, k, utau, nu):
    """(sigma_n, sigma_t): wall-normal and wall-parallel rms fluctuation at wall distance y [m] for the
    RANS k, friction velocity utau and kinematic viscosity nu (docstring of the module)."""
    s_n, s_t, _, _, _, _ = rms_and_slopes(y, k, utau, nu)
    return s_n, s_t


@njit(cache=True, error_model="numpy", inline="always")
def rms_and_slopes(y, k, utau, nu):
    """sigma_n, sigma_t and their partial derivatives d/dy (at fixed k) and d/dk (at fixed y):
    (sigma_n, sigma_t, dsigma_n/dy, dsigma_n/dk, dsigma_t/dy, dsigma_t/dk), analytic.

    sigma_iso = sqrt(2k/3), d sigma_iso/dk = 1/(3 sigma_iso); sigma_KR = utau f(y+) with eq. (3),
    f' = 0.005 y+ (2 + a (2 - b) y+^b) / (1 + a y+^b)^2 (a = 0.002923, b = 2.128); where sigma_KR < sigma_iso,
    sigma_n = (1 - w) sigma_iso + w sigma_KR; sigma_t^2 = (2k - sigma_n^2)/2, so
    dsigma_t = (dk - sigma_n dsigma_n) / (2 sigma_t)."""
    k = max(k, 0.0)
    s_iso = math.sqrt(2.0 * k / 3.0)
    diso = 1.0 / (3.0 * s_iso) if s_iso > 0.0 else 0.0
    s_n, sn_y, sn_k = s_iso, 0.0, diso
    if utau > 0.0:
        yp = y * utau / nu
        w = near_wall_weight(yp)
        if w > 0.0:
            ypb = yp**2.128
            den = 1.0 + 0.002923 * ypb
            s_kr = utau * 0.005 * yp * yp / den  # eq. (3)
            if s_kr < s_iso:
                dkr = utau * (utau / nu) * 0.005 * yp * (2.0 + 0.002923 * (2.0 - 2.128) * ypb) / (den * den)
                dw = 0.0
                if yp > Y_BLEND0 and yp < Y_BLEND1:
                    sb = (yp - Y_BLEND0) / (Y_BLEND1 - Y_BLEND0)
                    dw = -6.0 * sb * (1.0 - sb) / (Y_BLEND1 - Y_BLEND0) * (utau / nu)
                s_n = (1.0 - w) * s_iso + w * s_kr
                sn_y = -dw * (s_iso - s_kr) + w * dkr
                sn_k = (1.0 - w) * diso
    t2 = max(2.0 * k - s_n * s_n, 0.0) / 2.0
    s_t = math.sqrt(t2)
    st_y = st_k = 0.0
    if s_t > 0.0:
        st_y = -s_n * sn_y / (2.0 * s_t)
        st_k = (1.0 - s_n * sn_k) / (2.0 * s_t)
    return s_n, s_t, sn_y, sn_k, st_y, st_k


@njit(cache=True, error_model="numpy", inline="always")
def lagrangian_time(y, k, eps, utau, nu, time_scale):
    """T_L: Kallio & Reeks near the wall, C_L k / epsilon away from it, blended (module docstring)."""
    t_core = time_scale * k / eps if (eps > 0.0 and k > 0.0) else 0.0
    if not utau > 0.0:
        return t_core
    yp = y * utau / nu
    w = near_wall_weight(yp)
    if w <= 0.0:
        return t_core
    return w * lagrangian_time_plus(yp) * nu / (utau * utau) + (1.0 - w) * t_core


@njit(cache=True, error_model="numpy")
def local_statistics(k, eps, y, n0, n1, n2, utau, gk0, gk1, gk2, u0, u1, u2, nu, time_scale, cw):
    """The CRW's local frame and statistics at the particle, into cw[0:16]:
    e_s (0:3), e_n (3:6), e_z (6:9), sigma_s, sigma_n, sigma_z (9:12), d sigma_i / d x_i along e_i (12:15),
    T_L (15).  n: direction away from the nearest wall (interpolated; any length), gk: grad k, u: mean
    velocity."""
    nn = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
    if nn > 1e-12:
        n0, n1, n2 = n0 / nn, n1 / nn, n2 / nn
    else:  # no wall anywhere (or exactly between two): any frame does, the statistics are isotropic there
        n0, n1, n2 = 0.0, 0.0, 1.0
    un = u0 * n0 + u1 * n1 + u2 * n2
    s0, s1, s2 = u0 - un * n0, u1 - un * n1, u2 - un * n2
    sn = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
    if sn <= 1e-12 * (math.sqrt(u0 * u0 + u1 * u1 + u2 * u2) + 1e-300):
        # no wall-parallel mean flow: e_s along the coordinate axis most parallel to the wall
        a0, a1, a2 = 0.0, 0.0, 0.0
        if abs(n0) <= abs(n1) and abs(n0) <= abs(n2):
            a0 = 1.0
        elif abs(n1) <= abs(n2):
            a1 = 1.0
        else:
            a2 = 1.0
        an = a0 * n0 + a1 * n1 + a2 * n2
        s0, s1, s2 = a0 - an * n0, a1 - an * n1, a2 - an * n2
        sn = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
    s0, s1, s2 = s0 / sn, s1 / sn, s2 / sn
    cw[0], cw[1], cw[2] = s0, s1, s2
    cw[3], cw[4], cw[5] = n0, n1, n2
    cw[6], cw[7], cw[8] = n1 * s2 - n2 * s1, n2 * s0 - n0 * s2, n0 * s1 - n1 * s0  # e_z = e_n x e_s
    sig_n, sig_t, sn_y, sn_k, _, st_k = rms_and_slopes(y, k, utau, nu)
    cw[9], cw[10], cw[11] = sig_t, sig_n, sig_t
    # drift d sigma_i / d x_i along e_i = (d sigma_i/dy) (e_i . grad y) + (d sigma_i/dk) (e_i . grad k), with
    # grad y = e_n: only the normal component sees the wall-distance profile
    g_s = gk0 * cw[0] + gk1 * cw[1] + gk2 * cw[2]
    g_n = gk0 * n0 + gk1 * n1 + gk2 * n2
    g_z = gk0 * cw[6] + gk1 * cw[7] + gk2 * cw[8]
    cw[12] = st_k * g_s
    cw[13] = sn_y + sn_k * g_n
    cw[14] = st_k * g_z
    cw[15] = lagrangian_time(y, k, eps, utau, nu, time_scale)
