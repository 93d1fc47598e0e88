"""Run a scene: read the flow, inject, track, resolve every wall hit with the wall model, write results."""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bouncestick.errors import InputError
from bouncestick.options import check_integrator_options
from tracking import FlowField, Sutherland, Tracker
from tracking.errors import FlowFieldError, PatchError
from tracking.errors import InputError as TrackingInputError
from tracking.flow import UNCOVERED
from tracking.gas import AIR_GAS_CONSTANT, KineticMeanFreePath
from tracking.walls import Restitution, Specular, Stick

from .deposition import face_surface
from .outputs import IMPACT_UNITS, StagedOutput, _die_here_for_tests, write_collection
from .plugin_wall import PluginWall, StockWall
from .roughness import RoughWall
from .scene import Scene, SceneError, check_count, check_seed


@dataclass
class RunResult:
    scene: Scene
    output_dir: Path
    summary: dict
    track: object  # tracking.TrackResult (None for runs larger than KEEP_LIMIT: read the files)
    impacts: dict  # per-impact columns (impacts.h5; None like track)
    deposition: object  # pyvista.PolyData


def load_flow(scene: Scene) -> FlowField:
    f = scene.flow
    cdp = {"interpolate": None, "as_given": False}[f["cell_data"]]
    try:
        return _read_flow(f, cdp)
    except FlowFieldError as exc:
        if str(exc).startswith(("velocity", "density", "viscosity")):  # names an array the [flow] table gave
            raise SceneError(f"[flow] {exc}") from None
        raise


def _viscosity(v):
    """The [flow] viscosity as FlowField takes it: a number, an array name or a tracking.gas law."""
    if isinstance(v, dict):  # law = "sutherland" (coupling.scene checked the keys)
        return Sutherland(v.get("As"), v.get("Ts"), v.get("temperature", "T"))
    return v


def _mean_free_path(scene: Scene):
    """[physics] mean_free_path as the Tracker takes it: a number, or the kinetic law on the temperature array
    named in the table, else the one of the viscosity's Sutherland law, else [flow] temperature, else "T"."""
    v = scene.physics["mean_free_path"]
    if not isinstance(v, dict):
        return v
    visc = scene.flow["viscosity"]
    default_t = (visc.get("temperature", "T") if isinstance(visc, dict) else None) or scene.flow["temperature"] or "T"
    return KineticMeanFreePath(v.get("gas_constant", AIR_GAS_CONSTANT), v.get("temperature", default_t))


def _read_flow(f, cdp) -> FlowField:
    return FlowField.from_file(f["file"], velocity=f["velocity"], density=f["density"],
                               viscosity=_viscosity(f["viscosity"]),
                               patch_files=f["patch_files"] or None, patch_array=f["patch_array"],
                               cell_data_to_points=cdp,
                               cache=None if f.get("cache", True) else False)  # true: unless BOUNCESTICK_CACHE=0


def _compile_notice(scene: Scene, stream) -> None:
    """'compiling kernels (first run only)...' on stderr when the run's numba kernels are not yet in numba's
    on-disk cache (a first run after installing, a new numba, edited kernels); nothing on warm runs."""
    from tracking.cache import compile_notice, tracking_kernels

    kernels = tracking_kernels()
    if any(t["model"] in ("dem", "dem_surrogate") for t in (scene.wall, *scene.wall["patches"].values())):
        from bouncestick import warmup
        from bouncestick.solver import resolve_batch
        from tracking.cache import uncompiled

        dem = any(t["model"] == "dem" for t in (scene.wall, *scene.wall["patches"].values()))
        if dem and uncompiled([resolve_batch]) and uncompiled(kernels):
            warmup.start()  # the DEM compiles in a second process while this one compiles the tracker
        kernels.append(resolve_batch)
    if compile_notice(kernels, stream):  # they compile: build numba's target without scipy's BLAS (none uses it)
        from bouncestick.jit_start import start_without_blas

        start_without_blas()


def patch_types(scene: Scene, flow: FlowField) -> dict[str, str]:
    kinds = {"walls": "wall", "outlets": "outlet", "inlets": "inlet", "symmetry": "symmetry"}
    out = {}
    for key, kind in kinds.items():
        for name in scene.boundaries[key]:
            if name not in flow.patch_names:
                hint = ""
                if UNCOVERED in flow.patch_names and name != UNCOVERED:
                    # foamToVTK writes no 'empty' patch (the front and back of a 2-D case): their faces are here
                    hint = (f"; boundary faces that no patch of the file covers are the patch {UNCOVERED!r} (a "
                            f"foamToVTK export leaves out OpenFOAM's 'empty' patches): name it instead, e.g. "
                            f"symmetry = [\"{UNCOVERED}\"]")
                raise SceneError(f"[boundaries] {key}: patch {name!r} does not exist; patches are "
                                 f"{list(flow.patch_names)}{hint}")
            out[name] = kind
    for pair in scene.boundaries["periodic"]:  # PeriodicPairs; a patch in two lists is an error at load
        for name in (pair.a, pair.b):
            if name not in flow.patch_names:
                raise SceneError(f"[boundaries] periodic: patch {name!r} does not exist; patches are "
                                 f"{list(flow.patch_names)}")
            out[name] = "periodic"
    if flow.uncovered and UNCOVERED not in out:
        raise SceneError(f"{flow.uncovered}; assign them a type in [boundaries], e.g. walls = [..., "
                         f"\"{UNCOVERED}\"] or symmetry = [\"{UNCOVERED}\"]")
    try:  # every patch needs a type, from the scene or the file: never a silent wall
        flow.resolve_patch_types(out)
    except PatchError as exc:
        untyped = getattr(exc, "untyped", None)
        if not untyped:
            raise
        names = ", ".join(repr(n) + (f" (OpenFOAM type {t})" if t else "") for n, t in untyped.items())
        raise SceneError(f"patch{'es' if len(untyped) > 1 else ''} {names} of {flow.source} "
                         f"{'are' if len(untyped) > 1 else 'is'} in no [boundaries] list: name each in [boundaries] "
                         f"inlets, outlets, walls, symmetry or periodic (pairs)") from None
    return out


def make_wall_model(table: dict, scene: Scene, name: str, max_speed: float = 100.0, seed: int | None = None):
    """A logged wall model for one [wall] table (or a per-patch override). ``max_speed`` (the flow's largest
    speed) sets the speed range a DEM surrogate is trained on; ``seed`` (default the scene's) the roughness draws."""
    model = table["model"]
    tw = table["temperature"]
    dem_only = sorted(k for k in ("tangential", "tangential_damping") if table[k] is not None)
    if dem_only and model not in ("dem", "dem_surrogate"):
        raise SceneError(f"[wall] {', '.join(dem_only)} apply to the DEM only (model \"dem\"), not to {model!r}")
    rough = table["roughness"]
    rough = RoughWall(rough["angle_std_deg"], scene.particles["seed"] if seed is None else seed, name) \
        if rough and rough["angle_std_deg"] > 0 else None  # zero std: the smooth wall, exactly
    if model == "stick":
        return StockWall(Stick(), name, tw, rough)
    if model == "specular":
        return StockWall(Specular(), name, tw, rough)
    if model == "restitution":
        return StockWall(Restitution(table["e_n"], table["e_t"]), name, tw, rough)
    overrides = {k: table[k] for k in ("e0", "work_of_adhesion", "friction", "yield_stress") if table[k] is not None}
    # a scene that gives fdt but no integrator (written before the adaptive integrator) keeps the Verlet scheme
    integrator = table["integrator"] or ("verlet" if table["fdt"] is not None else None)
    check_integrator_options(integrator, table["fdt"], table["tolerance"])
    numerics = {k: v for k, v in (("fdt", table["fdt"]), ("integrator", integrator),
                                  ("tolerance", table["tolerance"]),
                                  ("tangential", table["tangential"]),
                                  ("tangential_damping", table["tangential_damping"])) if v is not None}
    particle, wall = scene.particles["material"], table["material"]
    if model in ("dem", "dem_surrogate"):
        from bouncestick.model import ImpactModel  # the DEM's kernels load only for DEM walls

        plugin = ImpactModel.from_names(particle, wall, scene.library, without=table["without"], **overrides,
                                        **numerics)
        if model == "dem_surrogate":
            from bouncestick.surrogate import DEMSurrogate

            d, policy = scene.particles["diameters"], table["surrogate_out_of_range"]
            if table["surrogate_file"] is not None:  # trained for this pair and these settings, else an error
                plugin = DEMSurrogate.load(table["surrogate_file"], expect=plugin, on_out_of_range=policy)
            else:
                n = list(table["surrogate_resolution"])
                if not scene.physics["magnus"]:
                    n[3] = 1  # the particles carry no spin (it is tracked with Magnus only): a spin-free table
                plugin = DEMSurrogate.train(plugin, diameter=(min(d) / 1.01, max(d) * 1.01),
                                            speed=(1e-3 * max_speed, 1.5 * max_speed), angle=(1.0, 90.0),
                                            n=tuple(n), check=0, on_out_of_range=policy)
    else:
        import inspect

        from bouncestick.models import MODELS  # comparison models

        cls = MODELS[model]
        for which, mat in (("particle", particle), ("wall", wall)):  # they take one value of each property
            keys = scene.library.material(mat).temperature_keys
            if keys:
                raise SceneError(f"[wall] model = {model!r} evaluates the materials once, and the {which} material "
                                 f"{mat!r} has temperature tables ({', '.join(keys)}): use model = \"dem\" or "
                                 f"\"dem_surrogate\", which evaluate them at each impact's particle and wall "
                                 f"temperature, or a material with constant properties")
        accepted = inspect.signature(cls).parameters
        unused = sorted(set(overrides) - set(accepted))
        if unused:
            raise SceneError(f"[wall] {unused} do not apply to the {model!r} model (it takes "
                             f"{', '.join(k for k in accepted if k not in ('self',))})")
        plugin = cls.from_names(particle, wall, scene.library, **overrides)
    return PluginWall(plugin, name=f"{model}:{name}", wall_temperature=tw, roughness=rough)


def _progress(done: int, total: int, impacts: int, t0: float, stream) -> None:
    if stream is None:
        return
    rate = done / max(time.perf_counter() - t0, 1e-9)
    width = 30
    fill = int(width * done / max(total, 1))
    stream.write(f"\r[{'#' * fill}{'.' * (width - fill)}] {done}/{total} particles, {impacts} impacts, "
                 f"{rate:,.0f} particles/s")
    stream.flush()


def make_tracker(scene: Scene, flow: FlowField, types: dict, models: dict, seed: int) -> Tracker:
    """The run's tracker, from the scene's [physics] and [numerics]."""
    ph, nu = scene.physics, scene.numerics
    try:
        return _tracker(scene, flow, types, models, seed, ph, nu)
    except TrackingInputError as exc:
        if str(exc).startswith("mean_free_path"):  # the kinetic law found no usable temperature in the flow
            raise SceneError(f"[physics] {exc}") from None
        raise


def _tracker(scene, flow, types, models, seed, ph, nu) -> Tracker:
    return Tracker(
        flow, patch_types=types, drag=ph["drag"], slip_correction=ph["slip_correction"],
        mean_free_path=_mean_free_path(scene), gravity=ph["gravity"], lift="saffman_mei" if ph["lift"] else None,
        magnus=ph["magnus"], rotational_drag=ph["magnus"], wall_models=models, scheme=nu["integrator"],
        courant=nu["courant"], tol=nu["tolerance"], max_time=nu["max_time"], max_steps=nu["max_steps"],
        dispersion=None if ph["dispersion"] == "none" else ph["dispersion"],
        turbulence={key: scene.flow[key] for key in ("k", "epsilon", "omega") if scene.flow[key] is not None},
        dispersion_time_scale=ph["dispersion_time_scale"], dispersion_lifetime=ph["dispersion_lifetime"],
        seed=seed, temperature=scene.flow["temperature"],
        gas_conductivity=scene.flow["gas_conductivity"], gas_heat_capacity=scene.flow["gas_heat_capacity"],
        thermophoresis=ph["thermophoresis"], brownian=ph["brownian"],
        particle_conductivity=scene.library.material(scene.particles["material"]).thermal_conductivity,
        periodic=scene.boundaries["periodic"], near_wall_velocity=ph["near_wall_velocity"],
        rotating_frame=ph["rotating_frame"], rotating_zones=ph["rotating_zones"],
    )


#: Runs of at most this many particles keep every particle's final state in memory (RunResult.track and
#: RunResult.impacts); larger runs keep only the files, so that memory does not grow with the cloud.
KEEP_LIMIT = 100_000


def run_scene(scene: Scene, output_dir=None, count=None, seed=None, progress=sys.stderr, chunk_size=None,
              pictures: bool | None = None, resume: bool = False, scheduler: str | None = None,
              keep: bool | None = None) -> RunResult:
    """Run a scene in chunks of ``chunk_size`` particles (default ``[output] chunk_size``), each tracked,
    checkpointed in the output directory's working folder and merged into the outputs as it completes.
    ``resume``: continue the checkpoint of a killed run with the same scene, count and seed. ``scheduler``:
    track the chunks on Dask workers ('local:N' or 'tcp://host:port', :mod:`coupling.distributed`).
    ``keep`` (default: at most :data:`KEEP_LIMIT` particles): RunResult.track and .impacts in memory."""
    from .chunks import Checkpoint, Merger
    from .engine import Engine, RunSpec

    t_start = time.perf_counter()
    out = Path(output_dir or scene.output["directory"])
    if count is not None:
        check_count(count, scene.particles, "--count")
    if seed is not None:
        check_seed(seed, "--seed")
    chunk_size = scene.output["chunk_size"] if chunk_size is None else chunk_size
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1:
        raise SceneError(f"--chunk-size must be an integer >= 1, got {chunk_size!r}")
    cluster = None
    if scheduler is not None:
        from .distributed import parse_scheduler

        cluster = parse_scheduler(scheduler)  # dask installed, address well formed: before any work
    _compile_notice(scene, progress)
    n_total = (scene.particles["count"] if count is None else count) * len(scene.particles["diameters"])
    keep = n_total <= KEEP_LIMIT if keep is None else keep
    spec = RunSpec(scene, count, seed, keep=keep)
    if cluster is not None:
        from .distributed import DaskSession

        cluster = DaskSession(cluster, spec)  # the workers build their engines while this process builds its own
    try:
        engine = Engine(spec)  # reads the flow, builds wall models and tracker, checks the injection
        if progress is not None:
            for note in engine.notes:
                progress.write(f"note: {note}\n")
        plan = engine.chunks(chunk_size)
        models = engine.models
        staging = StagedOutput(out, resume=resume)  # checks that the directory is writable before any tracking
    except BaseException:
        if cluster is not None:
            cluster.close()
        raise
    merger = None
    try:
        ckpt = Checkpoint(staging.folder, _fingerprint(scene, engine, chunk_size, count, seed), resume)
    except InputError:  # another run's checkpoint: leave it as it is
        staging.keep()
        staging.discard()
        if cluster is not None:
            cluster.close()
        raise
    try:
        if resume and progress is not None:
            progress.write(f"resuming: {ckpt.resumed} of {len(plan)} chunks are checkpointed\n" if ckpt.resumed
                           else "resuming: no checkpoint of this run; starting from the beginning\n")
        _die_here_for_tests("tracking")
        t_track = time.perf_counter()
        merger = Merger(staging.folder, engine, _run_attributes(scene, models), keep)
        if cluster is None:
            _run_in_process(engine, plan, ckpt, merger, progress)
        else:
            from .distributed import run_on_dask

            run_on_dask(cluster, plan, ckpt, merger, progress, engine.n)
        merger.close()
        phases = {"set_up": round(t_track - t_start, 3), "tracking": round(time.perf_counter() - t_track, 3)}
        tmp = staging.folder
        mass_c = engine.class_mass
        dep = merger.deposition(scene.particles["mass_flow_rate"], mass_c)
        dep.field_data["flow_direction"] = flow_direction(engine.flow, engine.types)
        dep.field_data["thin_axis"] = np.array([engine.flow.thin_axis], np.int64)
        dep.field_data["injected"] = np.array([engine.n], np.int64)
        dep.field_data["stuck_total"] = np.array([int(merger.fate_c[:, 1].sum())], np.int64)
        boundary = _boundary(engine.flow, engine.types)
        summary = _summary(scene, merger, models, time.perf_counter() - t_start, engine.n, dep, mass_c,
                           engine.notes, len(plan))
        summary["phase_times_s"] = phases
        dep.save(tmp / "deposition.vtp")
        _die_here_for_tests("writing")
        boundary.save(tmp / "boundary.vtp")
        if engine.trajectories:
            _trajectory_lines(tmp, engine.tracker.ptab)
        write_collection(tmp / "results.vtm", ["deposition.vtp", "boundary.vtp"]
                         + (["trajectories.vtp"] if engine.trajectories else []))
        if scene.output["picture"] if pictures is None else pictures:
            _pictures(scene, dep, boundary, summary, tmp, progress)
        track, impacts = _kept(merger, engine) if keep else (None, None)
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2))
        _die_here_for_tests("written")
        staging.commit()
    except KeyboardInterrupt:
        staging.keep()  # the checkpoint stays for --resume
        raise
    finally:
        if merger is not None:
            merger.close()
        if cluster is not None:
            cluster.close()
        staging.discard()
    return RunResult(scene, out, summary, track, impacts, dep)


def _run_in_process(engine, plan, ckpt, merger, progress) -> None:
    """Track the chunks one after another in this process (numba threads within each), each checkpointed
    and then merged; chunks of a resumed run that are checkpointed are merged from their files."""
    t0 = time.perf_counter()
    done = 0
    for k, (b0, b1) in enumerate(plan):
        if ckpt.has(k):
            chunk = ckpt.load(k)
        else:
            chunk = engine.track(b0, b1)
            ckpt.save(k, chunk)
            _die_here_for_tests(f"chunk-{k + 1}")
        merger.add(chunk)
        _die_here_for_tests(f"merged-{k + 1}")
        done += int(chunk["n"])
        _progress(done, engine.n, merger.n_impacts, t0, progress)
    if progress is not None:
        progress.write("\n")


def _fingerprint(scene, engine, chunk_size, count, seed) -> dict:
    """What makes a checkpoint's chunks this run's: a resumed run must be the same run."""
    from bouncestick import __version__

    from .injection import BLOCK

    f = scene.flow["file"]
    st = f.stat() if f.is_file() else None
    return {"scene": str(scene.path), "scene_text": scene.path.read_text() if scene.path.is_file() else "",
            "count": engine.injector.count, "seed": engine.injector.seed, "chunk_size": chunk_size, "block": BLOCK,
            "version": __version__, "flow": [str(f), st.st_size if st else 0, st.st_mtime_ns if st else 0]}


def _trajectory_lines(folder: Path, periodic=None) -> None:
    """trajectories.vtp from the run's trajectories.h5 (the samples are bounded by [output]
    trajectory_particles, not by the cloud); lines break where a particle went through a periodic pair."""
    import h5py

    from .outputs import write_trajectory_lines

    with h5py.File(folder / "trajectories.h5") as f:
        g = f["trajectories"]
        pid, t, xyz, d = (g[k][()] for k in ("particle", "time", "position", "diameter"))
    write_trajectory_lines(folder / "trajectories.vtp", pid, t, xyz, d, periodic)


def _kept(merger, engine):
    """RunResult.track (a TrackResult of every particle) and .impacts (the impacts.h5 columns) of a small run."""
    from tracking.fates import ImpactLog, TrackResult

    parts = merger.kept

    def cat(key, empty):
        arrays = [p[key] for p in parts if key in p]
        return np.concatenate(arrays) if arrays else empty

    impacts = {k: cat(f"imp_{k}", np.zeros(0)) for k in IMPACT_UNITS}
    log = ImpactLog(particle=impacts["particle"], time=impacts["time"], position=impacts["position"],
                    face=impacts["face"], patch=impacts["patch"], diameter=impacts["diameter"],
                    velocity=impacts["velocity_in"], wall_normal=cat("trk_wall_normal", np.zeros((0, 3))),
                    speed=impacts["speed"], normal_speed=cat("trk_normal_speed", np.zeros(0)), angle=impacts["angle"],
                    stuck=impacts["stuck"], patch_names=engine.flow.patch_names)
    spin = cat("spin", None) if engine.tracker.spin_on else None
    track = TrackResult(cat("fate", None), cat("patch", None), cat("face", None), cat("position", None),
                        cat("velocity", None), cat("time", None), cat("steps", None),
                        cat("lost_reason_all", None).astype(object), log, engine.flow.patch_names, spin, {})
    track.temperature = cat("temperature", None) if engine.tracker.temperature is not None else None
    return track, impacts


def _pictures(scene, dep, boundary, summary, folder: Path, progress=None) -> None:
    """deposition.png (the 3-D map, the same picture as ``bouncestick show``), deposition_profile.png/.csv
    (2-D walls, bodies and ducts of revolution, other ducts) and capture_efficiency.png/.csv; a note in the
    summary (and on ``progress``) when a duct that branches gets no profile."""
    from .pictures.capture import plot_capture_efficiency
    from .pictures.duct_path import rim_counts
    from .pictures.profiles import plot_profiles
    from .pictures.render import render_map

    if dep.n_cells:  # no wall patch: no map to draw (a 2-D section without VTK; render_map converts for VTK)
        render_map(dep, folder / "deposition.png", boundary=boundary)
        if not plot_profiles(dep, folder / "deposition_profile.png", boundary=boundary):
            rims = rim_counts(dep, boundary)
            if min(rims) >= 1 and max(rims) > 1:
                note = (f"no deposition_profile.png: the walls run from {rims[0]} inlet rim(s) to {rims[1]} outlet "
                        f"rim(s), and a duct that branches or merges has no one distance along it (docs/scenes.md)")
                summary["notes"].append(note)
                if progress is not None:
                    progress.write(f"note: {note}\n")
    name = f"{scene.path.parent.name}/{scene.path.name}"
    plot_capture_efficiency(summary["per_diameter"], folder / "capture_efficiency.png",
                            folder / "capture_efficiency.csv", title=name)


def boundary_surface(flow, faces, area=True):
    """The flow's boundary faces ``faces`` (tracker face ids) as PolyData polygons with 'patch' (and 'area')."""
    tm = flow.mesh
    return face_surface(tm.points, tm.face_verts, tm.face_vert_start, faces, flow.face_patch[faces],
                        flow.patch_names, tm.face_area[faces] if area else None)


def flow_direction(flow, types) -> np.ndarray:
    """Unit vector of the mean flow: the flux-weighted mean velocity just inside the inlet faces, else the
    mean velocity of the field; zero where there is no inlet and the field's mean velocity is under
    NO_MEAN_FLOW of its mean speed (a closed vessel: OpenFOAM's mixerVessel2D tutorial, 1.6e-7 of 1.8 m/s, had
    its section turned 45 degrees after that residue and drawn with diagonal axes). A zero direction is "no flow
    direction" to the pictures (``mapdata.flow_direction``)."""
    inlets = [flow.patch_names.index(p) for p, k in types.items() if k == "inlet"]
    faces = np.flatnonzero(np.isin(flow.face_patch, inlets))
    u = None
    if faces.size:
        tm = flow.mesh
        x = tm.face_centre[faces] + tm.face_normal[faces] * 1e-3 * np.sqrt(tm.face_area[faces])[:, None]
        uf = flow.velocity_at(x)
        ok = np.all(np.isfinite(uf), axis=1)
        w = tm.face_area[faces] * np.abs(np.einsum("ij,ij->i", uf, tm.face_normal[faces]))
        if ok.any() and w[ok].sum() > 0:
            u = (uf[ok] * w[ok, None]).sum(axis=0)
    if u is None or np.linalg.norm(u) == 0:
        u = np.nanmean(flow.U, axis=0) if len(flow.U) else np.zeros(3)
        speed = float(np.nanmean(np.linalg.norm(flow.U, axis=1))) if len(flow.U) else 0.0
        if not faces.size and np.linalg.norm(u) <= NO_MEAN_FLOW * speed:
            return np.zeros(3)
    norm = np.linalg.norm(u)
    return u / norm if norm > 0 else np.array([1.0, 0.0, 0.0])


NO_MEAN_FLOW = 0.05  # a field with no inlet whose mean velocity is under this share of its mean speed has no direction


def _boundary(flow, types):
    """All boundary faces of the flow (context for pictures and ParaView), with 'patch' and 'patch_type'."""
    surf = boundary_surface(flow, np.arange(flow.mesh.n_faces), area=False)
    code = {k: i for i, k in enumerate(PATCH_TYPE_CODES)}
    kind = np.array([code[types[name]] for name in flow.patch_names], np.int64)
    surf.cell_data["patch_type"] = kind[flow.face_patch]
    surf.field_data["patch_types"] = np.array(PATCH_TYPE_CODES, dtype=str)
    return surf


PATCH_TYPE_CODES = ("wall", "inlet", "outlet", "symmetry", "periodic")  # boundary.vtp 'patch_type' values 0..4


def _run_attributes(scene, models) -> dict:
    """Root attributes of impacts.h5: what produced the file."""
    from bouncestick import __version__

    return {"bouncestick_version": __version__, "scene_path": str(scene.path),
            "scene": scene.path.read_text() if scene.path.is_file() else "",
            "wall_models": {p: {"model": scene.wall["patches"].get(p, scene.wall)["model"],
                                "parameters": repr(getattr(m, "plugin", getattr(m, "model", m)))}
                            for p, m in models.items()}}


def _summary(scene, merger, models, wall_time, n, dep, class_mass, notes, n_chunks) -> dict:
    """summary.json from the merged tallies (counts are exact; masses are counts times the class's mass)."""
    from bouncestick import __version__
    from tracking.fates import FATES

    mdot = scene.particles["mass_flow_rate"]
    injected_mass = float(merger.count * class_mass.sum())
    dpatch = np.asarray(dep.cell_data["patch"])
    area = np.asarray(dep.cell_data["area"])
    names = merger.names
    per_patch = {}
    for i, name in enumerate(names):
        row = {"impacts": int(merger.impacts_pc[i].sum()), "stuck": int(merger.stuck_pc[i].sum()),
               "escaped": int(merger.escaped_pc[i].sum())}
        if np.any(dpatch == i):  # a wall patch on the map
            a = float(area[dpatch == i].sum())
            m = float(merger.stuck_pc[i] @ class_mass)
            row.update({"area_m2": a, "stuck_mass_kg": m, "capture_efficiency": row["stuck"] / max(n, 1),
                        "mass_capture_efficiency": m / injected_mass if injected_mass > 0 else 0.0})
            if mdot is not None:
                row["mean_deposition_flux_kg_m2_s"] = mdot * m / injected_mass / a
        per_patch[name] = row
    per_d = []
    for k, d in enumerate(scene.particles["diameters"]):
        row = {"diameter": d, "injected": int(merger.fate_c[k].sum())}
        for i, fate in enumerate(FATES):
            row[fate] = int(merger.fate_c[k, i])
        row["capture_efficiency"] = row["stuck"] / max(row["injected"], 1)
        row["per_patch"] = {name: {"impacts": int(merger.impacts_pc[i, k]), "stuck": int(merger.stuck_pc[i, k]),
                                   "escaped": int(merger.escaped_pc[i, k])} for i, name in enumerate(names)}
        per_d.append(row)
    resolved, seconds, out_of_range = merger.model_stats
    fates = merger.fate_c.sum(axis=0)
    surrogate_ranges = {}  # the trained ranges of each DEM-surrogate wall: what its clamped impacts were outside of
    for patch, model in models.items():
        plugin = getattr(model, "plugin", None)
        if getattr(plugin, "axes", None) is not None and hasattr(plugin, "ranges"):
            units = {"diameter": "_m", "speed": "_m/s", "angle": "_deg", "spin_ratio": ""}
            keys = ["diameter", "speed", "angle"] + ["spin_ratio"] * ("spin_ratio" in plugin.axes)
            keys += [k for k in plugin.ranges if "temperature" in k]  # tables' temperature axes, K
            surrogate_ranges[patch] = {k + units.get(k, "_K"): list(plugin.ranges[k]) for k in keys}
    from bouncestick import jit

    out = {
        "completed": True, "bouncestick_version": __version__,
        "kernels": {"aot": "ahead-of-time module", "jit": "numba"}[jit.MODE],
        "kernels_not_ahead_of_time": jit.missed(),
        "scene": str(scene.path), "injected": int(n),
        "fates": {k: int(fates[FATES.index(k)]) for k in ("stuck", "escaped", "active", "lost")},
        "per_patch": per_patch, "per_diameter": per_d, "wall_time_s": round(wall_time, 3),
        "impacts": merger.n_impacts, "wall_model_impacts_per_s": resolved / seconds if seconds else None,
        "impacts_outside_validity_range": int(out_of_range), "chunks": n_chunks,
        "lost_particles": [{"reason": r, "position": p} for r, p in merger.lost],
        "notes": list(notes),
    }
    if surrogate_ranges:
        out["surrogate_trained_ranges"] = surrogate_ranges
    return out


def fates_table(summary: dict) -> str:
    f = summary["fates"]
    lines = [f"{'fate':<10}{'count':>10}", *(f"{k:<10}{v:>10}" for k, v in f.items()),
             f"{'injected':<10}{summary['injected']:>10}"]
    return "\n".join(lines)


__all__ = ["InputError", "RunResult", "fates_table", "run_scene"]
