"""HDF5 files of a :class:`bouncestick.surrogate.DEMSurrogate` (h5py).

Layout (format ``FORMAT``): root attributes ``format``, ``bouncestick_version``, ``particle``, ``wall``,
``model`` (JSON: the materials' and pair's property values, tables included, the families and every
numerics field of the :class:`ImpactModel`: integrator settings among them), ``ranges`` and ``info`` (JSON:
trained ranges; training time, DEM evaluations, the error measured against the DEM); datasets
``axes/<name>`` (base axes), ``xi``, ``boundary`` (g = ln(V_c sin theta) per base node) and ``tables``
(CoR_n, V_t3 / V, Omega R / V per base node and xi).

A file of another format or package version, one trained for another model than the one expected, or one
that cannot be read is an :class:`InputError` of one line.
"""

from __future__ import annotations

import json
import math
from dataclasses import fields
from pathlib import Path

import numpy as np

from .errors import InputError
from .materials import Material, Pair, Table

#: /2: the spin ratio axis is interpolated linearly (surrogate.AXIS_ORDER); a /1 table was measured cubic
FORMAT = "bouncestick-dem-surrogate/2"


def _version() -> str:
    from . import __version__

    return __version__


def _value(x):
    if isinstance(x, Table):
        return {"temperature": list(x.temperature), "value": list(x.value), "owner": x.owner, "key": x.key}
    if isinstance(x, float) and not math.isfinite(x):
        return repr(x)  # 'inf', 'nan': JSON has no such numbers
    return x


def _unvalue(x):
    if isinstance(x, dict):
        return Table(tuple(x["temperature"]), tuple(x["value"]), x["owner"], x["key"])
    if x in ("inf", "-inf", "nan"):
        return float(x)
    return x


def describe(model) -> dict:
    """The model as plain data (JSON-able): what a surrogate file must match."""
    out = {}
    for f in fields(model):
        v = getattr(model, f.name)
        if f.name in ("particle", "wall", "pair"):
            out[f.name] = {g.name: _value(getattr(v, g.name)) for g in fields(v)}
        elif f.name == "families":
            out[f.name] = sorted(v)
        else:
            out[f.name] = _value(v)
    return out


def rebuild(desc: dict):
    """The :class:`ImpactModel` of :func:`describe`'s output."""
    from .model import ImpactModel

    known = {f.name for f in fields(ImpactModel)}
    unknown = sorted(set(desc) - known)
    if unknown:
        raise InputError(f"model fields {unknown} are unknown to this bouncestick")
    kw = {k: _unvalue(v) for k, v in desc.items() if k not in ("particle", "wall", "pair", "families")}
    kw["particle"] = Material(**{k: _unvalue(v) for k, v in desc["particle"].items()})
    kw["wall"] = Material(**{k: _unvalue(v) for k, v in desc["wall"].items()})
    kw["pair"] = Pair(**{k: _unvalue(v) for k, v in desc["pair"].items()})
    kw["families"] = frozenset(desc["families"])
    return ImpactModel(**kw).validate()


def _difference(got: dict, want: dict, prefix="") -> str | None:
    """The first key whose value differs, as 'key: file X, expected Y'."""
    for k in sorted(set(got) | set(want)):
        a, b = got.get(k, "<absent>"), want.get(k, "<absent>")
        if isinstance(a, dict) and isinstance(b, dict) and "temperature" not in a:
            d = _difference(a, b, f"{prefix}{k}.")
            if d:
                return d
        elif a != b:
            return f"{prefix}{k}: {a!r} in the file, {b!r} expected"
    return None


def save(surrogate, path) -> None:
    import h5py

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    m = surrogate.model
    with h5py.File(p, "w") as h:
        h.attrs["format"] = FORMAT
        h.attrs["bouncestick_version"] = _version()
        h.attrs["particle"] = m.particle.name
        h.attrs["wall"] = m.wall.name
        h.attrs["model"] = json.dumps(describe(m), sort_keys=True)
        h.attrs["ranges"] = json.dumps(surrogate.ranges, sort_keys=True)
        h.attrs["info"] = json.dumps(surrogate.info, sort_keys=True)
        for name, ax in surrogate.axes.items():
            h.create_dataset(f"axes/{name}", data=ax)
        h.attrs["axis_order"] = json.dumps(list(surrogate.axes))
        h.create_dataset("xi", data=surrogate.xi)
        h.create_dataset("boundary", data=surrogate.boundary)
        h.create_dataset("tables", data=surrogate.tables, compression="gzip")


def load(path, expect=None, on_out_of_range: str = "error"):
    """Read a surrogate file; ``expect`` (an ImpactModel): the model it must have been trained for."""
    import h5py

    from .surrogate import DEMSurrogate, _policy

    _policy(on_out_of_range)
    p = Path(path)
    if not p.is_file():
        raise InputError(f"surrogate file {str(p)!r} does not exist")
    try:
        with h5py.File(p, "r") as h:
            fmt = h.attrs.get("format")
            if fmt != FORMAT:
                raise InputError(f"{p}: not a bouncestick surrogate file of format {FORMAT!r} (got {fmt!r})")
            version = h.attrs["bouncestick_version"]
            if version != _version():
                raise InputError(f"{p}: trained with bouncestick {version}, this is {_version()}: train it again "
                                 f"(bouncestick surrogate train ...)")
            desc = json.loads(h.attrs["model"])
            ranges = {k: tuple(v) for k, v in json.loads(h.attrs["ranges"]).items()}
            info = json.loads(h.attrs["info"])
            axes = {k: h[f"axes/{k}"][()] for k in json.loads(h.attrs["axis_order"])}
            xi, boundary, tables = h["xi"][()], h["boundary"][()], h["tables"][()]
    except InputError:
        raise
    except (OSError, KeyError, ValueError, TypeError) as exc:
        raise InputError(f"{p}: not a readable bouncestick surrogate file ({type(exc).__name__}: "
                         f"{' '.join(str(exc).split())})") from None
    if expect is not None:
        want = json.loads(json.dumps(describe(expect), sort_keys=True))
        diff = _difference(desc, want)
        if diff:
            raise InputError(f"{p}: trained for {desc['particle']['name']}/{desc['wall']['name']} with other "
                             f"settings than expected ({expect.particle.name}/{expect.wall.name}): {diff}")
        model = expect
    else:
        try:
            model = rebuild(desc)
        except (TypeError, KeyError, ValueError) as exc:
            raise InputError(f"{p}: its model description cannot be read ({exc})") from None
    if not (np.all(np.isfinite(boundary)) and np.all(np.isfinite(tables))):
        raise InputError(f"{p}: its tables hold non-finite values (a corrupt file)")
    return DEMSurrogate(model, axes, boundary, xi, tables, ranges, info, on_out_of_range)
