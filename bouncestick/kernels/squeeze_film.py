"""Squeeze-film correction of approach and rebound speed (paper eqs 20-22; Marshall 2018).

From the lubrication force 6 pi mu R^2 h'/h integrated from x0 down to delta_gap, the normal speed lost on
approach, and again on rebound, is independent of speed:

    Delta v = (9 mu / (2 rho R)) ln(x0 / delta_gap) = V_n0 ln(x0/delta_gap) / Stc,  Stc = 2 rho V_n0 R / (9 mu).
"""

import math

from bouncestick.jit import njit


@njit(cache=True)
def film_speed_loss(gas_viscosity, density, radius, gap, x0):
    """Normal speed lost crossing the film one way, Delta v >= 0 (zero when the gap exceeds x0)."""
    if gap >= x0:
        return 0.0
    return 4.5 * gas_viscosity / (density * radius) * math.log(x0 / gap)
