"""The bounce-stick model set-up: materials, switched-on physics families and numerics.

>>> model = ImpactModel.from_names("NH4", "molybdenum")
>>> r = model.impact(diameter=4.9e-6, speed=10.0, angle=90.0)
>>> r.stuck, round(r.cor_n, 2)
(False, 0.71)

Temperature-dependent materials (tables in T, docs/physics.md "Temperature-dependent properties") are
evaluated with :meth:`ImpactModel.at` or per impact in :meth:`ImpactModel.impact_batch`:

>>> hot = ImpactModel.from_names("hot_ard", "alumina")
>>> hot.at(particle_temperature=1400.0, wall_temperature=1200.0).particle.youngs_modulus < 1e9
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from bouncestick.jit import njit

from . import warmup
from .errors import InputError, require
from .kernels import layout as L
from .kernels.damping import EFFECTIVE_MASS_FACTOR, alpha_tsuji
from .materials import PAIR_KEY_OF_FAMILY, Library, Material, Pair, Table, load_library
from .options import (  # noqa: F401  (re-exported: they were defined here)
    DEFAULT_INTEGRATOR,
    DEFAULT_TOLERANCE,
    INTEGRATORS,
    MAX_TOLERANCE,
    RESULT_KEYS,
    VALIDITY_DOC,
    check_integrator_options,
)
from .solver import N_OUT, resolve, resolve_batch, resolve_batch_pairs

#: Default gas: air at 293 K and 1 atm (the paper's squeeze-film study used 1.5e-5 Pa s).
AIR_VISCOSITY = 1.81e-5
#: Minimum particle-wall gap of the squeeze film, m (the paper's 1e-9 m; it calls this "SF = 0.1", although with
#: x0 = 0.01 R it is delta_gap/x0 = 0.04 for a 4.9 um sphere).
DEFAULT_GAP = 1e-9
#: Squeeze-film thickness x0 as a fraction of R (paper, after eq 22, citing Marshall 2018).
DEFAULT_X0_RATIO = 0.01
#: Critical rolling displacement xi_crit / R (paper, rolling adhesion study; Heim et al. 1999).
DEFAULT_ROLLING_RATIO = 0.06
#: Time-step factor f_dt of eq 4 (paper's choice), for integrator "verlet".
DEFAULT_FDT = 1e-4
#: History rows the adaptive integrator can write (steps + events; an impact takes tens to hundreds).
ADAPTIVE_HISTORY_ROWS = 20_000
#: A contact still unresolved after this many T_c is declared stuck (outcome 'stuck_timeout').
DEFAULT_MAX_CONTACT_TIME = 100.0

#: The model's validity range (docs/physics.md, "Validity range"). ``impact`` refuses a diameter below
#: MIN_DIAMETER or a speed above MAX_SPEED (InputError); ``impact_batch`` resolves such impacts but flags them
#: in its ``warning`` column. A speed above WARN_SPEED or a peak overlap above MAX_OVERLAP_RATIO * R gives a
#: result with a warning.
MIN_DIAMETER = 1e-8
MAX_SPEED = 1e4
WARN_SPEED = 1000.0
MAX_OVERLAP_RATIO = 1.0


@dataclass(frozen=True)
class ImpactResult:
    """Outcome of one impact (SI units).

    ``cor_n`` = V_n3 / V_n0 and ``cor_t`` = V_t3 / V_t0 (0 when stuck; ``cor_t`` is 0 for a normal impact,
    which has no tangential velocity to restitute). ``omega`` is the rebound spin about e_z = t x n
    (docs/physics.md): negative for the forward-rolling sense that friction gives a sliding sphere.
    """

    stuck: bool
    outcome: str
    cor_n: float
    cor_t: float
    omega: float
    contact_time: float
    max_overlap: float
    max_normal_force: float
    steps: int
    vn_rebound: float
    vt_rebound: float
    time_step: float
    history: dict[str, np.ndarray] | None = field(default=None, repr=False)
    #: why the result is outside the model's validity range ("" when it is not), e.g. a peak overlap beyond R
    warning: str = ""

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in RESULT_KEYS}


def _row_to_result(row: np.ndarray, history=None, warning: str = "") -> ImpactResult:
    return ImpactResult(
        stuck=bool(row[0]), outcome=L.OUTCOMES[int(row[1])], cor_n=float(row[2]), cor_t=float(row[3]),
        omega=float(row[4]), contact_time=float(row[5]), max_overlap=float(row[6]),
        max_normal_force=float(row[7]), steps=int(row[8]), vn_rebound=float(row[9]),
        vt_rebound=float(row[10]), time_step=float(row[11]), history=history, warning=warning,
    )


def check_validity_range(diameter, speed) -> None:
    """InputError, naming the parameter, the value and the range, for a diameter or speed outside the
    model's validity range (:data:`MIN_DIAMETER`, :data:`MAX_SPEED`)."""
    d, v = np.atleast_1d(np.asarray(diameter, float)), np.atleast_1d(np.asarray(speed, float))
    if np.any(d < MIN_DIAMETER):
        raise InputError(f"diameter must be >= {MIN_DIAMETER:g} m (below it continuum contact mechanics and JKR "
                         f"adhesion do not apply: {VALIDITY_DOC}), got {float(d[d < MIN_DIAMETER][0])!r}")
    if np.any(v > MAX_SPEED):
        raise InputError(f"speed must be <= {MAX_SPEED:g} m/s (a hypervelocity impact, beyond the model's "
                         f"quasi-static contact mechanics: {VALIDITY_DOC}), got {float(v[v > MAX_SPEED][0])!r}")


def validity_warnings(diameter, speed, max_overlap) -> np.ndarray:
    """Per impact, why it lies outside the validity range ("" if it does not): diameter below
    :data:`MIN_DIAMETER`, speed above :data:`WARN_SPEED`, peak overlap above :data:`MAX_OVERLAP_RATIO` R."""
    d, v, ov = np.broadcast_arrays(*(np.atleast_1d(np.asarray(x, float)) for x in (diameter, speed, max_overlap)))
    out = np.full(d.shape, "", dtype=object)
    ratio = ov / (0.5 * d)
    for i in np.flatnonzero((d < MIN_DIAMETER) | (v > WARN_SPEED) | (ratio > MAX_OVERLAP_RATIO)):
        parts = []
        if d[i] < MIN_DIAMETER:
            parts.append(f"diameter {d[i]:.3g} m < {MIN_DIAMETER:g} m")
        if v[i] > WARN_SPEED:
            parts.append(f"speed {v[i]:.3g} m/s > {WARN_SPEED:g} m/s")
        if ratio[i] > MAX_OVERLAP_RATIO:
            parts.append(f"peak overlap {ratio[i]:.3g} R > {MAX_OVERLAP_RATIO:g} R (particle radius)")
        out[i] = "; ".join(parts)
    return out


def composite_modulus(p: Material, w: Material) -> float:
    """E* = [(1 - nu_p^2)/E_p + (1 - nu_w^2)/E_w]^-1 (Johnson 1985)."""
    return 1.0 / ((1 - p.poisson_ratio**2) / p.youngs_modulus + (1 - w.poisson_ratio**2) / w.youngs_modulus)


def composite_shear_modulus(p: Material, w: Material) -> float:
    """G* = [(2 - nu_p)/G_p + (2 - nu_w)/G_w]^-1 (Mindlin 1949; paper's G*)."""
    return 1.0 / ((2 - p.poisson_ratio) / p.shear + (2 - w.poisson_ratio) / w.shear)


def parse_families(text_or_list) -> frozenset[str]:
    """Family names from 'a,b' or an iterable; unknown names are errors."""
    if text_or_list is None:
        return frozenset()
    items = text_or_list.split(",") if isinstance(text_or_list, str) else list(text_or_list)
    names = frozenset(s.strip().lower() for s in items if s.strip())
    unknown = sorted(names - set(L.FAMILIES))
    if unknown:
        raise InputError(f"unknown physics famil{'y' if len(unknown) == 1 else 'ies'} {unknown}; "
                         f"known: {', '.join(L.FAMILIES)}")
    return names


def _finite_positive(name, value, unit):
    require(isinstance(value, int | float) and math.isfinite(value) and value > 0, name, value, f"> 0 {unit}")


def _temperature(name: str, value) -> float | None:
    """A temperature argument of :meth:`ImpactModel.at`: None, or a finite number > 0 K."""
    if value is None:
        return None
    ok = isinstance(value, int | float | np.floating | np.integer) and not isinstance(value, bool)
    require(ok and math.isfinite(value) and value > 0, name, value, "a finite number > 0 K")
    return float(value)


def _unused_as(value, placeholder):
    """A pair value, or ``placeholder`` for one not given or a table not in use (its family is off)."""
    return placeholder if value is None or isinstance(value, Table) else value


def _square(x):
    """x**2 as Python computes it for a float (libm pow), for arrays too: np.float_power calls the same pow,
    while ``array**2`` multiplies (they differ in the last bit for ~0.1 % of numbers), so a batch with
    per-impact properties is bit for bit the single impacts at those properties."""
    return x**2 if isinstance(x, float) else np.float_power(x, 2.0)


@njit(cache=True)
def _alpha_many(e0):
    """alpha_tsuji of each e0 (the same compiled function as the single-impact path)."""
    out = np.empty(e0.shape[0])
    for i in range(e0.shape[0]):
        out[i] = alpha_tsuji(e0[i])
    return out


@dataclass(frozen=True)
class ImpactModel:
    """A particle material on a wall material, with the physics families and numerics to use.

    ``yield_stress`` is the lower of the two materials' yield stresses unless given; p_y = 2.4 sigma_y
    (paper, after eq 11). None means the same, evaluated at the materials' temperatures (set by
    :meth:`from_names` when a yield stress is a temperature table). ``families`` lists the families switched
    on (default: all six).

    ``integrator``: "adaptive" (default; Dormand-Prince 5(4) with error control and exact event location, accuracy
    ``tolerance`` in (0, 0.1]) or "verlet" (the paper's explicit scheme, dt = ``fdt`` T_c); docs/physics.md.
    ``fdt`` is used by "verlet" only, ``tolerance`` by "adaptive" only.

    A model whose materials or pair have temperature tables (:attr:`temperature_dependent`) resolves impacts
    only at given temperatures: :meth:`at`, or ``temperature=`` / ``wall_temperature=`` in :meth:`impact`
    and :meth:`impact_batch`.
    """

    particle: Material
    wall: Material
    pair: Pair
    yield_stress: float | None = math.inf
    families: frozenset[str] = frozenset(L.FAMILIES)
    rolling_ratio: float = DEFAULT_ROLLING_RATIO
    gap: float = DEFAULT_GAP
    gas_viscosity: float = AIR_VISCOSITY
    x0_ratio: float = DEFAULT_X0_RATIO
    fdt: float = DEFAULT_FDT
    integrator: str = DEFAULT_INTEGRATOR
    tolerance: float = DEFAULT_TOLERANCE
    max_contact_time: float = DEFAULT_MAX_CONTACT_TIME
    stop_at_capture: bool = True
    #: tangential contact law: "cundall_strack" (paper eqs 23-25) or "mindlin" (Mindlin-Deresiewicz microslip)
    tangential: str = "cundall_strack"
    #: the tangential dashpot eta_t = eta_n (paper); False: none (the spring and slider alone)
    tangential_damping: bool = True

    @classmethod
    def from_names(
        cls, particle: str, wall: str, materials=None, *, e0=None, work_of_adhesion=None, friction=None,
        yield_stress=None, without=(), **numerics,
    ) -> ImpactModel:
        """Look up materials (case-insensitive) and the pair; keyword values override the library.

        ``materials``: None (built-in library), a TOML file adding to it, or a :class:`Library`.
        """
        lib = materials if isinstance(materials, Library) else load_library(materials)
        p, w = lib.material(particle), lib.material(wall)
        if math.isnan(p.density):
            raise InputError(f"material '{p.name}': density (kg/m3) is not given; a particle material needs one")
        fam = frozenset(L.FAMILIES) - parse_families(without)
        needs = {k: f for f, k in PAIR_KEY_OF_FAMILY.items() if f in fam}
        why = "; " + ", ".join(f"{k} is used by the {f} family" for k, f in needs.items()) + \
            " (switch a family off with --without, scene: [wall] without, to do without its value)"
        pair = lib.pair(particle, wall, required=set(needs), why=why, e0=e0, work_of_adhesion=work_of_adhesion,
                        friction=friction)
        if yield_stress is not None:
            sy = yield_stress
        elif isinstance(p.yield_stress, Table) or isinstance(w.yield_stress, Table):
            sy = None  # the lower of the two at the materials' temperatures (at, impact_batch)
        else:
            sy = min(p.yield_stress, w.yield_stress)
        return cls(particle=p, wall=w, pair=pair, yield_stress=sy, families=fam, **numerics).validate()

    def with_(self, **changes) -> ImpactModel:
        """A copy with some fields changed (validated)."""
        return replace(self, **changes).validate()

    def only(self, *families: str, **pair_values: float) -> ImpactModel:
        """A copy with just the named families on, and pair values replaced, e.g. ``only("adhesion", e0=1)``."""
        pair = replace(self.pair, **pair_values) if pair_values else self.pair
        return self.with_(families=parse_families(families), pair=pair)

    @property
    def e_star(self) -> float:
        """Composite Young's modulus E* of the pair, Pa."""
        return composite_modulus(self.particle, self.wall)

    # -- temperature -----------------------------------------------------------------------------
    @cached_property
    def _uses(self) -> dict[str, tuple[str, ...]]:
        return self._tables_in_use()

    def _tables_in_use(self) -> dict[str, tuple[str, ...]]:
        """The temperature tables this model uses, by side ('particle', 'wall', 'pair'): every material
        table but a yield stress that ``yield_stress`` overrides, and the pair tables of the families on."""
        used_pair = {k for f, k in PAIR_KEY_OF_FAMILY.items() if f in self.families}
        out = {}
        for side, obj in (("particle", self.particle), ("wall", self.wall)):
            out[side] = tuple(k for k in obj.temperature_keys if k != "yield_stress" or self.yield_stress is None)
        out["pair"] = tuple(k for k in self.pair.temperature_keys if k in used_pair)
        return out

    @property
    def temperature_dependent(self) -> bool:
        """True if some property this model uses is a temperature table (then temperatures must be given)."""
        return any(self._uses.values())

    def _needed_temperatures(self, tp, tw, tc, hint: str):
        """Check that the temperatures the tables in use need are given; returns (uses, contact temperature).
        The pair's tables are evaluated at the contact temperature: given, or the mean of tp and tw."""
        uses = self._uses
        missing = []
        if uses["particle"] and tp is None:
            missing.append(f"the particle temperature (temperature=, {hint}--temperature) for "
                           f"{self.particle.name}'s {', '.join(uses['particle'])}")
        if uses["wall"] and tw is None:
            missing.append(f"the wall temperature (wall_temperature=, {hint}--wall-temperature) for "
                           f"{self.wall.name}'s {', '.join(uses['wall'])}")
        if uses["pair"] and tc is None:
            if tp is None or tw is None:
                missing.append(f"both temperatures (their mean is the contact temperature, or give "
                               f"contact_temperature=) for the pair's {', '.join(uses['pair'])}")
            else:
                tc = 0.5 * (tp + tw)
        if missing:
            raise InputError(f"{self.particle.name}/{self.wall.name} has temperature-dependent properties "
                             f"(docs/physics.md, Temperature-dependent properties): give " + "; ".join(missing))
        return uses, tc

    def at(self, particle_temperature=None, wall_temperature=None, contact_temperature=None) -> ImpactModel:
        """This model with its temperature tables evaluated: the particle's at ``particle_temperature``, the
        wall's at ``wall_temperature`` (composite E*, G* formed from both as always), the pair's (Gamma, e0,
        friction) at the contact temperature, ``contact_temperature`` or else the mean of the two (K).

        Only the temperatures that the tables in use need must be given; a model without tables is returned
        as it is. A temperature outside a table's range is an InputError naming the key, the value and the
        range.
        """
        tp = _temperature("particle_temperature", particle_temperature)
        tw = _temperature("wall_temperature", wall_temperature)
        tc = _temperature("contact_temperature", contact_temperature)
        if not self.temperature_dependent:
            return self
        uses, tc = self._needed_temperatures(tp, tw, tc, hint="CLI ")
        p = replace(self.particle, **{k: getattr(self.particle, k)(tp, "particle temperature")
                                      for k in uses["particle"]})
        w = replace(self.wall, **{k: getattr(self.wall, k)(tw, "wall temperature") for k in uses["wall"]})
        values = {k: (getattr(self.pair, k)(tc, "contact temperature") if k in uses["pair"] else None)
                  for k in self.pair.temperature_keys}  # a table of a family switched off is not used
        sy = self.yield_stress if self.yield_stress is not None else min(p.yield_stress, w.yield_stress)
        return replace(self, particle=p, wall=w, pair=replace(self.pair, **values), yield_stress=sy)

    def _pair_matrix(self, tp, tw, tc) -> np.ndarray:
        """Per-impact pair vectors (n, N_PAIR) at per-impact temperatures (arrays or None): the tables are
        evaluated vectorised (np.interp); each row is bit for bit :meth:`pair_vector` of :meth:`at`."""
        uses = self._uses

        def props(m: Material, keys, t, what):
            v = {k: getattr(m, k) for k in ("youngs_modulus", "poisson_ratio", "yield_stress", "shear_modulus")}
            v.update({k: getattr(m, k)(t, what) for k in keys})
            g = v["shear_modulus"]
            v["shear"] = v["youngs_modulus"] / (2.0 * (1.0 + v["poisson_ratio"])) if g is None else g
            return v

        p = props(self.particle, uses["particle"], tp, "particle temperature")
        w = props(self.wall, uses["wall"], tw, "wall temperature")
        pair = {k: _unused_as(getattr(self.pair, k), None) for k in ("work_of_adhesion", "friction", "e0")}
        pair.update({k: getattr(self.pair, k)(tc, "contact temperature") for k in uses["pair"]})
        n = next(len(t) for t in (tp, tw, tc) if t is not None)
        out = np.empty((n, L.N_PAIR))
        out[:] = self._constant_columns()
        out[:, L.E_STAR] = 1.0 / ((1 - _square(p["poisson_ratio"])) / p["youngs_modulus"]
                                  + (1 - _square(w["poisson_ratio"])) / w["youngs_modulus"])
        out[:, L.G_STAR] = 1.0 / ((2 - p["poisson_ratio"]) / p["shear"] + (2 - w["poisson_ratio"]) / w["shear"])
        out[:, L.GAMMA] = 0.0 if pair["work_of_adhesion"] is None else pair["work_of_adhesion"]
        out[:, L.MU] = 0.0 if pair["friction"] is None else pair["friction"]
        e0 = 1.0 if pair["e0"] is None else pair["e0"]
        alpha = alpha_tsuji(e0) if isinstance(e0, float) else _alpha_many(np.ascontiguousarray(e0))
        out[:, L.ALPHA] = EFFECTIVE_MASS_FACTOR * alpha
        sy = self.yield_stress
        if sy is None:
            sy_p, sy_w = p["yield_stress"], w["yield_stress"]
            sy = min(sy_p, sy_w) if isinstance(sy_p, float) and isinstance(sy_w, float) else np.minimum(sy_p, sy_w)
        out[:, L.P_Y] = 2.4 * sy
        return out

    def particle_mass(self, diameter: float) -> float:
        """Mass of a sphere of the particle material, kg."""
        return math.pi / 6.0 * diameter**3 * self.particle.density

    def validate(self) -> ImpactModel:
        self.pair.validate()
        for family, key in PAIR_KEY_OF_FAMILY.items():
            if family in self.families and getattr(self.pair, key) is None:
                raise InputError(f"pair {self.particle.name}/{self.wall.name}: {key} is not given, and the "
                                 f"{family} family (switched on) needs it")
        if self.yield_stress is not None:
            require(self.yield_stress > 0, "yield_stress", self.yield_stress, "> 0 Pa")
        elif not any(isinstance(m.yield_stress, Table) for m in (self.particle, self.wall)):
            raise InputError("yield_stress None (from the materials' temperature tables) needs a material whose "
                             "yield_stress is a temperature table; give a number")
        require(0.0 < self.rolling_ratio < 1.0, "rolling_ratio", self.rolling_ratio, "in (0, 1)")
        _finite_positive("gap", self.gap, "m")
        _finite_positive("gas_viscosity", self.gas_viscosity, "Pa s")
        _finite_positive("x0_ratio", self.x0_ratio, "")
        require(isinstance(self.fdt, int | float) and 0.0 < self.fdt <= 0.05, "fdt", self.fdt, "in (0, 0.05]")
        require(self.integrator in INTEGRATORS, "integrator", self.integrator, "one of " + ", ".join(INTEGRATORS))
        require(isinstance(self.tolerance, int | float) and not isinstance(self.tolerance, bool)
                and 0.0 < self.tolerance <= MAX_TOLERANCE, "tolerance", self.tolerance, f"in (0, {MAX_TOLERANCE:g}]")
        _finite_positive("max_contact_time", self.max_contact_time, "T_c")
        require(self.tangential in L.TANGENTIAL_LAWS, "tangential", self.tangential,
                f"one of {', '.join(L.TANGENTIAL_LAWS)}")
        require(isinstance(self.tangential_damping, bool), "tangential_damping", self.tangential_damping,
                "true or false")
        if self.integrator == "adaptive" and (self.tangential != "cundall_strack" or not self.tangential_damping):
            # the adaptive integrator's events and stages are written for the damped Cundall-Strack spring only
            option = (f"tangential {self.tangential!r}" if self.tangential != "cundall_strack"
                      else "tangential_damping False")
            raise InputError(f"{option} needs integrator 'verlet' (the adaptive integrator has the damped "
                             "Cundall-Strack law only): with_(integrator='verlet', ...) or [wall] integrator = "
                             "\"verlet\"")
        rigid = [m.youngs_modulus == math.inf for m in (self.particle, self.wall)
                 if not isinstance(m.youngs_modulus, Table)]  # a table holds finite values only
        require(not (len(rigid) == 2 and all(rigid)), "youngs_modulus", "inf for both materials",
                "finite for at least one of particle and wall")
        parse_families(self.families)
        return self

    # -- compiled-solver inputs -------------------------------------------------------------
    def _constant_columns(self) -> np.ndarray:
        """The pair-vector entries that never depend on temperature (density and numerics); 0 elsewhere."""
        v = np.zeros(L.N_PAIR)
        v[L.RHO] = self.particle.density
        v[L.XI_RATIO] = self.rolling_ratio
        v[L.GAS_VISCOSITY] = self.gas_viscosity
        v[L.GAP] = self.gap
        v[L.X0_RATIO] = self.x0_ratio
        v[L.FDT] = self.fdt
        v[L.MAX_CONTACT_TIME] = self.max_contact_time
        v[L.TOLERANCE] = self.tolerance
        return v

    def pair_vector(self) -> np.ndarray:
        if self.temperature_dependent:
            self._needed_temperatures(None, None, None, hint="CLI ")  # raises, naming what is missing
        v = self._constant_columns()
        v[L.E_STAR] = composite_modulus(self.particle, self.wall)
        v[L.G_STAR] = composite_shear_modulus(self.particle, self.wall)
        # a value left out (or a table of a family switched off) is used by no family switched on: any number does
        gamma, mu, e0 = (_unused_as(getattr(self.pair, k), x) for k, x in
                         (("work_of_adhesion", 0.0), ("friction", 0.0), ("e0", 1.0)))
        v[L.GAMMA] = gamma
        v[L.MU] = mu
        v[L.ALPHA] = EFFECTIVE_MASS_FACTOR * alpha_tsuji(e0)
        sy = self.yield_stress if self.yield_stress is not None else min(self.particle.yield_stress,
                                                                         self.wall.yield_stress)
        v[L.P_Y] = 2.4 * sy
        return v

    def flag_vector(self) -> np.ndarray:
        f = np.zeros(L.N_FLAGS, dtype=np.int64)
        for i, name in enumerate(L.FAMILIES):
            f[i] = int(name in self.families)
        f[L.STOP_AT_CAPTURE] = int(self.stop_at_capture)
        f[L.INTEGRATOR] = INTEGRATORS.index(self.integrator)
        f[L.TANGENTIAL_LAW] = L.TANGENTIAL_LAWS.index(self.tangential)
        f[L.TANGENTIAL_DAMPING] = int(self.tangential_damping)
        return f

    # -- impacts ------------------------------------------------------------------------------
    def impact(self, diameter: float, speed: float, angle: float, spin: float = 0.0,
               history: bool | int = False, *, temperature: float | None = None,
               wall_temperature: float | None = None, contact_temperature: float | None = None) -> ImpactResult:
        """One impact. ``angle``: impingement angle from the wall plane, degrees (90 = normal).

        ``history=True`` records every step's state (or every N-th with ``history=N``) as arrays
        named by :data:`bouncestick.kernels.layout.HISTORY_COLUMNS`; the adaptive integrator records its
        accepted steps and every event (mode switch).

        ``temperature`` (the particle's), ``wall_temperature`` and ``contact_temperature`` (K) evaluate the
        temperature tables as :meth:`at` does; a model without tables ignores them.

        A diameter or speed outside the validity range (:data:`MIN_DIAMETER`, :data:`MAX_SPEED`) is an
        InputError; a result past it (peak overlap > R) comes back with ``warning`` saying so.
        """
        model = self
        if temperature is not None or wall_temperature is not None or contact_temperature is not None:
            model = self.at(_temperature("temperature", temperature), wall_temperature, contact_temperature)
        d, v, a, s = validate_impact_arrays(diameter, speed, angle, spin)
        check_validity_range(d, v)
        every = int(history) if history else 0
        if not every:
            rows = 0
        elif self.integrator == "verlet":
            rows = int(math.ceil(self.max_contact_time / self.fdt)) // every + 2
        else:
            rows = ADAPTIVE_HISTORY_ROWS
        hist = np.zeros((rows, L.N_HISTORY))
        out = np.zeros(N_OUT)
        n = resolve(0.5 * d[0], v[0], math.radians(a[0]), s[0], model.pair_vector(), self.flag_vector(),
                           hist, every, out)
        h = {name: hist[:n, j].copy() for j, name in enumerate(L.HISTORY_COLUMNS)} if every else None
        return _row_to_result(out, h, str(validity_warnings(d, v, out[6])[0]))

    def impact_batch(self, diameter, speed, angle, spin=0.0, temperature=None, wall_temperature=None, *,
                     contact_temperature=None, strict: bool = False) -> dict[str, np.ndarray]:
        """Many impacts at once, in parallel over impacts; inputs broadcast against each other.

        ``temperature`` (each particle's), ``wall_temperature`` and ``contact_temperature`` (K, numbers or
        arrays broadcast with the rest) evaluate the temperature tables per impact as :meth:`at` does (pair
        values at the contact temperature, by default the mean of particle and wall); a model without tables
        ignores them and costs nothing extra. A model with tables called without the temperatures they need,
        or a temperature outside a table's range, is an InputError.

        Returns a dict of arrays keyed by :data:`RESULT_KEYS` ('outcome' as strings), and ``warning`` (per
        impact, why it is outside the validity range, "" if it is not: :func:`validity_warnings`) and
        ``warnings`` (the number of impacts with a warning, an int). Impacts outside the validity range are
        resolved all the same (a tracked particle's impact must not stop a run), unless ``strict``: then a
        diameter or speed outside it is an InputError, as in :meth:`impact`.
        """
        pairs = None
        if temperature is None and wall_temperature is None and contact_temperature is None:
            d, v, a, s = validate_impact_arrays(diameter, speed, angle, spin)
        else:
            d, v, a, s, tp, tw, tc = validate_impact_arrays(diameter, speed, angle, spin, temperature=temperature,
                                                            wall_temperature=wall_temperature,
                                                            contact_temperature=contact_temperature)
            if self.temperature_dependent:
                _, tc = self._needed_temperatures(tp, tw, tc, hint="CLI ")
                pairs = self._pair_matrix(tp, tw, tc)
        if strict:
            check_validity_range(d, v)
        out = np.zeros((d.size, N_OUT))
        warmup.wait()  # a first run compiles this kernel in a second process (bouncestick/warmup.py)
        if pairs is None:
            resolve_batch(0.5 * d, v, np.radians(a), s, self.pair_vector(), self.flag_vector(), out)
        else:
            resolve_batch_pairs(0.5 * d, v, np.radians(a), s, pairs, self.flag_vector(), out)
        res = {
            "stuck": out[:, 0].astype(bool), "cor_n": out[:, 2], "cor_t": out[:, 3], "omega": out[:, 4],
            "contact_time": out[:, 5], "max_overlap": out[:, 6], "max_normal_force": out[:, 7],
            "steps": out[:, 8].astype(np.int64), "outcome": np.array(L.OUTCOMES)[out[:, 1].astype(int)],
            "vn_rebound": out[:, 9], "vt_rebound": out[:, 10], "time_step": out[:, 11],
        }
        res["warning"] = validity_warnings(d, v, out[:, 6])
        res["warnings"] = int(np.count_nonzero(res["warning"] != ""))
        return res


def validate_impact_arrays(diameter, speed, angle, spin, **temperatures):
    """Broadcast and check impact inputs; errors name the parameter and the offending value.

    With keyword ``temperatures`` (e.g. ``temperature=``, ``wall_temperature=``; None = not given) they are
    broadcast with the rest, checked (finite, > 0 K) and returned after the four, None where not given.
    """
    given = {k: t for k, t in temperatures.items() if t is not None}
    names = ", ".join(("diameter", "speed", "angle", "spin", *given))
    try:
        arrays = np.broadcast_arrays(*(np.atleast_1d(np.asarray(x, dtype=float)) for x in
                                       (diameter, speed, angle, spin, *given.values())))
    except (ValueError, TypeError) as exc:
        raise InputError(f"impact inputs ({names}) must be numbers or arrays of one shape: {exc}") from None
    d, v, a, s, *ts = (np.ascontiguousarray(x.ravel()) for x in arrays)
    _validate_four(d, v, a, s)
    for name, t in zip(given, ts, strict=True):
        ok = np.isfinite(t) & (t > 0)
        if not ok.all():
            raise InputError(f"{name} must be > 0 K and finite, got {float(t[~ok][0])!r}")
    got = dict(zip(given, ts, strict=True))
    if temperatures:
        return (d, v, a, s, *(got.get(k) for k in temperatures))
    return d, v, a, s


def _validate_four(d, v, a, s):
    for name, x, ok, expected in (
        ("diameter", d, np.isfinite(d) & (d > 0), "> 0 m and finite"),
        ("speed", v, np.isfinite(v) & (v > 0), "> 0 m/s and finite"),
        ("angle", a, np.isfinite(a) & (a > 0) & (a <= 90), "in (0, 90] degrees"),
        ("spin", s, np.isfinite(s), "finite (rad/s)"),
    ):
        if not ok.all():
            bad = float(x[~ok][0])
            raise InputError(f"{name} must be {expected}, got {bad!r}")
    return d, v, a, s
