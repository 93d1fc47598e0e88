"""Bad input gets one clear line naming the key (or file) and the value, exit status 2, before any tracking,
and no output directory; never a traceback, never a silent NaN (issue 12, part 3).

The CLI cases read stderr at the file-descriptor level (capfd), so that anything VTK or meshio print from C or
Python shows up too.
"""

import json
import math
import re

import meshio
import numpy as np
import pytest

from bouncestick import ImpactModel, InputError
from bouncestick.model import MAX_SPEED, MIN_DIAMETER
from bouncestick_cli import main
from coupling.scene import MAX_PARTICLES, SceneError, load_scene
from tracking import FlowField, Tracker, meshgen
from tracking.errors import FlowFieldError
from tracking.errors import InputError as TrackingInputError

BOUNDARIES = 'walls = ["+x"]\ninlets = ["-x"]\noutlets = ["-y", "+y"]\nsymmetry = ["-z", "+z"]'
PAIR = '[pairs."sphere/alumina"]\nwork_of_adhesion = 0.3\nfriction = 0.3\ne0 = 0.9\n'


@pytest.fixture(scope="module")
def flows(tmp_path_factory):
    """A tiny box flow u = (1, 0, 0) as Gmsh (patches as physical groups) and as VTU, and broken copies."""
    d = tmp_path_factory.mktemp("flows")
    m = meshgen.box((3, 3, 1), lo=(0, 0, 0), hi=(1, 1, 0.1), jitter=0.0)
    tags = m.cell_data["patch"]
    m.cell_data = {"gmsh:physical": tags, "gmsh:geometrical": tags}
    m.point_data["U"] = np.column_stack([np.ones(len(m.points)), np.zeros(len(m.points)), np.zeros(len(m.points))])
    meshio.write(d / "flow.msh", m, file_format="gmsh22", binary=True)
    vol = meshio.Mesh(m.points, [c for c in m.cells if c.dim == 3], point_data={"U": m.point_data["U"]})
    meshio.write(d / "flow.vtu", vol)
    text = (d / "flow.vtu").read_bytes()
    (d / "empty.vtu").write_bytes(b"")
    (d / "truncated.vtu").write_bytes(text[: len(text) // 2])
    (d / "garbage.vtu").write_bytes(b"this is not a VTK file\x00\x01\x02" * 20)
    (d / "garbage.vtk").write_bytes(b"this is not a VTK file\x00\x01\x02" * 20)
    (d / "garbage.msh").write_bytes(b"this is not a mesh\x00\x01\x02" * 20)
    return d


def scene(tmp_path, flow, *, flow_extra="", particles="", physics="", wall='model = "stick"', numerics="",
          materials="youngs_modulus = 70e9\npoisson_ratio = 0.17\ndensity = 1000.0", pair=PAIR,
          boundaries=BOUNDARIES):
    path = tmp_path / "scene.toml"
    path.write_text(f"""
[flow]
file = "{flow}"
viscosity = 1.8e-5
{flow_extra}
[boundaries]
{boundaries}
[particles]
material = "sphere"
diameters = [1e-6]
count = 3
injection = {{ points = [[0.1, 0.5, 0.05]] }}
{particles}
[physics]
drag = "stokes"
{physics}
[wall]
{wall}
[numerics]
max_time = 1.0
{numerics}
[output]
picture = false
[materials.sphere]
{materials}
{pair}
""")
    return path


def one_line(capfd, *needles) -> str:
    """Exactly one line on stderr, nothing on stdout, no traceback, no PosixPath; it contains the needles."""
    out, err = capfd.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    line = lines[0]
    assert out == "", out
    assert "Traceback" not in line and "PosixPath" not in line
    for n in needles:
        assert n in line, (n, line)
    return line


def run_fails(tmp_path, capfd, path, *args, needles=()):
    code = main(["run", str(path), "--quiet", *args])
    line = one_line(capfd, *needles)
    assert code == 2, line
    assert not (tmp_path / "results").exists(), "an output directory was left behind"
    return line


# ---------------------------------------------------------------------- count and seed
@pytest.mark.parametrize("args, needles", [
    (["--count", "0"], ["--count", "got 0", ">= 1"]),
    (["--count", "-5"], ["--count", "got -5"]),
    (["--seed", "-1"], ["--seed", "got -1", ">= 0"]),
    (["--count", str(MAX_PARTICLES + 1)], ["--count", str(MAX_PARTICLES + 1), "1e+07", "memory"]),
])
def test_cli_count_and_seed(tmp_path, capfd, flows, args, needles):
    run_fails(tmp_path, capfd, scene(tmp_path, flows / "flow.msh"), *args, needles=needles)


@pytest.mark.parametrize("line, needles", [
    ("count = 0", ["[particles] count", "got 0"]),
    ("count = -5", ["[particles] count", "got -5"]),
    ("count = 1000000000", ["[particles] count", "1000000000", "1e+07", "memory", "seeds"]),
    ("seed = -1", ["[particles] seed", "got -1"]),
])
def test_scene_count_and_seed(tmp_path, capfd, flows, line, needles):
    path = scene(tmp_path, flows / "flow.msh")
    key = line.split(" =")[0]
    text = re.sub(rf"^{key} = .*$", line, path.read_text(), flags=re.M) if key == "count" else \
        path.read_text().replace("[physics]", f"{line}\n[physics]")
    path.write_text(text)
    run_fails(tmp_path, capfd, path, needles=needles)


def test_count_times_classes_is_bounded_before_any_work(tmp_path, flows):
    """count x classes over the limit, and a log-normal class count over it, fail at load (fast, no memory)."""
    path = scene(tmp_path, flows / "flow.msh")
    path.write_text(path.read_text().replace("diameters = [1e-6]", "diameters = [1e-6, 2e-6, 3e-6]")
                    .replace("count = 3", f"count = {MAX_PARTICLES // 2}"))
    with pytest.raises(SceneError, match=r"\[particles\] count = 5000000 per diameter x 3 diameter classes"):
        load_scene(path)
    path.write_text(path.read_text().replace("diameters = [1e-6, 2e-6, 3e-6]",
                                             "diameters = { median = 5e-6, gsd = 1.5, count = 1000000000 }"))
    with pytest.raises(SceneError, match=r"\[particles.diameters\] count must be an integer in \[1, 1e\+07\]"):
        load_scene(path)


# ---------------------------------------------------------------------- nan and inf
@pytest.mark.parametrize("where, line, needles", [
    ("physics", "gravity = [0, nan, 0]", ["[physics] gravity", "nan", "finite"]),
    ("physics", "gravity = [0, inf, 0]", ["[physics] gravity", "inf", "finite"]),
    ("physics", "mean_free_path = nan", ["[physics] mean_free_path", "nan"]),
    ("numerics", "courant = inf", ["[numerics] courant", "inf"]),
    ("wall", "e_n = nan", ["[wall] e_n", "nan"]),
    ("wall", "e0 = inf", ["[wall] e0", "inf"]),
    ("wall", "friction = -0.1", ["[wall] friction", "-0.1"]),
    ("flow", "density = nan", ["[flow] density", "nan"]),
])
def test_non_finite_scene_values(tmp_path, capfd, flows, where, line, needles):
    path = scene(tmp_path, flows / "flow.msh")
    path.write_text(path.read_text().replace(f"[{where}]\n", f"[{where}]\n{line}\n", 1))
    run_fails(tmp_path, capfd, path, needles=needles)


def test_non_finite_injection_point(tmp_path, flows):
    path = scene(tmp_path, flows / "flow.msh")
    path.write_text(path.read_text().replace("[[0.1, 0.5, 0.05]]", "[[0.1, nan, 0.05]]"))
    with pytest.raises(SceneError, match=r"\[particles\] injection must be finite.*nan"):
        load_scene(path)


def test_tracker_refuses_non_finite_gravity(flows):
    flow = FlowField.from_file(flows / "flow.msh", viscosity=1.8e-5)
    types = {"+x": "wall", "-x": "inlet", "-y": "outlet", "+y": "outlet", "-z": "symmetry", "+z": "symmetry"}
    with pytest.raises(TrackingInputError,
                       match=r"gravity \(m/s2, or None\): three finite numbers, got \[0\.0, nan, 0\.0\]"):
        Tracker(flow, patch_types=types, gravity=[0.0, math.nan, 0.0])
    with pytest.raises(TrackingInputError, match=r"max_steps must be an integer >= 1, got 0"):
        Tracker(flow, patch_types=types, max_steps=0)


# ---------------------------------------------------------------------- [flow] and materials values
@pytest.mark.parametrize("flow_extra, needles", [
    ("density = -1.0", ["[flow] density", "got -1.0", "kg/m3"]),
    ("density = 0", ["[flow] density", "got 0"]),
    ('density = ""', ["[flow] density", "empty"]),
])
def test_flow_density_viscosity_name_the_table(tmp_path, capfd, flows, flow_extra, needles):
    run_fails(tmp_path, capfd, scene(tmp_path, flows / "flow.msh", flow_extra=flow_extra), needles=needles)


def test_flow_viscosity_names_the_table(tmp_path, capfd, flows):
    path = scene(tmp_path, flows / "flow.msh")
    path.write_text(path.read_text().replace("viscosity = 1.8e-5", "viscosity = -2e-5"))
    run_fails(tmp_path, capfd, path, needles=["[flow] viscosity", "got -2e-05", "Pa s"])


@pytest.mark.parametrize("law, needles", [
    ('{ law = "andrade" }', ["[flow] viscosity", "law = one of 'sutherland'"]),
    ('{ law = "sutherland", As = 1.458e-6 }', ["[flow] viscosity", "both As", "Ts (K)"]),
    ('{ law = "sutherland", As = -1.0, Ts = 110.4 }', ["[flow] viscosity", "As must be a number > 0"]),
    ('{ law = "sutherland", mu0 = 1.7e-5 }', ["[flow] viscosity", "unknown key 'mu0'"]),
    ('{ law = "sutherland", temperature = "" }', ["[flow] viscosity", "temperature array"]),
    ('{ law = "sutherland" }', ["[flow] viscosity", "needs As and Ts"]),  # a Gmsh file: no OpenFOAM case
    ('{ law = "sutherland", As = 1.458e-6, Ts = 110.4 }', ["[flow] viscosity: temperature array 'T' not found",
                                                           "flow.msh"]),
])
def test_flow_viscosity_law_errors(tmp_path, capfd, flows, law, needles):
    path = scene(tmp_path, flows / "flow.msh")
    path.write_text(path.read_text().replace("viscosity = 1.8e-5", f"viscosity = {law}"))
    run_fails(tmp_path, capfd, path, needles=needles)


def test_flow_array_name_errors_name_the_array_and_file(tmp_path, capfd, flows):
    path = scene(tmp_path, flows / "flow.msh")
    path.write_text(path.read_text().replace("viscosity = 1.8e-5", 'viscosity = "mu"'))
    run_fails(tmp_path, capfd, path, needles=["viscosity array 'mu' not found", str(flows / "flow.msh")])


def test_particle_density_nan_and_missing(tmp_path, capfd, flows):
    nan = "youngs_modulus = 70e9\npoisson_ratio = 0.17\ndensity = nan"
    line = run_fails(tmp_path, capfd, scene(tmp_path, flows / "flow.msh", materials=nan),
                     needles=["[materials.sphere].density", "got nan"])
    assert "must be given" not in line
    missing = "youngs_modulus = 70e9\npoisson_ratio = 0.17"
    run_fails(tmp_path, capfd, scene(tmp_path, flows / "flow.msh", materials=missing),
              needles=["[particles] material 'sphere' has no density", "[materials.sphere]"])


def test_missing_files_print_str_paths(tmp_path, capfd, flows):
    run_fails(tmp_path, capfd, scene(tmp_path, tmp_path / "nothere.vtu"),
              needles=["flow field file not found", f"'{tmp_path / 'nothere.vtu'}'"])
    path = scene(tmp_path, flows / "flow.msh", flow_extra='patch_files = { plate = "nothere.vtp" }')
    run_fails(tmp_path, capfd, path, needles=["patch file for 'plate' not found", f"'{tmp_path / 'nothere.vtp'}'"])


# ---------------------------------------------------------------------- unreadable files
@pytest.mark.parametrize("name, reason", [
    ("empty.vtu", "the file is empty"),
    ("truncated.vtu", "Error parsing XML"),
    ("garbage.vtu", "Error parsing XML"),
    ("garbage.vtk", "Unrecognized file type"),
    ("garbage.msh", "Couldn't read file"),
])
def test_unreadable_flow_file_is_one_line_without_vtk_spew(tmp_path, capfd, flows, name, reason):
    run_fails(tmp_path, capfd, scene(tmp_path, flows / name),
              needles=[f"cannot read flow field file '{flows / name}'", reason])  # and not a line more


def test_unreadable_flow_file_api(flows):
    with pytest.raises(FlowFieldError, match=r"cannot read flow field file .*truncated\.vtu"):
        FlowField.from_file(flows / "truncated.vtu")


def test_patch_file_that_is_not_a_surface(tmp_path, capfd, flows):
    """A volume mesh given in patch_files used to book the deposit to 'unnamed' and exit 0."""
    path = scene(tmp_path, flows / "flow.msh", flow_extra=f'patch_files = {{ plate = "{flows / "flow.vtu"}" }}',
                 boundaries=BOUNDARIES.replace('walls = ["+x"]', 'walls = ["+x", "plate"]'))
    run_fails(tmp_path, capfd, path, needles=["patch file for 'plate'", f"'{flows / 'flow.vtu'}'", "not a surface",
                                              "volume"])


def test_unreadable_patch_file(tmp_path, capfd, flows):
    path = scene(tmp_path, flows / "flow.msh", flow_extra=f'patch_files = {{ plate = "{flows / "garbage.vtu"}" }}',
                 boundaries=BOUNDARIES.replace('walls = ["+x"]', 'walls = ["+x", "plate"]'))
    run_fails(tmp_path, capfd, path, needles=["cannot read patch file for 'plate'", str(flows / "garbage.vtu")])


# ---------------------------------------------------------------------- the DEM's validity range
IMPACT = ["impact", "--particle", "NH4", "--wall", "molybdenum", "--diameter", "4.9e-6", "--speed", "10",
          "--angle", "90", "--json"]


def impact_args(**changes):
    args = list(IMPACT)
    for flag, value in changes.items():
        args[args.index("--" + flag) + 1] = value
    return args


@pytest.mark.parametrize("flag, value, needles", [
    ("speed", "1e6", ["speed must be <= 10000 m/s", "got 1000000.0", "Validity range"]),
    ("diameter", "1e-12", ["diameter must be >= 1e-08 m", "got 1e-12", "Validity range"]),
])
def test_impact_outside_validity_range_is_refused(capfd, flag, value, needles):
    assert main(impact_args(**{flag: value})) == 2
    one_line(capfd, *needles)


def test_sweep_outside_validity_range_is_refused(tmp_path, capfd):
    args = ["sweep", "--particle", "NH4", "--wall", "molybdenum", "--diameter", "1e-12,5e-6", "--speed", "10",
            "--angle", "90", "--output", str(tmp_path / "s.csv")]
    assert main(args) == 2
    one_line(capfd, "diameter", "1e-12")
    assert not (tmp_path / "s.csv").exists()


def test_impact_in_warning_range_returns_result_with_warning(capfd):
    """Past the peak-overlap limit (soft NH4 at 2000 m/s): a result, an explicit JSON warning, one stderr line."""
    assert main(impact_args(speed="2000")) == 0
    out, err = capfd.readouterr()
    d = json.loads(out)
    assert d["warning"] and "peak overlap" in d["warning"] and "speed 2e+03 m/s > 1000 m/s" in d["warning"]
    assert d["max_overlap"] > 0.5 * 4.9e-6
    assert len(err.strip().splitlines()) == 1 and err.startswith("bouncestick: warning: ")
    assert main(impact_args()) == 0
    out, err = capfd.readouterr()
    assert json.loads(out)["warning"] is None and err == ""


def test_impact_batch_counts_instead_of_raising():
    """The scene path (PluginWall -> impact_batch on every hit) must not crash on an out-of-range impact."""
    m = ImpactModel.from_names("NH4", "molybdenum")
    res = m.impact_batch([1e-12, 4.9e-6, 4.9e-6, 4.9e-6], [10.0, 10.0, 2000.0, 1e6], 90.0)
    assert res["warnings"] == 3
    assert [bool(w) for w in res["warning"]] == [True, False, True, True]
    assert "diameter 1e-12 m < 1e-08 m" in res["warning"][0] and "speed 1e+06 m/s" in res["warning"][3]
    assert np.all(np.isfinite(res["cor_n"]))
    with pytest.raises(InputError, match="speed must be <= 10000 m/s"):
        m.impact_batch([4.9e-6], [1e6], 90.0, strict=True)
    with pytest.raises(InputError, match=r"diameter must be >= 1e-08 m.*got 1e-12"):
        m.impact(1e-12, 10.0, 90.0)
    assert MIN_DIAMETER == 1e-8 and MAX_SPEED == 1e4


# ---------------------------------------------------------------------- pair values nothing uses
BARE = ('[materials.sand]\nyoungs_modulus = 70e9\npoisson_ratio = 0.17\ndensity = 2650\n'
        '[pairs."sand/alumina"]\n')


@pytest.mark.parametrize("pair, without, ok, needles", [
    ("", "adhesion,viscoelasticity,friction", True, []),
    ("work_of_adhesion = 0.3\nfriction = 0.3\n", "viscoelasticity", True, []),
    ("e0 = 0.9\n", "adhesion,friction", True, []),
    ("work_of_adhesion = 0.3\nfriction = 0.3\n", "", False, ["sand/alumina", "no e0", "--e0", "viscoelasticity"]),
    ("", "adhesion", False, ["e0, friction", "friction family"]),
])
def test_pair_values_only_required_when_used(tmp_path, capfd, pair, without, ok, needles):
    f = tmp_path / "m.toml"
    f.write_text(BARE + pair)
    args = ["impact", "--particle", "sand", "--wall", "alumina", "--diameter", "5e-6", "--speed", "10",
            "--angle", "45", "--materials", str(f), "--json"] + (["--without", without] if without else [])
    code = main(args)
    if ok:
        assert code == 0
        assert 0 < json.loads(capfd.readouterr().out)["cor_n"] <= 1
    else:
        assert code == 2
        one_line(capfd, *needles)


def test_pair_missing_from_library_is_fine_when_nothing_uses_it():
    m = ImpactModel.from_names("quartz", "silicon", without="adhesion,viscoelasticity,friction")
    assert m.pair.e0 is None and 0 < m.impact(5e-6, 10.0, 45.0).cor_n <= 1
    with pytest.raises(InputError, match="e0 is not given, and the viscoelasticity family"):
        m.with_(families=m.families | {"viscoelasticity"})
    with pytest.raises(InputError, match="no pair 'quartz/silicon'"):
        ImpactModel.from_names("quartz", "silicon")


def test_scene_pair_without_e0_and_viscoelasticity_off(tmp_path, flows):
    from coupling.run import make_wall_model

    wall = 'model = "dem"\nmaterial = "alumina"\nwithout = ["viscoelasticity"]'
    path = scene(tmp_path, flows / "flow.msh", wall=wall,
                 pair='[pairs."sphere/alumina"]\nwork_of_adhesion = 0.3\nfriction = 0.3\n')
    sc = load_scene(path)
    wall = make_wall_model(sc.wall, sc, "+x")
    assert wall.plugin.pair.e0 is None and "viscoelasticity" not in wall.plugin.families
    sc.wall["without"] = []
    with pytest.raises(InputError, match=r"no e0.*\[wall\] e0.*viscoelasticity family"):
        make_wall_model(sc.wall, sc, "+x")


# ---------------------------------------------------------------------- issue 9: turbulence, temperature, tables
@pytest.fixture(scope="module")
def field_flows(tmp_path_factory):
    """The box flow with turbulence and temperature arrays, good and broken (point data, Gmsh)."""
    d = tmp_path_factory.mktemp("fields")
    m = meshgen.box((3, 3, 1), lo=(0, 0, 0), hi=(1, 1, 0.1), jitter=0.0)
    tags = m.cell_data["patch"]
    m.cell_data = {"gmsh:physical": tags, "gmsh:geometrical": tags}
    n = len(m.points)
    good = {"U": np.column_stack([np.ones(n), np.zeros(n), np.zeros(n)]), "k": np.full(n, 0.1),
            "epsilon": np.full(n, 1.0), "omega": np.full(n, 100.0), "T": np.full(n, 1200.0)}
    for name in ("k", "epsilon", "omega", "T"):
        for label, value in (("neg", -2.5), ("nan", np.nan), ("inf", np.inf)):
            arr = good[name].copy()
            arr[4] = value
            good[f"{name}_{label}"] = arr
    good["T_hot"] = np.where(m.points[:, 0] > 0.5, 1700.0, 1200.0)  # beyond hot_ard's tables (1600 K)
    m.point_data = good
    meshio.write(d / "fields.msh", m, file_format="gmsh22", binary=True)
    return d / "fields.msh"


def field_scene(tmp_path, flow, flow_extra="", physics="", particles="", materials="", wall='model = "stick"'):
    mats = "youngs_modulus = 70e9\npoisson_ratio = 0.17\ndensity = 1000.0\nheat_capacity = 800.0\n" + materials
    return scene(tmp_path, flow, flow_extra=flow_extra, physics=physics, particles=particles, materials=mats,
                 wall=wall)


@pytest.mark.parametrize("flow_extra, physics, needles", [
    ('k = "kk"', 'dispersion = "drw"', ["[flow] k = 'kk'", "no such array"]),
    ('epsilon = "eps"', 'dispersion = "drw"', ["[flow] epsilon = 'eps'", "no such array"]),
    ('omega = "om"', 'dispersion = "crw"', ["[flow] omega = 'om'", "no such array"]),
    ('temperature = "Tg"', "", ["[flow] temperature = 'Tg'", "no such array"]),
])
def test_named_field_missing(tmp_path, capfd, field_flows, flow_extra, physics, needles):
    run_fails(tmp_path, capfd, field_scene(tmp_path, field_flows, flow_extra, physics),
              needles=[*needles, str(field_flows)])


@pytest.mark.parametrize("key, label", [(k, lab) for k in ("k", "epsilon", "omega", "temperature")
                                        for lab in ("neg", "nan", "inf")])
def test_bad_field_values(tmp_path, capfd, field_flows, key, label):
    array = ("T" if key == "temperature" else key) + f"_{label}"
    extra = f'{key} = "{array}"' + ('\nomega = "omega"' if key == "k" else "")
    physics = "" if key == "temperature" else f'dispersion = "{"crw" if key == "omega" else "drw"}"'
    value = {"neg": "-2.5", "nan": "nan", "inf": "inf"}[label]
    run_fails(tmp_path, capfd, field_scene(tmp_path, field_flows, extra, physics),
              needles=[f"[flow] {key} = '{array}' in {field_flows}", f"the first {value} at point 4"])


HOT_ARD_ALUMINA = 'model = "dem"\nmaterial = "alumina"'
TABLE_WALL = ('[materials.tabled_wall]\nyoungs_modulus = { temperature = [300.0, 1000.0], value = [70e9, 50e9] }\n'
              'poisson_ratio = 0.2\ndensity = 3000.0\n[pairs."hot_ard/tabled_wall"]\nwork_of_adhesion = 0.3\n'
              'friction = 0.3\ne0 = 0.9\n')


def hot_ard_scene(tmp_path, flow, flow_extra='temperature = "T"', particles="", wall=HOT_ARD_ALUMINA, extra=""):
    path = field_scene(tmp_path, flow, flow_extra, particles=particles, wall=wall)
    path.write_text(path.read_text().replace('material = "sphere"', 'material = "hot_ard"') + extra)
    return path


@pytest.mark.parametrize("kw, needles", [
    ({"flow_extra": 'temperature = "T_hot"'},
     ["[flow] temperature = 'T_hot' in", "(1200-1700 K)", "1600 K only, got particle temperature 1700"]),
    ({"particles": "temperature = 250.0"},
     ["[particles] temperature = 250 K", "293-1600 K only, got particle temperature 250"]),
    ({"wall": 'model = "dem"\nmaterial = "tabled_wall"\ntemperature = 1100.0', "extra": TABLE_WALL},
     ["[wall] temperature = 1100 K", "'tabled_wall': youngs_modulus is tabulated for 300-1000 K only",
      "got wall temperature 1100"]),
    ({"wall": 'model = "dem"\nmaterial = "tabled_wall"', "extra": TABLE_WALL},
     ["the field's values on patch '+x' (1200-1200 K)", "got wall temperature 1200"]),
    ({"flow_extra": ""}, ["hot_ard/alumina have temperature tables", "give [flow] temperature"]),
])
def test_temperature_outside_a_table_is_refused_before_tracking(tmp_path, capfd, field_flows, kw, needles):
    """The particle's temperature stays between the injection and the gas temperatures: a table that does not
    cover them (or the wall's temperature) could be left at some impact, so the run stops before it starts."""
    run_fails(tmp_path, capfd, hot_ard_scene(tmp_path, field_flows, **kw), needles=needles)


def test_temperature_table_not_increasing_in_a_scene(tmp_path, capfd, field_flows):
    path = field_scene(tmp_path, field_flows, 'temperature = "T"')
    path.write_text(path.read_text().replace(
        "youngs_modulus = 70e9", "youngs_modulus = { temperature = [1000.0, 900.0], value = [70e9, 60e9] }"))
    run_fails(tmp_path, capfd, path, needles=["scene.toml", "[materials.sphere].youngs_modulus.temperature",
                                              "strictly increasing", "[1000, 900]"])


def test_missing_patch_of_a_file_without_patches_points_to_unnamed(tmp_path, capfd, flows):
    """A volume file (or foamToVTK's .vtm, which leaves out OpenFOAM's 'empty' patches) has its uncovered boundary
    faces in the patch 'unnamed': naming the left-out patch says so."""
    run_fails(tmp_path, capfd, scene(tmp_path, flows / "flow.vtu"),
              needles=["[boundaries] walls: patch '+x' does not exist", "patches are ['unnamed']",
                       "leaves out OpenFOAM's 'empty' patches", 'symmetry = ["unnamed"]'])


def test_dispersion_on_a_flow_without_k_epsilon_or_omega_names_all_three(tmp_path, capfd, flows):
    """A one-equation RANS export (Spalart-Allmaras: nuTilda, nut) has none of the random walks' fields."""
    run_fails(tmp_path, capfd, scene(tmp_path, flows / "flow.msh", physics='dispersion = "drw"'),
              needles=["dispersion = 'drw' needs [flow] epsilon or omega", "has neither, nor k ('k')",
                       "two-equation RANS model", "Spalart-Allmaras"])
