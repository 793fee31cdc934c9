"""The verdict rule on SYNTHETIC intervals (INTERFACE10.md format) and per-claim minima.

Every number here is made up to sit clearly inside, outside or across a band; the bands
are the report's own (paper value +- max(2 stderr, tolerance)), so a change of a
tolerance that flips one of these cases is a change of the rule and must be deliberate.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from jamshear.figures.inputs import AnalysisData
from jamshear.report import FAILS, HOLDS, INCONCLUSIVE, claims, judge_entry
from jamshear.report.claims import claim_a, claim_eq22, claims_crossing, claims_scaling
from jamshear.report.claims_phi_c import claim_discontinuity, jump_outcome
from jamshear.report.verdict import (
    EXPONENT_TOL,
    Band,
    Interval,
    Outcome,
    band_value,
    combine_all,
    combine_estimates,
    judge,
)


def block(v, lo=None, hi=None, n=3, stderr=0.01, shift=None):
    """An exponents.json number in the INTERFACE10.md format (interval None if lo is None)."""
    iv = None
    if lo is not None:
        iv = {
            "low": lo,
            "high": hi,
            "level": 0.68,
            "method": "jackknife-seeds",
            "n_samples": n,
            "phi_c_shift": shift,
        }
    return {"value": v, "stderr": stderr, "interval": iv, "n_points": 40, "reason": None}


B1 = band_value("b1", EXPONENT_TOL)  # [0.95, 1.05]


def test_band_is_paper_value_plus_tolerance():
    assert B1.low == pytest.approx(0.95) and B1.high == pytest.approx(1.05)
    # a: paper 0.52 +- 0.1 -> 2 x stderr = 0.2 wins over the tolerance 0.1
    ba = band_value("a", 0.1)
    assert ba.low == pytest.approx(0.32) and ba.high == pytest.approx(0.72)


def test_four_verdicts():
    assert judge_entry(block(1.0, 0.98, 1.02), B1).verdict == HOLDS  # inside
    assert judge_entry(block(1.2, 1.15, 1.25), B1).verdict == FAILS  # disjoint
    o = judge_entry(block(1.04, 0.98, 1.10), B1)  # across the edge 1.05
    assert o.verdict == INCONCLUSIVE
    assert "half-width <= 0.01 (now 0.06)" in o.decide
    # missing: no value / no interval and no error
    assert judge_entry(None, B1).verdict.startswith("not tested")
    assert judge_entry({"value": None, "reason": "fit failed"}, B1).verdict == (
        "not tested (fit failed)"
    )
    o = judge_entry({"value": 1.0, "stderr": None, "interval": None}, B1)
    assert o.verdict == "not tested (no interval over samples)"


def test_fit_stderr_or_one_sample_never_decides():
    # today's exponents.json: value and fit stderr, no interval -> inconclusive, never holds
    o = judge_entry({"value": 1.0, "stderr": 0.01}, B1)
    assert o.verdict == INCONCLUSIVE and "over >= 2 samples" in o.decide
    assert "would hold" in o.decide
    o = judge_entry({"value": 1.21, "stderr": 0.04}, B1)
    assert o.verdict == INCONCLUSIVE and "would not hold" in o.decide
    # an interval over one sample: same
    assert judge_entry(block(1.0, 0.99, 1.01, n=1), B1).verdict == INCONCLUSIVE
    # and it is never printed as an interval over samples (a bare value was shown as
    # "1.57 [1.57, 1.57] (n_samples = 1)")
    assert Interval(1.57, 1.57, 1.57, 1, "run noise").text() == (
        "1.57 (no error estimate) (one sample, run noise)"
    )
    assert Interval(1.0, 0.9, 1.1, 1).text() == "1 ± 0.1 (one sample)"
    assert Interval(1.0, 0.9, 1.1, 2).text() == "1 [0.9, 1.1] (n_samples = 2)"


def test_phi_c_shift_widens_the_interval():
    # inside on the seeds alone, but the refit at phi_c + err leaves the band
    o = judge_entry(block(1.0, 0.98, 1.02, shift={"minus": 0.99, "plus": 1.08}), B1)
    assert o.verdict == INCONCLUSIVE
    assert "[0.98, 1.08]" in o.ours


def test_one_sided_band_and_edge():
    pos = Band(0.0, math.inf)
    assert judge(Interval(0.3, 0.2, 0.4, 3), pos).verdict == HOLDS
    assert judge(Interval(-0.3, -0.4, -0.2, 3), pos).verdict == FAILS
    o = judge(Interval(0.1, -0.1, 0.3, 3), pos)
    assert o.verdict == INCONCLUSIVE and "<= 0.1 (now 0.2)" in o.decide


def test_combination_rules():
    h, f, i = Outcome(HOLDS), Outcome(FAILS), Outcome(INCONCLUSIVE, "x")
    nt = Outcome("not tested (absent)")
    assert combine_all([h, h, nt]).verdict == HOLDS
    assert combine_all([h, f]).verdict == FAILS  # one counterexample refutes "for every"
    assert combine_all([h, i]).verdict == INCONCLUSIVE
    assert combine_all([nt]).verdict.startswith("not tested")
    # two estimates of one number: decided only where they agree
    assert combine_estimates([h, f]).verdict == INCONCLUSIVE
    assert combine_estimates([h, nt]).verdict == HOLDS
    assert combine_estimates([f, f]).verdict == FAILS


def test_one_claim_per_statement():
    """c and A1 are one number: one claim; A0 is a detail, not a claim."""
    exps = {
        "scaling": {
            "b1": block(1.0, 0.98, 1.02),
            "b2": block(0.9, 0.88, 0.92),
            "c": block(1.13, 1.11, 1.15),
            "A1": block(1.13, 1.11, 1.15),
            "A0": block(-1.1, -1.3, -0.9),
        },
        "scaling_model_free": {
            "b1": block(1.01, 0.97, 1.04),
            "b2": block(1.2, 1.1, 1.3),  # disagrees with the E1 row
            "c": block(1.12, 1.09, 1.16),
        },
    }
    cl = claims_scaling(exps)
    assert [c.key for c in cl] == ["scaling_b1", "scaling_b2", "scaling_c"]
    by = {c.key: c for c in cl}
    assert by["scaling_b1"].verdict == HOLDS
    assert by["scaling_b2"].verdict == INCONCLUSIVE  # E1 holds, model-free does not
    assert by["scaling_c"].verdict == HOLDS
    assert any("A0" in d for d in by["scaling_c"].details)
    # the whole list: no separate A0 / A1 claim and no key twice
    keys = [c.key for c in claims(None, None, {})]
    assert len(keys) == len(set(keys))
    assert not any(k.endswith(("A0", "A1")) for k in keys)


def test_not_tested_for_too_few_points():
    one_mu = {"a": {"per_mu": {"0.01": block(0.5, 0.4, 0.6)}, "overall": block(0.5, 0.4, 0.6)}}
    assert claim_a(one_mu).verdict.startswith("not tested")
    two_mu = {"a": {"per_mu": {"0.01": block(0.5), "0.1": block(0.52)}}}
    two_mu["a"]["overall"] = block(0.51, 0.45, 0.57)
    assert claim_a(two_mu).verdict == HOLDS
    two_mu["a"]["per_mu"]["0.1"]["n_points"] = 3  # Eq. 24 has 3 parameters: 0 dof
    assert claim_a(two_mu).verdict.startswith("not tested")

    def eq22(mus):  # G0 = 0.3 (Z0 - 3) exactly, small intervals
        z = {str(m): 3.2 + 0.2 * i for i, m in enumerate(mus)}
        return {
            "G0": {
                k: block(0.3 * (v - 3), 0.3 * (v - 3) - 0.003, 0.3 * (v - 3) + 0.003)
                for k, v in z.items()
            },
            "Z0": {k: block(v, v - 0.005, v + 0.005) for k, v in z.items()},
        }

    three = claim_eq22(eq22([0.01, 0.1, 1.0]))  # 1 degree of freedom: not enough
    assert three.verdict.startswith("not tested") and "need >= 4" in three.verdict
    four = claim_eq22(eq22([0.01, 0.05, 0.1, 1.0]))
    assert four.verdict == HOLDS, four
    off = eq22([0.01, 0.05, 0.1, 1.0])
    for k in off["Z0"]:  # the same line shifted by 0.5 in Z0: reaches 0 at Z* = 3.5
        v = off["Z0"][k]["value"] + 0.5
        off["Z0"][k] = block(v, v - 0.005, v + 0.005)
    assert claim_eq22(off).verdict == FAILS


def test_crossing_needs_q_peak_errors_below_the_values():
    def exps(q_err):
        q = {"0.001": 0.3, "0.004": 0.05, "0.01": -0.04, "0.03": -0.2}
        return {
            "Q_peak": {"0.87": {m: block(v, v - q_err, v + q_err) for m, v in q.items()}},
            "crossing_mu": {"0.87": block(0.007, 0.006, 0.0085)},
            "paper": {"crossing_mu": {"0.87": 0.009}},
        }

    (good,) = claims_crossing(exps(0.01))
    assert good.verdict == HOLDS, good
    (noisy,) = claims_crossing(exps(0.1))  # Q errors ~0.1 larger than Q near mu*
    assert noisy.verdict == INCONCLUSIVE and "Q_peak errors" in noisy.decide


def test_an_unbracketed_crossing_says_why():
    # the default run of issue 31 at phi = 0.845: mu* = 0.0086 between 0.007 and 0.01
    # (both Q_peak intervals exclude 0), no mu* interval (two mu of one sample below),
    # and Q_peak intervals containing 0 at 1e-3 and 4e-3: where Q_peak first changes
    # sign is open -- inconclusive, not "no interval over samples"
    q = {
        "1e-05": block(0.22, stderr=0.006),
        "0.0001": block(0.32, stderr=0.016),
        "0.001": block(0.117, -0.068, 0.301, n=4),
        "0.004": block(0.026, -0.061, 0.112, n=4),
        "0.007": block(0.037, 0.007, 0.068, n=4),
        "0.01": block(-0.027, -0.033, -0.022, n=4),
    }
    exps = {
        "Q_peak": {"0.845": q},
        "crossing_mu": {"0.845": block(0.0086, stderr=None)},
        "paper": {"crossing_mu": {"0.845": 0.004}},
    }
    (c,) = claims_crossing(exps)
    assert c.verdict == INCONCLUSIVE and "mu = 0.001, 0.004" in c.decide, c
    # the same Q_peaks decided below the sign change: nothing open there, but no
    # interval on mu* (the one-sample mu): not tested, naming them
    for m in ("0.001", "0.004"):
        v = q[m]["value"] = 0.2
        q[m]["interval"].update(low=v - 0.05, high=v + 0.05)
    (c,) = claims_crossing(exps)
    assert (
        c.verdict.startswith("not tested") and "samples: one sample at mu = 1e-5, 1e-4" in c.verdict
    )


# --------------------------------------------------------------------------- the jump


PHIS = np.round(np.arange(0.830, 0.8501, 0.002), 4)
NOISE = 1e-5


def scan_dataset(G_of_phi, seeds=(1, 2, 3)):
    """A phi_c scan (mu = 0.01, gamma0 = 1e-7) with G(phi, seed) given; SYNTHETIC."""
    rows = [(p, s, G_of_phi(p, s)) for s in seeds for p in PHIS]
    n = len(rows)
    return xr.Dataset(
        {
            "G_storage": ("run", np.array([r[2] for r in rows])),
            "G_storage_noise": ("run", np.full(n, NOISE)),
        },
        coords={
            "mu": ("run", np.full(n, 0.01)),
            "phi": ("run", np.array([r[0] for r in rows])),
            "gamma0": ("run", np.full(n, 1e-7)),
            "omega": ("run", np.full(n, 1e-3)),
            "seed": ("run", np.array([r[1] for r in rows], dtype=np.int64)),
        },
    )


def phi_c_of(ds, G_th=1e-3):
    """App. D on the synthetic scan: the lowest phi with G > G_th, per seed."""
    rows = []
    for s in np.unique(ds["seed"].values):
        m = ds["seed"].values == s
        p, g = ds["phi"].values[m], ds["G_storage"].values[m]
        rows.append((0.01, int(s), float(p[g > G_th].min())))
    return AnalysisData(phi_c_rows=rows)


CFG = {"phi_c": {"gamma0": 1e-7, "omega": 1e-3}, "shear": {"omega": 1e-3}}


def test_discontinuity_per_sample_jump():
    pc = {1: 0.8395, 2: 0.8415, 3: 0.8435}

    def jump(p, s):  # 0 (within noise) below, G0 = 0.2 above
        return 0.2 + 0.5 * (p - pc[s]) if p > pc[s] else 0.3 * NOISE

    ds = scan_dataset(jump)
    c = claim_discontinuity(ds, phi_c_of(ds), CFG)
    assert c.verdict == HOLDS, c
    assert "3 of 3 tested samples jump" in c.ours

    def ramp(p, s):  # continuous: G = 0.3 (phi - phi0), a step of 6e-4 < G_th per 0.002
        return max(0.3 * (p - pc[s]), 0.0)

    ds = scan_dataset(ramp)
    c = claim_discontinuity(ds, phi_c_of(ds), CFG)
    assert c.verdict == FAILS, c

    # one sample only: the jump is seen but cannot be called a property of the system
    ds = scan_dataset(jump, seeds=(1,))
    assert claim_discontinuity(ds, phi_c_of(ds), CFG).verdict == INCONCLUSIVE


def test_jump_outcome_noise_covers_both():
    # G below phi_c 2e-4 with noise 1e-4 (not within 2 x noise of 0), above 0.2: undecided
    o = jump_outcome(2.5e-4, 1e-4, 0.2, 1e-4, 1e-3)
    assert o.verdict == INCONCLUSIVE and "below phi_c" in o.decide
    assert jump_outcome(1e-5, 1e-5, 0.2, 1e-4, 1e-3).verdict == HOLDS
