"""What the figures and the report read: dataset, loops, phi_c.csv, exponents.json, config.

* :func:`open_xr` -- a netCDF file as a loaded :class:`xarray.Dataset` (MultiIndex reset);
* :func:`load_analysis` -- phi_c.csv (:func:`jamshear.analysis.read_phi_c_csv`) and
  exponents.json as an :class:`AnalysisData`;
* :func:`figure_config` -- a figure's block of the config, flattened;
* :func:`settings` -- the analysis settings (:func:`jamshear.analysis.analysis_settings`).
"""

from __future__ import annotations

import json
import logging
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

# analysis_settings(config): config['analysis'] over ANALYSIS_DEFAULTS, the public name the
# analysis split (issue 8) provides
from jamshear.analysis import analysis_settings, read_phi_c_csv
from jamshear.analysis.phi_c_search import SEARCH_COLUMNS
from jamshear.naming import close
from jamshear.paper import G_TH

from .select import as_list, union

log = logging.getLogger("jamshear.figures")


@dataclass
class AnalysisData:
    """What figures and the report read from the analysis directory."""

    dir: Path | None = None
    #: per-seed rows: list of (mu, seed, phi_c)
    phi_c_rows: list[tuple[float, int, float]] = field(default_factory=list)
    #: mean rows: mu -> (phi_c, phi_c_err)
    phi_c_mean: dict[float, tuple[float, float]] = field(default_factory=dict)
    #: the phi_c.csv table as read by ``analysis.read_phi_c_csv`` (None if absent)
    phi_c_df: Any = None
    exponents: dict[str, Any] = field(default_factory=dict)
    #: G_lin tables already computed (see :func:`jamshear.figures.derived.glin_lookup`)
    glin_cache: dict = field(default_factory=dict, repr=False)

    def phi_c(self, mu: float, seed: int | None = None) -> float:
        """phi_c for (mu, seed) if that row exists, else the mean over seeds, else NaN."""
        if seed is not None:
            for m, s, p in self.phi_c_rows:
                if close(m, mu) and s == seed:
                    return p
        for m, (p, _e) in self.phi_c_mean.items():
            if close(m, mu):
                return p
        return math.nan


def load_analysis(analysis_dir: str | Path | None) -> AnalysisData:
    """Read phi_c.csv and exponents.json (each optional) from ``analysis_dir``.

    A missing or malformed file is logged and leaves its part empty: one bad file must
    not stop every figure (each figure then says what it lacks).
    """
    out = AnalysisData(dir=Path(analysis_dir) if analysis_dir else None)
    if out.dir is None:
        return out
    csv = out.dir / "phi_c.csv"
    if csv.exists():
        try:
            df = read_phi_c_csv(csv, extra=SEARCH_COLUMNS)  # with phi_c.refine
            out.phi_c_df = df
            for _, r in df.iterrows():
                seed = str(r["seed"]).strip()
                if seed == "mean":
                    err = float(r["phi_c_err"]) if "phi_c_err" in df.columns else math.nan
                    out.phi_c_mean[float(r["mu"])] = (float(r["phi_c"]), err)
                else:
                    try:
                        out.phi_c_rows.append((float(r["mu"]), int(float(seed)), float(r["phi_c"])))
                    except ValueError:
                        log.warning("phi_c.csv: unreadable seed %r skipped", seed)
        except Exception as exc:  # a malformed file must not kill every figure
            log.warning("cannot read %s: %s", csv, exc)
    else:
        log.warning("no phi_c.csv in %s", out.dir)
    ej = out.dir / "exponents.json"
    if ej.exists():
        try:
            out.exponents = json.loads(ej.read_text())
        except Exception as exc:
            log.warning("cannot read %s: %s", ej, exc)
    else:
        log.warning("no exponents.json in %s", out.dir)
    return out


def open_xr(path: str | Path | None, what: str) -> Any:
    """The netCDF file ``path`` loaded into memory with flat row coordinates (None if absent)."""
    if path is None or not Path(path).exists():
        if path is not None:
            log.warning("%s %s does not exist", what, path)
        return None
    import xarray as xr

    with xr.open_dataset(path, engine="h5netcdf") as ds:
        ds = ds.load()
    for dim in ("run", "loop"):
        if dim in ds.indexes and hasattr(ds.indexes[dim], "levels"):
            ds = ds.reset_index(dim)
    return ds


_RUN_KEYS = ("mu", "phi", "gamma0", "phi_offset", "omega", "seeds")

#: figures beyond the paper's 17 without a parameter set of their own draw another
#: figure's runs: Fig. 18 (App. A's open question, |G*| against omega) those of Fig. 10
RUN_SET_FALLBACK: dict[int, int] = {18: 10}


def _names_runs(raw: Any) -> bool:
    """Whether a raw figure block names runs of its own (a non-empty ``runs`` list or a
    flat run key); a loaded config gives every figure an empty ``runs`` list."""
    if not isinstance(raw, dict):
        return False
    return bool(raw.get("runs")) or any(raw.get(k) is not None for k in (*_RUN_KEYS, "phi_c_mu"))


def figure_config(config: dict | None, fig: int) -> dict:
    """The figure's parameter block, normalised to flat keys.

    ``config['figures']['figNN']`` (also ``fig1`` / ``1``) in the layout of
    ``workflow/schemas/config.schema.yaml``: ``runs`` (a list of run blocks with
    ``mu, phi | phi_offset, gamma0, omega, seeds`` lists), ``phi_c_mu``, ``seeds``.
    The run blocks are merged into the union of each key (explicit top-level keys
    win), ``phi_c_mu`` supplies ``mu`` where no run block does. Global defaults go
    into ``_omega_default`` (``shear.omega``), ``_seeds_default``
    (``figure_seeds``), ``_phi_c_gamma0`` / ``_phi_c_omega`` (``phi_c`` block);
    ``_global`` holds the whole config. A figure of :data:`RUN_SET_FALLBACK` whose block
    names no runs (:func:`_names_runs`) gets the block of the figure it falls back on;
    ``_run_set`` says whose runs the block selects.
    """
    config = config or {}
    sect = config.get("figures", config) or {}
    raw = None
    for key in (f"fig{fig:02d}", f"fig{fig}", fig, str(fig)):
        if isinstance(sect, dict) and key in sect:
            raw = sect[key]
            break
    if fig in RUN_SET_FALLBACK and not _names_runs(raw):
        return figure_config(config, RUN_SET_FALLBACK[fig])
    block = dict(raw or {})
    block["_run_set"] = fig
    runs = block.get("runs")
    if isinstance(runs, list) and runs:
        for key in _RUN_KEYS:
            if key in block:
                continue
            vals = union(
                v for r in runs if isinstance(r, dict) for v in (as_list(r.get(key)) or [])
            )
            if vals:
                block[key] = [int(v) for v in vals] if key == "seeds" else vals
    if block.get("mu") is None and block.get("phi_c_mu") is not None:
        block["mu"] = union(as_list(block["phi_c_mu"]))
    shear = config.get("shear") if isinstance(config.get("shear"), dict) else {}
    pc = config.get("phi_c") if isinstance(config.get("phi_c"), dict) else {}
    block["_omega_default"] = shear.get("omega")
    fs = config.get("figure_seeds")
    block["_seeds_default"] = [int(x) for x in as_list(fs)] if fs else None
    block["_phi_c_gamma0"] = pc.get("gamma0")
    block["_phi_c_omega"] = pc.get("omega") if pc.get("omega") is not None else shear.get("omega")
    block["_global"] = config
    return block


def cfg_omega(cfg: dict) -> Any:
    """The figure's omega: its own, else the config's ``shear.omega``."""
    return cfg.get("omega") if cfg.get("omega") is not None else cfg.get("_omega_default")


def cfg_seeds(cfg: dict) -> Any:
    """The figure's seeds: its own, else the config's ``figure_seeds``."""
    return cfg.get("seeds") if cfg.get("seeds") is not None else cfg.get("_seeds_default")


def settings(cfg: dict) -> dict[str, Any]:
    """The analysis settings of the whole config behind a figure block (``cfg['_global']``)."""
    glob = cfg.get("_global") or {}
    return analysis_settings(glob if isinstance(glob, dict) else {})


def g_th(cfg: dict) -> float:
    """G_th: the figure's, else ``analysis.G_th`` / ``phi_c.G_th``, else the paper's."""
    g = cfg.get("G_th")
    if g is None:
        glob = cfg.get("_global", {}) or {}
        for sect in ("analysis", "phi_c"):
            if isinstance(glob.get(sect), dict) and glob[sect].get("G_th") is not None:
                g = glob[sect]["G_th"]
                break
    return float(g) if g is not None else G_TH
