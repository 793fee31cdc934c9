"""Tests of the intervals over samples: jamshear.analysis.uncertainty.

Coverage is measured on 400 synthetic experiments of k normal samples each (fixed
generator): a 68 % interval must cover the true mean in 60-76 % of them (binomial
sigma of the fraction sqrt(0.68 0.32 / 400) = 0.023, so the band is +- 3.4 sigma).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from jamshear.analysis import uncertainty as u

N_EXP = 400


def _coverage(k: int, method: str) -> float:
    rng = np.random.default_rng(2024 + k)
    hit = 0
    for _ in range(N_EXP):
        x = rng.normal(1.0, 0.3, k)
        if method == "chosen":
            iv = u.samples_interval(float(x.mean()), x)
            lo, hi = iv["low"], iv["high"]
        else:
            lo, hi = u.percentile_bootstrap(x, n_boot=1000, expanded=(method == "expanded"))
        hit += lo <= 1.0 <= hi
    return hit / N_EXP


@pytest.mark.parametrize("k", [3, 5, 10])
def test_chosen_interval_covers(k):
    # k < 8: jackknife-t (exact t interval for a mean); k = 10: expanded bootstrap
    assert 0.60 <= _coverage(k, "chosen") <= 0.76


def test_plain_percentile_bootstrap_undercovers_three_samples():
    # the reason for the choice: the percentile bootstrap of 3 samples is too narrow
    # by sqrt(2/3) and uses z instead of t_2; theory P(|t_2| < 0.81) ~ 0.50
    assert _coverage(3, "plain") < 0.58
    assert 0.60 <= _coverage(10, "expanded") <= 0.76


def test_jackknife_of_mean_is_student_t():
    x = np.array([1.0, 1.4, 0.7])
    iv = u.samples_interval(float(x.mean()), x)
    half = 1.3116 * x.std(ddof=1) / np.sqrt(3)  # t_{2, 0.84} = 1.3116
    assert iv["method"] == "jackknife-seeds" and iv["n_samples"] == 3
    assert iv["high"] - x.mean() == pytest.approx(half, rel=1e-3)
    assert x.mean() - iv["low"] == pytest.approx(half, rel=1e-3)
    assert u.samples_interval(1.0, [1.0]) is None


def test_bootstrap_is_deterministic_and_used_from_eight_samples():
    x = np.random.default_rng(1).normal(size=12)
    a = u.samples_interval(0.0, x)
    b = u.samples_interval(0.0, x)
    assert a == b and a["method"] == "bootstrap-seeds" and a["n_samples"] == 12


def test_resample_intervals_refit_and_take_seeds():
    df = pd.DataFrame({"seed": [1, 1, 2, 2, 3, 3], "y": [1.0, 1.2, 2.0, 2.2, 3.0, 3.2]})
    calls = []

    def refit(ss):
        calls.append(list(ss))
        return {"m": float(u.take_seeds(df, ss)["y"].mean())}

    iv = u.resample_intervals({"m": 2.1}, [1, 2, 3], refit)["m"]
    assert calls == [[2, 3], [1, 3], [1, 2]]
    # leave-one-out means 2.6, 2.1, 1.6: SE_jack = sqrt(2/3 * 0.5) = 0.577
    assert iv["high"] - 2.1 == pytest.approx(1.3116 * np.sqrt(1 / 3), rel=1e-3)
    dup = u.take_seeds(df, [2, 2])
    assert len(dup) == 4 and sorted(dup["seed"]) == [0, 0, 1, 1]


def test_widen_includes_phi_c_shift():
    iv = u.samples_interval(1.0, [0.9, 1.0, 1.1])
    w = u.widen(iv, 0.5, 1.05)
    assert w["low"] == 0.5 and w["high"] == iv["high"]
    assert w["phi_c_shift"] == {"minus": 0.5, "plus": 1.05}
    assert u.widen(None, 0.5, 1.5) is None
    b = u.interval_block(1.0, 0.1, None, 3)
    assert b["interval"] is None and "fewer than 2" in b["reason"]
