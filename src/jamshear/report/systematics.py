"""The systematics study in words: docs/systematics.md and the report's "systematics:" lines.

The summary (``results/systematics/summary.json``, schema ``jamshear.systematics``) is
written by ``jamshear systematics`` (:func:`jamshear.pipeline.systematics.build_summary`):
per variant its exponents, the baseline's on the same subset, and the shift of each of
b1, b2, c, b2 c (E1 fit and model-free) with its interval and verdict
(:func:`jamshear.analysis.systematics.verdict`).

* :func:`render_markdown` -- docs/systematics.md: the variants (what, config, cost-model
  estimate, measured time, status), one table and a verdict per axis, and a conclusion
  filled from the numbers (which axes move how much of the gap; the exponents at the
  paper's conditions, reached or extrapolated);
* :func:`apply_systematics` -- the report hook: each scaling claim (b1, b2, c) and the
  continuous onset (b2 c) get a "systematics:" line with the largest shifts; a "does
  not hold" that one axis's shifted interval moves into the band becomes
  "inconclusive at this resolution", naming that axis as what would decide it. No
  criterion changes: the claim's own band and rule judge the shifted interval.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from jamshear.analysis.systematics import AWAY, NOISE, TOWARD
from jamshear.pipeline.systematics import SUMMARY_SCHEMA

from .summary_file import read_summary_file
from .verdict import (
    FAILS,
    INCONCLUSIVE,
    Claim,
    Interval,
    Outcome,
    combine_all,
    combine_estimates,
    judge,
)

__all__ = [
    "LINK",
    "apply_systematics",
    "read_summary",
    "render_markdown",
    "status_text",
]

#: where the report links to
LINK = "docs/systematics.md"
#: the quantity each claim is about
CLAIM_QUANTITY = {
    "scaling_b1": "b1",
    "scaling_b2": "b2",
    "scaling_c": "c",
    "continuous_onset": "b2c",
}
#: claim rows -> the estimate whose shift applies (the continuous onset: either)
ROW_ESTIMATE = {"E1 fit": ("E1",), "model-free": ("model_free",)}
EST_LABEL = {"E1": "E1", "model_free": "model-free"}
Q_LABEL = {"b1": "b1", "b2": "b2", "c": "c", "b2c": "b2 c"}
#: how many axes the "systematics:" line names
N_LARGEST = 3


def read_summary(path: str | Path) -> dict[str, Any]:
    """The summary JSON (:class:`JamshearError` if unreadable or of another schema)."""
    return read_summary_file(path, SUMMARY_SCHEMA)


# --------------------------------------------------------------------------- formatting


def _f(x: Any) -> float:
    try:
        return float(x) if x is not None else math.nan
    except (TypeError, ValueError):
        return math.nan


def num(entry: Mapping[str, Any] | None, signed: bool = False) -> str:
    """``value [low, high]`` of an entry (``n/a`` where absent)."""
    if not entry:
        return "n/a"
    v, lo, hi = _f(entry.get("value")), _f(entry.get("low")), _f(entry.get("high"))
    if not math.isfinite(v):
        return "n/a"
    fmt = "{:+.3f}" if signed else "{:.3f}"
    s = fmt.format(v)
    if math.isfinite(lo) and math.isfinite(hi):
        s += f" [{fmt.format(lo)}, {fmt.format(hi)}]"
    else:
        s += " (no interval)"
    return s


def _shifts(summary: Mapping[str, Any]) -> list[Mapping[str, Any]]:
    """Every variant and analysis axis that has shifts."""
    out = [v for v in summary.get("variants", []) if v.get("shift")]
    out += [a for a in summary.get("analysis_axes", []) if a.get("shift")]
    return out


def _size(entry: Mapping[str, Any], q: str) -> float:
    vals = [abs(_f((entry["shift"].get(e) or {}).get(q, {}).get("value"))) for e in EST_LABEL]
    vals = [v for v in vals if math.isfinite(v)]
    return max(vals) if vals else -1.0


# --------------------------------------------------------------------------- report hook


def _shifted(iv: Interval, s: Mapping[str, Any]) -> Interval | None:
    """``iv`` moved by a shift: value + d, [low + d_low, high + d_high]."""
    d, lo, hi = _f(s.get("value")), _f(s.get("low")), _f(s.get("high"))
    if not (math.isfinite(d) and math.isfinite(lo) and math.isfinite(hi)):
        return None
    return Interval(iv.value + d, iv.low + lo, iv.high + hi, iv.n_samples, iv.method)


def can_decide(entry: Mapping[str, Any]) -> bool:
    """Whether an axis may turn a "does not hold" into "inconclusive": its setting is the
    paper's (``paper`` true: N = 4000, omega = 1e-4, the paper's offsets, G_lin by
    extrapolation) or one the paper does not state (``paper`` null: the E1 residuals,
    the periods measured). An axis that departs further from the paper's protocol (a
    history rule, a start quieter than its T_th, a window narrower than its data) cannot
    explain a disagreement with the paper, however wide its shift's interval."""
    return entry.get("paper") is not False


def _moves_into_band(claim: Claim, entry: Mapping[str, Any], q: str) -> bool:
    """Whether this axis's shift, applied to every row, makes the claim not fail."""
    if claim.band_range is None or not claim.rows:
        return False
    parts: list[Outcome] = []
    for label, iv, out in claim.rows:
        ests = ROW_ESTIMATE.get(label, tuple(EST_LABEL))
        new = out
        if iv is not None and out.verdict == FAILS:
            for e in ests:
                s = (entry["shift"].get(e) or {}).get(q)
                moved = _shifted(iv, s) if s else None
                if moved is not None:
                    o = judge(moved, claim.band_range)
                    if o.verdict != FAILS:
                        new = o
                        break
        parts.append(new)
    comb = combine_all(parts) if claim.combine == "all" else combine_estimates(parts)
    return comb.verdict != FAILS


def apply_systematics(
    claims: Sequence[Claim], summary: Mapping[str, Any], link: str = LINK
) -> None:
    """The report hook of the module docstring (in place); ``link``: docs/systematics.md
    as seen from the report."""
    entries = _shifts(summary)
    if not entries:
        return
    for c in claims:
        q = CLAIM_QUANTITY.get(c.key)
        if q is None:
            continue
        ranked = sorted((e for e in entries if _size(e, q) >= 0), key=lambda e: -_size(e, q))[
            :N_LARGEST
        ]
        parts = []
        for e in ranked:
            bits = []
            for est, lab in EST_LABEL.items():
                s = (e["shift"].get(est) or {}).get(q)
                if s and s.get("value") is not None:
                    why = s.get("verdict")
                    why = f" ({why})" if why and why != "no interval" else ""
                    bits.append(f"{lab} {num(s, signed=True)}{why}")
            parts.append(f"{e.get('label') or e['name']}: " + ", ".join(bits))
        if parts:
            c.systematics = (
                f"largest shifts of {Q_LABEL[q]}: " + "; ".join(parts) + f" ([{LINK}]({link}))"
            )
        if c.verdict != FAILS:
            continue
        movers = [e for e in entries if can_decide(e) and _moves_into_band(c, e, q)]
        if movers:
            # labels hold commas of their own ("N = 4000 (paper), mu = 0.01, 0.1, ..."):
            # several axes are listed between semicolons
            names = [str(e.get("label") or e["name"]) for e in movers]
            c.verdict = INCONCLUSIVE
            c.decide = (
                f"systematics: the shift of {names[0]} moves the interval into the band; "
                f"that axis decides it (run at its setting, {LINK})"
                if len(names) == 1
                else f"systematics: the shift of each of {len(names)} axes moves the "
                f"interval into the band ({'; '.join(names)}); each decides it, run at "
                f"its setting ({LINK})"
            )


# --------------------------------------------------------------------------- markdown

_GENERATED = (
    "<!-- generated by `jamshear systematics` (jamshear.report.systematics); "
    "do not edit by hand -->"
)


def status_text(entry: Mapping[str, Any]) -> str:
    """A study's status for the tables: ``done`` etc., and where it was read from the
    archive (docs/archive), the commit its dataset was made with."""
    s = str(entry.get("status", ""))
    arch = entry.get("archived")
    if arch and arch.get("stale"):
        s += f" (archived run stale, not read: config changed in {', '.join(arch['stale'])})"
    elif arch:
        s += f" (archived; run at {str(arch.get('source_commit') or 'unknown')[:7]})"
    return s


def _variants_table(summary: Mapping[str, Any]) -> list[str]:
    """The table of the variants: estimate, budget, measured cost, status."""
    cores = summary.get("cores", 2)  # summaries before the key: 2-core estimates
    L = [
        "| variant | axis | change | config | samples "
        f"| estimate (h on {cores} cores) | budget (h) | measured | status |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for v in summary.get("variants", []):
        cost = v.get("cost") or {}
        meas = v.get("measured")
        if meas:
            bits = [f"{meas['core_h']:.2f} core-h in {meas['jobs']} jobs (benchmarks)"]
            if meas.get("wall_h") is not None:
                bits.insert(0, f"{meas['wall_h']:.2f} h wall")
            mtxt = "; ".join(bits)
        else:
            mtxt = "-"
        est = f"{cost.get('wall_h', math.nan):.2f}"
        if cost.get("base_phi_c_core_h"):
            est += f" (+{cost['base_phi_c_core_h'] / cores:.2f} for the default's phi_c if not run)"
        same = "paired" if v.get("paired") else "other packings"
        if v["axis"] == "baseline":
            same = "-"
        L.append(
            f"| `{v['name']}` | {v['axis']} | {v.get('label', '')} | "
            f"[{v['config']}](../{v['config']}) | {same} | {est} | "
            f"{cost.get('budget_h', math.nan):.1f} | {mtxt} | {status_text(v)} |"
        )
    return L


def _total_line(summary: Mapping[str, Any]) -> str:
    """The estimate of all variants together."""
    cores = summary.get("cores", 2)  # summaries before the key: 2-core estimates
    rows = [v.get("cost") or {} for v in summary.get("variants", [])]
    total = sum(float(r.get("wall_h") or 0.0) for r in rows)
    phi_c = max((float(r.get("base_phi_c_core_h") or 0.0) for r in rows), default=0.0)
    return (
        f"All variants together: {total:.1f} h on {cores} cores beyond the default's "
        "finished run "
        f"(estimate; the default's phi_c, if it has not run, adds {phi_c / cores:.2f} h once)."
    )


def _axis_tables(summary: Mapping[str, Any]) -> list[str]:
    L: list[str] = []
    groups: dict[str, list[Mapping[str, Any]]] = {}
    for v in [*summary.get("variants", []), *summary.get("analysis_axes", [])]:
        if v["axis"] != "baseline":
            groups.setdefault(v["axis"], []).append(v)
    base = summary.get("baseline") or {}
    for axis, items in groups.items():
        L += ["", f"### Axis `{axis}`", ""]
        for v in items:
            L.append(f"- `{v['name']}` ({v.get('label', '')}): {v.get('description', '')}")
        done = [v for v in items if v.get("shift")]
        if not done:
            if all(v.get("kind") == "analysis" for v in items):
                L += ["", "Computed by `jamshear systematics` once the baseline has run."]
            else:
                L += ["", "Not yet run (see the commands above)."]
            continue
        L += [
            "",
            "| variant | estimate | "
            + " | ".join(Q_LABEL[q] for q in ("b1", "b2", "c", "b2c"))
            + " |",
            "|---|---|---|---|---|---|",
        ]
        for est, lab in EST_LABEL.items():
            row = [num((base.get("exponents") or {}).get(est, {}).get(q)) for q in Q_LABEL]
            L.append(f"| baseline (all) | {lab} | " + " | ".join(row) + " |")
        notes = []
        for v in done:
            for est, lab in EST_LABEL.items():
                bx = [num((v["baseline_exponents"].get(est) or {}).get(q)) for q in Q_LABEL]
                vx = [num((v["exponents"].get(est) or {}).get(q)) for q in Q_LABEL]
                sx = []
                for q in Q_LABEL:
                    s = (v["shift"].get(est) or {}).get(q)
                    sx.append(f"{num(s, signed=True)}: **{s['verdict']}**" if s else "n/a")
                L.append(f"| baseline as compared | {lab} | " + " | ".join(bx) + " |")
                name = f"`{v['name']}` as compared" if v.get("exponents_full") else f"`{v['name']}`"
                L.append(f"| {name} | {lab} | " + " | ".join(vx) + " |")
                kind = "paired" if v.get("paired") else "unpaired"
                L.append(f"| shift ({kind}) | {lab} | " + " | ".join(sx) + " |")
            if v.get("exponents_full"):
                for est, lab in EST_LABEL.items():
                    fx = [num((v["exponents_full"].get(est) or {}).get(q)) for q in Q_LABEL]
                    L.append(f"| `{v['name']}` whole set | {lab} | " + " | ".join(fx) + " |")
                notes.append(
                    f"`{v['name']}` as compared: on the subset "
                    + ", ".join(f"{k} = {val}" for k, val in v["compare"].items())
                    + " of both it and the baseline (the shift's); whole set: all its runs."
                )
        for note in notes:
            L += ["", note]
    return L


def _conclusion(summary: Mapping[str, Any]) -> list[str]:
    base = summary.get("baseline") or {}
    paper = summary.get("paper") or {}
    entries = _shifts(summary)
    if not base.get("exponents") or not entries:
        return [
            "Not yet run: no variant has finished. After the runs, `jamshear systematics` "
            "fills this section from the numbers."
        ]
    L = []
    for q in ("b1", "b2", "c"):
        for est, lab in EST_LABEL.items():
            b = _f((base["exponents"].get(est) or {}).get(q, {}).get("value"))
            p = _f(paper.get(q))
            if not math.isfinite(b):
                continue
            gap = p - b
            moved = []
            for e in entries:
                s = (e["shift"].get(est) or {}).get(q)
                if s and s.get("verdict") in (TOWARD, AWAY):
                    frac = _f(s.get("gap_fraction"))
                    ft = f", {100 * frac:.0f} % of the gap" if math.isfinite(frac) else ""
                    if ft and e.get("compare"):  # the fraction is of its subset's gap
                        be = (e.get("baseline_exponents") or {}).get(est) or {}
                        bc = _f(be.get(q, {}).get("value"))
                        ft += f" on its subset, baseline there {bc:.3f}"
                    moved.append(
                        (
                            abs(_f(s["value"])),
                            f"{e.get('label') or e['name']} "
                            f"{num(s, signed=True)} ({s['verdict']}{ft})",
                        )
                    )
            moved.sort(key=lambda t: -t[0])
            undecided = sum(
                1
                for e in entries
                if ((e["shift"].get(est) or {}).get(q) or {}).get("verdict") == "no interval"
            )
            text = "; ".join(t for _, t in moved) if moved else "no axis beyond the noise"
            if undecided:
                text += f" ({undecided} without an interval)"
            L.append(
                f"- **{Q_LABEL[q]} ({lab})**: baseline {b:.3f}, paper {p:.3f}, gap {gap:+.3f}. "
                f"Axes that move it: {text}."
            )
    ext = summary.get("extrapolation") or {}
    if ext.get("axes"):
        L += [
            "",
            "At the paper's conditions, extrapolated additively (baseline + the shift of "
            "each axis at the paper's setting: " + ", ".join(ext["axes"]) + "; intervals "
            "combined in quadrature on each side; a subset variant's shift taken as valid "
            "for the whole set"
            + (f"; not yet run: {', '.join(ext['missing'])}" if ext.get("missing") else "")
            + "):",
            "",
        ]
        for est, lab in EST_LABEL.items():
            vals = ", ".join(
                f"{Q_LABEL[q]} = {num((ext.get(est) or {}).get(q))}" for q in ("b1", "b2", "c")
            )
            L.append(f"- {lab}: {vals}")
    reached = [v for v in summary.get("variants", []) if v.get("paper") and v.get("exponents")]
    if reached:
        L += ["", "Measured directly at (part of) the paper's conditions:", ""]
        for v in reached:
            for est, lab in EST_LABEL.items():
                ex = v.get("exponents_full") or v["exponents"]
                vals = ", ".join(
                    f"{Q_LABEL[q]} = {num((ex.get(est) or {}).get(q))}" for q in ("b1", "b2", "c")
                )
                L.append(f"- `{v['name']}` ({v.get('label', '')}), {lab}: {vals}")
    return L


def render_markdown(summary: Mapping[str, Any]) -> str:
    """docs/systematics.md from a summary (see the module docstring)."""
    cmds = summary.get("commands") or {}
    L = [
        "# Systematics of the scaling exponents b1, b2, c",
        "",
        _GENERATED,
        "",
        "The default run finds b1, b2 and c outside the paper's bands, but its protocol "
        "differs from the paper's on several axes at once (N, omega, periods, offsets, x "
        "window, E1 residuals, the G_lin rule, the start temperature). Each variant below "
        "changes **one** axis of the baseline -- the default's Eq. 17 set (the fig05 blocks "
        "and fig09's G_lin anchors at mu = 1e-3, 1e-2, 0.1, seeds 1 and 2) with the "
        "default's phi_c -- on the same samples wherever the axis allows, so that the shift "
        "is the axis's, not the samples'. Shifts: paired over the common seeds (the "
        "per-seed jackknife-t of the project, jamshear.analysis.uncertainty, applied to the "
        "difference, widened by the differences at phi_c -+ its error) where the samples "
        "are the same, otherwise the two intervals combined in quadrature. Verdict: "
        f"**{TOWARD}** / **{AWAY}** (the sign of the shift against "
        f"paper - baseline) or **{NOISE}** (the shift's 68 % interval contains "
        "0). Every axis is reported whichever way it moves; no criterion is tuned.",
        "",
        "## How to run",
        "",
        "```sh",
        cmds.get("default", "snakemake --cores 2 reproduce-paper"),
        cmds.get("run", "jamshear studies run --cores 2"),
        cmds.get("one", "snakemake --cores 2 --configfile config/systematics/<name>.yaml"),
        cmds.get("table", "jamshear systematics"),
        cmds.get("cost", "jamshear studies cost --cores 2"),
        "```",
        "",
        "The first line is the default run (its phi_c, compressions and runs are the "
        "baseline's and every variant's with `phi_c: base`); the second runs the baseline "
        "and every variant in turn (or name some), timing each, and ends with the table "
        "command of the fourth line, which rewrites this file and "
        "`results/systematics/summary.json`. The default's report reads the same summary "
        "from the workflow's rule `study_summaries` (results/studies/: each study run "
        "here, else its archived outputs), so `snakemake --cores 2 reproduce-paper` again "
        'brings its "systematics:" lines up to date. A variant\'s '
        "outputs are in `results/systematics/<name>/`, its simulation files in the shared "
        "`results/sim/` tree (a run whose protocol differs has a tag in its file name: "
        "`_p8m4`, `_T1e-11`).",
        "",
        "## Variants",
        "",
        "Estimate: the cost model (`jamshear.pipeline.cost.beyond_base`, at "
        f"{summary.get('ns_per_particle_step', 45.0):g} ns per particle-step) beyond the "
        f"default's finished run, perfect packing on {summary.get('cores', 2)} cores, relative "
        "runs unresolved (an "
        "upper bound). Measured: the sum of the Snakemake benchmark wall times of the jobs "
        "the variant added (and the driver's wall clock where it ran it).",
        "",
        *_variants_table(summary),
        "",
        _total_line(summary),
        "",
        "Analysis-only axes (no simulation: the baseline's data analysed with other "
        "settings, paired by construction):",
        "",
        "| axis | change | settings |",
        "|---|---|---|",
    ]
    for a in summary.get("analysis_axes", []):
        sets = ", ".join(f"`{k}: {v}`" for k, v in a["settings"].items())
        L.append(f"| {a['axis']} (`{a['name']}`) | {a['label']} | {sets} |")
    L += ["", "## Results per axis"]
    base = summary.get("baseline") or {}
    if not base.get("exponents"):
        L += ["", "Not yet run: the baseline has no dataset yet."]
    L += _axis_tables(summary)
    L += ["", "## Conclusion", ""]
    L += _conclusion(summary)
    L.append("")
    return "\n".join(L)
