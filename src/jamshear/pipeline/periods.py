"""How many periods each shear run gets, and which are measured (issue 10, item 7).

Measured on one default-run state (N = 1000, seed 1, mu = 1e-3, phi = 0.87,
omega = 2e-3, 8 periods; docs/periods.md):

* period 1 is the loading transient (G off by up to 100 % at gamma0 = 1e-6): it is
  dropped (``shear.measure_period``: null = from period 2 on);
* periods 2+ agree to ~1 % up to gamma0 = 1e-2, but at gamma0 = 0.1 (yielding) G jumps
  by +-30 % from period to period, so there one period is one noisy sample: at gamma0
  >= ``shear.yield_gamma0`` a run gets at least ``shear.yield_periods`` periods, whose
  mean and spread are the measurement;
* at omega above the base ``shear.omega`` a period is shorter, so the run gets more of
  them (``shear.same_averaging_time``): the measured time is at least that of a run at
  the base omega, and the noise of G is comparable across the omega sweep (two periods
  of 63 tau at omega = 0.1 gave G = 12 where the base omega gives 0.3); below it a
  period is longer, and fewer (at least one measured) give that time.

Every consumer (the shear rule, the cost model, the sweep's docs) asks :func:`run_periods`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from jamshear.engine.moduli import default_measure_period


def first_measured(cfg: Mapping[str, Any]) -> int:
    """The first measured period of every run (``shear.measure_period`` or the default)."""
    sh = cfg["shear"]
    mp = sh.get("measure_period")
    return int(mp) if mp is not None else default_measure_period(int(sh["periods"]))


def run_periods(cfg: Mapping[str, Any], gamma0: float, omega: float) -> int:
    """Periods of the shear run at (gamma0, omega): ``shear.periods`` at the base omega,
    more at a higher omega and fewer at a lower one (the same measured time, at least
    one measured period), at least ``shear.yield_periods`` at a yielding amplitude."""
    sh = cfg["shear"]
    periods = int(sh["periods"])
    first = first_measured(cfg)
    measured = periods - first + 1
    base = float(sh["omega"])
    if sh.get("same_averaging_time", True):
        # the measured time M 2 pi / omega at least that at the base omega: more periods
        # above it, fewer (at least one) below it
        measured = max(1, math.ceil(measured * omega / base - 1e-9))
    total = first - 1 + measured
    yield_g = sh.get("yield_gamma0")
    if yield_g is not None and gamma0 >= float(yield_g) * (1 - 1e-9):
        total = max(total, int(sh.get("yield_periods", periods)))
    return total
