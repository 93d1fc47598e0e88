"""Adaptive DEM integrator: Dormand-Prince 5(4) with error control and exact event location.

The same impact as bouncestick.solver.resolve_impact (same force model, outputs and capture criterion), but
integrated with an embedded Runge-Kutta pair (bouncestick.integrators.dopri) whose step follows a local error
tolerance, and with every switch of the piecewise-smooth model located as a root of its event function on the
step's continuous extension (Illinois false position), then applied exactly there and the integration
restarted. The events (bouncestick.integrators.contact):

    yield            overlap reaches delta_y on the elastic branch                 -> plastic branch (eq 11)
    turn-out         v_n crosses 0 upwards (maximum overlap)                       -> unloading, R_p (eq 15)
    turn-in          v_n crosses 0 downwards after moving out                      -> captured (reversal)
    separation       delta - delta_p reaches -delta_c (0 without adhesion)         -> rebound
    reload           overlap passes delta* on the unloading branch                 -> plastic loading again
    stick/slip       |F_s - eta V_s| reaches mu|N|; slip ends when the trial would fall inside the limit
    rolling          |xi| reaches xi_crit; released when R Omega turns inwards
    capture          1/2 m v_n^2 + escape work changes sign                        -> captured (escape energy)
    load sign        N = F_n + F_nd + 2F_c changes sign (the Coulomb limit mu|N| has a kink and touches 0)

docs/physics.md ("Adaptive integrator") describes the error norm and the remaining energy projection.
"""

import math

import numpy as np

from bouncestick.jit import njit

from ..kernels import layout as L
from ..kernels.approach import approach
from ..kernels.energy import project_no_gain
from ..kernels.normal import (
    flattened_radius,
    jkr_force,
    jkr_overlap,
    plastic_stiffness,
    separation_overlap,
    stable_branch_end,
    yield_contact_radius,
)
from ..kernels.rolling import zero_load_radius
from . import contact as K
from .dopri import A as RK_A
from .dopri import B as RK_B
from .dopri import C as RK_C
from .dopri import E as RK_E
from .dopri import P as RK_P

N_OUT = 12
#: least-squares parabola a + b x + c x^2 through event values at the step fractions x = 0, the four inner
#: stages of dopri.C (0.2, 0.3, 0.8, 8/9) and 1: rows a, b, c of the pseudo-inverse
_X = np.array([0.0, RK_C[1], RK_C[2], RK_C[3], RK_C[4], 1.0])
LSQ = np.linalg.pinv(np.vstack((np.ones(6), _X, _X * _X)).T)
# events
EV_YIELD, EV_TURN_OUT, EV_TURN_IN, EV_SEP, EV_RELOAD, EV_FRIC, EV_ROLL, EV_CAPTURE, EV_LOAD = 0, 1, 2, 3, 4, 5, 6, 7, 8
N_EV = 9
#: most loop passes (steps + rejections + events) of one impact: beyond, the contact counts as unresolved
MAX_ITER = 200_000
#: largest step, in units of T_c (a contact lasts ~2.5 T_c): no event can hide inside one step
MAX_STEP = 0.25


@njit(cache=True, inline="always", _nrt=False)
def event_values(y, c, md, aux, gamma, g):
    """Event functions of the current mode: an event fires where its value goes from < 0 to >= 0."""
    for j in range(N_EV):
        g[j] = -1.0
    branch = md[K.BRANCH]
    if branch == 0 and md[K.PLASTIC] == 1 and md[K.SHRINK] == 0:
        g[EV_YIELD] = y[0] - c[K.DELTA_YIELD]
    if md[K.SHRINK] == 0:
        g[EV_TURN_OUT] = y[1]
    else:
        g[EV_TURN_IN] = -y[1]
    if branch != 1:
        g[EV_SEP] = -(y[0] - c[K.DELTA_P] + c[K.DELTA_SEP])
    if branch == 2:
        g[EV_RELOAD] = y[0] - c[K.DELTA_STAR]
    if md[K.FRIC] == 1:
        g[EV_FRIC] = aux[K.G_FRIC]
        g[EV_LOAD] = -aux[K.N_LOAD] * c[K.N_SIGN]
    if md[K.ROLL] == 1:
        g[EV_ROLL] = aux[K.G_ROLL]
    if gamma > 0.0:
        g[EV_CAPTURE] = K.capture_value(y, c, md, aux)


@njit(cache=True, inline="always", _nrt=False)
def dense(y0, k, h, x, yout):
    """Continuous extension of the last step at y(t0 + x h) (4th order; dopri.P)."""
    x2 = x * x
    w0 = x
    w1 = x2
    w2 = x2 * x
    w3 = x2 * x2
    for i in range(y0.shape[0]):
        acc = 0.0
        for s in range(7):
            acc += k[s, i] * (RK_P[s, 0] * w0 + RK_P[s, 1] * w1 + RK_P[s, 2] * w2 + RK_P[s, 3] * w3)
        yout[i] = y0[i] + h * acc


@njit(cache=True, inline="always", _nrt=False)
def dense_one(y0, k, h, x, i):
    """Component i of :func:`dense`."""
    x2 = x * x
    acc = 0.0
    for s in range(7):
        acc += k[s, i] * (RK_P[s, 0] * x + RK_P[s, 1] * x2 + RK_P[s, 2] * x2 * x + RK_P[s, 3] * x2 * x2)
    return y0[i] + h * acc


@njit(cache=True, inline="always", _nrt=False)
def event_at(j, y0, k, h, x, c, md, aux, gamma, ytmp, dytmp, g, s0):
    """Value of event j at y(t0 + x h) on the dense output: the overlap and v_n events need one component,
    the others a force evaluation."""
    if j == EV_YIELD:
        return dense_one(y0, k, h, x, 0) - c[K.DELTA_YIELD]
    if j == EV_TURN_OUT:
        return dense_one(y0, k, h, x, 1)
    if j == EV_TURN_IN:
        return -dense_one(y0, k, h, x, 1)
    if j == EV_SEP:
        return -(dense_one(y0, k, h, x, 0) - c[K.DELTA_P] + c[K.DELTA_SEP])
    if j == EV_RELOAD:
        return dense_one(y0, k, h, x, 0) - c[K.DELTA_STAR]
    dense(y0, k, h, x, ytmp)
    K.rhs(ytmp, c, md, dytmp, 0, aux, s0 + x * h if s0 >= 0.0 else -1.0)
    event_values(ytmp, c, md, aux, gamma, g)
    return g[j]


@njit(cache=True, _nrt=False)
def event_at_call(j, y0, k, h, x, c, md, aux, gamma, ytmp, dytmp, g, s0):
    """:func:`event_at` as a call (the inlined copies stay in the hot loops only: compile time)."""
    return event_at(j, y0, k, h, x, c, md, aux, gamma, ytmp, dytmp, g, s0)


@njit(cache=True, _nrt=False)
def rhs_cold(y, c, md, dk, row, aux, s_ind):
    """contact.rhs as a call, for the restarts after events (contact.rhs is inlined where it is hot: numba's
    reference counting of array arguments costs more than the right-hand side itself)."""
    K.rhs(y, c, md, dk, row, aux, s_ind)


@njit(cache=True, _nrt=False)
def locate(j, y0, k, h, g_lo, g_hi, x_hi, c, md, aux, gamma, ytmp, dytmp, g, s0, x_tol, g_at, aux_at):
    """Smallest step fraction x in (0, 1] at which event j fires (Illinois false position on the dense output);
    returns x on the side where the event value is >= 0, so that the state is past the switch, within x_tol of
    the root. s0 > 0: the step is in s = sqrt(a) from s0 (final approach), else (s0 = -1) in time.

    Ends when the bracket is narrower than x_tol, or when the point on the >= 0 side is, by the secant slope of
    the bracket, within x_tol of the root. A point on the < 0 side that close to the root is followed by a
    trial x_tol/2 beyond it (false position alone creeps up on the root from one side: 2 of the ~7.5
    evaluations of a located friction switch were spent there).

    For the events evaluated through the right-hand side (j >= EV_FRIC), g_at and aux_at receive every event
    value and the auxiliary results at the returned x, which the caller then need not evaluate again; else
    aux_at[A] = -1 says that they are not there."""
    aux_at[K.A] = -1.0
    lo, hi = 0.0, x_hi
    side = 0
    x_next = -1.0
    for _ in range(50):
        if x_next > 0.0:
            x = x_next
            x_next = -1.0
        else:
            x = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
        if not (lo < x < hi):
            x = 0.5 * (lo + hi)
        gx = event_at(j, y0, k, h, x, c, md, aux, gamma, ytmp, dytmp, g, s0)
        g_lo0, g_hi0, lo0, hi0 = g_lo, g_hi, lo, hi
        if gx >= 0.0:
            hi, g_hi = x, gx
            if side == 1:
                g_lo *= 0.5
            side = 1
            if j >= EV_FRIC:
                for i in range(N_EV):
                    g_at[i] = g[i]
                for i in range(K.NA):
                    aux_at[i] = aux[i]
        else:
            lo, g_lo = x, gx
            if side == -1:
                g_hi *= 0.5
            side = -1
        if hi - lo < x_tol or gx == 0.0:
            break
        # distance to the root by the secant slope of the bracket before this point (kept unhalved)
        d_root = abs(gx) * (hi0 - lo0) / (g_hi0 - g_lo0) if g_hi0 > g_lo0 else 1.0
        if d_root < x_tol:
            if gx >= 0.0:
                break
            x_next = x + 0.5 * x_tol
    return hi


@njit(cache=True, inline="always", _nrt=False)
def keep_located(g_at, aux_at, g_first, aux_first):
    """Keep what :func:`locate` evaluated at the earliest event so far (aux_at[A] < 0: nothing)."""
    for i in range(N_EV):
        g_first[i] = g_at[i]
    for i in range(K.NA):
        aux_first[i] = aux_at[i]


@njit(cache=True, _nrt=False)
def settle_friction(y, c, md, dk, row, aux, s_ind):
    """Make the stick/slip mode consistent after a switch. A stick state beyond the Coulomb limit (the limit
    touches 0 where N changes sign) slides, in the direction in which sliding can go on (the trial force's
    sign is noise where the limit is ~0); a slip that cannot go on in either direction sticks again, its spring reset
    to the limit as the Verlet slider does."""
    if md[K.SLIP] == 0 and aux[K.G_FRIC] <= 0.0:
        return
    if md[K.SLIP] == 0:
        md[K.SLIP] = 1
        c[K.SIGMA] = math.copysign(1.0, aux[K.FT])
        rhs_cold(y, c, md, dk, row, aux, s_ind)
    if aux[K.G_FRIC] >= 0.0 and abs(aux[K.FT]) < 1e-6 * c[K.F_SCALE]:
        c[K.SIGMA] = -c[K.SIGMA]
        rhs_cold(y, c, md, dk, row, aux, s_ind)
    if aux[K.G_FRIC] >= 0.0:
        md[K.SLIP] = 0
        a = aux[K.A]
        eta = c[K.ALPHA] * math.sqrt(c[K.MASS] * 4.0 / 3.0 * c[K.E_STAR] * a)
        spring = aux[K.FT] + eta * (y[2] + c[K.R] * y[3])
        y[4] = (spring / a if a > 0.0 else 0.0) if md[K.SHRINK] == 1 else spring
        rhs_cold(y, c, md, dk, row, aux, s_ind)


@njit(cache=True, _nrt=False)
def write_row(hist, rows, t, y, aux, radius):
    if rows >= hist.shape[0]:
        return rows
    hist[rows, 0] = t
    hist[rows, 1] = y[0]
    hist[rows, 2] = aux[K.A]
    hist[rows, 3] = aux[K.FN]
    hist[rows, 4] = aux[K.FD]
    hist[rows, 5] = aux[K.FT]
    hist[rows, 6] = y[1]
    hist[rows, 7] = y[2]
    hist[rows, 8] = y[3]
    hist[rows, 9] = y[2] + radius * y[3]
    hist[rows, 10] = y[5]
    return rows + 1


@njit(cache=True)
def resolve_adaptive(radius, speed, angle, spin0, pair, flags, hist, every, out):
    """Resolve one impact with the adaptive integrator; the arguments and ``out`` are those of
    bouncestick.solver.resolve_impact, with the tolerance in pair[L.TOLERANCE]. History rows are written at
    every ``every``-th accepted step and at every event. Allocates the work arrays of :func:`integrate`."""
    # the work arrays are views of two buffers: two allocations instead of twenty (allocating and freeing them
    # were ~3 % of an NH4 impact in perf)
    w = np.zeros(K.NC + 5 * K.NY + 5 * K.NA + 7 * K.NY + 5 * N_EV + 5 * N_EV + 2 * N_EV)
    md = np.zeros(K.NM, dtype=np.int64)
    o = K.NC
    c = w[:o]
    sc, y, ytmp, ynew, dytmp = (w[o:o + K.NY], w[o + K.NY:o + 2 * K.NY], w[o + 2 * K.NY:o + 3 * K.NY],
                                w[o + 3 * K.NY:o + 4 * K.NY], w[o + 4 * K.NY:o + 5 * K.NY].reshape((1, K.NY)))
    o += 5 * K.NY
    aux, aux_s, aux_m = w[o:o + K.NA], w[o + K.NA:o + 2 * K.NA], w[o + 2 * K.NA:o + 3 * K.NA]
    aux_at, aux_first = w[o + 3 * K.NA:o + 4 * K.NA], w[o + 4 * K.NA:o + 5 * K.NA]
    o += 5 * K.NA
    kk = w[o:o + 7 * K.NY].reshape((7, K.NY))
    o += 7 * K.NY
    g0, g1, gtmp, gmid, xm = (w[o:o + N_EV], w[o + N_EV:o + 2 * N_EV], w[o + 2 * N_EV:o + 3 * N_EV],
                              w[o + 3 * N_EV:o + 4 * N_EV], w[o + 4 * N_EV:o + 5 * N_EV])
    o += 5 * N_EV
    g_stage = w[o:o + 5 * N_EV].reshape((5, N_EV))
    o += 5 * N_EV
    g_at, g_first = w[o:o + N_EV], w[o + N_EV:o + 2 * N_EV]
    return integrate(radius, speed, angle, spin0, pair, flags, hist, every, out, c, md, sc, y, aux, aux_s, aux_m,
                     kk, ytmp, ynew, dytmp, g0, g1, gtmp, gmid, xm, g_stage, g_at, g_first, aux_at, aux_first)


@njit(cache=True, _nrt=False)
def integrate(radius, speed, angle, spin0, pair, flags, hist, every, out, c, md, sc, y, aux, aux_s, aux_m, kk, ytmp,
              ynew, dytmp, g0, g1, gtmp, gmid, xm, g_stage, g_at, g_first, aux_at, aux_first):
    """:func:`resolve_adaptive` in preallocated work arrays (c, md, y, aux, aux_s, aux_m zero on entry).
    Compiled without numba's reference counting (_nrt=False; nothing here allocates): its atomic increments
    and decrements of every array argument of every inner call cost more than the right-hand side itself."""
    e_star = pair[L.E_STAR]
    # set-up, squeeze film on approach (eq 21) and time scale (eq 4): kernels.approach, as in the Verlet loop
    mass, inertia, gamma, pull_off, c_adh, vn0, vt0, dv_film, vn1, v_ref, t_c = approach(
        radius, speed, angle, pair, flags)
    for i in range(N_OUT):
        out[i] = 0.0
    if vn1 <= 0.0:
        out[0] = 1.0
        out[1] = L.STUCK_FILM_APPROACH
        return 0
    t_max = pair[L.MAX_CONTACT_TIME] * t_c
    tol = pair[L.TOLERANCE]
    # event location to x_tol of a step: a switch located dx h late moves the state by ~dx h times the jump in
    # its rate (the forces are continuous at every switch but capture), below the step's own error for
    # dx <= tol; 1e-7 at most
    x_tol = min(1e-7, tol)
    stop = flags[L.STOP_AT_CAPTURE] == 1

    c[K.R] = radius
    c[K.MASS] = mass
    c[K.INERTIA] = inertia
    c[K.E_STAR] = e_star
    c[K.GAMMA] = gamma
    c[K.PULL_OFF] = pull_off
    c[K.C_ADH] = c_adh
    c[K.ALPHA] = pair[L.ALPHA] if flags[L.VISCOELASTICITY] == 1 else 0.0
    mu = pair[L.MU] if flags[L.FRICTION] == 1 else 0.0
    c[K.MU] = mu
    c[K.G_STAR] = pair[L.G_STAR]
    p_y = pair[L.P_Y]
    if flags[L.PLASTICITY] == 1 and p_y < np.inf:
        md[K.PLASTIC] = 1
        c[K.P_Y] = p_y
        c[K.A_YIELD] = yield_contact_radius(radius, e_star, gamma, p_y)
        c[K.A_CRIT] = np.cbrt(9.0 * math.pi * gamma * radius * radius / (8.0 * e_star))
        c[K.DELTA_YIELD] = jkr_overlap(c[K.A_YIELD], radius, e_star, gamma)
        c[K.FORCE_YIELD] = jkr_force(c[K.A_YIELD], radius, e_star, gamma)
    c[K.XI_CRIT] = pair[L.XI_RATIO] * radius
    # an exactly normal impact without spin has no slip (V_t = Omega = 0 stay 0): the spring, the slider and the
    # rolling displacement stay 0, so friction and rolling are skipped (the same result, exactly)
    tangential = vt0 != 0.0 or spin0 != 0.0
    if flags[L.ROLLING] == 1 and gamma > 0.0 and tangential:
        md[K.ROLL] = 1
        c[K.A_ZERO] = zero_load_radius(radius, e_star, gamma)
    md[K.FRIC] = 1 if mu > 0.0 and tangential else 0
    c[K.S_END_R] = stable_branch_end(radius, c_adh)
    c[K.R_EFF] = radius
    c[K.S_END] = c[K.S_END_R]
    if gamma > 0.0:
        K.set_escape_branch(c)
    c[K.DELTA_SEP] = separation_overlap(radius, e_star, gamma)

    # error scales: overlap, velocities, spin, spring (per unit a when shrinking), xi, plastic force
    vt_ref = max(vt0, abs(spin0) * radius)
    if vt_ref <= 0.0:
        vt_ref = vn1
    sc[7] = t_c
    sc[0] = v_ref * t_c
    sc[1] = vn1
    sc[2] = vt_ref
    sc[3] = vt_ref / radius
    f_t_scale = mass * vt_ref / t_c
    c[K.F_SCALE] = f_t_scale
    sc[4] = f_t_scale
    sc[5] = c[K.XI_CRIT]
    sc[6] = mass * v_ref / t_c
    for i in range(K.NY):
        sc[i] = 1.0 / (tol * sc[i])

    y[1] = -vn1
    y[2] = vt0
    y[3] = spin0
    a0 = np.cbrt(2.0 * math.pi * gamma * radius * radius / e_star) if gamma > 0.0 else 0.0
    aux[K.S_GUESS] = math.sqrt(a0)
    if md[K.PLASTIC] == 1 and a0 > c[K.A_YIELD]:
        # yield below the snap-in radius (a soft particle): plastic from first touch, from (delta_y, F_y) along
        # K_np, as the Verlet loop's first step does
        md[K.BRANCH] = 1
        y[6] = c[K.FORCE_YIELD] - plastic_stiffness(a0, radius, e_star, p_y, c[K.A_YIELD], c[K.A_CRIT]) * c[
            K.DELTA_YIELD]
    rhs_cold(y, c, md, kk, 0, aux, -1.0)
    c[K.N_SIGN] = math.copysign(1.0, aux[K.N_LOAD])
    if md[K.FRIC] == 1:
        # stick or slip from the start: the trial force at t = 0, or just after it when both it and the
        # limit vanish there (no adhesion: zero contact radius at first touch)
        g_start = aux[K.G_FRIC]
        ft_start = aux[K.FT]
        if g_start == 0.0:
            # without adhesion the trial force and the limit both vanish at first touch; their ratio as t -> 0
            # (a ~ t^1/2): the dashpot's |V_s| / (mu V_n1), or without damping the spring's 4 G*|V_s|/(mu E* V_n1)
            slip0 = vt0 + radius * spin0
            if c[K.ALPHA] > 0.0:
                g_start = abs(slip0) - mu * vn1
            else:
                g_start = 4.0 * c[K.G_STAR] * abs(slip0) - mu * e_star * vn1
            ft_start = -slip0
        if g_start > 0.0:
            md[K.SLIP] = 1
            c[K.SIGMA] = math.copysign(1.0, ft_start)
            rhs_cold(y, c, md, kk, 0, aux, -1.0)
    event_values(y, c, md, aux, gamma, g0)

    t = 0.0
    h = 0.02 * t_c * (tol / 1e-4) ** 0.2
    if gamma == 0.0:
        # without adhesion the contact starts at a = 0, where the damping force ~ t^(1/4) is singular: a first
        # step of ~tol^(4/5) T_c keeps its error ~tol
        h = min(h, t_c * tol**0.8)
    h_max = MAX_STEP * t_c
    max_overlap = 0.0
    max_fn = aux[K.FN]
    moving_out = False
    captured = gamma > 0.0 and g0[EV_CAPTURE] >= 0.0
    separated = False
    rows = 0
    if every > 0 and hist.shape[0] > 0:
        rows = write_row(hist, rows, t, y, aux, radius)
    steps = 0
    retry = False
    stalled = 0
    # final approach to separation in s = sqrt(a) (param 1, s_cur the current s), else time (param 0)
    param = 0
    s_cur = 0.0
    s_end = 0.0
    h_time = h
    no_final = False
    # chattering watchdog: where N changes sign the Coulomb limit and its rate are ~0 and the stick/slip functions
    # are noise; a contact that makes no progress in time over 64 passes steps on with those switches off
    t_watch = 0.0
    chatter = 0
    for n_pass in range(MAX_ITER):
        if (captured and stop) or separated or y[7] >= t_max:
            break
        if n_pass % 64 == 63:
            if md[K.FRIC] == 1 and y[7] - t_watch < 1e-9 * t_c:
                chatter = 4
                if param == 0:
                    h = max(h, 1e-4 * t_c)
            t_watch = y[7]
        if param == 0:
            h = min(h, h_max)
            if y[7] + h > t_max:
                h = t_max - y[7]
        elif s_cur + h <= s_end:
            h = s_end - s_cur  # the step that ends at separation
        # Dormand-Prince stages
        aux_s[K.S_GUESS] = aux[K.S_GUESS]
        bad = False
        for st in range(1, 7):
            for i in range(K.NY):
                acc = 0.0
                for j in range(st):
                    acc += (RK_A[st, j] if st < 6 else RK_B[j]) * kk[j, i]
                ytmp[i] = y[i] + h * acc
            if st < 6:
                if param == 1 and ytmp[1] <= 0.0:
                    bad = True
                K.rhs(ytmp, c, md, kk, st, aux_s, s_cur + RK_C[st] * h if param == 1 else -1.0)
                # the friction, rolling and load event values at the inner stages, for the search of a short
                # excursion above 0 inside the step below (free: the stage evaluation computed them)
                g_stage[st - 1, EV_FRIC] = aux_s[K.G_FRIC]
                g_stage[st - 1, EV_ROLL] = aux_s[K.G_ROLL]
                g_stage[st - 1, EV_LOAD] = -aux_s[K.N_LOAD] * c[K.N_SIGN]
        for i in range(K.NY):
            ynew[i] = ytmp[i]
        if param == 1 and (bad or ynew[1] <= 0.0):
            # v_n reaches 0 before separation: the s parametrisation does not hold; back to time, from here on
            param = 0
            no_final = True
            h = h_time
            rhs_cold(y, c, md, kk, 0, aux, -1.0)
            continue
        K.rhs(ynew, c, md, kk, 6, aux_s, s_cur + h if param == 1 else -1.0)
        if param == 0 and not no_final and md[K.SHRINK] == 1 and y[1] > 0.0 and aux[K.A] > 0.0 and \
                g0[EV_SEP] < 0.0 and -(ynew[0] - c[K.DELTA_P] + c[K.DELTA_SEP]) >= 0.0:
            # separation ahead: the forces are singular in time at the branch end (a - a_end ~ sqrt(t_end - t)),
            # smooth in s = sqrt(a); and the stages beyond it saw no physics. Redo this step as the final
            # approach, in s from here to the branch end (events before it are located there). Tested before
            # the error estimate, which the singularity inflates: time steps that cross the branch end are
            # rejected again and again (7 of the 26 attempts of the paper's NH4 impact).
            param = 1
            h_time = h
            s_cur = math.sqrt(aux[K.A])
            s_end = c[K.S_END] if gamma > 0.0 else 0.0
            h = 0.5 * (s_end - s_cur)  # in two steps: the whole interval in one is rejected (error ~16x)
            rhs_cold(y, c, md, kk, 0, aux, s_cur)
            g0[EV_SEP] = -1.0
            continue
        err = 0.0
        for i in range(K.NY):
            e = 0.0
            for st in range(7):
                e += RK_E[st] * kk[st, i]
            e = abs(h * e) * sc[i]
            if e > err:
                err = e
        if not (err <= 1.0):
            h *= max(0.2, 0.9 * math.exp(-0.2 * math.log(err))) if err == err else 0.2
            retry = False
            continue
        # growth at most 5x a step (10x from the first step, whose size is a guess)
        grow = 5.0 if steps > 0 else 10.0
        # err^(-1/5) as exp(-log(err) / 5): two libm calls cheaper than one pow
        factor = min(grow, max(0.2, 0.9 * math.exp(-0.2 * math.log(err)))) if err > 0.0 else grow
        event_values(ynew, c, md, aux_s, gamma, g1)
        if param == 1:
            g1[EV_SEP] = -1.0  # the end of the s interval is the separation
        sep_ahead = param == 0 and g0[EV_SEP] < 0.0 and g1[EV_SEP] >= 0.0
        first = -1
        x_first = 2.0
        x_sep = 2.0
        aux_first[K.A] = -1.0
        s_step = s_cur if param == 1 else -1.0
        mid = md[K.FRIC] == 1 or md[K.ROLL] == 1
        if mid:
            # the friction, rolling and load event functions can rise above 0 and fall back within one step (a
            # brief slip, the spring's oscillation touching the limit). The inner stages sampled them at x = 0.2,
            # 0.3, 0.8 and 8/9: where a sample is >= 0, or the least-squares parabola through the samples and
            # both ends peaks more than halfway from the highest sample to 0, the dense output is evaluated
            # there to bracket the switch (an evaluation at x = 0.5 in every step cost 12 % of a 30 deg impact)
            for j in (EV_FRIC, EV_ROLL, EV_LOAD):
                gmid[j] = -1.0
                xm[j] = 0.5
                if not (g0[j] < 0.0 and g1[j] < 0.0) or md[K.ROLL if j == EV_ROLL else K.FRIC] == 0:
                    continue  # (the stage samples of a family that is off are stale)
                x_try = -1.0
                for st in range(4):
                    if g_stage[st, j] >= 0.0:
                        x_try = RK_C[st + 1]
                        break
                if x_try < 0.0 and j != EV_LOAD:
                    ca = LSQ[0, 0] * g0[j] + LSQ[0, 5] * g1[j]
                    cb = LSQ[1, 0] * g0[j] + LSQ[1, 5] * g1[j]
                    cq = LSQ[2, 0] * g0[j] + LSQ[2, 5] * g1[j]
                    g_top = max(g0[j], g1[j])
                    for st in range(4):
                        gs = g_stage[st, j]
                        ca += LSQ[0, st + 1] * gs
                        cb += LSQ[1, st + 1] * gs
                        cq += LSQ[2, st + 1] * gs
                        g_top = max(g_top, gs)
                    if cq < 0.0:
                        x_p = -cb / (2.0 * cq)
                        if 0.0 < x_p < 1.0 and ca - cb * cb / (4.0 * cq) >= 0.5 * g_top:
                            x_try = x_p
                if x_try > 0.0:
                    aux_m[K.S_GUESS] = aux_s[K.S_GUESS]
                    g_p = event_at_call(j, y, kk, h, x_try, c, md, aux_m, gamma, ytmp, dytmp, gtmp, s_step)
                    if g_p >= 0.0:
                        gmid[j] = g_p
                        xm[j] = x_try
        for j in range(N_EV):
            if chatter > 0 and (j == EV_FRIC or j == EV_LOAD):
                continue
            x_hi = 1.0
            g_hi = g1[j]
            if mid and (j == EV_FRIC or j == EV_ROLL or j == EV_LOAD) and g0[j] < 0.0 and g1[j] < 0.0 \
                    and gmid[j] >= 0.0:
                x_hi = xm[j]
                g_hi = gmid[j]
            if g0[j] < 0.0 and g_hi >= 0.0:
                aux_m[K.S_GUESS] = aux_s[K.S_GUESS]
                x = locate(j, y, kk, h, g0[j], g_hi, x_hi, c, md, aux_m, gamma, ytmp, dytmp, gtmp, s_step, x_tol,
                           g_at, aux_at)
                if j == EV_SEP:
                    x_sep = x
                if x < x_first:
                    x_first = x
                    first = j
                    keep_located(g_at, aux_at, g_first, aux_first)
        if mid and first >= 0 and chatter == 0:
            # the friction, rolling and load functions can also rise above 0 and fall back inside [0, x_first]:
            # look at x_first. A contact that sticks where N changes sign is always past the limit there (mu|N|
            # = 0 < |F_t|), so the stick->slip switch just before the sign change of N is never stepped over.
            if aux_first[K.A] >= 0.0:
                for j in range(N_EV):
                    gmid[j] = g_first[j]  # evaluated there by the location
            else:
                aux_m[K.S_GUESS] = aux_s[K.S_GUESS]
                event_at_call(EV_FRIC, y, kk, h, x_first, c, md, aux_m, gamma, ytmp, dytmp, gmid, s_step)
            for j in (EV_FRIC, EV_ROLL, EV_LOAD):
                if j != first and g0[j] < 0.0 and gmid[j] >= 0.0:
                    aux_m[K.S_GUESS] = aux_s[K.S_GUESS]
                    x = locate(j, y, kk, h, g0[j], gmid[j], x_first, c, md, aux_m, gamma, ytmp, dytmp, gtmp,
                               s_step, x_tol, g_at, aux_at)
                    if x < x_first:
                        x_first = x
                        first = j
                        keep_located(g_at, aux_at, g_first, aux_first)
        if first >= 0 and param == 0 and x_first * h < 1e-12 * t_c:
            stalled += 1
            if stalled > 20:
                first = -1  # a switch that makes no progress (a tie of two rates): step over it
        else:
            stalled = 0
        if sep_ahead and not retry and x_sep < 1.0 - 1e-6:
            # a separation reached in time (v_n ~ 0 there): no error estimate holds beyond the branch end, so
            # redo the step up to it
            h = x_sep * h * (1.0 + 1e-6)
            retry = True
            continue
        if first == EV_LOAD and md[K.SLIP] == 1 and not retry and x_first < 1.0 - 1e-6:
            # the Coulomb limit mu|N| has a kink where N changes sign: redo the step up to it
            h = x_first * h * (1.0 + 1e-6)
            retry = True
            continue
        retry = False
        if first < 0:
            for i in range(K.NY):
                y[i] = ynew[i]
                kk[0, i] = kk[6, i]
            for i in range(K.NA):
                aux[i] = aux_s[i]
            for j in range(N_EV):
                g0[j] = g1[j]
            steps += 1
            if chatter > 0:
                # stepped over the noise with the switches off: resynchronise the load sign and the mode
                chatter -= 1
                c[K.N_SIGN] = math.copysign(1.0, aux[K.N_LOAD])
                settle_friction(y, c, md, kk, 0, aux, s_cur if param == 1 else -1.0)
                event_values(y, c, md, aux, gamma, g0)
                if param == 1:
                    g0[EV_SEP] = -1.0
            if md[K.FRIC] == 1 and md[K.SLIP] == 0 and aux[K.G_FRIC] > 0.0:
                # beyond the limit without a located crossing (it started on it): slide from here
                settle_friction(y, c, md, kk, 0, aux, s_cur if param == 1 else -1.0)
                event_values(y, c, md, aux, gamma, g0)
                if param == 1:
                    g0[EV_SEP] = -1.0
            if param == 1:
                s_cur += h
                if s_cur <= s_end:
                    separated = True
            if y[0] > max_overlap:
                max_overlap = y[0]
            if aux[K.FN] > max_fn:
                max_fn = aux[K.FN]
            if every > 0 and steps % every == 0:
                rows = write_row(hist, rows, y[7], y, aux, radius)
            h *= factor
            if param == 1 and s_cur + 1.25 * h <= s_end:
                h = s_end - s_cur  # the next step ends at separation (stretched, rather than leave a sliver)
            continue

        # an event inside the step: move to it, switch the mode, restart from there
        dense(y, kk, h, x_first, ytmp)
        steps += 1
        for i in range(K.NY):
            y[i] = ytmp[i]
        if param == 1:
            s_cur += x_first * h
        if aux_first[K.A] >= 0.0:
            for i in range(K.NA):
                aux[i] = aux_first[i]  # the location evaluated the old mode there
        else:
            rhs_cold(y, c, md, dytmp, 0, aux, s_cur if param == 1 else -1.0)
        if y[0] > max_overlap:
            max_overlap = y[0]
        if aux[K.FN] > max_fn:
            max_fn = aux[K.FN]
        a = aux[K.A]
        was_slip = md[K.SLIP]
        if first == EV_YIELD:
            md[K.BRANCH] = 1
            y[6] = aux[K.FN]
            c[K.R_EFF] = radius
        elif first == EV_TURN_OUT:
            moving_out = True
            if md[K.BRANCH] == 1:
                c[K.DELTA_STAR] = y[0]
                c[K.FN_STAR] = y[6]
                r_eff = flattened_radius(radius, 4.0 * e_star * a**3 / (3.0 * radius), y[6], pull_off)
                c[K.R_EFF] = r_eff
                c[K.DELTA_P] = y[0] - jkr_overlap(a, r_eff, e_star, gamma)
                c[K.DELTA_SEP] = separation_overlap(r_eff, e_star, gamma)
                c[K.S_END] = stable_branch_end(r_eff, c_adh)
                if gamma > 0.0:
                    K.set_escape_branch(c)
                md[K.BRANCH] = 2
            md[K.SHRINK] = 1
            if md[K.FRIC] == 1 and md[K.SLIP] == 0:
                y[4] = y[4] / a if a > 0.0 else 0.0
            sc[4] = 1.0 / (tol * f_t_scale / max(a, 1e-300))
        elif first == EV_TURN_IN:
            if moving_out:
                captured = True
            md[K.SHRINK] = 0
            if md[K.FRIC] == 1 and md[K.SLIP] == 0:
                y[4] = y[4] * a
            sc[4] = 1.0 / (tol * f_t_scale)
            if param == 1:
                param = 0
                no_final = True
                h = h_time
        elif first == EV_SEP:
            separated = True
        elif first == EV_RELOAD:
            md[K.BRANCH] = 1
            y[6] = aux[K.FN]
            c[K.R_EFF] = radius
            c[K.S_END] = c[K.S_END_R]
        elif first == EV_FRIC:
            if md[K.SLIP] == 1:
                md[K.SLIP] = 0
                eta = c[K.ALPHA] * math.sqrt(mass * 4.0 / 3.0 * e_star * a)
                spring = aux[K.FT] + eta * (y[2] + radius * y[3])
                y[4] = (spring / a if a > 0.0 else 0.0) if md[K.SHRINK] == 1 else spring
            # stick -> slip: settle_friction below picks the direction
        elif first == EV_ROLL:
            if md[K.CLAMP] == 0:
                md[K.CLAMP] = 1
                y[5] = math.copysign(c[K.XI_CRIT], y[5])
            else:
                md[K.CLAMP] = 0
        elif first == EV_LOAD:
            c[K.N_SIGN] = -c[K.N_SIGN]
        else:
            captured = True
        s_ind = s_cur if param == 1 else -1.0
        rhs_cold(y, c, md, kk, 0, aux, s_ind)
        if first == EV_FRIC and was_slip == 0 and aux[K.G_FRIC] <= 0.0:
            aux[K.G_FRIC] = 1e-300  # located past the switch: slide (the root's side is within rounding)
        if md[K.FRIC] == 1:
            settle_friction(y, c, md, kk, 0, aux, s_ind)
        event_values(y, c, md, aux, gamma, g0)
        if param == 1:
            g0[EV_SEP] = -1.0
        if first == EV_CAPTURE:
            g0[EV_CAPTURE] = 1.0  # decided once
        if every > 0:
            rows = write_row(hist, rows, y[7], y, aux, radius)
        h *= factor
        if param == 1 and s_cur + 1.25 * h <= s_end:
            h = s_end - s_cur  # as after a step without event: no sliver before separation

    t = y[7]
    out[5] = t
    out[6] = max_overlap
    out[7] = max_fn
    out[8] = steps
    out[11] = t / steps if steps > 0 else 0.0
    vn, vt, om = y[1], y[2], y[3]
    if gamma == 0.0:
        # Without adhesion the contact forces are elastic or dissipative and the normal motion does not
        # depend on the tangential one: |v_n| at separation <= V_n1, and the tangential + spin energy cannot
        # grow. The exact solution satisfies both; project the numerical one onto them (integration error ~tol).
        vn, vt, om = project_no_gain(vn, vt, om, vn1, vt0, spin0, mass, inertia)
    out[4] = om
    if separated and not captured:
        vn3 = vn - dv_film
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
    if out[0] == 1.0 and stop:
        out[4] = 0.0
    return rows
