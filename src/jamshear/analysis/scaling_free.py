"""A model-free estimate of the scaling exponents b1, b2, c (issue 10, item 3).

The Eq. 17 / E1 fit (:mod:`.scaling`) ties b1, b2 and c to one form of F. This
estimate does not assume F:

* :func:`half_crossing` -- gamma_c of one curve: where G/G_lin crosses 1/2, log-linearly
  interpolated between the two bracketing gamma0;
* :func:`gamma_c_table` -- gamma_c per (mu, phi, seed) curve;
* :func:`fit_gamma_c` -- ln gamma_c = const + b1 ln mu + b2 ln dphi (least squares):
  Eq. 17 says gamma_c = x_half mu^b1 dphi^b2 for ANY F;
* :func:`fit_tail` -- c from the tail G/G_lin ~ x^-c at small dphi and x >> 1
  (:func:`tail_points`, :func:`tail_line`: its points and its straight line);
* :func:`model_free_block` -- exponents.json["scaling_model_free"] with intervals over
  seeds and the refits at phi_c -+ its error.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from jamshear.analysis.common import lsq_cov
from jamshear.analysis.frame import shift_phi_c
from jamshear.analysis.scaling import scaling_points
from jamshear.analysis.uncertainty import interval_block, resample_intervals, take_seeds, widen
from jamshear.errors import JamshearError
from jamshear.naming import canon
from jamshear.paper import RESULTS

__all__ = [
    "collapse_points",
    "fit_gamma_c",
    "fit_tail",
    "gamma_c_table",
    "half_crossing",
    "model_free_block",
    "model_free_values",
    "tail_line",
    "tail_points",
]

#: the numbers of the block, in the order of exponents.json
MODEL_FREE_PARAMETERS = ("b1", "b2", "c")


#: the widest gamma0 step a crossing is interpolated over (a factor 10): a curve with
#: only its G_lin anchor (1e-7) and tail points (1e-3) below 1/2 has no measured
#: crossing, and interpolating over 4 decades put gamma_c anywhere in between
MAX_CROSSING_RATIO = 10.0


def half_crossing(
    gamma0: Sequence[float] | np.ndarray,
    ratio: Sequence[float] | np.ndarray,
    level: float = 0.5,
    max_ratio: float = MAX_CROSSING_RATIO,
) -> float:
    """gamma0 where G/G_lin (``ratio``) first falls through ``level`` (default 1/2).

    Points are sorted by gamma0 (non-finite or non-positive ones dropped); the first
    pair with ratio_i >= level > ratio_{i+1} is interpolated linearly in (ln gamma0,
    ln ratio) -- the nonlinear decrease is a power law there, so this is the natural
    interpolation. NaN if the curve never crosses (it starts below ``level`` or stays
    above it) or if that pair is more than ``max_ratio`` apart in gamma0 (no point
    near the crossing: not a measurement of it).
    """
    g = np.asarray(gamma0, dtype=float).ravel()
    r = np.asarray(ratio, dtype=float).ravel()
    ok = np.isfinite(g) & (g > 0) & np.isfinite(r) & (r > 0)
    g, r = g[ok], r[ok]
    order = np.argsort(g, kind="stable")
    g, r = g[order], r[order]
    for i in range(g.size - 1):
        if r[i] >= level > r[i + 1] and g[i + 1] > g[i]:
            if g[i + 1] > max_ratio * g[i] * (1 + 1e-9):
                return float("nan")
            lg, lr = np.log(g[i : i + 2]), np.log(r[i : i + 2])
            t = (math.log(level) - lr[0]) / (lr[1] - lr[0])
            return float(np.exp(lg[0] + t * (lg[1] - lg[0])))
    return float("nan")


def gamma_c_table(points: pd.DataFrame, level: float = 0.5) -> pd.DataFrame:
    """gamma_c per (mu, phi, seed) curve of a :func:`~jamshear.analysis.scaling.scaling_points`
    frame (with the G_lin points kept): where G/G_lin crosses ``level`` (1/2: the
    crossover; lower: a point of the nonlinear branch). Columns ``mu, phi, seed, dphi,
    gamma_c``; curves without a crossing are left out."""
    cols = ["mu", "phi", "seed", "dphi", "gamma_c"]
    rows = []
    for (mu, phi, seed), d in points.groupby(["mu", "phi", "seed"], sort=True):
        gc = half_crossing(d["gamma0"], d["G_storage"] / d["G_lin"], level=level)
        if math.isfinite(gc):
            rows.append([float(mu), float(phi), int(seed), float(d["dphi"].median()), gc])
    if not rows:
        return pd.DataFrame({c: pd.Series(dtype=np.int64 if c == "seed" else float) for c in cols})
    return pd.DataFrame(rows, columns=cols)


def fit_gamma_c(
    mu: Sequence[float] | np.ndarray,
    dphi: Sequence[float] | np.ndarray,
    gamma_c: Sequence[float] | np.ndarray,
) -> dict[str, Any]:
    """Least squares ln gamma_c = const + b1 ln mu + b2 ln dphi.

    Needs >= 2 distinct mu and >= 2 distinct dphi (else b1 or b2 is not determined)
    and a full-rank design; stderr from the covariance scaled by the residual (NaN
    with no degree of freedom). Returns ``{"b1", "b2", "const": (value, stderr),
    "n_points"}``; raises :class:`JamshearError` naming what is missing.
    """
    m, p, g = (np.asarray(a, dtype=float).ravel() for a in (mu, dphi, gamma_c))
    ok = np.isfinite(m) & (m > 0) & np.isfinite(p) & (p > 0) & np.isfinite(g) & (g > 0)
    m, p, g = m[ok], p[ok], g[ok]
    n_mu = len({canon(v) for v in m})
    n_dphi = len({canon(v) for v in p})
    if n_mu < 2 or n_dphi < 2:
        raise JamshearError(
            f"model-free gamma_c regression: {n_mu} mu and {n_dphi} dphi values with a "
            "crossing of G/G_lin = 1/2; need >= 2 of each"
        )
    J = np.column_stack([np.ones(m.size), np.log(m), np.log(p)])
    if np.linalg.matrix_rank(J) < 3:
        raise JamshearError("model-free gamma_c regression: ln mu and ln dphi are collinear")
    coef, *_ = np.linalg.lstsq(J, np.log(g), rcond=None)
    cov, _ = lsq_cov(J, np.log(g) - J @ coef)
    err = np.sqrt(np.abs(np.diag(cov)))
    return {
        "const": (float(coef[0]), float(err[0])),
        "b1": (float(coef[1]), float(err[1])),
        "b2": (float(coef[2]), float(err[2])),
        "n_points": int(m.size),
    }


def tail_line(
    x: Sequence[float] | np.ndarray, ratio: Sequence[float] | np.ndarray
) -> tuple[np.ndarray, np.ndarray, int]:
    """The tail's straight line ln(1/F - 1) = const + c ln x by least squares: its
    (const, c), their covariance and the number of points (see :func:`fit_tail`)."""
    x = np.asarray(x, dtype=float).ravel()
    F = np.asarray(ratio, dtype=float).ravel()
    ok = np.isfinite(x) & (x > 0) & np.isfinite(F) & (F > 0) & (F < 1)
    x, F = x[ok], F[ok]
    if x.size < 3 or np.unique(x).size < 2:
        raise JamshearError(
            f"model-free tail: {x.size} points with x >= scaling_tail_x_min and "
            "dphi <= scaling_tail_dphi_max; need >= 3"
        )
    J = np.column_stack([np.ones(x.size), np.log(x)])
    y = np.log(1.0 / F - 1.0)
    coef, *_ = np.linalg.lstsq(J, y, rcond=None)
    cov, _ = lsq_cov(J, y - J @ coef)
    return coef, cov, int(x.size)


def fit_tail(
    x: Sequence[float] | np.ndarray, ratio: Sequence[float] | np.ndarray
) -> tuple[float, float, int]:
    """c of the tail G/G_lin ~ x^-c: least squares ln(1/F - 1) = c ln x + const.

    F = G/G_lin at x = gamma0/gamma_c >> 1. ln(1/F - 1) = -ln F + O(F): the power law
    of the tail, with the leading correction of a crossover F = 1/(1 + (x/x0)^c)
    removed -- plain ln F would bias c low by ~c F (7 % at x = 10 for c = 1.13). Needs
    3 points with 0 < F < 1 and 2 distinct x. Returns (c, stderr, n); raises
    :class:`JamshearError` otherwise.
    """
    coef, cov, n = tail_line(x, ratio)
    return float(coef[1]), float(math.sqrt(abs(cov[1, 1]))), n


def collapse_points(points: pd.DataFrame, gc: pd.DataFrame) -> pd.DataFrame:
    """The points of the curves whose crossing is measured, with ``x`` = gamma0 /
    gamma_c(curve) and ``F`` = G/G_lin: the model-free collapse, in which no exponent
    enters (Eq. 17 puts every curve of every mu on one F(x))."""
    d = points.merge(gc[["mu", "phi", "seed", "gamma_c"]], on=["mu", "phi", "seed"])
    x = d["gamma0"].to_numpy(dtype=float) / d["gamma_c"].to_numpy(dtype=float)
    F = (d["G_storage"] / d["G_lin"]).to_numpy(dtype=float)
    return d.assign(x=x, F=F)


def tail_points(points: pd.DataFrame, st: dict[str, Any], gc: pd.DataFrame) -> pd.DataFrame:
    """The points the model-free c is fitted on (:func:`collapse_points` with x >=
    ``scaling_tail_x_min`` at dphi <= ``scaling_tail_dphi_max``)."""
    d = collapse_points(points, gc)
    tail = (d["x"].to_numpy() >= float(st["scaling_tail_x_min"])) & (
        d["dphi"].to_numpy(dtype=float) <= float(st["scaling_tail_dphi_max"])
    )
    return d[tail].reset_index(drop=True)


def _estimate(
    points: pd.DataFrame, st: dict[str, Any], gc: pd.DataFrame | None = None
) -> dict[str, Any]:
    """b1, b2 (gamma_c regression) and c (tail) on one points frame, with reasons.

    ``gc``: its :func:`gamma_c_table` if already known (a curve's gamma_c does not
    depend on which other seeds are in a replicate)."""
    out: dict[str, Any] = {"n_curves": 0, "n_tail": 0, "reasons": {}}
    gc = gamma_c_table(points) if gc is None else gc
    out["n_curves"] = len(gc)
    try:
        fit = fit_gamma_c(gc["mu"], gc["dphi"], gc["gamma_c"])
        out.update(b1=fit["b1"], b2=fit["b2"], const=fit["const"], n_points=fit["n_points"])
    except JamshearError as exc:
        out["reasons"]["b1"] = out["reasons"]["b2"] = str(exc)
    if gc.empty:
        out["reasons"]["c"] = "model-free tail: no curve crosses G/G_lin = 1/2"
        return out
    t = tail_points(points, st, gc)
    try:
        c, ce, n = fit_tail(t["x"], t["F"])
        out.update(c=(c, ce), n_tail=n)
    except JamshearError as exc:
        out["reasons"]["c"] = str(exc)
    return out


def model_free_values(
    points: pd.DataFrame, st: dict[str, Any], gc: pd.DataFrame | None = None
) -> dict[str, float]:
    """b1, b2, c of the model-free estimate on a points frame (``scaling_points`` with the
    G_lin points kept), the numbers that are defined: what every refit on a replicate of
    the seed set (and the systematics' paired shifts) evaluates."""
    e = _estimate(points, st, gc)
    return {k: e[k][0] for k in MODEL_FREE_PARAMETERS if k in e}


def model_free_block(glin: pd.DataFrame, runs: pd.DataFrame, st: dict[str, Any]) -> dict[str, Any]:
    """exponents.json["scaling_model_free"]: b1, b2 from gamma_c, c from the tail.

    Data: :func:`~jamshear.analysis.scaling.scaling_points` with the G_lin points kept
    (no yielding, no mu = 0, no unreliable point). b1 and b2 are blocks of
    :func:`~jamshear.analysis.uncertainty.interval_block` from :func:`fit_gamma_c`; c from
    :func:`fit_tail` on the points with dphi <= ``scaling_tail_dphi_max`` (3e-3) and x =
    gamma0 / gamma_c(curve) >= ``scaling_tail_x_min`` (10). Intervals: refits on
    replicates of the seed set, widened by the refits at phi_c -+ its error (also given
    per number under ``phi_c_shift``). ``gamma_c_const`` is the fitted ln gamma_c at mu =
    dphi = 1.
    """
    block: dict[str, Any] = {k: None for k in MODEL_FREE_PARAMETERS}
    block.update(
        gamma_c_const=None,
        n_curves=0,
        n_tail_points=0,
        n_seeds=0,
        phi_c_shift=None,
        method="gamma_c at G/G_lin = 1/2 regressed on ln mu, ln dphi; c from the tail",
        paper={k: RESULTS[k] for k in MODEL_FREE_PARAMETERS},
        reason=None,
    )
    if runs.empty or glin.empty:
        why = "no runs with a G_lin"
        block.update({k: interval_block(None, reason=why) for k in MODEL_FREE_PARAMETERS})
        block["reason"] = why
        return block
    pts = scaling_points(glin, runs, st, exclude_glin_points=False)
    gc = gamma_c_table(pts)
    est = _estimate(pts, st, gc)
    values = {k: est[k][0] for k in MODEL_FREE_PARAMETERS if k in est}
    seeds = sorted(pts["seed"].unique().tolist())
    iv = resample_intervals(
        values, seeds, lambda ss: model_free_values(take_seeds(pts, ss), st, take_seeds(gc, ss))
    )
    shifted = {
        sign: model_free_values(
            scaling_points(shift_phi_c(glin, sign), shift_phi_c(runs, sign), st, False), st
        )
        for sign in (-1, 1)
    }
    block["phi_c_shift"] = {
        k: {"minus": shifted[-1].get(k), "plus": shifted[1].get(k)} for k in MODEL_FREE_PARAMETERS
    }
    for k in MODEL_FREE_PARAMETERS:
        if k in est:
            n = est["n_tail"] if k == "c" else est["n_points"]
            block[k] = interval_block(
                est[k][0], est[k][1], widen(iv.get(k), shifted[-1].get(k), shifted[1].get(k)), n
            )
        else:
            block[k] = interval_block(None, reason=est["reasons"].get(k))
    if "const" in est:
        block["gamma_c_const"] = {"value": est["const"][0], "stderr": est["const"][1]}
    block.update(n_curves=est["n_curves"], n_tail_points=est["n_tail"], n_seeds=len(seeds))
    if est["reasons"]:
        block["reason"] = "; ".join(sorted(set(est["reasons"].values())))
    return block
