"""``bouncestick compile``: the kernels a run needs, compiled once after installing (the README's install step).

The default suite checks the command on warm kernels and its errors; the slow test compiles into an empty numba
cache and then checks that the shipped case's first run compiles nothing (the line "compiling kernels" is printed
whenever a run's kernel is missing from the cache: tracking.cache.compile_notice)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "cases" / "cylinder_crossflow" / "scene.toml"


def cli(*args, env=None, timeout=600):
    return subprocess.run([sys.executable, "-m", "bouncestick_cli", *args], capture_output=True, text=True,
                          cwd=ROOT, env=None if env is None else dict(os.environ, **env), timeout=timeout)


def test_compile_with_warm_kernels_loads_them_and_says_so():
    r = cli("compile")
    assert r.returncode == 0, r.stderr
    assert "cylinder_crossflow/scene.toml" in r.stderr
    assert "kernels ready in" in r.stdout


def test_compile_writes_bytecode_where_python_is_told_not_to(tmp_path):
    """PYTHONDONTWRITEBYTECODE=1 (as in many container images): an import compiles the source every run and
    writes nothing; after compile_bytecode the import reads the bytecode it wrote."""
    from bouncestick_cli.compile import PACKAGES, compile_bytecode

    pkg = tmp_path / "pkg_bc"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("X = 1\n")
    (pkg / "mod.py").write_text("Y = 2\n")
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1", PYTHONPATH=str(tmp_path))
    probe = [sys.executable, "-c", "import pkg_bc.mod, sys; print(pkg_bc.mod.__cached__)"]
    subprocess.run(probe, check=True, env=env, capture_output=True)
    assert not (pkg / "__pycache__").exists()  # Python wrote nothing itself
    assert compile_bytecode([pkg])
    cached = sorted(p.name.split(".")[0] for p in (pkg / "__pycache__").glob("*.pyc"))
    assert cached == ["__init__", "mod"]
    # a stale file is not used: the import checks the source's time stamp and size
    (pkg / "mod.py").write_text("Y = 3  # changed\n")
    out = subprocess.run([sys.executable, "-c", "import pkg_bc.mod; print(pkg_bc.mod.Y)"], check=True, env=env,
                         capture_output=True, text=True).stdout
    assert out.strip() == "3"
    # the packages compiled are those the project installs (pyproject's packages.find, without subpackages)
    import tomllib

    import setuptools

    include = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]["find"]["include"]
    installed = {p.split(".")[0] for p in setuptools.find_packages(str(ROOT), include=include)}
    assert set(PACKAGES) == installed


@pytest.mark.parametrize("arg, words", [("nowhere.toml", "scene file not found: nowhere.toml")])
def test_compile_of_a_missing_scene_is_one_line(arg, words):
    r = cli("compile", arg)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [f"bouncestick: error: compile: {words}"]


@pytest.mark.slow
@pytest.mark.parametrize("meshes", ["empty", "filled"])
def test_after_compile_the_first_run_compiles_nothing(meshes, tmp_path):
    """With an empty cache of prepared meshes, and with one that already holds the scene's flow (a new
    environment, an emptied numba cache): then the scene's run prepares nothing, and the preparation kernels
    are compiled on a generated box."""
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "numba"), "BOUNCESTICK_CACHE_DIR": str(tmp_path / "meshes")}
    if meshes == "filled":  # the user's numba cache is warm: only the mesh cache is filled here
        fill = cli("run", str(SCENE), "--count", "2", "--output", str(tmp_path / "fill"),
                   env={"BOUNCESTICK_CACHE_DIR": env["BOUNCESTICK_CACHE_DIR"]})
        assert fill.returncode == 0 and list((tmp_path / "meshes").glob("flow-*")), fill.stderr
    r = cli("compile", env=env, timeout=1800)
    assert r.returncode == 0, r.stderr
    assert "compiling kernels for" in r.stderr  # the cache was empty: it compiled
    run = cli("run", str(SCENE), "--count", "20", "--output", str(tmp_path / "out"), env=env)
    assert run.returncode == 0, run.stderr
    assert "compiling kernels" not in run.stderr
