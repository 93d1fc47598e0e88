"""The Dask engine: a LocalCluster of 2 worker processes gives exactly the in-process result (impacts.h5, the
map, the summary) with another chunk size; a bad --scheduler or missing Dask is one line and exit 2."""

import subprocess
import sys

import pytest

from .conftest import channel_scene
from .test_resume import SCENE, assert_same, result


def test_local_cluster_of_two_gives_the_in_process_result(tmp_path, monkeypatch):
    """Also: each worker built the run's engine once, for all the chunks it tracked."""
    pytest.importorskip("distributed")
    from coupling import distributed
    from coupling.run import run_scene
    from coupling.scene import load_scene

    built = {}
    close = distributed.DaskSession.close

    def count_then_close(self):
        if self.client is not None:
            built.update(self.client.run(distributed.builds))
        close(self)

    monkeypatch.setattr(distributed.DaskSession, "close", count_then_close)
    (tmp_path / "s.toml").write_text(SCENE)
    sc = load_scene(tmp_path / "s.toml")
    here = run_scene(sc, output_dir=tmp_path / "here", chunk_size=30, progress=None)
    dask = run_scene(sc, output_dir=tmp_path / "dask", chunk_size=10, progress=None, scheduler="local:2")
    assert here.summary["chunks"] == 1 and dask.summary["chunks"] == 3
    assert_same(result(here.output_dir), result(dask.output_dir))
    assert dask.summary["impacts"] > 30
    # two workers, three chunks: each worker that tracked chunks built the engine once for all of them (on a
    # loaded machine Dask may give all three to one worker, which the test asserted could not happen)
    assert len(built) == 2 and max(built.values()) == 1


@pytest.mark.parametrize("value, words", [("local:0", "local:N with N >= 1"), ("nowhere", "tcp://HOST:PORT")])
def test_bad_scheduler_is_one_line(tmp_path, value, words):
    (tmp_path / "s.toml").write_text(channel_scene(count=2))
    r = subprocess.run([sys.executable, "-m", "bouncestick_cli", "run", str(tmp_path / "s.toml"), "--output",
                        str(tmp_path / "out"), "--scheduler", value], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and words in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_missing_dask_says_how_to_install(tmp_path):
    (tmp_path / "s.toml").write_text(channel_scene(count=2))
    code = ("import sys; sys.modules['distributed'] = None; from bouncestick_cli import main; "
            f"sys.exit(main(['run', {str(tmp_path / 's.toml')!r}, '--scheduler', 'local:2']))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and 'pip install -e ".[dask]"' in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and not (tmp_path / "results").exists()
