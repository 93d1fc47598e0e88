"""bouncestick.jit_start: numba's CPU target built without scipy's BLAS gives the same kernels' results and
leaves scipy importable; BOUNCESTICK_NUMBA_BLAS=1 turns it off."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CODE = """
import json, sys
from bouncestick.jit_start import start_without_blas
started = start_without_blas()
blas_loaded = "scipy.linalg.cython_blas" in sys.modules
from bouncestick import ImpactModel
r = ImpactModel.from_names("NH4", "molybdenum").impact(diameter=4.9e-6, speed=20.0, angle=60.0)
import numba.np.arraymath as am
import scipy.linalg, numpy as np
solved = scipy.linalg.solve(np.diag([2.0, 4.0]), np.ones(2)).tolist()
print(json.dumps({"started": started, "blas_loaded": blas_loaded, "have_blas": am._HAVE_BLAS,
                  "result": [r.stuck, r.cor_n, r.cor_t, r.omega], "solved": solved}))
"""


def _run(env_blas: str | None):
    env = {k: v for k, v in os.environ.items() if k != "BOUNCESTICK_NUMBA_BLAS"}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
    if env_blas is not None:
        env["BOUNCESTICK_NUMBA_BLAS"] = env_blas
    out = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_the_target_without_blas_gives_the_same_impact_and_scipy_still_works():
    fast, usual = _run(None), _run("1")
    assert fast["started"] and not fast["blas_loaded"] and fast["have_blas"] is False
    assert usual["started"] is False and usual["have_blas"] is True
    assert fast["result"] == usual["result"]  # the same compiled kernels, bit for bit
    assert fast["solved"] == usual["solved"] == [0.5, 0.25]


LIGHT = """
import json, sys
from bouncestick.jit_start import load_cached_kernels_without_target
installed = load_cached_kernels_without_target() if sys.argv[1] in ("light", "fallback") else False
if sys.argv[1] == "fallback":  # a numba whose rebuild fails without the target: numba's own path takes over
    from numba.core import caching
    rebuild, failed = caching.Cache._load_overload, []
    def fails_once(self, sig, target_context):
        if not failed:
            failed.append(1)
            raise RuntimeError("needs the target")
        return rebuild(self, sig, target_context)
    caching.Cache._load_overload = fails_once
from bouncestick import ImpactModel
model = ImpactModel.from_names("NH4", "molybdenum")
model.impact(diameter=4.9e-6, speed=20.0, angle=60.0)  # the first call loads (or compiles) the cached kernels
target_built = "numba.np.arraymath" in sys.modules
r = model.impact(diameter=4.9e-6, speed=20.0, angle=60.0)
import numba, numpy as np

@numba.njit  # not cached: compiles here, after the cached kernels were loaded without the target
def total(a):
    return np.sum(a * 2.0)

print(json.dumps({"installed": installed, "target_built": target_built, "result": [r.stuck, r.cor_n, r.cor_t,
                  r.omega, r.contact_time], "compiled": total(np.arange(4.0))}))
"""


def _light(mode: str):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run([sys.executable, "-c", LIGHT, mode], capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_cached_kernels_load_without_the_target_and_give_the_same_impact():
    _light("usual")  # fills numba's cache if this checkout has not compiled the DEM yet
    light, usual = _light("light"), _light("usual")
    assert light["installed"] and usual["installed"] is False
    assert light["target_built"] is False  # the kernels came from the cache without numba's registries
    assert usual["target_built"] is True
    assert light["result"] == usual["result"]  # the same cached object code, bit for bit
    assert light["compiled"] == usual["compiled"] == 12.0  # a new kernel still compiles afterwards
    fallback = _light("fallback")
    assert fallback["target_built"] is True and fallback["result"] == usual["result"]


TRACK = """
import json, sys
import numpy as np
from bouncestick.jit_start import load_cached_kernels_without_target
load_cached_kernels_without_target()
from tracking import FlowField, Tracker, meshgen
m = meshgen.box((4, 4, 4), jitter=0.05, seed=1)
m.point_data["U"] = np.tile([1.0, 0.2, 0.0], (len(m.points), 1))
flow = FlowField.from_meshio(m, velocity="U")
kinds = dict.fromkeys(flow.patch_names, "wall") | {"-x": "inlet", "+x": "outlet"}
X = np.random.default_rng(2).uniform(0.1, 0.9, (50, 3))
res = Tracker(flow, patch_types=kinds).run(X, 20e-6, 2500.0, max_time=0.5)
print(json.dumps({"counts": res.counts, "arraymath": "numba.np.arraymath" in sys.modules,
                  "scipy_linalg": "scipy.linalg" in sys.modules}))
"""


def test_a_warm_tracking_run_loads_its_kernels_without_numbas_array_math():
    """Loading a cached kernel rebuilds its environment by importing the modules its code refers to: a kernel that
    called np.flatnonzero made every run import numba.np.arraymath and with it scipy.linalg (0.45 s, 17 MB).
    A warm run of the tracker (mesh, near-wall flags, location, push, interpolation) imports neither."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    runs = [subprocess.run([sys.executable, "-c", TRACK], capture_output=True, text=True, env=env, timeout=900)
            for _ in range(2)]  # the first fills numba's cache if this checkout has not compiled the tracker yet
    for out in runs:
        assert out.returncode == 0, out.stderr
    warm = json.loads(runs[1].stdout.strip().splitlines()[-1])
    assert sum(warm["counts"].values()) == 50
    assert warm["arraymath"] is False and warm["scipy_linalg"] is False
