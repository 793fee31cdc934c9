"""Claims tested on the dataset: G(phi, gamma0, omega), G_lin, phi_c (Secs. III-IV, App. A)."""

from __future__ import annotations

import math

import numpy as np

from jamshear.figures.derived import OFFSET_RTOL, offsets
from jamshear.figures.inputs import (
    AnalysisData,
    cfg_omega,
    cfg_seeds,
    figure_config,
    settings,
)
from jamshear.figures.plot import NOISE_FACTOR
from jamshear.figures.select import aggregate, fmt, mu_table, n_rows, sel, values
from jamshear.naming import close

from .verdict import (
    FAILS,
    HOLDS,
    LOSS_SLOPE_TOL,
    N_SIGMA,
    NONLINEAR_DROP,
    NONLINEAR_RTOL,
    OMEGA_FLAT_MAX,
    OMEGA_FLAT_RTOL,
    Claim,
    first,
    fit_power,
    g_lin_curve,
    not_tested,
    paper_number,
    pm,
)


def claim_discontinuous(an: AnalysisData) -> Claim:
    c = Claim(
        "abstract_discontinuous",
        "Abstract; Eq. (21), Figs. 3, 4, 6",
        "For small gamma0 the storage modulus of frictional grains emerges "
        "discontinuously at phi_c: G0(mu) = lim_{phi -> phi_c+} G_lin > 0.",
        "G0(mu) > 0 for every mu > 0 (Fig. 6)",
        criterion=f"G0(mu) > {N_SIGMA:g} x its stderr for every mu > 0 in exponents.json",
    )
    g0 = {m: v for m, v in mu_table(an.exponents.get("G0")).items() if m > 0}
    g0 = {m: v for m, v in g0.items() if math.isfinite(v[0])}
    if not g0:
        c.verdict = not_tested("no G0(mu > 0) in exponents.json")
        return c
    bad = []
    for m, (v, e) in g0.items():
        ok = v > N_SIGMA * (e if math.isfinite(e) else 0.0) and v > 0
        c.details.append(f"mu = {fmt(m)}: G0 = {pm(v, e)} k_n -> {'> 0' if ok else 'not > 0'}")
        if not ok:
            bad.append(fmt(m))
    c.ours = "; ".join(f"G0({fmt(m)}) = {pm(v, e)}" for m, (v, e) in g0.items())
    c.verdict = HOLDS if not bad else FAILS
    if bad:
        c.details.append(f"G0 not significantly > 0 for mu = {', '.join(bad)}")
    return c


def dphi_curves(ds, an: AnalysisData) -> dict[float, dict[float, tuple]]:
    """mu > 0 -> gamma0 -> (dphi, G, noise) arrays (mean over seeds at equal dphi)."""
    out: dict[float, dict[float, tuple]] = {}
    if ds is None or n_rows(ds) == 0:
        return out
    mus = [m for m in values(ds, "mu") if m > 0]
    for mu in mus:
        sub = sel(ds, mu=mu)
        o = offsets(sub, an)
        for g in values(sub, "gamma0"):
            m = close(sub["gamma0"].values, g) & np.isfinite(o) & (o > 0)
            if m.sum() < 3:
                continue
            s = aggregate(sub.isel(run=np.flatnonzero(m)), "x", xvals=o[m], rel=OFFSET_RTOL)
            ok = np.isfinite(s.y) & (s.y > NOISE_FACTOR * np.nan_to_num(s.noise)) & (s.y > 0)
            if ok.sum() >= 3:
                out.setdefault(mu, {})[g] = (s.x[ok], s.y[ok], s.noise[ok])
    return out


def claim_continuous(ds, an: AnalysisData, exps: dict) -> Claim:
    b2, _ = paper_number(exps, "b2")
    cc, _ = paper_number(exps, "c")
    c = Claim(
        "abstract_continuous",
        "Abstract; Sec. IV, Figs. 3, 4; Eq. (25)",
        "For sufficiently large gamma0 the transition becomes continuous: G vanishes as "
        "phi -> phi_c, approximately G ~ (phi - phi_c)^(b2 c).",
        f"G ~ (phi - phi_c)^s with s = b2 c = {b2 * cc:.2f} (Eq. 25)",
        criterion="for each mu > 0 take the largest gamma0 with >= 3 nonlinear points above "
        f"phi_c (G <= {NONLINEAR_DROP:g} x G at the smallest gamma0 and the same phi - phi_c); "
        "a power-law fit G = A (phi - phi_c)^s over those points must give s - 2 sigma > 0.5 "
        "(G vanishes towards phi_c, unlike the discontinuous branch whose s is close to 0); "
        "holds if every mu tested passes",
    )
    curves = dphi_curves(ds, an)
    if not curves:
        c.verdict = not_tested("no G at >= 3 values of phi - phi_c > 0 for one (mu > 0, gamma0)")
        return c
    ours, bad, skipped = [], [], []
    for mu, byg in curves.items():
        gmin = min(byg)
        xb, yb = byg[gmin][0], byg[gmin][1]
        pick = None
        for g in sorted(byg, reverse=True):
            if g == gmin:
                break
            xa, ya, na = byg[g]
            keep = []
            for i, v in enumerate(xa):
                j = np.flatnonzero(close(xb, v, OFFSET_RTOL))
                if j.size and ya[i] <= NONLINEAR_DROP * yb[int(j[0])]:
                    keep.append(i)
            if len(keep) >= 3:
                pick = (g, xa[keep], ya[keep], na[keep])
                break
        if pick is None:
            skipped.append(
                f"mu = {fmt(mu)}: no gamma0 with >= 3 nonlinear points "
                f"(G <= {NONLINEAR_DROP:g} G(gamma0 = {fmt(gmin)}) at equal "
                "phi - phi_c)"
            )
            continue
        gmax, x, y, nz = pick
        s, e = fit_power(x, y, nz)
        s0, e0 = fit_power(*byg[gmin][:2], byg[gmin][2])
        ok = math.isfinite(s) and s - N_SIGMA * (e if math.isfinite(e) else 0) > 0.5
        c.details.append(
            f"mu = {fmt(mu)}: s = {pm(s, e)} at gamma0 = {fmt(gmax)} ({len(x)} nonlinear "
            f"points, phi - phi_c = {fmt(x.min())} .. {fmt(x.max())}); for contrast "
            f"s = {pm(s0, e0)} at the smallest gamma0 = {fmt(gmin)}"
        )
        ours.append(f"s({fmt(mu)}, gamma0={fmt(gmax)}) = {pm(s, e)}")
        if not ok:
            bad.append(fmt(mu))
    c.details += [f"skipped {x}" for x in skipped]
    if not ours:
        c.verdict = not_tested("no mu > 0 reaches the nonlinear regime near phi_c")
        return c
    c.ours = "; ".join(ours)
    c.verdict = HOLDS if not bad else FAILS
    return c


def claims_eq16(ds, an: AnalysisData, config: dict) -> list[Claim]:
    fc = figure_config(config, 1)
    st = settings(fc)
    phi = fc.get("phi")
    phi = float(phi[0] if isinstance(phi, list) else phi) if phi is not None else None
    lin = Claim(
        "eq16",
        "Abstract; Eq. (16), Figs. 1, 2",
        "In the linear response regime G(mu -> 0+) differs from G(mu = 0): "
        "lim_{mu->0+} lim_{gamma0->0} G != lim_{gamma0->0} G(mu = 0) (frictional larger).",
        "G_lin(mu -> 0+) > G_lin(mu = 0) (Fig. 1, phi = 0.87)",
        criterion=f"Delta = G_lin(smallest mu > 0) - G_lin(mu = 0) > {N_SIGMA:g} sigma, "
        "sigma from the G_lin uncertainties (analysis.g_lin on the mean G(gamma0) curves "
        "of the Fig. 1 set)",
    )
    nl = Claim(
        "abstract_nonlinear",
        "Abstract; Sec. III, Fig. 1",
        "In the nonlinear regime (large gamma0) G for mu = 0 and mu > 0 are almost identical.",
        "G(mu -> 0+) ~= G(mu = 0) at large gamma0",
        criterion=f"at the largest gamma0 with G above 3x noise for both the smallest mu > 0 "
        f"and mu = 0 (and G <= {NONLINEAR_DROP:g} G_lin there, i.e. nonlinear): "
        f"|Delta G| / G(mu = 0) <= {NONLINEAR_RTOL:g} or |Delta G| <= {N_SIGMA:g} sigma",
    )
    if ds is None or n_rows(ds) == 0:
        lin.verdict = nl.verdict = not_tested("no dataset")
        return [lin, nl]
    if phi is None:
        vals = values(ds, "phi")
        phi = min(vals, key=lambda v: abs(v - 0.87)) if vals else None
    at = sel(ds, phi=phi, omega=first(cfg_omega(fc)), seed=cfg_seeds(fc))
    mus = fc.get("mu")
    mus = [float(m) for m in mus] if mus is not None else values(at, "mu")
    have = [m for m in mus if n_rows(sel(at, mu=m)) > 0]
    pos = [m for m in have if m > 0]
    if not pos or not any(m == 0 for m in have):
        why = f"need mu = 0 and a mu > 0 at phi = {fmt(phi)}; have mu = {[fmt(m) for m in have]}"
        lin.verdict = nl.verdict = not_tested(why)
        return [lin, nl]
    mmin = min(pos)
    g_pos = g_lin_curve(sel(at, mu=mmin), st)
    g_zero = g_lin_curve(sel(at, mu=0.0), st)
    for m in pos:
        v, e = g_lin_curve(sel(at, mu=m), st)
        lin.details.append(f"G_lin(mu = {fmt(m)}) = {pm(v, e)} k_n")
    lin.details.append(f"G_lin(mu = 0) = {pm(*g_zero)} k_n (phi = {fmt(phi)})")
    if not (math.isfinite(g_pos[0]) and math.isfinite(g_zero[0])):
        lin.verdict = not_tested("no reliable G_lin (G above 3x noise at small gamma0)")
    else:
        d = g_pos[0] - g_zero[0]
        sig = math.hypot(*(x if math.isfinite(x) else 0.0 for x in (g_pos[1], g_zero[1])))
        lin.ours = (
            f"G_lin({fmt(mmin)}) = {pm(*g_pos)}, G_lin(0) = {pm(*g_zero)}, Delta = {pm(d, sig)}"
        )
        lin.verdict = HOLDS if d > N_SIGMA * sig and d > 0 else FAILS
    # nonlinear regime
    sp = aggregate(sel(at, mu=mmin), "gamma0")
    s0 = aggregate(sel(at, mu=0.0), "gamma0")
    best = None
    for i, g in enumerate(sp.x):
        j = np.flatnonzero(close(s0.x, g))
        if not j.size:
            continue
        j = int(j[0])
        ok = all(
            math.isfinite(v) and v > NOISE_FACTOR * (n if math.isfinite(n) else 0.0)
            for v, n in ((sp.y[i], sp.noise[i]), (s0.y[j], s0.noise[j]))
        )
        if ok and (best is None or g > best[0]):
            best = (g, sp.y[i], sp.noise[i], s0.y[j], s0.noise[j])
    if best is None:
        nl.verdict = not_tested("no common gamma0 with G above noise for both mu")
    else:
        g, a, na, b, nb = best
        d = a - b
        sig = math.hypot(na if math.isfinite(na) else 0, nb if math.isfinite(nb) else 0)
        rel = abs(d) / abs(b) if b else math.inf
        nl.ours = (
            f"gamma0 = {fmt(g)}: G({fmt(mmin)}) = {pm(a, na)}, G(0) = {pm(b, nb)}, "
            f"relative difference {rel:.3g}"
        )
        drop = a / g_pos[0] if math.isfinite(g_pos[0]) and g_pos[0] > 0 else math.nan
        if not (drop <= NONLINEAR_DROP):
            nl.verdict = not_tested(
                f"largest common gamma0 = {fmt(g)} is not nonlinear for mu = {fmt(mmin)} "
                f"(G/G_lin = {drop:.2g} > {NONLINEAR_DROP:g})"
            )
        else:
            nl.verdict = HOLDS if (rel <= NONLINEAR_RTOL or abs(d) <= N_SIGMA * sig) else FAILS
            nl.details.append(f"G/G_lin(mu = {fmt(mmin)}) = {drop:.2g} at gamma0 = {fmt(g)}")
    return [lin, nl]


def claims_omega(ds, an: AnalysisData, config: dict) -> list[Claim]:
    fc = figure_config(config, 10)
    flat = Claim(
        "appA_G_omega",
        "App. A, Fig. 10",
        f"G is almost independent of omega for omega tau < {OMEGA_FLAT_MAX:g}",
        f"G(omega) flat for omega < {OMEGA_FLAT_MAX:g}",
        criterion=f"for each phi - phi_c of the Fig. 10 set, (max - min)/mean of G over "
        f"omega < {OMEGA_FLAT_MAX:g} is <= {OMEGA_FLAT_RTOL:g}, or max - min <= "
        f"{N_SIGMA:g} x the combined noise (>= 2 omegas needed)",
    )
    loss = Claim(
        "appA_loss_slope",
        "App. A, Fig. 11",
        "G'' is almost proportional to omega",
        "slope d ln G'' / d ln omega = 1",
        criterion=f"fit of ln G'' vs ln omega (analysis.fit_power_law, weights from "
        f"G_loss_noise) per phi - phi_c: |s - 1| <= max({N_SIGMA:g} sigma, "
        f"{LOSS_SLOPE_TOL:g}) for all",
    )
    if ds is None or n_rows(ds) == 0:
        flat.verdict = loss.verdict = not_tested("no dataset")
        return [flat, loss]
    mu = fc.get("mu", [1.0])
    mu = float(mu[0] if isinstance(mu, list) else mu)
    g0 = fc.get("gamma0", [1e-7])
    g0 = float(g0[0] if isinstance(g0, list) else g0)
    # one sample at a time (the figure's seeds): other seeds' runs at the same
    # phi - phi_c (the phi_c scan) are different packings, not other frequencies
    base = sel(ds, mu=mu, gamma0=g0, seed=cfg_seeds(fc))
    offs = fc.get("phi_offset")
    o = offsets(base, an)
    if offs is None:
        offs = sorted({float(v) for v in o[np.isfinite(o)]})
    groups = []
    for off in offs:
        m = np.abs(o - float(off)) <= 1e-6 * abs(float(off)) + 1e-9
        sub = base.isel(run=np.flatnonzero(m)) if n_rows(base) else base
        if n_rows(sub) and len(values(sub, "omega")) >= 2:
            groups.append((float(off), sub))
    if not groups:
        why = f"no runs at >= 2 omegas for mu = {fmt(mu)}, gamma0 = {fmt(g0)}"
        flat.verdict = loss.verdict = not_tested(why)
        return [flat, loss]
    fbad, lbad, fours, lours, ftested = [], [], [], [], 0
    for off, sub in groups:
        s = aggregate(sub, "omega")
        m = (s.x < OMEGA_FLAT_MAX) & np.isfinite(s.y)
        if m.sum() >= 2:
            ftested += 1
            y = s.y[m]
            spread = float(y.max() - y.min())
            rel = spread / abs(float(np.mean(y))) if np.mean(y) else math.inf
            nz = s.noise[m]
            sig = float(np.sqrt(np.nansum(nz[[int(np.argmax(y)), int(np.argmin(y))]] ** 2)))
            ok = rel <= OMEGA_FLAT_RTOL or spread <= N_SIGMA * sig
            fours.append(f"dphi = {fmt(off)}: rel. spread {rel:.3g}")
            flat.details.append(
                f"phi - phi_c = {fmt(off)}: G = "
                + ", ".join(f"{v:.4g} (omega = {fmt(w)})" for w, v in zip(s.x[m], y, strict=True))
            )
            if not ok:
                fbad.append(fmt(off))
        sl = aggregate(sub, "omega", var="G_loss", noise_var="G_loss_noise")
        if "G_loss" in sub.variables:
            sig = sl.noise if np.isfinite(sl.noise).all() and (sl.noise > 0).all() else None
            sv, se = fit_power(sl.x, sl.y, sig)
            if math.isfinite(sv):
                tol = max(N_SIGMA * (se if math.isfinite(se) else 0.0), LOSS_SLOPE_TOL)
                lours.append(f"dphi = {fmt(off)}: s = {pm(sv, se)}")
                if abs(sv - 1.0) > tol:
                    lbad.append(fmt(off))
    if ftested:
        flat.ours = "; ".join(fours)
        flat.verdict = HOLDS if not fbad else FAILS
    else:
        flat.verdict = not_tested(f"fewer than 2 omegas below {OMEGA_FLAT_MAX:g}")
    if lours:
        loss.ours = "; ".join(lours)
        loss.verdict = HOLDS if not lbad else FAILS
    else:
        loss.verdict = not_tested("no G_loss at >= 2 omegas with G'' > 0")
    return [flat, loss]


def claim_phi_c(an: AnalysisData) -> Claim:
    c = Claim(
        "appD_phi_c",
        "App. D, Fig. 17",
        "phi_c(mu) decreases with increasing mu",
        "phi_c(mu_max) < phi_c(mu_min)",
        criterion=f"phi_c(largest mu) - phi_c(smallest mu) < -{N_SIGMA:g} sigma "
        "(sigma from the seed standard errors; a missing error counts as 0)",
    )
    tab = {m: v for m, v in an.phi_c_mean.items() if math.isfinite(v[0])}
    if len(tab) < 2:
        c.verdict = not_tested(f"phi_c for {len(tab)} mu in phi_c.csv; need >= 2")
        return c
    lo, hi = min(tab), max(tab)
    d = tab[hi][0] - tab[lo][0]
    sig = math.hypot(*(x if math.isfinite(x) else 0.0 for x in (tab[lo][1], tab[hi][1])))
    c.ours = (
        f"phi_c({fmt(lo)}) = {pm(tab[lo][0], tab[lo][1], 5)}, "
        f"phi_c({fmt(hi)}) = {pm(tab[hi][0], tab[hi][1], 5)}"
    )
    c.verdict = HOLDS if d < -N_SIGMA * sig and d < 0 else FAILS
    for m, (v, e) in sorted(tab.items()):
        c.details.append(f"mu = {fmt(m)}: phi_c = {pm(v, e, 5)}")
    return c
