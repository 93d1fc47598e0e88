"""Thornton-Ning adhesive elastic-perfectly-plastic normal contact (paper eqs 5-17).

All in the work-of-adhesion convention: Gamma [J/m2], pull-off force F_c = (3/2) pi Gamma R.
A JKR branch of curvature radius R_e and overlap offset delta_p is parametrised by the
contact radius a (Johnson, Kendall & Roberts 1971; Johnson 1985 ch. 5):

    delta - delta_p = a^2 / R_e - sqrt(2 pi Gamma a / E*)
    F               = 4 E* a^3 / (3 R_e) - sqrt(8 pi Gamma E* a^3)          (= P1 - 2 sqrt(F_c P1))

We evaluate F(delta) on this curve exactly instead of integrating the paper's incremental
stiffnesses (eqs 5-6, 16-17): the incremental form is the derivative of this curve, and the
exact form cannot drift. Only the plastic branch (eq 12) is integrated incrementally.
"""

import math

import numpy as np

from bouncestick.jit import njit


@njit(cache=True)
def stable_branch_end(r_eff, c_adh):
    """s = sqrt(a) at the end of the stable JKR branch, where d(delta)/da = 0 (a^3 = pi Gamma R_e^2 / (8 E*))."""
    return np.cbrt(0.25 * c_adh * r_eff)  # libm's cube root, rather than pow with an inexact 1/3


@njit(cache=True)
def jkr_radius(delta_rel, r_eff, c_adh, s_guess, s_min):
    """Contact radius a on a JKR branch at relative overlap ``delta_rel``.

    Solves s^4/R_e - c s = delta_rel for s = sqrt(a), c = sqrt(2 pi Gamma / E*), on the stable
    branch (s above the minimum of delta). Halley's method from the previous step's s (the function is
    convex): one or two iterations from a guess within a few per cent. ``s_min`` is :func:`stable_branch_end`.
    Without adhesion (c = 0) it is Hertz, a = sqrt(R_e delta).
    """
    if c_adh == 0.0:
        return math.sqrt(r_eff * max(delta_rel, 0.0))
    s = max(s_guess, s_min * 1.000001)
    inv_r = 1.0 / r_eff
    for _ in range(60):
        s2 = s * s
        f = s2 * s2 * inv_r - c_adh * s - delta_rel
        fp = 4.0 * s2 * s * inv_r - c_adh
        den = 2.0 * fp * fp - 12.0 * f * s2 * inv_r
        # Halley's step (cubic convergence, one division); Newton's where f f'' > 2 f'^2 (far above the root)
        s_new = s - 2.0 * f * fp / den if den > 0.0 else s - f / fp
        if s_new < s_min:
            s_new = 0.5 * (s + s_min)
        # cubic convergence: a step below 1e-6 s leaves an error of order 1e-18 s
        converged = abs(s_new - s) <= 1e-6 * s
        s = s_new
        if converged:
            break
    return s * s


@njit(cache=True)
def jkr_force(a, r_eff, e_star, gamma):
    """JKR normal force for contact radius a (positive = repulsive)."""
    a3 = a * a * a
    return 4.0 * e_star * a3 / (3.0 * r_eff) - math.sqrt(8.0 * math.pi * gamma * e_star * a3)


@njit(cache=True)
def jkr_overlap(a, r_eff, e_star, gamma):
    """Relative overlap of a JKR branch for contact radius a."""
    return a * a / r_eff - math.sqrt(2.0 * math.pi * gamma * a / e_star)


@njit(cache=True)
def separation_overlap(r_eff, e_star, gamma):
    """delta_c: the stable (displacement-controlled) JKR branch ends at delta_rel = -delta_c,
    where F = -(5/9) F_c (Thornton & Ning 1998; Johnson 1985 eq 5.70)."""
    return 0.75 * np.cbrt(math.pi**2 * gamma**2 * r_eff / e_star**2)


@njit(cache=True)
def yield_contact_radius(radius, e_star, gamma, p_y):
    """Contact radius a_y at which the JKR centre pressure reaches p_y (paper eq 11, Gamma convention):

        p_y = 2 E* a_y / (pi R) - sqrt(2 Gamma E* / (pi a_y)).

    Without adhesion a_y = pi p_y R / (2 E*) (Thornton 1997). The right-hand side is increasing and
    concave in a, so Newton from the adhesion-free value (which lies below the root) converges monotonically.
    """
    a = math.pi * p_y * radius / (2.0 * e_star)
    if gamma == 0.0:
        return a
    k1 = 2.0 * e_star / (math.pi * radius)
    k2 = math.sqrt(2.0 * gamma * e_star / math.pi)
    for _ in range(100):
        g = k1 * a - k2 / math.sqrt(a) - p_y
        gp = k1 + 0.5 * k2 * a ** (-1.5)
        a_new = a - g / gp
        if abs(a_new - a) <= 1e-15 * a:
            return a_new
        a = a_new
    return a


@njit(cache=True)
def plastic_stiffness(a, radius, e_star, p_y, a_yield, a_crit):
    """Plastic-adhesive loading stiffness dF/d(delta) (paper eq 12, corrected).

    The paper prints 3 pi R p_y as the first term; without adhesion that does not reduce to
    Thornton (1997), whose plastic loading is F = F_y + pi p_y R (delta - delta_y), and whose
    restitution closed form we reproduce (tests/bouncestick/test_plasticity.py). We use pi R p_y.
    The adhesive term is as printed, with a the elastic-equivalent contact radius and a_c eq 13.
    """
    x = a_crit / a
    y = x * math.sqrt(x)
    return math.pi * radius * p_y - 2.0 * a_yield * e_star * y / (3.0 - y)


@njit(cache=True)
def flattened_radius(radius, fn1_star, fn_star, pull_off):
    """Radius of curvature of the flattened contact for unloading (paper eq 15):
    R_p = R F_n1* / (F_n* + sqrt(4 F_c F_n1*)). Without adhesion it equals Thornton's (1997)
    R_p = 4 E* a*^3 / (3 F*) since a*^2 = R delta* on the elastic-equivalent curve."""
    return radius * fn1_star / (fn_star + math.sqrt(4.0 * pull_off * fn1_star))


@njit(cache=True)
def sticking_velocity(radius, density, e_star, gamma):
    """Thornton & Ning (1998) sticking velocity of an elastic adhesive sphere on a wall:
    V_s = 1.84 (Gamma^5 / (rho^3 E*^2 R^5))^(1/6) (separation at -delta_c, no damping)."""
    return 1.84 * (gamma**5 / (density**3 * e_star**2 * radius**5)) ** (1.0 / 6.0)


@njit(cache=True)
def escape_work(a, r_eff, e_star, gamma):
    """Work the contact force does on the particle as it moves out along its JKR branch from contact
    radius a to separation (a_sep^3 = pi Gamma R_e^2 / (8 E*)): U(a) - U(a_sep) with U = integral of F d(delta).

    With F = (4E*/3R_e) a^3 - b a^(3/2), delta = a^2/R_e - c a^(1/2), b = sqrt(8 pi Gamma E*),
    c = sqrt(2 pi Gamma / E*):  U(a) = 8E* a^5 / (15 R_e^2) - (2/7)(2E* c/(3R_e) + 2b/R_e) a^(7/2) + b c a^2 / 4.
    A particle whose normal kinetic energy is below -escape_work can never separate: damping, friction
    and rolling only remove energy (the capture criterion, docs/physics.md).
    """
    return escape_work_to(a, r_eff, e_star, gamma, np.cbrt(math.pi * gamma * r_eff * r_eff / (8.0 * e_star)))


@njit(cache=True)
def escape_work_to(a, r_eff, e_star, gamma, a_sep):
    """:func:`escape_work` with the branch's separation radius a_sep given (= :func:`stable_branch_end`
    squared, which a caller that integrates along the branch already has: no cube root per call)."""
    k5, k7, k2 = escape_coefficients(r_eff, e_star, gamma)
    return escape_potential(a, k5, k7, k2) - escape_potential(a_sep, k5, k7, k2)


@njit(cache=True)
def escape_coefficients(r_eff, e_star, gamma):
    """(k5, k7, k2) of the potential U(a) = k5 a^5 - k7 a^(7/2) + k2 a^2 of :func:`escape_work`."""
    b = math.sqrt(8.0 * math.pi * gamma * e_star)
    c = math.sqrt(2.0 * math.pi * gamma / e_star)
    k5 = 8.0 * e_star / (15.0 * r_eff * r_eff)
    k7 = 2.0 / 7.0 * (2.0 * e_star * c / (3.0 * r_eff) + 2.0 * b / r_eff)
    return k5, k7, 0.25 * b * c


@njit(cache=True, inline="always")
def escape_potential(a, k5, k7, k2):
    """U(a) of :func:`escape_work` from :func:`escape_coefficients`."""
    return k5 * a**5 - k7 * a**3 * math.sqrt(a) + k2 * a * a
