"""Start numba's CPU target without its BLAS/LAPACK bindings, for commands whose kernels use none.

Numba builds its CPU target (the lowering registries) at the first compile or the first load of a cached
kernel. While doing so it imports ``scipy.linalg.cython_blas`` to find BLAS for ``np.dot`` and
``np.linalg`` inside kernels (numba/np/arraymath.py, ``_check_blas``): 0.3-0.4 s and ~18 MB of a run's
start-up (measured with ``python -X importtime`` and VmRSS), although no kernel of this project calls BLAS
(the linear algebra in tracking/ and coupling/ is numpy's, outside kernels). :func:`start_without_blas`
builds the target with that import answered "not installed", then lets scipy be imported normally again;
only numba's own flag stays off, so a kernel that did call ``np.dot`` would fail to compile with numba's
message "scipy 0.16+ is required for linear algebra". Set ``BOUNCESTICK_NUMBA_BLAS=1`` to skip this.

Loading a cached kernel needs none of those registries: numba's ``Cache.load_overload`` builds the whole target
anyway (``target_context.refresh()``, 0.4-0.5 s of a warm run's 2 s on the OpenFOAM benchmark's 2 000 parcels),
although rebuilding a cached kernel only unpickles its object code and links it against the NRT.
:func:`load_cached_kernels_without_target` makes the load initialise the NRT alone; a kernel that is not in the
cache still compiles as before, because numba's compiler refreshes both contexts itself
(``CompilerBase.__init__``).
"""

from __future__ import annotations

import os
import sys

_BLOCKED = ("scipy.linalg.cython_blas", "scipy.linalg.cython_lapack")


def start_without_blas() -> bool:
    """Build numba's CPU target now, without importing scipy's BLAS; True if this call built it that way
    (False: already built, scipy.linalg already imported, or BOUNCESTICK_NUMBA_BLAS=1)."""
    if os.environ.get("BOUNCESTICK_NUMBA_BLAS", "") not in ("", "0"):
        return False
    if "numba.np.arraymath" in sys.modules or "scipy.linalg" in sys.modules:
        return False  # the target exists, or BLAS is loaded anyway: nothing to save
    saved = {name: sys.modules.get(name) for name in _BLOCKED}
    for name in _BLOCKED:
        sys.modules[name] = None  # "import scipy.linalg.cython_blas" raises ImportError
    try:
        from numba.core.registry import cpu_target

        cpu_target.target_context.refresh()  # installs the lowering registries: imports numba.np.arraymath
    finally:
        for name, module in saved.items():
            if module is None:
                sys.modules.pop(name, None)
            else:
                sys.modules[name] = module
        for name in ("scipy.linalg", "scipy"):  # a half-imported package would hide the real one
            if name in sys.modules and getattr(sys.modules[name], "__spec__", None) is None:
                sys.modules.pop(name, None)
    return True


def load_cached_kernels_without_target() -> bool:
    """From now on, load numba's cached kernels without building its CPU target's registries (see above); True
    if installed (False: numba's cache lacks the internals this relies on, written against numba 0.68, and its
    own loader stays; a load that fails this way falls back to that loader too)."""
    from numba.core import caching

    cache = caching.Cache
    if getattr(cache.load_overload, "_without_target", False):
        return True
    if not (hasattr(cache, "_load_overload") and hasattr(cache, "_guard_against_spurious_io_errors")):
        return False
    try:
        from numba.core.runtime import rtsys
    except ImportError:
        return False

    original = cache.load_overload

    def load_overload(self, sig, target_context):
        try:
            rtsys.initialize(target_context)  # the NRT: the kernels allocate arrays (idempotent)
            with self._guard_against_spurious_io_errors():
                return self._load_overload(sig, target_context)
        except Exception:  # a numba whose cached kernels need more of the target: its own path, target and all
            return original(self, sig, target_context)

    load_overload._without_target = True
    load_overload.__doc__ = cache.load_overload.__doc__
    cache.load_overload = load_overload
    return True
