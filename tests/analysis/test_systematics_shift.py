"""The systematics estimate of issue 17 (jamshear.analysis.systematics) on synthetic data.

The synthetic Eq. 17 runs (``analysis_synthetic.scaling_runs``) are made with chosen
exponents; two sets made with the same generator seed are the same samples (the same
sample-to-sample factors and measurement noise), so a variant that differs only in one
exponent has a known paired shift. Tolerances are justified next to each assertion.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from analysis_synthetic import A1, B1, B2, eq17_F, scaling_runs

from jamshear import analysis as an
from jamshear.analysis import systematics as sy
from jamshear.errors import JamshearError

#: a sample spread of gamma_c of 5 % per seed, 2 % measurement noise per point
SPREAD = 0.05


def _sample(name, n_seeds=3, seed=5, **exps):
    runs, st = scaling_runs(n_seeds=n_seeds, seed=seed, seed_noise=SPREAD, **exps)
    return sy.Sample(name, runs), st


def test_a_known_paired_shift_is_recovered_within_its_interval():
    base, st = _sample("base", b1=0.85)
    var, _ = _sample("var", b1=0.95)
    out = sy.shift(var, base, st, st, paired=True)
    assert out["paired"] and out["seeds"] == [1, 2, 3]
    s = out["shift"]["E1"]["b1"]
    # the true shift (0.10) lies in the 68 % interval; the same noise in both sets
    # cancels in the paired difference, so the interval is narrow (well below 0.05)
    assert s["low"] <= 0.10 <= s["high"]
    assert s["high"] - s["low"] < 0.05
    assert s["method"] == "paired jackknife-seeds" and s["n_samples"] == 3
    # baseline 0.85, paper 1.00: a positive shift moves toward the paper, and covers
    # 100 % / 0.15 = 2/3 of the gap
    assert s["verdict"] == sy.TOWARD
    assert s["gap_fraction"] == pytest.approx(0.10 / 0.15, rel=0.05)
    # the exponents the variant did not change: E1 b2 and c do not move beyond the noise
    for q in ("b2", "c"):
        assert out["shift"]["E1"][q]["verdict"] == sy.NOISE, q
    # the model-free b1 sees the same shift (its grid interpolation costs a few 1e-3)
    mf = out["shift"]["model_free"]["b1"]
    assert mf["value"] == pytest.approx(0.10, abs=0.01)
    # the variant's and the baseline's own exponents carry intervals over the seeds
    assert out["exponents"]["E1"]["b1"]["value"] == pytest.approx(0.95, abs=0.01)
    assert out["baseline_exponents"]["E1"]["b1"]["value"] == pytest.approx(0.85, abs=0.01)
    assert out["exponents"]["E1"]["b1"]["n_samples"] == 3


def test_directions_toward_and_away():
    base, st = _sample("base", b1=0.85, b2=1.05)
    away, _ = _sample("away", b1=0.75, b2=1.15)
    out = sy.shift(away, base, st, st, paired=True)
    # b1 below the paper's 1.00 moved further down; b2 above the paper's 0.90 moved up
    assert out["shift"]["E1"]["b1"]["verdict"] == sy.AWAY
    assert out["shift"]["E1"]["b2"]["verdict"] == sy.AWAY
    toward, _ = _sample("toward", b1=0.85, b2=0.95)
    out = sy.shift(toward, base, st, st, paired=True)
    assert out["shift"]["E1"]["b2"]["verdict"] == sy.TOWARD
    assert out["shift"]["E1"]["b2"]["value"] == pytest.approx(-0.10, abs=0.01)
    assert out["shift"]["E1"]["b1"]["verdict"] == sy.NOISE


def test_a_zero_shift_is_not_beyond_the_noise():
    base, st = _sample("base", b1=0.85)
    same, _ = _sample("same", b1=0.85)
    out = sy.shift(same, base, st, st, paired=True)
    for est in sy.ESTIMATES:
        for q in sy.QUANTITIES:
            s = out["shift"][est][q]
            assert s["value"] == 0.0 and s["verdict"] == sy.NOISE, (est, q)
            assert s["low"] <= 0.0 <= s["high"]


def test_zero_shift_with_independent_noise_covers_zero_about_68_percent():
    """Other samples with the same exponents (unpaired: other packings): over 6
    independent realisations each 68 % interval holds 0 in about 4; at least 3 of 6 is
    what a calibrated interval gives with probability 0.96 (binomial, p = 0.68)."""
    base, st = _sample("base", seed=5)
    hits = {q: 0 for q in ("b1", "b2", "c")}
    for k in range(6):
        other, _ = _sample(f"o{k}", seed=100 + k)
        out = sy.shift(other, base, st, st, paired=False)
        for q in hits:
            s = out["shift"]["E1"][q]
            assert s["method"].startswith("unpaired")
            hits[q] += s["verdict"] == sy.NOISE
    assert all(h >= 3 for h in hits.values()), hits


def test_unpaired_shift_combines_the_intervals_in_quadrature():
    v = {"value": 1.0, "low": 0.9, "high": 1.2, "n_samples": 3}
    b = {"value": 0.8, "low": 0.7, "high": 0.84, "n_samples": 2}
    s = sy._combined(v, b)
    assert s["value"] == pytest.approx(0.2)
    assert s["low"] == pytest.approx(0.2 - math.hypot(0.1, 0.04))
    assert s["high"] == pytest.approx(0.2 + math.hypot(0.2, 0.1))
    assert s["n_samples"] == 2
    assert sy._combined({"value": 1.0, "low": None, "high": None}, b)["low"] is None


def test_verdict_rule():
    assert sy.verdict(0.1, 0.05, 0.15, 0.8, 1.0) == sy.TOWARD
    assert sy.verdict(-0.1, -0.15, -0.05, 0.8, 1.0) == sy.AWAY
    assert sy.verdict(0.1, -0.01, 0.2, 0.8, 1.0) == sy.NOISE
    assert sy.verdict(0.0, 0.0, 0.0, 0.8, 1.0) == sy.NOISE
    assert sy.verdict(0.3, 0.25, 0.35, 0.8, 1.0) == sy.TOWARD  # overshoots: still toward
    assert sy.verdict(None, None, None, 0.8, 1.0) == "no interval"
    assert sy.verdict(0.1, math.nan, 0.2, 0.8, 1.0) == "no interval"


def test_one_mu_leaves_b1_undetermined():
    base, st = _sample("base")
    one = {**st, "scaling_mu": [0.01]}
    est = sy.estimates(base, one)
    assert math.isnan(est["E1.b1"]) and math.isnan(est["model_free.b1"])
    assert est["E1.b2"] == pytest.approx(B2, abs=0.02)  # b2 and c still defined
    assert est["E1.b2c"] == pytest.approx(est["E1.b2"] * est["E1.c"])


def test_analysis_settings_axes_change_the_points():
    base, st = _sample("base")
    d_all = sy.sample_points(base, st, 0)[0]
    d_x = sy.sample_points(base, {**st, "scaling_x_max": 30.0}, 0)[0]
    x = d_x["gamma0"] / (d_x["mu"] * d_x["dphi"])
    assert len(d_x) < len(d_all) and (x <= 30.0 * (1 + 1e-9)).all()
    d_min = sy.sample_points(base, {**st, "scaling_dphi_min": 1e-3}, 0)[0]
    assert d_min["dphi"].min() >= 1e-3 * (1 - 1e-9) and len(d_min) < len(d_all)
    # every analysis axis names known settings
    from jamshear.analysis import ANALYSIS_DEFAULTS

    for ax in sy.ANALYSIS_AXES:
        assert set(ax.settings) <= set(ANALYSIS_DEFAULTS), ax.name


def test_fit_scaling_linear_residuals():
    g0 = np.logspace(-9, -2, 29)
    mu, dp, gam = (
        a.ravel() for a in np.meshgrid((1e-3, 1e-2, 1e-1), (5e-4, 2e-3, 1e-2), g0, indexing="ij")
    )
    G_lin = 0.2 + np.sqrt(dp)
    G = G_lin * eq17_F(gam, mu, dp)
    fit = an.fit_scaling(gam, mu, dp, G, G_lin, residuals="linear")
    # exact data: both residuals find the generating exponents to the solver tolerance
    assert fit["b1"]["value"] == pytest.approx(B1, abs=1e-6)
    assert fit["b2"]["value"] == pytest.approx(B2, abs=1e-6)
    with pytest.raises(JamshearError, match="residuals"):
        an.fit_scaling(gam, mu, dp, G, G_lin, residuals="squared")


def test_e1_residuals_per_x_range():
    # Eq. 17 data with the paper's exponents and 2 % noise per point: the E1 fit's
    # residuals ln(G / G_lin) - ln F are that noise, mean ~0 in every x range (each
    # range holds >= 20 points: the mean's sd is <= 0.02 / sqrt(20) = 0.0045, 0.015 is
    # > 3 sd) and rms ~ 0.02 (the noise of G and of G_lin, 0.015-0.04)
    runs, st = scaling_runs(n_seeds=3, seed=7)
    clean = sy.e1_residuals(sy.Sample("clean", runs), st)
    assert [(r["x_low"], r["x_high"]) for r in clean] == list(sy.X_RANGES)
    for r in clean:
        assert r["n"] >= 20, r
        assert abs(r["mean"]) < 0.015, r
        assert 0.01 < r["rms"] < 0.04, r
        # the refit on the other ranges (>= 400 points of 2 % noise) finds the generating
        # exponents to the fit's own error (~0.005 here): no range alone sets them
        w = r["without"]
        assert w["b1"] == pytest.approx(B1, abs=0.015), r
        assert w["b2"] == pytest.approx(B2, abs=0.015), r
        assert w["c"] == pytest.approx(A1, abs=0.015), r
    # a tail 30 % above the scaling form at x = gamma0 / (mu dphi) >= 10 (a tail that
    # the crossover does not share): the fit bends toward it (a larger c) and the
    # residuals show where it strains: at the step, below it (3 <= x < 10, the fit
    # overshoots: mean < -0.05, > 10 sd of the clean mean) and above it (> 0), while the
    # plateau (x < 0.3) stays at the noise
    bent = runs.copy()
    x = bent["gamma0"] / (bent["mu"] * bent["dphi"])
    bent.loc[x >= 10, "G_storage"] *= 1.3
    res = {r["x_low"]: r for r in sy.e1_residuals(sy.Sample("bent", bent), st)}
    assert res[3.0]["mean"] < -0.05 and res[10.0]["mean"] > 0.0
    assert res[3.0]["rms"] > 2 * clean[3]["rms"]
    assert abs(res[0.0]["mean"]) < 0.015 and res[0.0]["rms"] < 0.04
    # leaving the bent tail out leaves the clean points only: the refit is the clean
    # set's refit without its tail, to the last digit; leaving any other range out
    # keeps the tail's pull (b2 of the full bent fit, not the clean one)
    assert res[10.0]["without"] == clean[4]["without"]
    full = sy.estimates(sy.Sample("bent", bent), st)
    assert res[0.0]["without"]["b2"] == pytest.approx(full["E1.b2"], abs=1e-3)
    assert abs(full["E1.b2"] - B2) > 5e-3
    # no E1 fit (no points): no residuals
    assert sy.e1_residuals(sy.Sample("empty", runs.iloc[:0]), st) == []


def test_e1_residuals_per_curve():
    # clean Eq. 17 data: every curve (mu, dphi) on the scaling form, mean ~0 (each
    # curve holds 3 samples x 20 gamma0 past G_lin's points; its mean moves with the
    # curve's G_lin, which all its points share: ~1 % per sample from the few gamma0
    # it averages, up to 0.02 over 18 curves; the bent curve below sits at -0.1)
    runs, st = scaling_runs(n_seeds=3, seed=7)
    clean = sy.e1_residuals_per_curve(sy.Sample("clean", runs), st)
    assert len(clean) == 3 * 6
    assert all(abs(r["mean"]) < 0.03 and r["rms"] < 0.04 for r in clean), clean
    # one curve whose gamma_c is half the scaling form's (mu = 0.01, dphi = 1e-3: G at
    # twice the x): its mean is well below the others' (it sits below F past the
    # crossover), and the refit without it finds the generating exponents back
    bent = runs.copy()
    one = np.isclose(bent["mu"], 1e-2) & np.isclose(bent["phi_offset"], 1e-3)
    g = bent.loc[one, "gamma0"].to_numpy()
    bent.loc[one, "G_storage"] *= eq17_F(2 * g, 1e-2, 1e-3) / eq17_F(g, 1e-2, 1e-3)
    rows = {(r["mu"], r["phi_offset"]): r for r in sy.e1_residuals_per_curve(
        sy.Sample("bent", bent), st)}  # fmt: skip
    hit = rows[(0.01, 0.001)]
    assert hit["mean"] < -0.1 and hit["rms"] > 0.2
    others = [r for k, r in rows.items() if k != (0.01, 0.001)]
    assert max(abs(r["mean"]) for r in others) < abs(hit["mean"]) / 3
    w = hit["without"]
    assert (w["b1"], w["b2"], w["c"]) == pytest.approx((B1, B2, A1), abs=0.015)
    # a run placed on a saved compression state sits off its nominal offset, by sample
    # (0.0097 for 0.01 in sample 1 only): alone it splits that curve in two; with the
    # configured offsets it is one curve again, the same rows as the clean set's
    snapped = runs.copy()
    snapped.loc[(snapped["seed"] == 1) & np.isclose(snapped["phi_offset"], 1e-2), "phi_offset"] = (
        0.0097
    )
    split = sy.e1_residuals_per_curve(sy.Sample("snapped", snapped), st)
    assert len(split) == 3 * 6 + 3
    nominal = (5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 3e-2)
    merged = sy.e1_residuals_per_curve(sy.Sample("snapped", snapped), st, nominal, 5e-4)
    assert merged == clean
    # exact matching (no tolerance) leaves the snapped runs their own curve, as does a
    # tolerance smaller than their 3e-4: no run is moved farther than the snap can put it
    for tol in (0.0, 2e-4):
        assert sy.e1_residuals_per_curve(sy.Sample("snapped", snapped), st, nominal, tol) == split


def test_estimator_gap_is_paired_and_finds_a_bias_of_one_estimator():
    # clean Eq. 17 data: both estimators find the generating exponents; their gap is
    # E1 - model-free of the same refits, small (the two estimators' own biases on
    # these grids, < 0.01) with a paired interval narrower than the band (0.05)
    runs, st = scaling_runs(n_seeds=4, seed=7)
    clean = sy.Sample("clean", runs)
    gap, iv = sy.estimator_gap(clean, st), sy.intervals(clean, st)
    for q in ("b1", "b2", "c"):
        assert gap[q]["value"] == pytest.approx(
            iv[f"E1.{q}"]["value"] - iv[f"model_free.{q}"]["value"], abs=1e-12
        )
        assert abs(gap[q]["value"]) < 0.01 and gap[q]["n_samples"] == 4
        assert -0.015 < gap[q]["low"] <= gap[q]["value"] <= gap[q]["high"] < 0.015, q
    # the x >= 10 tail 50 % high at dphi > scaling_tail_dphi_max only: points the E1
    # fit uses and the model-free estimate does not (its c comes from dphi <= 3e-3, its
    # b1, b2 from the crossover): E1's b2 moves, the gap in b2 is well outside 0 with
    # an interval that says so, while c (set by the clean small-dphi tail in both) stays
    bent = runs.copy()
    x = bent["gamma0"] / (bent["mu"] * bent["dphi"])
    bent.loc[(x >= 10) & (bent["dphi"] > st["scaling_tail_dphi_max"]), "G_storage"] *= 1.5
    g = sy.estimator_gap(sy.Sample("bent", bent), st)
    assert g["b2"]["low"] > 0.05
    assert abs(g["c"]["value"]) < 0.02


def test_per_sample_recovers_each_samples_exponents_and_leaves_an_incomplete_one_out():
    # Eq. 17 data, 3 samples: each sample alone recovers the generating b1, b2, c by
    # both estimates (2 % noise on one sample: 0.05), and equals estimates() on that seed
    runs, st = scaling_runs(n_seeds=3, seed=11)
    sample = sy.Sample("clean", runs)
    rows = sy.per_sample(sample, st)
    assert [r["seed"] for r in rows] == [1, 2, 3]
    for r in rows:
        assert r["mu"] == [1e-3, 1e-2, 1e-1]
        for est in sy.ESTIMATES:
            for q, want in (("b1", B1), ("b2", B2), ("c", A1)):
                assert r[est][q] == pytest.approx(want, abs=0.05), (r["seed"], est, q)
        one = sy.estimates(sample, st, [r["seed"]])
        assert r["E1"]["b1"] == one["E1.b1"] and r["model_free"]["c"] == one["model_free.c"]
    # a sample without one of the study's mu has no values (its fit is another one)
    cut = runs[~((runs["seed"] == 3) & (runs["mu"] == 0.1))]
    rows = sy.per_sample(sy.Sample("cut", cut), st)
    assert rows[2]["mu"] == [1e-3, 1e-2]
    assert all(v is None for est in sy.ESTIMATES for v in rows[2][est].values())
    assert rows[0]["E1"]["b1"] == pytest.approx(B1, abs=0.05)
