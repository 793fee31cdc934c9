"""Claims on the fitted numbers (exponents.json) and :func:`claims`, the list of every claim.

One claim per physical statement (:mod:`jamshear.report.verdict` has the rule):

* ``scaling_b1``, ``scaling_b2``, ``scaling_c`` -- Eq. 20; each is ONE claim with two
  rows, the Eq. E1 fit (LM) and the model-free estimate (``scaling_model_free``),
  combined by :func:`~.verdict.combine_estimates`. A1 is c (E1: F ~ x^-A1 at large x),
  so it is not a claim of its own; A0 is listed as a detail of ``scaling_c`` (it is
  comparable with the paper's only where b1 and b2 agree).
* ``eq23_a`` -- Eq. 23, needs a for >= 2 mu; ``eq22`` -- Eq. 22, the zero Z* of the
  line G0(Z0) against Z_iso = 3, needs >= 4 mu (2 degrees of freedom).
* ``fig14_crossing_<phi>`` -- App. B, the mu* where Q_peak changes sign, on a log scale.
"""

from __future__ import annotations

import math

import numpy as np

from jamshear import paper
from jamshear.figures.inputs import AnalysisData, load_analysis, open_xr
from jamshear.figures.select import fmt, mu_table
from jamshear.naming import close

from .claims_collapse import claim_collapse
from .claims_data import claims_fig1, claims_omega, pm
from .claims_phi_c import claim_continuous, claim_discontinuity, claim_phi_c
from .verdict import (
    A_TOL,
    CROSSING_FACTOR,
    EXPONENT_TOL,
    FAILS,
    INCONCLUSIVE,
    MIN_MU_A,
    MIN_MU_EQ22,
    MIN_POINTS_A,
    MIN_SAMPLES,
    Z_ISO_TOL,
    Band,
    Claim,
    Interval,
    Outcome,
    band_value,
    combine_estimates,
    interval_of,
    judge,
    judge_entry,
    not_tested,
)

_SCALING = {
    "b1": ("Eq. (20)", "exponent of mu in the crossover strain gamma_c ~ mu^b1 dphi^b2"),
    "b2": ("Eq. (20)", "exponent of phi - phi_c in the crossover strain"),
    "c": ("Eq. (20); App. E", "large-x decay F(x) ~ x^-c of the scaling function (c = A1 of E1)"),
}


def claims_scaling(exps: dict) -> list[Claim]:
    """b1, b2, c: the E1 fit and the model-free estimate as two rows of one claim each."""
    e1 = exps.get("scaling") or {}
    mf = exps.get("scaling_model_free") or {}
    out = []
    for name, (where, what) in _SCALING.items():
        band = band_value(name, EXPONENT_TOL)
        c = Claim(
            f"scaling_{name}",
            where,
            f"{name}: {what}",
            pm(paper.value(name), paper.stderr(name)),
            band=band.text,
            criterion=f"interval of each estimate inside [{band.low:.3g}, {band.high:.3g}] "
            f"(paper ± max(2 x stderr, {EXPONENT_TOL:g})); rows: Eq. E1 fit, model-free "
            "(gamma_c regression); decided only where the tested rows agree",
        )
        rows = []
        c.band_range = band
        for label, blk in (("E1 fit", e1), ("model-free", mf)):
            entry = blk.get(name)
            if entry is None and name == "c":
                entry = blk.get("A1")
            o = judge_entry(entry, band)
            c.rows.append((label, interval_of(entry)[1], o))
            if o.verdict.startswith("not tested") and blk.get("reason"):
                o.verdict = not_tested(str(blk["reason"]))
            n = blk.get("n_points")
            c.details.append(
                f"{label}: {o.ours or 'n/a'} -> {o.verdict}"
                + (f" ({o.decide})" if o.decide else "")
                + (f"; n_points = {n}" if n is not None else "")
            )
            if o.decide:
                o.decide = f"{label}: {o.decide}"
            rows.append(o)
        c.set(combine_estimates(rows))
        c.ours = "; ".join(
            f"{lab}: {o.ours or 'n/a'}" for lab, o in zip(("E1", "model-free"), rows, strict=True)
        )
        if name == "c":
            a0, a0iv, a0e, _ = interval_of(e1.get("A0"))
            a0s = a0iv.text() if a0iv is not None else pm(a0, a0e)
            c.details.append(
                f"A0 (E1) = {a0s}, paper {pm(paper.value('A0'), paper.stderr('A0'))}: a detail, "
                "not a claim (A0 is comparable with the paper's only where b1 and b2 agree)"
            )
        out.append(c)
    return out


def claim_a(exps: dict) -> Claim:
    band = band_value("a", A_TOL)
    c = Claim(
        "eq23_a",
        "Eq. (23), Fig. 9 inset",
        "G_lin - G0 ~ (phi - phi_c)^a with a almost independent of mu",
        pm(paper.value("a"), paper.stderr("a")),
        band=band.text,
        criterion=f"interval of the overall a (over mu) inside [{band.low:.3g}, "
        f"{band.high:.3g}] (paper ± max(2 x stderr, {A_TOL:g})); needs a for >= {MIN_MU_A} mu",
    )
    ab = exps.get("a") or {}
    per = {
        m: e
        for m, e in (ab.get("per_mu") or {}).items()
        if math.isfinite(interval_of(e)[0])
        and (not isinstance(e, dict) or (e.get("n_points") or MIN_POINTS_A) >= MIN_POINTS_A)
    }
    for m, (av, ae) in mu_table(ab.get("per_mu")).items():
        c.details.append(f"mu = {fmt(m)}: a = {pm(av, ae)}")
    if len(per) < MIN_MU_A:
        c.verdict = not_tested(
            f"a fitted on >= {MIN_POINTS_A} points for {len(per)} mu; need >= {MIN_MU_A} mu"
        )
        return c
    c.set(judge_entry(ab.get("overall"), band))
    return c


def _line_zero(x, y, sx, sy) -> tuple[float, float, int]:
    """Z* - Z_iso = -b/k of the weighted line y = k x + b, with its error; and its dof."""
    A = np.column_stack([x, np.ones_like(x)])
    k0 = np.linalg.lstsq(A, y, rcond=None)[0][0]
    w = 1.0 / (sy**2 + (k0 * sx) ** 2)  # effective variance: errors in Z0 and G0
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    k, b = cov @ (A.T @ (w * y))
    dof = len(x) - 2
    chi2 = float(np.sum(w * (y - A @ np.array([k, b])) ** 2)) / dof
    cov = cov * max(1.0, chi2)
    z = -b / k
    gz = np.array([b / k**2, -1.0 / k])
    return float(z), float(math.sqrt(max(gz @ cov @ gz, 0.0))), dof


def claim_eq22(exps: dict) -> Claim:
    zi = float(paper.RESULTS["Z_iso"])
    c = Claim(
        "eq22",
        "Eq. (22), Fig. 7",
        f"G0(mu) is proportional to Z0(mu) - Z_iso, Z_iso = {zi:g}",
        f"G0 = k (Z0 - {zi:g}): the line reaches G0 = 0 at Z* = Z_iso",
        band=f"|Z* - {zi:g}| <= {Z_ISO_TOL:g}",
        criterion=f"free line G0 = k (Z0 - {zi:g}) + b over mu > 0, weighted by the G0 and Z0 "
        f"intervals (effective variance); Z* = {zi:g} - b/k; needs >= {MIN_MU_EQ22} mu "
        f"(2 degrees of freedom); band |Z* - {zi:g}| <= {Z_ISO_TOL:g}",
    )
    g0, z0 = exps.get("G0") or {}, exps.get("Z0") or {}
    pts = []
    for k, ge in g0.items():
        try:
            mu = float(k)
        except ValueError:
            continue
        ze = next((v for kk, v in z0.items() if _num(kk) is not None and close(_num(kk), mu)), None)
        gv, giv, gerr, _ = interval_of(ge)
        zv, ziv, zerr, _ = interval_of(ze)
        if mu > 0 and math.isfinite(gv) and math.isfinite(zv):
            sg = giv.half_width if giv is not None else gerr
            sz = ziv.half_width if ziv is not None else zerr
            n = min(giv.n_samples if giv else 1, ziv.n_samples if ziv else 1)
            pts.append((mu, zv - zi, gv, sz, sg, n))
            c.details.append(f"mu = {fmt(mu)}: G0 = {pm(gv, sg)} k_n, Z0 = {pm(zv, sz, 4)}")
    if len(pts) < MIN_MU_EQ22:
        c.verdict = not_tested(f"G0 and Z0 for {len(pts)} mu > 0; need >= {MIN_MU_EQ22}")
        return c
    _mu, x, y, sx, sy, ns = (np.array(v, dtype=float) for v in zip(*pts, strict=True))
    if not (np.isfinite(sx).all() and np.isfinite(sy).all() and (sy > 0).all()):
        c.verdict = not_tested("no interval over samples (nor stderr) on every G0 and Z0")
        return c
    if np.ptp(x) == 0:
        c.verdict = not_tested("all Z0 equal")
        return c
    z, ez, dof = _line_zero(x, y, sx, sy)
    if not (math.isfinite(z) and math.isfinite(ez)):
        c.verdict = not_tested("the fitted G0(Z0) line has no zero (slope 0)")
        return c
    n = int(ns.min())
    iv = Interval(zi + z, zi + z - ez, zi + z + ez, n, "line fit" if n >= MIN_SAMPLES else "stderr")
    c.ours = f"Z* = {iv.text(4)}, {len(x)} mu, {dof} dof"
    c.set(judge(iv, Band(zi - Z_ISO_TOL, zi + Z_ISO_TOL)))
    return c


def _num(k) -> float | None:
    try:
        return float(k)
    except (TypeError, ValueError):
        return None


def _paper_crossings(exps: dict) -> dict[float, float]:
    tab = (exps.get("paper") or {}).get("crossing_mu") or paper.RESULTS["crossing_mu"]
    return {float(k): float(v) for k, v in tab.items() if _num(k) is not None and _num(v)}


def _log_interval(iv: Interval) -> Interval:
    lo = math.log10(iv.low) if iv.low > 0 else -math.inf
    return Interval(math.log10(iv.value), lo, math.log10(iv.high), iv.n_samples, iv.method)


def claims_crossing(exps: dict) -> list[Claim]:
    out = []
    cm, qp = exps.get("crossing_mu") or {}, exps.get("Q_peak") or {}
    for phi, pv in sorted(_paper_crossings(exps).items()):
        lb = math.log10(CROSSING_FACTOR)
        band = Band(math.log10(pv) - lb, math.log10(pv) + lb)
        c = Claim(
            f"fig14_crossing_{phi:g}",
            "App. B, Fig. 14",
            f"Q_peak changes sign from > 0 (second plateau) to < 0 as mu increases, "
            f"near mu ~ {pv:g} at phi = {phi:g}",
            f"mu* ~ {pv:g}",
            band=f"mu* in [{pv / CROSSING_FACTOR:.3g}, {pv * CROSSING_FACTOR:.3g}]",
            criterion=f"interval of log10 mu* inside log10 {pv:g} ± log10 {CROSSING_FACTOR:g}; "
            "inconclusive where a Q_peak next to the crossing has an interval containing 0",
        )
        table = next((v for k, v in qp.items() if _num(k) is not None and close(_num(k), phi)), {})
        q = {}
        for k, e in (table or {}).items():
            m = _num(k)
            v, iv, _e, _r = interval_of(e)
            if m is not None and m > 0 and math.isfinite(v):
                q[m] = (v, iv)
        if not q:
            c.verdict = not_tested(f"no Q_peak at phi = {phi:g} in exponents.json")
            out.append(c)
            continue
        mus = sorted(q)
        c.details.append(
            "Q_peak: "
            + ", ".join(f"{fmt(m)}: {q[m][1].text() if q[m][1] else f'{q[m][0]:.3g}'}" for m in mus)
        )
        entry = next(
            (v for k, v in cm.items() if _num(k) is not None and close(_num(k), phi)), None
        )
        c.set(_crossing_outcome(c, entry, q, mus, pv, band))
        out.append(c)
    return out


def _straddling_zero(q: dict, mus: list) -> list:
    """The mu among ``mus`` whose Q_peak interval contains 0 (sign undecided)."""
    return [m for m in mus if q[m][1] is not None and q[m][1].low <= 0 <= q[m][1].high]


def _unbracketed(q: dict, mus: list, near: list) -> Outcome:
    """The crossing's outcome where mu* has no interval (the analysis brackets it by the
    crossings of the Q_peak interval ends, which needs an interval at every mu): below
    the sign change, a Q_peak interval that contains 0 leaves open where Q_peak first
    changes sign (inconclusive); Q_peaks of one sample (no interval) leave it untested."""
    below = [m for m in mus if m < near[0]] if near else []
    weak = _straddling_zero(q, below)
    single = [m for m in below if q[m][1] is None]
    if weak:
        return Outcome(
            INCONCLUSIVE,
            "Q_peak intervals contain 0 below the sign change (mu = "
            + ", ".join(fmt(m) for m in weak)
            + "): where Q_peak first changes sign is open; needs Q_peak intervals that "
            "exclude 0 there",
        )
    why = "no interval over samples"
    if single:
        why += ": one sample at mu = " + ", ".join(fmt(m) for m in single)
    return Outcome(not_tested(why))


def _crossing_outcome(c: Claim, entry, q: dict, mus: list, pv: float, band: Band) -> Outcome:
    ms, iv, e, reason = interval_of(entry)
    if math.isfinite(ms) and ms > 0:
        c.ours = f"mu* = {iv.text() if iv else pm(ms, e)}"
        near = [m for i, m in enumerate(mus[:-1]) if q[m][0] * q[mus[i + 1]][0] < 0]
        near = near[:1] + [mus[mus.index(near[0]) + 1]] if near else []
        weak = _straddling_zero(q, near)
        if weak:
            return Outcome(
                INCONCLUSIVE,
                "Q_peak errors larger than the values next to the crossing (mu = "
                + ", ".join(fmt(m) for m in weak)
                + "): needs Q_peak intervals that exclude 0 there",
            )
        if iv is None:
            if math.isfinite(e) and e > 0:
                iv = Interval(ms, ms - e, ms + e, 1, "fit stderr only")
            else:
                return _unbracketed(q, mus, near)
        return judge(_log_interval(iv), band, "decades")
    c.ours = f"no sign change over mu = {fmt(mus[0])} .. {fmt(mus[-1])}"
    if not (len(mus) >= 2 and mus[0] < pv / CROSSING_FACTOR and mus[-1] > pv * CROSSING_FACTOR):
        return Outcome(
            not_tested(
                f"mu range {fmt(mus[0])} .. {fmt(mus[-1])} does not bracket the paper's mu* band"
            )
        )
    ivs = [q[m][1] for m in mus]
    if all(v is not None and v.n_samples >= MIN_SAMPLES for v in ivs):
        same = all(v.low > 0 for v in ivs) or all(v.high < 0 for v in ivs)
        if same:
            return Outcome(FAILS)
        return Outcome(INCONCLUSIVE, "some Q_peak intervals contain 0: needs smaller Q_peak errors")
    return Outcome(
        INCONCLUSIVE,
        f"needs Q_peak intervals over >= {MIN_SAMPLES} samples"
        + (f" ({reason})" if reason else ""),
    )


def claims(
    dataset_path,
    analysis_dir,
    config: dict | None,
    *,
    ds=None,
    analysis: AnalysisData | None = None,
    systematics: dict | None = None,
    systematics_link: str | None = None,
) -> list[Claim]:
    """Evaluate every claim of the paper against the dataset and analysis outputs.

    ``systematics``: the summary of ``jamshear systematics`` (docs/systematics.md), if
    any: the scaling claims and the continuous onset get their "systematics:" line, and
    a "does not hold" that an axis can move into the band becomes inconclusive
    (:func:`.systematics.apply_systematics`)."""
    config = config or {}
    if ds is None:
        ds = open_xr(dataset_path, "dataset")
    an = analysis or load_analysis(analysis_dir)
    exps = an.exponents or {}
    b2c = paper.value("b2") * paper.value("c")
    out = claims_fig1(ds, config)
    out.append(claim_discontinuity(ds, an, config))
    out.append(claim_continuous(ds, an, b2c))
    out += claims_scaling(exps)
    out.append(claim_collapse(ds, an, config))
    out.append(claim_a(exps))
    out.append(claim_eq22(exps))
    out += claims_crossing(exps)
    out.append(claim_phi_c(an))
    out += claims_omega(ds, an, config)
    if systematics:
        from .systematics import apply_systematics

        apply_systematics(
            out, systematics, **({"link": systematics_link} if systematics_link else {})
        )
    return out
