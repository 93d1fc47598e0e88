"""Sutherland's viscosity and the kinetic mean free path on the flow's temperature field (tracking/gas.py): the
laws, Sutherland's coefficients read from an OpenFOAM case, their effect on the drag, and the errors."""

import os
import shutil
import warnings

import numpy as np
import pytest

from tracking import FlowField, FlowFieldError, InputError, Sutherland, Tracker, meshgen
from tracking import push as K
from tracking.gas import AIR_GAS_CONSTANT, KineticMeanFreePath, read_openfoam_sutherland

HERE = os.path.dirname(os.path.abspath(__file__))
HOT = os.path.join(HERE, "..", "data", "openfoam_squarebendhot")  # rhoSimpleFoam squareBend, its make.sh
HOT_EXPORT = os.path.join(HOT, "VTK", "openfoam_squarebendhot_129.vtm")
WALLS = {n: "wall" for n in ("-x", "+x", "-y", "+y", "-z", "+z")}
HOT_KINDS = {"walls": "wall", "inlet": "inlet", "outlet": "outlet"}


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


def _cunningham(d, mfp):  # Davies (1945), written out
    kn = 2 * mfp / d
    return 1 + kn * (1.257 + 0.4 * np.exp(-1.1 / kn))


def test_kinetic_mean_free_path_of_air():
    """Air at 296.15 K and 101.325 kPa (mu = 1.8325e-5 Pa s): within 2 % of Allen & Raabe's (1985) 0.0673 um
    (their mu and gas constant differ in the last digits); Jennings' (1988) form sqrt(pi/8) mu / (0.4987445
    sqrt(p rho)) to round-off; at 1000 K and 1 bar ~0.28 um; lambda scales as 1/p at fixed T."""
    law = KineticMeanFreePath()
    p, T, mu = 101325.0, 296.15, 1.8325e-5
    rho = p / (AIR_GAS_CONSTANT * T)
    lam = law.mean_free_path(mu, rho, T)
    assert lam == pytest.approx(0.0673e-6, rel=0.02)
    assert lam == pytest.approx(np.sqrt(np.pi / 8) * mu / (0.4987445 * np.sqrt(p * rho)), rel=1e-13)
    hot = law.mean_free_path(float(Sutherland(1.458e-6, 110.4).viscosity(1000.0)), 1e5 / (AIR_GAS_CONSTANT * 1e3), 1e3)
    assert 0.26e-6 < hot < 0.30e-6
    assert law.mean_free_path(mu, 10 * rho, T) == pytest.approx(lam / 10, rel=1e-14)


@pytest.mark.parametrize("cell_data", [False, True])
def test_settling_with_the_local_mean_free_path(cell_data):
    """Stokes settling of 1 um in still gas at 1000 K with the slip correction at the local mean free path:
    v_t = rho_p d^2 g (1 - rho/rho_p) Cc(lambda(1000 K)) / (18 mu(1000 K)), point data or cell data as given; with
    the scene's constant lambda of room air, Cc (and v_t) is 1.48x smaller."""
    m = meshgen.box((4, 4, 4), jitter=0.06)
    if cell_data:
        m.cell_data["U"] = [np.zeros((len(c.data), 3)) for c in m.cells]
        m.cell_data["T"] = [np.full(len(c.data), 1000.0) for c in m.cells]
    else:
        m.point_data["U"] = np.zeros((len(m.points), 3))
        m.point_data["T"] = np.full(len(m.points), 1000.0)
    sutherland = Sutherland(1.458e-6, 110.4)
    flow = FlowField.from_meshio(m, velocity="U", density=0.35, viscosity=sutherland,
                                 cell_data_to_points=False if cell_data else None)
    assert flow.interp_mode == int(cell_data)
    d, rp, g = 1e-6, 2500.0, 9.81
    mu = float(sutherland.viscosity(1000.0))
    lam = KineticMeanFreePath().mean_free_path(mu, 0.35, 1000.0)
    speeds = []
    for mfp in (KineticMeanFreePath(), 6.8e-8):
        tr = Tracker(flow, patch_types=WALLS, drag="stokes", mean_free_path=mfp, gravity=(0, 0, -g), max_time=0.01)
        res = tr.run([[0.5, 0.5, 0.9]], d, rp, velocities=[[0, 0, 0]])
        speeds.append(-res.velocity[0, 2])
    vt = rp * d**2 * g * (1 - 0.35 / rp) / (18 * mu)
    assert speeds[0] == pytest.approx(vt * _cunningham(d, lam), rel=1e-9)
    assert speeds[1] == pytest.approx(vt * _cunningham(d, 6.8e-8), rel=1e-9)
    assert speeds[0] / speeds[1] == pytest.approx(1.48, abs=0.01)  # lambda 0.28 um against 0.068 um
    assert any("mean free path: kinetic" in n and "1000" in n for n in tr_notes(flow))


def tr_notes(flow):
    return Tracker(flow, patch_types=WALLS, mean_free_path=KineticMeanFreePath()).gas_notes


def test_mean_free_path_table_is_the_law_at_the_points():
    """The compressible tutorial (rho and Sutherland's mu on T): the push's gas table gets a column with the law at
    every tet point, from that point's mu, rho and T."""
    flow = FlowField.from_file(HOT, density="rho", viscosity=Sutherland(), cache=False)
    law = KineticMeanFreePath()
    tr = Tracker(flow, patch_types=HOT_KINDS, mean_free_path=law)
    c = tr.ip[K.IP_MFPCOL]
    assert c == tr.props.shape[1] - 1 == 2
    T = flow.array("T").reshape(-1)
    want = law.mean_free_path(flow.props[:, flow.viscosity], flow.props[:, flow.density], T)
    assert np.array_equal(tr.props[:, c], want)
    assert 0.12e-6 < want.min() and want.max() < 0.30e-6  # 880-1020 K at 1.1-2.1 bar (p = rho R_s T)
    assert np.array_equal(Tracker(flow, patch_types=HOT_KINDS).props, flow.props)  # off: the flow's table


def test_mean_free_path_errors():
    m = meshgen.box((3, 3, 3))
    m.point_data["U"] = np.zeros((len(m.points), 3))
    flow = FlowField.from_meshio(m, velocity="U")
    with pytest.raises(InputError, match="mean_free_path: the kinetic law needs the gas temperature.*'T' not found"):
        Tracker(flow, patch_types=WALLS, mean_free_path=KineticMeanFreePath())
    m.point_data["T"] = np.full(len(m.points), 300.0)
    flow = FlowField.from_meshio(m, velocity="U")
    with pytest.raises(InputError, match="gas_constant must be a number > 0"):
        Tracker(flow, patch_types=WALLS, mean_free_path=KineticMeanFreePath(gas_constant=-1.0))
    with pytest.raises(InputError, match="mean_free_path must be a positive number.*KineticMeanFreePath"):
        Tracker(flow, patch_types=WALLS, mean_free_path="kinetic")
