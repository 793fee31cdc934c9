"""The steady-state rule (jamshear.analysis.steady) on per-period moduli with known
behaviour, and the tails' steady values put in place of the 2-period ones."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from jamshear.analysis import steady
from jamshear.analysis.systematics import Sample
from jamshear.errors import JamshearError


def periods(gs, noise=1e-5):
    return [
        {"period": i + 1, "G_storage": g, "G_storage_noise": noise, "G_loss": g / 2,
         "G_loss_noise": noise}
        for i, g in enumerate(gs)
    ]  # fmt: skip


def test_a_constant_modulus_with_plastic_scatter_is_stationary():
    # the mu = 0.01 shoulder measured at the paper's conditions (x = 23, 6 periods):
    # ~10 % scatter from period to period, no trend
    c = steady.classify(periods([0.0251, 0.0345, 0.0361, 0.0317, 0.0338, 0.0280]))
    assert c["status"] == steady.STATIONARY
    assert c["G_2"] == 0.0345 and c["G_steady"] == pytest.approx((0.0338 + 0.0280) / 2)
    assert c["G_A"] == pytest.approx((0.0361 + 0.0317) / 2)
    assert abs(c["rel_drift"]) < steady.REL_TOL
    flat = steady.classify(periods([0.01, 0.02, 0.02, 0.02, 0.02, 0.02]))
    assert flat["status"] == steady.STATIONARY and flat["drift"] == 0.0


def test_a_steady_drift_is_softening_or_stiffening_whatever_its_scatter():
    # G down 15 % a period: windows 3-4 and 5-6 apart by ~28 %
    down = [0.04 * 0.85**k for k in range(6)]
    c = steady.classify(periods(down))
    assert c["status"] == steady.SOFTENING and c["drift"] < 0
    # the first rule's noise (half a window's spread) absorbed such a drift: the
    # state measured at mu = 0.1, phi = 0.8327, gamma0 = 2e-4 (amendment in the module)
    seen = [0.03589, 0.03779, 0.03621, 0.03077, 0.02578, 0.02042]
    c = steady.classify(periods(seen))
    assert c["status"] == steady.SOFTENING
    assert c["status_as_registered"] == steady.STATIONARY
    up = steady.classify(periods([0.02 * 1.15**k for k in range(6)]))
    assert up["status"] == steady.STIFFENING


def test_a_state_that_lost_its_rigidity_is_fluidised():
    # mu = 0.1, gamma0 = dphi at the paper's conditions: 0.0114 ... -0.0002 over 6 periods
    c = steady.classify(periods([0.0114, 0.0101, 0.0059, 0.0038, 0.0024, -0.0002]))
    assert c["status"] == steady.SOFTENING  # G_B = 0.0011 is still 50 x its noise
    gone = steady.classify(periods([0.01, 0.008, 0.004, 0.001, 1e-5, -1e-5], noise=1e-5))
    assert gone["status"] == steady.FLUIDISED


def test_noise_larger_than_the_drift_is_stationary():
    c = steady.classify(periods([1.0, 1.0, 1.0, 1.0, 0.7, 0.7], noise=0.2))
    # drift 0.3, noise of the difference 3 x hypot(0.14, 0.14) = 0.6
    assert c["status"] == steady.STATIONARY
    assert c["tol"] == pytest.approx(3 * math.hypot(0.2 / math.sqrt(2), 0.2 / math.sqrt(2)))


def test_missing_periods_are_one_clear_error():
    with pytest.raises(JamshearError, match=r"periods \[5, 6\] missing"):
        steady.classify(periods([0.01, 0.01, 0.01, 0.01]))


def test_steady_sample_replaces_the_tail_and_drops_fluidised_runs():
    runs = pd.DataFrame(
        {
            "mu": [0.1, 0.1, 0.1], "phi": [0.8332, 0.8332, 0.8327], "seed": [1, 1, 1],
            "gamma0": [1e-4, 1e-3, 1e-3], "omega": [1e-4] * 3,
            "G_storage": [0.05, 0.01, 0.003], "G_storage_noise": [1e-5] * 3,
        }
    )  # fmt: skip
    rows = [
        {"seed": 1, "mu": 0.1, "phi": 0.8332, "gamma0": 0.001, "omega": 0.0001,
         "status": steady.SOFTENING, "G_steady": 0.004, "G_steady_noise": 2e-5},
        {"seed": 1, "mu": 0.1, "phi": 0.8327, "gamma0": 0.001, "omega": 0.0001,
         "status": steady.FLUIDISED, "G_steady": 1e-6, "G_steady_noise": 2e-5},
        {"seed": 2, "mu": 0.1, "phi": 0.8327, "gamma0": 0.001, "omega": 0.0001,
         "status": steady.STATIONARY, "G_steady": 1.0, "G_steady_noise": 2e-5},
    ]  # fmt: skip
    new, counts = steady.steady_sample(Sample("s", runs), rows)
    assert counts == {"replaced": 1, "dropped": 1, "unmatched": 1}
    assert len(new.runs) == 2
    assert list(new.runs["G_storage"]) == [0.05, 0.004]  # the plateau run untouched
    assert list(runs["G_storage"]) == [0.05, 0.01, 0.003]  # the input is not changed
