"""The explicit DEM time loop of one sphere hitting a flat wall (paper eqs 2-4).

Velocity-Verlet (kick-drift-kick) integration of the normal and tangential velocity and the spin,
with the normal force evaluated on the current Thornton-Ning branch:

    branch 0  elastic-adhesive JKR curve of radius R          (eqs 5-10)
    branch 1  plastic-adhesive loading, dF = K_np d(delta)    (eqs 11-14)
    branch 2  elastic-adhesive unloading, radius R_p, offset delta_p  (eqs 15-17)

Internally the normal velocity v_n is positive away from the wall, the overlap delta positive into it.
"""

import math

import numpy as np

from bouncestick.jit import njit, prange

from .integrators.adaptive import resolve_adaptive
from .kernels import layout as L
from .kernels.approach import approach
from .kernels.damping import damping_coefficient
from .kernels.energy import project_no_gain
from .kernels.normal import (
    escape_work,
    flattened_radius,
    jkr_force,
    jkr_overlap,
    jkr_radius,
    plastic_stiffness,
    separation_overlap,
    stable_branch_end,
    yield_contact_radius,
)
from .kernels.rolling import advance_rolling_displacement, rolling_moment, zero_load_radius
from .kernels.tangential import MINDLIN, mindlin_force, tangential_force, tangential_stiffness

N_OUT = 12  # stuck, outcome, cor_n, cor_t, omega, contact_time, max_overlap, max_normal_force, steps,
#             rebound normal velocity, rebound tangential velocity, time-step


@njit(cache=True)
def resolve_impact(radius, speed, angle, spin0, pair, flags, hist, every, out):
    """Resolve one impact; writes N_OUT numbers into ``out`` and returns the number of history rows.

    ``angle`` is the impingement angle from the wall plane in radians; ``spin0`` the incoming spin
    about e_z = t x n (rad/s). ``hist`` (rows x N_HISTORY) is filled every ``every`` steps if every > 0.
    """
    e_star = pair[L.E_STAR]
    # set-up, squeeze film on approach (eq 21) and time scale (eq 4): kernels.approach
    mass, inertia, gamma, pull_off, c_adh, vn0, vt0, dv_film, vn1, v_ref, t_c = approach(
        radius, speed, angle, pair, flags)
    for i in range(N_OUT):
        out[i] = 0.0
    if vn1 <= 0.0:
        out[0] = 1.0
        out[1] = L.STUCK_FILM_APPROACH
        return 0
    dt = pair[L.FDT] * t_c
    n_max = int(math.ceil(pair[L.MAX_CONTACT_TIME] / pair[L.FDT]))

    # plasticity, computed once per impact outside the loop (eq 11, eq 13)
    p_y = pair[L.P_Y]
    plastic = flags[L.PLASTICITY] == 1 and p_y < np.inf
    a_yield = 0.0
    a_crit = 0.0
    delta_yield = 0.0
    force_yield = 0.0
    if plastic:
        a_yield = yield_contact_radius(radius, e_star, gamma, p_y)
        a_crit = (9.0 * math.pi * gamma * radius * radius / (8.0 * e_star)) ** (1.0 / 3.0)
        delta_yield = jkr_overlap(a_yield, radius, e_star, gamma)
        force_yield = jkr_force(a_yield, radius, e_star, gamma)

    alpha = pair[L.ALPHA] if flags[L.VISCOELASTICITY] == 1 else 0.0
    mu = pair[L.MU] if flags[L.FRICTION] == 1 else 0.0
    law = flags[L.TANGENTIAL_LAW]
    damp_t = 1.0 if flags[L.TANGENTIAL_DAMPING] == 1 else 0.0  # eta_t = eta_n, or no tangential dashpot
    g_star = pair[L.G_STAR]
    rolling = flags[L.ROLLING] == 1 and gamma > 0.0
    xi_crit = pair[L.XI_RATIO] * radius
    a_zero = zero_load_radius(radius, e_star, gamma) if rolling else 1.0

    # state at first contact: delta = 0, JKR snap-in radius (F = -8/9 F_c)
    t = 0.0
    delta = 0.0
    vn = -vn1
    vt = vt0
    om = spin0
    branch = 0
    r_eff = radius
    delta_p = 0.0
    delta_sep = separation_overlap(radius, e_star, gamma)
    s_end_r = stable_branch_end(radius, c_adh)
    s_end = s_end_r
    a = (2.0 * math.pi * gamma * radius * radius / e_star) ** (1.0 / 3.0) if gamma > 0.0 else 0.0
    fn = jkr_force(a, radius, e_star, gamma)
    delta_star = 0.0
    fn_star = 0.0
    k_plastic = 0.0
    a_prev = 0.0
    spring = 0.0
    t_rev = 0.0  # Mindlin-Deresiewicz: force at the last reversal, the branch (0 virgin, +-1), last mu N
    md_mode = 0
    limit_prev = 0.0
    xi = 0.0
    ft = 0.0
    mr = 0.0
    eta = damping_coefficient(alpha, mass, a, e_star)
    fd = -eta * vn
    if mu > 0.0:
        ft, spring = tangential_force(0.0, vt + radius * om, dt, 0.0, 1.0, damp_t * eta,
                                      mu * abs(fn + fd + 2.0 * pull_off))
    acc_n = (fn + fd) / mass
    acc_t = ft / mass
    acc_om = (radius * ft + mr) / inertia

    max_overlap = 0.0
    max_fn = fn
    moving_out = False
    captured = False
    separated = False
    rows = 0
    steps = 0
    if every > 0 and hist.shape[0] > 0:
        hist[0, 0] = t
        hist[0, 1] = delta
        hist[0, 2] = a
        hist[0, 3] = fn
        hist[0, 4] = fd
        hist[0, 5] = ft
        hist[0, 6] = vn
        hist[0, 7] = vt
        hist[0, 8] = om
        hist[0, 9] = vt + radius * om
        hist[0, 10] = xi
        rows = 1

    for k in range(1, n_max + 1):
        steps = k
        a_prev = a
        delta_prev = delta
        vn_prev = vn
        vt_prev = vt
        om_prev = om
        # kick (half) - drift
        vn_h = vn + 0.5 * dt * acc_n
        vt_h = vt + 0.5 * dt * acc_t
        om_h = om + 0.5 * dt * acc_om
        d_delta = -vn_h * dt
        delta += d_delta
        t += dt

        # normal force on the current branch
        if branch == 1 and d_delta < 0.0:
            # maximum penetration was the previous step: start elastic-adhesive unloading (eq 15)
            delta_star = delta - d_delta
            fn_star = fn
            fn1_star = 4.0 * e_star * a**3 / (3.0 * radius)
            r_eff = flattened_radius(radius, fn1_star, fn_star, pull_off)
            delta_p = delta_star - jkr_overlap(a, r_eff, e_star, gamma)
            delta_sep = separation_overlap(r_eff, e_star, gamma)
            s_end = stable_branch_end(r_eff, c_adh)
            branch = 2
        if branch == 2 and delta > delta_star:
            # reloading past the previous maximum: plastic loading resumes from (delta*, F*)
            branch = 1
            r_eff = radius
            s_end = s_end_r
            a_new = jkr_radius(delta, radius, c_adh, math.sqrt(a), s_end_r)
            k_plastic = plastic_stiffness(a_new, radius, e_star, p_y, a_yield, a_crit)
            fn = fn_star + k_plastic * (delta - delta_star)
            a = a_new
        elif branch == 1:
            a_new = jkr_radius(delta, radius, c_adh, math.sqrt(a), s_end_r)
            k_new = plastic_stiffness(a_new, radius, e_star, p_y, a_yield, a_crit)
            fn += 0.5 * (k_plastic + k_new) * d_delta  # trapezoidal increment of eq 14
            k_plastic = k_new
            a = a_new
        else:
            rel = delta - delta_p
            if rel < -delta_sep or (gamma == 0.0 and rel <= 0.0):
                # separation within this step: the contact forces acted for the fraction theta of it
                # (linear in the overlap), then the particle flies free. Second order in dt, unlike
                # taking the state at the end of the step.
                rel_prev = delta_prev - delta_p
                theta = (rel_prev + delta_sep) / (rel_prev - rel) if rel_prev > rel else 0.0
                theta = min(max(theta, 0.0), 1.0)
                separated = True
                vn = vn_prev + theta * dt * acc_n
                vt = vt_prev + theta * dt * acc_t
                om = om_prev + theta * dt * acc_om
                t += (theta - 1.0) * dt
                break
            a = jkr_radius(rel, r_eff, c_adh, math.sqrt(a), s_end)
            if branch == 0 and plastic and a > a_yield and d_delta > 0.0:
                branch = 1  # yield (eq 11): plastic loading from (delta_y, F_y)
                k_plastic = plastic_stiffness(a, radius, e_star, p_y, a_yield, a_crit)
                fn = force_yield + k_plastic * (delta - delta_yield)
            else:
                fn = jkr_force(a, r_eff, e_star, gamma)

        # viscoelastic damping (eqs 18-19)
        eta = damping_coefficient(alpha, mass, a, e_star)
        fd = -eta * vn_h
        # tangential spring-dashpot-slider (eqs 23-25), eta_t = eta_n (or 0), law by id
        if mu > 0.0:
            slip = vt_h + radius * om_h
            ratio = a / a_prev if a_prev > 0.0 else 1.0
            k_t = tangential_stiffness(g_star, 0.5 * (a + a_prev))
            limit = mu * abs(fn + fd + 2.0 * pull_off)
            if law == MINDLIN:
                ft, spring, t_rev, md_mode = mindlin_force(spring, t_rev, md_mode, slip, dt, k_t, ratio,
                                                           damp_t * eta, limit, limit_prev)
                limit_prev = limit
            else:
                ft, spring = tangential_force(spring, slip, dt, k_t, ratio, damp_t * eta, limit)
        # rolling adhesion (eqs 26-27)
        if rolling:
            xi = advance_rolling_displacement(xi, radius * om_h, dt, xi_crit)
            mr = rolling_moment(xi, a, pull_off, a_zero)

        # kick (half)
        acc_n = (fn + fd) / mass
        acc_t = ft / mass
        acc_om = (radius * ft + mr) / inertia
        vn = vn_h + 0.5 * dt * acc_n
        vt = vt_h + 0.5 * dt * acc_t
        om = om_h + 0.5 * dt * acc_om

        if delta > max_overlap:
            max_overlap = delta
        if fn > max_fn:
            max_fn = fn
        if every > 0 and k % every == 0 and rows < hist.shape[0]:
            hist[rows, 0] = t
            hist[rows, 1] = delta
            hist[rows, 2] = a
            hist[rows, 3] = fn
            hist[rows, 4] = fd
            hist[rows, 5] = ft
            hist[rows, 6] = vn
            hist[rows, 7] = vt
            hist[rows, 8] = om
            hist[rows, 9] = vt + radius * om
            hist[rows, 10] = xi
            rows += 1
        # capture criterion (docs/physics.md): the normal kinetic energy cannot pay the adhesive work
        # left to separation along the branch the particle would unload on (checked every 16 steps),
        # or the particle was moving out and turned back in contact.
        if vn > 0.0:
            moving_out = True
        elif moving_out and vn < 0.0 and not captured:
            captured = True
        if gamma > 0.0 and not captured and k % 16 == 0:
            if branch == 1:
                r_unload = flattened_radius(radius, 4.0 * e_star * a**3 / (3.0 * radius), fn, pull_off)
            else:
                r_unload = r_eff
            if 0.5 * mass * vn * vn + escape_work(a, r_unload, e_star, gamma) < 0.0:
                captured = True
        if captured and flags[L.STOP_AT_CAPTURE] == 1:
            break

    out[5] = t
    out[6] = max_overlap
    out[7] = max_fn
    out[8] = steps
    out[11] = dt
    if gamma == 0.0 and separated and not captured:
        # without adhesion the exact rebound cannot gain energy; the scheme's O(f_dt^2.2) error could (kernels.energy)
        vn, vt, om = project_no_gain(vn, vt, om, vn1, vt0, spin0, mass, inertia)
    out[4] = om
    if separated and not captured:
        vn3 = vn - dv_film  # squeeze film on rebound (eq 22)
        if vn3 <= 0.0:
            out[0] = 1.0
            out[1] = L.STUCK_FILM_REBOUND
        else:
            out[1] = L.REBOUND
            out[2] = vn3 / vn0
            out[3] = vt / vt0 if vt0 > 0.0 else 0.0
            out[9] = vn3
            out[10] = vt
    else:
        out[0] = 1.0
        out[1] = L.STUCK_CONTACT if captured else L.STUCK_TIMEOUT
    if out[0] == 1.0 and flags[L.STOP_AT_CAPTURE] == 1:
        out[4] = 0.0  # a stuck particle has no rebound spin (its spin at capture is not a result)
    return rows


# -- dispatch on the integrator (flags[L.INTEGRATOR], names in layout.INTEGRATORS) ---------------------------
# Kept in this file so that numba's cache, which tracks only the defining file, recompiles them with the loop.
# Numba's cache does not see changes in the files these call (bouncestick.integrators): a change there must
# come with a change here (this line counts), or stale compiled code is loaded from __pycache__.
# Last such change: the capture function's escape potential (a call) has its coefficients set once per branch
# (contact.set_escape_branch, normal.escape_coefficients); before it, the search for a short friction/rolling
# excursion in a step uses the inner stages' samples and what the event location evaluated is reused, the
# capture function takes the separation radius as S_END^2 (contact.py), no sliver step before separation
# after an event, the final approach to separation before the error test and Halley's JKR radius.

@njit(cache=True)
def resolve(radius, speed, angle, spin0, pair, flags, hist, every, out):
    """One impact with the integrator flags[L.INTEGRATOR]: this file's Verlet loop, or the adaptive
    Dormand-Prince integrator (bouncestick.integrators.adaptive). Returns the number of history rows."""
    if flags[L.INTEGRATOR] == L.VERLET:
        return resolve_impact(radius, speed, angle, spin0, pair, flags, hist, every, out)
    return resolve_adaptive(radius, speed, angle, spin0, pair, flags, hist, every, out)


@njit(cache=True, parallel=True, split=("radii", "speeds", "angles", "spins", "out"))
def resolve_batch(radii, speeds, angles, spins, pair, flags, out):
    """Resolve many impacts in parallel over impacts (numba prange); ``out`` has shape (n, N_OUT)."""
    hist = np.zeros((0, L.N_HISTORY))
    for i in prange(radii.shape[0]):
        resolve(radii[i], speeds[i], angles[i], spins[i], pair, flags, hist, 0, out[i])


@njit(cache=True, parallel=True, split=("radii", "speeds", "angles", "spins", "pairs", "out"))
def resolve_batch_pairs(radii, speeds, angles, spins, pairs, flags, out):
    """:func:`resolve_batch` with one pair vector per impact (``pairs``: (n, N_PAIR)), for temperature tables."""
    hist = np.zeros((0, L.N_HISTORY))
    for i in prange(radii.shape[0]):
        resolve(radii[i], speeds[i], angles[i], spins[i], pairs[i], flags, hist, 0, out[i])
