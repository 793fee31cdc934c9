"""docs/paper_conditions.md: b1, b2, c at the paper's own conditions (issue 31).

The pieces of :mod:`jamshear.pipeline.paper_conditions` (one per sample and mu) that
have finished, live or archived, are joined into one sample; b1, b2, c come from both
estimators of the default report (the Eq. E1 fit and the model-free gamma_c regression,
:func:`jamshear.analysis.systematics.intervals`: intervals over the samples, widened by
phi_c -+ its error) and are judged by the report's rule against the paper's band
(:func:`jamshear.report.verdict.judge_entry`, decided only where the two estimates
agree). Where the two estimates disagree, the page shows the E1 fit's residuals per x
range and per curve (mu, phi - phi_c), each with the E1 refit without those points:
the points that drive the disagreement; and each mu's tail on the x = gamma0 /
gamma_c range the two mu share (:mod:`jamshear.analysis.tails`): whether one scaling
function holds past the crossover. A piece not yet run is listed with its cost; no
number is typed in by hand.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from jamshear import paper
from jamshear.naming import canon
from jamshear.report.verdict import (
    EXPONENT_TOL,
    INCONCLUSIVE,
    NOT_TESTED,
    Interval,
    band_value,
    combine_estimates,
    judge_entry,
    outcome_of,
)

__all__ = [
    "SUMMARY_SCHEMA",
    "TAILS_FIGURE",
    "apart_decide",
    "build_summary",
    "gap_reading",
    "render_markdown",
]

#: schema and version of the summary (results/paper-conditions/summary.json)
SUMMARY_SCHEMA = ("jamshear.paper_conditions", 1)
_ESTIMATES = (("E1", "E1 fit"), ("model_free", "model-free"))
#: the page's figure, relative to the page (:mod:`jamshear.figures.tails`)
TAILS_FIGURE = "gallery/paper_conditions_tails.png"


def _entry(e: Mapping[str, Any]) -> dict[str, Any]:
    """An :func:`~jamshear.analysis.systematics.intervals` entry as an exponents.json
    block (what the report's rule reads)."""
    if e.get("low") is None:
        return {"value": e.get("value")}
    return {
        "value": e["value"],
        "interval": {
            "low": e["low"],
            "high": e["high"],
            "n_samples": e["n_samples"],
            "method": e.get("method"),
        },
    }


def build_summary(
    all_pieces: Sequence[Any],
    root: str | Path = ".",
    archive: str | Path | None = None,
    ns_per_particle_step: float | None = None,
) -> dict[str, Any]:
    """The summary (schema :data:`SUMMARY_SCHEMA`): each piece (where it is read from,
    its estimated cost), the samples whose pieces have finished, b1, b2, c of both
    estimators with intervals and the verdicts, and the E1 residuals per x range and per
    curve."""
    from jamshear.analysis.second_plateau import second_plateau_summary
    from jamshear.analysis.systematics import (
        e1_residuals,
        e1_residuals_per_curve,
        estimator_gap,
        intervals,
        nest,
        per_sample,
    )
    from jamshear.analysis.tails import (
        collapse_by_window,
        collapse_rows,
        scaling_by_level,
        tail_c_per_mu,
        tail_collapse,
    )
    from jamshear.pipeline.cost import estimate
    from jamshear.pipeline.paper_conditions import combined_sample, scaling_settings
    from jamshear.provenance import provenance

    rows = []
    for p in all_pieces:
        core_h = estimate(p.cfg, ns_per_particle_step)["total"]
        rows.append(
            {
                "name": p.name,
                "config": str(p.path),
                "seed": p.seed,
                "mu": p.mu,
                "source": p.source,
                "detail": p.detail,
                "estimate_core_h": core_h,
            }
        )
    st = scaling_settings(all_pieces)
    sample = combined_sample(all_pieces, root, archive)
    out: dict[str, Any] = {
        "schema": SUMMARY_SCHEMA[0],
        "schema_version": SUMMARY_SCHEMA[1],
        "provenance": provenance(),
        "ns_per_particle_step": ns_per_particle_step,
        "pieces": rows,
        "samples": sample.seeds if sample is not None else [],
        "mu": sorted({p.mu for p in all_pieces if p.finished}),
        "exponents": None,
        "claims": {},
        "per_sample": [],
        "residuals": [],
        "residuals_per_curve": [],
        "tail_c_per_mu": {},
        "tail_collapse": [],
        "second_plateau": None,
        "collapse": [],
        "collapse_claim": None,
        "by_level": [],
        "tail_rule": {},
    }
    if sample is None:
        return out
    ex = nest(intervals(sample, st))
    out["exponents"] = ex
    gaps = estimator_gap(sample, st)
    for name in ("b1", "b2", "c"):
        band = band_value(name, EXPONENT_TOL)
        parts = []
        claim = {"paper": paper.value(name), "band": [band.low, band.high], "rows": []}
        for key, label in _ESTIMATES:
            o = judge_entry(_entry(ex.get(key, {}).get(name, {})), band)
            o.verdict = o.verdict.replace(" in exponents.json", "")  # not read from one here
            parts.append(o)
            claim["rows"].append({"estimate": label, "ours": o.ours, "verdict": o.verdict})
        c = combine_estimates(parts)
        if outcome_of(c.verdict) == NOT_TESTED:  # say why each estimate is not tested
            c.verdict = "; ".join(dict.fromkeys(o.verdict for o in parts))
        gap = {k: gaps[name][k] for k in ("value", "low", "high", "n_samples")}
        claim["gap"] = {**gap, "reading": gap_reading(gap, EXPONENT_TOL)}
        if outcome_of(c.verdict) == INCONCLUSIVE and claim["gap"]["reading"] == "apart":
            c.decide = apart_decide(parts, claim["gap"])
        claim["verdict"], claim["decide"] = c.verdict, c.decide
        out["claims"][name] = claim
    out["per_sample"] = per_sample(sample, st)
    out["tail_c_per_mu"] = tail_c_per_mu(sample, st)
    out["tail_collapse"] = tail_collapse(sample, st)
    out["second_plateau"] = second_plateau_summary(sample, st)
    out["collapse"] = collapse_rows(sample, st)
    out["collapse_claim"] = collapse_claim_entry(collapse_by_window(sample, st))
    out["by_level"] = scaling_by_level(sample, st)
    out["tail_rule"] = {"x_min": st["scaling_tail_x_min"], "dphi_max": st["scaling_tail_dphi_max"]}
    out["residuals"] = e1_residuals(sample, st)
    out["residuals_per_curve"] = e1_residuals_per_curve(
        sample, st, _offsets(all_pieces), _snap_tolerance(all_pieces)
    )
    return out


def collapse_claim_entry(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The collapse claim (:mod:`jamshear.report.claims_collapse`) as a summary block:
    verdict, decide, ours, the x range on which one F holds and the windows' rows."""
    from .claims_collapse import claim_collapse_of_rows, collapse_range

    c = claim_collapse_of_rows(rows)
    rng = collapse_range(rows)
    return {
        "key": c.key,
        "verdict": c.verdict,
        "decide": c.decide,
        "ours": c.ours,
        "band": c.band,
        "holds_on": list(rng) if rng is not None else None,
        "windows": [dict(r) for r in rows],
        "details": list(c.details),
    }


def _collapse_section(cc: Mapping[str, Any] | None) -> list[str]:
    """The page's section on the collapse claim (one F for every mu, no exponent)."""
    if not cc:
        return []
    out = [
        "",
        "## One scaling function for every mu (the collapse as a claim)",
        "",
        "Fig. 5's claim itself, with no fitted exponent: on x = gamma0 / gamma_c(curve) "
        "each mu's points (every phi - phi_c) give F at the middle of each x window (a "
        "line in ln(1/F - 1) against ln x through the window's points), and a larger "
        f"mu's F over the smallest mu's must be 1: band {cc['band']}, fixed with the "
        "claim; the verdict over every window and mu (one window that fails refutes one "
        "F). Intervals over the samples (paired), widened by phi_c -+ its error.",
        "",
        "| mu / mu_low | x window | points per mu | F ratio | verdict |",
        "|---|---|---|---|---|",
    ]
    from .claims_collapse import _outcome

    for r in cc["windows"]:
        o = _outcome(r)
        n = ", ".join(f"{v}" for v in (r.get("n_points") or {}).values())
        out.append(
            f"| {_fmt(r['mu_high'])} / {_fmt(r['mu_low'])} | {r['window'][0]:g}-"
            f"{r['window'][1]:g} | {n} | {o.ours} | {o.verdict} |"
        )
    rng = cc.get("holds_on")
    where = f"one F holds on x = {rng[0]:g}-{rng[1]:g}" if rng else "one F holds on no window"
    verdict = cc["verdict"] + (f" ({cc['decide']})" if cc.get("decide") else "")
    out += ["", f"Verdict: **{verdict}**; {where}."]
    return out


def _offsets(all_pieces: Sequence[Any]) -> list[float]:
    """The nominal phi - phi_c of the pieces' figure blocks (the curves of the page)."""
    offs = set()
    for p in all_pieces:
        for fig in (p.cfg.get("figures") or {}).values():
            for block in (fig or {}).get("runs") or []:
                offs.update(float(o) for o in block.get("phi_offset") or [])
    return sorted(offs)


def apart_decide(parts: Sequence[Any], gap: Mapping[str, Any]) -> str:
    """What decides an exponent whose two estimates are apart: each estimate's own
    verdict, and their agreement. While they are apart no width decides it (a narrower
    interval of one estimate does not bring the other to it), so the half-width each
    would need is not the line."""
    own = "; ".join(f"{lbl}: {o.verdict}" for (_, lbl), o in zip(_ESTIMATES, parts, strict=True))
    now = _gap_text({**gap, "reading": ""}).rstrip(", ")
    return f"{own}; decided once the estimates agree (E1 - model-free {now} now)"


def _snap_tolerance(all_pieces: Sequence[Any]) -> float:
    """How far a piece's run may lie from its nominal offset: the widest
    :func:`jamshear.pipeline.sweep.snap_tolerance` over the pieces' mu (their saved
    compression states)."""
    from jamshear.pipeline.sweep import snap_tolerance

    return max((snap_tolerance(p.cfg, p.mu) for p in all_pieces), default=0.0)


def gap_reading(gap: Mapping[str, Any], tol: float) -> str:
    """How far apart the two estimates are, from the paired interval of E1 minus
    model-free: "apart" where the whole interval lies beyond +-``tol`` (the band's
    half-width: a gap that size can put one estimate in the band and the other out),
    "agree" where it lies within, "unresolved" where it straddles +-``tol``, "no
    interval" without samples to spread over."""
    lo, hi = gap.get("low"), gap.get("high")
    if lo is None or hi is None:
        return "no interval"
    if lo > tol or hi < -tol:
        return "apart"
    if -tol <= lo and hi <= tol:
        return "agree"
    return "unresolved"


def _fmt(x: Any, digits: int = 3) -> str:
    return f"{x:.{digits}g}" if isinstance(x, (int, float)) and math.isfinite(x) else "-"


def render_markdown(summary: Mapping[str, Any]) -> str:
    """docs/paper_conditions.md from the summary."""
    pieces = summary["pieces"]
    done = [p for p in pieces if p["source"] in ("live", "archived")]
    left = sum(p["estimate_core_h"] for p in pieces if p not in done)
    total = sum(p["estimate_core_h"] for p in pieces)
    ns = summary.get("ns_per_particle_step")
    speed = f"{ns:g} ns per particle-step" if ns else "the configs' cost.ns_per_particle_step"
    out = [
        "# b1, b2, c and the collapse at the paper's own conditions",
        "",
        "<!-- generated by `jamshear paper-conditions` (jamshear.report.paper_conditions); "
        "do not edit by hand -->",
        "",
        "The Eq. 17 set at the paper's N = 4000 and omega = 1e-4 on every block (the "
        "paper's Fig. 5 offsets phi - phi_c = 1e-4 ... 3e-2 and its x range 0.1 ... 30, "
        "the x >> 1 tail at gamma0 = 1e-3, 5e-3, Fig. 9's gamma0 = 1e-7), mu = 0.01 and "
        "0.1, 2 periods per run with the second measured (docs/periods.md at this "
        "omega), each sample with its own packing, compressions and phi_c (scanned at "
        "the default's omega = 2e-3). It runs in pieces, one per sample and mu "
        "(config/paper-conditions/), each a few hours on 2 cores; a finished piece is "
        "archived (docs/archive/), and this page combines the pieces that have "
        "finished, live or archived.",
        "",
        "```sh",
        "snakemake --cores 2 results/paper-conditions/s1-mu0.01/dataset.nc "
        "--configfile config/paper-conditions/s1-mu0.01.yaml",
        "jamshear archive config/paper-conditions/s1-mu0.01.yaml   # once it has finished",
        "jamshear paper-conditions                                  # this page",
        "```",
        "",
        "On a cluster every piece at once: the same targets with `--profile profiles/slurm` "
        "(docs/slurm.md); the pieces share no job but a sample's prepare, so they run "
        f"side by side. Cost at {speed}: {total:.1f} core-hours in all, "
        f"{left:.1f} still to run.",
        "",
        "## Pieces",
        "",
        "| piece | sample | mu | read from | estimate (core-h) |",
        "|---|---|---|---|---|",
    ]
    for p in pieces:
        src = p["source"] + (f" ({p['detail']})" if p["detail"] else "")
        out.append(
            f"| {p['name']} | {p['seed']} | {p['mu']:g} | {src} | {p['estimate_core_h']:.2f} |"
        )
    out += ["", "## b1, b2, c", ""]
    if not summary["claims"]:
        out += ["No piece has finished yet: no number to show.", ""]
        return "\n".join(out)
    out += [
        f"Samples: {', '.join(str(s) for s in summary['samples'])}; mu: "
        f"{', '.join(f'{m:g}' for m in summary['mu'])}. Intervals over the samples "
        "(jackknife-t below 8), widened by phi_c -+ its error; the verdict by the "
        "report's rule (each interval inside the paper's band, decided only where "
        "the estimates agree). E1 - model-free: the gap of the two estimates refitted "
        "on the same replicates (paired), apart where its whole interval lies beyond "
        f"+-{EXPONENT_TOL:g} (the bands' half-width), agree where within, else unresolved.",
        "",
        "| exponent | paper (band) | E1 fit | model-free | E1 - model-free | verdict |",
        "|---|---|---|---|---|---|",
    ]
    for name, c in summary["claims"].items():
        e1, mf = (r["ours"] or "n/a" for r in c["rows"])
        verdict = c["verdict"] + (f" ({c['decide']})" if c["decide"] else "")
        out.append(
            f"| {name} | {c['paper']:g} ([{c['band'][0]:.3g}, {c['band'][1]:.3g}]) | "
            f"{e1} | {mf} | {_gap_text(c.get('gap') or {})} | {verdict} |"
        )
    out += _per_sample_table(summary.get("per_sample") or [], summary["claims"])
    out += _collapse_section(summary.get("collapse_claim"))
    per_mu = summary.get("tail_c_per_mu") or {}
    if per_mu:
        rule = summary.get("tail_rule") or {}
        out += [
            "",
            "c of each mu alone (the model-free tail, x = gamma0 / gamma_c(curve) >= "
            f"{_fmt(rule.get('x_min'))} at dphi <= {_fmt(rule.get('dphi_max'))}, over the "
            "samples that have that mu): one scaling function for every mu needs one tail "
            "slope; tails of different slope cannot be collapsed by any b1, and the E1 fit "
            "then bends b1 to reconcile them (tests/analysis/test_systematics_shift.py: on "
            "Eq. 17 data with a steeper tail at one mu, E1's b1 falls below 1 while the "
            "model-free b1, set by the crossovers alone, stays at 1).",
            "",
            "| mu | c (model-free tail) |",
            "|---|---|",
        ]
        out += [f"| {mu} | {_interval_text(e)} |" for mu, e in per_mu.items()]
    out += _collapse_table(summary.get("tail_collapse") or [])
    out += _level_table(summary.get("by_level") or [])
    out += _plateau_section(summary.get("second_plateau"))
    out += _residual_table(
        "The E1 fit's residuals, ln(G / G_lin) minus ln F at the fitted b1, b2, A0, A1, "
        "per range of x = gamma0 / (mu dphi), and the E1 refit on every point outside "
        "the range (all samples, no interval): where E1 and the model-free estimate "
        "disagree, a range with large mean residuals strains the scaling form, and a "
        "range whose removal moves an exponent is the one that sets it.",
        ["x range"],
        [(f"[{_fmt(r['x_low'])}, {_fmt(r['x_high'])})", r) for r in summary["residuals"]],
    )
    out += _residual_table(
        "The same per curve G(gamma0) of one mu and phi - phi_c (its samples together): "
        "means of opposite sign at small and large offsets of one mu are a b2 (or a "
        "phi_c) that does not bring the offsets onto one curve; a mean that follows mu "
        "is b1.",
        ["mu", "phi - phi_c"],
        [
            (f"{r['mu']:g} | {r['phi_offset']:g}", r)
            for r in summary.get("residuals_per_curve") or []
        ],
    )
    out.append("")
    return "\n".join(out)


def _per_sample_table(
    rows: Sequence[Mapping[str, Any]], claims: Mapping[str, Mapping[str, Any]]
) -> list[str]:
    """Each sample alone (:func:`jamshear.analysis.systematics.per_sample`), and per
    exponent whether every sample with a value lies on one side of the paper's band (or
    inside it): a verdict that one sample would reverse is not one."""
    if not rows:
        return []
    out = [
        "",
        "Each sample alone (no interval): a reading that one sample reverses was never a "
        "verdict. A sample without every mu of the study has no values (its fit would be "
        "another one).",
        "",
        "| sample | mu | E1 b1 | E1 b2 | E1 c | model-free b1 | model-free b2 | model-free c |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        vals = [_fmt(r[e][q]) for e, _ in _ESTIMATES for q in ("b1", "b2", "c")]
        mus = ", ".join(f"{m:g}" for m in r["mu"])
        out.append(f"| {r['seed']} | {mus} | " + " | ".join(vals) + " |")
    out.append("")
    for e, label in _ESTIMATES:
        sides = []
        for q, c in claims.items():
            lo, hi = c["band"]
            v = [r[e][q] for r in rows if r[e][q] is not None]
            if not v:
                continue
            n = Counter("below" if x < lo else "above" if x > hi else "inside" for x in v)
            sides.append(
                f"{q} {next(iter(n))} the band in all {len(v)} samples"
                if len(n) == 1
                else f"{q} "
                + ", ".join(f"{k} in {m}" for k, m in sorted(n.items()))
                + " (the samples disagree on the side)"
            )
        if sides:
            out.append(f"- {label}: " + "; ".join(sides) + ".")
    return out


def _collapse_table(pairs: Sequence[Mapping[str, Any]]) -> list[str]:
    """The tails of two mu on the x range both cover (:func:`jamshear.analysis.tails.
    tail_collapse`): each mu's slope and height, and what one F requires of them."""
    if not pairs:
        return []
    out = [
        "",
        f"![G/G_lin against gamma0 / gamma_c per mu]({TAILS_FIGURE})",
        "",
        "The model-free collapse above: G/G_lin of every curve against x = gamma0 / "
        "gamma_c(curve), one colour per mu (no exponent enters x: on one F every "
        "curve of every mu lies on one line); shaded, the x range the table below "
        "compares the two mu on.",
        "",
        "The tails of two mu compared on the x = gamma0 / gamma_c(curve) range both "
        "cover (each mu's tail covers its own: its c above is a slope over different x): "
        "on one scaling function F the two coincide, so the slope difference is 0 and "
        "the ratio of the heights F = G/G_lin at the range's geometric middle x_ref is "
        "1. Intervals over the samples that have both mu, paired.",
        "",
        "| mu | x range (x_ref) | points | slope c on it | F at x_ref |",
        "|---|---|---|---|---|",
    ]
    for p in pairs:
        win = f"[{_fmt(p['x_window'][0])}, {_fmt(p['x_window'][1])}] ({_fmt(p['x_ref'])})"
        for tag in ("low", "high"):
            m = p[f"mu_{tag}"]
            n = (p.get("n_points") or {}).get(canon(m), "-")
            out.append(
                f"| {m:g} | {win} | {n} | {_interval_text(p[f'c_{tag}'])} | "
                f"{_interval_text(p[f'F_{tag}'])} |"
            )
        out.append(
            f"| {p['mu_high']:g} vs {p['mu_low']:g} | | | difference "
            f"{_interval_text(p['c_diff'])} | ratio {_interval_text(p['F_ratio'])} "
            f"({_one_f(p)}) |"
        )
    each = [
        f"{p['mu_high']:g} vs {p['mu_low']:g}, sample {s}: difference {_fmt(v['c_diff'])}, "
        f"ratio {_fmt(v['F_ratio'])}"
        for p in pairs
        for s, v in (p.get("per_sample") or {}).items()
    ]
    if each:
        out += ["", "Each sample alone: " + "; ".join(each) + "."]
    return out


def _level_table(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """b1, b2 of the crossings at each level of G/G_lin
    (:func:`jamshear.analysis.tails.scaling_by_level`)."""
    if not rows:
        return []
    out = [
        "",
        "b1 and b2 of the model-free regression at each level F of G/G_lin: ln gamma_F = "
        "const + b1 ln mu + b2 ln dphi, gamma_F where each curve crosses F (at 1/2 the "
        "model-free estimate above). One F makes every level's b1, b2 the crossover's; "
        "a b1 that moves with the level is a nonlinear branch whose mu-scaling is not "
        "the crossover's (tests/analysis/test_tails.py: flat on one F, falling where one "
        "mu's branch is steeper).",
        "",
        "| level F | curves | b1 | b1 minus b1 at 1/2 (paired) | the same, each sample "
        "alone | b2 |",
        "|---|---|---|---|---|---|",
    ]
    for i, r in enumerate(rows):
        each = ", ".join(f"{s}: {_fmt(v)}" for s, v in (r.get("b1_shift_per_sample") or {}).items())
        out.append(
            f"| {_fmt(r['level'])} | {r['n_curves']} | {_interval_text(r['b1'])} | "
            f"{_interval_text(r['b1_shift']) if i else '-'} | {each if i else '-'} | "
            f"{_interval_text(r['b2'])} |"
        )
    return out


def _plateau_section(sp: Mapping[str, Any] | None) -> list[str]:
    """The second plateau by App. B's index (:mod:`jamshear.analysis.second_plateau`):
    which curves have one, and both estimates without its region."""
    if not sp or not sp.get("curves"):
        return []
    from jamshear.analysis.q import Q_SIGNIFICANCE

    counts = "; ".join(
        f"mu = {m}: {v['with_plateau']} of {v['curves']} curves" for m, v in sp["per_mu"].items()
    )
    out = [
        "",
        "The second plateau (App. B): the paper applies Eq. 17 nowhere in its region, and "
        "its index is Q_peak > 0 (Eq. B1, an inflection of ln G against ln gamma0; here "
        f"beyond {Q_SIGNIFICANCE:g} x its error from G's noise, in the window gamma_c / 100 "
        f"... 100 gamma_c of each curve). Curves with one: {counts}. Both estimates "
        "refitted without the region (each such curve's points at gamma0 >= its first "
        f"inflection: {sp['points_left_out']} points), a diagnostic of what drives them "
        "and not a second verdict:",
        "",
        "| exponent | E1 fit | model-free |",
        "|---|---|---|",
    ]
    ex = sp.get("exponents") or {}
    for name in ("b1", "b2", "c"):
        e1, mf = (_interval_text((ex.get(k) or {}).get(name) or {}) for k in ("E1", "model_free"))
        out.append(f"| {name} | {e1} | {mf} |")
    out += [
        "",
        "| mu | sample | phi - phi_c | Q_peak (error) | at gamma0 / gamma_c | region from gamma0 |",
        "|---|---|---|---|---|---|",
    ]
    for r in sp["curves"]:
        at = (
            _fmt(r["gamma0_peak"] / r["gamma_c"], 2)
            if r.get("gamma0_peak") and r.get("gamma_c")
            else "-"
        )
        out.append(
            f"| {r['mu']:g} | {r['seed']} | {_fmt(r['dphi'], 2)} | {_fmt(r['Q_peak'], 2)} "
            f"({_fmt(r['Q_err'], 1)}) | {at} | {_fmt(r.get('onset'), 2)} |"
        )
    return out


def _one_f(p: Mapping[str, Any]) -> str:
    """Whether the pair's intervals admit one F: 'one F excluded' where the height
    ratio's interval excludes 1 or the slope difference's excludes 0, 'consistent with
    one F' where both contain them, 'no interval' without samples to spread over."""
    r, d = p["F_ratio"], p["c_diff"]
    if r.get("low") is None or d.get("low") is None:
        return "no interval"
    if not r["low"] <= 1.0 <= r["high"] or not d["low"] <= 0.0 <= d["high"]:
        return "one F excluded"
    return "consistent with one F"


def _interval_text(e: Mapping[str, Any]) -> str:
    """An intervals entry as the report writes it (:meth:`Interval.text`), the value
    alone where it has no interval (one sample, or replicates too thin to refit), '-'
    without a value."""
    if e.get("value") is None:
        return "-"
    if e.get("low") is None:
        return f"{_fmt(e['value'])} (no interval)"
    return Interval(e["value"], e["low"], e["high"], int(e["n_samples"])).text()


def _gap_text(gap: Mapping[str, Any]) -> str:
    """'-0.33 [-0.41, -0.25], apart' (or the value alone without an interval)."""
    if gap.get("value") is None:
        return "-"
    text = _fmt(gap["value"], 2)
    if gap.get("low") is not None:
        text += f" [{_fmt(gap['low'], 2)}, {_fmt(gap['high'], 2)}]"
    return f"{text}, {gap['reading']}"


def _residual_table(
    intro: str, label_cols: Sequence[str], rows: Sequence[tuple[str, Mapping[str, Any]]]
) -> list[str]:
    """A residual table (nothing where it has no row): the intro, then per row its label
    cells, count, mean, rms and the E1 refit without its points."""
    if not rows:
        return []
    cols = [*label_cols, "points", "mean", "rms", "E1 without it: b1", "b2", "c"]
    out = ["", intro, "", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for label, r in rows:
        w = r.get("without") or {}
        cells = [label, str(r["n"]), _fmt(r["mean"]), _fmt(r["rms"])]
        cells += [_fmt(w.get(k)) for k in ("b1", "b2", "c")]
        out.append("| " + " | ".join(cells) + " |")
    return out
