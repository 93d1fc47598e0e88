"""Periodic pairs in a scene: the OpenFOAM pipeCyclic tutorial's case folder (cyclicAMI sides, nothing in the
scene) and its foamToVTK export ([boundaries] periodic with the axis); the scene errors."""

import json
from pathlib import Path

import numpy as np
import pytest

from coupling.run import run_scene
from coupling.scene import SceneError, load_scene

CASE = Path(__file__).resolve().parents[1] / "data" / "openfoam_pipecyclic"
NOTE = "periodic 'side1' -> 'side2': rotation by -90 deg about the axis (1, 0, 0) through (0, 0, 0) m"


def scene(tmp_path, flow, boundaries, output=""):
    path = tmp_path / "scene.toml"
    path.write_text(f"""
[flow]
file = "{flow}"
density = 1000.0
viscosity = 1.0e-3
[boundaries]
{boundaries}
[particles]
material = "quartz"
diameters = [50e-6, 500e-6]
count = 20
injection = {{ patch = "inlet" }}
[physics]
slip_correction = false
[wall]
model = "stick"
[numerics]
max_time = 60.0
[output]
directory = "{tmp_path / 'out'}"
picture = false
{output}
""")
    return path


@pytest.mark.parametrize("source", ["case", "vtk"])
def test_pipecyclic_scene(tmp_path, source):
    """Both ways of reading the tutorial join side1 and side2 with the same transform, which the run notes; every
    particle ends stuck on the wall or escaped at the outlet (none lost, none at the sides); boundary.vtp
    types the sides as periodic (code 4)."""
    import pyvista as pv

    base = 'walls = ["walls"]\noutlets = ["outlet"]\ninlets = ["inlet"]\n'
    if source == "case":
        flow = CASE
    else:
        flow = CASE / "VTK" / "openfoam_pipecyclic_241.vtm"
        base += 'periodic = [{ patches = ["side1", "side2"], rotation_axis = [1, 0, 0] }]\n'
    res = run_scene(load_scene(scene(tmp_path, flow, base)), progress=None)
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert NOTE in s["notes"]
    assert s["fates"]["lost"] == 0 and s["fates"]["active"] == 0
    assert s["fates"]["stuck"] + s["fates"]["escaped"] == s["injected"] == 40
    for side in ("side1", "side2"):
        assert s["per_patch"][side] == {"impacts": 0, "stuck": 0, "escaped": 0}
    assert s["per_patch"]["walls"]["stuck"] == s["fates"]["stuck"]
    boundary = pv.read(tmp_path / "out" / "boundary.vtp")
    names = list(res.summary["per_patch"])
    assert list(boundary.field_data["patch_types"]) == ["wall", "inlet", "outlet", "symmetry", "periodic"]
    for side in ("side1", "side2"):
        kind = boundary.cell_data["patch_type"][boundary.cell_data["patch"] == names.index(side)]
        assert len(kind) and set(kind) == {4}


@pytest.mark.parametrize("boundaries, words", [
    ('walls = ["walls", "side1"]\noutlets = ["outlet"]\ninlets = ["inlet"]\nperiodic = [["side1", "side2"]]',
     "listed in both"),
    ('walls = ["walls"]\noutlets = ["outlet"]\ninlets = ["inlet"]\nperiodic = [["side1", "nowhere"]]',
     "patch 'nowhere' does not exist"),
    ('walls = ["walls"]\noutlets = ["outlet"]\ninlets = ["inlet"]\nperiodic = [{ patches = ["side1", "side2"], '
     'axis = [1, 0, 0] }]', "unknown keys ['axis']"),
    ('walls = ["walls"]\noutlets = ["outlet"]\ninlets = ["inlet"]\nperiodic = [["side1"]]',
     "two different patch names"),
])
def test_periodic_scene_errors(tmp_path, boundaries, words):
    with pytest.raises(SceneError, match=None) as err:
        sc = load_scene(scene(tmp_path, CASE, boundaries))
        run_scene(sc, progress=None)
    assert words in str(err.value)


def test_trajectories_break_at_the_periodic_seam(tmp_path):
    """trajectories.vtp draws no chord across the sector where a particle went through the periodic sides: every
    segment turns by less than 45 degrees about the axis (a chord from side2 back to side1 would turn by ~90), and
    some lines are broken (more polylines than particles)."""
    import pyvista as pv

    base = 'walls = ["walls"]\noutlets = ["outlet"]\ninlets = ["inlet"]\n'
    out = "trajectories = true\ntrajectory_interval = 0.05"
    run_scene(load_scene(scene(tmp_path, CASE, base, out)), progress=None)
    lines = pv.read(tmp_path / "out" / "trajectories.vtp")
    conn = lines.lines
    n_lines, i, turn = 0, 0, []
    while i < len(conn):
        k = conn[i]
        ids = conn[i + 1:i + 1 + k]
        turn.append(np.abs(np.diff(np.arctan2(lines.points[ids, 1], lines.points[ids, 2]))))
        n_lines += 1
        i += k + 1
    turn = np.concatenate(turn)
    assert len(turn) > 1000 and np.degrees(turn.max()) < 45.0
    assert n_lines > len(np.unique(lines.point_data["particle"]))
