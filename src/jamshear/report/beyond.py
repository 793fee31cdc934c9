"""Beyond the paper (issue 19): the questions the paper leaves open, answered by the
same pipeline and judged by the same rule (:mod:`.verdict`).

* **Hertzian contacts (Sec. V).** The paper's argument gamma_c ~ delta_c ~ mu F_n / k_t
  with F_n ~ dphi^alpha and k_t ~ dphi^beta gives b2 = alpha - beta (:func:`predicted_b2`,
  the mean overlap xi ~ dphi for every law): alpha = 1 (hooke), 3/2 (hertz); beta = 0
  (constant k_t), 1/2 (Mindlin's k_t sqrt(xi)). So the paper's conjecture b2 = 3/2 is the
  hertz + constant arm (config/beyond/hertz.yaml), and hertz + mindlin predicts b2 = 1
  (config/beyond/hertz-mindlin.yaml). Each arm's b2 (E1 fit and model-free, intervals
  over samples: exponents.json) is judged against its prediction +- EXPONENT_TOL, the
  two estimates combined as the paper's claims are (:func:`combine_estimates`); b1, c,
  a (G_lin - G0 ~ dphi^a) and phi_c(mu) are reported beside it without a prediction.
  The systematics baseline (the default's Eq. 17 runs at seeds 1, 2: hooke + constant,
  prediction b2 = 1, on the run set and samples of the studies; where it has not run,
  the default run) is the reference row.
* **G* ~ omega^(1/2) above omega tau = dZ^2 (App. A, Tighe).** The omega sweep of
  config/beyond/omega.yaml, judged by the App. A claims of the report
  (:func:`jamshear.report.claims_data.claims_omega`) per mu of the sweep.

:func:`build_summary` reads the finished studies (a study not yet run is "not yet run",
never a number), :func:`render_markdown` writes docs/beyond.md; ``jamshear beyond`` does
both and writes ``results/beyond/summary.json``.
"""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from jamshear.engine import laws
from jamshear.naming import canon, close

from .summary_file import read_summary_file
from .verdict import (
    EXPONENT_TOL,
    Band,
    Outcome,
    combine_estimates,
    interval_of,
    judge_entry,
    not_tested,
)

__all__ = [
    "ALPHA",
    "BETA",
    "CONFIG_DIR",
    "SUMMARY_SCHEMA",
    "build_summary",
    "predicted_b2",
    "render_markdown",
    "study_configs",
]

#: schema and version of results/beyond/summary.json; 2: estimate_h and cores
SUMMARY_SCHEMA = ("jamshear.beyond", 2)
CONFIG_DIR = "config/beyond"  # where the studies' configs live (from the repository root)
#: exponent of dphi in the elastic normal force F_n ~ xi^alpha, xi ~ dphi, and in the
#: tangential stiffness k_t ~ xi^beta (the law registry's, jamshear.engine.laws)
ALPHA = {m.name: m.exponent for m in laws.NORMAL}
BETA = {m.name: m.exponent for m in laws.TANGENTIAL}
#: the omega study's Fig. 18 and a finished law arm's Fig. 5 in docs/beyond.md (from docs/)
FIG18_DOC = "gallery/fig18_omega_study.png"
LAW_FIG05_DOC = "gallery/fig05_{name}.png"
#: the estimates of exponents.json, as the report labels them
ESTIMATES = (("E1 fit", "scaling"), ("model-free", "scaling_model_free"))


def predicted_b2(normal: str, tangential: str) -> float:
    """b2 of the paper's Sec. V argument for a contact law: delta_c = mu F_n / k_t with
    F_n ~ dphi^ALPHA[normal], k_t ~ dphi^BETA[tangential] (hooke + constant: 1, the
    paper's model; hertz + constant: 3/2, its conjecture; hertz + mindlin: 1)."""
    return ALPHA[normal] - BETA[tangential]


def study_configs(root: str | Path = ".") -> list[tuple[Path, dict[str, Any]]]:
    """(path, loaded config) of every study in config/beyond/: the contact laws in the
    order of :data:`ALPHA` and :data:`BETA` (the paper's conjecture first), then the rest
    by file name."""
    from jamshear.pipeline.studies import group_configs

    found = group_configs("beyond", root=root, required=False)

    def order(pc: tuple[Path, dict[str, Any]]) -> tuple[int, int, str]:
        s = pc[1]["system"]
        return (
            list(ALPHA).index(s.get("normal", "hooke")),
            list(BETA).index(s.get("tangential", "constant")),
            pc[0].name,
        )

    return sorted(found, key=order)


def _read_json(path: Path) -> dict[str, Any] | None:
    if not path.is_file():
        return None
    return json.loads(path.read_text(encoding="utf-8"))


def _block(entry: Any) -> dict[str, Any] | None:
    """An exponents.json interval block as {value, low, high, n_samples}, None if absent."""
    v, iv, e, reason = interval_of(entry)
    if not math.isfinite(v):
        return None
    out = {"value": v, "stderr": e if math.isfinite(e) else None}
    if iv is not None:
        out.update(low=iv.low, high=iv.high, n_samples=iv.n_samples)
    return out


def judge_b2(exps: Mapping[str, Any], prediction: float) -> tuple[Outcome, list[str]]:
    """b2's two estimates against ``prediction`` +- EXPONENT_TOL, combined as the
    paper's b2 claim is: decided only where the tested estimates agree."""
    band = Band(prediction - EXPONENT_TOL, prediction + EXPONENT_TOL)
    rows, lines = [], []
    for label, key in ESTIMATES:
        blk = exps.get(key) or {}
        o = judge_entry(blk.get("b2"), band)
        if o.verdict.startswith("not tested") and blk.get("reason"):
            o.verdict = not_tested(str(blk["reason"]))
        lines.append(
            f"{label}: {o.ours or 'n/a'} -> {o.verdict}" + (f" ({o.decide})" if o.decide else "")
        )
        rows.append(o)
    return combine_estimates(rows), lines


def candidate_b2() -> list[float]:
    """Every b2 the argument predicts for some pair of sub-models (alpha - beta)."""
    return sorted({ALPHA[n] - BETA[t] for n in ALPHA for t in BETA})


def collapse_profile(
    cfg: Mapping[str, Any], root: str | Path = ".", archive: str | Path | None = None
) -> dict[str, Any] | None:
    """How well Eq. 17 collapses a law arm's runs with b2 held at each candidate
    (:func:`candidate_b2`) against the best fit: the E1 fit of the analysis (its points,
    settings and residuals) with b1, A0, A1 refitted at each held b2. Returns
    ``{"best": {"b2", "chi2_red"}, "held": [{"b2", "chi2_red", "ratio", "b1", "c"}],
    "n_points"}`` (ratio = chi2_red / best chi2_red: the sum of squared residuals
    relative to the best collapse), or None where the arm has no dataset yet.

    A complement of the verdict, not a second one: the verdict asks whether the
    intervals over samples reach the prediction; this says how much worse the
    collapse of all points is there (sample-independent, so no interval). The dataset
    and phi_c table come from ``root``, else from ``archive``."""
    import xarray as xr

    from jamshear.analysis import read_phi_c_csv
    from jamshear.analysis.exponents import analysis_frames
    from jamshear.analysis.scaling import _e1_fit, scaling_points
    from jamshear.analysis.settings import analysis_settings
    from jamshear.errors import JamshearError
    from jamshear.pipeline.archive import study_file

    ds_path = study_file(cfg, "dataset", root, archive)
    pc_path = study_file(cfg, "phi_c", root, archive)
    if not (ds_path.exists() and pc_path.exists()):
        return None
    st = analysis_settings(cfg)
    with xr.open_dataset(ds_path, engine="h5netcdf") as ds:
        runs, glin, _ = analysis_frames(ds.load(), read_phi_c_csv(pc_path), st, cfg)
    d = scaling_points(glin, runs, st)
    try:
        best = _e1_fit(d, st)
        held = [(b2, _e1_fit(d, st, fixed={"b2": b2})) for b2 in candidate_b2()]
    except (JamshearError, ValueError) as exc:
        return {"reason": str(exc)}
    c0 = best["chi2_red"]
    return {
        "n_points": best["n_points"],
        "best": {"b2": best["b2"]["value"], "chi2_red": c0},
        "held": [
            {
                "b2": b2,
                "chi2_red": f["chi2_red"],
                "ratio": f["chi2_red"] / c0,
                "b1": f["b1"]["value"],
                "c": f["c"]["value"],
            }
            for b2, f in held
        ],
    }


def law_arm(cfg: Mapping[str, Any], exps: Mapping[str, Any] | None) -> dict[str, Any]:
    """One contact law's row: its prediction, and once its analysis exists the exponents
    (both estimates), a, G0 and phi_c per mu, and the verdict on b2."""
    s = cfg["system"]
    normal, tangential = str(s.get("normal", "hooke")), str(s.get("tangential", "constant"))
    arm: dict[str, Any] = {
        "normal": normal,
        "tangential": tangential,
        "b2_predicted": predicted_b2(normal, tangential),
        "status": "not yet run" if exps is None else "done",
    }
    if exps is None:
        return arm
    arm["exponents"] = {
        key: {q: _block((exps.get(key) or {}).get(q)) for q in ("b1", "b2", "c")}
        for _, key in ESTIMATES
    }
    a = exps.get("a") or {}
    arm["a"] = {
        "overall": _block(a.get("overall")),
        "per_mu": {m: _block(e) for m, e in (a.get("per_mu") or {}).items()},
    }
    arm["G0"] = {m: _block(e) for m, e in (exps.get("G0") or {}).items()}
    arm["phi_c"] = {m: _block(e) for m, e in (exps.get("phi_c") or {}).items()}
    out, lines = judge_b2(exps, arm["b2_predicted"])
    arm["verdict"], arm["decide"], arm["details"] = out.verdict, out.decide, lines
    return arm


def omega_study(
    cfg: Mapping[str, Any], root: Path, archive: str | Path | None = None
) -> dict[str, Any]:
    """The App. A claims on the omega sweep's dataset, per mu of its Fig. 10 block (its
    files from ``root``, else from ``archive``)."""
    from jamshear.figures.inputs import load_analysis, open_xr
    from jamshear.pipeline.archive import study_file

    from .claims_data import claims_omega

    ds_path = study_file(cfg, "dataset", root, archive)
    ex_path = study_file(cfg, "exponents", root, archive)
    if not (ds_path.is_file() and ex_path.is_file()):
        return {"status": "not yet run"}
    ds, an = open_xr(ds_path, "dataset"), load_analysis(ex_path.parent)
    out: dict[str, Any] = {"status": "done", "per_mu": {}}
    block = ((cfg.get("figures") or {}).get("fig10") or {}).get("runs") or []
    mus = sorted({float(m) for b in block for m in b.get("mu", [])}, reverse=True)
    for mu in mus:
        # the claims judge the first mu of the Fig. 10 block (Fig. 18's, where it has
        # runs of its own): one mu at a time, with the run blocks of that mu only (their
        # gamma0 is the one the claims select)
        one = copy.deepcopy(dict(cfg))
        for fig in ("fig10", "fig18"):
            blk = one["figures"].get(fig) or {}
            runs = [b for b in blk.get("runs") or [] if _has(b.get("mu", []), mu)]
            for b in runs:
                b["mu"] = [mu]
            if blk.get("runs"):
                blk["runs"] = runs
        out["per_mu"][canon(mu)] = [
            {
                "key": c.key,
                "statement": c.statement,
                "verdict": c.verdict,
                "decide": c.decide,
                "ours": c.ours,
                "details": list(c.details),
            }
            for c in claims_omega(ds, an, one)
        ]
    return out


def _has(values: Sequence[float], x: float) -> bool:
    return any(close(float(v), x) for v in values)


def build_summary(
    studies: Sequence[tuple[Path, Mapping[str, Any]]],
    root: str | Path = ".",
    reference: str | Path | None = None,
    archive: str | Path | None = None,
    reference_config: str | None = None,
    cores: int = 2,
) -> dict[str, Any]:
    """The summary of the studies beyond the paper (schema :data:`SUMMARY_SCHEMA`): per
    contact-law study its :func:`law_arm`, the omega sweep's claims, and the paper's
    law's arm for comparison (``reference``: an exponents.json of it, where it exists,
    None: no such row; ``reference_config``: the config that made it, by default the
    studies' base). A study (or the reference) that has not run under ``root`` is read
    from ``archive`` where it is kept there (:mod:`jamshear.pipeline.archive`; the
    entry's ``archived`` names the commit its dataset was made with); ``estimate_h``:
    the study's cost beyond its base's run, hours on ``cores`` cores."""
    from jamshear.pipeline.archive import archived_info, resolve, study_file
    from jamshear.pipeline.cost import beyond_base
    from jamshear.pipeline.repo import rel_path
    from jamshear.provenance import provenance

    root = Path(root)
    out: dict[str, Any] = {
        "schema": SUMMARY_SCHEMA[0],
        "schema_version": SUMMARY_SCHEMA[1],
        **provenance(),
        "exponent_tol": EXPONENT_TOL,
        "cores": cores,
        "laws": {},
        "omega": None,
        "reference": None,
    }
    for path, cfg in studies:
        sy = cfg["systematics"]
        cost = beyond_base(cfg)
        info = {
            "config": rel_path(Path(path)),
            "label": sy.get("label", ""),
            "description": sy.get("description", ""),
            "estimate_h": cost["core_h"] / cores,
        }
        kept = archived_info(cfg, root, archive)
        if kept is not None:
            info["archived"] = {"source_commit": kept.get("source_commit"), "stale": kept["stale"]}
        if sy["axis"] == "law":
            exps = _read_json(study_file(cfg, "exponents", root, archive))
            arm = {**info, **law_arm(cfg, exps)}
            if exps is not None:
                arm["collapse"] = collapse_profile(cfg, root, archive)
            out["laws"][sy["name"]] = arm
        elif sy["axis"] == "omega":
            out["omega"] = {**info, "name": sy["name"], **omega_study(cfg, root, archive)}
    if reference is not None:
        from jamshear.pipeline.config import base_config

        exps = _read_json(resolve(root, reference, archive))
        if exps is not None:
            base = base_config(studies[0][1]) if studies else None
            if base is not None:
                out["reference"] = {
                    "config": reference_config or str(studies[0][1]["systematics"]["base"]),
                    "exponents_json": str(reference),
                    **law_arm(base, exps),
                }
    return out


# --------------------------------------------------------------------------- Markdown


def _num(b: Mapping[str, Any] | None, digits: int = 3) -> str:
    """``value [low, high] (n)`` of a :func:`_block`, ``value ± stderr`` without an
    interval, "-" where absent."""
    if not b:
        return "-"
    v = f"{b['value']:.{digits}g}"
    if b.get("low") is not None and b.get("high") is not None:
        return f"{v} [{b['low']:.{digits}g}, {b['high']:.{digits}g}] (n = {b.get('n_samples')})"
    return f"{v} ± {b['stderr']:.2g}" if b.get("stderr") else v


def _law_rows(summary: Mapping[str, Any]) -> list[tuple[str, Mapping[str, Any]]]:
    rows = [(name, arm) for name, arm in summary["laws"].items()]
    if summary.get("reference"):
        ref = summary["reference"]
        stem = Path(str(ref.get("config", ""))).stem  # config/config.yaml: the default
        rows.insert(0, (f"{'default' if stem == 'config' else stem} (reference)", ref))
    return rows


def _law_section(summary: Mapping[str, Any]) -> list[str]:
    tol = summary["exponent_tol"]
    out = [
        "## Hertzian contacts (Sec. V): b2 = 3/2 for a constant k_t, b2 = 1 for Mindlin's",
        "",
        "The paper's argument, gamma_c ~ delta_c ~ mu F_n / k_t with F_n ~ dphi^alpha and "
        "k_t ~ dphi^beta (mean overlap xi ~ dphi), gives b2 = alpha - beta: alpha = 1 "
        "(hooke, F_n = k_n xi), 3/2 (hertz, F_n = k_n xi^(3/2), units d0 = 1); beta = 0 "
        "(constant k_t), 1/2 (Mindlin, k_t sqrt(xi)). The conjecture of Sec. V is the "
        "hertz + constant arm. Verdict on b2 by the rule of the paper's claims: each "
        f"estimate's interval over samples against the prediction ± {tol:g}, decided only "
        "where the E1 fit and the model-free estimate agree.",
        "",
        "| law | config | b2 predicted | b2 (E1) | b2 (model-free) | verdict "
        f"| estimate (h on {summary.get('cores', 2)} cores) |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, arm in _law_rows(summary):
        ex = arm.get("exponents") or {}
        law = f"{arm['normal']} + {arm['tangential']}"
        verdict = arm.get("verdict", arm["status"])
        if arm.get("decide"):
            verdict += f" ({arm['decide']})"
        est = arm.get("estimate_h")
        out.append(
            f"| {law} ({name}) | `{arm.get('config', '-')}` | {arm['b2_predicted']:g} | "
            f"{_num((ex.get('scaling') or {}).get('b2'))} | "
            f"{_num((ex.get('scaling_model_free') or {}).get('b2'))} | {verdict} | "
            f"{'-' if est is None else f'{est:.2f}'} |"
        )
    out += [
        "",
        "Beside b2, without a prediction (b1, c of Eq. 20; a of G_lin - G0 ~ dphi^a per "
        "mu and its mean over mu; phi_c per mu):",
        "",
        "| law | b1 (E1) | b1 (model-free) | c (E1) | c (model-free) | a | phi_c(mu) |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, arm in _law_rows(summary):
        if arm["status"] != "done":
            out.append(
                f"| {arm['normal']} + {arm['tangential']} ({name}) | "
                + " | ".join(["not yet run"] + ["-"] * 5)
                + " |"
            )
            continue
        ex = arm["exponents"]
        pc = "; ".join(f"mu = {m}: {_num(b, 4)}" for m, b in arm["phi_c"].items()) or "-"
        # a per mu (each with its interval over samples), the mean over mu after them
        a_mu = "; ".join(
            f"mu = {m}: {_num(b)}" for m, b in arm["a"]["per_mu"].items() if b is not None
        )
        a_all = _num(arm["a"]["overall"])
        a_cell = f"{a_mu}; mean over mu (± over mu): {a_all}" if a_mu else a_all
        out.append(
            f"| {arm['normal']} + {arm['tangential']} ({name}) | "
            + " | ".join(
                _num(ex[k].get(q)) for q in ("b1", "c") for k in ("scaling", "scaling_model_free")
            )
            + f" | {a_cell} | {pc} |"
        )
    out += _collapse_table(summary)
    done = [n for n, a in summary["laws"].items() if a["status"] == "done"]
    if done:
        out.append("")
        for name in done:
            out.append(
                f"![Fig. 5 of the {name} arm]({LAW_FIG05_DOC.format(name=name)}) "
                f"(`results/beyond/{name}/figures/fig05.png`, copied to docs/ by hand "
                "after the run: the collapse with the arm's own fitted b1, b2)"
            )
            out.append("")
    return out


def _collapse_table(summary: Mapping[str, Any]) -> list[str]:
    """The table of :func:`collapse_profile` for the arms that have one."""
    rows = [(n, a) for n, a in _law_rows(summary) if (a.get("collapse") or {}).get("held")]
    if not rows:
        return []
    held = [h["b2"] for h in rows[0][1]["collapse"]["held"]]
    out = [
        "",
        "How well Eq. 17 collapses all runs of an arm with b2 held at each value the "
        "argument can give (b1, A0, A1 refitted; the analysis's E1 points, log "
        "residuals): reduced chi^2 relative to the best fit's (1 = as good as the best "
        "fit). Not a verdict: no interval over samples.",
        "",
        "| law | points | best fit: b2, chi^2_red | "
        + " | ".join(f"b2 = {b:g}: chi^2 ratio (b1, c)" for b in held)
        + " |",
        "|---|---|---|" + "---|" * len(held),
    ]
    for name, arm in rows:
        c = arm["collapse"]
        cells = [f"{h['ratio']:.2f} ({h['b1']:.2f}, {h['c']:.2f})" for h in c["held"]]
        out.append(
            f"| {arm['normal']} + {arm['tangential']} ({name}) | {c['n_points']} | "
            f"{c['best']['b2']:.3f}, {c['best']['chi2_red']:.4f} | " + " | ".join(cells) + " |"
        )
    return out


def _omega_section(summary: Mapping[str, Any]) -> list[str]:
    om = summary.get("omega")
    out = ["## G* ~ omega^(1/2) for omega tau > dZ^2 (App. A, Tighe)", ""]
    if om is None:
        return out + [f"No omega study in {CONFIG_DIR}/.", ""]
    out += [
        f"{om.get('description', '').strip()} Config: `{om['config']}`; estimate "
        f"{om['estimate_h']:.2f} h on {summary.get('cores', 2)} cores beyond the default's run.",
        "",
    ]
    if om["status"] != "done":
        return out + [
            "Not yet run: `snakemake --cores 2 --configfile " + om["config"] + "`,"
            " then `jamshear beyond`.",
            "",
        ]
    out += [
        f"![Fig. 18 of the omega study]({FIG18_DOC}) (`results/beyond/{om.get('name', 'omega')}"
        "/figures/fig18.png`, copied to docs/ by hand after the run)",
        "",
        "The three App. A claims of the report on this sweep, per mu. The first two are "
        "the paper's statements judged here over omega up to 1, beyond the paper's range "
        "(<= 0.1): their verdicts on the paper's range are the default report's. The "
        "third is Tighe's prediction, with dZ = Z - Z_iso from the runs' measured Z "
        "(rattlers removed, Z_iso = 3) and only points above 3x their noise.",
        "",
        "| mu | claim | ours | verdict |",
        "|---|---|---|---|",
    ]
    for mu, claims in om["per_mu"].items():
        for c in claims:
            v = c["verdict"] + (f" ({c['decide']})" if c.get("decide") else "")
            out.append(f"| {mu} | {c['statement']} | {c['ours'] or '-'} | {v} |")
    out.append("")
    for mu, claims in om["per_mu"].items():
        for c in claims:
            for d in c["details"]:
                out.append(f"- mu = {mu}, {c['key']}: {d}")
    return out + [""]


def render_markdown(summary: Mapping[str, Any]) -> str:
    """docs/beyond.md: the two studies, their commands, estimates and verdicts."""
    out = [
        "# Beyond the paper: Hertzian contacts and G* ~ omega^(1/2)",
        "",
        "<!-- generated by `jamshear beyond` (jamshear.report.beyond); do not edit by hand -->",
        "",
        "Two questions the paper leaves open, run by the same pipeline on configs of their "
        f"own ({CONFIG_DIR}/: variants of the default config, outputs under "
        "results/beyond/<name>/) and judged by the same three-verdict rule as the paper's "
        "claims. A study not yet run says so; no number here is typed in by hand.",
        "",
        "```sh",
        "snakemake --cores 2 reproduce-paper",
        "snakemake --cores 2 --configfile config/systematics/baseline.yaml   # the reference",
    ]
    cfgs = [a["config"] for a in summary["laws"].values()]
    if summary.get("omega"):
        cfgs.append(summary["omega"]["config"])
    out += [f"snakemake --cores 2 --configfile {c}" for c in cfgs]
    out += [
        "jamshear beyond                                                      # this page",
        "```",
        "",
    ]
    out += _law_section(summary) + [""] + _omega_section(summary)
    studies = [*summary["laws"].items(), ("omega", summary.get("omega") or {})]
    kept = [
        f"{name} (run at {str(s['archived'].get('source_commit') or 'unknown')[:7]})"
        for name, s in studies
        if s.get("archived") and not s["archived"].get("stale")
    ]
    stale = [
        f"{name} (config changed in {', '.join(s['archived']['stale'])})"
        for name, s in studies
        if s.get("archived") and s["archived"].get("stale")
    ]
    if kept:
        out += [
            "Read from the archive of finished studies (docs/archive/, `jamshear archive`; "
            "a live run under --root wins): " + ", ".join(kept) + ".",
            "",
        ]
    if stale:
        out += ["Archived but stale, so not read (rerun them): " + ", ".join(stale) + ".", ""]
    out += [
        f"Provenance: jamshear {summary.get('jamshear_version', '?')}, "
        f"git {str(summary.get('git_commit', '?'))[:12]}.",
        "",
    ]
    return "\n".join(out)


def read_summary(path: str | Path) -> dict[str, Any]:
    """results/beyond/summary.json, checked for its schema (one line if it is not one)."""
    return read_summary_file(path, SUMMARY_SCHEMA)


def report_lines(summary: Mapping[str, Any], link: str | None = None) -> list[str]:
    """The report's section "Beyond the paper": one line per contact law (prediction, b2
    of both estimates, verdict) and per mu of the omega sweep (its G* claim), with a link
    to the page (docs/beyond.md) that has the rest."""
    where = f" ([details]({link}))" if link else ""
    intro = f"Questions the paper leaves open, run by this pipeline (`jamshear beyond`){where}:"
    out = ["## Beyond the paper", "", intro, ""]
    for name, arm in _law_rows(summary):
        ex = arm.get("exponents") or {}
        head = f"- Hertzian contacts, {arm['normal']} + {arm['tangential']} ({name}): "
        head += f"b2 = {arm['b2_predicted']:g} predicted"
        if arm["status"] != "done":
            out.append(f"{head}: not yet run (`{arm.get('config', '-')}`)")
            continue
        e1 = _num((ex.get("scaling") or {}).get("b2"))
        mf = _num((ex.get("scaling_model_free") or {}).get("b2"))
        held = [
            h
            for h in (arm.get("collapse") or {}).get("held", [])
            if close(h["b2"], arm["b2_predicted"])
        ]
        collapse = (
            f" (the collapse with b2 held there: chi^2 {held[0]['ratio']:.2f}x the best fit's)"
            if held
            else ""
        )
        out.append(f"{head}; ours E1 {e1}, model-free {mf}{collapse}: **{arm['verdict']}**")
    om = summary.get("omega")
    if om is not None and om["status"] != "done":
        out.append(f"- G* ~ omega^(1/2) above omega tau = dZ^2: not yet run (`{om['config']}`)")
    elif om is not None:
        for mu, claims in om["per_mu"].items():
            for c in claims:
                if c["key"] == "appA_gstar_sqrt":
                    out.append(
                        f"- G* ~ omega^(1/2) above omega tau = dZ^2, mu = {mu}: "
                        f"{c['ours'] or '-'}: **{c['verdict']}**"
                    )
    return out + [""]
