"""A scene names a trained surrogate table: used when it was trained for the scene's pair and settings, a
one-line error (exit 2) when not; out-of-range impacts clamped and counted, or an error."""

import numpy as np
import pytest

from bouncestick import ImpactModel
from bouncestick.surrogate import DEMSurrogate
from bouncestick_cli import main
from coupling.run import run_scene
from coupling.scene import SceneError, load_scene

from .test_scenes import STAG_BOUNDARIES, STAG_MU, scene_text, stagnation_flow  # noqa: F401 (fixture)

WALL = 'model = "dem_surrogate"\nmaterial = "alumina"\nsurrogate_file = "table.h5"'


def write_scene(tmp_path, flow, wall=WALL):
    pts = [(0.9, y, 0.05) for y in (-1e-3, 1e-3)]
    path = tmp_path / "scene.toml"
    path.write_text(scene_text(flow, STAG_BOUNDARIES, [2e-6], pts, wall, STAG_MU, count=2))
    return path


def train_for(path, particle="sphere", wall="alumina", **kw):
    """A small table for the scene's pair (the scene's own materials library)."""
    lib = load_scene(path).library
    model = ImpactModel.from_names(particle, wall, lib)
    ranges = dict(diameter=(1e-6, 4e-6), speed=(0.01, 5.0), angle=(1.0, 90.0))
    ranges.update(kw)
    DEMSurrogate.train(model, n=(3, 5, 4, 1), check=0, **ranges).save(path.parent / "table.h5")


def test_scene_uses_a_trained_table(tmp_path, stagnation_flow):  # noqa: F811
    path = write_scene(tmp_path, stagnation_flow)
    train_for(path)
    res = run_scene(load_scene(path), progress=None)
    assert res.summary["impacts"] > 0 and np.isfinite(res.impacts["cor_n"]).all()
    assert res.summary["impacts_outside_validity_range"] == 0


def test_out_of_range_impacts_are_counted_or_stop_the_run(tmp_path, stagnation_flow, capsys):  # noqa: F811
    path = write_scene(tmp_path, stagnation_flow)
    train_for(path, speed=(3.0, 5.0))  # the impacts here are slower
    res = run_scene(load_scene(path), progress=None)
    assert res.summary["impacts_outside_validity_range"] == res.summary["impacts"] > 0
    (patch, trained), = res.summary["surrogate_trained_ranges"].items()  # what they were clamped into
    assert trained == {"diameter_m": [1e-6, 4e-6], "speed_m/s": [3.0, 5.0], "angle_deg": [1.0, 90.0]}
    assert main(["run", str(path), "--quiet", "--output", str(tmp_path / "clamped")]) == 0
    warn = [ln for ln in capsys.readouterr().err.splitlines() if "warning" in ln]
    n = res.summary["impacts"]
    assert warn == [f"bouncestick: warning: {n} wall impacts were outside a DEM surrogate's trained range (clamped "
                    f"into it and counted; [wall] surrogate_out_of_range); trained for {patch}: diameter 1e-06-4e-06 "
                    "m, speed 3-5 m/s, angle 1-90 deg (impacts.h5 has each impact's speed and angle)"]  # not the DEM's
    path = write_scene(tmp_path, stagnation_flow, WALL + '\nsurrogate_out_of_range = "error"')
    assert main(["run", str(path), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "outside the trained range" in err[0]


def test_a_table_of_another_pair_or_setting_is_one_line_exit_2(tmp_path, stagnation_flow, capsys):  # noqa: F811
    path = write_scene(tmp_path, stagnation_flow)
    train_for(path, particle="NH4", wall="molybdenum")
    assert main(["run", str(path), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "trained for NH4/molybdenum" in err[0] and "sphere/alumina" in err[0]
    path = write_scene(tmp_path, stagnation_flow, WALL + "\nwork_of_adhesion = 0.2")
    train_for(path)  # trained with the library's 0.3
    assert main(["run", str(path), "--quiet"]) == 2
    assert "work_of_adhesion: 0.3 in the file, 0.2 expected" in capsys.readouterr().err


def test_surrogate_file_needs_the_surrogate_model(tmp_path, stagnation_flow):  # noqa: F811
    path = write_scene(tmp_path, stagnation_flow, WALL.replace('"dem_surrogate"', '"dem"'))
    with pytest.raises(SceneError, match="surrogate_file applies to model"):
        load_scene(path)
    path = write_scene(tmp_path, stagnation_flow, WALL + '\nsurrogate_out_of_range = "ignore"')
    with pytest.raises(SceneError, match="surrogate_out_of_range"):
        load_scene(path)


@pytest.mark.parametrize("magnus", [False, True])
def test_a_trained_table_has_a_spin_axis_only_where_particles_spin(tmp_path, stagnation_flow, magnus):  # noqa: F811
    """The particles carry spin only with [physics] magnus = true: without it the table trained at start-up
    is spin-free (a spin axis would only cost evaluation time), whatever the resolution's spin count."""
    from coupling.run import make_wall_model

    path = write_scene(tmp_path, stagnation_flow, 'model = "dem_surrogate"\nmaterial = "alumina"\n'
                                                  'surrogate_resolution = [2, 3, 2, 3]')
    if magnus:
        path.write_text(path.read_text().replace("slip_correction = false", "slip_correction = false\nmagnus = true"))
    scene = load_scene(path)
    assert scene.physics["magnus"] is magnus
    wall = make_wall_model(scene.wall, scene, "wall", max_speed=5.0)
    assert isinstance(wall.plugin, DEMSurrogate)
    assert ("spin_ratio" in wall.plugin.axes) is magnus


def test_the_counted_range_is_named_by_the_wall_models():
    """DEM walls count impacts outside the DEM's validity range, surrogate walls impacts clamped into their
    trained range: the run's warning names the one the scene's walls use (both where they mix)."""
    from coupling.cli import _counted_range

    assert _counted_range({"model": "dem", "patches": {}}).startswith("the DEM's validity range (docs/physics.md")
    assert _counted_range({"model": "dem_surrogate", "patches": {}}).startswith("a DEM surrogate's trained range")
    mixed = _counted_range({"model": "dem", "patches": {"blade": {"model": "dem_surrogate"}}})
    assert "the DEM's validity range" in mixed and "a DEM surrogate's trained range" in mixed
