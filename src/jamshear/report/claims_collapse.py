"""The collapse itself as a claim: one scaling function F for every mu (Sec. III, Fig. 5).

The paper calls Eq. 17 its important finding ("Figure 5 confirms the validity of the
scaling plot"); its exponents b1, b2, c are claims of their own, but a collapse can fail
while a fit still returns exponents. This claim needs no fitted exponent: on x =
gamma0 / gamma_c(curve) (each curve's own crossover, :mod:`jamshear.analysis.tails`)
every mu's points, of every phi - phi_c, give F at the middle of each x window
(:data:`jamshear.analysis.tails.COLLAPSE_WINDOWS`), and the ratio of a larger mu's F to
the smallest mu's must be 1:

* band: F_ratio in [1 / :data:`COLLAPSE_RATIO_TOL`, :data:`COLLAPSE_RATIO_TOL`] in every
  window and for every mu against the smallest (:func:`~.verdict.combine_all`: one
  window that fails refutes "one F");
* the x range on which it holds: the windows from the smallest up to the first that
  does not hold.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from jamshear.naming import canon

from .verdict import (
    COLLAPSE_RATIO_TOL,
    HOLDS,
    Band,
    Claim,
    Interval,
    Outcome,
    combine_all,
    judge,
    not_tested,
    outcome_of,
)

__all__ = ["BAND", "claim_collapse", "claim_collapse_of_rows", "collapse_range"]

#: the band of every window's F ratio
BAND = Band(
    1.0 / COLLAPSE_RATIO_TOL,
    COLLAPSE_RATIO_TOL,
    f"F_ratio in [{1.0 / COLLAPSE_RATIO_TOL:.3g}, {COLLAPSE_RATIO_TOL:.3g}] in every x window",
)


def _window_text(w: Sequence[float]) -> str:
    return f"x = {w[0]:g}-{w[1]:g}"


def _outcome(row: Mapping[str, Any]) -> Outcome:
    """One (mu pair, window) against the band."""
    e = row.get("F_ratio") or {}
    if e.get("value") is None:
        n = row.get("n_points") or {}
        return Outcome(not_tested(f"fewer than 3 points of a mu in the window ({n})"), ours="-")
    if e.get("low") is None or int(e.get("n_samples") or 0) < 2:
        return Outcome(not_tested("no interval over >= 2 samples"), ours=f"{e['value']:.3g}")
    iv = Interval(float(e["value"]), float(e["low"]), float(e["high"]), int(e["n_samples"]))
    out = judge(iv, BAND)
    out.ours = iv.text(3)
    return out


def collapse_range(rows: Sequence[Mapping[str, Any]]) -> tuple[float, float] | None:
    """The x range on which one F holds: from the smallest window up to the last one of
    an unbroken run of windows where every mu pair holds; None where the first does not."""
    windows = sorted({tuple(r["window"]) for r in rows})
    lo = hi = None
    for w in windows:
        parts = [_outcome(r) for r in rows if tuple(r["window"]) == w]
        if not parts or any(p.verdict != HOLDS for p in parts):
            break
        lo = w[0] if lo is None else lo
        hi = w[1]
    return (lo, hi) if lo is not None else None


def claim_collapse_of_rows(rows: Sequence[Mapping[str, Any]] | None) -> Claim:
    """The claim on :func:`jamshear.analysis.tails.collapse_by_window`'s rows (None or
    empty: not tested)."""
    c = Claim(
        "collapse_one_F",
        "Sec. III, Fig. 5; Eq. (17)",
        "one scaling function F(gamma0 / gamma_c) for every mu and phi - phi_c",
        "G/G_lin = F(gamma0 / (mu^b1 dphi^b2)), one F (Fig. 5: 'confirms the validity of "
        "the scaling plot', x = 0.1 ... 30)",
        band=BAND.text,
        criterion="on x = gamma0 / gamma_c(curve) (no fitted exponent), each larger mu's F "
        "over the smallest mu's at the middle of each x window, interval over samples "
        f"inside [{BAND.low:.3g}, {BAND.high:.3g}]; every window and mu must hold",
    )
    if not rows:
        c.verdict = not_tested("fewer than two mu with measured crossovers")
        return c
    parts, bits = [], []
    for r in rows:
        o = _outcome(r)
        parts.append(o)
        mu = f"mu = {canon(r['mu_high'])} / {canon(r['mu_low'])}"
        bits.append(f"{mu}, {_window_text(r['window'])}: {o.ours}")
        c.details.append(f"{mu}, {_window_text(r['window'])}: {o.verdict}")
    comb = combine_all(parts)
    c.verdict, c.decide = comb.verdict, comb.decide
    rng = collapse_range(rows)
    where = f"holds on x = {rng[0]:g}-{rng[1]:g}" if rng is not None else "holds on no window"
    c.ours = f"F_ratio {'; '.join(bits)} ({where})"
    if outcome_of(c.verdict) != HOLDS and rng is not None:
        c.details.append(f"one F {where}")
    return c


def claim_collapse(ds: Any, an: Any, config: Mapping[str, Any]) -> Claim:
    """The claim on the default run's own dataset and phi_c table."""
    from jamshear.analysis import analysis_settings
    from jamshear.analysis.systematics import sample_from_dataset
    from jamshear.analysis.tails import collapse_by_window
    from jamshear.errors import JamshearError

    if an.phi_c_df is None:
        return claim_collapse_of_rows(None)
    try:
        sample = sample_from_dataset("default", ds, an.phi_c_df, dict(config))
        rows = collapse_by_window(sample, analysis_settings(dict(config)))
    except (JamshearError, KeyError, ValueError) as exc:
        c = claim_collapse_of_rows(None)
        c.verdict = not_tested(f"the collapse could not be formed ({exc})")
        return c
    return claim_collapse_of_rows(rows)
