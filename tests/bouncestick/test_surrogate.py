"""The DEM surrogate: capture-speed surface and rebound tables exact at their nodes, accurate between them
(against the DEM on random impacts), HDF5 round trip, wrong files, out-of-range inputs, temperature axes,
the CLI."""

import math

import h5py
import numpy as np
import pytest

from bouncestick import ImpactModel, InputError
from bouncestick.surrogate import DEMSurrogate
from bouncestick.surrogate_io import describe
from bouncestick.surrogate_kernels import HI_RATIO
from bouncestick_cli import main

#: issue 11 item 3: NH4 on molybdenum, 1-10 um, 0.5-100 m/s, 5-90 deg, default resolution
TARGET = {"disagreement": 0.002, "cor_n_p95": 0.01, "cor_n_p99": 0.03}


@pytest.fixture(scope="module")
def dem():
    return ImpactModel.from_names("NH4", "molybdenum").with_(integrator="verlet", fdt=2e-3)


@pytest.fixture(scope="module")
def fast(dem):
    return DEMSurrogate.train(dem, check=0)  # default ranges and resolution


def test_exact_at_nodes(dem):
    """At a base node the capture speed is the bisection's, and at a threshold-coordinate node the rebound
    is the DEM's at that speed."""
    s = DEMSurrogate.train(dem, diameter=(2e-6, 8e-6), speed=(1.0, 50.0), angle=(10.0, 90.0), n=(3, 5, 3, 1),
                           check=0)
    d, a = (x.ravel() for x in np.meshgrid(np.exp(s.axes["ln_diameter"]), s.axes["angle"], indexing="ij"))
    vc = s.capture_speed(d, a)
    np.testing.assert_allclose(vc * np.sin(np.radians(a)), np.exp(s.boundary.ravel()), rtol=1e-12)
    stuck_below = dem.impact_batch(d, vc * (1 - 1e-3), a)["stuck"]
    bounce_at = ~dem.impact_batch(d, vc, a)["stuck"]
    inside = (vc > 1.0) & (vc < 50.0)
    assert inside.sum() >= 3 and stuck_below[inside].all() and bounce_at[inside].all()
    span = np.maximum(math.log(50.0) - np.log(vc), math.log(HI_RATIO))
    for k in (1, 3):  # interior xi nodes
        v = vc * np.exp(s.xi[k] ** 2 * span)
        ok = inside & (v <= 50.0)
        got, ref = s.impact_batch(d[ok], v[ok], a[ok]), dem.impact_batch(d[ok], v[ok], a[ok])
        assert ok.sum() >= 3 and not got["stuck"].any()
        for key in ("cor_n", "vt_rebound", "omega"):  # the speed here and in training differ by rounding, which
            # moves an adaptive DEM's result by up to its tolerance (interpolation errors are ~1e-3)
            np.testing.assert_allclose(got[key], ref[key], rtol=1e-5, atol=1e-9)


def test_accuracy_against_the_dem_quick(fast):
    """The issue's targets on random impacts over the trained range (DEM at f_dt = 2e-3; the full check
    with the default DEM is test_accuracy_against_the_default_dem)."""
    m = fast.measure(1500, seed=7)
    assert m["disagreement"] <= TARGET["disagreement"], m
    assert m["cor_n_p95"] <= TARGET["cor_n_p95"] and m["cor_n_p99"] <= TARGET["cor_n_p99"], m


@pytest.mark.slow
def test_accuracy_against_the_default_dem():
    dem = ImpactModel.from_names("NH4", "molybdenum")
    s = DEMSurrogate.train(dem, check=4000)
    m = s.measured
    assert m["impacts"] == 4000 and m["disagreement"] <= TARGET["disagreement"], m
    assert m["cor_n_p95"] <= TARGET["cor_n_p95"] and m["cor_n_p99"] <= TARGET["cor_n_p99"], m


def test_a_coarser_table_is_worse(dem, fast):
    """The error falls with resolution (the test that the accuracy above is the tables', not luck)."""
    coarse = DEMSurrogate.train(dem, n=(3, 4, 3, 1), check=0)
    a, b = coarse.measure(600, seed=3), fast.measure(600, seed=3)
    assert b["cor_n_p95"] < 0.5 * a["cor_n_p95"]


def test_save_load_round_trip_is_bit_identical(tmp_path, dem, fast):
    path = tmp_path / "table.h5"
    fast.info["measured"] = {"impacts": 1, "disagreement": 0.0}
    fast.save(path)
    back = DEMSurrogate.load(path, expect=dem)
    other = DEMSurrogate.load(path)  # its model rebuilt from the file
    rng = np.random.default_rng(5)
    d = np.exp(rng.uniform(np.log(1e-6), np.log(1e-5), 5000))
    v, a = rng.uniform(0.5, 100, 5000), rng.uniform(5, 90, 5000)
    ref = fast.impact_batch(d, v, a)
    for s in (back, other):
        got = s.impact_batch(d, v, a)
        for key in ("stuck", "cor_n", "cor_t", "omega", "vn_rebound", "vt_rebound"):
            assert np.array_equal(got[key], ref[key]), key
        assert s.ranges == fast.ranges and s.info == fast.info
    assert describe(other.model) == describe(dem) and other.particle.density == dem.particle.density


def test_wrong_pair_version_or_corrupt_file(tmp_path, dem, fast):
    path = tmp_path / "table.h5"
    fast.save(path)
    with pytest.raises(InputError, match="trained for NH4/molybdenum .*NH4/silicon"):
        DEMSurrogate.load(path, expect=ImpactModel.from_names("NH4", "silicon").with_(integrator="verlet",
                                                                                          fdt=2e-3))
    with pytest.raises(InputError, match="e0: 0.78 in the file, 0.5 expected"):
        DEMSurrogate.load(path, expect=dem.only(*dem.families, e0=0.5))
    with pytest.raises(InputError, match="fdt"):
        DEMSurrogate.load(path, expect=dem.with_(fdt=1e-3))
    with h5py.File(path, "r+") as h:
        h.attrs["bouncestick_version"] = "0.0.0-other"
    with pytest.raises(InputError, match="trained with bouncestick 0.0.0-other"):
        DEMSurrogate.load(path)
    bad = tmp_path / "bad.h5"
    bad.write_bytes(b"not an hdf5 file at all")
    with pytest.raises(InputError, match="not a readable bouncestick surrogate file") as exc:
        DEMSurrogate.load(bad)
    assert "\n" not in str(exc.value)
    fast.save(path)
    with h5py.File(path, "r+") as h:
        del h["boundary"]
    with pytest.raises(InputError, match="not a readable"):
        DEMSurrogate.load(path)
    with pytest.raises(InputError, match="does not exist"):
        DEMSurrogate.load(tmp_path / "none.h5")


def test_out_of_range_is_an_error_or_a_counted_clamp(dem, fast):
    with pytest.raises(InputError, match=r"speed 150 m/s is outside the trained range 0.5 to 100 m/s"):
        fast.impact_batch([5e-6], [150.0], [45.0])
    with pytest.raises(InputError, match="diameter"):
        fast.impact_batch([2e-5], [10.0], [45.0])
    with pytest.raises(InputError, match="spin ratio .*trained spin-free"):
        fast.impact_batch([5e-6], [10.0], [45.0], [1e5])
    clamp = DEMSurrogate(fast.model, fast.axes, fast.boundary, fast.xi, fast.tables, fast.ranges,
                         on_out_of_range="clamp")
    r = clamp.impact_batch([5e-6, 5e-6, 5e-6], [150.0, 100.0, 10.0], [45.0, 45.0, 2.0])
    assert clamp.out_of_range == 2 and r["warnings"] == 2 and list(r["out_of_range"]) == [True, False, True]
    assert r["cor_n"][0] == r["cor_n"][1] and "clamped" in r["warning"][0] and r["warning"][1] == ""
    with pytest.raises(InputError, match="on_out_of_range"):
        DEMSurrogate.load("x.h5", on_out_of_range="ignore")


def test_spin_axis(dem):
    s = DEMSurrogate.train(dem, diameter=(3e-6, 6e-6), speed=(2.0, 40.0), angle=(20.0, 70.0), n=(3, 6, 3, 3),
                           check=0)
    d, v, a = 4e-6, 20.0, 45.0
    for ratio in (-1.0, 0.0, 1.0):  # spin ratio nodes
        w = ratio * v / (0.5 * d)
        got, ref = s.impact(d, v, a, w), dem.impact(d, v, a, w)
        assert got.stuck == ref.stuck and abs(got.cor_n - ref.cor_n) < 0.02
    with pytest.raises(InputError, match="spin ratio"):
        s.impact(d, v, a, 2.0 * v / (0.5 * d))


def test_temperature_axis_from_the_materials_tables():
    """hot_ard's stiffness and yield stress are tables in T: the surrogate gets a temperature axis at the
    tables' nodes and matches the DEM there."""
    hot = ImpactModel.from_names("hot_ard", "alumina").with_(integrator="verlet", fdt=2e-2)
    s = DEMSurrogate.train(hot, diameter=(5e-6, 2e-5), speed=(1.0, 30.0), angle=(30.0, 90.0), n=(2, 4, 2, 1),
                           temperature=(1100.0, 1200.0), check=0)
    assert list(s.axes) == ["ln_diameter", "angle", "temperature"]
    np.testing.assert_array_equal(s.axes["temperature"], [1100.0, 1125.0, 1150.0, 1175.0, 1200.0])
    with pytest.raises(InputError, match="temperature axis"):
        s.impact(1e-5, 10.0, 90.0)
    with pytest.raises(InputError, match="temperature 1300 K is outside"):
        s.impact(1e-5, 10.0, 90.0, temperature=1300.0)
    d, a, t = np.array([5e-6, 2e-5]), np.array([90.0, 30.0]), np.array([1150.0, 1175.0])
    vc = s.capture_speed(d, a, temperature=t)
    span = np.maximum(math.log(30.0) - np.log(vc), math.log(HI_RATIO))
    v = vc * np.exp(s.xi[2] ** 2 * span)
    got, ref = s.impact_batch(d, v, a, temperature=t), hot.impact_batch(d, v, a, temperature=t)
    np.testing.assert_allclose(got["cor_n"], ref["cor_n"], rtol=1e-5)
    cold = s.impact_batch(d, v, a, temperature=np.full(2, 1100.0))
    assert np.any(np.abs(cold["cor_n"] - got["cor_n"]) > 1e-3)  # the axis matters


def test_spin_and_temperature_axes_exact_at_nodes_and_linear_between():
    """Four base axes (ln d, angle, spin ratio, temperature: the kernel's path for more than one extra axis):
    the capture-speed surface is the trained one at every node, and linear in the spin ratio and in the
    temperature between their nodes."""
    hot = ImpactModel.from_names("hot_ard", "alumina").with_(integrator="verlet", fdt=2e-2)
    s = DEMSurrogate.train(hot, diameter=(5e-6, 2e-5), speed=(1.0, 30.0), angle=(30.0, 90.0), n=(2, 4, 2, 3),
                           temperature=(1100.0, 1150.0), check=0)
    assert list(s.axes) == ["ln_diameter", "angle", "spin_ratio", "temperature"]
    grids = np.meshgrid(*(s.axes[k] for k in s.axes), indexing="ij")
    ld, a, sr, t = (x.ravel() for x in grids)
    d = np.exp(ld)
    vc = s.capture_speed(d, a, sr, temperature=t)
    np.testing.assert_allclose(vc * np.sin(np.radians(a)), np.exp(s.boundary.ravel()), rtol=1e-12)
    g = s.boundary  # (d, angle, spin, T)
    tm = 0.5 * (s.axes["temperature"][0] + s.axes["temperature"][1])
    sm = 0.25 * s.axes["spin_ratio"][0] + 0.75 * s.axes["spin_ratio"][1]
    d2, a2 = np.exp(s.axes["ln_diameter"][1]), s.axes["angle"][0]
    got = math.log(s.capture_speed(d2, a2, sm, temperature=tm)[0] * math.sin(math.radians(a2)))
    want = 0.5 * (0.25 * (g[1, 0, 0, 0] + g[1, 0, 0, 1]) + 0.75 * (g[1, 0, 1, 0] + g[1, 0, 1, 1]))
    assert got == pytest.approx(want, rel=1e-12)
    # impacts through the whole kernel: stuck just below the capture speed, rebound just above it
    ok = (vc > 1.01) & (vc < 29.0)
    assert ok.sum() >= 6
    for f, stuck in ((0.99, True), (1.01, False)):
        v = f * vc[ok]
        r = s.impact_batch(d[ok], v, a[ok], sr[ok] * v / (0.5 * d[ok]), temperature=t[ok])
        assert (r["stuck"] == stuck).all() and np.isfinite(r["cor_n"]).all()


def test_bad_training_input(dem):
    for kw, match in ((dict(speed=(10.0, 1.0)), "speed"), (dict(angle=(5.0, 95.0)), "angle"),
                      (dict(n=(1, 4, 4, 1)), "resolution"), (dict(n=(4, 4)), "resolution"),
                      (dict(check=-1), "check"), (dict(on_out_of_range="maybe"), "on_out_of_range")):
        with pytest.raises(InputError, match=match):
            DEMSurrogate.train(dem, **kw)
    with pytest.raises(InputError, match="temperature range"):
        DEMSurrogate.train(ImpactModel.from_names("hot_ard", "alumina"), temperature=(200.0, 1200.0))
    with pytest.raises(InputError, match="wall_temperature range given, but hot_ard/alumina has no"):
        DEMSurrogate.train(ImpactModel.from_names("hot_ard", "alumina"), temperature=(300.0, 1200.0),
                           wall_temperature=(300.0, 1200.0))


def test_cli_train_and_show(tmp_path, capsys):
    out = tmp_path / "t.h5"
    rc = main(["surrogate", "train", "--particle", "NH4", "--wall", "molybdenum", "--diameter-range", "2e-6,8e-6",
               "--speed-range", "1,50", "--resolution", "3,4,3,1", "--check", "50", "--output", str(out)])
    text = capsys.readouterr().out
    assert rc == 0 and out.is_file() and "disagreement" in text
    s = DEMSurrogate.load(out, expect=ImpactModel.from_names("NH4", "molybdenum"))
    assert s.ranges["diameter"] == (2e-6, 8e-6) and s.measured["impacts"] == 50
    assert main(["surrogate", "show", str(out)]) == 0 and "NH4/molybdenum" in capsys.readouterr().out
    rc = main(["surrogate", "train", "--particle", "NH4", "--wall", "molybdenum", "--speed-range", "5,1",
               "--output", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "speed range" in err
    assert main(["surrogate", "show", str(tmp_path / "none.h5")]) == 2
