"""Data selection for figures and the report: rows, values, picks, per-x means.

The one float-tolerant comparison is :func:`jamshear.naming.close` (relative
:data:`jamshear.naming.REL_TOL`); :func:`sel` is :func:`jamshear.naming.select`
with the two conventions the figures need: ``None`` data stays ``None``, and a
coordinate the data lacks matches nothing (a figure then says "no data for ...")
instead of raising.

Selection rule of the figures (:func:`pick_scalar`, :func:`pick_list`): a value in the
figure's config block wins; a key that is absent falls back to the paper's value if the
data hold it, else to what the data hold (and a note says so).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from jamshear.analysis.uncertainty import block_bounds
from jamshear.naming import REL_TOL, close, row_dim, select


def as_list(v: Any) -> list | None:
    """``v`` as a list (``None`` stays ``None``; a scalar becomes a one-element list)."""
    if v is None:
        return None
    if isinstance(v, (list, tuple, np.ndarray)):
        return list(v)
    return [v]


def n_rows(obj: Any) -> int:
    """Number of rows (runs or loops) of ``obj``; 0 for ``None``."""
    return 0 if obj is None else int(obj.sizes[row_dim(obj)])


def sel(obj: Any, **coords: Any) -> Any:
    """Rows of ``obj`` matching every given coordinate (:func:`jamshear.naming.select`).

    A value may be a scalar or a list (any of); ``None`` means "no constraint".
    ``obj = None`` gives ``None``; a constrained coordinate that ``obj`` lacks matches
    nothing (an empty selection), so that a figure reports the missing data.
    """
    if obj is None:
        return None
    wanted = {k: v for k, v in coords.items() if v is not None}
    if any(k not in obj.variables for k in wanted):
        return obj.isel({row_dim(obj): np.array([], dtype=np.int64)})
    return select(obj, **wanted)


def unique(values: Iterable[float], rel: float = REL_TOL) -> list[float]:
    """The sorted finite values, equal ones (:func:`close` within ``rel``) merged."""
    out: list[float] = []
    for v in sorted(float(x) for x in values if math.isfinite(float(x))):
        if not out or not close(out[-1], v, rel):
            out.append(v)
    return out


def union(values: Iterable[Any]) -> list[float]:
    """The numbers among ``values`` in first-seen order, equal ones merged."""
    out: list[float] = []
    for v in values:
        try:
            f = float(v)
        except (TypeError, ValueError):
            continue
        if not any(close(f, o) for o in out):
            out.append(f)
    return out


def values(obj: Any, key: str) -> list[float]:
    """The distinct finite values of ``key`` in ``obj`` (sorted; [] if absent)."""
    if obj is None or key not in obj.variables or n_rows(obj) == 0:
        return []
    return unique(np.asarray(obj[key].values, dtype=float))


def fmt(x: float | None, tex: bool = False) -> str:
    """Short human form of a parameter value: 0, 0.87, 1e-05 (or $10^{-5}$ with tex)."""
    if x is None:
        return "?"
    x = float(x)
    if math.isnan(x):
        return "nan"
    if x == 0:
        return "0"
    if 1e-3 <= abs(x) < 1e3:
        return f"{x:.4g}"
    m, e = f"{x:.2e}".split("e")
    mant = float(m)
    ex = int(e)
    if not tex:
        return f"{mant:g}e{ex:d}"
    if close(mant, 1.0):
        return rf"$10^{{{ex}}}$"
    return rf"${mant:g}\times10^{{{ex}}}$"


def pick_scalar(obj: Any, key: str, cfg_val: Any, paper_val: Any, notes: list[str]) -> float | None:
    """A single value for ``key``: config, else paper if present, else the most common."""
    if cfg_val is not None:
        v = as_list(cfg_val)
        return float(v[0]) if v else None
    vals = values(obj, key)
    if not vals:
        return float(paper_val) if paper_val is not None else None
    if paper_val is not None:
        for v in vals:
            if close(v, paper_val):
                return v
    arr = np.asarray(obj[key].values, dtype=float)
    counts = [int(close(arr, v).sum()) for v in vals]
    best = vals[int(np.argmax(counts))]
    if paper_val is not None:
        notes.append(f"{key} = {fmt(best)} (config silent, paper's {fmt(paper_val)} not in data)")
    return best


def pick_list(
    obj: Any, key: str, cfg_val: Any, paper_val: Sequence | None, notes: list[str]
) -> list[float]:
    """Values for ``key``: config, else paper's values present in data, else all in data."""
    if cfg_val is not None:
        return [float(v) for v in as_list(cfg_val)]
    vals = values(obj, key)
    if paper_val is not None:
        hit = [float(p) for p in paper_val if any(close(p, v) for v in vals)]
        if hit:
            return hit
        if vals:
            notes.append(f"{key}: none of the paper's values in data; all available shown")
    return vals


@dataclass
class Series:
    """One curve: x, y, the noise of y (NaN if unknown) and an optional error bar."""

    label: str
    x: np.ndarray
    y: np.ndarray
    noise: np.ndarray
    err: np.ndarray | None = None
    weak: np.ndarray | None = None  # optional explicit open-symbol mask


def aggregate(
    sub: Any,
    xkey: str,
    var: str = "G_storage",
    noise_var: str | None = "G_storage_noise",
    label: str = "",
    xvals: np.ndarray | None = None,
    rel: float = REL_TOL,
) -> Series:
    """Mean of ``var`` over runs (seeds) sharing ``xkey``; noise of the mean; seed std err.

    The noise of a mean of k runs is sqrt(sum noise^2)/k; the error bar is the standard
    error of the k values (None where no x has two runs). ``rel``: the tolerance of equal
    x (computed x such as phi - phi_c need a wider one than canonical coordinates).
    """
    if sub is None or n_rows(sub) == 0 or var not in sub.variables:
        e = np.array([])
        return Series(label, e, e, e)
    x = np.asarray(sub[xkey].values, dtype=float) if xvals is None else np.asarray(xvals, float)
    y = np.asarray(sub[var].values, dtype=float)
    nz = (
        np.asarray(sub[noise_var].values, dtype=float)
        if noise_var and noise_var in sub.variables
        else np.full_like(y, np.nan)
    )
    xs = unique(x, rel)
    ym, nm, em = [], [], []
    for v in xs:
        m = close(x, v, rel) & np.isfinite(y)
        if not m.any():
            ym.append(np.nan), nm.append(np.nan), em.append(np.nan)
            continue
        k = int(m.sum())
        ym.append(float(np.mean(y[m])))
        nn = nz[m]
        nm.append(float(np.sqrt(np.nansum(nn**2)) / k) if np.isfinite(nn).any() else np.nan)
        em.append(float(np.std(y[m], ddof=1) / math.sqrt(k)) if k > 1 else np.nan)
    err = np.asarray(em)
    return Series(
        label,
        np.asarray(xs),
        np.asarray(ym),
        np.asarray(nm),
        err if np.isfinite(err).any() else None,
    )


def val(entry: Any) -> tuple[float, float]:
    """(value, error bar) from an exponents.json block or a bare number (NaN if absent).

    The error bar is the larger distance from the value to the ends of the block's
    interval over samples where it has one (the number the report judges), else its
    ``stderr`` (a fit or noise error, smaller: it leaves out the sample spread).
    """
    if entry is None:
        return math.nan, math.nan
    if isinstance(entry, dict):
        v, lo, hi = block_bounds(entry)  # the report's reader of the same block
        if math.isfinite(lo) and math.isfinite(hi):
            return v, max(v - lo, hi - v)
        e = entry.get("stderr", entry.get("err", math.nan))
        return v, float(e) if e is not None else math.nan
    try:
        return float(entry), math.nan
    except (TypeError, ValueError):
        return math.nan, math.nan


def mu_table(d: Any) -> dict[float, tuple[float, float]]:
    """{mu_string: entry} -> {mu: (value, stderr)} sorted by mu, unparsable keys skipped."""
    out: dict[float, tuple[float, float]] = {}
    if not isinstance(d, dict):
        return out
    for k, v in d.items():
        try:
            out[float(k)] = val(v)
        except (TypeError, ValueError):
            continue
    return dict(sorted(out.items()))


def restrict(table: dict[float, Any], mus: list | None) -> dict[float, Any]:
    """The entries of ``table`` whose mu is in ``mus`` (all if ``mus`` is None)."""
    if mus is None:
        return table
    return {m: v for m, v in table.items() if any(close(m, w) for w in mus)}
