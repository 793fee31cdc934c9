"""The scaling law of the storage modulus (Eq. 17) with F of Eq. E1 (App. E).

G / G_lin = F(gamma0 / (mu^b1 dphi^b2)) with F(x) = 1 / (1 + exp(A0 + A1 ln x)):

* :func:`scaling_function` -- F of Eq. E1;
* :func:`fit_scaling` -- b1, b2, A0, A1 (and c = A1) by Levenberg-Marquardt;
* :func:`scaling_points` -- the points the law describes (no yielding, no frictionless
  floor, no point that defines G_lin);
* :func:`scaling_block` -- the ``scaling`` block of ``exponents.json``: the fit over
  those points, intervals over seeds, the refits at phi_c -+ its error, and the
  paper's values beside it. The model-free estimate is :mod:`.scaling_free`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd
from scipy.optimize import least_squares
from scipy.special import expit

from jamshear.analysis.common import lsq_cov, value_error
from jamshear.analysis.frame import reliable, shift_phi_c
from jamshear.analysis.uncertainty import interval_block, resample_intervals, take_seeds, widen
from jamshear.errors import JamshearError
from jamshear.naming import REL_TOL, close
from jamshear.paper import RESULTS

__all__ = [
    "SCALING_PARAMETERS",
    "e1_values",
    "fit_scaling",
    "scaling_block",
    "scaling_function",
    "scaling_points",
]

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


def _lm(fun: Any, x0: np.ndarray, jac: Any) -> Any:
    """Levenberg-Marquardt (App. E) as every E1 fit runs it: scipy's ``lm`` with tight
    tolerances and the analytic Jacobian."""
    return least_squares(
        fun, x0, jac=jac, method="lm", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=20000
    )


def fit_scaling(
    gamma0: Sequence[float] | np.ndarray,
    mu: Sequence[float] | np.ndarray,
    dphi: Sequence[float] | np.ndarray,
    G: Sequence[float] | np.ndarray,
    G_lin: Sequence[float] | np.ndarray,
    p0: Sequence[float] = (1.0, 0.9, -1.0, 1.1),
    sigma: Sequence[float] | np.ndarray | None = None,
    residuals: str = "log",
    fixed: dict[str, float] | None = None,
) -> dict[str, Any]:
    """Fit the scaling law Eq. 17 with F of Eq. E1: returns b1, b2, A0, A1 (and c = A1).

    Model: ln(G/G_lin) = -ln(1 + exp(A0 + A1 ln x)), x = gamma0 / (mu^b1 dphi^b2).
    The residuals are taken in log space (``residuals="log"``, the default) because
    G/G_lin spans decades in the nonlinear regime and the measurement errors are
    relative; ``sigma`` is then the per-point uncertainty of ln(G/G_lin), i.e. the
    relative error of G/G_lin (default: equal weights). ``residuals="linear"`` fits
    G/G_lin - F(x) instead (``sigma``: the absolute error of G/G_lin), which weights the
    points near F = 1 and the crossover more and the far tail less (the paper does not
    say which it used; issue 17). Levenberg-Marquardt (``least_squares(method="lm")``,
    App. E) with the analytic Jacobian, from ``p0 = (b1, b2, A0, A1)``; standard
    errors from (J^T J)^-1 scaled by the reduced chi^2. Only points with mu > 0,
    dphi > 0, gamma0 > 0 and finite positive G/G_lin are used.

    ``fixed``: parameters held at a value (e.g. ``{"b2": 1.5}``, a prediction) while the
    others are fitted -- how much worse the collapse is there than at the best fit
    (``chi2_red`` over n - 4 degrees of freedom either way, so the two compare); a held
    parameter has stderr 0.

    Returns ``{"b1"|"b2"|"A0"|"A1"|"c": {"value", "stderr"}, "n_points", "chi2_red",
    "success", "message"}``; ``c`` repeats A1 (App. E: c ~ A1). Raises
    :class:`JamshearError` with fewer than 5 usable points.
    """
    if residuals not in ("log", "linear"):
        raise JamshearError(f"fit_scaling: residuals {residuals!r} is not log or linear")
    names = ("b1", "b2", "A0", "A1")
    held = dict(fixed or {})
    if set(held) - set(names):
        raise JamshearError(f"fit_scaling: fixed {sorted(held)} not among {names}")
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
    r_lin = ratio[ok]
    linear = residuals == "linear"

    def z_of(p: np.ndarray) -> np.ndarray:
        b1, b2, A0, A1 = p
        return A0 + A1 * (lg - b1 * lm - b2 * ld)

    def resid(p: np.ndarray) -> np.ndarray:
        if linear:
            return (r_lin - expit(-z_of(p))) / sw
        return (y + np.logaddexp(0.0, z_of(p))) / sw

    def jac(p: np.ndarray) -> np.ndarray:
        b1, b2, A0, A1 = p
        z = z_of(p)
        # d resid / dz: log: expit(z) = 1 - F; linear: F (1 - F)
        e = (expit(-z) * expit(z) if linear else expit(z)) / sw
        lx = lg - b1 * lm - b2 * ld
        return np.column_stack([-A1 * lm * e, -A1 * ld * e, e, lx * e])

    if held:
        free = [i for i, k in enumerate(names) if k not in held]
        base = np.asarray(p0, dtype=float).copy()
        for k, v in held.items():
            base[names.index(k)] = float(v)

        def full(q: np.ndarray) -> np.ndarray:
            p = base.copy()
            p[free] = q
            return p

        res = _lm(lambda q: resid(full(q)), base[free], lambda q: jac(full(q))[:, free])
        cov_f, _ = lsq_cov(res.jac, res.fun)
        x = full(res.x)
        err = np.zeros(4)
        err[free] = np.sqrt(np.abs(np.diag(cov_f)))
        chi2_red = float(np.sum(res.fun**2) / max(n - 4, 1))
    else:
        res = _lm(resid, np.asarray(p0, dtype=float), jac)
        cov, chi2_red = lsq_cov(res.jac, res.fun)
        err = np.sqrt(np.abs(np.diag(cov)))
        x = res.x
    out: dict[str, Any] = {k: value_error(x[i], err[i]) for i, k in enumerate(names)}
    out["c"] = dict(out["A1"])
    out.update(n_points=n, chi2_red=chi2_red, success=bool(res.success), message=str(res.message))
    return out


def scaling_points(
    glin: pd.DataFrame, runs: pd.DataFrame, st: dict[str, Any], exclude_glin_points: bool = True
) -> pd.DataFrame:
    """The points Eq. 17 describes: runs merged with their G_lin, restricted (issue 10, 3).

    Kept: reliable points (:func:`~jamshear.analysis.frame.reliable`: G above
    ``noise_factor`` x noise) with mu > 0 (the frictionless floor G(mu = 0)/G_lin is not
    part of the law), dphi > 0 and gamma0 below the yielding bound
    ``scaling_gamma0_max`` (default 1e-2); with ``exclude_glin_points`` also gamma0 >
    ``glin_max_gamma0``: G_lin is made from those points (their G/G_lin = 1 by
    construction, and they would pull the fit to F = 1 at no information); then the
    ``scaling_mu``, ``scaling_dphi_max`` / ``scaling_dphi_min`` and ``scaling_x_max``
    (x = gamma0 / (mu dphi), nominal b1 = b2 = 1) choices (absent = no bound). The
    model-free estimate keeps the G_lin points (``exclude_glin_points=False``): they
    bracket a crossing near them.
    """
    if runs.empty or glin.empty:
        return runs.iloc[0:0].assign(G_lin=pd.Series(dtype=float))
    d = runs.merge(glin[["mu", "phi", "seed", "G_lin"]], on=["mu", "phi", "seed"], how="inner")
    ok = reliable(d["G_storage"].to_numpy(), d["G_storage_noise"].to_numpy(), st["noise_factor"])
    d = d[ok & (d["mu"] > 0) & (d["dphi"] > 0)]
    if st.get("scaling_gamma0_max") is not None:
        d = d[d["gamma0"] < float(st["scaling_gamma0_max"]) * (1 - REL_TOL)]
    if exclude_glin_points and st.get("glin_max_gamma0") is not None:
        d = d[d["gamma0"] > float(st["glin_max_gamma0"]) * (1 + REL_TOL)]
    if st["scaling_mu"] is not None:
        keep = np.zeros(len(d), dtype=bool)
        for m in np.atleast_1d(st["scaling_mu"]):
            keep |= close(d["mu"].to_numpy(), float(m))
        d = d[keep]
    if st["scaling_dphi_max"] is not None:
        d = d[d["dphi"] <= float(st["scaling_dphi_max"]) * (1 + REL_TOL)]
    if st.get("scaling_dphi_min") is not None:
        d = d[d["dphi"] >= float(st["scaling_dphi_min"]) * (1 - REL_TOL)]
    if st.get("scaling_x_max") is not None:
        x = d["gamma0"] / (d["mu"] * d["dphi"])
        d = d[x <= float(st["scaling_x_max"]) * (1 + REL_TOL)]
    return d.reset_index(drop=True)


def _e1_fit(
    d: pd.DataFrame, st: dict[str, Any], fixed: dict[str, float] | None = None
) -> dict[str, Any]:
    """:func:`fit_scaling` on a :func:`scaling_points` frame (raises JamshearError), with
    the settings' start and residuals (``scaling_residuals``, None = log); ``fixed``:
    parameters held (:func:`fit_scaling`)."""
    return fit_scaling(
        d["gamma0"],
        d["mu"],
        d["dphi"],
        d["G_storage"],
        d["G_lin"],
        p0=tuple(st["scaling_p0"]),
        residuals=st.get("scaling_residuals") or "log",
        fixed=fixed,
    )


def e1_values(d: pd.DataFrame, st: dict[str, Any]) -> dict[str, float]:
    """The fitted values of the E1 fit on a :func:`scaling_points` frame (b1, b2, c, A0,
    A1), {} where the fit fails or does not converge: what every refit on a replicate of
    the seed set (and the systematics' paired shifts) evaluates."""
    try:
        fit = _e1_fit(d, st)
    except (JamshearError, ValueError, np.linalg.LinAlgError):
        return {}
    if not fit["success"]:
        return {}
    return {k: fit[k]["value"] for k in SCALING_PARAMETERS}


def _window_text(st: dict[str, Any]) -> str:
    """The optional bounds of :func:`scaling_points` in words ("" where none is set)."""
    parts = [
        f"{name} {op} {st[key]:g}"
        for key, name, op in (
            ("scaling_dphi_min", "dphi", ">="),
            ("scaling_dphi_max", "dphi", "<="),
            ("scaling_x_max", "gamma0/(mu dphi)", "<="),
        )
        if st.get(key) is not None
    ]
    if st.get("scaling_residuals") == "linear":
        parts.append("residuals of G/G_lin (linear)")
    return "".join(f", {p}" for p in parts)


def scaling_block(glin: pd.DataFrame, runs: pd.DataFrame, st: dict[str, Any]) -> dict[str, Any]:
    """exponents.json["scaling"]: the Eq. 17 / E1 fit with intervals over seeds.

    ``runs``: a reduced runs frame with ``dphi`` (and ``phi_c_err``, see
    :func:`~jamshear.analysis.frame.shift_phi_c`); ``glin``: its ``g_lin_table``;
    ``st``: an ``analysis_settings`` dict. The fit uses :func:`scaling_points`. Each of
    b1, b2, c, A0, A1 is a block of :func:`~jamshear.analysis.uncertainty.interval_block`:
    value and stderr of the fit on all seeds, and the 68 % interval from refits on
    replicates of the seed set (jackknife below 8 seeds, else bootstrap), widened by the
    refits at phi_c -+ its error; ``phi_c_shift`` repeats those refits per parameter
    (also where there is no interval). A fit that cannot be made gives blocks with value
    None and says why in their and the block's ``reason``.
    """
    names = SCALING_PARAMETERS
    block: dict[str, Any] = {k: None for k in names}
    block.update(
        n_points=0,
        n_seeds=0,
        chi2_red=None,
        phi_c_shift=None,
        selection=(
            "reliable points, mu > 0, dphi > 0, glin_max_gamma0 < gamma0 < scaling_gamma0_max"
            + _window_text(st)
        ),
        paper={k: RESULTS[k] for k in names},
        reason=None,
    )
    if runs.empty or glin.empty:
        why = "no runs with a G_lin (need gamma0 <= glin_max_gamma0 and mu, phi)"
        block.update({k: interval_block(None, reason=why) for k in names}, reason=why)
        return block
    d = scaling_points(glin, runs, st)
    try:
        fit = _e1_fit(d, st)
    except JamshearError as exc:
        block.update({k: interval_block(None, reason=str(exc)) for k in names}, reason=str(exc))
        return block
    values = {k: fit[k]["value"] for k in names}
    seeds = sorted(d["seed"].unique().tolist())
    iv = resample_intervals(values, seeds, lambda ss: e1_values(take_seeds(d, ss), st))
    shifted = {
        sign: e1_values(scaling_points(shift_phi_c(glin, sign), shift_phi_c(runs, sign), st), st)
        for sign in (-1, 1)
    }
    block["phi_c_shift"] = {
        k: {"minus": shifted[-1].get(k), "plus": shifted[1].get(k)} for k in names
    }
    for k in names:
        block[k] = interval_block(
            fit[k]["value"],
            fit[k]["stderr"],
            widen(iv[k], shifted[-1].get(k), shifted[1].get(k)),
            n_points=fit["n_points"],
        )
    block.update(n_points=fit["n_points"], n_seeds=len(seeds), chi2_red=fit["chi2_red"])
    if not fit["success"]:
        block["reason"] = f"Levenberg-Marquardt did not converge: {fit['message']}"
    return block
