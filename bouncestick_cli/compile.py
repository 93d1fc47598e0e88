"""``bouncestick compile [SCENE]``: compile the numba kernels that a run of SCENE needs, once, before the first run.

A first run after installing would compile about two minutes of kernels (the tracker's push most of it, then the
DEM's batch resolver) before tracking starts. This command does that work at install time (the README's install
command calls it): it runs SCENE (default: the shipped case, ``cases/cylinder_crossflow/scene.toml``) with two
particles per diameter (once from each point of a scene that lists its injection points) into a temporary
folder, without pictures, while a second process compiles the DEM's batch kernel (:mod:`bouncestick.warmup`),
and waits for both. Numba writes the machine code to its on-disk cache
(``__pycache__`` beside the sources, or ``$NUMBA_CACHE_DIR``), from which later runs load it in about a second.
The run also fills the cache of prepared meshes (tracking.cache) for SCENE's flow. Last, the project's Python
modules are compiled to bytecode (:func:`compile_bytecode`), so that a run does not compile them from source where
Python is told not to write bytecode itself (``PYTHONDONTWRITEBYTECODE``, common in container images: 0.2-0.3 s of
every run's start-up otherwise).

What a run compiles depends only on the physics it switches on (turbulent dispersion, heat, Brownian motion,
roughness and the surrogate have kernels of their own): give your own scene to compile those too. Compiling again
is needed only after upgrading numba or editing a kernel; a run still compiles whatever is missing, and says so.

Then the kernels that the run called from Python are built ahead of time into one extension module
(:mod:`bouncestick.aot`, in the cache folder's ``kernels/``): a later run imports it instead of numba, 0.3-0.6 s
less start-up. Their argument types are recorded by a second process that runs SCENE once more from numba's
cache, once without and once with the prepared-mesh cache (:func:`record_main`). ``bouncestick impact`` and
``sweep`` keep numba's kernels (recording their single-impact kernels compiled ~50 s more on a fresh install).
That step needs a C compiler and Python's headers; without them it says so and runs use numba's cache.
``--no-ahead-of-time`` skips it and deletes modules built before.

>>> p = make_parser()
>>> p.parse_args(["compile"]).scene is None
True
"""

from __future__ import annotations

import argparse
import compileall
import sys
import tempfile
import threading
import time
from pathlib import Path

from bouncestick.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_SCENE = ROOT / "cases" / "cylinder_crossflow" / "scene.toml"
#: the packages whose modules a run imports
PACKAGES = ("bouncestick", "tracking", "coupling", "bouncestick_cli")


def add_command(sub) -> None:
    p = sub.add_parser("compile", help="compile the numba kernels once, before the first run (after installing)")
    p.add_argument("scene", nargs="?", help="scene whose kernels to compile (default: the shipped case, "
                                            "cases/cylinder_crossflow/scene.toml)")
    p.add_argument("--no-ahead-of-time", dest="ahead_of_time", action="store_false",
                   help="numba's cache only: build no ahead-of-time module (and delete those built before)")
    p.set_defaults(func=cmd_compile)


def make_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="bouncestick")
    add_command(p.add_subparsers(dest="command"))
    return p


def _ticker(stream, stop: threading.Event, t0: float) -> None:
    """Elapsed seconds on one line of a terminal while the kernels compile (nothing when stream is a file)."""
    while not stop.wait(1.0):
        stream.write(f"\r  compiling… {time.perf_counter() - t0:.0f} s")
        stream.flush()
    stream.write("\r")


def compile_for(scene_path: Path, stream=sys.stderr) -> float:
    """Compile (or load) every kernel a run of the scene calls; returns the seconds taken."""
    from bouncestick import warmup
    from bouncestick.solver import resolve_batch
    from coupling.run import run_scene
    from coupling.scene import SceneError, load_scene
    from tracking.cache import tracking_kernels, uncompiled
    from tracking.errors import TrackingError

    t0 = time.perf_counter()
    try:
        scene = load_scene(scene_path)
    except SceneError as exc:
        raise InputError(str(exc)) from None
    missing = uncompiled(tracking_kernels()) + uncompiled([resolve_batch])
    if stream is not None:
        stream.write(f"compiling kernels for {scene_path} (once after installing; about 2 minutes on 2 cores)…\n"
                     if missing else f"loading kernels for {scene_path} (already compiled)…\n")
        stream.flush()
    if missing:
        warmup.start()  # the DEM's batch kernel in a second process while this one compiles the tracker's
    stop = threading.Event()
    tick = None
    if missing and stream is not None and stream.isatty():
        tick = threading.Thread(target=_ticker, args=(stream, stop, t0), daemon=True)
        tick.start()
    try:
        with tempfile.TemporaryDirectory(prefix="bouncestick_compile_") as tmp:
            run_scene(scene, output_dir=Path(tmp) / "out", count=few_particles(scene), pictures=False,
                      progress=None, keep=False)
        if uncompiled(tracking_kernels()):
            _prepare_a_small_flow()
        warmup.wait()
        warmup.compile_dem_kernels()  # from the cache the second process wrote (or compiled here if it failed)
    except (SceneError, TrackingError) as exc:
        raise InputError(str(exc)) from None
    finally:
        stop.set()
        if tick is not None:
            tick.join()
    return time.perf_counter() - t0


def few_particles(scene) -> int:
    """Particles per diameter for the compiling run: 2, or once from each of the scene's injection points (a
    count must be a multiple of their number)."""
    points = scene.particles["injection"].get("points")
    return 2 if points is None else len(points)


def _prepare_a_small_flow() -> None:
    """Prepare a generated box (no cache): compiles the preparation kernels (tet frames, locator grid, record
    velocities) when the scene's run did not call them, its prepared mesh being in the cache already (a new
    environment, an emptied numba cache). Otherwise the next run would print "compiling kernels" for them
    and a run on another flow would compile them."""
    import numpy as np

    from tracking import FlowField, meshgen

    mesh = meshgen.box((2, 2, 2), seed=0)
    mesh.point_data["U"] = np.tile([1.0, 0.0, 0.0], (len(mesh.points), 1))
    FlowField.from_meshio(mesh, velocity="U")


def compile_bytecode(folders=None) -> bool:
    """Write the bytecode (``__pycache__/*.pyc``) of every module under the folders (default: the project's
    packages), as Python's import would on first use, but also where it is told not to (sys.dont_write_bytecode):
    the import still reads bytecode that exists. Checked against the source's time stamp and size on every
    import, so it is never stale; safe to delete. Returns False if a folder could not be written (nothing else
    fails: the import then compiles from source, as before)."""
    folders = [ROOT / name for name in PACKAGES] if folders is None else folders
    ok = True
    for folder in folders:
        ok &= bool(compileall.compile_dir(str(folder), quiet=2))
    return ok


def record_main(out: Path, scene_path: Path) -> None:
    """In numba's mode: run the scene's kernels (from numba's cache) and pickle their entry points to ``out``."""
    import os
    import pickle

    from bouncestick import jit, warmup
    from bouncestick.aot_build import entry_points
    from coupling.run import run_scene
    from coupling.scene import load_scene

    if jit.MODE != "jit":
        raise InputError("recording the kernels' entry points needs BOUNCESTICK_KERNELS=jit")
    scene = load_scene(scene_path)
    for cache in ("0", "1"):  # a flow prepared now (writable arrays) and one loaded from the cache (read-only)
        os.environ["BOUNCESTICK_CACHE"] = cache
        with tempfile.TemporaryDirectory(prefix="bouncestick_record_") as tmp:
            run_scene(scene, output_dir=Path(tmp) / "out", count=few_particles(scene), pictures=False,
                      progress=None, keep=False)
    _prepare_a_small_flow()
    warmup.compile_dem_kernels()
    part = out.with_name(out.name + ".part")
    with open(part, "wb") as f:
        pickle.dump(entry_points(), f)
    os.replace(part, out)


def build_ahead_of_time(scene: Path, stream=sys.stderr) -> tuple[float, bool]:
    """Record the scene's entry points in a second process and build the module; returns (the seconds taken,
    whether it was built: False when the module built before has them all)."""
    import os
    import pickle
    import subprocess

    from bouncestick.aot_build import build

    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="bouncestick_record_") as tmp:
        out = Path(tmp) / "entries.pkl"
        env = dict(os.environ, BOUNCESTICK_KERNELS="jit")
        r = subprocess.run([sys.executable, "-m", "bouncestick_cli.compile", "record", str(out), str(scene)],
                           env=env, capture_output=True, text=True)
        if r.returncode != 0 or not out.is_file():
            raise RuntimeError("recording the kernels' calls failed: " + (r.stderr.strip().splitlines() or ["?"])[-1])
        with open(out, "rb") as f:
            entries = pickle.load(f)
    _, built = build(entries, stream=stream)
    return time.perf_counter() - t0, built


def cmd_compile(args) -> int:
    import os
    import subprocess

    from bouncestick import jit

    scene = Path(args.scene) if args.scene else DEFAULT_SCENE
    if not scene.is_file():
        raise InputError(f"compile: scene file not found: {scene}" + ("" if args.scene else
                         " (the shipped case is in a checkout of the project; give a scene: bouncestick "
                         "compile SCENE.toml)"))
    if jit.MODE != "jit":  # this process loaded the module built before: compile in numba's mode
        argv = [sys.executable, "-m", "bouncestick_cli", "compile", str(scene)]
        argv += [] if args.ahead_of_time else ["--no-ahead-of-time"]
        return subprocess.run(argv, env=dict(os.environ, BOUNCESTICK_KERNELS="jit")).returncode
    seconds = compile_for(scene)
    print(f"kernels ready in {seconds:.0f} s; a run now loads them from numba's cache")
    if args.ahead_of_time:
        sys.stderr.write("building them ahead of time (a run then starts without numba)…\n")
        sys.stderr.flush()
        try:
            seconds, built = build_ahead_of_time(scene)
        except Exception as exc:  # no C compiler, no Python headers, a kernel pycc cannot export
            reason = (str(exc).strip().splitlines() or [""])[0]  # (pycc's missing-compiler text goes on about conda)
            print(f"note: the ahead-of-time kernels were not built ({type(exc).__name__}: {reason}); runs load "
                  "numba's cached kernels instead")
        else:
            print(f"ahead-of-time kernels {'built' if built else 'already built for this scene, checked'} in "
                  f"{seconds:.0f} s: runs load them without importing numba")
    else:
        from bouncestick.aot_build import remove

        remove()
    if not compile_bytecode():
        print("note: the Python bytecode of some modules could not be written (read-only folder?); runs compile "
              "them from source at start-up")
    return 0


if __name__ == "__main__":  # python -m bouncestick_cli.compile record OUT SCENE (build_ahead_of_time's second process)
    if len(sys.argv) != 4 or sys.argv[1] != "record":
        sys.exit("usage: python -m bouncestick_cli.compile record OUT.pkl SCENE.toml")
    record_main(Path(sys.argv[2]), Path(sys.argv[3]))
