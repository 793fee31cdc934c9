"""jamshear.analysis.tails on Eq. 17 data: one F for every mu, or tails that differ."""

from __future__ import annotations

import math

import pandas as pd
import pytest
from analysis_synthetic import A1, B1, scaling_runs

from jamshear.analysis import systematics as sy
from jamshear.analysis import tails


def test_tail_c_per_mu_and_what_a_mu_dependent_tail_does_to_e1_b1():
    # Eq. 17 data with one F: each mu's own model-free tail finds the generating c
    # (mu = 1e-3 and 1e-2 have >= 10 tail points per sample on this grid; mu = 0.1 has
    # 1-2 and is not asserted)
    runs, st = scaling_runs(n_seeds=4, seed=7)
    per = tails.tail_c_per_mu(sy.Sample("clean", runs), st)
    for mu in ("0.001", "0.01"):
        assert per[mu]["value"] == pytest.approx(A1, abs=0.03), per[mu]
        assert per[mu]["n_samples"] == 4 and per[mu]["low"] <= per[mu]["high"]
    # mu = 0.01 with a steeper tail (A1 = 1.5, A0 kept): its own c says so,
    # the other mu keep theirs; no b1 collapses two tail slopes, and the E1 fit bends b1
    # (0.85 here) while the model-free b1, set by the crossovers gamma_c alone, stays
    # at 1: the signature of a mu-dependent tail in E1 - model-free
    steep, _ = scaling_runs(n_seeds=4, seed=7, a1=1.5)
    mixed = pd.concat([runs[runs["mu"] != 0.01], steep[steep["mu"] == 0.01]], ignore_index=True)
    per = tails.tail_c_per_mu(sy.Sample("mixed", mixed), st)
    assert per["0.01"]["value"] == pytest.approx(1.5, abs=0.03)
    assert per["0.001"]["value"] == pytest.approx(A1, abs=0.03)
    est = sy.estimates(sy.Sample("mixed", mixed), st)
    assert est["model_free.b1"] == pytest.approx(B1, abs=0.02)
    assert B1 - est["E1.b1"] > 0.1


def test_tail_collapse_finds_one_tail_on_one_F_and_two_where_they_differ():
    # Eq. 17 data with one F: on the x range both mu cover, mu = 0.01's tail has
    # mu = 0.001's slope and height (the line ln(1/F - 1) = c ln x is exact for the E1
    # form, so only the 2 % noise and gamma_c's interpolation move them: 0.05 in c,
    # 5 % in F over 4 samples)
    runs, st = scaling_runs(n_seeds=4, seed=7)
    pairs = {p["mu_high"]: p for p in tails.tail_collapse(sy.Sample("clean", runs), st)}
    one = pairs[0.01]
    assert one["mu_low"] == 0.001 and one["x_window"][0] == st["scaling_tail_x_min"]
    assert one["x_window"][0] < one["x_ref"] < one["x_window"][1]
    assert min(one["n_points"].values()) >= 3
    assert one["c_low"]["value"] == pytest.approx(A1, abs=0.05)
    assert abs(one["c_diff"]["value"]) < 0.05 and one["c_diff"]["n_samples"] == 4
    assert one["F_ratio"]["value"] == pytest.approx(1.0, abs=0.05)
    assert one["F_ratio"]["low"] <= one["F_ratio"]["value"] <= one["F_ratio"]["high"]
    # mu = 0.01 with a steeper tail (A1 = 1.5): on gamma0 / gamma_c its F is
    # 1 / (1 + x^1.5) against 1 / (1 + x^1.13), so c_diff = +0.37 and F lower by
    # (1 + x^1.13) / (1 + x^1.5) at x_ref, each interval clear of "one F"
    steep, _ = scaling_runs(n_seeds=4, seed=7, a1=1.5)
    mixed = pd.concat([runs[runs["mu"] != 0.01], steep[steep["mu"] == 0.01]], ignore_index=True)
    two = {p["mu_high"]: p for p in tails.tail_collapse(sy.Sample("mixed", mixed), st)}[0.01]
    assert two["c_diff"]["value"] == pytest.approx(1.5 - A1, abs=0.05)
    assert two["c_diff"]["low"] > 0.2
    xr = two["x_ref"]
    expect = (1 + xr**A1) / (1 + xr**1.5)
    assert math.log(two["F_ratio"]["value"]) == pytest.approx(math.log(expect), abs=0.1)
    assert two["F_ratio"]["high"] < 1.0
    # each sample alone says the same: ratio 1 on one F, the steeper tail's in every sample
    assert sorted(one["per_sample"]) == ["1", "2", "3", "4"]
    for v in one["per_sample"].values():
        assert v["F_ratio"] == pytest.approx(1.0, abs=0.1) and abs(v["c_diff"]) < 0.1
    for v in two["per_sample"].values():
        assert math.log(v["F_ratio"]) == pytest.approx(math.log(expect), abs=0.15)
    # one mu only: nothing to compare
    assert tails.tail_collapse(sy.Sample("one", runs[runs["mu"] == 0.01]), st) == []


def test_scaling_by_level_is_flat_on_one_F_and_moves_where_the_tails_differ():
    # one F: every crossing gamma_F = x_F mu^b1 dphi^b2, so b1, b2 are the generating
    # ones at every level (the 1-2-5 gamma0 grid's log-linear interpolation and 2 %
    # noise: 0.03), and at 1/2 they are the model-free estimate's
    from analysis_synthetic import B2

    runs, st = scaling_runs(n_seeds=4, seed=7)
    clean = sy.Sample("clean", runs)
    rows = tails.scaling_by_level(clean, st, (0.5, 0.3, 0.1))
    assert [r["level"] for r in rows] == [0.5, 0.3, 0.1]
    for r in rows:
        assert r["b1"]["value"] == pytest.approx(B1, abs=0.03), r
        assert r["b2"]["value"] == pytest.approx(B2, abs=0.03), r
        assert r["n_curves"] >= 40 and r["b1"]["n_samples"] == 4
        assert abs(r["b1_shift"]["value"]) < 0.03
    est = sy.estimates(clean, st)
    assert rows[0]["b1"]["value"] == pytest.approx(est["model_free.b1"], abs=1e-12)
    # mu = 0.1 with a steeper branch past the same crossover (A1 = 1.5 with A0 = -1.5:
    # F = 1/2 at the same x). Its crossings of F = 0.3 and 0.1 come at x 4.8 and 11.8
    # instead of 5.8 and 19.0, ln gamma_F lower by 0.185 and 0.476; a least-squares slope
    # over three mu a decade apart moves by that / (2 ln 10) for the largest: b1 = 1 at
    # 1/2, 0.96 at 0.3, 0.90 at 0.1 (0.02: the grid's interpolation and the noise)
    steep, _ = scaling_runs(n_seeds=4, seed=7, a0=-1.5, a1=1.5)
    mixed = pd.concat([runs[runs["mu"] != 0.1], steep[steep["mu"] == 0.1]], ignore_index=True)
    moved = tails.scaling_by_level(sy.Sample("mixed", mixed), st, (0.5, 0.3, 0.1))
    b1 = [r["b1"]["value"] for r in moved]
    assert b1 == pytest.approx([B1, B1 - 0.185 / 4.605, B1 - 0.476 / 4.605], abs=0.02)
    assert moved[2]["b1"]["high"] < B1 - 0.05  # beyond the samples' spread
    # and paired against the crossover's b1 of the same replicates
    assert moved[2]["b1_shift"]["value"] == pytest.approx(b1[2] - b1[0], abs=1e-12)
    assert moved[2]["b1_shift"]["high"] < -0.05
    # each sample alone: flat on one F, and the steeper branch's shift in every sample
    for r in rows[1:]:
        assert sorted(r["b1_shift_per_sample"]) == ["1", "2", "3", "4"]
        assert all(abs(v) < 0.05 for v in r["b1_shift_per_sample"].values()), r
    each = moved[2]["b1_shift_per_sample"].values()
    assert all(v == pytest.approx(-0.476 / 4.605, abs=0.03) for v in each), each


def test_collapse_by_window_holds_on_one_F_and_finds_where_a_steeper_tail_parts():
    # one F: every window's ratio is 1 within the band the collapse claim fixes (the E1
    # form's ln(1/F - 1) is linear in ln x, so the 2 % noise and gamma_c's interpolation
    # alone move it: 5 % here), and the claim holds on every window the grid covers
    from jamshear.report.claims_collapse import BAND, claim_collapse_of_rows, collapse_range

    runs, st = scaling_runs(n_seeds=4, seed=7)
    rows = tails.collapse_by_window(sy.Sample("clean", runs), st)
    assert {tuple(r["window"]) for r in rows} == set(tails.COLLAPSE_WINDOWS)
    tested = [r for r in rows if r["F_ratio"]["value"] is not None]
    assert len(tested) >= 6
    for r in tested:
        assert r["F_ratio"]["value"] == pytest.approx(1.0, abs=0.05), r
        if min(r["n_points"].values()) >= 10:  # mu = 0.1 has 4 points at x = 10-30
            assert BAND.low < r["F_ratio"]["low"] and r["F_ratio"]["high"] < BAND.high, r
    c = claim_collapse_of_rows(rows)
    assert c.verdict == "inconclusive at this resolution", c.verdict  # that sparse window
    assert collapse_range(rows)[0] == tails.COLLAPSE_WINDOWS[0][0]
    # mu = 0.01 with a steeper tail past the same crossover (A1 = 1.5, A0 = -1.5: F = 1/2
    # at the same x): at and below x = 1 the windows still hold; at x = 10-30 the
    # ratio is (1 + x^1.13) / (1 + x^1.5) at the window's middle (0.31), so the claim
    # does not hold and says where it holds
    steep, _ = scaling_runs(n_seeds=4, seed=7, a0=-1.5, a1=1.5)
    mixed = pd.concat([runs[runs["mu"] != 0.01], steep[steep["mu"] == 0.01]], ignore_index=True)
    rows = tails.collapse_by_window(sy.Sample("mixed", mixed), st)
    by = {(r["mu_high"], tuple(r["window"])): r for r in rows}
    far = by[(0.01, (10.0, 30.0))]["F_ratio"]
    xr = math.sqrt(300.0)
    assert math.log(far["value"]) == pytest.approx(math.log((1 + xr**A1) / (1 + xr**1.5)), abs=0.1)
    assert far["high"] < BAND.low
    near = by[(0.01, (0.3, 1.0))]["F_ratio"]
    assert near["value"] == pytest.approx(1.0, abs=0.1)
    c = claim_collapse_of_rows(rows)
    assert c.verdict == "does not hold"
    lo, hi = collapse_range(rows)
    assert lo == 0.3 and hi <= 3.0
    assert "holds on x = 0.3-" in c.ours
    # one mu: nothing to compare, not tested
    assert tails.collapse_by_window(sy.Sample("one", runs[runs["mu"] == 0.01]), st) == []
    assert claim_collapse_of_rows([]).verdict.startswith("not tested")
