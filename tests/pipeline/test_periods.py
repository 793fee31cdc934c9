"""jamshear.pipeline.periods.run_periods: the periods of a run follow the stated rules
(transient dropped, same measured time above the base omega, more periods when yielding)."""

from __future__ import annotations

import copy

import pytest

from jamshear.pipeline.periods import first_measured, run_periods

BASE = {
    "shear": {
        "omega": 2.0e-3,
        "periods": 3,
        "measure_period": None,
        "same_averaging_time": True,
        "yield_gamma0": 1.0e-2,
        "yield_periods": 5,
    }
}


def cfg(**over):
    c = copy.deepcopy(BASE)
    c["shear"].update(over)
    return c


def test_base_omega_keeps_the_configured_periods_lower_omega_needs_fewer() -> None:
    assert first_measured(BASE) == 2
    assert run_periods(BASE, 1e-4, 2e-3) == 3
    # one period at 1e-4 lasts 10 times the two measured at 2e-3: transient + 1
    assert run_periods(BASE, 1e-4, 1e-4) == 2
    assert run_periods(BASE, 1e-4, 1e-3) == 2  # 1 x 2 pi / 1e-3 = 2 x 2 pi / 2e-3


@pytest.mark.parametrize("omega, want", [(1e-2, 1 + 10), (1e-1, 1 + 100), (3e-3, 1 + 3)])
def test_higher_omega_gets_the_same_measured_time(omega: float, want: int) -> None:
    # 2 measured periods at omega = 2e-3 last 2 x 2 pi / 2e-3; at omega they need
    # ceil(2 omega / 2e-3) periods, plus the dropped first one
    assert run_periods(BASE, 1e-4, omega) == want


def test_switched_off_it_is_the_configured_number() -> None:
    assert run_periods(cfg(same_averaging_time=False), 1e-4, 1e-1) == 3


def test_yielding_amplitudes_get_more_periods() -> None:
    assert run_periods(BASE, 1e-2, 2e-3) == 5
    assert run_periods(BASE, 0.1, 2e-3) == 5
    assert run_periods(BASE, 9.99e-3, 2e-3) == 3
    assert run_periods(cfg(yield_gamma0=None), 0.1, 2e-3) == 3
    assert run_periods(BASE, 0.1, 1e-1) == 101  # the larger of the two rules


def test_an_explicit_first_measured_period_is_kept() -> None:
    c = cfg(periods=4, measure_period=3)
    assert first_measured(c) == 3
    assert run_periods(c, 1e-4, 4e-3) == 2 + 4  # 2 measured at the base -> 4 at 2x omega
