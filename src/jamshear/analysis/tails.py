"""The tails of G/G_lin past the crossover, mu by mu: does one scaling function hold there?

Eq. 17 says G/G_lin = F(gamma0 / (mu^b1 dphi^b2)) with one F for every mu and dphi. The
model-free estimate measures each curve's crossover gamma_c (G/G_lin = 1/2), so on x =
gamma0 / gamma_c(curve) no exponent enters, and curves of two mu on one F coincide at
every x. Past the crossover they need not (issue 31): a tail that differs from mu to mu
is what no b1 can collapse, what bends the E1 fit's b1 and what makes one pooled tail
slope a mixture of two.

* :func:`collapse_rows` -- every point of the model-free collapse (x, F per mu, sample
  and dphi), what the page's figure draws;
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

from jamshear.analysis.scaling_free import (
    collapse_points,
    model_free_values,
    tail_line,
    tail_points,
)
from jamshear.analysis.systematics import Sample, resampled, sample_points
from jamshear.analysis.uncertainty import take_seeds
from jamshear.errors import JamshearError
from jamshear.naming import canon

__all__ = ["collapse_rows", "tail_c_per_mu", "tail_collapse"]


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
    ``F_ratio`` = F_high / F_low. One F for both mu means c_diff = 0 and F_ratio = 1.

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
        win = t0[(t0["x"] <= x_hi * (1.0 + 1e-12)) & t0["seed"].isin(seeds)]
        out.append(
            {
                "mu_low": lo,
                "mu_high": hi,
                "x_window": [x_lo, x_hi],
                "x_ref": math.sqrt(x_lo * x_hi),
                "n_points": {canon(m): int((win["mu"] == m).sum()) for m in (lo, hi)},
                **e,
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
