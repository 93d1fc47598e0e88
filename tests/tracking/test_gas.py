"""Sutherland's viscosity on the flow's temperature field (tracking/gas.py): the law, its coefficients read from
an OpenFOAM case, its effect on the drag, and the errors."""

import os
import shutil
import warnings

import numpy as np
import pytest

from tracking import FlowField, FlowFieldError, Sutherland, Tracker, meshgen
from tracking.gas import read_openfoam_sutherland

HERE = os.path.dirname(os.path.abspath(__file__))
HOT = os.path.join(HERE, "..", "data", "openfoam_squarebendhot")  # rhoSimpleFoam squareBend, its make.sh
HOT_EXPORT = os.path.join(HOT, "VTK", "openfoam_squarebendhot_129.vtm")
WALLS = {n: "wall" for n in ("-x", "+x", "-y", "+y", "-z", "+z")}


def test_air_coefficients_give_the_reference_viscosity():
    """mu(273 K) = 1.716e-5 Pa s for As = 1.458e-6, Ts = 110.4 K (the reference values of the law for air);
    mu(1000 K) against the closed form As T^1.5 / (T + Ts) written out."""
    air = Sutherland(1.458e-6, 110.4)
    assert air.viscosity(273.0) == pytest.approx(1.716e-5, rel=1e-3)  # As is given to 4 digits (3.4e-4)
    assert air.viscosity(1000.0) == pytest.approx(1.458e-6 * 1000.0**1.5 / 1110.4, rel=1e-14)


def test_coefficients_from_the_openfoam_case():
    As, Ts, path = read_openfoam_sutherland(HOT)
    assert (As, Ts) == (1.4792e-06, 116.0)
    assert path.endswith(os.path.join("constant", "thermophysicalProperties"))


@pytest.mark.parametrize("source", ["case", "export"])
def test_viscosity_at_the_points_is_the_law_on_the_temperature(source):
    """Both readers of the compressible tutorial: the viscosity column equals the law at the tet points' T,
    and the run's note says where As and Ts came from."""
    path = HOT if source == "case" else HOT_EXPORT
    flow = FlowField.from_file(path, density="rho", viscosity=Sutherland(), cache=False)
    T = flow.array("T").reshape(-1)
    mu = flow.props[:, flow.viscosity]
    assert np.array_equal(mu, 1.4792e-06 * T * np.sqrt(T) / (T + 116.0))
    assert 880 < T.min() and T.max() < 1030  # hot air: mu 3.9e-5..4.3e-5 Pa s, not air's 1.8e-5 at 293 K
    assert flow.props[:, flow.density].min() > 0.3
    assert any("Sutherland" in n and "thermophysicalProperties" in n for n in flow.gas_notes)


def test_a_constant_density_beside_a_rho_array_is_noted():
    flow = FlowField.from_file(HOT, density=1.2, viscosity=Sutherland(), cache=False)
    assert any("'rho'" in n and "density = \"rho\"" in n for n in flow.gas_notes)


def test_terminal_velocity_uses_the_local_viscosity():
    """Stokes settling in still gas at 1000 K: v_t = rho_p d^2 g (1 - rho/rho_p) / (18 mu(1000 K)), 2.3x slower
    than with air's room-temperature viscosity."""
    m = meshgen.box((4, 4, 4), jitter=0.06)
    m.point_data["U"] = np.zeros((len(m.points), 3))
    m.point_data["T"] = np.full(len(m.points), 1000.0)
    law = Sutherland(1.458e-6, 110.4)
    flow = FlowField.from_meshio(m, velocity="U", density=0.35, viscosity=law)
    d, rp, g = 20e-6, 2500.0, 9.81
    tr = Tracker(flow, patch_types=WALLS, drag="stokes", slip_correction=False, gravity=(0, 0, -g), max_time=0.05)
    res = tr.run([[0.5, 0.5, 0.9]], d, rp, velocities=[[0, 0, 0]])
    vt = rp * d**2 * g * (1 - 0.35 / rp) / (18 * float(law.viscosity(1000.0)))
    assert -res.velocity[0, 2] == pytest.approx(vt, rel=1e-9)


def test_errors_name_the_file_and_what_to_write(tmp_path):
    m = meshgen.box((3, 3, 3))
    m.point_data["U"] = np.zeros((len(m.points), 3))
    with pytest.raises(FlowFieldError, match="needs As and Ts"):  # a generated mesh: no case to read them from
        FlowField.from_meshio(m, velocity="U", viscosity=Sutherland())
    with pytest.raises(FlowFieldError, match="viscosity: temperature array 'T' not found"):
        FlowField.from_meshio(m, velocity="U", viscosity=Sutherland(1.458e-6, 110.4))
    m.point_data["T"] = np.full(len(m.points), 20.0)
    m.point_data["T"][3] = -253.15  # degrees Celsius
    with pytest.raises(FlowFieldError, match=r"non-positive values \(min -253.15 K\)"):
        FlowField.from_meshio(m, velocity="U", viscosity=Sutherland(1.458e-6, 110.4))
    case = tmp_path / "const"
    shutil.copytree(HOT, case)
    thermo = case / "constant" / "thermophysicalProperties"
    text = thermo.read_text().replace("transport       sutherland;", "transport       const;")
    thermo.write_text(text.replace("As          1.4792e-06;", "mu 1.8e-05; Pr 0.7;"))
    with pytest.raises(FlowFieldError, match=r"transport 'const'.*set \[flow\] viscosity = 1.8e-05"):
        FlowField.from_file(str(case), viscosity=Sutherland(), cache=False)
    thermo.unlink()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(FlowFieldError, match="does not exist; give them"):
            FlowField.from_file(str(case), viscosity=Sutherland(), cache=False)
