"""Scene files (TOML): what to track, through which flow, with which wall model. See docs/scenes.md.

>>> import tempfile, pathlib
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> _ = (d / "scene.toml").write_text('''
... [flow]
... file = "flow.vtu"
... [particles]
... material = "quartz"
... diameters = [1e-6, 5e-6]
... injection = { points = [[0.0, 0.0, 0.0]] }
... [wall]
... model = "stick"
... ''')
>>> scene = load_scene(d / "scene.toml")
>>> scene.particles["count"], scene.flow["file"].name, scene.wall["model"]  # count: one per point
(1, 'flow.vtu', 'stick')
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bouncestick.errors import InputError
from bouncestick.materials import Library, load_library

from .schema import (
    REQUIRED,
    Key,
    SceneError,
    in_range,
    list_of_str,
    non_negative,
    one_of,
    positive,
    validate,
    vector3,
)

#: Most particles (count x diameter classes) one run may track. A run streams its cloud in chunks (memory does
#: not grow with it, docs/large_clouds.md), but its checkpoint and impacts.h5 do, by ~0.1-1 kB per particle on
#: disk, and at ~1e3 particles/s per core 1e7 particles are already hours. Track a larger cloud as several runs
#: with different seeds.
MAX_PARTICLES = 10_000_000


def _flow_property(unit):
    def check(v):
        if isinstance(v, str):
            return None if v.strip() else "must be a number or an array name, not empty"
        return None if v > 0 and math.isfinite(v) else f"must be > 0 ({unit}) or an array name"
    return check


#: [flow] viscosity = { law = ... }: the laws and their keys (tracking/gas.py)
VISCOSITY_LAWS = {"sutherland": {"As", "Ts", "temperature"}}
#: [physics] mean_free_path = { law = ... }: the laws and their keys (tracking/gas.py)
MEAN_FREE_PATH_LAWS = {"kinetic": {"gas_constant", "temperature"}}


def _law_table(v, laws, numbers):
    """What every { law = ... } table must satisfy: a known law, only its keys, ``numbers`` (key: unit) > 0
    where given, a temperature array name where given; the error, or None."""
    law = v.get("law")
    if law not in laws:
        return f"as a table needs law = one of {', '.join(map(repr, laws))}"
    unknown = sorted(set(v) - laws[law] - {"law"})
    if unknown:
        return f"has the unknown key {unknown[0]!r} (known: law, {', '.join(sorted(laws[law]))})"
    for key, unit in numbers.items():
        x = v.get(key, 1.0)
        if isinstance(x, bool) or not isinstance(x, int | float) or not (math.isfinite(x) and x > 0):
            return f"{key} must be a number > 0 ({unit})"
    t = v.get("temperature", "T")
    if not (isinstance(t, str) and t.strip()):
        return "temperature must be the name of the flow's temperature array (K)"
    return None


def _viscosity(v):
    """[flow] viscosity: a number (Pa s), an array name, or { law = "sutherland", As, Ts, temperature }."""
    if not isinstance(v, dict):
        return _flow_property("Pa s")(v)
    err = _law_table(v, VISCOSITY_LAWS, {"As": "Pa s/K^0.5", "Ts": "K"})
    if err is None and ("As" in v) != ("Ts" in v):
        err = "needs both As (Pa s/K^0.5) and Ts (K), or neither (then read from the OpenFOAM case)"
    return err


def _mean_free_path(v):
    """[physics] mean_free_path: a number (m), or { law = "kinetic", gas_constant, temperature }."""
    if not isinstance(v, dict):
        return positive(v)
    return _law_table(v, MEAN_FREE_PATH_LAWS, {"gas_constant": "J/kg/K; air 287.05"})


def _count(v):
    return None if v >= 1 else "must be an integer >= 1 (particles per diameter class)"


def _seed(v):
    return None if v >= 0 else "must be an integer >= 0"


#: largest [wall] roughness angle_std_deg (degrees) accepted: a rougher wall is not a small tilt of a plane
MAX_ROUGHNESS_STD_DEG = 45.0


def _roughness(v):
    """[wall] roughness = { angle_std_deg = ... } (coupling/roughness.py)."""
    if set(v) != {"angle_std_deg"}:
        return "must be a table with exactly one key, angle_std_deg (degrees)"
    s = v["angle_std_deg"]
    ok = isinstance(s, int | float) and not isinstance(s, bool) and math.isfinite(s)
    if not (ok and 0 <= s <= MAX_ROUGHNESS_STD_DEG):
        return f"angle_std_deg must be a number in [0, {MAX_ROUGHNESS_STD_DEG:g}] (degrees)"
    return None


WALL_MODELS = ("dem", "dem_surrogate", "stick", "restitution", "specular", "critical_velocity", "osu")

FLOW = {
    "file": Key(str, REQUIRED),
    "velocity": Key(str, "U"),
    "density": Key((float, str), 1.2, _flow_property("kg/m3")),
    "viscosity": Key((float, str, dict), 1.81e-5, _viscosity),
    "patch_files": Key(dict, {}),
    "patch_array": Key(str, None),
    "cell_data": Key(str, "interpolate", one_of("interpolate", "as_given")),
    # RANS turbulence, for [physics] dispersion: k with epsilon or omega (array names, point or cell data)
    "k": Key(str, "k"),
    "epsilon": Key(str, None),
    "omega": Key(str, None),
    # gas temperature (K, point or cell data) for the particle heating; gas conductivity and heat capacity (air)
    "temperature": Key(str, None),
    "gas_conductivity": Key(float, 0.0257, positive),  # W/m/K
    "gas_heat_capacity": Key(float, 1005.0, positive),  # J/kg/K
    "cache": Key(bool, True),  # the prepared-mesh cache (tracking/cache.py); false: prepare from the files
}
BOUNDARIES = {k: Key(list, [], list_of_str) for k in ("walls", "outlets", "inlets", "symmetry")}

BOUNDARIES["periodic"] = Key(list, [])  # pairs, each checked by tracking.periodic.PeriodicPair.parse at load
PARTICLES = {
    "material": Key(str, REQUIRED),
    "diameters": Key((list, dict), REQUIRED),
    "count": Key(int, 1000, _count),
    "injection": Key(dict, REQUIRED),
    "velocity": Key((str, list), "fluid"),
    "seed": Key(int, 1, _seed),
    "mass_flow_rate": Key(float, None, positive),
    "temperature": Key(float, None, positive),  # K at injection (default: the gas temperature there)
}
DISTRIBUTION = {
    "distribution": Key(str, "lognormal", one_of("lognormal")),
    "median": Key(float, REQUIRED, positive),
    "gsd": Key(float, REQUIRED, lambda v: None if v >= 1 else "must be >= 1"),
    "count": Key(int, REQUIRED, lambda v: None if 1 <= v <= MAX_PARTICLES else
                 f"must be an integer in [1, {MAX_PARTICLES:.0e}] (diameter classes)"),
}
def _rotating_frame(v):
    from tracking.errors import InputError
    from tracking.frame import RotatingFrame

    if isinstance(v, str):
        return None if v == "case" else "must be 'case' or a table { omega = rad/s, axis = [...], origin = [...] }"
    try:
        RotatingFrame.parse(v, where="[physics] rotating_frame")
    except InputError as e:
        return str(e).removeprefix("[physics] rotating_frame: ").removeprefix("[physics] rotating_frame ")
    return None


PHYSICS = {
    "drag": Key(str, "schiller_naumann", one_of("stokes", "schiller_naumann")),
    "slip_correction": Key(bool, True),
    "mean_free_path": Key((float, dict), 6.8e-8, _mean_free_path),
    "gravity": Key(list, None, vector3),
    "lift": Key(bool, False),
    "magnus": Key(bool, False),
    # turbulent dispersion from the RANS k, epsilon/omega (tracking/dispersion); the run's [particles] seed
    "dispersion": Key(str, "none", one_of("none", "drw", "crw")),
    "dispersion_time_scale": Key(float, 0.15, positive),  # C_L in T_L = C_L k / epsilon
    "dispersion_lifetime": Key(str, "fixed", one_of("fixed", "random")),  # DRW eddy lifetime 2 T_L or Exp(T_L)
    # Talbot et al. (1980) force from grad T: needs [flow] temperature and the particle's thermal_conductivity
    "thermophoresis": Key(bool, False),
    # Li & Ahmadi (1992) Brownian motion at the gas temperature: needs [flow] temperature; the run's seed
    "brownian": Key(bool, False),
    # the plain linear interpolation, or in the tets on a wall a wall-normal velocity ~ d^2 (continuity at a no-slip
    # wall; tracking/push.py _wall_normal_quadratic, docs/tracking.md "Near-wall velocity")
    "near_wall_velocity": Key(str, "linear", one_of("linear", "quadratic")),
    # the flow's velocities are relative to a frame turning at omega [rad/s] (or rpm) about axis through origin, or
    # 'case': an OpenFOAM SRF case's constant/SRFProperties; the particles are tracked in it (tracking/frame.py)
    "rotating_frame": Key((dict, str), None, _rotating_frame),
    # 'case': the MRF zones of the OpenFOAM case folder the flow is read from (constant/MRFProperties and
    # polyMesh/cellZones): each zone's particles tracked in its turning frame, the frozen-rotor model
    "rotating_zones": Key(str, None, one_of("case")),
}
WALL_COMMON = {
    "model": Key(str, "dem", one_of(*WALL_MODELS)),
    "material": Key(str, None),
    "e_n": Key(float, 0.9, lambda v: None if 0 <= v <= 1 else "must be in [0, 1]"),
    "e_t": Key(float, 0.9, lambda v: None if 0 <= v <= 1 else "must be in [0, 1]"),
    "e0": Key(float, None, in_range(0, 1, lo_open=True)),
    "work_of_adhesion": Key(float, None, non_negative),
    "friction": Key(float, None, non_negative),
    "yield_stress": Key(float, None, positive),
    "fdt": Key(float, None, in_range(0, 0.05, lo_open=True)),
    "integrator": Key(str, None, one_of("adaptive", "verlet")),  # bouncestick.model.INTEGRATORS
    "tolerance": Key(float, None, in_range(0, 0.1, lo_open=True)),
    "tangential": Key(str, None, one_of("cundall_strack", "mindlin")),  # DEM tangential law (docs/physics.md)
    "tangential_damping": Key(bool, None),  # DEM tangential dashpot eta_t = eta_n (default true)
    "temperature": Key(float, None, positive),  # K, the wall's (default: the [flow] temperature at the face)
    "roughness": Key(dict, None, _roughness),  # { angle_std_deg = ... }: stochastic impact angle (roughness.py)
    "without": Key(list, [], list_of_str),
    # dem_surrogate (bouncestick/surrogate.py): grid points in ln d, speed, angle, spin ratio; or a trained table
    "surrogate_resolution": Key(list, [10, 14, 12, 9], lambda v: None if len(v) == 4 and all(
        isinstance(k, int) and not isinstance(k, bool) and k >= 2 for k in v[:3]) and isinstance(v[3], int)
        and not isinstance(v[3], bool) and v[3] >= 1 else "must be 4 integers, >= 2 (>= 1 for the spin ratio)"),
    "surrogate_file": Key(str, None),  # HDF5 from `bouncestick surrogate train` (relative to the scene file)
    "surrogate_out_of_range": Key(str, "clamp", one_of("clamp", "error")),  # clamp: counted in summary.json
}
WALL = {**WALL_COMMON, "patches": Key(dict, {})}
NUMERICS = {
    "max_time": Key(float, 1.0, positive),
    "courant": Key(float, 0.3, positive),
    "max_steps": Key(int, 100_000, positive),
    "integrator": Key(str, "analytic2", one_of("analytic", "analytic2", "adaptive")),
    "tolerance": Key(float, 1e-6, positive),
}
OUTPUT = {
    "directory": Key(str, "results"),
    "trajectories": Key(bool, False),
    "trajectory_interval": Key(float, None, positive),
    # trajectories are recorded for the first trajectory_particles particles of each diameter class
    "trajectory_particles": Key(int, 100, positive),
    # particles tracked and held in memory at once (whole injection blocks): docs/large_clouds.md
    "chunk_size": Key(int, 20_000, positive),
    "picture": Key(bool, True),
}
TOP = {"flow", "boundaries", "particles", "physics", "wall", "numerics", "output", "materials", "pairs"}


@dataclass
class Scene:
    """A validated scene; paths are absolute."""

    path: Path
    flow: dict
    boundaries: dict
    particles: dict
    physics: dict
    wall: dict
    numerics: dict
    output: dict
    library: Library = field(repr=False, default=None)

    @property
    def output_dir(self) -> Path:
        return Path(self.output["directory"])


def check_particle_count(count, n_classes: int, where: str = "[particles] count") -> int:
    """``count`` particles per diameter class, ``n_classes`` classes: an integer >= 1, and at most
    :data:`MAX_PARTICLES` in all. ``where`` names the key (or the CLI flag) in the error."""
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise SceneError(f"{where} must be an integer >= 1 (particles per diameter class), got {count!r}")
    total = count * n_classes
    if total > MAX_PARTICLES:
        raise SceneError(
            f"{where} = {count} per diameter x {n_classes} diameter class{'es' if n_classes != 1 else ''} = "
            f"{total:.3g} particles, more than the {MAX_PARTICLES:.0e} one run may track (its memory stays "
            f"bounded, but its checkpoint and impacts.h5 grow with the cloud); "
            f"split the cloud into runs with different seeds")
    return count


def check_count(count, particles: dict, where: str = "[particles] count") -> int:
    """:func:`check_particle_count` for a validated [particles] table, and with explicit injection points a
    multiple of their number: every diameter class starts from the same points, each point count/len(points)
    times, in order."""
    check_particle_count(count, len(particles["diameters"]), where)
    pts = particles["injection"].get("points")
    if pts is not None and count % len(pts):
        n = len(pts)
        source = f" of {particles['injection']['points_file'].name}" if "points_file" in particles["injection"] \
            else ""
        raise SceneError(f"{where} = {count} is not a multiple of the {n} injection points{source}: every diameter "
                         f"class starts from each point count/{n} times; give {n}, {2 * n}, {3 * n}, ...")
    return count


def check_seed(seed, where: str = "[particles] seed") -> int:
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SceneError(f"{where} must be an integer >= 0, got {seed!r}")
    return seed


def lognormal_classes(median: float, gsd: float, count: int) -> list[float]:
    """``count`` equally probable diameter classes of a log-normal (number) distribution: the class
    medians d_i = median * gsd ** z_i with z_i the standard normal quantile of (i + 1/2)/count."""
    from statistics import NormalDist

    nd = NormalDist()
    return [median * gsd ** nd.inv_cdf((i + 0.5) / count) for i in range(count)]


def _diameters(value, where="particles") -> list[float]:
    if isinstance(value, dict):
        table = validate(value, DISTRIBUTION, f"{where}.diameters")
        return lognormal_classes(table["median"], table["gsd"], table["count"])
    if not value:
        raise SceneError(f"[{where}] diameters must not be empty")
    for d in value:
        if isinstance(d, bool) or not isinstance(d, int | float) or not (d > 0 and math.isfinite(d)):
            raise SceneError(f"[{where}] diameters must be numbers > 0 (metres), got {d!r}")
    return [float(d) for d in value]


INJECTION_KINDS = ("patch", "points", "points_file", "disk")


def _injection(value, base: Path, where="particles.injection") -> dict:
    """One of patch / points / points_file / disk, and wall_margin (m, default 0). A points_file is read here:
    its points are the injection's 'points' (an (n, 3) array), and 'points_file' keeps its path."""
    kinds = sorted(set(value) & set(INJECTION_KINDS))
    unknown = sorted(set(value) - set(INJECTION_KINDS) - {"wall_margin"})
    if len(kinds) != 1 or unknown:
        raise SceneError(f"[{where}] must have exactly one of 'patch', 'points', 'points_file', 'disk' (and "
                         f"optionally 'wall_margin'), got {sorted(value)}")
    margin = value.get("wall_margin", 0.0)
    if isinstance(margin, bool) or not isinstance(margin, int | float) or not (math.isfinite(margin) and margin >= 0):
        raise SceneError(f"[{where}] wall_margin must be a number >= 0 (m), got {margin!r}")
    out = {"wall_margin": float(margin)}
    if "patch" in value:
        if not isinstance(value["patch"], str):
            raise SceneError(f"[{where}] patch must be a string, got {value['patch']!r}")
        return {"patch": value["patch"], **out}
    if "points" in value:
        pts = value["points"]
        if not isinstance(pts, list) or not pts or any(vector3(p) if isinstance(p, list) else True for p in pts):
            raise SceneError(f"[{where}] points must be a non-empty list of [x, y, z], got {pts!r}")
        return {"points": np.array(pts, dtype=float).reshape(-1, 3), **out}
    if "points_file" in value:
        name = value["points_file"]
        if not isinstance(name, str) or not name.strip():
            raise SceneError(f"[{where}] points_file must be a file name, got {name!r}")
        file = (base / name).resolve()
        return {"points": read_points_file(file, f"[{where}] points_file {name!r}"), "points_file": file, **out}
    disk = validate(value["disk"], {"centre": Key(list, REQUIRED, vector3), "normal": Key(list, REQUIRED, vector3),
                                    "radius": Key(float, REQUIRED, positive)}, f"{where}.disk")
    if math.hypot(*disk["normal"]) == 0:
        raise SceneError(f"[{where}.disk] normal must not be zero")
    return {"disk": disk, **out}


def read_points_file(path: Path, what: str) -> np.ndarray:
    """Injection points (n, 3) from a CSV file (.csv, .txt: columns x, y, z; a header row naming them is
    optional and then picks those columns; blank lines and lines starting with '#' are skipped) or the points
    of any file pyvista reads (.vtp, .vtu, .vtk, .ply, ...). Errors name ``what`` (the key and file) and the
    bad line or point."""
    if not path.is_file():
        raise SceneError(f"{what}: file not found: {str(path)!r}")
    if path.suffix.lower() in (".csv", ".txt"):
        pts = _read_points_csv(path, what)
    else:
        pts = _read_points_vtk(path, what)
        bad = np.flatnonzero(~np.all(np.isfinite(pts), axis=1))
        if bad.size:
            raise SceneError(f"{what}: {bad.size} points are not finite, first point {bad[0]} "
                             f"{pts[bad[0]].tolist()}")
    if len(pts) == 0:
        raise SceneError(f"{what}: the file has no points")
    return pts


def _read_points_csv(path: Path, what: str) -> np.ndarray:
    import csv

    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(f"{what}: cannot read the file: {exc}") from None
    fast = _points_csv_numbers(text)
    if fast is not None:
        return fast
    rows = [(n, row) for n, row in enumerate(csv.reader(text.splitlines()), start=1)
            if row and any(c.strip() for c in row) and not row[0].lstrip().startswith("#")]
    cols = (0, 1, 2)
    if rows:
        n, first = rows[0]
        try:
            [float(c) for c in first]
        except ValueError:  # a header: it must name the x, y and z columns
            cols = _xyz_columns(first)
            if cols is None:
                raise SceneError(f"{what}: line {n}: the header {first} does not name columns x, y, z (or give "
                                 f"three numbers per line without a header)") from None
            rows = rows[1:]
    out = np.empty((len(rows), 3))
    for i, (n, row) in enumerate(rows):
        if cols == (0, 1, 2) and len(row) != 3 or len(row) <= max(cols):
            raise SceneError(f"{what}: line {n} has {len(row)} value{'s' if len(row) != 1 else ''}, expected "
                             f"{'3 (x, y, z)' if cols == (0, 1, 2) else 'one per header column'}: {','.join(row)!r}")
        for k, c in enumerate(cols):
            cell = row[c].strip()
            try:
                v = float(cell)
            except ValueError:
                raise SceneError(f"{what}: line {n}: {'xyz'[k]} = {cell!r} is not a number") from None
            if not math.isfinite(v):
                raise SceneError(f"{what}: line {n}: {'xyz'[k]} = {cell!r} is not finite")
            out[i, k] = v
    return out


def _xyz_columns(header) -> tuple[int, int, int] | None:
    """The indices of the x, y and z columns a header row names (any case, spaces around), or None."""
    names = [c.strip().lower() for c in header]
    return tuple(names.index(k) for k in "xyz") if {"x", "y", "z"} <= set(names) else None


def _points_csv_numbers(text: str) -> np.ndarray | None:
    """The common points file read by numpy at once: finite numbers only, three a line, or the columns an x, y, z
    header first names. None for anything else (comments, quotes, a bad line), which the line-by-line reader
    then reads or names the line at fault. 10^5 starts: 0.13 s here, 0.54 s line by line (the 20 000-parcel
    OpenFOAM benchmark's 5 000: 50 ms of its 1.7 s)."""
    import io

    body = text.lstrip()
    if not body or "#" in body or '"' in body:
        return None
    first = body.split("\n", 1)[0].split(",")
    try:
        [float(c) for c in first]
        cols, skip = None, 0
    except ValueError:
        cols, skip = _xyz_columns(first), 1
        if cols is None:
            return None
    try:
        pts = np.loadtxt(io.StringIO(body), delimiter=",", skiprows=skip, usecols=cols, ndmin=2, dtype=float)
    except ValueError:
        return None
    if pts.shape[1] != 3 or not len(pts) or not np.isfinite(pts).all():
        return None
    return np.ascontiguousarray(pts)


def _read_points_vtk(path: Path, what: str) -> np.ndarray:
    import pyvista as pv

    from tracking.flow import _quiet_readers

    with _quiet_readers() as printed:
        try:
            data = pv.read(path)
        except Exception as exc:  # VTK and pyvista raise several types on a corrupt or unknown file
            data, failure = None, (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        else:
            failure = None
    errors = printed["vtk"] or ([failure] if failure else [])
    if errors or data is None:
        raise SceneError(f"{what}: cannot read the file: {errors[0] if errors else 'no data'} (give a CSV of x, y, z "
                         f"or a file pyvista reads)")
    if isinstance(data, pv.MultiBlock):
        data = data.combine()
    return np.asarray(data.points, dtype=float).reshape(-1, 3)


def _check_thermal_physics(physics: dict, flow: dict, mat, name: str) -> None:
    """[physics] switches that need the gas temperature field, and what else each needs."""
    for key in ("thermophoresis", "brownian"):
        if physics.get(key) and flow["temperature"] is None:
            raise SceneError(f"[physics] {key} = true needs a gas temperature: give [flow] temperature (array name)")
    if physics["thermophoresis"] and not (isinstance(mat.thermal_conductivity, float)
                                          and math.isfinite(mat.thermal_conductivity)):
        raise SceneError(f"[physics] thermophoresis = true needs the particle's thermal_conductivity (W/m/K, one "
                         f"number) in [materials.{name}]")


def load_scene(path, overrides: dict | None = None) -> Scene:
    """Read and validate a scene file. ``overrides`` maps 'table.key' to a value (e.g. CLI --count)."""
    path = Path(path).resolve()
    if not path.is_file():
        raise SceneError(f"scene file not found: {str(path)!r}")
    try:
        doc = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{path.name}: not valid TOML: {exc}") from None
    for dotted, value in (overrides or {}).items():
        table, key = dotted.split(".")
        doc.setdefault(table, {})[key] = value
    unknown = sorted(set(doc) - TOP)
    if unknown:
        raise SceneError(f"unknown table [{unknown[0]}] (known: {', '.join(sorted(TOP))})")
    base = path.parent
    flow = validate(doc.get("flow"), FLOW, "flow") if "flow" in doc else validate({}, FLOW, "flow")
    flow["file"] = (base / flow["file"]).resolve()
    if flow["epsilon"] is not None and flow["omega"] is not None:
        raise SceneError("[flow] give epsilon or omega, not both")
    if not isinstance(flow["patch_files"], dict) or not all(isinstance(v, str) and v.strip()
                                                            for v in flow["patch_files"].values()):
        raise SceneError(f"[flow] patch_files must be a table of name = \"file\", got {flow['patch_files']!r}")
    flow["patch_files"] = {k: (base / v).resolve() for k, v in flow["patch_files"].items()}
    boundaries = validate(doc.get("boundaries", {}), BOUNDARIES, "boundaries")
    from tracking.errors import InputError as PairError
    from tracking.periodic import PeriodicPair

    try:
        boundaries["periodic"] = [PeriodicPair.parse(item, "pair") for item in boundaries["periodic"]]
    except PairError as exc:
        raise SceneError(f"[boundaries] periodic {exc}") from None
    seen: dict[str, str] = {}
    for kind, names in boundaries.items():
        if kind == "periodic":  # pairs: the patches of each
            names = [n for pair in names for n in (pair.a, pair.b)]
        for name in names:
            if name in seen:
                raise SceneError(f"[boundaries] patch {name!r} is listed in both {seen[name]} and {kind}")
            seen[name] = kind
    particles = validate(doc.get("particles"), PARTICLES, "particles") if "particles" in doc else \
        validate({}, PARTICLES, "particles")
    particles["diameters"] = _diameters(particles["diameters"])
    particles["injection"] = _injection(particles["injection"], base)
    if "points" in particles["injection"] and "count" not in doc.get("particles", {}):
        particles["count"] = len(particles["injection"]["points"])  # one particle per point and diameter
    check_count(particles["count"], particles)
    v = particles["velocity"]
    if isinstance(v, str) and v != "fluid" or isinstance(v, list) and vector3(v):
        raise SceneError(f"[particles] velocity must be \"fluid\" or [ux, uy, uz], got {v!r}")
    physics = validate(doc.get("physics", {}), PHYSICS, "physics")
    wall = validate(doc.get("wall", {}), WALL, "wall")
    per_patch = {}
    for name, table in wall["patches"].items():
        merged = {k: v for k, v in wall.items() if k != "patches"}
        merged.update(validate(table, {k: Key(s.types, merged[k], s.check) for k, s in WALL_COMMON.items()},
                               f"wall.patches.{name}"))
        per_patch[name] = merged
    wall["patches"] = per_patch
    numerics = validate(doc.get("numerics", {}), NUMERICS, "numerics")
    output = validate(doc.get("output", {}), OUTPUT, "output")
    output["directory"] = str((base / output["directory"]).resolve())
    try:
        library = load_library()
        extra = {k: doc[k] for k in ("materials", "pairs") if k in doc}
        if extra:
            library.update_from_dict(extra, path.name)
        mat = library.material(particles["material"])
        _check_thermal_physics(physics, flow, mat, particles["material"])
        if particles["temperature"] is not None and flow["temperature"] is None:
            raise SceneError("[particles] temperature needs a gas temperature: give [flow] temperature (array name)")
        if flow["temperature"] is not None and not (isinstance(mat.heat_capacity, float)
                                                    and math.isfinite(mat.heat_capacity)):
            raise SceneError(f"[flow] temperature heats the particles: give heat_capacity (J/kg/K, one number) "
                             f"in [materials.{particles['material']}]")
        if not (math.isfinite(mat.density) and mat.density > 0):
            raise SceneError(f"[particles] material {particles['material']!r} has no density: give density (kg/m3) "
                             f"in [materials.{particles['material']}]")
        for table in [wall, *per_patch.values()]:
            if table["surrogate_file"] is not None:
                if table["model"] != "dem_surrogate":
                    raise SceneError(f"[wall] surrogate_file applies to model \"dem_surrogate\", not "
                                     f"{table['model']!r}")
                table["surrogate_file"] = (base / table["surrogate_file"]).resolve()
            if table["model"] in ("dem", "dem_surrogate", "critical_velocity", "osu"):
                if not table["material"]:
                    known = ", ".join(m.name for m in library.materials.values())
                    raise SceneError(f"[wall] model {table['model']!r} needs a wall 'material' (known: {known}, or "
                                     f"your own in [materials.NAME], docs/scenes.md)")
                library.material(table["material"])
    except InputError as exc:
        raise SceneError(str(exc)) from None
    return Scene(path, flow, boundaries, particles, physics, wall, numerics, output, library)
