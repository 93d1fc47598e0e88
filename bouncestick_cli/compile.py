"""``bouncestick compile [SCENE]``: compile the numba kernels that a run of SCENE needs, once, before the first run.

A first run after installing would compile about two minutes of kernels (the tracker's push most of it, then the
DEM's batch resolver) before tracking starts. This command does that work at install time (the README's install
command calls it): it runs SCENE (default: the shipped case, ``cases/cylinder_crossflow/scene.toml``) with two
particles per diameter into a temporary folder, without pictures, while a second process compiles the DEM's batch
kernel (:mod:`bouncestick.warmup`), and waits for both. Numba writes the machine code to its on-disk cache
(``__pycache__`` beside the sources, or ``$NUMBA_CACHE_DIR``), from which later runs load it in about a second.
The run also fills the cache of prepared meshes (tracking.cache) for SCENE's flow. Last, the project's Python
modules are compiled to bytecode (:func:`compile_bytecode`), so that a run does not compile them from source where
Python is told not to write bytecode itself (``PYTHONDONTWRITEBYTECODE``, common in container images: 0.2-0.3 s of
every run's start-up otherwise).

What a run compiles depends only on the physics it switches on (turbulent dispersion, heat, Brownian motion,
roughness and the surrogate have kernels of their own): give your own scene to compile those too. Compiling again
is needed only after upgrading numba or editing a kernel; a run still compiles whatever is missing, and says so.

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
            run_scene(scene, output_dir=Path(tmp) / "out", count=2, pictures=False, progress=None, keep=False)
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


def cmd_compile(args) -> int:
    scene = Path(args.scene) if args.scene else DEFAULT_SCENE
    if not scene.is_file():
        raise InputError(f"compile: scene file not found: {scene}" + ("" if args.scene else
                         " (the shipped case is in a checkout of the project; give a scene: bouncestick "
                         "compile SCENE.toml)"))
    seconds = compile_for(scene)
    print(f"kernels ready in {seconds:.0f} s; a run now loads them from numba's cache")
    if not compile_bytecode():
        print("note: the Python bytecode of some modules could not be written (read-only folder?); runs compile "
              "them from source at start-up")
    return 0
