"""The Markdown reproduction report: every claim of the paper, our number, a verdict.

``write_report(dataset_path, analysis_dir, config, out_md, figures_dir=None, extra=None)``
writes the report atomically. ``claims(...)`` returns the list of :class:`Claim`
objects it is built from (for tests and other tools).

Nothing in the report is typed in by hand except the paper's own numbers (the
"paper" column). Our values come from the dataset (``dataset.nc``) and the analysis
outputs (``phi_c.csv``, ``exponents.json``); every verdict is computed from them
with the criterion printed next to it:

* a number with an error bar (exponents): **holds** if |ours - paper| <= 2 sigma_c,
  sigma_c = sqrt(sigma_ours^2 + sigma_paper^2) (a missing sigma counts as 0);
* an inequality (G0 > 0, G(0+) != G(0)): **holds** if the difference exceeds
  2 sigma of the noise/uncertainty estimates;
* qualitative "almost" statements: the tolerance stated in the claim.

A claim whose inputs are absent is "not tested (reason)".
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from jamshear import __version__
from jamshear.figures import (
    CAPTIONS,
    NOISE_FACTOR,
    AnalysisData,
    _aggregate,
    _analysis_module,
    _analysis_settings,
    _cfg_omega,
    _cfg_seeds,
    _close,
    _isclose_arr,
    _mu_table,
    _n,
    _offsets,
    _open_xr,
    _sel,
    _val,
    _values,
    figure_config,
    fmt,
    load_analysis,
)
from jamshear.provenance import atomic_path, provenance

HOLDS = "holds"
FAILS = "does not hold"
N_SIGMA = 2.0

#: the paper's numbers (Eq. 20, App. E, Eq. 23, Fig. 14, Sec. II); used where
#: exponents.json does not carry its own "paper" block
PAPER_NUMBERS: dict[str, Any] = {
    "b1": (1.00, 0.02),
    "b2": (0.90, 0.02),
    "c": (1.13, 0.02),
    "A0": (-1.13, 0.22),
    "A1": (1.13, 0.02),
    "a": (0.52, 0.1),
    "crossing_mu": {0.845: 0.004, 0.87: 0.009},
}
#: the paper's simulation set-up (Sec. II)
PAPER_SETUP: dict[str, float] = {
    "N": 4000,
    "omega": 1e-4,
    "T_th": 1e-8,
    "dphi": 1e-4,
    "dt": 0.05,
    "phi_init": 0.75,
}
#: App. A statements: omega range where G is flat, tolerance on the G'' slope
OMEGA_FLAT_MAX = 1e-2
OMEGA_FLAT_RTOL = 0.10
LOSS_SLOPE_TOL = 0.10
#: qualitative "almost identical" tolerance (Abstract, nonlinear regime)
NONLINEAR_RTOL = 0.20
#: a gamma0 counts as nonlinear where G has dropped to this fraction of G_lin
NONLINEAR_DROP = 0.5
#: factor within which the Fig. 14 crossing must agree
CROSSING_FACTOR = 2.0


def _first(v: Any) -> Any:
    if isinstance(v, (list, tuple)):
        return v[0] if v else None
    return v


def not_tested(reason: str) -> str:
    return f"not tested ({reason})"


@dataclass
class Claim:
    """One claim of the paper compared with our numbers."""

    key: str
    where: str
    statement: str
    paper: str
    ours: str = "-"
    verdict: str = "not tested (not evaluated)"
    criterion: str = ""
    details: list[str] = field(default_factory=list)


# --------------------------------------------------------------------------- comparisons


def compare_value(
    ours: float, ours_err: float, paper: float, paper_err: float, n_sigma: float = N_SIGMA
) -> tuple[str, float]:
    """Verdict for a number with errors: holds if |ours - paper| <= n_sigma * sigma_c.

    Returns (verdict, distance in units of sigma_c). A NaN ``ours`` is "not tested";
    so is a value whose own error is larger than the value (or than the paper's
    value): such a fit did not constrain the parameter, and agreeing "within 2 sigma"
    would be vacuous. Other NaN errors count as 0; with sigma_c = 0 only exact
    equality holds.
    """
    if ours is None or not math.isfinite(ours):
        return not_tested("no value in the analysis output"), math.nan
    if ours_err is not None and math.isfinite(ours_err) and ours_err > max(abs(ours), abs(paper)):
        return not_tested(f"the fit does not constrain it (stderr {ours_err:.2g})"), math.nan
    oe = ours_err if ours_err is not None and math.isfinite(ours_err) else 0.0
    pe = paper_err if paper_err is not None and math.isfinite(paper_err) else 0.0
    sc = math.hypot(oe, pe)
    d = abs(ours - paper)
    if sc == 0:
        return (HOLDS if d == 0 else FAILS), (0.0 if d == 0 else math.inf)
    z = d / sc
    return (HOLDS if z <= n_sigma else FAILS), z


def _pm(v: float, e: float, digits: int = 3) -> str:
    if v is None or not math.isfinite(v):
        return "n/a"
    if e is None or not math.isfinite(e):
        return f"{v:.{digits}g}"
    return f"{v:.{digits}g} ± {e:.2g}"


def _paper(exps: dict, name: str) -> tuple[float, float]:
    blk = (exps.get("scaling") or {}).get("paper") or {}
    if name == "a":
        blk = {"a": (exps.get("a") or {}).get("paper")}
    v, e = _val(blk.get(name))
    if math.isfinite(v):
        return v, e
    return PAPER_NUMBERS[name]


def _fit_power(x, y, sigma=None) -> tuple[float, float]:
    """Exponent of y = A x^s (``analysis.fit_power_law``); (NaN, NaN) if not fittable."""
    am = _analysis_module()
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    try:
        if am is not None and hasattr(am, "fit_power_law"):
            r = am.fit_power_law(x, y, sigma)
            return float(r["value"]), float(r["stderr"])
    except Exception:
        return math.nan, math.nan
    ok = (x > 0) & (y > 0)  # pragma: no cover - private fallback while analysis is absent
    if ok.sum() < 2:
        return math.nan, math.nan
    p, cov = np.polyfit(np.log(x[ok]), np.log(y[ok]), 1, cov=ok.sum() > 3)
    return float(p[0]), float(np.sqrt(cov[0, 0])) if ok.sum() > 3 else math.nan


def _g_lin_curve(sub, st: dict) -> tuple[float, float]:
    """G_lin of one G(gamma0) curve (mean over seeds) with ``analysis.g_lin``."""
    s = _aggregate(sub, "gamma0")
    if s.x.size == 0:
        return math.nan, math.nan
    am = _analysis_module()
    if am is not None and hasattr(am, "g_lin"):
        return am.g_lin(
            s.x,
            s.y,
            s.noise,
            noise_factor=st["noise_factor"],
            rtol=st["glin_rtol"],
            max_gamma0=st["glin_max_gamma0"],
        )
    ok = np.isfinite(s.y) & ~(s.y < NOISE_FACTOR * np.nan_to_num(s.noise))  # pragma: no cover
    if not ok.any():  # pragma: no cover
        return math.nan, math.nan
    i = np.flatnonzero(ok)[0]  # pragma: no cover
    return float(s.y[i]), float(s.noise[i])  # pragma: no cover


# --------------------------------------------------------------------------- the claims


def _claim_discontinuous(an: AnalysisData) -> Claim:
    c = Claim(
        "abstract_discontinuous",
        "Abstract; Eq. (21), Figs. 3, 4, 6",
        "For small gamma0 the storage modulus of frictional grains emerges "
        "discontinuously at phi_c: G0(mu) = lim_{phi -> phi_c+} G_lin > 0.",
        "G0(mu) > 0 for every mu > 0 (Fig. 6)",
        criterion=f"G0(mu) > {N_SIGMA:g} x its stderr for every mu > 0 in exponents.json",
    )
    g0 = {m: v for m, v in _mu_table(an.exponents.get("G0")).items() if m > 0}
    g0 = {m: v for m, v in g0.items() if math.isfinite(v[0])}
    if not g0:
        c.verdict = not_tested("no G0(mu > 0) in exponents.json")
        return c
    bad = []
    for m, (v, e) in g0.items():
        ok = v > N_SIGMA * (e if math.isfinite(e) else 0.0) and v > 0
        c.details.append(f"mu = {fmt(m)}: G0 = {_pm(v, e)} k_n -> {'> 0' if ok else 'not > 0'}")
        if not ok:
            bad.append(fmt(m))
    c.ours = "; ".join(f"G0({fmt(m)}) = {_pm(v, e)}" for m, (v, e) in g0.items())
    c.verdict = HOLDS if not bad else FAILS
    if bad:
        c.details.append(f"G0 not significantly > 0 for mu = {', '.join(bad)}")
    return c


def _dphi_curves(ds, an: AnalysisData) -> dict[float, dict[float, tuple]]:
    """mu > 0 -> gamma0 -> (dphi, G, noise) arrays (mean over seeds at equal dphi)."""
    out: dict[float, dict[float, tuple]] = {}
    if ds is None or _n(ds) == 0:
        return out
    mus = [m for m in _values(ds, "mu") if m > 0]
    for mu in mus:
        sub = _sel(ds, mu=mu)
        o = _offsets(sub, an)
        for g in _values(sub, "gamma0"):
            m = _isclose_arr(sub["gamma0"].values, g) & np.isfinite(o) & (o > 0)
            if m.sum() < 3:
                continue
            s = _aggregate(sub.isel(run=np.flatnonzero(m)), "x", xvals=o[m])
            ok = np.isfinite(s.y) & (s.y > NOISE_FACTOR * np.nan_to_num(s.noise)) & (s.y > 0)
            if ok.sum() >= 3:
                out.setdefault(mu, {})[g] = (s.x[ok], s.y[ok], s.noise[ok])
    return out


def _claim_continuous(ds, an: AnalysisData, exps: dict) -> Claim:
    b2, _ = _paper(exps, "b2")
    cc, _ = _paper(exps, "c")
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
    curves = _dphi_curves(ds, an)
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
                j = np.flatnonzero(_isclose_arr(xb, v))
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
        s, e = _fit_power(x, y, nz)
        s0, e0 = _fit_power(*byg[gmin][:2], byg[gmin][2])
        ok = math.isfinite(s) and s - N_SIGMA * (e if math.isfinite(e) else 0) > 0.5
        c.details.append(
            f"mu = {fmt(mu)}: s = {_pm(s, e)} at gamma0 = {fmt(gmax)} ({len(x)} nonlinear "
            f"points, phi - phi_c = {fmt(x.min())} .. {fmt(x.max())}); for contrast "
            f"s = {_pm(s0, e0)} at the smallest gamma0 = {fmt(gmin)}"
        )
        ours.append(f"s({fmt(mu)}, gamma0={fmt(gmax)}) = {_pm(s, e)}")
        if not ok:
            bad.append(fmt(mu))
    c.details += [f"skipped {x}" for x in skipped]
    if not ours:
        c.verdict = not_tested("no mu > 0 reaches the nonlinear regime near phi_c")
        return c
    c.ours = "; ".join(ours)
    c.verdict = HOLDS if not bad else FAILS
    return c


def _claims_eq16(ds, an: AnalysisData, config: dict) -> list[Claim]:
    fc = figure_config(config, 1)
    st = _analysis_settings(fc)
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
    if ds is None or _n(ds) == 0:
        lin.verdict = nl.verdict = not_tested("no dataset")
        return [lin, nl]
    if phi is None:
        vals = _values(ds, "phi")
        phi = min(vals, key=lambda v: abs(v - 0.87)) if vals else None
    at = _sel(ds, phi=phi, omega=_first(_cfg_omega(fc)), seed=_cfg_seeds(fc))
    mus = fc.get("mu")
    mus = [float(m) for m in mus] if mus is not None else _values(at, "mu")
    have = [m for m in mus if _n(_sel(at, mu=m)) > 0]
    pos = [m for m in have if m > 0]
    if not pos or not any(m == 0 for m in have):
        why = f"need mu = 0 and a mu > 0 at phi = {fmt(phi)}; have mu = {[fmt(m) for m in have]}"
        lin.verdict = nl.verdict = not_tested(why)
        return [lin, nl]
    mmin = min(pos)
    g_pos = _g_lin_curve(_sel(at, mu=mmin), st)
    g_zero = _g_lin_curve(_sel(at, mu=0.0), st)
    for m in pos:
        v, e = _g_lin_curve(_sel(at, mu=m), st)
        lin.details.append(f"G_lin(mu = {fmt(m)}) = {_pm(v, e)} k_n")
    lin.details.append(f"G_lin(mu = 0) = {_pm(*g_zero)} k_n (phi = {fmt(phi)})")
    if not (math.isfinite(g_pos[0]) and math.isfinite(g_zero[0])):
        lin.verdict = not_tested("no reliable G_lin (G above 3x noise at small gamma0)")
    else:
        d = g_pos[0] - g_zero[0]
        sig = math.hypot(*(x if math.isfinite(x) else 0.0 for x in (g_pos[1], g_zero[1])))
        lin.ours = (
            f"G_lin({fmt(mmin)}) = {_pm(*g_pos)}, G_lin(0) = {_pm(*g_zero)}, Delta = {_pm(d, sig)}"
        )
        lin.verdict = HOLDS if d > N_SIGMA * sig and d > 0 else FAILS
    # nonlinear regime
    sp = _aggregate(_sel(at, mu=mmin), "gamma0")
    s0 = _aggregate(_sel(at, mu=0.0), "gamma0")
    best = None
    for i, g in enumerate(sp.x):
        j = np.flatnonzero(_isclose_arr(s0.x, g))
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
            f"gamma0 = {fmt(g)}: G({fmt(mmin)}) = {_pm(a, na)}, G(0) = {_pm(b, nb)}, "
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


def _claims_scaling(exps: dict) -> list[Claim]:
    sc = exps.get("scaling") or {}
    out = []
    where = {
        "b1": "Eq. (20)",
        "b2": "Eq. (20)",
        "c": "Eq. (20)",
        "A0": "App. E, Eq. (E1)",
        "A1": "App. E, Eq. (E1)",
    }
    what = {
        "b1": "exponent of mu in the crossover strain",
        "b2": "exponent of phi - phi_c in the crossover strain",
        "c": "large-x decay F(x) ~ x^-c (c ~ A1)",
        "A0": "scaling-function parameter A0",
        "A1": "scaling-function parameter A1",
    }
    for name in ("b1", "b2", "c", "A0", "A1"):
        pv, pe = _paper(exps, name)
        c = Claim(
            f"scaling_{name}",
            where[name],
            f"{name}: {what[name]} (fit of Eq. 17 with E1)",
            _pm(pv, pe),
            criterion=f"|ours - paper| <= {N_SIGMA:g} sqrt(sigma_ours^2 + sigma_paper^2)",
        )
        v, e = _val(sc.get(name))
        if not math.isfinite(v):
            reason = sc.get("reason") or "no fitted value in exponents.json"
            c.verdict = not_tested(str(reason))
        else:
            c.verdict, z = compare_value(v, e, pv, pe)
            c.ours = _pm(v, e)
            c.details.append(
                f"distance {z:.2g} combined sigma; n_points = "
                f"{sc.get('n_points', '?')}, chi2_red = {sc.get('chi2_red', '?')}"
            )
        out.append(c)
    return out


def _claim_a(exps: dict) -> Claim:
    pv, pe = _paper(exps, "a")
    c = Claim(
        "eq23_a",
        "Eq. (23), Fig. 9 inset",
        "G_lin - G0 ~ (phi - phi_c)^a with a almost independent of mu",
        _pm(pv, pe),
        criterion=f"overall a (mean over mu): |ours - paper| <= {N_SIGMA:g} combined sigma",
    )
    ab = exps.get("a") or {}
    v, e = _val(ab.get("overall"))
    for m, (av, ae) in _mu_table(ab.get("per_mu")).items():
        c.details.append(f"mu = {fmt(m)}: a = {_pm(av, ae)}")
    if not math.isfinite(v):
        c.verdict = not_tested(str(ab.get("reason") or "no overall a in exponents.json"))
        return c
    c.verdict, z = compare_value(v, e, pv, pe)
    c.ours = _pm(v, e)
    c.details.append(f"distance {z:.2g} combined sigma")
    return c


def _claim_eq22(exps: dict) -> Claim:
    c = Claim(
        "eq22",
        "Eq. (22), Fig. 7",
        "G0(mu) is proportional to Z0(mu) - Z_iso, Z_iso = 3",
        "G0 = k (Z0 - 3), a line through the origin",
        criterion=f"a free linear fit G0 = k (Z0 - 3) + b over mu > 0 gives |b| <= "
        f"{N_SIGMA:g} sigma_b (needs >= 3 mu)",
    )
    g0 = _mu_table(exps.get("G0"))
    z0 = _mu_table(exps.get("Z0"))
    pts = [
        (z0[m][0] - 3.0, g0[m][0])
        for m in g0
        if m > 0 and m in z0 and math.isfinite(g0[m][0]) and math.isfinite(z0[m][0])
    ]
    if len(pts) < 3:
        c.verdict = not_tested(f"G0 and Z0 for {len(pts)} mu > 0; need >= 3")
        return c
    x, y = np.array(pts).T
    if np.ptp(x) == 0:
        c.verdict = not_tested("all Z0 equal")
        return c
    A = np.column_stack([x, np.ones_like(x)])
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    r = y - A @ coef
    dof = max(len(x) - 2, 1)
    cov = np.linalg.inv(A.T @ A) * float(np.sum(r**2) / dof)
    k, b = coef
    sk, sb = np.sqrt(np.abs(np.diag(cov)))
    c.ours = f"k = {_pm(k, sk)}, b = {_pm(b, sb)} k_n ({len(x)} mu)"
    c.verdict = HOLDS if abs(b) <= N_SIGMA * sb else FAILS
    sl = _val((exps.get("G0_vs_Z0") or {}).get("slope"))
    if math.isfinite(sl[0]):
        c.details.append(f"slope through the origin (exponents.json): {_pm(*sl)} k_n")
    return c


def _claims_crossing(exps: dict, config: dict) -> list[Claim]:
    out = []
    cm = exps.get("crossing_mu") or {}
    qp = exps.get("Q_peak") or {}
    paper_tab = {}
    for k, v in ((exps.get("paper") or {}).get("crossing_mu") or {}).items():
        try:
            paper_tab[float(k)] = float(v)
        except (TypeError, ValueError):
            pass
    if not paper_tab:
        paper_tab = dict(PAPER_NUMBERS["crossing_mu"])
    am = _analysis_module()
    for phi, pv in sorted(paper_tab.items()):
        c = Claim(
            f"fig14_crossing_{phi:g}",
            "App. B, Fig. 14",
            f"Q_peak changes sign from > 0 (second plateau) to < 0 as mu increases, "
            f"near mu ~ {pv:g} at phi = {phi:g}",
            f"mu* ~ {pv:g}",
            criterion=f"Q_peak > 0 at the smallest and < 0 at the largest mu tested, and the "
            f"log-interpolated zero mu* within a factor {CROSSING_FACTOR:g} of the paper's",
        )
        table = next((_mu_table(v) for k, v in qp.items() if _close(float(k), phi)), {})
        table = {m: v for m, v in table.items() if m > 0 and math.isfinite(v[0])}
        if not table:
            c.verdict = not_tested(f"no Q_peak at phi = {phi:g} in exponents.json")
            out.append(c)
            continue
        mus = sorted(table)
        qs = [table[m][0] for m in mus]
        c.details.append(
            "Q_peak: " + ", ".join(f"{fmt(m)}: {q:.3g}" for m, q in zip(mus, qs, strict=True))
        )
        entry = next((v for k, v in cm.items() if _close(float(k), phi)), None)
        ms = _val(entry)[0] if entry is not None else math.nan
        if not math.isfinite(ms) and am is not None and hasattr(am, "crossing_mu"):
            ms = float(am.crossing_mu(mus, qs))
        bracket = next(
            ((mus[i], mus[i + 1]) for i in range(len(mus) - 1) if qs[i] * qs[i + 1] < 0), None
        )
        if not math.isfinite(ms):
            c.ours = f"no sign change over mu = {fmt(mus[0])} .. {fmt(mus[-1])}"
            sign = "> 0" if qs[0] > 0 else "< 0"
            c.details.append(f"Q_peak {sign} throughout")
            c.verdict = (
                FAILS
                if len(mus) >= 2 and mus[0] < pv < mus[-1]
                else not_tested(
                    f"mu range {fmt(mus[0])} .. {fmt(mus[-1])} does not bracket the paper's {pv:g}"
                    if len(mus) >= 2
                    else "fewer than 2 mu with Q_peak"
                )
            )
        else:
            c.ours = f"mu* = {ms:.3g}" + (
                f" (between {fmt(bracket[0])} and {fmt(bracket[1])})" if bracket else ""
            )
            ok = qs[0] > 0 and qs[-1] < 0 and abs(math.log(ms / pv)) <= math.log(CROSSING_FACTOR)
            c.verdict = HOLDS if ok else FAILS
        out.append(c)
    return out


def _claims_omega(ds, an: AnalysisData, config: dict) -> list[Claim]:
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
    if ds is None or _n(ds) == 0:
        flat.verdict = loss.verdict = not_tested("no dataset")
        return [flat, loss]
    mu = fc.get("mu", [1.0])
    mu = float(mu[0] if isinstance(mu, list) else mu)
    g0 = fc.get("gamma0", [1e-7])
    g0 = float(g0[0] if isinstance(g0, list) else g0)
    # one sample at a time (the figure's seeds): other seeds' runs at the same
    # phi - phi_c (the phi_c scan) are different packings, not other frequencies
    base = _sel(ds, mu=mu, gamma0=g0, seed=_cfg_seeds(fc))
    offs = fc.get("phi_offset")
    o = _offsets(base, an)
    if offs is None:
        offs = sorted({float(v) for v in o[np.isfinite(o)]})
    groups = []
    for off in offs:
        m = np.abs(o - float(off)) <= 1e-6 * abs(float(off)) + 1e-9
        sub = base.isel(run=np.flatnonzero(m)) if _n(base) else base
        if _n(sub) and len(_values(sub, "omega")) >= 2:
            groups.append((float(off), sub))
    if not groups:
        why = f"no runs at >= 2 omegas for mu = {fmt(mu)}, gamma0 = {fmt(g0)}"
        flat.verdict = loss.verdict = not_tested(why)
        return [flat, loss]
    fbad, lbad, fours, lours, ftested = [], [], [], [], 0
    for off, sub in groups:
        s = _aggregate(sub, "omega")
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
        sl = _aggregate(sub, "omega", var="G_loss", noise_var="G_loss_noise")
        if "G_loss" in sub.variables:
            sig = sl.noise if np.isfinite(sl.noise).all() and (sl.noise > 0).all() else None
            sv, se = _fit_power(sl.x, sl.y, sig)
            if math.isfinite(sv):
                tol = max(N_SIGMA * (se if math.isfinite(se) else 0.0), LOSS_SLOPE_TOL)
                lours.append(f"dphi = {fmt(off)}: s = {_pm(sv, se)}")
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


def _claim_phi_c(an: AnalysisData) -> Claim:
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
        f"phi_c({fmt(lo)}) = {_pm(tab[lo][0], tab[lo][1], 5)}, "
        f"phi_c({fmt(hi)}) = {_pm(tab[hi][0], tab[hi][1], 5)}"
    )
    c.verdict = HOLDS if d < -N_SIGMA * sig and d < 0 else FAILS
    for m, (v, e) in sorted(tab.items()):
        c.details.append(f"mu = {fmt(m)}: phi_c = {_pm(v, e, 5)}")
    return c


def claims(
    dataset_path,
    analysis_dir,
    config: dict | None,
    *,
    ds=None,
    analysis: AnalysisData | None = None,
) -> list[Claim]:
    """Evaluate every claim of the paper against the dataset and analysis outputs."""
    config = config or {}
    if ds is None:
        ds = _open_xr(dataset_path, "dataset")
    an = analysis or load_analysis(analysis_dir)
    exps = an.exponents or {}
    out = [_claim_discontinuous(an), _claim_continuous(ds, an, exps)]
    out += _claims_eq16(ds, an, config)
    out += _claims_scaling(exps)
    out.append(_claim_a(exps))
    out.append(_claim_eq22(exps))
    out += _claims_crossing(exps, config)
    out += _claims_omega(ds, an, config)
    out.append(_claim_phi_c(an))
    return out


# --------------------------------------------------------------------------- the report


def _find_keys(obj: Any, names: set[str], path: str = "") -> dict[str, list[tuple[str, Any]]]:
    """Scalar config values whose key is in ``names``, with their dotted path."""
    found: dict[str, list[tuple[str, Any]]] = {}
    if isinstance(obj, dict):
        for k, v in obj.items():
            p = f"{path}.{k}" if path else str(k)
            if str(k) in names and not isinstance(v, (dict, list)):
                found.setdefault(str(k), []).append((p, v))
            elif isinstance(v, dict) and str(k) != "figures":
                for kk, vv in _find_keys(v, names, p).items():
                    found.setdefault(kk, []).extend(vv)
    return found


def _setup_differences(ds, config: dict) -> list[str]:
    lines = []
    got: dict[str, list[str]] = {}
    if ds is not None and _n(ds):
        for key, name in (("N", "N"), ("n", "N"), ("omega", "omega")):
            if key in ds.variables:
                got.setdefault(name, []).extend(
                    str(int(v)) if name == "N" else fmt(v) for v in _values(ds, key)
                )
        if "G_storage_period" in ds.variables:
            arr = np.asarray(ds["G_storage_period"].values, dtype=float)
            if arr.ndim == 2:
                got["periods"] = [str(int(k)) for k in np.unique(np.isfinite(arr).sum(axis=1))]
    cfgvals = _find_keys(
        config, {"N", "n", "T_th", "dphi", "dt", "periods", "omega", "phi_init", "history"}
    )
    for key in ("N", "T_th", "dphi", "dt", "phi_init"):
        if key in cfgvals and key not in got:
            got[key] = sorted(
                {
                    (str(int(v)) if key == "N" else fmt(float(v)))
                    for _p, v in cfgvals[key]
                    if isinstance(v, (int, float))
                }
            )
    for key, paper in PAPER_SETUP.items():
        vals = got.get(key)
        if not vals:
            pv = str(int(paper)) if key == "N" else fmt(paper)
            lines.append(f"- {key}: paper {pv}; ours not recorded in dataset/config")
            continue
        uniq = sorted(set(vals), key=float)
        same = all(_close(float(v), paper) for v in uniq)
        pv = str(int(paper)) if key == "N" else fmt(paper)
        if not same:
            lines.append(f"- {key}: paper {pv}, ours {', '.join(uniq)}")
    if "periods" in got:
        lines.append(
            f"- periods per run: {', '.join(got['periods'])} (paper: not stated; "
            "G from the measured period)"
        )
    if "history" in cfgvals:
        vals = sorted({str(v) for _p, v in cfgvals["history"]})
        if any(v != "paper" for v in vals):
            lines.append(
                f"- tangential history rule: {', '.join(vals)} (paper: freeze while sliding, Eq. 7)"
            )
    return lines


def _md_escape(s: str) -> str:
    return s.replace("|", "\\|").replace("\n", " ")


def _figure_caption(num: int, figures_dir: Path | None) -> tuple[str, Path | None]:
    if figures_dir is None:
        return CAPTIONS[num], None
    png = figures_dir / f"fig{num:02d}.png"
    if not png.exists():
        return CAPTIONS[num], None
    try:
        from PIL import Image

        with Image.open(png) as im:
            desc = (getattr(im, "text", {}) or {}).get("Description")
        if desc:
            return re.sub(r"^Fig\. \d+\. ", "", desc), png
    except Exception:
        pass
    return CAPTIONS[num], png


def _wall_time(ds, extra: dict | None) -> tuple[float | None, str]:
    total, src = 0.0, []
    extra = extra or {}
    if isinstance(extra.get("wall_time_s"), (int, float)):
        total += float(extra["wall_time_s"])
        src.append("extra.wall_time_s")
    bench = extra.get("benchmarks") or []
    if isinstance(bench, (str, Path)):
        bench = [bench]
    nb = 0
    for b in bench:
        try:
            rows = Path(b).read_text().strip().splitlines()
            head = rows[0].split("\t")
            i = head.index("s")
            for r in rows[1:]:
                total += float(r.split("\t")[i])
            nb += 1
        except (OSError, ValueError, IndexError):
            continue
    if nb:
        src.append(f"{nb} benchmark files")
    if ds is not None and "wall_time_s" in ds.variables:
        w = np.asarray(ds["wall_time_s"].values, dtype=float)
        if np.isfinite(w).any():
            total += float(np.nansum(w))
            src.append("dataset wall_time_s")
    return (total, ", ".join(src)) if src else (None, "")


def render(
    claim_list: list[Claim],
    ds,
    config: dict,
    analysis_dir,
    figures_dir=None,
    extra: dict | None = None,
    out_dir: Path | None = None,
) -> str:
    """The report text."""
    import yaml

    prov = provenance()
    L: list[str] = []
    L.append("# Reproduction report: Otsuki & Hayakawa, PRE 95, 062902 (2017)")
    L.append("")
    L.append(
        "*Discontinuous change of shear modulus for frictional jammed granular materials.* "
        "Generated by jamshear from the dataset and the analysis outputs; units "
        "d0 = m0 = k_n = tau = 1 (moduli in k_n)."
    )
    L.append("")
    counts = {
        v: sum(1 for c in claim_list if c.verdict.startswith(v))
        for v in (HOLDS, FAILS, "not tested")
    }
    L.append(
        f"Claims: {len(claim_list)}; holds: {counts[HOLDS]}, does not hold: "
        f"{counts[FAILS]}, not tested: {counts['not tested']}."
    )
    L.append("")
    L.append("## Summary")
    L.append("")
    L.append("| claim | where | paper | ours | verdict |")
    L.append("|---|---|---|---|---|")
    for c in claim_list:
        L.append(
            f"| `{c.key}` | {_md_escape(c.where)} | {_md_escape(c.paper)} | "
            f"{_md_escape(c.ours)} | **{_md_escape(c.verdict)}** |"
        )
    L.append("")
    L.append("## Claims")
    for c in claim_list:
        L.append("")
        L.append(f"### `{c.key}` ({c.where})")
        L.append("")
        L.append(f"- Claim: {c.statement}")
        L.append(f"- Paper: {c.paper}")
        L.append(f"- Ours: {c.ours}")
        L.append(f"- Criterion: {c.criterion}")
        L.append(f"- Verdict: **{c.verdict}**")
        for d in c.details:
            L.append(f"  - {d}")
    L.append("")
    L.append("## Differences from the paper")
    L.append("")
    diffs = [c for c in claim_list if not c.verdict.startswith(HOLDS)]
    if diffs:
        for c in diffs:
            L.append(f"- `{c.key}` ({c.where}): {c.verdict}. Paper: {c.paper}; ours: {c.ours}.")
    else:
        L.append("- Every claim tested holds by its criterion.")
    setup = _setup_differences(ds, config)
    if setup:
        L.append("")
        L.append("Set-up (paper Sec. II vs this run):")
        L.append("")
        L.extend(setup)
    L.append("")
    L.append("## Runs")
    L.append("")
    nrun = _n(ds) if ds is not None else 0
    L.append(f"- runs in the dataset: {nrun}")
    if ds is not None and nrun:
        for key in ("mu", "phi", "gamma0", "omega", "seed"):
            vals = _values(ds, key)
            if vals:
                L.append(f"- {key}: {len(vals)} values ({fmt(vals[0])} .. {fmt(vals[-1])})")
        po = _values(ds, "phi_offset")
        if po:
            L.append(f"- phi_offset: {len(po)} values ({fmt(po[0])} .. {fmt(po[-1])})")
    wt, src = _wall_time(ds, extra)
    L.append(
        f"- total wall time: {wt:.1f} s = {wt / 3600:.2f} h (from {src})"
        if wt is not None
        else "- total wall time: not recorded"
    )
    L.append("")
    L.append("## Provenance")
    L.append("")
    attrs = dict(ds.attrs) if ds is not None else {}
    L.append(
        f"- dataset: jamshear {attrs.get('jamshear_version', '?')}, git commit "
        f"{attrs.get('git_commit', '?')}, created {attrs.get('created_utc', '?')}"
    )
    L.append(f"- analysis: {analysis_dir}")
    L.append(
        f"- report: jamshear {__version__}, git commit {prov['git_commit']}, created "
        f"{prov['created_utc']}"
    )
    L.append("")
    L.append("## Figures")
    L.append("")
    fdir = Path(figures_dir) if figures_dir else None
    for n in range(1, 18):
        cap, png = _figure_caption(n, fdir)
        if png is not None:
            rel = png
            if out_dir is not None:
                try:
                    rel = Path(png).resolve().relative_to(out_dir.resolve())
                except ValueError:
                    import os

                    rel = Path(os.path.relpath(Path(png).resolve(), out_dir.resolve()))
            L.append(f"- [Fig. {n}]({rel.as_posix()}): {cap}")
        else:
            L.append(f"- Fig. {n}: {cap}" + (" (not drawn)" if fdir is not None else ""))
    L.append("")
    L.append("## Configuration")
    L.append("")
    cfg_text = (
        yaml.safe_dump(config, sort_keys=False)
        if config
        else (attrs.get("config") or "(none given)")
    )
    L.append("```yaml")
    L.append(str(cfg_text).rstrip())
    L.append("```")
    L.append("")
    return "\n".join(L)


def write_report(
    dataset_path,
    analysis_dir,
    config: dict | None,
    out_md,
    figures_dir=None,
    extra: dict | None = None,
) -> None:
    """Write the Markdown reproduction report to ``out_md`` atomically."""
    config = config or {}
    ds = _open_xr(dataset_path, "dataset")
    an = load_analysis(analysis_dir)
    cl = claims(dataset_path, analysis_dir, config, ds=ds, analysis=an)
    out_md = Path(out_md)
    text = render(cl, ds, config, analysis_dir, figures_dir, extra, out_dir=out_md.parent)
    with atomic_path(out_md) as tmp:
        tmp.write_text(text, encoding="utf-8")
