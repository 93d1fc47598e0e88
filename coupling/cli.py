"""``bouncestick run SCENE.toml`` and ``bouncestick show RESULT_DIR`` (added to the plugin's commands by
:mod:`bouncestick_cli`)."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from bouncestick.errors import InputError


def cmd_run(args) -> int:
    from .pictures import use_egl_without_display

    use_egl_without_display()  # before the run draws its pictures: no X-server warnings without a display
    from tracking.errors import TrackingError

    from .profile import since_process_start
    from .run import fates_table, run_scene
    from .scene import SceneError, load_scene

    t_imports = since_process_start() if args.profile else None

    try:
        t_scene = time.perf_counter()
        scene = load_scene(args.scene)
        t_scene = time.perf_counter() - t_scene
        if args.no_cache:  # read and prepare the flow from its files, write no cache entry (tracking.cache)
            scene.flow["cache"] = False
        if args.profile:
            result = _profiled_run(scene, args, t_imports, t_scene)
        else:
            result = run_scene(scene, output_dir=args.output, count=args.count, seed=args.seed,
                               progress=None if args.quiet else sys.stderr, chunk_size=args.chunk_size,
                               resume=args.resume, scheduler=args.scheduler, keep=False)
    except (SceneError, TrackingError) as exc:
        raise InputError(str(exc)) from None
    except KeyboardInterrupt:
        print("\nbouncestick: interrupted; no new results were written (the output directory keeps the "
              "previous run's files; the completed chunks are checkpointed: continue with --resume)", file=sys.stderr)
        return 130
    s = result.summary
    print(fates_table(s))
    rate = s["wall_model_impacts_per_s"]
    print(f"wall impacts {s['impacts']}" + (f" ({rate:,.0f} per s through the wall model)" if rate else ""))
    print(f"wall time {s['wall_time_s']:.1f} s; results in {result.output_dir}")
    if s.get("kernels_not_ahead_of_time"):
        print(f"note: numba ran kernels that the ahead-of-time module lacks for this scene "
              f"({', '.join(s['kernels_not_ahead_of_time'])}): `bouncestick compile {args.scene}` adds them",
              file=sys.stderr)
    if s["impacts_outside_validity_range"]:
        trained = "; ".join(f"{patch}: " + ", ".join(_span(k, lo, hi) for k, (lo, hi) in ranges.items())
                            for patch, ranges in s.get("surrogate_trained_ranges", {}).items())
        print(f"bouncestick: warning: {s['impacts_outside_validity_range']} wall impacts were outside "
              f"{_counted_range(scene.wall)}" + (f"; trained for {trained} (impacts.h5 has each impact's "
                                                 f"speed and angle)" if trained else ""), file=sys.stderr)
    if _standalone():
        _leave(0)
    return 0


def _span(key: str, lo: float, hi: float) -> str:
    """'speed 0.0146-21.9 m/s' from summary.json's 'speed_m/s': [lo, hi]."""
    name, _, unit = key.rpartition("_")
    if unit not in ("m", "m/s", "deg", "K"):  # spin_ratio has no unit
        name, unit = key, ""
    return f"{name.replace('_', ' ')} {lo:.3g}-{hi:.3g}{' ' + unit if unit else ''}"


def _counted_range(wall) -> str:
    """What the counted impacts were outside of: a surrogate wall counts impacts clamped into its trained range,
    a DEM wall impacts outside the DEM's validity range."""
    models = {wall["model"], *(w["model"] for w in wall.get("patches", {}).values())}
    surrogate = "a DEM surrogate's trained range (clamped into it and counted; [wall] surrogate_out_of_range)"
    dem = "the DEM's validity range (docs/physics.md, Validity range)"
    if "dem_surrogate" not in models:
        return dem
    return surrogate if models == {"dem_surrogate"} else f"{dem} or {surrogate}"


def _profiled_run(scene, args, t_imports, t_scene):
    """run_scene with timers around its steps (coupling/profile.py); the breakdown goes to stderr."""
    from . import run as R
    from .profile import RunProfile, since_process_start

    with RunProfile() as prof:
        t = time.perf_counter()
        result = R.run_scene(scene, output_dir=args.output, count=args.count, seed=args.seed,
                             progress=None if args.quiet else sys.stderr, chunk_size=args.chunk_size,
                             resume=args.resume, scheduler=args.scheduler, keep=False)
        prof.times["run (total)"] = time.perf_counter() - t
    if t_imports is not None:
        prof.times["imports (process start to command)"] = t_imports
    prof.times["scene: read and check"] = t_scene
    prof.add_wall_model(result.summary)
    so_far = since_process_start()
    if so_far is not None:
        prof.times["process so far"] = so_far
    print(prof.table(), file=sys.stderr)
    return result


def _standalone() -> bool:
    """Whether this process is the ``bouncestick`` command itself (the console script or ``python -m
    bouncestick_cli``), not Python code calling main() (tests, notebooks)."""
    main = sys.modules.get("__main__")
    spec = getattr(main, "__spec__", None)
    if spec is not None and spec.name == "bouncestick_cli.__main__":
        return True
    return Path(getattr(main, "__file__", "") or "").name == "bouncestick" and not hasattr(sys, "ps1")


def _leave(rc: int) -> None:
    """End the process now, without the interpreter's teardown: after a run (results written and moved into
    place, files closed), unloading numba, LLVM and VTK takes ~1 s that nobody waits for. Output is flushed
    first; BOUNCESTICK_FAST_EXIT=0 keeps the normal exit."""
    import os

    if os.environ.get("BOUNCESTICK_FAST_EXIT", "1").strip().lower() in ("0", "off", "false", "no"):
        return
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(rc)


def cmd_show(args) -> int:
    """The run's own picture of its deposition map (same camera, colours and labels), in a window or a PNG."""
    from .outputs import recover
    from .pictures.files import read_surface
    from .pictures.mapdata import field_values
    from .pictures.render import render_map

    if args.screenshot and Path(args.screenshot).suffix.lower() != ".png":
        raise InputError(f"--screenshot must be a .png file, got {args.screenshot!r}")
    folder = Path(args.result_dir)
    try:
        recover(folder)  # a run killed while moving its results in: finish the move
    except OSError:
        pass
    dep = read_surface(folder / "deposition.vtp", "deposition map")
    field_values(dep, args.field)  # an unknown field fails here, before any window opens
    boundary = None
    if (folder / "boundary.vtp").is_file():
        try:
            boundary = read_surface(folder / "boundary.vtp", "flow boundary", needs=("patch", "patch_type"))
        except InputError as exc:  # the context is optional: draw without it, and say why
            print(f"bouncestick: warning: {exc}; drawn without the boundary", file=sys.stderr)
    render_map(dep, args.screenshot, field=args.field, log=args.log, boundary=boundary)
    if args.screenshot:
        print(f"wrote {args.screenshot}")
    return 0


def add_commands(sub) -> None:
    p = sub.add_parser("run", help="track a particle cloud through a flow field with a wall model (a scene)")
    p.add_argument("scene", help="scene file (TOML), see docs/scenes.md")
    p.add_argument("--output", help="output directory (default: the scene's [output] directory)")
    p.add_argument("--count", type=int, help="particles per diameter (overrides the scene)")
    p.add_argument("--seed", type=int, help="random seed of the injection (overrides the scene)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--chunk-size", type=int, metavar="N",
                   help="particles tracked and held in memory at once (default: the scene's [output] chunk_size)")
    p.add_argument("--resume", action="store_true",
                   help="continue a killed or interrupted run into the same output directory from its checkpoint")
    p.add_argument("--scheduler", metavar="local:N|tcp://HOST:PORT",
                   help="track the chunks on Dask workers: a LocalCluster of N processes, or a running scheduler "
                        "(pip install -e \".[dask]\"); docs/large_clouds.md")
    p.add_argument("--no-cache", action="store_true",
                   help="prepare the flow from its files, ignoring and not writing the cache of prepared meshes "
                        "(also BOUNCESTICK_CACHE=0)")
    p.add_argument("--profile", action="store_true",
                   help="print where the run's seconds went (imports, flow read/prepare/cache, kernels, tracking, "
                        "outputs, pictures) on stderr")
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("show", help="open a deposition map (or write a picture with --screenshot)")
    p.add_argument("result_dir", help="a run's output directory")
    p.add_argument("--field", default="stuck_mass_per_area",
                   help="cell array to colour by (default stuck_mass_per_area)")
    p.add_argument("--log", action=argparse.BooleanOptionalAction, default=None,
                   help="log colour scale (default: log when the values span more than two decades)")
    p.add_argument("--screenshot", metavar="FILE.png", help="write a PNG instead of opening a window")
    p.set_defaults(func=cmd_show)
