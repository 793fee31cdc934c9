"""The scaling law of the storage modulus (Eq. 17) with F of Eq. E1 (App. E).

G / G_lin = F(gamma0 / (mu^b1 dphi^b2)) with F(x) = 1 / (1 + exp(A0 + A1 ln x)):

* :func:`scaling_function` -- F of Eq. E1;
* :func:`fit_scaling` -- b1, b2, A0, A1 (and c = A1) by Levenberg-Marquardt;
* :func:`scaling_block` -- the ``scaling`` block of ``exponents.json``: the fit over
  the usable runs of a dataset, with the paper's values beside it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd
from scipy.optimize import least_squares
from scipy.special import expit

from jamshear.analysis.common import lsq_cov, value_error
from jamshear.analysis.frame import reliable
from jamshear.errors import JamshearError
from jamshear.naming import REL_TOL, close
from jamshear.paper import RESULTS

__all__ = ["SCALING_PARAMETERS", "fit_scaling", "scaling_block", "scaling_function"]

#: the fitted numbers of the scaling block, in the order of exponents.json
SCALING_PARAMETERS = ("b1", "b2", "c", "A0", "A1")


def scaling_function(x: np.ndarray | float, A0: float, A1: float) -> np.ndarray:
    """F(x) = 1 / (1 + exp(A0 + A1 ln x)) (Eq. E1 with N_n = 1).

    F -> 1 for x -> 0 and F ~ e^{-A0} x^{-A1} for x -> inf, so c = A1 (Eq. 18).
    Evaluated as expit(-(A0 + A1 ln x)) to stay finite for extreme x.
    """
    x = np.asarray(x, dtype=float)
    with np.errstate(divide="ignore"):
        return expit(-(A0 + A1 * np.log(x)))


def fit_scaling(
    gamma0: Sequence[float] | np.ndarray,
    mu: Sequence[float] | np.ndarray,
    dphi: Sequence[float] | np.ndarray,
    G: Sequence[float] | np.ndarray,
    G_lin: Sequence[float] | np.ndarray,
    p0: Sequence[float] = (1.0, 0.9, -1.0, 1.1),
    sigma: Sequence[float] | np.ndarray | None = None,
) -> dict[str, Any]:
    """Fit the scaling law Eq. 17 with F of Eq. E1: returns b1, b2, A0, A1 (and c = A1).

    Model: ln(G/G_lin) = -ln(1 + exp(A0 + A1 ln x)), x = gamma0 / (mu^b1 dphi^b2).
    The residuals are taken in log space because G/G_lin spans decades in the
    nonlinear regime and the measurement errors are relative; ``sigma`` is the
    per-point uncertainty of ln(G/G_lin), i.e. the relative error of G/G_lin
    (default: equal weights). Levenberg-Marquardt (``least_squares(method="lm")``,
    App. E) with the analytic Jacobian, from ``p0 = (b1, b2, A0, A1)``; standard
    errors from (J^T J)^-1 scaled by the reduced chi^2. Only points with mu > 0,
    dphi > 0, gamma0 > 0 and finite positive G/G_lin are used.

    Returns ``{"b1"|"b2"|"A0"|"A1"|"c": {"value", "stderr"}, "n_points", "chi2_red",
    "success", "message"}``; ``c`` repeats A1 (App. E: c ~ A1). Raises
    :class:`JamshearError` with fewer than 5 usable points.
    """
    arrs = [np.asarray(a, dtype=float).ravel() for a in (gamma0, mu, dphi, G, G_lin)]
    n0 = arrs[0].size
    if any(a.size != n0 for a in arrs):
        raise JamshearError("fit_scaling: gamma0, mu, dphi, G, G_lin must have equal lengths")
    g0, mu_, dp, G_, Gl = arrs
    s = np.ones(n0) if sigma is None else np.asarray(sigma, dtype=float).ravel()
    if s.size != n0:
        raise JamshearError("fit_scaling: sigma must have the length of G")
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = G_ / Gl
        ok = (
            (mu_ > 0)
            & (dp > 0)
            & (g0 > 0)
            & np.isfinite(ratio)
            & (ratio > 0)
            & np.isfinite(s)
            & (s > 0)
        )
    n = int(ok.sum())
    if n < 5:
        raise JamshearError(
            f"fit_scaling: {n} usable points (mu > 0, phi > phi_c, finite G/G_lin); need >= 5"
        )
    lg, lm, ld = np.log(g0[ok]), np.log(mu_[ok]), np.log(dp[ok])
    y, sw = np.log(ratio[ok]), s[ok]

    def z_of(p: np.ndarray) -> np.ndarray:
        b1, b2, A0, A1 = p
        return A0 + A1 * (lg - b1 * lm - b2 * ld)

    def resid(p: np.ndarray) -> np.ndarray:
        return (y + np.logaddexp(0.0, z_of(p))) / sw

    def jac(p: np.ndarray) -> np.ndarray:
        b1, b2, A0, A1 = p
        e = expit(z_of(p)) / sw
        lx = lg - b1 * lm - b2 * ld
        return np.column_stack([-A1 * lm * e, -A1 * ld * e, e, lx * e])

    res = least_squares(
        resid,
        np.asarray(p0, dtype=float),
        jac=jac,
        method="lm",
        xtol=1e-12,
        ftol=1e-12,
        gtol=1e-12,
        max_nfev=20000,
    )
    cov, chi2_red = lsq_cov(res.jac, res.fun)
    err = np.sqrt(np.abs(np.diag(cov)))
    names = ("b1", "b2", "A0", "A1")
    out: dict[str, Any] = {k: value_error(res.x[i], err[i]) for i, k in enumerate(names)}
    out["c"] = dict(out["A1"])
    out.update(n_points=n, chi2_red=chi2_red, success=bool(res.success), message=str(res.message))
    return out


def scaling_block(glin: pd.DataFrame, runs: pd.DataFrame, st: dict[str, Any]) -> dict[str, Any]:
    """exponents.json["scaling"]: fit of Eq. 17 over all usable runs (mu > 0, phi > phi_c).

    ``runs``: a reduced runs frame with ``dphi`` (:mod:`jamshear.analysis.frame`);
    ``glin``: its ``g_lin_table``; ``st``: an ``analysis_settings`` dict (noise_factor,
    scaling_mu, scaling_dphi_max, scaling_p0). A fit that cannot be made leaves the
    numbers None and says why in ``reason``.
    """
    names = SCALING_PARAMETERS
    block: dict[str, Any] = {k: None for k in names}
    block.update(n_points=0, chi2_red=None, paper={k: RESULTS[k] for k in names}, reason=None)
    if runs.empty or glin.empty:
        block["reason"] = "no runs with a G_lin (need gamma0 <= glin_max_gamma0 and mu, phi)"
        return block
    d = runs.merge(glin[["mu", "phi", "seed", "G_lin"]], on=["mu", "phi", "seed"], how="inner")
    ok = reliable(d["G_storage"].to_numpy(), d["G_storage_noise"].to_numpy(), st["noise_factor"])
    d = d[ok & (d["mu"] > 0) & (d["dphi"] > 0)]
    if st["scaling_mu"] is not None:
        keep = np.zeros(len(d), dtype=bool)
        for m in np.atleast_1d(st["scaling_mu"]):
            keep |= close(d["mu"].to_numpy(), float(m))
        d = d[keep]
    if st["scaling_dphi_max"] is not None:
        d = d[d["dphi"] <= float(st["scaling_dphi_max"]) * (1 + REL_TOL)]
    try:
        fit = fit_scaling(
            d["gamma0"], d["mu"], d["dphi"], d["G_storage"], d["G_lin"], p0=tuple(st["scaling_p0"])
        )
    except JamshearError as exc:
        block["reason"] = str(exc)
        return block
    for k in names:
        block[k] = fit[k]
    block.update(n_points=fit["n_points"], chi2_red=fit["chi2_red"])
    if not fit["success"]:
        block["reason"] = f"Levenberg-Marquardt did not converge: {fit['message']}"
    return block
