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
