"""The adaptive integrator (default; bouncestick.integrators.adaptive) against the paper's Verlet scheme at
f_dt = 1e-5, its tolerance control, its capture decision at the threshold, and its options' errors."""

import numpy as np
import pytest

from bouncestick import ImpactModel
from bouncestick_cli import main

REF = {"integrator": "verlet", "fdt": 1e-5}


def compare(model, d, v, a, **numerics):
    """Largest |dCoR_n|, |dCoR_t|, |dOmega|/|Omega_ref| over the impacts that rebound in both, and the
    number of stick/bounce disagreements."""
    fast = model.with_(**numerics).impact_batch(d, v, a)
    ref = model.with_(**REF).impact_batch(d, v, a)
    both = ~fast["stuck"] & ~ref["stuck"]
    dn = np.abs(fast["cor_n"] - ref["cor_n"])[both]
    dt = np.abs(fast["cor_t"] - ref["cor_t"])[both]
    om = np.abs(ref["omega"][both])
    dom = np.abs(fast["omega"] - ref["omega"])[both][om > 0] / om[om > 0]
    flips = int(np.count_nonzero(fast["stuck"] != ref["stuck"]))
    return max(dn, default=0.0), max(dt, default=0.0), max(dom, default=0.0), flips, int(both.sum())


# (particle, wall, without, diameters, speeds): micron and millimetre, adhesive and not, plastic and not
GRID = [
    ("NH4", "molybdenum", (), [4.9e-6], [2.0, 20.0]),
    ("NH4", "molybdenum", ("adhesion",), [4.9e-6], [1.0]),
    ("NH4", "molybdenum", ("plasticity",), [4.9e-6], [20.0]),
    ("alumina", "al7178", (), [5e-3], [10.0]),
    ("ard", "alumina", (), [10e-6], [2.5]),
]
#: normal to grazing, with the stick/slip transitions of 85-90 deg (a brief slip just before N changes sign)
ANGLES = [2.0, 15.0, 45.0, 85.0, 87.0, 88.0, 89.0, 89.5, 90.0]


@pytest.mark.parametrize("particle, wall, without, ds, vs", GRID)
def test_agrees_with_verlet(particle, wall, without, ds, vs):
    """Default tolerance vs Verlet at f_dt = 1e-5 over 2-90 deg: CoR_n, CoR_t within 2e-3, Omega within 1 %,
    the same outcome (issue 11's goal; measured on the big grid below at tolerance 1e-5, 3x the default:
    <= 1.5e-4, 2.2e-4 and 0.11 %). The ARD and alumina cases at 88-89.5 deg used to miss a short slip episode
    (CoR_t off by 6e-3, Omega by 3.6 %) before the parabola check at mid-step and the check at each event."""
    m = ImpactModel.from_names(particle, wall, without=without)
    d, v, a = (x.ravel() for x in np.meshgrid(ds, vs, ANGLES))
    dn, dt, dom, flips, n = compare(m, d, v, a)
    assert n > 0 and flips == 0
    assert dn < 2e-3 and dt < 2e-3 and dom < 0.01, (dn, dt, dom)


@pytest.mark.slow
def test_agrees_with_verlet_big_grid():
    """The full grid: 1 um - 5 mm, 1-60 m/s, 2-90 deg, seven material/family combinations (with and without
    adhesion and plasticity), within issue 11's goal at the default tolerance."""
    cases = [
        ("NH4", "molybdenum", (), [1e-6, 4.9e-6, 2e-5], [1.0, 5.0, 20.0, 60.0]),
        ("NH4", "molybdenum", ("adhesion",), [4.9e-6], [1.0, 10.0, 60.0]),
        ("NH4", "molybdenum", ("plasticity",), [4.9e-6], [2.0, 20.0]),
        ("NH4", "molybdenum", ("adhesion", "plasticity"), [4.9e-6, 1e-3], [2.0, 20.0]),
        ("alumina", "al7178", (), [5e-3, 1e-3], [1.0, 3.9, 10.0]),
        ("alumina", "float_glass", ("squeeze_film",), [5e-3], [3.9]),
        ("ard", "alumina", (), [3e-6, 10e-6], [1.0, 2.5, 10.0]),
    ]
    for particle, wall, without, ds, vs in cases:
        m = ImpactModel.from_names(particle, wall, without=without)
        d, v, a = (x.ravel() for x in np.meshgrid(ds, vs, [2.0, 5.0, 15.0, 30.0, 45.0, 60.0, 75.0, *ANGLES[3:]]))
        dn, dt, dom, flips, n = compare(m, d, v, a)
        assert flips == 0 and dn < 2e-3, (particle, wall, without, dn, flips)
        assert dt < 2e-3 and dom < 0.01, (particle, wall, without, dt, dom)


def test_normal_impact_skips_friction():
    """An exactly normal impact without spin has no slip: friction and rolling are skipped, and the result is
    that of the same impact with friction switched off (to the integration tolerance: the friction events no
    longer cut the steps)."""
    m = ImpactModel.from_names("NH4", "molybdenum")
    a = m.impact(4.9e-6, 10.0, 90.0)
    b = m.with_(families=m.families - {"friction", "rolling"}).impact(4.9e-6, 10.0, 90.0)
    assert a.cor_n == b.cor_n and a.steps == b.steps and a.omega == 0.0 and a.cor_t == 0.0


def test_chattering_at_load_sign_change_terminates():
    """Where N changes sign while sliding, the stick/slip functions are noise (the limit and its rate are ~0):
    at a loose tolerance the contact used to switch back and forth with ever smaller steps until the
    iteration limit (187,000 steps); the watchdog steps over it and the result stays near Verlet's."""
    m = ImpactModel.from_names("NH4", "molybdenum")
    r = m.with_(tolerance=1e-3).impact(2e-5, 20.0, 89.0)
    ref = m.with_(**REF).impact(2e-5, 20.0, 89.0)
    assert r.steps < 1000 and not r.stuck
    assert r.cor_n == pytest.approx(ref.cor_n, abs=2e-3) and r.cor_t == pytest.approx(ref.cor_t, abs=5e-3)


def test_tolerance_converges():
    """Error against Verlet at f_dt = 1e-5 falls as the tolerance shrinks, with more steps."""
    m = ImpactModel.from_names("alumina", "al7178")
    ref = m.with_(**REF).impact(5e-3, 3.9, 30.0)
    errs, steps = [], []
    for tol in (1e-3, 1e-5, 1e-7):
        r = m.with_(tolerance=tol).impact(5e-3, 3.9, 30.0)
        errs.append(max(abs(r.cor_n - ref.cor_n), abs(r.cor_t - ref.cor_t)))
        steps.append(r.steps)
    assert errs[2] < errs[0] and errs[2] < 1e-5 and steps[2] > max(steps[:2])


@pytest.mark.parametrize("angle", [2.0, 90.0])
def test_capture_threshold_converges(angle):
    """Near the capture threshold (NH4 4.9 um on molybdenum, squeeze film off) the outcome at every tolerance
    is the reference's on either side of its sticking speed, found by bisection on Verlet at f_dt = 1e-5; the
    band of disagreement shrinks with the tolerance (docs/physics.md, capture band)."""
    m = ImpactModel.from_names("NH4", "molybdenum", without=("squeeze_film",))
    vref = m.with_(**REF)
    lo, hi = 0.05, 300.0
    for _ in range(18):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if vref.impact(4.9e-6, mid, angle).stuck else (lo, mid)
    for tol in (1e-3, 1e-5):
        fast = m.with_(tolerance=tol)
        assert fast.impact(4.9e-6, lo * 0.99, angle).stuck
        assert not fast.impact(4.9e-6, hi * 1.01, angle).stuck


def test_film_threshold_case():
    """The issue's case: NH4 4.9 um at 51.94 m/s, 2 deg, all families, rebounds just above the squeeze-film
    threshold (Verlet: stuck at f_dt = 1e-2, rebound at 1e-3 ... 1e-5); the adaptive integrator rebounds at
    every tolerance with CoR_n within 1e-4 of Verlet at 1e-5."""
    m = ImpactModel.from_names("NH4", "molybdenum")
    ref = m.with_(**REF).impact(4.9e-6, 51.94, 2.0)
    for tol in (1e-2, 1e-4, 1e-6):
        r = m.with_(tolerance=tol).impact(4.9e-6, 51.94, 2.0)
        assert not r.stuck and r.cor_n == pytest.approx(ref.cor_n, abs=1e-4)


def test_history_records_steps_and_events():
    m = ImpactModel.from_names("alumina", "al7178")
    r = m.impact(5e-3, 3.9, 30.0, history=True)
    h = r.history
    assert len(h["time"]) >= r.steps and np.all(np.diff(h["time"]) >= 0)
    assert h["overlap"].max() == pytest.approx(r.max_overlap, rel=1e-12)


@pytest.mark.parametrize("kw, key", [({"integrator": "rk4"}, "integrator"), ({"tolerance": 0.5}, "tolerance"),
                                     ({"tolerance": 0.0}, "tolerance")])
def test_bad_numerics(kw, key):
    from bouncestick.errors import InputError

    with pytest.raises(InputError, match=key):
        ImpactModel.from_names("NH4", "molybdenum").with_(**kw)


@pytest.mark.parametrize("args, key", [(["--integrator", "rk4"], "integrator"), (["--tolerance", "0.2"], "tolerance"),
                                       (["--fdt", "1e-4"], "fdt"),
                                       (["--integrator", "verlet", "--tolerance", "1e-4"], "tolerance")])
def test_cli_bad_numerics(capsys, args, key):
    base = ["impact", "--particle", "NH4", "--wall", "molybdenum", "--diameter", "4.9e-6", "--speed", "10",
            "--angle", "90"]
    assert main(base + args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and key in err


def test_cli_integrators(capsys):
    base = ["impact", "--particle", "NH4", "--wall", "molybdenum", "--diameter", "4.9e-6", "--speed", "10",
            "--angle", "90", "--json"]
    import json

    assert main(base + ["--integrator", "verlet", "--fdt", "1e-4"]) == 0
    v = json.loads(capsys.readouterr().out)
    assert main(base + ["--tolerance", "1e-6"]) == 0
    a = json.loads(capsys.readouterr().out)
    assert a["cor_n"] == pytest.approx(v["cor_n"], abs=1e-4) and a["steps"] < v["steps"] / 100
