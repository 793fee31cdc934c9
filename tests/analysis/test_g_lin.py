"""Tests of G_lin (Eq. 19) and its limits at phi_c (Eqs. 21-24): analysis.g_lin, .g0.

The synthetic sets (``analysis_synthetic``) come from the paper's own forms with a
fixed random seed; tolerances are justified next to each assertion.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from analysis_synthetic import eq17_F, make_dataset

from jamshear import analysis as an
from jamshear.errors import JamshearError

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


def test_g_lin_signed_keeps_a_measured_negative_modulus():
    # the default run's frictionless seed 5 at phi = 0.87: G = -0.0517 +- 6e-4 from
    # gamma0 = 1e-7 to 1e-5 (a packing unstable to shear at fixed box), then the
    # nonlinear branch; a point within its noise of 0 never counts
    gam = np.array([1e-7, 1e-6, 1e-5, 1e-4, 1e-3])
    G = np.array([-0.0517, -0.0513, -0.0514, -0.0287, 0.0491])
    noise = np.array([6e-4, 6e-5, 1e-5, 2e-4, 2e-4])
    kw = {"max_gamma0": 1e-6}  # the default glin_max_gamma0
    assert all(math.isnan(x) for x in an.g_lin(gam, G, noise, **kw))  # default: G > 0 only
    val, err = an.g_lin(gam, G, noise, signed=True, **kw)
    # plateau = 1e-7, 1e-6 (within 5 %); the 1/noise^2 mean sits at the 1e-6 point
    assert val == pytest.approx(-0.0513, abs=1e-4) and 0 < err < 1e-3
    # points within 3x their noise of 0 never count, whatever their sign
    tiny = np.where(gam <= 1e-6, -1e-5, G)
    assert all(math.isnan(x) for x in an.g_lin(gam, tiny, noise, signed=True, **kw))


def test_g_lin_table_uses_phi_offset():
    ds, truth = make_dataset()
    tab = an.phi_c_table(ds)
    gl = an.g_lin_table(ds, tab)
    assert set(gl.columns) >= {"mu", "phi", "seed", "dphi", "G_lin", "G_lin_err", "Z"}
    row = gl[(gl["mu"] == 0.1) & (gl["seed"] == 0) & (gl["phi"] == round(0.84 + 0.03, 10))]
    assert row["dphi"].iloc[0] == 0.03
    # G_lin = G0 + sqrt(dphi) = 0.15 + 0.1732 with 1 % noise per point (mean of 5)
    assert row["G_lin"].iloc[0] == pytest.approx(0.15 + math.sqrt(0.03), rel=0.02)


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
