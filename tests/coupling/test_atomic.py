"""Atomic outputs: a run killed at any point (SIGKILL during tracking, after writing its files, while moving
them in) leaves the directory with the previous complete results or the new complete ones, never a mix; a
second run into a directory in use is refused; Ctrl-C stops with one line and exit 130."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from coupling.outputs import recover

from .conftest import channel_scene, sigint_as_on_a_terminal

ROOT = Path(__file__).resolve().parents[2]

SCENE = channel_scene(diameters="[30e-6]", count=20, max_time=0.3)


def run(scene, out, *extra, kill_at=None):
    env = {**os.environ, "BOUNCESTICK_KILL_AT": kill_at or ""}
    cmd = [sys.executable, "-m", "bouncestick_cli", "run", str(scene), "--output", str(out), "--quiet", *extra]
    return subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300,
                          preexec_fn=sigint_as_on_a_terminal)


def products(out: Path) -> dict:
    return {p.name: p.read_bytes() for p in out.iterdir() if p.is_file() and not p.name.startswith(".")}


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("atomic")
    scene = tmp / "s.toml"
    scene.write_text(SCENE)
    out = tmp / "out"
    r = run(scene, out)
    assert r.returncode == 0, r.stderr
    return scene, out, products(out)


@pytest.mark.parametrize("point", ["tracking", "written"])
def test_killed_before_the_move_keeps_the_previous_results(first_run, point):
    scene, out, _ = first_run
    before = products(out)  # whatever complete run is there now
    assert json.loads(before["summary.json"])["completed"] is True
    r = run(scene, out, "--count", "7", kill_at=point)
    assert r.returncode == -9
    assert products(out) == before  # byte for byte: the previous complete run
    r = run(scene, out, "--count", "7")  # the killed run's lock is stale: a new run may start
    assert r.returncode == 0, r.stderr
    assert json.loads((out / "summary.json").read_text())["injected"] == 7


def test_killed_while_moving_in_is_rolled_forward(first_run):
    scene, out, _ = first_run
    before = products(out)
    r = run(scene, out, "--count", "9", kill_at="commit")
    assert r.returncode == -9
    assert (out / ".commit").is_file()
    assert recover(out)  # what the next run or `show` does first
    after = products(out)
    assert json.loads(after["summary.json"])["injected"] == 9
    assert set(after) == set(before) and not (out / ".commit").exists()
    assert not any(p.name.startswith(".incomplete-") and any(p.iterdir()) for p in out.iterdir() if p.is_dir())


def test_directory_in_use_is_refused_and_ctrl_c_exits_130(first_run, tmp_path):
    scene, out, _ = first_run
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / ".lock").write_text(str(os.getpid()))  # a live process holds it
    r = run(scene, busy)
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and "in use by another run" in r.stderr
    r = run(scene, tmp_path / "int", kill_at="tracking:INT")
    assert r.returncode == 130
    assert r.stderr.strip().splitlines() == [r.stderr.strip()] and "interrupted" in r.stderr
    assert not (tmp_path / "int" / "summary.json").exists()
