"""On-disk cache of prepared flow fields: a second run on the same flow loads the tet mesh, its neighbours,
the locator grid and the patch of every boundary face instead of reading and preparing the file again.

Where: ``$BOUNCESTICK_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/bouncestick`` (default ``~/.cache/bouncestick``),
one ``flow-<key>.arrays`` per prepared flow, and beside it a ``near-<key>.npy`` per set of walls and particle size
the tracker ran with (its near-wall flags, one bit per tet).  The folder is safe to delete at any time.  The key
is a hash of the content of every file the reader reads (the flow file, the files a .vtm or .xdmf refers to, an
OpenFOAM case's ``constant/`` and chosen time directory, the patch files), the reader options, the project version
and the source of the preparation code, so an entry is never stale: a changed file or a new version makes a new
key.  Only plain numpy arrays and a JSON header are stored (no pickles): the header names each array's dtype,
shape and offset, and the arrays follow, each at a 64-byte boundary, so that a reader maps the file into memory
(copy-on-write ``mmap``) instead of reading and copying it: the pages are read from the operating system's file
cache as they are touched (a 65 MB entry took 0.25 s to load as an ``.npz``).  A file is written to a temporary
name and moved into place with ``os.replace``, so a reader never sees half a file.  A file that cannot be read
(truncated, corrupt, another format, an older ``.npz`` entry) is deleted or ignored and the flow is prepared
again.  The oldest entries are removed when the folder exceeds ``$BOUNCESTICK_CACHE_MAX_MB`` (default 2048).

Off: ``FlowField.from_file(..., cache=False)``, ``bouncestick run --no-cache``, or ``BOUNCESTICK_CACHE=0``.
"""

from __future__ import annotations

import hashlib
import json
import mmap
import os
import re
import tempfile
import time
from pathlib import Path

import numpy as np

FORMAT = 4  # bump when the stored arrays change meaning
_MAGIC = b"BSFLOW04"  # the file's first 8 bytes; then the header's length (8 bytes, little endian), the header
_ALIGN = 64
# the preparation code: its source is part of the key (the readers' too: foam_dict gives the cached patch types,
# series the files a foamToVTK export is read from)
_CODE = ("mesh.py", "tet_split.py", "flow.py", "locate.py", "foam_dict.py", "series.py", "cache.py")
_OFF = {"0", "off", "false", "no"}


def enabled(flag=None) -> bool:
    """Whether to use the cache: ``flag`` (True/False) if given, else not when $BOUNCESTICK_CACHE is 0/off."""
    if flag is not None:
        return bool(flag)
    return os.environ.get("BOUNCESTICK_CACHE", "1").strip().lower() not in _OFF


def cache_dir() -> Path:
    from bouncestick.aot import cache_root  # one cache folder: prepared meshes here, the kernel module beside

    return cache_root()


def _digest_file(path, h):
    with open(path, "rb") as f:
        while True:
            b = f.read(1 << 20)
            if not b:
                break
            h.update(b)


def _version():
    from bouncestick._version import __version__

    return __version__


_code_hash = None


def _code_digest():
    global _code_hash
    if _code_hash is None:
        h = hashlib.blake2b(digest_size=16)
        here = Path(__file__).parent
        for name in _CODE:
            h.update(name.encode())
            _digest_file(here / name, h)
        _code_hash = h.hexdigest()
    return _code_hash


def referenced_files(path) -> list[str]:
    """The files a reader opens for ``path``: the file itself, plus the pieces a .vtm/.pvtu (``file=``) or an
    .xdmf/.xmf (heavy-data ``.h5`` paths) refers to."""
    path = os.fspath(path)
    out = [path]
    ext = os.path.splitext(path)[1].lower()
    if ext in (".vtm", ".vtmb", ".pvtu", ".pvtp", ".xdmf", ".xmf"):
        with open(path, "rb") as f:
            text = f.read().decode("utf-8", "replace")
        pattern = r'file="([^"]+)"|Source="([^"]+)"' if ext.startswith((".vtm", ".pv")) else r"([^\s<>\"':]+\.h5)"
        base = os.path.dirname(path)
        for m in re.finditer(pattern, text):
            ref = next(g for g in m.groups() if g)
            out.append(os.path.join(base, ref))
    return out


def _times(case):
    out = []
    for name in os.listdir(case):
        try:
            value = float(name)
        except ValueError:
            continue
        if os.path.isdir(os.path.join(case, name)):
            out.append((value, name))
    return sorted(out)


def openfoam_files(case, time=None) -> list[str]:
    """The files of an OpenFOAM case that its reading depends on: everything under constant/ and under the time
    directory that is read (the latest, or the one nearest ``time``), and the names of all time directories
    (a new latest time changes what is read)."""
    files = []
    const = os.path.join(case, "constant")
    times = _times(case)
    chosen = []
    if times:
        if time is None:
            chosen = [times[-1][1]]
        else:
            chosen = [min(times, key=lambda t: abs(t[0] - float(time)))[1]]
    for top in [const] + [os.path.join(case, c) for c in chosen]:
        for root, dirs, names in os.walk(top):
            dirs.sort()
            files.extend(os.path.join(root, n) for n in sorted(names))
    return files + ["<times>:" + ",".join(name for _, name in times)]


def make_key(files, options: dict) -> str | None:
    """The hash of the files' content (entries ``"<name>:text"`` are hashed as text) and the options; None when a
    file is missing or unreadable (the caller then reads the flow the usual way, which names the problem)."""
    h = hashlib.blake2b(digest_size=20)
    h.update(json.dumps({"format": FORMAT, "version": _version(), "code": _code_digest(), "options": options},
                        sort_keys=True, default=str).encode())
    try:
        for f in files:
            f = os.fspath(f)
            if f.startswith("<"):  # a text entry: a patch name, the list of time directories
                h.update(b"\0text\0" + f.encode())
                continue
            h.update(b"\0file\0")
            _digest_file(f, h)
    except OSError:
        return None
    return h.hexdigest()


def entry_path(key) -> Path:
    return cache_dir() / f"flow-{key}.arrays"


def _data_start(header_bytes: int) -> int:
    return -(-(16 + header_bytes) // _ALIGN) * _ALIGN


def load(key):
    """(arrays, header) of a cached entry, or None if there is none or it cannot be read (then it is removed).
    The arrays are writable copy-on-write views of the mapped file: a write changes this process's pages only."""
    path = entry_path(key)
    if not path.is_file():
        return None
    try:
        with open(path, "rb") as f:
            if f.read(8) != _MAGIC:
                raise ValueError("not a cache entry of this format")
            n = int.from_bytes(f.read(8), "little")
            if not 0 < n < 1 << 24:
                raise ValueError("bad header length")
            header = json.loads(f.read(n).decode())
            if header.get("key") != key or header.get("format") != FORMAT:
                raise ValueError("cache entry for another key")
            start = _data_start(n)
            if os.fstat(f.fileno()).st_size != start + int(header["data_bytes"]):
                raise ValueError("truncated or padded entry")
            mm = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_COPY)
        arrays = {}
        for name, spec in header.pop("arrays").items():
            shape = tuple(int(x) for x in spec["shape"])
            dtype = np.dtype(spec["dtype"])
            if dtype.hasobject:
                raise ValueError("object array in a cache entry")
            arrays[name] = np.frombuffer(mm, dtype=dtype, count=int(np.prod(shape)),
                                         offset=start + int(spec["offset"])).reshape(shape)
    except Exception:  # truncated, corrupt, another format: prepare again
        try:
            path.unlink()
        except OSError:
            pass
        return None
    try:
        os.utime(path)  # recently used: pruned last
    except OSError:
        pass
    return arrays, header


def store(key, arrays: dict, header: dict) -> Path | None:
    """Write an entry atomically; returns its path, or None when it cannot be written (read-only folder, disk
    full, an array of objects) - the cache is an optimisation, never an error."""
    arrays = {name: np.asarray(a) for name, a in arrays.items()}
    # (np.ascontiguousarray would make 0-d arrays 1-d)
    arrays = {name: a if a.flags.c_contiguous else np.ascontiguousarray(a) for name, a in arrays.items()}
    if any(a.dtype.hasobject for a in arrays.values()):
        return None
    specs, off = {}, 0
    for name, a in arrays.items():
        off = -(-off // _ALIGN) * _ALIGN
        specs[name] = {"dtype": a.dtype.str, "shape": list(a.shape), "offset": off}
        off += a.nbytes
    head = json.dumps({**header, "key": key, "format": FORMAT, "arrays": specs, "data_bytes": off}).encode()
    start = _data_start(len(head))

    def write(f):
        f.write(_MAGIC + len(head).to_bytes(8, "little") + head)
        f.write(b"\0" * (start - 16 - len(head)))
        for name, a in arrays.items():
            pos = f.tell() - start
            f.write(b"\0" * (specs[name]["offset"] - pos))
            f.write(a.reshape(-1).view(np.uint8))

    final = _write_atomically(entry_path(key), write)
    if final is not None:
        prune(keep=final)
    return final


def _write_atomically(final: Path, write) -> Path | None:
    """``write(file)`` into a temporary file of the cache folder, then moved to ``final`` (``os.replace``: a reader
    sees the old file or the new one, never half of one); None where it cannot be written."""
    tmp = None
    try:
        final.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".flow-", suffix=".tmp", dir=final.parent)
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.replace(tmp, final)
        tmp = None
        return final
    except (OSError, ValueError, TypeError):
        return None
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass


def side_path(kind: str, key: str) -> Path:
    """A small array kept beside the flow entries (``<kind>-<key>.npy``: the tracker's near-wall flags)."""
    return cache_dir() / f"{kind}-{key}.npy"


def load_side(kind: str, key: str, length: int):
    """The bool array of ``store_side`` (bits packed), or None when there is none or it is not ``length`` long
    (unreadable files are ignored: the caller computes the array again)."""
    try:
        packed = np.load(side_path(kind, key), allow_pickle=False)
        flags = np.unpackbits(packed, count=length).astype(np.bool_)
    except (OSError, ValueError, EOFError):
        return None
    return flags if packed.dtype == np.uint8 and packed.size == -(-length // 8) else None


def store_side(kind: str, key: str, flags: np.ndarray) -> Path | None:
    """Write a bool array, bits packed, atomically (a temporary file moved into place); None where it cannot be
    written (the cache is an optimisation, never an error)."""
    packed = np.packbits(np.asarray(flags, np.bool_))
    return _write_atomically(side_path(kind, key), lambda f: np.save(f, packed, allow_pickle=False))


def prune(keep=None, max_mb=None):
    """Remove the least recently used entries while the folder holds more than max_mb megabytes."""
    if max_mb is None:
        try:
            max_mb = float(os.environ.get("BOUNCESTICK_CACHE_MAX_MB", 2048))
        except ValueError:
            max_mb = 2048.0
    try:
        # (flow-*.npz: entries of format 2 and before, never read again: pruned first, being oldest)
        entries = [(p.stat().st_mtime, p.stat().st_size, p) for pattern in ("flow-*.arrays", "flow-*.npz", "*-*.npy")
                   for p in cache_dir().glob(pattern)]
    except OSError:
        return
    total = sum(s for _, s, _ in entries)
    now = time.time()
    for _, size, p in sorted(entries):
        if total <= max_mb * 1e6:
            break
        if keep is not None and p == Path(keep):
            continue
        try:
            p.unlink()
            total -= size
        except OSError:
            pass
    # temporary files of writers that died long ago
    for p in cache_dir().glob(".flow-*.tmp"):
        try:
            if now - p.stat().st_mtime > 3600:
                p.unlink()
        except OSError:
            pass


# ---------------------------------------------------------------------- numba's on-disk kernel cache
def uncompiled(dispatchers) -> list:
    """The numba dispatchers (cache=True) that have no entry in numba's on-disk cache for this machine and this
    code, i.e. that will compile when first called (seconds to a minute each). Already loaded ones are fine."""
    out = []
    magic = None
    for d in dispatchers:
        if not hasattr(d, "overloads") or d.overloads:  # not a dispatcher (a benchmark's timer around one), or loaded
            continue
        try:
            if magic is None:
                magic = d.targetctx.codegen().magic_tuple()
            code = hashlib.sha256(d.py_func.__code__.co_code).hexdigest()
            index = d._cache._cache_file._load_index()  # {} when missing or written for an older source
            if not any(k[1] == magic and k[2][0] == code for k in index):
                out.append(d)
        except Exception:  # not a caching dispatcher, or numba's internals changed: say nothing
            continue
    return out


def compile_notice(dispatchers, stream) -> bool:
    """One line on ``stream`` before kernels compile (a first run, a new numba, edited kernels); nothing on warm
    runs. Returns whether it printed."""
    if stream is None or not uncompiled(dispatchers):
        return False
    stream.write("compiling kernels (first run only)…\n")
    stream.flush()
    return True


def tracking_kernels() -> list:
    """The tracker's compiled entry points (what a run calls from Python)."""
    from . import contact, flow, locate, push

    return [push.push, locate.locate_many, locate.tet_frames, locate._grid_fill, flow._interp,
            contact.near_wall_flags]
