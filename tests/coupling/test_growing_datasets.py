"""impacts.h5 and trajectories.h5 grow by whole HDF5 chunks (coupling.chunks._Growing): the values are those
appended, in order, and the process's memory does not grow with the rows written.

Appending each run chunk's few hundred rows straight into a gzip-chunked dataset kept about one HDF5 chunk per
dataset resident for every chunk filled: a 1e7-particle run of the shipped case grew from 311 to 367 MB while it
wrote 324,864 impacts (benchmarks/bench_clouds.py, 2026-12-16). The test writes 17 datasets of the impact
table's shapes, 16x their chunk size, in appends of 650 rows as a run does, and bounds the growth of the
resident memory between the first and the last quarter: before the change it grew ~13 MB per chunk filled.
"""

import re

import h5py
import numpy as np

from coupling.chunks import CHUNK_ROWS, _Growing


def rss_mb() -> float:
    with open("/proc/self/status") as f:
        return int(re.search(r"VmRSS:\s+(\d+) kB", f.read()).group(1)) / 1024


def appends(seed, target, shapes):
    """The appends of the test, regenerated from the seed (holding them would be the memory measured)."""
    rng = np.random.default_rng(seed)
    rows = 0
    while rows < target:
        n = int(rng.integers(1, 1300))  # ~650 rows per run chunk, never chunk-aligned
        yield rows + n, [rng.random((n, *s)) for s in shapes], rng.random(n) < 0.1
        rows += n


def test_growing_datasets_keep_the_values_and_bounded_memory(tmp_path):
    shapes = [(3,)] * 5 + [()] * 11
    target = 16 * CHUNK_ROWS
    marks = []
    with h5py.File(tmp_path / "g.h5", "w", rdcc_nbytes=0) as f:
        g = f.create_group("impacts")
        ds = [_Growing(g, f"d{i}", np.zeros((0, *s)), "m") for i, s in enumerate(shapes)]
        flags = _Growing(g, "stuck", np.zeros(0, bool), "")
        for rows, values, stuck in appends(4, target, shapes):
            for d, v in zip(ds, values, strict=True):
                d.append(v)
                v[:] = -1.0  # the caller reuses its arrays: the appender holds copies
            flags.append(stuck)
            marks.append((rows, rss_mb()))
        assert all(d.held < CHUNK_ROWS for d in ds)
        for d in ds + [flags]:
            d.flush()
    with h5py.File(tmp_path / "g.h5") as f:
        expected = list(appends(4, target, shapes))
        for i in range(len(shapes)):
            stored = f["impacts"][f"d{i}"]
            assert stored.chunks[0] == CHUNK_ROWS and stored.attrs["units"] == "m"
            np.testing.assert_array_equal(stored[()], np.concatenate([e[1][i] for e in expected]))
        np.testing.assert_array_equal(f["impacts"]["stuck"][()], np.concatenate([e[2] for e in expected]))
    first = np.mean([m for r, m in marks if target / 4 <= r < target / 2])
    last = np.mean([m for r, m in marks if r >= 3 * target / 4])
    # ~8 chunks per dataset written between the two quarters: the old appends kept ~0.4-1.2 MB per chunk filled
    assert last - first < 4.0, (first, last)
