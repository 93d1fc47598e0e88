"""A fast surrogate of the DEM: the stick/bounce boundary as a surface, the rebound tabulated beside it.

For one model (particle/wall pair, families, numerics) the DEM is run once, on a grid of *base* nodes in
ln d x impingement angle [x spin ratio Omega0 R / V] [x temperatures, where the pair has temperature
tables]:

1. the capture speed V_c at each base node, by bisection on the DEM (stuck below V_c, rebound above);
   g = ln(V_c sin theta), a smooth surface (V_c is nearly a normal-speed threshold, ~1 / sin theta), is
   interpolated by C1 piecewise cubics (:mod:`bouncestick.surrogate_kernels`);
2. CoR_n, V_t3 / V and Omega R / V on the rebound side, tabulated in the threshold coordinate
   xi = sqrt(ln(V / V_c) / ln(V_hi / V_c)) (V_hi = max(V_top, 1.25 V_c)), which makes the square-root
   rise of CoR_n above V_c nearly linear and never interpolates across the boundary; the stuck side is
   stuck (all zero).

An impact is stuck when V < V_c(d, theta, ...), else its rebound is read off the tables at its xi. A
compiled kernel evaluates ~1e6 impacts/s on one thread (``python benchmarks/bench_surrogate.py``). Training
checks the result on random impacts against the DEM and keeps the measured error (:attr:`measured`); the
surrogate is saved and loaded with :meth:`save` / :meth:`load` (HDF5, :mod:`bouncestick.surrogate_io`).

Inputs outside the trained ranges are an :class:`InputError` (``on_out_of_range="error"``, the default),
or clamped into them and counted (``"clamp"``: :attr:`out_of_range`, and the result's ``warning``).

>>> from bouncestick import ImpactModel
>>> dem = ImpactModel.from_names("NH4", "molybdenum").with_(fdt=2e-3)
>>> fast = DEMSurrogate.train(dem, diameter=(2e-6, 8e-6), speed=(0.5, 50.0), n=(4, 6, 4, 1), check=0)
>>> r = fast.impact(4.9e-6, 10.0, 90.0)
>>> r.stuck, abs(r.cor_n - dem.impact(4.9e-6, 10.0, 90.0).cor_n) < 0.02
(False, True)
"""

from __future__ import annotations

import math
import time

import numpy as np

from . import surrogate_train as T
from .errors import InputError
from .kernels.layout import OUTCOMES
from .model import RESULT_KEYS, ImpactModel, ImpactResult, validate_impact_arrays
from .surrogate_kernels import axis_arrays, evaluate, padded_tables

#: default grid points: (ln d, threshold coordinate xi, angle, spin ratio); spin 1 = spin-free impacts only
DEFAULT_RESOLUTION = (10, 14, 12, 1)
OUT_OF_RANGE = ("error", "clamp")
#: the base axes (in this order; the optional ones only when present)
AXIS_NAMES = ("ln_diameter", "angle", "spin_ratio", "temperature", "wall_temperature")
#: interpolation order per base axis: cubic in ln d and angle; linear in the spin ratio, where the rebound
#: has kinks (the stick/slide switch moves with the spin: a cubic overshoots them, and its 4-node stencil
#: doubles the cost of an evaluation; bench_surrogate measures both), and in temperature (the properties are
#: linear between their table nodes, which are the axis nodes)
AXIS_ORDER = {"ln_diameter": 3, "angle": 3, "spin_ratio": 1, "temperature": 1, "wall_temperature": 1}


class DEMSurrogate:
    """The DEM's stick/bounce boundary and rebound tables for one model (see the module docstring)."""

    def __init__(self, model: ImpactModel, axes: dict[str, np.ndarray], boundary: np.ndarray, xi: np.ndarray,
                 tables: np.ndarray, ranges: dict[str, tuple[float, float]], info: dict | None = None,
                 on_out_of_range: str = "error"):
        self.model = model
        self.particle = model.particle
        self.axes = {k: np.ascontiguousarray(v, float) for k, v in axes.items()}
        self.boundary = np.ascontiguousarray(boundary, float)
        self.xi = np.ascontiguousarray(xi, float)
        self.tables = np.ascontiguousarray(tables, float)
        self.ranges = {k: (float(a), float(b)) for k, (a, b) in ranges.items()}
        self.info = dict(info or {})
        self.on_out_of_range = _policy(on_out_of_range)
        self.out_of_range = 0  # impacts clamped into the trained ranges so far
        names = list(self.axes)
        self._axes_flat = axis_arrays([self.axes[k] for k in names], [AXIS_ORDER[k] for k in names])
        self._lens = self._axes_flat[2]
        self._xi_axis = axis_arrays([self.xi], [3])
        rows = [self.ranges[k] for k in ("diameter", "speed", "angle")]
        rows += [self.ranges["spin_ratio"]] if "spin_ratio" in self.axes else []
        rows += [self.ranges[k] for k in names if "temperature" in k]
        # d, V, angle, [spin ratio], temperatures (the kernel's order), widened by rounding (1e-9 of the span)
        rows = np.array(rows, float)
        pad = 1e-9 * np.maximum(rows[:, 1] - rows[:, 0], np.abs(rows[:, 1]) * 1e-3)
        self._bounds = np.column_stack([rows[:, 0] - pad, rows[:, 1] + pad, rows])
        self._boundary_flat = self.boundary.ravel()
        self._tables_flat = padded_tables(self.tables)
        expect = (*self._lens, len(self.xi))
        if self.boundary.shape != tuple(self._lens) or self.tables.shape != (3, *expect):
            raise InputError(f"surrogate tables of shape {self.boundary.shape}, {self.tables.shape} do not fit "
                             f"the axes {tuple(self._lens)} x {len(self.xi)}")

    # -- training ----------------------------------------------------------------------------------
    @classmethod
    def train(cls, model: ImpactModel, diameter=(1e-6, 1e-5), speed=(0.5, 100.0), angle=(5.0, 90.0),
              spin_ratio=(-1.0, 1.0), n=DEFAULT_RESOLUTION, *, temperature=None, wall_temperature=None,
              temperature_refine: int = 1, check: int = 2000, seed: int = 12345,
              on_out_of_range: str = "error") -> DEMSurrogate:
        """Train on ``model`` (the DEM with its families and numerics) over the ranges given.

        ``n`` = grid points (ln d, xi, angle, spin ratio); spin ratio 1 point = spin-free impacts only (then a
        spinning impact is out of range). ``temperature`` / ``wall_temperature``: the ranges (K) of the
        temperature axes, present only where the model has temperature tables (default: the tables' range;
        nodes at the tables' nodes, each interval cut into ``temperature_refine``). ``check`` random impacts
        are compared with the DEM after training (0: none); the result is :attr:`measured`.
        """
        t0 = time.perf_counter()
        _policy(on_out_of_range)
        lo_d, hi_d = T._check_range("diameter", diameter)
        lo_v, hi_v = T._check_range("speed", speed)
        lo_a, hi_a = T._check_range("angle", angle, hi_ok=90.0, closed_hi=True)
        try:
            nd, nxi, na, ns = (int(k) for k in n)
        except (TypeError, ValueError):
            raise InputError(f"surrogate resolution n must be 4 integers (diameter, speed, angle, spin), "
                             f"got {n!r}") from None
        if min(nd, nxi, na) < 2 or ns < 1 or any(int(k) != k for k in n):
            raise InputError(f"surrogate resolution n must be integers >= 2 (>= 1 for spin), got {n!r}")
        if isinstance(check, bool) or int(check) != check or check < 0:
            raise InputError(f"surrogate check must be an integer >= 0 (random impacts to compare), got {check!r}")
        if int(temperature_refine) != temperature_refine or temperature_refine < 1:
            raise InputError(f"surrogate temperature_refine must be an integer >= 1, got {temperature_refine!r}")
        ranges = {"diameter": (lo_d, hi_d), "speed": (lo_v, hi_v), "angle": (lo_a, hi_a), "spin_ratio": (0.0, 0.0)}
        axes = {"ln_diameter": np.linspace(math.log(lo_d), math.log(hi_d), nd), "angle": np.linspace(lo_a, hi_a, na)}
        if ns > 1:
            ranges["spin_ratio"] = T._check_range("spin ratio", spin_ratio, lo_ok=-math.inf)
            axes["spin_ratio"] = np.linspace(*ranges["spin_ratio"], ns)
        temp_axes = T.temperature_axes(model, temperature, wall_temperature, int(temperature_refine))
        for name, nodes in temp_axes:
            axes[name] = nodes
            ranges[name] = (float(nodes[0]), float(nodes[-1]))
        temp_names = [name for name, _ in temp_axes]
        call = T.dem_call(model, temp_names)

        grids = np.meshgrid(*axes.values(), indexing="ij")
        shape = grids[0].shape
        col = dict(zip(axes, (g.ravel() for g in grids), strict=True))
        d, a = np.exp(col["ln_diameter"]), col["angle"]
        sr = col.get("spin_ratio", np.zeros(d.size))
        temps = np.column_stack([col[k] for k in temp_names]) if temp_names else np.zeros((d.size, 0))

        ln_vc, at_vc, clipped = T.bisect_capture(call, d, a, sr, temps, lo_v / T.BRACKET, hi_v * T.BRACKET)
        xi = np.linspace(0.0, 1.0, nxi)
        lnv = T.xi_speeds(ln_vc, math.log(hi_v), xi)  # (nodes, nxi)
        rep = lambda x: np.repeat(x, nxi - 1)  # noqa: E731
        v = np.exp(lnv[:, 1:].ravel())
        res = call(rep(d), v, rep(a), rep(sr) * v / (0.5 * rep(d)), np.repeat(temps, nxi - 1, axis=0))
        tables = np.zeros((3, d.size, nxi))
        vv = np.exp(lnv)
        for q, (key, scale) in enumerate((("cor_n", 1.0), ("vt_rebound", 1.0 / vv), ("omega", 0.5 * d[:, None] / vv))):
            full = np.column_stack([at_vc[key], res[key].reshape(d.size, nxi - 1)])
            tables[q] = full * scale
        nonmono = int(np.count_nonzero(res["stuck"])) + int(np.count_nonzero(at_vc["stuck"] & ~clipped))
        g = ln_vc + np.log(np.sin(np.radians(a)))
        info = {"train_seconds": 0.0, "dem_evaluations": 0, "clipped_nodes": int(clipped.sum()),
                "nonmonotone_points": nonmono, "seed": int(seed)}
        fast = cls(model, axes, g.reshape(shape), xi, tables.reshape(3, *shape, nxi), ranges, info, on_out_of_range)
        fast.info["train_seconds"] = time.perf_counter() - t0
        fast.info["dem_evaluations"] = int(2 * d.size + T.BISECTION_STEPS * int((~clipped).sum()) + v.size)
        if check:
            fast.info["measured"] = fast.measure(int(check), seed)
        return fast

    def measure(self, n: int = 2000, seed: int = 12345) -> dict:
        """Compare with the DEM on ``n`` random impacts over the trained ranges (uniform in ln d, ln V, angle,
        spin ratio, temperatures): stick/bounce disagreement and |error| percentiles (:func:`compare`)."""
        d, v, a, s, temps = T.random_impacts(n, self.ranges, seed)
        exact = self.model.impact_batch(d, v, a, s, **temps)
        return T.compare(self.impact_batch(d, v, a, s, **temps), exact, d, v)

    # -- properties --------------------------------------------------------------------------------
    @property
    def measured(self) -> dict:
        """The error measured against the DEM after training (empty if ``check=0``)."""
        return self.info.get("measured", {})

    @property
    def temperature_dependent(self) -> bool:
        return self.model.temperature_dependent

    @property
    def size(self) -> int:
        """DEM values tabulated (boundary and rebound nodes)."""
        return int(self.boundary.size * (1 + len(self.xi)))

    def capture_speed(self, diameter, angle, spin_ratio=0.0, **temperatures) -> np.ndarray:
        """The interpolated capture speed V_c, m/s, at (d, theta[, Omega0 R / V][, temperatures]): impacts
        slower than it stick. Inputs are checked against the trained ranges as in :meth:`impact_batch`."""
        d, a, sr = np.broadcast_arrays(*(np.atleast_1d(np.asarray(x, float)) for x in (diameter, angle, spin_ratio)))
        v = np.full(d.shape, self.ranges["speed"][0])
        return np.exp(self._evaluate(d, v, a, sr * v / (0.5 * d), **temperatures)[0][:, 6])

    # -- evaluation --------------------------------------------------------------------------------
    def _evaluate(self, diameter, speed, angle, spin, temperature=None, wall_temperature=None):
        """Checked inputs through the kernel: (out (n, 7), outside mask)."""
        d, v, a, s, tp, tw = validate_impact_arrays(diameter, speed, angle, spin, temperature=temperature,
                                                    wall_temperature=wall_temperature)
        cols = []
        for name, t in (("temperature", tp), ("wall_temperature", tw)):
            if name in self.axes:
                if t is None:
                    raise InputError(f"surrogate of {self.model.particle.name}/{self.model.wall.name} has a "
                                     f"{name} axis ({self.ranges[name][0]:g}-{self.ranges[name][1]:g} K): give "
                                     f"{name}=")
                cols.append(t)
        temps = np.ascontiguousarray(np.column_stack(cols)) if cols else np.zeros((d.size, 0))
        out = np.empty((d.size, 7))
        flags = np.empty(d.size, np.int64)
        evaluate(d, v, a, s, temps, int("spin_ratio" in self.axes), self._bounds, *self._axes_flat,
                 self._boundary_flat, self._xi_axis, self._tables_flat, out, flags)
        outside = flags != 0
        if outside.any():
            if self.on_out_of_range == "error":
                i = int(np.argmax(outside))
                raise InputError(self._range_message(i, int(flags[i]), d, v, a, s, temps))
            self.out_of_range += int(outside.sum())
        return out, outside

    def _range_message(self, i, flag, d, v, a, s, temps) -> str:
        """One line naming the first input of impact i outside the trained ranges (bit of ``flag``)."""
        j = (flag & -flag).bit_length() - 1  # lowest bit set: 0-3 d, V, angle, spin ratio; 4+ temperatures
        temp_names = [k for k in self.axes if "temperature" in k]
        sr = s[i] * 0.5 * d[i] / v[i]
        if j < 4:
            name, unit, value = (("diameter", " m", d[i]), ("speed", " m/s", v[i]), ("angle", " deg", a[i]),
                                 ("spin ratio Omega0 R / V", "", sr))[j]
            lo, hi = self.ranges[("diameter", "speed", "angle", "spin_ratio")[j]]
        else:
            name, unit, value = temp_names[j - 4], " K", temps[i, j - 4]
            lo, hi = self.ranges[name]
        trained = f"the trained range {lo:g} to {hi:g}{unit}" if hi > lo else "0 (trained spin-free)"
        return (f"surrogate: {name} {value:.6g}{unit} is outside {trained} (train a wider table, or clamp and "
                f"count: on_out_of_range='clamp', scene [wall] surrogate_out_of_range = \"clamp\")")

    def impact_batch(self, diameter, speed, angle, spin=0.0, temperature=None, wall_temperature=None, *,
                     contact_temperature=None, strict: bool = False) -> dict[str, np.ndarray]:
        """Same interface and keys as :meth:`ImpactModel.impact_batch`. Fields the tables do not hold
        (contact_time, max_overlap, max_normal_force, time_step) are NaN, steps 0; the stuck outcome is
        'stuck_contact'. ``warning`` names impacts clamped into the trained range (``warnings`` counts them).
        ``strict`` is accepted for the DEM's interface (the trained ranges lie inside its validity range).
        """
        if contact_temperature is not None:
            raise InputError("surrogate: contact_temperature is not an axis of the table (it uses the mean of "
                             "temperature and wall_temperature, as the DEM does by default)")
        out, outside = self._evaluate(diameter, speed, angle, spin, temperature, wall_temperature)
        n = out.shape[0]
        stuck = out[:, 0] != 0.0
        warning = np.full(n, "", dtype=object)
        if outside.any():
            warning[outside] = "outside the surrogate's trained range (clamped)"
        return {
            "stuck": stuck, "cor_n": out[:, 1], "cor_t": out[:, 2], "omega": out[:, 3],
            "contact_time": np.full(n, np.nan), "max_overlap": np.full(n, np.nan),
            "max_normal_force": np.full(n, np.nan), "steps": np.zeros(n, np.int64),
            "outcome": _OUTCOME_NAMES[stuck.view(np.int8)], "vn_rebound": out[:, 4], "vt_rebound": out[:, 5],
            "time_step": np.full(n, np.nan), "warning": warning, "warnings": int(outside.sum()),
            "out_of_range": outside,
        }

    def impact(self, diameter: float, speed: float, angle: float, spin: float = 0.0, **temperatures) -> ImpactResult:
        r = self.impact_batch(diameter, speed, angle, spin, **temperatures)
        vals = {k: (r[k][0].item() if hasattr(r[k][0], "item") else r[k][0]) for k in RESULT_KEYS}
        vals["stuck"] = bool(vals["stuck"])
        vals["steps"] = int(vals["steps"])
        return ImpactResult(**vals, warning=r["warning"][0])

    # -- files -------------------------------------------------------------------------------------
    def save(self, path) -> None:
        """Write to an HDF5 file (:func:`bouncestick.surrogate_io.save`)."""
        from .surrogate_io import save

        save(self, path)

    @classmethod
    def load(cls, path, expect: ImpactModel | None = None, on_out_of_range: str = "error") -> DEMSurrogate:
        """Read an HDF5 file written by :meth:`save`. ``expect``: the model the table must have been trained
        on (pair, property values, families, numerics); another one, another package version or a corrupt
        file is an InputError."""
        from .surrogate_io import load

        return load(path, expect=expect, on_out_of_range=on_out_of_range)

    def __repr__(self) -> str:
        axes = " x ".join(f"{k}[{len(v)}]" for k, v in self.axes.items())
        return (f"DEMSurrogate({self.model.particle.name}/{self.model.wall.name}: {axes} x xi[{len(self.xi)}], "
                f"speed {self.ranges['speed'][0]:g}-{self.ranges['speed'][1]:g} m/s)")


#: outcome names of rebound (0) and stuck (1): the surrogate does not tell the stuck mechanisms apart
_OUTCOME_NAMES = np.array(OUTCOMES[:2], dtype=object)


def _policy(value: str) -> str:
    if value not in OUT_OF_RANGE:
        raise InputError(f"on_out_of_range must be one of {', '.join(OUT_OF_RANGE)}, got {value!r}")
    return value
