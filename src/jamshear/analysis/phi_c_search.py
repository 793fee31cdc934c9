"""Coarse-to-fine search for the jamming point phi_c(mu, seed) (App. D, to the fine step).

App. D resolves phi_c to dphi = 1e-4; running G(gamma0 = 1e-7) on every 1e-4 state of
a wide window costs one shear run per state. The search does it in two passes of the
pipeline (``phi_c.refine``, docs/pipeline.md):

1. **coarse**: the criterion of :func:`jamshear.analysis.phi_c.find_phi_c` (G above
   G_th and above its noise, ``persist`` following points too) on the coarse scan
   gives ``phi_hi``; the coarse point below it, ``phi_lo``, failed the test. The jump
   lies in the bracket (phi_lo, phi_hi] (:func:`coarse_bracket`).
2. **fine**: a bisection of the bracket on the fine states, one job per (mu, seed)
   (:mod:`jamshear.analysis.phi_c_bisect`, run by ``jamshear phi-c-bisect``); the
   same criterion on the union of the coarse and the fine points gives phi_c resolved
   to the fine step (:func:`refine_one`).

This equals a brute-force scan at the fine step whenever G is monotonic in phi outside
the bracket and the bisection's persistence checks find no dip inside it (a dip it finds
is followed; one it never runs cannot be seen). How often that assumption is strained is
reported: the number of upward threshold crossings ``n_crossings`` in the refined region (1 for a
clean step) and a flag ``ambiguous`` (n_crossings != 1, or an open bracket: the coarse
phi_c is the first scan point, so the jump may lie below the window).

:func:`refined_table` builds the phi_c.csv frame: the columns of
:data:`jamshear.analysis.phi_c.PHI_C_COLUMNS` first (per seed ``phi_c_err`` = half the
gap to the highest point below phi_c: half the fine step where the bisection closed on
it; per-mu ``seed = mean`` rows: mean and standard error over
seeds, as :func:`jamshear.analysis.phi_c.phi_c_table`), then :data:`SEARCH_COLUMNS`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from jamshear.analysis.frame import reduce_runs
from jamshear.analysis.phi_c import (
    PHI_C_COLUMNS,
    empty_phi_c_frame,
    find_phi_c,
    mean_row,
    scan_frame,
)
from jamshear.naming import canon_float, close

__all__ = [
    "SEARCH_COLUMNS",
    "coarse_bracket",
    "passes",
    "refine_one",
    "refined_table",
]

#: the columns the coarse-to-fine search adds to phi_c.csv (after PHI_C_COLUMNS)
SEARCH_COLUMNS = ("phi_c_coarse", "phi_lo", "n_fine", "n_crossings", "ambiguous")

#: tolerance of phi comparisons (phis are canonical floats, 10 significant digits)
_TOL = 1e-9


def coarse_bracket(coarse_phis: Sequence[float], phi_c_coarse: float) -> tuple[float, float]:
    """(phi_lo, phi_hi): the coarse phi below the coarse phi_c, and the coarse phi_c.

    phi_lo is NaN if phi_c_coarse is the first scan point (an open bracket) and both are
    NaN if the coarse scan never jammed.
    """
    if not math.isfinite(phi_c_coarse):
        return (math.nan, math.nan)
    below = [p for p in coarse_phis if p < phi_c_coarse - _TOL]
    return (max(below) if below else math.nan, float(phi_c_coarse))


def passes(
    phi: Sequence[float] | np.ndarray,
    G: Sequence[float] | np.ndarray,
    G_noise: Sequence[float] | np.ndarray | None,
    G_th: float,
    noise_factor: float,
) -> np.ndarray:
    """Per point: does it pass the threshold test of :func:`find_phi_c` on its own?

    (find_phi_c with persist = 0 on the single point, so the test has one home.)
    """
    noise = [None] * len(G) if G_noise is None else list(G_noise)
    return np.array(
        [
            math.isfinite(find_phi_c([p], [g], None if n is None else [n], G_th, noise_factor, 0))
            for p, g, n in zip(phi, G, noise, strict=True)
        ],
        dtype=bool,
    )


def refine_one(
    phi: Sequence[float] | np.ndarray,
    G: Sequence[float] | np.ndarray,
    G_noise: Sequence[float] | np.ndarray | None,
    coarse_phis: Sequence[float],
    step: float,
    G_th: float = 1e-3,
    noise_factor: float = 3.0,
    persist: int = 1,
) -> dict[str, Any]:
    """phi_c of one (mu, seed) from its coarse and fine points (``phi``, ``G``, noise).

    ``coarse_phis``: the phis of the coarse scan (a subset of ``phi``). Returns
    ``phi_c`` (the criterion of :func:`find_phi_c` on all points), ``phi_c_coarse`` (on
    the coarse points only), ``phi_lo`` (the bracket's lower end), ``n_fine`` (points
    inside the refined region (phi_lo, max(phi_hi + persist step, the last fine
    point)]), ``n_crossings`` (upward
    threshold crossings along that region, the point phi_lo counted as failing) and
    ``ambiguous`` (n_crossings != 1, an open bracket, no coarse phi_c, or a phi_c above
    the refined region) and ``gap_below`` (phi_c minus the highest point below it: the
    fine step where the bisection closed on it).
    """
    phi = np.asarray(phi, dtype=float)
    G = np.asarray(G, dtype=float)
    noise = None if G_noise is None else np.asarray(G_noise, dtype=float)
    coarse = np.array([any(abs(p - c) <= _TOL for c in coarse_phis) for p in phi], dtype=bool)
    pc_coarse = find_phi_c(
        phi[coarse],
        G[coarse],
        None if noise is None else noise[coarse],
        G_th,
        noise_factor,
        persist,
    )
    lo, hi = coarse_bracket(sorted(phi[coarse]), pc_coarse)
    pc = find_phi_c(phi, G, noise, G_th, noise_factor, persist)
    out: dict[str, Any] = {
        "phi_c": pc,
        "phi_c_coarse": pc_coarse,
        "phi_lo": lo,
        "n_fine": 0,
        "n_crossings": 0,
        "ambiguous": True,
        "gap_below": math.nan,
    }
    if not math.isfinite(hi):
        return out
    start = lo if math.isfinite(lo) else -math.inf
    # the refined region: the bracket, persist fine steps above it and any fine point
    # beyond (a bisection that went on above a failing neighbour)
    fine_top = float(np.max(phi[~coarse])) if np.any(~coarse) else -math.inf
    stop = max(hi + persist * step, fine_top)
    region = (phi > start + _TOL) & (phi <= stop + _TOL)
    order = np.argsort(phi[region], kind="stable")
    ok = passes(
        phi[region][order],
        G[region][order],
        None if noise is None else noise[region][order],
        G_th,
        noise_factor,
    )
    prev = np.concatenate([[False], ok[:-1]])
    n_cross = int(np.sum(ok & ~prev))
    out["n_fine"] = int(region.sum())
    out["n_crossings"] = n_cross
    # an answer above the refined region was not bracketed by fine points (the
    # bisection's persistence check failed and nothing above it was run again)
    outside = math.isfinite(pc) and pc > stop + _TOL
    out["ambiguous"] = bool(n_cross != 1 or not math.isfinite(lo) or outside)
    below = phi[phi < pc - _TOL] if math.isfinite(pc) else phi[:0]
    out["gap_below"] = float(pc - below.max()) if below.size else math.nan
    return out


def refined_table(
    coarse_ds: Any,
    fine_ds: Any,
    step: float,
    gamma0: float = 1e-7,
    G_th: float = 1e-3,
    noise_factor: float = 3.0,
    persist: int = 1,
) -> pd.DataFrame:
    """The phi_c.csv frame of the coarse-to-fine search.

    ``coarse_ds``: the coarse scan (results/dataset_scan.nc); ``fine_ds``: the fine runs
    (results/dataset_scan_fine.nc, or None); ``step``: the fine step. Per (mu, seed) of
    the coarse scan one row of :func:`refine_one` on its coarse and fine points, where a
    fine run of a coarse state (the bisection's recheck with ``phi_c.T_start``) replaces
    the scan's run of it (so ``phi_c_coarse`` and ``phi_lo`` are those of the coarse
    grid after the recheck), with ``phi_c_err`` = half the gap from phi_c to the highest
    point below it (``step / 2`` where the bisection closed on phi_c; NaN
    where phi_c was not found or the bracket is open); then per mu a ``seed = "mean"``
    row with the mean and standard error (ddof 1) of the seeds' phi_c, ``n_crossings``
    summed and ``ambiguous`` = the number of ambiguous seeds. Columns: PHI_C_COLUMNS,
    then SEARCH_COLUMNS.
    """
    cdf = scan_frame(coarse_ds, gamma0)
    fdf = scan_frame(fine_ds, gamma0) if fine_ds is not None else cdf.iloc[0:0]
    cols = list(PHI_C_COLUMNS) + list(SEARCH_COLUMNS)
    if cdf.empty:
        return empty_phi_c_frame(cols)
    rows: list[dict[str, Any]] = []
    means: list[dict[str, Any]] = []
    for mu, cmu in reduce_runs(cdf, ["mu", "seed", "phi"]).groupby("mu", sort=True):
        vals, n_amb, n_cross = [], 0, 0
        for seed, cc in cmu.groupby("seed", sort=True):
            ff = fdf[close(fdf["mu"].to_numpy(dtype=float), mu) & (fdf["seed"] == seed)]
            # a bisection's rerun of a coarse state (phi_c.T_start) takes the scan run's place
            redone = np.array(
                [any(abs(p - q) <= _TOL for q in ff["phi"]) for p in cc["phi"]], dtype=bool
            )
            kept = cc[~redone]
            parts = [kept, ff] if len(ff) else [cc]  # (an empty frame has no numeric dtypes)
            both = reduce_runs(pd.concat(parts, ignore_index=True), ["mu", "seed", "phi"])
            r = refine_one(
                both["phi"].to_numpy(),
                both["G_storage"].to_numpy(),
                both["G_storage_noise"].to_numpy(),
                sorted(cc["phi"].to_numpy()),
                step,
                G_th,
                noise_factor,
                persist,
            )
            gap = canon_float(r.pop("gap_below"))  # (phis differ in round-off only)
            err = gap / 2 if math.isfinite(r["phi_c"]) and math.isfinite(r["phi_lo"]) else np.nan
            rows.append({"mu": float(mu), "seed": str(int(seed)), "phi_c_err": err, **r})
            if math.isfinite(r["phi_c"]):
                vals.append(r["phi_c"])
            n_amb += int(r["ambiguous"])
            n_cross += r["n_crossings"]
        means.append(
            {
                **mean_row(mu, vals),
                "phi_c_coarse": np.nan,
                "phi_lo": np.nan,
                "n_fine": np.nan,
                "n_crossings": n_cross,
                "ambiguous": n_amb,
            }
        )
    out = pd.DataFrame(rows + means, columns=cols)
    out["seed"] = out["seed"].astype(str)
    out["ambiguous"] = out["ambiguous"].astype(int)
    return out
