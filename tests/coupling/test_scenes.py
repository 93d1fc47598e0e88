"""End-to-end scenes: exact impaction thresholds with the stick model, the DEM's adhesion, mass balance,
reproducibility and the CLI."""

import json
import shutil
from pathlib import Path

import meshio
import numpy as np
import pytest

from bouncestick_cli import main
from coupling.outputs import read_impacts_h5
from coupling.run import run_scene
from coupling.scene import SceneError, load_scene
from tracking import meshgen

ROOT = Path(__file__).resolve().parents[2]


def write_flow(path: Path, mesh, ufun) -> Path:
    """A Gmsh file (patches as physical groups) with point velocity ufun(points)."""
    tags = mesh.cell_data["patch"]
    mesh.cell_data = {"gmsh:physical": tags, "gmsh:geometrical": tags}
    mesh.point_data["U"] = np.asarray(ufun(mesh.points), float)
    meshio.write(path, mesh, file_format="gmsh22", binary=True)
    return path


def scene_text(flow, boundaries, diameters, points, wall, viscosity, density=1000.0, max_time=7.0, count=3):
    pts = ", ".join(f"[{x}, {y}, {z}]" for x, y, z in points)
    return f"""
[flow]
file = "{flow}"
viscosity = {viscosity}
[boundaries]
{boundaries}
[particles]
material = "sphere"
diameters = {list(diameters)}
count = {count}
injection = {{ points = [{pts}] }}
[physics]
drag = "stokes"
slip_correction = false
[wall]
{wall}
[numerics]
max_time = {max_time}
courant = 0.2
[output]
picture = false
[materials.sphere]
youngs_modulus = 70e9
poisson_ratio = 0.17
density = {density}
[pairs."sphere/alumina"]
work_of_adhesion = 0.3
friction = 0.3
e0 = 0.9
"""


def run_text(tmp_path, text, name="scene.toml"):
    (tmp_path / name).write_text(text)
    return run_scene(load_scene(tmp_path / name), progress=None)


def capture(result):
    return {row["diameter"]: row["capture_efficiency"] for row in result.summary["per_diameter"]}


@pytest.fixture(scope="module")
def stagnation_flow(tmp_path_factory):
    """Potential stagnation flow u = (-a x, a y, 0), a = 1 1/s, onto the wall x = 0, on mixed cells."""
    m = meshgen.box((10, 20, 1), lo=(0, -1, 0), hi=(1, 1, 0.1), jitter=0.06, seed=5)
    return write_flow(tmp_path_factory.mktemp("stag") / "stagnation.msh", m,
                      lambda p: np.column_stack([-p[:, 0], p[:, 1], 0 * p[:, 0]]))


STAG_BOUNDARIES = 'walls = ["-x"]\ninlets = ["+x"]\noutlets = ["-y", "+y"]\nsymmetry = ["-z", "+z"]'
# mu such that a 1 um, 1000 kg/m3 sphere has tau = rho d^2 / (18 mu) = 1/4 s: St = tau a = (d / 1 um)^2 / 4
STAG_MU = 1000 * 1e-12 / (18 * 0.25)


def test_stagnation_scene_critical_stokes_quarter(tmp_path, stagnation_flow):
    """Scene with the stick model: capture efficiency 0 below St = 1/4, 1 above (particles start on the
    stagnation line at the local fluid velocity)."""
    d = [0.6e-6, 0.9e-6, 0.97e-6, 1.05e-6, 1.3e-6, 2e-6]  # St = 0.09, 0.2025, 0.235, 0.276, 0.4225, 1
    pts = [(0.9, y, 0.05) for y in (-1e-3, 0.0, 1e-3)]
    res = run_text(tmp_path, scene_text(stagnation_flow, STAG_BOUNDARIES, d, pts, 'model = "stick"', STAG_MU))
    eta = capture(res)
    for di in d:
        st = (di / 1e-6) ** 2 / 4
        assert eta[di] == (1.0 if st > 0.25 else 0.0), (di, st, eta[di])
    assert res.summary["fates"]["lost"] == 0


@pytest.fixture(scope="module")
def cylinder_flow(tmp_path_factory):
    """Potential flow past a cylinder of radius R = 1 m at U = 1 m/s on a graded mixed-cell annulus."""
    m = meshgen.annulus((24, 120, 1), r_in=1.0, r_out=8.0, height=0.1, grading=10.0, jitter=0.05)

    def u(p):
        x, y = p[:, 0], p[:, 1]
        r2 = x * x + y * y
        return np.column_stack([1 - (x * x - y * y) / r2**2, -2 * x * y / r2**2, 0 * x])

    return write_flow(tmp_path_factory.mktemp("cyl") / "cylinder.msh", m, u)


def test_cylinder_scene_critical_stokes_eighth(tmp_path, cylinder_flow):
    """Stick model on the potential-flow cylinder: nothing below St = tau U / R = 1/8 is captured, all above
    0.25 is. Starts are 1e-3 R and 2e-3 R off the axis (exactly on it, even a sub-critical particle creeps
    into contact in finite time); the exact threshold there lies between 0.154 (1e-3 R) and 0.19 (1e-2 R),
    see tests/tracking."""
    mu = 1000 * 1e-12 / (18 * 0.125)  # 1 um -> St = 1/8
    d = [0.6e-6, 0.9e-6, 1.5e-6, 2.0e-6, 3.0e-6]  # St = 0.045, 0.101, 0.28, 0.5, 1.125
    pts = [(-6.0, y, 0.05) for y in (-2e-3, -1e-3, 1e-3, 2e-3)]
    bnd = 'walls = ["inner"]\noutlets = ["outer"]\nsymmetry = ["bottom", "top"]'
    res = run_text(tmp_path, scene_text(cylinder_flow, bnd, d, pts, 'model = "stick"', mu, max_time=40.0, count=4))
    eta = capture(res)
    for di in d:
        st = (di / 1e-6) ** 2 / 8
        assert eta[di] == (1.0 if st > 0.125 else 0.0), (di, st, eta[di])
    assert res.summary["fates"]["lost"] == 0


def test_dem_scene_more_adhesion_more_capture(tmp_path, stagnation_flow):
    """The DEM on every hit: raising the work of adhesion raises the capture (same flow, same particles)."""
    d = [1.3e-6, 2e-6, 3e-6]
    pts = [(0.9, y, 0.05) for y in np.linspace(-0.05, 0.05, 7)]
    stored = []
    for gamma in (0.02, 3.0):
        wall = f'model = "dem"\nmaterial = "alumina"\nwork_of_adhesion = {gamma}'
        res = run_text(tmp_path, scene_text(stagnation_flow, STAG_BOUNDARIES, d, pts, wall, STAG_MU, count=7),
                       name=f"g{gamma}.toml")
        stored.append(res.summary["fates"]["stuck"])
        assert res.summary["impacts"] > 0 and res.summary["fates"]["lost"] == 0
        imp = res.impacts
        assert np.isfinite(imp["cor_n"]).all()
    assert stored[1] > stored[0]


SHIPPED = sorted(ROOT.glob("cases/**/scene*.toml"))


@pytest.mark.parametrize("scene_path", SHIPPED, ids=[str(p.relative_to(ROOT)) for p in SHIPPED])
def test_shipped_scene_mass_balance_and_outputs(tmp_path, scene_path):
    """Every shipped case, reduced: the fates add up (overall, per diameter, per patch), nothing is lost,
    and the outputs are there and consistent."""
    res = run_scene(load_scene(scene_path), output_dir=tmp_path, count=15, progress=None, pictures=False)
    s = res.summary
    assert sum(s["fates"].values()) == s["injected"]
    assert s["fates"]["lost"] == 0
    for row in s["per_diameter"]:
        assert row["stuck"] + row["escaped"] + row["active"] + row["lost"] == row["injected"]
    assert sum(p["stuck"] for p in s["per_patch"].values()) == s["fates"]["stuck"]
    assert sum(p["escaped"] for p in s["per_patch"].values()) == s["fates"]["escaped"]
    assert json.loads((tmp_path / "summary.json").read_text())["fates"] == s["fates"]
    phases = s["phase_times_s"]  # set-up and tracking: parts of the run's wall time, in order
    assert set(phases) == {"set_up", "tracking"} and min(phases.values()) > 0
    assert phases["set_up"] + phases["tracking"] <= s["wall_time_s"] + 0.002  # each rounded to 1 ms
    imp = read_impacts_h5(tmp_path / "impacts.h5")
    assert len(imp["particle"]) == s["impacts"] == sum(p["impacts"] for p in s["per_patch"].values())
    import pyvista as pv

    dep = pv.read(tmp_path / "deposition.vtp")
    for name in ("impacts", "stuck", "stuck_mass", "mean_impact_speed", "mean_impact_angle", "sticking_efficiency"):
        assert name in dep.cell_data
    assert dep.cell_data["stuck"].sum() == s["fates"]["stuck"]
    assert dep.cell_data["impacts"].sum() == s["impacts"]


def test_same_scene_and_seed_same_counts(tmp_path):
    scene = load_scene(ROOT / "cases/cylinder_crossflow/scene.toml")
    a = run_scene(scene, output_dir=tmp_path / "a", count=12, seed=4, progress=None, pictures=False).summary
    b = run_scene(scene, output_dir=tmp_path / "b", count=12, seed=4, progress=None, pictures=False).summary
    assert a["fates"] == b["fates"] and a["per_patch"] == b["per_patch"] and a["per_diameter"] == b["per_diameter"]


def test_cli_run_and_show(tmp_path, capsys):
    src = ROOT / "cases/cylinder_crossflow"
    out = tmp_path / "out"
    assert main(["run", str(src / "scene.toml"), "--output", str(out), "--count", "10", "--seed", "2",
                 "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "stuck" in text and "escaped" in text and "lost" in text
    assert (out / "deposition.png").is_file() and (out / "capture_efficiency.png").is_file()
    assert main(["show", str(out), "--screenshot", str(tmp_path / "shot.png")]) == 0
    assert (tmp_path / "shot.png").stat().st_size > 1000


@pytest.mark.parametrize("edit, words", [
    (("[particles]", "[particles]\ncolour = 3"), "colour"),
    (("count = 2000", "count = -4"), "count"),
    (("courant = 0.3", 'courant = "fast"'), "courant"),
    (('walls = ["cylinder"]', 'walls = ["blade"]'), "blade"),
    (('model = "dem"', 'model = "magic"'), "model"),
    (('material = "hot_ard"', 'material = "cheese"'), "cheese"),
    (('model = "dem"\nmaterial = "alumina"', 'model = "dem"'), "needs a wall 'material' (known: "),  # names them
])
def test_bad_scene_is_a_clear_error(tmp_path, capsys, edit, words):
    src = ROOT / "cases/cylinder_crossflow"
    text = (src / "scene.toml").read_text().replace(*edit)
    shutil.copytree(src / "export", tmp_path / "export")
    (tmp_path / "scene.toml").write_text(text)
    assert main(["run", str(tmp_path / "scene.toml"), "--count", "2", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert words in err and len(err.splitlines()) == 1


def test_scene_errors_name_key(tmp_path):
    (tmp_path / "s.toml").write_text('[flow]\nfile = "x.vtu"\n[particles]\nmaterial = "quartz"\n'
                                     'diameters = [1e-6]\ninjection = { nozzle = 1 }\n')
    with pytest.raises(SceneError, match="injection"):
        load_scene(tmp_path / "s.toml")


def test_trajectories_sampled_and_consistent(tmp_path, stagnation_flow):
    """trajectories.h5 / .vtp at the scene's interval; slicing the run at the sample times does not change
    the fates."""
    d = [0.9e-6, 2e-6]
    pts = [(0.9, y, 0.05) for y in (-1e-3, 1e-3)]
    text = scene_text(stagnation_flow, STAG_BOUNDARIES, d, pts, 'model = "stick"', STAG_MU, count=2)
    plain = run_text(tmp_path, text, "plain.toml")
    sampled = run_text(tmp_path, text.replace("picture = false",
                                              "picture = false\ntrajectories = true\ntrajectory_interval = 0.5"),
                       "traj.toml")
    assert sampled.summary["fates"] == plain.summary["fates"]
    import h5py
    import pyvista as pv

    with h5py.File(sampled.output_dir / "trajectories.h5") as f:
        pid, t = f["trajectories/particle"][()], f["trajectories/time"][()]
    assert set(pid) == set(range(4))
    for p in range(4):
        tp = t[pid == p]
        assert (np.diff(tp) >= 0).all() and tp[0] == 0.0 and len(tp) > 3
    lines = pv.read(sampled.output_dir / "trajectories.vtp")
    assert lines.n_lines == 4


@pytest.mark.parametrize("model", ["critical_velocity", "osu", "restitution", "specular", "dem_surrogate"])
def test_comparison_wall_models_in_a_scene(tmp_path, stagnation_flow, model):
    """The comparison models plug in as wall models by name, like the DEM."""
    wall = f'model = "{model}"\nmaterial = "alumina"' + ('\nyield_stress = 1e8' if model == "osu" else "")
    if model == "dem_surrogate":
        wall += "\nsurrogate_resolution = [3, 6, 4, 2]\nintegrator = \"verlet\"\nfdt = 2e-3"
    pts = [(0.9, y, 0.05) for y in (-1e-3, 1e-3)]
    res = run_text(tmp_path, scene_text(stagnation_flow, STAG_BOUNDARIES, [2e-6], pts, wall, STAG_MU, count=2))
    assert res.summary["impacts"] > 0 and res.summary["fates"]["lost"] == 0
    assert np.isfinite(res.impacts["cor_n"]).all()


def test_rebound_spin_is_carried_into_flight(tmp_path, stagnation_flow):
    """With magnus on, the DEM's rebound spin becomes the particle's spin: the next impact of the same
    particle arrives with the spin the previous one left (decayed by the rotational drag, same axis)."""
    d = [3e-6]
    pts = [(0.9, 0.02, 0.05)]
    wall = 'model = "dem"\nmaterial = "alumina"\nwork_of_adhesion = 0.0'
    text = scene_text(stagnation_flow, STAG_BOUNDARIES, d, pts, wall, STAG_MU, count=1)
    text = text.replace("slip_correction = false", "slip_correction = false\nmagnus = true")
    imp = run_text(tmp_path, text).impacts
    first = np.flatnonzero(imp["particle"] == 0)
    assert len(first) >= 2, "expected repeated bounces"
    out0, in1 = imp["spin_out"][first[0]], imp["spin_in"][first[1]]
    assert np.linalg.norm(out0) > 0
    assert np.dot(out0, in1) > 0 and np.linalg.norm(in1) <= np.linalg.norm(out0) * (1 + 1e-12)
