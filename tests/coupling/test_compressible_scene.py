"""A compressible OpenFOAM flow in a scene: the rhoSimpleFoam squareBend tutorial (hot air at ~1000 K, up to
550 m/s) read from its case folder and from its foamToVTK export, with density = "rho" and Sutherland's
viscosity from the case's constant/thermophysicalProperties."""

import json

import pytest

from coupling.run import run_scene
from coupling.scene import load_scene

from .conftest import HOT_BEND as CASE
from .conftest import hot_bend_scene

EXPORT = CASE / "VTK" / "openfoam_squarebendhot_129.vtm"


def scene(tmp_path, flow, viscosity, name):
    path = tmp_path / f"{name}.toml"
    path.write_text(hot_bend_scene(tmp_path / name, flow.as_posix(), viscosity=viscosity))
    return path


def stuck(tmp_path, flow, viscosity, name):
    run_scene(load_scene(scene(tmp_path, flow, viscosity, name)), progress=None)
    s = json.loads((tmp_path / name / "summary.json").read_text())
    f = s["fates"]
    assert f["stuck"] + f["escaped"] + f["active"] + f["lost"] == s["injected"] == 60
    assert f["lost"] == 0
    return s


@pytest.mark.parametrize("source", ["case", "export"])
def test_hot_squarebend_with_the_cases_viscosity(tmp_path, source):
    """Both readers find As and Ts in the case and say so; the 20 um grains all reach the outer wall of the
    bend; at 1-2 um the hot gas's 2.3x higher viscosity (lower Stokes number) puts fewer on the walls than air's
    room-temperature 1.8e-5 Pa s would."""
    flow = CASE if source == "case" else EXPORT
    hot = stuck(tmp_path, flow, '{ law = "sutherland" }', "sutherland")
    note = [n for n in hot["notes"] if n.startswith("viscosity: Sutherland's law")]
    assert len(note) == 1 and "As = 1.4792e-06" in note[0] and "Ts = 116 K" in note[0]
    assert str(CASE / "constant" / "thermophysicalProperties") in note[0]
    cold = stuck(tmp_path, flow, "1.8e-5", "constant")
    per = {name: {round(d["diameter"] * 1e6): d["stuck"] for d in s["per_diameter"]}
           for name, s in (("hot", hot), ("cold", cold))}
    assert per["hot"][20] == per["cold"][20] == 20
    assert per["hot"][1] + per["hot"][2] < per["cold"][1] + per["cold"][2]


def hot_dust(tmp_path, model, name, extra=""):
    """hot_ard (temperature tables) heated in the hot squareBend, on alumina, with the wall model ``model``."""
    text = hot_bend_scene(tmp_path / name, material='"hot_ard"', count=4)
    text = text.replace('model = "stick"', f'model = "{model}"\nmaterial = "alumina"\n{extra}')
    text = text.replace('viscosity = { law = "sutherland" }', 'viscosity = { law = "sutherland" }\ntemperature = "T"\n'
                        'gas_conductivity = 0.067\ngas_heat_capacity = 1142.0')
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return load_scene(path)


def test_a_surrogate_of_a_dem_with_temperature_tables(tmp_path):
    """dem_surrogate on hot_ard in hot gas: the scene's check of the temperature tables reads the DEM behind the
    surrogate (it called the surrogate's missing ``at`` and died with an AttributeError); every particle ends
    in a counted fate."""
    run_scene(hot_dust(tmp_path, "dem_surrogate", "surrogate", "surrogate_resolution = [4, 5, 4, 1]"), progress=None)
    s = json.loads((tmp_path / "surrogate" / "summary.json").read_text())
    f = s["fates"]
    assert f["stuck"] + f["escaped"] + f["active"] + f["lost"] == s["injected"] == 12 and f["lost"] == 0


@pytest.mark.parametrize("model", ["osu", "critical_velocity"])
def test_comparison_models_refuse_temperature_tables_by_name(tmp_path, model):
    from coupling.scene import SceneError

    with pytest.raises(SceneError, match=rf"\[wall\] model = '{model}' evaluates the materials once.*'hot_ard' "
                                         r"has temperature tables \(youngs_modulus, yield_stress\): use model = "
                                         r'"dem"'):
        run_scene(hot_dust(tmp_path, model, model), progress=None)


def test_kinetic_mean_free_path_in_a_scene(tmp_path):
    """[physics] mean_free_path = { law = "kinetic" } on the hot squareBend: the law takes the Sutherland law's
    temperature array and says so, with the range of lambda over the field (880-1020 K at 1.1-2.1 bar: 0.13-0.27 um,
    2-4x room air's 0.068 um); every grain ends in a counted fate; a table with an unknown key is refused by name."""
    from coupling.scene import SceneError

    text = hot_bend_scene(tmp_path / "kinetic", count=6).replace(
        "[wall]", '[physics]\nmean_free_path = { law = "kinetic" }\n[wall]')
    path = tmp_path / "kinetic.toml"
    path.write_text(text)
    run_scene(load_scene(path), progress=None)
    s = json.loads((tmp_path / "kinetic" / "summary.json").read_text())
    f = s["fates"]
    assert f["stuck"] + f["escaped"] + f["active"] + f["lost"] == s["injected"] == 18 and f["lost"] == 0
    (note,) = [n for n in s["notes"] if n.startswith("mean free path: kinetic")]
    assert "temperature array 'T'" in note and "R_s = 287.05 J/kg/K" in note
    lo, hi = (float(x) for x in note.split(": ")[-1].split(" m at")[0].split(".."))
    assert 0.12e-6 < lo < hi < 0.30e-6
    path.write_text(text.replace('{ law = "kinetic" }', '{ law = "kinetic", pressure = "p" }'))
    with pytest.raises(SceneError, match=r"mean_free_path.*unknown key 'pressure' \(known: law, gas_constant, "
                                         r"temperature\)"):
        load_scene(path)
    path.write_text(text.replace('{ law = "kinetic" }', '{ law = "kinetic", temperature = "Tgas" }'))
    with pytest.raises(SceneError, match=r"^\[physics\] mean_free_path: the kinetic law needs the gas temperature: "
                                         r".*'Tgas' not found.*point data \['T', 'U', 'rho'\]"):
        run_scene(load_scene(path), progress=None)
