"""The dataset as a table: one row per run, reduced to one row per point.

Every estimator works on a flat :class:`pandas.DataFrame` of runs rather than on the
xarray dataset, so that a plain dataset and one with a ``pandas.MultiIndex`` on
``run`` behave the same and partial datasets never raise:

* :func:`runs_frame` -- the section-5 dataset (``docs/schema.md``) as a DataFrame;
* :func:`reduce_runs` -- one row per point: the smallest omega, duplicates averaged;
* :func:`reliable` -- the points whose G is above ``noise_factor`` x its noise;
* :func:`attach_dphi` -- ``dphi = phi - phi_c`` from the run itself or a phi_c table;
* :func:`attach_phi_c_err`, :func:`shift_phi_c` -- the error of the row's phi_c(mu, seed)
  and the frame as it is when phi_c moves by -+ that error (issue 10: phi_c's error
  propagated into every number that depends on dphi).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from jamshear.naming import close

__all__ = [
    "RUN_FLOAT_COLUMNS",
    "attach_dphi",
    "attach_phi_c_err",
    "reduce_runs",
    "reliable",
    "runs_frame",
    "shift_phi_c",
]

#: the float columns of :func:`runs_frame` (besides the integer ``seed``)
RUN_FLOAT_COLUMNS = (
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
    for name in RUN_FLOAT_COLUMNS:
        if n and (name in ds.coords or name in ds.data_vars) and ds[name].dims == ("run",):
            cols[name] = np.asarray(ds[name].values, dtype=float)
        else:
            cols[name] = np.full(n, np.nan)
    if n and ("seed" in ds.coords or "seed" in ds.data_vars) and ds["seed"].dims == ("run",):
        cols["seed"] = np.asarray(ds["seed"].values).astype(np.int64)
    else:
        cols["seed"] = np.full(n, -1, dtype=np.int64)
    order = ["mu", "phi", "gamma0", "omega", "seed"] + [
        c for c in RUN_FLOAT_COLUMNS if c not in ("mu", "phi", "gamma0", "omega")
    ]
    return pd.DataFrame(cols)[order]


def reduce_runs(df: pd.DataFrame, keys: Sequence[str]) -> pd.DataFrame:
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
    keep = (om == omin) | close(om.to_numpy(), omin.to_numpy())
    d = d.loc[keep]
    agg = {
        c: ("max" if c == "G_storage_noise" else "mean")
        for c in d.columns
        if c not in keys and c not in ("_om", "seed") and pd.api.types.is_numeric_dtype(d[c])
    }
    out = d.groupby(keys, dropna=False, as_index=False).agg(agg)
    return out.reset_index(drop=True)


def reliable(G: np.ndarray, G_noise: np.ndarray | None, noise_factor: float) -> np.ndarray:
    """Mask of points whose G is finite, positive and above ``noise_factor`` x noise.

    This is the one rule (issue 10, item 2) by which a point whose G is within its
    error of 0 is not counted: with ``noise_factor`` >= 1 (default 3) every point with
    |G| <= noise (or G <= 0) fails, so no estimate (phi_c, G_lin and hence G0, Z0 and
    a, both scaling fits, Q) uses it. A NaN noise estimate means "unknown" and does not
    reject the point (then only G > 0 is asked).
    """
    G = np.asarray(G, dtype=float)
    ok = np.isfinite(G) & (G > 0)
    if G_noise is not None:
        noise = np.nan_to_num(np.asarray(G_noise, dtype=float), nan=0.0)
        ok &= G > noise_factor * noise
    return ok


def attach_dphi(df: pd.DataFrame, phi_c: pd.DataFrame | None) -> pd.DataFrame:
    """A copy of a runs frame with ``dphi = phi - phi_c`` added.

    Priority: the run's own ``phi_offset`` (runs defined relative to phi_c(mu, seed)),
    then phi - phi_c(mu, seed) from the table (a ``phi_c_table`` frame), then
    phi - phi_c(mu) (the seed mean).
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
            m = close(mus, tab_mu[k])
            if tab_seed[k] == "mean":
                pc_mean[m] = tab_pc[k]
            else:
                pc_seed[m & (seeds == tab_seed[k])] = tab_pc[k]
        pc = np.where(np.isfinite(pc_seed), pc_seed, pc_mean)
        fill = ~np.isfinite(dphi)
        dphi[fill] = d["phi"].to_numpy(dtype=float)[fill] - pc[fill]
    d["dphi"] = dphi
    return d


def attach_phi_c_err(df: pd.DataFrame, errors: pd.DataFrame | None) -> pd.DataFrame:
    """A copy of ``df`` with ``phi_c_err``: the error of the phi_c(mu, seed) of each row.

    ``errors``: columns ``mu, seed, err`` (:func:`jamshear.analysis.phi_c.phi_c_errors`);
    rows without an entry (or without errors) get NaN, i.e. no shift.
    """
    d = df.copy()
    err = np.full(len(d), np.nan)
    if errors is not None and len(errors) and len(d):
        mus = d["mu"].to_numpy(dtype=float)
        seeds = d["seed"].astype(str).to_numpy()
        for mu, seed, e in zip(
            errors["mu"], errors["seed"].astype(str), errors["err"], strict=True
        ):
            err[close(mus, float(mu)) & (seeds == seed)] = float(e)
    d["phi_c_err"] = err
    return d


def shift_phi_c(df: pd.DataFrame, sign: int) -> pd.DataFrame:
    """A copy of ``df`` as if every phi_c(mu, seed) were moved by ``sign`` x its error.

    The runs stay where they are (their phi is what was simulated); only their
    distance to the jamming point changes: dphi -> dphi - sign x phi_c_err (a NaN error
    leaves the row unchanged). Rows that land at dphi <= 0 drop out of every estimate
    above phi_c, as they should.
    """
    d = df.copy()
    if "phi_c_err" in d.columns and "dphi" in d.columns:
        e = np.nan_to_num(d["phi_c_err"].to_numpy(dtype=float), nan=0.0)
        d["dphi"] = d["dphi"].to_numpy(dtype=float) - float(sign) * e
    return d
