"""The jamming point phi_c(mu, seed) of App. D and the one reader/writer of phi_c.csv.

* :func:`find_phi_c` -- the criterion on one (mu, seed) scan G(phi), made noise-aware
  (docs/physics.md, "Practical notes");
* :func:`phi_c_table` -- phi_c per (mu, seed) and per mu (seed mean) from a dataset;
  :func:`phi_c_table_from_settings` -- the same with the criterion of the config's
  ``analysis`` block (as ``jamshear phi-c`` and ``jamshear analyze`` use it);
* :func:`write_phi_c_csv`, :func:`read_phi_c_csv` -- the file format of ``phi_c.csv``
  (columns :data:`PHI_C_COLUMNS`, ``docs/schema.md`` section 6); every other part of the
  package reads the file through :func:`read_phi_c_csv`;
* :func:`phi_c_lookup` -- one value of such a table;
* :func:`phi_c_errors` -- the error of each phi_c(mu, seed): the table's own, else the
  resolution of the scan that found it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from jamshear.analysis.frame import reduce_runs, runs_frame
from jamshear.errors import JamshearError
from jamshear.naming import canon, close, select
from jamshear.provenance import atomic_path

__all__ = [
    "PHI_C_COLUMNS",
    "find_phi_c",
    "phi_c_errors",
    "phi_c_lookup",
    "phi_c_table",
    "phi_c_table_from_settings",
    "read_phi_c_csv",
    "write_phi_c_csv",
]

#: columns of ``phi_c.csv`` (schema.md section 6)
PHI_C_COLUMNS = ("mu", "seed", "phi_c", "phi_c_err")


def find_phi_c(
    phi: Sequence[float] | np.ndarray,
    G: Sequence[float] | np.ndarray,
    G_noise: Sequence[float] | np.ndarray | None = None,
    G_th: float = 1e-3,
    noise_factor: float = 3.0,
    persist: int = 1,
) -> float:
    """Jamming point of one seed (App. D): the smallest phi where G exceeds G_th.

    A point *passes* if ``G > G_th`` and ``G > noise_factor * G_noise`` (the
    noise-aware criterion of docs/physics.md: at gamma0 = 1e-7 the unjammed branch can
    scatter by several 1e-3, above the paper's G_th = 1e-3, while its own noise
    estimate is of the same size). phi_c is the smallest phi whose point passes AND
    whose next ``persist`` points (in increasing phi) pass too: the jammed branch
    above the discontinuity is persistent (G ~ 0.2 for every larger phi), whereas
    noise spikes below the jump are isolated, so requiring the following point(s)
    rejects them at no cost for a genuine jump. Near the end of the scan fewer than
    ``persist`` points may follow; then all that exist must pass. ``persist = 0``
    is the literal App. D rule (with the noise test).

    Inputs need not be sorted. Points with non-finite phi or G fail; a NaN noise
    estimate is treated as unknown (0). ``G_noise=None`` disables the noise test.
    Returns NaN if no phi qualifies.
    """
    phi = np.asarray(phi, dtype=float).ravel()
    G = np.asarray(G, dtype=float).ravel()
    if phi.shape != G.shape:
        raise JamshearError(f"find_phi_c: phi has {phi.size} points but G has {G.size}")
    noise = None
    if G_noise is not None:
        noise = np.asarray(G_noise, dtype=float).ravel()
        if noise.shape != G.shape:
            raise JamshearError(f"find_phi_c: G_noise has {noise.size} points but G has {G.size}")
    if int(persist) < 0:
        raise JamshearError(f"find_phi_c: persist={persist} must be >= 0")
    good = np.isfinite(phi)
    phi, G = phi[good], G[good]
    noise = noise[good] if noise is not None else None
    order = np.argsort(phi, kind="stable")
    phi, G = phi[order], G[order]
    passes = np.isfinite(G) & (G > G_th)
    if noise is not None:
        passes &= G > noise_factor * np.nan_to_num(noise[order], nan=0.0)
    n = phi.size
    for i in range(n):
        if passes[i] and passes[i : min(n, i + 1 + int(persist))].all():
            return float(phi[i])
    return float("nan")


def empty_phi_c_frame(columns: Sequence[str]) -> pd.DataFrame:
    """A phi_c table without rows (``seed`` as strings, every other column float)."""
    return pd.DataFrame({c: pd.Series(dtype=object if c == "seed" else float) for c in columns})


def scan_frame(ds: Any, gamma0: float) -> pd.DataFrame:
    """The runs of a scan dataset at ``gamma0`` with finite mu and phi, one row each
    (:func:`jamshear.analysis.frame.runs_frame`); empty for None or a dataset without
    runs or without a gamma0 coordinate."""
    if ds is None or int(ds.sizes.get("run", 0)) == 0 or "gamma0" not in ds.coords:
        return pd.DataFrame(columns=["mu", "seed", "phi", "G_storage", "G_storage_noise"])
    df = runs_frame(select(ds, gamma0=gamma0))
    return df[np.isfinite(df["mu"]) & np.isfinite(df["phi"])]


def mean_row(mu: float, phi_cs: Sequence[float]) -> dict[str, Any]:
    """The ``seed = "mean"`` row of a phi_c table: the mean of the seeds' phi_c that were
    found and its standard error std/sqrt(n) (ddof = 1; NaN if n < 2)."""
    v = np.asarray(phi_cs, dtype=float)
    return {
        "mu": float(mu),
        "seed": "mean",
        "phi_c": float(v.mean()) if v.size else np.nan,
        "phi_c_err": float(v.std(ddof=1) / np.sqrt(v.size)) if v.size >= 2 else np.nan,
    }


def phi_c_table(
    ds: Any,
    gamma0: float = 1e-7,
    G_th: float = 1e-3,
    noise_factor: float = 3.0,
    persist: int = 1,
) -> pd.DataFrame:
    """phi_c per (mu, seed) and its mean over seeds per mu, from a section-5 dataset.

    Uses the runs with ``gamma0`` equal to the given value (rel. tol. 1e-9); where a
    (mu, seed, phi) point was run at several omegas the smallest omega is used.
    Each (mu, seed) scan goes through :func:`find_phi_c`. Returns a DataFrame with
    columns ``mu, seed, phi_c, phi_c_err``: one row per (mu, seed) with
    ``phi_c_err = NaN``, then per mu a row with ``seed = "mean"`` holding the mean
    over the seeds whose phi_c was found and its standard error std/sqrt(n)
    (ddof = 1; NaN if n < 2). ``seed`` is stored as a string.
    """
    df = scan_frame(ds, gamma0)
    if df.empty:
        return empty_phi_c_frame(PHI_C_COLUMNS)
    df = reduce_runs(df, ["mu", "seed", "phi"])
    rows: list[dict[str, Any]] = []
    means: list[dict[str, Any]] = []
    for mu, dmu in df.groupby("mu", sort=True):
        vals = []
        for seed, dd in dmu.groupby("seed", sort=True):
            pc = find_phi_c(
                dd["phi"].to_numpy(),
                dd["G_storage"].to_numpy(),
                dd["G_storage_noise"].to_numpy(),
                G_th=G_th,
                noise_factor=noise_factor,
                persist=persist,
            )
            rows.append({"mu": float(mu), "seed": str(int(seed)), "phi_c": pc, "phi_c_err": np.nan})
            if np.isfinite(pc):
                vals.append(pc)
        means.append(mean_row(mu, vals))
    out = pd.DataFrame(rows + means, columns=list(PHI_C_COLUMNS))
    out["seed"] = out["seed"].astype(str)
    return out


def phi_c_table_from_settings(ds: Any, settings: Mapping[str, Any]) -> pd.DataFrame:
    """:func:`phi_c_table` with the criterion of an ``analysis_settings`` dict.

    Reads ``gamma0_phi_c``, ``G_th``, ``noise_factor`` and ``persist``: the one place
    where the settings are mapped onto the criterion's arguments.
    """
    return phi_c_table(
        ds,
        gamma0=settings["gamma0_phi_c"],
        G_th=settings["G_th"],
        noise_factor=settings["noise_factor"],
        persist=int(settings["persist"]),
    )


def write_phi_c_csv(df: pd.DataFrame, path: str | Path) -> Path:
    """Write a :func:`phi_c_table` frame to ``path`` atomically (columns of section 6,
    then any further columns of the frame, e.g. those of the coarse-to-fine search).

    Floats are written with 12 significant digits (phi_c has a precision of 1e-4,
    App. D); NaN is written as an empty field.
    """
    missing = [c for c in PHI_C_COLUMNS if c not in df.columns]
    if missing:
        raise JamshearError(f"phi_c table lacks columns {missing}; expected {list(PHI_C_COLUMNS)}")
    extra = [c for c in df.columns if c not in PHI_C_COLUMNS]  # e.g. phi_c_search's columns
    out = df.loc[:, list(PHI_C_COLUMNS) + extra].copy()
    out["seed"] = out["seed"].astype(str)
    path = Path(path)
    with atomic_path(path) as tmp:
        out.to_csv(tmp, index=False, float_format="%.12g")
    return path


def read_phi_c_csv(path: str | Path, extra: Sequence[str] = ()) -> pd.DataFrame:
    """Read ``phi_c.csv``; raise :class:`JamshearError` if missing or malformed.

    Returns the columns ``mu, seed, phi_c, phi_c_err`` with ``seed`` as strings and
    the others as floats (empty fields -> NaN), then those of ``extra`` that the file
    has (e.g. the coarse-to-fine search's ``n_fine``, ``ambiguous``), as floats.
    """
    path = Path(path)
    if not path.is_file():
        raise JamshearError(f"{path}: phi_c table not found")
    try:
        df = pd.read_csv(path, dtype={"seed": str}, keep_default_na=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise JamshearError(f"{path}: not a readable phi_c CSV ({exc})") from exc
    missing = [c for c in PHI_C_COLUMNS if c not in df.columns]
    if missing:
        raise JamshearError(
            f"{path}: phi_c table lacks columns {missing}; expected {list(PHI_C_COLUMNS)}"
        )
    keep = [c for c in extra if c in df.columns and c not in PHI_C_COLUMNS]
    df = df.loc[:, list(PHI_C_COLUMNS) + keep].copy()
    for c in ("mu", "phi_c", "phi_c_err", *keep):
        try:
            df[c] = pd.to_numeric(df[c], errors="raise").astype(float)
        except (ValueError, TypeError) as exc:
            raise JamshearError(f"{path}: column {c!r} is not numeric ({exc})") from exc
    if df["mu"].isna().any():
        raise JamshearError(f"{path}: column 'mu' has empty entries")
    df["seed"] = df["seed"].fillna("").astype(str).str.strip()
    return df


def phi_c_lookup(df: pd.DataFrame, mu: float, seed: int | str | None = "mean") -> float:
    """phi_c for ``mu`` (rel. tol. 1e-9) and ``seed`` (an int, or "mean"/None).

    Returns the stored value (NaN if the scan never jammed); raises
    :class:`JamshearError` naming what is available if no such row exists.
    """
    s = "mean" if seed is None else str(seed).strip()
    if s != "mean":
        try:
            s = str(int(s))
        except ValueError as exc:
            raise JamshearError(f"seed {seed!r}: expected an integer or 'mean'") from exc
    m = close(df["mu"].to_numpy(dtype=float), float(mu)) & (df["seed"].astype(str) == s)
    if not m.any():
        avail = sorted({(canon(a), str(b)) for a, b in zip(df["mu"], df["seed"], strict=True)})
        raise JamshearError(f"no phi_c for mu={canon(mu)}, seed={s}; available (mu, seed): {avail}")
    return float(df.loc[m, "phi_c"].iloc[0])


def _config_step(config: Mapping[str, Any] | None, mu: float) -> float:
    """The phi step of the config's phi_c scan for ``mu`` (first matching window wins)."""
    block = (config or {}).get("phi_c") or {}
    for w in block.get("windows") or []:
        if any(close(float(m), mu) for m in np.atleast_1d(w.get("mu", []))):
            return float(w.get("step", np.nan))
    return float((block.get("scan") or {}).get("step", np.nan))


def phi_c_errors(
    pc: pd.DataFrame,
    scan: pd.DataFrame | None = None,
    config: Mapping[str, Any] | None = None,
) -> pd.DataFrame:
    """The error of every phi_c(mu, seed) of a :func:`phi_c_table` frame.

    phi_c is the first scan point that passes the criterion, so it is known to the
    resolution of the scan. Per (mu, seed) row, in order: its own ``phi_c_err`` when
    finite (a finer search may write one); else the scan step at phi_c in ``scan`` (a
    runs frame of the phi_c scan: the distance from phi_c to the scan point below it,
    or above it at the grid's lower end); else the step of the config's ``phi_c`` scan
    for that mu; else NaN (no shift). Returns columns ``mu, seed, phi_c, err, source``
    (source: "phi_c.csv", "scan", "config" or "none").
    """
    rows = []
    if pc is None or pc.empty:
        return pd.DataFrame(columns=["mu", "seed", "phi_c", "err", "source"])
    for mu, seed, p, e in zip(
        pc["mu"], pc["seed"].astype(str), pc["phi_c"], pc["phi_c_err"], strict=True
    ):
        if seed == "mean":
            continue
        err, src = float(e), "phi_c.csv"
        if not np.isfinite(err) and scan is not None and len(scan) and np.isfinite(p):
            m = close(scan["mu"].to_numpy(dtype=float), float(mu)) & (
                scan["seed"].astype(str).to_numpy() == seed
            )
            grid = np.unique(scan.loc[m, "phi"].to_numpy(dtype=float))
            other = grid[~close(grid, float(p))]
            below, above = other[other < p], other[other > p]
            if below.size:
                err, src = float(p - below.max()), "scan"
            elif above.size:
                err, src = float(above.min() - p), "scan"
        if not np.isfinite(err):
            err, src = _config_step(config, float(mu)), "config"
        if not np.isfinite(err):
            src = "none"
        rows.append({"mu": float(mu), "seed": seed, "phi_c": float(p), "err": err, "source": src})
    return pd.DataFrame(rows, columns=["mu", "seed", "phi_c", "err", "source"])
