"""bouncestick.warmup: the background process that compiles the DEM batch kernel on a first run."""

from __future__ import annotations

import numpy as np

from bouncestick import ImpactModel, warmup


def test_the_background_process_runs_the_batch_entry_point_and_wait_reaps_it(monkeypatch):
    started = []
    real_popen = warmup.subprocess.Popen

    def popen(cmd, **kw):
        started.append(cmd)
        return real_popen(cmd, **kw)

    monkeypatch.setattr(warmup.subprocess, "Popen", popen)
    monkeypatch.setattr(warmup, "_pending", None)
    assert warmup.start() and not warmup.start()  # once per process
    proc = warmup._pending
    assert started[0][1:] == ["-m", "bouncestick.warmup"]
    warmup.wait()
    assert proc.returncode == 0 and warmup._pending is None  # the entry point ran without error
    warmup.wait()  # nothing pending: returns at once


def test_a_batch_waits_for_the_background_compile(monkeypatch):
    calls = []
    monkeypatch.setattr(warmup, "wait", lambda: calls.append("wait"))
    r = ImpactModel.from_names("NH4", "molybdenum").impact_batch([4.9e-6], [10.0], [90.0])
    assert calls == ["wait"] and np.isfinite(r["cor_n"][0])
