"""The linear modulus G_lin = lim_{gamma0 -> 0} G (Eq. 19).

* :func:`g_lin` -- G_lin and its error from one G(gamma0) curve (the plateau rule);
* :func:`g_lin_table` -- G_lin per (mu, phi, seed) of a dataset, with dphi = phi - phi_c
  and the coordination number Z of the point (for Z0, Figs. 7-8);
* :func:`g_lin_table_from_settings` -- the same with the ``analysis`` block's rule.

The limits at phi_c built on this table (G0, Z0, the exponent a) live in
:mod:`jamshear.analysis.g0`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from jamshear.analysis.frame import attach_dphi, reduce_runs, reliable, runs_frame
from jamshear.errors import JamshearError
from jamshear.naming import REL_TOL

__all__ = ["g_lin", "g_lin_table", "g_lin_table_from_settings"]


def g_lin(
    gamma0: Sequence[float] | np.ndarray,
    G: Sequence[float] | np.ndarray,
    G_noise: Sequence[float] | np.ndarray | None = None,
    noise_factor: float = 3.0,
    rtol: float = 0.05,
    max_gamma0: float | None = None,
    method: str = "mean",
    signed: bool = False,
) -> tuple[float, float]:
    """G_lin = lim_{gamma0 -> 0} G (Eq. 19) from one G(gamma0) curve; returns (value, stderr).

    The paper extrapolates from the smallest amplitudes (gamma0 >= 1e-7). Rule:

    1. keep points with finite, positive G and (if ``G_noise`` is given)
       ``G > noise_factor * G_noise`` -- at the smallest gamma0 the signal can drown
       in residual motion (docs/physics.md), and such a point must not define the limit;
       if ``max_gamma0`` is given, keep only ``gamma0 <= max_gamma0``;
    2. the reference is the remaining point with the smallest gamma0;
    3. the linear plateau is the run of consecutive points, from the smallest gamma0
       upwards, whose G lies within ``rtol`` (relative) of the reference; it stops at
       the first point that leaves the band (onset of the nonlinear decrease);
    4. ``method="mean"`` (default): G_lin is the mean over the plateau, weighted by
       1/noise^2 where every plateau point has a positive noise estimate, unweighted
       otherwise. ``method="linear"``: G_lin is the intercept of a (same-weighted)
       straight-line fit G = G_lin + s gamma0 over the plateau -- a true extrapolation
       to gamma0 = 0. The onset of the nonlinear decrease is 1 - F ~ x^A1 with
       A1 ~ 1.1 (Eq. E1), nearly linear in gamma0, so "linear" removes most of the
       bias of the mean (up to ~rtol/2 low when the plateau ends near the band);
       on a log-spaced grid it costs little extra noise. It needs two distinct
       gamma0 on the plateau, else the mean is used.

    ``signed=True`` keeps, in step 1, points whose |G| is above ``noise_factor`` x
    noise, negative ones included: a frictionless packing made at fixed box can be
    unstable to shear (G_lin < 0 well above phi_c; Dagois-Bohy et al., PRL 109, 095703
    (2012)), a measured value, not a missing one. Off by default: every estimate that
    takes a logarithm of G (G0, a, the scaling fits, Q) needs G > 0.

    stderr: the larger of the statistical error (from the noise estimates, weighted
    case) and the scatter error (std/sqrt(n) for the mean, the residual-scaled fit
    error for "linear", needing >= 3 points); for a single point its noise estimate
    (NaN if none). Returns (NaN, NaN) if no point survives step 1.
    """
    if method not in ("mean", "linear"):
        raise JamshearError(f"g_lin: method={method!r}; allowed: 'mean', 'linear'")
    g0 = np.asarray(gamma0, dtype=float).ravel()
    G = np.asarray(G, dtype=float).ravel()
    noise = None if G_noise is None else np.asarray(G_noise, dtype=float).ravel()
    ok = np.isfinite(g0) & (g0 > 0) & reliable(np.abs(G) if signed else G, noise, noise_factor)
    if max_gamma0 is not None:
        ok &= g0 <= max_gamma0 * (1 + REL_TOL)
    if not ok.any():
        return float("nan"), float("nan")
    idx = np.flatnonzero(ok)
    idx = idx[np.argsort(g0[idx], kind="stable")]
    ref = G[idx[0]]
    plateau = [idx[0]]
    for i in idx[1:]:
        if abs(G[i] - ref) <= rtol * abs(ref):
            plateau.append(i)
        else:
            break
    p = np.asarray(plateau)
    vals = G[p]
    nz = None if noise is None else noise[p]
    weighted = nz is not None and bool(np.all(np.isfinite(nz) & (nz > 0)))
    if method == "linear" and np.unique(g0[p]).size >= 2:
        w = 1.0 / nz**2 if (weighted and nz is not None) else np.ones(vals.size)
        J = np.column_stack([np.ones(vals.size), g0[p]]) * np.sqrt(w)[:, None]
        coef, *_ = np.linalg.lstsq(J, vals * np.sqrt(w), rcond=None)
        cov0 = np.linalg.pinv(J.T @ J)
        r = vals * np.sqrt(w) - J @ coef
        dof = vals.size - 2
        stat = float(np.sqrt(cov0[0, 0])) if weighted else float("nan")
        scatter = float(np.sqrt(cov0[0, 0] * np.sum(r**2) / dof)) if dof > 0 else float("nan")
        err = np.nanmax([stat, scatter]) if np.isfinite([stat, scatter]).any() else np.nan
        return float(coef[0]), float(err)
    if weighted:
        assert nz is not None
        w = 1.0 / nz**2
        value = float(np.sum(w * vals) / np.sum(w))
        stat = float(1.0 / np.sqrt(np.sum(w)))
    else:
        value = float(vals.mean())
        stat = float("nan")
    if vals.size >= 2:
        scatter = float(vals.std(ddof=1) / np.sqrt(vals.size))
        err = scatter if not weighted else max(stat, scatter)
    else:
        err = (
            stat
            if weighted
            else (float(nz[0]) if nz is not None and np.isfinite(nz[0]) else float("nan"))
        )
    return value, err


def g_lin_table(
    ds: Any,
    phi_c: pd.DataFrame | None = None,
    max_gamma0: float | None = 1e-6,
    noise_factor: float = 3.0,
    rtol: float = 0.05,
    method: str = "mean",
) -> pd.DataFrame:
    """G_lin per (mu, phi, seed) from a dataset (or a :func:`runs_frame`), via :func:`g_lin`.

    Columns: ``mu, phi, seed, dphi, G_lin, G_lin_err, Z`` where ``dphi`` follows
    :func:`~jamshear.analysis.frame.attach_dphi` and ``Z`` is the coordination number of the
    smallest-gamma0 run of that point (for Z0, Fig. 7/8).
    """
    df = ds if isinstance(ds, pd.DataFrame) else runs_frame(ds)
    cols = ["mu", "phi", "seed", "dphi", "G_lin", "G_lin_err", "Z"]
    df = df[np.isfinite(df["mu"]) & np.isfinite(df["phi"]) & np.isfinite(df["gamma0"])]
    if df.empty:
        return pd.DataFrame({c: pd.Series(dtype=float) for c in cols})
    df = attach_dphi(reduce_runs(df, ["mu", "phi", "seed", "gamma0"]), phi_c)
    rows = []
    for (mu, phi, seed), d in df.groupby(["mu", "phi", "seed"], sort=True):
        d = d.sort_values("gamma0")
        val, err = g_lin(
            d["gamma0"].to_numpy(),
            d["G_storage"].to_numpy(),
            d["G_storage_noise"].to_numpy(),
            noise_factor=noise_factor,
            rtol=rtol,
            max_gamma0=max_gamma0,
            method=method,
        )
        dp = d["dphi"].to_numpy(dtype=float)
        dp = dp[np.isfinite(dp)]
        rows.append(
            {
                "mu": float(mu),
                "phi": float(phi),
                "seed": int(seed),
                "dphi": float(np.median(dp)) if dp.size else np.nan,
                "G_lin": val,
                "G_lin_err": err,
                "Z": float(d["Z"].iloc[0]),
            }
        )
    return pd.DataFrame(rows, columns=cols)


def g_lin_table_from_settings(
    ds: Any, phi_c: pd.DataFrame | None, settings: Mapping[str, Any]
) -> pd.DataFrame:
    """:func:`g_lin_table` with the rule of an ``analysis_settings`` dict.

    Reads ``glin_max_gamma0``, ``noise_factor``, ``glin_rtol`` and ``glin_method``: the
    one place where the settings are mapped onto the G_lin rule.
    """
    return g_lin_table(ds, phi_c, **g_lin_rule(settings))


def g_lin_rule(settings: Mapping[str, Any]) -> dict[str, Any]:
    """The keyword arguments of :func:`g_lin` (and :func:`g_lin_table`) from an
    ``analysis_settings`` dict: the one mapping of the settings onto the G_lin rule."""
    return {
        "max_gamma0": settings["glin_max_gamma0"],
        "noise_factor": settings["noise_factor"],
        "rtol": settings["glin_rtol"],
        "method": str(settings["glin_method"]),
    }
