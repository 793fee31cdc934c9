"""The cost model of a pipeline config: job counts, runtime and memory, in one place.

* Runtime: an engine job (prepare, compress, shear) costs ``cost.engine_start_s`` plus
  N x steps x ``cost.ns_per_particle_step``; any other job ``cost.job_s`` (the config's
  ``cost`` block, tuned from ``jamshear bench``). :func:`job_seconds` is one job,
  :func:`runtime_minutes` the Snakemake ``runtime`` resource (x ``cost.runtime_factor``),
  :func:`cost` / :func:`estimate` / :func:`format_estimate` the totals per rule.
* Memory: :func:`shear_mem_mb`, :func:`compress_mem_mb`, :data:`SMALL_JOB_MEM_MB` --
  the ``mem_mb`` resources of the engine jobs (the constants below say where each
  term comes from).
* :func:`job_counts` -- jobs per rule, exactly what ``snakemake -n`` lists.

* Systematics variants (issue 17): :func:`beyond_base` -- the jobs and core-hours a
  variant adds to its base config's finished run (the shared files reused);
  :func:`job_counts` of a variant with ``systematics.phi_c: base`` includes the base's
  phi_c half (what a fresh ``snakemake -n`` lists).

``jamshear cost CONFIG [--ns-per-particle-step X] [--cores C] [--runs]``
(:mod:`jamshear.cli.studies`; and ``jamshear estimate --config CONFIG``) prints the
table (for a variant also what it adds to its base).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from jamshear.pipeline.bisect import quiet_start
from jamshear.pipeline.config import base_config, load_config, shares_sim_tree
from jamshear.pipeline.periods import protocol_tag, run_periods
from jamshear.pipeline.sweep import (
    FIGURES,
    absolute_runs,
    all_runs,
    compression_spec,
    compressions,
    fine_step,
    fixed_runs,
    phi_c_mus,
    phi_c_seeds,
    phi_c_shared,
    prepare_seeds,
    relative_runs,
    run_path,
    scan_runs,
    selected_figures,
)

__all__ = [
    "BASE_MEM_MB",
    "COMPRESS_BASE_MEM_MB",
    "COMPRESS_MB_PER_PARTICLE",
    "MIN_RUNTIME_MIN",
    "SERIES_BYTES_PER_STEP",
    "SHEAR_MB_PER_PARTICLE",
    "SMALL_JOB_MEM_MB",
    "SHEAR_T_START_MAX_STEPS",
    "beyond_base",
    "compress_mem_mb",
    "compress_steps",
    "cost",
    "estimate",
    "figure_budget",
    "format_figure_budget",
    "bisect_jobs",
    "bisect_runs_bound",
    "bisect_steps",
    "format_estimate",
    "job_counts",
    "job_seconds",
    "runtime_minutes",
    "shear_mem_mb",
    "shear_steps",
    "start_steps",
]

#: shortest runtime resource (minutes) asked for: schedulers round small requests up
MIN_RUNTIME_MIN = 5
#: memory (MB) of a Python interpreter with numpy, h5py and the numba-compiled engine
BASE_MEM_MB = 500
#: bytes a step of a shear run holds: the per-step stress series (8-byte floats), twice
#: while the run file is written
SERIES_BYTES_PER_STEP = 16
#: MB a particle of a shear run holds (state, neighbour list, contact springs): ~1 kB
SHEAR_MB_PER_PARTICLE = 1e-3
#: memory (MB) of a compression job before its states: interpreter + engine + HDF5 buffers
COMPRESS_BASE_MEM_MB = 600
#: MB a particle of a compression holds (states are streamed to the file one by one)
COMPRESS_MB_PER_PARTICLE = 2e-3
#: memory (MB) of a prepare job (one small state)
SMALL_JOB_MEM_MB = 1000

#: the rules that run the engine (cost N x steps); the others cost cost.job_s a job
ENGINE_RULES = ("prepare", "compress", "shear", "phi_c_bisect")
#: the rules that only collect inputs or write the config: no cost
FREE_RULES = ("reproduce-paper", "resolved_config")


def shear_steps(cfg: Mapping[str, Any], omega: float, gamma0: float) -> int:
    """Integration steps of one shear run: periods x 2 pi / (omega dt), with the run's
    periods from :func:`jamshear.pipeline.periods.run_periods`."""
    per = 2.0 * math.pi / (float(omega) * cfg["system"]["dt"])
    return int(math.ceil(run_periods(cfg, float(gamma0), float(omega)) * per))


#: the relaxation cap of ``jamshear shear --T-start`` (its ``--T-start-max-steps`` default),
#: which the shear rule leaves as it is
SHEAR_T_START_MAX_STEPS = 200_000


def start_steps(cfg: Mapping[str, Any]) -> int:
    """Assumed relaxation steps before each shear run with ``shear.T_start`` (the quiet
    start of the runs themselves): ``cost.quiet_start_steps``, at most the CLI's cap;
    0 without ``shear.T_start``."""
    if cfg["shear"].get("T_start") is None:
        return 0
    return min(int(cfg["cost"]["quiet_start_steps"]), SHEAR_T_START_MAX_STEPS)


def compress_steps(cfg: Mapping[str, Any], mu: float) -> int:
    """Assumed integration steps of one compression (cost.relax_steps per dphi step;
    inside a ``compression.fine`` window, per fine step)."""
    spec = compression_spec(cfg, mu)
    dphi = cfg["compression"]["dphi"]
    n = round((spec["phi_stop"] - cfg["system"]["phi_init"]) / dphi)
    if spec["fine"]:
        a, b, step = spec["fine"]
        width = min(b, spec["phi_stop"]) - a
        n += round(width / step) - round(width / dphi)
    return int(n * cfg["cost"]["relax_steps"])


def bisect_runs_bound(cfg: Mapping[str, Any]) -> int:
    """Runs of one phi_c bisection (``phi_c.refine``), an upper bound for a clean
    bracket: ceil(log2(coarse step / fine step)) + ``analysis.persist``
    (:func:`jamshear.analysis.phi_c_bisect.max_evaluations`); the widest coarse step
    of the phi_c mus."""
    if not cfg["phi_c"]["refine"] or not scan_runs(cfg):
        return 0
    from jamshear.analysis.phi_c_bisect import max_evaluations
    from jamshear.pipeline.sweep import scan_phis

    step = fine_step(cfg)
    persist = int(cfg["analysis"].get("persist", 1))
    widest = 1
    for mu in phi_c_mus(cfg):
        phis = scan_phis(cfg, mu)
        coarse = (phis[1] - phis[0]) if len(phis) > 1 else step
        widest = max(widest, round(coarse / step))
    return max_evaluations(widest, persist)


#: with phi_c.T_start, the bracket's two ends are run again first (quiet_bracket); a
#: walk along the coarse states adds more, which this bound leaves out
RECHECK_RUNS = 2


def bisect_steps(cfg: Mapping[str, Any]) -> int:
    """Integration steps of one phi_c bisection job (its bound of runs; with
    ``phi_c.T_start`` plus the two rechecks and ``cost.quiet_start_steps`` of relaxation
    per run, at most ``phi_c.T_start_max_steps``)."""
    from jamshear.pipeline.sweep import scan_omega

    runs = bisect_runs_bound(cfg)
    per_run = shear_steps(cfg, scan_omega(cfg), cfg["phi_c"]["gamma0"])
    if runs and quiet_start(cfg):
        runs += RECHECK_RUNS
        per_run += min(
            int(cfg["cost"]["quiet_start_steps"]), int(cfg["phi_c"]["T_start_max_steps"])
        )
    return runs * per_run


def _target_rules(cfg: Mapping[str, Any], target: str) -> dict[str, int]:
    figs = selected_figures(cfg)
    out = {"resolved_config": 2, "aggregate": 1, "analyze": 1}
    out.update({f: 1 for f in figs})
    out["report"] = 1
    if base_config(cfg) is None and _has_studies():
        out["study_summaries"] = 1  # the report's study summaries (a plain config's)
    out[target] = 1
    return out


def _has_studies() -> bool:
    """Whether the workflow's rule study_summaries is in a fresh plain run's DAG: where
    the repository keeps archived studies (workflow/rules/common.smk, STUDY_INPUTS)."""
    from jamshear.pipeline.archive import kept_files

    return bool(kept_files())


def job_counts(
    cfg: Mapping[str, Any],
    phi_c: Any = None,
    *,
    pre_checkpoint: bool = False,
    target: str = "reproduce-paper",
    own_only: bool = False,
) -> dict[str, int]:
    """Jobs per rule of a fresh run of ``target`` (rule names as in the Snakefile).

    ``pre_checkpoint=True``: exactly what ``snakemake -n`` lists before the phi_c
    checkpoint has run (the relative runs are not known yet; nor, with ``phi_c.refine``,
    the fine scan runs). Otherwise the relative runs are
    resolved with ``phi_c`` if given, else counted as their distinct unresolved keys
    (an upper bound: resolved keys may coincide with others). The phi_c bisections
    (``phi_c.refine``) are one job per (mu, seed) of the phi_c scan. A systematics
    variant with ``systematics.phi_c: base`` runs its base's phi_c half (scan, its
    compressions, bisections, checkpoint) in the same DAG: those jobs are counted too
    (a fresh run; with the base's outputs present Snakemake skips them), unless
    ``own_only``.
    """
    n_runs = len(fixed_runs(cfg))
    if not pre_checkpoint:
        if phi_c is not None:
            n_runs = len(all_runs(cfg, phi_c))
        else:
            n_runs += len(relative_runs(cfg))
    scan_cfg = base_config(cfg) if phi_c_shared(cfg) and not own_only else cfg
    assert scan_cfg is not None
    seeds, comps = set(prepare_seeds(cfg)), set(compressions(cfg))
    if scan_cfg is not cfg:
        # the base's scan runs are files of their own (untagged), unless a fixed run of
        # the variant is the same file
        own = {run_path(cfg, k) for k in fixed_runs(cfg)}
        n_runs += len({run_path(scan_cfg, k) for k in scan_runs(scan_cfg)} - own)
        seeds |= {k.seed for k in scan_runs(scan_cfg)}
        comps |= {(k.seed, k.mu) for k in scan_runs(scan_cfg)}
    counts = {"prepare": len(seeds), "compress": len(comps), "shear": n_runs}
    if scan_runs(scan_cfg):
        counts["aggregate_scan"] = 1
        counts["phi_c"] = 1
        if bisect_jobs(scan_cfg):
            counts["phi_c_bisect"] = bisect_jobs(scan_cfg)
            counts["aggregate_scan_fine"] = 1
    counts.update(_target_rules(cfg, target))
    return {k: v for k, v in counts.items() if v}


def cost(cfg: Mapping[str, Any], phi_c: Any = None) -> dict[str, dict[str, float]]:
    """Per rule: ``{"jobs", "particle_steps", "fixed_s"}`` of a fresh full run.

    particle_steps = N x integration steps (shear: periods x 2 pi/(omega dt); compress:
    (phi_stop - phi_init)/dphi x cost.relax_steps; prepare: cost.prepare_steps);
    fixed_s is the per-job start cost (cost.engine_start_s or cost.job_s) summed.
    Relative runs are counted unresolved when no phi_c table is given. A systematics
    variant's own jobs only (not its base's phi_c half: :func:`job_counts` lists it;
    :func:`beyond_base` is what the variant adds to a finished base run).
    """
    n = cfg["system"]["N"]
    c = cfg["cost"]
    runs = fixed_runs(cfg)
    rel = [] if phi_c is not None else relative_runs(cfg)
    if phi_c is not None:
        runs = all_runs(cfg, phi_c)
    counts = job_counts(cfg, phi_c, own_only=True)
    out: dict[str, dict[str, float]] = {}
    start = start_steps(cfg)
    steps_shear = sum(shear_steps(cfg, k.omega, k.gamma0) + start for k in runs) + sum(
        shear_steps(cfg, k.omega, k.gamma0) + start for k in rel
    )
    engine = {
        "prepare": len(prepare_seeds(cfg)) * c["prepare_steps"],
        "compress": sum(compress_steps(cfg, mu) for _, mu in compressions(cfg)),
        "shear": steps_shear,
        "phi_c_bisect": counts.get("phi_c_bisect", 0) * bisect_steps(cfg),
    }
    for rule, jobs in counts.items():
        if rule in engine:
            out[rule] = {
                "jobs": jobs,
                "particle_steps": float(n) * engine[rule],
                "fixed_s": jobs * c["engine_start_s"],
            }
        elif rule in FREE_RULES:
            out[rule] = {"jobs": jobs, "particle_steps": 0.0, "fixed_s": 0.0}
        else:
            out[rule] = {"jobs": jobs, "particle_steps": 0.0, "fixed_s": jobs * c["job_s"]}
    return out


def _run_ids(cfg: Mapping[str, Any]) -> set[tuple[Any, ...]]:
    """Every run of a config (relative runs unresolved) as (key, protocol tag, tree)."""
    from jamshear.pipeline.paths import paths

    tree = paths(cfg)["run"].split("/runs/")[0]
    keys: list[Any] = list(fixed_runs(cfg)) + list(relative_runs(cfg))
    return {(k, protocol_tag(cfg, k.gamma0, k.omega), tree) for k in keys}


def added_states(
    cfg: Mapping[str, Any], base: Mapping[str, Any]
) -> tuple[list[int], list[tuple[int, float]]]:
    """The initial states (seeds) and compressions (seed, mu) a variant makes that its
    base's run does not: all of them where the two do not share the sim tree
    (:func:`jamshear.pipeline.config.shares_sim_tree`). The one rule by which both the
    estimate (:func:`beyond_base`) and the measured cost of a finished variant
    (:func:`jamshear.pipeline.systematics.measured`) count a variant's own jobs; its own
    runs differ between the two only in that the measured cost resolves the runs
    relative to phi_c with the phi_c table the variant used."""
    same_tree = shares_sim_tree(cfg, base)
    base_comps = {tuple(x) for x in compressions(base)} if same_tree else set()
    base_seeds = set(prepare_seeds(base)) if same_tree else set()
    return (
        [s for s in prepare_seeds(cfg) if s not in base_seeds],
        [tuple(sm) for sm in compressions(cfg) if tuple(sm) not in base_comps],
    )


def beyond_base(cfg: Mapping[str, Any], ns: float | None = None) -> dict[str, Any]:
    """What a systematics variant adds to its base config's finished run (issue 17).

    ``{"rules": {rule: {"jobs", "core_h"}}, "core_h", "runs", "base_phi_c_core_h"}``:
    the shear runs, compressions and initial states whose files the base has not made
    (relative runs unresolved: a run at phi_c + offset is the base's if the base has the
    same (seed, mu, offset, gamma0, omega) and protocol tag), the variant's own phi_c
    half (``systematics.phi_c: own``), and the aggregate, analysis, figures and report
    (``cost.job_s`` each). ``base_phi_c_core_h``: the base's phi_c half, which a variant
    with ``phi_c: base`` runs first if the base has not. For a plain config: its cost.
    """
    c = cfg["cost"]
    ns = c["ns_per_particle_step"] if ns is None else ns
    n = cfg["system"]["N"]
    base = base_config(cfg)
    if base is None:
        est = estimate(cfg, ns)
        return {"rules": {}, "core_h": est["total"], "runs": None, "base_phi_c_core_h": 0.0}
    same_tree = shares_sim_tree(cfg, base)
    base_ids = _run_ids(base) if same_tree else set()
    mine = [r for r in _run_ids(cfg) if r not in base_ids]
    start = start_steps(cfg)
    steps = {
        "shear": sum(shear_steps(cfg, k.omega, k.gamma0) + start for k, _, _ in mine),
        "compress": 0,
        "prepare": 0,
        "phi_c_bisect": 0,
    }
    new_seeds, new_comps = added_states(cfg, base)
    steps["compress"] = sum(compress_steps(cfg, mu) for _, mu in new_comps)
    steps["prepare"] = len(new_seeds) * c["prepare_steps"]
    jobs = {
        "prepare": len(new_seeds),
        "compress": len(new_comps),
        "shear": len(mine),
        "phi_c_bisect": bisect_jobs(cfg),
    }
    steps["phi_c_bisect"] = jobs["phi_c_bisect"] * bisect_steps(cfg)
    rules: dict[str, dict[str, float]] = {}
    for rule, j in jobs.items():
        if j:
            sec = n * steps[rule] * ns * 1e-9 + j * c["engine_start_s"]
            rules[rule] = {"jobs": j, "core_h": sec / 3600.0}
    other = {k: v for k, v in job_counts(cfg, own_only=True).items() if k not in ENGINE_RULES}
    if phi_c_shared(cfg):  # results/config_scan.yaml is the base's
        other["resolved_config"] = 1
    for rule, j in other.items():
        cost_s = 0.0 if rule in FREE_RULES else j * c["job_s"]
        rules[rule] = {"jobs": j, "core_h": cost_s / 3600.0}
    base_pc = 0.0
    if phi_c_shared(cfg):
        scan = scan_runs(base)
        sec = sum(
            n * shear_steps(base, k.omega, k.gamma0) * ns * 1e-9 + c["engine_start_s"] for k in scan
        ) + bisect_jobs(base) * (n * bisect_steps(base) * ns * 1e-9 + c["engine_start_s"])
        base_pc = sec / 3600.0
    return {
        "rules": rules,
        "core_h": sum(r["core_h"] for r in rules.values()),
        "runs": len(mine),
        "base_phi_c_core_h": base_pc,
    }


def format_beyond_base(cfg: Mapping[str, Any], ns: float | None = None, cores: int = 1) -> str:
    """The lines of :func:`beyond_base` (empty for a plain config)."""
    if not cfg.get("systematics"):
        return ""
    b = beyond_base(cfg, ns)
    sy = cfg["systematics"]
    lines = [
        f"systematics variant {sy['name']} (axis {sy['axis']}) beyond its base "
        f"{sy['base']} (the base's finished run reused):"
    ]
    for rule, r in b["rules"].items():
        lines.append(f"  {rule:<18}{int(r['jobs']):>6} jobs {r['core_h']:>9.3f} core-h")
    lines.append(
        f"  total {b['core_h']:.3f} core-h = {b['core_h'] / cores:.3f} h on {cores} core(s), "
        f"perfect packing ({b['runs']} new runs, relative runs unresolved)"
    )
    if b["base_phi_c_core_h"]:
        lines.append(
            f"  + the base's phi_c (scan and bisections), if the base has not run: "
            f"{b['base_phi_c_core_h']:.3f} core-h"
        )
    return "\n".join(lines)


def job_seconds(cfg: Mapping[str, Any], rule: str, steps: int = 0) -> float:
    """Estimated seconds of one job of ``rule`` with ``steps`` integration steps."""
    c = cfg["cost"]
    if rule in ENGINE_RULES:
        return c["engine_start_s"] + cfg["system"]["N"] * steps * c["ns_per_particle_step"] * 1e-9
    return c["job_s"]


def estimate(
    config: Any,
    ns_per_particle_step: float | None = None,
    phi_c: Any = None,
) -> dict[str, float]:
    """Core-hours per rule of a fresh run (plus ``"total"``), at the given engine speed.

    ``config``: a path or mapping (validated with
    :func:`jamshear.pipeline.config.load_config`) or an already loaded config;
    ``ns_per_particle_step`` defaults to the config's cost block.
    """
    cfg = config if _is_loaded(config) else load_config(config)
    ns = (
        cfg["cost"]["ns_per_particle_step"]
        if ns_per_particle_step is None
        else ns_per_particle_step
    )
    out = {}
    for rule, c in cost(cfg, phi_c).items():
        out[rule] = (c["particle_steps"] * ns * 1e-9 + c["fixed_s"]) / 3600.0
    out["total"] = sum(out.values())
    return out


def _is_loaded(config: Any) -> bool:
    return (
        isinstance(config, Mapping)
        and "cost" in config
        and "figures" in config
        and all(f in config["figures"] for f in FIGURES)
    )


def format_estimate(cfg: Mapping[str, Any], ns: float | None = None, cores: int = 1) -> str:
    """A table of jobs, particle-steps and core-hours per rule (and wall hours on ``cores``)."""
    est = estimate(cfg, ns)
    cst = cost(cfg)
    w = max(16, 1 + max(len(r) for r in cst))
    lines = [f"{'rule':<{w}}{'jobs':>8}{'particle-steps':>16}{'core-h':>11}"]
    for rule, c in cst.items():
        lines.append(
            f"{rule:<{w}}{int(c['jobs']):>8}{c['particle_steps']:>16.3g}{est[rule]:>11.3f}"
        )
    lines.append(f"{'total':<{w}}{'':>8}{'':>16}{est['total']:>11.3f}")
    lines.append(
        f"wall time on {cores} core(s), perfect packing: {est['total'] / cores:.3f} h "
        f"(shear alone {est.get('shear', 0.0) / cores:.3f} h); relative runs unresolved "
        "(upper bound)"
    )
    return "\n".join(lines)


def runtime_minutes(cfg: Mapping[str, Any], rule: str, steps: int = 0, attempt: int = 1) -> int:
    """The ``runtime`` resource (minutes) of one job: :func:`job_seconds` x
    ``cost.runtime_factor``, at least :data:`MIN_RUNTIME_MIN`; a retry (``attempt`` 2, 3
    after a walltime kill) asks for proportionally more."""
    s = job_seconds(cfg, rule, steps)
    return max(MIN_RUNTIME_MIN, int(s * cfg["cost"]["runtime_factor"] / 60.0) + 1) * attempt


def shear_mem_mb(cfg: Mapping[str, Any], omega: float, gamma0: float, attempt: int = 1) -> int:
    """The ``mem_mb`` resource of one shear run at (omega, gamma0): interpreter + engine,
    the per-step stress series of :func:`shear_steps` steps and the particles' state."""
    steps = shear_steps(cfg, omega, gamma0)
    mb = (
        BASE_MEM_MB
        + SERIES_BYTES_PER_STEP * steps / 2**20
        + SHEAR_MB_PER_PARTICLE * cfg["system"]["N"]
    )
    return int(mb * attempt)


def compress_mem_mb(cfg: Mapping[str, Any], attempt: int = 1) -> int:
    """The ``mem_mb`` resource of one compression (independent of its saved set)."""
    return int((COMPRESS_BASE_MEM_MB + COMPRESS_MB_PER_PARTICLE * cfg["system"]["N"]) * attempt)


def figure_budget(cfg: Mapping[str, Any], ns: float | None = None) -> list[dict[str, Any]]:
    """Per selected figure: its runs (absolute + relative, unresolved) and their core-hours,
    all and new (not run for the phi_c scan or an earlier figure), the scan itself as
    ``phi_c scan``. Where cost forces a choice, this is where a run's price shows."""
    c = cfg["cost"]
    ns = c["ns_per_particle_step"] if ns is None else ns
    n = cfg["system"]["N"]

    def core_h(keys: list[Any]) -> float:
        steps = sum(shear_steps(cfg, k.omega, k.gamma0) for k in keys)
        return (n * steps * ns * 1e-9 + len(keys) * (c["engine_start_s"] + c["job_s"])) / 3600

    seen: set[Any] = set(scan_runs(cfg))
    scan = list(seen)
    scan_h = core_h(scan) + _bisect_core_h(cfg, ns)
    rows = [
        {
            "figure": "phi_c scan",
            "runs": len(scan) + bisect_jobs(cfg) * bisect_runs_bound(cfg),
            "core_h": scan_h,
            "new_core_h": scan_h,
        }
    ]
    for f in selected_figures(cfg):
        keys = list(absolute_runs(cfg, f)) + list(relative_runs(cfg, f))
        new = [k for k in keys if k not in seen]
        seen.update(keys)
        rows.append(
            {"figure": f, "runs": len(keys), "core_h": core_h(keys), "new_core_h": core_h(new)}
        )
    return rows


def bisect_jobs(cfg: Mapping[str, Any]) -> int:
    """phi_c bisection jobs: one per (mu, seed) of the phi_c scan with ``phi_c.refine``."""
    if not cfg["phi_c"]["refine"] or not scan_runs(cfg):
        return 0
    return len(phi_c_mus(cfg)) * len(phi_c_seeds(cfg))


def _bisect_core_h(cfg: Mapping[str, Any], ns: float) -> float:
    jobs = bisect_jobs(cfg)
    steps = jobs * bisect_steps(cfg)
    return (cfg["system"]["N"] * steps * ns * 1e-9 + jobs * cfg["cost"]["engine_start_s"]) / 3600


def format_figure_budget(cfg: Mapping[str, Any], ns: float | None = None) -> str:
    """The table of :func:`figure_budget` (shear runs only; compressions are shared)."""
    lines = [f"{'figure':<12} {'runs':>6} {'core-h':>8} {'new core-h':>11}"]
    for r in figure_budget(cfg, ns):
        lines.append(
            f"{r['figure']:<12} {r['runs']:>6} {r['core_h']:>8.3f} {r['new_core_h']:>11.3f}"
        )
    return "\n".join(lines)
