"""Whether a run's storage modulus is stationary, and the tails at steady state.

The paper measures every run over 2 periods (the second measured). Past the crossover
(x = gamma0 / gamma_c >= 3) a state can still be changing then: at the paper's
conditions one mu = 0.1 tail point lost its rigidity period after period over 6
periods. The tail study remakes every such run with :data:`CAP_PERIODS` periods
(periods 1-2 bit for bit the 2-period run's) and judges each one by one rule, fixed
before any of those runs was made:

* **windows**: A = periods 3-4, B = periods 5-6 (period 1 is the loading transient,
  period 2 the paper's measurement);
* **fluidised**: G_B <= :data:`NOISE_K` x its noise (no rigidity left, whatever the
  drift);
* **stationary**: |G_B - G_A| <= max(:data:`REL_TOL` x |G_A + G_B| / 2,
  :data:`NOISE_K` x the difference's noise); else **softening** (G_B < G_A) or
  **stiffening**.

The noise of a window mean is the block estimate of its periods (sqrt(n_1^2 + n_2^2)
/ 2); the period-to-period scatter that plastic events add is what REL_TOL allows.
REL_TOL = 0.15: at mu = 0.01 the tail's G scatters by ~10 % from period to period over
6 periods (two checks at the paper's conditions), so a two-period mean scatters by ~7 %
and a difference of two by ~10 %; 0.15 passes such a state and fails a drift of a factor
1.2 over two periods. The effect it is to judge (the two mu's tails apart by a factor
~4) is far larger.

**One amendment, made after 2 of the first 13 runs had finished and said before any
other was read**: the rule as first committed took the noise of a window mean as the
larger of the block estimate and half the difference of its two periods. A state that
softens steadily has that half-difference of the size of the drift itself, so the test
could not see a monotonic drift (mu = 0.1, phi = 0.8327, gamma0 = 2e-4: G = 0.0362,
0.0308, 0.0258, 0.0204 over periods 3-6, "stationary" by it). :func:`classify` reports
the first rule's status as well (``status_as_registered``), for every run.

The steady G of a run is G_B, whatever its status (a drifting run's G_B is the latest
value the cap allows, and it is flagged); a fluidised run has no finite log G/G_lin and
leaves the log-log collapse (it is counted). :func:`steady_sample` puts those values in
place of the 2-period ones, so that every estimator runs unchanged on the same runs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from jamshear.errors import JamshearError

__all__ = [
    "CAP_PERIODS",
    "FLUIDISED",
    "KEY_COLUMNS",
    "NOISE_K",
    "REL_TOL",
    "SOFTENING",
    "STATIONARY",
    "STIFFENING",
    "STATUSES",
    "WINDOW_A",
    "WINDOW_B",
    "X_MIN",
    "classify",
    "steady_sample",
]

#: periods of a tail run (the protocol tag _p6m2: periods 2-6 measured)
CAP_PERIODS = 6
#: the two windows whose means are compared
WINDOW_A = (3, 4)
WINDOW_B = (5, 6)
#: relative tolerance of the drift between the windows
REL_TOL = 0.15
#: noise multiple of the drift test and of the fluidised test
NOISE_K = 3.0
#: the runs remade: x = gamma0 / gamma_c(curve) at least this (the tail, where the two
#: mu part at the paper's conditions)
X_MIN = 3.0
STATIONARY, SOFTENING, STIFFENING, FLUIDISED = "stationary", "softening", "stiffening", "fluidised"
STATUSES = (STATIONARY, SOFTENING, STIFFENING, FLUIDISED)
#: the columns that name one run in a runs frame
KEY_COLUMNS = ("seed", "mu", "phi", "gamma0", "omega")


def _window(
    g: Mapping[int, float], n: Mapping[int, float], w: Sequence[int], spread: bool = False
) -> tuple[float, float]:
    """Mean of the window's G and its noise: the block estimate (with ``spread``, the
    first rule's: the larger of it and half the window's spread)."""
    vals = [g[p] for p in w]
    mean = sum(vals) / len(vals)
    block = math.sqrt(sum(n[p] ** 2 for p in w)) / len(w)
    return mean, max(block, (max(vals) - min(vals)) / 2.0) if spread else block


def _status(
    g: Mapping[int, float], n: Mapping[int, float], spread: bool
) -> tuple[str, float, float, float, float, float]:
    """The rule's status and tolerance, and the windows' means and noise (``spread``:
    the first rule's noise)."""
    ga, sa = _window(g, n, WINDOW_A, spread)
    gb, sb = _window(g, n, WINDOW_B, spread)
    drift = gb - ga
    tol = max(REL_TOL * abs(ga + gb) / 2.0, NOISE_K * math.hypot(sa, sb))
    if gb <= NOISE_K * sb:
        status = FLUIDISED
    elif abs(drift) <= tol:
        status = STATIONARY
    else:
        status = SOFTENING if drift < 0 else STIFFENING
    return status, tol, ga, sa, gb, sb


def classify(periods: Sequence[Mapping[str, Any]], key: str = "G_storage") -> dict[str, Any]:
    """The rule on one run's per-period moduli (``periods``: the ``periods`` list of a
    ``jamshear shear --moduli-out`` JSON, each with ``period``, ``key`` and
    ``key + "_noise"``). Returns ``status`` (one of :data:`STATUSES`; and
    ``status_as_registered``, the first rule's), ``G_2`` (the
    paper's measurement), ``G_A``, ``G_B`` (= ``G_steady``), their noise, ``drift`` (G_B -
    G_A), ``tol`` and ``rel_drift``. Raises :class:`JamshearError` where a period of
    1..:data:`CAP_PERIODS` is missing."""
    g = {int(p["period"]): float(p[key]) for p in periods}
    n = {int(p["period"]): float(p.get(f"{key}_noise", 0.0)) for p in periods}
    missing = [p for p in range(1, CAP_PERIODS + 1) if p not in g]
    if missing:
        raise JamshearError(
            f"periods {missing} missing: the steady-state rule needs periods 1..{CAP_PERIODS}"
        )
    status, tol, ga, sa, gb, sb = _status(g, n, spread=False)
    drift = gb - ga
    mid = (ga + gb) / 2.0
    return {
        "status": status,
        "status_as_registered": _status(g, n, spread=True)[0],
        "G_2": g[2],
        "G_A": ga,
        "G_A_noise": sa,
        "G_B": gb,
        "G_B_noise": sb,
        "G_steady": gb,
        "G_steady_noise": sb,
        "drift": drift,
        "tol": tol,
        "rel_drift": drift / mid if mid != 0 else math.nan,
    }


def steady_sample(sample: Any, rows: Sequence[Mapping[str, Any]]) -> tuple[Any, dict[str, int]]:
    """``sample`` (a :class:`jamshear.analysis.systematics.Sample`) with the steady G of
    each run in ``rows`` (``KEY_COLUMNS``, ``status``, ``G_steady``, ``G_steady_noise``)
    in place of its 2-period G, fluidised runs left out. Returns the new sample and the
    counts (``replaced``, ``dropped``, ``unmatched``: rows naming no run of the sample).
    A run not in ``rows`` keeps its 2-period value."""
    from jamshear.analysis.systematics import Sample

    runs = sample.runs.copy()
    keys = list(KEY_COLUMNS)
    index = {tuple(_norm(k, r[k]) for k in keys): i for i, r in runs[keys].iterrows()}
    drop, counts = [], {"replaced": 0, "dropped": 0, "unmatched": 0}
    for r in rows:
        i = index.get(tuple(_norm(k, r[k]) for k in keys))
        if i is None:
            counts["unmatched"] += 1
        elif r["status"] == FLUIDISED:
            drop.append(i)
            counts["dropped"] += 1
        else:
            runs.loc[i, "G_storage"] = float(r["G_steady"])
            runs.loc[i, "G_storage_noise"] = float(r["G_steady_noise"])
            counts["replaced"] += 1
    runs = runs.drop(index=drop).reset_index(drop=True)
    return Sample(f"{sample.name} (steady tails)", runs, sample.pc, sample.n), counts


def _norm(k: str, v: Any) -> Any:
    """A key value comparable across a runs frame and a JSON row (floats to 12 digits)."""
    return int(v) if k == "seed" else float(f"{float(v):.12g}")
