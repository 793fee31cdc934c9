"""jamshear.analysis.second_plateau on Eq. 17 data: no second plateau on the E1 form,
one found (and its region left out) where a curve is given one."""

from __future__ import annotations

import numpy as np
from analysis_synthetic import eq17_F, scaling_runs

from jamshear.analysis import second_plateau as sp
from jamshear.analysis import systematics as sy

#: the measurement noise the synthetic runs carry in G_storage_noise (0.3 % of G): the
#: noise Q's error is propagated from, so a flag is a curvature beyond it
NOISE = 0.003


def _bumped(runs, p=0.1, x2=1e4):
    """mu = 0.01, dphi = 1e-3 given a second plateau: G/G_lin = F(x) + p / (1 + (x/x2)^2)
    (F falls through p near x ~ 7 and the second term holds G up to x2: ln G turns
    convex there, an inflection)."""
    out = runs.copy()
    one = np.isclose(out["mu"], 1e-2) & np.isclose(out["phi_offset"], 1e-3)
    g = out.loc[one, "gamma0"].to_numpy()
    x = g / (1e-2 * 1e-3**0.9)
    F = eq17_F(g, 1e-2, 1e-3)
    out.loc[one, "G_storage"] *= (F + p / (1 + (x / x2) ** 2)) / F
    out.loc[one, "G_storage_noise"] = NOISE * out.loc[one, "G_storage"]
    return out, one


def test_the_e1_form_has_no_second_plateau():
    # ln F of Eq. E1 is concave in ln x everywhere (Q = -c^2 F (1 - F) < 0): with
    # noise at the level the runs declare, no curve may be flagged
    runs, st = scaling_runs(n_seeds=3, seed=7, noise=NOISE)
    curves = sp.second_plateau_curves(sy.Sample("clean", runs), st)
    assert len(curves) == 3 * 3 * 6
    assert not np.isfinite(curves["onset"]).any(), curves[np.isfinite(curves["onset"])]
    s = sp.second_plateau_summary(sy.Sample("clean", runs), st)
    assert s["points_left_out"] == 0
    assert s["per_mu"]["0.01"] == {"curves": 18, "with_plateau": 0}


def test_a_second_plateau_is_found_and_its_region_left_out():
    runs, st = scaling_runs(n_seeds=3, seed=7, noise=NOISE)
    bumped, one = _bumped(runs)
    sample = sy.Sample("bumped", bumped)
    curves = sp.second_plateau_curves(sample, st)
    hit = np.isfinite(curves["onset"].to_numpy())
    flagged = curves[hit]
    # every sample's bumped curve, and no other
    assert sorted(flagged["seed"]) == [1, 2, 3]
    assert np.allclose(flagged["mu"], 0.01) and np.allclose(flagged["dphi"], 1e-3)
    assert (flagged["Q_peak"] > 3 * flagged["Q_err"]).all()
    # the region begins past the crossover, before the second plateau's G is reached
    ratio = flagged["onset"] / flagged["gamma_c"]
    assert ((ratio > 1.5) & (ratio < 100)).all(), ratio
    # left out: exactly the bumped curves' points at gamma0 >= onset
    kept = sp.without_second_plateau(sample, curves)
    onset = dict(zip(flagged["seed"], flagged["onset"], strict=True))
    gone = one & (bumped["gamma0"] >= bumped["seed"].map(onset).fillna(np.inf) * (1 - 1e-9))
    assert len(kept.runs) == len(bumped) - int(gone.sum()) and gone.sum() > 0
    s = sp.second_plateau_summary(sample, st)
    assert s["points_left_out"] == int(gone.sum())
    assert s["per_mu"]["0.01"]["with_plateau"] == 3
    assert set(s["exponents"]) == {"E1", "model_free"}
