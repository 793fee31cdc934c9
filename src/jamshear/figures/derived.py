"""Quantities the figures derive from the data with the analysis' own functions.

* :func:`offsets` -- phi - phi_c per run; :func:`sel_offset` -- the runs at one nominal
  offset (:func:`jamshear.analysis.offsets.offset_match`; :func:`offset_tolerance`: how
  far a snapped run may lie);
* :func:`glin_lookup` -- G_lin per (mu, phi, seed) via :func:`jamshear.analysis.g_lin_table`;
* :func:`q_curve` -- Q of Eq. (B1) on a gamma0 grid via :func:`jamshear.analysis.Q_curve`;
* :func:`complex_modulus` -- |G*| and the phase angle per run, :func:`delta_z` -- Z - Z_iso
  (App. A's open question, Tighe's G* ~ omega^(1/2) for omega tau > dZ^2: Fig. 18 and
  the report's claim ``appA_gstar_sqrt``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from jamshear.analysis import Q_curve, g_lin_rule, g_lin_table
from jamshear.analysis.offsets import offset_match
from jamshear.naming import canon, close, row_dim
from jamshear.paper import RESULTS
from jamshear.pipeline.sweep import snap_tolerance

from .inputs import AnalysisData, settings
from .select import n_rows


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


def offset_tolerance(cfg: dict, mu: float) -> float:
    """How far a run of a phi_offset block may lie from its nominal offset, for ``mu``.

    A run's phi is the saved state nearest phi_c + offset
    (:func:`jamshear.pipeline.sweep.snap_phi`): off the 1e-4 states of the phi_c windows
    it lies up to half the 1e-3 step away (phi_c + 0.03 -> phi - phi_c = 0.0305).
    :func:`jamshear.pipeline.sweep.snap_tolerance` of the figure's whole config
    (``cfg['_global']``, a loaded config); 0 (exact matches only) without one.
    """
    glob = cfg.get("_global") or {}
    comp = glob.get("compression")
    if not isinstance(comp, dict) or "overrides" not in comp or "phi_c" not in glob:
        return 0.0
    return snap_tolerance(glob, float(mu))


def sel_offset(sub: Any, analysis: AnalysisData, off: float, tol: float = 0.0) -> Any:
    """Runs of ``sub`` whose phi - phi_c is the nominal ``off`` (:func:`offset_match`)."""
    o = offsets(sub, analysis)
    if o.size == 0:
        return sub
    seed = np.asarray(sub["seed"].values) if "seed" in sub.variables else None
    return sub.isel({row_dim(sub): np.flatnonzero(offset_match(o, off, seed, tol))})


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


#: the data variables :func:`complex_modulus` adds: |G*| and the phase angle in degrees,
#: each with its noise estimate (the open-symbol rule of :mod:`.plot`)
G_STAR, G_STAR_NOISE = "G_star", "G_star_noise"
PHASE, PHASE_NOISE = "phase_deg", "phase_deg_noise"


def complex_modulus(sub: Any) -> Any:
    """``sub`` with |G*| = hypot(G, G'') and the phase angle delta = atan(G''/G) per run.

    Added as the variables :data:`G_STAR`, :data:`PHASE` (degrees) and their noise,
    propagated from ``G_storage_noise`` and ``G_loss_noise`` to first order
    (d|G*| = (G dG + G'' dG'') / |G*|, d delta = (G dG'' - G'' dG) / |G*|^2), so that
    the seed means of :func:`.select.aggregate` and the open-symbol rule apply to them as
    to G. Without ``G_storage``/``G_loss`` (or no rows) ``sub`` is returned unchanged.
    """
    if sub is None or n_rows(sub) == 0 or not {"G_storage", "G_loss"} <= set(sub.variables):
        return sub

    def col(name: str) -> np.ndarray:
        if name not in sub.variables:
            return np.full(n_rows(sub), np.nan)
        return np.asarray(sub[name].values, dtype=float)

    g, gl = col("G_storage"), col("G_loss")
    ng, ngl = col("G_storage_noise"), col("G_loss_noise")
    mod = np.hypot(g, gl)
    with np.errstate(divide="ignore", invalid="ignore"):
        mod_noise = np.hypot(g * ng, gl * ngl) / mod
        phase_noise = np.degrees(np.hypot(g * ngl, gl * ng) / mod**2)
    dim = row_dim(sub)
    return sub.assign(
        {
            G_STAR: (dim, mod),
            G_STAR_NOISE: (dim, mod_noise),
            PHASE: (dim, np.degrees(np.arctan2(gl, g))),
            PHASE_NOISE: (dim, phase_noise),
        }
    )


def delta_z(sub: Any) -> float:
    """dZ = Z - Z_iso: the mean measured Z of ``sub``'s runs (dataset variable ``Z``,
    rattlers removed) minus Z_iso = 3 (:data:`jamshear.paper.RESULTS`); NaN without Z.

    Tighe's G* ~ omega^(1/2) needs omega tau > dZ^2 (App. A; tau = 1 in code units).
    """
    if sub is None or n_rows(sub) == 0 or "Z" not in sub.variables:
        return math.nan
    z = np.asarray(sub["Z"].values, dtype=float)
    z = z[np.isfinite(z)]
    return float(np.mean(z)) - float(RESULTS["Z_iso"]) if z.size else math.nan
