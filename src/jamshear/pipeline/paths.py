"""The file layout under ``results/``: one pattern per pipeline output.

Every sweep parameter is a wildcard in the path (canonical floats, ``0.87``, ``1e-07``),
so a changed value gives new paths and only the jobs it affects run. A run measured or
started another way than the default (``shear.measure_period``, ``shear.T_start``) has a
protocol tag in its name (:func:`jamshear.pipeline.periods.protocol_tag`; empty for every
shipped config).

A systematics variant (issue 17, config key ``systematics``) keeps the simulation files
in the shared ``results/sim`` tree -- its runs are the baseline's wherever their paths
agree -- and writes its dataset, analysis, figures and report under
``results/systematics/<name>/`` (``results/beyond/<name>/`` for the studies beyond the
paper, ``systematics.group: beyond``); with ``systematics.phi_c: base`` its phi_c outputs are
its base config's (``results/analysis/phi_c.csv`` and the scan files beside it).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple

from jamshear.naming import canon


class RunKey(NamedTuple):
    """One shear run at an absolute packing fraction (its file name is
    :func:`run_path`; the sweep's run lists are of these, :mod:`jamshear.pipeline.sweep`)."""

    seed: int
    mu: float
    phi: float
    gamma0: float
    omega: float

    def sort_key(self) -> tuple[float, float, float, float, int]:
        """The dataset order: (mu, phi, gamma0, omega, seed)."""
        return (self.mu, self.phi, self.gamma0, self.omega, self.seed)


#: root of every pipeline output (relative to the Snakemake working directory)
RESULTS = "results"
#: where the systematics variants write their own outputs (one folder per name)
SYSTEMATICS = f"{RESULTS}/systematics"
#: where the studies beyond the paper (issue 19: other contact laws, the omega sweep of
#: App. A) write theirs: variants of ``systematics.group: beyond``
BEYOND = f"{RESULTS}/beyond"
#: where the study at the paper's own conditions (issue 31: N = 4000, omega = 1e-4, one
#: piece per sample and mu, combined by ``jamshear paper-conditions``) writes its pieces
PAPER_CONDITIONS = f"{RESULTS}/paper-conditions"
#: the summary ``jamshear beyond`` writes
BEYOND_SUMMARY = f"{BEYOND}/summary.json"
#: the output folder of each ``systematics.group``
GROUPS = {"systematics": SYSTEMATICS, "beyond": BEYOND, "paper-conditions": PAPER_CONDITIONS}
#: the summary the systematics table writes (``jamshear systematics``)
SYSTEMATICS_SUMMARY = f"{SYSTEMATICS}/summary.json"
#: the study summaries a plain config's report reads, made by the workflow's rule
#: ``study_summaries`` from the studies run under results/ and, for the others, their
#: archived outputs (docs/archive): so a fresh clone's report has the studies' lines
STUDIES = f"{RESULTS}/studies"
STUDY_SUMMARIES = {
    "systematics": f"{STUDIES}/systematics.json",
    "beyond": f"{STUDIES}/beyond.json",
    "paper-conditions": f"{STUDIES}/paper-conditions.json",
}


def system_tag(cfg: Mapping[str, Any]) -> str:
    """Directory of everything that depends on the initial states: N, T_th, history and
    the contact law (:func:`law_tag`)."""
    s = cfg["system"]
    return f"N{s['N']}_Tth{canon(s['T_th'])}_{s['history']}{law_tag(cfg)}"


def _law(cfg: Mapping[str, Any]) -> dict[str, str]:
    """The sub-models of ``system`` that differ from the paper's law (hooke, constant)."""
    from jamshear.engine.params import LAW_FIELDS

    s = cfg["system"]
    return {k: str(s[k]) for k, (_, d) in LAW_FIELDS.items() if s.get(k, d) != d}


def law_tag(cfg: Mapping[str, Any]) -> str:
    """``_hertz``, ``_mindlin``, ``_hertz_mindlin`` for a contact law other than the
    paper's (``system.normal``, ``system.tangential``), empty for the paper's: every
    file of another law has its own path, and every path of the paper's law is as
    before the sub-models existed."""
    return "".join(f"_{v}" for v in _law(cfg).values())


def law_options(cfg: Mapping[str, Any]) -> str:
    """The ``jamshear prepare`` options of the contact law (`` --normal hertz`` ...),
    empty for the paper's law, so that its prepare command is as before."""
    return "".join(f" --{k} {v}" for k, v in _law(cfg).items())


def variant_name(cfg: Mapping[str, Any]) -> str | None:
    """The systematics variant's name (``systematics.name``), None for a plain config."""
    sy = cfg.get("systematics")
    return str(sy["name"]) if sy else None


def phi_c_shared(cfg: Mapping[str, Any]) -> bool:
    """Whether the config takes its phi_c from its base config (``systematics.phi_c:
    base``): the scan, bisections and phi_c.csv are then the base's, not run again."""
    sy = cfg.get("systematics")
    return bool(sy) and sy.get("phi_c", "base") == "base"


def output_root(cfg: Mapping[str, Any]) -> str:
    """Where the config's dataset, analysis, figures and report go: ``results/`` for a
    plain config, ``results/<group>/<name>/`` for a variant (``systematics.group``:
    systematics or beyond)."""
    name = variant_name(cfg)
    if not name:
        return RESULTS
    return f"{GROUPS[cfg['systematics'].get('group') or 'systematics']}/{name}"


def scan_root(cfg: Mapping[str, Any]) -> str:
    """Where the config's phi_c outputs (scan config and datasets, phi_c.csv) go."""
    return RESULTS if phi_c_shared(cfg) else output_root(cfg)


def paths(cfg: Mapping[str, Any]) -> dict[str, str]:
    """File patterns (Snakemake wildcards in braces) of every pipeline output.

    The particle system (N, T_th, history) and dphi are literal directory names, the
    sweep parameters are wildcards (``proto``: the protocol tag, usually empty): a
    changed value gives new paths, so only the jobs it affects run. Other numerics (dt,
    phi_init, contact constants, periods at the default measurement, ...) are rule
    params, which Snakemake's params rerun trigger watches.
    """
    sim = f"{RESULTS}/sim/{system_tag(cfg)}"
    cmp_ = f"{sim}/dphi{canon(cfg['compression']['dphi'])}"
    run = "seed{seed}/mu{mu}/phi{phi}/g{gamma0}_w{omega}{proto}"
    out, scan = output_root(cfg), scan_root(cfg)
    return {
        "initial": f"{sim}/initial/seed{{seed}}.h5",
        "compress": f"{cmp_}/compress/seed{{seed}}/mu{{mu}}.h5",
        "run": f"{cmp_}/runs/{run}.h5",
        "moduli": f"{cmp_}/moduli/{run}.json",
        "config": f"{out}/config.yaml",
        "config_scan": f"{scan}/config_scan.yaml",
        "dataset_scan": f"{scan}/dataset_scan.nc",
        "dataset": f"{out}/dataset.nc",
        "loops": f"{out}/loops.nc",
        "phi_c": f"{scan}/analysis/phi_c.csv",
        "bisect": f"{cmp_}/phi_c_fine/seed{{seed}}/mu{{mu}}",
        "dataset_scan_fine": f"{scan}/dataset_scan_fine.nc",
        "analysis_dir": f"{out}/analysis",
        "exponents": f"{out}/analysis/exponents.json",
        "figure_png": f"{out}/figures/{{fig}}.png",
        "figure_pdf": f"{out}/figures/{{fig}}.pdf",
        "report": f"{out}/report.md",
        "logs": f"{RESULTS}/logs",
        "benchmarks": f"{RESULTS}/benchmarks",
    }


#: the file extensions of pipeline outputs, the only suffixes :func:`side_path` strips
OUTPUT_SUFFIXES = frozenset({".h5", ".json", ".nc", ".csv", ".yaml", ".md", ".png", ".pdf"})


def side_path(kind: str, output: str) -> str:
    """The log or benchmark file of the job writing ``output`` (a path or pattern under
    ``results/``): ``results/<kind>/<output without its extension>.log`` (``.tsv`` for
    ``kind="benchmarks"``); the workflow's ``side`` and the docs' benchmark tables share
    it. Only a real extension (:data:`OUTPUT_SUFFIXES`) is stripped: a directory output
    such as the phi_c bisection's ``.../mu0.1`` keeps its dotted name (``mu0.1.log``,
    not ``mu0.log``, which ``mu0.12`` would share)."""
    rel = Path(output).relative_to(RESULTS)
    if rel.suffix in OUTPUT_SUFFIXES:
        rel = rel.with_suffix("")
    ext = ".log" if kind == "logs" else ".tsv"
    return f"{RESULTS}/{kind}/{rel}{ext}"


def _wc(cfg: Mapping[str, Any], key: RunKey) -> dict[str, str]:
    from jamshear.pipeline.periods import protocol_tag

    return {
        "seed": str(key.seed),
        "mu": canon(key.mu),
        "phi": canon(key.phi),
        "gamma0": canon(key.gamma0),
        "omega": canon(key.omega),
        "proto": protocol_tag(cfg, key.gamma0, key.omega),
    }


def run_path(cfg: Mapping[str, Any], key: RunKey, kind: str = "run") -> str:
    """The file of one run (``kind`` "run" or "moduli"), with the config's protocol tag."""
    return paths(cfg)[kind].format(**_wc(cfg, key))


def compress_path(cfg: Mapping[str, Any], seed: int, mu: float) -> str:
    return paths(cfg)["compress"].format(seed=seed, mu=canon(mu))


def initial_path(cfg: Mapping[str, Any], seed: int) -> str:
    return paths(cfg)["initial"].format(seed=seed)
