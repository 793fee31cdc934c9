"""Q = d^2 ln G / d(ln gamma0)^2 (Eq. B1), its peak and the friction where it changes sign.

* :func:`Q_curve` -- Q at the interior points of one G(gamma0) curve;
* :func:`Q_curve_err` -- the same with each Q's error propagated from G's noise;
* :func:`Q_peak` -- the maximum of Q in a gamma0 window (App. B, Fig. 13);
* :func:`thin_log_grid`, :func:`common_gamma0` -- the points a Q curve is taken on
  (no two closer than a minimum log spacing; a seed mean only where every seed has a
  point);
* :func:`q_window` -- the window of the search, following gamma_c of the curve;
* :func:`crossing_mu` -- the mu at which Q_peak(mu) changes sign (Fig. 14);
* :func:`second_plateau_onset` -- whether one curve has a second plateau (Q_peak > 0
  beyond its noise) and the gamma0 where that region begins;
* :func:`q_blocks` -- the ``Q_peak`` and ``crossing_mu`` blocks of ``exponents.json``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from jamshear.analysis.frame import reliable
from jamshear.analysis.g_lin import g_lin, g_lin_rule
from jamshear.analysis.scaling_free import half_crossing
from jamshear.analysis.uncertainty import LEVEL, interval_block, samples_interval
from jamshear.errors import JamshearError
from jamshear.naming import REL_TOL, canon, close
from jamshear.paper import RESULTS

__all__ = [
    "Q_curve",
    "Q_curve_err",
    "Q_peak",
    "common_gamma0",
    "crossing_mu",
    "q_blocks",
    "q_window",
    "second_plateau_onset",
    "thin_log_grid",
]


def thin_log_grid(gamma0: np.ndarray, min_log_step: float) -> np.ndarray:
    """Mask of the sorted, distinct ``gamma0`` to keep: no two closer than ``min_log_step`` in ln.

    A second difference over a spacing h amplifies the noise of ln G by ~ 2/h^2, so two
    grids that meet (a display grid's 3e-5 beside a Q grid's 3.2e-5: h = 0.065, a factor
    ~500) turn noise into a huge spurious Q. Walking up from the smallest gamma0, a point
    is kept when it is at least ``min_log_step`` above the last kept one (the smaller
    of a close pair stays). ``min_log_step <= 0`` keeps every point.
    """
    x = np.asarray(gamma0, dtype=float)
    keep = np.ones(x.size, dtype=bool)
    if min_log_step <= 0 or x.size == 0:
        return keep
    last = math.log(x[0])
    for i in range(1, x.size):
        u = math.log(x[i])
        if u - last < min_log_step * (1 - REL_TOL):
            keep[i] = False
        else:
            last = u
    return keep


def common_gamma0(gamma0: np.ndarray, seed: np.ndarray) -> np.ndarray:
    """Mask of the rows whose gamma0 every seed present has (float-tolerant).

    A seed mean taken where only some seeds have a point jumps between seeds' curves
    (two samples near phi_c differ by 2x in G): a step that Q reads as curvature.
    """
    g = np.asarray(gamma0, dtype=float)
    sd = np.asarray(seed)
    seeds = np.unique(sd)
    keep = np.ones(g.size, dtype=bool)
    for i in range(g.size):
        keep[i] = all(close(g[sd == s], g[i]).any() for s in seeds)
    return keep


def _log_grid(
    g0: np.ndarray, G: np.ndarray, noise: np.ndarray | None, min_log_step: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(gamma0, ln G, variance of ln G) that Q is taken on, for :func:`Q_curve` and
    :func:`Q_curve_err`: points with finite, positive gamma0 and G; duplicate gamma0
    merged (mean of ln G, the variance of that mean); thinned by :func:`thin_log_grid`.
    ``noise`` None gives NaN variances.
    """
    ok = np.isfinite(g0) & (g0 > 0) & np.isfinite(G) & (G > 0)
    x, y = g0[ok], np.log(G[ok])
    v = np.full(x.size, np.nan) if noise is None else (noise[ok] / G[ok]) ** 2
    if x.size:
        x, inv = np.unique(x, return_inverse=True)
        cnt = np.bincount(inv)
        y = np.bincount(inv, weights=y) / cnt
        v = np.bincount(inv, weights=v) / cnt**2
        t = thin_log_grid(x, min_log_step)
        x, y, v = x[t], y[t], v[t]
    return x, y, v


def Q_curve(
    gamma0: Sequence[float] | np.ndarray,
    G: Sequence[float] | np.ndarray,
    smooth: int = 0,
    min_log_step: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Q = d^2 ln G / d(ln gamma0)^2 (Eq. B1) at the interior points of a G(gamma0) curve.

    With u = ln gamma0 and y = ln G on a possibly non-uniform grid, h1 = u_i - u_{i-1},
    h2 = u_{i+1} - u_i, the three-point formula for unequal spacing

        Q_i = 2 [h2 y_{i-1} - (h1 + h2) y_i + h1 y_{i+1}] / [h1 h2 (h1 + h2)]

    is exact for a parabola, and its error is (h2 - h1) y'''/3 + O(h^2) (second order
    on a uniform or smoothly varying grid). Points with non-finite or non-positive
    gamma0 or G are dropped; duplicate gamma0 are merged (mean of ln G). ``smooth = k
    > 0`` applies a centred moving average of ln G over 2k + 1 points before
    differencing -- light smoothing of noisy data, off by default. Only full windows
    are used (the k points at each end get no smoothed value, so no Q either): a
    window shrunk at the ends would shift ln G by a different amount there and
    create spurious curvature. On a uniform grid it leaves the Q of a parabola
    unchanged. ``min_log_step`` thins the grid first (:func:`thin_log_grid`). Returns
    (gamma0 at the interior points, Q); empty arrays for < 3 (smoothed) points.
    """
    g0 = np.asarray(gamma0, dtype=float).ravel()
    G = np.asarray(G, dtype=float).ravel()
    if g0.shape != G.shape:
        raise JamshearError(f"Q_curve: gamma0 has {g0.size} points but G has {G.size}")
    x, y, _v = _log_grid(g0, G, None, min_log_step)
    u = np.log(x)
    if u.size < 3:
        return np.empty(0), np.empty(0)
    k = int(smooth)
    if k > 0:
        if u.size < 2 * k + 3:
            return np.empty(0), np.empty(0)
        kern = np.ones(2 * k + 1) / (2 * k + 1)
        y = np.convolve(y, kern, mode="valid")
        u, x = u[k:-k], x[k:-k]
    h1 = u[1:-1] - u[:-2]
    h2 = u[2:] - u[1:-1]
    q = 2.0 * (h2 * y[:-2] - (h1 + h2) * y[1:-1] + h1 * y[2:]) / (h1 * h2 * (h1 + h2))
    return x[1:-1], q


def Q_peak(
    gamma0: Sequence[float] | np.ndarray,
    G: Sequence[float] | np.ndarray,
    gamma0_min: float | None = None,
    gamma0_max: float | None = None,
    smooth: int = 0,
    min_log_step: float = 0.0,
) -> tuple[float, float]:
    """Q_peak: the maximum of Q (Eq. B1) over gamma0 in [gamma0_min, gamma0_max].

    App. B / Fig. 13: Q has its peak above gamma0 = 1e-4 at phi = 0.845, and
    Q_peak > 0 signals an inflection point, i.e. a second plateau. The bounds select
    where to look (None: all interior points of the curve); ``smooth`` and
    ``min_log_step`` are passed to :func:`Q_curve`. Returns (Q_peak, gamma0 at the
    peak), (NaN, NaN) if no interior point lies in the range.
    """
    x, q = Q_curve(gamma0, G, smooth=smooth, min_log_step=min_log_step)
    m = np.isfinite(q)
    if gamma0_min is not None:
        m &= x >= gamma0_min * (1 - REL_TOL)
    if gamma0_max is not None:
        m &= x <= gamma0_max * (1 + REL_TOL)
    if not m.any():
        return float("nan"), float("nan")
    i = np.flatnonzero(m)[np.argmax(q[m])]
    return float(q[i]), float(x[i])


def crossing_mu(mu: Sequence[float] | np.ndarray, Q_peak: Sequence[float] | np.ndarray) -> float:
    """The friction where Q_peak(mu) changes sign (Fig. 14), by log-linear interpolation.

    Points with mu > 0 and finite Q_peak are sorted by mu; the first adjacent pair
    (from small mu) with a sign change gives ln mu* = ln mu_i - Q_i (ln mu_{i+1} -
    ln mu_i) / (Q_{i+1} - Q_i), i.e. Q is taken linear in ln mu between them. A point
    with Q exactly 0 is itself the crossing. The paper finds Q_peak > 0 at small mu and
    < 0 above mu ~ 0.004 (phi = 0.845) and ~ 0.009 (phi = 0.870). NaN if no sign
    change.
    """
    m_ = np.asarray(mu, dtype=float).ravel()
    q = np.asarray(Q_peak, dtype=float).ravel()
    if m_.shape != q.shape:
        raise JamshearError(f"crossing_mu: mu has {m_.size} points but Q_peak has {q.size}")
    ok = np.isfinite(m_) & (m_ > 0) & np.isfinite(q)
    m_, q = m_[ok], q[ok]
    order = np.argsort(m_, kind="stable")
    m_, q = m_[order], q[order]
    lm = np.log(m_)
    for i in range(q.size):
        if q[i] == 0.0:
            return float(m_[i])
        if i + 1 < q.size and q[i] * q[i + 1] < 0:
            t = -q[i] / (q[i + 1] - q[i])
            return float(np.exp(lm[i] + t * (lm[i + 1] - lm[i])))
    return float("nan")


def Q_curve_err(
    gamma0: Sequence[float] | np.ndarray,
    G: Sequence[float] | np.ndarray,
    G_noise: Sequence[float] | np.ndarray | None,
    smooth: int = 0,
    min_log_step: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`Q_curve` with the error of each Q propagated from G's noise.

    Q is linear in y = ln G (the three-point operator, after the optional moving
    average), Q = L y, so with independent errors sigma_y = noise / G the error is
    sqrt((L * L) sigma_y^2). Duplicate gamma0 are merged as in :func:`Q_curve` (their
    sigma_y combined as for a mean) and the grid thinned by ``min_log_step`` as there.
    A NaN noise gives a NaN error. Returns (gamma0,
    Q, Q_err) at the interior points.
    """
    g0 = np.asarray(gamma0, dtype=float).ravel()
    G = np.asarray(G, dtype=float).ravel()
    nz = np.full(G.size, np.nan) if G_noise is None else np.asarray(G_noise, dtype=float).ravel()
    if g0.shape != G.shape or nz.shape != G.shape:
        raise JamshearError(f"Q_curve_err: gamma0, G, G_noise sizes {g0.size}, {G.size}, {nz.size}")
    x, y, v = _log_grid(g0, G, nz, min_log_step)
    n, k = x.size, int(smooth)
    if n < 3 or (k > 0 and n < 2 * k + 3):
        return np.empty(0), np.empty(0), np.empty(0)
    S = np.eye(n)
    if k > 0:
        S = np.array(
            [
                np.r_[np.zeros(i), np.ones(2 * k + 1), np.zeros(n - 2 * k - 1 - i)]
                for i in range(n - 2 * k)
            ]
        ) / (2 * k + 1)
        x = x[k:-k]
    u = np.log(x)
    h1, h2 = u[1:-1] - u[:-2], u[2:] - u[1:-1]
    m = u.size
    D = np.zeros((m - 2, m))
    r = np.arange(m - 2)
    den = h1 * h2 * (h1 + h2)
    D[r, r], D[r, r + 1], D[r, r + 2] = 2 * h2 / den, -2 * (h1 + h2) / den, 2 * h1 / den
    L = D @ S
    return x[1:-1], L @ y, np.sqrt((L * L) @ v)


def _mean_curve(d: pd.DataFrame) -> pd.DataFrame:
    """The seed mean G(gamma0) of one (mu, phi) with the noise of the mean.

    Only at the gamma0 every seed has (:func:`common_gamma0`).
    """
    d = d[common_gamma0(d["gamma0"].to_numpy(), d["seed"].to_numpy())]
    g = d.groupby("gamma0", as_index=False)
    out = g["G_storage"].mean()
    nz = g["G_storage_noise"].agg(lambda s: float(np.sqrt(np.sum(np.asarray(s) ** 2))) / len(s))
    out["G_storage_noise"] = nz["G_storage_noise"].to_numpy()
    return out


def q_window(
    gamma0: np.ndarray, G: np.ndarray, G_noise: np.ndarray, st: dict[str, Any]
) -> tuple[float | None, float | None, float | None]:
    """(gamma0_min, gamma0_max, gamma_c) of the Q_peak search on one curve.

    With ``Q_window`` = w set, the window follows the crossover: gamma0 in [gamma_c / w,
    gamma_c w], gamma_c where G/G_lin of that curve crosses 1/2
    (:func:`~jamshear.analysis.scaling_free.half_crossing`, G_lin by the ``glin_*``
    rule); gamma_c ~ mu^b1 moves by decades with mu, which a fixed window does not
    follow. Without w or a crossing: gamma0 >= ``Q_gamma0_min`` as before.
    """
    w = st.get("Q_window")
    if w is not None:
        gl, _ = g_lin(gamma0, G, G_noise, **g_lin_rule(st))
        if math.isfinite(gl) and gl > 0:
            gc = half_crossing(gamma0, np.asarray(G, dtype=float) / gl)
            if math.isfinite(gc):
                return gc / float(w), gc * float(w), gc
    return st["Q_gamma0_min"], None, None


def _windowed_q(
    g: np.ndarray, G: np.ndarray, nz: np.ndarray, lo: float | None, hi: float | None,
    st: dict[str, Any],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """(gamma0, Q, Q error, mask of the finite Q in [lo, hi]) of one curve by the
    ``Q_smooth``, ``Q_min_log_step`` rule."""
    x, q, qe = Q_curve_err(
        g, G, nz, smooth=int(st["Q_smooth"]), min_log_step=float(st["Q_min_log_step"])
    )
    m = np.isfinite(q)
    if lo is not None:
        m &= x >= lo * (1 - REL_TOL)
    if hi is not None:
        m &= x <= hi * (1 + REL_TOL)
    return x, q, qe, m


def _peak_err(
    g: np.ndarray,
    G: np.ndarray,
    nz: np.ndarray,
    lo: float | None,
    hi: float | None,
    st: dict[str, Any],
) -> tuple[float, float, float]:
    """(Q_peak, gamma0 at the peak, its error from G's noise) in [lo, hi]."""
    x, q, qe, m = _windowed_q(g, G, nz, lo, hi, st)
    if not m.any():
        return float("nan"), float("nan"), float("nan")
    i = np.flatnonzero(m)[np.argmax(q[m])]
    return float(q[i]), float(x[i]), float(qe[i])


#: how far above 0, in its noise error, a curve's Q_peak must lie to count as a second
#: plateau (:func:`second_plateau_onset`): Q_peak is the largest of the ~10 Q in its
#: window, so noise alone lifts it above 1 error often (2 of 54 noisy E1 curves in
#: tests/analysis/test_second_plateau.py); 3 errors keep that below ~1 % per curve
Q_SIGNIFICANCE = 3.0


def second_plateau_onset(
    gamma0: np.ndarray, G: np.ndarray, G_noise: np.ndarray, st: dict[str, Any]
) -> dict[str, float]:
    """Whether one G(gamma0) curve has a second plateau, and where its region begins.

    App. B: Q_peak > 0 in the window of :func:`q_window` is an inflection point of ln G
    against ln gamma0, the sign of a second plateau. ``Q_peak``, its ``gamma0`` and
    its error ``Q_err`` (G's noise) as in :func:`q_blocks`; ``gamma_c`` of the window;
    ``onset``: with Q_peak > :data:`Q_SIGNIFICANCE` x Q_err, the smallest gamma0 of the
    run of consecutive points with Q > 0 that holds the peak (the first inflection:
    where ln G turns from concave, the knee past the linear plateau, to convex, the
    bend into the second plateau), else NaN. The paper applies Eq. 17 nowhere in
    that region."""
    lo, hi, gc = q_window(gamma0, G, G_noise, st)
    x, q, qe, m = _windowed_q(gamma0, G, G_noise, lo, hi, st)
    out = {"Q_peak": math.nan, "gamma0": math.nan, "Q_err": math.nan, "onset": math.nan}
    out["gamma_c"] = math.nan if gc is None else float(gc)
    if not m.any():
        return out
    i = int(np.flatnonzero(m)[np.argmax(q[m])])
    out.update(Q_peak=float(q[i]), gamma0=float(x[i]), Q_err=float(qe[i]))
    if q[i] > Q_SIGNIFICANCE * (qe[i] if math.isfinite(qe[i]) else 0.0):
        j = i
        while j > 0 and m[j - 1] and q[j - 1] > 0:
            j -= 1
        out["onset"] = float(x[j])
    return out


def q_blocks(
    runs: pd.DataFrame, st: dict[str, Any]
) -> tuple[dict[str, Any], dict[str, Any], list[str]]:
    """exponents.json["Q_peak"] and ["crossing_mu"] for each phi of ``Q_phis`` (Fig. 14).

    ``runs``: a reduced runs frame; ``st``: an ``analysis_settings`` dict (Q_phis,
    noise_factor, Q_gamma0_min, Q_window, Q_smooth, Q_min_log_step, glin_*). Per phi and
    mu, on the reliable points: the window of :func:`q_window` (from the seed-mean curve,
    at the gamma0 every seed has), Q_peak of the seed-mean G(gamma0) curve in it
    (``value``) with ``stderr`` propagated from G's noise (:func:`Q_curve_err`), and the
    interval over the per-seed Q_peak (each seed's curve in the same window). Q_peak
    does not depend on phi_c (fixed phi), so there is no phi_c shift. crossing_mu per
    phi: the sign change of Q_peak(mu) (value), with the interval between the crossings
    of the lower and of the upper ends of the Q_peak intervals (null where either does
    not cross inside the mu range). Returns the two blocks and notes for ``reasons``
    (phis without runs).
    """
    qp: dict[str, Any] = {}
    cross: dict[str, Any] = {}
    notes: list[str] = []
    paper = RESULTS["crossing_mu"]
    for phi in st["Q_phis"] or []:
        pk = canon(phi)
        d = runs[close(runs["phi"].to_numpy(), float(phi))] if len(runs) else runs
        if len(d):
            d = d[
                reliable(
                    d["G_storage"].to_numpy(), d["G_storage_noise"].to_numpy(), st["noise_factor"]
                )
            ]
        per_mu: dict[str, Any] = {}
        mus, peaks, lows, highs, ks = [], [], [], [], []
        for mu, dm in d.groupby("mu", sort=True) if len(d) else []:
            curve = _mean_curve(dm)
            cg, cG, cn = (
                curve[c].to_numpy(dtype=float) for c in ("gamma0", "G_storage", "G_storage_noise")
            )
            lo, hi, gc = q_window(cg, cG, cn, st)
            q, g, qe = _peak_err(cg, cG, cn, lo, hi, st)
            if not math.isfinite(q):
                per_mu[canon(mu)] = {
                    **interval_block(
                        None,
                        reason="fewer than 3 reliable gamma0 points, or no "
                        "interior point in the Q window",
                    ),
                    "gamma0": None,
                    "gamma_c": gc,
                    "window": [lo, hi],
                    "n_points": int(len(curve)),
                }
                continue
            seeds = [
                _peak_err(
                    *(
                        ds_.sort_values("gamma0")[c].to_numpy(dtype=float)
                        for c in ("gamma0", "G_storage", "G_storage_noise")
                    ),
                    lo,
                    hi,
                    st,
                )[0]
                for _, ds_ in dm.groupby("seed", sort=True)
            ]
            iv = samples_interval(q, seeds)
            per_mu[canon(mu)] = {
                **interval_block(q, qe, iv, n_points=int(len(curve))),
                "gamma0": g,
                "gamma_c": gc,
                "window": [lo, hi],
                "n_seeds": int(np.isfinite(seeds).sum()),
            }
            mus.append(float(mu))
            peaks.append(q)
            lows.append(iv["low"] if iv else math.nan)
            highs.append(iv["high"] if iv else math.nan)
            ks.append(iv["n_samples"] if iv else 0)
        if not per_mu:
            notes.append(f"Q_peak at phi={pk}: no runs at this phi")
            qp[pk] = None
        else:
            qp[pk] = per_mu
        cm = crossing_mu(mus, peaks) if mus else float("nan")
        civ, creason = None, None
        if math.isfinite(cm):
            ends = sorted(crossing_mu(mus, e) for e in (lows, highs))
            if all(math.isfinite(e) for e in ends) and all(np.isfinite(lows)):
                civ = {
                    "low": ends[0],
                    "high": ends[1],
                    "level": LEVEL,
                    "method": "crossings-of-Q_peak-interval-ends",
                    "n_samples": int(min(ks)),
                    "phi_c_shift": None,
                }
            else:
                creason = (
                    "the Q_peak intervals do not change sign inside the mu range at both "
                    "ends (mu* not bracketed at this resolution), or a mu has no interval"
                )
        entry: dict[str, Any] = {
            **interval_block(cm, None, civ, n_points=len(mus), reason=creason),
            "paper": paper.get(pk),
        }
        if not math.isfinite(cm):
            entry["reason"] = (
                f"no runs at phi={pk}"
                if not per_mu
                else "Q_peak does not change sign over the mu > 0 available"
            )
        cross[pk] = entry
    return qp, cross, notes
