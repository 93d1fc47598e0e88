"""The ahead-of-time kernel module (bouncestick.aot): `bouncestick compile` builds it, a run then imports no numba,
and its results are numba's bit for bit (the same compiler and flags, a parallel kernel's pieces on threads).

Built once per test session into a cache folder of this module (~40 s: the shipped case's kernels from numba's
cache, a second process recording their entry points, pycc compiling them). Skipped where no C compiler or no
Python headers are installed (pycc links a C extension); runs then keep numba's kernels."""

import os
import pickle
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "cases" / "cylinder_crossflow" / "scene.toml"

have_compiler = (shutil.which(os.environ.get("CC", "cc")) is not None
                 and (Path(sysconfig.get_paths()["include"]) / "Python.h").is_file())
needs_compiler = pytest.mark.skipif(not have_compiler, reason="no C compiler or no Python.h: pycc cannot link")


def test_argument_keys_are_numbas_types():
    """The key a call is dispatched on, computed without numba, is numba's typeof: equal for equal types and
    different for different ones (layout, mutability, dtype, tuples), on every kind of argument a kernel gets."""
    import numba

    from bouncestick.aot import type_key, value_key

    ro = np.zeros(4)
    ro.setflags(write=False)
    values = [np.zeros(3), np.zeros((3, 4)), np.zeros((4, 3))[:, 0], np.zeros((3, 4), order="F"), ro,
              np.zeros(3, np.int64), np.zeros(3, np.int32), np.zeros(3, np.bool_), np.zeros(3, np.float32),
              np.zeros(0), np.zeros((2, 2, 2)), np.zeros((5, 4))[::2], 1.5, np.float64(2.0), 3, np.int64(4),
              np.int32(5), True, np.bool_(False), np.float32(1.0), (1.0, 2.0), (1, 2.0), (np.zeros(2), 1.0), None]
    keys = [value_key(v) for v in values]
    types = [numba.typeof(v) for v in values]
    for v, k, t in zip(values, keys, types, strict=True):
        assert k == type_key(t), (v, k, t)
    for i in range(len(values)):
        for j in range(len(values)):
            assert (keys[i] == keys[j]) == (types[i] == types[j]), (values[i], values[j])


def test_a_module_of_other_code_is_never_loaded(tmp_path):
    """The key covers every source file: one changed byte is another key, and find() ignores the old module."""
    from bouncestick import aot

    for package in aot.KERNEL_PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            dest = tmp_path / path.relative_to(ROOT)
            dest.parent.mkdir(parents=True, exist_ok=True)
            dest.write_bytes(path.read_bytes())
    key = aot.source_key(tmp_path)
    assert key == aot.source_key(ROOT)
    push = tmp_path / "tracking" / "push.py"
    push.write_text(push.read_text() + "\n# one more comment\n")
    assert aot.source_key(tmp_path) != key
    assert aot.find(key="0" * 64, folder=tmp_path) is None


def _run(args, env, timeout=600):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, cwd=ROOT, env=env,
                          timeout=timeout)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """A cache folder with the shipped case's module, and its environment (BOUNCESTICK_KERNELS unset: auto)."""
    cache = tmp_path_factory.mktemp("aot-cache")
    env = dict(os.environ, BOUNCESTICK_CACHE_DIR=str(cache))
    env.pop("BOUNCESTICK_KERNELS", None)
    r = _run(["-m", "bouncestick_cli", "compile"], env)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "ahead-of-time kernels built" in r.stdout, r.stdout + r.stderr
    return cache, env


PROBE = """
import sys, json
import bouncestick_cli
rc = bouncestick_cli.main(sys.argv[1:])
from bouncestick import jit
print(json.dumps({"rc": rc, "mode": jit.MODE, "numba": any(m.split(".")[0] == "numba" for m in sys.modules)}))
"""


def _h5(path):
    import h5py

    out = {}
    with h5py.File(path) as f:
        f.visititems(lambda k, v: out.__setitem__(k, v[()]) if isinstance(v, h5py.Dataset) else None)
    return out


@needs_compiler
def test_a_run_on_the_module_imports_no_numba_and_gives_numbas_results(built, tmp_path):
    """The shipped case (DEM walls, 500 particles per diameter: the push and the DEM batch on 2 threads) run on
    the module and on numba's kernels: every impact and the deposition map the same bit for bit."""
    import json

    cache, env = built
    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE.read_text().replace('directory = "results"', 'directory = "results"\npicture = false')
                     .replace('file = "export/', f'file = "{SCENE.parent}/export/')
                     .replace('= "export/patches', f'= "{SCENE.parent}/export/patches'))
    runs = {}
    for mode in ("auto", "jit"):
        out = tmp_path / mode
        r = _run(["-c", PROBE, "run", str(scene), "--output", str(out), "--quiet", "--count", "500"],
                 dict(env, BOUNCESTICK_KERNELS=mode, NUMBA_NUM_THREADS="2"))
        assert r.returncode == 0, r.stdout + r.stderr
        runs[mode] = json.loads(r.stdout.strip().splitlines()[-1])
        assert runs[mode]["rc"] == 0
    assert runs["auto"] == {"rc": 0, "mode": "aot", "numba": False}
    assert runs["jit"]["mode"] == "jit" and runs["jit"]["numba"]
    a, b = _h5(tmp_path / "auto" / "impacts.h5"), _h5(tmp_path / "jit" / "impacts.h5")
    assert a.keys() == b.keys() and len(a["impacts/stuck"]) > 100
    for k in a:
        assert np.array_equal(a[k], b[k], equal_nan=a[k].dtype.kind == "f"), k
    sa = json.loads((tmp_path / "auto" / "summary.json").read_text())
    sb = json.loads((tmp_path / "jit" / "summary.json").read_text())
    assert sa["fates"] == sb["fates"] and sa["per_diameter"] == sb["per_diameter"]


FALLBACK = """
import sys, json
import numpy as np
from bouncestick import jit
from tracking import flow as FL
from tracking import meshgen, FlowField
mesh = meshgen.box((2, 2, 2), seed=0)
mesh.point_data["U"] = np.tile([1.0, 0.0, 0.0], (len(mesh.points), 1))
f = FlowField.from_meshio(mesh, velocity="U")
X = np.array([[0.3, 0.4, 0.5], [0.6, 0.2, 0.7], [0.5, 0.5, 0.5], [0.1, 0.9, 0.2]])
tet = f.locate(X)
values = np.ascontiguousarray(f.mesh.points[:, :2] * 3.0)
out = np.empty((4, 2))
FL._interp(f.F, f.mesh.tets, values, tet, X, out)          # the types the module was built for
built_calls = FL._interp.calls_ahead_of_time
numba_before = "numba" in sys.modules
out32 = np.empty((4, 2), np.float32)
FL._interp(f.F, f.mesh.tets, values.astype(np.float32), tet, X, out32)   # float32: not in the module
print(json.dumps({"mode": jit.MODE, "built_calls": built_calls, "numba_before": numba_before,
                  "jit_calls": FL._interp.calls_jit, "numba_after": "numba" in sys.modules, "missed": jit.missed(),
                  "exact": np.allclose(out, 3.0 * X[:, :2], rtol=0, atol=1e-12),
                  "exact32": np.allclose(out32, 3.0 * X[:, :2], rtol=0, atol=1e-6)}))
"""


@needs_compiler
def test_argument_types_the_module_lacks_go_to_numba(built):
    """A call with types the module was not built for runs numba's JIT of the same kernel (imported then) and is
    right; calls with the built types run the module's export. (The barycentric interpolation of a linear field
    is exact.)"""
    import json

    cache, env = built
    r = _run(["-c", FALLBACK], dict(env, BOUNCESTICK_KERNELS="aot"))
    assert r.returncode == 0, r.stdout + r.stderr
    got = json.loads(r.stdout.strip().splitlines()[-1])
    assert got == {"mode": "aot", "built_calls": 1, "numba_before": False, "jit_calls": 1, "numba_after": True,
                   "missed": ["tracking.flow:_interp"], "exact": True, "exact32": True}  # (the run's note names it)


@needs_compiler
@pytest.mark.filterwarnings("ignore::numba.core.errors.NumbaPendingDeprecationWarning")
def test_a_failed_build_leaves_the_module_before_it(built, tmp_path, monkeypatch):
    """The module and its manifest are written under temporary names and renamed, the manifest last: a build that
    fails (here: pycc's link) changes nothing a run reads, and leaves no half-written file. A build whose entry
    points the module has already does nothing."""
    import numba.pycc

    from bouncestick import aot, aot_build, jit

    if jit.MODE != "jit":
        pytest.skip("this process runs an ahead-of-time module (BOUNCESTICK_KERNELS set): the build needs numba's")
    cache, _ = built
    folder = tmp_path / "kernels"
    shutil.copytree(cache / "kernels", folder)
    key = aot.source_key()
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    assert aot.find(key=key, folder=folder) is not None
    with open(folder / f"{aot.module_name(key)}.records", "rb") as f:
        entries = pickle.load(f)
    entries = {k: v for k, v in entries.items() if k == "tracking.flow:_interp"}

    def fail(self):
        raise RuntimeError("link failed")

    monkeypatch.setattr(numba.pycc.CC, "compile", fail)
    # entry points the module has already: nothing to build, nothing written
    assert aot_build.build(entries, folder=folder, key=key) == (aot.manifest_path(key, folder), False)
    with pytest.raises(RuntimeError, match="link failed"):  # one more (a made-up signature): a build, which fails
        from numba import types

        more = dict(entries)
        more["tracking.flow:_interp"] = list(entries["tracking.flow:_interp"]) + [
            tuple(types.Array(types.float32, a.ndim, a.layout) if isinstance(a, types.Array) else a
                  for a in entries["tracking.flow:_interp"][0])]
        aot_build.build(more, folder=folder, key=key)
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before
    assert aot.find(key=key, folder=folder) is not None


def test_compile_without_a_c_compiler_says_so_and_runs_keep_numba(tmp_path):
    """pycc links with $CC: a compiler that fails leaves the command's result at numba's cache, with one note, exit
    status 0, and nothing in the kernel folder."""
    env = dict(os.environ, BOUNCESTICK_CACHE_DIR=str(tmp_path), CC="false")
    env.pop("BOUNCESTICK_KERNELS", None)
    r = _run(["-m", "bouncestick_cli", "compile"], env)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "note: the ahead-of-time kernels were not built" in r.stdout, r.stdout
    assert "runs load numba's cached kernels instead" in r.stdout
    kernels = tmp_path / "kernels"
    assert not kernels.exists() or not list(kernels.iterdir())


def test_pieces_on_threads_give_the_serial_result():
    """A parallel kernel's pieces (aot._run_pieces): the split arguments are cut into views along their first axis,
    the results joined in order, the rest passed whole; an error in any piece is raised in the caller."""
    from bouncestick.aot import _run_pieces

    def kernel(idx, out, scale):  # writes through the view of out, returns one value per piece's item
        out[:] = idx * scale
        return idx * 2, idx + 1.0

    idx = np.arange(103)
    out = np.zeros(103)
    twice, plus = _run_pieces(kernel, (idx, out, 3.0), (0, 1), 103, 3)
    assert np.array_equal(out, idx * 3.0) and np.array_equal(twice, idx * 2) and np.array_equal(plus, idx + 1.0)

    def failing(idx, out, scale):
        if idx[0] > 50:
            raise ValueError("piece failed")

    with pytest.raises(ValueError, match="piece failed"):
        _run_pieces(failing, (idx, out, 3.0), (0, 1), 103, 3)


def test_the_kernel_folder_is_the_cache_folders_or_its_own(monkeypatch, tmp_path):
    from bouncestick import aot

    monkeypatch.delenv("BOUNCESTICK_KERNEL_DIR", raising=False)
    monkeypatch.setenv("BOUNCESTICK_CACHE_DIR", str(tmp_path / "cache"))
    assert aot.kernel_folder() == tmp_path / "cache" / "kernels"
    monkeypatch.setenv("BOUNCESTICK_KERNEL_DIR", str(tmp_path / "modules"))
    assert aot.kernel_folder() == tmp_path / "modules"


@pytest.mark.parametrize("value, needle", [("bogus", "BOUNCESTICK_KERNELS = 'bogus': use one of auto, jit, aot"),
                                           ("aot", "no ahead-of-time kernels are built for this code")])
def test_a_bad_kernel_choice_is_one_line_of_bad_input(tmp_path, value, needle):
    env = dict(os.environ, BOUNCESTICK_KERNELS=value, BOUNCESTICK_KERNEL_DIR=str(tmp_path))
    r = _run(["-m", "bouncestick_cli", "run", str(SCENE), "--count", "2", "--output", str(tmp_path / "out")], env)
    assert r.returncode == 2
    assert needle in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert not (tmp_path / "out").exists()
