"""Command line of the plugin: ``bouncestick impact``, ``sweep`` and ``surrogate`` (the ``bouncestick`` command,
:mod:`bouncestick_cli`, adds ``run`` and ``show`` from :mod:`coupling`).

Bad input prints one line naming the parameter and exits with status 2.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import json
import sys
import time
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .errors import InputError, require
from .kernels.layout import HISTORY_COLUMNS, TANGENTIAL_LAWS
from .options import DEFAULT_TOLERANCE, INTEGRATORS, RESULT_KEYS, VALIDITY_DOC, check_integrator_options

if TYPE_CHECKING:
    from .model import ImpactModel


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None


def _numbers(text: str) -> list[float]:
    return [_number(t) for t in text.split(",") if t.strip()]


def _add_model_flags(p: argparse.ArgumentParser, lists: bool) -> None:
    num = _numbers if lists else _number
    each = " (comma-separated list: every combination is run)" if lists else ""
    p.add_argument("--particle", required=True, help="particle material name (e.g. NH4, quartz, ard)")
    p.add_argument("--wall", required=True, help="wall material name (e.g. molybdenum, alumina)")
    p.add_argument("--diameter", required=True, type=num, help="particle diameter, m" + each)
    p.add_argument("--speed", required=True, type=num, help="impact speed, m/s" + each)
    p.add_argument("--angle", required=True, type=num,
                   help="impingement angle between velocity and wall plane, degrees (90 = normal)" + each)
    p.add_argument("--spin", type=num, default=[0.0] if lists else 0.0,
                   help="incoming spin about e_z = t x n, rad/s (docs/physics.md)" + each)
    p.add_argument("--temperature", type=num, help="particle temperature, K: evaluates the particle's temperature "
                   "tables (and the pair's, at the mean of particle and wall temperatures)" + each)
    p.add_argument("--wall-temperature", type=num, help="wall temperature, K: evaluates the wall's temperature "
                   "tables (docs/physics.md, Temperature-dependent properties)" + each)
    p.add_argument("--materials", help="TOML file with extra [materials.NAME] and [pairs.\"P/W\"] tables")
    p.add_argument("--e0", type=_number, help="viscoelastic restitution coefficient e0 in (0, 1]")
    p.add_argument("--work-of-adhesion", type=_number, help="work of adhesion Gamma, J/m2 (F_c = 1.5 pi Gamma R)")
    p.add_argument("--yield-stress", type=_number, help="yield stress sigma_y, Pa (p_y = 2.4 sigma_y)")
    p.add_argument("--friction", type=_number, help="Coulomb friction coefficient")
    p.add_argument("--rolling-ratio", type=_number, help="critical rolling displacement xi_crit / R (0.06)")
    p.add_argument("--gap", type=_number, help="squeeze-film minimum gap, m (1e-9)")
    p.add_argument("--gas-viscosity", type=_number, help="gas dynamic viscosity, Pa s (1.81e-5, air)")
    p.add_argument("--integrator", metavar="{" + ",".join(INTEGRATORS) + "}",
                   help=f"time integrator: {INTEGRATORS[0]} (default: Dormand-Prince 5(4), error control, exact "
                   "events) or verlet (the paper's explicit scheme, step --fdt); docs/physics.md")
    p.add_argument("--tolerance", type=_number,
                   help=f"local error tolerance of the adaptive integrator, in (0, 0.1] ({DEFAULT_TOLERANCE:g})")
    p.add_argument("--fdt", type=_number, help="time-step factor f_dt of dt = f_dt T_c, --integrator verlet (1e-4)")
    p.add_argument("--tangential", metavar="{" + ",".join(TANGENTIAL_LAWS) + "}",
                   help=f"tangential contact law: {TANGENTIAL_LAWS[0]} (default: the paper's spring-dashpot-slider) or "
                   "mindlin (Mindlin-Deresiewicz microslip); not cundall_strack needs --integrator verlet")
    p.add_argument("--tangential-damping", action=argparse.BooleanOptionalAction, default=None,
                   help="tangential dashpot eta_t = eta_n (default on); --no-tangential-damping needs --integrator "
                   "verlet")
    p.add_argument("--max-contact-time", type=_number, help="contact time limit in T_c (100)")
    p.add_argument("--without", default="", help="comma list of families to switch off: adhesion, plasticity, "
                   "viscoelasticity, squeeze_film, friction, rolling")


def build_model(args) -> ImpactModel:
    numerics = {k: v for k, v in (
        ("rolling_ratio", args.rolling_ratio), ("gap", args.gap), ("gas_viscosity", args.gas_viscosity),
        ("fdt", args.fdt), ("max_contact_time", args.max_contact_time), ("integrator", args.integrator),
        ("tolerance", args.tolerance), ("tangential", args.tangential),
        ("tangential_damping", args.tangential_damping)) if v is not None}
    check_integrator_options(args.integrator, args.fdt, args.tolerance, "--")
    if args.tangential is not None:
        require(args.tangential in TANGENTIAL_LAWS, "--tangential", args.tangential,
                "one of " + ", ".join(TANGENTIAL_LAWS))
    if (args.integrator or INTEGRATORS[0]) != "verlet":
        # the adaptive integrator has the damped Cundall-Strack law only (ImpactModel.validate says so for Python)
        for flag, given in ((f"--tangential {args.tangential}", args.tangential not in (None, TANGENTIAL_LAWS[0])),
                            ("--no-tangential-damping", args.tangential_damping is False)):
            if given:
                raise InputError(f"{flag} needs --integrator verlet (the {args.integrator or INTEGRATORS[0]} "
                                 "integrator has the damped cundall_strack law only)")
    from .model import ImpactModel  # the DEM on first use: `bouncestick run` with other walls never loads it

    return ImpactModel.from_names(
        args.particle, args.wall, args.materials, e0=args.e0, work_of_adhesion=args.work_of_adhesion,
        friction=args.friction, yield_stress=args.yield_stress, without=args.without, **numerics,
    )


def _clean(value):
    if isinstance(value, np.generic):
        value = value.item()
    return value


def _write_csv(path: str | None, header, rows) -> None:
    """Rows to a CSV file (parent folders made), or to standard output when ``path`` is None."""
    if path is None:
        w = csv.writer(sys.stdout)
        w.writerow(header)
        w.writerows(rows)
        return
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    with p.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)


def cmd_impact(args) -> int:
    model = build_model(args)
    r = model.impact(args.diameter, args.speed, args.angle, args.spin, history=bool(args.history),
                     temperature=args.temperature, wall_temperature=args.wall_temperature)
    if args.history:
        _write_csv(args.history, HISTORY_COLUMNS, np.column_stack([r.history[c] for c in HISTORY_COLUMNS]).tolist())
    d = r.as_dict()
    if r.warning:
        print(f"bouncestick: warning: {r.warning}: outside the model's validity range ({VALIDITY_DOC})",
              file=sys.stderr)
    if args.json:
        print(json.dumps({**d, "warning": r.warning or None}))
    else:
        temps = "".join(f", {name} = {t:g} K" for name, t in (("T", args.temperature),
                                                                ("T_wall", args.wall_temperature)) if t is not None)
        print(f"{model.particle.name} on {model.wall.name}: d = {args.diameter:g} m, V = {args.speed:g} m/s, "
              f"angle = {args.angle:g} deg{temps}")
        for k in RESULT_KEYS:
            v = d[k]
            print(f"  {k:<17} {v:.6g}" if isinstance(v, float) else f"  {k:<17} {v}")
        if r.warning:
            print(f"  {'warning':<17} {r.warning}")
        if args.history:
            print(f"  history           {args.history} ({len(r.history['time'])} rows)")
    return 0


def cmd_sweep(args) -> int:
    model = build_model(args)
    temps = {k: t for k, t in (("temperature", args.temperature), ("wall_temperature", args.wall_temperature))
             if t is not None}  # columns only when given: a sweep without temperatures writes the CSV as before
    combos = np.array(list(itertools.product(args.diameter, args.speed, args.angle, args.spin, *temps.values())),
                      dtype=float)
    t0 = time.perf_counter()
    res = model.impact_batch(combos[:, 0], combos[:, 1], combos[:, 2], combos[:, 3], strict=True,
                             **{k: combos[:, 4 + i] for i, k in enumerate(temps)})
    wall = time.perf_counter() - t0
    header = ["diameter", "speed", "angle", "spin", *temps, *RESULT_KEYS, "warning"]
    rows = [[*combos[i], *(_clean(res[k][i]) for k in RESULT_KEYS), res["warning"][i]] for i in range(len(combos))]
    if res["warnings"]:
        first = next(w for w in res["warning"] if w)
        print(f"bouncestick: warning: {res['warnings']} of {len(rows)} impacts are outside the model's validity "
              f"range ({VALIDITY_DOC}; column 'warning'), e.g. {first}", file=sys.stderr)
    _write_csv(args.output, header, rows)
    if args.output:
        print(f"{len(rows)} impacts ({int(res['stuck'].sum())} stuck) in {wall:.2f} s -> {args.output}")
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit status 2, as argparse's own)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def _join_negative_values(argv: list[str]) -> list[str]:
    """'--diameter -1e-6' -> '--diameter=-1e-6': argparse takes '-1e-6' for an option otherwise, and the
    user would get 'expected one argument' instead of 'diameter must be > 0'."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        tok = argv[i]
        nxt = argv[i + 1] if i + 1 < len(argv) else None
        if tok.startswith("--") and "=" not in tok and nxt is not None and nxt.startswith("-"):
            try:
                _numbers(nxt)
            except argparse.ArgumentTypeError:
                pass
            else:
                out.append(f"{tok}={nxt}")
                i += 2
                continue
        out.append(tok)
        i += 1
    return out


def add_commands(sub) -> None:
    """The plugin's commands: impact, sweep, surrogate (the ``bouncestick`` command adds run and show from
    :mod:`coupling`, see :mod:`bouncestick_cli`)."""
    p = sub.add_parser("impact", help="one impact of a sphere on a flat wall")
    _add_model_flags(p, lists=False)
    p.add_argument("--history", metavar="FILE.csv", help="write the time history of the contact")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_impact)
    p = sub.add_parser("sweep", help="every combination of diameters, speeds and angles, in parallel")
    _add_model_flags(p, lists=True)
    p.add_argument("--output", metavar="FILE.csv", help="CSV file for the results (default: standard output)")
    p.set_defaults(func=cmd_sweep)
    from .surrogate_cli import add_command as add_surrogate

    add_surrogate(sub)


def make_parser(*more_commands, description: str = "one sphere hitting a flat wall: the bounce-stick plugin's "
                "commands") -> argparse.ArgumentParser:
    """The parser of the plugin's commands, and of ``more_commands`` (functions adding subcommands)."""
    parser = _Parser(prog="bouncestick", description=description)
    sub = parser.add_subparsers(dest="command", required=True)
    for add in (add_commands, *more_commands):
        add(sub)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """A warning as one line, ``bouncestick: warning: <message>``, without the Python source line."""
    text = " ".join(part.strip() for part in str(message).splitlines() if part.strip())
    print(f"bouncestick: warning: {text}", file=sys.stderr if file is None else file)


def main(argv: list[str] | None = None, parser: argparse.ArgumentParser | None = None) -> int:
    """Parse ``argv`` (default: the command line) with ``parser`` (default: the plugin's commands) and run the
    command; returns the exit status (2 for bad input, with one line on stderr)."""
    parser = make_parser() if parser is None else parser
    command_line = argv is None  # this process is the command (console script, python -m), not a caller's
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(_join_negative_values(argv))
    with warnings.catch_warnings():  # restored on return (main() may be called from Python, e.g. tests)
        warnings.showwarning = _show_warning
        if not sys.warnoptions:  # else (-W, PYTHONWARNINGS) the user's filters
            warnings.simplefilter("once")  # Python's default filters, but each message once per run
            for category in (DeprecationWarning, PendingDeprecationWarning, ImportWarning, ResourceWarning):
                warnings.filterwarnings("ignore", category=category)
            warnings.onceregistry.clear()
        status = _run(args)
    if command_line:
        # the process ends next: Python's shutdown would run the cyclic garbage collector over every object left
        # (numba's typing and compiler objects above all), 0.3-0.4 s of a 2 s run; frozen objects are skipped.
        # Outputs are already closed (each written to a temporary file and renamed); atexit handlers still run.
        import gc

        gc.freeze()
    return status


def _run(args) -> int:
    try:
        from . import jit  # BOUNCESTICK_KERNELS is read here: a bad value is bad input like any other

        if args.command in ("impact", "sweep", "run", "compile") and jit.MODE == "jit":
            from .jit_start import load_cached_kernels_without_target  # (the ahead-of-time kernels need no numba)

            load_cached_kernels_without_target()  # cached kernels load without numba's target
        return args.func(args)
    except InputError as exc:
        print(f"bouncestick: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"bouncestick: error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "), file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["add_commands", "main", "make_parser"]
