"""Tests of jamshear.analysis on synthetic data with known answers.

Every synthetic set is generated from the paper's own forms (Eq. 17 + E1, Eq. 24,
the App. D step) with a fixed random seed, so the fits must return the parameters
that generated them; tolerances are justified next to each assertion.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from jamshear import analysis as an
from jamshear.errors import JamshearError
from jamshear.naming import select

B1, B2, A0, A1 = 1.0, 0.9, -1.13, 1.13
MUS = (1e-2, 1e-3, 1e-4)
DPHIS = (1e-4, 2e-4, 5e-4, 1e-3, 3e-3, 1e-2, 3e-2)


def eq17_F(gamma0, mu, dphi, b1=B1, b2=B2, a0=A0, a1=A1):
    """F(gamma0 / (mu^b1 dphi^b2)) of Eqs. 17 and E1."""
    x = np.asarray(gamma0) / (np.asarray(mu) ** b1 * np.asarray(dphi) ** b2)
    return 1.0 / (1.0 + np.exp(a0 + a1 * np.log(x)))


def scaling_grid(noise=0.02, seed=1):
    """G on the (mu, dphi, gamma0) grid of the brief, with multiplicative noise."""
    g0 = np.logspace(-9, -1, 33)
    mu, dphi, gam = (a.ravel() for a in np.meshgrid(MUS, DPHIS, g0, indexing="ij"))
    G_lin = 0.2 + np.sqrt(dphi)
    rng = np.random.default_rng(seed)
    G = G_lin * eq17_F(gam, mu, dphi) * (1.0 + noise * rng.standard_normal(gam.size))
    return gam, mu, dphi, G, G_lin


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


def test_fit_scaling_too_few_points():
    with pytest.raises(JamshearError, match="usable points"):
        an.fit_scaling([1e-6] * 3, [1e-2] * 3, [1e-3] * 3, [0.1] * 3, [0.2] * 3)


# --------------------------------------------------------------------------- phi_c


def phi_grid():
    # round() is correctly rounded, so 0.8415 is the same double as the literal
    return np.array([round(0.84 + 1e-4 * k, 10) for k in range(31)])


def step_G(phi, rng, noise=2e-4):
    return np.where(phi >= 0.8415, 0.2, 0.0) + noise * rng.standard_normal(phi.size)


def test_find_phi_c_exact_on_step_unsorted():
    rng = np.random.default_rng(0)
    phi = phi_grid()
    G = step_G(phi, rng)
    noise = np.full(phi.size, 2e-4)
    perm = rng.permutation(phi.size)
    assert an.find_phi_c(phi[perm], G[perm], noise[perm]) == 0.8415


def test_find_phi_c_rejects_spike_with_large_noise():
    rng = np.random.default_rng(0)
    phi = phi_grid()
    G = step_G(phi, rng)
    noise = np.full(phi.size, 2e-4)
    i = int(np.flatnonzero(phi == 0.841)[0])
    G[i], noise[i] = 5e-3, 6e-3  # above G_th, but within its own noise
    G[i + 1], noise[i + 1] = 4e-3, 5e-3  # a second one, so persist alone cannot help
    assert an.find_phi_c(phi, G, noise) == 0.8415
    # the literal App. D rule (no noise test, no persistence) is fooled by the spike
    assert an.find_phi_c(phi, G, None, persist=0) == 0.841


def test_find_phi_c_persist_rejects_isolated_spike():
    rng = np.random.default_rng(0)
    phi = phi_grid()
    G = step_G(phi, rng)
    noise = np.full(phi.size, 2e-4)
    i = int(np.flatnonzero(phi == 0.8405)[0])
    G[i] = 5e-3  # well above G_th and its noise, but the next point is unjammed
    assert an.find_phi_c(phi, G, noise, persist=1) == 0.8415
    assert an.find_phi_c(phi, G, noise, persist=0) == 0.8405


def test_find_phi_c_edge_cases():
    phi = phi_grid()
    assert math.isnan(an.find_phi_c(phi, np.zeros(phi.size), np.zeros(phi.size)))
    assert math.isnan(an.find_phi_c([], [], []))
    # the jump at the very last point: no following point exists to confirm it
    G = np.zeros(phi.size)
    G[-1] = 0.2
    assert an.find_phi_c(phi, G, None) == phi[-1]
    # NaN G fails, NaN noise counts as unknown
    G = np.where(phi >= 0.8415, 0.2, 0.0)
    G[phi == 0.8415] = np.nan
    noise = np.full(phi.size, np.nan)
    assert an.find_phi_c(phi, G, noise) == 0.8416
    with pytest.raises(JamshearError):
        an.find_phi_c([0.84, 0.85], [0.1], None)


def make_dataset(rng=None, multiindex=False, noise=0.01):
    """A small section-5 dataset: phi scans at gamma0 = 1e-7 plus runs relative to phi_c.

    Two seeds (phi_c = 0.84 and 0.8405, i.e. the first jammed scan point), two mu;
    G = G_lin F(x) (Eq. 17) with G_lin = G0(mu) + sqrt(dphi) (Eq. 24, a = 1/2) and
    ``noise`` (1 %) multiplicative noise; Z = 3 + 2 G0 + sqrt(dphi).
    """
    rng = rng or np.random.default_rng(7)
    phi_c_true = {0: 0.84, 1: 0.8405}
    mus = (1e-1, 1e-2)
    offsets = (1e-4, 2e-4, 5e-4, 1e-3, 3e-3, 5e-3, 1e-2, 3e-2)
    gammas = [float(f"{g:.3g}") for g in 10.0 ** np.arange(-8.0, -0.9, 0.5)]
    runs: dict[tuple, dict] = {}

    def add(mu, seed, phi, gamma0, dphi, offset):
        G0 = 0.2 - 0.5 * mu
        if dphi < 0:
            G = 2e-4 * rng.standard_normal()
            Z = 2.5
        elif dphi == 0:
            G = G0 * (1 + noise * rng.standard_normal())
            Z = 3 + 2 * G0
        else:
            G = (G0 + np.sqrt(dphi)) * eq17_F(gamma0, mu, dphi)
            G *= 1 + noise * rng.standard_normal()
            Z = 3 + 2 * G0 + np.sqrt(dphi)
        key = (mu, seed, phi, gamma0)
        old = runs.get(key)
        runs[key] = {
            "mu": mu,
            "seed": seed,
            "phi": phi,
            "gamma0": gamma0,
            "omega": 1e-3,
            "phi_offset": offset if offset is not None else (old or {}).get("phi_offset", np.nan),
            "G_storage": G,
            "G_storage_noise": 3e-4,
            "Z": Z,
        }

    for mu in mus:
        for seed, pc in phi_c_true.items():
            for k in range(-5, 6):
                phi = round(pc + 1e-4 * k, 10)
                add(mu, seed, phi, 1e-7, round(phi - pc, 10), None)
            for off in offsets:
                phi = round(pc + off, 10)
                for g in gammas:
                    add(mu, seed, phi, g, off, off)
    # a duplicate point at a larger omega must be ignored (smallest omega wins)
    runs[("dup",)] = dict(runs[(1e-2, 0, 0.84, 1e-7)], omega=1e-2, G_storage=0.0)
    df = pd.DataFrame(list(runs.values()))
    coords = {
        c: ("run", df[c].to_numpy()) for c in ("mu", "phi", "gamma0", "omega", "seed", "phi_offset")
    }
    coords["N"] = ("run", np.full(len(df), 1000))
    ds = xr.Dataset(
        {v: ("run", df[v].to_numpy()) for v in ("G_storage", "G_storage_noise", "Z")},
        coords=coords,
    )
    if multiindex:
        ds = ds.set_index(run=["mu", "phi", "gamma0", "omega", "seed"])
    return ds, phi_c_true


@pytest.mark.parametrize("multiindex", [False, True])
def test_select_on_analysis_dataset(multiindex):
    # the analysis selects with jamshear.naming.select (one tolerance, 1e-9 relative):
    # half a 1e-12 relative offset matches, a missing coordinate raises
    ds, _ = make_dataset(multiindex=multiindex)
    sub = select(ds, phi=0.84 + 1e-12 * 0.84 * 0.5, gamma0=1e-7, mu=0.01)
    assert sub.sizes["run"] == 3  # seed 0 at omega 1e-3 and 1e-2, seed 1 (0.84 in scan)
    assert select(ds, mu=[0.1, 0.01]).sizes["run"] == ds.sizes["run"]
    assert select(ds, mu=0.5).sizes["run"] == 0
    with pytest.raises(JamshearError, match="no coordinate"):
        select(ds, temperature=1.0)


@pytest.mark.parametrize("multiindex", [False, True])
def test_phi_c_table(multiindex):
    ds, truth = make_dataset(multiindex=multiindex)
    tab = an.phi_c_table(ds, gamma0=1e-7)
    assert list(tab.columns) == list(an.PHI_C_COLUMNS)
    assert set(tab["seed"]) == {"0", "1", "mean"}
    for mu in (0.1, 0.01):
        for seed, pc in truth.items():
            assert an.phi_c_lookup(tab, mu, seed) == pc  # exact: a scan point
            assert math.isnan(
                tab.loc[(tab["mu"] == mu) & (tab["seed"] == str(seed)), "phi_c_err"].iloc[0]
            )
        # mean of 0.84 and 0.8405, standard error std/sqrt(2) = 0.00025
        assert an.phi_c_lookup(tab, mu) == pytest.approx(0.84025, abs=1e-12)
        row = tab[(tab["mu"] == mu) & (tab["seed"] == "mean")]
        assert row["phi_c_err"].iloc[0] == pytest.approx(2.5e-4, rel=1e-9)
    with pytest.raises(JamshearError, match="no phi_c"):
        an.phi_c_lookup(tab, 0.5, 0)


def test_phi_c_csv_roundtrip_and_errors(tmp_path):
    ds, _ = make_dataset()
    tab = an.phi_c_table(ds)
    path = an.write_phi_c_csv(tab, tmp_path / "sub" / "phi_c.csv")
    back = an.read_phi_c_csv(path)
    pd.testing.assert_frame_equal(back.reset_index(drop=True), tab.reset_index(drop=True))
    assert [p.name for p in (tmp_path / "sub").iterdir()] == ["phi_c.csv"]  # no temp left
    with pytest.raises(JamshearError, match="not found"):
        an.read_phi_c_csv(tmp_path / "missing.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("mu,seed,phi\n0.01,0,0.84\n")
    with pytest.raises(JamshearError, match="lacks columns"):
        an.read_phi_c_csv(bad)
    bad.write_text("mu,seed,phi_c,phi_c_err\n0.01,0,abc,\n")
    with pytest.raises(JamshearError, match="not numeric"):
        an.read_phi_c_csv(bad)
    bad.write_bytes(b"")
    with pytest.raises(JamshearError):
        an.read_phi_c_csv(bad)


# --------------------------------------------------------------------------- G_lin


def test_g_lin_plateau_rule():
    gam = np.logspace(-8, -2, 13)
    G = 0.3 * eq17_F(gam, 1e-2, 1e-2)  # crossover at gamma0 ~ 1.6e-4
    noise = np.full(gam.size, 1e-3)
    # a noise-dominated smallest point (PHYSICS.md: 0.355 at 1e-8) must be dropped
    G[0], noise[0] = 0.355, 0.2
    val, err = an.g_lin(gam, G, noise)
    # the plateau (within 5 % of the 3e-8 point) is 3e-8 ... 1e-5: F >= 0.979 there,
    # so the weighted mean is within 1 % of G_lin = 0.3 (bias of the 5 % band)
    assert val == pytest.approx(0.3, rel=0.01)
    assert 0 < err < 0.01
    # the straight-line extrapolation to gamma0 = 0 removes most of that bias: the
    # deficit 1 - F ~ x^1.13 is nearly linear in gamma0 (0.1 % is 5x smaller than
    # the mean's bias here)
    vl, el = an.g_lin(gam, G, noise, method="linear")
    assert vl == pytest.approx(0.3, rel=1e-3) and abs(vl - 0.3) < abs(val - 0.3)
    assert 0 < el < 0.01
    with pytest.raises(JamshearError, match="method"):
        an.g_lin(gam, G, method="spline")
    # without a noise estimate the spurious point becomes the reference, alone
    v2, e2 = an.g_lin(gam, G)
    assert v2 == 0.355 and math.isnan(e2)
    # max_gamma0 restricts the plateau; nothing below it -> NaN
    v3, _ = an.g_lin(gam, G, noise, max_gamma0=1e-6)
    assert v3 == pytest.approx(0.3, rel=0.002)  # F >= 0.998 up to 1e-6
    assert all(math.isnan(x) for x in an.g_lin(gam, G, noise, max_gamma0=1e-9))
    assert all(math.isnan(x) for x in an.g_lin([], []))


def test_g_lin_table_uses_phi_offset():
    ds, truth = make_dataset()
    tab = an.phi_c_table(ds)
    gl = an.g_lin_table(ds, tab)
    assert set(gl.columns) >= {"mu", "phi", "seed", "dphi", "G_lin", "G_lin_err", "Z"}
    row = gl[(gl["mu"] == 0.1) & (gl["seed"] == 0) & (gl["phi"] == round(0.84 + 0.03, 10))]
    assert row["dphi"].iloc[0] == 0.03
    # G_lin = G0 + sqrt(dphi) = 0.15 + 0.1732 with 1 % noise per point (mean of 5)
    assert row["G_lin"].iloc[0] == pytest.approx(0.15 + math.sqrt(0.03), rel=0.02)


# --------------------------------------------------------------------------- Q


def test_Q_parabola_exact_on_nonuniform_grid():
    rng = np.random.default_rng(3)
    u = np.sort(rng.uniform(np.log(1e-8), np.log(1e-1), 40))
    gam = np.exp(u)
    G = np.exp(-0.5 * u**2 / 10)  # Q = -0.1 everywhere
    x, q = an.Q_curve(gam, G)
    assert x.size == 38 and np.allclose(x, gam[1:-1])
    # the three-point formula is exact for a parabola; only round-off remains
    # (y ~ 17, steps ~ 0.1: cancellation error ~ 1e-15 * 17 / 0.01 ~ 1e-12)
    np.testing.assert_allclose(q, -0.1, rtol=1e-6)
    # smoothing leaves a parabola's Q unchanged on a uniform grid
    gu = np.logspace(-8, -1, 50)
    xs, qs = an.Q_curve(gu, np.exp(-0.05 * np.log(gu) ** 2), smooth=2)
    assert xs.size == 50 - 2 * 2 - 2  # only full windows, then the interior
    np.testing.assert_allclose(qs, -0.1, rtol=1e-6)


def test_Q_tanh_curve_on_fine_grid():
    # ln G = -B tanh(s), s = (u - u0)/w: d2/du2 = 2 B tanh(s) sech^2(s) / w^2
    B, u0, w = 1.5, np.log(1e-4), 1.2
    rng = np.random.default_rng(4)
    h = 0.01 * (1 + 0.3 * rng.uniform(-1, 1, 2000))  # 30 % jitter in the steps
    u = np.log(1e-8) + np.cumsum(h)
    gam = np.exp(u)
    x, q = an.Q_curve(gam, np.exp(-B * np.tanh((u - u0) / w)))
    s = (np.log(x) - u0) / w
    exact = 2 * B * np.tanh(s) / np.cosh(s) ** 2 / w**2
    # error (h2 - h1) y'''/3 ~ 0.006 * 2B/w^3 / 3 ~ 3e-3 of max|Q| ~ 0.8; 1 % of the
    # peak is the brief's criterion (a relative error is meaningless at Q = 0)
    assert np.max(np.abs(q - exact)) < 0.01 * np.max(np.abs(exact))
    qp, gp = an.Q_peak(gam, np.exp(-B * np.tanh((u - u0) / w)))
    # max of 2B t (1 - t^2)/w^2 is at t = 1/sqrt(3): 4 B / (3 sqrt(3) w^2)
    assert qp == pytest.approx(4 * B / (3 * math.sqrt(3) * w**2), rel=0.01)
    assert np.log(gp) == pytest.approx(u0 + w * np.arctanh(1 / math.sqrt(3)), abs=0.05)


def test_Q_peak_range_and_degenerate_input():
    gam = np.logspace(-8, -1, 29)
    u = np.log(gam)
    G = np.exp(0.01 * (u - np.log(1e-6)) ** 2 * np.where(u < np.log(1e-6), 3.0, 1.0))
    q_all, g_all = an.Q_peak(gam, G)
    assert q_all == pytest.approx(0.06, rel=1e-6) and g_all < 1e-6
    q_hi, g_hi = an.Q_peak(gam, G, gamma0_min=1e-4)
    assert q_hi == pytest.approx(0.02, rel=1e-6) and g_hi >= 1e-4
    assert all(math.isnan(v) for v in an.Q_peak(gam, G, gamma0_min=1.0))
    x, q = an.Q_curve([1e-6, 1e-5], [0.1, 0.1])
    assert x.size == 0 and q.size == 0
    # duplicates are merged, non-positive G dropped
    x, q = an.Q_curve([1e-6, 1e-6, 1e-5, 1e-4, 1e-3], [0.1, 0.1, 0.1, -1.0, 0.1])
    assert x.size == 1 and q[0] == pytest.approx(0.0, abs=1e-12)


def test_crossing_mu():
    mu = np.array([1e-5, 1e-4, 1e-3, 2e-3, 7e-3, 1e-2, 1e-1])
    q = -0.3 * (np.log(mu) - np.log(0.004))  # linear in ln mu, zero at 0.004
    perm = [3, 0, 6, 2, 5, 1, 4]
    assert an.crossing_mu(mu[perm], q[perm]) == pytest.approx(0.004, rel=1e-12)
    assert an.crossing_mu([1e-3, 1e-2], [0.0, -1.0]) == 1e-3
    assert math.isnan(an.crossing_mu(mu, -np.abs(q) - 1))
    assert math.isnan(an.crossing_mu([0.0, 1e-3], [1.0, 0.5]))


# --------------------------------------------------------------------------- power laws


def test_fit_power_law():
    rng = np.random.default_rng(5)
    x = np.logspace(-4, np.log10(3e-2), 40)
    y = 1.7 * x**0.5 * (1 + 0.01 * rng.standard_normal(x.size))
    fit = an.fit_power_law(x, y)
    # 1 % noise over 2.5 decades, 40 points: stderr(a) ~ 0.01/(1.65 sqrt 40) ~ 1e-3,
    # so 1 % of a = 0.005 is ~5 standard errors
    assert fit["value"] == pytest.approx(0.5, rel=0.01)
    assert fit["prefactor"] == pytest.approx(1.7, rel=0.05)
    assert 0 < fit["stderr"] < 0.005 and fit["prefactor_stderr"] > 0
    assert abs(fit["value"] - 0.5) < 5 * fit["stderr"]
    fit_w = an.fit_power_law(x, y, sigma=0.01 * y)
    assert fit_w["value"] == pytest.approx(fit["value"], rel=1e-9)  # uniform relative sigma
    two = an.fit_power_law([1.0, 4.0], [1.0, 2.0])
    assert two["value"] == pytest.approx(0.5) and math.isnan(two["stderr"])
    with pytest.raises(JamshearError):
        an.fit_power_law([1.0], [1.0])


def test_fit_glin_law_and_g0():
    dphi = np.array([1e-4, 2e-4, 5e-4, 1e-3, 3e-3, 1e-2, 3e-2])
    exact = 0.25 + 1.2 * dphi**0.5
    fit = an.fit_glin_law(dphi, exact)
    # exact data: recovered to solver precision
    assert fit["G0"]["value"] == pytest.approx(0.25, abs=1e-8)
    assert fit["A"]["value"] == pytest.approx(1.2, rel=1e-6)
    assert fit["a"]["value"] == pytest.approx(0.5, rel=1e-6)
    rng = np.random.default_rng(6)
    noisy = exact * (1 + 0.002 * rng.standard_normal(dphi.size))
    fn = an.fit_glin_law(dphi, noisy)
    for k, truth in (("G0", 0.25), ("a", 0.5)):
        # 0.2 % noise: within 4 standard errors (and the errors are finite, positive)
        assert 0 < fn[k]["stderr"] < 0.1
        assert abs(fn[k]["value"] - truth) < 4 * fn[k]["stderr"]
    phi_c = 0.8415
    phi = phi_c + dphi
    g0, e0 = an.g0_from_glin(np.r_[phi_c - 1e-3, phi], np.r_[0.0, noisy], phi_c)
    # same fit up to the round-off of phi - phi_c (~1e-16 on dphi ~ 1e-4)
    assert g0 == pytest.approx(fn["G0"]["value"], rel=1e-9)
    assert e0 == pytest.approx(fn["G0"]["stderr"], rel=1e-6)
    # fewer than 4 points above phi_c: the closest point is the fallback
    g1, e1 = an.g0_from_glin(phi[:3], exact[:3], phi_c)
    assert g1 == exact[0] and math.isnan(e1)
    assert all(math.isnan(v) for v in an.g0_from_glin([0.83], [0.0], phi_c))
    with pytest.raises(JamshearError):
        an.fit_glin_law(dphi[:2], exact[:2])


# --------------------------------------------------------------------------- driver


def _assert_strict_json(path):
    text = path.read_text()
    assert "NaN" not in text and "Infinity" not in text
    return json.loads(text)


def test_run_analysis_synthetic(tmp_path):
    ds, truth = make_dataset()
    cfg = {"analysis": {"Q_phis": [0.845, 0.87], "extra_key": 1}}
    res = an.run_analysis(ds, cfg, tmp_path)
    assert res["phi_c_csv"] == tmp_path / "phi_c.csv"
    tab = an.read_phi_c_csv(tmp_path / "phi_c.csv")
    assert an.phi_c_lookup(tab, 0.01, 1) == truth[1]
    exps = _assert_strict_json(tmp_path / "exponents.json")
    assert exps == res["exponents"]
    for key in (
        "scaling",
        "a",
        "G0",
        "Z0",
        "Q_peak",
        "crossing_mu",
        "paper",
        "reasons",
        "settings",
        "jamshear_version",
        "git_commit",
        "created_utc",
    ):
        assert key in exps
    assert exps["settings"]["ignored_keys"] == ["extra_key"]
    assert exps["settings"]["G_th"] == 1e-3 and exps["settings"]["persist"] == 1
    sc = exps["scaling"]
    assert sc["reason"] is None and sc["n_points"] > 100
    # G_lin is itself estimated (plateau mean up to 1e-6, biased ~1 % where the
    # crossover is close), so only 10 % agreement is asked for here; the exact
    # recovery is tested on known G_lin above
    assert sc["b1"]["value"] == pytest.approx(B1, rel=0.1)
    assert sc["b2"]["value"] == pytest.approx(B2, rel=0.1)
    assert sc["c"]["value"] == pytest.approx(A1, rel=0.1)
    assert sc["paper"]["b2"] == {"value": 0.9, "stderr": 0.02}
    assert set(exps["G0"]) == {"0.1", "0.01"}
    # G0 = 0.2 - 0.5 mu; from the Eq. 24 fit over 16 G_lin points with 1 % noise
    assert exps["G0"]["0.01"]["value"] == pytest.approx(0.195, abs=0.02)
    assert exps["a"]["overall"]["value"] == pytest.approx(0.5, rel=0.2)
    assert exps["Z0"]["0.1"]["value"] == pytest.approx(3 + 2 * 0.15 + 0.01, abs=0.01)
    assert exps["G0_vs_Z0"]["slope"]["value"] > 0
    # phi = 0.845 and 0.87 exist for seed 0 only; F of Eq. E1 has Q < 0 everywhere,
    # so Q_peak < 0 for every mu and there is no crossing (null with a reason)
    for phi in ("0.845", "0.87"):
        assert set(exps["Q_peak"][phi]) == {"0.1", "0.01"}
        assert all(v["value"] < 0 for v in exps["Q_peak"][phi].values())
        assert exps["crossing_mu"][phi]["value"] is None
        assert "sign" in exps["crossing_mu"][phi]["reason"]
    assert exps["crossing_mu"]["0.845"]["paper"] == 0.004
    assert exps["crossing_mu"]["0.87"]["paper"] == 0.009
    assert exps["paper"]["a"] == {"value": 0.52, "stderr": 0.1}


def test_run_analysis_exact_data_linear_glin(tmp_path):
    # noise-free data + the extrapolating G_lin estimator: the end-to-end chain
    # (phi_c -> dphi -> G_lin -> Eq. 17 fit, Eq. 24 fit) returns the generating values;
    # what remains is the ~0.1 % residual bias of G_lin (curvature of 1 - F)
    ds, _ = make_dataset(noise=0.0)
    exps = an.run_analysis(ds, {"analysis": {"glin_method": "linear"}}, tmp_path)["exponents"]
    sc = exps["scaling"]
    assert sc["b1"]["value"] == pytest.approx(B1, rel=0.005)
    assert sc["b2"]["value"] == pytest.approx(B2, rel=0.005)
    assert sc["c"]["value"] == pytest.approx(A1, rel=0.005)
    assert sc["A0"]["value"] == pytest.approx(A0, abs=0.02)
    for mu, g0 in (("0.1", 0.15), ("0.01", 0.195)):
        assert exps["G0"][mu]["method"] == "fit"
        assert exps["G0"][mu]["value"] == pytest.approx(g0, rel=0.005)
        assert exps["a"]["per_mu"][mu]["value"] == pytest.approx(0.5, rel=0.01)


def test_run_analysis_given_phi_c_is_not_rewritten(tmp_path):
    ds, _ = make_dataset()
    pc_path = an.write_phi_c_csv(an.phi_c_table(ds), tmp_path / "given.csv")
    out = tmp_path / "out"
    res = an.run_analysis(ds, {}, out, phi_c=pc_path)
    assert res["phi_c_csv"] is None and not (out / "phi_c.csv").exists()
    assert res["exponents"]["phi_c_source"] == "given"
    assert res["exponents"]["scaling"]["b1"]["value"] == pytest.approx(B1, rel=0.1)


@pytest.mark.parametrize("kind", ["no_runs", "bare"])
def test_run_analysis_empty_dataset(tmp_path, kind):
    if kind == "no_runs":
        e = np.empty(0)
        ds = xr.Dataset(
            {"G_storage": ("run", e), "G_storage_noise": ("run", e)},
            coords={c: ("run", e) for c in ("mu", "phi", "gamma0", "omega", "phi_offset")}
            | {"seed": ("run", np.empty(0, dtype=int))},
        )
    else:
        ds = xr.Dataset()
    res = an.run_analysis(ds, {"analysis": None}, tmp_path)
    tab = an.read_phi_c_csv(tmp_path / "phi_c.csv")
    assert tab.empty and list(tab.columns) == list(an.PHI_C_COLUMNS)
    exps = _assert_strict_json(tmp_path / "exponents.json")
    assert exps == res["exponents"]
    sc = exps["scaling"]
    assert all(sc[k] is None for k in ("b1", "b2", "c", "A0", "A1"))
    assert isinstance(sc["reason"], str) and sc["paper"]["c"]["value"] == 1.13
    assert exps["a"]["overall"] is None and isinstance(exps["a"]["reason"], str)
    assert exps["G0"] is None and exps["Z0"] is None
    assert exps["Q_peak"] == {"0.845": None, "0.87": None}
    assert exps["crossing_mu"]["0.87"]["value"] is None
    assert isinstance(exps["crossing_mu"]["0.87"]["reason"], str)
    for k in ("dataset", "phi_c", "scaling", "a", "G0", "Z0", "Q_peak"):
        assert isinstance(exps["reasons"][k], str)
