"""The claim ``appA_gstar_sqrt`` (App. A's open question, Tighe: |G*| ~ omega^(1/2) for
omega tau > dZ^2) on SYNTHETIC omega sweeps with a known answer
(tests/synthetic_moduli.py: ``omega_sweep``).

The sweeps' two seeds have slopes 1/2 +- 0.01 (or 0 +- 0.01) above dZ^2: their interval
over seeds (jackknife-t, 2 samples) is about +- 0.02 wide, well inside the band
1/2 +- GSTAR_SLOPE_TOL = [0.4, 0.6] (or well outside it), so each case has one answer
whatever the interval rule's details; the tolerance itself is the report's
(jamshear.report.verdict: the resolution of the G'' slope, and 1/2 apart from slopes 0
and 1 by four tolerances).
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from jamshear import report
from jamshear.figures.inputs import AnalysisData, figure_config
from jamshear.report.claims_data import claims_omega, fit_power
from jamshear.report.verdict import GSTAR_SLOPE_TOL, TOLERANCES
from synthetic_moduli import omega_sweep

#: the Fig. 10 block the claim falls back on (the default config has no fig18 block)
FIG10 = {"mu": [1.0], "gamma0": [1e-7], "phi_offset": [1e-3, 1e-2]}


def _gstar(ds, config=None):
    config = config if config is not None else {"figures": {"fig10": FIG10}}
    out = claims_omega(ds, AnalysisData(), config)
    assert [c.key for c in out] == ["appA_G_omega", "appA_loss_slope", "appA_gstar_sqrt"]
    return out[-1]


def test_sqrt_above_dz2_and_flat_below_holds():
    c = _gstar(omega_sweep("sqrt", dz=0.03))
    assert c.verdict == report.HOLDS, (c.verdict, c.ours, c.details)
    assert c.where == "App. A (Tighe, beyond the paper)"
    assert c.statement == "|G*| ~ omega^(1/2) for omega tau > dZ^2"
    assert "dphi = 0.001: slope = 0.5 [" in c.ours and "(n_samples = 2)" in c.ours
    # the details name dZ, dZ^2, the omegas used (those > 9e-4) and the phase angle
    line = next(d for d in c.details if d.startswith("phi - phi_c = 0.001: dZ"))
    assert "dZ = 0.03" in line and "dZ^2 = 0.0009" in line
    assert "omegas > dZ^2: 0.001, 0.003162, 0.01" in line and "1e-4" not in line
    assert "at the largest omega (1): 45 deg" in line


def test_slope_uses_only_the_omegas_above_dz2():
    # dZ^2 = 0.01 in the middle of omega = 1e-4 ... 1: a fit over every omega mixes in the
    # flat part (slope ~ 0.2, outside the band); the claim fits the 4 omegas above dZ^2
    ds = omega_sweep("sqrt", dz=0.1)
    one = ds.isel(run=(ds["seed"] == 1) & (ds["phi_offset"] == 1e-3))
    mod = np.hypot(one["G_storage"].values, one["G_loss"].values)
    assert fit_power(one["omega"].values, mod)[0] < 0.5 - 2 * GSTAR_SLOPE_TOL
    c = _gstar(ds)
    slope = float(c.ours.split("slope = ")[1].split(" ")[0])
    assert slope == pytest.approx(0.5, abs=0.005) and c.verdict == report.HOLDS
    assert "omegas > dZ^2: 0.03162, 0.1, 0.3162, 1;" in c.details[0], c.details[0]


def test_flat_modulus_does_not_hold():
    c = _gstar(omega_sweep("flat", dz=0.03))
    assert c.verdict == report.FAILS, (c.verdict, c.ours)


def test_too_few_omegas_above_dz2_is_not_tested():
    # dZ = 0.6: dZ^2 = 0.36, and only omega = 1 lies above it
    c = _gstar(omega_sweep("sqrt", dz=0.6))
    assert c.verdict.startswith(report.NOT_TESTED), c.verdict
    assert "fewer than 2 omegas with omega tau > dZ^2" in c.verdict
    assert "dZ^2 = 0.36" in c.verdict and "largest omega = 1" in c.verdict


def test_one_seed_decides_nothing():
    c = _gstar(omega_sweep("sqrt", dz=0.03, seeds=(1,)))
    assert c.verdict == report.INCONCLUSIVE and "over >= 2 samples" in c.decide


def test_fig18_block_is_the_run_set_when_given():
    # Fig. 10's block points at mu = 1 (flat |G*|), a fig18 block at mu = 0.5 (sqrt)
    flat, sqrt = omega_sweep("flat", mu=1.0), omega_sweep("sqrt", mu=0.5)
    ds = xr.concat([flat, sqrt], dim="run")
    fig18 = {**FIG10, "mu": [0.5]}
    assert _gstar(ds).verdict == report.FAILS
    assert _gstar(ds, {"figures": {"fig10": FIG10, "fig18": fig18}}).verdict == report.HOLDS
    assert figure_config({"figures": {"fig10": FIG10}}, 18)["_run_set"] == 10
    # a loaded config gives every figure an empty runs list: that is no run set of its own
    empty = {"figures": {"fig10": FIG10, "fig18": {"runs": [], "loops": False}}}
    assert figure_config(empty, 18)["mu"] == [1.0]


def test_no_data_is_not_tested():
    assert _gstar(None).verdict == "not tested (no dataset)"
    c = _gstar(omega_sweep("sqrt"), {"figures": {"fig10": {**FIG10, "mu": [0.25]}}})
    assert c.verdict.startswith(report.NOT_TESTED) and "mu = 0.25" in c.verdict


def test_tolerance_is_listed():
    assert GSTAR_SLOPE_TOL == 0.10
    row = next(r for r in TOLERANCES if r[0].startswith("|G*| slope"))
    assert row[1] == "1/2 +- 0.1 over omega tau > dZ^2"


def test_points_below_three_times_their_noise_enter_no_slope():
    """The project's one rule (analysis.frame.reliable): a |G*| within 3x its noise of 0
    is not counted. A sqrt sweep with every point's noise 0.3 of its value (reliable) and
    the largest omega replaced by a noise-dominated outlier (|G*| 100x too small, noise
    0.5 of it: weights comparable with the others') still holds: the outlier is dropped;
    counted, it pulls the slope to -0.28 (checked with the mask removed)."""
    ds = omega_sweep("sqrt", dz=0.1)
    top = ds["omega"].values == ds["omega"].values.max()
    for v in ("G_storage", "G_loss"):
        ds[f"{v}_noise"].values[:] = 0.3 * np.abs(ds[v].values)
        ds[v].values[top] *= 1e-2
        ds[f"{v}_noise"].values[top] = 0.5 * np.abs(ds[v].values[top])
    c = _gstar(ds)
    assert c.verdict == report.HOLDS, (c.verdict, c.ours)
    slope = float(c.ours.split("slope = ")[1].split(" ")[0])
    assert slope == pytest.approx(0.5, abs=0.005)
