"""Q = d^2 ln G / d(ln gamma0)^2 (Eq. B1), its peak and the friction where it changes sign.

* :func:`Q_curve` -- Q at the interior points of one G(gamma0) curve;
* :func:`Q_peak` -- the maximum of Q in a gamma0 window (App. B, Fig. 13);
* :func:`crossing_mu` -- the mu at which Q_peak(mu) changes sign (Fig. 14);
* :func:`q_blocks` -- the ``Q_peak`` and ``crossing_mu`` blocks of ``exponents.json``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from jamshear.analysis.frame import reliable
from jamshear.errors import JamshearError
from jamshear.naming import REL_TOL, canon, close
from jamshear.paper import RESULTS

__all__ = ["Q_curve", "Q_peak", "crossing_mu", "q_blocks"]


def Q_curve(
    gamma0: Sequence[float] | np.ndarray,
    G: Sequence[float] | np.ndarray,
    smooth: int = 0,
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
    unchanged. Returns (gamma0 at the interior points, Q); empty arrays for < 3
    (smoothed) points.
    """
    g0 = np.asarray(gamma0, dtype=float).ravel()
    G = np.asarray(G, dtype=float).ravel()
    if g0.shape != G.shape:
        raise JamshearError(f"Q_curve: gamma0 has {g0.size} points but G has {G.size}")
    ok = np.isfinite(g0) & (g0 > 0) & np.isfinite(G) & (G > 0)
    x, y = g0[ok], np.log(G[ok])
    if x.size:
        x, inv = np.unique(x, return_inverse=True)
        y = np.bincount(inv, weights=y) / np.bincount(inv)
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
) -> tuple[float, float]:
    """Q_peak: the maximum of Q (Eq. B1) over gamma0 in [gamma0_min, gamma0_max].

    App. B / Fig. 13: Q has its peak above gamma0 = 1e-4 at phi = 0.845, and
    Q_peak > 0 signals an inflection point, i.e. a second plateau. The bounds select
    where to look (None: all interior points of the curve); ``smooth`` is passed to
    :func:`Q_curve`. Returns (Q_peak, gamma0 at the peak), (NaN, NaN) if no interior
    point lies in the range.
    """
    x, q = Q_curve(gamma0, G, smooth=smooth)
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


def q_blocks(
    runs: pd.DataFrame, st: dict[str, Any]
) -> tuple[dict[str, Any], dict[str, Any], list[str]]:
    """exponents.json["Q_peak"] and ["crossing_mu"] for each phi of ``Q_phis`` (Fig. 14).

    ``runs``: a reduced runs frame; ``st``: an ``analysis_settings`` dict (Q_phis,
    noise_factor, Q_gamma0_min, Q_smooth). Per phi and mu: Q_peak of the seed-mean
    G(gamma0) curve of the reliable points, then crossing_mu over mu. Returns the two
    blocks and notes for ``reasons`` (phis without runs).
    """
    qp: dict[str, Any] = {}
    cross: dict[str, Any] = {}
    notes: list[str] = []
    paper = RESULTS["crossing_mu"]
    for phi in st["Q_phis"] or []:
        pk = canon(phi)
        d = runs[close(runs["phi"].to_numpy(), float(phi))] if len(runs) else runs
        d = (
            d[
                reliable(
                    d["G_storage"].to_numpy(), d["G_storage_noise"].to_numpy(), st["noise_factor"]
                )
            ]
            if len(d)
            else d
        )
        per_mu: dict[str, Any] = {}
        mus, peaks = [], []
        for mu, dm in d.groupby("mu", sort=True) if len(d) else []:
            # mean over seeds at each gamma0, then Q of the mean curve
            curve = dm.groupby("gamma0", as_index=False)["G_storage"].mean()
            q, g = Q_peak(
                curve["gamma0"],
                curve["G_storage"],
                gamma0_min=st["Q_gamma0_min"],
                smooth=int(st["Q_smooth"]),
            )
            if math.isfinite(q):
                per_mu[canon(mu)] = {"value": q, "gamma0": g, "n_points": int(len(curve))}
                mus.append(float(mu))
                peaks.append(q)
            else:
                per_mu[canon(mu)] = {
                    "value": None,
                    "gamma0": None,
                    "n_points": int(len(curve)),
                    "reason": "fewer than 3 reliable gamma0 points, or no "
                    "interior point above Q_gamma0_min",
                }
        if not per_mu:
            notes.append(f"Q_peak at phi={pk}: no runs at this phi")
            qp[pk] = None
        else:
            qp[pk] = per_mu
        cm = crossing_mu(mus, peaks) if mus else float("nan")
        entry: dict[str, Any] = {"value": cm, "paper": paper.get(pk), "reason": None}
        if not math.isfinite(cm):
            entry["reason"] = (
                f"no runs at phi={pk}"
                if not per_mu
                else "Q_peak does not change sign over the mu > 0 available"
            )
        cross[pk] = entry
    return qp, cross, notes
