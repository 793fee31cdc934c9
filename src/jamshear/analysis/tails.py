"""The tails of G/G_lin past the crossover, mu by mu: does one scaling function hold there?

Eq. 17 says G/G_lin = F(gamma0 / (mu^b1 dphi^b2)) with one F for every mu and dphi. The
model-free estimate measures each curve's crossover gamma_c (G/G_lin = 1/2), so on x =
gamma0 / gamma_c(curve) no exponent enters, and curves of two mu on one F coincide at
every x. Past the crossover they need not (issue 31): a tail that differs from mu to mu
is what no b1 can collapse, what bends the E1 fit's b1 and what makes one pooled tail
slope a mixture of two.

* :func:`collapse_rows` -- every point of the model-free collapse (x, F per mu, sample
  and dphi), what the page's figure draws;
* :func:`scaling_by_level` -- b1, b2 of the model-free regression at crossings of
  G/G_lin below 1/2: one F puts every level on the crossover's b1, b2;
* :func:`tail_c_per_mu` -- the model-free tail c of each mu alone, on all its tail points;
* :func:`tail_collapse` -- each mu against the smallest, on the x range both cover: the
  tail's slope and its height F at the range's geometric middle per mu, and the
  differences, which one F requires to be 0 (paired over the samples that have both).

Intervals are the project's (refits on replicates of the samples, widened by phi_c -+ its
error: :func:`jamshear.analysis.systematics.resampled`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import pandas as pd

from jamshear.analysis.common import finite_or_none
from jamshear.analysis.scaling_free import (
    collapse_points,
    fit_gamma_c,
    gamma_c_table,
    model_free_values,
    tail_line,
    tail_points,
)
from jamshear.analysis.systematics import Sample, resampled, sample_points
from jamshear.analysis.uncertainty import take_seeds
from jamshear.errors import JamshearError
from jamshear.naming import canon

__all__ = [
    "COLLAPSE_WINDOWS",
    "LEVELS",
    "collapse_by_window",
    "collapse_rows",
    "scaling_by_level",
    "tail_c_per_mu",
    "tail_collapse",
]


def tail_c_per_mu(sample: Sample, st: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """The model-free tail exponent c of each mu alone (``canon(mu)`` -> {value, low,
    high, n_samples, method}), its interval over the samples that have that mu, widened
    by phi_c -+ its error.

    One scaling function F for every mu (Eq. 17) needs one tail slope: a c that differs
    from mu to mu cannot be collapsed by any b1, and the E1 fit then bends b1 to
    reconcile the tails (issue 31: what sets E1's b1 where it leaves the model-free
    estimate). The model-free c of one mu needs no b1: x = gamma0 / gamma_c(curve). Each
    mu's tail covers its own x range: :func:`tail_collapse` compares them on a common
    one."""
    _, pts0, _ = sample_points(sample, st, 0)
    out: dict[str, dict[str, Any]] = {}
    for m in sorted({float(v) for v in pts0["mu"]}):
        ss = sorted({int(v) for v in pts0.loc[pts0["mu"] == m, "seed"]})

        def value_of(rep: Sequence[Any] | None, sign: int, m: float = m) -> dict[str, float]:
            _, pts, gc = sample_points(sample, st, sign)
            pts, gc = pts[pts["mu"] == m], gc[gc["mu"] == m]
            if rep is not None:
                pts, gc = take_seeds(pts, list(rep)), take_seeds(gc, list(rep))
            c = model_free_values(pts, dict(st), gc).get("c") if len(pts) else None
            return {"c": float(c) if c is not None else math.nan}

        out[canon(m)] = resampled(value_of, ss)["c"]
    return out


def collapse_rows(sample: Sample, st: Mapping[str, Any]) -> list[dict[str, float]]:
    """Every point of the model-free collapse (:func:`jamshear.analysis.scaling_free.
    collapse_points` at phi_c): ``mu, seed, dphi, gamma0, x, F`` with x = gamma0 /
    gamma_c(curve), F = G/G_lin, sorted; the curves whose crossing is measured."""
    _, pts, gc = sample_points(sample, st, 0)
    d = collapse_points(pts, gc)
    cols = ["mu", "seed", "dphi", "gamma0", "x", "F"]
    d = d[cols].sort_values(["mu", "seed", "dphi", "gamma0"])
    return [
        {k: float(v) if k != "seed" else int(v) for k, v in r.items()} for r in d.to_dict("records")
    ]


#: the levels of G/G_lin whose crossings :func:`scaling_by_level` regresses: the
#: crossover (1/2) and three points of the nonlinear branch down to the tail's start
#: (G/G_lin ~ 0.1 at x ~ 10 on the paper's F)
LEVELS = (0.5, 0.3, 0.2, 0.1)


def scaling_by_level(
    sample: Sample, st: Mapping[str, Any], levels: Sequence[float] = LEVELS
) -> list[dict[str, Any]]:
    """b1 and b2 of ln gamma_F = const + b1 ln mu + b2 ln dphi, gamma_F each curve's
    gamma0 where G/G_lin crosses the level F (:func:`~jamshear.analysis.scaling_free.
    gamma_c_table`), per level: {``level``, ``n_curves``, ``b1``, ``b2``, ``b1_shift``}
    with interval entries over the samples (:func:`resampled`); ``b1_shift`` is b1
    minus the first level's b1, paired (both on the same replicate), and
    ``b1_shift_per_sample`` {seed -> that shift on the sample alone}. At 1/2 this is
    the model-free b1, b2.

    Eq. 17 with one F makes every crossing gamma_F = x_F mu^b1 dphi^b2 with the same b1,
    b2 whatever F: a b1 that moves with the level is a nonlinear branch that scales
    with mu unlike the crossover, which no one F describes (issue 31). Each level keeps
    the curves that cross it inside their gamma0 range; ``n_curves`` says how many."""
    _, pts0, _ = sample_points(sample, st, 0)
    seeds = sorted({int(v) for v in pts0["seed"]})
    levels = [float(v) for v in levels]

    def value_of(rep: Sequence[Any] | None, sign: int) -> dict[str, float]:
        _, pts, _ = sample_points(sample, st, sign)
        if rep is not None:
            pts = take_seeds(pts, list(rep))
        out: dict[str, float] = {}
        for i, level in enumerate(levels):
            gc = gamma_c_table(pts, level)
            try:
                fit = fit_gamma_c(gc["mu"], gc["dphi"], gc["gamma_c"])
                b1, b2 = float(fit["b1"][0]), float(fit["b2"][0])
            except JamshearError:
                b1 = b2 = math.nan
            out[f"b1|{i}"], out[f"b2|{i}"] = b1, b2
            out[f"b1_shift|{i}"] = b1 - out["b1|0"]
        return out

    e = resampled(value_of, seeds)
    each = {s: value_of([s], 0) for s in seeds}
    return [
        {
            "level": level,
            "n_curves": len(gamma_c_table(pts0, level)),
            **{k: e[f"{k}|{i}"] for k in ("b1", "b2", "b1_shift")},
            "b1_shift_per_sample": {
                str(s): finite_or_none(v[f"b1_shift|{i}"]) for s, v in each.items()
            },
        }
        for i, level in enumerate(levels)
    ]


def _tails(sample: Sample, st: Mapping[str, Any], sign: int) -> pd.DataFrame:
    """The model-free tail points at phi_c moved by ``sign`` x its error."""
    _, pts, gc = sample_points(sample, st, sign)
    return tail_points(pts, dict(st), gc)


def _line_at(t: pd.DataFrame, x_ref: float) -> tuple[float, float]:
    """(slope c, ln F at ``x_ref``) of the tail line through the points ``t``; NaN
    where fewer than 3 points define it."""
    try:
        coef, _, _ = tail_line(t["x"], t["F"])
    except JamshearError:
        return math.nan, math.nan
    y = float(coef[0] + coef[1] * math.log(x_ref))  # ln(1/F - 1) at x_ref
    return float(coef[1]), -math.log1p(math.exp(y))


def tail_collapse(sample: Sample, st: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Each mu's tail against the smallest mu's, on the x = gamma0 / gamma_c range both
    cover: one dict per larger mu with ``mu_low``, ``mu_high``, ``x_window`` (from the
    tail rule's ``scaling_tail_x_min`` to the smaller of the two mu's largest tail x,
    fixed on all samples at phi_c), ``x_ref`` (its geometric middle), ``n_points`` per
    mu in the window, and interval entries (:func:`resampled`, over the samples that
    have both mu: paired) of ``c_low``, ``c_high`` (each mu's slope on the window),
    ``c_diff`` = c_high - c_low, ``F_low``, ``F_high`` (G/G_lin at x_ref) and
    ``F_ratio`` = F_high / F_low, and ``per_sample`` {seed -> {``c_diff``, ``F_ratio``}
    on the sample alone}. One F for both mu means c_diff = 0 and F_ratio = 1.

    The window is common because a tail's local slope may change along x (a shoulder
    past the crossover, a steeper fall beyond): two tails measured over different x
    differ even on one F. Empty with fewer than two mu that have tail points."""
    t0 = _tails(sample, st, 0)
    mus = sorted({float(v) for v in t0["mu"]})
    out: list[dict[str, Any]] = []
    x_lo = float(st["scaling_tail_x_min"])
    for hi in mus[1:]:
        lo = mus[0]
        x_hi = min(float(t0.loc[t0["mu"] == m, "x"].max()) for m in (lo, hi))
        if not x_hi > x_lo:
            continue
        seeds = sorted(
            set(t0.loc[t0["mu"] == lo, "seed"].tolist())
            & set(t0.loc[t0["mu"] == hi, "seed"].tolist())
        )

        def value_of(
            rep: Sequence[Any] | None, sign: int, pair: _Pair = _Pair(lo, hi, x_lo, x_hi, seeds)
        ) -> dict[str, float]:
            return pair.values(_tails(sample, st, sign), rep)

        e = resampled(value_of, seeds)
        for k in ("F_low", "F_high", "F_ratio"):  # computed as ln F: an interval of F
            e[k] = _exp_entry(e[k])
        each = {s: value_of([s], 0) for s in seeds}
        per_sample = {
            str(s): {
                "c_diff": finite_or_none(v["c_diff"]),
                "F_ratio": finite_or_none(math.exp(v["F_ratio"])),
            }
            for s, v in each.items()
        }
        win = t0[(t0["x"] <= x_hi * (1.0 + 1e-12)) & t0["seed"].isin(seeds)]
        out.append(
            {
                "mu_low": lo,
                "mu_high": hi,
                "x_window": [x_lo, x_hi],
                "x_ref": math.sqrt(x_lo * x_hi),
                "n_points": {canon(m): int((win["mu"] == m).sum()) for m in (lo, hi)},
                **e,
                "per_sample": per_sample,
            }
        )
    return out


@dataclass(frozen=True)
class _Pair:
    """One comparison of :func:`tail_collapse`: the two mu, the x window, the samples
    both mu have."""

    lo: float
    hi: float
    x_lo: float
    x_hi: float
    seeds: list[Any]

    def values(self, t: pd.DataFrame, rep: Sequence[Any] | None) -> dict[str, float]:
        """The pair's numbers on the tail points ``t`` of the replicate ``rep`` (None:
        all its samples); F as ln F (what the interval is taken on)."""
        x_ref = math.sqrt(self.x_lo * self.x_hi)
        t = take_seeds(t, list(rep) if rep is not None else self.seeds)
        t = t[t["x"] <= self.x_hi * (1.0 + 1e-12)]
        c_lo, f_lo = _line_at(t[t["mu"] == self.lo], x_ref)
        c_hi, f_hi = _line_at(t[t["mu"] == self.hi], x_ref)
        return {
            "c_low": c_lo,
            "c_high": c_hi,
            "c_diff": c_hi - c_lo,
            "F_low": f_lo,
            "F_high": f_hi,
            "F_ratio": f_hi - f_lo,
        }


def _exp_entry(e: Mapping[str, Any]) -> dict[str, Any]:
    """An interval entry of ln F as one of F (exp is monotonic: the interval maps)."""
    f = {k: (math.exp(v) if v is not None else None) for k in ("value", "low", "high")
         for v in [e.get(k)]}  # fmt: skip
    return {**e, **f}


#: the x = gamma0 / gamma_c windows on which :func:`collapse_by_window` compares the mu:
#: below, at and past the crossover, over the paper's Fig. 5 range (0.1 ... 30)
COLLAPSE_WINDOWS = ((0.3, 1.0), (1.0, 3.0), (3.0, 10.0), (10.0, 30.0))


def _window_points(sample: Sample, st: Mapping[str, Any], sign: int) -> pd.DataFrame:
    """Every point of the model-free collapse (all dphi) at phi_c moved by ``sign``."""
    _, pts, gc = sample_points(sample, st, sign)
    return collapse_points(pts, gc)


def collapse_by_window(
    sample: Sample, st: Mapping[str, Any], windows: Sequence[tuple[float, float]] = COLLAPSE_WINDOWS
) -> list[dict[str, Any]]:
    """One scaling function for every mu, window by window, with no fitted exponent:
    on x = gamma0 / gamma_c(curve) each mu's points (every phi - phi_c) in the window
    give a line ln(1/F - 1) = a + c ln x (:func:`~jamshear.analysis.scaling_free.
    tail_line`), read at the window's geometric middle; ``F_ratio`` is the larger mu's F
    there over the smallest mu's (1 on one F). One dict per (larger mu, window):
    ``mu_low``, ``mu_high``, ``window``, ``x_ref``, ``n_points`` per mu, and the interval
    entry ``F_ratio`` over the samples that have both mu (paired, widened by phi_c -+
    its error; value None where a mu has fewer than 3 points in the window)."""
    d0 = _window_points(sample, st, 0)
    mus = sorted({float(v) for v in d0["mu"]})
    out: list[dict[str, Any]] = []
    for hi in mus[1:]:
        lo = mus[0]
        seeds = sorted(
            set(d0.loc[d0["mu"] == lo, "seed"].tolist())
            & set(d0.loc[d0["mu"] == hi, "seed"].tolist())
        )
        for a, b in windows:
            x_ref = math.sqrt(a * b)

            def value_of(
                rep: Sequence[Any] | None, sign: int, lo: float = lo, hi: float = hi,
                a: float = a, b: float = b, x_ref: float = x_ref, seeds: list = seeds,
            ) -> dict[str, float]:  # fmt: skip
                d = _window_points(sample, st, sign)
                d = take_seeds(d, list(rep) if rep is not None else seeds)
                d = d[(d["x"] >= a) & (d["x"] <= b)]
                _, f_lo = _line_at(d[d["mu"] == lo], x_ref)
                _, f_hi = _line_at(d[d["mu"] == hi], x_ref)
                return {"F_ratio": f_hi - f_lo}  # ln of the ratio

            win = d0[(d0["x"] >= a) & (d0["x"] <= b) & d0["seed"].isin(seeds)]
            n = {canon(m): int((win["mu"] == m).sum()) for m in (lo, hi)}
            if min(n.values()) < 3 or len(seeds) < 1:
                entry: dict[str, Any] = {"value": None}
            else:
                entry = _exp_entry(resampled(value_of, seeds)["F_ratio"])
            out.append(
                {
                    "mu_low": lo, "mu_high": hi, "window": [a, b], "x_ref": x_ref,
                    "n_points": n, "F_ratio": entry,
                }
            )  # fmt: skip
    return out
