"""Systematics of the scaling exponents (issue 17): how b1, b2, c move along one axis.

A *sample* (:class:`Sample`) is one finished run's Eq. 17 data: the runs frame (with
dphi and each row's phi_c error, :func:`~jamshear.analysis.exponents.analysis_frames`)
and its phi_c table. A *variant* is a sample made with one protocol axis changed
(another N, omega, number of periods, start, history, offsets: its own pipeline run) or
the baseline analysed with one analysis setting changed (:data:`ANALYSIS_AXES`: the E1
residuals, the G_lin rule, the x window, the yielding bound).

Per sample and analysis settings the numbers are those of ``exponents.json``: the E1
fit (:func:`~jamshear.analysis.scaling.e1_values`) and the model-free estimate
(:func:`~jamshear.analysis.scaling_free.model_free_values`) of b1, b2 and c on
:func:`~jamshear.analysis.scaling.scaling_points`, plus b2 c (the exponent of the
continuous onset G ~ dphi^(b2 c), Eq. 25). Their intervals are the project's:
refits on replicates of the seed set (:func:`~jamshear.analysis.uncertainty.resample_intervals`:
jackknife-t below 8 seeds) widened by the refits at phi_c -+ its error
(:func:`~jamshear.analysis.uncertainty.widen`).

The shift of a variant from the baseline (:func:`shift`):

* **paired** (the same samples: same N and seeds, e.g. omega, periods, an analysis
  setting): the difference of the two estimates on the common seeds, its interval the
  same resampling applied to the difference -- each replicate drops the same seed from
  both -- widened by the differences at phi_c -+ its error;
* **unpaired** (other packings, e.g. N = 2000): the difference of the two values, its
  interval the two intervals' half-widths combined in quadrature on each side.

A variant that covers a subset (one omega on two mu, ...) is compared with the baseline
on the same subset: both are analysed with the variant's ``compare`` settings.
:func:`verdict` says whether the shift moves the baseline toward the paper's value, away
from it, or not beyond the noise (its interval contains 0).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from jamshear.analysis.common import finite_or_none
from jamshear.analysis.exponents import analysis_frames
from jamshear.analysis.frame import shift_phi_c
from jamshear.analysis.offsets import assign_nominal
from jamshear.analysis.scaling import e1_values, scaling_function, scaling_points
from jamshear.analysis.scaling_free import gamma_c_table, model_free_values
from jamshear.analysis.settings import analysis_settings
from jamshear.analysis.uncertainty import LEVEL, resample_intervals, take_seeds, widen
from jamshear.naming import canon
from jamshear.paper import RESULTS

__all__ = [
    "ANALYSIS_AXES",
    "ESTIMATES",
    "PAPER",
    "QUANTITIES",
    "AWAY",
    "NOISE",
    "NO_INTERVAL",
    "TOWARD",
    "X_RANGES",
    "AnalysisAxis",
    "Sample",
    "e1_residuals",
    "e1_residuals_per_curve",
    "estimates",
    "estimator_gap",
    "intervals",
    "per_sample",
    "resampled",
    "sample_points",
    "sample_from_dataset",
    "shift",
    "verdict",
]

#: the two estimates of every exponent (exponents.json's "scaling", "scaling_model_free")
ESTIMATES = ("E1", "model_free")
#: the numbers compared: the exponents of Eq. 20 and b2 c, the onset exponent of Eq. 25
QUANTITIES = ("b1", "b2", "c", "b2c")
#: the paper's values (b2c = b2 x c)
PAPER: dict[str, float] = {
    "b1": float(RESULTS["b1"]["value"]),
    "b2": float(RESULTS["b2"]["value"]),
    "c": float(RESULTS["c"]["value"]),
    "b2c": float(RESULTS["b2"]["value"]) * float(RESULTS["c"]["value"]),
}

TOWARD = "toward the paper"
AWAY = "away from the paper"
NOISE = "not beyond the noise"
NO_INTERVAL = "no interval"


@dataclass(frozen=True)
class AnalysisAxis:
    """An analysis-only axis: the baseline's data analysed with other settings."""

    name: str
    axis: str
    label: str
    settings: Mapping[str, Any]
    #: True: the paper's setting; None: one the paper does not state; False: neither
    paper: bool | None = False
    description: str = ""


#: the analysis-only axes of issue 17 (no simulation; applied to the baseline's data)
ANALYSIS_AXES: tuple[AnalysisAxis, ...] = (
    AnalysisAxis(
        "e1_linear",
        "residuals",
        "E1 residuals of G/G_lin (linear)",
        {"scaling_residuals": "linear"},
        paper=None,  # the paper does not say in which space it fits Eq. E1
        description="the Eq. E1 fit on G/G_lin - F(x) instead of ln(G/G_lin) + ln(1 + e^z)",
    ),
    AnalysisAxis(
        "glin_extrapolated",
        "G_lin",
        "G_lin extrapolated to gamma0 = 0",
        {"glin_method": "linear"},
        paper=True,
        description="G_lin the intercept of a line through the plateau points instead of "
        "their mean (the paper extrapolates from the smallest amplitudes)",
    ),
    AnalysisAxis(
        "x_max30",
        "x_window",
        "x = gamma0/(mu dphi) <= 30 only",
        {"scaling_x_max": 30.0},
        description="the points beyond the main block's x window (the x >> 1 tail block) left out",
    ),
    AnalysisAxis(
        "yield_3e-3",
        "yield_bound",
        "yielding bound gamma0 < 3e-3",
        {"scaling_gamma0_max": 3e-3},
        description="the largest amplitude below the yielding bound (gamma0 = 5e-3) left out",
    ),
)


@dataclass
class Sample:
    """One finished run's Eq. 17 data (or synthetic frames with the same columns).

    ``runs``: :func:`~jamshear.analysis.exponents.analysis_frames`' runs frame (dphi,
    phi_c_err); ``pc``: its phi_c table (for G_lin's dphi; None where the runs carry
    dphi); ``n``: the number of particles (None: unknown).
    """

    name: str
    runs: pd.DataFrame
    pc: pd.DataFrame | None = None
    n: int | None = None
    _cache: dict[Any, Any] = field(default_factory=dict, repr=False)

    @property
    def seeds(self) -> list[int]:
        return sorted(int(s) for s in self.runs["seed"].unique())

    @property
    def errors(self) -> pd.DataFrame:
        """The phi_c error per (mu, seed) (columns mu, seed, err) from the runs frame."""
        if "phi_c_err" not in self.runs.columns:
            return pd.DataFrame(columns=["mu", "seed", "err"])
        g = self.runs.groupby(["mu", "seed"])["phi_c_err"].first().reset_index()
        return g.rename(columns={"phi_c_err": "err"})


def sample_from_dataset(
    name: str, ds: Any, pc: pd.DataFrame, config: Mapping[str, Any] | None
) -> Sample:
    """A :class:`Sample` of a dataset and the phi_c table its relative runs were placed
    with (given, as ``jamshear analyze --phi-c`` has it)."""
    st = analysis_settings(config)
    runs, _glin, _err = analysis_frames(ds, pc, st, config, computed=False)
    n = None
    if "N" in getattr(ds, "coords", {}) or "N" in getattr(ds, "data_vars", {}):
        vals = np.unique(np.asarray(ds["N"].values))
        n = int(vals[0]) if vals.size == 1 else None
    return Sample(name, runs, pc, n)


def _glin(sample: Sample, st: Mapping[str, Any]) -> pd.DataFrame:
    """The G_lin table of a sample under the settings' rule, with phi_c errors (as
    :func:`~jamshear.analysis.exponents.analysis_frames` makes it)."""
    from jamshear.analysis.frame import attach_phi_c_err
    from jamshear.analysis.g_lin import g_lin_table_from_settings

    return attach_phi_c_err(
        g_lin_table_from_settings(sample.runs, sample.pc, dict(st)), sample.errors
    )


def sample_points(
    sample: Sample, st: Mapping[str, Any], sign: int
) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """(E1 points, model-free points, gamma_c table) at phi_c moved by ``sign`` x its error."""
    key = ("points", _frozen(st), sign)
    if key not in sample._cache:
        st_ = dict(st)
        glin = shift_phi_c(_glin(sample, st_), sign)
        runs = shift_phi_c(sample.runs, sign)
        d = scaling_points(glin, runs, st_)
        pts = scaling_points(glin, runs, st_, exclude_glin_points=False)
        sample._cache[key] = (d, pts, gamma_c_table(pts))
    return sample._cache[key]


#: the ranges of the nominal x = gamma0 / (mu dphi) (b1 = b2 = 1) over which
#: :func:`e1_residuals` reports the E1 fit's residuals: the linear plateau, the
#: crossover (x ~ 1) and the tail whose slope is c
X_RANGES = ((0.0, 0.3), (0.3, 1.0), (1.0, 3.0), (3.0, 10.0), (10.0, math.inf))


def _e1_residual_frame(sample: Sample, st: Mapping[str, Any]) -> pd.DataFrame | None:
    """The E1 fit's points with their residual ``res`` = ln(G / G_lin) - ln F(gamma0 /
    (mu^b1 dphi^b2)) at the fitted values (what Eq. E1 minimises) and the nominal ``x``
    = gamma0 / (mu dphi); None where the fit is not defined."""
    d, _, _ = sample_points(sample, st, 0)
    fit = e1_values(d, dict(st)) if len(d) else {}
    if not fit:
        return None
    g0, mu, dphi = (d[k].to_numpy(dtype=float) for k in ("gamma0", "mu", "dphi"))
    y = d["G_storage"].to_numpy(dtype=float) / d["G_lin"].to_numpy(dtype=float)
    xf = g0 / (mu ** fit["b1"] * dphi ** fit["b2"])
    with np.errstate(divide="ignore", invalid="ignore"):
        res = np.log(y) - np.log(scaling_function(xf, fit["A0"], fit["A1"]))
    return d.assign(res=res, x=g0 / (mu * dphi))


def _residual_rows(
    d: pd.DataFrame, st: Mapping[str, Any], groups: Sequence[tuple[dict[str, Any], np.ndarray]]
) -> list[dict[str, Any]]:
    """Per group (its keys, its mask on ``d``): count, mean and rms of the residuals and
    ``without``, the E1 refit's b1, b2, c on the points outside it (None where that refit
    fails; b1 None where it keeps one mu, as in :func:`estimates`)."""
    res = d["res"].to_numpy(dtype=float)
    out = []
    for keys, mask in groups:
        sel = mask & np.isfinite(res)
        if not np.any(sel):
            continue
        kept = d[~mask]
        rest = e1_values(kept, dict(st)) if len(kept) else {}
        if rest and _n_distinct(kept["mu"].to_numpy()) < 2:
            rest["b1"] = math.nan
        out.append(
            {
                **keys,
                "n": int(np.count_nonzero(sel)),
                "mean": float(np.mean(res[sel])),
                "rms": float(np.sqrt(np.mean(res[sel] ** 2))),
                "without": {k: finite_or_none(rest[k]) for k in ("b1", "b2", "c")}
                if rest
                else None,
            }
        )
    return out


def e1_residuals(
    sample: Sample, st: Mapping[str, Any], x_ranges: Sequence[tuple[float, float]] = X_RANGES
) -> list[dict[str, Any]]:
    """The E1 fit's residuals ln(G / G_lin) - ln F per range of the nominal x = gamma0
    / (mu dphi) (``x_low``, ``x_high``): count, mean and rms, and ``without``: b1, b2, c
    of the E1 refit on every point outside the range; empty where the fit is not
    defined. Where the E1 fit and the model-free estimate disagree, these say which
    points drive the fit (issue 31): a range whose residuals are large strains the
    scaling form, and a range whose removal moves an exponent is the one that sets it."""
    d = _e1_residual_frame(sample, st)
    if d is None:
        return []
    x = d["x"].to_numpy(dtype=float)
    groups = [({"x_low": lo, "x_high": hi}, (x >= lo) & (x < hi)) for lo, hi in x_ranges]
    return _residual_rows(d, st, groups)


def e1_residuals_per_curve(
    sample: Sample,
    st: Mapping[str, Any],
    nominal: Sequence[float] | None = None,
    tol: float = 0.0,
) -> list[dict[str, Any]]:
    """The E1 fit's residuals per curve G(gamma0) of one (``mu``, ``phi_offset``), over
    its samples, as :func:`e1_residuals` gives them per x range. ``nominal``: the
    configured offsets, to which each run's offset is assigned by
    :func:`jamshear.analysis.offsets.assign_nominal` within ``tol`` per (mu, sample)
    (the snap tolerance, :func:`jamshear.pipeline.sweep.snap_tolerance`): a run placed
    on a saved compression state sits up to half its grid step from its nominal offset
    (0.0097 for 0.01), which differs from sample to sample; a run no nominal claims,
    or None, keeps its own offset. A collapse that fails curve by curve (means of
    opposite sign at small and large offsets at one mu) is a b2 (or phi_c) that does
    not bring the offsets together; one that fails mu by mu is b1; empty where the fit
    is not defined."""
    d = _e1_residual_frame(sample, st)
    if d is None:
        return []
    mu = np.array([canon(float(v)) for v in d["mu"]])
    raw = d["phi_offset"].to_numpy(dtype=float)
    if nominal:  # per (mu, sample): the nearest run to a nominal is that curve's
        group = np.array([f"{m}|{s}" for m, s in zip(mu, d["seed"].astype(str), strict=True)])
        raw = assign_nominal(raw, nominal, group, tol)
    off = np.array([canon(float(v)) for v in raw])
    groups = [
        ({"mu": float(m), "phi_offset": float(o)}, (mu == m) & (off == o))
        for m, o in sorted(set(zip(mu.tolist(), off.tolist(), strict=True)), key=_by_value)
    ]
    return _residual_rows(d, st, groups)


def _by_value(key: tuple[str, str]) -> tuple[float, float]:
    return float(key[0]), float(key[1])


def _frozen(st: Mapping[str, Any]) -> tuple[Any, ...]:
    def f(v: Any) -> Any:
        return tuple(f(x) for x in v) if isinstance(v, (list, tuple)) else v

    return tuple(sorted((k, f(v)) for k, v in st.items() if k != "ignored_keys"))


def _n_distinct(values: np.ndarray) -> int:
    return len({canon(float(v)) for v in values if math.isfinite(float(v))})


def estimates(
    sample: Sample,
    st: Mapping[str, Any],
    seeds: Sequence[Any] | None = None,
    sign: int = 0,
) -> dict[str, float]:
    """Every number of :data:`QUANTITIES` of both :data:`ESTIMATES` ("E1.b1", ...,
    "model_free.b2c"; NaN where not defined) on ``seeds`` (None: all; a list with
    repeats is a bootstrap replicate) at phi_c moved by ``sign`` x its error.

    The E1 b1 needs two mu (one mu leaves it undetermined: NaN), as the model-free
    regression needs two mu and two dphi; b2c = b2 x c of the same estimate.
    """
    key = ("est", _frozen(st), None if seeds is None else tuple(seeds), sign)
    if key in sample._cache:
        return sample._cache[key]
    d, pts, gc = sample_points(sample, st, sign)
    if seeds is not None:
        d, pts, gc = (take_seeds(x, list(seeds)) for x in (d, pts, gc))
    out = {f"{e}.{q}": math.nan for e in ESTIMATES for q in QUANTITIES}
    e1 = e1_values(d, dict(st)) if len(d) else {}
    if e1 and _n_distinct(d["mu"].to_numpy()) < 2:
        e1 = {k: v for k, v in e1.items() if k != "b1"}
    mf = model_free_values(pts, dict(st), gc) if len(pts) else {}
    for est, vals in (("E1", e1), ("model_free", mf)):
        for q in ("b1", "b2", "c"):
            v = vals.get(q)
            out[f"{est}.{q}"] = float(v) if v is not None else math.nan
        out[f"{est}.b2c"] = out[f"{est}.b2"] * out[f"{est}.c"]
    sample._cache[key] = out
    return out


def _interval_entry(
    value: float, iv: Mapping[str, Any] | None, method: str | None = None
) -> dict[str, Any]:
    """{value, low, high, n_samples, method} of a number and its (widened) interval."""
    if iv is None or not math.isfinite(value):
        return {
            "value": value if math.isfinite(value) else None,
            "low": None,
            "high": None,
            "n_samples": int(iv["n_samples"]) if iv else 0,
            "method": method or (iv or {}).get("method"),
        }
    return {
        "value": value,
        "low": float(iv["low"]),
        "high": float(iv["high"]),
        "n_samples": int(iv["n_samples"]),
        "method": method or iv.get("method"),
    }


def resampled(
    value_of: Callable[[Sequence[Any] | None, int], dict[str, float]],
    seeds: Sequence[Any],
    method: str | None = None,
) -> dict[str, dict[str, Any]]:
    """Every number of ``value_of(seeds, sign)`` with its interval: the refits on
    replicates of ``seeds`` (the project's resampling), widened by the values at phi_c
    -+ its error."""
    values = value_of(None, 0)
    iv = resample_intervals(values, list(seeds), lambda ss: value_of(ss, 0), level=LEVEL)
    minus, plus = value_of(None, -1), value_of(None, 1)
    return {
        k: _interval_entry(v, widen(iv.get(k), minus.get(k), plus.get(k)), method)
        for k, v in values.items()
    }


def intervals(
    sample: Sample, st: Mapping[str, Any], seeds: Sequence[Any] | None = None
) -> dict[str, dict[str, Any]]:
    """:func:`estimates` with their intervals over the seeds (exponents.json's rule)."""
    ss = list(seeds) if seeds is not None else sample.seeds

    def value_of(rep: Sequence[Any] | None, sign: int) -> dict[str, float]:
        return estimates(sample, st, ss if rep is None else rep, sign)

    return resampled(value_of, ss)


def per_sample(sample: Sample, st: Mapping[str, Any]) -> list[dict[str, Any]]:
    """b1, b2, c of both estimates on each sample alone, no interval: the check that
    no verdict rests on one sample (a sign or a side of the band that one sample
    reverses was never a verdict). One row per seed: its mu and {E1, model_free} ->
    {b1, b2, c}; None where the sample lacks one of the study's mu (its fit would be
    another one: E1 on one mu leaves b1 free and fits b2, c to that mu alone) or one
    sample does not define the number. The mu are those of the fits' points
    (:func:`sample_points`, the settings' ``scaling_mu`` applied)."""
    _, pts, _ = sample_points(sample, st, 0)
    every = {float(m) for m in pts["mu"].unique()}
    rows = []
    for s in sample.seeds:
        mus = {float(m) for m in pts.loc[pts["seed"].astype(int) == s, "mu"].unique()}
        e = estimates(sample, st, [s]) if mus == every else {}
        row: dict[str, Any] = {"seed": s, "mu": sorted(mus)}
        for est in ESTIMATES:
            row[est] = {q: finite_or_none(e.get(f"{est}.{q}")) for q in ("b1", "b2", "c")}
        rows.append(row)
    return rows


def estimator_gap(
    sample: Sample, st: Mapping[str, Any], seeds: Sequence[Any] | None = None
) -> dict[str, dict[str, Any]]:
    """E1 minus model-free, per quantity of :data:`QUANTITIES`, with its interval over
    the seeds: paired (both estimates refitted on the same replicate, so the spread the
    two share cancels), widened by the gap at phi_c -+ its error. An interval that
    excludes 0 is a disagreement of the estimators beyond the samples' spread, though
    not necessarily one that matters: on exact Eq. 17 data their own biases on a finite
    grid are ~0.005, which the report reads against the band's half-width (issue 31:
    where they are apart, that disagreement is the finding)."""
    ss = list(seeds) if seeds is not None else sample.seeds

    def value_of(rep: Sequence[Any] | None, sign: int) -> dict[str, float]:
        e = estimates(sample, st, ss if rep is None else rep, sign)
        return {q: e[f"E1.{q}"] - e[f"model_free.{q}"] for q in QUANTITIES}

    return resampled(value_of, ss)


def verdict(
    shift_value: float | None,
    low: float | None,
    high: float | None,
    baseline: float | None,
    paper: float,
) -> str:
    """ "toward the paper" / "away from the paper" / "not beyond the noise" (the shift's
    interval contains 0), or "no interval" (the shift or its interval is not defined).

    Toward: the shift has the sign of paper - baseline (it may overshoot the paper).
    """
    vals = (shift_value, low, high, baseline)
    if any(v is None or not math.isfinite(float(v)) for v in vals):
        return NO_INTERVAL
    assert low is not None and high is not None and shift_value is not None
    if low <= 0.0 <= high:
        return NOISE
    assert baseline is not None
    return TOWARD if (shift_value > 0) == (paper - baseline > 0) else AWAY


def _with_verdicts(
    shifts: dict[str, dict[str, Any]], base: Mapping[str, Mapping[str, Any]]
) -> dict[str, dict[str, dict[str, Any]]]:
    """{estimate: {quantity: shift entry + verdict + gap_fraction}}."""
    out: dict[str, dict[str, dict[str, Any]]] = {e: {} for e in ESTIMATES}
    for key, ent in shifts.items():
        est, q = key.split(".")
        b = base[key]["value"]
        e = dict(ent)
        e["verdict"] = verdict(e["value"], e["low"], e["high"], b, PAPER[q])
        gap = (PAPER[q] - b) if b is not None else math.nan
        e["gap_fraction"] = (
            float(e["value"]) / gap
            if e["value"] is not None and math.isfinite(gap) and gap != 0
            else None
        )
        out[est][q] = e
    return out


def nest(flat: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """``{"E1.b1": v, ...}`` -> ``{"E1": {"b1": v}, ...}``, one entry per estimate."""
    out: dict[str, dict[str, Any]] = {e: {} for e in ESTIMATES}
    for key, v in flat.items():
        est, q = key.split(".")
        out[est][q] = v
    return out


def shift(
    variant: Sample,
    baseline: Sample,
    st_variant: Mapping[str, Any],
    st_baseline: Mapping[str, Any],
    paired: bool,
) -> dict[str, Any]:
    """The shift of every number from the baseline to the variant (module docstring).

    Returns ``{"exponents": {estimate: {quantity: entry}}, "baseline_exponents": ...,
    "shift": {estimate: {quantity: entry + "verdict" + "gap_fraction"}}, "paired",
    "seeds"}``; an entry is ``{value, low, high, n_samples, method}`` (None where not
    defined). Paired needs >= 2 common seeds; with fewer the shift is unpaired.
    """
    common = sorted(set(variant.seeds) & set(baseline.seeds))
    ex_v = intervals(variant, st_variant)
    ex_b = intervals(baseline, st_baseline)
    if paired and len(common) >= 2:

        def diff(rep: Sequence[Any] | None, sign: int) -> dict[str, float]:
            ss = common if rep is None else rep
            v = estimates(variant, st_variant, ss, sign)
            b = estimates(baseline, st_baseline, ss, sign)
            return {k: v[k] - b[k] for k in v}

        flat = resampled(diff, common, method="paired jackknife-seeds")
        # the verdict's direction: the baseline on the common seeds
        base_common = {k: {"value": v} for k, v in estimates(baseline, st_baseline, common).items()}
        kind = "paired"
    else:
        flat = {}
        for k in ex_v:
            flat[k] = _combined(ex_v[k], ex_b[k])
        base_common = {k: {"value": ex_b[k]["value"]} for k in ex_b}
        kind = "unpaired"
    return {
        "exponents": nest(ex_v),
        "baseline_exponents": nest(ex_b),
        "shift": _with_verdicts(flat, base_common),
        "paired": kind == "paired",
        "seeds": common if kind == "paired" else sorted(set(variant.seeds)),
    }


def _combined(v: Mapping[str, Any], b: Mapping[str, Any]) -> dict[str, Any]:
    """The unpaired shift v - b: half-widths combined in quadrature on each side."""
    vals = [v.get(x) for x in ("value", "low", "high")] + [
        b.get(x) for x in ("value", "low", "high")
    ]
    if any(x is None or not math.isfinite(float(x)) for x in vals):
        value = (
            float(v["value"]) - float(b["value"])
            if v.get("value") is not None and b.get("value") is not None
            else None
        )
        return {"value": value, "low": None, "high": None, "n_samples": 0, "method": "unpaired"}
    vv, vl, vh, bv, bl, bh = (float(x) for x in vals)
    d = vv - bv
    lo = d - math.hypot(vv - vl, bh - bv)
    hi = d + math.hypot(vh - vv, bv - bl)
    n = min(int(v.get("n_samples") or 0), int(b.get("n_samples") or 0))
    return {"value": d, "low": lo, "high": hi, "n_samples": n, "method": "unpaired (quadrature)"}
