"""Streaming runs and --resume: the result does not depend on the chunk size; a run killed (SIGKILL) while
tracking, while merging chunks into impacts.h5 or while writing its files leaves the previous complete results
in place, and --resume then gives exactly the uninterrupted run's result; Ctrl-C keeps the checkpoint."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
import pyvista as pv

from .conftest import channel_scene, sigint_as_on_a_terminal

# three diameter classes of 10: three injection blocks, three chunks of --chunk-size 10
SCENE = channel_scene(diameters="[20e-6, 30e-6, 40e-6]", count=10, max_time=0.3).replace(
    'model = "stick"', 'model = "restitution"\ne_n = 0.6\ne_t = 0.9')
VOLATILE = ("wall_time_s", "phase_times_s", "wall_model_impacts_per_s", "chunks")  # chunks: asserted where it matters


def run(scene, out, *extra, kill_at=None):
    env = {**os.environ, "BOUNCESTICK_KILL_AT": kill_at or ""}
    cmd = [sys.executable, "-m", "bouncestick_cli", "run", str(scene), "--output", str(out), "--quiet",
           "--chunk-size", "10", *extra]
    return subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300,
                          preexec_fn=sigint_as_on_a_terminal)


def result(out):
    """Everything a run leaves that must be reproducible: impacts.h5 datasets, the map's arrays, the summary."""
    with h5py.File(out / "impacts.h5") as f:
        impacts = {k: f["impacts"][k][()] for k in f["impacts"]}
    dep = pv.read(out / "deposition.vtp")
    summary = {k: v for k, v in json.loads((out / "summary.json").read_text()).items() if k not in VOLATILE}
    return impacts, {k: np.asarray(dep.cell_data[k]) for k in dep.cell_data}, summary


def assert_same(a, b):
    (ia, da, sa), (ib, db, sb) = a, b
    assert ia.keys() == ib.keys() and da.keys() == db.keys()
    for k in ia:
        assert np.array_equal(ia[k], ib[k], equal_nan=True), k
    for k in da:
        assert np.array_equal(da[k], db[k], equal_nan=True), k
    assert sa == sb


def products(out):
    return {p.name: p.read_bytes() for p in out.iterdir() if p.is_file() and not p.name.startswith(".")}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("resume")
    scene = tmp / "s.toml"
    scene.write_text(SCENE)
    r = run(scene, tmp / "ref")
    assert r.returncode == 0, r.stderr
    ref = result(tmp / "ref")
    assert json.loads((tmp / "ref" / "summary.json").read_text())["chunks"] == 3 and ref[2]["impacts"] > 30
    r = run(scene, tmp / "previous", "--count", "4")  # another complete run, to be overwritten
    assert r.returncode == 0, r.stderr
    return scene, ref, tmp / "previous"


@pytest.mark.parametrize("point", ["chunk-2", "merged-1", pytest.param("writing", marks=pytest.mark.slow),
                                   pytest.param("written", marks=pytest.mark.slow)])
def test_sigkill_then_resume_gives_the_uninterrupted_result(reference, tmp_path, point):
    """Killed during tracking (2 of 3 chunks checkpointed), while chunk 1 is being appended to impacts.h5,
    while the run writes its files (deposition.vtp written), after it wrote them (before the move); the last
    two, one run each from a fresh start, are slow: the default suite covers them in the test below."""
    scene, ref, previous = reference
    out = tmp_path / "out"
    shutil.copytree(previous, out)
    before = products(out)
    r = run(scene, out, kill_at=point)
    assert r.returncode == -9, r.stderr
    assert products(out) == before  # the previous complete results, byte for byte: never a mix
    assert (out / ".incomplete-run" / "checkpoint" / "chunk-000000.npz").is_file()
    r = run(scene, out, "--resume")
    assert r.returncode == 0, r.stderr
    assert_same(result(out), ref)
    assert not (out / ".incomplete-run").exists()


def test_killed_while_writing_and_after_writing_then_resumed(reference, tmp_path):
    """The default suite's variant of the thorough test above for the writing points, in one directory: a run
    killed while it writes its files (deposition.vtp written, the rest not), its --resume killed again after
    every file is written (before the move), and a last --resume: until that one completes the directory holds
    the previous complete results byte for byte, then exactly the uninterrupted run's."""
    scene, ref, previous = reference
    out = tmp_path / "out"
    shutil.copytree(previous, out)
    before = products(out)
    checkpoint = out / ".incomplete-run" / "checkpoint"
    for point, extra in (("writing", ()), ("written", ("--resume",))):
        r = run(scene, out, *extra, kill_at=point)
        assert r.returncode == -9, (point, r.stderr)
        assert products(out) == before, point
        assert sorted(p.name for p in checkpoint.glob("chunk-*")) == [f"chunk-{k:06d}.npz" for k in range(3)]
    r = run(scene, out, "--resume")
    assert r.returncode == 0, r.stderr
    assert_same(result(out), ref)
    assert products(out) != before and not (out / ".incomplete-run").exists()


def test_kill_hook_is_honoured_only_under_pytest(monkeypatch):
    """BOUNCESTICK_KILL_AT outside a test (no PYTEST_CURRENT_TEST) kills nothing; under pytest it signals
    (SIGINT here, so that this process survives it as KeyboardInterrupt)."""
    from coupling.outputs import _die_here_for_tests

    monkeypatch.setenv("BOUNCESTICK_KILL_AT", "somewhere:INT")
    # Ctrl-C's handler even where pytest was started with SIGINT ignored (a background job: conftest)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            _die_here_for_tests("somewhere")
            time.sleep(1)  # the signal is delivered between bytecodes: well before this ends
    finally:
        signal.signal(signal.SIGINT, previous)
    _die_here_for_tests("elsewhere")  # another point: nothing
    monkeypatch.delenv("PYTEST_CURRENT_TEST")
    _die_here_for_tests("somewhere")
    time.sleep(0.1)


def test_ctrl_c_keeps_the_checkpoint_and_resume_continues(reference, tmp_path):
    scene, ref, _ = reference
    out = tmp_path / "out"
    r = run(scene, out, kill_at="chunk-1:INT")
    assert r.returncode == 130 and "--resume" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (out / "summary.json").exists()
    assert sorted(p.name for p in (out / ".incomplete-run" / "checkpoint").glob("chunk-*")) == ["chunk-000000.npz"]
    r = subprocess.run([sys.executable, "-m", "bouncestick_cli", "run", str(scene), "--output", str(out),
                        "--chunk-size", "10", "--resume"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "resuming: 1 of 3 chunks are checkpointed" in r.stderr
    assert_same(result(out), ref)


def test_resume_of_another_run_is_refused_and_a_fresh_run_discards_the_checkpoint(reference, tmp_path):
    scene, ref, _ = reference
    out = tmp_path / "out"
    assert run(scene, out, kill_at="chunk-1").returncode == -9
    r = run(scene, out, "--resume", "--seed", "9")
    assert r.returncode == 2 and "another run (different seed)" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert (out / ".incomplete-run" / "checkpoint" / "chunk-000000.npz").is_file()  # refused: kept as it was
    assert run(scene, out).returncode == 0  # without --resume: from the beginning
    assert_same(result(out), ref)


def test_result_does_not_depend_on_the_chunk_size(tmp_path, monkeypatch):
    """Blocks of 4 particles (monkeypatched): chunks of one block, of five, of the whole cloud, in-process."""
    import coupling.injection as injection
    from coupling.run import run_scene
    from coupling.scene import load_scene

    monkeypatch.setattr(injection, "BLOCK", 4)
    text = SCENE.replace("[output]\npicture = false", "[output]\npicture = false\ntrajectories = true\n"
                         "trajectory_particles = 2")
    (tmp_path / "t.toml").write_text(text)
    sc = load_scene(tmp_path / "t.toml")
    runs = [run_scene(sc, output_dir=tmp_path / f"c{c}", chunk_size=c, progress=None) for c in (4, 20, 1000)]
    assert [r.summary["chunks"] for r in runs] == [9, 2, 1]  # per class blocks of 4, 4, 2
    results = [result(r.output_dir) for r in runs]
    for other in results[1:]:
        assert_same(results[0], other)
    trajs = []
    for r in runs:
        with h5py.File(r.output_dir / "trajectories.h5") as f:
            trajs.append({k: f["trajectories"][k][()] for k in f["trajectories"]})
    assert set(trajs[0]["particle"].tolist()) == {0, 1, 10, 11, 20, 21}  # the first 2 of each class
    for t in trajs[1:]:
        assert all(np.array_equal(trajs[0][k], t[k]) for k in t)
    assert np.array_equal(runs[0].track.fate, runs[2].track.fate)
    assert np.array_equal(runs[0].track.position, runs[2].track.position)
