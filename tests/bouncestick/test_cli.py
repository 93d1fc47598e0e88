"""The command line: the issue's flag names, JSON keys, sweep CSV, and one-line errors with exit status 2."""

import csv
import json
import subprocess
import sys

import pytest

from bouncestick.model import ImpactModel
from bouncestick_cli import main

BASE = ["--particle", "NH4", "--wall", "molybdenum", "--diameter", "4.9e-6", "--speed", "10", "--angle", "90"]


def test_impact_json(capsys):
    assert main(["impact", *BASE, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("stuck", "cor_n", "cor_t", "omega", "contact_time", "max_overlap", "max_normal_force", "steps"):
        assert key in d
    assert d["stuck"] is False and 0 < d["cor_n"] < 1


def test_flags_override_pair_and_switch_families(capsys):
    args = ["impact", *BASE, "--json", "--without", "adhesion,plasticity,squeeze_film", "--e0", "0.5",
            "--integrator", "verlet", "--fdt", "1e-4", "--friction", "0.2", "--rolling-ratio", "0.05", "--gap", "1e-9",
            "--gas-viscosity", "1.5e-5", "--spin", "0", "--work-of-adhesion", "0.1", "--yield-stress", "1e8"]
    assert main(args) == 0
    assert json.loads(capsys.readouterr().out)["cor_n"] == pytest.approx(0.5, rel=0.01)


def test_history_csv(tmp_path, capsys):
    path = tmp_path / "h.csv"
    assert main(["impact", *BASE[:-2], "--angle", "45", "--history", str(path)]) == 0
    rows = list(csv.DictReader(path.open()))
    assert len(rows) > 10  # the adaptive integrator's steps and events (Verlet: every step)
    assert {"time", "overlap", "normal_force", "tangential_velocity", "spin", "rolling_displacement"} <= set(rows[0])


def test_sweep_every_combination(tmp_path, capsys):
    out = tmp_path / "s.csv"
    args = ["sweep", "--particle", "NH4", "--wall", "silicon", "--diameter", "2.58e-6,4.9e-6",
            "--speed", "1,10,50", "--angle", "30,90", "--output", str(out)]
    assert main(args) == 0
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 12
    assert {"diameter", "speed", "angle", "stuck", "cor_n", "cor_t", "omega", "steps"} <= set(rows[0])


@pytest.mark.parametrize(
    "flag, value, name",
    [("--diameter", "-1e-6", "diameter"), ("--diameter", "0", "diameter"), ("--speed", "-3", "speed"),
     ("--speed", "nan", "speed"), ("--angle", "0", "angle"), ("--angle", "95", "angle"), ("--e0", "0", "e0"),
     ("--e0", "1.2", "e0"), ("--e0", "nan", "e0"), ("--particle", "kryptonite", "material"),
     ("--without", "gravity", "famil"), ("--work-of-adhesion", "-1", "work_of_adhesion"),
     ("--fdt", "0.5", "fdt"), ("--gap", "nan", "gap")],
)
def test_bad_input_one_line_exit_2(capsys, flag, value, name):
    args = ["impact", *BASE]
    if flag in args:
        args[args.index(flag) + 1] = value
    else:
        args += [flag, value]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and name in err and "Traceback" not in err


def test_unknown_key_in_materials_file(tmp_path, capsys):
    f = tmp_path / "m.toml"
    f.write_text('[materials.sand]\nyoungs_modulus = 70e9\npoisson_ratio = 0.17\ndensity = 2650\ncolour = "red"\n')
    args = ["impact", "--particle", "sand", *BASE[2:], "--materials", str(f)]
    assert main(args) == 2
    assert "colour" in capsys.readouterr().err


def test_user_material_file(tmp_path, capsys):
    f = tmp_path / "m.toml"
    f.write_text('[materials.Sand]\nyoungs_modulus = 70e9\npoisson_ratio = 0.17\ndensity = 2650\n'
                 '[materials.wall]\nyoungs_modulus = inf\npoisson_ratio = 0.3\n'
                 '[pairs."sand/wall"]\nwork_of_adhesion = 0.1\nfriction = 0.3\ne0 = 0.9\n')
    args = ["impact", "--particle", "sand", "--wall", "WALL", "--diameter", "1e-5", "--speed", "20",
            "--angle", "90", "--materials", str(f), "--json"]
    assert main(args) == 0
    assert json.loads(capsys.readouterr().out)["cor_n"] > 0


def test_argparse_errors_are_one_line(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["impact", "--particle", "NH4"])
    assert exc.value.code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_console_script_exit_status():
    """The installed entry point returns 2 and one line on bad input."""
    bad = [sys.executable, "-m", "bouncestick_cli", "impact", *BASE[:-2], "--angle", "-5"]
    proc = subprocess.run(bad, capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "angle" in proc.stderr


OBLIQUE = [*BASE[:-2], "--angle", "30", "--integrator", "verlet", "--fdt", "1e-3"]


@pytest.mark.parametrize("flags, changes", [
    (["--tangential", "mindlin"], {"tangential": "mindlin"}),
    (["--no-tangential-damping"], {"tangential_damping": False}),
    (["--tangential", "mindlin", "--no-tangential-damping"], {"tangential": "mindlin", "tangential_damping": False}),
    (["--tangential", "cundall_strack", "--tangential-damping"], {}),
])
def test_tangential_flags_are_the_python_options(capsys, flags, changes):
    """--tangential / --(no-)tangential-damping give the impact ImpactModel.with_ gives, for impact and sweep."""
    model = ImpactModel.from_names("NH4", "molybdenum", integrator="verlet", fdt=1e-3)
    want = model.with_(**changes).impact(4.9e-6, 10.0, 30.0)
    assert main(["impact", *OBLIQUE, *flags, "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert (got["cor_n"], got["cor_t"], got["omega"]) == (want.cor_n, want.cor_t, want.omega)
    assert main(["sweep", *OBLIQUE, *flags]) == 0
    row = next(csv.DictReader(capsys.readouterr().out.splitlines()))
    assert float(row["cor_t"]) == pytest.approx(want.cor_t, rel=1e-12)


def test_tangential_flags_change_the_result(capsys):
    """The flags reach the kernel: switching the law or the dashpot changes CoR_t of an oblique impact."""
    cor_t = []
    for flags in ([], ["--tangential", "mindlin"], ["--no-tangential-damping"]):
        assert main(["impact", *OBLIQUE, *flags, "--json"]) == 0
        cor_t.append(json.loads(capsys.readouterr().out)["cor_t"])
    assert len(set(cor_t)) == 3, cor_t


def test_help_lists_the_choices(capsys):
    with pytest.raises(SystemExit):
        main(["impact", "--help"])
    out = capsys.readouterr().out
    for text in ("--integrator {adaptive,verlet}", "--tangential {cundall_strack,mindlin}",
                 "--tangential-damping, --no-tangential-damping"):
        assert text in out, text


@pytest.mark.parametrize("flags, words", [
    (["--integrator", "rk4"], ["integrator", "rk4", "adaptive, verlet"]),
    (["--tangential", "hertz"], ["--tangential", "hertz", "cundall_strack, mindlin"]),
    (["--tangential", "mindlin"], ["--tangential mindlin", "--integrator verlet"]),
    (["--no-tangential-damping"], ["--no-tangential-damping", "--integrator verlet"]),
    (["--integrator", "verlet", "--tangential", "hertz"], ["--tangential", "hertz"]),
])
def test_bad_integrator_or_tangential_one_line_exit_2(capsys, flags, words):
    assert main(["impact", *BASE[:-2], "--angle", "30", *flags]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    for w in words:
        assert w in err, (w, err)
