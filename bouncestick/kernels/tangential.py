"""Tangential contact laws (dispatched on an integer id, kernels.layout.TANGENTIAL_LAWS).

* 0 ``cundall_strack``: spring-dashpot-slider with k_t = 8 G* a (paper eqs 23-25; Cundall & Strack 1979).
* 1 ``mindlin``: Mindlin & Deresiewicz (1953) partial slip (microslip) at the current normal force: the tangent
  stiffness k_t = 8 G* a theta falls as the friction limit is approached, with Masing's rule on reversal
  (the constant-normal-force form of Thornton 1991, eqs 6-8; Thornton & Yin 1991; Vu-Quoc & Zhang 1999):

      virgin loading       theta = (1 - |T| / (mu N))^(1/3)
      after a reversal     theta = (1 - |T - T_r| / (2 mu N))^(1/3),  T_r the force at the reversal

  which integrates, at constant N and a, to Mindlin's T(d) = mu N [1 - (1 - 16 G* a d / (3 mu N))^(3/2)]
  (Johnson 1985, eq 7.40 with k = 8 G* a) and to its Masing image on unloading. While the contact slides at
  the Coulomb limit and N grows, Thornton's (1991) term mu dN (1 - theta) is added so that the force follows
  mu N (our restriction of his term to sliding: applied throughout, it tends to T dN / (3 N) as mu -> infinity,
  the total form that creates tangential force as the contact grows; restricted, Mindlin reduces to
  Cundall-Strack when the friction limit is far). A falling N enters through the a-scaling and the cap.

Both: the elastic force is updated incrementally (dT = -k_t V_s dt) and scaled by a_new/a_old when the contact
shrinks (Mindlin-Deresiewicz unloading, so it vanishes with the contact); the total force T - eta_t V_s is
capped at the Coulomb limit (eq 24). eta_t = 0 switches the tangential dashpot off (``tangential_damping``).
At the cap, Cundall-Strack keeps T = limit + eta_t V_s (the usual slider); Mindlin sets T = limit (its theta
depends on T, which an offset by the dashpot force would corrupt).

Sign convention (docs/physics.md): t is the direction of the incoming tangential velocity, n the wall
normal into the fluid, and the spin Omega is about e_z = t x n. The contact-point slip velocity is then
V_s = V_t + R Omega (paper eq 23); a sphere rolling forward has Omega = -V_t / R.
"""

import math

from bouncestick.jit import njit

CUNDALL_STRACK = 0
MINDLIN = 1


@njit(cache=True)
def tangential_stiffness(g_star, contact_radius):
    """k_t = 8 G* a (Mindlin 1949; paper after eq 25): the no-slip stiffness."""
    return 8.0 * g_star * contact_radius


@njit(cache=True)
def tangential_force(spring_force, slip_velocity, dt, k_t, radius_ratio, eta_t, coulomb_limit):
    """Cundall-Strack: tangential force and updated elastic (spring) part, incrementally (paper eqs 24-25).

    The elastic part grows by -k_t V_s dt (eq 25 as an increment, so that a growing contact does not
    create force out of nothing), and is scaled by a_new/a_old when the contact shrinks, so that it vanishes
    with the contact (Mindlin-Deresiewicz unloading; the scaled spring stores less energy, never more).
    The trial total force (elastic - eta_t V_s) is capped at the Coulomb limit (eq 24); when it slides, the
    elastic part is reset so that elastic - eta_t V_s equals the limit (the usual slider).
    Returns (force, spring_force).
    """
    if radius_ratio < 1.0:
        spring_force *= radius_ratio
    spring_force -= k_t * slip_velocity * dt
    f = spring_force - eta_t * slip_velocity
    if abs(f) > coulomb_limit:
        f = math.copysign(coulomb_limit, f)
        spring_force = f + eta_t * slip_velocity
    return f, spring_force


@njit(cache=True)
def mindlin_theta(spring_force, reversal_force, mode, coulomb_limit):
    """theta of the Mindlin-Deresiewicz tangent stiffness: mode 0 virgin, +-1 on a Masing branch."""
    if coulomb_limit <= 0.0:
        return 0.0
    if mode == 0:
        x = abs(spring_force) / coulomb_limit
    else:
        x = abs(spring_force - reversal_force) / (2.0 * coulomb_limit)
    return (1.0 - min(x, 1.0)) ** (1.0 / 3.0)


@njit(cache=True)
def mindlin_force(spring_force, reversal_force, mode, slip_velocity, dt, k_t0, radius_ratio, eta_t, coulomb_limit,
                  previous_limit):
    """Mindlin-Deresiewicz: force, elastic part, reversal force T_r and mode (0 virgin; +-1 on a Masing branch
    whose force increments go that way; +-2 the same, sliding at the Coulomb limit). ``k_t0`` = 8 G* a (the
    no-slip stiffness); ``previous_limit`` the Coulomb limit mu N of the previous step.
    Returns (force, spring_force, reversal_force, mode)."""
    if radius_ratio < 1.0:
        spring_force *= radius_ratio
        reversal_force *= radius_ratio
    direction = 0
    if slip_velocity > 0.0:
        direction = -1
    elif slip_velocity < 0.0:
        direction = 1
    branch = 1 if mode > 0 else (-1 if mode < 0 else 0)
    if direction != 0:
        if mode == 0:
            if spring_force != 0.0 and (spring_force > 0.0) != (direction > 0):
                mode = direction  # first reversal off the virgin curve
                reversal_force = spring_force
        elif direction != branch:
            mode = direction
            reversal_force = spring_force
    theta = mindlin_theta(spring_force, reversal_force, mode, coulomb_limit)
    spring_force -= theta * k_t0 * slip_velocity * dt
    if (mode == 2 or mode == -2) and coulomb_limit > previous_limit:
        # sliding on and N growing: Thornton's (1991) mu dN (1 - theta), so the force follows mu N
        spring_force += direction * (coulomb_limit - previous_limit) * (1.0 - theta)
    f = spring_force - eta_t * slip_velocity
    if abs(f) > coulomb_limit:
        f = math.copysign(coulomb_limit, f)
        # gross slip: the elastic part carries the whole limit force (the dashpot acts while the contact
        # sticks; an elastic part offset by eta_t V_s would put theta on a branch it is not on), on a Masing
        # branch reversed at -f: theta = 0 while it slides on, and a reversal starts a fresh branch
        spring_force = f
        mode = 2 if f > 0.0 else -2
        reversal_force = -f
    elif mode == 2 or mode == -2:
        mode = 1 if mode > 0 else -1
    return f, spring_force, reversal_force, mode
