"""The driver: set up the models once, push particle batches in numba, resolve wall contacts in Python."""

from __future__ import annotations

import os
import time as _time

import numpy as np

from . import push as K
from .contact import WallIndex
from .dispersion import LIFETIMES, MODELS, DispersionState, build_table, check_model
from .errors import FlowFieldError, InputError, three_numbers
from .fates import ACTIVE, ESCAPED, LOST, STUCK, ImpactLog, TrackResult
from .flow import _interp
from .forces import DRAG_MODELS
from .frame import RotatingFrame
from .gas import KineticMeanFreePath
from .integrate import SCHEMES
from .locate import RECORD_WIDTH, record_neighbours, record_vertices
from .periodic import PeriodicPair, kernel_table, resolve_pairs
from .seams import make_seams_continuous
from .walls import Impacts, Rebounds, as_wall_model


class Tracker:
    """Lagrangian tracker on a frozen :class:`~tracking.FlowField`.

    patch_types: {patch: 'wall'|'inlet'|'outlet'|'symmetry'} (overrides types read from the case).
    drag: 'stokes' | 'schiller_naumann' | None;  slip_correction: Cunningham factor on the drag, with the gas
    mean free path mean_free_path [m], or at each point from the flow's viscosity, density and temperature with a
    tracking.gas.KineticMeanFreePath (the thermophoretic Knudsen number uses the same).
    gravity: vector [m/s2] or None (buoyancy included).  lift: 'saffman_mei' or None.
    magnus: spin lift (Oesterle & Bui Dinh);  rotational_drag: spin decay (Dennis et al.); either one
    makes spin a state variable.
    wall_models: {patch: model} (objects with resolve(Impacts) -> Rebounds, or 'stick', 'restitution',
    'specular'); walls without an entry use default_wall_model.
    scheme: 'analytic' | 'analytic2' | 'adaptive';  courant: max cell fraction per step;
    tau_limit: dt <= tau_limit * tau (None = no bound; the analytic schemes are stable for any dt/tau);
    tol: adaptive scheme's local position error per step, relative to the step's displacement;
    profile: count CPU cycles in interpolation / forces + integration / location (walk, wall sweeps,
    events) inside the push, reported in TrackResult.stats['cycles'] (costs a little).
    max_time [s], max_steps per particle; max_bounces: contacts without a contact-free step in between
    after which a particle slides along the wall (no further wall-model calls) until it leaves the wall.
    dispersion: None | 'drw' | 'crw' turbulent dispersion from the RANS k and epsilon/omega (tracking.dispersion);
    turbulence: {'k': name, 'epsilon': name} or {'k': name, 'omega': name} (default k and whichever of
    epsilon/omega the flow has); dispersion_time_scale: C_L in T_L = C_L k/epsilon; dispersion_lifetime
    (DRW): 'fixed' (tau_e = 2 T_L) or 'random' (exponential, mean T_L); seed: the run's random seed (with the
    particle ids of run(ids=...) it fixes every random draw).
    temperature: name of the gas temperature array [K] (point or cell data) or None (off, costs nothing):
    particle temperature becomes a state, heated or cooled as a lumped sphere (Ranz & Marshall 1952) with the
    gas conductivity gas_conductivity [W/m/K] and heat capacity gas_heat_capacity [J/kg/K] (air defaults).
    thermophoresis: the Talbot et al. (1980) force from the gradient of the interpolated gas temperature (needs
    temperature= as point data, or cell data fitted to the points, and the particles' thermal conductivity
    particle_conductivity [W/m/K]; the Knudsen number uses mean_free_path).
    brownian: Brownian motion (Li & Ahmadi 1992) at the gas temperature (needs temperature= and drag), its
    Ornstein-Uhlenbeck step integrated exactly (tracking.brownian); random numbers from the particle's stream of
    seed and run(ids=...), keyed per step by its start time.
    rotating_frame: None, or the frame the flow's velocities are relative to (a tracking.frame.RotatingFrame, a
    dict {'omega': rad/s, 'axis': [...], 'origin': [...]}, or 'case': an OpenFOAM case's SRFProperties): the
    particles are tracked in it with its Coriolis and centrifugal accelerations (tracking/frame.py).
    near_wall_velocity: 'linear' (default): the plain barycentric interpolation everywhere, as OpenFOAM's cellPoint;
    'quadratic': in the tets with vertices on a wall, the wall-normal velocity falls as the square of the distance
    to the wall (continuity at a no-slip wall), the tangential velocity linearly, and a step covers at most
    `courant` of the way to the wall (point data only; cell data is used as given; docs/tracking.md
    "Near-wall velocity").
    """

    def __init__(self, flow, patch_types=None, drag="stokes", slip_correction=True, mean_free_path=6.8e-8,
                 gravity=None, lift=None, magnus=False, rotational_drag=False, wall_models=None,
                 default_wall_model="stick", scheme="analytic2", courant=0.3, tau_limit=None, max_step=None,
                 tol=1e-3, max_time=np.inf, max_steps=10**7, max_bounces=20, record_impacts=True,
                 profile=False, dispersion=None, turbulence=None, dispersion_time_scale=0.15,
                 dispersion_lifetime="fixed", seed=0, temperature=None, gas_conductivity=0.0257,
                 gas_heat_capacity=1005.0, thermophoresis=False, particle_conductivity=None, brownian=False,
                 periodic=None, near_wall_velocity="linear", rotating_frame=None, rotating_zones=None):
        self.flow = flow
        patch_types = dict(patch_types or {})
        pairs_given = [PeriodicPair.parse(p) for p in (periodic or [])]
        for pair in pairs_given:  # the patches of a given pair are periodic
            for name in (pair.a, pair.b):
                flow.patch_index(name)
                if patch_types.setdefault(name, "periodic") != "periodic":
                    raise InputError(f"patch {name!r} is in a periodic pair but patch_types gives it "
                                     f"{patch_types[name]!r}")
        self.patch_types = flow.resolve_patch_types(patch_types)
        self.periodic = resolve_pairs(flow, pairs_given, self.patch_types)
        self.ptab, leaving, self.periodic_notes = kernel_table(flow, self.periodic)
        if drag not in DRAG_MODELS and drag is not None:
            raise InputError(f"drag={drag!r}: choose one of {sorted(DRAG_MODELS)} or None")
        if scheme not in SCHEMES:
            raise InputError(f"scheme={scheme!r}: choose one of {sorted(SCHEMES)}")
        if near_wall_velocity not in ("quadratic", "linear"):
            raise InputError(f"near_wall_velocity={near_wall_velocity!r}: choose 'quadratic' or 'linear'")
        if lift not in (None, "saffman_mei"):
            raise InputError(f"lift={lift!r}: choose 'saffman_mei' or None")
        mfp_law = mean_free_path if isinstance(mean_free_path, KineticMeanFreePath) else None
        for name, val in (("courant", courant), ("tol", tol), ("mean_free_path", 1.0 if mfp_law else mean_free_path)):
            if isinstance(val, bool) or not isinstance(val, int | float | np.number) or not (
                    np.isfinite(val) and val > 0):
                raise InputError(f"{name} must be a positive number, got {val!r}"
                                 + (" or a tracking.gas.KineticMeanFreePath" if name == "mean_free_path" else ""))
        if not (max_time > 0):  # inf allowed: no time limit
            raise InputError(f"max_time must be > 0 s (or inf), got {max_time!r}")
        for name, val in (("max_steps", max_steps), ("max_bounces", max_bounces)):
            if isinstance(val, bool) or not isinstance(val, int | np.integer) or val < 1:
                raise InputError(f"{name} must be an integer >= 1, got {val!r}")
        for name, val in (("tau_limit", tau_limit), ("max_step", max_step)):
            if val is not None and not (np.isfinite(val) and val > 0):
                raise InputError(f"{name} must be a positive number or None, got {val!r}")
        if gravity is not None:
            three_numbers(gravity, "gravity (m/s2, or None)")
        self.wall_models = {}
        for name, model in (wall_models or {}).items():
            i = flow.patch_index(name)
            if self.patch_types[name] != "wall":
                raise InputError(f"wall model given for patch {name!r} of type {self.patch_types[name]!r}")
            self.wall_models[i] = as_wall_model(model)
        self.default_wall_model = as_wall_model(default_wall_model)
        self.spin_on = bool(magnus or rotational_drag)
        ip = np.zeros(K.N_IP, dtype=np.int64)
        ip[K.IP_DRAG] = DRAG_MODELS[drag or "none"]
        ip[K.IP_SLIP] = int(bool(slip_correction))
        ip[K.IP_GRAV] = int(gravity is not None)
        ip[K.IP_SAFF] = int(lift == "saffman_mei")
        ip[K.IP_MAGNUS] = int(bool(magnus))
        ip[K.IP_ROT] = int(bool(rotational_drag))
        ip[K.IP_SCHEME] = SCHEMES[scheme]
        ip[K.IP_MAXSTEPS] = int(max_steps)
        ip[K.IP_MAXBOUNCE] = int(max_bounces)
        ip[K.IP_INTERP] = flow.interp_mode
        ip[K.IP_NEARWALL] = int(near_wall_velocity == "quadratic")
        ip[K.IP_RHOCOL] = flow.density if isinstance(flow.density, int) else -1
        ip[K.IP_MUCOL] = flow.viscosity if isinstance(flow.viscosity, int) else -1
        fp = np.zeros(K.N_FP)
        fp[K.FP_COURANT] = courant
        fp[K.FP_TAULIM] = np.inf if tau_limit is None else float(tau_limit)
        fp[K.FP_MAXDT] = np.inf if max_step is None else float(max_step)
        fp[K.FP_TEND] = float(max_time)
        fp[K.FP_TOL] = tol
        fp[K.FP_MFP] = 0.0 if mfp_law else mean_free_path
        fp[K.FP_RHO] = flow.density if isinstance(flow.density, float) else 1.0
        fp[K.FP_MU] = flow.viscosity if isinstance(flow.viscosity, float) else 1.0
        if gravity is not None:
            fp[K.FP_GX:K.FP_GZ + 1] = np.asarray(gravity, dtype=float).reshape(3)
        self.frame = RotatingFrame.parse(rotating_frame, getattr(flow, "openfoam_case", None))
        self.frame_notes = []
        if self.frame is not None:  # the flow's velocities are relative to a rotating frame (tracking/frame.py)
            if gravity is not None:
                raise InputError("gravity and rotating_frame: gravity is not rotated with the frame; leave one out")
            ip[K.IP_FRAME] = 1
            fp[K.FP_OMX:K.FP_OMZ + 1] = self.frame.vector
            fp[K.FP_OX:K.FP_OZ + 1] = self.frame.origin
            self.frame_notes.append(self.frame.text())
        self.tzone, self.ztab, self.zones = np.zeros(1, np.int64), np.zeros((1, 6)), []
        if rotating_zones is not None:  # MRF zones (tracking/frame.py): each zone's particles in its own frame
            if self.frame is not None or gravity is not None:
                raise InputError("rotating_zones: not with rotating_frame or gravity (neither turns with a zone)")
            self._zones(rotating_zones)
            ip[K.IP_ZONES] = 1
        self.ip, self.fp = ip, fp
        # the gas tables the push interpolates: the flow's density and viscosity columns, and the mean free path's
        self.props = flow.props if flow.props.size else np.zeros((1, 1))
        self.gas_notes = []
        ip[K.IP_MFPCOL] = -1
        if mfp_law is not None:
            self._mean_free_path_table(mfp_law)
        self.record_impacts = record_impacts
        self.profile = bool(profile)
        tm = flow.mesh
        ptype = np.array([K.PATCH_TYPES[self.patch_types[n]] for n in flow.patch_names], dtype=np.int64)
        for j, patch in enumerate(leaving):  # a periodic patch's faces: PERIODIC + the row of its crossings
            ptype[patch] = K.PERIODIC + j
        self.btype = np.ascontiguousarray(ptype[flow.face_patch[tm.btri_face]])
        # each point's periodic patches, bit j for the patch of row j (the push's images go into a tet with a
        # vertex on the partner patch: locate.nearest_beside); one zero where nothing is periodic
        self.pmask = np.zeros(len(tm.points) if leaving else 1, dtype=np.int64)
        if len(leaving) > 62:
            raise InputError(f"{len(leaving) // 2} periodic pairs: at most 31")
        for j in range(len(leaving)):
            np.bitwise_or.at(self.pmask, tm.btri[self.btype == K.PERIODIC + j].ravel(), np.int64(1) << j)
        # the push's per-tet records (frame, neighbours, vertex ids: tracking/locate.py tet_records, one 128-byte
        # row per tet) are the flow's, prepared (or loaded from the cache) with it
        rec = flow.F
        if not (rec.ndim == 2 and rec.shape[1] == RECORD_WIDTH and rec.flags.c_contiguous and rec.flags.writeable):
            raise ValueError(f"flow.F must be the per-tet records (nt, {RECORD_WIDTH}) of tracking.locate.tet_records")
        self.rec = rec
        self.rec_nbr, self.rec_tets = record_neighbours(rec), record_vertices(rec)
        self.walls = WallIndex(tm.points, tm.btri, flow.btri_normal, self.btype == K.WALL, flow.lo, flow.hi)
        ip[K.IP_HASWALL] = int(len(self.walls.ids) > 0)
        # the near-wall velocity (push._wall_normal_quadratic): each wall point's normal, the area-weighted mean of
        # the wall triangles around it, zero off the walls; not built when off, with cell data or without walls
        self.wall_point_normal = np.zeros((1, 3))
        if ip[K.IP_NEARWALL] and ip[K.IP_HASWALL] and flow.interp_mode == 0:
            self.wall_point_normal = wall_point_normals(tm.points, tm.btri[self.btype == K.WALL])
        else:
            ip[K.IP_NEARWALL] = 0
        # turbulent dispersion: the table of k, epsilon (and wall distance, u_tau for the CRW) at the points
        self.dispersion = dispersion
        self.turb = np.zeros((0, 0))
        if (dispersion is not None and dispersion != "none" or brownian) and not (
                isinstance(seed, int | np.integer) and not isinstance(seed, bool) and seed >= 0):
            raise InputError(f"seed must be an integer >= 0, got {seed!r}")
        ip[K.IP_SEED] = int(seed) if isinstance(seed, int | np.integer) else 0
        if dispersion is not None and dispersion != "none":
            check_model(dispersion, dispersion_lifetime, dispersion_time_scale)
            turb = dict(turbulence or {})
            unknown = set(turb) - {"k", "epsilon", "omega"}
            if unknown:
                raise InputError(f"turbulence: unknown keys {sorted(unknown)}; give 'k' and 'epsilon' or 'omega'")
            self.turb = build_table(flow, dispersion, k=turb.get("k", "k"), epsilon=turb.get("epsilon"),
                                    omega=turb.get("omega"), wall_tri=np.flatnonzero(self.btype == K.WALL))
            ip[K.IP_DISP] = MODELS[dispersion]
            ip[K.IP_DLIFE] = LIFETIMES[dispersion_lifetime]
            fp[K.FP_DTSCALE] = float(dispersion_time_scale)
        else:
            self.dispersion = None
        # gas temperature: the table of T at the points (or cells) for the lumped heating of the particles
        self.temperature = temperature
        self.ttab = np.zeros((0, 1))
        if temperature is not None:
            for name, val in (("gas_conductivity", gas_conductivity), ("gas_heat_capacity", gas_heat_capacity)):
                if isinstance(val, bool) or not isinstance(val, int | float | np.number) or not (
                        np.isfinite(val) and val > 0):
                    raise InputError(f"{name} must be a positive number, got {val!r}")
            T = np.ascontiguousarray(flow.array(temperature, 1), dtype=np.float64).reshape(-1, 1)
            if np.any(T <= 0):
                raise InputError(f"temperature array {temperature!r} in {flow.source} has non-positive values "
                                 f"(min {T.min():g} K)")
            self.ttab = T
            # each boundary face's wall temperature from the field: the mean of T at its vertices (point data);
            # with cell data as given (piecewise constant), the gas temperature at the contact point instead
            self.face_temperature = None
            if flow.interp_mode == 0:
                fs = tm.face_vert_start
                self.face_temperature = np.add.reduceat(T[tm.face_verts, 0], fs[:-1]) / np.diff(fs)
            ip[K.IP_THERM] = 1
            fp[K.FP_KG] = float(gas_conductivity)
            fp[K.FP_CPG] = float(gas_heat_capacity)
        if thermophoresis:
            self._thermophoresis(temperature, particle_conductivity)
        self.brownian = bool(brownian)
        if brownian:
            if temperature is None:
                raise InputError("brownian needs a gas temperature: give temperature= (the array name of T in K)")
            if drag is None:
                raise InputError("brownian needs drag (the Brownian force is balanced by it): give drag='stokes' or "
                                 "'schiller_naumann'")
            ip[K.IP_BROWN] = 1
        if self.periodic:  # one fluid velocity at each seam point, not one per side (tracking/seams.py); last,
            # once every argument has been checked: it changes the flow
            pt = self.ptab
            walls = [flow.patch_index(n) for n, kind in self.patch_types.items() if kind == "wall"]
            seams = []
            for p, r in zip(self.periodic, pt[0::2], strict=True):  # a -> b of each pair: Q row by row, t, wrap
                w = int(r[12])
                seams.append((p.a, p.b, r[:9].reshape(3, 3), r[9:12],
                              None if w < 0 else (pt[w, :9].reshape(3, 3), pt[w, 9:12])))
            self.periodic_notes += make_seams_continuous(flow, seams, walls)

    def _zones(self, given):
        """tzone (each tet's zone, 0: still) and ztab (Omega and origin of each zone, row 0 the still frame) from
        'case' (an OpenFOAM case's MRFProperties and cellZones) or [{'cells': cell ids, 'omega' | 'rpm', 'axis',
        'origin'}, ...]."""
        from .frame import read_cell_zones, read_mrf_zones

        flow, tm = self.flow, self.flow.mesh
        if isinstance(given, str):
            case = getattr(flow, "openfoam_case", None)
            if given != "case" or case is None:
                raise InputError(f"rotating_zones = {given!r}: 'case' (the MRF zones of the OpenFOAM case the flow "
                                 f"is read from) or a list of {{cells, omega, axis, origin}}")
            if getattr(flow, "source", None) and not os.path.isdir(os.fspath(flow.source)) and \
                    not os.fspath(flow.source).endswith(".foam"):
                raise InputError("rotating_zones = 'case': read the flow from the case folder (an export's cells "
                                 "need not be in the case's order)")
            cells = read_cell_zones(case)
            zones = []
            for name, frame in read_mrf_zones(case):
                if name not in cells:
                    raise InputError(f"rotating_zones: cellZone {name!r} of MRFProperties is not in "
                                     f"constant/polyMesh/cellZones (it has {sorted(cells)})")
                zones.append((name, cells[name], frame))
        else:
            zones = []
            for j, z in enumerate(given):
                if not isinstance(z, dict) or "cells" not in z:
                    raise InputError(f"rotating_zones[{j}]: a dict with 'cells' (cell ids) and omega or rpm, axis, "
                                     f"origin; got {z!r}")
                rest = {k: v for k, v in z.items() if k != "cells"}
                zones.append((f"zone {j}", np.asarray(z["cells"], np.int64),
                              RotatingFrame.parse(rest, where=f"rotating_zones[{j}]")))
        n_cells = int(tm.tet_cell.max()) + 1 if len(tm.tet_cell) else 0
        self.tzone = np.zeros(len(tm.tet_cell), np.int64)
        self.ztab = np.zeros((len(zones) + 1, 6))
        for j, (name, cells, frame) in enumerate(zones):
            if len(cells) and (cells.min() < 0 or cells.max() >= n_cells):
                raise InputError(f"rotating_zones: {name}'s cell ids run to {cells.max()}, the mesh has {n_cells}")
            inside = np.zeros(n_cells, bool)
            inside[cells] = True
            self.tzone[inside[tm.tet_cell]] = j + 1
            self.ztab[j + 1, :3], self.ztab[j + 1, 3:] = frame.vector, frame.origin
            self.zones.append(frame)
            self.frame_notes.append(f"MRF {name} ({len(cells)} cells), {frame.text()}: its particles tracked in it, "
                                    f"their impacts relative to it")

    def _zone_velocity(self, V, X, tet, sign):
        """V (n, 3) changed in place between the still frame and the frame of each particle's zone (sign +1: to
        still, -1: to the zone's)."""
        if not self.zones:
            return
        z = self.tzone[np.maximum(tet, 0)] * (tet >= 0)
        W, o = self.ztab[z, :3], self.ztab[z, 3:]
        V += sign * np.cross(W, X - o)

    def _mean_free_path_table(self, law):
        """The mean free path at the flow's points (or cells) from its viscosity, density and temperature, as a
        column of the push's gas table (tracking.gas.KineticMeanFreePath)."""
        flow = self.flow
        if isinstance(law.gas_constant, bool) or not isinstance(law.gas_constant, int | float | np.number) or not (
                np.isfinite(law.gas_constant) and law.gas_constant > 0):
            raise InputError(f"mean_free_path: gas_constant must be a number > 0 (J/kg/K), got {law.gas_constant!r}")
        try:
            T = np.asarray(flow.array(law.temperature, 1), dtype=np.float64).reshape(-1)
        except FlowFieldError as exc:
            raise InputError(f"mean_free_path: the kinetic law needs the gas temperature: {exc}") from None
        if np.any(T <= 0):
            raise InputError(f"mean_free_path: temperature array {law.temperature!r} in {flow.source} has "
                             f"non-positive values (min {T.min():g} K); the kinetic law needs kelvin")

        def column(value):
            return flow.props[:, value] if isinstance(value, int) else np.full(len(T), float(value))

        lam = law.mean_free_path(column(flow.viscosity), column(flow.density), T)
        self.props = np.ascontiguousarray(np.column_stack([flow.props, lam]) if flow.props.size else lam[:, None])
        self.ip[K.IP_MFPCOL] = self.props.shape[1] - 1
        self.gas_notes.append(f"{law.describe()}: {lam.min():.4g}..{lam.max():.4g} m at {T.min():.5g}.."
                              f"{T.max():.5g} K")

    def _thermophoresis(self, temperature, kp):
        """Switch the Talbot et al. (1980) force on: the push takes grad T in each tet and k_p from fp."""
        if temperature is None:
            raise InputError("thermophoresis needs a gas temperature: give temperature= (the array name of T in K)")
        if self.flow.interp_mode != 0:
            raise InputError(f"thermophoresis needs the gradient of temperature {temperature!r}: with cell data as "
                             f"given (piecewise constant) it is zero; fit the cell data to the points instead")
        if isinstance(kp, bool) or not isinstance(kp, int | float | np.number) or not (np.isfinite(kp) and kp > 0):
            raise InputError(f"thermophoresis needs particle_conductivity (the particles' thermal conductivity, "
                             f"W/m/K, > 0), got {kp!r}")
        self.ip[K.IP_THPH] = 1
        self.fp[K.FP_KP] = float(kp)

    # ------------------------------------------------------------------
    def run(self, positions, diameters, density, velocities=None, spins=None, times=None, max_time=None,
            ids=None, dispersion_state=None, temperatures=None, heat_capacity=None):
        """Track particles; returns a :class:`TrackResult`.

        positions (n,3) [m]; diameters (n,) or scalar [m]; density (n,) or scalar [kg/m3];
        velocities (n,3) (default: the fluid velocity there); spins (n,3) [rad/s] (default 0, only with a
        spin model); times (n,) start times (default 0); max_time overrides the tracker's.
        With dispersion: ids (n,) integers >= 0 naming each particle's random stream (default 0..n-1; give
        the global ids when a cloud is tracked in several calls); dispersion_state: the
        :class:`~tracking.dispersion.DispersionState` of these particles from a previous call (default: new
        particles).  The result's ``dispersion_state`` carries it on (None without dispersion).
        With a gas temperature: temperatures (n,) or scalar [K] (default: the gas temperature there) and
        heat_capacity (n,) or scalar [J/kg/K] of the particles (required); the result's ``temperature`` (n,)
        is the final particle temperature (None without).
        """
        flow = self.flow
        tm = flow.mesh
        X = _array(positions, "positions", (-1, 3))
        n = len(X)
        d = _array(np.broadcast_to(diameters, (n,)), "diameters", (n,), positive=True)
        rp = _array(np.broadcast_to(density, (n,)), "density", (n,), positive=True)
        tet = flow.locate(X)
        V = flow.velocity_at(X, tet) if velocities is None else _array(velocities, "velocities", (n, 3))
        V[tet < 0] = 0.0
        spin = np.zeros((0, 3))
        if self.spin_on:
            spin = np.zeros((n, 3)) if spins is None else _array(spins, "spins", (n, 3))
        if self.zones:  # inside, a zone's particles move relative to its frame (given and returned absolute)
            self._zone_velocity(V, X, tet, -1.0)
            if self.spin_on:
                spin -= self.ztab[self.tzone[np.maximum(tet, 0)] * (tet >= 0), :3]
        t = np.zeros(n) if times is None else _array(np.broadcast_to(times, (n,)), "times", (n,))
        pid, dstate, dcount = np.zeros(0, np.int64), np.zeros((0, 4)), np.zeros(0, np.int64)
        if self.dispersion is not None or self.brownian:
            pid, dstate, dcount = _dispersion_arrays(n, ids, dispersion_state)
        temp, cpp = np.zeros(0), np.zeros(0)
        if self.temperature is not None:
            if heat_capacity is None:
                raise InputError("heat_capacity: give the particles' heat capacity (J/kg/K) with a gas temperature")
            cpp = _array(np.broadcast_to(heat_capacity, (n,)), "heat_capacity", (n,), positive=True)
            if temperatures is None:
                temp = self.gas_temperature_at(X, tet)
                temp[tet < 0] = 1.0  # lost at injection; never used
            else:
                temp = _array(np.broadcast_to(temperatures, (n,)), "temperatures", (n,), positive=True)
        fp = self.fp.copy()
        if max_time is not None:
            fp[K.FP_TEND] = float(max_time)
        if not np.isfinite(fp[K.FP_TEND]) and self.ip[K.IP_MAXSTEPS] >= 10**7:
            raise InputError("give max_time or max_steps: otherwise active particles would be tracked forever")
        status = np.where(tet >= 0, K.ACTIVE, K.LOST).astype(np.int64)
        lost_why = np.where(tet >= 0, K.LOST_NONE, K.LOST_INJECT).astype(np.int64)
        nstep = np.zeros(n, dtype=np.int64)
        ncont = np.zeros(n, dtype=np.int64)
        dtnext = np.zeros(n)
        ev_tri = np.full(n, -1, dtype=np.int64)
        ev_n = np.zeros((n, 3))
        ev_pos = np.zeros((n, 3))
        fate_patch = np.full(n, -1, dtype=np.int64)
        fate_face = np.full(n, -1, dtype=np.int64)
        W = self.walls
        near = W.near_wall(flow.mesh.points, self.rec_tets, 0.5 * float(d.max()) if n else 0.0, flow.grid,
                           flow.cache_key)
        wg, lg = W.grid, flow.grid
        U = flow.U
        props = self.props
        impacts = []
        prof = np.zeros((n if self.profile else 0, 3), dtype=np.int64)
        n_batches = 0
        t0 = _time.perf_counter()
        t_model = 0.0
        while True:
            idx = np.nonzero(status == K.ACTIVE)[0]
            if len(idx) == 0:
                break
            idx = idx[np.argsort(tet[idx], kind="stable")]  # tets are in Morton order: spatial locality
            n_batches += 1
            K.push(idx, X, V, spin, tet, t, nstep, status, ncont, dtnext, d, rp, ev_tri, ev_n, ev_pos, lost_why,
                   self.rec, self.rec_tets, self.rec_nbr, flow.tet_L, tm.tet_cell, U, props, near,
                   self.wall_point_normal,
                   self.btype, W.TRI, W.TN, W.tlo, W.thi, wg.origin, wg.inv_h, wg.dims, wg.start, wg.items,
                   lg.origin, lg.inv_h, lg.dims, lg.start, lg.items, self.ip, fp, prof, pid, dstate, dcount,
                   self.turb, temp, cpp, self.ttab, self.ptab, self.pmask, self.tzone, self.ztab)
            st = status[idx]
            esc = idx[st == K.ESCAPED]
            if len(esc):
                fate_face[esc] = tm.btri_face[ev_tri[esc]]
                fate_patch[esc] = flow.face_patch[fate_face[esc]]
            hit = idx[st == K.CONTACT]
            if len(hit):
                tm0 = _time.perf_counter()
                self._resolve(hit, X, V, spin, t, d, rp, ev_tri, ev_n, ev_pos, status, fate_patch, fate_face,
                              impacts, temp)
                t_model += _time.perf_counter() - tm0
        elapsed = _time.perf_counter() - t0
        fate = np.full(n, ACTIVE, dtype=np.int8)
        fate[status == K.STUCK] = STUCK
        fate[status == K.ESCAPED] = ESCAPED
        fate[status == K.LOST] = LOST
        reasons = np.array([""] * n, dtype=object)
        for code, text in K.LOST_REASONS.items():
            reasons[(status == K.LOST) & (lost_why == code)] = text
        pos = X.copy()
        sel = (status == K.STUCK) | (status == K.ESCAPED)
        pos[sel] = ev_pos[sel]
        log = ImpactLog.concatenate(impacts, flow.patch_names)
        stats = {"particle_steps": int(nstep.sum()), "seconds": elapsed, "batches": n_batches,
                 "wall_model_seconds": t_model,
                 "steps_per_second": float(nstep.sum()) / max(elapsed - t_model, 1e-12)}
        if self.profile:  # CPU cycles spent in each part of the fused push
            c = prof.sum(axis=0)
            stats["cycles"] = {"interpolation": int(c[0]), "integration": int(c[1]), "location": int(c[2])}
        if self.zones:
            self._zone_velocity(V, pos, tet, 1.0)
            if self.spin_on:
                spin += self.ztab[self.tzone[np.maximum(tet, 0)] * (tet >= 0), :3]
        res = TrackResult(fate, fate_patch, fate_face, pos, V, t, nstep, reasons, log, flow.patch_names,
                          spin if self.spin_on else None, stats)
        res.dispersion_state = None
        res.temperature = temp if self.temperature is not None else None
        if self.dispersion is not None:
            res.dispersion_state = DispersionState(dstate[:, :3].copy(), dstate[:, 3].copy(), dcount)
        return res

    def gas_temperature_at(self, X, tet=None):
        """Interpolated gas temperature [K] at points X (NaN outside the mesh); needs temperature=."""
        flow = self.flow
        X = np.ascontiguousarray(np.asarray(X, dtype=np.float64).reshape(-1, 3))
        tet = flow.locate(X) if tet is None else np.asarray(tet, dtype=np.int64)
        if flow.interp_mode == 1:
            out = self.ttab[flow.mesh.tet_cell[np.maximum(tet, 0)], 0].copy()
            out[tet < 0] = np.nan
            return out
        out = np.empty((len(X), 1))
        _interp(flow.F, flow.mesh.tets, self.ttab, tet, X, out)
        return out[:, 0]

    def _resolve(self, hit, X, V, spin, t, d, rp, ev_tri, ev_n, ev_pos, status, fate_patch, fate_face, impacts,
                 temp):
        flow = self.flow
        face = flow.mesh.btri_face[ev_tri[hit]]
        patch = flow.face_patch[face]
        for pi in np.unique(patch):
            sel = hit[patch == pi]
            model = self.wall_models.get(int(pi), self.default_wall_model)
            imp = Impacts(particle=sel.copy(), position=ev_pos[sel].copy(), face=face[patch == pi].copy(),
                          patch=np.full(len(sel), pi, dtype=np.int64), patch_names=flow.patch_names,
                          diameter=d[sel].copy(), density=rp[sel].copy(), velocity=V[sel].copy(),
                          spin=spin[sel].copy() if self.spin_on else None, wall_normal=ev_n[sel].copy(),
                          time=t[sel].copy())
            if self.temperature is not None:
                imp.temperature = temp[sel].copy()
                fsel = face[patch == pi]
                imp.wall_temperature = (self.face_temperature[fsel] if self.face_temperature is not None
                                        else self.gas_temperature_at(ev_pos[sel]))
            reb = model.resolve(imp)
            stuck, vel, sp = _check_rebounds(reb, len(sel), model)
            if self.record_impacts:
                vn = imp.normal_velocity
                impacts.append(dict(particle=sel, time=imp.time, position=imp.position, face=imp.face,
                                    patch=imp.patch, diameter=imp.diameter, velocity=imp.velocity,
                                    wall_normal=imp.wall_normal, speed=imp.speed, normal_speed=-vn,
                                    angle=imp.angle, stuck=stuck.copy()))
            s_ids = sel[stuck]
            status[s_ids] = K.STUCK
            X[s_ids] = ev_pos[s_ids]
            fate_face[s_ids] = face[patch == pi][stuck]
            fate_patch[s_ids] = pi
            r_ids = sel[~stuck]
            V[r_ids] = vel[~stuck]
            if self.spin_on and sp is not None:
                spin[r_ids] = sp[~stuck]
            status[r_ids] = K.ACTIVE


def _dispersion_arrays(n, ids, state):
    """Particle ids, packed state (u' or eta, time left) and stream counters for the push."""
    if ids is None:
        pid = np.arange(n, dtype=np.int64)
    else:
        ids = np.asarray(ids)
        if ids.shape != (n,) or not np.issubdtype(ids.dtype, np.integer) or np.any(ids < 0):
            raise InputError(f"ids: give {n} integers >= 0 (the particles' random streams), got shape {ids.shape} "
                             f"of {ids.dtype}")
        pid = np.ascontiguousarray(ids, dtype=np.int64)
    dstate = np.zeros((n, 4))
    dcount = np.zeros(n, dtype=np.int64)
    if state is not None:
        if not isinstance(state, DispersionState) or len(state.counter) != n:
            raise InputError(f"dispersion_state: give the DispersionState of these {n} particles "
                             f"(a previous result's dispersion_state, or .take(ids) of it)")
        dstate[:, :3] = state.fluctuation
        dstate[:, 3] = state.time_left
        dcount[:] = state.counter
    return pid, dstate, dcount


def _check_rebounds(reb, n, model):
    if not isinstance(reb, Rebounds):
        raise InputError(f"wall model {model!r} returned {type(reb).__name__}, expected Rebounds")
    stuck = np.asarray(reb.stuck, dtype=bool).reshape(-1)
    vel = np.asarray(reb.velocity, dtype=np.float64)
    if stuck.shape != (n,) or vel.shape != (n, 3):
        raise InputError(f"wall model {model!r} returned stuck {stuck.shape} / velocity {vel.shape} "
                         f"for {n} impacts; expected ({n},) and ({n}, 3)")
    bad = ~stuck & ~np.all(np.isfinite(vel), axis=1)
    if bad.any():
        raise InputError(f"wall model {model!r} returned non-finite rebound velocities for {bad.sum()} impacts")
    sp = None if reb.spin is None else np.asarray(reb.spin, dtype=np.float64).reshape(n, 3)
    return stuck, vel, sp


def _array(a, name, shape, positive=False):
    try:
        # always a fresh, writable, C-contiguous copy: the kernel updates it and numba compiles one
        # signature (read-only broadcast views would be another type)
        arr = np.array(np.asarray(a, dtype=np.float64).reshape(shape), dtype=np.float64, order="C", copy=True)
    except ValueError as exc:
        raise InputError(f"{name}: cannot use shape {np.shape(a)} as {shape}") from exc
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name}: contains non-finite values (first at index {np.argwhere(~np.isfinite(arr))[0]})")
    if positive and np.any(arr <= 0):
        raise InputError(f"{name}: must be positive (min {arr.min():g})")
    return arr


def wall_point_normals(points, tris) -> np.ndarray:
    """(len(points), 3): at each vertex of the wall triangles ``tris``, the unit area-weighted mean of their normals
    (into the fluid); zero at every other point. (A vertex of a zero-thickness baffle, wall on both sides, gets
    ~zero: the push then treats it as off the wall.)"""
    a, b, c = (points[tris[:, i]] for i in range(3))
    area_normal = np.cross(b - a, c - a)
    out = np.zeros((len(points), 3))
    for i in range(3):
        np.add.at(out, tris[:, i], area_normal)
    norm = np.linalg.norm(out, axis=1)
    on = norm > 1e-12 * np.maximum(np.abs(area_normal).max(), 1e-300)
    out[on] /= norm[on, None]
    out[~on] = 0.0
    return out

