# Shared definitions: file patterns, run lists, input functions, job helpers.
#
# Everything about the sweep comes from jamshear.pipeline (no physics here): sweep gives
# the run keys and file names, cost the runtime and memory of each job; the rules only
# call the jamshear CLI.

import functools
import math
import os
import re
from pathlib import Path

import yaml

from jamshear.naming import CANON_FLOAT_RE, canon
from jamshear.pipeline import cost, sweep
from jamshear.pipeline.config import base_config, scan_config, shares_sim_tree
from jamshear.pipeline.paths import STUDY_SUMMARIES as STUDY_SUMMARY_FILES
from jamshear.pipeline.paths import side_path
from jamshear.pipeline.periods import PROTOCOL_TAG_RE, path_protocol
from jamshear.pipeline.studies import KINDS


wildcard_constraints:
    seed=r"\d+",
    mu=CANON_FLOAT_RE,
    phi=CANON_FLOAT_RE,
    gamma0=CANON_FLOAT_RE,
    omega=CANON_FLOAT_RE,
    proto=PROTOCOL_TAG_RE,
    fig=r"fig\d\d",


#: a systematics variant's base config (config key systematics, issue 17), else None
BASE = base_config(config)
#: the config whose phi_c half (scan, bisections, checkpoint) this DAG runs: the base's
#: with systematics.phi_c: base (the same files, params and config text as the base's
#: own run, so a finished base run is reused), else this config
SCAN_CFG = BASE if sweep.phi_c_shared(config) else config
#: the config whose files this results/sim tree holds: a variant's base where they share
#: it (the loader checks that they agree on the variant's own files), else this config;
#: the untagged run files stand for its protocol, its compressions for its saved sets
TREE_CFG = BASE if BASE is not None and shares_sim_tree(config, BASE) else config
P = sweep.paths(config)
FIGS = sweep.selected_figures(config)
SCAN = sweep.scan_runs(SCAN_CFG)
FIXED = sweep.fixed_runs(config)
FIXED_SET = set(FIXED)
HAS_SCAN = bool(SCAN)
HAS_RELATIVE = bool(sweep.relative_runs(config))
#: phi_c.refine: the coarse scan brackets the jump, a bisection per (mu, seed) on the
#: fine states inside the bracket (rule phi_c_bisect) gives phi_c (checkpoint phi_c)
REFINE = HAS_SCAN and bool(SCAN_CFG["phi_c"]["refine"])
BISECT_DIRS = (
    [
        P["bisect"].format(seed=s, mu=canon(mu))
        for mu in sweep.phi_c_mus(SCAN_CFG)
        for s in sweep.phi_c_seeds(SCAN_CFG)
    ]
    if REFINE
    else []
)


def _rel(path):
    """A resolved config's name: its path under results/ without .yaml."""
    return str(Path(path).relative_to(sweep.RESULTS).with_suffix(""))


#: the validated config with its defaults (results/config.yaml) and the part of it the
#: phi_c scan depends on (results/config_scan.yaml: editing a figure leaves it alone),
#: by name (path under results/ without .yaml; a variant's under systematics/<name>/);
#: keys sorted, so the text (a rule param, watched for reruns) depends only on content
CONFIG_TEXT = {
    _rel(P["config"]): yaml.safe_dump(
        dict(config), sort_keys=True, default_flow_style=None
    ),
    _rel(P["config_scan"]): yaml.safe_dump(
        scan_config(SCAN_CFG), sort_keys=True, default_flow_style=None
    ),
}
#: the study kinds whose summary the default report reads (jamshear.pipeline.studies):
#: rule study_summaries makes each with its own command, ``jamshear <group>``
SUMMARY_KINDS = [k for k in KINDS.values() if k.summary]
#: environment of every engine call: one thread per job (Snakemake schedules cores)
ENV1 = "NUMBA_NUM_THREADS={threads} OMP_NUM_THREADS={threads} MKL_NUM_THREADS={threads}"


def study_inputs():
    """The study configs, archived files and live study outputs (see STUDY_INPUTS) of
    the study kinds that the report summarises (SUMMARY_KINDS); empty where neither an
    archive nor a live study exists."""
    from jamshear.pipeline.archive import kept_files
    from jamshear.pipeline.paths import GROUPS

    # the archive less the pieces of kinds the report does not summarise
    unread = [
        f"/{GROUPS[g]}/" for g in KINDS if g not in {k.group for k in SUMMARY_KINDS}
    ]
    kept = [str(p) for p in kept_files() if not any(u in str(p) for u in unread)]
    live = sorted(
        str(p)
        for k in SUMMARY_KINDS
        for pattern in ("*/analysis/exponents.json", "*/dataset.nc")
        for p in Path(GROUPS[k.group]).glob(pattern)
    )
    if not kept and not live:
        return []
    configs = sorted(
        str(p)
        for k in SUMMARY_KINDS
        for p in (ROOT / "config" / k.group).glob("*.yaml")
    )
    return configs + kept + live


def option_of(input, name):
    """' --<name> <file>' where the job has the named input ``name``, else ''."""
    return f" --{name} {input.get(name)}" if name in input.keys() else ""


def side(kind, pattern):
    """The log or benchmark file of a job: results/<kind>/<output path>.<ext>."""
    return side_path(kind, pattern)


def files(keys, kind="run", cfg=None):
    """The run (or moduli) files of ``keys`` under ``cfg`` (default: this config)."""
    return [sweep.run_path(config if cfg is None else cfg, k, kind) for k in keys]


def relative_files(kind):
    """Input function: the run (or moduli) files of the phi_offset runs.

    Reads phi_c.csv, the output of the phi_c checkpoint, so these jobs are added to
    the DAG once the checkpoint has run; runs that coincide with a fixed run (scan or
    absolute) are not repeated.
    """

    def inner(wildcards):
        csv = checkpoints.phi_c.get().output.csv
        keys = resolved_relative(csv, os.stat(csv).st_mtime_ns)
        return [sweep.run_path(config, k, kind) for k in keys if k not in FIXED_SET]

    return inner


@functools.lru_cache(maxsize=4)
def resolved_relative(csv, mtime_ns):
    """The phi_offset runs resolved with phi_c.csv (once per version of the file)."""
    return tuple(sweep.resolve_relative(config, csv))


def phi_c_csv():
    return [P["phi_c"]] if HAS_SCAN else []


def engine_runtime(rule, steps):
    """runtime resource (minutes) of an engine job of ``steps`` integration steps; a
    retry (attempt 2, 3, after a walltime kill) asks for proportionally more."""
    return lambda wildcards, attempt: cost.runtime_minutes(config, rule, steps, attempt)


def protocol(wildcards):
    """The protocol of a run file: its name's tag, else TREE_CFG's periods."""
    return path_protocol(
        TREE_CFG, float(wildcards.gamma0), float(wildcards.omega), wildcards.proto
    )


def shear_periods(wildcards):
    return protocol(wildcards).periods


def shear_extra(wildcards):
    """--measure-period / --T-start of a tagged run (empty for an untagged one)."""
    return protocol(wildcards).shear_args()


def shear_runtime(wildcards, attempt):
    """runtime (minutes) of one shear job from its own size (N x steps)."""
    p = protocol(wildcards)
    per = 2.0 * math.pi / (float(wildcards.omega) * config["system"]["dt"])
    steps = math.ceil(p.periods * per) + (
        cost.start_steps(config) if p.T_start is not None else 0
    )
    return cost.runtime_minutes(config, "shear", steps, attempt)


def bisect_runtime(wildcards, attempt):
    """runtime (minutes) of one phi_c bisection: its bound of runs (cost model)."""
    steps = cost.bisect_steps(SCAN_CFG)
    return cost.runtime_minutes(SCAN_CFG, "shear", steps, attempt)


def bisect_mem_mb(wildcards, attempt):
    return cost.shear_mem_mb(
        SCAN_CFG, sweep.scan_omega(SCAN_CFG), SCAN_CFG["phi_c"]["gamma0"], attempt
    )


def shear_mem_mb(wildcards, attempt):
    return cost.shear_mem_mb(
        config, float(wildcards.omega), float(wildcards.gamma0), attempt
    )


def compress_runtime(wildcards, attempt):
    """runtime (minutes) of one compression, from N x its relaxation steps."""
    steps = cost.compress_steps(TREE_CFG, float(wildcards.mu))
    return cost.runtime_minutes(config, "compress", steps, attempt)


def compress_mem_mb(wildcards, attempt):
    return cost.compress_mem_mb(config, attempt)


def small_mem_mb(wildcards, attempt):
    """memory (MB) of a prepare job."""
    return cost.SMALL_JOB_MEM_MB * attempt


def compress_args(wildcards):
    """The saved set of a compression: TREE_CFG's (a variant's base's in a shared tree,
    also for the compressions only the base's phi_c scan needs)."""
    spec = sweep.compression_spec(TREE_CFG, float(wildcards.mu))
    args = []
    if spec["save_range"]:
        args.append("--save-range " + ":".join(canon(x) for x in spec["save_range"]))
    if spec["save_phi"]:
        args.append("--save-phi " + ",".join(canon(x) for x in spec["save_phi"]))
    if spec["fine"]:
        args.append("--fine " + ":".join(canon(x) for x in spec["fine"]))
    return " ".join(args)


def compress_stop(wildcards):
    return canon(sweep.compression_spec(TREE_CFG, float(wildcards.mu))["phi_stop"])


def write_text(path, text, log):
    """Write ``text`` to ``path`` atomically (the resolved config)."""
    from jamshear.provenance import atomic_path

    with atomic_path(path) as tmp:
        Path(tmp).write_text(text, encoding="utf-8")
    Path(log).write_text(f"wrote {path}\n", encoding="utf-8")


def figure_inputs():
    out = {
        "dataset": P["dataset"],
        "loops": P["loops"],
        "exponents": P["exponents"],
        "config": P["config"],
    }
    if HAS_SCAN:
        out["phi_c"] = P["phi_c"]
    return out


#: what the study summaries of a plain config's report are made from (rule
#: study_summaries): the study configs, the archive's files (docs/archive) and the
#: outputs of studies run under results/ -- listed here so that the DAG reruns the
#: summaries (and the report) when any of them changes; none for a variant's own run
STUDY_INPUTS = study_inputs() if BASE is None else []
#: the summaries the report reads: those of rule study_summaries, where there is
#: anything to summarise
STUDY_SUMMARIES = STUDY_SUMMARY_FILES if STUDY_INPUTS else {}


TARGETS = (
    [P["dataset"], P["loops"], P["exponents"], P["report"]]
    + phi_c_csv()
    + [P["figure_png"].format(fig=f) for f in FIGS]
    + [P["figure_pdf"].format(fig=f) for f in FIGS]
)
