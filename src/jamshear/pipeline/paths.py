"""The file layout under ``results/``: one pattern per pipeline output.

Every sweep parameter is a wildcard in the path (canonical floats, ``0.87``, ``1e-07``),
so a changed value gives new paths and only the jobs it affects run.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from jamshear.naming import canon

if TYPE_CHECKING:
    from jamshear.pipeline.sweep import RunKey

#: root of every pipeline output (relative to the Snakemake working directory)
RESULTS = "results"


def system_tag(cfg: Mapping[str, Any]) -> str:
    """Directory of everything that depends on the initial states: N, T_th, history."""
    s = cfg["system"]
    return f"N{s['N']}_Tth{canon(s['T_th'])}_{s['history']}"


def paths(cfg: Mapping[str, Any]) -> dict[str, str]:
    """File patterns (Snakemake wildcards in braces) of every pipeline output.

    The particle system (N, T_th, history) and dphi are literal directory names, the
    sweep parameters are wildcards: a changed value gives new paths, so only the jobs
    it affects run. Other numerics (dt, phi_init, contact constants, periods, ...) are
    rule params, which Snakemake's params rerun trigger watches.
    """
    sim = f"{RESULTS}/sim/{system_tag(cfg)}"
    cmp_ = f"{sim}/dphi{canon(cfg['compression']['dphi'])}"
    run = "seed{seed}/mu{mu}/phi{phi}/g{gamma0}_w{omega}"
    return {
        "initial": f"{sim}/initial/seed{{seed}}.h5",
        "compress": f"{cmp_}/compress/seed{{seed}}/mu{{mu}}.h5",
        "run": f"{cmp_}/runs/{run}.h5",
        "moduli": f"{cmp_}/moduli/{run}.json",
        "config": f"{RESULTS}/config.yaml",
        "config_scan": f"{RESULTS}/config_scan.yaml",
        "dataset_scan": f"{RESULTS}/dataset_scan.nc",
        "dataset": f"{RESULTS}/dataset.nc",
        "loops": f"{RESULTS}/loops.nc",
        "phi_c": f"{RESULTS}/analysis/phi_c.csv",
        "bisect": f"{cmp_}/phi_c_fine/seed{{seed}}/mu{{mu}}",
        "dataset_scan_fine": f"{RESULTS}/dataset_scan_fine.nc",
        "analysis_dir": f"{RESULTS}/analysis",
        "exponents": f"{RESULTS}/analysis/exponents.json",
        "figure_png": f"{RESULTS}/figures/{{fig}}.png",
        "figure_pdf": f"{RESULTS}/figures/{{fig}}.pdf",
        "report": f"{RESULTS}/report.md",
        "logs": f"{RESULTS}/logs",
        "benchmarks": f"{RESULTS}/benchmarks",
    }


def _wc(key: RunKey) -> dict[str, str]:
    return {
        "seed": str(key.seed),
        "mu": canon(key.mu),
        "phi": canon(key.phi),
        "gamma0": canon(key.gamma0),
        "omega": canon(key.omega),
    }


def run_path(cfg: Mapping[str, Any], key: RunKey, kind: str = "run") -> str:
    """The file of one run (``kind`` "run" or "moduli")."""
    return paths(cfg)[kind].format(**_wc(key))


def compress_path(cfg: Mapping[str, Any], seed: int, mu: float) -> str:
    return paths(cfg)["compress"].format(seed=seed, mu=canon(mu))


def initial_path(cfg: Mapping[str, Any], seed: int) -> str:
    return paths(cfg)["initial"].format(seed=seed)
