"""The ahead-of-time kernel module: the project's numba kernels as one compiled extension, loaded without numba.

Why: a run's start-up was bound by ``import numba`` (0.25-0.6 s, host dependent) and the load of its cached kernels
(0.1 s), more than a run of 2 000 parcels tracks. ``bouncestick compile`` (the README's install command) records the
argument types with which a run calls each kernel from Python and compiles those kernels, with numba's own compiler
(``numba.pycc``), into one extension module in the cache folder (:func:`kernel_folder`: ``$BOUNCESTICK_KERNEL_DIR``,
else the cache folder's ``kernels/``). A later process whose sources, numba, numpy, Python and CPU are those the
module was built from (:func:`source_key`) imports the module instead of numba: each ``@njit`` function is then a
:class:`Kernel`, which calls the compiled export for its argument types.

The same machine code as numba's JIT: the same compiler, flags (``error_model``, ``fastmath``, ...) and host CPU; a
kernel that numba runs in parallel (``prange``) is compiled serial and run on threads by :class:`Kernel`, over
pieces of the arrays named in its ``split`` option (the iterations are independent: the results are the same bit for
bit, tests/test_aot.py). Argument types the module was not built for (another scene's physics, an array of another
layout) fall back to numba's JIT for that call, loaded from numba's cache: correct, but with numba's import. Safe to
delete; rebuilt by ``bouncestick compile``; never stale (the key covers every source file).
``BOUNCESTICK_KERNELS=jit`` ignores the module, ``=aot`` requires it.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.machinery
import importlib.util
import inspect
import itertools
import os
import pickle
import platform
import sys
import threading
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
#: the packages whose sources make up the kernels (and every constant they read)
KERNEL_PACKAGES = ("bouncestick", "tracking", "coupling")
FORMAT = 1  # of the manifest


def cache_root() -> Path:
    """``$BOUNCESTICK_CACHE_DIR``, else ``$XDG_CACHE_HOME/bouncestick`` (default ``~/.cache/bouncestick``)."""
    if os.environ.get("BOUNCESTICK_CACHE_DIR"):
        return Path(os.environ["BOUNCESTICK_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "bouncestick"


def kernel_folder() -> Path:
    """``$BOUNCESTICK_KERNEL_DIR``, else the cache folder's ``kernels/``."""
    if os.environ.get("BOUNCESTICK_KERNEL_DIR"):
        return Path(os.environ["BOUNCESTICK_KERNEL_DIR"])
    return cache_root() / "kernels"


def _package_version_file(name: str) -> bytes:
    """The text of a package's _version.py (its version, found without importing the package)."""
    spec = importlib.util.find_spec(name)
    if spec is None or not spec.origin:
        return b"missing"
    path = Path(spec.origin).parent / "_version.py"
    try:
        return path.read_bytes()
    except OSError:
        return str(spec.origin).encode()


def _cpu() -> bytes:
    """The host CPU's model and feature flags (the module is compiled for this CPU)."""
    try:
        with open("/proc/cpuinfo", "rb") as f:
            lines = [ln for ln in f.read().split(b"\n") if ln.startswith((b"model name", b"flags"))]
        return b"\n".join(sorted(set(lines)))
    except OSError:
        return (platform.processor() or platform.machine()).encode()


def source_key(root: Path = ROOT) -> str:
    """sha256 of every source file of the kernel packages, numba's, llvmlite's and numpy's versions, Python's
    version and the CPU: a module built under another key is never loaded."""
    h = hashlib.sha256(f"format {FORMAT}\n{sys.version}\n{np.__version__}\n".encode())
    h.update(_package_version_file("numba"))
    h.update(_package_version_file("llvmlite"))
    h.update(_cpu())
    for package in KERNEL_PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            h.update(str(path.relative_to(root)).encode())
            h.update(path.read_bytes())
    return h.hexdigest()


def module_name(key: str) -> str:
    return f"bs_kernels_{key[:20]}"


def manifest_path(key: str, folder: Path | None = None) -> Path:
    return (kernel_folder() if folder is None else folder) / f"{module_name(key)}.manifest"


class Module:
    """A built module: its exports by kernel (``"module:qualname"``) and argument-type key."""

    def __init__(self, manifest: dict, folder: Path):
        self.key = manifest["key"]
        self.exports_by_kernel = manifest["kernels"]
        self.path = folder / manifest["file"]
        self._ext = None
        self._lock = threading.Lock()

    def extension(self):
        with self._lock:
            if self._ext is None:
                name = self.path.name.split(".")[0]  # the build's name: PyInit_<name>
                loader = importlib.machinery.ExtensionFileLoader(name, str(self.path))
                spec = importlib.util.spec_from_file_location(name, str(self.path), loader=loader)
                ext = importlib.util.module_from_spec(spec)
                loader.exec_module(ext)
                self._ext = ext
            return self._ext


def find(key: str | None = None, folder: Path | None = None) -> Module | None:
    """The module built for this code and machine, or None."""
    key = source_key() if key is None else key
    path = manifest_path(key, folder)
    try:
        with open(path, "rb") as f:
            manifest = pickle.load(f)
    except (OSError, EOFError, pickle.UnpicklingError):
        return None
    if manifest.get("format") != FORMAT or manifest.get("key") != key:
        return None
    if not (path.parent / manifest["file"]).is_file():
        return None
    return Module(manifest, path.parent)


# --- argument types, as numba's typeof sees them, without numba --------------------------------------------------

def value_key(v):
    """What numba's ``typeof`` would make of v, as plain tuples and strings (None: a type this module never
    exports, so the call goes to numba). tests/test_aot.py checks it against :func:`type_key` of ``typeof(v)``."""
    if isinstance(v, np.ndarray):
        f = v.flags
        layout = "C" if f.c_contiguous else ("F" if f.f_contiguous else "A")
        return ("a", v.dtype.str, v.ndim, layout, bool(f.writeable), bool(f.aligned))
    t = type(v)
    if t is bool or t is np.bool_:
        return "|b1"
    if t is float:
        return "<f8"
    if t is int:
        return "<i8" if -(2**63) <= v < 2**63 else None
    if t is tuple:
        return ("t",) + tuple(value_key(x) for x in v)
    if v is None:
        return "none"
    if isinstance(v, np.generic) and v.dtype.kind in "biufc":
        return v.dtype.str
    return None


def type_key(t):
    """:func:`value_key` of a numba type (at build time, where numba is imported); ValueError if not exported."""
    from numba.core import types
    from numba.np import numpy_support

    if isinstance(t, types.Array):
        return ("a", numpy_support.as_dtype(t.dtype).str, t.ndim, t.layout, bool(t.mutable), bool(t.aligned))
    if isinstance(t, types.Boolean):
        return "|b1"
    if isinstance(t, (types.Integer, types.Float, types.Complex)):
        return numpy_support.as_dtype(t).str
    if isinstance(t, types.BaseTuple):
        return ("t",) + tuple(type_key(x) for x in t)
    if isinstance(t, types.NoneType):
        return "none"
    raise ValueError(f"argument type {t} is not exported ahead of time")


# --- threads for the kernels numba runs in parallel ---------------------------------------------------------------

def default_threads() -> int:
    """numba's default: $NUMBA_NUM_THREADS, else the CPUs this process may run on."""
    env = os.environ.get("NUMBA_NUM_THREADS", "").strip()
    if env.isdigit() and int(env) > 0:
        return int(env)
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)


_threads = [default_threads()]
PIECES_PER_THREAD = 4  # pieces pulled from a shared counter: a piece of long-lived particles does not hold all


def set_threads(n: int) -> None:
    _threads[0] = max(1, min(int(n), default_threads()))


def get_threads() -> int:
    return _threads[0]


def _run_pieces(fn, args, split_pos, n, threads):
    """fn over pieces [s, e) of the split arguments, on `threads` threads (fn releases the GIL); the pieces'
    results (None, an array, or a tuple of arrays) are joined in order."""
    pieces = min(n, threads * PIECES_PER_THREAD)
    bounds = [(i * n // pieces, (i + 1) * n // pieces) for i in range(pieces)]
    results = [None] * pieces
    errors = []
    counter = itertools.count()

    def work():
        while not errors:  # (an error, or an interrupt of the caller's thread, stops the others after their piece)
            i = next(counter)
            if i >= pieces:
                return
            s, e = bounds[i]
            a = list(args)
            for p in split_pos:
                a[p] = args[p][s:e]
            try:
                results[i] = fn(*a)
            except BaseException as exc:  # raised in the caller's thread below
                errors.append(exc)

    workers = [threading.Thread(target=work, daemon=True) for _ in range(threads - 1)]
    for w in workers:
        w.start()
    try:
        work()
    except BaseException as exc:  # KeyboardInterrupt between pieces: no thread goes on writing the arrays
        errors.append(exc)
        raise
    finally:
        for w in workers:
            w.join()
    if errors:
        raise errors[0]
    first = results[0]
    if first is None:
        return None
    if isinstance(first, tuple):
        return tuple(np.concatenate([r[j] for r in results]) for j in range(len(first)))
    return np.concatenate(results)


#: the kernels called with argument types the module lacks ("module:qualname"), run by numba instead
MISSED: set[str] = set()


class Kernel:
    """An ``@njit`` function where the ahead-of-time module is loaded: a call runs the module's export for its
    argument types (on threads over the ``split`` arguments for a parallel kernel), or, for types it was not
    built for, numba's JIT of the same function (:meth:`dispatcher`)."""

    def __init__(self, py_func, options: dict, split: tuple, module: Module):
        functools.update_wrapper(self, py_func)
        self.py_func = py_func
        self.options = options
        self.split = tuple(split)
        self.name = f"{py_func.__module__}:{py_func.__qualname__}"
        self._module = module
        self._table = None  # {argument-type key: export}, on first call
        self._dispatcher = None
        self.calls_ahead_of_time = 0
        self.calls_jit = 0

    def _exports(self):
        if self._table is None:
            rows = self._module.exports_by_kernel.get(self.name, [])
            ext = self._module.extension() if rows else None
            params = list(inspect.signature(self.py_func).parameters)
            self._params = params
            self._split_pos = tuple(params.index(p) for p in self.split)
            self._table = {key: getattr(ext, export) for key, export in rows}
        return self._table

    def __call__(self, *args, **kwargs):
        table = self._exports()
        if kwargs or len(args) != len(self._params):
            bound = inspect.signature(self.py_func).bind(*args, **kwargs)
            bound.apply_defaults()
            args = bound.args
        fn = table.get(tuple(value_key(a) for a in args))
        if fn is None:
            self.calls_jit += 1
            MISSED.add(self.name)
            return self.dispatcher()(*args)
        self.calls_ahead_of_time += 1
        threads = _threads[0]
        if self._split_pos and threads > 1:
            n = len(args[self._split_pos[0]])
            if n >= 2 * threads:
                return _run_pieces(fn, args, self._split_pos, n, threads)
        return fn(*args)

    def dispatcher(self):
        """numba's dispatcher of the same function and options (imports numba; for argument types the module
        lacks, and for the kernels that call this one while they compile)."""
        if self._dispatcher is None:
            from . import jit

            self._dispatcher = jit.numba_njit(self.py_func, self.options)
        return self._dispatcher

    @property
    def _numba_type_(self):  # numba's typeof of a global that a kernel compiled by numba calls
        from numba.core import types

        return types.Dispatcher(self.dispatcher())


class LazyIntrinsic:
    """A ``numba.extending.intrinsic`` that is built only when a kernel that calls it compiles with numba."""

    def __init__(self, func):
        functools.update_wrapper(self, func)
        self.func = func
        self._real = None

    def real(self):
        if self._real is None:
            from numba.core.extending import intrinsic

            self._real = intrinsic(self.func)
        return self._real

    @property
    def _numba_type_(self):
        from numba import typeof

        return typeof(self.real())

    def __call__(self, *args):
        return self.real()(*args)
