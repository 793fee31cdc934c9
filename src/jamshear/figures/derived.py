"""Quantities the figures derive from the data with the analysis' own functions.

* :func:`offsets` -- phi - phi_c per run; :func:`sel_offset` -- the runs at one offset;
* :func:`glin_lookup` -- G_lin per (mu, phi, seed) via :func:`jamshear.analysis.g_lin_table`;
* :func:`q_curve` -- Q of Eq. (B1) on a gamma0 grid via :func:`jamshear.analysis.Q_curve`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from jamshear.analysis import Q_curve, g_lin_rule, g_lin_table
from jamshear.naming import canon, close, row_dim

from .inputs import AnalysisData, settings
from .select import n_rows

#: tolerance of a computed phi - phi_c against a requested offset: relative and absolute
#: (phi_c carries ~1e-9 of round-off, an offset may be as small as 1e-4)
OFFSET_RTOL = 1e-6
OFFSET_ATOL = 1e-9


def offsets(sub: Any, analysis: AnalysisData) -> np.ndarray:
    """phi - phi_c per run: the run's phi_offset if finite, else phi - phi_c(mu, seed)."""
    if sub is None or n_rows(sub) == 0:
        return np.array([])
    n = n_rows(sub)
    off = (
        np.asarray(sub["phi_offset"].values, dtype=float)
        if "phi_offset" in sub.variables
        else np.full(n, np.nan)
    )
    mu = np.asarray(sub["mu"].values, dtype=float)
    phi = np.asarray(sub["phi"].values, dtype=float)
    seed = np.asarray(sub["seed"].values) if "seed" in sub.variables else np.full(n, -1)
    out = off.copy()
    for i in range(n):
        if not np.isfinite(out[i]):
            out[i] = phi[i] - analysis.phi_c(mu[i], int(seed[i]))
    return out


def offset_match(o: np.ndarray, off: float) -> np.ndarray:
    """Which of the offsets ``o`` equal ``off`` (:data:`OFFSET_RTOL`, :data:`OFFSET_ATOL`)."""
    off = float(off)
    return np.abs(np.asarray(o, dtype=float) - off) <= OFFSET_RTOL * abs(off) + OFFSET_ATOL


def sel_offset(sub: Any, analysis: AnalysisData, off: float) -> Any:
    """Runs of ``sub`` whose phi - phi_c is ``off`` (see :func:`offset_match`)."""
    o = offsets(sub, analysis)
    if o.size == 0:
        return sub
    return sub.isel({row_dim(sub): np.flatnonzero(offset_match(o, off))})


def glin_lookup(ds: Any, analysis: AnalysisData, cfg: dict) -> dict[tuple[str, str, int], tuple]:
    """G_lin per (canon(mu), canon(phi), seed) -> (G_lin, G_lin_err, dphi, Z).

    :func:`jamshear.analysis.g_lin_table` with the settings of ``config['analysis']``:
    the same rule as the analysis step. Cached per dataset and settings on ``analysis``.
    """
    if ds is None or n_rows(ds) == 0:
        return {}
    st = settings(cfg)
    key = (id(ds), repr(sorted((k, repr(v)) for k, v in st.items())))
    if key in analysis.glin_cache:
        return analysis.glin_cache[key]
    out: dict[tuple[str, str, int], tuple] = {}
    tab = g_lin_table(ds, analysis.phi_c_df, **g_lin_rule(st))
    for r in tab.itertuples(index=False):
        out[(canon(r.mu), canon(r.phi), int(r.seed))] = (
            float(r.G_lin),
            float(r.G_lin_err),
            float(r.dphi),
            float(r.Z),
        )
    analysis.glin_cache[key] = out
    return out


def q_curve(gamma0: np.ndarray, G: np.ndarray, cfg: dict | None = None) -> np.ndarray:
    """Q = d^2 ln G / d (ln gamma0)^2 (Eq. B1) on the grid ``gamma0`` (NaN at the ends).

    :func:`jamshear.analysis.Q_curve` (interior points) mapped back onto the grid, with
    the configured ``Q_smooth`` and ``Q_min_log_step`` (thinned points get NaN).
    """
    gamma0 = np.asarray(gamma0, dtype=float)
    G = np.asarray(G, dtype=float)
    q = np.full(gamma0.shape, np.nan)
    st = settings(cfg or {})
    xq, qq = Q_curve(
        gamma0, G, smooth=int(st["Q_smooth"]), min_log_step=float(st["Q_min_log_step"])
    )
    for xv, qv in zip(np.asarray(xq), np.asarray(qq), strict=True):
        q[close(gamma0, xv)] = qv
    return q
