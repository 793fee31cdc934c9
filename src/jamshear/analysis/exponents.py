"""The whole analysis of a dataset: phi_c.csv and exponents.json (schema.md section 6).

* :func:`run_analysis` -- every estimator of the package on one dataset, in order:
  phi_c (:mod:`~jamshear.analysis.phi_c`), G_lin (:mod:`~jamshear.analysis.g_lin`),
  the scaling fits (:mod:`~jamshear.analysis.scaling`, :mod:`~jamshear.analysis.scaling_free`),
  G0, Z0 and a
  (:mod:`~jamshear.analysis.g0`), Q_peak and crossing_mu (:mod:`~jamshear.analysis.q`);
* :func:`analysis_runs` -- the runs frame those estimators share (one row per point,
  with dphi); :func:`analysis_frames` -- it with its G_lin table and phi_c errors;
* :func:`phi_c_block`, :func:`g_lin_block` -- the ``phi_c`` and ``G_lin`` blocks (the
  seed means with their intervals);
* :func:`write_exponents_json` -- the one writer of ``exponents.json`` (strict JSON,
  NaN as null, atomic).

Each estimator module builds its own block of ``exponents.json``; this module only
assembles them, so a new estimator adds a block here and nothing else changes.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from jamshear.analysis.common import jsonable
from jamshear.analysis.frame import attach_dphi, attach_phi_c_err, reduce_runs, runs_frame
from jamshear.analysis.g0 import g0_vs_z0_block, glin_law_blocks
from jamshear.analysis.g_lin import g_lin_table_from_settings
from jamshear.analysis.phi_c import (
    phi_c_errors,
    phi_c_table_from_settings,
    read_phi_c_csv,
    write_phi_c_csv,
)
from jamshear.analysis.q import q_blocks
from jamshear.analysis.scaling import scaling_block
from jamshear.analysis.scaling_free import model_free_block
from jamshear.analysis.settings import analysis_settings
from jamshear.analysis.uncertainty import interval_block, samples_interval, widen
from jamshear.naming import canon, close
from jamshear.paper import RESULTS
from jamshear.provenance import atomic_path, provenance

__all__ = [
    "EXPONENTS_SCHEMA",
    "analysis_frames",
    "analysis_runs",
    "g_lin_block",
    "phi_c_block",
    "run_analysis",
    "write_exponents_json",
]

#: the ``schema`` and ``schema_version`` fields of exponents.json
EXPONENTS_SCHEMA = ("jamshear.exponents", 1)


def analysis_runs(ds: Any, phi_c: pd.DataFrame | None) -> pd.DataFrame:
    """The runs of ``ds`` as the estimators use them: one row per (mu, phi, seed, gamma0).

    Runs without a finite mu, phi or gamma0 are dropped, several omegas of one point
    reduced to the smallest (:func:`~jamshear.analysis.frame.reduce_runs`), and
    ``dphi`` attached from the run's phi_offset or the phi_c table.
    """
    runs = runs_frame(ds)
    runs = runs[np.isfinite(runs["mu"]) & np.isfinite(runs["phi"]) & np.isfinite(runs["gamma0"])]
    if len(runs):
        runs = reduce_runs(runs, ["mu", "phi", "seed", "gamma0"])
    return attach_dphi(runs, phi_c)


def analysis_frames(
    ds: Any,
    pc: pd.DataFrame,
    st: Mapping[str, Any],
    config: Mapping[str, Any] | None,
    computed: bool = False,
) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """(runs, G_lin table, phi_c errors): the frames every estimator of the analysis
    starts from, with each row's phi_c error attached (issue 10).

    ``computed``: phi_c was computed from ``ds`` itself, whose scan then gives its
    resolution; a given phi_c.csv comes from a separate scan dataset, and the config's
    scan step is used (:func:`~jamshear.analysis.phi_c.phi_c_errors`). The systematics
    study (:mod:`jamshear.analysis.systematics`) builds its frames here too.
    """
    runs = analysis_runs(ds, pc)
    scan = None
    if computed and len(runs):
        scan = runs[
            close(runs["gamma0"].to_numpy(dtype=float), float(st["gamma0_phi_c"]))
            & ~np.isfinite(runs["phi_offset"].to_numpy(dtype=float))
        ]
    errors = phi_c_errors(pc, scan, config)
    runs = attach_phi_c_err(runs, errors)
    glin = attach_phi_c_err(g_lin_table_from_settings(runs, pc, dict(st)), errors)
    return runs, glin, errors


def phi_c_block(pc: pd.DataFrame, errors: pd.DataFrame) -> dict[str, Any]:
    """exponents.json["phi_c"]: per mu the seed mean with its interval over the seeds.

    value and stderr: the ``mean`` row of the table; interval: over the per-seed phi_c
    (:func:`~jamshear.analysis.uncertainty.samples_interval`), widened by the mean
    resolution of the per-seed values (``phi_c_shift`` = mean -+ that error,
    :func:`~jamshear.analysis.phi_c.phi_c_errors`), so a scan step larger than the seed
    spread shows.
    """
    out: dict[str, Any] = {}
    if pc is None or pc.empty:
        return out
    for mu, d in pc.groupby("mu", sort=True):
        seeds = d[d["seed"].astype(str) != "mean"]
        vals = seeds["phi_c"].to_numpy(dtype=float)
        vals = vals[np.isfinite(vals)]
        mean = d[d["seed"].astype(str) == "mean"]
        v = (
            float(mean["phi_c"].iloc[0])
            if len(mean)
            else (float(vals.mean()) if vals.size else np.nan)
        )
        e = float(mean["phi_c_err"].iloc[0]) if len(mean) else np.nan
        er = errors[close(errors["mu"].to_numpy(dtype=float), float(mu))]["err"].to_numpy(
            dtype=float
        )
        res = float(np.nanmean(er)) if np.isfinite(er).any() else np.nan
        iv = samples_interval(v, vals)
        iv = widen(iv, v - res, v + res) if np.isfinite(res) else iv
        out[canon(mu)] = {**interval_block(v, e, iv, n_points=int(vals.size)), "resolution": res}
    return out


def g_lin_block(glin: pd.DataFrame, runs: pd.DataFrame) -> dict[str, Any]:
    """exponents.json["G_lin"]: {mu: {phi: block}} at the fixed-phi points.

    value: the mean over seeds of the per-seed G_lin (:mod:`~jamshear.analysis.g_lin`);
    stderr: the per-seed errors combined (sqrt(sum e^2) / k); interval: over the seeds.
    Points defined relative to phi_c (phi_offset runs) have one seed per phi and are
    left out (their G_lin enters G0 and a). G_lin does not depend on phi_c: no shift.
    """
    out: dict[str, Any] = {}
    if glin.empty:
        return out
    offset = runs.groupby(["mu", "phi", "seed"])["phi_offset"].first().reset_index()
    g = glin.merge(offset, on=["mu", "phi", "seed"], how="left")
    g = g[~np.isfinite(g["phi_offset"].to_numpy(dtype=float)) & np.isfinite(g["G_lin"])]
    for (mu, phi), d in g.groupby(["mu", "phi"], sort=True):
        vals = d["G_lin"].to_numpy(dtype=float)
        errs = d["G_lin_err"].to_numpy(dtype=float)
        v = float(vals.mean())
        e = float(np.sqrt(np.sum(errs**2)) / errs.size) if np.isfinite(errs).all() else None
        out.setdefault(canon(mu), {})[canon(phi)] = interval_block(
            v, e, samples_interval(v, vals), n_points=int(vals.size)
        )
    return out


def write_exponents_json(exponents: Mapping[str, Any], path: str | Path) -> Path:
    """Write ``exponents`` to ``path`` atomically as strict JSON (NaN/inf -> null).

    Returns the path; the file ends with a newline and is indented by 2.
    """
    path = Path(path)
    text = json.dumps(jsonable(exponents), indent=2, allow_nan=False)
    with atomic_path(path) as tmp:
        tmp.write_text(text + "\n", encoding="utf-8")
    return path


def run_analysis(
    ds: Any,
    config: Mapping[str, Any] | None,
    out_dir: str | Path,
    phi_c: pd.DataFrame | str | Path | None = None,
) -> dict[str, Any]:
    """Run the whole analysis on a section-5 dataset; write phi_c.csv and exponents.json.

    ``phi_c``: a phi_c table (DataFrame or path to a phi_c.csv) computed elsewhere,
    e.g. from the phi scan that defined the phi_offset runs; when given it is used as
    is and phi_c.csv is NOT written. Otherwise phi_c is computed from ``ds``
    (:func:`~jamshear.analysis.phi_c.phi_c_table`) and written to ``out_dir/phi_c.csv``.

    Config keys read from ``config["analysis"]`` by :func:`analysis_settings` (defaults
    of :data:`ANALYSIS_DEFAULTS` in brackets; other keys are ignored and listed in
    ``settings.ignored_keys``):

    * ``G_th`` [1e-3], ``noise_factor`` [3.0], ``persist`` [1], ``gamma0_phi_c``
      [1e-7] -- phi_c criterion (:func:`~jamshear.analysis.phi_c.find_phi_c`) and the
      amplitude of its scan;
      ``noise_factor`` also marks reliable points everywhere (G > factor x noise);
    * ``glin_max_gamma0`` [1e-6], ``glin_rtol`` [0.05], ``glin_method`` ["mean"] --
      G_lin plateau and estimator (:func:`~jamshear.analysis.g_lin.g_lin`; "linear"
      extrapolates to 0);
    * ``Q_phis`` [[0.845, 0.87]], ``Q_gamma0_min`` [1e-4], ``Q_window`` [100],
      ``Q_smooth`` [0] -- Q_peak per phi: searched in [gamma_c / Q_window, gamma_c
      Q_window] around the curve's own crossover gamma_c (G/G_lin = 1/2), or above
      Q_gamma0_min where there is none (Fig. 13); crossing_mu per phi;
    * ``scaling_mu`` [None = all mu > 0], ``scaling_dphi_max`` [None],
      ``scaling_p0`` [[1.0, 0.9, -1.0, 1.1]], ``scaling_gamma0_max`` [1e-2] -- data and
      start of the Eq. 17 fits (no yielding: gamma0 < scaling_gamma0_max; no mu = 0; the
      E1 fit also leaves out the gamma0 <= glin_max_gamma0 that define G_lin);
      ``scaling_tail_dphi_max`` [3e-3], ``scaling_tail_x_min`` [10] -- the tail that
      gives the model-free c;
    * ``glin_law_min_points`` [4] -- points above phi_c needed to fit Eq. 24 per mu.

    Uncertainties (docs/verdicts.md): every compared number is a block
    ``{"value", "stderr", "interval", "n_points", "reason"}`` where ``interval`` =
    ``{"low", "high", "level": 0.68, "method", "n_samples", "phi_c_shift": {"minus",
    "plus"} | null}`` is the spread over seeds (:mod:`~jamshear.analysis.uncertainty`:
    jackknife-t below 8 seeds, expanded bootstrap from 8), widened to include the
    estimates at phi_c -+ its error (:func:`~jamshear.analysis.phi_c.phi_c_errors`);
    null with a reason for fewer than 2 seeds.

    exponents.json (section 6 layout plus documentation fields)::

        {"schema": "jamshear.exponents", "schema_version": 1, <provenance>,
         "settings": {...}, "phi_c_source": "computed" | "given",
         "phi_c": {mu: block + "resolution"},
         "phi_c_errors": [{"mu", "seed", "phi_c", "err", "source"}],
         "G_lin": {mu: {phi: block}} (fixed-phi points, mean over seeds),
         "scaling": {b1, b2, c, A0, A1: block | null, "n_points", "n_seeds",
                     "chi2_red", "phi_c_shift": {name: {"minus", "plus"}}, "selection",
                     "paper": {...}, "reason": null | str},
         "scaling_model_free": {b1, b2, c: block, "gamma_c_const", "n_curves",
                     "n_tail_points", "n_seeds", "phi_c_shift", "method", "paper", "reason"},
         "a": {"per_mu": {mu: block + "A", "G0", "chi2_red" | {"value": null, "reason"}},
               "overall": block + "spread", "n_mu" | null, "paper", "reason"},
         "G0": {mu: block + "method", "n_seeds", "dphi_min"},
         "Z0": {mu: block + "method", "n_seeds", "dphi"},
         "G0_vs_Z0": {"slope": {"value","stderr"} | null, "Z_iso": 3, "n_mu", "reason"},
         "Q_peak": {phi: {mu: block + "gamma0", "gamma_c", "window", "n_seeds"} | null},
         "crossing_mu": {phi: block + "paper"},
         "paper": {...the paper's values...}, "reasons": {section: why empty}}

    NaN is written as null; every value that could not be computed is null with a
    ``reason``. Empty or partial datasets never raise. Returns ``{"phi_c_csv": path or
    None, "exponents_json": path, "exponents": the dict}``.
    """
    st = analysis_settings(config)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    result: dict[str, Any] = {"phi_c_csv": None}
    if phi_c is None:
        pc = phi_c_table_from_settings(ds, st)
        result["phi_c_csv"] = write_phi_c_csv(pc, out_dir / "phi_c.csv")
        source = "computed"
    else:
        pc = phi_c.copy() if isinstance(phi_c, pd.DataFrame) else read_phi_c_csv(phi_c)
        source = "given"

    runs, glin, errors = analysis_frames(ds, pc, st, config, computed=source == "computed")
    reasons: dict[str, str] = {}
    if len(runs) == 0:
        reasons["dataset"] = "the dataset has no runs"
    if pc.empty or not np.isfinite(pc["phi_c"].to_numpy(dtype=float)).any():
        reasons["phi_c"] = (
            f"no (mu, seed) scan at gamma0={canon(st['gamma0_phi_c'])} crossed G_th={st['G_th']}"
        )

    scaling = scaling_block(glin, runs, st)
    if scaling["reason"]:
        reasons["scaling"] = scaling["reason"]
    model_free = model_free_block(glin, runs, st)
    if model_free["reason"]:
        reasons["scaling_model_free"] = model_free["reason"]
    a_block, g0_block, z0_block = glin_law_blocks(glin, st)
    if a_block["reason"]:
        reasons["a"] = a_block["reason"]
    if not g0_block:
        reasons["G0"] = "no G_lin above phi_c for mu > 0"
    if not z0_block:
        reasons["Z0"] = "no G_lin above phi_c for mu > 0"
    qp, cross, notes = q_blocks(runs, st)
    if notes:
        reasons["Q_peak"] = "; ".join(notes)
    g0z0 = g0_vs_z0_block(g0_block, z0_block)

    exps: dict[str, Any] = {
        "schema": EXPONENTS_SCHEMA[0],
        "schema_version": EXPONENTS_SCHEMA[1],
        **provenance(),
        "settings": st,
        "phi_c_source": source,
        "phi_c": phi_c_block(pc, errors) or None,
        "phi_c_errors": errors.to_dict(orient="records"),
        "G_lin": g_lin_block(glin, runs) or None,
        "scaling": scaling,
        "scaling_model_free": model_free,
        "a": a_block,
        "G0": g0_block or None,  # per mu: interval block + method, n_seeds, dphi_min
        "Z0": z0_block or None,
        "G0_vs_Z0": g0z0,
        "Q_peak": qp,
        "crossing_mu": cross,
        "paper": RESULTS,
        "reasons": reasons,
    }
    exps = jsonable(exps)
    path = write_exponents_json(exps, out_dir / "exponents.json")
    result.update(exponents_json=path, exponents=exps)
    return result
