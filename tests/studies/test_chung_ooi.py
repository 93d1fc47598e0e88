"""cases/chung_ooi (slow): both tangential laws against the Chung & Ooi (2011) reference curves of tests 4-6."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

CASE = Path(__file__).resolve().parents[2] / "cases" / "chung_ooi" / "run.py"


@pytest.mark.slow
def test_chung_ooi_tests_4_to_6(tmp_path):
    spec = importlib.util.spec_from_file_location("chung_ooi_run", CASE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    r = mod.run(tmp_path, fdt=2e-4)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chung_ooi.csv", "chung_ooi.png", "chung_ooi_errors.csv"]
    ref, pred = r["reference"], r["predictions"]
    for law in ("cundall_strack", "mindlin"):
        # the sliding branches are the rigid-body Coulomb impulse: both laws on the reference
        x, y = ref["test4_cor_t", "al_oxide"]
        np.testing.assert_allclose(pred["test4_cor_t", "al_oxide"][law][x >= 40], y[x >= 40], atol=0.01)
        # test 5 (steel, mu = 0.3, e = 1), gross sliding: V_s3 = V_s0 - (7/2) mu (1 + e) V_n0 for a solid sphere, so
        # V_s3 / (mu V_n3) = x - 7 exactly; the digitized curve lies 0.025-0.053 above that line (its points
        # (9.988, 3.013), (12.961, 6.013)), so it is held to 0.06
        x, y = ref["test5_recoil", "steel"]
        np.testing.assert_allclose(pred["test5_recoil", "steel"][law][x >= 9], x[x >= 9] - 7.0, atol=2e-3)
        np.testing.assert_allclose(pred["test5_recoil", "steel"][law][x >= 9], y[x >= 9], atol=0.06)
        x, y = ref["test6_recoil", "al_alloy"]
        np.testing.assert_allclose(pred["test6_recoil", "al_alloy"][law][x >= 3.7], y[x >= 3.7], rtol=0.09)
        # the contact point reverses in the partial-slip range of test 5 (V_s3 against V_s0)
        x, _ = ref["test5_recoil", "fem"]
        assert np.min(pred["test5_recoil", "fem"][law][(x > 2) & (x < 6)]) < -1.0
    err = {(q, c, v): rms for q, c, v, rms, _ in r["errors"]}
    # Mindlin's microslip is closer to the FEM of test 5 and to the measured CoR_t of test 4
    assert err["test5_recoil", "fem", "mindlin"] < 0.6 * err["test5_recoil", "fem", "cundall_strack"]
    assert err["test4_cor_t", "experiment", "mindlin"] < 0.6 * err["test4_cor_t", "experiment", "cundall_strack"]
    # test 6 (e = 0.5): without the tangential dashpot the stick-regime recoil is far off the reference
    assert err["test6_beta", "al_alloy", "cundall_strack_undamped"] > 1.5 * err["test6_beta", "al_alloy",
                                                                               "cundall_strack"]
    assert abs(r["test6_cor_n"] - 0.5) < 0.01
