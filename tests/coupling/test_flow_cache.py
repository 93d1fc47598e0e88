"""The [flow] cache key: the scene switch of the prepared-mesh cache (tracking/cache.py), as --no-cache."""

import pytest

from coupling.run import load_flow
from coupling.scene import SceneError, load_scene

from .conftest import channel_scene


def scene_with(tmp_path, line=None):
    text = channel_scene()
    if line is not None:
        text = text.replace("viscosity = 1.8e-5\n", f"viscosity = 1.8e-5\n{line}\n", 1)
    path = tmp_path / "scene.toml"
    path.write_text(text)
    return load_scene(path)


def test_flow_cache_key(tmp_path, monkeypatch):
    monkeypatch.setenv("BOUNCESTICK_CACHE_DIR", str(tmp_path / "cache"))
    assert scene_with(tmp_path).flow["cache"] is True  # the default
    assert load_flow(scene_with(tmp_path, "cache = false")).cache_info["cache"] == "off"
    assert not (tmp_path / "cache").exists()
    assert load_flow(scene_with(tmp_path)).cache_info["cache"] == "miss"
    assert load_flow(scene_with(tmp_path, "cache = true")).cache_info["cache"] == "hit"
    monkeypatch.setenv("BOUNCESTICK_CACHE", "0")  # the environment still turns it off
    assert load_flow(scene_with(tmp_path, "cache = true")).cache_info["cache"] == "off"


def test_flow_cache_key_must_be_a_bool(tmp_path):
    with pytest.raises(SceneError, match=r"\[flow\] cache"):
        scene_with(tmp_path, 'cache = "yes"')


def test_tests_use_a_private_cache(private_mesh_cache):
    """tests/conftest.py: cache entries of the test session go to its own folder, not the user's cache."""
    from pathlib import Path

    from tracking.cache import cache_dir

    assert cache_dir() == Path(private_mesh_cache) and "bouncestick-test-cache-" in private_mesh_cache


def test_command_ends_without_teardown_and_loses_nothing(tmp_path):
    """The bouncestick command leaves with os._exit after a run (coupling/cli.py): its printed table, its exit
    status and every result file are there, as with the normal exit."""
    import json
    import os
    import subprocess
    import sys

    scene = tmp_path / "scene.toml"
    scene.write_text(channel_scene(count=5))
    outs = {}
    for fast in ("1", "0"):
        out = tmp_path / f"out{fast}"
        env = dict(os.environ, BOUNCESTICK_FAST_EXIT=fast)
        p = subprocess.run([sys.executable, "-m", "bouncestick_cli", "run", str(scene), "--output", str(out),
                            "--quiet"], capture_output=True, text=True, env=env, timeout=600)
        assert p.returncode == 0, p.stderr
        assert "injected" in p.stdout and p.stdout.rstrip().endswith(f"results in {out}")
        assert {"summary.json", "impacts.h5", "deposition.vtp", "boundary.vtp"} <= {f.name for f in out.iterdir()}
        outs[fast] = json.loads((out / "summary.json").read_text())["fates"]
    assert outs["1"] == outs["0"]


def test_profile_prints_a_start_up_breakdown(tmp_path, capsys, monkeypatch):
    """bouncestick run --profile: one line per step of the run on stderr (the cache miss, then the hit), the
    same results as without it, and the timers removed afterwards (the scene: the OpenFOAM channel case folder)."""
    import json

    import coupling.run as R
    import tracking.push as K
    from bouncestick_cli import main

    monkeypatch.setenv("BOUNCESTICK_CACHE_DIR", str(tmp_path / "cache"))  # a miss first, whatever ran before
    scene = tmp_path / "scene.toml"
    scene.write_text(channel_scene(count=5))
    push, track = K.push, R._run_in_process
    fates = []
    for expect in ("miss", "hit"):
        assert main(["run", str(scene), "--output", str(tmp_path / expect), "--quiet", "--profile"]) == 0
        err = capsys.readouterr().err
        assert f"start-up breakdown (seconds; flow cache: {expect})" in err
        steps = {line.rsplit(None, 1)[0].strip(): float(line.rsplit(None, 1)[1]) for line in err.splitlines()
                 if line.startswith("  ")}
        for step in ("imports (process start to command)", "scene: read and check", "flow (total)",
                     "tracker set-up", "tracking (total)", "tracking: push", "outputs: write files", "run (total)"):
            assert steps[step] >= 0.0, step
        assert steps["tracking: push"] <= steps["tracking (total)"] <= steps["run (total)"]
        assert ("flow: read + prepare" in steps) == (expect == "miss")
        if expect == "miss":  # the OpenFOAM case's read (pyvista's reader) is timed apart from the preparation
            assert 0.0 < steps["flow: read files"] <= steps["flow: read + prepare"]
        assert ("flow: cache: load the entry" in steps) == (expect == "hit")
        fates.append(json.loads((tmp_path / expect / "summary.json").read_text())["fates"])
    assert fates[0] == fates[1]
    assert K.push is push and R._run_in_process is track  # the timers are gone
