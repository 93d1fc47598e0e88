"""``njit``, ``prange`` and ``intrinsic`` for every kernel of the project: numba's, or the ahead-of-time module's.

Every kernel module imports these three from here, not from numba.  Which kernels a process runs is decided once,
at the first import (``BOUNCESTICK_KERNELS``):

* ``auto`` (default): the ahead-of-time module that ``bouncestick compile`` built for this code and machine
  (:mod:`bouncestick.aot`) if there is one, and numba is then not imported at all; else numba, as before;
* ``jit``: numba (its JIT and on-disk cache), whatever is built;
* ``aot``: the module, or an error saying how to build it.

In numba's mode ``njit`` *is* ``numba.njit`` (the option ``split``, which names the arguments a parallel kernel's
iterations run over, is dropped), so the kernels, their cache and their speed are numba's.

>>> square = njit(error_model="numpy", split=("x",))(lambda x: x * x)
>>> square(3.0)
9.0
"""

from __future__ import annotations

import os

from .errors import InputError

_CHOICES = ("auto", "jit", "aot")
_choice = os.environ.get("BOUNCESTICK_KERNELS", "auto").strip().lower() or "auto"
if _choice not in _CHOICES:
    raise InputError(f"BOUNCESTICK_KERNELS = {_choice!r}: use one of {', '.join(_CHOICES)}")

_module = None
if _choice != "jit":
    from . import aot

    _module = aot.find()
    if _module is None and _choice == "aot":
        raise InputError("BOUNCESTICK_KERNELS = 'aot', but no ahead-of-time kernels are built for this code on this "
                         f"machine (in {aot.kernel_folder()}): run `bouncestick compile`")

#: "aot" when the kernels are the ahead-of-time module's, "jit" when they are numba's
MODE = "aot" if _module is not None else "jit"

if MODE == "jit":
    import numba

    prange = numba.prange
else:
    prange = range  # kernels never run as Python here; numba_njit() restores numba's prange for a fallback


def numba_njit(func, options: dict):
    """numba's ``njit(**options)(func)``."""
    import numba

    g = func.__globals__
    if g.get("prange") is range:  # a module of the ahead-of-time mode, compiling a fallback with numba
        g["prange"] = numba.prange
    return numba.njit(**options)(func)


def njit(*args, **options):
    """``numba.njit`` with one more option, ``split``: the names of the arguments (arrays over the iterations of a
    parallel kernel, e.g. the particles) that the ahead-of-time module's threads divide between them."""
    split = tuple(options.pop("split", ()))

    def wrap(func):
        if MODE == "jit":
            return numba_njit(func, options)
        from .aot import Kernel

        return Kernel(func, options, split, _module)

    if args and callable(args[0]) and len(args) == 1:
        return wrap(args[0])
    if args:
        raise TypeError("njit: give options by name (signatures are not used in this project)")
    return wrap


def intrinsic(func):
    """``numba.extending.intrinsic`` (built when first needed in the ahead-of-time mode)."""
    if MODE == "jit":
        from numba.core.extending import intrinsic as numba_intrinsic

        return numba_intrinsic(func)
    from .aot import LazyIntrinsic

    return LazyIntrinsic(func)


def set_num_threads(n: int) -> None:
    """Threads for the parallel kernels (numba's ``set_num_threads``; at most :func:`max_threads`)."""
    if MODE == "jit":
        import numba

        numba.set_num_threads(max(1, min(int(n), numba.config.NUMBA_NUM_THREADS)))
    else:
        import sys

        from . import aot

        aot.set_threads(n)
        if "numba" in sys.modules:  # numba's kernels of the calls the module lacks
            import numba

            numba.set_num_threads(aot.get_threads())


def get_num_threads() -> int:
    if MODE == "jit":
        import numba

        return numba.get_num_threads()
    from . import aot

    return aot.get_threads()


def max_threads() -> int:
    """numba's ``NUMBA_NUM_THREADS``: the most threads a parallel kernel may use."""
    if MODE == "jit":
        import numba

        return numba.config.NUMBA_NUM_THREADS
    from . import aot

    return aot.default_threads()


def missed() -> list[str]:
    """The kernels this process called with argument types the ahead-of-time module lacks, which numba ran (its
    import, and its compile where its cache has them not): empty in numba's mode."""
    if MODE == "jit":
        return []
    from . import aot

    return sorted(aot.MISSED)
