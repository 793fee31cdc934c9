"""G_lin near the jamming point: G0, Z0 and the exponent a (Eqs. 21-24, Figs. 6-9).

* :func:`fit_power_law` -- y = A x^a in log-log (Eq. 23, Fig. 9 inset);
* :func:`fit_glin_law` -- the joint fit G_lin = G0 + A dphi^a (Eq. 24);
* :func:`g0_from_dphi`, :func:`g0_from_glin` -- G0(mu) = lim_{phi -> phi_c+} G_lin
  (Eq. 21, Fig. 6), by that fit or from the closest point;
* :func:`glin_law_blocks`, :func:`g0_vs_z0_block` -- the ``a``, ``G0``, ``Z0`` and
  ``G0_vs_Z0`` blocks of ``exponents.json`` (Fig. 7 / Eq. 22 slope, Z_iso of the paper).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from jamshear.analysis.common import lsq_cov, null_value, value_error
from jamshear.analysis.frame import shift_phi_c
from jamshear.analysis.uncertainty import (
    interval_block,
    resample_intervals,
    samples_interval,
    take_seeds,
    widen,
)
from jamshear.errors import JamshearError
from jamshear.naming import canon, close
from jamshear.paper import RESULTS

__all__ = [
    "fit_glin_law",
    "fit_power_law",
    "g0_from_dphi",
    "g0_from_glin",
    "g0_vs_z0_block",
    "glin_law_blocks",
]


def fit_power_law(
    x: Sequence[float] | np.ndarray,
    y: Sequence[float] | np.ndarray,
    sigma: Sequence[float] | np.ndarray | None = None,
) -> dict[str, float]:
    """Fit y = A x^a by linear least squares in log-log (Eq. 23, Fig. 9 inset).

    ln y = ln A + a ln x is fitted with weights 1/sigma_ln^2, sigma_ln = sigma / y
    (``sigma`` is the absolute error of y; default: equal weights). Standard errors
    from the covariance scaled by the reduced chi^2 (NaN with exactly 2 points).
    Only x > 0, y > 0 finite points are used. Returns ``{"value": a, "stderr",
    "prefactor": A, "prefactor_stderr", "n_points"}``; raises
    :class:`JamshearError` with fewer than 2 usable points.
    """
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.shape != y.shape:
        raise JamshearError(f"fit_power_law: x has {x.size} points but y has {y.size}")
    s = np.ones_like(y) if sigma is None else np.asarray(sigma, dtype=float).ravel()
    with np.errstate(divide="ignore", invalid="ignore"):
        sl = s / y if sigma is not None else s
        ok = np.isfinite(x) & (x > 0) & np.isfinite(y) & (y > 0) & np.isfinite(sl) & (sl > 0)
    n = int(ok.sum())
    if n < 2 or np.unique(x[ok]).size < 2:
        raise JamshearError(
            f"fit_power_law: {n} usable points (x > 0, y > 0); need >= 2 distinct x"
        )
    lx, ly, w = np.log(x[ok]), np.log(y[ok]), 1.0 / sl[ok]
    J = np.column_stack([np.ones(n), lx]) * w[:, None]
    coef, *_ = np.linalg.lstsq(J, ly * w, rcond=None)
    r = ly * w - J @ coef
    cov, _ = lsq_cov(J, r)
    err = np.sqrt(np.abs(np.diag(cov)))
    A = float(np.exp(coef[0]))
    return {
        "value": float(coef[1]),
        "stderr": float(err[1]),
        "prefactor": A,
        "prefactor_stderr": float(A * err[0]),
        "n_points": n,
    }


def fit_glin_law(
    dphi: Sequence[float] | np.ndarray,
    G_lin: Sequence[float] | np.ndarray,
    sigma: Sequence[float] | np.ndarray | None = None,
) -> dict[str, Any]:
    """Joint fit of Eq. 24, G_lin = G0 + A dphi^a, for G0, A and a.

    The paper fits a by least squares on G_lin - G0 (Fig. 9) with G0 from the limit
    of Fig. 6; since G0 itself is an extrapolation, the three are fitted together
    here. Start: a scanned over [0.1, 2] with (G0, A) solved linearly for each a (the
    model is linear in G0, A), the best a seeds a Levenberg-Marquardt fit of the
    absolute residuals (weights 1/sigma). Errors from (J^T J)^-1 scaled by the
    reduced chi^2 (NaN for exactly 3 points). Only finite points with dphi > 0 are
    used. Returns ``{"G0"|"A"|"a": {"value", "stderr"}, "n_points", "chi2_red",
    "success"}``; raises :class:`JamshearError` with fewer than 3 points.
    """
    d = np.asarray(dphi, dtype=float).ravel()
    g = np.asarray(G_lin, dtype=float).ravel()
    if d.shape != g.shape:
        raise JamshearError(f"fit_glin_law: dphi has {d.size} points but G_lin has {g.size}")
    s = np.ones_like(g) if sigma is None else np.asarray(sigma, dtype=float).ravel()
    ok = np.isfinite(d) & (d > 0) & np.isfinite(g) & np.isfinite(s) & (s > 0)
    n = int(ok.sum())
    if n < 3 or np.unique(d[ok]).size < 3:
        raise JamshearError(f"fit_glin_law: {n} usable points (phi > phi_c); need >= 3 distinct")
    d, g, s = d[ok], g[ok], s[ok]
    best = None
    for a in np.linspace(0.1, 2.0, 39):
        M = np.column_stack([np.ones(n), d**a]) / s[:, None]
        coef, *_ = np.linalg.lstsq(M, g / s, rcond=None)
        sse = float(np.sum((M @ coef - g / s) ** 2))
        if best is None or sse < best[0]:
            best = (sse, coef[0], coef[1], a)
    assert best is not None
    p0 = np.array(best[1:], dtype=float)
    ld = np.log(d)

    def resid(p: np.ndarray) -> np.ndarray:
        return (p[0] + p[1] * np.exp(p[2] * ld) - g) / s

    def jac(p: np.ndarray) -> np.ndarray:
        da = np.exp(p[2] * ld)
        return np.column_stack([np.ones(n), da, p[1] * ld * da]) / s[:, None]

    res = least_squares(resid, p0, jac=jac, method="lm", xtol=1e-12, ftol=1e-12, gtol=1e-12)
    cov, chi2_red = lsq_cov(res.jac, res.fun)
    err = np.sqrt(np.abs(np.diag(cov)))
    return {
        "G0": value_error(res.x[0], err[0]),
        "A": value_error(res.x[1], err[1]),
        "a": value_error(res.x[2], err[2]),
        "n_points": n,
        "chi2_red": chi2_red,
        "success": bool(res.success),
    }


def g0_from_dphi(
    dphi: np.ndarray, G_lin: np.ndarray, min_points: int = 4
) -> tuple[float, float, str, dict[str, Any] | None]:
    """G0 = lim_{dphi -> 0+} G_lin from G_lin(dphi) of one mu (rule of :func:`g0_from_glin`).

    Returns (value, stderr, method, fit): method is "fit" (the fit of Eq. 24, also
    returned), "closest_point" (fit is None) or "none" (no point with dphi > 0).
    """
    d = np.asarray(dphi, dtype=float).ravel()
    g = np.asarray(G_lin, dtype=float).ravel()
    ok = np.isfinite(d) & (d > 0) & np.isfinite(g)
    d, g = d[ok], g[ok]
    if d.size == 0:
        return float("nan"), float("nan"), "none", None
    if d.size >= max(int(min_points), 4) and np.unique(d).size >= 4:
        try:
            fit = fit_glin_law(d, g)
        except (JamshearError, np.linalg.LinAlgError, ValueError):
            fit = None
        if fit is not None and fit["success"]:
            v, e = fit["G0"]["value"], fit["G0"]["stderr"]
            if math.isfinite(v) and math.isfinite(e) and v >= 0 and e < max(abs(v), 1e-300):
                return v, e, "fit", fit
    i = int(np.argmin(d))
    vals = g[close(d, d[i])]
    err = float(vals.std(ddof=1) / np.sqrt(vals.size)) if vals.size >= 2 else float("nan")
    return float(vals.mean()), err, "closest_point", None


def g0_from_glin(
    phi: Sequence[float] | np.ndarray,
    G_lin: Sequence[float] | np.ndarray,
    phi_c: float,
    min_points: int = 4,
) -> tuple[float, float]:
    """G0(mu) = lim_{phi -> phi_c+} G_lin (Eq. 21, Fig. 6); returns (G0, stderr).

    Method: with at least ``min_points`` (>= 4, so the fit has a degree of freedom)
    distinct phi > phi_c, G0 is the intercept of the joint fit G_lin = G0 + A
    (phi - phi_c)^a (:func:`fit_glin_law`) -- this uses the approach to phi_c rather
    than one point that is biased by A dphi^a. The fit is accepted if it converged
    with a finite, non-negative G0 whose stderr is smaller than G0; otherwise (or
    with fewer points) G0 falls back to G_lin at the closest phi above phi_c (mean of
    the seeds at that phi; stderr their standard error, NaN for one value).
    (NaN, NaN) if no point lies above phi_c.
    """
    p = np.asarray(phi, dtype=float).ravel()
    v, e, _, _ = g0_from_dphi(p - float(phi_c), np.asarray(G_lin, dtype=float), min_points)
    return v, e


def _z0_closest(dm: pd.DataFrame) -> tuple[float, float, float, int] | None:
    """(Z0, stderr, dphi, n): the mean of the n Z at the smallest dphi of one mu.

    None without Z."""
    z = dm.loc[np.isfinite(dm["Z"])]
    if z.empty:
        return None
    zz = z.loc[close(z["dphi"].to_numpy(), z["dphi"].min()), "Z"]
    ze = float(zz.std(ddof=1) / np.sqrt(zz.size)) if zz.size >= 2 else float("nan")
    return float(zz.mean()), ze, float(z["dphi"].min()), int(zz.size)


def _above(glin: pd.DataFrame) -> pd.DataFrame:
    return glin[np.isfinite(glin["G_lin"]) & (glin["mu"] > 0) & (glin["dphi"] > 0)]


def _mu_values(dm: pd.DataFrame, min_points: int) -> dict[str, float]:
    """G0, Z0 and a (when the Eq. 24 fit is accepted) of one mu's G_lin rows."""
    dm = _above(dm)
    if dm.empty:
        return {}
    v, _, _, fit = g0_from_dphi(dm["dphi"].to_numpy(), dm["G_lin"].to_numpy(), min_points)
    out = {"G0": v}
    z = _z0_closest(dm)
    if z is not None:
        out["Z0"] = z[0]
    if fit is not None:
        out["a"] = fit["a"]["value"]
    return out


def glin_law_blocks(
    glin: pd.DataFrame, st: dict[str, Any]
) -> tuple[dict[str, Any], dict[str, Any], dict[str, Any]]:
    """exponents.json["a"], ["G0"], ["Z0"] from a ``g_lin_table`` (Eqs. 21-24, Figs. 6-9).

    Per mu > 0: G0 by :func:`g0_from_dphi` (``st["glin_law_min_points"]``), the
    exponent a of that fit when it was accepted, and Z0 = the mean Z at the smallest
    dphi (closest point). ``a["overall"]`` is the mean of a over mu.

    Intervals (:mod:`~jamshear.analysis.uncertainty`): G0 and Z0 are estimated on each
    seed on its own (its G_lin rows, its dphi from its own phi_c) and the interval is
    that of the per-seed values; a is a fit over the pooled seeds, so the seeds are
    resampled and a refitted (the overall a of a replicate is the mean over mu of its
    per-mu a). Every interval is widened by the estimates at phi_c -+ its error
    (``glin["phi_c_err"]``, :func:`~jamshear.analysis.frame.shift_phi_c`).
    """
    a_block: dict[str, Any] = {
        "per_mu": {},
        "overall": None,
        "paper": RESULTS["a"],
        "reason": None,
    }
    g0_block: dict[str, Any] = {}
    z0_block: dict[str, Any] = {}
    d = _above(glin)
    if d.empty:
        a_block["reason"] = "no G_lin above phi_c for mu > 0"
        a_block["overall"] = interval_block(None, reason=a_block["reason"])
        return a_block, g0_block, z0_block
    mp = int(st["glin_law_min_points"])
    shifted = {
        sign: {
            float(mu): _mu_values(dm, mp)
            for mu, dm in shift_phi_c(glin[glin["mu"] > 0], sign).groupby("mu", sort=True)
        }
        for sign in (-1, 1)
    }

    def at(sign: int, mu: float, key: str) -> float | None:
        hit = [v for m, v in shifted[sign].items() if close(m, mu)]
        return hit[0].get(key) if hit else None

    def shift(mu: float, key: str) -> tuple[float | None, float | None]:
        return at(-1, mu, key), at(1, mu, key)

    cache: dict[tuple[str, tuple[Any, ...]], dict[str, float]] = {}

    def replicate(mu: float, ss: list[Any]) -> dict[str, float]:
        """G0, Z0, a of one mu on a replicate of the seed set (memoised: the per-mu and
        the overall intervals resample the same seed sets)."""
        key = (canon(mu), tuple(ss))
        if key not in cache:
            cache[key] = _mu_values(take_seeds(d[close(d["mu"].to_numpy(), mu)], ss), mp)
        return cache[key]

    for mu, dm in d.groupby("mu", sort=True):
        k = canon(mu)
        dp, gl = dm["dphi"].to_numpy(), dm["G_lin"].to_numpy()
        v, e, method, fit = g0_from_dphi(dp, gl, mp)
        per_seed = {sd: _mu_values(ds_, mp) for sd, ds_ in dm.groupby("seed", sort=True)}
        g0s = [p["G0"] for p in per_seed.values() if "G0" in p]
        iv = widen(samples_interval(v, g0s), *shift(float(mu), "G0"))
        g0_block[k] = {
            **interval_block(v, e, iv, n_points=int(dp.size)),
            "method": method,
            "n_seeds": len(g0s),
            "dphi_min": float(dp.min()),
        }
        if fit is not None:
            av = fit["a"]["value"]
            aiv = resample_intervals(
                {"a": av},
                sorted(dm["seed"].unique().tolist()),
                lambda ss, mu=float(mu): replicate(mu, ss),
            )["a"]
            a_block["per_mu"][k] = {
                **interval_block(
                    av, fit["a"]["stderr"], widen(aiv, *shift(float(mu), "a")), fit["n_points"]
                ),
                "A": fit["A"]["value"],
                "G0": v,
                "chi2_red": fit["chi2_red"],
            }
        else:
            a_block["per_mu"][k] = null_value(
                f"{np.unique(dp).size} distinct phi > phi_c (need >= "
                f"{max(mp, 4)}) or the fit of Eq. 24 failed"
            )
        z = _z0_closest(dm)
        if z is None:
            z0_block[k] = null_value("no coordination number Z in the dataset")
        else:
            zs = [p["Z0"] for p in per_seed.values() if "Z0" in p]
            ziv = widen(samples_interval(z[0], zs), *shift(float(mu), "Z0"))
            z0_block[k] = {
                **interval_block(z[0], z[1], ziv, n_points=z[3]),
                "method": "closest_point",
                "n_seeds": len(zs),
                "dphi": z[2],
            }
    a_keys = [k for k, b in a_block["per_mu"].items() if b.get("value") is not None]
    a_mus = [float(k) for k in a_keys]
    vals = np.array([a_block["per_mu"][k]["value"] for k in a_keys], dtype=float)
    if vals.size:

        def overall(ss: list[Any]) -> dict[str, float]:
            a = [replicate(m, ss).get("a") for m in a_mus]
            return {"a": float(np.mean(a))} if all(x is not None for x in a) else {}

        ov = float(vals.mean())
        oiv = resample_intervals({"a": ov}, sorted(d["seed"].unique().tolist()), overall)["a"]
        sh = [
            float(np.mean(x)) if all(v is not None for v in x) else None
            for x in ([at(sign, m, "a") for m in a_mus] for sign in (-1, 1))
        ]
        a_block["overall"] = {
            **interval_block(
                ov,
                float(vals.std(ddof=1) / np.sqrt(vals.size)) if vals.size >= 2 else None,
                widen(oiv, *sh),
                n_points=int(vals.size),
            ),
            "spread": float(vals.std(ddof=1)) if vals.size >= 2 else None,
            "n_mu": int(vals.size),
        }
    else:
        a_block["reason"] = "no mu with enough phi > phi_c to fit Eq. 24"
        a_block["overall"] = interval_block(None, reason=a_block["reason"])
    return a_block, g0_block, z0_block


def g0_vs_z0_block(g0: dict[str, Any], z0: dict[str, Any]) -> dict[str, Any]:
    """Fig. 7 / Eq. 22: slope k of G0 = k (Z0 - Z_iso) through the origin (Z_iso = 3).

    ``g0`` and ``z0`` are the ``G0`` and ``Z0`` blocks of :func:`glin_law_blocks`.
    """
    z_iso = float(RESULTS["Z_iso"])
    xs, ys = [], []
    for k, g in g0.items():
        z = z0.get(k) or {}
        if g.get("value") is not None and z.get("value") is not None:
            xs.append(z["value"] - z_iso)
            ys.append(g["value"])
    x, y = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size < 2 or not np.any(x != 0):
        return {
            "slope": None,
            "Z_iso": z_iso,
            "n_mu": int(x.size),
            "reason": "need G0 and Z0 for >= 2 mu",
        }
    slope = float(np.sum(x * y) / np.sum(x * x))
    r = y - slope * x
    err = float(np.sqrt(np.sum(r**2) / (x.size - 1) / np.sum(x * x)))
    return {"slope": value_error(slope, err), "Z_iso": z_iso, "n_mu": int(x.size), "reason": None}
