"""A flow given in a rotating frame (tracking/frame.py): the particles are tracked there with the Coriolis and
centrifugal accelerations, against closed forms.  The frame turns at Omega = 1 rad/s about z through the origin,
in an annulus r 1..5 (meshgen.annulus; its linear fields are interpolated exactly)."""

import numpy as np
import pytest

from tracking import FlowField, Tracker, meshgen
from tracking.errors import InputError
from tracking.frame import RotatingFrame

TYPES = {"inner": "wall", "outer": "wall", "bottom": "symmetry", "top": "symmetry"}
FRAME = {"omega": 1.0, "axis": [0, 0, 1], "origin": [0, 0, 0]}


def _annulus(u_of):
    m = meshgen.annulus((16, 96, 1), r_in=1.0, r_out=5.0, height=0.2, jitter=0.06)
    m.point_data["U"] = u_of(m.points)
    return FlowField.from_meshio(m, velocity="U", density=1.2, viscosity=1.8e-5)


def _released(n, seed=1):
    rng = np.random.default_rng(seed)
    z0 = rng.uniform(2.0, 3.0, n) * np.exp(1j * rng.uniform(0.0, 2 * np.pi, n))
    tau = rng.choice([0.01, 0.03, 0.1], n)
    d = 10e-6
    return z0, tau, d, 18 * 1.8e-5 * tau / d**2


def test_still_gas_seen_from_the_turning_frame():
    """Gas and particles at rest in the still frame: in the frame turning at Omega the gas moves at -Omega x r and
    the particles with it, so the Coriolis and centrifugal accelerations together are the centripetal one of that
    circle (-Omega^2 r: 2 Omega^2 r in, Omega^2 r out).  After 3 rad each particle is at its start turned by -3 rad,
    with its velocity -Omega x r: to 2e-4 of the radius (measured 9.5e-5 at the push's 0.05 rad a step, 2.7e-5
    at 0.01: the frame's accelerations are taken to second order in a step's turn)."""
    flow = _annulus(lambda p: np.column_stack([p[:, 1], -p[:, 0], 0 * p[:, 0]]))  # -Omega x r for Omega = e_z
    z0, tau, d, rho = _released(40)
    tr = Tracker(flow, patch_types=TYPES, slip_correction=False, drag="stokes", max_time=3.0, rotating_frame=FRAME)
    assert tr.frame_notes == ["rotating frame: 1 rad/s (9.5493 rpm) about the axis (0, 0, 1) through (0, 0, 0) m "
                              "(from scene)"]
    X = np.column_stack([z0.real, z0.imag, np.full(len(z0), 0.1)])
    V = np.column_stack([X[:, 1], -X[:, 0], np.zeros(len(z0))])
    res = tr.run(X, d, rho, velocities=V)
    assert res.counts["active"] == len(z0)
    z = res.position[:, 0] + 1j * res.position[:, 1]
    zT = z0 * np.exp(-3j)
    err = np.abs(z - zT) / np.abs(zT)
    assert err.max() < 2e-4, err.max()
    v = res.velocity[:, 0] + 1j * res.velocity[:, 1]
    assert (np.abs(v - (-1j) * zT) / np.abs(zT)).max() < 2e-4


def _solid_body(T, z0, tau, omega=1.0):
    """Exact position (complex x + iy) at T of Stokes particles released with the gas's velocity in solid-body
    rotation u = omega e_z x r, in the still frame: tau z'' + z' = i omega z."""
    zT = np.empty(len(z0), complex)
    for t_ in np.unique(tau):
        s = np.roots([t_, 1.0, -1j * omega])
        sel = tau == t_
        c = np.linalg.solve(np.array([[1, 1], s]), np.vstack([z0[sel], 1j * omega * z0[sel]]))
        zT[sel] = c[0] * np.exp(s[0] * T) + c[1] * np.exp(s[1] * T)
    return zT


def test_gas_turning_with_the_frame():
    """Gas in solid-body rotation at Omega, which the turning frame sees at rest: inertial particles released with
    it (at rest in the frame) drift outwards under the centrifugal force, the Coriolis force turning them back
    against the rotation.  Where they are after 3 rad is the still frame's closed form turned back by -3 rad: to
    2e-4 of the radius (measured 8.0e-5 at 0.05 rad a step, 3.4e-6 at 0.01; the still frame's own run of this
    problem in a 90-degree sector, tests/tracking/test_periodic.py, is at ~2e-5)."""
    flow = _annulus(lambda p: np.zeros_like(p))
    z0, tau, d, rho = _released(50)
    tr = Tracker(flow, patch_types=TYPES, slip_correction=False, drag="stokes", max_time=3.0, rotating_frame=FRAME)
    X = np.column_stack([z0.real, z0.imag, np.full(len(z0), 0.1)])
    res = tr.run(X, d, rho, velocities=np.zeros_like(X))
    assert res.counts["active"] == len(z0)
    z = res.position[:, 0] + 1j * res.position[:, 1]
    zT = _solid_body(3.0, z0, tau) * np.exp(-3j)
    err = np.abs(z - zT) / np.abs(zT)
    assert err.max() < 2e-4, err.max()
    assert np.abs(np.abs(zT) - np.abs(z0)).min() > 0.01  # they did drift


def test_frame_inputs():
    flow = _annulus(lambda p: np.zeros_like(p))
    with pytest.raises(InputError, match="gravity is not rotated"):
        Tracker(flow, patch_types=TYPES, gravity=[0, 0, -9.81], rotating_frame=FRAME)
    with pytest.raises(InputError, match="give omega"):
        RotatingFrame.parse({"axis": [0, 0, 1]})
    with pytest.raises(InputError, match="unknown keys"):
        RotatingFrame.parse({"omega": 1.0, "centre": [0, 0, 0]})
    with pytest.raises(InputError, match="axis: must not be zero"):
        RotatingFrame.parse({"omega": 1.0, "axis": [0, 0, 0]})
    with pytest.raises(InputError, match="not read from an OpenFOAM case"):
        Tracker(flow, patch_types=TYPES, rotating_frame="case")
    f = RotatingFrame.parse({"rpm": 1000, "axis": [0, 0, 2]})
    assert f.omega == pytest.approx(104.71975511965977) and f.axis == (0.0, 0.0, 1.0)


def test_srf_properties(tmp_path):
    """An OpenFOAM SRF case's constant/SRFProperties (the SRFSimpleFoam mixer tutorial's)."""
    from tracking.frame import read_srf_properties

    (tmp_path / "constant").mkdir()
    (tmp_path / "constant" / "SRFProperties").write_text(
        "SRFModel        rpm;\norigin          (0 0 0);\naxis            (0 0 1);\n\nrpmCoeffs\n{\n    rpm 1000;\n}\n")
    f = read_srf_properties(tmp_path)
    assert f.omega == pytest.approx(1000 * np.pi / 30) and f.axis == (0.0, 0.0, 1.0) and f.origin == (0.0, 0.0, 0.0)
