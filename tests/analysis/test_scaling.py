"""Tests of the scaling law (Eq. 17, F of Eq. E1, App. E): jamshear.analysis.scaling.

The synthetic sets (``analysis_synthetic``) come from the paper's own forms with a
fixed random seed; tolerances are justified next to each assertion.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from analysis_synthetic import A0, A1, B1, B2, scaling_grid
from scipy import stats

from jamshear import analysis as an
from jamshear.errors import JamshearError

# --------------------------------------------------------------------------- scaling law


def test_scaling_function_limits():
    # F -> 1 for x -> 0 and F -> e^{-A0} x^{-A1} for x -> inf (Eq. 18 with c = A1)
    assert an.scaling_function(1e-12, A0, A1) == pytest.approx(1.0, abs=1e-12)
    x = 1e8
    assert an.scaling_function(x, A0, A1) == pytest.approx(math.exp(-A0) * x ** (-A1), rel=1e-6)
    assert np.all(np.isfinite(an.scaling_function(np.array([1e-300, 1e300]), A0, A1)))


def test_fit_scaling_recovers_paper_exponents():
    gam, mu, dphi, G, G_lin = scaling_grid()
    fit = an.fit_scaling(gam, mu, dphi, G, G_lin)
    # 693 points with 2 % log-noise: the statistical errors are ~1e-3, so 3 % (the
    # brief's acceptance criterion) is many standard errors wide.
    assert fit["b1"]["value"] == pytest.approx(B1, rel=0.03)
    assert fit["b2"]["value"] == pytest.approx(B2, rel=0.03)
    assert fit["c"]["value"] == pytest.approx(A1, rel=0.03)
    assert fit["A1"] == fit["c"]
    # A0 is the intercept of ln x, worse conditioned (b1 ln mu, b2 ln dphi ~ -10 each):
    # still within 0.1 of -1.13 (the paper's own error on it is 0.22)
    assert fit["A0"]["value"] == pytest.approx(A0, abs=0.1)
    for k in ("b1", "b2", "c", "A0", "A1"):
        e = fit[k]["stderr"]
        assert math.isfinite(e) and e > 0
        # the estimate is consistent with the truth within 5 standard errors
        truth = {"b1": B1, "b2": B2, "c": A1, "A0": A0, "A1": A1}[k]
        assert abs(fit[k]["value"] - truth) < 5 * e
    assert fit["n_points"] == gam.size
    # residuals are ln(1 + 0.02 n) ~ 0.02 n, so chi2_red ~ 0.02^2 = 4e-4
    assert fit["chi2_red"] == pytest.approx(4e-4, rel=0.2)


def test_fit_scaling_uses_only_valid_points_and_sigma():
    gam, mu, dphi, G, G_lin = scaling_grid(noise=0.0)
    # append junk that must be ignored: mu = 0, dphi <= 0, G <= 0, NaN
    gam2 = np.r_[gam, 1e-6, 1e-6, 1e-6, 1e-6]
    mu2 = np.r_[mu, 0.0, 1e-2, 1e-2, 1e-2]
    dphi2 = np.r_[dphi, 1e-3, -1e-3, 1e-3, 1e-3]
    G2 = np.r_[G, 0.1, 0.1, -0.1, np.nan]
    Gl2 = np.r_[G_lin, 0.3, 0.3, 0.3, 0.3]
    fit = an.fit_scaling(gam2, mu2, dphi2, G2, Gl2, sigma=np.full(gam2.size, 0.02))
    assert fit["n_points"] == gam.size
    # exact data: the fit is exact up to the solver tolerance
    assert fit["b1"]["value"] == pytest.approx(B1, abs=1e-6)
    assert fit["b2"]["value"] == pytest.approx(B2, abs=1e-6)
    assert fit["A0"]["value"] == pytest.approx(A0, abs=1e-5)


def test_fit_scaling_with_a_held_exponent():
    """Holding b2 at its true value refits b1, A0, A1 to the truth with the free fit's
    chi^2 (ratio 1 within the noise); holding it 0.5 away makes the collapse worse by
    far more than the noise (2 % log noise: chi^2_red 4e-4); a held parameter has stderr
    0; an unknown name is refused. The free fit's path is unchanged by the option."""
    gam, mu, dphi, G, G_lin = scaling_grid()
    free = an.fit_scaling(gam, mu, dphi, G, G_lin)
    assert an.fit_scaling(gam, mu, dphi, G, G_lin, fixed={}) == free
    at_truth = an.fit_scaling(gam, mu, dphi, G, G_lin, fixed={"b2": B2})
    assert at_truth["b2"] == {"value": B2, "stderr": 0.0}
    assert at_truth["b1"]["value"] == pytest.approx(B1, rel=0.03)
    assert at_truth["c"]["value"] == pytest.approx(A1, rel=0.03)
    # free has 1 parameter more: chi2 no larger, and within 1 % here
    assert free["chi2_red"] <= at_truth["chi2_red"] <= 1.01 * free["chi2_red"]
    wrong = an.fit_scaling(gam, mu, dphi, G, G_lin, fixed={"b2": B2 + 0.5})
    assert wrong["chi2_red"] > 5 * free["chi2_red"]
    with pytest.raises(JamshearError, match="fixed"):
        an.fit_scaling(gam, mu, dphi, G, G_lin, fixed={"b3": 1.0})


def test_fit_scaling_too_few_points():
    with pytest.raises(JamshearError, match="usable points"):
        an.fit_scaling([1e-6] * 3, [1e-2] * 3, [1e-3] * 3, [0.1] * 3, [0.2] * 3)


# --------------------------------------------------------------------------- issue 10


T95_OVER_T68 = float(stats.t.ppf(0.975, 3) / stats.t.ppf(0.84, 3))


def _blocks():
    from analysis_synthetic import scaling_runs

    from jamshear.analysis.g_lin import g_lin_table_from_settings
    from jamshear.analysis.scaling import scaling_block
    from jamshear.analysis.scaling_free import model_free_block

    runs, st = scaling_runs()
    glin = g_lin_table_from_settings(runs, None, st)
    glin["phi_c_err"] = 1e-4
    return runs, glin, st, scaling_block(glin, runs, st), model_free_block(glin, runs, st)


def test_scaling_points_restricted():
    from jamshear.analysis.scaling import scaling_points

    runs, glin, st, _, _ = _blocks()
    d = scaling_points(glin, runs, st)
    assert d["gamma0"].max() < 1e-2 and d["gamma0"].min() > 1e-9
    assert (d["mu"] > 0).all()
    extra = runs.assign(mu=0.0)
    assert len(scaling_points(glin, extra, st)) == 0  # no frictionless floor
    keep = scaling_points(glin, runs, st, exclude_glin_points=False)
    assert keep["gamma0"].min() == pytest.approx(1e-10)


def test_both_scaling_estimators_recover_truth_with_intervals():
    # 4 seeds x 3 mu x 6 dphi x 24 gamma0 with 2 % noise, phi_c known to 1e-4
    _, _, _, e1, mf = _blocks()
    truth = {"b1": B1, "b2": B2, "c": A1}
    for name, blk, tol in (("E1", e1, 0.01), ("model-free", mf, 0.02)):
        for k, t in truth.items():
            b = blk[k]
            # E1: the fit of the generating form, 1 % (stderr ~ 1e-3); model-free: the
            # log-interpolated crossing errs by up to ~0.03 in ln gamma_c per curve, 2 %
            assert b["value"] == pytest.approx(t, rel=tol), (name, k)
            iv = b["interval"]
            assert iv["method"] == "jackknife-seeds" and iv["n_samples"] == 4
            assert iv["phi_c_shift"] is not None
            half = (iv["high"] - iv["low"]) / 2
            # a 68 % interval misses the truth 1 time in 3; asked here: the truth within
            # the 95 % interval of the same jackknife (half width x t_{3,.975}/t_{3,.84}
            # = 2.65 for 4 seeds)
            assert abs(b["value"] - t) <= T95_OVER_T68 * half, (name, k, b)
    # b2 is what phi_c moves: the shifted refits dominate its interval
    for blk in (e1, mf):
        sh = blk["phi_c_shift"]["b2"]
        assert sh["minus"] > blk["b2"]["value"] > sh["plus"]
        assert blk["b2"]["interval"]["low"] <= B2 <= blk["b2"]["interval"]["high"]
    assert mf["n_curves"] >= 60 and mf["n_tail_points"] >= 50


def test_half_crossing_and_gamma_c_regression():
    from jamshear.analysis.scaling_free import fit_gamma_c, fit_tail, half_crossing

    g = np.array([1e-6, 1e-5, 1e-4])
    # ln r linear in ln g between 1e-5 (r = 1) and 1e-4 (r = 0.25): 1/2 at 10^-4.5
    assert half_crossing(g, [1.0, 1.0, 0.25]) == pytest.approx(10**-4.5, rel=1e-12)
    assert math.isnan(half_crossing(g, [0.4, 0.3, 0.2]))
    # no point near the crossing: the G_lin anchor at 1e-7 and tail points at 1e-3,
    # 5e-3 only (the default run's x >> 1 block at a new phi - phi_c) -- interpolating
    # over 4 decades moved the model-free b1 from 0.82 to 0.62; a decade is allowed
    assert math.isnan(half_crossing([1e-7, 1e-3, 5e-3], [1.0, 0.05, 0.02]))
    assert half_crossing([1e-5, 1e-4], [1.0, 0.25]) == pytest.approx(10**-4.5, rel=1e-12)
    assert math.isnan(half_crossing([1e-5, 1.1e-4], [1.0, 0.25]))
    assert math.isfinite(half_crossing([1e-5, 1.1e-4], [1.0, 0.25], max_ratio=20.0))
    mu = np.array([1e-3, 1e-2, 1e-3, 1e-2])
    dp = np.array([1e-3, 1e-3, 1e-2, 1e-2])
    fit = fit_gamma_c(mu, dp, 2.0 * mu**1.1 * dp**0.8)
    assert fit["b1"][0] == pytest.approx(1.1) and fit["b2"][0] == pytest.approx(0.8)
    with pytest.raises(JamshearError, match="need >= 2"):
        fit_gamma_c(mu[:2], dp[:2], mu[:2])
    x = np.logspace(1, 3, 9)
    c, _, n = fit_tail(x, 1 / (1 + x**1.13))
    assert c == pytest.approx(1.13, rel=1e-9) and n == 9
