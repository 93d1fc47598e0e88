"""A contact on a step's straight displacement whose velocity there leaves the wall is not an impact
(tracking/push.py MAX_RECEDING): a grain of relaxation time tau << dt rebounds from a wall into a gas that
carries it straight back.  Its returns follow the closed form of the 1-D Stokes motion, and no contact reaches
the wall model while leaving the wall (before, every step after a rebound sent one: angledDuct's 1 um dust,
5 069 of its 7 419 impacts; a Restitution wall then turned the receding velocity into the wall)."""

import numpy as np
import pytest
from scipy.optimize import brentq

from tracking import FlowField, Restitution, Tracker, meshgen
from tracking.fates import ACTIVE

U = 1.0  # gas speed towards the wall y = 0 [m/s]
E = 0.5  # normal restitution
RHO_P, D, MU = 2000.0, 10e-6, 1.8e-5
TAU = RHO_P * D * D / (18.0 * MU)  # 6.2e-4 s; a Courant step (0.3 of a 0.2 m cell at 1 m/s) is ~100 tau


def return_of_a_rebound(w0):
    """1-D Stokes motion away from the wall at w0 into a gas coming at -U: v = -U + (w0 + U) e^(-t/tau),
    y = -U t + (w0 + U) tau (1 - e^(-t/tau)); back at y = 0 at t = x tau.  Returns (x, the normal velocity)."""
    x = brentq(lambda s: -U * s + (w0 + U) * (1.0 - np.exp(-s)), 1e-9, 50.0)
    return x, -U + (w0 + U) * np.exp(-x)


def rebounds(tau_limit=None):
    """The impacts of one grain dropped at the gas speed onto the wall: (times, normal velocities)."""
    m = meshgen.box((4, 5, 4), lo=(0, 0, 0), hi=(1.0, 1.0, 1.0), jitter=0.05, seed=4)
    m.point_data["U"] = np.tile([0.0, -U, 0.0], (len(m.points), 1))
    flow = FlowField.from_meshio(m, density=1.2, viscosity=MU)
    types = {"-y": "wall", "+y": "inlet", "-x": "symmetry", "+x": "symmetry", "-z": "symmetry", "+z": "symmetry"}
    tr = Tracker(flow, patch_types=types, drag="stokes", slip_correction=False, tau_limit=tau_limit,
                 wall_models={"-y": Restitution(E, 1.0)}, max_time=0.6, max_bounces=50)
    res = tr.run(np.array([[0.5, 0.5, 0.5]]), D, RHO_P, velocities=np.array([[0.0, -U, 0.0]]))
    assert res.fate[0] == ACTIVE  # a restitution wall never keeps it: still on the wall (sliding) at the end
    imp = res.impacts
    return imp.time, np.einsum("ij,ij->i", imp.velocity, imp.wall_normal)


def return_errors(times, vn, count=3):
    """Relative errors of the first ``count`` returns' flight times and normal velocities against the closed
    form, each from the rebound before it."""
    out = []
    for i in range(1, count + 1):
        x, v_back = return_of_a_rebound(-E * vn[i - 1])
        out.append(((times[i] - times[i - 1]) / (x * TAU) - 1.0, vn[i] / v_back - 1.0))
    return np.abs(np.array(out))


def test_no_receding_contact_reaches_the_wall_model():
    """Unresolved steps (dt ~ 100 tau): each contact comes into the wall, and the first at the gas speed."""
    times, vn = rebounds()
    assert len(vn) >= 10
    assert np.all(vn < 0.0)
    assert vn[0] == pytest.approx(-U, rel=1e-9)


def test_the_returns_follow_the_stokes_motion_when_tau_is_resolved():
    """With dt <= tau_limit tau the contact on the straight displacement converges to the curved path at second
    order: three returns within 1 % (flight time) and 2 % (speed) at tau_limit 0.03, ~15x the error at 0.1
    (measured: third return 10 % / 20 % at 0.1, 0.7 % / 1.3 % at 0.03)."""
    fine = return_errors(*rebounds(tau_limit=0.03))
    coarse = return_errors(*rebounds(tau_limit=0.1))
    assert np.all(fine[:, 0] < 0.01) and np.all(fine[:, 1] < 0.02)
    assert coarse[2, 0] > 5.0 * fine[2, 0]
