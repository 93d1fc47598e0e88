"""Build the ahead-of-time kernel module (:mod:`bouncestick.aot`): record what a run calls, compile it with pycc.

:func:`entry_points` lists, for every kernel called from Python, the numba types of its arguments, in a process
that ran a scene with every kernel loaded from numba's cache (``bouncestick compile``'s second process): a load
adds an overload only to the dispatcher called (the kernels it calls are linked into its code), so the
dispatchers with overloads are exactly the entry points.
:func:`build` compiles those entry points and signatures with numba's ``pycc`` into one extension module, each
with its own dispatcher's options (``error_model``, ``fastmath``, ``_nrt``; ``parallel`` is dropped: the module's
threads run a parallel kernel over pieces, :class:`bouncestick.aot.Kernel`), for the host CPU, releasing the GIL.
The module and its manifest are written to temporary names and renamed, the manifest last: a killed build leaves
the previous module in use.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import os
import pickle
import shutil
import sys
import tempfile
import warnings
from pathlib import Path

from . import aot
from .errors import InputError

PACKAGES = aot.KERNEL_PACKAGES


def entry_points() -> dict:
    """{"module:qualname": [argument types, ...]} of the project's numba dispatchers that have overloads."""
    from numba.core.registry import CPUDispatcher

    out = {}
    for name, mod in list(sys.modules.items()):
        if mod is None or name.split(".")[0] not in PACKAGES:
            continue
        for value in list(vars(mod).values()):
            if isinstance(value, CPUDispatcher) and value.__module__ == name and value.overloads:
                key = f"{name}:{value.py_func.__qualname__}"
                out.setdefault(key, set()).update(value.overloads.keys())
    return {k: sorted(v, key=str) for k, v in out.items()}


def _merge(a: dict, b: dict) -> dict:
    out = {k: list(v) for k, v in a.items()}
    for k, sigs in b.items():
        have = out.setdefault(k, [])
        for s in sigs:
            if s not in have:
                have.append(s)
    return out


@contextlib.contextmanager
def _flags_per_kernel(options_of):
    """pycc compiles every export with one set of flags: give each the flags its own dispatcher would use."""
    from numba.core.registry import cpu_target
    from numba.pycc import compiler as pycc_compiler

    original = pycc_compiler.compile_extra

    def compile_extra(typingctx, targetctx, func, args, return_type, flags, locals, **kws):
        flags = flags.copy()
        opts = {k: v for k, v in options_of[func].items() if k not in ("cache", "parallel")}
        cpu_target.options.parse_as_flags(flags, opts)
        flags.no_compile = True
        flags.release_gil = True  # the module's threads run the pieces of a parallel kernel side by side
        return original(typingctx, targetctx, func, args, return_type, flags, locals, **kws)

    pycc_compiler.compile_extra = compile_extra
    try:
        yield
    finally:
        pycc_compiler.compile_extra = original


def build(entries: dict, folder: Path | None = None, key: str | None = None, stream=None) -> tuple[Path, bool]:
    """Compile the entry points (with those of the module already built for this key) into the kernel folder;
    returns (the manifest's path, whether it was built: False when that module has every entry point already).
    Needs numba (this process in numba's mode) and a C compiler."""
    from numba.core.registry import CPUDispatcher

    from . import jit

    if jit.MODE != "jit":
        raise InputError("the ahead-of-time build compiles numba's dispatchers: run it with BOUNCESTICK_KERNELS=jit")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # numba.pycc's pending deprecation
        from numba.pycc import CC

    key = aot.source_key() if key is None else key
    folder = aot.kernel_folder() if folder is None else folder
    old = folder / f"{aot.module_name(key)}.records"
    if old.is_file():
        with contextlib.suppress(Exception), open(old, "rb") as f:
            prior = pickle.load(f)
            entries = _merge(prior, entries)
            if _count(entries) == _count(prior) and aot.find(key, folder) is not None:
                return aot.manifest_path(key, folder), False  # nothing new for the module built before
    digest = hashlib.sha256(pickle.dumps(sorted((k, [str(s) for s in v]) for k, v in entries.items()))).hexdigest()
    name = f"{aot.module_name(key)}_{digest[:8]}"
    cc = CC(name)
    cc.target_cpu = "host"  # numba's JIT compiles for the host too: the same machine code
    manifest_rows = {}
    options_of = {}
    skipped = []
    n = 0
    for kernel, sigs in sorted(entries.items()):
        module_name, qualname = kernel.split(":")
        d = getattr(importlib.import_module(module_name), qualname, None)
        if not isinstance(d, CPUDispatcher):
            skipped.append(kernel)
            continue
        for args in sigs:
            try:
                keys = tuple(aot.type_key(t) for t in args)
                d.compile(args)
                signature = d.overloads[tuple(args)].signature
            except Exception as exc:  # an argument type this module does not export: that call stays numba's
                skipped.append(f"{kernel}{tuple(args)}: {exc}")
                continue
            export = f"k{n}"
            n += 1
            cc.export(export, signature)(d.py_func)
            options_of[d.py_func] = dict(d.targetoptions)
            manifest_rows.setdefault(kernel, []).append((keys, export))
    if not manifest_rows:
        raise InputError("no kernels to build ahead of time")
    folder.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="bouncestick_aot_", dir=folder) as tmp:
        cc.output_dir = tmp
        saved_tempdir, tempfile.tempdir = tempfile.tempdir, tmp  # pycc's build folder too: removed if it fails
        try:
            with _flags_per_kernel(options_of), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                cc.compile()
        finally:
            tempfile.tempdir = saved_tempdir
        built = Path(tmp) / cc.output_file
        final = folder / built.name
        os.replace(built, final)
        manifest = {"format": aot.FORMAT, "key": key, "file": final.name, "kernels": manifest_rows}
        for path, obj in ((old, entries), (aot.manifest_path(key, folder), manifest)):  # the manifest last
            part = Path(tmp) / (path.name + ".part")
            with open(part, "wb") as f:
                pickle.dump(obj, f)
            os.replace(part, path)
    for stale in folder.glob("bs_kernels_*"):  # other keys' modules (older code), and this key's older builds
        if not stale.name.startswith((aot.module_name(key) + ".", final.name)):
            with contextlib.suppress(OSError):
                stale.unlink()
    if stream is not None and skipped:
        stream.write(f"note: {len(skipped)} kernel signature(s) stay numba's: {'; '.join(skipped[:3])}\n")
    return aot.manifest_path(key, folder), True


def _count(entries: dict) -> int:
    return sum(len(v) for v in entries.values())


def remove(folder: Path | None = None) -> int:
    """Delete every built module (``bouncestick compile --no-ahead-of-time``); returns how many files."""
    folder = aot.kernel_folder() if folder is None else folder
    n = 0
    for path in folder.glob("bs_kernels_*"):
        with contextlib.suppress(OSError):
            path.unlink() if path.is_file() else shutil.rmtree(path)
            n += 1
    return n
