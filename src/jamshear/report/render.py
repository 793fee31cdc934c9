"""The Markdown report: set-up, claims table, figures with captions, provenance."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from jamshear import __version__
from jamshear.figures.captions import CAPTIONS
from jamshear.figures.select import fmt, n_rows, values
from jamshear.naming import close
from jamshear.paper import SETUP
from jamshear.provenance import provenance

from .verdict import (
    FAILS,
    INCONCLUSIVE,
    MIN_SAMPLES,
    OUTCOMES,
    TOLERANCES,
    Claim,
    outcome_of,
)


def summary_line(claim_list: list[Claim]) -> str:
    """The counts line: claims, then each outcome of :data:`OUTCOMES` with its count."""
    counts = {o: 0 for o in OUTCOMES}
    for c in claim_list:
        counts[outcome_of(c.verdict)] += 1
    return f"Claims: {len(claim_list)}; " + ", ".join(f"{o}: {counts[o]}" for o in OUTCOMES) + "."


def rule_lines(claim_list: list[Claim]) -> list[str]:
    """The verdict rule, the tolerances table and the summary line (the report's header)."""
    L = [
        "**Verdict rule.** Each claim is a band B, the paper's statement (the paper's value "
        "± delta with delta = max(2 x the paper's stderr, a stated physical tolerance), or an "
        "inequality such as Delta > 0), and our 68 % interval I, which includes the spread "
        "over samples (seeds). **holds**: I inside B; **does not hold**: I and B disjoint "
        "(the interval excludes the paper's statement); **inconclusive at this resolution**: "
        "otherwise, with the interval half-width that would decide; **not tested (reason)**: "
        f"inputs absent, or fewer points than the claim needs. An interval over fewer than "
        f"{MIN_SAMPLES} samples (one seed, or a fit's stderr alone) is at most inconclusive; "
        "a number without any error is not tested. Tolerances (fixed a priori, never tuned):",
        "",
        "| quantity | tolerance | source |",
        "|---|---|---|",
    ]
    L += [f"| {_md_escape(a)} | {_md_escape(b)} | {_md_escape(c)} |" for a, b, c in TOLERANCES]
    L += ["", summary_line(claim_list)]
    return L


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
    if ds is not None and n_rows(ds):
        for key, name in (("N", "N"), ("n", "N"), ("omega", "omega")):
            if key in ds.variables:
                got.setdefault(name, []).extend(
                    str(int(v)) if name == "N" else fmt(v) for v in values(ds, key)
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
    for key, paper in SETUP.items():
        vals = got.get(key)
        if not vals:
            pv = str(int(paper)) if key == "N" else fmt(paper)
            lines.append(f"- {key}: paper {pv}; ours not recorded in dataset/config")
            continue
        uniq = sorted(set(vals), key=float)
        same = all(close(float(v), paper) for v in uniq)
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


def _job_totals(ds, extra: dict | None) -> tuple[float | None, float | None, str]:
    """(wall s, CPU s, where from) of the run's jobs: the Snakemake benchmark files
    under ``extra["benchmarks_dir"]`` (:func:`jamshear.pipeline.benchmarks.read_benchmark`:
    CPU includes a warm worker child's), else ``extra["wall_time_s"]`` or the dataset's
    per-run ``wall_time_s`` (wall only)."""
    from jamshear.pipeline.benchmarks import read_benchmark

    extra = extra or {}
    bdir = extra.get("benchmarks_dir")
    if bdir and Path(bdir).is_dir():
        costs = [c for t in sorted(Path(bdir).rglob("*.tsv")) if (c := read_benchmark(t))]
        if costs:
            wall = sum(c.wall_s for c in costs)
            cpu = sum(c.cpu_s for c in costs)
            return wall, cpu, f"{len(costs)} benchmark files under {bdir}"
    if isinstance(extra.get("wall_time_s"), (int, float)):
        return float(extra["wall_time_s"]), None, "extra.wall_time_s"
    if ds is not None and "wall_time_s" in ds.variables:
        w = np.asarray(ds["wall_time_s"].values, dtype=float)
        if np.isfinite(w).any():
            return float(np.nansum(w)), None, "dataset wall_time_s"
    return None, None, ""


def render(
    claim_list: list[Claim],
    ds,
    config: dict,
    analysis_dir,
    figures_dir=None,
    extra: dict | None = None,
    out_dir: Path | None = None,
    beyond: list[str] | None = None,
    table: list | None = None,
    rule_link: str = "docs/verdicts.md",
) -> str:
    """The report text; ``beyond``: the lines of the section "Beyond the paper"
    (:func:`jamshear.report.beyond.report_lines`), after the differences from the paper."""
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
    L.extend(rule_lines(claim_list))
    if table:
        from .results_table import render as render_table
        from .results_table import tally

        L += ["", "## At the best evidence", ""]
        L.append(f"Claims: {len(table)}; at the best evidence: {tally(table)}.")
        L.append("")
        L += render_table(table, rule_link)
    L.append("")
    L.append("## Summary")
    L.append("")
    L.append("| claim | paper | ours (interval, n_samples) | criterion | verdict |")
    L.append("|---|---|---|---|---|")
    for c in claim_list:
        L.append(
            f"| `{c.key}` ({_md_escape(c.where)}) | {_md_escape(c.paper)} | "
            f"{_md_escape(c.ours)} | {_md_escape(c.band or c.criterion)} | "
            f"**{_md_escape(c.verdict)}** |"
        )
    L.append("")
    L.append("## What would decide the inconclusive ones")
    L.append("")
    undecided = [c for c in claim_list if outcome_of(c.verdict) == INCONCLUSIVE]
    if undecided:
        for c in undecided:
            L.append(f"- `{c.key}`: {c.decide or 'see the claim details'}")
    else:
        L.append("- No claim is inconclusive.")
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
        L.append(f"- Band (the paper's statement): {c.band or '-'}")
        L.append(f"- Verdict: **{c.verdict}**" + (f" ({c.decide})" if c.decide else ""))
        for d in c.details:
            L.append(f"  - {d}")
        if c.systematics:
            L.append(f"- systematics: {c.systematics}")
    L.append("")
    L.append("## Differences from the paper")
    L.append("")
    diffs = [c for c in claim_list if outcome_of(c.verdict) == FAILS]
    if diffs:
        for c in diffs:
            L.append(f"- `{c.key}` ({c.where}): {c.verdict}. Paper: {c.paper}; ours: {c.ours}.")
    else:
        L.append("- No claim is refuted by its interval (see the summary for the undecided ones).")
    setup = _setup_differences(ds, config)
    if setup:
        L.append("")
        L.append("Set-up (paper Sec. II vs this run):")
        L.append("")
        L.extend(setup)
    if beyond:
        L.append("")
        L.extend(beyond)
    L.append("")
    L.append("## Runs")
    L.append("")
    nrun = n_rows(ds) if ds is not None else 0
    L.append(f"- runs in the dataset: {nrun}")
    if ds is not None and nrun:
        for key in ("mu", "phi", "gamma0", "omega", "seed"):
            vals = values(ds, key)
            if vals:
                L.append(f"- {key}: {len(vals)} values ({fmt(vals[0])} .. {fmt(vals[-1])})")
        po = values(ds, "phi_offset")
        if po:
            L.append(f"- phi_offset: {len(po)} values ({fmt(po[0])} .. {fmt(po[-1])})")
    wt, cpu, src = _job_totals(ds, extra)
    L.append(
        f"- total wall time of the jobs: {wt:.1f} s = {wt / 3600:.2f} h (from {src})"
        if wt is not None
        else "- total wall time: not recorded"
    )
    if cpu is not None:
        L.append(f"- total CPU time of the jobs: {cpu:.1f} s = {cpu / 3600:.2f} core-h")
    L.append("")
    L.append("## Provenance")
    L.append("")
    attrs = dict(ds.attrs) if ds is not None else {}
    L.append(
        f"- dataset: jamshear {attrs.get('jamshear_version', '?')}, git commit "
        f"{attrs.get('git_commit', '?')}, created {attrs.get('created_utc', '?')}"
    )
    L.append(f"- analysis: {analysis_dir}")
    for line in (extra or {}).get("studies", []):
        L.append(f"- {line}")
    L.append(
        f"- report: jamshear {__version__}, git commit {prov['git_commit']}, created "
        f"{prov['created_utc']}"
    )
    L.append("")
    L.append("## Figures")
    L.append("")
    fdir = Path(figures_dir) if figures_dir else None
    for n in sorted(CAPTIONS):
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
