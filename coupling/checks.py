"""Checks of a scene against its flow before any tracking (issue 9, "Bad input"): each failure is one
:class:`~coupling.schema.SceneError` naming the scene key, the file and the value.

* :func:`check_flow_arrays`: the arrays the run will read besides the velocity -- k and epsilon/omega with
  [physics] dispersion, the gas temperature -- exist, and their values as stored (point and cell data) are
  finite, k, epsilon, omega >= 0 and T > 0.
* :func:`check_temperature_ranges`: a DEM whose materials have temperature tables gets, at every impact, the
  particle's temperature and the wall's; those must lie in the tables' ranges.  The particle temperature
  relaxes towards the local gas temperature (lumped heating, tracking.push), so it stays between the lowest
  and the highest of the injection temperature and the gas temperature field: if that interval, or a wall
  temperature, leaves a table, some impact could, and the run is refused before it starts.  (Conservative:
  gas that no particle reaches counts too; a refused run names the value so that the table can be extended
  or the field checked.)
"""

from __future__ import annotations

import numpy as np

from bouncestick.errors import InputError
from tracking.flow import _list_arrays

from .schema import SceneError


def _raw(flow, name):
    """{'point': values, 'cell': values} of the array as stored (first component), only those present."""
    vm = flow.volume
    out = {}
    for where, data in (("point", vm.point_data), ("cell", vm.cell_data)):
        arr = data.get(name)
        if arr is not None:
            arr = np.asarray(arr, dtype=np.float64)
            out[where] = arr.reshape(len(arr), -1)[:, 0]
    return out


def flow_arrays_used(scene, flow) -> dict[str, str]:
    """{[flow] key: array name} of the arrays the run reads besides the velocity."""
    f = scene.flow
    keys = {}
    if scene.physics["dispersion"] != "none":
        keys["k"] = f["k"]
        if f["epsilon"] is not None or f["omega"] is not None:
            key = "epsilon" if f["epsilon"] is not None else "omega"
            keys[key] = f[key]
        else:  # the tracker takes the file's 'epsilon', else its 'omega' (tracking.dispersion.turbulence)
            have = set(flow.volume.point_data) | set(flow.volume.cell_data)
            key = "epsilon" if "epsilon" in have else "omega" if "omega" in have else None
            if key is None:
                also = ""
                if f["k"] not in have:  # e.g. Spalart-Allmaras (nuTilda, nut): no k, no epsilon, no omega
                    also = (f", nor k ({f['k']!r}): the random walks need the fields of a two-equation RANS model "
                            f"(k-epsilon, k-omega); a one-equation model such as Spalart-Allmaras gives neither")
                raise SceneError(f"[physics] dispersion = {scene.physics['dispersion']!r} needs [flow] epsilon or "
                                 f"omega; {flow.source} has neither{also} ({_list_arrays(flow.volume)})")
            keys[key] = key
    if f["temperature"] is not None:
        keys["temperature"] = f["temperature"]
    return keys


def check_flow_arrays(scene, flow) -> None:
    for key, name in flow_arrays_used(scene, flow).items():
        raw = _raw(flow, name)
        if not raw:
            raise SceneError(f"[flow] {key} = {name!r}: no such array in {flow.source}; it has "
                             f"{_list_arrays(flow.volume)}")
        for where, arr in raw.items():
            bad = ~np.isfinite(arr) | ((arr <= 0.0) if key == "temperature" else (arr < 0.0))
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                need = "finite and > 0 (K)" if key == "temperature" else "finite and >= 0"
                raise SceneError(f"[flow] {key} = {name!r} in {flow.source}: {int(bad.sum())} {where} values are not "
                                 f"{need}, the first {arr[i]:g} at {where} {i}")


def _gas_range(scene, flow):
    name = scene.flow["temperature"]
    values = np.concatenate(list(_raw(flow, name).values()))
    return float(values.min()), float(values.max())


def _patch_temperature_range(flow, patch: str, name: str, gas: tuple[float, float]):
    """Bounds of the wall temperature the field gives a patch's faces (the mean of T at their vertices: within
    the vertices' range); the whole field's range when T is cell data only."""
    pts = _raw(flow, name).get("point")
    if pts is None:
        return gas
    tm = flow.mesh
    faces = np.flatnonzero(flow.face_patch == flow.patch_names.index(patch))
    starts, verts = tm.face_vert_start, tm.face_verts
    vs = np.concatenate([verts[starts[f]:starts[f + 1]] for f in faces]) if faces.size else np.zeros(0, np.int64)
    vs = vs[vs < len(pts)]  # mesh vertices (the tet points past them are cell centres)
    return (float(pts[vs].min()), float(pts[vs].max())) if vs.size else gas


def check_temperature_ranges(scene, flow, models: dict) -> None:
    """Refuse, before tracking, a run whose impacts could fall outside a temperature table (module docstring).
    ``models``: {wall patch: wall model} as the run built them."""
    tables = {p: m for p, m in models.items() if getattr(getattr(m, "plugin", None), "temperature_dependent", False)}
    if not tables:
        return
    name = scene.flow["temperature"]
    if name is None:
        first = next(iter(tables.values())).plugin
        raise SceneError(f"[wall] the materials {first.particle.name}/{first.wall.name} have temperature tables "
                         f"(docs/physics.md, Temperature-dependent properties): give [flow] temperature (a gas "
                         f"temperature array) for the particle's temperature at each impact")
    gas = _gas_range(scene, flow)
    t_in = scene.particles["temperature"]
    particle = (min(gas[0], t_in), max(gas[1], t_in)) if t_in is not None else gas
    for patch, model in tables.items():
        tw = model.wall_temperature
        wall = (tw, tw) if tw is not None else _patch_temperature_range(flow, patch, name, gas)
        # a DEM surrogate: the tables of the DEM it was trained on (its own temperature axes span them)
        dem = model.plugin if hasattr(model.plugin, "at") else model.plugin.model
        for tp, t_w, end in ((particle[0], wall[0], "lowest"), (particle[1], wall[1], "highest")):
            try:
                dem.at(tp, t_w)
            except InputError as exc:
                where = (f"[particles] temperature = {t_in:g} K and [flow] temperature = {name!r} in {flow.source} "
                         f"({gas[0]:g}-{gas[1]:g} K)" if t_in is not None else
                         f"[flow] temperature = {name!r} in {flow.source} ({gas[0]:g}-{gas[1]:g} K)")
                wall_src = (f"[wall] temperature = {tw:g} K" if tw is not None else
                            f"the field's values on patch {patch!r} ({wall[0]:g}-{wall[1]:g} K)")
                raise SceneError(f"{where}: particles may hit the wall {patch!r} at {particle[0]:g}-{particle[1]:g} "
                                 f"K (wall: {wall_src}); at the {end}: {exc}") from None
