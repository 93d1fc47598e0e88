"""No energy gain without adhesion: the projection of a rebound state onto the bounds the exact solution obeys.

Without adhesion the contact forces are elastic or dissipative (Hertz/Thornton-Ning, the dashpot, the slider)
and the normal motion does not depend on the tangential one, so the exact solution leaves with
|v_n| <= V_n1 (the normal speed at first contact) and with no more tangential + spin energy than it brought
(the tangential spring starts and ends unloaded, and stores or dissipates only). A time integrator breaks
either bound by its own error: the Verlet scheme's CoR_n of a perfectly elastic impact is 1 + O(f_dt^2.2),
up to 1 + 3.9e-4 at f_dt = 0.05 (docs/physics.md, "No energy gain"). The numerical rebound is projected onto
both bounds (Hairer, Lubich & Wanner 2006, section IV.4, projection methods); inside them it is untouched.
"""

import math

from bouncestick.jit import njit


@njit(cache=True)
def project_no_gain(vn, vt, om, vn1, vt0, spin0, mass, inertia):
    """(vn, vt, om) of a non-adhesive rebound with v_n <= vn1 and m vt^2 + I om^2 <= m vt0^2 + I spin0^2
    (the tangential velocity and spin scaled by one factor, so their ratio is kept)."""
    vn = min(vn, vn1)
    e_in = mass * vt0 * vt0 + inertia * spin0 * spin0
    e_out = mass * vt * vt + inertia * om * om
    if e_out > e_in:
        f = math.sqrt(e_in / e_out)
        vt *= f
        om *= f
    return vn, vt, om
