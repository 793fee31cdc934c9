"""Aggregation of shear-run files into the xarray dataset of docs/schema.md section 5.

* :func:`aggregate` -- run files -> ``results/dataset.nc`` (one ``run`` dimension plus
  ``period``) and optionally the stress-strain loops -> ``results/loops.nc``
  (dims ``loop``, ``sample``); both written atomically with the h5netcdf engine.
* :func:`open_dataset` / :func:`open_loops` -- open them with a ``pandas.MultiIndex``
  on ``run`` (``loop``) over (mu, phi, gamma0, omega, seed), so that
  ``ds.sel(mu=0.01, phi=0.87)`` works.

Select runs by coordinate values with float tolerance with :func:`jamshear.naming.select`.

Runs are ordered by (mu, phi, gamma0, omega, seed), so the same set of run files
always gives the same dataset whatever order they are passed in. Every variable and
coordinate carries ``units`` and ``long_name`` attributes (units: d0 = m0 = k_n = tau
= 1; 2D stresses and moduli in units of k_n).
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from jamshear.errors import JamshearError
from jamshear.naming import canon_float
from jamshear.pipeline.sweep import phi_c_table
from jamshear.provenance import atomic_path, provenance

__all__ = [
    "INDEX",
    "LOOP_VARIABLES",
    "VARIABLES",
    "aggregate",
    "open_dataset",
    "open_loops",
    "read_loop_keys",
]

#: the MultiIndex levels of ``run`` (and of ``loop`` in loops.nc)
INDEX: tuple[str, ...] = ("mu", "phi", "gamma0", "omega", "seed")

#: coordinate name -> (units, long_name)
COORDS: dict[str, tuple[str, str]] = {
    "mu": ("1", "friction coefficient mu"),
    "phi": ("1", "packing fraction phi"),
    "gamma0": ("1", "strain amplitude gamma0"),
    "omega": ("1/tau", "angular frequency omega"),
    "seed": ("1", "seed of the initial configuration (sample)"),
    "phi_offset": ("1", "phi - phi_c(mu, seed) (NaN where phi_c is unknown)"),
    "N": ("1", "number of particles"),
    "period": ("1", "period of the oscillation (1-based)"),
}

#: data variable name -> (dims, units, long_name)
VARIABLES: dict[str, tuple[tuple[str, ...], str, str]] = {
    "G_storage": (("run",), "k_n", "storage modulus G (Eq. 14), mean of the measured periods"),
    "G_loss": (("run",), "k_n", "loss modulus G'' (Eq. A1), mean of the measured periods"),
    "G_storage_noise": (
        ("run",),
        "k_n",
        "standard error of G: the larger of the block and period-to-period estimates",
    ),
    "G_loss_noise": (("run",), "k_n", "standard error of G'' (as G_storage_noise)"),
    "G_storage_spread": (
        ("run",),
        "k_n",
        "period-to-period standard error of G (NaN with one measured period)",
    ),
    "G_loss_spread": (("run",), "k_n", "period-to-period standard error of G''"),
    "G_storage_period": (("run", "period"), "k_n", "storage modulus G per period"),
    "G_loss_period": (("run", "period"), "k_n", "loss modulus G'' per period"),
    "pressure": (("run",), "k_n / d0", "mean pressure over the measured period"),
    "Z": (("run",), "1", "mean coordination number (rattlers removed)"),
    "n_slide_gain": (("run",), "1", "count of positive-work sliding events"),
    "periods": (("run",), "1", "number of periods of the run"),
    "measure_period": (
        ("run",),
        "1",
        "the first measured period (1-based; the mean runs to the last)",
    ),
    "T_start": (
        ("run",),
        "m0 d0^2 / tau^2",
        "the state was relaxed to T < T_start before the shear (NaN: started as saved, T < T_th)",
    ),
    "T_at_start": (
        ("run",),
        "m0 d0^2 / tau^2",
        "temperature the shear started at after that relaxation (above T_start where "
        "phi_c.T_start_max_steps ended it; NaN: no relaxation)",
    ),
    "run_file": (("run",), "1", "run file the entry was read from"),
}

#: loops.nc variables: name -> (units, long_name)
LOOP_VARIABLES: dict[str, tuple[str, str]] = {
    "gamma": ("1", "shear strain gamma(t) = gamma0 (1 - cos wt), last period"),
    "sigma": ("k_n / d0", "shear stress sigma(t) (Eq. 15), last period"),
    "time": ("tau", "time since the start of the last period"),
    "n_samples": ("1", "number of valid samples of the loop"),
}

# ----------------------------------------------------------------------------- helpers


def _fnan(v: Any) -> float:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return math.nan
    return f


def read_loop_keys(source: Any) -> list[dict[str, float]]:
    """Loop keys from a path (CSV with a header naming mu, phi, gamma0, omega, seed) or
    an iterable of mappings / (seed, mu, phi, gamma0, omega) tuples (e.g. RunKey)."""
    if source is None:
        return []
    if isinstance(source, (str, os.PathLike)):
        import pandas as pd

        p = Path(source)
        if not p.is_file():
            raise JamshearError(f"{p}: loop-keys file not found")
        df = pd.read_csv(p)
        missing = [c for c in INDEX if c not in df.columns]
        if missing:
            raise JamshearError(f"{p}: loop-keys file lacks columns {missing}")
        return [
            {c: (int(r[c]) if c == "seed" else canon_float(r[c])) for c in INDEX}
            for _, r in df.iterrows()
        ]
    out = []
    for item in source:
        if isinstance(item, Mapping):
            d = dict(item)
        elif hasattr(item, "_asdict"):
            d = item._asdict()
        else:
            seed, mu, phi, gamma0, omega = item
            d = {"seed": seed, "mu": mu, "phi": phi, "gamma0": gamma0, "omega": omega}
        try:
            out.append({c: (int(d[c]) if c == "seed" else canon_float(d[c])) for c in INDEX})
        except KeyError as exc:
            raise JamshearError(f"loop key {item!r} lacks {exc.args[0]!r}") from exc
    return out


def _key_of(a: Mapping[str, Any]) -> tuple[float, float, float, float, int]:
    return (
        canon_float(a["mu"]),
        canon_float(a["phi"]),
        canon_float(a["gamma0"]),
        canon_float(a["omega"]),
        int(a["seed"]),
    )


def _key_str(k: Sequence[Any]) -> str:
    return ", ".join(
        f"{n}={v:g}" if n != "seed" else f"seed={v}" for n, v in zip(INDEX, k, strict=True)
    )


def _measured_slice(run: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(time since period start, gamma, sigma) of the last period of one run (the loop:
    the steady one, of the measured periods the latest)."""
    a = run["attrs"]
    ts = run["timeseries"]
    t = np.asarray(ts["time"], dtype=float)
    period = 2.0 * math.pi / float(a["omega"])
    m = int(a["periods"])
    t0, t1 = (m - 1) * period, m * period
    eps = 1e-6 * period
    sel = (t >= t0 - eps) & (t < t1 - eps)
    return (
        t[sel] - t0,
        np.asarray(ts["gamma"], dtype=float)[sel],
        np.asarray(ts["sigma"], dtype=float)[sel],
    )


def _attach(var: Any, units: str, long_name: str) -> Any:
    var.attrs["units"] = units
    var.attrs["long_name"] = long_name
    return var


def _write(ds: Any, out: str | os.PathLike[str]) -> Path:
    out = Path(out)
    with atomic_path(out) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")
    return out


# ----------------------------------------------------------------------------- aggregate


def aggregate(
    run_paths: Iterable[str | os.PathLike[str]],
    out: str | os.PathLike[str],
    loops_out: str | os.PathLike[str] | None = None,
    loop_keys: Any = None,
    config_text: str | None = None,
    phi_c_csv: str | os.PathLike[str] | None = None,
) -> Path:
    """Build the section-5 dataset from run files and write it atomically to ``out``.

    ``run_paths``: run files (``jamshear.engine.io.read_run`` validates each); their order
    does not matter (runs are sorted by mu, phi, gamma0, omega, seed); two files with
    the same key are an error. ``loops_out``: also write the stress-strain loops of
    the measured period (``/timeseries/gamma``, ``/timeseries/sigma``) of the runs in
    ``loop_keys`` (see :func:`read_loop_keys`; None = every run) to that file.
    ``config_text``: the pipeline config (YAML) stored as the ``config`` attribute.
    ``phi_c_csv``: phi_c.csv; ``phi_offset = phi - phi_c(mu, seed)`` wherever the table
    has that (mu, seed) with a finite phi_c, NaN elsewhere (and everywhere without a
    table). Returns the path of the dataset.
    """
    import xarray as xr

    from jamshear.engine import io

    paths = [str(p) for p in run_paths]
    recs = []
    for p in paths:
        run = io.read_run(p)
        recs.append((_key_of(run["attrs"]), p, run))
    recs.sort(key=lambda r: (r[0], r[1]))
    for (k1, p1, _), (k2, p2, _) in zip(recs, recs[1:], strict=False):
        if k1 == k2:
            raise JamshearError(f"two run files for the same run ({_key_str(k1)}): {p1} and {p2}")
    phi_c = phi_c_table(phi_c_csv) if phi_c_csv is not None else {}
    law = _contact_law(recs)

    n = len(recs)
    n_period = max([int(r[2]["attrs"]["periods"]) for r in recs], default=0)
    keys = np.array([r[0][:4] for r in recs], dtype=float).reshape(n, 4)
    seeds = np.array([r[0][4] for r in recs], dtype=np.int64)
    offset = np.full(n, np.nan)
    for i, (k, _, _) in enumerate(recs):
        pc = phi_c.get((k[0], k[4]), math.nan)
        if math.isfinite(pc):
            offset[i] = round(k[1] - pc, 12)

    def col(name: str, dtype: Any = float) -> np.ndarray:
        if dtype is float:
            return np.array([_fnan(r[2]["attrs"].get(name)) for r in recs], dtype=float)
        return np.array([int(r[2]["attrs"].get(name, -1)) for r in recs], dtype=dtype)

    per = {
        "G_storage_period": np.full((n, n_period), np.nan),
        "G_loss_period": np.full((n, n_period), np.nan),
    }
    for i, (_, _, run) in enumerate(recs):
        mod = run["moduli"]
        idx = np.asarray(mod["period"], dtype=np.int64) - 1
        per["G_storage_period"][i, idx] = np.asarray(mod["G_storage"], dtype=float)
        per["G_loss_period"][i, idx] = np.asarray(mod["G_loss"], dtype=float)

    data = {
        "G_storage": col("G_storage"),
        "G_loss": col("G_loss"),
        "G_storage_noise": col("G_storage_noise"),
        "G_loss_noise": col("G_loss_noise"),
        "G_storage_spread": col("G_storage_spread"),
        "G_loss_spread": col("G_loss_spread"),
        "G_storage_period": per["G_storage_period"],
        "G_loss_period": per["G_loss_period"],
        "pressure": col("pressure"),
        "Z": col("Z"),
        "n_slide_gain": col("n_slide_gain", np.int64),
        "periods": col("periods", np.int64),
        "measure_period": col("measure_period", np.int64),
        "T_start": col("T_start"),
        "T_at_start": col("T_at_start"),
        "run_file": np.array([r[1] for r in recs], dtype=object).astype(str)
        if n
        else np.array([], dtype=str),
    }
    coords = {
        "mu": ("run", keys[:, 0]),
        "phi": ("run", keys[:, 1]),
        "gamma0": ("run", keys[:, 2]),
        "omega": ("run", keys[:, 3]),
        "seed": ("run", seeds),
        "phi_offset": ("run", offset),
        "N": ("run", col("n", np.int64)),
        "period": ("period", np.arange(1, n_period + 1, dtype=np.int64)),
    }
    ds = xr.Dataset({name: (VARIABLES[name][0], arr) for name, arr in data.items()}, coords=coords)
    for name, (_, units, long_name) in VARIABLES.items():
        _attach(ds[name], units, long_name)
    for name, (units, long_name) in COORDS.items():
        _attach(ds[name], units, long_name)
    ds.attrs.update(_root_attrs(config_text, phi_c_csv, n))
    ds.attrs.update(law)
    _write(ds, out)

    if loops_out is not None:
        wanted = read_loop_keys(loop_keys) if loop_keys is not None else None
        _write_loops(recs, wanted, loops_out, config_text)
    return Path(out)


def _contact_law(recs: list[tuple[Any, str, Any]]) -> dict[str, str]:
    """The contact law of the runs, as root attributes: ``normal`` and ``tangential``
    for a law other than the paper's, nothing for the paper's (as the run files record
    it). Runs of different laws in one dataset are an error (one line)."""
    from jamshear.engine.params import LAW_FIELDS

    laws: dict[tuple[str, ...], str] = {}
    for _, path, run in recs:
        a = run["attrs"]
        laws.setdefault(tuple(str(a.get(k, d)) for k, (_, d) in LAW_FIELDS.items()), path)
    if len(laws) > 1:
        (la, pa), (lb, pb) = list(laws.items())[:2]
        raise JamshearError(
            f"run files of different contact laws in one dataset: {pa} ({'/'.join(la)}) "
            f"and {pb} ({'/'.join(lb)})"
        )
    if not laws:
        return {}
    values = dict(zip(LAW_FIELDS, next(iter(laws)), strict=True))
    defaults = {k: d for k, (_, d) in LAW_FIELDS.items()}
    return {} if values == defaults else values


def _root_attrs(config_text: str | None, phi_c_csv: Any, n: int) -> dict[str, Any]:
    attrs: dict[str, Any] = {
        "title": "jamshear: storage modulus of frictional jammed disks under oscillatory shear",
        "source_paper": "Otsuki & Hayakawa, Phys. Rev. E 95, 062902 (2017)",
        "schema": "jamshear.dataset",
        "schema_version": 1,
        "units": "d0 = m0 = k_n = tau = 1; stresses and moduli in units of k_n (2D)",
        "n_runs": n,
        "config": config_text or "",
    }
    if config_text:
        try:
            import yaml

            title = (yaml.safe_load(config_text) or {}).get("title")
            if title:
                attrs["title"] = str(title)
        except Exception:  # noqa: BLE001 - the title is cosmetic
            pass
    if phi_c_csv is not None:
        attrs["phi_c_table"] = Path(phi_c_csv).read_text(encoding="utf-8")
    attrs.update(provenance())
    return attrs


def _write_loops(
    recs: list[tuple[Any, str, Any]],
    wanted: list[dict[str, float]] | None,
    loops_out: str | os.PathLike[str],
    config_text: str | None,
) -> Path:
    import xarray as xr

    by_key = {r[0]: r for r in recs}
    if wanted is None:
        chosen = list(recs)
    else:
        chosen = []
        seen = set()
        for w in wanted:
            k = (w["mu"], w["phi"], w["gamma0"], w["omega"], w["seed"])
            if k in seen:
                continue
            seen.add(k)
            if k not in by_key:
                raise JamshearError(f"loop key ({_key_str(k)}) is not among the aggregated runs")
            chosen.append(by_key[k])
        chosen.sort(key=lambda r: r[0])
    slices = [_measured_slice(r[2]) for r in chosen]
    m = len(chosen)
    s = max([len(sl[0]) for sl in slices], default=0)
    arrs = {name: np.full((m, s), np.nan) for name in ("time", "gamma", "sigma")}
    n_samples = np.zeros(m, dtype=np.int64)
    for i, (t, g, sg) in enumerate(slices):
        arrs["time"][i, : len(t)] = t
        arrs["gamma"][i, : len(g)] = g
        arrs["sigma"][i, : len(sg)] = sg
        n_samples[i] = len(t)
    keys = np.array([r[0][:4] for r in chosen], dtype=float).reshape(m, 4)
    ds = xr.Dataset(
        {
            "gamma": (("loop", "sample"), arrs["gamma"]),
            "sigma": (("loop", "sample"), arrs["sigma"]),
            "time": (("loop", "sample"), arrs["time"]),
            "n_samples": ("loop", n_samples),
        },
        coords={
            "mu": ("loop", keys[:, 0]),
            "phi": ("loop", keys[:, 1]),
            "gamma0": ("loop", keys[:, 2]),
            "omega": ("loop", keys[:, 3]),
            "seed": ("loop", np.array([r[0][4] for r in chosen], dtype=np.int64)),
            "sample": ("sample", np.arange(s, dtype=np.int64)),
        },
    )
    for name, (units, long_name) in LOOP_VARIABLES.items():
        _attach(ds[name], units, long_name)
    for name in INDEX:
        _attach(ds[name], *COORDS[name])
    _attach(ds["sample"], "1", "sample index within the measured period")
    ds.attrs.update(
        {
            "title": "jamshear stress-strain loops (measured period)",
            "schema": "jamshear.loops",
            "schema_version": 1,
            "config": config_text or "",
            **provenance(),
        }
    )
    return _write(ds, loops_out)


# ----------------------------------------------------------------------------- reading


def _open(path: str | os.PathLike[str], dim: str) -> Any:
    import xarray as xr

    p = Path(path)
    if not p.is_file():
        raise JamshearError(f"{p}: dataset not found")
    try:
        with xr.open_dataset(p, engine="h5netcdf") as f:
            ds = f.load()
    except (OSError, ValueError) as exc:
        raise JamshearError(f"{p}: not a readable netCDF/HDF5 dataset ({exc})") from exc
    missing = [c for c in INDEX if c not in ds.coords]
    if missing:
        raise JamshearError(f"{p}: dataset lacks coordinates {missing} on {dim!r}")
    return ds.set_index({dim: list(INDEX)})


def open_dataset(path: str | os.PathLike[str]) -> Any:
    """Open results/dataset.nc (loaded into memory) with a MultiIndex on ``run`` over
    (mu, phi, gamma0, omega, seed): ``ds.sel(mu=0.01, phi=0.87)`` works."""
    return _open(path, "run")


def open_loops(path: str | os.PathLike[str]) -> Any:
    """Open results/loops.nc with a MultiIndex on ``loop`` over (mu, phi, gamma0, omega, seed)."""
    return _open(path, "loop")
