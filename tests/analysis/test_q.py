"""Tests of Q (Eq. B1), Q_peak and crossing_mu (Fig. 14): jamshear.analysis.q.

The synthetic sets (``analysis_synthetic``) come from the paper's own forms with a
fixed random seed; tolerances are justified next to each assertion.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from jamshear import analysis as an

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


# --------------------------------------------------------------------------- issue 10


def test_Q_curve_err_propagates_noise():
    from jamshear.analysis.q import Q_curve_err

    gam = np.logspace(-8, -1, 29)  # 4 points a decade, h = ln(10)/4
    u = np.log(gam)
    G = np.exp(-0.5 * np.tanh((u - np.log(1e-4)) / 1.5))
    x, q, qe = Q_curve_err(gam, G, 0.01 * G)
    x0, q0 = an.Q_curve(gam, G)
    np.testing.assert_allclose(q, q0, rtol=1e-9, atol=1e-12)
    # uniform grid: Q = (y- - 2 y + y+)/h^2, sigma_y = 0.01: sigma_Q = sqrt(6) 0.01 / h^2
    h = np.log(10) / 4
    np.testing.assert_allclose(qe, np.sqrt(6) * 0.01 / h**2, rtol=1e-9)
    # smoothing over 3 points: sigma of each smoothed y is 0.01/sqrt(3), with overlap
    xs, qs, qse = Q_curve_err(gam, G, 0.01 * G, smooth=1)
    np.testing.assert_allclose(qs, an.Q_curve(gam, G, smooth=1)[1], rtol=1e-9, atol=1e-12)
    assert np.all(qse < qe[0])
    # and the error is right: 400 noisy copies scatter by sigma_Q
    rng = np.random.default_rng(9)
    qs_ = [
        an.Q_curve(gam, G * np.exp(0.01 * rng.standard_normal(gam.size)))[1][10] for _ in range(400)
    ]
    assert np.std(qs_) == pytest.approx(qe[10], rel=0.15)  # 400 samples: 3.5 % s.e.


def test_q_blocks_window_follows_gamma_c_and_crossing_interval():
    import pandas as pd

    from jamshear.analysis import analysis_settings
    from jamshear.analysis.q import q_blocks

    # a known Q curve: ln G = ln F(gamma0 / mu) + k(mu) bump(ln gamma0 / mu): F of Eq. E1
    # and a Gaussian bump of height s(mu) (Q > 0 near the bump's flanks) 20 gamma_c up;
    # s(mu) = 0.3 ln(0.004 / mu) (0 above 0.004): Q_peak > 0 for mu < 0.004, and < 0
    # above (E1 alone has Q < 0 everywhere, -0.1 at the bump), so the sign changes
    # between mu = 1e-4 and 1e-2
    gam = np.array([m * 10.0**e for e in range(-8, 0) for m in (1, 2, 5)])
    rows = []
    rng = np.random.default_rng(3)
    mus = (1e-4, 1e-3, 1e-2, 1e-1)
    for seed in (1, 2, 3):
        for mu in mus:
            x = gam / (mu * 1e-2)
            z = np.log(x / 20.0)
            s = max(0.0, 0.3 * np.log(0.004 / mu))
            lnG = -np.log1p(np.exp(-1.13 + 1.13 * np.log(x))) + s * np.exp(-0.5 * z**2)
            G = 0.2 * np.exp(lnG + 1e-4 * rng.standard_normal(gam.size))
            rows += [
                dict(mu=mu, phi=0.845, gamma0=g, seed=seed, G_storage=v, G_storage_noise=1e-4 * v)
                for g, v in zip(gam, G, strict=True)
            ]
    runs = pd.DataFrame(rows)
    st = analysis_settings({"analysis": {"Q_phis": [0.845], "Q_window": 30.0}})
    qp, cross, notes = q_blocks(runs, st)
    assert not notes
    gcs = [qp["0.845"][f"{mu:g}"]["gamma_c"] for mu in mus]
    # the window follows gamma_c ~ mu (x = gamma0 / (mu 1e-2)): a decade per decade of mu
    # (the bump and G_lin from gamma0 <= 1e-6 move the smallest mu's crossing by ~2x)
    assert np.all((np.diff(np.log10(gcs)) > 0.6) & (np.diff(np.log10(gcs)) < 1.4))
    assert gcs[-1] == pytest.approx(1e-3 * np.e, rel=0.2)
    for mu in mus:
        b = qp["0.845"][f"{mu:g}"]
        lo, hi = b["window"]
        assert lo == pytest.approx(b["gamma_c"] / 30) and hi == pytest.approx(b["gamma_c"] * 30)
        assert lo <= b["gamma0"] <= hi
        assert b["interval"]["n_samples"] == 3 and b["stderr"] > 0
    qs = [qp["0.845"][f"{mu:g}"]["value"] for mu in mus]
    assert qs[0] > 0 > qs[-1]
    c = cross["0.845"]
    assert 1e-4 < c["value"] < 1e-2
    assert c["interval"]["low"] <= c["value"] <= c["interval"]["high"]
    assert c["interval"]["method"] == "crossings-of-Q_peak-interval-ends"


def _tanh_G(gam: np.ndarray) -> np.ndarray:
    """ln G = -B tanh((u - u0)/w): a known Q (peak 4 B / (3 sqrt(3) w^2) = 0.80)."""
    B, u0, w = 1.5, np.log(1e-4), 1.2
    return np.exp(-B * np.tanh((np.log(gam) - u0) / w))


def test_thin_log_grid_drops_the_larger_of_a_close_pair():
    from jamshear.analysis.q import thin_log_grid

    x = np.array([1e-5, 1.8e-5, 3.0e-5, 3.2e-5, 5.6e-5, 1e-4])
    np.testing.assert_array_equal(thin_log_grid(x, 0.25), [True, True, True, False, True, True])
    assert thin_log_grid(x, 0.0).all()
    # a chain of close points keeps one every min_log_step, not none
    c = np.exp(np.arange(10) * 0.1)
    assert np.flatnonzero(thin_log_grid(c, 0.25)).tolist() == [0, 3, 6, 9]

    # a 4-a-decade grid plus a display grid's point 5 % below one of its points, near
    # the peak of Q, with a 1 % dip of G (the run-to-run level near phi_c): over the
    # close pair (h = 0.053) the dip enters Q as ~ 2 * 0.01 / (h H) ~ 0.7, doubling the
    # peak (0.67 on this grid); thinned (3.16e-4 dropped), the dip's effect is
    # ~ 2 * 0.01 / H^2 = 0.06 (H = ln(10)/4): within 0.1 of the clean grid's peak
    grid = np.logspace(-7, -2, 21)
    gam = np.sort(np.r_[grid, 3.0e-4])
    G = _tanh_G(gam) * np.where(np.isclose(gam, 3.0e-4), 0.99, 1.0)
    clean, _ = an.Q_peak(grid, _tanh_G(grid))
    q_raw, _ = an.Q_peak(gam, G)
    q_thin, _ = an.Q_peak(gam, G, min_log_step=0.25)
    assert q_raw > 2 * clean
    assert q_thin == pytest.approx(clean, abs=0.1)


def test_q_blocks_seed_mean_only_on_the_common_grid():
    import pandas as pd

    from jamshear.analysis import analysis_settings
    from jamshear.analysis.q import common_gamma0, q_blocks

    # two samples whose G differ by 2x (as near phi_c) but with the same shape: the
    # mean curve has the Q of either. Sample 1 also has a display grid (3e-5, 3e-4):
    # a mean over seeds there would step by ln(1.5) between neighbours
    grid = np.logspace(-7, -2, 21)
    rows = []
    for seed, amp, extra in ((1, 0.2, [3e-5, 3e-4]), (2, 0.4, [])):
        gam = np.r_[grid, extra]
        rows += [
            dict(
                mu=1e-3,
                phi=0.845,
                gamma0=g,
                seed=seed,
                G_storage=amp * v,
                G_storage_noise=1e-5 * amp * v,
            )
            for g, v in zip(gam, _tanh_G(gam), strict=True)
        ]
    runs = pd.DataFrame(rows)
    keep = common_gamma0(runs["gamma0"].to_numpy(), runs["seed"].to_numpy())
    assert keep.sum() == 2 * grid.size
    st = analysis_settings({"analysis": {"Q_phis": [0.845], "Q_window": None}})
    st["Q_gamma0_min"] = 1e-7
    qp, _cross, _notes = q_blocks(runs, st)
    b = qp["0.845"]["0.001"]
    ref, _ = an.Q_peak(grid, _tanh_G(grid))
    assert b["value"] == pytest.approx(ref, rel=1e-9)
    # each seed's own curve agrees to the grid's discretisation error: seed 1 keeps its
    # display points 3e-5, 3e-4 and drops the grid's 3.16e-5, 3.16e-4 (a slightly
    # uneven grid: 0.665 against 0.672)
    assert b["interval"]["low"] == pytest.approx(ref, abs=0.02)
    assert b["interval"]["high"] == pytest.approx(ref, abs=0.02)
