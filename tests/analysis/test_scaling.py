"""Tests of the scaling law (Eq. 17, F of Eq. E1, App. E): jamshear.analysis.scaling.

The synthetic sets (``analysis_synthetic``) come from the paper's own forms with a
fixed random seed; tolerances are justified next to each assertion.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from analysis_synthetic import A0, A1, B1, B2, scaling_grid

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


def test_fit_scaling_too_few_points():
    with pytest.raises(JamshearError, match="usable points"):
        an.fit_scaling([1e-6] * 3, [1e-2] * 3, [1e-3] * 3, [0.1] * 3, [0.2] * 3)
