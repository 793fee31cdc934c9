"""Claims about the transition at phi_c: the per-sample jump, the continuous onset, phi_c(mu).

* :func:`claim_discontinuity` -- Abstract / Eq. 21 / Fig. 16: for each (mu > 0, seed), G
  at the first phi of the phi_c scan at or above phi_c against G at the last phi below
  it; the sample jumps if G below is within noise of 0 and G above exceeds G_th by more
  than its noise. A statement about every sample (:func:`~.verdict.combine_all`).
* :func:`claim_continuous` -- Sec. IV / Eq. 25: at large gamma0, G vanishes towards
  phi_c (power-law exponent s > 0.5), per seed.
* :func:`claim_phi_c` -- App. D / Fig. 17: phi_c(largest mu) < phi_c(smallest mu), per seed.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from jamshear.analysis.frame import reliable
from jamshear.analysis.offsets import OFFSET_RTOL
from jamshear.figures.derived import offsets
from jamshear.figures.inputs import AnalysisData, figure_config, g_th, settings
from jamshear.figures.plot import NOISE_FACTOR
from jamshear.figures.select import aggregate, fmt, n_rows, sel, values
from jamshear.naming import close

from .claims_data import fit_power, over_seeds, seeds_of
from .verdict import (
    CONTINUOUS_S_MIN,
    FAILS,
    HOLDS,
    INCONCLUSIVE,
    MIN_POINTS_FIT,
    MIN_SAMPLES,
    N_NOISE,
    NONLINEAR_DROP,
    Band,
    Claim,
    Outcome,
    combine_all,
    judge,
    not_tested,
)


def _point(sub: Any, phi: float) -> tuple[float, float]:
    """(G, noise) of the runs of ``sub`` at ``phi`` (mean if several)."""
    s = aggregate(sel(sub, phi=phi), "phi")
    if s.x.size == 0:
        return math.nan, math.nan
    return float(s.y[0]), float(s.noise[0])


def jump_outcome(
    g_below: float, n_below: float, g_above: float, n_above: float, G_th: float
) -> Outcome:
    """One sample's jump at phi_c (see the module docstring).

    holds: |G_below| <= N_NOISE noise and G_above - N_NOISE noise > G_th;
    does not hold: the step G_above - G_below is below G_th by more than its noise
    (G rises gradually through G_th: no jump at the scan's resolution);
    otherwise inconclusive (the noise covers both).
    """
    vals = (g_below, n_below, g_above, n_above)
    if not all(math.isfinite(v) for v in vals):
        return Outcome(not_tested("G or its noise estimate missing"))
    zero = abs(g_below) <= N_NOISE * n_below
    above = g_above - N_NOISE * n_above > G_th
    step_err = math.hypot(n_below, n_above)
    if zero and above:
        return Outcome(HOLDS)
    if (g_above - g_below) + N_NOISE * step_err < G_th:
        return Outcome(FAILS)
    why = []
    if not zero:
        why.append(
            f"G below phi_c = {g_below:.2g} not within {N_NOISE:g} x noise ({n_below:.2g}) of 0"
        )
    if not above:
        why.append(
            f"G above phi_c = {g_above:.2g} not above G_th by {N_NOISE:g} x noise ({n_above:.2g})"
        )
    return Outcome(INCONCLUSIVE, "; ".join(why) + " (needs a smaller noise or a finer phi step)")


def claim_discontinuity(ds: Any, an: AnalysisData, config: dict) -> Claim:
    fc = figure_config(config, 16)
    st = settings(fc)
    gamma0 = fc.get("_phi_c_gamma0") or st.get("gamma0_phi_c")
    omega = fc.get("_phi_c_omega")
    G_th = g_th(fc)
    c = Claim(
        "discontinuity",
        "Abstract; Eq. (21), Figs. 3, 4, 6, 16",
        "For small gamma0 the storage modulus of frictional grains jumps at phi_c: "
        "G = 0 below, G0(mu) > 0 just above.",
        "G jumps from 0 to G0(mu) > 0 at phi_c for every mu > 0",
        band=f"G(phi_c-) = 0, G(phi_c+) > G_th = {G_th:g}",
        criterion=f"for each (mu > 0, seed) of phi_c.csv, at gamma0 = {fmt(gamma0)} (the "
        f"phi_c scan): G at the first phi >= phi_c within {N_NOISE:g} x noise above "
        f"G_th, and G at the last phi < phi_c within {N_NOISE:g} x noise of 0; every sample "
        f"must jump (>= {MIN_SAMPLES} samples per mu)",
    )
    if ds is None or n_rows(ds) == 0:
        c.verdict = not_tested("no dataset")
        return c
    scan = sel(ds, gamma0=gamma0, omega=omega)
    by_mu: dict[float, list[Outcome]] = {}
    for mu, seed, pc in sorted(an.phi_c_rows):
        if mu <= 0 or not math.isfinite(pc):
            continue
        sub = sel(scan, mu=mu, seed=seed)
        phis = values(sub, "phi")
        above = [p for p in phis if p > pc or close(p, pc)]
        below = [p for p in phis if p < pc and not close(p, pc)]
        if not above or not below:
            o = Outcome(not_tested("no scan point on both sides of phi_c"))
            c.details.append(f"mu = {fmt(mu)}, seed {seed}: phi_c = {pc:.5g}: {o.verdict}")
        else:
            pa, pb = min(above), max(below)
            ga, na = _point(sub, pa)
            gb, nb = _point(sub, pb)
            o = jump_outcome(gb, nb, ga, na, G_th)
            c.details.append(
                f"mu = {fmt(mu)}, seed {seed}: G({pb:.5g}) = {gb:.3g} ± {nb:.2g} -> "
                f"G({pa:.5g}) = {ga:.3g} ± {na:.2g}: {o.verdict}"
                + (f" ({o.decide})" if o.decide else "")
            )
            if o.decide:
                o.decide = f"mu = {fmt(mu)}, seed {seed}: {o.decide}"
        by_mu.setdefault(mu, []).append(o)
    if not by_mu:
        c.verdict = not_tested("no (mu > 0, seed) with a phi_c in phi_c.csv")
        return c
    parts, ours = [], []
    for mu, outs in sorted(by_mu.items()):
        o = combine_all(outs)
        n = sum(1 for x in outs if x.verdict in (HOLDS, FAILS, INCONCLUSIVE))
        if o.verdict == HOLDS and n < MIN_SAMPLES:
            o = Outcome(INCONCLUSIVE, f"mu = {fmt(mu)}: needs >= {MIN_SAMPLES} samples (now {n})")
        parts.append(o)
        jumps = sum(1 for x in outs if x.verdict == HOLDS)
        if n:
            ours.append(f"mu = {fmt(mu)}: {jumps} of {n} tested samples jump")
    c.ours = "; ".join(ours) or "no sample with scan points on both sides of phi_c"
    c.set(combine_all(parts))
    return c


def _dphi_curves(ds: Any, an: AnalysisData) -> dict[float, dict[float, tuple]]:
    """mu > 0 -> gamma0 -> (dphi, G, noise) of >= 3 points above phi_c and above noise."""
    out: dict[float, dict[float, tuple]] = {}
    if ds is None or n_rows(ds) == 0:
        return out
    for mu in (m for m in values(ds, "mu") if m > 0):
        sub = sel(ds, mu=mu)
        o = offsets(sub, an)
        for g in values(sub, "gamma0"):
            m = close(sub["gamma0"].values, g) & np.isfinite(o) & (o > 0)
            if m.sum() < MIN_POINTS_FIT:
                continue
            s = aggregate(sub.isel(run=np.flatnonzero(m)), "x", xvals=o[m], rel=OFFSET_RTOL)
            ok = reliable(s.y, s.noise, NOISE_FACTOR)
            if ok.sum() >= MIN_POINTS_FIT:
                out.setdefault(mu, {})[g] = (s.x[ok], s.y[ok], s.noise[ok])
    return out


def _nonlinear_points(byg: dict[float, tuple], g: float) -> tuple | None:
    """The points at ``g`` where G <= NONLINEAR_DROP x G(smallest gamma0), same phi - phi_c."""
    gmin = min(byg)
    if g == gmin or g not in byg:
        return None
    xb, yb = byg[gmin][0], byg[gmin][1]
    xa, ya, na = byg[g]
    keep = [
        i
        for i, v in enumerate(xa)
        if (j := np.flatnonzero(close(xb, v, OFFSET_RTOL))).size
        and ya[i] <= NONLINEAR_DROP * yb[int(j[0])]
    ]
    if len(keep) < MIN_POINTS_FIT:
        return None
    return xa[keep], ya[keep], na[keep]


def _nonlinear_pick(per_seed: dict[int, dict[float, tuple]]) -> tuple[float, dict] | None:
    """The largest gamma0 at which each of >= MIN_SAMPLES seeds has >= 3 nonlinear
    points of its own (:func:`_nonlinear_points` on that seed's curves: the points the
    per-seed fit uses), else the largest at which one seed has; with the seeds' points
    (seed -> (dphi, G, noise)). Picking on the seeds pooled would count one phi of
    several seeds (the phi = 0.87 runs, at a phi - phi_c of their own per seed) as
    several phi - phi_c, where no seed has 3."""
    gammas = sorted({g for byg in per_seed.values() for g in byg}, reverse=True)
    best = None
    for g in gammas:
        pts = {s: p for s, byg in per_seed.items() if (p := _nonlinear_points(byg, g)) is not None}
        if len(pts) >= MIN_SAMPLES:
            return g, pts
        if pts and best is None:
            best = (g, pts)
    return best


def claim_continuous(ds: Any, an: AnalysisData, b2c: float) -> Claim:
    c = Claim(
        "continuous_onset",
        "Abstract; Sec. IV, Figs. 3, 4; Eq. (25)",
        "For sufficiently large gamma0 the transition becomes continuous: G vanishes as "
        "phi -> phi_c, approximately G ~ (phi - phi_c)^(b2 c).",
        f"G ~ (phi - phi_c)^s, s = b2 c = {b2c:.2f} (Eq. 25)",
        band=f"s > {CONTINUOUS_S_MIN:g}",
        criterion=f"for each mu > 0 the largest gamma0 with >= {MIN_POINTS_FIT} nonlinear "
        f"points above phi_c (G <= {NONLINEAR_DROP:g} x G at the smallest gamma0, same "
        f"phi - phi_c) in each of >= {MIN_SAMPLES} seeds; power-law fit G = A (phi - "
        "phi_c)^s per seed; interval over seeds; "
        f"band s > {CONTINUOUS_S_MIN:g} (the discontinuous branch has s ~ 0); every mu",
    )
    per_seed = {s: _dphi_curves(sel(ds, seed=s), an) for s in seeds_of(ds)}
    mus = sorted({mu for curves in per_seed.values() for mu in curves})
    parts, ours = [], []
    for mu in mus:
        pick = _nonlinear_pick({s: cv[mu] for s, cv in per_seed.items() if mu in cv})
        if pick is None:
            c.details.append(
                f"mu = {fmt(mu)}: no gamma0 with >= {MIN_POINTS_FIT} nonlinear points in a seed"
            )
            continue
        g, pts = pick
        iv = over_seeds({s: fit_power(*p) for s, p in pts.items()}, "fit stderr")
        xs = np.concatenate([p[0] for p in pts.values()])
        where = (
            f"mu = {fmt(mu)}: gamma0 = {fmt(g)}, phi - phi_c = {fmt(xs.min())} .. {fmt(xs.max())}"
        )
        if iv is None:
            c.details.append(f"{where}: no finite power-law fit in any seed")
            continue
        band = Band(CONTINUOUS_S_MIN, math.inf)
        o = judge(iv, band)
        if o.decide:
            o.decide = f"mu = {fmt(mu)}: {o.decide}"
        parts.append(o)
        c.rows.append((f"mu = {fmt(mu)}", iv, o))
        c.band_range, c.combine = band, "all"
        ours.append(f"s(mu = {fmt(mu)}, gamma0 = {fmt(g)}) = {iv.text()}")
        c.details.append(f"{where}: {o.verdict}" + (f" ({o.decide})" if o.decide else ""))
    if not parts:
        c.verdict = not_tested("no mu > 0 reaches the nonlinear regime at >= 3 phi > phi_c")
        return c
    c.ours = "; ".join(ours)
    c.set(combine_all(parts))
    return c


def claim_phi_c(an: AnalysisData) -> Claim:
    c = Claim(
        "appD_phi_c",
        "App. D, Fig. 17",
        "phi_c(mu) decreases with increasing mu",
        "phi_c(mu_max) < phi_c(mu_min)",
        band="d < 0",
        criterion="d = phi_c(largest mu) - phi_c(smallest mu) per seed (phi_c.csv); "
        "interval over seeds; band d < 0",
    )
    rows: dict[float, dict[int, float]] = {}
    for mu, seed, pc in an.phi_c_rows:
        if math.isfinite(pc):
            rows.setdefault(mu, {})[seed] = pc
    if len(rows) < 2:
        c.verdict = not_tested(f"phi_c for {len(rows)} mu in phi_c.csv; need >= 2")
        return c
    lo, hi = min(rows), max(rows)
    common = sorted(set(rows[lo]) & set(rows[hi]))
    for m, tab in sorted(rows.items()):
        c.details.append(
            f"mu = {fmt(m)}: phi_c = "
            + ", ".join(f"{v:.5g} (seed {s})" for s, v in sorted(tab.items()))
            + _search_note(an, m)
        )
    if not common:
        c.verdict = not_tested(f"no seed with phi_c at both mu = {fmt(lo)} and mu = {fmt(hi)}")
        return c
    per = {s: (rows[hi][s] - rows[lo][s], math.nan) for s in common}
    iv = over_seeds(per, "one seed")
    c.ours = f"d = phi_c({fmt(hi)}) - phi_c({fmt(lo)}) = {iv.text(4)}"
    c.set(judge(iv, Band(-math.inf, 0.0)))
    return c


def _search_note(an: AnalysisData, mu: float) -> str:
    """The coarse-to-fine search's diagnostics of one mu (phi_c.csv with phi_c.refine):
    the resolution and how many seeds' brackets were ambiguous (G not monotonic)."""
    df = an.phi_c_df
    if df is None or "ambiguous" not in df.columns:
        return ""
    rows = df[close(df["mu"].to_numpy(dtype=float), mu) & (df["seed"] != "mean")]
    if rows.empty:
        return ""
    err = rows["phi_c_err"].dropna()
    res = f"resolution +-{err.max():.2g}" if len(err) else "no bracket"
    amb = int(rows["ambiguous"].fillna(1).astype(float).sum())
    runs = rows["n_fine"].fillna(0).astype(float).sum()
    return f"; {res}, {amb} of {len(rows)} seeds ambiguous or unbracketed, {runs:g} points refined"
