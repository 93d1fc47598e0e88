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
