"""A tracker's per-tet records carry the flow's barycentric frames; the flow then reads them from there
(FlowField.share_frames) instead of keeping a second copy: location, interpolation, tracking and the cache
entry must not change."""

from __future__ import annotations

import numpy as np
import pytest

from tracking import Tracker, meshgen

from .conftest import flow_from


def test_one_copy_of_the_frames_and_nothing_changes(tmp_path, monkeypatch):
    monkeypatch.setenv("BOUNCESTICK_CACHE_DIR", str(tmp_path))
    flow = flow_from(meshgen.box((6, 5, 4), jitter=0.05, seed=2), lambda p: np.c_[1.0 + p[:, 1], 0.2 * p[:, 0],
                                                                                   0.0 * p[:, 2]])
    rng = np.random.default_rng(3)
    X = rng.uniform(0.05, 0.95, (300, 3))
    frames = flow.F.copy()
    tet, U = flow.locate(X), flow.velocity_at(X)
    kinds = dict.fromkeys(flow.patch_names, "symmetry") | {"-x": "inlet", "+x": "outlet"}
    runs = []
    for _ in range(2):  # the second tracker builds its records from the shared frames
        tr = Tracker(flow, patch_types=kinds, slip_correction=False)
        assert flow.F is tr.rec and np.array_equal(flow.F[:, :12], frames)
        runs.append(tr.run(X, np.full(len(X), 20e-6), 2650.0, max_time=0.05))
        assert np.array_equal(flow.locate(X), tet) and np.array_equal(flow.velocity_at(X), U)
    a, b = runs
    assert np.array_equal(a.position, b.position) and np.array_equal(a.fate, b.fate)
    arrays, _ = flow._prepared()
    assert arrays["ff_F"].shape == frames.shape and np.array_equal(arrays["ff_F"], frames)


def test_records_of_another_mesh_are_refused():
    flow = flow_from(meshgen.box((3, 3, 3), seed=1), lambda p: np.ones_like(p))
    with pytest.raises(ValueError, match="do not begin with this flow's frames"):
        flow.share_frames(np.zeros((flow.F.shape[0], 32)))
