"""Claims on the fitted numbers (exponents.json) and :func:`claims`, the list of every claim.

Each claim is a :class:`~jamshear.report.verdict.Claim` with the paper's statement, our
number, the criterion and the verdict (see :mod:`jamshear.report.verdict`).
"""

from __future__ import annotations

import math

import numpy as np

from jamshear.analysis import crossing_mu
from jamshear.figures.inputs import (
    AnalysisData,
    load_analysis,
    open_xr,
)
from jamshear.figures.select import fmt, mu_table, val
from jamshear.naming import close
from jamshear.paper import RESULTS

from .claims_data import (
    claim_continuous,
    claim_discontinuous,
    claim_phi_c,
    claims_eq16,
    claims_omega,
)
from .verdict import (
    CROSSING_FACTOR,
    FAILS,
    HOLDS,
    N_SIGMA,
    Claim,
    compare_value,
    not_tested,
    paper_number,
    pm,
)


def claims_scaling(exps: dict) -> list[Claim]:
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
        pv, pe = paper_number(exps, name)
        c = Claim(
            f"scaling_{name}",
            where[name],
            f"{name}: {what[name]} (fit of Eq. 17 with E1)",
            pm(pv, pe),
            criterion=f"|ours - paper| <= {N_SIGMA:g} sqrt(sigma_ours^2 + sigma_paper^2)",
        )
        v, e = val(sc.get(name))
        if not math.isfinite(v):
            reason = sc.get("reason") or "no fitted value in exponents.json"
            c.verdict = not_tested(str(reason))
        else:
            c.verdict, z = compare_value(v, e, pv, pe)
            c.ours = pm(v, e)
            c.details.append(
                f"distance {z:.2g} combined sigma; n_points = "
                f"{sc.get('n_points', '?')}, chi2_red = {sc.get('chi2_red', '?')}"
            )
        out.append(c)
    return out


def claim_a(exps: dict) -> Claim:
    pv, pe = paper_number(exps, "a")
    c = Claim(
        "eq23_a",
        "Eq. (23), Fig. 9 inset",
        "G_lin - G0 ~ (phi - phi_c)^a with a almost independent of mu",
        pm(pv, pe),
        criterion=f"overall a (mean over mu): |ours - paper| <= {N_SIGMA:g} combined sigma",
    )
    ab = exps.get("a") or {}
    v, e = val(ab.get("overall"))
    for m, (av, ae) in mu_table(ab.get("per_mu")).items():
        c.details.append(f"mu = {fmt(m)}: a = {pm(av, ae)}")
    if not math.isfinite(v):
        c.verdict = not_tested(str(ab.get("reason") or "no overall a in exponents.json"))
        return c
    c.verdict, z = compare_value(v, e, pv, pe)
    c.ours = pm(v, e)
    c.details.append(f"distance {z:.2g} combined sigma")
    return c


def claim_eq22(exps: dict) -> Claim:
    c = Claim(
        "eq22",
        "Eq. (22), Fig. 7",
        "G0(mu) is proportional to Z0(mu) - Z_iso, Z_iso = 3",
        "G0 = k (Z0 - 3), a line through the origin",
        criterion=f"a free linear fit G0 = k (Z0 - 3) + b over mu > 0 gives |b| <= "
        f"{N_SIGMA:g} sigma_b (needs >= 3 mu)",
    )
    g0 = mu_table(exps.get("G0"))
    z0 = mu_table(exps.get("Z0"))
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
    c.ours = f"k = {pm(k, sk)}, b = {pm(b, sb)} k_n ({len(x)} mu)"
    c.verdict = HOLDS if abs(b) <= N_SIGMA * sb else FAILS
    sl = val((exps.get("G0_vs_Z0") or {}).get("slope"))
    if math.isfinite(sl[0]):
        c.details.append(f"slope through the origin (exponents.json): {pm(*sl)} k_n")
    return c


def claims_crossing(exps: dict, config: dict) -> list[Claim]:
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
        paper_tab = {float(k): float(v) for k, v in RESULTS["crossing_mu"].items()}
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
        table = next((mu_table(v) for k, v in qp.items() if close(float(k), phi)), {})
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
        entry = next((v for k, v in cm.items() if close(float(k), phi)), None)
        ms = val(entry)[0] if entry is not None else math.nan
        if not math.isfinite(ms):
            ms = float(crossing_mu(mus, qs))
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
        ds = open_xr(dataset_path, "dataset")
    an = analysis or load_analysis(analysis_dir)
    exps = an.exponents or {}
    out = [claim_discontinuous(an), claim_continuous(ds, an, exps)]
    out += claims_eq16(ds, an, config)
    out += claims_scaling(exps)
    out.append(claim_a(exps))
    out.append(claim_eq22(exps))
    out += claims_crossing(exps, config)
    out += claims_omega(ds, an, config)
    out.append(claim_phi_c(an))
    return out


# --------------------------------------------------------------------------- the report
