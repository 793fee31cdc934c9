"""Verdicts: the one rule that turns (our interval, the paper's band) into one of four outcomes.

Every claim of the paper is a *band* B -- the set of values of one number that the
paper's statement allows -- and every measurement is an *interval* I (68 %, including
the spread over samples: exponents.json's ``interval`` block, see docs/verdicts.md, or
:func:`seed_interval` for numbers the report takes from the dataset itself):

* B is either the paper's value +- delta, delta = max(2 x the paper's stderr, a stated
  physical tolerance) fixed a priori per number (:data:`TOLERANCES`), or an inequality
  (``G0 > 0``, ``slope > 0``) from the paper's text;
* **holds**: I lies inside B;
* **does not hold**: I and B are disjoint (the interval excludes the paper's statement);
* **inconclusive at this resolution**: otherwise (I covers both), with the resolution
  that would decide it: the half-width I must shrink to, the distance of our value
  from the nearest edge of B;
* **not tested (reason)**: the number is absent, or rests on fewer points or samples
  than the claim needs (:data:`MIN_SAMPLES`, the per-claim minima).

An interval over fewer than :data:`MIN_SAMPLES` samples (one seed, or a fit's own
stderr) never gives "holds" or "does not hold": such a claim is at most inconclusive
("needs an interval over >= 2 samples"), and a number with no error at all is "not
tested (no interval over samples)". Claims made of several cases (every mu, every
seed) combine with :func:`combine_all`; two estimates of one number (E1 fit and
model-free) with :func:`combine_estimates`. No tolerance is ever changed to make a
claim pass.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

from jamshear import paper
from jamshear.analysis import samples_interval
from jamshear.analysis.uncertainty import block_bounds
from jamshear.figures.plot import NOISE_FACTOR

HOLDS = "holds"
FAILS = "does not hold"
INCONCLUSIVE = "inconclusive at this resolution"
NOT_TESTED = "not tested"
#: order of the summary line
OUTCOMES = (HOLDS, FAILS, INCONCLUSIVE, NOT_TESTED)

#: confidence level of every interval (one standard deviation of a normal, docs/verdicts.md)
LEVEL = 0.68
#: an interval must rest on at least this many independent samples (seeds) to decide
MIN_SAMPLES = 2
#: multiple of a per-run noise estimate within which a G counts as 0 / above a threshold
N_NOISE = 2.0

# --------------------------------------------------------------------------- tolerances
#: The one home of every tolerance. Each is fixed before looking at our numbers; the
#: source of each is in the comment and in the report's header table (:data:`TOLERANCES`).
#: exponents b1, b2, c (Eq. 20): a collapse exponent is not resolved better than 0.05 by a
#: Levenberg-Marquardt fit over ~2 decades of x (the paper's own quoted errors are 0.02)
EXPONENT_TOL = 0.05
#: Eq. 17's one F (Fig. 5): each mu's F within a factor 1.25 of the smallest mu's at every
#: x window's middle, a tenth of a decade: the vertical scatter of the paper's Fig. 5
#: collapse read off its log axis, and well below the factor 2 by which its curves of
#: neighbouring x differ in the tail
COLLAPSE_RATIO_TOL = 1.25
#: Eq. 23's a: the paper quotes 0.52 +- 0.1 and draws a = 1/2; a physical tolerance of
#: 0.1 (mean-field a = 1/2 vs. measured values 0.4-0.6 in the literature)
A_TOL = 0.10
#: Eq. 22: the G0(Z0) line must reach G0 = 0 within a tenth of a contact per particle of
#: Z_iso = 3 (about a tenth of the Z0 - Z_iso range of the paper's Fig. 7)
Z_ISO_TOL = 0.10
#: Fig. 14: mu* within a factor 2 of the paper's (read off a log axis with 3 mu a decade)
CROSSING_FACTOR = 2.0
#: App. A: "almost independent of omega": relative spread of G over omega < 0.01
OMEGA_FLAT_MAX = 1e-2
OMEGA_FLAT_RTOL = 0.10
#: App. A: "G'' almost proportional to omega": slope 1 +- 0.1
LOSS_SLOPE_TOL = 0.10
#: App. A's open question (Tighe, beyond the paper): |G*| ~ omega^(1/2) for omega tau >
#: dZ^2: slope 1/2 +- 0.1, the resolution of the G'' slope above (a log-log slope over
#: the one or two decades of omega above dZ^2); it keeps 1/2 apart from the neighbouring
#: regimes, a flat |G*| (slope 0, G dominant) and |G*| ~ G'' ~ omega (slope 1)
GSTAR_SLOPE_TOL = 0.10
#: Abstract: G(mu -> 0+) and G(mu = 0) "almost identical" in the nonlinear regime:
#: mean relative difference within 20 % (the spread of the paper's Fig. 1 curves there)
NONLINEAR_RTOL = 0.20
#: a gamma0 is nonlinear where G has dropped below this fraction of G_lin (the crossover
#: of Eq. 17, F(x) = 1/2)
NONLINEAR_DROP = 0.5
#: Eq. 25: "continuous" onset means G vanishes towards phi_c: a power-law exponent
#: s > 0.5 (the discontinuous branch has s ~ 0, the paper's continuous one s = b2 c ~ 1)
CONTINUOUS_S_MIN = 0.5

#: the claims' minimum inputs (fewer: "not tested")
MIN_MU_TREND = 3  # mu values for a trend in mu (Fig. 1 narrowing)
MIN_MU_A = 2  # mu values with an Eq. 23 fit for "a almost independent of mu"
MIN_POINTS_A = 4  # phi > phi_c per Eq. 24 fit G_lin = G0 + A dphi^a (3 parameters, 1 dof)
MIN_MU_EQ22 = 4  # mu values: a free line G0 = k (Z0 - 3) + b with >= 2 degrees of freedom
MIN_POINTS_FIT = 3  # points of a power-law fit (one degree of freedom)
MIN_NONLINEAR = 2  # nonlinear gamma0 values for the merge of G(mu)

#: (name, value, where it comes from) -- printed in the report's header
TOLERANCES: list[tuple[str, str, str]] = [
    (
        "b1, b2, c (Eq. 20)",
        f"delta = max(2 x paper stderr, {EXPONENT_TOL:g})",
        "paper stderr 0.02; fit resolution of a collapse exponent",
    ),
    (
        "one F (Eq. 17, Fig. 5)",
        f"F ratio of two mu in [1/{COLLAPSE_RATIO_TOL:g}, {COLLAPSE_RATIO_TOL:g}] per x window",
        "a tenth of a decade: the scatter of the paper's Fig. 5 collapse",
    ),
    (
        "a (Eq. 23)",
        f"delta = max(2 x paper stderr, {A_TOL:g})",
        "paper 0.52 +- 0.1, mean-field 1/2",
    ),
    ("Z* - Z_iso (Eq. 22)", f"|Z* - 3| <= {Z_ISO_TOL:g}", "a tenth of Fig. 7's Z0 - Z_iso range"),
    ("mu* (Fig. 14)", f"within a factor {CROSSING_FACTOR:g}", "read off the paper's log axis"),
    (
        "G(omega) flat (App. A)",
        f"(max - min)/mean <= {OMEGA_FLAT_RTOL:g} for omega < {OMEGA_FLAT_MAX:g}",
        "'almost independent' in App. A",
    ),
    ("G'' slope (App. A)", f"1 +- {LOSS_SLOPE_TOL:g}", "'almost proportional' in App. A"),
    (
        "|G*| slope (App. A, Tighe)",
        f"1/2 +- {GSTAR_SLOPE_TOL:g} over omega tau > dZ^2",
        "the G'' slope's resolution; apart from slopes 0 and 1",
    ),
    (
        "nonlinear merge (Abstract)",
        f"|mean relative difference| <= {NONLINEAR_RTOL:g} over "
        f"gamma0 with G/G_lin < {NONLINEAR_DROP:g}",
        "'almost identical'; Fig. 1 curve spread",
    ),
    (
        "continuous onset (Eq. 25)",
        f"exponent s > {CONTINUOUS_S_MIN:g}",
        "discontinuous branch s ~ 0, paper's s = b2 c ~ 1",
    ),
    (
        "G within noise of 0 / above G_th",
        f"{N_NOISE:g} x the run's noise estimate",
        "App. D's threshold G_th with the noise-aware test",
    ),
    (
        "G counted at all",
        f"G > {NOISE_FACTOR:g} x its noise estimate",
        "the figures' open-symbol rule (jamshear.figures.plot.NOISE_FACTOR)",
    ),
    ("samples", f">= {MIN_SAMPLES} seeds per interval, level {LEVEL:g}", "docs/verdicts.md"),
]


def not_tested(reason: str) -> str:
    """The verdict of a claim whose inputs are absent or too few."""
    return f"{NOT_TESTED} ({reason})"


def outcome_of(verdict: str) -> str:
    """The outcome (one of :data:`OUTCOMES`) a verdict string starts with."""
    for o in OUTCOMES:
        if verdict.startswith(o):
            return o
    return NOT_TESTED


# --------------------------------------------------------------------------- records


@dataclass(frozen=True)
class Band:
    """The values of one number that the paper's statement allows: [low, high]."""

    low: float = -math.inf
    high: float = math.inf
    text: str = ""

    def edges(self) -> list[float]:
        return [e for e in (self.low, self.high) if math.isfinite(e)]


def band_value(name: str, tol: float) -> Band:
    """The paper's number ``name`` +- max(2 x its stderr, ``tol``) (:mod:`jamshear.paper`)."""
    v, e = paper.value(name), paper.stderr(name)
    d = max(2.0 * e, tol)
    return Band(v - d, v + d, f"{name} in [{v - d:.3g}, {v + d:.3g}] (paper {v:g} ± {e:g})")


@dataclass(frozen=True)
class Interval:
    """Our number with its interval (``level``) over ``n_samples`` samples."""

    value: float
    low: float
    high: float
    n_samples: int
    method: str = ""

    @property
    def half_width(self) -> float:
        return 0.5 * (self.high - self.low)

    def text(self, digits: int = 3) -> str:
        if self.n_samples < 2:
            # one sample: its own error (if any), never drawn as an interval over samples
            e = self.half_width
            err = f" ± {e:.2g}" if math.isfinite(e) and e > 0 else " (no error estimate)"
            how = f", {self.method}" if self.method else ""
            return f"{self.value:.{digits}g}{err} (one sample{how})"
        return (
            f"{self.value:.{digits}g} [{self.low:.{digits}g}, {self.high:.{digits}g}] "
            f"(n_samples = {self.n_samples})"
        )


@dataclass
class Outcome:
    """A verdict and, for an inconclusive one, what resolution would decide it."""

    verdict: str
    decide: str = ""
    ours: str = ""


def seed_interval(
    value: float, samples: Sequence[float], method: str = "t-seeds"
) -> Interval | None:
    """The interval of a number the report derives from the dataset itself, from its
    per-seed values: :func:`jamshear.analysis.samples_interval` (the one rule of the
    analysis: jackknife-t below 8 seeds, expanded bootstrap from 8), centred on
    ``value``. None for < 2 samples.
    """
    x = [float(s) for s in samples if s is not None and math.isfinite(float(s))]
    block = samples_interval(value, x, level=LEVEL)
    if block is None:
        return None
    return Interval(value, block["low"], block["high"], int(block["n_samples"]), method)


def interval_of(entry: Any) -> tuple[float, Interval | None, float, str]:
    """Parse an exponents.json block: (value, interval or None, fit stderr, reason).

    The interval is widened to include ``phi_c_shift`` (low = min(low, v1, v2), ...), as
    docs/verdicts.md says (idempotent where the analysis has already done it).
    """
    if entry is None:
        return math.nan, None, math.nan, "absent from exponents.json"
    if not isinstance(entry, dict):
        try:
            return float(entry), None, math.nan, ""
        except (TypeError, ValueError):
            return math.nan, None, math.nan, "not a number in exponents.json"
    v, lo, hi = block_bounds(entry)
    e = _f(entry.get("stderr"))
    reason = str(entry.get("reason") or "")
    iv = entry.get("interval")
    if not isinstance(iv, dict) or not math.isfinite(v):
        return v, None, e, reason
    n = int(iv.get("n_samples") or 0)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return v, None, e, reason or "interval without finite bounds"
    return v, Interval(v, lo, hi, n, str(iv.get("method") or "")), e, reason


def _f(x: Any) -> float:
    try:
        return float(x) if x is not None else math.nan
    except (TypeError, ValueError):
        return math.nan


# --------------------------------------------------------------------------- the rule


def judge(iv: Interval, band: Band, scale: str = "") -> Outcome:
    """Apply the rule of the module docstring to one interval and one band.

    ``scale`` names the unit of the half-widths in the inconclusive text (e.g. "decades").
    """
    unit = f" {scale}" if scale else ""
    inside = band.low <= iv.low and iv.high <= band.high
    disjoint = iv.high < band.low or iv.low > band.high
    raw = HOLDS if inside else FAILS if disjoint else INCONCLUSIVE
    need = min((abs(iv.value - e) for e in band.edges()), default=math.inf)
    if raw == INCONCLUSIVE:
        decide = (
            f"needs an interval half-width <= {need:.2g}{unit} (now {iv.half_width:.2g})"
            if need > 0
            else "our value lies on the edge of the paper's band: no resolution decides"
        )
    else:
        decide = ""
    if iv.n_samples < MIN_SAMPLES:
        more = f"needs an interval over >= {MIN_SAMPLES} samples (now {iv.n_samples}"
        more += f", {iv.method})" if iv.method else ")"
        if raw != INCONCLUSIVE:
            more += f"; on this error alone it would {'hold' if raw == HOLDS else 'not hold'}"
        return Outcome(INCONCLUSIVE, more + (f"; {decide}" if decide else ""))
    return Outcome(raw, decide)


def judge_entry(entry: Any, band: Band, digits: int = 3) -> Outcome:
    """:func:`judge` on an exponents.json block, degrading as the module docstring says."""
    v, iv, e, reason = interval_of(entry)
    if not math.isfinite(v):
        return Outcome(not_tested(reason or "no value in exponents.json"), ours="n/a")
    if iv is None:
        if math.isfinite(e) and e > 0:
            fit = Interval(v, v - e, v + e, 1, "fit stderr only")
            out = judge(fit, band)
            out.ours = f"{v:.{digits}g} ± {e:.2g} (fit stderr; no interval over samples)"
            return out
        return Outcome(not_tested("no interval over samples"), ours=f"{v:.{digits}g}")
    out = judge(iv, band)
    out.ours = iv.text(digits)
    return out


def combine_all(parts: Iterable[Outcome]) -> Outcome:
    """A statement about every case (every mu, every seed): one counterexample refutes it.

    Any part "does not hold" -> does not hold; every tested part holds -> holds (at
    least one tested); otherwise inconclusive, or not tested if no part was tested.
    """
    parts = list(parts)
    tested = [p for p in parts if outcome_of(p.verdict) != NOT_TESTED]
    if not tested:
        return Outcome(not_tested("no case could be tested"))
    if any(p.verdict == FAILS for p in tested):
        return Outcome(FAILS)
    if all(p.verdict == HOLDS for p in tested):
        return Outcome(HOLDS)
    return Outcome(INCONCLUSIVE, _join(p.decide for p in tested))


def _join(texts: Iterable[str]) -> str:
    """The distinct non-empty texts, in order, joined by "; "."""
    return "; ".join(dict.fromkeys(t for t in texts if t))


def combine_estimates(parts: Iterable[Outcome]) -> Outcome:
    """Two estimates of one number: decided only where the tested ones agree."""
    parts = list(parts)
    tested = [p for p in parts if outcome_of(p.verdict) != NOT_TESTED]
    if not tested:
        return Outcome(not_tested("no estimate"))
    kinds = {p.verdict for p in tested}
    if kinds == {HOLDS} or kinds == {FAILS}:
        return Outcome(tested[0].verdict)
    if kinds == {HOLDS, FAILS}:
        return Outcome(INCONCLUSIVE, "the estimates disagree with each other")
    return Outcome(INCONCLUSIVE, _join(p.decide for p in tested))


@dataclass
class Claim:
    """One physical statement of the paper compared with our numbers."""

    key: str
    where: str
    statement: str
    paper: str
    band: str = ""
    ours: str = "-"
    verdict: str = "not tested (not evaluated)"
    criterion: str = ""
    decide: str = ""
    details: list[str] = field(default_factory=list)
    #: the "systematics:" line (issue 17; empty without a systematics summary)
    systematics: str = ""
    #: what :mod:`.systematics` re-judges when an axis shifts the numbers: per row (an
    #: estimate or a case) its label, interval and outcome; the band; how rows combine
    #: ("estimates": :func:`combine_estimates`, "all": :func:`combine_all`)
    rows: list[tuple[str, Interval | None, Outcome]] = field(default_factory=list)
    band_range: Band | None = None
    combine: str = "estimates"

    def set(self, out: Outcome) -> Claim:
        """Take the verdict (and what would decide it) from ``out``."""
        self.verdict = out.verdict
        self.decide = out.decide if out.verdict == INCONCLUSIVE else ""
        if out.ours:
            self.ours = out.ours
        return self
