"""Test-suite wide settings."""

import os
import shutil
import tempfile

import pytest

# numba's kernels in this process and its subprocesses, not an ahead-of-time module a `bouncestick compile` left in
# the user's cache (read at the first import of bouncestick.jit, during collection: before any fixture).
# tests/test_aot.py runs that module in subprocesses of its own.
os.environ.setdefault("BOUNCESTICK_KERNELS", "jit")


@pytest.fixture(scope="session", autouse=True)
def private_mesh_cache():
    """Prepared-mesh cache entries (tracking/cache.py) go to a folder of this test session, removed at its end,
    never to the user's cache ($XDG_CACHE_HOME/bouncestick). Subprocesses inherit it through the environment."""
    folder = tempfile.mkdtemp(prefix="bouncestick-test-cache-")
    old = os.environ.get("BOUNCESTICK_CACHE_DIR")
    os.environ["BOUNCESTICK_CACHE_DIR"] = folder
    yield folder
    if old is None:
        os.environ.pop("BOUNCESTICK_CACHE_DIR", None)
    else:
        os.environ["BOUNCESTICK_CACHE_DIR"] = old
    shutil.rmtree(folder, ignore_errors=True)
