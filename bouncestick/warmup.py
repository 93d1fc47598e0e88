"""Compile the DEM's batch kernel in a second process while this one compiles the tracker's.

On a first run after installing (empty numba cache) a run compiles two large kernels one after the other:
the tracker's push and the DEM's batch resolver (about a third of the compile time). Numba compiles under a
global lock, so threads cannot overlap them; a second process can. :func:`start` launches
``python -m bouncestick.warmup``, which calls :func:`compile_dem_kernels` (the same Python entry point as a
run, ``ImpactModel.impact_batch``, so the same argument types and the same cache entry) and exits; numba
writes the entry to its on-disk cache. :func:`wait` is called before this process's first DEM batch: the
kernel is then loaded from the cache instead of compiled. If the second process fails, this one compiles as
it would have anyway.
"""

from __future__ import annotations

import os
import subprocess
import sys

_pending: subprocess.Popen | None = None
TIMEOUT_S = 1800.0


def compile_dem_kernels() -> None:
    """Call the DEM batch entry points once on a tiny batch (any library pair: the types are the same)."""
    from .model import ImpactModel

    model = ImpactModel.from_names("NH4", "molybdenum")
    model.impact_batch([4.9e-6, 10e-6], [10.0, 50.0], [90.0, 30.0], [0.0, 0.0])


def start() -> bool:
    """Compile the DEM kernels in a background process (once per process); True if one was started."""
    global _pending
    if _pending is not None:
        return False
    env = dict(os.environ, NUMBA_NUM_THREADS="1")  # compiling uses one core; the tracker's compile the other
    try:
        _pending = subprocess.Popen([sys.executable, "-m", "bouncestick.warmup"], env=env,
                                    stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL)
    except OSError:
        return False
    return True


def wait() -> None:
    """Before the first DEM call: let the background compile finish (its cache entry is then loaded)."""
    global _pending
    proc, _pending = _pending, None
    if proc is None:
        return
    try:
        proc.wait(timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


if __name__ == "__main__":
    compile_dem_kernels()
