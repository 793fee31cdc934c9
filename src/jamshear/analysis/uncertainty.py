"""Intervals over samples (seeds): the ``interval`` block of every compared number.

Every number that the report compares with the paper carries, besides the fit's own
standard error, a 68 % interval that includes the sample-to-sample spread (issue 10,
item 2). The samples are the seeds (independent packings); two kinds of estimate exist:

* a *per-seed* estimate (each seed analysed on its own, with its own phi_c): the
  interval comes from the k per-seed values (:func:`samples_interval`);
* a *pooled* estimate (a fit over all seeds' data, e.g. the Eq. 17 fit): the seeds
  are resampled and the fit is redone on each replicate of the seed set
  (:func:`resample_interval`).

Method (why): with the few seeds of the default runs (k = 2-5) a percentile bootstrap
cannot cover -- the bootstrap distribution of k values is too narrow by sqrt((k-1)/k)
and ignores that the spread itself is estimated from k values; for k = 3 normal
samples its nominal 68 % interval covers the true mean in only ~50 % of experiments
(``tests/analysis/test_uncertainty.py`` measures it). Hence:

* k < :data:`BOOTSTRAP_MIN_SAMPLES` (8): a **jackknife-t** interval, value +- t_{k-1}
  SE_jack, where SE_jack^2 = (k-1)/k sum_i (theta_(i) - theta_(.))^2 over the
  leave-one-seed-out estimates theta_(i) (for per-seed values, whose mean is the
  estimate, SE_jack = s / sqrt(k) exactly, and the interval is Student's t interval,
  exact for normal samples). The t quantile (not the normal one) is what makes k = 3
  cover.
* k >= 8: an **expanded percentile bootstrap** (Hesterberg 2015, "What teachers should
  know about the bootstrap", Sec. 5.4): B = :data:`BOOTSTRAP_REPLICATES` resamples of
  the seeds with a fixed generator (``numpy.random.Generator(PCG64(12345))``, so the
  output is deterministic), quantiles taken at alpha' = Phi(sqrt(k/(k-1)) t_{k-1,
  alpha/2}) instead of alpha/2 -- the same two corrections as above, in bootstrap form;
  it does not assume a symmetric distribution where there are enough samples to see one.

The interval is centred on the estimate on all samples (``value``): the report compares
that number. :func:`widen` includes the refits at phi_c -+ its error
(docs/verdicts.md: low = min(low, v1, v2), high = max(high, v1, v2)).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats

__all__ = [
    "BOOTSTRAP_MIN_SAMPLES",
    "BOOTSTRAP_REPLICATES",
    "LEVEL",
    "RNG_SEED",
    "block_bounds",
    "bootstrap_interval",
    "interval_block",
    "jackknife_interval",
    "percentile_bootstrap",
    "resample_interval",
    "resample_intervals",
    "samples_interval",
    "take_seeds",
    "widen",
]

#: confidence level of every interval (one standard deviation of a normal)
LEVEL = 0.68
#: with this many samples or more the bootstrap is used, below it the jackknife-t
BOOTSTRAP_MIN_SAMPLES = 8
#: bootstrap replicates (per-seed values: cheap; pooled refits: B fits)
BOOTSTRAP_REPLICATES = 2000
#: seed of the bootstrap's generator (deterministic output)
RNG_SEED = 12345


def _rng() -> np.random.Generator:
    return np.random.Generator(np.random.PCG64(RNG_SEED))


def _t(k: int, level: float) -> float:
    """The two-sided Student-t factor of ``level`` with k - 1 degrees of freedom."""
    return float(stats.t.ppf(0.5 + level / 2.0, k - 1))


def _interval(lo: float, hi: float, method: str, k: int, level: float) -> dict[str, Any]:
    return {
        "low": float(lo),
        "high": float(hi),
        "level": level,
        "method": method,
        "n_samples": int(k),
        "phi_c_shift": None,
    }


def jackknife_interval(
    value: float, loo: Sequence[float] | np.ndarray, level: float = LEVEL
) -> dict[str, Any] | None:
    """Jackknife-t interval value +- t_{k-1} SE_jack from k leave-one-out estimates.

    ``loo[i]`` is the estimate without sample i. None if fewer than 2 finite values.
    """
    th = np.asarray(loo, dtype=float)
    th = th[np.isfinite(th)]
    k = th.size
    if k < 2 or not math.isfinite(value):
        return None
    se = math.sqrt((k - 1) / k * float(np.sum((th - th.mean()) ** 2)))
    h = _t(k, level) * se
    return _interval(value - h, value + h, "jackknife-seeds", k, level)


def _expanded_alpha(k: int, level: float) -> float:
    """Hesterberg's expanded tail probability alpha' for k samples."""
    return float(stats.norm.cdf(-math.sqrt(k / (k - 1)) * _t(k, level)))


def percentile_bootstrap(
    samples: Sequence[float] | np.ndarray,
    level: float = LEVEL,
    n_boot: int = BOOTSTRAP_REPLICATES,
    expanded: bool = True,
) -> tuple[float, float]:
    """Bootstrap interval of the mean of ``samples`` (deterministic generator).

    ``expanded=False`` is the plain percentile bootstrap (quantiles (1 -+ level)/2),
    kept to measure its undercoverage; ``expanded=True`` the expanded percentile
    interval of the module docstring. (NaN, NaN) for fewer than 2 samples.
    """
    x = np.asarray(samples, dtype=float)
    x = x[np.isfinite(x)]
    k = x.size
    if k < 2:
        return float("nan"), float("nan")
    idx = _rng().integers(0, k, size=(int(n_boot), k))
    means = x[idx].mean(axis=1)
    a = _expanded_alpha(k, level) if expanded else (1.0 - level) / 2.0
    lo, hi = np.quantile(means, [a, 1.0 - a])
    return float(lo), float(hi)


def bootstrap_interval(
    value: float, replicates: Sequence[float] | np.ndarray, k: int, level: float = LEVEL
) -> dict[str, Any] | None:
    """Expanded percentile interval from bootstrap replicates of an estimate on k samples.

    The quantiles of the replicates at alpha' (module docstring) are shifted so that
    the interval is centred as the replicates are around their median, i.e. value +
    (q - median): a pooled estimator's bias is not moved into the interval. None if
    fewer than 2 samples or 2 finite replicates.
    """
    r = np.asarray(replicates, dtype=float)
    r = r[np.isfinite(r)]
    if k < 2 or r.size < 2 or not math.isfinite(value):
        return None
    a = _expanded_alpha(k, level)
    lo, med, hi = np.quantile(r, [a, 0.5, 1.0 - a])
    return _interval(value + lo - med, value + hi - med, "bootstrap-seeds", k, level)


def samples_interval(
    value: float, samples: Sequence[float] | np.ndarray, level: float = LEVEL
) -> dict[str, Any] | None:
    """Interval of a number from its per-seed estimates ``samples`` (module docstring).

    k < 8: the jackknife-t interval of the mean (= Student's t interval, half width
    t_{k-1} s / sqrt(k)); k >= 8: the expanded percentile bootstrap of the mean. Both
    are centred on ``value`` (the estimate on all samples). None for < 2 samples.
    """
    x = np.asarray(samples, dtype=float)
    x = x[np.isfinite(x)]
    k = x.size
    if k < 2 or not math.isfinite(value):
        return None
    if k < BOOTSTRAP_MIN_SAMPLES:
        loo = (x.sum() - x) / (k - 1)
        return jackknife_interval(value, loo, level)
    lo, hi = percentile_bootstrap(x, level)
    m = float(x.mean())
    return _interval(value + lo - m, value + hi - m, "bootstrap-seeds", k, level)


def resample_intervals(
    values: Mapping[str, float],
    seeds: Sequence[Any],
    refit: Callable[[list[Any]], Mapping[str, float]],
    level: float = LEVEL,
    n_boot: int = 200,
) -> dict[str, dict[str, Any] | None]:
    """Intervals of several pooled estimates by refitting on replicates of the seed set.

    ``refit(seed_list)`` returns the estimates (same keys as ``values``) on the data of
    those seeds (a seed may appear several times in a bootstrap replicate: use
    :func:`take_seeds`, which relabels the copies). k < 8 seeds: the leave-one-seed-out
    jackknife-t; k >= 8: ``n_boot`` bootstrap replicates (fewer than for per-seed
    values: each is a fit), expanded percentile. One refit per replicate serves every
    key; a refit that fails gives NaN (or a missing key) and is left out. Each interval
    is None for < 2 seeds or a non-finite value.
    """
    s = list(seeds)
    k = len(s)
    out: dict[str, dict[str, Any] | None] = {key: None for key in values}
    if k < 2:
        return out
    jack = k < BOOTSTRAP_MIN_SAMPLES
    rows = (
        [[t for j, t in enumerate(s) if j != i] for i in range(k)]
        if jack
        else [[s[j] for j in row] for row in _rng().integers(0, k, size=(int(n_boot), k))]
    )
    reps = [refit(r) for r in rows]
    for key, v in values.items():
        if v is None or not math.isfinite(float(v)):
            continue
        th = [float(r.get(key, math.nan)) if r else math.nan for r in reps]
        out[key] = (
            jackknife_interval(float(v), th, level)
            if jack
            else bootstrap_interval(float(v), th, k, level)
        )
    return out


def resample_interval(
    value: float,
    seeds: Sequence[Any],
    refit: Callable[[list[Any]], float],
    level: float = LEVEL,
    n_boot: int = 200,
) -> dict[str, Any] | None:
    """:func:`resample_intervals` for one number (``refit`` returns a float)."""
    return resample_intervals(
        {"v": value}, seeds, lambda r: {"v": refit(r)}, level=level, n_boot=n_boot
    )["v"]


def take_seeds(df: pd.DataFrame, seeds: Sequence[Any]) -> pd.DataFrame:
    """The rows of ``df`` of the seeds in ``seeds``, one copy per occurrence.

    Without repeated seeds the rows are kept as they are; with repeats (a bootstrap
    replicate) every occurrence j gets its own label ``seed = j`` so that the copies
    stay distinct samples in later group-bys (apply the same list to every frame of
    one replicate).
    """
    s = list(seeds)
    if len(set(s)) == len(s):
        return df[df["seed"].isin(s)]
    parts = [df[df["seed"] == t].assign(seed=j) for j, t in enumerate(s)]
    return pd.concat(parts, ignore_index=True) if parts else df.iloc[0:0]


def widen(
    interval: dict[str, Any] | None, minus: float | None, plus: float | None
) -> dict[str, Any] | None:
    """A copy of ``interval`` widened to include the refits at phi_c - err and + err.

    Records them under ``phi_c_shift`` ({"minus", "plus"}, non-finite -> None) and sets
    low = min(low, minus, plus), high = max(high, minus, plus) (docs/verdicts.md). A
    None interval stays None (no samples: phi_c's shift alone is not an interval
    over samples).
    """
    if interval is None:
        return None
    out = dict(interval)

    def fin(v: float | None) -> float | None:
        return float(v) if v is not None and math.isfinite(float(v)) else None

    m, p = fin(minus), fin(plus)
    out["phi_c_shift"] = {"minus": m, "plus": p}
    for v in (m, p):
        if v is not None:
            out["low"] = min(out["low"], v)
            out["high"] = max(out["high"], v)
    return out


def block_bounds(entry: Any) -> tuple[float, float, float]:
    """(value, low, high) of an :func:`interval_block` (NaN where absent or not numeric).

    The one reader of a block's interval (the report judges it, the figures draw it):
    low and high are widened to include ``phi_c_shift`` as :func:`widen` does
    (idempotent on blocks written by the analysis). A bare number is a value without
    interval.
    """

    def f(x: Any) -> float:
        try:
            return float(x) if x is not None else math.nan
        except (TypeError, ValueError):
            return math.nan

    if not isinstance(entry, Mapping):
        return f(entry), math.nan, math.nan
    v = f(entry.get("value"))
    iv = entry.get("interval")
    if not isinstance(iv, Mapping):
        return v, math.nan, math.nan
    lo, hi = f(iv.get("low")), f(iv.get("high"))
    shift = iv.get("phi_c_shift") or {}
    for x in (f(shift.get("minus")), f(shift.get("plus"))):
        if math.isfinite(x):
            lo, hi = min(lo, x), max(hi, x)
    return v, lo, hi


def interval_block(
    value: float | None,
    stderr: float | None = None,
    interval: dict[str, Any] | None = None,
    n_points: int = 0,
    reason: str | None = None,
) -> dict[str, Any]:
    """An interval block of exponents.json (docs/schema.md): value, stderr, interval,
    n_points, reason.

    A missing interval without a given reason gets one ("fewer than 2 samples ...").
    """

    def fin(v: float | None) -> float | None:
        return float(v) if v is not None and math.isfinite(float(v)) else None

    v = fin(value)
    if reason is None and v is None:
        reason = "no value: the estimate is not defined on these data"
    if reason is None and interval is None:
        reason = "no interval: fewer than 2 samples (seeds) with an estimate"
    return {
        "value": v,
        "stderr": fin(stderr),
        "interval": interval,
        "n_points": int(n_points),
        "reason": reason,
    }
