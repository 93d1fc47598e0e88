"""The contact forces as a piecewise-smooth ODE, for the adaptive integrator (same model as bouncestick.solver).

State y: overlap delta, normal velocity v_n (positive away from the wall), tangential velocity v_t, spin Omega,
tangential spring force (or, while the contact shrinks, spring / a), rolling displacement xi, the normal
force on the plastic branch, and the time. Inside one *mode* (JKR branch, stick or slip, rolling free or at its
cap, contact growing or shrinking) the right-hand side is smooth; the switches between modes are the zeros of the event
functions here, which bouncestick.integrators.adaptive locates and applies.

The continuous-time equations are the limits of the Verlet loop's updates as f_dt -> 0 (bouncestick.solver,
docs/physics.md "Adaptive integrator"):

- normal force on the branch (Thornton & Ning 1998; paper eqs 5-17), dF/d(delta) = K_np on the plastic branch
  (eq 12 as corrected in kernels.normal), damping -eta_n v_n (eqs 18-19);
- Cundall-Strack spring (eqs 23-25): dF_s/dt = -k_t V_s while the contact grows; while it shrinks the spring
  is scaled with a (Mindlin-Deresiewicz unloading), d(F_s/a)/dt = -8 G* V_s; F_t = F_s - eta_t V_s while
  |F_s - eta_t V_s| < mu|F_n + F_nd + 2F_c| (stick); at the limit (slip) F_t = sigma mu|N|, and the contact
  sticks again when the stick-mode trial force would fall back inside the limit;
- rolling (eqs 26-27): d(xi)/dt = R Omega, held at +-xi_crit while R Omega pushes outwards.
"""

import math

from bouncestick.jit import njit

from ..kernels.normal import (
    escape_coefficients,
    escape_potential,
    escape_work,
    flattened_radius,
    jkr_force,
    jkr_radius,
    plastic_stiffness,
)

# constants and mode values of one impact (float vector c)
R, MASS, INERTIA, E_STAR, GAMMA, PULL_OFF, C_ADH, ALPHA, MU, G_STAR = 0, 1, 2, 3, 4, 5, 6, 7, 8, 9
P_Y, A_YIELD, A_CRIT, XI_CRIT, A_ZERO, S_END_R = 10, 11, 12, 13, 14, 15
R_EFF, DELTA_P, S_END, DELTA_SEP, DELTA_STAR, FN_STAR, SIGMA, DELTA_YIELD, FORCE_YIELD, N_SIGN, F_SCALE = (
    16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26)
U_K5, U_K7, U_K2, U_SEP = 27, 28, 29, 30  # the escape potential of the R_EFF branch (set_escape_branch)
NC = 31
# integer modes (md)
BRANCH, SLIP, CLAMP, SHRINK, FRIC, ROLL, PLASTIC = 0, 1, 2, 3, 4, 5, 6
NM = 7
# auxiliary results of one evaluation (aux)
A, FN, FD, FT, MR, S_GUESS, G_FRIC, G_ROLL, N_LOAD = 0, 1, 2, 3, 4, 5, 6, 7, 8
NA = 9
NY = 8


@njit(cache=True)
def overlap_slope(a, r_e, c_adh):
    """d(delta)/da on a JKR branch: 2a/R_e - c/(2 sqrt(a)) (zero at the branch end)."""
    return 2.0 * a / r_e - 0.5 * c_adh / math.sqrt(a)


@njit(cache=True)
def branch_radius(delta_rel, r_e, c_adh, s_guess, s_end):
    """Contact radius on a JKR branch (kernels.normal.jkr_radius), continued as the end radius beyond the
    branch end, where trial stages of a step that crosses separation may look (no iterations there)."""
    if c_adh > 0.0:
        s2 = s_end * s_end
        if s2 * s2 / r_e - c_adh * s_end >= delta_rel:
            return s2
    return jkr_radius(delta_rel, r_e, c_adh, s_guess, s_end)


@njit(cache=True, inline="always", _nrt=False)
def rhs(y, c, md, dk, row, aux, s_ind):
    """dy/dt in the current mode, into row ``row`` of dk; fills aux (contact radius, forces, friction and rolling
    event values). Inlined where it is hot (bouncestick.integrators.adaptive.integrate).

    y[7] is the time. With s_ind >= 0 (else -1) the independent variable is s = sqrt(a) on an unloading branch
    instead of the time (bouncestick.integrators.adaptive, final approach to separation): a = s_ind^2, and dy/ds =
    (dy/dt) dt/ds with dt/ds = -(d delta/ds) / v_n, which is smooth where d(delta)/dt is not (the branch end).
    """
    radius = c[R]
    mass = c[MASS]
    e_star = c[E_STAR]
    gamma = c[GAMMA]
    c_adh = c[C_ADH]
    delta = y[0]
    vn = y[1]
    branch = md[BRANCH]
    if s_ind >= 0.0:
        r_e = c[R_EFF]
        a = s_ind * s_ind
        fn = jkr_force(a, r_e, e_star, gamma)
        dk[row, 6] = 0.0
    elif branch == 1:
        r_e = radius
        a = branch_radius(delta, radius, c_adh, aux[S_GUESS], c[S_END_R])
        fn = y[6]
        k_p = plastic_stiffness(a, radius, e_star, c[P_Y], c[A_YIELD], c[A_CRIT])
        dk[row, 6] = -k_p * vn
    else:
        r_e = c[R_EFF]
        a = branch_radius(delta - c[DELTA_P], r_e, c_adh, aux[S_GUESS], c[S_END])
        fn = jkr_force(a, r_e, e_star, gamma)
        dk[row, 6] = 0.0
    aux[S_GUESS] = math.sqrt(a)
    eta = c[ALPHA] * math.sqrt(mass * 4.0 / 3.0 * e_star * a)
    fd = -eta * vn
    acc_n = (fn + fd) / mass
    dk[row, 0] = -vn
    dk[row, 1] = acc_n
    ft = 0.0
    mr = 0.0
    dk[row, 4] = 0.0
    dk[row, 5] = 0.0
    n_load = fn + fd + 2.0 * c[PULL_OFF]
    if md[ROLL] == 1:
        om = y[3]
        x = a / c[A_ZERO]
        mr = -4.0 * c[PULL_OFF] * y[5] * x * math.sqrt(x)
        if md[CLAMP] == 0:
            dk[row, 5] = radius * om
            aux[G_ROLL] = abs(y[5]) - c[XI_CRIT]
        else:
            aux[G_ROLL] = -radius * om * math.copysign(1.0, y[5])
    if md[FRIC] == 1:
        slip = y[2] + radius * y[3]
        limit = c[MU] * abs(n_load)
        if md[SLIP] == 0:
            spring = y[4] * a if md[SHRINK] == 1 else y[4]
            ft = spring - eta * slip
            dk[row, 4] = -8.0 * c[G_STAR] * slip * (1.0 if md[SHRINK] == 1 else a)
            aux[G_FRIC] = abs(ft) - limit
        else:
            sigma = c[SIGMA]
            ft = sigma * limit
            # leave the slip when the stick-mode trial force F_s - eta V_s would move inside the limit:
            # sigma d(trial)/dt < d(limit)/dt (the Verlet slider's test |trial| > limit, as dt -> 0)
            acc_s = ft / mass + radius * (radius * ft + mr) / c[INERTIA]
            if a > 0.0:
                da = -vn / max(overlap_slope(a, r_e, c_adh), 1e-9)  # d(a)/dt; unbounded at the branch end
                d_eta = 0.5 * eta / a * da
                spring = ft + eta * slip
                d_trial = -8.0 * c[G_STAR] * a * slip - d_eta * slip - eta * acc_s
                if md[SHRINK] == 1:
                    d_trial += spring * da / a
                if branch == 1:
                    d_fn = -plastic_stiffness(a, radius, e_star, c[P_Y], c[A_YIELD], c[A_CRIT]) * vn
                else:
                    d_fn = (4.0 * e_star * a * a / r_e - 1.5 * math.sqrt(8.0 * math.pi * gamma * e_star * a)) * da
                d_limit = c[MU] * math.copysign(1.0, n_load) * (d_fn - d_eta * vn - eta * acc_n)
                aux[G_FRIC] = d_limit - sigma * d_trial
            else:
                aux[G_FRIC] = -1.0
    dk[row, 2] = ft / mass
    dk[row, 3] = (radius * ft + mr) / c[INERTIA]
    dk[row, 7] = 1.0
    if s_ind >= 0.0:
        dt_ds = -(4.0 * a * s_ind / r_e - c_adh) / vn
        for i in range(NY):
            dk[row, i] *= dt_ds
    aux[A] = a
    aux[FN] = fn
    aux[FD] = fd
    aux[FT] = ft
    aux[MR] = mr
    aux[N_LOAD] = n_load


@njit(cache=True, _nrt=False)
def set_escape_branch(c):
    """The escape potential's coefficients on the branch of radius R_EFF and its value at the branch's
    separation radius S_END^2, for :func:`capture_value` (set with R_EFF and S_END: two square roots and a
    handful of divisions per branch instead of per evaluation)."""
    k5, k7, k2 = escape_coefficients(c[R_EFF], c[E_STAR], c[GAMMA])
    c[U_K5] = k5
    c[U_K7] = k7
    c[U_K2] = k2
    c[U_SEP] = escape_potential(c[S_END] * c[S_END], k5, k7, k2)


@njit(cache=True, _nrt=False)
def capture_value(y, c, md, aux):
    """> 0 when the particle can no longer separate: -(1/2 m v_n^2 + escape work along the branch it would
    unload on) (kernels.normal.escape_work; docs/physics.md, capture criterion). Needs aux of the same y."""
    a = aux[A]
    if md[BRANCH] == 1:
        r_unload = flattened_radius(c[R], 4.0 * c[E_STAR] * a**3 / (3.0 * c[R]), aux[FN], c[PULL_OFF])
        return -(0.5 * c[MASS] * y[1] * y[1] + escape_work(a, r_unload, c[E_STAR], c[GAMMA]))
    # on the R_EFF branch, ending at S_END^2: kernels.normal.escape_work_to with set_escape_branch's coefficients
    return -(0.5 * c[MASS] * y[1] * y[1] + escape_potential(a, c[U_K5], c[U_K7], c[U_K2]) - c[U_SEP])
