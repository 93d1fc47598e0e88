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


def _zone_run(flow, **kw):
    """Particles moving straight out at 1 m/s (absolute, no drag, gas at rest) from r = 1.5..2.5 through the MRF
    zone r < 3 turning at 1 rad/s into the still ring outside it, for 2 s."""
    cent = flow.mesh.points[flow.mesh.tets].mean(axis=1)
    inner_cells = np.unique(flow.mesh.tet_cell[np.hypot(cent[:, 0], cent[:, 1]) < 3.0])
    tr = Tracker(flow, patch_types=TYPES, slip_correction=False, drag=None, max_time=2.0,
                 rotating_zones=[{"cells": inner_cells, **FRAME}], **kw)
    rng = np.random.default_rng(0)
    n = 30
    r0, th0 = rng.uniform(1.5, 2.5, n), rng.uniform(0.0, 2 * np.pi, n)
    X = np.column_stack([r0 * np.cos(th0), r0 * np.sin(th0), np.full(n, 0.1)])
    res = tr.run(X, 10e-6, 2000.0, velocities=np.column_stack([np.cos(th0), np.sin(th0), np.zeros(n)]))
    return tr, res, r0, th0


@pytest.mark.parametrize("meshing", ["one mesh", "two meshes and an interface"])
def test_frozen_rotor_zone_closed_form(meshing):
    """The frozen-rotor model of an MRF zone (Tracker(rotating_zones=...)): inside the zone a particle moves
    relative to its frame, on the zone's frozen mesh, and leaves it with its velocity turned back to the still
    frame.  A free particle moving straight out at v0 (absolute) from r0 reaches the zone's edge r = 3 at
    t_e = (3 - r0) / v0, as in the still frame, but the frame has turned by Omega t_e under it: it leaves at the
    angle theta0 - Omega t_e, with its velocity turned by as much, and goes straight out from there.  Measured: the
    end points within 6.3e-3 (one mesh, the zone's edge internal faces) and 7.9e-3 (two rings meshed apart, an
    interface) of r ~ 4.5, velocities within 2.6e-3; tolerance 1.5e-2 and 5e-3 (the step that crosses the zone's
    edge is cut there and taken to first order; before it was cut, the crossing step ran on in the zone's frame:
    6.6e-2 and 1.6e-2)."""
    from .test_periodic import _two_rings

    if meshing == "one mesh":
        m = meshgen.annulus((16, 96, 1), r_in=1.0, r_out=5.0, height=0.2, jitter=0.0)  # faces at r = 3 exactly
        m.point_data["U"] = np.zeros_like(m.points)
        tr, res, r0, th0 = _zone_run(FlowField.from_meshio(m, velocity="U", density=1.2, viscosity=1.8e-5))
    else:
        flow = _two_rings(96, 80)
        flow.U[:] = 0.0
        tr, res, r0, th0 = _zone_run(flow, periodic=[("if_in", "if_out")])
    assert res.counts["active"] == len(r0)
    te = 3.0 - r0
    z = res.position[:, 0] + 1j * res.position[:, 1]
    assert np.abs(z - (3.0 + 2.0 - te) * np.exp(1j * (th0 - te))).max() < 1.5e-2
    v = res.velocity[:, 0] + 1j * res.velocity[:, 1]
    assert np.abs(v - np.exp(1j * (th0 - te))).max() < 5e-3
    assert tr.frame_notes[0].startswith("MRF zone 0 (")


def test_a_zone_over_the_whole_mesh_is_the_rotating_frame():
    """One MRF zone over every cell, the gas's velocity absolute (solid-body rotation at Omega): the same closed
    form as the rotating frame with the gas at rest in it (test_gas_turning_with_the_frame), velocities given and
    returned absolute: 8.0e-5 measured, as there."""
    flow = _annulus(lambda p: np.column_stack([-p[:, 1], p[:, 0], 0 * p[:, 0]]))
    z0, tau, d, rho = _released(50)
    cells = np.arange(int(flow.mesh.tet_cell.max()) + 1)
    tr = Tracker(flow, patch_types=TYPES, slip_correction=False, drag="stokes", max_time=3.0,
                 rotating_zones=[{"cells": cells, **FRAME}])
    X = np.column_stack([z0.real, z0.imag, np.full(len(z0), 0.1)])
    res = tr.run(X, d, rho, velocities=np.column_stack([-X[:, 1], X[:, 0], np.zeros(len(z0))]))
    z = res.position[:, 0] + 1j * res.position[:, 1]
    zT = _solid_body(3.0, z0, tau) * np.exp(-3j)
    assert (np.abs(z - zT) / np.abs(zT)).max() < 2e-4


def test_zone_inputs(tmp_path):
    flow = _annulus(lambda p: np.zeros_like(p))
    with pytest.raises(InputError, match="not with rotating_frame or gravity"):
        Tracker(flow, patch_types=TYPES, rotating_frame=FRAME, rotating_zones=[{"cells": [0], **FRAME}])
    with pytest.raises(InputError, match="cell ids run to"):
        Tracker(flow, patch_types=TYPES, rotating_zones=[{"cells": [10**7], **FRAME}])
    with pytest.raises(InputError, match="'case'"):
        Tracker(flow, patch_types=TYPES, rotating_zones="case")


def test_mrf_properties_and_cell_zones(tmp_path):
    """An OpenFOAM MRF case's zones: constant/MRFProperties (the mixerVessel2D tutorial's) and the cells of
    constant/polyMesh/cellZones."""
    from tracking.frame import read_cell_zones, read_mrf_zones

    (tmp_path / "constant" / "polyMesh").mkdir(parents=True)
    (tmp_path / "constant" / "MRFProperties").write_text(
        "MRF1\n{\n    cellZone    rotor;\n    active      yes;\n    nonRotatingPatches ();\n    origin    (0 0 0);\n"
        "    axis      (0 0 1);\n    omega     104.72;\n}\nMRF2 { cellZone idle; active no; omega 1; }\n")
    (tmp_path / "constant" / "polyMesh" / "cellZones").write_text(
        "FoamFile { format ascii; class regIOobject; object cellZones; }\n1\n(\nrotor\n{\n    type cellZone;\n"
        "cellLabels      List<label> \n4\n(\n0\n1\n2\n5\n)\n;\n}\n)\n")
    zones = read_mrf_zones(tmp_path)
    assert [z for z, _ in zones] == ["rotor"] and zones[0][1].omega == pytest.approx(104.72)
    assert read_cell_zones(tmp_path)["rotor"].tolist() == [0, 1, 2, 5]
