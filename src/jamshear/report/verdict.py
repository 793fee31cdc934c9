"""Claims and verdicts: the :class:`Claim` record, the comparison rule, shared helpers.

A number with an error bar **holds** if |ours - paper| <= 2 sigma_c,
sigma_c = sqrt(sigma_ours^2 + sigma_paper^2) (:func:`compare_value`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from jamshear import paper
from jamshear.analysis import fit_power_law, g_lin
from jamshear.figures.select import aggregate, val

HOLDS = "holds"
FAILS = "does not hold"
N_SIGMA = 2.0

#: App. A statements: omega range where G is flat, tolerance on the G'' slope
OMEGA_FLAT_MAX = 1e-2
OMEGA_FLAT_RTOL = 0.10
LOSS_SLOPE_TOL = 0.10
#: qualitative "almost identical" tolerance (Abstract, nonlinear regime)
NONLINEAR_RTOL = 0.20
#: a gamma0 counts as nonlinear where G has dropped to this fraction of G_lin
NONLINEAR_DROP = 0.5
#: factor within which the Fig. 14 crossing must agree
CROSSING_FACTOR = 2.0


def first(v: Any) -> Any:
    """The first element of a list (None if empty), or ``v`` itself."""
    if isinstance(v, (list, tuple)):
        return v[0] if v else None
    return v


def not_tested(reason: str) -> str:
    """The verdict of a claim whose inputs are absent."""
    return f"not tested ({reason})"


@dataclass
class Claim:
    """One claim of the paper compared with our numbers."""

    key: str
    where: str
    statement: str
    paper: str
    ours: str = "-"
    verdict: str = "not tested (not evaluated)"
    criterion: str = ""
    details: list[str] = field(default_factory=list)


# --------------------------------------------------------------------------- comparisons


def compare_value(
    ours: float, ours_err: float, paper: float, paper_err: float, n_sigma: float = N_SIGMA
) -> tuple[str, float]:
    """Verdict for a number with errors: holds if |ours - paper| <= n_sigma * sigma_c.

    Returns (verdict, distance in units of sigma_c). A NaN ``ours`` is "not tested";
    so is a value whose own error is larger than the value (or than the paper's
    value): such a fit did not constrain the parameter, and agreeing "within 2 sigma"
    would be vacuous. Other NaN errors count as 0; with sigma_c = 0 only exact
    equality holds.
    """
    if ours is None or not math.isfinite(ours):
        return not_tested("no value in the analysis output"), math.nan
    if ours_err is not None and math.isfinite(ours_err) and ours_err > max(abs(ours), abs(paper)):
        return not_tested(f"the fit does not constrain it (stderr {ours_err:.2g})"), math.nan
    oe = ours_err if ours_err is not None and math.isfinite(ours_err) else 0.0
    pe = paper_err if paper_err is not None and math.isfinite(paper_err) else 0.0
    sc = math.hypot(oe, pe)
    d = abs(ours - paper)
    if sc == 0:
        return (HOLDS if d == 0 else FAILS), (0.0 if d == 0 else math.inf)
    z = d / sc
    return (HOLDS if z <= n_sigma else FAILS), z


def pm(v: float, e: float, digits: int = 3) -> str:
    """``v ± e`` (``n/a`` for a missing value, ``v`` alone for a missing error)."""
    if v is None or not math.isfinite(v):
        return "n/a"
    if e is None or not math.isfinite(e):
        return f"{v:.{digits}g}"
    return f"{v:.{digits}g} ± {e:.2g}"


def paper_number(exps: dict, name: str) -> tuple[float, float]:
    """(value, stderr) of the paper: exponents.json's "paper" block, else :mod:`jamshear.paper`."""
    blk = (exps.get("scaling") or {}).get("paper") or {}
    if name == "a":
        blk = {"a": (exps.get("a") or {}).get("paper")}
    v, e = val(blk.get(name))
    if math.isfinite(v):
        return v, e
    return paper.value(name), paper.stderr(name)


def fit_power(x: Any, y: Any, sigma: Any = None) -> tuple[float, float]:
    """Exponent of y = A x^s (:func:`jamshear.analysis.fit_power_law`); NaN if not fittable."""
    try:
        r = fit_power_law(np.asarray(x, dtype=float), np.asarray(y, dtype=float), sigma)
        return float(r["value"]), float(r["stderr"])
    except Exception:  # too few or degenerate points: the claim is then "not tested"
        return math.nan, math.nan


def g_lin_curve(sub: Any, st: dict) -> tuple[float, float]:
    """G_lin of one G(gamma0) curve (mean over seeds) with :func:`jamshear.analysis.g_lin`."""
    s = aggregate(sub, "gamma0")
    if s.x.size == 0:
        return math.nan, math.nan
    return g_lin(
        s.x,
        s.y,
        s.noise,
        noise_factor=st["noise_factor"],
        rtol=st["glin_rtol"],
        max_gamma0=st["glin_max_gamma0"],
    )
