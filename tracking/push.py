"""The compiled batch push.

Every particle of the batch (numba prange) is advanced step by step until it touches a wall (status
CONTACT: the Python wall model decides), escapes, is lost, or runs out of time or steps.  A step:
interpolate u (barycentric in the tet), evaluate the forces, choose dt (Courant number per cell, flow time
scale, relaxation time, adaptive error), integrate exactly for the assumed u(t), then move the centre
along the straight displacement through the tets, reflecting on symmetry faces, and test the sphere
against nearby wall triangles.

F is the flow's packed per-tet record (tracking/locate.py tet_records), one 128-byte row (two cache lines,
aligned) per tet: the barycentric frame in columns 0..11, and the neighbours and vertex ids as int32 in the rest,
which the push gets as the views ``nbr`` and ``tets`` (locate.record_neighbours, record_vertices), so that a step
reads one row per tet, and the velocities at the vertices from the point table U.  While a step computes its
forces, the row of the neighbour the particle is heading for is prefetched (a hint to the memory system:
nothing is computed from it).
"""

from __future__ import annotations

import math

import numpy as np

from bouncestick.jit import intrinsic, njit, prange

from .brownian import ou_coefficients, step_key, step_limit, thermal_variance
from .contact import sweep
from .dispersion.crw import local_statistics
from .dispersion.drw import interaction_time, new_eddy
from .dispersion.streams import normal, stream_key
from .forces import (
    cunningham,
    drag_tau_st,
    heating_tau,
    magnus_coeff,
    rotation_tau,
    saffman_mei_cl,
    stokes_tau,
    thermophoresis_coeff,
)
from .integrate import etd, phi
from .locate import MAX_WALK, inset, locate_beside, locate_point, move_into, nearest_beside, prefetch_row, walk


@intrinsic
def _cycles(typingctx):
    """The CPU cycle counter (llvm.readcyclecounter), for the optional in-kernel time breakdown."""
    # numba's modules here, not at import: a process that runs the ahead-of-time kernels never imports numba
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    sig = types.int64()

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.IntType(64), [])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.readcyclecounter")
        return builder.call(fn, [])

    return sig, codegen


# particle status
ACTIVE, CONTACT, ESCAPED, STUCK, LOST, TIMEUP, STEPLIMIT = 0, 1, 2, 3, 4, 5, 6
# lost reasons
LOST_NONE, LOST_WALK, LOST_INJECT, LOST_NONFINITE, LOST_PERIODIC = 0, 1, 2, 3, 4
LOST_REASONS = {
    LOST_WALK: "the walk through the mesh failed and the end point could not be located (left the mesh "
               "through a face that is not a boundary)",
    LOST_INJECT: "injection point is not inside the mesh",
    LOST_NONFINITE: "non-finite velocity or step (NaN/inf)",
    LOST_PERIODIC: "the periodic image of the point where it left through a periodic patch is not inside the mesh",
}
#: A contact found on a step's straight displacement whose velocity there leaves the wall is not an impact: the
#: curved path left the wall first (a grain of tau << dt just rebounded, carried back by the gas: angledDuct's
#: 1 um dust sent 5 069 such "impacts" of 7 419 to the wall model, 212 in a row for one grain).  The particle goes
#: to that point and goes on with steps of half the last, doubled again after each clear step; after this many
#: in a row the contact goes to the wall model as before.
MAX_RECEDING = 64
# boundary types
PERIODIC_REACH = 0.25  # how far (barycentric, of the tet's height) off the partner's tets an image may land
PERIODIC_INSET = 4e-12  # a periodic image's barycentric step toward its tet's centroid: ~1e-12, 1e-13 m in 0.1 m
# PERIODIC + j: a face of a periodic patch whose crossing maps by row j of the table ptab (tracking/periodic.py)
WALL, INLET, OUTLET, SYMMETRY, PERIODIC = 0, 1, 2, 3, 4
PATCH_TYPES = {"wall": WALL, "inlet": INLET, "outlet": OUTLET, "symmetry": SYMMETRY, "periodic": PERIODIC}
# integer parameters
(IP_DRAG, IP_SLIP, IP_GRAV, IP_SAFF, IP_MAGNUS, IP_ROT, IP_SCHEME, IP_MAXSTEPS, IP_MAXBOUNCE, IP_INTERP,
 IP_RHOCOL, IP_MUCOL, IP_HASWALL, IP_DISP, IP_DLIFE, IP_SEED, IP_THERM, IP_THPH, IP_BROWN, IP_MFPCOL,
 IP_NEARWALL, IP_FRAME, IP_ZONES, N_IP) = range(24)
# float parameters
(FP_COURANT, FP_TAULIM, FP_MAXDT, FP_TEND, FP_TOL, FP_MFP, FP_RHO, FP_MU, FP_GX, FP_GY, FP_GZ, FP_DTSCALE,
 FP_KG, FP_CPG, FP_KP, FP_OMX, FP_OMY, FP_OMZ, FP_OX, FP_OY, FP_OZ, N_FP) = range(22)
FRAME_TURN = 0.05  # a rotating frame: at most this angle [rad] of its turn per step (tracking/frame.py)


@njit(cache=True, error_model="numpy")
def _advance(idx, lo, hi, pos, vel, spin, tet, time, nstep, status, ncont, dtnext, diam, rhop,
             ev_tri, ev_n, ev_pos, lost_why,
             F, tets, nbr, tetL, tet_cell, U, props, near_wall, wall_nrm,
             btype, TRI, TN, tlo, thi, wg_origin, wg_inv_h, wg_dims, wg_start, wg_items,
             lg_origin, lg_inv_h, lg_dims, lg_start, lg_items, ip, fp, prof, pid, dstate, dcount, turb,
             temp, cpp, ttab, ptab, pmask, tzone, ztab):
    # the particles' small vectors: views of two allocations per chunk (one each per particle was ~7 % of the push
    # in malloc/free)
    wk = np.empty(84)
    GR = np.empty((2, 3, 3))
    lam = wk[0:4]
    dl = wk[4:8]
    u = wk[8:11]
    wf = wk[11:14]
    a = wk[14:17]
    b = wk[17:20]
    zero3 = wk[20:23]
    D1 = wk[23:26]
    v1 = wk[26:29]
    D = wk[29:32]
    vend = wk[32:35]
    vc = wk[35:38]
    Dt = wk[38:41]
    nrm = wk[41:44]
    tmpn = wk[44:47]
    slide_n = wk[47:50]
    xs = wk[50:53]
    Dl = wk[53:56]
    tmp3 = wk[56:59]
    om = wk[59:62]
    x = wk[62:65]
    v = wk[65:68]
    cw = wk[68:84]  # the CRW's local frame and statistics (disp == 2)
    G = GR[0]
    R = GR[1]
    for qq in range(lo, hi):  # one call per chunk: the 48 array arguments are reference-counted per call
        p = idx[qq]
        for q in range(3):
            wf[q] = 0.0
            b[q] = 0.0
            zero3[q] = 0.0
            slide_n[q] = 0.0
            om[q] = 0.0
            x[q] = pos[p, q]
            v[q] = vel[p, q]
            for m in range(3):
                G[q, m] = 0.0
        has_spin = spin.shape[0] > 0
        if has_spin:
            for q in range(3):
                om[q] = spin[p, q]
        drag, scheme, interp = ip[IP_DRAG], ip[IP_SCHEME], ip[IP_INTERP]
        # switches and parameters read once (in the loop every read is a load: the kernel's stores may alias them)
        saff, magnus, rot = ip[IP_SAFF] > 0, ip[IP_MAGNUS] > 0, ip[IP_ROT] > 0
        grav, haswall = ip[IP_GRAV] > 0, ip[IP_HASWALL] > 0
        frame = ip[IP_FRAME] > 0  # the flow is given in a frame turning at Omega about the line through o
        W0, W1, W2, o0_, o1_, o2_ = fp[FP_OMX], fp[FP_OMY], fp[FP_OMZ], fp[FP_OX], fp[FP_OY], fp[FP_OZ]
        wturn = math.sqrt(W0 * W0 + W1 * W1 + W2 * W2)
        zones = ip[IP_ZONES] > 0  # MRF zones: the particle's velocity is relative to the frame of its tet's zone
        cz = 0
        if zones:
            cz = tzone[tet[p]]
            frame = cz > 0
            W0, W1, W2, o0_, o1_, o2_, wturn = _zone_frame(ztab, cz)
        nearwall = ip[IP_NEARWALL] > 0 and interp == 0  # the wall-normal velocity ~ d^2 in the wall tets
        maxsteps, maxbounce = ip[IP_MAXSTEPS], ip[IP_MAXBOUNCE]
        rhocol, mucol = ip[IP_RHOCOL], ip[IP_MUCOL]
        mfpcol = ip[IP_MFPCOL]  # >= 0: the mean free path is the props column mfpcol (tracking.gas.KineticMeanFreePath)
        slip_on = ip[IP_SLIP] > 0
        need_grad = (scheme > 0 or saff or magnus or rot) and interp == 0
        courant, taulim, maxdt, tend, tol = fp[FP_COURANT], fp[FP_TAULIM], fp[FP_MAXDT], fp[FP_TEND], fp[FP_TOL]
        rho0, mu0, gx, gy, gz = fp[FP_RHO], fp[FP_MU], fp[FP_GX], fp[FP_GY], fp[FP_GZ]
        dtscale, mfp, kg, cpg, kp = fp[FP_DTSCALE], fp[FP_MFP], fp[FP_KG], fp[FP_CPG], fp[FP_KP]
        d = diam[p]
        r = 0.5 * d
        rp = rhop[p]
        cc = cunningham(d, mfp) if slip_on else 1.0
        # what does not change along the path when the gas properties are constant: the Stokes time and the
        # buoyant gravity (the same expressions as in the step, evaluated once; bit for bit the same values)
        tau_st = stokes_tau(rp, d, cc, mu0)
        ag0 = ag1 = ag2 = 0.0
        if grav:
            bf = 1.0 - rho0 / rp
            ag0, ag1, ag2 = gx * bf, gy * bf, gz * bf
        ns, nc, dtn = nstep[p], ncont[p], dtnext[p]  # counters in registers, written back at the end
        t = time[p]
        k = tet[p]
        st = ACTIVE
        taur = np.inf
        tri = -1
        dtcap = np.inf  # after a receding contact: the step's cap (MAX_RECEDING)
        nrec = 0
        profile = prof.shape[0] > 0
        c0 = c1 = c2 = 0
        # turbulent dispersion (IP_DISP 0 off, 1 DRW, 2 CRW): per-particle state u' (DRW) or eta (CRW), time left
        # in the eddy (DRW), counter of the particle's random stream (tracking/dispersion)
        disp = ip[IP_DISP]
        du0 = du1 = du2 = tleft = tl_crw = 0.0
        ecount = 0
        new_e = False
        tau_e = 0.0
        tk = 0.0
        rkey = np.uint64(0)
        # particle temperature (IP_THERM 1): lumped heating towards the gas temperature of the table ttab
        therm = ip[IP_THERM] > 0
        Tp = temp[p] if therm else 0.0
        Tg = 0.0
        tauT = np.inf
        thph = ip[IP_THPH] > 0  # thermophoresis (needs therm and point data: the gradient of T in the tet)
        # Brownian motion (IP_BROWN 1, needs therm for T): k_B T/m, the step's random velocity increment
        brown = ip[IP_BROWN] > 0
        s2b = bv0 = bv1 = bv2 = 0.0
        if disp > 0:
            du0, du1, du2, tleft = dstate[p, 0], dstate[p, 1], dstate[p, 2], dstate[p, 3]
            ecount = dcount[p]
            rkey = stream_key(ip[IP_SEED], pid[p])
        elif brown:
            rkey = stream_key(ip[IP_SEED], pid[p])
        while True:
            if t >= tend:
                st = TIMEUP
                break
            if ns >= maxsteps:
                st = STEPLIMIT
                break
            # ---------------- interpolation
            if profile:
                c0 = _cycles()
            rho = rho0
            mu = mu0
            wall_w = 1.0  # near_wall_velocity quadratic: the weight of the tet's vertices off the wall (~ d / d_i)
            gw0 = gw1 = gw2 = 0.0  # and its gradient
            if interp == 0:
                # barycentric coordinates written out (helpers taking arrays cost reference counting here)
                d0_, d1_, d2_ = x[0] - F[k, 0], x[1] - F[k, 1], x[2] - F[k, 2]
                l1 = F[k, 3] * d0_ + F[k, 4] * d1_ + F[k, 5] * d2_
                l2 = F[k, 6] * d0_ + F[k, 7] * d1_ + F[k, 8] * d2_
                l3 = F[k, 9] * d0_ + F[k, 10] * d1_ + F[k, 11] * d2_
                l0 = 1.0 - l1 - l2 - l3
                lam[0] = l0
                lam[1] = l1
                lam[2] = l2
                lam[3] = l3
                # the face the particle's velocity leaves the tet through first (least lambda_i / -dlambda_i,
                # compared without dividing): fetch that neighbour's row while the step is computed
                e1 = F[k, 3] * v[0] + F[k, 4] * v[1] + F[k, 5] * v[2]
                e2 = F[k, 6] * v[0] + F[k, 7] * v[1] + F[k, 8] * v[2]
                e3 = F[k, 9] * v[0] + F[k, 10] * v[1] + F[k, 11] * v[2]
                e0 = -e1 - e2 - e3
                fx, bl, be = -1, 0.0, 0.0
                if e0 < 0.0:
                    fx, bl, be = 0, l0, e0
                if e1 < 0.0 and (fx < 0 or l1 * be > bl * e1):
                    fx, bl, be = 1, l1, e1
                if e2 < 0.0 and (fx < 0 or l2 * be > bl * e2):
                    fx, bl, be = 2, l2, e2
                if e3 < 0.0 and (fx < 0 or l3 * be > bl * e3):
                    fx, bl, be = 3, l3, e3
                if fx >= 0:
                    nb = np.int64(nbr[k, fx])
                    if nb >= 0:
                        prefetch_row(F, nb, 0)
                        prefetch_row(F, nb, 8)
                i0, i1, i2, i3 = tets[k, 0], tets[k, 1], tets[k, 2], tets[k, 3]
                for q in range(3):
                    u[q] = lam[0] * U[i0, q] + lam[1] * U[i1, q] + lam[2] * U[i2, q] + lam[3] * U[i3, q]
                if nearwall and near_wall[k]:
                    wall_w, gw0, gw1, gw2 = _wall_normal_quadratic(u, lam, k, tets, F, wall_nrm, U)
                if rhocol >= 0:
                    c = rhocol
                    rho = (lam[0] * props[tets[k, 0], c] + lam[1] * props[tets[k, 1], c]
                           + lam[2] * props[tets[k, 2], c] + lam[3] * props[tets[k, 3], c])
                if mucol >= 0:
                    c = mucol
                    mu = (lam[0] * props[tets[k, 0], c] + lam[1] * props[tets[k, 1], c]
                          + lam[2] * props[tets[k, 2], c] + lam[3] * props[tets[k, 3], c])
                if mfpcol >= 0:
                    c = mfpcol
                    mfp = (lam[0] * props[tets[k, 0], c] + lam[1] * props[tets[k, 1], c]
                           + lam[2] * props[tets[k, 2], c] + lam[3] * props[tets[k, 3], c])
                if need_grad:
                    for q in range(3):
                        for m in range(3):
                            g = 0.0
                            for i in range(3):
                                g += (U[tets[k, i + 1], q] - U[i0, q]) * F[k, 3 + 3 * i + m]
                            G[q, m] = g
                    wf[0] = G[2, 1] - G[1, 2]
                    wf[1] = G[0, 2] - G[2, 0]
                    wf[2] = G[1, 0] - G[0, 1]
            else:
                c = tet_cell[k]
                for q in range(3):
                    u[q] = U[c, q]
                if rhocol >= 0:
                    rho = props[c, rhocol]
                if mucol >= 0:
                    mu = props[c, mucol]
                if mfpcol >= 0:
                    mfp = props[c, mfpcol]
            if disp > 0:  # the fluid velocity seen is U + u'
                if disp == 1:
                    if tleft <= 0.0:  # a new eddy (Gosman & Ioannides 1983): u' ~ N(0, 2k/3), lifetime tau_e
                        tk = _turb_at(turb, tets, tet_cell, k, lam, interp, 0)
                        te = _turb_at(turb, tets, tet_cell, k, lam, interp, 1)
                        du0, du1, du2, tau_e = new_eddy(tk, te, dtscale, ip[IP_DLIFE], rkey, ecount)
                        ecount += 1
                        new_e = True
                    u[0] += du0
                    u[1] += du1
                    u[2] += du2
                else:
                    _crw_seen(turb, tets, tet_cell, k, lam, interp, F, u, mu / rho, dtscale, cw)
                    if ecount == 0:  # first step: eta from its stationary distribution N(0, 1)
                        du0, du1, du2 = normal(rkey, 0, 0), normal(rkey, 0, 1), normal(rkey, 0, 2)
                        ecount = 1
                    tl_crw = cw[15]
                    # u' = sum_i sigma_i eta_i e_i (eta in the local frame e_s, e_n, e_z)
                    e0, e1, e2 = cw[9] * du0, cw[10] * du1, cw[11] * du2
                    for q in range(3):
                        u[q] += e0 * cw[q] + e1 * cw[3 + q] + e2 * cw[6 + q]
            if zones and frame:  # an MRF zone: the gas's velocity is absolute, the particle's relative to the zone
                q0, q1, q2 = x[0] - o0_, x[1] - o1_, x[2] - o2_
                u[0] -= W1 * q2 - W2 * q1
                u[1] -= W2 * q0 - W0 * q2
                u[2] -= W0 * q1 - W1 * q0
                if need_grad:  # grad(Omega x r) is the cross-product matrix of Omega; the vorticity loses 2 Omega
                    G[0, 1] += W2
                    G[0, 2] -= W1
                    G[1, 0] -= W2
                    G[1, 2] += W0
                    G[2, 0] += W1
                    G[2, 1] -= W0
                    wf[0] -= 2.0 * W0
                    wf[1] -= 2.0 * W1
                    wf[2] -= 2.0 * W2
            # ---------------- forces
            if profile:
                c1 = _cycles()
            s0, s1, s2 = u[0] - v[0], u[1] - v[1], u[2] - v[2]
            slip = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
            if mfpcol >= 0 and slip_on:  # the slip correction at the local mean free path
                cc = cunningham(d, mfp)
            tau = drag_tau_st(drag, tau_st if mucol < 0 and mfpcol < 0 else stokes_tau(rp, d, cc, mu), d, rho, mu,
                              slip)
            if new_e:  # the interaction ends at the eddy's death or when the particle has crossed it
                tleft = interaction_time(tau_e, tk, tau, slip)
                new_e = False
            if therm:  # frozen T_g and h over the step (point or cell values, as k in the dispersion table)
                Tg = _turb_at(ttab, tets, tet_cell, k, lam, interp, 0)
                tauT = heating_tau(d, rp, cpp[p], rho, mu, slip, kg, cpg)
                if brown:
                    s2b = thermal_variance(d, rp, Tg)
            a[0] = 0.0
            a[1] = 0.0
            a[2] = 0.0
            if grav:  # gravity with buoyancy
                if rhocol >= 0:
                    bf = 1.0 - rho / rp
                    a[0] = gx * bf
                    a[1] = gy * bf
                    a[2] = gz * bf
                else:
                    a[0] = ag0
                    a[1] = ag1
                    a[2] = ag2
            if frame:  # Coriolis -2 Omega x v and centrifugal -Omega x (Omega x r), constant over the step like
                # gravity (the velocities are relative to the frame: the gas's as given, the particle's here)
                q0, q1, q2 = x[0] - o0_, x[1] - o1_, x[2] - o2_
                c0_ = W1 * q2 - W2 * q1
                c1_ = W2 * q0 - W0 * q2
                c2_ = W0 * q1 - W1 * q0
                a[0] -= 2.0 * (W1 * v[2] - W2 * v[1]) + (W1 * c2_ - W2 * c1_)
                a[1] -= 2.0 * (W2 * v[0] - W0 * v[2]) + (W2 * c0_ - W0 * c2_)
                a[2] -= 2.0 * (W0 * v[1] - W1 * v[0]) + (W0 * c1_ - W1 * c0_)
            if thph:  # Talbot et al. (1980): a = -c grad T, constant over the step like gravity
                cth = thermophoresis_coeff(d, rp, rho, mu, mfp, kg, kp, Tg)
                g0, g1, g2 = _tet_grad(ttab, tets, F, k, 0)
                a[0] -= cth * g0
                a[1] -= cth * g1
                a[2] -= cth * g2
            if saff:
                wn = math.sqrt(wf[0] ** 2 + wf[1] ** 2 + wf[2] ** 2)
                cl = saffman_mei_cl(d, rho, mu, slip, wn) * rho / rp
                a[0] += cl * (s1 * wf[2] - s2 * wf[1])
                a[1] += cl * (s2 * wf[0] - s0 * wf[2])
                a[2] += cl * (s0 * wf[1] - s1 * wf[0])
            if has_spin:
                o0, o1, o2 = om[0] - 0.5 * wf[0], om[1] - 0.5 * wf[1], om[2] - 0.5 * wf[2]
                wrel = math.sqrt(o0 * o0 + o1 * o1 + o2 * o2)
                if magnus:
                    km = magnus_coeff(d, rho, mu, slip, wrel) / rp
                    a[0] += km * (s1 * o2 - s2 * o1)
                    a[1] += km * (s2 * o0 - s0 * o2)
                    a[2] += km * (s0 * o1 - s1 * o0)
                taur = rotation_tau(d, rp, rho, mu, wrel) if rot else np.inf
            # ---------------- time step
            L = tetL[k]
            spd2 = max(v[0] ** 2 + v[1] ** 2 + v[2] ** 2, u[0] ** 2 + u[1] ** 2 + u[2] ** 2)
            dt = tend - t
            if spd2 > 0.0 and dt * dt * spd2 > (courant * L) ** 2:
                dt = courant * L / math.sqrt(spd2)
            amag2 = a[0] ** 2 + a[1] ** 2 + a[2] ** 2
            if amag2 > 0.0 and dt ** 4 * amag2 > (2.0 * courant * L) ** 2:
                dt = math.sqrt(2.0 * courant * L / math.sqrt(amag2))
            if need_grad:  # flow time scale: at most `courant` of 1/|grad u| per step (stagnation points)
                gn = 0.0
                for q in range(3):
                    for m in range(3):
                        gn += G[q, m] * G[q, m]
                if dt * dt * gn > courant * courant:
                    dt = courant / math.sqrt(gn)
            if wall_w < 1.0:  # quadratic near-wall velocity: cover at most `courant` of the way to the wall per step,
                # and at least `courant` of the particle's radius (w ~ d |grad w|: no endless approach to a corner)
                rate = max(-(gw0 * v[0] + gw1 * v[1] + gw2 * v[2]), -(gw0 * u[0] + gw1 * u[1] + gw2 * u[2]))
                room = max(wall_w, r * math.sqrt(gw0 * gw0 + gw1 * gw1 + gw2 * gw2))
                if rate > 0.0 and dt * rate > courant * room:
                    dt = courant * room / rate
            if tau < np.inf:
                dt = min(dt, taulim * tau)
            if frame:
                dt = min(dt, FRAME_TURN / wturn)
            dt = min(dt, maxdt)
            if dtcap < dt:
                dt = dtcap
            if brown:  # the rms random displacement of the step within courant of the cell (tracking/brownian.py)
                dt = min(dt, step_limit(s2b, tau, courant * L))
            if disp > 0:  # end the step at the eddy's end (DRW); resolve the Lagrangian time (CRW)
                if disp == 1:
                    if tleft > 0.0:
                        dt = min(dt, tleft)
                elif tl_crw > 0.0:
                    dt = min(dt, courant * tl_crw)
            if scheme == 2 and dtn > 0.0:
                dt = min(dt, dtn)
            if dt == np.inf:  # at rest, no force, no end time: nothing will ever change
                st = STEPLIMIT
                break
            # ---------------- integration
            for _ in range(60):
                e = phi(dt, tau)
                # scheme 0: u frozen (b = 0); schemes 1, 2: u(t) = u0 + b t with b = grad(u) . D1 / dt
                if tau == np.inf:
                    for q in range(3):
                        vq = v[q] + a[q] * dt
                        Dq = v[q] * dt + 0.5 * a[q] * dt * dt
                        D1[q] = Dq
                        v1[q] = vq
                        D[q] = Dq
                        vend[q] = vq
                else:
                    for q in range(3):
                        w = u[q] + a[q] * tau
                        c = v[q] - w
                        v1[q] = w + c * (1.0 - e)
                        D1[q] = w * dt + c * tau * e
                    if scheme == 0:
                        for q in range(3):
                            D[q] = D1[q]
                            vend[q] = v1[q]
                    else:
                        for q in range(3):
                            b[q] = (G[q, 0] * D1[0] + G[q, 1] * D1[1] + G[q, 2] * D1[2]) / dt
                        for q in range(3):
                            w = u[q] + a[q] * tau - b[q] * tau
                            c = v[q] - w
                            vend[q] = w + b[q] * dt + c * (1.0 - e)
                            D[q] = w * dt + 0.5 * b[q] * dt * dt + c * tau * e
                if scheme == 2:
                    err = math.sqrt((D[0] - D1[0]) ** 2 + (D[1] - D1[1]) ** 2 + (D[2] - D1[2]) ** 2)
                    # relative to the step's own displacement (a cell-size scale fails near stagnation points)
                    tl = tol * max(math.sqrt(D1[0] ** 2 + D1[1] ** 2 + D1[2] ** 2), 1e-9 * L)
                    if err > tl:
                        dt *= max(0.1, 0.9 * math.sqrt(tl / err))
                        continue
                    dtn = dt * (5.0 if err <= 0.0 else min(5.0, 0.9 * math.sqrt(tl / err)))
                break
            if frame:  # the frame's accelerations to second order (Heun): half their change over the step, taken
                # as one more constant acceleration da, whose response is da tau e in v and da tau (dt - tau e) in x
                da0, da1, da2 = _frame_change(W0, W1, W2, x[0] - o0_, x[1] - o1_, x[2] - o2_, v[0], v[1], v[2],
                                              D[0], D[1], D[2], vend[0], vend[1], vend[2])
                if tau == np.inf:
                    cv, cx = dt, 0.5 * dt * dt
                else:
                    e = phi(dt, tau)
                    cv, cx = tau * e, tau * (dt - tau * e)
                vend[0] += cv * da0
                vend[1] += cv * da1
                vend[2] += cv * da2
                D[0] += cx * da0
                D[1] += cx * da1
                D[2] += cx * da2
            if brown:  # Li & Ahmadi (1992) noise: the exact Ornstein-Uhlenbeck increment over dt (tracking/brownian.py)
                bkey = step_key(rkey, t)
                av, cxv, ax = ou_coefficients(dt, tau, s2b)
                bc = nc  # a step restarted at the same time after a contact draws other numbers
                bv0, bv1, bv2 = av * normal(bkey, bc, 0), av * normal(bkey, bc, 1), av * normal(bkey, bc, 2)
                D[0] += cxv * bv0 + ax * normal(bkey, bc, 3)
                D[1] += cxv * bv1 + ax * normal(bkey, bc, 4)
                D[2] += cxv * bv2 + ax * normal(bkey, bc, 5)
                vend[0] += bv0
                vend[1] += bv1
                vend[2] += bv2
            if not (math.isfinite(D[0] + D[1] + D[2] + vend[0] + vend[1] + vend[2]) and dt > 0.0):
                st = LOST
                lost_why[p] = LOST_NONFINITE
                break
            # ---------------- move: legs between symmetry reflections / slides
            if profile:
                c2 = _cycles()
            s_tot = 0.0
            refl = has_spin  # R (the product of the reflections) is only built when it is needed
            if refl:
                _identity(R)
            refl_sign = 1.0
            xs[0], xs[1], xs[2] = x[0], x[1], x[2]
            Dl[0], Dl[1], Dl[2] = D[0], D[1], D[2]
            kl = k
            event = 0
            f = 1.0
            ctri = -1
            slid = False
            nslide = 0  # slides in this step; fn: the wall normal of the first
            fn0 = fn1 = fn2 = 0.0
            nleg = 0
            kz = -1  # the tet across a face into another MRF zone (bt == -3)
            have_lam = interp == 0
            while True:
                nleg += 1
                if nleg > 1000:  # trapped in a corner by reflections/slides: end the step where it is
                    x[0], x[1], x[2] = xs[0], xs[1], xs[2]
                    k = kl
                    break
                stay = False
                if have_lam:  # fast path, written out: the end of the displacement is still in this tet
                    e1 = F[kl, 3] * Dl[0] + F[kl, 4] * Dl[1] + F[kl, 5] * Dl[2]
                    e2 = F[kl, 6] * Dl[0] + F[kl, 7] * Dl[1] + F[kl, 8] * Dl[2]
                    e3 = F[kl, 9] * Dl[0] + F[kl, 10] * Dl[1] + F[kl, 11] * Dl[2]
                    stay = (lam[0] - e1 - e2 - e3 >= 0.0 and lam[1] + e1 >= 0.0 and lam[2] + e2 >= 0.0
                            and lam[3] + e3 >= 0.0)
                if stay:
                    k2, s, bt, near = kl, 1.0, -1, near_wall[kl]
                else:
                    # locate.walk(F, nbr, near_wall, kl, xs, Dl, 1.0, lam, dl, have_lam) written out, the same
                    # arithmetic: a call reference-counts its seven arrays (atomic operations, and the counters of
                    # F and near_wall are shared by the threads; ~8 % of the push as a call)
                    k2, s, bt, near = kl, 0.0, -2, near_wall[kl]
                    p0, p1, p2 = xs[0], xs[1], xs[2]
                    w0, w1, w2 = Dl[0], Dl[1], Dl[2]
                    if have_lam:
                        a0, a1, a2, a3 = lam[0], lam[1], lam[2], lam[3]
                    for it in range(MAX_WALK):
                        if it > 0 or not have_lam:
                            q0, q1, q2 = p0 - F[k2, 0], p1 - F[k2, 1], p2 - F[k2, 2]
                            a1 = F[k2, 3] * q0 + F[k2, 4] * q1 + F[k2, 5] * q2
                            a2 = F[k2, 6] * q0 + F[k2, 7] * q1 + F[k2, 8] * q2
                            a3 = F[k2, 9] * q0 + F[k2, 10] * q1 + F[k2, 11] * q2
                            a0 = 1.0 - a1 - a2 - a3
                        b1 = F[k2, 3] * w0 + F[k2, 4] * w1 + F[k2, 5] * w2
                        b2 = F[k2, 6] * w0 + F[k2, 7] * w1 + F[k2, 8] * w2
                        b3 = F[k2, 9] * w0 + F[k2, 10] * w1 + F[k2, 11] * w2
                        b0 = -b1 - b2 - b3
                        sexit = np.inf
                        fexit = -1
                        if b0 < 0.0:
                            sexit = -a0 / b0
                            fexit = 0
                        if b1 < 0.0 and -a1 / b1 < sexit:
                            sexit = -a1 / b1
                            fexit = 1
                        if b2 < 0.0 and -a2 / b2 < sexit:
                            sexit = -a2 / b2
                            fexit = 2
                        if b3 < 0.0 and -a3 / b3 < sexit:
                            sexit = -a3 / b3
                            fexit = 3
                        if sexit >= 1.0:
                            lam[0], lam[1], lam[2], lam[3] = a0, a1, a2, a3
                            dl[0], dl[1], dl[2], dl[3] = b0, b1, b2, b3
                            s, bt = 1.0, -1
                            break
                        if sexit > s:
                            s = sexit
                        nb = np.int64(nbr[k2, fexit])
                        if nb < 0:
                            bt = -1 - nb
                            break
                        if zones and tzone[nb] != cz:  # into another MRF zone: the step ends on this face
                            bt = -3
                            kz = nb
                            break
                        k2 = nb
                        near = near or near_wall[k2]
                have_lam = False
                if bt == -2:
                    for q in range(3):
                        tmp3[q] = xs[q] + Dl[q]
                    k3 = locate_point(tmp3, F, lg_origin, lg_inv_h, lg_dims, lg_start, lg_items, 1e-9)
                    if k3 < 0:
                        event = 3
                        lost_why[p] = LOST_WALK
                        break
                    k2, s, bt, near = k3, 1.0, -1, True
                sc = np.inf
                if haswall and near:
                    sc, tri = sweep(xs, Dl, r, s, TRI, TN, tlo, thi, wg_origin, wg_inv_h, wg_dims, wg_start,
                                    wg_items, nrm)
                if sc <= s:
                    kc, _, _, _ = walk(F, nbr, near_wall, kl, xs, Dl, sc, lam, dl)
                    if nc >= maxbounce:
                        # slide: keep only the tangential part of the rest of the displacement
                        rn = 0.0
                        for q in range(3):
                            xs[q] = xs[q] + sc * Dl[q]
                            Dl[q] = (1.0 - sc) * Dl[q]
                            rn += Dl[q] * nrm[q]
                        if rn < 0.0:
                            for q in range(3):
                                Dl[q] -= rn * nrm[q]
                        if nslide == 0:
                            fn0, fn1, fn2 = nrm[0], nrm[1], nrm[2]
                        else:
                            # Along this wall the rest may run back into the step's first wall or its last one: a
                            # groove between walls pressed into by the flow.  Sliding along each wall in turn then
                            # bounced between them up to the 1000-leg limit in every step (OpenFOAM's motorBike
                            # tutorial: two grains in a crevice of the bike, 1.4 million cycles a step, 99 % of
                            # the run).  The second wall: slide along the crease where the two walls meet (it
                            # keeps to both); a third: the grain is wedged, and the rest of the step is spent there.
                            tiny = -1e-9 * math.sqrt(Dl[0] * Dl[0] + Dl[1] * Dl[1] + Dl[2] * Dl[2])
                            into = Dl[0] * fn0 + Dl[1] * fn1 + Dl[2] * fn2 < tiny
                            if nslide > 1:
                                into = into or Dl[0] * slide_n[0] + Dl[1] * slide_n[1] + Dl[2] * slide_n[2] < tiny
                            if into:
                                e0 = fn1 * nrm[2] - fn2 * nrm[1]
                                e1 = fn2 * nrm[0] - fn0 * nrm[2]
                                e2 = fn0 * nrm[1] - fn1 * nrm[0]
                                ee = e0 * e0 + e1 * e1 + e2 * e2
                                de = (Dl[0] * e0 + Dl[1] * e1 + Dl[2] * e2) / ee if nslide == 1 and ee > 1e-12 else 0.0
                                Dl[0], Dl[1], Dl[2] = de * e0, de * e1, de * e2
                        nslide += 1
                        s_tot = s_tot + sc * (1.0 - s_tot)
                        kl = _nudge(F, nbr, near_wall, kc, xs, nrm, r, tetL[kc], lam, dl, tmp3)
                        slide_n[0], slide_n[1], slide_n[2] = nrm[0], nrm[1], nrm[2]
                        slid = True
                        continue
                    f = s_tot + sc * (1.0 - s_tot)
                    for q in range(3):
                        xs[q] = xs[q] + sc * Dl[q]
                    k = kc
                    ctri = tri
                    event = 1
                    break
                if bt == -3:  # the face into another zone's tet: the step ends there, the next one in its frame
                    for q in range(3):
                        xs[q] = xs[q] + s * Dl[q]
                    f = s_tot + s * (1.0 - s_tot)
                    k = kz
                    event = 4
                    break
                if bt >= 0:
                    kind = btype[bt]
                    for q in range(3):
                        xs[q] = xs[q] + s * Dl[q]
                    if kind >= PERIODIC:
                        # the centre left through a periodic patch: the crossing point and the rest of the step go
                        # over to the partner patch by the pair's x' = Q x + t (row j of ptab: Q row by row, then
                        # t; tracking/periodic.py); R takes Q on, for the velocity and spin at the step's end
                        j = kind - PERIODIC
                        for q in range(3):
                            Dl[q] = (1.0 - s) * Dl[q]
                        _map_by_row(ptab, j, xs, Dl, tmp3, tmpn)
                        if not refl:
                            _identity(R)
                            refl = True
                        _turn(ptab, j, R)
                        if disp == 1:  # the eddy's velocity is a vector of the fluid: it turns with the flow
                            du0, du1, du2 = _turned(ptab, j, du0, du1, du2)
                        s_tot = s_tot + s * (1.0 - s_tot)
                        w0 = int(ptab[j, 12])
                        if w0 < 0:
                            k3 = locate_beside(xs, F, tets, pmask, 1 << (j ^ 1), lg_origin, lg_inv_h, lg_dims,
                                               lg_start, lg_items, PERIODIC_REACH)
                        else:
                            # a sliding interface (cyclicPeriodicAMI): the image lies on the partner, or off its
                            # extent and then on its periodic copy one period on or back (the wrap pair's rows w0,
                            # w0 + 1): whichever lies in, or nearest, a tet beside the partner
                            k3, v3, d3 = nearest_beside(xs, F, tets, pmask, 1 << (j ^ 1), lg_origin, lg_inv_h,
                                                        lg_dims, lg_start, lg_items)
                            wbest = -1
                            for w in (w0, w0 + 1):
                                _moved(ptab, w, xs, tmp3)
                                kw, vw, dw = nearest_beside(tmp3, F, tets, pmask, 1 << (j ^ 1), lg_origin,
                                                            lg_inv_h, lg_dims, lg_start, lg_items)
                                if dw < d3:
                                    k3, v3, d3, wbest = kw, vw, dw, w
                            if k3 >= 0 and v3 >= -PERIODIC_REACH:
                                if wbest >= 0:
                                    _map_by_row(ptab, wbest, xs, Dl, tmp3, tmpn)
                                    _turn(ptab, wbest, R)
                                    if disp == 1:
                                        du0, du1, du2 = _turned(ptab, wbest, du0, du1, du2)
                                move_into(xs, F, k3)
                            else:
                                k3 = -1
                        if k3 < 0:
                            event = 3
                            lost_why[p] = LOST_PERIODIC
                            break
                        inset(xs, F, k3, PERIODIC_INSET, lam)  # off the partner's face (locate.inset)
                        if zones and tzone[k3] != cz:  # an interface into another MRF zone: the step ends here
                            f = s_tot
                            k = k3
                            event = 4
                            break
                        kl = k3
                        continue
                    if kind == SYMMETRY:
                        n0, n1, n2 = TN[bt, 0], TN[bt, 1], TN[bt, 2]
                        rn = 0.0
                        for q in range(3):
                            Dl[q] = (1.0 - s) * Dl[q]
                            rn += Dl[q] * TN[bt, q]
                        for q in range(3):
                            Dl[q] -= 2.0 * rn * TN[bt, q]
                        # R <- (I - 2 n n^T) R
                        if not refl:
                            _identity(R)
                            refl = True
                        for m in range(3):
                            cn = n0 * R[0, m] + n1 * R[1, m] + n2 * R[2, m]
                            R[0, m] -= 2.0 * n0 * cn
                            R[1, m] -= 2.0 * n1 * cn
                            R[2, m] -= 2.0 * n2 * cn
                        refl_sign = -refl_sign
                        s_tot = s_tot + s * (1.0 - s_tot)
                        kl = k2
                        continue
                    f = s_tot + s * (1.0 - s_tot)
                    k = k2
                    ctri = bt
                    if kind == WALL:  # centre reached a wall face: contact (tiny particles / round-off)
                        nrm[0], nrm[1], nrm[2] = TN[bt, 0], TN[bt, 1], TN[bt, 2]
                        event = 1
                    else:
                        event = 2
                    break
                # end of the displacement
                for q in range(3):
                    x[q] = xs[q] + Dl[q]
                k = k2
                break
            # ---------------- finish the step or stop at an event
            if profile:
                prof[p, 0] += c1 - c0
                prof[p, 1] += c2 - c1
                prof[p, 2] += _cycles() - c2
            if event == 3:
                st = LOST
                break
            if event == 0:
                if refl:
                    _rotate(R, vend, v)
                else:
                    v[0], v[1], v[2] = vend[0], vend[1], vend[2]
                if slid:
                    vn_ = v[0] * slide_n[0] + v[1] * slide_n[1] + v[2] * slide_n[2]
                    if vn_ < 0.0:
                        for q in range(3):
                            v[q] -= vn_ * slide_n[q]
                    if nslide > 1:  # in a groove: nor into its first wall
                        vn_ = v[0] * fn0 + v[1] * fn1 + v[2] * fn2
                        if vn_ < 0.0:
                            v[0], v[1], v[2] = v[0] - vn_ * fn0, v[1] - vn_ * fn1, v[2] - vn_ * fn2
                if has_spin:
                    _spin_update(om, wf, dt, taur, R, refl_sign, tmp3)
                if therm or disp > 0:
                    Tp, tleft, du0, du1, du2, ecount = _scalar_states(dt, therm, Tp, Tg, tauT, disp, tleft, tl_crw, du0,
                                                                      du1, du2, cw, rkey, ecount)
                t += dt
                ns += 1
                if zones and tzone[k] != cz:  # ended in another zone (a walk re-located from the grid): to its frame
                    _change_frame(ztab, cz, tzone[k], x, v, om)  # (om is scratch when there is no spin)
                    cz = tzone[k]
                    frame = cz > 0
                    W0, W1, W2, o0_, o1_, o2_, wturn = _zone_frame(ztab, cz)
                if not slid:  # a step clear of the wall: the next contact calls the wall model again
                    nc = 0
                if dtcap < np.inf:
                    dtcap *= 2.0
                    nrec = 0
                continue
            # contact or escape at fraction f of the step
            tc = f * dt
            if scheme == 0:
                etd(v, u, zero3, a, tau, dt, tc, Dt, vc)
            else:
                etd(v, u, b, a, tau, dt, tc, Dt, vc)
            if brown:  # the step's random velocity increment (the contact point is on its straight displacement)
                vc[0] += bv0
                vc[1] += bv1
                vc[2] += bv2
            if not refl:
                _identity(R)
            _rotate(R, vc, v)
            if has_spin:
                _spin_update(om, wf, tc, taur, R, refl_sign, tmp3)
            if therm or disp > 0:
                Tp, tleft, du0, du1, du2, ecount = _scalar_states(tc, therm, Tp, Tg, tauT, disp, tleft, tl_crw, du0,
                                                                  du1, du2, cw, rkey, ecount)
            t += tc
            if event == 4:  # on the face into zone tzone[k]: the velocity (and spin) to its frame, then go on
                for q in range(3):
                    x[q] = xs[q]
                _change_frame(ztab, cz, tzone[k], x, v, om)
                cz = tzone[k]
                frame = cz > 0
                W0, W1, W2, o0_, o1_, o2_, wturn = _zone_frame(ztab, cz)
                ns += 1
                continue
            if event == 1 and nrec < MAX_RECEDING and v[0] * nrm[0] + v[1] * nrm[1] + v[2] * nrm[2] >= 0.0:
                nrec += 1  # receding: not an impact (MAX_RECEDING)
                dtcap = 0.5 * dt
                for q in range(3):
                    x[q] = xs[q]
                k = _nudge(F, nbr, near_wall, k, x, nrm, r, tetL[k], lam, dl, tmp3)
                continue
            ev_tri[p] = ctri
            for q in range(3):
                ev_pos[p, q] = xs[q]
                x[q] = xs[q]
            if event == 2:
                st = ESCAPED
                break
            for q in range(3):
                ev_n[p, q] = nrm[q]
            nc += 1
            k = _nudge(F, nbr, near_wall, k, x, nrm, r, tetL[k], lam, dl, tmp3)
            st = CONTACT
            break
        nstep[p] = ns
        ncont[p] = nc
        dtnext[p] = dtn
        for q in range(3):
            pos[p, q] = x[q]
            vel[p, q] = v[q]
        if has_spin:
            for q in range(3):
                spin[p, q] = om[q]
        if therm:
            temp[p] = Tp
        if disp > 0:
            dstate[p, 0], dstate[p, 1], dstate[p, 2], dstate[p, 3] = du0, du1, du2, tleft
            dcount[p] = ecount
        time[p] = t
        tet[p] = k
        status[p] = st


@njit(cache=True, error_model="numpy", inline="always")
def _wall_normal_quadratic(u, lam, k, tets, F, wn, U):
    """near_wall_velocity = "quadratic", in a tet with vertices on a wall: the wall-normal velocity that its vertices
    off the wall bring, linear in their weight w (the sum of their lambda, ~ the distance d from the wall near it),
    scaled by w, so that it falls as d^2 towards the wall instead of d; n is the mean of the wall vertices'
    normals ``wn`` (the area-weighted normals of the wall triangles around each wall point, zero off the walls).
    At a no-slip wall continuity gives d(u_n)/dn = -div_t(u_t) = 0, so u_n = O(d^2); the linear interpolation's
    O(d) normal velocity from a wall cell's centre value carries tracers onto the wall in finite time. The
    tangential velocity stays linear in d, as it is at a no-slip wall. Returns (w, grad w): the push limits the
    step to `courant` of the way to the wall (docs/tracking.md "Near-wall velocity")."""
    n0 = n1 = n2 = 0.0
    w = 0.0
    g0 = g1 = g2 = 0.0
    for j in range(4):
        v = tets[k, j]
        a0, a1, a2 = wn[v, 0], wn[v, 1], wn[v, 2]
        if a0 * a0 + a1 * a1 + a2 * a2 > 0.0:
            n0 += a0
            n1 += a1
            n2 += a2
        else:
            w += lam[j]
            if j == 0:  # grad lambda_0 = -(grad lambda_1 + grad lambda_2 + grad lambda_3)
                g0 -= F[k, 3] + F[k, 6] + F[k, 9]
                g1 -= F[k, 4] + F[k, 7] + F[k, 10]
                g2 -= F[k, 5] + F[k, 8] + F[k, 11]
            else:
                g0 += F[k, 3 * j]
                g1 += F[k, 3 * j + 1]
                g2 += F[k, 3 * j + 2]
    nn = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
    if nn == 0.0 or w >= 1.0:
        return 1.0, 0.0, 0.0, 0.0
    n0, n1, n2 = n0 / nn, n1 / nn, n2 / nn
    c = 0.0
    for j in range(4):
        v = tets[k, j]
        if wn[v, 0] == 0.0 and wn[v, 1] == 0.0 and wn[v, 2] == 0.0:
            c += lam[j] * (U[v, 0] * n0 + U[v, 1] * n1 + U[v, 2] * n2)
    cf = (1.0 - max(w, 0.0)) * c
    u[0] -= cf * n0
    u[1] -= cf * n1
    u[2] -= cf * n2
    return w, g0, g1, g2


@njit(cache=True, error_model="numpy")
def _change_frame(ztab, a, b, x, v, spin):
    """A velocity (and spin) relative to zone a's frame made relative to zone b's at the point x: the absolute
    v + Omega_a x (x - o_a), less Omega_b x (x - o_b); spin + Omega_a - Omega_b (row 0 of ztab: the still frame)."""
    for z, sign in ((a, 1.0), (b, -1.0)):
        W0, W1, W2 = ztab[z, 0], ztab[z, 1], ztab[z, 2]
        q0, q1, q2 = x[0] - ztab[z, 3], x[1] - ztab[z, 4], x[2] - ztab[z, 5]
        v[0] += sign * (W1 * q2 - W2 * q1)
        v[1] += sign * (W2 * q0 - W0 * q2)
        v[2] += sign * (W0 * q1 - W1 * q0)
        spin[0] += sign * W0
        spin[1] += sign * W1
        spin[2] += sign * W2


@njit(cache=True, error_model="numpy", inline="always")
def _frame_change(W0, W1, W2, q0, q1, q2, v0, v1, v2, D0, D1, D2, w0, w1, w2):
    """Half the change of the frame's acceleration -2 Omega x v - Omega x (Omega x r) from the step's start (r = q,
    velocity v) to its end (q + D, w): the trapezoidal correction of taking it constant at its start value."""
    dv0, dv1, dv2 = w0 - v0, w1 - v1, w2 - v2
    c0 = W1 * D2 - W2 * D1  # Omega x D: the change of Omega x r
    c1 = W2 * D0 - W0 * D2
    c2 = W0 * D1 - W1 * D0
    return (-(W1 * dv2 - W2 * dv1) - 0.5 * (W1 * c2 - W2 * c1),
            -(W2 * dv0 - W0 * dv2) - 0.5 * (W2 * c0 - W0 * c2),
            -(W0 * dv1 - W1 * dv0) - 0.5 * (W0 * c1 - W1 * c0))


@njit(cache=True, error_model="numpy")
def _moved(ptab, j, x, out):
    """out = Q x + t for row j of the periodic table."""
    for q in range(3):
        out[q] = ptab[j, 9 + q] + ptab[j, 3 * q] * x[0] + ptab[j, 3 * q + 1] * x[1] + ptab[j, 3 * q + 2] * x[2]


@njit(cache=True, error_model="numpy")
def _map_by_row(ptab, j, x, D, tx, tD):
    """x <- Q x + t and D <- Q D for row j of the periodic table (a crossing point and the rest of its step;
    tx, tD: scratch)."""
    for q in range(3):
        tx[q] = x[q]
        tD[q] = D[q]
    _moved(ptab, j, tx, x)
    for q in range(3):
        D[q] = ptab[j, 3 * q] * tD[0] + ptab[j, 3 * q + 1] * tD[1] + ptab[j, 3 * q + 2] * tD[2]


@njit(cache=True, error_model="numpy", inline="always")
def _zone_frame(ztab, z):
    """(Omega, origin, |Omega|) of zone z of the MRF table (row 0: the still frame)."""
    W0, W1, W2 = ztab[z, 0], ztab[z, 1], ztab[z, 2]
    return W0, W1, W2, ztab[z, 3], ztab[z, 4], ztab[z, 5], math.sqrt(W0 * W0 + W1 * W1 + W2 * W2)


@njit(cache=True, error_model="numpy")
def _turn(ptab, j, R):
    """R <- Q R, Q the rotation of row j of the periodic table (at a crossing the velocity and spin at the step's
    end turn with it)."""
    for m in range(3):
        r0, r1, r2 = R[0, m], R[1, m], R[2, m]
        for q in range(3):
            R[q, m] = ptab[j, 3 * q] * r0 + ptab[j, 3 * q + 1] * r1 + ptab[j, 3 * q + 2] * r2


@njit(cache=True, error_model="numpy")
def _turned(ptab, j, e0, e1, e2):
    """Q e for the rotation Q of row j of the periodic table."""
    return (ptab[j, 0] * e0 + ptab[j, 1] * e1 + ptab[j, 2] * e2, ptab[j, 3] * e0 + ptab[j, 4] * e1 + ptab[j, 5] * e2,
            ptab[j, 6] * e0 + ptab[j, 7] * e1 + ptab[j, 8] * e2)


@njit(cache=True, error_model="numpy", inline="always")
def _identity(R):
    for i in range(3):
        for m in range(3):
            R[i, m] = 1.0 if i == m else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _rotate(R, src, dst):
    for q in range(3):
        dst[q] = R[q, 0] * src[0] + R[q, 1] * src[1] + R[q, 2] * src[2]


@njit(cache=True, error_model="numpy")
def _spin_update(om, wf, t, taur, R, sign, tmp):
    """omega_p relaxes towards omega_f/2 with the rotational drag time taur (exact for frozen taur)."""
    e = 0.0 if taur == np.inf else -math.expm1(-t / taur)
    for q in range(3):
        tmp[q] = om[q] + (0.5 * wf[q] - om[q]) * e
    for q in range(3):
        om[q] = sign * (R[q, 0] * tmp[0] + R[q, 1] * tmp[1] + R[q, 2] * tmp[2])


@njit(cache=True, error_model="numpy")
def _nudge(F, nbr, near_wall, k, x, n, r, L, lam, dl, tmp):
    """Move x a hair (1e-3 r + 1e-9 cell size) along n into the fluid; returns the tet."""
    eps = 1e-3 * r + 1e-9 * L
    for q in range(3):
        tmp[q] = eps * n[q]
    k2, s, bt, _ = walk(F, nbr, near_wall, k, x, tmp, 1.0, lam, dl)
    if bt == -1:
        for q in range(3):
            x[q] += tmp[q]
        return k2
    return k


@njit(cache=True, error_model="numpy", parallel=True, split=("idx",))
def push(idx, pos, vel, spin, tet, time, nstep, status, ncont, dtnext, diam, rhop,
         ev_tri, ev_n, ev_pos, lost_why,
         F, tets, nbr, tetL, tet_cell, U, props, near_wall, wall_nrm,
         btype, TRI, TN, tlo, thi, wg_origin, wg_inv_h, wg_dims, wg_start, wg_items,
         lg_origin, lg_inv_h, lg_dims, lg_start, lg_items, ip, fp, prof, pid, dstate, dcount, turb,
         temp, cpp, ttab, ptab, pmask, tzone, ztab):
    # chunks of particles, not one call per particle: a call reference-counts its 48 arrays (atomic operations
    # on counters both threads share; ~10 % of the push when it was called per particle).  A fixed number of
    # chunks: numba.get_num_threads() here would make the kernel uncacheable (a dynamic global)
    n = idx.shape[0]
    nch = min(n, 64)
    for c in prange(nch):
        _advance(idx, c * n // nch, (c + 1) * n // nch, pos, vel, spin, tet, time, nstep, status, ncont, dtnext,
                 diam, rhop, ev_tri, ev_n, ev_pos, lost_why,
                 F, tets, nbr, tetL, tet_cell, U, props, near_wall, wall_nrm,
                 btype, TRI, TN, tlo, thi, wg_origin, wg_inv_h, wg_dims, wg_start, wg_items,
                 lg_origin, lg_inv_h, lg_dims, lg_start, lg_items, ip, fp, prof, pid, dstate, dcount, turb,
                 temp, cpp, ttab, ptab, pmask, tzone, ztab)


@njit(cache=True, error_model="numpy", inline="always")
def _turb_at(turb, tets, tet_cell, k, lam, interp, col):
    """Column col of the turbulence table at the particle: barycentric in tet k, or the cell's value."""
    if interp == 0:
        return (lam[0] * turb[tets[k, 0], col] + lam[1] * turb[tets[k, 1], col] + lam[2] * turb[tets[k, 2], col]
                + lam[3] * turb[tets[k, 3], col])
    return turb[tet_cell[k], col]


@njit(cache=True, error_model="numpy", inline="always")
def _tet_grad(tab, tets, F, k, col):
    """The gradient in tet k of column col of a per-point table, linear in the tet:
    sum_i (f_i - f_0) grad lambda_i (grad lambda_i = row i of the frame in F's columns 3..11)."""
    f0 = tab[tets[k, 0], col]
    g0 = g1 = g2 = 0.0
    for i in range(3):
        df = tab[tets[k, i + 1], col] - f0
        g0 += df * F[k, 3 + 3 * i]
        g1 += df * F[k, 4 + 3 * i]
        g2 += df * F[k, 5 + 3 * i]
    return g0, g1, g2


@njit(cache=True, error_model="numpy", inline="always")  # a call would reference-count cw
def _scalar_states(h, therm, Tp, Tg, tauT, disp, tleft, tl_crw, du0, du1, du2, cw, rkey, ecount):
    """The particle's scalar states after time h (a full step, or the part up to a contact): the temperature
    relaxed exactly towards the frozen T_g, the DRW eddy's time left, the CRW's Ornstein-Uhlenbeck step.
    Returns (Tp, tleft, du0, du1, du2, ecount)."""
    if therm:
        Tp = Tg + (Tp - Tg) * math.exp(-h / tauT)
    if disp == 1:
        tleft = 0.0 if h >= tleft else tleft - h
    elif disp == 2 and tl_crw > 0.0:
        du0, du1, du2 = _crw_update(du0, du1, du2, h, tl_crw, cw, rkey, ecount)
        ecount += 1
    return Tp, tleft, du0, du1, du2, ecount


@njit(cache=True, error_model="numpy")
def _crw_seen(turb, tets, tet_cell, k, lam, interp, F, u, nu, time_scale, cw):
    """The CRW's local frame and statistics at the particle into cw (tracking.dispersion.crw)."""
    tk = _turb_at(turb, tets, tet_cell, k, lam, interp, 0)
    te = _turb_at(turb, tets, tet_cell, k, lam, interp, 1)
    y = _turb_at(turb, tets, tet_cell, k, lam, interp, 2)
    n0 = _turb_at(turb, tets, tet_cell, k, lam, interp, 3)
    n1 = _turb_at(turb, tets, tet_cell, k, lam, interp, 4)
    n2 = _turb_at(turb, tets, tet_cell, k, lam, interp, 5)
    ut = _turb_at(turb, tets, tet_cell, k, lam, interp, 6)
    g0 = g1 = g2 = 0.0
    if interp == 0:
        g0, g1, g2 = _tet_grad(turb, tets, F, k, 0)
    local_statistics(tk, te, y, n0, n1, n2, ut, g0, g1, g2, u[0], u[1], u[2], nu, time_scale, cw)


@njit(cache=True, error_model="numpy")
def _crw_update(eta0, eta1, eta2, h, tl, cw, rkey, counter):
    """Exact Ornstein-Uhlenbeck step of the normalised Langevin equation over h (tracking.dispersion.crw,
    eq. 2): eta e^{-h/T_L} + T_L (d sigma_i/d x_i)(1 - e^{-h/T_L}) + sqrt(1 - e^{-2h/T_L}) xi."""
    one_e = -math.expm1(-h / tl)  # 1 - e^{-h/T_L} without cancellation
    e = 1.0 - one_e
    amp = math.sqrt(one_e * (1.0 + e))  # sqrt(1 - e^{-2h/T_L})
    z0, z1, z2 = normal(rkey, counter, 0), normal(rkey, counter, 1), normal(rkey, counter, 2)
    return (eta0 * e + tl * cw[12] * one_e + amp * z0, eta1 * e + tl * cw[13] * one_e + amp * z1,
            eta2 * e + tl * cw[14] * one_e + amp * z2)
