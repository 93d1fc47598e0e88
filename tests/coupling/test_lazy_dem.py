"""A run whose walls are not the DEM never loads it (bouncestick.model and its numba kernels: ~35 ms of start-up);
a DEM run does. Each run is the plain command, in a fresh process."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from .conftest import channel_scene

ROOT = Path(__file__).resolve().parents[2]
CODE = """
import json, sys
from bouncestick_cli import main
code = main(["run", sys.argv[1], "--output", sys.argv[2], "--quiet"])
print(json.dumps({"code": code, "loaded": sorted(m for m in sys.modules if m.startswith("bouncestick."))}))
"""


@pytest.mark.parametrize("walls", ["stick", "dem"])
def test_the_dem_loads_only_for_dem_walls(walls, tmp_path):
    text = channel_scene(count=4).replace('model = "stick"', f'model = "{walls}"' + (
        '\nmaterial = "alumina"\ne0 = 0.8\nfriction = 0.3\nwork_of_adhesion = 0.5' if walls == "dem" else ""))
    (tmp_path / "s.toml").write_text(text)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run([sys.executable, "-c", CODE, str(tmp_path / "s.toml"), str(tmp_path / "out")],
                         capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout.strip().splitlines()[-1])
    assert res["code"] == 0
    dem = {"bouncestick.model", "bouncestick.solver"}
    if walls == "dem":
        assert dem <= set(res["loaded"])
    else:
        assert not dem & set(res["loaded"]), res["loaded"]
