"""Analysis of the storage modulus: phi_c(mu), G_lin, the scaling law, Q, exponents.

This module turns the aggregated dataset (``docs/schema.md`` section 5: one
``run`` dimension with coordinates ``mu, phi, gamma0, omega, seed``) into the numbers
the paper reports (section 6 outputs ``phi_c.csv`` and ``exponents.json``):

* :func:`find_phi_c`, :func:`phi_c_table` -- the jamming point phi_c(mu) of App. D,
  made noise-aware (PHYSICS.md, "Practical notes").
* :func:`g_lin`, :func:`g_lin_table` -- G_lin = lim_{gamma0 -> 0} G (Eq. 19).
* :func:`scaling_function`, :func:`fit_scaling` -- Eq. 17 with F of Eq. E1 fitted by
  Levenberg-Marquardt (App. E): b1, b2, A0, A1 and c ~ A1.
* :func:`Q_curve`, :func:`Q_peak`, :func:`crossing_mu` -- Q = d^2 ln G / d(ln gamma0)^2
  (Eq. B1), its peak and the friction where the peak changes sign (Fig. 14).
* :func:`fit_power_law`, :func:`fit_glin_law`, :func:`g0_from_glin` -- Eq. 23/24:
  G_lin = G0 + A (phi - phi_c)^a and G0(mu) (Figs. 6, 9).
* :func:`run_analysis` -- everything above, written atomically to ``out_dir``.

Everything is plain numpy/scipy/pandas; the dataset is read through
:func:`runs_frame` / :func:`_sel` so that both a plain dataset and one with a
``pandas.MultiIndex`` on ``run`` work. Moduli are in units of k_n.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from scipy.optimize import least_squares
from scipy.special import expit

from jamshear.errors import JamshearError
from jamshear.provenance import atomic_path, provenance

__all__ = [
    "ANALYSIS_DEFAULTS",
    "PAPER_VALUES",
    "PHI_C_COLUMNS",
    "Q_curve",
    "Q_peak",
    "crossing_mu",
    "find_phi_c",
    "fit_glin_law",
    "fit_power_law",
    "fit_scaling",
    "g0_from_glin",
    "g_lin",
    "g_lin_table",
    "phi_c_lookup",
    "phi_c_table",
    "read_phi_c_csv",
    "run_analysis",
    "runs_frame",
    "scaling_function",
    "write_phi_c_csv",
]

#: columns of ``phi_c.csv`` (schema.md section 6)
PHI_C_COLUMNS = ("mu", "seed", "phi_c", "phi_c_err")

#: the paper's values (Eq. 20, App. E, Fig. 9 inset, Fig. 14), written into exponents.json
PAPER_VALUES: dict[str, Any] = {
    "b1": {"value": 1.00, "stderr": 0.02},
    "b2": {"value": 0.90, "stderr": 0.02},
    "c": {"value": 1.13, "stderr": 0.02},
    "A0": {"value": -1.13, "stderr": 0.22},
    "A1": {"value": 1.13, "stderr": 0.02},
    "a": {"value": 0.52, "stderr": 0.1},
    "Z_iso": 3.0,
    "crossing_mu": {"0.845": 0.004, "0.87": 0.009},
}

#: defaults of the ``analysis`` block of the configuration (see :func:`run_analysis`)
ANALYSIS_DEFAULTS: dict[str, Any] = {
    "G_th": 1e-3,
    "noise_factor": 3.0,
    "persist": 1,
    "gamma0_phi_c": 1e-7,
    "glin_max_gamma0": 1e-6,
    "glin_rtol": 0.05,
    "glin_method": "mean",
    "Q_phis": [0.845, 0.87],
    "Q_gamma0_min": 1e-4,
    "Q_smooth": 0,
    "scaling_mu": None,
    "scaling_dphi_max": None,
    "scaling_p0": [1.0, 0.9, -1.0, 1.1],
    "glin_law_min_points": 4,
}

_REL_TOL = 1e-9
_Z_ISO = 3.0


# --------------------------------------------------------------------------- helpers


def _key(x: float) -> str:
    """Canonical string of a float for JSON keys: 10 significant digits, shortest repr.

    Same rule as ``jamshear.naming.canon`` (``0.87``, ``1e-07``, ``0``), repeated here
    so that this module depends only on ``errors`` and ``provenance``.
    """
    v = float(f"{float(x):.10g}")
    if v == 0.0:
        return "0"
    s = repr(v)
    return s[:-2] if s.endswith(".0") else s


def _close(a: np.ndarray, value: float, rtol: float = _REL_TOL) -> np.ndarray:
    """Elementwise ``a == value`` with relative tolerance (exact for ``value == 0``)."""
    v = float(value)
    return np.abs(np.asarray(a, dtype=float) - v) <= rtol * abs(v)


def _fnum(x: Any) -> float | None:
    """A JSON-safe float: NaN/inf -> None."""
    if x is None:
        return None
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _jsonable(obj: Any) -> Any:
    """Recursively convert numpy scalars/arrays to Python and NaN/inf to None."""
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [_jsonable(v) for v in obj.tolist()]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return _fnum(obj)
    return obj


def _ve(value: float, stderr: float) -> dict[str, float]:
    """The ``{"value", "stderr"}`` pair used throughout the outputs."""
    return {"value": float(value), "stderr": float(stderr)}


def _sel(ds: Any, **coords: Any) -> Any:
    """Select runs of a section-5 dataset by coordinate values, with float tolerance.

    Each keyword names a coordinate on the 1-D ``run`` dimension; its value is a
    number or a sequence of numbers (any of which matches). Floats match with a
    relative tolerance of 1e-9 (exactly for 0), so ``phi=0.87`` finds
    ``0.8700000000000001``. Works whether or not ``run`` carries a MultiIndex.
    """
    n = int(ds.sizes.get("run", 0))
    mask = np.ones(n, dtype=bool)
    for name, value in coords.items():
        if name not in ds.coords and name not in ds.data_vars:
            raise JamshearError(
                f"dataset has no coordinate {name!r}; available: {sorted(map(str, ds.coords))}"
            )
        arr = np.asarray(ds[name].values)
        values = value if isinstance(value, (list, tuple, np.ndarray)) else [value]
        m = np.zeros(n, dtype=bool)
        for v in values:
            if np.issubdtype(arr.dtype, np.number):
                m |= _close(arr, float(v))
            else:
                m |= arr == v
        mask &= m
    return ds.isel(run=np.flatnonzero(mask))


_RUN_FLOAT_COLS = (
    "mu",
    "phi",
    "gamma0",
    "omega",
    "phi_offset",
    "G_storage",
    "G_storage_noise",
    "Z",
    "pressure",
)


def runs_frame(ds: Any) -> pd.DataFrame:
    """The runs of a section-5 dataset as a flat DataFrame (one row per run).

    Columns: ``mu, phi, gamma0, omega, seed, phi_offset, G_storage,
    G_storage_noise, Z, pressure``; a coordinate or variable the dataset lacks
    becomes NaN (``seed`` becomes -1), so partial datasets never raise here. A
    dataset without a ``run`` dimension gives an empty frame.
    """
    n = int(ds.sizes.get("run", 0)) if hasattr(ds, "sizes") else 0
    cols: dict[str, np.ndarray] = {}
    for name in _RUN_FLOAT_COLS:
        if n and (name in ds.coords or name in ds.data_vars) and ds[name].dims == ("run",):
            cols[name] = np.asarray(ds[name].values, dtype=float)
        else:
            cols[name] = np.full(n, np.nan)
    if n and ("seed" in ds.coords or "seed" in ds.data_vars) and ds["seed"].dims == ("run",):
        cols["seed"] = np.asarray(ds["seed"].values).astype(np.int64)
    else:
        cols["seed"] = np.full(n, -1, dtype=np.int64)
    order = ["mu", "phi", "gamma0", "omega", "seed"] + [
        c for c in _RUN_FLOAT_COLS if c not in ("mu", "phi", "gamma0", "omega")
    ]
    return pd.DataFrame(cols)[order]


def _reduce_runs(df: pd.DataFrame, keys: Sequence[str]) -> pd.DataFrame:
    """One row per ``keys`` group: keep the smallest omega, average duplicates.

    App. A: G does not depend on omega for omega tau < 1e-2, but the smallest omega is
    closest to the quasistatic limit the paper works in, so where several omegas
    exist for the same point the smallest is used. Exact duplicates (same point and
    omega) are averaged (G, Z, pressure, phi_offset: mean; noise: max).
    """
    if df.empty:
        return df.copy()
    d = df.copy()
    keys = list(keys)
    om = d["omega"].fillna(np.inf)
    d["_om"] = om
    omin = d.groupby(keys, dropna=False)["_om"].transform("min")
    keep = (om == omin) | np.isclose(om, omin, rtol=_REL_TOL, atol=0.0)
    d = d.loc[keep]
    agg = {
        c: ("max" if c == "G_storage_noise" else "mean")
        for c in d.columns
        if c not in keys and c not in ("_om", "seed") and pd.api.types.is_numeric_dtype(d[c])
    }
    out = d.groupby(keys, dropna=False, as_index=False).agg(agg)
    return out.reset_index(drop=True)


def _reliable(G: np.ndarray, G_noise: np.ndarray | None, noise_factor: float) -> np.ndarray:
    """Mask of points whose G is finite, positive and above ``noise_factor`` x noise.

    A NaN noise estimate means "unknown" and does not reject the point.
    """
    G = np.asarray(G, dtype=float)
    ok = np.isfinite(G) & (G > 0)
    if G_noise is not None:
        noise = np.nan_to_num(np.asarray(G_noise, dtype=float), nan=0.0)
        ok &= G > noise_factor * noise
    return ok


# --------------------------------------------------------------------------- phi_c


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
    noise-aware criterion of PHYSICS.md: at gamma0 = 1e-7 the unjammed branch can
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
    empty = pd.DataFrame(
        {c: pd.Series(dtype=object if c == "seed" else float) for c in PHI_C_COLUMNS}
    )
    if int(ds.sizes.get("run", 0)) == 0 or "gamma0" not in ds.coords:
        return empty
    df = runs_frame(_sel(ds, gamma0=gamma0))
    df = df[np.isfinite(df["mu"]) & np.isfinite(df["phi"])]
    if df.empty:
        return empty
    df = _reduce_runs(df, ["mu", "seed", "phi"])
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
        v = np.asarray(vals, dtype=float)
        mean = float(v.mean()) if v.size else np.nan
        err = float(v.std(ddof=1) / np.sqrt(v.size)) if v.size >= 2 else np.nan
        means.append({"mu": float(mu), "seed": "mean", "phi_c": mean, "phi_c_err": err})
    out = pd.DataFrame(rows + means, columns=list(PHI_C_COLUMNS))
    out["seed"] = out["seed"].astype(str)
    return out


def write_phi_c_csv(df: pd.DataFrame, path: str | Path) -> Path:
    """Write a :func:`phi_c_table` frame to ``path`` atomically (columns of section 6).

    Floats are written with 12 significant digits (phi_c has a precision of 1e-4,
    App. D); NaN is written as an empty field.
    """
    missing = [c for c in PHI_C_COLUMNS if c not in df.columns]
    if missing:
        raise JamshearError(f"phi_c table lacks columns {missing}; expected {list(PHI_C_COLUMNS)}")
    out = df.loc[:, list(PHI_C_COLUMNS)].copy()
    out["seed"] = out["seed"].astype(str)
    path = Path(path)
    with atomic_path(path) as tmp:
        out.to_csv(tmp, index=False, float_format="%.12g")
    return path


def read_phi_c_csv(path: str | Path) -> pd.DataFrame:
    """Read ``phi_c.csv``; raise :class:`JamshearError` if missing or malformed.

    Returns the columns ``mu, seed, phi_c, phi_c_err`` with ``seed`` as strings and
    the others as floats (empty fields -> NaN).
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
    df = df.loc[:, list(PHI_C_COLUMNS)].copy()
    for c in ("mu", "phi_c", "phi_c_err"):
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
    m = _close(df["mu"].to_numpy(dtype=float), float(mu)) & (df["seed"].astype(str) == s)
    if not m.any():
        avail = sorted({(_key(a), str(b)) for a, b in zip(df["mu"], df["seed"], strict=True)})
        raise JamshearError(f"no phi_c for mu={_key(mu)}, seed={s}; available (mu, seed): {avail}")
    return float(df.loc[m, "phi_c"].iloc[0])


# --------------------------------------------------------------------------- G_lin


def g_lin(
    gamma0: Sequence[float] | np.ndarray,
    G: Sequence[float] | np.ndarray,
    G_noise: Sequence[float] | np.ndarray | None = None,
    noise_factor: float = 3.0,
    rtol: float = 0.05,
    max_gamma0: float | None = None,
    method: str = "mean",
) -> tuple[float, float]:
    """G_lin = lim_{gamma0 -> 0} G (Eq. 19) from one G(gamma0) curve; returns (value, stderr).

    The paper extrapolates from the smallest amplitudes (gamma0 >= 1e-7). Rule:

    1. keep points with finite, positive G and (if ``G_noise`` is given)
       ``G > noise_factor * G_noise`` -- at the smallest gamma0 the signal can drown
       in residual motion (PHYSICS.md), and such a point must not define the limit;
       if ``max_gamma0`` is given, keep only ``gamma0 <= max_gamma0``;
    2. the reference is the remaining point with the smallest gamma0;
    3. the linear plateau is the run of consecutive points, from the smallest gamma0
       upwards, whose G lies within ``rtol`` (relative) of the reference; it stops at
       the first point that leaves the band (onset of the nonlinear decrease);
    4. ``method="mean"`` (default): G_lin is the mean over the plateau, weighted by
       1/noise^2 where every plateau point has a positive noise estimate, unweighted
       otherwise. ``method="linear"``: G_lin is the intercept of a (same-weighted)
       straight-line fit G = G_lin + s gamma0 over the plateau -- a true extrapolation
       to gamma0 = 0. The onset of the nonlinear decrease is 1 - F ~ x^A1 with
       A1 ~ 1.1 (Eq. E1), nearly linear in gamma0, so "linear" removes most of the
       bias of the mean (up to ~rtol/2 low when the plateau ends near the band);
       on a log-spaced grid it costs little extra noise. It needs two distinct
       gamma0 on the plateau, else the mean is used.

    stderr: the larger of the statistical error (from the noise estimates, weighted
    case) and the scatter error (std/sqrt(n) for the mean, the residual-scaled fit
    error for "linear", needing >= 3 points); for a single point its noise estimate
    (NaN if none). Returns (NaN, NaN) if no point survives step 1.
    """
    if method not in ("mean", "linear"):
        raise JamshearError(f"g_lin: method={method!r}; allowed: 'mean', 'linear'")
    g0 = np.asarray(gamma0, dtype=float).ravel()
    G = np.asarray(G, dtype=float).ravel()
    noise = None if G_noise is None else np.asarray(G_noise, dtype=float).ravel()
    ok = np.isfinite(g0) & (g0 > 0) & _reliable(G, noise, noise_factor)
    if max_gamma0 is not None:
        ok &= g0 <= max_gamma0 * (1 + _REL_TOL)
    if not ok.any():
        return float("nan"), float("nan")
    idx = np.flatnonzero(ok)
    idx = idx[np.argsort(g0[idx], kind="stable")]
    ref = G[idx[0]]
    plateau = [idx[0]]
    for i in idx[1:]:
        if abs(G[i] - ref) <= rtol * abs(ref):
            plateau.append(i)
        else:
            break
    p = np.asarray(plateau)
    vals = G[p]
    nz = None if noise is None else noise[p]
    weighted = nz is not None and bool(np.all(np.isfinite(nz) & (nz > 0)))
    if method == "linear" and np.unique(g0[p]).size >= 2:
        w = 1.0 / nz**2 if (weighted and nz is not None) else np.ones(vals.size)
        J = np.column_stack([np.ones(vals.size), g0[p]]) * np.sqrt(w)[:, None]
        coef, *_ = np.linalg.lstsq(J, vals * np.sqrt(w), rcond=None)
        cov0 = np.linalg.pinv(J.T @ J)
        r = vals * np.sqrt(w) - J @ coef
        dof = vals.size - 2
        stat = float(np.sqrt(cov0[0, 0])) if weighted else float("nan")
        scatter = float(np.sqrt(cov0[0, 0] * np.sum(r**2) / dof)) if dof > 0 else float("nan")
        err = np.nanmax([stat, scatter]) if np.isfinite([stat, scatter]).any() else np.nan
        return float(coef[0]), float(err)
    if weighted:
        assert nz is not None
        w = 1.0 / nz**2
        value = float(np.sum(w * vals) / np.sum(w))
        stat = float(1.0 / np.sqrt(np.sum(w)))
    else:
        value = float(vals.mean())
        stat = float("nan")
    if vals.size >= 2:
        scatter = float(vals.std(ddof=1) / np.sqrt(vals.size))
        err = scatter if not weighted else max(stat, scatter)
    else:
        err = (
            stat
            if weighted
            else (float(nz[0]) if nz is not None and np.isfinite(nz[0]) else float("nan"))
        )
    return value, err


def _attach_dphi(df: pd.DataFrame, phi_c: pd.DataFrame | None) -> pd.DataFrame:
    """Add ``dphi = phi - phi_c`` to a runs frame.

    Priority: the run's own ``phi_offset`` (runs defined relative to phi_c(mu, seed)),
    then phi - phi_c(mu, seed) from the table, then phi - phi_c(mu) (the seed mean).
    """
    d = df.copy()
    dphi = d["phi_offset"].to_numpy(dtype=float).copy()
    if phi_c is not None and not phi_c.empty and len(d):
        pc_seed = np.full(len(d), np.nan)
        pc_mean = np.full(len(d), np.nan)
        mus = d["mu"].to_numpy(dtype=float)
        seeds = d["seed"].astype(str).to_numpy()
        tab_mu = phi_c["mu"].to_numpy(dtype=float)
        tab_seed = phi_c["seed"].astype(str).to_numpy()
        tab_pc = phi_c["phi_c"].to_numpy(dtype=float)
        for k in range(len(tab_mu)):
            m = _close(mus, tab_mu[k])
            if tab_seed[k] == "mean":
                pc_mean[m] = tab_pc[k]
            else:
                pc_seed[m & (seeds == tab_seed[k])] = tab_pc[k]
        pc = np.where(np.isfinite(pc_seed), pc_seed, pc_mean)
        fill = ~np.isfinite(dphi)
        dphi[fill] = d["phi"].to_numpy(dtype=float)[fill] - pc[fill]
    d["dphi"] = dphi
    return d


def g_lin_table(
    ds: Any,
    phi_c: pd.DataFrame | None = None,
    max_gamma0: float | None = 1e-6,
    noise_factor: float = 3.0,
    rtol: float = 0.05,
    method: str = "mean",
) -> pd.DataFrame:
    """G_lin per (mu, phi, seed) from a dataset (or a :func:`runs_frame`), via :func:`g_lin`.

    Columns: ``mu, phi, seed, dphi, G_lin, G_lin_err, Z`` where ``dphi`` follows
    :func:`_attach_dphi` and ``Z`` is the coordination number of the
    smallest-gamma0 run of that point (for Z0, Fig. 7/8).
    """
    df = ds if isinstance(ds, pd.DataFrame) else runs_frame(ds)
    cols = ["mu", "phi", "seed", "dphi", "G_lin", "G_lin_err", "Z"]
    df = df[np.isfinite(df["mu"]) & np.isfinite(df["phi"]) & np.isfinite(df["gamma0"])]
    if df.empty:
        return pd.DataFrame({c: pd.Series(dtype=float) for c in cols})
    df = _attach_dphi(_reduce_runs(df, ["mu", "phi", "seed", "gamma0"]), phi_c)
    rows = []
    for (mu, phi, seed), d in df.groupby(["mu", "phi", "seed"], sort=True):
        d = d.sort_values("gamma0")
        val, err = g_lin(
            d["gamma0"].to_numpy(),
            d["G_storage"].to_numpy(),
            d["G_storage_noise"].to_numpy(),
            noise_factor=noise_factor,
            rtol=rtol,
            max_gamma0=max_gamma0,
            method=method,
        )
        dp = d["dphi"].to_numpy(dtype=float)
        dp = dp[np.isfinite(dp)]
        rows.append(
            {
                "mu": float(mu),
                "phi": float(phi),
                "seed": int(seed),
                "dphi": float(np.median(dp)) if dp.size else np.nan,
                "G_lin": val,
                "G_lin_err": err,
                "Z": float(d["Z"].iloc[0]),
            }
        )
    return pd.DataFrame(rows, columns=cols)


# --------------------------------------------------------------------------- scaling law


def scaling_function(x: np.ndarray | float, A0: float, A1: float) -> np.ndarray:
    """F(x) = 1 / (1 + exp(A0 + A1 ln x)) (Eq. E1 with N_n = 1).

    F -> 1 for x -> 0 and F ~ e^{-A0} x^{-A1} for x -> inf, so c = A1 (Eq. 18).
    Evaluated as expit(-(A0 + A1 ln x)) to stay finite for extreme x.
    """
    x = np.asarray(x, dtype=float)
    with np.errstate(divide="ignore"):
        return expit(-(A0 + A1 * np.log(x)))


def _lsq_cov(jac: np.ndarray, resid: np.ndarray) -> tuple[np.ndarray, float]:
    """Covariance (J^T J)^-1 scaled by the reduced chi^2, as scipy's curve_fit does."""
    n, p = jac.shape
    dof = n - p
    chi2_red = float(np.sum(resid**2) / dof) if dof > 0 else float("nan")
    _, s, vt = np.linalg.svd(jac, full_matrices=False)
    thresh = np.finfo(float).eps * max(jac.shape) * (s[0] if s.size else 0.0)
    keep = s > thresh
    s, vt = s[keep], vt[keep]
    cov = (vt.T / s**2) @ vt
    if keep.sum() < p:
        cov = np.full((p, p), np.nan)
    return cov * chi2_red, chi2_red


def fit_scaling(
    gamma0: Sequence[float] | np.ndarray,
    mu: Sequence[float] | np.ndarray,
    dphi: Sequence[float] | np.ndarray,
    G: Sequence[float] | np.ndarray,
    G_lin: Sequence[float] | np.ndarray,
    p0: Sequence[float] = (1.0, 0.9, -1.0, 1.1),
    sigma: Sequence[float] | np.ndarray | None = None,
) -> dict[str, Any]:
    """Fit the scaling law Eq. 17 with F of Eq. E1: returns b1, b2, A0, A1 (and c = A1).

    Model: ln(G/G_lin) = -ln(1 + exp(A0 + A1 ln x)), x = gamma0 / (mu^b1 dphi^b2).
    The residuals are taken in log space because G/G_lin spans decades in the
    nonlinear regime and the measurement errors are relative; ``sigma`` is the
    per-point uncertainty of ln(G/G_lin), i.e. the relative error of G/G_lin
    (default: equal weights). Levenberg-Marquardt (``least_squares(method="lm")``,
    App. E) with the analytic Jacobian, from ``p0 = (b1, b2, A0, A1)``; standard
    errors from (J^T J)^-1 scaled by the reduced chi^2. Only points with mu > 0,
    dphi > 0, gamma0 > 0 and finite positive G/G_lin are used.

    Returns ``{"b1"|"b2"|"A0"|"A1"|"c": {"value", "stderr"}, "n_points", "chi2_red",
    "success", "message"}``; ``c`` repeats A1 (App. E: c ~ A1). Raises
    :class:`JamshearError` with fewer than 5 usable points.
    """
    arrs = [np.asarray(a, dtype=float).ravel() for a in (gamma0, mu, dphi, G, G_lin)]
    n0 = arrs[0].size
    if any(a.size != n0 for a in arrs):
        raise JamshearError("fit_scaling: gamma0, mu, dphi, G, G_lin must have equal lengths")
    g0, mu_, dp, G_, Gl = arrs
    s = np.ones(n0) if sigma is None else np.asarray(sigma, dtype=float).ravel()
    if s.size != n0:
        raise JamshearError("fit_scaling: sigma must have the length of G")
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = G_ / Gl
        ok = (
            (mu_ > 0)
            & (dp > 0)
            & (g0 > 0)
            & np.isfinite(ratio)
            & (ratio > 0)
            & np.isfinite(s)
            & (s > 0)
        )
    n = int(ok.sum())
    if n < 5:
        raise JamshearError(
            f"fit_scaling: {n} usable points (mu > 0, phi > phi_c, finite G/G_lin); need >= 5"
        )
    lg, lm, ld = np.log(g0[ok]), np.log(mu_[ok]), np.log(dp[ok])
    y, sw = np.log(ratio[ok]), s[ok]

    def z_of(p: np.ndarray) -> np.ndarray:
        b1, b2, A0, A1 = p
        return A0 + A1 * (lg - b1 * lm - b2 * ld)

    def resid(p: np.ndarray) -> np.ndarray:
        return (y + np.logaddexp(0.0, z_of(p))) / sw

    def jac(p: np.ndarray) -> np.ndarray:
        b1, b2, A0, A1 = p
        e = expit(z_of(p)) / sw
        lx = lg - b1 * lm - b2 * ld
        return np.column_stack([-A1 * lm * e, -A1 * ld * e, e, lx * e])

    res = least_squares(
        resid,
        np.asarray(p0, dtype=float),
        jac=jac,
        method="lm",
        xtol=1e-12,
        ftol=1e-12,
        gtol=1e-12,
        max_nfev=20000,
    )
    cov, chi2_red = _lsq_cov(res.jac, res.fun)
    err = np.sqrt(np.abs(np.diag(cov)))
    names = ("b1", "b2", "A0", "A1")
    out: dict[str, Any] = {k: _ve(res.x[i], err[i]) for i, k in enumerate(names)}
    out["c"] = dict(out["A1"])
    out.update(n_points=n, chi2_red=chi2_red, success=bool(res.success), message=str(res.message))
    return out


# --------------------------------------------------------------------------- Q


def Q_curve(
    gamma0: Sequence[float] | np.ndarray,
    G: Sequence[float] | np.ndarray,
    smooth: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """Q = d^2 ln G / d(ln gamma0)^2 (Eq. B1) at the interior points of a G(gamma0) curve.

    With u = ln gamma0 and y = ln G on a possibly non-uniform grid, h1 = u_i - u_{i-1},
    h2 = u_{i+1} - u_i, the three-point formula for unequal spacing

        Q_i = 2 [h2 y_{i-1} - (h1 + h2) y_i + h1 y_{i+1}] / [h1 h2 (h1 + h2)]

    is exact for a parabola, and its error is (h2 - h1) y'''/3 + O(h^2) (second order
    on a uniform or smoothly varying grid). Points with non-finite or non-positive
    gamma0 or G are dropped; duplicate gamma0 are merged (mean of ln G). ``smooth = k
    > 0`` applies a centred moving average of ln G over 2k + 1 points before
    differencing -- light smoothing of noisy data, off by default. Only full windows
    are used (the k points at each end get no smoothed value, so no Q either): a
    window shrunk at the ends would shift ln G by a different amount there and
    create spurious curvature. On a uniform grid it leaves the Q of a parabola
    unchanged. Returns (gamma0 at the interior points, Q); empty arrays for < 3
    (smoothed) points.
    """
    g0 = np.asarray(gamma0, dtype=float).ravel()
    G = np.asarray(G, dtype=float).ravel()
    if g0.shape != G.shape:
        raise JamshearError(f"Q_curve: gamma0 has {g0.size} points but G has {G.size}")
    ok = np.isfinite(g0) & (g0 > 0) & np.isfinite(G) & (G > 0)
    x, y = g0[ok], np.log(G[ok])
    if x.size:
        x, inv = np.unique(x, return_inverse=True)
        y = np.bincount(inv, weights=y) / np.bincount(inv)
    u = np.log(x)
    if u.size < 3:
        return np.empty(0), np.empty(0)
    k = int(smooth)
    if k > 0:
        if u.size < 2 * k + 3:
            return np.empty(0), np.empty(0)
        kern = np.ones(2 * k + 1) / (2 * k + 1)
        y = np.convolve(y, kern, mode="valid")
        u, x = u[k:-k], x[k:-k]
    h1 = u[1:-1] - u[:-2]
    h2 = u[2:] - u[1:-1]
    q = 2.0 * (h2 * y[:-2] - (h1 + h2) * y[1:-1] + h1 * y[2:]) / (h1 * h2 * (h1 + h2))
    return x[1:-1], q


def Q_peak(
    gamma0: Sequence[float] | np.ndarray,
    G: Sequence[float] | np.ndarray,
    gamma0_min: float | None = None,
    gamma0_max: float | None = None,
    smooth: int = 0,
) -> tuple[float, float]:
    """Q_peak: the maximum of Q (Eq. B1) over gamma0 in [gamma0_min, gamma0_max].

    App. B / Fig. 13: Q has its peak above gamma0 = 1e-4 at phi = 0.845, and
    Q_peak > 0 signals an inflection point, i.e. a second plateau. The bounds select
    where to look (None: all interior points of the curve); ``smooth`` is passed to
    :func:`Q_curve`. Returns (Q_peak, gamma0 at the peak), (NaN, NaN) if no interior
    point lies in the range.
    """
    x, q = Q_curve(gamma0, G, smooth=smooth)
    m = np.isfinite(q)
    if gamma0_min is not None:
        m &= x >= gamma0_min * (1 - _REL_TOL)
    if gamma0_max is not None:
        m &= x <= gamma0_max * (1 + _REL_TOL)
    if not m.any():
        return float("nan"), float("nan")
    i = np.flatnonzero(m)[np.argmax(q[m])]
    return float(q[i]), float(x[i])


def crossing_mu(mu: Sequence[float] | np.ndarray, Q_peak: Sequence[float] | np.ndarray) -> float:
    """The friction where Q_peak(mu) changes sign (Fig. 14), by log-linear interpolation.

    Points with mu > 0 and finite Q_peak are sorted by mu; the first adjacent pair
    (from small mu) with a sign change gives ln mu* = ln mu_i - Q_i (ln mu_{i+1} -
    ln mu_i) / (Q_{i+1} - Q_i), i.e. Q is taken linear in ln mu between them. A point
    with Q exactly 0 is itself the crossing. The paper finds Q_peak > 0 at small mu and
    < 0 above mu ~ 0.004 (phi = 0.845) and ~ 0.009 (phi = 0.870). NaN if no sign
    change.
    """
    m_ = np.asarray(mu, dtype=float).ravel()
    q = np.asarray(Q_peak, dtype=float).ravel()
    if m_.shape != q.shape:
        raise JamshearError(f"crossing_mu: mu has {m_.size} points but Q_peak has {q.size}")
    ok = np.isfinite(m_) & (m_ > 0) & np.isfinite(q)
    m_, q = m_[ok], q[ok]
    order = np.argsort(m_, kind="stable")
    m_, q = m_[order], q[order]
    lm = np.log(m_)
    for i in range(q.size):
        if q[i] == 0.0:
            return float(m_[i])
        if i + 1 < q.size and q[i] * q[i + 1] < 0:
            t = -q[i] / (q[i + 1] - q[i])
            return float(np.exp(lm[i] + t * (lm[i + 1] - lm[i])))
    return float("nan")


# --------------------------------------------------------------------------- power laws


def fit_power_law(
    x: Sequence[float] | np.ndarray,
    y: Sequence[float] | np.ndarray,
    sigma: Sequence[float] | np.ndarray | None = None,
) -> dict[str, float]:
    """Fit y = A x^a by linear least squares in log-log (Eq. 23, Fig. 9 inset).

    ln y = ln A + a ln x is fitted with weights 1/sigma_ln^2, sigma_ln = sigma / y
    (``sigma`` is the absolute error of y; default: equal weights). Standard errors
    from the covariance scaled by the reduced chi^2 (NaN with exactly 2 points).
    Only x > 0, y > 0 finite points are used. Returns ``{"value": a, "stderr",
    "prefactor": A, "prefactor_stderr", "n_points"}``; raises
    :class:`JamshearError` with fewer than 2 usable points.
    """
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.shape != y.shape:
        raise JamshearError(f"fit_power_law: x has {x.size} points but y has {y.size}")
    s = np.ones_like(y) if sigma is None else np.asarray(sigma, dtype=float).ravel()
    with np.errstate(divide="ignore", invalid="ignore"):
        sl = s / y if sigma is not None else s
        ok = np.isfinite(x) & (x > 0) & np.isfinite(y) & (y > 0) & np.isfinite(sl) & (sl > 0)
    n = int(ok.sum())
    if n < 2 or np.unique(x[ok]).size < 2:
        raise JamshearError(
            f"fit_power_law: {n} usable points (x > 0, y > 0); need >= 2 distinct x"
        )
    lx, ly, w = np.log(x[ok]), np.log(y[ok]), 1.0 / sl[ok]
    J = np.column_stack([np.ones(n), lx]) * w[:, None]
    coef, *_ = np.linalg.lstsq(J, ly * w, rcond=None)
    r = ly * w - J @ coef
    cov, _ = _lsq_cov(J, r)
    err = np.sqrt(np.abs(np.diag(cov)))
    A = float(np.exp(coef[0]))
    return {
        "value": float(coef[1]),
        "stderr": float(err[1]),
        "prefactor": A,
        "prefactor_stderr": float(A * err[0]),
        "n_points": n,
    }


def fit_glin_law(
    dphi: Sequence[float] | np.ndarray,
    G_lin: Sequence[float] | np.ndarray,
    sigma: Sequence[float] | np.ndarray | None = None,
) -> dict[str, Any]:
    """Joint fit of Eq. 24, G_lin = G0 + A dphi^a, for G0, A and a.

    The paper fits a by least squares on G_lin - G0 (Fig. 9) with G0 from the limit
    of Fig. 6; since G0 itself is an extrapolation, the three are fitted together
    here. Start: a scanned over [0.1, 2] with (G0, A) solved linearly for each a (the
    model is linear in G0, A), the best a seeds a Levenberg-Marquardt fit of the
    absolute residuals (weights 1/sigma). Errors from (J^T J)^-1 scaled by the
    reduced chi^2 (NaN for exactly 3 points). Only finite points with dphi > 0 are
    used. Returns ``{"G0"|"A"|"a": {"value", "stderr"}, "n_points", "chi2_red",
    "success"}``; raises :class:`JamshearError` with fewer than 3 points.
    """
    d = np.asarray(dphi, dtype=float).ravel()
    g = np.asarray(G_lin, dtype=float).ravel()
    if d.shape != g.shape:
        raise JamshearError(f"fit_glin_law: dphi has {d.size} points but G_lin has {g.size}")
    s = np.ones_like(g) if sigma is None else np.asarray(sigma, dtype=float).ravel()
    ok = np.isfinite(d) & (d > 0) & np.isfinite(g) & np.isfinite(s) & (s > 0)
    n = int(ok.sum())
    if n < 3 or np.unique(d[ok]).size < 3:
        raise JamshearError(f"fit_glin_law: {n} usable points (phi > phi_c); need >= 3 distinct")
    d, g, s = d[ok], g[ok], s[ok]
    best = None
    for a in np.linspace(0.1, 2.0, 39):
        M = np.column_stack([np.ones(n), d**a]) / s[:, None]
        coef, *_ = np.linalg.lstsq(M, g / s, rcond=None)
        sse = float(np.sum((M @ coef - g / s) ** 2))
        if best is None or sse < best[0]:
            best = (sse, coef[0], coef[1], a)
    assert best is not None
    p0 = np.array(best[1:], dtype=float)
    ld = np.log(d)

    def resid(p: np.ndarray) -> np.ndarray:
        return (p[0] + p[1] * np.exp(p[2] * ld) - g) / s

    def jac(p: np.ndarray) -> np.ndarray:
        da = np.exp(p[2] * ld)
        return np.column_stack([np.ones(n), da, p[1] * ld * da]) / s[:, None]

    res = least_squares(resid, p0, jac=jac, method="lm", xtol=1e-12, ftol=1e-12, gtol=1e-12)
    cov, chi2_red = _lsq_cov(res.jac, res.fun)
    err = np.sqrt(np.abs(np.diag(cov)))
    return {
        "G0": _ve(res.x[0], err[0]),
        "A": _ve(res.x[1], err[1]),
        "a": _ve(res.x[2], err[2]),
        "n_points": n,
        "chi2_red": chi2_red,
        "success": bool(res.success),
    }


def _g0_from_dphi(
    dphi: np.ndarray, G_lin: np.ndarray, min_points: int = 4
) -> tuple[float, float, str, dict[str, Any] | None]:
    """G0 = lim_{dphi -> 0+} G_lin: (value, stderr, method, fit or None); see g0_from_glin."""
    d = np.asarray(dphi, dtype=float).ravel()
    g = np.asarray(G_lin, dtype=float).ravel()
    ok = np.isfinite(d) & (d > 0) & np.isfinite(g)
    d, g = d[ok], g[ok]
    if d.size == 0:
        return float("nan"), float("nan"), "none", None
    if d.size >= max(int(min_points), 4) and np.unique(d).size >= 4:
        try:
            fit = fit_glin_law(d, g)
        except (JamshearError, np.linalg.LinAlgError, ValueError):
            fit = None
        if fit is not None and fit["success"]:
            v, e = fit["G0"]["value"], fit["G0"]["stderr"]
            if math.isfinite(v) and math.isfinite(e) and v >= 0 and e < max(abs(v), 1e-300):
                return v, e, "fit", fit
    i = int(np.argmin(d))
    close = np.isclose(d, d[i], rtol=_REL_TOL, atol=0.0)
    vals = g[close]
    err = float(vals.std(ddof=1) / np.sqrt(vals.size)) if vals.size >= 2 else float("nan")
    return float(vals.mean()), err, "closest_point", None


def g0_from_glin(
    phi: Sequence[float] | np.ndarray,
    G_lin: Sequence[float] | np.ndarray,
    phi_c: float,
    min_points: int = 4,
) -> tuple[float, float]:
    """G0(mu) = lim_{phi -> phi_c+} G_lin (Eq. 21, Fig. 6); returns (G0, stderr).

    Method: with at least ``min_points`` (>= 4, so the fit has a degree of freedom)
    distinct phi > phi_c, G0 is the intercept of the joint fit G_lin = G0 + A
    (phi - phi_c)^a (:func:`fit_glin_law`) -- this uses the approach to phi_c rather
    than one point that is biased by A dphi^a. The fit is accepted if it converged
    with a finite, non-negative G0 whose stderr is smaller than G0; otherwise (or
    with fewer points) G0 falls back to G_lin at the closest phi above phi_c (mean of
    the seeds at that phi; stderr their standard error, NaN for one value).
    (NaN, NaN) if no point lies above phi_c.
    """
    p = np.asarray(phi, dtype=float).ravel()
    v, e, _, _ = _g0_from_dphi(p - float(phi_c), np.asarray(G_lin, dtype=float), min_points)
    return v, e


# --------------------------------------------------------------------------- driver


def _analysis_settings(config: Mapping[str, Any] | None) -> dict[str, Any]:
    """The ``analysis`` block of the config merged over :data:`ANALYSIS_DEFAULTS`."""
    block = (config or {}).get("analysis") or {}
    if not isinstance(block, Mapping):
        raise JamshearError(f"config 'analysis' must be a mapping, got {type(block).__name__}")
    s = {k: block.get(k, v) for k, v in ANALYSIS_DEFAULTS.items()}
    # keys other parts of the pipeline may keep in the same block are not an error,
    # but they are listed so that a misspelt key is visible in exponents.json
    s["ignored_keys"] = sorted(str(k) for k in set(block) - set(ANALYSIS_DEFAULTS))
    return s


def _null_ve(reason: str) -> dict[str, Any]:
    return {"value": None, "stderr": None, "reason": reason}


def _scaling_block(glin: pd.DataFrame, runs: pd.DataFrame, st: dict[str, Any]) -> dict[str, Any]:
    """exponents.json["scaling"]: fit of Eq. 17 over all usable runs (mu > 0, phi > phi_c)."""
    names = ("b1", "b2", "c", "A0", "A1")
    block: dict[str, Any] = {k: None for k in names}
    block.update(n_points=0, chi2_red=None, paper={k: PAPER_VALUES[k] for k in names}, reason=None)
    if runs.empty or glin.empty:
        block["reason"] = "no runs with a G_lin (need gamma0 <= glin_max_gamma0 and mu, phi)"
        return block
    d = runs.merge(glin[["mu", "phi", "seed", "G_lin"]], on=["mu", "phi", "seed"], how="inner")
    ok = _reliable(d["G_storage"].to_numpy(), d["G_storage_noise"].to_numpy(), st["noise_factor"])
    d = d[ok & (d["mu"] > 0) & (d["dphi"] > 0)]
    if st["scaling_mu"] is not None:
        keep = np.zeros(len(d), dtype=bool)
        for m in np.atleast_1d(st["scaling_mu"]):
            keep |= _close(d["mu"].to_numpy(), float(m))
        d = d[keep]
    if st["scaling_dphi_max"] is not None:
        d = d[d["dphi"] <= float(st["scaling_dphi_max"]) * (1 + _REL_TOL)]
    try:
        fit = fit_scaling(
            d["gamma0"], d["mu"], d["dphi"], d["G_storage"], d["G_lin"], p0=tuple(st["scaling_p0"])
        )
    except JamshearError as exc:
        block["reason"] = str(exc)
        return block
    for k in names:
        block[k] = fit[k]
    block.update(n_points=fit["n_points"], chi2_red=fit["chi2_red"])
    if not fit["success"]:
        block["reason"] = f"Levenberg-Marquardt did not converge: {fit['message']}"
    return block


def _glin_blocks(
    glin: pd.DataFrame, st: dict[str, Any]
) -> tuple[dict[str, Any], dict[str, Any], dict[str, Any]]:
    """exponents.json["a"], ["G0"], ["Z0"] from the G_lin table (Eqs. 21-24, Figs. 6-9)."""
    a_block: dict[str, Any] = {
        "per_mu": {},
        "overall": None,
        "paper": PAPER_VALUES["a"],
        "reason": None,
    }
    g0_block: dict[str, Any] = {}
    z0_block: dict[str, Any] = {}
    d = glin[np.isfinite(glin["G_lin"]) & (glin["mu"] > 0) & (glin["dphi"] > 0)]
    if d.empty:
        a_block["reason"] = "no G_lin above phi_c for mu > 0"
        return a_block, g0_block, z0_block
    for mu, dm in d.groupby("mu", sort=True):
        k = _key(mu)
        dp, gl = dm["dphi"].to_numpy(), dm["G_lin"].to_numpy()
        v, e, method, fit = _g0_from_dphi(dp, gl, st["glin_law_min_points"])
        g0_block[k] = {
            "value": v,
            "stderr": e,
            "method": method,
            "n_points": int(dp.size),
            "dphi_min": float(dp.min()),
        }
        if fit is not None:
            a_block["per_mu"][k] = {
                **fit["a"],
                "A": fit["A"]["value"],
                "G0": v,
                "n_points": fit["n_points"],
                "chi2_red": fit["chi2_red"],
            }
        else:
            a_block["per_mu"][k] = _null_ve(
                f"{np.unique(dp).size} distinct phi > phi_c (need >= "
                f"{max(int(st['glin_law_min_points']), 4)}) or the fit of Eq. 24 failed"
            )
        z = dm.loc[np.isfinite(dm["Z"])]
        if z.empty:
            z0_block[k] = _null_ve("no coordination number Z in the dataset")
        else:
            zz = z.loc[np.isclose(z["dphi"], z["dphi"].min(), rtol=_REL_TOL, atol=0.0), "Z"]
            ze = float(zz.std(ddof=1) / np.sqrt(zz.size)) if zz.size >= 2 else float("nan")
            z0_block[k] = {
                "value": float(zz.mean()),
                "stderr": ze,
                "method": "closest_point",
                "dphi": float(z["dphi"].min()),
            }
    vals = np.array(
        [b["value"] for b in a_block["per_mu"].values() if b["value"] is not None], dtype=float
    )
    vals = vals[np.isfinite(vals)]
    if vals.size:
        a_block["overall"] = {
            "value": float(vals.mean()),
            "stderr": float(vals.std(ddof=1) / np.sqrt(vals.size)) if vals.size >= 2 else None,
            "spread": float(vals.std(ddof=1)) if vals.size >= 2 else None,
            "n_mu": int(vals.size),
        }
    else:
        a_block["reason"] = "no mu with enough phi > phi_c to fit Eq. 24"
    return a_block, g0_block, z0_block


def _g0_z0_block(g0: dict[str, Any], z0: dict[str, Any]) -> dict[str, Any]:
    """Fig. 7 / Eq. 22: slope k of G0 = k (Z0 - Z_iso), Z_iso = 3, through the origin."""
    xs, ys = [], []
    for k, g in g0.items():
        z = z0.get(k) or {}
        if g.get("value") is not None and z.get("value") is not None:
            xs.append(z["value"] - _Z_ISO)
            ys.append(g["value"])
    x, y = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size < 2 or not np.any(x != 0):
        return {
            "slope": None,
            "Z_iso": _Z_ISO,
            "n_mu": int(x.size),
            "reason": "need G0 and Z0 for >= 2 mu",
        }
    slope = float(np.sum(x * y) / np.sum(x * x))
    r = y - slope * x
    err = float(np.sqrt(np.sum(r**2) / (x.size - 1) / np.sum(x * x)))
    return {"slope": _ve(slope, err), "Z_iso": _Z_ISO, "n_mu": int(x.size), "reason": None}


def _q_blocks(
    runs: pd.DataFrame, st: dict[str, Any]
) -> tuple[dict[str, Any], dict[str, Any], list[str]]:
    """exponents.json["Q_peak"] and ["crossing_mu"] for each phi of ``Q_phis`` (Fig. 14)."""
    qp: dict[str, Any] = {}
    cross: dict[str, Any] = {}
    notes: list[str] = []
    paper = PAPER_VALUES["crossing_mu"]
    for phi in st["Q_phis"] or []:
        pk = _key(phi)
        d = runs[_close(runs["phi"].to_numpy(), float(phi))] if len(runs) else runs
        d = (
            d[
                _reliable(
                    d["G_storage"].to_numpy(), d["G_storage_noise"].to_numpy(), st["noise_factor"]
                )
            ]
            if len(d)
            else d
        )
        per_mu: dict[str, Any] = {}
        mus, peaks = [], []
        for mu, dm in d.groupby("mu", sort=True) if len(d) else []:
            # mean over seeds at each gamma0, then Q of the mean curve
            curve = dm.groupby("gamma0", as_index=False)["G_storage"].mean()
            q, g = Q_peak(
                curve["gamma0"],
                curve["G_storage"],
                gamma0_min=st["Q_gamma0_min"],
                smooth=int(st["Q_smooth"]),
            )
            if math.isfinite(q):
                per_mu[_key(mu)] = {"value": q, "gamma0": g, "n_points": int(len(curve))}
                mus.append(float(mu))
                peaks.append(q)
            else:
                per_mu[_key(mu)] = {
                    "value": None,
                    "gamma0": None,
                    "n_points": int(len(curve)),
                    "reason": "fewer than 3 reliable gamma0 points, or no "
                    "interior point above Q_gamma0_min",
                }
        if not per_mu:
            notes.append(f"Q_peak at phi={pk}: no runs at this phi")
            qp[pk] = None
        else:
            qp[pk] = per_mu
        cm = crossing_mu(mus, peaks) if mus else float("nan")
        entry: dict[str, Any] = {"value": cm, "paper": paper.get(pk), "reason": None}
        if not math.isfinite(cm):
            entry["reason"] = (
                f"no runs at phi={pk}"
                if not per_mu
                else "Q_peak does not change sign over the mu > 0 available"
            )
        cross[pk] = entry
    return qp, cross, notes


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
    (:func:`phi_c_table`) and written to ``out_dir/phi_c.csv``.

    Config keys read from ``config["analysis"]`` with ``.get`` (defaults in brackets;
    other keys are ignored and listed in ``settings.ignored_keys``):

    * ``G_th`` [1e-3], ``noise_factor`` [3.0], ``persist`` [1], ``gamma0_phi_c``
      [1e-7] -- phi_c criterion (:func:`find_phi_c`) and the amplitude of its scan;
      ``noise_factor`` also marks reliable points everywhere (G > factor x noise);
    * ``glin_max_gamma0`` [1e-6], ``glin_rtol`` [0.05], ``glin_method`` ["mean"] --
      G_lin plateau and estimator (:func:`g_lin`; "linear" extrapolates to 0);
    * ``Q_phis`` [[0.845, 0.87]], ``Q_gamma0_min`` [1e-4], ``Q_smooth`` [0] -- Q_peak
      (Fig. 13: the peak lies above gamma0 = 1e-4) and crossing_mu per phi;
    * ``scaling_mu`` [None = all mu > 0], ``scaling_dphi_max`` [None],
      ``scaling_p0`` [[1.0, 0.9, -1.0, 1.1]] -- data and start of the Eq. 17 fit
      (the law does not hold on a second plateau, so it may be restricted);
    * ``glin_law_min_points`` [4] -- points above phi_c needed to fit Eq. 24 per mu.

    exponents.json (section 6 layout plus documentation fields)::

        {"schema": "jamshear.exponents", "schema_version": 1, <provenance>,
         "settings": {...}, "phi_c_source": "computed" | "given",
         "scaling": {b1, b2, c, A0, A1: {"value","stderr"} | null, "n_points",
                     "chi2_red", "paper": {...}, "reason": null | str},
         "a": {"per_mu": {mu: {"value","stderr",...} | {"value": null, "reason"}},
               "overall": {"value","stderr","spread","n_mu"} | null, "paper", "reason"},
         "G0": {mu: {"value","stderr","method","n_points","dphi_min"}},
         "Z0": {mu: {"value","stderr","method","dphi"}},
         "G0_vs_Z0": {"slope": {"value","stderr"} | null, "Z_iso": 3, "n_mu", "reason"},
         "Q_peak": {phi: {mu: {"value","gamma0","n_points"}} | null},
         "crossing_mu": {phi: {"value", "paper", "reason"}},
         "paper": {...the paper's values...}, "reasons": {section: why empty}}

    NaN is written as null; every value that could not be computed is null with a
    ``reason``. Empty or partial datasets never raise. Returns ``{"phi_c_csv": path or
    None, "exponents_json": path, "exponents": the dict}``.
    """
    st = _analysis_settings(config)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    result: dict[str, Any] = {"phi_c_csv": None}
    if phi_c is None:
        pc = phi_c_table(
            ds,
            gamma0=st["gamma0_phi_c"],
            G_th=st["G_th"],
            noise_factor=st["noise_factor"],
            persist=int(st["persist"]),
        )
        result["phi_c_csv"] = write_phi_c_csv(pc, out_dir / "phi_c.csv")
        source = "computed"
    else:
        pc = phi_c.copy() if isinstance(phi_c, pd.DataFrame) else read_phi_c_csv(phi_c)
        source = "given"

    runs = runs_frame(ds)
    runs = runs[np.isfinite(runs["mu"]) & np.isfinite(runs["phi"]) & np.isfinite(runs["gamma0"])]
    runs = (
        _attach_dphi(_reduce_runs(runs, ["mu", "phi", "seed", "gamma0"]), pc)
        if len(runs)
        else _attach_dphi(runs, pc)
    )
    glin = g_lin_table(
        runs,
        pc,
        max_gamma0=st["glin_max_gamma0"],
        noise_factor=st["noise_factor"],
        rtol=st["glin_rtol"],
        method=str(st["glin_method"]),
    )
    reasons: dict[str, str] = {}
    if len(runs) == 0:
        reasons["dataset"] = "the dataset has no runs"
    if pc.empty or not np.isfinite(pc["phi_c"].to_numpy(dtype=float)).any():
        reasons["phi_c"] = (
            f"no (mu, seed) scan at gamma0={_key(st['gamma0_phi_c'])} crossed G_th={st['G_th']}"
        )

    scaling = _scaling_block(glin, runs, st)
    if scaling["reason"]:
        reasons["scaling"] = scaling["reason"]
    a_block, g0_block, z0_block = _glin_blocks(glin, st)
    if a_block["reason"]:
        reasons["a"] = a_block["reason"]
    if not g0_block:
        reasons["G0"] = "no G_lin above phi_c for mu > 0"
    if not z0_block:
        reasons["Z0"] = "no G_lin above phi_c for mu > 0"
    qp, cross, notes = _q_blocks(runs, st)
    if notes:
        reasons["Q_peak"] = "; ".join(notes)
    g0z0 = _g0_z0_block(g0_block, z0_block)

    exps: dict[str, Any] = {
        "schema": "jamshear.exponents",
        "schema_version": 1,
        **provenance(),
        "settings": st,
        "phi_c_source": source,
        "scaling": scaling,
        "a": a_block,
        "G0": g0_block or None,
        "Z0": z0_block or None,
        "G0_vs_Z0": g0z0,
        "Q_peak": qp,
        "crossing_mu": cross,
        "paper": PAPER_VALUES,
        "reasons": reasons,
    }
    exps = _jsonable(exps)
    path = out_dir / "exponents.json"
    text = json.dumps(exps, indent=2, allow_nan=False)
    with atomic_path(path) as tmp:
        tmp.write_text(text + "\n", encoding="utf-8")
    result.update(exponents_json=path, exponents=exps)
    return result
