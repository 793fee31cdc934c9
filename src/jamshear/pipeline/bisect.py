"""The fine pass of the phi_c search (``phi_c.refine``): one job per (mu, seed) that
bisects the coarse bracket on the fine compression states (App. D's 1e-4).

``jamshear phi-c-bisect`` reads the coarse scan (results/dataset_scan.nc), takes the
bracket (phi_lo, phi_hi] of its (mu, seed) with the criterion of
:func:`jamshear.analysis.phi_c.find_phi_c`, and runs G(gamma0 = phi_c.gamma0) on the
fine states that :func:`jamshear.analysis.phi_c_bisect.bisect` asks for: ordinary run
files (the shear protocol, the run periods of :func:`jamshear.pipeline.periods.run_periods`)
in one output directory, with ``bisection.json`` (bracket, states run, ambiguity). The
directory is written under a temporary name and renamed when complete. The phi_c
checkpoint then applies the one criterion to the coarse and the fine points together
(:func:`jamshear.analysis.phi_c_search.refined_table`).
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from jamshear.errors import JamshearError
from jamshear.naming import canon, canon_float, close
from jamshear.progress import log

#: the summary written next to the run files of one bisection
SUMMARY = "bisection.json"


def run_name(phi: float, gamma0: float, omega: float) -> str:
    """File name of one bisection run inside its (mu, seed) folder."""
    return f"phi{canon(phi)}_g{canon(gamma0)}_w{canon(omega)}.h5"


def coarse_points(ds: Any, mu: float, seed: int, gamma0: float) -> tuple[np.ndarray, ...]:
    """(phi, G, G_noise) of the coarse scan of (mu, seed) at gamma0, sorted by phi."""
    from jamshear.analysis.frame import reduce_runs
    from jamshear.analysis.phi_c import scan_frame

    df = scan_frame(ds, gamma0)
    df = df[close(df["mu"].to_numpy(dtype=float), mu) & (df["seed"] == seed)]
    df = reduce_runs(df, ["mu", "seed", "phi"]).sort_values("phi")
    return (
        df["phi"].to_numpy(dtype=float),
        df["G_storage"].to_numpy(dtype=float),
        df["G_storage_noise"].to_numpy(dtype=float),
    )


def quiet_bracket(
    coarse: list[float], hi: int, run: Callable[[float], bool]
) -> tuple[int | None, int | None]:
    """The coarse bracket again, on runs of the coarse states with the bisection's own
    start (``phi_c.T_start``): indices (lo, hi) into the sorted ``coarse`` phis with
    ``run(lo)`` failing and ``run(hi)`` passing, starting from the scan's bracket
    (``hi`` = the scan's phi_c). Walks down while the state below passes, else up while
    ``hi`` fails; ``run`` is called at most once per state. lo is None when the first
    scan state passes (an open bracket), hi None when none passes (never jammed)."""
    lo = hi - 1
    if lo >= 0 and run(coarse[lo]):
        hi, lo = lo, lo - 1
        while lo >= 0 and run(coarse[lo]):
            hi, lo = lo, lo - 1
        return (lo if lo >= 0 else None), hi
    while not run(coarse[hi]):
        lo, hi = hi, hi + 1
        if hi == len(coarse):
            return lo, None
    return (lo if lo >= 0 else None), hi


def run_bisection(
    cfg: Mapping[str, Any],
    scan_ds: Any,
    comp: str | os.PathLike[str],
    mu: float,
    seed: int,
    out_dir: str | os.PathLike[str],
    quiet: bool = False,
) -> dict[str, Any]:
    """Bisect the coarse bracket of (mu, seed); write the runs and the summary to
    ``out_dir`` (atomically: a temporary directory renamed at the end). Returns the
    summary.

    With ``phi_c.T_start`` set, every run of the bisection starts from its state
    relaxed further to T < T_start (docs/discontinuity_periods.md: at T_th the residual
    motion dominates the response to gamma0 = 1e-7 next to phi_c), and the bracket is
    first checked again on the coarse states with that start (:func:`quiet_bracket`):
    those reruns are part of the bisection's runs and take the place of the scan's
    runs of the same states (:func:`jamshear.analysis.phi_c_search.refined_table`).
    """
    from jamshear.analysis import analysis_settings
    from jamshear.analysis.phi_c import find_phi_c
    from jamshear.analysis.phi_c_bisect import bisect, fine_grid, grid_index
    from jamshear.analysis.phi_c_search import coarse_bracket, passes
    from jamshear.engine import io
    from jamshear.engine.protocols import shear
    from jamshear.pipeline.periods import run_periods
    from jamshear.pipeline.sweep import fine_step, scan_omega, scan_phis

    st = analysis_settings(cfg)
    g_th, nf, persist = st["G_th"], st["noise_factor"], int(st["persist"])
    gamma0 = float(cfg["phi_c"]["gamma0"])
    omega = scan_omega(cfg)
    periods = run_periods(cfg, gamma0, omega)
    step = fine_step(cfg)
    T_start = bisect_T_start(cfg)
    recheck = quiet_start(cfg)
    max_steps = int(cfg["phi_c"]["T_start_max_steps"])
    phi, G, noise = coarse_points(scan_ds, mu, seed, gamma0)
    window = scan_phis(cfg, mu)
    if phi.size == 0:
        raise JamshearError(
            f"no coarse scan runs of mu={canon(mu)}, seed={seed} at gamma0={canon(gamma0)} in "
            "the scan dataset"
        )
    pc = find_phi_c(phi, G, noise, g_th, nf, persist)
    lo, hi = coarse_bracket(list(phi), pc)
    summary: dict[str, Any] = {
        "mu": float(mu),
        "seed": int(seed),
        "gamma0": gamma0,
        "omega": omega,
        "periods": periods,
        "step": step,
        "T_start": T_start,
        "T_start_max_steps": max_steps,
        "phi_c_coarse": pc,
        "phi_lo": lo,
        "runs": [],
        "ambiguous": False,
        "note": "",
    }
    dest = Path(out_dir)
    dest.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{dest.name}.", suffix=".tmp", dir=dest.parent))
    results: dict[float, bool] = {}

    def run_one(p: float) -> bool:
        if p in results:
            return results[p]
        kind = "coarse recheck" if np.any(close(phi, p)) else "fine"
        state = io.load_state(comp, phi=p)
        out = tmp / run_name(p, gamma0, omega)
        res = shear(
            state,
            out,
            gamma0,
            omega,
            periods,
            cfg["shear"]["measure_period"],
            cfg["shear"]["samples_per_period"],
            T_start,
            T_start_max_steps=max_steps,
            attrs={"source": str(comp), "protocol": "phi_c bisection"},
            quiet=True,
        )
        good = bool(passes([p], [res["G_storage"]], [res["G_storage_noise"]], g_th, nf)[0])
        results[p] = good
        summary["runs"].append(
            {
                "phi": p,
                "G_storage": res["G_storage"],
                "passes": good,
                "kind": kind,
                "T_at_start": res["T_at_start"],
                "relax_steps": res["relax_steps_before_shear"],
            }
        )
        log(
            f"phi-c-bisect mu={canon(mu)} seed={seed}: phi={canon(p)} ({kind}) "
            f"G={res['G_storage']:.3g} +- {res['G_storage_noise']:.2g} -> "
            f"{'jammed' if good else 'not jammed'}",
            quiet,
        )
        return good

    try:
        if recheck and math.isfinite(hi):
            coarse = sorted(float(p) for p in phi)
            i_lo, i_hi = quiet_bracket(coarse, coarse.index(float(hi)), run_one)
            lo = coarse[i_lo] if i_lo is not None else math.nan
            hi = coarse[i_hi] if i_hi is not None else math.nan
            summary["phi_lo"] = lo
        summary["phi_hi"] = hi
        if not (math.isfinite(lo) and math.isfinite(hi)):
            summary["note"] = (
                "the coarse scan never jammed" if not math.isfinite(hi) else "open bracket"
            )
        else:
            grid = fine_grid(lo, step, max(window))
            if recheck:
                known = {grid_index(grid, p): k for p, k in results.items() if p >= lo}
            else:
                ok = passes(phi, G, noise, g_th, nf)
                known = {
                    grid_index(grid, p): bool(k) for p, k in zip(phi, ok, strict=True) if p >= lo
                }
            # with the quiet start a failed persistence check may leave no state above
            # known to pass: then the coarse states above are run again, upwards
            probes = [grid_index(grid, p) for p in phi if p > lo] if recheck else None
            _, amb = bisect(
                grid, known, grid_index(grid, lo), grid_index(grid, hi), run_one, persist, probes
            )
            summary["ambiguous"] = bool(amb)
        (tmp / SUMMARY).write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
        if dest.exists():
            shutil.rmtree(dest)
        os.replace(tmp, dest)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return summary


def quiet_start(cfg: Mapping[str, Any]) -> bool:
    """Whether the bisection has its own quiet start (``phi_c.T_start``): its runs relax
    further first, and the scan's bracket ends are run again with that start."""
    return cfg["phi_c"]["T_start"] is not None


def bisect_T_start(cfg: Mapping[str, Any]) -> float | None:
    """The start of the bisection's runs: ``phi_c.T_start``, else ``shear.T_start``."""
    return float(cfg["phi_c"]["T_start"]) if quiet_start(cfg) else cfg["shear"]["T_start"]


def bisection_runs(dirs: list[str | os.PathLike[str]]) -> list[tuple[str, Any]]:
    """(run file, RunKey) of every run in the bisection directories, checked to be
    complete (a directory without its summary is an error)."""
    from jamshear.pipeline.sweep import RunKey

    out: list[tuple[str, Any]] = []
    for d in dirs:
        d = Path(d)
        try:
            summary = json.loads((d / SUMMARY).read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise JamshearError(f"{d}: not a finished phi_c bisection ({SUMMARY}: {exc})") from exc
        for r in summary["runs"]:
            p = d / run_name(r["phi"], summary["gamma0"], summary["omega"])
            key = RunKey(
                int(summary["seed"]),
                canon_float(summary["mu"]),
                canon_float(r["phi"]),
                canon_float(summary["gamma0"]),
                canon_float(summary["omega"]),
            )
            out.append((str(p), key))
    return out
