"""Temperature-dependent properties (docs/physics.md, "Temperature-dependent properties"): tables in T in the
materials library, ImpactModel.at, per-impact temperatures in impact_batch, errors, the hot_ard material."""

import csv
import json
import math

import numpy as np
import pytest

from bouncestick import ImpactModel, InputError, load_library
from bouncestick.materials import Table
from bouncestick.models import from_names as comparison_model
from bouncestick_cli import main

T_NODES = [300.0, 800.0, 1400.0]


def table(values, temps=T_NODES) -> str:
    return f"{{ temperature = {list(temps)!r}, value = {list(values)!r} }}"


# Every kind of value as a table: particle E, nu, G, yield stress; wall E; pair Gamma, friction, e0.
TABLES = f"""
[materials.grain]
youngs_modulus = {table([70e9, 40e9, 2e9])}
poisson_ratio = {table([0.17, 0.2, 0.25])}
shear_modulus = {table([30e9, 16e9, 0.8e9])}
yield_stress = {table([2e9, 1e9, 3e7])}
density = 2600.0

[materials.plate]
youngs_modulus = {table([200e9, 180e9, 120e9])}
poisson_ratio = 0.3
yield_stress = 9e8

[pairs."grain/plate"]
work_of_adhesion = {table([0.3, 0.6, 1.2])}
friction = {table([0.2, 0.3, 0.5])}
e0 = {table([0.95, 0.9, 0.6])}
"""


def constant_file(tmp_path, tp, tw, tc):
    """The same materials with every table replaced by its np.interp value at tp, tw (materials), tc (pair)."""
    def at(values, t):
        return repr(float(np.interp(t, T_NODES, values)))
    text = f"""
[materials.grain]
youngs_modulus = {at([70e9, 40e9, 2e9], tp)}
poisson_ratio = {at([0.17, 0.2, 0.25], tp)}
shear_modulus = {at([30e9, 16e9, 0.8e9], tp)}
yield_stress = {at([2e9, 1e9, 3e7], tp)}
density = 2600.0

[materials.plate]
youngs_modulus = {at([200e9, 180e9, 120e9], tw)}
poisson_ratio = 0.3
yield_stress = 9e8

[pairs."grain/plate"]
work_of_adhesion = {at([0.3, 0.6, 1.2], tc)}
friction = {at([0.2, 0.3, 0.5], tc)}
e0 = {at([0.95, 0.9, 0.6], tc)}
"""
    f = tmp_path / f"const_{tp}_{tw}_{tc}.toml"
    f.write_text(text)
    return f


@pytest.fixture(scope="module")
def tables_file(tmp_path_factory):
    f = tmp_path_factory.mktemp("materials") / "tables.toml"
    f.write_text(TABLES)
    return f


@pytest.fixture(scope="module")
def tabulated(tables_file):
    return ImpactModel.from_names("grain", "plate", tables_file)


IMPACTS = [(5e-6, 2.0, 90.0), (5e-6, 30.0, 35.0), (2e-5, 80.0, 60.0)]


# -------------------------------------------------------------------------- tables = the constant model
@pytest.mark.parametrize("tp, tw", [(800.0, 1400.0), (300.0, 300.0), (1400.0, 800.0),  # nodes
                                    (550.0, 1000.0), (1234.5, 321.0)])                  # between nodes
def test_table_equals_the_constant_model_bit_for_bit(tmp_path, tabulated, tp, tw):
    tc = 0.5 * (tp + tw)  # the pair's tables are evaluated at the contact temperature, the mean
    const = ImpactModel.from_names("grain", "plate", constant_file(tmp_path, tp, tw, tc))
    assert not const.temperature_dependent and tabulated.temperature_dependent
    assert np.array_equal(tabulated.at(tp, tw).pair_vector(), const.pair_vector())
    for d, v, a in IMPACTS:
        got = tabulated.impact(d, v, a, temperature=tp, wall_temperature=tw).as_dict()
        assert got == const.impact(d, v, a).as_dict()


def test_at_node_is_the_node_value(tabulated):
    hot = tabulated.at(800.0, 1400.0)
    assert hot.particle.youngs_modulus == 40e9 and hot.wall.youngs_modulus == 120e9
    assert hot.pair.e0 == float(np.interp(1100.0, T_NODES, [0.95, 0.9, 0.6]))
    assert hot.yield_stress == 9e8  # the lower of 1e9 (grain at 800 K) and 9e8 (plate)
    assert tabulated.at(1400.0, 800.0).yield_stress == 3e7


def test_contact_temperature_overrides_the_mean(tmp_path, tabulated):
    const = ImpactModel.from_names("grain", "plate", constant_file(tmp_path, 1000.0, 600.0, 1000.0))
    m = tabulated.at(1000.0, 600.0, contact_temperature=1000.0)  # e.g. the particle's, as Singh & Tafti
    assert np.array_equal(m.pair_vector(), const.pair_vector())


# -------------------------------------------------------------------------- batch = single impacts
def test_batch_with_per_impact_temperatures_equals_single_impacts(tabulated):
    rng = np.random.default_rng(7)
    n = 24
    d, v, a = rng.uniform(2e-6, 2e-5, n), np.exp(rng.uniform(np.log(0.02), np.log(80.0), n)), rng.uniform(10.0, 90.0, n)
    tp, tw = rng.uniform(300.0, 1400.0, n), rng.uniform(300.0, 1400.0, n)
    tp[:3] = T_NODES  # nodes too
    res = tabulated.impact_batch(d, v, a, 0.0, temperature=tp, wall_temperature=tw)
    assert res["stuck"].any() and not res["stuck"].all()
    for i in range(n):
        one = tabulated.impact(d[i], v[i], a[i], temperature=tp[i], wall_temperature=tw[i]).as_dict()
        for k, value in one.items():
            assert res[k][i] == value, (i, k)


def test_batch_temperatures_broadcast(tabulated):
    """One wall temperature for all impacts (a number) and per-impact particle temperatures."""
    tp = np.array([400.0, 900.0, 1300.0])
    res = tabulated.impact_batch(5e-6, 20.0, 90.0, temperature=tp, wall_temperature=1000.0)
    for i, t in enumerate(tp):
        assert res["cor_n"][i] == tabulated.impact(5e-6, 20.0, 90.0, temperature=t, wall_temperature=1000.0).cor_n


def test_model_without_tables_ignores_temperatures(nh4):
    plain = nh4.impact_batch([2.58e-6, 4.9e-6], 5.0, 90.0)
    hot = nh4.impact_batch([2.58e-6, 4.9e-6], 5.0, 90.0, temperature=[300.0, 1500.0], wall_temperature=900.0)
    for k in ("cor_n", "steps", "contact_time"):
        assert np.array_equal(plain[k], hot[k])
    assert nh4.at(1000.0, 300.0) is nh4
    assert nh4.impact(4.9e-6, 5.0, 90.0, temperature=1e3).as_dict() == nh4.impact(4.9e-6, 5.0, 90.0).as_dict()


def test_yield_stress_override_replaces_the_yield_table(tables_file):
    m = ImpactModel.from_names("grain", "plate", tables_file, yield_stress=5e8)
    assert m.at(1400.0, 300.0).yield_stress == 5e8
    assert "yield_stress" not in m._tables_in_use()["particle"]


def test_tables_of_families_switched_off_are_not_needed(tmp_path):
    f = tmp_path / "m.toml"
    f.write_text('[materials.g]\nyoungs_modulus = 70e9\npoisson_ratio = 0.17\ndensity = 2600.0\n'
                 '[materials.w]\nyoungs_modulus = 200e9\npoisson_ratio = 0.3\n'
                 f'[pairs."g/w"]\nwork_of_adhesion = 0.3\nfriction = 0.3\ne0 = {table([0.9, 0.8, 0.5])}\n')
    m = ImpactModel.from_names("g", "w", f, without="viscoelasticity")
    assert not m.temperature_dependent
    m.impact(5e-6, 5.0, 90.0)
    with pytest.raises(InputError, match="both temperatures"):
        ImpactModel.from_names("g", "w", f).impact(5e-6, 5.0, 90.0, temperature=500.0)


# -------------------------------------------------------------------------- errors: one line, naming things
def one_line(exc_info) -> str:
    msg = str(exc_info.value)
    assert "\n" not in msg
    return msg


def test_model_with_tables_needs_temperatures(tabulated):
    with pytest.raises(InputError) as exc:
        tabulated.impact(5e-6, 5.0, 90.0)
    msg = one_line(exc)
    assert "grain" in msg and "youngs_modulus" in msg and "--temperature" in msg and "--wall-temperature" in msg
    with pytest.raises(InputError, match="wall temperature"):
        tabulated.impact_batch(5e-6, 5.0, 90.0, temperature=500.0)
    with pytest.raises(InputError, match="particle temperature"):
        tabulated.at(wall_temperature=500.0)


@pytest.mark.parametrize("tp, tw, needles", [
    (1500.0, 500.0, ["material 'grain'", "youngs_modulus", "300-1400 K", "particle temperature 1500.0 K"]),
    (500.0, 250.0, ["material 'plate'", "youngs_modulus", "300-1400 K", "wall temperature 250.0 K"]),
])
def test_temperature_outside_the_table(tabulated, tp, tw, needles):
    for call in (lambda: tabulated.at(tp, tw),
                 lambda: tabulated.impact_batch([5e-6, 5e-6], 5.0, 90.0, temperature=[600.0, tp], wall_temperature=tw)):
        with pytest.raises(InputError) as exc:
            call()
        msg = one_line(exc)
        assert all(n in msg for n in needles), msg


@pytest.mark.parametrize("value, needles", [
    ("{ temperature = [300.0, 300.0, 400.0], value = [1e9, 2e9, 3e9] }",
     ["bad.toml", "[materials.sand].youngs_modulus", "strictly increasing", "[300, 300, 400]"]),
    ("{ temperature = [500.0, 400.0], value = [1e9, 2e9] }",
     ["[materials.sand].youngs_modulus", "strictly increasing"]),
    ("{ temperature = [300.0, 400.0], value = [1e9] }", ["youngs_modulus", "same length"]),
    ("{ temperature = [300.0], value = [1e9] }", ["youngs_modulus", "at least two nodes"]),
    ("{ temperature = [300.0, 400.0] }", ["youngs_modulus", "missing 'value'"]),
    ("{ temperature = [300.0, 400.0], value = [1e9, 2e9], unit = 'K' }", ["youngs_modulus", "unknown key"]),
    ("{ temperature = [300.0, 400.0], value = [1e9, -2e9] }", ["youngs_modulus at 400 K", "> 0"]),
    ("{ temperature = [-1.0, 400.0], value = [1e9, 2e9] }", ["youngs_modulus.temperature", "> 0 K"]),
    ("{ temperature = [300.0, 400.0], value = [1e9, inf] }", ["youngs_modulus.value", "finite"]),
    ("{ temperature = [300.0, 400.0], value = [1e9, nan] }", ["youngs_modulus.value[1]", "nan"]),
])
def test_bad_table_is_one_line_naming_file_material_key(tmp_path, value, needles):
    f = tmp_path / "bad.toml"
    f.write_text(f"[materials.sand]\nyoungs_modulus = {value}\npoisson_ratio = 0.17\ndensity = 2650.0\n")
    with pytest.raises(InputError) as exc:
        load_library(f)
    msg = one_line(exc)
    assert all(n in msg for n in needles), msg


def test_pair_table_errors_name_the_pair(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('[pairs."quartz/alumina"]\ne0 = { temperature = [300.0, 900.0], value = [0.9, 1.5] }\n')
    with pytest.raises(InputError) as exc:
        load_library(f)
    msg = one_line(exc)
    assert 'pairs."quartz/alumina"' in msg and "e0 at 900 K" in msg and "(0, 1]" in msg


def test_density_must_stay_constant(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text("[materials.sand]\nyoungs_modulus = 70e9\npoisson_ratio = 0.17\n"
                 "density = { temperature = [300.0, 900.0], value = [2650.0, 2600.0] }\n")
    with pytest.raises(InputError) as exc:
        load_library(f)
    msg = one_line(exc)
    assert "[materials.sand].density" in msg and "one number" in msg


def test_table_is_not_a_number():
    """Code that takes constants (the comparison models) gets a clear error, not a TypeError."""
    t = Table((300.0, 400.0), (1.0, 2.0), "material 'x'", "yield_stress")
    with pytest.raises(InputError, match="depends on temperature"):
        min(t, 1.0)
    with pytest.raises(InputError, match="material 'hot_ard': youngs_modulus depends on temperature"):
        comparison_model("osu", "hot_ard", "alumina")


@pytest.mark.parametrize("name, value", [("temperature", -5.0), ("wall_temperature", math.nan),
                                         ("contact_temperature", math.inf)])
def test_bad_temperature_values(tabulated, name, value):
    with pytest.raises(InputError, match=f"{name} must be"):
        tabulated.impact_batch(5e-6, 5.0, 90.0, **{"temperature": 500.0, "wall_temperature": 500.0, name: value})


# -------------------------------------------------------------------------- CLI
HOT = ["--particle", "hot_ard", "--wall", "alumina", "--diameter", "5e-6", "--speed", "10", "--angle", "90"]


@pytest.mark.parametrize("extra, needles", [
    ([], ["hot_ard", "--temperature"]),
    (["--temperature", "1700"], ["youngs_modulus", "293-1600 K", "1700"]),
    (["--temperature", "-3"], ["temperature", "> 0 K"]),
])
def test_cli_temperature_errors_exit_2(capsys, extra, needles):
    assert main(["impact", *HOT, *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert all(n in err for n in needles), err


def test_cli_bad_table_exit_2(tmp_path, capsys):
    f = tmp_path / "bad.toml"
    f.write_text("[materials.sand]\nyoungs_modulus = { temperature = [400.0, 300.0], value = [1e9, 2e9] }\n"
                 "poisson_ratio = 0.17\ndensity = 2650.0\n")
    assert main(["impact", "--particle", "sand", *HOT[2:], "--materials", str(f), "--temperature", "350"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "bad.toml" in err and "sand" in err and "youngs_modulus" in err


def test_cli_impact_and_sweep_with_temperatures(tmp_path, capsys):
    model = ImpactModel.from_names("hot_ard", "alumina")
    assert main(["impact", *HOT, "--temperature", "1450", "--wall-temperature", "1200", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert got["cor_n"] == model.impact(5e-6, 10.0, 90.0, temperature=1450.0, wall_temperature=1200.0).cor_n
    out = tmp_path / "s.csv"
    args = ["sweep", *HOT[:6], "--speed", "5,50", "--angle", "90", "--temperature", "1200,1400,1500",
            "--wall-temperature", "1100", "--output", str(out)]
    assert main(args) == 0
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 6 and {"temperature", "wall_temperature"} <= set(rows[0])
    for r in rows:
        one = model.impact(5e-6, float(r["speed"]), 90.0, temperature=float(r["temperature"]),
                           wall_temperature=float(r["wall_temperature"]))
        assert float(r["cor_n"]) == one.cor_n


# -------------------------------------------------------------------------- the hot-dust material
def sticking_velocity(model, diameter, temperatures, wall_temperature=1200.0, lo=0.05, hi=2000.0, iters=30):
    """Normal-impact sticking velocity per temperature (bisection in log V, all temperatures in one batch)."""
    t = np.asarray(temperatures, float)
    lo, hi = np.full(t.shape, lo), np.full(t.shape, hi)
    for _ in range(iters):
        mid = np.sqrt(lo * hi)
        stuck = model.impact_batch(diameter, mid, 90.0, temperature=t, wall_temperature=wall_temperature)["stuck"]
        lo, hi = np.where(stuck, mid, lo), np.where(stuck, hi, mid)
    return np.sqrt(lo * hi)


def test_hot_ard_sticking_velocity_rises_with_temperature():
    model = ImpactModel.from_names("hot_ard", "alumina")
    nodes = np.array(model.particle.youngs_modulus.temperature)
    v = sticking_velocity(model, 5e-6, nodes)
    assert np.all(np.diff(v) >= -1e-6 * v[1:])               # monotone over the whole table
    soft = nodes >= 1100.0
    assert np.all(np.diff(v[soft]) > 0)                        # and rising where the dust softens
    assert v[0] == pytest.approx(v[1], rel=1e-6)              # 293-1100 K: constant properties
    assert v[-1] > 100 * v[0]
    # the properties are the source's: Singh & Tafti's E(T) at a node, sigma_y / E constant
    hot = model.at(1400.0, 1200.0)
    assert hot.particle.youngs_modulus == pytest.approx(3e20 * math.exp(-0.02 * 1400.0), rel=5e-3)
    assert hot.particle.yield_stress / hot.particle.youngs_modulus == pytest.approx(4e9 / 70e9, rel=5e-3)


@pytest.mark.slow
def test_hot_dust_case(tmp_path):
    """cases/hot_dust/run.py: capture rises with particle temperature (about 25 s)."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "cases" / "hot_dust" / "run.py"
    spec = importlib.util.spec_from_file_location("hot_dust_case", path)
    case = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(case)
    out = case.main(["--outdir", str(tmp_path)])
    cap = np.array(list(out["capture_5um"].values()))
    assert np.all(np.diff(cap) >= 0) and cap[0] == 0 and cap[-1] == 1
    assert {p.name for p in tmp_path.iterdir()} >= {"hot_dust_capture.png", "sticking_velocity.csv",
                                                     "capture_fraction.csv"}
